/* eig.c: slip-phase eigen-structure, eqs. (18)-(22), by LAPACK.
 *
 * The first-order form of (10)-(11) in rotating-frame deviations
 * y = (p, p', q, q') is y' = A y + b with
 *   J_T p'' = -kappa_p p' - kappa_i p - u,   J_B q'' = u - W C_f sgn,
 *   u = k (p - q) + beta_v (p' - q'),
 * whose characteristic polynomial is det f(lambda) of eq. (19) divided by
 * J_T J_B.  dgeev gives the roots and the modes; their condition decides
 * whether the slip phase uses the modal form (18) or the matrix exponential.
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
 * (ki k)), velocity block diag(J_T, J_B). */
static double slip_dual_norm(const ss_params *p, const double l[4])
{
    double k = p->k, ki = p->kappa_i;
    double pos = (k * l[0] * l[0] + 2 * k * l[0] * l[2] + (ki + k) * l[2] * l[2])
                 / (ki * k);
    return sqrt(pos + l[1] * l[1] / p->J_T + l[3] * l[3] / p->J_B);
}

static int cmp_root(double complex a, double complex b)
{
    if (creal(a) != creal(b))
        return creal(a) < creal(b) ? -1 : 1;
    if (cimag(a) != cimag(b))
        return cimag(a) < cimag(b) ? -1 : 1;
    return 0;
}

/* Singular values of a real 4 x 4 matrix M (row-major, overwritten) by
 * one-sided Jacobi (Hestenes): plane rotations J of pairs of columns until
 * all columns of M J are orthogonal to rounding; their norms are then the
 * singular values, small ones to high relative accuracy.  Returns the
 * 2-norm condition number and, if it is finite, the inverse
 *     M^{-1} = J diag(1 / sigma^2) (M J)^T
 * in Minv (backward stable like an LU inverse: errors of order eps cond). */
static double real_svd_inverse(double M[16], double Minv[16])
{
    double J[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    for (int sweep = 0; sweep < 30; sweep++) {
        int rotated = 0;
        for (int p = 0; p < 3; p++)
            for (int q = p + 1; q < 4; q++) {
                double al = 0, be = 0, ga = 0;
                for (int i = 0; i < 4; i++) {
                    al += M[4 * i + p] * M[4 * i + p];
                    be += M[4 * i + q] * M[4 * i + q];
                    ga += M[4 * i + p] * M[4 * i + q];
                }
                if (!(ga * ga > DBL_EPSILON * DBL_EPSILON * al * be))
                    continue;
                rotated = 1;
                double ze = (be - al) / (2 * ga), az = fabs(ze);
                /* the smaller root of t^2 + 2 ze t - 1 = 0 */
                double t = (ze >= 0 ? 1 : -1)
                           / (az < 1e150 ? az + sqrt(1 + az * az) : 2 * az);
                double c = 1 / sqrt(1 + t * t), sn = c * t;
                for (int i = 0; i < 4; i++) {
                    double x = M[4 * i + p], y = M[4 * i + q];
                    M[4 * i + p] = c * x - sn * y;
                    M[4 * i + q] = sn * x + c * y;
                    x = J[4 * i + p];
                    y = J[4 * i + q];
                    J[4 * i + p] = c * x - sn * y;
                    J[4 * i + q] = sn * x + c * y;
                }
            }
        if (!rotated)
            break;
    }
    double s2[4], smax = 0, smin = INFINITY;
    for (int j = 0; j < 4; j++) {
        s2[j] = 0;
        for (int i = 0; i < 4; i++)
            s2[j] += M[4 * i + j] * M[4 * i + j];
        smax = fmax(smax, s2[j]);
        smin = fmin(smin, s2[j]);
    }
    if (!(smin > 0))
        return INFINITY;
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 4; k++) {
            double acc = 0;
            for (int j = 0; j < 4; j++)
                acc += J[4 * i + j] * M[4 * k + j] / s2[j];
            Minv[4 * i + k] = acc;
        }
    return sqrt(smax / smin);
}

int ss__slip_basis_init(const ss_params *p, slip_basis *b, ss_slip_modes *m,
                        ss_error *err)
{
    if (!(p->kappa_i > 0))
        return ss_error_set(err, SS_EDOMAIN,
                            "kappa_i = 0: the slip phase has no constant "
                            "particular solution (eq. (21) divides by "
                            "kappa_i); the closed form needs kappa_i > 0");
    memset(b, 0, sizeof *b);
    memset(m, 0, sizeof *m);
    ss_slip_matrix(p, b->A);

    /* dgeev through the Fortran interface: LAPACKE's row-major wrapper
     * would query the workspace (a second dgeev call) and transpose both
     * matrices, some 20% more on a 4 x 4.
     * A goes in column-major; LWORK = 4 N is the documented minimum with
     * right eigenvectors (for N = 4 the blocked code is never used). */
    double a[16], wr[4], wi[4], vr[16], vc[16], work[16];
    lapack_int n4 = 4, one = 1, lwork = 16, info = 0;
    for (int i = 0; i < 16; i++) {
        if (!isfinite(b->A[i]))
            return ss_error_set(err, SS_ELAPACK, "dgeev: the slip matrix "
                                "is not finite");
        a[4 * (i % 4) + i / 4] = b->A[i];
    }
    LAPACK_dgeev("N", "V", &n4, a, &n4, wr, wi, NULL, &one, vc, &n4, work,
                 &lwork, &info);
    if (info != 0)
        return ss_error_set(err, SS_ELAPACK, "dgeev failed (info = %d)",
                            (int)info);
    for (int i = 0; i < 16; i++)
        vr[i] = vc[4 * (i % 4) + i / 4]; /* back to row-major */

    /* Unpack LAPACK's real storage of conjugate pairs into complex modes. */
    double complex lam[4], V[16];
    for (int j = 0; j < 4; j++) {
        lam[j] = wr[j] + I * wi[j];
        if (wi[j] > 0 && j < 3) {
            for (int i = 0; i < 4; i++) {
                V[4 * i + j] = vr[4 * i + j] + I * vr[4 * i + j + 1];
                V[4 * i + j + 1] = vr[4 * i + j] - I * vr[4 * i + j + 1];
            }
            lam[j + 1] = wr[j + 1] + I * wi[j + 1];
            j++;
        } else {
            for (int i = 0; i < 4; i++)
                V[4 * i + j] = vr[4 * i + j];
        }
    }
    /* Sort modes by (re, im); insertion sort on 4 columns. */
    for (int j = 1; j < 4; j++)
        for (int r = j; r > 0 && cmp_root(lam[r], lam[r - 1]) < 0; r--) {
            double complex t = lam[r];
            lam[r] = lam[r - 1];
            lam[r - 1] = t;
            for (int i = 0; i < 4; i++) {
                t = V[4 * i + r];
                V[4 * i + r] = V[4 * i + r - 1];
                V[4 * i + r - 1] = t;
            }
        }
    /* Unit columns (dgeev already gives them; renormalise after unpacking). */
    for (int r = 0; r < 4; r++) {
        double nrm = 0;
        for (int i = 0; i < 4; i++)
            nrm += creal(V[4 * i + r] * conj(V[4 * i + r]));
        nrm = sqrt(nrm);
        for (int i = 0; i < 4; i++)
            V[4 * i + r] /= nrm;
    }

    memcpy(b->lam, lam, sizeof lam);
    memcpy(b->V, V, sizeof V);
    /* Kept modes: dgeev returns a conjugate pair with exactly equal real
     * parts and opposite imaginary parts, and the unpacking above makes
     * their columns exact conjugates. */
    b->nm = 0;
    int unpaired = 0;
    for (int r = 0; r < 4; r++) {
        int pair = 0;
        for (int q = 0; q < 4; q++)
            pair |= q != r && lam[q] == conj(lam[r]) && cimag(lam[r]) != 0;
        unpaired |= !pair && cimag(lam[r]) != 0;
        if (pair && cimag(lam[r]) < 0)
            continue; /* summed with its conjugate */
        int j = b->nm++;
        b->mode[j] = r;
        b->wt[j] = pair ? 2 : 1;
        b->sig[j] = creal(lam[r]);
        b->om[j] = pair ? cimag(lam[r]) : 0;
        b->lam2[j] = creal(lam[r] * conj(lam[r]));
    }

    /* 2-norm condition number and inverse of V.  A pair's columns are
     * [v, conj v] = [sqrt2 Re v, sqrt2 Im v] U with U = [[1, 1], [i, -i]]
     * / sqrt2 unitary, so V = R U has the singular values of the real matrix
     * R of those columns (a real root's column as it is), and
     * V^{-1} = U^H R^{-1}: the rows of v and conj v are
     * (row_c -+ i row_{c+1}) / sqrt2 of R^{-1}. */
    double R[16], Rinv[16];
    int col[4];
    for (int j = 0, c = 0; j < b->nm; j++) {
        int r = b->mode[j];
        double w = b->wt[j] == 2 ? sqrt(2.0) : 1;
        col[j] = c;
        for (int i = 0; i < 4; i++)
            R[4 * i + c] = w * creal(V[4 * i + r]);
        c++;
        if (b->wt[j] == 2) {
            for (int i = 0; i < 4; i++)
                R[4 * i + c] = w * cimag(V[4 * i + r]);
            c++;
        }
    }
    /* (a complex root without its conjugate cannot come from dgeev; if it
     * did, the sums over kept modes would be wrong: no modal form) */
    double R0[16];
    memcpy(R0, R, sizeof R);
    double cond = unpaired ? INFINITY : real_svd_inverse(R, Rinv);
    if (isfinite(cond)) {
        /* one step of Newton-Schulz, X + X (I - R X), takes the residual
         * of the inverse down to that of an LU inverse */
        double E[16], X[16];
        memcpy(X, Rinv, sizeof X);
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 4; k++) {
                double acc = i == k;
                for (int l = 0; l < 4; l++)
                    acc -= R0[4 * i + l] * X[4 * l + k];
                E[4 * i + k] = acc;
            }
        for (int i = 0; i < 4; i++)
            for (int k = 0; k < 4; k++) {
                double acc = 0;
                for (int l = 0; l < 4; l++)
                    acc += X[4 * i + l] * E[4 * l + k];
                Rinv[4 * i + k] = X[4 * i + k] + acc;
            }
    }

    b->modal = cond <= SS_MODAL_CONDITION_MAX;
    if (b->modal)
        for (int j = 0; j < b->nm; j++) {
            int r = b->mode[j], c = col[j];
            if (b->wt[j] == 1) {
                for (int l = 0; l < 4; l++)
                    b->Vinv[4 * r + l] = Rinv[4 * c + l];
                continue;
            }
            int rc = -1; /* the conjugate member */
            for (int q = 0; q < 4; q++)
                if (q != r && lam[q] == conj(lam[r]))
                    rc = q;
            double h = sqrt(0.5);
            for (int l = 0; l < 4; l++) {
                double re = h * Rinv[4 * c + l], im = h * Rinv[4 * (c + 1) + l];
                b->Vinv[4 * r + l] = re - I * im;
                b->Vinv[4 * rc + l] = re + I * im;
            }
        }

    /* Corrected particular solution, eq. (21) with ERRATA item 2. */
    double wcf = p->W * p->C_f;
    b->d1 = -wcf / p->kappa_i;
    b->d2 = -wcf * (1.0 / p->kappa_i + 1.0 / p->k);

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
            double complex ph = cabs(k1) >= cabs(k2) ? k1 : k2;
            ph = ph / cabs(ph);
            k1 /= ph;
            k2 /= ph;
            double nk = sqrt(creal(k1 * conj(k1)) + creal(k2 * conj(k2)));
            m->k0_re[r][0] = creal(k1) / nk;
            m->k0_im[r][0] = cimag(k1) / nk;
            m->k0_re[r][1] = creal(k2) / nk;
            m->k0_im[r][1] = cimag(k2) / nk;
        }
        m->d[0] = b->d1;
        m->d[1] = b->d2;
        m->e[0] = m->e[1] = p->Omega_0;
        m->condition = cond;
        m->modal = b->modal;
    }
    return SS_OK;
}

int ss_slip_modes_compute(const ss_params *p, ss_slip_modes *m, ss_error *err)
{
    slip_basis b;
    gsl_set_error_handler_off(); /* GSL must report, never abort */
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

int ss__slip_expm_apply(const slip_basis *b, double s, const double z0[4],
                        double z[4])
{
    double ea[16];
    if (ss__expm(b->A, s, ea) != SS_OK)
        return SS_EGSL;
    for (int i = 0; i < 4; i++) {
        z[i] = 0;
        for (int j = 0; j < 4; j++)
            z[i] += ea[4 * i + j] * z0[j];
    }
    return SS_OK;
}
