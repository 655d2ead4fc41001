/* test_eig.c: slip-phase eigen-structure (19)-(22) against independent
 * computations: the quartic's roots by gsl_poly_complex_solve, the residual
 * f(lambda_r) k0 = 0 of eq. (20), the modes against dgeev's eigenvectors,
 * and the particular solution substituted
 * into (10)-(11).  Also the switch from the modal basis to the matrix
 * exponential near a repeated root, and the modal basis' condition number
 * (Frobenius) and inverse (from the left modes of eq. (20)) against
 * LAPACK's zgesvd and zgetri.
 *
 * Public API (stickslip.h): table2_and_others, particular_solution,
 * modal_switch, kappa_i_zero (ss_slip_modes_compute, ss_slip_quartic,
 * ss_slip_matrix).  Internal (slip_phase.h), since what they check is not
 * public: modes_against_dgeev_vectors and modal_basis_against_lapack
 * (the basis' V and V^{-1} that the slip phase multiplies; ss_slip_modes
 * has k0 of eq. (20), checked publicly by check_vectors, not V or
 * V^{-1}); eigenvalues_as_accurate_as_dgeev,
 * eigenvalues_within_lapack_error_bound and roots_polished_on_the_quartic
 * (the roots before and after the polish, ss__slip_roots_lapack);
 * block_form_against_van_loan (the block form off the modal basis against
 * Van Loan's); mode_exponentials_every_path (mode_exp.c's paths). */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <string.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include <gsl/gsl_poly.h>
#include <lapacke.h>
#include "stickslip/stickslip.h"
#include "slip_phase.h"
#include "support/rng.h"

static void quartic_roots(const ss_params *p, double complex z[4])
{
    double a[5], zz[8];
    ss_slip_quartic(p, a);
    gsl_poly_complex_workspace *w = gsl_poly_complex_workspace_alloc(5);
    assert_int_equal(gsl_poly_complex_solve(a, 5, w, zz), 0);
    gsl_poly_complex_workspace_free(w);
    for (int i = 0; i < 4; i++)
        z[i] = zz[2 * i] + I * zz[2 * i + 1];
}

/* Every eigenvalue equals a distinct quartic root within rtol relative. */
static void check_roots(const ss_params *p, double rtol)
{
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(p, &m, NULL), SS_OK);
    double complex z[4];
    quartic_roots(p, z);
    int used[4] = {0, 0, 0, 0};
    for (int r = 0; r < 4; r++) {
        double complex l = m.lambda_re[r] + I * m.lambda_im[r];
        int best = -1;
        double bd = INFINITY;
        for (int j = 0; j < 4; j++)
            if (!used[j] && cabs(z[j] - l) < bd)
                bd = cabs(z[j] - l), best = j;
        used[best] = 1;
        if (bd > rtol * cabs(l))
            fail_msg("root %d: |%.17g%+.17gi - quartic| = %g (rel %g)", r,
                     creal(l), cimag(l), bd, bd / cabs(l));
    }
}

/* Sum of the magnitudes of the monomials of entry (i, j) of f(lambda): the
 * scale of its rounding error. */
static double f_scale(const ss_params *p, int i, int j, double complex l)
{
    double a = cabs(l), kp = p->kappa_p, ki = p->kappa_i, k = p->k;
    double bv = p->beta_v;
    if (i == 0 && j == 0)
        return p->J_T * a * a + (kp + bv) * a + (ki + k);
    if (i == 1 && j == 1)
        return p->J_B * a * a + bv * a + k;
    return bv * a + k;
}

static double complex f_entry(const ss_params *p, int i, int j,
                              double complex l)
{
    /* eq. (19) */
    double kp = p->kappa_p, ki = p->kappa_i, k = p->k, bv = p->beta_v;
    if (i == 0 && j == 0)
        return p->J_T * l * l + (kp + bv) * l + (ki + k);
    if (i == 1 && j == 1)
        return p->J_B * l * l + bv * l + k;
    return -bv * l - k;
}

static void check_vectors(const ss_params *p, double tol)
{
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(p, &m, NULL), SS_OK);
    for (int r = 0; r < 4; r++) {
        double complex l = m.lambda_re[r] + I * m.lambda_im[r];
        double complex k0[2] = {m.k0_re[r][0] + I * m.k0_im[r][0],
                                m.k0_re[r][1] + I * m.k0_im[r][1]};
        assert_true(fabs(cabs(k0[0]) * cabs(k0[0]) + cabs(k0[1]) * cabs(k0[1])
                         - 1) < 1e-14);
        /* the phase convention of ss_slip_modes: the larger component is
         * real and positive, exactly */
        int big = cabs(k0[1]) > cabs(k0[0]);
        assert_true(m.k0_im[r][big] == 0 && m.k0_re[r][big] > 0);
        for (int i = 0; i < 2; i++) {
            double complex res = f_entry(p, i, 0, l) * k0[0]
                                 + f_entry(p, i, 1, l) * k0[1];
            /* scale: the size of the terms in row i */
            double sc = f_scale(p, i, 0, l) + f_scale(p, i, 1, l);
            if (cabs(res) > tol * sc)
                fail_msg("f(lambda_%d) k0 row %d residual %g (scale %g)", r, i,
                         cabs(res), sc);
        }
    }
}

static void table2_and_others(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    double sets[][4] = {/* kappa_p, kappa_i, beta_v, J_T */
                        {750, 50, 0, p.J_T},  {50, 750, 0, p.J_T},
                        {50, 750, 150, p.J_T}, {50, 750, 250, 300},
                        {2000, 5, 1e4, 50},   {1, 1e4, 0, 1e4}};
    for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++) {
        p.kappa_p = sets[i][0];
        p.kappa_i = sets[i][1];
        p.beta_v = sets[i][2];
        p.J_T = sets[i][3];
        check_roots(&p, 1e-12);
        check_vectors(&p, 1e-13);
    }
}

/* d of eq. (21), corrected: alpha = Omega t + d1, theta = Omega t + d2 solve
 * (10)-(11) with sgn = +1: kappa_i d1 + u = 0 and u = W C_f. */
static void particular_solution(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.beta_v = 77;
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    double u = p.k * (m.d[0] - m.d[1]); /* velocities equal: no beta_v term */
    assert_true(fabs(p.kappa_i * m.d[0] + u) < 1e-12 * p.W * p.C_f);
    assert_true(fabs(-u + p.W * p.C_f) < 1e-12 * p.W * p.C_f);
    assert_true(m.d[0] < 0 && m.d[1] < m.d[0]); /* the top drive lags */
    assert_true(m.e[0] == p.Omega_0 && m.e[1] == p.Omega_0);
}

/* kappa_p* where the slower pair of roots is double (complex -> real). */
static double double_root_gain(ss_params *p)
{
    double lo = 600, hi = 700; /* complex at lo, real at hi (J_T = 2000) */
    ss_slip_modes m;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        p->kappa_p = mid;
        assert_int_equal(ss_slip_modes_compute(p, &m, NULL), SS_OK);
        int complex_pair = m.lambda_im[0] != 0 || m.lambda_im[1] != 0;
        /* the real pair sits at indices 0,1 once sorted (left of -0.03) */
        if (complex_pair && fabs(m.lambda_im[0]) < 0.5)
            lo = mid;
        else
            hi = mid;
        if (hi - lo < 1e-13 * hi)
            break;
    }
    return 0.5 * (lo + hi);
}

static void modal_switch(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.J_T = 2000;
    double kstar = double_root_gain(&p);
    ss_slip_modes m;
    p.kappa_p = kstar;
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    assert_true(m.condition > SS_MODAL_CONDITION_MAX);
    assert_int_equal(m.modal, 0);
    /* the switch is on the scale-free condition rho(|V| |V^{-1}|), about
     * cond_F / 5 here (eig.c) */
    p.kappa_p = kstar + 1e-5; /* cond_F ~ 7.1e4, rho ~ 1.4e4: past it */
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    assert_int_equal(m.modal, 0);
    p.kappa_p = kstar + 1e-4; /* cond_F ~ 2.2e4, rho ~ 4.4e3: before it */
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    assert_true(m.condition > SS_MODAL_CONDITION_MAX);
    assert_int_equal(m.modal, 1);
    p.kappa_p = kstar + 1e-3; /* cond_F ~ 7.1e3 */
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    assert_true(m.condition < SS_MODAL_CONDITION_MAX);
    assert_int_equal(m.modal, 1);
    /* roots stay accurate on the modal side; near the double root the
     * quartic's own roots lose half the digits, so compare at sqrt(eps) */
    check_roots(&p, 1e-12);
    p.kappa_p = kstar;
    check_roots(&p, 1e-6);
}

/* The modes of eq. (20) against dgeev's own right eigenvectors of A: each
 * unit mode is parallel to LAPACK's for the same root, |v^H u| = 1. */
static void modes_against_dgeev_vectors(void **state)
{
    (void)state;
    const double cases[][4] = {/* J_T, kappa_p, kappa_i, beta_v */
                               {500, 50, 750, 0}, {500, 750, 50, 0},
                               {300, 50, 750, 250}, {50, 2000, 5, 1e4},
                               {1e4, 1, 1e4, 0}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ss_params p;
        ss_params_default(&p);
        p.J_T = cases[c][0];
        p.kappa_p = cases[c][1];
        p.kappa_i = cases[c][2];
        p.beta_v = cases[c][3];
        slip_basis b;
        ss_slip_modes m;
        assert_int_equal(ss__slip_basis_init(&p, &b, &m, NULL), SS_OK);
        double A[16], wr[4], wi[4], vr[16];
        ss_slip_matrix(&p, A);
        assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'V', 4, A, 4, wr,
                                       wi, NULL, 1, vr, 4), 0);
        for (int j = 0; j < 4; j++) {
            /* LAPACK's vector for root j (a pair stored as Re, Im columns) */
            double complex u[4], l = wr[j] + I * wi[j];
            int jr = wi[j] < 0 ? j - 1 : j, sg = wi[j] < 0 ? -1 : 1;
            for (int i = 0; i < 4; i++)
                u[i] = vr[4 * i + jr]
                       + (wi[j] != 0 ? sg * I * vr[4 * i + jr + 1] : 0);
            int r = -1;
            for (int q = 0; q < 4; q++)
                if (cabs(b.lam[q] - l) <= 1e-12 * cabs(l))
                    r = q;
            assert_true(r >= 0);
            double complex dot = 0;
            double nu = 0;
            for (int i = 0; i < 4; i++) {
                dot += conj(b.V[4 * i + r]) * u[i];
                nu += creal(u[i] * conj(u[i]));
            }
            double par = cabs(dot) / sqrt(nu);
            if (fabs(par - 1) > 1e-12)
                fail_msg("case %zu root %d: |v^H u| = %.17g", c, j, par);
        }
    }
}

/* Slip matrices for the root tests: Table 2 and the slip-stick gains,
 * a double root (at J_T = 2000), a tiny bit against a stiff string,
 * extreme ratios and scales.  Columns J_T, J_B, k, kappa_p, kappa_i,
 * beta_v. */
enum { NROOT_CASES = 7 };
static const double ROOT_CASES[NROOT_CASES][6] = {
    {500, 394.2, 861, 50, 750, 0},
    {500, 394.2, 861, 750, 50, 0},
    {2000, 394.2, 861, 697.61430520235012, 1e-9, 0},
    {500, 1e-6, 1e6, 50, 750, 1e4},
    {1e4, 394.2, 1e6, 1, 1e4, 0},
    {500, 394.2, 861, 50, 750, 1e4},
    {1e-3, 1e3, 1e-3, 1e3, 1e-3, 0}};

static ss_params root_case(const double c[6])
{
    ss_params p;
    ss_params_default(&p);
    p.J_T = c[0];
    p.J_B = c[1];
    p.k = c[2];
    p.kappa_p = c[3];
    p.kappa_i = c[4];
    p.beta_v = c[5];
    return p;
}

/* A root of eq. (19)'s quartic to long double precision: Newton's method
 * from z on the coefficients formed in long double. */
static long double complex quartic_root_ld(const ss_params *p,
                                           long double complex z)
{
    long double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v,
                kp = p->kappa_p, ki = p->kappa_i;
    long double a[5] = {ki * k, kp * k + ki * bv,
                        JT * k + kp * bv + (ki + k) * JB,
                        JT * bv + (kp + bv) * JB, JT * JB};
    for (int it = 0; it < 40; it++) {
        long double complex v = a[4], d = 0;
        for (int i = 3; i >= 0; i--) {
            d = d * z + v;
            v = v * z + a[i];
        }
        if (d == 0)
            break;
        z -= v / d;
    }
    return z;
}

/* The root (wr + i wi)[q] nearest z. */
static double complex nearest_root(const double wr[4], const double wi[4],
                                   double complex z)
{
    int q = 0;
    for (int r = 1; r < 4; r++)
        if (cabs(CMPLX(wr[r], wi[r]) - z) < cabs(CMPLX(wr[q], wi[q]) - z))
            q = r;
    return CMPLX(wr[q], wi[q]);
}

/* The eigenvalues against dgeev's own: the LAPACK stage (dgebal, the
 * Householder reduction of eig.c, dlahqr) reduces A by the same
 * similarities as dgeev, in another order of rounding, so its roots need
 * not be dgeev's bit for bit; they must be as accurate.  Against the
 * quartic's roots in long double, each is within 4 times dgeev's error
 * plus 4 eps |A| (both are backward stable: eps |A| is the scale of
 * either's error where a root is well conditioned, as in these cases; the
 * next test weighs the condition), on balanced, permuted and extreme
 * matrices; past
 * dgeev's rescaling threshold the stage is dgeev itself, bit for bit
 * (its modes then overflow). */
static void eigenvalues_as_accurate_as_dgeev(void **state)
{
    (void)state;
    static const double huge_k[6] = {1, 1, 1e150, 1, 1, 0};
    double worst = 0;
    for (size_t c = 0; c <= NROOT_CASES; c++) {
        ss_params p = root_case(c < NROOT_CASES ? ROOT_CASES[c] : huge_k);
        double lr[4], li[4];
        ss_error e;
        if (ss__slip_roots_lapack(&p, lr, li, &e) != SS_OK)
            fail_msg("case %zu: %s", c, e.message);
        double A[16], wr[4], wi[4], anorm = 0;
        ss_slip_matrix(&p, A);
        for (int i = 0; i < 16; i++)
            anorm += A[i] * A[i];
        anorm = sqrt(anorm);
        assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 4, A, 4, wr,
                                       wi, NULL, 1, NULL, 1), 0);
        for (int j = 0; j < 4; j++) {
            double complex w = CMPLX(wr[j], wi[j]);
            double complex l = nearest_root(lr, li, w); /* ours */
            if (c == NROOT_CASES) {
                if (l != w)
                    fail_msg("dgeev's fallback: root %.17g%+.17gi, dgeev "
                             "%.17g%+.17gi", creal(l), cimag(l), wr[j], wi[j]);
                continue;
            }
            long double complex z = quartic_root_ld(&p, w);
            double ew = (double)cabsl(w - z), el = (double)cabsl(l - z);
            double bound = 4 * ew + 4 * DBL_EPSILON * anorm;
            if (!(el <= bound))
                fail_msg("case %zu: root %.17g%+.17gi off by %.3g, dgeev's "
                         "%.17g%+.17gi by %.3g (|A| = %.3g)", c, creal(l),
                         cimag(l), el, wr[j], wi[j], ew, anorm);
            worst = fmax(worst, el / bound);
        }
    }
    print_message("    worst error over its bound: %.2g\n", worst);
}

/* The same on random slip matrices, against LAPACK's own error estimate
 * for each root, eps |A_bal| / rcond (dgeevx: the balanced norm and the
 * reciprocal condition number; the LAPACK Users' Guide's EERRBD): 2000
 * parameter sets log-uniform over J_T 1e-3..1e6, J_B 1e-6..1e6, k
 * 1e-3..1e8, kappa_p 1e-3..1e6, kappa_i 1e-6..1e6, beta_v 0 or
 * 1e-3..1e6.  dgeevx's own roots reach 12 times the estimate over 200 000
 * such sets, ours 11 (and dgeev's of A^T, 10): each of ours within 16
 * times it, and their worst within twice dgeevx's worst on the sample. */
static void eigenvalues_within_lapack_error_bound(void **state)
{
    (void)state;
    unsigned long long seed = 12345;
    double worst = 0, worst_lapack = 0;
    for (int c = 0; c < 2000; c++) {
        double u[7];
        for (int i = 0; i < 7; i++)
            u[i] = rng_uniform(&seed);
        static const double lo[6] = {1e-3, 1e-6, 1e-3, 1e-3, 1e-6, 1e-3},
                            hi[6] = {1e6, 1e6, 1e8, 1e6, 1e6, 1e6};
        double v[6];
        for (int i = 0; i < 6; i++)
            v[i] = exp(log(lo[i]) + (log(hi[i]) - log(lo[i])) * u[i]);
        if (u[6] < 0.3)
            v[5] = 0; /* beta_v */
        ss_params p = root_case(v);
        double lr[4], li[4];
        ss_error e;
        if (ss__slip_roots_lapack(&p, lr, li, &e) != SS_OK)
            fail_msg("case %d: %s", c, e.message);
        double A[16], wr[4], wi[4], vl[16], vr[16], scale[4], abnrm;
        double rconde[4], rcondv[4];
        lapack_int ilo, ihi;
        ss_slip_matrix(&p, A);
        assert_int_equal(LAPACKE_dgeevx(LAPACK_ROW_MAJOR, 'B', 'V', 'V', 'E',
                                        4, A, 4, wr, wi, vl, 4, vr, 4, &ilo,
                                        &ihi, scale, &abnrm, rconde, rcondv),
                         0);
        for (int j = 0; j < 4; j++) {
            double complex w = CMPLX(wr[j], wi[j]);
            double complex l = nearest_root(lr, li, w); /* ours */
            long double complex z = quartic_root_ld(&p, w);
            double bound = DBL_EPSILON * abnrm / rconde[j];
            double el = (double)cabsl(l - z) / bound;
            double ew = (double)cabsl(w - z) / bound;
            if (!(el <= 16))
                fail_msg("case %d: root %.17g%+.17gi off by %.3g times "
                         "LAPACK's estimate", c, creal(l), cimag(l), el);
            worst = fmax(worst, el);
            worst_lapack = fmax(worst_lapack, ew);
        }
    }
    print_message("    worst over LAPACK's estimate: %.2g (dgeevx's own "
                  "%.2g)\n", worst, worst_lapack);
    assert_true(worst <= 2 * worst_lapack);
}

/* The basis' roots, LAPACK's polished on the quartic, against the
 * quartic's roots in long double: within a few eps of each root's own
 * magnitude where the roots are apart, and never farther than LAPACK's.
 * The last case (a stiff string, J_B = 12.7 kg m^2, against a weak
 * integral gain, kappa_i = 0.52 N m) has LAPACK's slow pair off by 1e-11
 * relative, which a 50 s slip turned into 4e-9 rad (tests/test_piecewise.c
 * checks that run against the reference). */
static void roots_polished_on_the_quartic(void **state)
{
    (void)state;
    static const double stiff_slow[6] = {
        1169.7602967406583, 12.670166575679062, 42768.721080772128,
        4.4912910519672042, 0.52454557082349673, 2944.5785265547406};
    int n = NROOT_CASES + 1;
    double worst_lapack = 0;
    for (int c = 0; c < n; c++) {
        ss_params p = root_case(c < NROOT_CASES ? ROOT_CASES[c] : stiff_slow);
        slip_basis b;
        ss_slip_modes m;
        ss_error e;
        double lr[4], li[4];
        assert_int_equal(ss__slip_basis_init(&p, &b, &m, &e), SS_OK);
        assert_int_equal(ss__slip_roots_lapack(&p, lr, li, &e), SS_OK);
        for (int r = 0; r < 4; r++) {
            /* LAPACK's root nearest this one */
            double complex l0 = nearest_root(lr, li, b.lam[r]);
            long double complex z = quartic_root_ld(&p, b.lam[r]);
            double az = (double)cabsl(z);
            double err = (double)cabsl(b.lam[r] - z) / az,
                   err0 = (double)cabsl(l0 - z) / az;
            if (!(err <= err0 + 2 * DBL_EPSILON))
                fail_msg("case %d root %d: polished %.3g, LAPACK %.3g", c, r,
                         err, err0);
            if (c != 2 && !(err <= 8 * DBL_EPSILON))
                fail_msg("case %d root %d: %.17g%+.17gi, relative error "
                         "%.3g", c, r, creal(b.lam[r]), cimag(b.lam[r]),
                         err);
            if (c == n - 1)
                worst_lapack = fmax(worst_lapack, err0);
        }
    }
    print_message("    LAPACK's worst root in the stiff case: %.2g relative\n",
                  worst_lapack);
    assert_true(worst_lapack > 1e3 * DBL_EPSILON); /* (the case's point) */
}

/* kappa_i = 0: lambda = 0 is a root, exactly, with the drift mode (1, 0,
 * 1, 0); the others are the cubic's (det f / lambda) to 16 eps of its
 * terms; the particular
 * solution drifts at -W C_f / kappa_p.  With kappa_p = 0 too, the double
 * zero root is named. */
static void kappa_i_zero(void **state)
{
    (void)state;
    ss_params p;
    ss_error e;
    ss_params_default(&p);
    p.kappa_i = 0;
    p.kappa_p = 1000;
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(&p, &m, &e), SS_OK);
    int zeros = 0;
    double a[5];
    ss_slip_quartic(&p, a);
    for (int r = 0; r < 4; r++) {
        double complex l = CMPLX(m.lambda_re[r], m.lambda_im[r]);
        if (l == 0) {
            zeros++;
            /* the drift mode: equal components */
            assert_true(fabs(m.k0_re[r][0] - m.k0_re[r][1]) < 1e-15);
            continue;
        }
        /* a root of the cubic a4 l^3 + a3 l^2 + a2 l + a1 */
        double complex c = ((a[4] * l + a[3]) * l + a[2]) * l + a[1];
        double sc = ((a[4] * cabs(l) + a[3]) * cabs(l) + a[2]) * cabs(l)
                    + a[1];
        assert_true(cabs(c) <= 16 * DBL_EPSILON * sc);
    }
    assert_int_equal(zeros, 1);
    assert_true(m.modal);
    assert_true(fabs(m.e[0] - (p.Omega_0 - p.W * p.C_f / p.kappa_p))
                <= 4 * DBL_EPSILON * p.Omega_0);
    p.kappa_p = 0;
    assert_int_equal(ss_slip_modes_compute(&p, &m, &e), SS_EDOMAIN);
    assert_non_null(strstr(e.message, "kappa_p"));
}

/* The condition and V^{-1} of ss__slip_basis_init against zgesvd's cond_2
 * and an LU inverse (zgetrf, zgetri) of the same V, from cond ~ 1 to just
 * below the modal switch. */
static void modal_basis_against_lapack(void **state)
{
    (void)state;
    const double kstar = 697.61430520235012; /* double root at J_T = 2000 */
    const double cases[][4] = {/* J_T, kappa_p, kappa_i, beta_v */
                               {500, 50, 750, 0},    {500, 0, 0, 0},
                               {2000, kstar + 1e-3, 0, 0},
                               {2000, kstar + 1e-2, 0, 0},
                               {2000, 778, 0, 0},    {500, 3000, 0, 300},
                               {500, 0, 0, 1e4},     {500, 50, 750, 2000}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ss_params p;
        ss_params_default(&p);
        p.J_T = cases[c][0];
        p.kappa_p = cases[c][1];
        if (cases[c][2] > 0)
            p.kappa_i = cases[c][2];
        p.beta_v = cases[c][3];
        slip_basis b;
        ss_slip_modes m;
        assert_int_equal(ss__slip_basis_init(&p, &b, &m, NULL), SS_OK);
        assert_int_equal(b.modal, 1);
        lapack_complex_double vs[16], u1[1], vt1[1], vi[16];
        double sv[4], superb[3];
        memcpy(vs, b.V, sizeof vs);
        assert_int_equal(LAPACKE_zgesvd(LAPACK_ROW_MAJOR, 'N', 'N', 4, 4, vs, 4,
                                        sv, u1, 1, vt1, 1, superb), 0);
        double cond = sv[0] / sv[3];
        /* the Frobenius condition bounds cond_2 within a factor 4 */
        assert_true(m.condition >= cond * (1 - 1e-12));
        assert_true(m.condition <= 4 * cond * (1 + 1e-12));
        lapack_int ipiv[4];
        memcpy(vi, b.V, sizeof vi);
        assert_int_equal(LAPACKE_zgetrf(LAPACK_ROW_MAJOR, 4, 4, vi, 4, ipiv), 0);
        assert_int_equal(LAPACKE_zgetri(LAPACK_ROW_MAJOR, 4, vi, 4, ipiv), 0);
        double res = 0, diff = 0, res_lu = 0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double complex a = 0, a_lu = 0;
                for (int r = 0; r < 4; r++) {
                    a += b.V[4 * i + r] * b.Vinv[4 * r + j];
                    a_lu += b.V[4 * i + r] * vi[4 * r + j];
                }
                res = fmax(res, cabs(a - (i == j)));
                res_lu = fmax(res_lu, cabs(a_lu - (i == j)));
                diff = fmax(diff, cabs(b.Vinv[4 * i + j] - vi[4 * i + j]));
            }
        /* and is |V|_F |V^{-1}|_F of the LU inverse */
        double fv = 0, fvi = 0;
        for (int i = 0; i < 16; i++) {
            fv += creal(b.V[i] * conj(b.V[i]));
            fvi += creal(vi[i] * conj(vi[i]));
        }
        double cond_f = sqrt(fv * fvi);
        print_message("    cond_2 %.3g, cond_F %.3g (LU %.3g): |V V^-1 - I| "
                      "%.2e (LU %.2e), |V^-1 - V^-1_LU| %.2e\n", cond,
                      m.condition, cond_f, res, res_lu, diff);
        assert_true(fabs(m.condition - cond_f)
                    <= 16 * DBL_EPSILON * cond * cond * cond_f);
        assert_true(res <= 4 * DBL_EPSILON * cond);
        assert_true(diff <= 16 * DBL_EPSILON * cond * cond);
    }
}

/* e^{lambda s} - 1 of the kept modes (mode_exp.c), on every path the
 * machine has (scalar libm; glibc's vector math two or four at a time),
 * against the same formula in long double: within 8 eps of the terms it
 * combines, from s = 1e-9 (huge W: e^{lambda s} - 1 ~ lambda s) to 1e4 s
 * (|om s / 2| ~ 1e4, where the shifted cosine's rounding shows).  The
 * reference takes the arguments sig s and om s / 2 as rounded in double:
 * it checks the functions, not the rounding of their arguments. */
static void mode_exponentials_every_path(void **state)
{
    (void)state;
    const double cases[][4] = {/* kappa_p, kappa_i, beta_v, k (0: default) */
                               {50, 750, 0, 0}, {0, 0, 0, 0}, {500, 0, 1e4, 0},
                               {50, 750, 0, 1e6}}; /* (stiff: |om s| ~ 1e6) */
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ss_params p;
        ss_params_default(&p);
        p.kappa_p = cases[c][0];
        if (cases[c][1] > 0)
            p.kappa_i = cases[c][1];
        p.beta_v = cases[c][2];
        if (cases[c][3] > 0)
            p.k = cases[c][3];
        slip_basis b;
        ss_slip_modes m;
        assert_int_equal(ss__slip_basis_init(&p, &b, &m, NULL), SS_OK);
        double worst = 0;
        /* every path the machine has, whichever the build chose; each
         * also against the default (host-independent) path: within
         * 16 eps of the scale, the two paths' bounds of 8 eps added */
        slip_basis bd = b;
        bd.vec = SS_MODE_EXP_SCALAR;
        for (int q = SS_MODE_EXP_SCALAR; q <= ss__mode_exp_fastest(b.nm); q++) {
            b.vec = q;
            for (double s = 1e-9; s < 2e4; s *= 1.37) {
                double er[4], ei[4], ed[4], dr0[4], di0[4], dd0[4];
                ss__mode_expm1(&b, s, er, ei, ed);
                ss__mode_expm1(&bd, s, dr0, di0, dd0);
                for (int j = 0; j < b.nm; j++) {
                    /* (the arguments as the code rounds them) */
                    double x = b.sig[j] * s, hd = 0.5 * b.om[j] * s;
                    long double e1 = expm1l(x), h = hd, sh = sinl(h);
                    long double cm1 = -2 * sh * sh;
                    long double rr = e1 * (1 + cm1) + cm1;
                    long double ri = (1 + e1) * 2 * sh * cosl(h);
                    long double sc = fabsl(e1) + fabsl(cm1);
                    /* the cosine's argument h + pi/2 is rounded once */
                    long double sci = (1 + fabsl(e1)) * (fabsl(sh) + fabsl(h)
                                                  * (b.vec == SS_MODE_EXP_AVX2));
                    double dr = (double)(fabsl(er[j] - rr) / sc);
                    double di = sci > 0 ? (double)(fabsl(ei[j] - ri) / sci) : 0;
                    worst = fmax(worst, fmax(dr, di));
                    if (dr > 8 * DBL_EPSILON || di > 8 * DBL_EPSILON)
                        print_message("    path %d case %zu s %g mode %d: "
                                      "%.3g %.3g eps\n", b.vec, c, s, j,
                                      dr / DBL_EPSILON, di / DBL_EPSILON);
                    assert_true(dr <= 8 * DBL_EPSILON);
                    assert_true(di <= 8 * DBL_EPSILON);
                    assert_true(fabs(ed[j] - (double)(1 + e1))
                                <= 8 * DBL_EPSILON * (1 + fabs(ed[j] - 1)));
                    assert_true(fabs(er[j] - dr0[j])
                                <= 16 * DBL_EPSILON * (double)sc);
                    assert_true(fabs(ei[j] - di0[j])
                                <= 16 * DBL_EPSILON * (double)sci);
                }
            }
        }
        print_message("    case %zu: %d modes, paths 0..%d, worst error "
                      "%.2g eps\n", c, b.nm, ss__mode_exp_fastest(b.nm),
                      worst / DBL_EPSILON);
    }
}


/* Off the modal basis, the block-diagonal form (slip_blocks.c) against
 * Van Loan's 5x5 exponential it replaces: the change int_0^s e^{A r} f0
 * dr for f0 of every direction, at the double root of modal_switch, near
 * it, at near_repeated_eigenvalues' double root of test_stiff, and with a
 * stiff string beside a near-double slow pair (k = 1e7, J_B = 0.01; there
 * up to omega s = 1 of its 31623 rad/s mode, past which both forms'
 * phase errors, eps omega s, are what they compare); within 1e-12 to
 * 4e-12 (1e-10) of |dz| + s |f0| (measured 6e-14 to 8.5e-13, 1.7e-11).
 * The basis reproduces A to 1e-13 (1e-10) of |A_ij| + 1 (measured 2e-15,
 * 1.1e-11; it is balanced first: without dgebal 3.6e-7 on the stiff
 * case, whose k / J_B = 1e9 sits beside entries of 1). */
static void block_form_against_van_loan(void **state)
{
    (void)state;
    const double kstar = 697.61430520235012;
    struct {
        double JT, kp, ki, k, JB, smax, tol, rtol;
    } cs[] = {
        {2000, kstar, 50, 0, 0, 100, 1e-12, 1e-13},
        {2000, kstar + 1e-6, 50, 0, 0, 100, 1e-12, 1e-13},
        {2000, kstar + 1e-5, 50, 0, 0, 100, 1e-12, 1e-13},
        {0, 61.4944, 1.0000611604237122 * (1 + 1e-8), 0, 0, 100, 4e-12,
         1e-13},
        {0, 1224.7571187790663, 750, 1e7, 0.01, 3e-5, 1e-10, 1e-10},
    };
    for (size_t c = 0; c < sizeof cs / sizeof cs[0]; c++) {
        ss_params p;
        ss_params_default(&p);
        if (cs[c].JT > 0)
            p.J_T = cs[c].JT;
        p.kappa_p = cs[c].kp;
        p.kappa_i = cs[c].ki;
        if (cs[c].k > 0) {
            p.k = cs[c].k;
            p.J_B = cs[c].JB;
        }
        slip_basis b;
        ss_slip_modes m;
        assert_int_equal(ss__slip_basis_init(&p, &b, &m, NULL), SS_OK);
        assert_false(b.modal);
        assert_true(b.blocks);
        double res = 0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double acc = 0;
                for (int k = 0; k < 4; k++)
                    for (int l = k / 2 * 2; l < k / 2 * 2 + 2; l++)
                        acc += b.Y[4 * i + k] * b.T[k / 2][2 * (k % 2) + l % 2]
                               * b.Yi[4 * l + j];
                res = fmax(res, fabs(acc - b.A[4 * i + j])
                                    / (1 + fabs(b.A[4 * i + j])));
            }
        double worst = 0;
        for (int d = 0; d < 5; d++) {
            double f0[4] = {d == 0, d == 1, d == 2, d == 3};
            if (d == 4) {
                f0[0] = 0.3;
                f0[1] = -2;
                f0[2] = 0.1;
                f0[3] = 17;
            }
            double fn = fabs(f0[0]) + fabs(f0[1]) + fabs(f0[2]) + fabs(f0[3]);
            for (double s = 1e-7 * cs[c].smax; s <= cs[c].smax; s *= 2.3) {
                double a[4], v[4], diff = 0, sc = s * fn;
                ss__slip_blocks_change(&b, s, f0, a);
                assert_int_equal(ss__slip_vanloan_change(&b, s, f0, v), SS_OK);
                for (int i = 0; i < 4; i++) {
                    diff = fmax(diff, fabs(a[i] - v[i]));
                    sc = fmax(sc, fabs(v[i]));
                }
                worst = fmax(worst, diff / sc);
            }
        }
        print_message("    case %zu: A reproduced to %.2g, change within %.2g "
                      "of Van Loan's (bound %.0e)\n", c, res, worst,
                      cs[c].tol);
        assert_true(res <= cs[c].rtol);
        assert_true(worst <= cs[c].tol);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table2_and_others),
        cmocka_unit_test(particular_solution),
        cmocka_unit_test(modal_switch),
        cmocka_unit_test(modal_basis_against_lapack),
        cmocka_unit_test(modes_against_dgeev_vectors),
        cmocka_unit_test(eigenvalues_as_accurate_as_dgeev),
        cmocka_unit_test(eigenvalues_within_lapack_error_bound),
        cmocka_unit_test(roots_polished_on_the_quartic),
        cmocka_unit_test(kappa_i_zero),
        cmocka_unit_test(block_form_against_van_loan),
        cmocka_unit_test(mode_exponentials_every_path),
    };
    return cmocka_run_group_tests_name("eig", tests, NULL, NULL);
}
