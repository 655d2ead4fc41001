/* slip_phase.c: the slip phase of the piecewise solution, eq. (18): its
 * start, its state and event function in closed form, the scan's inputs,
 * and the proofs that a slip+ never ends. */
#include <float.h>
#include <math.h>
#include "piecewise_impl.h"
#include "portable_math.h"

static double slip_energy_norm(const ss_params *p, const double z[4])
{
    double pq = z[0] - z[2];
    return sqrt(p->kappa_i * z[0] * z[0] + p->k * pq * pq
                + p->J_T * z[1] * z[1] + p->J_B * z[3] * z[3]);
}

/* Re(v (e^{lambda s} - 1)) summed over the kept modes. */
static double mode_sum(const double complex *v, int nm, const double em1r[4],
                       const double em1i[4])
{
    double acc = 0;
    for (int j = 0; j < nm; j++)
        acc += creal(v[j]) * em1r[j] - cimag(v[j]) * em1i[j];
    return acc;
}

/* The change dz(s) = z(s) - z0 = y(s) - y0 of the slip state since the
 * phase start, evaluated as sum V c (e^{lambda s} - 1), or off the modal
 * basis as int_0^s e^{A r} f0 dr (ss__slip_expm_change), so that the state
 * y0 + dz keeps its digits when the particular solution d is huge (huge W)
 * and z nearly cancels it. */
static void modal_change(const ss_piecewise *pw, const double em1r[4],
                         const double em1i[4], double dz[4])
{
    for (int i = 0; i < 4; i++)
        dz[i] = mode_sum(pw->mode_coef[i], pw->slip.nm, em1r, em1i);
}

static int slip_dz(const ss_piecewise *pw, double s, double dz[4])
{
    if (pw->slip.modal) {
        double em1r[4], em1i[4], ed[4];
        ss__mode_expm1(&pw->slip, s, em1r, em1i, ed);
        modal_change(pw, em1r, em1i, dz);
        return SS_OK;
    }
    return ss__slip_expm_change(&pw->slip, s, pw->f0, dz);
}

/* z(s) = y(s) - dstar = z0 + dz(s). */
static int slip_z(const ss_piecewise *pw, double s, double z[4])
{
    int st = slip_dz(pw, s, z);
    for (int i = 0; i < 4; i++)
        z[i] += pw->z0[i];
    return st;
}

/* y(s) = y0 + dz(s) + c s (1, 0, 1, 0): the particular solution's drift
 * where kappa_i = 0 (c = 0 otherwise: nothing added). */
static void slip_add_drift(const ss_piecewise *pw, double s, double y[4])
{
    double c = pw->dstar[3];
    if (c != 0) {
        y[0] += c * s;
        y[2] += c * s;
    }
}

/* g = theta_dot = Omega_0 + q' (the end of slip, sec. 3.1.1). */
void ss__slip_event(const void *ctx, double s, event_value *v)
{
    const ss_piecewise *pw = ctx;
    const slip_basis *b = &pw->slip;
    double z[4];
    if (b->modal) {
        /* Only the exponentials are costly; every row is a cheap sum.
         * g = theta_dot(0) + sum Re(mode_coef (e^{lambda s} - 1)): its
         * rounding is that of theta_dot(0) and of the terms of the change,
         * which
         * vanish with s.  (A scale of the terms of z itself, |Omega_0| +
         * |mode_coef|, would hide a theta_dot that rises from 0 slower than
         * eps Omega_0 per step: a slip that starts with J_B theta'' =
         * u - W C_f tiny, which then ended at once, within that
         * rounding; tests/test_events.c.) */
        double em1r[4], em1i[4], ed[4];
        double g0 = pw->p.Omega_0 + pw->y0[3], sc = fabs(g0);
        double mb[3] = {0, 0, 0};
        ss__mode_expm1(b, s, em1r, em1i, ed);
        for (int j = 0; j < b->nm; j++) {
            sc += pw->gt.abs[j] * (fabs(em1r[j]) + fabs(em1i[j]));
            /* |v lambda^n e^{lambda h}| <= |v| |lambda|^n for h >= 0, since
             * Re lambda <= 0: bounds on g'', g''', g'''' that decay mode
             * by mode */
            for (int n = 0; n < 3; n++)
                mb[n] += pw->gt.bound[n][j] * ed[j];
        }
        v->g = g0 + mode_sum(pw->mode_coef[3], b->nm, em1r, em1i);
        v->dg = pw->gt.dg0[0]
                + mode_sum(pw->gt.lam[0], b->nm, em1r, em1i);
        v->d2g = pw->gt.dg0[1]
                 + mode_sum(pw->gt.lam[1], b->nm, em1r, em1i);
        v->d3g = pw->gt.dg0[2]
                 + mode_sum(pw->gt.lam[2], b->nm, em1r, em1i);
        v->scale = sc;
        /* Both bounds hold for all later times; the energy bound is immune
         * to the modal basis' conditioning, the modal one forgets decayed
         * fast modes (stiff settings).  Take the smaller. */
        v->m2 = ss__fmin(mb[0], pw->m2_energy);
        v->m3 = mb[1];
        v->m4 = mb[2];
        v->aux[0] = em1r[0];
        v->aux[1] = em1r[1];
        v->aux[2] = em1i[0];
        v->aux[3] = em1i[1];
        return;
    }
    /* Off the modal basis, from the change dz and the field f0 = A z0 at
     * the start, never from z itself, whose terms are huge where dstar is
     * (huge W): g = theta_dot(0) + dz_4, g' = (A z)_4 = f0_4 + (A dz)_4,
     * g'' = (A^2 z)_4 = (A f0)_4 + (A^2 dz)_4. */
    double dz[4], bn[3] = {INFINITY, INFINITY, INFINITY};
    if (b->blocks)
        ss__slip_blocks_eval(b, s, pw->f0, dz, bn);
    else if (slip_dz(pw, s, dz) != SS_OK) {
        v->g = v->dg = v->d2g = v->d3g = v->m2 = v->m3 = v->m4 = v->scale
            = NAN;
        return;
    }
    double acc = pw->f0[3], acc2 = pw->af0, sdz = 0, sf = 0, sz = 0;
    for (int j = 0; j < 4; j++) {
        acc += b->A[12 + j] * dz[j];
        acc2 += b->r2[j] * dz[j];
        z[j] = pw->z0[j] + dz[j];
        sdz += fabs(dz[j]);
        sf += fabs(pw->f0[j]);
        sz += fabs(pw->z0[j]) + fabs(z[j]);
    }
    v->g = pw->p.Omega_0 + pw->y0[3] + dz[3];
    v->dg = acc;
    v->d2g = acc2;
    /* expm's error grows with the terms it combines: the change along the
     * way, bounded by s |f0| and by |z0| + |z| */
    v->scale = 4 * (fabs(pw->p.Omega_0) + fabs(pw->y0[3]) + sdz
                    + ss__fmin(s * sf, sz));
    v->m2 = b->n_g2 * slip_energy_norm(&pw->p, z);
    /* the blocks' bounds, block by block (slip_blocks.c), forget a decayed
     * block, the energy's does not: the smaller; g''' is not formed off
     * the modal basis (its terms, of z itself, are huge where dstar is) */
    if (bn[0] < v->m2)
        v->m2 = bn[0];
    v->d3g = NAN;
    v->m3 = bn[1];
    v->m4 = bn[2];
}

/* How far the slip is proven root-free from its start by the scan
 * (slip_scan.c), which costs no evaluation, and the event function there
 * (at->g = NaN: not known). */
double ss__slip_scan_phase(ss_piecewise *pw, double s_cap, event_value *at)
{
    const slip_basis *b = &pw->slip;
    at->g = NAN;
    if (!(b->scan_h > 0) || pw->scan == SS_SLIP_SCAN_OFF)
        return 0;
    slip_scan_in in;
    ss__slip_scan_in_set(b, pw->kind, pw->p.Omega_0 + pw->y0[3],
                         pw->m2_energy, pw->mode_coef[3], &pw->gt, &in);
    unsigned long n;
    double s = ss__slip_scan(b, &in, s_cap, &n, at);
    pw->stats.scan_points += n;
    return s;
}

void ss__slip_start(ss_piecewise *pw, int sigma)
{
    const slip_basis *b = &pw->slip;
    /* (z0 from the values, not read back from dstar: the compiler's
     * paired loads of two scalar stores stall their forwarding) */
    double d1 = sigma * b->d1, d2 = sigma * b->d2, c = sigma * b->drift;
    pw->dstar[0] = d1;
    pw->dstar[1] = c;
    pw->dstar[2] = d2;
    pw->dstar[3] = c;
    pw->z0[0] = pw->y0[0] - d1;
    pw->z0[1] = pw->y0[1] - c;
    pw->z0[2] = pw->y0[2] - d2;
    pw->z0[3] = pw->y0[3] - c;
    /* E(z) does not increase in slip: the bound n_g2 |z|_Q on g'' taken at
     * the phase start holds for all of it */
    pw->ez0 = slip_energy_norm(&pw->p, pw->z0);
    pw->m2_energy = b->n_g2 * pw->ez0;
    /* Both forms of eq. (18) start from A z0 = y0', the vector field at
     * the phase start (10)-(11), not from z0: z0 is huge where alpha and
     * theta lag far behind Omega_0 t (a weak top-drive controller: |p|,
     * |q| ~ Omega_0 t) or where W C_f / kappa_i is (huge W), while y0' is
     * not, and u enters it through p - q (tests/test_piecewise.c,
     * weak_controller_lag; tests/test_stiff.c, huge_weight). */
    const ss_params *p = &pw->p;
    double u0 = p->k * (pw->y0[0] - pw->y0[2])
                + p->beta_v * (pw->y0[1] - pw->y0[3]);
    double *w = pw->f0;
    w[0] = pw->y0[1];
    w[1] = -(p->kappa_p * pw->y0[1] + p->kappa_i * pw->y0[0] + u0)
           * b->inv_JT;
    w[2] = pw->y0[3];
    w[3] = (u0 - sigma * p->W * p->C_f) * b->inv_JB;
    if (c != 0) {
        /* kappa_i = 0: z' = y' - c (1, 0, 1, 0), the drift taken out */
        w[0] -= c;
        w[2] -= c;
    }
    if (!b->modal) {
        pw->af0 = 0;
        for (int j = 0; j < 4; j++)
            pw->af0 += b->A[12 + j] * w[j];
        return;
    }
    /* The per-mode terms of eq. (18) for this phase, once: c = V^{-1} z0
     * of the kept modes (cr + i ci; the other member of a pair is its
     * conjugate), folded into mode_coef = wt V c at once.  c is formed as
     * Lambda^{-1} V^{-1} (A z0): V^{-1} z0 would spread eps cond(V) |z0|
     * into every mode. */
    pw->gt.dg0[0] = pw->gt.dg0[1] = pw->gt.dg0[2] = 0;
    for (int j = 0; j < b->nm; j++) {
        int r = b->mode[j];
        double wr = 0, wi = 0;
        for (int l = 0; l < 4; l++) {
            wr += creal(b->Vinv[4 * r + l]) * w[l];
            wi += cimag(b->Vinv[4 * r + l]) * w[l];
        }
        /* c = (wr + i wi) / lambda (a kept lambda != 0: the zero root of
         * kappa_i = 0 is not kept) */
        double lr0 = b->ilam_re[j], li0 = b->ilam_im[j];
        double cr = wr * lr0 - wi * li0, ci = wr * li0 + wi * lr0;
        for (int i = 0; i < 4; i++) {
            double vr = b->wt[j] * creal(b->V[4 * i + r]),
                   vi = b->wt[j] * cimag(b->V[4 * i + r]);
            pw->mode_coef[i][j] = CMPLX(vr * cr - vi * ci, vr * ci + vi * cr);
        }
        ss__slip_g_term(b, j, pw->mode_coef[3][j], &pw->gt);
    }
}

/* The slip's deviation state at relative time s: y0 + dz(s), and the drift
 * where kappa_i = 0. */
int ss__slip_deviation(const ss_piecewise *pw, double s, double y[4])
{
    double dz[4];
    int st = slip_dz(pw, s, dz);
    for (int i = 0; i < 4; i++)
        y[i] = pw->y0[i] + dz[i];
    slip_add_drift(pw, s, y);
    return st;
}

/* The slip's deviation state at a root r found by the polish, from its
 * last evaluation at x = r.s_at (within the tolerance of r): e^{lambda r}
 * - 1 = em1(x) + e^{lambda x} expm1(lambda d), d = r - x, with expm1 of
 * the small lambda d by its Taylor series (at most 8 terms for |lambda d|
 * <= 2^-6, truncated below 1e-17), instead of the libmvec exponentials of
 * an evaluation at r: that evaluation is on the chain from one event to
 * the next.  0 where the series does not apply (nothing done). */
int ss__slip_deviation_near(const ss_piecewise *pw, const locate_result *r,
                               double y[4])
{
    const slip_basis *b = &pw->slip;
    double d = r->s - r->s_at;
    if (!b->modal || b->nm > 2 || !(d == d))
        return 0;
    double a = b->lam_max * fabs(d);
    if (!(a <= 0x1p-6))
        return 0;
    int K = ss__series_terms(a);
    double em1r[4], em1i[4];
    for (int j = 0; j < b->nm; j++) {
        double zr = b->sig[j] * d, zi = b->om[j] * d;
        /* expm1(z) = z (1 + z/2 (1 + z/3 (... (1 + z/K)))) */
        double pr = 1, pi = 0;
        for (int k = K; k >= 2; k--) {
            double tr = (zr * pr - zi * pi) * ss__series_inv[k];
            double ti = (zr * pi + zi * pr) * ss__series_inv[k];
            pr = 1 + tr;
            pi = ti;
        }
        double xr = zr * pr - zi * pi, xi = zr * pi + zi * pr;
        double er = r->at.aux[j], ei = r->at.aux[2 + j];
        /* em1(r) = em1(x) + (1 + em1(x)) expm1(lambda d) */
        em1r[j] = er + ((1 + er) * xr - ei * xi);
        em1i[j] = ei + ((1 + er) * xi + ei * xr);
    }
    /* (y0 + the change row by row, not through an array of the change:
     * its scalar stores, read back in pairs, stall their forwarding) */
    for (int i = 0; i < 4; i++)
        y[i] = pw->y0[i] + mode_sum(pw->mode_coef[i], b->nm, em1r, em1i);
    slip_add_drift(pw, r->s, y);
    return 1;
}
/* Proof that slip+ never ends: theta_dot = Omega_0 + c + z_4 (c = 0 but
 * for kappa_i = 0, the drift) with |z_4(s')| <= n_g |z(s)|_Q < Omega_0 + c
 * for s' >= s. */
int ss__slip_never_ends(const ss_piecewise *pw, double s)
{
    if (pw->kind != SS_SLIP_POS)
        return 0;
    double z[4], g_inf = pw->p.Omega_0 + pw->dstar[3];
    const slip_basis *b = &pw->slip;
    if (b->blocks) {
        /* the blocks' bound, which forgets a decayed block (the energy's
         * keeps every mode's energy); its margin covers the rounding of
         * the blocks' coordinates, eps cond(Y) of them, a thousand
         * times over */
        double bd = ss__slip_blocks_bound(b, s, pw->f0);
        if (bd + 1e3 * DBL_EPSILON * b->cond_y * (bd + fabs(g_inf)) < g_inf)
            return 1;
    }
    if (s == 0)
        return b->n_g * pw->ez0 < g_inf;
    if (slip_z(pw, s, z) != SS_OK)
        return 0;
    return b->n_g * slip_energy_norm(&pw->p, z) < g_inf;
}

/* A time after which slip+ provably never ends, from the modes: theta_dot
 * = Omega_0 + z_4 with |z_4(s)| <= sum_j |mode_coef_4j| e^{sigma_j s}
 * (eq. (18)), which decays mode by mode and is below Omega_0 from s_never
 * on (all sigma_j < 0; the slowest rate bounds them all).  The margin
 * covers the rounding of the modal coefficients (eps cond(V), cond <= 1e4
 * here) a thousand times over.  never_terms gives sum_j |mode_coef_4j|,
 * the slowest rate and the target below which the sum must fall: NEVER_NO
 * where no such time is proven, NEVER_AT_ONCE where the sum is below it
 * already. */
enum { NEVER_NO, NEVER_AT_ONCE, NEVER_LATER };
static int never_terms(const ss_piecewise *pw, double *sum_out,
                       double *sig_out, double *target_out)
{
    const slip_basis *b = &pw->slip;
    if (pw->kind != SS_SLIP_POS || !b->modal)
        return NEVER_NO;
    double sum = 0, sig = -INFINITY, zn = 0;
    for (int j = 0; j < b->nm; j++) {
        sum += pw->gt.abs[j];
        sig = ss__fmax(sig, b->sig[j]);
    }
    for (int i = 0; i < 4; i++)
        zn = ss__fmax(zn, fabs(pw->z0[i]));
    double target = pw->p.Omega_0 + pw->dstar[3]
                    - 1e3 * DBL_EPSILON * ss__fmax(1, pw->modes.condition)
                          * (sum + zn);
    if (!(sig < 0) || !(target > 0) || !isfinite(sum))
        return NEVER_NO;
    *sum_out = sum;
    *sig_out = sig;
    *target_out = target;
    return sum <= target ? NEVER_AT_ONCE : NEVER_LATER;
}

/* That time (INFINITY: none proven): sum e^{sig s} = target there. */
double ss__slip_never_after(const ss_piecewise *pw)
{
    double sum, sig, target;
    int k = never_terms(pw, &sum, &sig, &target);
    if (k != NEVER_LATER)
        return k == NEVER_NO ? INFINITY : 0;
    /* log's rounding is covered by a 1e-12 step on (each mode decays at
     * least as fast as sig) */
    double s = ss__pm_log(sum / target) / -sig * (1 + 1e-12);
    return isfinite(s) ? s : INFINITY;
}

/* A lower bound of that time, by log x >= 1 - 1/x, without the
 * logarithm: the search goes that far first, and a slip phase that ends
 * does so before it (find_event). */
double ss__slip_never_after_lower(const ss_piecewise *pw)
{
    double sum, sig, target;
    int k = never_terms(pw, &sum, &sig, &target);
    if (k != NEVER_LATER)
        return k == NEVER_NO ? INFINITY : 0;
    return (1 - target / sum) / -sig;
}

/* The slip's event function in quad precision (phase_quad.c), for the
 * locator's last steps at a near tangency. */
static double slip_event_hi(const void *ctx, double s, double dg[4],
                            double *tau)
{
    const ss_piecewise *pw = ctx;
    return ss__phase_event_quad(&pw->p, pw->kind, 0, pw->y0, s, dg, tau);
}
static const event_fns slip_fns = {ss__slip_event, slip_event_hi};

/* The slip's end, theta_dot = 0 (sec. 3.1.1), up to s_max: SS_OK with
 * the root in *r and, where the polish's last evaluation gives it, the
 * state there in y (*near = 1), SS_NEVER where the slip+ provably never
 * ends, else the locator's status (SS_HORIZON: none up to s_max). */
int ss__slip_end(ss_piecewise *pw, double s_max, locate_result *r,
                 double y[4], int *near, ss_error *err)
{
    int st;
    if (ss__slip_never_ends(pw, 0))
        return SS_NEVER;
    /* the search need not go past the time the modes prove enough;
     * it goes to a lower bound of that time first */
    double s_lo = ss__slip_never_after_lower(pw), s_never = s_lo;
    double cap0 = ss__fmin(s_lo, s_max);
    event_value at;
    double s0 = ss__slip_scan_phase(pw, cap0, &at);
    if (pw->slip.blocks && pw->kind == SS_SLIP_POS) {
        /* Off the modal basis no time is proven ahead: the search
         * goes in doubling spans from 1 s, the blocks' bound tried at
         * the end of each (a slip that never ends, proven once its
         * fast block has decayed, is not followed to the horizon) */
        double from = 0, span = 1;
        for (int k = 0;; k++) {
            double cap = k < 64 && from + span < s_max ? from + span
                                                       : s_max;
            st = ss__locate(&pw->loc, &slip_fns, pw, pw->kind, from, NULL,
                            cap, pw->t0, r, err);
            if (st != SS_HORIZON || cap >= s_max)
                break;
            if (ss__slip_never_ends(pw, r->s))
                return SS_NEVER;
            from = r->s;
            span *= 2;
        }
    } else
        st = ss__locate(&pw->loc, &slip_fns, pw, pw->kind, s0,
                        isnan(at.g) ? NULL : &at, cap0, pw->t0, r, err);
    if (st == SS_HORIZON && s_lo < s_max) {
        /* root-free up to s_lo: on to the time itself */
        s_never = ss__slip_never_after(pw);
        double cap = ss__fmin(s_never, s_max);
        if (cap > s_lo)
            st = ss__locate(&pw->loc, &slip_fns, pw, pw->kind, s_lo, NULL,
                            cap, pw->t0, r, err);
    }
    /* no root up to s_max: a proof at the last point the search
     * reached (finite even for an infinite horizon) that none follows */
    if (st == SS_HORIZON
        && (s_never < s_max || ss__slip_never_ends(pw, r->s)))
        return SS_NEVER;
    if (st == SS_OK) /* from the polish's last evaluation */
        *near = ss__slip_deviation_near(pw, r, y);
    return st;
}
