/* bvp_mesh.c: adaptive meshes for collocation orbits (stickslip/bvp.h).
 * As AUTO-07p's IAD: on each interval the degree-m polynomial has a
 * constant m-th derivative (m-th difference of its equispaced node values
 * over (h/m)^m); the jump of that derivative between neighbouring intervals
 * over their mean length estimates the (m+1)-th derivative at the mesh
 * point between them; the new mesh equidistributes the integral of
 * |u^(m+1)|^(1/(m+1)) (the local error of the collocation solution is
 * h^(m+1) times it), and the orbit is re-interpolated onto it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "stickslip/bvp.h"

void ss_bvp_interpolate(const ss_bvp_orbit *src, ss_bvp_orbit *dst)
{
    int N = dst->ntst, m = dst->ncol, n = dst->n;
    for (int j = 0; j < N; j++) {
        double h = dst->mesh[j + 1] - dst->mesh[j];
        for (int k = 0; k < m; k++)
            ss_bvp_eval(src, dst->mesh[j] + h * k / m,
                        dst->u + ((size_t)j * m + k) * n);
    }
    memcpy(dst->u + (size_t)N * m * n, dst->u, (size_t)n * sizeof *dst->u);
    dst->T = src->T;
    dst->mu = src->mu;
}

/* m-th derivative (in t) on interval j, max over... per component */
static void mth_derivative(const ss_bvp_orbit *o, int j, double *d)
{
    int m = o->ncol, n = o->n;
    double h = o->mesh[j + 1] - o->mesh[j], dt = h / m;
    double binom = 1, scale = pow(dt, -m);
    for (int c = 0; c < n; c++)
        d[c] = 0;
    for (int k = 0; k <= m; k++) {
        double s = ((m - k) % 2 ? -1 : 1) * binom;
        for (int c = 0; c < n; c++)
            d[c] += s * o->u[((size_t)j * m + k) * n + c];
        binom = binom * (m - k) / (k + 1);
    }
    for (int c = 0; c < n; c++)
        d[c] *= scale;
}

/* The density |u^(m+1)|^(1/(m+1)) (components relative to their ranges)
 * on each interval into rho; returns its integral over [0, 1]. */
static double density(const ss_bvp_orbit *o, double *rho, double *dm)
{
    int N = o->ntst, m = o->ncol, n = o->n;
    double range[SS_BVP_NMAX];
    for (int c = 0; c < n; c++) {
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (int g = 0; g < N * m; g++) {
            lo = fmin(lo, o->u[(size_t)g * n + c]);
            hi = fmax(hi, o->u[(size_t)g * n + c]);
        }
        /* a component at rest (its range rounding errors, 1e-9 of its
         * size or less) is left out: relative to that range its rounding
         * noise would place the mesh (test_bvp: the normal form beside a
         * component at rest at z = 1000, adapted every step) */
        double big = fmax(fabs(hi), fabs(lo));
        range[c] = hi - lo > 1e-9 * big ? hi - lo : hi - lo > 0 ? HUGE_VAL : 1;
    }
    for (int j = 0; j < N; j++)
        mth_derivative(o, j, dm + (size_t)j * n);
    /* (m+1)-th derivative at mesh point j (between j-1 and j), then the
     * density on interval j from its two ends */
    double total = 0;
    for (int j = 0; j < N; j++) {
        int jl = (j + N - 1) % N, jr = (j + 1) % N;
        double hl = o->mesh[jl + 1] - o->mesh[jl];
        double h = o->mesh[j + 1] - o->mesh[j];
        double hr = o->mesh[jr + 1] - o->mesh[jr];
        double e = 0;
        for (int c = 0; c < n; c++) {
            double a = fabs(dm[(size_t)j * n + c] - dm[(size_t)jl * n + c])
                       / (0.5 * (hl + h));
            double b = fabs(dm[(size_t)jr * n + c] - dm[(size_t)j * n + c])
                       / (0.5 * (h + hr));
            e = fmax(e, 0.5 * (a + b) / range[c]);
        }
        rho[j] = pow(e, 1.0 / (m + 1));
        total += rho[j] * h;
    }
    return total;
}

double ss_bvp_mesh_density(const ss_bvp_orbit *o)
{
    double *dm = malloc((size_t)o->ntst * o->n * sizeof *dm);
    double *rho = malloc((size_t)o->ntst * sizeof *rho);
    double total = dm && rho ? density(o, rho, dm) : NAN;
    free(dm);
    free(rho);
    return total;
}

/* The mesh of ntst intervals that equidistributes o's density, into
 * mesh[0..ntst]. */
static int new_mesh(const ss_bvp_orbit *o, int ntst, double *mesh, double *dm,
                    double *rho, double *cum)
{
    int N = o->ntst;
    double total = density(o, rho, dm);
    if (!(total > 0) || !isfinite(total)) {
        for (int j = 0; j < N; j++)
            rho[j] = 1;
        total = 1;
    }
    /* a floor: no interval longer than 1 / (N / 8) of the period's share of
     * a uniform density, so that flat stretches keep some points */
    double floor_rho = 0.05 * total;
    total = 0;
    cum[0] = 0;
    for (int j = 0; j < N; j++) {
        rho[j] = fmax(rho[j], floor_rho);
        total += rho[j] * (o->mesh[j + 1] - o->mesh[j]);
        cum[j + 1] = total;
    }
    mesh[0] = 0;
    int j = 0;
    for (int i = 1; i < ntst; i++) {
        double target = total * i / ntst;
        while (j < N - 1 && cum[j + 1] < target)
            j++;
        mesh[i] = o->mesh[j] + (target - cum[j]) / rho[j];
    }
    mesh[ntst] = 1;
    for (int i = 1; i <= ntst; i++)
        if (!(mesh[i] > mesh[i - 1]))
            return SS_ENUMERIC;
    return SS_OK;
}

int ss__bvp_mesh_for(const ss_bvp_orbit *o, double *mesh)
{
    int N = o->ntst;
    double *dm = malloc((size_t)N * o->n * sizeof *dm);
    double *rho = malloc((size_t)N * sizeof *rho);
    double *cum = malloc((size_t)(N + 1) * sizeof *cum);
    int st = dm && rho && cum ? new_mesh(o, N, mesh, dm, rho, cum)
                              : SS_ENOMEM;
    free(dm);
    free(rho);
    free(cum);
    return st;
}

int ss_bvp_adapt(ss_bvp_orbit *o, int ntst, ss_bvp_orbit *tan)
{
    int N = o->ntst, m = o->ncol, n = o->n;
    if (ntst <= 0)
        ntst = N;
    double *dm = malloc((size_t)N * n * sizeof *dm);
    double *rho = malloc((size_t)N * sizeof *rho);
    double *cum = malloc((size_t)(N + 1) * sizeof *cum);
    ss_bvp_orbit no = {0}, nt = {0};
    int st = (!dm || !rho || !cum) ? SS_ENOMEM : SS_OK;
    if (st == SS_OK)
        st = ss_bvp_orbit_alloc(&no, n, ntst, m);
    if (st == SS_OK && tan)
        st = ss_bvp_orbit_alloc(&nt, n, ntst, m);
    if (st != SS_OK)
        goto out;
    if ((st = new_mesh(o, ntst, no.mesh, dm, rho, cum)) != SS_OK)
        goto out;
    ss_bvp_interpolate(o, &no);
    if (tan) {
        memcpy(nt.mesh, no.mesh, (size_t)(ntst + 1) * sizeof *nt.mesh);
        ss_bvp_interpolate(tan, &nt);
    }
    ss_bvp_orbit_free(o);
    *o = no;
    no.u = no.mesh = NULL;
    if (tan) {
        ss_bvp_orbit_free(tan);
        *tan = nt;
        nt.u = nt.mesh = NULL;
    }
out:
    ss_bvp_orbit_free(&no);
    ss_bvp_orbit_free(&nt);
    free(dm);
    free(rho);
    free(cum);
    return st;
}
