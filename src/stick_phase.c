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
