/* stickslip/compare.h: the piecewise model (5) against the smooth model (6)
 * from the same initial state, paper secs. 4.2 and 5 (figures 9-15).
 *
 * ss_compare runs both models over [0, t_end] from x0 with the same
 * parameters (the smooth run ignores C_f, S_f and the rule; the piecewise
 * run ignores beta, A, B) and measures how far apart they are:
 *   - both trajectories on one grid, the smooth run's sample times
 *     t_k = k dt_out (k = 0, 1, ...) and t_end: the smooth state is
 *     ss_smooth_run's sample, the piecewise state the closed form
 *     ss_piecewise_state of the phase containing t_k (at an event time,
 *     either adjacent phase: the state is continuous);
 *   - max_k |theta_dot_pw - theta_dot_sm| and max_k |alpha_dot_pw -
 *     alpha_dot_sm| (and of the angles), with the times where they occur;
 *   - the stick intervals of the piecewise run (its SS_STICK phases) against
 *     the quasi-stick intervals of the smooth run (|theta_dot| < eps_stick,
 *     smooth.h), as [t0, t1] lists with their count and total duration.  An
 *     interval still open at t_end ends there (open = 1); the initial stick
 *     of a run from rest begins at 0;
 *   - the phase of each model at t_end.
 * The smooth intervals come from the smooth run's threshold events: a
 * quasi-stick begins at an event whose `to` is SS_STICK and ends at one
 * whose `from` is SS_STICK (reversals inside a quasi-stick, a backspin
 * below eps_stick, do not split it).
 *
 * An optional callback receives the common grid, both states at each time
 * in time order, for tabulation (the report's comparison figures).
 *
 * Ownership: the result owns its interval arrays; release them with
 * ss_compare_result_free (a zeroed or freed result is a no-op).  The
 * library never prints.
 *
 * Returns SS_OK; SS_EINVAL for invalid input (err names it); SS_ENOMEM;
 * a failure of either run (err says which, "piecewise: ..." or
 * "smooth: ..."); or a callback's non-zero value.  On failure the result
 * holds no allocation.
 */
#ifndef STICKSLIP_COMPARE_H
#define STICKSLIP_COMPARE_H

#include <stddef.h>
#include "params.h"
#include "piecewise.h"
#include "smooth.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Both states at grid time t: x_pw piecewise (phase ph_pw), x_sm smooth
 * (phase ph_sm, its quasi-stick classification).  Non-zero stops. */
typedef int (*ss_compare_sample_fn)(double t, const double x_pw[4],
                                    ss_phase_kind ph_pw,
                                    const double x_sm[4],
                                    ss_phase_kind ph_sm, void *ctx);

typedef struct ss_compare_options {
    ss_rule rule;                /* piecewise transition rule */
    double dt_out;               /* grid spacing, > 0 (default 0.01 s) */
    ss_smooth_options smooth;    /* stepper, tolerances, eps_stick, stop...;
                                    its dt_out, on_sample, on_event and ctx
                                    are replaced by ss_compare's own */
    ss_compare_sample_fn on_sample;  /* NULL: no samples */
    void *ctx;
} ss_compare_options;

/* SS_RULE_PAPER, dt_out = 0.01, ss_smooth_options_default, no callback. */
void ss_compare_options_default(ss_compare_options *o);

typedef struct ss_stick_interval {
    double t0, t1;               /* start and end, s */
    int open;                    /* 1 when still sticking at t_end */
} ss_stick_interval;

typedef struct ss_compare_track {
    size_t nsticks;              /* stick (or quasi-stick) intervals */
    ss_stick_interval *sticks;   /* nsticks intervals, in time order */
    double stick_total;          /* sum of t1 - t0 */
    double first_release;        /* end of the first interval that ends
                                    before t_end, or -1 */
    ss_phase_kind final_phase;   /* phase at t_end */
    double x_end[4];             /* state at t_end */
} ss_compare_track;

typedef struct ss_compare_result {
    double t_end, dt_out;
    size_t nsamples;                         /* grid points compared */
    double max_delta_theta_dot, t_max_delta_theta_dot;
    double max_delta_alpha_dot, t_max_delta_alpha_dot;
    double max_delta_theta, max_delta_alpha; /* angles, rad */
    double eps_stick;                        /* smooth threshold used */
    ss_compare_track piecewise, smooth;
    ss_smooth_stats smooth_stats;
    ss_piecewise_stats piecewise_stats;
} ss_compare_result;

/* Compare the models over [0, t_end] (t_end > 0) from x0; opt NULL: the
 * defaults.  See the top of this file. */
int ss_compare(const ss_params *p, const double x0[4], double t_end,
               const ss_compare_options *opt, ss_compare_result *res,
               ss_error *err);

/* Release the interval arrays and zero the result; NULL is a no-op. */
void ss_compare_result_free(ss_compare_result *res);

#ifdef __cplusplus
}
#endif
#endif
