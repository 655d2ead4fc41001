/* stickslip/smooth_bvp.h: the smooth model's cycles by collocation
 * (stickslip/bvp.h) in the rotating frame y = (p, p', q, q') of
 * stickslip/smooth.h: the vector field for the BVP solver, the first
 * cycle (from the attractor, by integration, or at a Hopf point, from the
 * critical mode), and the description of an orbit in ss_cont_point form
 * (max theta_dot, quasi-stick time, phase sequence from the section
 * theta_dot = Omega_0 crossed upward, the section state x = (p, p', q)
 * there, as the shooting solver's; in kappa_i's frame at kappa_i = 0 the
 * frame's (z1, z2, z3), z1 = a the held torque over -ki_ref).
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
    double ki_ref;        /* > 0: mu is kappa_i and the unknowns are the
                             frame z = (e p, p', e p + q - p, q'), e =
                             kappa_i / ki_ref (ki_ref = kappa_i at init),
                             finite as kappa_i -> 0; 0: z = y */
} ss_smooth_bvp_ctx;

/* The system and hooks in parameter `name` (mu = that parameter). */
int ss_smooth_bvp_init(ss_bvp_system *sys, ss_bvp_hooks *hk,
                       ss_smooth_bvp_ctx *ctx, const ss_params *p,
                       const char *name, double eps_stick, ss_error *err);

/* The frame's z at mu from the rotating frame's y (y itself unless
 * ctx->ki_ref > 0 and mu != ki_ref). */
void ss_smooth_bvp_to_frame(const ss_smooth_bvp_ctx *ctx, double mu,
                            const double y[4], double z[4]);

/* Describe orbit o (pt's max_theta_dot, stick_duration, sequence, x). */
int ss_smooth_bvp_describe(void *ctx, const ss_bvp_orbit *o,
                           ss_cont_point *pt, ss_error *err);

/* The attracting cycle from the absolute state x0: t_skip seconds of
 * transient (rk8pd, rtol/atol on y; 0: 1e-10), one period sampled onto the
 * mesh, Newton, the mesh adapted twice.  Stiff settings (rk8pd's transient
 * past its step budget at the creep's damping rate, or stopped by it):
 * the attractor by ss_smooth_run's auto stepper, one period from half a
 * period past the section by bsimp, the first mesh from bsimp's steps
 * (src/smooth_bvp_stiff.c).  o is allocated (bo's NTST, NCOL).
 * SS_NEVER, naming the steady rotation, when the motion settles into it. */
int ss_smooth_bvp_from_attractor(const ss_bvp_system *sys,
                                 const ss_bvp_opts *bo, double rtol,
                                 double atol, const double x0[4],
                                 double t_skip, ss_bvp_orbit *o,
                                 ss_error *err);

/* What a long start is watched by (the fields of ss_cycle_model_opts of
 * the same names; NULL: none): a stop flag, and a progress call with a
 * flow's time, its bound and its steps so far (the transient, the stiff
 * attractor search, the period's integration), whose non-zero return
 * stops as the flag does. */
typedef struct ss_smooth_bvp_watch {
    volatile sig_atomic_t *stop;
    int (*on_progress)(double t, double t_max, unsigned long steps,
                       void *ctx);
    void *progress_ctx;
} ss_smooth_bvp_watch;

/* ss_smooth_bvp_from_attractor watched by w (NULL: as that): SS_EINTERRUPT
 * once *w->stop is set or w->on_progress returns non-zero, checked at
 * every step of its flows (every sample of the period by rk8pd), between
 * the mesh rounds of the period's sampling and between Newton's passes
 * (not within one), err naming where it stopped; o is then not
 * allocated. */
int ss_smooth_bvp_from_attractor_watched(const ss_bvp_system *sys,
                                         const ss_bvp_opts *bo, double rtol,
                                         double atol, const double x0[4],
                                         double t_skip,
                                         const ss_smooth_bvp_watch *w,
                                         ss_bvp_orbit *o, ss_error *err);

/* The cycle through the section state xs = (p, p', q) at mu (a row of a
 * branch's table: theta_dot = Omega_0 crossed upward there): one return
 * of the flow from it integrated (rk8pd, 1e-10) for its period, that
 * period sampled onto a mesh adapted to it (in kappa_i's frame, put into
 * the frame), and, with solve, Newton at fixed mu as for the attractor's
 * cycle.  Without solve o is that sample, a guess: at a fold Newton at
 * fixed mu is singular, and the guess is corrected by the continuation
 * (ss_bvp_continue_restart).  o is allocated. */
int ss_smooth_bvp_through(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                          double mu, const double xs[3], int solve,
                          ss_bvp_orbit *o, ss_error *err);

/* At the Hopf point h: o the equilibrium with T = 2 pi / omega, tan the
 * critical mode Re(v e^{2 pi i t}) (both allocated). */
int ss_smooth_bvp_hopf_start(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                             const ss_smooth_hopf *h, ss_bvp_orbit *o,
                             ss_bvp_orbit *tan, ss_error *err);

/* In kappa_i's frame (ctx->ki_ref > 0): the cycle at kappa_i = 0 that
 * the branch ends on, from near (an orbit of the branch at small
 * kappa_i): the integrator holds the torque -ki_ref a (z1 = a), a the
 * root of the mean-speed condition int z2 = 0 (alpha's mean speed
 * Omega_0), the rest the cycle of the model at kappa_i = 0 and Omega_0'
 * = Omega_0 - ki_ref a / kappa_p.  o is allocated (mu = 0); mult: the
 * held torque's multiplier 1 (the drift) first, then the two
 * non-trivial ones. */
int ss_smooth_bvp_ki_zero(const ss_bvp_system *sys, const ss_bvp_opts *bo,
                          const ss_bvp_orbit *near, ss_bvp_orbit *o,
                          double mult_re[3], double mult_im[3],
                          ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
