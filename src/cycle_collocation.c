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
#include <stdio.h>
#include <stdlib.h>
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

/* stop: the flag the start hears (o's, or a continuation's own) */
static int first_cycle(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                       const ss_cycle_model_opts *o,
                       volatile sig_atomic_t *stop, const double x0[4],
                       ss_bvp_orbit *b, ss_error *err)
{
    ss_smooth_bvp_watch w = {stop, o->on_progress, o->progress_ctx};
    return ss_smooth_bvp_from_attractor_watched(
        sys, bo, o->rtol > 0 ? o->rtol : FIRST_CYCLE_TOL,
        o->atol > 0 ? o->atol : FIRST_CYCLE_TOL, x0, o->t_skip, &w, b, err);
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
        st = first_cycle(&sys, &bo, o, o->stop, x0, &b, err);
    if (st == SS_OK)
        st = cycle_of(&sys, &b, c, err);
    ss_bvp_orbit_free(&b);
    return st;
}

/* kappa_i toward 0 (issue 23.5): the branch in kappa_i's frame
 * (smooth_bvp.h) is followed down to KI_LAND kappa_i,A, where it is within
 * O(kappa_i) of its limit (the collocation system at kappa_i = 0 is
 * singular: it holds every torque), and the point at kappa_i = 0 is then
 * solved as the limit problem, ss_smooth_bvp_ki_zero, and appended. */
#define KI_LAND 1e-5

static int ki_zero_point(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                         const ss_bvp_orbit *last, const ss_cont_opts *co,
                         ss_cont_result *res, ss_error *err)
{
    ss_bvp_orbit o0;
    memset(&o0, 0, sizeof o0);
    double mre[3], mim[3];
    int st = ss_smooth_bvp_ki_zero(sys, bo, last, &o0, mre, mim, err);
    ss_cont_point pt;
    memset(&pt, 0, sizeof pt);
    if (st == SS_OK)
        st = ss_smooth_bvp_describe(sys->ctx, &o0, &pt, err);
    double T = o0.T;
    ss_bvp_orbit_free(&o0);
    if (st != SS_OK)
        return st;
    pt.param = 0;
    pt.period = T;
    pt.nmult = 3;
    pt.stable = 1;
    for (int i = 0; i < 3; i++) {
        pt.mult_re[i] = mre[i];
        pt.mult_im[i] = mim[i];
        pt.trivial[i] = i == 0 ? 2 : 0;  /* the held torque's: drift */
        double a = hypot(mre[i], mim[i]);
        if (i > 0 && a > pt.max_abs_multiplier)
            pt.max_abs_multiplier = a;
        if (i > 0 && !(a < 1))
            pt.stable = 0;
    }
    if (res->npoints == res->cap) {
        size_t cap = res->cap ? 2 * res->cap : 16;
        ss_cont_point *q = realloc(res->points, cap * sizeof *q);
        if (!q)
            return ss_error_set(err, SS_ENOMEM, "out of memory");
        res->points = q;
        res->cap = cap;
    }
    res->points[res->npoints++] = pt;
    if (co->on_point && co->on_point(&pt, co->cb_ctx) != 0)
        res->stop_reason = SS_EINTERRUPT;
    return SS_OK;
}

/* The branch from b (tan: from a Hopf point; rs: a restart; neither: a
 * new branch), and in kappa_i's frame toward 0 its limit appended: the
 * branch to KI_LAND kappa_i,A, then the point at kappa_i = 0. */
static int run_branch(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                      ss_bvp_hooks *hk, const ss_bvp_orbit *b,
                      const ss_bvp_orbit *tan, const ss_bvp_restart *rs,
                      const ss_cont_opts *co, ss_cont_result *res,
                      ss_error *err)
{
    const ss_smooth_bvp_ctx *ctx = sys->ctx;
    ss_cont_opts co2 = *co;
    ss_bvp_orbit last;
    memset(&last, 0, sizeof last);
    int ki0 = !tan && ctx->ki_ref > 0 && co->to <= 0
              && co->from > KI_LAND * ctx->ki_ref;
    if (ki0) {
        co2.to = KI_LAND * ctx->ki_ref;
        hk->last = &last;
    }
    int st = rs ? ss_bvp_continue_restart(sys, bo, hk, b, rs, &co2, res, err)
                : ss_bvp_continue(sys, bo, hk, b, tan, &co2, res, err);
    hk->last = NULL;
    if (ki0 && st == SS_OK && res->stop_reason == SS_OK && last.n == 4
        && last.mu == co2.to) {
        int s0 = ki_zero_point(sys, bo, &last, co, res, err);
        if (s0 != SS_OK)
            res->stop_reason = st = s0;
    }
    if (ctx->ki_ref > 0 && res->stop_reason < 0 && res->npoints > 0
        && res->points[res->npoints - 1].param < 10 * KI_LAND * ctx->ki_ref
        && err) {
        /* a positive end below the landing: say why it stops short */
        size_t len = strlen(err->message);
        snprintf(err->message + len, sizeof err->message - len,
                 "; toward kappa_i = 0 the collocation system turns "
                 "singular (every held torque has its cycle there): "
                 "--to 0 gives the limit");
    }
    ss_bvp_orbit_free(&last);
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
    } else if (st == SS_OK) /* the start is the branch's: its flag */
        st = first_cycle(&sys, &bo, o, co->stop ? co->stop : o->stop, x0, &b,
                         err);
    if (st == SS_OK)
        st = run_branch(&sys, &bo, &hk, &b, hopf ? &tan : NULL, NULL, co,
                        res, err);
    else
        res->stop_reason = st;
    ss_bvp_orbit_free(&b);
    ss_bvp_orbit_free(&tan);
    return st;
}

/* The Hopf point of the steady rotation near mu (a branch's "hopf" label:
 * its parameter as the hook refined it), by a sweep of the equilibrium's
 * eigenvalues over mu +- 1e-3 |mu|. */
static int hopf_near(const ss_params *q, const char *name, double mu,
                     ss_smooth_hopf *h, ss_error *err)
{
    double d = 1e-3 * fmax(fabs(mu), 1e-3);
    int nh = 0;
    int st = ss_smooth_equilibrium_sweep(q, name, fmax(mu - d, 0), mu + d,
                                         201, NULL, NULL, h, 1, &nh, err);
    if (st == SS_OK && nh == 0)
        st = ss_error_set(err, SS_NEVER, "no Hopf point of the steady "
                          "rotation near %s = %.17g", name, mu);
    return st;
}

/* How far the orbit o's description is from a table's row (section
 * state x, period T): the largest relative difference. */
static double row_distance(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                           const double *x, double T)
{
    ss_cont_point pt;
    memset(&pt, 0, sizeof pt);
    ss_error e2 = {0, ""};
    if (ss_smooth_bvp_describe(sys->ctx, o, &pt, &e2) != SS_OK)
        return HUGE_VAL;
    double d = T > 0 ? fabs(o->T - T) / T : 0;
    for (int i = 0; i < 3; i++)
        d = fmax(d, fabs(pt.x[i] - x[i]) / fmax(1.0, fabs(x[i])));
    return d;
}

/* A row's cycle recomputed is taken for the table's within this (the
 * mesh it is solved on differs from the driver's: up to 7e-8 measured on
 * the beta_v branch); a table of other -s values is off by far more (k =
 * 400 for 446: 0.34). */
#define ROW_MATCH 1e-4

/* Options for a few points over mu +- |mu| / 2 (+- 1 at mu = 0): an
 * interval wide enough that mu is scaled as on a whole branch. */
static ss_cont_opts around(double mu, int max_points)
{
    ss_cont_opts o;
    memset(&o, 0, sizeof o);
    double d = mu != 0 ? 0.5 * fabs(mu) : 1;
    o.from = mu - d;
    o.to = mu + d;
    o.max_points = max_points;
    return o;
}

/* b's cycle at a fold of the branch in `along` (system sys1, hooks hk1),
 * solved on the hyperplane across that branch through the sample from the
 * fold's section state (the restart's own correction, one point: the
 * restart emits it and stops), into *out (allocated). */
static int fold_cycle(const ss_bvp_system *sys1, const ss_bvp_opts *bo,
                      ss_bvp_hooks *hk1, const ss_cycle_restart *r,
                      ss_bvp_orbit *out, ss_bvp_orbit *a, ss_error *err)
{
    ss_bvp_orbit b;
    memset(&b, 0, sizeof b);
    int st = ss_smooth_bvp_through(sys1, bo, r->mub, r->xb, 0, &b, err);
    if (st == SS_OK)
        st = ss_smooth_bvp_through(sys1, bo, r->mua, r->xa, 1, a, err);
    if (st == SS_OK) {
        ss_bvp_restart rs = {a, 1, 1, 0, 0, 0, 1};
        /* (the interval scales mu in the norm: a tenth of it, as a
         * branch over mub +- mub / 2 has; the fold's neighbourhood, a
         * step's width, would weigh mu so that the hyperplane across the
         * branch were mu = mub, where Newton is singular) */
        ss_cont_opts o1 = around(r->mub, 1);
        ss_cont_result r1;
        hk1->last = out;
        st = ss_bvp_continue_restart(sys1, bo, hk1, &b, &rs, &o1, &r1, err);
        hk1->last = NULL;
        if (st == SS_HORIZON && r1.npoints == 1)
            st = SS_OK;
        else if (st == SS_OK || st == SS_HORIZON)
            st = ss_error_set(err, SS_EMAXITER, "the fold's cycle was not "
                              "solved");
        ss_cont_result_free(&r1);
    }
    ss_bvp_orbit_free(&b);
    return st;
}

/* Which side of b's parameter the branch from b lies on, where it leaves
 * b with the parameter at rest (from a Hopf point, tan; from a fold, rs):
 * two regular points of it over b's parameter +- half of it; +1 or -1
 * into *side. */
static int probe_side(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                      const ss_bvp_hooks *hk, const ss_bvp_orbit *b,
                      const ss_bvp_orbit *tan, const ss_bvp_restart *rs,
                      int *side, ss_error *err)
{
    ss_cont_opts o1 = around(b->mu, 2);
    ss_cont_result r1;
    int st = rs ? ss_bvp_continue_restart(sys, bo, hk, b, rs, &o1, &r1, err)
                : ss_bvp_continue(sys, bo, hk, b, tan, &o1, &r1, err);
    const ss_cont_point *q = r1.npoints ? &r1.points[r1.npoints - 1] : NULL;
    if (q && !q->label && q->param != b->mu)
        *side = q->param > b->mu ? 1 : -1, st = SS_OK;
    else if (st == SS_OK || st == SS_HORIZON)
        st = ss_error_set(err, SS_EMAXITER, "no step from %.17g", b->mu);
    ss_cont_result_free(&r1);
    return st;
}

/* SS_EINVAL, named, where the target lies on the side of b without the
 * branch (what: "fold", "Hopf point") */
static int check_side(const char *name, double mu, int side, double to,
                      const char *what, ss_error *err)
{
    if ((to - mu) * side > 0)
        return SS_OK;
    return ss_error_set(err, SS_EINVAL, "from the %s at %s = %.17g the "
                        "branch in %s lies %s it, where the target %.17g "
                        "is not", what, name, mu, name,
                        side > 0 ? "above" : "below", to);
}

/* The restart continued in another parameter than the branch's (r->along):
 * b's cycle (at a fold solved in r->along first; the mesh's values are
 * the rotating frame's in both systems, each made at b's parameters, so
 * that a frame's e is 1 there) or its Hopf point, then a new branch in
 * name from name's value in p toward co->to. */
static int resume_across(const ss_params *p, const ss_cycle_model_opts *o,
                         const char *name, const ss_cycle_restart *r,
                         const ss_cont_opts *co, ss_cont_result *res,
                         ss_error *err)
{
    int fold = r->kind && strcmp(r->kind, "fold") == 0;
    int hopf = r->kind && strcmp(r->kind, "hopf") == 0;
    double eps = o->eps_stick > 0 ? o->eps_stick : -1;
    if (strcmp(r->along, "kappa_i") == 0 && !(r->mub > 0))
        return res->stop_reason = ss_error_set(err, SS_EINVAL, "the "
                                               "branch's end at kappa_i = 0 "
                                               "(the limit with the "
                                               "integral torque held) is not "
                                               "restarted");
    ss_params q1 = *p, q2 = *p;
    int st = ss_params_set(&q1, r->along, r->mub, err);
    if (st == SS_OK)
        st = ss_params_set(&q2, r->along, r->mub, err);
    if (st == SS_OK)
        st = ss_params_set(&q2, name, co->from, err);
    ss_bvp_system sys1, sys2;
    ss_bvp_hooks hk1, hk2;
    ss_smooth_bvp_ctx c1, c2;
    ss_bvp_opts bo;
    bvp_opts(o, &bo);
    if (st == SS_OK)
        st = ss_smooth_bvp_init(&sys1, &hk1, &c1, &q1, r->along, eps, err);
    if (st == SS_OK)
        st = ss_smooth_bvp_init(&sys2, &hk2, &c2, &q2, name, eps, err);
    if (st == SS_OK && fold && !r->have_a)
        st = ss_error_set(err, SS_EINVAL, "a fold is restarted from the "
                          "point before it, not given");
    ss_bvp_orbit b, tan;
    memset(&b, 0, sizeof b);
    memset(&tan, 0, sizeof tan);
    ss_bvp_orbit a;
    memset(&a, 0, sizeof a);
    /* a fold of the branch is one in name too (the cycle's Jacobian is
     * singular there, whichever parameter is free): the branch in name
     * leaves it along the same null direction, the parameter at rest,
     * and goes on (as the branch went: oriented by the point before, a)
     * to one side only, as from a Hopf point; that side is found by a
     * probe of two points */
    ss_bvp_restart rs = {&a, 0, 1, 0, 0, 0, 1};
    int side = 0;
    if (st == SS_OK && hopf) {
        ss_smooth_hopf h;
        st = hopf_near(&q2, name, co->from, &h, err);
        if (st == SS_OK)
            st = ss_smooth_bvp_hopf_start(&sys2, &bo, &h, &b, &tan, err);
        if (st == SS_OK)
            st = probe_side(&sys2, &bo, &hk2, &b, &tan, NULL, &side, err);
        if (st == SS_OK)
            st = check_side(name, b.mu, side, co->to, "Hopf point", err);
    } else if (st == SS_OK && fold) {
        st = fold_cycle(&sys1, &bo, &hk1, r, &b, &a, err);
        if (st == SS_OK) {
            b.mu = a.mu = co->from;
            st = probe_side(&sys2, &bo, &hk2, &b, NULL, &rs, &side, err);
        }
        if (st == SS_OK)
            st = check_side(name, b.mu, side, co->to, "fold", err);
    } else if (st == SS_OK)
        st = ss_smooth_bvp_through(&sys2, &bo, co->from, r->xb, 1, &b, err);
    if (st == SS_OK) {
        ss_cont_opts co2 = *co;
        if (hopf)
            co2.from = b.mu;
        st = run_branch(&sys2, &bo, &hk2, &b, hopf ? &tan : NULL,
                        fold ? &rs : NULL, &co2, res, err);
    } else
        res->stop_reason = st;
    ss_bvp_orbit_free(&a);
    ss_bvp_orbit_free(&b);
    ss_bvp_orbit_free(&tan);
    return st;
}

int ss__colloc_resume(const ss_params *p, const ss_cycle_model_opts *o,
                      const char *name, const ss_cycle_restart *r,
                      const ss_cont_opts *co, ss_cont_result *res,
                      ss_error *err)
{
    memset(res, 0, sizeof *res);
    if (r->along && strcmp(r->along, name) != 0)
        return resume_across(p, o, name, r, co, res, err);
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
    if (st != SS_OK)
        return res->stop_reason = st;
    int hopf = r->kind && strcmp(r->kind, "hopf") == 0;
    int fold = r->kind && strcmp(r->kind, "fold") == 0;
    if (fold && !r->have_a)
        return res->stop_reason = ss_error_set(err, SS_EINVAL, "a fold is "
                                               "restarted from the point "
                                               "before it, not given");
    if (strcmp(ss_param_name(ctx.index), "kappa_i") == 0 && !(r->mub > 0))
        /* kappa_i = 0, the limit appended to the branch: its end (its
         * row holds the frame's state, not a section state there) */
        return res->stop_reason =
                   r->emit ? ss_error_set(err, SS_EINVAL, "the branch's "
                                          "end at kappa_i = 0 (the limit "
                                          "with the integral torque held) "
                                          "is not restarted")
                           : ss_error_set(err, SS_OK, "the branch ends at "
                                          "kappa_i = 0");
    ss_bvp_orbit b, a, tan;
    memset(&b, 0, sizeof b);
    memset(&a, 0, sizeof a);
    memset(&tan, 0, sizeof tan);
    if (hopf) {
        ss_smooth_hopf h;
        st = hopf_near(&q, name, r->mub, &h, err);
        if (st == SS_OK)
            st = ss_smooth_bvp_hopf_start(&sys, &bo, &h, &b, &tan, err);
        int side = 0;
        if (st == SS_OK)
            st = probe_side(&sys, &bo, &hk, &b, &tan, NULL, &side, err);
        if (st == SS_OK)
            st = check_side(name, b.mu, side, co->to, "Hopf point", err);
        if (st == SS_OK) {
            ss_cont_opts co2 = *co;
            co2.from = h.param;
            st = run_branch(&sys, &bo, &hk, &b, &tan, NULL, &co2, res, err);
        } else
            res->stop_reason = st;
        ss_bvp_orbit_free(&b);
        ss_bvp_orbit_free(&tan);
        return st;
    }
    st = ss_smooth_bvp_through(&sys, &bo, r->mub, r->xb, !fold, &b, err);
    if (st == SS_OK && r->have_a)
        st = ss_smooth_bvp_through(&sys, &bo, r->mua, r->xa, 1, &a, err);
    if (st == SS_OK && !fold && !r->emit) {
        double d = row_distance(&sys, &b, r->xb, r->Tb);
        if (!(d <= ROW_MATCH))
            st = ss_error_set(err, SS_EINVAL, "its point at %s = %.17g is "
                              "not a cycle of these parameters (solved "
                              "again, it lies %.3g away, relative)", name,
                              r->mub, d);
    }
    if (st == SS_OK) {
        ss_bvp_restart rs = {r->have_a ? &a : NULL, fold, fold, r->T0,
                             r->mu0, r->regular, r->emit};
        st = run_branch(&sys, &bo, &hk, &b, NULL, &rs, co, res, err);
    } else
        res->stop_reason = st;
    ss_bvp_orbit_free(&a);
    ss_bvp_orbit_free(&b);
    return st;
}
