/* cmd_smooth_simulate.c: `stickslip simulate --model smooth`: the smooth
 * friction model (6) integrated by a GSL stepper, under the same output
 * contract as the piecewise model. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

const char cli_smooth_help[] =
    "Smooth model (--model smooth):\n"
    "      --stepper NAME     GSL odeiv2 stepper: rk2 rk4 rkf45 rkck rk8pd\n"
    "                         rk1imp rk2imp rk4imp bsimp msadams msbdf\n"
    "                         (default " SS_SMOOTH_DEFAULT_STEPPER "; orbit and continue\n"
    "                         integrate cycles with rk8pd)\n"
    "      --rtol R, --atol A tolerances on the rotating-frame deviations\n"
    "                         (default 1e-8 each; orbit and continue: see\n"
    "                         the cycles' options)\n"
    "      --eps-stick E      quasi-stick threshold on |theta_dot|, rad/s\n"
    "                         (default: the speed of the friction maximum\n"
    "                         of (6), 0.2485 rad/s for Table 2)\n"
    "      --stats            work statistics on stderr (and in the JSON)\n";

int cli_smooth_option(cli_common *c, int opt, const char *arg)
{
    double v;
    switch (opt) {
    case OPT_STEPPER:
        if (!ss_smooth_stepper_find(arg)) {
            const char *const *n = ss_smooth_stepper_names();
            char list[256] = "";
            for (; *n; n++)
                strncat(list, *n, sizeof list - strlen(list) - 2),
                    strncat(list, " ", sizeof list - strlen(list) - 1);
            return cli_usage_error(c, "--stepper '%s': unknown (known: %s)",
                                   arg, list);
        }
        c->stepper = arg;
        break;
    case OPT_RTOL:
    case OPT_ATOL:
        if (cli_parse_double(arg, &v) || !(v >= 1e-15 && v <= 1))
            return cli_usage_error(c, "--%s '%s': expected a number in "
                                      "[1e-15, 1]",
                                   opt == OPT_RTOL ? "rtol" : "atol", arg);
        if (opt == OPT_RTOL)
            c->rtol = v;
        else
            c->atol = v;
        break;
    case OPT_EPS_STICK:
        if (cli_parse_double(arg, &v) || !(v > 0))
            return cli_usage_error(c, "--eps-stick '%s': expected a positive "
                                      "speed in rad/s", arg);
        c->eps_stick = v;
        break;
    case OPT_STATS:
        c->stats = 1;
        break;
    default:
        return 1;
    }
    c->smooth_opts_given = 1;
    return 0;
}

typedef struct smooth_out {
    FILE *f;
    yajl_gen g;
    int events_only;
    const ss_params *p;
    int in_samples;
} smooth_out;

static int on_sample(double t, const double x[4], ss_phase_kind phase,
                     void *ctx)
{
    smooth_out *s = ctx;
    double u = ss_transmitted_torque(s->p, x);
    double v[6] = {t, x[0], x[1], x[2], x[3], u};
    if (s->g) {
        static const char *const keys[6] = {"t", "alpha", "alpha_dot",
                                             "theta", "theta_dot", "u"};
        yajl_gen_map_open(s->g);
        for (int i = 0; i < 6; i++) {
            cli_json_key(s->g, keys[i]);
            cli_json_num(s->g, v[i]);
        }
        cli_json_key(s->g, "phase");
        cli_json_str(s->g, ss_phase_name(phase));
        yajl_gen_map_close(s->g);
        return 0;
    }
    for (int i = 0; i < 6; i++)
        cli_tsv_num(s->f, v[i], 0);
    fprintf(s->f, "%s\n", ss_phase_name(phase));
    return 0;
}

/* Events are kept for JSON; in TSV they are rows of the sample table (at
 * the event, phase = the one beginning) or, with --events, of their own. */
typedef struct ev_list {
    ss_smooth_event *ev;
    size_t n, cap;
    smooth_out *out;
} ev_list;

static int on_event(const ss_smooth_event *ev, void *ctx)
{
    ev_list *l = ctx;
    smooth_out *s = l->out;
    if (!s->g) {
        if (s->events_only) {
            cli_tsv_num(s->f, ev->t, 0);
            fprintf(s->f, "%s\t%s\t", ss_phase_name(ev->from),
                    ss_phase_name(ev->to));
            cli_tsv_num(s->f, ev->u, 1);
        } else
            on_sample(ev->t, ev->x, ev->to, s);
        return 0;
    }
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 64;
        ss_smooth_event *e = realloc(l->ev, cap * sizeof *e);
        if (!e)
            return SS_ENOMEM;
        l->ev = e;
        l->cap = cap;
    }
    l->ev[l->n++] = *ev;
    if (!s->events_only)
        on_sample(ev->t, ev->x, ev->to, s);
    return 0;
}

static int sample_cb(double t, const double x[4], ss_phase_kind phase,
                     void *ctx)
{
    return on_sample(t, x, phase, ((ev_list *)ctx)->out);
}

static void json_events(yajl_gen g, const ev_list *l)
{
    static const char *const keys[4] = {"alpha", "alpha_dot", "theta",
                                         "theta_dot"};
    cli_json_key(g, "events");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < l->n; i++) {
        const ss_smooth_event *e = &l->ev[i];
        yajl_gen_map_open(g);
        cli_json_key(g, "t");
        cli_json_num(g, e->t);
        cli_json_key(g, "from");
        cli_json_str(g, ss_phase_name(e->from));
        cli_json_key(g, "to");
        cli_json_str(g, ss_phase_name(e->to));
        cli_json_key(g, "u");
        cli_json_num(g, e->u);
        cli_json_key(g, "kind");
        cli_json_str(g, e->kind == SS_SMOOTH_REVERSAL ? "reversal"
                                                      : "threshold");
        cli_json_key(g, "level");
        cli_json_num(g, e->level);
        for (int j = 0; j < 4; j++) {
            cli_json_key(g, keys[j]);
            cli_json_num(g, e->x[j]);
        }
        yajl_gen_map_close(g);
    }
    yajl_gen_array_close(g);
}

static void print_stats(FILE *f, const ss_smooth_result *r)
{
    const ss_smooth_stats *s = &r->stats;
    fprintf(f, "stickslip simulate: steps %lu, rejected %lu, rhs %lu, "
               "jacobian %lu, event-function %lu, root iterations %lu, "
               "events %lu (polishing: rhs %lu, jacobian %lu)\n",
            s->steps, s->rejected, s->rhs_evals, s->jac_evals, s->event_evals,
            s->root_iters, s->events, s->aux_rhs_evals, s->aux_jac_evals);
}

static void json_stats(yajl_gen g, const ss_smooth_result *r)
{
    const ss_smooth_stats *s = &r->stats;
    const char *keys[9] = {"steps", "rejected", "rhs_evals", "jac_evals",
                           "event_evals", "root_iters", "events",
                           "aux_rhs_evals", "aux_jac_evals"};
    unsigned long v[9] = {s->steps, s->rejected, s->rhs_evals, s->jac_evals,
                          s->event_evals, s->root_iters, s->events,
                          s->aux_rhs_evals, s->aux_jac_evals};
    cli_json_key(g, "stats");
    yajl_gen_map_open(g);
    for (int i = 0; i < 9; i++) {
        cli_json_key(g, keys[i]);
        yajl_gen_integer(g, (long long)v[i]);
    }
    yajl_gen_map_close(g);
}

void cli_smooth_options_from(const cli_common *c, ss_smooth_options *o)
{
    ss_smooth_options_default(o);
    if (c->stepper)
        o->stepper = c->stepper;
    if (c->rtol > 0)
        o->rtol = c->rtol;
    if (c->atol > 0)
        o->atol = c->atol;
    if (c->eps_stick > 0)
        o->eps_stick = c->eps_stick;
}

int cli_smooth_simulate(cli_common *c, double t_end, double h,
                        int events_only)
{
    cli_out out;
    if (cli_out_open(&out, c))
        return EXIT_USAGE;
    smooth_out s = {out.f, NULL, events_only, &c->p, 0};
    ev_list l = {NULL, 0, 0, &s};
    ss_smooth_options o;
    cli_smooth_options_from(c, &o);
    o.dt_out = h;
    o.on_sample = events_only ? NULL : sample_cb;
    o.on_event = on_event;
    o.ctx = &l; /* one context for both callbacks */
    if (c->json) {
        s.g = cli_json_open(out.f);
        yajl_gen_map_open(s.g);
        if (!events_only) {
            cli_json_key(s.g, "samples");
            yajl_gen_array_open(s.g);
        }
    } else if (events_only)
        fprintf(out.f, "#t\tfrom\tto\tu\n");
    else
        fprintf(out.f, "#t\talpha\talpha_dot\ttheta\ttheta_dot\tu\tphase\n");
    ss_smooth_result r;
    ss_error err = {0, ""};
    int st = ss_smooth_run(&c->p, 0.0, c->ic, t_end, &o, &r, &err);
    if (s.g) {
        if (!events_only)
            yajl_gen_array_close(s.g);
        json_events(s.g, &l);
        json_stats(s.g, &r);
        cli_json_key(s.g, "stepper");
        cli_json_str(s.g, o.stepper ? o.stepper : SS_SMOOTH_DEFAULT_STEPPER);
        cli_json_key(s.g, "eps_stick");
        cli_json_num(s.g, r.eps_stick);
        yajl_gen_map_close(s.g);
        cli_json_close(s.g);
        fputc('\n', out.f);
    }
    if (c->stats)
        print_stats(stderr, &r);
    free(l.ev);
    int rc = 0;
    if (st != SS_OK) {
        fprintf(stderr, "stickslip simulate: %s: %s (last good state at "
                        "t = %.17g)\n", ss_status_name(st), err.message, r.t);
        rc = st == SS_EINVAL ? EXIT_USAGE : EXIT_FAIL;
    }
    if (cli_out_close(&out, st == SS_OK) && rc == 0)
        rc = EXIT_FAIL;
    return rc;
}
