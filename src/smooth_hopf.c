/* smooth_hopf.c: the smooth model's equilibrium branch (steady rotation,
 * explicit: ss_smooth_steady_state) swept in one parameter, its Hopf points
 * (a complex pair of the linearisation crossing the imaginary axis,
 * located by Brent on the largest real part), and the small cycle born
 * there (see stickslip/smooth_cycles.h). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <complex.h>
#include <lapacke.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include "stickslip/smooth_cycles.h"
#include "gsl_calls.h"

static int set_param(const ss_params *p, int index, double mu, ss_params *q,
                     ss_error *err)
{
    *q = *p;
    const char *name = ss_param_name(index);
    if (!name)
        return ss_error_set(err, SS_EINVAL, "parameter index %d", index);
    return ss_params_set(q, name, mu, err);
}

int ss_smooth_leading_eigenvalue(const ss_params *p, int index, double mu,
                                 double *re, double *im, ss_error *err)
{
    ss_params q;
    ss_smooth_steady s;
    int st = set_param(p, index, mu, &q, err);
    if (st == SS_OK)
        st = ss_smooth_steady_state(&q, &s, err);
    if (st != SS_OK)
        return st;
    /* sorted by real part, then imaginary part: the last is the leading
     * one, with Im >= 0 for a pair */
    *re = s.lambda_re[3];
    if (im)
        *im = s.lambda_im[3];
    return SS_OK;
}

typedef struct lead_fn {
    const ss_params *p;
    int index, failed;
    ss_error *err;
} lead_fn;

static double lead_eval(double mu, void *v)
{
    lead_fn *l = v;
    double re;
    if (ss_smooth_leading_eigenvalue(l->p, l->index, mu, &re, NULL, l->err)
        != SS_OK) {
        l->failed = 1;
        return NAN;
    }
    return re;
}

/* Critical eigenvector of J for the eigenvalue closest to i omega. */
static int critical_vector(const double J[16], double omega, double v_re[4],
                           double v_im[4], ss_error *err)
{
    double a[16], wr[4], wi[4], vr[16];
    memcpy(a, J, sizeof a);
    lapack_int info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'V', 4, a, 4, wr,
                                    wi, NULL, 1, vr, 4);
    if (info != 0)
        return ss_error_set(err, SS_ELAPACK, "dgeev (eigenvectors) failed "
                                             "(info = %d)", (int)info);
    int best = -1;
    double bd = HUGE_VAL;
    for (int j = 0; j < 4; j++)
        if (wi[j] > 0) {
            double d = hypot(wr[j], wi[j] - omega);
            if (d < bd)
                bd = d, best = j;
        }
    if (best < 0)
        return ss_error_set(err, SS_EDOMAIN, "no complex eigenvalue");
    /* LAPACK: column best is Re v, column best + 1 is Im v */
    double complex v[4];
    for (int i = 0; i < 4; i++)
        v[i] = vr[4 * i + best] + I * vr[4 * i + best + 1];
    if (cabs(v[3]) == 0)
        return ss_error_set(err, SS_EDOMAIN, "the critical mode does not "
                                             "move theta_dot");
    double complex s = v[3];
    for (int i = 0; i < 4; i++) {
        v[i] /= s;
        v_re[i] = creal(v[i]);
        v_im[i] = cimag(v[i]);
    }
    return SS_OK;
}

int ss_smooth_hopf_locate(const ss_params *p, int index, double mu_a,
                          double mu_b, double rel_tol, ss_smooth_hopf *h,
                          ss_error *err)
{
    if (!p || !h)
        return ss_error_set(err, SS_EINVAL, "NULL argument");
    if (!(rel_tol > 0))
        rel_tol = 1e-12;
    lead_fn l = {p, index, 0, err};
    double fa = lead_eval(mu_a, &l), fb = lead_eval(mu_b, &l);
    if (l.failed)
        return err ? err->status : SS_EINVAL;
    if ((fa > 0) == (fb > 0) && fa != 0 && fb != 0)
        return ss_error_set(err, SS_NEVER, "no sign change of the leading "
                            "real part on [%g, %g]", mu_a, mu_b);
    double mu;
    if (fa == 0)
        mu = mu_a;
    else if (fb == 0)
        mu = mu_b;
    else {
        gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
        if (!s)
            return ss_error_set(err, SS_ENOMEM, "root solver");
        gsl_function fn = {lead_eval, &l};
        ss_gsl_fn G;
        ss__gsl_fn_init(&G, &fn);
        double lo = fmin(mu_a, mu_b), hi = fmax(mu_a, mu_b);
        int st = ss__root_set(s, &G, lo, hi), it = 0;
        while (st == GSL_SUCCESS && it++ < 200 && !l.failed) {
            st = ss__root_iterate(s, &G);
            lo = gsl_root_fsolver_x_lower(s);
            hi = gsl_root_fsolver_x_upper(s);
            if (hi - lo <= rel_tol * fmax(fabs(lo), fabs(hi)) + DBL_MIN)
                break;
        }
        mu = gsl_root_fsolver_root(s);
        gsl_root_fsolver_free(s);
        if (l.failed)
            return err ? err->status : SS_EINVAL;
        if (st != GSL_SUCCESS || it > 200)
            return ss_error_set(err, SS_EMAXITER, "Hopf point: Brent "
                                "failed on [%g, %g]", mu_a, mu_b);
    }
    memset(h, 0, sizeof *h);
    ss_params q;
    int st = set_param(p, index, mu, &q, err);
    if (st == SS_OK)
        st = ss_smooth_steady_state(&q, &h->steady, err);
    if (st != SS_OK)
        return st;
    h->param = mu;
    h->omega = h->steady.lambda_im[3];
    if (!(h->omega > 0))
        return ss_error_set(err, SS_NEVER, "the leading eigenvalue crossing "
                            "0 at %.17g is real (not a Hopf point)", mu);
    h->period = 2 * M_PI / h->omega;
    double dm = 1e-6 * fmax(1.0, fabs(mu));
    h->growth_slope = (lead_eval(mu + dm, &l) - lead_eval(mu - dm, &l))
                      / (2 * dm);
    return critical_vector(h->steady.jacobian, h->omega, h->v_re, h->v_im,
                           err);
}

static void equilibrium_point(const ss_smooth_steady *s, double mu,
                              double omega0, ss_cont_point *pt)
{
    memset(pt, 0, sizeof *pt);
    pt->param = mu;
    pt->x[0] = s->d[0];
    pt->x[1] = 0;
    pt->x[2] = s->d[1];
    pt->nmult = 4;
    pt->max_abs_multiplier = -HUGE_VAL;
    for (int i = 0; i < 4; i++) {
        pt->mult_re[i] = s->lambda_re[i];
        pt->mult_im[i] = s->lambda_im[i];
        pt->max_abs_multiplier = fmax(pt->max_abs_multiplier,
                                      s->lambda_re[i]);
    }
    pt->stable = s->stable;
    pt->period = 0;
    pt->max_theta_dot = omega0;
    snprintf(pt->sequence, sizeof pt->sequence, "steady");
}

int ss_smooth_equilibrium_sweep(const ss_params *p, const char *name,
                                double from, double to, int npoints,
                                ss_smooth_equilibrium_fn on_point, void *ctx,
                                ss_smooth_hopf *hopf, int nhopf_max,
                                int *nhopf, ss_error *err)
{
    int index = ss_param_index(name);
    if (!p || index < 0)
        return ss_error_set(err, SS_EINVAL, "unknown parameter '%s'",
                            name ? name : "(null)");
    if (npoints < 2)
        npoints = 2;
    if (nhopf)
        *nhopf = 0;
    double prev_mu = from, prev_re = 0;
    for (int k = 0; k < npoints; k++) {
        double mu = from + (to - from) * k / (npoints - 1);
        ss_params q;
        ss_smooth_steady s;
        int st = set_param(p, index, mu, &q, err);
        if (st == SS_OK)
            st = ss_smooth_steady_state(&q, &s, err);
        if (st != SS_OK)
            return st;
        double re = s.lambda_re[3];
        if (k > 0 && (re > 0) != (prev_re > 0)) {
            ss_smooth_hopf h;
            ss_error e2;
            st = ss_smooth_hopf_locate(p, index, prev_mu, mu, 1e-12, &h,
                                       &e2);
            if (st == SS_OK) {
                if (hopf && nhopf && *nhopf < nhopf_max)
                    hopf[(*nhopf)++] = h;
                else if (nhopf && !hopf)
                    (*nhopf)++;
                if (on_point) {
                    /* Omega_0 at the Hopf point itself (the continued
                     * parameter may be Omega_0) */
                    ss_cont_point pt;
                    ss_params qh;
                    if ((st = set_param(p, index, h.param, &qh, err))
                        != SS_OK)
                        return st;
                    equilibrium_point(&h.steady, h.param, qh.Omega_0, &pt);
                    pt.period = h.period;
                    pt.label = "hopf";
                    if ((st = on_point(&pt, ctx)) != 0)
                        return st;
                }
            } else if (st < 0)
                return ss_error_set(err, st, "%s", e2.message);
        }
        if (on_point) {
            ss_cont_point pt;
            equilibrium_point(&s, mu, q.Omega_0, &pt);
            if ((st = on_point(&pt, ctx)) != 0)
                return st;
        }
        prev_mu = mu;
        prev_re = re;
    }
    return SS_OK;
}

/* ---- the cycle born at a Hopf point ------------------------------------ */

/* Unknowns (x, mu): P(x; mu) - x = 0, w . (x - x_H) = a |w|^2, with
 * w = Im v (restricted to (p, p', q)): the guess x_H + a w lies on the
 * section q' = 0 with q'' > 0 (v scaled to v_4 = 1, the linear flow
 * Re(v e^{i (omega t - pi/2)}) = Im v at t = 0 moves q' upward). */
int ss_smooth_hopf_cycle(const ss_params *p, int index,
                         const ss_smooth_cycle_opts *opt,
                         const ss_smooth_hopf *h, double amplitude,
                         double *mu_out, ss_smooth_orbit *o, ss_error *err)
{
    if (!p || !h || !o || !mu_out)
        return ss_error_set(err, SS_EINVAL, "NULL argument");
    if (!(amplitude > 0))
        amplitude = 1e-2;
    ss_smooth_cycle_opts op;
    if (opt)
        op = *opt;
    else
        ss_smooth_cycle_opts_default(&op);
    op.level = NAN;  /* the section through the steady state: q' = 0 */
    double xH[3] = {h->steady.d[0], 0, h->steady.d[1]};
    double w[3] = {h->v_im[0], h->v_im[1], h->v_im[2]};
    double ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    double x[3], mu = h->param;
    for (int i = 0; i < 3; i++)
        x[i] = xH[i] + amplitude * w[i];
    double tol = op.newton_tol > 0 ? op.newton_tol : 1e-9;
    for (int it = 0; it < 40; it++) {
        ss_params q;
        double Px[3], DP[9], Pp[3], Pm[3];
        int st = set_param(p, index, mu, &q, err);
        if (st == SS_OK)
            st = ss_smooth_return_map(&q, &op, x, Px, DP, NULL, err);
        double dm = 1e-6 * fmax(1.0, fabs(mu));
        if (st == SS_OK)
            st = set_param(p, index, mu + dm, &q, err);
        if (st == SS_OK)
            st = ss_smooth_return_map(&q, &op, x, Pp, NULL, NULL, err);
        if (st == SS_OK)
            st = set_param(p, index, mu - dm, &q, err);
        if (st == SS_OK)
            st = ss_smooth_return_map(&q, &op, x, Pm, NULL, NULL, err);
        if (st != SS_OK)
            return st;
        double A[16], b[4];
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++)
                A[4 * i + j] = DP[3 * i + j] - (i == j);
            A[4 * i + 3] = (Pp[i] - Pm[i]) / (2 * dm);
            b[i] = -(Px[i] - x[i]);
        }
        b[3] = -(w[0] * (x[0] - xH[0]) + w[1] * (x[1] - xH[1])
                 + w[2] * (x[2] - xH[2]) - amplitude * ww);
        for (int j = 0; j < 3; j++)
            A[12 + j] = w[j];
        A[15] = 0;
        lapack_int ipiv[4];
        if (LAPACKE_dgesv(LAPACK_ROW_MAJOR, 4, 1, A, 4, ipiv, b, 1) != 0)
            return ss_error_set(err, SS_EDOMAIN, "Hopf cycle: singular "
                                "bordered system (degenerate Hopf point?)");
        for (int i = 0; i < 3; i++)
            x[i] += b[i];
        mu += b[3];
        double nx = fmax(fabs(b[0]), fmax(fabs(b[1]), fabs(b[2])));
        if (nx <= tol * (1 + fabs(xH[0])) && fabs(b[3]) <= tol * (1 + fabs(mu)))
            break;
        if (it == 39)
            return ss_error_set(err, SS_EMAXITER, "Hopf cycle: Newton did "
                                "not converge");
    }
    ss_params q;
    int st = set_param(p, index, mu, &q, err);
    if (st == SS_OK)
        st = ss_smooth_orbit_newton(&q, &op, x, o, err);
    if (st != SS_OK)
        return st;
    *mu_out = mu;
    return SS_OK;
}
