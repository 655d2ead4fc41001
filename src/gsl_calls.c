/* gsl_calls.c: GSL's calls behind the checks GSL would make with
 * gsl_error (why: gsl_calls.h).  Each check is the condition of the
 * GSL_ERROR it stands for, in GSL's order (roots/fsolver.c, roots/brent.c,
 * roots/convergence.c, min/fsolver.c, min/brent.c, min/convergence.c,
 * ode-initval2/driver.c, evolve.c, cstd.c), and returns GSL's code. */
#include <math.h>
#include <setjmp.h>
#include <stddef.h>
#include "gsl_calls.h"

/* The value GSL sees: a bracket value evaluated before the set-up, or
 * the function's own, never a non-finite one.  GSL's solvers reject
 * those by gsl_error and return GSL_EBADFUNC at once; here the solver's
 * call is left at the same point, by longjmp back to the wrapper that
 * made it (GSL holds nothing there: no allocation, no lock), so that its
 * state is what GSL's own return would have left. */
static double guarded(double x, void *params)
{
    ss_gsl_fn *g = params;
    for (int i = 0; i < g->nmemo; i++)
        if (g->mx[i] == x)
            return g->mf[i];
    double v = GSL_FN_EVAL(&g->user, x);
    if (!isfinite(v)) {
        g->bad = 1;
        if (g->armed)
            longjmp(g->jb, 1);
        return 0; /* (unreachable: every call through GSL is armed) */
    }
    return v;
}

void ss__gsl_fn_init(ss_gsl_fn *g, const gsl_function *user)
{
    g->user = *user;
    g->fn.function = guarded;
    g->fn.params = g;
    g->bad = 0;
    g->armed = 0;
    g->nmemo = 0;
}

/* f(x) into the memo; GSL_EBADFUNC when not finite */
static int memo_eval(ss_gsl_fn *g, double x)
{
    double v = GSL_FN_EVAL(&g->user, x);
    if (!isfinite(v))
        return GSL_EBADFUNC;
    g->mx[g->nmemo] = x;
    g->mf[g->nmemo++] = v;
    return GSL_SUCCESS;
}

int ss__root_set(gsl_root_fsolver *s, ss_gsl_fn *g, double lo, double hi)
{
    g->bad = 0;
    g->nmemo = 0;
    if (lo > hi)
        return GSL_EINVAL;
    int st = memo_eval(g, lo);
    if (st == GSL_SUCCESS)
        st = memo_eval(g, hi);
    if (st != GSL_SUCCESS) {
        g->nmemo = 0;
        return st;
    }
    double flo = g->mf[0], fhi = g->mf[1];
    if ((flo < 0 && fhi < 0) || (flo > 0 && fhi > 0)) {
        g->nmemo = 0;
        return GSL_EINVAL;
    }
    g->armed = 1;
    if (setjmp(g->jb))
        st = GSL_EBADFUNC;
    else
        st = gsl_root_fsolver_set(s, &g->fn, lo, hi);
    g->armed = 0;
    g->nmemo = 0;
    return st;
}

int ss__root_iterate(gsl_root_fsolver *s, ss_gsl_fn *g)
{
    g->armed = 1;
    int st;
    if (setjmp(g->jb))
        st = GSL_EBADFUNC;
    else
        st = gsl_root_fsolver_iterate(s);
    g->armed = 0;
    return st;
}

int ss__root_test_interval(double lo, double hi, double epsabs,
                           double epsrel)
{
    if (epsrel < 0 || epsabs < 0)
        return GSL_EBADTOL;
    if (lo > hi)
        return GSL_EINVAL;
    return gsl_root_test_interval(lo, hi, epsabs, epsrel);
}

int ss__min_set_with_values(gsl_min_fminimizer *s, ss_gsl_fn *g, double xm,
                            double fm, double lo, double flo, double hi,
                            double fhi)
{
    g->bad = 0;
    g->nmemo = 0;
    if (lo > hi || xm >= hi || xm <= lo || fm >= flo || fm >= fhi)
        return GSL_EINVAL;
    g->armed = 1;
    int st;
    if (setjmp(g->jb))
        st = GSL_EBADFUNC;
    else
        st = gsl_min_fminimizer_set_with_values(s, &g->fn, xm, fm, lo, flo,
                                                hi, fhi);
    g->armed = 0;
    return st;
}

int ss__min_iterate(gsl_min_fminimizer *s, ss_gsl_fn *g)
{
    g->armed = 1;
    int st;
    if (setjmp(g->jb))
        st = GSL_EBADFUNC;
    else
        st = gsl_min_fminimizer_iterate(s);
    g->armed = 0;
    return st;
}

int ss__min_test_interval(double lo, double hi, double epsabs,
                          double epsrel)
{
    if (epsrel < 0 || epsabs < 0)
        return GSL_EBADTOL;
    if (lo > hi)
        return GSL_EINVAL;
    return gsl_min_test_interval(lo, hi, epsabs, epsrel);
}

/* GSL's driver_alloc rejects a missing system, a zero dimension and a
 * zero (or NaN) hstart; the controls a negative tolerance or scale. */
static int driver_args_ok(const gsl_odeiv2_system *sys, double hstart,
                          double epsabs, double epsrel)
{
    return sys && sys->dimension > 0 && (hstart > 0 || hstart < 0)
           && epsabs >= 0 && epsrel >= 0;
}

gsl_odeiv2_driver *ss__driver_alloc_y_new(const gsl_odeiv2_system *sys,
                                          const gsl_odeiv2_step_type *T,
                                          double hstart, double epsabs,
                                          double epsrel)
{
    if (!driver_args_ok(sys, hstart, epsabs, epsrel))
        return NULL;
    return gsl_odeiv2_driver_alloc_y_new(sys, T, hstart, epsabs, epsrel);
}

gsl_odeiv2_driver *ss__driver_alloc_standard_new(
    const gsl_odeiv2_system *sys, const gsl_odeiv2_step_type *T,
    double hstart, double epsabs, double epsrel, double a_y, double a_dydt)
{
    if (!driver_args_ok(sys, hstart, epsabs, epsrel) || a_y < 0
        || a_dydt < 0)
        return NULL;
    return gsl_odeiv2_driver_alloc_standard_new(sys, T, hstart, epsabs,
                                                epsrel, a_y, a_dydt);
}

gsl_odeiv2_control *ss__control_standard_new(double epsabs, double epsrel,
                                             double a_y, double a_dydt)
{
    if (epsabs < 0 || epsrel < 0 || a_y < 0 || a_dydt < 0)
        return NULL;
    return gsl_odeiv2_control_standard_new(epsabs, epsrel, a_y, a_dydt);
}

int ss__driver_apply(gsl_odeiv2_driver *d, double *t, double t1,
                     double y[])
{
    double sign = d->h > 0 ? 1 : -1;
    if (sign * (t1 - *t) < 0)
        return GSL_EINVAL;
    return gsl_odeiv2_driver_apply(d, t, t1, y);
}

int ss__driver_reset_hstart(gsl_odeiv2_driver *d, double hstart)
{
    if (d->hmin > fabs(hstart) || fabs(hstart) > d->hmax
        || !(hstart > 0 || hstart < 0)) {
        gsl_odeiv2_driver_reset(d); /* (as GSL does before its checks) */
        return GSL_EINVAL;
    }
    return gsl_odeiv2_driver_reset_hstart(d, hstart);
}

int ss__evolve_apply(gsl_odeiv2_evolve *e, gsl_odeiv2_control *c,
                     gsl_odeiv2_step *s, const gsl_odeiv2_system *sys,
                     double *t, double t1, double *h, double y[])
{
    double dt = t1 - *t;
    if (e->dimension != s->dimension || (dt < 0 && *h > 0)
        || (dt > 0 && *h < 0))
        return GSL_EINVAL;
    return gsl_odeiv2_evolve_apply(e, c, s, sys, t, t1, h, y);
}
