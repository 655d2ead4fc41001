/* cycle_piecewise.c: the piecewise model's entry of the cycle-model table
 * (stickslip/cycle_model.h): its cycles by Newton on the exact return map
 * P^m (orbit.c), its returns, and its section map for the continuation in
 * one parameter, with the grazing monitors that explain a stall. */
#include <math.h>
#include <stdio.h>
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
    ss_orbit_watch w = {o->stop, o->on_progress, o->progress_ctx};
    int st = ss_orbit_from_attractor_watched(pw, x0, o->skip, o->m,
                                             bound_of(o), &w, &orb, err);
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

/* x0 is a stick onset's state (theta_dot = 0 at t = 0): its section
 * coordinates are its first three. */
static int pw_through(const ss_params *p, const ss_cycle_model_opts *o,
                      const double x0[4], ss_cycle *c, ss_error *err)
{
    return pw_newton(p, o, x0, c, err);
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
        if (o->stop && *o->stop) { /* between returns */
            st = ss_error_set(err, SS_EINTERRUPT, "interrupted after %ld "
                              "returns, at t = %.17g", n, t);
            break;
        }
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
    info->monitor[SS_STALL_SLIP_DIP] = r->min_slip_theta_dot;
    info->monitor[SS_STALL_STICK_MARGIN] = r->min_stick_margin;
    info->monitor[SS_STALL_RULE_LIMIT] = r->min_end_margin;
    info->monitor[SS_STALL_RELEASE] = r->min_release_margin;
    info->monitor[SS_STALL_SLIP_END] = r->min_end_slope;
}

/* ---- reading the monitors (ss_grazing_watch) ---------------------------- */

/* Within tol of 0, from above (0 and INFINITY: none). */
static int below(double v, double tol) { return v > 0 && v < tol; }

/* The first grazing within 1e-4 of its scale: theta_dot dips to 0 inside
 * a slip phase (of theta_dot's scale), a slip's end turns tangent to
 * theta_dot = 0 (J_B |theta''| / (W S_f)), a release does (the maximum of
 * |u| comes down to W S_f at it), |u| rises to W S_f inside a stick, or a
 * slip ends at the rule's limit. */
static ss_stall watch_stall(const ss_cont_point *q)
{
    const double *v = q->monitor;
    if (below(v[SS_STALL_SLIP_DIP], 1e-4 * fmax(1.0, q->max_theta_dot)))
        return SS_STALL_SLIP_DIP;
    if (below(v[SS_STALL_SLIP_END], 1e-4))
        return SS_STALL_SLIP_END;
    if (below(v[SS_STALL_RELEASE], 1e-4))
        return SS_STALL_RELEASE;
    if (below(v[SS_STALL_STICK_MARGIN], 1e-4))
        return SS_STALL_STICK_MARGIN;
    if (below(v[SS_STALL_RULE_LIMIT], 1e-4))
        return SS_STALL_RULE_LIMIT;
    return SS_STALL_NONE;
}

/* A step from a to b over a tangency that the exact monitors saw coming:
 * a release or a slip's end within 1e-2 of tangent at a, ten times
 * farther at b.  The cycle beyond is another one, near in the state (the
 * stick goes on to the next maximum of u: its duration 0.46 s longer, the
 * multipliers 1.6 against 8), which a step of the corrector reaches
 * without a long correction.  (A step that only moves away from a
 * tangency is shortened until it changes the margin less.) */
static int watch_crossed(const ss_cont_point *a, const ss_cont_point *b)
{
    const double *u = a->monitor, *v = b->monitor;
    return (below(u[SS_STALL_RELEASE], 1e-2)
            && !(v[SS_STALL_RELEASE] < 10 * u[SS_STALL_RELEASE]))
           || (below(u[SS_STALL_SLIP_END], 1e-2)
               && !(v[SS_STALL_SLIP_END] < 10 * u[SS_STALL_SLIP_END]));
}

/* A sequence change where theta_dot dips below 1e-6 on either side is a
 * grazing inside a slip phase. */
static int watch_seq_grazing(const ss_cont_point *a, const ss_cont_point *sp)
{
    return sp->monitor[SS_STALL_SLIP_DIP] < 1e-6
           || a->monitor[SS_STALL_SLIP_DIP] < 1e-6;
}

static void watch_describe(const ss_cont_point *q, ss_stall k, char *buf,
                           size_t n)
{
    const double *v = q->monitor;
    switch (k) {
    case SS_STALL_SLIP_DIP:
        snprintf(buf, n, "theta_dot dips to %.3g inside a slip phase, and "
                 "beyond, where it touches 0, that phase ends there and the "
                 "cycle jumps", v[k]);
        break;
    case SS_STALL_SLIP_END:
        snprintf(buf, n, "a slip phase ends with J_B |theta''| = %.3g W "
                 "S_f, its end tangent to theta_dot = 0, and beyond, where "
                 "theta_dot stays off 0, the slip goes on and the cycle "
                 "jumps", v[k]);
        break;
    case SS_STALL_RELEASE:
        snprintf(buf, n, "a stick's release is tangent, the maximum of |u| "
                 "%.3g W S_f above W S_f there, and beyond, where it stays "
                 "below, the stick goes on to a later release and the cycle "
                 "jumps", v[k]);
        break;
    case SS_STALL_STICK_MARGIN:
        snprintf(buf, n, "1 - |u| / (W S_f) falls to %.3g inside a stick "
                 "phase, and beyond, where it reaches W S_f (a release), "
                 "that phase ends there and the cycle jumps", v[k]);
        break;
    default:
        snprintf(buf, n, "a slip phase ends with |u| within %.3g of the "
                 "rule's limit, where the rule switches between stick and "
                 "reversal, and the cycle's sequence of phases changes "
                 "there", v[SS_STALL_RULE_LIMIT]);
    }
}

const ss_cont_watch ss_grazing_watch = {watch_stall, watch_crossed,
                                        watch_seq_grazing, watch_describe};

/* ---- kappa_i's finite frame (continuation.h) ----------------------- */

int ss_pw_cycle_section_state(const ss_params *base, double c, double mu,
                              const double y[3], ss_params *p, double x[3],
                              ss_error *err)
{
    int st = ss_cycle_params_at(base, ss_param_index("kappa_i"), mu, p, err);
    if (st != SS_OK)
        return st;
    if (mu == c) { /* the frame is the section state itself */
        memcpy(x, y, 3 * sizeof *y);
        return SS_OK;
    }
    if (mu > 0) {
        x[0] = c / mu * y[0];
        x[1] = y[1];
        x[2] = y[2] - y[0] + x[0];
        return SS_OK;
    }
    if (!(p->kappa_p > 0))
        return ss_error_set(err, SS_EDOMAIN, "kappa_i = 0 with kappa_p = 0: "
                            "no drive holds the integral torque");
    p->Omega_0 -= c * y[0] / p->kappa_p;
    if (!(p->Omega_0 > 0) || ss_params_check(p, NULL) != SS_OK)
        return ss_error_set(err, SS_EDOMAIN, "kappa_i = 0: the integral "
                            "torque %.17g N m held over kappa_p is a top "
                            "speed Omega_0' = %.17g rad/s", -c * y[0],
                            p->Omega_0);
    x[0] = 0;
    x[1] = y[1];
    x[2] = y[2] - y[0];
    return SS_OK;
}

/* The context's solver at p: allocated once, then moved to each
 * evaluation's parameters, whose change (every evaluation of a
 * continuation step) rebuilds the bases but not the allocation. */
static ss_piecewise *solver_at(ss_pw_cycle_ctx *c, const ss_params *p,
                               ss_error *err)
{
    if (!c->solver)
        return c->solver = ss_piecewise_alloc(p, c->rule, err);
    return ss_piecewise_set_params(c->solver, p, err) == SS_OK ? c->solver
                                                               : NULL;
}

void ss_pw_cycle_ctx_release(ss_pw_cycle_ctx *ctx)
{
    ss_piecewise_free(ctx->solver);
    ctx->solver = NULL;
}

/* The residual R = P(x) - x of the section state x in the frame's F
 * (continuation.h) at mu: at mu = 0, R1 and R3 measured against Omega_0
 * t, not the model's Omega_0' t (both grow by (Omega_0' - Omega_0) T
 * more). */
static void frame_residual(double c, double mu, double dOmega, double T,
                           const double x[3], const double Px[3], double F[3])
{
    double R[3] = {Px[0] - x[0] + dOmega * T, Px[1] - x[1],
                   Px[2] - x[2] + dOmega * T};
    F[0] = R[0];
    F[1] = R[1];
    F[2] = mu == c ? R[2] : R[2] - (1 - mu / c) * R[0];
}

/* One evaluation in the frame: F at y (and the section map's own orbit
 * and Jacobian at x, when DPx is given). */
static int frame_eval(ss_pw_cycle_ctx *c, double mu, const double y[3],
                      double F[3], ss_orbit *o, double DPx[9],
                      double Pxout[3], double xout[3], ss_error *err)
{
    ss_params p;
    double x[3], Px[3];
    int st = ss_pw_cycle_section_state(&c->base, c->ki_ref, mu, y, &p, x,
                                       err);
    if (st != SS_OK)
        return st;
    ss_piecewise *pw = solver_at(c, &p, err);
    if (!pw)
        return err ? err->status : SS_EINVAL;
    st = ss_return_map_m(pw, x, c->m, c->max_period, o, Px, DPx, err);
    if (st != SS_OK)
        return st;
    frame_residual(c->ki_ref, mu, p.Omega_0 - c->base.Omega_0, o->period, x,
                   Px, F);
    if (Pxout)
        memcpy(Pxout, Px, sizeof Px);
    if (xout)
        memcpy(xout, x, sizeof x);
    return SS_OK;
}

/* DF in the frame: M (DPx - I) N for mu > 0 (N = dx/dy, M the residual's
 * rows), central differences at mu = 0, where Omega_0' moves with y1 and
 * the period enters R1. */
static int frame_jacobian(ss_pw_cycle_ctx *c, double mu, const double y[3],
                          const double DPx[9], double DF[9], ss_error *err)
{
    if (mu > 0) {
        double r = c->ki_ref / mu, A[9], N[9] = {r, 0, 0, 0, 1, 0, r - 1, 0,
                                                1};
        double w = 1 - mu / c->ki_ref;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double a = 0;
                for (int k = 0; k < 3; k++)
                    a += (DPx[3 * i + k] - (i == k)) * N[3 * k + j];
                A[3 * i + j] = a;
            }
        for (int j = 0; j < 3; j++) {
            DF[j] = A[j];
            DF[3 + j] = A[3 + j];
            DF[6 + j] = A[6 + j] - w * A[j];
        }
        return SS_OK;
    }
    for (int j = 0; j < 3; j++) {
        double yp[3], ym[3], Fp[3], Fm[3], h = 1e-6 * (1 + fabs(y[j]));
        ss_orbit o;
        memcpy(yp, y, sizeof yp);
        memcpy(ym, y, sizeof ym);
        yp[j] += h;
        ym[j] -= h;
        int st = frame_eval(c, mu, yp, Fp, &o, NULL, NULL, NULL, err);
        if (st == SS_OK)
            st = frame_eval(c, mu, ym, Fm, &o, NULL, NULL, NULL, err);
        if (st != SS_OK)
            return st;
        for (int i = 0; i < 3; i++)
            DF[3 * i + j] = (Fp[i] - Fm[i]) / (2 * h);
    }
    return SS_OK;
}

static int pw_eval_frame(ss_pw_cycle_ctx *c, double mu, const double *y,
                         double *Py, double *DP, ss_cont_point *info,
                         ss_error *err)
{
    ss_orbit o;
    double F[3], DPx[9], DF[9], x[3], Px[3];
    int want = DP || info;
    int st = frame_eval(c, mu, y, F, &o, want ? DPx : NULL, Px, x, err);
    if (st == SS_OK && 10 * o.period > c->max_period)
        c->max_period = 10 * o.period;
    if (st == SS_OK && DP && mu == c->ki_ref)
        memcpy(DF, DPx, sizeof DF); /* (the identity frame: DP itself) */
    else if (st == SS_OK && DP
             && (st = frame_jacobian(c, mu, y, DPx, DF, err)) == SS_OK)
        for (int i = 0; i < 3; i++)
            DF[4 * i] += 1;
    if (st == SS_OK) {
        for (int i = 0; i < 3; i++)
            Py[i] = mu == c->ki_ref ? Px[i] : y[i] + F[i];
        if (DP)
            memcpy(DP, DF, sizeof DF);
    }
    if (st == SS_OK && info) {
        ss_cycle cy;
        cycle_of(&o, y, &cy);
        if ((st = ss_orbit_multipliers(DPx, &o, err)) == SS_OK) {
            if (mu == 0) /* the held torque's 1 (the string's drift) */
                ss_orbit_mark_drift(&o);
            with_multipliers(&o, &cy);
        }
        ss_cycle_to_point(&cy, mu, info);
        monitors_of(&o.last, info);
    }
    if (st == SS_NEVER || st == SS_HORIZON)
        st = ss_error_set(err, SS_NEVER, "no stick onset follows at "
                          "kappa_i = %.17g", mu);
    return st;
}

static int pw_eval(void *vctx, double mu, const double *x, double *Px,
                   double *DP, ss_cont_point *info, ss_error *err)
{
    ss_pw_cycle_ctx *c = vctx;
    if (c->ki_ref > 0)
        return pw_eval_frame(c, mu, x, Px, DP, info, err);
    ss_params p;
    int st = ss_cycle_params_at(&c->base, c->index, mu, &p, err);
    if (st != SS_OK)
        return st;
    ss_piecewise *pw = solver_at(c, &p, err);
    if (!pw)
        return err ? err->status : SS_EINVAL;
    ss_orbit o;
    st = ss_return_map_m(pw, x, c->m, c->max_period, &o, Px, DP, err);
    /* The bound follows the branch: ten periods of every cycle met, so
     * that a branch whose period grows (W from 1e5 to 2.6e6, the stick
     * twenty times longer) does not end at the first bound as if at an
     * existence boundary ("no stick onset follows"). */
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
    double xc[3];
    int st = c->ki_ref > 0
                 ? ss_pw_cycle_section_state(&c->base, c->ki_ref, mu, x, &p,
                                             xc, err)
                 : ss_params_set(&p, ss_param_name(c->index), mu, err);
    if (st != SS_OK)
        return st;
    ss_piecewise *pw = solver_at(c, &p, err);
    if (!pw)
        return err ? err->status : SS_EINVAL;
    if (!(c->ki_ref > 0))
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
    return st;
}

int ss_pw_cycle_map_is_frame(const ss_cycle_map *map)
{
    return map && map->eval == pw_eval
           && ((const ss_pw_cycle_ctx *)map->ctx)->ki_ref > 0;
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
    /* kappa_i: the frame that stays finite as kappa_i -> 0 (not from
     * kappa_i = 0 itself, whose attractor holds no integral torque) */
    ctx->ki_ref = strcmp(name, "kappa_i") == 0 && p->kappa_i > 0
                      ? p->kappa_i : 0;
    ctx->solver = NULL;
    map->n = 3;
    map->eval = pw_eval;
    map->ctx = ctx;
    map->monitor = pw_monitor;
    map->watch = &ss_grazing_watch;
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

static void pw_release(ss_cycle_ctx *ctx)
{
    ss_pw_cycle_ctx_release(&ctx->u.pw);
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

const ss_cycle_model ss_cycle_piecewise_type = {
    .name = "piecewise",
    .n = 3,
    .max_returns = 64,
    .exact = 1,
    .max_period = SS_MAX_PERIOD,
    .from_attractor = pw_from_attractor,
    .through = pw_through,
    .newton = pw_newton,
    .returns = pw_returns,
    .map_init = pw_map_init,
    .release = pw_release,
    .bound = pw_bound,
    .set_bound = pw_set_bound,
    .to_state = pw_to_state,
    .from_state = pw_from_state,
    .explain = watch_stall,
    .cont = NULL,
    .equilibrium_sweep = NULL,
    .hopf_start = NULL,
    .settled = "the motion reaches no further stick (steady rotation)",
    .no_cycle = NULL,
};
