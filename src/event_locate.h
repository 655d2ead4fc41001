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

/* The event function in quadruple precision where the phase has one
 * (phase_quad.c): g at s rounded to double, its rounding bound in *tau,
 * g', g'', g''', g'''' there (from quad, rounded) in dg. */
typedef double (*event_hi_fn)(const void *ctx, double s, double dg[4],
                              double *tau);
typedef struct event_fns {
    event_eval_fn f;
    event_hi_fn hi; /* NULL: none (near-tangent crossings then grazing) */
} event_fns;

/* The locator (event_locate.c): its options and its own counters. */
typedef struct locate_opts {
    double rtol;       /* time tolerance, relative to |t0| + s */
    double graze_rtol; /* a crossing not placed to this (relative, by
                        * rounding over its slope) is flagged grazing */
    int max_safe_steps, max_polish_iters, max_brent_iters;
    int max_refine_iters; /* Newton steps on the quad-precision local
                           * cubic at a near tangency */
} locate_opts;
typedef struct locate_counters {
    unsigned long evals, hi_evals; /* event-function evaluations */
    unsigned long safe_steps;      /* root-free steps */
    unsigned long polishes, polish_iters, brent_iters;
    unsigned long refines; /* near-tangent roots refined in quad */
    unsigned long grazing; /* roots flagged grazing */
} locate_counters;
typedef struct locator {
    locate_opts opts;
    locate_counters n;
} locator;
/* Default options (graze_rtol 1e-12) with time tolerance rtol; counters 0. */
void ss__locator_init(locator *L, double rtol);
/* Its counters added into a phase solver's public statistics. */
void ss__locator_add_stats(const locator *L, ss_piecewise_stats *stats);
/* The first root of sigma g from s_start (v0: the value there, or NULL)
 * up to s_max; SS_OK with res->found, SS_HORIZON, or a failure. */
int ss__locate(locator *L, const event_fns *ev, const void *ctx, int sigma,
               double s_start, const event_value *v0, double s_max,
               double t0, locate_result *res, ss_error *err);
/* A phase's event function in quad precision from its start y0
 * (deviations): kind SS_STICK (side +1: W S_f - u, -1: W S_f + u) or a
 * slip (theta_dot). */
double ss__phase_event_quad(const ss_params *p, int kind, int side,
                            const double y0[4], double s, double dg[4],
                            double *tau);

/* The same with a default locator, its counters into stats (tests). */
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
