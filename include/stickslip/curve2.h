/* stickslip/curve2.h: two-parameter continuation of codimension-one points,
 * the curves that bound the regions of an operating map.
 *
 * Kinds of curve:
 *   fold     a cycle with a Floquet multiplier 1 (fold of cycles, where a
 *            stable and an unstable cycle meet): both models;
 *   grazing  a piecewise cycle whose slip phase comes to rest tangentially
 *            (theta_dot = 0 with theta_ddot = 0): the end of the piecewise
 *            cycle branch, beyond which the slip no longer returns to
 *            rest, and the edge of slip-stick existence;
 *   hopf     the smooth model's steady rotation with a pair of eigenvalues
 *            +- i omega (smooth model only).
 *
 * Defining systems, in the unknowns Z = (x, [s,] mu1, mu2) (x the cycle's
 * section state at stick onset, n = 3; none for hopf):
 *   fold     P(x; mu) - x = 0,  det(DP(x; mu) - I) = 0
 *   grazing  with s the slip phase's duration (n = 4): from x the stick
 *            releases (an event) into a slip that at time s is back at x
 *            with theta_dot = 0 and theta_ddot = 0 (imposed, not located:
 *            the event time of a grazing stick onset is not smooth, the
 *            imposed tangency is); the corrector halves a step that leaves
 *            the set where the stick releases into slip+
 *   hopf     max Re lambda(mu) = 0 over a complex pair of the linearisation
 *            (ss_smooth_leading_eigenvalue)
 * n + 1 equations in n + 2 unknowns: a curve, followed by pseudo-arclength
 * continuation (tangent = null vector of the Jacobian, Newton on the
 * defining system plus the arclength condition) in scaled parameters
 * (mu_i / |mu_i at the start|).  The Jacobian is the model's DP in the state
 * block and central differences elsewhere (one-sided where a side is not
 * valid).  A regular fold or Hopf point and a transversal grazing make the
 * extended system regular, so Newton converges quadratically on the curve.
 *
 * The curve is followed in both directions from the start until it leaves
 * the box, the corrector fails at the smallest step (a cusp, a change of
 * sequence, the end of the family), max_points, or the stop flag.
 */
#ifndef STICKSLIP_CURVE2_H
#define STICKSLIP_CURVE2_H

#include <signal.h>
#include <stddef.h>
#include "continuation.h"
#include "piecewise.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_curve_kind {
    SS_CURVE_FOLD = 0,
    SS_CURVE_GRAZING = 1,
    SS_CURVE_HOPF = 2
} ss_curve_kind;

const char *ss_curve_kind_name(ss_curve_kind k);   /* "fold", ... */
int ss_curve_kind_parse(const char *name, ss_curve_kind *k);

typedef struct ss_curve_point {
    double mu1, mu2;          /* the two parameters */
    double x[3];              /* cycle section state (fold, grazing) */
    double period;            /* cycle period; hopf: 2 pi / omega */
    double residual;          /* max-norm of the defining system */
    int branch;               /* -1, 0 (the start), +1: direction */
} ss_curve_point;

typedef struct ss_curve_opts {
    double box[4];            /* mu1 in [box0, box1], mu2 in [box2, box3] */
    int max_points;           /* per direction, default 200 */
    double h0, hmax;          /* scaled arclength steps (0: 0.01, 0.5) */
    volatile sig_atomic_t *stop;
    /* non-NULL: called with every point as it is accepted (a progress
     * line's news); a non-zero return stops with SS_EINTERRUPT */
    int (*on_point)(const struct ss_curve_point *q, void *ctx);
    void *cb_ctx;
} ss_curve_opts;

typedef struct ss_curve_result {
    ss_curve_point *points;   /* the curve in order: the -1 branch
                               * reversed, the start, the +1 branch */
    size_t npoints, cap;
    int stop_reason[2];       /* per direction (-1, +1): SS_OK (left the
                               * box), SS_HORIZON (max points),
                               * SS_EINTERRUPT, or the corrector's failure */
} ss_curve_result;

void ss_curve_result_free(ss_curve_result *res);

/* A point of the curve from a one-parameter search at the second
 * parameter's value in p:
 *   fold, grazing  the cycle through the state x0 (a start at t = 0 as in
 *                  ss_opmap_point.start; piecewise: any state from which the
 *                  cycle is reached after stick onsets) at name1 = from is
 *                  continued toward `to` (600 points at most) and the
 *                  special point of the kind number nth (0: the first)
 *                  is taken (*mu1, x[3]);
 *   hopf           the nth sign change of the leading real part between
 *                  from and to (40 sub-intervals), located (x0 unused).
 * SS_NEVER when there is no such point. */
int ss_curve_start(const ss_params *p, ss_model model, ss_rule rule,
                   ss_curve_kind kind, const char *name1, double from,
                   double to, const double x0[4], int nth, double *mu1,
                   double x[3], ss_error *err);

/* Follow the curve of `kind` in (name1, name2) through its point (mu1, x)
 * at name2 = its value in p. */
int ss_curve_continue(const ss_params *p, ss_model model, ss_rule rule,
                      ss_curve_kind kind, const char *name1,
                      const char *name2, double mu1, const double x[3],
                      const ss_curve_opts *opts, ss_curve_result *res,
                      ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
