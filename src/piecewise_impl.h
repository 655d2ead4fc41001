/* piecewise_impl.h: private interface of the closed-form piecewise solver
 * (piecewise.c), the orchestrator of phases and events: the hooks the
 * return map and the monitors use.  The phases and the locator have
 * headers of their own (slip_phase.h, stick_phase.h, event_locate.h).
 *
 * Internally states are deviations from the rotating frame,
 *     y = (p, p', q, q'),  p = alpha - Omega_0 t,  q = theta - Omega_0 t,
 * so that long runs do not carry the growing ramp Omega_0 t through the
 * closed forms.  Phases are evaluated at s = t - t0 (relative time).
 */
#ifndef SS_PIECEWISE_IMPL_H
#define SS_PIECEWISE_IMPL_H

#include "stickslip/stickslip.h"
#include "numeric.h"
#include "event_locate.h"
#include "slip_phase.h"
#include "stick_phase.h"

/* Whether slips start with the root-free scan (slip_scan.c). */
typedef enum { SS_SLIP_SCAN_OFF = 0, SS_SLIP_SCAN_ON = 1 } ss_slip_scan_mode;

/* The solver: its parameters and bases, the current phase and its
 * per-phase terms (slip_phase.c, stick_phase.c), the pending event. */
struct ss_piecewise {
    ss_params p;
    ss_rule rule;
    ss_slip_modes modes;
    slip_basis slip;
    stick_basis stick;
    locator loc; /* the event locator, its options and counters */

    /* current phase, started at t0 from deviation state y0 */
    ss_phase_kind kind;
    double t0, y0[4];
    /* slip, modal basis: the terms of eq. (18) per kept mode j
     * (ss__slip_start), z_i(s) = z0_i + sum_j Re(mode_coef[i][j]
     * (e^{lambda_j s} - 1)) */
    double complex mode_coef[4][4]; /* wt V c, c = V^{-1} z0: row i of
                                     * the state, kept mode j */
    slip_g_terms gt; /* the terms of g = theta_dot from mode_coef[3] */
    double ez0, m2_energy;   /* slip: |z0|_Q, n_g2 |z0|_Q (slip_event) */
    double z0[4];            /* slip: y0 - dstar */
    double f0[4];            /* slip: y0' = A z0, the field at the start */
    double af0;              /* slip: (A f0)_4, theta''' at the start */
    double dstar[4];         /* slip: particular solution, eq. (21) */
    double theta_a;          /* stick: frozen theta, eq. (14)/(24) */
    double P0, P1, w0[2];    /* stick: particular p = P0 + P1 s, eq. (26) */
    double U0, U1;           /* stick: particular part of u, linear in s */
    /* stick: u^(d) = l B^d w(s) = ec(s) torque_ec[d] + es(s)
     * torque_es[d] (l = (k, beta_v), d = 0..4: the d-th derivative of u
     * less its particular part), since exp(B s) = ec I + es (B + gamma I)
     * (stick_phase.c) */
    double torque_ec[5], torque_es[5];
    double m2_stick;         /* stick: bound on |u''| for the whole phase */
    double m3_stick;         /* stick: the same for |u'''| */
    double amp[3];           /* stick, under-damped: |u^(n)| <= amp[n-2]
                              * e^{-gamma s}, n = 2..4 (else INFINITY) */
    double amp0;             /* stick: |u - U0 - U1 s| <= amp0 for all s >= 0 */

    /* event found by find_event, waiting for apply */
    int pending;
    double pend_t, pend_y[4];

    int short_run;
    ss_slip_scan_mode scan; /* slips with the root-free scan, or not */
    ss_piecewise_stats stats;
};

/* Hooks for the return map (piecewise.c). */
int ss__phase_deviation(const ss_piecewise *pw, double s, double y[4]);
void ss__begin_phase(ss_piecewise *pw, ss_phase_kind kind, double t,
                     const double y[4]);
/* The same as the start of a new trajectory: the count of short phases
 * that names an event cascade starts again (a return map's evaluations
 * must not add up the zero-length sticks of points off its section). */
void ss__start_trajectory(ss_piecewise *pw, ss_phase_kind kind, double t,
                          const double y[4]);
/* Slips with the root-free scan (the default) or without, which must not
 * change the solution (tests/test_slip_scan.c). */
void ss__piecewise_set_scan(ss_piecewise *pw, ss_slip_scan_mode mode);
void ss__field(const ss_piecewise *pw, ss_phase_kind kind, const double y[4],
               double f[4]);
int ss__phase_stm(const ss_piecewise *pw, double s, double Phi[16]);
/* The highest angular frequency (rad/s) of the current phase's motion:
 * the largest |Im lambda| of eq. (19) in slip, the stick's omega_d =
 * sqrt(omega2 - gamma^2) when under-damped, else 0 (how finely a monitor
 * must sample the phase). */
double ss__phase_frequency(const ss_piecewise *pw);
ss_phase_kind ss__rule_after_slip(const ss_piecewise *pw, double u,
                                  int grazing);
/* The monitors' extrema inside the current phase (phase_extrema.c).
 * The current stick's smallest margin 1 - |u| / (W S_f) on [0, dur) at an
 * extremum of u beyond which |u| falls (a maximum of u > 0, a minimum of
 * u < 0) or at a shoulder of |u| (u' = 0 tangentially); INFINITY where
 * there is none.  Every root of u' is located, none sampled. */
double ss__stick_min_margin(const ss_piecewise *pw, double dur);
/* The current slip's largest theta_dot at an interior maximum into *maxv
 * and smallest |theta_dot| at an interior dip (a minimum of |theta_dot|
 * after which it rises again) into *dip, on [0, dur): every root of
 * theta'' located, none sampled.  0 (nothing done) off the modal basis,
 * where no bound on theta'''' is kept. */
int ss__slip_extrema(const ss_piecewise *pw, double dur, double *maxv,
                     double *dip);

#endif
