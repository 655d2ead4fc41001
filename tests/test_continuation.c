/* test_continuation.c: the continuation's own behaviour, over the pieces
 * and the state it exports (stickslip/continuation.h): a branch's last
 * step lands on the interval's end or on the parameter's domain limit,
 * with the special points on it located; steps that collapse end the
 * branch at once with a named stop; a branch resumed from two of its
 * points goes on as the uninterrupted run. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"

static ss_params slip_stick(void)
{
    ss_params p;
    ss_params_default(&p);
    p.kappa_p = 50;
    p.kappa_i = 750;
    return p;
}

/* The piecewise map in `param` and the attracting cycle at p. */
static void pw_start(const ss_params *p, const char *param,
                     ss_cycle_map *map, ss_pw_cycle_ctx *ctx, double x[3])
{
    ss_piecewise *pw = ss_piecewise_alloc(p, SS_RULE_PAPER, NULL);
    double x0[4] = {0, 0, 0, 0};
    ss_orbit o;
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 20, 1, 1e4, &o, NULL),
                     SS_OK);
    ss_piecewise_free(pw);
    assert_int_equal(ss_pw_cycle_map_init(map, ctx, p, SS_RULE_PAPER, param,
                                          NULL), SS_OK);
    ctx->max_period = 10 * o.period;
    memcpy(x, o.x, sizeof o.x);
}

static const ss_cont_point *find_label(const ss_cont_result *r,
                                       const char *label)
{
    for (size_t i = 0; i < r->npoints; i++)
        if (r->points[i].label && strcmp(r->points[i].label, label) == 0)
            return &r->points[i];
    return NULL;
}

/* kappa_p from 50 down to 0.3: the last prediction went to kappa_p < 0,
 * and the branch ended at 1.396, SS_OK, its message the parameter check's,
 * without the torus point at 0.9555 that a start from 1.5 finds.  Now the
 * last point is at 0.3 exactly, a cycle there (Newton at kappa_p = 0.3
 * from it, independently), and the torus point is the start from 1.5's. */
static void last_step_lands_on_the_end(void **state)
{
    (void)state;
    ss_params p = slip_stick();
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    double x[3];
    pw_start(&p, "kappa_p", &map, &ctx, x);
    ss_cont_opts o = {.from = 50, .to = 0.3};
    ss_cont_result r;
    ss_error e = {0, ""};
    assert_int_equal(ss_continue_cycles(&map, x, 50, &o, &r, &e), SS_OK);
    assert_int_equal(r.stop_reason, SS_OK);
    const ss_cont_point *end = &r.points[r.npoints - 1];
    print_message("    %zu points, the last at kappa_p = %.17g: %s\n",
                  r.npoints, end->param, e.message);
    assert_true(end->param == 0.3);
    assert_null(end->label);
    assert_non_null(strstr(e.message, "end of the interval"));
    ss_params q = p;
    q.kappa_p = 0.3;
    ss_piecewise *pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, NULL);
    ss_orbit ob;
    assert_int_equal(ss_orbit_newton(pw, end->x, 1, 1e4, &ob, NULL), SS_OK);
    ss_piecewise_free(pw);
    print_message("    Newton at 0.3: period %.15g, the branch's %.15g\n",
                  ob.period, end->period);
    assert_true(fabs(ob.period - end->period) <= 1e-9 * ob.period);
    const ss_cont_point *torus = find_label(&r, "torus");
    assert_non_null(torus);

    ss_params p2 = p;
    p2.kappa_p = 1.5;
    ss_cycle_map map2;
    ss_pw_cycle_ctx ctx2;
    pw_start(&p2, "kappa_p", &map2, &ctx2, x);
    ss_cont_opts o2 = {.from = 1.5, .to = 0.3};
    ss_cont_result r2;
    assert_int_equal(ss_continue_cycles(&map2, x, 1.5, &o2, &r2, NULL),
                     SS_OK);
    const ss_cont_point *torus2 = find_label(&r2, "torus");
    assert_non_null(torus2);
    print_message("    torus at %.12g (from 50), %.12g (from 1.5)\n",
                  torus->param, torus2->param);
    assert_true(fabs(torus->param - torus2->param) <= 1e-8);
    assert_true(r2.points[r2.npoints - 1].param == 0.3);
    ss_cont_result_free(&r);
    ss_cont_result_free(&r2);
}

/* Toward kappa_p = -1, past the parameter's domain: the branch lands on
 * kappa_p = 0 and says so (it had stalled at 2.6e-8, "cannot be
 * continued", with the parameter check's message). */
static void last_step_lands_on_the_domain_limit(void **state)
{
    (void)state;
    ss_params p = slip_stick();
    p.kappa_p = 1.5;
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    double x[3];
    pw_start(&p, "kappa_p", &map, &ctx, x);
    ss_cont_opts o = {.from = 1.5, .to = -1};
    ss_cont_result r;
    ss_error e = {0, ""};
    assert_int_equal(ss_continue_cycles(&map, x, 1.5, &o, &r, &e), SS_OK);
    const ss_cont_point *end = &r.points[r.npoints - 1];
    print_message("    the last point at kappa_p = %.17g: %s\n", end->param,
                  e.message);
    assert_true(end->param == 0);
    assert_non_null(strstr(e.message, "domain"));
    ss_cont_result_free(&r);
}

/* The smooth model's shooting from the stable side of its fold (beta_v =
 * 100 to 300): past the fold at 258.94 the steps collapse to 1e-6 near
 * 257.43, multipliers near 200, and the branch crept on to max_points.
 * It now ends there at once, SS_STALLED, naming where and the largest
 * multiplier, with points to spare; the fold is found before. */
static void collapsing_steps_end_the_branch(void **state)
{
    (void)state;
    ss_params p = slip_stick();
    p.beta_v = 100;
    ss_smooth_orbit o;
    double x0[4] = {0, 0, 0, 0};
    assert_int_equal(ss_smooth_orbit_from_attractor(&p, NULL, x0, 300, &o,
                                                    NULL), SS_OK);
    ss_cycle_map map;
    ss_smooth_cycle_ctx ctx;
    assert_int_equal(ss_smooth_cycle_map_init(&map, &ctx, &p, "beta_v", NULL,
                                              NULL), SS_OK);
    ctx.opts.max_period = 10 * o.period;
    ss_cont_opts co = {.from = 100, .to = 300, .max_points = 400};
    ss_cont_result r;
    ss_error e = {0, ""};
    int st = ss_continue_cycles(&map, o.x, 100, &co, &r, &e);
    print_message("    %zu points: %s: %s\n", r.npoints, ss_status_name(st),
                  e.message);
    assert_int_equal(st, SS_STALLED);
    assert_int_equal(r.stop_reason, SS_STALLED);
    assert_true(r.npoints < 100);
    assert_non_null(strstr(e.message, "largest |multiplier|"));
    const ss_cont_point *fold = find_label(&r, "fold");
    assert_non_null(fold);
    assert_true(fabs(fold->param - 258.94105) < 1e-4);
    const ss_cont_point *end = &r.points[r.npoints - 1];
    assert_true(end->param > 257 && end->param < fold->param);
    assert_true(end->max_abs_multiplier > 100);
    ss_cont_result_free(&r);
}

/* Resumed from its points k - 1 and k (ss_cont_resume, the library's
 * call), a branch recomputes point k and goes on as the uninterrupted
 * run: the same special points, and its points agree to rounding. */
static void resume_goes_on_as_the_run(void **state)
{
    (void)state;
    ss_params p = slip_stick();
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    double x[3];
    pw_start(&p, "kappa_p", &map, &ctx, x);
    ss_cont_opts o = {.from = 50, .to = 0.3};
    ss_cont_result full;
    assert_int_equal(ss_continue_cycles(&map, x, 50, &o, &full, NULL),
                     SS_OK);
    /* the regular points' indices */
    size_t reg[4096], nreg = 0;
    for (size_t i = 0; i < full.npoints && nreg < 4096; i++)
        if (!full.points[i].label)
            reg[nreg++] = i;
    assert_true(nreg > 12);
    size_t k = 10;
    const ss_cont_point *a = &full.points[reg[k - 1]],
                        *b = &full.points[reg[k]];
    ss_cont_state s;
    ss_cont_result rest;
    assert_int_equal(ss_cont_resume(&map, a->x, a->param, b->x, b->param,
                                    (int)k + 1, &o, &s, &rest, NULL),
                     SS_OK);
    assert_int_equal(rest.npoints, 0);
    assert_int_equal(ss_cont_run(&s, &o, &rest, NULL), SS_OK);
    /* rest: b again, then what followed b in the full run */
    size_t off = reg[k - 1] + 1;
    assert_int_equal(rest.npoints, full.npoints - off);
    double worst = 0;
    for (size_t i = 0; i < rest.npoints; i++) {
        const ss_cont_point *u = &full.points[off + i], *v = &rest.points[i];
        assert_true((u->label == NULL) == (v->label == NULL));
        if (u->label)
            assert_string_equal(u->label, v->label);
        worst = fmax(worst, fabs(u->param - v->param)
                                / fmax(1.0, fabs(u->param)));
        worst = fmax(worst, fabs(u->period - v->period) / u->period);
    }
    print_message("    resumed at point %zu: %zu points, worst relative "
                  "difference %.2g\n", k, rest.npoints, worst);
    assert_true(worst <= 1e-9);
    ss_cont_result_free(&full);
    ss_cont_result_free(&rest);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(last_step_lands_on_the_end),
        cmocka_unit_test(last_step_lands_on_the_domain_limit),
        cmocka_unit_test(collapsing_steps_end_the_branch),
        cmocka_unit_test(resume_goes_on_as_the_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
