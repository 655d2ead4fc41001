/* tests/bench/wp_cvode.h: the smooth model (stickslip/smooth.h, eqs.
 * (1)-(4) with (6)) integrated by SUNDIALS CVODE: BDF, Newton iteration
 * with a dense direct linear solver and the library's analytic Jacobian,
 * CVODE's own root finding for the events.
 *
 * As ss_smooth_run, it integrates the rotating-frame deviations y = (p, p',
 * q, q') with the error control rtol |y_i| + atol (CVodeSStolerances), and
 * its events are the crossings of theta_dot through eps_stick, 0 and
 * -eps_stick (three root functions; one when eps_stick = 0).  CVODE finds a
 * root when a root function changes sign between the ends of a step, and
 * locates it on its interpolating polynomial (the modified regula falsi of
 * Hiebert and Shampine) to 100 u (|t| + |h|).  Samples come from the same
 * interpolant (CV_NORMAL output), so the trajectory does not depend on
 * them.  The stop time is t_end.
 *
 * Returns SS_OK or a named status: SS_EINVAL, SS_ENOMEM, SS_EMAXITER (more
 * than max_steps steps), SS_ESTEP (CVODE could not meet the tolerance: too
 * much accuracy requested, repeated error test or convergence failures),
 * SS_ENUMERIC (the right-hand side failed).  err names CVODE's flag.
 */
#ifndef TESTS_BENCH_WP_CVODE_H
#define TESTS_BENCH_WP_CVODE_H

#include <stddef.h>
#include <stickslip/params.h>

typedef struct wpc_stats {
    long steps, rhs_evals, jac_evals, g_evals, nonlin_iters, err_fails;
} wpc_stats;

typedef struct wpc_event {
    double t;
    double level;       /* eps_stick, 0 or -eps_stick */
    int direction;      /* +1: theta_dot rising through the level, -1 */
    double x[4];        /* absolute state */
} wpc_event;

/* SUNDIALS version string, e.g. "6.4.1". */
const char *wpc_version(void);

int wpc_simulate(const ss_params *p, double rtol, double atol,
                 double eps_stick, unsigned long max_steps, double t0,
                 const double x0[4], double t_end, wpc_event *events,
                 size_t max_events, size_t *n_events, double x_end[4],
                 const double *ts, size_t nts, double (*xs)[4],
                 wpc_stats *stats, ss_error *err);

#endif
