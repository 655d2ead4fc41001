/* tests/test_ref_discontinuous.c: checks of the reference integrator of the
 * discontinuous model (tests/support/ref_discontinuous.c) against results
 * known exactly: the matrix exponential of the augmented linear system of a
 * phase (gsl_linalg_exponential_ss), event times from it by Brent's method,
 * and a stick phase solvable by hand.  Set REF_VERBOSE=1 to print the
 * measured errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_roots.h>

#include "stickslip/params.h"
#include "support/ref_discontinuous.h"
#include "support/cycle_sets.h"

#define TOL 1e-12

static int verbose(void)
{
    const char *v = getenv("REF_VERBOSE");
    return v && *v && strcmp(v, "0") != 0;
}

#define REPORT(...) \
    do { \
        if (verbose()) \
            print_message(__VA_ARGS__); \
    } while (0)

static ss_params table2(void)
{
    ss_params p;
    ss_params_default(&p);
    p.J_T = 2000.0;
    return p;
}

static double torque(const ss_params *p, const double x[4])
{
    return p->k * (x[0] - x[2]) + p->beta_v * (x[1] - x[3]);
}

/* Relative-to-(1+|b|) distance of two states. */
static double state_err(const double a[4], const double b[4])
{
    double e = 0;
    for (int i = 0; i < 4; i++) {
        double d = fabs(a[i] - b[i]) / (1 + fabs(b[i]));
        if (d > e)
            e = d;
    }
    return e;
}

/* ---- exact phase solutions: exponential of the augmented system -------- */

/* Slip of sign s: z = (alpha, alpha_dot, theta, theta_dot, tau, 1), tau = t. */
static void exact_slip(const ss_params *p, int s, double t0,
                       const double x0[4], double t, double x[4])
{
    const double JT = p->J_T, JB = p->J_B, Om = p->Omega_0;
    gsl_matrix *A = gsl_matrix_calloc(6, 6), *E = gsl_matrix_alloc(6, 6);
    assert_non_null(A);
    assert_non_null(E);
    gsl_matrix_set(A, 0, 1, 1);
    gsl_matrix_set(A, 1, 0, -(p->kappa_i + p->k) / JT);
    gsl_matrix_set(A, 1, 1, -(p->kappa_p + p->beta_v) / JT);
    gsl_matrix_set(A, 1, 2, p->k / JT);
    gsl_matrix_set(A, 1, 3, p->beta_v / JT);
    gsl_matrix_set(A, 1, 4, p->kappa_i * Om / JT);
    gsl_matrix_set(A, 1, 5, p->kappa_p * Om / JT);
    gsl_matrix_set(A, 2, 3, 1);
    gsl_matrix_set(A, 3, 0, p->k / JB);
    gsl_matrix_set(A, 3, 1, p->beta_v / JB);
    gsl_matrix_set(A, 3, 2, -p->k / JB);
    gsl_matrix_set(A, 3, 3, -p->beta_v / JB);
    gsl_matrix_set(A, 3, 5, -p->W * p->C_f * s / JB);
    gsl_matrix_set(A, 4, 5, 1);
    gsl_matrix_scale(A, t - t0);
    assert_int_equal(gsl_linalg_exponential_ss(A, E, GSL_PREC_DOUBLE), 0);
    const double z0[6] = {x0[0], x0[1], x0[2], x0[3], t0, 1};
    for (int i = 0; i < 4; i++) {
        double acc = 0;
        for (int j = 0; j < 6; j++)
            acc += gsl_matrix_get(E, i, j) * z0[j];
        x[i] = acc;
    }
    gsl_matrix_free(A);
    gsl_matrix_free(E);
}

/* Stick, eq. (15): z = (alpha, alpha_dot, tau, 1), theta = x0[2] frozen. */
static void exact_stick(const ss_params *p, double t0, const double x0[4],
                        double t, double x[4])
{
    const double JT = p->J_T, Om = p->Omega_0;
    gsl_matrix *A = gsl_matrix_calloc(4, 4), *E = gsl_matrix_alloc(4, 4);
    assert_non_null(A);
    assert_non_null(E);
    gsl_matrix_set(A, 0, 1, 1);
    gsl_matrix_set(A, 1, 0, -(p->kappa_i + p->k) / JT);
    gsl_matrix_set(A, 1, 1, -(p->kappa_p + p->beta_v) / JT);
    gsl_matrix_set(A, 1, 2, p->kappa_i * Om / JT);
    gsl_matrix_set(A, 1, 3, (p->kappa_p * Om + p->k * x0[2]) / JT);
    gsl_matrix_set(A, 2, 3, 1);
    gsl_matrix_scale(A, t - t0);
    assert_int_equal(gsl_linalg_exponential_ss(A, E, GSL_PREC_DOUBLE), 0);
    const double z0[4] = {x0[0], x0[1], t0, 1};
    for (int i = 0; i < 2; i++) {
        double acc = 0;
        for (int j = 0; j < 4; j++)
            acc += gsl_matrix_get(E, i, j) * z0[j];
        x[i] = acc;
    }
    x[2] = x0[2];
    x[3] = 0;
    gsl_matrix_free(A);
    gsl_matrix_free(E);
}

/* Exact state at t in phase m (-1, 0, +1) started at (t0, x0). */
static void exact_phase(const ss_params *p, int m, double t0,
                        const double x0[4], double t, double x[4])
{
    if (m == 0)
        exact_stick(p, t0, x0, t, x);
    else
        exact_slip(p, m, t0, x0, t, x);
}

/* Event function of phase m, as in the model: slip ends at theta_dot = 0,
 * stick at |u| = W S_f. */
typedef struct phase_fn {
    const ss_params *p;
    int m;
    double t0, x0[4];
} phase_fn;

static double phase_g(double t, void *vp)
{
    const phase_fn *f = vp;
    double x[4];
    exact_phase(f->p, f->m, f->t0, f->x0, t, x);
    if (f->m != 0)
        return f->m * x[3];
    return f->p->W * f->p->S_f - fabs(torque(f->p, x));
}

/* Signed version for Brent (smooth through the root): slip theta_dot * m,
 * stick W S_f - side * u. */
typedef struct brent_fn {
    phase_fn f;
    double side;
} brent_fn;

static double brent_g(double t, void *vp)
{
    const brent_fn *b = vp;
    double x[4];
    exact_phase(b->f.p, b->f.m, b->f.t0, b->f.x0, t, x);
    if (b->f.m != 0)
        return b->f.m * x[3];
    return b->f.p->W * b->f.p->S_f - b->side * torque(b->f.p, x);
}

/* First event time of the exact phase after t0 (scan by dt, then Brent);
 * fails the test if none before t_max. */
static double exact_event_time(const ss_params *p, int m, double t0,
                               const double x0[4], double t_max)
{
    phase_fn f = {p, m, t0, {x0[0], x0[1], x0[2], x0[3]}};
    const double dt = 1e-3;
    double a = t0, b = t0;
    int found = 0;
    for (int i = 1; t0 + i * dt <= t_max; i++) {
        b = t0 + i * dt;
        if (phase_g(b, &f) <= 0) {
            found = 1;
            break;
        }
        a = b;
    }
    assert_true(found);
    brent_fn bf = {f, 1.0};
    if (m == 0) {
        double x[4];
        exact_phase(p, m, t0, x0, b, x);
        bf.side = torque(p, x) > 0 ? 1.0 : -1.0;
    }
    if (a == t0) /* root in the first scan step: start just after t0 */
        a = t0 + 1e-9;
    assert_true(brent_g(a, &bf) > 0);
    assert_true(brent_g(b, &bf) <= 0);
    if (brent_g(b, &bf) == 0)
        return b;
    gsl_function F = {brent_g, &bf};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    assert_non_null(s);
    assert_int_equal(gsl_root_fsolver_set(s, &F, a, b), 0);
    double r = 0.5 * (a + b);
    int converged = 0;
    for (int it = 0; it < 200; it++) {
        assert_int_equal(gsl_root_fsolver_iterate(s), 0);
        r = gsl_root_fsolver_root(s);
        double lo = gsl_root_fsolver_x_lower(s), hi = gsl_root_fsolver_x_upper(s);
        if (gsl_root_test_interval(lo, hi, 1e-15, 1e-16) == GSL_SUCCESS) {
            converged = 1;
            break;
        }
    }
    gsl_root_fsolver_free(s);
    assert_true(converged);
    return r;
}

/* ---- (a) pure slip against the exact linear solution --------------------- */

/* A slip+ interval near the stationary slip state (ERRATA item 2:
 * d = -(1/kappa_i, 1/kappa_i + 1/k) W C_f), perturbed by amp times a fixed
 * offset, from t0 = 7.3 over T seconds. */
static void check_slip_interval(const ss_params *p, double amp, double T,
                                double bound, double *max_err)
{
    const double t0 = 7.3, Om = p->Omega_0;
    const double WC = p->W * p->C_f;
    const double d1 = -WC / p->kappa_i, d2 = d1 - WC / p->k;
    const double x0[4] = {Om * t0 + d1 + 0.7 * amp, Om + 0.3 * amp,
                          Om * t0 + d2 - 0.4 * amp, Om - 0.5 * amp};
    /* Precondition: the exact solution stays in slip+ with a margin. */
    for (double t = t0; t <= t0 + T; t += 1e-3) {
        double x[4];
        exact_slip(p, 1, t0, x0, t, x);
        assert_true(x[3] > 1.0);
    }
    enum { N = 121 };
    double ts[N], xs[N][4];
    for (int i = 0; i < N; i++)
        ts[i] = t0 + i * (T / (N - 1));
    assert_int_equal(ref_simulate_samples(p, 0, t0, x0, ts, N, xs, TOL), 0);
    double e = 0;
    for (int i = 0; i < N; i++) {
        double x[4];
        exact_slip(p, 1, t0, x0, ts[i], x);
        double ei = state_err(xs[i], x);
        if (ei > e)
            e = ei;
    }
    /* No event, and ref_simulate ends in the same state. */
    ref_event ev[4];
    size_t nev = 99;
    double xe[4], x[4];
    assert_int_equal(ref_simulate(p, 0, t0, x0, t0 + T, TOL, ev, 4, &nev, xe),
                     0);
    assert_int_equal(nev, 0);
    exact_slip(p, 1, t0, x0, t0 + T, x);
    double ee = state_err(xe, x);
    if (ee > e)
        e = ee;
    *max_err = e;
    assert_true(e < bound);
}

static void test_slip_interval_exact(void **state)
{
    (void)state;
    ss_params p = table2();
    double e0, e1, e2;
    check_slip_interval(&p, 1.0, 30.0, 1e-10, &e0);
    p.beta_v = 50;
    check_slip_interval(&p, 1.0, 30.0, 1e-10, &e1);
    /* A stiff string (BHA period ~0.075 s): the step bound follows the
     * natural period instead of the 0.01 s cap.  Both sides are limited by
     * rounding here (alpha - theta ~ 1e-3 rad is a difference of ~100 rad
     * absolute angles; the exponential itself moves by ~5e-10 when chained
     * over sub-intervals), hence the looser bound. */
    p = table2();
    p.k = 315e4;
    assert_true(ref_max_step(&p) < 0.01);
    check_slip_interval(&p, 1e-3, 5.0, 1e-8, &e2);
    REPORT("slip+ vs expm: max rel err %.2e (30 s, beta_v=0), %.2e (30 s, "
           "beta_v=50), %.2e (5 s, k=3.15e6, hmax=%.2e)\n",
           e0, e1, e2, ref_max_step(&p));
}

/* ---- chained exact check: slip- -> stick -> slip+ ------------------------ */

static void test_slip_stick_release_exact(void **state)
{
    (void)state;
    ss_params p = table2();
    const double x0[4] = {0, 0, 0, -5};
    const double WC = p.W * p.C_f, WS = p.W * p.S_f;

    /* Exact: slip- ends at ta, then stick until tb. */
    double ta = exact_event_time(&p, -1, 0, x0, 10);
    double xa[4];
    exact_slip(&p, -1, 0, x0, ta, xa);
    xa[3] = 0;
    assert_true(fabs(torque(&p, xa)) <= WC); /* stick follows (both rules) */
    double tb = exact_event_time(&p, 0, ta, xa, 30);
    double xb[4];
    exact_stick(&p, ta, xa, tb, xb);
    double ub = torque(&p, xb);
    assert_true(fabs(fabs(ub) - WS) < 1e-6 * WS);

    for (int rule = 0; rule <= 1; rule++) {
        ref_event ev[8];
        size_t nev = 0;
        assert_int_equal(
            ref_simulate(&p, rule, 0, x0, tb + 0.5, TOL, ev, 8, &nev, NULL), 0);
        assert_true(nev >= 2);
        assert_int_equal(ev[0].from, -1);
        assert_int_equal(ev[0].to, 0);
        assert_int_equal(ev[1].from, 0);
        assert_int_equal(ev[1].to, ub > 0 ? 1 : -1);
        assert_true(ev[0].x[3] == 0.0);
        assert_true(ev[1].x[3] == 0.0);
        double ea = fabs(ev[0].t - ta), eb = fabs(ev[1].t - tb);
        double sa = state_err(ev[0].x, xa), sb = state_err(ev[1].x, xb);
        REPORT("rule %d: slip- end t=%.15f err %.2e state %.2e; "
               "release t=%.15f err %.2e state %.2e; |u|-WS %.2e\n",
               rule, ta, ea, sa, tb, eb, sb, fabs(ev[1].u) - WS);
        assert_true(ea < 1e-11);
        assert_true(eb < 1e-10);
        assert_true(sa < 1e-11);
        assert_true(sb < 1e-10);
        assert_true(fabs(fabs(ev[1].u) - WS) < 1e-8 * WS);
        assert_true(fabs(ev[1].u - torque(&p, ev[1].x)) < 1e-9 * WS);
    }

    /* Trajectory on a grid through both events. */
    enum { N = 81 };
    double ts[N], xs[N][4];
    double T = tb + 0.3;
    for (int i = 0; i < N; i++)
        ts[i] = i * (T / (N - 1));
    assert_int_equal(ref_simulate_samples(&p, 0, 0, x0, ts, N, xs, TOL), 0);
    double e = 0;
    for (int i = 0; i < N; i++) {
        double x[4];
        if (ts[i] <= ta)
            exact_slip(&p, -1, 0, x0, ts[i], x);
        else if (ts[i] <= tb)
            exact_stick(&p, ta, xa, ts[i], x);
        else
            exact_slip(&p, ub > 0 ? 1 : -1, tb, xb, ts[i], x);
        double ei = state_err(xs[i], x);
        if (ei > e)
            e = ei;
    }
    REPORT("slip-/stick/slip grid vs expm: max rel err %.2e\n", e);
    assert_true(e < 1e-9);
}

/* ---- (b) stick phase solvable by hand ----------------------------------- */

/* kappa_p = kappa_i = beta_v = 0, theta frozen at th0: alpha - th0 =
 * (v0/w) sin(w (t - t0)), w = sqrt(k/J_T), u = k (alpha - th0).  Release at
 * |u| = W S_f: t_b = t0 + asin(W S_f w / (k |v0|)) / w, into sgn(v0). */
static void check_hand_stick(double v0, double th0, double t0)
{
    ss_params p = table2();
    p.kappa_p = p.kappa_i = p.beta_v = 0;
    const double WS = p.W * p.S_f, w = sqrt(p.k / p.J_T);
    const double tb = t0 + asin(WS * w / (p.k * fabs(v0))) / w;
    const double s = v0 > 0 ? 1 : -1;
    const double xb[4] = {th0 + s * WS / p.k, v0 * cos(w * (tb - t0)), th0, 0};
    const double x0[4] = {th0, v0, th0, 0};
    ref_event ev[4];
    size_t nev = 0;
    double xe[4];
    assert_int_equal(
        ref_simulate(&p, 0, t0, x0, tb + 0.1, TOL, ev, 4, &nev, xe), 0);
    assert_true(nev >= 1);
    assert_int_equal(ev[0].from, 0);
    assert_int_equal(ev[0].to, (int)s);
    double et = fabs(ev[0].t - tb), es = state_err(ev[0].x, xb);
    REPORT("hand stick v0=%+g th0=%g t0=%g: t_b=%.15f err %.2e state %.2e\n",
           v0, th0, t0, tb, et, es);
    assert_true(et < 1e-11);
    assert_true(es < 1e-11);
    assert_true(fabs(ev[0].u - s * WS) < 1e-9 * WS);
    /* Before the release the bit has not moved. */
    double xm[4];
    assert_int_equal(ref_simulate(&p, 0, t0, x0, 0.5 * (t0 + tb), TOL, NULL, 0,
                                  &nev, xm), 0);
    assert_int_equal(nev, 0);
    assert_true(xm[2] == th0 && xm[3] == 0.0);
    assert_true(fabs(xm[0] - (th0 + v0 / w * sin(w * 0.5 * (tb - t0))))
                < 1e-11 * (1 + fabs(xm[0])));
}

static void test_stick_hand_solvable(void **state)
{
    (void)state;
    check_hand_stick(20.0, 0.0, 0.0);
    check_hand_stick(-20.0, 0.0, 0.0);   /* release into slip-, ERRATA 4 */
    check_hand_stick(35.0, 1.5, 2.0);
    check_hand_stick(-35.0, -4.0, 11.0);
}

/* ---- (c) Table 2 from rest: starts stuck, first unstick in (3, 8) s ------ */

static void test_table2_first_unstick(void **state)
{
    (void)state;
    ss_params p = table2();
    const double x0[4] = {0, 0, 0, 0};
    ref_event ev[64];
    size_t nev = 0;
    double xe[4];
    clock_t c0 = clock();
    assert_int_equal(ref_simulate(&p, 0, 0, x0, 50, TOL, ev, 64, &nev, xe), 0);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    assert_true(nev >= 1);
    assert_int_equal(ev[0].from, 0);
    assert_int_equal(ev[0].to, 1);
    assert_true(ev[0].t > 3 && ev[0].t < 8);
    double tb = exact_event_time(&p, 0, 0, x0, 20);
    double xb[4];
    exact_stick(&p, 0, x0, tb, xb);
    double et = fabs(ev[0].t - tb), es = state_err(ev[0].x, xb);
    REPORT("Table 2 from rest: first unstick t=%.15f (exact %.15f) err %.2e "
           "state %.2e; %zu events in 0-50 s, cpu %.3f s\n",
           ev[0].t, tb, et, es, nev, cpu);
    for (size_t i = 0; i < nev && verbose(); i++)
        print_message("  event %zu: t=%.12f %+d -> %+d u=%.6f\n", i, ev[i].t,
                      ev[i].from, ev[i].to, ev[i].u);
    if (verbose())
        print_message("  x(50) = %.12f %.12f %.12f %.12f\n", xe[0], xe[1],
                      xe[2], xe[3]);
    assert_true(et < 1e-10);
    assert_true(es < 1e-10);
    assert_true(fabs(ev[0].u - p.W * p.S_f) < 1e-8 * p.W * p.S_f);
}

/* ---- rules: reversal (paper) versus stick (static) ----------------------- */

static void test_rule_reversal_vs_stick(void **state)
{
    (void)state;
    ss_params p = table2();
    const double WC = p.W * p.C_f, WS = p.W * p.S_f;
    /* An upstroke from theta = alpha = 0 whose end has W C_f < -u < W S_f:
     * with alpha nearly still, -u ~ sqrt(WC^2 + (k v/w)^2) - WC at the end,
     * w = sqrt(k/J_B); aim at the middle of the window. */
    const double w = sqrt(p.k / p.J_B), target = 0.5 * (WC + WS);
    const double v = sqrt(pow(target + WC, 2) - WC * WC) * w / p.k;
    const double x0[4] = {0, 0, 0, v};
    double ta = exact_event_time(&p, 1, 0, x0, 20);
    double xa[4];
    exact_slip(&p, 1, 0, x0, ta, xa);
    xa[3] = 0;
    double ua = torque(&p, xa);
    assert_true(ua < -WC && ua > -WS); /* precondition */
    /* Exact reversed slip- from (ta, xa): its end is the first root
     * strictly after ta. */
    double ta2 = exact_event_time(&p, -1, ta, xa, 40);
    double xa2[4];
    exact_slip(&p, -1, ta, xa, ta2, xa2);
    xa2[3] = 0;

    ref_event ev0[8], ev1[8];
    size_t n0 = 0, n1 = 0;
    assert_int_equal(
        ref_simulate(&p, 0, 0, x0, ta2 + 0.1, TOL, ev0, 8, &n0, NULL), 0);
    assert_int_equal(
        ref_simulate(&p, 1, 0, x0, ta2 + 0.1, TOL, ev1, 8, &n1, NULL), 0);
    assert_true(n0 >= 2);
    assert_true(n1 >= 1);
    assert_int_equal(ev0[0].from, 1);
    assert_int_equal(ev0[0].to, -1);     /* paper: reversal */
    assert_int_equal(ev1[0].from, 1);
    assert_int_equal(ev1[0].to, 0);      /* static: stick */
    assert_true(fabs(ev0[0].t - ta) < 1e-11);
    assert_true(fabs(ev1[0].t - ta) < 1e-11);
    assert_int_equal(ev0[1].from, -1);
    assert_true(ev0[1].t > ta + 0.1);    /* not the starting root */
    double e2 = fabs(ev0[1].t - ta2), s2 = state_err(ev0[1].x, xa2);
    REPORT("reversal: ta=%.15f err %.2e, u=%.3f; downstroke end %.15f err "
           "%.2e state %.2e\n",
           ta, fabs(ev0[0].t - ta), ua, ta2, e2, s2);
    assert_true(e2 < 1e-10);
    assert_true(s2 < 1e-10);
}

/* A start at theta_dot = 0 with |u| > W S_f slips at once, and the slip
 * ends at the first root strictly after the start. */
static void test_start_in_slip_from_rest(void **state)
{
    (void)state;
    ss_params p = table2();
    const double WS = p.W * p.S_f;
    const double x0[4] = {1.3 * WS / p.k, 0, 0, 0};
    double ta = exact_event_time(&p, 1, 0, x0, 20);
    double xa[4];
    exact_slip(&p, 1, 0, x0, ta, xa);
    xa[3] = 0;
    ref_event ev[4];
    size_t nev = 0;
    assert_int_equal(ref_simulate(&p, 0, 0, x0, ta + 0.01, TOL, ev, 4, &nev,
                                  NULL), 0);
    assert_true(nev >= 1);
    assert_int_equal(ev[0].from, 1);
    assert_true(ev[0].t > 0.1);
    REPORT("slip from rest: end %.15f err %.2e state %.2e\n", ta,
           fabs(ev[0].t - ta), state_err(ev[0].x, xa));
    assert_true(fabs(ev[0].t - ta) < 1e-11);
    assert_true(state_err(ev[0].x, xa) < 1e-11);
    /* Slightly below the threshold it sticks. */
    const double x1[4] = {0.99 * WS / p.k, 0, 0, 0};
    double xm[4];
    assert_int_equal(ref_simulate(&p, 0, 0, x1, 1e-3, TOL, ev, 4, &nev, xm), 0);
    assert_true(xm[2] == 0.0 && xm[3] == 0.0);
}

/* ---- invariants along slip-stick runs ------------------------------------ */

static void check_invariants(const ss_params *p, int rule, double T,
                             size_t *n_events_out, size_t *n_stick_out)
{
    const double x0[4] = {0, 0, 0, 0};
    const double WC = p->W * p->C_f, WS = p->W * p->S_f;
    enum { MAXEV = 4096 };
    static ref_event ev[MAXEV];
    size_t nev = 0;
    double xe[4];
    assert_int_equal(ref_simulate(p, rule, 0, x0, T, TOL, ev, MAXEV, &nev, xe),
                     0);
    assert_true(nev < MAXEV);
    int prev = 0; /* from rest, |u| = 0: stick */
    double tprev = 0;
    size_t n_stick = 0;
    for (size_t i = 0; i < nev; i++) {
        const ref_event *e = &ev[i];
        assert_int_equal(e->from, prev);
        assert_true(e->t > tprev && e->t <= T);
        assert_true(e->x[3] == 0.0);
        assert_true(fabs(e->u - torque(p, e->x)) <= 1e-12 * WS);
        if (e->from == 0) {
            assert_true(fabs(fabs(e->u) - WS) < 1e-8 * WS);
            assert_int_equal(e->to, e->u > 0 ? 1 : -1);
        } else {
            double lim = rule == 0 ? WC : WS;
            if (fabs(e->u) <= lim) {
                assert_int_equal(e->to, 0);
                n_stick++;
            } else {
                assert_int_equal(e->to, e->u > 0 ? 1 : -1);
            }
        }
        prev = e->to;
        tprev = e->t;
    }
    if (prev == 0)
        assert_true(xe[3] == 0.0);
    *n_stick_out = n_stick;
    *n_events_out = nev;

    /* Restart from a slip -> stick event reproduces the later events. */
    for (size_t i = 0; i + 2 < nev; i++) {
        if (ev[i].from == 0 || ev[i].to != 0 || fabs(ev[i].u) > WC)
            continue;
        ref_event ev2[8];
        size_t n2 = 0;
        assert_int_equal(ref_simulate(p, rule, ev[i].t, ev[i].x,
                                      ev[i + 2].t + 1e-3, TOL, ev2, 8, &n2,
                                      NULL), 0);
        assert_true(n2 >= 2);
        for (int j = 0; j < 2; j++) {
            assert_int_equal(ev2[j].from, ev[i + 1 + j].from);
            assert_int_equal(ev2[j].to, ev[i + 1 + j].to);
            assert_true(fabs(ev2[j].t - ev[i + 1 + j].t) < 1e-9);
        }
        break;
    }
}

static void test_invariants_slip_stick(void **state)
{
    (void)state;
    /* kappa_p = 50, kappa_i = 750 with beta_v = 0, 50, 150; Table 2; a
     * low-inertia top drive (more reversals).  Every run from rest has at
     * least the first release. */
    struct { double J_T, kappa_p, kappa_i, beta_v; } cases[] = {
        {2000, 50, 750, 0}, {2000, 50, 750, 50}, {2000, 50, 750, 150},
        {2000, 750, 50, 0}, {300, 50, 750, 0}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ss_params p = table2();
        p.J_T = cases[c].J_T;
        p.kappa_p = cases[c].kappa_p;
        p.kappa_i = cases[c].kappa_i;
        p.beta_v = cases[c].beta_v;
        for (int rule = 0; rule <= 1; rule++) {
            size_t ns = 0, ne = 0;
            check_invariants(&p, rule, 50, &ne, &ns);
            REPORT("J_T=%g kappa_p=%g kappa_i=%g beta_v=%g rule %d: %zu "
                   "events, %zu sticks\n",
                   p.J_T, p.kappa_p, p.kappa_i, p.beta_v, rule, ne, ns);
            assert_true(ne >= 1);
        }
    }
}

/* ---- (g) a slip that almost comes to rest, inside one step ----------- */

/* From a random parameter set (a stress comparison with the closed form
 * found it): late in a slip+ phase theta_dot dips below 0 by 7e-6 rad/s
 * for about 5 ms, less than one reference step of 0.01 s, with theta_dot
 * positive at both ends of that step.  The reference must find the first
 * crossing (the Hermite check of each step) where the signs at the steps'
 * ends do not show it; the exact solution by the matrix exponential and a
 * 1 ms scan is the check. */
static void test_hidden_dip_exact(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "shallow_dip_mid_run");
    /* a release state at t = 46.2035775483731 s, moved to 6.2... s (the
     * model is invariant under t -> t - T, alpha, theta -> alpha, theta -
     * Omega_0 T; Brent's bracket of 1e-15 needs t < 32), then 2 s into its
     * slip+ phase */
    const double T = 40, tr = 46.2035775483731 - T,
                 xr[4] = {78.79969674835014 - p.Omega_0 * T,
                          1.3641710448585398,
                          74.49686203081254 - p.Omega_0 * T, 0};
    const double t0 = tr + 2;
    double x0[4];
    exact_slip(&p, 1, tr, xr, t0, x0);
    assert_true(x0[3] > 0.1);

    double ta = exact_event_time(&p, 1, t0, x0, t0 + 10);
    /* Precondition: a dip, shorter than a reference step, that ends */
    double h = ref_max_step(&p), x[4], lo = INFINITY;
    for (double t = ta; t < ta + h; t += 1e-4) {
        exact_slip(&p, 1, t0, x0, t, x);
        lo = fmin(lo, x[3]);
    }
    exact_slip(&p, 1, t0, x0, ta + h, x);
    assert_true(x[3] > 0);
    assert_true(lo < 0 && lo > -1e-4);
    exact_slip(&p, 1, t0, x0, ta, x);
    x[3] = 0;
    assert_true(fabs(torque(&p, x)) <= p.W * p.C_f); /* it sticks */

    ref_event ev[4];
    size_t nev = 0;
    assert_int_equal(ref_simulate(&p, 0, t0, x0, ta + 1, TOL, ev, 4, &nev,
                                  NULL), 0);
    assert_true(nev >= 1);
    assert_int_equal(ev[0].from, 1);
    assert_int_equal(ev[0].to, 0);
    REPORT("hidden dip: depth %.2e, crossing t=%.15f err %.2e, step %.2e\n",
           -lo, ta, fabs(ev[0].t - ta), h);
    assert_true(fabs(ev[0].t - ta) < 1e-10 * ta);
}

/* ---- sampling agrees with ending a run at the sample time ---------------- */

static void test_samples_consistent(void **state)
{
    (void)state;
    ss_params p = table2();
    p.kappa_p = 50;
    p.kappa_i = 750;
    const double x0[4] = {0, 0, 0, 0};
    enum { N = 41 };
    double ts[N], xs[N][4];
    for (int i = 0; i < N; i++)
        ts[i] = i * 0.5;
    ts[7] = ts[6]; /* a repeated time is allowed */
    assert_int_equal(ref_simulate_samples(&p, 0, 0, x0, ts, N, xs, TOL), 0);
    assert_true(state_err(xs[0], x0) == 0.0);
    double e = 0;
    for (int i = 1; i < N; i += 3) {
        double xe[4];
        assert_int_equal(
            ref_simulate(&p, 0, 0, x0, ts[i], TOL, NULL, 0, NULL, xe), 0);
        double ei = state_err(xs[i], xe);
        if (ei > e)
            e = ei;
    }
    REPORT("samples vs run end: max rel diff %.2e\n", e);
    assert_true(e < 1e-9);
    assert_true(memcmp(xs[6], xs[7], sizeof xs[6]) == 0);
}

/* ---- argument checks ------------------------------------------------------- */

static void test_bad_arguments(void **state)
{
    (void)state;
    ss_params p = table2();
    const double x0[4] = {0, 0, 0, 0};
    double xe[4], ts[2] = {1, 0.5}, xs[2][4];
    ref_event ev[2];
    size_t n = 7;
    assert_true(ref_simulate(NULL, 0, 0, x0, 1, TOL, ev, 2, &n, xe) < 0);
    assert_true(ref_simulate(&p, 2, 0, x0, 1, TOL, ev, 2, &n, xe) < 0);
    assert_true(ref_simulate(&p, 0, 0, x0, -1, TOL, ev, 2, &n, xe) < 0);
    assert_true(ref_simulate(&p, 0, 0, x0, 1, 0.0, ev, 2, &n, xe) < 0);
    assert_true(ref_simulate(&p, 0, 0, NULL, 1, TOL, ev, 2, &n, xe) < 0);
    assert_true(ref_simulate(&p, 0, 0, x0, 1, TOL, NULL, 2, &n, xe) < 0);
    assert_true(ref_simulate(&p, 0, 0, x0, NAN, TOL, ev, 2, &n, xe) < 0);
    assert_int_equal(n, 0);
    ss_params q = p;
    q.J_T = 0;
    assert_true(ref_simulate(&q, 0, 0, x0, 1, TOL, ev, 2, &n, xe) < 0);
    q = p;
    q.S_f = 0.5 * q.C_f;
    assert_true(ref_simulate(&q, 0, 0, x0, 1, TOL, ev, 2, &n, xe) < 0);
    assert_true(ref_max_step(&q) == 0.0);
    assert_true(ref_simulate_samples(&p, 0, 0, x0, ts, 2, xs, TOL) < 0);
    ts[0] = -1;
    ts[1] = 1;
    assert_true(ref_simulate_samples(&p, 0, 0, x0, ts, 2, xs, TOL) < 0);
    /* t_end == t0 is a valid empty run. */
    assert_int_equal(ref_simulate(&p, 0, 3, x0, 3, TOL, ev, 2, &n, xe), 0);
    assert_int_equal(n, 0);
    assert_true(memcmp(xe, x0, sizeof xe) == 0);
    double h = ref_max_step(&p);
    assert_true(h > 0 && h <= 0.01);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slip_interval_exact),
        cmocka_unit_test(test_slip_stick_release_exact),
        cmocka_unit_test(test_stick_hand_solvable),
        cmocka_unit_test(test_table2_first_unstick),
        cmocka_unit_test(test_rule_reversal_vs_stick),
        cmocka_unit_test(test_start_in_slip_from_rest),
        cmocka_unit_test(test_invariants_slip_stick),
        cmocka_unit_test(test_hidden_dip_exact),
        cmocka_unit_test(test_samples_consistent),
        cmocka_unit_test(test_bad_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
