/* cycle_smooth.c: the smooth model's entry of the cycle-model table
 * (stickslip/cycle_model.h), over its section map by the variational
 * equations (smooth_cycles.c) and its equilibrium branch (smooth_hopf.c). */
#include <math.h>
#include <string.h>
#include "stickslip/stickslip.h"
#include "cycle_impl.h"

static void cycle_opts(const ss_cycle_model_opts *o, ss_smooth_cycle_opts *so)
{
    ss_smooth_cycle_opts_default(so);
    if (o->rtol > 0)
        so->rtol = o->rtol;
    if (o->atol > 0)
        so->atol = o->atol;
    if (o->eps_stick > 0)
        so->eps_stick = o->eps_stick;
    if (o->max_period > 0)
        so->max_period = o->max_period;
    so->stop = o->stop;
    so->on_progress = o->on_progress;
    so->progress_ctx = o->progress_ctx;
}

void ss__smooth_cycle_of(const ss_smooth_orbit *s, ss_cycle *c)
{
    memset(c, 0, sizeof *c);
    c->n = 3;
    memcpy(c->x, s->x, sizeof s->x);
    c->m = 1;
    c->period = s->period;
    c->stick_duration = s->stick_duration;
    c->max_theta_dot = s->max_theta_dot;
    c->nphases = s->ret.nphases;
    memcpy(c->seq, s->ret.seq, sizeof s->ret.seq);
    c->nmult = 3;
    memcpy(c->mult_re, s->mult_re, sizeof s->mult_re);
    memcpy(c->mult_im, s->mult_im, sizeof s->mult_im);
    c->max_abs_multiplier = s->max_abs_multiplier;
    c->stable = s->stable;
    c->iterations = s->iterations;
    c->residual = s->residual;
}

static int sm_from_attractor(const ss_params *p, const ss_cycle_model_opts *o,
                             const double x0[4], ss_cycle *c, ss_error *err)
{
    ss_smooth_cycle_opts so;
    cycle_opts(o, &so);
    ss_smooth_orbit s;
    int st = ss_smooth_orbit_from_attractor(p, &so, x0, o->t_skip, &s, err);
    /* a fixed point of the section map whose theta_dot never rises above
     * Omega_0 is the steady rotation's damped spiral, not a cycle */
    if (st == SS_OK && !(s.max_theta_dot - p->Omega_0
                         > 1e-6 * (1 + p->Omega_0)))
        st = ss_error_set(err, SS_NEVER, "the fixed point found is the "
                          "steady rotation (theta_dot at most %.3g above "
                          "Omega_0): no limit cycle",
                          s.max_theta_dot - p->Omega_0);
    if (st == SS_OK)
        ss__smooth_cycle_of(&s, c);
    return st;
}

static int sm_newton(const ss_params *p, const ss_cycle_model_opts *o,
                     const double *guess, ss_cycle *c, ss_error *err)
{
    ss_smooth_cycle_opts so;
    cycle_opts(o, &so);
    ss_smooth_orbit s;
    int st = ss_smooth_orbit_newton(p, &so, guess, &s, err);
    if (st == SS_OK)
        ss__smooth_cycle_of(&s, c);
    return st;
}

/* Onto the section from x0 (its next upward crossing), then Newton. */
static int sm_through(const ss_params *p, const ss_cycle_model_opts *o,
                      const double x0[4], ss_cycle *c, ss_error *err)
{
    ss_smooth_cycle_opts so;
    cycle_opts(o, &so);
    double y0[4] = {x0[0], x0[1] - p->Omega_0, x0[2], x0[3] - p->Omega_0};
    double xs[3];
    int st = ss_smooth_flow_to_section(p, &so, y0, 0, xs, NULL, err);
    return st == SS_OK ? sm_newton(p, o, xs, c, err) : st;
}

/* The first upward crossing of the section from x0, then the returns;
 * the section state as the piecewise table has it (alpha_dot absolute). */
static int sm_returns(const ss_params *p, const ss_cycle_model_opts *o,
                      const double x0[4], long nret, ss_section_fn fn,
                      void *ctx, long *count, ss_error *err)
{
    ss_smooth_cycle_opts so;
    cycle_opts(o, &so);
    double y[4], xs[3], t = 0;
    ss_smooth_to_rotating(p, 0, x0, y);
    int st = ss_smooth_flow_to_section(p, &so, y, 0, xs, &t, err);
    long n = 0;
    while (st == SS_OK && n < nret) {
        ss_smooth_return r;
        double Px[3];
        st = ss_smooth_return_map(p, &so, xs, Px, NULL, &r, err);
        if (st != SS_OK)
            break;
        double row[3] = {xs[0], xs[1] + p->Omega_0, xs[2]};
        if (fn(n, t, r.stick_duration, row, ctx))
            break;
        t += r.period;
        memcpy(xs, Px, sizeof xs);
        n++;
    }
    *count = n;
    return st;
}

static int sm_map_init(ss_cycle_ctx *ctx, const ss_params *p,
                       const char *name, const ss_cycle_model_opts *o,
                       ss_error *err)
{
    ss_smooth_cycle_opts so;
    cycle_opts(o, &so);
    so.stop = NULL; /* the continuation's own flag stops it */
    so.on_progress = NULL;
    ctx->model = ss_cycle_smooth;
    int st = ss_smooth_cycle_map_init(&ctx->map, &ctx->u.sm, p, name, &so,
                                      err);
    ctx->map.ctx = &ctx->u.sm;
    return st;
}

/* The same map for the collocation entry (a branch continued from one of
 * its labels by the map stays the collocation model's). */
static int colloc_map_init(ss_cycle_ctx *ctx, const ss_params *p,
                           const char *name, const ss_cycle_model_opts *o,
                           ss_error *err)
{
    int st = sm_map_init(ctx, p, name, o, err);
    ctx->model = ss_cycle_collocation;
    return st;
}

static double sm_bound(const ss_cycle_ctx *ctx)
{
    return ctx->u.sm.opts.max_period;
}

static void sm_set_bound(ss_cycle_ctx *ctx, double max_period)
{
    ctx->u.sm.opts.max_period = max_period;
}

static void sm_to_state(const ss_params *p, const double *x, double out[3])
{
    out[0] = x[0];
    out[1] = x[1] + p->Omega_0;
    out[2] = x[2];
}

static void sm_from_state(const ss_params *p, const double in[3], double *x)
{
    x[0] = in[0];
    x[1] = in[1] - p->Omega_0;
    x[2] = in[2];
}

/* Single shooting stalls where the section map grows too nonlinear for
 * Newton: multipliers in the hundreds and above (the beta_v branch's
 * unstable stretch, 200 to 7e3). */
static ss_stall sm_explain(const ss_cont_point *q)
{
    return q->max_abs_multiplier > 100 ? SS_STALL_SHOOTING : SS_STALL_NONE;
}

/* The cycle born at the first Hopf point of the steady rotation's branch
 * on [from, to] (201 points). */
static int sm_hopf_start(const ss_params *p, const ss_cycle_model_opts *o,
                         const char *name, double from, double to,
                         ss_smooth_hopf *h, double *mu, ss_cycle *c,
                         ss_error *err)
{
    int nh = 0;
    int st = ss_smooth_equilibrium_sweep(p, name, from, to, 201, NULL, NULL,
                                         h, 1, &nh, err);
    if (st != SS_OK)
        return st;
    if (nh == 0)
        return ss_error_set(err, SS_NEVER, "no Hopf point of the steady "
                            "rotation in %s on [%g, %g]", name, from, to);
    ss_smooth_cycle_opts so;
    cycle_opts(o, &so);
    ss_smooth_orbit s;
    st = ss_smooth_hopf_cycle(p, ss_param_index(name), &so, h, 0, mu, &s,
                              err);
    if (st == SS_OK)
        ss__smooth_cycle_of(&s, c);
    return st;
}

/* What the two smooth entries share: the section, its returns, Newton
 * from a section guess, the equilibrium branch and the messages. */
#define SMOOTH_SECTION_MEMBERS                                             \
    .n = 3, .max_returns = 1, .exact = 0,                                  \
    .max_period = SS_SMOOTH_MAX_PERIOD,                                    \
    .through = sm_through, .newton = sm_newton, .returns = sm_returns,     \
    .bound = sm_bound, .set_bound = sm_set_bound,                          \
    .to_state = sm_to_state, .from_state = sm_from_state,                  \
    .explain = sm_explain,                                                 \
    .equilibrium_sweep = ss_smooth_equilibrium_sweep,                      \
    .hopf_start = sm_hopf_start,                                           \
    .settled = "theta_dot no longer crosses Omega_0 (steady rotation)",    \
    .no_cycle = "the motion settles into steady rotation: no limit cycle " \
                "is reached"

/* Single shooting on the section map. */
const ss_cycle_model ss_cycle_smooth_type = {
    .name = "smooth",
    SMOOTH_SECTION_MEMBERS,
    .from_attractor = sm_from_attractor,
    .map_init = sm_map_init,
    .cont = NULL,
};

/* The cycles found and continued by collocation (cycle_collocation.c). */
const ss_cycle_model ss_cycle_collocation_type = {
    .name = "collocation",
    SMOOTH_SECTION_MEMBERS,
    .from_attractor = ss__colloc_from_attractor,
    .map_init = colloc_map_init,
    .cont = ss__colloc_continue,
    .resume = ss__colloc_resume,
};
