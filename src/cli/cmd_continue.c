/* cmd_continue.c: `stickslip continue`: a branch of limit cycles (or, for
 * the smooth model, of steady rotations) followed in one parameter through
 * folds, with its special points. */
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cli.h"

enum {
    OPT_PARAM = OPT_FIRST_COMMAND_OPTION, OPT_FROM, OPT_TO, OPT_BRANCH,
    OPT_START, OPT_MAXPTS, OPT_SKIP
};

static const char help[] =
    "usage: stickslip continue [-s NAME=VALUE]... [--params FILE] [--ic ...]\n"
    "         [--model piecewise|smooth] [--rule paper|static] --param NAME\n"
    "         --from A --to B [--branch cycle|equilibrium]\n"
    "         [--start attractor|hopf] [--max-points N] [--json]\n\n"
    "Pseudo-arclength continuation in NAME.  The branch starts on the\n"
    "attracting cycle at NAME = A (reached from the initial state after\n"
    "--skip stick onsets; smooth model: or at the Hopf point), heads for B,\n"
    "follows folds, and stops on leaving [A, B], after N points (default\n"
    "200), where the branch ends, or on SIGINT (the points computed are\n"
    "kept).  Rows: param period stick_duration max_theta_dot\n"
    "max_abs_multiplier stable label; special points are rows with a label\n"
    "(fold, period-doubling, torus, sequence-change, grazing, hopf), '-'\n"
    "otherwise.  JSON: {\"points\":[...], \"special\":[...]}.\n\nOptions:\n"
    "      --param NAME       the parameter continued\n"
    "      --from A, --to B   the parameter interval and direction\n"
    "      --branch cycle|equilibrium   (equilibrium: smooth model only)\n"
    "      --start attractor|hopf       (hopf: smooth model only)\n"
    "      --max-points N     regular points at most (default 200)\n"
    "      --skip N           transient stick onsets before the first cycle\n";

static volatile sig_atomic_t interrupted;
static void on_sigint(int sig)
{
    (void)sig;
    interrupted = 1;
}

typedef struct printer {
    FILE *f;
    int json;
    time_t start, last;
    size_t count;
} printer;

static int print_point(const ss_cont_point *p, void *ctx)
{
    printer *pr = ctx;
    pr->count++;
    if (!pr->json) {
        double v[5] = {p->param, p->period, p->stick_duration,
                       p->max_theta_dot, p->max_abs_multiplier};
        for (int i = 0; i < 5; i++)
            cli_tsv_num(pr->f, v[i], 0);
        fprintf(pr->f, "%d\t%s\n", p->stable, p->label ? p->label : "-");
        fflush(pr->f);
    }
    time_t now = time(NULL);
    if (now - pr->start >= 1 && now != pr->last) {
        fprintf(stderr, "stickslip continue: %zu points, at %.9g\n",
                pr->count, p->param);
        pr->last = now;
    }
    return 0;
}

static void json_point(yajl_gen g, const ss_cont_point *p, int special)
{
    yajl_gen_map_open(g);
    if (special) {
        cli_json_key(g, "type");
        cli_json_str(g, p->label);
    }
    static const char *const keys[5] = {"param", "period", "stick_duration",
                                         "max_theta_dot",
                                         "max_abs_multiplier"};
    double v[5] = {p->param, p->period, p->stick_duration, p->max_theta_dot,
                   p->max_abs_multiplier};
    for (int i = 0; i < 5; i++) {
        cli_json_key(g, keys[i]);
        cli_json_num(g, v[i]);
    }
    cli_json_key(g, "stable");
    yajl_gen_bool(g, p->stable);
    if (!special) {
        cli_json_key(g, "label");
        if (p->label)
            cli_json_str(g, p->label);
        else
            yajl_gen_null(g);
    }
    cli_json_key(g, "sequence");
    cli_json_str(g, p->sequence);
    cli_json_key(g, "multipliers");
    yajl_gen_array_open(g);
    for (int i = 0; i < p->nmult; i++) {
        yajl_gen_map_open(g);
        cli_json_key(g, "re");
        cli_json_num(g, p->mult_re[i]);
        cli_json_key(g, "im");
        cli_json_num(g, p->mult_im[i]);
        cli_json_key(g, "trivial");
        yajl_gen_bool(g, p->trivial[i]);
        yajl_gen_map_close(g);
    }
    yajl_gen_array_close(g);
    yajl_gen_map_close(g);
}

void cli_write_branch(FILE *f, const ss_cont_result *res, int stop_status,
                      const char *stop_message)
{
    yajl_gen g = cli_json_open(f);
    yajl_gen_map_open(g);
    cli_json_key(g, "points");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < res->npoints; i++)
        json_point(g, &res->points[i], 0);
    yajl_gen_array_close(g);
    cli_json_key(g, "special");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < res->npoints; i++)
        if (res->points[i].label)
            json_point(g, &res->points[i], 1);
    yajl_gen_array_close(g);
    cli_json_key(g, "stop");
    yajl_gen_map_open(g);
    cli_json_key(g, "status");
    cli_json_str(g, ss_status_name(stop_status));
    cli_json_key(g, "message");
    cli_json_str(g, stop_message);
    yajl_gen_map_close(g);
    yajl_gen_map_close(g);
    cli_json_close(g);
    fputc('\n', f);
}

int cmd_continue(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        {"param", required_argument, NULL, OPT_PARAM},
        {"from", required_argument, NULL, OPT_FROM},
        {"to", required_argument, NULL, OPT_TO},
        {"branch", required_argument, NULL, OPT_BRANCH},
        {"start", required_argument, NULL, OPT_START},
        {"max-points", required_argument, NULL, OPT_MAXPTS},
        {"skip", required_argument, NULL, OPT_SKIP},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "continue");
    cli_continue_args a = {.param = NULL, .max_points = 200, .skip = 20};
    int have_from = 0, have_to = 0, opt;
    double v;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts,
                              NULL)) != -1) {
        if (opt == OPT_HELP) {
            printf("%s%s", help, cli_common_help);
            return 0;
        }
        int r = cli_common_option(&c, opt, optarg);
        if (r == EXIT_USAGE)
            return r;
        if (r == 0)
            continue;
        switch (opt) {
        case OPT_PARAM:
            if (ss_param_index(optarg) < 0)
                return cli_usage_error(&c, "--param '%s': unknown parameter",
                                       optarg);
            a.param = optarg;
            break;
        case OPT_FROM:
        case OPT_TO:
            if (cli_parse_double(optarg, &v))
                return cli_usage_error(&c, "--%s '%s': expected a finite "
                                          "number", opt == OPT_FROM ? "from"
                                                                    : "to",
                                       optarg);
            if (opt == OPT_FROM)
                a.from = v, have_from = 1;
            else
                a.to = v, have_to = 1;
            break;
        case OPT_BRANCH:
            if (strcmp(optarg, "cycle") && strcmp(optarg, "equilibrium"))
                return cli_usage_error(&c, "--branch '%s': expected cycle or "
                                          "equilibrium", optarg);
            a.equilibrium = strcmp(optarg, "equilibrium") == 0;
            break;
        case OPT_START:
            if (strcmp(optarg, "attractor") && strcmp(optarg, "hopf"))
                return cli_usage_error(&c, "--start '%s': expected attractor "
                                          "or hopf", optarg);
            a.hopf = strcmp(optarg, "hopf") == 0;
            break;
        case OPT_MAXPTS:
            if (cli_parse_double(optarg, &v) || v < 1 || v > 1e6
                || v != floor(v))
                return cli_usage_error(&c, "--max-points '%s': expected a "
                                          "whole number from 1 to 1e6",
                                       optarg);
            a.max_points = (int)v;
            break;
        case OPT_SKIP:
            if (cli_parse_double(optarg, &v) || v < 0 || v > 1e6
                || v != floor(v))
                return cli_usage_error(&c, "--skip '%s': expected a whole "
                                          "number", optarg);
            a.skip = (int)v;
            break;
        default:
            return cli_bad_option(&c, argv);
        }
    }
    if (optind < argc)
        return cli_usage_error(&c, "unexpected argument '%s'", argv[optind]);
    if (!a.param || !have_from || !have_to)
        return cli_usage_error(&c, "--param, --from and --to are required");
    if (a.from == a.to)
        return cli_usage_error(&c, "--from and --to must differ");
    ss_error err;
    if (ss_params_set(&c.p, a.param, a.from, &err) != SS_OK)
        return cli_usage_error(&c, "--from: %s", err.message);
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    if (c.model == MODEL_SMOOTH)
        return cli_smooth_continue(&c, &a);
    if (a.equilibrium || a.hopf)
        return cli_usage_error(&c, "--branch equilibrium and --start hopf "
                                  "need --model smooth (the piecewise "
                                  "model's steady rotation is always "
                                  "stable)");

    ss_piecewise *pw = ss_piecewise_alloc(&c.p, c.rule, &err);
    if (!pw)
        return cli_fail(&c, &err);
    ss_orbit o;
    int st = ss_orbit_from_attractor(pw, c.ic, a.skip, 1, 1e4, &o, &err);
    ss_piecewise_free(pw);
    if (st != SS_OK)
        return cli_fail(&c, &err);
    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    if ((st = ss_pw_cycle_map_init(&map, &ctx, &c.p, c.rule, a.param, &err)))
        return cli_fail(&c, &err);
    ctx.max_period = 10 * o.period;
    return cli_run_continuation(&c, &a, &map, o.x);
}

int cli_run_continuation(const cli_common *c, const cli_continue_args *a,
                         const ss_cycle_map *map, const double *x0)
{
    cli_out out;
    if (cli_out_open(&out, c))
        return EXIT_USAGE;
    printer pr = {out.f, c->json, time(NULL), 0, 0};
    interrupted = 0;
    signal(SIGINT, on_sigint);
    if (!c->json)
        fprintf(out.f, "#%s\tperiod\tstick_duration\tmax_theta_dot\t"
                       "max_abs_multiplier\tstable\tlabel\n", a->param);
    ss_cont_opts opts = {.from = a->from, .to = a->to,
                         .max_points = a->max_points, .stop = &interrupted,
                         .on_point = print_point, .cb_ctx = &pr};
    ss_cont_result res;
    ss_error err = {0, ""};
    int st = ss_continue_cycles(map, x0, a->from, &opts, &res, &err);
    int stop = res.stop_reason;
    if (c->json)
        cli_write_branch(out.f, &res, stop, err.message);
    ss_cont_result_free(&res);
    int rc = 0;
    if (stop == SS_EINTERRUPT) {
        fprintf(stderr, "stickslip continue: interrupted; %zu points kept\n",
                pr.count);
        rc = 130;
    } else if (stop == SS_NEVER || stop == SS_EMAXITER)
        fprintf(stderr, "stickslip continue: %s\n", err.message);
    else if (st < 0)
        rc = cli_fail(c, &err);
    signal(SIGINT, SIG_DFL);
    if (cli_out_close(&out, rc == 0 || rc == 130) && rc == 0)
        rc = EXIT_FAIL;
    return rc;
}
