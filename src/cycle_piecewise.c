/* cycle_piecewise.c: the piecewise model's section map for the
 * continuation (stickslip/continuation.h): P^m of the exact return map
 * (orbit.c) in one parameter, with its grazing monitors. */
#include <math.h>
#include <string.h>
#include "stickslip/continuation.h"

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
        memset(info, 0, sizeof *info);
        memcpy(info->x, x, 3 * sizeof *x);
        info->param = mu;
        info->period = o.period;
        info->stick_duration = o.stick_duration;
        info->max_theta_dot = o.max_theta_dot;
        monitors_of(&o.last, info);
        info->nmult = 3;
        if (DP && (st = ss_orbit_multipliers(DP, &o, err)) == SS_OK) {
            info->max_abs_multiplier = 0;
            for (int i = 0; i < 3; i++) {
                info->mult_re[i] = o.mult_re[i];
                info->mult_im[i] = o.mult_im[i];
                info->trivial[i] = o.trivial[i];
                if (!o.trivial[i])
                    info->max_abs_multiplier =
                        fmax(info->max_abs_multiplier,
                             hypot(o.mult_re[i], o.mult_im[i]));
            }
            info->stable = o.stable;
        }
        ss_return seqr = o.last;
        seqr.nphases = o.nphases;
        memcpy(seqr.seq, o.seq, sizeof seqr.seq);
        ss_sequence_text(&seqr, info->sequence, sizeof info->sequence);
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
    ctx->max_period = 1e4;
    map->n = 3;
    map->eval = pw_eval;
    map->ctx = ctx;
    map->monitor = pw_monitor;
    map->exact = 1;
    return SS_OK;
}
