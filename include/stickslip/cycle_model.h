/* stickslip/cycle_model.h: the models of limit cycles as a table of types,
 * as GSL's stepper types: each entry says how its cycles are found (from
 * the attractor, by Newton from a guess), iterated (the section's
 * returns), continued (its section map for ss_continue_cycles, or its own
 * driver), bounded (the longest return looked for) and how a stalled
 * branch is explained.  The CLI's orbit, poincare and continue and the
 * shell choose an entry by name and call through it; a model is added as
 * an entry, not as branches on a flag.
 *
 *   ss_cycle_piecewise  the exact return map at stick onset (returnmap.h,
 *                       orbit.h): section (alpha - Omega_0 t, alpha_dot,
 *                       theta - Omega_0 t) at theta_dot = 0
 *   ss_cycle_smooth     the smooth model's section map by the variational
 *                       equations (smooth_cycles.h): section (p, p', q) at
 *                       theta_dot = Omega_0 crossed upward
 */
#ifndef STICKSLIP_CYCLE_MODEL_H
#define STICKSLIP_CYCLE_MODEL_H

#include "smooth_cycles.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The longest return a cycle search looks for by default (s). */
#define SS_MAX_PERIOD 1e4

/* One limit cycle, whichever model found it. */
typedef struct ss_cycle {
    int n;                          /* section dimension */
    double x[SS_CONT_NMAX];         /* the fixed point, the model's section
                                     * coordinates */
    int m;                          /* returns per cycle */
    double period;                  /* total time of the m returns */
    double stick_duration;          /* stick (quasi-stick) time per cycle */
    double max_theta_dot;
    int nphases;                    /* phases per cycle, all m legs */
    ss_phase_kind seq[SS_SEQ_MAX];
    int nmult;                      /* Floquet multipliers (of the section
                                     * map: the flow's 1 is not among them) */
    double mult_re[SS_CONT_NMAX], mult_im[SS_CONT_NMAX];
    int trivial[SS_CONT_NMAX];      /* 1: exactly 0 by the model (a stick
                                     * phase collapses a direction) */
    double max_abs_multiplier;      /* over the non-trivial ones */
    int stable;                     /* every non-trivial |multiplier| < 1 */
    int iterations;                 /* Newton's */
    double residual;                /* |P(x) - x| at the end */
} ss_cycle;

/* The settings a model reads (each takes those that apply to it). */
typedef struct ss_cycle_model_opts {
    ss_rule rule;           /* piecewise: the stick rule */
    int skip;               /* piecewise: transient stick onsets (20) */
    int m;                  /* piecewise: returns per cycle (1) */
    double t_skip;          /* smooth: transient seconds (300) */
    double rtol, atol;      /* smooth: integration tolerances (0: 1e-11) */
    double eps_stick;       /* smooth: quasi-stick threshold (0: auto) */
    double max_period;      /* the longest return (0: the model's) */
    /* collocation (ss_cycle_collocation): mesh intervals and Gauss points
     * (0: 100 and 4), Newton's tolerance (0: 1e-10), the mesh's error
     * estimate above which NTST is raised (0: 1e-3, < 0: NTST fixed) */
    int ntst, ncol;
    double bvp_tol, mesh_tol;
    /* a stop flag (SS_EINTERRUPT once set: the smooth model's long flows
     * of from_attractor, newton, returns and hopf_start, collocation's
     * from_attractor and its branch's start (which hears the branch's own
     * flag where it has one) between Newton's passes too, and the
     * piecewise model's returns between two and its from_attractor's
     * transient at every event) and a progress call (smooth: the flow's
     * time, its bound and steps; piecewise: from_attractor's transient,
     * every 256 events, its time, horizon and stick onsets; non-zero stops
     * it); not for map_init's map: the continuation keeps its own stop
     * flag */
    volatile sig_atomic_t *stop;
    int (*on_progress)(double t, double t_max, unsigned long steps,
                       void *ctx);
    void *progress_ctx;
} ss_cycle_model_opts;

/* Defaults: rule paper, skip 20, m 1, t_skip 300, the rest 0. */
void ss_cycle_model_opts_default(ss_cycle_model_opts *o);

/* A section map of some model in some parameter, where it lives: what
 * ss_continue_cycles is handed (map), the model's context behind it, and
 * the model itself.  Must stay where it is while map is used. */
typedef struct ss_cycle_ctx {
    const struct ss_cycle_model *model;
    ss_cycle_map map;
    union {
        ss_pw_cycle_ctx pw;
        ss_smooth_cycle_ctx sm;
    } u;
} ss_cycle_ctx;

/* One return of the section, as poincare prints it: the return's index,
 * its time, the stick duration that begins there and the section state
 * in the absolute frame's terms (alpha - Omega_0 t, alpha_dot,
 * theta - Omega_0 t). */
typedef int (*ss_section_fn)(long n, double t, double tau,
                             const double xs[3], void *ctx);

/* Where a branch of a model's own driver (ss_cycle_model.cont) is taken
 * up again from what a table or a session keeps of it: rows (parameter,
 * section state x1..xn as `continue` prints them), not the driver's
 * state.  b is the point to go on from; a, the regular point before it
 * (have_a), orients the branch: it goes on from b the way it went from a
 * (past a fold, away from it); without a, toward co->to.  T0, mu0: the
 * branch's first point's period and parameter, which scale the driver's
 * norm as they did (0: b's).  regular: the regular points the branch
 * has, b the last (co->max_points counts them).  Tb: b's period as the
 * table has it (0: not checked).  emit: b is the new branch's first point
 * (the shell's `from LABEL`); 0: a resume, b is in the table and not
 * emitted again.  kind: what b is, "fold" (solved on the hyperplane
 * across the branch, not at fixed mu, where Newton is singular; needs a),
 * "hopf" (the branch starts at the Hopf point near b from its critical
 * mode, as --start hopf), NULL (a regular point, a torus point).
 * along: the branch's parameter, of which mub and mua are values, where
 * the new branch is continued in another (the name resume is given, from
 * its value in p); NULL: the same.  In another parameter the new branch
 * starts at b's cycle (at a fold solved first in `along`, from a) or at
 * the Hopf point, toward co->to, as a new branch (emit).  Where the new
 * branch leaves b with its parameter at rest (from a Hopf point; from a
 * fold in another parameter, a fold there too) it lies on one side of b,
 * found by two points first: a co->to on the other side is SS_EINVAL,
 * named. */
typedef struct ss_cycle_restart {
    const char *along;
    double mub, xb[SS_CONT_NMAX], Tb;
    int have_a;
    double mua, xa[SS_CONT_NMAX];
    double T0, mu0;
    int regular;
    int emit;
    const char *kind;
} ss_cycle_restart;

typedef struct ss_cycle_model {
    const char *name;       /* "piecewise", "smooth" */
    int n;                  /* section dimension */
    int max_returns;        /* returns per cycle it can compose (m) */
    int exact;              /* its map's values are exact to rounding (a
                             * closed form), not an integrator's */
    double max_period;      /* default bound on a return (s) */
    /* the attracting cycle reached from the absolute state x0 at t = 0 */
    int (*from_attractor)(const ss_params *p, const ss_cycle_model_opts *o,
                          const double x0[4], ss_cycle *c, ss_error *err);
    /* the cycle through x0, an absolute state on it at t = 0 (a start
     * found by simulation: ss_opmap_point.start) */
    int (*through)(const ss_params *p, const ss_cycle_model_opts *o,
                   const double x0[4], ss_cycle *c, ss_error *err);
    /* Newton from a guess (the model's section coordinates) */
    int (*newton)(const ss_params *p, const ss_cycle_model_opts *o,
                  const double *guess, ss_cycle *c, ss_error *err);
    /* the returns to the section from x0: up to nret calls of fn; SS_NEVER
     * when the motion settles (no further return) */
    int (*returns)(const ss_params *p, const ss_cycle_model_opts *o,
                   const double x0[4], long nret, ss_section_fn fn,
                   void *ctx, long *count, ss_error *err);
    /* the section map in `name` (ctx->map, ctx->u) */
    int (*map_init)(ss_cycle_ctx *ctx, const ss_params *p, const char *name,
                    const ss_cycle_model_opts *o, ss_error *err);
    /* frees what map_init's context holds (NULL: nothing) */
    void (*release)(ss_cycle_ctx *ctx);
    /* the bound on a return behind ctx's map, read and raised */
    double (*bound)(const ss_cycle_ctx *ctx);
    void (*set_bound)(ss_cycle_ctx *ctx, double max_period);
    /* the section state as the absolute frame has it (alpha - Omega_0 t,
     * alpha_dot, theta - Omega_0 t), and back */
    void (*to_state)(const ss_params *p, const double *x, double out[3]);
    void (*from_state)(const ss_params *p, const double in[3], double *x);
    /* why a branch stalled at q (its monitors, refined) */
    ss_stall (*explain)(const ss_cont_point *q);
    /* a model whose continuation is its own driver (collocation): the
     * branch from its own start, the cycle reached from the absolute
     * state x0 after o->t_skip seconds (at name = co->from) or, with hopf,
     * the one born at the first Hopf point on [co->from, co->to]; NULL:
     * ss_continue_cycles over map_init's map from a cycle found first */
    int (*cont)(const ss_params *p, const ss_cycle_model_opts *o,
                const char *name, const double x0[4], int hopf,
                const ss_cont_opts *co, ss_cont_result *res, ss_error *err);
    /* the branch of cont taken up again at a point of it (a resumed
     * table, a labelled point): b re-solved from its section state by a
     * short integration and Newton, then continued as r says; NULL: the
     * model's branches are continued on its section map instead
     * (ss_cont_resume).  SS_EINVAL where b is not a cycle of p (other
     * parameters than the table's) */
    int (*resume)(const ss_params *p, const ss_cycle_model_opts *o,
                  const char *name, const ss_cycle_restart *r,
                  const ss_cont_opts *co, ss_cont_result *res,
                  ss_error *err);
    /* the steady rotation's branch and its Hopf points (smooth_hopf.c);
     * NULL: the model's steady rotation is always stable (piecewise) */
    int (*equilibrium_sweep)(const ss_params *p, const char *name,
                             double from, double to, int npoints,
                             ss_smooth_equilibrium_fn on_point, void *ctx,
                             ss_smooth_hopf *hopf, int nhopf_max, int *nhopf,
                             ss_error *err);
    /* the cycle born at the first Hopf point in [from, to]: its parameter
     * value *mu and the cycle there */
    int (*hopf_start)(const ss_params *p, const ss_cycle_model_opts *o,
                      const char *name, double from, double to,
                      ss_smooth_hopf *h, double *mu, ss_cycle *c,
                      ss_error *err);
    const char *settled;    /* what poincare says when the motion settles */
    const char *no_cycle;   /* what orbit adds when from_attractor finds
                             * the motion settled (SS_NEVER), or NULL */
} ss_cycle_model;

/* ss_cycle_collocation: the smooth model's cycles as a periodic
 * boundary-value problem (bvp.h, smooth_bvp.h): orthogonal collocation,
 * its own continuation driver; section, returns and Newton from a guess
 * as ss_cycle_smooth's. */
extern const ss_cycle_model ss_cycle_piecewise_type, ss_cycle_smooth_type,
    ss_cycle_collocation_type;
#define ss_cycle_piecewise (&ss_cycle_piecewise_type)
#define ss_cycle_smooth (&ss_cycle_smooth_type)
#define ss_cycle_collocation (&ss_cycle_collocation_type)

/* Frees what ctx's map_init allocated (ss_cycle_model.release); ctx can
 * be initialised again.  Every ctx that map_init filled must be released. */
void ss_cycle_ctx_release(ss_cycle_ctx *ctx);

/* Every model, NULL-terminated; by name (NULL when unknown). */
extern const ss_cycle_model *const ss_cycle_models[];
const ss_cycle_model *ss_cycle_model_find(const char *name);
/* The section-map entry of a friction model: ss_cycle_piecewise or
 * ss_cycle_smooth (shooting); NULL for a value outside the enum. */
const ss_cycle_model *ss_cycle_model_of(ss_model model);

/* The branch of cycles of model m in `name` from the cycle `start` at
 * mu0: ss_continue_cycles over its section map with the bound raised to
 * ten periods of the start (a model with its own driver, cont, is
 * continued by that from its own start instead). */
int ss_cycle_continue(const ss_cycle_model *m, const ss_params *p,
                      const ss_cycle_model_opts *o, const char *name,
                      const ss_cycle *start, double mu0,
                      const ss_cont_opts *co, ss_cont_result *res,
                      ss_error *err);

/* The multipliers of an n x n section Jacobian DP (row-major) into c:
 * with `trivial`, the smallest in modulus is marked trivial (the
 * piecewise model's exact 0) and LAPACK's order kept; without, ordered by
 * modulus, descending.  Sets max_abs_multiplier and stable. */
int ss_cycle_multipliers(const double *DP, int n, int trivial, ss_cycle *c,
                         ss_error *err);

/* A phase sequence as text, "stick slip+" (buf of size bytes; whole in
 * SS_SEQ_TEXT_MAX). */
const char *ss_phases_text(const ss_phase_kind *seq, int nphases, char *buf,
                           size_t size);

/* base with parameter `index` set to mu, checked (SS_EINVAL naming it):
 * the start of every section map's evaluation. */
int ss_cycle_params_at(const ss_params *base, int index, double mu,
                       ss_params *p, ss_error *err);

/* The cycle's description into a continuation point (param mu), and
 * back (a point of a section of dimension n, m returns a cycle). */
void ss_cycle_to_point(const ss_cycle *c, double mu, ss_cont_point *pt);
void ss_cycle_from_point(const ss_cont_point *pt, int n, int m, ss_cycle *c);

#ifdef __cplusplus
}
#endif
#endif
