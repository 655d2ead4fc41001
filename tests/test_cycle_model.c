/* test_cycle_model.c: the table of cycle models (stickslip/cycle_model.h):
 * the entries and their lookup, the shared multipliers against matrices
 * whose eigenvalues are known exactly, and each model's cycle against its
 * own section map evaluated afresh (a fixed point, the same multipliers),
 * its section state to the absolute frame and back; the collocation's
 * start stopped by the flag and the progress call where asked. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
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

/* The collocation's start (ss_cycle_collocation's from_attractor) heard
 * through ss_cycle_model_opts' stop flag and progress call.  A recording
 * call logs each call's (t, t_max); it may set the flag at call flag_at
 * (returning 0) or return non-zero at call stop_at.  The calls come every
 * so many steps and samples, not by the clock, so their indices repeat
 * from run to run. */
typedef struct watch_log {
    long n, cap, flag_at, stop_at;
    double *t, *t_max;
    volatile sig_atomic_t *flag;
} watch_log;

static int log_progress(double t, double t_max, unsigned long steps,
                        void *ctx)
{
    (void)steps;
    watch_log *w = ctx;
    if (w->n < w->cap)
        w->t[w->n] = t, w->t_max[w->n] = t_max;
    long i = w->n++;
    if (i == w->flag_at)
        *w->flag = 1;
    return i == w->stop_at;
}

/* from_attractor at p under the log (cleared; flag_at, stop_at as
 * given), the flag first set to preset */
static int watched_run(const ss_params *p, watch_log *w, long flag_at,
                       long stop_at, int preset, ss_cycle *c, ss_error *err)
{
    static volatile sig_atomic_t flag;
    flag = (sig_atomic_t)preset;
    w->n = 0, w->flag_at = flag_at, w->stop_at = stop_at, w->flag = &flag;
    ss_cycle_model_opts o;
    ss_cycle_model_opts_default(&o);
    o.stop = &flag;
    o.on_progress = log_progress;
    o.progress_ctx = w;
    double x0[4] = {0, 0, 0, 0};
    memset(err, 0, sizeof *err);
    return ss_cycle_collocation->from_attractor(p, &o, x0, c, err);
}

static void expect_stop(int st, const ss_error *err, const char *where)
{
    print_message("    stopped: %s\n", err->message);
    assert_int_equal(st, SS_EINTERRUPT);
    assert_int_equal(err->status, SS_EINTERRUPT);
    assert_non_null(strstr(err->message, where));
}

/* The watched run's cycle is the unwatched one's, to the bit; where the
 * log says each stretch begins (the stiff attractor search's calls have
 * its horizon, 1e9 s, as t_max; the flows over the period start at
 * t = 0), a stop there is named as that stretch's. */
static void check_watch(const ss_params *p, int stiff)
{
    watch_log w = {0, 1 << 20, -1, -1, NULL, NULL, NULL};
    w.t = malloc((size_t)w.cap * sizeof *w.t);
    w.t_max = malloc((size_t)w.cap * sizeof *w.t_max);
    assert_non_null(w.t);
    assert_non_null(w.t_max);
    ss_cycle c0, c;
    ss_error err;
    ss_cycle_model_opts o;
    ss_cycle_model_opts_default(&o);
    double x0[4] = {0, 0, 0, 0};
    assert_int_equal(ss_cycle_collocation->from_attractor(p, &o, x0, &c0,
                                                          &err), SS_OK);
    assert_int_equal(watched_run(p, &w, -1, -1, 0, &c, &err), SS_OK);
    assert_memory_equal(&c, &c0, sizeof c);
    long calls = w.n;
    assert_true(calls > 0 && calls <= w.cap);
    /* the flows from t = 0 over the period (each first call of a run of
     * calls at t = 0, the first two samples of a sampling being at 0):
     * the four samplings, and in the stiff start before them the half
     * period and the mesh's integration (their calls at 0 adjacent) */
    long first_search = -1, from0[8];
    int n0 = 0;
    for (long i = 0; i < calls; i++) {
        if (w.t_max[i] == 1e9 && first_search < 0)
            first_search = i;
        if (w.t_max[i] != 1e9 && w.t[i] == 0 && (i == 0 || w.t[i - 1] != 0)
            && n0 < 8)
            from0[n0++] = i;
    }
    print_message("    %s: %ld progress calls, the search's first %ld, %d "
                  "flows from t = 0 (the last from %ld)\n",
                  stiff ? "stiff" : "rk8pd", calls, first_search, n0,
                  n0 ? from0[n0 - 1] : -1);
    assert_true(stiff ? first_search >= 0 : first_search < 0);
    assert_int_equal(n0, stiff ? 5 : 4);
    const long *sampling = from0 + n0 - 4;
    /* the flag set before the start: the first flow stops at once */
    expect_stop(watched_run(p, &w, -1, -1, 1, &c, &err), &err,
                stiff ? "stiff attractor search" : "the transient (rk8pd)");
    assert_int_equal(w.n, 0);
    if (stiff) {
        expect_stop(watched_run(p, &w, -1, first_search, 0, &c, &err), &err,
                    "stiff attractor search (stepper auto)");
        /* the half period's one call, the mesh's first at t = 0, then
         * its steps */
        expect_stop(watched_run(p, &w, -1, from0[0], 0, &c, &err), &err,
                    "stiff period's first half (bsimp)");
        expect_stop(watched_run(p, &w, -1, from0[0] + 2, 0, &c, &err), &err,
                    "period's mesh (bsimp) interrupted at t = ");
        assert_int_equal(w.n, from0[0] + 3);
    }
    expect_stop(watched_run(p, &w, -1, sampling[1], 0, &c, &err), &err,
                "period's integration");
    assert_int_equal(w.n, sampling[1] + 1);
    /* the flag raised at the last call of the first sampling: heard
     * between the rounds; at the very last call: before Newton (the same
     * code after either flow: once, for valgrind's time) */
    if (!stiff) {
        expect_stop(watched_run(p, &w, sampling[1] - 1, -1, 0, &c, &err),
                    &err, "after 1 of the period's 4 samplings");
        assert_int_equal(w.n, sampling[1]);
        expect_stop(watched_run(p, &w, calls - 1, -1, 0, &c, &err), &err,
                    "before Newton's pass 1 of 3");
        assert_int_equal(w.n, calls);
    }
    free(w.t);
    free(w.t_max);
}

/* kappa_p = 50, kappa_i = 750: rk8pd's start (0.02 s); with W = 1e7 the
 * stiff one, the auto stepper's attractor and bsimp's period (0.2 s) */
static void collocation_start_stops_when_asked(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    check_watch(&p, 0);
    p.W = 1e7;
    check_watch(&p, 1);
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
        cmocka_unit_test(collocation_start_stops_when_asked),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
