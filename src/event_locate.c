/* event_locate.c: first root of an event function, never missed.
 *
 * The caller supplies g(s), g'(s), g''(s) and m2 >= sup_{s' >= s} |g''(s')|
 * (the phases get m2 from an energy norm that the homogeneous flow does not
 * increase, or mode by mode).  With G = sigma g >= 0 just after the start,
 * Taylor's theorem gives for h >= 0
 *     L(h) = G0 + G1 h - m2 h^2 / 2  <=  G(s + h)  <=  G0 + G1 h + m2 h^2 / 2 = U(h).
 * The first root h_L of L is a step that cannot pass a root.  When U has a
 * root h_U (G1 < 0, G1^2 > 2 m2 G0), G(s + h_U) <= 0 and G' <= G1 + m2 h
 * < 0 on [0, h_U]: [s + h_L, s + h_U] holds exactly one, simple, root.
 * G is monotone there.  The polish steps to the root of the local Taylor
 * polynomial: the quadratic G + G' d + G'' d^2 / 2 (Chebyshev's form of
 * Halley's method, cubically convergent; Newton where it has no real
 * root), corrected by one Newton step on the cubic where the caller knows
 * G''' (the phases do, mode by mode), from the root of the same model at s
 * clamped to [h_L, h_U].  A step is the last once Taylor's remainder, to
 * fourth order where m4 >= |G''''| is known, proves it within the
 * tolerance (polish_root): in a slip-stick run the first step from the
 * bracket is then the last, at any tolerance down to 1e-12.  Every iterate
 * that would leave the bracket, shrunk by the sign of each value, is
 * replaced by bisection, so the polish cannot fail to converge and never
 * leaves the proven bracket.  Near a tangency the safe steps close
 * in on the minimum geometrically; once G0 is within rounding of zero with
 * a slope that cannot be told from zero, the root is a grazing (double)
 * root.  No sampling step is ever guessed.
 *
 * Near a tangency that is still a crossing (slope beyond the rounding
 * test sqrt(2 m2 tau)) the double root is only good to tau / |G'|, the
 * rounding of G over the slope, which no double evaluation betters
 * (issue 23.6: 5e-10 of the time at overshoots of 1e-13 of the scale).
 * Where that exceeds graze_rtol (1e-12) of the time, the last step is
 * taken on the phase's event function in quad precision (refine_root,
 * phase_quad.c); a crossing that cannot be placed so is flagged grazing,
 * so no root leaves unflagged without its time to graze_rtol.  A root the
 * double evaluation cannot tell from a tangency is one only where the quad
 * evaluation finds it within the rounding tau of tangent
 * (resolve_grazing): the flag means what it says.
 *
 * The locator is an object (locator: its options, the tolerances and
 * iteration limits, and its own counters of evaluations, safe steps,
 * polishes, refinements and grazing decisions), which the phase solver
 * keeps and reads into its public statistics.
 */
#include <float.h>
#include <math.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include "gsl_calls.h"
#include "piecewise_impl.h"

#define THIRD (1.0 / 3) /* (products, not divisions, in the hot loop) */
#define SIXTH (1.0 / 6)

void ss__locator_init(locator *L, double rtol)
{
    L->opts.rtol = rtol;
    L->opts.graze_rtol = 1e-12;
    /* safe steps per search: a slip of two nearly undamped modes (sigma ~
     * -1e-9 /s) is stepped through oscillation by oscillation until its
     * end or the horizon, 1.3e5 steps for 3.7e5 s (a random stress case);
     * 1e7 of them take about a second before the named failure */
    L->opts.max_safe_steps = 10000000;
    L->opts.max_polish_iters = 200; /* Halley or, failing it, bisection */
    L->opts.max_brent_iters = 200;
    L->opts.max_refine_iters = 3; /* Newton steps on the local cubic */
    L->n = (locate_counters){0};
}

typedef struct brent_ctx {
    event_eval_fn f;
    const void *ctx;
    locator *L;
} brent_ctx;

/* First root of L(h) = G0 + G1 h - m2 h^2/2, G0 >= 0, without cancellation. */
static double lower_root(double G0, double G1, double m2)
{
    if (m2 <= 0)
        return G1 < 0 ? G0 / -G1 : INFINITY;
    double r = sqrt(G1 * G1 + 2 * m2 * G0);
    return G1 >= 0 ? (G1 + r) / m2 : 2 * G0 / (r - G1);
}

/* The step d to the root nearest 0 of G + G1 d + G2 d^2 / 2 for G1 < 0,
 * without cancellation; the Newton step where the quadratic has no real
 * root near.  *c is the curvature the step assumed (G2 or 0). */
static double model_step(double G, double G1, double G2, double *c,
                         double *slope)
{
    double disc = G1 * G1 - 2 * G * G2;
    if (disc >= 0) {
        double r = sqrt(disc);
        *c = G2;
        *slope = -r; /* the quadratic's slope at its root */
        return 2 * G / (r - G1);
    }
    *c = 0;
    *slope = G1;
    return G / -G1;
}

/* The local model P(d) = G + G1 d + c2 d^2 / 2 + c3 d^3 / 6 of G at a
 * point, its step d and residual res = P(d). */
typedef struct local_model {
    double c2, c3, res;
} local_model;

/* The step to the root nearest 0 of the Taylor polynomial of G to third
 * order where G3 = G''' is known: one Newton step on the cubic P from the
 * quadratic's root d2, where P(d2) = G3 d2^3 / 6 (kept only while P' < 0
 * there), else the quadratic's root.  Any d is safe for the caller: its
 * bound charges the residual P(d). */
static double model_step3(double G, double G1, double G2, double G3,
                          local_model *m)
{
    double q1, d = model_step(G, G1, G2, &m->c2, &q1);
    m->c3 = 0;
    /* P' = Q' + G3 d^2 / 2 at the quadratic's root, where Q' = q1.  The
     * correction moves d by G3 d^3 / (6 |P'|): none where that is below
     * d's own rounding (the polish's last step, beside the root), which
     * spares the division on the chain from one evaluation to the next */
    double P1 = q1 + G3 * 0.5 * d * d;
    if (m->c2 == G2 && G3 != 0 && isfinite(G3) && P1 < 0
        && fabs(G3) * d * d > 1e-16 * -q1) {
        d -= G3 * SIXTH * d * d * d / P1;
        m->c3 = G3;
    }
    m->res = G + d * (G1 + d * (m->c2 * 0.5 + d * m->c3 * SIXTH));
    return d;
}

/* |G(x + d)| from the model at x by Taylor's theorem, the best of second,
 * third and fourth order (m_k >= sup |G^(k)| from x on; infinite when
 * unknown, G3 = NaN likewise). */
static double model_off(const local_model *m, double d, double G2,
                        double G3, double m2, double m3, double m4)
{
    double a = fabs(d), a2 = a * a * 0.5, a3 = a * a2 * THIRD;
    double off = (m2 + fabs(m->c2)) * a2 + fabs(m->c3) * a3;
    double o3 = fabs(G2 - m->c2) * a2 + (m3 + fabs(m->c3)) * a3;
    double o4 = fabs(G2 - m->c2) * a2 + fabs(G3 - m->c3) * a3
                + m4 * a3 * a / 4;
    if (o3 < off) /* (comparisons with NaN or infinity keep off) */
        off = o3;
    if (o4 < off)
        off = o4;
    return fabs(m->res) + off;
}

static double brent_dg(double s, void *vp)
{
    brent_ctx *b = vp;
    event_value v;
    b->f(b->ctx, s, &v);
    b->L->n.evals++;
    return v.dg;
}

/* Brent's method (GSL) on the simple root of g' in [lo, hi]. */
static int polish_dg(locator *L, event_eval_fn f, const void *ctx, double lo,
                     double hi, double t0, double rtol, double *root)
{
    brent_ctx bc = {f, ctx, L};
    gsl_function F = {brent_dg, &bc};
    gsl_root_fsolver *solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!solver)
        return SS_ENOMEM;
    ss_gsl_fn G;
    ss__gsl_fn_init(&G, &F);
    int st = ss__root_set(solver, &G, lo, hi);
    if (st != GSL_SUCCESS) {
        gsl_root_fsolver_free(solver);
        return SS_EGSL;
    }
    int it = 0;
    st = GSL_CONTINUE;
    while (st == GSL_CONTINUE && it++ < L->opts.max_brent_iters) {
        L->n.brent_iters++;
        if ((st = ss__root_iterate(solver, &G)) != GSL_SUCCESS)
            break;
        lo = gsl_root_fsolver_x_lower(solver);
        hi = gsl_root_fsolver_x_upper(solver);
        double tol = fmax(rtol * (fabs(t0) + fabs(lo)), 2 * DBL_EPSILON * lo);
        st = (hi - lo <= tol) ? GSL_SUCCESS : GSL_CONTINUE;
    }
    *root = gsl_root_fsolver_root(solver);
    gsl_root_fsolver_free(solver);
    return st == GSL_SUCCESS ? SS_OK : SS_EMAXITER;
}

/* A grazing root found at s is only known to within sqrt(tau / m2); the
 * tangency itself is the simple root of g' nearby, located to rounding. */
static double refine_tangency(locator *L, event_eval_fn f, const void *ctx,
                              int sigma, double s, double m2, double tau,
                              double t0)
{
    double rtol = L->opts.rtol;
    if (!(m2 > 0))
        return s;
    double d = 4 * sqrt(2 * tau / m2) + 4 * DBL_EPSILON * s;
    double lo = fmax(0, s - d), hi = s + d, r = s;
    event_value vlo, vhi;
    f(ctx, lo, &vlo);
    f(ctx, hi, &vhi);
    L->n.evals += 2;
    if (!(sigma * vlo.dg < 0 && sigma * vhi.dg > 0))
        return s;
    if (polish_dg(L, f, ctx, lo, hi, t0, rtol, &r) != SS_OK)
        return s;
    return r;
}

/* The polish in the proven bracket [a, b] (G(a) >= 0 >= G(b)), from x.
 * m2, m3 and m4 bound |G''|, |G'''| and |G''''| (from the bracket's start
 * s on), and mu > 0 bounds |G'| from below, on the whole bracket
 * (|G'(s + h)| >= -G1 - m2 h >= sqrt(disc) up to h_U; mu' >= mu on the
 * current, smaller bracket).  The step d from x to the root of the local
 * model P (model_step3: Taylor to third order where G''' is known) leaves
 * |G(x + d)| <= |P(d)| + the Taylor remainder (model_off), so the root r
 * obeys |x + d - r| <= |G(x + d)| / mu'.  Once that bound is below the
 * tolerance, x + d is the root and is not evaluated; the fourth-order
 * remainder, m4 d^4 / 24, lets the first step that lands near the root be
 * the last.  Returns 1 with the root in *root and the last evaluation in
 * *at, 0 if rounding defeated the bound (G > 0 up to b), or a negative
 * status. */
static int polish_root(locator *L, event_eval_fn f, const void *ctx,
                       int sigma, double a, double b, double x,
                       const double mk[3], double mu, double t0,
                       double *root, event_value *at, double *at_s,
                       ss_error *err)
{
    double m2 = mk[0], rtol = L->opts.rtol;
    int below = 0; /* some value G <= 0 was seen: b is confirmed */
    L->n.polishes++;
    for (int it = 0; it < L->opts.max_polish_iters; it++) {
        f(ctx, x, at);
        *at_s = x;
        L->n.evals++;
        L->n.polish_iters++;
        if (!isfinite(at->g) || !isfinite(at->dg) || !isfinite(at->d2g))
            return ss_error_set(err, SS_ENUMERIC, "event function not finite "
                                "at t = %.17g", t0 + x);
        double G = sigma * at->g, G1 = sigma * at->dg, G2 = sigma * at->d2g;
        double G3 = sigma * at->d3g;
        double tau = SS_ROUNDING * DBL_EPSILON * at->scale;
        double tol = rtol * (fabs(t0) + fabs(x)), tol2 = 2 * DBL_EPSILON * x;
        if (tol2 > tol)
            tol = tol2;
        if (G > 0)
            a = x;
        else {
            b = x;
            below = 1;
        }
        local_model lm;
        double d = G1 < 0 ? model_step3(G, G1, G2, G3, &lm) : NAN;
        double xn = x + d;
        int inside = xn >= a && xn <= b; /* false for NaN */
        if (fabs(G) <= tau) {
            /* x is a root within rounding; the step from it only refines */
            *root = inside ? xn : x;
            return 1;
        }
        double mux = -G1 - m2 * (x - a > b - x ? x - a : b - x);
        if (!(mux > mu))
            mux = mu;
        if (inside && model_off(&lm, d, G2, G3, m2, mk[1], mk[2])
                          <= mux * tol) {
            *root = xn;
            return 1;
        }
        if (b - a <= tol) {
            if (!below)
                return 0;
            *root = b;
            return 1;
        }
        x = inside ? xn : 0.5 * (a + b);
    }
    return ss_error_set(err, SS_EMAXITER, "root polishing did not converge "
                        "in %d iterations near t = %.17g",
                        L->opts.max_polish_iters, t0 + x);
}

/* One quad evaluation at x for refine_root and resolve_grazing: g[0..4] =
 * sigma (G, G', G'', G''', G''''), its rounding bound in *tau_hi; 0 where
 * a value or the bound is not finite. */
static int quad_eval(locator *L, const event_fns *ev, const void *ctx,
                     int sigma, double x, double g[5], double *tau_hi)
{
    double dg[4];
    L->n.refines++;
    g[0] = sigma * ev->hi(ctx, x, dg, tau_hi);
    L->n.hi_evals++;
    for (int i = 0; i < 4; i++)
        g[i + 1] = sigma * dg[i];
    for (int i = 0; i < 5; i++)
        if (!isfinite(g[i]))
            return 0;
    return *tau_hi >= 0;
}

/* Newton on the local cubic P(d) = G + G' d + G'' d^2 / 2 + G''' d^3 / 6
 * from *d: 0 where its slope P' is not a crossing's (P' < 0), else 1 with
 * the root in *d and its error bound in time in *bound: the quad
 * rounding, the residual and Taylor's remainder over the slope (m4 >=
 * |G''''|, or twice |g[4]| where no bound is known). */
static int cubic_root(const locator *L, const double g[5], double tau_hi,
                      double m4, double *d, double *bound)
{
    double G = g[0], G1 = g[1], G2 = g[2], G3 = g[3], x = *d, P, P1;
    for (int it = 0; it < L->opts.max_refine_iters; it++) {
        P = G + x * (G1 + x * (G2 * 0.5 + x * G3 * SIXTH));
        P1 = G1 + x * (G2 + x * G3 * 0.5);
        if (!(P1 < 0))
            return 0;
        x -= P / P1;
    }
    P = G + x * (G1 + x * (G2 * 0.5 + x * G3 * SIXTH));
    P1 = G1 + x * (G2 + x * G3 * 0.5);
    double m = isfinite(m4) ? m4 : 2 * fabs(g[4]);
    *d = x;
    *bound = (tau_hi + fabs(P) + m * x * x * x * x / 24) / -P1;
    return P1 < 0;
}

/* The last step to a near-tangent root on the event function in quad
 * precision (phase_quad.c), where the double one cannot place it to the
 * grazing tolerance: the crossing's slope G1 is so small that the rounding
 * tau of G over it, tau / |G1|, exceeds graze_rtol of the time.  One quad
 * evaluation at the double root r (within tau / |G1| of the true one)
 * gives G and its first four derivatives, each to its own rounding; the
 * step d is the root of the cubic Taylor polynomial P there (model_step's
 * quadratic root, then Newton on P), and the time r + d is good to
 * (tau_hi + |P(d)| + m4 d^4 / 24) / |P'(d)|: the quad rounding, the
 * residual and Taylor's remainder (m4 >= |G''''| from the double
 * evaluation, or twice |G''''| at r where no bound is known: d is within
 * a few tau / |G1| of r, where G'''' does not change) over the slope.
 * Returns 1 with r + d in res->s (res->at, res->s_at: the double
 * evaluation as it was, near it), 0 where that bound is above half the
 * tolerance (no quad evaluation, a slope that is not a crossing's, a step
 * out of the window the double bound allows): not transversal beyond
 * rounding, a grazing. */
static int refine_root(locator *L, const event_fns *ev, const void *ctx,
                       int sigma, double t0, double tau, double m4,
                       locate_result *res)
{
    if (!ev->hi)
        return 0;
    double r = res->s, g[5], tau_hi;
    if (!quad_eval(L, ev, ctx, sigma, r, g, &tau_hi) || !(g[1] < 0))
        return 0;
    double c, q1, d = model_step(g[0], g[1], g[2], &c, &q1), bound;
    if (!cubic_root(L, g, tau_hi, m4, &d, &bound))
        return 0;
    double window = 2 * tau / -g[1] + 4 * DBL_EPSILON * (fabs(t0) + r);
    double x = r + d, tol = L->opts.graze_rtol * (fabs(t0) + x);
    if (!(fabs(d) <= window) || !(bound <= 0.5 * tol))
        return 0;
    res->s = x;
    return 1;
}

/* A root the double evaluation cannot tell from a tangency (its slope
 * within rounding, sqrt(2 m2 tau)) at x = res->s: one quad evaluation
 * there tells.  The local quadratic model's minimum, G - G1^2 / (2 G2),
 * is the depth beyond the surface; where it is more than the rounding tau
 * below 0, the crossing is transversal by more than rounding and its root
 * before the minimum is solved on the local cubic (as refine_root, from
 * the quadratic's root), to graze_rtol; otherwise (within tau of tangent,
 * or not reaching the surface) the grazing stands.  1 with the root in
 * res->s, else 0. */
static int resolve_grazing(locator *L, const event_fns *ev, const void *ctx,
                           int sigma, double t0, double tau, double m4,
                           locate_result *res)
{
    if (!ev->hi)
        return 0;
    double x = res->s, g[5], tau_hi;
    if (!quad_eval(L, ev, ctx, sigma, x, g, &tau_hi) || !(g[2] > 0))
        return 0;
    double dm = -g[1] / g[2], Gm = g[0] + g[1] * dm * 0.5;
    if (!(Gm < -tau))
        return 0;
    double w = sqrt(2 * -Gm / g[2]), d = dm - w, bound;
    if (!cubic_root(L, g, tau_hi, m4, &d, &bound))
        return 0;
    double xr = x + d, tol = L->opts.graze_rtol * (fabs(t0) + xr);
    /* (the root within twice the model's half-width of the minimum) */
    if (!(fabs(d - dm) <= 2 * w) || !(bound <= 0.5 * tol) || !(xr >= 0))
        return 0;
    res->s = xr;
    return 1;
}

/* A root found (res->found, res->s): the crossing's time to graze_rtol, or
 * the grazing flag.  A crossing whose double rounding over its slope is
 * within the tolerance (every transversal one) is left as it is; one the
 * double evaluation took for a tangency is one only if the quad one finds
 * it within rounding of tangent. */
static int finish_root(locator *L, const event_fns *ev, const void *ctx,
                       int sigma, double t0, const event_value *v,
                       double s_max, locate_result *res)
{
    if (!(res->s > 0)) {
        L->n.grazing += res->grazing;
        return SS_OK; /* at the phase start: the time is the start's */
    }
    double tau = SS_ROUNDING * DBL_EPSILON * v->scale, G1 = sigma * v->dg;
    int moved;
    if (res->grazing) {
        moved = resolve_grazing(L, ev, ctx, sigma, t0, tau, v->m4, res);
        res->grazing = !moved;
    } else if (tau <= 0.5 * L->opts.graze_rtol * (fabs(t0) + res->s) * -G1)
        return SS_OK;
    else {
        moved = refine_root(L, ev, ctx, sigma, t0, tau, v->m4, res);
        res->grazing = !moved;
    }
    L->n.grazing += res->grazing;
    if (moved && res->s > s_max) {
        /* the refined root is past the horizon: none up to it */
        res->found = res->grazing = 0;
        res->s = s_max;
        return SS_HORIZON;
    }
    return SS_OK;
}

int ss__locate(locator *L, const event_fns *ev, const void *ctx, int sigma,
               double s_start, const event_value *v0, double s_max,
               double t0, locate_result *res, ss_error *err)
{
    event_eval_fn f = ev->f;
    double s = s_start, rtol = L->opts.rtol;
    res->found = res->grazing = 0;
    res->s = s_max;
    res->s_at = NAN;
    for (int it = 0; it < L->opts.max_safe_steps; it++) {
        /* (read in place, never copied: a copy's paired loads of the
         * evaluation's scalar stores stall their forwarding) */
        event_value ve;
        const event_value *pv = &ve;
        if (it == 0 && v0)
            pv = v0; /* the caller's, at s_start */
        else {
            f(ctx, s, &ve);
            L->n.evals++;
        }
        if (!isfinite(pv->g) || !isfinite(pv->dg) || !isfinite(pv->m2))
            return ss_error_set(err, SS_ENUMERIC, "event function not finite "
                                "at t = %.17g", t0 + s);
        double G0 = sigma * pv->g, G1 = sigma * pv->dg, m2 = pv->m2;
        double tau = SS_ROUNDING * DBL_EPSILON * pv->scale;
        if (s == 0 && G0 < -tau) {
            /* The phase starts past its event, whatever the slope: a
             * state given from outside (a stick at |u| > W S_f, which
             * cannot hold: a point off the return map's section that
             * Newton or a difference quotient tried).  The event is at
             * once, as the reference has it. */
            res->found = 1;
            res->s = 0;
            return SS_OK;
        }
        /* Within rounding of 0 the root is still G0 / -G1 ahead, beyond
         * the tolerance where the slope is small (a near-tangent crossing:
         * a release 1e-7 early, u 1.6e-10 N m short of W S_f): taken here
         * only if it is a tangency (the slope within rounding of 0, no
         * crossing to find) or that close; else the polish below places
         * it, from the bracket that G1^2 >= slope_tol^2 >= 2 m2 G0 gives. */
        double slope_tol;
        if (G0 <= tau && (s > 0 || G1 <= 0)
            && (G0 <= 0 || G1 > -(slope_tol = sqrt(2 * m2 * tau))
                || G0 <= -G1 * fmax(rtol * (fabs(t0) + s),
                                    2 * DBL_EPSILON * s))) {
            /* At a root within rounding (or already past it at the start). */
            slope_tol = sqrt(2 * m2 * tau);
            if (G0 < -tau && s > 0)
                return ss_error_set(err, SS_ESTATE, "event function changed "
                                    "sign unseen before t = %.17g", t0 + s);
            res->found = 1;
            res->grazing = G1 > -slope_tol;
            res->s = res->grazing && s > 0
                         ? refine_tangency(L, f, ctx, sigma, s, m2, tau, t0)
                         : s;
            return finish_root(L, ev, ctx, sigma, t0, pv, s_max, res);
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
            /* the model's root from s, clamped to [hL, hU] */
            local_model lm;
            double ht = model_step3(G0, G1, sigma * pv->d2g, sigma * pv->d3g,
                                    &lm), r;
            ht = ht < hL ? hL : ht > hU ? hU : ht;
            r = s + ht;
            const double mk[3] = {m2, pv->m3, pv->m4};
            double at_s = s;
            /* (the polish evaluates into res->at: no copy of it after) */
            event_value *at = &res->at;
            int st = polish_root(L, f, ctx, sigma, s + hL, s + hU, s + ht,
                                 mk, sqrt(disc), t0, &r, at, &at_s, err);
            if (st < 0)
                return st;
            if (st == 1) {
                if (r > s_max)
                    return SS_HORIZON;
                res->found = 1;
                res->s = r;
                res->s_at = at_s;
                /* (the last evaluation: within the tolerance of r) */
                res->grazing = at->dg * at->dg < 2 * at->m2 * SS_ROUNDING
                                                     * DBL_EPSILON * at->scale;
                return finish_root(L, ev, ctx, sigma, t0, at, s_max, res);
            }
            /* Rounding defeated the bound: keep stepping safely. */
        }
        if (hL <= 4 * DBL_EPSILON * (s > DBL_MIN ? s : DBL_MIN)) {
            /* Steps no longer move s: the root is within rounding here. */
            res->found = 1;
            res->grazing = 1;
            res->s = refine_tangency(L, f, ctx, sigma, s, m2, tau, t0);
            return finish_root(L, ev, ctx, sigma, t0, pv, s_max, res);
        }
        s += hL;
        L->n.safe_steps++;
    }
    return ss_error_set(err, SS_EMAXITER, "event search exhausted %d safe "
                        "steps near t = %.17g", L->opts.max_safe_steps,
                        t0 + s);
}

/* The old entry points, with a default locator whose counters go into
 * stats (tests). */
int ss__locate_first_root_at(event_eval_fn f, const void *ctx, int sigma,
                             double s_start, const event_value *v0,
                             double s_max, double t0, double rtol,
                             locate_result *res, ss_piecewise_stats *stats,
                             ss_error *err)
{
    locator L;
    ss__locator_init(&L, rtol);
    const event_fns ev = {f, NULL};
    int st = ss__locate(&L, &ev, ctx, sigma, s_start, v0, s_max, t0, res,
                        err);
    ss__locator_add_stats(&L, stats);
    return st;
}

int ss__locate_first_root(event_eval_fn f, const void *ctx, int sigma,
                          double s_max, double t0, double rtol,
                          locate_result *res, ss_piecewise_stats *stats,
                          ss_error *err)
{
    return ss__locate_first_root_at(f, ctx, sigma, 0, NULL, s_max, t0, rtol,
                                    res, stats, err);
}

int ss__locate_first_root_from(event_eval_fn f, const void *ctx, int sigma,
                               double s_start, double s_max, double t0,
                               double rtol, locate_result *res,
                               ss_piecewise_stats *stats, ss_error *err)
{
    return ss__locate_first_root_at(f, ctx, sigma, s_start, NULL, s_max, t0,
                                    rtol, res, stats, err);
}

void ss__locator_add_stats(const locator *L, ss_piecewise_stats *stats)
{
    stats->g_evals += L->n.evals + L->n.hi_evals;
    stats->root_iters += L->n.polish_iters + L->n.brent_iters;
    stats->safe_steps += L->n.safe_steps;
}
