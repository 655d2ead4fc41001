/* returnmap.c: the Poincare map at stick onset and its Jacobian with
 * saltation corrections (see stickslip/returnmap.h). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include "gsl_calls.h"
#include "piecewise_impl.h"
#include "stickslip/returnmap.h"
#include "stickslip/cycle_model.h"

void ss_section_from_state(const ss_params *p, double t, const double x[4],
                           double xs[3])
{
    xs[0] = x[0] - p->Omega_0 * t;
    xs[1] = x[1];
    xs[2] = x[2] - p->Omega_0 * t;
}

const char *ss_sequence_text(const ss_return *r, char *buf, size_t n)
{
    return ss_phases_text(r->seq, r->nphases, buf, n);
}

static void matmul4(const double A[16], const double B[16], double C[16])
{
    double T[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double acc = 0;
            for (int k = 0; k < 4; k++)
                acc += A[4 * i + k] * B[4 * k + j];
            T[4 * i + j] = acc;
        }
    memcpy(C, T, sizeof T);
}

/* I + (fp - fm) g^T / (g . fm): saltation at an event with gradient g
 * (fp = fm gives the identity; fp = 0 the projection onto the section). */
static int saltation(const double fm[4], const double fp[4], const double g[4],
                     double S[16])
{
    double gf = 0;
    for (int i = 0; i < 4; i++)
        gf += g[i] * fm[i];
    if (!(fabs(gf) > 0))
        return SS_EDOMAIN;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            S[4 * i + j] = (i == j) + (fp[i] - fm[i]) * g[j] / gf;
    return SS_OK;
}

/* The function of the current phase whose interior minima the map samples:
 * |theta_dot| in slip. */
typedef struct phase_fn_ctx {
    const ss_piecewise *pw;
    double W0;
} phase_fn_ctx;

static double abs_theta_dot(double s, void *vp)
{
    const phase_fn_ctx *c = vp;
    double y[4];
    ss__phase_deviation(c->pw, s, y);
    return fabs(c->W0 + y[3]);
}

/* The minimum of f in [s - h, s + h] around a sample s below its
 * neighbours, by GSL's Brent minimiser: a dip that comes close to grazing
 * is far narrower than the samples' spacing, so the sample alone
 * overstates its depth, and the continuation reads the depth to name an
 * interior grazing. */
static double dip_minimum(double (*f)(double, void *), phase_fn_ctx *c,
                          double s, double h, double fs)
{
    gsl_function F = {f, c};
    gsl_min_fminimizer *m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    if (!m)
        return fs;
    double best = fs;
    ss_gsl_fn G;
    ss__gsl_fn_init(&G, &F);
    if (ss__min_set_with_values(m, &G, s, fs, s - h, f(s - h, c), s + h,
                                f(s + h, c))
        == GSL_SUCCESS)
        for (int it = 0; it < 100; it++) {
            if (ss__min_iterate(m, &G) != GSL_SUCCESS)
                break;
            best = ss__fmin(best, gsl_min_fminimizer_f_minimum(m));
            if (ss__min_test_interval(gsl_min_fminimizer_x_lower(m),
                                      gsl_min_fminimizer_x_upper(m), 0,
                                      1e-12) == GSL_SUCCESS)
                break;
        }
    gsl_min_fminimizer_free(m);
    return best;
}

/* How far the monitors go: as the map's own path needs them (SAMPLES
 * samples off the modal basis, the dips as sampled), or refined for the
 * monitored map (ss_return_map_monitored: samples at the phase's
 * frequency, the dips minimised, a stick's extrema located). */
typedef enum { MONITORS_ON_PATH, MONITORS_REFINED } monitor_mode;

/* The dips of f among the N + 1 samples v of a phase (0, dur), h apart,
 * away from its ends: the smallest into *minv, refined by the minimiser
 * with MONITORS_REFINED, else as sampled (an upper bound of it). */
static void dip_minima(double (*f)(double, void *), phase_fn_ctx *c,
                       const double *v, int N, double h,
                       monitor_mode mode, double *minv)
{
    for (int i = 2; i < N - 1; i++)
        if (v[i] < v[i - 1] && v[i] < v[i + 1])
            *minv = ss__fmin(*minv, mode == MONITORS_REFINED
                                        ? dip_minimum(f, c, i * h, h, v[i])
                                        : v[i]);
}

/* Samples of a slip off the modal basis for its extrema: SAMPLES on the
 * map's own path; the monitored map takes 16 a period of the phase's
 * fastest oscillation, up to SAMPLES_MAX, so that no extremum falls
 * between two samples of a long, oscillating phase. */
enum { SAMPLES = 64, SAMPLES_MAX = 2048 };

static int phase_samples(const ss_piecewise *pw, double dur,
                         monitor_mode mode)
{
    double n = 16 * dur * ss__phase_frequency(pw) / (2 * M_PI);
    if (mode != MONITORS_REFINED || !(n > SAMPLES))
        return SAMPLES;
    return n < SAMPLES_MAX ? (int)ceil(n) : SAMPLES_MAX;
}

/* Largest theta_dot and smallest |theta_dot| at a dip inside a slip phase
 * on [0, dur]: located, every root of theta'' (ss__slip_extrema: samples
 * cannot resolve a dip near grazing, test_returnmap), or off the modal
 * basis from one set of samples, the largest refined by a parabola
 * through the best sample, the dips by the minimiser with
 * MONITORS_REFINED. */
static void slip_extrema(const ss_piecewise *pw, double dur, double W0,
                         monitor_mode mode, double *maxv, double *minv)
{
    if (ss__slip_extrema(pw, dur, maxv, minv))
        return;
    int N = phase_samples(pw, dur, mode);
    double y[4], best = -INFINITY, bs = 0, h = dur / N, v[SAMPLES_MAX + 1];
    v[0] = 0; /* (filled below; for the compiler, which cannot see N > 0) */
    for (int i = 0; i <= N; i++) {
        ss__phase_deviation(pw, i * h, y);
        v[i] = fabs(W0 + y[3]);
        if (W0 + y[3] > best)
            best = W0 + y[3], bs = i * h;
    }
    phase_fn_ctx ctx = {pw, W0};
    dip_minima(abs_theta_dot, &ctx, v, N, h, mode, minv);
    if (bs > 0 && bs < dur) { /* parabola through bs - h, bs, bs + h */
        double ym[4], yp[4];
        ss__phase_deviation(pw, bs - h, ym);
        ss__phase_deviation(pw, bs + h, yp);
        double a = ym[3], b = best - W0, c = yp[3], den = a - 2 * b + c;
        if (den < 0) {
            double sv = bs + 0.5 * h * (a - c) / den;
            ss__phase_deviation(pw, sv, y);
            best = ss__fmax(best, W0 + y[3]);
        }
    }
    *maxv = ss__fmax(*maxv, best);
}

/* The release's margin against a tangency: with theta frozen (15), u' =
 * k alpha' + beta_v alpha'' and u'' = k alpha'' + beta_v alpha''' at the
 * release; where |u| is concave there, its maximum lies above W S_f by
 * about u'^2 / (2 |u''|) (u'' constant over the short way to it), which
 * falls to 0 as the maximum comes down to W S_f and the release becomes
 * tangent: just beyond, |u| stays below W S_f there and the stick goes on
 * to a later release, the cycle jumps (the continuation names that stall
 * by this margin; test_returnmap).  INFINITY where |u| is convex at the
 * release. */
static double release_margin(const ss_params *p, const ss_event *ev)
{
    double W0 = p->Omega_0, t = ev->t, sgn = ev->u > 0 ? 1 : -1;
    double pd = ev->x[1] - W0, pp = ev->x[0] - W0 * t;
    double a2 = (-p->kappa_p * pd - p->kappa_i * pp - ev->u) / p->J_T;
    double u1 = p->k * ev->x[1] + p->beta_v * a2;
    double a3 = (-p->kappa_p * a2 - p->kappa_i * pd - u1) / p->J_T;
    double u2 = sgn * (p->k * a2 + p->beta_v * a3);
    if (!(u2 < 0))
        return INFINITY;
    return u1 * u1 / (2 * -u2 * p->W * p->S_f);
}

/* J_B |theta''| / (W S_f) = |u - sgn W C_f| / (W S_f) in a slip of the
 * given kind at torque u (theta_dot = 0: at its start or end). */
static double slip_slope(const ss_params *p, ss_phase_kind kind, double u)
{
    return fabs(u - (kind == SS_SLIP_POS ? 1 : -1) * p->W * p->C_f)
           / (p->W * p->S_f);
}

/* The grazing monitors of the phase of `kind` that ended at ev after
 * dur, into r (start_slope: the current slip's J_B |theta''| / (W S_f)
 * at its start).  A phase of almost no length ends almost as it began:
 * at a kink, where a reversal or a stick of zero length appears and the
 * cycle goes on without a jump, a reversal ends as flat as it starts,
 * and a stick (under 1e-3 of the return so far) releases where it began.
 * The tangency monitors leave them out, since they are no tangency: a
 * slip's end counts only where it is ten times steeper at its start. */
static void phase_monitors(ss_piecewise *pw, ss_phase_kind kind,
                           const ss_event *ev, double dur,
                           monitor_mode mode, double start_slope,
                           ss_return *r)
{
    const ss_params *p = ss_piecewise_params(pw);
    double W0 = p->Omega_0;
    if (kind == SS_STICK) {
        r->tau = dur;
        /* the smallest margin 1 - |u| / (W S_f) at a maximum of |u|
         * inside the stick, every extremum of u located (samples can miss
         * one between two of them; test_returnmap) */
        if (mode == MONITORS_REFINED)
            r->min_stick_margin = ss__fmin(r->min_stick_margin,
                                       ss__stick_min_margin(pw, dur));
        if (!(dur < 1e-3 * ev->t)) /* (not vanishing) */
            r->min_release_margin = ss__fmin(r->min_release_margin,
                                         release_margin(p, ev));
    } else {
        slip_extrema(pw, dur, W0, mode, &r->max_theta_dot,
                     &r->min_slip_theta_dot);
        /* the slip's end against the rule's limit (W C_f, or W S_f
         * for the static rule), where the rule switches between
         * stick and reversal: a reversal of zero length appears */
        double lim = p->W * (ss_piecewise_rule(pw) == SS_RULE_STATIC
                                 ? p->S_f
                                 : p->C_f);
        if (lim > 0)
            r->min_end_margin = ss__fmin(r->min_end_margin,
                                     fabs(fabs(ev->u) - lim) / lim);
        /* theta'' at the end: J_B theta'' = u - sgn W C_f, 0 where
         * the end is tangent (beyond, theta_dot stays of one sign and
         * the slip goes on: the cycle jumps) */
        double slope = slip_slope(p, kind, ev->u);
        if (start_slope > 10 * slope)
            r->min_end_slope = ss__fmin(r->min_end_slope, slope);
    }
}

/* The Jacobian through the phase of `kind` that ended at ev after dur:
 * M <- S Phi M, Phi the phase's transition matrix, S the saltation at the
 * event (the projection onto the section at the return). */
static int jacobian_step(ss_piecewise *pw, ss_phase_kind kind,
                         const ss_event *ev, double dur, double M[16],
                         ss_error *err)
{
    const ss_params *p = ss_piecewise_params(pw);
    double W0 = p->Omega_0, Phi[16], fm[4], fp[4], g[4], S[16], ye[4];
    int st;
    if ((st = ss__phase_stm(pw, dur, Phi)) != SS_OK)
        return ss_error_set(err, st, "phase transition matrix "
                            "failed at t = %.17g", ev->t);
    ye[0] = ev->x[0] - W0 * ev->t;
    ye[1] = ev->x[1] - W0;
    ye[2] = ev->x[2] - W0 * ev->t;
    ye[3] = -W0;
    ss__field(pw, kind, ye, fm);
    if (kind == SS_STICK) { /* h = u -+ W S_f */
        g[0] = p->k, g[1] = p->beta_v, g[2] = -p->k, g[3] = -p->beta_v;
    } else { /* h = theta_dot */
        g[0] = g[1] = g[2] = 0, g[3] = 1;
    }
    if (ev->to == SS_STICK) /* the return: project onto the section */
        memset(fp, 0, sizeof fp);
    else
        ss__field(pw, ev->to, ye, fp);
    if (ev->to == SS_STICK && kind != SS_STICK) {
        /* Poincare projection I - f g^T/(g.f) */
        if (saltation(fm, fp, g, S) != SS_OK)
            return ss_error_set(err, SS_EDOMAIN, "the return at "
                                "t = %.17g is tangent to the section",
                                ev->t);
    } else if (saltation(fm, fp, g, S) != SS_OK)
        return ss_error_set(err, SS_EDOMAIN, "grazing event at "
                            "t = %.17g: the map is not "
                            "differentiable there", ev->t);
    matmul4(Phi, M, M);
    matmul4(S, M, M);
    return SS_OK;
}

static int return_map(ss_piecewise *pw, const double x[3], double max_period,
                      monitor_mode mode, ss_return *r, double DP[9],
                      ss_error *err)
{
    const ss_params *p = ss_piecewise_params(pw);
    double W0 = p->Omega_0, y[4] = {x[0], x[1] - W0, x[2], -W0};
    double M[16];
    memset(r, 0, sizeof *r);
    r->max_theta_dot = 0;
    r->min_slip_theta_dot = INFINITY;
    r->min_stick_margin = INFINITY;
    r->min_end_margin = INFINITY;
    r->min_release_margin = INFINITY;
    r->min_end_slope = INFINITY;
    for (int i = 0; i < 16; i++)
        M[i] = (i % 5 == 0);
    ss__start_trajectory(pw, SS_STICK, 0.0, y);
    double start_slope = INFINITY; /* of the current slip */
    for (;;) {
        ss_event ev;
        ss_phase_kind kind = ss_piecewise_phase(pw);
        double t0 = ss_piecewise_phase_start(pw);
        int st = ss_piecewise_find_event(pw, max_period, &ev, err);
        if (st != SS_OK)
            return st; /* SS_NEVER / SS_HORIZON: no return */
        if (r->nphases == SS_SEQ_MAX)
            return ss_error_set(err, SS_EMAXITER, "more than %d phases "
                                "before the next stick onset", SS_SEQ_MAX);
        r->seq[r->nphases++] = kind;
        r->grazing |= ev.grazing;
        double dur = ev.t - t0;
        phase_monitors(pw, kind, &ev, dur, mode, start_slope, r);
        if (DP && (st = jacobian_step(pw, kind, &ev, dur, M, err)) != SS_OK)
            return st;
        if (ev.to == SS_STICK && kind != SS_STICK) {
            ss_section_from_state(p, ev.t, ev.x, r->x);
            r->period = ev.t;
            break;
        }
        if (ev.to != SS_STICK)
            start_slope = slip_slope(p, ev.to, ev.u);
        if ((st = ss_piecewise_apply(pw, &ev, err)) != SS_OK)
            return st;
    }
    if (DP)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                DP[3 * i + j] = M[4 * i + j];
    return SS_OK;
}

int ss_return_map(ss_piecewise *pw, const double x[3], double max_period,
                  ss_return *r, double DP[9], ss_error *err)
{
    return return_map(pw, x, max_period, MONITORS_ON_PATH, r, DP, err);
}

int ss_return_map_monitored(ss_piecewise *pw, const double x[3],
                            double max_period, ss_return *r, ss_error *err)
{
    return return_map(pw, x, max_period, MONITORS_REFINED, r, NULL, err);
}
