/* cmd_poincare.c: `stickslip poincare`: successive returns to the section
 * of the model (theta_dot = 0 at stick onset in the piecewise model),
 * with the stick durations tau_n: the model's returns (cycle_model.h). */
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

typedef struct poincare_ctx {
    FILE *f;
    yajl_gen g;
    long nret;
    cli_progress pr;
} poincare_ctx;

static int poincare_return(long n, double t, double tau, const double xs[3],
                           void *ctx)
{
    poincare_ctx *pc = ctx;
    double row[6] = {(double)n, t, tau, xs[0], xs[1], xs[2]};
    cli_poincare_row(pc->f, pc->g, row);
    if (cli_progress_due(&pc->pr)) /* a line a second, from the first */
        fprintf(stderr, "stickslip poincare: %ld of %ld returns, at t = "
                        "%.6g s (Ctrl-C stops)\n", n + 1, pc->nret, t);
    return 0;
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
    const ss_cycle_model *m = cli_cycle_model(&c);
    ss_cycle_model_opts mo;
    cli_cycle_opts(&c, &mo);
    cli_out o;
    if (cli_out_open(&o, &c))
        return EXIT_USAGE;
    yajl_gen g = NULL;
    if (c.json) {
        g = cli_json_open(o.f);
        yajl_gen_map_open(g);
        cli_json_key(g, "returns");
        yajl_gen_array_open(g);
    } else
        cli_poincare_row(o.f, NULL, NULL); /* the header */
    poincare_ctx pc = {o.f, g, (long)nret, {0, 0}};
    cli_progress_init(&pc.pr);
    long n = 0;
    ss_error err = {0, ""};
    cli_sigint sig;
    cli_sigint_begin(&sig);
    int st = m->returns(&c.p, &mo, c.ic, (long)nret, poincare_return, &pc,
                        &n, &err);
    cli_sigint_end(&sig);
    if (st == SS_NEVER) {
        fprintf(stderr, "stickslip poincare: after %ld returns %s\n", n,
                m->settled);
        st = SS_OK;
    }
    if (g) {
        yajl_gen_array_close(g);
        yajl_gen_map_close(g);
        cli_json_close(g);
        fputc('\n', o.f);
    }
    int rc = st == SS_OK ? 0 : cli_fail(&c, &err);
    cli_out_close(&o, st == SS_OK);
    return rc;
}
