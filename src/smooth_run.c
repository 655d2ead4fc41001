/* smooth_run.c: adaptive integration of the smooth model, eqs. (1)-(4) with
 * (6), with GSL's evolve layer; samples on a time grid, events located by
 * re-integration and Brent's method, work statistics.
 *
 * One accepted step [ta, tb] at a time:
 *   1. gsl_odeiv2_evolve_apply advances the rotating-frame deviations y
 *      (error per step atol + rtol |y_i|, GSL's y control);
 *   2. with an event callback, the step is split at the extremum of
 *      theta_dot if theta'' changes sign over it, and each level l of
 *      theta_dot (0, +eps, -eps) is checked for a change of side on each
 *      piece (or for a double crossing predicted by the cubic Hermite
 *      interpolant); each crossing is bracketed and located by Brent's
 *      method, the trial states coming from the polisher (below);
 *   3. samples on the grid t0 + k dt_out inside (ta, tb] are computed by the
 *      polisher, and samples and events go to the callbacks in time order.
 * The polisher is a second GSL driver (unless chosen, rk8pd after an
 * explicit stepper and rk4imp after an implicit one; tolerances 1/100 of the
 * run's, relative tolerance at least 1e-14) that integrates from the latest
 * known state at or before the requested time: the step start, or an
 * earlier trial of the same step.
 * The main integration never sees the polisher, so the trajectory does not
 * depend on the sampling or on the events.
 *
 * Counting: the gsl_odeiv2_system's params point at a `counted` record that
 * holds the model parameters and the counters to bump; the main driver and
 * the polisher have one each.  No globals.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include "stickslip/smooth.h"
#include "portable_math.h"
#include "gsl_calls.h"

/* ---- Counted callbacks for GSL ------------------------------------------- */

typedef struct counted {
    const ss_params *p;
    unsigned long *rhs, *jac; /* counters to bump */
    int nonfinite;            /* set when f or its Jacobian was not finite */
} counted;

static int finite4(const double v[4])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]) &&
           isfinite(v[3]);
}

/* Non-finite values cannot recover by shrinking the step here (F is
 * bounded, the rest linear), so they end the integration at once:
 * GSL_EBADFUNC makes GSL return without retrying. */
static int counted_f(double t, const double y[], double dydt[], void *vc)
{
    counted *c = vc;
    (void)t;
    ++*c->rhs;
    if (!finite4(y) || ss_smooth_rotating_rhs(c->p, y, dydt) != SS_OK) {
        c->nonfinite = 1;
        return GSL_EBADFUNC;
    }
    return GSL_SUCCESS;
}

static int counted_j(double t, const double y[], double *dfdy, double dfdt[],
                     void *vc)
{
    counted *c = vc;
    (void)t;
    ++*c->jac;
    ss_smooth_rotating_jacobian(c->p, y, dfdy);
    dfdt[0] = dfdt[1] = dfdt[2] = dfdt[3] = 0.0; /* autonomous */
    for (int i = 0; i < 16; i++)
        if (!isfinite(dfdy[i])) {
            c->nonfinite = 1;
            return GSL_EBADFUNC;
        }
    return GSL_SUCCESS;
}

/* ---- Options --------------------------------------------------------------- */

void ss_smooth_options_default(ss_smooth_options *o)
{
    memset(o, 0, sizeof *o);
    o->stepper = NULL;
    o->rtol = 1e-8;
    o->atol = 1e-8;
    o->eps_stick = SS_SMOOTH_EPS_STICK_AUTO;
    o->event_rtol = 1e-12;
    o->polisher = NULL;
    o->on_sample = NULL;
    o->on_event = NULL;
    o->ctx = NULL;
    o->stop = NULL;
}

/* ---- The run's state ------------------------------------------------------- */

#define NANCHOR 64           /* known states inside the current step */
#define POLISH_MAX_STEPS 100000UL
#define ROOT_MAX_ITER 200
#define MAX_STEP_EVENTS 8    /* 3 levels, at most 2 crossings each */

typedef struct anchor {
    double t, y[4];
} anchor;

typedef struct run {
    const ss_params *p;
    const ss_smooth_options *o;
    ss_smooth_stats *stats;
    ss_error *err;
    counted cmain, caux;
    gsl_odeiv2_system smain, saux;
    gsl_odeiv2_driver *dmain, *dpol;
    /* stepper "auto": the implicit driver and its polisher (allocated at
     * the first switch), the mode, the stiffness test's state */
    gsl_odeiv2_driver *dimp, *dpol_exp, *dpol_imp;
    int implicit;
    int n_stiff, n_nonstiff;
    double pv[4]; /* power iteration's vector */
    unsigned long imp_steps; /* implicit steps since the switch */
    double imp_cost0;        /* the cost count at the switch */
    int n_back;              /* steps in a row that favour explicit */
    double imp_rate;         /* least implicit cost per unit time seen in
                                the last stint (0: none yet) */
    int imp_rate_new;        /* no rate measured yet in this stint */
    double rho;              /* |lambda| at the last step end */
    double rho_ratio_checked; /* |lambda| when the ratio was last too low */
    unsigned long tick;       /* explicit steps, for RHO_EVERY */
    gsl_root_fsolver *root;
    double eps;
    double levels[3];
    int nlevels;
    double t0, t_end;
    /* current step */
    double ta, tb, ya[4], yb[4], fa[4], fb[4];
    anchor an[NANCHOR];
    int nanchor, anchor_next;
    /* sampling */
    unsigned long k_next; /* next grid index */
    int end_done;         /* sample at t_end delivered */
    /* root search */
    double level;
    int search_status;
    /* phases and the reversals' hysteresis (filter_events) */
    ss_phase_kind phase;
    double hyst;
    int rev_armed;
} run;

static double theta_dot(const run *r, const double y[4])
{
    return y[3] + r->p->Omega_0;
}

/* Side of a level: the classification's boundaries belong to the slip
 * phases (|theta_dot| >= eps is slip), so for l >= 0 the level itself is on
 * the upper side and for l < 0 on the lower side. */
static int side(double v, double level)
{
    return level < 0 ? v > level : v >= level;
}

static ss_phase_kind classify_y(const run *r, const double y[4])
{
    double x[4] = {0.0, 0.0, 0.0, theta_dot(r, y)};
    return ss_smooth_classify(x, r->eps);
}

static void anchors_reset(run *r)
{
    r->an[0].t = r->ta;
    memcpy(r->an[0].y, r->ya, sizeof r->ya);
    r->an[1].t = r->tb;
    memcpy(r->an[1].y, r->yb, sizeof r->yb);
    r->nanchor = 2;
    r->anchor_next = 2;
}

static void anchor_add(run *r, double t, const double y[4])
{
    int i;
    if (r->nanchor < NANCHOR) {
        i = r->nanchor++;
    } else { /* overwrite the oldest trial, keep the step's ends */
        i = r->anchor_next;
        r->anchor_next = r->anchor_next + 1 < NANCHOR ? r->anchor_next + 1 : 2;
    }
    r->an[i].t = t;
    memcpy(r->an[i].y, y, 4 * sizeof y[0]);
}

/* Map a failed GSL call to a status and message; `what` names the part. */
static int gsl_failure(run *r, int gst, const counted *c, const char *what,
                       double t, double h)
{
    if (c->nonfinite || gst == GSL_EBADFUNC)
        return ss_error_set(r->err, SS_ENUMERIC,
                            "%s: non-finite right-hand side or Jacobian at "
                            "t = %.17g (step %g)",
                            what, t, h);
    if (gst == GSL_EFAULT || gst == GSL_EINVAL || gst == GSL_ENOMEM)
        return ss_error_set(r->err, SS_EGSL, "%s: GSL failed at t = %.17g: %s",
                            what, t, gsl_strerror(gst));
    /* GSL_FAILURE, or a stepper failure that halving could not cure: the
     * step would no longer change t. */
    return ss_error_set(r->err, SS_ESTEP,
                        "%s: step size underflow at t = %.17g (step %g, "
                        "tolerance not attainable; GSL: %s)",
                        what, t, h, gsl_strerror(gst));
}

/* Infinity norm of the rotating-frame Jacobian at y: a bound on the
 * spectral radius, so on the stiffness of a step of length h (h |J|). */
static double jacobian_norm(const run *r, const double y[4])
{
    double J[16], m = 0;
    ss_smooth_rotating_jacobian(r->p, y, J);
    for (int i = 0; i < 4; i++) {
        double s = 0;
        for (int j = 0; j < 4; j++)
            s += fabs(J[4 * i + j]);
        m = fmax(m, s);
    }
    return m;
}

/* Re-integration over an interval so short that h |J| <= SHORT_HJ: one
 * classical Runge-Kutta step, whose local error is about (h |J|)^5 / 120
 * of h |f| (below 1e-17 of it), is exact to rounding there.  Brent's
 * iterates near a root ask for intervals down to one ulp of t: there the
 * implicit polishers cannot step at all (GSL's modified Newton iteration
 * (modnewton1) judges convergence by the ratio of successive corrections,
 * and at such h both are rounding noise, so it reports divergence; the
 * evolve layer halves h until t + h == t and fails with "step size
 * underflow").  That, not the main integration, was why msbdf, rk4imp and
 * rk2imp stopped on J_B = 0.01 (issue 23).  NOT_SHORT: not short. */
#define SHORT_HJ 1e-3
#define NOT_SHORT 1
static int short_step(run *r, double tt, double t, double y[4])
{
    double h = t - tt;
    if (!(h * jacobian_norm(r, y) <= SHORT_HJ))
        return NOT_SHORT;
    double k[4][4], yt[4];
    static const double c[4] = {0.0, 0.5, 0.5, 1.0};
    for (int s = 0; s < 4; s++) {
        for (int i = 0; i < 4; i++)
            yt[i] = s == 0 ? y[i] : y[i] + c[s] * h * k[s - 1][i];
        if (counted_f(tt + c[s] * h, yt, k[s], &r->caux) != GSL_SUCCESS)
            return gsl_failure(r, GSL_EBADFUNC, &r->caux, "re-integration",
                               tt, h);
    }
    for (int i = 0; i < 4; i++)
        y[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    if (!finite4(y))
        return gsl_failure(r, GSL_EBADFUNC, &r->caux, "re-integration", tt, h);
    return SS_OK;
}

/* State at time t in [ta, tb] of the current step: from the latest anchor
 * at or before t, re-integrated by the polisher. */
static int polish_to(run *r, double t, double y[4])
{
    int best = -1, st;
    for (int i = 0; i < r->nanchor; i++)
        if (r->an[i].t <= t && (best < 0 || r->an[i].t > r->an[best].t))
            best = i;
    if (best < 0)
        return ss_error_set(r->err, SS_EINVAL,
                            "internal: no state known before t = %.17g", t);
    double tt = r->an[best].t;
    memcpy(y, r->an[best].y, 4 * sizeof y[0]);
    if (tt == t)
        return SS_OK;
    if ((st = short_step(r, tt, t, y)) != NOT_SHORT) {
        if (st == SS_OK)
            anchor_add(r, t, y);
        return st;
    }
    gsl_odeiv2_driver *d = r->dpol;
    int gst = ss__driver_reset_hstart(d, t - tt);
    if (gst != GSL_SUCCESS)
        return gsl_failure(r, gst, &r->caux, "re-integration", tt, t - tt);
    unsigned long n = 0;
    while (tt < t) {
        double t_prev = tt, y_prev[4];
        memcpy(y_prev, y, sizeof y_prev);
        gst = ss__evolve_apply(d->e, d->c, d->s, &r->saux, &tt, t, &d->h,
                               y);
        if (gst != GSL_SUCCESS || !finite4(y)) {
            if (gst == GSL_SUCCESS)
                r->caux.nonfinite = 1;
            memcpy(y, y_prev, sizeof y_prev);
            return gsl_failure(r, gst, &r->caux, "re-integration", t_prev,
                               d->h);
        }
        /* a stiff re-integration can take seconds (W = 1e11: 1e5 steps,
         * 2.5 s): the stop flag and the progress call are heard in it */
        if (r->o->stop && *r->o->stop)
            return ss_error_set(r->err, SS_EINTERRUPT, "smooth run "
                                "interrupted at t = %.17g, re-integrating "
                                "toward an event by t = %.17g", tt, t);
        if (r->o->on_progress && (n + 1) % 4096 == 0
            && (st = r->o->on_progress(tt, r->t_end, r->stats, r->o->ctx)))
            return st;
        if (++n > POLISH_MAX_STEPS)
            return ss_error_set(r->err, SS_EMAXITER,
                                "re-integration from t = %.17g to %.17g took "
                                "more than %lu steps",
                                r->an[best].t, t, POLISH_MAX_STEPS);
    }
    anchor_add(r, t, y);
    return SS_OK;
}

/* ---- Events ---------------------------------------------------------------- */

static double event_fn(double t, void *vr)
{
    run *r = vr;
    double y[4];
    r->stats->event_evals++;
    int st = polish_to(r, t, y);
    if (st != SS_OK) {
        r->search_status = st;
        return NAN; /* makes GSL's Brent return GSL_EBADFUNC */
    }
    return theta_dot(r, y) - r->level;
}

/* Brent's method (GSL) on fn over [tl, tr], whose ends have function
 * values of opposite signs (or one zero), to a bracket [lo, hi] of width
 * event_rtol * (step length + |t|). */
static int bracket_root(run *r, gsl_function *fn, double tl, double tr,
                        double *lo, double *hi)
{
    r->search_status = SS_OK;
    ss_gsl_fn G;
    ss__gsl_fn_init(&G, fn);
    int gst = ss__root_set(r->root, &G, tl, tr);
    double epsabs = r->o->event_rtol * (r->tb - r->ta);
    int iter = 0;
    while (gst == GSL_SUCCESS) {
        if (++iter > ROOT_MAX_ITER)
            return ss_error_set(r->err, SS_EMAXITER,
                                "root search in [%.17g, %.17g] did not "
                                "converge in %d iterations",
                                tl, tr, ROOT_MAX_ITER);
        gst = ss__root_iterate(r->root, &G);
        r->stats->root_iters++;
        if (gst != GSL_SUCCESS)
            break;
        gst = ss__root_test_interval(gsl_root_fsolver_x_lower(r->root),
                                     gsl_root_fsolver_x_upper(r->root),
                                     epsabs, r->o->event_rtol);
        if (gst == GSL_SUCCESS)
            break;
        if (gst == GSL_CONTINUE)
            gst = GSL_SUCCESS;
        else
            break;
    }
    if (r->search_status != SS_OK)
        return r->search_status;
    if (gst != GSL_SUCCESS)
        return ss_error_set(r->err, SS_EGSL,
                            "root search in [%.17g, %.17g]: %s", tl, tr,
                            gsl_strerror(gst));
    *lo = gsl_root_fsolver_x_lower(r->root);
    *hi = gsl_root_fsolver_x_upper(r->root);
    return SS_OK;
}

/* theta'' at time t of the current step (for the extremum of theta'). */
static double accel_fn(double t, void *vr)
{
    run *r = vr;
    double y[4], f[4];
    r->stats->event_evals++;
    int st = polish_to(r, t, y);
    if (st == SS_OK && counted_f(t, y, f, &r->caux) != GSL_SUCCESS)
        st = gsl_failure(r, GSL_EBADFUNC, &r->caux, "acceleration", t, 0.0);
    if (st != SS_OK) {
        r->search_status = st;
        return NAN;
    }
    return f[3];
}

static int anchor_state(const run *r, double t, double y[4])
{
    for (int i = 0; i < r->nanchor; i++)
        if (r->an[i].t == t) {
            memcpy(y, r->an[i].y, 4 * sizeof y[0]);
            return 1;
        }
    return 0;
}

/* Locate the crossing of `level` in [tl, tr] (states known at both ends,
 * on different sides) and fill *ev. */
static int locate(run *r, double level, double tl, double tr,
                  ss_smooth_event *ev)
{
    double yl[4], yr[4];
    int st;
    if (!anchor_state(r, tl, yl) && (st = polish_to(r, tl, yl)) != SS_OK)
        return st;
    if (!anchor_state(r, tr, yr) && (st = polish_to(r, tr, yr)) != SS_OK)
        return st;
    int sl = side(theta_dot(r, yl), level);

    r->level = level;
    gsl_function fn = {event_fn, r};
    double lo, hi;
    if ((st = bracket_root(r, &fn, tl, tr, &lo, &hi)) != SS_OK)
        return st;

    /* Report the bracket's end on the new side of the level; the phases
     * are those of the two ends, just before and just after the crossing
     * (not those of the piece's ends: another level may lie in between). */
    double ylo[4], yhi[4], te = hi, *ye = yhi, *yo = ylo;
    if ((st = polish_to(r, lo, ylo)) != SS_OK ||
        (st = polish_to(r, hi, yhi)) != SS_OK)
        return st;
    if (side(theta_dot(r, ylo), level) != sl) { /* crossing at lo itself */
        te = lo;
        ye = ylo;
        yo = lo == tl ? yl : ylo;
    }
    ev->t = te;
    ev->kind = level == 0 ? SS_SMOOTH_REVERSAL : SS_SMOOTH_THRESHOLD;
    ev->level = level;
    ev->direction = sl ? -1 : 1;
    ev->from = classify_y(r, side(theta_dot(r, yo), level) == sl ? yo : yl);
    ev->to = classify_y(r, ye);
    ss_smooth_from_rotating(r->p, te, ye, ev->x);
    ev->u = r->p->k * (ev->x[0] - ev->x[2]) +
            r->p->beta_v * (ev->x[1] - ev->x[3]); /* (4) */
    return SS_OK;
}

static int aux_rhs(run *r, const double y[4], double f[4], double t)
{
    int gst = counted_f(t, y, f, &r->caux);
    if (gst != GSL_SUCCESS)
        return gsl_failure(r, gst, &r->caux, "acceleration", t, 0.0);
    return SS_OK;
}

/* Interior extremum of the cubic Hermite interpolant of theta_dot on the
 * step that lies on the other side of `level` than both ends: the time of
 * the extremum, or NAN. */
static double hermite_excursion(const run *r, double level, int s_end)
{
    double h = r->tb - r->ta;
    double va = theta_dot(r, r->ya), vb = theta_dot(r, r->yb);
    double ha = h * r->fa[3], hb = h * r->fb[3]; /* h theta'' */
    /* H(s) = h00 va + h10 ha + h01 vb + h11 hb, s in [0, 1];
     * H'(s) = a2 s^2 + a1 s + a0. */
    double a2 = 6 * va + 3 * ha - 6 * vb + 3 * hb;
    double a1 = -6 * va - 4 * ha + 6 * vb - 2 * hb;
    double a0 = ha;
    double roots[2];
    int nr = 0;
    double scale = fabs(a2) + fabs(a1) + fabs(a0);
    if (scale == 0)
        return NAN;
    if (fabs(a2) <= 1e-12 * scale) {
        if (a1 != 0)
            roots[nr++] = -a0 / a1;
    } else {
        double disc = a1 * a1 - 4 * a2 * a0;
        if (disc >= 0) {
            double q = -0.5 * (a1 + copysign(sqrt(disc), a1));
            roots[nr++] = q / a2;
            if (q != 0)
                roots[nr++] = a0 / q;
        }
    }
    for (int i = 0; i < nr; i++) {
        double s = roots[i];
        if (!(s > 0 && s < 1))
            continue;
        double s2 = s * s, s3 = s2 * s;
        double H = (2 * s3 - 3 * s2 + 1) * va + (s3 - 2 * s2 + s) * ha +
                   (-2 * s3 + 3 * s2) * vb + (s3 - s2) * hb;
        if (side(H, level) != s_end)
            return r->ta + s * h;
    }
    return NAN;
}

static int cmp_event(const void *a, const void *b)
{
    double ta = ((const ss_smooth_event *)a)->t;
    double tb = ((const ss_smooth_event *)b)->t;
    return ta < tb ? -1 : ta > tb;
}

/* The step's crossings, in time order, against the run's phase and the
 * reversals' hysteresis; returns how many are kept.
 *
 * Phases chain: each event's `from` is the phase the last one left (the
 * classification of a bracket's end can name a phase two levels away when
 * one step crosses -eps and 0 in a row).  Reversals inside the quasi-stick
 * band (eps > 0, reported on request) change no phase, and where theta_dot
 * creeps within the integration's error of 0 (W = 1e9 or J_B = 1e-6 from
 * rest: about 1e-9 rad/s against a resolution of rtol |Omega_0| = 1.3e-7)
 * the computed theta_dot crosses 0 at every step, 24,564 times in 0.14 s
 * (issue 23).  So a reversal is kept only when theta_dot has been at least
 * r->hyst = HYST_TOLS (atol + rtol |Omega_0|) away from 0 since the last kept: seen at a piece's end (step
 * ends, the extremum) or at a threshold event (|theta_dot| = eps). */
#define MAX_OBS (3 + 3) /* piece ends and one Hermite point a level */
typedef struct obs {
    int n;
    double t[MAX_OBS], v[MAX_OBS];
} obs;

static void obs_add(obs *o, double t, double v)
{
    int i = o->n++;
    for (; i > 0 && o->t[i - 1] > t; i--) { /* insertion, in time order */
        o->t[i] = o->t[i - 1];
        o->v[i] = o->v[i - 1];
    }
    o->t[i] = t;
    o->v[i] = v;
}

static int filter_events(run *r, ss_smooth_event *evs, int n, const obs *ob)
{
    int kept = 0, k = 0;
    for (int i = 0; i < n; i++) {
        ss_smooth_event *ev = &evs[i];
        for (; k < ob->n && ob->t[k] < ev->t; k++)
            if (fabs(ob->v[k]) >= r->hyst)
                r->rev_armed = 1;
        if (ev->kind == SS_SMOOTH_REVERSAL) {
            if (!r->rev_armed)
                continue;
            r->rev_armed = 0;
        } else if (fabs(ev->level) >= r->hyst)
            r->rev_armed = 1;
        ev->from = r->phase;
        r->phase = ev->to;
        evs[kept++] = *ev;
    }
    for (; k < ob->n; k++)
        if (fabs(ob->v[k]) >= r->hyst)
            r->rev_armed = 1;
    return kept;
}

/* All crossings in the current step, sorted by time.
 *
 * When theta'' changes sign over the step, theta_dot has an extremum
 * inside it: it is located (Brent on theta'') and splits the step into two
 * pieces on which theta_dot is monotone if the extremum is the only one, so
 * a level crossed twice (into backspin and out again, or a brief excursion
 * across eps) is seen as a change of side on each piece.  Otherwise the
 * step is one piece, and a double crossing through two extrema of theta'' is
 * caught only when the Hermite interpolant predicts it. */
static int find_events(run *r, ss_smooth_event *evs, int *nev)
{
    int n = 0, st, np = 1;
    double tp[3] = {r->ta, r->tb, r->tb}, vp[3];
    vp[0] = theta_dot(r, r->ya);
    vp[1] = theta_dot(r, r->yb);
    r->stats->event_evals++;
    if ((r->fa[3] < 0 && r->fb[3] > 0) || (r->fa[3] > 0 && r->fb[3] < 0)) {
        gsl_function fn = {accel_fn, r};
        double lo, hi, ym[4];
        if ((st = bracket_root(r, &fn, r->ta, r->tb, &lo, &hi)) != SS_OK)
            return st;
        double tm = 0.5 * (lo + hi);
        if (tm > r->ta && tm < r->tb) {
            if ((st = polish_to(r, tm, ym)) != SS_OK)
                return st;
            np = 2;
            tp[1] = tm;
            tp[2] = r->tb;
            vp[2] = vp[1];
            vp[1] = theta_dot(r, ym);
        }
    }
    obs ob = {0, {0}, {0}};
    for (int k = 0; k <= np; k++)
        obs_add(&ob, tp[k], vp[k]);
    for (int i = 0; i < r->nlevels; i++) {
        double l = r->levels[i];
        int found = 0;
        for (int k = 0; k < np; k++) {
            if (side(vp[k], l) == side(vp[k + 1], l))
                continue;
            if ((st = locate(r, l, tp[k], tp[k + 1], &evs[n])) != SS_OK)
                return st;
            n++;
            found = 1;
        }
        if (found || np == 2)
            continue;
        int sa = side(vp[0], l);
        double te = hermite_excursion(r, l, sa);
        if (isnan(te))
            continue;
        double ye[4];
        r->stats->event_evals++;
        if ((st = polish_to(r, te, ye)) != SS_OK)
            return st;
        obs_add(&ob, te, theta_dot(r, ye));
        if (side(theta_dot(r, ye), l) == sa)
            continue; /* the interpolant was wrong: no crossing */
        if ((st = locate(r, l, r->ta, te, &evs[n])) != SS_OK)
            return st;
        n++;
        if ((st = locate(r, l, te, r->tb, &evs[n])) != SS_OK)
            return st;
        n++;
    }
    qsort(evs, (size_t)n, sizeof evs[0], cmp_event);
    *nev = filter_events(r, evs, n, &ob);
    return SS_OK;
}

/* ---- Samples and delivery ---------------------------------------------- */

/* Time of the next sample due in (ta, tb], or NAN. */
static double next_sample_time(const run *r)
{
    const ss_smooth_options *o = r->o;
    if (!o->on_sample)
        return NAN;
    if (o->dt_out == 0)
        return r->k_next == 0 ? r->tb : NAN; /* k_next: 0 = step end due */
    double t = r->t0 + (double)r->k_next * o->dt_out;
    if (fabs(t - r->t_end) <= 1e-9 * o->dt_out)
        t = r->t_end;
    if (t > r->t_end) {
        if (r->end_done)
            return NAN;
        t = r->t_end;
    }
    return t <= r->tb ? t : NAN;
}

static void sample_taken(run *r, double t)
{
    if (r->o->dt_out == 0) {
        r->k_next = 1;
        return;
    }
    if (t == r->t_end)
        r->end_done = 1;
    r->k_next++;
}

typedef struct stop_point {
    double t, x[4];
} stop_point;

/* Deliver the step's events and samples in time order (events first at
 * equal times).  A callback's non-zero return is passed up. */
static int deliver(run *r, ss_smooth_event *evs, int nev, ss_phase_kind *phase,
                   stop_point *sp, int *by_callback)
{
    int ie = 0, st;
    for (;;) {
        double ts = next_sample_time(r);
        double te = ie < nev ? evs[ie].t : NAN;
        if (isnan(ts) && isnan(te))
            return SS_OK;
        if (!isnan(te) && (isnan(ts) || te <= ts)) {
            ss_smooth_event *ev = &evs[ie++];
            *phase = ev->to;
            r->stats->events++;
            st = r->o->on_event(ev, r->o->ctx);
            if (st != 0) {
                *by_callback = 1;
                sp->t = ev->t;
                memcpy(sp->x, ev->x, sizeof sp->x);
                return st;
            }
            continue;
        }
        double y[4], x[4];
        if (ts == r->tb)
            memcpy(y, r->yb, sizeof y);
        else if ((st = polish_to(r, ts, y)) != SS_OK)
            return st;
        ss_smooth_from_rotating(r->p, ts, y, x);
        sample_taken(r, ts);
        r->stats->samples++;
        st = r->o->on_sample(ts, x, classify_y(r, y), r->o->ctx);
        if (st != 0) {
            *by_callback = 1;
            sp->t = ts;
            memcpy(sp->x, x, sizeof sp->x);
            return st;
        }
    }
}

/* ---- Validation and set-up ------------------------------------------------- */

static int check_inputs(const ss_params *p, double t0, const double x0[4],
                        double t_end, const ss_smooth_options *o,
                        ss_error *err)
{
    if (!p || !x0)
        return ss_error_set(err, SS_EINVAL, "smooth run: NULL parameters "
                                            "or initial state");
    int st = ss_params_check(p, err);
    if (st != SS_OK)
        return st;
    if (!finite4(x0))
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: initial state is not finite");
    if (!isfinite(t0) || !isfinite(t_end) || t_end < t0)
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: need finite t0 <= t_end (t0 = %g, "
                            "t_end = %g)",
                            t0, t_end);
    /* Below 1e-15 the error estimate is rounding noise: GSL then accepts
     * steps whose estimate happens to round to zero, and the tolerance is
     * silently not met, so refuse it. */
    if (!(o->rtol == 0 || (o->rtol >= 1e-15 && o->rtol < 1)) ||
        !(o->atol >= 0) || !isfinite(o->atol) ||
        (o->rtol == 0 && o->atol == 0))
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: tolerances rtol = %g, atol = %g: "
                            "need rtol = 0 or 1e-15 <= rtol < 1, finite "
                            "atol >= 0, not both zero",
                            o->rtol, o->atol);
    if (!(o->h0 >= 0) || !isfinite(o->h0) || !(o->hmin >= 0) ||
        !isfinite(o->hmin) || !(o->hmax >= 0) || !isfinite(o->hmax))
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: h0 = %g, hmin = %g, hmax = %g must "
                            "be finite and non-negative",
                            o->h0, o->hmin, o->hmax);
    if (o->hmax > 0 && o->hmin > o->hmax)
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: hmin = %g exceeds hmax = %g", o->hmin,
                            o->hmax);
    if (!(o->dt_out >= 0) || !isfinite(o->dt_out))
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: dt_out = %g must be finite and "
                            "non-negative",
                            o->dt_out);
    if (!(o->eps_stick == SS_SMOOTH_EPS_STICK_AUTO ||
          (o->eps_stick >= 0 && isfinite(o->eps_stick))))
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: eps_stick = %g must be >= 0 or "
                            "SS_SMOOTH_EPS_STICK_AUTO",
                            o->eps_stick);
    if (!(o->event_rtol >= 1e-15 && o->event_rtol <= 1e-3))
        return ss_error_set(err, SS_EINVAL,
                            "smooth run: event_rtol = %g must lie in "
                            "[1e-15, 1e-3]",
                            o->event_rtol);
    const char *names[2] = {o->stepper, o->polisher};
    const char *what[2] = {"stepper", "polishing stepper"};
    for (int i = 0; i < 2; i++)
        if (names[i] && !ss_smooth_stepper_find(names[i]))
            return ss_error_set(err, SS_EINVAL,
                                "smooth run: unknown %s '%s' (known: rk2 rk4 "
                                "rkf45 rkck rk8pd rk1imp rk2imp rk4imp bsimp "
                                "msadams msbdf)",
                                what[i], names[i]);
    return SS_OK;
}

/* Starting step (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.4):
 * h0 = 0.01 |y| / |f| in the error norm, refined by the size of f' so that
 * the local error of an order-q method is about the tolerance. */
static int initial_step(run *r, const double y[4], int order, double *h)
{
    const ss_smooth_options *o = r->o;
    double f0[4], f1[4], y1[4], d0 = 0, d1 = 0, d2 = 0;
    int st = aux_rhs(r, y, f0, r->t0);
    if (st != SS_OK)
        return st;
    for (int i = 0; i < 4; i++) {
        double sc = o->atol + o->rtol * fabs(y[i]);
        d0 += (y[i] / sc) * (y[i] / sc);
        d1 += (f0[i] / sc) * (f0[i] / sc);
    }
    d0 = sqrt(d0 / 4);
    d1 = sqrt(d1 / 4);
    double ha = d0 < 1e-5 || d1 < 1e-5 ? 1e-6 : 0.01 * d0 / d1;
    for (int i = 0; i < 4; i++)
        y1[i] = y[i] + ha * f0[i];
    if ((st = aux_rhs(r, y1, f1, r->t0 + ha)) != SS_OK)
        return st;
    for (int i = 0; i < 4; i++) {
        double sc = o->atol + o->rtol * fabs(y[i]);
        double e = (f1[i] - f0[i]) / sc;
        d2 += e * e;
    }
    d2 = sqrt(d2 / 4) / ha;
    double m = d1 > d2 ? d1 : d2;
    double hb = m <= 1e-15 ? fmax(1e-6, ha * 1e-3)
                           : ss__pm_exp(ss__pm_log(0.01 / m) / (order + 1));
    double hh = fmin(100 * ha, hb);
    if (o->h0 > 0)
        hh = o->h0;
    if (o->hmax > 0 && hh > o->hmax)
        hh = o->hmax;
    if (hh > r->t_end - r->t0)
        hh = r->t_end - r->t0;
    *h = hh;
    return SS_OK;
}

/* ---- Stiffness test (stepper "auto") ------------------------------------ */

/* rk8pd's stability interval on the negative real axis is about 5.2
 * (measured: on y' = -1e4 (y - 1) at 1e-8 its steps settle at h lambda =
 * 5.2).  Hairer's test (Hairer & Wanner, Solving ODEs II, sec. IV.2, as in
 * DOP853): a step with h |lambda| above STIFF_HL is limited by stability,
 * not by accuracy (an accurate order-8 step resolves |lambda| h < 1 at
 * most); STIFF_STEPS such steps with fewer than NONSTIFF_RESET others
 * between them make the problem stiff.  |lambda| is the spectral radius of
 * the analytic Jacobian by power iteration: one 4x4 product a step, the
 * vector kept between steps (the Jacobian changes slowly; on a complex
 * dominant pair the ratio stays within a factor of |lambda|).
 *
 * Stiff is not enough: the problem of Table 2 is stiff in quasi-stick
 * (|lambda| = W F'(0) / J_B = 174 /s), but there bsimp's steps are only
 * some 50 of rk8pd's stable ones and cost some 20 times as much (measured:
 * a switched run took 1.2 times rk8pd's time).  So the switch also needs
 * the stiffness ratio (stiffness_ratio: the fast decaying |lambda| over
 * the slow modes') above STIFF_RATIO: 200 and 119 for Table 2 and the
 * slip-stick case, 9e6 and 2e6 for J_B = 0.01 and W = 1e9.  A run that is
 * stiff at its start (ratio and h0 |J| > STIFF_HL) begins implicit.
 *
 * The way back compares costs, as LSODA does, once
 * the implicit stepper has had MIN_IMP_STEPS steps to reach its
 * accuracy-limited step h_i: rk8pd would take min(h_i, h_e) with h_e =
 * 0.8 * 5.2 / |lambda| (its accuracy limit taken as h_i, a lower order
 * method's), at 13 evaluations; bsimp takes h_i at C_i, its mean
 * evaluations a step since the switch (right-hand sides + 2 a Jacobian,
 * which brings a decomposition).  Back when 13 / min(h_i, h_e) is below
 * C_i / h_i / COST_MARGIN on BACK_STEPS steps in a row (J_B = 0.01: in
 * each slip, where |lambda| falls to 0.01 of its stick value).  The least
 * C_i / h_i of that stint's stiff steps (h_i > h_e) is kept: the next
 * switch to implicit needs the stability-limited explicit cost, 13
 * |lambda| / (0.8 * 5.2) a second, to exceed it COST_MARGIN_FWD times. */
#define STIFF_HL 4.0
#define STIFF_STEPS 15
#define NONSTIFF_RESET 6
#define RK8PD_STABLE_HL 5.2
#define RK8PD_STAGES 13.0
#define COST_MARGIN 1.5
/* Reversals: hysteresis in units of the resolution of theta_dot. */
#define HYST_TOLS 2.0
#define MIN_IMP_STEPS 5
#define COST_MARGIN_FWD 2.0
#define STIFF_RATIO 1e4
#define RHO_EVERY 4
#define BACK_STEPS 3
/* In implicit mode the polisher is still rk8pd on a step of h |lambda| up
 * to this: some 25 of its stable steps, against bsimp's hundreds of
 * evaluations a step (Table 2's quasi-stick, h |lambda| ~ 300). */
#define POLISH_EXPLICIT_HL 100.0

static double power_step(run *r, const double y[4])
{
    double J[16], w[4], n = 0, m = 0;
    ss_smooth_rotating_jacobian(r->p, y, J);
    for (int i = 0; i < 4; i++) {
        w[i] = J[4 * i] * r->pv[0] + J[4 * i + 1] * r->pv[1] +
               J[4 * i + 2] * r->pv[2] + J[4 * i + 3] * r->pv[3];
        n += w[i] * w[i];
        m += r->pv[i] * r->pv[i];
    }
    n = sqrt(n);
    double rho = n / sqrt(m);
    if (!(n > 0) || !isfinite(n)) { /* restart from a generic vector */
        r->pv[0] = 0.5, r->pv[1] = -0.5, r->pv[2] = 0.5, r->pv[3] = 0.5;
        return isfinite(rho) ? rho : 0.0;
    }
    for (int i = 0; i < 4; i++)
        r->pv[i] = w[i] / n;
    return rho;
}

/* Stiffness ratio at y: the decaying real eigenvalue lambda_1 of the
 * Jacobian nearest -rho (rho from the power iteration) over the largest
 * modulus of the other three.  Only where the ratio is large can an
 * implicit step be much longer than rk8pd's stable one: it must follow the
 * slow modes.  Table 2 at rest: 174 / 0.86 = 200; kappa_p = 50,
 * kappa_i = 750: 119; J_B = 0.01: 9e6; W = 1e9: 2e6 (and there bsimp's
 * steps are 1e4 to 1e6 of rk8pd's).  From the characteristic polynomial
 * (principal minors), not LAPACK: dgeev took as long as ten rk8pd steps.
 * lambda_1 by Newton from -rho; the other three are the roots of the
 * deflated cubic mu^3 + b2 mu^2 + b1 mu + b0, whose largest modulus lies
 * within a factor 2 of max(|b2|, |b1|^(1/2), |b0|^(1/3)) (Fujiwara's
 * bound and the Vieta relations).  0 when no such real root exists. */
static double det3(const double J[16], int i, int j, int k)
{
#define A(a, b) J[4 * (a) + (b)]
    return A(i, i) * (A(j, j) * A(k, k) - A(j, k) * A(k, j))
           - A(i, j) * (A(j, i) * A(k, k) - A(j, k) * A(k, i))
           + A(i, k) * (A(j, i) * A(k, j) - A(j, j) * A(k, i));
}

static double stiffness_ratio(const run *r, const double y[4], double rho)
{
    double J[16];
    ss_smooth_rotating_jacobian(r->p, y, J);
    double e1 = 0, e2 = 0, e3 = 0, e4 = 0;
    for (int i = 0; i < 4; i++) {
        e1 += A(i, i);
        for (int j = i + 1; j < 4; j++) {
            e2 += A(i, i) * A(j, j) - A(i, j) * A(j, i);
            for (int k = j + 1; k < 4; k++)
                e3 += det3(J, i, j, k);
        }
    }
    /* det by expansion along the first row */
    static const int rest[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
    for (int c = 0; c < 4; c++) {
        const int *m = rest[c];
        double minor = 0;
        for (int q = 0; q < 3; q++) {
            int c1 = m[(q + 1) % 3], c2 = m[(q + 2) % 3];
            minor += A(1, m[q]) * (A(2, c1) * A(3, c2) - A(2, c2) * A(3, c1));
        }
        e4 += (c % 2 ? -1 : 1) * A(0, c) * minor;
    }
#undef A
    /* mu^4 + a3 mu^3 + a2 mu^2 + a1 mu + a0 */
    double a3 = -e1, a2 = e2, a1 = -e3, a0 = e4, l = -rho;
    if (!(rho > 0))
        return 0;
    for (int it = 0; it < 30; it++) {
        double pv = (((l + a3) * l + a2) * l + a1) * l + a0;
        double dp = ((4 * l + 3 * a3) * l + 2 * a2) * l + a1;
        if (!(dp != 0) || !isfinite(pv))
            return 0;
        double dl = pv / dp;
        l -= dl;
        if (fabs(dl) <= 1e-14 * fabs(l))
            break;
    }
    if (!(l < 0) || !(fabs(l) > 0.5 * rho))
        return 0; /* not the dominant decaying root */
    double b2 = a3 + l, b1 = a2 + l * b2, b0 = a1 + l * b1;
    double slow = fmax(fabs(b2), fmax(sqrt(fabs(b1)), cbrt(fabs(b0))));
    return slow > 0 ? -l / slow : INFINITY;
}

/* |lambda| at the start: a few power steps from the generic vector. */
static double start_rho(run *r, const double y[4])
{
    for (int i = 0; i < 8; i++)
        r->rho = power_step(r, y);
    return r->rho;
}

static double cost_count(const run *r)
{
    return (double)r->stats->rhs_evals + 2.0 * (double)r->stats->jac_evals;
}

/* After an accepted step of length hs ending at y, with h_next the step
 * the stepper proposes next: update the test and return 1 when the run
 * should change mode. */
static int stiffness_test(run *r, double hs, double h_next, const double y[4])
{
    /* explicit: |lambda| every RHO_EVERY steps (each costs a Jacobian, a
     * twentieth of an rk8pd step; it changes slowly), h |lambda| each */
    if (r->implicit || r->tick++ % RHO_EVERY == 0 || !(r->rho > 0))
        r->rho = power_step(r, y);
    double rho = r->rho;
    if (!r->implicit) {
        if (hs * rho > STIFF_HL) {
            r->n_nonstiff = 0;
            if (++r->n_stiff >= STIFF_STEPS &&
                RK8PD_STAGES * rho / (0.8 * RK8PD_STABLE_HL) >
                    COST_MARGIN_FWD * r->imp_rate &&
                rho > 2 * r->rho_ratio_checked) {
                if (stiffness_ratio(r, y, rho) > STIFF_RATIO)
                    return 1;
                /* not stiff enough to pay: ask again only when |lambda|
                 * has doubled (dgeev costs as much as 10 steps) */
                r->rho_ratio_checked = rho;
            }
        } else if (++r->n_nonstiff >= NONSTIFF_RESET)
            r->n_stiff = 0;
        return 0;
    }
    if (++r->imp_steps < MIN_IMP_STEPS)
        return 0;
    double c_i = (cost_count(r) - r->imp_cost0) / (double)r->imp_steps;
    double h_e = rho > 0 ? 0.8 * RK8PD_STABLE_HL / rho : INFINITY;
    double h_i = fmax(h_next, hs);
    if (h_i > h_e && (r->imp_rate_new || c_i / h_i < r->imp_rate)) {
        r->imp_rate = c_i / h_i; /* stiff here: the rate that counts */
        r->imp_rate_new = 0;
    }
    if (RK8PD_STAGES / fmin(h_i, h_e) * COST_MARGIN < c_i / h_i) {
        if (++r->n_back >= BACK_STEPS)
            return 1;
    } else
        r->n_back = 0;
    return 0;
}

/* Change mode: the other driver, reset (msbdf-like steppers keep a
 * history), the step size carried over (clipped to the explicit
 * stability interval when going back), the counters cleared. */
static int switch_mode(run *r, double *h, const double y[4])
{
    const ss_smooth_options *o = r->o;
    if (!r->implicit && !r->dimp) {
        const ss_smooth_stepper *si =
            ss_smooth_stepper_find(SS_SMOOTH_AUTO_IMPLICIT);
        const ss_smooth_stepper *sp =
            ss_smooth_stepper_find(o->polisher ? o->polisher
                                   : SS_SMOOTH_DEFAULT_POLISHER_IMPLICIT);
        r->dimp = ss__driver_alloc_y_new(&r->smain, *si->type, *h, o->atol,
                                         o->rtol);
        r->dpol_imp = ss__driver_alloc_y_new(
            &r->saux, *sp->type, *h, o->atol * 0.01,
            fmax(o->rtol * 0.01, 1e-14));
        if (!r->dimp || !r->dpol_imp)
            return ss_error_set(r->err, SS_ENOMEM,
                                "smooth run: cannot allocate the implicit "
                                "driver");
    }
    r->implicit = !r->implicit;
    if (r->implicit) {
        r->stats->to_implicit++;
        gsl_odeiv2_driver_reset(r->dimp);
        r->dpol = r->dpol_imp;
    } else {
        r->stats->to_explicit++;
        gsl_odeiv2_driver_reset(r->dmain);
        double rho = power_step(r, y);
        if (rho > 0 && *h * rho > 0.8 * RK8PD_STABLE_HL)
            *h = 0.8 * RK8PD_STABLE_HL / rho;
        r->dpol = r->dpol_exp;
    }
    r->n_stiff = r->n_nonstiff = r->n_back = 0;
    r->imp_steps = 0;
    r->imp_cost0 = cost_count(r);
    r->imp_rate_new = 1;
    return SS_OK;
}

/* ---- The run --------------------------------------------------------------- */

int ss_smooth_run(const ss_params *p, double t0, const double x0[4],
                  double t_end, const ss_smooth_options *opt,
                  ss_smooth_result *result, ss_error *err)
{
    ss_smooth_options defaults;
    ss_smooth_result res;
    run r;
    int st;
    memset(&res, 0, sizeof res);
    memset(&r, 0, sizeof r);
    if (!opt) {
        ss_smooth_options_default(&defaults);
        opt = &defaults;
    }
    if ((st = check_inputs(p, t0, x0, t_end, opt, err)) != SS_OK) {
        if (result)
            *result = res;
        return st;
    }

    r.p = p;
    r.o = opt;
    r.stats = &res.stats;
    r.err = err;
    r.t0 = t0;
    r.t_end = t_end;
    r.cmain = (counted){p, &res.stats.rhs_evals, &res.stats.jac_evals, 0};
    r.caux = (counted){p, &res.stats.aux_rhs_evals, &res.stats.aux_jac_evals,
                       0};
    r.smain = (gsl_odeiv2_system){counted_f, counted_j, 4, &r.cmain};
    r.saux = (gsl_odeiv2_system){counted_f, counted_j, 4, &r.caux};

    /* Quasi-stick threshold. */
    r.eps = opt->eps_stick;
    if (r.eps == SS_SMOOTH_EPS_STICK_AUTO &&
        ss_smooth_friction_peak(p, &r.eps, NULL, NULL) != SS_OK)
        r.eps = SS_SMOOTH_EPS_STICK_FALLBACK;
    if (r.eps > 0 && opt->report_reversals) {
        r.levels[0] = r.eps;
        r.levels[1] = 0.0;
        r.levels[2] = -r.eps;
        r.nlevels = 3;
    } else if (r.eps > 0) {
        r.levels[0] = r.eps;
        r.levels[1] = -r.eps;
        r.nlevels = 2;
    } else {
        r.levels[0] = 0.0;
        r.nlevels = 1;
    }
    res.eps_stick = r.eps;

    double t = t0, y[4], h = 0;
    ss_smooth_to_rotating(p, t0, x0, y);
    ss_phase_kind phase = classify_y(&r, y);
    r.phase = phase;
    /* theta_dot = q' + Omega_0 is resolved to about atol + rtol |q'| a
     * step; HYST_TOLS times that separates a reversal from noise. */
    r.hyst = HYST_TOLS * (opt->atol + opt->rtol * fabs(p->Omega_0));
    r.rev_armed = fabs(theta_dot(&r, y)) >= r.hyst;
    res.t = t0;
    memcpy(res.x, x0, sizeof res.x);
    res.phase = phase;

    const ss_smooth_stepper *sm =
        ss_smooth_stepper_find(opt->stepper ? opt->stepper
                                            : SS_SMOOTH_DEFAULT_STEPPER);
    const char *pname = opt->polisher;
    if (!pname)
        pname = sm->flags & SS_SMOOTH_IMPLICIT
                    ? SS_SMOOTH_DEFAULT_POLISHER_IMPLICIT
                    : SS_SMOOTH_DEFAULT_POLISHER;
    const ss_smooth_stepper *sp = ss_smooth_stepper_find(pname);
    stop_point stop = {0};
    int stopped = 0;

    if (t_end == t0) {
        if (opt->on_sample) {
            res.stats.samples++;
            st = opt->on_sample(t0, x0, phase, opt->ctx);
        }
        goto done;
    }
    if ((st = initial_step(&r, y, sm->order, &h)) != SS_OK)
        goto done;
    r.dmain = ss__driver_alloc_y_new(&r.smain, *sm->type, h, opt->atol,
                                     opt->rtol);
    double rtol_p = fmax(opt->rtol * 0.01, 1e-14), atol_p = opt->atol * 0.01;
    r.dpol = ss__driver_alloc_y_new(&r.saux, *sp->type, h, atol_p, rtol_p);
    r.root = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!r.dmain || !r.dpol || !r.root) {
        st = ss_error_set(err, SS_ENOMEM,
                          "smooth run: cannot allocate the GSL driver, "
                          "polisher or root solver");
        goto done;
    }

    /* The first sample, at t0. */
    r.ta = r.tb = t0;
    memcpy(r.ya, y, sizeof y);
    memcpy(r.yb, y, sizeof y);
    if (opt->on_sample) {
        res.stats.samples++;
        r.k_next = 1;
        if ((st = opt->on_sample(t0, x0, phase, opt->ctx)) != 0) {
            stop.t = t0;
            memcpy(stop.x, x0, sizeof stop.x);
            stopped = 1;
            goto done;
        }
    }
    if (opt->on_event && (st = aux_rhs(&r, y, r.fb, t0)) != SS_OK)
        goto done;

    gsl_odeiv2_driver *d = r.dmain;
    int autom = (sm->flags & SS_SMOOTH_AUTO) != 0;
    unsigned long rejected_before = 0; /* by drivers since reset */
    r.dpol_exp = r.dpol;
    r.pv[0] = r.pv[1] = r.pv[2] = r.pv[3] = 0.5;
    /* Stiff from the start (J_B = 0.01 or W = 1e9 from rest): implicit at
     * once, not after STIFF_STEPS steps at rk8pd's stability limit and
     * their noise; the cost test takes it back if that was wrong. */
    if (autom && h * jacobian_norm(&r, y) > STIFF_HL &&
        stiffness_ratio(&r, y, start_rho(&r, y)) > STIFF_RATIO) {
        if ((st = switch_mode(&r, &h, y)) != SS_OK)
            goto done;
        d = r.dimp;
    }
    while (t < t_end) {
        if (opt->stop && *opt->stop) {
            st = ss_error_set(err, SS_EINTERRUPT,
                              "smooth run interrupted at t = %.17g", t);
            goto done;
        }
        if (opt->on_progress && res.stats.steps > 0 &&
            res.stats.steps % (opt->progress_steps ? opt->progress_steps
                                                   : 256) == 0 &&
            (st = opt->on_progress(t, t_end, &res.stats, opt->ctx)) != 0) {
            stop.t = t;
            ss_smooth_from_rotating(p, t, y, stop.x);
            stopped = 1;
            goto done;
        }
        if (opt->max_steps && res.stats.steps >= opt->max_steps) {
            st = ss_error_set(err, SS_EMAXITER,
                              "smooth run: %lu steps reached at t = %.17g",
                              opt->max_steps, t);
            goto done;
        }
        if (opt->hmax > 0 && h > opt->hmax)
            h = opt->hmax;
        r.ta = t;
        memcpy(r.ya, y, sizeof y);
        memcpy(r.fa, r.fb, sizeof r.fb);
        int gst = ss__evolve_apply(d->e, d->c, d->s, &r.smain, &t, t_end,
                                   &h, y);
        res.stats.rejected = rejected_before + d->e->failed_steps;
        res.h = h;
        if (gst == GSL_SUCCESS && !finite4(y)) {
            r.cmain.nonfinite = 1;
            gst = GSL_EBADFUNC;
        }
        if (gst != GSL_SUCCESS) {
            st = gsl_failure(&r, gst, &r.cmain, "smooth run", r.ta, h);
            t = r.ta;
            memcpy(y, r.ya, sizeof y);
            goto done;
        }
        res.stats.steps++;
        res.stats.implicit_steps += (unsigned long)r.implicit;
        if (opt->hmin > 0 && t - r.ta < opt->hmin && t < t_end) {
            st = ss_error_set(err, SS_ESTEP,
                              "smooth run: step %g from t = %.17g is below "
                              "hmin = %g",
                              t - r.ta, r.ta, opt->hmin);
            t = r.ta;
            memcpy(y, r.ya, sizeof y);
            goto done;
        }
        r.tb = t;
        memcpy(r.yb, y, sizeof y);
        if (opt->dt_out == 0)
            r.k_next = 0; /* the step end is due */
        if (!opt->on_event && !opt->on_sample)
            goto step_done;
        anchors_reset(&r);
        if (autom && r.implicit) /* rk8pd where it is stable enough */
            r.dpol = (t - r.ta) * r.rho <= POLISH_EXPLICIT_HL ? r.dpol_exp
                                                               : r.dpol_imp;
        ss_smooth_event evs[MAX_STEP_EVENTS];
        int nev = 0;
        if (opt->on_event) {
            if ((st = aux_rhs(&r, y, r.fb, t)) != SS_OK ||
                (st = find_events(&r, evs, &nev)) != SS_OK) {
                t = r.ta;
                memcpy(y, r.ya, sizeof y);
                goto done;
            }
        }
        if ((st = deliver(&r, evs, nev, &phase, &stop, &stopped)) != SS_OK) {
            if (!stopped) { /* re-integration failed: back to the start */
                t = r.ta;
                memcpy(y, r.ya, sizeof y);
            }
            goto done;
        }
    step_done:
        if (autom && t < t_end && stiffness_test(&r, t - r.ta, h, y)) {
            if ((st = switch_mode(&r, &h, y)) != SS_OK)
                goto done;
            /* the next driver starts its count from zero */
            rejected_before = res.stats.rejected;
            d = r.implicit ? r.dimp : r.dmain;
        }
    }
    st = SS_OK;

done:
    if (stopped) {
        res.t = stop.t;
        memcpy(res.x, stop.x, sizeof res.x);
    } else if (res.stats.steps == 0 || t == t0) {
        res.t = t0; /* no step taken: x0 itself, not its round trip */
        memcpy(res.x, x0, sizeof res.x);
    } else {
        res.t = t;
        ss_smooth_from_rotating(p, t, y, res.x);
    }
    res.phase = ss_smooth_classify(res.x, r.eps);
    if (result)
        *result = res;
    if (r.root)
        gsl_root_fsolver_free(r.root);
    if (r.dpol_exp)
        gsl_odeiv2_driver_free(r.dpol_exp);
    else if (r.dpol)
        gsl_odeiv2_driver_free(r.dpol);
    if (r.dpol_imp)
        gsl_odeiv2_driver_free(r.dpol_imp);
    if (r.dimp)
        gsl_odeiv2_driver_free(r.dimp);
    if (r.dmain)
        gsl_odeiv2_driver_free(r.dmain);
    return st;
}
