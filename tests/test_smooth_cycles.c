/* test_smooth_cycles.c: the smooth model's section map, limit cycles,
 * Hopf points and cycle continuation (stickslip/smooth_cycles.h).
 *
 * Known answers and independent computations:
 *   - DP (variational equations) against central differences of the map;
 *   - the cycle's period against the return time of a long run by
 *     ss_smooth_run (a different integration loop, its own event location);
 *   - the multipliers of the stable slip-stick cycle inside the unit circle;
 *   - the Hopf point: the leading real part vanishes there and changes sign;
 *     the small cycle born there has period 2 pi / omega;
 *   - the Hopf point and the fold of the cycle branch in beta_v against
 *     AUTO-07p (tests/auto/: the same rotating-frame ODE, collocation with
 *     NTST = 300, NCOL = 4); the values below are from that run and
 *     tests/auto.sh recomputes them live when AUTO is installed;
 *   - failures: no return within max_period is SS_NEVER, a non-finite
 *     state SS_EINVAL, no sign change for the Hopf search SS_NEVER.
 * Parameters: Table 2 with kappa_p = 50, kappa_i = 750 (the slip-stick
 * case), beta_v as stated.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "stickslip/smooth_cycles.h"
#include "support/fixtures.h"

/* AUTO-07p 0.9.2 (tests/auto/ss.auto) */
#define AUTO_HOPF_BETA_V 37.250510535
#define AUTO_FOLD_BETA_V 258.94104951
#define AUTO_FOLD_PERIOD 9.6519602024

static void attractor(const ss_params *p, ss_smooth_orbit *o)
{
    double x0[4] = {0, 0, 0, 0};
    ss_error err;
    int st = ss_smooth_orbit_from_attractor(p, NULL, x0, 300, o, &err);
    if (st != SS_OK)
        print_error("%s\n", err.message);
    assert_int_equal(st, SS_OK);
}

static void dp_against_differences(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(100);
    ss_smooth_orbit o;
    attractor(&p, &o);
    /* at the cycle and off it */
    double pts[2][3] = {{o.x[0], o.x[1], o.x[2]},
                        {o.x[0] + 0.3, o.x[1] - 0.2, o.x[2] + 0.5}};
    for (int k = 0; k < 2; k++) {
        double Px[3], DP[9], dmax = 0, emax = 0;
        ss_error err;
        assert_int_equal(ss_smooth_return_map(&p, NULL, pts[k], Px, DP, NULL,
                                              &err), SS_OK);
        for (int j = 0; j < 3; j++) {
            double xp[3], xm[3], Pp[3], Pm[3];
            memcpy(xp, pts[k], sizeof xp);
            memcpy(xm, pts[k], sizeof xm);
            double h = 1e-5 * (1 + fabs(pts[k][j]));
            xp[j] += h;
            xm[j] -= h;
            assert_int_equal(ss_smooth_return_map(&p, NULL, xp, Pp, NULL,
                                                  NULL, &err), SS_OK);
            assert_int_equal(ss_smooth_return_map(&p, NULL, xm, Pm, NULL,
                                                  NULL, &err), SS_OK);
            for (int i = 0; i < 3; i++) {
                double fd = (Pp[i] - Pm[i]) / (2 * h);
                emax = fmax(emax, fabs(fd - DP[3 * i + j]));
                dmax = fmax(dmax, fabs(DP[3 * i + j]));
            }
        }
        /* central differences: O(h^2) truncation, O(1e-11 / h) noise */
        assert_true(emax <= 1e-5 * fmax(1, dmax));
    }
}

typedef struct onsets {
    double t[64];
    int n;
} onsets;

static int on_event(const ss_smooth_event *ev, void *ctx)
{
    onsets *s = ctx;
    if (ev->kind == SS_SMOOTH_THRESHOLD && ev->to == SS_SLIP_POS
        && ev->from == SS_STICK && s->n < 64)
        s->t[s->n++] = ev->t;
    return 0;
}

static void period_against_simulation(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(100);
    ss_smooth_orbit o;
    attractor(&p, &o);
    assert_string_equal(o.ret.sequence, "slip+ stick slip+");
    assert_true(o.stick_duration > 0.5 && o.stick_duration < o.period);
    ss_smooth_options opt;
    ss_smooth_options_default(&opt);
    opt.rtol = opt.atol = 1e-11;
    opt.on_event = on_event;
    onsets s = {{0}, 0};
    opt.ctx = &s;
    double x0[4] = {0, 0, 0, 0};
    ss_error err;
    assert_int_equal(ss_smooth_run(&p, 0, x0, 400, &opt, NULL, &err), SS_OK);
    assert_true(s.n >= 30);
    /* the last returns, long after the transient */
    double T = (s.t[s.n - 1] - s.t[s.n - 11]) / 10;
    assert_true(fabs(T - o.period) <= 1e-7 * o.period);
}

static void stable_multipliers(void **state)
{
    (void)state;
    double bv[3] = {0, 100, 250};
    for (int k = 0; k < 3; k++) {
        ss_params p;
        p = fixture_slip_stick(bv[k]);
        ss_smooth_orbit o;
        attractor(&p, &o);
        assert_true(o.stable);
        for (int i = 0; i < 3; i++)
            assert_true(hypot(o.mult_re[i], o.mult_im[i]) < 1);
        assert_true(o.residual <= 1e-8);
    }
}

static void hopf_point(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(100);
    ss_smooth_hopf h[2];
    int nh = 0;
    ss_error err;
    assert_int_equal(ss_smooth_equilibrium_sweep(&p, "beta_v", 0, 300, 31,
                                                 NULL, NULL, h, 2, &nh, &err),
                     SS_OK);
    assert_int_equal(nh, 1);
    int idx = ss_param_index("beta_v");
    double re, im;
    assert_int_equal(ss_smooth_leading_eigenvalue(&p, idx, h[0].param, &re,
                                                  &im, &err), SS_OK);
    assert_true(fabs(re) <= 1e-12 && im > 0);
    assert_true(h[0].growth_slope < 0); /* unstable below, stable above */
    assert_true(fabs(h[0].param - AUTO_HOPF_BETA_V)
                <= 1e-4 * AUTO_HOPF_BETA_V);
    /* the small cycle born there: subcritical, on the stable side */
    double mu;
    ss_smooth_orbit o;
    assert_int_equal(ss_smooth_hopf_cycle(&p, idx, NULL, &h[0], 1e-2, &mu,
                                          &o, &err), SS_OK);
    assert_true(mu > h[0].param && mu - h[0].param < 1e-3);
    assert_true(fabs(o.period - h[0].period) <= 1e-5 * h[0].period);
    assert_false(o.stable);
    assert_string_equal(o.ret.sequence, "slip+");
}

typedef struct fold_find {
    double param, period;
    int n;
} fold_find;

static int find_fold(const ss_cont_point *pt, void *ctx)
{
    fold_find *f = ctx;
    if (pt->label && strcmp(pt->label, "fold") == 0 && f->n++ == 0) {
        f->param = pt->param;
        f->period = pt->period;
    }
    return 0;
}

static void cycle_fold_against_auto(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(100);
    ss_smooth_orbit o;
    attractor(&p, &o);
    ss_cycle_map map;
    ss_smooth_cycle_ctx ctx;
    ss_error err;
    assert_int_equal(ss_smooth_cycle_map_init(&map, &ctx, &p, "beta_v", NULL,
                                              &err), SS_OK);
    fold_find f = {0, 0, 0};
    ss_cont_opts co = {.from = 100, .to = 300, .max_points = 60,
                       .on_point = find_fold, .cb_ctx = &f};
    ss_cont_result res;
    int st = ss_continue_cycles(&map, o.x, 100, &co, &res, &err);
    ss_cont_result_free(&res);
    assert_true(st >= 0);
    assert_int_equal(f.n, 1);
    print_message("    fold at beta_v = %.12g (AUTO %.12g: %.2g relative), "
                  "period %.12g (AUTO %.12g: %.2g)\n", f.param,
                  AUTO_FOLD_BETA_V, f.param / AUTO_FOLD_BETA_V - 1, f.period,
                  AUTO_FOLD_PERIOD, f.period / AUTO_FOLD_PERIOD - 1);
    /* (the bounds of tests/auto.sh: AUTO's EPSL = 1e-9 for beta_v, which
     * is stationary at the fold, and EPSS = 1e-6 in arclength for the
     * period; ours is a Brent root in arclength to 1e-10 of the step) */
    assert_true(fabs(f.param - AUTO_FOLD_BETA_V) <= 2e-9 * AUTO_FOLD_BETA_V);
    assert_true(fabs(f.period - AUTO_FOLD_PERIOD) <= 1e-7 * AUTO_FOLD_PERIOD);
}

/* The smooth model's branch in Omega_0 at W = 23 kN (the report's smooth
 * map, row 8): from the stable slip-stick cycle at Omega_0 = 2 over the
 * fold near 32.8 (where it meets the unstable cycle) back to the
 * subcritical Hopf point the unstable cycle is born at.  There it had
 * passed onto "cycles" of theta_dot 1e-10 above Omega_0, the steady
 * rotation itself, and crept on them to max_points; it now ends at the
 * Hopf point, labelled hopf, where the equilibrium's eigenvalues put it
 * (ss_smooth_hopf_locate), with the critical pair's period. */
static void branch_ends_at_its_hopf_point(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(0);
    p.W = 23000;
    p.Omega_0 = 2;
    ss_smooth_orbit o;
    attractor(&p, &o);
    ss_cycle_map map;
    ss_smooth_cycle_ctx ctx;
    ss_error err;
    assert_int_equal(ss_smooth_cycle_map_init(&map, &ctx, &p, "Omega_0",
                                              NULL, &err), SS_OK);
    ss_cont_opts co = {.from = 2, .to = 40, .max_points = 600};
    ss_cont_result res;
    int st = ss_continue_cycles(&map, o.x, 2, &co, &res, &err);
    print_message("    %zu points: %s\n", res.npoints, err.message);
    assert_int_equal(st, SS_NEVER);
    const ss_cont_point *end = &res.points[res.npoints - 1];
    assert_string_equal(end->label, "hopf");
    ss_smooth_hopf h;
    assert_int_equal(ss_smooth_hopf_locate(&p, ss_param_index("Omega_0"), 10,
                                           12, 0, &h, &err), SS_OK);
    print_message("    end at Omega_0 = %.12g, period %.10g s; the "
                  "equilibrium's Hopf point %.12g, 2 pi / omega %.10g s\n",
                  end->param, end->period, h.param, h.period);
    assert_true(fabs(end->param - h.param) < 1e-8 * h.param);
    assert_true(fabs(end->period - h.period) < 1e-6 * h.period);
    ss_cont_result_free(&res);
}

static void failures(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(300); /* no cycle: the steady rotation attracts (a focus:
                      * the damped spiral still returns, once a period) */
    ss_smooth_steady s;
    ss_error err;
    assert_int_equal(ss_smooth_steady_state(&p, &s, &err), SS_OK);
    double x[3] = {s.d[0] + 1e-3, 0, s.d[1]}, Px[3];
    ss_smooth_cycle_opts o;
    ss_smooth_cycle_opts_default(&o);
    o.max_period = 1; /* shorter than the period, 9.4 s */
    assert_int_equal(ss_smooth_return_map(&p, &o, x, Px, NULL, NULL, &err),
                     SS_NEVER);
    double bad[3] = {NAN, 0, 0};
    assert_int_equal(ss_smooth_return_map(&p, NULL, bad, Px, NULL, NULL,
                                          &err), SS_EINVAL);
    assert_int_equal(ss_smooth_hopf_locate(&p, ss_param_index("beta_v"), 100,
                                           200, 0, NULL, &err), SS_EINVAL);
    ss_smooth_hopf h;
    assert_int_equal(ss_smooth_hopf_locate(&p, ss_param_index("beta_v"), 100,
                                           200, 0, &h, &err), SS_NEVER);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(dp_against_differences),
        cmocka_unit_test(period_against_simulation),
        cmocka_unit_test(stable_multipliers),
        cmocka_unit_test(hopf_point),
        cmocka_unit_test(cycle_fold_against_auto),
        cmocka_unit_test(branch_ends_at_its_hopf_point),
        cmocka_unit_test(failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
