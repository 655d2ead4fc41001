/* smooth_rhs.c: the smooth friction model, eqs. (1)-(4) with (6): right-hand
 * side, analytic Jacobian, the friction maximum, and the steady state with
 * the eigenvalues of its linearisation. */
#include <math.h>
#include <string.h>
#include <lapacke.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include "stickslip/friction.h"
#include "stickslip/smooth.h"
#include "gsl_calls.h"

/* Transmitted torque (4) from deviations or absolute states alike: both the
 * angle and the speed differences are frame-independent. */
static double torque(const ss_params *p, const double y[4])
{
    return p->k * (y[0] - y[2]) + p->beta_v * (y[1] - y[3]);
}

static int all_finite(const double v[], int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Rotating frame y = (p, p', q, q'):
 *     J_T p'' = -(kappa_p p' + kappa_i p + u)            (1), (3)
 *     J_B q'' = u - W F(q' + Omega_0)                    (2), (6)      */
int ss_smooth_rotating_rhs(const ss_params *p, const double y[4],
                           double dydt[4])
{
    double u = torque(p, y);
    double F = ss_friction_smooth(p, y[3] + p->Omega_0);
    dydt[0] = y[1];
    dydt[1] = -(p->kappa_p * y[1] + p->kappa_i * y[0] + u) / p->J_T;
    dydt[2] = y[3];
    dydt[3] = (u - p->W * F) / p->J_B;
    return all_finite(dydt, 4) ? SS_OK : SS_ENUMERIC;
}

/* d f / d y, row-major.  Only the bit's damping depends on the state:
 * d q''/d q' = -(beta_v + W F'(theta_dot)) / J_B. */
void ss_smooth_rotating_jacobian(const ss_params *p, const double y[4],
                                 double J[16])
{
    double dF = ss_friction_smooth_deriv(p, y[3] + p->Omega_0);
    memset(J, 0, 16 * sizeof J[0]);
    J[0 * 4 + 1] = 1.0;
    J[1 * 4 + 0] = -(p->kappa_i + p->k) / p->J_T;
    J[1 * 4 + 1] = -(p->kappa_p + p->beta_v) / p->J_T;
    J[1 * 4 + 2] = p->k / p->J_T;
    J[1 * 4 + 3] = p->beta_v / p->J_T;
    J[2 * 4 + 3] = 1.0;
    J[3 * 4 + 0] = p->k / p->J_B;
    J[3 * 4 + 1] = p->beta_v / p->J_B;
    J[3 * 4 + 2] = -p->k / p->J_B;
    J[3 * 4 + 3] = -(p->beta_v + p->W * dF) / p->J_B;
}

void ss_smooth_to_rotating(const ss_params *p, double t, const double x[4],
                           double y[4])
{
    double w = p->Omega_0;
    y[0] = x[0] - w * t;
    y[1] = x[1] - w;
    y[2] = x[2] - w * t;
    y[3] = x[3] - w;
}

void ss_smooth_from_rotating(const ss_params *p, double t, const double y[4],
                             double x[4])
{
    double w = p->Omega_0;
    x[0] = y[0] + w * t;
    x[1] = y[1] + w;
    x[2] = y[2] + w * t;
    x[3] = y[3] + w;
}

/* Absolute frame: x' = (alpha', alpha'', theta', theta''), the accelerations
 * being those of the deviations. */
int ss_smooth_rhs(const ss_params *p, double t, const double x[4],
                  double dxdt[4])
{
    double y[4], dy[4];
    ss_smooth_to_rotating(p, t, x, y);
    int st = ss_smooth_rotating_rhs(p, y, dy);
    dxdt[0] = x[1];
    dxdt[1] = dy[1];
    dxdt[2] = x[3];
    dxdt[3] = dy[3];
    return st == SS_OK && all_finite(dxdt, 4) ? SS_OK : SS_ENUMERIC;
}

void ss_smooth_jacobian(const ss_params *p, double t, const double x[4],
                        double dfdx[16], double dfdt[4])
{
    double y[4];
    ss_smooth_to_rotating(p, t, x, y);
    ss_smooth_rotating_jacobian(p, y, dfdx);
    if (dfdt) {
        /* alpha'' contains -kappa_i (alpha - Omega_0 t) / J_T. */
        dfdt[0] = 0.0;
        dfdt[1] = p->kappa_i * p->Omega_0 / p->J_T;
        dfdt[2] = 0.0;
        dfdt[3] = 0.0;
    }
}

/* ---- Friction maximum ---------------------------------------------------- */

static double friction_slope(double v, void *params)
{
    return ss_friction_smooth_deriv(params, v);
}

/* F'(0) = beta (1 + A) > 0.  Scan v on a geometric grid (ratio 1.05, from
 * 1e-6 to 1e4) for the first sign change of F', then polish with Brent.  The
 * grid is fine enough that two roots of F' closer than 5 % are the only
 * ones it can step over. */
int ss_smooth_friction_peak(const ss_params *p, double *v_peak,
                            double *F_peak, ss_error *err)
{
    if (!p)
        return ss_error_set(err, SS_EINVAL, "parameters are NULL");
    if (!(p->A > 0) || !(p->B > 0))
        return ss_error_set(err, SS_EDOMAIN,
                            "friction profile (6) has no maximum for A = %g, "
                            "B = %g (both must be positive)",
                            p->A, p->B);
    double lo = 0.0, hi = 1e-6;
    double flo = ss_friction_smooth_deriv(p, lo);
    double fhi = ss_friction_smooth_deriv(p, hi);
    while (fhi > 0 && hi < 1e4) {
        lo = hi;
        flo = fhi;
        hi *= 1.05;
        fhi = ss_friction_smooth_deriv(p, hi);
    }
    if (!(flo > 0) || !(fhi <= 0))
        return ss_error_set(err, SS_EDOMAIN,
                            "friction profile (6) rises up to %g rad/s: no "
                            "maximum (A = %g, B = %g)",
                            hi, p->A, p->B);
    double v = hi;
    if (fhi < 0) {
        gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
        if (!s)
            return ss_error_set(err, SS_ENOMEM, "cannot allocate a root solver");
        gsl_function fn = {friction_slope, (void *)p};
        ss_gsl_fn G;
        ss__gsl_fn_init(&G, &fn);
        int st = ss__root_set(s, &G, lo, hi), iter = 0;
        while (st == GSL_SUCCESS && iter++ < 200) {
            st = ss__root_iterate(s, &G);
            if (st != GSL_SUCCESS)
                break;
            st = ss__root_test_interval(gsl_root_fsolver_x_lower(s),
                                        gsl_root_fsolver_x_upper(s), 0.0,
                                        1e-15);
            if (st == GSL_SUCCESS)
                break;
            if (st == GSL_CONTINUE)
                st = GSL_SUCCESS;
        }
        v = gsl_root_fsolver_root(s);
        gsl_root_fsolver_free(s);
        if (st != GSL_SUCCESS)
            return ss_error_set(err, SS_EGSL,
                                "friction maximum: Brent failed (%s)",
                                gsl_strerror(st));
    }
    if (v_peak)
        *v_peak = v;
    if (F_peak)
        *F_peak = ss_friction_smooth(p, v);
    return SS_OK;
}

/* ---- Steady state -------------------------------------------------------- */

static int cmp_eig(const double re[4], const double im[4], int i, int j)
{
    if (re[i] != re[j])
        return re[i] < re[j] ? -1 : 1;
    return im[i] < im[j] ? -1 : im[i] > im[j] ? 1 : 0;
}

/* Substituting alpha = Omega_0 t + d_1, theta = Omega_0 t + d_2 in (1)-(4):
 * (2) gives u = W F(Omega_0), (1) gives kappa_i d_1 + u = 0, (4) gives
 * u = k (d_1 - d_2).  (The smooth analogue of eq. (21), with the sign of
 * ERRATA item 2.) */
int ss_smooth_steady_state(const ss_params *p, ss_smooth_steady *s,
                           ss_error *err)
{
    if (!p || !s)
        return ss_error_set(err, SS_EINVAL, "NULL argument");
    int st = ss_params_check(p, err);
    if (st != SS_OK)
        return st;
    if (p->kappa_i == 0)
        return ss_error_set(err, SS_EDOMAIN,
                            "kappa_i = 0: the steady offset of alpha is "
                            "arbitrary (no unique steady state)");
    memset(s, 0, sizeof *s);
    s->u = p->W * ss_friction_smooth(p, p->Omega_0);
    s->friction_slope = p->W * ss_friction_smooth_deriv(p, p->Omega_0);
    s->d[0] = -s->u / p->kappa_i;
    s->d[1] = s->d[0] - s->u / p->k;
    double y[4] = {s->d[0], 0.0, s->d[1], 0.0}, a[16];
    ss_smooth_rotating_jacobian(p, y, s->jacobian);
    memcpy(a, s->jacobian, sizeof a);
    double wr[4], wi[4];
    lapack_int info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 4, a, 4, wr,
                                    wi, NULL, 1, NULL, 1);
    if (info != 0)
        return ss_error_set(err, SS_ELAPACK,
                            "dgeev failed on the steady-state Jacobian "
                            "(info = %d)",
                            (int)info);
    int order[4] = {0, 1, 2, 3};
    for (int i = 1; i < 4; i++) /* insertion sort, 4 items */
        for (int j = i; j > 0 && cmp_eig(wr, wi, order[j], order[j - 1]) < 0;
             j--) {
            int tmp = order[j];
            order[j] = order[j - 1];
            order[j - 1] = tmp;
        }
    s->stable = 1;
    for (int i = 0; i < 4; i++) {
        s->lambda_re[i] = wr[order[i]];
        s->lambda_im[i] = wi[order[i]];
        if (!(s->lambda_re[i] < 0))
            s->stable = 0;
    }
    return SS_OK;
}

ss_phase_kind ss_smooth_classify(const double x[4], double eps)
{
    double v = x[3];
    if (v >= eps)
        return SS_SLIP_POS;
    if (v <= -eps)
        return SS_SLIP_NEG;
    return SS_STICK;
}
