/* slip_phase.h: the slip phase of the piecewise solution, eq. (18): its
 * basis (slip_basis.c, eig.c, slip_blocks.c), its exponentials
 * (mode_exp.c, expm.c) and the root-free scan of its event function
 * (slip_scan.c); the phase itself is slip_phase.c. */
#ifndef SS_SLIP_PHASE_H
#define SS_SLIP_PHASE_H

#include <complex.h>
#include <float.h>
#include <math.h>
#include "stickslip/stickslip.h"
#include "event_locate.h"
#include "numeric.h"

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

/* Keeps root r of the basis (lam, stored as b->lam[r]) as kept mode j =
 * b->nm of the sums over modes: for a conjugate pair (pair: weight 2, om =
 * Im lambda) or a real root (weight 1, om = 0), its sig, om, |lambda|^2,
 * |lambda|, 1 / lambda, the largest |lambda| (lam_max) and the path of its
 * exponentials (vec).  The basis (slip_basis.c) and the scan's tests build
 * their kept modes only by this. */
void ss__slip_mode_keep(slip_basis *b, int r, double complex lam, int pair);

/* e^{lambda s} - 1 (em1r + i em1i) and e^{sig s} (ed) of the kept modes
 * (mode_exp.c): the host-independent scalar path, or (make MODE_EXP=mvec)
 * glibc's vector math; ss__mode_exp_kind picks, once per basis, and
 * ss__mode_exp_fastest names the vector path the machine has (tests). */
enum { SS_MODE_EXP_SCALAR, SS_MODE_EXP_SSE2, SS_MODE_EXP_AVX2 };
int ss__mode_exp_kind(int nm);
int ss__mode_exp_fastest(int nm);
void ss__mode_expm1(const slip_basis *b, double s, double em1r[4],
                    double em1i[4], double ed[4]);
/* The error a step of the scan's recurrence adds to each exponential E_j
 * (slip_scan.c argues it). */
#define SS_SCAN_STEP_ERR (32 * DBL_EPSILON)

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
/* The terms of g = theta_dot = g0 + sum_j Re(v_j (e^{lambda_j s} - 1)) per
 * kept mode j, from its weight v_j (mode_coef[3][j] of a phase): v_j
 * lambda_j^n (n = 1..3), |v_j|, bounds |v_j| |lambda_j|^n (n = 2..4) of
 * the terms of g^(n) from s = 0 on, and g^(n)(0) = sum_j Re(v_j
 * lambda_j^n) (n = 1..3). */
typedef struct slip_g_terms {
    double complex lam[3][4]; /* v lambda^n, n = 1..3 */
    double abs[4];            /* |v|: times |e^{lambda s} - 1|, the scale
                               * of g's terms */
    double bound[3][4];       /* |v| |lambda|^n, n = 2..4, decaying as
                               * e^{sig s} */
    double dg0[3];            /* g^(n)(0), n = 1..3 */
} slip_g_terms;

/* Mode j's terms from its weight v, its g^(n)(0) added to t->dg0 (which
 * the caller clears before mode 0); inline: every slip's start. */
static inline void ss__slip_g_term(const slip_basis *b, int j,
                                   double complex v, slip_g_terms *t)
{
    double ar = creal(v), ai = cimag(v);
    double lr = creal(b->lam[b->mode[j]]), li = cimag(b->lam[b->mode[j]]);
    /* (terms of a bounded state: their squares cannot overflow) */
    t->abs[j] = sqrt(ar * ar + ai * ai);
    for (int n = 0; n < 3; n++) { /* v lambda^{n+1} */
        double tr = ar * lr - ai * li, ti = ar * li + ai * lr;
        ar = tr;
        ai = ti;
        t->lam[n][j] = CMPLX(ar, ai);
        t->dg0[n] += ar;
    }
    t->bound[0][j] = t->abs[j] * b->lam2[j];
    t->bound[1][j] = t->bound[0][j] * b->lamabs[j];
    t->bound[2][j] = t->bound[1][j] * b->lamabs[j];
}

/* The scan's inputs for a slip of direction sigma from g(0) = g0, the
 * energy's bound m2e >= sup |g''|, the weights v and their terms t; only
 * the kept modes' entries are written (an initialiser would clear the
 * whole struct, a rep stos on every slip).  Needs b->nm <= 2, as the scan
 * (ss__slip_scan_init sets no grid otherwise). */
static inline void ss__slip_scan_in_set(const slip_basis *b, int sigma,
                                        double g0, double m2e,
                                        const double complex v[],
                                        const slip_g_terms *t,
                                        slip_scan_in *in)
{
    in->sigma = sigma;
    in->g0 = g0;
    in->dg0 = t->dg0[0];
    in->m2e = m2e;
    in->va = in->vla = 0;
    for (int j = 0; j < b->nm && j < 2; j++) {
        in->v[j] = v[j];
        for (int k = 0; k < 3; k++) {
            in->vl[k][j] = t->lam[k][j];
            in->bn[k][j] = t->bound[k][j];
        }
        in->va += t->abs[j];
        in->vla += t->abs[j] * b->lamabs[j];
    }
}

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

/* The slip basis (slip_basis.c) and the roots of eq. (19) (eig.c). */
int ss__slip_basis_init(const ss_params *p, slip_basis *b, ss_slip_modes *m,
                        ss_error *err);
/* The roots of eq. (19) as LAPACK gives them (dgeev's path: as accurate
 * as dgeev's own; the basis polishes them on the quartic), unsorted. */
int ss__slip_roots_lapack(const ss_params *p, double wr[4], double wi[4],
                          ss_error *err);
/* Newton on the quartic of eq. (19) from those roots: each to a few eps
 * of its own magnitude (eig.c). */
void ss__slip_roots_polish(const ss_params *p, double wr[4], double wi[4]);

/* The change (exp(A s) - I) z0 of the slip state without the modal basis,
 * from f0 = A z0, the vector field at the phase start (expm.c). */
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

/* The slip phase of the solver (slip_phase.c; struct ss_piecewise in
 * piecewise_impl.h): its start, its event function for the locator, the
 * scan from its start, its state at relative time s and, from the
 * polish's last evaluation, at a root, and what the modes prove about its
 * end. */
void ss__slip_start(ss_piecewise *pw, int sigma);
void ss__slip_event(const void *ctx, double s, event_value *v);
double ss__slip_scan_phase(ss_piecewise *pw, double s_cap, event_value *at);
int ss__slip_deviation(const ss_piecewise *pw, double s, double y[4]);
int ss__slip_deviation_near(const ss_piecewise *pw, const locate_result *r,
                            double y[4]);
int ss__slip_never_ends(const ss_piecewise *pw, double s);
double ss__slip_never_after(const ss_piecewise *pw);
double ss__slip_never_after_lower(const ss_piecewise *pw);
/* The slip's end up to s_max (the root, the state there where the
 * polish's last evaluation gives it: *near), or SS_NEVER, or the
 * locator's status. */
int ss__slip_end(ss_piecewise *pw, double s_max, locate_result *r,
                 double y[4], int *near, ss_error *err);

#endif
