/* test_bvp.c: periodic orbits by orthogonal collocation (stickslip/bvp.h).
 *
 * Known answers and independent computations:
 *   - the Hopf normal form x' = mu x - w y - x r^2, y' = w x + mu y - y r^2
 *     (r^2 = x^2 + y^2), whose cycle is the circle r = sqrt(mu) of period
 *     2 pi / w, multipliers 1 and exp(-2 mu T): radius, period and the
 *     multiplier, and the error's order in NTST;
 *   - a three-dimensional extension with a stable direction z' = -c z
 *     (multiplier exp(-c T), tiny) and an unstable one, z' = +c z
 *     (exp(c T) up to 1e6 and beyond): the pencil keeps their digits;
 *   - the smooth model's cycle against the shooting solver
 *     (ss_smooth_orbit_newton) and its multipliers against the variational
 *     equations (rk8pd, smooth_cycles.c) at kappa_p = 50, kappa_i = 750,
 *     beta_v = 100; the fold at beta_v = 258.94105 (AUTO-07p) and a cycle
 *     of the unstable stretch with multipliers near 1e5;
 *   - the continuation of the normal form in mu: it ends at the Hopf
 *     point mu = 0, labelled hopf, and lands exactly on the interval's end.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <lapacke.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include "stickslip/stickslip.h"
#include "stickslip/bvp.h"
#include "stickslip/smooth_bvp.h"
#include "support/fixtures.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- the normal form, optionally with a third direction ---------------- */

typedef struct nf {
    double w, c;     /* frequency; rate of z (0: planar) */
    int n;
    double z0;       /* z's rest point */
} nf;

static int nf_rhs(void *ctx, double mu, const double *y, double *f)
{
    nf *s = ctx;
    double r2 = y[0] * y[0] + y[1] * y[1];
    f[0] = mu * y[0] - s->w * y[1] - y[0] * r2;
    f[1] = s->w * y[0] + mu * y[1] - y[1] * r2;
    if (s->n == 3)
        f[2] = s->c * (y[2] - s->z0);
    return 0;
}

static int nf_jac(void *ctx, double mu, const double *y, double *J,
                  double *fmu)
{
    nf *s = ctx;
    int n = s->n;
    memset(J, 0, (size_t)n * n * sizeof *J);
    double x = y[0], v = y[1], r2 = x * x + v * v;
    J[0] = mu - r2 - 2 * x * x;
    J[1] = -s->w - 2 * x * v;
    J[n] = s->w - 2 * x * v;
    J[n + 1] = mu - r2 - 2 * v * v;
    if (n == 3)
        J[8] = s->c;
    if (fmu) {
        fmu[0] = x, fmu[1] = v;
        if (n == 3)
            fmu[2] = 0;
    }
    return 0;
}

typedef struct guess {
    double r, phase, z;
} guess;

static int nf_sample(double t, double *y, void *ctx)
{
    guess *g = ctx;
    y[0] = g->r * cos(2 * M_PI * t + g->phase);
    y[1] = g->r * sin(2 * M_PI * t + g->phase);
    y[2] = g->z;
    return 0;
}

static void nf_solve(nf *s, double mu, int ntst, ss_bvp_orbit *o)
{
    ss_bvp_system sys = {s->n, nf_rhs, nf_jac, s};
    assert_int_equal(ss_bvp_orbit_alloc(o, s->n, ntst, 4), SS_OK);
    /* a guess 20 % off in radius and period, with a z offset */
    guess g = {1.2 * sqrt(mu), 0.3, s->z0 + 0.05};
    ss_bvp_orbit_sample(o, nf_sample, &g);
    o->T = 1.2 * 2 * M_PI / s->w;
    o->mu = mu;
    ss_error err = {0, ""};
    int it = 0, st = ss_bvp_newton(&sys, NULL, o, &it, &err);
    if (st != SS_OK)
        print_error("%s\n", err.message);
    assert_int_equal(st, SS_OK);
}

static double radius_error(const ss_bvp_orbit *o, double r)
{
    double e = 0;
    for (int g = 0; g < o->ntst * o->ncol; g++)
        e = fmax(e, fabs(hypot(o->u[g * o->n], o->u[g * o->n + 1]) - r));
    return e;
}

static void normal_form_circle(void **state)
{
    (void)state;
    nf s = {2.0, -1.5, 3, 0};
    double mu = 0.5;
    ss_bvp_orbit o;
    nf_solve(&s, mu, 20, &o);
    double T = 2 * M_PI / s.w;
    print_message("normal form: T %.17g (exact %.17g), radius error %.3g\n",
                  o.T, T, radius_error(&o, sqrt(mu)));
    assert_true(fabs(o.T - T) <= 1e-9 * T);
    assert_true(radius_error(&o, sqrt(mu)) <= 1e-8);
    assert_true(fabs(o.u[2]) <= 1e-12);
    ss_bvp_system sys = {3, nf_rhs, nf_jac, &s};
    double re[3], im[3];
    int tr;
    ss_error err;
    assert_int_equal(ss_bvp_multipliers(&sys, &o, re, im, &tr, &err), SS_OK);
    /* 1 (trivial), exp(-2 mu T), exp(c T) */
    double want[2] = {exp(-2 * mu * T), exp(s.c * T)};
    print_message("multipliers %.17g %.17g %.17g (want 1, %.17g, %.17g)\n",
                  re[0], re[1], re[2], want[0], want[1]);
    assert_true(fabs(re[tr] - 1) <= 1e-9);
    int k = 0;
    for (int i = 0; i < 3; i++) {
        if (i == tr)
            continue;
        assert_true(fabs(im[i]) <= 1e-9);
        /* both are real: match either */
        double d = fmin(fabs(re[i] / want[0] - 1), fabs(re[i] / want[1] - 1));
        assert_true(d <= 1e-7);
        k++;
    }
    assert_int_equal(k, 2);
    ss_bvp_orbit_free(&o);
}

/* The period error falls like h^(2m) = h^8 at the mesh points
 * (superconvergence), the radius at least like h^(m+1) elsewhere: doubling
 * NTST from 5 to 10 divides the period error by more than 2^6. */
static void convergence_order(void **state)
{
    (void)state;
    nf s = {1.0, 0, 2, 0};
    double mu = 1.0, T = 2 * M_PI;
    double e[2];
    for (int i = 0; i < 2; i++) {
        ss_bvp_orbit o;
        nf_solve(&s, mu, i ? 8 : 4, &o);
        e[i] = fabs(o.T - T);
        ss_bvp_orbit_free(&o);
    }
    print_message("period error NTST 4: %.3g, 8: %.3g, ratio %.3g\n", e[0],
                  e[1], e[0] / e[1]);
    assert_true(e[0] > 0 && e[0] / fmax(e[1], 1e-300) > 64);
}

/* Unstable directions of growth exp(c T) = 1e2 ... 1e8: the pencil's
 * multipliers keep their relative digits. */
static void large_multipliers(void **state)
{
    (void)state;
    double want[] = {1e2, 1e4, 1e6, 1e8};
    for (int i = 0; i < 4; i++) {
        nf s = {1.0, log(want[i]) / (2 * M_PI), 3, 0};
        ss_bvp_orbit o;
        nf_solve(&s, 1.0, 40, &o);
        ss_bvp_system sys = {3, nf_rhs, nf_jac, &s};
        double re[3], im[3];
        int tr;
        ss_error err;
        assert_int_equal(ss_bvp_multipliers(&sys, &o, re, im, &tr, &err),
                         SS_OK);
        double exact = exp(s.c * o.T); /* o.T is 2 pi to 1e-10 */
        print_message("growth %.0e: largest multiplier %.17g, relative "
                      "error %.3g; trivial %.3g\n", want[i], re[0],
                      fabs(re[0] / exact - 1), re[tr] - 1);
        assert_true(fabs(re[0] / exact - 1) <= 1e-8);
        assert_true(fabs(re[tr] - 1) <= 1e-8);
        ss_bvp_orbit_free(&o);
    }
}

/* Mesh adaptation on a cycle with a fast stretch keeps the solution and
 * moves points where the m-th derivative jumps. */
static void adapt_keeps_solution(void **state)
{
    (void)state;
    nf s = {2.0, 0, 2, 0};
    ss_bvp_orbit o;
    nf_solve(&s, 0.5, 30, &o);
    double T0 = o.T;
    assert_int_equal(ss_bvp_adapt(&o, 40, NULL), SS_OK);
    assert_int_equal(o.ntst, 40);
    ss_bvp_system sys = {2, nf_rhs, nf_jac, &s};
    ss_error err;
    assert_int_equal(ss_bvp_newton(&sys, NULL, &o, NULL, &err), SS_OK);
    assert_true(fabs(o.T - T0) <= 1e-9 * T0);
    assert_true(radius_error(&o, sqrt(0.5)) <= 1e-8);
    ss_bvp_orbit_free(&o);
}

/* Continuation of the normal form in mu: toward mu = 2 it lands on 2
 * exactly (radius sqrt 2); toward -1 the circle shrinks onto the
 * equilibrium and the branch ends at the Hopf point mu = 0, labelled. */
static void normal_form_branch(void **state)
{
    (void)state;
    nf s = {2.0, 0, 2, 0};
    ss_bvp_system sys = {2, nf_rhs, nf_jac, &s};
    ss_bvp_hooks hk = {NULL, NULL, NULL, -HUGE_VAL, HUGE_VAL, NULL, NULL};
    ss_bvp_orbit o, last = {0};
    nf_solve(&s, 0.5, 20, &o);
    hk.last = &last;
    ss_cont_opts co = {.from = 0.5, .to = 2, .max_points = 200};
    ss_cont_result res;
    ss_error err = {0, ""};
    int st = ss_bvp_continue(&sys, NULL, &hk, &o, NULL, &co, &res, &err);
    assert_int_equal(st, SS_OK);
    ss_cont_point *e = &res.points[res.npoints - 1];
    print_message("to 2: %zu points, last mu %.17g, radius error %.3g\n",
                  res.npoints, e->param, radius_error(&last, sqrt(2.0)));
    assert_true(e->param == 2.0);
    assert_true(radius_error(&last, sqrt(2.0)) <= 1e-8);
    /* the non-trivial multiplier exp(-2 mu T) */
    assert_true(fabs(e->mult_re[0] / exp(-2 * 2.0 * M_PI) - 1) <= 1e-6);
    ss_cont_result_free(&res);
    co.to = -1;
    st = ss_bvp_continue(&sys, NULL, &hk, &o, NULL, &co, &res, &err);
    e = &res.points[res.npoints - 1];
    print_message("to -1: %s (%s), %zu points, last %s at mu %.3g\n",
                  ss_status_name(st), err.message, res.npoints,
                  e->label ? e->label : "-", e->param);
    assert_int_equal(st, SS_NEVER);
    assert_non_null(e->label);
    assert_string_equal(e->label, "hopf");
    assert_true(fabs(e->param) <= 1e-3);
    for (size_t i = 0; i < res.npoints; i++)
        assert_true(res.points[i].param >= -1e-3);
    ss_cont_result_free(&res);
    ss_bvp_orbit_free(&o);
    ss_bvp_orbit_free(&last);
}

/* Issue 22: a circle of radius 5 (mu = 25) beside a component at rest at
 * z = 1000, toward mu = -1: the norm weighs u by 1 / max|u| = 1e-3, so a
 * step passes mu = 0 (onto the mirrored circles, where mu = r^2 turns)
 * while the radius is still of order one, where amplitude(), 2 r / (1 + r)
 * for x and y, is near its largest: so the smooth model's Omega_0 branch
 * passed its Hopf point, labelled the turn a fold and retraced.  The branch
 * must end at the Hopf point, no fold labelled on the way, mu falling at
 * every point, mu_H from the last two circles' signed radii. */
static void normal_form_from_large(void **state)
{
    (void)state;
    nf s = {2.0, -1.0, 3, 1000};
    ss_bvp_system sys = {3, nf_rhs, nf_jac, &s};
    ss_bvp_hooks hk = {NULL, NULL, NULL, -HUGE_VAL, HUGE_VAL, NULL, NULL};
    ss_bvp_orbit o;
    nf_solve(&s, 25, 40, &o);
    ss_cont_opts co = {.from = 25, .to = -1, .max_points = 400};
    ss_cont_result res;
    ss_error err = {0, ""};
    int st = ss_bvp_continue(&sys, NULL, &hk, &o, NULL, &co, &res, &err);
    ss_cont_point *e = &res.points[res.npoints - 1];
    print_message("from 25 to -1: %s (%s), %zu points, last %s at mu "
                  "%.3g\n", ss_status_name(st), err.message, res.npoints,
                  e->label ? e->label : "-", e->param);
    assert_int_equal(st, SS_NEVER);
    assert_non_null(e->label);
    assert_string_equal(e->label, "hopf");
    assert_true(fabs(e->param) <= 1e-8);
    for (size_t i = 0; i + 1 < res.npoints; i++) {
        assert_null(res.points[i].label);
        if (i > 0)
            assert_true(res.points[i].param < res.points[i - 1].param);
    }
    ss_cont_result_free(&res);
    ss_bvp_orbit_free(&o);
}

/* ---- the smooth model -------------------------------------------------- */

/* AUTO-07p 0.9.2 on the same equations (tests/auto/, NTST 300) */
#define AUTO_FOLD_BETA_V 258.94104951
#define AUTO_FOLD_PERIOD 9.6519602024

static void smooth_start(const ss_params *p, ss_bvp_system *sys,
                         ss_bvp_hooks *hk, ss_smooth_bvp_ctx *ctx,
                         ss_bvp_orbit *o)
{
    ss_error err = {0, ""};
    assert_int_equal(ss_smooth_bvp_init(sys, hk, ctx, p, "beta_v", -1, &err),
                     SS_OK);
    double x0[4] = {0, 0, 0, 0};
    int st = ss_smooth_bvp_from_attractor(sys, NULL, 0, 0, x0, 300, o, &err);
    if (st != SS_OK)
        print_error("%s\n", err.message);
    assert_int_equal(st, SS_OK);
}

/* The slip-stick cycle at beta_v = 100 by collocation and by the shooting
 * solver (rk8pd at 1e-11 on the section map, smooth_cycles.c). */
static void smooth_against_shooting(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(100);
    ss_bvp_system sys;
    ss_bvp_hooks hk;
    ss_smooth_bvp_ctx ctx;
    ss_bvp_orbit o;
    smooth_start(&p, &sys, &hk, &ctx, &o);
    ss_smooth_orbit so;
    ss_error err;
    double x0[4] = {0, 0, 0, 0};
    assert_int_equal(ss_smooth_orbit_from_attractor(&p, NULL, x0, 300, &so,
                                                    &err), SS_OK);
    ss_cont_point pt;
    memset(&pt, 0, sizeof pt);
    assert_int_equal(ss_smooth_bvp_describe(&ctx, &o, &pt, &err), SS_OK);
    double re[4], im[4];
    int tr;
    assert_int_equal(ss_bvp_multipliers(&sys, &o, re, im, &tr, &err), SS_OK);
    print_message("period %.15g (shooting %.15g), max theta_dot %.15g "
                  "(%.15g), stick %.10g (%.10g), NTST %d\n", o.T, so.period,
                  pt.max_theta_dot, so.max_theta_dot, pt.stick_duration,
                  so.stick_duration, o.ntst);
    assert_true(fabs(o.T / so.period - 1) <= 1e-9);
    assert_true(fabs(pt.max_theta_dot / so.max_theta_dot - 1) <= 1e-9);
    assert_true(fabs(pt.stick_duration / so.stick_duration - 1) <= 1e-6);
    assert_string_equal(pt.sequence, so.ret.sequence);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(pt.x[i] - so.x[i]) <= 1e-7 * (1 + fabs(so.x[i])));
    /* the non-trivial multipliers against the section map's (eig DP) */
    assert_true(fabs(re[tr] - 1) <= 1e-8 && fabs(im[tr]) <= 1e-8);
    for (int i = 0, k = 0; i < 4; i++) {
        if (i == tr)
            continue;
        double a = hypot(re[i], im[i]);
        double b = hypot(so.mult_re[k], so.mult_im[k]);
        print_message("|multiplier| %.12g, shooting %.12g\n", a, b);
        assert_true(fabs(a - b) <= 1e-7 * fmax(b, 1e-3));
        k++;
    }
    ss_bvp_orbit_free(&o);
}

/* The variational equations Phi' = T J(u(t)) Phi along the collocation
 * polynomial, by rk8pd at 1e-13: the monodromy, independently of the
 * condensed pencil. */
typedef struct var_ctx {
    const ss_bvp_orbit *o;
    const ss_bvp_system *sys;
} var_ctx;

static int var_rhs(double t, const double y[], double dy[], void *vc)
{
    var_ctx *v = vc;
    double u[4], J[16];
    ss_bvp_eval(v->o, t, u);
    v->sys->jac(v->sys->ctx, v->o->mu, u, J, NULL);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += J[4 * i + k] * y[4 * k + j];
            dy[4 * i + j] = v->o->T * s;
        }
    return GSL_SUCCESS;
}

static double largest_by_integration(const ss_bvp_system *sys,
                                     const ss_bvp_orbit *o)
{
    var_ctx v = {o, sys};
    gsl_odeiv2_system gs = {var_rhs, NULL, 16, &v};
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(
        &gs, gsl_odeiv2_step_rk8pd, 1e-4, 1e-13, 1e-13);
    double Phi[16] = {0}, t = 0;
    for (int i = 0; i < 4; i++)
        Phi[5 * i] = 1;
    /* mesh point by mesh point: the polynomial is smooth inside each */
    for (int j = 1; j <= o->ntst; j++)
        assert_int_equal(gsl_odeiv2_driver_apply(d, &t, o->mesh[j], Phi),
                         GSL_SUCCESS);
    gsl_odeiv2_driver_free(d);
    double wr[4], wi[4];
    assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 4, Phi, 4, wr,
                                   wi, NULL, 1, NULL, 1), 0);
    double m = 0;
    for (int i = 0; i < 4; i++)
        m = fmax(m, hypot(wr[i], wi[i]));
    return m;
}

typedef struct branch_watch {
    int folds, past_fold;
    double fold_mu, fold_T, max_mult;
} branch_watch;

/* stop once past the fold with a multiplier above 1e5 */
static int watch(const ss_cont_point *pt, void *vw)
{
    branch_watch *w = vw;
    if (pt->label && strcmp(pt->label, "fold") == 0) {
        w->folds++;
        w->fold_mu = pt->param;
        w->fold_T = pt->period;
    }
    if (!pt->label && w->folds == 1)
        w->max_mult = pt->max_abs_multiplier;
    return w->folds == 1 && !pt->label && pt->max_abs_multiplier > 1e5;
}

/* The branch from beta_v = 100 up: the fold against AUTO-07p, then down
 * the unstable side to a cycle whose largest multiplier exceeds 1e5,
 * checked against the variational equations. */
static void smooth_fold_and_large_multiplier(void **state)
{
    (void)state;
    ss_params p;
    p = fixture_slip_stick(100);
    ss_bvp_system sys;
    ss_bvp_hooks hk;
    ss_smooth_bvp_ctx ctx;
    ss_bvp_orbit o, last = {0};
    smooth_start(&p, &sys, &hk, &ctx, &o);
    hk.last = &last;
    branch_watch w = {0, 0, 0, 0, 0};
    ss_cont_opts co = {.from = 100, .to = 300, .max_points = 400,
                       .hmax = 2.0, .on_point = watch, .cb_ctx = &w};
    ss_cont_result res;
    ss_error err = {0, ""};
    int st = ss_bvp_continue(&sys, NULL, &hk, &o, NULL, &co, &res, &err);
    print_message("stop %s: %s; %zu points; fold at %.12g (AUTO %.12g), "
                  "period %.12g (AUTO %.12g)\n", ss_status_name(st),
                  err.message, res.npoints, w.fold_mu, AUTO_FOLD_BETA_V,
                  w.fold_T, AUTO_FOLD_PERIOD);
    assert_int_equal(st, SS_EINTERRUPT); /* stopped by watch */
    assert_int_equal(w.folds, 1);
    assert_true(fabs(w.fold_mu / AUTO_FOLD_BETA_V - 1) <= 1e-8);
    assert_true(fabs(w.fold_T / AUTO_FOLD_PERIOD - 1) <= 1e-7);
    double re[4], im[4];
    int tr;
    assert_int_equal(ss_bvp_multipliers(&sys, &last, re, im, &tr, &err),
                     SS_OK);
    double byint = largest_by_integration(&sys, &last);
    print_message("beta_v %.10g: largest multiplier %.12g, by the "
                  "variational equations %.12g (relative %.3g)\n", last.mu,
                  re[0], byint, fabs(re[0] / byint - 1));
    assert_true(re[0] > 1e5);
    assert_true(fabs(re[0] / byint - 1) <= 1e-6);
    ss_cont_result_free(&res);
    ss_bvp_orbit_free(&o);
    ss_bvp_orbit_free(&last);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(normal_form_circle),
        cmocka_unit_test(convergence_order),
        cmocka_unit_test(large_multipliers),
        cmocka_unit_test(adapt_keeps_solution),
        cmocka_unit_test(normal_form_branch),
        cmocka_unit_test(normal_form_from_large),
        cmocka_unit_test(smooth_against_shooting),
        cmocka_unit_test(smooth_fold_and_large_multiplier),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
