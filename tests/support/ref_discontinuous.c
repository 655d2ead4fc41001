/* tests/support/ref_discontinuous.c: reference integrator of the
 * discontinuous model (see ref_discontinuous.h).  Independent of the
 * library's closed form: GSL odeiv2 (rk8pd) per phase, absolute coordinates,
 * events by bisection on re-integration. */
#include "support/ref_discontinuous.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_vector.h>

#define REF_HMAX_CAP 0.01            /* s */
#define REF_HMAX_FRACTION 0.1        /* of the fastest time scale */
#define REF_BRACKET 1e-13            /* relative to 1 + |t| */
#define REF_MAX_STEPS 200000000UL    /* total accepted steps */
#define REF_MAX_CASCADE 64           /* events at one instant */
#define REF_DIP_SAMPLES 16           /* re-integrations of a dipping step */
#define REF_PI 3.14159265358979323846

/* ---- right-hand sides ------------------------------------------------- */

typedef struct ref_ctx {
    ss_params p;
    double s;       /* slip sign (+1 or -1) */
    double theta0;  /* frozen theta during stick */
} ref_ctx;

/* Slip with F = C_f s: y = (alpha, alpha_dot, theta, theta_dot). */
static int rhs_slip(double t, const double y[], double f[], void *vp)
{
    const ref_ctx *c = vp;
    const ss_params *p = &c->p;
    double u = p->k * (y[0] - y[2]) + p->beta_v * (y[1] - y[3]);
    double g = p->kappa_p * (y[1] - p->Omega_0)
               + p->kappa_i * (y[0] - p->Omega_0 * t);
    f[0] = y[1];
    f[1] = -(g + u) / p->J_T;
    f[2] = y[3];
    f[3] = (u - p->W * p->C_f * c->s) / p->J_B;
    return GSL_SUCCESS;
}

/* Stick, eq. (15): y = (alpha, alpha_dot), theta = theta0, theta_dot = 0. */
static int rhs_stick(double t, const double y[], double f[], void *vp)
{
    const ref_ctx *c = vp;
    const ss_params *p = &c->p;
    double u = p->k * (y[0] - c->theta0) + p->beta_v * y[1];
    double g = p->kappa_p * (y[1] - p->Omega_0)
               + p->kappa_i * (y[0] - p->Omega_0 * t);
    f[0] = y[1];
    f[1] = -(g + u) / p->J_T;
    return GSL_SUCCESS;
}

static double torque(const ss_params *p, const double x[4])
{
    return p->k * (x[0] - x[2]) + p->beta_v * (x[1] - x[3]);
}

static int sgn(double v) { return (v > 0) - (v < 0); }

/* ---- parameters and step bound ---------------------------------------- */

static int params_ok(const ss_params *p)
{
    const double v[] = {p->J_T, p->J_B, p->k, p->W, p->Omega_0, p->kappa_p,
                        p->kappa_i, p->beta_v, p->C_f, p->S_f};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!isfinite(v[i]))
            return 0;
    return p->J_T > 0 && p->J_B > 0 && p->k >= 0 && p->W > 0
           && p->kappa_p >= 0 && p->kappa_i >= 0 && p->beta_v >= 0
           && p->C_f >= 0 && p->S_f > 0 && p->S_f >= p->C_f;
}

/* Largest |eigenvalue| of the n x n matrix a (row-major); < 0 on failure. */
static double spectral_radius(const double *a, size_t n)
{
    gsl_matrix *m = gsl_matrix_alloc(n, n);
    gsl_vector_complex *ev = gsl_vector_complex_alloc(n);
    gsl_eigen_nonsymm_workspace *w = gsl_eigen_nonsymm_alloc(n);
    double r = -1;
    if (m && ev && w) {
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < n; j++)
                gsl_matrix_set(m, i, j, a[i * n + j]);
        if (gsl_eigen_nonsymm(m, ev, w) == GSL_SUCCESS) {
            r = 0;
            for (size_t i = 0; i < n; i++) {
                gsl_complex z = gsl_vector_complex_get(ev, i);
                double mod = hypot(GSL_REAL(z), GSL_IMAG(z));
                if (mod > r)
                    r = mod;
            }
        }
    }
    if (w)
        gsl_eigen_nonsymm_free(w);
    if (ev)
        gsl_vector_complex_free(ev);
    if (m)
        gsl_matrix_free(m);
    return r;
}

double ref_max_step(const ss_params *p)
{
    if (!p || !params_ok(p))
        return 0;
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    const double JT = p->J_T, JB = p->J_B;
    const double slip[16] = {
        0, 1, 0, 0,
        -(p->kappa_i + p->k) / JT, -(p->kappa_p + p->beta_v) / JT,
        p->k / JT, p->beta_v / JT,
        0, 0, 0, 1,
        p->k / JB, p->beta_v / JB, -p->k / JB, -p->beta_v / JB};
    const double stick[4] = {
        0, 1, -(p->kappa_i + p->k) / JT, -(p->kappa_p + p->beta_v) / JT};
    double r1 = spectral_radius(slip, 4), r2 = spectral_radius(stick, 2);
    gsl_set_error_handler(old);
    if (r1 < 0 || r2 < 0)
        return 0;
    double r = r1 > r2 ? r1 : r2, h = REF_HMAX_CAP;
    if (r > 0 && REF_HMAX_FRACTION * 2 * REF_PI / r < h)
        h = REF_HMAX_FRACTION * 2 * REF_PI / r;
    return h;
}

/* ---- integrator --------------------------------------------------------- */

typedef struct ref_integ {
    ref_ctx ctx;
    double hmax;
    unsigned long steps;
    gsl_odeiv2_system sys[2];      /* [0] slip (dim 4), [1] stick (dim 2) */
    gsl_odeiv2_step *step[2];
    gsl_odeiv2_control *ctrl[2];
    gsl_odeiv2_evolve *evol[2];
} ref_integ;

static void integ_free(ref_integ *ig)
{
    for (int i = 0; i < 2; i++) {
        if (ig->evol[i])
            gsl_odeiv2_evolve_free(ig->evol[i]);
        if (ig->ctrl[i])
            gsl_odeiv2_control_free(ig->ctrl[i]);
        if (ig->step[i])
            gsl_odeiv2_step_free(ig->step[i]);
    }
}

static int integ_init(ref_integ *ig, const ss_params *p, double tol)
{
    memset(ig, 0, sizeof *ig);
    ig->ctx.p = *p;
    ig->hmax = ref_max_step(p);
    if (!(ig->hmax > 0))
        return SS_EGSL;
    const size_t dim[2] = {4, 2};
    ig->sys[0] = (gsl_odeiv2_system){rhs_slip, NULL, 4, &ig->ctx};
    ig->sys[1] = (gsl_odeiv2_system){rhs_stick, NULL, 2, &ig->ctx};
    for (int i = 0; i < 2; i++) {
        ig->step[i] = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim[i]);
        /* D_i = tol + tol |y_i|: absolute and relative tol. */
        ig->ctrl[i] = gsl_odeiv2_control_standard_new(tol, tol, 1.0, 0.0);
        ig->evol[i] = gsl_odeiv2_evolve_alloc(dim[i]);
        if (!ig->step[i] || !ig->ctrl[i] || !ig->evol[i]) {
            integ_free(ig);
            return SS_ENOMEM;
        }
    }
    return 0;
}

static int restart(ref_integ *ig, int w)
{
    if (gsl_odeiv2_evolve_reset(ig->evol[w]) != GSL_SUCCESS
        || gsl_odeiv2_step_reset(ig->step[w]) != GSL_SUCCESS)
        return SS_EGSL;
    return 0;
}

static int finite_vec(const double *y, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(y[i]))
            return 0;
    return 1;
}

/* One accepted step of system w from (*t, y) towards t1, step size *h
 * (clipped to hmax). */
static int one_step(ref_integ *ig, int w, double *t, double t1, double *h,
                    double *y)
{
    if (*h > ig->hmax)
        *h = ig->hmax;
    if (++ig->steps > REF_MAX_STEPS)
        return SS_EMAXITER;
    int st = gsl_odeiv2_evolve_apply(ig->evol[w], ig->ctrl[w], ig->step[w],
                                     &ig->sys[w], t, t1, h, y);
    if (st == GSL_FAILURE)
        return SS_ESTEP;       /* step size fell below machine precision */
    if (st != GSL_SUCCESS)
        return SS_EGSL;
    if (!finite_vec(y, ig->sys[w].dimension) || !isfinite(*t))
        return SS_ENUMERIC;
    return 0;
}

/* Integrate system w from (ta, ya) to tb >= ta into yb, restarting the
 * evolve object from the given state. */
static int integrate_to(ref_integ *ig, int w, double ta, const double *ya,
                        double tb, double *yb)
{
    size_t n = ig->sys[w].dimension;
    memcpy(yb, ya, n * sizeof *yb);
    if (!(tb > ta))
        return 0;
    int st = restart(ig, w);
    if (st)
        return st;
    double t = ta, h = tb - ta;
    while (t < tb)
        if ((st = one_step(ig, w, &t, tb, &h, yb)) != 0)
            return st;
    return 0;
}

/* Event function of mode m (state y of the phase system); an event is the
 * first time it becomes <= 0. */
static double event_g(const ref_integ *ig, int m, const double *y)
{
    const ss_params *p = &ig->ctx.p;
    if (m != 0)
        return m * y[3];
    double u = p->k * (y[0] - ig->ctx.theta0) + p->beta_v * y[1];
    return p->W * p->S_f - fabs(u);
}

/* d/dt of event_g along mode m at (t, y). */
static double event_dg(ref_integ *ig, int m, double t, const double *y)
{
    const ss_params *p = &ig->ctx.p;
    double f[4];
    if (m != 0) {
        rhs_slip(t, y, f, &ig->ctx);
        return m * f[3];
    }
    rhs_stick(t, y, f, &ig->ctx);
    double u = p->k * (y[0] - ig->ctx.theta0) + p->beta_v * y[1];
    return -sgn(u) * (p->k * f[0] + p->beta_v * f[1]);
}

/* Where the cubic Hermite interpolant of g on a step (g > 0 at both ends
 * ga, gb, slopes times the step ha, hb) has an interior minimum that dips
 * below half the smaller end value: its position in (0, 1), else -1.  Such
 * a dip may hide a double crossing that the signs at the ends do not show
 * (a slip that almost comes to rest, a torque that almost reaches W S_f). */
static double hermite_dip(double ga, double ha, double gb, double hb)
{
    /* H(s) = ga h00 + ha h10 + gb h01 + hb h11; H'(s) = a2 s^2 + a1 s + a0 */
    double a2 = 6 * ga + 3 * ha - 6 * gb + 3 * hb;
    double a1 = -6 * ga - 4 * ha + 6 * gb - 2 * hb;
    double a0 = ha, s[2];
    int ns = 0;
    if (a2 == 0) {
        if (a1 != 0)
            s[ns++] = -a0 / a1;
    } else {
        double disc = a1 * a1 - 4 * a2 * a0;
        if (disc >= 0) {
            double r = sqrt(disc);
            s[ns++] = (-a1 - r) / (2 * a2);
            s[ns++] = (-a1 + r) / (2 * a2);
        }
    }
    double best = -1, hmin = 0.5 * (ga < gb ? ga : gb);
    for (int i = 0; i < ns; i++) {
        double x = s[i], x2 = x * x, x3 = x2 * x;
        if (!(x > 0 && x < 1))
            continue;
        double H = (2 * x3 - 3 * x2 + 1) * ga + (x3 - 2 * x2 + x) * ha
                   + (-2 * x3 + 3 * x2) * gb + (x3 - x2) * hb;
        if (H < hmin) {
            hmin = H;
            best = x;
        }
    }
    return best;
}

/* A step (tp, yp) -> (t, y) of mode m with g > 0 at both ends whose
 * interpolant dips (hermite_dip): re-integrate to the interpolant's
 * minimum and to REF_DIP_SAMPLES even points of the step, in order, and
 * return 1 with the first subinterval (*ta, ya] -> (*tb, yb) that ends at
 * g <= 0, or 0 when none does. */
static int find_dip(ref_integ *ig, int m, double tp, const double *yp,
                    double gp, double t, const double *y, double g,
                    double *ta, double *ya, double *ga, double *tb,
                    double *yb, double *gb, int *st)
{
    *st = 0;
    double h = t - tp;
    double x = hermite_dip(gp, h * event_dg(ig, m, tp, yp), g,
                           h * event_dg(ig, m, t, y));
    if (x < 0)
        return 0;
    int w = m == 0;
    size_t n = ig->sys[w].dimension;
    double tl = tp, gl = gp, yl[4], ym[4];
    memcpy(yl, yp, n * sizeof *yl);
    int inserted = 0;
    for (int i = 1; i <= REF_DIP_SAMPLES; i++) {
        double xi = (double)i / (REF_DIP_SAMPLES + 1);
        if (!inserted && x <= xi) {
            xi = x; /* the minimum first, then this point again */
            inserted = 1;
            i--;
        }
        double ts = tp + xi * h;
        if (!(ts > tl && ts < t))
            continue;
        if ((*st = integrate_to(ig, w, tl, yl, ts, ym)) != 0)
            return 0;
        double gm = event_g(ig, m, ym);
        if (gm <= 0) {
            *ta = tl, *ga = gl, *tb = ts, *gb = gm;
            memcpy(ya, yl, n * sizeof *ya);
            memcpy(yb, ym, n * sizeof *yb);
            return 1;
        }
        tl = ts, gl = gm;
        memcpy(yl, ym, n * sizeof *yl);
    }
    return 0;
}

/* The step (tp, yp) -> (t, y) of mode m ends with g <= 0: find the event.
 * gp = g at tp (> 0, or 0 at the phase start, where the root is excluded).
 * On return (*te, ye) is the event. */
static int locate(ref_integ *ig, int m, double tp, const double *yp,
                  double gp, double t, const double *y, double g,
                  double *te, double *ye)
{
    int w = m == 0;
    size_t n = ig->sys[w].dimension;
    double lo = tp, hi = t, glo = gp, ghi = g;
    double ylo[4], yhi[4], ym[4];
    memcpy(ylo, yp, n * sizeof *ylo);
    memcpy(yhi, y, n * sizeof *yhi);
    while (hi - lo > REF_BRACKET * (1 + fabs(hi))) {
        double mid = lo + 0.5 * (hi - lo);
        if (!(mid > lo && mid < hi))
            break;
        int st = integrate_to(ig, w, lo, ylo, mid, ym);
        if (st)
            return st;
        double gm = event_g(ig, m, ym);
        if (gm > 0) {
            lo = mid, glo = gm;
            memcpy(ylo, ym, n * sizeof *ylo);
        } else {
            hi = mid, ghi = gm;
            memcpy(yhi, ym, n * sizeof *yhi);
        }
    }
    /* One secant step inside the final bracket (g is linear there to
     * within rounding). */
    if (glo > 0 && ghi < 0) {
        double ts = lo + (hi - lo) * (glo / (glo - ghi));
        if (ts > lo && ts < hi) {
            int st = integrate_to(ig, w, lo, ylo, ts, ye);
            if (st)
                return st;
            *te = ts;
            return 0;
        }
    }
    *te = hi;
    memcpy(ye, yhi, n * sizeof *ye);
    return 0;
}

/* ---- the simulation ----------------------------------------------------- */

static int initial_mode(const ss_params *p, const double x[4])
{
    if (x[3] != 0)
        return sgn(x[3]);
    double u = torque(p, x);
    return fabs(u) > p->W * p->S_f ? sgn(u) : 0;
}

static void to_full(int m, const double *y, double theta0, double x[4])
{
    if (m != 0) {
        memcpy(x, y, 4 * sizeof *x);
    } else {
        x[0] = y[0], x[1] = y[1], x[2] = theta0, x[3] = 0;
    }
}

static int run(const ss_params *p, int rule, double t0, const double x0[4],
               double t_end, double tol, ref_event *events,
               size_t max_events, size_t *n_events, const double *ts,
               size_t nts, double (*xs)[4], double x_end[4])
{
    ref_integ ig;
    int st = integ_init(&ig, p, tol);
    if (st)
        return st;
    const double WC = p->W * p->C_f, WS = p->W * p->S_f;
    double x[4], y[4], t = t0;
    size_t si = 0, nev = 0;
    int cascade = 0;
    double last_event_t = -INFINITY;

    memcpy(x, x0, sizeof x);
    int m = initial_mode(p, x);

    for (;;) {
        int w = m == 0;
        size_t n = ig.sys[w].dimension;
        ig.ctx.s = m;
        ig.ctx.theta0 = x[2];
        if (m == 0)
            x[3] = 0;
        memcpy(y, x, n * sizeof *y);
        if ((st = restart(&ig, w)) != 0)
            goto done;
        double h = ig.hmax;
        int evented = 0;
        double tev = t, yev[4];

        for (;;) {
            while (si < nts && ts[si] <= t) {
                to_full(m, y, ig.ctx.theta0, xs[si]);
                si++;
            }
            if (!(t < t_end))
                break;
            double target = si < nts ? ts[si] : t_end;
            double tp = t, yp[4];
            memcpy(yp, y, n * sizeof *yp);
            double gp = event_g(&ig, m, yp);
            if ((st = one_step(&ig, w, &t, target, &h, y)) != 0)
                goto done;
            double g = event_g(&ig, m, y);
            double ta, ya[4], ga, tb, yb[4], gb;
            if (g > 0 && gp > 0
                && find_dip(&ig, m, tp, yp, gp, t, y, g, &ta, ya, &ga, &tb,
                            yb, &gb, &st)) {
                /* a double crossing inside the step: its first root */
                st = locate(&ig, m, ta, ya, ga, tb, yb, gb, &tev, yev);
                if (st)
                    goto done;
                evented = 1;
                break;
            }
            if (st)
                goto done;
            if (g <= 0) {
                st = locate(&ig, m, tp, yp, gp > 0 ? gp : 0, t, y, g, &tev,
                            yev);
                if (st)
                    goto done;
                evented = 1;
                break;
            }
        }
        if (!evented) {
            to_full(m, y, ig.ctx.theta0, x);
            break;
        }

        /* Transition at tev. */
        to_full(m, yev, ig.ctx.theta0, x);
        x[3] = 0;                       /* exactly, at every event */
        t = tev;
        double u = torque(p, x);
        int to;
        if (m != 0) {
            double lim = rule == 0 ? WC : WS;
            to = fabs(u) <= lim ? 0 : sgn(u);
        } else {
            to = sgn(u);
            if (to == 0) {              /* u = 0 = W S_f: excluded above */
                st = SS_ECASCADE;
                goto done;
            }
        }
        if (nev < max_events) {
            ref_event *e = &events[nev++];
            e->t = t, e->from = m, e->to = to, e->u = u;
            memcpy(e->x, x, sizeof e->x);
        }
        if (t - last_event_t <= REF_BRACKET * (1 + fabs(t))) {
            if (++cascade > REF_MAX_CASCADE) {
                st = SS_ECASCADE;
                goto done;
            }
        } else {
            cascade = 0;
        }
        last_event_t = t;
        m = to;
    }
    st = 0;
    if (x_end)
        memcpy(x_end, x, sizeof x);
done:
    if (n_events)
        *n_events = nev;
    integ_free(&ig);
    return st;
}

static int common_args_ok(const ss_params *p, int rule, double t0,
                          const double x0[4], double tol)
{
    return p && x0 && (rule == 0 || rule == 1) && isfinite(t0)
           && finite_vec(x0, 4) && isfinite(tol) && tol > 0 && tol < 1
           && params_ok(p);
}

int ref_simulate(const ss_params *p, int rule, double t0, const double x0[4],
                 double t_end, double tol, ref_event *events,
                 size_t max_events, size_t *n_events, double x_end[4])
{
    if (n_events)
        *n_events = 0;
    if (!common_args_ok(p, rule, t0, x0, tol) || !isfinite(t_end)
        || t_end < t0 || (max_events > 0 && !events))
        return SS_EINVAL;
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    int st = run(p, rule, t0, x0, t_end, tol, events, max_events, n_events,
                 NULL, 0, NULL, x_end);
    gsl_set_error_handler(old);
    return st;
}

int ref_simulate_samples(const ss_params *p, int rule, double t0,
                         const double x0[4], const double *ts, size_t nts,
                         double (*xs)[4], double tol)
{
    if (!common_args_ok(p, rule, t0, x0, tol) || (nts > 0 && (!ts || !xs)))
        return SS_EINVAL;
    if (nts == 0)
        return 0;
    for (size_t i = 0; i < nts; i++)
        if (!isfinite(ts[i]) || ts[i] < (i ? ts[i - 1] : t0))
            return SS_EINVAL;
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    int st = run(p, rule, t0, x0, ts[nts - 1], tol, NULL, 0, NULL, ts, nts,
                 xs, NULL);
    gsl_set_error_handler(old);
    return st;
}
