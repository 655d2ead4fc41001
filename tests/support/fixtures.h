/* tests/support/fixtures.h: the parameter sets many tests share, so that
 * a set is written once (the random sets with their stories:
 * cycle_sets.h). */
#ifndef TESTS_SUPPORT_FIXTURES_H
#define TESTS_SUPPORT_FIXTURES_H

#include <stickslip/params.h>

/* Table 2 (the library's defaults, J_T = SS_DEFAULT_J_T) with the paper's
 * slip-stick controller kappa_p = 50, kappa_i = 750 (figs. 4-5, 11-15). */
void fixture_controller(ss_params *p);
/* The same with beta_v. */
ss_params fixture_slip_stick(double beta_v);

#endif
