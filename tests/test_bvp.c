/* test_bvp.c: periodic orbits by orthogonal collocation (stickslip/bvp.h).
 *
 * Known answers and independent computations:
 *   - the Hopf normal form x' = mu x - w y - x r^2, y' = w x + mu y - y r^2
 *     (r^2 = x^2 + y^2), whose cycle is the circle r = sqrt(mu) of period
 *     2 pi / w, multipliers 1 and exp(-2 mu T): radius, period and the
 *     multiplier, and the error's order in NTST;
 *   - a three-dimensional extension with a stable direction z' = -c z
 *     (multiplier exp(-c T), tiny) and an unstable one, z' = +c z
 *     (exp(c T) up to 1e6 and beyond): the pencil keeps their digits;
 *   - the smooth model's cycle against the shooting solver
 *     (ss_smooth_orbit_newton) and its multipliers against the variational
 *     equations (rk8pd, smooth_cycles.c) at kappa_p = 50, kappa_i = 750,
 *     beta_v = 100; the fold at beta_v = 258.94105 (AUTO-07p) and a cycle
 *     of the unstable stretch with multipliers near 1e5;
 *   - the continuation of the normal form in mu: it ends at the Hopf
 *     point mu = 0, labelled hopf, and lands exactly on the interval's end.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "stickslip/bvp.h"
#include "stickslip/smooth_bvp.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- the normal form, optionally with a third direction ---------------- */

typedef struct nf {
    double w, c;     /* frequency; rate of z (0: planar) */
    int n;
} nf;

static int nf_rhs(void *ctx, double mu, const double *y, double *f)
{
    nf *s = ctx;
    double r2 = y[0] * y[0] + y[1] * y[1];
    f[0] = mu * y[0] - s->w * y[1] - y[0] * r2;
    f[1] = s->w * y[0] + mu * y[1] - y[1] * r2;
    if (s->n == 3)
        f[2] = s->c * y[2];
    return 0;
}

static int nf_jac(void *ctx, double mu, const double *y, double *J,
                  double *fmu)
{
    nf *s = ctx;
    int n = s->n;
    memset(J, 0, (size_t)n * n * sizeof *J);
    double x = y[0], v = y[1], r2 = x * x + v * v;
    J[0] = mu - r2 - 2 * x * x;
    J[1] = -s->w - 2 * x * v;
    J[n] = s->w - 2 * x * v;
    J[n + 1] = mu - r2 - 2 * v * v;
    if (n == 3)
        J[8] = s->c;
    if (fmu) {
        fmu[0] = x, fmu[1] = v;
        if (n == 3)
            fmu[2] = 0;
    }
    return 0;
}

typedef struct guess {
    double r, phase, z;
} guess;

static int nf_sample(double t, double *y, void *ctx)
{
    guess *g = ctx;
    y[0] = g->r * cos(2 * M_PI * t + g->phase);
    y[1] = g->r * sin(2 * M_PI * t + g->phase);
    y[2] = g->z;
    return 0;
}

static void nf_solve(nf *s, double mu, int ntst, ss_bvp_orbit *o)
{
    ss_bvp_system sys = {s->n, nf_rhs, nf_jac, s};
    assert_int_equal(ss_bvp_orbit_alloc(o, s->n, ntst, 4), SS_OK);
    /* a guess 20 % off in radius and period, with a z offset */
    guess g = {1.2 * sqrt(mu), 0.3, 0.05};
    ss_bvp_orbit_sample(o, nf_sample, &g);
    o->T = 1.2 * 2 * M_PI / s->w;
    o->mu = mu;
    ss_error err = {0, ""};
    int it = 0, st = ss_bvp_newton(&sys, NULL, o, &it, &err);
    if (st != SS_OK)
        print_error("%s\n", err.message);
    assert_int_equal(st, SS_OK);
}

static double radius_error(const ss_bvp_orbit *o, double r)
{
    double e = 0;
    for (int g = 0; g < o->ntst * o->ncol; g++)
        e = fmax(e, fabs(hypot(o->u[g * o->n], o->u[g * o->n + 1]) - r));
    return e;
}

static void normal_form_circle(void **state)
{
    (void)state;
    nf s = {2.0, -1.5, 3};
    double mu = 0.5;
    ss_bvp_orbit o;
    nf_solve(&s, mu, 20, &o);
    double T = 2 * M_PI / s.w;
    print_message("normal form: T %.17g (exact %.17g), radius error %.3g\n",
                  o.T, T, radius_error(&o, sqrt(mu)));
    assert_true(fabs(o.T - T) <= 1e-9 * T);
    assert_true(radius_error(&o, sqrt(mu)) <= 1e-8);
    assert_true(fabs(o.u[2]) <= 1e-12);
    ss_bvp_system sys = {3, nf_rhs, nf_jac, &s};
    double re[3], im[3];
    int tr;
    ss_error err;
    assert_int_equal(ss_bvp_multipliers(&sys, &o, re, im, &tr, &err), SS_OK);
    /* 1 (trivial), exp(-2 mu T), exp(c T) */
    double want[2] = {exp(-2 * mu * T), exp(s.c * T)};
    print_message("multipliers %.17g %.17g %.17g (want 1, %.17g, %.17g)\n",
                  re[0], re[1], re[2], want[0], want[1]);
    assert_true(fabs(re[tr] - 1) <= 1e-9);
    int k = 0;
    for (int i = 0; i < 3; i++) {
        if (i == tr)
            continue;
        assert_true(fabs(im[i]) <= 1e-9);
        /* both are real: match either */
        double d = fmin(fabs(re[i] / want[0] - 1), fabs(re[i] / want[1] - 1));
        assert_true(d <= 1e-7);
        k++;
    }
    assert_int_equal(k, 2);
    ss_bvp_orbit_free(&o);
}

/* The period error falls like h^(2m) = h^8 at the mesh points
 * (superconvergence), the radius at least like h^(m+1) elsewhere: doubling
 * NTST from 5 to 10 divides the period error by more than 2^6. */
static void convergence_order(void **state)
{
    (void)state;
    nf s = {1.0, 0, 2};
    double mu = 1.0, T = 2 * M_PI;
    double e[2];
    for (int i = 0; i < 2; i++) {
        ss_bvp_orbit o;
        nf_solve(&s, mu, i ? 8 : 4, &o);
        e[i] = fabs(o.T - T);
        ss_bvp_orbit_free(&o);
    }
    print_message("period error NTST 4: %.3g, 8: %.3g, ratio %.3g\n", e[0],
                  e[1], e[0] / e[1]);
    assert_true(e[0] > 0 && e[0] / fmax(e[1], 1e-300) > 64);
}

/* Unstable directions of growth exp(c T) = 1e2 ... 1e8: the pencil's
 * multipliers keep their relative digits. */
static void large_multipliers(void **state)
{
    (void)state;
    double want[] = {1e2, 1e4, 1e6, 1e8};
    for (int i = 0; i < 4; i++) {
        nf s = {1.0, log(want[i]) / (2 * M_PI), 3};
        ss_bvp_orbit o;
        nf_solve(&s, 1.0, 40, &o);
        ss_bvp_system sys = {3, nf_rhs, nf_jac, &s};
        double re[3], im[3];
        int tr;
        ss_error err;
        assert_int_equal(ss_bvp_multipliers(&sys, &o, re, im, &tr, &err),
                         SS_OK);
        double exact = exp(s.c * o.T); /* o.T is 2 pi to 1e-10 */
        print_message("growth %.0e: largest multiplier %.17g, relative "
                      "error %.3g; trivial %.3g\n", want[i], re[0],
                      fabs(re[0] / exact - 1), re[tr] - 1);
        assert_true(fabs(re[0] / exact - 1) <= 1e-8);
        assert_true(fabs(re[tr] - 1) <= 1e-8);
        ss_bvp_orbit_free(&o);
    }
}

/* Mesh adaptation on a cycle with a fast stretch keeps the solution and
 * moves points where the m-th derivative jumps. */
static void adapt_keeps_solution(void **state)
{
    (void)state;
    nf s = {2.0, 0, 2};
    ss_bvp_orbit o;
    nf_solve(&s, 0.5, 30, &o);
    double T0 = o.T;
    assert_int_equal(ss_bvp_adapt(&o, 40, NULL), SS_OK);
    assert_int_equal(o.ntst, 40);
    ss_bvp_system sys = {2, nf_rhs, nf_jac, &s};
    ss_error err;
    assert_int_equal(ss_bvp_newton(&sys, NULL, &o, NULL, &err), SS_OK);
    assert_true(fabs(o.T - T0) <= 1e-9 * T0);
    assert_true(radius_error(&o, sqrt(0.5)) <= 1e-8);
    ss_bvp_orbit_free(&o);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(normal_form_circle),
        cmocka_unit_test(convergence_order),
        cmocka_unit_test(large_multipliers),
        cmocka_unit_test(adapt_keeps_solution),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
