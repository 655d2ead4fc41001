/* test_tangent.c: near-tangent events against high-precision arithmetic
 * (issue 23.6).
 *
 * A stick whose torque u peaks at W S_f (1 + eps) (or dips to -W S_f (1 +
 * eps)) and a slip+ (or slip-) whose theta_dot dips through 0 by a tiny
 * depth, from the state the phase solver holds: their first crossing is
 * placed by the closed form and checked against the same linear system
 * (eqs. (10), (11) with theta frozen or in slip) integrated by its Taylor
 * series in MPFR at 160 bits, independently of the closed form and its
 * locator.  The reference's root is Newton's on the local Taylor series at
 * the extremum (u' = 0, theta'' = 0), itself Newton's on the series.
 *
 * Asserted: an event not flagged grazing is within 1e-12 (relative) of the
 * reference time; the flag is set only where the overshoot is within the
 * double rounding of the event function (GRAZE_REL of the surface), so it
 * cannot hide a crossing that is transversal beyond rounding; where the
 * extremum does not reach the surface there is no event at it, unless
 * one flagged grazing within that rounding.  The worst error by decade of
 * the overshoot is printed (TANGENT_VERBOSE=1: every case).  Main's
 * locator, before the quad refinement, fails both tests (5e-10 at 1e-13;
 * 1.1e-11 at 1e-10).  And the locator alone, on a near-tangent quadratic
 * with injected rounding noise, without a quad evaluation, with one and
 * with one that fails: a root unflagged is always within 1e-12.
 *
 * Public API (stickslip.h): near_tangent_releases, near_tangent_slip_ends.
 * Internal (event_locate.h): flag_consistent_with_bound, which drives the
 * locator itself (ss__locate) on an event function of its own. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <mpfr.h>
#include "stickslip/stickslip.h"
#include "event_locate.h" /* (the locator itself, for its flag) */

#define PREC 160
#define TERMS 32 /* steps of |M h| <= 1/4: (1/4)^32 / 32! < 2^-180 */
#define NMAX 4

/* ---- the linear system in MPFR ---------------------------------------- */

/* y' = M y + c0 + c1 t, n = 2 (stick: alpha, alpha') or 4 (slip+: alpha,
 * alpha', theta, theta'); the event functional l y + l0. */
typedef struct lsys {
    int n;
    mpfr_t M[NMAX][NMAX], c0[NMAX], c1[NMAX], l[NMAX], l0;
    double h; /* integration step: 1 / (4 |M|_inf) */
} lsys;

/* The Taylor coefficients at tc of the solution through y there, and of
 * the event functional: a[k] = l co[k] (+ l0 at k = 0). */
typedef struct expansion {
    mpfr_t tc, y[NMAX], co[TERMS][NMAX], a[TERMS];
} expansion;

static mpfr_t T1, T2; /* scratch */

static void sys_init(lsys *s, int n)
{
    s->n = n;
    for (int i = 0; i < NMAX; i++) {
        for (int j = 0; j < NMAX; j++)
            mpfr_init2(s->M[i][j], PREC), mpfr_set_zero(s->M[i][j], 1);
        mpfr_init2(s->c0[i], PREC), mpfr_set_zero(s->c0[i], 1);
        mpfr_init2(s->c1[i], PREC), mpfr_set_zero(s->c1[i], 1);
        mpfr_init2(s->l[i], PREC), mpfr_set_zero(s->l[i], 1);
    }
    mpfr_init2(s->l0, PREC), mpfr_set_zero(s->l0, 1);
}

static void sys_clear(lsys *s)
{
    for (int i = 0; i < NMAX; i++) {
        for (int j = 0; j < NMAX; j++)
            mpfr_clear(s->M[i][j]);
        mpfr_clear(s->c0[i]);
        mpfr_clear(s->c1[i]);
        mpfr_clear(s->l[i]);
    }
    mpfr_clear(s->l0);
}

/* x = a / b for doubles a, b, exactly rounded at PREC. */
static void set_ratio(mpfr_t x, double a, double b)
{
    mpfr_set_d(T1, a, MPFR_RNDN);
    mpfr_div_d(x, T1, b, MPFR_RNDN);
}

static void sys_step(lsys *s)
{
    double nm = 0;
    for (int i = 0; i < s->n; i++) {
        double r = 0;
        for (int j = 0; j < s->n; j++)
            r += fabs(mpfr_get_d(s->M[i][j], MPFR_RNDN));
        nm = fmax(nm, r);
    }
    s->h = 1 / (4 * (nm + 1));
}

/* Stick, theta frozen at 0: J_T alpha'' = -kappa_p (alpha' - Omega_0)
 * - kappa_i (alpha - Omega_0 t) - u, u = k alpha + beta_v alpha'; event
 * side u - W S_f (the product exact; side -1: the release at -W S_f). */
static void stick_sys(lsys *s, const ss_params *p, int side)
{
    sys_init(s, 2);
    mpfr_set_ui(s->M[0][1], 1, MPFR_RNDN);
    mpfr_set_d(T2, p->kappa_i, MPFR_RNDN);
    mpfr_add_d(T2, T2, p->k, MPFR_RNDN);
    mpfr_div_d(s->M[1][0], T2, -p->J_T, MPFR_RNDN);
    mpfr_set_d(T2, p->kappa_p, MPFR_RNDN);
    mpfr_add_d(T2, T2, p->beta_v, MPFR_RNDN);
    mpfr_div_d(s->M[1][1], T2, -p->J_T, MPFR_RNDN);
    mpfr_set_d(T2, p->kappa_p, MPFR_RNDN);
    mpfr_mul_d(T2, T2, p->Omega_0, MPFR_RNDN);
    mpfr_div_d(s->c0[1], T2, p->J_T, MPFR_RNDN);
    mpfr_set_d(T2, p->kappa_i, MPFR_RNDN);
    mpfr_mul_d(T2, T2, p->Omega_0, MPFR_RNDN);
    mpfr_div_d(s->c1[1], T2, p->J_T, MPFR_RNDN);
    mpfr_set_d(s->l[0], side * p->k, MPFR_RNDN);
    mpfr_set_d(s->l[1], side * p->beta_v, MPFR_RNDN);
    sys_step(s);
}

static void set_release(lsys *s, const ss_params *p)
{
    mpfr_set_d(s->l0, p->W, MPFR_RNDN);
    mpfr_mul_d(s->l0, s->l0, -p->S_f, MPFR_RNDN);
}

/* Slip (sigma = +1, -1): the stick's drive with u = k (alpha - theta) +
 * beta_v (alpha' - theta'), J_B theta'' = u - sigma W C_f; event sigma
 * theta_dot. */
static void slip_sys(lsys *s, const ss_params *p, int sigma)
{
    sys_init(s, 4);
    const double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    mpfr_set_ui(s->M[0][1], 1, MPFR_RNDN);
    mpfr_set_ui(s->M[2][3], 1, MPFR_RNDN);
    mpfr_set_d(T2, p->kappa_i, MPFR_RNDN);
    mpfr_add_d(T2, T2, k, MPFR_RNDN);
    mpfr_div_d(s->M[1][0], T2, -JT, MPFR_RNDN);
    mpfr_set_d(T2, p->kappa_p, MPFR_RNDN);
    mpfr_add_d(T2, T2, bv, MPFR_RNDN);
    mpfr_div_d(s->M[1][1], T2, -JT, MPFR_RNDN);
    set_ratio(s->M[1][2], k, JT);
    set_ratio(s->M[1][3], bv, JT);
    set_ratio(s->M[3][0], k, JB);
    set_ratio(s->M[3][1], bv, JB);
    set_ratio(s->M[3][2], -k, JB);
    set_ratio(s->M[3][3], -bv, JB);
    mpfr_set_d(T2, p->kappa_p, MPFR_RNDN);
    mpfr_mul_d(T2, T2, p->Omega_0, MPFR_RNDN);
    mpfr_div_d(s->c0[1], T2, JT, MPFR_RNDN);
    mpfr_set_d(T2, p->kappa_i, MPFR_RNDN);
    mpfr_mul_d(T2, T2, p->Omega_0, MPFR_RNDN);
    mpfr_div_d(s->c1[1], T2, JT, MPFR_RNDN);
    mpfr_set_d(T2, p->W, MPFR_RNDN);
    mpfr_mul_d(T2, T2, -sigma * p->C_f, MPFR_RNDN);
    mpfr_div_d(s->c0[3], T2, JB, MPFR_RNDN);
    mpfr_set_si(s->l[3], sigma, MPFR_RNDN);
    sys_step(s);
}

static void exp_init(expansion *e)
{
    mpfr_init2(e->tc, PREC);
    for (int i = 0; i < NMAX; i++)
        mpfr_init2(e->y[i], PREC);
    for (int k = 0; k < TERMS; k++) {
        mpfr_init2(e->a[k], PREC);
        for (int i = 0; i < NMAX; i++)
            mpfr_init2(e->co[k][i], PREC);
    }
}

static void exp_clear(expansion *e)
{
    mpfr_clear(e->tc);
    for (int i = 0; i < NMAX; i++)
        mpfr_clear(e->y[i]);
    for (int k = 0; k < TERMS; k++) {
        mpfr_clear(e->a[k]);
        for (int i = 0; i < NMAX; i++)
            mpfr_clear(e->co[k][i]);
    }
}

/* The coefficients at e->tc from e->y. */
static void expand(const lsys *s, expansion *e)
{
    for (int i = 0; i < s->n; i++)
        mpfr_set(e->co[0][i], e->y[i], MPFR_RNDN);
    for (int k = 0; k + 1 < TERMS; k++)
        for (int i = 0; i < s->n; i++) {
            mpfr_set_zero(T1, 1);
            for (int j = 0; j < s->n; j++)
                if (!mpfr_zero_p(s->M[i][j])) {
                    mpfr_mul(T2, s->M[i][j], e->co[k][j], MPFR_RNDN);
                    mpfr_add(T1, T1, T2, MPFR_RNDN);
                }
            if (k == 0) {
                mpfr_mul(T2, s->c1[i], e->tc, MPFR_RNDN);
                mpfr_add(T1, T1, T2, MPFR_RNDN);
                mpfr_add(T1, T1, s->c0[i], MPFR_RNDN);
            } else if (k == 1)
                mpfr_add(T1, T1, s->c1[i], MPFR_RNDN);
            mpfr_div_ui(e->co[k + 1][i], T1, k + 1, MPFR_RNDN);
        }
    for (int k = 0; k < TERMS; k++) {
        mpfr_set_zero(e->a[k], 1);
        for (int i = 0; i < s->n; i++) {
            mpfr_mul(T2, s->l[i], e->co[k][i], MPFR_RNDN);
            mpfr_add(e->a[k], e->a[k], T2, MPFR_RNDN);
        }
    }
    mpfr_add(e->a[0], e->a[0], s->l0, MPFR_RNDN);
}

/* The event functional's d-th derivative (d = 0..2) at tc + h. */
static void eval_d(const expansion *e, int d, const mpfr_t h, mpfr_t out)
{
    mpfr_set_zero(out, 1);
    for (int k = TERMS - 1; k >= d; k--) {
        mpfr_mul(out, out, h, MPFR_RNDN);
        unsigned long f = 1;
        for (int j = 0; j < d; j++)
            f *= (unsigned long)(k - j);
        mpfr_mul_ui(T2, e->a[k], f, MPFR_RNDN);
        mpfr_add(out, out, T2, MPFR_RNDN);
    }
}

/* The state at tc + h into y (moves the expansion's point). */
static void advance(const lsys *s, expansion *e, const mpfr_t h)
{
    for (int i = 0; i < s->n; i++) {
        mpfr_set_zero(T1, 1);
        for (int k = TERMS - 1; k >= 0; k--) {
            mpfr_mul(T1, T1, h, MPFR_RNDN);
            mpfr_add(T1, T1, e->co[k][i], MPFR_RNDN);
        }
        mpfr_set(e->y[i], T1, MPFR_RNDN);
    }
    mpfr_add(e->tc, e->tc, h, MPFR_RNDN);
    expand(s, e);
}

/* Newton on the d-th derivative (d = 0: the functional, 1: its slope)
 * from tc + h, in the series at tc; 1 if converged. */
static int newton(const expansion *e, int d, mpfr_t h)
{
    mpfr_t f, df;
    mpfr_init2(f, PREC);
    mpfr_init2(df, PREC);
    int ok = 0;
    for (int it = 0; it < 100 && !ok; it++) {
        eval_d(e, d, h, f);
        eval_d(e, d + 1, h, df);
        mpfr_div(f, f, df, MPFR_RNDN);
        mpfr_sub(h, h, f, MPFR_RNDN);
        ok = mpfr_zero_p(f) || mpfr_get_exp(f) < -PREC + 20;
    }
    mpfr_clears(f, df, (mpfr_ptr)0);
    return ok;
}

/* The reference root tc + h of the expansion, h by Newton from h0 (in
 * *tref), and the relative error of the located time t against it. */
static double root_error(const expansion *e, double h0, double t,
                         double *tref)
{
    mpfr_t h, v;
    mpfr_inits2(PREC, h, v, (mpfr_ptr)0);
    mpfr_set_d(h, h0, MPFR_RNDN);
    assert_true(newton(e, 0, h));
    mpfr_add(v, e->tc, h, MPFR_RNDN);
    *tref = mpfr_get_d(v, MPFR_RNDN);
    mpfr_set_d(h, t, MPFR_RNDN);
    mpfr_sub(h, h, v, MPFR_RNDN);
    double err = fabs(mpfr_get_d(h, MPFR_RNDN)) / *tref;
    mpfr_clears(h, v, (mpfr_ptr)0);
    return err;
}

/* The state the phase solver holds for the absolute x at t = 0: it works
 * in deviations from the rotating frame (piecewise_impl.h), the rates
 * alpha' - Omega_0 and theta' - Omega_0 rounded to double once, at the
 * reset; the reference starts from that state exactly (a slip- state's
 * theta' - Omega_0 ~ -2 Omega_0 is not exact, and near a tangency its
 * rounding alone moves the root by 1e-10). */
static void held_state(const double *x, int n, double W0, mpfr_t *y)
{
    for (int i = 0; i < n; i++)
        if (i % 2) {
            mpfr_set_d(y[i], x[i] - W0, MPFR_RNDN);
            mpfr_add_d(y[i], y[i], W0, MPFR_RNDN);
        } else
            mpfr_set_d(y[i], x[i], MPFR_RNDN);
}

/* Integrate from t = 0, state x (n components, as the phase solver holds
 * it), to the first extremum of the functional (its slope changing sign
 * from sgn to -sgn) before t_max: e is then expanded at the extremum.  1
 * if found. */
static int to_extremum(const lsys *s, const double *x, double W0, int sgn,
                       double t_max, expansion *e)
{
    mpfr_t h, v;
    mpfr_inits2(PREC, h, v, (mpfr_ptr)0);
    mpfr_set_zero(e->tc, 1);
    held_state(x, s->n, W0, e->y);
    expand(s, e);
    int found = 0;
    while (mpfr_get_d(e->tc, MPFR_RNDN) < t_max) {
        mpfr_set_d(h, s->h, MPFR_RNDN);
        eval_d(e, 1, h, v);
        if (sgn * mpfr_sgn(v) < 0) {
            mpfr_set_d(h, s->h / 2, MPFR_RNDN);
            found = newton(e, 1, h);
            if (found)
                advance(s, e, h);
            break;
        }
        advance(s, e, h);
    }
    mpfr_clears(h, v, (mpfr_ptr)0);
    return found;
}

/* ---- near-tangent releases --------------------------------------------- */

static int verbose(void)
{
    const char *v = getenv("TANGENT_VERBOSE");
    return v && *v && strcmp(v, "0") != 0;
}

#define DECADES 18 /* overshoots 1e-5 .. 1e-17 and below, by decade */
typedef struct tally {
    double worst[DECADES];
    int n[DECADES], ngraz[DECADES];
    int bad;
} tally;

static int decade(double ep)
{
    int d = ep > 0 ? (int)floor(-log10(ep)) : DECADES - 1;
    return d < 0 ? 0 : d >= DECADES ? DECADES - 1 : d;
}

static void tally_print(const char *what, const tally *t)
{
    printf("# %s: worst |t - t_ref| / t_ref by overshoot decade (not "
           "grazing; grazing count)\n", what);
    for (int d = 0; d < DECADES; d++)
        if (t->n[d])
            printf("#   1e-%02d..1e-%02d: %9.2e  (%d, %d grazing)\n", d + 1,
                   d, t->worst[d], t->n[d], t->ngraz[d]);
}

/* The grazing flag is allowed only where the overshoot is within the
 * double rounding of the event function: the locator's tolerance, 64 eps
 * of the scale of its terms, which is within 8 times the surface's value
 * (W S_f, Omega_0) in these cases. */
#define GRAZE_REL (8 * 64 * DBL_EPSILON)

/* One located event in decade dc of overshoot rel: a grazing one is
 * allowed within GRAZE_REL of the surface, any other must be within
 * 1e-12 of the reference time (err_t, relative); counted, and whether it
 * passes returned. */
static int tally_event(tally *ta, int dc, int grazing, double rel,
                       double err_t)
{
    int ok;
    ta->n[dc]++;
    if (grazing) {
        ta->ngraz[dc]++;
        ok = rel <= GRAZE_REL;
    } else {
        ta->worst[dc] = fmax(ta->worst[dc], err_t);
        ok = err_t <= 1e-12;
    }
    ta->bad += !ok;
    return ok;
}

typedef struct stick_set {
    const char *name;
    ss_params p;
    double v0; /* alpha' at the stick's start (theta' = 0) */
    int side;  /* +1: u peaks at W S_f; -1: its minimum at -W S_f */
} stick_set;

static ss_params slipstick(void)
{
    ss_params p;
    ss_params_default(&p);
    p.kappa_p = 50.0;
    p.kappa_i = 750.0;
    return p;
}

static void one_stick_set(const stick_set *c, tally *ta)
{
    lsys s;
    expansion e;
    stick_sys(&s, &c->p, c->side);
    exp_init(&e);
    const double x0[4] = {0, c->v0, 0, 0};
    /* a maximum of side u */
    assert_true(to_extremum(&s, x0, c->p.Omega_0, 1, 100, &e));
    mpfr_t h, v, d2;
    mpfr_inits2(PREC, h, v, d2, (mpfr_ptr)0);
    mpfr_set_zero(h, 1);
    eval_d(&e, 0, h, v);
    double upk = mpfr_get_d(v, MPFR_RNDN); /* side u there (l0 = 0 yet) */
    double tpk = mpfr_get_d(e.tc, MPFR_RNDN);
    eval_d(&e, 2, h, d2);
    double c2 = -mpfr_get_d(d2, MPFR_RNDN); /* |u''| at the extremum */
    if (verbose())
        printf("%s: extremum %.17g of side u at t = %.17g\n", c->name, upk,
               tpk);
    for (int k = 0; k < 80; k++) {
        /* overshoots 1e-5 .. 1e-17 of the peak, log-spaced, then 0 and
         * -1e-13 (no release there) */
        double ep = k < 78 ? pow(10, -5 - 12.0 * k / 77) : k == 78 ? 0
                                                                   : -1e-13;
        ss_params q = c->p;
        q.S_f = upk * (1 - ep) / q.W;
        set_release(&s, &q);
        expand(&s, &e);
        mpfr_set_zero(h, 1);
        eval_d(&e, 0, h, v); /* the exact peak's overshoot, u_pk - W S_f */
        double over = mpfr_get_d(v, MPFR_RNDN), ws = q.W * q.S_f;
        ss_piecewise *pw = ss_piecewise_alloc(&q, SS_RULE_PAPER, NULL);
        assert_non_null(pw);
        assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
        ss_event ev;
        ss_error err = {0, ""};
        int st = ss_piecewise_find_event(pw, tpk + 100, &ev, &err);
        ss_piecewise_free(pw);
        assert_int_equal(st, SS_OK);
        double rel = over / ws;
        int dc = decade(rel);
        /* rounding of u: its terms reach about |u| (scale); the crossing
         * slope sqrt(2 |u''| over) */
        double slope = over > 0 ? sqrt(2 * c2 * over) : 0;
        double need = 64 * LDBL_EPSILON * 4 * ws / (1e-12 * tpk);
        if (over <= 0) {
            /* no crossing at the peak: a later event, or one grazing at
             * the peak itself (tangent within rounding) */
            int ok = ev.t > tpk + 1e-3 || (ev.grazing
                                           && -over <= 1e-15 * ws);
            ta->bad += !ok;
            if (!ok || verbose())
                printf("%s %s: overshoot %.3g: event at %.17g (peak %.17g)"
                       "%s\n", ok ? "  " : "BAD", c->name, rel, ev.t, tpk,
                       ev.grazing ? ", grazing" : "");
            continue;
        }
        /* the reference root before the peak */
        double tref, err_t = root_error(&e, -sqrt(2 * over / c2), ev.t,
                                        &tref);
        int ok = tally_event(ta, dc, ev.grazing, rel, err_t);
        if (!ok || verbose())
            printf("%s %s: overshoot %.3g: t %.17g, ref %.17g, rel err "
                   "%.3g%s (slope %.3g, rounding bound's %.3g)\n",
                   ok ? "  " : "BAD", c->name, rel, ev.t, tref, err_t,
                   ev.grazing ? ", grazing" : "", slope, need);
    }
    mpfr_clears(h, v, d2, (mpfr_ptr)0);
    exp_clear(&e);
    sys_clear(&s);
}

static void near_tangent_releases(void **state)
{
    (void)state;
    stick_set sets[5];
    sets[0] = (stick_set){"slip-stick, alpha' 20", slipstick(), 20, 1};
    sets[1] = (stick_set){"slip-stick, alpha' 30", slipstick(), 30, 1};
    sets[2] = (stick_set){"slip-stick, beta_v 20", slipstick(), 25, 1};
    sets[2].p.beta_v = 20;
    sets[3] = (stick_set){"stiff string k 3000", slipstick(), 20, 1};
    sets[3].p.k = 3000;
    sets[4] = (stick_set){"slip-stick, alpha' -60 (to -W S_f)", slipstick(),
                          -60, -1};
    tally ta;
    memset(&ta, 0, sizeof ta);
    for (int i = 0; i < 5; i++)
        one_stick_set(&sets[i], &ta);
    tally_print("near-tangent releases", &ta);
    assert_int_equal(ta.bad, 0);
}

/* ---- near-tangent slip ends -------------------------------------------- */

/* Integrate e (at tc, state y) to t by steps of at most s->h, either way. */
static void integrate_to(const lsys *s, expansion *e, double t)
{
    mpfr_t h;
    mpfr_init2(h, PREC);
    for (;;) {
        mpfr_d_sub(h, t, e->tc, MPFR_RNDN);
        if (mpfr_zero_p(h))
            break;
        if (!(fabs(mpfr_get_d(h, MPFR_RNDN)) <= s->h))
            mpfr_set_d(h, mpfr_sgn(h) * s->h, MPFR_RNDN);
        advance(s, e, h);
    }
    mpfr_clear(h);
}

/* A slip start at t = 0 (sigma = +1: slip+, -1: slip-) whose sigma
 * theta_dot has, at t = 1, a minimum m (theta'' = 0, sigma theta''' = k
 * (Omega_0 - m) / J_B > 0): the tangency state there (u = sigma W C_f,
 * alpha' = sigma Omega_0, theta = Omega_0, theta' = sigma m) integrated
 * back in MPFR and rounded to double (the reference then takes the rounded
 * state as it is). */
static void slip_dip_start(const lsys *s, const ss_params *p, int sigma,
                           double m, double x0[4])
{
    expansion e;
    exp_init(&e);
    double W0 = p->Omega_0;
    mpfr_set_ui(e.tc, 1, MPFR_RNDN);
    mpfr_set_d(e.y[2], W0, MPFR_RNDN); /* theta */
    mpfr_set_d(T1, p->W, MPFR_RNDN);
    mpfr_mul_d(T1, T1, sigma * p->C_f, MPFR_RNDN); /* u = sigma W C_f */
    mpfr_set_d(T2, W0, MPFR_RNDN);
    mpfr_sub_d(T2, T2, m, MPFR_RNDN);
    mpfr_mul_d(T2, T2, sigma * p->beta_v, MPFR_RNDN);
    mpfr_sub(T1, T1, T2, MPFR_RNDN);
    mpfr_div_d(T1, T1, p->k, MPFR_RNDN);
    mpfr_add_d(e.y[0], T1, W0, MPFR_RNDN); /* alpha */
    mpfr_set_d(e.y[1], sigma * W0, MPFR_RNDN);
    mpfr_set_d(e.y[3], sigma * m, MPFR_RNDN);
    expand(s, &e);
    integrate_to(s, &e, 0);
    for (int i = 0; i < 4; i++)
        x0[i] = mpfr_get_d(e.y[i], MPFR_RNDN);
    exp_clear(&e);
}

static void one_slip_set(const char *name, const ss_params *p, int sigma,
                         tally *ta)
{
    lsys s;
    expansion e;
    slip_sys(&s, p, sigma);
    exp_init(&e);
    mpfr_t h, v;
    mpfr_inits2(PREC, h, v, (mpfr_ptr)0);
    double W0 = p->Omega_0;
    for (int k = 0; k < 46; k++) {
        /* dips below 0 by 1e-4 .. 1e-17 of Omega_0, then 0 and above */
        double m = k < 40 ? -W0 * pow(10, -4 - 13.0 * k / 39)
                          : k == 40 ? 0 : W0 * pow(10, -17 + 2.0 * (k - 41));
        double x0[4];
        slip_dip_start(&s, p, sigma, m, x0);
        /* the reference: the dip of theta_dot from the rounded state */
        assert_true(to_extremum(&s, x0, W0, -1, 2, &e));
        double tmin = mpfr_get_d(e.tc, MPFR_RNDN);
        assert_true(fabs(tmin - 1) < 1e-6);
        mpfr_set_zero(h, 1);
        eval_d(&e, 0, h, v);
        double dip = mpfr_get_d(v, MPFR_RNDN); /* sigma theta_dot there */
        eval_d(&e, 2, h, v);
        double c3 = mpfr_get_d(v, MPFR_RNDN); /* sigma theta''' there */
        ss_piecewise *pw = ss_piecewise_alloc(p, SS_RULE_PAPER, NULL);
        assert_non_null(pw);
        assert_int_equal(ss_piecewise_reset(pw, 0, x0, NULL), SS_OK);
        ss_event ev;
        ss_error err = {0, ""};
        int st = ss_piecewise_find_event(pw, 20, &ev, &err);
        ss_piecewise_free(pw);
        double rel = -dip / W0;
        if (dip >= 0) {
            /* no crossing at the dip: a later end (or none), or a grazing
             * one at the dip, tangent within rounding */
            int ok = st == SS_NEVER || st == SS_HORIZON
                     || (st == SS_OK
                         && (ev.t > tmin + 1e-3
                             || (ev.grazing && dip <= GRAZE_REL * W0)));
            ta->bad += !ok;
            if (!ok || verbose())
                printf("%s %s: dip %+.3g: status %s, t %.17g%s\n",
                       ok ? "  " : "BAD", name, dip / W0, ss_status_name(st),
                       st == SS_OK ? ev.t : NAN,
                       st == SS_OK && ev.grazing ? ", grazing" : "");
            continue;
        }
        assert_int_equal(st, SS_OK);
        double tref, err_t = root_error(&e, -sqrt(2 * -dip / c3), ev.t,
                                        &tref);
        int ok = tally_event(ta, decade(rel), ev.grazing, rel, err_t);
        if (!ok || verbose())
            printf("%s %s: dip %.3g: t %.17g, ref %.17g, rel err %.3g%s\n",
                   ok ? "  " : "BAD", name, -rel, ev.t, tref, err_t,
                   ev.grazing ? ", grazing" : "");
    }
    mpfr_clears(h, v, (mpfr_ptr)0);
    exp_clear(&e);
    sys_clear(&s);
}

static void near_tangent_slip_ends(void **state)
{
    (void)state;
    tally ta;
    memset(&ta, 0, sizeof ta);
    ss_params p;
    ss_params_default(&p);
    one_slip_set("Table 2", &p, 1, &ta);
    p = slipstick();
    one_slip_set("slip-stick", &p, 1, &ta);
    one_slip_set("slip-stick, slip-", &p, -1, &ta);
    p.beta_v = 20;
    one_slip_set("slip-stick, beta_v 20", &p, 1, &ta);
    p = slipstick();
    p.k = 3000;
    one_slip_set("stiff string k 3000", &p, 1, &ta);
    tally_print("near-tangent slip ends (overshoot relative to Omega_0)", &ta);
    assert_int_equal(ta.bad, 0);
}

/* ---- the locator's flag against its own bound --------------------------- */

/* g(s) = (s - 1)^2 - D with a double evaluation whose value carries a
 * deterministic error of up to NOISE (the rounding a phase's terms leave,
 * scale 1: NOISE is 2 eps, within the locator's 64 eps), and the exact
 * value as the quad evaluation (none, or one that fails, where asked). */
#define NOISE (2 * DBL_EPSILON)
typedef struct quad_ctx {
    double D;
    int hi; /* 0: no quad evaluation, 1: exact, 2: NaN (a failure) */
} quad_ctx;

static double noise(double s)
{
    double x = sin(1e7 * s) * 43758.5453;
    return NOISE * (2 * (x - floor(x)) - 1);
}

static void quad_event(const void *vc, double s, event_value *v)
{
    const quad_ctx *c = vc;
    double d = s - 1;
    v->g = d * d - c->D + noise(s);
    v->dg = 2 * d;
    v->d2g = 2;
    v->d3g = 0;
    v->m2 = 2;
    v->m3 = 0;
    v->m4 = 0;
    v->scale = 1;
}

static double quad_event_hi(const void *vc, double s, double dg[4],
                            double *tau)
{
    const quad_ctx *c = vc;
    double d = s - 1; /* (exact near 1; d^2 - D by fma, to its rounding) */
    *tau = 4 * DBL_EPSILON * (d * d + c->D);
    dg[0] = 2 * d;
    dg[1] = 2;
    dg[2] = dg[3] = 0;
    return c->hi == 2 ? NAN : fma(d, d, -c->D);
}

/* A near-tangent root without a quad evaluation (or with one that fails)
 * is either within 1e-12 or flagged grazing; with it, every crossing
 * deeper than the double's rounding test is placed to 1e-12. */
static void flag_consistent_with_bound(void **state)
{
    (void)state;
    int bad = 0, graz[3] = {0, 0, 0}, n = 0;
    double worst[3] = {0, 0, 0};
    for (int k = 0; k < 60; k++) {
        double D = pow(10, -2 - 13.0 * k / 59), root = 1 - sqrt(D);
        n++;
        for (int hi = 0; hi < 3; hi++) {
            quad_ctx c = {D, hi};
            locator L;
            ss__locator_init(&L, 1e-15);
            const event_fns ev = {quad_event, hi ? quad_event_hi : NULL};
            locate_result r;
            ss_error e = {0, ""};
            int st = ss__locate(&L, &ev, &c, 1, 0, NULL, 10, 0, &r, &e);
            assert_int_equal(st, SS_OK);
            assert_true(r.found);
            assert_true(L.n.grazing == (unsigned long)r.grazing);
            double err = fabs(r.s - root) / root;
            if (r.grazing) {
                graz[hi]++;
                /* with the quad evaluation, only within the rounding
                 * test: D <= m2 tau / |g''| = 64 eps */
                bad += hi == 1 && D > 64 * DBL_EPSILON;
            } else {
                worst[hi] = fmax(worst[hi], err);
                bad += !(err <= 1e-12);
            }
            if (verbose() || (!r.grazing && !(err <= 1e-12)))
                printf("  D %.3g, quad %d: s %.17g, root %.17g, err %.3g%s"
                       "\n", D, hi, r.s, root, err,
                       r.grazing ? ", grazing" : "");
        }
    }
    printf("# locator on (s - 1)^2 - D with 2 eps noise, D 1e-2 .. 1e-15 "
           "(%d): worst error of non-grazing roots %.2g (no quad; %d "
           "grazing), %.2g (quad; %d), %.2g (failing quad; %d)\n", n,
           worst[0], graz[0], worst[1], graz[1], worst[2], graz[2]);
    assert_int_equal(bad, 0);
    /* the quad evaluation is what places the shallow crossings */
    assert_true(graz[1] < graz[0] && graz[2] == graz[0]);
}

int main(void)
{
    mpfr_inits2(PREC, T1, T2, (mpfr_ptr)0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(near_tangent_releases),
        cmocka_unit_test(near_tangent_slip_ends),
        cmocka_unit_test(flag_consistent_with_bound),
    };
    int r = cmocka_run_group_tests(tests, NULL, NULL);
    mpfr_clears(T1, T2, (mpfr_ptr)0);
    mpfr_free_cache();
    return r;
}
