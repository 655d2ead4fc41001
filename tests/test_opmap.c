/* test_opmap.c: classification of the attractor at a parameter point
 * (stickslip/opmap.h) against the orbit and continuation code, and the
 * edge of slip-stick existence from continuation against a brute-force
 * grid that follows the cycle from point to point. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "stickslip/opmap.h"
#include "support/cycle_sets.h"
#include "support/cycle_walk.h"

static const double rest[4] = {0, 0, 0, 0};

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(ss_opmap_class_name(SS_OPMAP_STEADY), "steady");
    assert_string_equal(ss_opmap_class_name(SS_OPMAP_SLIPSTICK),
                        "slip-stick");
    assert_string_equal(ss_opmap_class_name(SS_OPMAP_BACKSPIN), "backspin");
    assert_string_equal(ss_opmap_class_name(SS_OPMAP_OTHER), "other");
}

/* From rest at beta_v = 0: the cycle that ss_orbit_from_attractor finds. */
static void test_piecewise_cycle(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0);
    ss_opmap_point pt;
    assert_int_equal(ss_opmap_classify_piecewise(&p, NULL, rest, &pt, NULL),
                     SS_OK);
    assert_true(pt.cls == SS_OPMAP_SLIPSTICK || pt.cls == SS_OPMAP_BACKSPIN);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    ss_orbit o;
    assert_int_equal(ss_orbit_from_attractor(pw, rest, 10, 1, 1e3, &o, NULL),
                     SS_OK);
    ss_piecewise_free(pw);
    assert_true(fabs(pt.period - o.period) < 1e-9 * o.period);
    assert_true(fabs(pt.stick_duration - o.stick_duration) < 1e-9);
    assert_true(fabs(pt.max_theta_dot - o.max_theta_dot) < 1e-8);
    assert_true(pt.stick_duration > 0 && pt.stick_duration < pt.period);
    assert_true(pt.max_theta_dot > p.Omega_0);
}

/* beta_v = 100: steady from rest, but the cycle (from beta_v = 50's)
 * coexists (the chapter "Cycles"); beta_v = 200: steady from both. */
static void test_piecewise_coexistence(void **state)
{
    (void)state;
    ss_params p50 = fixture_slip_stick(50), p100 = fixture_slip_stick(100);
    ss_params p200 = fixture_slip_stick(200);
    ss_opmap_point a, b, c;
    assert_int_equal(ss_opmap_classify_piecewise(&p50, NULL, rest, &a, NULL),
                     SS_OK);
    assert_int_equal(a.cls, SS_OPMAP_SLIPSTICK);
    assert_int_equal(ss_opmap_classify_piecewise(&p100, NULL, rest, &b, NULL),
                     SS_OK);
    assert_int_equal(b.cls, SS_OPMAP_STEADY);
    assert_true(b.stick_duration == 0 && b.max_theta_dot == p100.Omega_0);
    /* follow the cycle 50 -> 75 -> 100 */
    ss_params p75 = fixture_slip_stick(75);
    assert_int_equal(ss_opmap_classify_piecewise(&p75, NULL, a.start, &c,
                                                 NULL), SS_OK);
    assert_int_equal(c.cls, SS_OPMAP_SLIPSTICK);
    assert_int_equal(ss_opmap_classify_piecewise(&p100, NULL, c.start, &b,
                                                 NULL), SS_OK);
    assert_int_equal(b.cls, SS_OPMAP_SLIPSTICK);
    assert_int_equal(ss_opmap_classify_piecewise(&p200, NULL, b.start, &c,
                                                 NULL), SS_OK);
    assert_int_equal(c.cls, SS_OPMAP_STEADY);
}

/* A horizon too short to settle is "other", said so with a status. */
static void test_piecewise_other(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0);
    ss_opmap_opts o;
    ss_opmap_opts_default(&o);
    o.t_end = 3;    /* the bit is still stuck at t = 3 s */
    ss_opmap_point pt;
    assert_int_equal(ss_opmap_classify_piecewise(&p, &o, rest, &pt, NULL),
                     SS_OK);
    assert_int_equal(pt.cls, SS_OPMAP_OTHER);
    assert_true(pt.status != SS_OK);
    assert_true(isnan(pt.period));
}

/* Smooth model: slip-stick from rest at beta_v = 0 with a period close to
 * the smooth limit cycle's; steady at beta_v = 300 (above the fold). */
static void test_smooth(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0);
    ss_opmap_point pt;
    assert_int_equal(ss_opmap_classify_smooth(&p, NULL, rest, &pt, NULL),
                     SS_OK);
    assert_int_equal(pt.cls, SS_OPMAP_SLIPSTICK);
    ss_smooth_orbit so;
    assert_int_equal(ss_smooth_orbit_from_attractor(&p, NULL, rest, 0, &so,
                                                    NULL), SS_OK);
    assert_true(fabs(pt.period - so.period) < 1e-3 * so.period);
    fprintf(stderr, "smooth: period %.9g / %.9g, max %.9g / %.9g\n",
            pt.period, so.period, pt.max_theta_dot, so.max_theta_dot);
    /* the run's maximum is taken at step ends: below, and close */
    assert_true(pt.max_theta_dot <= so.max_theta_dot * (1 + 1e-9));
    assert_true(pt.max_theta_dot > 0.97 * so.max_theta_dot);
    ss_params q = fixture_slip_stick(300);
    assert_int_equal(ss_opmap_classify_smooth(&q, NULL, rest, &pt, NULL),
                     SS_OK);
    assert_int_equal(pt.cls, SS_OPMAP_STEADY);
}

/* The edge of existence in beta_v from continuation against a grid of
 * spacing 5 that follows the cycle from point to point: the edge lies
 * between the last grid point with a cycle and the first without. */
static void test_edge_against_grid(void **state)
{
    (void)state;
    const double h = 5;
    ss_params p = fixture_slip_stick(0);
    ss_opmap_point pt;
    assert_int_equal(ss_opmap_classify_piecewise(&p, NULL, rest, &pt, NULL),
                     SS_OK);
    double edge;
    const char *label;
    assert_int_equal(ss_opmap_edge(&p, SS_MODEL_PIECEWISE, SS_RULE_PAPER, "beta_v", 0, 300,
                                   pt.start, &edge, &label, NULL), SS_OK);
    assert_string_equal(label, "grazing");
    double start[4];
    memcpy(start, pt.start, sizeof start);
    double last = cycle_walk(&p, SS_MODEL_PIECEWISE, "beta_v", h, 300, h, start);
    assert_true(last > 0);
    assert_true(edge >= last && edge < last + h);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_piecewise_cycle),
        cmocka_unit_test(test_piecewise_coexistence),
        cmocka_unit_test(test_piecewise_other),
        cmocka_unit_test(test_smooth),
        cmocka_unit_test(test_edge_against_grid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
