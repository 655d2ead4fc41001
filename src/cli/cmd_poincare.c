/* cmd_poincare.c: `stickslip poincare`: successive returns to the section
 * theta_dot = 0 at stick onset, with the stick durations tau_n. */
#include <math.h>
#include <stdlib.h>
#include "cli.h"

enum { OPT_RETURNS = OPT_FIRST_COMMAND_OPTION };

static const char help[] =
    "usage: stickslip poincare [-s NAME=VALUE]... [--params FILE]\n"
    "         [--ic A,AD,TH,THD] [--rule paper|static] [--returns N] [--json]\n\n"
    "From the initial state, the first N (default 50) returns to the section\n"
    "theta_dot = 0 at stick onset.  One row per return: n, its time t, the\n"
    "duration tau of the stick that begins there, and the section state\n"
    "(alpha - Omega_0 t, alpha_dot, theta - Omega_0 t).  Stops early, with a\n"
    "note on stderr, when the motion settles into steady rotation.\n\n"
    "Options:\n"
    "      --returns N        number of returns (default 50)\n";

void cli_poincare_row(FILE *f, yajl_gen g, const double row[6])
{
    static const char *const keys[6] = {"n", "t", "tau", "alpha_dev",
                                         "alpha_dot", "theta_dev"};
    if (!row) {
        for (int i = 0; i < 6; i++)
            fprintf(f, "%s%s%c", i ? "" : "#", keys[i], i == 5 ? '\n' : '\t');
        return;
    }
    if (g) {
        yajl_gen_map_open(g);
        for (int i = 0; i < 6; i++) {
            cli_json_key(g, keys[i]);
            cli_json_num(g, row[i]);
        }
        yajl_gen_map_close(g);
    } else
        for (int i = 0; i < 6; i++)
            cli_tsv_num(f, row[i], i == 5);
}

static int poincare_option(cli_common *c, int opt, const char *arg,
                           void *ctx)
{
    if (opt != OPT_RETURNS)
        return 1;
    return cli_parse_count(c, "--returns", arg, 1, 1e7, ctx);
}

int cmd_poincare(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_SMOOTH_LONGOPTS,
        {"returns", required_argument, NULL, OPT_RETURNS},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "poincare");
    double nret = 50;
    int r = cli_parse(&c, argc, argv, longopts, help,
                      CLI_SMOOTH | CLI_NO_STATS, poincare_option, &nret);
    if (r >= 0)
        return r;
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    if (c.smooth_opts_given && c.model != MODEL_SMOOTH)
        return cli_usage_error(&c, "--stepper, --rtol, --atol and "
                                  "--eps-stick need --model smooth");
    if (c.model == MODEL_SMOOTH)
        return cli_smooth_poincare(&c, (long)nret);

    ss_error err;
    ss_piecewise *pw = ss_piecewise_alloc(&c.p, c.rule, &err);
    if (!pw)
        return cli_fail(&c, &err);
    cli_out o;
    if (cli_out_open(&o, &c)) {
        ss_piecewise_free(pw);
        return EXIT_USAGE;
    }
    yajl_gen g = NULL;
    if (c.json) {
        g = cli_json_open(o.f);
        yajl_gen_map_open(g);
        cli_json_key(g, "returns");
        yajl_gen_array_open(g);
    } else
        cli_poincare_row(o.f, NULL, NULL); /* the header */

    /* first stick onset from the initial state */
    int st = ss_piecewise_reset(pw, 0, c.ic, &err);
    double xs[3] = {0, 0, 0}, t = 0;
    const double horizon = 1e4;
    while (st == SS_OK) {
        ss_event ev;
        st = ss_piecewise_find_event(pw, t + horizon, &ev, &err);
        if (st != SS_OK)
            break;
        if (ev.to == SS_STICK && ev.from != SS_STICK) {
            ss_section_from_state(&c.p, ev.t, ev.x, xs);
            t = ev.t;
            break;
        }
        t = ev.t;
        st = ss_piecewise_apply(pw, &ev, &err);
    }
    long n = 0;
    int settled = st == SS_NEVER || st == SS_HORIZON;
    while (st == SS_OK && n < (long)nret) {
        ss_return r;
        st = ss_return_map(pw, xs, horizon, &r, NULL, &err);
        if (st == SS_NEVER || st == SS_HORIZON) {
            settled = 1;
            break;
        }
        if (st != SS_OK)
            break;
        double row[6] = {(double)n, t, r.tau, xs[0], xs[1], xs[2]};
        cli_poincare_row(o.f, g, row);
        t += r.period;
        for (int i = 0; i < 3; i++)
            xs[i] = r.x[i];
        n++;
    }
    if (settled) {
        fprintf(stderr, "stickslip poincare: after %ld returns the motion "
                        "reaches no further stick (steady rotation)\n", n);
        st = SS_OK;
    }
    if (g) {
        yajl_gen_array_close(g);
        yajl_gen_map_close(g);
        cli_json_close(g);
        fputc('\n', o.f);
    }
    ss_piecewise_free(pw);
    int rc = st == SS_OK ? 0 : cli_fail(&c, &err);
    cli_out_close(&o, st == SS_OK);
    return rc;
}
