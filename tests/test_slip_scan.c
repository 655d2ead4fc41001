/* test_slip_scan.c: the slip's root-free scan (src/slip_scan.c) against
 * an independent method: the first root of the same function located in
 * long double by dense sampling and bisection on cexpl.  The scan must
 * never hand the locator a start past a root, on random two-mode slips
 * with dips placed at every depth from 1e-3 of the function's scale down
 * to a tangency and just below it; and it must go somewhere: on slips that
 * rise and fall once, most of the way to their end.  Last, the scan must
 * not change the solution: a slip-stick run and random runs give the same
 * events with the scan as without it.  And the event's state, which the
 * slip and the stick take from the polish's last evaluation by a short
 * series, must be the state evaluated at the event time.
 *
 * Public API (stickslip.h): scan_covers_a_single_slip,
 * event_state_as_a_direct_evaluation.  Internal (piecewise_impl.h):
 * scan_stops_before_every_root and scan_value_bounds_the_event_function
 * (the scan on synthetic slips: ss__slip_scan on a basis and inputs made
 * by the engine's constructors), same_events_without_the_scan (the scan
 * switched off, ss__piecewise_set_scan, which is not public). */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "stickslip/stickslip.h"
#include "piecewise_impl.h"
#include "support/rng.h"
#include "support/fixtures.h"

/* A synthetic slip: G(s) = sigma (g0 + sum_j Re(v_j (e^{lambda_j s} - 1))). */
typedef struct slip_case {
    slip_basis b;
    slip_scan_in in;
} slip_case;

static long double complex cexp_l(double complex l, long double s)
{
    long double complex z = (long double)creal(l) * s
                            + I * ((long double)cimag(l) * s);
    return cexpl(z);
}

static long double g_exact(const slip_case *c, long double s)
{
    long double g = c->in.g0;
    for (int j = 0; j < c->b.nm; j++) {
        double complex l = CMPLX(c->b.sig[j], c->b.om[j]);
        long double complex e = cexp_l(l, s) - 1;
        long double complex v = (long double)creal(c->in.v[j])
                                + I * (long double)cimag(c->in.v[j]);
        g += creall(v * e);
    }
    return c->in.sigma * g;
}

static long double dg_exact(const slip_case *c, long double s)
{
    long double d = 0;
    for (int j = 0; j < c->b.nm; j++) {
        double complex l = CMPLX(c->b.sig[j], c->b.om[j]);
        long double complex e = cexp_l(l, s);
        long double complex vl = (long double)creal(c->in.vl[0][j])
                                 + I * (long double)cimag(c->in.vl[0][j]);
        d += creall(vl * e);
    }
    return c->in.sigma * d;
}

/* The first root of G in (0, T], or T + 1 where none: G sampled at 2^-4
 * of 1 / max |lambda|, the first bracket bisected.  A root pair between
 * two positive samples (a dip barely below zero) is not seen; the test
 * places its dips itself and checks against their minimum as well. */
static long double first_root(const slip_case *c, long double T)
{
    long double h = 1.0L / 16 / c->b.lam_max;
    for (long double s = h; s <= T; s += h)
        if (g_exact(c, s) <= 0) {
            long double a = s - h, b = s;
            for (int k = 0; k < 80; k++) {
                long double m = 0.5L * (a + b);
                if (g_exact(c, m) > 0)
                    a = m;
                else
                    b = m;
            }
            return b;
        }
    return T + 1;
}

/* The minimum of G near s (G' < 0 before it, > 0 after), by bisection
 * on G' over [s - h, s + h]. */
static long double refine_minimum(const slip_case *c, long double s,
                                  long double h)
{
    long double a = s - h, b = s + h;
    if (!(dg_exact(c, a) < 0 && dg_exact(c, b) > 0))
        return s;
    for (int k = 0; k < 80; k++) {
        long double m = 0.5L * (a + b);
        if (dg_exact(c, m) < 0)
            a = m;
        else
            b = m;
    }
    return 0.5L * (a + b);
}

/* The basis and the scan's inputs by the engine's own constructors
 * (ss__slip_mode_keep, ss__slip_g_term, ss__slip_scan_in_set), as
 * slip_basis.c and a slip's start build them: modes lambda_j = sig_j + i
 * om_j (om_j > 0: each stands for a conjugate pair), weights v_j. */
static void make_case(slip_case *c, int nm, const double sig[2],
                      const double om[2], const double complex v[2],
                      double g0, int sigma)
{
    memset(c, 0, sizeof *c);
    slip_basis *b = &c->b;
    for (int j = 0; j < nm; j++)
        ss__slip_mode_keep(b, j, CMPLX(sig[j], om[j]), 1);
    b->modal = 1; /* (the scan uses no V) */
    ss__slip_scan_init(b);
    slip_g_terms t;
    memset(&t, 0, sizeof t);
    for (int j = 0; j < nm; j++)
        ss__slip_g_term(b, j, v[j], &t);
    /* m2e: no energy's bound, the modal bounds alone */
    ss__slip_scan_in_set(b, sigma, g0, INFINITY, v, &t, &c->in);
}

/* A mode's weight: modulus log-uniform on [0.1, 10], phase uniform; and
 * the slip's direction. */
static double complex random_weight(unsigned long long *rng)
{
    double a = rng_log_uniform(rng, 0.1, 10.0);
    double ph = 6.283185307179586 * rng_uniform(rng);
    return CMPLX(a * cos(ph), a * sin(ph));
}

static int random_sign(unsigned long long *rng)
{
    return rng_uniform(rng) < 0.5 ? 1 : -1;
}

/* Random slips that start at G = 0 rising, with their constant shifted so
 * that G's lowest interior minimum sits at depth `depth` (times the scale
 * sum |v|) above zero, or below it; the scan's point must precede the
 * first root. */
static void scan_stops_before_every_root(void **state)
{
    (void)state;
    unsigned long long rng = 20261214;
    /* shallow dips, tangencies, and (the last) crossings of some slope,
     * which the scan must stop short of by no more than the last step */
    const double depths[] = {1e-3, 1e-6, 1e-9, 1e-12, 1e-14, 0, -1e-14,
                             -1e-12, -1e-9, -1e-6, -1e-3, -0.03, -0.3};
    int n = 0, far = 0, scanned = 0, tight = 0;
    double worst = 0;
    for (int it = 0; it < 150; it++) {
        int nm = 1 + (it % 2);
        double sig[2], om[2];
        double complex v[2];
        for (int j = 0; j < nm; j++) {
            sig[j] = it % 7 == 0 ? 0 : -rng_log_uniform(&rng, 1e-4, 1.0);
            om[j] = rng_log_uniform(&rng, 0.1, 10.0);
            v[j] = random_weight(&rng);
        }
        int sigma = random_sign(&rng);
        /* g0 = 0: the slip's start on theta_dot = 0 */
        slip_case c;
        make_case(&c, nm, sig, om, v, 0, sigma);
        if (!(c.b.scan_h > 0))
            continue;
        /* G must rise at the start; else flip the modes' sign */
        if (sigma * c.in.dg0 <= 0) {
            for (int j = 0; j < nm; j++)
                v[j] = -v[j];
            make_case(&c, nm, sig, om, v, 0, sigma);
        }
        double T = 260 * c.b.scan_h; /* (SCAN_MAX points at most) */
        /* the lowest sampled minimum of G past its first rise */
        long double h = 1.0L / 16 / c.b.lam_max, gmin = INFINITY, smin = 0;
        int rising = 1;
        long double prev = 0;
        for (long double s = h; s <= T; s += h) {
            long double g = g_exact(&c, s);
            if (g < prev)
                rising = 0;
            if (!rising && g < gmin) {
                gmin = g;
                smin = s;
            }
            prev = g;
        }
        if (!(gmin < INFINITY))
            continue;
        smin = refine_minimum(&c, smin, h);
        gmin = g_exact(&c, smin);
        for (size_t k = 0; k < sizeof depths / sizeof *depths; k++) {
            slip_case d = c;
            /* shift the constant: G -> G + sigma shift, so that G(smin)
             * is at the depth wanted; G(0) > 0 then for a positive shift,
             * as a slip that starts off its event */
            double shift = (double)(depths[k] * c.in.va - gmin);
            d.in.g0 = c.in.g0 + sigma * shift;
            if (sigma * d.in.g0 < 0)
                continue; /* starts past its event: not a scan's case */
            unsigned long pts;
            event_value at;
            double s = ss__slip_scan(&d.b, &d.in, T, &pts, &at);
            /* no root up to the scan's point: none sampled, and for a
             * dip at or below zero, the dip's minimum beyond it */
            long double r = first_root(&d, s);
            if (depths[k] <= 0 && smin < r)
                r = smin; /* G(smin) <= 0: a root at or before it */
            n++;
            scanned += pts > 0;
            if (r <= s + 1)
                worst = fmax(worst, (double)(s / r));
            if (!(s < r))
                fail_msg("case %d depth %g: scan reached %.17g past the "
                         "first root %.17Lg (minimum at %.17Lg)", it,
                         depths[k], s, r, smin);
            if (depths[k] == 1e-3 && s > 0.5 * (double)smin)
                far++;
        }
        /* Crossings placed against the grid: the slip's first root moved,
         * by the constant, to just before a grid point s_j, so that G(s_j)
         * = -delta sum |v|: the check at s_{j-1} must fail, however
         * little G is below zero at s_j. */
        long double r0 = first_root(&c, T);
        if (r0 > T)
            continue;
        double sj = ceil((double)r0 / c.b.scan_h) * c.b.scan_h;
        long double gj = g_exact(&c, sj);
        for (int e = 4; e <= 12 && gj < 0; e += 4) {
            slip_case d = c;
            d.in.g0 = c.in.g0 + sigma * (double)(-gj - pow(10, -e) * c.in.va);
            unsigned long pts;
            event_value at;
            double s = ss__slip_scan(&d.b, &d.in, T, &pts, &at);
            long double r = first_root(&d, sj);
            if (r > sj)
                r = sj; /* G(s_j) < 0: a root before it, unsampled */
            tight++;
            if (!(s < r))
                fail_msg("case %d, G = -1e-%d at the grid point %.17g: "
                         "scan reached %.17g past the root %.17Lg", it, e,
                         sj, s, r);
        }
    }
    printf("  %d scans, %d went past their start, %d of the shallow dips' "
           "scans past half-way to the dip; largest s / root %.6f; %d "
           "crossings against the grid\n", n, scanned, far, worst, tight);
    assert_true(n > 900 && tight > 200);
    assert_true(scanned > n / 2);
    assert_true(far > 30);
}

/* The value the scan hands the locator at its last point s_i: A and B,
 * G(s_i) and G'(s_i) less the rounding of the modal sums (64 eps of their
 * terms) and the recurrence's error (i 32 eps sum |v|, argued in
 * slip_scan.c), are lower bounds, on which the locator's first safe step
 * rests.  Checked against G and G' in long double on the longest
 * recurrences the scan runs: undamped and barely damped modes (the
 * exponentials of modulus 1 over all 256 points), of frequencies over
 * three decades, kept far from their event (G >= sum |v| / 2 throughout).
 * The computed value's distance from the exact one, its recurrence's
 * error, is printed against the recurrence's budget. */
static void scan_value_bounds_the_event_function(void **state)
{
    (void)state;
    unsigned long long rng = 20261215;
    int n = 0, full = 0;
    double worst = 0, worst1 = 0;
    for (int it = 0; it < 400; it++) {
        int nm = 1 + (it % 2);
        double sig[2], om[2];
        double complex v[2];
        for (int j = 0; j < nm; j++) {
            om[j] = rng_log_uniform(&rng, 0.1, 100.0);
            sig[j] = it % 3 == 0 ? 0
                                 : -om[j] * rng_log_uniform(&rng, 1e-7, 1e-3);
            v[j] = random_weight(&rng);
        }
        int sigma = random_sign(&rng);
        slip_case c;
        make_case(&c, nm, sig, om, v, 0, sigma);
        if (!(c.b.scan_h > 0))
            continue;
        c.in.g0 = sigma * 2.5 * c.in.va; /* G >= 0.5 sum |v| */
        unsigned long pts;
        event_value at;
        double s = ss__slip_scan(&c.b, &c.in, 300 * c.b.scan_h, &pts, &at);
        if (isnan(at.g))
            continue; /* no scan: its first step would not pay */
        n++;
        full += pts == 256;
        long double G = g_exact(&c, s), G1 = dg_exact(&c, s);
        double A = sigma * at.g, B = sigma * at.dg;
        if (!(A <= G) || !(B <= G1))
            fail_msg("case %d, %lu points: the handed G %.17g, G' %.17g "
                     "exceed the exact %.17Lg, %.17Lg", it, pts, A, B, G,
                     G1);
        /* the computed sums before the budgets came off */
        double tr = SS_ROUNDING * DBL_EPSILON;
        double rec = pts * SS_SCAN_STEP_ERR * c.in.va;
        double rec1 = pts * SS_SCAN_STEP_ERR * c.in.vla;
        double g = A + tr * (fabs(c.in.g0) + 3 * c.in.va) + rec;
        double d = B + tr * (fabs(c.in.dg0) + 3 * c.in.vla) + rec1;
        worst = fmax(worst, fabs((double)(g - G)) / rec);
        worst1 = fmax(worst1, fabs((double)(d - G1)) / rec1);
    }
    printf("  %d scans (%d of 256 points): the recurrence's error at most "
           "%.3g of its budget in G, %.3g in G'\n", n, full, worst, worst1);
    assert_true(n > 300 && full > n / 2);
}

/* A slip that rises from theta_dot = 0 and falls back once, the shape of
 * every slip of the slip-stick cycle: the scan must cover most of it, or
 * it saves nothing. */
static void scan_covers_a_single_slip(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    ss_error err = {0, ""};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
    assert_non_null(pw);
    double x0[4] = {0, 0, 0, 0};
    assert_int_equal(ss_piecewise_reset(pw, 0, x0, &err), SS_OK);
    assert_int_equal(ss_piecewise_run(pw, 100, NULL, NULL, &err), SS_OK);
    ss_piecewise_stats st;
    ss_piecewise_get_stats(pw, &st);
    printf("  slip-stick, 100 s: %lu events, %lu evaluations, %lu safe "
           "steps, %lu scan points\n", st.events, st.g_evals,
           st.safe_steps, st.scan_points);
    /* ten slips of about 7 s at h = 0.7 / 1.55 s: some 150 points, and
     * the locator's safe steps nearly gone (29 without the scan) */
    assert_true(st.scan_points > 100);
    assert_true(st.safe_steps < st.events / 4);
    ss_piecewise_free(pw);
}

/* Run it = 0 is the slip-stick case (kappa_p = 50, kappa_i = 750); the
 * others draw the controller, the damping, Omega_0 and (vary_w) W. */
static void random_run_params(ss_params *p, unsigned long long *rng, int it,
                              int vary_w)
{
    if (it == 0) {
        fixture_controller(p);
        return;
    }
    ss_params_default(p);
    p->kappa_p = rng_log_uniform(rng, 1, 1e3);
    p->kappa_i = rng_log_uniform(rng, 10, 1e4);
    p->beta_v = rng_uniform(rng) < 0.3 ? 0 : rng_log_uniform(rng, 1e-2, 1e3);
    p->Omega_0 = rng_log_uniform(rng, 0.5, 20);
    if (vary_w)
        p->W = rng_log_uniform(rng, 1e4, 1e6);
}

/* The same events with and without the scan: the scan only moves the
 * locator's start. */
static void same_events_without_the_scan(void **state)
{
    (void)state;
    unsigned long long rng = 7707;
    int runs = 0, events = 0;
    double worst = 0;
    for (int it = 0; it < 200; it++) {
        ss_params p;
        random_run_params(&p, &rng, it, 1);
        ss_error err = {0, ""};
        ss_piecewise *a = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
        ss_piecewise *b = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
        assert_non_null(a);
        assert_non_null(b);
        ss__piecewise_set_scan(b, SS_SLIP_SCAN_OFF);
        double x0[4] = {0, 0, 0, 0};
        ss_piecewise_reset(a, 0, x0, &err);
        ss_piecewise_reset(b, 0, x0, &err);
        for (int k = 0; k < 40; k++) {
            ss_event ea, eb;
            int sa = ss_piecewise_find_event(a, 200, &ea, &err);
            int sb = ss_piecewise_find_event(b, 200, &eb, &err);
            assert_int_equal(sa, sb);
            if (sa != SS_OK)
                break;
            assert_int_equal(ea.from, eb.from);
            assert_int_equal(ea.to, eb.to);
            double d = fabs(ea.t - eb.t) / ea.t;
            worst = fmax(worst, d);
            if (d > 1e-12)
                fail_msg("run %d event %d: t = %.17g with the scan, %.17g "
                         "without", it, k, ea.t, eb.t);
            events++;
            /* both go on from the same event */
            assert_int_equal(ss_piecewise_apply(a, &ea, &err), SS_OK);
            assert_int_equal(ss_piecewise_apply(b, &ea, &err), SS_OK);
        }
        runs++;
        ss_piecewise_free(a);
        ss_piecewise_free(b);
    }
    printf("  %d runs, %d events: largest relative difference of the event "
           "times %.3g\n", runs, events, worst);
    assert_true(events > 1000);
}

/* The event's state, from the polish's last evaluation by a short series
 * (piecewise.c, slip_deviation_near), against the state evaluated at the
 * event time itself (ss_piecewise_state: libmvec's exponentials at t),
 * over random runs. */
static void event_state_as_a_direct_evaluation(void **state)
{
    (void)state;
    unsigned long long rng = 4242;
    int events = 0;
    double worst = 0;
    for (int it = 0; it < 200; it++) {
        ss_params p;
        random_run_params(&p, &rng, it, 0);
        ss_error err = {0, ""};
        ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
        assert_non_null(pw);
        /* a loose tolerance: the polish's last step, and so the series'
         * argument, is then at its longest */
        ss_piecewise_set_event_tol(pw, it % 2 ? 1e-2 : 1e-12);
        double x0[4] = {0, 0, 0, 0};
        ss_piecewise_reset(pw, 0, x0, &err);
        for (int k = 0; k < 40; k++) {
            ss_event ev;
            if (ss_piecewise_find_event(pw, 200, &ev, &err) != SS_OK)
                break;
            double x[4];
            assert_int_equal(ss_piecewise_state(pw, ev.t, x), SS_OK);
            /* the deviations' scale: the state's change in the phase */
            double sc = fabs(p.Omega_0) * (1 + ev.t);
            for (int i = 0; i < 3; i++) { /* (x[3] is set to 0 exactly) */
                double e = fabs(ev.x[i] - x[i]) / (sc + fabs(x[i]));
                worst = fmax(worst, e);
                if (e > 16 * DBL_EPSILON)
                    fail_msg("run %d event %d at t = %.17g: component %d "
                             "%.17g, evaluated %.17g", it, k, ev.t, i,
                             ev.x[i], x[i]);
            }
            events++;
            assert_int_equal(ss_piecewise_apply(pw, &ev, &err), SS_OK);
        }
        ss_piecewise_free(pw);
    }
    printf("  %d events: largest difference %.3g of the scale\n", events,
           worst);
    assert_true(events > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(scan_stops_before_every_root),
        cmocka_unit_test(scan_value_bounds_the_event_function),
        cmocka_unit_test(scan_covers_a_single_slip),
        cmocka_unit_test(same_events_without_the_scan),
        cmocka_unit_test(event_state_as_a_direct_evaluation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
