/* piecewise_impl.h: private interface of the closed-form piecewise solver
 * (piecewise.c), the orchestrator of phases and events: the hooks the
 * return map and the monitors use.  The phases and the locator have
 * headers of their own (slip_phase.h, stick_phase.h, event_locate.h).
 *
 * Internally states are deviations from the rotating frame,
 *     y = (p, p', q, q'),  p = alpha - Omega_0 t,  q = theta - Omega_0 t,
 * so that long runs do not carry the growing ramp Omega_0 t through the
 * closed forms.  Phases are evaluated at s = t - t0 (relative time).
 */
#ifndef SS_PIECEWISE_IMPL_H
#define SS_PIECEWISE_IMPL_H

#include "stickslip/stickslip.h"
#include "numeric.h"
#include "event_locate.h"
#include "slip_phase.h"
#include "stick_phase.h"

/* Hooks for the return map (piecewise.c). */
int ss__phase_deviation(const ss_piecewise *pw, double s, double y[4]);
void ss__begin_phase(ss_piecewise *pw, ss_phase_kind kind, double t,
                     const double y[4]);
/* The same as the start of a new trajectory: the count of short phases
 * that names an event cascade starts again (a return map's evaluations
 * must not add up the zero-length sticks of points off its section). */
void ss__start_trajectory(ss_piecewise *pw, ss_phase_kind kind, double t,
                          const double y[4]);
/* Slips with (1, the default) or without (0) the root-free scan, which
 * must not change the solution (tests/test_slip_scan.c). */
void ss__piecewise_set_scan(ss_piecewise *pw, int on);
void ss__field(const ss_piecewise *pw, ss_phase_kind kind, const double y[4],
               double f[4]);
int ss__phase_stm(const ss_piecewise *pw, double s, double Phi[16]);
/* The highest angular frequency (rad/s) of the current phase's motion:
 * the largest |Im lambda| of eq. (19) in slip, the stick's omega_d =
 * sqrt(omega2 - gamma^2) when under-damped, else 0 (how finely a monitor
 * must sample the phase). */
double ss__phase_frequency(const ss_piecewise *pw);
ss_phase_kind ss__rule_after_slip(const ss_piecewise *pw, double u,
                                  int grazing);
/* The current stick's smallest margin 1 - |u| / (W S_f) on [0, dur) at an
 * extremum of u beyond which |u| falls (a maximum of u > 0, a minimum of
 * u < 0) or at a shoulder of |u| (u' = 0 tangentially); INFINITY where
 * there is none.  Every root of u' is located, none sampled. */
double ss__stick_min_margin(const ss_piecewise *pw, double dur);
/* The current slip's largest theta_dot at an interior maximum into *maxv
 * and smallest |theta_dot| at an interior dip (a minimum of |theta_dot|
 * after which it rises again) into *dip, on [0, dur): every root of
 * theta'' located, none sampled.  0 (nothing done) off the modal basis,
 * where no bound on theta'''' is kept. */
int ss__slip_extrema(const ss_piecewise *pw, double dur, double *maxv,
                     double *dip);

#endif
