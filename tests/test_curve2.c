/* test_curve2.c: two-parameter continuation (curve2.h) against independent
 * methods: the exact scale invariance of the piecewise model, the
 * one-parameter continuation's boundary bisection and fold detection, a
 * grid that follows the cycle from point to point, and the Hopf condition
 * from a finite-difference Jacobian and GSL's nonsymmetric eigensolver. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <stickslip/stickslip.h>
#include "support/cycle_walk.h"
#include "support/fixtures.h"

static const double rest[4] = {0, 0, 0, 0};

static ss_params envelope(double W)
{
    ss_params p;
    fixture_controller(&p);
    p.W = W;
    return p;
}

/* The first slip-stick state from rest at (name = x). */
static void cycle_start(const ss_params *p, ss_model model, double start[4])
{
    ss_opmap_point pt;
    assert_int_equal(ss_opmap_classify(p, model, NULL, rest, &pt, NULL),
                     SS_OK);
    assert_int_equal(pt.cls, SS_OPMAP_SLIPSTICK);
    memcpy(start, pt.start, 4 * sizeof *start);
}

/* mu1 of the curve where it crosses mu2 = y (linear interpolation between
 * the two curve points around it); NAN when it does not. */
static double crossing(const ss_curve_result *r, double y)
{
    for (size_t i = 1; i < r->npoints; i++) {
        const ss_curve_point *a = &r->points[i - 1], *b = &r->points[i];
        if ((a->mu2 - y) * (b->mu2 - y) <= 0 && a->mu2 != b->mu2)
            return a->mu1 + (b->mu1 - a->mu1) * (y - a->mu2)
                                / (b->mu2 - a->mu2);
    }
    return NAN;
}

/* The curve of `kind` in (name1, name2) through the first such point on
 * the row of p (name1 from `from` toward `to`, the cycle through start);
 * *mu the start's name1. */
static void trace(const ss_params *p, ss_model model, ss_curve_kind kind,
                  const char *name1, const char *name2, double from,
                  double to, const double start[4], ss_curve_opts o,
                  ss_curve_result *r, double *mu)
{
    double x[3];
    ss_error e;
    assert_int_equal(ss_curve_start(p, model, SS_RULE_PAPER, kind, name1,
                                     from, to, start, 0, mu, x, &e), SS_OK);
    assert_int_equal(ss_curve_continue(p, model, SS_RULE_PAPER, kind, name1,
                                       name2, *mu, x, &o, r, &e), SS_OK);
}

/* The piecewise model is invariant under (Omega_0, W, x) -> c (...): the
 * grazing curve is a ray, and it meets the one-parameter branch's end
 * (boundary bisection on the arclength) at another W. */
static void test_grazing_ray(void **state)
{
    (void)state;
    ss_params p = envelope(2e4);
    p.Omega_0 = 2;
    double start[4], mu;
    cycle_start(&p, SS_MODEL_PIECEWISE, start);
    ss_error e;
    ss_curve_result r;
    trace(&p, SS_MODEL_PIECEWISE, SS_CURVE_GRAZING, "Omega_0", "W", 2, 20, start,
          (ss_curve_opts){{1, 30, 1e4, 6e4}, 300, 0, 0, NULL, NULL, NULL}, &r, &mu);
    assert_true(r.npoints > 20);
    double ratio = mu / 2e4, lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < r.npoints; i++) {
        lo = fmin(lo, r.points[i].mu2);
        hi = fmax(hi, r.points[i].mu2);
        assert_true(fabs(r.points[i].mu1 / r.points[i].mu2 / ratio - 1)
                    < 1e-9);
        assert_true(r.points[i].residual < 1e-9);
    }
    assert_true(lo < 1.1e4 && hi > 5.9e4); /* left the box both ways */
    /* the one-parameter edge at W = 3.5e4, from that row's own cycle */
    ss_params q = envelope(3.5e4);
    q.Omega_0 = 2;
    cycle_start(&q, SS_MODEL_PIECEWISE, start);
    double edge;
    const char *label;
    assert_int_equal(ss_opmap_edge(&q, SS_MODEL_PIECEWISE, SS_RULE_PAPER, "Omega_0", 2, 30,
                                   start, &edge, &label, &e), SS_OK);
    assert_string_equal(label, "grazing");
    assert_true(fabs(edge / (ratio * 3.5e4) - 1) < 1e-7);
    assert_true(fabs(crossing(&r, 3.5e4) / edge - 1) < 1e-7);
    ss_curve_result_free(&r);
}

/* The grazing curve in the controller plane against a grid of spacing
 * h = 4 in kappa_p that follows the cycle from point to point: at
 * kappa_i = 250 the curve lies between the grid's last cycle and the
 * first point without one. */
static void test_grazing_against_grid(void **state)
{
    (void)state;
    const double h = 4, ki = 250;
    ss_params p;
    ss_params_default(&p);
    p.kappa_i = 293.75;
    p.kappa_p = 10;
    double start[4], mu;
    cycle_start(&p, SS_MODEL_PIECEWISE, start);
    ss_curve_result r;
    trace(&p, SS_MODEL_PIECEWISE, SS_CURVE_GRAZING, "kappa_p", "kappa_i", 10, 300, start,
          (ss_curve_opts){{1, 300, 150, 400}, 300, 0, 0, NULL, NULL, NULL}, &r, &mu);
    double kp = crossing(&r, ki);
    ss_curve_result_free(&r);
    assert_true(isfinite(kp));
    ss_params q;
    ss_params_default(&q);
    q.kappa_i = ki;
    q.kappa_p = 10;
    cycle_start(&q, SS_MODEL_PIECEWISE, start);
    double last = cycle_walk(&q, SS_MODEL_PIECEWISE, "kappa_p", 10, 300, h, start);
    assert_true(last > 10);
    assert_true(kp >= last && kp < last + h);
}

/* A fold curve of the piecewise envelope, started from the one-parameter
 * continuation's fold (a sign change of the tangent's parameter
 * component): a ray, and a multiplier 1 (eigenvalues of the analytic DP,
 * not the defining system's determinant) far along it. */
static void test_fold_pw(void **state)
{
    (void)state;
    ss_params p = envelope(8e4);
    p.Omega_0 = 2;
    double start[4], mu;
    cycle_start(&p, SS_MODEL_PIECEWISE, start);
    ss_curve_result r;
    trace(&p, SS_MODEL_PIECEWISE, SS_CURVE_FOLD, "Omega_0", "W", 2, 20, start,
          (ss_curve_opts){{1, 10, 6e4, 1.2e5}, 200, 0, 0, NULL, NULL, NULL}, &r, &mu);
    assert_true(r.npoints > 10);
    /* the same ray to rounding; the one-parameter locator's bisection to
     * 1e-8 relative gives it to that */
    double ratio = r.points[0].mu1 / r.points[0].mu2;
    for (size_t i = 0; i < r.npoints; i++)
        assert_true(fabs(r.points[i].mu1 / r.points[i].mu2 / ratio - 1)
                    < 1e-12);
    assert_true(fabs(ratio * 8e4 / mu - 1) < 1e-7);
    /* multiplier 1 at a point far along the curve */
    const ss_curve_point *c = &r.points[r.npoints - 2];
    ss_params q = envelope(c->mu2);
    q.Omega_0 = c->mu1;
    ss_piecewise *pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, NULL);
    assert_non_null(pw);
    ss_orbit orb;
    double Px[3], DP[9];
    assert_int_equal(ss_return_map_m(pw, c->x, 1, SS_MAX_PERIOD, &orb, Px, DP, NULL),
                     SS_OK);
    assert_int_equal(ss_orbit_multipliers(DP, &orb, NULL), SS_OK);
    double best = INFINITY;
    for (int i = 0; i < 3; i++)
        best = fmin(best, hypot(orb.mult_re[i] - 1, orb.mult_im[i]));
    assert_true(best < 1e-6);
    ss_piecewise_free(pw);
    ss_curve_result_free(&r);
}

/* Leading real part of the smooth steady state's linearisation from a
 * finite-difference Jacobian and GSL's nonsymmetric eigensolver. */
static double fd_leading_real(const ss_params *p)
{
    ss_smooth_steady s;
    assert_int_equal(ss_smooth_steady_state(p, &s, NULL), SS_OK);
    double y[4] = {s.d[0], 0, s.d[1], 0}, J[16];
    for (int j = 0; j < 4; j++) {
        double yp[4], ym[4], fp[4], fm[4], h = 1e-6 * fmax(1, fabs(y[j]));
        memcpy(yp, y, sizeof yp);
        memcpy(ym, y, sizeof ym);
        yp[j] += h;
        ym[j] -= h;
        assert_int_equal(ss_smooth_rotating_rhs(p, yp, fp), SS_OK);
        assert_int_equal(ss_smooth_rotating_rhs(p, ym, fm), SS_OK);
        for (int i = 0; i < 4; i++)
            J[4 * i + j] = (fp[i] - fm[i]) / (2 * h);
    }
    gsl_matrix_view m = gsl_matrix_view_array(J, 4, 4);
    gsl_vector_complex *ev = gsl_vector_complex_alloc(4);
    gsl_eigen_nonsymm_workspace *w = gsl_eigen_nonsymm_alloc(4);
    assert_int_equal(gsl_eigen_nonsymm(&m.matrix, ev, w), GSL_SUCCESS);
    double best = -INFINITY;
    for (int i = 0; i < 4; i++)
        best = fmax(best, GSL_REAL(gsl_vector_complex_get(ev, i)));
    gsl_eigen_nonsymm_free(w);
    gsl_vector_complex_free(ev);
    return best;
}

/* The smooth Hopf curve in (Omega_0, W): along it the steady rotation's
 * leading real part changes sign between 1 - 1e-4 and 1 + 1e-4 times
 * Omega_0 (independent Jacobian and eigensolver). */
static void test_hopf_smooth(void **state)
{
    (void)state;
    ss_params p = envelope(2e4);
    double mu;
    ss_curve_result r;
    trace(&p, SS_MODEL_SMOOTH, SS_CURVE_HOPF, "Omega_0", "W", 2, 40, rest,
          (ss_curve_opts){{1, 40, 5e3, 5e4}, 200, 0, 0, NULL, NULL, NULL}, &r, &mu);
    assert_true(r.npoints > 5);
    for (size_t i = 0; i < r.npoints; i += r.npoints / 5 + 1) {
        ss_params a = envelope(r.points[i].mu2), b = a;
        a.Omega_0 = r.points[i].mu1 * (1 - 1e-4);
        b.Omega_0 = r.points[i].mu1 * (1 + 1e-4);
        double ra = fd_leading_real(&a), rb = fd_leading_real(&b);
        assert_true(ra * rb < 0);
    }
    ss_curve_result_free(&r);
}

/* The smooth fold curve meets the one-parameter branch's fold (tangent
 * sign change, bisection to 1e-8) at a curve point's own W, about 2.1e4. */
static void test_fold_smooth(void **state)
{
    (void)state;
    ss_params p = envelope(2e4);
    p.Omega_0 = 20;
    double start[4], mu;
    cycle_start(&p, SS_MODEL_SMOOTH, start);
    ss_error e;
    ss_curve_result r;
    trace(&p, SS_MODEL_SMOOTH, SS_CURVE_FOLD, "Omega_0", "W", 20, 40, start,
          (ss_curve_opts){{15, 45, 1.7e4, 2.3e4}, 60, 0, 0, NULL, NULL, NULL}, &r, &mu);
    assert_true(mu > 25 && mu < 35);
    size_t k = 0;
    for (size_t i = 1; i < r.npoints; i++)
        if (fabs(r.points[i].mu2 - 2.1e4) < fabs(r.points[k].mu2 - 2.1e4))
            k = i;
    ss_curve_point c = r.points[k];
    ss_curve_result_free(&r);
    assert_true(fabs(c.mu2 - 2.1e4) < 1e3);
    ss_params q = envelope(c.mu2);
    q.Omega_0 = 20;
    cycle_start(&q, SS_MODEL_SMOOTH, start);
    double edge;
    const char *label;
    assert_int_equal(ss_opmap_edge(&q, SS_MODEL_SMOOTH, SS_RULE_PAPER, "Omega_0", 20, 45,
                                   start, &edge, &label, &e), SS_OK);
    assert_string_equal(label, "fold");
    assert_true(fabs(c.mu1 / edge - 1) < 1e-7);
}

/* The smooth Hopf curve against simulation on a grid of spacing 0.5 rad/s
 * in Omega_0 at W = 2e4: from the steady rotation perturbed by 1e-5 rad/s
 * (linear regime) the oscillation decays from [50, 100] s to [250, 300] s
 * at the grid point right of the curve and grows at the one left of it. */
typedef struct envelope_ctx {
    double Omega_0, early, late;
} envelope_ctx;

static int on_sample(double t, const double x[4], ss_phase_kind ph, void *v)
{
    (void)ph;
    envelope_ctx *c = v;
    double a = fabs(x[3] - c->Omega_0);
    if (t >= 50 && t <= 100)
        c->early = fmax(c->early, a);
    if (t >= 250)
        c->late = fmax(c->late, a);
    return 0;
}

static void test_hopf_against_grid(void **state)
{
    (void)state;
    const double h = 0.5;
    ss_params p = envelope(2e4);
    double mu;
    ss_curve_result r;
    trace(&p, SS_MODEL_SMOOTH, SS_CURVE_HOPF, "Omega_0", "W", 2, 40, rest,
          (ss_curve_opts){{1, 40, 1.5e4, 2.5e4}, 50, 0, 0, NULL, NULL, NULL}, &r, &mu);
    double hopf = crossing(&r, 2e4);
    ss_curve_result_free(&r);
    double below = h * floor(hopf / h), grow[2];
    for (int k = 0; k < 2; k++) {
        ss_params q = envelope(2e4);
        q.Omega_0 = below + k * h;
        ss_smooth_steady s;
        assert_int_equal(ss_smooth_steady_state(&q, &s, NULL), SS_OK);
        double x0[4] = {s.d[0], q.Omega_0, s.d[1], q.Omega_0 + 1e-5};
        envelope_ctx c = {q.Omega_0, 0, 0};
        ss_smooth_options so;
        ss_smooth_options_default(&so);
        so.rtol = so.atol = 1e-12;
        so.dt_out = 0.05;
        so.on_sample = on_sample;
        so.ctx = &c;
        ss_smooth_result res;
        assert_int_equal(ss_smooth_run(&q, 0, x0, 300, &so, &res, NULL),
                         SS_OK);
        grow[k] = c.late / c.early;
    }
    /* near the curve |Re lambda| ~ 3e-4/s: a factor e^{+-0.06} in 200 s */
    assert_true(grow[0] > 1.02);   /* unstable left of the curve */
    assert_true(grow[1] < 0.98);   /* stable right of it */
}

/* The smooth fold curve against a grid of spacing 1 rad/s in Omega_0 at
 * W = 2.1e4 that follows the cycle from point to point: the curve lies
 * between the grid's last cycle and the first point without one. */
static void test_fold_smooth_against_grid(void **state)
{
    (void)state;
    const double h = 1, W = 2.1e4;
    ss_params p = envelope(2e4);
    p.Omega_0 = 20;
    double start[4], mu;
    cycle_start(&p, SS_MODEL_SMOOTH, start);
    ss_curve_result r;
    trace(&p, SS_MODEL_SMOOTH, SS_CURVE_FOLD, "Omega_0", "W", 20, 40, start,
          (ss_curve_opts){{15, 45, 1.9e4, 2.15e4}, 60, 0, 0, NULL, NULL, NULL}, &r, &mu);
    double fold = crossing(&r, W);
    ss_curve_result_free(&r);
    assert_true(isfinite(fold));
    ss_params q = envelope(W);
    q.Omega_0 = 20;
    cycle_start(&q, SS_MODEL_SMOOTH, start);
    double last = cycle_walk(&q, SS_MODEL_SMOOTH, "Omega_0", 20, 45, h, start);
    assert_true(last >= 20);
    assert_true(fold >= last && fold < last + h);
}

static void test_refusals(void **state)
{
    (void)state;
    ss_params p = envelope(2e4);
    double x[3] = {0, 0, 0};
    ss_curve_opts o = {{1, 40, 5e3, 5e4}, 10, 0, 0, NULL, NULL, NULL};
    ss_curve_result r;
    ss_error e;
    assert_int_equal(ss_curve_continue(&p, SS_MODEL_PIECEWISE, SS_RULE_PAPER, SS_CURVE_HOPF,
                                       "Omega_0", "W", 10, x, &o, &r, &e),
                     SS_EINVAL);
    assert_int_equal(ss_curve_continue(&p, SS_MODEL_SMOOTH, SS_RULE_PAPER, SS_CURVE_FOLD,
                                       "W", "W", 10, x, &o, &r, &e),
                     SS_EINVAL);
    assert_int_equal(ss_curve_continue(&p, SS_MODEL_SMOOTH, SS_RULE_PAPER, SS_CURVE_FOLD,
                                       "Omega_0", "nonsense", 10, x, &o, &r,
                                       &e), SS_EINVAL);
    ss_curve_kind k;
    assert_int_equal(ss_curve_kind_parse("grazing", &k), SS_OK);
    assert_int_equal(k, SS_CURVE_GRAZING);
    assert_int_equal(ss_curve_kind_parse("cusp", &k), SS_EINVAL);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_grazing_ray),
        cmocka_unit_test(test_grazing_against_grid),
        cmocka_unit_test(test_fold_pw),
        cmocka_unit_test(test_hopf_smooth),
        cmocka_unit_test(test_fold_smooth),
        cmocka_unit_test(test_hopf_against_grid),
        cmocka_unit_test(test_fold_smooth_against_grid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
