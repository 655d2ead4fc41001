/* piecewise_impl.h: private structures of the closed-form piecewise solver.
 *
 * Internally states are deviations from the rotating frame,
 *     y = (p, p', q, q'),  p = alpha - Omega_0 t,  q = theta - Omega_0 t,
 * so that long runs do not carry the growing ramp Omega_0 t through the
 * closed forms.  Phases are evaluated at s = t - t0 (relative time).
 */
#ifndef SS_PIECEWISE_IMPL_H
#define SS_PIECEWISE_IMPL_H

#include <complex.h>
#include <float.h>
#include "stickslip/stickslip.h"

/* C11's CMPLX, which glibc defines for GCC only; elsewhere (clang) through
 * the layout C11 gives a complex, two doubles real first (6.2.5), so that
 * neither multiplies by I. */
#ifndef CMPLX
static inline double complex ss__cmplx(double re, double im)
{
    union {
        double complex z;
        double p[2];
    } u = {.p = {re, im}};
    return u.z;
}
#define CMPLX(re, im) ss__cmplx((re), (im))
#endif

/* The locator's rounding tolerance on an event function, SS_ROUNDING eps
 * times the scale of its terms (event_locate.c; the scan and the extrema's
 * walk, which hand it values, use the same), and the error a step of the
 * scan's recurrence adds to each exponential E_j (slip_scan.c argues it). */
#define SS_ROUNDING 64.0
#define SS_SCAN_STEP_ERR (32 * DBL_EPSILON)

/* fmax and fmin as C defines them (a NaN argument yields the other one),
 * inline: libm's are calls, and a call clobbers every xmm register, so
 * the hot paths (a slip's start, the set-up's loops) spilled around them.
 * Only the sign of an equal zero may differ from libm's, which no caller
 * reads. */
static inline double ss__fmax(double a, double b)
{
    return a > b || b != b ? a : b;
}
static inline double ss__fmin(double a, double b)
{
    return a < b || b != b ? a : b;
}

/* Slip phase, eq. (18): y' = A y + b_sigma; z = y - dstar_sigma obeys z' = A z
 * and does not increase E(z) = z^T Q z / 2 (energy: dE/dt = -kappa_p p'^2 -
 * beta_v (p' - q')^2).  That bounds every linear functional of z for all
 * later times, which the event locator uses. */
typedef struct slip_basis {
    double A[16];             /* row-major first-order matrix */
    int modal;                /* 1: z(s) = V e^{Lambda s} V^{-1} z0 */
    double cond_scaled;       /* rho(|V| |V^{-1}|), which decides modal
                               * (cond_F, its bound, where that is <= 1e4) */
    double complex lam[4];
    double complex V[16];     /* V[4 i + r]: component i of mode r */
    double complex Vinv[16];
    /* Modal: the modes kept in sums over modes.  z0 is real, so the terms
     * of a conjugate pair are conjugate: the pair is summed once, as twice
     * the real part of its member with Im lambda > 0 (mode[j], wt[j] = 2);
     * a real root has wt[j] = 1. */
    int nm, mode[4];
    double wt[4];
    double sig[4], om[4];     /* kept lambda = sig + i om */
    double lam2[4], lamabs[4]; /* |lambda|^2, |lambda| */
    double lam_max;           /* the largest |lambda| of the kept modes */
    double ilam_re[4], ilam_im[4]; /* 1 / lambda */
    double inv_JT, inv_JB;    /* (multiplications on each slip's start) */
    double d1, d2;            /* dstar for sigma = +1: (d1, c, d2, c) */
    double drift;             /* c: 0, or for kappa_i = 0 the speed of the
                               * particular solution y = dstar + c s (1, 0,
                               * 1, 0), -W C_f / kappa_p */
    double n_g;               /* dual energy norm of z -> q' */
    double n_g2;              /* dual energy norm of z -> q''' */
    double r2[4];             /* the row of z -> q''' (e4 A^2) */
    int vec;                  /* how ss__mode_expm1 forms e^{lambda s} */
    /* off the modal basis, the block-diagonal form (slip_blocks.c):
     * A = Y diag(T[0], T[1]) Y^{-1} (row-major), bkind 0: an upper
     * triangular real pair's block, 1: a complex pair's [[a, b], [c, a]] */
    int blocks;
    double Y[16], Yi[16], T[2][4];
    int bkind[2];
    double sup_exp[2];        /* sup_{r >= 0} |e^{T r}|_2 per block */
    double cond_y;            /* (1 + |X|)^2 >= cond(Y) / cond(D Q) */
    /* the root-free scan (slip_scan.c): its grid step (0: no scan) and
     * e^{lambda h} of the kept modes (a second of weight 0 for one) */
    double scan_h, scan_xr[2], scan_xi[2];
} slip_basis;

/* e^{lambda s} - 1 (em1r + i em1i) and e^{sig s} (ed) of the kept modes
 * (mode_exp.c): scalar libm, or glibc's vector math two or four at a time
 * where the machine has it; ss__mode_exp_kind picks, once per basis. */
enum { SS_MODE_EXP_SCALAR, SS_MODE_EXP_SSE2, SS_MODE_EXP_AVX2 };
int ss__mode_exp_kind(int nm);
void ss__mode_expm1(const slip_basis *b, double s, double em1r[4],
                    double em1i[4], double ed[4]);
/* sin x and cos x the same way (vec as ss__mode_exp_kind returns), for the
 * stick phase's one oscillation. */
void ss__sincos(int vec, double x, double *sn, double *cs);

/* Stick phase, eqs. (23)-(26): theta frozen; w = (p - P0 - P1 s, p' - P1)
 * obeys w' = B w with B = [[0, 1], [-omega2, -2 gamma]], and does not
 * increase (kappa_i + k) w1^2 + J_T w2^2. */
typedef struct stick_basis {
    double omega2, gamma;     /* (kappa_i + k)/J_T, (kappa_p + beta_v)/(2 J_T) */
    double d2, delta;         /* gamma^2 - omega2, sqrt |d2| */
    double r_slow;            /* over-damped: the slow rate -gamma + delta,
                               * as -omega2 / (gamma + delta) */
    double n_u0, n_u2, n_u3;  /* dual energy norms of w -> u, u'', u''' */
    double inv_kk, inv_delta; /* 1 / (kappa_i + k), 1 / delta (or INFINITY) */
    int vec;                  /* how ss__sincos forms cos, sin (wd s) */
} stick_basis;

/* Locator interface: g and its first three derivatives at s (d3g = NaN:
 * not known), m2, m3, m4 >= sup |g''|, |g'''|, |g''''| on [s, inf)
 * (INFINITY: none known), and scale, the magnitude of the terms summed in
 * g (for the rounding tolerance). */
typedef struct event_value {
    double g, dg, d2g, d3g, m2, m3, m4, scale;
    double aux[4]; /* the evaluation's own use (slip, modal: e^{lambda s}
                    * - 1 of up to two modes, re re im im; stick: the
                    * state w, two of them) */
} event_value;
typedef void (*event_eval_fn)(const void *ctx, double s, event_value *v);

typedef struct locate_result {
    double s;       /* root (relative time); with SS_HORIZON the last
                     * point reached, root-free from the start to s_max */
    int found;      /* 1: root at s; 0: none up to s_max */
    int grazing;    /* 1: double root within rounding */
    double s_at;    /* found by the polish: the last evaluation's point,
                     * within the tolerance of s (else NaN) */
    event_value at; /* that evaluation */
} locate_result;

/* The event function in quadruple precision where the phase has one
 * (phase_quad.c): g at s rounded to double, its rounding bound in *tau,
 * g', g'', g''', g'''' there (from quad, rounded) in dg. */
typedef double (*event_hi_fn)(const void *ctx, double s, double dg[4],
                              double *tau);
typedef struct event_fns {
    event_eval_fn f;
    event_hi_fn hi; /* NULL: none (near-tangent crossings then grazing) */
} event_fns;

/* The locator (event_locate.c): its options and its own counters. */
typedef struct locate_opts {
    double rtol;       /* time tolerance, relative to |t0| + s */
    double graze_rtol; /* a crossing not placed to this (relative, by
                        * rounding over its slope) is flagged grazing */
    int max_safe_steps, max_polish_iters, max_brent_iters;
    int max_refine_iters; /* Newton steps on the quad-precision local
                           * cubic at a near tangency */
} locate_opts;
typedef struct locate_counters {
    unsigned long evals, hi_evals; /* event-function evaluations */
    unsigned long safe_steps;      /* root-free steps */
    unsigned long polishes, polish_iters, brent_iters;
    unsigned long refines; /* near-tangent roots refined in quad */
    unsigned long grazing; /* roots flagged grazing */
} locate_counters;
typedef struct locator {
    locate_opts opts;
    locate_counters n;
} locator;
/* Default options (graze_rtol 1e-12) with time tolerance rtol; counters 0. */
void ss__locator_init(locator *L, double rtol);
/* Its counters added into a phase solver's public statistics. */
void ss__locator_add_stats(const locator *L, ss_piecewise_stats *stats);
/* The first root of sigma g from s_start (v0: the value there, or NULL)
 * up to s_max; SS_OK with res->found, SS_HORIZON, or a failure. */
int ss__locate(locator *L, const event_fns *ev, const void *ctx, int sigma,
               double s_start, const event_value *v0, double s_max,
               double t0, locate_result *res, ss_error *err);
/* A phase's event function in quad precision from its start y0
 * (deviations): kind SS_STICK (side +1: W S_f - u, -1: W S_f + u) or a
 * slip (theta_dot). */
double ss__phase_event_quad(const ss_params *p, int kind, int side,
                            const double y0[4], double s, double dg[4],
                            double *tau);

/* The same with a default locator, its counters into stats (tests). */
int ss__locate_first_root(event_eval_fn f, const void *ctx, int sigma,
                          double s_max, double t0, double rtol,
                          locate_result *res, ss_piecewise_stats *stats,
                          ss_error *err);
/* The same from s_start > 0, for a caller that has proven [0, s_start)
 * free of roots, G > 0 there. */
int ss__locate_first_root_from(event_eval_fn f, const void *ctx, int sigma,
                               double s_start, double s_max, double t0,
                               double rtol, locate_result *res,
                               ss_piecewise_stats *stats, ss_error *err);
/* The same with the value at s_start given (v0; NULL: evaluated): lower
 * bounds of G and G' there, the rest as f would give them. */
int ss__locate_first_root_at(event_eval_fn f, const void *ctx, int sigma,
                             double s_start, const event_value *v0,
                             double s_max, double t0, double rtol,
                             locate_result *res, ss_piecewise_stats *stats,
                             ss_error *err);

/* A slip's event function for the scan (slip_scan.c): G = sigma g, g =
 * g0 + sum_j Re(v_j (e^{lambda_j s} - 1)), g^(n) = sum_j Re(vl[n-1]_j
 * e^{lambda_j s}) (vl[n-1] = v lambda^n, n = 1..3; dg0 = g'(0)), va = sum
 * |v_j|, vla = sum |vl[0]_j|, bn[n-2]_j = |v_j| |lambda_j|^n (n = 2..4:
 * g^(n) from s on is at most sum_j bn_j e^{sig_j s}), m2e >= sup |g''|
 * from the phase start on (the energy's bound). */
typedef struct slip_scan_in {
    int sigma;
    double g0, dg0, m2e, va, vla;
    double complex v[2], vl[3][2];
    double bn[3][2];
} slip_scan_in;
/* Once per basis: the grid step h and e^{lambda h}; no scan (h = 0) off
 * the modal basis, with more than two kept modes or a growing one. */
void ss__slip_scan_init(slip_basis *b);
/* The largest grid point s <= s_cap - h up to which G > 0 is proven from
 * the phase start (0: none), and the points visited.  Where s > 0, *at is
 * the event function there as slip_event gives it, from the scan's
 * exponentials, with g and g' moved by their error bound towards zero
 * (lower bounds of G and G'), or at->g = NaN where the scan cannot vouch
 * for it (the locator then evaluates). */
double ss__slip_scan(const slip_basis *b, const slip_scan_in *in,
                     double s_cap, unsigned long *points, event_value *at);

/* Eigen-structure and bases (eig.c, stick_phase.c). */
int ss__slip_basis_init(const ss_params *p, slip_basis *b, ss_slip_modes *m,
                        ss_error *err);
/* The roots of eq. (19) as LAPACK gives them (dgeev's path: as accurate
 * as dgeev's own; the basis polishes them on the quartic), unsorted. */
int ss__slip_roots_lapack(const ss_params *p, double wr[4], double wi[4],
                          ss_error *err);
void ss__stick_basis_init(const ss_params *p, stick_basis *b);

/* 2x2 stick propagator E = exp(B s), uniform across under-, critically and
 * over-damped cases (stick_phase.c). */
void ss__stick_propagator(const stick_basis *b, double s, double E[4]);
/* Its two scalar functions: exp(B s) = ec I + es (B + gamma I), with
 * ec = e^{-gamma s} C(s), es = e^{-gamma s} S(s); *decay = e^{-gamma s}. */
void ss__stick_cs(const stick_basis *b, double s, double *ec, double *es,
                  double *decay);

/* The change (exp(A s) - I) z0 of the slip state without the modal basis,
 * from f0 = A z0, the vector field at the phase start (eig.c). */
int ss__slip_expm_change(const slip_basis *b, double s, const double f0[4],
                         double dz[4]);
/* The same always by Van Loan's block form (GSL's expm of a 5x5). */
int ss__slip_vanloan_change(const slip_basis *b, double s, const double f0[4],
                            double dz[4]);

/* The block-diagonal basis off the modal one, from the sorted roots (1:
 * set up; 0: none, the Van Loan form is used), and the change int_0^s
 * e^{A r} f0 dr through it (slip_blocks.c). */
int ss__slip_blocks_init(slip_basis *b, const double complex lam[4]);
void ss__slip_blocks_change(const slip_basis *b, double s, const double f0[4],
                            double dz[4]);
/* An upper bound of |z_4(s')| = |theta_dot - Omega_0 - c| for all s' >= s
 * (z = Y e^{D s} Y^{-1} z0, Y^{-1} z0 = D^{-1} Y^{-1} f0), block by
 * block: |e4 Y_k| sup |e^{T_k r}| |z_k(s)|.  Infinite for a block that
 * does not decay. */
double ss__slip_blocks_bound(const slip_basis *b, double s, const double f0[4]);
/* The change as ss__slip_blocks_change, and bounds bn[n - 2] >= sup over
 * s' >= s of |theta_dot^(n)(s')|, n = 2..4, the same way (they forget a
 * decayed block, as the modal bounds forget a decayed mode). */
void ss__slip_blocks_eval(const slip_basis *b, double s, const double f0[4],
                          double dz[4], double bn[3]);

/* exp(M s) for a row-major 4x4 M (GSL, scaling and squaring). */
int ss__expm(const double M[16], double s, double E[16]);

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
