/* tests/bench/wpbench.c: work-precision benchmark of the closed-form
 * piecewise solution against numerical integration (make bench).
 *
 *   wpbench [--quick] [--out DIR] [--scenario NAME]
 *
 * Scenarios, both from the zero state (the bit stuck) over 0-100 s with the
 * library's default J_T: "slipstick" (kappa_p = 50, kappa_i = 750, figures
 * 4-5 of the paper) and "convergent" (Table 2, figures 2-3).  The task
 * timed is the same for every method: simulate from t = 0 to 100 s, locate
 * every event (stored in an array) and return the final state.  Methods:
 *   closed-form     ss_piecewise_* (closed form, events by the energy-bounded
 *                   locator, set-up by ss_piecewise_alloc included), event
 *                   tolerance 1e-2 ... 1e-16;
 *   disc-STEPPER    the same discontinuous model integrated numerically by a
 *                   GSL stepper with event location (wp_disc.h: no maximum
 *                   step, the tolerance sets the work), tol 1e-3 ... 1e-12;
 *   smooth-STEPPER  the smooth model (6) by ss_smooth_run (GSL), events =
 *                   crossings of theta_dot through 0 and +-eps_stick;
 *   smooth-cvode    the smooth model by SUNDIALS CVODE (BDF, dense Newton,
 *                   analytic Jacobian, CVODE's root finding; wp_cvode.h).
 * Numerical tolerances are rtol = atol = tol; the event bracket is
 * max(tol / 100, 1e-15) relative.
 *
 * Errors, against a reference of the same model:
 *   events  max |t_i - t_i^ref| / t_i^ref over the events; a different
 *           number or sequence of events is a failure (ev_ok = 0);
 *   final   max-norm of x(100 s) - x_ref(100 s) (rad, rad/s);
 *   grid    max over t = 0, 0.1, ..., 100 s of the max-norm difference.
 * References: discontinuous model, the closed form at event tolerance 1e-16;
 * smooth model, ss_smooth_run with rk8pd at rtol = atol = 1e-14.  Each is
 * checked against a second, independent method at its tightest setting
 * (tests/support/ref_discontinuous at 1e-13, hmax-capped rk8pd with
 * bisection; CVODE at 1e-15), and that disagreement is printed as the
 * floor below which errors are not resolved.
 *
 * Then: the fastest run of each method reaching event-time accuracies
 * 1e-4 ... 1e-10 and its ratio to the closed form's (the headline: at
 * 1e-10, the fastest numerical method of either model over the closed
 * form); the closed form's cost per event against K evaluations of
 * ss_piecewise_state (K = event-function evaluations per event) and
 * against K_FIXED = 4; a sweep of beta_v and k from the slip-stick case
 * (run_sweep); and a 1e4 s horizon where the closed form is compared with
 * the test reference and with disc-rk8pd at 1e-13 (run_long).
 *
 * Timing: one warm-up run, then at least RUNS_MIN runs (10; 5 with
 * --quick) in this process, more for fast configurations until
 * TIME_BUDGET (50 ms; 20 ms with --quick) has been spent (at most 200
 * runs); minimum and median of the wall-clock times
 * (clock_gettime(CLOCK_MONOTONIC)).  Work counters come from the timed task
 * (no samples); the errors on the grid from one more run with samples,
 * whose trajectory is the same (every method samples by re-integration or
 * interpolation, never by stopping at the grid).  --quick changes only
 * the repetitions: errors and work counters are the same.  The headline
 * ratios and the closed form's set-up are timed once more with the two
 * runs and the set-up in turn, round after round (time_interleaved), so
 * that a drift of the machine's speed cannot enter their ratio, each at
 * the loosest tolerance that still reaches the headline accuracy (four
 * bisections below the decade sweep's, refine_tol).  The same rounds give
 * the ratio with the set-up paid once for many runs at the same
 * parameters (the closed form on a solver allocated once, reset for each
 * run; the peer keeps its allocation): beside the headline, not as it.
 *
 * Output in DIR (default .): wp-SCENARIO.tsv (one row per method and
 * tolerance), best-SCENARIO.tsv (per accuracy and method, the fastest run
 * that reaches it), sweep.tsv, summary.tsv (scenario, key, value: floors,
 * headline ratios, cost per event, the long horizon).  The table goes to
 * stdout, progress to stderr.  Exit status 1 when a reference fails;
 * failures of the methods under test are data, not errors.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <stickslip/stickslip.h>
#include <stickslip/smooth.h>
#include "support/ref_discontinuous.h"
#include "wp_cvode.h"
#include "wp_disc.h"
#include "wp_smooth_stiff.h"

#define T_END 100.0
#define GRID_DT 0.1
#define NGRID 1001
#define MAXEV 4096
#define TIME_BUDGET 0.05        /* s of timed runs per configuration */
#define TIME_BUDGET_QUICK 0.02
#define RUNS_MIN 10
#define RUNS_MIN_QUICK 5
#define RUNS_MAX 200
#define REF_SMOOTH_TOL 1e-14
#define REF_CVODE_TOL 1e-15
#define REF_DISC_TOL 1e-13
#define STATE_EVALS 200         /* ss_piecewise_state calls per phase */
#define K_FIXED 4               /* "a handful" of closed-form evaluations */

static const double ACCURACY[] = {1e-4, 1e-6, 1e-8, 1e-10};
#define NACC (sizeof ACCURACY / sizeof ACCURACY[0])
#define HEADLINE_ACC 1e-10

/* ---- scenarios and methods ---------------------------------------------- */

typedef struct scenario {
    const char *name, *title;
    ss_params p;
    double x0[4];
} scenario;

enum model { DISC, SMOOTH };
enum kind { K_CLOSED, K_DISC, K_SMOOTH, K_CVODE, K_REFDISC };

typedef struct method {
    const char *name;
    int model, kind;
    const char *stepper;
} method;

static const method METHODS[] = {
    {"closed-form", DISC, K_CLOSED, NULL},
    {"disc-rkf45", DISC, K_DISC, "rkf45"},
    {"disc-rk8pd", DISC, K_DISC, "rk8pd"},
    {"disc-rk4imp", DISC, K_DISC, "rk4imp"},
    {"disc-msbdf", DISC, K_DISC, "msbdf"},
    {"smooth-rkf45", SMOOTH, K_SMOOTH, "rkf45"},
    {"smooth-rk8pd", SMOOTH, K_SMOOTH, "rk8pd"},
    {"smooth-rk4imp", SMOOTH, K_SMOOTH, "rk4imp"},
    {"smooth-bsimp", SMOOTH, K_SMOOTH, "bsimp"},
    {"smooth-msbdf", SMOOTH, K_SMOOTH, "msbdf"},
    {"smooth-cvode", SMOOTH, K_CVODE, NULL},
};
#define NMETHODS (sizeof METHODS / sizeof METHODS[0])

static const method M_REF_SMOOTH = {"ref-smooth-rk8pd", SMOOTH, K_SMOOTH,
                                    "rk8pd"};
static const method M_REF_CVODE = {"ref-smooth-cvode", SMOOTH, K_CVODE, NULL};
static const method M_REF_DISC = {"ref-disc-rk8pd-hmax", DISC, K_REFDISC,
                                  NULL};

/* ---- a run's record ----------------------------------------------------- */

typedef struct bev {
    double t;
    int a, b;   /* discontinuous: from, to; smooth: sgn(level), direction */
} bev;

typedef struct work {
    unsigned long steps, rhs, jac, gevals, root_iters;
    unsigned long scan; /* closed form: points of the slips' scans */
} work;

typedef struct traj {
    int status;
    char msg[256];
    size_t nev;
    bev ev[MAXEV];
    double x_end[4];
    int with_grid;
    size_t ngrid;
    double grid[NGRID][4];
    work w;
} traj;

static double grid_t(size_t i) { return (double)i * GRID_DT; }

static void record(traj *tr, double t, int a, int b)
{
    if (tr->nev < MAXEV)
        tr->ev[tr->nev] = (bev){t, a, b};
    tr->nev++;
}

/* closed form */
typedef struct pw_ctx {
    traj *tr;
    size_t gi;
} pw_ctx;

static int pw_phase(const ss_piecewise *pw, const ss_event *ev,
                    double t_stop, void *vc)
{
    pw_ctx *c = vc;
    traj *tr = c->tr;
    if (tr->with_grid)
        for (; c->gi < NGRID; c->gi++) {
            double t = grid_t(c->gi);
            if (ev ? t >= t_stop : t > t_stop)
                break;
            if (ss_piecewise_state(pw, t, tr->grid[c->gi]) != SS_OK)
                return SS_ENUMERIC;
        }
    if (ev)
        record(tr, ev->t, ev->from, ev->to);
    else if (ss_piecewise_state(pw, t_stop, tr->x_end) != SS_OK)
        return SS_ENUMERIC;
    return 0;
}

/* The closed form's run on an allocated solver (pw NULL: allocation
 * failed, err says why): reset to the scenario's start, run. */
static void run_closed_on(ss_piecewise *pw, ss_error *err,
                          const scenario *sc, double tol, traj *tr)
{
    pw_ctx c = {tr, 0};
    int st = pw ? ss_piecewise_set_event_tol(pw, tol) : err->status;
    if (st == SS_OK)
        st = ss_piecewise_reset(pw, 0.0, sc->x0, err);
    if (st == SS_OK)
        st = ss_piecewise_run(pw, T_END, pw_phase, &c, err);
    if (pw) {
        ss_piecewise_stats s;
        ss_piecewise_get_stats(pw, &s);
        tr->w = (work){s.safe_steps, 0, 0, s.g_evals, s.root_iters,
                       s.scan_points};
    }
    tr->status = st;
    snprintf(tr->msg, sizeof tr->msg, "%s", err->message);
    tr->ngrid = c.gi;
}

static void run_closed(const scenario *sc, double tol, traj *tr)
{
    ss_error err = {0, ""};
    ss_piecewise *pw = ss_piecewise_alloc(&sc->p, SS_RULE_PAPER, &err);
    run_closed_on(pw, &err, sc, tol, tr);
    ss_piecewise_free(pw);
}

/* discontinuous model, numerically */
static double event_rtol_for(double tol)
{
    return fmin(1e-3, fmax(1e-2 * tol, 1e-15));
}

static void run_disc(const scenario *sc, const char *stepper, double tol,
                     traj *tr)
{
    static wpd_event evs[MAXEV];
    static double ts[NGRID];
    ss_error err = {0, ""};
    wpd_stats s;
    wpd_options o = {stepper, tol, tol, event_rtol_for(tol), 0, 0,
                     SS_RULE_PAPER};
    size_t n = 0;
    for (size_t i = 1; i < NGRID; i++)
        ts[i - 1] = grid_t(i);
    int st = wpd_simulate(&sc->p, &o, 0.0, sc->x0, T_END, evs, MAXEV, &n,
                          tr->x_end, ts, tr->with_grid ? NGRID - 1 : 0,
                          tr->grid + 1, &s, &err);
    if (tr->with_grid)
        memcpy(tr->grid[0], sc->x0, sizeof tr->grid[0]);
    for (size_t i = 0; i < n && i < MAXEV; i++)
        record(tr, evs[i].t, evs[i].from, evs[i].to);
    tr->nev = n;
    tr->w = (work){s.steps, s.rhs_evals + s.aux_rhs_evals,
                   s.jac_evals + s.aux_jac_evals, s.event_evals, s.root_iters,
                   0};
    tr->status = st;
    tr->ngrid = tr->with_grid && st == SS_OK ? NGRID : 0;
    snprintf(tr->msg, sizeof tr->msg, "%s", err.message);
}

/* reference integrator of the test suite (hmax-capped rk8pd) */
static void run_refdisc(const scenario *sc, double tol, traj *tr)
{
    static ref_event evs[MAXEV];
    static double ts[NGRID];
    size_t n = 0;
    int st = ref_simulate(&sc->p, 0, 0.0, sc->x0, T_END, tol, evs, MAXEV, &n,
                          tr->x_end);
    for (size_t i = 0; i < n && i < MAXEV; i++)
        record(tr, evs[i].t, evs[i].from, evs[i].to);
    tr->nev = n;
    if (st == SS_OK && tr->with_grid) {
        for (size_t i = 0; i < NGRID; i++)
            ts[i] = grid_t(i);
        st = ref_simulate_samples(&sc->p, 0, 0.0, sc->x0, ts, NGRID,
                                  tr->grid, tol);
        tr->ngrid = NGRID;
    }
    tr->status = st;
    tr->w = (work){0, 0, 0, 0, 0, 0};
    snprintf(tr->msg, sizeof tr->msg, "%s", st ? ss_status_name(st) : "");
}

/* smooth model, ss_smooth_run */
static int sm_event(const ss_smooth_event *ev, void *vc)
{
    record(vc, ev->t, (ev->level > 0) - (ev->level < 0), ev->direction);
    return 0;
}

static int sm_sample(double t, const double x[4], ss_phase_kind phase,
                     void *vc)
{
    traj *tr = vc;
    (void)phase;
    size_t i = (size_t)llround(t / GRID_DT);
    if (i < NGRID && fabs(grid_t(i) - t) < 1e-9) {
        memcpy(tr->grid[i], x, sizeof tr->grid[i]);
        if (i + 1 > tr->ngrid)
            tr->ngrid = i + 1;
    }
    return 0;
}

static void run_smooth(const scenario *sc, const char *stepper, double tol,
                       traj *tr)
{
    ss_error err = {0, ""};
    ss_smooth_options o;
    ss_smooth_result res;
    ss_smooth_options_default(&o);
    o.stepper = stepper;
    o.rtol = o.atol = tol;
    o.event_rtol = event_rtol_for(tol);
    o.report_reversals = 1; /* the three levels, as CVODE's roots */
    o.on_event = sm_event;
    if (tr->with_grid) {
        o.on_sample = sm_sample;
        o.dt_out = GRID_DT;
    }
    o.ctx = tr;
    int st = ss_smooth_run(&sc->p, 0.0, sc->x0, T_END, &o, &res, &err);
    memcpy(tr->x_end, res.x, sizeof tr->x_end);
    const ss_smooth_stats *s = &res.stats;
    tr->w = (work){s->steps, s->rhs_evals + s->aux_rhs_evals,
                   s->jac_evals + s->aux_jac_evals, s->event_evals,
                   s->root_iters, 0};
    tr->status = st;
    snprintf(tr->msg, sizeof tr->msg, "%s", err.message);
}

static double eps_stick(const ss_params *p)
{
    double v;
    return ss_smooth_friction_peak(p, &v, NULL, NULL) == SS_OK
               ? v : SS_SMOOTH_EPS_STICK_FALLBACK;
}

static void run_cvode(const scenario *sc, double tol, traj *tr)
{
    static wpc_event evs[MAXEV];
    static double ts[NGRID];
    ss_error err = {0, ""};
    wpc_stats s;
    size_t n = 0;
    for (size_t i = 1; i < NGRID; i++)
        ts[i - 1] = grid_t(i);
    int st = wpc_simulate(&sc->p, tol, tol, eps_stick(&sc->p), 0, 0.0,
                          sc->x0, T_END, evs, MAXEV, &n, tr->x_end, ts,
                          tr->with_grid ? NGRID - 1 : 0, tr->grid + 1, &s,
                          &err);
    if (tr->with_grid)
        memcpy(tr->grid[0], sc->x0, sizeof tr->grid[0]);
    for (size_t i = 0; i < n && i < MAXEV; i++)
        record(tr, evs[i].t, (evs[i].level > 0) - (evs[i].level < 0),
               evs[i].direction);
    tr->nev = n;
    tr->w = (work){(unsigned long)s.steps, (unsigned long)s.rhs_evals,
                   (unsigned long)s.jac_evals, (unsigned long)s.g_evals, 0, 0};
    tr->status = st;
    tr->ngrid = tr->with_grid && st == SS_OK ? NGRID : 0;
    snprintf(tr->msg, sizeof tr->msg, "%s", err.message);
}

static void run_once(const scenario *sc, const method *m, double tol,
                     int with_grid, traj *tr)
{
    tr->status = SS_OK;
    tr->msg[0] = '\0';
    tr->nev = 0;
    tr->ngrid = 0;
    tr->with_grid = with_grid;
    memset(&tr->w, 0, sizeof tr->w);
    switch (m->kind) {
    case K_CLOSED: run_closed(sc, tol, tr); break;
    case K_DISC: run_disc(sc, m->stepper, tol, tr); break;
    case K_SMOOTH: run_smooth(sc, m->stepper, tol, tr); break;
    case K_CVODE: run_cvode(sc, tol, tr); break;
    case K_REFDISC: run_refdisc(sc, tol, tr); break;
    }
}

/* ---- timing ------------------------------------------------------------- */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

typedef struct timing {
    int runs;
    double t_min, t_median;
} timing;

static timing order_stats(double *dt, int n)
{
    timing tm = {n, NAN, NAN};
    if (n == 0)
        return tm;
    qsort(dt, (size_t)n, sizeof dt[0], cmp_double);
    tm.t_min = dt[0];
    tm.t_median = n % 2 ? dt[n / 2] : 0.5 * (dt[n / 2 - 1] + dt[n / 2]);
    return tm;
}

static double g_budget = TIME_BUDGET;
static int g_runs_min = RUNS_MIN;

static timing time_method(const scenario *sc, const method *m, double tol,
                          int runs_min, traj *tr)
{
    static double dt[RUNS_MAX];
    timing tm = {0, NAN, NAN};
    double total = 0;
    run_once(sc, m, tol, 0, tr);                      /* warm-up */
    if (tr->status != SS_OK)
        return tm;
    while (tm.runs < RUNS_MAX
           && (tm.runs < runs_min || total < g_budget)) {
        double t0 = now();
        run_once(sc, m, tol, 0, tr);
        double t1 = now();
        dt[tm.runs++] = t1 - t0;
        total += t1 - t0;
    }
    return order_stats(dt, tm.runs);
}

/* The headline's two runs and the closed form's set-up, timed in turn
 * round after round: the speed of a shared machine drifts by tens of per
 * cent over seconds (seen here), and timing one side after the other
 * would let the drift into their ratio.  At least 2 runs_min rounds, more
 * until 2 g_budget has been spent (at most RUNS_MAX). */
typedef struct interleaved {
    timing closed, peer, setup;
    timing run; /* the closed form on a solver allocated once */
} interleaved;

static double time_setup_once(const scenario *sc)
{
    double a = now();
    ss_piecewise *pw = ss_piecewise_alloc(&sc->p, SS_RULE_PAPER, NULL);
    ss_piecewise_free(pw);
    return now() - a;
}

static interleaved time_interleaved(const scenario *sc, double tol_closed,
                                    const method *peer, double tol_peer,
                                    traj *tr)
{
    static double dc[RUNS_MAX], dp[RUNS_MAX], ds[RUNS_MAX], dr[RUNS_MAX];
    int n = 0;
    double total = 0;
    run_once(sc, &METHODS[0], tol_closed, 0, tr); /* warm-up, both */
    run_once(sc, peer, tol_peer, 0, tr);
    ss_error err = {0, ""};
    ss_piecewise *pw = ss_piecewise_alloc(&sc->p, SS_RULE_PAPER, &err);
    while (n < RUNS_MAX && (n < 2 * g_runs_min || total < 2 * g_budget)) {
        double t0 = now();
        run_once(sc, &METHODS[0], tol_closed, 0, tr);
        double t1 = now();
        run_once(sc, peer, tol_peer, 0, tr);
        double t2 = now();
        ds[n] = time_setup_once(sc);
        double t3 = now();
        run_closed_on(pw, &err, sc, tol_closed, tr);
        dr[n] = now() - t3;
        dc[n] = t1 - t0;
        dp[n] = t2 - t1;
        total += t2 - t0;
        n++;
    }
    ss_piecewise_free(pw);
    interleaved r = {order_stats(dc, n), order_stats(dp, n),
                     order_stats(ds, n), order_stats(dr, n)};
    return r;
}

/* ---- errors ------------------------------------------------------------- */

typedef struct errors {
    int ev_ok;              /* same number and sequence of events */
    double ev, final, grid; /* NAN when not available */
} errors;

static double maxdiff4(const double a[4], const double b[4])
{
    double m = 0;
    for (int i = 0; i < 4; i++)
        m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

static errors compare(const traj *t, const traj *r)
{
    errors e = {0, NAN, NAN, NAN};
    if (t->status != SS_OK)
        return e;
    e.ev_ok = t->nev == r->nev && t->nev <= MAXEV;
    double m = 0;
    for (size_t i = 0; e.ev_ok && i < t->nev; i++) {
        if (t->ev[i].a != r->ev[i].a || t->ev[i].b != r->ev[i].b)
            e.ev_ok = 0;
        m = fmax(m, fabs(t->ev[i].t - r->ev[i].t) / fabs(r->ev[i].t));
    }
    if (e.ev_ok)
        e.ev = m;
    e.final = maxdiff4(t->x_end, r->x_end);
    if (t->ngrid == NGRID && r->ngrid == NGRID) {
        m = 0;
        for (size_t i = 0; i < NGRID; i++)
            m = fmax(m, maxdiff4(t->grid[i], r->grid[i]));
        e.grid = m;
    }
    return e;
}

/* ---- one scenario ------------------------------------------------------- */

typedef struct row {
    const method *m;
    double tol;
    int status;
    timing tm;
    errors e;
    size_t nev;
    work w;
} row;

typedef struct best {
    double t_min, t_median, tol;
    int found;
} best;

static int g_quick = 0;
static const char *g_out = ".";

static FILE *open_out(const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", g_out, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "wpbench: cannot write %s: %s\n", path,
                strerror(errno));
        exit(1);
    }
    return f;
}

static void close_out(FILE *f)
{
    if (ferror(f) | fclose(f)) {
        fprintf(stderr, "wpbench: write error\n");
        exit(1);
    }
}

static void die_ref(const char *what, const traj *t)
{
    fprintf(stderr, "wpbench: reference %s failed: %s (%s)\n", what,
            ss_status_name(t->status), t->msg);
    exit(1);
}

static size_t tolerances(const method *m, double *tols)
{
    size_t n = 0;
    if (m->kind == K_CLOSED) {
        for (int k = 2; k <= 16; k++)
            tols[n++] = pow(10.0, -k);
    } else {
        for (int k = 3; k <= 12; k++)
            tols[n++] = pow(10.0, -k);
    }
    return n;
}

/* Time of K-fold evaluations of the closed form: ss_piecewise_state at
 * STATE_EVALS times spread over every phase of the run. */
typedef struct state_ctx {
    double elapsed;
    unsigned long evals;
    double sink;
} state_ctx;

static int state_phase(const ss_piecewise *pw, const ss_event *ev,
                       double t_stop, void *vc)
{
    state_ctx *c = vc;
    double t0 = ss_piecewise_phase_start(pw), x[4];
    (void)ev;
    double a = now();
    for (int i = 0; i < STATE_EVALS; i++) {
        double t = t0 + (t_stop - t0) * (i + 0.5) / STATE_EVALS;
        ss_piecewise_state(pw, t, x);
        c->sink += x[3];
    }
    c->elapsed += now() - a;
    c->evals += STATE_EVALS;
    return 0;
}

static double time_state_eval(const scenario *sc)
{
    double best_t = INFINITY;
    for (int rep = 0; rep < 6; rep++) {
        ss_error err;
        state_ctx c = {0, 0, 0};
        ss_piecewise *pw = ss_piecewise_alloc(&sc->p, SS_RULE_PAPER, &err);
        if (!pw || ss_piecewise_reset(pw, 0.0, sc->x0, &err) != SS_OK
            || ss_piecewise_run(pw, T_END, state_phase, &c, &err) != SS_OK) {
            fprintf(stderr, "wpbench: %s\n", err.message);
            exit(1);
        }
        ss_piecewise_free(pw);
        if (rep > 0 && c.evals)     /* the first is the warm-up */
            best_t = fmin(best_t, c.elapsed / (double)c.evals);
        if (!isfinite(c.sink))
            fprintf(stderr, "wpbench: non-finite state\n");
    }
    return best_t;
}

/* Set-up of the closed form (ss_piecewise_alloc: eigen-structure by
 * LAPACK dgeev, modal basis, bounds; and ss_piecewise_free): minimum over
 * repetitions after a warm-up. */
static double time_setup(const scenario *sc)
{
    double best_t = INFINITY;
    for (int rep = 0; rep < 101; rep++) {
        double t = time_setup_once(sc);
        if (rep > 0)
            best_t = fmin(best_t, t);
    }
    return best_t;
}

static void fmt_err(char *buf, size_t n, double e)
{
    if (isnan(e))
        snprintf(buf, n, "%9s", "-");
    else
        snprintf(buf, n, "%9.2e", e);
}

static void print_row(const row *r)
{
    char ev[32], fi[32], gr[32];
    fmt_err(ev, sizeof ev, r->e.ev);
    fmt_err(fi, sizeof fi, r->e.final);
    fmt_err(gr, sizeof gr, r->e.grid);
    if (r->status == SS_OK && !r->e.ev_ok)
        snprintf(ev, sizeof ev, "%9s", "EV-FAIL");
    printf("%-14s %7.0e %-12s %9.4f %9.4f %4d %s %s %s %5zu %8lu %9lu %6lu "
           "%7lu %6lu\n",
           r->m->name, r->tol,
           r->status == SS_OK ? "ok" : ss_status_name(r->status),
           r->tm.t_min * 1e3, r->tm.t_median * 1e3, r->tm.runs, ev, fi, gr,
           r->nev, r->w.steps, r->w.rhs, r->w.jac, r->w.gevals,
           r->w.root_iters);
}

static void write_row(FILE *f, const scenario *sc, const row *r)
{
    fprintf(f, "%s\t%s\t%s\t%.17g\t%s\t%d\t%.17g\t%.17g\t%zu\t%d\t%.17g\t"
               "%.17g\t%.17g\t%lu\t%lu\t%lu\t%lu\t%lu\n",
            r->m->name, r->m->model == DISC ? "discontinuous" : "smooth",
            sc->name, r->tol, ss_status_name(r->status), r->tm.runs,
            r->tm.t_min, r->tm.t_median, r->nev, r->e.ev_ok, r->e.ev,
            r->e.final, r->e.grid, r->w.steps, r->w.rhs, r->w.jac,
            r->w.gevals, r->w.root_iters);
}

/* Fastest run of method m reaching event-time accuracy acc. */
static best best_at(const row *rows, size_t nrows, const method *m,
                    double acc)
{
    best b = {INFINITY, NAN, NAN, 0};
    for (size_t i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        if (r->m != m || r->status != SS_OK || !r->e.ev_ok
            || !(r->e.ev <= acc) || !(r->tm.t_min < b.t_min))
            continue;
        b = (best){r->tm.t_min, r->tm.t_median, r->tol, 1};
    }
    return b;
}

/* The loosest swept tolerance of m that reaches accuracy acc. */
static double loosest_at(const row *rows, size_t nrows, const method *m,
                         double acc)
{
    double tol = NAN;
    for (size_t i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        if (r->m == m && r->status == SS_OK && r->e.ev_ok && r->e.ev <= acc
            && !(r->tol <= tol))
            tol = r->tol;
    }
    return tol;
}

typedef struct scen_summary {
    double headline, headline_disc, headline_smooth, headline_amortized;
    const method *fastest, *fastest_disc, *fastest_smooth;
    double t_closed, t_closed_median;
    size_t nev_closed;
    double floor_disc_ev, floor_disc_final, floor_disc_grid;
    double floor_sm_ev, floor_sm_final, floor_sm_grid;
    double t_state, k_locator, per_event, per_event_floor, per_event_fixed;
    double scan_locator; /* scan points per event (slip_scan.c) */
    double t_setup, per_event_run;
    double tol_closed, tol_peer; /* the headline pair's tolerances */
    double ratio[NACC], ratio_disc[NACC], ratio_smooth[NACC];
    size_t nev_smooth;
} scen_summary;

/* The loosest tolerance at which method m still reaches the headline
 * accuracy, between tol_pass (reaches it) and 10 tol_pass (the decade
 * sweep's next, which may not): four geometric bisections, so that the
 * headline does not hand either side the margin of a whole decade. */
static double refine_tol(const scenario *sc, const method *m, double tol_pass,
                         const traj *ref, traj *tr)
{
    double lo = tol_pass, hi = 10 * tol_pass;
    for (int it = 0; it < 4; it++) {
        double mid = sqrt(lo * hi);
        if (m->kind == K_CLOSED && mid > 1e-2)
            break;
        run_once(sc, m, mid, 0, tr);
        errors e = compare(tr, ref);
        if (tr->status == SS_OK && e.ev_ok && e.ev <= HEADLINE_ACC)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

static void run_scenario(const scenario *sc, FILE *fsum)
{
    static row rows[NMETHODS * 16];
    size_t nrows = 0;
    scen_summary S;
    memset(&S, 0, sizeof S);
    traj *ref_d = malloc(sizeof *ref_d), *ref_s = malloc(sizeof *ref_s);
    traj *alt = malloc(sizeof *alt), *tr = malloc(sizeof *tr);
    if (!ref_d || !ref_s || !alt || !tr) {
        fprintf(stderr, "wpbench: out of memory\n");
        exit(1);
    }

    /* References and their floors. */
    fprintf(stderr, "wpbench: %s: references\n", sc->name);
    run_once(sc, &METHODS[0], 1e-16, 1, ref_d);
    if (ref_d->status != SS_OK)
        die_ref("closed form 1e-16", ref_d);
    run_once(sc, &M_REF_DISC, REF_DISC_TOL, 1, alt);
    if (alt->status != SS_OK)
        die_ref("ref_discontinuous", alt);
    errors fd = compare(alt, ref_d);
    if (!fd.ev_ok) {
        fprintf(stderr, "wpbench: %s: the two references of the "
                "discontinuous model disagree on the events (%zu vs %zu)\n",
                sc->name, alt->nev, ref_d->nev);
        exit(1);
    }
    S.floor_disc_ev = fd.ev;
    S.floor_disc_final = fd.final;
    S.floor_disc_grid = fd.grid;
    run_once(sc, &M_REF_SMOOTH, REF_SMOOTH_TOL, 1, ref_s);
    if (ref_s->status != SS_OK)
        die_ref("smooth rk8pd", ref_s);
    run_once(sc, &M_REF_CVODE, REF_CVODE_TOL, 1, alt);
    if (alt->status != SS_OK)
        die_ref("smooth CVODE", alt);
    errors fs = compare(alt, ref_s);
    if (!fs.ev_ok) {
        fprintf(stderr, "wpbench: %s: the two references of the smooth "
                "model disagree on the events (%zu vs %zu)\n", sc->name,
                alt->nev, ref_s->nev);
        exit(1);
    }
    S.floor_sm_ev = fs.ev;
    S.floor_sm_final = fs.final;
    S.floor_sm_grid = fs.grid;
    S.nev_smooth = ref_s->nev;

    printf("\n== %s: %s, 0-%g s, %zu events (piecewise), %zu (smooth)\n",
           sc->name, sc->title, T_END, ref_d->nev, ref_s->nev);
    printf("   floors (reference disagreement): discontinuous events %.2e "
           "final %.2e grid %.2e; smooth events %.2e final %.2e grid %.2e\n",
           S.floor_disc_ev, S.floor_disc_final, S.floor_disc_grid,
           S.floor_sm_ev, S.floor_sm_final, S.floor_sm_grid);
    printf("%-14s %7s %-12s %9s %9s %4s %9s %9s %9s %5s %8s %9s %6s %7s "
           "%6s\n", "method", "tol", "status", "min_ms", "med_ms", "runs",
           "ev_err", "final", "grid", "nev", "steps", "rhs", "jac", "g_evals",
           "roots");

    char fname[256];
    snprintf(fname, sizeof fname, "wp-%s.tsv", sc->name);
    FILE *f = open_out(fname);
    fprintf(f, "# method\tmodel\tscenario\ttol\tstatus\truns\tt_min\t"
               "t_median\tevents\tev_ok\tev_err\tfinal_err\tgrid_err\tsteps\t"
               "rhs\tjac\tg_evals\troot_iters\n");
    int runs_min = g_runs_min;
    for (size_t mi = 0; mi < NMETHODS; mi++) {
        const method *m = &METHODS[mi];
        double tols[16];
        size_t nt = tolerances(m, tols);
        fprintf(stderr, "wpbench: %s: %s\n", sc->name, m->name);
        for (size_t k = 0; k < nt; k++) {
            row *r = &rows[nrows++];
            r->m = m;
            r->tol = tols[k];
            r->tm = time_method(sc, m, tols[k], runs_min, tr);
            r->w = tr->w;
            r->nev = tr->nev;
            r->status = tr->status;
            run_once(sc, m, tols[k], 1, tr);
            r->e = compare(tr, m->model == DISC ? ref_d : ref_s);
            if (r->status == SS_OK && tr->status != SS_OK)
                r->status = tr->status;
            print_row(r);
            write_row(f, sc, r);
        }
        fprintf(f, "\n\n");
    }
    close_out(f);

    /* Best per accuracy, and the ratios to the closed form. */
    snprintf(fname, sizeof fname, "best-%s.tsv", sc->name);
    f = open_out(fname);
    fprintf(f, "# accuracy\tmethod\ttol\tt_min\tt_median\tratio_to_closed\n");
    printf("\n   fastest run reaching each event-time accuracy (ms; ratio "
           "to the closed form)\n   %-14s", "method");
    for (size_t a = 0; a < NACC; a++)
        printf("      %7.0e     ", ACCURACY[a]);
    printf("\n");
    best bc[NACC];
    for (size_t a = 0; a < NACC; a++)
        bc[a] = best_at(rows, nrows, &METHODS[0], ACCURACY[a]);
    for (size_t a = 0; a < NACC; a++)
        S.ratio[a] = S.ratio_disc[a] = S.ratio_smooth[a] = INFINITY;
    for (size_t mi = 0; mi < NMETHODS; mi++) {
        const method *m = &METHODS[mi];
        printf("   %-14s", m->name);
        for (size_t a = 0; a < NACC; a++) {
            best b = best_at(rows, nrows, m, ACCURACY[a]);
            double ratio = b.found && bc[a].found ? b.t_min / bc[a].t_min
                                                  : NAN;
            fprintf(f, "%.17g\t%s\t%.17g\t%.17g\t%.17g\t%.17g\n",
                    ACCURACY[a], m->name, b.found ? b.tol : NAN,
                    b.found ? b.t_min : NAN, b.found ? b.t_median : NAN,
                    ratio);
            if (b.found)
                printf(" %8.4f (%5.1f) ", b.t_min * 1e3, ratio);
            else
                printf(" %16s ", "not reached");
            if (mi == 0 || !b.found)
                continue;
            if (ratio < S.ratio[a]) {
                S.ratio[a] = ratio;
                if (ACCURACY[a] == HEADLINE_ACC)
                    S.fastest = m;
            }
            double *rm = m->model == DISC ? S.ratio_disc : S.ratio_smooth;
            if (ratio < rm[a]) {
                rm[a] = ratio;
                if (ACCURACY[a] == HEADLINE_ACC) {
                    if (m->model == DISC)
                        S.fastest_disc = m;
                    else
                        S.fastest_smooth = m;
                }
            }
        }
        printf("\n");
    }
    close_out(f);
    size_t ih = NACC - 1;
    S.headline = S.ratio[ih];
    S.headline_amortized = NAN;
    S.headline_disc = S.ratio_disc[ih];
    S.headline_smooth = S.ratio_smooth[ih];
    S.t_closed = bc[ih].t_min;
    S.t_closed_median = bc[ih].t_median;
    S.t_setup = NAN;
    S.tol_closed = S.tol_peer = NAN;

    /* The headline pairs re-timed in turn (time_interleaved): the closed
     * form against the fastest method, and against the fastest of the
     * discontinuous model if that is another one. */
    const method *peers[2] = {S.fastest, S.fastest_disc};
    for (int k = 0; k < 2 && bc[ih].found; k++) {
        if (!peers[k] || (k == 1 && peers[1] == peers[0]))
            continue;
        best bp = best_at(rows, nrows, peers[k], HEADLINE_ACC);
        const traj *ref = peers[k]->model == DISC ? ref_d : ref_s;
        double tc = refine_tol(sc, &METHODS[0],
                               loosest_at(rows, nrows, &METHODS[0],
                                          HEADLINE_ACC), ref_d, tr);
        double tp = refine_tol(sc, peers[k],
                               loosest_at(rows, nrows, peers[k],
                                          HEADLINE_ACC), ref, tr);
        interleaved iv = time_interleaved(sc, tc, peers[k], tp, tr);
        double ratio = iv.peer.t_min / iv.closed.t_min;
        printf("   in turn, %d rounds at the loosest tolerances reaching "
               "%.0e (closed form %.3g, %s %.3g): closed form %.4f ms "
               "(set-up %.2f us), %s %.4f ms: ratio %.1f (decade sweep, one "
               "after the other: %.1f)\n", iv.closed.runs, HEADLINE_ACC, tc,
               peers[k]->name, tp, iv.closed.t_min * 1e3,
               iv.setup.t_min * 1e6, peers[k]->name, iv.peer.t_min * 1e3,
               ratio, bp.t_min / bc[ih].t_min);
        if (k == 0) {
            /* many runs at the same parameters (a map over initial states,
             * a return map's iterates) pay the set-up once; the peer's
             * time keeps its own allocation (two GSL drivers) */
            S.headline_amortized = iv.peer.t_min / iv.run.t_min;
            printf("   the set-up paid once for many runs: closed form "
                   "%.4f ms a run, ratio %.1f\n", iv.run.t_min * 1e3,
                   S.headline_amortized);
            S.tol_closed = tc;
            S.tol_peer = tp;
            S.headline = ratio;
            S.t_closed = iv.closed.t_min;
            S.t_closed_median = iv.closed.t_median;
            S.t_setup = iv.setup.t_min;
        }
        if (peers[k] == S.fastest_disc)
            S.headline_disc = ratio;
        if (peers[k] == S.fastest_smooth)
            S.headline_smooth = ratio;
    }

    /* Cost per event of the closed form against K evaluations of it. */
    run_once(sc, &METHODS[0], bc[ih].found ? bc[ih].tol : 1e-16, 0, tr);
    S.nev_closed = tr->nev;
    S.k_locator = tr->nev ? (double)tr->w.gevals / (double)tr->nev : NAN;
    S.scan_locator = tr->nev ? (double)tr->w.scan / (double)tr->nev : NAN;
    S.t_state = time_state_eval(sc);
    S.per_event = tr->nev ? S.t_closed / (double)tr->nev : NAN;
    if (isnan(S.t_setup))
        S.t_setup = time_setup(sc);
    S.per_event_run = tr->nev ? (S.t_closed - S.t_setup) / (double)tr->nev
                              : NAN;
    S.per_event_floor = S.k_locator * S.t_state;
    S.per_event_fixed = K_FIXED * S.t_state;

    printf("\n   headline (%s): fastest numerical method reaching %.0e "
           "event-time error: %s, %.1f times the closed form's run time "
           "(%.4f ms); discontinuous model: %s x%.1f; smooth model: %s "
           "x%.1f\n", sc->name, HEADLINE_ACC,
           S.fastest ? S.fastest->name : "none", S.headline,
           S.t_closed * 1e3,
           S.fastest_disc ? S.fastest_disc->name : "none", S.headline_disc,
           S.fastest_smooth ? S.fastest_smooth->name : "none",
           S.headline_smooth);
    printf("   closed form per event: %.3f us (%zu events), %.3f us without "
           "the set-up (ss_piecewise_alloc %.2f us); one ss_piecewise_state: "
           "%.1f ns; K = %.1f event-function evaluations per event (and "
           "%.1f scan points) -> K "
           "evaluations %.3f us (ratio %.2f without set-up), %d evaluations "
           "%.3f us (ratio %.1f)\n",
           S.per_event * 1e6, S.nev_closed, S.per_event_run * 1e6,
           S.t_setup * 1e6, S.t_state * 1e9, S.k_locator, S.scan_locator,
           S.per_event_floor * 1e6, S.per_event_run / S.per_event_floor,
           K_FIXED, S.per_event_fixed * 1e6,
           S.per_event_run / S.per_event_fixed);

#define KV(key, val) fprintf(fsum, "%s\t%s\t%.17g\n", sc->name, key, \
                             (double)(val))
    KV("events_piecewise", ref_d->nev);
    KV("events_smooth", S.nev_smooth);
    KV("floor_disc_events", S.floor_disc_ev);
    KV("floor_disc_final", S.floor_disc_final);
    KV("floor_disc_grid", S.floor_disc_grid);
    KV("floor_smooth_events", S.floor_sm_ev);
    KV("floor_smooth_final", S.floor_sm_final);
    KV("floor_smooth_grid", S.floor_sm_grid);
    KV("headline_ratio", S.headline);
    KV("headline_ratio_amortized", S.headline_amortized);
    KV("headline_ratio_disc", S.headline_disc);
    KV("headline_ratio_smooth", S.headline_smooth);
    KV("t_closed", S.t_closed);
    KV("t_closed_median", S.t_closed_median);
    KV("closed_tol", bc[ih].tol);
    KV("headline_tol_closed", S.tol_closed);
    KV("headline_tol_peer", S.tol_peer);
    for (size_t a = 0; a < NACC; a++) {
        char key[64];
        snprintf(key, sizeof key, "ratio_%.0e", ACCURACY[a]);
        KV(key, S.ratio[a]);
        snprintf(key, sizeof key, "ratio_disc_%.0e", ACCURACY[a]);
        KV(key, S.ratio_disc[a]);
        snprintf(key, sizeof key, "ratio_smooth_%.0e", ACCURACY[a]);
        KV(key, S.ratio_smooth[a]);
    }
    KV("per_event", S.per_event);
    KV("per_event_run", S.per_event_run);
    KV("t_setup", S.t_setup);
    KV("t_state", S.t_state);
    KV("k_locator", S.k_locator);
    KV("scan_locator", S.scan_locator);
    KV("per_event_floor", S.per_event_floor);
    KV("per_event_fixed", S.per_event_fixed);
    KV("k_fixed", K_FIXED);
#undef KV
    fprintf(fsum, "%s\tfastest\t%s\n", sc->name,
            S.fastest ? S.fastest->name : "none");
    fprintf(fsum, "%s\tfastest_disc\t%s\n", sc->name,
            S.fastest_disc ? S.fastest_disc->name : "none");
    fprintf(fsum, "%s\tfastest_smooth\t%s\n", sc->name,
            S.fastest_smooth ? S.fastest_smooth->name : "none");
    free(ref_d);
    free(ref_s);
    free(alt);
    free(tr);
}

/* ---- the sweep: where the closed form's advantage goes ------------------
 *
 * From the slip-stick scenario, one parameter at a time: the viscous
 * damping beta_v and the string stiffness k, which make the phases stiff
 * (fast modes of rate (kappa_p + beta_v) / J_T and beta_v / J_B, frequency
 * sqrt(k / J_B)).  At each point the fastest run of each method that
 * reaches an event-time error of 1e-10 (against the closed form at 1e-16,
 * itself checked against disc-rk8pd at 1e-13: same events, their largest
 * relative time difference printed as the floor), over a reduced set of
 * tolerances (closed form 1e-6 ... 1e-12, numerical 1e-9 ... 1e-12). */

typedef struct sweep_point {
    const char *param;
    double value;
} sweep_point;

static const sweep_point SWEEP[] = {
    {"beta_v", 0}, {"beta_v", 1e3}, {"beta_v", 1e4}, {"beta_v", 1e5},
    {"k", 3.15e3}, {"k", 3.15e4}, {"k", 3.15e5}, {"k", 3.15e6},
};
#define NSWEEP (sizeof SWEEP / sizeof SWEEP[0])

static const method *SWEEP_METHODS[] = {
    &METHODS[0], &METHODS[2], &METHODS[4], &METHODS[6],
};
#define NSWEEP_METHODS (sizeof SWEEP_METHODS / sizeof SWEEP_METHODS[0])

static void run_sweep(FILE *fsum)
{
    static const double tol_closed[] = {1e-6, 1e-8, 1e-10, 1e-12};
    static const double tol_num[] = {1e-9, 1e-10, 1e-11, 1e-12};
    traj *ref_d = malloc(sizeof *ref_d), *ref_s = malloc(sizeof *ref_s);
    traj *alt = malloc(sizeof *alt), *tr = malloc(sizeof *tr);
    if (!ref_d || !ref_s || !alt || !tr) {
        fprintf(stderr, "wpbench: out of memory\n");
        exit(1);
    }
    FILE *f = open_out("sweep.tsv");
    fprintf(f, "# param\tvalue\tmethod\tstatus\ttol\tt_min\tt_median\t"
               "ratio_to_closed\tevents\tev_err\tg_evals_per_event\t"
               "steps\tfloor\n");
    printf("\n== sweep from slipstick, 0-%g s: fastest run reaching %.0e "
           "event-time error (ms; ratio to the closed form)\n", T_END,
           HEADLINE_ACC);
    printf("   %-8s %9s %6s %9s %8s", "param", "value", "events", "g/event",
           "floor");
    for (size_t j = 0; j < NSWEEP_METHODS; j++)
        printf(" %20s", SWEEP_METHODS[j]->name);
    printf("\n");
    double worst = INFINITY;
    const char *worst_at = "none";
    static char worst_buf[160];
    for (size_t i = 0; i < NSWEEP; i++) {
        scenario sc;
        ss_params_default(&sc.p);
        sc.p.kappa_p = 50.0;
        sc.p.kappa_i = 750.0;
        if (strcmp(SWEEP[i].param, "beta_v") == 0)
            sc.p.beta_v = SWEEP[i].value;
        else
            sc.p.k = SWEEP[i].value;
        char name[64];
        snprintf(name, sizeof name, "%s=%g", SWEEP[i].param, SWEEP[i].value);
        sc.name = name;
        sc.title = name;
        memset(sc.x0, 0, sizeof sc.x0);
        fprintf(stderr, "wpbench: sweep %s\n", name);
        run_once(&sc, &METHODS[0], 1e-16, 0, ref_d);
        run_once(&sc, &METHODS[2], 1e-13, 0, alt);
        errors fl = compare(alt, ref_d);
        run_once(&sc, &M_REF_SMOOTH, REF_SMOOTH_TOL, 0, ref_s);
        if (ref_d->status != SS_OK || ref_s->status != SS_OK || !fl.ev_ok) {
            printf("   %-8s %9g  reference failed: closed form %s, smooth %s, "
                   "%s\n", SWEEP[i].param, SWEEP[i].value,
                   ss_status_name(ref_d->status),
                   ss_status_name(ref_s->status),
                   fl.ev_ok ? "events agree" : "event sequences differ");
            fprintf(f, "%s\t%.17g\treference\t%s\tnan\tnan\tnan\tnan\t%zu\t"
                       "nan\tnan\t0\tnan\n", SWEEP[i].param, SWEEP[i].value,
                    ss_status_name(ref_d->status), ref_d->nev);
            continue;
        }
        double gpe = ref_d->nev ? (double)ref_d->w.gevals
                                      / (double)ref_d->nev : NAN;
        printf("   %-8s %9g %6zu %9.1f %8.1e", SWEEP[i].param, SWEEP[i].value,
               ref_d->nev, gpe, fl.ev);
        best bc = {INFINITY, NAN, NAN, 0};
        for (size_t j = 0; j < NSWEEP_METHODS; j++) {
            const method *m = SWEEP_METHODS[j];
            const double *tols = m->kind == K_CLOSED ? tol_closed : tol_num;
            size_t nt = 4;
            best b = {INFINITY, NAN, NAN, 0};
            double b_err = NAN;
            int last_status = SS_OK;
            for (size_t k = 0; k < nt; k++) {
                timing tm = time_method(&sc, m, tols[k], g_runs_min, tr);
                last_status = tr->status;
                errors e = compare(tr, m->model == DISC ? ref_d : ref_s);
                if (tr->status != SS_OK || !e.ev_ok || !(e.ev <= HEADLINE_ACC)
                    || !(tm.t_min < b.t_min))
                    continue;
                b = (best){tm.t_min, tm.t_median, tols[k], 1};
                b_err = e.ev;
            }
            if (j == 0)
                bc = b;
            double ratio = b.found && bc.found ? b.t_min / bc.t_min : NAN;
            fprintf(f, "%s\t%.17g\t%s\t%s\t%.17g\t%.17g\t%.17g\t%.17g\t%zu\t"
                       "%.17g\t%.17g\t%lu\t%.17g\n", SWEEP[i].param,
                    SWEEP[i].value, m->name, ss_status_name(last_status),
                    b.tol, b.t_min, b.t_median, ratio,
                    m->model == DISC ? ref_d->nev : ref_s->nev, b_err, gpe,
                    tr->w.steps, fl.ev);
            if (b.found)
                printf(" %10.4f (%6.1f)", b.t_min * 1e3, ratio);
            else
                printf(" %20s", "not reached");
            if (j > 0 && b.found && ratio < worst) {
                worst = ratio;
                snprintf(worst_buf, sizeof worst_buf, "%s at %s", m->name,
                         name);
                worst_at = worst_buf;
            }
        }
        printf("\n");
        fflush(stdout);
    }
    close_out(f);
    printf("   smallest ratio in the sweep: %.2f (%s)\n", worst, worst_at);
    fprintf(fsum, "sweep\tsmallest_ratio\t%.17g\n", worst);
    fprintf(fsum, "sweep\tsmallest_ratio_at\t%s\n", worst_at);
    free(ref_d);
    free(ref_s);
    free(alt);
    free(tr);
}

/* ---- a long horizon: who drifts ------------------------------------------
 * Slip-stick over 1e4 s: the closed form at 1e-16 against the test suite's
 * reference (absolute angles, error control relative to them) at 1e-12 and
 * against disc-rk8pd (rotating frame) at 1e-13: the largest event-time
 * differences, absolute (s). */
#define T_LONG 1e4

static void run_long(FILE *fsum)
{
    static ss_event pe[MAXEV];
    static ref_event re[MAXEV];
    static wpd_event we[MAXEV];
    ss_params p;
    ss_error err = {0, ""};
    static const double x0[4] = {0, 0, 0, 0};
    ss_params_default(&p);
    p.kappa_p = 50.0;
    p.kappa_i = 750.0;
    fprintf(stderr, "wpbench: long horizon\n");
    ss_piecewise *pw = ss_piecewise_alloc(&p, SS_RULE_PAPER, &err);
    size_t np = 0, nr = 0, nw = 0;
    int st = pw ? ss_piecewise_set_event_tol(pw, 1e-16) : err.status;
    if (st == SS_OK)
        st = ss_piecewise_reset(pw, 0.0, x0, &err);
    while (st == SS_OK) {
        ss_event ev;
        st = ss_piecewise_find_event(pw, T_LONG, &ev, &err);
        if (st != SS_OK)
            break;
        if (np < MAXEV)
            pe[np++] = ev;
        st = ss_piecewise_apply(pw, &ev, &err);
    }
    ss_piecewise_free(pw);
    int st_ref = ref_simulate(&p, 0, 0.0, x0, T_LONG, 1e-12, re, MAXEV, &nr,
                              NULL);
    wpd_options o = {"rk8pd", 1e-13, 1e-13, 1e-15, 0, 0, SS_RULE_PAPER};
    int st_w = wpd_simulate(&p, &o, 0.0, x0, T_LONG, we, MAXEV, &nw, NULL,
                            NULL, 0, NULL, NULL, &err);
    double d_ref = NAN, d_w = NAN;
    if (st < 0 || st_ref != SS_OK || st_w != SS_OK || np != nr || np != nw
        || np > MAXEV) {
        fprintf(stderr, "wpbench: long horizon: %s/%s/%s, %zu/%zu/%zu "
                "events\n", ss_status_name(st), ss_status_name(st_ref),
                ss_status_name(st_w), np, nr, nw);
    } else {
        d_ref = d_w = 0;
        for (size_t i = 0; i < np; i++) {
            d_ref = fmax(d_ref, fabs(pe[i].t - re[i].t));
            d_w = fmax(d_w, fabs(pe[i].t - we[i].t));
        }
    }
    printf("\n== long horizon, slipstick 0-%g s, %zu events: largest "
           "event-time difference of the closed form from the test "
           "reference %.3g s, from disc-rk8pd 1e-13 %.3g s\n", T_LONG, np,
           d_ref, d_w);
    fprintf(fsum, "long\tt_end\t%.17g\n", T_LONG);
    fprintf(fsum, "long\tevents\t%zu\n", np);
    fprintf(fsum, "long\tdiff_ref\t%.17g\n", d_ref);
    fprintf(fsum, "long\tdiff_wpd\t%.17g\n", d_w);
}

int main(int argc, char **argv)
{
    const char *only = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0)
            g_quick = 1, g_budget = TIME_BUDGET_QUICK,
            g_runs_min = RUNS_MIN_QUICK;
        else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc)
            g_out = argv[++i];
        else if (strcmp(argv[i], "--scenario") == 0 && i + 1 < argc)
            only = argv[++i];
        else {
            fprintf(stderr, "usage: wpbench [--quick] [--out DIR] "
                    "[--scenario slipstick|convergent|sweep|long|"
                    "smooth-stiff]\n");
            return 2;
        }
    }
    scenario sc[2];
    ss_params_default(&sc[0].p);
    sc[0].p.kappa_p = 50.0;        /* paper, figures 4-5 */
    sc[0].p.kappa_i = 750.0;
    sc[0].name = "slipstick";
    sc[0].title = "kappa_p = 50, kappa_i = 750 (figs. 4-5)";
    ss_params_default(&sc[1].p);
    sc[1].name = "convergent";
    sc[1].title = "Table 2 (figs. 2-3)";
    for (int i = 0; i < 2; i++)
        memset(sc[i].x0, 0, sizeof sc[i].x0);

    FILE *fsum = open_out("summary.tsv");
    fprintf(fsum, "# scenario\tkey\tvalue\n");
    fprintf(fsum, "all\tquick\t%d\n", g_quick);
    fprintf(fsum, "all\tJ_T\t%.17g\n", sc[0].p.J_T);
    fprintf(fsum, "all\tt_end\t%.17g\n", T_END);
    fprintf(fsum, "all\truns_min\t%d\n", g_runs_min);
    fprintf(fsum, "all\tref_disc_tol\t%.17g\n", REF_DISC_TOL);
    fprintf(fsum, "all\tref_smooth_tol\t%.17g\n", REF_SMOOTH_TOL);
    fprintf(fsum, "all\tref_cvode_tol\t%.17g\n", REF_CVODE_TOL);
    fprintf(fsum, "all\tsundials\t%s\n", wpc_version());
    fprintf(fsum, "all\tkappa_p\t%.17g\n", sc[0].p.kappa_p);
    fprintf(fsum, "all\tkappa_i\t%.17g\n", sc[0].p.kappa_i);
    fprintf(fsum, "all\tgrid_dt\t%.17g\n", GRID_DT);
    fprintf(fsum, "all\tbudget_ms\t%.17g\n", 1e3 * g_budget);
    fprintf(fsum, "all\tstate_evals\t%d\n", STATE_EVALS);
    fprintf(fsum, "all\theadline_acc\t%.17g\n", HEADLINE_ACC);
    printf("wpbench: %s mode; J_T = %g; times are wall clock, minimum and "
           "median of >= %d runs after a warm-up; SUNDIALS %s\n",
           g_quick ? "quick" : "full", sc[0].p.J_T, g_runs_min,
           wpc_version());
    double t0 = now();
    for (int i = 0; i < 2; i++)
        if (!only || strcmp(only, sc[i].name) == 0)
            run_scenario(&sc[i], fsum);
    if (!only || strcmp(only, "sweep") == 0)
        run_sweep(fsum);
    if (!only || strcmp(only, "long") == 0)
        run_long(fsum);
    if (!only || strcmp(only, "smooth-stiff") == 0)
        wss_run(fsum, open_out, close_out, g_quick ? 3 : 11,
                g_quick ? 0.5 : 3.0);
    close_out(fsum);
    fprintf(stderr, "wpbench: done in %.1f s\n", now() - t0);
    return 0;
}
