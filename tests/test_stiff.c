/* test_stiff.c: numerical stability on stiff and extreme cases.
 *
 * Each case runs the library's method on parameters far from Table 2 and
 * checks, against an independent reference where one is feasible:
 *   - every status is SS_OK or a named failure that the case expects (an
 *     explicit stepper on a stiff smooth profile must stop on its step
 *     budget with SS_EMAXITER, never hang);
 *   - no state, event time or torque is NaN or infinite;
 *   - no event is missed or extra: the closed form (ss_piecewise_*) and the
 *     rk8pd reference of tests/support (hmax-capped, bisection) see the same
 *     sequence of transitions;
 *   - event times agree within a bound relative to 1 + |t|, states (at every
 *     event and at the end) within a bound relative to 1 + |x_i|.
 * Smooth-model cases compare each stepper with two implicit references at
 * tight tolerances (bsimp and msbdf), whose own disagreement must lie well
 * inside the bound.
 *
 * The tests assert; they do not time.  With SS_STIFF_TABLE=FILE set, the
 * program also writes one row per check to FILE (tab-separated, '#' header):
 * the report's work-precision chapter shows it, with each row's run time
 * (the last column; NaN where a row is not one timed run), which only
 * shows.  Set STIFF_VERBOSE=1 to
 * print the rows. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <lapacke.h>
#undef I /* (complex.h's, from lapacke.h: a variable below is I) */
#include "stickslip/stickslip.h"
#include "stickslip/smooth.h"
#include "stickslip/smooth_cycles.h"
#include "support/ref_discontinuous.h"

#define MAXEV 8192
#define REF_TOL 1e-12

/* ---- the table of results ---------------------------------------------- */

#define TABLE_MAX 128

typedef struct row {
    char name[64], method[48], status[40];
    long nev, nref;
    double ev_err, state_err, ev_bound, state_bound;
    int pass;
    char note[120];
    long work;          /* right-hand sides + Jacobians, -1: not counted */
    double seconds;     /* CPU time of the run, shown, never asserted */
} row;

static row g_rows[TABLE_MAX];
static int g_nrows;

static row *table_row(const char *name, const char *method)
{
    row *r = &g_rows[g_nrows < TABLE_MAX - 1 ? g_nrows++ : TABLE_MAX - 1];
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    snprintf(r->method, sizeof r->method, "%s", method);
    r->nev = r->nref = -1;
    r->ev_err = r->state_err = r->ev_bound = r->state_bound = NAN;
    r->work = -1;
    r->seconds = NAN;
    return r;
}

static void row_note(row *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->note, sizeof r->note, fmt, ap);
    va_end(ap);
}

static int verbose(void)
{
    const char *v = getenv("STIFF_VERBOSE");
    return v && *v && strcmp(v, "0") != 0;
}

static void print_row(FILE *f, const row *r)
{
    fprintf(f, "%s\t%s\t%s\t%ld\t%ld\t%.3g\t%.3g\t%.3g\t%.3g\t%s\t%s\t"
               "%ld\t%.3g\n",
            r->name, r->method, r->status, r->nev, r->nref, r->ev_err,
            r->state_err, r->ev_bound, r->state_bound,
            r->pass == 2 ? "named failure" : r->pass ? "pass" : "FAIL",
            r->note, r->work, r->seconds);
}

/* Record a verdict, then assert it (so a failure still leaves its row). */
static void row_finish(row *r, int pass)
{
    r->pass = pass;
    if (verbose())
        print_row(stderr, r);
    if (!pass)
        fail_msg("%s / %s: %s, events %ld vs %ld, event error %.3g "
                 "(bound %.3g), state error %.3g (bound %.3g): %s", r->name,
                 r->method, r->status, r->nev, r->nref, r->ev_err,
                 r->ev_bound, r->state_err, r->state_bound, r->note);
}

static void table_write(void)
{
    const char *path = getenv("SS_STIFF_TABLE");
    if (!path || !*path)
        return;
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "test_stiff: cannot write %s\n", path);
        return;
    }
    fprintf(f, "# case\tmethod\tstatus\tevents\tref_events\tev_err\t"
               "state_err\tev_bound\tstate_bound\tverdict\tnote\twork\t"
               "seconds\n");
    for (int i = 0; i < g_nrows; i++)
        print_row(f, &g_rows[i]);
    if (fclose(f) != 0)
        fprintf(stderr, "test_stiff: error writing %s\n", path);
}

/* ---- helpers ---------------------------------------------------------- */

/* Wall-clock seconds (the table's run time: shown, never asserted). */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static ss_params slipstick(void)
{
    ss_params p;
    ss_params_default(&p);
    p.kappa_p = 50.0;          /* paper, figures 4-5 */
    p.kappa_i = 750.0;
    return p;
}

static int finite4(const double x[4])
{
    return isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2])
           && isfinite(x[3]);
}

/* |a_i - b_i| / (1 + |b_i|), maximised over i. */
static double state_err(const double a[4], const double b[4])
{
    double e = 0;
    for (int i = 0; i < 4; i++)
        e = fmax(e, fabs(a[i] - b[i]) / (1 + fabs(b[i])));
    return e;
}

/* The closed form, event by event. */
typedef struct pwrun {
    int status;
    char msg[256];
    size_t n;
    ss_event *ev;
    double x_end[4];
    int finite, grazing;
    ss_piecewise_stats stats;
    double seconds;     /* the run's wall-clock time (shown) */
} pwrun;

static void pw_simulate(const ss_params *p, ss_rule rule, const double x0[4],
                        double t_end, pwrun *r)
{
    ss_error err = {0, ""};
    double t0 = now();
    r->n = 0;
    r->finite = 1;
    r->grazing = 0;
    r->msg[0] = '\0';
    memset(r->x_end, 0, sizeof r->x_end);
    ss_piecewise *pw = ss_piecewise_alloc(p, rule, &err);
    int st = pw ? ss_piecewise_reset(pw, 0.0, x0, &err) : err.status;
    while (st == SS_OK) {
        ss_event ev;
        st = ss_piecewise_find_event(pw, t_end, &ev, &err);
        if (st == SS_HORIZON || st == SS_NEVER) {
            st = ss_piecewise_state(pw, t_end, r->x_end);
            r->finite &= st == SS_OK && finite4(r->x_end);
            break;
        }
        if (st != SS_OK)
            break;
        r->finite &= finite4(ev.x) && isfinite(ev.t) && isfinite(ev.u);
        r->grazing += ev.grazing;
        if (r->n < MAXEV)
            r->ev[r->n] = ev;
        r->n++;
        st = ss_piecewise_apply(pw, &ev, &err);
    }
    if (pw)
        ss_piecewise_get_stats(pw, &r->stats);
    ss_piecewise_free(pw);
    r->status = st;
    r->seconds = now() - t0;
    if (st != SS_OK)
        snprintf(r->msg, sizeof r->msg, "%s", err.message);
}

static pwrun *pwrun_new(void)
{
    pwrun *r = calloc(1, sizeof *r);
    assert_non_null(r);
    r->ev = calloc(MAXEV, sizeof *r->ev);
    assert_non_null(r->ev);
    return r;
}

static void pwrun_free(pwrun *r)
{
    if (r)
        free(r->ev);
    free(r);
}

typedef struct refrun {
    int status;
    size_t n;
    ref_event *ev;
    double x_end[4];
} refrun;

static refrun *ref_run(const ss_params *p, int rule, const double x0[4],
                       double t_end)
{
    refrun *r = calloc(1, sizeof *r);
    assert_non_null(r);
    r->ev = calloc(MAXEV, sizeof *r->ev);
    assert_non_null(r->ev);
    r->status = ref_simulate(p, rule, 0.0, x0, t_end, REF_TOL, r->ev, MAXEV,
                             &r->n, r->x_end);
    return r;
}

static void refrun_free(refrun *r)
{
    if (r)
        free(r->ev);
    free(r);
}

/* Closed form against the reference: one row, then the verdict.  A
 * failure of the closed form with status `named` (0: none allowed) is
 * accepted as a named failure when the reference succeeds: the row says
 * so, and the test passes, since the library reported it rather than
 * returning a wrong answer. */
static void check_disc_named(const char *name, const ss_params *p,
                             ss_rule rule, const double x0[4], double t_end,
                             double ev_bound, double state_bound, int named,
                             pwrun *pwout)
{
    pwrun *a = pwout ? pwout : pwrun_new();
    double t0 = now();
    pw_simulate(p, rule, x0, t_end, a);
    double secs = now() - t0;
    refrun *b = ref_run(p, rule == SS_RULE_PAPER ? 0 : 1, x0, t_end);
    row *r = table_row(name, "closed form vs rk8pd ref");
    r->seconds = secs;
    r->ev_bound = ev_bound;
    r->state_bound = state_bound;
    r->nev = (long)a->n;
    r->nref = (long)b->n;
    if (a->status != SS_OK || b->status != SS_OK) {
        snprintf(r->status, sizeof r->status, "%s/%s",
                 ss_status_name(a->status), ss_status_name(b->status));
        row_note(r, "%s", a->msg);
        int ok = named && a->status == named && b->status == SS_OK
                 && a->finite;
        refrun_free(b);
        if (!pwout)
            pwrun_free(a);
        row_finish(r, ok ? 2 : 0);
        return;
    }
    snprintf(r->status, sizeof r->status, "SS_OK");
    int same = a->n == b->n && a->n <= MAXEV;
    double ee = 0, se = state_err(a->x_end, b->x_end);
    for (size_t i = 0; same && i < a->n; i++) {
        same = (int)a->ev[i].from == b->ev[i].from
               && (int)a->ev[i].to == b->ev[i].to;
        ee = fmax(ee, fabs(a->ev[i].t - b->ev[i].t) / (1 + fabs(b->ev[i].t)));
        se = fmax(se, state_err(a->ev[i].x, b->ev[i].x));
    }
    r->ev_err = same ? ee : NAN;
    r->state_err = se;
    row_note(r, "t_end %g s, %lu g evals, %lu safe steps, %d grazing%s",
             t_end, a->stats.g_evals, a->stats.safe_steps, a->grazing,
             a->finite ? "" : ", NON-FINITE");
    int pass = a->finite && finite4(b->x_end) && same && ee <= ev_bound
               && se <= state_bound;
    if (!same)
        row_note(r, "event sequences differ (%zu vs %zu events)", a->n, b->n);
    refrun_free(b);
    if (!pwout)
        pwrun_free(a);
    row_finish(r, pass);
}

static void check_disc(const char *name, const ss_params *p, ss_rule rule,
                       const double x0[4], double t_end, double ev_bound,
                       double state_bound, pwrun *pwout)
{
    check_disc_named(name, p, rule, x0, t_end, ev_bound, state_bound, 0,
                     pwout);
}

/* ---- smooth model ------------------------------------------------------ */

typedef struct smev {
    double t;
    int level, direction;
} smev;

typedef struct smrun {
    int status;
    char msg[256];
    size_t n;
    smev ev[MAXEV];
    double x_end[4], t_end;
    int finite;
    ss_smooth_stats stats;
    double seconds;     /* the run's wall-clock time (shown) */
} smrun;

static int sm_on_event(const ss_smooth_event *ev, void *ctx)
{
    smrun *r = ctx;
    r->finite &= finite4(ev->x) && isfinite(ev->t);
    if (r->n < MAXEV)
        r->ev[r->n] = (smev){ev->t, (ev->level > 0) - (ev->level < 0),
                             ev->direction};
    r->n++;
    return 0;
}

static smrun *sm_simulate(const ss_params *p, const char *stepper, double tol,
                          unsigned long max_steps, const double x0[4],
                          double t_end)
{
    smrun *r = calloc(1, sizeof *r);
    assert_non_null(r);
    ss_smooth_options o;
    ss_smooth_result res;
    ss_error err = {0, ""};
    ss_smooth_options_default(&o);
    o.stepper = stepper;
    o.rtol = o.atol = tol;
    o.event_rtol = fmax(1e-15, 1e-2 * tol);
    o.max_steps = max_steps;
    o.on_event = sm_on_event;
    o.ctx = r;
    r->finite = 1;
    double t0 = now();
    r->status = ss_smooth_run(p, 0.0, x0, t_end, &o, &res, &err);
    r->seconds = now() - t0;
    r->finite &= finite4(res.x);
    memcpy(r->x_end, res.x, sizeof r->x_end);
    r->t_end = res.t;
    r->stats = res.stats;
    snprintf(r->msg, sizeof r->msg, "%s", err.message);
    return r;
}

/* Errors of a against b: events (same sequence, else NAN) and final state. */
static void sm_compare(const smrun *a, const smrun *b, double *ee, double *se)
{
    int same = a->n == b->n && a->n <= MAXEV;
    double e = 0;
    for (size_t i = 0; same && i < a->n; i++) {
        same = a->ev[i].level == b->ev[i].level
               && a->ev[i].direction == b->ev[i].direction;
        e = fmax(e, fabs(a->ev[i].t - b->ev[i].t) / (1 + fabs(b->ev[i].t)));
    }
    *ee = same ? e : NAN;
    *se = state_err(a->x_end, b->x_end);
}

#define SMOOTH_BUDGET 20000UL      /* accepted steps per run */

/* A steep smooth profile: implicit references, explicit steppers stopped by
 * the step budget (or accurate), implicit steppers accurate. */
static void check_steep_smooth(const char *name, double A, double B,
                               double t_end)
{
    ss_params p = slipstick();
    p.A = A;
    p.B = B;
    static const double x0[4] = {0, 0, 0, 0};
    const double ev_bound = 1e-6, state_bound = 1e-5, tol = 1e-9;

    smrun *ref = sm_simulate(&p, "bsimp", 1e-12, 0, x0, t_end);
    smrun *alt = sm_simulate(&p, "msbdf", 1e-12, 0, x0, t_end);
    row *r = table_row(name, "refs bsimp/msbdf 1e-12");
    double ee, se;
    snprintf(r->status, sizeof r->status, "%s/%s", ss_status_name(ref->status),
             ss_status_name(alt->status));
    sm_compare(alt, ref, &ee, &se);
    r->nev = (long)alt->n;
    r->nref = (long)ref->n;
    r->ev_err = ee;
    r->state_err = se;
    r->ev_bound = ev_bound / 10;
    r->state_bound = state_bound / 10;
    r->seconds = ref->seconds + alt->seconds;
    row_note(r, "A = %g, B = %g, 0-%g s: the two references agree", A, B,
             t_end);
    row_finish(r, ref->status == SS_OK && alt->status == SS_OK && ref->finite
                      && alt->finite && ee <= ev_bound / 10
                      && se <= state_bound / 10);
    free(alt);

    static const char *const explicit_st[] = {"rk8pd", "rkf45"};
    for (int i = 0; i < 2; i++) {
        smrun *s = sm_simulate(&p, explicit_st[i], tol, SMOOTH_BUDGET, x0,
                               t_end);
        char m[40];
        snprintf(m, sizeof m, "%s %.0e, budget %lu", explicit_st[i], tol,
                 SMOOTH_BUDGET);
        r = table_row(name, m);
        snprintf(r->status, sizeof r->status, "%s",
                 ss_status_name(s->status));
        r->nev = (long)s->n;
        r->nref = (long)ref->n;
        r->ev_bound = ev_bound;
        r->state_bound = state_bound;
        r->seconds = s->seconds;
        int pass;
        if (s->status == SS_OK) {
            sm_compare(s, ref, &ee, &se);
            r->ev_err = ee;
            r->state_err = se;
            row_note(r, "explicit, %lu steps", s->stats.steps);
            pass = s->finite && ee <= ev_bound && se <= state_bound;
        } else {
            row_note(r, "too slow: stopped at t = %.4g s of %g (%lu steps)",
                     s->t_end, t_end, s->stats.steps);
            pass = s->status == SS_EMAXITER && s->finite
                   && s->stats.steps <= SMOOTH_BUDGET;
        }
        free(s);
        row_finish(r, pass);
    }

    static const char *const implicit_st[] = {"msbdf", "bsimp", "rk4imp"};
    for (int i = 0; i < 3; i++) {
        smrun *s = sm_simulate(&p, implicit_st[i], tol, SMOOTH_BUDGET, x0,
                               t_end);
        char m[40];
        snprintf(m, sizeof m, "%s %.0e, budget %lu", implicit_st[i], tol,
                 SMOOTH_BUDGET);
        r = table_row(name, m);
        snprintf(r->status, sizeof r->status, "%s",
                 ss_status_name(s->status));
        sm_compare(s, ref, &ee, &se);
        r->nev = (long)s->n;
        r->nref = (long)ref->n;
        r->ev_err = ee;
        r->state_err = se;
        r->ev_bound = ev_bound;
        r->state_bound = state_bound;
        r->seconds = s->seconds;
        row_note(r, "implicit, %lu steps, %lu Jacobians", s->stats.steps,
                 s->stats.jac_evals);
        int pass = s->status == SS_OK && s->finite && ee <= ev_bound
                   && se <= state_bound;
        free(s);
        row_finish(r, pass);
    }
    free(ref);
}

static void steep_friction_A1e3_B1e3(void **state)
{
    (void)state;
    check_steep_smooth("steep smooth A=1e3 B=1e3", 1e3, 1e3, 30.0);
}

static void steep_friction_A1e3_B1e4(void **state)
{
    (void)state;
    check_steep_smooth("steep smooth A=1e3 B=1e4", 1e3, 1e4, 30.0);
}

static void steep_friction_A1e4_B1e4(void **state)
{
    (void)state;
    check_steep_smooth("steep smooth A=1e4 B=1e4", 1e4, 1e4, 60.0);
}

/* ---- the discontinuous model on extreme parameters -------------------- */

static const double REST[4] = {0, 0, 0, 0};
static const double REST_SM[4] = {0, 0, 0, 0};

static void static_much_above_kinetic(void **state)
{
    (void)state;
    ss_params p = slipstick();
    p.C_f = 0.05 * p.S_f;       /* C_f / S_f = 0.05 */
    check_disc("C_f/S_f = 0.05", &p, SS_RULE_PAPER, REST, 60.0, 1e-8, 1e-8,
               NULL);
    check_disc("C_f/S_f = 0.05, static rule", &p, SS_RULE_STATIC, REST, 60.0,
               1e-8, 1e-8, NULL);
}

static void heavy_damping(void **state)
{
    (void)state;
    ss_params p = slipstick();
    p.beta_v = 1e4;
    check_disc("beta_v = 1e4", &p, SS_RULE_PAPER, REST, 60.0, 1e-8, 1e-8,
               NULL);
    /* started in fast slip, so the damped string has something to damp */
    const double x0[4] = {0, 30, 0, 30};
    check_disc("beta_v = 1e4, from slip", &p, SS_RULE_PAPER, x0, 60.0, 1e-8,
               1e-8, NULL);
    /* Heavier still.  The event locator bounds g'' mode by mode as well as
     * by the energy norm, so the fast overdamped mode (kappa_p + beta_v) /
     * J_T stops limiting the safe steps once it has decayed (with the
     * energy bound alone, 1e5 took 7e4 safe steps and 1e6 exhausted the
     * budget in the first stick, which the reference leaves at
     * t = 0.9529 s). */
    p.beta_v = 1e5;
    check_disc("beta_v = 1e5", &p, SS_RULE_PAPER, REST, 100.0, 1e-8, 1e-8,
               NULL);
    p.beta_v = 1e6;
    check_disc("beta_v = 1e6", &p, SS_RULE_PAPER, REST, 100.0, 1e-8, 1e-8,
               NULL);
}

static void tiny_bha_inertia(void **state)
{
    (void)state;
    ss_params p = slipstick();
    p.J_B = 1e-3;               /* slip frequency sqrt(k / J_B) = 561 rad/s */
    check_disc("J_B = 1e-3", &p, SS_RULE_PAPER, REST, 20.0, 1e-8, 1e-8,
               NULL);
}

static void very_stiff_string(void **state)
{
    (void)state;
    ss_params p = slipstick();
    p.k = 1e6;
    check_disc("k = 1e6", &p, SS_RULE_PAPER, REST, 30.0, 1e-8, 1e-8, NULL);
    ss_params q;
    ss_params_default(&q);
    q.k = 1e6;
    check_disc("k = 1e6, Table 2", &q, SS_RULE_PAPER, REST, 30.0, 1e-8, 1e-8,
               NULL);
}

/* Omega_0 = 0.01: the string winds up for 4500 s before each release.  The
 * reference covers the first two cycles; the closed form then runs 40
 * cycles, which must repeat (a stable cycle: no drift of period or stick). */
static void slow_rotation(void **state)
{
    (void)state;
    ss_params p = slipstick();
    p.Omega_0 = 0.01;
    check_disc("Omega_0 = 0.01", &p, SS_RULE_PAPER, REST, 1.1e4, 1e-9, 1e-8,
               NULL);

    pwrun *a = pwrun_new();
    pw_simulate(&p, SS_RULE_PAPER, REST, 2.1e5, a);
    row *r = table_row("Omega_0 = 0.01, 2.1e5 s", "closed form, periodicity");
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(a->status));
    r->nev = (long)a->n;
    r->ev_bound = 1e-9;
    int ok = a->status == SS_OK && a->finite && a->n >= 40 && a->n <= MAXEV;
    double dev = 0, period = NAN;
    if (ok) {
        /* events alternate release (stick -> slip+) and stick onset */
        size_t n = a->n - a->n % 2;
        period = a->ev[n - 2].t - a->ev[n - 4].t;
        double stick = a->ev[n - 2].t - a->ev[n - 3].t;
        for (size_t i = 4; i + 1 < n; i += 2) {
            ok &= a->ev[i].from == SS_STICK && a->ev[i + 1].to == SS_STICK;
            dev = fmax(dev, fabs(a->ev[i].t - a->ev[i - 2].t - period)
                                / period);
            dev = fmax(dev, fabs(a->ev[i].t - a->ev[i - 1].t - stick)
                                / period);
        }
    }
    r->ev_err = dev;
    row_note(r, "period %.10g s; largest deviation of period and stick "
             "duration, relative to the period", period);
    pwrun_free(a);
    row_finish(r, ok && dev <= 1e-9);
}

/* Near-grazing: a slip+ whose theta_dot has a minimum m at t = 1 (theta'' =
 * 0 there, theta''' > 0), built by integrating the tangency state backwards
 * (RK4, below); and initial states on or next to the switching surfaces. */
static void slip_dip_start(const ss_params *p, double m, double x0[4])
{
    /* The tangency state y* at t = 1 in deviations (p, p', q, q'): u = W C_f
     * (theta'' = 0), p' = 0 and q' = m - Omega_0 (alpha' = Omega_0 exceeds
     * theta', so theta''' > 0).  Integrated back to t = 0 in slip+ by
     * classical RK4 with 20000 fixed steps: independent of the library, its
     * error (about 1e-17) far below the depths tested. */
    const double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    double y[4] = {p->W * p->C_f / k, 0, 0, -p->Omega_0 + m};
    const int n = 20000;
    const double h = -1.0 / n;
    for (int s = 0; s < n; s++) {
        double kk[4][4], yt[4];
        for (int st = 0; st < 4; st++) {
            const double c = st == 0 ? 0 : st == 3 ? 1 : 0.5;
            for (int i = 0; i < 4; i++)
                yt[i] = y[i] + (st ? c * h * kk[st - 1][i] : 0);
            double u = k * (yt[0] - yt[2]) + bv * (yt[1] - yt[3]);
            kk[st][0] = yt[1];
            kk[st][1] = -(p->kappa_p * yt[1] + p->kappa_i * yt[0] + u) / JT;
            kk[st][2] = yt[3];
            kk[st][3] = (u - p->W * p->C_f) / JB;
        }
        for (int i = 0; i < 4; i++)
            y[i] += h / 6 * (kk[0][i] + 2 * kk[1][i] + 2 * kk[2][i]
                             + kk[3][i]);
    }
    x0[0] = y[0];
    x0[1] = p->Omega_0 + y[1];
    x0[2] = y[2];
    x0[3] = p->Omega_0 + y[3];
}

static void near_grazing(void **state)
{
    (void)state;
    ss_params p = slipstick();
    double x0[4];
    char name[64];
    /* Dips deep enough for the reference's 0.01 s steps to see: both sides.
     * The root pair is 2 sqrt(2 |m| / theta''') ~ 0.03 s wide at 1e-3. */
    for (int s = -1; s <= 1; s += 2) {
        slip_dip_start(&p, s * 1e-3, x0);
        snprintf(name, sizeof name, "dip %+g rad/s at t = 1", s * 1e-3);
        check_disc(name, &p, SS_RULE_PAPER, x0, 20.0, 1e-8, 1e-8, NULL);
    }
    /* Shallow dips, beyond any step-end sign check: the closed form alone,
     * against the construction (first event before t = 1 iff m < 0). */
    static const double depth[] = {1e-6, 1e-9};
    for (int d = 0; d < 2; d++)
        for (int s = -1; s <= 1; s += 2) {
            double m = s * depth[d];
            slip_dip_start(&p, m, x0);
            ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
            assert_non_null(pw);
            assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
            ss_event ev;
            ss_error err = {0, ""};
            int st = ss_piecewise_find_event(pw, 20.0, &ev, &err);
            ss_piecewise_free(pw);
            snprintf(name, sizeof name, "dip %+g rad/s at t = 1", m);
            row *r = table_row(name, "closed form vs construction");
            snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
            r->nev = st == SS_OK;
            /* the pair of roots: 1 -+ sqrt(2 |m| / theta''') */
            double u0 = ss_transmitted_torque(&p, x0);
            double w = 2 * sqrt(2 * fabs(m) * p.J_B / (p.k * p.Omega_0));
            int pass;
            if (m < 0) {
                r->nref = 1;
                r->ev_err = st == SS_OK ? fabs(ev.t - (1 - w / 2)) : NAN;
                r->ev_bound = w / 2;
                pass = st == SS_OK && ev.t < 1 && ev.t > 1 - w
                       && finite4(ev.x);
                row_note(r, "first root expected in (1 - %.2g, 1)%s", w,
                         st == SS_OK && ev.grazing ? ", grazing" : "");
            } else {
                r->nref = 0;
                pass = st == SS_HORIZON || st == SS_NEVER
                       || (st == SS_OK && ev.t > 1 && finite4(ev.x));
                row_note(r, "no root before t = 1 (first event at %.6g s, "
                         "u0 = %.6g)", st == SS_OK ? ev.t : NAN, u0);
            }
            row_finish(r, pass);
        }
    /* Initial states on the switching surfaces. */
    const double WS = p.W * p.S_f;
    double xs[4] = {WS / p.k * (1 + 1e-12), 0, 0, 0};   /* just above W S_f */
    check_disc("start at u = W S_f (1 + 1e-12)", &p, SS_RULE_PAPER, xs, 20.0,
               1e-8, 1e-8, NULL);
    xs[0] = WS / p.k * (1 - 1e-12);                     /* just below */
    check_disc("start at u = W S_f (1 - 1e-12)", &p, SS_RULE_PAPER, xs, 20.0,
               1e-8, 1e-8, NULL);
    double xt[4] = {0, 0, 0, 1e-12};                    /* creeping slip+ */
    check_disc("start in slip, theta_dot = 1e-12", &p, SS_RULE_PAPER, xt,
               20.0, 1e-8, 1e-8, NULL);
    xt[3] = -1e-12;
    check_disc("start in slip, theta_dot = -1e-12", &p, SS_RULE_PAPER, xt,
               20.0, 1e-8, 1e-8, NULL);
}

/* 1e4 s: the closed form against the reference over the whole horizon,
 * the rotating-frame deviations bounded (no drift, no overflow), and the
 * last cycle equal to the periodic orbit found by Newton's method. */
static void long_horizon(void **state)
{
    (void)state;
    ss_params p = slipstick();
    /* The reference integrates absolute angles (alpha ~ 1.3e5 rad at the
     * end) with the error control 1e-12 (1 + |y|): its own event times
     * drift by ~1.3e-7 s over 1e4 s (a rotating-frame rk8pd at 1e-13 agrees
     * with the closed form to 3e-10 s), hence the state bound 1e-6; the
     * period check below is the strict test of drift. */
    pwrun *a = pwrun_new();
    check_disc("1e4 s horizon, slip-stick", &p, SS_RULE_PAPER, REST, 1e4,
               1e-9, 1e-6, a);
    row *r = table_row("1e4 s horizon, slip-stick", "closed form vs orbit");
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(a->status));
    r->nev = (long)a->n;
    ss_orbit o;
    ss_error err = {0, ""};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
    assert_non_null(pw);
    int st = ss_orbit_from_attractor(pw, REST, 3, 1, 100.0, &o, &err);
    ss_piecewise_free(pw);
    int ok = st == SS_OK && a->n >= 100 && a->n <= MAXEV;
    double dev = NAN, drift = 0;
    if (ok) {
        size_t i = a->n - 1;
        while (i > 0 && a->ev[i].from != SS_STICK)
            i--;                            /* last release */
        size_t j = i - 1;
        while (j > 0 && a->ev[j].from != SS_STICK)
            j--;                            /* the release before */
        dev = fabs(a->ev[i].t - a->ev[j].t - o.period) / o.period;
        for (size_t k = 0; k < a->n; k++)
            drift = fmax(drift, fabs(a->ev[k].x[0]
                                     - p.Omega_0 * a->ev[k].t));
        drift = fmax(drift, fabs(a->x_end[0] - p.Omega_0 * 1e4));
    }
    r->ev_err = dev;
    r->ev_bound = 1e-9;
    row_note(r, "last period vs Newton's %.10g s; max |alpha - Omega_0 t| "
             "%.4g rad", st == SS_OK ? o.period : NAN, drift);
    pwrun_free(a);
    row_finish(r, ok && dev <= 1e-9 && drift < 100);

    /* Table 2: one stick, then slip converging to steady rotation. */
    ss_params q;
    ss_params_default(&q);
    check_disc("1e4 s horizon, Table 2", &q, SS_RULE_PAPER, REST, 1e4, 1e-9,
               1e-8, NULL);
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(&q, &m, NULL), SS_OK);
    a = pwrun_new();
    pw_simulate(&q, SS_RULE_PAPER, REST, 1e4, a);
    r = table_row("1e4 s horizon, Table 2", "closed form vs steady state");
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(a->status));
    r->nev = (long)a->n;
    const double dp = a->x_end[0] - q.Omega_0 * 1e4 - m.d[0];
    const double dq = a->x_end[2] - q.Omega_0 * 1e4 - m.d[1];
    r->state_err = fmax(fmax(fabs(dp), fabs(dq)),
                        fmax(fabs(a->x_end[1] - q.Omega_0),
                             fabs(a->x_end[3] - q.Omega_0)));
    r->state_bound = 1e-8;
    row_note(r, "deviation from the steady offsets d (eq. 21') at 1e4 s");
    ok = a->status == SS_OK && a->finite && r->state_err <= 1e-8;
    pwrun_free(a);
    row_finish(r, ok);

    /* The smooth model over 1e4 s: finite, settled on its steady state. */
    ss_smooth_steady ss;
    assert_int_equal(ss_smooth_steady_state(&q, &ss, NULL), SS_OK);
    smrun *s = sm_simulate(&q, "rk8pd", 1e-10, 0, REST, 1e4);
    r = table_row("1e4 s horizon, Table 2", "smooth rk8pd 1e-10");
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(s->status));
    r->nev = (long)s->n;
    r->state_err = fmax(fabs(s->x_end[0] - q.Omega_0 * 1e4 - ss.d[0]),
                        fabs(s->x_end[2] - q.Omega_0 * 1e4 - ss.d[1]));
    r->state_bound = 1e-6;
    row_note(r, "deviation from the smooth steady offsets; %lu steps",
             s->stats.steps);
    ok = s->status == SS_OK && s->finite && r->state_err <= 1e-6;
    free(s);
    row_finish(r, ok);
}

/* Near-repeated slip eigenvalues: with kappa_p = 61.4944 the two slow real
 * roots of det f = 0 (eq. 19) merge into a complex pair at kappa_i =
 * KI_DOUBLE (located by bisection on the number of complex roots).  At a
 * relative distance 1e-4 the modal basis has condition ~4.4e3 (modal
 * form), at 1e-8 ~4.4e5 (matrix exponential); both sides of the merger. */
#define KI_DOUBLE 1.0000611604237122

static void near_repeated_eigenvalues(void **state)
{
    (void)state;
    static const double rel[] = {1e-4, 1e-8};
    for (int i = 0; i < 2; i++)
        for (int s = -1; s <= 1; s += 2) {
            ss_params p;
            ss_params_default(&p);
            p.kappa_p = 61.4944;
            p.kappa_i = KI_DOUBLE * (1 + s * rel[i]);
            ss_slip_modes m;
            assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
            char name[80];
            snprintf(name, sizeof name, "double root %+g (cond %.1e, %s)",
                     s * rel[i], m.condition, m.modal ? "modal" : "expm");
            const double x0[4] = {0, 20, 0, 20};
            check_disc(name, &p, SS_RULE_PAPER, x0, 200.0, 1e-8, 1e-8, NULL);
        }
    /* Critically damped stick phase: (kappa_p + beta_v)^2 = 4 J_T
     * (kappa_i + k), eq. (25) with a double root, to 1e-12. */
    ss_params p = slipstick();
    p.kappa_p = 2 * sqrt(p.J_T * (p.kappa_i + p.k)) * (1 + 1e-12);
    check_disc("critically damped stick", &p, SS_RULE_PAPER, REST, 60.0, 1e-8,
               1e-8, NULL);
}

/* Huge W: the slip phase's particular solution d of (21') is huge (at W =
 * 1e12, (5.5e7, 1.8e8) rad) while the slip stops within 1.5e-7 s, after
 * angles of 1e-6 rad.  y = d + z(t) of (18) would cancel d against z and
 * keep only eps |d| (2e-8 rad); both forms of the slip phase evaluate the
 * change y - y0 from the vector field at the start instead, the modal one
 * mode by mode, the matrix exponential (near a double root, where the
 * modal basis is ill-conditioned) by Van Loan's block form, and the state
 * keeps its digits: within 1e-10 of the reference, where the cancellation
 * left 9e-7 (W = 1e12) and 7e-9 (W = 1e9) on the matrix exponential. */
static void huge_weight(void **state)
{
    (void)state;
    ss_params p = slipstick();
    p.W = 1e9;                  /* W S_f = 1e8 N m: stuck for 100 s */
    check_disc("W = 1e9, from rest", &p, SS_RULE_PAPER, REST, 100.0, 1e-8,
               1e-10, NULL);
    const double x0[4] = {0, 13.09, 0, 13.09};   /* stops within 1.5e-7 s */
    check_disc("W = 1e9, from slip", &p, SS_RULE_PAPER, x0, 100.0, 1e-8,
               1e-10, NULL);
    p.W = 1e12;
    check_disc("W = 1e12, from slip", &p, SS_RULE_PAPER, x0, 100.0, 1e-8,
               1e-10, NULL);
    ss_params q;
    ss_params_default(&q);
    q.kappa_p = 61.4944;        /* near_repeated_eigenvalues' double root */
    q.kappa_i = KI_DOUBLE * (1 + 1e-8);
    for (int e = 9; e <= 12; e += 3) {
        q.W = pow(10, e);
        ss_slip_modes m;
        assert_int_equal(ss_slip_modes_compute(&q, &m, NULL), SS_OK);
        assert_false(m.modal);  /* the matrix exponential's path */
        char name[80];
        snprintf(name, sizeof name, "W = 1e%d, from slip, double root "
                 "(expm)", e);
        check_disc(name, &q, SS_RULE_PAPER, x0, 100.0, 1e-8, 1e-10, NULL);
    }
}


/* ---- issue 23.4: a stiff string's slip, and orbit's horizon ----------- */

/* k = 1e7, J_B = 0.01: the string's mode at 31623 rad/s, far from the
 * controller's pair, but cond_F of the unit modes is 6.3e4 (their angles
 * are 1 / |lambda| of their speeds), which had put the slip on the matrix
 * exponential: 14 ms per simulated second of a slip that never ends.  The
 * scale-free condition keeps it modal (eig.c).  Against the reference
 * where rk8pd can follow it (2e-5 s steps), the never-ending slip to 1000
 * s by its work (evaluations and scan points, bounded), and orbit of the
 * issue's case: a named answer, within a bounded work. */
static void stiff_string_slip(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.k = 1e7;
    p.J_B = 0.01;
    ss_slip_modes m;
    assert_int_equal(ss_slip_modes_compute(&p, &m, NULL), SS_OK);
    assert_true(m.condition > SS_MODAL_CONDITION_MAX);
    assert_true(m.modal);
    check_disc("k = 1e7, J_B = 0.01, from rest (modal, cond_F 6e4)", &p,
               SS_RULE_PAPER, REST, 0.5, 1e-11, 1e-9, NULL);
    const double xs[4] = {-82, 13.2209, -82.00041, 13.09};
    /* (rk8pd's own theta_dot at 0.2 s moves by 1.2e-9 of 1 + |x| between
     * tolerances 1e-11 and 1e-13: the state is compared at 1e-8) */
    check_disc("k = 1e7, J_B = 0.01, a slip that never ends", &p,
               SS_RULE_PAPER, xs, 0.2, 1e-11, 1e-8, NULL);
    {
        pwrun *a = pwrun_new();
        double t0 = now();
        pw_simulate(&p, SS_RULE_PAPER, xs, 1000.0, a);
        row *r = table_row("k = 1e7, J_B = 0.01, never-ending slip to 1000 s",
                           "closed form, work");
        r->seconds = now() - t0;
        snprintf(r->status, sizeof r->status, "%s",
                 ss_status_name(a->status));
        r->nev = (long)a->n;
        unsigned long work = a->stats.g_evals + a->stats.scan_points;
        row_note(r, "%lu g evals, %lu scan points, %lu safe steps (bound "
                 "1e4 in all)", a->stats.g_evals, a->stats.scan_points,
                 a->stats.safe_steps);
        row_finish(r, a->status == SS_OK && a->n == 0 && a->finite
                          && work + a->stats.safe_steps <= 10000);
        pwrun_free(a);
    }
    {
        /* the same string beside a near-double slow pair (kappa_p = 2
         * sqrt((J_T + J_B) kappa_i)): off the modal basis (rho 2.4e5), on
         * the block-diagonal one (slip_blocks.c), 8500 events a second */
        ss_params q = p;
        q.kappa_i = 750;
        q.kappa_p = 1224.7571187790663;
        assert_int_equal(ss_slip_modes_compute(&q, &m, NULL), SS_OK);
        assert_false(m.modal);
        check_disc("k = 1e7, J_B = 0.01, near-double slow pair (blocks)", &q,
                   SS_RULE_PAPER, REST, 0.5, 1e-11, 1e-9, NULL);
        /* its slip that never ends: proven by the blocks' bound once the
         * slow block has decayed (at 15 s of the doubling spans), not
         * followed to 1000 s (8f90564: 52 s, 4e6 expm evaluations; 31623
         * block evaluations now, the blocks' bounds on theta_dot'' taking
         * steps of the fast mode's amplitude, not the energy's) */
        pwrun *a = pwrun_new();
        double t0 = now();
        pw_simulate(&q, SS_RULE_PAPER, xs, 1000.0, a);
        row *r = table_row("k = 1e7, near-double pair, never-ending slip to "
                           "1000 s", "closed form (blocks), work");
        r->seconds = now() - t0;
        snprintf(r->status, sizeof r->status, "%s",
                 ss_status_name(a->status));
        r->nev = (long)a->n;
        row_note(r, "%lu g evals, %lu safe steps (bound 1e5: proven at "
                 "15 s)", a->stats.g_evals, a->stats.safe_steps);
        row_finish(r, a->status == SS_OK && a->n == 0 && a->finite
                          && a->stats.g_evals <= 100000UL);
        pwrun_free(a);
    }
    {
        ss_params q = slipstick();
        q.k = 1e7;
        q.W = 1e8;
        q.J_B = 0.01;
        ss_error err = {0, ""};
        ss_piecewise *pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, &err);
        assert_non_null(pw);
        ss_orbit o;
        double t0 = now();
        int st = ss_orbit_from_attractor(pw, REST, 20, 1, 1e4, &o, &err);
        row *r = table_row("orbit, k = 1e7, W = 1e8, J_B = 0.01",
                           "orbit from the attractor");
        r->seconds = now() - t0;
        ss_piecewise_stats ps;
        ss_piecewise_get_stats(pw, &ps);
        ss_piecewise_free(pw);
        snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
        row_note(r, "%lu g evals, %lu safe steps (bound 1e7); %.60s",
                 ps.g_evals, ps.safe_steps, err.message);
        /* a named answer (this attractor repeats within no 8 returns),
         * and no crawl: the slips are modal and their ends proven */
        row_finish(r, (st == SS_OK || st == SS_EMAXITER)
                          && ps.g_evals + ps.safe_steps <= 10000000UL);
    }
}

/* ---- issue 23.5: kappa_i = 0, a proportional drive ------------------ */

/* The slip matrix has the root 0 (the whole string's drift) and the
 * particular solution drifts at c = -W C_f / kappa_p (eig.c); the closed
 * form against the reference, against kappa_i -> 0 (events move linearly
 * in kappa_i: between 1e-4 and 1e-2 kappa_i (1 + t) from kappa_i = 0's,
 * 5.2e-4 kappa_i measured), and orbit's relative cycle (the drift's
 * multiplier 1, the period as the simulation's time between stick
 * onsets). */
static void proportional_drive(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.kappa_i = 0;
    p.kappa_p = 3000;
    check_disc("kappa_i = 0, kappa_p = 3000, from rest", &p, SS_RULE_PAPER,
               REST, 100.0, 1e-11, 1e-9, NULL);
    check_disc("kappa_i = 0, kappa_p = 3000, static rule", &p,
               SS_RULE_STATIC, REST, 100.0, 1e-11, 1e-9, NULL);
    const double x0[4] = {0.5, 20, 0, 20};
    check_disc("kappa_i = 0, kappa_p = 3000, from slip", &p, SS_RULE_PAPER,
               x0, 100.0, 1e-11, 1e-9, NULL);
    pwrun *a = pwrun_new(), *b = pwrun_new();
    pw_simulate(&p, SS_RULE_PAPER, REST, 100.0, a);
    assert_int_equal(a->status, SS_OK);
    assert_true(a->n > 20);
    static const double kis[] = {1e-3, 1e-6, 1e-9};
    for (int i = 0; i < 3; i++) {
        ss_params q = p;
        q.kappa_i = kis[i];
        pw_simulate(&q, SS_RULE_PAPER, REST, 100.0, b);
        double e = 0;
        int same = b->status == SS_OK && b->n == a->n;
        for (size_t j = 0; same && j < a->n; j++) {
            same = a->ev[j].from == b->ev[j].from && a->ev[j].to == b->ev[j].to;
            e = fmax(e, fabs(a->ev[j].t - b->ev[j].t) / (1 + a->ev[j].t));
        }
        char name[64];
        snprintf(name, sizeof name, "kappa_i = %g against kappa_i = 0",
                 kis[i]);
        row *r = table_row(name, "closed form, limit");
        snprintf(r->status, sizeof r->status, "%s",
                 ss_status_name(b->status));
        r->nev = (long)b->n;
        r->nref = (long)a->n;
        r->ev_err = same ? e : NAN;
        r->ev_bound = 1e-2 * kis[i] + 1e-13;
        r->seconds = b->seconds;
        row_note(r, "events move linearly in kappa_i");
        row_finish(r, same && e <= r->ev_bound && e > 1e-4 * kis[i]);
    }
    /* the relative cycle: P(x) = x + a (1, 0, 1) */
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
    assert_non_null(pw);
    ss_orbit o;
    ss_error err = {0, ""};
    double t0 = now();
    int st = ss_orbit_from_attractor(pw, REST, 20, 1, 1e4, &o, &err);
    row *r = table_row("kappa_i = 0: the relative cycle", "orbit vs "
                       "simulation");
    r->seconds = now() - t0;
    ss_piecewise_free(pw);
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
    /* the simulation's last stick onsets, after 12 periods' transient */
    double t1 = NAN, t2 = NAN;
    for (size_t j = 0; j < a->n; j++)
        if (a->ev[j].to == SS_STICK) {
            t1 = t2;
            t2 = a->ev[j].t;
        }
    int drift = 0, stick = 0;
    for (int i = 0; st == SS_OK && i < 3; i++) {
        drift += o.trivial[i] == 2
                 && fabs(o.mult_re[i] - 1) < 1e-9 && o.mult_im[i] == 0;
        stick += o.trivial[i] == 1;
    }
    r->ev_err = st == SS_OK ? fabs(o.period - (t2 - t1)) : NAN;
    r->ev_bound = 1e-6;
    row_note(r, "period %.12g vs %.12g; residual %.2g; drift multiplier "
             "%d", st == SS_OK ? o.period : NAN, t2 - t1, o.residual, drift);
    row_finish(r, st == SS_OK && drift == 1 && stick == 1 && o.stable
                      && r->ev_err <= r->ev_bound
                      && o.residual <= 1e-10 * (1 + fabs(o.x[0])));
    pwrun_free(a);
    pwrun_free(b);
}


/* ---- issue 23.5: the branch in kappa_i reaches kappa_i = 0 ----------- */

/* The piecewise branch in kappa_i from 50 to 0 (kappa_p = 3000) in the
 * finite frame (continuation.h): it must land on 0 exactly, in few
 * points.  Its end there is checked against methods that know nothing of
 * the frame: the kappa_i = 0 model at Omega_0' = Omega_0 + I / kappa_p (I
 * the held torque, -c y1) has a cycle from the attractor (from rest, not
 * from the branch's point) with the same period, alpha_dot and twist at
 * stick onset; the rk8pd reference from that cycle's state turns the top
 * at the mean speed Omega_0 (the condition the integral action imposes
 * at every kappa_i > 0); and the branch's last points before 0 tend to the
 * end linearly in kappa_i (their extrapolation to 0 agrees to O(h^2)). */
static void kappa_i_branch_to_zero(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.kappa_p = 3000;
    p.kappa_i = 50;
    ss_error err = {0, ""};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
    assert_non_null(pw);
    ss_orbit o0;
    assert_int_equal(ss_orbit_from_attractor(pw, REST, 20, 1, 1e4, &o0,
                                             &err), SS_OK);
    ss_piecewise_free(pw);
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    assert_int_equal(ss_pw_cycle_map_init(&map, &ctx, &p, SS_RULE_PAPER,
                                          "kappa_i", &err), SS_OK);
    /* its values are a residual, not P: not to be composed */
    ss_cycle_map twice;
    ss_doubled_ctx dctx;
    assert_int_equal(ss_cycle_map_doubled(&twice, &dctx, &map, NULL),
                     SS_EINVAL);
    ss_cont_opts co = {.from = 50, .to = 0};
    ss_cont_result res;
    double t0 = now();
    int st = ss_continue_cycles(&map, o0.x, 50, &co, &res, &err);
    double secs = now() - t0;
    row *r = table_row("continue kappa_i 50 -> 0, kappa_p = 3000",
                       "frame vs orbit at Omega_0'");
    r->seconds = secs;
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
    assert_int_equal(st, SS_OK);
    const ss_cont_point *end = &res.points[res.npoints - 1];
    r->nev = (long)res.npoints;
    /* the independent cycle: kappa_i = 0, the held torque as Omega_0' */
    double c = ctx.ki_ref, I = -c * end->x[0];
    ss_params q = p;
    q.kappa_i = 0;
    q.Omega_0 = p.Omega_0 + I / p.kappa_p;
    pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, &err);
    assert_non_null(pw);
    ss_orbit o1;
    int st1 = ss_orbit_from_attractor(pw, REST, 20, 1, 1e4, &o1, &err);
    ss_piecewise_free(pw);
    double twist_b = end->x[2] - end->x[0], twist_o = o1.x[2] - o1.x[0];
    r->ev_err = st1 == SS_OK ? fabs(end->period - o1.period) / o1.period
                             : NAN;
    r->state_err = st1 == SS_OK
                       ? fmax(fabs(end->x[1] - o1.x[1]) / (1 + fabs(o1.x[1])),
                              fabs(twist_b - twist_o) / (1 + fabs(twist_o)))
                       : NAN;
    r->ev_bound = r->state_bound = 1e-10;
    row_note(r, "%zu points, end at %g; held torque %.6g N m, Omega_0' "
             "%.9g; orbit -s kappa_i=0 itself: period %.6g", res.npoints,
             end->param, I, q.Omega_0, 8.0657858173594779);
    row_finish(r, end->param == 0 && res.npoints < 100 && st1 == SS_OK
                      && r->ev_err <= r->ev_bound
                      && r->state_err <= r->state_bound);
    /* the drift's 1 at the end is marked, the other multipliers < 1 */
    int drift = 0;
    for (int i = 0; i < end->nmult; i++)
        drift += end->trivial[i] && fabs(end->mult_re[i] - 1) < 1e-9;
    assert_int_equal(drift, 1);
    assert_true(end->stable);

    /* the mean speed over five periods of that cycle, by the reference */
    double x0[4] = {o1.x[0], o1.x[1], o1.x[2], 0};
    refrun *ref = ref_run(&q, 0, x0, 5 * o1.period + 1e-3);
    double ta = NAN, aa = NAN;
    int onsets = 0;
    for (size_t j = 0; j < ref->n && j < MAXEV; j++)
        if (ref->ev[j].to == 0 && ++onsets == 5) {
            ta = ref->ev[j].t;
            aa = ref->ev[j].x[0];
        }
    r = table_row("continue kappa_i 50 -> 0, kappa_p = 3000",
                  "mean speed, rk8pd ref");
    r->seconds = NAN;
    snprintf(r->status, sizeof r->status, "%s",
             ref->status == 0 ? "SS_OK" : "ref failed");
    double mean = (aa - x0[0]) / ta;
    r->ev_err = fabs(ta - 5 * o1.period) / (1 + ta);
    r->state_err = fabs(mean - p.Omega_0) / p.Omega_0;
    r->ev_bound = 1e-9;
    r->state_bound = 1e-9;
    row_note(r, "mean alpha_dot %.12g vs Omega_0 %.12g", mean, p.Omega_0);
    row_finish(r, ref->status == 0 && onsets >= 5
                      && r->ev_err <= r->ev_bound
                      && r->state_err <= r->state_bound);
    refrun_free(ref);

    /* kappa_i -> 0: the last two points before the end extrapolated to
     * 0 linearly; the error must be the quadratic term's, estimated by
     * the second divided difference over the last three points before it,
     * c2 (0 - a)(0 - b), within a factor 3 */
    assert_true(res.npoints >= 4);
    const ss_cont_point *z = &res.points[res.npoints - 4],
                        *a = &res.points[res.npoints - 3],
                        *b = &res.points[res.npoints - 2];
    double dab = (b->period - a->period) / (b->param - a->param),
           dza = (a->period - z->period) / (a->param - z->param),
           c2 = (dab - dza) / (b->param - z->param);
    double ext = b->period + (0 - b->param) * dab;
    double quad = fabs(c2 * a->param * b->param);
    r = table_row("continue kappa_i 50 -> 0, kappa_p = 3000",
                  "kappa_i -> 0, extrapolated");
    snprintf(r->status, sizeof r->status, "SS_OK");
    r->ev_err = fabs(ext - end->period) / end->period;
    r->ev_bound = 3 * quad / end->period + 1e-13;
    row_note(r, "from kappa_i = %.4g and %.4g: %.12g vs the end %.12g; "
             "quadratic term %.2g", a->param, b->param, ext, end->period,
             quad / end->period);
    row_finish(r, r->ev_err <= r->ev_bound
                      && r->ev_err >= quad / end->period / 3);
    ss_cont_result_free(&res);
    ss_pw_cycle_ctx_release(&ctx);
}

/* ---- issue 23.6: near-tangent releases ------------------------------- */

/* The stick's alpha in long double, independently of the closed form: its
 * Taylor series (40 terms, steps of 1 / (8 (omega + 2 gamma))), from
 * J_T alpha'' = -kappa_p (alpha' - Omega_0) - kappa_i (alpha - Omega_0 t)
 * - k (alpha - theta) - beta_v alpha' with theta frozen at 0.  Truncation
 * (1/8)^40 / 40! and rounding (1e-19 per step, a few hundred steps) leave
 * u within 1e-15 N m: a thousandth of the double's ulp of W S_f. */
typedef struct ld_stick {
    long double JT, kp, ki, k, bv, W0, h;
} ld_stick;

static long double ld_stick_u(const ld_stick *c, long double a, long double v,
                              long double s, long double *du)
{
    long double t = 0, ca = -(c->ki + c->k) / c->JT,
                cv = -(c->kp + c->bv) / c->JT;
    while (t < s) {
        long double h = s - t < c->h ? s - t : c->h, co[40];
        co[0] = a;
        co[1] = v;
        for (int n = 0; n + 2 < 40; n++) {
            long double f = n == 0 ? (c->kp * c->W0 + c->ki * c->W0 * t)
                                         / c->JT
                            : n == 1 ? c->ki * c->W0 / c->JT
                                     : 0;
            co[n + 2] = (f + ca * co[n] + cv * (n + 1) * co[n + 1])
                        / ((n + 1.0L) * (n + 2.0L));
        }
        a = v = 0;
        for (int n = 39; n >= 0; n--)
            a = a * h + co[n];
        for (int n = 39; n >= 1; n--)
            v = v * h + n * co[n];
        t = s - t <= c->h ? s : t + h;
    }
    long double acc = (-c->kp * (v - c->W0) - c->ki * (a - c->W0 * s)
                       - c->k * a - c->bv * v)
                      / c->JT;
    if (du)
        *du = c->k * v + c->bv * acc;
    return c->k * a + c->bv * v;
}

/* A stick from theta' = 0 with alpha' = V0 > Omega_0: u rises to a peak,
 * then falls.  W S_f is set just below the peak, by eps of it (8e-3 N m
 * down to 8e-10 N m), so that the release's crossing grows tangent; at eps
 * = 0 it is tangent within rounding (either answer is right there, and
 * the grazing flag only near it), at eps < 0 there is no release there.  Each release against the long double root of u = W
 * S_f: the closed form had placed them up to 6e-8 (relative) early where
 * u was 1.3e-10 N m short (64 eps of the event scale: its rounding
 * tolerance, taken as a root with the slope still resolved).  Now |u(t) -
 * W S_f| at the placed time, in long double, is within 2 eps W S_f (the
 * double's rounding of u there; the time is then within that over |u'|,
 * which no double evaluation of u can better). */
static void near_tangent_release(void **state)
{
    (void)state;
    static const double v0s[2] = {20, 30};
    for (int k = 0; k < 2; k++) {
        ss_params p = slipstick();
        ld_stick c = {p.J_T, p.kappa_p, p.kappa_i, p.k, p.beta_v,
                      p.Omega_0, 0};
        long double om = sqrtl((c.ki + c.k) / c.JT);
        c.h = 1 / (8 * (om + (c.kp + c.bv) / c.JT));
        long double du, lo, hi, spk;
        /* the first maximum of u: u' changes sign, bisected */
        double s = 0.001;
        for (; s < 20; s += 0.001) {
            ld_stick_u(&c, 0, v0s[k], s, &du);
            if (du < 0)
                break;
        }
        assert_true(s < 20);
        lo = s - 0.001;
        hi = s;
        for (int i = 0; i < 100; i++) {
            long double m = (lo + hi) / 2;
            ld_stick_u(&c, 0, v0s[k], m, &du);
            *(du > 0 ? &lo : &hi) = m;
        }
        spk = (lo + hi) / 2;
        long double upk = ld_stick_u(&c, 0, v0s[k], spk, NULL);
        const double x0[4] = {0, v0s[k], 0, 0};
        double worst = 0, worst_t = 0, t0 = now();
        int n = 0, ng = 0, bad = 0;
        for (int e = -1; e <= 60; e++) {
            /* eps = 1e-6 .. 1e-13 log-spaced, then 0 and -1e-12 */
            double ep = e < 60 ? pow(10, -6 - 7.0 * (e < 0 ? 0 : e) / 59)
                               : 0;
            if (e == -1)
                ep = -1e-12;
            ss_params q = p;
            q.S_f = (double)(upk * (1 - ep) / q.W);
            long double ws = (long double)(q.W * q.S_f);
            ss_piecewise *pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, NULL);
            assert_non_null(pw);
            assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
            ss_event ev;
            ss_error err = {0, ""};
            int st = ss_piecewise_find_event(pw, 60, &ev, &err);
            ss_piecewise_free(pw);
            assert_int_equal(st, SS_OK);
            n++;
            long double tau = 64 * DBL_EPSILON * ws; /* the locator's */
            if (ws - upk > tau) {
                /* short of the peak: the release is a later one */
                bad += !(ev.t > spk + 0.1);
                continue;
            }
            if (fabsl(ws - upk) <= tau || ev.grazing) {
                /* tangent within rounding: either is right; the flag
                 * only near it (the locator's slope test, sqrt(2 m2
                 * tau) with m2 >= |u''|, flags overshoots below m2 /
                 * |u''| tau) */
                ng += ev.grazing;
                bad += ev.grazing && !(upk - ws <= 1e-9 * ws);
                continue;
            }
            long double off = fabsl(ld_stick_u(&c, 0, v0s[k], ev.t, NULL)
                                    - ws);
            long double a = 0, b = spk; /* the reference root */
            for (int i = 0; i < 100; i++) {
                long double m = (a + b) / 2;
                *(ld_stick_u(&c, 0, v0s[k], m, NULL) < ws ? &a : &b) = m;
            }
            double dt = (double)fabsl(ev.t - (a + b) / 2) / (1 + ev.t);
            worst_t = fmax(worst_t, dt);
            worst = fmax(worst, (double)(off / (DBL_EPSILON * ws)));
            bad += !(off <= 2 * DBL_EPSILON * ws);
        }
        char name[64];
        snprintf(name, sizeof name, "near-tangent releases, alpha' = %g",
                 v0s[k]);
        row *r = table_row(name, "closed form vs long double");
        r->seconds = now() - t0;
        snprintf(r->status, sizeof r->status, "SS_OK");
        r->nev = n;
        r->ev_err = worst_t;
        row_note(r, "|u(t) - W S_f| <= %.2g eps W S_f (bound 2); %d "
                 "grazing", worst, ng);
        row_finish(r, bad == 0);
    }
}


/* theta_dot in long double, independently of the closed form: the slip+
 * system y' = A y + b in deviations (p, p', q, q') by its Taylor series,
 * 40 terms, steps of 1 / 8 of a bound om of the system's rates, as
 * ld_stick_u. */
static long double ld_slip_theta_dot(const ss_params *p, const double x0[4],
                                     long double s)
{
    long double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v,
                kp = p->kappa_p, ki = p->kappa_i, W0 = p->Omega_0,
                wcf = (long double)p->W * p->C_f;
    long double y[4] = {x0[0], x0[1] - W0, x0[2], x0[3] - W0};
    long double om = sqrtl((k + ki) / JT + k / JB) + (kp + 2 * bv) / JT
                     + bv / JB;
    long double hmax = 1 / (8 * om), t = 0;
    while (t < s) {
        long double h = s - t < hmax ? s - t : hmax, c[40][4];
        for (int i = 0; i < 4; i++)
            c[0][i] = y[i];
        for (int n = 0; n + 1 < 40; n++) {
            const long double *z = c[n];
            long double u = k * (z[0] - z[2]) + bv * (z[1] - z[3]);
            c[n + 1][0] = z[1] / (n + 1);
            c[n + 1][1] = -(kp * z[1] + ki * z[0] + u) / JT / (n + 1);
            c[n + 1][2] = z[3] / (n + 1);
            c[n + 1][3] = (u - (n == 0 ? wcf : 0)) / JB / (n + 1);
        }
        for (int i = 0; i < 4; i++) {
            long double a = 0;
            for (int n = 39; n >= 0; n--)
                a = a * h + c[n][i];
            y[i] = a;
        }
        t = s - t <= hmax ? s : t + h;
    }
    return W0 + y[3];
}

/* Near-tangent slip ends: slip_dip_start's dips of depth 1e-4 down to
 * 1e-13 rad/s below theta_dot = 0 (and as far above), against the long
 * double integration from the same state: a non-grazing end is placed
 * where |theta_dot| (long double) is within 4 eps Omega_0, the double's
 * rounding of theta_dot there (its terms reach 2 Omega_0; 2.6 measured;
 * the time is then within that over |theta''|, 1e-13 relative at 1e-4 and
 * 3e-11 at 1e-9 rad/s); a dip above 0 by more than the locator's
 * rounding (64 eps Omega_0) is not an end; the grazing flag only within
 * 1e-9 rad/s of tangent. */
static void near_tangent_slip_end(void **state)
{
    (void)state;
    ss_params p = slipstick();
    double worst = 0, worst_t = 0, t0 = now();
    int n = 0, ng = 0, bad = 0;
    for (int e = 0; e < 40; e++)
        for (int sg = -1; sg <= 1; sg += 2) {
            double m = sg * pow(10, -4 - 9.0 * e / 39), x0[4];
            slip_dip_start(&p, m, x0);
            ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, NULL);
            assert_non_null(pw);
            assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
            ss_event ev;
            ss_error err = {0, ""};
            int st = ss_piecewise_find_event(pw, 20.0, &ev, &err);
            ss_piecewise_free(pw);
            n++;
            double tau = 64 * DBL_EPSILON * p.Omega_0;
            if (st != SS_OK) {
                bad += !(st == SS_NEVER || st == SS_HORIZON) || m < -tau;
                continue;
            }
            if (ev.grazing) {
                ng++;
                bad += !(fabs(m) <= 1e-9);
                continue;
            }
            long double g = ld_slip_theta_dot(&p, x0, ev.t);
            if (ev.t > 1.5) { /* a later end: no crossing at the dip */
                bad += m < -tau;
                continue;
            }
            if (m > tau) { /* above 0 at the dip: no end there */
                bad++;
                continue;
            }
            worst = fmax(worst, (double)(fabsl(g) / (DBL_EPSILON * p.Omega_0)));
            bad += !(fabsl(g) <= 4 * DBL_EPSILON * p.Omega_0);
            /* (the time, against the long double root by bisection) */
            long double a = 0, b = 1; /* (the dip's minimum) */
            if (!(ld_slip_theta_dot(&p, x0, b) < 0))
                continue;
            for (int i = 0; i < 100; i++) {
                long double mid = (a + b) / 2;
                *(ld_slip_theta_dot(&p, x0, mid) > 0 ? &a : &b) = mid;
            }
            worst_t = fmax(worst_t, (double)fabsl(ev.t - (a + b) / 2)
                                        / (1 + ev.t));
        }
    row *r = table_row("near-tangent slip ends (dips 1e-4 to 1e-13 rad/s)",
                       "closed form vs long double");
    r->seconds = now() - t0;
    snprintf(r->status, sizeof r->status, "SS_OK");
    r->nev = n;
    r->ev_err = worst_t;
    row_note(r, "|theta_dot(t)| <= %.2g eps Omega_0 (bound 4); %d grazing",
             worst, ng);
    row_finish(r, bad == 0);
}

/* ---- the smooth model on stiff settings (issue 23) -------------------- */

/* One smooth run with the phase changes logged: counts of events whose
 * `from` equals `to`, of reversals, the last threshold events' times. */
typedef struct smx {
    int status;
    char msg[256];
    size_t n, same, reversals, thresholds;
    double t_thr[64];          /* the first threshold events */
    int lev_thr[64];
    double x_end[4], t_end, seconds;
    ss_smooth_stats stats;
    int finite;
} smx;

static int smx_event(const ss_smooth_event *ev, void *ctx)
{
    smx *r = ctx;
    r->finite &= finite4(ev->x) && isfinite(ev->t);
    r->n++;
    r->same += ev->from == ev->to && ev->kind != SS_SMOOTH_REVERSAL;
    if (ev->kind == SS_SMOOTH_REVERSAL)
        r->reversals++;
    else {
        if (r->thresholds < 64) {
            r->t_thr[r->thresholds] = ev->t;
            r->lev_thr[r->thresholds] = ev->direction;
        }
        r->thresholds++;
    }
    /* a reversal inside the band is stick -> stick by definition; any
     * other event from a phase to itself is counted in `same` */
    return r->n > 100000 ? SS_ECASCADE : 0;
}

static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void smx_run(const ss_params *p, const char *stepper, double tol,
                    int reversals, double t_end, smx *r)
{
    memset(r, 0, sizeof *r);
    ss_smooth_options o;
    ss_smooth_result res;
    ss_error err = {0, ""};
    ss_smooth_options_default(&o);
    o.stepper = stepper;
    if (tol > 0)
        o.rtol = o.atol = tol;
    o.report_reversals = reversals;
    o.max_steps = 2000000;
    o.on_event = smx_event;
    o.ctx = r;
    r->finite = 1;
    double c0 = cpu_seconds();
    r->status = ss_smooth_run(p, 0.0, REST_SM, t_end, &o, &res, &err);
    r->seconds = cpu_seconds() - c0;
    r->finite &= finite4(res.x);
    memcpy(r->x_end, res.x, sizeof r->x_end);
    r->t_end = res.t;
    r->stats = res.stats;
    snprintf(r->msg, sizeof r->msg, "%s", err.message);
}

static long smx_work(const smx *r)
{
    return (long)(r->stats.rhs_evals + r->stats.jac_evals
                  + r->stats.aux_rhs_evals + r->stats.aux_jac_evals);
}

/* Threshold events of a against b: the same sequence, largest time
 * difference relative to 1 + |t| (NAN if the sequences differ). */
static double smx_event_err(const smx *a, const smx *b)
{
    if (a->thresholds != b->thresholds || a->thresholds > 64)
        return NAN;
    double e = 0;
    for (size_t i = 0; i < a->thresholds; i++) {
        if (a->lev_thr[i] != b->lev_thr[i])
            return NAN;
        e = fmax(e, fabs(a->t_thr[i] - b->t_thr[i]) / (1 + fabs(b->t_thr[i])));
    }
    return e;
}

/* J_B = 0.01 (|lambda| = W F'(0) / J_B = 7.8e6 /s in quasi-stick), 0-10 s
 * from rest: rk8pd took 84 s; the default must notice the stiffness and
 * change to its implicit stepper.  The default at 1e-8 and bsimp at 1e-8
 * against two implicit references at 1e-12 (bsimp, msbdf: different
 * methods, whose agreement is checked first).  The default's work (right-
 * hand sides and Jacobians, polishing included) must be within 3 times
 * bsimp's: a count, not a time (the time is in the table and in make
 * bench). */
static void stiff_smooth_default(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.J_B = 0.01;
    const double T = 10, ev_bound = 1e-6, state_bound = 1e-5;
    static smx ref, alt, def, bs;
    smx_run(&p, "bsimp", 1e-12, 0, T, &ref);
    smx_run(&p, "msbdf", 1e-12, 0, T, &alt);
    row *r = table_row("J_B = 0.01, smooth, 0-10 s", "refs bsimp/msbdf 1e-12");
    snprintf(r->status, sizeof r->status, "%s/%s", ss_status_name(ref.status),
             ss_status_name(alt.status));
    r->nev = (long)alt.thresholds;
    r->nref = (long)ref.thresholds;
    r->ev_err = smx_event_err(&alt, &ref);
    r->state_err = state_err(alt.x_end, ref.x_end);
    r->ev_bound = ev_bound / 10;
    r->state_bound = state_bound / 10;
    r->work = smx_work(&ref);
    r->seconds = ref.seconds;
    row_note(r, "the two references agree");
    row_finish(r, ref.status == SS_OK && alt.status == SS_OK && ref.finite
                      && alt.finite && ref.thresholds >= 2
                      && r->ev_err <= ev_bound / 10
                      && r->state_err <= state_bound / 10);

    static smx ms;
    smx_run(&p, NULL, 0, 0, T, &def);
    smx_run(&p, "bsimp", 0, 0, T, &bs);
    /* msbdf stopped at t = 0.704 with "step size underflow": Brent asked
     * the implicit polisher for a step of one ulp (smooth_run.c,
     * short_step) */
    smx_run(&p, "msbdf", 0, 0, T, &ms);
    const smx *runs[3] = {&def, &bs, &ms};
    const char *names[3] = {"default (auto) 1e-8", "bsimp 1e-8",
                            "msbdf 1e-8"};
    for (int i = 0; i < 3; i++) {
        const smx *s = runs[i];
        r = table_row("J_B = 0.01, smooth, 0-10 s", names[i]);
        snprintf(r->status, sizeof r->status, "%s",
                 ss_status_name(s->status));
        r->nev = (long)s->thresholds;
        r->nref = (long)ref.thresholds;
        r->ev_err = smx_event_err(s, &ref);
        r->state_err = state_err(s->x_end, ref.x_end);
        r->ev_bound = ev_bound;
        r->state_bound = state_bound;
        r->work = smx_work(s);
        r->seconds = s->seconds;
        int pass = s->status == SS_OK && s->finite && s->same == 0
                   && r->ev_err <= ev_bound && r->state_err <= state_bound;
        if (i == 0) {
            row_note(r, "%lu of %lu steps implicit, %lu/%lu switches; work "
                     "%.2f of bsimp's", s->stats.implicit_steps,
                     s->stats.steps, s->stats.to_implicit,
                     s->stats.to_explicit,
                     (double)smx_work(s) / (double)smx_work(&bs));
            pass = pass && s->stats.to_implicit >= 1
                   && s->stats.implicit_steps > 0
                   && smx_work(s) <= 3 * smx_work(&bs);
        } else
            row_note(r, "%lu steps, %lu Jacobians", s->stats.steps,
                     s->stats.jac_evals);
        row_finish(r, pass);
    }
}

/* Chattering: W = 1e9 and J_B = 1e-6 from rest, where theta_dot creeps
 * within the integration's resolution of 0 and crossed it at every step
 * (24,564 stick -> stick events in 0.14 s; 2.78 million).  The default
 * with events: a handful, none from a phase to itself, the same threshold
 * events as bsimp at 1e-12; with reversals requested, their count bounded
 * by the hysteresis. */
static void chatter_case(const char *name, const char *param, double value)
{
    ss_params p;
    ss_params_default(&p);
    assert_int_equal(ss_params_set(&p, param, value, NULL), SS_OK);
    const double T = 10, ev_bound = 1e-6;
    static smx ref, def, rev;
    smx_run(&p, "bsimp", 1e-12, 0, T, &ref);
    smx_run(&p, NULL, 0, 0, T, &def);
    smx_run(&p, NULL, 0, 1, T, &rev);
    row *r = table_row(name, "default (auto) 1e-8, events");
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(def.status));
    r->nev = (long)def.n;
    r->nref = (long)ref.thresholds;
    r->ev_err = smx_event_err(&def, &ref);
    r->state_err = state_err(def.x_end, ref.x_end);
    r->ev_bound = ev_bound;
    r->state_bound = 1e-5;
    r->work = smx_work(&def);
    r->seconds = def.seconds;
    row_note(r, "%zu same-phase events; %lu of %lu steps implicit", def.same,
             def.stats.implicit_steps, def.stats.steps);
    row_finish(r, def.status == SS_OK && ref.status == SS_OK && def.finite
                      && def.same == 0 && def.reversals == 0
                      && def.n <= 50 && r->ev_err <= ev_bound
                      && r->state_err <= 1e-5);
    r = table_row(name, "default, reversals requested");
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(rev.status));
    r->nev = (long)rev.n;
    r->nref = (long)ref.thresholds;
    r->ev_err = smx_event_err(&rev, &ref);
    r->work = smx_work(&rev);
    r->seconds = rev.seconds;
    row_note(r, "%zu reversals (hysteresis), %zu same-phase others",
             rev.reversals, rev.same);
    row_finish(r, rev.status == SS_OK && rev.finite && rev.same == 0
                      && rev.reversals <= 40 && r->ev_err <= ev_bound);
}

static void chatter_huge_weight(void **state)
{
    (void)state;
    chatter_case("W = 1e9, smooth, 0-10 s", "W", 1e9);
}

static void chatter_tiny_bit_inertia(void **state)
{
    (void)state;
    chatter_case("J_B = 1e-6, smooth, 0-10 s", "J_B", 1e-6);
}

/* The analytic Jacobian handed to GSL's implicit steppers, against central
 * differences, on the stiff settings and near theta_dot = 0 (where (6) is
 * steepest: F'(0) = beta (1 + A)) and at the friction peak.  The
 * differences are extrapolated (Richardson) from steps h and h / 2; the
 * bound allows 1e-6 of the column's scale. */
static void central(const ss_params *p, const double y[4], int j, double h,
                    double d[4])
{
    double yp[4], ym[4], fp[4], fm[4];
    memcpy(yp, y, sizeof yp);
    memcpy(ym, y, sizeof ym);
    yp[j] += h;
    ym[j] -= h;
    assert_int_equal(ss_smooth_rotating_rhs(p, yp, fp), SS_OK);
    assert_int_equal(ss_smooth_rotating_rhs(p, ym, fm), SS_OK);
    for (int i = 0; i < 4; i++)
        d[i] = (fp[i] - fm[i]) / (2 * h);
}

static void jacobian_stiff_vs_differences(void **state)
{
    (void)state;
    const char *nm[3] = {"J_B", "J_B", "W"};
    const double val[3] = {0.01, 1e-6, 1e9};
    const double v[5] = {0.0, 1e-9, -1e-6, 0.2485, 13.09};
    for (int c = 0; c < 3; c++) {
        ss_params p;
        ss_params_default(&p);
        assert_int_equal(ss_params_set(&p, nm[c], val[c], NULL), SS_OK);
        for (int k = 0; k < 5; k++) {
            double y[4] = {-0.3, 0.02, -0.31, v[k] - p.Omega_0}, J[16];
            ss_smooth_rotating_jacobian(&p, y, J);
            for (int j = 0; j < 4; j++) {
                /* Richardson on h and h/2: the truncation error falls to
                 * h^4, the rounding stays eps |f| / h */
                double h = 1e-5 * (1 + fabs(y[j])), d1[4], d2[4], scale = 0;
                central(&p, y, j, h, d1);
                central(&p, y, j, h / 2, d2);
                for (int i = 0; i < 4; i++)
                    scale = fmax(scale, fabs(J[4 * i + j]));
                for (int i = 0; i < 4; i++) {
                    double fd = (4 * d2[i] - d1[i]) / 3;
                    if (!(fabs(fd - J[4 * i + j]) <= 1e-6 * (scale + 1)))
                        fail_msg("%s = %g, theta_dot = %g: dF/dy[%d][%d] "
                                 "analytic %.10g, differences %.10g", nm[c],
                                 val[c], v[k], i, j, J[4 * i + j], fd);
                }
            }
        }
    }
}

/* orbit --model smooth -s W=1e9 gave no answer in 60 s: the section map's
 * rk8pd crawls at its stability limit over the 300 s transient.  It must
 * end, within its step budget, with a result or a named reason; and the
 * stop flag must end it as well.  Counted by the progress callback (every
 * 4096 steps), not timed. */
typedef struct orbit_watch {
    unsigned long calls, last_steps;
    int stop_after;
    volatile sig_atomic_t *stop;
} orbit_watch;

static int orbit_progress(double t, double t_max, unsigned long steps,
                          void *ctx)
{
    orbit_watch *w = ctx;
    (void)t, (void)t_max;
    w->calls++;
    w->last_steps = steps;
    if (w->stop_after && w->calls >= (unsigned long)w->stop_after)
        *w->stop = 1;
    return 0;
}

static void orbit_bounded(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.W = 1e9;
    ss_smooth_cycle_opts o;
    ss_smooth_cycle_opts_default(&o);
    const unsigned long budget = 20000;
    o.max_steps = budget;
    orbit_watch w = {0, 0, 0, NULL};
    o.on_progress = orbit_progress;
    o.progress_ctx = &w;
    ss_smooth_orbit orb;
    ss_error err = {0, ""};
    double c0 = cpu_seconds();
    int st = ss_smooth_orbit_from_attractor(&p, &o, REST_SM, 0, &orb, &err);
    row *r = table_row("W = 1e9, smooth orbit", "section map, budget 20000");
    r->seconds = cpu_seconds() - c0;
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
    row_note(r, "%s", err.message);
    /* a result, or the budget's named reason; never more than the budget */
    int pass = (st == SS_OK || st == SS_EMAXITER)
               && w.calls <= budget / 4096 && w.last_steps <= budget;
    row_finish(r, st == SS_EMAXITER ? (pass ? 2 : 0) : pass);
    assert_true(st == SS_OK || st == SS_EMAXITER);

    volatile sig_atomic_t stop = 0;
    o.max_steps = 0; /* the default budget: the stop flag ends it first */
    w = (orbit_watch){0, 0, 2, &stop};
    o.stop = &stop;
    st = ss_smooth_orbit_from_attractor(&p, &o, REST_SM, 0, &orb, &err);
    assert_int_equal(st, SS_EINTERRUPT);
    assert_int_equal(w.calls, 2);

    /* J_B = 1e-6 (a slip of 1.8e-4 s in each 2.66 s, by the simulation's
     * auto stepper): the same bound, the same named reason, in no more
     * steps (collocation starts from that flow: tests/cli.sh) */
    ss_params_default(&p);
    p.J_B = 1e-6;
    o.stop = NULL;
    o.max_steps = budget;
    w = (orbit_watch){0, 0, 0, NULL};
    c0 = cpu_seconds();
    st = ss_smooth_orbit_from_attractor(&p, &o, REST_SM, 0, &orb, &err);
    r = table_row("J_B = 1e-6, smooth orbit", "section map, budget 20000");
    r->seconds = cpu_seconds() - c0;
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
    row_note(r, "%s", err.message);
    pass = (st == SS_OK || st == SS_EMAXITER)
           && w.calls <= budget / 4096 && w.last_steps <= budget;
    row_finish(r, st == SS_EMAXITER ? (pass ? 2 : 0) : pass);
    assert_true(st == SS_OK || st == SS_EMAXITER);
}

/* Issue 23.3 for the piecewise orbit: a transient of 1e9 stick onsets
 * (hours) is watched: its progress calls come every 256 events with the
 * onsets seen, and the stop flag, set by the third, ends it at once with
 * SS_EINTERRUPT and no cycle.  Watched but never stopped, the search is
 * the unwatched one's, bit for bit. */
static void orbit_transient_watched(void **state)
{
    (void)state;
    ss_params p = slipstick();
    ss_error err = {0, ""};
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
    assert_non_null(pw);
    volatile sig_atomic_t stop = 0;
    orbit_watch w = {0, 0, 3, &stop};
    ss_orbit_watch ow = {&stop, orbit_progress, &w};
    ss_orbit o;
    double t0 = now();
    int st = ss_orbit_from_attractor_watched(pw, REST, 1000000000, 1, 1e4,
                                             &ow, &o, &err);
    row *r = table_row("orbit, 1e9 stick onsets of transient",
                       "stop flag at the 3rd progress");
    r->seconds = now() - t0;
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
    row_note(r, "%lu progress calls, %lu onsets: %s", w.calls, w.last_steps,
             err.message);
    row_finish(r, st == SS_EINTERRUPT && w.calls == 3 && w.last_steps > 0);
    ss_orbit a, b;
    stop = 0;
    w = (orbit_watch){0, 0, 0, NULL};
    assert_int_equal(ss_orbit_from_attractor_watched(pw, REST, 2000, 1, 1e4,
                                                     &ow, &a, &err), SS_OK);
    assert_int_equal(ss_orbit_from_attractor(pw, REST, 2000, 1, 1e4, &b,
                                             &err), SS_OK);
    assert_true(w.calls > 0);
    assert_memory_equal(a.x, b.x, sizeof a.x);
    assert_true(a.period == b.period);
    ss_piecewise_free(pw);
}


/* ---- the stiff smooth cycle, by collocation, against msbdf ------------- */

/* The reference: GSL's msbdf (variable-order BDF, the analytic Jacobian;
 * not the bsimp and auto that the library's stiff route uses) at 1e-12
 * from the section state x (q' = 0) to the next upward crossing of
 * q' = 0, located by bisection on re-integrations from the step's start
 * to 1e-13 of the step.  P: the section state there, T: the return time,
 * vmax: the largest theta_dot at the step ends (a lower bound). */
static int ref_ode_f(double t, const double y[], double f[], void *vp)
{
    (void)t;
    return ss_smooth_rotating_rhs(vp, y, f) == SS_OK ? GSL_SUCCESS
                                                     : GSL_EBADFUNC;
}

static int ref_ode_j(double t, const double y[], double *J, double *dfdt,
                     void *vp)
{
    (void)t;
    ss_smooth_rotating_jacobian(vp, y, J);
    memset(dfdt, 0, 4 * sizeof *dfdt);
    return GSL_SUCCESS;
}

static int ref_return(const ss_params *p, const double x[3], double P[3],
                      double *T, double *vmax)
{
    ss_params q = *p;
    gsl_odeiv2_system sys = {ref_ode_f, ref_ode_j, 4, &q};
    const double tol = 1e-12;
    /* the stepping driver's own step, control and evolve (msbdf wants
     * its driver set) */
    gsl_odeiv2_driver *dm = gsl_odeiv2_driver_alloc_y_new(
        &sys, gsl_odeiv2_step_msbdf, 1e-9, tol, tol);
    gsl_odeiv2_step *s = dm->s;
    gsl_odeiv2_control *c = dm->c;
    gsl_odeiv2_evolve *e = dm->e;
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(
        &sys, gsl_odeiv2_step_msbdf, 1e-9, tol, tol);
    double y[4] = {x[0], x[1], x[2], 0}, t = 0, h = 1e-9;
    int st = -1, left = 0;
    unsigned long steps = 0;
    *vmax = -HUGE_VAL;
    while (t < 1e7 && steps++ < 5000000UL) {
        double ya[4], ta = t;
        memcpy(ya, y, sizeof ya);
        if (gsl_odeiv2_evolve_apply(e, c, s, &sys, &t, 1e7, &h, y)
            != GSL_SUCCESS)
            break;
        *vmax = fmax(*vmax, y[3] + p->Omega_0);
        if (y[3] < 0)
            left = 1;   /* below the section: the return is the next rise */
        if (!(left && ya[3] < 0 && y[3] >= 0))
            continue;
        double lo = 0, hi = t - ta, yb[4];
        while (hi - lo > 1e-13 * (t - ta)) {
            double mid = 0.5 * (lo + hi), tm = 0;
            memcpy(yb, ya, sizeof yb);
            gsl_odeiv2_driver_reset(d);
            if (gsl_odeiv2_driver_apply(d, &tm, mid, yb) != GSL_SUCCESS)
                goto out;
            if (yb[3] < 0)
                lo = mid;
            else
                hi = mid;
        }
        double tm = 0;
        memcpy(yb, ya, sizeof yb);
        gsl_odeiv2_driver_reset(d);
        if (gsl_odeiv2_driver_apply(d, &tm, hi, yb) != GSL_SUCCESS)
            goto out;
        memcpy(P, yb, 3 * sizeof *P);
        *T = ta + hi;
        st = 0;
        break;
    }
out:
    gsl_odeiv2_driver_free(d);
    gsl_odeiv2_driver_free(dm);
    return st;
}

/* orbit --model smooth at W = 1e9 and J_B = 1e-6 ended in SS_EMAXITER
 * (rk8pd at its stability limit; issue 23.3).  Collocation, started from
 * the auto stepper's attractor and one period by bsimp, must find the
 * cycle; msbdf from its section state must return to it (closure), in
 * its period, with its max theta_dot, and the multipliers of the
 * reference return map by central differences must be the collocation's.
 * The bounds: closure and period 1e-7 relative (the mesh's error
 * estimate 1e-3 of the range, Newton 1e-10), theta_dot's peak 1e-4
 * (the reference samples step ends only), multipliers 2e-3 absolute
 * (the differences' step 1e-5 of the state: their truncation ~1e-10 x
 * the map's curvature, their noise 1e-12 / 1e-5). */
static void stiff_cycle_case(const char *name, const char *param, double v,
                             int named_ok)
{
    ss_params p;
    ss_params_default(&p);
    assert_int_equal(ss_params_set(&p, param, v, NULL), SS_OK);
    ss_cycle_model_opts mo;
    ss_cycle_model_opts_default(&mo);
    ss_cycle cy;
    ss_error err = {0, ""};
    double t0 = now();
    int st = ss_cycle_collocation->from_attractor(&p, &mo, REST_SM, &cy,
                                                  &err);
    row *r = table_row(name, "collocation vs msbdf 1e-12");
    r->seconds = now() - t0;
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
    if (st != SS_OK) {
        /* beyond the stiff start's reach: a named reason, no cycle */
        row_note(r, "%s", err.message);
        row_finish(r, named_ok && (st == SS_EMAXITER || st == SS_ESTEP)
                          && err.message[0] ? 2 : 0);
        return;
    }
    double P[3], T, vmax;
    int rs = ref_return(&p, cy.x, P, &T, &vmax);
    double scale = 1;
    for (int i = 0; i < 3; i++)
        scale = fmax(scale, fabs(cy.x[i]));
    double clo = 0;
    for (int i = 0; i < 3; i++)
        clo = fmax(clo, fabs(P[i] - cy.x[i]) / scale);
    double Terr = fabs(T - cy.period) / cy.period;
    double verr = (cy.max_theta_dot - vmax) / cy.max_theta_dot;
    /* the return map's Jacobian by central differences */
    double DP[9];
    int ok = rs == 0;
    for (int j = 0; j < 3 && ok; j++) {
        double xp[3], xm[3], Pp[3], Pm[3], Tj, vj;
        double hj = 1e-5 * (1 + fabs(cy.x[j]));
        memcpy(xp, cy.x, sizeof xp);
        memcpy(xm, cy.x, sizeof xm);
        xp[j] += hj;
        xm[j] -= hj;
        ok = ref_return(&p, xp, Pp, &Tj, &vj) == 0
             && ref_return(&p, xm, Pm, &Tj, &vj) == 0;
        for (int i = 0; i < 3 && ok; i++)
            DP[3 * i + j] = (Pp[i] - Pm[i]) / (2 * hj);
    }
    double wr[3] = {0}, wi[3] = {0}, vl[9], vr[9];
    if (ok)
        ok = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 3, DP, 3, wr, wi, vl,
                           3, vr, 3) == 0;
    /* moduli, descending, both sides */
    double a[3], b[3];
    for (int i = 0; i < 3; i++) {
        a[i] = hypot(cy.mult_re[i], cy.mult_im[i]);
        b[i] = hypot(wr[i], wi[i]);
    }
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++) {
            if (a[j] > a[i]) { double z = a[i]; a[i] = a[j]; a[j] = z; }
            if (b[j] > b[i]) { double z = b[i]; b[i] = b[j]; b[j] = z; }
        }
    double merr = 0;
    for (int i = 0; i < 3; i++)
        merr = fmax(merr, fabs(a[i] - b[i]));
    r->ev_err = Terr;
    r->state_err = clo;
    r->ev_bound = 1e-7;
    r->state_bound = 1e-7;
    row_note(r, "T %.12g (ref %.12g), max theta_dot %.9g (ref >= %.9g), "
             "|mult| %.5g %.3g %.3g (ref %.5g %.3g %.3g)", cy.period, T,
             cy.max_theta_dot, vmax, a[0], a[1], a[2], b[0], b[1], b[2]);
    if (verbose())
        fprintf(stderr, "%s: period err %.3g, closure %.3g, peak %.3g, "
                "multipliers %.3g\n", name, Terr, clo, verr, merr);
    row_finish(r, ok && cy.stable && Terr <= 1e-7 && clo <= 1e-7
                      && verr >= -1e-9 && verr <= 1e-4 && merr <= 2e-3);
}

static void stiff_cycle_huge_weight(void **state)
{
    (void)state;
    stiff_cycle_case("W = 1e9, smooth orbit", "W", 1e9, 0);
}

/* The branch from the W = 1e9 cycle toward 8e8 (continue --model smooth
 * -s W=1e9 --param W): on main its steps collapsed after 11 points, at
 * 999921852, the secant's predictions beyond Newton's reach on the mesh
 * (the cycle's layers, 6e-7 s wide, move with W; src/bvp_cont.c).  It
 * must reach 8e8, and its points must be msbdf's cycles: each section
 * state returns to itself within 1e-7 relative, in the point's period
 * within 1e-7, with the return map's multipliers (central differences,
 * as above) within 2e-3 of the point's.  Long steps (h0 2, hmax 5: a
 * few points), so that the program stays quick under valgrind. */
static void stiff_branch_huge_weight(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.W = 1e9;
    ss_cycle_model_opts mo;
    ss_cycle_model_opts_default(&mo);
    ss_cont_opts co;
    memset(&co, 0, sizeof co);
    co.from = 1e9, co.to = 8e8, co.h0 = 2, co.hmax = 5;
    ss_cont_result res;
    ss_error err = {0, ""};
    double t0 = now();
    int st = ss_cycle_collocation->cont(&p, &mo, "W", REST_SM, 0, &co, &res,
                                        &err);
    row *r = table_row("W = 1e9 -> 8e8, smooth branch",
                       "collocation vs msbdf 1e-12");
    r->seconds = now() - t0;
    snprintf(r->status, sizeof r->status, "%s", ss_status_name(st));
    int pass = st == SS_OK && res.npoints >= 3
               && res.points[res.npoints - 1].param == 8e8;
    double worst_T = 0, worst_c = 0, worst_m = 0;
    for (size_t k = 1; pass && k < res.npoints; k++) {
        const ss_cont_point *pt = &res.points[k];
        ss_params q = p;
        q.W = pt->param;
        double P[3], T, vmax, scale = 1, clo = 0;
        pass = ref_return(&q, pt->x, P, &T, &vmax) == 0;
        for (int i = 0; i < 3; i++)
            scale = fmax(scale, fabs(pt->x[i]));
        for (int i = 0; i < 3; i++)
            clo = fmax(clo, fabs(P[i] - pt->x[i]) / scale);
        double DP[9];
        for (int j = 0; j < 3 && pass; j++) {
            double xp[3], xm[3], Pp[3], Pm[3], Tj, vj;
            double hj = 1e-5 * (1 + fabs(pt->x[j]));
            memcpy(xp, pt->x, sizeof xp);
            memcpy(xm, pt->x, sizeof xm);
            xp[j] += hj;
            xm[j] -= hj;
            pass = ref_return(&q, xp, Pp, &Tj, &vj) == 0
                   && ref_return(&q, xm, Pm, &Tj, &vj) == 0;
            for (int i = 0; i < 3 && pass; i++)
                DP[3 * i + j] = (Pp[i] - Pm[i]) / (2 * hj);
        }
        double wr[3] = {0}, wi[3] = {0}, vl[9], vr[9], amax = 0;
        if (pass)
            pass = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 3, DP, 3, wr, wi,
                                 vl, 3, vr, 3) == 0;
        for (int i = 0; i < 3; i++)
            amax = fmax(amax, hypot(wr[i], wi[i]));
        worst_T = fmax(worst_T, fabs(T - pt->period) / pt->period);
        worst_c = fmax(worst_c, clo);
        worst_m = fmax(worst_m, fabs(amax - pt->max_abs_multiplier));
    }
    pass = pass && worst_T <= 1e-7 && worst_c <= 1e-7 && worst_m <= 2e-3;
    row_note(r, "%zu points, last at %.10g: period %.2g, closure %.2g, "
             "largest multiplier %.2g off; %s", res.npoints,
             res.npoints ? res.points[res.npoints - 1].param : NAN, worst_T,
             worst_c, worst_m, err.message);
    row_finish(r, pass);
    ss_cont_result_free(&res);
    assert_true(pass);
}

static void stiff_cycle_tiny_bit_inertia(void **state)
{
    (void)state;
    stiff_cycle_case("J_B = 1e-6, smooth orbit", "J_B", 1e-6, 0);
}

/* W = 1e10 (a creep damping rate of 1.7e7 /s, a period near 1e6 s):
 * the cycle, as checked above, or a named reason (today Newton on the
 * mesh does not converge: SS_EMAXITER), never a cycle the reference
 * does not confirm. */
static void stiff_cycle_beyond(void **state)
{
    (void)state;
    stiff_cycle_case("W = 1e10, smooth orbit", "W", 1e10, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(steep_friction_A1e3_B1e3),
        cmocka_unit_test(steep_friction_A1e3_B1e4),
        cmocka_unit_test(steep_friction_A1e4_B1e4),
        cmocka_unit_test(static_much_above_kinetic),
        cmocka_unit_test(heavy_damping),
        cmocka_unit_test(tiny_bha_inertia),
        cmocka_unit_test(very_stiff_string),
        cmocka_unit_test(slow_rotation),
        cmocka_unit_test(near_grazing),
        cmocka_unit_test(long_horizon),
        cmocka_unit_test(near_repeated_eigenvalues),
        cmocka_unit_test(huge_weight),
        cmocka_unit_test(stiff_string_slip),
        cmocka_unit_test(proportional_drive),
        cmocka_unit_test(kappa_i_branch_to_zero),
        cmocka_unit_test(near_tangent_release),
        cmocka_unit_test(near_tangent_slip_end),
        cmocka_unit_test(jacobian_stiff_vs_differences),
        cmocka_unit_test(stiff_smooth_default),
        cmocka_unit_test(chatter_huge_weight),
        cmocka_unit_test(chatter_tiny_bit_inertia),
        cmocka_unit_test(orbit_bounded),
        cmocka_unit_test(stiff_cycle_huge_weight),
        cmocka_unit_test(stiff_branch_huge_weight),
        cmocka_unit_test(stiff_cycle_tiny_bit_inertia),
        cmocka_unit_test(stiff_cycle_beyond),
        cmocka_unit_test(orbit_transient_watched),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    table_write();
    return failed;
}
