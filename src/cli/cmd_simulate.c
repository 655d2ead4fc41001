/* cmd_simulate.c: `stickslip simulate`: a trajectory of the piecewise model
 * sampled every --dt-out and at every event, or its events only. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

enum { OPT_TEND = OPT_FIRST_COMMAND_OPTION, OPT_DTOUT, OPT_EVENTS };

static const char help[] =
    "usage: stickslip simulate [-s NAME=VALUE]... [--params FILE]\n"
    "         [--ic A,AD,TH,THD] [--rule paper|static] [--t-end T]\n"
    "         [--dt-out H] [--events] [--json]\n\n"
    "Trajectory from the initial state (at t = 0) to T (default 30 s):\n"
    "columns t alpha alpha_dot theta theta_dot u phase, sampled every H\n"
    "(default 0.01 s) and at every event (phase: the one beginning).\n"
    "--events prints only the events: t from to u.  JSON:\n"
    "{\"events\":[{\"t\",\"from\",\"to\",\"u\",\"grazing\",\"state\"}...],"
    " \"samples\":[...]}.\n\nOptions:\n"
    "      --t-end T          end time, s (default 30)\n"
    "      --dt-out H         sampling interval, s (default 0.01)\n"
    "      --events           events only\n";

typedef struct sampler {
    FILE *f;
    yajl_gen g;             /* JSON generator, or NULL for TSV */
    int events_only;
    double t0, h;
    long k;                 /* next grid index: t = t0 + k h */
    ss_event *ev;           /* events kept for JSON */
    size_t nev, cap;
    int nomem;
    double t_end, t_last;
    unsigned long phases;
    cli_progress progress;
} sampler;

static void sample_row(sampler *s, double t, const double x[4], double u,
                       const char *phase)
{
    if (s->g) {
        static const char *const keys[6] = {"t", "alpha", "alpha_dot",
                                             "theta", "theta_dot", "u"};
        double v[6] = {t, x[0], x[1], x[2], x[3], u};
        yajl_gen_map_open(s->g);
        for (int i = 0; i < 6; i++) {
            cli_json_key(s->g, keys[i]);
            cli_json_num(s->g, v[i]);
        }
        cli_json_key(s->g, "phase");
        cli_json_str(s->g, phase);
        yajl_gen_map_close(s->g);
        return;
    }
    double v[6] = {t, x[0], x[1], x[2], x[3], u};
    for (int i = 0; i < 6; i++)
        cli_tsv_num(s->f, v[i], 0);
    fprintf(s->f, "%s\n", phase);
}

static int on_phase(const ss_piecewise *pw, const ss_event *ev, double t_stop,
                    void *ctx)
{
    sampler *s = ctx;
    const ss_params *p = ss_piecewise_params(pw);
    const char *name = ss_phase_name(ss_piecewise_phase(pw));
    /* SIGINT between phases; a progress line a second */
    if (cli_interrupted)
        return SS_EINTERRUPT;
    s->t_last = t_stop;
    s->phases++;
    if (cli_progress_due(&s->progress))
        fprintf(stderr, "stickslip simulate: t = %.6g of %.6g s, %lu "
                        "phases\n", t_stop, s->t_end, s->phases);
    if (!s->events_only) {
        for (;; s->k++) {
            double t = s->t0 + (double)s->k * s->h, x[4];
            if (ev ? t >= t_stop : t > t_stop)
                break;
            if (ss_piecewise_state(pw, t, x) != SS_OK)
                return SS_ENUMERIC;
            sample_row(s, t, x, ss_transmitted_torque(p, x), name);
        }
        if (ev) {
            if (s->t0 + (double)s->k * s->h == ev->t)
                s->k++;
            sample_row(s, ev->t, ev->x, ev->u, ss_phase_name(ev->to));
        } else if (s->t0 + (double)(s->k - 1) * s->h < t_stop) {
            double x[4];
            if (ss_piecewise_state(pw, t_stop, x) != SS_OK)
                return SS_ENUMERIC;
            sample_row(s, t_stop, x, ss_transmitted_torque(p, x), name);
        }
    }
    if (ev && s->events_only && !s->g) {
        cli_tsv_num(s->f, ev->t, 0);
        fprintf(s->f, "%s\t%s\t", ss_phase_name(ev->from),
                ss_phase_name(ev->to));
        cli_tsv_num(s->f, ev->u, 1);
    }
    if (ev && s->g) {
        if (s->nev == s->cap) {
            size_t cap = s->cap ? 2 * s->cap : 64;
            ss_event *e = realloc(s->ev, cap * sizeof *e);
            if (!e) {
                s->nomem = 1;
                return SS_ENOMEM;
            }
            s->ev = e;
            s->cap = cap;
        }
        s->ev[s->nev++] = *ev;
    }
    return 0;
}

static void json_events(sampler *s)
{
    static const char *const keys[4] = {"alpha", "alpha_dot", "theta",
                                         "theta_dot"};
    cli_json_key(s->g, "events");
    yajl_gen_array_open(s->g);
    for (size_t i = 0; i < s->nev; i++) {
        const ss_event *e = &s->ev[i];
        yajl_gen_map_open(s->g);
        cli_json_key(s->g, "t");
        cli_json_num(s->g, e->t);
        cli_json_key(s->g, "from");
        cli_json_str(s->g, ss_phase_name(e->from));
        cli_json_key(s->g, "to");
        cli_json_str(s->g, ss_phase_name(e->to));
        cli_json_key(s->g, "u");
        cli_json_num(s->g, e->u);
        cli_json_key(s->g, "grazing");
        yajl_gen_bool(s->g, e->grazing);
        for (int j = 0; j < 4; j++) {
            cli_json_key(s->g, keys[j]);
            cli_json_num(s->g, e->x[j]);
        }
        yajl_gen_map_close(s->g);
    }
    yajl_gen_array_close(s->g);
}

typedef struct sim_args {
    double t_end, h;
    int events_only;
} sim_args;

static int sim_option(cli_common *c, int opt, const char *arg, void *ctx)
{
    sim_args *a = ctx;
    switch (opt) {
    case OPT_TEND:
        return cli_parse_seconds(c, "--t-end", arg, 1, &a->t_end);
    case OPT_DTOUT:
        return cli_parse_seconds(c, "--dt-out", arg, 0, &a->h);
    case OPT_EVENTS:
        a->events_only = 1;
        return 0;
    }
    return 1;
}

int cmd_simulate(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_SMOOTH_LONGOPTS,
        {"t-end", required_argument, NULL, OPT_TEND},
        {"dt-out", required_argument, NULL, OPT_DTOUT},
        {"events", no_argument, NULL, OPT_EVENTS},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "simulate");
    sim_args sa = {30, 0.01, 0};
    int r = cli_parse(&c, argc, argv, longopts, help, CLI_SMOOTH, sim_option,
                      &sa);
    if (r >= 0)
        return r;
    double t_end = sa.t_end, h = sa.h;
    int events_only = sa.events_only;
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    if (!events_only && t_end / h > 1e8)
        return cli_usage_error(&c, "--t-end/--dt-out: %.3g samples is too "
                                  "many (at most 1e8)", t_end / h);
    if (c.model == MODEL_SMOOTH)
        return cli_smooth_simulate(&c, t_end, h, events_only);
    if (c.smooth_opts_given)
        return cli_usage_error(&c, "--stepper, --rtol, --atol, --eps-stick "
                                  "and --stats need --model smooth");

    ss_error err;
    ss_piecewise *pw = ss_piecewise_alloc(&c.p, c.rule, &err);
    if (!pw)
        return cli_fail(&c, &err);
    if (ss_piecewise_reset(pw, 0.0, c.ic, &err) != SS_OK) {
        ss_piecewise_free(pw);
        return cli_fail(&c, &err);
    }
    cli_out o;
    if (cli_out_open(&o, &c)) {
        ss_piecewise_free(pw);
        return EXIT_USAGE;
    }
    sampler s = {.f = o.f, .events_only = events_only, .h = h, .t0 = 0};
    if (c.json) {
        s.g = cli_json_open(o.f);
        yajl_gen_map_open(s.g);
        if (!events_only) {
            cli_json_key(s.g, "samples");
            yajl_gen_array_open(s.g);
        }
    } else if (events_only)
        fprintf(o.f, "#t\tfrom\tto\tu\n");
    else
        fprintf(o.f, "#t\talpha\talpha_dot\ttheta\ttheta_dot\tu\tphase\n");

    s.t_end = t_end;
    cli_progress_init(&s.progress);
    cli_sigint sig;
    cli_sigint_begin(&sig);
    int st = ss_piecewise_run(pw, t_end, on_phase, &s, &err);
    cli_sigint_end(&sig);
    if (st == SS_EINTERRUPT)
        ss_error_set(&err, st, "interrupted after %lu phases, at t = %.17g",
                     s.phases, s.t_last);
    else if (st != SS_OK && err.status != st)
        ss_error_set(&err, st, "%s", ss_status_message(st));
    if (s.g) {
        if (!events_only)
            yajl_gen_array_close(s.g);
        json_events(&s);
        yajl_gen_map_close(s.g);
        cli_json_close(s.g);
        fputc('\n', o.f);
    }
    free(s.ev);
    ss_piecewise_free(pw);
    int rc = 0;
    if (st != SS_OK)
        rc = cli_fail(&c, &err) == EXIT_USAGE ? EXIT_USAGE
             : st == SS_EINTERRUPT ? EXIT_INTERRUPT : EXIT_FAIL;
    if (cli_out_close(&o, st == SS_OK) && rc == 0) {
        fprintf(stderr, "stickslip simulate: cannot write the output\n");
        rc = EXIT_FAIL;
    }
    return rc;
}
