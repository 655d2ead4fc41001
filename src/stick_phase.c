/* stick_phase.c: the stick-phase propagator, eqs. (23)-(26).
 *
 * With theta frozen the top drive obeys (15).  Its homogeneous part
 * w' = B w, B = [[0, 1], [-omega2, -2 gamma]], has the modes
 * exp(-lambda_pm t / 2) of eq. (25) (ERRATA item 8): s = -gamma +- delta,
 * delta^2 = gamma^2 - omega2.  Writing
 *     exp(B s) = e^{-gamma s} [C(s) I + S(s) (B + gamma I)],
 *     C = cosh(delta s),  S = sinh(delta s) / delta,
 * covers the under-damped (delta imaginary: cos, sin / omega_d), critically
 * damped (C = 1, S = s) and over-damped cases with one formula; C and S are
 * entire functions of x = delta^2 s^2, evaluated by their series near x = 0
 * so that nearly critical damping loses no digits.
 */
#include <math.h>
#include "piecewise_impl.h"
#include "portable_math.h"

void ss__stick_basis_init(const ss_params *p, stick_basis *b)
{
    b->omega2 = (p->kappa_i + p->k) / p->J_T;
    b->gamma = (p->kappa_p + p->beta_v) / (2.0 * p->J_T);
    /* u^(n) = (k, beta_v) B^n w: the dual norms of l B^n in the metric
     * diag(kappa_i + k, J_T), for n = 0, 2, 3 */
    double B[4] = {0, 1, -b->omega2, -2 * b->gamma};
    double l[2] = {p->k, p->beta_v}, norm[4];
    for (int n = 0; n < 4; n++) {
        norm[n] = sqrt(l[0] * l[0] / (p->kappa_i + p->k)
                       + l[1] * l[1] / p->J_T);
        double l0 = l[0] * B[0] + l[1] * B[2], l1 = l[0] * B[1] + l[1] * B[3];
        l[0] = l0;
        l[1] = l1;
    }
    b->n_u0 = norm[0];
    b->n_u2 = norm[2];
    b->n_u3 = norm[3];
    b->d2 = b->gamma * b->gamma - b->omega2;
    b->delta = sqrt(fabs(b->d2));
    /* -gamma + delta cancels where the damping is strong (omega2 <<
     * gamma^2: a stiff controller, kappa_p ~ 4e4 N m s against J_T ~ 7
     * kg m^2), and that slow rate carries a long stick; Vieta's form
     * (r_slow r_fast = omega2) does not cancel (tests/test_stick.c) */
    b->r_slow = -b->omega2 / (b->gamma + b->delta);
    b->inv_kk = 1 / (p->kappa_i + p->k);
    b->inv_delta = 1 / b->delta;
    b->vec = ss__mode_exp_kind(1);
}

void ss__stick_cs(const stick_basis *b, double s, double *ec, double *es,
                  double *decay)
{
    double g = b->gamma, d2 = b->d2, x = d2 * s * s;
    double C, S, e = 1;
    if (s == 0) { /* the phase start, where the stick searches may begin */
        *ec = *decay = 1;
        *es = 0;
        return;
    }
    if (fabs(x) < 1e-2) {
        /* C = sum x^n/(2n)!, S = s sum x^n/(2n+1)!; 7 terms reach 1e-17. */
        double tc = 1, ts = 1, c = 1, sn = 1;
        for (int n = 1; n <= 7; n++) {
            tc *= x / ((2 * n - 1) * (2 * n));
            ts *= x / ((2 * n) * (2 * n + 1));
            c += tc;
            sn += ts;
        }
        e = ss__pm_exp(-g * s);
        C = e * c;
        S = e * s * sn;
    } else if (d2 > 0) {
        double d = b->delta;
        if (d * s < 20) {
            e = ss__pm_exp(-g * s);
            C = e * ss__pm_cosh(d * s);
            S = e * ss__pm_sinh(d * s) / d;
        } else { /* split to avoid overflow of cosh on long sticks */
            double ep = ss__pm_exp(b->r_slow * s), em = ss__pm_exp(-(g + d) * s);
            e = ss__pm_exp(-g * s);
            C = 0.5 * (ep + em);
            S = 0.5 * (ep - em) / d;
        }
    } else {
        double sn, cs;
        e = ss__pm_exp(-g * s);
        ss__sincos(b->vec, b->delta * s, &sn, &cs);
        C = e * cs;
        S = e * sn * b->inv_delta;
    }
    *ec = C;
    *es = S;
    *decay = e;
}

void ss__stick_propagator(const stick_basis *b, double s, double E[4])
{
    double C, S, e, g = b->gamma;
    ss__stick_cs(b, s, &C, &S, &e);
    /* C I + S (B + gamma I), B + gamma I = [[gamma, 1], [-omega2, -gamma]] */
    E[0] = C + S * g;
    E[1] = S;
    E[2] = -S * b->omega2;
    E[3] = C - S * g;
}

/* ---- the stick phase of the solver, eqs. (23)-(26) (from piecewise.c):
 * its start, torque and event functions, its state, the state at a root
 * from the polish, and what the torque's bound proves about the release */

/* Under-damped, the d-th derivative of l w is e^{-gamma s} (a cos(wd s) +
 * b sin(wd s) / wd) with a = torque_ec[d], b = torque_es[d]: its
 * amplitude. */
static double stick_amplitude(const ss_piecewise *pw, int d)
{
    double x = pw->torque_ec[d], y = pw->torque_es[d] * pw->stick.inv_delta;
    return fabs(x) < 1e150 && fabs(y) < 1e150 ? sqrt(x * x + y * y)
                                              : hypot(x, y); /* (slow) */
}

void ss__stick_start(ss_piecewise *pw)
{
    const ss_params *p = &pw->p;
    double W0 = p->Omega_0, q0 = pw->y0[2];
    const stick_basis *b = &pw->stick;
    /* Particular solution of (15) in deviations: p = P0 + P1 s; the same as
     * h(t) of eq. (26) with alpha = Omega_0 t + p.  Written through the
     * drift speed pv = P1 + Omega_0 = Omega_0 kappa_i / (kappa_i + k) and
     * p0 - q0, without the cancellations of P1 + Omega_0 and of y0 - P0,
     * P0 - q0: p0, q0 and P0 grow like Omega_0 t where the top drive lags
     * far behind the ramp, and their rounding, times k, would move the
     * release (tests/test_piecewise.c, weak_controller_lag). */
    double pv = W0 * p->kappa_i * b->inv_kk, pq = pw->y0[0] - q0;
    pw->P1 = pv - W0;
    pw->w0[0] = (p->kappa_i * pw->y0[0] + p->k * pq - p->kappa_p * W0
                 + (p->kappa_p + p->beta_v) * pv)
                * b->inv_kk;
    pw->P0 = pw->y0[0] - pw->w0[0];
    pw->w0[1] = (pw->y0[1] + W0) - pv;
    pw->U0 = p->k * (pq - pw->w0[0]) + p->beta_v * pv;
    pw->U1 = p->k * pv;
    pw->theta_a = W0 * pw->t0 + q0;

    /* u - U0 - U1 s = l w, u' - U1 = l B w, u^(n) = l B^n w (eq. (4) with
     * theta frozen), each as ec a + es b with a = l w0, b = l (B + gamma) w0 */
    double l[2] = {p->k, p->beta_v};
    for (int d = 0; d < 5; d++) {
        double g = b->gamma, w1 = pw->w0[0], w2 = pw->w0[1];
        pw->torque_ec[d] = l[0] * w1 + l[1] * w2;
        pw->torque_es[d] = l[0] * (g * w1 + w2)
                           + l[1] * (-b->omega2 * w1 - g * w2);
        /* l <- l B, B = [[0, 1], [-omega2, -2 gamma]] */
        double l0 = -b->omega2 * l[1], l1 = l[0] - 2 * g * l[1];
        l[0] = l0;
        l[1] = l1;
    }
    /* The energy (kappa_i + k) w1^2 + J_T w2^2 does not increase: its value
     * at the start bounds u'' for the whole stick. */
    double ew = sqrt((p->kappa_i + p->k) * pw->w0[0] * pw->w0[0]
                     + p->J_T * pw->w0[1] * pw->w0[1]);
    pw->m2_stick = b->n_u2 * ew;
    pw->m3_stick = b->n_u3 * ew;
    /* Under-damped, u^(n) = e^{-gamma s} (a cos(wd s) + b sin(wd s) / wd):
     * its envelope, which decays. */
    int under = b->d2 < 0 && b->delta > 0;
    pw->amp[0] = under ? stick_amplitude(pw, 2) : INFINITY;
    /* u''' and u'''' only certify the last polish step (event_locate.c),
     * where a factor sqrt 2 is nothing: |a| + |b| / wd, without a root */
    for (int n = 1; n < 3; n++)
        pw->amp[n] = under ? fabs(pw->torque_ec[n + 2])
                             + fabs(pw->torque_es[n + 2]) * b->inv_delta
                           : INFINITY;
    /* u itself: u - U0 - U1 s = l w(s), bounded by the energy of w0 and,
     * under-damped, by the amplitude of e^{-gamma s} (a cos + b sin / wd) */
    pw->amp0 = b->n_u0 * ew;
    if (under)
        pw->amp0 = ss__fmin(pw->amp0, stick_amplitude(pw, 0));
}

/* u(s) and its first three derivatives in stick, bounds for u'', u''',
 * u'''' (in v: the caller turns u into its event function), from exp(B s)
 * = ec I + es (B + gamma I) and e^{-gamma s} = e (ss__stick_cs). */
void ss__stick_torque_cs(const ss_piecewise *pw, double s, double ec,
                            double es, double e, event_value *v)
{
    const ss_params *p = &pw->p;
    const stick_basis *b = &pw->stick;
    double w1 = ec * pw->w0[0] + es * (b->gamma * pw->w0[0] + pw->w0[1]);
    double w2 = ec * pw->w0[1]
                + es * (-b->omega2 * pw->w0[0] - b->gamma * pw->w0[1]);
    v->g = pw->U0 + pw->U1 * s + ec * pw->torque_ec[0] + es * pw->torque_es[0];
    v->dg = pw->U1 + ec * pw->torque_ec[1] + es * pw->torque_es[1];
    v->d2g = ec * pw->torque_ec[2] + es * pw->torque_es[2];
    v->d3g = ec * pw->torque_ec[3] + es * pw->torque_es[3];
    v->aux[0] = w1; /* the state, for ss__stick_deviation_near */
    v->aux[1] = w2;
    /* (amp is infinite unless under-damped: never inf * 0) */
    double me = isfinite(pw->amp[0]) ? pw->amp[0] * e : INFINITY;
    v->m2 = ss__fmin(me, pw->m2_stick);
    v->m3 = isfinite(pw->amp[1]) ? pw->amp[1] * e : INFINITY;
    v->m4 = isfinite(pw->amp[2]) ? pw->amp[2] * e : INFINITY;
    if (b->d2 > 0) {
        /* over-damped: w = a+ (1, r+) e^{r+ s} + a- (1, r-) e^{r- s} with
         * real r+- <= 0, and u'' <= sum |a (k + beta_v r)| r^2 e^{r s}
         * for all later times; once the fast mode has decayed this is far
         * smaller than the energy bound (stiff damping) */
        double d = b->delta, rp = b->r_slow, rm = -b->gamma - d;
        double ap = (w2 - rm * w1) / (rp - rm), am = (rp * w1 - w2) / (rp - rm);
        double cp = fabs(ap * (p->k + p->beta_v * rp)) * rp * rp,
               cm = fabs(am * (p->k + p->beta_v * rm)) * rm * rm;
        if (cp + cm < v->m2)
            v->m2 = cp + cm;
        /* the same for u''' and u'''' */
        v->m3 = cp * fabs(rp) + cm * fabs(rm);
        v->m4 = cp * rp * rp + cm * rm * rm;
    }
    v->scale = fabs(pw->U0) + fabs(pw->U1 * s) + fabs(p->k * w1)
               + fabs(p->beta_v * w2) + p->W * p->S_f;
}

void ss__stick_torque(const ss_piecewise *pw, double s, event_value *v)
{
    double ec, es, e;
    ss__stick_cs(&pw->stick, s, &ec, &es, &e);
    ss__stick_torque_cs(pw, s, ec, es, e, v);
}

/* Release at |u| = W S_f, either sign (eq. (16), ERRATA item 4). */
void ss__stick_event_pos(const void *ctx, double s, event_value *v)
{
    const ss_piecewise *pw = ctx;
    ss__stick_torque(pw, s, v);
    v->g = pw->p.W * pw->p.S_f - v->g;
    v->dg = -v->dg;
    v->d2g = -v->d2g;
    v->d3g = -v->d3g;
}

void ss__stick_event_neg(const void *ctx, double s, event_value *v)
{
    const ss_piecewise *pw = ctx;
    ss__stick_torque(pw, s, v);
    v->g = pw->p.W * pw->p.S_f + v->g;
}

/* The release's event functions in quad precision (phase_quad.c), for the
 * locator's last steps at a near tangency. */
static double stick_event_pos_hi(const void *ctx, double s, double dg[4],
                                 double *tau)
{
    const ss_piecewise *pw = ctx;
    return ss__phase_event_quad(&pw->p, SS_STICK, 1, pw->y0, s, dg, tau);
}
static double stick_event_neg_hi(const void *ctx, double s, double dg[4],
                                 double *tau)
{
    const ss_piecewise *pw = ctx;
    return ss__phase_event_quad(&pw->p, SS_STICK, -1, pw->y0, s, dg, tau);
}
static const event_fns stick_pos_fns = {ss__stick_event_pos,
                                        stick_event_pos_hi};
static const event_fns stick_neg_fns = {ss__stick_event_neg,
                                        stick_event_neg_hi};

/* The stick's deviation state at relative time s: the particular p = P0
 * + P1 s plus exp(B s) w0, theta frozen (q' = -Omega_0). */
int ss__stick_deviation(const ss_piecewise *pw, double s, double y[4])
{
    double E[4];
    ss__stick_propagator(&pw->stick, s, E);
    y[0] = pw->P0 + pw->P1 * s + E[0] * pw->w0[0] + E[1] * pw->w0[1];
    y[1] = pw->P1 + E[2] * pw->w0[0] + E[3] * pw->w0[1];
    y[2] = pw->y0[2] - pw->p.Omega_0 * s;
    y[3] = -pw->p.Omega_0;
    return SS_OK;
}

/* The same in stick: w(r) = exp(B d) w(x) from the state w(x) that the
 * polish's last evaluation formed (ss__stick_torque_cs), by the series of
 * exp(B d) for |B|_inf |d| <= 2^-6. */
int ss__stick_deviation_near(const ss_piecewise *pw,
                                const locate_result *r, double y[4])
{
    const stick_basis *b = &pw->stick;
    double d = r->s - r->s_at;
    double nb = ss__fmax(1, b->omega2 + 2 * b->gamma), a = nb * fabs(d);
    if (!(a <= 0x1p-6))
        return 0;
    int K = ss__series_terms(a);
    double t1 = r->at.aux[0], t2 = r->at.aux[1], w1 = t1, w2 = t2;
    for (int k = 1; k <= K; k++) { /* t <- B t d / k */
        double f = d * ss__series_inv[k];
        double n1 = t2 * f, n2 = (-b->omega2 * t1 - 2 * b->gamma * t2) * f;
        t1 = n1;
        t2 = n2;
        w1 += t1;
        w2 += t2;
    }
    double s = r->s;
    y[0] = pw->P0 + pw->P1 * s + w1;
    y[1] = pw->P1 + w2;
    y[2] = pw->y0[2] - pw->p.Omega_0 * s;
    y[3] = -pw->p.Omega_0;
    return 1;
}
/* What the stick torque's bound proves: u = U0 + U1 s + l w(s) with
 * |l w| <= amp0 (ss__stick_start) and U1 = k Omega_0 kappa_i / (kappa_i + k)
 * >= 0, so u cannot reach +W S_f before the returned time, where U0 + U1 s
 * + amp0 does (INFINITY: never), nor ever reach -W S_f (*neg_never) while
 * U0 - amp0 stays above it.  A margin covers rounding. */
double ss__stick_release_bounds(const ss_piecewise *pw, int *neg_never)
{
    double ws = pw->p.W * pw->p.S_f;
    double a = pw->amp0 + 1e3 * DBL_EPSILON * (ws + fabs(pw->U0) + pw->amp0);
    double room = ws - pw->U0 - a;
    *neg_never = pw->U1 >= 0 && ws + pw->U0 - a > 0 && isfinite(a);
    if (!(room > 0) || !isfinite(a))
        return 0;
    return pw->U1 > 0 ? room / pw->U1 : INFINITY;
}

/* The stick's release, |u| = W S_f (eq. (16)), the earlier of either
 * sign, up to s_max: SS_OK with the root in *r and, where
 * the polish's last evaluation gives it, the state there in y (*near =
 * 1), else the locator's status
 * (SS_HORIZON: none up to s_max). */
int ss__stick_end(ss_piecewise *pw, double s_max, locate_result *r,
                  double y[4], int *near, ss_error *err)
{
    int st;
    int neg_never;
    double s_pos = ss__stick_release_bounds(pw, &neg_never);
    r->s = s_max;
    r->found = r->grazing = 0;
    if (s_pos >= s_max)
        st = SS_HORIZON;
    else
        st = ss__locate(&pw->loc, &stick_pos_fns, pw, 1, s_pos, NULL, s_max,
                        pw->t0, r, err);
    if (st < 0)
        return st;
    if (!neg_never) {
        locate_result rn;
        double s2 = st == SS_OK ? r->s : s_max;
        int st2 = ss__locate(&pw->loc, &stick_neg_fns, pw, 1, 0, NULL, s2,
                             pw->t0, &rn, err);
        if (st2 < 0)
            return st2;
        if (st2 == SS_OK && (st != SS_OK || rn.s < r->s)) {
            *r = rn;
            st = SS_OK;
        }
    }
    if (st == SS_OK) /* from the polish's last evaluation */
        *near = ss__stick_deviation_near(pw, r, y);
    return st;
}
