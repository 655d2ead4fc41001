/* opmap.c: classification of the attractor reached at one parameter point
 * (stickslip/opmap.h): steady rotation, slip-stick, backspin, other. */
#include <math.h>
#include <string.h>
#include "stickslip/opmap.h"
#include "cycle_impl.h"
#include "portable_math.h"
#include "stickslip/smooth_cycles.h"

const char *ss_opmap_class_name(ss_opmap_class c)
{
    switch (c) {
    case SS_OPMAP_STEADY: return "steady";
    case SS_OPMAP_SLIPSTICK: return "slip-stick";
    case SS_OPMAP_BACKSPIN: return "backspin";
    case SS_OPMAP_OTHER: return "other";
    }
    return "?";
}

void ss_opmap_opts_default(ss_opmap_opts *o)
{
    o->t_end = 300;
    o->rule = SS_RULE_PAPER;
    o->smooth = NULL;
}

static void point_other(ss_opmap_point *pt, int status, double max_td)
{
    pt->cls = SS_OPMAP_OTHER;
    pt->period = NAN;
    pt->stick_duration = NAN;
    pt->max_theta_dot = max_td;
    pt->status = status;
}

static void point_steady(ss_opmap_point *pt, const ss_params *p)
{
    pt->cls = SS_OPMAP_STEADY;
    pt->period = NAN;
    pt->stick_duration = 0;
    pt->max_theta_dot = p->Omega_0;
    pt->status = SS_OK;
}

static void point_init(ss_opmap_point *pt)
{
    memset(pt, 0, sizeof *pt);
    pt->period = pt->stick_duration = pt->max_theta_dot = NAN;
    strcpy(pt->sequence, "-");
}

static int has_reversal(const ss_phase_kind *seq, int n)
{
    for (int i = 0; i < n; i++)
        if (seq[i] == SS_SLIP_NEG)
            return 1;
    return 0;
}

/* ---- piecewise ---------------------------------------------------------- */

int ss_opmap_classify_piecewise(const ss_params *p, const ss_opmap_opts *o,
                                const double x0[4], ss_opmap_point *pt,
                                ss_error *err)
{
    ss_opmap_opts def;
    if (!o) {
        ss_opmap_opts_default(&def);
        o = &def;
    }
    double t_end = o->t_end > 0 ? o->t_end : 300;
    point_init(pt);
    ss_piecewise *pw = ss_piecewise_alloc(p, o->rule, err);
    if (!pw)
        return err ? err->status : SS_ENOMEM;
    ss_error e;
    int st = ss_piecewise_reset(pw, 0, x0, &e);
    double xs[3] = {0, 0, 0}, t_onset = -1, prev_onset = -1;
    double max_td = -INFINITY;
    while (st == SS_OK) {
        ss_event ev;
        st = ss_piecewise_find_event(pw, t_end, &ev, &e);
        if (st != SS_OK)
            break;
        if (ev.t > 2 * t_end / 3)
            max_td = fmax(max_td, ev.x[3]);
        if (ev.to == SS_STICK && ev.from != SS_STICK) {
            ss_section_from_state(p, ev.t, ev.x, xs);
            prev_onset = t_onset;
            t_onset = ev.t;
        }
        st = ss_piecewise_apply(pw, &ev, &e);
    }
    if (st == SS_NEVER) {
        point_steady(pt, p);
        ss_piecewise_free(pw);
        return SS_OK;
    }
    if (st < 0 || t_onset < 0) {
        /* a failure, or slip up to the horizon without a provable end */
        point_other(pt, st < 0 ? st : SS_HORIZON, max_td);
        ss_piecewise_free(pw);
        return SS_OK;
    }
    /* Stick onsets continue to the horizon: the last one is on (or near)
     * the attractor.  The period of the last leg bounds the cycle's. */
    double leg = prev_onset >= 0 ? t_onset - prev_onset : t_end;
    double max_period = fmax(10 * leg, 100);
    int last = SS_EMAXITER;
    for (int m = 1; m <= 4; m++) {
        ss_orbit orb;
        last = ss_orbit_newton(pw, xs, m, m * max_period, &orb, &e);
        if (last != SS_OK || !orb.stable)
            continue;
        /* Newton must land on the cycle being approached, not jump to a
         * distant fixed point: the guess lies within 10 % of it. */
        double d = 0, s = 0;
        for (int i = 0; i < 3; i++) {
            d = fmax(d, fabs(orb.x[i] - xs[i]));
            s = fmax(s, fabs(orb.x[i]));
        }
        if (d > 0.1 * (1 + s)) {
            last = SS_EMAXITER;
            continue;
        }
        pt->cls = has_reversal(orb.seq, orb.nphases) ? SS_OPMAP_BACKSPIN
                                                     : SS_OPMAP_SLIPSTICK;
        pt->period = orb.period;
        pt->stick_duration = orb.stick_duration;
        pt->max_theta_dot = orb.max_theta_dot;
        pt->m = m;
        memcpy(pt->x, orb.x, sizeof pt->x);
        memcpy(pt->start, orb.x, sizeof orb.x);
        pt->start[3] = 0;
        ss_sequence_text(&orb.last, pt->sequence, sizeof pt->sequence);
        if (m > 1) {
            /* the whole cycle: m legs */
            size_t n = 0;
            pt->sequence[0] = '\0';
            for (int i = 0; i < orb.nphases && i < SS_SEQ_MAX; i++) {
                const char *name = ss_phase_name(orb.seq[i]);
                size_t len = strlen(name);
                if (n + len + 2 > sizeof pt->sequence)
                    break;
                if (n)
                    pt->sequence[n++] = ' ';
                memcpy(pt->sequence + n, name, len + 1);
                n += len;
            }
        }
        pt->status = SS_OK;
        ss_piecewise_free(pw);
        return SS_OK;
    }
    point_other(pt, last == SS_OK ? SS_EMAXITER : last, max_td);
    ss_piecewise_free(pw);
    return SS_OK;
}

/* ---- smooth ------------------------------------------------------------- */

enum { ONSETS_MAX = 4 };

typedef struct smooth_watch {
    double t_from;              /* start of the observed window */
    double onset[ONSETS_MAX];   /* last stick onsets, most recent last */
    int nonset;
    double stick_start;         /* current quasi-stick began here, or -1 */
    double stick[ONSETS_MAX];   /* stick time accumulated per leg */
    int neg[ONSETS_MAX];        /* slip- seen in the leg */
    double max_td[ONSETS_MAX];  /* largest theta_dot in the leg */
    double max_window;          /* largest theta_dot in the window */
    int sticks_in_window;
    double dev_a, dev_b;        /* max |theta_dot - Omega_0| over the
                                   window's first and second half */
    double t_mid;
    double Omega_0;
    double start[4];            /* rotating-frame state at the last onset */
} smooth_watch;

static void shift_leg(smooth_watch *w, double t)
{
    if (w->nonset == ONSETS_MAX) {
        memmove(w->onset, w->onset + 1, (ONSETS_MAX - 1) * sizeof(double));
        memmove(w->stick, w->stick + 1, (ONSETS_MAX - 1) * sizeof(double));
        memmove(w->neg, w->neg + 1, (ONSETS_MAX - 1) * sizeof(int));
        memmove(w->max_td, w->max_td + 1, (ONSETS_MAX - 1) * sizeof(double));
        w->nonset--;
    }
    int k = w->nonset++;
    w->onset[k] = t;
    w->stick[k] = 0;
    w->neg[k] = 0;
    w->max_td[k] = 0;
}

static int watch_event(const ss_smooth_event *ev, void *ctx)
{
    smooth_watch *w = ctx;
    if (ev->kind != SS_SMOOTH_THRESHOLD)
        return 0;
    /* a leg begins where slip+ falls into quasi-stick; a pass through the
     * band on the way into or out of slip- belongs to the leg */
    if (ev->to == SS_STICK && ev->from == SS_SLIP_POS) {
        shift_leg(w, ev->t);
        w->start[0] = ev->x[0] - w->Omega_0 * ev->t;
        w->start[1] = ev->x[1];
        w->start[2] = ev->x[2] - w->Omega_0 * ev->t;
        w->start[3] = ev->x[3];
        if (ev->t >= w->t_from)
            w->sticks_in_window++;
    }
    int k = w->nonset - 1;
    if (ev->to == SS_STICK)
        w->stick_start = ev->t;
    else if (ev->from == SS_STICK && w->stick_start >= 0) {
        if (k >= 0)
            w->stick[k] += ev->t - w->stick_start;
        w->stick_start = -1;
    }
    if (ev->to == SS_SLIP_NEG && k >= 0)
        w->neg[k] = 1;
    return 0;
}

static int watch_sample(double t, const double x[4], ss_phase_kind phase,
                        void *ctx)
{
    (void)phase;
    smooth_watch *w = ctx;
    if (w->nonset > 0)
        w->max_td[w->nonset - 1] = fmax(w->max_td[w->nonset - 1], x[3]);
    if (t >= w->t_from)
        w->max_window = fmax(w->max_window, x[3]);
    if (t >= w->t_mid)
        w->dev_b = fmax(w->dev_b, fabs(x[3] - w->Omega_0));
    else if (t >= w->t_from)
        w->dev_a = fmax(w->dev_a, fabs(x[3] - w->Omega_0));
    return 0;
}

int ss_opmap_classify_smooth(const ss_params *p, const ss_opmap_opts *o,
                             const double x0[4], ss_opmap_point *pt,
                             ss_error *err)
{
    ss_opmap_opts def;
    if (!o) {
        ss_opmap_opts_default(&def);
        o = &def;
    }
    double t_end = o->t_end > 0 ? o->t_end : 300;
    point_init(pt);
    pt->m = 1;
    ss_smooth_options so;
    if (o->smooth)
        so = *o->smooth;
    else
        ss_smooth_options_default(&so);
    smooth_watch w = {.t_from = 2 * t_end / 3, .stick_start = -1,
                      .max_window = -INFINITY, .t_mid = 5 * t_end / 6,
                      .Omega_0 = p->Omega_0};
    so.on_event = watch_event;
    so.on_sample = watch_sample;
    so.ctx = &w;
    so.dt_out = 0;       /* every step end: the maximum of theta_dot */
    ss_smooth_result res;
    ss_error e;
    int st = ss_smooth_run(p, 0, x0, t_end, &so, &res, &e);
    if (st == SS_EINVAL) {
        if (err)
            *err = e;
        return st;
    }
    if (st != SS_OK) {
        point_other(pt, st, w.max_window);
        return SS_OK;
    }
    if (w.sticks_in_window == 0) {
        if (w.dev_b < 1e-3 * fmax(p->Omega_0, 1e-3) && w.dev_b <= w.dev_a) {
            point_steady(pt, p);
            return SS_OK;
        }
        /* Not yet close, but converging: the steady rotation is linearly
         * stable and the deviation fell over the last sixth by at least
         * half (in the exponent) the decay its leading eigenvalue predicts.
         * A lightly damped steady state (Re lambda ~ -0.007/s at high speed
         * and light W) takes thousands of seconds to come within 1e-3;
         * an approach to a cycle keeps its deviation instead. */
        ss_smooth_steady s;
        if (ss_smooth_steady_state(p, &s, NULL) == SS_OK && s.stable
            && w.dev_b <= w.dev_a * ss__pm_exp(0.5 * s.lambda_re[3] * t_end / 6)) {
            point_steady(pt, p);
            return SS_OK;
        }
        point_other(pt, SS_HORIZON, w.max_window);
        return SS_OK;
    }
    if (w.nonset < 3 || w.sticks_in_window < 3) {
        point_other(pt, SS_HORIZON, w.max_window);
        return SS_OK;
    }
    int n = w.nonset;
    double T1 = w.onset[n - 1] - w.onset[n - 2];
    double T0 = w.onset[n - 2] - w.onset[n - 3];
    if (!(fabs(T1 - T0) <= 1e-3 * T1)) {
        point_other(pt, SS_EMAXITER, w.max_window);
        return SS_OK;
    }
    /* the last complete leg: onset[n-2] .. onset[n-1] */
    pt->cls = w.neg[n - 2] ? SS_OPMAP_BACKSPIN : SS_OPMAP_SLIPSTICK;
    pt->period = T1;
    pt->stick_duration = w.stick[n - 2];
    pt->max_theta_dot = w.max_td[n - 2];
    memcpy(pt->start, w.start, sizeof pt->start);
    strcpy(pt->sequence, w.neg[n - 2] ? "stick slip+ slip-" : "stick slip+");
    pt->status = SS_OK;
    return SS_OK;
}

int ss_opmap_classify(const ss_params *p, ss_model model,
                      const ss_opmap_opts *o, const double x0[4],
                      ss_opmap_point *pt, ss_error *err)
{
    switch (model) {
    case SS_MODEL_PIECEWISE:
        return ss_opmap_classify_piecewise(p, o, x0, pt, err);
    case SS_MODEL_SMOOTH:
        return ss_opmap_classify_smooth(p, o, x0, pt, err);
    }
    return ss_error_set(err, SS_EINVAL, "unknown model %d", (int)model);
}

/* ---- the edge of existence ---------------------------------------------- */

int ss__cycle_start_init(ss__cycle_start *cs, const ss_params *q,
                         const ss_cycle_model *m, ss_rule rule,
                         const char *name, const double x0[4],
                         ss_error *err)
{
    ss_cycle_model_opts mo;
    ss_cycle_model_opts_default(&mo);
    mo.rule = rule;
    int st = m->map_init(&cs->ctx, q, name, &mo, err);
    if (st != SS_OK)
        return st;
    ss_cycle c;
    mo.max_period = 1e3; /* (the search for the start's cycle) */
    if ((st = m->through(q, &mo, x0, &c, err)) != SS_OK) {
        ss_cycle_ctx_release(&cs->ctx);
        return st;
    }
    memcpy(cs->x, c.x, sizeof cs->x);
    if (m->exact) /* (the smooth map keeps its default bound) */
        m->set_bound(&cs->ctx, 10 * c.period);
    return SS_OK;
}

typedef struct edge_watch {
    double edge;
    const char *label;
    int smooth_fold;    /* a fold ends the branch (the smooth model) */
} edge_watch;

/* The smooth branch ends at its fold (the stable slip-stick cycle meets the
 * unstable one); the piecewise branch ends at a grazing, and its folds are
 * turns of an S inside the family (two cycles coexist between them). */
static int watch_special(const ss_cont_point *pt, void *ctx)
{
    edge_watch *w = ctx;
    if (!pt->label)
        return 0;
    if (strcmp(pt->label, "grazing") == 0
        || (w->smooth_fold && strcmp(pt->label, "fold") == 0)
        || strcmp(pt->label, "sequence-change") == 0) {
        w->edge = pt->param;
        w->label = pt->label;
        return 1;   /* stop: the edge is found */
    }
    return 0;
}

int ss_opmap_edge(const ss_params *p, ss_model model, ss_rule rule,
                  const char *name, double from, double to,
                  const double x0[4], double *edge, const char **label,
                  ss_error *err)
{
    *edge = NAN;
    if (label)
        *label = NULL;
    ss_params q = *p;
    int st = ss_params_set(&q, name, from, err);
    if (st != SS_OK)
        return st;
    const ss_cycle_model *m = ss_cycle_model_of(model);
    if (!m)
        return ss_error_set(err, SS_EINVAL, "unknown model %d", (int)model);
    ss__cycle_start cs;
    if ((st = ss__cycle_start_init(&cs, &q, m, rule, name, x0, err))
        != SS_OK)
        return st;
    edge_watch w = {NAN, NULL, model == SS_MODEL_SMOOTH};
    ss_cont_opts opts = {.from = from, .to = to, .max_points = 600,
                         .on_point = watch_special, .cb_ctx = &w};
    ss_cont_result res;
    st = ss_continue_cycles(&cs.ctx.map, cs.x, from, &opts, &res, err);
    ss_cont_result_free(&res);
    ss_cycle_ctx_release(&cs.ctx);
    if (w.label) {
        *edge = w.edge;
        if (label)
            *label = w.label;
        return SS_OK;
    }
    return st < 0 ? st : SS_HORIZON;
}
