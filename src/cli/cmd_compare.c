/* cmd_compare.c: `stickslip compare`: the piecewise model (5) against the
 * smooth model (6) from the same initial state (ss_compare, compare.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "stickslip/compare.h"

enum { OPT_TEND = OPT_FIRST_COMMAND_OPTION, OPT_DTOUT, OPT_STICKS };

static const char help[] =
    "usage: stickslip compare [-s NAME=VALUE]... [--params FILE]\n"
    "         [--ic A,AD,TH,THD] [--rule paper|static] [--t-end T]\n"
    "         [--dt-out H] [--stepper NAME] [--rtol R] [--atol A]\n"
    "         [--eps-stick E] [--stats] [--sticks] [--json]\n\n"
    "The piecewise model (5) against the smooth model (6), both from the\n"
    "initial state at t = 0 to T (default 30 s), sampled on the grid\n"
    "k H (default 0.01 s) and at T.  One row per model: columns model\n"
    "sticks stick_total first_release final_phase max_delta_theta_dot\n"
    "max_delta_alpha_dot (the maxima over the grid of |piecewise - smooth|,\n"
    "the same on both rows; first_release -1 when no stick ends before T).\n"
    "Sticks of the smooth model are its quasi-sticks, |theta_dot| <\n"
    "eps_stick.  --sticks: one row per interval instead, columns model\n"
    "t_start t_end duration open.  JSON: {\"max_delta_theta_dot\",\n"
    "\"max_delta_alpha_dot\", ..., \"piecewise\":{\"sticks\":[{\"t_start\",\n"
    "\"t_end\",\"duration\",\"open\"}...],\"stick_total\",\"final_phase\",...},\n"
    "\"smooth\":{...}}.\n\nOptions:\n"
    "      --t-end T          end time, s (default 30)\n"
    "      --dt-out H         grid spacing, s (default 0.01)\n"
    "      --sticks           the intervals, one row each\n";

static const char *const model_names[2] = {"piecewise", "smooth"};

static void tsv_summary(FILE *f, const ss_compare_result *r)
{
    const ss_compare_track *tr[2] = {&r->piecewise, &r->smooth};
    fprintf(f, "#model\tsticks\tstick_total\tfirst_release\tfinal_phase\t"
               "max_delta_theta_dot\tmax_delta_alpha_dot\n");
    for (int m = 0; m < 2; m++) {
        fprintf(f, "%s\t%zu\t", model_names[m], tr[m]->nsticks);
        cli_tsv_num(f, tr[m]->stick_total, 0);
        cli_tsv_num(f, tr[m]->first_release, 0);
        fprintf(f, "%s\t", ss_phase_name(tr[m]->final_phase));
        cli_tsv_num(f, r->max_delta_theta_dot, 0);
        cli_tsv_num(f, r->max_delta_alpha_dot, 1);
    }
}

static void tsv_sticks(FILE *f, const ss_compare_result *r)
{
    const ss_compare_track *tr[2] = {&r->piecewise, &r->smooth};
    fprintf(f, "#model\tt_start\tt_end\tduration\topen\n");
    for (int m = 0; m < 2; m++)
        for (size_t i = 0; i < tr[m]->nsticks; i++) {
            const ss_stick_interval *s = &tr[m]->sticks[i];
            fprintf(f, "%s\t", model_names[m]);
            cli_tsv_num(f, s->t0, 0);
            cli_tsv_num(f, s->t1, 0);
            cli_tsv_num(f, s->t1 - s->t0, 0);
            fprintf(f, "%d\n", s->open);
        }
}

static void json_track(yajl_gen g, const char *name,
                       const ss_compare_track *tr)
{
    static const char *const keys[4] = {"alpha", "alpha_dot", "theta",
                                         "theta_dot"};
    cli_json_key(g, name);
    yajl_gen_map_open(g);
    cli_json_key(g, "sticks");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < tr->nsticks; i++) {
        const ss_stick_interval *s = &tr->sticks[i];
        yajl_gen_map_open(g);
        cli_json_key(g, "t_start");
        cli_json_num(g, s->t0);
        cli_json_key(g, "t_end");
        cli_json_num(g, s->t1);
        cli_json_key(g, "duration");
        cli_json_num(g, s->t1 - s->t0);
        cli_json_key(g, "open");
        yajl_gen_bool(g, s->open);
        yajl_gen_map_close(g);
    }
    yajl_gen_array_close(g);
    cli_json_key(g, "stick_count");
    yajl_gen_integer(g, (long long)tr->nsticks);
    cli_json_key(g, "stick_total");
    cli_json_num(g, tr->stick_total);
    cli_json_key(g, "first_release");
    cli_json_num(g, tr->first_release);
    cli_json_key(g, "final_phase");
    cli_json_str(g, ss_phase_name(tr->final_phase));
    cli_json_key(g, "final_state");
    yajl_gen_map_open(g);
    for (int j = 0; j < 4; j++) {
        cli_json_key(g, keys[j]);
        cli_json_num(g, tr->x_end[j]);
    }
    yajl_gen_map_close(g);
    yajl_gen_map_close(g);
}

static void json_result(yajl_gen g, const ss_compare_result *r,
                        const char *stepper)
{
    yajl_gen_map_open(g);
    cli_json_key(g, "max_delta_theta_dot");
    cli_json_num(g, r->max_delta_theta_dot);
    cli_json_key(g, "t_max_delta_theta_dot");
    cli_json_num(g, r->t_max_delta_theta_dot);
    cli_json_key(g, "max_delta_alpha_dot");
    cli_json_num(g, r->max_delta_alpha_dot);
    cli_json_key(g, "t_max_delta_alpha_dot");
    cli_json_num(g, r->t_max_delta_alpha_dot);
    cli_json_key(g, "max_delta_theta");
    cli_json_num(g, r->max_delta_theta);
    cli_json_key(g, "max_delta_alpha");
    cli_json_num(g, r->max_delta_alpha);
    cli_json_key(g, "samples");
    yajl_gen_integer(g, (long long)r->nsamples);
    cli_json_key(g, "t_end");
    cli_json_num(g, r->t_end);
    cli_json_key(g, "dt_out");
    cli_json_num(g, r->dt_out);
    cli_json_key(g, "eps_stick");
    cli_json_num(g, r->eps_stick);
    cli_json_key(g, "stepper");
    cli_json_str(g, stepper);
    json_track(g, "piecewise", &r->piecewise);
    json_track(g, "smooth", &r->smooth);
    yajl_gen_map_close(g);
}

typedef struct compare_args {
    double t_end, h;
    int sticks;
} compare_args;

static int compare_option(cli_common *c, int opt, const char *arg, void *ctx)
{
    compare_args *a = ctx;
    switch (opt) {
    case OPT_MODEL:
        return cli_usage_error(c, "--model '%s': compare runs both models",
                               arg);
    case OPT_TEND:
        return cli_parse_seconds(c, "--t-end", arg, 0, &a->t_end);
    case OPT_DTOUT:
        return cli_parse_seconds(c, "--dt-out", arg, 0, &a->h);
    case OPT_STICKS:
        a->sticks = 1;
        return 0;
    }
    return 1;
}

/* A progress line a second from the smooth run (its ctx is compare's). */
static cli_progress compare_prog;
static int compare_progress(double t, double t_end, const ss_smooth_stats *s,
                            void *ctx)
{
    (void)ctx;
    if (cli_progress_due(&compare_prog))
        fprintf(stderr, "stickslip compare: smooth run at t = %.6g of %.6g "
                        "s, %lu steps\n", t, t_end, s->steps);
    return 0;
}

int cmd_compare(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_SMOOTH_LONGOPTS,
        {"t-end", required_argument, NULL, OPT_TEND},
        {"dt-out", required_argument, NULL, OPT_DTOUT},
        {"sticks", no_argument, NULL, OPT_STICKS},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "compare");
    compare_args ca = {30, 0.01, 0};
    int pr = cli_parse(&c, argc, argv, longopts, help, CLI_SMOOTH,
                       compare_option, &ca);
    if (pr >= 0)
        return pr;
    double t_end = ca.t_end, h = ca.h;
    int sticks = ca.sticks;
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    /* both runs' samples are held in memory: 5 doubles each */
    if (t_end / h > 1e7)
        return cli_usage_error(&c, "--t-end/--dt-out: %.3g samples is too "
                                  "many (at most 1e7)", t_end / h);
    if (sticks && c.json)
        return cli_usage_error(&c, "--sticks: the JSON document always "
                                  "lists the intervals; give one of "
                                  "--sticks and --json");

    ss_compare_options o;
    ss_compare_options_default(&o);
    cli_smooth_options_from(&c, &o.smooth);
    o.rule = c.rule;
    o.dt_out = h;
    cli_out out;
    if (cli_out_open(&out, &c))
        return EXIT_USAGE;
    ss_compare_result r;
    ss_error err = {0, ""};
    o.smooth.stop = &cli_interrupted; /* SIGINT ends the smooth run */
    o.smooth.on_progress = compare_progress;
    cli_progress_init(&compare_prog);
    cli_sigint sig;
    cli_sigint_begin(&sig);
    int st = ss_compare(&c.p, c.ic, t_end, &o, &r, &err);
    cli_sigint_end(&sig);
    int rc = 0;
    if (st == SS_OK) {
        if (c.json) {
            yajl_gen g = cli_json_open(out.f);
            json_result(g, &r, o.smooth.stepper ? o.smooth.stepper
                                                : SS_SMOOTH_DEFAULT_STEPPER);
            cli_json_close(g);
            fputc('\n', out.f);
        } else if (sticks)
            tsv_sticks(out.f, &r);
        else
            tsv_summary(out.f, &r);
        if (c.stats) {
            const ss_smooth_stats *s = &r.smooth_stats;
            fprintf(stderr, "stickslip compare: smooth: steps %lu, rejected "
                            "%lu, rhs %lu, jacobian %lu, events %lu; "
                            "piecewise: events %lu, phases %lu\n",
                    s->steps, s->rejected, s->rhs_evals, s->jac_evals,
                    s->events, r.piecewise_stats.events,
                    r.piecewise_stats.phases);
        }
    } else {
        if (err.status != st)
            ss_error_set(&err, st, "%s", ss_status_message(st));
        rc = cli_fail(&c, &err);
        if (st == SS_EINTERRUPT)
            rc = EXIT_INTERRUPT;
    }
    ss_compare_result_free(&r);
    if (cli_out_close(&out, st == SS_OK) && rc == 0) {
        fprintf(stderr, "stickslip compare: cannot write the output\n");
        rc = EXIT_FAIL;
    }
    return rc;
}
