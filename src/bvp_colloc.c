/* bvp_colloc.c: orthogonal collocation of periodic orbits (stickslip/bvp.h):
 * the basis, the linearised system solved by condensation of parameters
 * and block elimination, and Newton at fixed parameter. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <lapacke.h>
#include <gsl/gsl_integration.h>
#include "stickslip/bvp.h"

/* max without libm's call (fmax is one on plain x86-64, for its NaN
 * rule, which this keeps: a NaN b leaves a) */
static inline double maxd(double a, double b) { return b > a ? b : a; }

void ss_bvp_opts_default(ss_bvp_opts *o)
{
    o->ntst = SS_BVP_DEFAULT_NTST;
    o->ncol = SS_BVP_DEFAULT_NCOL;
    o->tol = SS_BVP_DEFAULT_TOL;
    o->newton_max = 12;
    o->adapt_every = 3;
    o->mesh_tol = SS_BVP_DEFAULT_MESH_TOL;
}

/* ---- basis ------------------------------------------------------------- */

void ss__bvp_lagrange(int m, double s, double *l, double *dl)
{
    /* in x = m s the nodes are the integers 0..m: l_k(x) = prod_{q != k}
     * (x - q) / prod_{q != k} (k - q), the denominator (-1)^(m-k) k!
     * (m-k)!, so that no division is left (this is evaluated at every
     * sample of every described orbit) */
    double x = m * s, wk = 1;
    for (int q = 1; q <= m; q++)
        wk *= -q;          /* k = 0: prod_{q=1..m} (0 - q) */
    if (!dl) {
        double pre[SS_BVP_NCOL_MAX + 2], suf[SS_BVP_NCOL_MAX + 2];
        pre[0] = 1;
        for (int q = 0; q < m; q++)
            pre[q + 1] = pre[q] * (x - q);
        suf[m] = 1;
        for (int q = m; q > 0; q--)
            suf[q - 1] = suf[q] * (x - q);
        for (int k = 0; k <= m; k++) {
            l[k] = pre[k] * suf[k] / wk;
            /* next denominator: wk * (k + 1) / (k - m) */
            if (k < m)
                wk = wk * (k + 1) / (k - m);
        }
        return;
    }
    for (int k = 0; k <= m; k++) {
        double p = 1, dp = 0;
        for (int q = 0; q <= m; q++) {
            if (q == k)
                continue;
            dp = dp * (x - q) + p;
            p *= x - q;
        }
        l[k] = p / wk;
        dl[k] = m * dp / wk;
        if (k < m)
            wk = wk * (k + 1) / (k - m);
    }
}

void ss__bvp_basis_init(int m, ss__bvp_basis *b)
{
    memset(b, 0, sizeof *b);
    b->m = m;
    gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc(
        (size_t)m);
    for (int i = 0; i < m; i++) {
        double x, w;
        gsl_integration_glfixed_point(0, 1, (size_t)i, &x, &w, t);
        b->z[i] = x;
        b->w[i] = w;
    }
    gsl_integration_glfixed_table_free(t);
    /* GSL orders the points symmetrically, not ascending */
    for (int i = 1; i < m; i++)
        for (int j = i; j > 0 && b->z[j] < b->z[j - 1]; j--) {
            double tz = b->z[j], tw = b->w[j];
            b->z[j] = b->z[j - 1], b->w[j] = b->w[j - 1];
            b->z[j - 1] = tz, b->w[j - 1] = tw;
        }
    for (int i = 0; i < m; i++)
        ss__bvp_lagrange(m, b->z[i], b->L[i], b->D[i]);
}

/* ---- orbits ------------------------------------------------------------ */

int ss_bvp_orbit_alloc(ss_bvp_orbit *o, int n, int ntst, int ncol)
{
    memset(o, 0, sizeof *o);
    if (n < 1 || n > SS_BVP_NMAX || ntst < 2 || ncol < 1
        || ncol > SS_BVP_NCOL_MAX)
        return SS_EINVAL;
    o->n = n, o->ntst = ntst, o->ncol = ncol;
    o->mesh = malloc((size_t)(ntst + 1) * sizeof *o->mesh);
    o->u = calloc((size_t)(ntst * ncol + 1) * (size_t)n, sizeof *o->u);
    if (!o->mesh || !o->u) {
        ss_bvp_orbit_free(o);
        return SS_ENOMEM;
    }
    for (int j = 0; j <= ntst; j++)
        o->mesh[j] = (double)j / ntst;
    return SS_OK;
}

void ss_bvp_orbit_free(ss_bvp_orbit *o)
{
    free(o->mesh);
    free(o->u);
    o->mesh = o->u = NULL;
}

int ss_bvp_orbit_copy(ss_bvp_orbit *d, const ss_bvp_orbit *s)
{
    if (d->n != s->n || d->ntst != s->ntst || d->ncol != s->ncol
        || !d->u) {
        ss_bvp_orbit_free(d);
        int st = ss_bvp_orbit_alloc(d, s->n, s->ntst, s->ncol);
        if (st != SS_OK)
            return st;
    }
    memcpy(d->mesh, s->mesh, (size_t)(s->ntst + 1) * sizeof *d->mesh);
    memcpy(d->u, s->u, (size_t)(s->ntst * s->ncol + 1) * (size_t)s->n
                           * sizeof *d->u);
    d->T = s->T;
    d->mu = s->mu;
    return SS_OK;
}

int ss_bvp_orbit_sample(ss_bvp_orbit *o,
                        int (*sample)(double t, double *y, void *ctx),
                        void *ctx)
{
    int N = o->ntst, m = o->ncol, n = o->n;
    for (int j = 0; j < N; j++) {
        double h = o->mesh[j + 1] - o->mesh[j];
        for (int k = 0; k < m; k++) {
            int st = sample(o->mesh[j] + h * k / m, o->u + (j * m + k) * n,
                            ctx);
            if (st)
                return st;
        }
    }
    memcpy(o->u + N * m * n, o->u, (size_t)n * sizeof *o->u);
    return SS_OK;
}

int ss__bvp_locate(const ss_bvp_orbit *o, double t, double *s)
{
    t -= floor(t);
    int lo = 0, hi = o->ntst;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (o->mesh[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    *s = (t - o->mesh[lo]) / (o->mesh[lo + 1] - o->mesh[lo]);
    return lo;
}

static void eval_d(const ss_bvp_orbit *o, double t, double *y, int d)
{
    double s, l[SS_BVP_NCOL_MAX + 1], dl[SS_BVP_NCOL_MAX + 1];
    int j = ss__bvp_locate(o, t, &s), m = o->ncol, n = o->n;
    double h = o->mesh[j + 1] - o->mesh[j];
    /* the values alone by the cheaper product form (the continuation
     * interpolates three orbits onto each step's mesh) */
    ss__bvp_lagrange(m, s, l, d ? dl : NULL);
    for (int c = 0; c < n; c++) {
        double v = 0;
        for (int k = 0; k <= m; k++)
            v += (d ? dl[k] / h : l[k]) * o->u[(j * m + k) * n + c];
        y[c] = v;
    }
}

void ss_bvp_eval(const ss_bvp_orbit *o, double t, double *y)
{
    eval_d(o, t, y, 0);
}

void ss_bvp_eval_dt(const ss_bvp_orbit *o, double t, double *dy)
{
    eval_d(o, t, dy, 1);
}

void ss__bvp_at_gauss(const ss_bvp_orbit *o, const ss__bvp_basis *b, int d,
                      double *out)
{
    int N = o->ntst, m = o->ncol, n = o->n;
    for (int j = 0; j < N; j++) {
        double h = o->mesh[j + 1] - o->mesh[j];
        for (int i = 0; i < m; i++)
            for (int c = 0; c < n; c++) {
                double v = 0;
                for (int k = 0; k <= m; k++)
                    v += (d ? b->D[i][k] / h : b->L[i][k])
                         * o->u[(j * m + k) * n + c];
                out[(j * m + i) * n + c] = v;
            }
    }
}

double ss__bvp_quad_row(const ss_bvp_orbit *o, const ss__bvp_basis *b,
                        const double *r, double weight, double *row)
{
    int N = o->ntst, m = o->ncol, n = o->n, Nm = N * m;
    double total = 0;
    for (int j = 0; j < N; j++) {
        double h = o->mesh[j + 1] - o->mesh[j];
        for (int i = 0; i < m; i++) {
            const double *ri = r + (j * m + i) * n;
            double hw = h * b->w[i];
            for (int k = 0; k <= m; k++) {
                int g = (j * m + k) % Nm;
                const double *u = o->u + (j * m + k) * n;
                double lk = hw * b->L[i][k];
                for (int c = 0; c < n; c++) {
                    total += lk * u[c] * ri[c];
                    if (row)
                        row[g * n + c] += weight * lk * ri[c];
                }
            }
        }
    }
    return total;
}

/* ---- the linear system --------------------------------------------------- */

/* column-major helpers */
#define CM(a, ld, i, j) ((a)[(size_t)(j) * (ld) + (i)])

/* Gaussian elimination with partial pivoting of the first k columns of
 * the rows x ncols column-major a (leading dimension ld), applied to all
 * its columns at once: the pivot rows end in rows 0..k-1, upper triangular
 * U in the first k columns (below it: the multipliers, unused), the other
 * rows the eliminated equations in the remaining columns.  As AUTO-07p's
 * condensation of parameters.  Written out because the blocks are small
 * (16 x 23 for n = 4, m = 4): LAPACK's QR (dgeqrf, dormqr) spent most of
 * its time in per-column BLAS calls and argument checks, 60 % of a whole
 * continuation.  Pivoting (|multipliers| <= 1) rather than reflecting
 * also keeps large Floquet multipliers better: at a mesh point (stage 2)
 * the two blocks' rows have disjoint v_0 and v_(k+1) columns, and a row
 * operation adds a multiple of one into the other's zeros there, where a
 * reflection subtracts nearly equal parts (its lower block is
 * 1 - tau v v^T, small when the pivot column is mostly in the new rows).
 * Measured: the multiplier 1e8 of test_bvp's linear direction converges
 * with NTST to 1e-12 relative (1.5e-9 at NTST 40, 4e-13 at 120), where
 * the reflections stalled at 1e-8 to 2e-7, 1e8 times the rounding unit.
 * Pivots are sought in the first prows rows only: the rows below them
 * (the border rows) are eliminated along, in the same vectorised loops,
 * instead of by a triangular solve of their own.  Returns 0, or c + 1 when
 * column c has no non-zero pivot (singular). */
static inline __attribute__((always_inline)) int
lu_elim_body(double *a, int ld, int prows, int rows, int k, int ncols,
             int *piv)
{
    for (int c = 0; c < k; c++) {
        double *x = a + (size_t)c * ld;
        int p = c;
        double amax = fabs(x[c]);
        for (int r = c + 1; r < prows; r++)
            if (fabs(x[r]) > amax)
                amax = fabs(x[r]), p = r;
        if (!(amax > 0))
            return c + 1;
        piv[c] = p;
        if (p != c)
            for (int j = c; j < ncols; j++) {
                double *y = a + (size_t)j * ld, t = y[c];
                y[c] = y[p], y[p] = t;
            }
        double inv = 1 / x[c];
        for (int r = c + 1; r < rows; r++)
            x[r] *= inv;
        for (int j = c + 1; j < ncols; j++) {
            double *y = a + (size_t)j * ld, piv = y[c];
            if (piv != 0)
                for (int r = c + 1; r < rows; r++)
                    y[r] -= x[r] * piv;
        }
    }
    return 0;
}

/* lu_elim with the sizes of the common case (n = 4, m = 4, two border
 * rows) known to the compiler, which then unrolls and vectorises the
 * loops over rows: a quarter of the elimination's time */
static int lu_elim(double *a, int ld, int prows, int rows, int k, int ncols,
                   int *piv)
{
    if (ld == 18 && prows == 16 && rows == 18 && k == 12 && ncols == 23)
        return lu_elim_body(a, 18, 16, 18, 12, 23, piv);
    if (ld == 10 && prows == 8 && rows == 10 && k == 4 && ncols == 15)
        return lu_elim_body(a, 10, 8, 10, 4, 15, piv);
    return lu_elim_body(a, ld, prows, rows, k, ncols, piv);
}

/* The same row operations (pivots piv, multipliers below the diagonal of
 * a's first k columns) on one more column b of length rows */
static void lu_apply(const double *a, int ld, int rows, int k,
                     const int *piv, double *b)
{
    for (int c = 0; c < k; c++) {
        const double *x = a + (size_t)c * ld;
        int p = piv[c];
        if (p != c) {
            double t = b[c];
            b[c] = b[p], b[p] = t;
        }
        double v = b[c];
        if (v != 0)
            for (int r = c + 1; r < rows; r++)
                b[r] -= x[r] * v;
    }
}

/* ---- the factorisation, kept ---------------------------------------- */

struct ss__bvp_lu {
    int N, m, n, np;            /* the system factorised */
    size_t cap_loc, cap_top, cap_s2, cap_g, cap_p1, cap_p2;
    double *loc;     /* per interval: pivot rows (U, the other columns),
                        multipliers below */
    int *piv1;       /* per interval: nI pivots */
    double *top;     /* per mesh point: its n pivot rows, row-major */
    double *S2;      /* per mesh point: the first n columns of its
                        eliminated block (U and multipliers) */
    int *piv2;       /* per mesh point: n pivots */
    double *G;       /* border rows on the mesh points */
    double F[(SS_BVP_NMAX + 2) * (SS_BVP_NMAX + 2)];   /* final LU */
    lapack_int ipiv[SS_BVP_NMAX + 2];
};

ss__bvp_lu *ss__bvp_lu_new(void)
{
    return calloc(1, sizeof(ss__bvp_lu));
}

void ss__bvp_lu_free(ss__bvp_lu *L)
{
    if (!L)
        return;
    free(L->loc), free(L->piv1), free(L->top), free(L->S2), free(L->piv2);
    free(L->G);
    free(L);
}

static int grow(void **p, size_t *cap, size_t want)
{
    if (*cap >= want)
        return 1;
    void *q = realloc(*p, want);
    if (!q)
        return 0;
    *p = q;
    *cap = want;
    return 1;
}

static int lu_reserve(ss__bvp_lu *L, int N, int m, int n, int np)
{
    const int nb = np, mn = m * n, nI = (m - 1) * n, ld = mn + nb;
    const int ncol_loc = nI + 2 * n + np + 1, ntop = 3 * n + np + 1;
    const int rows2 = 2 * n + nb;
    L->N = N, L->m = m, L->n = n, L->np = np;
    return grow((void **)&L->loc, &L->cap_loc,
                (size_t)N * ld * ncol_loc * sizeof *L->loc)
           && grow((void **)&L->piv1, &L->cap_p1,
                   (size_t)N * (nI + 1) * sizeof *L->piv1)
           && grow((void **)&L->top, &L->cap_top,
                   (size_t)N * n * ntop * sizeof *L->top)
           && grow((void **)&L->S2, &L->cap_s2,
                   (size_t)N * rows2 * n * sizeof *L->S2)
           && grow((void **)&L->piv2, &L->cap_p2,
                   (size_t)N * n * sizeof *L->piv2)
           && grow((void **)&L->G, &L->cap_g,
                   (size_t)nb * (N + 1) * n * sizeof *L->G);
}

/* Back substitution from v_0 and p (in delta) through the kept pivot rows,
 * their right-hand sides in place */
static void back_substitute(const ss__bvp_lu *L, double *delta)
{
    const int N = L->N, m = L->m, n = L->n, np = L->np, Nm = N * m;
    const int nb = np, mn = m * n, nI = (m - 1) * n, ld = mn + nb;
    const int ncol_loc = nI + 2 * n + np + 1, ntop = 3 * n + np + 1;
    const size_t loc_sz = (size_t)ld * ncol_loc;
    const double *pv = delta + Nm * n;
    for (int k = N - 1; k >= 1; k--) {
        const double *tk = L->top + (size_t)k * n * ntop;
        const double *v0 = delta, *v1 = delta + ((k + 1) % N) * m * n;
        double x[SS_BVP_NMAX];
        for (int r = 0; r < n; r++) {
            double s = tk[r * ntop + 3 * n + np];
            for (int c = 0; c < n; c++)
                s -= tk[r * ntop + n + c] * v0[c]
                     + tk[r * ntop + 2 * n + c] * v1[c];
            for (int p = 0; p < np; p++)
                s -= tk[r * ntop + 3 * n + p] * pv[p];
            x[r] = s;
        }
        for (int r = n - 1; r >= 0; r--) {
            double s = x[r];
            for (int c = r + 1; c < n; c++)
                s -= tk[r * ntop + c] * x[c];
            x[r] = s / tk[r * ntop + r];
        }
        memcpy(delta + (size_t)k * m * n, x, (size_t)n * sizeof *x);
    }
    for (int j = 0; j < N && nI > 0; j++) {
        const double *a = L->loc + (size_t)j * loc_sz;
        const double *vl = delta + (size_t)j * m * n;
        const double *vr = delta + (size_t)((j + 1) % N) * m * n;
        /* by columns (contiguous in a): x = rhs - [X Y C] (vl vr p),
         * then U x = x from the last row up */
        double *x = delta + ((size_t)j * m + 1) * n;
        memcpy(x, a + (size_t)(nI + 2 * n + np) * ld,
               (size_t)nI * sizeof *x);
        for (int c = 0; c < 2 * n + np; c++) {
            double v = c < n ? vl[c] : c < 2 * n ? vr[c - n] : pv[c - 2 * n];
            const double *col = a + (size_t)(nI + c) * ld;
            for (int r = 0; r < nI; r++)
                x[r] -= col[r] * v;
        }
        for (int c = nI - 1; c >= 0; c--) {
            const double *col = a + (size_t)c * ld;
            double v = x[c] / col[c];
            x[c] = v;
            for (int r = 0; r < c; r++)
                x[r] -= col[r] * v;
        }
    }
}

int ss__bvp_solve(const ss_bvp_system *sys, const ss_bvp_orbit *o, int np,
                  const double *brow, const double *brhs, int with_residual,
                  double *delta, double *Pout, double *Qout, double *rnorm,
                  ss_error *err)
{
    ss__bvp_lu L;
    memset(&L, 0, sizeof L);
    int st = ss__bvp_solve_lu(sys, o, np, brow, brhs, with_residual, delta,
                              Pout, Qout, rnorm, &L, err);
    free(L.loc), free(L.piv1), free(L.top), free(L.S2), free(L.piv2);
    free(L.G);
    return st;
}

int ss__bvp_solve_lu(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                     int np, const double *brow, const double *brhs,
                     int with_residual, double *delta, double *Pout,
                     double *Qout, double *rnorm, ss__bvp_lu *L,
                     ss_error *err)
{
    const int N = o->ntst, m = o->ncol, n = o->n, Nm = N * m;
    const int nb = np, mn = m * n, nI = (m - 1) * n;
    const int nrest = 2 * n + np + 1, ncol_loc = nI + nrest;
    const int nv = Nm * n + np;
    ss__bvp_basis b;
    ss__bvp_basis_init(m, &b);
    int st = SS_OK;
    /* storage (in L): per interval the eliminated local block; per mesh
     * point of the second stage its pivot rows and multipliers */
    const int ld = mn + nb;     /* the interval's rows, then the border's */
    size_t loc_sz = (size_t)ld * ncol_loc;
    const int ntop = 3 * n + np + 1;
    if (!lu_reserve(L, N, m, n, np))
        return ss_error_set(err, SS_ENOMEM, "collocation: out of memory");
    double *loc = L->loc, *top = L->top;
    /* border rows reduced onto the mesh points: G[b][j][c], j = 0..N */
    double *G = L->G;
    memset(G, 0, (size_t)nb * (N + 1) * n * sizeof *G);
    double Gp[2 * 2] = {0}, rb[2] = {0};
    for (int q = 0; q < nb; q++) {
        for (int p = 0; p < np; p++)
            Gp[q * np + p] = brow[(size_t)q * nv + Nm * n + p];
        rb[q] = brhs[q];
        for (int j = 0; j < N; j++)
            for (int c = 0; c < n; c++)
                G[((size_t)q * (N + 1) + j) * n + c]
                    = brow[(size_t)q * nv + (j * m) * n + c];
    }
    double res_max = 0;
    /* ---- stage 1: condensation of parameters ---- */
    for (int j = 0; j < N; j++) {
        double *a = loc + (size_t)j * loc_sz;
        memset(a, 0, loc_sz * sizeof *a);
        double h = o->mesh[j + 1] - o->mesh[j];
        const double *uj = o->u + (size_t)j * m * n;
        for (int i = 0; i < m; i++) {
            double y[SS_BVP_NMAX], f[SS_BVP_NMAX], J[SS_BVP_NMAX * SS_BVP_NMAX],
                fmu[SS_BVP_NMAX];
            for (int c = 0; c < n; c++) {
                double v = 0;
                for (int k = 0; k <= m; k++)
                    v += b.L[i][k] * uj[k * n + c];
                y[c] = v;
            }
            int s1 = sys->rhs(sys->ctx, o->mu, y, f);
            int s2 = s1 ? s1 : sys->jac(sys->ctx, o->mu, y, J,
                                        np > 1 ? fmu : NULL);
            if (s1 || s2) {
                st = ss_error_set(err, SS_ENUMERIC, "collocation: the vector "
                                  "field failed at t = %.6g of the orbit",
                                  o->mesh[j] + h * b.z[i]);
                goto done;
            }
            /* D_ik I - h T L_ik J_i, column by column (rows contiguous) */
            for (int k = 0; k <= m; k++) {
                int col0 = k == 0 ? nI : k == m ? nI + n : (k - 1) * n;
                double hTL = h * o->T * b.L[i][k];
                for (int d = 0; d < n; d++) {
                    double *col = a + (size_t)(col0 + d) * ld + i * n;
                    for (int c = 0; c < n; c++)
                        col[c] = -hTL * J[c * n + d];
                    col[d] += b.D[i][k];
                }
            }
            for (int c = 0; c < n; c++) {
                int row = i * n + c;
                CM(a, ld, row, nI + 2 * n) = -h * f[c];
                if (np > 1)
                    CM(a, ld, row, nI + 2 * n + 1) = -h * o->T * fmu[c];
                if (with_residual) {
                    double r = 0;
                    for (int k = 0; k <= m; k++)
                        r += b.D[i][k] * uj[k * n + c];
                    r -= h * o->T * f[c];
                    res_max = maxd(res_max, fabs(r));
                    CM(a, ld, row, nI + 2 * n + np) = -r;
                }
            }
        }
        if (nI > 0) {
            /* the border rows' interior coefficients, eliminated along */
            for (int q = 0; q < nb; q++)
                for (int k = 1; k < m; k++)
                    for (int c = 0; c < n; c++)
                        CM(a, ld, mn + q, (k - 1) * n + c)
                            = brow[(size_t)q * nv + (j * m + k) * n + c];
            if (lu_elim(a, ld, mn, ld, nI, ncol_loc,
                        L->piv1 + (size_t)j * (nI + 1)) != 0) {
                st = ss_error_set(err, SS_ELAPACK, "collocation: "
                                  "singular block at interval %d", j);
                goto done;
            }
            for (int q = 0; q < nb; q++) {
                double *g0 = G + ((size_t)q * (N + 1) + j) * n;
                double *g1 = G + ((size_t)q * (N + 1) + j + 1) * n;
                for (int c = 0; c < n; c++) {
                    g0[c] += CM(a, ld, mn + q, nI + c);
                    g1[c] += CM(a, ld, mn + q, nI + n + c);
                }
                for (int p = 0; p < np; p++)
                    Gp[q * np + p] += CM(a, ld, mn + q, nI + 2 * n + p);
                rb[q] += CM(a, ld, mn + q, nI + 2 * n + np);
            }
        }
    }
    /* ---- stage 2: the mesh points, one after the other ---- */
    /* current: [Qc | Pc | Cc | rc] rows of the condensed equations */
    double Pc[SS_BVP_NMAX * SS_BVP_NMAX], Qc[SS_BVP_NMAX * SS_BVP_NMAX];
    double Cc[SS_BVP_NMAX * 2], rc[SS_BVP_NMAX];
    {
        const double *a = loc;
        for (int r = 0; r < n; r++) {
            for (int c = 0; c < n; c++) {
                Pc[r * n + c] = CM(a, ld, nI + r, nI + c);
                Qc[r * n + c] = CM(a, ld, nI + r, nI + n + c);
            }
            for (int p = 0; p < np; p++)
                Cc[r * np + p] = CM(a, ld, nI + r, nI + 2 * n + p);
            rc[r] = CM(a, ld, nI + r, nI + 2 * n + np);
        }
    }
    {
        /* S column-major, rows: the 2n condensed equations, then the nb
         * border rows; columns: v_k (n), v_0 (n), v_{k+1} (n), p (np),
         * rhs */
        const int rows = 2 * n + nb, ncs = 3 * n + np + 1;
        double S[(2 * SS_BVP_NMAX + 2) * (3 * SS_BVP_NMAX + 3)];
        for (int k = 1; k < N; k++) {
            const double *a = loc + (size_t)k * loc_sz;
            memset(S, 0, (size_t)rows * ncs * sizeof *S);
            for (int r = 0; r < n; r++) {
                for (int c = 0; c < n; c++) {
                    CM(S, rows, r, c) = Qc[r * n + c];
                    CM(S, rows, r, n + c) = Pc[r * n + c];
                    CM(S, rows, n + r, c) = CM(a, ld, nI + r, nI + c);
                    CM(S, rows, n + r, 2 * n + c)
                        = CM(a, ld, nI + r, nI + n + c);
                }
                for (int p = 0; p < np; p++) {
                    CM(S, rows, r, 3 * n + p) = Cc[r * np + p];
                    CM(S, rows, n + r, 3 * n + p)
                        = CM(a, ld, nI + r, nI + 2 * n + p);
                }
                CM(S, rows, r, 3 * n + np) = rc[r];
                CM(S, rows, n + r, 3 * n + np)
                    = CM(a, ld, nI + r, nI + 2 * n + np);
            }
            for (int q = 0; q < nb; q++) {
                const double *gq = G + (size_t)q * (N + 1) * n;
                for (int c = 0; c < n; c++) {
                    CM(S, rows, 2 * n + q, c) = gq[(size_t)k * n + c];
                    CM(S, rows, 2 * n + q, n + c) = gq[c];
                    CM(S, rows, 2 * n + q, 2 * n + c)
                        = gq[(size_t)(k + 1) * n + c];
                }
                for (int p = 0; p < np; p++)
                    CM(S, rows, 2 * n + q, 3 * n + p) = Gp[q * np + p];
                CM(S, rows, 2 * n + q, 3 * n + np) = rb[q];
            }
            if (lu_elim(S, rows, 2 * n, rows, n, ncs,
                        L->piv2 + (size_t)k * n) != 0) {
                st = ss_error_set(err, SS_ELAPACK, "collocation: "
                                  "singular block at mesh point %d", k);
                goto done;
            }
            memcpy(L->S2 + (size_t)k * rows * n, S,
                   (size_t)rows * n * sizeof *S);
            double *tk = top + (size_t)k * n * ntop;
            /* top rows: R (upper), then X, Y, Z, w (row-major n x ntop) */
            for (int r = 0; r < n; r++)
                for (int c = 0; c < ntop; c++)
                    tk[r * ntop + c] = (c < n && c < r) ? 0
                                                        : CM(S, rows, r, c);
            for (int r = 0; r < n; r++) {
                for (int c = 0; c < n; c++) {
                    Pc[r * n + c] = CM(S, rows, n + r, n + c);
                    Qc[r * n + c] = CM(S, rows, n + r, 2 * n + c);
                }
                for (int p = 0; p < np; p++)
                    Cc[r * np + p] = CM(S, rows, n + r, 3 * n + p);
                rc[r] = CM(S, rows, n + r, 3 * n + np);
            }
            /* the border rows with v_k eliminated */
            for (int q = 0; q < nb; q++) {
                double *gq = G + (size_t)q * (N + 1) * n;
                for (int c = 0; c < n; c++) {
                    gq[(size_t)k * n + c] = 0;
                    gq[c] = CM(S, rows, 2 * n + q, n + c);
                    gq[(size_t)(k + 1) * n + c]
                        = CM(S, rows, 2 * n + q, 2 * n + c);
                }
                for (int p = 0; p < np; p++)
                    Gp[q * np + p] = CM(S, rows, 2 * n + q, 3 * n + p);
                rb[q] = CM(S, rows, 2 * n + q, 3 * n + np);
            }
        }
    }
    if (Pout)
        memcpy(Pout, Pc, (size_t)n * n * sizeof *Pout);
    if (Qout)
        memcpy(Qout, Qc, (size_t)n * n * sizeof *Qout);
    /* ---- the final system in v_0 and p ---- */
    {
        int nf = n + np;
        double *F = L->F, x[SS_BVP_NMAX + 2];
        lapack_int *ipiv = L->ipiv;
        for (int r = 0; r < n; r++) {
            for (int c = 0; c < n; c++)
                F[r * nf + c] = Pc[r * n + c] + Qc[r * n + c];
            for (int p = 0; p < np; p++)
                F[r * nf + n + p] = Cc[r * np + p];
            x[r] = rc[r];
        }
        for (int q = 0; q < nb; q++) {
            for (int c = 0; c < n; c++)
                F[(n + q) * nf + c] = G[((size_t)q * (N + 1)) * n + c]
                                      + G[((size_t)q * (N + 1) + N) * n + c];
            for (int p = 0; p < np; p++)
                F[(n + q) * nf + n + p] = Gp[q * np + p];
            x[n + q] = rb[q];
        }
        if (LAPACKE_dgetrf(LAPACK_ROW_MAJOR, nf, nf, F, nf, ipiv) != 0
            || LAPACKE_dgetrs(LAPACK_ROW_MAJOR, 'N', nf, 1, F, nf, ipiv, x,
                              1) != 0) {
            st = ss_error_set(err, SS_EDOMAIN, "collocation: the condensed "
                              "system is singular");
            goto done;
        }
        for (int c = 0; c < n; c++)
            delta[c] = x[c];
        for (int p = 0; p < np; p++)
            delta[Nm * n + p] = x[n + p];
    }
    /* ---- back substitution ---- */
    back_substitute(L, delta);
    for (int i = 0; i < nv; i++)
        if (!isfinite(delta[i])) {
            st = ss_error_set(err, SS_ENUMERIC, "collocation: non-finite "
                              "Newton step");
            break;
        }
    if (rnorm)
        *rnorm = res_max;
done:
    return st;
}

int ss__bvp_resolve(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                    ss__bvp_lu *L, const double *brhs, double *delta,
                    ss_error *err)
{
    const int N = L->N, m = L->m, n = L->n, np = L->np, Nm = N * m;
    const int nb = np, mn = m * n, nI = (m - 1) * n, ld = mn + nb;
    const int ncol_loc = nI + 2 * n + np + 1, ntop = 3 * n + np + 1;
    const int rows2 = 2 * n + nb, nf = n + np;
    const size_t loc_sz = (size_t)ld * ncol_loc;
    if (o->ntst != N || o->ncol != m || o->n != n)
        return ss_error_set(err, SS_EINVAL, "collocation: re-solve on "
                            "another mesh");
    ss__bvp_basis b;
    ss__bvp_basis_init(m, &b);
    double rb[2], rc[SS_BVP_NMAX], c0[SS_BVP_NMAX];
    for (int q = 0; q < nb; q++)
        rb[q] = brhs[q];
    /* stage 1: minus the residual at o, through each interval's row
     * operations; its pivot rows' part replaces the kept right-hand side */
    for (int j = 0; j < N; j++) {
        double *a = L->loc + (size_t)j * loc_sz;
        double h = o->mesh[j + 1] - o->mesh[j];
        const double *uj = o->u + (size_t)j * m * n;
        double col[(SS_BVP_NMAX * SS_BVP_NCOL_MAX) + 2];
        for (int i = 0; i < m; i++) {
            double y[SS_BVP_NMAX], f[SS_BVP_NMAX];
            for (int c = 0; c < n; c++) {
                double v = 0;
                for (int k = 0; k <= m; k++)
                    v += b.L[i][k] * uj[k * n + c];
                y[c] = v;
            }
            if (sys->rhs(sys->ctx, o->mu, y, f))
                return ss_error_set(err, SS_ENUMERIC, "collocation: the "
                                    "vector field failed at t = %.6g of the "
                                    "orbit", o->mesh[j] + h * b.z[i]);
            for (int c = 0; c < n; c++) {
                double r = 0;
                for (int k = 0; k <= m; k++)
                    r += b.D[i][k] * uj[k * n + c];
                col[i * n + c] = -(r - h * o->T * f[c]);
            }
        }
        for (int q = 0; q < nb; q++)
            col[mn + q] = 0;
        if (nI > 0)
            lu_apply(a, ld, ld, nI, L->piv1 + (size_t)j * (nI + 1), col);
        memcpy(a + (size_t)(ncol_loc - 1) * ld, col, (size_t)ld * sizeof *col);
        for (int q = 0; q < nb && nI > 0; q++)
            rb[q] += col[mn + q];
        if (j == 0)
            memcpy(c0, col + nI, (size_t)n * sizeof *c0);
    }
    /* stage 2: the condensed right-hand sides through each mesh point's */
    memcpy(rc, c0, (size_t)n * sizeof *rc);
    for (int k = 1; k < N; k++) {
        const double *a = L->loc + (size_t)k * loc_sz;
        double v[2 * SS_BVP_NMAX + 2];
        for (int r = 0; r < n; r++) {
            v[r] = rc[r];
            v[n + r] = CM(a, ld, nI + r, ncol_loc - 1);
        }
        for (int q = 0; q < nb; q++)
            v[2 * n + q] = rb[q];
        lu_apply(L->S2 + (size_t)k * rows2 * n, rows2, rows2, n,
                 L->piv2 + (size_t)k * n, v);
        double *tk = L->top + (size_t)k * n * ntop;
        for (int r = 0; r < n; r++) {
            tk[r * ntop + 3 * n + np] = v[r];
            rc[r] = v[n + r];
        }
        for (int q = 0; q < nb; q++)
            rb[q] = v[2 * n + q];
    }
    double x[SS_BVP_NMAX + 2];
    for (int r = 0; r < n; r++)
        x[r] = rc[r];
    for (int q = 0; q < nb; q++)
        x[n + q] = rb[q];
    if (LAPACKE_dgetrs(LAPACK_ROW_MAJOR, 'N', nf, 1, L->F, nf, L->ipiv, x,
                       1) != 0)
        return ss_error_set(err, SS_EDOMAIN, "collocation: the condensed "
                            "system is singular");
    for (int c = 0; c < n; c++)
        delta[c] = x[c];
    for (int p = 0; p < np; p++)
        delta[Nm * n + p] = x[n + p];
    back_substitute(L, delta);
    for (int i = 0; i < Nm * n + np; i++)
        if (!isfinite(delta[i]))
            return ss_error_set(err, SS_ENUMERIC, "collocation: non-finite "
                                "Newton step");
    return SS_OK;
}

/* ---- Newton at fixed mu -------------------------------------------------- */

/* The collocation residual's 2-norm squared, per unit length of mesh
 * (R / h: the ODE's defect at the Gauss points). */
static double residual2(const ss_bvp_system *sys, const ss_bvp_orbit *o,
                        const ss__bvp_basis *b)
{
    const int N = o->ntst, m = o->ncol, n = o->n;
    double s = 0;
    for (int j = 0; j < N; j++) {
        double h = o->mesh[j + 1] - o->mesh[j];
        const double *uj = o->u + (size_t)j * m * n;
        for (int i = 0; i < m; i++) {
            double y[SS_BVP_NMAX], f[SS_BVP_NMAX];
            for (int c = 0; c < n; c++) {
                double v = 0;
                for (int k = 0; k <= m; k++)
                    v += b->L[i][k] * uj[k * n + c];
                y[c] = v;
            }
            if (sys->rhs(sys->ctx, o->mu, y, f))
                return HUGE_VAL;
            for (int c = 0; c < n; c++) {
                double r = 0;
                for (int k = 0; k <= m; k++)
                    r += b->D[i][k] * uj[k * n + c];
                r = r / h - o->T * f[c];
                s += h * b->w[i] * r * r;
            }
        }
    }
    return isfinite(s) ? s : HUGE_VAL;
}

static double max_abs(const double *v, size_t k)
{
    double s = 0;
    for (size_t i = 0; i < k; i++)
        s = maxd(s, fabs(v[i]));
    return s;
}

int ss_bvp_newton(const ss_bvp_system *sys, const ss_bvp_opts *opts,
                  ss_bvp_orbit *o, int *iterations, ss_error *err)
{
    ss_bvp_opts op;
    if (opts)
        op = *opts;
    else
        ss_bvp_opts_default(&op);
    if (!(op.tol > 0))
        op.tol = SS_BVP_DEFAULT_TOL;
    if (op.newton_max <= 0)
        op.newton_max = 12;
    const int N = o->ntst, m = o->ncol, n = o->n, Nm = N * m;
    const size_t nv = (size_t)Nm * n + 1;
    ss__bvp_basis b;
    ss__bvp_basis_init(m, &b);
    double *rd = malloc((size_t)Nm * n * sizeof *rd);
    double *row = malloc(nv * sizeof *row);
    double *delta = malloc(nv * sizeof *delta);
    double *u0 = malloc(((size_t)Nm + 1) * n * sizeof *u0);
    int st = SS_OK;
    if (!rd || !row || !delta || !u0) {
        st = ss_error_set(err, SS_ENOMEM, "collocation: out of memory");
        goto out;
    }
    /* the phase reference: the orbit as given */
    ss__bvp_at_gauss(o, &b, 1, rd);
    double cref = ss__bvp_quad_row(o, &b, rd, 0, NULL);
    double rdn = max_abs(rd, (size_t)Nm * n);
    if (!(rdn > 0)) {
        st = ss_error_set(err, SS_EDOMAIN, "collocation: the initial orbit "
                          "is constant (an equilibrium, no phase)");
        goto out;
    }
    for (int it = 1; it <= op.newton_max; it++) {
        memset(row, 0, nv * sizeof *row);
        double phase = ss__bvp_quad_row(o, &b, rd, 1, row) - cref;
        double rhs = -phase;
        st = ss__bvp_solve(sys, o, 1, row, &rhs, 1, delta, NULL, NULL, NULL,
                           err);
        if (st != SS_OK)
            goto out;
        /* damped: the step halved (at most 12 times) until the defect
         * decreases, and never more than half the period; a full step
         * within the tolerance is taken as it is (the defect is at the
         * rounding level there and need not decrease) */
        double us0 = max_abs(o->u, (size_t)Nm * n);
        double dfull = max_abs(delta, nv - 1);
        int small = dfull <= 1e3 * op.tol * (1 + us0);
        double lam = 1;
        if (fabs(delta[nv - 1]) > 0.5 * fabs(o->T))
            lam = 0.5 * fabs(o->T) / fabs(delta[nv - 1]);
        double r0 = small ? 0 : residual2(sys, o, &b), T0 = o->T;
        memcpy(u0, o->u, (size_t)(Nm + 1) * n * sizeof *u0);
        for (int k = 0;; k++) {
            for (int g = 0; g < Nm; g++)
                for (int c = 0; c < n; c++)
                    o->u[(size_t)g * n + c] = u0[(size_t)g * n + c]
                                              + lam * delta[(size_t)g * n + c];
            memcpy(o->u + (size_t)Nm * n, o->u, (size_t)n * sizeof *o->u);
            o->T = T0 + lam * delta[nv - 1];
            if (small || k == 12)
                break;
            double r1 = residual2(sys, o, &b);
            if (r1 <= r0 * (1 - 0.25 * lam))
                break;
            lam *= 0.5;
        }
        double us = max_abs(o->u, (size_t)Nm * n);
        if (iterations)
            *iterations = it;
        if (!(o->T > 0)) {
            st = ss_error_set(err, SS_EMAXITER, "collocation: Newton drove "
                              "the period to %g", o->T);
            goto out;
        }
        if (dfull <= op.tol * (1 + us)
            && fabs(delta[nv - 1]) <= op.tol * (1 + o->T))
            goto out;
    }
    st = ss_error_set(err, SS_EMAXITER, "collocation: Newton did not "
                      "converge in %d iterations", op.newton_max);
out:
    free(rd);
    free(row);
    free(delta);
    free(u0);
    return st;
}
