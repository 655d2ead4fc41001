/* stickslip/smooth_cycles.h: Poincare section map of the smooth model (6),
 * its limit cycles (Newton with the variational Jacobian), a section map
 * for ss_continue_cycles, and the equilibrium branch with Hopf points.
 *
 * Section.  In the rotating frame y = (p, p', q, q') (smooth.h) the model is
 * autonomous.  The section is theta_dot = level crossed upward, i.e.
 *     q' = level - Omega_0,  q'' > 0;
 * level defaults to Omega_0 (q' = 0): the steady rotation's own speed, which
 * both the small cycles born at a Hopf point and the slip-stick cycle cross.
 * A point of the section is x = (p, p', q) (q' is fixed there).
 *
 * One return.  The state and its variational equations, y' = f(y),
 * Phi' = Df(y) Phi, Phi(0) = I (4 + 16 equations, Df the analytic
 * ss_smooth_rotating_jacobian), are integrated by GSL's rk8pd under a
 * standard error control (rtol = atol = 1e-11 by default) on all 20
 * components.  The next upward crossing (after theta_dot has been below
 * the level) is located in the accepted step by Brent's method on the
 * length of one rk8pd step from the step's start (a shorter step than an
 * accepted one is at least as accurate), to 1e-14 relative in time.  With
 * f the vector field at the return and e4 = (0, 0, 0, 1) the section's
 * normal,
 *     DP = (I - f e4^T / (e4 . f)) Phi,
 * restricted to rows and columns (p, p', q): the section's Jacobian.  Its
 * eigenvalues are the cycle's non-trivial Floquet multipliers; the flow's
 * trivial multiplier 1 (the direction of motion) does not appear in a
 * section map, and no other multiplier is trivial (unlike the piecewise
 * model, whose stick phase collapses one direction exactly).
 *
 * Along the way a return records the quasi-stick time (|theta_dot| <
 * eps_stick, with the crossings of +-eps_stick located the same way), the
 * largest theta_dot (at step ends and located extrema of theta_dot), the
 * smallest |theta_dot| outside quasi-stick, and the phase sequence from the
 * section to the next return (the phase at the section first, e.g.
 * "slip+ stick slip+" for the slip-stick cycle, "slip+" for a small cycle
 * around the steady rotation).  Two crossings of one threshold inside one
 * accepted step can be missed: steps are limited to 0.5 s, and an
 * extremum of theta_dot inside a step (a sign change of theta'') is
 * located and splits it, so only two extrema in one step escape.
 *
 * Failures: SS_NEVER when no return follows within max_period (theta_dot
 * stays on one side of the level; near a stable focus the damped spiral
 * still returns once a period, so the map is defined there and its
 * iterates converge to the steady state); SS_ESTEP, SS_ENUMERIC, SS_EGSL from the integration;
 * SS_EMAXITER for Newton without convergence; SS_EINVAL for bad input.
 * Nothing is printed; GSL's error handler is switched off during a call
 * and restored.
 */
#ifndef STICKSLIP_SMOOTH_CYCLES_H
#define STICKSLIP_SMOOTH_CYCLES_H

#include "continuation.h"
#include "smooth.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The longest return the smooth model's section map looks for by default
 * (s): a tenth of the piecewise SS_MAX_PERIOD, for every return is an
 * integration. */
#define SS_SMOOTH_MAX_PERIOD 1e3

typedef struct ss_smooth_cycle_opts {
    double level;        /* section theta_dot = level (rad/s, absolute);
                            NAN: Omega_0 */
    double rtol, atol;   /* integration tolerances; 0: 1e-11 */
    double eps_stick;    /* quasi-stick threshold; SS_SMOOTH_EPS_STICK_AUTO:
                            v_peak of (6) as in ss_smooth_run */
    double max_period;   /* SS_NEVER beyond this return time; 0:
                            SS_SMOOTH_MAX_PERIOD */
    double newton_tol;   /* |dx| <= tol (1 + |x|) ends Newton; 0: 1e-10 */
    int newton_max;      /* 0: 40 */
    /* Work bounds (issue 23: W = 1e9 is stiff, and rk8pd, the section
     * map's integrator, crawls at its stability limit; without a bound
     * `orbit` gave no answer in 60 s): */
    unsigned long max_steps;       /* steps of one flow (a return, or the
                                      transient): SS_EMAXITER beyond;
                                      0: SS_SMOOTH_CYCLE_MAX_STEPS */
    volatile sig_atomic_t *stop;   /* non-NULL: SS_EINTERRUPT once set
                                      (checked every step) */
    /* non-NULL: called every 4096 steps with the flow's time, its end
     * and the steps so far; a non-zero return stops with SS_EINTERRUPT */
    int (*on_progress)(double t, double t_max, unsigned long steps,
                       void *ctx);
    void *progress_ctx;
} ss_smooth_cycle_opts;

#define SS_SMOOTH_CYCLE_MAX_STEPS 1000000UL

void ss_smooth_cycle_opts_default(ss_smooth_cycle_opts *o);

typedef struct ss_smooth_return {
    double x[3];                 /* section state (p, p', q) at the return */
    double y[4];                 /* the full rotating-frame state there */
    double period;               /* time from section to section */
    double stick_duration;       /* time with |theta_dot| < eps_stick */
    double max_theta_dot;
    double min_slip_theta_dot;   /* smallest |theta_dot| outside stick */
    double eps_stick;            /* threshold used */
    int nphases;
    ss_phase_kind seq[SS_SEQ_MAX];
    char sequence[SS_SEQ_TEXT_MAX];          /* the phases as text, "slip+ stick slip+" */
    unsigned long steps, rhs_evals;
} ss_smooth_return;

/* One return of the section map from x (section coordinates).  DP (3x3
 * row-major) may be NULL: then only the 4 state equations are integrated.
 * opt NULL: defaults.  r may be NULL. */
int ss_smooth_return_map(const ss_params *p, const ss_smooth_cycle_opts *opt,
                         const double x[3], double Px[3], double DP[9],
                         ss_smooth_return *r, ss_error *err);

/* Follow the flow from the rotating-frame state y0 for t_skip seconds, then
 * on to the next upward crossing of the section: its section state xs and
 * the time of the crossing after t_skip (t_cross, may be NULL). */
int ss_smooth_flow_to_section(const ss_params *p,
                              const ss_smooth_cycle_opts *opt,
                              const double y0[4], double t_skip,
                              double xs[3], double *t_cross, ss_error *err);

typedef struct ss_smooth_orbit {
    double x[3];                 /* fixed point on the section */
    double period, stick_duration, max_theta_dot;
    ss_smooth_return ret;        /* the return from x (sequence, ...) */
    double DP[9];
    double mult_re[3], mult_im[3];   /* eig(DP): the non-trivial Floquet
                                        multipliers (1 is not among them) */
    double max_abs_multiplier;
    int stable;                  /* every |multiplier| < 1 */
    int iterations;
    double residual;             /* max |P(x) - x| at the end */
} ss_smooth_orbit;

/* Newton on P(x) - x = 0 with DP from guess. */
int ss_smooth_orbit_newton(const ss_params *p, const ss_smooth_cycle_opts *opt,
                           const double guess[3], ss_smooth_orbit *o,
                           ss_error *err);

/* From the absolute state x0 at t = 0, integrate t_skip seconds (a
 * transient; <= 0: 300 s), take the next section state, then Newton. */
int ss_smooth_orbit_from_attractor(const ss_params *p,
                                   const ss_smooth_cycle_opts *opt,
                                   const double x0[4], double t_skip,
                                   ss_smooth_orbit *o, ss_error *err);

/* Eigenvalues of a 3x3 DP into o's multiplier fields, stable, max abs. */
int ss_smooth_orbit_multipliers(const double DP[9], ss_smooth_orbit *o,
                                ss_error *err);

/* ---- continuation ------------------------------------------------------ */

typedef struct ss_smooth_cycle_ctx {
    ss_params base;
    int index;                   /* parameter continued (ss_param_index) */
    ss_smooth_cycle_opts opts;
} ss_smooth_cycle_ctx;

/* The section map (n = 3) in parameter `name` for ss_continue_cycles.
 * opt NULL: defaults.  ctx must outlive map. */
int ss_smooth_cycle_map_init(ss_cycle_map *map, ss_smooth_cycle_ctx *ctx,
                             const ss_params *p, const char *name,
                             const ss_smooth_cycle_opts *opt, ss_error *err);

/* ---- equilibrium branch and Hopf points (smooth_hopf.c) ----------------- */

typedef struct ss_smooth_hopf {
    double param;                /* located to 1e-8 relative (or better) */
    double omega;                /* imaginary part of the critical pair */
    double period;               /* 2 pi / omega */
    double growth_slope;         /* d Re(lambda) / d param at the point */
    double v_re[4], v_im[4];     /* critical eigenvector (lambda = i omega),
                                    scaled so that v[3] = 1 (q' component) */
    ss_smooth_steady steady;
} ss_smooth_hopf;

/* Largest real part of the steady state's eigenvalues at param = mu, and
 * whether it belongs to a complex pair (complex may be NULL). */
int ss_smooth_leading_eigenvalue(const ss_params *p, int index, double mu,
                                 double *re, double *im, ss_error *err);

/* Locate a Hopf point between mu_a and mu_b, where the leading real part
 * changes sign (Brent), to rel_tol relative in the parameter (0: 1e-12).
 * SS_NEVER when there is no sign change or the crossing pair is real. */
int ss_smooth_hopf_locate(const ss_params *p, int index, double mu_a,
                          double mu_b, double rel_tol, ss_smooth_hopf *h,
                          ss_error *err);

/* A point of the equilibrium branch, reported in ss_cont_point form
 * (x = (d[0], 0, d[1]), period = 0, multipliers = the 4 eigenvalues
 * lambda of the linearisation, max_abs_multiplier holding max Re lambda
 * (printed as the column max_re_eigenvalue), max_theta_dot = Omega_0,
 * stable = all Re lambda < 0, label "hopf" at a Hopf point, where period
 * is 2 pi / omega). */
typedef int (*ss_smooth_equilibrium_fn)(const ss_cont_point *pt, void *ctx);

/* Sweep param from `from` to `to` in npoints - 1 equal steps, reporting
 * every point and, between two points where the leading real part changes
 * sign, the located Hopf point (label "hopf").  Hopf points found (up to
 * nhopf_max) go to hopf[] if not NULL; *nhopf their number. */
int ss_smooth_equilibrium_sweep(const ss_params *p, const char *name,
                                double from, double to, int npoints,
                                ss_smooth_equilibrium_fn on_point, void *ctx,
                                ss_smooth_hopf *hopf, int nhopf_max,
                                int *nhopf, ss_error *err);

/* The cycle born at a Hopf point: from the small-amplitude guess
 * y = y* + eps Re(v e^{i phi}) on the section (eps chosen so that the
 * amplitude of q' is `amplitude`; <= 0: 1e-3 rad/s), Newton at
 * param = h->param + dmu where dmu is taken on the side where the cycle
 * exists (both sides are tried); the cycle's section state and its
 * parameter. */
int ss_smooth_hopf_cycle(const ss_params *p, int index,
                         const ss_smooth_cycle_opts *opt,
                         const ss_smooth_hopf *h, double amplitude,
                         double *mu, ss_smooth_orbit *o, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
