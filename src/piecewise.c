/* piecewise.c: the piecewise-constructed solution of sec. 3: phases, their
 * closed forms, events and the transition rules (12)-(17). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "piecewise_impl.h"
#include "portable_math.h"

/* Zero-length phases in a row tolerated before SS_ECASCADE. */
#define CASCADE_MAX 16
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
    pw->scan = SS_SLIP_SCAN_ON;
    if (ss__slip_basis_init(p, &pw->slip, &pw->modes, err) != SS_OK) {
        free(pw);
        return NULL;
    }
    ss__stick_basis_init(p, &pw->stick);
    double x0[4] = {0, 0, 0, 0};
    ss_piecewise_reset(pw, 0.0, x0, NULL);
    return pw;
}

int ss_piecewise_set_params(ss_piecewise *pw, const ss_params *p,
                            ss_error *err)
{
    int st = ss_params_check(p, err);
    if (st != SS_OK)
        return st;
    /* (bitwise: a -0 for a 0 only costs a rebuild) */
    if (memcmp(&pw->p, p, sizeof *p) != 0) {
        slip_basis slip;
        ss_slip_modes modes;
        if ((st = ss__slip_basis_init(p, &slip, &modes, err)) != SS_OK)
            return st; /* pw keeps its parameters */
        pw->slip = slip;
        pw->modes = modes;
        ss__stick_basis_init(p, &pw->stick);
        pw->p = *p;
    }
    double x0[4] = {0, 0, 0, 0};
    return ss_piecewise_reset(pw, 0.0, x0, err);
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
    if (pw->kind == SS_STICK)
        return ss__stick_deviation(pw, s, y);
    return ss__slip_deviation(pw, s, y);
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
        ss__stick_start(pw);
    else
        ss__slip_start(pw, kind == SS_SLIP_POS ? 1 : -1);
}

void ss__piecewise_set_scan(ss_piecewise *pw, ss_slip_scan_mode mode)
{
    pw->scan = mode;
}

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
        om = ss__fmax(om, fabs(cimag(pw->slip.lam[r])));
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
        for (int r = 0; r < 4; r++) { /* cexp, host-independent */
            double complex z = b->lam[r] * s;
            double ex = ss__pm_exp(creal(z)), sn, cs;
            ss__pm_sincos(cimag(z), &sn, &cs);
            e[r] = CMPLX(ex * cs, ex * sn);
        }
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
int ss_piecewise_find_event(ss_piecewise *pw, double t_max, ss_event *ev,
                            ss_error *err)
{
    double s_max = t_max - pw->t0;
    if (!(s_max >= 0))
        return ss_error_set(err, SS_EINVAL, "horizon t = %.17g precedes the "
                            "phase start %.17g", t_max, pw->t0);
    locate_result r;
    int st;
    double y[4];
    int near = 0;
    if (pw->kind != SS_STICK)
        st = ss__slip_end(pw, s_max, &r, y, &near, err);
    else
        st = ss__stick_end(pw, s_max, &r, y, &near, err);
    if (st != SS_OK)
        return st;
    /* the state from the polish's last evaluation where it can, else
     * evaluated */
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
