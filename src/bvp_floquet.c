/* bvp_floquet.c: Floquet multipliers of a collocation orbit
 * (stickslip/bvp.h).  The linearised collocation equations, condensed onto
 * the mesh points and reduced by one elimination after the other
 * (ss__bvp_solve: partial pivoting, multipliers at most 1 in modulus),
 * end as P v(0) + Q v(1) = 0 for the homogeneous variational problem, so
 * that the monodromy is M = -Q^-1 P.  Its eigenvalues are those of the
 * pencil (-P, Q), computed by the QZ algorithm (LAPACK dggev) without
 * forming Q^-1 P or any product of the interval transfer matrices: no
 * step amplifies rounding by the growth along the orbit, and a multiplier
 * of modulus 1e6 keeps its relative digits (as AUTO-07p's FLOWKM does with
 * its pencil; test_bvp: 1e8 to 1.5e-9 at NTST 40). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <lapacke.h>
#include "stickslip/bvp.h"

int ss__bvp_pencil(int n, const double *P, const double *Q, double *re,
                   double *im, int *trivial, ss_error *err)
{
    double A[SS_BVP_NMAX * SS_BVP_NMAX], B[SS_BVP_NMAX * SS_BVP_NMAX];
    double ar[SS_BVP_NMAX], ai[SS_BVP_NMAX], be[SS_BVP_NMAX];
    for (int i = 0; i < n * n; i++)
        A[i] = -P[i], B[i] = Q[i];
    lapack_int info = LAPACKE_dggev(LAPACK_ROW_MAJOR, 'N', 'N', n, A, n, B,
                                    n, ar, ai, be, NULL, 1, NULL, 1);
    if (info != 0)
        return ss_error_set(err, SS_ELAPACK, "dggev failed on the "
                                             "monodromy pencil (info %d)",
                            (int)info);
    double mr[SS_BVP_NMAX], mi[SS_BVP_NMAX], ab[SS_BVP_NMAX];
    for (int i = 0; i < n; i++) {
        if (be[i] != 0) {
            mr[i] = ar[i] / be[i];
            mi[i] = ai[i] / be[i];
        } else {
            mr[i] = HUGE_VAL;
            mi[i] = 0;
        }
        ab[i] = hypot(mr[i], mi[i]);
    }
    int ord[SS_BVP_NMAX];
    for (int i = 0; i < n; i++)
        ord[i] = i;
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && ab[ord[j]] > ab[ord[j - 1]]; j--) {
            int t = ord[j];
            ord[j] = ord[j - 1], ord[j - 1] = t;
        }
    int best = 0;
    double bd = HUGE_VAL;
    for (int i = 0; i < n; i++) {
        re[i] = mr[ord[i]];
        im[i] = mi[ord[i]];
        double d = hypot(re[i] - 1, im[i]);
        if (d < bd)
            bd = d, best = i;
    }
    if (trivial)
        *trivial = best;
    return SS_OK;
}

int ss_bvp_multipliers(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                       double *re, double *im, int *trivial, ss_error *err)
{
    const int n = o->n;
    const size_t nv = (size_t)o->ntst * o->ncol * n + 1;
    double *row = calloc(nv, sizeof *row), *delta = malloc(nv * sizeof *delta);
    double P[SS_BVP_NMAX * SS_BVP_NMAX], Q[SS_BVP_NMAX * SS_BVP_NMAX];
    int st;
    if (!row || !delta)
        st = ss_error_set(err, SS_ENOMEM, "multipliers: out of memory");
    else {
        /* the border row does not enter P and Q; any regular one will do */
        row[nv - 1] = 1;
        double rhs = 0;
        st = ss__bvp_solve(sys, o, 1, row, &rhs, 0, delta, P, Q, NULL, err);
        if (st == SS_OK)
            st = ss__bvp_pencil(n, P, Q, re, im, trivial, err);
    }
    free(row);
    free(delta);
    return st;
}

/* The multipliers of o computed on a mesh adapted to o itself: o copied,
 * its mesh re-equidistributed (same NTST), one Newton step at o->mu on it,
 * then the pencil.  A continuation's point is converged on a mesh adapted
 * to an earlier point (every few steps), and while that keeps the period
 * and the orbit within 1e-9, it puts the multipliers off by up to 4e-3
 * relative (the beta_v branch next to its fold: 3.6722 for 3.6869) and
 * 4.5e-4 on the W branch, where the quasi-stick phase's ends move with W
 * and the variational problem is stiff there (against the variational
 * equations integrated by rk8pd at 1e-13, tests/auto/monodromy.sh; on
 * the re-adapted mesh within 1.2e-6 away from folds).  The orbit
 * interpolated onto the new mesh is off by the local error between mesh
 * points, and the pencil taken there is off by 2e-4; one Newton step
 * (quadratic) gives the multipliers of Newton to convergence to 3 digits
 * of their error (measured on the W branch), at two solves a point
 * instead of four.  Where that step moves the period by more than 1e-6
 * relative (Newton far from converging), or fails, the multipliers of o's
 * own mesh.  The continuation's regular points no longer need it (each
 * is converged on a mesh adapted to its prediction, bvp_cont.c): its
 * special points, its first point and the steps where that mesh is not
 * adapted do. */
int ss_bvp_multipliers_remeshed(const ss_bvp_system *sys,
                                const ss_bvp_opts *opts,
                                const ss_bvp_orbit *o, double *re,
                                double *im, int *trivial, ss_error *err)
{
    ss_bvp_orbit f = {0};
    ss_error e2 = {0, ""};
    ss_bvp_opts one = *opts;
    one.newton_max = 1;
    int ok = ss_bvp_orbit_copy(&f, o) == SS_OK
             && ss_bvp_adapt(&f, 0, NULL) == SS_OK;
    if (ok) {
        int st = ss_bvp_newton(sys, &one, &f, NULL, &e2);
        ok = (st == SS_OK || st == SS_EMAXITER)
             && fabs(f.T - o->T) <= 1e-6 * (1 + fabs(o->T));
    }
    if (ok) {
        int st = ss_bvp_multipliers(sys, &f, re, im, trivial, err);
        ss_bvp_orbit_free(&f);
        return st;
    }
    ss_bvp_orbit_free(&f);
    return ss_bvp_multipliers(sys, o, re, im, trivial, err);
}
