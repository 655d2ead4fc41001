/* test_events.c: event location on hostile cases: exact grazing (double
 * roots) in slip and in stick, built by integrating a tangency state
 * backwards with GSL's matrix exponential; near-grazing on both sides of
 * zero; event cascades; a long horizon against the rk8pd reference; a
 * narrow dip that a sampler stepping past the proven radius would skip;
 * the certificate at every tolerance, narrow dips of cosines at both
 * orders, random two-mode phases against sampling and bisection, and a
 * slip whose theta_dot rises from 0 below the rounding of Omega_0.
 *
 * Public API (stickslip.h): slip_grazing, stick_grazing,
 * cascade_is_named, long_horizon, slow_rise_from_rest,
 * long_nearly_undamped_slip.  Internal (event_locate.h): narrow_dip,
 * certified_at_every_tolerance, narrow_dips_at_every_order,
 * two_modes_against_sampling, which drive the locator itself
 * (ss__locate_first_root) on event functions of their own: no public call
 * takes an event function. */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include <gsl/gsl_linalg.h>
#include "stickslip/stickslip.h"
#include "event_locate.h"
#include "support/ref_discontinuous.h"
#include "support/rng.h"
#include "support/fixtures.h"
#include "support/cycle_sets.h"

/* z(s) = expm(M s) z0 for an n x n row-major M (n <= 5). */
static void expm_apply(int n, const double *M, double s, const double *z0,
                       double *z)
{
    double a[25], e[25];
    for (int i = 0; i < n * n; i++)
        a[i] = M[i] * s;
    gsl_matrix_view A = gsl_matrix_view_array(a, n, n);
    gsl_matrix_view E = gsl_matrix_view_array(e, n, n);
    assert_int_equal(gsl_linalg_exponential_ss(&A.matrix, &E.matrix,
                                               GSL_PREC_DOUBLE), 0);
    for (int i = 0; i < n; i++) {
        z[i] = 0;
        for (int j = 0; j < n; j++)
            z[i] += e[n * i + j] * z0[j];
    }
}

/* Slip+ in deviations, augmented with a constant: (p, p', q, q', 1). */
static void slip_plus_matrix(const ss_params *p, double M[25])
{
    double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    double m[25] = {
        0, 1, 0, 0, 0,
        -(p->kappa_i + k) / JT, -(p->kappa_p + bv) / JT, k / JT, bv / JT, 0,
        0, 0, 0, 1, 0,
        k / JB, bv / JB, -k / JB, -bv / JB, -p->W * p->C_f / JB,
        0, 0, 0, 0, 0};
    memcpy(M, m, sizeof m);
}

/* Initial state at t = 0 whose slip+ reaches, at t = 1, theta_dot = m with
 * theta'' = 0 and theta''' > 0: a tangency to theta_dot = 0 when m = 0. */
static void slip_tangency_start(const ss_params *p, double m, double x0[4])
{
    double M[25], ystar[5], y0[5];
    slip_plus_matrix(p, M);
    /* u = W C_f (theta'' = 0), alpha' = Omega_0 > theta' (u' > 0) */
    double y[5] = {p->W * p->C_f / p->k, 0, 0, -p->Omega_0 + m, 1};
    memcpy(ystar, y, sizeof y);
    expm_apply(5, M, -1.0, ystar, y0);
    /* theta_dot > 0 on [0, 1): checked on a fine grid */
    for (int i = 0; i < (m >= 0 ? 1000 : 900); i++) {
        double z[5];
        expm_apply(5, M, i * 1e-3, y0, z);
        assert_true(p->Omega_0 + z[3] > 0);
    }
    x0[0] = y0[0];
    x0[1] = p->Omega_0 + y0[1];
    x0[2] = y0[2];
    x0[3] = p->Omega_0 + y0[3];
}

static int first_event(const ss_params *p, const double x0[4], double t_end,
                       ss_event *ev)
{
    ss_piecewise *pw = ss_piecewise_alloc(p, SS_RULE_PAPER, NULL);
    assert_non_null(pw);
    assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
    int st = ss_piecewise_find_event(pw, t_end, ev, NULL);
    ss_piecewise_free(pw);
    return st;
}

static void slip_grazing(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    double x0[4];
    ss_event ev;
    slip_tangency_start(&p, 0, x0);
    assert_int_equal(first_event(&p, x0, 5, &ev), SS_OK);
    assert_true(ev.grazing);
    assert_int_equal(ev.from, SS_SLIP_POS);
    assert_int_equal(ev.to, SS_STICK);
    assert_true(fabs(ev.t - 1) < 1e-6); /* a double root: sqrt(eps) */
    /* within rounding of zero, either side: grazing, decided the same way */
    for (int s = -1; s <= 1; s += 2) {
        slip_tangency_start(&p, s * 1e-14, x0);
        assert_int_equal(first_event(&p, x0, 5, &ev), SS_OK);
        assert_true(ev.grazing);
        assert_int_equal(ev.to, SS_STICK);
        assert_true(fabs(ev.t - 1) < 1e-5);
    }
    /* clearly above zero: no event at t = 1 */
    slip_tangency_start(&p, 1e-6, x0);
    int st = first_event(&p, x0, 5, &ev);
    assert_true(st != SS_OK || ev.t > 1.1);
    /* clearly below: a simple crossing just before t = 1, not grazing */
    slip_tangency_start(&p, -1e-6, x0);
    assert_int_equal(first_event(&p, x0, 5, &ev), SS_OK);
    assert_false(ev.grazing);
    assert_true(ev.t < 1 && ev.t > 0.99);
}

/* Stick, absolute (alpha, alpha', t, 1) with theta frozen at 0 (eq. (15)). */
static void stick_matrix(const ss_params *p, double M[16])
{
    double JT = p->J_T, W0 = p->Omega_0;
    double m[16] = {
        0, 1, 0, 0,
        -(p->kappa_i + p->k) / JT, -(p->kappa_p + p->beta_v) / JT,
        p->kappa_i * W0 / JT, p->kappa_p * W0 / JT,
        0, 0, 0, 1,
        0, 0, 0, 0};
    memcpy(M, m, sizeof m);
}

/* Start in stick such that u reaches max W S_f (1 - m) at t = TS with u' = 0;
 * theta frozen at 0.  (TS = 0.5: going back further, GSL's expm error in
 * the construction exceeds the grazing tolerance.) */
#define TS 0.5
static void stick_tangency_start(const ss_params *p, double m, double x0[4])
{
    double M[16], z0[4];
    stick_matrix(p, M);
    double zs[4] = {p->W * p->S_f * (1 - m) / p->k, 0, TS, 1};
    expm_apply(4, M, -TS, zs, z0);
    for (int i = 0; i < (m >= 0 ? 1000 : 900); i++) {
        double z[4];
        expm_apply(4, M, i * 1e-3 * TS, z0, z);
        assert_true(fabs(p->k * z[0]) < p->W * p->S_f);
    }
    x0[0] = z0[0];
    x0[1] = z0[1];
    x0[2] = x0[3] = 0;
}

static void stick_grazing(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p); /* beta_v = 0: u = k alpha, u'' = k alpha'' < 0 */
    double x0[4];
    ss_event ev;
    stick_tangency_start(&p, 0, x0);
    assert_int_equal(first_event(&p, x0, 5, &ev), SS_OK);
    assert_int_equal(ev.from, SS_STICK);
    assert_int_equal(ev.to, SS_SLIP_POS);
    assert_true(ev.grazing);
    assert_true(fabs(ev.t - TS) < 1e-6);
    stick_tangency_start(&p, 1e-6, x0); /* stays stuck past TS */
    assert_int_equal(first_event(&p, x0, 10, &ev), SS_OK);
    assert_true(ev.t > TS + 0.1 && !ev.grazing);
    stick_tangency_start(&p, -1e-6, x0); /* releases just before */
    assert_int_equal(first_event(&p, x0, 10, &ev), SS_OK);
    /* u peaks 0.01 N m above W S_f with u'' = k alpha'' = -702 N m/s^2:
     * crossing sqrt(2 * 0.01 / 702) = 5.3e-3 s early */
    assert_true(ev.t < TS && ev.t > TS - 0.02 && !ev.grazing);
}

/* Events piling up at one instant end with SS_ECASCADE, time and state. */
static void cascade_is_named(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    double x0[4] = {0, 0, 0, 0};
    ss_piecewise_reset(pw, 2.5, x0, NULL);
    ss_error e;
    int st = SS_OK, i;
    for (i = 0; i < 100 && st == SS_OK; i++) {
        ss_event ev = {.t = 2.5, .from = ss_piecewise_phase(pw),
                       .to = (i % 2) ? SS_STICK : SS_SLIP_POS, .x = {0, 0, 0, 0}};
        st = ss_piecewise_apply(pw, &ev, &e);
    }
    assert_int_equal(st, SS_ECASCADE);
    assert_true(i < 100);
    assert_non_null(strstr(e.message, "t = 2.5"));
    ss_piecewise_free(pw);
}

/* g'' = -1 up to T1, then +1 (|g''| <= m2 = 1 everywhere): from g(0) = 1e-3,
 * g'(0) = 1 the safe step is hL = 1 + sqrt(1.002); g dips just below zero on
 * about [2.25, 2.63] and is positive again, rising for good, well before
 * 1.4 hL.  Only a starting slope > 0 allows a dip this short: with g' = 0
 * a dip cannot start and end within sqrt 2 hL. */
#define DIP_T1 1.72
static void dip_event(const void *ctx, double s, event_value *v)
{
    (void)ctx;
    double g1 = 1e-3 + DIP_T1 - DIP_T1 * DIP_T1 / 2, d1 = 1 - DIP_T1;
    if (s < DIP_T1) {
        v->g = 1e-3 + s - s * s / 2;
        v->dg = 1 - s;
        v->d2g = -1;
    } else {
        double h = s - DIP_T1;
        v->g = g1 + d1 * h + h * h / 2;
        v->dg = d1 + h;
        v->d2g = 1;
    }
    v->m2 = 1;
    v->d3g = NAN; /* (g'' jumps at DIP_T1) */
    v->m3 = v->m4 = INFINITY;
    v->scale = 1;
}

static void narrow_dip(void **state)
{
    (void)state;
    double g1 = 1e-3 + DIP_T1 - DIP_T1 * DIP_T1 / 2, d1 = 1 - DIP_T1;
    double root = DIP_T1 + (-d1 - sqrt(d1 * d1 - 2 * g1)); /* first root */
    locate_result r;
    ss_piecewise_stats st = {0};
    ss_error e = {0, ""};
    assert_int_equal(ss__locate_first_root(dip_event, NULL, 1, 100, 0, 1e-12,
                                           &r, &st, &e), SS_OK);
    assert_true(r.found);
    if (fabs(r.s - root) > 1e-10)
        fail_msg("root %.17g, expected %.17g", r.s, root);
}

/* g = cos(om s) - c with its exact derivatives and the sharp bounds
 * m_n = om^n: the first root acos(c) / om must come out within the
 * tolerance asked for, at every tolerance, on the fourth-order certificate
 * (d3g known) and on the second-order one (d3g = NaN).  (A certificate
 * that charged m4 a hundredth of its due fails here.) */
typedef struct cos_ctx {
    double om, c;
    int third;  /* 1: d3g known */
    double phi; /* g = cos(om s + phi) - c (narrow_dips_at_every_order) */
} cos_ctx;

static void cos_event(const void *vc, double s, event_value *v)
{
    const cos_ctx *q = vc;
    double w = q->om, x = w * s + q->phi, cs = cos(x), sn = sin(x);
    v->g = cs - q->c;
    v->dg = -w * sn;
    v->d2g = -w * w * cs;
    v->d3g = q->third ? w * w * w * sn : NAN;
    v->m2 = w * w;
    v->m3 = q->third ? w * w * w : INFINITY;
    v->m4 = q->third ? w * w * w * w : INFINITY;
    v->scale = 1 + fabs(q->c);
}

static void certified_at_every_tolerance(void **state)
{
    (void)state;
    const double oms[] = {0.3, 1.55, 40}, cs[] = {-0.9, 0.2, 0.97};
    for (int third = 0; third < 2; third++)
        for (size_t i = 0; i < 3; i++)
            for (size_t j = 0; j < 3; j++) {
                cos_ctx q = {oms[i], cs[j], third, 0};
                double root = acos(q.c) / q.om, worst = 0;
                for (double rtol = 1e-2; rtol > 1e-15; rtol *= 0.1) {
                    locate_result r;
                    ss_piecewise_stats st = {0};
                    ss_error e = {0, ""};
                    assert_int_equal(ss__locate_first_root(cos_event, &q, 1,
                                                           1e3, 0, rtol, &r,
                                                           &st, &e), SS_OK);
                    assert_true(r.found);
                    double err = fabs(r.s - root) / root;
                    worst = fmax(worst, err / fmax(rtol, 4 * DBL_EPSILON));
                    if (err > fmax(rtol, 4 * DBL_EPSILON))
                        fail_msg("om %g c %g rtol %g: root %.17g, exact "
                                 "%.17g", q.om, q.c, rtol, r.s, root);
                }
                print_message("    om %5g c %5g order %d: worst error "
                              "%.2g of the tolerance\n", q.om, q.c,
                              third ? 4 : 2, worst);
            }
}

/* g = cos(om s + phi) - c, c = gap - 1 just above -1 (cos_event): a dip
 * below zero of width about 2 sqrt(2 gap) / om before g rises again,
 * which a step or a bracket past what its bound proves would skip.  With
 * the sharp bounds m_n = om^n, on the fourth-order certificate (d3g
 * known) and on the second-order one, the first root (acos(c) - phi) / om
 * must come out, to the tolerance.  (Safe steps half as long again as the lower bound's
 * root fail here and in two_modes_against_sampling.) */
static void narrow_dips_at_every_order(void **state)
{
    (void)state;
    const double oms[] = {0.5, 1.55, 30}, phis[] = {0, 0.3, -0.4, 1.2};
    const double gaps[] = {1e-3, 1e-6, 1e-9, 1e-12};
    for (int third = 0; third < 2; third++)
        for (size_t i = 0; i < 3; i++)
            for (size_t j = 0; j < 4; j++)
                for (size_t k = 0; k < 4; k++) {
                    cos_ctx q = {oms[i], gaps[k] - 1, third, phis[j]};
                    double root = (acos(q.c) - q.phi) / q.om;
                    locate_result r;
                    ss_piecewise_stats st = {0};
                    ss_error e = {0, ""};
                    assert_int_equal(ss__locate_first_root(cos_event, &q,
                                                           1, 1e3, 0, 1e-12,
                                                           &r, &st, &e),
                                     SS_OK);
                    assert_true(r.found);
                    /* a root near the double root is known to
                     * sqrt(tau / m2) only, the tangency's scale */
                    double tol = fmax(1e-12 * root, 1e-7 / q.om);
                    if (fabs(r.s - root) > tol)
                        fail_msg("om %g phi %g gap %g order %d: root "
                                 "%.17g, first root %.17g", q.om, q.phi,
                                 gaps[k], third ? 4 : 2, r.s, root);
                }
}

/* A slip phase's shape: g = c + sum_j A_j e^{sig_j s} cos(om_j s + phi_j)
 * over two modes, with its exact derivatives and the decaying bounds
 * m_n = sum_j A_j |lambda_j|^n e^{sig_j s} (the ones slip_event gives).
 * Random cases against an independent reference: sampling at a hundredth
 * of the fastest period, then bisection on the first sign change.  Cases
 * whose sampled values come within m2 h^2 / 8 of zero while falling (a
 * dip between samples the reference itself could miss) are skipped. */
typedef struct two_modes {
    double c, A[2], sig[2], om[2], phi[2];
} two_modes;

static void two_modes_event(const void *vc, double s, event_value *v)
{
    const two_modes *q = vc;
    double d[4] = {q->c, 0, 0, 0}, m[5] = {0, 0, 0, 0, 0};
    for (int j = 0; j < 2; j++) {
        /* Re(A e^{i phi} lambda^n e^{lambda s}) */
        double complex l = q->sig[j] + I * q->om[j];
        double complex t = q->A[j] * cexp(I * q->phi[j] + l * s);
        double an = q->A[j] * exp(q->sig[j] * s), la = cabs(l);
        for (int n = 0; n < 5; n++, t *= l, an *= la) {
            if (n < 4)
                d[n] += creal(t);
            m[n] += an;
        }
    }
    v->g = d[0];
    v->dg = d[1];
    v->d2g = d[2];
    v->d3g = d[3];
    v->m2 = m[2];
    v->m3 = m[3];
    v->m4 = m[4];
    v->scale = fabs(q->c) + m[0];
}

static void two_modes_event_second(const void *vc, double s, event_value *v)
{
    two_modes_event(vc, s, v);
    v->d3g = NAN;
    v->m3 = v->m4 = INFINITY;
}

/* Amplitudes 0.1-10, decay rates 0-0.3, frequencies 0.2-3.2, any phases,
 * and the constant that puts g(0) above zero by 5-105 % of the
 * amplitudes. */
static two_modes random_two_modes(unsigned long long *seed)
{
    two_modes q;
    for (int j = 0; j < 2; j++) {
        q.A[j] = 0.1 + 10 * rng_uniform(seed);
        q.sig[j] = -0.3 * rng_uniform(seed) * rng_uniform(seed);
        q.om[j] = 0.2 + 3 * rng_uniform(seed);
        q.phi[j] = 6.283185307179586 * rng_uniform(seed);
    }
    event_value v;
    q.c = 0;
    two_modes_event(&q, 0, &v);
    q.c = -v.g + (q.A[0] + q.A[1]) * (0.05 + rng_uniform(seed));
    return q;
}

/* The reference: the first sign change on a grid of a hundredth of the
 * fastest period, bisected to rounding; 0 if none up to s = 60 or if a
 * falling sample comes within m2 h^2 / 8 of zero (between samples g can
 * dip that far below them: a root the grid could miss). */
static int first_root_by_sampling(const two_modes *q, double *root)
{
    double h = 0.01 * 6.283185307179586 / fmax(q->om[0], q->om[1]);
    double lo = -1, hi = -1, gmin = INFINITY;
    event_value v0;
    two_modes_event(q, 0, &v0);
    double gprev = v0.g;
    for (int i = 1; i * h < 60; i++) {
        event_value v;
        two_modes_event(q, i * h, &v);
        if (v.g <= 0) {
            lo = (i - 1) * h;
            hi = i * h;
            break;
        }
        if (v.g < gprev)
            gmin = fmin(gmin, v.g);
        gprev = v.g;
    }
    if (lo < 0 || gmin < 0.125 * v0.m2 * h * h)
        return 0;
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; i++) {
        double mid = 0.5 * (lo + hi);
        event_value v;
        two_modes_event(q, mid, &v);
        *(v.g > 0 ? &lo : &hi) = mid;
    }
    *root = hi;
    return 1;
}

static void two_modes_against_sampling(void **state)
{
    (void)state;
    unsigned long long seed = 12345;
    int checked = 0;
    for (int n = 0; n < 3000; n++) {
        two_modes q = random_two_modes(&seed);
        double hi;
        if (!first_root_by_sampling(&q, &hi))
            continue; /* no root within 60, or an ambiguous dip */
        for (int third = 0; third < 2; third++) {
            two_modes qq = q;
            locate_result r;
            ss_piecewise_stats st = {0};
            ss_error e = {0, ""};
            event_eval_fn f = two_modes_event;
            if (!third)
                f = two_modes_event_second;
            assert_int_equal(ss__locate_first_root(f, &qq, 1, 100, 0, 1e-13,
                                                   &r, &st, &e), SS_OK);
            assert_true(r.found);
            if (fabs(r.s - hi) > 1e-9 * (1 + hi))
                fail_msg("case %d order %d: root %.17g, first root %.17g",
                         n, third ? 4 : 2, r.s, hi);
        }
        checked++;
    }
    print_message("    %d of 3000 random cases had a clear first root\n",
                  checked);
    assert_true(checked > 1000);
}

/* A long horizon: 2000 s of slip-stick (about 280 cycles) against the
 * reference; the closed form neither drifts nor overflows. */
static void long_horizon(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    double x0[4] = {0, 0, 0, 0}, xr[4], x[4];
    size_t nref;
    static ref_event re[2000];
    assert_int_equal(ref_simulate(&p, 0, 0, x0, 2000, 1e-12, re, 2000, &nref,
                                  xr), 0);
    assert_true(nref < 2000);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    ss_piecewise_reset(pw, 0, x0, NULL);
    assert_int_equal(ss_piecewise_run(pw, 2000, NULL, NULL, NULL), SS_OK);
    assert_int_equal(ss_piecewise_state(pw, 2000, x), SS_OK);
    ss_piecewise_stats st;
    ss_piecewise_get_stats(pw, &st);
    assert_int_equal(st.events, nref);
    assert_true(nref > 100);
    for (int j = 0; j < 4; j++) {
        double err = fabs(x[j] - xr[j]) / fmax(1, fabs(xr[j]));
        if (err > 1e-8)
            fail_msg("x[%d] = %.17g, reference %.17g", j, x[j], xr[j]);
    }
    print_message("    %zu events; %.1f safe steps and %.1f polishing "
                  "iterations per event\n", nref,
                  (double)st.safe_steps / st.events,
                  (double)st.root_iters / st.events);
    ss_piecewise_free(pw);
}

/* A bit with J_T = 3.3 kg m^2 against J_B = 7.5e4 kg m^2 and kappa_p =
 * 7.5e4 N m s (a random parameter set, static rule): released after
 * 1.4e-10 s, the slip+ starts with theta'' = (u - W C_f) / J_B ~ 1e-5
 * rad/s^2, so theta_dot stays below eps Omega_0 = 1.4e-14 rad/s for the
 * locator's first steps (of 3e-10 s, set by the fast mode at -2.4e4 /s).
 * Judged against the rounding of Omega_0 rather than of the change since
 * the phase start, that rise was a root within rounding, a grazing end of
 * slip, and six such events followed at once; the reference, in absolute
 * coordinates, has the release alone. */
static void slow_rise_from_rest(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "slow_rise_from_rest");
    double x0[4] = {0, 0, 0, 0}, xr[4], x[4];
    static ref_event re[16];
    size_t nref;
    assert_int_equal(ref_simulate(&p, 1, 0, x0, 50, 1e-12, re, 16, &nref,
                                  xr), 0);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_STATIC, NULL);
    assert_non_null(pw);
    ss_piecewise_reset(pw, 0, x0, NULL);
    ss_event ev;
    assert_int_equal(ss_piecewise_find_event(pw, 50, &ev, NULL), SS_OK);
    assert_int_equal(ev.to, SS_SLIP_POS);
    assert_true(fabs(ev.t - re[0].t) < 1e-6 * re[0].t);
    assert_int_equal(ss_piecewise_run(pw, 50, NULL, NULL, NULL), SS_OK);
    ss_piecewise_stats st;
    ss_piecewise_get_stats(pw, &st);
    assert_int_equal(nref, 1);
    assert_int_equal(st.events, nref);
    assert_int_equal(ss_piecewise_state(pw, 50, x), SS_OK);
    for (int j = 0; j < 4; j++) {
        double err = fabs(x[j] - xr[j]) / fmax(1, fabs(xr[j]));
        if (err > 1e-8)
            fail_msg("x[%d] = %.17g, reference %.17g", j, x[j], xr[j]);
    }
    ss_piecewise_free(pw);
}

typedef struct last_event {
    ss_event ev;
    size_t n;
} last_event;

static int keep_last(const ss_piecewise *pw, const ss_event *ev, double t,
                     void *ctx)
{
    (void)pw;
    (void)t;
    last_event *l = ctx;
    if (ev) {
        l->ev = *ev;
        l->n++;
    }
    return 0;
}

/* Two nearly undamped slip modes (sigma = -3e-6 and -6e-10 /s; a random
 * parameter set, static rule): after t = 29258 s the slip+ never ends
 * within 4e5 s, and no proof says so before sigma has acted, so the search
 * steps through the oscillations to the horizon, 1.3e5 safe steps; with a
 * budget of 1e5 the run stopped at t = 332767 s with "event search
 * exhausted".  The state at 4e5 s against GSL's matrix exponential of the
 * slip from the last event. */
static void long_nearly_undamped_slip(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "long_nearly_undamped_slip");
    const double T = 4e5;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_STATIC, NULL);
    assert_non_null(pw);
    double x0[4] = {0, 0, 0, 0}, x[4];
    ss_piecewise_reset(pw, 0, x0, NULL);
    last_event l = {.n = 0};
    ss_error e;
    int st = ss_piecewise_run(pw, T, keep_last, &l, &e);
    if (st != SS_OK)
        fail_msg("%s: %s", ss_status_name(st), e.message);
    assert_int_equal(ss_piecewise_state(pw, T, x), SS_OK);
    ss_piecewise_stats stats;
    ss_piecewise_get_stats(pw, &stats);
    print_message("    %zu events, the last at %.6f s (%s); %lu safe steps\n",
                  l.n, l.ev.t, ss_phase_name(l.ev.to), stats.safe_steps);
    assert_int_equal(l.ev.to, SS_SLIP_POS);
    assert_true(l.ev.t < 3e4 && stats.safe_steps > 100000);
    /* the slip from the last event, in deviations, by expm */
    double M[25], W0 = p.Omega_0, te = l.ev.t, y0[5], y[5];
    slip_plus_matrix(&p, M);
    y0[0] = l.ev.x[0] - W0 * te;
    y0[1] = l.ev.x[1] - W0;
    y0[2] = l.ev.x[2] - W0 * te;
    y0[3] = l.ev.x[3] - W0;
    y0[4] = 1;
    expm_apply(5, M, T - te, y0, y);
    double xr[4] = {y[0] + W0 * T, y[1] + W0, y[2] + W0 * T, y[3] + W0}, d = 0;
    for (int j = 0; j < 4; j++)
        d = fmax(d, fabs(x[j] - xr[j]) / fmax(1, fabs(xr[j])));
    print_message("    state at %.0f s against expm: %.2e\n", T, d);
    assert_true(d < 1e-6);
    ss_piecewise_free(pw);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(slip_grazing),
        cmocka_unit_test(stick_grazing),
        cmocka_unit_test(cascade_is_named),
        cmocka_unit_test(long_horizon),
        cmocka_unit_test(slow_rise_from_rest),
        cmocka_unit_test(long_nearly_undamped_slip),
        cmocka_unit_test(narrow_dip),
        cmocka_unit_test(certified_at_every_tolerance),
        cmocka_unit_test(narrow_dips_at_every_order),
        cmocka_unit_test(two_modes_against_sampling),
    };
    return cmocka_run_group_tests_name("events", tests, NULL, NULL);
}
