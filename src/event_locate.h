/* event_locate.h: the event locator (event_locate.c): the first root of
 * a phase's event function, with the values it reads and the result it
 * gives. */
#ifndef SS_EVENT_LOCATE_H
#define SS_EVENT_LOCATE_H

#include "stickslip/stickslip.h"

/* The locator's rounding tolerance on an event function, SS_ROUNDING eps
 * times the scale of its terms (event_locate.c; the scan and the extrema's
 * walk, which hand it values, use the same). */
#define SS_ROUNDING 64.0

/* Locator interface: g and its first three derivatives at s (d3g = NaN:
 * not known), m2, m3, m4 >= sup |g''|, |g'''|, |g''''| on [s, inf)
 * (INFINITY: none known), and scale, the magnitude of the terms summed in
 * g (for the rounding tolerance). */
typedef struct event_value {
    double g, dg, d2g, d3g, m2, m3, m4, scale;
    double aux[4]; /* the evaluation's own use (slip, modal: e^{lambda s}
                    * - 1 of up to two modes, re re im im; stick: the
                    * state w, two of them) */
} event_value;
typedef void (*event_eval_fn)(const void *ctx, double s, event_value *v);

typedef struct locate_result {
    double s;       /* root (relative time); with SS_HORIZON the last
                     * point reached, root-free from the start to s_max */
    int found;      /* 1: root at s; 0: none up to s_max */
    int grazing;    /* 1: double root within rounding */
    double s_at;    /* found by the polish: the last evaluation's point,
                     * within the tolerance of s (else NaN) */
    event_value at; /* that evaluation */
} locate_result;

int ss__locate_first_root(event_eval_fn f, const void *ctx, int sigma,
                          double s_max, double t0, double rtol,
                          locate_result *res, ss_piecewise_stats *stats,
                          ss_error *err);
/* The same from s_start > 0, for a caller that has proven [0, s_start)
 * free of roots, G > 0 there. */
int ss__locate_first_root_from(event_eval_fn f, const void *ctx, int sigma,
                               double s_start, double s_max, double t0,
                               double rtol, locate_result *res,
                               ss_piecewise_stats *stats, ss_error *err);
/* The same with the value at s_start given (v0; NULL: evaluated): lower
 * bounds of G and G' there, the rest as f would give them. */
int ss__locate_first_root_at(event_eval_fn f, const void *ctx, int sigma,
                             double s_start, const event_value *v0,
                             double s_max, double t0, double rtol,
                             locate_result *res, ss_piecewise_stats *stats,
                             ss_error *err);

#endif
