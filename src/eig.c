/* eig.c: the roots of eq. (19), the slip phase's eigenvalues, by LAPACK
 * and polished on the quartic.
 *
 * The first-order form of (10)-(11) in rotating-frame deviations
 * y = (p, p', q, q') is y' = A y + b with
 *   J_T p'' = -kappa_p p' - kappa_i p - u,   J_B q'' = u - W C_f sgn,
 *   u = k (p - q) + beta_v (p' - q'),
 * whose characteristic polynomial is det f(lambda) of eq. (19) divided by
 * J_T J_B.  LAPACK gives the roots (dgebal, dlahqr); the slip basis
 * (slip_basis.c) builds the modes of eq. (20) on them.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include <lapacke.h>
#include "piecewise_impl.h"

void ss_slip_matrix(const ss_params *p, double A[16])
{
    double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    double rows[16] = {
        0, 1, 0, 0,
        -(p->kappa_i + k) / JT, -(p->kappa_p + bv) / JT, k / JT, bv / JT,
        0, 0, 0, 1,
        k / JB, bv / JB, -k / JB, -bv / JB,
    };
    memcpy(A, rows, sizeof rows);
}

void ss_slip_quartic(const ss_params *p, double a[5])
{
    /* det f = f11 f22 - (beta_v lambda + k)^2, f from eq. (19). */
    double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    double kp = p->kappa_p, ki = p->kappa_i;
    a[4] = JT * JB;
    a[3] = JT * bv + (kp + bv) * JB;
    a[2] = JT * k + kp * bv + (ki + k) * JB;
    a[1] = kp * k + ki * bv;
    a[0] = ki * k;
}

/* LAPACK's auxiliary routine, which lapack.h does not declare. */
void LAPACK_GLOBAL(dlahqr, DLAHQR)(const lapack_logical *wantt,
                                   const lapack_logical *wantz,
                                   const lapack_int *n, const lapack_int *ilo,
                                   const lapack_int *ihi, double *h,
                                   const lapack_int *ldh, double *wr,
                                   double *wi, const lapack_int *iloz,
                                   const lapack_int *ihiz, double *z,
                                   const lapack_int *ldz, lapack_int *info);

/* Householder reduction of rows and columns lo..hi (0-based) of the
 * column-major 4x4 a to upper Hessenberg form, the similarity LAPACK's
 * dgehd2 applies, without Q (dlahqr, without the Schur form, reads only
 * that block).  On a 4x4, dgehd2's calls to dlarfg, dlarf, dgemv, dger,
 * dnrm2 and dscal cost more than the arithmetic. */
static void hessenberg4(double a[16], int lo, int hi)
{
    for (int c = lo; c + 2 <= hi; c++) {
        double x0 = a[c + 1 + 4 * c], xn2 = 0, v[4];
        for (int i = c + 2; i <= hi; i++)
            xn2 += a[i + 4 * c] * a[i + 4 * c];
        if (xn2 == 0)
            continue; /* (already zero below the subdiagonal) */
        /* H = I - tau v v^T, v = (1, x / (x0 - beta)), H x = beta e1 */
        double beta = -copysign(sqrt(x0 * x0 + xn2), x0);
        double tau = (beta - x0) / beta, r = 1 / (x0 - beta);
        v[c + 1] = 1;
        for (int i = c + 2; i <= hi; i++)
            v[i] = a[i + 4 * c] * r;
        a[c + 1 + 4 * c] = beta;
        for (int i = c + 2; i <= hi; i++)
            a[i + 4 * c] = 0;
        for (int j = c + 1; j <= hi; j++) { /* H A, columns c+1..hi */
            double w = 0;
            for (int i = c + 1; i <= hi; i++)
                w += v[i] * a[i + 4 * j];
            w *= tau;
            for (int i = c + 1; i <= hi; i++)
                a[i + 4 * j] -= w * v[i];
        }
        for (int i = lo; i <= hi; i++) { /* (H A) H, rows lo..hi */
            double w = 0;
            for (int j = c + 1; j <= hi; j++)
                w += a[i + 4 * j] * v[j];
            w *= tau;
            for (int j = c + 1; j <= hi; j++)
                a[i + 4 * j] -= w * v[j];
        }
    }
}

/* dgeev's eigenvalue path on the column-major 4x4 a (overwritten), as
 * dgeev takes it when max |a_ij| = amax needs no rescaling.  Nonzero when
 * the caller must use dgeev itself: out of that range, or dlahqr did not
 * converge (where dhseqr would try dlaqr0). */
static int slip_eigenvalues(double a[16], double amax, double wr[4],
                            double wi[4])
{
    /* dgeev's range: SMLNUM = sqrt(safmin) / eps, BIGNUM = 1 / SMLNUM */
    double smlnum = sqrt(DBL_MIN) / DBL_EPSILON;
    if (!(amax > smlnum && amax < 1 / smlnum))
        return 1;
    lapack_int n4 = 4, ilo, ihi, info = 0, one = 1;
    lapack_logical no = 0;
    double scale[4], z[1];
    LAPACK_dgebal("B", &n4, a, &n4, &ilo, &ihi, scale, &info);
    if (info != 0)
        return 1;
    hessenberg4(a, ilo - 1, ihi - 1);
    /* roots isolated by the balancing's permutation: diagonal entries
     * (dhseqr) */
    for (int i = 0; i < 4; i++)
        if (i + 1 < ilo || i + 1 > ihi) {
            wr[i] = a[5 * i];
            wi[i] = 0;
        }
    LAPACK_GLOBAL(dlahqr, DLAHQR)(&no, &no, &n4, &ilo, &ihi, a, &n4, wr, wi,
                                  &one, &one, z, &one, &info);
    return info != 0;
}

int ss__slip_roots_lapack(const ss_params *p, double wr[4], double wi[4],
                          ss_error *err)
{
    double A[16];
    ss_slip_matrix(p, A);
    /* Eigenvalues by the path dgeev takes for them when no eigenvectors
     * are wanted: dgebal (balance), the Householder reduction to
     * Hessenberg form (dgehd2's, which dgehrd uses for n < 128; here
     * hessenberg4) and dlahqr (the double-shift QR, which dhseqr uses for
     * n < 75), called directly: without dgeev's ilaenv queries and
     * workspace logic, and without dgehd2's BLAS calls, which on a 4x4
     * cost more than the arithmetic.  Every slip basis takes this path
     * once, and a continuation builds one per evaluation (its parameter
     * changes at each); the roots are dgeev's up to rounding
     * (tests/test_eig.c).  dgeev remains the fallback, and also covers
     * the matrix norms outside the range dgeev would rescale.
     * Only the eigenvalues: with them the modes are eq. (20) in closed
     * form (slip_basis.c), and V^{-1} needs no factorisation. */
    double a0[16], a[16]; /* A column-major; LAPACK's copy */
    double amax = 0;
    for (int i = 0; i < 16; i++) {
        if (!isfinite(A[i]))
            return ss_error_set(err, SS_ELAPACK, "dgeev: the slip matrix "
                                "is not finite");
        a0[4 * (i % 4) + i / 4] = A[i];
        amax = ss__fmax(amax, fabs(A[i]));
    }
    memcpy(a, a0, sizeof a);
    if (slip_eigenvalues(a, amax, wr, wi) != 0) {
        double work[16];
        lapack_int n4 = 4, one = 1, lwork = 16, info = 0;
        memcpy(a, a0, sizeof a); /* (the first attempt overwrote it) */
        LAPACK_dgeev("N", "N", &n4, a, &n4, wr, wi, NULL, &one, NULL, &one,
                     work, &lwork, &info);
        if (info != 0)
            return ss_error_set(err, SS_ELAPACK, "dgeev failed (info = %d)",
                                (int)info);
    }
    return SS_OK;
}

/* |z|^2 */
static double abs2(double complex z)
{
    return creal(z) * creal(z) + cimag(z) * cimag(z);
}

/* p(lambda) = det f(lambda) of eq. (19) and p' by Horner's
 * rule on the coefficients of ss_slip_quartic, and the sum of the moduli
 * of its terms (the scale of p's rounding). */
static double complex quartic_eval(const double a[5], double complex l,
                                   double complex *dp, double *scale)
{
    double complex v = a[4], d = 0;
    double al = sqrt(creal(l) * creal(l) + cimag(l) * cimag(l)), sc = a[4];
    for (int i = 3; i >= 0; i--) {
        d = d * l + v;
        v = v * l + a[i];
        sc = sc * al + fabs(a[i]);
    }
    *dp = d;
    *scale = sc;
    return v;
}

/* LAPACK's roots are backward stable for A: their absolute error is
 * eps |A| (balanced), so a slow mode of a stiff matrix (|lambda| << |A|:
 * the integral control's mode against a stiff string) has a large
 * relative error, which a long slip phase turns into a phase error of
 * d(lambda) s times its amplitude (4e-9 rad after 50 s, test_eig).  On
 * the quartic of eq. (19), whose coefficients are sums of positive
 * products of the parameters, each root is conditioned by its own
 * magnitude: Newton's steps there, kept while they reduce |p| and move
 * the root by much less than its distance to the others (a root of a
 * cluster stays LAPACK's), and without crossing the real axis (pairs stay
 * pairs), polish every root to a few eps relative. */
void ss__slip_roots_polish(const ss_params *p, double wr[4], double wi[4])
{
    double a[5];
    ss_slip_quartic(p, a);
    for (int j = 0; j < 4; j++) {
        if (wi[j] < 0)
            continue; /* the conjugate of a polished root, below */
        double complex l = CMPLX(wr[j], wi[j]), dp;
        double sep = INFINITY, sc;
        for (int r = 0; r < 4; r++)
            if (r != j) {
                double dr = wr[r] - wr[j], di = wi[r] - wi[j];
                sep = ss__fmin(sep, sqrt(dr * dr + di * di));
            }
        double complex v = quartic_eval(a, l, &dp, &sc);
        double l0r = creal(l), l0i = cimag(l);
        for (int it = 0; it < 3; it++) {
            /* moduli compared as squares (no hypot: this is the set-up's
             * only use of it); a square that overflows stops the polish,
             * which keeps LAPACK's root */
            double av = abs2(v), adp = abs2(dp), tol = 4 * DBL_EPSILON * sc;
            if (!(adp > 0) || av <= tol * tol)
                break; /* at its rounding */
            double complex ln = l - v / dp, dpn;
            if (wi[j] == 0)
                ln = creal(ln); /* a real root stays real */
            double scn, dr = creal(ln) - l0r, di = cimag(ln) - l0i;
            double complex vn = quartic_eval(a, ln, &dpn, &scn);
            if (!(abs2(vn) < av) || !(sqrt(dr * dr + di * di) < 1e-3 * sep)
                || (wi[j] > 0 && !(cimag(ln) > 0)))
                break;
            l = ln;
            v = vn;
            dp = dpn;
            sc = scn;
        }
        wr[j] = creal(l);
        wi[j] = cimag(l);
        if (l0i > 0) /* its conjugate */
            for (int r = 0; r < 4; r++)
                if (wi[r] == -l0i && wr[r] == l0r) {
                    wr[r] = creal(l);
                    wi[r] = -cimag(l);
                    break;
                }
    }
}
