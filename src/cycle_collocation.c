/* cycle_collocation.c: the collocation entry of the cycle-model table
 * (stickslip/cycle_model.h): the smooth model's cycles as a periodic
 * boundary-value problem (bvp.h, smooth_bvp.h), found from the attractor
 * (one period integrated, then Newton on the mesh) or born at a Hopf point,
 * and continued by the collocation's own pseudo-arclength driver
 * (ss_bvp_continue), which follows branches through their unstable
 * stretches, where the section map's multipliers (up to 1e6) make single
 * shooting stall.  The section, its returns and Newton from a section
 * guess are the shooting entry's (cycle_smooth.c). */
#include <math.h>
#include <string.h>
#include "stickslip/stickslip.h"
#include "stickslip/smooth_bvp.h"
#include "cycle_impl.h"

/* the first cycle's integration from the attractor (tighter than the
 * section map's default would need: Newton on the mesh polishes it) */
#define FIRST_CYCLE_TOL 1e-10

static void bvp_opts(const ss_cycle_model_opts *o, ss_bvp_opts *b)
{
    ss_bvp_opts_default(b);
    if (o->ntst > 0)
        b->ntst = o->ntst;
    if (o->ncol > 0)
        b->ncol = o->ncol;
    if (o->bvp_tol > 0)
        b->tol = o->bvp_tol;
    if (o->mesh_tol != 0)
        b->mesh_tol = o->mesh_tol;
}

static int first_cycle(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                       const ss_cycle_model_opts *o, const double x0[4],
                       ss_bvp_orbit *b, ss_error *err)
{
    return ss_smooth_bvp_from_attractor(
        sys, bo, o->rtol > 0 ? o->rtol : FIRST_CYCLE_TOL,
        o->atol > 0 ? o->atol : FIRST_CYCLE_TOL, x0, o->t_skip, b, err);
}

/* The table's cycle record from a collocation orbit: the description at
 * the section (smooth_bvp.c) and the multipliers of the collocation
 * system's monodromy less the flow's trivial 1. */
static int cycle_of(const ss_bvp_system *sys, const ss_bvp_orbit *b,
                    ss_cycle *c, ss_error *err)
{
    ss_cont_point pt;
    memset(&pt, 0, sizeof pt);
    int st = ss_smooth_bvp_describe(sys->ctx, b, &pt, err);
    double re[SS_BVP_NMAX], im[SS_BVP_NMAX];
    int tr = -1;
    if (st == SS_OK)
        st = ss_bvp_multipliers(sys, b, re, im, &tr, err);
    if (st != SS_OK)
        return st;
    pt.period = b->T;
    pt.stable = 1;
    pt.nmult = 0;
    pt.max_abs_multiplier = 0;
    for (int i = 0; i < sys->n && pt.nmult < 3; i++) {
        if (i == tr)
            continue;
        double a = hypot(re[i], im[i]);
        pt.mult_re[pt.nmult] = re[i];
        pt.mult_im[pt.nmult] = im[i];
        pt.trivial[pt.nmult] = 0;
        pt.nmult++;
        if (a > pt.max_abs_multiplier)
            pt.max_abs_multiplier = a;
        if (!(a < 1))
            pt.stable = 0;
    }
    ss_cycle_from_point(&pt, 3, 1, c);
    return SS_OK; /* (residual 0: Newton on the mesh converged to tol) */
}

int ss__colloc_from_attractor(const ss_params *p, const ss_cycle_model_opts *o,
                              const double x0[4], ss_cycle *c, ss_error *err)
{
    ss_bvp_system sys;
    ss_smooth_bvp_ctx ctx;
    ss_bvp_opts bo;
    bvp_opts(o, &bo);
    int st = ss_smooth_bvp_init(&sys, NULL, &ctx, p, "beta_v",
                                o->eps_stick > 0 ? o->eps_stick : -1, err);
    ss_bvp_orbit b;
    memset(&b, 0, sizeof b);
    if (st == SS_OK)
        st = first_cycle(&sys, &bo, o, x0, &b, err);
    if (st == SS_OK)
        st = cycle_of(&sys, &b, c, err);
    ss_bvp_orbit_free(&b);
    return st;
}

int ss__colloc_continue(const ss_params *p, const ss_cycle_model_opts *o,
                        const char *name, const double x0[4], int hopf,
                        const ss_cont_opts *co, ss_cont_result *res,
                        ss_error *err)
{
    memset(res, 0, sizeof *res);
    ss_params q = *p;
    int st = ss_params_set(&q, name, co->from, err);
    ss_bvp_system sys;
    ss_bvp_hooks hk;
    ss_smooth_bvp_ctx ctx;
    ss_bvp_opts bo;
    bvp_opts(o, &bo);
    if (st == SS_OK)
        st = ss_smooth_bvp_init(&sys, &hk, &ctx, &q, name,
                                o->eps_stick > 0 ? o->eps_stick : -1, err);
    ss_bvp_orbit b, tan;
    memset(&b, 0, sizeof b);
    memset(&tan, 0, sizeof tan);
    if (st == SS_OK && hopf) {
        ss_smooth_hopf h;
        int nh = 0;
        st = ss_smooth_equilibrium_sweep(&q, name, co->from, co->to, 201,
                                         NULL, NULL, &h, 1, &nh, err);
        if (st == SS_OK && nh == 0)
            st = ss_error_set(err, SS_NEVER, "no Hopf point of the steady "
                              "rotation in %s on [%g, %g]", name, co->from,
                              co->to);
        if (st == SS_OK)
            st = ss_smooth_bvp_hopf_start(&sys, &bo, &h, &b, &tan, err);
    } else if (st == SS_OK)
        st = first_cycle(&sys, &bo, o, x0, &b, err);
    if (st == SS_OK)
        st = ss_bvp_continue(&sys, &bo, &hk, &b, hopf ? &tan : NULL, co, res,
                             err);
    else
        res->stop_reason = st;
    ss_bvp_orbit_free(&b);
    ss_bvp_orbit_free(&tan);
    return st;
}
