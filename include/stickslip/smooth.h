/* stickslip/smooth.h: the smooth friction model, eqs. (1)-(4) with the
 * friction profile (6), integrated numerically with GSL's odeiv2 steppers.
 *
 * The model.  With x = (alpha, alpha_dot, theta, theta_dot),
 *     J_T alpha'' + kappa_p (alpha' - Omega_0) + kappa_i (alpha - Omega_0 t)
 *                 + u = 0                                          (1), (3)
 *     J_B theta'' - u + W F(theta') = 0                                 (2)
 *     u = k (alpha - theta) + beta_v (alpha' - theta')                  (4)
 *     F(v) = beta (tanh v + A v / (1 + B v^2))                          (6)
 * The run integrates the rotating-frame deviations
 *     y = (p, p', q, q'),  p = alpha - Omega_0 t,  q = theta - Omega_0 t,
 * in which the system is autonomous, y' = f(y):
 *     p'' = -(kappa_p p' + kappa_i p + u) / J_T,
 *     q'' = (u - W F(q' + Omega_0)) / J_B,   u = k (p - q) + beta_v (p' - q').
 * The deviations stay O(W C_f / kappa_i) while alpha and theta grow like
 * Omega_0 t, so the error control (rtol, atol) acts on y, where it means
 * something over long horizons.  Everything handed to the caller (samples,
 * events, the final state) is absolute: x = y + (Omega_0 t, Omega_0,
 * Omega_0 t, Omega_0).
 *
 * Three layers, each usable alone:
 *   1. the model: right-hand side, analytic Jacobian, steady state and the
 *      eigenvalues of its linearisation (for Hopf analysis);
 *   2. a table of GSL's eleven odeiv2 steppers, looked up by name;
 *   3. ss_smooth_run: adaptive integration from t0 to t_end with samples on
 *      a time grid, located events and work statistics, reported through
 *      callbacks.
 *
 * Phases.  The smooth model never sticks exactly; the bit creeps on the
 * rising branch of (6), where friction grows with speed like a stiff viscous
 * damper (slope W F'(0) = W beta (1 + A)).  A state is classified
 *     SS_STICK     while |theta_dot| <  eps_stick,
 *     SS_SLIP_POS  when   theta_dot  >= eps_stick,
 *     SS_SLIP_NEG  when   theta_dot  <= -eps_stick
 * (phase kinds from piecewise.h).  The default eps_stick
 * (SS_SMOOTH_EPS_STICK_AUTO) is the speed v* of the friction maximum of (6):
 * below it the profile rises (the static-friction branch), above it it falls
 * towards C_f (the kinetic branch), so the quasi-stick phase ends when the
 * transmitted torque exceeds W F(v*), the smooth analogue of |u| = W S_f in
 * (16).  For Table 2, v* = 0.2485 rad/s and W F(v*) = 9138 N m (J_T does not
 * enter).  Starting at rest (x0 = 0) with the default J_T the bit breaks
 * free at t = 4.44 s (5.10 s for J_T = 2000; the paper: "after t ~ 5 s",
 * sec. 4.1).  A small fixed threshold misreads the creep as slip: theta_dot
 * creeps at about u / (W F'(0)) = u / 77778 rad/s, so 1e-3 rad/s is passed
 * at t = 0.17 s (u = 83 N m) in that run; for kappa_p = 50, kappa_i = 750
 * the stick that v* puts at [9.78, 13.68] s becomes, with 1e-3 rad/s,
 * 0.29 s of slip- (the backspin) and 0.03 s of stick, then "slip+" from
 * 10.12 s although the bit creeps below v* until 13.68 s.
 *
 * Events (reported only when an event callback is given):
 *   SS_SMOOTH_THRESHOLD  theta_dot = +eps_stick or -eps_stick crossings,
 *                        which are the phase changes;
 *   SS_SMOOTH_REVERSAL   theta_dot = 0 crossings: phase changes when
 *                        eps_stick = 0; with eps_stick > 0 they lie inside
 *                        the quasi-stick band (stick -> stick) and are
 *                        reported only on request (report_reversals), each
 *                        only once theta_dot has been 2 (atol + rtol
 *                        |Omega_0|) away from 0 since the last (hysteresis:
 *                        a creep within the integration's resolution of 0
 *                        would otherwise cross it at every step).
 * Each event's `from` is the previous event's `to` (the first: the phase of
 * x0), so no event goes from a phase to itself unless it is a reversal
 * inside the band.
 * A crossing is detected as a change of side between the ends of a piece of
 * an accepted step.  When theta'' changes sign over the step, theta_dot has
 * an extremum inside it; that extremum is located (Brent on theta'') and
 * splits the step into two pieces, so a level crossed twice within one step
 * (a brief backspin, an excursion across eps) is found.  Without a sign
 * change the step is one piece, and two extrema inside it are caught only
 * when the cubic Hermite interpolant of theta_dot predicts a double crossing
 * that the re-integrated state confirms; other double crossings can be
 * missed, the phase bookkeeping staying consistent (from and to are the
 * phases just before and just after each crossing).  Each
 * crossing is located by Brent's method (GSL) on the event time, every trial
 * state obtained by re-integrating from the nearest known state at or before
 * it (the step start, or an earlier trial) with the polishing stepper, to a
 * bracket of width event_rtol * (|t| + step length).  The reported time
 * and state are the bracket's end on the new side of the level, so
 * classifying ev->x gives ev->to.  Samples on the grid are obtained the same
 * way; samples and events reach the callbacks in time order.  The main
 * integration is never restarted at events (the model is smooth), so
 * results at t_end do not depend on dt_out or on the callbacks.
 *
 * Failures.  GSL's error handler is the application's (stickslip.h:
 * the library never sets it, and GSL's arguments are checked first, so
 * that GSL reports through status codes).  An integration that cannot
 * proceed returns
 *   SS_ESTEP      the step size fell below hmin, or GSL could not meet the
 *                 tolerance with a step that still changes t;
 *   SS_ENUMERIC   the right-hand side, its Jacobian or the state became
 *                 non-finite;
 *   SS_EGSL       any other GSL failure;
 *   SS_EMAXITER   max_steps accepted steps, or a root search out of budget;
 *   SS_EINTERRUPT *stop became non-zero (checked once per step);
 * and in every case result->t, result->x hold the last good time and state
 * (the start of the step that failed), err names the time and step size.
 *
 * Ownership: the caller owns every argument; nothing is kept after a call
 * returns.  The parameters are read (not copied) on every evaluation, so
 * they must stay valid and unchanged during a run.
 */
#ifndef STICKSLIP_SMOOTH_H
#define STICKSLIP_SMOOTH_H

#include <signal.h>
#include <stddef.h>
#include <gsl/gsl_odeiv2.h>
#include "params.h"
#include "piecewise.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- 1. The model ------------------------------------------------------ */

/* Right-hand side in absolute coordinates: dxdt = x' at time t.
 * Returns SS_ENUMERIC when a component is not finite, else SS_OK. */
int ss_smooth_rhs(const ss_params *p, double t, const double x[4],
                  double dxdt[4]);

/* Analytic Jacobian of ss_smooth_rhs: dfdx (row-major 4x4, dfdx[4 i + j] =
 * d f_i / d x_j) and, if dfdt is not NULL, the explicit time derivative
 * (non-zero through the integral term kappa_i (alpha - Omega_0 t)). */
void ss_smooth_jacobian(const ss_params *p, double t, const double x[4],
                        double dfdx[16], double dfdt[4]);

/* The same in the rotating frame y = (p, p', q, q') (autonomous: no t). */
int ss_smooth_rotating_rhs(const ss_params *p, const double y[4],
                           double dydt[4]);
void ss_smooth_rotating_jacobian(const ss_params *p, const double y[4],
                                 double dfdy[16]);

/* Absolute state x at time t <-> rotating-frame deviations y. */
void ss_smooth_to_rotating(const ss_params *p, double t, const double x[4],
                           double y[4]);
void ss_smooth_from_rotating(const ss_params *p, double t, const double y[4],
                             double x[4]);

/* The first maximum of F on v > 0: F'(v_peak) = 0, F_peak = F(v_peak).
 * SS_EDOMAIN when (6) has no interior maximum (A = 0 or B = 0, or the
 * profile rises up to v = 1e4 rad/s).  Either output may be NULL. */
int ss_smooth_friction_peak(const ss_params *p, double *v_peak,
                            double *F_peak, ss_error *err);

/* Steady rotation: alpha' = theta' = Omega_0, alpha = Omega_0 t + d[0],
 * theta = Omega_0 t + d[1].  From (1)-(4): u = W F(Omega_0),
 * d[0] = -u / kappa_i, d[1] = d[0] - u / k.  The linearisation there is the
 * rotating-frame Jacobian at y* = (d[0], 0, d[1], 0); its eigenvalues (LAPACK
 * dgeev) are sorted by real part, then imaginary part, ascending.  The bit
 * equation's damping is beta_v + W F'(Omega_0): on the falling (Stribeck)
 * branch F' < 0 and the steady state can lose stability (Hopf).
 * SS_EDOMAIN when kappa_i = 0 (the offset d[0] is then arbitrary),
 * SS_EINVAL for invalid parameters, SS_ELAPACK if dgeev fails. */
typedef struct ss_smooth_steady {
    double d[2];                /* offsets of alpha and theta */
    double u;                   /* transmitted torque W F(Omega_0), (4) */
    double friction_slope;      /* W F'(Omega_0), N m s */
    double jacobian[16];        /* rotating frame, row-major */
    double lambda_re[4], lambda_im[4];
    int stable;                 /* 1 when every real part is < 0 */
} ss_smooth_steady;

int ss_smooth_steady_state(const ss_params *p, ss_smooth_steady *s,
                           ss_error *err);

/* ---- 2. Steppers ------------------------------------------------------- */

/* Capability flags of a stepper. */
#define SS_SMOOTH_IMPLICIT 1u       /* implicit or linearly implicit */
#define SS_SMOOTH_NEEDS_JACOBIAN 2u /* calls the Jacobian */
#define SS_SMOOTH_MULTISTEP 4u      /* keeps a history between steps */
#define SS_SMOOTH_AUTO 8u           /* "auto": switches by stiffness */

typedef struct ss_smooth_stepper {
    const char *name;                        /* "rk8pd", as in GSL */
    const gsl_odeiv2_step_type *const *type; /* &gsl_odeiv2_step_NAME; use
                                                *type (GSL exports variables,
                                                not constants) */
    unsigned flags;                          /* SS_SMOOTH_* above */
    int order;                               /* nominal order (multistep and
                                                bsimp: the starting order) */
    const char *method;                      /* one line: the method */
} ss_smooth_stepper;

/* The default, "auto": SS_SMOOTH_AUTO_EXPLICIT (chosen by measurement:
 * work at equal accuracy over 0-30 s, Table 2 and kappa_p = 50,
 * kappa_i = 750; the numbers are in src/smooth_steppers.c) while its steps
 * are limited by accuracy, SS_SMOOTH_AUTO_IMPLICIT while they would be
 * limited by stability (stiffness test: h |lambda| at rk8pd's stability
 * boundary on 15 steps, |lambda| by power iteration on the analytic
 * Jacobian, one product a step; back when the implicit steps fall inside
 * the explicit method's stability region).  "auto" is found by
 * ss_smooth_stepper_find but is not among ss_smooth_stepper_names (GSL's
 * eleven); its table entry's type is the explicit one. */
#define SS_SMOOTH_DEFAULT_STEPPER "auto"
#define SS_SMOOTH_AUTO_EXPLICIT "rk8pd"
#define SS_SMOOTH_AUTO_IMPLICIT "bsimp"
/* Re-integration for events and samples when the main stepper is explicit,
 * and when it is implicit; see smooth_steppers.c. */
#define SS_SMOOTH_DEFAULT_POLISHER "rk8pd"
#define SS_SMOOTH_DEFAULT_POLISHER_IMPLICIT "bsimp"

/* Table entry for a name, NULL when unknown. */
const ss_smooth_stepper *ss_smooth_stepper_find(const char *name);
/* The names, in table order, NULL-terminated. */
const char *const *ss_smooth_stepper_names(void);

/* ---- 3. Running -------------------------------------------------------- */

#define SS_SMOOTH_EPS_STICK_AUTO (-1.0)    /* eps_stick = v* of (6) */
#define SS_SMOOTH_EPS_STICK_FALLBACK 1e-3  /* when (6) has no maximum */

typedef enum ss_smooth_event_kind {
    SS_SMOOTH_REVERSAL = 0,  /* theta_dot = 0 */
    SS_SMOOTH_THRESHOLD = 1  /* |theta_dot| = eps_stick: a phase change */
} ss_smooth_event_kind;

typedef struct ss_smooth_event {
    double t;                  /* located time */
    ss_smooth_event_kind kind;
    double level;              /* 0, +eps_stick or -eps_stick */
    int direction;             /* +1 theta_dot rising through level, -1 */
    ss_phase_kind from, to;    /* phases just before and just after */
    double u;                  /* transmitted torque at t, eq. (4) */
    double x[4];               /* absolute state at t */
} ss_smooth_event;

/* Callbacks.  A non-zero return stops the run; ss_smooth_run then returns
 * that value, with result->t, result->x the callback's time and state. */
typedef int (*ss_smooth_sample_fn)(double t, const double x[4],
                                   ss_phase_kind phase, void *ctx);
typedef int (*ss_smooth_event_fn)(const ss_smooth_event *ev, void *ctx);
/* Progress: the time reached and the statistics so far; a non-zero return
 * stops the run as a callback's does.  It may print; the library never. */
struct ss_smooth_stats;
typedef int (*ss_smooth_progress_fn)(double t, double t_end,
                                     const struct ss_smooth_stats *s,
                                     void *ctx);

typedef struct ss_smooth_options {
    const char *stepper;         /* NULL: SS_SMOOTH_DEFAULT_STEPPER */
    double rtol, atol;           /* error per step on y: |err_i| <=
                                    atol + rtol |y_i| (GSL's y control);
                                    rtol = 0 or in [1e-15, 1) */
    double h0;                   /* first step; 0: estimated (Hairer) */
    double hmin;                 /* accepted steps shorter than this (other
                                    than the last, clipped to t_end) fail
                                    with SS_ESTEP; 0: no limit */
    double hmax;                 /* largest step; 0: no limit */
    unsigned long max_steps;     /* 0: no limit */
    double dt_out;               /* samples at t0 + k dt_out and at t_end;
                                    0: at t0 and at every step end */
    double eps_stick;            /* >= 0, or SS_SMOOTH_EPS_STICK_AUTO;
                                    0: no quasi-stick, only reversals */
    double event_rtol;           /* event time bracket, [1e-15, 1e-3] */
    const char *polisher;        /* NULL: SS_SMOOTH_DEFAULT_POLISHER, or
                                    .._IMPLICIT for an implicit stepper */
    ss_smooth_sample_fn on_sample;  /* NULL: no samples */
    ss_smooth_event_fn on_event;    /* NULL: no event location */
    void *ctx;                      /* passed to both callbacks */
    volatile sig_atomic_t *stop;    /* non-NULL: SS_EINTERRUPT once *stop */
    int report_reversals;        /* eps_stick > 0: also report theta_dot =
                                    0 crossings (stick -> stick, with
                                    hysteresis); 0: phase changes only */
    ss_smooth_progress_fn on_progress; /* NULL: none; else called about
                                    every progress_steps steps, and every
                                    4096 steps of an event's
                                    re-integration */
    unsigned long progress_steps;   /* 0: 1000 */
} ss_smooth_options;

/* rtol = atol = 1e-8, every other field 0 / NULL, eps_stick AUTO,
 * event_rtol = 1e-12. */
void ss_smooth_options_default(ss_smooth_options *o);

/* Work statistics, counted by wrapping the callbacks given to GSL. */
typedef struct ss_smooth_stats {
    unsigned long steps;         /* accepted steps */
    unsigned long rejected;      /* rejected attempts (error test or
                                    stepper failure; GSL's failed_steps) */
    unsigned long rhs_evals;     /* right-hand sides, main integration */
    unsigned long jac_evals;     /* Jacobians, main integration */
    unsigned long event_evals;   /* event-function evaluations (step ends,
                                    extremum searches,
                                    Hermite checks, root-finder trials) */
    unsigned long root_iters;    /* Brent iterations */
    unsigned long events;        /* events reported */
    unsigned long samples;       /* samples reported */
    unsigned long aux_rhs_evals; /* right-hand sides for re-integration,
                                    accelerations and the first step */
    unsigned long aux_jac_evals; /* Jacobians for re-integration */
    /* stepper "auto" only (0 otherwise): */
    unsigned long implicit_steps; /* accepted steps of the implicit one */
    unsigned long to_implicit;    /* switches explicit -> implicit */
    unsigned long to_explicit;    /* switches implicit -> explicit */
} ss_smooth_stats;

typedef struct ss_smooth_result {
    double t;                 /* t_end, or the last good time */
    double x[4];              /* absolute state at t */
    ss_phase_kind phase;      /* phase of x */
    double h;                 /* last step size tried */
    double eps_stick;         /* threshold used */
    ss_smooth_stats stats;
} ss_smooth_result;

/* Integrate from (t0, x0) to t_end > t0 (t_end = t0 returns at once).
 * opt NULL: defaults.  result may be NULL.  Returns SS_OK, a callback's
 * non-zero value, SS_EINVAL for invalid input, or a failure listed at the
 * top of this file. */
int ss_smooth_run(const ss_params *p, double t0, const double x0[4],
                  double t_end, const ss_smooth_options *opt,
                  ss_smooth_result *result, ss_error *err);

/* Phase of an absolute state for a threshold eps >= 0. */
ss_phase_kind ss_smooth_classify(const double x[4], double eps_stick);

#ifdef __cplusplus
}
#endif
#endif
