/* test_compare.c: ss_compare, the piecewise model (5) against the smooth
 * model (6) (compare.h), and the paper's statements of secs. 4.2 and 5.
 *
 * Independent computations:
 *   - the piecewise run sampled directly (ss_piecewise_run, its closed form
 *     on the grid k dt) and the smooth run sampled directly (ss_smooth_run
 *     with its own callback): the maxima of |delta theta_dot| and
 *     |delta alpha_dot| must be those ss_compare reports, to rounding;
 *   - the piecewise stick intervals from the phases of that direct run;
 *   - the smooth quasi-stick intervals from the phases of the direct run's
 *     samples (no events): every interval ss_compare reports must contain
 *     the samples classified SS_STICK and only those, to the grid spacing;
 *   - the callback's grid against the direct runs' samples (the smooth
 *     samples to 1e-9 only: with event location on, a sample is
 *     re-integrated from the nearest earlier trial state, which changes
 *     its rounding).
 * The paper's statements, on the data of the report's chapters (figures
 * 9-15, kappa_p = 50, kappa_i = 750 for 11-15, zero initial state, the
 * library's default J_T, 60 s):
 *   figs. 9-10  (Table 2): both models stick once (the start) and end in
 *               slip near Omega_0;
 *   figs. 11-12 (beta_v = 0): both slip-stick;
 *   fig. 13 (beta_v = 50): both slip-stick, with sticks shorter than at
 *               beta_v = 0, but only slightly (by less than 30 %);
 *   fig. 14 (beta_v = 150): the piecewise model has no stick after the
 *               first while the smooth one still slip-sticks;
 *   fig. 15 (beta_v = 250): neither sticks after the first.
 * Failures: invalid input returns SS_EINVAL with an empty result; a
 * callback's non-zero return stops the comparison with that value.
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "stickslip/compare.h"
#include "support/fixtures.h"

#define T_END 60.0
#define DT 0.01
#define NMAX 8192

static const double ZERO[4] = {0, 0, 0, 0};

/* ---- Direct runs ------------------------------------------------------- */

typedef struct direct {
    size_t n;
    double t[NMAX], x[NMAX][4];
    int phase[NMAX];
    int nstick;
    double st0[256], st1[256];
    long k;
    double t_end;
} direct;

static int pw_phase(const ss_piecewise *pw, const ss_event *ev, double t_stop,
                    void *ctx)
{
    direct *d = ctx;
    ss_phase_kind kind = ss_piecewise_phase(pw);
    if (kind == SS_STICK && d->nstick < 256) {
        d->st0[d->nstick] = ss_piecewise_phase_start(pw);
        d->st1[d->nstick++] = t_stop;
    }
    for (;; d->k++) {
        double t = (double)d->k * DT;
        if (fabs(t - d->t_end) <= 1e-9 * DT)
            t = d->t_end;
        if (ev ? t > t_stop : t > d->t_end)
            break;
        if (d->n >= NMAX)
            return -100;
        d->t[d->n] = t;
        if (ss_piecewise_state(pw, t, d->x[d->n]) != SS_OK)
            return -101;
        d->phase[d->n++] = kind;
    }
    return 0;
}

static void run_piecewise(const ss_params *p, direct *d)
{
    ss_error err;
    memset(d, 0, sizeof *d);
    d->t_end = T_END;
    ss_piecewise *pw = ss_piecewise_alloc(p, SS_RULE_PAPER, &err);
    assert_non_null(pw);
    assert_int_equal(ss_piecewise_reset(pw, 0.0, ZERO, &err), SS_OK);
    assert_int_equal(ss_piecewise_run(pw, T_END, pw_phase, d, &err), SS_OK);
    ss_piecewise_free(pw);
}

static int sm_sample(double t, const double x[4], ss_phase_kind phase,
                     void *ctx)
{
    direct *d = ctx;
    if (d->n >= NMAX)
        return -100;
    d->t[d->n] = t;
    memcpy(d->x[d->n], x, sizeof d->x[0]);
    d->phase[d->n++] = phase;
    return 0;
}

static void run_smooth(const ss_params *p, direct *d)
{
    ss_error err;
    memset(d, 0, sizeof *d);
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    o.dt_out = DT;
    o.on_sample = sm_sample;
    o.ctx = d;
    assert_int_equal(ss_smooth_run(p, 0.0, ZERO, T_END, &o, NULL, &err),
                     SS_OK);
}

static void compare(const ss_params *p, ss_compare_result *r)
{
    ss_compare_options o;
    ss_error err;
    ss_compare_options_default(&o);
    o.dt_out = DT;
    int st = ss_compare(p, ZERO, T_END, &o, r, &err);
    if (st != SS_OK)
        fail_msg("ss_compare: %s", err.message);
}

/* ---- The comparison against direct runs -------------------------------- */

static void check_against_direct(const ss_params *p)
{
    direct *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    run_piecewise(p, a);
    run_smooth(p, b);
    assert_int_equal(a->n, b->n);
    double mtd = 0, mad = 0;
    for (size_t i = 0; i < a->n; i++) {
        assert_true(fabs(a->t[i] - b->t[i]) <= 1e-12 * (1 + b->t[i]));
        mtd = fmax(mtd, fabs(a->x[i][3] - b->x[i][3]));
        mad = fmax(mad, fabs(a->x[i][1] - b->x[i][1]));
    }
    ss_compare_result r;
    compare(p, &r);
    assert_int_equal(r.nsamples, a->n);
    assert_true(fabs(r.max_delta_theta_dot - mtd) <= 1e-9 * (1 + mtd));
    assert_true(fabs(r.max_delta_alpha_dot - mad) <= 1e-9 * (1 + mad));

    /* piecewise sticks: the direct run's stick phases */
    assert_int_equal(r.piecewise.nsticks, a->nstick);
    double total = 0;
    for (int i = 0; i < a->nstick; i++) {
        assert_true(fabs(r.piecewise.sticks[i].t0 - a->st0[i]) <= 1e-12);
        assert_true(fabs(r.piecewise.sticks[i].t1 - a->st1[i]) <= 1e-12);
        total += a->st1[i] - a->st0[i];
    }
    assert_true(fabs(r.piecewise.stick_total - total) <= 1e-9);
    assert_int_equal(r.piecewise.final_phase, a->phase[a->n - 1]);

    /* smooth quasi-sticks: a sample is classified SS_STICK iff it lies in
     * a reported interval (samples within 1e-9 s of an end excepted) */
    for (size_t i = 0; i < b->n; i++) {
        int in = 0, edge = 0;
        for (size_t j = 0; j < r.smooth.nsticks; j++) {
            const ss_stick_interval *s = &r.smooth.sticks[j];
            if (b->t[i] >= s->t0 && b->t[i] <= s->t1)
                in = 1;
            if (fabs(b->t[i] - s->t0) < 1e-9 || fabs(b->t[i] - s->t1) < 1e-9)
                edge = 1;
        }
        if (!edge && in != (b->phase[i] == SS_STICK))
            fail_msg("smooth sample t = %g (phase %d) %s a reported "
                     "quasi-stick", b->t[i], b->phase[i],
                     in ? "inside" : "outside");
    }
    total = 0;
    for (size_t j = 0; j < r.smooth.nsticks; j++)
        total += r.smooth.sticks[j].t1 - r.smooth.sticks[j].t0;
    assert_true(fabs(r.smooth.stick_total - total) <= 1e-9);
    assert_int_equal(r.smooth.final_phase, b->phase[b->n - 1]);
    ss_compare_result_free(&r);
    free(a);
    free(b);
}

static void direct_table2(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    check_against_direct(&p);
}

static void direct_relaxation(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(0);
    check_against_direct(&p);
}

static void direct_damped(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(150);
    check_against_direct(&p);
}

/* ---- The callback's grid ----------------------------------------------- */

typedef struct grid {
    direct *pw, *sm;
    size_t n;
    double t_last;
    int bad;
    int stop_at;        /* > 0: return 7 at that sample */
} grid;

static int on_grid(double t, const double xp[4], ss_phase_kind pp,
                   const double xs[4], ss_phase_kind ps, void *ctx)
{
    grid *g = ctx;
    (void)pp;
    if (g->stop_at > 0 && (int)g->n == g->stop_at)
        return 7;
    if (g->pw) {
        size_t i = g->n;
        if (i >= g->pw->n || !(t > g->t_last || i == 0) ||
            fabs(t - g->sm->t[i]) > 1e-12 * (1 + t) ||
            (int)ps != g->sm->phase[i])
            g->bad = 1;
        for (int j = 0; j < 4 && !g->bad; j++)
            if (fabs(xp[j] - g->pw->x[i][j]) > 1e-9 * (1 + fabs(xp[j])) ||
                fabs(xs[j] - g->sm->x[i][j]) > 1e-9 * (1 + fabs(xs[j])))
                g->bad = 1;
    }
    g->t_last = t;
    g->n++;
    return 0;
}

static void callback_grid(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(50);
    direct *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    run_piecewise(&p, a);
    run_smooth(&p, b);
    grid g = {a, b, 0, 0, 0, 0};
    ss_compare_options o;
    ss_compare_options_default(&o);
    o.on_sample = on_grid;
    o.ctx = &g;
    ss_compare_result r;
    ss_error err;
    assert_int_equal(ss_compare(&p, ZERO, T_END, &o, &r, &err), SS_OK);
    assert_int_equal(g.bad, 0);
    assert_int_equal(g.n, b->n);
    assert_int_equal(r.nsamples, b->n);
    assert_true(g.t_last == T_END);
    ss_compare_result_free(&r);
    free(a);
    free(b);
}

static void callback_stops(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    grid g = {NULL, NULL, 0, 0, 0, 100};
    ss_compare_options o;
    ss_compare_options_default(&o);
    o.on_sample = on_grid;
    o.ctx = &g;
    ss_compare_result r;
    ss_error err;
    assert_int_equal(ss_compare(&p, ZERO, 10.0, &o, &r, &err), 7);
    assert_int_equal(g.n, 100);
    assert_null(r.piecewise.sticks);
    assert_null(r.smooth.sticks);
}

/* ---- Invalid input ------------------------------------------------------ */

static void invalid_input(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    ss_compare_result r;
    ss_error err;
    ss_compare_options o;
    ss_compare_options_default(&o);
    assert_int_equal(ss_compare(&p, ZERO, 0.0, &o, &r, &err), SS_EINVAL);
    assert_non_null(strstr(err.message, "t_end"));
    assert_int_equal(ss_compare(&p, ZERO, NAN, &o, &r, &err), SS_EINVAL);
    o.dt_out = 0;
    assert_int_equal(ss_compare(&p, ZERO, 1.0, &o, &r, &err), SS_EINVAL);
    assert_non_null(strstr(err.message, "dt_out"));
    ss_compare_options_default(&o);
    double bad[4] = {0, NAN, 0, 0};
    assert_int_equal(ss_compare(&p, bad, 1.0, &o, &r, &err), SS_EINVAL);
    p.S_f = p.C_f / 2;
    assert_int_equal(ss_compare(&p, ZERO, 1.0, &o, &r, &err), SS_EINVAL);
    assert_non_null(strstr(err.message, "S_f"));
    assert_int_equal(r.nsamples, 0);
    assert_null(r.piecewise.sticks);
    ss_params_default(&p);
    o.smooth.stepper = "nosuch";
    assert_true(ss_compare(&p, ZERO, 1.0, &o, &r, &err) < 0);
    assert_non_null(strstr(err.message, "smooth"));
    ss_compare_result_free(NULL);
    ss_compare_result_free(&r);
}

/* ---- The paper's statements --------------------------------------------- */

/* Mean duration of the complete sticks after the first (the initial one
 * winds the string up from rest and is not part of the oscillation). */
static double mean_later_stick(const ss_compare_track *tr)
{
    double s = 0;
    int n = 0;
    for (size_t i = 1; i < tr->nsticks; i++)
        if (!tr->sticks[i].open) {
            s += tr->sticks[i].t1 - tr->sticks[i].t0;
            n++;
        }
    return n ? s / n : NAN;
}

static int slip_sticks(const ss_compare_track *tr)
{
    return tr->nsticks >= 3;    /* the start and at least two more */
}

static int damped(const ss_compare_track *tr, const ss_params *p)
{
    return tr->nsticks == 1 && tr->sticks[0].t0 == 0 &&
           !tr->sticks[0].open && tr->final_phase == SS_SLIP_POS &&
           fabs(tr->x_end[3] - p->Omega_0) < 0.05 * p->Omega_0;
}

static void paper_figures_9_10(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    ss_compare_result r;
    compare(&p, &r);
    assert_true(damped(&r.piecewise, &p));
    assert_true(damped(&r.smooth, &p));
    ss_compare_result_free(&r);
}

static void paper_figures_11_15(void **state)
{
    (void)state;
    ss_params p;
    ss_compare_result r0, r50, r150, r250;
    p = fixture_slip_stick(0);
    compare(&p, &r0);
    p = fixture_slip_stick(50);
    compare(&p, &r50);
    p = fixture_slip_stick(150);
    compare(&p, &r150);
    p = fixture_slip_stick(250);
    compare(&p, &r250);
    /* 11-12 */
    assert_true(slip_sticks(&r0.piecewise));
    assert_true(slip_sticks(&r0.smooth));
    /* 13: both slip-stick, sticks slightly shorter than at beta_v = 0 */
    assert_true(slip_sticks(&r50.piecewise));
    assert_true(slip_sticks(&r50.smooth));
    const ss_compare_track *t0[2] = {&r0.piecewise, &r0.smooth};
    const ss_compare_track *t50[2] = {&r50.piecewise, &r50.smooth};
    for (int m = 0; m < 2; m++) {
        double ratio = mean_later_stick(t50[m]) / mean_later_stick(t0[m]);
        if (!(ratio < 1 && ratio > 0.7))
            fail_msg("model %d: stick ratio beta_v 50/0 = %g", m, ratio);
    }
    /* 14: piecewise damped, smooth still slip-sticks */
    p = fixture_slip_stick(150);
    assert_true(damped(&r150.piecewise, &p));
    assert_true(slip_sticks(&r150.smooth));
    /* ... with shorter sticks than at beta_v = 50 (sec. 5) */
    assert_true(mean_later_stick(&r150.smooth) <
                mean_later_stick(&r50.smooth));
    /* 15: both damped */
    p = fixture_slip_stick(250);
    assert_true(damped(&r250.piecewise, &p));
    assert_true(damped(&r250.smooth, &p));
    ss_compare_result_free(&r0);
    ss_compare_result_free(&r50);
    ss_compare_result_free(&r150);
    ss_compare_result_free(&r250);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(direct_table2),
        cmocka_unit_test(direct_relaxation),
        cmocka_unit_test(direct_damped),
        cmocka_unit_test(callback_grid),
        cmocka_unit_test(callback_stops),
        cmocka_unit_test(invalid_input),
        cmocka_unit_test(paper_figures_9_10),
        cmocka_unit_test(paper_figures_11_15),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
