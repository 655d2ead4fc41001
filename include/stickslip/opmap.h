/* stickslip/opmap.h: operating maps.  Which attractor does a parameter point
 * reach from a given initial state: steady rotation, slip-stick, slip-stick
 * with reversal (backspin), or nothing settled within the horizon.
 *
 * Piecewise model (ss_opmap_classify_piecewise).  The exact trajectory is
 * run event by event from x0 to t_end.  When the slip phase provably never
 * ends (ss_piecewise_find_event returns SS_NEVER: slip converging to the
 * steady rotation, which is always stable in this model) the point is
 * SS_OPMAP_STEADY.  Otherwise the state at the last stick onset before
 * t_end is taken as the guess of a fixed point of the return map P^m
 * (returnmap.h), m = 1, 2, 3, 4 in turn, and Newton (ss_orbit_newton) is
 * run from it.  A stable fixed point makes the point SS_OPMAP_SLIPSTICK,
 * or SS_OPMAP_BACKSPIN when the cycle's phase sequence contains slip-;
 * period, stick duration and largest theta_dot are the cycle's.  Anything
 * else (no convergence, an unstable fixed point, stick onsets that stop
 * before t_end without a provable end of the motion) is SS_OPMAP_OTHER.
 *
 * Smooth model (ss_opmap_classify_smooth).  The run (ss_smooth_run,
 * default stepper and tolerances) from x0 to t_end reports the quasi-stick
 * threshold crossings |theta_dot| = v* (smooth.h).  The last third of the
 * horizon decides: no quasi-stick, and |theta_dot - Omega_0| below
 * 1e-3 Omega_0 over the last sixth and no larger than over the sixth
 * before, or (a lightly damped approach) the steady rotation linearly
 * stable and that maximum fallen from the sixth before by at least
 * exp(Re lambda t_end / 12), half the decay its leading eigenvalue lambda
 * predicts: SS_OPMAP_STEADY; at least three stick
 * onsets (slip -> quasi-stick) whose last two periods agree to 1e-3
 * relative: SS_OPMAP_SLIPSTICK (BACKSPIN when slip- occurs in the last
 * cycle), period and stick duration of that last cycle, max theta_dot over
 * it; otherwise SS_OPMAP_OTHER.
 *
 * Bistability: the same classification started from another point's
 * cycle (its `start` field, for instance a neighbouring grid point's)
 * shows whether a cycle coexists with the steady rotation reached from x0.
 *
 * Thread safety: every call allocates its own objects, so calls on
 * different threads are independent; no call touches process-wide state
 * (GSL's error handler included: stickslip.h).
 *
 * The library never prints; failures are in the point's status, with the
 * message in err when given.
 */
#ifndef STICKSLIP_OPMAP_H
#define STICKSLIP_OPMAP_H

#include "orbit.h"
#include "smooth.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_opmap_class {
    SS_OPMAP_STEADY = 0,     /* steady rotation */
    SS_OPMAP_SLIPSTICK = 1,  /* slip-stick cycle, slip+ only */
    SS_OPMAP_BACKSPIN = 2,   /* slip-stick cycle with a slip- phase */
    SS_OPMAP_OTHER = 3       /* no convergence within the horizon */
} ss_opmap_class;

/* "steady", "slip-stick", "backspin", "other". */
const char *ss_opmap_class_name(ss_opmap_class c);

typedef struct ss_opmap_point {
    ss_opmap_class cls;
    double period;           /* cycle period; NAN unless a cycle */
    double stick_duration;   /* stick (quasi-stick) time per cycle; 0 for
                                steady rotation, NAN for other */
    double max_theta_dot;    /* on the cycle; Omega_0 for steady rotation;
                                for other, the largest seen in the last
                                third of the horizon */
    int m;                   /* returns per cycle (piecewise), 1 smooth */
    double x[3];             /* piecewise: the cycle's section state at
                                stick onset (valid for a cycle) */
    double start[4];         /* both models, for a cycle: a state on it
                                (its stick onset) as a start at t = 0,
                                (alpha - Omega_0 t, alpha_dot,
                                theta - Omega_0 t, theta_dot) */
    char sequence[SS_SEQ_TEXT_MAX];      /* the cycle's phases, "stick slip+" */
    int status;              /* SS_OK, or the failure that made it other */
} ss_opmap_point;

typedef struct ss_opmap_opts {
    double t_end;            /* horizon of the approach; 0: 300 s */
    ss_rule rule;            /* piecewise transition rule */
    const ss_smooth_options *smooth;  /* smooth run; NULL: defaults */
} ss_opmap_opts;

void ss_opmap_opts_default(ss_opmap_opts *o);

/* The attractor reached from the absolute state x0 at t = 0. */
int ss_opmap_classify_piecewise(const ss_params *p, const ss_opmap_opts *o,
                                const double x0[4], ss_opmap_point *pt,
                                ss_error *err);
int ss_opmap_classify_smooth(const ss_params *p, const ss_opmap_opts *o,
                             const double x0[4], ss_opmap_point *pt,
                             ss_error *err);
/* Either, as `model` names. */
int ss_opmap_classify(const ss_params *p, ss_model model,
                      const ss_opmap_opts *o,
                      const double x0[4], ss_opmap_point *pt, ss_error *err);

/* The edge of slip-stick existence in parameter `name` (both models): the
 * cycle through the start state x0 (a start on a cycle, the `start` field
 * of a classified point at parameter value `from`) is continued by
 * ss_continue_cycles from `from` toward `to`; *edge is the first special
 * point where the branch ends: grazing or sequence-change (the piecewise
 * branch's end; its folds are turns inside the family and are passed) or
 * fold (the smooth model), *label its type.  curve2.h follows such a
 * point in two parameters.
 * SS_OK with the edge; SS_HORIZON when the branch leaves [from, to] or
 * runs out of points without one (*edge NAN); negative on failure. */
int ss_opmap_edge(const ss_params *p, ss_model model, ss_rule rule,
                  const char *name, double from, double to,
                  const double x0[4], double *edge, const char **label,
                  ss_error *err);

/* Return value of the classify calls: SS_OK whenever the point could be
 * classified (OTHER included); negative only for invalid input or
 * allocation failure. */

#ifdef __cplusplus
}
#endif
#endif
