/* tests/bench/wp_cvode.c: the smooth model by SUNDIALS CVODE (wp_cvode.h).
 * Written against SUNDIALS 6 (Debian 12); the context call of version 7
 * is selected by SUNDIALS_VERSION_MAJOR. */
#include "wp_cvode.h"

#include <math.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <stickslip/smooth.h>

const char *wpc_version(void) { return SUNDIALS_VERSION; }

typedef struct wctx {
    const ss_params *p;
    double levels[3];
    int nlevels;
} wctx;

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud)
{
    const wctx *c = ud;
    (void)t;
    /* SS_ENUMERIC on a non-finite value: unrecoverable for CVODE. */
    return ss_smooth_rotating_rhs(c->p, N_VGetArrayPointer(y),
                                  N_VGetArrayPointer(ydot)) == SS_OK ? 0 : -1;
}

static int jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J,
               void *ud, N_Vector t1, N_Vector t2, N_Vector t3)
{
    const wctx *c = ud;
    double d[16];
    (void)t, (void)fy, (void)t1, (void)t2, (void)t3;
    ss_smooth_rotating_jacobian(c->p, N_VGetArrayPointer(y), d);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            SM_ELEMENT_D(J, i, j) = d[4 * i + j];
    return 0;
}

static int roots(sunrealtype t, N_Vector y, sunrealtype *g, void *ud)
{
    const wctx *c = ud;
    (void)t;
    double v = N_VGetArrayPointer(y)[3] + c->p->Omega_0;  /* theta_dot */
    for (int i = 0; i < c->nlevels; i++)
        g[i] = v - c->levels[i];
    return 0;
}

#if SUNDIALS_VERSION_MAJOR < 7
static void silent(int code, const char *module, const char *function,
                   char *msg, void *ud)
{
    (void)code, (void)module, (void)function, (void)msg, (void)ud;
}
#endif

static int failure(int flag, double t, ss_error *err)
{
    int st;
    switch (flag) {
    case CV_TOO_MUCH_WORK: st = SS_EMAXITER; break;
    case CV_TOO_MUCH_ACC:
    case CV_ERR_FAILURE:
    case CV_CONV_FAILURE:
    case CV_LSETUP_FAIL:
    case CV_LSOLVE_FAIL: st = SS_ESTEP; break;
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
    case CV_RTFUNC_FAIL: st = SS_ENUMERIC; break;
    case CV_MEM_FAIL: st = SS_ENOMEM; break;
    default: st = SS_EINVAL; break;
    }
    return ss_error_set(err, st, "CVODE: %s at t = %.17g",
                        CVodeGetReturnFlagName(flag), t);
}

int wpc_simulate(const ss_params *p, double rtol, double atol,
                 double eps_stick, unsigned long max_steps, double t0,
                 const double x0[4], double t_end, wpc_event *events,
                 size_t max_events, size_t *n_events, double x_end[4],
                 const double *ts, size_t nts, double (*xs)[4],
                 wpc_stats *stats, ss_error *err)
{
    SUNContext sctx = NULL;
    N_Vector y = NULL;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    void *mem = NULL;
    wctx c = {p, {eps_stick, 0.0, -eps_stick}, eps_stick > 0 ? 3 : 1};
    size_t nev = 0, si = 0;
    int st, flag;
    double t = t0;
    wpc_stats local;
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    if (n_events)
        *n_events = 0;
    if ((st = ss_params_check(p, err)) != SS_OK)
        return st;
    if (!(rtol > 0 && atol > 0 && t_end >= t0 && eps_stick >= 0)
        || (nts && (!ts || !xs)))
        return ss_error_set(err, SS_EINVAL, "CVODE run: bad arguments");
    if (c.nlevels == 1)
        c.levels[0] = 0.0;

#if SUNDIALS_VERSION_MAJOR >= 7
    if (SUNContext_Create(SUN_COMM_NULL, &sctx) != 0)
#else
    if (SUNContext_Create(NULL, &sctx) != 0)
#endif
        return ss_error_set(err, SS_ENOMEM, "CVODE: no SUNContext");
    y = N_VNew_Serial(4, sctx);
    A = SUNDenseMatrix(4, 4, sctx);
    mem = CVodeCreate(CV_BDF, sctx);
    if (!y || !A || !mem) {
        st = ss_error_set(err, SS_ENOMEM, "CVODE: allocation failed");
        goto done;
    }
    double *yv = N_VGetArrayPointer(y);
    ss_smooth_to_rotating(p, t0, x0, yv);
    LS = SUNLinSol_Dense(y, A, sctx);
#if SUNDIALS_VERSION_MAJOR < 7
    CVodeSetErrHandlerFn(mem, silent, NULL);
#endif
    if (!LS || (flag = CVodeInit(mem, rhs, t0, y)) != CV_SUCCESS
        || (flag = CVodeSStolerances(mem, rtol, atol)) != CV_SUCCESS
        || (flag = CVodeSetUserData(mem, &c)) != CV_SUCCESS
        || (flag = CVodeSetLinearSolver(mem, LS, A)) != CV_SUCCESS
        || (flag = CVodeSetJacFn(mem, jac)) != CV_SUCCESS
        || (flag = CVodeRootInit(mem, c.nlevels, roots)) != CV_SUCCESS
        || (flag = CVodeSetMaxNumSteps(mem, max_steps ? (long)max_steps
                                                       : 100000000L))
               != CV_SUCCESS
        || (flag = CVodeSetStopTime(mem, t_end)) != CV_SUCCESS) {
        st = LS ? failure(flag, t0, err)
                : ss_error_set(err, SS_ENOMEM, "CVODE: no linear solver");
        goto done;
    }

    while (t < t_end) {
        double tout = si < nts ? ts[si] : t_end;
        flag = CVode(mem, tout, y, &t, CV_NORMAL);
        if (flag < 0) {
            st = failure(flag, t, err);
            goto done;
        }
        if (flag == CV_ROOT_RETURN) {
            int found[3] = {0, 0, 0};
            CVodeGetRootInfo(mem, found);
            for (int i = 0; i < c.nlevels; i++) {
                if (!found[i])
                    continue;
                if (nev < max_events && events) {
                    wpc_event *e = &events[nev];
                    e->t = t;
                    e->level = c.levels[i];
                    e->direction = found[i];
                    ss_smooth_from_rotating(p, t, yv, e->x);
                }
                nev++;
            }
            continue;
        }
        if (si < nts && t >= tout)  /* a sample, or t_end */
            ss_smooth_from_rotating(p, t, yv, xs[si++]);
        if (max_steps) {
            long ns = 0;
            CVodeGetNumSteps(mem, &ns);
            if ((unsigned long)ns > max_steps) {
                st = ss_error_set(err, SS_EMAXITER, "CVODE: %lu steps "
                                  "reached at t = %.17g", max_steps, t);
                goto done;
            }
        }
    }
    if (x_end)
        ss_smooth_from_rotating(p, t, yv, x_end);
    st = SS_OK;
done:
    if (mem) {
        CVodeGetNumSteps(mem, &stats->steps);
        CVodeGetNumRhsEvals(mem, &stats->rhs_evals);
        CVodeGetNumJacEvals(mem, &stats->jac_evals);
        CVodeGetNumGEvals(mem, &stats->g_evals);
        CVodeGetNumNonlinSolvIters(mem, &stats->nonlin_iters);
        CVodeGetNumErrTestFails(mem, &stats->err_fails);
        CVodeFree(&mem);
    }
    if (n_events)
        *n_events = nev;
    if (LS)
        SUNLinSolFree(LS);
    if (A)
        SUNMatDestroy(A);
    if (y)
        N_VDestroy(y);
    if (sctx)
        SUNContext_Free(&sctx);
    return st;
}
