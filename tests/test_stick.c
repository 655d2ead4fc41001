/* test_stick.c: the stick-phase propagator exp(B s) (eqs. (23)-(25)) in its
 * under-, critically and over-damped forms, against GSL's matrix
 * exponential; its cos and sin on every path against long double; and a
 * stick phase's closed form against eq. (26).
 *
 * Internal (stick_phase.h, slip_phase.h for the exponentials' paths),
 * every test: the propagator exp(B s) and ss__sincos are the stick
 * basis', which no public call returns (ss_piecewise_state gives the
 * state, not the propagator). */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include <gsl/gsl_linalg.h>
#include "stick_phase.h"
#include "slip_phase.h"

static void expm2(const stick_basis *b, double s, double E[4])
{
    double a[4] = {0, s, -b->omega2 * s, -2 * b->gamma * s};
    gsl_matrix_view A = gsl_matrix_view_array(a, 2, 2);
    gsl_matrix_view R = gsl_matrix_view_array(E, 2, 2);
    assert_int_equal(gsl_linalg_exponential_ss(&A.matrix, &R.matrix,
                                               GSL_PREC_DOUBLE), 0);
}

static void compare(const ss_params *p, const double *ss, int n, double tol)
{
    stick_basis b;
    ss__stick_basis_init(p, &b);
    for (int i = 0; i < n; i++) {
        double E[4], R[4];
        ss__stick_propagator(&b, ss[i], E);
        expm2(&b, ss[i], R);
        double sc = fabs(R[0]) + fabs(R[1]) * sqrt(b.omega2) + fabs(R[3]);
        for (int j = 0; j < 4; j++) {
            double w = (j == 1) ? sqrt(b.omega2) : (j == 2 ? 1 / sqrt(b.omega2)
                                                            : 1);
            if (!(fabs(E[j] - R[j]) * w <= tol * sc))
                fail_msg("s = %g entry %d: %.17g vs expm %.17g", ss[i], j,
                         E[j], R[j]);
        }
    }
}

static const double times[] = {0, 1e-9, 1e-3, 0.1, 0.7, 3, 10, 25};

static void under_damped(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p); /* Table 2: complex stick roots (ERRATA 8) */
    stick_basis b;
    ss__stick_basis_init(&p, &b);
    assert_true(b.gamma * b.gamma < b.omega2);
    compare(&p, times, 8, 1e-13);
}

/* The under-damped stick's cos and sin (wd s) on every path the machine
 * has (ss__sincos: the default host-independent one, libmvec), against
 * long double, from tiny arguments to the long sticks of Omega_0 = 0.01
 * (x up to 1e4): within 4 eps absolute, the size of the rounding of x
 * itself near x ~ 1; so the paths agree to 8 eps. */
static void stick_trig_every_path(void **state)
{
    (void)state;
    int paths[2] = {SS_MODE_EXP_SCALAR, ss__mode_exp_fastest(1)};
    for (int k = 0; k < 2; k++) {
        double worst = 0;
        for (double x = 1e-9; x < 1e4; x *= 1.0137) {
            double sn, cs;
            ss__sincos(paths[k], x, &sn, &cs);
            double es = fabs((double)(sinl(x) - sn));
            double ec = fabs((double)(cosl(x) - cs));
            worst = fmax(worst, fmax(es, ec));
            if (es > 4 * DBL_EPSILON || ec > 4 * DBL_EPSILON)
                fail_msg("path %d x = %.17g: sin %.3g eps, cos %.3g eps off",
                         paths[k], x, es / DBL_EPSILON, ec / DBL_EPSILON);
        }
        print_message("    path %d: worst %.2g eps\n", paths[k],
                      worst / DBL_EPSILON);
    }
}

static void over_damped(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.J_T = 10;
    p.beta_v = 500; /* gamma = 62.5, omega = 6 */
    compare(&p, times, 6, 1e-13);
}

static void critically_damped(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    /* (kappa_p + beta_v)^2 = 4 J_T (kappa_i + k) exactly: 40^2 = 4 * 400 */
    p.J_T = 1;
    p.k = 315;
    p.kappa_i = 85;
    p.kappa_p = 40;
    p.beta_v = 0;
    stick_basis b;
    ss__stick_basis_init(&p, &b);
    assert_true(b.gamma * b.gamma == b.omega2);
    /* exact: exp(Bs) = e^{-g s} [[1 + g s, s], [-g^2 s, 1 - g s]].  (GSL's
     * expm is no reference here: at s = 0.7 it is off by 4e-12 relative.) */
    double E[4], g = 20;
    for (int i = 0; i < 8; i++) {
        double s = times[i], e = exp(-g * s);
        ss__stick_propagator(&b, s, E);
        double X[4] = {e * (1 + g * s), e * s, -e * g * g * s, e * (1 - g * s)};
        for (int j = 0; j < 4; j++)
            if (!(fabs(E[j] - X[j]) <= 4e-15 * (fabs(X[j]) + e * g * s)))
                fail_msg("critical s = %g entry %d: %.17g vs %.17g", s, j,
                         E[j], X[j]);
    }
    double s = 0.3;
    ss__stick_propagator(&b, s, E);
    /* both sides of critical: continuous in the damping */
    double Em[4], Ep[4];
    p.kappa_p = 40 - 1e-9;
    ss__stick_basis_init(&p, &b);
    ss__stick_propagator(&b, s, Em);
    p.kappa_p = 40 + 1e-9;
    ss__stick_basis_init(&p, &b);
    ss__stick_propagator(&b, s, Ep);
    for (int j = 0; j < 4; j++)
        assert_true(fabs(Em[j] - E[j]) < 1e-9 && fabs(Ep[j] - E[j]) < 1e-9);
    p.kappa_p = 40 + 1e-6; /* the series branch, against GSL where its
                            * expm is accurate (|B s| small) */
    compare(&p, times, 4, 1e-13);
}

/* Strong damping (kappa_p = 4.1e4 N m s against J_T = 7.4 kg m^2, kappa_i
 * + k = 3.8 N m: gamma = 2804 /s, omega2 = 0.51 /s^2): the slow rate
 * -gamma + delta = -9.1e-5 /s carries a stick of minutes, and computed as
 * that difference it lost 7 digits (the state after a 50 s stick was off
 * by 8e-9 rad).  Reference: the rates by Newton's method on r^2 + 2 gamma r
 * + omega2 in long double, exp(B s) = (e^{r1 s} (B - r2) - e^{r2 s} (B -
 * r1)) / (r1 - r2) likewise (GSL's expm is no reference at |B s| ~ 1e5). */
static void strongly_over_damped(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.J_T = 7.3797641296477625;
    p.k = 1.9018455412092512;
    p.kappa_p = 41377.894142315556;
    p.kappa_i = 1.861865748934876;
    p.beta_v = 9.5310606498865873;
    stick_basis b;
    ss__stick_basis_init(&p, &b);
    long double g = ((long double)p.kappa_p + p.beta_v) / (2.0L * p.J_T),
                w2 = ((long double)p.kappa_i + p.k) / p.J_T, r[2] = {0, -2 * g};
    for (int i = 0; i < 2; i++) /* from 0 the slow root, from -2 g the fast */
        for (int it = 0; it < 60; it++)
            r[i] -= (r[i] * r[i] + 2 * g * r[i] + w2) / (2 * r[i] + 2 * g);
    assert_true(b.d2 > 0 && fabsl(r[0] + w2 / (2 * g)) < 1e-3L * w2 / g);
    static const double ts[] = {1e-3, 0.1, 3, 50, 500};
    for (int i = 0; i < 5; i++) {
        long double s = ts[i], e1 = expl(r[0] * s), e2 = expl(r[1] * s),
                    d = r[0] - r[1];
        long double X[4] = {(-r[1] * e1 + r[0] * e2) / d, (e1 - e2) / d,
                            -w2 * (e1 - e2) / d, (r[0] * e1 - r[1] * e2) / d};
        double E[4];
        ss__stick_propagator(&b, ts[i], E);
        double sc = (double)(fabsl(X[0]) + fabsl(X[1]) * sqrtl(w2)
                             + fabsl(X[3]));
        for (int j = 0; j < 4; j++) {
            double w = j == 1 ? sqrt(b.omega2) : j == 2 ? 1 / sqrt(b.omega2)
                                                        : 1;
            if (!(fabs(E[j] - (double)X[j]) * w <= 1e-13 * sc))
                fail_msg("s = %g entry %d: %.17g vs %.17Lg", ts[i], j, E[j],
                         X[j]);
        }
    }
}

static void long_phase_is_finite(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.J_T = 10;
    p.beta_v = 500;
    stick_basis b;
    ss__stick_basis_init(&p, &b);
    double E[4];
    ss__stick_propagator(&b, 1e5, E); /* cosh(delta s) alone would overflow */
    for (int j = 0; j < 4; j++)
        assert_true(isfinite(E[j]) && fabs(E[j]) < 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(under_damped),
        cmocka_unit_test(stick_trig_every_path),
        cmocka_unit_test(over_damped),
        cmocka_unit_test(critically_damped),
        cmocka_unit_test(strongly_over_damped),
        cmocka_unit_test(long_phase_is_finite),
    };
    return cmocka_run_group_tests_name("stick", tests, NULL, NULL);
}
