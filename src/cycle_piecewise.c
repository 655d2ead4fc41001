/* cycle_piecewise.c: the piecewise model's entry of the cycle-model table
 * (stickslip/cycle_model.h): its cycles by Newton on the exact return map
 * P^m (orbit.c), its returns, and its section map for the continuation in
 * one parameter, with the grazing monitors that explain a stall. */
#include <math.h>
#include <string.h>
#include "stickslip/stickslip.h"

/* An orbit of the return map as the table's cycle record. */
static void cycle_of(const ss_orbit *o, const double x[3], ss_cycle *c)
{
    memset(c, 0, sizeof *c);
    c->n = 3;
    memcpy(c->x, x, 3 * sizeof *x);
    c->m = o->m;
    c->period = o->period;
    c->stick_duration = o->stick_duration;
    c->max_theta_dot = o->max_theta_dot;
    c->nphases = o->nphases;
    memcpy(c->seq, o->seq, sizeof o->seq);
    c->nmult = 3;
    c->iterations = o->iterations;
    c->residual = o->residual;
}

static double bound_of(const ss_cycle_model_opts *o)
{
    return o && o->max_period > 0 ? o->max_period : SS_MAX_PERIOD;
}

/* The orbit's multipliers into c, as ss_orbit_multipliers has them. */
static int with_multipliers(const ss_orbit *o, ss_cycle *c)
{
    c->nmult = 3;
    c->max_abs_multiplier = 0;
    for (int i = 0; i < 3; i++) {
        c->mult_re[i] = o->mult_re[i];
        c->mult_im[i] = o->mult_im[i];
        c->trivial[i] = o->trivial[i];
        if (!o->trivial[i])
            c->max_abs_multiplier = fmax(c->max_abs_multiplier,
                                         hypot(o->mult_re[i],
                                               o->mult_im[i]));
    }
    c->stable = o->stable;
    return SS_OK;
}

static int pw_from_attractor(const ss_params *p, const ss_cycle_model_opts *o,
                             const double x0[4], ss_cycle *c, ss_error *err)
{
    ss_piecewise *pw = ss_piecewise_alloc(p, o->rule, err);
    if (!pw)
        return err ? err->status : SS_EINVAL;
    ss_orbit orb;
    int st = ss_orbit_from_attractor(pw, x0, o->skip, o->m, bound_of(o),
                                     &orb, err);
    ss_piecewise_free(pw);
    if (st == SS_OK) {
        cycle_of(&orb, orb.x, c);
        with_multipliers(&orb, c);
    }
    return st;
}

static int pw_newton(const ss_params *p, const ss_cycle_model_opts *o,
                     const double *guess, ss_cycle *c, ss_error *err)
{
    ss_piecewise *pw = ss_piecewise_alloc(p, o->rule, err);
    if (!pw)
        return err ? err->status : SS_EINVAL;
    ss_orbit orb;
    int st = ss_orbit_newton(pw, guess, o->m, bound_of(o), &orb, err);
    ss_piecewise_free(pw);
    if (st == SS_OK) {
        cycle_of(&orb, orb.x, c);
        with_multipliers(&orb, c);
    }
    return st;
}

/* The first stick onset from x0, then the returns to the section. */
static int pw_returns(const ss_params *p, const ss_cycle_model_opts *o,
                      const double x0[4], long nret, ss_section_fn fn,
                      void *ctx, long *count, ss_error *err)
{
    ss_piecewise *pw = ss_piecewise_alloc(p, o->rule, err);
    *count = 0;
    if (!pw)
        return err ? err->status : SS_EINVAL;
    int st = ss_piecewise_reset(pw, 0, x0, err);
    double xs[3] = {0, 0, 0}, t = 0;
    const double horizon = bound_of(o);
    while (st == SS_OK) {
        ss_event ev;
        st = ss_piecewise_find_event(pw, t + horizon, &ev, err);
        if (st != SS_OK)
            break;
        if (ev.to == SS_STICK && ev.from != SS_STICK) {
            ss_section_from_state(p, ev.t, ev.x, xs);
            t = ev.t;
            break;
        }
        t = ev.t;
        st = ss_piecewise_apply(pw, &ev, err);
    }
    long n = 0;
    while (st == SS_OK && n < nret) {
        ss_return r;
        st = ss_return_map(pw, xs, horizon, &r, NULL, err);
        if (st != SS_OK)
            break;
        if (fn(n, t, r.tau, xs, ctx))
            break;
        t += r.period;
        for (int i = 0; i < 3; i++)
            xs[i] = r.x[i];
        n++;
    }
    ss_piecewise_free(pw);
    *count = n;
    return st == SS_HORIZON ? SS_NEVER : st;
}

/* ---- the section map for the continuation ------------------------------ */

/* A return's grazing monitors into a continuation point. */
static void monitors_of(const ss_return *r, ss_cont_point *info)
{
    info->min_slip_theta_dot = r->min_slip_theta_dot;
    info->min_stick_margin = r->min_stick_margin;
    info->min_end_margin = r->min_end_margin;
    info->min_release_margin = r->min_release_margin;
    info->min_end_slope = r->min_end_slope;
}

static int pw_eval(void *vctx, double mu, const double *x, double *Px,
                   double *DP, ss_cont_point *info, ss_error *err)
{
    ss_pw_cycle_ctx *c = vctx;
    ss_params p = c->base;
    int st = ss_params_set(&p, ss_param_name(c->index), mu, err);
    if (st == SS_OK)
        st = ss_params_check(&p, err);
    if (st != SS_OK)
        return st;
    ss_piecewise *pw = ss_piecewise_alloc(&p, c->rule, err);
    if (!pw)
        return err ? err->status : SS_EINVAL;
    ss_orbit o;
    st = ss_return_map_m(pw, x, c->m, c->max_period, &o, Px, DP, err);
    /* The bound follows the branch: ten periods of every cycle met.  A
     * branch whose period grows (W from 1e5 to 2.6e6, the stick twenty
     * times longer) had reached the first bound and ended there, as if at
     * an existence boundary ("no stick onset follows"). */
    if (st == SS_OK && 10 * o.period > c->max_period)
        c->max_period = 10 * o.period;
    if (st == SS_OK && info) {
        ss_cycle cy;
        cycle_of(&o, x, &cy);
        if (DP && (st = ss_orbit_multipliers(DP, &o, err)) == SS_OK)
            with_multipliers(&o, &cy);
        ss_cycle_to_point(&cy, mu, info);
        monitors_of(&o.last, info);
    }
    ss_piecewise_free(pw);
    if (st == SS_NEVER || st == SS_HORIZON)
        st = ss_error_set(err, SS_NEVER, "no stick onset follows at "
                          "%s = %.17g", ss_param_name(c->index), mu);
    return st;
}

/* The refined monitors of the cycle's last leg (pw_eval's, refined). */
static int pw_monitor(void *vctx, double mu, const double *x,
                      ss_cont_point *info, ss_error *err)
{
    ss_pw_cycle_ctx *c = vctx;
    ss_params p = c->base;
    int st = ss_params_set(&p, ss_param_name(c->index), mu, err);
    if (st != SS_OK)
        return st;
    ss_piecewise *pw = ss_piecewise_alloc(&p, c->rule, err);
    if (!pw)
        return err ? err->status : SS_EINVAL;
    double xc[3];
    memcpy(xc, x, sizeof xc);
    ss_return r;
    for (int leg = 0; leg < c->m && st == SS_OK; leg++) {
        st = leg + 1 < c->m ? ss_return_map(pw, xc, c->max_period, &r, NULL,
                                            err)
                            : ss_return_map_monitored(pw, xc, c->max_period,
                                                      &r, err);
        memcpy(xc, r.x, sizeof xc);
    }
    if (st == SS_OK)
        monitors_of(&r, info);
    ss_piecewise_free(pw);
    return st;
}

int ss_pw_cycle_map_init(ss_cycle_map *map, ss_pw_cycle_ctx *ctx,
                         const ss_params *p, ss_rule rule, const char *name,
                         ss_error *err)
{
    int idx = ss_param_index(name);
    if (idx < 0)
        return ss_error_set(err, SS_EINVAL, "unknown parameter '%s'",
                            name ? name : "(null)");
    ctx->base = *p;
    ctx->rule = rule;
    ctx->index = idx;
    ctx->m = 1;
    ctx->max_period = SS_MAX_PERIOD;
    map->n = 3;
    map->eval = pw_eval;
    map->ctx = ctx;
    map->monitor = pw_monitor;
    map->exact = 1;
    return SS_OK;
}

static int pw_map_init(ss_cycle_ctx *ctx, const ss_params *p,
                       const char *name, const ss_cycle_model_opts *o,
                       ss_error *err)
{
    ctx->model = ss_cycle_piecewise;
    int st = ss_pw_cycle_map_init(&ctx->map, &ctx->u.pw, p, o->rule, name,
                                  err);
    if (st == SS_OK && o->max_period > 0)
        ctx->u.pw.max_period = o->max_period;
    ctx->map.ctx = &ctx->u.pw;
    return st;
}

static double pw_bound(const ss_cycle_ctx *ctx)
{
    return ctx->u.pw.max_period;
}

static void pw_set_bound(ss_cycle_ctx *ctx, double max_period)
{
    ctx->u.pw.max_period = max_period;
}

static void pw_to_state(const ss_params *p, const double *x, double out[3])
{
    (void)p;
    memcpy(out, x, 3 * sizeof *x);
}

static void pw_from_state(const ss_params *p, const double in[3], double *x)
{
    (void)p;
    memcpy(x, in, 3 * sizeof *x);
}

/* Within 1e-4 of its scale, the grazing the monitors see (the order of
 * the continuation's end_at_grazing). */
static int below(double v, double tol) { return v > 0 && v < tol; }

static ss_stall pw_explain(const ss_cont_point *q)
{
    if (below(q->min_slip_theta_dot, 1e-4 * fmax(1.0, q->max_theta_dot)))
        return SS_STALL_SLIP_DIP;
    if (below(q->min_end_slope, 1e-4))
        return SS_STALL_SLIP_END;
    if (below(q->min_release_margin, 1e-4))
        return SS_STALL_RELEASE;
    if (below(q->min_stick_margin, 1e-4))
        return SS_STALL_STICK_MARGIN;
    if (below(q->min_end_margin, 1e-4))
        return SS_STALL_RULE_LIMIT;
    return SS_STALL_NONE;
}

const ss_cycle_model ss_cycle_piecewise_type = {
    .name = "piecewise",
    .n = 3,
    .max_returns = 64,
    .max_period = SS_MAX_PERIOD,
    .from_attractor = pw_from_attractor,
    .newton = pw_newton,
    .returns = pw_returns,
    .map_init = pw_map_init,
    .bound = pw_bound,
    .set_bound = pw_set_bound,
    .to_state = pw_to_state,
    .from_state = pw_from_state,
    .explain = pw_explain,
    .cont = NULL,
    .equilibrium_sweep = NULL,
    .hopf_start = NULL,
    .settled = "the motion reaches no further stick (steady rotation)",
    .no_cycle = NULL,
};
