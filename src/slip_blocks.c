/* slip_blocks.c: the slip phase off the modal basis, block by block.
 *
 * Where the modes are ill-conditioned (near a repeated root: slip_basis.c
 * keeps them off the modal form), the roots still fall into two well-separated
 * pairs: the near-repeated pair, and the other two.  LAPACK's real Schur
 * form of the balanced matrix (dgebal's scaling D, then dgees, ordered so
 * that the first pair comes first), D^{-1} A D = Q T Q^T
 * with T = [[T11, T12], [0, T22]], and the Sylvester equation T11 X - X
 * T22 = -T12 (dtrsyl) give the block-diagonal basis
 *     A = Y diag(T11, T22) Y^{-1},  Y = D Q [[I, X], [0, I]],
 * Y^{-1} = [[I, -X], [0, I]] Q^T D^{-1},
 * whose condition (1 + |X|)^2 is that of the pairs' separation, not of
 * the repeated root.  Each 2x2 block's exponential is closed: an upper
 * triangular T11 = [[l1, t], [0, l2]] (a real pair) through the divided
 * difference (e^{l1 s} - e^{l2 s}) / (l1 - l2) = s e^{m s} sinh(h s) /
 * (h s), m, h the pair's mean and half difference, which has no
 * cancellation at the double root; a standardised complex block [[a, b],
 * [c, a]] (bc < 0) through cos and sin.  The change of the state
 *     dz(s) = int_0^s e^{A r} f0 dr = Y (e^{D s} - I) D^{-1} Y^{-1} f0
 * comes from f0 = A z0 as in the Van Loan form it replaces (expm.c), so a
 * huge particular solution (huge W) costs no digits, at a few dozen
 * flops and four libm calls instead of a 5x5 scaling and squaring.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include <lapacke.h>
#include "slip_phase.h"
#include "portable_math.h"

/* The Schur ordering's choice (dgees' select has no context argument):
 * the first cluster's centre and the second's, per thread (maps run the
 * set-up on every core). */
static _Thread_local double sel_c1r, sel_c1i, sel_c2r, sel_c2i;

static lapack_logical select_first(const double *wr, const double *wi)
{
    double d1 = hypot(*wr - sel_c1r, fabs(*wi) - sel_c1i);
    double d2 = hypot(*wr - sel_c2r, fabs(*wi) - sel_c2i);
    return d1 < d2;
}

/* sinh(x) / x for |x| < 0.1 by its series (seven terms leave x^14 / 15!
 * < 1e-26). */
static double sinhc(double x)
{
    double x2 = x * x;
    return 1 + x2 / 6 * (1 + x2 / 20 * (1 + x2 / 42 * (1 + x2 / 72
               * (1 + x2 / 110 * (1 + x2 / 156)))));
}

int ss__slip_blocks_init(slip_basis *b, const double complex lam[4])
{
    b->blocks = 0;
    /* the pairing with the widest gap between its pairs; a conjugate
     * pair stays in one block (real blocks) */
    static const int part[3][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}};
    int best = -1;
    double gap = 0;
    for (int k = 0; k < 3; k++) {
        const int *q = part[k];
        int ok = 1;
        for (int i = 0; i < 2 && ok; i++)
            for (int j = 2; j < 4; j++)
                if (cimag(lam[q[i]]) != 0
                    && lam[q[j]] == conj(lam[q[i]]))
                    ok = 0;
        if (!ok)
            continue;
        double g = INFINITY;
        for (int i = 0; i < 2; i++)
            for (int j = 2; j < 4; j++)
                g = ss__fmin(g, cabs(lam[q[i]] - lam[q[j]]));
        if (g > gap) {
            gap = g;
            best = k;
        }
    }
    if (best < 0)
        return 0;
    const int *q = part[best];
    for (int r = 0; r < 4; r++)
        if (lam[r] == 0)
            return 0; /* (kappa_i = 0: D^{-1} below needs no zero root) */
    double complex c1 = 0.5 * (lam[q[0]] + lam[q[1]]),
                   c2 = 0.5 * (lam[q[2]] + lam[q[3]]);
    sel_c1r = creal(c1);
    sel_c1i = fabs(cimag(lam[q[0]]));
    sel_c2r = creal(c2);
    sel_c2i = fabs(cimag(lam[q[2]]));

    /* A's rows and columns scaled first (dgebal), D^{-1} A D: an
     * orthogonal Q mixes the state's components, whose scales differ by
     * the string's frequency (k / J_B = 1e9 beside entries of 1), and its
     * backward error eps |A| would be 1e-7 of the small entries */
    double T[16], Q[16], wr[4], wi[4], D[4];
    lapack_int sdim = 0, ilo, ihi;
    memcpy(T, b->A, sizeof T);
    if (LAPACKE_dgebal(LAPACK_ROW_MAJOR, 'S', 4, T, 4, &ilo, &ihi, D) != 0)
        return 0;
    if (LAPACKE_dgees(LAPACK_ROW_MAJOR, 'V', 'S', select_first, 4, T, 4,
                      &sdim, wr, wi, Q, 4)
            != 0
        || sdim != 2 || T[9] != 0)
        return 0;
    /* T11 X - X T22 = -T12 */
    double T11[4] = {T[0], T[1], T[4], T[5]}, T22[4] = {T[10], T[11], T[14],
                                                       T[15]};
    double X[4] = {-T[2], -T[3], -T[6], -T[7]}, scale = 1;
    if (LAPACKE_dtrsyl(LAPACK_ROW_MAJOR, 'N', 'N', -1, 2, 2, T11, 2, T22, 2,
                       X, 2, &scale)
            != 0
        || !(scale > 0))
        return 0;
    double xn = 0;
    for (int i = 0; i < 4; i++) {
        X[i] /= scale;
        xn += X[i] * X[i];
    }
    /* (1 + |X|)^2 bounds cond(Y); past 1e6 the pairs are not apart */
    if (!((1 + sqrt(xn)) * (1 + sqrt(xn)) <= 1e6))
        return 0;
    /* Y = D Q [[I, X], [0, I]], Y^{-1} = [[I, -X], [0, I]] Q^T D^{-1} */
    for (int i = 0; i < 4; i++) {
        b->Y[4 * i + 0] = D[i] * Q[4 * i + 0];
        b->Y[4 * i + 1] = D[i] * Q[4 * i + 1];
        for (int j = 0; j < 2; j++)
            b->Y[4 * i + 2 + j] = D[i] * (Q[4 * i + 2 + j] + Q[4 * i] * X[j]
                                          + Q[4 * i + 1] * X[2 + j]);
    }
    for (int j = 0; j < 4; j++) {
        for (int i = 0; i < 2; i++)
            b->Yi[4 * i + j] = (Q[4 * j + i] - X[2 * i] * Q[4 * j + 2]
                                - X[2 * i + 1] * Q[4 * j + 3])
                               / D[j];
        for (int i = 2; i < 4; i++)
            b->Yi[4 * i + j] = Q[4 * j + i] / D[j];
    }
    b->cond_y = (1 + sqrt(xn)) * (1 + sqrt(xn));
    const double *Tk[2] = {T11, T22};
    for (int k = 0; k < 2; k++) {
        memcpy(b->T[k], Tk[k], sizeof b->T[k]);
        double det = Tk[k][0] * Tk[k][3] - Tk[k][1] * Tk[k][2];
        if (!(fabs(det) > 0) || !isfinite(det))
            return 0;
        b->bkind[k] = Tk[k][2] != 0; /* 1: a complex pair's block */
        if (b->bkind[k] && !(Tk[k][0] == Tk[k][3]
                             && Tk[k][1] * Tk[k][2] < 0))
            return 0; /* (dgees standardises it so) */
        /* sup over r >= 0 of |e^{T r}|_2: a triangular [[l1, t], [0,
         * l2]] has |e^{l r}| <= 1 on the diagonal and |t| r e^{l_max r}
         * <= |t| / (e |l_max|) above it; a complex block e^{a r} (cos I +
         * sin / om N), |N|_2 = max(|b|, |c|) */
        double lmax = b->bkind[k] ? Tk[k][0] : ss__fmax(Tk[k][0], Tk[k][3]);
        double om = b->bkind[k] ? sqrt(-Tk[k][1] * Tk[k][2]) : 0;
        b->sup_exp[k] = !(lmax < 0) ? INFINITY
                        : b->bkind[k]
                            ? 1 + ss__fmax(fabs(Tk[k][1]), fabs(Tk[k][2])) / om
                            : 1 + fabs(Tk[k][1]) / (2.718281828459045 * -lmax);
    }
    b->blocks = 1;
    return 1;
}

/* (e^{T s} - I) T^{-1} w for one 2x2 block, and T^{-1} e^{T s} w into
 * cs (NULL: not wanted): the block's coordinates of z(s). */
static void block_change(int kind, const double T[4], double s,
                         const double w[2], double out[2], double cs[2])
{
    double E[4]; /* e^{T s} - I */
    if (!kind) {
        double l1 = T[0], l2 = T[3], t = T[1];
        double m = 0.5 * (l1 + l2), h = 0.5 * (l1 - l2);
        E[0] = ss__pm_expm1(l1 * s);
        E[3] = ss__pm_expm1(l2 * s);
        /* the divided difference (e^{l1 s} - e^{l2 s}) / (l1 - l2):
         * through sinh(h s) / (h s) near the double root, where the
         * difference cancels; directly apart from it (where e^{m s} and
         * sinh(h s) could underflow and overflow) */
        E[1] = t * (fabs(h * s) < 0.1 ? s * ss__pm_exp(m * s) * sinhc(h * s)
                                      : (ss__pm_exp(l1 * s) - ss__pm_exp(l2 * s))
                                            / (l1 - l2));
        E[2] = 0;
        /* T^{-1} w, T upper triangular */
        double v1 = w[1] / l2, v0 = (w[0] - t * v1) / l1;
        out[0] = E[0] * v0 + E[1] * v1;
        out[1] = E[3] * v1;
        if (cs) {
            cs[0] = v0 + out[0];
            cs[1] = v1 + out[1];
        }
        return;
    }
    double a = T[0], bb = T[1], c = T[2], om = sqrt(-bb * c);
    double x = om * s, sn, cx, sh, ch, ea = ss__pm_exp(a * s);
    ss__pm_sincos(x, &sn, &cx);
    ss__pm_sincos(0.5 * x, &sh, &ch);
    /* e^{a s} cos(om s) - 1 = expm1(a s) cos x - 2 sin^2(x / 2) */
    double cm = ss__pm_expm1(a * s) * cx - 2 * sh * sh;
    double sw = ea * (om > 0 ? sn / om : s);
    E[0] = E[3] = cm;
    E[1] = sw * bb;
    E[2] = sw * c;
    double det = a * a - bb * c;
    double v0 = (a * w[0] - bb * w[1]) / det, v1 = (-c * w[0] + a * w[1]) / det;
    out[0] = E[0] * v0 + E[1] * v1;
    out[1] = E[2] * v0 + E[3] * v1;
    if (cs) {
        cs[0] = v0 + out[0];
        cs[1] = v1 + out[1];
    }
}

void ss__slip_blocks_change(const slip_basis *b, double s, const double f0[4],
                            double dz[4])
{
    double w[4], u[4];
    for (int i = 0; i < 4; i++) {
        w[i] = 0;
        for (int j = 0; j < 4; j++)
            w[i] += b->Yi[4 * i + j] * f0[j];
    }
    block_change(b->bkind[0], b->T[0], s, w, u, NULL);
    block_change(b->bkind[1], b->T[1], s, w + 2, u + 2, NULL);
    for (int i = 0; i < 4; i++) {
        dz[i] = 0;
        for (int j = 0; j < 4; j++)
            dz[i] += b->Y[4 * i + j] * u[j];
    }
}

double ss__slip_blocks_bound(const slip_basis *b, double s, const double f0[4])
{
    double w[4], u[4], c[4], bound = 0;
    for (int i = 0; i < 4; i++) {
        w[i] = 0;
        for (int j = 0; j < 4; j++)
            w[i] += b->Yi[4 * i + j] * f0[j];
    }
    block_change(b->bkind[0], b->T[0], s, w, u, c);
    block_change(b->bkind[1], b->T[1], s, w + 2, u + 2, c + 2);
    for (int k = 0; k < 2; k++) {
        double r0 = b->Y[12 + 2 * k], r1 = b->Y[13 + 2 * k];
        double c0 = c[2 * k], c1 = c[2 * k + 1], K = b->sup_exp[k];
        if (b->bkind[k] && isfinite(K)) {
            /* a complex block is S e^{a r} rot(om r) S^{-1} with S =
             * diag(rho, 1), rho = sqrt(|b / c|): |r e^{T r} c| <= |r S|
             * |S^{-1} c|, the mode's own amplitude */
            double rho = sqrt(fabs(b->T[k][1] / b->T[k][2]));
            r0 *= rho;
            c0 /= rho;
            K = 1;
        }
        bound += sqrt(r0 * r0 + r1 * r1) * K * sqrt(c0 * c0 + c1 * c1);
    }
    return bound;
}

void ss__slip_blocks_eval(const slip_basis *b, double s, const double f0[4],
                          double dz[4], double bn[3])
{
    double w[4], u[4], c[4];
    for (int i = 0; i < 4; i++) {
        w[i] = 0;
        for (int j = 0; j < 4; j++)
            w[i] += b->Yi[4 * i + j] * f0[j];
    }
    block_change(b->bkind[0], b->T[0], s, w, u, c);
    block_change(b->bkind[1], b->T[1], s, w + 2, u + 2, c + 2);
    for (int i = 0; i < 4; i++) {
        dz[i] = 0;
        for (int j = 0; j < 4; j++)
            dz[i] += b->Y[4 * i + j] * u[j];
    }
    bn[0] = bn[1] = bn[2] = 0;
    for (int k = 0; k < 2; k++) {
        const double *T = b->T[k];
        double r0 = b->Y[12 + 2 * k], r1 = b->Y[13 + 2 * k];
        double c0 = c[2 * k], c1 = c[2 * k + 1];
        if (b->bkind[k]) {
            /* S^{-1} T S = a I + om J, |.|_2 = |lambda|: the n-th
             * derivative's term is at most |r S| |lambda|^n |S^{-1} c| */
            double rho = sqrt(fabs(T[1] / T[2]));
            double la = sqrt(T[0] * T[0] - T[1] * T[2]);
            double amp = sqrt(r0 * r0 * rho * rho + r1 * r1)
                         * sqrt(c0 * c0 / (rho * rho) + c1 * c1);
            for (int n = 0; n < 3; n++) {
                amp *= n ? la : la * la;
                bn[n] += amp;
            }
            continue;
        }
        /* r T^n, n = 1..4, times sup |e^{T r}| |c| */
        double cn = b->sup_exp[k] * sqrt(c0 * c0 + c1 * c1);
        for (int n = 1; n <= 4; n++) {
            double t0 = r0 * T[0], t1 = r0 * T[1] + r1 * T[3]; /* r T */
            r0 = t0;
            r1 = t1;
            if (n >= 2)
                bn[n - 2] += sqrt(r0 * r0 + r1 * r1) * cn;
        }
    }
}
