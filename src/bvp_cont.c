/* bvp_cont.c: pseudo-arclength continuation of collocation orbits in one
 * parameter (stickslip/bvp.h).
 *
 * Unknowns U = (u, T, mu); the norm weighs u by 1 / max|u| (recomputed at
 * every accepted point, so that a branch over decades of mu keeps its
 * steps relative), T by 1 / T_0 and mu by 1 / sigma, sigma a tenth of the
 * interval.  A step predicts U + h U', corrects by Newton on the
 * collocation equations, the phase condition against the prediction and
 * the hyperplane through it orthogonal to U'.  It is refused (h halved)
 * when Newton fails, when the correction is longer than the step, or when
 * the tangent turns by more than about 25 degrees: so a narrow fold pair is
 * walked through, not jumped over.  After 3 Newton iterations or fewer (the
 * last one confirms) the step grows by 1.5, after 4 or 5 by 1.2, after 8
 * or more it shrinks by 0.6. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include "gsl_calls.h"
#include "stickslip/bvp.h"

/* max and min without libm's call (fmax is one on plain x86-64, for its
 * NaN rule, which these keep: a NaN b leaves a) */
static inline double maxd(double a, double b) { return b > a ? b : a; }
static inline double mind(double a, double b) { return b < a ? b : a; }

#define COS_MAX_TURN 0.9       /* cos of the largest turn of the tangent */
#define AMP_HOPF 1e-7          /* relative amplitude: the equilibrium */
#define FOLD_MU_SHARE 1e-6     /* a fold's tangent: parameter share below */
#define STAIR_RES 1e-7         /* a parameter turn this small (relative):
                                  below the discretisation's resolution */
#define STAIR_BAND 1e-6        /* the stair's points: within this of it */
#define STAIR_MIN 8            /* a collapse after this many: on a stair */
#define TRACK_STREAK 2         /* after this many steps in a row whose new
                                  mesh failed, a failure there is the
                                  interpolation's: the step is not halved */
#define CREEP_STEP 1.0         /* creeping: steps below 1e4 CREEP_STEP hmin */
#define CREEP_POINTS 200       /* ... this many in a row */

typedef struct cont {
    const ss_bvp_system *sys;
    const ss_bvp_hooks *hk;
    ss_bvp_opts bo;
    ss__bvp_basis b;
    int n, N, m, Nm;
    size_t nu;                  /* Nm n */
    double wu, wT, wmu;
    double *g1, *g2, *row;      /* Gauss-point values, border rows */
    ss__bvp_lu *lu;             /* the corrector's last factorisation */
    double *delta;
    ss_cont_result *res;
    const ss_cont_opts *opts;
    int regular;
    int impatient;              /* correct() gives up when a correction
                                   grows (see there) */
    int chords;                 /* correct() may take chord steps */
    int unlocated;              /* the last fold search did not converge */
    int fix_mu;                 /* correct() at the prediction's mu (a
                                   flow's prediction: see the step) */
} cont;

static size_t nvals(const ss_bvp_orbit *o)
{
    return (size_t)o->ntst * o->ncol * o->n;
}

/* <A, B> in the weighted norm (A, B on the same mesh) */
static double dotw(cont *c, const ss_bvp_orbit *A, const ss_bvp_orbit *B)
{
    ss__bvp_at_gauss(B, &c->b, 0, c->g1);
    double s = ss__bvp_quad_row(A, &c->b, c->g1, 0, NULL);
    return c->wu * s + c->wT * A->T * B->T + c->wmu * A->mu * B->mu;
}

static void axpy(ss_bvp_orbit *y, double a, const ss_bvp_orbit *x)
{
    size_t k = nvals(y) + (size_t)y->n;
    for (size_t i = 0; i < k; i++)
        y->u[i] += a * x->u[i];
    y->T += a * x->T;
    y->mu += a * x->mu;
}

static void normalize(cont *c, ss_bvp_orbit *t)
{
    double s = sqrt(dotw(c, t, t));
    size_t k = nvals(t) + (size_t)t->n;
    for (size_t i = 0; i < k; i++)
        t->u[i] /= s;
    t->T /= s;
    t->mu /= s;
}

static void set_weights(cont *c, const ss_bvp_orbit *U)
{
    double su = 0;
    for (size_t i = 0; i < nvals(U); i++)
        su = maxd(su, fabs(U->u[i]));
    c->wu = 1 / (su > 1e-12 ? su * su : 1e-24);
}

static int realloc_work(cont *c, int N)
{
    c->N = N;
    c->Nm = N * c->m;
    c->nu = (size_t)c->Nm * c->n;
    free(c->g1), free(c->g2), free(c->row), free(c->delta);
    c->g1 = malloc(c->nu * sizeof *c->g1);
    c->g2 = malloc(c->nu * sizeof *c->g2);
    c->row = malloc(2 * (c->nu + 2) * sizeof *c->row);
    c->delta = malloc((c->nu + 2) * sizeof *c->delta);
    return c->g1 && c->g2 && c->row && c->delta ? SS_OK : SS_ENOMEM;
}

/* Newton from U (the prediction, also the phase reference) on the
 * hyperplane <t, U - Up> = 0, or with c->fix_mu at U's mu (t unused).
 * *its: iterations used. */
static int correct(cont *c, ss_bvp_orbit *U, const ss_bvp_orbit *t,
                   int *its, ss_error *err)
{
    const size_t nv = c->nu + 2;
    double *r0 = c->row, *r1 = c->row + nv;
    ss__bvp_at_gauss(U, &c->b, 1, c->g2);           /* phase reference */
    double Tp = U->T, mup = U->mu;
    double us = 0;
    for (size_t i = 0; i < c->nu; i++)
        us = maxd(us, fabs(U->u[i]));
    double du_prev = HUGE_VAL;
    /* the border rows' coefficients depend on the mesh, the phase
     * reference and the tangent only: formed once; each iteration's
     * values are their products with U (the quadrature is linear in U,
     * and U's last node is its first) */
    memset(c->row, 0, 2 * nv * sizeof *c->row);
    double cph = ss__bvp_quad_row(U, &c->b, c->g2, 1, r0), carc = 0;
    if (c->fix_mu)
        r1[c->nu + 1] = 1;
    else {
        ss__bvp_at_gauss(t, &c->b, 0, c->g1);       /* tangent values */
        carc = ss__bvp_quad_row(U, &c->b, c->g1, c->wu, r1);
        r1[c->nu] = c->wT * t->T;
        r1[c->nu + 1] = c->wmu * t->mu;
    }
    int chord = 0;    /* this iteration re-uses the last factorisation */
    for (int it = 1; it <= c->bo.newton_max; it++) {
        double q0 = 0, q1 = 0;    /* int <U, g2>, wu int <U, g1> */
        for (size_t i = 0; i < c->nu; i++) {
            q0 += r0[i] * U->u[i];
            q1 += r1[i] * U->u[i];
        }
        double ph = q0 - cph;
        double ar = c->fix_mu ? U->mu - mup
                              : (q1 - c->wu * carc) + c->wT * t->T * (U->T - Tp)
                                    + c->wmu * t->mu * (U->mu - mup);
        double rhs[2] = {-ph, -ar};
        int st = chord ? ss__bvp_resolve(c->sys, U, c->lu, rhs, c->delta, err)
                       : ss__bvp_solve_lu(c->sys, U, 2, c->row, rhs, 1,
                                          c->delta, NULL, NULL, NULL, c->lu,
                                          err);
        if (st != SS_OK)
            return st;
        for (size_t i = 0; i < c->nu; i++)
            U->u[i] += c->delta[i];
        memcpy(U->u + c->nu, U->u, (size_t)c->n * sizeof *U->u);
        U->T += c->delta[c->nu];
        U->mu += c->delta[c->nu + 1];
        double du = 0;
        for (size_t i = 0; i < c->nu; i++)
            du = maxd(du, fabs(c->delta[i]));
        *its = it;
        if (!(U->T > 0) || !isfinite(U->mu))
            return ss_error_set(err, SS_EMAXITER, "corrector: the period "
                                "went to %g", U->T);
        /* converged when this correction, or the next one as linear
         * convergence at the last rate predicts it (du^2 / du_prev, once
         * du is small: a bound for Newton's, an estimate for chord
         * steps'), is within the tolerance; a first correction has no
         * rate yet (taken as 0, it accepted the stiff W = 1e9 branch's
         * points after one correction of 5.3, 2.5e4 times the tolerance,
         * and their multipliers drifted to 0.89; the AUTO-compared
         * branches' tables are unchanged bit for bit) */
        double next = it > 1 && du < 1e-4 * (1 + us) ? du * du / du_prev
                                                      : du;
        double tl = c->bo.tol * (1 + us);
        /* the period's and the parameter's corrections within the same
         * tolerance (at 1e3 times it, a point next to the Omega_0 fold
         * had its period 1e-9 off, and its multipliers, taken from the
         * tangent solve there, 1.4e-5 off: the fixed-mu problem is near
         * singular next to a fold; no measurable cost on the bench) */
        if ((du <= tl || next <= tl)
            && fabs(c->delta[c->nu]) <= c->bo.tol * (1 + U->T)
            && fabs(c->delta[c->nu + 1]) <= c->bo.tol * (1 + fabs(U->mu)))
            return SS_OK;
        /* a correction larger than the one before: Newton is probably
         * not converging from this prediction; on a step's first try it
         * is refused and halved at once rather than after newton_max
         * iterations (on the bench's beta_v branch 12 of 14 refused steps
         * had run all 12).  Only there: the retries, and the searches for
         * special points, run Newton out, since a correction may grow for
         * a while before it converges (on the W branch at W = 7.15e5,
         * after a mesh adaptation, every step size was refused so) */
        if (c->impatient && it >= 2 && du > du_prev && !chord)
            return ss_error_set(err, SS_EMAXITER, "corrector: the "
                                "correction grows (%.3g after %.3g)", du,
                                du_prev);
        /* chord steps (the Jacobian of the last full iteration, only the
         * right-hand side new: a fifth of the cost) once the correction is
         * small, for as long as each one shrinks the correction by 0.3 or
         * more (measured on the bench's branch at NTST 50: 0.111 s ->
         * 0.099 s).  Only for the branch's steps: a chord solution is
         * within the tolerance, a Newton one far within it, and the
         * searches for special points (Brent on the tangent's mu or a
         * test function, evaluated at corrected points) keep the latter */
        chord = c->chords && du <= 1e-4 * (1 + us)
                && (!chord || du <= 0.3 * du_prev);
        du_prev = du;
    }
    return ss_error_set(err, SS_EMAXITER, "corrector: no convergence in %d "
                        "Newton iterations", c->bo.newton_max);
}

/* The unit tangent at U, oriented along t_old (row: <t_old, .> = 1). */
static int tangent_pq(cont *c, const ss_bvp_orbit *U,
                      const ss_bvp_orbit *told, ss_bvp_orbit *t, double *P,
                      double *Q, ss_error *err)
{
    const size_t nv = c->nu + 2;
    double *r0 = c->row, *r1 = c->row + nv;
    memset(c->row, 0, 2 * nv * sizeof *c->row);
    ss__bvp_at_gauss(U, &c->b, 1, c->g2);
    ss__bvp_quad_row(U, &c->b, c->g2, 1, r0);
    ss__bvp_at_gauss(told, &c->b, 0, c->g1);
    ss__bvp_quad_row(U, &c->b, c->g1, c->wu, r1);
    r1[c->nu] = c->wT * told->T;
    r1[c->nu + 1] = c->wmu * told->mu;
    double rhs[2] = {0, 1};
    int st = ss__bvp_solve(c->sys, U, 2, c->row, rhs, 0, c->delta, P, Q,
                           NULL, err);
    if (st != SS_OK)
        return st;
    memcpy(t->mesh, U->mesh, (size_t)(U->ntst + 1) * sizeof *t->mesh);
    memcpy(t->u, c->delta, c->nu * sizeof *t->u);
    memcpy(t->u + c->nu, t->u, (size_t)c->n * sizeof *t->u);
    t->T = c->delta[c->nu];
    t->mu = c->delta[c->nu + 1];
    normalize(c, t);
    return SS_OK;
}

static int tangent(cont *c, const ss_bvp_orbit *U, const ss_bvp_orbit *told,
                   ss_bvp_orbit *t, ss_error *err)
{
    return tangent_pq(c, U, told, t, NULL, NULL, err);
}

/* Amplitude of U: the largest range of a component over the period, and
 * the signed correlation of U's oscillation with A's (unweighted). */
static double amplitude(const ss_bvp_orbit *U)
{
    double a = 0;
    for (int k = 0; k < U->n; k++) {
        double lo = HUGE_VAL, hi = -HUGE_VAL, s = 0;
        for (int g = 0; g < U->ntst * U->ncol; g++) {
            double v = U->u[(size_t)g * U->n + k];
            lo = mind(lo, v), hi = maxd(hi, v), s = maxd(s, fabs(v));
        }
        a = fmax(a, (hi - lo) / (1 + s));
    }
    return a;
}

/* U's size against the branch's largest so far: the largest ratio of a
 * component's range to that component's largest range on the branch
 * (rmax, updated when upd), over the components that oscillate at all
 * (a component at rest has a range of rounding errors, and so a ratio of
 * order one).  Linear in the cycle's amplitude near a Hopf point, where
 * amplitude() is not: a component that oscillates about zero has a range
 * of order its largest value, and amplitude() stayed near 2 on the
 * Omega_0 branch down to 0.04 of its largest size (issue 22: the passage
 * through the Hopf point was taken for a fold). */
static double rel_size(const ss_bvp_orbit *U, double *rmax, int upd)
{
    double r = 0;
    for (int k = 0; k < U->n && k < SS_BVP_NMAX; k++) {
        double lo = HUGE_VAL, hi = -HUGE_VAL, s = 0;
        for (int g = 0; g < U->ntst * U->ncol; g++) {
            double v = U->u[(size_t)g * U->n + k];
            lo = mind(lo, v), hi = maxd(hi, v), s = maxd(s, fabs(v));
        }
        double d = hi - lo;
        if (upd)
            rmax[k] = maxd(rmax[k], d);
        if (rmax[k] > 1e-9 * s)
            r = maxd(r, d / rmax[k]);
    }
    return r;
}

static double correlation(cont *c, const ss_bvp_orbit *U,
                          const ss_bvp_orbit *A)
{
    double mu_[SS_BVP_NMAX] = {0}, ma[SS_BVP_NMAX] = {0};
    int G = U->ntst * U->ncol, n = U->n;
    ss__bvp_at_gauss(U, &c->b, 0, c->g1);
    ss__bvp_at_gauss(A, &c->b, 0, c->g2);
    for (int j = 0; j < U->ntst; j++)
        for (int i = 0; i < U->ncol; i++) {
            double w = (U->mesh[j + 1] - U->mesh[j]) * c->b.w[i];
            for (int k = 0; k < n; k++) {
                mu_[k] += w * c->g1[(size_t)(j * U->ncol + i) * n + k];
                ma[k] += w * c->g2[(size_t)(j * U->ncol + i) * n + k];
            }
        }
    double s = 0, na = 0;
    for (int j = 0; j < U->ntst; j++)
        for (int i = 0; i < U->ncol; i++) {
            double w = (U->mesh[j + 1] - U->mesh[j]) * c->b.w[i];
            for (int k = 0; k < n; k++) {
                size_t q = (size_t)(j * U->ncol + i) * n + k;
                double du = c->g1[q] - mu_[k], da = c->g2[q] - ma[k];
                /* each component relative to its range in A */
                s += w * du * da;
                na += w * da * da;
            }
        }
    (void)G;
    return na > 0 ? s / na : 0;
}

/* x interpolated onto the mesh of m (same NTST), through tmp */
static int onto(ss_bvp_orbit *x, const ss_bvp_orbit *m, ss_bvp_orbit *tmp)
{
    if (ss_bvp_orbit_copy(tmp, m) != SS_OK)
        return SS_ENOMEM;
    ss_bvp_interpolate(x, tmp);
    return ss_bvp_orbit_copy(x, tmp);
}

/* ---- points ---------------------------------------------------------- */

typedef struct pinfo {
    double re[SS_BVP_NMAX], im[SS_BVP_NMAX];
    int trivial;
    double pd, torus;     /* test functions */
    int npairs;
} pinfo;

static int point_info_pq(cont *c, const ss_bvp_orbit *U, const double *P,
                         const double *Q, pinfo *pi, ss_error *err)
{
    /* the multipliers on a mesh adapted to U: P, Q where U was converged
     * on such a mesh (the branch's points, the mesh adapted to the step's
     * prediction), else by ss_bvp_multipliers_remeshed (bvp_floquet.c);
     * on a mesh adapted to an earlier point they are off by up to 4e-3
     * relative */
    int st = P && Q ? ss__bvp_pencil(U->n, P, Q, pi->re, pi->im,
                                     &pi->trivial, err)
                    : ss_bvp_multipliers_remeshed(c->sys, &c->bo, U, pi->re,
                                                  pi->im, &pi->trivial, err);
    if (st != SS_OK)
        return st;
    double complex_re = 1, complex_im = 0, tor = 1;
    pi->npairs = 0;
    for (int i = 0; i < U->n; i++) {
        if (i == pi->trivial)
            continue;
        double a = pi->re[i] + 1, b = pi->im[i];
        double r = complex_re * a - complex_im * b;
        complex_im = complex_re * b + complex_im * a;
        complex_re = r;
        if (pi->im[i] > 0) {
            tor *= pi->re[i] * pi->re[i] + pi->im[i] * pi->im[i] - 1;
            pi->npairs++;
        }
    }
    pi->pd = complex_re;
    pi->torus = tor;
    return SS_OK;
}

static int point_info(cont *c, const ss_bvp_orbit *U, pinfo *pi,
                      ss_error *err)
{
    return point_info_pq(c, U, NULL, NULL, pi, err);
}

static int emit(cont *c, const ss_bvp_orbit *U, const pinfo *pi,
                const char *label, ss_error *err)
{
    ss_cont_point pt;
    memset(&pt, 0, sizeof pt);
    if (c->hk && c->hk->describe) {
        int st = c->hk->describe(c->hk->ctx, U, &pt, err);
        if (st != SS_OK)
            return st;
    }
    pt.param = U->mu;
    pt.period = U->T;
    pt.label = label;
    pt.nmult = 0;
    pt.max_abs_multiplier = 0;
    pt.stable = 1;
    for (int i = 0; pi && i < U->n; i++) {
        if (i == pi->trivial || pt.nmult >= SS_CONT_NMAX)
            continue;
        pt.mult_re[pt.nmult] = pi->re[i];
        pt.mult_im[pt.nmult] = pi->im[i];
        pt.trivial[pt.nmult] = 0;
        double a = hypot(pi->re[i], pi->im[i]);
        pt.max_abs_multiplier = fmax(pt.max_abs_multiplier, a);
        if (!(a < 1))
            pt.stable = 0;
        pt.nmult++;
    }
    ss_cont_result *r = c->res;
    if (r->npoints == r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 256;
        ss_cont_point *q = realloc(r->points, cap * sizeof *q);
        if (!q)
            return ss_error_set(err, SS_ENOMEM, "out of memory");
        r->points = q;
        r->cap = cap;
    }
    r->points[r->npoints++] = pt;
    if (label)
        r->nspecial++;
    else
        c->regular++;
    if (c->opts->on_point && c->opts->on_point(&pt, c->opts->cb_ctx))
        return ss_error_set(err, SS_EINTERRUPT, "stopped by the caller");
    return SS_OK;
}

/* ---- special points: Brent in arclength ------------------------------ */

typedef struct locate_ctx {
    cont *c;
    const ss_bvp_orbit *U, *t;
    ss_bvp_orbit W, tw;
    int what;            /* 0 fold, 1 period doubling, 2 torus */
    int failed;
    ss_error *err;
    pinfo pi;
} locate_ctx;

static double locate_eval(double s, void *vl)
{
    locate_ctx *l = vl;
    ss_bvp_orbit_copy(&l->W, l->U);
    axpy(&l->W, s, l->t);
    int its;
    if (correct(l->c, &l->W, l->t, &its, l->err) != SS_OK) {
        l->failed = 1;
        return NAN;
    }
    if (l->what == 0) {
        if (tangent(l->c, &l->W, l->t, &l->tw, l->err) != SS_OK) {
            l->failed = 1;
            return NAN;
        }
        return l->tw.mu;
    }
    if (point_info(l->c, &l->W, &l->pi, l->err) != SS_OK) {
        l->failed = 1;
        return NAN;
    }
    return l->what == 1 ? l->pi.pd : l->pi.torus;
}

/* A turn of the parameter within a step whose parameter change is below
 * STAIR_RES of it: the branch runs vertical there, the period and the
 * cycle's shape changing at one parameter value to within the
 * discretisation's resolution (the step's mesh, re-equidistributed at
 * every step, moves the parameter of the discrete cycle by some 1e-8
 * relative: the smooth kappa_i branch with kappa_p = 50 at 1.18407780
 * jittered so, over 1.2e-8, while its period rose 477.41 -> 477.53 s).
 * Such a turn is not a fold the branch can name, nor one to walk
 * through: past it the multipliers, from a monodromy whose stable part
 * is below 1e-300 there, jumped between 0.98 and 4e5 from step to step,
 * and "folds" and "period doublings" came two a step.  The branch ends,
 * named: where, the points within STAIR_BAND of it and their periods,
 * and the folds located before it (the cascade that led there). */
static int stair_stop(cont *c, double muU, double muV, const char *why,
                      ss_error *err)
{
    const ss_cont_result *r = c->res;
    size_t n = 0, nf = 0;
    double tlo = HUGE_VAL, thi = -HUGE_VAL, fhi = NAN, flo = NAN;
    int inband = 1;
    for (size_t i = r->npoints; i-- > 0;) {
        const ss_cont_point *q = &r->points[i];
        if (q->label && strcmp(q->label, "fold") == 0) {
            if (!nf)
                flo = q->param;
            fhi = q->param, nf++;
        }
        if (!inband || q->label)
            continue;
        if (fabs(q->param - muU) <= STAIR_BAND * fabs(muU)) {
            n++;
            tlo = mind(tlo, q->period), thi = maxd(thi, q->period);
        } else
            inband = 0;
    }
    /* the message holds 255 characters: kept short */
    char w[48];
    if (why)
        snprintf(w, sizeof w, "%s", why);
    else
        snprintf(w, sizeof w, "a turn of %.1g, below the resolution",
                 fabs(muV - muU) / fabs(muU));
    if (nf)
        return ss_error_set(err, SS_STALLED, "the branch turns vertical at "
                            "%.10g (%s): %zu points within %.1g of it, "
                            "period %.7g to %.7g s, a stair not resolved; "
                            "%zu folds before it, %.7g to %.7g", muV, w, n,
                            STAIR_BAND * fabs(muU), tlo, thi, nf, fhi, flo);
    return ss_error_set(err, SS_STALLED, "the branch turns vertical at "
                        "%.10g (%s): %zu points within %.1g of it, period "
                        "%.7g to %.7g s, a stair not resolved; no fold "
                        "before it", muV, w, n, STAIR_BAND * fabs(muU), tlo,
                        thi);
}

/* the regular points at the branch's end within STAIR_BAND of mu */
static size_t stair_points(const cont *c, double mu)
{
    size_t n = 0;
    for (size_t i = c->res->npoints; i-- > 0;) {
        const ss_cont_point *q = &c->res->points[i];
        if (q->label)
            continue;
        if (!(fabs(q->param - mu) <= STAIR_BAND * fabs(mu)))
            break;
        n++;
    }
    return n;
}

/* The special point `what` between U (s = 0) and s = h (V's place, V's
 * parameter muV); emitted.  A fold is emitted only where confirmed: found
 * (Brent converged), the tangent's parameter component there nought (its
 * share of the unit tangent below FOLD_MU_SHARE: the bordered system's
 * null vector has no parameter part) and the parameter there an extremum
 * of the step (U's and V's on one side of it).  Elsewhere the parameter's
 * turn is not a fold the branch can name: it ends there, named (issue 22:
 * the passage through a Hopf point on the Omega_0 branch was labelled a
 * fold at its start and the branch retraced). */
static int locate_emit(cont *c, const ss_bvp_orbit *U, const ss_bvp_orbit *t,
                       double h, int what, double muV, ss_error *err)
{
    static const char *const names[] = {"fold", "period-doubling", "torus"};
    locate_ctx l = {c, U, t, {0}, {0}, what, 0, err, {{0}, {0}, 0, 0, 0, 0}};
    int st = ss_bvp_orbit_copy(&l.W, U);
    if (st == SS_OK)
        st = ss_bvp_orbit_copy(&l.tw, t);
    if (st != SS_OK) {
        ss_bvp_orbit_free(&l.W);
        ss_bvp_orbit_free(&l.tw);
        return ss_error_set(err, SS_ENOMEM, "out of memory");
    }
    gsl_function fn = {locate_eval, &l};
    double f0 = locate_eval(0, &l), f1 = locate_eval(h, &l);
    double s = h;
    if (!l.failed && f0 != 0 && f1 != 0 && (f0 > 0) != (f1 > 0)) {
        gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
        ss_gsl_fn G;
        ss__gsl_fn_init(&G, &fn);
        if (rs && ss__root_set(rs, &G, 0, h) == GSL_SUCCESS) {
            for (int it = 0; it < 60 && !l.failed; it++) {
                if (ss__root_iterate(rs, &G) != GSL_SUCCESS)
                    break;
                double lo = gsl_root_fsolver_x_lower(rs);
                double hi = gsl_root_fsolver_x_upper(rs);
                if (hi - lo <= 1e-12 * h + 1e-15)
                    break;
            }
            s = gsl_root_fsolver_root(rs);
        }
        if (rs)
            gsl_root_fsolver_free(rs);
    } else if (!l.failed)
        s = f0 == 0 ? 0 : h;
    st = SS_OK;
    if (!l.failed)
        locate_eval(s, &l);
    if (l.failed)
        st = SS_OK; /* not located: reported at the step's end */
    if (what == 0) {
        double share = fabs(l.tw.mu) * sqrt(c->wmu);
        double dU = U->mu - l.W.mu, dV = muV - l.W.mu;
        double tol = 1e-10 * fmax(1, fabs(l.W.mu));
        int across = (dU < -tol && dV > tol) || (dU > tol && dV < -tol);
        c->unlocated = l.failed;
        if ((l.failed || !(share < FOLD_MU_SHARE) || across)
            && fabs(muV - U->mu) <= STAIR_RES * fabs(U->mu)) {
            ss_bvp_orbit_free(&l.W);
            ss_bvp_orbit_free(&l.tw);
            c->unlocated = 0;
            return stair_stop(c, U->mu, muV, NULL, err);
        }
        if (l.failed || !(share < FOLD_MU_SHARE) || across) {
            double at = U->mu, sh = l.failed ? NAN : share;
            ss_bvp_orbit_free(&l.W);
            ss_bvp_orbit_free(&l.tw);
            return ss_error_set(err, SS_STALLED, "the parameter turns "
                                "between %.10g and %.10g but no fold is "
                                "confirmed there (%s; the tangent's "
                                "parameter share %.3g)", at, muV,
                                l.failed ? "not located" : "not an extremum "
                                "or the tangent not turned", sh);
        }
    }
    pinfo pi;
    int st2 = point_info(c, l.failed ? U : &l.W, &pi, err);
    if (st2 == SS_OK)
        st = emit(c, l.failed ? U : &l.W, &pi, names[what], err);
    else
        st = st2;
    ss_bvp_orbit_free(&l.W);
    ss_bvp_orbit_free(&l.tw);
    return st;
}

/* ---- the branch ------------------------------------------------------ */

static int hopf_end(cont *c, const ss_bvp_orbit *A, const ss_bvp_orbit *B,
                    double aA, double aB, ss_error *err)
{
    /* mu = mu_H + k a^2 near the Hopf point (B is A's mirror past it, aB
     * its signed amplitude) */
    double muH = fabs(aA * aA - aB * aB) > 0
                     ? A->mu - (A->mu - B->mu) / (aA * aA - aB * aB) * aA * aA
                     : 0.5 * (A->mu + B->mu);
    ss_cont_point pt;
    memset(&pt, 0, sizeof pt);
    int have = 0;
    if (c->hk && c->hk->hopf) {
        double m2;
        ss_error e2 = {0, ""};
        if (c->hk->hopf(c->hk->ctx, muH, &m2, &pt, &e2) == SS_OK)
            muH = m2, have = 1;
    }
    if (!have) {
        pt.param = muH;
        pt.period = A->T;
    }
    pt.label = "hopf";
    ss_cont_result *r = c->res;
    if (r->npoints == r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 256;
        ss_cont_point *q = realloc(r->points, cap * sizeof *q);
        if (!q)
            return ss_error_set(err, SS_ENOMEM, "out of memory");
        r->points = q, r->cap = cap;
    }
    r->points[r->npoints++] = pt;
    r->nspecial++;
    if (c->opts->on_point && c->opts->on_point(&pt, c->opts->cb_ctx))
        return ss_error_set(err, SS_EINTERRUPT, "stopped by the caller");
    return ss_error_set(err, SS_NEVER, "the cycle shrinks onto the "
                        "equilibrium: the branch ends at a Hopf point at "
                        "%.10g (period %.10g)", pt.param, pt.period);
}

static int cont_run(const ss_bvp_system *sys, const ss_bvp_opts *bopts,
                    const ss_bvp_hooks *hooks, const ss_bvp_orbit *o0,
                    const ss_bvp_orbit *tan0, const ss_bvp_restart *rs,
                    const ss_cont_opts *opts, ss_cont_result *res,
                    ss_error *err);

int ss_bvp_continue(const ss_bvp_system *sys, const ss_bvp_opts *bopts,
                    const ss_bvp_hooks *hooks, const ss_bvp_orbit *o0,
                    const ss_bvp_orbit *tan0, const ss_cont_opts *opts,
                    ss_cont_result *res, ss_error *err)
{
    return cont_run(sys, bopts, hooks, o0, tan0, NULL, opts, res, err);
}

int ss_bvp_continue_restart(const ss_bvp_system *sys,
                            const ss_bvp_opts *bopts,
                            const ss_bvp_hooks *hooks, const ss_bvp_orbit *o0,
                            const ss_bvp_restart *rs,
                            const ss_cont_opts *opts, ss_cont_result *res,
                            ss_error *err)
{
    if (rs->solve && !rs->prev) {
        memset(res, 0, sizeof *res);
        return res->stop_reason = ss_error_set(err, SS_EINVAL, "a restart "
                                               "from a guess needs the "
                                               "point before it");
    }
    return cont_run(sys, bopts, hooks, o0, NULL, rs, opts, res, err);
}

/* The start of a restarted branch (ss_bvp_restart): U (o0) corrected
 * where it is a guess, its tangent t along the secant from rs->prev (or
 * toward opts->to), the first step *h, U's multipliers into pU, and U
 * emitted or counted.  c->regular < 0 on return: U is on the end of [lo,
 * hi] and the branch heads out of it (nothing to do). */
static int restart(cont *c, ss_bvp_orbit *U, ss_bvp_orbit *t,
                   const ss_bvp_restart *rs, const ss_cont_opts *opts,
                   double lo, double hi, double hmin, double hmax, double *h,
                   double *rmax, pinfo *pU, ss_error *err)
{
    ss_bvp_orbit e = {0};
    int st = ss_bvp_orbit_copy(&e, U);
    if (st != SS_OK) {
        ss_bvp_orbit_free(&e);
        return ss_error_set(err, SS_ENOMEM, "out of memory");
    }
    if (rs->prev) {
        /* the secant prev -> U, prev on U's mesh (both orbits begin at
         * the same section, so that their phases agree) */
        ss_bvp_interpolate(rs->prev, &e);
        rel_size(&e, rmax, 1);
        double Tp = e.T, mup = e.mu;
        size_t k = nvals(&e) + (size_t)e.n;
        for (size_t i = 0; i < k; i++)
            e.u[i] = U->u[i] - e.u[i];
        e.T = U->T - Tp;
        e.mu = U->mu - mup;
        double len = sqrt(dotw(c, &e, &e));
        if (!(len > 0)) {
            ss_bvp_orbit_free(&e);
            return ss_error_set(err, SS_EINVAL, "the point before the "
                                "restart is the restart's own");
        }
        *h = fmin(fmax(len, hmin), hmax);
        normalize(c, &e);
        if (rs->solve) {
            int its;
            c->impatient = c->chords = 0;
            st = correct(c, U, &e, &its, err);
            if (st == SS_OK)
                set_weights(c, U);
        }
    } else {
        /* the tangent with mu' of the sign of to - from */
        double sigma = 1 / sqrt(c->wmu);
        memset(e.u, 0, (nvals(&e) + (size_t)e.n) * sizeof *e.u);
        e.T = 0;
        e.mu = (opts->to > opts->from ? 1 : -1) / (c->wmu * sigma);
    }
    if (st == SS_OK)
        st = tangent(c, U, &e, t, err);
    ss_bvp_orbit_free(&e);
    if (st != SS_OK)
        return st;
    if (rs->at_fold)
        t->mu = 0;
    double tol = 1e-12 * fmax(1, fabs(U->mu));
    if ((t->mu > 0 && U->mu >= hi - tol) || (t->mu < 0 && U->mu <= lo + tol)) {
        c->regular = -1;
        return SS_OK;
    }
    st = point_info(c, U, pU, err);
    if (st != SS_OK)
        return st;
    if (!rs->emit) {
        c->regular = rs->regular;
        return SS_OK;
    }
    c->regular = rs->regular > 0 ? rs->regular - 1 : 0;
    return emit(c, U, pU, NULL, err);
}

static int cont_run(const ss_bvp_system *sys, const ss_bvp_opts *bopts,
                    const ss_bvp_hooks *hooks, const ss_bvp_orbit *o0,
                    const ss_bvp_orbit *tan0, const ss_bvp_restart *rs,
                    const ss_cont_opts *opts, ss_cont_result *res,
                    ss_error *err)
{
    memset(res, 0, sizeof *res);
    res->stop_reason = SS_OK;
    cont c;
    memset(&c, 0, sizeof c);
    c.sys = sys, c.hk = hooks, c.res = res, c.opts = opts;
    if (bopts)
        c.bo = *bopts;
    else
        ss_bvp_opts_default(&c.bo);
    if (!(c.bo.tol > 0))
        c.bo.tol = SS_BVP_DEFAULT_TOL;
    if (c.bo.newton_max <= 0)
        c.bo.newton_max = 12;
    if (c.bo.adapt_every == 0)
        c.bo.adapt_every = 3;
    if (c.bo.ntst <= 0)
        c.bo.ntst = o0->ntst;
    if (c.bo.mesh_tol == 0)
        c.bo.mesh_tol = SS_BVP_DEFAULT_MESH_TOL;
    c.n = o0->n, c.m = o0->ncol;
    ss__bvp_basis_init(c.m, &c.b);
    ss_bvp_orbit U = {0}, t = {0}, V = {0}, tv = {0}, kv = {0};
    int have_k = 0;    /* kv: the tangent's change per unit step */
    ss_bvp_orbit Ua = {0}, ta = {0};
    int adapted = 0;   /* U, t were just moved to a new mesh; Ua, ta the
                          point on the mesh before */
    /* each step's mesh re-equidistributed for the point it aims at (the
     * prediction's density), U, t, kv interpolated onto it; Ub, tb, kb
     * the step's start on its own mesh, restored where the step fails */
    ss_bvp_orbit Ub = {0}, tb = {0}, kb = {0}, tmp = {0}, Uc = {0}, tc = {0};
    const int track = c.bo.adapt_every > 0;
    int tracked = 0, track_fails = 0, track_streak = 0;
    int st = realloc_work(&c, o0->ntst);
    c.lu = ss__bvp_lu_new();
    if (!c.lu)
        st = SS_ENOMEM;
    if (st == SS_OK)
        st = ss_bvp_orbit_copy(&U, o0);
    if (st == SS_OK)
        st = ss_bvp_orbit_copy(&t, o0);
    if (st == SS_OK)
        st = ss_bvp_orbit_copy(&V, o0);
    if (st == SS_OK)
        st = ss_bvp_orbit_copy(&tv, o0);
    if (st != SS_OK) {
        st = ss_error_set(err, SS_ENOMEM, "continuation: out of memory");
        goto out;
    }
    double lo = fmin(opts->from, opts->to), hi = fmax(opts->from, opts->to);
    if (hooks) {
        lo = fmax(lo, hooks->mu_min);
        hi = fmin(hi, hooks->mu_max);
    }
    /* (a restart scales as the branch's first point did) */
    double mu_first = rs && rs->mu0 != 0 ? rs->mu0 : o0->mu;
    double T_first = rs && rs->T0 > 0 ? rs->T0 : o0->T;
    double sigma = fmax(fabs(opts->to - opts->from) / 10,
                        1e-6 * fmax(1, fabs(mu_first)));
    c.wmu = 1 / (sigma * sigma);
    c.wT = 1 / (T_first * T_first);
    set_weights(&c, &U);
    int maxpts = opts->max_points > 0 ? opts->max_points : 200;
    double h = opts->h0 > 0 ? opts->h0 : 0.05;
    double hmin = opts->hmin > 0 ? opts->hmin : 1e-7;
    double hmax = opts->hmax > 0 ? opts->hmax : 0.5;
    pinfo pU;
    double rmax[SS_BVP_NMAX] = {0};
    int from_hopf = tan0 != NULL;
    if (rs) {
        st = restart(&c, &U, &t, rs, opts, lo, hi, hmin, hmax, &h, rmax,
                     &pU, err);
        if (st == SS_OK && c.regular < 0) { /* at the end already */
            c.regular = rs->regular;
            ss_error_set(err, SS_OK, "reached %.17g", U.mu);
            goto restore;
        }
    } else if (from_hopf) {
        /* the scale of u from the mode's size, not the equilibrium's */
        ss_bvp_orbit_copy(&t, tan0);
        normalize(&c, &t);
        st = point_info(&c, &U, &pU, err);
        if (st == SS_OK) {
            ss_cont_point pt;
            memset(&pt, 0, sizeof pt);
            ss_error e2;
            if (hooks && hooks->hopf
                && hooks->hopf(hooks->ctx, U.mu, &pt.param, &pt, &e2)
                       == SS_OK) {
                pt.label = "hopf";
                if (res->npoints == res->cap) {
                    res->cap = 256;
                    res->points = malloc(res->cap * sizeof *res->points);
                }
                if (!res->points)
                    st = ss_error_set(err, SS_ENOMEM, "out of memory");
                else {
                    res->points[res->npoints++] = pt;
                    res->nspecial++;
                    if (opts->on_point && opts->on_point(&pt, opts->cb_ctx))
                        st = ss_error_set(err, SS_EINTERRUPT, "stopped");
                }
            } else
                st = emit(&c, &U, &pU, "hopf", err);
        }
    } else {
        /* the tangent with mu' of the sign of to - from */
        ss_bvp_orbit e = {0};
        st = ss_bvp_orbit_copy(&e, &U);
        if (st == SS_OK) {
            memset(e.u, 0, (nvals(&e) + (size_t)e.n) * sizeof *e.u);
            e.T = 0;
            e.mu = (opts->to > opts->from ? 1 : -1) / (c.wmu * sigma);
            st = tangent(&c, &U, &e, &t, err);
        }
        ss_bvp_orbit_free(&e);
        if (st == SS_OK)
            st = point_info(&c, &U, &pU, err);
        if (st == SS_OK)
            st = emit(&c, &U, &pU, NULL, err);
    }
    if (st != SS_OK)
        goto restore;
    rel_size(&U, rmax, 1);
    int since_adapt = 0, creep = 0;
    c.impatient = 1;
    while (1) {
        if (c.regular >= maxpts) {
            st = SS_HORIZON;
            ss_error_set(err, SS_HORIZON, "--max-points reached at %.17g",
                         U.mu);
            break;
        }
        if (opts->stop && *opts->stop) {
            st = ss_error_set(err, SS_EINTERRUPT, "interrupted at %.17g",
                              U.mu);
            break;
        }
        /* the step, cut to land on the interval's end */
        int landing = 0;
        double hs = h, bound = 0;
        double mup = U.mu + h * t.mu;
        if (mup > hi || mup < lo) {
            bound = mup > hi ? hi : lo;
            double hl = (bound - U.mu) / t.mu;
            if (hl >= 0 && hl <= h) {
                hs = hl;
                landing = 1;
            }
        }
        /* The mesh for this step: re-equidistributed for its prediction,
         * so that the point is converged on a mesh adapted (to within the
         * prediction's error) to itself, and its multipliers come from
         * the pencil of its tangent's solve.  The alternative, the point
         * converged on an earlier point's mesh and its multipliers
         * computed again on a mesh adapted to it (an interpolation, one
         * Newton step and a solve: ss_bvp_multipliers_remeshed), cost two
         * solves a point (25% of the branch).  After a failed try the
         * step is tried again, as long, on its start's own mesh, which is
         * then kept for the rest of it (the failure may be the
         * interpolation's, see below).  Not from the equilibrium (the first
         * step from a Hopf point: interpolated, its constants would take
         * rounding noise, whose correlation with V's oscillation has a
         * random sign), nor where the cycle has shrunk below half the
         * branch's largest, where the passage through a Hopf point is
         * told by that correlation's sign: there the interpolated U's
         * correlation with V turned negative at mu = 6e-8 on test_bvp's
         * normal form, not past its Hopf point at 0 (the branch ended at
         * 1.5e-8).  There the multipliers are remeshed. */
        int fresh = 0, flow = 0, flow_st = SS_OK;
        ss_error ef = {0, ""};
        if (hooks && hooks->predict) {
            /* the system's own prediction (a stiff flow's: its layers
             * placed by the flow, which the secant cannot move; see
             * ss__smooth_stiff_predict), on its own mesh, U, t, kv
             * interpolated onto it as for a mesh of the secant's */
            flow_st = ss_bvp_orbit_copy(&V, &U);
            if (flow_st == SS_OK)
                flow_st = hooks->predict(hooks->ctx,
                                         landing ? bound : U.mu + hs * t.mu,
                                         &U, &V, &ef);
            if (flow_st == SS_OK && V.ntst == U.ntst
                && ss_bvp_orbit_copy(&Ub, &U) == SS_OK
                && ss_bvp_orbit_copy(&tb, &t) == SS_OK
                && (!have_k || ss_bvp_orbit_copy(&kb, &kv) == SS_OK)
                && onto(&U, &V, &tmp) == SS_OK && onto(&t, &V, &tmp) == SS_OK
                && (!have_k || onto(&kv, &V, &tmp) == SS_OK))
                tracked = fresh = flow = 1;
            else if (flow_st == SS_EDOMAIN)
                flow_st = SS_OK;        /* the secant predicts */
            else if (flow_st == SS_OK)
                flow_st = ss_error_set(&ef, SS_ENOMEM, "out of memory");
        }
        if (!flow && track && track_fails < 2 && amplitude(&U) >= AMP_HOPF
            && rel_size(&U, rmax, 0) >= 0.5) {
            ss_bvp_orbit_copy(&V, &U);
            axpy(&V, hs, &t);
            if (have_k && !landing)
                axpy(&V, 0.5 * hs * hs, &kv);
            /* V carries the new mesh (its values are recomputed below) */
            if (ss_bvp_orbit_copy(&tmp, &V) == SS_OK
                && ss__bvp_mesh_for(&V, tmp.mesh) == SS_OK
                && memcpy(V.mesh, tmp.mesh, (size_t)(V.ntst + 1)
                                                * sizeof *V.mesh)
                && ss_bvp_orbit_copy(&Ub, &U) == SS_OK
                && ss_bvp_orbit_copy(&tb, &t) == SS_OK
                && (!have_k || ss_bvp_orbit_copy(&kb, &kv) == SS_OK)
                && onto(&U, &V, &tmp) == SS_OK && onto(&t, &V, &tmp) == SS_OK
                && (!have_k || onto(&kv, &V, &tmp) == SS_OK))
                tracked = fresh = 1;
        }
        if (!flow) {
            ss_bvp_orbit_copy(&V, &U);
            axpy(&V, hs, &t);
            if (have_k && !landing)  /* second order: along the curvature */
                axpy(&V, 0.5 * hs * hs, &kv);
        }
        int its = 0;
        ss_error e2 = {0, ""};
        int cs;
        if (flow_st != SS_OK) {
            /* the system's prediction failed: the step is refused, named */
            cs = flow_st;
            e2 = ef;
        } else if (flow) {
            /* Newton at the prediction's mu, full steps: with mu free on
             * the hyperplane it held the period and moved mu instead, and
             * moving mu at a fixed period moves the layers against each
             * other (J_B = 1e-6, beta_v from 0.0128 to 0.0284: the first
             * correction 1.18, the second 2.47, where at fixed mu they
             * were 0.094, 0.018, 9e-4, 2e-6; ss_bvp_newton's damping,
             * by the residual, which the layers dominate, cut that
             * first step to 1/128 and crawled) */
            c.fix_mu = c.chords = 1;
            c.impatient = 0;
            cs = correct(&c, &V, NULL, &its, &e2);
            c.fix_mu = c.impatient = c.chords = 0;
        } else if (landing) {
            V.mu = bound;
            cs = ss_bvp_newton(sys, &c.bo, &V, &its, &e2);
        } else {
            c.chords = 1;
            cs = correct(&c, &V, &t, &its, &e2);
            c.impatient = 0;
            c.chords = 0;
            if (cs == SS_OK && (V.mu > hi || V.mu < lo)) {
                /* the corrector crossed the end: land there, from the
                 * secant between U and the corrected point */
                bound = V.mu > hi ? hi : lo;
                double f = (bound - U.mu) / (V.mu - U.mu);
                ss_bvp_orbit_copy(&tv, &V);
                ss_bvp_orbit_copy(&V, &U);
                axpy(&V, -f, &U);
                axpy(&V, f, &tv);
                V.mu = bound;
                hs *= f;
                landing = 1;
                cs = ss_bvp_newton(sys, &c.bo, &V, &its, &e2);
            }
        }
        const char *why = NULL;
        if (cs != SS_OK)
            why = e2.message;
        double cosang = 1, sV = hs;
        double PV[SS_BVP_NMAX * SS_BVP_NMAX], QV[SS_BVP_NMAX * SS_BVP_NMAX];
        if (!why && !landing) {
            /* a correction longer than the step itself */
            ss_bvp_orbit_copy(&tv, &V);
            axpy(&tv, -1, &U);
            double dist = sqrt(dotw(&c, &tv, &tv));
            if (dist > 2 * hs && hs > 2 * hmin)
                why = "the correction is longer than the step";
            /* V's place along t: the searches for special points correct
             * from U + s t on the hyperplane orthogonal to t, and at
             * s = sV that is V's (the step's prediction had the curvature
             * term too, which moves its hyperplane by hs^2 <t, kv> / 2:
             * searched on [0, hs] instead, a fold of the shell's
             * beta_v branch from 100 was not bracketed, and the step's
             * end was labelled fold, 6e-7 off in the period) */
            double sv = dotw(&c, &tv, &t);
            sV = sv > 0 && sv < 2 * hs ? sv : hs;
        }
        if (!why) {
            cs = tangent_pq(&c, &V, &t, &tv, PV, QV, &e2);
            if (cs != SS_OK)
                why = e2.message;
            else {
                cosang = dotw(&c, &tv, &t);
                if (cosang < COS_MAX_TURN && hs > 2 * hmin)
                    why = "the tangent turns too far in one step";
            }
        }
        if (!why && !landing && hs > 2 * hmin
            && rel_size(&V, rmax, 0) < 1e-3 * rel_size(&U, rmax, 0))
            /* the cycle shrinks by more than 1e3 in one step: onto the
             * equilibrium (the trivial branch, any T) past mu_H, where
             * mu_H cannot be told from the two points, or near it: the
             * step is shortened until it ends on the cycle or on its
             * mirror past mu_H (there mu_H from the signed amplitudes) */
            why = "the cycle shrinks too fast in one step";
        if (why && flow) {
            /* a flow's step failed: back to its start, halved (the next
             * prediction is the flow's again, from nearer) */
            ss_bvp_orbit_copy(&U, &Ub);
            ss_bvp_orbit_copy(&t, &tb);
            if (have_k)
                ss_bvp_orbit_copy(&kv, &kb);
            tracked = 0;
        } else if (why && tracked) {
            /* back to the step's start on its own mesh.  Where the
             * corrector failed, the same step is tried there, not halved:
             * the failure may be the interpolation's
             * (a step's mesh re-equidistributed for its prediction moves
             * the nodes about a sharp layer by an amount that does not
             * shrink with the step, and the interpolated U is off there
             * by as much: on the smooth kappa_i branch with kappa_p = 50
             * near kappa_i = 1.18697 and 1.18408, the stairs of the
             * quasi-stick's release, the first correction was 0.27-0.42
             * at any step down to 3e-7, against 3e-7 on the step's own
             * mesh; halved for it, every step was refused twice and the
             * steps collapsed there, from 1.19 and from 1.186); a second
             * failure, on the old mesh, halves it.  A step refused for its
             * geometry (the tangent's turn, a correction longer than the
             * step) is halved as before, and may try a new mesh once
             * more. */
            ss_bvp_orbit_copy(&U, &Ub);
            ss_bvp_orbit_copy(&t, &tb);
            if (have_k)
                ss_bvp_orbit_copy(&kv, &kb);
            tracked = 0;
            if (cs != SS_OK && track_streak >= TRACK_STREAK) {
                track_fails = 2;
                continue;
            }
            track_fails++;
        }
        if (why && adapted && !flow) {
            /* the first step from a new mesh failed: the orbit
             * interpolated onto it (re-converged only where NTST changed)
             * may be too far from the solution there for the corrector at
             * any step (on the W branch near 8.4e5 every step down to hmin
             * failed so).  It is converged there at its mu, and the step
             * tried again; where that fails too, from the point on its
             * previous mesh (which, as it was adapted to an orbit three
             * steps back, may be a poor mesh for this one: near the fold
             * of beta_v, 1e-5 in the fold's place) */
            adapted = 0;
            have_k = 0;
            ss_error e3 = {0, ""};
            if (ss_bvp_newton(sys, &c.bo, &U, NULL, &e3) == SS_OK)
                continue;
            if (realloc_work(&c, Ua.ntst) != SS_OK) {
                st = ss_error_set(err, SS_ENOMEM, "out of memory");
                break;
            }
            ss_bvp_orbit_copy(&U, &Ua);
            ss_bvp_orbit_copy(&t, &ta);
            continue;
        }
        if (why) {
            h = (landing ? hs : h) * 0.5;
            if (h < hmin && stair_points(&c, U.mu) >= STAIR_MIN) {
                /* collapsed on a stair (the smooth kappa_i branch with
                 * kappa_p = 50 from 1.1875, at 1.18407784: Newton failed
                 * at every step down to 1e-7 after 15 points within 1e-6
                 * of it): named as one */
                st = stair_stop(&c, U.mu, U.mu, "the steps collapsed", err);
                break;
            }
            if (h < hmin) {
                st = ss_error_set(err, SS_EMAXITER, "the steps collapsed at "
                                  "%.17g (period %.6g, below %g): %s", U.mu,
                                  U.T, hmin, why);
                break;
            }
            continue;
        }
        /* a Hopf point passed: the oscillation reversed its sign */
        double aV = amplitude(&V);
        double corr = correlation(&c, &V, &U);
        double aU = amplitude(&U);
        double rU = rel_size(&U, rmax, 0);
        /* (not from the equilibrium, the first step from a Hopf point:
         * U's constants carry rounding noise whose correlation with V
         * has any sign; it ended the J_T = 300 beta_v branch at its
         * Hopf point after one step, and the bench's at NTST 45) */
        if (corr < 0 && rU < 0.5 && aU >= AMP_HOPF) {
            /* past mu_H: V's oscillation is -corr times U's, mirrored */
            st = hopf_end(&c, &U, &V, 1, corr, err);
            break;
        }
        if (aV < AMP_HOPF) {
            st = hopf_end(&c, &U, &V, aU, aV, err);
            break;
        }
        rel_size(&V, rmax, 1);
        pinfo pV;
        if ((st = point_info_pq(&c, &V, fresh ? PV : NULL, fresh ? QV : NULL,
                                &pV, err)) != SS_OK)
            break;
        /* special points in this step, located in order of arclength
         * (each search starts at U) */
        int fold = (t.mu > 0) != (tv.mu > 0) && t.mu != 0;
        int pd = (pU.pd > 0) != (pV.pd > 0);
        int tor = pU.npairs == pV.npairs && pU.npairs > 0
                  && (pU.torus > 0) != (pV.torus > 0);
        if (landing && fold)
            fold = 0; /* the end is reached first */
        /* the searches start from a solution on this step's mesh: U
         * interpolated onto it is not one (from it, and from U on its own
         * mesh, the searches failed at the W branch's seventh fold pair,
         * W = 1325897, default mesh tolerance), so it is converged there
         * at its mu and its tangent computed again; where that fails,
         * from U on its own mesh */
        const ss_bvp_orbit *Us = &U, *ts = &t;
        double sVs = sV;
        if (fresh && (fold || pd || tor)) {
            ss_error e3 = {0, ""};
            Us = &Ub, ts = &tb;
            if (ss_bvp_orbit_copy(&Uc, &U) == SS_OK
                && ss_bvp_orbit_copy(&tc, &t) == SS_OK
                && ss_bvp_newton(sys, &c.bo, &Uc, NULL, &e3) == SS_OK
                && tangent(&c, &Uc, &t, &tc, &e3) == SS_OK) {
                Us = &Uc, ts = &tc;
                ss_bvp_orbit_copy(&tmp, &V);
                axpy(&tmp, -1, &Uc);
                double sv = dotw(&c, &tmp, &tc);
                sVs = sv > 0 && sv < 2 * sV ? sv : sV;
            }
        }
        if (fold && (st = locate_emit(&c, Us, ts, sVs, 0, V.mu, err)) != SS_OK) {
            /* the search did not converge (the step across a sharp fold
             * too long for Newton from U + s t, without the prediction's
             * curvature term: the W branch's seventh fold pair, 1325894
             * to 1325897, where the parameter turns within 3 of 1.3e6):
             * the step is tried again, halved, down to the smallest */
            if (c.unlocated && hs > 2 * hmin) {
                if (tracked) {
                    ss_bvp_orbit_copy(&U, &Ub);
                    ss_bvp_orbit_copy(&t, &tb);
                    if (have_k)
                        ss_bvp_orbit_copy(&kv, &kb);
                    tracked = 0;
                }
                h = hs * 0.5;
                st = SS_OK;
                continue;
            }
            break;
        }
        if (pd && (st = locate_emit(&c, Us, ts, sVs, 1, V.mu, err)) != SS_OK)
            break;
        if (tor && (st = locate_emit(&c, Us, ts, sVs, 2, V.mu, err)) != SS_OK)
            break;
        if ((st = emit(&c, &V, &pV, NULL, err)) != SS_OK) {
            if (st == SS_EINTERRUPT) /* emitted: the branch's last point */
                ss_bvp_orbit_copy(&U, &V);
            break;
        }
        /* the curvature, (t_new - t_old) / step, for the next predictor */
        ss_bvp_orbit_copy(&kv, &tv);
        axpy(&kv, -1, &t);
        {
            size_t k = nvals(&kv) + (size_t)kv.n;
            for (size_t i = 0; i < k; i++)
                kv.u[i] /= hs;
            kv.T /= hs;
            kv.mu /= hs;
        }
        have_k = 1;
        ss_bvp_orbit_copy(&U, &V);
        ss_bvp_orbit_copy(&t, &tv);
        pU = pV;
        c.impatient = 1;    /* the next step's first try */
        adapted = 0;
        /* steps in a row whose try on a new mesh failed */
        track_streak = track_fails ? track_streak + 1 : 0;
        tracked = track_fails = 0;
        if (landing) {
            st = SS_OK;
            ss_error_set(err, SS_OK, "reached %.17g", U.mu);
            break;
        }
        /* a branch that only creeps (every step near the smallest) ends
         * here, named, instead of running to max_points */
        creep = hs < CREEP_STEP * hmin * 1e4 ? creep + 1 : 0;
        if (creep >= CREEP_POINTS) {
            st = ss_error_set(err, SS_EMAXITER, "the branch creeps at %.17g "
                              "(period %.6g): %d steps in a row below %g",
                              U.mu, U.T, CREEP_POINTS, CREEP_STEP * hmin * 1e4);
            break;
        }
        set_weights(&c, &U);
        normalize(&c, &t);
        if (c.bo.adapt_every > 0 && ++since_adapt >= c.bo.adapt_every) {
            since_adapt = 0;
            /* as many intervals as the error estimate asks for, never
             * fewer than given, at most 16 times as many */
            int want = c.N;
            double D = ss_bvp_mesh_density(&U);
            if (isfinite(D) && c.bo.mesh_tol > 0) {
                double need = 1.2 * D / pow(c.bo.mesh_tol, 1.0 / (c.m + 1));
                if (need > c.N)
                    want = (int)fmin(ceil(need), 16.0 * c.bo.ntst);
            }
            if (fresh && want == c.N)
                goto adapted_done; /* this step adapted its own mesh */
            if (want != c.N && realloc_work(&c, want) != SS_OK) {
                st = ss_error_set(err, SS_ENOMEM, "out of memory");
                break;
            }
            /* V and tv hold the point as accepted: interpolated onto the
             * new mesh (the next corrector converges from there), and
             * where the number of intervals changes re-converged at this
             * mu, or, where Newton fails there, kept on the old mesh */
            if (ss_bvp_orbit_copy(&Ua, &U) != SS_OK
                || ss_bvp_orbit_copy(&ta, &t) != SS_OK) {
                st = ss_error_set(err, SS_ENOMEM, "out of memory");
                break;
            }
            int ws = ss_bvp_adapt(&U, want, &t);
            if (ws == SS_OK && want != V.ntst && flow) {
                /* (a flow's point: full steps, as for its step) */
                int its2;
                c.fix_mu = 1;
                ws = correct(&c, &U, NULL, &its2, &e2);
                c.fix_mu = 0;
            } else if (ws == SS_OK && want != V.ntst)
                ws = ss_bvp_newton(sys, &c.bo, &U, NULL, &e2);
            if (ws == SS_OK) {
                normalize(&c, &t);
                adapted = 1;
            }
            else {
                if (realloc_work(&c, V.ntst) != SS_OK) {
                    st = ss_error_set(err, SS_ENOMEM, "out of memory");
                    break;
                }
                ss_bvp_orbit_copy(&U, &V);
                ss_bvp_orbit_copy(&t, &tv);
            }
            ss_bvp_orbit_copy(&V, &U);
            ss_bvp_orbit_copy(&tv, &t);
            have_k = 0;  /* on the old mesh */
        }
    adapted_done:
        /* a flow's prediction is as good at any step (the attractor at
         * its mu: at J_B = 1e-6, multiplier 0.91, its period 7.5e-8 s off
         * at every step down to 3e-7, Newton's 6 iterations at each): the
         * iterations do not measure the step, which grows */
        if (its <= 3 || flow)
            h = fmin(1.5 * h, hmax);
        else if (its <= 5)
            h = fmin(1.2 * h, hmax);
        else if (its >= 8)
            h = fmax(0.6 * h, hmin);
        if (cosang < 0.97)
            h = fmax(0.7 * h, hmin);
    }
restore:
    if (hooks && hooks->last)
        ss_bvp_orbit_copy(hooks->last, &U);
out:
    res->stop_reason = st;
    ss_bvp_orbit_free(&U);
    ss_bvp_orbit_free(&t);
    ss_bvp_orbit_free(&V);
    ss_bvp_orbit_free(&tv);
    ss_bvp_orbit_free(&kv);
    ss_bvp_orbit_free(&Ua);
    ss_bvp_orbit_free(&ta);
    ss_bvp_orbit_free(&Ub);
    ss_bvp_orbit_free(&tb);
    ss_bvp_orbit_free(&kb);
    ss_bvp_orbit_free(&tmp);
    ss_bvp_orbit_free(&Uc);
    ss_bvp_orbit_free(&tc);
    free(c.g1), free(c.g2), free(c.row), free(c.delta);
    ss__bvp_lu_free(c.lu);
    return st;
}
