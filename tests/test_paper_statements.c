/* test_paper_statements.c: the paper's statements about figures 2-5, checked
 * on the data the figures are drawn from (the closed-form piecewise
 * solution from rest, library defaults), not on the pictures:
 *   figs 2-3 (Table 2): the bit is stuck until t ~ 5 s, then both speeds
 *   converge to Omega_0 with no further stick;
 *   figs 4-5 (kappa_p = 50, kappa_i = 750): the BHA repeatedly slips and
 *   sticks. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "support/fixtures.h"

typedef struct tally {
    int sticks, releases;
    double first_release, last_stick;
} tally;

static int count(const ss_piecewise *pw, const ss_event *ev, double t,
                 void *ctx)
{
    (void)pw, (void)t;
    tally *c = ctx;
    if (!ev)
        return 0;
    if (ev->to == SS_STICK)
        c->sticks++, c->last_stick = ev->t;
    if (ev->from == SS_STICK && c->releases++ == 0)
        c->first_release = ev->t;
    return 0;
}

static void figures_2_3(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    double x0[4] = {0, 0, 0, 0}, x[4];
    ss_piecewise_reset(pw, 0, x0, NULL);
    assert_int_equal(ss_piecewise_phase(pw), SS_STICK); /* starts stuck */
    tally c = {0, 0, -1, -1};
    assert_int_equal(ss_piecewise_run(pw, 60, count, &c, NULL), SS_OK);
    assert_int_equal(c.releases, 1);
    assert_int_equal(c.sticks, 0);
    assert_true(fabs(c.first_release - 5) < 0.5); /* "after t ~ 5 s" */
    ss_event ev;
    assert_int_equal(ss_piecewise_find_event(pw, INFINITY, &ev, NULL),
                     SS_NEVER); /* no stick ever again */
    assert_int_equal(ss_piecewise_state(pw, 60, x), SS_OK);
    assert_true(fabs(x[1] - p.Omega_0) < 0.01 * p.Omega_0);
    assert_true(fabs(x[3] - p.Omega_0) < 0.01 * p.Omega_0);
    ss_piecewise_free(pw);
}

static void figures_4_5(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    double x0[4] = {0, 0, 0, 0};
    ss_piecewise_reset(pw, 0, x0, NULL);
    tally c = {0, 0, -1, -1};
    assert_int_equal(ss_piecewise_run(pw, 60, count, &c, NULL), SS_OK);
    assert_true(c.sticks >= 5);          /* repeatedly */
    assert_true(c.last_stick > 50);      /* still at the end of the plot */
    ss_orbit o; /* and it settles on a stable slip-stick cycle */
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 5, 1, 1e3, &o, NULL),
                     SS_OK);
    assert_true(o.stable && o.stick_duration > 0);
    ss_piecewise_free(pw);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(figures_2_3),
        cmocka_unit_test(figures_4_5),
    };
    return cmocka_run_group_tests_name("paper statements, figures 2-5", tests,
                                       NULL, NULL);
}
