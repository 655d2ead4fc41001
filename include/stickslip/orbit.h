/* stickslip/orbit.h: limit cycles of the piecewise model as fixed points of
 * the return map P^m (stickslip/returnmap.h), found by Newton's method with
 * the analytic Jacobian; their Floquet multipliers and stability.
 *
 * Multipliers are the eigenvalues of D(P^m) at the fixed point.  One of them
 * is exactly 0 for every cycle with a stick phase (releases lie on
 * |u| = W S_f): it is flagged trivial.  The flow's own trivial multiplier 1
 * (the direction of motion) does not appear in a section map.  For
 * kappa_i = 0 one more is exactly 1, of the drift of the whole string
 * (nothing pulls alpha back to Omega_0 t: the cycles form a line), flagged
 * trivial too (2).  A cycle is stable when every non-trivial multiplier
 * lies inside the unit circle.
 */
#ifndef STICKSLIP_ORBIT_H
#define STICKSLIP_ORBIT_H

#include <signal.h>
#include "returnmap.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ss_orbit {
    double x[3];              /* fixed point on the section */
    int m;                    /* returns per cycle */
    double period;            /* total time of the m returns */
    double stick_duration;    /* total stick time per cycle */
    ss_return last;           /* the m-th return (sequence of the last leg) */
    int nphases;              /* phases per cycle, all m legs */
    ss_phase_kind seq[SS_SEQ_MAX];
    double max_theta_dot;
    double mult_re[3], mult_im[3];
    int trivial[3];           /* 1: the trivial (stick) multiplier, 2: the
                               * drift's (kappa_i = 0) */
    int stable;
    int iterations;
    double residual;          /* |P^m(x) - x| at the end */
} ss_orbit;

/* Compose m returns from x: P^m(x) and, if DP is non-NULL, its Jacobian. */
int ss_return_map_m(ss_piecewise *pw, const double x[3], int m,
                    double max_period, ss_orbit *o, double Px[3],
                    double DP[9], ss_error *err);

/* Newton from guess; fills o (multipliers included).  SS_EMAXITER when it
 * does not converge. */
int ss_orbit_newton(ss_piecewise *pw, const double guess[3], int m,
                    double max_period, ss_orbit *o, ss_error *err);

/* Eigenvalues of a 3x3 D(P^m) into o's multiplier fields; sets stable. */
int ss_orbit_multipliers(const double DP[9], ss_orbit *o, ss_error *err);

/* For kappa_i = 0: the multiplier nearest 1 (the drift of the whole
 * string, or of the integrator's held torque) flagged trivial (2) and
 * left out of the stability. */
void ss_orbit_mark_drift(ss_orbit *o);

/* From the initial state x0 at t0, run `skip` stick onsets (a transient),
 * then Newton from the section state there: the attracting cycle. */
int ss_orbit_from_attractor(ss_piecewise *pw, const double x0[4], int skip,
                            int m, double max_period, ss_orbit *o,
                            ss_error *err);

/* What a long transient is watched by: a stop flag (SS_EINTERRUPT once
 * set, read at every event) and a progress call every 256 events with the
 * time, the search's horizon and the stick onsets seen (non-zero stops
 * with SS_EINTERRUPT).  Either may be NULL. */
typedef struct ss_orbit_watch {
    volatile sig_atomic_t *stop;
    int (*on_progress)(double t, double horizon, unsigned long onsets,
                       void *ctx);
    void *ctx;
} ss_orbit_watch;

/* ss_orbit_from_attractor, its transient watched by w (NULL: as that). */
int ss_orbit_from_attractor_watched(ss_piecewise *pw, const double x0[4],
                                    int skip, int m, double max_period,
                                    const ss_orbit_watch *w, ss_orbit *o,
                                    ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
