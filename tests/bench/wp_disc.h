/* tests/bench/wp_disc.h: the discontinuous (piecewise-friction) model
 * integrated numerically by a GSL odeiv2 stepper with event location, for
 * the work-precision benchmark.
 *
 * Unlike the test reference (tests/support/ref_discontinuous.h) it has no
 * small maximum step: the tolerance alone sets the work, so that cost and
 * error can be plotted against each other.  Everything else follows the
 * same model (paper, sec. 2-3, ERRATA items 3-5 and 7):
 *   slip (sigma = +-1)  J_B theta'' = u - W C_f sigma, theta_dot sigma > 0,
 *   stick               theta frozen, the top drive obeys (15),
 *   slip end            first root of theta_dot after the phase start; then
 *                       stick iff |u| <= W C_f (paper rule (13)) or
 *                       |u| <= W S_f (static rule), else slip sgn(u),
 *   stick end           first time |u| = W S_f, either sign; slip sgn(u).
 *
 * Integration.  The state is integrated in the rotating frame
 *     y = (p, p', q, q'),  p = alpha - Omega_0 t,  q = theta - Omega_0 t,
 * (in stick q'' = 0, q' = -Omega_0), with GSL's standard error control
 * |err_i| <= atol + rtol |y_i| (gsl_odeiv2_driver_alloc_y_new).  Each phase
 * starts with Hairer's initial step estimate (Solving ODEs I, sec. II.4)
 * and a reset stepper, so multistep methods restart at order 1.
 *
 * Events.  After every accepted step [ta, tb] each event function g of the
 * phase (sigma theta_dot in slip; W S_f - u and W S_f + u in stick) is
 * checked: a sign change between the ends, or, without one, an interior
 * minimum of the cubic Hermite interpolant of g (from g and g' at both ends)
 * at or below zero that the re-integrated state there confirms.  The first
 * root is then located by Brent's method (GSL) on the time; every trial
 * state is re-integrated from the step start (ta, ya) by the polisher: the
 * main stepper type itself for one-step methods (a single step of length
 * t - ta <= tb - ta, so no less accurate than the accepted step), rk4imp for
 * multistep ones (msbdf, msadams keep a history that cannot be restarted
 * inside a step), both under the run's error control.  The bracket is
 * event_rtol (|t| + 1) wide.  A double root that neither the ends nor the
 * Hermite interpolant reveal is missed: the benchmark reports the event
 * sequence, and a missed or extra event counts as a failure.
 *
 * Failures are named statuses (stickslip/status.h): SS_EINVAL bad input,
 * SS_ENOMEM, SS_ESTEP (step size underflow), SS_ENUMERIC (non-finite
 * state), SS_EMAXITER (max_steps accepted steps, or a root search out of
 * budget), SS_ECASCADE (events pile up at one instant), SS_EGSL.
 */
#ifndef TESTS_BENCH_WP_DISC_H
#define TESTS_BENCH_WP_DISC_H

#include <stddef.h>
#include <stickslip/params.h>
#include <stickslip/piecewise.h>

typedef struct wpd_options {
    const char *stepper;     /* GSL odeiv2 stepper name, e.g. "rk8pd" */
    double rtol, atol;       /* per-step error control on y */
    double event_rtol;       /* event bracket, relative to |t| + 1 */
    double hmax;             /* 0: no limit */
    unsigned long max_steps; /* accepted steps, 0: no limit */
    ss_rule rule;            /* SS_RULE_PAPER or SS_RULE_STATIC */
} wpd_options;

typedef struct wpd_stats {
    unsigned long steps, rejected;
    unsigned long rhs_evals, jac_evals;         /* main integration */
    unsigned long aux_rhs_evals, aux_jac_evals; /* re-integration, g' */
    unsigned long event_evals;                  /* event-function values */
    unsigned long root_iters;                   /* Brent iterations */
    unsigned long events;
} wpd_stats;

typedef struct wpd_event {
    double t;
    ss_phase_kind from, to;
    double u, x[4];          /* torque (4) and absolute state at t */
} wpd_event;

/* Simulate from (t0, x0) to t_end.  Stores up to max_events events (counts
 * all in *n_events), the absolute state at t_end in x_end, and, when nts >
 * 0, the states at the increasing sample times ts[i] in (t0, t_end] into
 * xs[i] (re-integrated from the step start: the trajectory does not depend
 * on the samples).  Any output pointer may be NULL.  Returns SS_OK or a
 * failure listed above; err (may be NULL) names the time. */
int wpd_simulate(const ss_params *p, const wpd_options *o, double t0,
                 const double x0[4], double t_end, wpd_event *events,
                 size_t max_events, size_t *n_events, double x_end[4],
                 const double *ts, size_t nts, double (*xs)[4],
                 wpd_stats *stats, ss_error *err);

#endif
