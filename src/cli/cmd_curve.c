/* cmd_curve.c: `stickslip curve`: two-parameter continuation of a fold,
 * grazing or Hopf curve (curve2.h). */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

static const char help[] =
    "usage: stickslip curve fold|grazing|hopf --x NAME:A:B --y NAME:A:B\n"
    "         [--nth K] [--max-points N] [-s NAME=VALUE]... [--params FILE]\n"
    "         [--ic ...] [--model piecewise|smooth] [--rule paper|static]\n"
    "         [--json]\n\n"
    "Two-parameter continuation of a curve of special points: fold (a\n"
    "cycle with multiplier 1), grazing (the piecewise cycle's slip comes\n"
    "to rest tangentially: the end of its branch, the edge of slip-stick\n"
    "existence) or hopf (smooth model: the steady rotation's Hopf point).\n"
    "The start: with the y parameter at its value (-s, --params), the\n"
    "cycle reached from --ic at x = A is continued in x toward B and the\n"
    "K-th special point of the kind (default 0, the first) is taken; hopf:\n"
    "the K-th sign change of the leading eigenvalue's real part.  The\n"
    "curve is then followed both ways until it leaves the box [A,B]x[A,B]\n"
    "or ends.  Rows: x y period residual branch x1 x2 x3 (branch -1, 0:\n"
    "the start, +1; x1..x3 the cycle's section state).  JSON:\n"
    "{\"points\":[...], \"stop\":[...]}.\n\n"
    "Options:\n"
    "      --x NAME:A:B       first parameter and its range\n"
    "      --y NAME:A:B       second parameter and its range\n"
    "      --nth K            take the K-th special point of the start row\n"
    "      --max-points N     points per direction (default 200)\n";

enum { OPT_X = OPT_FIRST_COMMAND_OPTION, OPT_Y, OPT_NTH, OPT_MAXPTS };

typedef struct range {
    char name[32];
    double a, b;
} range;

static int parse_range(cli_common *c, const char *opt, const char *text,
                       range *r)
{
    char buf[128], *f[3];
    if (cli_split(text, buf, sizeof buf, f, 3) || !*f[0]
        || strlen(f[0]) >= sizeof r->name)
        return cli_usage_error(c, "%s '%s': expected NAME:A:B", opt, text);
    if (ss_param_index(f[0]) < 0)
        return cli_usage_error(c, "%s: unknown parameter '%s'", opt, f[0]);
    if (cli_parse_double(f[1], &r->a) || cli_parse_double(f[2], &r->b)
        || !(r->a < r->b))
        return cli_usage_error(c, "%s '%s': expected NAME:A:B with A < B",
                               opt, text);
    strcpy(r->name, f[0]);
    return 0;
}

/* A progress line a second (stderr) once the run has taken one. */
typedef struct curve_progress {
    const char *xname, *yname;
    size_t count;
    cli_progress pr;
} curve_progress;

static int curve_point(const ss_curve_point *q, void *ctx)
{
    curve_progress *p = ctx;
    p->count++;
    if (cli_progress_due(&p->pr))
        fprintf(stderr, "stickslip curve: %zu points, at %s = %.9g, %s = "
                        "%.9g (direction %+d; Ctrl-C stops, keeping "
                        "them)\n", p->count, p->xname, q->mu1, p->yname,
                q->mu2, q->branch);
    return 0;
}

void cli_write_curve(FILE *f, const char *xname, const char *yname,
                     const ss_curve_result *r)
{
    fprintf(f, "#%s\t%s\tperiod\tresidual\tbranch\tx1\tx2\tx3\n", xname,
            yname);
    for (size_t i = 0; i < r->npoints; i++) {
        const ss_curve_point *q = &r->points[i];
        double row[8] = {q->mu1, q->mu2, q->period, q->residual, q->branch,
                         q->x[0], q->x[1], q->x[2]};
        for (int j = 0; j < 8; j++)
            cli_tsv_num(f, row[j], j == 7);
    }
}

static void write_json(FILE *f, const ss_curve_result *r)
{
    yajl_gen g = cli_json_open(f);
    yajl_gen_map_open(g);
    cli_json_key(g, "points");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < r->npoints; i++) {
        const ss_curve_point *q = &r->points[i];
        yajl_gen_map_open(g);
        cli_json_key(g, "x");
        cli_json_num(g, q->mu1);
        cli_json_key(g, "y");
        cli_json_num(g, q->mu2);
        cli_json_key(g, "period");
        cli_json_num(g, q->period);
        cli_json_key(g, "residual");
        cli_json_num(g, q->residual);
        cli_json_key(g, "branch");
        yajl_gen_integer(g, q->branch);
        cli_json_key(g, "state");
        yajl_gen_array_open(g);
        for (int j = 0; j < 3; j++)
            cli_json_num(g, q->x[j]);
        yajl_gen_array_close(g);
        yajl_gen_map_close(g);
    }
    yajl_gen_array_close(g);
    cli_json_key(g, "stop");
    yajl_gen_array_open(g);
    for (int d = 0; d < 2; d++)
        cli_json_str(g, ss_status_name(r->stop_reason[d]));
    yajl_gen_array_close(g);
    yajl_gen_map_close(g);
    cli_json_close(g);
    fputc('\n', f);
}

typedef struct curve_args {
    range x, y;
    int have_x, have_y;
    double nth, maxpts;
} curve_args;

static int curve_option(cli_common *c, int opt, const char *arg, void *ctx)
{
    curve_args *a = ctx;
    switch (opt) {
    case OPT_X:
        if (parse_range(c, "--x", arg, &a->x))
            return EXIT_USAGE;
        a->have_x = 1;
        return 0;
    case OPT_Y:
        if (parse_range(c, "--y", arg, &a->y))
            return EXIT_USAGE;
        a->have_y = 1;
        return 0;
    case OPT_NTH:
        return cli_parse_count(c, "--nth", arg, 0, 1e5, &a->nth);
    case OPT_MAXPTS:
        return cli_parse_count(c, "--max-points", arg, 1, 1e6, &a->maxpts);
    }
    return 1;
}

int cmd_curve(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"x", required_argument, NULL, OPT_X},
        {"y", required_argument, NULL, OPT_Y},
        {"nth", required_argument, NULL, OPT_NTH},
        {"max-points", required_argument, NULL, OPT_MAXPTS},
        CLI_COMMON_LONGOPTS, {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "curve");
    curve_args ca = {{"", 0, 0}, {"", 0, 0}, 0, 0, 0, 200};
    int pr = cli_parse(&c, argc, argv, longopts, help, CLI_OPERANDS,
                       curve_option, &ca);
    if (pr >= 0)
        return pr;
    range x = ca.x, y = ca.y;
    int have_x = ca.have_x, have_y = ca.have_y, nth = (int)ca.nth,
        maxpts = (int)ca.maxpts;
    if (optind >= argc)
        return cli_usage_error(&c, "missing the curve's kind (fold, "
                               "grazing, hopf)");
    ss_curve_kind kind;
    if (ss_curve_kind_parse(argv[optind], &kind) != SS_OK)
        return cli_usage_error(&c, "unknown curve kind '%s' (fold, grazing, "
                               "hopf)", argv[optind]);
    if (optind + 1 < argc)
        return cli_usage_error(&c, "unexpected argument '%s'",
                               argv[optind + 1]);
    if (!have_x || !have_y)
        return cli_usage_error(&c, "--x and --y are required");
    if (strcmp(x.name, y.name) == 0)
        return cli_usage_error(&c, "--x and --y name the same parameter");
    const ss_cycle_model *m = cli_cycle_model(&c);
    ss_model model = m == ss_cycle_piecewise ? SS_MODEL_PIECEWISE
                                             : SS_MODEL_SMOOTH;
    if (kind == SS_CURVE_HOPF && !m->equilibrium_sweep)
        return cli_usage_error(&c, "hopf needs --model smooth (the piecewise "
                               "steady rotation is always stable)");
    if (kind == SS_CURVE_GRAZING && !m->exact)
        return cli_usage_error(&c, "grazing is the piecewise model's");
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    /* the start's row is -s's (or the default) value of y: outside the
     * box the curve would start, and stay, outside it */
    double y0;
    ss_params_get(&c.p, y.name, &y0, NULL);
    if (!(y0 >= y.a && y0 <= y.b))
        return cli_usage_error(&c, "the start's row %s = %.17g (-s, --params "
                               "or the default) lies outside --y %s:%g:%g: "
                               "give -s %s=VALUE inside", y.name, y0, y.name,
                               y.a, y.b, y.name);

    ss_error err = {0, ""};
    double mu, xs[3], start[4];
    memcpy(start, c.ic, sizeof start);
    if (kind != SS_CURVE_HOPF) {
        ss_params q = c.p;
        ss_opmap_point pt;
        ss_opmap_opts oo;
        ss_opmap_opts_default(&oo);
        oo.rule = c.rule;
        int st = ss_params_set(&q, x.name, x.a, &err);
        if (st == SS_OK)
            st = ss_opmap_classify(&q, model, &oo, c.ic, &pt, &err);
        if (st != SS_OK)
            return cli_fail(&c, &err);
        if (pt.cls != SS_OPMAP_SLIPSTICK && pt.cls != SS_OPMAP_BACKSPIN) {
            ss_error_set(&err, SS_NEVER, "no slip-stick cycle is reached "
                         "from the initial state at %s = %g (%s)", x.name,
                         x.a, ss_opmap_class_name(pt.cls));
            return cli_fail(&c, &err);
        }
        memcpy(start, pt.start, sizeof start);
    }
    /* SIGINT: the start's search (bounded: 600 points) is not stopped
     * inside, but its end is a stop; the curve stops at its next point */
    cli_sigint sig;
    cli_sigint_begin(&sig);
    if (ss_curve_start(&c.p, model, c.rule, kind, x.name, x.a, x.b, start,
                       nth, &mu, xs, &err) != SS_OK) {
        cli_sigint_end(&sig);
        return cli_fail(&c, &err);
    }
    curve_progress prog = {x.name, y.name, 0, {0, 0}};
    cli_progress_init(&prog.pr);
    ss_curve_opts o = {{x.a, x.b, y.a, y.b}, maxpts, 0, 0, &cli_interrupted,
                       curve_point, &prog};
    ss_curve_result r;
    int st = ss_curve_continue(&c.p, model, c.rule, kind, x.name, y.name,
                               mu, xs, &o, &r, &err);
    cli_sigint_end(&sig);
    if (st != SS_OK && st != SS_EINTERRUPT) {
        ss_curve_result_free(&r);
        return cli_fail(&c, &err);
    }
    int rc = 0;
    if (st == SS_EINTERRUPT) {
        fprintf(stderr, "stickslip curve: interrupted; %zu points kept\n",
                r.npoints);
        rc = 130;
    } else
        for (int d = 0; d < 2; d++)
            if (r.stop_reason[d] != SS_OK)
                fprintf(stderr, "stickslip curve: the %s direction ended "
                        "inside the box: %s\n", d ? "+1" : "-1",
                        r.stop_reason[d] == SS_HORIZON
                            ? "--max-points reached"
                            : ss_status_name(r.stop_reason[d]));
    cli_out out;
    if (cli_out_open(&out, &c)) {
        ss_curve_result_free(&r);
        return EXIT_USAGE;
    }
    if (c.json)
        write_json(out.f, &r);
    else
        cli_write_curve(out.f, x.name, y.name, &r);
    ss_curve_result_free(&r);
    return cli_out_close(&out, 1) ? EXIT_FAIL : rc;
}
