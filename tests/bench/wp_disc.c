/* tests/bench/wp_disc.c: numerical integration of the discontinuous model
 * with event location, for the work-precision benchmark (wp_disc.h). */
#include "wp_disc.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>
#include <stickslip/smooth.h>   /* the stepper table: name -> type, order */

#define CASCADE_MAX 16          /* zero-length phases in a row */
#define ROOT_MAX_ITER 200
#define POLISH_MAX_STEPS 100000UL
#define START_PROBES 60         /* halvings towards a phase start */
#define MULTISTEP_POLISHER "rk4imp"

/* ---- the phase systems ------------------------------------------------ */

typedef struct counted {
    const ss_params *p;
    const int *mode;             /* -1 slip-, 0 stick, +1 slip+ */
    unsigned long *rhs, *jac;
    int nonfinite;
} counted;

static int finite4(const double v[4])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2])
           && isfinite(v[3]);
}

/* Rotating frame, eqs. (1)-(4): slip with F = C_f sigma; stick with theta
 * frozen (q'' = 0 and q' = -Omega_0 from the phase start). */
static void field(const ss_params *p, int mode, const double y[4],
                  double f[4])
{
    double u = p->k * (y[0] - y[2]) + p->beta_v * (y[1] - y[3]);
    f[0] = y[1];
    f[1] = -(p->kappa_p * y[1] + p->kappa_i * y[0] + u) / p->J_T;
    f[2] = y[3];
    f[3] = mode ? (u - p->W * p->C_f * mode) / p->J_B : 0.0;
}

static int counted_f(double t, const double y[], double f[], void *vc)
{
    counted *c = vc;
    (void)t;
    ++*c->rhs;
    field(c->p, *c->mode, y, f);
    if (!finite4(y) || !finite4(f)) {
        c->nonfinite = 1;
        return GSL_EBADFUNC;
    }
    return GSL_SUCCESS;
}

static int counted_j(double t, const double y[], double *J, double dfdt[],
                     void *vc)
{
    counted *c = vc;
    const ss_params *p = c->p;
    (void)t;
    (void)y;
    ++*c->jac;
    const double JT = p->J_T, JB = p->J_B;
    const double row1[4] = {-(p->kappa_i + p->k) / JT,
                            -(p->kappa_p + p->beta_v) / JT, p->k / JT,
                            p->beta_v / JT};
    memset(J, 0, 16 * sizeof *J);
    J[1] = 1;
    memcpy(J + 4, row1, sizeof row1);
    J[11] = 1;
    if (*c->mode) {
        J[12] = p->k / JB;
        J[13] = p->beta_v / JB;
        J[14] = -p->k / JB;
        J[15] = -p->beta_v / JB;
    }
    dfdt[0] = dfdt[1] = dfdt[2] = dfdt[3] = 0;
    return GSL_SUCCESS;
}

/* ---- the run ------------------------------------------------------------ */

typedef struct wrun {
    const ss_params *p;
    const wpd_options *o;
    wpd_stats *st;
    ss_error *err;
    int mode;
    counted cm, ca;
    gsl_odeiv2_system sm, sa;
    gsl_odeiv2_driver *dm, *dp;
    gsl_root_fsolver *root;
    int order;
    double ta, tb, ya[4], yb[4], fa[4], fb[4];
    int which, search_status;
} wrun;

static int gsl_failure(wrun *r, int gst, const counted *c, const char *what,
                       double t, double h)
{
    if (c->nonfinite || gst == GSL_EBADFUNC)
        return ss_error_set(r->err, SS_ENUMERIC, "%s: non-finite state at "
                            "t = %.17g (step %g)", what, t, h);
    if (gst == GSL_ENOMEM)
        return ss_error_set(r->err, SS_ENOMEM, "%s: out of memory", what);
    if (gst == GSL_FAILURE || gst == GSL_ETOL)
        return ss_error_set(r->err, SS_ESTEP, "%s: step size underflow at "
                            "t = %.17g (step %g)", what, t, h);
    return ss_error_set(r->err, SS_EGSL, "%s: GSL failed at t = %.17g: %s",
                        what, t, gsl_strerror(gst));
}

/* State at t in [ta, tb] re-integrated from the step start. */
static int polish_to(wrun *r, double t, double y[4])
{
    memcpy(y, r->ya, 4 * sizeof *y);
    if (t == r->ta)
        return SS_OK;
    if (t == r->tb) {
        memcpy(y, r->yb, 4 * sizeof *y);
        return SS_OK;
    }
    gsl_odeiv2_driver *d = r->dp;
    int gst = gsl_odeiv2_driver_reset_hstart(d, t - r->ta);
    if (gst != GSL_SUCCESS)
        return gsl_failure(r, gst, &r->ca, "re-integration", r->ta, t - r->ta);
    double tt = r->ta;
    unsigned long n = 0;
    while (tt < t) {
        gst = gsl_odeiv2_evolve_apply(d->e, d->c, d->s, &r->sa, &tt, t,
                                      &d->h, y);
        if (gst == GSL_SUCCESS && !finite4(y))
            r->ca.nonfinite = 1, gst = GSL_EBADFUNC;
        if (gst != GSL_SUCCESS)
            return gsl_failure(r, gst, &r->ca, "re-integration", tt, d->h);
        if (++n > POLISH_MAX_STEPS)
            return ss_error_set(r->err, SS_EMAXITER, "re-integration to "
                                "t = %.17g took more than %lu steps", t,
                                POLISH_MAX_STEPS);
    }
    return SS_OK;
}

static int nfunctions(int mode) { return mode ? 1 : 2; }

/* Event function `which` of the phase and its time derivative (f = y'):
 * slip sigma theta_dot; stick W S_f - u (which 0) and W S_f + u (1). */
static void event_g(const wrun *r, int which, const double y[4],
                    const double f[4], double *g, double *dg)
{
    const ss_params *p = r->p;
    if (r->mode) {
        *g = r->mode * (y[3] + p->Omega_0);
        *dg = f ? r->mode * f[3] : 0;
        return;
    }
    double u = p->k * (y[0] - y[2]) + p->beta_v * (y[1] - y[3]);
    double du = f ? p->k * (f[0] - f[2]) + p->beta_v * (f[1] - f[3]) : 0;
    double s = which == 0 ? -1 : 1;
    *g = p->W * p->S_f + s * u;
    *dg = s * du;
}

static double root_fn(double t, void *vr)
{
    wrun *r = vr;
    double y[4], g, dg;
    r->st->event_evals++;
    int st = polish_to(r, t, y);
    if (st != SS_OK) {
        r->search_status = st;
        return NAN;
    }
    event_g(r, r->which, y, NULL, &g, &dg);
    return g;
}

/* Brent's method on [tl, tr] (g(tl) > 0 >= g(tr)): the root estimate. */
static int brent(wrun *r, double tl, double tr, double *te)
{
    gsl_function F = {root_fn, r};
    r->search_status = SS_OK;
    int gst = gsl_root_fsolver_set(r->root, &F, tl, tr);
    for (int it = 0; gst == GSL_SUCCESS; it++) {
        if (it >= ROOT_MAX_ITER)
            return ss_error_set(r->err, SS_EMAXITER, "event search in "
                                "[%.17g, %.17g] did not converge", tl, tr);
        gst = gsl_root_fsolver_iterate(r->root);
        r->st->root_iters++;
        if (gst != GSL_SUCCESS)
            break;
        double lo = gsl_root_fsolver_x_lower(r->root);
        double hi = gsl_root_fsolver_x_upper(r->root);
        if (hi - lo <= r->o->event_rtol * (fabs(hi) + 1))
            break;
    }
    if (r->search_status != SS_OK)
        return r->search_status;
    if (gst != GSL_SUCCESS)
        return ss_error_set(r->err, SS_EGSL, "event search in [%.17g, "
                            "%.17g]: %s", tl, tr, gsl_strerror(gst));
    *te = gsl_root_fsolver_root(r->root);
    return SS_OK;
}

/* Minimum of the cubic Hermite interpolant of g on the step, if it lies
 * inside and at or below zero: its time, else NAN. */
static double hermite_dip(double ta, double h, double ga, double dga,
                          double gb, double dgb)
{
    double ha = h * dga, hb = h * dgb;
    double a2 = 6 * ga + 3 * ha - 6 * gb + 3 * hb;
    double a1 = -6 * ga - 4 * ha + 6 * gb - 2 * hb;
    double a0 = ha, roots[2];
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
        double H = (2 * s3 - 3 * s2 + 1) * ga + (s3 - 2 * s2 + s) * ha
                   + (-2 * s3 + 3 * s2) * gb + (s3 - s2) * hb;
        if (H <= 0)
            return ta + s * h;
    }
    return NAN;
}

/* The first event in the accepted step, if any: *found, *te. */
static int step_event(wrun *r, int at_start, int *found, double *te)
{
    *found = 0;
    double h = r->tb - r->ta;
    for (int w = 0; w < nfunctions(r->mode); w++) {
        double ga, dga, gb, dgb, tr = NAN;
        event_g(r, w, r->ya, r->fa, &ga, &dga);
        event_g(r, w, r->yb, r->fb, &gb, &dgb);
        r->st->event_evals += 2;
        r->which = w;
        if (gb <= 0) {
            tr = r->tb;
        } else {
            double tm = hermite_dip(r->ta, h, ga > 0 ? ga : 0, dga, gb, dgb);
            if (isnan(tm))
                continue;
            double ym[4], gm, dgm;
            int st = polish_to(r, tm, ym);
            if (st != SS_OK)
                return st;
            r->st->event_evals++;
            event_g(r, w, ym, NULL, &gm, &dgm);
            if (gm > 0)
                continue;       /* the interpolant was wrong */
            tr = tm;
        }
        double tl = r->ta;
        if (!(ga > 0) && at_start) {
            /* Root excluded at the phase start: move off it. */
            double d = tr - r->ta;
            int k;
            for (k = 0; k < START_PROBES; k++) {
                d *= 0.5;
                double yq[4], gq, dq;
                int st = polish_to(r, r->ta + d, yq);
                if (st != SS_OK)
                    return st;
                r->st->event_evals++;
                event_g(r, w, yq, NULL, &gq, &dq);
                if (gq > 0)
                    break;
            }
            if (k == START_PROBES) {   /* g <= 0 right after the start */
                *found = 1;
                *te = r->ta;
                return SS_OK;
            }
            tl = r->ta + d;
        }
        double t_root = tr;
        int st = brent(r, tl, tr, &t_root);
        if (st != SS_OK)
            return st;
        if (!*found || t_root < *te) {
            *found = 1;
            *te = t_root;
        }
    }
    return SS_OK;
}

static int rhs_aux(wrun *r, const double y[4], double f[4])
{
    int gst = counted_f(0, y, f, &r->ca);
    return gst == GSL_SUCCESS ? SS_OK
                              : gsl_failure(r, gst, &r->ca, "field", r->ta, 0);
}

/* Initial step (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.4). */
static int initial_step(wrun *r, double t, const double y[4], double t_end,
                        double *h)
{
    const wpd_options *o = r->o;
    double f0[4], f1[4], y1[4], d0 = 0, d1 = 0, d2 = 0;
    int st = rhs_aux(r, y, f0);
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
    if ((st = rhs_aux(r, y1, f1)) != SS_OK)
        return st;
    for (int i = 0; i < 4; i++) {
        double sc = o->atol + o->rtol * fabs(y[i]);
        double e = (f1[i] - f0[i]) / sc;
        d2 += e * e;
    }
    d2 = sqrt(d2 / 4) / ha;
    double m = fmax(d1, d2);
    double hb = m <= 1e-15 ? fmax(1e-6, ha * 1e-3)
                           : pow(0.01 / m, 1.0 / (r->order + 1));
    double hh = fmin(100 * ha, hb);
    if (o->hmax > 0 && hh > o->hmax)
        hh = o->hmax;
    if (hh > t_end - t)
        hh = t_end - t;
    *h = hh > 0 ? hh : 1e-6;
    return SS_OK;
}

static void to_absolute(const ss_params *p, int mode, double theta_a,
                        double t, const double y[4], double x[4])
{
    x[0] = p->Omega_0 * t + y[0];
    x[1] = p->Omega_0 + y[1];
    if (mode) {
        x[2] = p->Omega_0 * t + y[2];
        x[3] = p->Omega_0 + y[3];
    } else {
        x[2] = theta_a;
        x[3] = 0;
    }
}

static int sgn(double v) { return (v > 0) - (v < 0); }

static int check_inputs(const ss_params *p, const wpd_options *o, double t0,
                        const double x0[4], double t_end, size_t nts,
                        const double *ts, double (*xs)[4], ss_error *err)
{
    int st = ss_params_check(p, err);
    if (st != SS_OK)
        return st;
    if (!o || !ss_smooth_stepper_find(o->stepper))
        return ss_error_set(err, SS_EINVAL, "unknown stepper '%s'",
                            o && o->stepper ? o->stepper : "(null)");
    if (!(o->rtol > 0 && o->rtol < 1 && o->atol > 0 && isfinite(o->atol)
          && o->event_rtol >= 1e-16 && o->event_rtol < 1 && o->hmax >= 0))
        return ss_error_set(err, SS_EINVAL, "tolerances rtol = %g, atol = "
                            "%g, event_rtol = %g", o->rtol, o->atol,
                            o->event_rtol);
    if (!finite4(x0) || !isfinite(t0) || !isfinite(t_end) || t_end < t0)
        return ss_error_set(err, SS_EINVAL, "need finite x0 and t0 <= t_end");
    if (nts && (!ts || !xs))
        return ss_error_set(err, SS_EINVAL, "samples without storage");
    for (size_t i = 0; i < nts; i++)
        if (!(ts[i] > t0 && ts[i] <= t_end) || (i && ts[i] <= ts[i - 1]))
            return ss_error_set(err, SS_EINVAL, "sample times must increase "
                                "within (t0, t_end]");
    return SS_OK;
}

int wpd_simulate(const ss_params *p, const wpd_options *o, double t0,
                 const double x0[4], double t_end, wpd_event *events,
                 size_t max_events, size_t *n_events, double x_end[4],
                 const double *ts, size_t nts, double (*xs)[4],
                 wpd_stats *stats, ss_error *err)
{
    wpd_stats local;
    wrun r;
    size_t si = 0, nev = 0;
    memset(&r, 0, sizeof r);
    memset(&local, 0, sizeof local);
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    if (n_events)
        *n_events = 0;
    int st = check_inputs(p, o, t0, x0, t_end, nts, ts, xs, err);
    if (st != SS_OK)
        return st;
    gsl_error_handler_t *old = gsl_set_error_handler_off();

    const ss_smooth_stepper *sm = ss_smooth_stepper_find(o->stepper);
    const ss_smooth_stepper *sp =
        sm->flags & SS_SMOOTH_MULTISTEP
            ? ss_smooth_stepper_find(MULTISTEP_POLISHER) : sm;
    r.p = p;
    r.o = o;
    r.st = stats;
    r.err = err;
    r.order = sm->order;
    r.cm = (counted){p, &r.mode, &stats->rhs_evals, &stats->jac_evals, 0};
    r.ca = (counted){p, &r.mode, &stats->aux_rhs_evals, &stats->aux_jac_evals,
                     0};
    r.sm = (gsl_odeiv2_system){counted_f, counted_j, 4, &r.cm};
    r.sa = (gsl_odeiv2_system){counted_f, counted_j, 4, &r.ca};
    r.dm = gsl_odeiv2_driver_alloc_y_new(&r.sm, *sm->type, 1e-3, o->atol,
                                         o->rtol);
    r.dp = gsl_odeiv2_driver_alloc_y_new(&r.sa, *sp->type, 1e-3, o->atol,
                                         o->rtol);
    r.root = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!r.dm || !r.dp || !r.root) {
        st = ss_error_set(err, SS_ENOMEM, "cannot allocate GSL objects");
        goto done;
    }

    const double Om = p->Omega_0, WC = p->W * p->C_f, WS = p->W * p->S_f;
    double t = t0, y[4], theta_a = x0[2];
    int cascade = 0;
    unsigned long rej_base = 0;
    y[0] = x0[0] - Om * t0;
    y[1] = x0[1] - Om;
    y[2] = x0[2] - Om * t0;
    y[3] = x0[3] - Om;
    if (x0[3] != 0) {
        r.mode = sgn(x0[3]);
    } else {
        double u = ss_transmitted_torque(p, x0);
        r.mode = fabs(u) > WS ? sgn(u) : 0;
    }

    for (;;) {                          /* one phase per iteration */
        double t_start = t, h;
        if (r.mode == 0)
            y[3] = -Om;                 /* theta frozen at theta_a */
        while (si < nts && ts[si] <= t) /* samples at the phase start */
            to_absolute(p, r.mode, theta_a, ts[si], y, xs[si]), si++;
        if (!(t < t_end))
            break;
        if ((st = initial_step(&r, t, y, t_end, &h)) != SS_OK)
            goto done;
        rej_base = stats->rejected;
        if (gsl_odeiv2_driver_reset_hstart(r.dm, h) != GSL_SUCCESS) {
            st = ss_error_set(err, SS_EGSL, "cannot reset the stepper");
            goto done;
        }
        if ((st = rhs_aux(&r, y, r.fb)) != SS_OK)
            goto done;
        int found = 0;
        double te = t;
        while (t < t_end) {
            if (o->max_steps && stats->steps >= o->max_steps) {
                st = ss_error_set(err, SS_EMAXITER, "%lu steps reached at "
                                  "t = %.17g", o->max_steps, t);
                goto done;
            }
            gsl_odeiv2_driver *d = r.dm;
            r.ta = t;
            memcpy(r.ya, y, sizeof y);
            memcpy(r.fa, r.fb, sizeof r.fb);
            if (o->hmax > 0 && d->h > o->hmax)
                d->h = o->hmax;
            int gst = gsl_odeiv2_evolve_apply(d->e, d->c, d->s, &r.sm, &t,
                                              t_end, &d->h, y);
            stats->rejected = rej_base + d->e->failed_steps;
            if (gst == GSL_SUCCESS && !finite4(y))
                r.cm.nonfinite = 1, gst = GSL_EBADFUNC;
            if (gst != GSL_SUCCESS) {
                st = gsl_failure(&r, gst, &r.cm, "integration", r.ta, d->h);
                goto done;
            }
            stats->steps++;
            r.tb = t;
            memcpy(r.yb, y, sizeof y);
            if ((st = rhs_aux(&r, y, r.fb)) != SS_OK)
                goto done;
            if ((st = step_event(&r, r.ta == t_start, &found, &te)) != SS_OK)
                goto done;
            double t_last = found ? te : r.tb;
            while (si < nts && (found ? ts[si] < t_last : ts[si] <= t_last)) {
                double ys[4];
                if ((st = polish_to(&r, ts[si], ys)) != SS_OK)
                    goto done;
                to_absolute(p, r.mode, theta_a, ts[si], ys, xs[si]);
                si++;
            }
            if (found)
                break;
        }
        if (!found)
            break;

        /* Transition at te: theta_dot = 0 exactly, rules (12)-(17). */
        double ye[4], xe[4];
        if ((st = polish_to(&r, te, ye)) != SS_OK)
            goto done;
        ye[3] = -Om;
        int from = r.mode;
        to_absolute(p, 1, theta_a, te, ye, xe);
        if (from == 0)
            xe[2] = theta_a;
        xe[3] = 0;
        double u = ss_transmitted_torque(p, xe);
        int to;
        if (from != 0) {
            double lim = o->rule == SS_RULE_PAPER ? WC : WS;
            to = fabs(u) <= lim ? 0 : sgn(u);
        } else {
            to = sgn(u);
        }
        if (nev < max_events && events) {
            wpd_event *e = &events[nev];
            e->t = te;
            e->from = (ss_phase_kind)from;
            e->to = (ss_phase_kind)to;
            e->u = u;
            memcpy(e->x, xe, sizeof xe);
        }
        nev++;
        stats->events++;
        if (te - t_start <= 1e-12 * (1 + fabs(te))) {
            if (++cascade > CASCADE_MAX) {
                st = ss_error_set(err, SS_ECASCADE, "event cascade at "
                                  "t = %.17g", te);
                goto done;
            }
        } else {
            cascade = 0;
        }
        if (to == 0)
            theta_a = xe[2];
        t = te;
        memcpy(y, ye, sizeof ye);
        r.mode = to;
        if (to == 0)            /* theta stays theta_a exactly */
            y[2] = theta_a - Om * t;
    }
    st = SS_OK;
    if (x_end)
        to_absolute(p, r.mode, theta_a, t, y, x_end);
done:
    if (n_events)
        *n_events = nev;
    if (r.root)
        gsl_root_fsolver_free(r.root);
    if (r.dp)
        gsl_odeiv2_driver_free(r.dp);
    if (r.dm)
        gsl_odeiv2_driver_free(r.dm);
    gsl_set_error_handler(old);
    return st;
}
