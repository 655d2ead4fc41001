/* stickslip/piecewise.h: the closed-form piecewise solution, paper sec. 3.
 *
 * A trajectory is a sequence of phases: slip+ (theta_dot > 0), slip-
 * (theta_dot < 0), both solved in closed form by eq. (18), and stick
 * (theta frozen), solved by eqs. (23)-(26).  Phases are joined at events:
 *   slip -> stick or slip -> reversed slip   at theta_dot = 0, eqs. (12)-(13)
 *   stick -> slip                           at |u| = W S_f, eq. (16) made
 *                                           two-sided (ERRATA item 4)
 * The rule deciding between stick and reversal at theta_dot = 0 is the
 * paper's |u| <= W C_f (SS_RULE_PAPER, eq. (13)) or the conventional static
 * rule |u| <= W S_f (SS_RULE_STATIC; ERRATA item 7).
 *
 * Event location never misses an event: every phase state is a constant or
 * linear part plus a linear homogeneous flow that does not increase an
 * energy norm, which bounds the event function's second derivative for all
 * later times; stepping by the root of the quadratic lower bound cannot pass
 * a root, and the quadratic upper bound brackets it with a proof that it is
 * simple.  The root is then polished inside that bracket by Halley's method
 * (the event function's first two derivatives are analytic), its last step
 * accepted once a proven bound on its error is below the event tolerance.
 * A root where the event function only touches zero is reported as grazing.
 *
 * Usage:
 *     ss_piecewise *pw = ss_piecewise_alloc(&params, SS_RULE_PAPER, &err);
 *     ss_piecewise_reset(pw, 0.0, x0, &err);
 *     while ((st = ss_piecewise_find_event(pw, t_end, &ev, &err)) == SS_OK) {
 *         ... sample ss_piecewise_state(pw, t, x) for t in [start, ev.t] ...
 *         if ((st = ss_piecewise_apply(pw, &ev, &err)) < 0) break;
 *     }
 * or ss_piecewise_run with a callback per phase.
 * States are x = (alpha, alpha_dot, theta, theta_dot).
 */
#ifndef STICKSLIP_PIECEWISE_H
#define STICKSLIP_PIECEWISE_H

#include <stddef.h>
#include "eig.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ss_phase_kind {
    SS_SLIP_NEG = -1,   /* SLP-, eq. (8) */
    SS_STICK = 0,       /* STK, eq. (9) */
    SS_SLIP_POS = 1     /* SLP+, eq. (7) */
} ss_phase_kind;

typedef enum ss_rule {
    SS_RULE_PAPER = 0,  /* stick at theta_dot = 0 iff |u| <= W C_f, eq. (13) */
    SS_RULE_STATIC = 1  /* stick at theta_dot = 0 iff |u| <= W S_f */
} ss_rule;

const char *ss_phase_name(ss_phase_kind kind);           /* "slip+" ... */
int ss_phase_parse(const char *name, ss_phase_kind *kind);
const char *ss_rule_name(ss_rule rule);                  /* "paper" ... */
int ss_rule_parse(const char *name, ss_rule *rule);

typedef struct ss_event {
    double t;               /* event time */
    ss_phase_kind from, to; /* phase ending and phase beginning at t */
    double u;               /* transmitted torque at t, eq. (4) */
    double x[4];            /* state at t; theta_dot is exactly 0 */
    int grazing;            /* 1 when the event function touched zero */
} ss_event;

typedef struct ss_piecewise_stats {
    unsigned long events;        /* transitions applied */
    unsigned long phases;        /* phases started */
    unsigned long g_evals;       /* event-function evaluations */
    unsigned long safe_steps;    /* root-free steps of the locator */
    unsigned long root_iters;    /* root-polishing (Newton) iterations */
    unsigned long scan_points;   /* points of the slips' root-free scans,
                                  * each a few products, not an evaluation */
} ss_piecewise_stats;

typedef struct ss_piecewise ss_piecewise;

ss_piecewise *ss_piecewise_alloc(const ss_params *p, ss_rule rule,
                                 ss_error *err);
void ss_piecewise_free(ss_piecewise *pw);                /* NULL is a no-op */
/* The same solver for other parameters, without a new allocation: the
 * eigen-structure and bases are rebuilt (nothing is redone when p equals
 * the solver's parameters bit for bit), the rule, event tolerance and
 * options are kept, and the state is the zero state as after
 * ss_piecewise_alloc.  On failure (p refused, or no closed form) the
 * solver keeps its previous parameters. */
int ss_piecewise_set_params(ss_piecewise *pw, const ss_params *p,
                            ss_error *err);

const ss_params *ss_piecewise_params(const ss_piecewise *pw);
const ss_slip_modes *ss_piecewise_modes(const ss_piecewise *pw);
ss_rule ss_piecewise_rule(const ss_piecewise *pw);

/* Relative tolerance of event times (default 1e-15, i.e. polished to about
 * 1e-14 relative); must lie in [1e-16, 1e-2]. */
int ss_piecewise_set_event_tol(ss_piecewise *pw, double rtol);

/* Start a trajectory at t0 in state x0.  theta_dot != 0 starts in slip of
 * its sign; theta_dot = 0 starts in slip in the direction of u when
 * |u| > W S_f and in stick otherwise (sec. 3.2, ERRATA item 5). */
int ss_piecewise_reset(ss_piecewise *pw, double t0, const double x0[4],
                       ss_error *err);

ss_phase_kind ss_piecewise_phase(const ss_piecewise *pw);
double ss_piecewise_phase_start(const ss_piecewise *pw);

/* State at time t of the current phase's closed form, t >= phase start.
 * Evaluated relative to the phase start.  Returns SS_ENUMERIC if the result
 * is not finite. */
int ss_piecewise_state(const ss_piecewise *pw, double t, double x[4]);

/* Transmitted torque u = k (alpha - theta) + beta_v (alpha' - theta'), (4). */
double ss_transmitted_torque(const ss_params *p, const double x[4]);

/* Locate the first event of the current phase after its start, not later
 * than t_max.  SS_OK: *ev holds it (the phase is not changed yet; sample it
 * first, then call ss_piecewise_apply).  SS_HORIZON: no event up to t_max.
 * SS_NEVER: the phase provably never ends (slip converging to steady
 * rotation).  Negative: failure, with a message in err. */
int ss_piecewise_find_event(ss_piecewise *pw, double t_max, ss_event *ev,
                            ss_error *err);

/* Begin the phase ev->to at ev->t from ev->x.  Returns SS_ECASCADE, with
 * time and state in err, when events pile up at one instant. */
int ss_piecewise_apply(ss_piecewise *pw, const ss_event *ev, ss_error *err);

/* Called once per phase, when its end is known: ev is the event that ends
 * it, or NULL when the phase reaches t_end.  t_stop is the phase's end time
 * (ev->t or t_end).  A non-zero return stops the run with that status. */
typedef int (*ss_phase_fn)(const ss_piecewise *pw, const ss_event *ev,
                           double t_stop, void *ctx);

/* Run from the current state to t_end, calling fn for every phase. */
int ss_piecewise_run(ss_piecewise *pw, double t_end, ss_phase_fn fn,
                     void *ctx, ss_error *err);

void ss_piecewise_get_stats(const ss_piecewise *pw, ss_piecewise_stats *s);

#ifdef __cplusplus
}
#endif
#endif
