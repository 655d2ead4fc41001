/* stickslip/returnmap.h: the Poincare return map of the piecewise model at
 * stick onset (theta_dot = 0), its analytic Jacobian, and limit cycles.
 *
 * Section: the instants at which a slip phase ends in stick.  A point of the
 * section is x = (alpha - Omega_0 t, alpha_dot, theta - Omega_0 t) there
 * (theta_dot = 0); the model is autonomous in these coordinates.  The map P
 * runs the stick phase (duration tau), the slip phases that follow (with any
 * reversals), and stops at the next stick onset.
 *
 * DP is the product of the phases' state-transition matrices, a saltation
 * matrix S = I + (f+ - f-) grad h^T / (grad h . f-) at every intermediate
 * event, and at the return the projection I - f grad h^T / (grad h . f)
 * onto the section.  Because every release happens on |u| = W S_f, the image
 * of P is two-dimensional: one multiplier is exactly 0 (trivial, "stick").
 */
#ifndef STICKSLIP_RETURNMAP_H
#define STICKSLIP_RETURNMAP_H

#include "piecewise.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SS_SEQ_MAX 32
/* Room for a sequence of SS_SEQ_MAX phases as text: a name of 5 and a
 * space each, and the NUL. */
#define SS_SEQ_TEXT_MAX (6 * SS_SEQ_MAX + 1)

typedef struct ss_return {
    double x[3];                /* section state at the return */
    double period;              /* time from section to section */
    double tau;                 /* stick duration at the start */
    int nphases;                /* phases run, stick first */
    ss_phase_kind seq[SS_SEQ_MAX];
    double max_theta_dot;       /* largest theta_dot on the way */
    double min_slip_theta_dot;  /* smallest |theta_dot| at a dip inside
                                 * slip phases, after which it rises
                                 * again (grazing monitor; INFINITY:
                                 * none) */
    double min_stick_margin;    /* smallest 1 - |u| / (W S_f) at an
                                 * interior maximum of |u| in the stick
                                 * (grazing monitor, by
                                 * ss_return_map_monitored only; INFINITY:
                                 * none, or not asked for) */
    double min_end_margin;      /* smallest | |u| / lim - 1 | at a slip's
                                 * end, lim the rule's W C_f or W S_f:
                                 * the rule's switch between stick and
                                 * reversal (monitor) */
    double min_end_slope;       /* smallest |W C_f - sgn u| / (W S_f) at a
                                 * slip's end, J_B |theta''| / (W S_f),
                                 * among slips ten times steeper at their
                                 * start: 0 where the end is tangent to
                                 * theta_dot = 0 and grazes (monitor) */
    double min_release_margin;  /* smallest u'^2 / (2 |u''| W S_f) at a
                                 * release where |u| is concave (of a
                                 * stick not vanishingly short): the
                                 * excess of |u|'s maximum over W S_f, 0
                                 * where the release is tangent and
                                 * grazes (grazing monitor; INFINITY:
                                 * none) */
    int grazing;                /* an event on the way grazed */
} ss_return;

/* Section coordinates of an absolute state x at time t (theta_dot = 0). */
void ss_section_from_state(const ss_params *p, double t, const double x[4],
                           double xs[3]);

/* One return from section state x.  DP (3x3 row-major, may be NULL)
 * receives the analytic Jacobian.  max_period bounds the search: SS_NEVER
 * or SS_HORIZON when no stick onset follows (the motion converges to steady
 * rotation or takes longer).  Resets pw's trajectory. */
int ss_return_map(ss_piecewise *pw, const double x[3], double max_period,
                  ss_return *r, double DP[9], ss_error *err);

/* The same return with the stick's margin 1 - |u| / (W S_f) as well, at
 * every extremum of u, located as the roots of u' by the event locator.
 * (Both maps locate theta_dot's extrema in slip, the largest and the dips,
 * as the roots of theta''; only off the modal basis, near a double root of
 * eq. (19), are they sampled, 64 times a slip, and the monitored map
 * refines those samples, 16 a period, by a minimiser.) */
int ss_return_map_monitored(ss_piecewise *pw, const double x[3],
                            double max_period, ss_return *r, ss_error *err);

/* A phase sequence as text, e.g. "stick slip+" (buf of n bytes; whole
 * in SS_SEQ_TEXT_MAX). */
const char *ss_sequence_text(const ss_return *r, char *buf, size_t n);

#ifdef __cplusplus
}
#endif
#endif
