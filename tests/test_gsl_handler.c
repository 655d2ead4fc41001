/* tests/test_gsl_handler.c: GSL's error handler stays the application's
 * (include/stickslip/stickslip.h, src/gsl_calls.h).  The test installs a
 * handler of its own that counts its calls, runs the library's paths
 * (the piecewise solution, the smooth run, cycles of both models, the
 * continuation, an operating map on OpenMP threads, hostile inputs among
 * them), and asserts that the handler is still the one installed and was
 * never called.  The checked GSL calls themselves are compared with GSL's
 * own under the handler switched off: the same status and, after a
 * rejected function value, the same solver state. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <stickslip/stickslip.h>
#include "gsl_calls.h"
#include "support/fixtures.h"

static int handler_calls;
static char last_reason[200];

static void app_handler(const char *reason, const char *file, int line,
                        int gsl_errno)
{
    (void)file;
    (void)line;
    (void)gsl_errno;
#pragma omp atomic
    handler_calls++;
    strncpy(last_reason, reason, sizeof last_reason - 1);
}

static int install(void **state)
{
    (void)state;
    gsl_set_error_handler(app_handler);
    handler_calls = 0;
    return 0;
}

/* The application's handler is installed and was not called. */
static void handler_untouched(void)
{
    gsl_error_handler_t *h = gsl_set_error_handler(app_handler);
    if (handler_calls)
        print_error("handler called %d times, last: %s\n", handler_calls,
                    last_reason);
    assert_int_equal(handler_calls, 0);
    assert_ptr_equal(h, app_handler);
}

static void kp50(ss_params *p)
{
    fixture_controller(p);
}

static void piecewise_paths(void **state)
{
    (void)state;
    ss_params p;
    kp50(&p);
    ss_error err;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
    assert_non_null(pw);
    const double x0[4] = {0, 0, 0, 0};
    assert_int_equal(ss_piecewise_reset(pw, 0, x0, &err), SS_OK);
    ss_event ev;
    int n = 0;
    while (ss_piecewise_find_event(pw, 100, &ev, &err) == SS_OK
           && ss_piecewise_apply(pw, &ev, &err) >= 0)
        n++;
    assert_true(n > 5);
    ss_piecewise_free(pw);
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(&p, &m, &err), SS_OK);
    /* hostile: a parameter set the library refuses, a stiff one */
    ss_params q = p;
    q.J_B = -1;
    assert_null(ss_piecewise_alloc(&q, SS_RULE_PAPER, &err));
    q = p;
    q.k = 1e9;
    pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, &err);
    if (pw) {
        ss_piecewise_reset(pw, 0, x0, &err);
        for (int i = 0; i < 20; i++)
            if (ss_piecewise_find_event(pw, 10, &ev, &err) != SS_OK
                || ss_piecewise_apply(pw, &ev, &err) < 0)
                break;
        ss_piecewise_free(pw);
    }
    handler_untouched();
}

static void cycles_and_continuation(void **state)
{
    (void)state;
    ss_params p;
    kp50(&p);
    const double x0[4] = {0, 0, 0, 0};
    const ss_cycle_model *models[2] = {ss_cycle_piecewise, ss_cycle_smooth};
    for (int k = 0; k < 2; k++) {
        ss_cycle_model_opts mo;
        ss_cycle_model_opts_default(&mo);
        ss_cycle c;
        ss_error err;
        assert_int_equal(models[k]->from_attractor(&p, &mo, x0, &c, &err),
                         SS_OK);
        ss_cont_opts co = {.from = p.Omega_0, .to = p.Omega_0 + 2,
                           .max_points = k ? 4 : 12};
        ss_cont_result res;
        int st = ss_cycle_continue(models[k], &p, &mo, "Omega_0", &c,
                                   p.Omega_0, &co, &res, &err);
        assert_true(st == SS_OK || st == SS_HORIZON);
        assert_true(res.npoints > 1);
        ss_cont_result_free(&res);
    }
    handler_untouched();
}

static void smooth_paths(void **state)
{
    (void)state;
    ss_params p;
    kp50(&p);
    const double x0[4] = {0, 0, 0, 0};
    ss_smooth_options so;
    ss_smooth_options_default(&so);
    ss_smooth_result res;
    ss_error err;
    assert_int_equal(ss_smooth_run(&p, 0, x0, 50, &so, &res, &err), SS_OK);
    /* hostile: a stiff setting, tolerances the run refuses, a step bound
     * far below what the run needs */
    ss_params q = p;
    q.k = 1e7;
    ss_smooth_run(&q, 0, x0, 1, &so, &res, &err);
    ss_smooth_options bad = so;
    bad.rtol = -1;
    assert_int_not_equal(ss_smooth_run(&p, 0, x0, 10, &bad, &res, &err),
                         SS_OK);
    bad = so;
    bad.hmax = 1e-9;
    bad.max_steps = 1000;
    assert_int_not_equal(ss_smooth_run(&p, 0, x0, 10, &bad, &res, &err),
                         SS_OK);
    ss_smooth_steady st;
    assert_int_equal(ss_smooth_steady_state(&p, &st, &err), SS_OK);
    handler_untouched();
}

/* Both models' classification on OpenMP threads, as stickslip map runs
 * it: the handler of the whole process is read by every thread. */
static void map_on_threads(void **state)
{
    (void)state;
    ss_params p;
    kp50(&p);
    int fails = 0;
#pragma omp parallel for schedule(dynamic) reduction(+ : fails)
    for (int i = 0; i < 8; i++) {
        ss_params q = p;
        q.Omega_0 = 2 + 4 * (i % 4);
        q.W = i < 4 ? 2e4 : 2e5;
        const double x0[4] = {0, 0, 0, 0};
        ss_opmap_point pt;
        ss_opmap_opts o;
        ss_opmap_opts_default(&o);
        o.t_end = 100;
        ss_model model = i % 2 ? SS_MODEL_SMOOTH : SS_MODEL_PIECEWISE;
        if (ss_opmap_classify(&q, model, &o, x0, &pt, NULL) != SS_OK)
            fails++;
    }
    assert_int_equal(fails, 0);
    handler_untouched();
}

/* ---- the checked calls against GSL's own, handler off -------------- */

static int nan_after; /* evaluations before the function turns NaN */

static double turns_nan(double x, void *params)
{
    (void)params;
    return nan_after-- > 0 ? x * x - 2 : NAN;
}

static double parabola(double x, void *params)
{
    (void)params;
    return nan_after-- > 0 ? (x - 0.3) * (x - 0.3) : NAN;
}

static void root_calls(void **state)
{
    (void)state;
    gsl_function F = {turns_nan, NULL};
    ss_gsl_fn G;
    gsl_root_fsolver *a = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    gsl_root_fsolver *b = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    /* rejected brackets: the same status as GSL's with the handler off */
    double brackets[4][2] = {{2, 1}, {2, 3}, {0, 2}, {NAN, 2}};
    int nans[4] = {9, 9, 0, 9};
    for (int c = 0; c < 4; c++) {
        ss__gsl_fn_init(&G, &F);
        nan_after = nans[c];
        int mine = ss__root_set(a, &G, brackets[c][0], brackets[c][1]);
        gsl_set_error_handler_off();
        nan_after = nans[c];
        int gsls = gsl_root_fsolver_set(b, &F, brackets[c][0], brackets[c][1]);
        gsl_set_error_handler(app_handler);
        assert_int_not_equal(mine, GSL_SUCCESS);
        assert_int_equal(mine, gsls);
    }
    /* a NaN met in the third iteration: GSL_EBADFUNC, state as GSL's */
    for (int after = 2; after < 7; after++) {
        ss__gsl_fn_init(&G, &F);
        nan_after = after;
        int st1 = ss__root_set(a, &G, 0, 2);
        while (st1 == GSL_SUCCESS)
            st1 = ss__root_iterate(a, &G);
        gsl_set_error_handler_off();
        nan_after = after;
        int st2 = gsl_root_fsolver_set(b, &F, 0, 2);
        while (st2 == GSL_SUCCESS)
            st2 = gsl_root_fsolver_iterate(b);
        gsl_set_error_handler(app_handler);
        assert_int_equal(st1, GSL_EBADFUNC);
        assert_int_equal(st1, st2);
        double ra = gsl_root_fsolver_root(a), rb = gsl_root_fsolver_root(b);
        double la = gsl_root_fsolver_x_lower(a);
        double lb = gsl_root_fsolver_x_lower(b);
        assert_memory_equal(&ra, &rb, sizeof ra);
        assert_memory_equal(&la, &lb, sizeof la);
    }
    assert_int_equal(ss__root_test_interval(1, 2, -1, 0), GSL_EBADTOL);
    assert_int_equal(ss__root_test_interval(2, 1, 0, 0.1), GSL_EINVAL);
    gsl_root_fsolver_free(a);
    gsl_root_fsolver_free(b);
    handler_untouched();
}

static void min_calls(void **state)
{
    (void)state;
    gsl_function F = {parabola, NULL};
    ss_gsl_fn G;
    gsl_min_fminimizer *a = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    gsl_min_fminimizer *b = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    ss__gsl_fn_init(&G, &F);
    nan_after = 99;
    assert_int_equal(ss__min_set_with_values(a, &G, 0.5, 1, 0, 0.09, 1, 0.49),
                     GSL_EINVAL); /* f(xm) above an end */
    assert_int_equal(ss__min_set_with_values(a, &G, 2, 0, 0, 1, 1, 1),
                     GSL_EINVAL); /* xm outside */
    for (int after = 0; after < 6; after++) {
        ss__gsl_fn_init(&G, &F);
        nan_after = after;
        int st1 = ss__min_set_with_values(a, &G, 0.4, 0.01, 0, 0.09, 1, 0.49);
        while (st1 == GSL_SUCCESS)
            st1 = ss__min_iterate(a, &G);
        gsl_set_error_handler_off();
        nan_after = after;
        int st2 = gsl_min_fminimizer_set_with_values(b, &F, 0.4, 0.01, 0,
                                                     0.09, 1, 0.49);
        while (st2 == GSL_SUCCESS)
            st2 = gsl_min_fminimizer_iterate(b);
        gsl_set_error_handler(app_handler);
        assert_int_equal(st1, GSL_EBADFUNC);
        assert_int_equal(st1, st2);
        if (after > 0) {
            double xa = gsl_min_fminimizer_x_minimum(a);
            double xb = gsl_min_fminimizer_x_minimum(b);
            assert_memory_equal(&xa, &xb, sizeof xa);
        }
    }
    assert_int_equal(ss__min_test_interval(0, 1, 0, -1), GSL_EBADTOL);
    gsl_min_fminimizer_free(a);
    gsl_min_fminimizer_free(b);
    handler_untouched();
}

static int decay(double t, const double y[], double f[], void *params)
{
    (void)t;
    (void)params;
    f[0] = -y[0];
    return GSL_SUCCESS;
}

static void ode_calls(void **state)
{
    (void)state;
    gsl_odeiv2_system sys = {decay, NULL, 1, NULL};
    assert_null(ss__driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 0, 1e-8,
                                       1e-8));
    assert_null(ss__driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-3,
                                       -1, 1e-8));
    assert_null(ss__driver_alloc_standard_new(&sys, gsl_odeiv2_step_rk8pd,
                                              1e-3, 1e-8, 1e-8, -1, 0));
    assert_null(ss__control_standard_new(1e-8, -1, 1, 0));
    gsl_odeiv2_driver *d = ss__driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd,
                                                  1e-3, 1e-10, 1e-10);
    assert_non_null(d);
    double t = 0, y[1] = {1};
    assert_int_equal(ss__driver_apply(d, &t, -1, y), GSL_EINVAL);
    assert_int_equal(ss__driver_apply(d, &t, 1, y), GSL_SUCCESS);
    assert_true(fabs(y[0] - exp(-1)) < 1e-9);
    assert_int_equal(ss__driver_reset_hstart(d, 0), GSL_EINVAL);
    assert_int_equal(ss__driver_reset_hstart(d, NAN), GSL_EINVAL);
    assert_int_equal(ss__driver_reset_hstart(d, 1e-3), GSL_SUCCESS);
    double h = 1e-3;
    assert_int_equal(ss__evolve_apply(d->e, d->c, d->s, &sys, &t, 0.5, &h, y),
                     GSL_EINVAL); /* backwards with a forward step */
    gsl_odeiv2_driver_free(d);
    handler_untouched();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(piecewise_paths, install),
        cmocka_unit_test_setup(cycles_and_continuation, install),
        cmocka_unit_test_setup(smooth_paths, install),
        cmocka_unit_test_setup(map_on_threads, install),
        cmocka_unit_test_setup(root_calls, install),
        cmocka_unit_test_setup(min_calls, install),
        cmocka_unit_test_setup(ode_calls, install),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
