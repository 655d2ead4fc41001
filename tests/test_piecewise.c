/* test_piecewise.c: the closed-form piecewise solution against an
 * independent method: direct integration of the same discontinuous model by
 * GSL's rk8pd at 1e-12 with event bisection (tests/support/ref_*).  Same
 * event sequence, event times within 1e-8 relative, states within 1e-8
 * (relative to max(1, |x|)). */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "support/ref_discontinuous.h"
#include "support/rng.h"
#include "support/fixtures.h"
#include "support/cycle_sets.h"

#define MAXEV 1024

typedef struct run {
    ss_event ev[MAXEV];
    size_t n;
    double x_end[4];
    double max_jump;     /* largest discontinuity of the state at an event */
} run;

static int collect(const ss_piecewise *pw, const ss_event *ev, double t_stop,
                   void *ctx)
{
    run *r = ctx;
    double x[4];
    assert_int_equal(ss_piecewise_state(pw, t_stop, x), SS_OK);
    if (!ev) {
        memcpy(r->x_end, x, sizeof x);
        return 0;
    }
    /* continuity: the ending phase at t_stop equals the event state */
    for (int i = 0; i < 3; i++)
        r->max_jump = fmax(r->max_jump,
                           fabs(x[i] - ev->x[i]) / fmax(1, fabs(x[i])));
    /* theta_dot of the ending phase at the located root: zero up to the
     * rounding of the time itself, 2 ulp(t) |theta''| at a slip end
     * (|theta''| ~ 850 rad/s^2 with a stiff string, weak_controller_lag) */
    double th2 = 0;
    if (ev->from != SS_STICK) {
        const ss_params *p = ss_piecewise_params(pw);
        double sg = ev->from == SS_SLIP_POS ? 1 : -1;
        th2 = fabs(ev->u - sg * p->W * p->C_f) / p->J_B;
    }
    double slack = 2 * DBL_EPSILON * fabs(t_stop) * th2;
    r->max_jump = fmax(r->max_jump,
                       fmax(0, fabs(x[3]) - slack) / (1 + fabs(x[1])));
    if (r->n < MAXEV)
        r->ev[r->n++] = *ev;
    return 0;
}

static void closed_form(const ss_params *p, ss_rule rule, const double x0[4],
                        double t_end, run *r)
{
    ss_error e;
    memset(r, 0, sizeof *r);
    ss_piecewise *pw = ss_piecewise_alloc(p, rule, &e);
    assert_non_null(pw);
    assert_int_equal(ss_piecewise_reset(pw, 0, x0, &e), SS_OK);
    int st = ss_piecewise_run(pw, t_end, collect, r, &e);
    if (st != SS_OK)
        fail_msg("run: %s: %s", ss_status_name(st), e.message);
    /* the next phase starts where the last event left it */
    ss_piecewise_free(pw);
}

static void against_reference(const ss_params *p, ss_rule rule,
                              const double x0[4], double t_end,
                              size_t min_events)
{
    static run r;
    static ref_event re[MAXEV];
    size_t nref = 0;
    double xr[4];
    closed_form(p, rule, x0, t_end, &r);
    assert_int_equal(ref_simulate(p, rule == SS_RULE_STATIC, 0, x0, t_end,
                                  1e-12, re, MAXEV, &nref, xr), 0);
    if (nref != r.n)
        fail_msg("%zu events, reference %zu", r.n, nref);
    assert_true(r.n >= min_events);
    double worst_t = 0, worst_x = 0;
    for (size_t i = 0; i < r.n; i++) {
        if ((int)r.ev[i].from != re[i].from || (int)r.ev[i].to != re[i].to)
            fail_msg("event %zu: %s -> %s, reference %d -> %d", i,
                     ss_phase_name(r.ev[i].from), ss_phase_name(r.ev[i].to),
                     re[i].from, re[i].to);
        worst_t = fmax(worst_t, fabs(r.ev[i].t - re[i].t) / re[i].t);
        for (int j = 0; j < 4; j++)
            worst_x = fmax(worst_x, fabs(r.ev[i].x[j] - re[i].x[j])
                                        / fmax(1, fabs(re[i].x[j])));
    }
    for (int j = 0; j < 4; j++)
        worst_x = fmax(worst_x, fabs(r.x_end[j] - xr[j]) / fmax(1, fabs(xr[j])));
    print_message("    %zu events; max rel event-time error %.2e, state "
                  "%.2e, jump %.1e\n", r.n, worst_t, worst_x, r.max_jump);
    assert_true(worst_t <= 1e-8);
    assert_true(worst_x <= 1e-8);
    assert_true(r.max_jump <= 1e-12);
}

static const double rest[4] = {0, 0, 0, 0};

static void table2(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    against_reference(&p, SS_RULE_PAPER, rest, 40, 1);
}

static void slip_stick_gains(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    against_reference(&p, SS_RULE_PAPER, rest, 60, 8);
}

/* kappa_p = 50, kappa_i = 750, C_f = 0.02: backward slip (reversal) under
 * the paper's rule; the static rule sticks instead (ERRATA item 7). */
static void reversal_paper_and_static(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    p.C_f = 0.02;
    static run r;
    closed_form(&p, SS_RULE_PAPER, rest, 60, &r);
    int reversals = 0;
    for (size_t i = 0; i < r.n; i++)
        reversals += r.ev[i].from != SS_STICK && r.ev[i].to != SS_STICK;
    assert_true(reversals >= 2);
    against_reference(&p, SS_RULE_PAPER, rest, 60, 10);
    closed_form(&p, SS_RULE_STATIC, rest, 60, &r);
    for (size_t i = 0; i < r.n; i++)
        assert_true(r.ev[i].from == SS_STICK || r.ev[i].to == SS_STICK);
    against_reference(&p, SS_RULE_STATIC, rest, 60, 2);
}

static void nonzero_initial_state(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    double x0[4] = {1.5, 2, -0.5, 1};
    against_reference(&p, SS_RULE_PAPER, x0, 50, 8);
    double x1[4] = {0.3, -2, 0.1, -6}; /* starts in slip- */
    against_reference(&p, SS_RULE_PAPER, x1, 50, 8);
    double xq[4] = {1.5, 20, -0.5, 4}; /* fast start: straight to steady */
    against_reference(&p, SS_RULE_PAPER, xq, 50, 0);
    double x2[4] = {40, 5, 0, 0};      /* theta' = 0, |u| > W S_f: slips */
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    assert_int_equal(ss_piecewise_reset(pw, 0, x2, NULL), SS_OK);
    assert_int_equal(ss_piecewise_phase(pw), SS_SLIP_POS);
    ss_piecewise_free(pw);
    against_reference(&p, SS_RULE_PAPER, x2, 50, 6);
}

/* Both sides of the modal/expm switch and the double root itself. */
static void near_repeated_roots(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.J_T = 2000;
    const double kstar = 697.61430520235012; /* double root, test_eig.c */
    const double dk[3] = {0, 1e-5, 1e-4}; /* expm, expm, modal (eig.c) */
    for (int i = 0; i < 3; i++) {
        p.kappa_p = kstar + dk[i];
        ss_slip_modes m;
        assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
        assert_int_equal(m.modal, i == 2);
        against_reference(&p, SS_RULE_PAPER, rest, 40, 1);
    }
}

/* The slip phase sums a conjugate pair of modes once, as twice the real
 * part of one member, and a real root once with weight 1: mixed real and
 * complex roots, and all four real, against the reference. */
static void real_and_complex_modes(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    p.beta_v = 2000; /* two real roots and a pair */
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    assert_true(m.modal && m.lambda_im[0] == 0 && m.lambda_im[1] == 0
                && m.lambda_im[3] > 0);
    against_reference(&p, SS_RULE_PAPER, rest, 60, 1);
    double x1[4] = {0.3, -2, 0.1, -6}; /* starts in slip- */
    against_reference(&p, SS_RULE_PAPER, x1, 60, 2);
    ss_params_default(&p);
    p.beta_v = 1e4; /* four real roots */
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    for (int r = 0; r < 4; r++)
        assert_true(m.lambda_im[r] == 0);
    assert_true(m.modal);
    against_reference(&p, SS_RULE_PAPER, rest, 40, 1);
    double x2[4] = {1.5, 20, -0.5, 4}; /* slips throughout */
    against_reference(&p, SS_RULE_PAPER, x2, 40, 0);
}

/* Near the edge between slip-stick and convergence (kappa_i = 50: edge
 * between kappa_p = 89 and 89.5, from rest), the last slip's theta_dot
 * swings close to 0 before it settles: the proofs that slip+ never ends
 * (energy, and mode by mode, piecewise.c) must not fire while a swing can
 * still reach 0.  Long horizon, against the rk8pd reference. */
static void never_ends_near_the_edge(void **state)
{
    (void)state;
    static const double kp[] = {89, 89.25, 89.4, 89.5, 89.75, 90, 95};
    for (size_t i = 0; i < sizeof kp / sizeof kp[0]; i++) {
        ss_params p;
        ss_params_default(&p);
        p.kappa_p = kp[i];
        p.kappa_i = 50;
        against_reference(&p, SS_RULE_PAPER, rest, 300, 1);
    }
}

/* Two weakly damped slip modes of incommensurate frequency (kappa_p =
 * 0.5, kappa_i = 50: sigma ~ -2.5e-4 /s, omega 1.18 and 0.23 rad/s) set
 * off with equal theta_dot amplitudes eps, the slow one 0.8 rad out of
 * phase: their beat brings theta_dot to 0 only where the two swings line
 * up well enough, which for eps just above Omega_0 / 2 happens first after
 * 33 to 87 s (eps = 0.512 Omega_0: at 86.7 s, some 10 s before the modes'
 * envelopes fall below Omega_0 for good).  The modal proof that slip+
 * never ends bounds the modes by those envelopes and must wait for every
 * such alignment; one that fired a third as early would miss these. */
static void never_ends_after_a_beat(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.kappa_p = 0.5;
    p.kappa_i = 50;
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    assert_true(m.modal);
    static const double frac[] = {0.5, 0.506, 0.51, 0.512, 0.514, 0.52};
    for (size_t i = 0; i < sizeof frac / sizeof frac[0]; i++) {
        double eps = frac[i] * p.Omega_0, x0[4];
        /* rotating-frame state d* + sum over the two pairs (members with
         * lambda_im > 0, sorted slow last) of Re(c mode), |c lambda
         * k0_theta| = eps */
        double y[4] = {m.d[0], 0, m.d[1], 0};
        for (int r = 0; r < 4; r++) {
            if (!(m.lambda_im[r] > 0))
                continue;
            double complex l = m.lambda_re[r] + I * m.lambda_im[r];
            double complex ka = m.k0_re[r][0] + I * m.k0_im[r][0];
            double complex kt = m.k0_re[r][1] + I * m.k0_im[r][1];
            double complex c = eps / cabs(l * kt)
                               * (cimag(l) < 0.5 ? cexp(0.8 * I) : 1);
            y[0] += creal(c * ka);
            y[1] += creal(c * l * ka);
            y[2] += creal(c * kt);
            y[3] += creal(c * l * kt);
        }
        x0[0] = y[0];
        x0[1] = p.Omega_0 + y[1];
        x0[2] = y[2];
        x0[3] = p.Omega_0 + y[3];
        assert_true(x0[3] > 0);
        against_reference(&p, SS_RULE_PAPER, x0, 400, 0);
    }
}

/* A slip-stick run whose seventh slip+ phase ends in a dip of theta_dot
 * 7e-6 rad/s deep and 5 ms long, with |u| = 339.2 N m just below W C_f =
 * 342.0 N m: it sticks, and the run has 15 events in 60 s, not 13 (a
 * random parameter set; tests/test_ref_discontinuous.c checks the
 * reference on the same dip against the exact solution). */
static void shallow_dip_mid_run(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "shallow_dip_mid_run");
    against_reference(&p, SS_RULE_PAPER, rest, 60, 15);
}

/* A heavy top drive (J_T = 4.9e4 kg m^2) under a weak controller
 * (kappa_p = 5.2 N m s, kappa_i = 3.7 N m) barely turns: alpha and theta
 * stay below 60 rad while Omega_0 t reaches 2500 rad, so the deviations p,
 * q of the rotating frame grow like Omega_0 t (a random parameter set,
 * static rule; 625 events in 50 s, a stiff string k = 6.2e4 N m/rad
 * against J_B = 3.8 kg m^2).  Slip coefficients from V^{-1} z0 and a stick
 * particular solution from P0 - q0 carried their rounding, eps |q|, times
 * cond(V) and k: the first release, after 18.35 s of stick, came 7e-12 s
 * late, theta at the end of each 0.025 s slip was off by 1.7e-11 rad, and
 * the state at 50 s by 2e-7 (relative). */
static void weak_controller_lag(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "weak_controller_lag");
    /* the first release against the reference at its tightest setting
     * (its own error there: 3e-13 s, against 40-digit arithmetic) */
    ref_event re[2];
    size_t nref;
    assert_int_equal(ref_simulate(&p, 1, 0, rest, 19, 1e-13, re, 2, &nref,
                                  NULL), 0);
    assert_true(nref >= 1);
    static run r;
    closed_form(&p, SS_RULE_STATIC, rest, 19, &r);
    assert_true(r.n >= 1);
    print_message("    first release at %.17g s, reference %.17g s\n",
                  r.ev[0].t, re[0].t);
    assert_true(fabs(r.ev[0].t - re[0].t) <= 1e-13 * re[0].t);
    against_reference(&p, SS_RULE_STATIC, rest, 50, 600);
}

/* A stiff string (k = 4.3e4 N m/rad, J_B = 12.7 kg m^2) under a weak
 * integral gain (kappa_i = 0.52 N m): after the release at 0.027 s the
 * slip never ends, and over 50 s its slow mode (|lambda| = 0.021 /s
 * against |A| ~ 3e3 /s) turns a root error of eps |A| / |lambda| into a
 * phase error: with LAPACK's roots alpha(50) was off by 4.2e-9 rad, with
 * the roots polished on the quartic by 3e-15 (against 50-digit
 * arithmetic; the reference is within 6e-12 rad of it). */
static void slow_mode_long_slip(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "slow_mode_long_slip");
    static run r;
    closed_form(&p, SS_RULE_STATIC, rest, 50, &r);
    double xr[4];
    ref_event re[4];
    size_t nref;
    assert_int_equal(ref_simulate(&p, 1, 0, rest, 50, 1e-13, re, 4, &nref,
                                  xr), 0);
    assert_int_equal(r.n, 1);
    assert_int_equal(nref, 1);
    double e = 0;
    for (int j = 0; j < 4; j++)
        e = fmax(e, fabs(r.x_end[j] - xr[j]) / fmax(1, fabs(xr[j])));
    print_message("    state at 50 s against the reference: %.2e\n", e);
    assert_true(e <= 1e-11);
}

/* Random parameter sets around Table 2 (each value over two decades, C_f
 * from 0.1 to 0.95 of S_f, both rules, 40 % of the starts off rest),
 * 40 s each, against the reference: the same sequence of events, their
 * times and the final state within 1e-8.  A stress run of 10^4 such sets
 * found the hidden dip of test_ref_discontinuous.c and, over wider
 * ranges, the cases of slow_rise_from_rest (test_events.c),
 * weak_controller_lag, slow_mode_long_slip and strongly_over_damped
 * (test_stick.c). */

static void random_parameters_against_reference(void **state)
{
    (void)state;
    enum { CASES = 500 };
    static run r;
    static ref_event re[MAXEV];
    unsigned long long rng = 20261214;
    size_t total = 0;
    double worst_t = 0, worst_x = 0;
    for (int c = 0; c < CASES; c++) {
        ss_params p;
        ss_params_default(&p);
        p.J_T = rng_log_uniform(&rng, 50, 5000);
        p.J_B = rng_log_uniform(&rng, 40, 4000);
        p.k = rng_log_uniform(&rng, 30, 3000);
        p.W = rng_log_uniform(&rng, 1e3, 2e5);
        p.Omega_0 = rng_log_uniform(&rng, 1, 40);
        p.kappa_p = rng_log_uniform(&rng, 5, 5000);
        p.kappa_i = rng_log_uniform(&rng, 5, 5000);
        p.beta_v = rng_uniform(&rng) < 0.3 ? 0
                                           : rng_log_uniform(&rng, 1, 300);
        p.S_f = rng_log_uniform(&rng, 0.05, 0.3);
        p.C_f = p.S_f * rng_log_uniform(&rng, 0.1, 0.95);
        ss_rule rule = rng_uniform(&rng) < 0.5 ? SS_RULE_STATIC
                                               : SS_RULE_PAPER;
        double x0[4] = {0, 0, 0, 0};
        if (rng_uniform(&rng) < 0.4) {
            x0[0] = 2 * rng_uniform(&rng) - 1;
            x0[1] = (2 * rng_uniform(&rng) - 1) * p.Omega_0;
            x0[2] = 2 * rng_uniform(&rng) - 1;
            x0[3] = rng_uniform(&rng) < 0.5
                        ? 0
                        : (2 * rng_uniform(&rng) - 1) * p.Omega_0;
        }
        closed_form(&p, rule, x0, 40, &r);
        size_t nref = 0;
        double xr[4];
        assert_int_equal(ref_simulate(&p, rule == SS_RULE_STATIC, 0, x0, 40,
                                      1e-12, re, MAXEV, &nref, xr), 0);
        if (nref != r.n)
            fail_msg("case %d: %zu events, reference %zu", c, r.n, nref);
        for (size_t i = 0; i < r.n; i++) {
            if ((int)r.ev[i].from != re[i].from || (int)r.ev[i].to != re[i].to)
                fail_msg("case %d event %zu: %s -> %s, reference %d -> %d", c,
                         i, ss_phase_name(r.ev[i].from),
                         ss_phase_name(r.ev[i].to), re[i].from, re[i].to);
            worst_t = fmax(worst_t, fabs(r.ev[i].t - re[i].t) / re[i].t);
        }
        for (int j = 0; j < 4; j++)
            worst_x = fmax(worst_x, fabs(r.x_end[j] - xr[j])
                                        / fmax(1, fabs(xr[j])));
        total += r.n;
    }
    print_message("    %d cases, %zu events; max rel event-time error %.2e, "
                  "final state %.2e\n", CASES, total, worst_t, worst_x);
    assert_true(total > CASES); /* (most cases slip-stick) */
    assert_true(worst_t <= 1e-8);
    assert_true(worst_x <= 1e-8);
}

/* The events and final state of 0-60 s from rest on pw (reset first). */
typedef struct run60 {
    size_t n;
    double t[64];
    int to[64];
    double x[4];
} run60;

static int run60_run(ss_piecewise *pw, run60 *r)
{
    double x0[4] = {0, 0, 0, 0};
    ss_event ev;
    int st = ss_piecewise_reset(pw, 0, x0, NULL);
    r->n = 0;
    while (st == SS_OK
           && (st = ss_piecewise_find_event(pw, 60, &ev, NULL)) == SS_OK) {
        if (r->n < 64) {
            r->t[r->n] = ev.t;
            r->to[r->n] = (int)ev.to;
        }
        r->n++;
        st = ss_piecewise_apply(pw, &ev, NULL);
    }
    if (st == SS_HORIZON || st == SS_NEVER) /* (the last phase's end) */
        st = ss_piecewise_state(pw, 60, r->x);
    return st;
}

static int run60_same(const run60 *a, const run60 *b)
{
    if (a->n != b->n)
        return 0;
    for (size_t i = 0; i < a->n && i < 64; i++)
        if (a->t[i] != b->t[i] || a->to[i] != b->to[i])
            return 0;
    return memcmp(a->x, b->x, sizeof a->x) == 0;
}

/* A solver moved to other parameters (ss_piecewise_set_params, as the
 * section map reuses one across its evaluations) runs bit for bit as one
 * allocated at them; refused parameters leave it as it was. */
static void set_params_is_a_new_solver(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0), q = p, bad = p;
    q.beta_v = 50;
    bad.S_f = bad.C_f; /* S_f <= C_f: refused */
    ss_error e;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &e);
    ss_piecewise *fq = ss_piecewise_alloc(&q, SS_RULE_PAPER, &e);
    ss_piecewise *fp = ss_piecewise_alloc(&p, SS_RULE_PAPER, &e);
    assert_non_null(pw);
    assert_non_null(fq);
    assert_non_null(fp);
    run60 a, b, c;
    assert_int_equal(run60_run(fp, &a), SS_OK);
    assert_int_equal(run60_run(fq, &b), SS_OK);
    assert_false(run60_same(&a, &b)); /* (the test can tell them apart) */
    assert_true(a.n > 4 && b.n > 4);
    assert_int_equal(ss_piecewise_set_params(pw, &q, &e), SS_OK);
    assert_int_equal(run60_run(pw, &c), SS_OK);
    assert_true(run60_same(&c, &b));
    assert_int_equal(ss_piecewise_set_params(pw, &bad, &e), SS_EINVAL);
    print_message("    refused: %s\n", e.message);
    assert_true(ss_piecewise_params(pw)->S_f == q.S_f);
    assert_int_equal(run60_run(pw, &c), SS_OK);
    assert_true(run60_same(&c, &b));
    assert_int_equal(ss_piecewise_set_params(pw, &p, &e), SS_OK);
    assert_int_equal(ss_piecewise_set_params(pw, &p, &e), SS_OK); /* same */
    assert_int_equal(run60_run(pw, &c), SS_OK);
    assert_true(run60_same(&c, &a));
    print_message("    %zu and %zu events, each bit for bit as a new "
                  "solver's\n", a.n, b.n);
    ss_piecewise_free(pw);
    ss_piecewise_free(fq);
    ss_piecewise_free(fp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(table2),
        cmocka_unit_test(slip_stick_gains),
        cmocka_unit_test(reversal_paper_and_static),
        cmocka_unit_test(nonzero_initial_state),
        cmocka_unit_test(near_repeated_roots),
        cmocka_unit_test(real_and_complex_modes),
        cmocka_unit_test(never_ends_near_the_edge),
        cmocka_unit_test(never_ends_after_a_beat),
        cmocka_unit_test(shallow_dip_mid_run),
        cmocka_unit_test(weak_controller_lag),
        cmocka_unit_test(slow_mode_long_slip),
        cmocka_unit_test(random_parameters_against_reference),
        cmocka_unit_test(set_params_is_a_new_solver),
    };
    return cmocka_run_group_tests_name("piecewise vs rk8pd", tests, NULL, NULL);
}
