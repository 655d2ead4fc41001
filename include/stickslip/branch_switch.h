/* stickslip/branch_switch.h: branch switching at a period doubling.
 *
 * At a period-doubling point (mu*, x*) of a branch of fixed points of a
 * section map P (continuation.h), DP has the multiplier -1 with eigenvector
 * v.  The doubled cycle (two returns per period) is a fixed point of P o P
 * that is not one of P; it bifurcates from x* along v: P o P has a
 * pitchfork there, its new fixed points x* +- eps v + O(eps^2) at
 * mu* + O(eps^2), on one side of mu* (the side where the cycle exists).
 *
 * ss_cycle_map_doubled wraps any section map (the piecewise model's, the
 * smooth model's) as P o P, with DP(P o P) = DP(P(x)) DP(x), the period,
 * stick time and sequence of both legs, its multipliers (the eigenvalues
 * of that product: the squares of none of P's, but the cycle's own) and
 * the smaller of the two legs' grazing monitors.
 *
 * ss_switch_period_doubling finds the first point of the doubled branch:
 * Newton on the bordered system
 *     P(P(x; mu); mu) - x = 0,   v . (x - x*) = eps,
 * in (x, mu) from (x* + eps v, mu*), with dF/dmu a central difference:
 * the corrector of a pseudo-arclength step along (v, 0) from the
 * bifurcation point, which the doubled branch leaves tangentially to v.
 * ss_continue_cycles then follows the doubled map from there, away from
 * mu* (toward the side the point lies on).
 */
#ifndef STICKSLIP_BRANCH_SWITCH_H
#define STICKSLIP_BRANCH_SWITCH_H

#include "continuation.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ss_doubled_ctx {
    ss_cycle_map base;        /* P, copied (its ctx must outlive the map) */
} ss_doubled_ctx;

/* twice = P o P of base (n as base's).  ctx must outlive twice. */
int ss_cycle_map_doubled(ss_cycle_map *twice, ss_doubled_ctx *ctx,
                         const ss_cycle_map *base, ss_error *err);

typedef struct ss_pd_switch {
    double mu, x[SS_CONT_NMAX];   /* a fixed point of P o P, not of P */
    double v[SS_CONT_NMAX];       /* unit eigenvector of DP(x*) at -1 */
    double multiplier;            /* that eigenvalue as computed */
    double eps;                   /* the amplitude along v */
    int side;                     /* +1: the doubled cycle lies above mu*,
                                   * -1 below */
    int iterations;
    double residual;              /* max |P(P(x)) - x| */
    double separation;            /* max |P(x) - x|: the two returns apart */
} ss_pd_switch;

/* From the period-doubling point (mu_pd, x_pd) of base's branch (as
 * ss_continue_cycles labels it), the first point of the doubled branch of
 * twice (ss_cycle_map_doubled of base).  eps <= 0: 1e-3 max(1, |x*|).
 * SS_EDOMAIN when DP(x*) has no real multiplier within 0.05 of -1,
 * SS_EMAXITER when Newton does not converge, SS_ENUMERIC when it falls
 * back onto the period-1 cycle. */
int ss_switch_period_doubling(const ss_cycle_map *base,
                              const ss_cycle_map *twice, double mu_pd,
                              const double *x_pd, double eps,
                              ss_pd_switch *sw, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
