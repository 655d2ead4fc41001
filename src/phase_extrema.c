/* phase_extrema.c: the extrema of a phase's function inside it, every
 * root of its slope located (the monitors of the return map): theta_dot in
 * slip, u in stick. */
#include <float.h>
#include <math.h>
#include "piecewise_impl.h"

/* A phase's function from s0 on, for the locator: the slope whose roots
 * are the function's extrema (stick: u', slip: theta''). */
typedef struct shift_ctx {
    const ss_piecewise *pw;
    double s0;
} shift_ctx;

/* Extrema at most, a guard against a phase that oscillates without end
 * (the monitor then reports what it has seen). */
#define EXTREMA_MAX 1000000

/* Every root of the slope f on [0, dur), in order: on(x, sigma, grazing),
 * sigma = +1 where the slope falls through 0 (a maximum of the function),
 * -1 where it rises (a minimum); grazing: a shoulder, a double root,
 * beyond which the slope keeps its sign. */
typedef void (*extremum_fn)(const ss_piecewise *pw, double x, int sigma,
                            int grazing, void *acc);

static void each_extremum(event_eval_fn f, shift_ctx *c, double dur,
                          extremum_fn on, void *acc)
{
    const ss_piecewise *pw = c->pw;
    locator L; /* (its own: the monitors' work is not the run's) */
    ss__locator_init(&L, 1e-15);
    const event_fns ev = {f, NULL};
    event_value v;
    f(c, 0, &v);
    /* the slope's sign just after the start */
    int sigma = v.g > 0 || (v.g == 0 && v.dg >= 0) ? 1 : -1;
    for (int n = 0; n < EXTREMA_MAX && c->s0 < dur; n++) {
        f(c, 0, &v);
        if (sigma * v.g < 0 && sigma * v.dg > 0) {
            /* just short of the root left behind (located to rounding):
             * a Newton step past it */
            c->s0 += 2 * fabs(v.g / v.dg) + 4 * DBL_EPSILON * c->s0;
            continue;
        }
        locate_result r;
        if (ss__locate(&L, &ev, c, sigma, 0, NULL, dur - c->s0,
                       pw->t0 + c->s0, &r, NULL)
                != SS_OK
            || !r.found)
            break; /* no extremum before dur (or a failure: none known) */
        double x = c->s0 + r.s;
        on(pw, x, sigma, r.grazing, acc);
        if (r.grazing) {
            /* the slope keeps its sign: on past the tangency's width,
             * where it is within rounding of 0 */
            c->s0 = x;
            f(c, 0, &v);
            double d = v.m2 > 0 ? sqrt(2 * SS_ROUNDING * DBL_EPSILON * v.scale
                                         / v.m2)
                                : 0;
            c->s0 = x + ss__fmax(d, 1e-12 * (pw->t0 + x + 1));
        } else {
            sigma = -sigma;
            c->s0 = x > c->s0 ? x : nextafter(c->s0, INFINITY);
        }
    }
}

/* sigma theta'' from s0 on, from ss__slip_event: g = theta''(s0 + s), g' =
 * theta''', g'' = theta'''' and the modal bounds of theta'''' and
 * theta^(5).  The terms of theta'' are those of theta_dot times |lambda|
 * at most: its rounding scale. */
static void slip_curvature(const void *ctx, double s, event_value *v)
{
    const shift_ctx *c = ctx;
    event_value t;
    ss__slip_event(c->pw, c->s0 + s, &t);
    v->g = t.dg;
    v->dg = t.d2g;
    v->d2g = t.d3g;
    v->d3g = NAN;
    /* (ss__slip_event's bounds on g''' and g'''' of g = theta_dot) */
    v->m2 = t.m3;
    v->m3 = t.m4;
    v->m4 = INFINITY;
    v->scale = t.scale * c->pw->slip.lam_max + fabs(c->pw->gt.dg0[0]);
}

typedef struct slip_acc {
    int k;          /* |theta_dot| = k theta_dot */
    double *maxv, *dip;
    double pending; /* a dip of |theta_dot|, until |theta_dot| rises */
} slip_acc;

static void slip_extremum(const ss_piecewise *pw, double x, int sigma,
                          int grazing, void *vacc)
{
    slip_acc *a = vacc;
    if (grazing)
        return; /* a shoulder: theta_dot goes on as it went */
    event_value t;
    ss__slip_event(pw, x, &t);
    if (sigma > 0) /* theta'' falls through 0: a maximum of theta_dot */
        *a->maxv = ss__fmax(*a->maxv, t.g);
    if (sigma == -a->k)
        a->pending = a->k * t.g;
    else if (a->pending == a->pending) {
        /* |theta_dot| rose again after the dip: the dip lies inside the
         * slip (not its end, tangent to theta_dot = 0) */
        *a->dip = ss__fmin(*a->dip, fabs(a->pending));
        a->pending = NAN;
    }
}

int ss__slip_extrema(const ss_piecewise *pw, double dur, double *maxv,
                     double *dip)
{
    const slip_basis *b = &pw->slip;
    if (!b->modal || pw->kind == SS_STICK)
        return 0;
    shift_ctx c = {pw, 0};
    slip_acc a = {pw->kind == SS_SLIP_POS ? 1 : -1, maxv, dip, NAN};
    each_extremum(slip_curvature, &c, dur, slip_extremum, &a);
    return 1;
}

/* sigma u' from s0 on: g = u'(s0 + s), g' = u'', g'' = u''', g''' = u''''
 * (ss__stick_torque's u''' bound, or the energy's, bounds g''). */
static void stick_slope(const void *ctx, double s, event_value *v)
{
    const shift_ctx *c = ctx;
    const ss_piecewise *pw = c->pw;
    double x = c->s0 + s, ec, es, e;
    event_value t;
    ss__stick_cs(&pw->stick, x, &ec, &es, &e);
    ss__stick_torque_cs(pw, x, ec, es, e, &t);
    v->g = t.dg;
    v->dg = t.d2g;
    v->d2g = t.d3g;
    v->d3g = ec * pw->torque_ec[4] + es * pw->torque_es[4];
    v->m2 = ss__fmin(t.m3, pw->m3_stick);
    v->m3 = t.m4;
    v->m4 = INFINITY;
    v->scale = fabs(pw->U1) + fabs(ec * pw->torque_ec[1])
               + fabs(es * pw->torque_es[1]);
}

/* sigma = +1: u' falls through 0, a maximum of u (a shoulder if grazing,
 * where u goes on rising); -1: a minimum.  The margin where |u| peaks. */
static void stick_extremum(const ss_piecewise *pw, double x, int sigma,
                           int grazing, void *vacc)
{
    (void)grazing;
    double *best = vacc;
    event_value t;
    ss__stick_torque(pw, x, &t);
    if (sigma * t.g > 0)
        *best = ss__fmin(*best, 1 - fabs(t.g) / (pw->p.W * pw->p.S_f));
}

double ss__stick_min_margin(const ss_piecewise *pw, double dur)
{
    double best = INFINITY;
    shift_ctx c = {pw, 0};
    each_extremum(stick_slope, &c, dur, stick_extremum, &best);
    return best;
}
