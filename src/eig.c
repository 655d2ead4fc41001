/* eig.c: slip-phase eigen-structure, eqs. (18)-(22), by LAPACK.
 *
 * The first-order form of (10)-(11) in rotating-frame deviations
 * y = (p, p', q, q') is y' = A y + b with
 *   J_T p'' = -kappa_p p' - kappa_i p - u,   J_B q'' = u - W C_f sgn,
 *   u = k (p - q) + beta_v (p' - q'),
 * whose characteristic polynomial is det f(lambda) of eq. (19) divided by
 * J_T J_B.  LAPACK gives the roots (dgebal, dlahqr), eq. (20) the modes
 * and, since f(lambda) is symmetric, V^{-1}; their condition decides
 * whether the slip phase uses the modal form (18) or the matrix
 * exponential.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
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

/* Squared dual energy norm l^T Q^{-1} l, Q the slip energy metric:
 * position block [[ki + k, -k], [-k, k]] (inverse [[k, k], [k, ki + k]] /
 * (ki k)), velocity block diag(J_T, J_B).  For ki = 0, Q is singular on
 * z = (1, 0, 1, 0), the drift of the whole string, which no functional
 * that vanishes there sees: its position part is then (l0 + l2)^2 / ki +
 * l2^2 / k with the first term 0 (theta_dot and theta''' vanish there,
 * exactly: A (1, 0, 1, 0) = 0 term by term), else the norm is infinite. */
static double slip_dual_norm(const ss_params *p, const double l[4])
{
    double k = p->k, ki = p->kappa_i;
    double pos = ki > 0 ? (k * l[0] * l[0] + 2 * k * l[0] * l[2]
                           + (ki + k) * l[2] * l[2])
                              / (ki * k)
                        : l[0] + l[2] == 0 ? l[2] * l[2] / k
                                           : INFINITY;
    return sqrt(pos + l[1] * l[1] / p->J_T + l[3] * l[3] / p->J_B);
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

static int cmp_root(double complex a, double complex b)
{
    if (creal(a) != creal(b))
        return creal(a) < creal(b) ? -1 : 1;
    if (cimag(a) != cimag(b))
        return cimag(a) < cimag(b) ? -1 : 1;
    return 0;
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
     * n < 75).  Called directly they skip dgeev's ilaenv queries and
     * workspace logic, a sixth of its time on this 4x4, and hessenberg4
     * dgehd2's BLAS calls, an eighth of the set-up (make bench); the
     * roots are dgeev's up to rounding (tests/test_eig.c).  dgeev remains
     * the fallback, and also covers the matrix norms outside the range
     * dgeev would rescale.
     * Only the eigenvalues: with them the modes are eq. (20) in closed
     * form (ss__slip_basis_init), and V^{-1} needs no factorisation. */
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

/* An upper bound, within 1e-3 of it, of the Perron root of the
 * nonnegative M = |V| |V^{-1}|: max_i (M x)_i / x_i for any x > 0
 * (Collatz-Wielandt), at the power iteration's x.  Bauer's optimal
 * condition of V over diagonal scalings of its rows and columns; 1 for a
 * unitary V up to phases, 4 at most for the basis of distinct modes whose
 * rows and columns can be scaled to one. */
static double scaled_condition(const double complex V[16],
                               const double complex Vinv[16])
{
    double M[16], av[16], ai[16], x[4] = {1, 1, 1, 1}, bound = INFINITY;
    for (int i = 0; i < 16; i++) {
        av[i] = cabs(V[i]);
        ai[i] = cabs(Vinv[i]);
    }
    for (int i = 0; i < 4; i++)
        for (int l = 0; l < 4; l++) {
            double acc = 0;
            for (int r = 0; r < 4; r++)
                acc += av[4 * i + r] * ai[4 * r + l];
            M[4 * i + l] = acc;
        }
    for (int it = 0; it < 200; it++) {
        double y[4], hi = 0, lo = INFINITY, ymax = 0;
        for (int i = 0; i < 4; i++) {
            y[i] = 0;
            for (int l = 0; l < 4; l++)
                y[i] += M[4 * i + l] * x[l];
            hi = ss__fmax(hi, y[i] / x[i]);
            lo = ss__fmin(lo, y[i] / x[i]);
            ymax = ss__fmax(ymax, y[i]);
        }
        bound = ss__fmin(bound, hi);
        if (!(ymax > 0) || !isfinite(ymax))
            return isfinite(bound) ? bound : INFINITY;
        if (hi <= lo * (1 + 1e-3)) /* lo <= rho <= hi */
            break;
        for (int i = 0; i < 4; i++) /* (positive: no x_i vanishes) */
            x[i] = ss__fmax(y[i] / ymax, 1e-300);
    }
    return bound;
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
static void polish_roots(const ss_params *p, double wr[4], double wi[4])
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

int ss__slip_basis_init(const ss_params *p, slip_basis *b, ss_slip_modes *m,
                        ss_error *err)
{
    /* kappa_i = 0 (a proportional drive) makes lambda = 0 a root, of the
     * whole string's drift (1, 0, 1, 0); with kappa_p = 0 too it is
     * double (the top drive is not driven at all), and V singular */
    int ki0 = p->kappa_i == 0;
    if (ki0 && !(p->kappa_p > 0))
        return ss_error_set(err, SS_EDOMAIN,
                            "kappa_i = kappa_p = 0: no drive (lambda = 0 is "
                            "a double root of eq. (19)); the closed form "
                            "needs kappa_p > 0 or kappa_i > 0");
    memset(b, 0, sizeof *b);
    memset(m, 0, sizeof *m);
    ss_slip_matrix(p, b->A);

    double wr[4], wi[4];
    int st = ss__slip_roots_lapack(p, wr, wi, err);
    if (st != SS_OK)
        return st;
    polish_roots(p, wr, wi);
    if (ki0) {
        /* the quartic's constant term kappa_i k is 0: the root of least
         * modulus is exactly 0 (LAPACK leaves it at eps |A|), the others
         * are the cubic's, which the polish reached on the quartic */
        int z = 0;
        for (int j = 1; j < 4; j++)
            if (wr[j] * wr[j] + wi[j] * wi[j]
                < wr[z] * wr[z] + wi[z] * wi[z])
                z = j;
        if (wi[z] != 0)
            return ss_error_set(err, SS_ELAPACK, "kappa_i = 0: the root "
                                "nearest 0 is complex (%.3g%+.3gi)", wr[z],
                                wi[z]);
        wr[z] = 0;
    }
    double complex lam[4];
    for (int j = 0; j < 4; j++)
        lam[j] = CMPLX(wr[j], wi[j]);
    /* Sort by (re, im); insertion sort on 4 roots. */
    for (int j = 1; j < 4; j++)
        for (int r = j; r > 0 && cmp_root(lam[r], lam[r - 1]) < 0; r--) {
            double complex t = lam[r];
            lam[r] = lam[r - 1];
            lam[r - 1] = t;
        }
    memcpy(b->lam, lam, sizeof lam);

    /* Kept modes: dgeev returns a conjugate pair with exactly equal real
     * parts and opposite imaginary parts. */
    b->nm = 0;
    int unpaired = 0, conj_of[4] = {-1, -1, -1, -1}, zero_mode = -1;
    for (int r = 0; r < 4; r++) {
        for (int q = 0; q < 4; q++)
            if (q != r && lam[q] == conj(lam[r]) && cimag(lam[r]) != 0)
                conj_of[r] = q;
        int pair = conj_of[r] >= 0;
        unpaired |= !pair && cimag(lam[r]) != 0;
        if (pair && cimag(lam[r]) < 0)
            continue; /* summed with its conjugate */
        if (lam[r] == 0) {
            /* kappa_i = 0: z0's part along the drift mode stays, e^{0 s}
             * - 1 = 0; no sum over the modes keeps it */
            zero_mode = r;
            continue;
        }
        int j = b->nm++;
        b->mode[j] = r;
        b->wt[j] = pair ? 2 : 1;
        b->sig[j] = creal(lam[r]);
        b->om[j] = pair ? cimag(lam[r]) : 0;
        b->lam2[j] = creal(lam[r] * conj(lam[r]));
        b->lamabs[j] = sqrt(b->lam2[j]);
        b->lam_max = ss__fmax(b->lam_max, b->lamabs[j]);
    }
    b->vec = ss__mode_exp_kind(b->nm);
    for (int j = 0; j < b->nm; j++) { /* 1 / lambda (lambda != 0) */
        b->ilam_re[j] = creal(lam[b->mode[j]]) / b->lam2[j];
        b->ilam_im[j] = -cimag(lam[b->mode[j]]) / b->lam2[j];
    }
    b->inv_JT = 1 / p->J_T;
    b->inv_JB = 1 / p->J_B;

    /* Modes and V^{-1} in closed form.  f(lambda) = M lambda^2 + C lambda
     * + K of eq. (19) is symmetric (M = diag(J_T, J_B), C = [[kappa_p +
     * beta_v, -beta_v], [-beta_v, beta_v]], K = [[kappa_i + k, -k], [-k,
     * k]]), so a null vector x of f(lambda_r), eq. (20), is both the right
     * mode v = (x1, lambda x1, x2, lambda x2) of A and, through
     * w = (x^T (C + lambda M), x^T M) in the same component order, the left
     * one: w^T A = lambda w^T.  For distinct roots the rows of V^{-1} are
     * w_r^T / (w_r^T v_r), w^T v = x^T f'(lambda) x = x^T (C + 2 lambda M) x,
     * which vanishes at a double root (V singular). */
    double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    double c11 = p->kappa_p + bv, k11 = p->kappa_i + k;
    double complex V[16], Vinv[16];
    int singular = unpaired;
    for (int r = 0; r < 4; r++) {
        double complex l = lam[r];
        int rc = conj_of[r];
        if (rc >= 0 && cimag(l) < 0)
            continue; /* the conjugate of its pair's other member */
        double complex f11 = (JT * l + c11) * l + k11;
        double complex f12 = -(bv * l + k);
        double complex f22 = (JB * l + bv) * l + k;
        /* the null vector from the row of larger norm (eq. 20; the 1-norm
         * of the real and imaginary parts, f12 common to both rows); f12
         * and f22 cannot both vanish for k > 0 */
        double complex x1, x2;
        if (fabs(creal(f11)) + fabs(cimag(f11))
            >= fabs(creal(f22)) + fabs(cimag(f22))) {
            x1 = -f12;
            x2 = f11;
        } else {
            x1 = f22;
            x2 = -f12;
        }
        double complex v[4] = {x1, l * x1, x2, l * x2};
        double nv = 0;
        for (int i = 0; i < 4; i++)
            nv += creal(v[i]) * creal(v[i]) + cimag(v[i]) * cimag(v[i]);
        nv = sqrt(nv);
        double complex w[4] = {(c11 + l * JT) * x1 - bv * x2, JT * x1,
                               -bv * x1 + (bv + l * JB) * x2, JB * x2};
        double complex n = (c11 + 2 * l * JT) * x1 * x1 - 2 * bv * x1 * x2
                           + (bv + 2 * l * JB) * x2 * x2;
        if (!(nv > 0) || !isfinite(nv))
            return ss_error_set(err, SS_ELAPACK, "no finite eigenvector for "
                                "the root %.17g%+.17gi", creal(l), cimag(l));
        singular |= n == 0;
        /* nv / n without a library complex division */
        double n2 = creal(n) * creal(n) + cimag(n) * cimag(n);
        double complex sc = nv / n2 * conj(n);
        for (int i = 0; i < 4; i++) {
            V[4 * i + r] = v[i] / nv;
            Vinv[4 * r + i] = w[i] * sc;
            if (rc >= 0) {
                V[4 * i + rc] = conj(V[4 * i + r]);
                Vinv[4 * rc + i] = conj(Vinv[4 * r + i]);
            }
        }
    }
    memcpy(b->V, V, sizeof V);
    /* Near a double root the roots' rounding leaves w_r^T v_s of order
     * eps cond^2 for r != s; one Newton-Schulz step X + X (I - V X)
     * takes the residual of the inverse down to that of an LU inverse.
     * Columns of V and rows of X come in conjugate pairs (or are real), so
     * V X = sum over the kept modes of wt Re(v_r x_r^T) is real, and so is
     * R = I - V X: the step costs a real 4x4 product per kept row instead
     * of two complex 4x4 products. */
    double cond = INFINITY;
    if (!singular) {
        /* (the kept modes and the zero root's, real, of weight 1) */
        int nall = b->nm, all[4];
        double wall[4];
        for (int j = 0; j < b->nm; j++) {
            all[j] = b->mode[j];
            wall[j] = b->wt[j];
        }
        if (zero_mode >= 0) {
            all[nall] = zero_mode;
            wall[nall++] = 1;
        }
        double R[16];
        for (int i = 0; i < 4; i++)
            for (int l = 0; l < 4; l++) {
                double acc = i == l;
                for (int j = 0; j < nall; j++) { /* wt Re(v_ir x_rl) */
                    double complex v = V[4 * i + all[j]],
                                   x = Vinv[4 * all[j] + l];
                    acc -= wall[j] * (creal(v) * creal(x)
                                      - cimag(v) * cimag(x));
                }
                R[4 * i + l] = acc;
            }
        for (int j = 0; j < nall; j++) {
            int r = all[j], rc = conj_of[r];
            double complex x[4];
            for (int l = 0; l < 4; l++) {
                x[l] = Vinv[4 * r + l];
                for (int i = 0; i < 4; i++)
                    x[l] += Vinv[4 * r + i] * R[4 * i + l];
            }
            for (int l = 0; l < 4; l++) {
                Vinv[4 * r + l] = x[l];
                if (rc >= 0)
                    Vinv[4 * rc + l] = conj(x[l]);
            }
        }
        /* The Frobenius condition number |V|_F |V^{-1}|_F of the unit
         * modes (|V|_F = 2): an upper bound on cond_2(V), at most 4 times
         * it. */
        double vinv_f2 = 0;
        for (int i = 0; i < 16; i++)
            vinv_f2 += creal(Vinv[i]) * creal(Vinv[i])
                       + cimag(Vinv[i]) * cimag(Vinv[i]);
        cond = 2 * sqrt(vinv_f2);
        if (!isfinite(cond))
            cond = INFINITY;
    }
    /* The modal form's rounding is componentwise: c = Lambda^{-1} V^{-1}
     * f0 and V c carry eps |V| |Lambda^{-1}| |V^{-1}| |f0|, which a scaling
     * of the state's components (units: a fast string mode's angles are
     * 1 / |lambda| of its speeds) leaves as it is, while it moves cond_F
     * at will (6.3e4 for k = 1e7, J_B = 0.01, whose modes are far apart).
     * The form is chosen on the scale-free measure, the Perron root of
     * |V| |V^{-1}| (at most cond_F: rho(M) <= |M|_2 <= |V|_F |V^{-1}|_F),
     * so that only a basis near a repeated root goes to expm. */
    b->cond_scaled = singular                          ? INFINITY
                     : cond <= SS_MODAL_CONDITION_MAX ? cond /* (enough) */
                                                      : scaled_condition(V, Vinv);
    b->modal = b->cond_scaled <= SS_MODAL_CONDITION_MAX;
    if (b->modal)
        memcpy(b->Vinv, Vinv, sizeof Vinv);
    else
        ss__slip_blocks_init(b, lam);
    ss__slip_scan_init(b);

    /* Corrected particular solution, eq. (21) with ERRATA item 2.  For
     * kappa_i = 0 none is constant: the string drifts at the speed c of
     * J_T p'' = 0 = -kappa_p c - W C_f with u = W C_f (p - q = W C_f / k),
     * y = (c s, c, c s - W C_f / k, c) for slip+ (ss_piecewise adds the
     * ramp c s). */
    double wcf = p->W * p->C_f;
    if (ki0) {
        b->drift = -wcf / p->kappa_p;
        b->d1 = 0;
        b->d2 = -wcf / p->k;
    } else {
        b->drift = 0;
        b->d1 = -wcf / p->kappa_i;
        b->d2 = -wcf * (1.0 / p->kappa_i + 1.0 / p->k);
    }

    /* Event functional bounds: g = Omega_0 + q' is e4 . z, g'' = (A^2 z)_4. */
    double e4[4] = {0, 0, 0, 1}, r2[4] = {0, 0, 0, 0};
    for (int j = 0; j < 4; j++)
        for (int l = 0; l < 4; l++)
            r2[j] += b->A[12 + l] * b->A[4 * l + j];
    b->n_g = slip_dual_norm(p, e4);
    b->n_g2 = slip_dual_norm(p, r2);
    memcpy(b->r2, r2, sizeof r2);

    if (m) {
        for (int r = 0; r < 4; r++) {
            m->lambda_re[r] = creal(lam[r]);
            m->lambda_im[r] = cimag(lam[r]);
            /* k0 = (alpha, theta) components, unit norm, larger one real > 0 */
            double complex k1 = V[r], k2 = V[8 + r];
            /* (components of a unit vector: their squares cannot
             * overflow; dividing by the unit phase z / |z| of the larger
             * is multiplying by conj(z) / |z|) */
            double a1 = creal(k1 * conj(k1)), a2 = creal(k2 * conj(k2));
            if (a1 >= a2) {
                double n = sqrt(a1);
                k2 = k2 * conj(k1) / n;
                k1 = n; /* (exactly real) */
            } else {
                double n = sqrt(a2);
                k1 = k1 * conj(k2) / n;
                k2 = n;
            }
            double nk = sqrt(creal(k1 * conj(k1)) + creal(k2 * conj(k2)));
            m->k0_re[r][0] = creal(k1) / nk;
            m->k0_im[r][0] = cimag(k1) / nk;
            m->k0_re[r][1] = creal(k2) / nk;
            m->k0_im[r][1] = cimag(k2) / nk;
        }
        m->d[0] = b->d1;
        m->d[1] = b->d2;
        m->e[0] = m->e[1] = p->Omega_0 + b->drift;
        m->condition = cond;
        m->modal = b->modal;
    }
    return SS_OK;
}

int ss_slip_modes_compute(const ss_params *p, ss_slip_modes *m, ss_error *err)
{
    slip_basis b;
    int st = ss_params_check(p, err);
    if (st != SS_OK)
        return st;
    return ss__slip_basis_init(p, &b, m, err);
}

int ss__expm(const double M[16], double s, double E[16])
{
    double as[16];
    for (int i = 0; i < 16; i++)
        as[i] = M[i] * s;
    gsl_matrix_view A = gsl_matrix_view_array(as, 4, 4);
    gsl_matrix_view R = gsl_matrix_view_array(E, 4, 4);
    int st = gsl_linalg_exponential_ss(&A.matrix, &R.matrix, GSL_PREC_DOUBLE);
    return st == GSL_SUCCESS ? SS_OK : SS_EGSL;
}

/* (e^{A s} - I) z0 = int_0^s e^{A r} f0 dr, f0 = A z0, as the last column
 * of exp([[A s, f0 s], [0, 0]]) (Van Loan's block form): it never forms
 * e^{A s} z0 - z0, which cancels where z0 = y0 - dstar is huge and the
 * change small (huge W: eps |dstar| in the state; tests/test_stiff.c). */
int ss__slip_expm_change(const slip_basis *b, double s, const double f0[4],
                         double dz[4])
{
    if (b->blocks) {
        ss__slip_blocks_change(b, s, f0, dz);
        return SS_OK;
    }
    return ss__slip_vanloan_change(b, s, f0, dz);
}

int ss__slip_vanloan_change(const slip_basis *b, double s, const double f0[4],
                            double dz[4])
{
    double m[25] = {0}, e[25];
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++)
            m[5 * i + j] = b->A[4 * i + j] * s;
        m[5 * i + 4] = f0[i] * s;
    }
    gsl_matrix_view M = gsl_matrix_view_array(m, 5, 5);
    gsl_matrix_view E = gsl_matrix_view_array(e, 5, 5);
    if (gsl_linalg_exponential_ss(&M.matrix, &E.matrix, GSL_PREC_DOUBLE)
        != GSL_SUCCESS)
        return SS_EGSL;
    for (int i = 0; i < 4; i++)
        dz[i] = e[5 * i + 4];
    return SS_OK;
}
