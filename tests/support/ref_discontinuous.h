/* tests/support/ref_discontinuous.h: an independent reference integrator of
 * the discontinuous (piecewise-friction) model, paper sections 2-3 with the
 * corrections of ERRATA items 3-5 and 7.
 *
 * It uses nothing from libstickslip but the ss_params struct (and the
 * SS_* status constants that params.h brings in), and it does not use the
 * closed form: every phase is integrated numerically (GSL odeiv2, rk8pd) in
 * absolute coordinates (alpha, theta), so tests can validate the project's
 * closed-form piecewise solution against it.
 *
 * State x = (alpha, alpha_dot, theta, theta_dot).  Equations (1)-(4):
 *   J_T alpha'' + kappa_p (alpha' - Omega_0) + kappa_i (alpha - Omega_0 t) + u = 0
 *   J_B theta'' - u + W F = 0,  u = k (alpha - theta) + beta_v (alpha' - theta')
 * slip (+1/-1): F = C_f sgn(theta'); stick (0): theta frozen, theta' = 0,
 * alpha obeys (15).
 *
 * Phases and transitions:
 *   start    theta_dot != 0: slip of that sign; theta_dot = 0: slip in the
 *            direction sgn(u) if |u| > W S_f, else stick.
 *   slip end first root of theta_dot strictly after the phase start; then
 *            theta_dot is set to exactly 0 and
 *              rule 0 (paper, eq. (13)): stick iff |u| <= W C_f,
 *              rule 1 (static):          stick iff |u| <= W S_f,
 *            otherwise slip in the direction sgn(u).
 *   stick end first time |u| = W S_f, either sign (ERRATA item 4); then slip
 *            in the direction sgn(u).
 *
 * Events are located by bisection on re-integrations from the last state
 * known to lie before the event, down to a bracket of 1e-13 (1 + |t|), then
 * one secant (regula falsi) step inside the final bracket.  The maximum step
 * is min(0.01 s, a tenth of the fastest natural time scale 2 pi / |lambda|
 * over the slip and stick systems).  A step whose ends both have the event
 * function positive is still searched when the cubic Hermite interpolant
 * of the event function (values and slopes at the ends) dips inside it:
 * re-integration to the interpolant's minimum and to 16 even points of the
 * step finds a double crossing hidden there (a slip that almost comes to
 * rest: theta_dot dips below 0 for milliseconds).
 * The error control is tol (1 + |y_i|) per component (absolute and relative
 * tol), which follows alpha as it grows like Omega_0 t.
 *
 * Parameters must be finite with J_T, J_B, W, S_f > 0, S_f >= C_f >= 0 and
 * k, kappa_p, kappa_i, beta_v >= 0 (beta, A, B are not used).
 *
 * Return values: 0 on success; negative SS_* codes on failure: SS_EINVAL
 * (bad argument), SS_ENOMEM, SS_EGSL (a GSL call failed), SS_ESTEP (the step
 * size underflowed), SS_ENUMERIC (non-finite state), SS_ECASCADE (events pile
 * up at one instant), SS_EMAXITER (step budget exhausted).
 */
#ifndef TESTS_SUPPORT_REF_DISCONTINUOUS_H
#define TESTS_SUPPORT_REF_DISCONTINUOUS_H

#include <stddef.h>
#include "stickslip/params.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ref_event {
    double t;        /* event time */
    int from, to;    /* -1 slip-, 0 stick, +1 slip+ */
    double u;        /* transmitted torque (4) at t */
    double x[4];     /* state at t (theta_dot exactly 0) */
} ref_event;

/* Simulate from (t0, x0) to t_end >= t0.  rule: 0 = paper (at theta_dot = 0
 * stick iff |u| <= W C_f, else reverse in direction sgn(u)), 1 = static
 * (stick iff |u| <= W S_f).  Stores the first min(max_events, total) events
 * in events (which may be NULL when max_events is 0) and that number in
 * *n_events (n_events may be NULL); events past max_events are simulated but
 * not stored.  The state at t_end goes to x_end (may be NULL).  Returns 0 on
 * success, negative on failure.  tol: see above (tests use 1e-12). */
int ref_simulate(const ss_params *p, int rule, double t0, const double x0[4],
                 double t_end, double tol, ref_event *events,
                 size_t max_events, size_t *n_events, double x_end[4]);

/* State at each of the nts sample times ts (non-decreasing, ts[0] >= t0)
 * into xs[i].  The integration stops exactly on every sample time.  A sample
 * that falls exactly on an event gets the state after the transition. */
int ref_simulate_samples(const ss_params *p, int rule, double t0,
                         const double x0[4], const double *ts, size_t nts,
                         double (*xs)[4], double tol);

/* The maximum step size the integrator uses for p (s); 0 when p is
 * invalid.  Exposed for tests and diagnostics. */
double ref_max_step(const ss_params *p);

#ifdef __cplusplus
}
#endif
#endif
