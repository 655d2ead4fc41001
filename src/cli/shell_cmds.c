/* shell_cmds.c: the commands of `stickslip shell` (see shell.h).
 *
 * Every command takes the session and its words, prints its table on
 * stdout and its messages on stderr, and returns 0 or 1 (failed).  A
 * failing command leaves the session as it was.  The numerics are the
 * library's, called exactly as the one-shot commands call them, so that a
 * shell session and `stickslip continue ...` give the same numbers to the
 * last digit. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "shell.h"

const char *const sh_setting_names[] = {"max_points", "skip", "returns",
                                        "t_end", "dt_out", "ds", "dsmin",
                                        "dsmax", NULL};
const char *const sh_model_words[] = {"piecewise", "smooth", NULL};
const char *const sh_rule_words[] = {"paper", "static", NULL};
const char *const sh_plot_words[] = {"branch", "orbit", "trajectory",
                                     "returnmap", NULL};

/* The section map's search horizon, as in cmd_orbit.c and cmd_continue.c. */
#define MAX_PERIOD SS_MAX_PERIOD

void sh_session_init(sh_session *s)
{
    memset(s, 0, sizeof *s);
    ss_params_default(&s->p);
    s->rule = SS_RULE_PAPER;
    s->model = MODEL_PIECEWISE;
    s->max_points = SS_CONT_MAX_POINTS;  /* as stickslip continue */
    s->skip = 20;         /* as stickslip orbit and continue */
    s->returns = 50;      /* as stickslip poincare */
    s->t_end = 30;        /* as stickslip simulate */
    s->dt_out = 0.01;
    s->h0 = 0.05;         /* the continuation's steps, as the library's */
    s->hmin = 1e-7;       /* defaults (continuation.c) */
    s->hmax = 0.5;
}

void sh_session_free(sh_session *s)
{
    for (size_t i = 0; i < s->nbranches; i++)
        ss_cont_result_free(&s->branches[i].res);
    free(s->branches);
    free(s->labels);
    for (size_t i = 0; i < s->nlog; i++)
        free(s->log[i]);
    free(s->log);
    memset(s, 0, sizeof *s);
}

void sh_common(const sh_session *s, cli_common *c, const char *cmd)
{
    cli_common_init(c, cmd);
    c->p = s->p;
    memcpy(c->ic, s->ic, sizeof c->ic);
    c->rule = s->rule;
    c->model = s->model;
}

int sh_parse_int(const char *text, long lo, long hi, long *v)
{
    double d;
    if (cli_parse_double(text, &d) || d < (double)lo || d > (double)hi
        || d != floor(d))
        return -1;
    *v = (long)d;
    return 0;
}

const sh_label *sh_find_label(const sh_session *s, long lab)
{
    for (size_t i = 0; i < s->nlabels; i++)
        if (s->labels[i].lab == lab)
            return &s->labels[i];
    return NULL;
}

static int check_params(sh_session *s, const ss_params *p)
{
    ss_error err;
    if (ss_params_check(p, &err) != SS_OK)
        return sh_fail(s, &err);
    return 0;
}

/* The CLI's smooth entry points install their own SIGINT handling and
 * restore the default when done: take SIGINT back, and pass on a SIGINT
 * they caught (cli_interrupted), so that a script stops as after any. */
static int after_cli(int rc)
{
    sh_sigint_install();
    if (cli_interrupted)
        sh_interrupted = 1;
    return rc;
}

/* ---- set, show, model, rule, ic, params -------------------------------- */

static int is_setting(const char *name)
{
    for (int i = 0; sh_setting_names[i]; i++)
        if (strcmp(name, sh_setting_names[i]) == 0)
            return 1;
    return 0;
}

static int set_setting(sh_session *s, const char *name, const char *text)
{
    long n;
    double v;
    if (strcmp(name, "max_points") == 0) {
        if (sh_parse_int(text, 1, 1000000, &n))
            return sh_error(s, "max_points '%s': expected a whole number "
                               "from 1 to 1e6", text);
        s->max_points = (int)n;
    } else if (strcmp(name, "skip") == 0) {
        if (sh_parse_int(text, 0, 1000000, &n))
            return sh_error(s, "skip '%s': expected a whole number from 0 "
                               "to 1e6", text);
        s->skip = (int)n;
    } else if (strcmp(name, "returns") == 0) {
        if (sh_parse_int(text, 1, 10000000, &n))
            return sh_error(s, "returns '%s': expected a whole number from "
                               "1 to 1e7", text);
        s->returns = (int)n;
    } else if (strcmp(name, "t_end") == 0) {
        if (cli_parse_double(text, &v) || !(v >= 0))
            return sh_error(s, "t_end '%s': expected a non-negative number "
                               "of seconds", text);
        s->t_end = v;
    } else if (strcmp(name, "dt_out") == 0) {
        if (cli_parse_double(text, &v) || !(v > 0))
            return sh_error(s, "dt_out '%s': expected a positive number of "
                               "seconds", text);
        s->dt_out = v;
    } else {
        if (cli_parse_double(text, &v) || !(v > 0) || !(v <= 1e6))
            return sh_error(s, "%s '%s': expected a positive number up to "
                               "1e6 (an arclength step in the scaled "
                               "unknowns)", name, text);
        *(strcmp(name, "ds") == 0      ? &s->h0
          : strcmp(name, "dsmin") == 0 ? &s->hmin
                                       : &s->hmax) = v;
    }
    return 0;
}

static int do_set(sh_session *s, int argc, char **argv)
{
    char buf[256];
    const char *name, *value;
    if (argc == 2 && strchr(argv[1], '=') && strlen(argv[1]) < sizeof buf) {
        strcpy(buf, argv[1]);
        char *eq = strchr(buf, '=');
        *eq = '\0';
        name = buf;
        value = eq + 1;
    } else if (argc == 3) {
        name = argv[1];
        value = argv[2];
    } else
        return sh_error(s, "usage: set NAME VALUE");
    if (is_setting(name))
        return set_setting(s, name, value);
    if (ss_param_index(name) < 0)
        return sh_error(s, "unknown name '%s' (parameters: J_T J_B k W "
                           "Omega_0 kappa_p kappa_i beta_v C_f S_f beta A B; "
                           "settings: max_points skip returns t_end dt_out "
                           "ds dsmin dsmax)",
                        name);
    ss_error err;
    if (ss_params_set_text(&s->p, name, value, &err) != SS_OK)
        return sh_fail(s, &err);
    return 0;
}

static int show_one(const sh_session *s, const char *name)
{
    if (ss_param_index(name) >= 0) {
        double v;
        ss_params_get(&s->p, name, &v, NULL);
        printf("%s\t", name), cli_tsv_num(stdout, v, 1);
    } else if (strcmp(name, "max_points") == 0)
        printf("%s\t%d\n", name, s->max_points);
    else if (strcmp(name, "skip") == 0)
        printf("%s\t%d\n", name, s->skip);
    else if (strcmp(name, "returns") == 0)
        printf("%s\t%d\n", name, s->returns);
    else if (strcmp(name, "t_end") == 0)
        printf("%s\t", name), cli_tsv_num(stdout, s->t_end, 1);
    else if (strcmp(name, "dt_out") == 0)
        printf("%s\t", name), cli_tsv_num(stdout, s->dt_out, 1);
    else if (strcmp(name, "ds") == 0)
        printf("%s\t", name), cli_tsv_num(stdout, s->h0, 1);
    else if (strcmp(name, "dsmin") == 0)
        printf("%s\t", name), cli_tsv_num(stdout, s->hmin, 1);
    else if (strcmp(name, "dsmax") == 0)
        printf("%s\t", name), cli_tsv_num(stdout, s->hmax, 1);
    else if (strcmp(name, "model") == 0)
        printf("model\t%s\n", s->model == MODEL_SMOOTH ? "smooth"
                                                       : "piecewise");
    else if (strcmp(name, "rule") == 0)
        printf("rule\t%s\n", ss_rule_name(s->rule));
    else if (strcmp(name, "ic") == 0)
    {
        printf("ic\t");
        for (int i = 0; i < 4; i++) {
            cli_num(stdout, s->ic[i]);
            putchar(i < 3 ? ',' : '\n');
        }
    }
    else
        return -1;
    return 0;
}

static int do_show(sh_session *s, int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (ss_param_index(argv[i]) < 0 && !is_setting(argv[i])
            && strcmp(argv[i], "model") && strcmp(argv[i], "rule")
            && strcmp(argv[i], "ic"))
            return sh_error(s, "unknown name '%s' (show lists them all)",
                            argv[i]);
    printf("#name\tvalue\n");
    if (argc > 1) {
        for (int i = 1; i < argc; i++)
            show_one(s, argv[i]);
        return 0;
    }
    for (int i = 0; i < SS_NPARAMS; i++)
        show_one(s, ss_param_name(i));
    show_one(s, "model");
    show_one(s, "rule");
    show_one(s, "ic");
    for (int i = 0; sh_setting_names[i]; i++)
        show_one(s, sh_setting_names[i]);
    return 0;
}

static int do_model(sh_session *s, int argc, char **argv)
{
    if (argc != 2)
        return sh_error(s, "usage: model piecewise|smooth");
    if (strcmp(argv[1], "piecewise") == 0)
        s->model = MODEL_PIECEWISE;
    else if (strcmp(argv[1], "smooth") == 0)
        s->model = MODEL_SMOOTH;
    else
        return sh_error(s, "'%s': expected piecewise or smooth", argv[1]);
    return 0;
}

static int do_rule(sh_session *s, int argc, char **argv)
{
    ss_rule r;
    if (argc != 2)
        return sh_error(s, "usage: rule paper|static");
    if (ss_rule_parse(argv[1], &r) != SS_OK)
        return sh_error(s, "'%s': expected paper or static", argv[1]);
    s->rule = r;
    return 0;
}

static int do_ic(sh_session *s, int argc, char **argv)
{
    double v[4];
    int ok = 0;
    if (argc == 2)
        ok = cli_parse_list(argv[1], v, 4) == 0;
    else if (argc == 5) {
        ok = 1;
        for (int i = 0; i < 4; i++) {
            char buf[128];
            size_t n = strlen(argv[i + 1]);
            if (n >= sizeof buf) {
                ok = 0;
                break;
            }
            strcpy(buf, argv[i + 1]);
            if (n && buf[n - 1] == ',') /* "ic 1, 2, 3, 4" */
                buf[n - 1] = '\0';
            ok &= cli_parse_double(buf, &v[i]) == 0;
        }
    }
    if (!ok)
        return sh_error(s, "expected four finite numbers alpha alpha_dot "
                           "theta theta_dot (or a comma list)");
    memcpy(s->ic, v, sizeof v);
    return 0;
}

static int do_params(sh_session *s, int argc, char **argv)
{
    ss_error err;
    if (argc != 2)
        return sh_error(s, "usage: params FILE");
    ss_params before = s->p;
    if (ss_params_read_file(&s->p, argv[1], &err) != SS_OK)
        return sh_fail(s, &err);
    /* The file may change before a replay: log the values it set. */
    size_t len = (size_t)snprintf(s->record, sizeof s->record,
                                  "# params %s", argv[1]);
    for (int i = 0; i < SS_NPARAMS && len < sizeof s->record; i++) {
        double a, b;
        ss_params_get(&before, ss_param_name(i), &a, NULL);
        ss_params_get(&s->p, ss_param_name(i), &b, NULL);
        if (memcmp(&a, &b, sizeof a) != 0)
            len += (size_t)snprintf(s->record + len, sizeof s->record - len,
                                    "\nset %s %.17g", ss_param_name(i), b);
    }
    return 0;
}

/* ---- simulate, eig, orbit ---------------------------------------------- */

typedef struct sim_ctx {
    const sh_session *s;
    unsigned long events;
    cli_progress pr;
} sim_ctx;

static int sim_phase(const ss_piecewise *pw, const ss_event *ev,
                     double t_stop, void *vctx)
{
    sim_ctx *c = vctx;
    (void)pw, (void)t_stop;
    if (sh_interrupted)
        return SS_EINTERRUPT;
    if (ev) {
        cli_tsv_num(stdout, ev->t, 0);
        printf("%s\t%s\t", ss_phase_name(ev->from), ss_phase_name(ev->to));
        cli_tsv_num(stdout, ev->u, 1);
        c->events++;
    }
    if (c->s->interactive && cli_progress_due(&c->pr))
        sh_note(c->s, "t = %.6g s, %lu events (Ctrl-C stops)",
                ev ? ev->t : t_stop, c->events);
    return 0;
}

static int do_simulate(sh_session *s, int argc, char **argv)
{
    double t_end = s->t_end;
    if (argc > 2)
        return sh_error(s, "usage: simulate [T]");
    if (argc == 2 && (cli_parse_double(argv[1], &t_end) || !(t_end >= 0)))
        return sh_error(s, "T '%s': expected a non-negative number of "
                           "seconds", argv[1]);
    if (check_params(s, &s->p))
        return 1;
    if (s->model == MODEL_SMOOTH) {
        cli_common c;
        sh_common(s, &c, "simulate");
        return after_cli(cli_smooth_simulate(&c, t_end, s->dt_out, 1)) ? 1
                                                                       : 0;
    }
    ss_error err;
    ss_piecewise *pw = ss_piecewise_alloc(&s->p, s->rule, &err);
    if (!pw)
        return sh_fail(s, &err);
    if (ss_piecewise_reset(pw, 0.0, s->ic, &err) != SS_OK) {
        ss_piecewise_free(pw);
        return sh_fail(s, &err);
    }
    printf("#t\tfrom\tto\tu\n");
    sim_ctx c = {s, 0, {0, 0}};
    cli_progress_init(&c.pr);
    int st = ss_piecewise_run(pw, t_end, sim_phase, &c, &err);
    if (st == SS_EINTERRUPT)
        ss_error_set(&err, st, "interrupted at t = %.17g after %lu events",
                     ss_piecewise_phase_start(pw), c.events);
    else if (st != SS_OK && err.status != st)
        ss_error_set(&err, st, "%s", ss_status_message(st));
    double x[4];
    if (st == SS_OK && ss_piecewise_state(pw, t_end, x) == SS_OK)
        sh_note(s, "%lu events to t = %.17g; then %s, theta_dot = %.17g, "
                   "u = %.17g", c.events, t_end,
                ss_phase_name(ss_piecewise_phase(pw)), x[3],
                ss_transmitted_torque(&s->p, x));
    ss_piecewise_free(pw);
    return st == SS_OK ? 0 : sh_fail(s, &err);
}

static int do_eig(sh_session *s, int argc, char **argv)
{
    (void)argv;
    if (argc != 1)
        return sh_error(s, "usage: eig");
    if (check_params(s, &s->p))
        return 1;
    ss_slip_modes m;
    ss_error err;
    if (ss_slip_modes_compute(&s->p, &m, &err) != SS_OK)
        return sh_fail(s, &err);
    /* the columns of stickslip eig */
    printf("#lambda_re\tlambda_im\tk0_alpha_re\tk0_alpha_im\tk0_theta_re\t"
           "k0_theta_im\td_alpha\td_theta\te_alpha\te_theta\tcondition\n");
    for (int r = 0; r < 4; r++) {
        double row[11] = {m.lambda_re[r], m.lambda_im[r], m.k0_re[r][0],
                          m.k0_im[r][0], m.k0_re[r][1], m.k0_im[r][1],
                          m.d[0], m.d[1], m.e[0], m.e[1], m.condition};
        for (int j = 0; j < 11; j++)
            cli_tsv_num(stdout, row[j], j == 10);
    }
    return 0;
}

/* The parameters of labelled point lab: its branch's, with the continued
 * parameter at the point's value. */
static const ss_cont_point *label_point(const sh_session *s, const char *text,
                                        const sh_branch **br, ss_params *p)
{
    long lab;
    const sh_label *l = NULL;
    if (sh_parse_int(text, 1, 1000000000, &lab) == 0)
        l = sh_find_label(s, lab);
    if (!l) {
        sh_error(s, "no label '%s' (special lists them)", text);
        return NULL;
    }
    *br = &s->branches[l->branch];
    const ss_cont_point *pt = &(*br)->res.points[l->point];
    *p = (*br)->base;
    ss_params_set(p, (*br)->param, pt->param, NULL);
    return pt;
}

/* The section state of a labelled point pt of branch br, and its
 * parameters p: a piecewise branch in kappa_i keeps its points in the
 * frame that stays finite as kappa_i -> 0 (continuation.h); at kappa_i = 0
 * p has the held torque as Omega_0'. */
static int label_state(const sh_session *s, const sh_branch *br,
                       const ss_cont_point *pt, ss_params *p, double x[3])
{
    if (br->model == ss_cycle_piecewise && strcmp(br->param, "kappa_i") == 0
        && br->base.kappa_i > 0) {
        ss_error err;
        if (ss_pw_cycle_section_state(&br->base, br->base.kappa_i,
                                      pt->param, pt->x, p, x, &err)
            != SS_OK)
            return sh_fail(s, &err);
        return 0;
    }
    memcpy(x, pt->x, 3 * sizeof *x);
    return 0;
}

int sh_orbit(sh_session *s, const char *label, ss_params *p, ss_rule *rule,
             ss_orbit *o)
{
    const ss_cont_point *pt = NULL;
    const sh_branch *br = NULL;
    double max_period = MAX_PERIOD, xl[3];
    *p = s->p;
    *rule = s->rule;
    if (label) {
        if (!(pt = label_point(s, label, &br, p))
            || label_state(s, br, pt, p, xl))
            return 1;
        if (br->model != ss_cycle_piecewise)
            return sh_error(s, "label %s is on a %s branch: this needs the "
                               "piecewise model's return map", label,
                            br->model->name);
        *rule = br->rule;
        max_period = br->max_period;
    }
    if (check_params(s, p))
        return 1;
    ss_error err;
    ss_piecewise *pw = ss_piecewise_alloc(p, *rule, &err);
    if (!pw)
        return sh_fail(s, &err);
    int st;
    if (pt) { /* the cycle as the continuation converged it: no Newton,
               * which need not converge at a grazing point */
        double Px[3], DP[9];
        memset(o, 0, sizeof *o);
        st = ss_return_map_m(pw, xl, br->returns, max_period, o, Px, DP,
                             &err);
        if (st == SS_NEVER || st == SS_HORIZON)
            st = ss_error_set(&err, SS_NEVER, "no stick onset follows the "
                              "labelled point's section state");
        if (st == SS_OK) {
            memcpy(o->x, xl, sizeof o->x);
            o->residual = sqrt((Px[0] - o->x[0]) * (Px[0] - o->x[0])
                               + (Px[1] - o->x[1]) * (Px[1] - o->x[1])
                               + (Px[2] - o->x[2]) * (Px[2] - o->x[2]));
            st = ss_orbit_multipliers(DP, o, &err);
            if (st == SS_OK && p->kappa_i == 0) /* (the drift's 1) */
                ss_orbit_mark_drift(o);
        }
    } else
        st = ss_orbit_from_attractor(pw, s->ic, s->skip, 1, MAX_PERIOD, o,
                                     &err);
    ss_piecewise_free(pw);
    return st == SS_OK ? 0 : sh_fail(s, &err);
}

static int do_orbit(sh_session *s, int argc, char **argv)
{
    if (argc > 2)
        return sh_error(s, "usage: orbit [LABEL]");
    cli_common c;
    if (argc == 1) { /* the attracting cycle, as stickslip orbit finds it */
        if (check_params(s, &s->p))
            return 1;
        sh_common(s, &c, "orbit");
        return after_cli(cli_orbit(&c, s->skip, 1, NULL)) ? 1 : 0;
    }
    const sh_branch *br;
    ss_params p;
    const ss_cont_point *pt = label_point(s, argv[1], &br, &p);
    if (!pt)
        return 1;
    ss_rule rule;
    ss_cycle o;
    if (br->model == ss_cycle_piecewise) {
        ss_orbit po;
        if (sh_orbit(s, argv[1], &p, &rule, &po))
            return 1;
        /* (as the continuation converged it: the return from its point) */
        memset(&o, 0, sizeof o);
        o.n = 3;
        memcpy(o.x, po.x, sizeof po.x);
        o.m = po.m;
        o.period = po.period;
        o.stick_duration = po.stick_duration;
        o.max_theta_dot = po.max_theta_dot;
        o.nphases = po.nphases;
        memcpy(o.seq, po.seq, sizeof po.seq);
        o.nmult = 3;
        memcpy(o.mult_re, po.mult_re, sizeof po.mult_re);
        memcpy(o.mult_im, po.mult_im, sizeof po.mult_im);
        memcpy(o.trivial, po.trivial, sizeof po.trivial);
        o.stable = po.stable;
        o.iterations = po.iterations;
        o.residual = po.residual;
    } else {
        /* the cycle as the continuation converged it (its own driver's
         * record: Newton on the section map is singular at a fold) */
        if (check_params(s, &p))
            return 1;
        ss_cycle_from_point(pt, br->model->n,
                            br->returns > 0 ? br->returns : 1, &o);
    }
    cli_write_cycle(stdout, 0, &p, br->model, &o);
    return 0;
}

/* ---- continue, from, branches, special --------------------------------- */

typedef struct progress {
    const sh_session *s;
    double start, last; /* monotonic seconds (cli_seconds) */
    size_t count;
} progress;

static int on_point(const ss_cont_point *pt, void *ctx)
{
    progress *pr = ctx;
    pr->count++;
    if (!pr->s->interactive)
        return 0;
    /* a note a second at most, once the run has taken one */
    double now = cli_seconds();
    if (now - pr->start >= 1 && now - pr->last >= 1) {
        sh_note(pr->s, "%zu points, at %.9g (Ctrl-C stops, keeping them)",
                pr->count, pt->param);
        pr->last = now;
    }
    return 0;
}

static int add_label(sh_session *s, size_t branch, size_t point,
                     const char *type)
{
    if (s->nlabels == s->capl) {
        size_t cap = s->capl ? 2 * s->capl : 32;
        sh_label *l = realloc(s->labels, cap * sizeof *l);
        if (!l)
            return -1;
        s->labels = l;
        s->capl = cap;
    }
    sh_label *l = &s->labels[s->nlabels];
    l->lab = s->nlabels ? s->labels[s->nlabels - 1].lab + 1 : 1;
    l->branch = branch;
    l->point = point;
    l->type = type;
    s->nlabels++;
    return 0;
}

static void special_header(void)
{
    printf("#label\tbranch\tpoint\ttype\tparameter\tvalue\tperiod\t"
           "stick_duration\tmax_theta_dot\tmax_abs_multiplier\tstable\t"
           "sequence\n");
}

static void special_row(const sh_session *s, const sh_label *l)
{
    const sh_branch *b = &s->branches[l->branch];
    const ss_cont_point *p = &b->res.points[l->point];
    printf("%d\t%d\t%zu\t%s\t%s\t", l->lab, b->id, l->point + 1, l->type,
           b->param);
    double v[5] = {p->param, p->period, p->stick_duration, p->max_theta_dot,
                   p->max_abs_multiplier};
    for (int i = 0; i < 5; i++)
        cli_tsv_num(stdout, v[i], 0);
    printf("%d\t%s\n", p->stable, p->sequence);
}

static const char *stop_text(const sh_branch *b, char *buf, size_t n)
{
    switch (b->stop_status) {
    case SS_OK:
        snprintf(buf, n, "left [%.17g, %.17g]", fmin(b->from, b->to),
                 fmax(b->from, b->to));
        break;
    case SS_HORIZON:
        snprintf(buf, n, "%d regular points computed (max_points)",
                 b->max_points);
        break;
    default:
        snprintf(buf, n, "%s: %s", ss_status_name(b->stop_status),
                 b->stop_message);
    }
    return buf;
}

/* Run a piecewise continuation and keep its branch with labels: the start,
 * every special point, and the last point ("end") unless special.  Fails
 * only when no point was computed.  as_interrupted: the replay of a branch
 * stopped by Ctrl-C after max_points regular points (save logs it so), which
 * ends the same way. */
/* driver: 0, ss_continue_cycles over map (NULL: cx's) from x0; 1 or 2,
 * the model's own driver (collocation) from the session's initial state
 * or (2) from the first Hopf point on [from, to]; 3, that driver restarted
 * at a point of one of its branches as rr says (the model's resume). */
static int run_branch(sh_session *s, const ss_cycle_ctx *cx,
                      const ss_cycle_map *map, int driver,
                      const ss_cycle_model_opts *mopts, int returns,
                      const double *x0, const char *param, const ss_params *base,
                      ss_rule rule, double max_period, double from, double to,
                      int max_points, const char *origin, int as_interrupted,
                      int *regular, const ss_cycle_restart *rr)
{
    if (s->nbranches == s->capb) {
        size_t cap = s->capb ? 2 * s->capb : 8;
        sh_branch *b = realloc(s->branches, cap * sizeof *b);
        if (!b)
            return sh_error(s, "out of memory");
        s->branches = b;
        s->capb = cap;
    }
    if (!(s->hmin <= s->h0 && s->h0 <= s->hmax))
        return sh_error(s, "steps: ds = %g is not within [dsmin, dsmax] = "
                           "[%g, %g] (set ds, dsmin, dsmax)", s->h0, s->hmin,
                        s->hmax);
    double t0 = cli_seconds();
    progress pr = {s, t0, t0, 0};
    ss_cont_opts opts = {.from = from, .to = to, .max_points = max_points,
                         .h0 = s->h0, .hmin = s->hmin, .hmax = s->hmax,
                         .stop = &sh_interrupted, .on_point = on_point,
                         .cb_ctx = &pr};
    ss_cont_result res;
    ss_error err = {0, ""};
    if (!map) /* the model's own section map (P, not a composition) */
        map = &cx->map;
    /* the collocation driver's own steps (it scales its arclength
     * otherwise) unless ds, dsmin or dsmax was set */
    if (driver && s->h0 == 0.05 && s->hmin == 1e-7 && s->hmax == 0.5)
        opts.h0 = opts.hmin = opts.hmax = 0;
    if (driver == 3)
        cx->model->resume(base, mopts, param, rr, &opts, &res, &err);
    else if (driver && cx->model->cont)
        cx->model->cont(base, mopts, param, s->ic, driver == 2, &opts, &res,
                        &err);
    else
        ss_continue_cycles(map, x0, from, &opts, &res, &err);
    if (as_interrupted && res.stop_reason == SS_HORIZON) /* a replay */
        res.stop_reason = ss_error_set(&err, SS_EINTERRUPT, "interrupted "
                                       "after %zu points", res.npoints);
    if (res.npoints == 0) {
        ss_cont_result_free(&res);
        return sh_fail(s, &err);
    }
    size_t bi = s->nbranches, nl = s->nlabels;
    sh_branch *b = &s->branches[bi];
    memset(b, 0, sizeof *b);
    b->id = bi ? s->branches[bi - 1].id + 1 : 1;
    snprintf(b->param, sizeof b->param, "%s", param);
    b->base = *base;
    b->rule = rule;
    b->from = from;
    b->to = to;
    b->model = cx->model;
    b->mopts = *mopts;
    /* (the bound as the branch raised it: its points' returns fit) */
    b->returns = returns;
    b->max_period = fmax(max_period, cx->model->bound(cx));
    b->max_points = max_points;
    snprintf(b->origin, sizeof b->origin, "%s", origin);
    b->res = res;
    b->stop_status = res.stop_reason;
    snprintf(b->stop_message, sizeof b->stop_message, "%s", err.message);
    int bad = add_label(s, bi, 0, "start");
    *regular = 0;
    for (size_t i = 0; i < res.npoints; i++) {
        if (!res.points[i].label)
            ++*regular;
        else if (i > 0 && !bad)
            bad = add_label(s, bi, i, res.points[i].label);
    }
    if (!bad && res.npoints > 1 && !res.points[res.npoints - 1].label)
        bad = add_label(s, bi, res.npoints - 1, "end");
    if (bad) {
        s->nlabels = nl;
        ss_cont_result_free(&b->res);
        return sh_error(s, "out of memory");
    }
    s->nbranches++;
    special_header();
    for (size_t i = nl; i < s->nlabels; i++)
        special_row(s, &s->labels[i]);
    char why[400];
    const ss_cont_point *last = &res.points[res.npoints - 1];
    sh_note(s, "branch %d: %zu points, %s from %.17g to %.17g; %s", b->id,
            res.npoints, param, res.points[0].param, last->param,
            stop_text(b, why, sizeof why));
    return 0;
}

/* A note a second (interactive) while a curve runs. */
typedef struct curve_note {
    const sh_session *s;
    size_t count;
    cli_progress pr;
} curve_note;

static int curve_note_point(const ss_curve_point *q, void *ctx)
{
    curve_note *c = ctx;
    c->count++;
    if (c->s->interactive && cli_progress_due(&c->pr))
        sh_note(c->s, "%zu points, at (%.9g, %.9g) (Ctrl-C stops, keeping "
                      "them)", c->count, q->mu1, q->mu2);
    return 0;
}

/* curve LABEL NAME A B [N]: the fold or grazing of a labelled point of a
 * piecewise branch, followed in two parameters (the branch's and NAME) as
 * stickslip curve follows it; NAME in [A, B], the branch's parameter in
 * its branch's range. */
static int do_curve(sh_session *s, int argc, char **argv)
{
    /* (save logs a curve stopped by Ctrl-C as `curve ... N interrupted K1
     * K2`: the replay keeps K1 points of the -1 direction, K2 of the +1) */
    long keep[2] = {-1, -1};
    if (argc == 9 && strcmp(argv[6], "interrupted") == 0) {
        if (sh_parse_int(argv[7], 0, 1000000, &keep[0])
            || sh_parse_int(argv[8], 0, 1000000, &keep[1]))
            return sh_error(s, "interrupted K1 K2: expected the points kept "
                               "each way");
        argc = 6;
    }
    if (argc < 5 || argc > 6)
        return sh_error(s, "usage: curve LABEL NAME A B [N]");
    long lab, n = s->max_points;
    double a, b;
    if (sh_parse_int(argv[1], 1, 1000000000, &lab))
        return sh_error(s, "'%s': expected a label", argv[1]);
    const sh_label *L = sh_find_label(s, lab);
    if (!L)
        return sh_error(s, "no label %ld (see special)", lab);
    ss_curve_kind kind;
    if (ss_curve_kind_parse(L->type, &kind) != SS_OK
        || kind == SS_CURVE_HOPF)
        return sh_error(s, "label %ld is a %s point: curve follows a fold "
                           "or a grazing", lab, L->type);
    const sh_branch *br = &s->branches[L->branch];
    const ss_cont_point *pt = &br->res.points[L->point];
    const char *name = argv[2];
    if (br->returns != 1)
        return sh_error(s, "label %ld is on a branch of cycles of %d returns "
                           "(%s): curve follows cycles of one", lab,
                        br->returns, br->origin);
    if (ss_param_index(name) < 0)
        return sh_error(s, "'%s': unknown parameter", name);
    if (strcmp(name, br->param) == 0)
        return sh_error(s, "'%s' is the branch's own parameter: name "
                           "another", name);
    if (cli_parse_double(argv[3], &a) || cli_parse_double(argv[4], &b)
        || !(a < b))
        return sh_error(s, "A and B: expected finite numbers, A < B");
    if (argc == 6 && sh_parse_int(argv[5], 1, 1000000, &n))
        return sh_error(s, "'%s': expected N (points per direction, 1 to "
                           "1e6)", argv[5]);
    ss_params p = br->base;
    ss_error err;
    if (ss_params_set(&p, br->param, pt->param, &err) != SS_OK)
        return sh_fail(s, &err);
    double y0;
    ss_params_get(&p, name, &y0, NULL);
    if (!(y0 >= a && y0 <= b)) /* as stickslip curve: no start outside */
        return sh_error(s, "label %ld lies at %s = %.17g, outside [%.17g, "
                           "%.17g]: give an interval around it", lab, name,
                        y0, a, b);
    curve_note note = {s, 0, {0, 0}};
    cli_progress_init(&note.pr);
    ss_curve_opts o = {{fmin(br->from, br->to), fmax(br->from, br->to), a, b},
                       (int)n, 0, 0, &sh_interrupted, curve_note_point,
                       &note};
    /* a replay computes as far as the interrupted run got each way (one
     * point more, for a direction that ended there by leaving the box):
     * the first points of a direction do not depend on max_points */
    if (keep[0] >= 0)
        o.max_points = (int)fmin((double)n, fmax(keep[0], keep[1]) + 1);
    ss_curve_result r;
    ss_model model = br->model == ss_cycle_piecewise ? SS_MODEL_PIECEWISE
                                                     : SS_MODEL_SMOOTH;
    double xl[3];
    if (label_state(s, br, pt, &p, xl))
        return 1;
    int st = ss_curve_continue(&p, model, br->rule, kind, br->param, name,
                               pt->param, xl, &o, &r, &err);
    if (st != SS_OK && st != SS_EINTERRUPT) {
        ss_curve_result_free(&r);
        return sh_fail(s, &err);
    }
    if (keep[0] >= 0 && st == SS_OK) { /* the replay of an interrupted one */
        size_t minus = 0, w = 0;
        long plus = 0;
        for (size_t i = 0; i < r.npoints; i++)
            minus += r.points[i].branch < 0;
        for (size_t i = 0; i < r.npoints; i++) {
            const ss_curve_point *q = &r.points[i];
            if (q->branch < 0 ? (long)(minus - i) > keep[0]
                              : q->branch > 0 && ++plus > keep[1])
                continue; /* the -1 points come farthest first */
            r.points[w++] = *q;
        }
        r.npoints = w;
        st = SS_EINTERRUPT;
    }
    cli_write_curve(stdout, br->param, name, &r);
    fflush(stdout);
    if (st == SS_EINTERRUPT) {
        long k[2] = {0, 0};
        for (size_t i = 0; i < r.npoints; i++)
            if (r.points[i].branch)
                k[r.points[i].branch > 0]++;
        sh_interrupted = 0;
        if (keep[0] < 0)
            snprintf(s->record, sizeof s->record, "curve %s %s %s %s %ld "
                     "interrupted %ld %ld", argv[1], argv[2], argv[3],
                     argv[4], n, k[0], k[1]);
        sh_note(s, "interrupted: %zu points kept (%ld and %ld each way)%s%s",
                r.npoints, k[0], k[1], keep[0] < 0 ? "; logged for save as: "
                                                    : "",
                keep[0] < 0 ? s->record : "");
    }
    ss_curve_result_free(&r);
    return 0;
}

static int do_continue(sh_session *s, int argc, char **argv)
{
    if (argc < 4 || argc > 8)
        return sh_error(s, "usage: continue NAME A B [N] (smooth model: "
                           "[equilibrium] [hopf] after B)");
    const char *name = argv[1];
    double a, b;
    long n = s->max_points;
    int equilibrium = 0, hopf = 0, have_n = 0, as_interrupted = 0;
    if (ss_param_index(name) < 0)
        return sh_error(s, "'%s': unknown parameter", name);
    if (cli_parse_double(argv[2], &a) || cli_parse_double(argv[3], &b))
        return sh_error(s, "A and B: expected finite numbers");
    if (a == b)
        return sh_error(s, "A and B must differ");
    for (int i = 4; i < argc; i++) {
        if (strcmp(argv[i], "equilibrium") == 0)
            equilibrium = 1;
        else if (strcmp(argv[i], "hopf") == 0)
            hopf = 1;
        else if (strcmp(argv[i], "interrupted") == 0 && have_n)
            as_interrupted = 1;
        else if (!have_n && sh_parse_int(argv[i], 1, 1000000, &n) == 0)
            have_n = 1;
        else
            return sh_error(s, "'%s': expected N (points, 1 to 1e6), "
                               "equilibrium or hopf", argv[i]);
    }
    ss_params p = s->p;
    ss_error err;
    if (ss_params_set(&p, name, a, &err) != SS_OK)
        return sh_fail(s, &err);
    if (check_params(s, &p))
        return 1;
    cli_common c;
    sh_common(s, &c, "continue");
    c.p = p;
    const ss_cycle_model *m = cli_cycle_model(&c);
    if (equilibrium || (hopf && !m->hopf_start)) {
        /* the steady rotation's branch is swept and printed, not kept */
        cli_continue_args ca = {.param = name, .from = a, .to = b,
                                .equilibrium = equilibrium, .hopf = hopf,
                                .max_points = (int)n, .skip = s->skip,
                                .h0 = s->h0, .hmin = s->hmin,
                                .hmax = s->hmax};
        if (!(s->hmin <= s->h0 && s->h0 <= s->hmax))
            return sh_error(s, "steps: ds = %g is not within [dsmin, dsmax] "
                               "= [%g, %g] (set ds, dsmin, dsmax)", s->h0,
                            s->hmin, s->hmax);
        int rc = after_cli(cli_continue(&c, &ca));
        return rc && rc != 130 ? 1 : 0;
    }
    /* as stickslip continue: the cycle at A (the attractor's, or the one
     * born at the first Hopf point), then the branch, kept */
    ss_cycle_model_opts mo;
    cli_cycle_opts(&c, &mo);
    mo.skip = s->skip;
    mo.stop = &sh_interrupted; /* the shell's Ctrl-C */
    ss_cycle o;
    memset(&o, 0, sizeof o);
    int st;
    if (m->cont) {
        /* collocation: its driver finds the start (attractor or Hopf) */
        ss_params_set(&p, name, a, NULL);
    } else if (hopf) {
        ss_smooth_hopf h;
        double mu;
        if ((st = m->hopf_start(&p, &mo, name, a, b, &h, &mu, &o, &err))
            != SS_OK)
            return sh_fail(s, &err);
        sh_note(s, "Hopf point at %s = %.17g; cycle branch from %.17g",
                name, h.param, mu);
        a = mu;
        ss_params_set(&p, name, mu, NULL);
    } else if ((st = m->from_attractor(&p, &mo, s->ic, &o, &err)) != SS_OK)
        return sh_fail(s, &err);
    ss_cycle_ctx ctx;
    if (m->map_init(&ctx, &p, name, &mo, &err) != SS_OK)
        return sh_fail(s, &err);
    if (o.period > 0)
        m->set_bound(&ctx, 10 * o.period);
    int regular;
    int failed = run_branch(s, &ctx, NULL, m->cont ? 1 + hopf : 0, &mo, 1,
                            o.x, name, &p, s->rule, m->bound(&ctx), a, b,
                            (int)n, "continue", as_interrupted, &regular,
                            NULL);
    ss_cycle_ctx_release(&ctx);
    if (failed)
        return 1;
    if (s->branches[s->nbranches - 1].stop_status == SS_EINTERRUPT
        && !as_interrupted) {
        /* the same branch, replayed: stop after as many regular points */
        snprintf(s->record, sizeof s->record, "continue %s %s %s %d "
                 "interrupted", name, argv[2], argv[3], regular);
        sh_note(s, "interrupted: %d regular points kept (logged for save "
                   "as: %s)", regular, s->record);
    }
    return 0;
}

/* The type of the label named by text ("" if none). */
static const char *lab_type(const sh_session *s, const char *text)
{
    long lab;
    const sh_label *l = NULL;
    if (sh_parse_int(text, 1, 1000000000, &lab) == 0)
        l = sh_find_label(s, lab);
    return l ? l->type : "";
}

/* from LABEL on a branch of the model's own driver (collocation), in the
 * branch's parameter: the driver restarted there (the model's resume), as
 * AUTO-07p restarts at a labelled point with its stored solution, not by
 * Newton at the label's parameter on the section map.  At a fold, where
 * that Newton is singular, the cycle is solved on the hyperplane across
 * the branch (the secant from the regular point before it) and the new
 * branch goes on the way the branch went, past the fold, toward the
 * target on that side (the fold's other side has no cycle of it); at a
 * Hopf point it starts from the critical mode (as continue ... hopf);
 * elsewhere (start, end, torus) from the label's cycle toward the
 * target.  In another parameter NAME (the model's resume `along` the
 * branch's) the new branch starts at the label's cycle (at a fold solved
 * across the branch first) or Hopf point and heads for the target.  target NAN: none given, the branch's start value (at a Hopf
 * point the end of the branch's interval farther from it: the cycles
 * lie on the side of the branch, not back on the equilibrium). */
static int from_colloc(sh_session *s, const sh_branch *br,
                       const ss_cont_point *pt, const ss_cycle_ctx *ctx,
                       const ss_cycle_model_opts *mo, const ss_params *p,
                       const char *name, double mu0, double target, int n,
                       const char *label, const char *origin,
                       int as_interrupted)
{
    ss_cycle_restart rr;
    memset(&rr, 0, sizeof rr);
    int hopf = pt->label && strcmp(pt->label, "hopf") == 0;
    if (isnan(target))
        target = !hopf ? br->from
                 : fabs(br->from - mu0) > fabs(br->to - mu0) ? br->from
                                                              : br->to;
    rr.mub = pt->param;
    memcpy(rr.xb, pt->x, sizeof rr.xb);
    rr.emit = 1;
    rr.kind = pt->label && (strcmp(pt->label, "fold") == 0
                            || strcmp(pt->label, "hopf") == 0)
                  ? pt->label : NULL;
    int across = strcmp(name, br->param) != 0;
    if (across)
        rr.along = br->param;
    if (rr.kind && strcmp(rr.kind, "fold") == 0) {
        const ss_cont_point *a = NULL;
        for (const ss_cont_point *q = pt; q > br->res.points && !a; q--)
            if (!q[-1].label)
                a = q - 1;
        if (!a)
            return sh_error(s, "label %s: no regular point before the fold "
                               "on branch %d", label, br->id);
        /* the branch past the fold lies on the side of the point before */
        if (!across && (target - mu0) * (a->param - mu0) <= 0)
            return sh_error(s, "label %s: past the fold the branch goes on "
                               "%s %s = %.17g, where the target %.17g is not "
                               "(from %s %s B with B %s it)", label,
                            a->param < mu0 ? "below" : "above", name, mu0,
                            target, label, name,
                            a->param < mu0 ? "below" : "above");
        rr.have_a = 1;
        rr.mua = a->param;
        memcpy(rr.xa, a->x, sizeof rr.xa);
        if (!across)
            sh_note(s, "label %s: fold; the branch goes on past it, toward "
                       "%.17g", label, target);
    }
    ss_params base = *p;
    int regular;
    if (run_branch(s, ctx, NULL, 3, mo, 1, pt->x, name, &base, br->rule,
                   ctx->model->bound(ctx), mu0, target, n, origin,
                   as_interrupted, &regular, &rr))
        return 1;
    if (s->branches[s->nbranches - 1].stop_status == SS_EINTERRUPT
        && !as_interrupted) {
        snprintf(s->record, sizeof s->record, "from %s %s %.17g %d "
                 "interrupted", label, name, target, regular);
        sh_note(s, "interrupted: %d regular points kept (logged for save "
                   "as: %s)", regular, s->record);
    }
    return 0;
}

static int do_from(sh_session *s, int argc, char **argv)
{
    if (argc < 2 || argc > 6)
        return sh_error(s, "usage: from LABEL [NAME] [B] [N]");
    const sh_branch *br;
    ss_params p;
    const ss_cont_point *pt = label_point(s, argv[1], &br, &p);
    if (!pt)
        return 1;
    char name[sizeof br->param]; /* br moves when a branch is added */
    snprintf(name, sizeof name, "%s", br->param);
    double target = br->from, mu0 = pt->param;
    int have_target = 0, as_interrupted = 0, i = 2;
    long n = s->max_points;
    if (i < argc && ss_param_index(argv[i]) >= 0)
        snprintf(name, sizeof name, "%s", argv[i++]);
    if (i < argc) {
        if (cli_parse_double(argv[i], &target))
            return sh_error(s, "'%s': expected the target value B of %s",
                            argv[i], name);
        have_target = 1;
        i++;
    }
    if (i < argc && sh_parse_int(argv[i++], 1, 1000000, &n))
        return sh_error(s, "'%s': expected N (points, 1 to 1e6)", argv[i - 1]);
    if (i < argc && i == 5 && strcmp(argv[i], "interrupted") == 0)
        as_interrupted = 1, i++;
    if (i < argc)
        return sh_error(s, "unexpected '%s'", argv[i]);
    if (strcmp(name, br->param) != 0) {
        ss_params_get(&p, name, &mu0, NULL);
        if (!have_target)
            return sh_error(s, "continuing %s from label %s: give the target "
                               "value (from %s %s B)", name, argv[1],
                            argv[1], name);
    }
    if (!have_target && strcmp(name, br->param) == 0
        && strcmp(lab_type(s, argv[1]), "grazing") == 0) {
        /* the branch ends there: beyond it no cycle of this kind, behind
         * it branch br itself */
        const ss_cont_point *first = &br->res.points[0];
        return sh_error(s, "label %s is where branch %d ends, at a grazing "
                           "(%s = %.17g): beyond it no cycle of this kind "
                           "exists, and back toward %.17g lies branch %d "
                           "itself.  Follow the grazing in two parameters "
                           "instead (curve %s NAME A B, as stickslip curve "
                           "grazing), or go back to a value (from %s %s B), "
                           "or in another parameter (from %s NAME B)",
                        argv[1], br->id, name, mu0, first->param, br->id,
                        argv[1], argv[1], name, argv[1]);
    }
    if (target == mu0)
        return sh_error(s, "label %s is at %s = %.17g already: give another "
                           "target (from %s [NAME] B)", argv[1], name, mu0,
                        argv[1]);
    double x0[SS_CONT_NMAX] = {0};
    if (label_state(s, br, pt, &p, x0) || check_params(s, &p))
        return 1;
    const ss_cycle_model *m = br->model;
    ss_cycle_model_opts mo = br->mopts;
    ss_cycle_ctx ctx;
    ss_cycle_map map[3];
    ss_doubled_ctx dctx[2];
    ss_error err;
    if (m->map_init(&ctx, &p, name, &mo, &err) != SS_OK)
        return sh_fail(s, &err);
    int rc = 0; /* (out: the ctx's release) */
    m->set_bound(&ctx, 10 * pt->period);
    map[0] = ctx.map;
    /* a branch of doubled cycles is followed on P o P (returns 2), and so
     * on; at a period doubling the branch switches to the doubled cycle */
    int pd = strcmp(lab_type(s, argv[1]), "period-doubling") == 0
             && strcmp(name, br->param) == 0;
    int returns = br->returns, level = 0;
    for (int r = 1; r < returns && level < 2; r *= 2, level++)
        if (ss_cycle_map_doubled(&map[level + 1], &dctx[level], &map[level],
                                 &err) != SS_OK) {
            rc = sh_fail(s, &err);
            goto out;
        }
    if (pd && returns >= 4) {
        rc = sh_error(s, "label %s: a period doubling of a cycle of %d "
                         "returns is not followed (at most 4 returns)",
                      argv[1], returns);
        goto out;
    }
    if (m != ss_cycle_piecewise) /* (all n of them) */
        memcpy(x0, pt->x, sizeof x0);
    char origin[48];
    snprintf(origin, sizeof origin, "from %s", argv[1]);
    if (m->resume && returns == 1 && !pd) {
        rc = from_colloc(s, br, pt, &ctx, &mo, &p, name, mu0,
                         have_target ? target : NAN, (int)n, argv[1], origin,
                         as_interrupted);
        goto out;
    }
    if (pd) {
        if (ss_cycle_map_doubled(&map[level + 1], &dctx[level], &map[level],
                                 &err) != SS_OK) {
            rc = sh_fail(s, &err);
            goto out;
        }
        ss_pd_switch sw;
        if (ss_switch_period_doubling(&map[level], &map[level + 1], mu0,
                                      x0, 0, &sw, &err) != SS_OK) {
            rc = sh_fail(s, &err);
            goto out;
        }
        double lo = fmin(br->from, br->to), hi = fmax(br->from, br->to);
        if (have_target && (target - mu0) * sw.side <= 0) {
            rc = sh_error(s, "label %s: the doubled cycle (%d returns) "
                             "exists on the side %s %s = %.17g; give a "
                             "target there (from %s %s %.17g), or none",
                          argv[1], 2 * returns, sw.side > 0 ? "above"
                                                            : "below",
                          name, mu0, argv[1], name, sw.side > 0 ? hi : lo);
            goto out;
        }
        if (!have_target)
            target = sw.side > 0 ? fmax(hi, mu0 + 1e-9 * fabs(mu0))
                                 : fmin(lo, mu0 - 1e-9 * fabs(mu0));
        sh_note(s, "label %s: period doubling (multiplier %.10g); the "
                   "doubled cycle (%d returns, period %.10g) starts at %s = "
                   "%.17g, toward %.17g", argv[1], sw.multiplier,
                2 * returns, 2 * pt->period, name, sw.mu, target);
        memcpy(x0, sw.x, sizeof x0);
        mu0 = sw.mu;
        level++;
        returns *= 2;
        snprintf(origin, sizeof origin, "from %s (doubled)", argv[1]);
    }
    ss_params base = p;
    ss_rule rule = br->rule;
    int regular;
    if (run_branch(s, &ctx, level ? &map[level] : NULL, 0, &mo, returns, x0,
                   name, &base, rule, m->bound(&ctx), mu0, target, (int)n,
                   origin, as_interrupted, &regular, NULL)) {
        rc = 1;
        goto out;
    }
    if (s->branches[s->nbranches - 1].stop_status == SS_EINTERRUPT
        && !as_interrupted) {
        snprintf(s->record, sizeof s->record, "from %s %s %.17g %d "
                 "interrupted", argv[1], name, target, regular);
        sh_note(s, "interrupted: %d regular points kept (logged for save "
                   "as: %s)", regular, s->record);
    }
out:
    ss_cycle_ctx_release(&ctx);
    return rc;
}

static const sh_branch *find_branch(const sh_session *s, const char *text)
{
    long id;
    if (sh_parse_int(text, 1, 1000000000, &id) == 0)
        for (size_t i = 0; i < s->nbranches; i++)
            if (s->branches[i].id == id)
                return &s->branches[i];
    sh_error(s, "no branch '%s' (branches lists them)", text);
    return NULL;
}

static int do_branches(sh_session *s, int argc, char **argv)
{
    if (argc > 2)
        return sh_error(s, "usage: branches [N]");
    if (argc == 2) { /* one branch, in the columns of stickslip continue */
        const sh_branch *b = find_branch(s, argv[1]);
        if (!b)
            return 1;
        printf("#%s\tperiod\tstick_duration\tmax_theta_dot\t"
               "max_abs_multiplier\tstable\tlabel\tx1\tx2\tx3\n", b->param);
        for (size_t i = 0; i < b->res.npoints; i++) {
            const ss_cont_point *p = &b->res.points[i];
            double v[5] = {p->param, p->period, p->stick_duration,
                           p->max_theta_dot, p->max_abs_multiplier};
            for (int j = 0; j < 5; j++)
                cli_tsv_num(stdout, v[j], 0);
            printf("%d\t%s\t", p->stable, p->label ? p->label : "-");
            for (int j = 0; j < 3; j++) /* the section state */
                cli_tsv_num(stdout, p->x[j], j == 2);
        }
        return 0;
    }
    printf("#branch\tparameter\tpoints\tspecial\tstart\tend\tend_type\tstop\t"
           "origin\n");
    for (size_t i = 0; i < s->nbranches; i++) {
        const sh_branch *b = &s->branches[i];
        const ss_cont_point *last = &b->res.points[b->res.npoints - 1];
        printf("%d\t%s\t%zu\t%zu\t", b->id, b->param, b->res.npoints,
               b->res.nspecial);
        cli_tsv_num(stdout, b->res.points[0].param, 0);
        cli_tsv_num(stdout, last->param, 0);
        printf("%s\t%s\t%s\n", last->label ? last->label : "end",
               ss_status_name(b->stop_status), b->origin);
    }
    return 0;
}

static int do_special(sh_session *s, int argc, char **argv)
{
    const sh_branch *only = NULL;
    if (argc > 2)
        return sh_error(s, "usage: special [BRANCH]");
    if (argc == 2 && !(only = find_branch(s, argv[1])))
        return 1;
    special_header();
    for (size_t i = 0; i < s->nlabels; i++)
        if (!only || &s->branches[s->labels[i].branch] == only)
            special_row(s, &s->labels[i]);
    return 0;
}

/* ---- save, load, help, quit -------------------------------------------- */

static int do_save(sh_session *s, int argc, char **argv)
{
    s->norecord = 1;
    if (argc != 2)
        return sh_error(s, "usage: save FILE");
    return sh_save(s, argv[1]);
}

static int do_load(sh_session *s, int argc, char **argv)
{
    if (argc != 2)
        return sh_error(s, "usage: load FILE");
    int rc = sh_run_file(s, argv[1]);
    s->norecord = 1; /* its commands are logged one by one (after them:
                      * they reset the flag) */
    return rc;
}

static int do_quit(sh_session *s, int argc, char **argv)
{
    (void)argc, (void)argv;
    s->norecord = 1;
    s->quit = 1;
    return 0;
}

static int do_help(sh_session *s, int argc, char **argv)
{
    if (argc > 2)
        return sh_error(s, "usage: help [COMMAND]");
    if (argc == 2) {
        const sh_command *c = sh_find_command(argv[1]);
        if (!c)
            return sh_error(s, "no command '%s'", argv[1]);
        printf("%s %s\n  %s\n%s", c->name, c->synopsis, c->summary, c->help);
        return 0;
    }
    printf("Commands (help COMMAND for more; TAB completes):\n");
    for (size_t i = 0; i < sh_ncommands; i++) {
        char head[64];
        snprintf(head, sizeof head, "%s %s", sh_commands[i].name,
                 sh_commands[i].synopsis);
        printf("  %-32s %s\n", head, sh_commands[i].summary);
    }
    printf("Lines: words separated by blanks, '...' or \"...\" quote, '#' "
           "begins a comment.\n");
    return 0;
}

const sh_command sh_commands[] = {
    {"set", "NAME VALUE", "set a parameter or a setting",
     "  Parameters: J_T J_B k W Omega_0 kappa_p kappa_i beta_v C_f S_f beta A"
     " B\n  (SI units, Table 2 defaults).  Settings: max_points (2000), skip"
     " (20),\n  returns (50), t_end (30), dt_out (0.01); the continuation's"
     " first,\n  smallest and largest arclength step ds (0.05), dsmin (1e-7),"
     " dsmax\n  (0.5), as AUTO's DS, DSMIN, DSMAX, in the scaled unknowns"
     " (x1..x3,\n  NAME / s, s = |B - A| / 10).  Relations between"
     " values\n  (S_f > C_f) are checked when a computation starts.  NAME=VALUE"
     " works too.\n", do_set},
    {"show", "[NAME]...", "the parameters, model, rule, ic and settings",
     "  A table name/value; with names, only those.\n", do_show},
    {"model", "piecewise|smooth", "the friction model of later commands",
     "  smooth: simulate, orbit and continue use the smooth model; its"
     " branches\n  are kept as the piecewise model's (the equilibrium"
     " branch is printed).\n", do_model},
    {"rule", "paper|static", "the stick rule at theta_dot = 0",
     "  paper: stick iff |u| <= W C_f (eq. 13); static: |u| <= W S_f.\n",
     do_rule},
    {"ic", "A AD TH THD", "the initial state (alpha, alpha_dot, theta, "
     "theta_dot)",
     "  Four numbers, or one comma list A,AD,TH,THD.  Default 0,0,0,0.\n",
     do_ic},
    {"params", "FILE", "read NAME = VALUE lines ('#' comments)",
     "  All or nothing, as --params.\n", do_params},
    {"simulate", "[T]", "the events from the initial state up to T",
     "  Table t from to u (as stickslip simulate --events), T default"
     " t_end;\n  the final phase and state on stderr.\n", do_simulate},
    {"eig", "", "the slip-phase eigen-structure, eqs. (19)-(22)",
     "  The table of stickslip eig.\n", do_eig},
    {"orbit", "[LABEL]", "the slip-stick cycle, its period and multipliers",
     "  The attracting cycle from the initial state after `skip` stick"
     " onsets\n  (Newton), or, with LABEL, the cycle at that labelled point"
     " as the\n  continuation converged it.  The table of stickslip orbit.\n",
     do_orbit},
    {"continue", "NAME A B [N]", "a branch of cycles in NAME from A to B",
     "  As stickslip continue --param NAME --from A --to B: the attracting"
     " cycle\n  at NAME = A, followed through folds, at most N regular"
     " points\n  (default max_points).  Prints the new labelled points; the"
     " branch is\n  kept (branches, special, from, plot branch).  Ctrl-C stops"
     " it, keeping\n  its points.  Smooth model: [equilibrium] [hopf] after"
     " B.\n  (save logs a continuation stopped by Ctrl-C as `continue NAME A B"
     " N\n  interrupted`: the same N regular points, reported as"
     " interrupted.)\n", do_continue},
    {"from", "LABEL [NAME] [B] [N]", "restart a continuation at a labelled "
     "point",
     "  Newton from the point's section state at its parameters, then a new"
     " branch:\n  in the same parameter back toward its branch's start"
     " value (from a\n  grazing or fold end: the opposite direction), or"
     " toward B; or in\n  another parameter NAME toward B.  On a smooth"
     " branch (collocation), in its\n  parameter: its own driver restarted"
     " there; at a fold (where that Newton\n  is singular) the branch goes"
     " on past it, toward B on that side; at a Hopf\n  point it starts"
     " from the critical mode (B default: the far end).  In\n  another"
     " parameter too: from a fold or Hopf point the branch lies on one"
     " side,\n  found first (B on the other refused).\n", do_from},
    {"curve", "LABEL NAME A B [N]", "a labelled fold or grazing in two "
     "parameters",
     "  As stickslip curve: the fold or grazing at LABEL (a piecewise"
     " branch's),\n  followed in the branch's parameter and NAME, NAME in"
     " [A, B], the\n  branch's parameter in its branch's range, at most N"
     " points each way\n  (default max_points).  Table: the two parameters,"
     " period, residual,\n  branch (-1, 0, +1), x1 x2 x3.  Ctrl-C stops it,"
     " keeping its points.\n", do_curve},
    {"branches", "[N]", "the branches computed, or branch N's points",
     "  Without N: branch, parameter, points, special, start, end, end"
     " type,\n  stop status, origin.  With N: its points in the columns of"
     "\n  stickslip continue (x1 x2 x3: the cycle's section state).\n",
     do_branches},
    {"special", "[BRANCH]", "the labelled points of all branches",
     "  Label (1, 2, ...; AUTO's LAB), branch, point, type (start, end,"
     " fold,\n  period-doubling, torus, sequence-change, grazing), parameter,"
     " value,\n  period, stick duration, max theta_dot, max |multiplier|,"
     " stable,\n  phase sequence.\n", do_special},
    {"plot", "WHAT [ARGS] [to FILE]", "plot with gnuplot",
     "  branch [N] [period|stick_duration|max_theta_dot|max_abs_multiplier]\n"
     "      the branches in the last branch's parameter (or branch N), with"
     "\n      their labels; unstable parts dashed\n"
     "  orbit [LABEL]      the cycle's phase portrait (theta - Omega_0 t,"
     "\n                     theta_dot)\n"
     "  trajectory [T]     alpha_dot and theta_dot from the initial state\n"
     "  returnmap [N]      stick durations tau_(n+1) against tau_n\n"
     "  A window when DISPLAY is set; otherwise `to FILE` is needed, its"
     " format\n  from its extension: .pdf (pdfcairo), .png (pngcairo),"
     " .svg (svg); the\n  file's mode is 0666 less the umask.\n", sh_cmd_plot},
    {"save", "FILE", "write the session's commands as a script",
     "  Every command that succeeded (load's commands one by one; an"
     " interrupted\n  continuation with its point count), so that"
     " `stickslip shell < FILE`\n  or `load FILE` replays the session"
     " exactly.\n", do_save},
    {"load", "FILE", "run the commands of a script",
     "  Stops at the first failing command (unless --keep-going).\n",
     do_load},
    {"help", "[COMMAND]", "this list, or a command's help", "", do_help},
    {"quit", "", "leave the shell (also exit, Ctrl-D)", "", do_quit},
    {"exit", "", "leave the shell", "", do_quit},
};

const size_t sh_ncommands = sizeof sh_commands / sizeof sh_commands[0];

const sh_command *sh_find_command(const char *name)
{
    for (size_t i = 0; i < sh_ncommands; i++)
        if (strcmp(sh_commands[i].name, name) == 0)
            return &sh_commands[i];
    return NULL;
}
