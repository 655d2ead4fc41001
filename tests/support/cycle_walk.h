/* tests/support/cycle_walk.h: the brute-force edge of a slip-stick cycle
 * along one parameter, the independent check of the library's edges and
 * curves (tests/test_opmap.c, tests/test_curve2.c). */
#ifndef TESTS_SUPPORT_CYCLE_WALK_H
#define TESTS_SUPPORT_CYCLE_WALK_H

#include <stickslip/params.h>

/* Parameter `name` of p set to a, a + h, ... up to b; each point classified
 * (ss_opmap_classify, of `model`) from the start of the previous
 * point's cycle, first from start[].  Returns the last value whose point is
 * a slip-stick or backspin cycle (a - h if the first is not), start[] then
 * its cycle's start; NAN if a classification fails. */
double cycle_walk(const ss_params *p, ss_model model, const char *name,
                  double a, double b, double h, double start[4]);

#endif
