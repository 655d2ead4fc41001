/* stickslip/smooth_bvp.h: the smooth model's cycles by collocation
 * (stickslip/bvp.h) in the rotating frame y = (p, p', q, q') of
 * stickslip/smooth.h: the vector field for the BVP solver, the first
 * cycle (from the attractor, by integration, or at a Hopf point, from the
 * critical mode), and the description of an orbit in ss_cont_point form
 * (max theta_dot, quasi-stick time, phase sequence from the section
 * theta_dot = Omega_0 crossed upward, the section state x = (p, p', q)
 * there, as the shooting solver's).
 */
#ifndef STICKSLIP_SMOOTH_BVP_H
#define STICKSLIP_SMOOTH_BVP_H

#include "bvp.h"
#include "smooth_cycles.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ss_smooth_bvp_ctx {
    ss_params base;
    int index;            /* the parameter that is mu */
    double eps_stick;     /* quasi-stick threshold (resolved) */
} ss_smooth_bvp_ctx;

/* The system and hooks in parameter `name` (mu = that parameter). */
int ss_smooth_bvp_init(ss_bvp_system *sys, ss_bvp_hooks *hk,
                       ss_smooth_bvp_ctx *ctx, const ss_params *p,
                       const char *name, double eps_stick, ss_error *err);

/* Describe orbit o (pt's max_theta_dot, stick_duration, sequence, x). */
int ss_smooth_bvp_describe(void *ctx, const ss_bvp_orbit *o,
                           ss_cont_point *pt, ss_error *err);

/* The attracting cycle from the absolute state x0: t_skip seconds of
 * transient (rk8pd, rtol/atol on y; 0: 1e-10), one period sampled onto the
 * mesh, Newton, the mesh adapted twice.  o is allocated (bo's NTST, NCOL).
 * SS_NEVER, naming the steady rotation, when the motion settles into it. */
int ss_smooth_bvp_from_attractor(const ss_bvp_system *sys,
                                 const ss_bvp_opts *bo, double rtol,
                                 double atol, const double x0[4],
                                 double t_skip, ss_bvp_orbit *o,
                                 ss_error *err);

/* At the Hopf point h: o the equilibrium with T = 2 pi / omega, tan the
 * critical mode Re(v e^{2 pi i t}) (both allocated). */
int ss_smooth_bvp_hopf_start(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                             const ss_smooth_hopf *h, ss_bvp_orbit *o,
                             ss_bvp_orbit *tan, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
