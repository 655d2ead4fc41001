/* stick_phase.h: the stick phase of the piecewise solution, eqs.
 * (23)-(26): its basis and propagator, and the phase itself
 * (stick_phase.c). */
#ifndef SS_STICK_PHASE_H
#define SS_STICK_PHASE_H

#include "stickslip/stickslip.h"
#include "event_locate.h"

/* Stick phase, eqs. (23)-(26): theta frozen; w = (p - P0 - P1 s, p' - P1)
 * obeys w' = B w with B = [[0, 1], [-omega2, -2 gamma]], and does not
 * increase (kappa_i + k) w1^2 + J_T w2^2. */
typedef struct stick_basis {
    double omega2, gamma;     /* (kappa_i + k)/J_T, (kappa_p + beta_v)/(2 J_T) */
    double d2, delta;         /* gamma^2 - omega2, sqrt |d2| */
    double r_slow;            /* over-damped: the slow rate -gamma + delta,
                               * as -omega2 / (gamma + delta) */
    double n_u0, n_u2, n_u3;  /* dual energy norms of w -> u, u'', u''' */
    double inv_kk, inv_delta; /* 1 / (kappa_i + k), 1 / delta (or INFINITY) */
    int vec;                  /* how ss__sincos forms cos, sin (wd s) */
} stick_basis;

/* The stick basis of the parameters (stick_phase.c). */
void ss__stick_basis_init(const ss_params *p, stick_basis *b);

/* 2x2 stick propagator E = exp(B s), uniform across under-, critically and
 * over-damped cases (stick_phase.c). */
void ss__stick_propagator(const stick_basis *b, double s, double E[4]);
/* Its two scalar functions: exp(B s) = ec I + es (B + gamma I), with
 * ec = e^{-gamma s} C(s), es = e^{-gamma s} S(s); *decay = e^{-gamma s}. */
void ss__stick_cs(const stick_basis *b, double s, double *ec, double *es,
                  double *decay);

/* sin x and cos x the same way (vec as ss__mode_exp_kind returns), for the
 * stick phase's one oscillation. */
void ss__sincos(int vec, double x, double *sn, double *cs);

/* The stick phase of the solver (stick_phase.c; struct ss_piecewise in
 * piecewise_impl.h): its start, its torque u and the release's event
 * functions (|u| = W S_f, either sign), its state at relative time s and,
 * from the polish's last evaluation, at a root, and what the torque's
 * bound proves about the release. */
void ss__stick_start(ss_piecewise *pw);
void ss__stick_torque_cs(const ss_piecewise *pw, double s, double ec,
                         double es, double e, event_value *v);
void ss__stick_torque(const ss_piecewise *pw, double s, event_value *v);
void ss__stick_event_pos(const void *ctx, double s, event_value *v);
void ss__stick_event_neg(const void *ctx, double s, event_value *v);
int ss__stick_deviation(const ss_piecewise *pw, double s, double y[4]);
int ss__stick_deviation_near(const ss_piecewise *pw, const locate_result *r,
                             double y[4]);
double ss__stick_release_bounds(const ss_piecewise *pw, int *neg_never);
/* The stick's release up to s_max (the root, the state there where the
 * polish's last evaluation gives it: *near), or the locator's status. */
int ss__stick_end(ss_piecewise *pw, double s_max, locate_result *r,
                  double y[4], int *near, ss_error *err);

#endif
