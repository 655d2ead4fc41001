/* smooth_cycles.c: the section map of the smooth model, its limit cycles,
 * and the map handed to ss_continue_cycles (see stickslip/smooth_cycles.h).
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include <lapacke.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>
#include "stickslip/smooth_cycles.h"
#include "stickslip/cycle_model.h"
#include "gsl_calls.h"

#define HMAX 0.5          /* s: at most one extremum of theta_dot a step */
#define ROOT_MAX 100

void ss_smooth_cycle_opts_default(ss_smooth_cycle_opts *o)
{
    o->level = NAN;
    o->rtol = o->atol = 1e-11;
    o->eps_stick = SS_SMOOTH_EPS_STICK_AUTO;
    o->max_period = SS_SMOOTH_MAX_PERIOD;
    o->newton_tol = 1e-9;
    o->newton_max = 40;
    o->max_steps = 0;
    o->stop = NULL;
    o->on_progress = NULL;
    o->progress_ctx = NULL;
}

static void resolve_opts(const ss_params *p, const ss_smooth_cycle_opts *in,
                         ss_smooth_cycle_opts *o)
{
    if (in)
        *o = *in;
    else
        ss_smooth_cycle_opts_default(o);
    if (!isfinite(o->level))
        o->level = p->Omega_0;
    if (!(o->rtol > 0))
        o->rtol = 1e-11;
    if (!(o->atol > 0))
        o->atol = 1e-11;
    if (!(o->max_period > 0))
        o->max_period = SS_SMOOTH_MAX_PERIOD;
    if (!(o->newton_tol > 0))
        o->newton_tol = 1e-9;
    if (o->newton_max <= 0)
        o->newton_max = 40;
    if (o->max_steps == 0)
        o->max_steps = SS_SMOOTH_CYCLE_MAX_STEPS;
    if (o->eps_stick == SS_SMOOTH_EPS_STICK_AUTO
        && ss_smooth_friction_peak(p, &o->eps_stick, NULL, NULL) != SS_OK)
        o->eps_stick = SS_SMOOTH_EPS_STICK_FALLBACK;
    if (!(o->eps_stick >= 0))
        o->eps_stick = SS_SMOOTH_EPS_STICK_FALLBACK;
}

/* ---- the flow with its variational equations ---------------------------- */

typedef struct flow {
    const ss_params *p;
    size_t dim;                  /* 4, or 20 with Phi */
    unsigned long nrhs;
    int bad;                     /* a non-finite right-hand side */
    gsl_odeiv2_system sys;
    gsl_odeiv2_step *step, *pol;
    gsl_odeiv2_control *ctl;
    gsl_odeiv2_evolve *ev;
    /* the current accepted step, for re-integration */
    double ta, ya[20], ytmp[20], yerr[20];
    const ss_smooth_cycle_opts *o;  /* work bounds (resolved) */
    unsigned long steps;
} flow;

/* y' = f(y), Phi' = Df(y) Phi (Phi row-major in y[4..19]). */
static int flow_rhs(double t, const double y[], double dydt[], void *vf)
{
    (void)t;
    flow *F = vf;
    F->nrhs++;
    if (ss_smooth_rotating_rhs(F->p, y, dydt) != SS_OK) {
        F->bad = 1;
        return GSL_EBADFUNC;
    }
    if (F->dim == 20) {
        double J[16];
        ss_smooth_rotating_jacobian(F->p, y, J);
        const double *Phi = y + 4;
        double *dPhi = dydt + 4;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double s = 0;
                for (int k = 0; k < 4; k++)
                    s += J[4 * i + k] * Phi[4 * k + j];
                dPhi[4 * i + j] = s;
            }
    }
    return GSL_SUCCESS;
}

static void flow_free(flow *F)
{
    if (F->ev)
        gsl_odeiv2_evolve_free(F->ev);
    if (F->ctl)
        gsl_odeiv2_control_free(F->ctl);
    if (F->step)
        gsl_odeiv2_step_free(F->step);
    if (F->pol)
        gsl_odeiv2_step_free(F->pol);
}

static int flow_init(flow *F, const ss_params *p, size_t dim, double rtol,
                     double atol, ss_error *err)
{
    memset(F, 0, sizeof *F);
    F->p = p;
    F->dim = dim;
    F->sys.function = flow_rhs;
    F->sys.jacobian = NULL;
    F->sys.dimension = dim;
    F->sys.params = F;
    F->step = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim);
    F->pol = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim);
    F->ctl = ss__control_standard_new(atol, rtol, 1.0, 0.0);
    F->ev = gsl_odeiv2_evolve_alloc(dim);
    if (!F->step || !F->pol || !F->ctl || !F->ev) {
        flow_free(F);
        return ss_error_set(err, SS_ENOMEM, "smooth section map: cannot "
                                            "allocate the integrator");
    }
    return SS_OK;
}

/* State at ta + s by one rk8pd step of length s from the step's start. */
static int state_at(flow *F, double s, double *out)
{
    if (s == 0) {
        memcpy(out, F->ya, F->dim * sizeof *out);
        return SS_OK;
    }
    memcpy(out, F->ya, F->dim * sizeof *out);
    gsl_odeiv2_step_reset(F->pol);
    int st = gsl_odeiv2_step_apply(F->pol, F->ta, s, out, F->yerr, NULL,
                                   NULL, &F->sys);
    if (st != GSL_SUCCESS || F->bad)
        return SS_ENUMERIC;
    return SS_OK;
}

typedef struct root_fn {
    flow *F;
    int what;           /* 0: theta_dot - level, 1: theta'' */
    double level;       /* in q' */
    int failed;
} root_fn;

static double root_eval(double s, void *vr)
{
    root_fn *r = vr;
    double y[20];
    if (state_at(r->F, s, y) != SS_OK) {
        r->failed = 1;
        return NAN;
    }
    if (r->what == 0)
        return y[3] - r->level;
    double d[4];
    ss_smooth_rotating_rhs(r->F->p, y, d);
    return d[3];
}

/* Root of what (see root_fn) in [s0, s1] (relative to ta). */
static int locate(flow *F, int what, double level, double s0, double s1,
                  double *s, ss_error *err)
{
    root_fn r = {F, what, level, 0};
    gsl_function fn = {root_eval, &r};
    double f0 = root_eval(s0, &r), f1 = root_eval(s1, &r);
    if (r.failed)
        return ss_error_set(err, SS_ENUMERIC, "smooth section map: "
                                              "non-finite state at t = %g",
                            F->ta + s0);
    if (f0 == 0) {
        *s = s0;
        return SS_OK;
    }
    if (f1 == 0 || (f0 > 0) == (f1 > 0)) {
        *s = s1;
        return SS_OK;
    }
    gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!rs)
        return ss_error_set(err, SS_ENOMEM, "cannot allocate a root solver");
    ss_gsl_fn G;
    ss__gsl_fn_init(&G, &fn);
    int st = ss__root_set(rs, &G, s0, s1), it = 0;
    double tol = 1e-14 * (fabs(F->ta) + s1) + 4 * DBL_MIN;
    while (st == GSL_SUCCESS && it++ < ROOT_MAX) {
        st = ss__root_iterate(rs, &G);
        if (st != GSL_SUCCESS || r.failed)
            break;
        double lo = gsl_root_fsolver_x_lower(rs);
        double hi = gsl_root_fsolver_x_upper(rs);
        if (hi - lo <= tol)
            break;
    }
    *s = gsl_root_fsolver_root(rs);
    gsl_root_fsolver_free(rs);
    if (r.failed || st != GSL_SUCCESS)
        return ss_error_set(err, r.failed ? SS_ENUMERIC : SS_EGSL,
                            "smooth section map: locating a crossing near "
                            "t = %g failed", F->ta + s0);
    if (it > ROOT_MAX)
        return ss_error_set(err, SS_EMAXITER, "smooth section map: Brent "
                                              "out of budget near t = %g",
                            F->ta + s0);
    return SS_OK;
}

/* The bookkeeping of one return. */
typedef struct track {
    double eps, qsec;           /* eps_stick; section level in q' */
    double Omega;
    ss_phase_kind phase;
    double t_phase;             /* time the current phase began */
    ss_smooth_return *r;
} track;

static void track_phase(track *k, double t, ss_phase_kind to)
{
    ss_smooth_return *r = k->r;
    if (to == k->phase)
        return;
    if (k->phase == SS_STICK)
        r->stick_duration += t - k->t_phase;
    k->phase = to;
    k->t_phase = t;
    if (r->nphases < SS_SEQ_MAX)
        r->seq[r->nphases++] = to;
}

static void track_value(track *k, double qd)
{
    double v = qd + k->Omega;
    if (v > k->r->max_theta_dot)
        k->r->max_theta_dot = v;
    if (fabs(v) >= k->eps && fabs(v) < k->r->min_slip_theta_dot)
        k->r->min_slip_theta_dot = fabs(v);
}

/* One monotone piece [s0, s1] of the current step (theta_dot from g0 to g1,
 * in q').  Threshold crossings update the phases; with want_return, an
 * upward crossing of the section from below ends the return: *done = 1,
 * *s_ret its time (relative to ta). */
static int piece(flow *F, track *k, double s0, double s1, double g0,
                 double g1, int want_return, int *done, double *s_ret,
                 ss_error *err)
{
    double lv[3] = {-k->eps - k->Omega, k->eps - k->Omega, k->qsec};
    int rising = g1 > g0;
    /* crossings in time order: ascending levels when rising */
    double sc[3];
    int kind[3], nc = 0;
    for (int i = 0; i < 3; i++) {
        int j = rising ? i : 2 - i;
        double L = lv[j];
        if (j < 2) {
            if (k->eps <= 0 || (g0 < L) == (g1 < L))
                continue;
        } else if (!(want_return && rising && g0 < L && g1 >= L))
            continue;
        int st = locate(F, 0, L, s0, s1, &sc[nc], err);
        if (st != SS_OK)
            return st;
        kind[nc++] = j;
    }
    /* sort by time (levels can be out of order: section within stick) */
    for (int i = 1; i < nc; i++)
        for (int j = i; j > 0 && sc[j] < sc[j - 1]; j--) {
            double ts = sc[j];
            sc[j] = sc[j - 1], sc[j - 1] = ts;
            int tk = kind[j];
            kind[j] = kind[j - 1], kind[j - 1] = tk;
        }
    for (int i = 0; i < nc; i++) {
        double t = F->ta + sc[i];
        if (kind[i] == 2) {
            *done = 1;
            *s_ret = sc[i];
            return SS_OK;
        }
        /* +eps rising: slip+; -eps rising: stick; +eps falling: stick;
         * -eps falling: slip- */
        ss_phase_kind to = kind[i] == 1 ? (rising ? SS_SLIP_POS : SS_STICK)
                                        : (rising ? SS_STICK : SS_SLIP_NEG);
        track_phase(k, t, to);
    }
    return SS_OK;
}

static void sequence_text(ss_smooth_return *r)
{
    ss_phases_text(r->seq, r->nphases, r->sequence, sizeof r->sequence);
}

/* Integrate y (F->dim components) from t = 0.  With want_return, stop at
 * the next upward crossing of the section from below (SS_NEVER if none
 * before t_max); without, stop at t_max.  y is updated in place. */
static int flow_run(flow *F, double *y, double t_max, int want_return,
                    track *k, double *t_end, ss_error *err)
{
    double t = 0, h = 1e-3;
    F->steps = 0;
    gsl_odeiv2_evolve_reset(F->ev);
    gsl_odeiv2_step_reset(F->step);
    if (k)
        track_value(k, y[3]);
    while (t < t_max) {
        const ss_smooth_cycle_opts *o = F->o;
        if (o && o->stop && *o->stop)
            return ss_error_set(err, SS_EINTERRUPT, "smooth section map: "
                                "interrupted at t = %.17g", t);
        if (o && ++F->steps > o->max_steps)
            return ss_error_set(err, SS_EMAXITER, "smooth section map: "
                                "%lu steps by t = %.17g of %g s (rk8pd at "
                                "its stability limit: the problem is stiff, "
                                "step %g)", o->max_steps, t, t_max, h);
        if (o && o->on_progress && F->steps % 4096 == 0 &&
            o->on_progress(t, t_max, F->steps, o->progress_ctx))
            return ss_error_set(err, SS_EINTERRUPT, "smooth section map: "
                                "stopped by the progress callback at "
                                "t = %.17g", t);
        memcpy(F->ya, y, F->dim * sizeof *y);
        F->ta = t;
        double t1 = fmin(t_max, t + HMAX);
        int st = ss__evolve_apply(F->ev, F->ctl, F->step, &F->sys, &t, t1,
                                  &h, y);
        if (F->bad || st == GSL_EBADFUNC) {
            memcpy(y, F->ya, F->dim * sizeof *y);
            return ss_error_set(err, SS_ENUMERIC, "smooth section map: "
                                "non-finite right-hand side at t = %.17g",
                                F->ta);
        }
        if (st != GSL_SUCCESS || !(t > F->ta)) {
            memcpy(y, F->ya, F->dim * sizeof *y);
            return ss_error_set(err, SS_ESTEP, "smooth section map: step "
                                "failed at t = %.17g (h = %g): %s", F->ta, h,
                                gsl_strerror(st));
        }
        if (!k)
            continue;
        double len = t - F->ta;
        double da[4], db[4];
        ss_smooth_rotating_rhs(F->p, F->ya, da);
        ss_smooth_rotating_rhs(F->p, y, db);
        double cut[3] = {0, len, len}, g[3] = {F->ya[3], y[3], y[3]};
        int ncut = 2;
        if ((da[3] > 0) != (db[3] > 0) && da[3] != 0) {
            double se;
            int s2 = locate(F, 1, 0, 0, len, &se, err);
            if (s2 != SS_OK)
                return s2;
            if (se > 0 && se < len) {
                double ye[20];
                if (state_at(F, se, ye) != SS_OK)
                    return ss_error_set(err, SS_ENUMERIC, "non-finite state");
                cut[1] = se, g[1] = ye[3];
                cut[2] = len, g[2] = y[3];
                ncut = 3;
                track_value(k, ye[3]);
            }
        }
        for (int i = 0; i + 1 < ncut; i++) {
            int done = 0;
            double sr = 0;
            int s2 = piece(F, k, cut[i], cut[i + 1], g[i], g[i + 1],
                           want_return, &done, &sr, err);
            if (s2 != SS_OK)
                return s2;
            if (done) {
                if (state_at(F, sr, y) != SS_OK)
                    return ss_error_set(err, SS_ENUMERIC, "non-finite state");
                y[3] = k->qsec; /* on the section (error ~ 1e-14) */
                *t_end = F->ta + sr;
                return SS_OK;
            }
        }
        track_value(k, y[3]);
    }
    *t_end = t;
    return want_return ? ss_error_set(err, SS_NEVER, "smooth section map: "
                                      "no return to the section within "
                                      "%g s (steady rotation?)", t_max)
                       : SS_OK;
}

static void track_init(track *k, const ss_params *p,
                       const ss_smooth_cycle_opts *o, const double y[4],
                       ss_smooth_return *r)
{
    memset(r, 0, sizeof *r);
    r->eps_stick = o->eps_stick;
    r->max_theta_dot = -HUGE_VAL;
    r->min_slip_theta_dot = HUGE_VAL;
    k->eps = o->eps_stick;
    k->qsec = o->level - p->Omega_0;
    k->Omega = p->Omega_0;
    k->r = r;
    double v = y[3] + p->Omega_0;
    k->phase = v >= k->eps ? SS_SLIP_POS : v <= -k->eps ? SS_SLIP_NEG
                                                        : SS_STICK;
    k->t_phase = 0;
    r->seq[r->nphases++] = k->phase;
}

int ss_smooth_return_map(const ss_params *p, const ss_smooth_cycle_opts *opt,
                         const double x[3], double Px[3], double DP[9],
                         ss_smooth_return *rout, ss_error *err)
{
    if (!p || !x || !Px)
        return ss_error_set(err, SS_EINVAL, "smooth section map: NULL "
                                            "argument");
    for (int i = 0; i < 3; i++)
        if (!isfinite(x[i]))
            return ss_error_set(err, SS_EINVAL, "smooth section map: "
                                "non-finite section state");
    ss_smooth_cycle_opts o;
    resolve_opts(p, opt, &o);
    ss_smooth_return rloc, *r = rout ? rout : &rloc;
    flow F;
    int st = flow_init(&F, p, DP ? 20 : 4, o.rtol, o.atol, err);
    if (st != SS_OK)
        return st;
    F.o = &o;
    double y[20] = {x[0], x[1], x[2], o.level - p->Omega_0};
    if (DP)
        for (int i = 0; i < 4; i++)
            y[4 + 5 * i] = 1.0;
    track k;
    track_init(&k, p, &o, y, r);
    double T = 0;
    st = flow_run(&F, y, o.max_period, 1, &k, &T, err);
    r->steps = 0;
    r->rhs_evals = F.nrhs;
    flow_free(&F);
    if (st != SS_OK)
        return st;
    if (k.phase == SS_STICK)
        r->stick_duration += T - k.t_phase;
    r->period = T;
    memcpy(r->y, y, 4 * sizeof *y);
    for (int i = 0; i < 3; i++)
        r->x[i] = Px[i] = y[i];
    if (r->min_slip_theta_dot == HUGE_VAL)
        r->min_slip_theta_dot = 0;
    sequence_text(r);
    if (DP) {
        double f[4];
        ss_smooth_rotating_rhs(p, y, f);
        if (!(f[3] > 0))
            return ss_error_set(err, SS_ENUMERIC, "smooth section map: "
                                "the return is tangent to the section "
                                "(q'' = %g)", f[3]);
        const double *Phi = y + 4;
        /* DP = (I - f e4^T / f_4) Phi, rows and columns 0..2 */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                DP[3 * i + j] = Phi[4 * i + j] - f[i] / f[3] * Phi[12 + j];
    }
    return SS_OK;
}

int ss_smooth_flow_to_section(const ss_params *p,
                              const ss_smooth_cycle_opts *opt,
                              const double y0[4], double t_skip,
                              double xs[3], double *t_cross, ss_error *err)
{
    ss_smooth_cycle_opts o;
    resolve_opts(p, opt, &o);
    flow F;
    int st = flow_init(&F, p, 4, o.rtol, o.atol, err);
    if (st != SS_OK)
        return st;
    F.o = &o;
    double y[4];
    memcpy(y, y0, sizeof y);
    double T = 0;
    if (t_skip > 0)
        st = flow_run(&F, y, t_skip, 0, NULL, &T, err);
    ss_smooth_return r;
    track k;
    track_init(&k, p, &o, y, &r);
    if (st == SS_OK)
        st = flow_run(&F, y, o.max_period, 1, &k, &T, err);
    flow_free(&F);
    if (st != SS_OK)
        return st;
    memcpy(xs, y, 3 * sizeof *xs);
    if (t_cross)
        *t_cross = T;
    return SS_OK;
}

/* ---- limit cycles ------------------------------------------------------- */

int ss_smooth_orbit_multipliers(const double DP[9], ss_smooth_orbit *o,
                                ss_error *err)
{
    ss_cycle c;
    int st = ss_cycle_multipliers(DP, 3, 0, &c, err);
    if (st != SS_OK)
        return st;
    memcpy(o->mult_re, c.mult_re, sizeof o->mult_re);
    memcpy(o->mult_im, c.mult_im, sizeof o->mult_im);
    o->max_abs_multiplier = c.max_abs_multiplier;
    o->stable = c.stable;
    return SS_OK;
}

static double norm3(const double v[3])
{
    return fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
}

int ss_smooth_orbit_newton(const ss_params *p, const ss_smooth_cycle_opts *opt,
                           const double guess[3], ss_smooth_orbit *o,
                           ss_error *err)
{
    if (!p || !guess || !o)
        return ss_error_set(err, SS_EINVAL, "smooth orbit: NULL argument");
    ss_smooth_cycle_opts op;
    resolve_opts(p, opt, &op);
    memset(o, 0, sizeof *o);
    double x[3], Px[3], DP[9];
    memcpy(x, guess, sizeof x);
    for (int it = 0; it <= op.newton_max; it++) {
        int st = ss_smooth_return_map(p, &op, x, Px, DP, &o->ret, err);
        if (st != SS_OK)
            return st;
        double F[3] = {Px[0] - x[0], Px[1] - x[1], Px[2] - x[2]};
        o->residual = norm3(F);
        o->iterations = it;
        double scale = 1 + norm3(x);
        int done = o->residual <= 1e-3 * op.newton_tol * scale;
        double A[9], b[3] = {-F[0], -F[1], -F[2]};
        lapack_int ipiv[3];
        if (!done) {
            for (int i = 0; i < 9; i++)
                A[i] = DP[i] - (i % 4 == 0);
            if (LAPACKE_dgesv(LAPACK_ROW_MAJOR, 3, 1, A, 3, ipiv, b, 1) != 0)
                return ss_error_set(err, SS_EDOMAIN, "smooth orbit: DP - I "
                                    "is singular (a multiplier is 1)");
            /* limit the step to the size of the cycle's excursion */
            double nd = norm3(b), lim = 0.5 * scale;
            if (nd > lim)
                for (int i = 0; i < 3; i++)
                    b[i] *= lim / nd;
        }
        if (done || (it > 0 && norm3(b) <= op.newton_tol * scale)) {
            memcpy(o->x, x, sizeof x);
            memcpy(o->DP, DP, sizeof o->DP);
            o->period = o->ret.period;
            o->stick_duration = o->ret.stick_duration;
            o->max_theta_dot = o->ret.max_theta_dot;
            return ss_smooth_orbit_multipliers(DP, o, err);
        }
        for (int i = 0; i < 3; i++)
            x[i] += b[i];
    }
    return ss_error_set(err, SS_EMAXITER, "smooth orbit: Newton did not "
                        "converge in %d iterations (|P(x) - x| = %g)",
                        op.newton_max, o->residual);
}

int ss_smooth_orbit_from_attractor(const ss_params *p,
                                   const ss_smooth_cycle_opts *opt,
                                   const double x0[4], double t_skip,
                                   ss_smooth_orbit *o, ss_error *err)
{
    if (!p || !x0 || !o)
        return ss_error_set(err, SS_EINVAL, "smooth orbit: NULL argument");
    double y[4], xs[3];
    ss_smooth_to_rotating(p, 0, x0, y);
    int st = ss_smooth_flow_to_section(p, opt, y, t_skip > 0 ? t_skip : 300,
                                       xs, NULL, err);
    if (st != SS_OK)
        return st;
    return ss_smooth_orbit_newton(p, opt, xs, o, err);
}

/* ---- the map for ss_continue_cycles ------------------------------------ */

#define SMALL_CYCLE 1e-7 /* amplitude of theta_dot, relative, at least */

static int sc_eval(void *vctx, double mu, const double *x, double *Px,
                   double *DP, ss_cont_point *info, ss_error *err)
{
    ss_smooth_cycle_ctx *c = vctx;
    ss_params p;
    int st = ss_cycle_params_at(&c->base, c->index, mu, &p, err);
    if (st != SS_OK)
        return st;
    ss_smooth_return r;
    ss_smooth_cycle_opts o = c->opts;
    if (c->opts.level != c->opts.level) /* NAN: Omega_0 of this p */
        o.level = p.Omega_0;
    st = ss_smooth_return_map(&p, &o, x, Px, DP, &r, err);
    if (st != SS_OK)
        return st;
    /* A cycle whose theta_dot rises less than 1e-7 of the level above it
     * is the steady rotation itself, to the integrator's accuracy: a
     * branch that runs into a Hopf point (the unstable cycle of a
     * subcritical one) ends there, instead of creeping on such cycles,
     * theta_dot 1e-10 above Omega_0, to --max-points. */
    if (!(r.max_theta_dot - o.level > SMALL_CYCLE * fabs(o.level))) {
        if (info)
            info->label = "hopf"; /* (ss_cycle_map_fn) */
        return ss_error_set(err, SS_NEVER, "the cycle has shrunk onto the "
                            "steady rotation at %s = %.17g (theta_dot at "
                            "most %.3g above its level): a Hopf point",
                            ss_param_name(c->index), mu,
                            r.max_theta_dot - o.level);
    }
    if (info) {
        ss_cycle cy = {0};
        cy.n = 3;
        memcpy(cy.x, x, 3 * sizeof *x);
        cy.period = r.period;
        cy.stick_duration = r.stick_duration;
        cy.max_theta_dot = r.max_theta_dot;
        cy.nphases = r.nphases;
        memcpy(cy.seq, r.seq, sizeof r.seq);
        cy.nmult = 3;
        if (DP && (st = ss_cycle_multipliers(DP, 3, 0, &cy, err)) != SS_OK)
            return st;
        ss_cycle_to_point(&cy, mu, info);
        info->monitor[SS_STALL_SLIP_DIP] = r.min_slip_theta_dot;
    }
    return SS_OK;
}

int ss_smooth_cycle_map_init(ss_cycle_map *map, ss_smooth_cycle_ctx *ctx,
                             const ss_params *p, const char *name,
                             const ss_smooth_cycle_opts *opt, ss_error *err)
{
    if (!map || !ctx || !p)
        return ss_error_set(err, SS_EINVAL, "NULL argument");
    int idx = ss_param_index(name);
    if (idx < 0)
        return ss_error_set(err, SS_EINVAL, "unknown parameter '%s'",
                            name ? name : "(null)");
    ctx->base = *p;
    ctx->index = idx;
    if (opt)
        ctx->opts = *opt;
    else
        ss_smooth_cycle_opts_default(&ctx->opts);
    map->n = 3;
    map->eval = sc_eval;
    map->ctx = ctx;
    map->monitor = NULL;
    map->watch = &ss_grazing_watch; /* (its slip dip only) */
    map->exact = 0;
    return SS_OK;
}
