/* smooth_steppers.c: GSL's odeiv2 steppers by name, with capability flags.
 *
 * The table is the only place that knows the steppers; ss_smooth_run looks
 * a name up here (no switch), the CLI lists ss_smooth_stepper_names().
 * GSL exports each type as a pointer variable, not a constant, so the table
 * holds the variable's address.
 *
 * Choice of the default stepper, by work at equal accuracy (0-30 s from
 * x0 = 0, rtol = atol = tol swept over 1e-3 ... 1e-12; error = max over
 * the four components of |x(30) - x_ref(30)|, x_ref from rk8pd at 1e-13,
 * which bsimp at 1e-13 matches to 2e-13 and 3e-10).  Cheapest tolerance
 * reaching the target; RHS evaluations (+ Jacobians), default J_T = 500:
 *
 *               Table 2                      kappa_p = 50, kappa_i = 750
 *   err <= 1e-6
 *   rk8pd   1e-6    2016                     1e-8    7125
 *   msbdf   1e-9    2393 + 16                1e-10   7648 + 51
 *   rkck    1e-8    2467                     1e-9    8083
 *   bsimp   1e-8    3200 + 24                1e-10  12514 + 91
 *   msadams 1e-9    3405                     1e-10  12264
 *   rkf45   1e-9    4705                     1e-10  15043
 *   rk4     1e-8    5985                     1e-9   19647
 *   rk4imp  1e-8    5774 + 299               1e-10  28748 + 1469
 *   rk2     1e-7    9943                     1e-8   40840
 *   rk2imp  1e-9  112099 + 12308             1e-11 1002466 + 108493
 *   rk1imp  not reached (err 3e-3 at 1e-8, 3.3e5 steps)
 *   err <= 1e-8
 *   rk8pd   1e-9    3264                     1e-10  11012
 *   bsimp   1e-10   4310 + 31                1e-12  18210 + 131
 *   msadams 1e-12   4945                     1e-12  14066
 *   rkck    1e-10   5449                     1e-11  18169
 *   msbdf   1e-12   6946 + 46                not reached
 *   (others 11215 ... 1.1e6)
 *
 * rk8pd is cheapest at both accuracies for both sets (and for J_T = 2000,
 * measured first: 7554 and 7606 evaluations at err <= 1e-6).  Only at
 * err <= 1e-4 are rkck, rkf45 and msbdf 10-25 % cheaper.  The problem is
 * mildly stiff in quasi-stick (W F'(0) / J_B = 174 /s), not enough for the
 * implicit methods to pay for their Jacobians.
 *
 * "auto" (the default) is rk8pd until the steps are limited by stability,
 * then bsimp while it costs less (smooth_run.c, "Stiffness test").  On
 * J_B = 0.01 (|lambda| = 7.8e6 /s in quasi-stick) over 0-10 s with events
 * it takes 14392 RHS + 79 Jacobians against rk8pd's 84 s of CPU; bsimp
 * alone 24108 + 181, msbdf 6947 + 61.
 *
 * The polisher (re-integration for events and samples) is rk8pd after an
 * explicit stepper: for kappa_p = 50, kappa_i = 750, J_T = 2000, at 1e-8
 * with events (x0 rotating at Omega_0) it
 * costs about 640 RHS evaluations against rkck 480, rkf45 510, rk4imp 1660,
 * bsimp 6600, and its local error is the smallest.  After an implicit
 * stepper, whose steps may exceed rk8pd's stability limit, it is bsimp
 * (was rk4imp: Gauss, whose stability function tends to -1, not 0, at
 * infinity; on J_B = 0.01 with bsimp as the main stepper it took 261181
 * RHS evaluations for the events against bsimp's 21666).
 */
#include <stddef.h>
#include <string.h>
#include "stickslip/smooth.h"

#define IMP SS_SMOOTH_IMPLICIT
#define JAC SS_SMOOTH_NEEDS_JACOBIAN
#define MS SS_SMOOTH_MULTISTEP

static const ss_smooth_stepper stepper_table[] = {
    {"auto", &gsl_odeiv2_step_rk8pd, SS_SMOOTH_AUTO, 8,
     "rk8pd while accuracy limits its steps, bsimp while stability does"},
    {"rk2", &gsl_odeiv2_step_rk2, 0, 2,
     "explicit embedded Runge-Kutta (2, 3)"},
    {"rk4", &gsl_odeiv2_step_rk4, 0, 4,
     "explicit classical Runge-Kutta 4, error by step doubling"},
    {"rkf45", &gsl_odeiv2_step_rkf45, 0, 5,
     "explicit embedded Runge-Kutta-Fehlberg (4, 5)"},
    {"rkck", &gsl_odeiv2_step_rkck, 0, 5,
     "explicit embedded Runge-Kutta Cash-Karp (4, 5)"},
    {"rk8pd", &gsl_odeiv2_step_rk8pd, 0, 8,
     "explicit embedded Runge-Kutta Prince-Dormand (8, 9)"},
    {"rk1imp", &gsl_odeiv2_step_rk1imp, IMP | JAC, 1,
     "implicit (backward) Euler, error by step doubling"},
    {"rk2imp", &gsl_odeiv2_step_rk2imp, IMP | JAC, 2,
     "implicit Gaussian 1-stage (midpoint) Runge-Kutta, step doubling"},
    {"rk4imp", &gsl_odeiv2_step_rk4imp, IMP | JAC, 4,
     "implicit Gaussian 2-stage Runge-Kutta, error by step doubling"},
    {"bsimp", &gsl_odeiv2_step_bsimp, IMP | JAC, 6,
     "linearly implicit Bulirsch-Stoer (Bader-Deuflhard)"},
    {"msadams", &gsl_odeiv2_step_msadams, IMP | MS, 1,
     "variable-coefficient Adams, orders 1-12, functional iteration"},
    {"msbdf", &gsl_odeiv2_step_msbdf, IMP | JAC | MS, 1,
     "variable-coefficient BDF, orders 1-5, Newton iteration"},
};

#define NSTEPPERS (sizeof stepper_table / sizeof stepper_table[0])

static const char *const stepper_names[NSTEPPERS + 1] = {
    "rk2",    "rk4",    "rkf45",   "rkck",  "rk8pd", "rk1imp",
    "rk2imp", "rk4imp", "bsimp",   "msadams", "msbdf", NULL,
};

const ss_smooth_stepper *ss_smooth_stepper_find(const char *name)
{
    if (!name)
        return NULL;
    for (size_t i = 0; i < NSTEPPERS; i++)
        if (strcmp(stepper_table[i].name, name) == 0)
            return &stepper_table[i];
    return NULL;
}

const char *const *ss_smooth_stepper_names(void) { return stepper_names; }
