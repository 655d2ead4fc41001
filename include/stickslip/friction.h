/* stickslip/friction.h: the two friction profiles of the paper.
 *
 * The piecewise profile (5) is multivalued at theta_dot = 0: there it is
 * u/W clipped to [-S_f, S_f].  The smooth profile (6) is
 *     F(theta_dot) = beta (tanh(theta_dot) + A theta_dot / (1 + B theta_dot^2)).
 */
#ifndef STICKSLIP_FRICTION_H
#define STICKSLIP_FRICTION_H

#include "params.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Eq. (5): C_f sgn(theta_dot) in slip; at theta_dot = 0, u/W clipped to
 * [-S_f, S_f] (u is the transmitted torque, eq. (4)). */
double ss_friction_piecewise(const ss_params *p, double theta_dot, double u);

/* Eq. (6) and its derivative with respect to theta_dot. */
double ss_friction_smooth(const ss_params *p, double theta_dot);
double ss_friction_smooth_deriv(const ss_params *p, double theta_dot);

#ifdef __cplusplus
}
#endif
#endif
