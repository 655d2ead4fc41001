/* tests/support/cycle_sets.h: parameter sets shared by the return-map and
 * continuation tests (cycle_sets.c says what each exercises). */
#ifndef TESTS_SUPPORT_CYCLE_SETS_H
#define TESTS_SUPPORT_CYCLE_SETS_H

#include "stickslip/stickslip.h"

/* Table 2 with J_T = 500, kappa_p = 50, kappa_i = 750 and beta_v. */
ss_params fixture_slip_stick(double beta_v);
void fixture_dip_set(ss_params *p);
void fixture_shoulder_set(ss_params *p);
void fixture_tangent_release_set(ss_params *p);
void fixture_stick_set_49(ss_params *p);

#endif
