/* compare.c: the piecewise model (5) against the smooth model (6) on one
 * grid, paper secs. 4.2 and 5.  See stickslip/compare.h.
 *
 * Two passes.  The smooth run goes first: its samples (time, state, phase)
 * are stored, and its threshold events build the quasi-stick intervals.
 * The piecewise run follows; for every phase it evaluates the closed form
 * at the stored sample times that fall in the phase, compares, and hands
 * both states to the caller's callback.  Sampling the piecewise model at
 * the smooth model's own sample times (rather than recomputing a grid)
 * makes the pairing exact, including the sample at t_end. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "stickslip/compare.h"

void ss_compare_options_default(ss_compare_options *o)
{
    memset(o, 0, sizeof *o);
    o->rule = SS_RULE_PAPER;
    o->dt_out = 0.01;
    ss_smooth_options_default(&o->smooth);
}

void ss_compare_result_free(ss_compare_result *res)
{
    if (!res)
        return;
    free(res->piecewise.sticks);
    free(res->smooth.sticks);
    memset(res, 0, sizeof *res);
}

/* ---- Interval lists ------------------------------------------------------ */

static int track_open(ss_compare_track *tr, size_t *cap, double t0)
{
    if (tr->nsticks == *cap) {
        size_t n = *cap ? 2 * *cap : 16;
        ss_stick_interval *s = realloc(tr->sticks, n * sizeof *s);
        if (!s)
            return SS_ENOMEM;
        tr->sticks = s;
        *cap = n;
    }
    tr->sticks[tr->nsticks].t0 = t0;
    tr->sticks[tr->nsticks].t1 = t0;
    tr->sticks[tr->nsticks].open = 1;
    tr->nsticks++;
    return SS_OK;
}

static void track_close(ss_compare_track *tr, double t1, double t_end)
{
    ss_stick_interval *s = &tr->sticks[tr->nsticks - 1];
    s->t1 = t1;
    s->open = 0;
    if (tr->first_release < 0 && t1 < t_end)
        tr->first_release = t1;
}

static void track_finish(ss_compare_track *tr, double t_end)
{
    tr->stick_total = 0;
    for (size_t i = 0; i < tr->nsticks; i++) {
        if (tr->sticks[i].open)
            tr->sticks[i].t1 = t_end;
        tr->stick_total += tr->sticks[i].t1 - tr->sticks[i].t0;
    }
}

/* ---- Pass 1: the smooth run ---------------------------------------------- */

typedef struct smooth_pass {
    double *t, *x;            /* samples: t[k], x[4 k .. 4 k + 3] */
    signed char *phase;
    size_t n, cap;
    ss_compare_track *tr;
    size_t tr_cap;
    int in_stick;             /* current phase is SS_STICK */
    int started;              /* first sample seen */
    double t_end;
} smooth_pass;

static int smooth_sample(double t, const double x[4], ss_phase_kind phase,
                         void *ctx)
{
    smooth_pass *s = ctx;
    if (s->n == s->cap) {
        size_t n = s->cap ? 2 * s->cap : 1024;
        double *nt = realloc(s->t, n * sizeof *nt);
        if (!nt)
            return SS_ENOMEM;
        s->t = nt;
        double *nx = realloc(s->x, 4 * n * sizeof *nx);
        if (!nx)
            return SS_ENOMEM;
        s->x = nx;
        signed char *np = realloc(s->phase, n);
        if (!np)
            return SS_ENOMEM;
        s->phase = np;
        s->cap = n;
    }
    if (!s->started) {          /* the sample at t = 0: the initial phase */
        s->started = 1;
        s->in_stick = phase == SS_STICK;
        if (s->in_stick && track_open(s->tr, &s->tr_cap, t) != SS_OK)
            return SS_ENOMEM;
    }
    s->t[s->n] = t;
    memcpy(s->x + 4 * s->n, x, 4 * sizeof *x);
    s->phase[s->n] = (signed char)phase;
    s->n++;
    return 0;
}

static int smooth_event(const ss_smooth_event *ev, void *ctx)
{
    smooth_pass *s = ctx;
    if (ev->from != SS_STICK && ev->to == SS_STICK && !s->in_stick) {
        if (track_open(s->tr, &s->tr_cap, ev->t) != SS_OK)
            return SS_ENOMEM;
        s->in_stick = 1;
    } else if (ev->from == SS_STICK && ev->to != SS_STICK && s->in_stick) {
        track_close(s->tr, ev->t, s->t_end);
        s->in_stick = 0;
    }
    return 0;
}

/* ---- Pass 2: the piecewise run ------------------------------------------- */

typedef struct piecewise_pass {
    const smooth_pass *sm;
    size_t k;                  /* next stored sample to compare */
    ss_compare_result *res;
    size_t tr_cap;
    ss_compare_sample_fn fn;
    void *ctx;
    double t_end;
} piecewise_pass;

static void compare_sample(piecewise_pass *q, double t, const double xp[4],
                           const double xs[4])
{
    ss_compare_result *r = q->res;
    double dtd = fabs(xp[3] - xs[3]), dad = fabs(xp[1] - xs[1]);
    if (dtd > r->max_delta_theta_dot) {
        r->max_delta_theta_dot = dtd;
        r->t_max_delta_theta_dot = t;
    }
    if (dad > r->max_delta_alpha_dot) {
        r->max_delta_alpha_dot = dad;
        r->t_max_delta_alpha_dot = t;
    }
    r->max_delta_theta = fmax(r->max_delta_theta, fabs(xp[2] - xs[2]));
    r->max_delta_alpha = fmax(r->max_delta_alpha, fabs(xp[0] - xs[0]));
    r->nsamples++;
}

static int piecewise_phase(const ss_piecewise *pw, const ss_event *ev,
                           double t_stop, void *ctx)
{
    piecewise_pass *q = ctx;
    ss_phase_kind kind = ss_piecewise_phase(pw);
    ss_compare_track *tr = &q->res->piecewise;
    if (kind == SS_STICK) {
        if (track_open(tr, &q->tr_cap, ss_piecewise_phase_start(pw)) != SS_OK)
            return SS_ENOMEM;
        if (ev)
            track_close(tr, t_stop, q->t_end);
    }
    /* Samples of this phase: t <= t_stop (an event time belongs to the
     * phase that ends there; the state is continuous). */
    const smooth_pass *sm = q->sm;
    for (; q->k < sm->n && (!ev || sm->t[q->k] <= t_stop); q->k++) {
        double t = sm->t[q->k], xp[4];
        const double *xs = sm->x + 4 * q->k;
        if (ss_piecewise_state(pw, t, xp) != SS_OK)
            return SS_ENUMERIC;
        compare_sample(q, t, xp, xs);
        if (q->fn) {
            int rc = q->fn(t, xp, kind, xs, (ss_phase_kind)sm->phase[q->k],
                           q->ctx);
            if (rc)
                return rc;
        }
    }
    if (!ev) {
        tr->final_phase = kind;
        if (ss_piecewise_state(pw, t_stop, tr->x_end) != SS_OK)
            return SS_ENUMERIC;
    }
    return 0;
}

/* ---- The comparison ------------------------------------------------------ */

int ss_compare(const ss_params *p, const double x0[4], double t_end,
               const ss_compare_options *opt, ss_compare_result *res,
               ss_error *err)
{
    ss_compare_options dflt;
    if (!opt) {
        ss_compare_options_default(&dflt);
        opt = &dflt;
    }
    if (!p || !x0 || !res)
        return ss_error_set(err, SS_EINVAL, "compare: NULL argument");
    memset(res, 0, sizeof *res);
    if (!(t_end > 0) || !isfinite(t_end))
        return ss_error_set(err, SS_EINVAL, "compare: t_end = %g must be "
                            "positive and finite", t_end);
    if (!(opt->dt_out > 0) || !isfinite(opt->dt_out))
        return ss_error_set(err, SS_EINVAL, "compare: dt_out = %g must be "
                            "positive and finite", opt->dt_out);
    for (int i = 0; i < 4; i++)
        if (!isfinite(x0[i]))
            return ss_error_set(err, SS_EINVAL, "compare: initial state "
                                "component %d is not finite", i);
    int st = ss_params_check(p, err);
    if (st != SS_OK)
        return st;

    res->t_end = t_end;
    res->dt_out = opt->dt_out;
    res->piecewise.first_release = res->smooth.first_release = -1;

    /* Pass 1: smooth. */
    smooth_pass sm = {0};
    sm.tr = &res->smooth;
    sm.t_end = t_end;
    ss_smooth_options so = opt->smooth;
    so.dt_out = opt->dt_out;
    so.on_sample = smooth_sample;
    so.on_event = smooth_event;
    so.ctx = &sm;
    ss_smooth_result sr;
    ss_error e2 = {0, ""};
    ss_piecewise *pw = NULL;
    st = ss_smooth_run(p, 0.0, x0, t_end, &so, &sr, &e2);
    if (st != SS_OK) {
        if (st == SS_ENOMEM && e2.message[0] == '\0')
            ss_error_set(err, st, "smooth: out of memory for %zu samples",
                         sm.n);
        else
            ss_error_set(err, st, "smooth: %s", e2.message[0]
                         ? e2.message : ss_status_message(st));
        goto fail;
    }
    res->smooth_stats = sr.stats;
    res->eps_stick = sr.eps_stick;
    res->smooth.final_phase = sr.phase;
    memcpy(res->smooth.x_end, sr.x, sizeof sr.x);
    track_finish(&res->smooth, t_end);

    /* Pass 2: piecewise, on the smooth samples' times. */
    pw = ss_piecewise_alloc(p, opt->rule, &e2);
    if (!pw) {
        st = ss_error_set(err, e2.status, "piecewise: %s", e2.message);
        goto fail;
    }
    if ((st = ss_piecewise_reset(pw, 0.0, x0, &e2)) != SS_OK) {
        ss_error_set(err, st, "piecewise: %s", e2.message);
        goto fail;
    }
    piecewise_pass q = {&sm, 0, res, 0, opt->on_sample, opt->ctx, t_end};
    e2.status = SS_OK;
    e2.message[0] = '\0';
    st = ss_piecewise_run(pw, t_end, piecewise_phase, &q, &e2);
    if (st != SS_OK) {
        ss_error_set(err, st, "piecewise: %s", e2.message[0]
                     ? e2.message : ss_status_message(st));
        goto fail;
    }
    if (q.k != sm.n) {
        st = ss_error_set(err, SS_ESTATE, "compare: %zu of %zu samples "
                          "compared", q.k, sm.n);
        goto fail;
    }
    ss_piecewise_get_stats(pw, &res->piecewise_stats);
    track_finish(&res->piecewise, t_end);
    ss_piecewise_free(pw);
    free(sm.t);
    free(sm.x);
    free(sm.phase);
    return SS_OK;

fail:
    ss_piecewise_free(pw);
    free(sm.t);
    free(sm.x);
    free(sm.phase);
    ss_compare_result_free(res);
    return st;
}
