/* cycle_impl.h: private pieces shared by the continuation codes
 * (continuation.c, curve2.c, opmap.c). */
#ifndef SS_CYCLE_IMPL_H
#define SS_CYCLE_IMPL_H

#include "stickslip/stickslip.h"

#define SS__BORDER_MAX 6    /* largest bordered system: curve2's n + 2 */

/* Solve the bordered system [J; b^T] y = rhs, J (m - 1) x m row-major,
 * m <= SS__BORDER_MAX (LAPACK dgesv); SS_EDOMAIN when singular. */
int ss__bordered_solve(int m, const double *J, const double *b, double *rhs);

/* Unit null vector T of J ((m - 1) x m) on the side of Tprev. */
int ss__null_tangent(int m, const double *J, const double *Tprev, double *T);

/* The section map in `name` and the cycle through a start state x0 (a
 * state on it at t = 0, as ss_opmap_point.start): the piecewise cycle by
 * the model's cycle through x0 (its through hook: the piecewise one by
 * Newton from x0 as a stick onset, the smooth one by Newton from x0's
 * first crossing of the section); an exact map's bound (the piecewise
 * one's) raised to ten of its periods, the smooth map's left at its
 * default.
 * cs must stay where it is while cs->ctx.map is used. */
typedef struct ss__cycle_start {
    ss_cycle_ctx ctx;         /* ctx.map: the section map */
    double x[3];
} ss__cycle_start;

int ss__cycle_start_init(ss__cycle_start *cs, const ss_params *q,
                         const ss_cycle_model *m, ss_rule rule,
                         const char *name, const double x0[4],
                         ss_error *err);

/* The collocation entry's own pieces (cycle_collocation.c). */
int ss__colloc_from_attractor(const ss_params *p, const ss_cycle_model_opts *o,
                              const double x0[4], ss_cycle *c, ss_error *err);
int ss__colloc_continue(const ss_params *p, const ss_cycle_model_opts *o,
                        const char *name, const double x0[4], int hopf,
                        const ss_cont_opts *co, ss_cont_result *res,
                        ss_error *err);
int ss__colloc_resume(const ss_params *p, const ss_cycle_model_opts *o,
                      const char *name, const ss_cycle_restart *r,
                      const ss_cont_opts *co, ss_cont_result *res,
                      ss_error *err);

#endif
