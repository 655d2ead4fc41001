/* cmd_map.c: `stickslip map` (the attractor at every point of a
 * two-parameter grid: steady rotation, slip-stick, backspin, other) and
 * `stickslip merge` (join the parts of a sharded map into the table of an
 * unsharded run).
 *
 * Grid order: point k = j nx + i is (x_i, y_j), x varying fastest.  Every
 * point is computed independently of the others (a neighbour's cycle, used
 * by --bistable, is recomputed when the neighbour lies in another shard),
 * so a point's row does not depend on threads or shards, and the rows are
 * written in grid order: the output of a parallel or sharded run is the
 * serial run's, byte for byte.
 *
 * A part (--shard I/N) is self-describing: lines beginning "## " name the
 * grid, the shard and everything the rows depend on, then the column
 * header with a leading "index" column, then its rows.  merge checks that
 * the parts agree on every "## " line but the shard's, that the shards
 * 0..N-1 each occur once and that the rows cover the grid exactly once. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include "cli.h"
#include "stickslip/opmap.h"

enum {
    OPT_X = OPT_FIRST_COMMAND_OPTION, OPT_Y, OPT_BISTABLE, OPT_TEND, OPT_SHARD
};

static const char help[] =
    "usage: stickslip map --x NAME:A:B:N --y NAME:A:B:N [-s NAME=VALUE]...\n"
    "         [--params FILE] [--model piecewise|smooth] [--rule paper|static]\n"
    "         [--ic A,AD,TH,THD] [--bistable] [--t-end T] [--shard I/N]\n"
    "         [-o FILE]\n\n"
    "The attractor reached from the initial state at every point of an N x N\n"
    "grid of two parameters (A to B in N equal steps, x fastest): steady\n"
    "rotation, slip-stick, backspin (a slip- phase in the cycle) or other (no\n"
    "convergence within the horizon).  Piecewise: the cycle by Newton on the\n"
    "return map from the last stick onset of the run; smooth: the quasi-stick\n"
    "phases of the run's last third.  One row per point:\n"
    "  X Y class period stick_duration max_theta_dot bistable_class\n"
    "  bistable_period bistable_stick_duration bistable_max_theta_dot sequence\n"
    "(X and Y named after the parameters; NaN where a number does not apply;\n"
    "for class other, sequence is the reason: a status name and its sentence).\n"
    "--bistable: also the attractor reached from the other kind of start,\n"
    "from near the steady rotation when the first is a cycle, else from the\n"
    "cycle of the first neighbouring grid point (x-1, x+1, y-1, y+1) that has\n"
    "one ('-' when none has).  Points run in parallel (OpenMP) when built\n"
    "with -fopenmp; OMP_NUM_THREADS sets the number of threads.\n\n"
    "Options:\n"
    "      --x NAME:A:B:N     first parameter (columns of the heat map)\n"
    "      --y NAME:A:B:N     second parameter\n"
    "      --bistable         also the second start (coexisting attractors)\n"
    "      --t-end T          horizon of the approach, s (default 300)\n"
    "      --shard I/N        only the points k with k % N == I, as a part\n"
    "                         for `stickslip merge`\n";

static const char merge_help[] =
    "usage: stickslip merge [-o FILE] PART...\n\n"
    "Join the parts written by `stickslip map --shard I/N` (I = 0..N-1, in\n"
    "any order) into the table an unsharded run writes.  The parts must\n"
    "describe the same grid, model and parameters, and together cover every\n"
    "point exactly once.\n";

typedef struct axis {
    const char *name;
    int index;
    double a, b;
    int n;
} axis;

static int parse_axis(cli_common *c, const char *opt, const char *text,
                      axis *ax)
{
    static char buf[2][128];
    int slot = strcmp(opt, "--x") == 0 ? 0 : 1;
    if (strlen(text) >= sizeof buf[0])
        return cli_usage_error(c, "%s '%s': too long", opt, text);
    char *f[4];
    if (cli_split(text, buf[slot], sizeof buf[slot], f, 4))
        return cli_usage_error(c, "%s '%s': expected NAME:A:B:N", opt, text);
    ax->name = f[0];
    ax->index = ss_param_index(f[0]);
    if (ax->index < 0)
        return cli_usage_error(c, "%s '%s': unknown parameter '%s'", opt, text,
                               f[0]);
    double n;
    if (cli_parse_double(f[1], &ax->a) || cli_parse_double(f[2], &ax->b))
        return cli_usage_error(c, "%s '%s': A and B must be numbers", opt,
                               text);
    if (cli_parse_double(f[3], &n) || n < 1 || n > 1e5 || n != floor(n))
        return cli_usage_error(c, "%s '%s': N must be a whole number from 1 "
                                  "to 1e5", opt, text);
    ax->n = (int)n;
    if (ax->n > 1 && ax->a == ax->b)
        return cli_usage_error(c, "%s '%s': A = B with N > 1", opt, text);
    return 0;
}

static double axis_value(const axis *ax, int i)
{
    if (ax->n == 1)
        return ax->a;
    return ax->a + (ax->b - ax->a) * i / (ax->n - 1);
}

/* One more point done; from the first thread, a progress line a second. */
static void map_progress(cli_progress *prog, long *ndone, long ntotal)
{
    long d;
#ifdef _OPENMP
#pragma omp atomic capture
#endif
    d = ++*ndone;
#ifdef _OPENMP
    if (omp_get_thread_num() != 0)
        return;
#endif
    if (cli_progress_due(prog))
        fprintf(stderr, "stickslip map: %ld of %ld points\n", d, ntotal);
}

/* ---- the computation at one point --------------------------------------- */

typedef struct map_job {
    cli_common *c;
    axis x, y;
    ss_opmap_opts o;
    ss_smooth_options so;
    int bistable;
} map_job;

typedef struct map_row {
    ss_opmap_point first, second;
    int have_second;
    int status;                 /* negative: the point failed */
    ss_error err;
} map_row;

static int point_params(const map_job *jb, int i, int j, ss_params *p,
                        ss_error *err)
{
    *p = jb->c->p;
    int st = ss_params_set(p, jb->x.name, axis_value(&jb->x, i), err);
    if (st == SS_OK)
        st = ss_params_set(p, jb->y.name, axis_value(&jb->y, j), err);
    if (st == SS_OK)
        st = ss_params_check(p, err);
    return st;
}

static int classify(const map_job *jb, const ss_params *p, const double x0[4],
                    ss_opmap_point *pt, ss_error *err)
{
    return ss_opmap_classify(p, jb->c->model == MODEL_SMOOTH ? SS_MODEL_SMOOTH
                                                            : SS_MODEL_PIECEWISE,
                             &jb->o, x0, pt,
                             err);
}

static int is_cycle(const ss_opmap_point *pt)
{
    return pt->cls == SS_OPMAP_SLIPSTICK || pt->cls == SS_OPMAP_BACKSPIN;
}

/* A state near the steady rotation: alpha' = theta' = Omega_0, offsets
 * from (1)-(4) with u the steady friction torque, the bit 1 % faster. */
static void near_steady(const map_job *jb, const ss_params *p, double x0[4])
{
    double u = p->W * p->C_f;
    if (jb->c->model == MODEL_SMOOTH) {
        ss_smooth_steady s;
        if (ss_smooth_steady_state(p, &s, NULL) == SS_OK)
            u = s.u;
    }
    double d0 = p->kappa_i > 0 ? -u / p->kappa_i : 0;
    x0[0] = d0;
    x0[1] = p->Omega_0;
    x0[2] = d0 - u / p->k;
    x0[3] = 1.01 * p->Omega_0;
}

/* The second start at point k (pass 2, after every first start of this
 * shard is in rows[]): writes only r->second, r->have_second and, on a
 * failure, r->status and r->err. */
static void compute_second(const map_job *jb, long k, const map_row *rows,
                           const char *own, map_row *r)
{
    int i = (int)(k % jb->x.n), j = (int)(k / jb->x.n);
    ss_params p;
    if (r->status != SS_OK || point_params(jb, i, j, &p, &r->err) != SS_OK)
        return;
    double x0[4];
    if (is_cycle(&r->first)) {
        near_steady(jb, &p, x0);
        r->have_second = 1;
    } else {
        static const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
        for (int q = 0; q < 4 && !r->have_second; q++) {
            int ni = i + di[q], nj = j + dj[q];
            if (ni < 0 || nj < 0 || ni >= jb->x.n || nj >= jb->y.n)
                continue;
            int nk = nj * jb->x.n + ni;
            ss_opmap_point nb;
            if (own[nk] == 2 && rows[nk].status == SS_OK)
                nb = rows[nk].first;
            else {
                ss_params np;
                ss_error e;
                if (point_params(jb, ni, nj, &np, &e) != SS_OK
                    || classify(jb, &np, jb->c->ic, &nb, &e) != SS_OK)
                    continue;
            }
            if (!is_cycle(&nb))
                continue;
            memcpy(x0, nb.start, sizeof x0);
            r->have_second = 1;
        }
    }
    if (r->have_second) {
        ss_error e;
        int st = classify(jb, &p, x0, &r->second, &e);
        if (st != SS_OK) {
            r->err = e;
            r->status = st;
        }
    }
}

/* ---- output ------------------------------------------------------------- */

static void write_header(FILE *f, const map_job *jb, int index_column)
{
    fprintf(f, "#%s%s\t%s\tclass\tperiod\tstick_duration\tmax_theta_dot\t"
               "bistable_class\tbistable_period\tbistable_stick_duration\t"
               "bistable_max_theta_dot\tsequence\n",
            index_column ? "index\t" : "", jb->x.name, jb->y.name);
}

static void write_row(FILE *f, const map_job *jb, int k, const map_row *r,
                      int index_column)
{
    int i = k % jb->x.n, j = k / jb->x.n;
    if (index_column)
        fprintf(f, "%d\t", k);
    cli_tsv_num(f, axis_value(&jb->x, i), 0);
    cli_tsv_num(f, axis_value(&jb->y, j), 0);
    fprintf(f, "%s\t", ss_opmap_class_name(r->first.cls));
    cli_tsv_num(f, r->first.period, 0);
    cli_tsv_num(f, r->first.stick_duration, 0);
    cli_tsv_num(f, r->first.max_theta_dot, 0);
    if (r->have_second) {
        fprintf(f, "%s\t", ss_opmap_class_name(r->second.cls));
        cli_tsv_num(f, r->second.period, 0);
        cli_tsv_num(f, r->second.stick_duration, 0);
        cli_tsv_num(f, r->second.max_theta_dot, 0);
    } else
        fprintf(f, "-\tnan\tnan\tnan\t");
    if (r->first.cls == SS_OPMAP_OTHER) /* the reason, as promised */
        fprintf(f, "%s: %s\n", ss_status_name(r->first.status),
                r->first.status == SS_HORIZON || r->first.status == SS_OK
                    ? "neither a cycle nor the steady rotation reached "
                      "within the horizon (--t-end)"
                    : ss_status_message(r->first.status));
    else
        fprintf(f, "%s\n", r->first.sequence);
}

/* Everything a row depends on, as "## " lines (ss_shard_describe). */
static int write_description(FILE *f, const map_job *jb, int shard,
                             int nshards)
{
    const cli_common *c = jb->c;
    ss_shard_desc d = {jb->x.name, jb->y.name, jb->x.a, jb->x.b, jb->y.a,
                       jb->y.b, jb->x.n, jb->y.n, cli_cycle_model(c)->name,
                       c->rule, jb->o.t_end, jb->bistable,
                       {c->ic[0], c->ic[1], c->ic[2], c->ic[3]}, NULL,
                       jb->so.rtol, jb->so.atol, jb->so.eps_stick, c->p,
                       shard, nshards};
    if (c->model == MODEL_SMOOTH) /* (its integrator's settings) */
        d.stepper = jb->so.stepper ? jb->so.stepper
                                   : SS_SMOOTH_DEFAULT_STEPPER;
    char *text = ss_shard_describe(&d);
    if (!text)
        return -1;
    fputs(text, f);
    free(text);
    return 0;
}

/* ---- map ---------------------------------------------------------------- */

typedef struct map_opts {
    map_job *jb;
    int have_x, have_y, shard, nshards;
} map_opts;

static int map_option(cli_common *c, int opt, const char *arg, void *ctx)
{
    map_opts *o = ctx;
    char tail;
    switch (opt) {
    case OPT_X:
        if (parse_axis(c, "--x", arg, &o->jb->x))
            return EXIT_USAGE;
        o->have_x = 1;
        return 0;
    case OPT_Y:
        if (parse_axis(c, "--y", arg, &o->jb->y))
            return EXIT_USAGE;
        o->have_y = 1;
        return 0;
    case OPT_BISTABLE:
        o->jb->bistable = 1;
        return 0;
    case OPT_TEND:
        return cli_parse_seconds(c, "--t-end", arg, 0, &o->jb->o.t_end);
    case OPT_SHARD:
        if (sscanf(arg, "%d/%d%c", &o->shard, &o->nshards, &tail) != 2
            || o->nshards < 1 || o->shard < 0 || o->shard >= o->nshards)
            return cli_usage_error(c, "--shard '%s': expected I/N with 0 <= "
                                      "I < N", arg);
        return 0;
    }
    return 1;
}

int cmd_map(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_SMOOTH_LONGOPTS,
        {"x", required_argument, NULL, OPT_X},
        {"y", required_argument, NULL, OPT_Y},
        {"bistable", no_argument, NULL, OPT_BISTABLE},
        {"t-end", required_argument, NULL, OPT_TEND},
        {"shard", required_argument, NULL, OPT_SHARD},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "map");
    map_job jb;
    memset(&jb, 0, sizeof jb);
    jb.c = &c;
    ss_opmap_opts_default(&jb.o);
    map_opts mo = {&jb, 0, 0, 0, 0};
    int r = cli_parse(&c, argc, argv, longopts, help,
                      CLI_SMOOTH | CLI_NO_STATS, map_option, &mo);
    if (r >= 0)
        return r;
    int have_x = mo.have_x, have_y = mo.have_y, shard = mo.shard,
        nshards = mo.nshards;
    if (!have_x || !have_y)
        return cli_usage_error(&c, "--x and --y are required");
    if (jb.x.index == jb.y.index)
        return cli_usage_error(&c, "--x and --y name the same parameter");
    if (c.json)
        return cli_usage_error(&c, "--json is not supported by map");
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    if (c.smooth_opts_given && c.model != MODEL_SMOOTH)
        return cli_usage_error(&c, "--stepper, --rtol, --atol and "
                                  "--eps-stick need --model smooth");
    long npoints = (long)jb.x.n * jb.y.n;
    if (npoints > 10000000L)
        return cli_usage_error(&c, "%ld grid points is too many (at most "
                                  "1e7)", npoints);
    /* every grid point's parameters must be valid: refuse before computing */
    for (int j = 0; j < jb.y.n; j += jb.y.n > 1 ? jb.y.n - 1 : 1)
        for (int i = 0; i < jb.x.n; i += jb.x.n > 1 ? jb.x.n - 1 : 1) {
            ss_params p;
            ss_error e;
            if (point_params(&jb, i, j, &p, &e) != SS_OK)
                return cli_usage_error(&c, "grid point (%s = %g, %s = %g): "
                                           "%s", jb.x.name,
                                       axis_value(&jb.x, i), jb.y.name,
                                       axis_value(&jb.y, j), e.message);
        }
    jb.o.rule = c.rule;
    cli_smooth_options_from(&c, &jb.so);
    jb.so.stop = &cli_interrupted; /* SIGINT ends a long smooth point too */
    jb.o.smooth = &jb.so;

    map_row *rows = calloc((size_t)npoints, sizeof *rows);
    char *own = calloc((size_t)npoints, 1);   /* 1 mine, 2 mine and done */
    if (!rows || !own) {
        free(rows);
        free(own);
        ss_error e;
        ss_error_set(&e, SS_ENOMEM, "%ld grid points", npoints);
        return cli_fail(&c, &e);
    }
    int n = nshards ? nshards : 1;
    long nmine = 0;
    for (long k = shard; k < npoints; k += n) {
        own[k] = 1;
        nmine++;
    }
    /* SIGINT: the points not yet begun are skipped, a smooth one running
     * stops (SS_EINTERRUPT); a progress line a second from one thread. */
    cli_sigint sig;
    cli_sigint_begin(&sig);
    cli_progress prog;
    cli_progress_init(&prog);
    long ndone = 0, ntotal = jb.bistable ? 2 * nmine : nmine;
    /* Pass 1: the first start at my points; pass 2: the second start,
     * which may use the neighbours' first results. */
    long m;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic)
#endif
    for (m = 0; m < nmine; m++) {
        long k = shard + m * n;
        int i = (int)(k % jb.x.n), j = (int)(k / jb.x.n);
        ss_params p;
        map_row *r = &rows[k];
        if (cli_interrupted) {
            r->status = ss_error_set(&r->err, SS_EINTERRUPT, "interrupted "
                                     "before this point");
            continue;
        }
        r->status = point_params(&jb, i, j, &p, &r->err);
        if (r->status == SS_OK)
            r->status = classify(&jb, &p, c.ic, &r->first, &r->err);
        map_progress(&prog, &ndone, ntotal);
    }
    for (long k = shard; k < npoints; k += n)
        own[k] = 2;
    if (jb.bistable) {
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic)
#endif
        for (m = 0; m < nmine; m++) {
            long k = shard + m * n;
            if (cli_interrupted)
                continue;
            compute_second(&jb, k, rows, own, &rows[k]);
            map_progress(&prog, &ndone, ntotal);
        }
    }
    cli_sigint_end(&sig);

    int rc = 0;
    if (cli_interrupted) {
        ss_error e;
        ss_error_set(&e, SS_EINTERRUPT, "interrupted after %ld of %ld grid "
                     "points: no table written", ndone, ntotal);
        cli_fail(&c, &e);
        rc = EXIT_INTERRUPT;
    }
    for (long k = 0; k < npoints && !rc; k++)
        if (own[k] && rows[k].status < 0) {
            int i = (int)(k % jb.x.n), j = (int)(k / jb.x.n);
            fprintf(stderr, "stickslip map: at %s = %.17g, %s = %.17g:\n",
                    jb.x.name, axis_value(&jb.x, i), jb.y.name,
                    axis_value(&jb.y, j));
            rc = cli_fail(&c, &rows[k].err);
        }
    cli_out o;
    if (!rc && cli_out_open(&o, &c))
        rc = EXIT_USAGE;
    else if (!rc) {
        int ok = !nshards || write_description(o.f, &jb, shard, nshards) == 0;
        write_header(o.f, &jb, nshards > 0);
        for (long k = shard; k < npoints; k += n)
            write_row(o.f, &jb, (int)k, &rows[k], nshards > 0);
        ok = ok && !ferror(o.f);
        if (cli_out_close(&o, ok) || !ok) {
            ss_error e;
            ss_error_set(&e, SS_EIO, "writing the map failed");
            rc = cli_fail(&c, &e);
        }
    }
    free(rows);
    free(own);
    return rc;
}

/* ---- merge (ss_shard_read, ss_shard_merge) ----------------------------- */

int cmd_merge(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},
        {"help", no_argument, NULL, OPT_HELP},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "merge");
    int opt;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "o:", longopts, NULL)) != -1) {
        if (opt == OPT_HELP) {
            printf("%s", merge_help);
            return 0;
        }
        if (opt == 'o')
            c.output = optarg;
        else
            return cli_bad_option(&c, argv);
    }
    int nparts = argc - optind;
    if (nparts < 1)
        return cli_usage_error(&c, "no parts given");
    ss_shard_part *parts = calloc((size_t)nparts, sizeof *parts);
    if (!parts)
        return cli_usage_error(&c, "out of memory");
    ss_error e = {0, ""};
    int rc = 0, nread = 0;
    for (int i = 0; i < nparts && !rc; i++, nread++)
        if (ss_shard_read(argv[optind + i], &parts[i], &e) != SS_OK)
            rc = EXIT_USAGE;
    if (rc)
        nread++;        /* free the half-read one too */
    long npoints = 0;
    char **table = NULL;
    if (!rc && ss_shard_merge(parts, (const char *const *)argv + optind,
                              nparts, &table, &npoints, &e) != SS_OK)
        rc = EXIT_USAGE;
    const char *msg = e.message;
    if (rc)
        cli_usage_error(&c, "%s", msg);
    else {
        cli_out o;
        if (cli_out_open(&o, &c))
            rc = EXIT_USAGE;
        else {
            fputs(parts[0].header, o.f);
            for (long k = 0; k < npoints; k++)
                fputs(table[k], o.f);
            int ok = !ferror(o.f);
            if (cli_out_close(&o, ok) || !ok) {
                ss_error_set(&e, SS_EIO, "writing the merged map failed");
                rc = cli_fail(&c, &e);
            }
        }
    }
    for (int i = 0; i < nread && i < nparts; i++)
        ss_shard_part_free(&parts[i]);
    free(parts);
    free(table);
    return rc;
}
