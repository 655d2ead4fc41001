/* test_cycle_model.c: the table of cycle models (stickslip/cycle_model.h):
 * the entries and their lookup, the shared multipliers against matrices
 * whose eigenvalues are known exactly, and each model's cycle against its
 * own section map evaluated afresh (a fixed point, the same multipliers),
 * its section state to the absolute frame and back. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "support/fixtures.h"

static void table_and_lookup(void **state)
{
    (void)state;
    int n = 0;
    for (; ss_cycle_models[n]; n++) {
        const ss_cycle_model *m = ss_cycle_models[n];
        assert_non_null(m->name);
        assert_ptr_equal(ss_cycle_model_find(m->name), m);
        assert_true(m->n >= 1 && m->n <= SS_CONT_NMAX);
        assert_true(m->max_returns >= 1 && m->max_period > 0);
        /* a model continues by its map or by its own driver */
        assert_true(m->cont || (m->map_init && m->bound && m->set_bound));
        assert_non_null(m->from_attractor);
        assert_non_null(m->newton);
        assert_non_null(m->to_state);
        assert_non_null(m->from_state);
        assert_non_null(m->settled);
    }
    assert_int_equal(n, 3);
    assert_ptr_equal(ss_cycle_models[0], ss_cycle_piecewise);
    assert_ptr_equal(ss_cycle_models[1], ss_cycle_smooth);
    assert_ptr_equal(ss_cycle_models[2], ss_cycle_collocation);
    /* collocation continues by its own driver; the others by their map */
    assert_non_null(ss_cycle_collocation->cont);
    assert_null(ss_cycle_smooth->cont);
    assert_null(ss_cycle_piecewise->cont);
    assert_null(ss_cycle_model_find("collocation?"));
    assert_null(ss_cycle_model_find(NULL));
}

/* DP = diag(d) (+) the rotation-scaling block [a -b; b a]: eigenvalues d
 * and a +- i b exactly. */
static void known(double d, double a, double b, double DP[9])
{
    double M[9] = {d, 0, 0, 0, a, -b, 0, b, a};
    memcpy(DP, M, sizeof M);
}

static void multipliers_of_known_matrices(void **state)
{
    (void)state;
    double DP[9];
    ss_cycle c;
    /* the smooth model's way: by modulus, descending, none trivial */
    known(0.25, 0.6, 0.7, DP);
    assert_int_equal(ss_cycle_multipliers(DP, 3, 0, &c, NULL), SS_OK);
    double pair = hypot(0.6, 0.7);
    assert_int_equal(c.nmult, 3);
    assert_true(fabs(hypot(c.mult_re[0], c.mult_im[0]) - pair) < 1e-15);
    assert_true(fabs(hypot(c.mult_re[1], c.mult_im[1]) - pair) < 1e-15);
    assert_true(fabs(c.mult_re[2] - 0.25) < 1e-15 && c.mult_im[2] == 0);
    assert_true(fabs(c.mult_im[0] + c.mult_im[1]) < 1e-15);
    assert_true(fabs(fabs(c.mult_im[0]) - 0.7) < 1e-15);
    assert_false(c.trivial[0] || c.trivial[1] || c.trivial[2]);
    assert_true(fabs(c.max_abs_multiplier - pair) < 1e-15);
    assert_true(c.stable); /* |0.6 + 0.7 i| = 0.92 */
    /* the piecewise model's way: the smallest is the trivial 0, and it
     * counts neither in the largest modulus nor in the stability */
    known(0.0, 1.2, 0.1, DP);
    assert_int_equal(ss_cycle_multipliers(DP, 3, 1, &c, NULL), SS_OK);
    int ntriv = 0;
    for (int i = 0; i < 3; i++)
        if (c.trivial[i]) {
            ntriv++;
            assert_true(c.mult_re[i] == 0 && c.mult_im[i] == 0);
        }
    assert_int_equal(ntriv, 1);
    assert_true(fabs(c.max_abs_multiplier - hypot(1.2, 0.1)) < 1e-15);
    assert_false(c.stable);
    known(1e-3, 0.5, 0, DP); /* real: 1e-3 trivial, 0.5 twice */
    assert_int_equal(ss_cycle_multipliers(DP, 3, 1, &c, NULL), SS_OK);
    assert_true(c.stable);
    assert_true(fabs(c.max_abs_multiplier - 0.5) < 1e-15);
    assert_int_equal(ss_cycle_multipliers(DP, 5, 0, &c, NULL), SS_EINVAL);
}

/* Each model's attracting cycle for kappa_p = 50, kappa_i = 750 against
 * its section map in beta_v, evaluated once more at the cycle: P(x) = x
 * to the cycle's own tolerance, the same period, and the multipliers of
 * the map's fresh Jacobian the cycle's.  The section state, to the
 * absolute frame and back, is the cycle's. */
static void check_model(const ss_cycle_model *m, double tol)
{
    ss_params p;
    fixture_controller(&p);
    ss_cycle_model_opts o;
    ss_cycle_model_opts_default(&o);
    ss_cycle c;
    double x0[4] = {0, 0, 0, 0};
    ss_error err = {0, ""};
    assert_int_equal(m->from_attractor(&p, &o, x0, &c, &err), SS_OK);
    ss_cycle_ctx ctx;
    assert_int_equal(m->map_init(&ctx, &p, "beta_v", &o, &err), SS_OK);
    assert_ptr_equal(ctx.model, m);
    m->set_bound(&ctx, 10 * c.period);
    assert_true(m->bound(&ctx) == 10 * c.period);
    double Px[SS_CONT_NMAX], DP[SS_CONT_NMAX * SS_CONT_NMAX], r = 0;
    ss_cont_point info;
    assert_int_equal(ctx.map.eval(ctx.map.ctx, p.beta_v, c.x, Px, DP, &info,
                                  &err), SS_OK);
    for (int i = 0; i < m->n; i++)
        r = fmax(r, fabs(Px[i] - c.x[i]) / (1 + fabs(c.x[i])));
    print_message("    %s: period %.12g, |P(x) - x| %.2g, largest "
                  "multiplier %.6g\n", m->name, c.period, r,
                  c.max_abs_multiplier);
    assert_true(r <= tol);
    assert_true(fabs(info.period - c.period) <= tol * c.period);
    ss_cycle fresh;
    assert_int_equal(ss_cycle_multipliers(DP, m->n, m->exact, &fresh, NULL),
                     SS_OK);
    assert_true(fabs(fresh.max_abs_multiplier - c.max_abs_multiplier)
                <= 1e-6 * fmax(1.0, c.max_abs_multiplier));
    assert_int_equal(fresh.stable, c.stable);
    double xs[3], back[SS_CONT_NMAX];
    m->to_state(&p, c.x, xs);
    m->from_state(&p, xs, back);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(back[i] - c.x[i]) <= 1e-15 * (1 + fabs(c.x[i])));
    char text[SS_SEQ_TEXT_MAX];
    ss_phases_text(c.seq, c.nphases, text, sizeof text);
    assert_string_equal(text, info.sequence);
    ss_cycle_ctx_release(&ctx);
}

static void each_model_cycle_against_its_map(void **state)
{
    (void)state;
    check_model(ss_cycle_piecewise, 1e-11);
    check_model(ss_cycle_smooth, 1e-8);
}

/* The longest sequence fits whole. */
static void phases_text_holds_every_phase(void **state)
{
    (void)state;
    ss_phase_kind seq[SS_SEQ_MAX];
    for (int i = 0; i < SS_SEQ_MAX; i++)
        seq[i] = i % 2 ? SS_SLIP_NEG : SS_SLIP_POS;
    char text[SS_SEQ_TEXT_MAX];
    ss_phases_text(seq, SS_SEQ_MAX, text, sizeof text);
    assert_int_equal(strlen(text), 6 * SS_SEQ_MAX - 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table_and_lookup),
        cmocka_unit_test(multipliers_of_known_matrices),
        cmocka_unit_test(each_model_cycle_against_its_map),
        cmocka_unit_test(phases_text_holds_every_phase),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
