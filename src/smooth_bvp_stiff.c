/* smooth_bvp_stiff.c: the first cycle of a stiff smooth model (see
 * smooth_bvp_stiff.h): the attractor reached by simulation with the
 * stiff-capable auto stepper (ss_smooth_run: rk8pd, bsimp while stiff),
 * and one period integrated by bsimp with the analytic Jacobian, whose
 * accepted steps give the collocation its first mesh and whose dense
 * re-integration gives the mesh's nodes.
 *
 * Why.  At W = 1e9 the quasi-stick's creep is a damper of rate
 * W F'(0) / J_B = 1.7e6 /s (eq. (2) with (6): F'(0) = beta (1 + A)); at
 * J_B = 1e-6, 7.8e10 /s.  rk8pd, the section map's integrator, is held to
 * steps of 3 / rate by stability: 3e10 steps for one 96,553 s period at
 * W = 1e9, 7e10 for one 2.66 s period at J_B = 1e-6.  bsimp, being
 * implicit, takes its steps by accuracy: about 300 and 200 a period.
 * Collocation at Gauss points is A-stable itself, so the cycle is then a
 * boundary-value problem like any other, once the mesh sees its sharp
 * transitions (J_B = 1e-6: theta_dot from 0.25 to 2.8e5 rad/s in 5e-8 s,
 * a slip of 1.8e-4 s in the 2.66 s period). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include "smooth_bvp_stiff.h"
#include "gsl_calls.h"

int ss__watch_stops(const ss_smooth_bvp_watch *w, double t, double t_max,
                    unsigned long steps)
{
    if (!w)
        return 0;
    if (w->stop && *w->stop)
        return 1;
    return w->on_progress && w->on_progress(t, t_max, steps, w->progress_ctx);
}

/* ---- the attractor ------------------------------------------------------- */

#define HIST 8   /* section crossings kept: cycles of up to HIST / 2 returns */

typedef struct crossings {
    const ss_params *p;
    double t_skip, level;
    long n;                   /* upward crossings after t_skip */
    double t[HIST], y[HIST][4];
    int returns;              /* > 0: repeating with this many returns */
    double agree;             /* how well, relative, at the last crossing */
    long max_n;
    const ss_smooth_bvp_watch *w;
    int stopped;              /* by w's progress call */
} crossings;

/* relative difference of crossings i and j (ring indices), in the section
 * state (p, p', q) and in the return times */
static double diff_at(const crossings *c, long a, long b, long k)
{
    int ia = (int)(a % HIST), ib = (int)(b % HIST);
    int ia1 = (int)((a - k + HIST) % HIST), ib1 = (int)((b - k + HIST) % HIST);
    double d = 0, s = 1;
    for (int i = 0; i < 3; i++) {
        d = fmax(d, fabs(c->y[ia][i] - c->y[ib][i]));
        s = fmax(s, fabs(c->y[ia][i]));
    }
    double Ta = c->t[ia] - c->t[ia1], Tb = c->t[ib] - c->t[ib1];
    return fmax(d / s, fabs(Ta - Tb) / fabs(Ta));
}

static int on_crossing(const ss_smooth_event *ev, void *vc)
{
    crossings *c = vc;
    if (ev->direction <= 0 || ev->t < c->t_skip
        || (ev->kind == SS_SMOOTH_THRESHOLD && !(ev->level > 0)))
        return 0;
    int i = (int)(c->n % HIST);
    c->t[i] = ev->t;
    ss_smooth_to_rotating(c->p, ev->t, ev->x, c->y[i]);
    c->n++;
    /* the smallest number of returns k after which the section state and
     * the return time repeat (k and 2k back: a k-return cycle) */
    c->returns = 0;
    for (int k = 1; k <= HIST / 2 && c->n > 2 * k; k++) {
        long last = c->n - 1;
        double d = fmax(diff_at(c, last, last - k, k),
                        diff_at(c, last - k, last - 2 * k, k));
        if (k == 1 || d < c->agree)
            c->agree = d;
        if (d <= SS_STIFF_REPEAT) {
            c->returns = k;
            c->agree = d;
            return 1;
        }
    }
    return c->n >= c->max_n;
}

/* The watch's progress call as ss_smooth_run's: its non-zero return
 * stops the run (which returns it, as an event callback's 1 would be:
 * c->stopped tells them apart) */
static int on_progress(double t, double t_end, const ss_smooth_stats *s,
                       void *vc)
{
    crossings *c = vc;
    const ss_smooth_bvp_watch *w = c->w;
    if (w->on_progress(t, t_end, s->steps, w->progress_ctx))
        c->stopped = 1;
    return c->stopped;
}

static void crossings_init(crossings *c, const ss_params *p, double t_skip,
                           const ss_smooth_bvp_watch *w)
{
    memset(c, 0, sizeof *c);
    c->p = p;
    c->t_skip = t_skip > 0 ? t_skip : 0;
    c->max_n = SS_STIFF_MAX_RETURNS;
    c->agree = HUGE_VAL;
    c->w = w;
}

/* SS_EINTERRUPT from the run (its flag) or from the watch's progress
 * call, named as the attractor search's */
static int search_stopped(int st, const crossings *c,
                          const ss_smooth_result *res, const char *stepper,
                          ss_error *err)
{
    if (st != SS_EINTERRUPT && !c->stopped)
        return 0;
    return ss_error_set(err, SS_EINTERRUPT, "collocation's start: the stiff "
                        "attractor search (stepper %s) interrupted at t = "
                        "%.17g s, %ld upward crossings of theta_dot = "
                        "Omega_0 after t = %g s", stepper, res->t, c->n,
                        c->t_skip);
}

int ss__smooth_stiff_attractor(const ss_params *p, const double x0[4],
                               double t_skip, const ss_smooth_bvp_watch *w,
                               double y_sec[4], double *T, int *returns,
                               ss_error *err)
{
    ss_smooth_options so;
    ss_smooth_options_default(&so);
    so.rtol = so.atol = SS_STIFF_TOL;
    so.max_steps = SS_STIFF_MAX_STEPS;
    /* the section theta_dot = Omega_0 as the threshold level: its upward
     * crossings are the events (at Omega_0 = 0 they are the reversals) */
    so.eps_stick = p->Omega_0;
    crossings c;
    crossings_init(&c, p, t_skip, w);
    so.on_event = on_crossing;
    so.ctx = &c;
    if (w) {
        so.stop = w->stop;
        /* every 16 steps: a bsimp step with its event location takes up
         * to 12 ms at W = 1e11 (the run's own 256: a line after 3 s) */
        if (w->on_progress) {
            so.on_progress = on_progress;
            so.progress_steps = 16;
        }
    }
    ss_smooth_result res;
    int st = ss_smooth_run(p, 0, x0, SS_STIFF_HORIZON, &so, &res, err);
    if (search_stopped(st, &c, &res, "auto", err))
        return SS_EINTERRUPT;
    if (st == SS_EMAXITER) {
        /* auto kept rk8pd where its steps were near the stability limit
         * but not yet past its switching test (W = 1e7: 2e6 steps by
         * t = 2756 s); bsimp throughout (W = 1e7: 0.2 s) */
        crossings_init(&c, p, t_skip, w);
        so.stepper = SS_SMOOTH_AUTO_IMPLICIT;
        st = ss_smooth_run(p, 0, x0, SS_STIFF_HORIZON, &so, &res, err);
        if (search_stopped(st, &c, &res, so.stepper, err))
            return SS_EINTERRUPT;
    }
    if (st < 0)
        return st;   /* a named failure of the simulation (err says) */
    if (c.n < 3)
        return ss_error_set(err, SS_NEVER, "simulated (stepper auto) to t = "
                            "%.6g s: %ld upward crossings of theta_dot = "
                            "Omega_0 after t = %g s, no cycle (steady "
                            "rotation)", res.t, c.n, c.t_skip);
    int k = c.returns;
    if (k == 0) {
        /* not repeating to SS_STIFF_REPEAT by the bound: close enough for
         * Newton on the mesh (which decides), or a named reason */
        if (!(c.agree <= SS_STIFF_REPEAT_LOOSE))
            return ss_error_set(err, SS_EMAXITER, "simulated (stepper auto)"
                                " to t = %.6g s, %ld returns to theta_dot = "
                                "Omega_0: the returns do not repeat (best "
                                "agreement %.3g relative): no cycle to start "
                                "the collocation from", res.t, c.n,
                                c.agree);
        k = 1;
    }
    long last = c.n - 1;
    int il = (int)(last % HIST), ik = (int)((last - k) % HIST);
    memcpy(y_sec, c.y[il], 4 * sizeof *y_sec);
    y_sec[3] = 0;   /* on the section (the event's bracket: 1e-12 s) */
    *T = c.t[il] - c.t[ik];
    *returns = k;
    return SS_OK;
}

/* ---- one period by bsimp ------------------------------------------------- */

static int ode_f(double t, const double y[], double f[], void *vp)
{
    (void)t;
    return ss_smooth_rotating_rhs(vp, y, f) == SS_OK ? GSL_SUCCESS
                                                     : GSL_EBADFUNC;
}

static int ode_j(double t, const double y[], double *J, double *dfdt,
                 void *vp)
{
    (void)t;
    ss_smooth_rotating_jacobian(vp, y, J);
    for (int i = 0; i < 4; i++)
        dfdt[i] = 0;
    for (int i = 0; i < 16; i++)
        if (!isfinite(J[i]))
            return GSL_EBADFUNC;
    return GSL_SUCCESS;
}

struct ss__stiff_flow {
    ss_params p;
    gsl_odeiv2_system sys;
    gsl_odeiv2_driver *d;
    double y0[4], T, t, y[4];
    const ss_smooth_bvp_watch *w;
    unsigned long steps;      /* bsimp's, since the last rewind */
    int stopped;              /* by w, at t_stop */
    double t_stop;
};

/* w's verdict before a stretch of f's flow from t */
static int flow_stops(ss__stiff_flow *f, double t, unsigned long steps)
{
    if (!f->stopped && ss__watch_stops(f->w, t, f->T, steps)) {
        f->stopped = 1;
        f->t_stop = t;
    }
    return f->stopped;
}

int ss__stiff_flow_stopped(const ss__stiff_flow *f, double *t)
{
    if (f->stopped && t)
        *t = f->t_stop;
    return f->stopped;
}

ss__stiff_flow *ss__stiff_flow_new(const ss_params *p, const double y0[4],
                                   double T, const ss_smooth_bvp_watch *w,
                                   int *stopped)
{
    *stopped = 0;
    ss__stiff_flow *f = calloc(1, sizeof *f);
    if (!f)
        return NULL;
    f->w = w;
    f->p = *p;
    f->sys = (gsl_odeiv2_system){ode_f, ode_j, 4, &f->p};
    f->d = ss__driver_alloc_standard_new(&f->sys, gsl_odeiv2_step_bsimp,
                                         1e-6 * T, SS_STIFF_TOL, SS_STIFF_TOL,
                                         1, 0);
    if (!f->d) {
        free(f);
        return NULL;
    }
    gsl_odeiv2_driver_set_nmax(f->d, SS_STIFF_MAX_STEPS);
    memcpy(f->y0, y0, sizeof f->y0);
    f->T = T;
    ss__stiff_flow_rewind(f);
    /* the orbit starts half a period after the section: the section lies
     * in the release (theta_dot through Omega_0 a few 1e-9 s after the
     * fold of the quasi-stick's slow manifold at v*, where F' = 0), and
     * there the periodicity joins the two ends of the sampled period,
     * whose mismatch the fold amplifies (J_B = 1e-6: Newton on the mesh
     * diverged from the section, from half a period on it converges in
     * 3 iterations); half a period on, the motion creeps in stick, which
     * contracts every mismatch */
    if (ss__stiff_flow_sample(0.5, f->y0, f)) {
        *stopped = f->stopped;
        ss__stiff_flow_free(f);
        return NULL;
    }
    ss__stiff_flow_rewind(f);
    return f;
}

void ss__stiff_flow_free(ss__stiff_flow *f)
{
    if (!f)
        return;
    gsl_odeiv2_driver_free(f->d);
    free(f);
}

void ss__stiff_flow_rewind(ss__stiff_flow *f)
{
    gsl_odeiv2_driver_reset(f->d);
    f->t = 0;
    f->steps = 0;
    memcpy(f->y, f->y0, sizeof f->y);
}

int ss__stiff_flow_sample(double s, double *y, void *vf)
{
    ss__stiff_flow *f = vf;
    double target = s * f->T;
    if (flow_stops(f, f->t, f->steps))
        return 1;
    if (target > f->t) {
        int gs = ss__driver_apply(f->d, &f->t, target, f->y);
        f->steps += f->d->n;  /* (the driver counts from 0 each call) */
        if (gs != GSL_SUCCESS)
            return 1;
    }
    memcpy(y, f->y, sizeof f->y);
    return 0;
}

/* The accepted steps of bsimp over one period, equidistributed: a mesh
 * point every (nsteps / ntst) steps, nine tenths of the points so placed
 * and one tenth uniformly in time, so that the long creep keeps some. */
int ss__stiff_flow_mesh(ss__stiff_flow *f, int ntst, double *mesh,
                        ss_error *err)
{
    size_t cap = 1024, n = 0;
    double *ts = malloc(cap * sizeof *ts);
    gsl_odeiv2_step *s = gsl_odeiv2_step_alloc(gsl_odeiv2_step_bsimp, 4);
    gsl_odeiv2_control *c = ss__control_standard_new(SS_STIFF_TOL,
                                                     SS_STIFF_TOL, 1, 0);
    gsl_odeiv2_evolve *e = gsl_odeiv2_evolve_alloc(4);
    int st = ts && s && c && e ? SS_OK : SS_ENOMEM;
    double t = 0, h = 1e-6 * f->T, y[4];
    memcpy(y, f->y0, sizeof y);
    if (st == SS_OK)
        ts[n++] = 0;
    while (st == SS_OK && t < f->T) {
        double t0 = t;
        if (flow_stops(f, t, n - 1)) {
            st = ss_error_set(err, SS_EINTERRUPT, "collocation's start: the "
                              "period's mesh (bsimp) interrupted at t = "
                              "%.17g of the period %.17g s", t, f->T);
            break;
        }
        int gs = ss__evolve_apply(e, c, s, &f->sys, &t, f->T, &h, y);
        if (gs != GSL_SUCCESS || !(t > t0)) {
            st = ss_error_set(err, SS_ESTEP, "collocation's start: bsimp failed at "
                              "t = %.17g of the period %.17g (h = %g): %s",
                              t0, f->T, h, gsl_strerror(gs));
            break;
        }
        if (n == cap) {
            double *q = realloc(ts, 2 * cap * sizeof *ts);
            if (!q) {
                st = SS_ENOMEM;
                break;
            }
            ts = q, cap *= 2;
        }
        ts[n++] = t;
        if (n > SS_STIFF_MAX_STEPS)
            st = ss_error_set(err, SS_EMAXITER, "collocation's start: %lu bsimp "
                              "steps by t = %.17g of the period %.17g",
                              SS_STIFF_MAX_STEPS, t, f->T);
    }
    if (st == SS_ENOMEM)
        ss_error_set(err, SS_ENOMEM, "out of memory");
    if (st == SS_OK) {
        /* cum(t) = 0.9 (steps before t) / nsteps + 0.1 t / T, piecewise
         * linear between the step ends, inverted at i / ntst */
        size_t K = n - 1;
        size_t j = 0;
        mesh[0] = 0;
        for (int i = 1; i < ntst; i++) {
            double target = (double)i / ntst;
            for (;;) {
                double cj1 = 0.9 * (double)(j + 1) / K + 0.1 * ts[j + 1] / f->T;
                if (cj1 >= target || j + 1 >= K)
                    break;
                j++;
            }
            double cj = 0.9 * (double)j / K + 0.1 * ts[j] / f->T;
            double cj1 = 0.9 * (double)(j + 1) / K + 0.1 * ts[j + 1] / f->T;
            double a = cj1 > cj ? (target - cj) / (cj1 - cj) : 0;
            a = fmin(1, fmax(0, a));
            mesh[i] = (ts[j] + a * (ts[j + 1] - ts[j])) / f->T;
        }
        mesh[ntst] = 1;
        for (int i = 1; i <= ntst; i++)
            if (!(mesh[i] > mesh[i - 1])) {
                st = ss_error_set(err, SS_ENUMERIC, "collocation's start: the mesh "
                                  "from the steps is not increasing at %d",
                                  i);
                break;
            }
    }
    if (e)
        gsl_odeiv2_evolve_free(e);
    if (c)
        gsl_odeiv2_control_free(c);
    if (s)
        gsl_odeiv2_step_free(s);
    free(ts);
    return st;
}

/* ---- a continuation step's prediction ------------------------------------ */

/* The collocation continuation's predictor on a stiff cycle (ss_bvp_hooks'
 * predict, bvp_cont.c).  Why.  The cycle's transitions are layers of width
 * 1 / lambda_s in time (W = 1e9: 6e-7 s at each end of the slip, in a
 * 96,553 s period), and with the parameter they move against each other
 * and, through the period, in the orbit's time s = t / T: at W = 1e9 the
 * stick onset moves by 7e-8 s per unit of W against the release, and a
 * period off by dT puts the release dT / 2 off.  The secant's U + h U'
 * does not move a layer, it adds a dipole to it, and Newton on the mesh
 * cannot move a layer by many of its widths: measured at W = 1e9 on the
 * converged orbit's own mesh, Newton at fixed W converged from W - 100
 * only with full steps (8 iterations), from W - 1000 not at all, and from
 * a sample of the exact flow at W (1 - 1e-3) whose period was 0.19 s off
 * (so that its ends missed each other by 2 rad in the creep) not in 40
 * iterations.  The flow places its layers itself: the attractor at the
 * predicted parameter, reached from the branch's last point (within
 * three returns at W = 1e9, multipliers below 1e-9; some 90 at J_B =
 * 1e-6, multiplier 0.82: 0.4 s a step), one period of
 * it by bsimp from half a period past the section, sampled onto a mesh
 * of from's NTST equidistributed for it; Newton on that converges in a few
 * iterations.  Only where the flow is stiff, by from_attractor's measure
 * (rk8pd's steps for one period held by stability, 3.5 / lambda_s, more
 * than the section map's budget), and not in kappa_i's frame:
 * SS_EDOMAIN otherwise (the secant serves; no AUTO-compared branch comes
 * near: lambda_s T <= 3e5 on them, 3.5e6 here). */
int ss__smooth_stiff_predict(void *vc, double mu, const ss_bvp_orbit *from,
                             ss_bvp_orbit *out, ss_error *err)
{
    const ss_smooth_bvp_ctx *c = vc;
    ss_params p0 = c->base, p = c->base;
    ((double *)&p0)[c->index] = from->mu;
    ((double *)&p)[c->index] = mu;
    double lam = (p.beta_v + p.W * p.beta * (1 + p.A)) / p.J_B;
    if (c->ki_ref > 0 || from->n != 4 || out->ntst != from->ntst
        || !(lam * from->T / 3.5 > (double)SS_SMOOTH_CYCLE_MAX_STEPS))
        return ss_error_set(err, SS_EDOMAIN, "not stiff: the secant "
                            "predicts");
    /* from's first node, in the absolute frame at t = 0 */
    const double *y = from->u;
    double x0[4] = {y[0], y[1] + p0.Omega_0, y[2], y[3] + p0.Omega_0};
    double ys[4], T = 0;
    int k = 1;
    int st = ss__smooth_stiff_attractor(&p, x0, 0, NULL, ys, &T, &k, err);
    if (st != SS_OK)
        return st;
    if (k != 1)
        return ss_error_set(err, SS_EMAXITER, "the attractor at %.10g has "
                            "%d returns a period: not this branch's cycle",
                            mu, k);
    int stopped;
    ss__stiff_flow *sf = ss__stiff_flow_new(&p, ys, T, NULL, &stopped);
    if (!sf)
        return ss_error_set(err, SS_ESTEP, "the stiff flow at %.10g failed "
                            "(out of memory or bsimp)", mu);
    st = ss__stiff_flow_mesh(sf, out->ntst, out->mesh, err);
    for (int round = 0; st == SS_OK && round < 3; round++) {
        if (round > 0 && ss_bvp_adapt(out, from->ntst, NULL) != SS_OK)
            st = ss_error_set(err, SS_ENOMEM, "out of memory");
        ss__stiff_flow_rewind(sf);
        if (st == SS_OK && ss_bvp_orbit_sample(out, ss__stiff_flow_sample, sf))
            st = ss_error_set(err, SS_ESTEP, "bsimp failed over the period "
                              "at %.10g", mu);
    }
    ss__stiff_flow_free(sf);
    out->T = T;
    out->mu = mu;
    return st;
}
