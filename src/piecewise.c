/* piecewise.c: the piecewise-constructed solution of sec. 3: phases, their
 * closed forms, events and the transition rules (12)-(17). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include "piecewise_impl.h"

/* Zero-length phases in a row tolerated before SS_ECASCADE. */
#define CASCADE_MAX 16

struct ss_piecewise {
    ss_params p;
    ss_rule rule;
    ss_slip_modes modes;
    slip_basis slip;
    stick_basis stick;
    locator loc; /* the event locator, its options and counters */

    /* current phase, started at t0 from deviation state y0 */
    ss_phase_kind kind;
    double t0, y0[4];
    /* slip, modal, per kept mode j (eq. (18)): z_i(s) = z0_i
     * + sum_j Re(vc[i][j] (e^{lambda_j s} - 1)), vc = wt V c with
     * c = V^{-1} z0 (slip_start); the event row i = 3 also as vc lambda^n
     * (g^(n), n = 1..3) and as
     * |vc| |lambda|^n (n = 0: times |e^{lambda s} - 1| the scale of g;
     * n = 2..4: the bounds on g^(n) at s = 0, decaying as e^{sigma s}) */
    double complex vc[4][4];
    double complex wl[3][4]; /* vc lambda, vc lambda^2, vc lambda^3 */
    double wabs[4], wln[3][4], dgn0[3];
    double ez0, m2_energy;   /* slip: |z0|_Q, n_g2 |z0|_Q (slip_event) */
    double z0[4];            /* slip: y0 - dstar */
    double f0[4];            /* slip: y0' = A z0, the field at the start */
    double af0;              /* slip: (A f0)_4, theta''' at the start */
    double dstar[4];         /* slip: particular solution, eq. (21) */
    double theta_a;          /* stick: frozen theta, eq. (14)/(24) */
    double P0, P1, w0[2];    /* stick: particular p = P0 + P1 s, eq. (26) */
    double U0, U1;           /* stick: particular part of u, linear in s */
    /* stick: l w(s) = ec(s) a0 + es(s) b0 for l = (k, beta_v), l B, ...,
     * l B^4, since exp(B s) = ec I + es (B + gamma I) (stick_phase.c) */
    double sa[5], sb[5];
    double m2_stick;         /* stick: bound on |u''| for the whole phase */
    double m3_stick;         /* stick: the same for |u'''| */
    double amp[3];           /* stick, under-damped: |u^(n)| <= amp[n-2]
                              * e^{-gamma s}, n = 2..4 (else INFINITY) */
    double amp0;             /* stick: |u - U0 - U1 s| <= amp0 for all s >= 0 */

    /* event found by find_event, waiting for apply */
    int pending;
    double pend_t, pend_y[4];

    int short_run;
    int no_scan; /* 1: slips without the root-free scan (tests) */
    ss_piecewise_stats stats;
};

static const char *const phase_names[3] = {"slip-", "stick", "slip+"};

const char *ss_phase_name(ss_phase_kind kind)
{
    return kind >= -1 && kind <= 1 ? phase_names[kind + 1] : "unknown";
}

int ss_phase_parse(const char *name, ss_phase_kind *kind)
{
    for (int i = 0; i < 3; i++)
        if (name && strcmp(name, phase_names[i]) == 0) {
            *kind = (ss_phase_kind)(i - 1);
            return SS_OK;
        }
    return SS_EINVAL;
}

const char *ss_rule_name(ss_rule rule)
{
    return rule == SS_RULE_STATIC ? "static" : "paper";
}

int ss_rule_parse(const char *name, ss_rule *rule)
{
    if (name && strcmp(name, "paper") == 0)
        *rule = SS_RULE_PAPER;
    else if (name && strcmp(name, "static") == 0)
        *rule = SS_RULE_STATIC;
    else
        return SS_EINVAL;
    return SS_OK;
}

double ss_transmitted_torque(const ss_params *p, const double x[4])
{
    /* eq. (4) */
    return p->k * (x[0] - x[2]) + p->beta_v * (x[1] - x[3]);
}

ss_piecewise *ss_piecewise_alloc(const ss_params *p, ss_rule rule,
                                 ss_error *err)
{
    gsl_set_error_handler_off(); /* GSL must report, never abort */
    if (ss_params_check(p, err) != SS_OK)
        return NULL;
    if (rule != SS_RULE_PAPER && rule != SS_RULE_STATIC) {
        ss_error_set(err, SS_EINVAL, "unknown transition rule %d", (int)rule);
        return NULL;
    }
    ss_piecewise *pw = calloc(1, sizeof *pw);
    if (!pw) {
        ss_error_set(err, SS_ENOMEM, "cannot allocate the piecewise solver");
        return NULL;
    }
    pw->p = *p;
    pw->rule = rule;
    ss__locator_init(&pw->loc, 1e-15);
    if (ss__slip_basis_init(p, &pw->slip, &pw->modes, err) != SS_OK) {
        free(pw);
        return NULL;
    }
    ss__stick_basis_init(p, &pw->stick);
    double x0[4] = {0, 0, 0, 0};
    ss_piecewise_reset(pw, 0.0, x0, NULL);
    return pw;
}

void ss_piecewise_free(ss_piecewise *pw) { free(pw); }

const ss_params *ss_piecewise_params(const ss_piecewise *pw) { return &pw->p; }
const ss_slip_modes *ss_piecewise_modes(const ss_piecewise *pw)
{
    return &pw->modes;
}
ss_rule ss_piecewise_rule(const ss_piecewise *pw) { return pw->rule; }
ss_phase_kind ss_piecewise_phase(const ss_piecewise *pw) { return pw->kind; }
double ss_piecewise_phase_start(const ss_piecewise *pw) { return pw->t0; }

void ss_piecewise_get_stats(const ss_piecewise *pw, ss_piecewise_stats *s)
{
    *s = pw->stats;
    ss__locator_add_stats(&pw->loc, s);
}

int ss_piecewise_set_event_tol(ss_piecewise *pw, double rtol)
{
    if (!(rtol >= 1e-16 && rtol <= 1e-2))
        return SS_EINVAL;
    pw->loc.opts.rtol = rtol;
    return SS_OK;
}

/* ---- slip phase, eq. (18) ------------------------------------------- */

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
        dz[i] = mode_sum(pw->vc[i], pw->slip.nm, em1r, em1i);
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
static void slip_event(const void *ctx, double s, event_value *v)
{
    const ss_piecewise *pw = ctx;
    const slip_basis *b = &pw->slip;
    double z[4];
    if (b->modal) {
        /* Only the exponentials are costly; every row is a cheap sum.
         * g = theta_dot(0) + sum Re(vc (e^{lambda s} - 1)): its rounding
         * is that of theta_dot(0) and of the terms of the change, which
         * vanish with s.  (A scale of the terms of z itself, |Omega_0| +
         * |vc|, would hide a theta_dot that rises from 0 slower than
         * eps Omega_0 per step: a slip that starts with J_B theta'' =
         * u - W C_f tiny, which then ended at once, within that
         * rounding; tests/test_events.c.) */
        double em1r[4], em1i[4], ed[4];
        double g0 = pw->p.Omega_0 + pw->y0[3], sc = fabs(g0);
        double mb[3] = {0, 0, 0};
        ss__mode_expm1(b, s, em1r, em1i, ed);
        for (int j = 0; j < b->nm; j++) {
            sc += pw->wabs[j] * (fabs(em1r[j]) + fabs(em1i[j]));
            /* |v lambda^n e^{lambda h}| <= |v| |lambda|^n for h >= 0, since
             * Re lambda <= 0: bounds on g'', g''', g'''' that decay mode
             * by mode */
            for (int n = 0; n < 3; n++)
                mb[n] += pw->wln[n][j] * ed[j];
        }
        v->g = g0 + mode_sum(pw->vc[3], b->nm, em1r, em1i);
        v->dg = pw->dgn0[0] + mode_sum(pw->wl[0], b->nm, em1r, em1i);
        v->d2g = pw->dgn0[1] + mode_sum(pw->wl[1], b->nm, em1r, em1i);
        v->d3g = pw->dgn0[2] + mode_sum(pw->wl[2], b->nm, em1r, em1i);
        v->scale = sc;
        /* Both bounds hold for all later times; the energy bound is immune
         * to the modal basis' conditioning, the modal one forgets decayed
         * fast modes (stiff settings).  Take the smaller. */
        v->m2 = mb[0] < pw->m2_energy ? mb[0] : pw->m2_energy;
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
                    + (s * sf < sz ? s * sf : sz));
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
static double slip_scan(ss_piecewise *pw, double s_cap, event_value *at)
{
    const slip_basis *b = &pw->slip;
    at->g = NAN;
    if (!(b->scan_h > 0) || pw->no_scan)
        return 0;
    /* (only the kept modes' entries are set and read: an initialiser
     * would clear the whole struct, a rep stos on every slip) */
    slip_scan_in in;
    in.sigma = pw->kind;
    in.g0 = pw->p.Omega_0 + pw->y0[3];
    in.dg0 = pw->dgn0[0];
    in.m2e = pw->m2_energy;
    in.va = in.vla = 0;
    for (int j = 0; j < b->nm; j++) {
        in.v[j] = pw->vc[3][j];
        for (int k = 0; k < 3; k++) {
            in.vl[k][j] = pw->wl[k][j];
            in.bn[k][j] = pw->wln[k][j];
        }
        in.va += pw->wabs[j];
        in.vla += pw->wabs[j] * b->lamabs[j];
    }
    unsigned long n;
    double s = ss__slip_scan(b, &in, s_cap, &n, at);
    pw->stats.scan_points += n;
    return s;
}

static void slip_start(ss_piecewise *pw, int sigma)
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
     * conjugate), folded into vc = wt V c at once.  c is formed as
     * Lambda^{-1} V^{-1} (A z0): V^{-1} z0 would spread eps cond(V) |z0|
     * into every mode. */
    pw->dgn0[0] = pw->dgn0[1] = pw->dgn0[2] = 0;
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
            pw->vc[i][j] = CMPLX(vr * cr - vi * ci, vr * ci + vi * cr);
        }
        double ar = creal(pw->vc[3][j]), ai = cimag(pw->vc[3][j]);
        double lr = creal(b->lam[r]), li = cimag(b->lam[r]);
        /* (terms of a bounded state: their squares cannot overflow) */
        pw->wabs[j] = sqrt(ar * ar + ai * ai);
        for (int n = 0; n < 3; n++) { /* vc lambda^{n+1} */
            double tr = ar * lr - ai * li, ti = ar * li + ai * lr;
            ar = tr;
            ai = ti;
            pw->wl[n][j] = CMPLX(ar, ai);
            pw->dgn0[n] += ar;
        }
        pw->wln[0][j] = pw->wabs[j] * b->lam2[j];
        pw->wln[1][j] = pw->wln[0][j] * b->lamabs[j];
        pw->wln[2][j] = pw->wln[1][j] * b->lamabs[j];
    }
}

/* ---- stick phase, eqs. (23)-(26) ------------------------------------ */

/* Under-damped, the d-th derivative of l w is e^{-gamma s} (a cos(wd s) +
 * b sin(wd s) / wd) with a = sa[d], b = sb[d]: its amplitude. */
static double stick_amplitude(const ss_piecewise *pw, int d)
{
    double x = pw->sa[d], y = pw->sb[d] * pw->stick.inv_delta;
    return fabs(x) < 1e150 && fabs(y) < 1e150 ? sqrt(x * x + y * y)
                                              : hypot(x, y); /* (slow) */
}

static void stick_start(ss_piecewise *pw)
{
    const ss_params *p = &pw->p;
    double W0 = p->Omega_0, q0 = pw->y0[2];
    const stick_basis *b = &pw->stick;
    /* Particular solution of (15) in deviations: p = P0 + P1 s; the same as
     * h(t) of eq. (26) with alpha = Omega_0 t + p.  Written through the
     * drift speed pv = P1 + Omega_0 = Omega_0 kappa_i / (kappa_i + k) and
     * p0 - q0, without the cancellations of P1 + Omega_0 and of y0 - P0,
     * P0 - q0: p0, q0 and P0 grow like Omega_0 t where the top drive lags
     * far behind the ramp, and their rounding, times k, moved the release
     * (tests/test_piecewise.c, weak_controller_lag). */
    double pv = W0 * p->kappa_i * b->inv_kk, pq = pw->y0[0] - q0;
    pw->P1 = pv - W0;
    pw->w0[0] = (p->kappa_i * pw->y0[0] + p->k * pq - p->kappa_p * W0
                 + (p->kappa_p + p->beta_v) * pv)
                * b->inv_kk;
    pw->P0 = pw->y0[0] - pw->w0[0];
    pw->w0[1] = (pw->y0[1] + W0) - pv;
    pw->U0 = p->k * (pq - pw->w0[0]) + p->beta_v * pv;
    pw->U1 = p->k * pv;
    pw->theta_a = W0 * pw->t0 + q0;

    /* u - U0 - U1 s = l w, u' - U1 = l B w, u^(n) = l B^n w (eq. (4) with
     * theta frozen), each as ec a + es b with a = l w0, b = l (B + gamma) w0 */
    double l[2] = {p->k, p->beta_v};
    for (int d = 0; d < 5; d++) {
        double g = b->gamma, w1 = pw->w0[0], w2 = pw->w0[1];
        pw->sa[d] = l[0] * w1 + l[1] * w2;
        pw->sb[d] = l[0] * (g * w1 + w2) + l[1] * (-b->omega2 * w1 - g * w2);
        /* l <- l B, B = [[0, 1], [-omega2, -2 gamma]] */
        double l0 = -b->omega2 * l[1], l1 = l[0] - 2 * g * l[1];
        l[0] = l0;
        l[1] = l1;
    }
    /* The energy (kappa_i + k) w1^2 + J_T w2^2 does not increase: its value
     * at the start bounds u'' for the whole stick. */
    double ew = sqrt((p->kappa_i + p->k) * pw->w0[0] * pw->w0[0]
                     + p->J_T * pw->w0[1] * pw->w0[1]);
    pw->m2_stick = b->n_u2 * ew;
    pw->m3_stick = b->n_u3 * ew;
    /* Under-damped, u^(n) = e^{-gamma s} (a cos(wd s) + b sin(wd s) / wd):
     * its envelope, which decays. */
    int under = b->d2 < 0 && b->delta > 0;
    pw->amp[0] = under ? stick_amplitude(pw, 2) : INFINITY;
    /* u''' and u'''' only certify the last polish step (event_locate.c),
     * where a factor sqrt 2 is nothing: |a| + |b| / wd, without a root */
    for (int n = 1; n < 3; n++)
        pw->amp[n] = under ? fabs(pw->sa[n + 2])
                             + fabs(pw->sb[n + 2]) * b->inv_delta
                           : INFINITY;
    /* u itself: u - U0 - U1 s = l w(s), bounded by the energy of w0 and,
     * under-damped, by the amplitude of e^{-gamma s} (a cos + b sin / wd) */
    pw->amp0 = b->n_u0 * ew;
    if (under)
        pw->amp0 = ss__fmin(pw->amp0, stick_amplitude(pw, 0));
}

/* u(s) and its first three derivatives in stick, bounds for u'', u''',
 * u'''' (in v: the caller turns u into its event function), from exp(B s)
 * = ec I + es (B + gamma I) and e^{-gamma s} = e (ss__stick_cs). */
static void stick_torque_cs(const ss_piecewise *pw, double s, double ec,
                            double es, double e, event_value *v)
{
    const ss_params *p = &pw->p;
    const stick_basis *b = &pw->stick;
    double w1 = ec * pw->w0[0] + es * (b->gamma * pw->w0[0] + pw->w0[1]);
    double w2 = ec * pw->w0[1]
                + es * (-b->omega2 * pw->w0[0] - b->gamma * pw->w0[1]);
    v->g = pw->U0 + pw->U1 * s + ec * pw->sa[0] + es * pw->sb[0];
    v->dg = pw->U1 + ec * pw->sa[1] + es * pw->sb[1];
    v->d2g = ec * pw->sa[2] + es * pw->sb[2];
    v->d3g = ec * pw->sa[3] + es * pw->sb[3];
    v->aux[0] = w1; /* the state, for stick_deviation_near */
    v->aux[1] = w2;
    /* (amp is infinite unless under-damped: never inf * 0) */
    double me = isfinite(pw->amp[0]) ? pw->amp[0] * e : INFINITY;
    v->m2 = me < pw->m2_stick ? me : pw->m2_stick;
    v->m3 = isfinite(pw->amp[1]) ? pw->amp[1] * e : INFINITY;
    v->m4 = isfinite(pw->amp[2]) ? pw->amp[2] * e : INFINITY;
    if (b->d2 > 0) {
        /* over-damped: w = a+ (1, r+) e^{r+ s} + a- (1, r-) e^{r- s} with
         * real r+- <= 0, and u'' <= sum |a (k + beta_v r)| r^2 e^{r s}
         * for all later times; once the fast mode has decayed this is far
         * smaller than the energy bound (stiff damping) */
        double d = b->delta, rp = b->r_slow, rm = -b->gamma - d;
        double ap = (w2 - rm * w1) / (rp - rm), am = (rp * w1 - w2) / (rp - rm);
        double cp = fabs(ap * (p->k + p->beta_v * rp)) * rp * rp,
               cm = fabs(am * (p->k + p->beta_v * rm)) * rm * rm;
        if (cp + cm < v->m2)
            v->m2 = cp + cm;
        /* the same for u''' and u'''' */
        v->m3 = cp * fabs(rp) + cm * fabs(rm);
        v->m4 = cp * rp * rp + cm * rm * rm;
    }
    v->scale = fabs(pw->U0) + fabs(pw->U1 * s) + fabs(p->k * w1)
               + fabs(p->beta_v * w2) + p->W * p->S_f;
}

static void stick_torque(const ss_piecewise *pw, double s, event_value *v)
{
    double ec, es, e;
    ss__stick_cs(&pw->stick, s, &ec, &es, &e);
    stick_torque_cs(pw, s, ec, es, e, v);
}

/* Release at |u| = W S_f, either sign (eq. (16), ERRATA item 4). */
static void stick_event_pos(const void *ctx, double s, event_value *v)
{
    const ss_piecewise *pw = ctx;
    stick_torque(pw, s, v);
    v->g = pw->p.W * pw->p.S_f - v->g;
    v->dg = -v->dg;
    v->d2g = -v->d2g;
    v->d3g = -v->d3g;
}

static void stick_event_neg(const void *ctx, double s, event_value *v)
{
    const ss_piecewise *pw = ctx;
    stick_torque(pw, s, v);
    v->g = pw->p.W * pw->p.S_f + v->g;
}

/* The event functions in quad precision (phase_quad.c), for the locator's
 * last steps at a near tangency. */
static double stick_event_pos_hi(const void *ctx, double s, double dg[4],
                                 double *tau)
{
    const ss_piecewise *pw = ctx;
    return ss__phase_event_quad(&pw->p, SS_STICK, 1, pw->y0, s, dg, tau);
}
static double stick_event_neg_hi(const void *ctx, double s, double dg[4],
                                 double *tau)
{
    const ss_piecewise *pw = ctx;
    return ss__phase_event_quad(&pw->p, SS_STICK, -1, pw->y0, s, dg, tau);
}
static double slip_event_hi(const void *ctx, double s, double dg[4],
                            double *tau)
{
    const ss_piecewise *pw = ctx;
    return ss__phase_event_quad(&pw->p, pw->kind, 0, pw->y0, s, dg, tau);
}
static const event_fns slip_fns = {slip_event, slip_event_hi};
static const event_fns stick_pos_fns = {stick_event_pos, stick_event_pos_hi};
static const event_fns stick_neg_fns = {stick_event_neg, stick_event_neg_hi};

/* ---- extrema of a phase's function (monitors) ------------------------- */

/* A phase's function from s0 on, for the locator: the slope whose roots
 * are the function's extrema (stick: u', slip: theta''). */
typedef struct shift_ctx {
    const ss_piecewise *pw;
    double s0;
} shift_ctx;

/* Extrema at most, a guard against a phase that oscillates without end
 * (the monitor then reports what it has seen). */
#define EXTREMA_MAX 1000000

/* Every root of the slope f on [0, dur), in order: on(x, sigma, grazing),
 * sigma = +1 where the slope falls through 0 (a maximum of the function),
 * -1 where it rises (a minimum); grazing: a shoulder, a double root,
 * beyond which the slope keeps its sign. */
typedef void (*extremum_fn)(const ss_piecewise *pw, double x, int sigma,
                            int grazing, void *acc);

static void each_extremum(event_eval_fn f, shift_ctx *c, double dur,
                          extremum_fn on, void *acc)
{
    const ss_piecewise *pw = c->pw;
    locator L; /* (its own: the monitors' work is not the run's) */
    ss__locator_init(&L, 1e-15);
    const event_fns ev = {f, NULL};
    event_value v;
    f(c, 0, &v);
    /* the slope's sign just after the start */
    int sigma = v.g > 0 || (v.g == 0 && v.dg >= 0) ? 1 : -1;
    for (int n = 0; n < EXTREMA_MAX && c->s0 < dur; n++) {
        f(c, 0, &v);
        if (sigma * v.g < 0 && sigma * v.dg > 0) {
            /* just short of the root left behind (located to rounding):
             * a Newton step past it */
            c->s0 += 2 * fabs(v.g / v.dg) + 4 * DBL_EPSILON * c->s0;
            continue;
        }
        locate_result r;
        if (ss__locate(&L, &ev, c, sigma, 0, NULL, dur - c->s0,
                       pw->t0 + c->s0, &r, NULL)
                != SS_OK
            || !r.found)
            break; /* no extremum before dur (or a failure: none known) */
        double x = c->s0 + r.s;
        on(pw, x, sigma, r.grazing, acc);
        if (r.grazing) {
            /* the slope keeps its sign: on past the tangency's width,
             * where it is within rounding of 0 */
            c->s0 = x;
            f(c, 0, &v);
            double d = v.m2 > 0 ? sqrt(2 * SS_ROUNDING * DBL_EPSILON * v.scale
                                         / v.m2)
                                : 0;
            c->s0 = x + fmax(d, 1e-12 * (pw->t0 + x + 1));
        } else {
            sigma = -sigma;
            c->s0 = x > c->s0 ? x : nextafter(c->s0, INFINITY);
        }
    }
}

/* sigma theta'' from s0 on, from slip_event: g = theta''(s0 + s), g' =
 * theta''', g'' = theta'''' and the modal bounds of theta'''' and
 * theta^(5).  The terms of theta'' are those of theta_dot times |lambda|
 * at most: its rounding scale. */
static void slip_curvature(const void *ctx, double s, event_value *v)
{
    const shift_ctx *c = ctx;
    event_value t;
    slip_event(c->pw, c->s0 + s, &t);
    v->g = t.dg;
    v->dg = t.d2g;
    v->d2g = t.d3g;
    v->d3g = NAN;
    /* (slip_event's bounds on g''' and g'''' of g = theta_dot) */
    v->m2 = t.m3;
    v->m3 = t.m4;
    v->m4 = INFINITY;
    v->scale = t.scale * c->pw->slip.lam_max + fabs(c->pw->dgn0[0]);
}

typedef struct slip_acc {
    int k;          /* |theta_dot| = k theta_dot */
    double *maxv, *dip;
    double pending; /* a dip of |theta_dot|, until |theta_dot| rises */
} slip_acc;

static void slip_extremum(const ss_piecewise *pw, double x, int sigma,
                          int grazing, void *vacc)
{
    slip_acc *a = vacc;
    if (grazing)
        return; /* a shoulder: theta_dot goes on as it went */
    event_value t;
    slip_event(pw, x, &t);
    if (sigma > 0) /* theta'' falls through 0: a maximum of theta_dot */
        *a->maxv = fmax(*a->maxv, t.g);
    if (sigma == -a->k)
        a->pending = a->k * t.g;
    else if (a->pending == a->pending) {
        /* |theta_dot| rose again after the dip: the dip lies inside the
         * slip (not its end, tangent to theta_dot = 0) */
        *a->dip = fmin(*a->dip, fabs(a->pending));
        a->pending = NAN;
    }
}

int ss__slip_extrema(const ss_piecewise *pw, double dur, double *maxv,
                     double *dip)
{
    const slip_basis *b = &pw->slip;
    if (!b->modal || pw->kind == SS_STICK)
        return 0;
    shift_ctx c = {pw, 0};
    slip_acc a = {pw->kind == SS_SLIP_POS ? 1 : -1, maxv, dip, NAN};
    each_extremum(slip_curvature, &c, dur, slip_extremum, &a);
    return 1;
}

/* sigma u' from s0 on: g = u'(s0 + s), g' = u'', g'' = u''', g''' = u''''
 * (stick_torque's u''' bound, or the energy's, bounds g''). */
static void stick_slope(const void *ctx, double s, event_value *v)
{
    const shift_ctx *c = ctx;
    const ss_piecewise *pw = c->pw;
    double x = c->s0 + s, ec, es, e;
    event_value t;
    ss__stick_cs(&pw->stick, x, &ec, &es, &e);
    stick_torque_cs(pw, x, ec, es, e, &t);
    v->g = t.dg;
    v->dg = t.d2g;
    v->d2g = t.d3g;
    v->d3g = ec * pw->sa[4] + es * pw->sb[4];
    v->m2 = t.m3 < pw->m3_stick ? t.m3 : pw->m3_stick;
    v->m3 = t.m4;
    v->m4 = INFINITY;
    v->scale = fabs(pw->U1) + fabs(ec * pw->sa[1]) + fabs(es * pw->sb[1]);
}

/* sigma = +1: u' falls through 0, a maximum of u (a shoulder if grazing,
 * where u goes on rising); -1: a minimum.  The margin where |u| peaks. */
static void stick_extremum(const ss_piecewise *pw, double x, int sigma,
                           int grazing, void *vacc)
{
    (void)grazing;
    double *best = vacc;
    event_value t;
    stick_torque(pw, x, &t);
    if (sigma * t.g > 0)
        *best = fmin(*best, 1 - fabs(t.g) / (pw->p.W * pw->p.S_f));
}

double ss__stick_min_margin(const ss_piecewise *pw, double dur)
{
    double best = INFINITY;
    shift_ctx c = {pw, 0};
    each_extremum(stick_slope, &c, dur, stick_extremum, &best);
    return best;
}

/* ---- phases ----------------------------------------------------------- */

static void deviation_state(const ss_params *p, double t, const double x[4],
                            double y[4])
{
    y[0] = x[0] - p->Omega_0 * t;
    y[1] = x[1] - p->Omega_0;
    y[2] = x[2] - p->Omega_0 * t;
    y[3] = x[3] - p->Omega_0;
}

/* Deviation state of the current phase at relative time s. */
int ss__phase_deviation(const ss_piecewise *pw, double s, double y[4])
{
    if (pw->kind == SS_STICK) {
        double E[4];
        ss__stick_propagator(&pw->stick, s, E);
        y[0] = pw->P0 + pw->P1 * s + E[0] * pw->w0[0] + E[1] * pw->w0[1];
        y[1] = pw->P1 + E[2] * pw->w0[0] + E[3] * pw->w0[1];
        y[2] = pw->y0[2] - pw->p.Omega_0 * s;
        y[3] = -pw->p.Omega_0;
        return SS_OK;
    }
    double dz[4];
    int st = slip_dz(pw, s, dz);
    for (int i = 0; i < 4; i++)
        y[i] = pw->y0[i] + dz[i];
    slip_add_drift(pw, s, y);
    return st;
}

void ss__begin_phase(ss_piecewise *pw, ss_phase_kind kind, double t,
                     const double y[4])
{
    pw->kind = kind;
    pw->t0 = t;
    memcpy(pw->y0, y, sizeof pw->y0);
    pw->pending = 0;
    pw->stats.phases++;
    if (kind == SS_STICK)
        stick_start(pw);
    else
        slip_start(pw, kind == SS_SLIP_POS ? 1 : -1);
}

void ss__piecewise_set_scan(ss_piecewise *pw, int on) { pw->no_scan = !on; }

void ss__start_trajectory(ss_piecewise *pw, ss_phase_kind kind, double t,
                          const double y[4])
{
    pw->short_run = 0;
    ss__begin_phase(pw, kind, t, y);
}

double ss__phase_frequency(const ss_piecewise *pw)
{
    if (pw->kind == SS_STICK)
        return pw->stick.d2 < 0 ? pw->stick.delta : 0;
    double om = 0;
    for (int r = 0; r < 4; r++)
        om = fmax(om, fabs(cimag(pw->slip.lam[r])));
    return om;
}

/* Vector field of phase `kind` in deviations (for saltation matrices):
 * slip: J_B q'' = u - W C_f sgn; stick: q'' = 0 (theta frozen). */
void ss__field(const ss_piecewise *pw, ss_phase_kind kind, const double y[4],
               double f[4])
{
    const ss_params *p = &pw->p;
    double u = p->k * (y[0] - y[2]) + p->beta_v * (y[1] - y[3]);
    f[0] = y[1];
    f[1] = (-p->kappa_p * y[1] - p->kappa_i * y[0] - u) / p->J_T;
    f[2] = y[3];
    f[3] = kind == SS_STICK ? 0 : (u - p->W * p->C_f * (double)kind) / p->J_B;
}

/* State-transition matrix d y(s) / d y0 of the current phase (row-major).
 * Slip: V e^{Lambda s} V^{-1} or exp(A s); stick: exp(A_st s), A_st the slip
 * matrix with its last row zeroed (q' frozen at -Omega_0). */
int ss__phase_stm(const ss_piecewise *pw, double s, double Phi[16])
{
    const slip_basis *b = &pw->slip;
    if (pw->kind != SS_STICK && b->modal) {
        double complex e[4];
        for (int r = 0; r < 4; r++)
            e[r] = cexp(b->lam[r] * s);
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double complex acc = 0;
                for (int r = 0; r < 4; r++)
                    acc += b->V[4 * i + r] * e[r] * b->Vinv[4 * r + j];
                Phi[4 * i + j] = creal(acc);
            }
        return SS_OK;
    }
    double A[16];
    memcpy(A, b->A, sizeof A);
    if (pw->kind == SS_STICK)
        A[12] = A[13] = A[14] = A[15] = 0;
    return ss__expm(A, s, Phi);
}

ss_phase_kind ss__rule_after_slip(const ss_piecewise *pw, double u, int grazing)
{
    double lim = pw->p.W * (pw->rule == SS_RULE_PAPER ? pw->p.C_f : pw->p.S_f);
    if (grazing || fabs(u) <= lim)
        return SS_STICK;
    return u > 0 ? SS_SLIP_POS : SS_SLIP_NEG;
}

int ss_piecewise_reset(ss_piecewise *pw, double t0, const double x0[4],
                       ss_error *err)
{
    for (int i = 0; i < 4; i++)
        if (!isfinite(x0[i]))
            return ss_error_set(err, SS_EINVAL, "initial state component %d "
                                "is not finite", i + 1);
    if (!isfinite(t0))
        return ss_error_set(err, SS_EINVAL, "initial time is not finite");
    double y[4];
    deviation_state(&pw->p, t0, x0, y);
    ss_phase_kind kind;
    if (x0[3] != 0)
        kind = x0[3] > 0 ? SS_SLIP_POS : SS_SLIP_NEG;
    else {
        /* Sec. 3.2 with ERRATA item 5: slip only if |u| > W S_f. */
        double u = ss_transmitted_torque(&pw->p, x0);
        double ws = pw->p.W * pw->p.S_f;
        kind = fabs(u) > ws ? (u > 0 ? SS_SLIP_POS : SS_SLIP_NEG) : SS_STICK;
    }
    ss__start_trajectory(pw, kind, t0, y);
    if (kind == SS_STICK)
        pw->theta_a = x0[2]; /* exactly the given theta */
    return SS_OK;
}

static void absolute_state(const ss_piecewise *pw, double t, const double y[4],
                           double x[4])
{
    double W0 = pw->p.Omega_0;
    x[0] = W0 * t + y[0];
    x[1] = W0 + y[1];
    if (pw->kind == SS_STICK) {
        x[2] = pw->theta_a;
        x[3] = 0;
    } else {
        x[2] = W0 * t + y[2];
        x[3] = W0 + y[3];
    }
}

int ss_piecewise_state(const ss_piecewise *pw, double t, double x[4])
{
    double y[4];
    if (!(t >= pw->t0))
        return SS_EINVAL;
    int st = ss__phase_deviation(pw, t - pw->t0, y);
    if (st != SS_OK)
        return st;
    absolute_state(pw, t, y, x);
    for (int i = 0; i < 4; i++)
        if (!isfinite(x[i]))
            return SS_ENUMERIC;
    return SS_OK;
}

/* Terms of the exponential series of an argument of norm a <= 2^-6 that
 * leave its truncation, the next term's bound a^(K+1)/(K+1)!, below 1e-17
 * (eps / 20) of the unit the series adds to, and the reciprocals 1/k the
 * series takes. */
static int series_terms(double a)
{
    return a < 1e-4 ? 3 : a < 1e-3 ? 4 : a < 1e-2 ? 6 : 8;
}
static const double series_inv[9] = {0, 1, 1.0 / 2, 1.0 / 3, 1.0 / 4,
                                     1.0 / 5, 1.0 / 6, 1.0 / 7, 1.0 / 8};

/* The slip's deviation state at a root r found by the polish, from its
 * last evaluation at x = r.s_at (within the tolerance of r): e^{lambda r}
 * - 1 = em1(x) + e^{lambda x} expm1(lambda d), d = r - x, with expm1 of
 * the small lambda d by its Taylor series (at most 8 terms for |lambda d|
 * <= 2^-6, truncated below 1e-17), instead of the libmvec exponentials of
 * an evaluation at r: that evaluation is on the chain from one event to
 * the next.  0 where the series does not apply (nothing done). */
static int slip_deviation_near(const ss_piecewise *pw, const locate_result *r,
                               double y[4])
{
    const slip_basis *b = &pw->slip;
    double d = r->s - r->s_at;
    if (!b->modal || b->nm > 2 || !(d == d))
        return 0;
    double a = b->lam_max * fabs(d);
    if (!(a <= 0x1p-6))
        return 0;
    int K = series_terms(a);
    double em1r[4], em1i[4];
    for (int j = 0; j < b->nm; j++) {
        double zr = b->sig[j] * d, zi = b->om[j] * d;
        /* expm1(z) = z (1 + z/2 (1 + z/3 (... (1 + z/K)))) */
        double pr = 1, pi = 0;
        for (int k = K; k >= 2; k--) {
            double tr = (zr * pr - zi * pi) * series_inv[k];
            double ti = (zr * pi + zi * pr) * series_inv[k];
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
        y[i] = pw->y0[i] + mode_sum(pw->vc[i], b->nm, em1r, em1i);
    slip_add_drift(pw, r->s, y);
    return 1;
}

/* The same in stick: w(r) = exp(B d) w(x) from the state w(x) that the
 * polish's last evaluation formed (stick_torque_cs), by the series of
 * exp(B d) for |B|_inf |d| <= 2^-6. */
static int stick_deviation_near(const ss_piecewise *pw,
                                const locate_result *r, double y[4])
{
    const stick_basis *b = &pw->stick;
    double d = r->s - r->s_at;
    double nb = ss__fmax(1, b->omega2 + 2 * b->gamma), a = nb * fabs(d);
    if (!(a <= 0x1p-6))
        return 0;
    int K = series_terms(a);
    double t1 = r->at.aux[0], t2 = r->at.aux[1], w1 = t1, w2 = t2;
    for (int k = 1; k <= K; k++) { /* t <- B t d / k */
        double f = d * series_inv[k];
        double n1 = t2 * f, n2 = (-b->omega2 * t1 - 2 * b->gamma * t2) * f;
        t1 = n1;
        t2 = n2;
        w1 += t1;
        w2 += t2;
    }
    double s = r->s;
    y[0] = pw->P0 + pw->P1 * s + w1;
    y[1] = pw->P1 + w2;
    y[2] = pw->y0[2] - pw->p.Omega_0 * s;
    y[3] = -pw->p.Omega_0;
    return 1;
}

/* Proof that slip+ never ends: theta_dot = Omega_0 + c + z_4 (c = 0 but
 * for kappa_i = 0, the drift) with |z_4(s')| <= n_g |z(s)|_Q < Omega_0 + c
 * for s' >= s. */
static int slip_never_ends(const ss_piecewise *pw, double s)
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
 * = Omega_0 + z_4 with |z_4(s)| <= sum_j |vc_4j| e^{sigma_j s} (eq. (18)),
 * which decays mode by mode and is below Omega_0 from s_never on (all
 * sigma_j < 0; the slowest rate bounds them all).  The margin covers the
 * rounding of the modal coefficients (eps cond(V), cond <= 1e4 here) a
 * thousand times over.  INFINITY when no such time is proven.  With
 * exact = 0 a lower bound of that time, by log x >= 1 - 1/x: the search
 * goes that far first, and a slip phase that ends does so before it
 * (find_event), without the logarithm. */
static double slip_never_after(const ss_piecewise *pw, int exact)
{
    const slip_basis *b = &pw->slip;
    if (pw->kind != SS_SLIP_POS || !b->modal)
        return INFINITY;
    double sum = 0, sig = -INFINITY, zn = 0;
    for (int j = 0; j < b->nm; j++) {
        sum += pw->wabs[j];
        sig = ss__fmax(sig, b->sig[j]);
    }
    for (int i = 0; i < 4; i++)
        zn = ss__fmax(zn, fabs(pw->z0[i]));
    double target = pw->p.Omega_0 + pw->dstar[3]
                    - 1e3 * DBL_EPSILON * ss__fmax(1, pw->modes.condition)
                          * (sum + zn);
    if (!(sig < 0) || !(target > 0) || !isfinite(sum))
        return INFINITY;
    if (sum <= target)
        return 0;
    if (!exact)
        return (1 - target / sum) / -sig;
    /* sum e^{sig s} = target there; log's rounding is covered by a 1e-12
     * step on (each mode decays at least as fast as sig) */
    double s = log(sum / target) / -sig * (1 + 1e-12);
    return isfinite(s) ? s : INFINITY;
}

/* What the stick torque's bound proves: u = U0 + U1 s + l w(s) with
 * |l w| <= amp0 (stick_start) and U1 = k Omega_0 kappa_i / (kappa_i + k)
 * >= 0, so u cannot reach +W S_f before the returned time, where U0 + U1 s
 * + amp0 does (INFINITY: never), nor ever reach -W S_f (*neg_never) while
 * U0 - amp0 stays above it.  A margin covers rounding. */
static double stick_release_bounds(const ss_piecewise *pw, int *neg_never)
{
    double ws = pw->p.W * pw->p.S_f;
    double a = pw->amp0 + 1e3 * DBL_EPSILON * (ws + fabs(pw->U0) + pw->amp0);
    double room = ws - pw->U0 - a;
    *neg_never = pw->U1 >= 0 && ws + pw->U0 - a > 0 && isfinite(a);
    if (!(room > 0) || !isfinite(a))
        return 0;
    return pw->U1 > 0 ? room / pw->U1 : INFINITY;
}

int ss_piecewise_find_event(ss_piecewise *pw, double t_max, ss_event *ev,
                            ss_error *err)
{
    double s_max = t_max - pw->t0;
    if (!(s_max >= 0))
        return ss_error_set(err, SS_EINVAL, "horizon t = %.17g precedes the "
                            "phase start %.17g", t_max, pw->t0);
    locate_result r;
    int st;
    if (pw->kind != SS_STICK) {
        if (slip_never_ends(pw, 0))
            return SS_NEVER;
        /* the search need not go past the time the modes prove enough;
         * it goes to a lower bound of that time first */
        double s_lo = slip_never_after(pw, 0), s_never = s_lo;
        double cap0 = s_lo < s_max ? s_lo : s_max;
        event_value at;
        double s0 = slip_scan(pw, cap0, &at);
        if (pw->slip.blocks && pw->kind == SS_SLIP_POS) {
            /* Off the modal basis no time is proven ahead: the search
             * goes in doubling spans from 1 s, the blocks' bound tried at
             * the end of each (a slip that never ends, proven once its
             * fast block has decayed, is not followed to the horizon) */
            double from = 0, span = 1;
            for (int k = 0;; k++) {
                double cap = k < 64 && from + span < s_max ? from + span
                                                           : s_max;
                st = ss__locate(&pw->loc, &slip_fns, pw, pw->kind, from,
                                NULL, cap, pw->t0, &r, err);
                if (st != SS_HORIZON || cap >= s_max)
                    break;
                if (slip_never_ends(pw, r.s))
                    return SS_NEVER;
                from = r.s;
                span *= 2;
            }
        } else
            st = ss__locate(&pw->loc, &slip_fns, pw, pw->kind, s0,
                            isnan(at.g) ? NULL : &at, cap0, pw->t0, &r, err);
        if (st == SS_HORIZON && s_lo < s_max) {
            /* root-free up to s_lo: on to the time itself */
            s_never = slip_never_after(pw, 1);
            double cap = s_never < s_max ? s_never : s_max;
            if (cap > s_lo)
                st = ss__locate(&pw->loc, &slip_fns, pw, pw->kind, s_lo,
                                NULL, cap, pw->t0, &r, err);
        }
        /* no root up to s_max: a proof at the last point the search
         * reached (finite even for an infinite horizon) that none follows */
        if (st == SS_HORIZON
            && (s_never < s_max || slip_never_ends(pw, r.s)))
            return SS_NEVER;
    } else {
        int neg_never;
        double s_pos = stick_release_bounds(pw, &neg_never);
        r.s = s_max;
        r.found = r.grazing = 0;
        if (s_pos >= s_max)
            st = SS_HORIZON;
        else
            st = ss__locate(&pw->loc, &stick_pos_fns, pw, 1, s_pos, NULL,
                            s_max, pw->t0, &r, err);
        if (st < 0)
            return st;
        if (!neg_never) {
            locate_result rn;
            double s2 = st == SS_OK ? r.s : s_max;
            int st2 = ss__locate(&pw->loc, &stick_neg_fns, pw, 1, 0, NULL,
                                 s2, pw->t0, &rn, err);
            if (st2 < 0)
                return st2;
            if (st2 == SS_OK && (st != SS_OK || rn.s < r.s)) {
                r = rn;
                st = SS_OK;
            }
        }
    }
    if (st != SS_OK)
        return st;

    double y[4];
    /* from the polish's last evaluation where it can, else evaluated */
    int near = pw->kind != SS_STICK ? slip_deviation_near(pw, &r, y)
                                    : stick_deviation_near(pw, &r, y);
    if (!near && (st = ss__phase_deviation(pw, r.s, y)) != SS_OK)
        return ss_error_set(err, st, "cannot evaluate the phase at "
                            "t = %.17g", pw->t0 + r.s);
    y[3] = -pw->p.Omega_0; /* theta_dot = 0 exactly on the switching surface */
    ev->t = pw->t0 + r.s;
    ev->from = pw->kind;
    ev->grazing = r.grazing;
    absolute_state(pw, ev->t, y, ev->x);
    ev->x[3] = 0;
    ev->u = ss_transmitted_torque(&pw->p, ev->x);
    for (int i = 0; i < 4; i++)
        if (!isfinite(ev->x[i]) || !isfinite(ev->u))
            return ss_error_set(err, SS_ENUMERIC, "non-finite state at "
                                "t = %.17g", ev->t);
    if (pw->kind == SS_STICK)
        ev->to = ev->u > 0 ? SS_SLIP_POS : SS_SLIP_NEG; /* sgn u(t_b) */
    else {
        /* Rule (12)-(13), or the static rule (ERRATA item 7).  A grazing
         * end of slip has theta'' = 0, i.e. |u| = W C_f: it sticks. */
        ev->to = ss__rule_after_slip(pw, ev->u, r.grazing);
    }
    pw->pending = 1;
    pw->pend_t = ev->t;
    memcpy(pw->pend_y, y, sizeof y);
    return SS_OK;
}

int ss_piecewise_apply(ss_piecewise *pw, const ss_event *ev, ss_error *err)
{
    double y[4];
    if (pw->pending && ev->t == pw->pend_t)
        memcpy(y, pw->pend_y, sizeof y);
    else {
        if (!(ev->t >= pw->t0))
            return ss_error_set(err, SS_EINVAL, "event at t = %.17g precedes "
                                "the phase start %.17g", ev->t, pw->t0);
        deviation_state(&pw->p, ev->t, ev->x, y);
        y[3] = -pw->p.Omega_0;
    }
    double dur = ev->t - pw->t0;
    if (dur <= 1e-12 * (1 + fabs(ev->t)))
        pw->short_run++;
    else
        pw->short_run = 0;
    double theta = ev->x[2];
    ss__begin_phase(pw, ev->to, ev->t, y);
    if (ev->to == SS_STICK)
        pw->theta_a = theta;
    pw->stats.events++;
    if (pw->short_run > CASCADE_MAX)
        return ss_error_set(err, SS_ECASCADE, "event cascade: %d events at "
                            "t = %.17g, state (%.17g, %.17g, %.17g, %.17g), "
                            "u = %.17g", pw->short_run, ev->t, ev->x[0],
                            ev->x[1], ev->x[2], ev->x[3], ev->u);
    return SS_OK;
}

int ss_piecewise_run(ss_piecewise *pw, double t_end, ss_phase_fn fn,
                     void *ctx, ss_error *err)
{
    if (!(t_end >= pw->t0))
        return ss_error_set(err, SS_EINVAL, "t_end = %.17g precedes the "
                            "start %.17g", t_end, pw->t0);
    for (;;) {
        ss_event ev;
        int st = ss_piecewise_find_event(pw, t_end, &ev, err);
        if (st < 0)
            return st;
        if (st != SS_OK) {
            int r = fn ? fn(pw, NULL, t_end, ctx) : 0;
            return r ? r : SS_OK;
        }
        if (fn) {
            int r = fn(pw, &ev, ev.t, ctx);
            if (r)
                return r;
        }
        if ((st = ss_piecewise_apply(pw, &ev, err)) != SS_OK)
            return st;
    }
}
