/* test_returnmap.c: the return map at stick onset, its analytic Jacobian
 * against central finite differences, limit cycles against simulation, the
 * multipliers against a finite-difference monodromy, and the map's grazing
 * monitors against references (the continuation's tests, which end
 * branches at those grazings, are test_continuation.c's). */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include <lapacke.h>
#include "stickslip/stickslip.h"
#include "support/cycle_sets.h"
#include "support/ref_discontinuous.h"

/* Section state at the first stick onset after `skip` onsets from rest. */
static void onset(ss_piecewise *pw, int skip, double xs[3])
{
    double x0[4] = {0, 0, 0, 0};
    ss_event ev;
    int seen = 0;
    assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
    while (ss_piecewise_find_event(pw, 1e3, &ev, NULL) == SS_OK) {
        if (ev.to == SS_STICK && ++seen > skip) {
            ss_section_from_state(ss_piecewise_params(pw), ev.t, ev.x, xs);
            return;
        }
        ss_piecewise_apply(pw, &ev, NULL);
    }
    fail_msg("no stick onset");
}

static void fd_jacobian(ss_piecewise *pw, const double x[3], double J[9])
{
    for (int j = 0; j < 3; j++) {
        double h = 1e-6 * (1 + fabs(x[j])), xp[3], xm[3];
        ss_return rp, rm;
        memcpy(xp, x, sizeof xp);
        memcpy(xm, x, sizeof xm);
        xp[j] += h;
        xm[j] -= h;
        assert_int_equal(ss_return_map(pw, xp, 1e3, &rp, NULL, NULL), SS_OK);
        assert_int_equal(ss_return_map(pw, xm, 1e3, &rm, NULL, NULL), SS_OK);
        for (int i = 0; i < 3; i++)
            J[3 * i + j] = (rp.x[i] - rm.x[i]) / (2 * h);
    }
}

static void check_jacobian(const ss_params *p, ss_rule rule, int skip)
{
    ss_piecewise *pw = ss_piecewise_alloc(p, rule, NULL);
    double x[3], DP[9], J[9];
    onset(pw, skip, x);
    ss_return r;
    assert_int_equal(ss_return_map(pw, x, 1e3, &r, DP, NULL), SS_OK);
    fd_jacobian(pw, x, J);
    double worst = 0, nrm = 0;
    for (int i = 0; i < 9; i++) {
        worst = fmax(worst, fabs(DP[i] - J[i]));
        nrm = fmax(nrm, fabs(J[i]));
    }
    print_message("    %d phases; |DP - FD| = %.2e (|DP| %.2f)\n", r.nphases,
                  worst, nrm);
    assert_true(worst <= 1e-6 * (1 + nrm));
    ss_piecewise_free(pw);
}

static void jacobian_against_differences(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0);
    check_jacobian(&p, SS_RULE_PAPER, 0);
    check_jacobian(&p, SS_RULE_PAPER, 5);
    p = fixture_slip_stick(50);
    check_jacobian(&p, SS_RULE_PAPER, 2);
    /* with a reversal in the leg: C_f = 0.02, J_T = 2000 (saltation at
     * slip+ -> slip-; the return comes from slip-) */
    ss_params_default(&p);
    p.J_T = 2000;
    p.C_f = 0.02;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    double x[3];
    onset(pw, 0, x);
    ss_return r;
    assert_int_equal(ss_return_map(pw, x, 1e3, &r, NULL, NULL), SS_OK);
    assert_true(r.nphases >= 3); /* stick slip+ slip- */
    ss_piecewise_free(pw);
    check_jacobian(&p, SS_RULE_PAPER, 3);
    /* two reversals per leg: C_f = 0.01, kappa_p = 50, kappa_i = 750 */
    p = fixture_slip_stick(0);
    p.C_f = 0.01;
    check_jacobian(&p, SS_RULE_PAPER, 2);
}

/* The cycle's period and stick duration equal those of a long simulation,
 * and of the independent rk8pd integrator started on the fixed point. */
static void cycle_against_simulation(void **state)
{
    (void)state;
    ss_params p = fixture_slip_stick(0);
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    double x0[4] = {0, 0, 0, 0};
    ss_orbit o;
    ss_error e;
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 5, 1, 1e3, &o, &e),
                     SS_OK);
    assert_true(o.stable);
    assert_true(o.residual < 1e-11 * 10);
    /* simulate 60 cycles from rest: the last stick onsets are o.period apart */
    static ref_event re[400];
    size_t n;
    assert_int_equal(ref_simulate(&p, 0, 0, x0, 60 * o.period, 1e-12, re, 400,
                                  &n, NULL), 0);
    double last = -1, prev = -1, stick = -1;
    for (size_t i = 0; i < n; i++) {
        if (re[i].to == 0)
            prev = last, last = re[i].t;
        if (re[i].from == 0 && last > 0)
            stick = re[i].t - last;
    }
    print_message("    period %.12f, simulated %.12f; stick %.12f vs %.12f\n",
                  o.period, last - prev, o.stick_duration, stick);
    assert_true(fabs((last - prev) - o.period) < 1e-8 * o.period);
    assert_true(fabs(stick - o.stick_duration) < 1e-8 * o.period);
    /* multipliers: eigenvalues of the finite-difference Jacobian */
    double J[9], wr[3], wi[3], vl[1], vr[1];
    fd_jacobian(pw, o.x, J);
    assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 3, J, 3, wr,
                                   wi, vl, 1, vr, 1), 0);
    for (int i = 0; i < 3; i++) {
        double best = INFINITY;
        for (int j = 0; j < 3; j++)
            best = fmin(best, cabs((o.mult_re[i] + I * o.mult_im[i])
                                   - (wr[j] + I * wi[j])));
        assert_true(best < 1e-6);
        if (o.trivial[i])
            assert_true(hypot(o.mult_re[i], o.mult_im[i]) < 1e-12);
        else
            assert_true(hypot(o.mult_re[i], o.mult_im[i]) < 1);
    }
    ss_piecewise_free(pw);
}

/* A section point where the torque already exceeds W S_f (Newton's
 * iterates and difference quotients reach such points near a cycle whose
 * stick is short): the stick cannot hold, so the bit slips at once, as in
 * the reference started from that state.  (The locator took the stick's
 * event function, negative at the start, for rounding and failed a step
 * later with "changed sign unseen".)  Repeated on one solver, as Newton's
 * loop does. */
static void release_at_once_off_the_section(void **state)
{
    (void)state;
    ss_params p;
    fixture_controller(&p);
    ss_error e;
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &e);
    assert_non_null(pw);
    double ws = p.W * p.S_f;
    for (int sg = -1; sg <= 1; sg += 2) {
        /* u = k (alpha - theta) + beta_v alpha_dot = 1.2 sg W S_f, with
         * alpha_dot well above theta_dot (u' > 0 for sg = +1, the torque
         * falling back through W S_f when sg = -1) */
        double x[3] = {1.2 * sg * ws / p.k, 2.0, 0};
        ss_return r;
        int st = ss_return_map(pw, x, 200, &r, NULL, &e);
        if (st != SS_OK)
            fail_msg("sg %d: %s: %s", sg, ss_status_name(st), e.message);
        assert_true(r.tau == 0);
        assert_int_equal(r.seq[0], SS_STICK);
        assert_int_equal(r.seq[1], sg > 0 ? SS_SLIP_POS : SS_SLIP_NEG);
        double x0[4] = {x[0], x[1], x[2], 0}, xr[3];
        ref_event re[32];
        size_t n;
        assert_int_equal(ref_simulate(&p, 0, 0, x0, r.period + 1, 1e-12, re,
                                      32, &n, NULL), 0);
        size_t k = 0;
        while (k < n && !(re[k].to == 0 && re[k].from != 0))
            k++;
        assert_true(k < n);
        ss_section_from_state(&p, re[k].t, re[k].x, xr);
        print_message("    sg %+d: return after %.15g s (reference %.15g s)\n",
                      sg, r.period, re[k].t);
        assert_true(fabs(r.period - re[k].t) <= 1e-9 * re[k].t);
        for (int i = 0; i < 3; i++)
            assert_true(fabs(r.x[i] - xr[i]) <= 1e-8 * (1 + fabs(xr[i])));
    }
    /* Each evaluation is a trajectory of its own: their zero-length sticks
     * do not add up to an event cascade (they did, after 17 calls on one
     * solver, in Newton's loop), here where nothing between the release
     * and the return would have reset the count. */
    double x[3] = {1.05 * ws / p.k, -10, 0};
    for (int it = 0; it < 100; it++) {
        ss_return r;
        int st = ss_return_map(pw, x, 200, &r, NULL, &e);
        if (st != SS_OK)
            fail_msg("evaluation %d: %s: %s", it, ss_status_name(st),
                     e.message);
        assert_int_equal(r.nphases, 2);
        assert_true(r.tau == 0);
    }
    ss_piecewise_free(pw);
}

/* A period-2 attractor (a random parameter set, static rule): Newton for a
 * cycle of one return cannot converge, and the failure says what the
 * attractor does; with two returns the cycle is found, and the reference
 * from rest ends up alternating between its two stick onsets. */
static void period_two_is_named(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "period_two_is_named");
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_STATIC, NULL);
    double x0[4] = {0, 0, 0, 0};
    ss_orbit o;
    ss_error e;
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 20, 1, 1e3, &o, &e),
                     SS_EMAXITER);
    print_message("    %s\n", e.message);
    assert_non_null(strstr(e.message, "--multiple 2"));
    assert_int_equal(ss_orbit_from_attractor(pw, x0, 20, 2, 1e3, &o, &e),
                     SS_OK);
    assert_true(o.stable);
    /* the reference: stick onsets two apart are o.period apart at the end */
    static ref_event re[400];
    size_t n, k = 0;
    double t[400];
    assert_int_equal(ref_simulate(&p, 1, 0, x0, 40 * o.period, 1e-12, re,
                                  400, &n, NULL), 0);
    for (size_t i = 0; i < n; i++)
        if (re[i].to == 0 && re[i].from != 0)
            t[k++] = re[i].t;
    assert_true(k > 10);
    assert_true(fabs((t[k - 1] - t[k - 3]) - o.period) < 1e-8 * o.period);
    assert_true(fabs((t[k - 1] - t[k - 2]) - (t[k - 2] - t[k - 3]))
                > 1e-3 * o.period); /* two different returns */
    ss_piecewise_free(pw);
}

/* The monitored map's stick margin at a maximum of u 0.6 s before the
 * release, 3e-7 below W S_f, in a stick of 50 s and ten oscillations of u
 * (a random set's cycle, where a continuation stalled unnamed): the 64
 * samples of the phase had missed it (0.15, the maximum before), 16 a
 * period find it; the reference's u, sampled every 0.5 ms over the last
 * second of the stick, has the same maximum. */
static void stick_maximum_near_the_release(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "shoulder");
    p.kappa_i = 59.237797978412353;
    const double x[3] = {36.571012157486884, 3.3287136803421364,
                         44.040578740473755};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_STATIC, NULL);
    ss_return r;
    assert_int_equal(ss_return_map_monitored(pw, x, 1e3, &r, NULL), SS_OK);
    ss_piecewise_free(pw);
    enum { NS = 2001 };
    static double ts[NS], xs[NS][4];
    for (int i = 0; i < NS; i++)
        ts[i] = r.tau - 1.0 + 0.9 * i / (NS - 1);
    double x0[4] = {x[0], x[1], x[2], 0}, umax = -INFINITY;
    assert_int_equal(ref_simulate_samples(&p, 1, 0, x0, ts, NS, xs, 1e-12),
                     0);
    for (int i = 0; i < NS; i++)
        umax = fmax(umax, ss_transmitted_torque(&p, xs[i]));
    double m = 1 - umax / (p.W * p.S_f);
    print_message("    stick of %.3f s: margin %.6e, the reference's %.6e\n",
                  r.tau, r.min_stick_margin, m);
    assert_true(r.min_stick_margin < 1e-6);
    assert_true(fabs(r.min_stick_margin - m) < 1e-9);
}

/* theta_dot's extrema in slip, every root of theta'' located (no longer
 * 64 samples and a parabola), against the reference's theta_dot: at the
 * end of interior_grazing_ends_the_branch's first branch, where it dips to
 * 4.5e-10 inside a slip, the dip and the largest theta_dot of the return,
 * from samples every 1 ms refined every 1 us around each extremum. */
static double ref_extremum(const ss_params *p, const double x0[4],
                           double tc, int maxi)
{
    enum { NF = 4001 };
    static double ts[NF], xs[NF][4];
    for (int i = 0; i < NF; i++)
        ts[i] = tc - 2e-3 + 1e-6 * i;
    assert_int_equal(ref_simulate_samples(p, 0, 0, x0, ts, NF, xs, 1e-12),
                     0);
    double best = maxi ? -INFINITY : INFINITY;
    for (int i = 0; i < NF; i++)
        best = maxi ? fmax(best, xs[i][3]) : fmin(best, fabs(xs[i][3]));
    return best;
}

static void slip_extrema_against_the_reference(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "dip");
    p.kappa_i = 37.25956864424105;
    const double x[3] = {11.569495776329926, 0.18531220581396685,
                         12.36722785251766};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    ss_return r;
    assert_int_equal(ss_return_map(pw, x, 1e3, &r, NULL, NULL), SS_OK);
    ss_piecewise_free(pw);
    enum { NS = 40001 };
    static double ts[NS], xs[NS][4];
    double h = r.period / (NS - 1);
    for (int i = 0; i < NS; i++)
        ts[i] = i * h;
    double x0[4] = {x[0], x[1], x[2], 0};
    assert_int_equal(ref_simulate_samples(&p, 0, 0, x0, ts, NS, xs, 1e-12),
                     0);
    double tmax = 0, vmax = -INFINITY, tdip = 0, vdip = INFINITY;
    for (int i = 1; i < NS - 1; i++) {
        double a = fabs(xs[i - 1][3]), b = fabs(xs[i][3]),
               c = fabs(xs[i + 1][3]);
        if (xs[i][3] > vmax)
            vmax = xs[i][3], tmax = ts[i];
        if (a > 0 && c > 0 && b < a && b < c && b < vdip)
            vdip = b, tdip = ts[i];
    }
    double rmax = ref_extremum(&p, x0, tmax, 1),
           rdip = ref_extremum(&p, x0, tdip, 0);
    print_message("    dip %.6e (the reference's %.6e at %.4f s), largest "
                  "theta_dot %.12f (%.12f)\n", r.min_slip_theta_dot, rdip,
                  tdip, r.max_theta_dot, rmax);
    assert_true(r.min_slip_theta_dot < 1e-9);
    assert_true(fabs(r.min_slip_theta_dot - rdip) < 1e-11);
    assert_true(fabs(r.max_theta_dot - rmax) < 1e-11 * rmax);
}

/* The release margin's u' and u'' (from eq. (15) at the release) against
 * backward differences of u over the stick's last 0.04 s, the margin
 * u'^2 / (2 |u''| W S_f) from both: a stick whose u is concave at its
 * release (the parameters of the tangent release above, Omega_0 5 per
 * cent higher and beta_v = 20, from that branch's end state). */
static void release_margin_against_differences(void **state)
{
    (void)state;
    ss_params p;
    fixture_random_set(&p, "tangent_release");
    p.Omega_0 = 1.05 * 0.04540292709035177;
    p.beta_v = 20; /* (0 there; here its terms too) */
    const double x[3] = {-0.31453603843617312, 2.0550163164234797e-05,
                         0.28684979433774732};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_STATIC, NULL);
    ss_return r;
    assert_int_equal(ss_return_map(pw, x, 1e3, &r, NULL, NULL), SS_OK);
    /* the stick again, sampled before its release at r.tau */
    double x0[4] = {x[0], x[1], x[2], 0}, u[4], h = 0.01;
    assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
    for (int i = 0; i < 4; i++) {
        double y[4];
        assert_int_equal(ss_piecewise_state(pw, r.tau - i * h, y), SS_OK);
        u[i] = ss_transmitted_torque(&p, y);
    }
    double u1 = (3 * u[0] - 4 * u[1] + u[2]) / (2 * h);
    double u2 = (2 * u[0] - 5 * u[1] + 4 * u[2] - u[3]) / (h * h);
    assert_true(u2 < 0);
    double m = u1 * u1 / (2 * -u2 * p.W * p.S_f);
    print_message("    release margin %.9e, from differences %.9e\n",
                  r.min_release_margin, m);
    assert_true(fabs(r.min_release_margin - m) < 1e-4 * m);
    ss_piecewise_free(pw);
}

/* A return of SS_SEQ_MAX phases, as text in SS_SEQ_TEXT_MAX, and in the
 * continuation's point: every phase (the text held 26 of them and left
 * out the last that fitted, so that the continuation's sequence test
 * could not see a change at the end of a long cycle). */
static void sequence_text_holds_every_phase(void **state)
{
    (void)state;
    ss_return r;
    memset(&r, 0, sizeof r);
    static const ss_phase_kind kinds[3] = {SS_STICK, SS_SLIP_POS,
                                           SS_SLIP_NEG};
    r.nphases = SS_SEQ_MAX;
    for (int i = 0; i < SS_SEQ_MAX; i++)
        r.seq[i] = kinds[i % 3];
    ss_cont_point q;
    ss_sequence_text(&r, q.sequence, sizeof q.sequence);
    int words = 1;
    for (const char *c = q.sequence; *c; c++)
        words += *c == ' ';
    assert_int_equal(words, SS_SEQ_MAX);
    assert_int_equal(strlen(q.sequence), 6 * SS_SEQ_MAX - 1);
    assert_string_equal(q.sequence + strlen(q.sequence) - 5,
                        ss_phase_name(kinds[(SS_SEQ_MAX - 1) % 3]));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(jacobian_against_differences),
        cmocka_unit_test(cycle_against_simulation),
        cmocka_unit_test(release_at_once_off_the_section),
        cmocka_unit_test(period_two_is_named),
        cmocka_unit_test(stick_maximum_near_the_release),
        cmocka_unit_test(slip_extrema_against_the_reference),
        cmocka_unit_test(release_margin_against_differences),
        cmocka_unit_test(sequence_text_holds_every_phase),
    };
    return cmocka_run_group_tests_name("return map", tests, NULL, NULL);
}
