/* gsl_calls.h: the GSL calls the library makes that could reach
 * gsl_error, each behind a check of its own, so that GSL's process-wide
 * error handler stays the application's.
 *
 * Why.  gsl_error calls one handler for the whole process (GSL's default
 * aborts), and the only way to silence it is to replace it: a library
 * that switches it off changes its caller's process, and one that saves
 * and restores it races with itself under OpenMP (two threads save each
 * other's "off" and restore it last).  So the library never calls
 * gsl_set_error_handler.  Instead every GSL call on its paths that could
 * reach gsl_error goes through one of these, which returns the status GSL
 * would have returned with the handler off, without calling GSL where GSL
 * would have called gsl_error:
 *   - arguments GSL rejects are checked first (an interval out of order,
 *     a bracket without a sign change, a negative tolerance, an
 *     integration direction against the step's);
 *   - the functions GSL's solvers evaluate (roots, minima) are wrapped so
 *     that a non-finite value never reaches GSL, whose solvers reject it
 *     with gsl_error and return GSL_EBADFUNC at once: the wrapper leaves
 *     the solver's call at that point (longjmp) and returns GSL_EBADFUNC,
 *     the solver in the state GSL's own return would have left.
 * Bracket values are evaluated once, here, and handed to GSL's set-up
 * without a second evaluation, so the user function is called exactly as
 * often and at the same points as by GSL alone.
 *
 * What remains (include/stickslip/stickslip.h says so to the
 * application): GSL's own out-of-memory, an exactly singular Newton matrix
 * in an implicit stepper's LU solve (a zero pivot of I - h gamma J:
 * rk1imp, rk2imp, rk4imp, bsimp, msbdf) and GSL's internal consistency
 * checks (msadams, msbdf) call the application's handler, as they would
 * for its own GSL calls.  tests/test_gsl_handler.c installs a handler and
 * runs the library's paths, hostile inputs included. */
#ifndef SS_GSL_CALLS_H
#define SS_GSL_CALLS_H

#include <setjmp.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>

/* A function for GSL's root and minimum solvers: give GSL g->fn. */
typedef struct ss_gsl_fn {
    gsl_function fn;            /* what GSL evaluates */
    gsl_function user;          /* the function itself */
    int bad;                    /* a non-finite value met */
    int armed;                  /* inside a solver call: jb is set */
    jmp_buf jb;                 /* back to that call's wrapper */
    int nmemo;                  /* bracket values evaluated here */
    double mx[3], mf[3];
} ss_gsl_fn;

void ss__gsl_fn_init(ss_gsl_fn *g, const gsl_function *user);

/* gsl_root_fsolver_set (a bracketing solver: Brent) on [lo, hi]:
 * GSL_EINVAL for lo > hi or no sign change, GSL_EBADFUNC for a
 * non-finite end value. */
int ss__root_set(gsl_root_fsolver *s, ss_gsl_fn *g, double lo, double hi);
int ss__root_iterate(gsl_root_fsolver *s, ss_gsl_fn *g);
int ss__root_test_interval(double lo, double hi, double epsabs,
                           double epsrel);

/* gsl_min_fminimizer_set_with_values and iterate (Brent) */
int ss__min_set_with_values(gsl_min_fminimizer *s, ss_gsl_fn *g, double xm,
                            double fm, double lo, double flo, double hi,
                            double fhi);
int ss__min_iterate(gsl_min_fminimizer *s, ss_gsl_fn *g);
int ss__min_test_interval(double lo, double hi, double epsabs,
                          double epsrel);

/* The ODE calls: NULL (allocation) or GSL_EINVAL where GSL would reject
 * the arguments (hstart zero or NaN, a negative tolerance, a direction
 * against the step's, |hstart| outside [hmin, hmax]). */
gsl_odeiv2_driver *ss__driver_alloc_y_new(const gsl_odeiv2_system *sys,
                                          const gsl_odeiv2_step_type *T,
                                          double hstart, double epsabs,
                                          double epsrel);
gsl_odeiv2_driver *ss__driver_alloc_standard_new(
    const gsl_odeiv2_system *sys, const gsl_odeiv2_step_type *T,
    double hstart, double epsabs, double epsrel, double a_y, double a_dydt);
gsl_odeiv2_control *ss__control_standard_new(double epsabs, double epsrel,
                                             double a_y, double a_dydt);
int ss__driver_apply(gsl_odeiv2_driver *d, double *t, double t1,
                     double y[]);
int ss__driver_reset_hstart(gsl_odeiv2_driver *d, double hstart);
int ss__evolve_apply(gsl_odeiv2_evolve *e, gsl_odeiv2_control *c,
                     gsl_odeiv2_step *s, const gsl_odeiv2_system *sys,
                     double *t, double t1, double *h, double y[]);

#endif
