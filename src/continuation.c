/* continuation.c: pseudo-arclength continuation of cycles with special
 * point detection (see stickslip/continuation.h). */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_cblas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <lapacke.h>
#include "stickslip/continuation.h"
#include "cycle_impl.h"
#include "gsl_calls.h"

#define NMAX SS_CONT_NMAX
#define CORRECTOR_MAX 8
#define LOCATE_MAX 80

typedef ss_cont_node point;

typedef struct cont {
    const ss_cycle_map *map;
    int n;
    double sigma;              /* mu = sigma Z[n] */
    ss_error *err;
    /* landing on an end of the interval: the map is evaluated at mu =
     * land exactly where Z[n] = zland (sigma zland need not round to
     * land), and the corrector keeps Z[n] there */
    int landing;
    double land, zland;
} cont;

static int eval(const cont *c, const double *Z, double *F, double *DP,
                ss_cont_point *info)
{
    double Px[NMAX];
    double mu = c->landing && Z[c->n] == c->zland ? c->land
                                                   : c->sigma * Z[c->n];
    int st = c->map->eval(c->map->ctx, mu, Z, Px, DP, info, c->err);
    if (st != SS_OK)
        return st;
    for (int i = 0; i < c->n; i++)
        F[i] = Px[i] - Z[i];
    return SS_OK;
}

/* F at Z + h and Z - h in mu into Fp, Fm, the one-sided difference
 * quotients into dp, dm and their squared norms into *np, *nm (-1 for a
 * side outside the parameter's domain); with `same`, whether both sides'
 * cycles have the phases seq of the cycle at Z. */
static int quotients(const cont *c, const double *Z, const double *F,
                     double h, double *Fp, double *Fm, double *dp,
                     double *dm, double *np, double *nm, int *same,
                     const char *seq)
{
    int n = c->n;
    double Zs[NMAX + 1];
    ss_cont_point info;
    *np = *nm = -1;
    if (same)
        *same = 1;
    for (int side = 1; side >= -1; side -= 2) {
        double *Fs = side > 0 ? Fp : Fm, *d = side > 0 ? dp : dm, acc = 0;
        memcpy(Zs, Z, sizeof Zs);
        Zs[n] += side * h;
        if (eval(c, Zs, Fs, NULL, same ? &info : NULL) != SS_OK)
            continue;
        if (same && strcmp(info.sequence, seq) != 0)
            *same = 0;
        for (int i = 0; i < n; i++) {
            d[i] = side * (Fs[i] - F[i]) / h;
            acc += d[i] * d[i];
        }
        *(side > 0 ? np : nm) = acc;
    }
    return *np >= 0 || *nm >= 0 ? SS_OK : SS_EDOMAIN;
}

/* The one-sided quotients differ by more than a tenth of the larger. */
static int disagree(const double *dp, const double *dm, int n)
{
    double dd = 0, np = 0, nm = 0;
    for (int i = 0; i < n; i++) {
        dd += (dp[i] - dm[i]) * (dp[i] - dm[i]);
        np += dp[i] * dp[i];
        nm += dm[i] * dm[i];
    }
    return dd > 1e-2 * fmax(np, nm);
}

/* J = [DP - I | dF/dZ_n], n x (n + 1), dF/dmu by a central difference
 * about Z (where F = F(Z)), one-sided at the edge of the parameter's
 * domain (beta_v = 0, say).  The piecewise map jumps across a grazing (a
 * phase that ends at a tangency ends elsewhere just beyond it), and a
 * branch nearing one comes within the difference's step of the jump in mu
 * before it reaches it; the quotient across the jump is then the jump
 * over the step, unlike the other side's, and a hundredfold shorter step
 * changes it by more than a factor 10, up (the jump still within it) or
 * down (no longer).  There the step shrinks a hundredfold, twice, until
 * the sides agree to a tenth (else the smaller quotient stands, the side
 * without the jump).  Where the larger quotient stays within a factor 10
 * the sides differ in slope, not by a jump (a kink, where a phase of zero
 * length appears; curvature): the central difference stands.  A central
 * difference across a jump is no derivative at all, and a corrector fed
 * it stalls short of the grazing, unnamed (test_returnmap). */
static int jacobian(const cont *c, const double *Z, const double *F,
                    const double *DP, const char *seq, double *J)
{
    int n = c->n;
    double Fp[NMAX], Fm[NMAX], dp[NMAX], dm[NMAX], np, nm, dF[NMAX];
    /* 1e-6 of mu itself, 1e-6 min(sigma, 1) in mu near mu = 0 (Z_n = mu
     * / sigma, sigma a tenth of the interval): relative to mu, not to the
     * interval, because where mu is small against the interval a step of
     * sigma's scale is a large part of mu, the quotient's error where the
     * map curves in mu is then large, and a corrector with that Jacobian
     * converges only linearly, so that the step never grows back
     * (test_returnmap). */
    double h = 1e-6 * fmax(fabs(Z[n]), fmin(1.0, 1.0 / c->sigma));
    int same, st = quotients(c, Z, F, h, Fp, Fm, dp, dm, &np, &nm, &same,
                             seq);
    if (st != SS_OK)
        return st;
    for (int i = 0; i < n; i++) /* central, or one-sided at the edge */
        dF[i] = np < 0 ? dm[i] : nm < 0 ? dp[i] : (Fp[i] - Fm[i]) / (2 * h);
    if ((np < 0) != (nm < 0)) {
        /* One side has no cycle: the map ends within h, and near such an
         * end (a slip's end tangent to theta_dot = 0, beyond which the
         * slip never ends) it curves like a square root.  The one-sided
         * quotient erred by 20 % 1e-6 of mu from it, and the corrector
         * converged linearly and crept; a hundredfold shorter step, central
         * where both sides have a cycle, is within 0.2 %. */
        double hs = 1e-2 * h, pp, mm;
        double Gp[NMAX], Gm[NMAX], ep[NMAX], em[NMAX];
        if (quotients(c, Z, F, hs, Gp, Gm, ep, em, &pp, &mm, NULL, NULL)
            == SS_OK) {
            int both = pp >= 0 && mm >= 0 && !disagree(ep, em, n);
            const double *one = np >= 0 ? (pp >= 0 ? ep : NULL)
                                        : (mm >= 0 ? em : NULL);
            for (int i = 0; i < n && (both || one); i++)
                dF[i] = both ? (Gp[i] - Gm[i]) / (2 * hs) : one[i];
        }
    }
    if (np >= 0 && nm >= 0 && disagree(dp, dm, n)) {
        int big = np > nm; /* (1: the side mu + h) */
        for (int level = 1; level <= 2; level++) {
            double hs = h * (level == 1 ? 1e-2 : 1e-4), pp, mm;
            double Gp[NMAX], Gm[NMAX], ep[NMAX], em[NMAX];
            if (quotients(c, Z, F, hs, Gp, Gm, ep, em, &pp, &mm, NULL, NULL)
                    != SS_OK
                || pp < 0 || mm < 0)
                break;
            double n0 = big ? np : nm, n1 = big ? pp : mm;
            if (level == 1 && same && c->map->exact
                && !disagree(ep, em, n)) {
                /* the same phases on both sides and the shorter step's
                 * sides agree: the map curves within the longer step (a
                 * tangent slip end 1e-5 of mu away, where its quotient
                 * erred by 6 % and the corrector converged linearly and
                 * crept).  Only for an exact map: the smooth model's
                 * integration error over a step of 1e-8 of mu moved a
                 * fold that a curve then could not start from. */
                for (int i = 0; i < n; i++)
                    dF[i] = (Gp[i] - Gm[i]) / (2 * hs);
                break;
            }
            if (level == 1 && n1 < 1e2 * n0 && n0 < 1e2 * n1)
                break; /* a kink: the central difference stands */
            if (!disagree(ep, em, n)) {
                for (int i = 0; i < n; i++)
                    dF[i] = (Gp[i] - Gm[i]) / (2 * hs);
                break;
            }
            if (level == 2)
                for (int i = 0; i < n; i++)
                    dF[i] = pp <= mm ? ep[i] : em[i];
        }
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            J[(n + 1) * i + j] = DP[n * i + j] - (i == j);
        J[(n + 1) * i + n] = dF[i];
    }
    return SS_OK;
}

int ss__bordered_solve(int m, const double *J, const double *b,
                       double *rhs)
{
    double A[SS__BORDER_MAX * SS__BORDER_MAX];
    lapack_int ipiv[SS__BORDER_MAX];
    if (m < 1 || m > SS__BORDER_MAX)
        return SS_EINVAL;
    memcpy(A, J, (size_t)((m - 1) * m) * sizeof *A);
    memcpy(A + m * (m - 1), b, (size_t)m * sizeof *A);
    return LAPACKE_dgesv(LAPACK_ROW_MAJOR, m, 1, A, m, ipiv, rhs, 1) == 0
               ? SS_OK : SS_EDOMAIN;
}

/* (BLAS: GSL's CBLAS) */
static double dot(int m, const double *a, const double *b)
{
    return cblas_ddot(m, a, 1, b, 1);
}

int ss__null_tangent(int m, const double *J, const double *Tprev, double *T)
{
    double y[SS__BORDER_MAX] = {0};
    y[m - 1] = 1;
    if (ss__bordered_solve(m, J, Tprev, y) != SS_OK)
        return SS_EDOMAIN;
    double nrm = sqrt(dot(m, y, y));
    double sgn = dot(m, y, Tprev) < 0 ? -1 : 1;
    for (int i = 0; i < m; i++)
        T[i] = sgn * y[i] / nrm;
    return SS_OK;
}

/* Newton on [F(Z); Tref.(Z - Zp)] = 0 from the prediction Zp. */
static int correct(const cont *c, const double *Zp, const double *Tref,
                   point *out, int *iters)
{
    int n = c->n, m = n + 1;
    double Z[NMAX + 1], F[NMAX], J[NMAX * (NMAX + 1)];
    memcpy(Z, Zp, sizeof Z);
    for (int it = 0; it < CORRECTOR_MAX; it++) {
        int st = eval(c, Z, F, out->DP, &out->info);
        if (st != SS_OK)
            return st;
        if ((st = jacobian(c, Z, F, out->DP, out->info.sequence, J))
            != SS_OK)
            return st;
        double r[NMAX + 1], dZ = 0, scale = 1 + sqrt(dot(m, Z, Z));
        for (int i = 0; i < n; i++)
            r[i] = -F[i];
        double arc = 0;
        for (int i = 0; i < m; i++)
            arc += Tref[i] * (Z[i] - Zp[i]);
        r[n] = -arc;
        double fn = sqrt(dot(n, F, F));
        if (ss__bordered_solve(n + 1, J, Tref, r) != SS_OK)
            return SS_EDOMAIN;
        for (int i = 0; i < m; i++) {
            Z[i] += r[i];
            dZ += r[i] * r[i];
        }
        if (c->landing)
            Z[n] = c->zland;
        /* converged: a small step with a small residual, or (near a Hopf
         * point or a fold, where J is nearly singular and the step is
         * noise) a residual at rounding level */
        if ((sqrt(dZ) <= 1e-10 * scale && fn <= 1e-9 * scale)
            || fn <= 1e-12 * scale) {
            st = eval(c, Z, F, out->DP, &out->info);
            if (st == SS_OK)
                st = jacobian(c, Z, F, out->DP, out->info.sequence, J);
            if (st == SS_OK)
                st = ss__null_tangent(n + 1, J, Tref, out->T);
            if (st != SS_OK)
                return st;
            memcpy(out->Z, Z, sizeof Z);
            out->info.param = c->landing ? c->land : c->sigma * Z[n];
            *iters = it + 1;
            return SS_OK;
        }
    }
    return SS_EMAXITER;
}

/* ---- test functions ---------------------------------------------------- */

enum { TF_FOLD, TF_PD, TF_TORUS, TF_SEQ, TF_N };
static const char *const tf_names[TF_N] = {"fold", "period-doubling",
                                           "torus", "sequence-change"};

static double complex mult(const ss_cont_point *p, int i)
{
    return p->mult_re[i] + I * p->mult_im[i];
}

static double test_function(int n, int k, const point *p, const point *ref)
{
    const ss_cont_point *q = &p->info;
    double complex acc = 1;
    switch (k) {
    case TF_FOLD:
        return p->T[n];
    case TF_PD: /* det(DP + I) = prod (1 + lambda_i) */
        for (int i = 0; i < q->nmult; i++)
            acc *= 1 + mult(q, i);
        return creal(acc);
    case TF_TORUS: /* bialternate: prod_{i<j} (lambda_i lambda_j - 1) */
        for (int i = 0; i < q->nmult; i++)
            for (int j = i + 1; j < q->nmult; j++)
                acc *= mult(q, i) * mult(q, j) - 1;
        return creal(acc);
    default:
        return strcmp(q->sequence, ref->info.sequence) == 0 ? 1 : -1;
    }
}

static int push(ss_cont_result *res, const ss_cont_point *p, ss_error *err)
{
    if (res->npoints == res->cap) {
        size_t cap = res->cap ? 2 * res->cap : 256;
        ss_cont_point *q = realloc(res->points, cap * sizeof *q);
        if (!q)
            return ss_error_set(err, SS_ENOMEM, "out of memory after %zu "
                                "continuation points", res->npoints);
        res->points = q;
        res->cap = cap;
    }
    res->points[res->npoints++] = *p;
    return SS_OK;
}

/* The point a + s T (tangent a->T), corrected, and test k there. */
typedef struct locate_ctx {
    const cont *c;
    int k, st;
    const point *a;
    point p; /* the last corrected point */
} locate_ctx;

static double test_at(double s, void *vp)
{
    locate_ctx *l = vp;
    int m = l->c->n + 1, iters;
    double Zp[NMAX + 1];
    for (int i = 0; i < m; i++)
        Zp[i] = l->a->Z[i] + s * l->a->T[i];
    if ((l->st = correct(l->c, Zp, l->a->T, &l->p, &iters)) != SS_OK)
        return NAN; /* (GSL's solver stops on it: GSL_EBADFUNC) */
    return test_function(l->c->n, l->k, &l->p, l->a);
}

/* Bisection in arclength on [lo, hi] (test flo at lo, the other sign at
 * hi), to 1e-10 h; *out takes the corrected point at the end of the
 * bracket where the sign has changed. */
static int bisect(locate_ctx *l, double flo, double lo, double hi, double h,
                  point *out)
{
    for (int it = 0; it < LOCATE_MAX && hi - lo > 1e-10 * h; it++) {
        double mid = 0.5 * (lo + hi), fm = test_at(mid, l);
        if (l->st != SS_OK)
            return l->st;
        if ((fm > 0) == (flo > 0))
            lo = mid;
        else {
            hi = mid;
            *out = l->p;
        }
    }
    return SS_OK;
}

/* The special point where test k changes sign between a (arclength 0) and
 * b (h), to 1e-10 h in arclength.  The test functions of a fold (the
 * tangent's parameter component), a period doubling and a torus are
 * smooth with a simple root there, so GSL's Brent solver finds it in a
 * few corrections; a bound on the parameter would not do, since at a fold
 * the parameter is stationary and agrees on both sides of a wide bracket.
 * The sequence change (a +-1 step) is bisected, and so is any bracket
 * whose ends, corrected once more, no longer straddle the root (a root
 * within rounding of an end). */
static int locate(const cont *c, int k, const point *a, const point *b,
                  double h, point *out)
{
    locate_ctx l = {c, k, SS_OK, a, *b};
    double flo = test_function(c->n, k, a, a);
    *out = *b;
    if (k == TF_SEQ)
        return bisect(&l, flo, 0, h, h, out);
    gsl_function F = {test_at, &l};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s)
        return ss_error_set(c->err, SS_ENOMEM, "out of memory");
    ss_gsl_fn G;
    ss__gsl_fn_init(&G, &F);
    int st = ss__root_set(s, &G, 0, h);
    if (st != GSL_SUCCESS) {
        gsl_root_fsolver_free(s);
        return l.st != SS_OK ? l.st : bisect(&l, flo, 0, h, h, out);
    }
    for (int it = 0; st == GSL_SUCCESS && it < LOCATE_MAX; it++) {
        if ((st = ss__root_iterate(s, &G)) != GSL_SUCCESS)
            break;
        double lo = gsl_root_fsolver_x_lower(s);
        double hi = gsl_root_fsolver_x_upper(s);
        if (ss__root_test_interval(lo, hi, 1e-10 * h, 0) == GSL_SUCCESS)
            break;
    }
    double r = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    if (l.st != SS_OK)
        return l.st;
    if (st != GSL_SUCCESS)
        return ss_error_set(c->err, SS_EGSL, "%s test: %s",
                            tf_names[k], gsl_strerror(st));
    test_at(r, &l); /* the point at the root itself */
    if (l.st != SS_OK)
        return l.st;
    *out = l.p;
    return SS_OK;
}

void ss_cont_result_free(ss_cont_result *res)
{
    free(res->points);
    memset(res, 0, sizeof *res);
}

static int emit(const ss_cont_opts *o, ss_cont_result *res,
                const ss_cont_point *p, ss_error *err)
{
    int st = push(res, p, err);
    if (st == SS_OK && o->on_point && o->on_point(p, o->cb_ctx))
        st = SS_EINTERRUPT;
    return st;
}

/* Steps below CREEP times the smallest: the branch creeps (end_at_grazing). */
#define CREEP 10

/* A grazing ahead, as the map's watch reads its monitors (the piecewise
 * model's: theta_dot dips to 0 inside a slip phase, |u| rises to W S_f
 * inside a stick, a slip's end or a release turns tangent; beyond each
 * the phase ends elsewhere and the cycle jumps, its sequence of phases
 * perhaps the same: grazing_jump; or a slip's end at the rule's limit,
 * where the rule switches between stick and reversal, a kink which the
 * corrector may fail to cross).  Read where the corrector stalls or
 * creeps. */
static ss_stall stall_at(const cont *c, const ss_cont_point *q)
{
    const ss_cont_watch *w = c->map->watch;
    return w && w->stall ? w->stall(q) : SS_STALL_NONE;
}

static int grazing_jump(const cont *c, const ss_cont_point *q)
{
    ss_stall k = stall_at(c, q);
    return k != SS_STALL_NONE && k != SS_STALL_RULE_LIMIT;
}

/* A step from a to b over a tangency that the monitors saw coming. */
static int crossed_grazing(const cont *c, const ss_cont_point *a,
                           const ss_cont_point *b)
{
    const ss_cont_watch *w = c->map->watch;
    return w && w->crossed && w->crossed(a, b);
}

/* The map's refined monitors into q, where they are read. */
static void refine_monitors(const cont *c, ss_cont_point *q)
{
    if (c->map->monitor)
        c->map->monitor(c->map->ctx, q->param, q->x, q, NULL);
}

/* The branch ends at q, at a grazing (stall_at), and no corrector
 * crosses it.  q is emitted, labelled, and the message names the monitor
 * and its value (the watch's words). */
static int end_at_grazing(const cont *c, const ss_cont_opts *opts,
                          ss_cont_result *res, ss_cont_point *q,
                          ss_error *err)
{
    int st;
    q->label = "grazing";
    if ((st = emit(opts, res, q, err)) != SS_OK)
        return res->stop_reason = st;
    res->nspecial++;
    char why[sizeof err->message] = "a grazing";
    const ss_cont_watch *w = c->map->watch;
    if (w && w->describe)
        w->describe(q, stall_at(c, q), why, sizeof why);
    return res->stop_reason = ss_error_set(err, SS_NEVER, "the branch ends "
                                           "at %.17g: %s", q->param, why);
}

/* The corrector's iterates can cycle across a kink of P, where a phase
 * appears or vanishes (a sequence change: a reversal of zero length at
 * |u| = W C_f), so that no step, however short, converges, though the
 * branch goes on through it.  Step over it at fixed mu, ahead of a by
 * 1e-7 to 1e-4 relative, from a's state: the first cycle found is b if its
 * sequence differs from a's and it lies close to a (a continuous branch
 * with a kink, not a jump to another cycle). */
static int cross_kink(const cont *c, const point *a, point *b, int *iters,
                      ss_cont_point *kink)
{
    int n = c->n, m = n + 1;
    double tn = fabs(a->T[n]) / sqrt(dot(m, a->T, a->T));
    if (!(tn > 0.1))
        return 0; /* (near a fold the fixed-mu step misses the branch) */
    double Tm[NMAX + 1] = {0}, ax = sqrt(dot(n, a->Z, a->Z));
    Tm[n] = 1;
    for (double d = 1e-7; d <= 1.5e-4; d *= 10) {
        double Z[NMAX + 1];
        memcpy(Z, a->Z, sizeof Z);
        Z[n] += copysign(d * fmax(1.0, fabs(a->Z[n])), a->T[n]);
        if (correct(c, Z, Tm, b, iters) != SS_OK
            || strcmp(b->info.sequence, a->info.sequence) == 0)
            continue;
        double dx = 0;
        for (int i = 0; i < n; i++)
            dx += (b->Z[i] - a->Z[i]) * (b->Z[i] - a->Z[i]);
        if (!(sqrt(dx) <= 1e-3 * (1 + ax))
            || !(fabs(b->info.period - a->info.period)
                 <= 1e-3 * a->info.period))
            return 0; /* another cycle: a jump, not a kink */
        /* on, in mu, the way a went (the tangents of the two sides of a
         * kink differ; away from a fold the direction in mu is kept) */
        if ((b->T[n] > 0) != (a->T[n] > 0))
            for (int i = 0; i < m; i++)
                b->T[i] = -b->T[i];
        /* the sequence change itself, by bisection in mu with fixed-mu
         * Newton from the nearer side's cycle, to 1e-10 relative: *kink
         * is the first cycle of b's sequence */
        point lo = *a, hi = *b;
        for (int it = 0; it < 60; it++) {
            if (fabs(hi.Z[n] - lo.Z[n]) <= 1e-10 * fmax(1.0, fabs(a->Z[n])))
                break;
            point t;
            double Zq[NMAX + 1];
            memcpy(Zq, lo.Z, sizeof Zq);
            Zq[n] = 0.5 * (lo.Z[n] + hi.Z[n]);
            int it2;
            if (correct(c, Zq, Tm, &t, &it2) != SS_OK) {
                memcpy(Zq, hi.Z, sizeof Zq);
                Zq[n] = 0.5 * (lo.Z[n] + hi.Z[n]);
                if (correct(c, Zq, Tm, &t, &it2) != SS_OK)
                    break;
            }
            if (strcmp(t.info.sequence, a->info.sequence) == 0)
                lo = t;
            else
                hi = t;
        }
        *kink = hi.info;
        return 1;
    }
    return 0;
}

/* ---- the driver, in pieces over ss_cont_state -------------------------- */

/* What an attempted step came to: try again with the step as it now is,
 * a regular point accepted, or the branch's end (its status in *rc). */
enum { STEP_RETRY, STEP_ACCEPT, STEP_END };

static cont cont_of(const ss_cont_state *s, ss_error *err)
{
    cont c = {s->map, s->n, s->scale, err, 0, 0, 0};
    return c;
}

double ss_cont_scale(double from, double to, double mu0)
{
    double lo = fmin(from, to), hi = fmax(from, to);
    return fmax((hi - lo) / 10, 1e-6 * fmax(1, fabs(mu0)));
}

/* The state's settings from opts, and the first point corrected at fixed
 * mu0 with its tangent toward `to`; nothing emitted. */
static int start_state(const ss_cycle_map *map, const double *x0, double mu0,
                       const ss_cont_opts *opts, ss_cont_state *s,
                       ss_error *err)
{
    int n = map->n, m = n + 1;
    memset(s, 0, sizeof *s);
    if (n < 1 || n > NMAX)
        return ss_error_set(err, SS_EINVAL, "section dimension %d", n);
    s->map = map;
    s->n = n;
    s->lo = fmin(opts->from, opts->to);
    s->hi = fmax(opts->from, opts->to);
    s->scale = ss_cont_scale(opts->from, opts->to, mu0);
    s->max_points = opts->max_points > 0 ? opts->max_points
                                           : SS_CONT_MAX_POINTS;
    s->h = opts->h0 > 0 ? opts->h0 : 0.05;
    s->hmin = opts->hmin > 0 ? opts->hmin : 1e-7;
    s->hmax = opts->hmax > 0 ? opts->hmax : 0.5;
    cont c = cont_of(s, err);
    double T0[NMAX + 1] = {0};
    T0[n] = opts->to >= opts->from ? 1 : -1;
    double Z0[NMAX + 1];
    memcpy(Z0, x0, (size_t)n * sizeof *Z0);
    Z0[n] = mu0 / c.sigma;
    int st = correct(&c, Z0, T0, &s->at, &s->iters);
    if (st != SS_OK) {
        char why[sizeof err->message];
        snprintf(why, sizeof why, "%s", err->message);
        return ss_error_set(err, st, "the starting cycle does not converge "
                            "at %.17g: %s", mu0, why);
    }
    if (dot(m, s->at.T, T0) < 0)
        for (int i = 0; i < m; i++)
            s->at.T[i] = -s->at.T[i];
    s->at.info.label = NULL;
    s->regular = 1;
    return SS_OK;
}

int ss_cont_begin(const ss_cycle_map *map, const double *x0, double mu0,
                  const ss_cont_opts *opts, ss_cont_state *s,
                  ss_cont_result *res, ss_error *err)
{
    ss_error own = {0, ""};
    if (!err)
        err = &own;
    memset(res, 0, sizeof *res);
    int st = start_state(map, x0, mu0, opts, s, err);
    if (st == SS_OK)
        st = emit(opts, res, &s->at.info, err);
    return st == SS_OK ? SS_OK : (res->stop_reason = st);
}

int ss_cont_resume(const ss_cycle_map *map, const double *xa, double mua,
                   const double *xb, double mub, int regular,
                   const ss_cont_opts *opts, ss_cont_state *s,
                   ss_cont_result *res, ss_error *err)
{
    ss_error own = {0, ""};
    if (!err)
        err = &own;
    memset(res, 0, sizeof *res);
    int st = start_state(map, xa, mua, opts, s, err);
    if (st != SS_OK)
        return res->stop_reason = st;
    int n = s->n, m = n + 1;
    double d[NMAX + 1];
    for (int i = 0; i < n; i++)
        d[i] = xb[i] - s->at.Z[i];
    d[n] = mub / s->scale - s->at.Z[n];
    double h = dot(m, s->at.T, d);
    if (!isfinite(h) || h == 0)
        return res->stop_reason = ss_error_set(err, SS_ENUMERIC, "no step "
                                  "from %.17g to %.17g", mua, mub);
    if (h < 0) { /* travelling toward `from` (past a fold) */
        for (int i = 0; i < m; i++)
            s->at.T[i] = -s->at.T[i];
        h = -h;
    }
    s->h = h;
    s->regular = regular > 1 ? regular - 1 : 1;
    /* b exactly at an end of [lo, hi] (or at the domain's limit 0) is
     * where the step from a landed (land_at_end), which the plain step of
     * length h need not reach again: it may stop a rounding short, and the
     * branch then land a second time (a table with b twice) */
    if (mub == s->lo || mub == s->hi || mub == 0) {
        s->landing = 1;
        s->land = mub;
    }
    return SS_OK;
}

/* The predictor: Z_a + h T_a. */
static void predict(const point *a, int m, double h, double *Zp)
{
    for (int i = 0; i < m; i++)
        Zp[i] = a->Z[i] + h * a->T[i];
}

/* The map ceases to exist at the prediction Zp (SS_NEVER or SS_EDOMAIN
 * from the corrector).  If a cycle still exists at the predicted mu
 * (fixed-mu Newton from a), the prediction was poor: shorten the step.
 * Otherwise the branch ends at an existence boundary (a slip phase's end
 * grazes theta_dot = 0): bisect on mu with fixed-mu Newton to 1e-9
 * relative, and end there, labelled. */
static int existence_end(const cont *c, ss_cont_state *s, const double *Zp,
                         const ss_cont_opts *opts, ss_cont_result *res,
                         int *rc)
{
    int n = c->n, iters, st;
    ss_error *err = c->err;
    const point *a = &s->at;
    double muhi = Zp[n], mulo = a->Z[n], Tm[NMAX + 1] = {0};
    Tm[n] = 1;
    point q = *a, t;
    double Zq[NMAX + 1];
    memcpy(Zq, a->Z, sizeof Zq);
    Zq[n] = muhi;
    if (correct(c, Zq, Tm, &t, &iters) == SS_OK) {
        s->h *= 0.5;
        return STEP_RETRY;
    }
    /* (not cut short by opts->stop: a SIGINT now is acted on once the end
     * is found, so the branch ends where an uninterrupted run ends it,
     * never at a half-bisected point) */
    for (int it = 0; it < 200; it++) {
        if (fabs(muhi - mulo) * c->sigma
            <= 1e-9 * fmax(1.0, fabs(c->sigma * mulo)))
            break;
        memcpy(Zq, q.Z, sizeof Zq);
        Zq[n] = 0.5 * (mulo + muhi);
        if (correct(c, Zq, Tm, &t, &iters) == SS_OK)
            q = t, mulo = Zq[n];
        else
            muhi = Zq[n];
    }
    /* The cycle may exist at muhi after all, out of the reach of Newton
     * from a (the step from k = 2457 to 2575 predicted a state whose slip
     * never ends, and so did Newton from there, while every bisection
     * point converged): from the last point, 1e-9 away, Newton decides.
     * Then the step was too long. */
    memcpy(Zq, q.Z, sizeof Zq);
    Zq[n] = muhi;
    t.info.label = NULL; /* (the map may name its SS_NEVER) */
    if (correct(c, Zq, Tm, &t, &iters) == SS_OK) {
        s->h *= 0.5;
        return STEP_RETRY;
    }
    /* why, as the map says it beyond: the piecewise map's "no stick onset
     * follows" is a slip's end grazing theta_dot = 0; the smooth map's own
     * words name a cycle shrunk onto the steady rotation (labelled hopf)
     * or no return at all */
    char why[sizeof err->message];
    snprintf(why, sizeof why, "%s", err->message);
    int shrunk = t.info.label && strcmp(t.info.label, "hopf") == 0;
    q.info.label = shrunk ? "hopf" : "grazing";
    if ((st = emit(opts, res, &q.info, err)) != SS_OK) {
        *rc = res->stop_reason = st;
        return STEP_END;
    }
    res->nspecial++;
    *rc = res->stop_reason = ss_error_set(err, SS_NEVER,
          "the branch ends at %.17g: beyond it no cycle of this kind exists "
          "(%s)", q.info.param, c->map->exact
          ? "a slip phase's end grazes theta_dot = 0" : why);
    return STEP_END;
}

/* The corrector failed at the shortest step: over a kink at fixed mu
 * (cross_kink), labelled, on from b with a short step; STEP_RETRY when
 * there is no kink to cross. */
static int kink_crossing(const cont *c, ss_cont_state *s, point *b,
                         const ss_cont_opts *opts, ss_cont_result *res,
                         int *rc)
{
    ss_cont_point kink;
    int iters, st;
    if (!cross_kink(c, &s->at, b, &iters, &kink))
        return STEP_RETRY;
    kink.label = "sequence-change";
    if ((st = emit(opts, res, &kink, c->err)) != SS_OK) {
        *rc = res->stop_reason = st;
        return STEP_END;
    }
    res->nspecial++;
    b->info.label = NULL;
    if ((st = emit(opts, res, &b->info, c->err)) != SS_OK) {
        *rc = res->stop_reason = st;
        return STEP_END;
    }
    s->regular++;
    s->at = *b;
    s->h = 1e3 * s->hmin;
    return STEP_ACCEPT;
}

/* The corrector failed: a shorter step, and below the smallest the end,
 * at a grazing where the monitors name one. */
static int stall(const cont *c, ss_cont_state *s, int st,
                 const ss_cont_opts *opts, ss_cont_result *res, int *rc)
{
    ss_error *err = c->err;
    s->h *= 0.5;
    if (s->h >= s->hmin)
        return STEP_RETRY;
    refine_monitors(c, &s->at.info);
    if (stall_at(c, &s->at.info) != SS_STALL_NONE) {
        *rc = end_at_grazing(c, opts, res, &s->at.info, err);
        return STEP_END;
    }
    char why[sizeof err->message];
    snprintf(why, sizeof why, "%s", st == SS_EMAXITER
             ? "the corrector does not converge" : err->message);
    *rc = res->stop_reason = ss_error_set(err, SS_EMAXITER,
          "the branch cannot be continued past %.17g (step below %g): %s",
          s->at.info.param, s->hmin, why);
    return STEP_END;
}

/* A corrected b that may not stand: the tangent turned sharply (the
 * corrector may have jumped to another part of the branch), the
 * correction was longer than the step (on the branch it is of order h^2
 * times the curvature, so the step was too long or the corrector went to
 * another cycle, one 0.6 away in the state next to a grazing), or the
 * step went over a tangency: shorter steps, down to the smallest, where
 * the tangency ends the branch.  STEP_ACCEPT: b stands. */
static int check_step(const cont *c, ss_cont_state *s, const point *b,
                      const double *Zp, const ss_cont_opts *opts,
                      ss_cont_result *res, int *rc)
{
    int m = c->n + 1;
    const point *a = &s->at;
    if (dot(m, a->T, b->T) < 0.9 && s->h > 1e-4) {
        s->h *= 0.5;
        return STEP_RETRY;
    }
    double dc = 0;
    for (int i = 0; i < m; i++)
        dc += (b->Z[i] - Zp[i]) * (b->Z[i] - Zp[i]);
    int crossed = crossed_grazing(c, &a->info, &b->info);
    if (sqrt(dc) > s->h || crossed) {
        if (s->h * 0.5 >= s->hmin) {
            s->h *= 0.5;
            return STEP_RETRY;
        }
        if (crossed && grazing_jump(c, &s->at.info)) {
            *rc = end_at_grazing(c, opts, res, &s->at.info, c->err);
            return STEP_END;
        }
        if (crossed) {
            *rc = res->stop_reason = ss_error_set(c->err, SS_EMAXITER,
                  "the branch cannot be continued past %.17g (step below "
                  "%g): every step goes over a tangency (release margin "
                  "%.3g, slip-end slope %.3g)", a->info.param, s->hmin,
                  a->info.monitor[SS_STALL_RELEASE],
                  a->info.monitor[SS_STALL_SLIP_END]);
            return STEP_END;
        }
    }
    return STEP_ACCEPT;
}

/* The special points between a and b (arclength h apart), located and
 * emitted in arclength order. */
static int special_points(const cont *c, const point *a, const point *b,
                          double h, const ss_cont_opts *opts,
                          ss_cont_result *res)
{
    int n = c->n, m = n + 1, st;
    point sp[TF_N];
    double spos[TF_N];
    int ns = 0;
    for (int k = 0; k < TF_N; k++) {
        double fa = test_function(n, k, a, a);
        double fb = test_function(n, k, b, a);
        if ((fa > 0) == (fb > 0) || fa == 0)
            continue;
        if ((st = locate(c, k, a, b, h, &sp[ns])) != SS_OK)
            continue; /* could not localise: skip the label */
        if (k == TF_TORUS) { /* a real pair with product 1 is no torus */
            int complex_pair = 0;
            for (int i = 0; i < sp[ns].info.nmult; i++)
                complex_pair |= sp[ns].info.mult_im[i] != 0;
            if (!complex_pair)
                continue;
        }
        if (k == TF_FOLD) {
            /* a fold of a smooth map has a multiplier 1; where none is
             * near, the tangent's mu component crossed 0 on a steep
             * stretch (the cycle's state racing ahead of mu as a grazing
             * nears), while mu itself went on */
            double d1 = INFINITY;
            for (int i = 0; i < sp[ns].info.nmult; i++)
                d1 = fmin(d1, cabs(mult(&sp[ns].info, i) - 1));
            if (!(d1 < 1e-3))
                continue;
        }
        sp[ns].info.label = tf_names[k];
        if (k == TF_SEQ && c->map->watch && c->map->watch->seq_grazing) {
            ss_cont_point ai = a->info;
            refine_monitors(c, &sp[ns].info);
            refine_monitors(c, &ai);
            if (c->map->watch->seq_grazing(&ai, &sp[ns].info))
                sp[ns].info.label = "grazing";
        }
        double d[NMAX + 1];
        for (int i = 0; i < m; i++)
            d[i] = sp[ns].Z[i] - a->Z[i];
        spos[ns++] = dot(m, d, a->T);
    }
    for (int i = 1; i < ns; i++) /* insertion sort by position */
        for (int j = i; j > 0 && spos[j] < spos[j - 1]; j--) {
            point t = sp[j];
            double tp = spos[j];
            sp[j] = sp[j - 1], spos[j] = spos[j - 1];
            sp[j - 1] = t, spos[j - 1] = tp;
        }
    for (int i = 0; i < ns; i++) {
        if ((st = emit(opts, res, &sp[i].info, c->err)) != SS_OK)
            return st;
        res->nspecial++;
    }
    return SS_OK;
}

/* Steps within CREEP of the smallest, accepted: a branch that nears a
 * grazing at a steep, square-root-like end (the cycle's state racing
 * ahead of mu) creeps on, its corrector failing at every longer step, and
 * never stalls (a slip end with J_B |theta''| = 2e-6 W S_f, 1e-11 in mu a
 * step); where the refined monitors say so, it ends there. */
static int grazing_end(const cont *c, const ss_cont_state *s,
                       const point *b, const ss_cont_opts *opts,
                       ss_cont_result *res, int *rc)
{
    if (!(s->h < CREEP * s->hmin))
        return STEP_ACCEPT;
    ss_cont_point q = b->info;
    refine_monitors(c, &q);
    if (!grazing_jump(c, &q))
        return STEP_ACCEPT;
    *rc = end_at_grazing(c, opts, res, &q, c->err);
    return STEP_END;
}

/* The next step from the corrector's work at the last one. */
static void adapt_step(ss_cont_state *s, int iters)
{
    if (iters <= 3)
        s->h = fmin(1.5 * s->h, s->hmax);
    else if (iters >= 6)
        s->h *= 0.7;
}

/* The last step: the branch reaches `bound`, an end of [lo, hi] or the
 * parameter's domain limit 0, within this step (the prediction or the
 * corrected point lies beyond).  It lands there exactly: the point at mu
 * = bound by Newton at fixed mu from the tangent's prediction there, the
 * special points between a and it located, both emitted, and the branch
 * ends, SS_OK, saying where.  Where no cycle is found there close to the
 * tangent's prediction (the branch turns before it, or the step was too
 * long), a shorter step; where the bound lies outside the parameter's
 * domain (kappa_p < 0), the domain's limit 0 if it lies on the way. */
static int land_at_end(const cont *c, ss_cont_state *s, double bound,
                       const ss_cont_opts *opts, ss_cont_result *res,
                       int *rc)
{
    int n = c->n, m = n + 1, iters, st;
    point *a = &s->at, q;
    double zb = bound / c->sigma, hl = (zb - a->Z[n]) / a->T[n];
    if (!(hl > 0) || !(hl <= s->h)) {
        /* (the tangent heads away from the bound: the corrector went
         * round a turn; shorter steps follow it) */
        s->h *= 0.5;
        return s->h >= s->hmin ? STEP_RETRY : STEP_ACCEPT;
    }
    double Zq[NMAX + 1], Tm[NMAX + 1] = {0};
    Tm[n] = 1;
    predict(a, m, hl, Zq);
    Zq[n] = zb;
    cont cl = *c;
    cl.landing = 1;
    cl.land = bound;
    cl.zland = zb;
    st = correct(&cl, Zq, Tm, &q, &iters);
    if (st == SS_EINVAL && bound != 0 && (a->info.param > 0) != (bound > 0))
        return land_at_end(c, s, 0, opts, res, rc);
    double dc = 0;
    for (int i = 0; st == SS_OK && i < m; i++)
        dc += (q.Z[i] - Zq[i]) * (q.Z[i] - Zq[i]);
    if (st != SS_OK || sqrt(dc) > hl) {
        s->h = 0.5 * hl;
        if (s->h >= s->hmin)
            return STEP_RETRY;
        if (st == SS_EINVAL) {
            *rc = res->stop_reason = ss_error_set(c->err, SS_EDOMAIN,
                  "the branch stops at %.17g: the parameter's domain ends "
                  "before %.17g (%s)", a->info.param, bound,
                  c->err->message);
            return STEP_END;
        }
        return STEP_ACCEPT; /* (no landing: the ordinary step decides) */
    }
    if (dot(m, q.T, a->T) < 0)
        for (int i = 0; i < m; i++)
            q.T[i] = -q.T[i];
    double d[NMAX + 1];
    for (int i = 0; i < m; i++)
        d[i] = q.Z[i] - a->Z[i];
    if ((st = special_points(c, a, &q, dot(m, d, a->T), opts, res))
            != SS_OK
        || (q.info.label = NULL,
            (st = emit(opts, res, &q.info, c->err)) != SS_OK)) {
        *rc = res->stop_reason = st;
        return STEP_END;
    }
    s->regular++;
    s->at = q;
    s->iters = iters;
    *rc = res->stop_reason = ss_error_set(c->err, SS_OK, "the branch "
          "reaches %.17g, the end of %s", bound, bound == s->lo
          || bound == s->hi ? "the interval" : "the parameter's domain");
    return STEP_END;
}

/* Steps that collapse: COLLAPSE_N accepted steps in a row none longer
 * than COLLAPSE_H (a tenth of the creep of any branch that ends well in
 * the tests, 4e-4 over 20 steps; the smooth model's shooting creeps
 * at 2e-6 where its multipliers reach 200).  The branch ends at once,
 * at a grazing where the refined monitors name one, else saying where
 * and how the corrector fares. */
#define COLLAPSE_N 20
#define COLLAPSE_H 1e-4

static int collapse(const cont *c, ss_cont_state *s, double h,
                    const ss_cont_opts *opts, ss_cont_result *res, int *rc)
{
    s->creep = h <= COLLAPSE_H ? s->creep + 1 : 0;
    if (s->creep < COLLAPSE_N)
        return STEP_ACCEPT;
    ss_cont_point q = s->at.info;
    refine_monitors(c, &q);
    if (stall_at(c, &q) != SS_STALL_NONE) {
        *rc = end_at_grazing(c, opts, res, &q, c->err);
        return STEP_END;
    }
    *rc = res->stop_reason = ss_error_set(c->err, SS_STALLED,
          "the branch stalls at %.17g: %d steps in a row no longer than %g "
          "(the corrector fails at every longer one), largest |multiplier| "
          "%.3g", q.param, COLLAPSE_N, COLLAPSE_H, q.max_abs_multiplier);
    return STEP_END;
}

/* One attempt at a step from s->at. */
static int attempt(const cont *c, ss_cont_state *s, const ss_cont_opts *opts,
                   ss_cont_result *res, int *rc)
{
    int n = c->n, m = n + 1, iters, r;
    ss_error *err = c->err;
    if (opts->stop && *opts->stop) {
        *rc = res->stop_reason = ss_error_set(err, SS_EINTERRUPT,
              "interrupted after %zu points", res->npoints);
        return STEP_END;
    }
    if (s->landing) { /* (ss_cont_resume: the step lands, as it did) */
        s->landing = 0;
        double hl = (s->land / c->sigma - s->at.Z[n]) / s->at.T[n];
        if (hl > 0) {
            s->h = fmax(s->h, hl);
            if ((r = land_at_end(c, s, s->land, opts, res, rc))
                != STEP_ACCEPT)
                return r;
        }
    }
    point b;
    double Zp[NMAX + 1];
    predict(&s->at, m, s->h, Zp);
    int st = correct(c, Zp, s->at.T, &b, &iters);
    double mup = c->sigma * Zp[n];
    if (st != SS_OK && (mup < s->lo || mup > s->hi)
        && (r = land_at_end(c, s, mup < s->lo ? s->lo : s->hi, opts, res,
                            rc)) != STEP_ACCEPT)
        return r;
    if (st == SS_EINVAL && s->at.info.param != 0
        && (mup > 0) != (s->at.info.param > 0)
        && (r = land_at_end(c, s, 0, opts, res, rc)) != STEP_ACCEPT)
        return r; /* (the domain of kappa_p, beta_v, ... ends at 0) */
    if (st == SS_NEVER || st == SS_EDOMAIN)
        return existence_end(c, s, Zp, opts, res, rc);
    if (st != SS_OK && s->h * 0.5 < s->hmin
        && (r = kink_crossing(c, s, &b, opts, res, rc)) != STEP_RETRY)
        return r;
    if (st != SS_OK)
        return stall(c, s, st, opts, res, rc);
    if ((r = check_step(c, s, &b, Zp, opts, res, rc)) != STEP_ACCEPT)
        return r;
    if (b.info.param < s->lo || b.info.param > s->hi) {
        r = land_at_end(c, s, b.info.param < s->lo ? s->lo : s->hi, opts,
                        res, rc);
        if (r != STEP_ACCEPT)
            return r;
        /* (no landing below the smallest step: the branch has left) */
        *rc = res->stop_reason = ss_error_set(err, SS_OK, "the branch "
              "leaves [%.17g, %.17g] after %.17g", s->lo, s->hi,
              s->at.info.param);
        return STEP_END;
    }
    if ((st = special_points(c, &s->at, &b, s->h, opts, res)) != SS_OK) {
        *rc = res->stop_reason = st;
        return STEP_END;
    }
    if ((r = grazing_end(c, s, &b, opts, res, rc)) != STEP_ACCEPT)
        return r;
    b.info.label = NULL;
    if ((st = emit(opts, res, &b.info, err)) != SS_OK) {
        *rc = res->stop_reason = st;
        return STEP_END;
    }
    s->regular++;
    s->at = b;
    s->iters = iters;
    double h = s->h;
    adapt_step(s, iters);
    return collapse(c, s, h, opts, res, rc);
}

int ss_cont_step(ss_cont_state *s, const ss_cont_opts *opts,
                 ss_cont_result *res, int *done, ss_error *err)
{
    /* (the maps' messages are read back: a caller's NULL gets our own) */
    ss_error own = {0, ""};
    if (!err)
        err = &own;
    cont c = cont_of(s, err);
    *done = 1;
    while (s->regular < s->max_points) {
        int rc = SS_OK, r = attempt(&c, s, opts, res, &rc);
        if (r == STEP_END)
            return rc;
        if (r == STEP_ACCEPT) {
            *done = 0;
            return SS_OK;
        }
    }
    res->stop_reason = SS_HORIZON;
    return SS_OK;
}

int ss_cont_run(ss_cont_state *s, const ss_cont_opts *opts,
                ss_cont_result *res, ss_error *err)
{
    for (;;) {
        int done, st = ss_cont_step(s, opts, res, &done, err);
        if (done)
            return st;
    }
}

int ss_continue_cycles(const ss_cycle_map *map, const double *x0, double mu0,
                       const ss_cont_opts *opts, ss_cont_result *res,
                       ss_error *err)
{
    ss_error own = {0, ""};
    if (!err)
        err = &own;
    ss_cont_state s;
    int st = ss_cont_begin(map, x0, mu0, opts, &s, res, err);
    if (st != SS_OK)
        return st;
    return ss_cont_run(&s, opts, res, err);
}
