/* smooth_bvp_stiff.h: the first cycle of a stiff smooth model for the
 * collocation (smooth_bvp.c), where the section map's rk8pd stops at its
 * stability limit (SS_EMAXITER): the attractor by the simulation's auto
 * stepper, one period by bsimp (smooth_bvp_stiff.c). */
#ifndef SS_SMOOTH_BVP_STIFF_H
#define SS_SMOOTH_BVP_STIFF_H

#include "stickslip/smooth_bvp.h"

#define SS_STIFF_TOL 1e-10            /* rtol = atol on y */
#define SS_STIFF_MAX_STEPS 2000000UL  /* the simulation's, and one period's */
#define SS_STIFF_MAX_RETURNS 400      /* section crossings simulated */
#define SS_STIFF_HORIZON 1e9          /* s */
#define SS_STIFF_REPEAT 1e-8          /* returns repeating: converged */
#define SS_STIFF_REPEAT_LOOSE 1e-3    /* at the bound: Newton may start */

/* From the absolute state x0 at t = 0: simulate (ss_smooth_run, stepper
 * auto, SS_STIFF_TOL) until the upward crossings of theta_dot = Omega_0
 * after t_skip repeat (every `returns` crossings, 1 to 4), to
 * SS_STIFF_REPEAT relative, or to the bounds above.  y_sec: the last
 * crossing's rotating-frame state (q' = 0), T the time of `returns`
 * returns.  SS_NEVER when the crossings stop (steady rotation),
 * SS_EMAXITER when they do not repeat to SS_STIFF_REPEAT_LOOSE, or the
 * simulation's own failure; SS_EINTERRUPT when w stops it (every step). */
int ss__smooth_stiff_attractor(const ss_params *p, const double x0[4],
                               double t_skip, const ss_smooth_bvp_watch *w,
                               double y_sec[4], double *T, int *returns,
                               ss_error *err);

/* The flow from y0 over [0, T] by bsimp (analytic Jacobian, SS_STIFF_TOL):
 * sampled at s T for s in [0, 1] increasing (ss__stiff_flow_sample, as
 * ss_bvp_orbit_sample wants; rewind to start again), and a mesh of ntst
 * intervals on [0, 1] equidistributing its accepted steps.  Watched by w
 * (NULL: not) before every sample and every step of the mesh's
 * integration: once it stops, sample returns 1 and mesh SS_EINTERRUPT,
 * and ss__stiff_flow_stopped says so.  new: NULL when out of memory or
 * stopped in the half period it integrates (then *stopped = 1, else 0). */
typedef struct ss__stiff_flow ss__stiff_flow;
ss__stiff_flow *ss__stiff_flow_new(const ss_params *p, const double y0[4],
                                   double T, const ss_smooth_bvp_watch *w,
                                   int *stopped);
void ss__stiff_flow_free(ss__stiff_flow *f);
void ss__stiff_flow_rewind(ss__stiff_flow *f);
int ss__stiff_flow_sample(double s, double *y, void *f);
int ss__stiff_flow_mesh(ss__stiff_flow *f, int ntst, double *mesh,
                        ss_error *err);
/* Non-zero once w stopped the flow (*t: where, in its time). */
int ss__stiff_flow_stopped(const ss__stiff_flow *f, double *t);

/* w's verdict at a flow's time t of t_max after `steps` steps: non-zero
 * (stop) once *w->stop is set or w->on_progress returns non-zero. */
int ss__watch_stops(const ss_smooth_bvp_watch *w, double t, double t_max,
                    unsigned long steps);

/* ss_bvp_hooks' predict for the smooth model (ctx: ss_smooth_bvp_ctx):
 * the cycle at mu from the stiff flow, sampled onto out's NTST (from's),
 * where the flow is stiff; SS_EDOMAIN where it is not (the secant
 * predicts), or the flow's named failure. */
int ss__smooth_stiff_predict(void *ctx, double mu, const ss_bvp_orbit *from,
                             ss_bvp_orbit *out, ss_error *err);

#endif
