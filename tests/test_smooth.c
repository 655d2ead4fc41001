/* test_smooth.c: the smooth friction model (1)-(4) with (6) and its
 * integration by GSL's steppers.
 *
 * Known answers and independent computations:
 *   - the analytic Jacobian against central differences of the right-hand
 *     side, in both frames, at states in stick, slip and backspin;
 *   - the steady state substituted into the right-hand side, its
 *     eigenvalues against dgeev of a finite-difference Jacobian and against
 *     the characteristic determinant;
 *   - every stepper at t = 30 s against a reference from a different
 *     stepper (rk8pd at rtol = atol = 1e-13; rk8pd itself against bsimp at
 *     1e-13), for Table 2 (with the library's default J_T) and for
 *     kappa_p = 50, kappa_i = 750;
 *   - event times against dense sampling plus bisection of an independent
 *     integration in absolute coordinates;
 *   - injected failures (step underflow, hmin, NaN, interrupt, step budget)
 *     return their named status with the last good state.
 *
 * Error norm: for y the rotating-frame deviations, the weighted max-norm
 *     E = max_i |y_i - yref_i| / (atol + rtol |yref_i|).
 * No fixed multiple of the tolerance bounds E for all steppers: GSL controls
 * the error per step, the global error is the sum of the local errors
 * carried by the flow, and the flow amplifies them (the unstick on the
 * falling branch of (6) is locally unstable).  Measured at t = 30 s, E runs
 * from 0.5 (rk8pd) to 1.2e4 (rk2imp) at tol 1e-10, and to 1e5 for rk1imp
 * at 1e-8 (its global error grows like tol^(1/2)).  The first bound tried,
 * E <= N (the sum of the per-step allowances), failed for bsimp; its local
 * errors were up to 50-95x the allowance (GSL's estimate is optimistic
 * here) and event times showed amplification beyond it.  So the tests assert the
 * first-order theory instead: every accepted step is repeated from its
 * start with rk8pd at 1e-13 together with the variational equation, giving
 * its local error delta_k and transition matrix Phi_k, and the run's error
 * must equal e_N, e_k = Phi_k e_{k-1} + delta_k, to within 10 % plus the
 * references' own error bounds (see steppers_against_reference).  Event
 * times are checked the same way (see check_events).
 */
#include <complex.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include <lapacke.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include "stickslip/stickslip.h"
#include "stickslip/smooth.h"
#include "support/fixtures.h"

#define T_END 30.0

static void table2(ss_params *p) { ss_params_default(p); }

static void relaxation(ss_params *p)
{
    fixture_controller(p);
}

/* ---- Stepper table --------------------------------------------------------- */

static void stepper_table(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        unsigned flags;
    } expect[] = {
        {"rk2", 0},
        {"rk4", 0},
        {"rkf45", 0},
        {"rkck", 0},
        {"rk8pd", 0},
        {"rk1imp", SS_SMOOTH_IMPLICIT | SS_SMOOTH_NEEDS_JACOBIAN},
        {"rk2imp", SS_SMOOTH_IMPLICIT | SS_SMOOTH_NEEDS_JACOBIAN},
        {"rk4imp", SS_SMOOTH_IMPLICIT | SS_SMOOTH_NEEDS_JACOBIAN},
        {"bsimp", SS_SMOOTH_IMPLICIT | SS_SMOOTH_NEEDS_JACOBIAN},
        {"msadams", SS_SMOOTH_IMPLICIT | SS_SMOOTH_MULTISTEP},
        {"msbdf", SS_SMOOTH_IMPLICIT | SS_SMOOTH_NEEDS_JACOBIAN |
                      SS_SMOOTH_MULTISTEP},
    };
    const char *const *names = ss_smooth_stepper_names();
    size_t n = 0;
    for (; names[n]; n++) {
        assert_true(n < 11);
        assert_string_equal(names[n], expect[n].name);
        const ss_smooth_stepper *s = ss_smooth_stepper_find(names[n]);
        assert_non_null(s);
        assert_string_equal(s->name, names[n]);
        assert_non_null(s->type);
        assert_non_null(*s->type);
        assert_string_equal((*s->type)->name, names[n]); /* GSL's own name */
        assert_int_equal(s->flags, expect[n].flags);
        assert_true(s->order >= 1);
    }
    assert_int_equal(n, 11);
    assert_null(ss_smooth_stepper_find("rk45"));
    assert_null(ss_smooth_stepper_find(""));
    assert_null(ss_smooth_stepper_find(NULL));
    assert_non_null(ss_smooth_stepper_find(SS_SMOOTH_DEFAULT_STEPPER));
    assert_non_null(ss_smooth_stepper_find(SS_SMOOTH_DEFAULT_POLISHER));
    assert_non_null(
        ss_smooth_stepper_find(SS_SMOOTH_DEFAULT_POLISHER_IMPLICIT));
}

/* ---- Right-hand side and Jacobian ------------------------------------------ */

static const double test_states[][4] = {
    {0.0, 0.0, 0.0, 0.0},          /* at rest */
    {3.0, 7.5, 1.2, 0.01},         /* quasi-stick, rising branch */
    {50.0, 13.0, 40.0, 0.2485},    /* at the friction maximum */
    {120.0, 11.0, 118.0, 21.7},    /* fast slip */
    {-2.0, 4.0, 3.0, -0.3},        /* backspin */
    {310.0, 12.0, 305.0, -4.9},    /* fast backspin */
};
#define NSTATES (sizeof test_states / sizeof test_states[0])

/* Central differences, step h_j = 1e-5 (1 + |x_j|): truncation h^2 f''' / 6
 * and rounding eps |f| / h are both below 1e-7 of the entries' scale. */
static void check_jacobian(const ss_params *p, double t, const double x[4])
{
    double J[16], dfdt[4];
    ss_smooth_jacobian(p, t, x, J, dfdt);
    for (int j = 0; j < 5; j++) { /* j = 4: time */
        double xp[4], xm[4], fp[4], fm[4], h;
        memcpy(xp, x, sizeof xp);
        memcpy(xm, x, sizeof xm);
        double tp = t, tm = t;
        if (j < 4) {
            h = 1e-5 * (1 + fabs(x[j]));
            xp[j] += h;
            xm[j] -= h;
        } else {
            h = 1e-5 * (1 + fabs(t));
            tp += h;
            tm -= h;
        }
        assert_int_equal(ss_smooth_rhs(p, tp, xp, fp), SS_OK);
        assert_int_equal(ss_smooth_rhs(p, tm, xm, fm), SS_OK);
        for (int i = 0; i < 4; i++) {
            double fd = (fp[i] - fm[i]) / (2 * h);
            double an = j < 4 ? J[4 * i + j] : dfdt[i];
            /* scale: the row's largest entry */
            double sc = 0;
            for (int k = 0; k < 4; k++)
                sc = fmax(sc, fabs(J[4 * i + k]));
            sc = fmax(sc, fabs(dfdt[i]));
            if (fabs(fd - an) > 1e-6 * (sc + 1e-300))
                fail_msg("d f_%d / d %s at x = (%g %g %g %g): analytic %.10g, "
                         "central difference %.10g",
                         i, j < 4 ? "x_j" : "t", x[0], x[1], x[2], x[3], an,
                         fd);
        }
    }
    /* The rotating-frame Jacobian is the same matrix. */
    double y[4], Jr[16];
    ss_smooth_to_rotating(p, t, x, y);
    ss_smooth_rotating_jacobian(p, y, Jr);
    for (int i = 0; i < 16; i++)
        assert_true(fabs(Jr[i] - J[i]) <= 1e-14 * (1 + fabs(J[i])));
}

static void jacobian_vs_differences(void **state)
{
    (void)state;
    ss_params p[3];
    table2(&p[0]);
    relaxation(&p[1]);
    relaxation(&p[2]);
    p[2].beta_v = 150; /* the damping term enters four entries */
    for (int k = 0; k < 3; k++)
        for (size_t s = 0; s < NSTATES; s++)
            check_jacobian(&p[k], 1.0 + (double)s, test_states[s]);
}

/* The frames agree: x' from ss_smooth_rhs equals the converted y'. */
static void frames_agree(void **state)
{
    (void)state;
    ss_params p;
    relaxation(&p);
    for (size_t s = 0; s < NSTATES; s++) {
        double t = 2.5 * (double)s, y[4], x[4], fx[4], fy[4];
        ss_smooth_to_rotating(&p, t, test_states[s], y);
        ss_smooth_from_rotating(&p, t, y, x);
        for (int i = 0; i < 4; i++)
            assert_true(fabs(x[i] - test_states[s][i]) <=
                        1e-13 * (1 + fabs(x[i])));
        assert_int_equal(ss_smooth_rhs(&p, t, test_states[s], fx), SS_OK);
        assert_int_equal(ss_smooth_rotating_rhs(&p, y, fy), SS_OK);
        assert_true(fabs(fx[0] - (fy[0] + p.Omega_0)) <= 1e-13 * 20);
        assert_true(fabs(fx[2] - (fy[2] + p.Omega_0)) <= 1e-13 * 20);
        assert_true(fabs(fx[1] - fy[1]) <= 1e-12 * (1 + fabs(fy[1])));
        assert_true(fabs(fx[3] - fy[3]) <= 1e-12 * (1 + fabs(fy[3])));
    }
    double bad[4] = {0, 0, 0, NAN}, f[4];
    assert_int_equal(ss_smooth_rhs(&p, 0, bad, f), SS_ENUMERIC);
}

/* ---- Friction maximum and steady state ----------------------------------- */

static void friction_peak(void **state)
{
    (void)state;
    ss_params p;
    table2(&p);
    double v, F;
    assert_int_equal(ss_smooth_friction_peak(&p, &v, &F, NULL), SS_OK);
    assert_true(fabs(ss_friction_smooth_deriv(&p, v)) <= 1e-12);
    assert_true(v > 0.2 && v < 0.3);
    assert_true(F >= ss_friction_smooth(&p, v * 0.99));
    assert_true(F >= ss_friction_smooth(&p, v * 1.01));
    assert_true(fabs(F - ss_friction_smooth(&p, v)) == 0);
    ss_params q = p;
    q.B = 0;
    ss_error err;
    assert_int_equal(ss_smooth_friction_peak(&q, &v, &F, &err), SS_EDOMAIN);
    assert_non_null(strstr(err.message, "B"));
}

static int cmp_complex(const void *a, const void *b)
{
    const double *x = a, *y = b;
    if (x[0] != y[0])
        return x[0] < y[0] ? -1 : 1;
    return x[1] < y[1] ? -1 : x[1] > y[1];
}

static void check_steady(const ss_params *p)
{
    ss_smooth_steady s;
    ss_error err;
    assert_int_equal(ss_smooth_steady_state(p, &s, &err), SS_OK);
    /* Analytic: u = W F(Omega_0), d1 = -u / kappa_i, d2 = d1 - u / k. */
    double u = p->W * ss_friction_smooth(p, p->Omega_0);
    assert_true(fabs(s.u - u) <= 1e-12 * u);
    assert_true(fabs(s.d[0] + u / p->kappa_i) <= 1e-12 * fabs(s.d[0]));
    assert_true(fabs(s.d[1] - (s.d[0] - u / p->k)) <=
                1e-12 * fabs(s.d[1]));
    /* It is a solution: x' = (Omega_0, 0, Omega_0, 0) at several times. */
    for (double t = 0; t <= 100; t += 25) {
        double x[4] = {p->Omega_0 * t + s.d[0], p->Omega_0,
                       p->Omega_0 * t + s.d[1], p->Omega_0},
               f[4];
        assert_int_equal(ss_smooth_rhs(p, t, x, f), SS_OK);
        assert_true(fabs(f[0] - p->Omega_0) <= 1e-14 * p->Omega_0);
        assert_true(fabs(f[2] - p->Omega_0) <= 1e-14 * p->Omega_0);
        /* accelerations: cancellation of torques of size u */
        assert_true(fabs(f[1]) <= 1e-12 * u / p->J_T);
        assert_true(fabs(f[3]) <= 1e-12 * u / p->J_B);
    }
    /* Eigenvalues of a finite-difference Jacobian of the rotating frame. */
    double y[4] = {s.d[0], 0, s.d[1], 0}, J[16], wr[4], wi[4];
    for (int j = 0; j < 4; j++) {
        double yp[4], ym[4], fp[4], fm[4], h = 1e-5 * (1 + fabs(y[j]));
        memcpy(yp, y, sizeof yp);
        memcpy(ym, y, sizeof ym);
        yp[j] += h;
        ym[j] -= h;
        assert_int_equal(ss_smooth_rotating_rhs(p, yp, fp), SS_OK);
        assert_int_equal(ss_smooth_rotating_rhs(p, ym, fm), SS_OK);
        for (int i = 0; i < 4; i++)
            J[4 * i + j] = (fp[i] - fm[i]) / (2 * h);
    }
    assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 4, J, 4, wr,
                                   wi, NULL, 1, NULL, 1),
                     0);
    double z[4][2];
    for (int i = 0; i < 4; i++) {
        z[i][0] = wr[i];
        z[i][1] = wi[i];
    }
    qsort(z, 4, sizeof z[0], cmp_complex);
    int stable = 1;
    for (int i = 0; i < 4; i++) {
        double d = hypot(z[i][0] - s.lambda_re[i], z[i][1] - s.lambda_im[i]);
        double m = hypot(s.lambda_re[i], s.lambda_im[i]);
        if (d > 1e-6 * (m + 1e-3))
            fail_msg("eigenvalue %d: %.10g%+.10gi, finite differences "
                     "%.10g%+.10gi",
                     i, s.lambda_re[i], s.lambda_im[i], z[i][0], z[i][1]);
        if (!(s.lambda_re[i] < 0))
            stable = 0;
        /* Characteristic determinant of (19) with the bit's damping
         * beta_v + W F'(Omega_0): zero at every eigenvalue. */
        double complex l = s.lambda_re[i] + s.lambda_im[i] * I;
        double complex a = p->J_T * l * l + (p->kappa_p + p->beta_v) * l +
                            (p->kappa_i + p->k);
        double complex b = -(p->beta_v * l + p->k);
        double complex c = p->J_B * l * l +
                            (p->beta_v + s.friction_slope) * l + p->k;
        double complex det = a * c - b * b;
        double am = m, scale = (p->J_T * am * am + (p->kappa_p + p->beta_v) *
                                am + p->kappa_i + p->k) *
                               (p->J_B * am * am +
                                fabs(p->beta_v + s.friction_slope) * am + p->k);
        assert_true(cabs(det) <= 1e-10 * scale);
    }
    assert_int_equal(s.stable, stable);
}

static void steady_state(void **state)
{
    (void)state;
    ss_params p;
    table2(&p);
    check_steady(&p);
    relaxation(&p);
    check_steady(&p);
    p.beta_v = 250;
    check_steady(&p);
    p.Omega_0 = 0.5; /* on the steep part of the falling branch */
    check_steady(&p);
    /* kappa_i = 0: no unique steady state. */
    ss_error err;
    ss_smooth_steady s;
    p.kappa_i = 0;
    assert_int_equal(ss_smooth_steady_state(&p, &s, &err), SS_EDOMAIN);
    p.kappa_i = NAN;
    assert_int_equal(ss_smooth_steady_state(&p, &s, &err), SS_EINVAL);
}

/* ---- Every stepper against a reference ------------------------------------- */

/* Re-integration of every accepted step: the samples at the step ends
 * (dt_out = 0) are the main integration's states; each step is repeated
 * from its start with rk8pd at 1e-14 in the rotating frame, which gives the
 * step's actual local error e_k in the weighted norm.  The run's bound is
 *     B = sum_k max(1, e_k),
 * the sum over the steps of the larger of the allowance (1 in this norm)
 * and the actual local error: the global error of a flow that does not
 * amplify errors.  B = N when the stepper's error estimate is honest;
 * GSL's bsimp, msbdf, msadams, rk4imp, rkf45 and rkck accept steps whose
 * actual error exceeds the allowance (by up to 95x for bsimp), so for them
 * B > N. */
typedef struct local_check {
    const ss_params *p;
    double tol;
    int have_prev;
    double t_prev, y_prev[4];
    double bound, e_max;   /* sum of max(1, e_k); largest e_k */
    double e_pred[4];      /* propagated local errors, rotating frame */
    unsigned long n;
    gsl_odeiv2_driver *d;  /* variational system, rk8pd at 1e-13 */
} local_check;

/* z = (y, Phi): y' = f(y), Phi' = J(y) Phi, Phi row-major. */
static int var_f(double t, const double z[], double dz[], void *vp)
{
    (void)t;
    double J[16];
    if (ss_smooth_rotating_rhs(vp, z, dz) != SS_OK)
        return GSL_EBADFUNC;
    ss_smooth_rotating_jacobian(vp, z, J);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += J[4 * i + k] * z[4 + 4 * k + j];
            dz[4 + 4 * i + j] = s;
        }
    return GSL_SUCCESS;
}

static void local_check_init(local_check *lc, const ss_params *p, double tol,
                             gsl_odeiv2_system *sys)
{
    memset(lc, 0, sizeof *lc);
    lc->p = p;
    lc->tol = tol;
    *sys = (gsl_odeiv2_system){var_f, NULL, 20, (void *)p};
    lc->d = gsl_odeiv2_driver_alloc_y_new(sys, gsl_odeiv2_step_rk8pd, 1e-3,
                                          1e-13, 1e-13);
    assert_non_null(lc->d);
}

/* Every accepted step repeated from its start: y_k - yr_k is the step's
 * local error delta_k, Phi_k its transition matrix, and to first order the
 * global error obeys e_k = Phi_k e_{k-1} + delta_k. */
static int local_step(double t, const double x[4], ss_phase_kind ph,
                      void *ctx)
{
    (void)ph;
    local_check *lc = ctx;
    double y[4];
    ss_smooth_to_rotating(lc->p, t, x, y);
    if (lc->have_prev) {
        double tt = lc->t_prev, z[20], e = 0, ep[4];
        memcpy(z, lc->y_prev, 4 * sizeof z[0]);
        for (int i = 0; i < 16; i++)
            z[4 + i] = i % 5 == 0;
        assert_int_equal(gsl_odeiv2_driver_reset_hstart(lc->d, t - tt),
                         GSL_SUCCESS);
        assert_int_equal(gsl_odeiv2_driver_apply(lc->d, &tt, t, z),
                         GSL_SUCCESS);
        for (int i = 0; i < 4; i++) {
            double delta = y[i] - z[i];
            e = fmax(e, fabs(delta) / (lc->tol * (1 + fabs(z[i]))));
            ep[i] = delta;
            for (int k = 0; k < 4; k++)
                ep[i] += z[4 + 4 * i + k] * lc->e_pred[k];
        }
        memcpy(lc->e_pred, ep, sizeof ep);
        lc->bound += fmax(1.0, e);
        lc->e_max = fmax(lc->e_max, e);
        lc->n++;
    }
    lc->have_prev = 1;
    lc->t_prev = t;
    memcpy(lc->y_prev, y, sizeof y);
    return 0;
}

static int run_to(const ss_params *p, const char *stepper, double tol,
                  double x[4], ss_smooth_result *res, local_check *lc)
{
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    o.stepper = stepper;
    o.rtol = o.atol = tol;
    o.max_steps = 1000000; /* a broken stepper fails instead of hanging */
    gsl_odeiv2_system sys;
    if (lc) {
        local_check_init(lc, p, tol, &sys);
        o.on_sample = local_step;
        o.ctx = lc;
        o.dt_out = 0;
    }
    double x0[4] = {0, 0, 0, 0};
    ss_error err;
    int st = ss_smooth_run(p, 0.0, x0, T_END, &o, res, &err);
    if (lc)
        gsl_odeiv2_driver_free(lc->d);
    if (st != SS_OK)
        fail_msg("%s at %g: %s", stepper, tol, err.message);
    memcpy(x, res->x, 4 * sizeof x[0]);
    assert_true(res->t == T_END);
    return st;
}

/* Weighted max-norm of the rotating-frame difference at T_END. */
static double weighted_error(const ss_params *p, const double x[4],
                             const double xref[4], double tol)
{
    double y[4], yr[4], e = 0;
    ss_smooth_to_rotating(p, T_END, x, y);
    ss_smooth_to_rotating(p, T_END, xref, yr);
    for (int i = 0; i < 4; i++)
        e = fmax(e, fabs(y[i] - yr[i]) / (tol + tol * fabs(yr[i])));
    return e;
}

/* Every stepper at tol against the reference: the final-state difference
 * d = y - y_ref must equal the propagated local errors e_pred of the run's
 * accepted steps (first order), within
 *     0.1 E_pred                      (higher-order terms, generous)
 *   + N 1e-13 / tol                   (the re-integrations' allowances)
 *   + B_ref                           (the reference's error)
 * in the weighted norm, B_ref = N_ref 1e-13 / tol for the rk8pd reference
 * (rk8pd's estimate is honest: largest local error 0.85 of the allowance),
 * and for the bsimp reference (used for rk8pd) its distance to the rk8pd
 * reference plus that. */
static void steppers_against_reference(const ss_params *p, const char *label)
{
    ss_smooth_result res;
    double xr8[4], xbs[4];
    run_to(p, "rk8pd", 1e-13, xr8, &res, NULL);
    unsigned long nref = res.stats.steps;
    run_to(p, "bsimp", 1e-13, xbs, &res, NULL);
    double eref = weighted_error(p, xbs, xr8, 1e-13);
    print_message("%-9s references rk8pd (N %lu) and bsimp (N %lu) at 1e-13 "
                  "differ by E %.3g\n",
                  label, nref, res.stats.steps, eref);
    const char *const *names = ss_smooth_stepper_names();
    for (; *names; names++) {
        const ss_smooth_stepper *s = ss_smooth_stepper_find(*names);
        /* rk1imp's global error grows like tol^(1/2): 1e-10 would take
         * 5e6 steps, so it runs at 1e-8 (3e5-5e5 steps). */
        double tol = strcmp(*names, "rk1imp") == 0 ? 1e-8 : 1e-10;
        double x[4];
        local_check lc;
        run_to(p, *names, tol, x, &res, &lc);
        assert_int_equal(lc.n, res.stats.steps);
        int self = strcmp(*names, "rk8pd") == 0;
        const double *xref = self ? xbs : xr8;
        double b_ref = ((double)nref + (self ? eref : 0)) * 1e-13 / tol;
        double e = weighted_error(p, x, xref, tol);
        double y[4], yr[4], ep = 0, dev = 0;
        ss_smooth_to_rotating(p, T_END, x, y);
        ss_smooth_to_rotating(p, T_END, xref, yr);
        for (int i = 0; i < 4; i++) {
            double w = tol * (1 + fabs(yr[i]));
            ep = fmax(ep, fabs(lc.e_pred[i]) / w);
            dev = fmax(dev, fabs(y[i] - yr[i] - lc.e_pred[i]) / w);
        }
        double bound = 0.1 * ep + (double)res.stats.steps * 1e-13 / tol + b_ref;
        print_message("%-9s %-8s tol %.0e  E %8.3g  predicted %8.3g  |d - "
                      "pred| %8.3g <= %8.3g  N %6lu  sum max(1,e_k) %8.4g  "
                      "max e_k %5.3g  rhs %lu jac %lu rejected %lu\n",
                      label, *names, tol, e, ep, dev, bound, res.stats.steps,
                      lc.bound, lc.e_max, res.stats.rhs_evals,
                      res.stats.jac_evals, res.stats.rejected);
        if (!(dev <= bound))
            fail_msg("%s %s at tol %g: final error %g, predicted from the "
                     "local errors %g, differ by %g > %g",
                     label, *names, tol, e, ep, dev, bound);
        /* The flags describe what the stepper does. */
        assert_true(res.stats.rhs_evals > res.stats.steps);
        if (s->flags & SS_SMOOTH_NEEDS_JACOBIAN)
            assert_true(res.stats.jac_evals > 0);
        else
            assert_int_equal(res.stats.jac_evals, 0);
        assert_int_equal(res.stats.aux_jac_evals, 0);
        assert_int_equal(res.stats.events, 0);
        assert_int_equal(res.stats.samples, res.stats.steps + 1);
        /* GSL 2.7's rk8pd: 13 evaluations per attempt (12 stages and the
         * exact dydt_out) plus the first dydt_in: checks the counts of
         * steps and rejections. */
        if (self)
            assert_int_equal(res.stats.rhs_evals,
                             13 * (res.stats.steps + res.stats.rejected) + 1);
    }
}

static void steppers_table2(void **state)
{
    (void)state;
    ss_params p;
    table2(&p);
    steppers_against_reference(&p, "table2");
}

static void steppers_relaxation(void **state)
{
    (void)state;
    ss_params p;
    relaxation(&p);
    steppers_against_reference(&p, "kp50ki750");
}

/* ---- Events against dense sampling and bisection -------------------------- */

#define MAX_EVENTS 64

typedef struct event_log {
    int n;
    ss_smooth_event ev[MAX_EVENTS];
} event_log;

static int log_event(const ss_smooth_event *ev, void *ctx)
{
    event_log *log = ctx;
    assert_true(log->n < MAX_EVENTS);
    log->ev[log->n++] = *ev;
    return 0;
}

typedef struct abs_sys {
    const ss_params *p;
} abs_sys;

static int abs_f(double t, const double x[], double f[], void *vp)
{
    const abs_sys *a = vp;
    return ss_smooth_rhs(a->p, t, x, f) == SS_OK ? GSL_SUCCESS : GSL_EBADFUNC;
}

static int abs_j(double t, const double x[], double *J, double dfdt[],
                 void *vp)
{
    const abs_sys *a = vp;
    ss_smooth_jacobian(a->p, t, x, J, dfdt);
    return GSL_SUCCESS;
}

/* Integrate the absolute-frame system from (t, x) to t1 with a fresh
 * rk8pd driver at 1e-12; the steps taken are added to *steps. */
static void abs_integrate(const ss_params *p, double t, const double x[4],
                          double t1, double out[4], unsigned long *steps)
{
    abs_sys a = {p};
    gsl_odeiv2_system sys = {abs_f, abs_j, 4, &a};
    memcpy(out, x, 4 * sizeof x[0]);
    if (t1 == t)
        return;
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(
        &sys, gsl_odeiv2_step_rk8pd, fmin(1e-3, t1 - t), 1e-12, 1e-12);
    assert_non_null(d);
    assert_int_equal(gsl_odeiv2_driver_apply(d, &t, t1, out), GSL_SUCCESS);
    if (steps)
        *steps += d->n + 1;
    gsl_odeiv2_driver_free(d);
}

typedef struct crossing {
    double t, level;
} crossing;

/* Sample theta_dot every dt; where it changes side of a level between
 * samples, bisect by re-integrating from the left sample.  *steps: the
 * reference's accepted steps up to the last sample (for its error bound). */
static int dense_crossings(const ss_params *p, const double x0[4],
                           const double *levels, int nlevels, double dt,
                           crossing *out, int max, unsigned long *steps)
{
    int n = 0;
    double t = 0, x[4], xn[4];
    memcpy(x, x0, sizeof x);
    int nsamples = (int)(T_END / dt + 0.5);
    for (int k = 1; k <= nsamples; k++) {
        double tn = k * dt;
        abs_integrate(p, t, x, tn, xn, steps);
        for (int i = 0; i < nlevels; i++) {
            double l = levels[i];
            int sa = l < 0 ? x[3] > l : x[3] >= l;
            int sb = l < 0 ? xn[3] > l : xn[3] >= l;
            if (sa == sb)
                continue;
            double lo = t, hi = tn, xm[4];
            while (hi - lo > 1e-13 * tn) {
                double mid = 0.5 * (lo + hi);
                abs_integrate(p, t, x, mid, xm, NULL);
                int sm = l < 0 ? xm[3] > l : xm[3] >= l;
                if (sm == sa)
                    lo = mid;
                else
                    hi = mid;
            }
            assert_true(n < max);
            out[n].t = 0.5 * (lo + hi);
            out[n].level = l;
            n++;
        }
        t = tn;
        memcpy(x, xn, sizeof x);
    }
    return n;
}

static int cmp_crossing(const void *a, const void *b)
{
    double x = ((const crossing *)a)->t, y = ((const crossing *)b)->t;
    return x < y ? -1 : x > y;
}

/* The run's events with, for each, the first-order error of theta_dot at
 * the event: e(t_e) = Phi(t_e, t_k) e_k + (y_event - y_reint(t_e)), from
 * the propagated error e_k at the start t_k of the event's step (samples
 * come at step ends, after that step's events). */
typedef struct step_log {
    event_log ev;
    double e3[MAX_EVENTS];
    double epol_max; /* largest polisher error at an event, allowances */
    local_check lc;
    int nsteps;
    double t_end_of_step[4096];
} step_log;

static int log_step_end(double t, const double x[4], ss_phase_kind ph,
                        void *ctx)
{
    step_log *sl = ctx;
    assert_true(sl->nsteps < 4096);
    sl->t_end_of_step[sl->nsteps++] = t;
    return local_step(t, x, ph, &sl->lc);
}

static int log_step_event(const ss_smooth_event *ev, void *ctx)
{
    step_log *sl = ctx;
    local_check *lc = &sl->lc;
    double y[4], z[20], tt = lc->t_prev;
    ss_smooth_to_rotating(lc->p, ev->t, ev->x, y);
    memcpy(z, lc->y_prev, 4 * sizeof z[0]);
    for (int i = 0; i < 16; i++)
        z[4 + i] = i % 5 == 0;
    if (ev->t > tt) {
        assert_int_equal(gsl_odeiv2_driver_reset_hstart(lc->d, ev->t - tt),
                         GSL_SUCCESS);
        assert_int_equal(gsl_odeiv2_driver_apply(lc->d, &tt, ev->t, z),
                         GSL_SUCCESS);
    }
    double e3 = y[3] - z[3], epol = 0;
    for (int k = 0; k < 4; k++) {
        e3 += z[4 + 12 + k] * lc->e_pred[k];
        epol = fmax(epol, fabs(y[k] - z[k]) / (lc->tol * (1 + fabs(z[k]))));
    }
    /* The polisher (1/100 of the tolerance) is at least as accurate as a
     * main step from the same start. */
    if (epol > 1)
        fail_msg("event at %.15g: re-integrated state off by %g allowances",
                 ev->t, epol);
    sl->epol_max = fmax(sl->epol_max, epol);
    sl->e3[sl->ev.n] = e3;
    return log_event(ev, &sl->ev);
}

/* Events of a run at tol against dense sampling (every 1 ms) plus
 * bisection of an independent absolute-frame integration at 1e-12.
 * To first order the run's crossing is late by dt = -e3 / theta'' (e3 the
 * error of theta_dot there); the reference's own error is at most its
 * steps times 1e-12 (1 + |theta_dot - Omega_0|) on theta_dot.  Asserted:
 *     |t_run - t_ref + e3 / theta''| <= 0.1 |e3 / theta''|
 *                                      + e_ref / |theta''| + 1e-11 T,
 * and the events' phase bookkeeping.  eps: NAN for the automatic
 * threshold.  Returns the number of accepted steps that hold two
 * reversals. */
static int check_events(const ss_params *p, const double x0[4],
                        const char *stepper, double tol, double eps_opt,
                        const char *label)
{
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    o.stepper = stepper;
    o.rtol = o.atol = tol;
    o.max_steps = 100000;
    o.report_reversals = 1; /* the reference bisects all three levels */
    if (!isnan(eps_opt))
        o.eps_stick = eps_opt;
    static step_log sl;
    memset(&sl, 0, sizeof sl);
    gsl_odeiv2_system rsys;
    local_check_init(&sl.lc, p, tol, &rsys);
    const event_log *log = &sl.ev;
    o.on_event = log_step_event;
    o.on_sample = log_step_end;
    o.dt_out = 0;
    o.ctx = &sl;
    ss_smooth_result res;
    ss_error err;
    assert_int_equal(ss_smooth_run(p, 0.0, x0, T_END, &o, &res, &err), SS_OK);
    gsl_odeiv2_driver_free(sl.lc.d);
    assert_int_equal(sl.lc.n, res.stats.steps);
    double eps = res.eps_stick;
    if (isnan(eps_opt)) {
        double v;
        assert_int_equal(ss_smooth_friction_peak(p, &v, NULL, NULL), SS_OK);
        assert_true(eps == v);
    } else {
        assert_true(eps == eps_opt);
    }
    double levels[3] = {eps, 0.0, -eps};
    crossing ref[MAX_EVENTS];
    unsigned long nref_steps = 0;
    int nref = dense_crossings(p, x0, levels, 3, 1e-3, ref, MAX_EVENTS,
                               &nref_steps);
    qsort(ref, (size_t)nref, sizeof ref[0], cmp_crossing);
    int nrev = 0;
    for (int i = 0; i < log->n; i++)
        nrev += log->ev[i].kind == SS_SMOOTH_REVERSAL;
    assert_true(nrev >= 1); /* every scenario reverses */
    if (log->n != nref)
        fail_msg("%s: %d events located, dense sampling finds %d", label,
                 log->n, nref);
    assert_int_equal(res.stats.events, (unsigned long)log->n);
    ss_phase_kind phase = ss_smooth_classify(x0, eps);
    for (int i = 0; i < log->n; i++) {
        const ss_smooth_event *ev = &log->ev[i];
        assert_true(ev->level == ref[i].level);
        double f[4];
        assert_int_equal(ss_smooth_rhs(p, ev->t, ev->x, f), SS_OK);
        double a = fabs(f[3]), pred = -sl.e3[i] / f[3];
        double e_ref = (double)nref_steps * 1e-12 *
                       (1 + fabs(ev->x[3] - p->Omega_0));
        double bound = 0.1 * fabs(pred) + e_ref / a + 1e-11 * T_END;
        double d = ev->t - ref[i].t;
        print_message("%s event %2d: t %.12f level %+.4f %2d->%2d  dt %+.2e "
                      "predicted %+.2e  bound %.1e\n",
                      label, i, ev->t, ev->level, ev->from, ev->to, d, pred,
                      bound);
        if (!(fabs(d - pred) <= bound))
            fail_msg("%s event %d at %.15g: dense bisection gives %.15g "
                     "(dt %g, first-order prediction %g, bound %g)",
                     label, i, ev->t, ref[i].t, d, pred, bound);
        /* Consistency of the phase bookkeeping. */
        assert_int_equal(ev->from, phase);
        assert_int_equal(ev->to, ss_smooth_classify(ev->x, eps));
        assert_true(fabs(ev->x[3] - ev->level) <= 1e-6);
        assert_int_equal(ev->kind, ev->level == 0 ? SS_SMOOTH_REVERSAL
                                                  : SS_SMOOTH_THRESHOLD);
        assert_int_equal(ev->direction, f[3] > 0 ? 1 : -1);
        if (ev->kind == SS_SMOOTH_REVERSAL && eps > 0)
            assert_true(ev->from == SS_STICK && ev->to == SS_STICK);
        else
            assert_true(ev->from != ev->to);
        double u = p->k * (ev->x[0] - ev->x[2]) +
                   p->beta_v * (ev->x[1] - ev->x[3]);
        assert_true(fabs(ev->u - u) <= 1e-12 * (1 + fabs(u)));
        if (i > 0)
            assert_true(ev->t >= log->ev[i - 1].t);
        phase = ev->to;
    }
    assert_int_equal(res.phase, phase);
    print_message("%s: %d events, polisher error at most %.3g allowances\n",
                  label, log->n, sl.epol_max);
    /* Steps holding two reversals (into backspin and out again). */
    int doubles = 0;
    for (int k = 1; k < sl.nsteps; k++) {
        int in = 0;
        for (int i = 0; i < log->n; i++)
            in += log->ev[i].kind == SS_SMOOTH_REVERSAL &&
                  log->ev[i].t > sl.t_end_of_step[k - 1] &&
                  log->ev[i].t <= sl.t_end_of_step[k];
        doubles += in >= 2;
    }
    return doubles;
}

/* Scenarios that reverse: spinning backwards at first (x0 theta_dot = -5),
 * and for kappa_p = 50, kappa_i = 750 the slip-stick cycle, whose sticks
 * begin with a brief backspin.  With eps = 1e-3 the three levels are
 * crossed within 0.7 ms. */
static void events_vs_bisection(void **state)
{
    (void)state;
    ss_params p;
    double rest[4] = {0, 0, 0, 0}, spin[4] = {0, 13.09, 0, 13.09};
    double back[4] = {0, 0, 0, -5};
    table2(&p);
    check_events(&p, back, NULL, 1e-10, NAN, "table2/back");
    relaxation(&p);
    check_events(&p, spin, NULL, 1e-10, NAN, "kp50ki750/spin");
    check_events(&p, back, NULL, 1e-10, NAN, "kp50ki750/back");
    check_events(&p, rest, NULL, 1e-10, 1e-3, "kp50ki750/rest/eps1e-3");
    check_events(&p, rest, "msbdf", 1e-8, NAN, "kp50ki750/rest/msbdf");
}

/* Long steps: for J_T = 2000, the canonical run from rest reverses for
 * 7.5 ms near t = 24.81 s, inside one step of bsimp at 1e-8 and of rk4imp
 * at 1e-6; the extremum of theta_dot splits that step and both reversals
 * are found (the Hermite interpolant alone misses the bsimp case). */
static void events_within_one_step(void **state)
{
    (void)state;
    ss_params p;
    table2(&p);
    p.J_T = 2000;
    double rest[4] = {0, 0, 0, 0};
    int d = check_events(&p, rest, "bsimp", 1e-8, NAN, "JT2000/rest/bsimp");
    assert_true(d >= 1);
    d = check_events(&p, rest, "rk4imp", 1e-6, NAN, "JT2000/rest/rk4imp");
    assert_true(d >= 1);
}

/* eps_stick = 0: only reversals, between slip+ and slip-. */
static void events_without_stick(void **state)
{
    (void)state;
    ss_params p;
    relaxation(&p);
    double x0[4] = {0, 0, 0, -5};
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    o.eps_stick = 0;
    event_log log = {0};
    o.on_event = log_event;
    o.ctx = &log;
    ss_smooth_result res;
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, T_END, &o, &res, NULL), SS_OK);
    assert_true(res.eps_stick == 0);
    assert_true(log.n >= 2);
    for (int i = 0; i < log.n; i++) {
        assert_int_equal(log.ev[i].kind, SS_SMOOTH_REVERSAL);
        assert_true(log.ev[i].from == -log.ev[i].to);
        assert_true(log.ev[i].from != SS_STICK);
    }
    assert_int_equal(log.ev[0].from, SS_SLIP_NEG);
    /* No maximum of (6) (B = 0): the documented fallback threshold. */
    p.B = 0;
    ss_smooth_options_default(&o);
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, 1.0, &o, &res, NULL), SS_OK);
    assert_true(res.eps_stick == SS_SMOOTH_EPS_STICK_FALLBACK);
}

/* ---- Samples --------------------------------------------------------------- */

#define MAX_SAMPLES 400

typedef struct sample_log {
    int n;
    double t[MAX_SAMPLES], x[MAX_SAMPLES][4];
    ss_phase_kind phase[MAX_SAMPLES];
    double eps;
} sample_log;

static int log_sample(double t, const double x[4], ss_phase_kind ph,
                      void *ctx)
{
    sample_log *log = ctx;
    assert_true(log->n < MAX_SAMPLES);
    log->t[log->n] = t;
    memcpy(log->x[log->n], x, 4 * sizeof x[0]);
    log->phase[log->n] = ph;
    log->n++;
    return 0;
}

static int ignore_event(const ss_smooth_event *ev, void *ctx)
{
    (void)ev;
    (void)ctx;
    return 0;
}

static void samples_on_grid(void **state)
{
    (void)state;
    ss_params p;
    relaxation(&p);
    double x0[4] = {0, 0, 0, 0};
    const double tol = 1e-10, dt = 0.1;
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    o.rtol = o.atol = tol;
    ss_smooth_result plain, sampled;
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, T_END, &o, &plain, NULL),
                     SS_OK);
    sample_log log = {0};
    o.on_sample = log_sample;
    o.on_event = ignore_event;
    o.ctx = &log;
    o.dt_out = dt;
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, T_END, &o, &sampled, NULL),
                     SS_OK);
    /* The trajectory does not depend on sampling or events. */
    assert_memory_equal(plain.x, sampled.x, sizeof plain.x);
    assert_int_equal(plain.stats.steps, sampled.stats.steps);
    assert_int_equal(plain.stats.rhs_evals, sampled.stats.rhs_evals);
    assert_int_equal(log.n, 301);
    assert_int_equal(sampled.stats.samples, 301);
    assert_true(log.t[300] == T_END);
    assert_memory_equal(log.x[300], sampled.x, sizeof sampled.x);
    double xi[4], ti = 0;
    memcpy(xi, x0, sizeof xi);
    for (int k = 0; k < log.n; k++) {
        if (k < 300)
            assert_true(log.t[k] == 0.0 + k * dt);
        assert_int_equal(log.phase[k],
                         ss_smooth_classify(log.x[k], sampled.eps_stick));
        /* Against the independent absolute-frame integration, within the
         * sum of the per-step allowances (steps so far <= all steps). */
        abs_integrate(&p, ti, xi, log.t[k], xi, NULL);
        ti = log.t[k];
        double y[4], yr[4];
        ss_smooth_to_rotating(&p, ti, log.x[k], y);
        ss_smooth_to_rotating(&p, ti, xi, yr);
        for (int i = 0; i < 4; i++) {
            double e = fabs(y[i] - yr[i]) / (tol * (1 + fabs(yr[i])));
            if (e > (double)sampled.stats.steps)
                fail_msg("sample %d (t = %g) component %d: E = %g", k, ti, i,
                         e);
        }
    }
    /* dt_out = 0: a sample at t0 and at every step end. */
    log.n = 0;
    o.dt_out = 0;
    o.on_event = NULL;
    o.rtol = o.atol = 1e-6;
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, 3.0, &o, &sampled, NULL),
                     SS_OK);
    assert_int_equal((unsigned long)log.n, sampled.stats.steps + 1);
    assert_true(log.t[0] == 0 && log.t[log.n - 1] == 3.0);
    for (int k = 1; k < log.n; k++)
        assert_true(log.t[k] > log.t[k - 1]);
}

/* ---- Failures -------------------------------------------------------------- */

typedef struct last_sample {
    double t, x[4];
    int n;
    ss_params *inject; /* set W = NaN once t >= t_inject */
    double t_inject;
    volatile sig_atomic_t *stop;
    double t_stop;
} last_sample;

static int keep_last(double t, const double x[4], ss_phase_kind ph,
                     void *ctx)
{
    (void)ph;
    last_sample *ls = ctx;
    ls->t = t;
    memcpy(ls->x, x, sizeof ls->x);
    ls->n++;
    if (ls->inject && t >= ls->t_inject)
        ls->inject->W = NAN; /* past validation: parameters are read live */
    if (ls->stop && t >= ls->t_stop)
        *ls->stop = 1; /* as a SIGINT handler would */
    return 0;
}

/* With dt_out = 0 the last sample is the last accepted state: the failing
 * run must hand back exactly that. */
static void assert_last_good(const ss_smooth_result *res,
                             const last_sample *ls)
{
    assert_true(ls->n > 1);
    assert_true(res->t == ls->t);
    assert_memory_equal(res->x, ls->x, sizeof ls->x);
    for (int i = 0; i < 4; i++)
        assert_true(isfinite(res->x[i]));
}

static void failure_step_underflow(void **state)
{
    (void)state;
    /* Huge A, B: W F'(0) / J_B ~ 8e6 /s in stick, beyond rk8pd's stability
     * for any step that still changes t = 1e11 (ulp 1.5e-5 s). */
    ss_params p;
    table2(&p);
    p.A = 1e6;
    p.B = 1e6;
    double t0 = 1e11, w = p.Omega_0;
    double x0[4] = {w * t0, w, w * t0, w};
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    last_sample ls = {0};
    o.on_sample = keep_last;
    o.ctx = &ls;
    ss_smooth_result res;
    ss_error err;
    assert_int_equal(ss_smooth_run(&p, t0, x0, t0 + T_END, &o, &res, &err),
                     SS_ESTEP);
    assert_true(res.t > t0 && res.t < t0 + T_END);
    assert_last_good(&res, &ls);
    assert_non_null(strstr(err.message, "underflow"));
    assert_int_equal(err.status, SS_ESTEP);

    /* The same stiffness at t0 = 0 with hmin = 1e-6. */
    double x1[4] = {0, w, 0, w};
    ls = (last_sample){0};
    o.hmin = 1e-6;
    assert_int_equal(ss_smooth_run(&p, 0.0, x1, T_END, &o, &res, &err),
                     SS_ESTEP);
    assert_true(res.t > 0 && res.t < T_END);
    assert_last_good(&res, &ls);
    assert_non_null(strstr(err.message, "hmin"));

    /* An implicit stepper copes (in about 450 steps). */
    o.hmin = 0;
    o.max_steps = 100000;
    o.stepper = "msbdf";
    ls = (last_sample){0};
    assert_int_equal(ss_smooth_run(&p, 0.0, x1, T_END, &o, &res, &err), SS_OK);
}

static void failure_nan_parameter(void **state)
{
    (void)state;
    const char *steppers[] = {"rk8pd", "rk4imp", "msbdf", "bsimp"};
    for (int k = 0; k < 4; k++) {
        ss_params p;
        relaxation(&p);
        double x0[4] = {0, 0, 0, 0};
        ss_smooth_options o;
        ss_smooth_options_default(&o);
        o.stepper = steppers[k];
        o.max_steps = 100000;
        last_sample ls = {0};
        ls.inject = &p;
        ls.t_inject = 5.0;
        o.on_sample = keep_last;
        o.ctx = &ls;
        ss_smooth_result res;
        ss_error err;
        assert_int_equal(ss_smooth_run(&p, 0.0, x0, T_END, &o, &res, &err),
                         SS_ENUMERIC);
        assert_true(res.t >= 5.0 && res.t < T_END);
        assert_last_good(&res, &ls);
        assert_non_null(strstr(err.message, "non-finite"));
    }
}

static void interrupt_and_budget(void **state)
{
    (void)state;
    ss_params p;
    relaxation(&p);
    double x0[4] = {0, 0, 0, 0};
    volatile sig_atomic_t stop = 0;
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    last_sample ls = {0};
    ls.stop = &stop;
    ls.t_stop = 3.0;
    o.on_sample = keep_last;
    o.ctx = &ls;
    o.stop = &stop;
    ss_smooth_result res;
    ss_error err;
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, T_END, &o, &res, &err),
                     SS_EINTERRUPT);
    assert_true(res.t >= 3.0 && res.t < T_END);
    assert_last_good(&res, &ls);

    ls = (last_sample){0};
    o.stop = NULL;
    o.max_steps = 50;
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, T_END, &o, &res, &err),
                     SS_EMAXITER);
    assert_int_equal(res.stats.steps, 50);
    assert_last_good(&res, &ls);
}

static int stop_at_first(const ss_smooth_event *ev, void *ctx)
{
    *(ss_smooth_event *)ctx = *ev;
    return 42;
}

static void callback_stops_run(void **state)
{
    (void)state;
    ss_params p;
    table2(&p);
    double x0[4] = {0, 0, 0, 0};
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    ss_smooth_event ev;
    o.on_event = stop_at_first;
    o.ctx = &ev;
    ss_smooth_result res;
    assert_int_equal(ss_smooth_run(&p, 0.0, x0, T_END, &o, &res, NULL), 42);
    assert_true(res.t == ev.t);
    assert_memory_equal(res.x, ev.x, sizeof ev.x);
    /* The first unstick of the canonical run (sec. 4.1: "after t ~ 5 s"):
     * the bit leaves the rising branch once u exceeds W F(v*). */
    double Fpk;
    assert_int_equal(ss_smooth_friction_peak(&p, NULL, &Fpk, NULL), SS_OK);
    assert_int_equal(ev.from, SS_STICK);
    assert_int_equal(ev.to, SS_SLIP_POS);
    assert_true(ev.u > p.W * Fpk);
    assert_true(ev.t > 3.0 && ev.t < 6.0);
}

static void invalid_input(void **state)
{
    (void)state;
    ss_params p;
    table2(&p);
    double x0[4] = {0, 0, 0, 0}, bad[4] = {0, NAN, 0, 0};
    ss_smooth_options o;
    ss_smooth_result res;
    ss_error err;
    ss_smooth_options_default(&o);
    o.stepper = "euler";
    assert_int_equal(ss_smooth_run(&p, 0, x0, 1, &o, &res, &err), SS_EINVAL);
    assert_non_null(strstr(err.message, "euler"));
    ss_smooth_options_default(&o);
    o.polisher = "rk9";
    assert_int_equal(ss_smooth_run(&p, 0, x0, 1, &o, &res, &err), SS_EINVAL);
    ss_smooth_options_default(&o);
    o.rtol = 1e-18;
    assert_int_equal(ss_smooth_run(&p, 0, x0, 1, &o, &res, &err), SS_EINVAL);
    o.rtol = -1;
    assert_int_equal(ss_smooth_run(&p, 0, x0, 1, &o, &res, &err), SS_EINVAL);
    ss_smooth_options_default(&o);
    o.eps_stick = -0.5;
    assert_int_equal(ss_smooth_run(&p, 0, x0, 1, &o, &res, &err), SS_EINVAL);
    ss_smooth_options_default(&o);
    o.dt_out = NAN;
    assert_int_equal(ss_smooth_run(&p, 0, x0, 1, &o, &res, &err), SS_EINVAL);
    ss_smooth_options_default(&o);
    o.event_rtol = 0;
    assert_int_equal(ss_smooth_run(&p, 0, x0, 1, &o, &res, &err), SS_EINVAL);
    assert_int_equal(ss_smooth_run(&p, 0, bad, 1, NULL, &res, &err),
                     SS_EINVAL);
    assert_int_equal(ss_smooth_run(&p, 1, x0, 0, NULL, &res, &err), SS_EINVAL);
    ss_params q = p;
    q.S_f = q.C_f / 2;
    assert_int_equal(ss_smooth_run(&q, 0, x0, 1, NULL, &res, &err), SS_EINVAL);
    /* t_end = t0: nothing to do. */
    assert_int_equal(ss_smooth_run(&p, 2, x0, 2, NULL, &res, &err), SS_OK);
    assert_true(res.t == 2);
    assert_memory_equal(res.x, x0, sizeof x0);
    /* NULL result and error are allowed. */
    assert_int_equal(ss_smooth_run(&p, 0, x0, 0.5, NULL, NULL, NULL), SS_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stepper_table),
        cmocka_unit_test(jacobian_vs_differences),
        cmocka_unit_test(frames_agree),
        cmocka_unit_test(friction_peak),
        cmocka_unit_test(steady_state),
        cmocka_unit_test(steppers_table2),
        cmocka_unit_test(steppers_relaxation),
        cmocka_unit_test(events_vs_bisection),
        cmocka_unit_test(events_within_one_step),
        cmocka_unit_test(events_without_stick),
        cmocka_unit_test(samples_on_grid),
        cmocka_unit_test(failure_step_underflow),
        cmocka_unit_test(failure_nan_parameter),
        cmocka_unit_test(interrupt_and_budget),
        cmocka_unit_test(callback_stops_run),
        cmocka_unit_test(invalid_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
