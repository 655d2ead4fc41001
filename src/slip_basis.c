/* slip_basis.c: the slip phase's basis, eqs. (18)-(22): the modes of eq.
 * (20) and V^{-1} in closed form on the roots of eq. (19) (eig.c), whose
 * condition decides whether the slip phase uses the modal form (18) or
 * the block-diagonal one (slip_blocks.c); the particular solution, eq.
 * (21), and the dual norms that bound the event function.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include "piecewise_impl.h"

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

static int cmp_root(double complex a, double complex b)
{
    if (creal(a) != creal(b))
        return creal(a) < creal(b) ? -1 : 1;
    if (cimag(a) != cimag(b))
        return cimag(a) < cimag(b) ? -1 : 1;
    return 0;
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

/* The roots of eq. (19): LAPACK's, polished on the quartic (eig.c),
 * sorted by (re, im); for kappa_i = 0 the one of least modulus is 0. */
static int slip_roots(const ss_params *p, double complex lam[4],
                      ss_error *err)
{
    int ki0 = p->kappa_i == 0;
    double wr[4], wi[4];
    int st = ss__slip_roots_lapack(p, wr, wi, err);
    if (st != SS_OK)
        return st;
    ss__slip_roots_polish(p, wr, wi);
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
    for (int j = 0; j < 4; j++)
        lam[j] = CMPLX(wr[j], wi[j]);
    /* Sort by (re, im); insertion sort on 4 roots. */
    for (int j = 1; j < 4; j++)
        for (int r = j; r > 0 && cmp_root(lam[r], lam[r - 1]) < 0; r--) {
            double complex t = lam[r];
            lam[r] = lam[r - 1];
            lam[r - 1] = t;
        }
    return SS_OK;
}

void ss__slip_mode_keep(slip_basis *b, int r, double complex lam, int pair)
{
    int j = b->nm++;
    b->lam[r] = lam;
    b->mode[j] = r;
    b->wt[j] = pair ? 2 : 1;
    b->sig[j] = creal(lam);
    b->om[j] = pair ? cimag(lam) : 0;
    b->lam2[j] = creal(lam * conj(lam));
    b->lamabs[j] = sqrt(b->lam2[j]);
    b->lam_max = ss__fmax(b->lam_max, b->lamabs[j]);
    /* 1 / lambda (a kept lambda != 0) */
    b->ilam_re[j] = creal(lam) / b->lam2[j];
    b->ilam_im[j] = -cimag(lam) / b->lam2[j];
    b->vec = ss__mode_exp_kind(b->nm);
}

/* The kept modes of the sums over modes (slip_basis.nm, mode, wt): a
 * conjugate pair once, by its member with Im lambda > 0, a real root
 * alone, the zero root of kappa_i = 0 not at all (its index: *zero_out);
 * conj_of[r], the index of the conjugate of root r (-1: none).  Returns 1 where a complex root has no
 * conjugate (V is then taken as singular). */
static int keep_modes(slip_basis *b, const double complex lam[4],
                      int conj_of[4], int *zero_out)
{
    /* Kept modes: dgeev returns a conjugate pair with exactly equal real
     * parts and opposite imaginary parts. */
    b->nm = 0;
    int unpaired = 0, zero_mode = -1;
    for (int r = 0; r < 4; r++)
        conj_of[r] = -1;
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
        ss__slip_mode_keep(b, r, lam[r], pair);
    }
    *zero_out = zero_mode;
    return unpaired;
}

/* The unit modes V of eq. (20) and V^{-1} in closed form; *singular
 * where w^T v vanishes (a double root). */
static int closed_form_modes(const ss_params *p, const double complex lam[4],
                             const int conj_of[4], double complex V[16],
                             double complex Vinv[16], int *singular_out,
                             ss_error *err)
{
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
    int singular = 0;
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
    *singular_out = singular;
    return SS_OK;
}

/* One Newton-Schulz step on V^{-1}, and the Frobenius condition
 * number of the unit modes. */
static double refine_inverse(const slip_basis *b, const double complex V[16],
                             double complex Vinv[16], const int conj_of[4],
                             int zero_mode)
{
    /* Near a double root the roots' rounding leaves w_r^T v_s of order
     * eps cond^2 for r != s; one Newton-Schulz step X + X (I - V X)
     * takes the residual of the inverse down to that of an LU inverse.
     * Columns of V and rows of X come in conjugate pairs (or are real), so
     * V X = sum over the kept modes of wt Re(v_r x_r^T) is real, and so is
     * R = I - V X: the step costs a real 4x4 product per kept row instead
     * of two complex 4x4 products. */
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
    double cond = 2 * sqrt(vinv_f2);
    return isfinite(cond) ? cond : INFINITY;
}

/* The modal form where the modes are well conditioned, else the
 * block-diagonal one (slip_blocks.c); then the scan's grid. */
static void choose_form(slip_basis *b, const double complex lam[4],
                        const double complex V[16],
                        const double complex Vinv[16], int singular,
                        double cond)
{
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
        memcpy(b->Vinv, Vinv, sizeof b->Vinv);
    else
        ss__slip_blocks_init(b, lam);
    ss__slip_scan_init(b);
}

static void particular_solution(const ss_params *p, slip_basis *b)
{
    /* Corrected particular solution, eq. (21) with ERRATA item 2.  For
     * kappa_i = 0 none is constant: the string drifts at the speed c of
     * J_T p'' = 0 = -kappa_p c - W C_f with u = W C_f (p - q = W C_f / k),
     * y = (c s, c, c s - W C_f / k, c) for slip+ (ss_piecewise adds the
     * ramp c s). */
    int ki0 = p->kappa_i == 0;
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
}

static void event_bounds(const ss_params *p, slip_basis *b)
{
    /* Event functional bounds: g = Omega_0 + q' is e4 . z, g'' = (A^2 z)_4. */
    double e4[4] = {0, 0, 0, 1}, r2[4] = {0, 0, 0, 0};
    for (int j = 0; j < 4; j++)
        for (int l = 0; l < 4; l++)
            r2[j] += b->A[12 + l] * b->A[4 * l + j];
    b->n_g = slip_dual_norm(p, e4);
    b->n_g2 = slip_dual_norm(p, r2);
    memcpy(b->r2, r2, sizeof r2);
}

/* The eigen-structure as ss_slip_modes reports it: the roots, the modes'
 * (alpha, theta) components k0 of eq. (20), d and e of eqs. (21)-(22). */
static void modes_of(const ss_params *p, const slip_basis *b,
                     const double complex lam[4], const double complex V[16],
                     double cond, ss_slip_modes *m)
{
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

int ss__slip_basis_init(const ss_params *p, slip_basis *b, ss_slip_modes *m,
                        ss_error *err)
{
    /* kappa_i = 0 (a proportional drive) makes lambda = 0 a root, of the
     * whole string's drift (1, 0, 1, 0); with kappa_p = 0 too it is
     * double (the top drive is not driven at all), and V singular */
    if (p->kappa_i == 0 && !(p->kappa_p > 0))
        return ss_error_set(err, SS_EDOMAIN,
                            "kappa_i = kappa_p = 0: no drive (lambda = 0 is "
                            "a double root of eq. (19)); the closed form "
                            "needs kappa_p > 0 or kappa_i > 0");
    memset(b, 0, sizeof *b);
    memset(m, 0, sizeof *m);
    ss_slip_matrix(p, b->A);
    double complex lam[4], V[16], Vinv[16];
    int st = slip_roots(p, lam, err);
    if (st != SS_OK)
        return st;
    memcpy(b->lam, lam, sizeof lam);
    int conj_of[4], zero_mode, singular = 0;
    int unpaired = keep_modes(b, lam, conj_of, &zero_mode);
    b->inv_JT = 1 / p->J_T;
    b->inv_JB = 1 / p->J_B;
    if ((st = closed_form_modes(p, lam, conj_of, V, Vinv, &singular, err))
        != SS_OK)
        return st;
    singular |= unpaired;
    memcpy(b->V, V, sizeof V);
    double cond = singular ? INFINITY
                           : refine_inverse(b, V, Vinv, conj_of, zero_mode);
    choose_form(b, lam, V, Vinv, singular, cond);
    particular_solution(p, b);
    event_bounds(p, b);
    if (m)
        modes_of(p, b, lam, V, cond, m);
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
