/* stickslip/eig.h: slip-phase eigen-structure, paper eqs. (18)-(22).
 *
 * In slip the friction is the constant W C_f sgn(theta_dot), so (1)-(4) are
 * linear.  With p = alpha - Omega_0 t and q = theta - Omega_0 t the
 * first-order state y = (p, p', q, q') obeys y' = A y + b.  The eigenvalues
 * of A are the four roots lambda_r of det f(lambda) = 0, eq. (19); the
 * eigenvector of A for lambda_r is (k0_1, lambda k0_1, k0_2, lambda k0_2)
 * with k0 = k0(lambda_r) of eq. (20).  The particular solution is
 * e t + d with e = (Omega_0, Omega_0), eq. (22), and, correcting the sign
 * of eq. (21) (ERRATA item 2),
 *     d = -(1/kappa_i, 1/kappa_i + 1/k) W C_f sgn(theta_dot).
 * ss_slip_modes reports d for sgn(theta_dot) = +1; SLP- uses -d.
 *
 * The modal basis is ill-conditioned near repeated roots.  `condition` is
 * the Frobenius-norm condition number |V|_F |V^{-1}|_F of the matrix V of
 * unit eigenvectors of A (an upper bound on its 2-norm condition number, at
 * most 4 times it).  Where the scale-free condition rho(|V| |V^{-1}|)
 * (at most `condition`; unchanged by the units of the state's components,
 * which make cond_F large for a stiff string's fast mode) exceeds
 * SS_MODAL_CONDITION_MAX, near a repeated root, the slip phase leaves the
 * modal form for a block-diagonal one of the two pairs of roots (or the
 * matrix exponential where the pairs are not apart), and `modal` is 0.
 */
#ifndef STICKSLIP_EIG_H
#define STICKSLIP_EIG_H

#include "params.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SS_MODAL_CONDITION_MAX 1e4

typedef struct ss_slip_modes {
    double lambda_re[4], lambda_im[4];   /* roots of det f(lambda), eq. (19) */
    double k0_re[4][2], k0_im[4][2];     /* k0(lambda_r), unit 2-norm, eq. (20) */
    double d[2];                         /* eq. (21) corrected, SLP+ */
    double e[2];                         /* eq. (22) */
    double condition;                    /* cond_F of the eigenvector matrix */
    int modal;                           /* 1: modal form used; 0: expm */
} ss_slip_modes;

/* Eigenvalues by LAPACK (dgeev's dgebal, dgehd2, dlahqr; dgeev itself as
 * the fallback) on the 4x4 first-order matrix, modes by
 * eq. (20) and V^{-1} by the left modes of the symmetric f(lambda) (eig.c).
 * Roots are sorted by real part, then imaginary part.  For kappa_i = 0 (a
 * proportional drive) one root is exactly 0, the whole string's drift, and
 * the particular solution is d + e t with e = Omega_0 - W C_f / kappa_p
 * and d = (0, -W C_f / k); fails with SS_EDOMAIN when kappa_p = 0 too. */
int ss_slip_modes_compute(const ss_params *p, ss_slip_modes *m, ss_error *err);

/* The first-order slip matrix A (row-major 4x4) of y' = A y + b. */
void ss_slip_matrix(const ss_params *p, double A[16]);

/* Coefficients a[0..4] (ascending powers) of det f(lambda), eq. (19). */
void ss_slip_quartic(const ss_params *p, double a[5]);

#ifdef __cplusplus
}
#endif
#endif
