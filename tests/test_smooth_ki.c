/* test_smooth_ki.c: the smooth model's branch of cycles in kappa_i down to
 * kappa_i = 0 (issue 23.5; collocation, smooth_bvp.c's frame and its
 * limit problem).
 *
 * Independent checks:
 *   - the cycle at kappa_i = 0 the branch ends on is the smooth model's
 *     kappa_i = 0 cycle at Omega_0' = Omega_0 + I / kappa_p (I the held
 *     torque, -kappa_i,A x1): the motion from rest at Omega_0' integrated
 *     by rk8pd at 1e-13 (a 150 s transient), its returns to theta_dot =
 *     Omega_0 and its theta_dot maximum located by bisection: period and
 *     max theta_dot to 1e-7 relative, and alpha's mean speed over a period
 *     Omega_0 itself (the mean-speed condition that selects I);
 *   - the frame's analytic Jacobian against central differences, its
 *     field at kappa_i = kappa_i,A against the rotating frame's;
 *   - the limit of the branch: at kappa_i = 7.5e-3 and 7.5e-4 (a branch
 *     continued to a positive end) the period approaches the one at 0
 *     linearly in kappa_i (the two gaps in ratio 10 to 5%).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include "stickslip/stickslip.h"
#include "stickslip/smooth_bvp.h"

static int rot_rhs(double t, const double y[], double f[], void *vp)
{
    (void)t;
    return ss_smooth_rotating_rhs(vp, y, f) == SS_OK ? GSL_SUCCESS
                                                     : GSL_EBADFUNC;
}

typedef struct ivp {
    ss_params p;
    gsl_odeiv2_system sys;
} ivp;

/* y at t1 from y0 at t0 (a fresh driver: each bisection probe is its own
 * integration, rk8pd at 1e-13) */
static void flow(ivp *v, double t0, const double y0[4], double t1,
                 double y[4])
{
    memcpy(y, y0, 4 * sizeof *y);
    if (t1 <= t0)
        return;
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(
        &v->sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-13, 1e-13);
    double t = t0;
    assert_int_equal(gsl_odeiv2_driver_apply(d, &t, t1, y), GSL_SUCCESS);
    gsl_odeiv2_driver_free(d);
}

/* event functions: theta_dot - Omega_0 (which = 0; the original Omega_0
 * is level) and theta_ddot (which = 1) */
static double event(ivp *v, const double y[4], int which, double level)
{
    if (which == 0)
        return y[3] + v->p.Omega_0 - level;
    double f[4];
    ss_smooth_rotating_rhs(&v->p, y, f);
    return f[3];
}

/* the crossing of event `which` in [a, b] from (a, ya), by bisection */
static double bisect(ivp *v, double a, const double ya[4], double b,
                     int which, double level, double yc[4])
{
    double fa = event(v, ya, which, level), lo = a, hi = b, ylo[4];
    memcpy(ylo, ya, sizeof ylo);
    for (int i = 0; i < 60 && hi - lo > 1e-15 * (1 + hi); i++) {
        double mid = 0.5 * (lo + hi), ym[4];
        flow(v, lo, ylo, mid, ym);
        double fm = event(v, ym, which, level);
        if ((fm > 0) == (fa > 0))
            lo = mid, fa = fm, memcpy(ylo, ym, sizeof ylo);
        else
            hi = mid;
    }
    memcpy(yc, ylo, sizeof ylo);
    return lo;
}

/* By rk8pd at 1e-13 from rest: after t_skip of transient, steps of h up
 * to t_max over two upward crossings of theta_dot = level, each located
 * by bisection: the period; and where asked (max_td, mean_ad not NULL),
 * the largest theta_dot between them and alpha's mean speed. */
static double cycle_by_rk8pd(const ss_params *p, double level, double t_skip,
                             double t_max, double h, double *max_td,
                             double *mean_ad)
{
    ivp v;
    v.p = *p;
    v.sys = (gsl_odeiv2_system){rot_rhs, NULL, 4, &v.p};
    double x0[4] = {0, 0, 0, 0}, y[4];
    ss_smooth_to_rotating(p, 0, x0, y);
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(
        &v.sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-13, 1e-13);
    double t = 0;
    assert_int_equal(gsl_odeiv2_driver_apply(d, &t, t_skip, y), GSL_SUCCESS);
    double tc[2], pc[2], best = -HUGE_VAL;
    int nc = 0;
    while (nc < 2 && t < t_max) {
        double y0[4], t0 = t;
        memcpy(y0, y, sizeof y0);
        assert_int_equal(gsl_odeiv2_driver_apply(d, &t, t0 + h, y),
                         GSL_SUCCESS);
        if (event(&v, y0, 0, level) < 0 && event(&v, y, 0, level) >= 0) {
            double yc[4];
            tc[nc] = bisect(&v, t0, y0, t, 0, level, yc);
            pc[nc++] = yc[0];
        }
        if (max_td && nc == 1 && event(&v, y0, 1, 0) > 0
            && event(&v, y, 1, 0) <= 0) {
            double yc[4];
            bisect(&v, t0, y0, t, 1, 0, yc);
            best = fmax(best, yc[3] + p->Omega_0);
        }
    }
    gsl_odeiv2_driver_free(d);
    assert_int_equal(nc, 2);
    double T = tc[1] - tc[0];
    if (max_td)
        *max_td = best;
    if (mean_ad)
        *mean_ad = p->Omega_0 + (pc[1] - pc[0]) / T;
    return T;
}

static ss_params kp3000(void)
{
    ss_params p;
    ss_params_default(&p);
    p.kappa_p = 3000;
    p.kappa_i = 750;
    return p;
}

static void branch(double to, ss_cont_result *res)
{
    ss_params p = kp3000();
    ss_cycle_model_opts mo;
    ss_cycle_model_opts_default(&mo);
    ss_cont_opts co;
    memset(&co, 0, sizeof co);
    co.from = 750;
    co.to = to;
    ss_error err = {0, ""};
    const double x0[4] = {0, 0, 0, 0};
    int st = ss_cycle_collocation->cont(&p, &mo, "kappa_i", x0, 0, &co, res,
                                        &err);
    if (st != SS_OK)
        print_error("%s\n", err.message);
    assert_int_equal(st, SS_OK);
    assert_int_equal(res->stop_reason, SS_OK);
}

static const ss_cont_point *at(const ss_cont_result *r, double mu)
{
    for (size_t i = 0; i < r->npoints; i++)
        if (fabs(r->points[i].param - mu) <= 1e-12 * mu && !r->points[i].label)
            return &r->points[i];
    fail_msg("no point at kappa_i = %g", mu);
    return NULL;
}

static void lands_on_zero(void **state)
{
    (void)state;
    ss_cont_result res, res2;
    branch(0, &res);
    const ss_cont_point *z = &res.points[res.npoints - 1];
    assert_true(z->param == 0);
    /* the held torque's multiplier 1, trivial (drift); the cycle stable */
    int drift = 0;
    for (int i = 0; i < z->nmult; i++)
        if (z->trivial[i] == 2) {
            drift++;
            assert_true(fabs(z->mult_re[i] - 1) <= 1e-12);
        } else
            assert_true(hypot(z->mult_re[i], z->mult_im[i]) < 1);
    assert_int_equal(drift, 1);
    assert_true(z->stable);
    ss_params p = kp3000();
    double I = -750 * z->x[0];
    ss_params q = p;
    q.kappa_i = 0;
    q.Omega_0 = p.Omega_0 + I / p.kappa_p;
    double mx, mean;
    double T = cycle_by_rk8pd(&q, p.Omega_0, 150, 200, 0.01, &mx, &mean);
    print_message("kappa_i = 0: held torque %.12g N m, Omega_0' %.15g; "
                  "period %.15g (rk8pd %.15g), max theta_dot %.15g (%.15g), "
                  "alpha's mean speed %.15g; %zu points\n", I, q.Omega_0,
                  z->period, T, z->max_theta_dot, mx, mean, res.npoints);
    assert_true(fabs(z->period / T - 1) <= 1e-7);
    assert_true(fabs(z->max_theta_dot / mx - 1) <= 1e-7);
    assert_true(fabs(mean / p.Omega_0 - 1) <= 1e-7);
    /* the branch's limit: linear in kappa_i */
    branch(7.5e-4, &res2);
    double g1 = at(&res, 7.5e-3)->period - z->period;
    double g2 = at(&res2, 7.5e-4)->period - z->period;
    print_message("period gaps to kappa_i = 0: %.6g at 7.5e-3, %.6g at "
                  "7.5e-4 (ratio %.6g)\n", g1, g2, g1 / g2);
    assert_true(fabs(g1 / g2 / 10 - 1) <= 0.05);
    ss_cont_result_free(&res);
    ss_cont_result_free(&res2);
}

/* The frame's analytic Jacobian against central differences of its field,
 * at kappa_i = 750 (the frame is y itself), 75 and 0. */
static void frame_jacobian(void **state)
{
    (void)state;
    ss_params p = kp3000();
    ss_bvp_system sys;
    ss_smooth_bvp_ctx ctx;
    ss_error err;
    assert_int_equal(ss_smooth_bvp_init(&sys, NULL, &ctx, &p, "kappa_i", -1,
                                        &err), SS_OK);
    assert_true(ctx.ki_ref == 750);
    const double z[4] = {-5.96, -2.1, -41.9, 0.7};
    const double mus[3] = {750, 75, 0};
    for (int k = 0; k < 3; k++) {
        double J[16], f0[4];
        assert_int_equal(sys.jac(sys.ctx, mus[k], z, J, NULL), 0);
        assert_int_equal(sys.rhs(sys.ctx, mus[k], z, f0), 0);
        for (int c = 0; c < 4; c++) {
            double zp[4], zm[4], fp[4], fm[4], h = 1e-6 * (1 + fabs(z[c]));
            memcpy(zp, z, sizeof zp);
            memcpy(zm, z, sizeof zm);
            zp[c] += h, zm[c] -= h;
            sys.rhs(sys.ctx, mus[k], zp, fp);
            sys.rhs(sys.ctx, mus[k], zm, fm);
            for (int r = 0; r < 4; r++) {
                double fd = (fp[r] - fm[r]) / (2 * h);
                assert_true(fabs(J[4 * r + c] - fd)
                            <= 1e-6 * (1 + fabs(fd)));
            }
        }
        /* at kappa_i = 750 the frame's field is the rotating frame's */
        if (k == 0) {
            double f[4];
            ss_smooth_rotating_rhs(&p, z, f);
            for (int r = 0; r < 4; r++)
                assert_true(fabs(f[r] - f0[r]) <= 1e-12 * (1 + fabs(f[r])));
        }
    }
}

/* kappa_p = 50 from kappa_i = 1.185 down: the cycles' stair at 1.1840778,
 * where the period rises from 477.45 s at one parameter value to within
 * the discretisation's resolution (some 1e-8 relative), ends the branch
 * named, there as a stair (main before: SS_EMAXITER, "the steps
 * collapsed at 1.18407811", every step refused on its re-equidistributed
 * mesh and halved for it).  The
 * stair checked by rk8pd: the attractor's period just above it below the
 * stair's periods, just below it above them. */
static void stair_named(void **state)
{
    (void)state;
    ss_params p;
    ss_params_default(&p);
    p.kappa_p = 50;
    p.kappa_i = 1.185;
    ss_cycle_model_opts mo;
    ss_cycle_model_opts_default(&mo);
    ss_cont_opts co;
    memset(&co, 0, sizeof co);
    co.from = 1.185;
    co.to = 1.18;
    co.max_points = 400;
    ss_error err = {0, ""};
    const double x0[4] = {0, 0, 0, 0};
    ss_cont_result res;
    int st = ss_cycle_collocation->cont(&p, &mo, "kappa_i", x0, 0, &co, &res,
                                        &err);
    const ss_cont_point *z = &res.points[res.npoints - 1];
    print_message("%zu points, stop %d: %s\n", res.npoints, res.stop_reason,
                  err.message);
    assert_int_equal(st, SS_STALLED);
    assert_int_equal(res.stop_reason, SS_STALLED);
    assert_non_null(strstr(err.message, "turns vertical"));
    assert_true(fabs(z->param - 1.1840778) <= 1e-6);
    assert_true(res.npoints < 300);
    ss_params q = p;
    q.kappa_i = 1.1845;
    double Ta = cycle_by_rk8pd(&q, 1.0, 3000, 4500, 0.05, NULL, NULL);
    q.kappa_i = 1.1837;
    double Tb = cycle_by_rk8pd(&q, 1.0, 3000, 4500, 0.05, NULL, NULL);
    print_message("stair at %.10g, period %.10g; rk8pd: %.10g at 1.1845, "
                  "%.10g at 1.1837\n", z->param, z->period, Ta, Tb);
    assert_true(Ta < z->period && z->period < Tb);
    ss_cont_result_free(&res);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(frame_jacobian),
        cmocka_unit_test(lands_on_zero),
        cmocka_unit_test(stair_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
