/* tests/support/cycle_sets.h: the tests' random parameter sets, one table
 * (cycle_sets.c says where each comes from). */
#ifndef TESTS_SUPPORT_CYCLE_SETS_H
#define TESTS_SUPPORT_CYCLE_SETS_H

#include "stickslip/stickslip.h"
#include "fixtures.h"

/* Table 2 with the random set `name` of cycle_sets.c's table (an unknown
 * name aborts: a test's typo). */
void fixture_random_set(ss_params *p, const char *name);

#endif
