/* orbit.c: limit cycles as fixed points of the return map (Newton with the
 * analytic Jacobian), Floquet multipliers by LAPACK. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <lapacke.h>
#include "piecewise_impl.h"
#include "stickslip/orbit.h"
#include "stickslip/cycle_model.h"

#define NEWTON_MAX 60

static void matmul3(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            T[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j]
                           + A[3 * i + 2] * B[6 + j];
    memcpy(C, T, sizeof T);
}

int ss_return_map_m(ss_piecewise *pw, const double x[3], int m,
                    double max_period, ss_orbit *o, double Px[3],
                    double DP[9], ss_error *err)
{
    double xc[3], D[9], Di[9];
    memcpy(xc, x, sizeof xc);
    for (int i = 0; i < 9; i++)
        D[i] = (i % 4 == 0);
    o->m = m;
    o->period = o->stick_duration = 0;
    o->nphases = 0;
    o->max_theta_dot = 0;
    for (int leg = 0; leg < m; leg++) {
        int st = ss_return_map(pw, xc, max_period, &o->last, DP ? Di : NULL,
                               err);
        if (st != SS_OK)
            return st;
        if (DP)
            matmul3(Di, D, D);
        o->period += o->last.period;
        o->stick_duration += o->last.tau;
        o->max_theta_dot = ss__fmax(o->max_theta_dot, o->last.max_theta_dot);
        for (int i = 0; i < o->last.nphases && o->nphases < SS_SEQ_MAX; i++)
            o->seq[o->nphases++] = o->last.seq[i];
        memcpy(xc, o->last.x, sizeof xc);
    }
    memcpy(Px, xc, sizeof xc);
    if (DP)
        memcpy(DP, D, sizeof D);
    return SS_OK;
}

int ss_orbit_multipliers(const double DP[9], ss_orbit *o, ss_error *err)
{
    ss_cycle c;
    int st = ss_cycle_multipliers(DP, 3, 1, &c, err);
    if (st != SS_OK)
        return st;
    memcpy(o->mult_re, c.mult_re, sizeof o->mult_re);
    memcpy(o->mult_im, c.mult_im, sizeof o->mult_im);
    memcpy(o->trivial, c.trivial, sizeof o->trivial);
    o->stable = c.stable;
    return SS_OK;
}

/* For kappa_i = 0 the map commutes with the drift of the whole string,
 * x -> x + a (1, 0, 1), so DP (1, 0, 1) = (1, 0, 1): the cycles are a
 * line of them and DP - I is singular.  The step is the bordered system's,
 * [[DP - I, e], [e^T, 0]] (d, mu) = (-r, 0), e = (1, 0, 1): d has no
 * component along the line, where a step of DP - I alone has one of
 * order 1 / eps that carries x off along it. */
static int newton_step_drift(const double DP[9], const double r[3],
                             double d[3])
{
    double a[16] = {0}, b[4] = {-r[0], -r[1], -r[2], 0};
    lapack_int ipiv[4];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            a[4 * i + j] = DP[3 * i + j] - (i == j);
    a[3] = a[11] = a[12] = a[14] = 1;
    if (LAPACKE_dgesv(LAPACK_ROW_MAJOR, 4, 1, a, 4, ipiv, b, 1) != 0)
        return SS_EDOMAIN;
    memcpy(d, b, 3 * sizeof *d);
    return SS_OK;
}

/* The drift's multiplier (kappa_i = 0): the one nearest 1, flagged
 * trivial (2) and left out of the stability. */
void ss_orbit_mark_drift(ss_orbit *o)
{
    int dr = -1;
    double best = INFINITY;
    for (int i = 0; i < 3; i++)
        if (!o->trivial[i]
            && hypot(o->mult_re[i] - 1, o->mult_im[i]) < best) {
            best = hypot(o->mult_re[i] - 1, o->mult_im[i]);
            dr = i;
        }
    if (dr < 0)
        return;
    o->trivial[dr] = 2;
    o->stable = 1;
    for (int i = 0; i < 3; i++)
        if (!o->trivial[i] && hypot(o->mult_re[i], o->mult_im[i]) >= 1)
            o->stable = 0;
}

/* Solve (DP - I) d = -r by LU (LAPACK). */
static int newton_step(const double DP[9], const double r[3], double d[3])
{
    double a[9];
    lapack_int ipiv[3];
    for (int i = 0; i < 9; i++)
        a[i] = DP[i] - (i % 4 == 0);
    for (int i = 0; i < 3; i++)
        d[i] = -r[i];
    return LAPACKE_dgesv(LAPACK_ROW_MAJOR, 3, 1, a, 3, ipiv, d, 1) == 0
               ? SS_OK
               : SS_EDOMAIN;
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* The residual P(x) - x, less its part along the drift (1, 0, 1) where
 * kappa_i = 0: with no integral action the string's mean speed is not
 * Omega_0 (the top drive lags by the mean torque / kappa_p), so the cycle
 * returns shifted along the line, P(x) = x + a (1, 0, 1), a relative
 * fixed point. */
static double residual_norm(const double r[3], int drift)
{
    if (!drift)
        return norm3(r);
    double a = 0.5 * (r[0] + r[2]), q[3] = {r[0] - a, r[1], r[2] - a};
    return norm3(q);
}

int ss_orbit_newton(ss_piecewise *pw, const double guess[3], int m,
                    double max_period, ss_orbit *o, ss_error *err)
{
    double x[3], Px[3], DP[9], r[3], d[3];
    if (m < 1)
        return ss_error_set(err, SS_EINVAL, "returns per cycle m = %d", m);
    memset(o, 0, sizeof *o);
    memcpy(x, guess, sizeof x);
    int drift = ss_piecewise_params(pw)->kappa_i == 0;
    for (int it = 0; it < NEWTON_MAX; it++) {
        int st = ss_return_map_m(pw, x, m, max_period, o, Px, DP, err);
        if (st != SS_OK)
            return st == SS_NEVER || st == SS_HORIZON
                       ? ss_error_set(err, st, "no stick onset follows the "
                                      "section state (%.17g, %.17g, %.17g): "
                                      "no slip-stick cycle there", x[0], x[1],
                                      x[2])
                       : st;
        for (int i = 0; i < 3; i++)
            r[i] = Px[i] - x[i];
        double scale = 1 + norm3(x);
        o->iterations = it;
        o->residual = residual_norm(r, drift);
        if (o->residual <= 1e-12 * scale) {
            memcpy(o->x, x, sizeof x);
            st = ss_orbit_multipliers(DP, o, err);
            if (st == SS_OK && drift)
                ss_orbit_mark_drift(o);
            return st;
        }
        if ((drift ? newton_step_drift(DP, r, d) : newton_step(DP, r, d))
            != SS_OK)
            return ss_error_set(err, SS_EDOMAIN, "singular Newton matrix "
                                "(a multiplier equals 1: fold?) at "
                                "(%.17g, %.17g, %.17g)", x[0], x[1], x[2]);
        /* damped step: halve until the map is defined and the residual
         * decreases (the map is piecewise smooth) */
        double lam = 1, rn = o->residual;
        for (int k = 0; k < 30; k++, lam *= 0.5) {
            double xt[3], Pt[3], rt[3];
            ss_orbit tmp;
            for (int i = 0; i < 3; i++)
                xt[i] = x[i] + lam * d[i];
            if (ss_return_map_m(pw, xt, m, max_period, &tmp, Pt, NULL, NULL)
                != SS_OK)
                continue;
            for (int i = 0; i < 3; i++)
                rt[i] = Pt[i] - xt[i];
            if (residual_norm(rt, drift) < rn || k == 29) {
                memcpy(x, xt, sizeof x);
                break;
            }
        }
    }
    return ss_error_set(err, SS_EMAXITER, "Newton did not converge in %d "
                        "iterations (residual %.3g)", NEWTON_MAX, o->residual);
}

int ss_orbit_from_attractor(ss_piecewise *pw, const double x0[4], int skip,
                            int m, double max_period, ss_orbit *o,
                            ss_error *err)
{
    return ss_orbit_from_attractor_watched(pw, x0, skip, m, max_period, NULL,
                                           o, err);
}

int ss_orbit_from_attractor_watched(ss_piecewise *pw, const double x0[4],
                                    int skip, int m, double max_period,
                                    const ss_orbit_watch *w, ss_orbit *o,
                                    ss_error *err)
{
    int st = ss_piecewise_reset(pw, 0, x0, err), seen = 0;
    if (st != SS_OK)
        return st;
    const ss_params *p = ss_piecewise_params(pw);
    double xs[3], horizon = max_period, onset = NAN, gap = NAN;
    for (unsigned long nev = 0;; nev++) {
        ss_event ev;
        /* a transient of many stick onsets (--skip 1e6: seconds) is
         * watched: SIGINT, a progress line */
        if (w && w->stop && *w->stop)
            return ss_error_set(err, SS_EINTERRUPT, "interrupted in the "
                                "transient at t = %.17g, after %d stick "
                                "onsets", ss_piecewise_phase_start(pw),
                                seen);
        if (w && w->on_progress && nev % 256 == 255
            && w->on_progress(ss_piecewise_phase_start(pw), horizon,
                              (unsigned long)seen, w->ctx))
            return ss_error_set(err, SS_EINTERRUPT, "stopped in the "
                                "transient at t = %.17g",
                                ss_piecewise_phase_start(pw));
        st = ss_piecewise_find_event(pw, horizon, &ev, err);
        if (st != SS_OK)
            return ss_error_set(err, st == SS_NEVER || st == SS_HORIZON
                                         ? SS_NEVER : st,
                                "the motion from the initial state reaches "
                                "no slip-stick cycle (%d stick onsets seen)",
                                seen);
        if (ev.to == SS_STICK && ev.from != SS_STICK) {
            gap = ev.t - onset; /* (NaN before the second onset) */
            onset = ev.t;
            if (++seen > skip) {
                ss_section_from_state(p, ev.t, ev.x, xs);
                break;
            }
        }
        horizon = ev.t + max_period;
        if ((st = ss_piecewise_apply(pw, &ev, err)) != SS_OK)
            return st;
    }
    /* Newton's returns need not search much longer than the attractor's
     * own between its last two stick onsets: a trial point whose slip
     * never ends (and cannot be proven to: on the matrix exponential, at
     * a step per oscillation of a stiff string's mode) would otherwise be
     * followed for max_period each (1e4 s, minutes) */
    if (gap > 0 && 100 * m * gap < max_period)
        max_period = 100 * m * gap;
    if ((st = ss_orbit_newton(pw, xs, m, max_period, o, err)) != SS_EMAXITER)
        return st;
    /* Say what the attractor does instead: the smallest q <= 8 after which
     * its returns repeat (a cycle of q returns, which --multiple q finds),
     * or none (chaotic, or a long transient). */
    char why[sizeof err->message];
    snprintf(why, sizeof why, "%s", err ? err->message : "");
    enum { RETURNS = 24, QMAX = 8 };
    double xr[RETURNS + 1][3];
    memcpy(xr[0], xs, sizeof xs);
    int n = 0;
    for (; n < RETURNS; n++) {
        ss_return r;
        if (ss_return_map(pw, xr[n], max_period, &r, NULL, NULL) != SS_OK)
            return SS_EMAXITER; /* (the map's own failure says why) */
        memcpy(xr[n + 1], r.x, sizeof r.x);
    }
    double dq[QMAX + 1];
    int best = 1;
    for (int q = 1; q <= QMAX && q <= n; q++) {
        double d = 0;
        for (int i = 0; i < 3; i++)
            d = ss__fmax(d, fabs(xr[n][i] - xr[n - q][i]) / (1 + fabs(xr[n][i])));
        dq[q] = d;
        if (d < dq[best])
            best = q;
        if (d < 1e-6) {
            if (q % m == 0 && q > m)
                return ss_error_set(err, SS_EMAXITER, "%s; the attractor "
                                    "repeats after %d stick onsets: a cycle "
                                    "of %d returns (--multiple %d)", why, q,
                                    q, q);
            if (q % m == 0)
                break; /* a cycle Newton should have found: no hint */
        }
    }
    /* not repeating to 1e-6, but far closer after q onsets than after
     * one: a cycle of q returns still being approached */
    if (best > m && best % m == 0 && dq[best] < 1e-2 * dq[1])
        return ss_error_set(err, SS_EMAXITER, "%s; the attractor comes back "
                            "near itself after %d stick onsets (%.2g "
                            "relative, %.2g after one): a cycle of %d "
                            "returns still approached (--multiple %d)", why,
                            best, dq[best], dq[1], best, best);
    return ss_error_set(err, SS_EMAXITER, "%s; the attractor repeats within "
                        "no %d stick onsets after the transient (chaotic, or "
                        "a longer transient: --skip)", why, QMAX);
}
