/* curve2.c: two-parameter continuation of folds of cycles, grazing ends of
 * the piecewise cycle branch and Hopf points (see stickslip/curve2.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_cblas.h>
#include <gsl/gsl_errno.h>
#include <lapacke.h>
#include "stickslip/curve2.h"
#include "stickslip/smooth_cycles.h"
#include "cycle_impl.h"
#include "piecewise_impl.h"

#define NZ 6                /* unknowns: x (3), s, mu1, mu2 */
#define CORRECTOR_MAX 30
#define BACKTRACK_MAX 12
#define HMIN 1e-6

static const char *const kind_names[] = {"fold", "grazing", "hopf"};

const char *ss_curve_kind_name(ss_curve_kind k)
{
    return k >= SS_CURVE_FOLD && k <= SS_CURVE_HOPF ? kind_names[k] : "?";
}

int ss_curve_kind_parse(const char *name, ss_curve_kind *k)
{
    for (int i = 0; i < 3; i++)
        if (name && strcmp(name, kind_names[i]) == 0) {
            *k = (ss_curve_kind)i;
            return SS_OK;
        }
    return SS_EINVAL;
}

void ss_curve_result_free(ss_curve_result *res)
{
    if (!res)
        return;
    free(res->points);
    memset(res, 0, sizeof *res);
}

/* ---- the defining systems ---------------------------------------------- */

typedef struct problem {
    ss_curve_kind kind;
    const ss_cycle_model *model; /* (the table's entry of the public flag) */
    int n, i1, i2;
    ss_rule rule;
    ss_params base;          /* the model's parameters but mu1, mu2 */
    double s1, s2;           /* scales: mu_i = s_i Z[n + i - 1] */
    double max_period;
    ss_error *err;
} problem;

/* The grazing cycle of the piecewise model (n = 4 unknowns x, s): from the
 * stick onset x the stick phase (eqs. (23)-(26)) releases into slip+, and
 * the slip (eq. (18)) reaches theta_dot = 0 at its relative time s with
 * theta_ddot = 0 (tangency: the end of the cycle branch, where the slip no
 * longer quite comes back to rest), back at the stick onset x.  Only the
 * release is an event; the tangency is imposed, not located, so the system
 * stays smooth where the event time of the grazing stick onset would not
 * be (its sensitivity grows like 1 / theta_ddot). */
/* From the stick onset x, the stick phase (eqs. (23)-(26)) up to its
 * release into slip+, applied: *pwp is then in that slip, released at
 * *t_release.  The caller frees *pwp (also on failure). */
static int release_into_slip(const problem *pr, const ss_params *p,
                             const double x[3], ss_piecewise **pwp,
                             double *t_release)
{
    ss_piecewise *pw = *pwp = ss_piecewise_alloc(p, pr->rule, pr->err);
    if (!pw)
        return pr->err ? pr->err->status : SS_ENOMEM;
    double W0 = p->Omega_0, y[4] = {x[0], x[1] - W0, x[2], -W0};
    ss_event ev;
    ss__start_trajectory(pw, SS_STICK, 0.0, y);
    int st = ss_piecewise_find_event(pw, pr->max_period, &ev, pr->err);
    if (st > 0)
        return ss_error_set(pr->err, SS_EDOMAIN, "the stick never ends");
    if (st < 0)
        return st;
    if (ev.to != SS_SLIP_POS)
        return ss_error_set(pr->err, SS_EDOMAIN, "the stick does not "
                            "release into slip+");
    *t_release = ev.t;
    return ss_piecewise_apply(pw, &ev, pr->err);
}

static int grazing_eval(const problem *pr, const ss_params *p,
                        const double *Z, double *H, double *period)
{
    if (!(Z[3] > 0))
        return ss_error_set(pr->err, SS_EDOMAIN, "slip duration %g", Z[3]);
    ss_piecewise *pw;
    double tr, W0 = p->Omega_0, y[4], f[4];
    int st = release_into_slip(pr, p, Z, &pw, &tr);
    if (st == SS_OK)
        st = ss__phase_deviation(pw, Z[3], y);
    if (st == SS_OK) {
        ss__field(pw, SS_SLIP_POS, y, f);
        H[0] = y[0] - Z[0];
        H[1] = y[1] + W0 - Z[1];
        H[2] = y[2] - Z[2];
        H[3] = W0 + y[3];
        H[4] = f[3];
        if (period)
            *period = tr + Z[3];
    }
    ss_piecewise_free(pw);
    return st;
}

/* Relative time of the first stick onset of the slip that follows the
 * stick at x: the guess of s for grazing_eval. */
static int grazing_guess(const problem *pr, const ss_params *p,
                         const double x[3], double *s)
{
    ss_piecewise *pw;
    ss_event ev;
    double tr;
    int st = release_into_slip(pr, p, x, &pw, &tr);
    if (st == SS_OK)
        st = ss_piecewise_find_event(pw, tr + pr->max_period, &ev, pr->err);
    if (st == SS_OK)
        *s = ev.t - tr;
    ss_piecewise_free(pw);
    return st == SS_OK ? SS_OK
                       : ss_error_set(pr->err, SS_EDOMAIN, "no cycle leg "
                                      "from the grazing start");
}

static double det3_minus_identity(const double D[9])
{
    double a = D[0] - 1, b = D[1], c = D[2], d = D[3], e = D[4] - 1, f = D[5],
           g = D[6], h = D[7], i = D[8] - 1;
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
}

/* H(Z) (n + 1 values) and, for cycles, DP at Z.  A point where the system
 * is not defined (the sequence changed, no cycle leg, a parameter out of
 * its domain) returns a negative status and nothing else. */
static int eval(const problem *pr, const double *Z, double *H, double *DP,
                double *period)
{
    int n = pr->n;
    ss_params p = pr->base;
    double mu1 = pr->s1 * Z[n], mu2 = pr->s2 * Z[n + 1];
    int st = ss_params_set(&p, ss_param_name(pr->i1), mu1, pr->err);
    if (st == SS_OK)
        st = ss_params_set(&p, ss_param_name(pr->i2), mu2, pr->err);
    if (st == SS_OK)
        st = ss_params_check(&p, pr->err);
    if (st != SS_OK)
        return st;
    if (pr->kind == SS_CURVE_GRAZING)
        return grazing_eval(pr, &p, Z, H, period);
    if (pr->kind == SS_CURVE_HOPF) {
        double re, im;
        st = ss_smooth_leading_eigenvalue(&p, pr->i1, mu1, &re, &im, pr->err);
        if (st != SS_OK)
            return st;
        if (!(im > 0))
            return ss_error_set(pr->err, SS_EDOMAIN, "the leading "
                                "eigenvalue is real");
        H[0] = re;
        if (period)
            *period = 6.283185307179586 / im; /* 2 pi / omega */
        return SS_OK;
    }
    ss_cycle_ctx cx;
    ss_cycle_model_opts mo;
    ss_cycle_model_opts_default(&mo);
    mo.rule = pr->rule;
    st = pr->model->map_init(&cx, &p, ss_param_name(pr->i1), &mo, pr->err);
    if (st != SS_OK)
        return st;
    pr->model->set_bound(&cx, pr->max_period);
    double Px[3], D[9];
    ss_cont_point info;
    st = cx.map.eval(cx.map.ctx, mu1, Z, Px, D, &info, pr->err);
    ss_cycle_ctx_release(&cx);
    if (st != SS_OK)
        return st;
    for (int i = 0; i < 3; i++)
        H[i] = Px[i] - Z[i];
    H[3] = det3_minus_identity(D);
    if (DP)
        memcpy(DP, D, sizeof D);
    if (period)
        *period = info.period;
    return SS_OK;
}

/* J = dH/dZ, (n + 1) x (n + 2) row-major: DP - I in the state block of the
 * cycle equations, central differences elsewhere, one-sided where one side
 * is not defined (the grazing side of the boundary). */
static int jacobian(const problem *pr, const double *Z, const double *H0,
                    const double *DP, double *J)
{
    int n = pr->n, m = n + 2;
    for (int j = 0; j < m; j++) {
        double Zp[NZ], Zm[NZ], Hp[NZ], Hm[NZ];
        double h = (pr->model->exact ? 1e-6 : 1e-5) * fmax(1.0, fabs(Z[j]));
        memcpy(Zp, Z, sizeof Zp);
        memcpy(Zm, Z, sizeof Zm);
        Zp[j] += h;
        Zm[j] -= h;
        int sp = eval(pr, Zp, Hp, NULL, NULL) == SS_OK;
        int sm = eval(pr, Zm, Hm, NULL, NULL) == SS_OK;
        double den = 2 * h;
        if (!sp && !sm)
            return ss_error_set(pr->err, SS_EDOMAIN, "no difference "
                                "quotient in unknown %d", j);
        if (!sp)
            memcpy(Hp, H0, sizeof Hp), den = h;
        if (!sm)
            memcpy(Hm, H0, sizeof Hm), den = h;
        for (int i = 0; i <= n; i++)
            J[m * i + j] = (Hp[i] - Hm[i]) / den;
    }
    if (DP)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                J[m * i + j] = DP[3 * i + j] - (i == j);
    return SS_OK;
}

/* (BLAS: GSL's CBLAS) */
static double dot(int m, const double *a, const double *b)
{
    return cblas_ddot(m, a, 1, b, 1);
}

static double maxabs(int m, const double *a)
{
    double s = 0;
    for (int i = 0; i < m; i++)
        s = fmax(s, fabs(a[i]));
    return s;
}

typedef struct cpoint {
    double Z[NZ], T[NZ], H[NZ], period;
} cpoint;

/* Newton on [H(Z); Tref.(Z - Zp)] = 0 from Zp, halving a step that leaves
 * the set where H is defined. */
static int correct(const problem *pr, const double *Zp, const double *Tref,
                   cpoint *out, int *iters)
{
    int n = pr->n, m = n + 2;
    double Z[NZ], H[NZ], DP[9], J[NZ * NZ], per = NAN;
    /* the smooth map is integrated to rtol 1e-11 and differenced with
     * steps 1e-5: its Newton steps stop shrinking near 1e-8 */
    double htol = pr->model->exact ? 1e-10 : 1e-8;
    double ztol = pr->model->exact ? 1e-10 : 1e-8;
    memcpy(Z, Zp, sizeof Z);
    int st = eval(pr, Z, H, DP, &per);
    if (st != SS_OK)
        return st;
    for (int it = 0; it < CORRECTOR_MAX; it++) {
        if ((st = jacobian(pr, Z, H, pr->kind == SS_CURVE_FOLD ? DP : NULL, J)) != SS_OK)
            return st;
        double r[NZ];
        for (int i = 0; i <= n; i++)
            r[i] = -H[i];
        r[n + 1] = -dot(m, Tref, Z) + dot(m, Tref, Zp);
        if (ss__bordered_solve(n + 2, J, Tref, r) != SS_OK)
            return ss_error_set(pr->err, SS_EDOMAIN, "singular extended "
                                "system");
        double lam = 1, Zn[NZ], Hn[NZ], DPn[9], pn = NAN;
        int k;
        for (k = 0; k < BACKTRACK_MAX; k++, lam /= 2) {
            for (int i = 0; i < m; i++)
                Zn[i] = Z[i] + lam * r[i];
            if (eval(pr, Zn, Hn, DPn, &pn) == SS_OK)
                break;
        }
        if (k == BACKTRACK_MAX)
            return ss_error_set(pr->err, SS_EDOMAIN, "the corrector cannot "
                                "stay where the curve is defined");
        double step = lam * sqrt(dot(m, r, r));
        memcpy(Z, Zn, sizeof Z);
        memcpy(H, Hn, sizeof H);
        memcpy(DP, DPn, sizeof DP);
        per = pn;
        if ((step <= ztol * (1 + sqrt(dot(m, Z, Z)))
             && maxabs(n + 1, H) <= 1e2 * htol)
            || maxabs(n + 1, H) <= htol * 1e-2) {
            if ((st = jacobian(pr, Z, H, pr->kind == SS_CURVE_FOLD ? DP : NULL, J)) != SS_OK
                || (st = ss__null_tangent(n + 2, J, Tref, out->T)) != SS_OK)
                return st;
            memcpy(out->Z, Z, sizeof Z);
            memcpy(out->H, H, sizeof H);
            out->period = per;
            *iters = it + 1;
            return SS_OK;
        }
    }
    return ss_error_set(pr->err, SS_EMAXITER, "the corrector did not "
                        "converge");
}

static int push(ss_curve_result *res, const problem *pr, const cpoint *c,
                int branch)
{
    if (res->npoints == res->cap) {
        size_t cap = res->cap ? 2 * res->cap : 64;
        ss_curve_point *np = realloc(res->points, cap * sizeof *np);
        if (!np)
            return ss_error_set(pr->err, SS_ENOMEM, "out of memory");
        res->points = np;
        res->cap = cap;
    }
    ss_curve_point *q = &res->points[res->npoints++];
    memset(q, 0, sizeof *q);
    int n = pr->n;
    q->mu1 = pr->s1 * c->Z[n];
    q->mu2 = pr->s2 * c->Z[n + 1];
    for (int i = 0; i < n && i < 3; i++)
        q->x[i] = c->Z[i];
    q->period = c->period;
    q->residual = maxabs(n + 1, c->H);
    q->branch = branch;
    return SS_OK;
}

static int inside(const ss_curve_opts *o, const problem *pr, const double *Z)
{
    double a = pr->s1 * Z[pr->n], b = pr->s2 * Z[pr->n + 1];
    return a >= o->box[0] && a <= o->box[1] && b >= o->box[2]
           && b <= o->box[3];
}

/* One direction from the start a; points go to res with `branch`. */
static int follow(const problem *pr, const cpoint *a0, int dir,
                  const ss_curve_opts *o, ss_curve_result *res)
{
    int m = pr->n + 2, maxpts = o->max_points > 0 ? o->max_points : 200;
    double h = o->h0 > 0 ? o->h0 : 0.01, hmax = o->hmax > 0 ? o->hmax : 0.5;
    cpoint a = *a0;
    for (int i = 0; i < m; i++)
        a.T[i] *= dir;
    for (int k = 0; k < maxpts; k++) {
        if (o->stop && *o->stop)
            return ss_error_set(pr->err, SS_EINTERRUPT, "interrupted");
        cpoint b;
        double Zp[NZ];
        int iters = 0, st;
        for (;;) {
            for (int i = 0; i < m; i++)
                Zp[i] = a.Z[i] + h * a.T[i];
            st = correct(pr, Zp, a.T, &b, &iters);
            /* accept only a point near the prediction, with a tangent that
             * did not turn back (else the corrector jumped to another part
             * of the curve) */
            double d2 = 0;
            for (int i = 0; i < m; i++)
                d2 += (b.Z[i] - Zp[i]) * (b.Z[i] - Zp[i]);
            if (st == SS_OK && dot(m, b.T, a.T) > 0.5 && sqrt(d2) <= h)
                break;
            if (st == SS_OK)
                st = ss_error_set(pr->err, SS_EDOMAIN, "the tangent turned");
            h /= 2;
            if (h < HMIN)
                return st;
        }
        if ((st = push(res, pr, &b, dir)) != SS_OK)
            return st;
        if (o->on_point && o->on_point(&res->points[res->npoints - 1],
                                       o->cb_ctx))
            return ss_error_set(pr->err, SS_EINTERRUPT, "stopped by the "
                                "caller after %zu points", res->npoints);
        if (!inside(o, pr, b.Z))
            return SS_OK;
        a = b;
        if (iters <= 3)
            h = fmin(1.5 * h, hmax);
    }
    return SS_HORIZON;
}

int ss_curve_continue(const ss_params *p, ss_model model, ss_rule rule,
                      ss_curve_kind kind, const char *name1,
                      const char *name2, double mu1, const double x[3],
                      const ss_curve_opts *opts, ss_curve_result *res,
                      ss_error *err)
{
    memset(res, 0, sizeof *res);
    problem pr = {0};
    pr.kind = kind;
    pr.model = ss_cycle_model_of(model);
    if (!pr.model)
        return ss_error_set(err, SS_EINVAL, "unknown model %d", (int)model);
    pr.rule = rule;
    pr.base = *p;
    pr.err = err;
    pr.max_period = pr.model->max_period;
    pr.i1 = ss_param_index(name1);
    pr.i2 = ss_param_index(name2);
    if (pr.i1 < 0 || pr.i2 < 0 || pr.i1 == pr.i2)
        return ss_error_set(err, SS_EINVAL, "two different parameters are "
                            "needed ('%s', '%s')", name1 ? name1 : "(null)",
                            name2 ? name2 : "(null)");
    if (kind == SS_CURVE_HOPF && !pr.model->equilibrium_sweep)
        return ss_error_set(err, SS_EINVAL, "Hopf points are the smooth "
                            "model's (the piecewise steady rotation is "
                            "always stable)");
    if (kind == SS_CURVE_GRAZING && !pr.model->exact)
        return ss_error_set(err, SS_EINVAL, "the grazing curve is the "
                            "piecewise model's");
    if (kind < SS_CURVE_FOLD || kind > SS_CURVE_HOPF)
        return ss_error_set(err, SS_EINVAL, "unknown curve kind %d",
                            (int)kind);
    double mu2;
    ss_params_get(p, name2, &mu2, NULL);
    pr.n = kind == SS_CURVE_HOPF ? 0 : kind == SS_CURVE_GRAZING ? 4 : 3;
    pr.s1 = fabs(mu1) > 0 ? fabs(mu1) : 1;
    pr.s2 = fabs(mu2) > 0 ? fabs(mu2) : 1;
    int n = pr.n, st;
    double Z0[NZ] = {0}, T0[NZ] = {0};
    for (int i = 0; i < n && i < 3; i++)
        Z0[i] = x[i];
    Z0[n] = mu1 / pr.s1;
    Z0[n + 1] = mu2 / pr.s2;
    if (kind == SS_CURVE_GRAZING) {
        ss_params q = *p;
        if ((st = ss_params_set(&q, name1, mu1, err)) != SS_OK
            || (st = grazing_guess(&pr, &q, x, &Z0[3])) != SS_OK)
            return st;
    }
    /* the start: corrected at fixed mu2 (the tangent seed is the mu2 axis,
     * so the arclength condition holds mu2) */
    T0[n + 1] = 1;
    cpoint a;
    int iters;
    if ((st = correct(&pr, Z0, T0, &a, &iters)) != SS_OK)
        return st;
    /* the -1 branch first, then turned round to end at the start */
    res->stop_reason[0] = follow(&pr, &a, -1, opts, res);
    res->stop_reason[1] = SS_OK;
    for (size_t i = 0, j = res->npoints; i + 1 < j; i++, j--) {
        ss_curve_point t = res->points[i];
        res->points[i] = res->points[j - 1];
        res->points[j - 1] = t;
    }
    if ((st = push(res, &pr, &a, 0)) != SS_OK)
        return st;
    res->stop_reason[1] = follow(&pr, &a, +1, opts, res);
    if (res->stop_reason[1] == SS_ENOMEM || res->stop_reason[0] == SS_ENOMEM)
        return SS_ENOMEM;
    if (res->stop_reason[0] == SS_EINTERRUPT
        || res->stop_reason[1] == SS_EINTERRUPT)
        return SS_EINTERRUPT;
    return SS_OK;
}

/* ---- a start from a one-parameter search ------------------------------- */

typedef struct catch_ctx {
    const char *label;
    double mu, x[3];
    int found, skip;
} catch_ctx;

static int catch_special(const ss_cont_point *pt, void *v)
{
    catch_ctx *c = v;
    if (pt->label && strcmp(pt->label, c->label) == 0 && c->skip-- == 0) {
        c->mu = pt->param;
        memcpy(c->x, pt->x, sizeof c->x);
        c->found = 1;
        return 1;
    }
    return 0;
}

int ss_curve_start(const ss_params *p, ss_model model, ss_rule rule,
                   ss_curve_kind kind, const char *name1, double from,
                   double to, const double x0[4], int nth, double *mu1,
                   double x[3], ss_error *err)
{
    ss_params q = *p;
    int st = ss_params_set(&q, name1, from, err);
    if (st != SS_OK)
        return st;
    catch_ctx c = {ss_curve_kind_name(kind), NAN, {0, 0, 0}, 0, nth};
    const ss_cycle_model *m = ss_cycle_model_of(model);
    if (!m)
        return ss_error_set(err, SS_EINVAL, "unknown model %d", (int)model);
    if (kind == SS_CURVE_HOPF) {
        if (!m->equilibrium_sweep)
            return ss_error_set(err, SS_EINVAL, "Hopf points are the "
                                "smooth model's");
        /* the equilibrium branch's own sweep, 40 sub-intervals */
        st = m->equilibrium_sweep(&q, name1, from, to, 41, catch_special, &c,
                                  NULL, 0, NULL, err);
        if (c.found) {
            *mu1 = c.mu;
            x[0] = x[1] = x[2] = 0;
            return SS_OK;
        }
        return st < 0 ? st : ss_error_set(err, SS_NEVER, "no Hopf point "
                                          "for %s in [%g, %g]", name1, from,
                                          to);
    }
    ss__cycle_start cs;
    if ((st = ss__cycle_start_init(&cs, &q, m, rule, name1, x0, err))
        != SS_OK)
        return st;
    ss_cont_opts o = {.from = from, .to = to, .max_points = 600,
                      .on_point = catch_special, .cb_ctx = &c};
    ss_cont_result r;
    st = ss_continue_cycles(&cs.ctx.map, cs.x, from, &o, &r, err);
    ss_cont_result_free(&r);
    ss_cycle_ctx_release(&cs.ctx);
    if (c.found) {
        *mu1 = c.mu;
        memcpy(x, c.x, sizeof c.x);
        /* a branch in kappa_i holds its points in the finite frame
         * (continuation.h): the curve wants the section state */
        if (ss_pw_cycle_map_is_frame(&cs.ctx.map)) {
            ss_params qq;
            return ss_pw_cycle_section_state(&q, cs.ctx.u.pw.ki_ref, c.mu,
                                             c.x, &qq, x, err);
        }
        return SS_OK;
    }
    return st < 0 ? st : ss_error_set(err, SS_NEVER, "no %s point for %s "
                                      "in [%g, %g]", c.label, name1, from,
                                      to);
}
