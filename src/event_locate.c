/* event_locate.c: first root of an event function, never missed.
 *
 * The caller supplies g(s), g'(s) and m2 >= sup_{s' >= s} |g''(s')| (the
 * phases get it from an energy norm that the homogeneous flow does not
 * increase).  With G = sigma g >= 0 just after the start, Taylor's theorem
 * gives for h >= 0
 *     L(h) = G0 + G1 h - m2 h^2 / 2  <=  G(s + h)  <=  G0 + G1 h + m2 h^2 / 2 = U(h).
 * The first root h_L of L is a step that cannot pass a root.  When U has a
 * root h_U (G1 < 0, G1^2 > 2 m2 G0), G(s + h_U) <= 0 and G' <= G1 + m2 h
 * < 0 on [0, h_U]: [s + h_L, s + h_U] holds exactly one, simple, root.
 * G is monotone there, so Newton's method with the analytic G' (which the
 * caller returns anyway) converges from the tangent root h_t = G0 / -G1,
 * which lies in [h_L, h_U] (L(h_t) < 0 < U(h_t) and h_t < -G1 / (2 m2));
 * every iterate that would leave the bracket, shrunk by the sign of each
 * value, is replaced by bisection, so the polish cannot fail to converge
 * and never leaves the proven bracket.  Near a tangency the safe steps close
 * in on the minimum geometrically; once G0 is within rounding of zero with
 * a slope that cannot be told from zero, the root is a grazing (double)
 * root.  No sampling step is ever guessed.
 */
#include <float.h>
#include <math.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include "piecewise_impl.h"

#define MAX_SAFE_STEPS 100000
#define MAX_BRENT_ITERS 200
#define MAX_POLISH_ITERS 200 /* Newton or, failing it, bisection */
#define ROUNDING 64.0 /* rounding tolerance on g: ROUNDING eps scale */

typedef struct brent_ctx {
    event_eval_fn f;
    const void *ctx;
    ss_piecewise_stats *stats;
} brent_ctx;

static double brent_g(double s, void *vp)
{
    brent_ctx *b = vp;
    double g, dg, m2, sc;
    b->f(b->ctx, s, &g, &dg, &m2, &sc);
    b->stats->g_evals++;
    return g;
}

/* First root of L(h) = G0 + G1 h - m2 h^2/2, G0 >= 0, without cancellation. */
static double lower_root(double G0, double G1, double m2)
{
    if (m2 <= 0)
        return G1 < 0 ? G0 / -G1 : INFINITY;
    double r = sqrt(G1 * G1 + 2 * m2 * G0);
    return G1 >= 0 ? (G1 + r) / m2 : 2 * G0 / (r - G1);
}

static double brent_dg(double s, void *vp)
{
    brent_ctx *b = vp;
    double g, dg, m2, sc;
    b->f(b->ctx, s, &g, &dg, &m2, &sc);
    b->stats->g_evals++;
    return dg;
}

static int polish(event_eval_fn f, const void *ctx, int derivative,
                  double lo, double hi, double t0, double rtol, double *root,
                  ss_piecewise_stats *stats, ss_error *err)
{
    brent_ctx bc = {f, ctx, stats};
    gsl_function F = {derivative ? brent_dg : brent_g, &bc};
    gsl_root_fsolver *solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!solver)
        return ss_error_set(err, SS_ENOMEM, "cannot allocate root solver");
    int st = gsl_root_fsolver_set(solver, &F, lo, hi);
    if (st != GSL_SUCCESS) {
        gsl_root_fsolver_free(solver);
        return ss_error_set(err, SS_EGSL, "root bracket [%.17g, %.17g] "
                            "rejected by GSL: %s", t0 + lo, t0 + hi,
                            gsl_strerror(st));
    }
    int it = 0;
    st = GSL_CONTINUE;
    while (st == GSL_CONTINUE && it++ < MAX_BRENT_ITERS) {
        stats->root_iters++;
        if ((st = gsl_root_fsolver_iterate(solver)) != GSL_SUCCESS)
            break;
        lo = gsl_root_fsolver_x_lower(solver);
        hi = gsl_root_fsolver_x_upper(solver);
        double tol = fmax(rtol * (fabs(t0) + fabs(lo)), 2 * DBL_EPSILON * lo);
        st = (hi - lo <= tol) ? GSL_SUCCESS : GSL_CONTINUE;
    }
    *root = gsl_root_fsolver_root(solver);
    gsl_root_fsolver_free(solver);
    if (st == GSL_CONTINUE)
        return ss_error_set(err, SS_EMAXITER, "root polishing did not "
                            "converge in %d iterations near t = %.17g",
                            MAX_BRENT_ITERS, t0 + *root);
    if (st != GSL_SUCCESS)
        return ss_error_set(err, SS_EGSL, "root polishing failed near "
                            "t = %.17g: %s", t0 + *root, gsl_strerror(st));
    return SS_OK;
}

/* A grazing root found at s is only known to within sqrt(tau / m2); the
 * tangency itself is the simple root of g' nearby, located to rounding. */
static double refine_tangency(event_eval_fn f, const void *ctx, int sigma,
                              double s, double m2, double tau, double t0,
                              double rtol, ss_piecewise_stats *stats)
{
    if (!(m2 > 0))
        return s;
    double d = 4 * sqrt(2 * tau / m2) + 4 * DBL_EPSILON * s;
    double lo = fmax(0, s - d), hi = s + d, g, dlo, dhi, m, sc, r = s;
    f(ctx, lo, &g, &dlo, &m, &sc);
    f(ctx, hi, &g, &dhi, &m, &sc);
    stats->g_evals += 2;
    if (!(sigma * dlo < 0 && sigma * dhi > 0))
        return s;
    if (polish(f, ctx, 1, lo, hi, t0, rtol, &r, stats, NULL) != SS_OK)
        return s;
    return r;
}

/* Newton's method in the proven bracket [a, b] (G(a) >= 0 >= G(b)), from x.
 * m2 bounds |G''| and mu > 0 bounds |G'| from below on the whole bracket
 * (from its start s: |G'(s + h)| >= -G1 - m2 h >= sqrt(disc) up to h_U).
 * For the root r, e = x - r obeys |e| <= |G(x)| / mu', mu' >= mu the bound
 * on the current, smaller bracket, and the Newton point xn = x + dx,
 * dx = -G(x) / G'(x), obeys |xn - r| <= m2 e^2 / |G'(x)| (G(x) = G'(xi) e,
 * |G'(xi) - G'(x)| <= m2 |e|).  Once that bound is below the tolerance, xn
 * is the root and is not evaluated.  Returns 1 with the root in *root and
 * the values of the last evaluation in *at, 0 if rounding defeated the
 * bound (G > 0 up to b), or a negative status. */
static int polish_newton(event_eval_fn f, const void *ctx, int sigma,
                         double a, double b, double x, double m2, double mu,
                         double t0, double rtol, double *root, double at[4],
                         ss_piecewise_stats *stats, ss_error *err)
{
    int below = 0; /* some value G <= 0 was seen: b is confirmed */
    for (int it = 0; it < MAX_POLISH_ITERS; it++) {
        double g, dg, m2x, sc;
        f(ctx, x, &g, &dg, &m2x, &sc);
        stats->g_evals++;
        stats->root_iters++;
        if (!isfinite(g) || !isfinite(dg))
            return ss_error_set(err, SS_ENUMERIC, "event function not finite "
                                "at t = %.17g", t0 + x);
        at[0] = g;
        at[1] = dg;
        at[2] = m2x;
        at[3] = sc;
        double G = sigma * g, G1 = sigma * dg;
        double tau = ROUNDING * DBL_EPSILON * sc;
        double tol = fmax(rtol * (fabs(t0) + fabs(x)), 2 * DBL_EPSILON * x);
        if (G > 0)
            a = x;
        else {
            b = x;
            below = 1;
        }
        double dx = G1 < 0 ? -G / G1 : NAN, xn = x + dx;
        int newton = xn >= a && xn <= b; /* false for NaN */
        if (fabs(G) <= tau) {
            /* x is a root within rounding; the step from it only refines */
            *root = newton ? xn : x;
            return 1;
        }
        double mux = fmax(mu, -G1 - m2 * fmax(x - a, b - x));
        double e = fabs(G) / mux;
        if (newton && m2 * e * e <= -G1 * tol) {
            *root = xn;
            return 1;
        }
        if (b - a <= tol) {
            if (!below)
                return 0;
            *root = b;
            return 1;
        }
        x = newton ? xn : 0.5 * (a + b);
    }
    return ss_error_set(err, SS_EMAXITER, "root polishing did not converge "
                        "in %d iterations near t = %.17g", MAX_POLISH_ITERS,
                        t0 + x);
}

int ss__locate_first_root(event_eval_fn f, const void *ctx, int sigma,
                          double s_max, double t0, double rtol,
                          locate_result *res, ss_piecewise_stats *stats,
                          ss_error *err)
{
    double s = 0;
    res->found = res->grazing = 0;
    res->s = s_max;
    for (int it = 0; it < MAX_SAFE_STEPS; it++) {
        double g, dg, m2, scale;
        f(ctx, s, &g, &dg, &m2, &scale);
        stats->g_evals++;
        if (!isfinite(g) || !isfinite(dg) || !isfinite(m2))
            return ss_error_set(err, SS_ENUMERIC, "event function not finite "
                                "at t = %.17g", t0 + s);
        double G0 = sigma * g, G1 = sigma * dg;
        double tau = ROUNDING * DBL_EPSILON * scale;
        double slope_tol = sqrt(2 * m2 * tau);
        if (G0 <= tau && (s > 0 || G1 <= 0)) {
            /* At a root within rounding (or already past it at the start). */
            if (G0 < -tau && s > 0)
                return ss_error_set(err, SS_ESTATE, "event function changed "
                                    "sign unseen before t = %.17g", t0 + s);
            res->found = 1;
            res->grazing = G1 > -slope_tol;
            res->s = res->grazing && s > 0
                         ? refine_tangency(f, ctx, sigma, s, m2, tau, t0,
                                           rtol, stats)
                         : s;
            return SS_OK;
        }
        if (G0 < 0)
            G0 = 0; /* rounding at the start of a phase */
        double hL = lower_root(G0, G1, m2);
        if (s + hL > s_max || !isfinite(hL)) {
            res->s = s; /* the last point reached: root-free up to s_max */
            return SS_HORIZON;
        }
        double disc = G1 * G1 - 2 * m2 * G0;
        if (G1 < 0 && disc > 0) {
            double hU = 2 * G0 / (-G1 + sqrt(disc));
            if (!(hU >= hL))
                hU = hL;
            /* the tangent root, in [hL, hU] but for rounding */
            double ht = fmin(fmax(G0 / -G1, hL), hU), r = s + ht;
            double at[4] = {0, 0, 0, 0};
            int st = polish_newton(f, ctx, sigma, s + hL, s + hU, s + ht, m2,
                                   sqrt(disc), t0, rtol, &r, at, stats,
                                   err);
            if (st < 0)
                return st;
            if (st == 1) {
                if (r > s_max)
                    return SS_HORIZON;
                res->found = 1;
                res->s = r;
                /* at a point within rounding (or |dx| <= tol) of r */
                res->grazing = fabs(at[1]) < sqrt(2 * at[2] * ROUNDING
                                                  * DBL_EPSILON * at[3]);
                return SS_OK;
            }
            /* Rounding defeated the bound: keep stepping safely. */
        }
        if (hL <= 4 * DBL_EPSILON * fmax(s, DBL_MIN)) {
            /* Steps no longer move s: the root is within rounding here. */
            res->found = 1;
            res->grazing = 1;
            res->s = refine_tangency(f, ctx, sigma, s, m2, tau, t0, rtol,
                                     stats);
            return SS_OK;
        }
        s += hL;
        stats->safe_steps++;
    }
    return ss_error_set(err, SS_EMAXITER, "event search exhausted %d safe "
                        "steps near t = %.17g", MAX_SAFE_STEPS, t0 + s);
}
