/* stickslip/continuation.h: pseudo-arclength continuation of limit cycles
 * (fixed points of a section map P(x; mu)) in one parameter, through folds,
 * with detection and localisation of special points.
 *
 * The problem is a section map of dimension n <= 4 given by a callback; the
 * piecewise model provides one (ss_pw_cycle_map_init), the smooth model
 * another.  Unknowns Z = (x, mu); F(Z) = P(x; mu) - x.  Each step predicts
 * along the tangent (the null vector of [DP - I | dF/dmu]) and corrects by
 * Newton on [F; T.(Z - Z_pred)] = 0; the step adapts to the corrector's
 * work.  dF/dmu is a central difference of P (the state Jacobian DP is the
 * model's own, analytic for the piecewise model).
 *
 * Special points, localised in arclength to 1e-10 of the step (GSL's Brent
 * solver on the smooth test functions, bisection for a sequence change):
 *   fold             the tangent's mu component changes sign
 *   period-doubling  det(DP + I) changes sign (a multiplier crosses -1)
 *   torus            a complex pair crosses the unit circle (Neimark-Sacker)
 *   sequence-change  the phase sequence of the cycle changes
 *   grazing          ... because theta_dot grazes 0 inside a slip phase;
 *                    and the end of a branch at an existence boundary (a
 *                    slip phase's end turns tangent to theta_dot = 0: |u|
 *                    at the rule's limit there, theta'' = 0) or
 *                    at an interior grazing (theta_dot dips to 0 inside a
 *                    slip phase, |u| rises to W S_f inside a stick, a
 *                    stick's release turns tangent: the cycle jumps there,
 *                    SS_NEVER with the monitor's value)
 */
#ifndef STICKSLIP_CONTINUATION_H
#define STICKSLIP_CONTINUATION_H

#include <signal.h>
#include "orbit.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SS_CONT_NMAX 4

/* The default guard on a branch's regular points: branches end on their
 * own (the interval's end, an existence boundary, a stall); this bounds
 * only a run that would not. */
#define SS_CONT_MAX_POINTS 2000

/* Why a branch stalls, as the model explains it: the grazing its
 * monitors see (ss_cont_point.monitor is indexed by these). */
typedef enum ss_stall {
    SS_STALL_NONE = 0,      /* nothing the model watches */
    SS_STALL_SLIP_DIP,      /* theta_dot dips to 0 inside a slip phase */
    SS_STALL_SLIP_END,      /* a slip's end turns tangent to theta_dot = 0 */
    SS_STALL_RELEASE,       /* a stick's release turns tangent */
    SS_STALL_STICK_MARGIN,  /* |u| rises to W S_f inside a stick */
    SS_STALL_RULE_LIMIT,    /* a slip ends at the rule's |u| limit */
    SS_STALL_SHOOTING       /* multipliers too large for single shooting:
                             * the section map is too nonlinear for Newton */
} ss_stall;

#define SS_CONT_NMON 6

typedef struct ss_cont_point {
    double param;
    double x[SS_CONT_NMAX];
    double period, stick_duration, max_theta_dot;
    int nmult;
    double mult_re[SS_CONT_NMAX], mult_im[SS_CONT_NMAX];
    int trivial[SS_CONT_NMAX];
    double max_abs_multiplier;        /* over the non-trivial ones */
    int stable;
    char sequence[SS_SEQ_TEXT_MAX];
    /* the model's own monitors, by the stall each watches (the
     * piecewise model's: its return's margins, ss_return; the smooth
     * model's: the slip dip only; 0: none), read by its map's watch */
    double monitor[SS_CONT_NMON];
    const char *label;                /* NULL, or the special point's type */
} ss_cont_point;

/* The section map: P(x; mu) into Px, DP (n x n row-major, NULL when not
 * wanted), and the cycle's description into info (may be NULL).  Where
 * it returns SS_NEVER (no cycle of this kind at mu) it may name why in
 * info->label, which then labels the branch's end there: "hopf", the
 * cycle has shrunk onto the equilibrium (the smooth model's map); NULL,
 * a grazing (the piecewise model's). */
typedef int (*ss_cycle_map_fn)(void *ctx, double mu, const double *x,
                               double *Px, double *DP, ss_cont_point *info,
                               ss_error *err);

/* The grazing monitors of the cycle through x at mu, refined, into
 * info->monitor.  They cost as much again as the map, so the
 * continuation asks for them only where it reads them: where its
 * corrector stalls or creeps (steps near the smallest), and at a
 * sequence change. */
typedef int (*ss_cycle_monitor_fn)(void *ctx, double mu, const double *x,
                                   ss_cont_point *info, ss_error *err);

/* How a map's monitors are read: the grazing within reach at q (the
 * first of slip dip, slip end, release, stick margin, rule limit within
 * 1e-4 of its scale; SS_STALL_NONE), a step from a to b over a tangency
 * the monitors saw coming, a sequence change that is a grazing, and what
 * happens beyond a stall k (a sentence, into buf). */
typedef struct ss_cont_watch {
    ss_stall (*stall)(const ss_cont_point *q);
    int (*crossed)(const ss_cont_point *a, const ss_cont_point *b);
    int (*seq_grazing)(const ss_cont_point *a, const ss_cont_point *sp);
    void (*describe)(const ss_cont_point *q, ss_stall k, char *buf,
                     size_t n);
} ss_cont_watch;

/* The grazing monitors' reading (cycle_piecewise.c): the piecewise
 * map's, and the smooth map's for its slip dip. */
extern const ss_cont_watch ss_grazing_watch;

typedef struct ss_cycle_map {
    int n;
    ss_cycle_map_fn eval;
    void *ctx;
    ss_cycle_monitor_fn monitor;   /* NULL: the map's own values stand */
    const ss_cont_watch *watch;    /* NULL: no monitors */
    int exact;                /* 1: the map's values are exact to rounding
                               * (the closed form), so that difference
                               * quotients in mu may be short; 0: they
                               * carry an integrator's error */
} ss_cycle_map;

typedef struct ss_cont_opts {
    double from, to;          /* the branch heads from `from` toward `to` */
    int max_points;           /* regular points at most, a guard (0:
                               * SS_CONT_MAX_POINTS) */
    double h0, hmin, hmax;    /* arclength steps in scaled units (0: default) */
    volatile sig_atomic_t *stop;  /* set asynchronously to stop cleanly */
    /* called for every point (special ones with label set) as computed;
     * a non-zero return stops the continuation */
    int (*on_point)(const ss_cont_point *pt, void *ctx);
    void *cb_ctx;
} ss_cont_opts;

typedef struct ss_cont_result {
    ss_cont_point *points;    /* regular and special, in branch order */
    size_t npoints, cap;
    size_t nspecial;
    int stop_reason;          /* SS_OK: left [from, to]; SS_HORIZON: max
                               * points; SS_EINTERRUPT; or a failure */
} ss_cont_result;

/* Continue from a cycle x0 at mu0 (a fixed point of P(.; mu0)):
 * ss_cont_begin, then ss_cont_run. */
int ss_continue_cycles(const ss_cycle_map *map, const double *x0, double mu0,
                       const ss_cont_opts *opts, ss_cont_result *res,
                       ss_error *err);
void ss_cont_result_free(ss_cont_result *res);

/* ---- the continuation in pieces ----------------------------------------
 * The branch as the continuation holds it between steps, so that a caller
 * can step it, look at it, and resume it.  Unknowns Z = (x, mu / scale),
 * scale = ss_cont_scale(from, to, mu0); arclength steps are in Z. */

typedef struct ss_cont_node {
    double Z[SS_CONT_NMAX + 1];          /* x (n), then mu / scale */
    double T[SS_CONT_NMAX + 1];          /* unit tangent, the way the
                                          * branch goes */
    double DP[SS_CONT_NMAX * SS_CONT_NMAX];  /* the map's Jacobian */
    ss_cont_point info;                  /* the cycle there */
} ss_cont_node;

typedef struct ss_cont_state {
    const ss_cycle_map *map;
    int n;                    /* section dimension */
    double scale;             /* mu = scale Z[n] */
    double lo, hi;            /* [from, to] ordered */
    double h, hmin, hmax;     /* the next step and its bounds */
    int regular, max_points;  /* regular points so far, and at most */
    int iters;                /* the corrector's iterations at `at` */
    int creep;                /* steps in a row that were very short */
    ss_cont_node at;          /* the last regular point */
    int landing;              /* resumed toward a branch end that the step
                               * landed on: the next step lands there */
    double land;              /* that end */
} ss_cont_state;

/* The scale of mu: a tenth of the interval, at least 1e-6 of mu0. */
double ss_cont_scale(double from, double to, double mu0);

/* The first point, corrected at fixed mu0, its tangent toward `to`;
 * emitted (opts->on_point, res).  res is initialised. */
int ss_cont_begin(const ss_cycle_map *map, const double *x0, double mu0,
                  const ss_cont_opts *opts, ss_cont_state *s,
                  ss_cont_result *res, ss_error *err);

/* One step: the special points on it and the next regular point, emitted.
 * *done = 1 when the branch has ended instead (res->stop_reason; the
 * return value as ss_continue_cycles's). */
int ss_cont_step(ss_cont_state *s, const ss_cont_opts *opts,
                 ss_cont_result *res, int *done, ss_error *err);

/* Steps until the branch ends. */
int ss_cont_run(ss_cont_state *s, const ss_cont_opts *opts,
                ss_cont_result *res, ss_error *err);

/* Resume a branch whose last two regular points were a = (xa, mua) and b
 * = (xb, mub), b the `regular`-th: the state at a (corrected again, not
 * emitted) with the very step that led from a to b, h = T_a . (Z_b - Z_a),
 * and its direction of travel (past a fold, toward `from`), so that the
 * next step recomputes b and the steps go on as an uninterrupted run's.
 * res is initialised. */
int ss_cont_resume(const ss_cycle_map *map, const double *xa, double mua,
                   const double *xb, double mub, int regular,
                   const ss_cont_opts *opts, ss_cont_state *s,
                   ss_cont_result *res, ss_error *err);

/* Piecewise model's section map (returnmap.h) with parameter `name`. */
typedef struct ss_pw_cycle_ctx {
    ss_params base;
    ss_rule rule;
    int index;                /* parameter index (ss_param_index) */
    int m;                    /* returns per cycle */
    double max_period;        /* bound on a return's duration (no stick
                               * onset within it: no cycle); raised to ten
                               * times the period of every cycle the map
                               * meets */
    double ki_ref;            /* > 0: the map in kappa_i, in the frame
                               * that stays finite as kappa_i -> 0 (see
                               * ss_pw_cycle_section_state); kappa_i at
                               * map_init.  0: the section state itself */
    ss_piecewise *solver;     /* the closed form's solver, allocated at the
                               * first evaluation and moved to each
                               * evaluation's parameters
                               * (ss_piecewise_set_params): owned, freed by
                               * ss_pw_cycle_ctx_release; so one context
                               * serves one thread at a time */
} ss_pw_cycle_ctx;

int ss_pw_cycle_map_init(ss_cycle_map *map, ss_pw_cycle_ctx *ctx,
                         const ss_params *p, ss_rule rule, const char *name,
                         ss_error *err);
/* Frees the context's solver (the map can be evaluated again: it then
 * allocates another). */
void ss_pw_cycle_ctx_release(ss_pw_cycle_ctx *ctx);

/* The map in kappa_i (issue 23.5).  A cycle's section point has alpha -
 * Omega_0 t of order -(mean torque) / kappa_i (the integral action's
 * steady lag), which diverges as kappa_i -> 0, so that a branch in the
 * section state crawls and never reaches 0.  Its coordinates are instead
 *     y1 = (kappa_i / c) x1,  y2 = x2,  y3 = x3 - x1 + y1,
 * x = (alpha - Omega_0 t, alpha_dot, theta - Omega_0 t) at the section and
 * c = ki_ref, kappa_i at map_init (y = x there): y1 is -(the integral
 * torque at the section) / c, y3 - y1 = theta - alpha.  Both stay finite,
 * and so does the residual
 *     F = (R1, R2, R3 - (1 - kappa_i / c) R1),  R = P(x) - x,
 * whose zeros are the cycles (R1 = 0 is the mean-speed condition, the
 * integral torque's own return divided by kappa_i).  The map returns
 * y + F and its Jacobian; the multipliers in info are the section map's
 * own.  At kappa_i = 0 the integrator holds its torque I = -c y1: the
 * model is that with kappa_i = 0 and Omega_0' = Omega_0 + I / kappa_p
 * (kappa_p (Omega_0 - alpha_dot) + I = kappa_p (Omega_0' - alpha_dot)),
 * and the branch's end there is the cycle of that model whose mean speed
 * is Omega_0, I the mean torque.  (Not the cycle of the kappa_i = 0 model
 * with its own Omega_0, whose integrator holds 0 and whose mean speed
 * falls short of Omega_0 by the mean torque over kappa_p.)
 *
 * The parameter set and section state (x, for a model whose kappa_i =
 * mu; at mu = 0 with Omega_0' and x1 = 0) of the point y at mu, for a map
 * of ki_ref c made from base.  SS_EDOMAIN where mu = 0 has no drive
 * (kappa_p = 0) or Omega_0' <= 0. */
int ss_pw_cycle_section_state(const ss_params *base, double c, double mu,
                              const double y[3], ss_params *p, double x[3],
                              ss_error *err);

/* Whether map is the piecewise map in that frame: its values are y + F, a
 * residual, not P, so that it cannot be composed (ss_cycle_map_doubled
 * refuses it). */
int ss_pw_cycle_map_is_frame(const ss_cycle_map *map);

#ifdef __cplusplus
}
#endif
#endif
