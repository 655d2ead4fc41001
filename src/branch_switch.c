/* branch_switch.c: the doubled section map P o P and the switch onto the
 * doubled branch at a period doubling (see stickslip/branch_switch.h). */
#include <math.h>
#include <string.h>
#include <lapacke.h>
#include "stickslip/branch_switch.h"
#include "cycle_impl.h"

#define NMAX SS_CONT_NMAX
#define NEWTON_MAX 40

/* C = A B, n x n row-major. */
static void matmul(int n, const double *A, const double *B, double *C)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            double s = 0;
            for (int k = 0; k < n; k++)
                s += A[i * n + k] * B[k * n + j];
            C[i * n + j] = s;
        }
}

/* The second leg's sequence after the first's, the phase at the junction
 * once: the smooth model's "slip+ stick slip+" starts and ends in the
 * phase at its section, the piecewise model's "stick slip+" does not. */
static void append(char *out, size_t size, size_t *len, const char *t)
{
    size_t k = strlen(t);
    if (*len + k >= size) /* (cut, as the legs' own texts are) */
        k = size - 1 - *len;
    memcpy(out + *len, t, k);
    *len += k;
    out[*len] = '\0';
}

static void join_sequences(char *out, size_t size, const char *a,
                           const char *b)
{
    const char *last = strrchr(a, ' ');
    last = last ? last + 1 : a;
    size_t first = strcspn(b, " "), len = 0;
    if (*a && strlen(last) == first && strncmp(last, b, first) == 0) {
        b += first;
        b += strspn(b, " ");
    }
    out[0] = '\0';
    append(out, size, &len, a);
    if (*a && *b)
        append(out, size, &len, " ");
    append(out, size, &len, b);
}

/* Multipliers of the doubled cycle: eig(DP), the ntriv smallest in
 * modulus flagged trivial (the piecewise model's stick collapses one
 * direction in each leg, so in their product too). */
static int multipliers(int n, const double *DP, int ntriv,
                       ss_cont_point *info, ss_error *err)
{
    double a[NMAX * NMAX], vl[1], vr[1];
    memcpy(a, DP, (size_t)(n * n) * sizeof *a);
    lapack_int st = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', n, a, n,
                                  info->mult_re, info->mult_im, vl, 1, vr, 1);
    if (st != 0)
        return ss_error_set(err, SS_ELAPACK, "dgeev on D(P o P) failed "
                            "(info = %d)", (int)st);
    info->nmult = n;
    for (int i = 0; i < n; i++)
        info->trivial[i] = 0;
    for (int k = 0; k < ntriv && k < n; k++) {
        int best = -1;
        for (int i = 0; i < n; i++)
            if (!info->trivial[i]
                && (best < 0 || hypot(info->mult_re[i], info->mult_im[i])
                                    < hypot(info->mult_re[best],
                                            info->mult_im[best])))
                best = i;
        info->trivial[best] = 1;
    }
    info->max_abs_multiplier = 0;
    info->stable = 1;
    for (int i = 0; i < n; i++)
        if (!info->trivial[i]) {
            double r = hypot(info->mult_re[i], info->mult_im[i]);
            info->max_abs_multiplier = fmax(info->max_abs_multiplier, r);
            if (!(r < 1))
                info->stable = 0;
        }
    return SS_OK;
}

static int twice_eval(void *vctx, double mu, const double *x, double *Px,
                      double *DP, ss_cont_point *info, ss_error *err)
{
    const ss_doubled_ctx *c = vctx;
    const ss_cycle_map *b = &c->base;
    int n = b->n;
    double y[NMAX], D1[NMAX * NMAX], D2[NMAX * NMAX];
    ss_cont_point i1, i2;
    memset(&i1, 0, sizeof i1);
    memset(&i2, 0, sizeof i2);
    int st = b->eval(b->ctx, mu, x, y, DP ? D1 : NULL, info ? &i1 : NULL,
                     err);
    if (st != SS_OK) {
        if (info)
            info->label = i1.label;
        return st;
    }
    st = b->eval(b->ctx, mu, y, Px, DP ? D2 : NULL, info ? &i2 : NULL, err);
    if (st != SS_OK) {
        if (info)
            info->label = i2.label;
        return st;
    }
    if (DP)
        matmul(n, D2, D1, DP);
    if (!info)
        return SS_OK;
    *info = i1;
    info->label = NULL;
    info->period = i1.period + i2.period;
    info->stick_duration = i1.stick_duration + i2.stick_duration;
    info->max_theta_dot = fmax(i1.max_theta_dot, i2.max_theta_dot);
    for (int k = 0; k < SS_CONT_NMON; k++) /* the nearer leg's margin */
        info->monitor[k] = fmin(i1.monitor[k], i2.monitor[k]);
    join_sequences(info->sequence, sizeof info->sequence, i1.sequence,
                   i2.sequence);
    if (DP) {
        int ntriv = 0;
        for (int i = 0; i < i1.nmult; i++)
            ntriv += i1.trivial[i] != 0;
        st = multipliers(n, DP, ntriv, info, err);
    }
    return st;
}

/* The monitors of both legs, the smaller of each (0 stays "none" in the
 * smooth model, whose map leaves them at 0). */
static int twice_monitor(void *vctx, double mu, const double *x,
                         ss_cont_point *info, ss_error *err)
{
    const ss_doubled_ctx *c = vctx;
    const ss_cycle_map *b = &c->base;
    double y[NMAX];
    ss_cont_point m2 = *info;
    int st = b->eval(b->ctx, mu, x, y, NULL, NULL, err);
    if (st == SS_OK)
        st = b->monitor(b->ctx, mu, x, info, err);
    if (st == SS_OK)
        st = b->monitor(b->ctx, mu, y, &m2, err);
    if (st != SS_OK)
        return st;
    for (int k = 0; k < SS_CONT_NMON; k++)
        info->monitor[k] = fmin(info->monitor[k], m2.monitor[k]);
    return SS_OK;
}

int ss_cycle_map_doubled(ss_cycle_map *twice, ss_doubled_ctx *ctx,
                         const ss_cycle_map *base, ss_error *err)
{
    if (!base || base->n < 1 || base->n > NMAX || !base->eval)
        return ss_error_set(err, SS_EINVAL, "a section map of dimension "
                            "1 to %d is needed", NMAX);
    if (ss_pw_cycle_map_is_frame(base))
        return ss_error_set(err, SS_EINVAL, "the piecewise map in kappa_i "
                            "works in the frame that stays finite as "
                            "kappa_i -> 0, whose values are a residual, not "
                            "the return: period doubling is not followed in "
                            "kappa_i (switch in another parameter)");
    ctx->base = *base;
    twice->n = base->n;
    twice->eval = twice_eval;
    twice->ctx = ctx;
    twice->monitor = base->monitor ? twice_monitor : NULL;
    twice->watch = base->watch; /* the same margins, of either leg */
    twice->exact = base->exact;
    return SS_OK;
}

/* The real eigenvector of DP (n x n) for the eigenvalue nearest -1, unit,
 * its largest component positive (a reproducible sign). */
static int flip_vector(int n, const double *DP, double *v, double *lambda,
                       ss_error *err)
{
    double a[NMAX * NMAX], wr[NMAX], wi[NMAX], vl[1], vr[NMAX * NMAX];
    memcpy(a, DP, (size_t)(n * n) * sizeof *a);
    lapack_int st = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'V', n, a, n, wr,
                                  wi, vl, 1, vr, n);
    if (st != 0)
        return ss_error_set(err, SS_ELAPACK, "dgeev on DP at the period "
                            "doubling failed (info = %d)", (int)st);
    int k = -1;
    for (int i = 0; i < n; i++)
        if (wi[i] == 0 && (k < 0 || fabs(wr[i] + 1) < fabs(wr[k] + 1)))
            k = i;
    if (k < 0 || !(fabs(wr[k] + 1) <= 0.05))
        return ss_error_set(err, SS_EDOMAIN, "no real multiplier near -1 "
                            "at the point (nearest %.6g): not a period "
                            "doubling", k < 0 ? NAN : wr[k]);
    double norm = 0, big = 0;
    for (int i = 0; i < n; i++) {
        v[i] = vr[i * n + k];
        norm += v[i] * v[i];
        if (fabs(v[i]) > fabs(big))
            big = v[i];
    }
    norm = sqrt(norm) * (big < 0 ? -1 : 1);
    for (int i = 0; i < n; i++)
        v[i] /= norm;
    *lambda = wr[k];
    return SS_OK;
}

int ss_switch_period_doubling(const ss_cycle_map *base,
                              const ss_cycle_map *twice, double mu_pd,
                              const double *x_pd, double eps,
                              ss_pd_switch *sw, ss_error *err)
{
    int n = base->n;
    memset(sw, 0, sizeof *sw);
    if (twice->n != n)
        return ss_error_set(err, SS_EINVAL, "the doubled map's dimension "
                            "%d is not the map's %d", twice->n, n);
    double Px[NMAX], DP[NMAX * NMAX];
    int st = base->eval(base->ctx, mu_pd, x_pd, Px, DP, NULL, err);
    if (st != SS_OK)
        return st;
    if ((st = flip_vector(n, DP, sw->v, &sw->multiplier, err)) != SS_OK)
        return st;
    double scale = 1;
    for (int i = 0; i < n; i++)
        scale = fmax(scale, fabs(x_pd[i]));
    sw->eps = eps > 0 ? eps : 1e-3 * scale;
    /* (the exact map's difference quotient in mu may be short) */
    double hmu = (base->exact ? 1e-7 : 1e-5) * fmax(1, fabs(mu_pd));
    double x[NMAX + 1], F[NMAX], Fp[NMAX], Fm[NMAX], D2[NMAX * NMAX];
    for (int i = 0; i < n; i++)
        x[i] = x_pd[i] + sw->eps * sw->v[i];
    x[n] = mu_pd;
    for (int it = 1; it <= NEWTON_MAX; it++) {
        double Pp[NMAX], Pm[NMAX];
        if ((st = twice->eval(twice->ctx, x[n], x, Px, D2, NULL, err))
                != SS_OK
            || (st = twice->eval(twice->ctx, x[n] + hmu, x, Pp, NULL, NULL,
                                 err)) != SS_OK
            || (st = twice->eval(twice->ctx, x[n] - hmu, x, Pm, NULL, NULL,
                                 err)) != SS_OK)
            return ss_error_set(err, st, "the doubled cycle near %.17g: %s",
                                x[n], err ? err->message : "");
        /* [D(P o P) - I | dF/dmu; v^T 0] dz = -[F; v.(x - x*) - eps] */
        double J[NMAX * (NMAX + 1)], b[NMAX + 1], rhs[NMAX + 1];
        double g = -sw->eps;
        for (int i = 0; i < n; i++) {
            F[i] = Px[i] - x[i];
            Fp[i] = Pp[i] - x[i];
            Fm[i] = Pm[i] - x[i];
            for (int j = 0; j < n; j++)
                J[i * (n + 1) + j] = D2[i * n + j] - (i == j);
            J[i * (n + 1) + n] = (Fp[i] - Fm[i]) / (2 * hmu);
            rhs[i] = -F[i];
            b[i] = sw->v[i];
            g += sw->v[i] * (x[i] - x_pd[i]);
        }
        b[n] = 0;
        rhs[n] = -g;
        if (ss__bordered_solve(n + 1, J, b, rhs) != SS_OK)
            return ss_error_set(err, SS_EDOMAIN, "singular bordered system "
                                "at %.17g (iteration %d)", x[n], it);
        double dx = 0, xs = 1;
        for (int i = 0; i <= n; i++) {
            x[i] += rhs[i];
            dx = fmax(dx, fabs(rhs[i]) / (i < n ? 1 : fmax(1, fabs(x[n]))));
            xs = fmax(xs, i < n ? fabs(x[i]) : 1);
        }
        if (!isfinite(dx))
            return ss_error_set(err, SS_ENUMERIC, "Newton on P o P diverged "
                                "from %.17g", mu_pd);
        if (dx <= 1e-11 * xs) {
            sw->iterations = it;
            break;
        }
    }
    if (!sw->iterations)
        return ss_error_set(err, SS_EMAXITER, "Newton on P o P from the "
                            "period doubling at %.17g did not converge in %d "
                            "iterations", mu_pd, NEWTON_MAX);
    if ((st = twice->eval(twice->ctx, x[n], x, Px, NULL, NULL, err))
            != SS_OK
        || (st = base->eval(base->ctx, x[n], x, F, NULL, NULL, err)) != SS_OK)
        return st;
    for (int i = 0; i < n; i++) {
        sw->residual = fmax(sw->residual, fabs(Px[i] - x[i]));
        sw->separation = fmax(sw->separation, fabs(F[i] - x[i]));
        sw->x[i] = x[i];
    }
    sw->mu = x[n];
    /* P(x) lies near x* - eps v: the two returns are 2 eps |v| apart, at
     * least 2 eps / sqrt(n) in the largest component; back on the period-1
     * cycle they coincide */
    if (!(sw->separation >= 0.5 * sw->eps))
        return ss_error_set(err, SS_ENUMERIC, "Newton on P o P fell back "
                            "onto the period-1 cycle (returns %.3g apart)",
                            sw->separation);
    sw->side = sw->mu > mu_pd ? 1 : sw->mu < mu_pd ? -1 : 0;
    if (!sw->side)
        return ss_error_set(err, SS_EDOMAIN, "the doubled cycle at amplitude "
                            "%.3g lies at the period doubling's parameter "
                            "itself: no side to follow it to", sw->eps);
    return SS_OK;
}
