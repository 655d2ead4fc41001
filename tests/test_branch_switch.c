/* test_branch_switch.c: the switch onto the doubled cycle at a period
 * doubling (src/branch_switch.c).  The case of issue 24: kappa_p = 50,
 * kappa_i = 750, J_B from 446 toward 1, period doubling at J_B = 82.652
 * (period 7.643).  The doubled branch's points are checked against
 * methods that share nothing with the wrapper: Newton on P^2 by orbit.c's
 * own composition (ss_orbit_newton with m = 2), the multipliers against
 * eig of a finite-difference Jacobian of P^2, and the cycle against the
 * independent rk8pd reference integrator (two different returns, their
 * sum the period); and the smooth model's doubled map against its own
 * map applied twice. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include <lapacke.h>
#include "stickslip/stickslip.h"
#include "support/ref_discontinuous.h"
#include "support/fixtures.h"

static ss_params case24(void)
{
    ss_params p;
    fixture_controller(&p);
    p.J_B = 446;
    return p;
}

/* Stops the continuation at its first period doubling. */
static int stop_at_pd(const ss_cont_point *pt, void *ctx)
{
    (void)ctx;
    return pt->label && strcmp(pt->label, "period-doubling") == 0;
}

/* The period-1 branch from the attractor at J_B = 446 up to its first
 * period doubling: that point. */
static ss_cont_point first_pd(ss_cycle_map *map, ss_pw_cycle_ctx *ctx)
{
    ss_params p = case24();
    ss_error e;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &e);
    assert_non_null(pw);
    double x0[4] = {0, 0, 0, 0};
    ss_orbit o;
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 20, 1, 1e4, &o, &e),
                     SS_OK);
    ss_piecewise_free(pw);
    assert_int_equal(ss_pw_cycle_map_init(map, ctx, &p, SS_RULE_PAPER, "J_B",
                                          &e), SS_OK);
    ctx->max_period = 10 * o.period;
    ss_cont_opts opts = {.from = 446, .to = 1, .max_points = 400,
                         .on_point = stop_at_pd};
    ss_cont_result res;
    ss_continue_cycles(map, o.x, 446, &opts, &res, &e);
    assert_int_equal(res.stop_reason, SS_EINTERRUPT);
    ss_cont_point pd = res.points[res.npoints - 1];
    ss_cont_result_free(&res);
    assert_string_equal(pd.label, "period-doubling");
    return pd;
}

static void fd_jacobian2(ss_piecewise *pw, const double x[3], double J[9])
{
    for (int j = 0; j < 3; j++) {
        double h = 1e-6 * (1 + fabs(x[j])), xp[3], xm[3], Pp[3], Pm[3];
        ss_orbit t;
        memcpy(xp, x, sizeof xp);
        memcpy(xm, x, sizeof xm);
        xp[j] += h;
        xm[j] -= h;
        assert_int_equal(ss_return_map_m(pw, xp, 2, 1e3, &t, Pp, NULL, NULL),
                         SS_OK);
        assert_int_equal(ss_return_map_m(pw, xm, 2, 1e3, &t, Pm, NULL, NULL),
                         SS_OK);
        for (int i = 0; i < 3; i++)
            J[3 * i + j] = (Pp[i] - Pm[i]) / (2 * h);
    }
}

static int collect(const ss_cont_point *pt, void *ctx)
{
    (void)pt, (void)ctx;
    return 0;
}

static void doubled_cycle_at_the_period_doubling(void **state)
{
    (void)state;
    ss_cycle_map map, twice;
    ss_pw_cycle_ctx ctx;
    ss_doubled_ctx dctx;
    ss_error e;
    ss_cont_point pd = first_pd(&map, &ctx);
    print_message("    period doubling at J_B = %.12g, period %.12g\n",
                  pd.param, pd.period);
    assert_true(fabs(pd.param - 82.652) < 1e-3);
    assert_true(fabs(pd.period - 7.643) < 1e-3);

    assert_int_equal(ss_cycle_map_doubled(&twice, &dctx, &map, &e), SS_OK);
    ss_pd_switch sw;
    int st = ss_switch_period_doubling(&map, &twice, pd.param, pd.x, 0, &sw,
                                       &e);
    if (st != SS_OK)
        fail_msg("%s: %s", ss_status_name(st), e.message);
    print_message("    switch: multiplier %.12g, eps %.3g, at J_B = %.15g "
                  "(side %+d), %d iterations, residual %.2e, returns %.3g "
                  "apart\n", sw.multiplier, sw.eps, sw.mu, sw.side,
                  sw.iterations, sw.residual, sw.separation);
    assert_true(fabs(sw.multiplier + 1) < 1e-6);
    assert_true(sw.residual < 1e-9);
    assert_true(sw.separation > sw.eps);
    /* the pitchfork of P o P: mu - mu* of the order of eps^2 */
    assert_true(fabs(sw.mu - pd.param) < 1e-2 * fabs(pd.param));
    assert_true(sw.side == 1 || sw.side == -1);

    /* the doubled branch, a few points away from the period doubling */
    ss_cont_opts opts = {.from = sw.mu, .to = sw.side > 0 ? 446 : 1,
                         .max_points = 12, .on_point = collect};
    ss_cont_result res;
    ss_continue_cycles(&twice, sw.x, sw.mu, &opts, &res, &e);
    assert_true(res.npoints >= 5);
    /* its first point: twice the period-1 cycle's period */
    print_message("    doubled branch: %zu points, first period %.12g (2 x "
                  "%.12g), last at J_B = %.12g, period %.12g, sequence "
                  "'%s'\n", res.npoints, res.points[0].period, pd.period,
                  res.points[res.npoints - 1].param,
                  res.points[res.npoints - 1].period,
                  res.points[res.npoints - 1].sequence);
    assert_true(fabs(res.points[0].period - 2 * pd.period)
                < 1e-3 * pd.period);
    const ss_cont_point *q = &res.points[res.npoints - 1];
    assert_true(sw.side > 0 ? q->param > sw.mu : q->param < sw.mu);
    /* the pitchfork's two sides: on the side where the period-1 cycle is
     * stable (above, as the branch from 446 came), the doubled cycle near
     * the bifurcation is not (subcritical), and the other way round */
    assert_true(pd.stable || sw.side < 0);
    assert_int_equal(res.points[1].stable, sw.side < 0);
    assert_string_equal(q->sequence, "stick slip+ stick slip+");

    /* the same cycle by orbit.c's Newton on P^2 (ss_return_map_m) */
    ss_params p = case24();
    p.J_B = q->param;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &e);
    ss_orbit o;
    assert_int_equal(ss_orbit_newton(pw, q->x, 2, 1e3, &o, &e), SS_OK);
    double dx = 0;
    for (int i = 0; i < 3; i++)
        dx = fmax(dx, fabs(o.x[i] - q->x[i]) / (1 + fabs(q->x[i])));
    print_message("    orbit Newton m=2: |dx| %.2e, period %.15g vs %.15g\n",
                  dx, o.period, q->period);
    assert_true(dx < 1e-9);
    assert_true(fabs(o.period - q->period) < 1e-9 * q->period);
    /* not a fixed point of P: its two returns differ */
    ss_orbit o1;
    double P1[3];
    assert_int_equal(ss_return_map_m(pw, q->x, 1, 1e3, &o1, P1, NULL, NULL),
                     SS_OK);
    double sep = 0;
    for (int i = 0; i < 3; i++)
        sep = fmax(sep, fabs(P1[i] - q->x[i]));
    assert_true(sep > 1e-3);

    /* multipliers: those of P^2, eig of its finite-difference Jacobian */
    double J[9], wr[3], wi[3], vl[1], vr[1];
    fd_jacobian2(pw, q->x, J);
    assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 3, J, 3, wr,
                                   wi, vl, 1, vr, 1), 0);
    for (int i = 0; i < 3; i++) {
        double best = INFINITY;
        for (int j = 0; j < 3; j++)
            best = fmin(best, hypot(wr[j] - q->mult_re[i],
                                    wi[j] - q->mult_im[i]));
        print_message("    multiplier %d: %.10g%+.10gi%s, FD within %.2e\n",
                      i, q->mult_re[i], q->mult_im[i],
                      q->trivial[i] ? " (trivial)" : "", best);
        assert_true(best < 1e-5 * (1 + hypot(q->mult_re[i], q->mult_im[i])));
    }
    int ntriv = q->trivial[0] + q->trivial[1] + q->trivial[2];
    assert_int_equal(ntriv, 1);

    /* the reference integrator from the cycle's section state (at t = 0,
     * in stick): stick onsets alternate between two intervals that add
     * up to the period */
    double x0[4] = {q->x[0], q->x[1], q->x[2], 0};
    static ref_event re[200];
    size_t n, k = 0;
    double t[200];
    assert_int_equal(ref_simulate(&p, 0, 0, x0, 6.5 * q->period, 1e-12, re,
                                  200, &n, NULL), 0);
    t[k++] = 0;
    for (size_t i = 0; i < n; i++)
        if (re[i].to == 0 && re[i].from != 0)
            t[k++] = re[i].t;
    assert_true(k >= 13);
    double d1 = t[1] - t[0], d2 = t[2] - t[1];
    print_message("    rk8pd: returns %.12g + %.12g = %.12g (period "
                  "%.12g); after 6 periods %.12g\n", d1, d2, d1 + d2,
                  q->period, t[12]);
    assert_true(fabs(d1 - d2) > 1e-5 * q->period); /* (rk8pd: 1e-8) */
    assert_true(fabs(d1 + d2 - q->period) < 1e-8 * q->period);
    assert_true(fabs(t[12] - 6 * q->period) < 1e-7 * q->period);
    assert_true(fabs((t[12] - t[11]) - d2) < 1e-7 * q->period);
    ss_piecewise_free(pw);
    ss_cont_result_free(&res);
    ss_pw_cycle_ctx_release(&ctx);
}

/* A map that is not at a period doubling is refused, by name. */
static void no_switch_without_multiplier_minus_one(void **state)
{
    (void)state;
    ss_params p = case24();
    ss_error e;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &e);
    double x0[4] = {0, 0, 0, 0};
    ss_orbit o;
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 20, 1, 1e4, &o, &e),
                     SS_OK);
    ss_piecewise_free(pw);
    ss_cycle_map map, twice;
    ss_pw_cycle_ctx ctx;
    ss_doubled_ctx dctx;
    assert_int_equal(ss_pw_cycle_map_init(&map, &ctx, &p, SS_RULE_PAPER,
                                          "J_B", &e), SS_OK);
    assert_int_equal(ss_cycle_map_doubled(&twice, &dctx, &map, &e), SS_OK);
    ss_pd_switch sw;
    assert_int_equal(ss_switch_period_doubling(&map, &twice, 446, o.x, 0,
                                               &sw, &e), SS_EDOMAIN);
    print_message("    %s\n", e.message);
    assert_non_null(strstr(e.message, "near -1"));
    ss_pw_cycle_ctx_release(&ctx);
}

/* The smooth model's doubled map is its map applied twice: the state, the
 * Jacobian product, the period and the sequence joined at the section. */
static void smooth_doubled_map_is_the_map_twice(void **state)
{
    (void)state;
    ss_params p = case24();
    ss_error e;
    ss_smooth_cycle_opts so;
    ss_smooth_cycle_opts_default(&so);
    ss_smooth_orbit so1;
    double x0[4] = {0, 0, 0, 0};
    assert_int_equal(ss_smooth_orbit_from_attractor(&p, &so, x0, 0, &so1, &e),
                     SS_OK);
    ss_cycle_map map, twice;
    ss_smooth_cycle_ctx ctx;
    ss_doubled_ctx dctx;
    assert_int_equal(ss_smooth_cycle_map_init(&map, &ctx, &p, "J_B", &so, &e),
                     SS_OK);
    assert_int_equal(ss_cycle_map_doubled(&twice, &dctx, &map, &e), SS_OK);
    double x[3] = {so1.x[0] + 0.01, so1.x[1], so1.x[2]};
    double y[3], z[3], w[3], D1[9], D2[9], DW[9];
    ss_cont_point i1, i2, iw;
    assert_int_equal(map.eval(map.ctx, 446, x, y, D1, &i1, &e), SS_OK);
    assert_int_equal(map.eval(map.ctx, 446, y, z, D2, &i2, &e), SS_OK);
    assert_int_equal(twice.eval(twice.ctx, 446, x, w, DW, &iw, &e), SS_OK);
    for (int i = 0; i < 3; i++) {
        assert_true(w[i] == z[i]);
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += D2[3 * i + k] * D1[3 * k + j];
            assert_true(fabs(DW[3 * i + j] - s) <= 1e-12 * (1 + fabs(s)));
        }
    }
    assert_true(iw.period == i1.period + i2.period);
    print_message("    smooth: '%s' + '%s' -> '%s'\n", i1.sequence,
                  i2.sequence, iw.sequence);
    assert_string_equal(i1.sequence, "slip+ stick slip+");
    assert_string_equal(iw.sequence, "slip+ stick slip+ stick slip+");
    int ntriv = iw.trivial[0] + iw.trivial[1] + iw.trivial[2];
    assert_int_equal(ntriv, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(doubled_cycle_at_the_period_doubling),
        cmocka_unit_test(no_switch_without_multiplier_minus_one),
        cmocka_unit_test(smooth_doubled_map_is_the_map_twice),
    };
    return cmocka_run_group_tests_name("branch switch", tests, NULL, NULL);
}
