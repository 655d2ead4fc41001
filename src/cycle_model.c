/* cycle_model.c: the table of cycle models and what they share: the
 * multipliers of a section Jacobian, a phase sequence as text, a cycle as
 * a continuation point, and the branch through a model's own driver or
 * the generic continuation (stickslip/cycle_model.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <lapacke.h>
#include "stickslip/stickslip.h"

const ss_cycle_model *const ss_cycle_models[] = {
    &ss_cycle_piecewise_type, &ss_cycle_smooth_type,
    &ss_cycle_collocation_type, NULL};

const ss_cycle_model *ss_cycle_model_find(const char *name)
{
    for (int i = 0; name && ss_cycle_models[i]; i++)
        if (strcmp(ss_cycle_models[i]->name, name) == 0)
            return ss_cycle_models[i];
    return NULL;
}

const ss_cycle_model *ss_cycle_model_of(ss_model model)
{
    return model == SS_MODEL_PIECEWISE ? ss_cycle_piecewise
           : model == SS_MODEL_SMOOTH  ? ss_cycle_smooth
                                       : NULL;
}

void ss_cycle_model_opts_default(ss_cycle_model_opts *o)
{
    memset(o, 0, sizeof *o);
    o->rule = SS_RULE_PAPER;
    o->skip = 20;
    o->m = 1;
    o->t_skip = 300;
}

int ss_cycle_multipliers(const double *DP, int n, int trivial, ss_cycle *c,
                         ss_error *err)
{
    double a[SS_CONT_NMAX * SS_CONT_NMAX], wr[SS_CONT_NMAX],
        wi[SS_CONT_NMAX], vl[1], vr[1];
    if (n < 1 || n > SS_CONT_NMAX)
        return ss_error_set(err, SS_EINVAL, "section dimension %d", n);
    memcpy(a, DP, (size_t)(n * n) * sizeof *a);
    lapack_int info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', n, a, n, wr,
                                    wi, vl, 1, vr, 1);
    if (info != 0)
        return ss_error_set(err, SS_ELAPACK, "dgeev on the monodromy failed "
                            "(info = %d)", (int)info);
    int ord[SS_CONT_NMAX], tr = -1;
    for (int i = 0; i < n; i++)
        ord[i] = i;
    if (trivial) { /* the smallest: exactly 0 by the model */
        tr = 0;
        for (int i = 1; i < n; i++)
            if (hypot(wr[i], wi[i]) < hypot(wr[tr], wi[tr]))
                tr = i;
    } else /* by modulus, descending */
        for (int i = 1; i < n; i++)
            for (int j = i; j > 0 && hypot(wr[ord[j]], wi[ord[j]])
                                         > hypot(wr[ord[j - 1]],
                                                 wi[ord[j - 1]]);
                 j--) {
                int t = ord[j];
                ord[j] = ord[j - 1], ord[j - 1] = t;
            }
    c->nmult = n;
    c->max_abs_multiplier = 0;
    c->stable = 1;
    for (int i = 0; i < n; i++) {
        double mod = hypot(wr[ord[i]], wi[ord[i]]);
        c->mult_re[i] = wr[ord[i]];
        c->mult_im[i] = wi[ord[i]];
        c->trivial[i] = ord[i] == tr;
        if (c->trivial[i])
            continue;
        c->max_abs_multiplier = fmax(c->max_abs_multiplier, mod);
        if (!(mod < 1))
            c->stable = 0;
    }
    return SS_OK;
}

const char *ss_phases_text(const ss_phase_kind *seq, int nphases, char *buf,
                           size_t size)
{
    size_t len = 0;
    if (size)
        buf[0] = '\0';
    for (int i = 0; i < nphases && len + 7 <= size; i++) /* " slip+" */
        len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? " " : "",
                                ss_phase_name(seq[i]));
    return buf;
}

void ss_cycle_to_point(const ss_cycle *c, double mu, ss_cont_point *pt)
{
    memset(pt, 0, sizeof *pt);
    memcpy(pt->x, c->x, (size_t)c->n * sizeof *c->x);
    pt->param = mu;
    pt->period = c->period;
    pt->stick_duration = c->stick_duration;
    pt->max_theta_dot = c->max_theta_dot;
    pt->nmult = c->nmult;
    for (int i = 0; i < c->nmult; i++) {
        pt->mult_re[i] = c->mult_re[i];
        pt->mult_im[i] = c->mult_im[i];
        pt->trivial[i] = c->trivial[i];
    }
    pt->max_abs_multiplier = c->max_abs_multiplier;
    pt->stable = c->stable;
    ss_phases_text(c->seq, c->nphases, pt->sequence, sizeof pt->sequence);
}

void ss_cycle_from_point(const ss_cont_point *pt, int n, int m, ss_cycle *c)
{
    memset(c, 0, sizeof *c);
    c->n = n;
    memcpy(c->x, pt->x, (size_t)n * sizeof *c->x);
    c->m = m;
    c->period = pt->period;
    c->stick_duration = pt->stick_duration;
    c->max_theta_dot = pt->max_theta_dot;
    c->nmult = pt->nmult;
    for (int i = 0; i < pt->nmult; i++) {
        c->mult_re[i] = pt->mult_re[i];
        c->mult_im[i] = pt->mult_im[i];
        c->trivial[i] = pt->trivial[i];
    }
    c->max_abs_multiplier = pt->max_abs_multiplier;
    c->stable = pt->stable;
    /* the phases back from ss_phases_text's words */
    const char *s = pt->sequence;
    while (*s && c->nphases < SS_SEQ_MAX) {
        size_t len = strcspn(s, " ");
        c->seq[c->nphases++] = len == 5 && strncmp(s, "stick", 5) == 0
                                   ? SS_STICK
                               : len == 5 && strncmp(s, "slip-", 5) == 0
                                   ? SS_SLIP_NEG
                                   : SS_SLIP_POS;
        s += len;
        s += strspn(s, " ");
    }
}

int ss_cycle_continue(const ss_cycle_model *m, const ss_params *p,
                      const ss_cycle_model_opts *o, const char *name,
                      const ss_cycle *start, double mu0,
                      const ss_cont_opts *co, ss_cont_result *res,
                      ss_error *err)
{
    ss_cycle_ctx ctx;
    memset(res, 0, sizeof *res);
    int st = m->map_init(&ctx, p, name, o, err);
    if (st != SS_OK)
        return st;
    m->set_bound(&ctx, 10 * start->period);
    st = ss_continue_cycles(&ctx.map, start->x, mu0, co, res, err);
    ss_cycle_ctx_release(&ctx);
    return st;
}

void ss_cycle_ctx_release(ss_cycle_ctx *ctx)
{
    if (ctx && ctx->model && ctx->model->release)
        ctx->model->release(ctx);
}

int ss_cycle_params_at(const ss_params *base, int index, double mu,
                       ss_params *p, ss_error *err)
{
    *p = *base;
    int st = ss_params_set(p, ss_param_name(index), mu, err);
    return st == SS_OK ? ss_params_check(p, err) : st;
}
