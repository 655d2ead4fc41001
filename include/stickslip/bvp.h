/* stickslip/bvp.h: periodic orbits of an autonomous ODE y' = f(y; mu) as a
 * boundary-value problem, by orthogonal collocation, and their continuation
 * in one parameter.
 *
 * The orbit of period T is u(t) = y(t T) on t in [0, 1]:
 *     u' = T f(u; mu),  u(0) = u(1),  int_0^1 <u - u_ref, u_ref'> dt = 0
 * (the integral phase condition against a reference orbit).  The mesh
 * 0 = t_0 < ... < t_N = 1 carries on each interval a polynomial of degree
 * m (NCOL = m), given by its values at m + 1 equally spaced nodes (shared
 * at the mesh points), collocated at the m Gauss-Legendre points.  Newton's
 * system is almost block diagonal: it is solved by condensation of
 * parameters (each interval's interior unknowns eliminated from its block
 * by Gaussian elimination with partial pivoting, as AUTO-07p's), then by
 * eliminating the mesh-point unknowns one after the other, each from the
 * two blocks that hold it, down to a
 * pencil (P, Q) in u(0) and u(1): the Floquet multipliers are its
 * generalised eigenvalues (LAPACK dggev), the eigenvalues of -Q^-1 P
 * without forming that product, so that moduli of 1e6 and more keep their
 * digits.  The mesh is adapted to equidistribute |u^(m+1)|^(1/(m+1)), the
 * (m+1)-th derivative estimated from the jumps of the piecewise constant
 * m-th derivative between neighbouring intervals (as AUTO-07p's IAD).
 *
 * The continuation (bvp_cont.c) is pseudo-arclength in (u, T, mu), with the
 * phase condition against the previous point, the step adapted to the
 * corrector's work and to the tangent's turn; folds (the tangent's mu
 * component changes sign), period doubling (a multiplier crosses -1) and
 * torus points (a complex pair crosses the unit circle) are located by
 * Brent's method in arclength; a branch that shrinks onto an equilibrium
 * ends there, labelled "hopf"; the last step lands exactly on the end of
 * [from, to] (or of the parameter's domain).  Points go out as
 * ss_cont_point records, so that callers print them as any branch.
 */
#ifndef STICKSLIP_BVP_H
#define STICKSLIP_BVP_H

#include "continuation.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SS_BVP_NMAX 8          /* state dimension at most */
#define SS_BVP_NCOL_MAX 7
#define SS_BVP_DEFAULT_NTST 100
#define SS_BVP_DEFAULT_NCOL 4
#define SS_BVP_DEFAULT_TOL 1e-10
#define SS_BVP_DEFAULT_MESH_TOL 1e-3

/* The ODE.  rhs: f(y; mu); jac: df/dy (n x n row-major) and, if dfdmu is
 * not NULL, df/dmu.  Non-zero return: a failure (status code). */
typedef struct ss_bvp_system {
    int n;
    int (*rhs)(void *ctx, double mu, const double *y, double *f);
    int (*jac)(void *ctx, double mu, const double *y, double *dfdy,
               double *dfdmu);
    void *ctx;
} ss_bvp_system;

typedef struct ss_bvp_orbit {
    int n, ntst, ncol;
    double *mesh;      /* ntst + 1 points, mesh[0] = 0, mesh[ntst] = 1 */
    double *u;         /* (ntst ncol + 1) n values; node j ncol + k at
                          t_j + k (t_{j+1} - t_j) / ncol; the last = the
                          first */
    double T, mu;
} ss_bvp_orbit;

typedef struct ss_bvp_opts {
    int ntst;          /* mesh intervals; 0: SS_BVP_DEFAULT_NTST */
    int ncol;          /* collocation points per interval, 1..7; 0: 4 */
    double tol;        /* Newton: max |du| <= tol (1 + max |u|); 0: 1e-10 */
    int newton_max;    /* 0: 12 */
    int adapt_every;   /* continuation: NTST re-estimated (and the mesh
                          adapted) every k points; 0: 3, < 0: never;
                          when > 0, each step's mesh is also
                          re-equidistributed for its prediction */
    double mesh_tol;   /* continuation: NTST raised (up to 16 times ntst)
                          until the local error estimate (D / NTST)^(m+1)
                          is below this; 0: SS_BVP_DEFAULT_MESH_TOL, < 0:
                          NTST fixed */
} ss_bvp_opts;

void ss_bvp_opts_default(ss_bvp_opts *o);

int ss_bvp_orbit_alloc(ss_bvp_orbit *o, int n, int ntst, int ncol);
void ss_bvp_orbit_free(ss_bvp_orbit *o);
int ss_bvp_orbit_copy(ss_bvp_orbit *dst, const ss_bvp_orbit *src);
/* Uniform mesh, u from sample(t, y, ctx) at every node (t in [0, 1]). */
int ss_bvp_orbit_sample(ss_bvp_orbit *o,
                        int (*sample)(double t, double *y, void *ctx),
                        void *ctx);
/* The orbit's polynomial at t in [0, 1] (periodic beyond), into y. */
void ss_bvp_eval(const ss_bvp_orbit *o, double t, double *y);
/* Its derivative du/dt (t on [0, 1]: divide by T for d/dtime). */
void ss_bvp_eval_dt(const ss_bvp_orbit *o, double t, double *dy);

/* Newton at fixed mu: collocation, periodicity and the phase condition
 * against the orbit itself as given.  SS_EMAXITER without convergence. */
int ss_bvp_newton(const ss_bvp_system *sys, const ss_bvp_opts *opts,
                  ss_bvp_orbit *o, int *iterations, ss_error *err);

/* The n Floquet multipliers of the orbit (the linearised collocation
 * system's monodromy, by the pencil of the condensed end blocks), sorted
 * by modulus, descending; *trivial the index of the one closest to 1. */
int ss_bvp_multipliers(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                       double *re, double *im, int *trivial, ss_error *err);
/* The same on a mesh adapted to o itself (o re-converged there by Newton
 * at o->mu; a continuation's point lies on a mesh adapted to an earlier
 * one, which puts its multipliers off by up to 4e-3 relative); o's own
 * where that Newton fails. */
int ss_bvp_multipliers_remeshed(const ss_bvp_system *sys,
                                const ss_bvp_opts *opts,
                                const ss_bvp_orbit *o, double *re,
                                double *im, int *trivial, ss_error *err);

/* A new mesh of ntst intervals (0: the same number) equidistributing the
 * error estimate; u re-interpolated; tan (may be NULL, same mesh as o)
 * re-interpolated with it. */
int ss_bvp_adapt(ss_bvp_orbit *o, int ntst, ss_bvp_orbit *tan);
/* The integral D of the mesh density |u^(m+1)|^(1/(m+1)) (components
 * relative to their ranges): on an equidistributed mesh of N intervals the
 * local error estimate is (D / N)^(m+1) of the range. */
double ss_bvp_mesh_density(const ss_bvp_orbit *o);
/* Interpolate src onto dst's mesh (dst allocated, same n and ncol). */
void ss_bvp_interpolate(const ss_bvp_orbit *src, ss_bvp_orbit *dst);

/* ---- continuation (bvp_cont.c) ----------------------------------------- */

typedef struct ss_bvp_hooks {
    /* fill pt's period-independent description of orbit o (max_theta_dot,
     * stick_duration, sequence, x, ...); param, period and multipliers are
     * the continuation's */
    int (*describe)(void *ctx, const ss_bvp_orbit *o, ss_cont_point *pt,
                    ss_error *err);
    /* a Hopf point near mu (the branch shrank onto the equilibrium there):
     * its parameter and the point to report (may be NULL: extrapolated) */
    int (*hopf)(void *ctx, double mu_near, double *mu_hopf,
                ss_cont_point *pt, ss_error *err);
    void *ctx;
    double mu_min, mu_max;   /* the parameter's domain (-HUGE_VAL,
                                HUGE_VAL: none) */
    ss_bvp_orbit *last;      /* non-NULL: receives the last regular point's
                                orbit (allocated here; the caller frees) */
    /* may be NULL: a step's prediction at mu from the point `from`, into
     * out (allocated with from's NTST, NCOL: its mesh, values, T, mu), for
     * a system whose sharp layers the secant cannot move (a stiff flow);
     * SS_EDOMAIN: the secant predicts this step */
    int (*predict)(void *ctx, double mu, const ss_bvp_orbit *from,
                   ss_bvp_orbit *out, ss_error *err);
} ss_bvp_hooks;

/* Continue the orbit o0 (converged, at o0->mu) from opts->from toward
 * opts->to.  tan0 (may be NULL) is the first tangent: given at a Hopf point
 * (o0 then the equilibrium with T = 2 pi / omega, tan0 the critical mode),
 * where o0 is reported as the branch's first point, labelled "hopf"; NULL:
 * the tangent of o0, oriented toward `to`.  res->stop_reason: SS_OK (the
 * end of [from, to] or of the domain reached, landed on exactly),
 * SS_HORIZON (max_points), SS_EINTERRUPT, SS_NEVER (the branch ended at a
 * Hopf point: err says where), or a failure (steps collapsed: err says
 * where and why). */
int ss_bvp_continue(const ss_bvp_system *sys, const ss_bvp_opts *bopts,
                    const ss_bvp_hooks *hooks, const ss_bvp_orbit *o0,
                    const ss_bvp_orbit *tan0, const ss_cont_opts *opts,
                    ss_cont_result *res, ss_error *err);

/* A branch restarted at a point o0 of it, as a table or a session holds
 * it (a resumed run, the shell's `from LABEL`), without the driver's own
 * state: prev, the branch's point before o0 (converged, any mesh), orients
 * the new branch along the secant prev -> o0, the way the branch went
 * (past a fold, away from it), and its length is the first step; without
 * prev the branch heads toward opts->to.  With solve, o0 is a guess (at a
 * fold, where Newton at fixed mu is singular) corrected first on the
 * hyperplane through it orthogonal to that secant (prev required).
 * at_fold: o0 is a fold, whose tangent's mu component is nought (so that
 * the first step does not find it again).  T0 and mu0 are the branch's
 * first point's period and parameter, which scale its norm (0: o0's).
 * regular: the regular points the branch has, o0 the last (max_points
 * counts them).  emit: o0 is the new branch's first point (emitted,
 * unlabelled); else it is not emitted (a resume: it is in the table
 * already), and a restart at the end of [from, to] heading out of it ends
 * at once (SS_OK, no points). */
typedef struct ss_bvp_restart {
    const ss_bvp_orbit *prev;
    int solve, at_fold;
    double T0, mu0;
    int regular;
    int emit;
} ss_bvp_restart;

int ss_bvp_continue_restart(const ss_bvp_system *sys,
                            const ss_bvp_opts *bopts,
                            const ss_bvp_hooks *hooks, const ss_bvp_orbit *o0,
                            const ss_bvp_restart *rs,
                            const ss_cont_opts *opts, ss_cont_result *res,
                            ss_error *err);

/* ---- internals shared by the bvp_*.c files ------------------------------ */

/* Linearised collocation system at o: np = 1 (T free, mu fixed) or 2 (T,
 * mu), nb = np border rows brow[b] (length ntst ncol n + np, coefficients
 * of the distinct nodes and of the parameters) with right-hand sides
 * brhs[b].  with_residual: the collocation rows' right-hand side is minus
 * their residual (Newton), else 0 (tangent).  The solution into delta
 * (ntst ncol n + np); P, Q (n x n, may be NULL): the condensed end blocks;
 * *rnorm (may be NULL) the collocation residual's max norm. */
int ss__bvp_solve(const ss_bvp_system *sys, const ss_bvp_orbit *o, int np,
                  const double *brow, const double *brhs, int with_residual,
                  double *delta, double *P, double *Q, double *rnorm,
                  ss_error *err);
/* The same, its factorisation kept in L (ss__bvp_lu_new; reused across
 * calls, grown as needed) for ss__bvp_resolve. */
typedef struct ss__bvp_lu ss__bvp_lu;
ss__bvp_lu *ss__bvp_lu_new(void);
void ss__bvp_lu_free(ss__bvp_lu *L);
int ss__bvp_solve_lu(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                     int np, const double *brow, const double *brhs,
                     int with_residual, double *delta, double *P, double *Q,
                     double *rnorm, ss__bvp_lu *L, ss_error *err);
/* A chord step: the system last factorised in L (its Jacobian and border
 * rows) with the right-hand side of o (same mesh): minus its collocation
 * residual, and brhs for the border rows. */
int ss__bvp_resolve(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                    ss__bvp_lu *L, const double *brhs, double *delta,
                    ss_error *err);
/* Gauss-Legendre points and weights on [0, 1], Lagrange basis values and
 * derivatives (d/ds, s in [0, 1]) at them for m + 1 equispaced nodes. */
typedef struct ss__bvp_basis {
    int m;
    double z[SS_BVP_NCOL_MAX], w[SS_BVP_NCOL_MAX];
    double L[SS_BVP_NCOL_MAX][SS_BVP_NCOL_MAX + 1];
    double D[SS_BVP_NCOL_MAX][SS_BVP_NCOL_MAX + 1];
} ss__bvp_basis;
void ss__bvp_basis_init(int m, ss__bvp_basis *b);
/* Lagrange basis of the m + 1 equispaced nodes at s: l[k], and l'[k]. */
void ss__bvp_lagrange(int m, double s, double *l, double *dl);
/* The mesh interval of t (wrapped into [0, 1)) and its local coordinate
 * s in [0, 1] (bvp_colloc.c). */
int ss__bvp_locate(const ss_bvp_orbit *o, double t, double *s);
/* The mesh (same NTST) that ss_bvp_adapt would give o, into
 * mesh[0..o->ntst], o itself unchanged (bvp_mesh.c). */
int ss__bvp_mesh_for(const ss_bvp_orbit *o, double *mesh);
/* Add weight * int <v, r> dt (quadrature at the Gauss points: r given there,
 * ntst m n values) to row's node coefficients; returns int <o, r>. */
double ss__bvp_quad_row(const ss_bvp_orbit *o, const ss__bvp_basis *b,
                        const double *r, double weight, double *row);
/* The orbit's values (d = 0) or t-derivatives (d = 1) at the Gauss points. */
void ss__bvp_at_gauss(const ss_bvp_orbit *o, const ss__bvp_basis *b, int d,
                      double *out);
/* Generalised eigenvalues of (-P, Q): the multipliers. */
int ss__bvp_pencil(int n, const double *P, const double *Q, double *re,
                   double *im, int *trivial, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
