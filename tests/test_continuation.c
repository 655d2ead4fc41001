/* test_continuation.c: the continuation's own behaviour, over the pieces
 * and the state it exports (stickslip/continuation.h): a branch's last
 * step lands on the interval's end or on the parameter's domain limit,
 * with the special points on it located; steps that collapse end the
 * branch at once with a named stop; a branch resumed from two of its
 * points goes on as the uninterrupted run; and the piecewise branches'
 * ends (existence boundaries and grazings, against a sweep of the
 * simulator and the reference integrator across them), folds, kinks and
 * bounds, moved here from test_returnmap.c. */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include <lapacke.h>
#include "stickslip/stickslip.h"
#include "support/cycle_sets.h"
#include "support/ref_discontinuous.h"

static ss_params slip_stick_table2(void)
{
    ss_params p;
    fixture_controller(&p);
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
    ss_params p = slip_stick_table2();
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
    assert_int_equal(ss_orbit_newton(pw, end->x, 1, SS_MAX_PERIOD, &ob, NULL), SS_OK);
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
    ss_pw_cycle_ctx_release(&ctx);
    ss_pw_cycle_ctx_release(&ctx2);
}

/* Toward kappa_p = -1, past the parameter's domain: the branch lands on
 * kappa_p = 0 and says so (it had stalled at 2.6e-8, "cannot be
 * continued", with the parameter check's message). */
static void last_step_lands_on_the_domain_limit(void **state)
{
    (void)state;
    ss_params p = slip_stick_table2();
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
    ss_pw_cycle_ctx_release(&ctx);
}

/* The smooth model's shooting from the stable side of its fold (beta_v =
 * 100 to 300): past the fold at 258.94 the steps collapse to 1e-6 near
 * 257.43, multipliers near 200, and the branch crept on to max_points.
 * It now ends there at once, SS_STALLED, naming where and the largest
 * multiplier, with points to spare; the fold is found before. */
static void collapsing_steps_end_the_branch(void **state)
{
    (void)state;
    ss_params p = slip_stick_table2();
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
    ss_params p = slip_stick_table2();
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
    ss_pw_cycle_ctx_release(&ctx);
}

/* Attractor-following sweep: from the cycle at beta_v, does the simulator
 * still slip-stick after 200 returns at beta_v? */
static int persists(double beta_v, const double x[3])
{
    ss_params p = fixture_slip_stick(beta_v);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    double xs[3];
    memcpy(xs, x, sizeof xs);
    int ok = 1;
    for (int i = 0; i < 200 && ok; i++) {
        ss_return r;
        ok = ss_return_map(pw, xs, 200, &r, NULL, NULL) == SS_OK;
        memcpy(xs, r.x, sizeof xs);
    }
    ss_piecewise_free(pw);
    return ok;
}

/* The cycle branch in `param` from the attractor *o reached from rest at
 * p, continued from `from` to `to`; returns the continuation's status. */
static int branch_from_rest(const ss_params *p, const char *param,
                            double from, double to, int max_points,
                            ss_orbit *o, ss_cont_result *res)
{
    ss_piecewise *pw = ss_piecewise_alloc(p, SS_RULE_PAPER, NULL);
    double x0[4] = {0, 0, 0, 0};
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 5, 1, 1e3, o, NULL),
                     SS_OK);
    ss_piecewise_free(pw);
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    assert_int_equal(ss_pw_cycle_map_init(&map, &ctx, p, SS_RULE_PAPER,
                                          param, NULL), SS_OK);
    ctx.max_period = 10 * o->period;
    ss_cont_opts opts = {.from = from, .to = to, .max_points = max_points};
    ss_error e;
    int st = ss_continue_cycles(&map, o->x, from, &opts, res, &e);
    ss_pw_cycle_ctx_release(&ctx);
    return st;
}

static void end_of_branch_against_sweep(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0);
    ss_orbit o;
    ss_cont_result res;
    branch_from_rest(&p, "beta_v", 0, 300, 500, &o, &res);
    assert_int_equal(res.stop_reason, SS_NEVER);
    const ss_cont_point *end = &res.points[res.npoints - 1];
    assert_string_equal(end->label, "grazing");
    double bstar = end->param;
    /* the sweep: step beta_v up by 1 carrying the attractor's state */
    double xs[3];
    memcpy(xs, o.x, sizeof xs);
    double b = 0, last_ok = 0;
    for (b = 0; b <= 200; b += 1) {
        if (!persists(b, xs))
            break;
        last_ok = b;
        ss_params q = fixture_slip_stick(b);
        ss_piecewise *w = ss_piecewise_alloc(&q, SS_RULE_PAPER, NULL);
        ss_orbit ob;
        assert_int_equal(ss_orbit_newton(w, xs, 1, 1e3, &ob, NULL), SS_OK);
        memcpy(xs, ob.x, sizeof xs);
        ss_piecewise_free(w);
    }
    print_message("    continuation ends at beta_v = %.10f; sweep: cycles "
                  "up to %.0f, none at %.0f\n", bstar, last_ok, b);
    assert_true(last_ok < bstar && bstar < b);
    /* closer: just below the end the cycle persists, just above not */
    const ss_cont_point *pre = &res.points[res.npoints - 1];
    assert_true(persists(bstar - 1e-6, pre->x));
    assert_false(persists(bstar + 1e-6, pre->x));
    /* all points before the end are stable cycles with |mult| < 1 */
    for (size_t i = 0; i < res.npoints; i++)
        assert_true(res.points[i].stable
                    && res.points[i].max_abs_multiplier < 1);
    ss_cont_result_free(&res);
}

/* The folds of the branch in Omega_0 (kappa_p = 50, kappa_i = 750: a dozen
 * of them between 1 and 20 rad/s) are roots of the tangent's parameter
 * component; there, independently, the return map's Jacobian has a
 * multiplier 1.  Brent's root in arclength puts it within 1e-7 of 1. */
static void folds_have_multiplier_one(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0);
    p.Omega_0 = 1;
    ss_orbit o;
    ss_cont_result res;
    assert_true(branch_from_rest(&p, "Omega_0", 1, 20, 200, &o, &res) >= 0);
    int folds = 0;
    double worst = 0;
    for (size_t i = 0; i < res.npoints; i++) {
        const ss_cont_point *q = &res.points[i];
        if (!q->label || strcmp(q->label, "fold") != 0)
            continue;
        double d = INFINITY;
        for (int j = 0; j < q->nmult; j++)
            d = fmin(d, hypot(q->mult_re[j] - 1, q->mult_im[j]));
        worst = fmax(worst, d);
        folds++;
    }
    ss_cont_result_free(&res);
    print_message("    %d folds, the nearest multiplier at most %.2g from 1\n",
                  folds, worst);
    assert_true(folds >= 10);
    assert_true(worst <= 1e-7);
}

/* The reference's first return from the section state x: the time of the
 * next stick onset (*period) and the first stick's duration (*tau). */
static void ref_first_return(const ss_params *p, int rule, const double x[3],
                             double T, double *period, double *tau)
{
    ref_event re[64];
    size_t n;
    double x0[4] = {x[0], x[1], x[2], 0};
    assert_int_equal(ref_simulate(p, rule, 0, x0, T, 1e-12, re, 64, &n, NULL),
                     0);
    assert_true(n >= 2 && re[0].from == 0);
    *tau = re[0].t;
    for (size_t i = 1; i < n; i++)
        if (re[i].to == 0) {
            *period = re[i].t;
            return;
        }
    fail_msg("no return in the reference's run");
}

/* The section state of a branch's point: a branch in kappa_i keeps its
 * points in the frame that stays finite as kappa_i -> 0 (continuation.h),
 * of ki_ref the start's kappa_i, p's. */
static void state_of(const ss_params *p, const char *param,
                     const ss_cont_point *pt, double x[3])
{
    ss_params q;
    if (strcmp(param, "kappa_i") == 0 && p->kappa_i > 0)
        assert_int_equal(ss_pw_cycle_section_state(p, p->kappa_i, pt->param,
                                                   pt->x, &q, x, NULL),
                         SS_OK);
    else
        memcpy(x, pt->x, 3 * sizeof *x);
}

/* Just above the grazing (mu + d), the cycle at mu + d (Newton from the
 * branch's end) is the reference's too; just below (mu - d), the
 * reference from that cycle's state returns at a different time: the
 * phase ends at its dip, the jump. */
static void check_jump(const ss_params *p, ss_rule rule, const char *param,
                       const ss_cont_point *end, double d)
{
    ss_params q = *p;
    double xe[3];
    state_of(p, param, end, xe);
    assert_int_equal(ss_params_set(&q, param, end->param + d, NULL), SS_OK);
    ss_piecewise *pw = ss_piecewise_alloc(&q, rule, NULL);
    ss_orbit o;
    assert_int_equal(ss_orbit_newton(pw, xe, 1, 1e3, &o, NULL), SS_OK);
    ss_piecewise_free(pw);
    double Ta, taua, Tb, taub;
    int r = rule == SS_RULE_STATIC;
    ref_first_return(&q, r, o.x, 2 * o.period, &Ta, &taua);
    assert_int_equal(ss_params_set(&q, param, end->param - d, NULL), SS_OK);
    ref_first_return(&q, r, o.x, 2 * o.period, &Tb, &taub);
    print_message("    reference from the cycle at %s + %g: return %.9f s "
                  "(cycle %.9f s); at %s - %g: %.9f s\n", param, d, Ta,
                  o.period, param, d, Tb);
    assert_true(fabs(Ta - o.period) < 1e-7 * o.period);
    assert_true(fabs(taua - o.stick_duration) < 1e-7 * o.period);
    assert_true(fabs(Tb - Ta) > 0.1);
}

/* At the branch's end the map jumps: from the end's state, the
 * reference's first return at mu (1 - d) and at mu (1 + d), one side of
 * the grazing and the other (which is which depends on how the state
 * moves along the branch), is the closed form's on each side and differs
 * by more than 1e-4 of the period between them, a thousand times what the
 * return's slope along these branches moves it over 2d (multipliers up to
 * 1e3).  (At the end itself, within 1e-9 of the tangency, the reference
 * may fall on either side.) */
static void check_jump_at(const ss_params *p, ss_rule rule, const char *param,
                          const ss_cont_point *end, double d)
{
    ss_params q = *p;
    int r = rule == SS_RULE_STATIC;
    double T[2], xe[3];
    state_of(p, param, end, xe);
    for (int k = 0; k < 2; k++) {
        double mu = end->param * (1 + (2 * k - 1) * d), tau;
        assert_int_equal(ss_params_set(&q, param, mu, NULL), SS_OK);
        ref_first_return(&q, r, xe, 4 * end->period, &T[k], &tau);
        ss_piecewise *pw = ss_piecewise_alloc(&q, rule, NULL);
        ss_return ret;
        assert_int_equal(ss_return_map(pw, xe, 4 * end->period, &ret,
                                       NULL, NULL), SS_OK);
        ss_piecewise_free(pw);
        assert_true(fabs(ret.period - T[k]) < 1e-7 * end->period);
        assert_true(fabs(ret.tau - tau) < 1e-7 * end->period);
    }
    print_message("    reference from the end's state: return %.9f s at "
                  "%s (1 - %g), %.9f s at (1 + %g), as the closed form's; "
                  "the cycle's %.9f s\n", T[0], param, d, T[1], d,
                  end->period);
    assert_true(fabs(T[1] - T[0]) > 1e-4 * end->period);
}

/* Continue from the attractor reached from rest (after 20 onsets) with the
 * given rule; the end of the branch and the continuation's status. */
static int branch_end(const ss_params *p, ss_rule rule, const char *param,
                      double from, double to, ss_cont_result *res,
                      ss_error *e)
{
    ss_piecewise *pw = ss_piecewise_alloc(p, rule, NULL);
    double x0[4] = {0, 0, 0, 0};
    ss_orbit o;
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 20, 1, 1e3, &o, e),
                     SS_OK);
    ss_piecewise_free(pw);
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    assert_int_equal(ss_pw_cycle_map_init(&map, &ctx, p, rule, param, NULL),
                     SS_OK);
    ctx.max_period = 10 * o.period;
    ss_cont_opts opts = {.from = from, .to = to, .max_points = 300};
    int st = ss_continue_cycles(&map, o.x, from, &opts, res, e);
    ss_pw_cycle_ctx_release(&ctx);
    return st;
}

/* The branch ends at a grazing (SS_NEVER), labelled so, with the phrase
 * in its message: its last point. */
static const ss_cont_point *grazing_end(const ss_params *p, ss_rule rule,
                                        const char *param, double from,
                                        double to, const char *phrase,
                                        ss_cont_result *res)
{
    ss_error e;
    assert_int_equal(branch_end(p, rule, param, from, to, res, &e), SS_NEVER);
    print_message("    %s\n", e.message);
    const ss_cont_point *end = &res->points[res->npoints - 1];
    assert_string_equal(end->label, "grazing");
    assert_non_null(strstr(e.message, phrase));
    return end;
}

/* Interior grazings, from a random stress of the continuation: a slip
 * phase whose theta_dot dips to 0 inside it (kappa_i), a stick whose |u|
 * comes up to W S_f inside it (W).  Beyond each the phase ends at the dip
 * and the cycle jumps while its sequence of phases stays; the corrector
 * stalled there with "the corrector does not converge" (and a fold with
 * no unit multiplier before the stick's).  Now the branch ends there,
 * named, with the monitor that says which, and the reference shows the
 * jump (check_jump). */
static void interior_grazing_ends_the_branch(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "dip");
    ss_cont_result res;
    const ss_cont_point *end;
    end = grazing_end(&p, SS_RULE_PAPER, "kappa_i", p.kappa_i, p.kappa_i / 3,
                      "slip phase", &res);
    assert_true(end->monitor[SS_STALL_SLIP_DIP] < 1e-5);
    check_jump(&p, SS_RULE_PAPER, "kappa_i", end, 2e-4);
    ss_cont_result_free(&res);

    fixture_random_set(&p, "interior_grazing_ends_the_branch");
    end = grazing_end(&p, SS_RULE_STATIC, "W", p.W, p.W / 3,
                      "stick phase", &res);
    assert_true(end->monitor[SS_STALL_STICK_MARGIN] < 1e-6);
    for (size_t i = 0; i + 1 < res.npoints; i++)
        assert_true(!res.points[i].label
                    || strcmp(res.points[i].label, "fold") != 0);
    check_jump(&p, SS_RULE_STATIC, "W", end, 0.5);
    ss_cont_result_free(&res);
}

/* The phase sequence of the reference's first return from the section
 * state x, as text ("stick slip+ slip-"). */
static void ref_sequence(const ss_params *p, int rule, const double x[3],
                         double T, char *buf, size_t n)
{
    ref_event re[64];
    size_t ne;
    double x0[4] = {x[0], x[1], x[2], 0};
    assert_int_equal(ref_simulate(p, rule, 0, x0, T, 1e-12, re, 64, &ne, NULL),
                     0);
    static const char *const name[3] = {"slip-", "stick", "slip+"};
    size_t len = (size_t)snprintf(buf, n, "stick");
    for (size_t i = 0; i < ne && re[i].to != 0; i++)
        len += (size_t)snprintf(buf + len, n - len, " %s",
                                name[re[i].to + 1]);
}

/* A reversal of zero length appears at |u| = W C_f as beta_v falls (a
 * random parameter set): the map has a kink there, on which the
 * corrector's iterates cycled, and the branch stopped with "the corrector
 * does not converge" (it crossed the same point going up).  It now steps
 * over it at fixed beta_v, labels the change where bisection puts it, the
 * same to 1e-10 from either side, and goes on; the reference's sequences
 * on either side of it agree. */
static void kink_is_crossed(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "kink_is_crossed");
    ss_cont_result down, up;
    ss_error e;
    assert_int_equal(branch_end(&p, SS_RULE_PAPER, "beta_v", 256.6, 85.5,
                                &down, &e), SS_OK);
    const ss_cont_point *kd = NULL;
    for (size_t i = 0; i < down.npoints; i++)
        if (down.points[i].label
            && strcmp(down.points[i].label, "sequence-change") == 0)
            kd = &down.points[i];
    assert_non_null(kd);
    assert_true(down.points[down.npoints - 1].param < 100);
    /* going up from below it */
    ss_params q = p;
    q.beta_v = 129.6;
    ss_piecewise *pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, NULL);
    ss_orbit o;
    assert_int_equal(ss_orbit_newton(pw, kd->x, 1, 1e3, &o, NULL), SS_OK);
    ss_piecewise_free(pw);
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    assert_int_equal(ss_pw_cycle_map_init(&map, &ctx, &q, SS_RULE_PAPER,
                                          "beta_v", NULL), SS_OK);
    ctx.max_period = 10 * o.period;
    ss_cont_opts opts = {.from = 129.6, .to = 129.62, .max_points = 100};
    ss_continue_cycles(&map, o.x, 129.6, &opts, &up, &e);
    const ss_cont_point *ku = NULL;
    for (size_t i = 0; i < up.npoints; i++)
        if (up.points[i].label
            && strcmp(up.points[i].label, "sequence-change") == 0)
            ku = &up.points[i];
    assert_non_null(ku);
    print_message("    sequence change at beta_v = %.12f (down), %.12f (up)"
                  "\n", kd->param, ku->param);
    assert_true(fabs(kd->param - ku->param) < 1e-9 * kd->param);
    /* the reference on either side, from the cycle there */
    char below[128], above[128];
    for (int side = -1; side <= 1; side += 2) {
        q.beta_v = kd->param + side * 1e-6;
        pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, NULL);
        assert_int_equal(ss_orbit_newton(pw, kd->x, 1, 1e3, &o, NULL), SS_OK);
        ss_piecewise_free(pw);
        char buf[128];
        ref_sequence(&q, 0, o.x, 1.5 * o.period, buf, sizeof buf);
        char own[128];
        snprintf(own, sizeof own, "%s", o.nphases == 2 ? "stick slip+"
                                                        : "stick slip+ slip-");
        assert_string_equal(buf, own);
        snprintf(side < 0 ? below : above, 128, "%s", buf);
    }
    print_message("    reference: \"%s\" below, \"%s\" above\n", below,
                  above);
    assert_string_not_equal(below, above);
    ss_cont_result_free(&down);
    ss_cont_result_free(&up);
    ss_pw_cycle_ctx_release(&ctx);
}

/* A slip whose end comes to |u| = W C_f (paper rule) as kappa_i grows (a
 * random parameter set), with u of the sign that reverses the slip beyond:
 * the rule switches from stick to reversal there.  The corrector stalled;
 * the branch now ends there, named, and the reference's slip from the
 * last cycle ends with the same torque at the limit. */
static void slip_end_at_the_rule_limit(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "slip_end_at_the_rule_limit");
    ss_cont_result res;
    const ss_cont_point *end;
    end = grazing_end(&p, SS_RULE_PAPER, "kappa_i", p.kappa_i, 3 * p.kappa_i,
                      "rule's limit", &res);
    assert_true(end->monitor[SS_STALL_RULE_LIMIT] < 1e-5);
    ss_params q = p;
    q.kappa_i = end->param;
    ref_event re[64];
    size_t n;
    double x0[4] = {0, 0, 0, 0};
    state_of(&p, "kappa_i", end, x0);
    assert_int_equal(ref_simulate(&q, 0, 0, x0, 2 * end->period, 1e-12, re,
                                  64, &n, NULL), 0);
    size_t k = 1;
    while (k < n && re[k].from == 0)
        k++;
    assert_true(k < n);
    double lim = p.W * p.C_f, m = fabs(fabs(re[k].u) - lim) / lim;
    print_message("    reference: the slip ends at t = %.9f s with |u| / "
                  "(W C_f) - 1 = %.2e\n", re[k].t, m);
    assert_true(m < 1e-5);
    ss_cont_result_free(&res);
}

/* Three branches from the random stress of the continuation, whose
 * corrector had stalled unnamed near a grazing at a phase's end:
 *  - a stick whose maximum of u comes up to W S_f 2.6 s before the
 *    release (the branch had gone over it to another cycle of the same
 *    phases, 3.7 s shorter, on to a fold, and stalled at another grazing
 *    0.6 s before a release, which the 64 samples of the stick missed:
 *    stick_maximum_near_the_release);
 *  - a slip whose end comes to |u| = W C_f on a steep, square-root-like
 *    stretch, where the difference in mu crossed the jump 5e-5 away, and
 *    then, with shorter differences, the branch crept on by 1e-11 in mu a
 *    step, never stalling;
 *  - a release that turns tangent (the maximum of u comes down to W S_f
 *    at the release, multipliers of 3e4), which no monitor watched.
 * Each branch now ends at its first grazing, named, and the reference
 * shows the jump there. */
static void grazings_at_a_phase_end(void **state)
{
    (void)state;
    ss_params p;
    ss_cont_result res;
    const ss_cont_point *end;

    fixture_random_set(&p, "shoulder");
    end = grazing_end(&p, SS_RULE_STATIC, "kappa_i", p.kappa_i, 3 * p.kappa_i,
                      "stick phase", &res);
    assert_true(end->monitor[SS_STALL_STICK_MARGIN] < 1e-6);
    check_jump_at(&p, SS_RULE_STATIC, "kappa_i", end, 1e-7);
    ss_cont_result_free(&res);

    fixture_random_set(&p, "grazings_at_a_phase_end");
    end = grazing_end(&p, SS_RULE_PAPER, "J_B", p.J_B, p.J_B / 3,
                      "tangent to theta_dot = 0", &res);
    assert_true(end->monitor[SS_STALL_SLIP_END] < 1e-5);
    assert_true(res.npoints < 120); /* (no creeping to max_points) */
    check_jump_at(&p, SS_RULE_PAPER, "J_B", end, 1e-7);
    ss_cont_result_free(&res);

    fixture_random_set(&p, "tangent_release");
    end = grazing_end(&p, SS_RULE_STATIC, "Omega_0", p.Omega_0, p.Omega_0 / 3,
                      "release is tangent", &res);
    assert_true(end->monitor[SS_STALL_RELEASE] < 1e-6);
    check_jump_at(&p, SS_RULE_STATIC, "Omega_0", end, 1e-7);
    ss_cont_result_free(&res);
}

/* Two branches on which the corrector had gone over a grazing to another
 * cycle without a failing step: one came ever closer to tangent releases
 * (multipliers up to 6, then 2 again, the stick 0.47 s longer at each,
 * eight times over), the other went on past a slip whose theta_dot dips
 * to 0 (to a cycle 0.15 away in the state).  A correction longer than the
 * step, or a step over a tangency that the exact monitors saw coming,
 * now shortens the step, and the branch ends there, named; no period
 * jumps on the way, and the reference shows the jump at the end. */
static void no_silent_jump_over_a_grazing(void **state)
{
    (void)state;
    ss_params p;
    ss_cont_result res;
    const ss_cont_point *end;

    fixture_random_set(&p, "no_silent_jump_over_a_grazing");
    for (int k = 0; k < 2; k++) {
        if (k == 1) {
            fixture_random_set(&p, "no_silent_jump_over_a_grazing_2");
        }
        ss_rule rule = k == 0 ? SS_RULE_STATIC : SS_RULE_PAPER;
        end = grazing_end(&p, rule, "k", p.k, k == 0 ? p.k / 3 : 3 * p.k,
                          k == 0 ? "release is tangent" : "dips to", &res);
        for (size_t i = 1; i < res.npoints; i++)
            assert_true(fabs(res.points[i].period - res.points[i - 1].period)
                        < 1e-2 * res.points[i].period);
        check_jump_at(&p, rule, "k", end, k == 0 ? 1e-7 : 1e-6);
        ss_cont_result_free(&res);
    }
}

static void stick_maximum_in_the_last_sample_interval(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "stick_49");
    p.k = 824.12026713984494;
    const double x[3] = {16.934340637283459, 0.0060378870857130396,
                         17.057926517533318};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    ss_return r;
    assert_int_equal(ss_return_map_monitored(pw, x, 1e3, &r, NULL), SS_OK);
    ss_piecewise_free(pw);
    enum { NS = 3001 };
    static double ts[NS], xs[NS][4];
    for (int i = 0; i < NS; i++)
        ts[i] = r.tau - 0.32 + 0.3 * i / (NS - 1);
    double x0[4] = {x[0], x[1], x[2], 0}, umax = -INFINITY, tmax = 0;
    assert_int_equal(ref_simulate_samples(&p, 0, 0, x0, ts, NS, xs, 1e-12),
                     0);
    for (int i = 0; i < NS; i++) {
        double u = ss_transmitted_torque(&p, xs[i]);
        if (u > umax)
            umax = u, tmax = ts[i];
    }
    double m = 1 - umax / (p.W * p.S_f);
    print_message("    stick of %.3f s: margin %.6e, the reference's %.6e "
                  "at %.4f s\n", r.tau, r.min_stick_margin, m, tmax);
    assert_true(tmax > ts[0] && tmax < ts[NS - 1]); /* an interior maximum */
    assert_true(r.tau - tmax > 0.1);
    assert_true(r.min_stick_margin < 1e-9);
    assert_true(fabs(r.min_stick_margin - m) < 1e-10);

    ss_cont_result res;
    fixture_random_set(&p, "stick_49");
    const ss_cont_point *end = grazing_end(&p, SS_RULE_PAPER, "k", p.k,
                                           3 * p.k, "stick phase", &res);
    assert_true(end->monitor[SS_STALL_STICK_MARGIN] < 1e-8);
    check_jump_at(&p, SS_RULE_PAPER, "k", end, 1e-7);
    ss_cont_result_free(&res);
}

/* The paper's slip-stick setting (kappa_p = 50, kappa_i = 750) continued
 * in k from 2000 towards 1e6: the parameter is small against the interval
 * (a tenth of it, 1e5, scales mu), and dF/dmu by a difference of 1e-6 of
 * that scale, 4e-5 of k, erred by 13 % where the map curves in k; the
 * corrector converged linearly, 4 to 5 iterations at every step, the step
 * never grew, and the branch crept (20000 points to k = 2686.32, 1e-7 a
 * step).  With differences of 1e-6 of k it reaches the tangent slip end
 * at k = 2686.506 in a few dozen points, and the reference shows the
 * jump there. */
static void no_creep_where_mu_is_small_against_the_interval(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    p.k = 2000;
    ss_cont_result res;
    const ss_cont_point *end = grazing_end(&p, SS_RULE_PAPER, "k", 2000, 1e6,
                                           "no cycle of this kind", &res);
    assert_true(res.npoints < 100);
    assert_true(end->param > 2686.5 && end->param < 2686.51);
    check_jump_at(&p, SS_RULE_PAPER, "k", end, 1e-7);
    ss_cont_result_free(&res);
}

/* A branch whose period grows: W from 1e5 (period 10.6 s) on, the stick
 * lengthening with W.  The map's bound on a return, ten periods of the
 * starting cycle, had ended the branch at W = 2.567e6 (period 105.5 s),
 * "no stick onset follows", as if at an existence boundary, though the
 * cycle goes on; the bound now follows the branch.  The reference's first
 * return from the last point's state is its period. */
static void bound_on_the_return_follows_the_branch(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    double x0[4] = {0, 0, 0, 0};
    ss_orbit o;
    ss_error e;
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 20, 1, 1e3, &o, &e),
                     SS_OK);
    ss_piecewise_free(pw);
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    assert_int_equal(ss_pw_cycle_map_init(&map, &ctx, &p, SS_RULE_PAPER, "W",
                                          NULL), SS_OK);
    ctx.max_period = 10 * o.period;
    ss_cont_opts opts = {.from = p.W, .to = 1e12, .max_points = 2000};
    ss_cont_result res;
    assert_int_equal(ss_continue_cycles(&map, o.x, p.W, &opts, &res, &e),
                     SS_OK);
    assert_int_equal(res.stop_reason, SS_HORIZON); /* (max_points) */
    const ss_cont_point *end = &res.points[res.npoints - 1];
    ss_params q = p;
    q.W = end->param;
    double T, tau;
    ref_first_return(&q, 0, end->x, 2 * end->period, &T, &tau);
    print_message("    W %.6g: period %.9f s (the start's %.6f s), the "
                  "reference's %.9f s\n", end->param, end->period, o.period,
                  T);
    assert_true(end->period > 20 * o.period);
    assert_true(fabs(T - end->period) < 1e-7 * end->period);
    ss_cont_result_free(&res);
    ss_pw_cycle_ctx_release(&ctx);
}

/* Near a slip's end that turns tangent to theta_dot = 0 the map curves in
 * mu like a square root.  Two random branches: on one (kappa_i) the
 * difference quotients in mu, 1e-6 of mu, disagreed by 35 % there and
 * their mean erred by 6 %; on the other (W) the side beyond had no cycle
 * at all, and the one-sided quotient erred by 20 %.  Either way the
 * corrector converged linearly and the branch crept toward the tangency
 * to --max-points.  A hundredfold shorter step, central where the phases
 * are the same on both sides (else the old rule: a kink keeps the longer
 * one), takes each to its end, named: the first jumps there in the
 * reference, beyond the second the slip reverses instead of sticking. */
static void no_creep_at_a_tangent_slip_end(void **state)
{
    (void)state;
    ss_params p;
    ss_cont_result res;
    const ss_cont_point *end;
    fixture_random_set(&p, "no_creep_at_a_tangent_slip_end");
    end = grazing_end(&p, SS_RULE_PAPER, "kappa_i", p.kappa_i, p.kappa_i / 3,
                      "tangent to theta_dot = 0", &res);
    assert_true(res.npoints < 60);
    assert_true(end->monitor[SS_STALL_SLIP_END] < 1e-4);
    check_jump_at(&p, SS_RULE_PAPER, "kappa_i", end, 1e-7);
    ss_cont_result_free(&res);

    fixture_random_set(&p, "no_creep_at_a_tangent_slip_end_2");
    end = grazing_end(&p, SS_RULE_PAPER, "W", p.W, p.W / 3,
                      "no cycle of this kind", &res);
    assert_true(res.npoints < 60);
    /* beyond (W falls) no stick onset follows in the reference within two
     * periods: the slip reverses instead, and again */
    ss_params q = p;
    q.W = end->param * (1 - 1e-7);
    ref_event re[8];
    size_t n;
    double x0[4] = {end->x[0], end->x[1], end->x[2], 0};
    assert_int_equal(ref_simulate(&q, 0, 0, x0, 2 * end->period, 1e-12, re,
                                  8, &n, NULL), 0);
    assert_true(n >= 1 && n <= 8 && re[0].from == 0);
    for (size_t i = 1; i < n; i++) {
        print_message("    reference at W (1 - 1e-7): t = %.9f s, %d -> %d\n",
                      re[i].t, re[i].from, re[i].to);
        assert_true(re[i].to != 0);
    }
    ss_cont_result_free(&res);
}

/* A random branch (Omega_0 falling) had ended at Omega_0 = 3.3401, "beyond
 * it no cycle of this kind exists", where the map goes on smoothly: the
 * predicted step's state had no stick onset, nor had Newton's from the
 * last point at the predicted mu, and every bisection point converged, so
 * the bisection closed on the prediction.  Newton from the bisection's
 * last point now decides; the branch goes on to a grazing at 3.1873,
 * where the reference shows the jump. */
static void no_false_end_of_the_cycle(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "no_false_end_of_the_cycle");
    ss_cont_result res;
    const ss_cont_point *end = grazing_end(&p, SS_RULE_STATIC, "Omega_0",
                                           p.Omega_0, p.Omega_0 / 3,
                                           "no cycle of this kind", &res);
    assert_true(end->param < 3.3);
    check_jump_at(&p, SS_RULE_STATIC, "Omega_0", end, 1e-7);
    ss_cont_result_free(&res);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(last_step_lands_on_the_end),
        cmocka_unit_test(last_step_lands_on_the_domain_limit),
        cmocka_unit_test(collapsing_steps_end_the_branch),
        cmocka_unit_test(resume_goes_on_as_the_run),
        cmocka_unit_test(end_of_branch_against_sweep),
        cmocka_unit_test(folds_have_multiplier_one),
        cmocka_unit_test(interior_grazing_ends_the_branch),
        cmocka_unit_test(kink_is_crossed),
        cmocka_unit_test(slip_end_at_the_rule_limit),
        cmocka_unit_test(grazings_at_a_phase_end),
        cmocka_unit_test(no_silent_jump_over_a_grazing),
        cmocka_unit_test(stick_maximum_in_the_last_sample_interval),
        cmocka_unit_test(no_creep_where_mu_is_small_against_the_interval),
        cmocka_unit_test(bound_on_the_return_follows_the_branch),
        cmocka_unit_test(no_creep_at_a_tangent_slip_end),
        cmocka_unit_test(no_false_end_of_the_cycle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
