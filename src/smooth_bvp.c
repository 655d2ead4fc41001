/* smooth_bvp.c: the smooth model's cycles by collocation (see
 * stickslip/smooth_bvp.h). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include "stickslip/smooth_bvp.h"
#include "gsl_calls.h"
#include "smooth_bvp_stiff.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

_Static_assert(sizeof(ss_params) == SS_NPARAMS * sizeof(double),
               "ss_params is an array of doubles");

static void with_mu(const ss_smooth_bvp_ctx *c, double mu, ss_params *q)
{
    *q = c->base;
    ((double *)q)[c->index] = mu;
}

/* kappa_i's frame (ctx->ki_ref = c > 0, e = kappa_i / c): z = (e p, p',
 * e p + q - p, q').  The lag p = alpha - Omega_0 t ~ -(torque) / kappa_i
 * diverges as kappa_i -> 0 (the branch crept there, its unknowns 1e9
 * rad at 4e-6); e p = kappa_i p / c is minus the integral torque over c
 * and stays finite, and z1 - z3 = p - q.  At e = 1 (the start) z = y.
 * The field: z1' = e z2, z2' = -(kappa_p z2 + c z1 + u) / J_T, z3' =
 * e z2 + z4 - z2, z4' as q'' (u = k (z1 - z3) + beta_v (z2 - z4)): at
 * kappa_i = 0 the integrator holds the torque -c z1. */
static void frame_surrogate(const double *z, double *ys)
{
    /* the physical field at kappa_i = 0 sees only p - q, p', q' */
    ys[0] = z[0] - z[2];
    ys[1] = z[1];
    ys[2] = 0;
    ys[3] = z[3];
}

static int frame_rhs(const ss_smooth_bvp_ctx *c, const ss_params *q,
                     const double *z, double *f)
{
    ss_params q0 = *q;
    q0.kappa_i = 0;
    double ys[4], fs[4], e = q->kappa_i / c->ki_ref;
    frame_surrogate(z, ys);
    int st = ss_smooth_rotating_rhs(&q0, ys, fs);
    f[0] = e * z[1];
    f[1] = fs[1] - c->ki_ref * z[0] / q->J_T;
    f[2] = e * z[1] + z[3] - z[1];
    f[3] = fs[3];
    return st;
}

static void frame_jacobian(const ss_smooth_bvp_ctx *c, const ss_params *q,
                           const double *z, double *J)
{
    ss_params q0 = *q;
    q0.kappa_i = 0;
    double ys[4], Js[16], e = q->kappa_i / c->ki_ref;
    frame_surrogate(z, ys);
    ss_smooth_rotating_jacobian(&q0, ys, Js);
    memset(J, 0, 16 * sizeof *J);
    J[1] = e;
    for (int r = 1; r < 4; r += 2) { /* d ys / dz: columns 0, 1, -0, 3 */
        J[4 * r + 0] = Js[4 * r + 0];
        J[4 * r + 1] = Js[4 * r + 1];
        J[4 * r + 2] = -Js[4 * r + 0];
        J[4 * r + 3] = Js[4 * r + 3];
    }
    J[4] -= c->ki_ref / q->J_T;
    J[9] = e - 1;
    J[11] = 1;
}

static int field(const ss_smooth_bvp_ctx *c, const ss_params *q,
                 const double *y, double *f)
{
    return c->ki_ref > 0 ? frame_rhs(c, q, y, f)
                         : ss_smooth_rotating_rhs(q, y, f);
}

static int sm_rhs(void *vc, double mu, const double *y, double *f)
{
    ss_params q;
    with_mu(vc, mu, &q);
    return field(vc, &q, y, f) != SS_OK;
}

static int sm_jac(void *vc, double mu, const double *y, double *J,
                  double *fmu)
{
    const ss_smooth_bvp_ctx *c = vc;
    ss_params q;
    with_mu(vc, mu, &q);
    if (c->ki_ref > 0)
        frame_jacobian(c, &q, y, J);
    else
        ss_smooth_rotating_jacobian(&q, y, J);
    if (fmu) {
        /* central difference: the field is smooth in every parameter, and
         * the error h^2 f''' / 6 is below 1e-13 relative at this h */
        double h = 1e-6 * (fabs(mu) + 1e-3), fp[4], fm[4];
        with_mu(vc, mu + h, &q);
        int st = field(c, &q, y, fp);
        with_mu(vc, mu - h, &q);
        st |= field(c, &q, y, fm);
        for (int i = 0; i < 4; i++)
            fmu[i] = (fp[i] - fm[i]) / (2 * h);
        return st != SS_OK;
    }
    return 0;
}

void ss_smooth_bvp_to_frame(const ss_smooth_bvp_ctx *c, double mu,
                            const double y[4], double z[4])
{
    if (!(c->ki_ref > 0) || mu == c->ki_ref) {
        memcpy(z, y, 4 * sizeof *y);
        return;
    }
    double e = mu / c->ki_ref;
    z[0] = e * y[0];
    z[1] = y[1];
    z[2] = e * y[0] + y[2] - y[0];
    z[3] = y[3];
}

/* ---- description ------------------------------------------------------- */

/* q' (the fourth component) at t, periodic: only the one component, as
 * ss_bvp_eval would give it (the description samples it some thousand
 * times an orbit, a tenth of a continuation's time with all four) */
static double qdot_at(const ss_bvp_orbit *o, double t)
{
    double s, l[SS_BVP_NCOL_MAX + 1];
    int lo = ss__bvp_locate(o, t, &s), m = o->ncol;
    ss__bvp_lagrange(m, s, l, NULL);
    const double *u = o->u + (size_t)lo * m * 4 + 3;
    double v = 0;
    for (int k = 0; k <= m; k++)
        v += l[k] * u[(size_t)k * 4];
    return v;
}

/* q' at the sample s = q / SUB of interval j, with the basis at those
 * samples in L[q] */
static double qdot_sample(const ss_bvp_orbit *o, int j, const double *L,
                          int q)
{
    int m = o->ncol;
    const double *u = o->u + (size_t)j * m * 4 + 3;
    const double *l = L + (size_t)q * (SS_BVP_NCOL_MAX + 1);
    double v = 0;
    for (int k = 0; k <= m; k++)
        v += l[k] * u[(size_t)k * 4];
    return v;
}

/* the largest q' on [a, b] by golden section (unimodal there) */
static double golden_max(const ss_bvp_orbit *o, double a, double b)
{
    const double g = 0.6180339887498949;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = qdot_at(o, x1), f2 = qdot_at(o, x2);
    for (int i = 0; i < 80 && b - a > 1e-15; i++) {
        if (f1 < f2) {
            a = x1, x1 = x2, f1 = f2;
            x2 = a + g * (b - a), f2 = qdot_at(o, x2);
        } else {
            b = x2, x2 = x1, f2 = f1;
            x1 = b - g * (b - a), f1 = qdot_at(o, x1);
        }
    }
    return fmax(f1, f2);
}

static double bisect_level(const ss_bvp_orbit *o, double a, double b,
                           double level, int absval)
{
    double fa = (absval ? fabs(qdot_at(o, a)) : qdot_at(o, a)) - level;
    for (int i = 0; i < 60; i++) {
        double mid = 0.5 * (a + b);
        double v = qdot_at(o, mid);
        double fm = (absval ? fabs(v) : v) - level;
        if ((fm > 0) == (fa > 0))
            a = mid, fa = fm;
        else
            b = mid;
    }
    return 0.5 * (a + b);
}

#define SUB 8   /* samples per interval for crossings */

int ss_smooth_bvp_describe(void *vc, const ss_bvp_orbit *o,
                           ss_cont_point *pt, ss_error *err)
{
    (void)err;
    const ss_smooth_bvp_ctx *c = vc;
    ss_params q;
    with_mu(c, o->mu, &q);
    double Om = q.Omega_0, eps = c->eps_stick;
    int N = o->ntst, K = N * SUB;
    double L[SUB + 1][SS_BVP_NCOL_MAX + 1];
    for (int q = 0; q <= SUB; q++)
        ss__bvp_lagrange(o->ncol, (double)q / SUB, L[q], NULL);
    /* the largest theta_dot: the best sample, refined */
    double best = -HUGE_VAL, tb = 0;
    for (int k = 0; k < K; k++) {
        int j = k / SUB;
        double t = o->mesh[j] + (o->mesh[j + 1] - o->mesh[j]) * (k % SUB)
                                    / SUB;
        double v = qdot_sample(o, j, L[0], k % SUB);
        if (v > best)
            best = v, tb = t;
    }
    double dt = 2.0 / K + 2 * (o->mesh[1] - o->mesh[0]);
    for (int j = 0; j < N; j++)
        dt = fmax(dt, 2 * (o->mesh[j + 1] - o->mesh[j]) / SUB);
    /* unimodal near the best sample: search within one sample spacing */
    double hb = 0;
    {
        int j = 0;
        while (j < N - 1 && o->mesh[j + 1] <= tb)
            j++;
        hb = (o->mesh[j + 1] - o->mesh[j]) / SUB;
    }
    best = fmax(best, golden_max(o, tb - hb, tb + hb));
    pt->max_theta_dot = best + Om;
    /* the section: q' crossing 0 upward, the first on [0, 1) */
    double ts = 0;
    int found = 0;
    double prev_t = 0, prev_v = qdot_at(o, 0);
    for (int k = 1; k <= K && !found; k++) {
        int j = (k - 1) / SUB;
        double t = k == K ? 1.0 : o->mesh[j] + (o->mesh[j + 1] - o->mesh[j])
                                                   * ((k - 1) % SUB + 1) / SUB;
        if (k % SUB == 0 && k < K)
            t = o->mesh[k / SUB];
        double v = qdot_sample(o, j, L[0], (k - 1) % SUB + 1);
        if (prev_v < 0 && v >= 0) {
            ts = bisect_level(o, prev_t, t, 0, 0);
            found = 1;
        }
        prev_t = t, prev_v = v;
    }
    double y[4];
    ss_bvp_eval(o, ts, y);
    if (c->ki_ref > 0 && o->mu > 0 && o->mu != c->ki_ref) {
        /* x is the section state (p, p', q) as the shooting solver's,
         * which the shell's labels hand on; only at kappa_i = 0, where p
         * is unbounded, the frame's (z1 = a, the held torque over
         * -kappa_i,A) */
        double e = o->mu / c->ki_ref, p0 = y[0] / e;
        y[2] = y[2] - y[0] + p0;
        y[0] = p0;
    }
    pt->x[0] = y[0], pt->x[1] = y[1], pt->x[2] = y[2];
    /* quasi-stick time and the phases from the section */
    double stick = 0;
    int nph = 0;
    ss_phase_kind seq[SS_SEQ_MAX];
    double t0 = ts, v0 = qdot_at(o, t0) + Om;
    ss_phase_kind ph = v0 >= eps ? SS_SLIP_POS : v0 <= -eps ? SS_SLIP_NEG
                                                            : SS_STICK;
    seq[nph++] = ph;
    for (int k = 1; k <= K; k++) {
        double t1 = ts + (double)k / K;
        double v1 = qdot_at(o, t1) + Om;
        ss_phase_kind p1 = v1 >= eps ? SS_SLIP_POS : v1 <= -eps ? SS_SLIP_NEG
                                                                : SS_STICK;
        double a = fabs(v0) - eps, b = fabs(v1) - eps;
        if (a < 0 && b < 0)
            stick += t1 - t0;
        else if ((a < 0) != (b < 0)) {
            /* the crossing of |q' + Om| = eps */
            double tc, lo = t0, hi = t1, fl = a;
            for (int i = 0; i < 60; i++) {
                double mid = 0.5 * (lo + hi);
                double fm = fabs(qdot_at(o, mid) + Om) - eps;
                if ((fm < 0) == (fl < 0))
                    lo = mid, fl = fm;
                else
                    hi = mid;
            }
            tc = 0.5 * (lo + hi);
            stick += a < 0 ? tc - t0 : t1 - tc;
        }
        if (p1 != ph && nph < SS_SEQ_MAX)
            seq[nph++] = p1;
        ph = p1;
        t0 = t1, v0 = v1;
    }
    pt->stick_duration = stick * o->T;
    size_t len = 0, cap = sizeof pt->sequence;
    pt->sequence[0] = '\0';
    for (int i = 0; i < nph && len + 1 < cap; i++) {
        int w = snprintf(pt->sequence + len, cap - len, "%s%s", i ? " " : "",
                         ss_phase_name(seq[i]));
        if (w < 0)
            break;
        len += (size_t)w;
    }
    return SS_OK;
}

/* ---- Hopf hook ----------------------------------------------------------- */

static void hopf_point(const ss_smooth_bvp_ctx *c, const ss_smooth_hopf *h,
                       ss_cont_point *pt)
{
    memset(pt, 0, sizeof *pt);
    ss_params q;
    with_mu(c, h->param, &q);
    pt->param = h->param;
    pt->period = h->period;
    pt->max_theta_dot = q.Omega_0;
    pt->x[0] = h->steady.d[0];
    pt->x[2] = h->steady.d[1];
    /* the steady rotation's multipliers over the period, e^{lambda T};
     * one of the critical pair is the trivial one */
    int dropped = 0;
    for (int i = 0; i < 4; i++) {
        double re = h->steady.lambda_re[i], im = h->steady.lambda_im[i];
        if (!dropped && im > 0 && fabs(re) < 1e-6 * fabs(im)) {
            dropped = 1;
            continue;
        }
        double a = exp(re * h->period);
        pt->mult_re[pt->nmult] = a * cos(im * h->period);
        pt->mult_im[pt->nmult] = a * sin(im * h->period);
        pt->max_abs_multiplier = fmax(pt->max_abs_multiplier, a);
        pt->nmult++;
        if (pt->nmult == 3)
            break;
    }
    pt->stable = 0;
    snprintf(pt->sequence, sizeof pt->sequence, "%s",
             q.Omega_0 >= c->eps_stick ? "slip+" : "stick");
}

static int sm_hopf(void *vc, double mu, double *mu_h, ss_cont_point *pt,
                   ss_error *err)
{
    const ss_smooth_bvp_ctx *c = vc;
    double re0;
    int st = ss_smooth_leading_eigenvalue(&c->base, c->index, mu, &re0,
                                          NULL, err);
    if (st != SS_OK)
        return st;
    double d = 1e-6 * fmax(fabs(mu), 1e-3);
    for (int i = 0; i < 40; i++, d *= 2) {
        for (int s = -1; s <= 1; s += 2) {
            double m2 = mu + s * d, re;
            if (m2 < 0)
                continue;
            if (ss_smooth_leading_eigenvalue(&c->base, c->index, m2, &re,
                                             NULL, NULL) != SS_OK)
                continue;
            if ((re > 0) != (re0 > 0)) {
                ss_smooth_hopf h;
                st = ss_smooth_hopf_locate(&c->base, c->index, mu, m2, 1e-13,
                                           &h, err);
                if (st != SS_OK)
                    return st;
                *mu_h = h.param;
                if (pt)
                    hopf_point(c, &h, pt);
                return SS_OK;
            }
        }
    }
    return ss_error_set(err, SS_NEVER, "no Hopf point near %g", mu);
}

int ss_smooth_bvp_init(ss_bvp_system *sys, ss_bvp_hooks *hk,
                       ss_smooth_bvp_ctx *ctx, const ss_params *p,
                       const char *name, double eps_stick, ss_error *err)
{
    int idx = ss_param_index(name ? name : "beta_v");
    if (idx < 0)
        return ss_error_set(err, SS_EINVAL, "unknown parameter '%s'", name);
    ctx->base = *p;
    ctx->index = idx;
    if (!(eps_stick >= 0)
        && ss_smooth_friction_peak(p, &eps_stick, NULL, NULL) != SS_OK)
        eps_stick = SS_SMOOTH_EPS_STICK_FALLBACK;
    ctx->eps_stick = eps_stick;
    ctx->ki_ref = strcmp(ss_param_name(idx), "kappa_i") == 0
                      && p->kappa_i > 0 ? p->kappa_i : 0;
    sys->n = 4;
    sys->rhs = sm_rhs;
    sys->jac = sm_jac;
    sys->ctx = ctx;
    if (hk) {
        memset(hk, 0, sizeof *hk);
        hk->describe = ss_smooth_bvp_describe;
        hk->hopf = sm_hopf;
        hk->ctx = ctx;
        hk->mu_min = 0;  /* every parameter is non-negative */
        hk->mu_max = HUGE_VAL;
        hk->predict = ss__smooth_stiff_predict;
    }
    return SS_OK;
}

/* ---- the first cycle ----------------------------------------------------- */

typedef struct sampler {
    gsl_odeiv2_driver *d;
    double t, T, y[4];
    int failed;
    const ss_smooth_bvp_watch *w;
    unsigned long steps;   /* rk8pd's since the last rewind */
    int stopped;           /* by w, at t */
} sampler;

static int ode_f(double t, const double y[], double f[], void *vc)
{
    (void)t;
    return ss_smooth_rotating_rhs(vc, y, f) == SS_OK ? GSL_SUCCESS
                                                     : GSL_EBADFUNC;
}

static int sample_fn(double t, double *y, void *vs)
{
    sampler *s = vs;
    double target = t * s->T;
    if (ss__watch_stops(s->w, s->t, s->T, s->steps))
        return s->stopped = 1;
    if (target > s->t) {
        int gs = ss__driver_apply(s->d, &s->t, target, s->y);
        s->steps += s->d->n;  /* (the driver counts from 0 each call) */
        if (gs != GSL_SUCCESS)
            return s->failed = 1;
    }
    memcpy(y, s->y, sizeof s->y);
    return 0;
}

static double qdot_range(const ss_bvp_orbit *o)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int g = 0; g < o->ntst * o->ncol; g++) {
        lo = fmin(lo, o->u[(size_t)g * 4 + 3]);
        hi = fmax(hi, o->u[(size_t)g * 4 + 3]);
    }
    return hi - lo;
}

/* bo, or the defaults, with the mesh's sizes filled in where 0. */
static void resolved_opts(const ss_bvp_opts *bo, ss_bvp_opts *op)
{
    if (bo)
        *op = *bo;
    else
        ss_bvp_opts_default(op);
    if (op->ntst <= 0)
        op->ntst = SS_BVP_DEFAULT_NTST;
    if (op->ncol <= 0)
        op->ncol = SS_BVP_DEFAULT_NCOL;
}

/* One period T of the flow at p from the rotating-frame state yr sampled
 * onto the mesh of o (allocated here): by rk8pd, or where sf is given by
 * the stiff flow (bsimp, smooth_bvp_stiff.c) on a first mesh from its own
 * steps; as many intervals as the sampled cycle's error estimate asks for
 * (at least NTST), the density read again off each new sample (a coarse
 * mesh misses the sharp ends of a long quasi-stick), the last round on
 * twice as many intervals (Newton's basin is small on a coarse mesh of a
 * stiff cycle); *want the mesh wanted.  In kappa_i's frame the samples are
 * put into it (ss_smooth_bvp_to_frame).  w (NULL: none) is asked before
 * every sample (sf carries its own) and checked between the rounds. */
static int sample_period(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                         const ss_params *pp, const double yr[4], double T,
                         double mu, double rtol, double atol,
                         ss__stiff_flow *sf, const ss_smooth_bvp_watch *w,
                         ss_bvp_orbit *o, int *want_out, ss_error *err)
{
    ss_bvp_opts op = *bo;
    ss_params p = *pp;
    int st;
    gsl_odeiv2_system gs = {ode_f, NULL, 4, &p};
    sampler sm;
    memset(&sm, 0, sizeof sm);
    sm.w = w;
    if (!sf)
        sm.d = ss__driver_alloc_standard_new(&gs, gsl_odeiv2_step_rk8pd,
                                             1e-3, atol, rtol, 1, 0);
    sm.T = T;
    memcpy(sm.y, yr, sizeof sm.y);
    int (*sample)(double, double *, void *) = sf ? ss__stiff_flow_sample
                                                  : sample_fn;
    void *sctx = sf ? (void *)sf : (void *)&sm;
    if ((st = ss_bvp_orbit_alloc(o, 4, op.ntst, op.ncol)) != SS_OK) {
        if (sm.d)
            gsl_odeiv2_driver_free(sm.d);
        return ss_error_set(err, st, "cannot allocate the orbit");
    }
    ss_error es = {0, ""};
    if (sf && ss__stiff_flow_mesh(sf, o->ntst, o->mesh, &es) != SS_OK) {
        ss_bvp_orbit_free(o);
        if (err)
            *err = es;
        return es.status;
    }
    st = sf || sm.d ? ss_bvp_orbit_sample(o, sample, sctx) : 1;
    double tol = op.mesh_tol > 0 ? op.mesh_tol : SS_BVP_DEFAULT_MESH_TOL;
    int want = op.ntst, round = 0, between = 0;
    for (; round < 3 && !st; round++) {
        if (w && w->stop && *w->stop) {
            st = between = 1;
            break;
        }
        double D = ss_bvp_mesh_density(o);
        double need = 1.2 * D / pow(tol, 1.0 / (op.ncol + 1));
        if (op.mesh_tol >= 0 && isfinite(D) && need > want)
            want = (int)fmin(ceil(need), 16.0 * op.ntst);
        int fine = round == 2 ? (int)fmin(2.0 * want, 32.0 * op.ntst) : want;
        st = ss_bvp_adapt(o, fine, NULL) != SS_OK;
        if (!st) {
            if (sf)
                ss__stiff_flow_rewind(sf);
            else {
                gsl_odeiv2_driver_reset(sm.d);
                sm.t = 0;
                sm.steps = 0;
                memcpy(sm.y, yr, sizeof sm.y);
            }
            st = ss_bvp_orbit_sample(o, sample, sctx);
        }
    }
    if (sm.d)
        gsl_odeiv2_driver_free(sm.d);
    double ts = sm.t;
    int stopped = between || sm.stopped || (sf && ss__stiff_flow_stopped(sf,
                                                                     &ts));
    if (st)
        ss_bvp_orbit_free(o);
    if (st && stopped)
        return between ? ss_error_set(err, SS_EINTERRUPT, "collocation's "
                                      "start: interrupted after %d of the "
                                      "period's 4 samplings onto the mesh",
                                      round + 1)
                       : ss_error_set(err, SS_EINTERRUPT, "collocation's "
                                      "start: the period's integration (%s,"
                                      " sampling %d of 4) interrupted at "
                                      "t = %.17g of %.17g s",
                                      sf ? "bsimp" : "rk8pd", round + 1, ts,
                                      T);
    if (st)
        return ss_error_set(err, SS_ESTEP, "integrating the first cycle "
                            "failed");
    o->T = T;
    o->mu = mu;
    const ss_smooth_bvp_ctx *c = sys->ctx;
    if (c->ki_ref > 0 && mu != c->ki_ref) {
        size_t nodes = (size_t)o->ntst * o->ncol + 1;
        for (size_t i = 0; i < nodes; i++) {
            double y[4];
            memcpy(y, o->u + 4 * i, sizeof y);
            ss_smooth_bvp_to_frame(c, mu, y, o->u + 4 * i);
        }
    }
    *want_out = want;
    return SS_OK;
}

/* The non-trivial multipliers' moduli of o, descending (n - 1 of them). */
static int moduli(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                  double *a, ss_error *err)
{
    double re[SS_BVP_NMAX], im[SS_BVP_NMAX];
    int tr = -1, k = 0;
    int st = ss_bvp_multipliers(sys, o, re, im, &tr, err);
    for (int i = 0; st == SS_OK && i < sys->n; i++)
        if (i != tr)
            a[k++] = hypot(re[i], im[i]);
    return st;
}

/* A stiff cycle's answer, on the mesh kept, against the cycle converged
 * on the finer mesh before it (twice the intervals, or the same orbit
 * where the coarser mesh failed): periods within 1e-7 relative, the
 * multipliers' moduli within 1e-3 (1 + |mu|), so that a cycle the mesh
 * does not resolve (a multiplier of -1649 on 253 intervals at W = 1e9,
 * started from the section itself, where 506 give 4e-10) is named instead
 * of reported. */
static int mesh_independent(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                            const ss_bvp_orbit *fine, ss_error *err)
{
    double a[SS_BVP_NMAX], b[SS_BVP_NMAX];
    int st = moduli(sys, o, a, err);
    if (st == SS_OK)
        st = moduli(sys, fine, b, err);
    if (st != SS_OK)
        return st;
    double d = 0;
    for (int i = 0; i + 1 < sys->n; i++)
        d = fmax(d, fabs(a[i] - b[i]) / (1 + fmax(a[i], b[i])));
    double dT = fabs(o->T - fine->T) / o->T;
    if (d <= 1e-3 && dT <= 1e-7)
        return SS_OK;
    return ss_error_set(err, SS_EMAXITER, "collocation: on %d and %d mesh "
                        "intervals the periods differ by %.3g relative and "
                        "the multipliers' moduli by %.3g (largest %.6g "
                        "against %.6g): not resolved by the mesh, no cycle "
                        "reported (--ntst, --mesh-tol)", o->ntst, fine->ntst,
                        dT, d, a[0], b[0]);
}

/* Newton at o->mu on the sampled cycle's fine mesh, then on the mesh
 * wanted (kept on the fine one where that fails), then once more on a mesh
 * adapted to the solution (stiff: kept before it where that fails, and
 * the answer checked against the fine mesh's, mesh_independent).  o is
 * freed on failure. */
static int newton_passes(const ss_bvp_system *sys, const ss_bvp_opts *op,
                         ss_bvp_orbit *o, int want, int stiff,
                         const ss_smooth_bvp_watch *w, ss_error *err)
{
    int st;
    ss_bvp_opts op2 = *op;
    op2.newton_max = 40;
    ss_bvp_orbit fine0 = {0};
    for (int pass = 0; pass < 3; pass++) {
        if (w && w->stop && *w->stop) {
            ss_bvp_orbit_free(o);
            ss_bvp_orbit_free(&fine0);
            return ss_error_set(err, SS_EINTERRUPT, "collocation's start: "
                                "interrupted before Newton's pass %d of 3 "
                                "on the mesh (%d intervals)", pass + 1,
                                o->ntst);
        }
        if (pass > 0) {
            ss_bvp_orbit keep = {0};
            int fallback = pass == 1 || stiff;
            if (fallback && ss_bvp_orbit_copy(&keep, o) != SS_OK) {
                ss_bvp_orbit_free(o);
                ss_bvp_orbit_free(&fine0);
                return ss_error_set(err, SS_ENOMEM, "out of memory");
            }
            st = ss_bvp_adapt(o, pass == 1 ? want : 0, NULL);
            if (st == SS_OK)
                st = ss_bvp_newton(sys, &op2, o, NULL, err);
            if (fallback && st != SS_OK) {
                /* the coarse mesh would not do: keep the fine one */
                ss_bvp_orbit_free(o);
                *o = keep;
                st = SS_OK;
            } else
                ss_bvp_orbit_free(&keep);
        } else {
            st = ss_bvp_newton(sys, &op2, o, NULL, err);
            if (st == SS_OK && stiff && ss_bvp_orbit_copy(&fine0, o) != SS_OK)
                st = ss_error_set(err, SS_ENOMEM, "out of memory");
        }
        if (st != SS_OK) {
            ss_bvp_orbit_free(o);
            ss_bvp_orbit_free(&fine0);
            return st;
        }
    }
    if (stiff)
        st = mesh_independent(sys, o, &fine0, err);
    ss_bvp_orbit_free(&fine0);
    if (st != SS_OK)
        ss_bvp_orbit_free(o);
    return st;
}

int ss_smooth_bvp_from_attractor(const ss_bvp_system *sys,
                                 const ss_bvp_opts *bo, double rtol,
                                 double atol, const double x0[4],
                                 double t_skip, ss_bvp_orbit *o,
                                 ss_error *err)
{
    return ss_smooth_bvp_from_attractor_watched(sys, bo, rtol, atol, x0,
                                                t_skip, NULL, o, err);
}

/* A flow of the section map (smooth_cycles.c) stopped: SS_EINTERRUPT,
 * its message (in *err) put after where in the start it was */
static int flow_interrupted(const char *where, ss_error *err)
{
    char m[sizeof err->message] = "";
    if (err)
        snprintf(m, sizeof m, "%s", err->message);
    return ss_error_set(err, SS_EINTERRUPT, "collocation's start, %s: %s",
                        where, m);
}

int ss_smooth_bvp_from_attractor_watched(const ss_bvp_system *sys,
                                         const ss_bvp_opts *bo, double rtol,
                                         double atol, const double x0[4],
                                         double t_skip,
                                         const ss_smooth_bvp_watch *w,
                                         ss_bvp_orbit *o, ss_error *err)
{
    const ss_smooth_bvp_ctx *c = sys->ctx;
    ss_params p = c->base;
    ss_bvp_opts op;
    resolved_opts(bo, &op);
    if (!(rtol > 0))
        rtol = 1e-10;
    if (!(atol > 0))
        atol = 1e-10;
    const char *name = ss_param_name(c->index);
    double mu = ((const double *)&p)[c->index];
    ss_smooth_steady ss;
    int have_steady = ss_smooth_steady_state(&p, &ss, NULL) == SS_OK;
    ss_smooth_cycle_opts so;
    ss_smooth_cycle_opts_default(&so);
    so.rtol = rtol, so.atol = atol;
    if (w) {
        so.stop = w->stop;
        so.on_progress = w->on_progress;
        so.progress_ctx = w->progress_ctx;
    }
    double y[4], xs[3] = {0, 0, 0};
    ss_smooth_to_rotating(&p, 0, x0, y);
    /* rk8pd's steps in quasi-stick are held by stability to about 3.5 /
     * lambda_s, lambda_s = (beta_v + W F'(0)) / J_B the creep's damping
     * rate (eqs. (2), (6): F'(0) = beta (1 + A)); where the transient alone
     * would take more steps than the section map's budget the problem is
     * stiff from the start, and the explicit attempt (1e6 steps, a second)
     * is skipped */
    double t_tr = t_skip > 0 ? t_skip : 300;
    double lam_s = (p.beta_v + p.W * p.beta * (1 + p.A)) / p.J_B;
    int st = lam_s * t_tr / 3.5 > (double)SS_SMOOTH_CYCLE_MAX_STEPS
                 ? ss_error_set(err, SS_EMAXITER, "stiff: creep damping "
                                "rate %.3g /s", lam_s)
                 : ss_smooth_flow_to_section(&p, &so, y, t_tr, xs, NULL,
                                             err);
    if (st == SS_EINTERRUPT)
        return flow_interrupted("the transient (rk8pd)", err);
    ss_smooth_return r;
    double Px[3];
    memset(&r, 0, sizeof r);
    if (st == SS_OK)
        st = ss_smooth_return_map(&p, &so, xs, Px, NULL, &r, err);
    if (st == SS_EINTERRUPT)
        return flow_interrupted("the first return (rk8pd)", err);
    /* stiff (W = 1e9, J_B = 1e-6): rk8pd stopped at its stability limit;
     * the attractor by the auto stepper, one period by bsimp
     * (smooth_bvp_stiff.c) */
    ss__stiff_flow *sf = NULL;
    double yr[4] = {xs[0], xs[1], xs[2], 0};
    if (st == SS_EMAXITER) {
        int k = 1;
        st = ss__smooth_stiff_attractor(&p, x0, t_skip > 0 ? t_skip : 300,
                                        w, yr, &r.period, &k, err);
        int stopped = 0;
        if (st == SS_OK
            && !(sf = ss__stiff_flow_new(&p, yr, r.period, w, &stopped)))
            st = stopped ? ss_error_set(err, SS_EINTERRUPT, "collocation's "
                                        "start: the stiff period's first "
                                        "half (bsimp) interrupted")
                         : ss_error_set(err, SS_ENOMEM, "out of memory");
    }
    if (st == SS_NEVER && !sf)
        return ss_error_set(err, SS_NEVER, "at %s = %.10g the motion settles "
                            "into the steady rotation (theta_dot no longer "
                            "crosses Omega_0): no cycle is reached", name, mu);
    if (st != SS_OK)
        return st;
    /* the oscillation left after the transient: a damped spiral into a
     * stable steady rotation still crosses the section, but its excursion
     * keeps shrinking */
    if (!sf && have_steady && ss.stable) {
        double dev = fmax(fabs(yr[0] - ss.d[0]), fabs(yr[2] - ss.d[1]));
        double scale = fabs(ss.d[0]) + fabs(ss.d[1]) + 1;
        if (r.max_theta_dot - p.Omega_0 < 1e-4 * (1 + p.Omega_0)
            || dev < 1e-6 * scale)
            return ss_error_set(err, SS_NEVER, "at %s = %.10g the motion "
                                "settles into the steady rotation (stable: "
                                "leading eigenvalue %.6g%+.6gi; theta_dot at "
                                "most %.3g above Omega_0): no cycle is "
                                "reached", name, mu, ss.lambda_re[3],
                                ss.lambda_im[3],
                                r.max_theta_dot - p.Omega_0);
    }
    /* the cycle closed by shooting where the transient has not yet
     * converged onto it (a multiplier near 1): Newton on the section map
     * from the state reached; where that fails, the state as it is */
    if (!sf) {
        ss_smooth_orbit so2;
        ss_error e2;
        int st2 = ss_smooth_orbit_newton(&p, &so, xs, &so2, &e2);
        if (st2 == SS_EINTERRUPT) {
            if (err)
                *err = e2;
            return flow_interrupted("Newton on the section map (rk8pd)",
                                    err);
        }
        if (st2 == SS_OK
            && so2.max_theta_dot - p.Omega_0 > 1e-4 * (1 + p.Omega_0)) {
            memcpy(xs, so2.x, sizeof so2.x);
            r.period = so2.period;
        }
        yr[0] = xs[0], yr[1] = xs[1], yr[2] = xs[2];
    }
    /* one period sampled onto the mesh: rk8pd, or the stiff flow (bsimp)
     * on a first mesh from its own steps */
    int want, stiff = sf != NULL;
    st = sample_period(sys, &op, &p, yr, r.period, mu, rtol, atol, sf, w, o,
                       &want, err);
    ss__stiff_flow_free(sf);
    if (st != SS_OK || (st = newton_passes(sys, &op, o, want, stiff, w, err))
                           != SS_OK)
        return st;
    if (!(qdot_range(o) > 1e-6 * (1 + p.Omega_0))) {
        ss_bvp_orbit_free(o);
        return ss_error_set(err, SS_NEVER, "at %s = %.10g the cycle found "
                            "is the steady rotation itself (theta_dot range "
                            "%.3g): no cycle", name, mu, qdot_range(o));
    }
    return SS_OK;
}

int ss_smooth_bvp_through(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                          double mu, const double xs[3], int solve,
                          ss_bvp_orbit *o, ss_error *err)
{
    const ss_smooth_bvp_ctx *c = sys->ctx;
    ss_params p;
    with_mu(c, mu, &p);
    ss_bvp_opts op;
    resolved_opts(bo, &op);
    ss_smooth_cycle_opts so;
    ss_smooth_cycle_opts_default(&so);
    so.rtol = so.atol = 1e-10;
    double Px[3];
    ss_smooth_return r;
    int st = ss_smooth_return_map(&p, &so, xs, Px, NULL, &r, err);
    if (st == SS_NEVER)
        return ss_error_set(err, SS_NEVER, "at %s = %.17g the section state "
                            "(%.17g, %.17g, %.17g) does not return to the "
                            "section: not a cycle of these parameters",
                            ss_param_name(c->index), mu, xs[0], xs[1],
                            xs[2]);
    if (st != SS_OK)
        return st;
    double yr[4] = {xs[0], xs[1], xs[2], 0};
    int want;
    if ((st = sample_period(sys, &op, &p, yr, r.period, mu, so.rtol, so.atol,
                            NULL, NULL, o, &want, err)) != SS_OK)
        return st;
    if (!solve)
        return ss_bvp_adapt(o, want, NULL) == SS_OK
                   ? SS_OK
                   : (ss_bvp_orbit_free(o),
                      ss_error_set(err, SS_ENOMEM, "out of memory"));
    return newton_passes(sys, &op, o, want, 0, NULL, err);
}

typedef struct mode {
    const ss_smooth_hopf *h;
    int what;   /* 0 the equilibrium, 1 the mode */
    const ss_smooth_bvp_ctx *c;   /* its frame (linear: the mode's too) */
} mode;

static int mode_fn(double t, double *y, void *vm)
{
    mode *m = vm;
    double c = cos(2 * M_PI * t), s = sin(2 * M_PI * t);
    double eq[4] = {m->h->steady.d[0], 0, m->h->steady.d[1], 0};
    for (int i = 0; i < 4; i++)
        y[i] = m->what ? m->h->v_re[i] * c - m->h->v_im[i] * s : eq[i];
    double z[4];
    ss_smooth_bvp_to_frame(m->c, m->h->param, y, z);
    memcpy(y, z, sizeof z);
    return 0;
}

int ss_smooth_bvp_hopf_start(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                             const ss_smooth_hopf *h, ss_bvp_orbit *o,
                             ss_bvp_orbit *tan, ss_error *err)
{
    ss_bvp_opts op;
    resolved_opts(bo, &op);
    if (ss_bvp_orbit_alloc(o, 4, op.ntst, op.ncol) != SS_OK)
        return ss_error_set(err, SS_ENOMEM, "cannot allocate the orbit");
    if (ss_bvp_orbit_alloc(tan, 4, op.ntst, op.ncol) != SS_OK) {
        ss_bvp_orbit_free(o);
        return ss_error_set(err, SS_ENOMEM, "cannot allocate the orbit");
    }
    mode m0 = {h, 0, sys->ctx}, m1 = {h, 1, sys->ctx};
    ss_bvp_orbit_sample(o, mode_fn, &m0);
    ss_bvp_orbit_sample(tan, mode_fn, &m1);
    o->T = h->period;
    o->mu = h->param;
    tan->T = 0;
    tan->mu = 0;
    return SS_OK;
}

/* ---- kappa_i = 0 in kappa_i's frame -------------------------------------- */

/* At kappa_i = 0 the frame's z1 is constant, a: the integrator holds the
 * torque -c a, and every a has its cycle (the model at Omega_0' = Omega_0
 * - c a / kappa_p).  The collocation system at mu = 0 is singular there
 * (z1's periodicity is implied by z1' = 0, and the branch meets that
 * family of cycles transversally), so the point is solved as its own
 * problem: the reduced field in w = (z2, z3, z4) with a fixed, and a the
 * root of the mean-speed condition int_0^1 z2 dt = 0 (z1's periodicity
 * divided by e, the limit of the branch's condition). */
typedef struct held {
    const ss_smooth_bvp_ctx *c;
    double a;
} held;

static int held_rhs(void *vh, double mu, const double *w, double *f)
{
    (void)mu;
    const held *h = vh;
    ss_params q;
    with_mu(h->c, 0, &q);
    double z[4] = {h->a, w[0], w[1], w[2]}, fz[4];
    int st = frame_rhs(h->c, &q, z, fz);
    memcpy(f, fz + 1, 3 * sizeof *f);
    return st != SS_OK;
}

static int held_jac(void *vh, double mu, const double *w, double *J,
                    double *fmu)
{
    (void)mu;
    const held *h = vh;
    ss_params q;
    with_mu(h->c, 0, &q);
    double z[4] = {h->a, w[0], w[1], w[2]}, Jz[16];
    frame_jacobian(h->c, &q, z, Jz);
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            J[3 * r + k] = Jz[4 * (r + 1) + k + 1];
    if (fmu)
        memset(fmu, 0, 3 * sizeof *fmu);
    return 0;
}

/* int_0^1 w[0] dt by the Gauss points (exact on the collocation
 * polynomial of degree m against m points) */
static double mean_speed(const ss_bvp_orbit *o)
{
    ss__bvp_basis b;
    ss__bvp_basis_init(o->ncol, &b);
    int m = o->ncol, n = o->n;
    double *v = malloc((size_t)o->ntst * m * n * sizeof *v), s = 0;
    if (!v)
        return NAN;
    ss__bvp_at_gauss(o, &b, 0, v);
    for (int j = 0; j < o->ntst; j++) {
        double sj = 0;
        for (int i = 0; i < m; i++)
            sj += b.w[i] * v[((size_t)j * m + i) * n];
        s += (o->mesh[j + 1] - o->mesh[j]) * sj;
    }
    free(v);
    return s;
}

/* The reduced cycle at a (o3 its guess, replaced on success) and its
 * mean speed. */
static int held_solve(held *h, double a, const ss_bvp_opts *bo,
                      ss_bvp_orbit *o3, double *g, ss_error *err)
{
    ss_bvp_system s3 = {3, held_rhs, held_jac, h};
    ss_bvp_orbit t = {0};
    if (ss_bvp_orbit_copy(&t, o3) != SS_OK)
        return ss_error_set(err, SS_ENOMEM, "out of memory");
    h->a = a;
    ss_bvp_opts op = *bo;
    op.newton_max = 40;
    int st = ss_bvp_newton(&s3, &op, &t, NULL, err);
    if (st == SS_OK) {
        ss_bvp_orbit_free(o3);
        *o3 = t;
        *g = mean_speed(o3);
    } else
        ss_bvp_orbit_free(&t);
    return st;
}

int ss_smooth_bvp_ki_zero(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                          const ss_bvp_orbit *near, ss_bvp_orbit *o,
                          double mult_re[3], double mult_im[3],
                          ss_error *err)
{
    const ss_smooth_bvp_ctx *c = sys->ctx;
    if (!(c->ki_ref > 0) || near->n != 4)
        return ss_error_set(err, SS_EINVAL, "kappa_i = 0: not in kappa_i's "
                            "frame");
    ss_bvp_opts op;
    resolved_opts(bo, &op);
    ss_bvp_orbit o3 = {0};
    if (ss_bvp_orbit_alloc(&o3, 3, near->ntst, near->ncol) != SS_OK)
        return ss_error_set(err, SS_ENOMEM, "out of memory");
    size_t nn = (size_t)near->ntst * near->ncol + 1;
    double a = 0;
    memcpy(o3.mesh, near->mesh, (size_t)(near->ntst + 1) * sizeof *o3.mesh);
    for (size_t g = 0; g < nn; g++) {
        memcpy(o3.u + 3 * g, near->u + 4 * g + 1, 3 * sizeof *o3.u);
        if (g + 1 < nn)
            a += near->u[4 * g] / (double)(nn - 1);
    }
    o3.T = near->T;
    o3.mu = 0;
    held h = {c, a};
    double g0, g1, a0 = a, a1 = a + 1e-7 * (1 + fabs(a));
    int st = held_solve(&h, a0, &op, &o3, &g0, err);
    if (st == SS_OK)
        st = held_solve(&h, a1, &op, &o3, &g1, err);
    /* the secant on a: g is smooth in a (the held torque moves the
     * model's top speed) */
    int it = 0;
    for (; st == SS_OK && it < 30; it++) {
        if (!(g1 != g0))
            break;
        double a2 = a1 - g1 * (a1 - a0) / (g1 - g0), g2;
        st = held_solve(&h, a2, &op, &o3, &g2, err);
        a0 = a1, g0 = g1, a1 = a2, g1 = g2;
        if (fabs(a1 - a0) <= 1e-13 * (1 + fabs(a1)))
            break;
    }
    if (st == SS_OK && !(fabs(g1) <= 1e-9 * (1 + fabs(c->base.Omega_0))))
        st = ss_error_set(err, SS_EMAXITER, "kappa_i = 0: the mean-speed "
                          "condition left at %.3g rad/s after %d secant "
                          "steps on the held torque", g1, it);
    double re[3], im[3];
    int tr = -1;
    if (st == SS_OK) {
        ss_bvp_system s3 = {3, held_rhs, held_jac, &h};
        h.a = a1;
        st = ss_bvp_multipliers(&s3, &o3, re, im, &tr, err);
    }
    if (st == SS_OK && (st = ss_bvp_orbit_alloc(o, 4, o3.ntst, o3.ncol))
                           != SS_OK)
        st = ss_error_set(err, SS_ENOMEM, "out of memory");
    if (st == SS_OK) {
        memcpy(o->mesh, o3.mesh, (size_t)(o3.ntst + 1) * sizeof *o->mesh);
        for (size_t g = 0; g < nn; g++) {
            o->u[4 * g] = a1;
            memcpy(o->u + 4 * g + 1, o3.u + 3 * g, 3 * sizeof *o->u);
        }
        o->T = o3.T;
        o->mu = 0;
        /* the monodromy is block triangular (z1' = 0): the held torque's
         * 1 first, then the reduced cycle's two less its flow's 1 */
        mult_re[0] = 1, mult_im[0] = 0;
        for (int i = 0, k = 1; i < 3; i++)
            if (i != tr)
                mult_re[k] = re[i], mult_im[k] = im[i], k++;
    }
    ss_bvp_orbit_free(&o3);
    return st;
}
