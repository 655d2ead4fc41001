/* cmd_continue.c: `stickslip continue`: a branch of limit cycles (or, for
 * the smooth model, of steady rotations) followed in one parameter through
 * folds, with its special points.
 *
 * Rows are written (and flushed) as the points are computed, so that the
 * output of a run that was stopped (SIGINT: the points so far are kept) or
 * killed (stdout to a file) can be resumed: `--resume FILE` reads such a
 * table, drops what follows its last regular point (a torn last line,
 * special points whose regular point never came), and continues the
 * branch from that point, appending to FILE (or, with -o OUT, writing the
 * kept rows and the new ones to OUT atomically).  The trailing columns
 * x1..xn, the cycle's section state, are what make this possible.
 *
 * The branch is not resumed from its last regular point b but from the one
 * before, a, with the very step that led from a to b: the library then
 * recomputes b (not printed again), and adapts its step from there exactly
 * as the uninterrupted run did, so that the steps fall where they fell
 * (special points, and the end of a branch at an existence boundary,
 * depend on them).  That step is h = T_a . (Z_b - Z_a) in the library's
 * scaled unknowns Z = (x, mu / sigma): a step corrects on the hyperplane
 * through the prediction Z_a + h T_a orthogonal to T_a.  T_a, the unit
 * tangent at a, is read off a probe: a continuation started at a whose
 * first map evaluation after the start point is the prediction (the probe
 * stops there).  The sign of h gives the direction of travel at a, so a
 * resume past a fold goes on away from it. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"

enum {
    OPT_PARAM = OPT_FIRST_COMMAND_OPTION, OPT_FROM, OPT_TO, OPT_BRANCH,
    OPT_START, OPT_MAXPTS, OPT_SKIP, OPT_RESUME
};

static const char help[] =
    "usage: stickslip continue [-s NAME=VALUE]... [--params FILE] [--ic ...]\n"
    "         [--model piecewise|smooth] [--rule paper|static] --param NAME\n"
    "         --from A --to B [--branch cycle|equilibrium]\n"
    "         [--start attractor|hopf] [--max-points N] [--json]\n"
    "         [--resume FILE]\n\n"
    "Pseudo-arclength continuation in NAME.  The branch starts on the\n"
    "attracting cycle at NAME = A (reached from the initial state after\n"
    "--skip stick onsets; smooth model: or at the first Hopf point on\n"
    "[A, B]), heads for B, follows folds, and stops on reaching an end of\n"
    "[A, B] (landing on it), after N points (default 200; smooth model\n"
    "20000, a guard), where the branch ends, or on SIGINT (the points\n"
    "computed are kept).  Smooth model: the cycles by orthogonal\n"
    "collocation (see below; --method shooting: the section map).  Rows: param period stick_duration max_theta_dot\n"
    "max_abs_multiplier stable label x1 x2 x3; special points are rows with\n"
    "a label (fold, period-doubling, torus, sequence-change, grazing, hopf),\n"
    "'-' otherwise; x1..x3 is the cycle's section state (alpha - Omega_0 t,\n"
    "alpha_dot, theta - Omega_0 t), from which --resume goes on.  JSON:\n"
    "{\"points\":[...], \"special\":[...]}.\n\nOptions:\n"
    "      --param NAME       the parameter continued\n"
    "      --from A, --to B   the parameter interval and direction\n"
    "      --branch cycle|equilibrium   (equilibrium: smooth model only)\n"
    "      --start attractor|hopf       (hopf: smooth model only)\n"
    "      --max-points N     regular points at most (default 200; smooth\n"
    "                         model 20000)\n"
    "      --skip N           transient stick onsets before the first cycle\n"
    "      --resume FILE      go on with the branch in FILE, the table of an\n"
    "                         interrupted run of the same command, appending\n"
    "                         to FILE (or writing all to -o OUT)\n";

static volatile sig_atomic_t interrupted;
static void on_sigint(int sig)
{
    (void)sig;
    interrupted = 1;
}

typedef struct printer {
    FILE *f;
    int json;
    double start, last;     /* monotonic seconds: the run's start, the
                             * last progress line */
    size_t count;
    int n;                  /* section dimension: columns x1..xn */
    int skip;               /* regular points not to print, with the
                             * special ones before them (a resume's) */
    const double *again;    /* the last of them as the file has it
                             * (param, x1..xn), to compare */
} printer;

static int print_point(const ss_cont_point *p, void *ctx)
{
    printer *pr = ctx;
    if (pr->skip > 0) {
        if (!p->label && --pr->skip == 0 && pr->again) {
            double d = fabs(p->param - pr->again[0])
                       / fmax(1.0, fabs(pr->again[0]));
            for (int i = 0; i < pr->n; i++)
                d = fmax(d, fabs(p->x[i] - pr->again[1 + i])
                                / fmax(1.0, fabs(pr->again[1 + i])));
            if (!(d <= 1e-6))
                fprintf(stderr, "stickslip continue: note: the resumed "
                                "branch recomputes the file's last point "
                                "%.3g (relative) away from it\n", d);
        }
        return 0;
    }
    pr->count++;
    if (!pr->json) {
        double v[5] = {p->param, p->period, p->stick_duration,
                       p->max_theta_dot, p->max_abs_multiplier};
        for (int i = 0; i < 5; i++)
            cli_tsv_num(pr->f, v[i], 0);
        fprintf(pr->f, "%d\t%s%c", p->stable, p->label ? p->label : "-",
                pr->n ? '\t' : '\n');
        for (int i = 0; i < pr->n; i++)
            cli_tsv_num(pr->f, p->x[i], i == pr->n - 1);
        fflush(pr->f);
    }
    /* a progress line a second at most, once the run has taken one */
    double now = cli_seconds();
    if (now - pr->start >= 1 && now - pr->last >= 1) {
        fprintf(stderr, "stickslip continue: %zu points, at %.9g\n",
                pr->count, p->param);
        pr->last = now;
    }
    return 0;
}

/* The note where --max-points ends the branch (diagnostics, stderr): where
 * its last point is within 1e-4 of a tangency that the exact monitors
 * watch, a grazing is near (a branch that creeps toward a tangent release
 * with its multipliers in the hundreds, 1e-7 in mu a step). */
static void note_max_points(const ss_cont_point *q, size_t count)
{
    fprintf(stderr, "stickslip continue: --max-points reached after %zu "
                    "points, the last at %.17g\n", count, q->param);
    if (q->min_release_margin > 0 && q->min_release_margin < 1e-4)
        fprintf(stderr, "stickslip continue: note: there a stick's release "
                        "is within %.3g W S_f of tangent (largest multiplier "
                        "%.3g): a grazing is near\n", q->min_release_margin,
                q->max_abs_multiplier);
    else if (q->min_end_slope > 0 && q->min_end_slope < 1e-4)
        fprintf(stderr, "stickslip continue: note: there a slip's end is "
                        "within %.3g W S_f of tangent to theta_dot = 0: a "
                        "grazing is near\n", q->min_end_slope);
}

static void json_point(yajl_gen g, const ss_cont_point *p, int special,
                       const char *key5)
{
    yajl_gen_map_open(g);
    if (special) {
        cli_json_key(g, "type");
        cli_json_str(g, p->label);
    }
    const char *const keys[5] = {"param", "period", "stick_duration",
                                  "max_theta_dot", key5};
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
    cli_write_branch_keyed(f, res, stop_status, stop_message,
                           "max_abs_multiplier");
}

void cli_write_branch_keyed(FILE *f, const ss_cont_result *res,
                            int stop_status, const char *stop_message,
                            const char *key5)
{
    yajl_gen g = cli_json_open(f);
    yajl_gen_map_open(g);
    cli_json_key(g, "points");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < res->npoints; i++)
        json_point(g, &res->points[i], 0, key5);
    yajl_gen_array_close(g);
    cli_json_key(g, "special");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < res->npoints; i++)
        if (res->points[i].label)
            json_point(g, &res->points[i], 1, key5);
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

/* ---- --resume ---------------------------------------------------------- */

/* What --resume FILE gives: the rows to keep (bytes [0, keep)), the branch's
 * start (first row) and its last two regular points. */
typedef struct resume_state {
    const char *path;
    int loaded;
    long keep;                /* bytes kept: up to the last regular row */
    int regular;              /* regular rows kept */
    int n;                    /* section dimension */
    double first_param, first_period, first_x[SS_CONT_NMAX];
    double mu, x[SS_CONT_NMAX];           /* the last regular point, b */
    double mu2, x2[SS_CONT_NMAX];         /* the regular point before, a */
    int have_prev_regular;
} resume_state;

static resume_state resume;

/* Split a line (modified) at tabs; returns the number of fields. */
static int split_tabs(char *line, char **field, int max)
{
    int k = 0;
    for (char *s = line;; s++) {
        if (k < max)
            field[k] = s;
        k++;
        s += strcspn(s, "\t");
        if (*s == '\0')
            return k;
        *s = '\0';
    }
}

static int number(const char *text, double *v)
{
    return cli_parse_double(text, v);
}

/* Read and check the table of a previous run (see the file's comment). */
static int resume_load(const cli_common *c, const cli_continue_args *a,
                       int n)
{
    static const char *const cols[] = {"period", "stick_duration",
                                       "max_theta_dot", "max_abs_multiplier",
                                       "stable", "label"};
    const char *path = resume.path;
    FILE *f = fopen(path, "r");
    if (!f)
        return cli_usage_error(c, "--resume %s: cannot open: %s", path,
                               strerror(errno));
    char *line = NULL;
    size_t cap = 0;
    ssize_t got;
    char *field[7 + SS_CONT_NMAX + 1];
    long lineno = 0, pos = 0;
    int r = 0, rows = 0;
    resume.n = n;
    resume.regular = 0;
    resume.have_prev_regular = 0;
    while (r == 0 && (got = getline(&line, &cap, f)) > 0) {
        size_t len = (size_t)got;
        lineno++;
        if (line[len - 1] != '\n')
            break; /* the last line, torn: dropped */
        line[len - 1] = '\0';
        if (memchr(line, '\0', len - 1)) {
            r = cli_usage_error(c, "--resume %s:%ld: binary data", path,
                                lineno);
            break;
        }
        if (len > 4096) {
            r = cli_usage_error(c, "--resume %s:%ld: line too long", path,
                                lineno);
            break;
        }
        int k = split_tabs(line, field, 7 + SS_CONT_NMAX + 1);
        if (lineno == 1) {
            int ok = k == 7 + n && field[0][0] == '#';
            for (int i = 1; ok && i < 7; i++)
                ok = strcmp(field[i], cols[i - 1]) == 0;
            for (int i = 0; ok && i < n; i++) {
                char want[16];
                snprintf(want, sizeof want, "x%d", i + 1);
                ok = strcmp(field[7 + i], want) == 0;
            }
            if (!ok)
                r = cli_usage_error(c, "--resume %s: not a table of "
                                       "`stickslip continue` with the "
                                       "columns x1..x%d (line 1)", path, n);
            else if (strcmp(field[0] + 1, a->param) != 0)
                r = cli_usage_error(c, "--resume %s: continues '%s', not "
                                       "--param %s", path, field[0] + 1,
                                    a->param);
            pos += (long)len;
            continue;
        }
        double param, period, x[SS_CONT_NMAX];
        int ok = k == 7 + n && number(field[0], &param) == 0
                 && (strcmp(field[5], "0") == 0 || strcmp(field[5], "1") == 0)
                 && field[6][0] != '\0';
        for (int i = 0; ok && i < n; i++)
            ok = number(field[7 + i], &x[i]) == 0;
        if (!ok) {
            r = cli_usage_error(c, "--resume %s:%ld: not a row of this "
                                   "table", path, lineno);
            break;
        }
        if (number(field[1], &period) != 0)
            period = NAN;
        int regular = strcmp(field[6], "-") == 0;
        if (rows == 0) {
            if (!regular
                || !(fabs(param - a->from)
                     <= 1e-12 * fmax(1.0, fabs(a->from)))) {
                r = cli_usage_error(c, "--resume %s: its branch starts at "
                                       "%s = %.17g, not at --from %.17g",
                                    path, a->param, param, a->from);
                break;
            }
            resume.first_param = param;
            resume.first_period = period;
            memcpy(resume.first_x, x, (size_t)n * sizeof *x);
        }
        pos += (long)len;
        if (regular) {
            if (resume.regular > 0) {
                resume.mu2 = resume.mu;
                memcpy(resume.x2, resume.x, sizeof resume.x);
                resume.have_prev_regular = 1;
            }
            resume.mu = param;
            memcpy(resume.x, x, (size_t)n * sizeof *x);
            resume.regular++;
            resume.keep = pos;
        }
        rows++;
    }
    if (r == 0 && ferror(f))
        r = cli_usage_error(c, "--resume %s: cannot read: %s", path,
                            strerror(errno));
    free(line);
    fclose(f);
    if (r)
        return r;
    if (lineno == 0 || resume.regular == 0)
        return cli_usage_error(c, "--resume %s: no point to resume from",
                               path);
    /* the start point may lie an ulp outside (mu = sigma (mu / sigma)) */
    double lo = fmin(a->from, a->to), hi = fmax(a->from, a->to);
    double tol = 1e-12 * fmax(1.0, fmax(fabs(lo), fabs(hi)));
    if (!(resume.mu >= lo - tol && resume.mu <= hi + tol))
        return cli_usage_error(c, "--resume %s: its last point, %s = %.17g, "
                                  "is outside [--from, --to]", path, a->param,
                               resume.mu);
    resume.loaded = 1;
    return 0;
}

/* The first row must be a cycle of these parameters (and --rule): a table
 * made with other -s values is refused rather than silently extended. */
static int resume_verify(const cli_common *c, const ss_cycle_map *map)
{
    double Px[SS_CONT_NMAX], scale = 1, res = 0;
    ss_error err = {0, ""};
    int st = map->eval(map->ctx, resume.first_param, resume.first_x, Px,
                       NULL, NULL, &err);
    for (int i = 0; st == SS_OK && i < map->n; i++) {
        scale = fmax(scale, fabs(resume.first_x[i]));
        res = fmax(res, fabs(Px[i] - resume.first_x[i]));
    }
    if (st != SS_OK || !(res <= 1e-6 * scale))
        return cli_usage_error(c, "--resume %s: its first point is not a "
                                  "cycle of these parameters (made with other "
                                  "-s, --params or --rule?)", resume.path);
    return 0;
}

/* The probe (see the file's comment): the map, wrapped, records the first
 * evaluation after the start point has been emitted, and stops there. */
typedef struct probe {
    const ss_cycle_map *map;
    volatile sig_atomic_t stop;
    int started, captured;
    double mu0, x0[SS_CONT_NMAX];     /* the start point, re-corrected */
    double mu, x[SS_CONT_NMAX];       /* the prediction */
} probe;

static int probe_eval(void *ctx, double mu, const double *x, double *Px,
                      double *DP, ss_cont_point *info, ss_error *err)
{
    probe *pb = ctx;
    if (pb->started && !pb->captured) {
        pb->captured = 1;
        pb->mu = mu;
        memcpy(pb->x, x, (size_t)pb->map->n * sizeof *x);
        pb->stop = 1;
        return ss_error_set(err, SS_EINTERRUPT, "probe");
    }
    return pb->map->eval(pb->map->ctx, mu, x, Px, DP, info, err);
}

static int probe_point(const ss_cont_point *p, void *ctx)
{
    probe *pb = ctx;
    if (!pb->started) {
        pb->started = 1;
        pb->mu0 = p->param;
        memcpy(pb->x0, p->x, (size_t)pb->map->n * sizeof *p->x);
    }
    return 0;
}

/* The library's scale of mu (continuation.c: mu = sigma Z[n]). */
static double mu_scale(double from, double to, double mu0)
{
    return fmax(fabs(to - from) / 10, 1e-6 * fmax(1, fabs(mu0)));
}

/* The step from a = (mu_a, x_a) that reached b, signed: negative when the
 * branch at a runs toward decreasing mu although `to` lies above (and the
 * other way round).  0 on success. */
static int resume_step(const ss_cycle_map *map, const cli_continue_args *a,
                       double *h, ss_error *err)
{
    int n = map->n;
    probe pb;
    memset(&pb, 0, sizeof pb);
    pb.map = map;
    ss_cycle_map wrapped = {n, probe_eval, &pb, NULL, map->exact};
    /* (one step) */
    const double h0 = 1e-3;
    ss_cont_opts o = {.from = a->from, .to = a->to, .max_points = 2,
                      .h0 = h0, .stop = &pb.stop, .on_point = probe_point,
                      .cb_ctx = &pb};
    ss_cont_result res;
    int st = ss_continue_cycles(&wrapped, resume.x2, resume.mu2, &o, &res,
                                err);
    ss_cont_result_free(&res);
    if (!pb.captured)
        return st < 0 ? st : ss_error_set(err, SS_EMAXITER, "no step");
    double sigma = mu_scale(a->from, a->to, resume.mu2);
    double T[SS_CONT_NMAX + 1], norm = 0, dot = 0;
    for (int i = 0; i < n; i++)
        T[i] = (pb.x[i] - pb.x0[i]) / h0;
    T[n] = (pb.mu - pb.mu0) / sigma / h0;
    for (int i = 0; i <= n; i++)
        norm += T[i] * T[i];
    norm = sqrt(norm);
    for (int i = 0; i < n; i++)
        dot += T[i] * (resume.x[i] - pb.x0[i]);
    dot += T[n] * (resume.mu - pb.mu0) / sigma;
    *h = dot / norm;
    return isfinite(*h) && *h != 0 ? SS_OK
                                   : ss_error_set(err, SS_ENUMERIC, "step");
}

/* Where a resumed run writes: FILE itself, cut after its last regular row
 * and appended to; or, with -o, the atomic output, which gets those rows
 * first. */
static int resume_open(const cli_common *c, cli_out *out)
{
    if (c->output) {
        if (cli_out_open(out, c))
            return EXIT_USAGE;
        FILE *in = fopen(resume.path, "r");
        char buf[8192];
        long left = resume.keep;
        while (in && left > 0) {
            size_t k = fread(buf, 1, left < (long)sizeof buf
                                         ? (size_t)left : sizeof buf, in);
            if (k == 0)
                break;
            fwrite(buf, 1, k, out->f);
            left -= (long)k;
        }
        if (in)
            fclose(in);
        if (left > 0) {
            cli_out_close(out, 0);
            return cli_usage_error(c, "--resume %s: cannot read it again",
                                   resume.path);
        }
        return 0;
    }
    memset(out, 0, sizeof *out);
    out->f = fopen(resume.path, "r+");
    if (!out->f || ftruncate(fileno(out->f), (off_t)resume.keep) != 0
        || fseek(out->f, 0, SEEK_END) != 0) {
        int e = errno;
        if (out->f)
            fclose(out->f);
        memset(out, 0, sizeof *out);
        return cli_usage_error(c, "--resume %s: cannot append to it: %s",
                               resume.path, strerror(e));
    }
    return 0;
}

typedef struct continue_opts {
    cli_continue_args *a;
    int have_from, have_to;
} continue_opts;

static int continue_option(cli_common *c, int opt, const char *arg,
                           void *ctx)
{
    continue_opts *o = ctx;
    cli_continue_args *a = o->a;
    double v;
    switch (opt) {
    case OPT_PARAM:
        if (ss_param_index(arg) < 0)
            return cli_usage_error(c, "--param '%s': unknown parameter", arg);
        a->param = arg;
        return 0;
    case OPT_FROM:
    case OPT_TO:
        if (cli_parse_double(arg, &v))
            return cli_usage_error(c, "--%s '%s': expected a finite number",
                                   opt == OPT_FROM ? "from" : "to", arg);
        if (opt == OPT_FROM)
            a->from = v, o->have_from = 1;
        else
            a->to = v, o->have_to = 1;
        return 0;
    case OPT_BRANCH:
        if (strcmp(arg, "cycle") && strcmp(arg, "equilibrium"))
            return cli_usage_error(c, "--branch '%s': expected cycle or "
                                      "equilibrium", arg);
        a->equilibrium = strcmp(arg, "equilibrium") == 0;
        return 0;
    case OPT_START:
        if (strcmp(arg, "attractor") && strcmp(arg, "hopf"))
            return cli_usage_error(c, "--start '%s': expected attractor or "
                                      "hopf", arg);
        a->hopf = strcmp(arg, "hopf") == 0;
        return 0;
    case OPT_MAXPTS:
        if (cli_parse_count(c, "--max-points", arg, 1, 1e6, &v))
            return EXIT_USAGE;
        a->max_points = (int)v;
        return 0;
    case OPT_SKIP:
        if (cli_parse_count(c, "--skip", arg, 0, 1e6, &v))
            return EXIT_USAGE;
        a->skip = (int)v;
        return 0;
    case OPT_RESUME:
        if (!*arg)
            return cli_usage_error(c, "--resume: empty file name");
        resume.path = arg;
        return 0;
    }
    return 1;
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
        {"resume", required_argument, NULL, OPT_RESUME},
        CLI_SMOOTH_LONGOPTS,
        CLI_CYCLE_LONGOPTS,
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "continue");
    cli_continue_args a = {.param = NULL, .max_points = 0, .skip = 20};
    memset(&resume, 0, sizeof resume);
    continue_opts co = {&a, 0, 0};
    int r = cli_parse(&c, argc, argv, longopts, help,
                      CLI_SMOOTH | CLI_NO_STATS | CLI_CYCLE, continue_option,
                      &co);
    if (r >= 0)
        return r;
    int have_from = co.have_from, have_to = co.have_to;
    if (!a.param || !have_from || !have_to)
        return cli_usage_error(&c, "--param, --from and --to are required");
    if (a.from == a.to)
        return cli_usage_error(&c, "--from and --to must differ");
    if (resume.path && c.json)
        return cli_usage_error(&c, "--resume %s with --json: only a table "
                                  "can be resumed (JSON is written at the "
                                  "end)", resume.path);
    ss_error err;
    if (ss_params_set(&c.p, a.param, a.from, &err) != SS_OK)
        return cli_usage_error(&c, "--from: %s", err.message);
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    if (c.model == MODEL_SMOOTH)
        return cli_smooth_continue(&c, &a);
    if (c.smooth_opts_given || c.cycle_opts_given)
        return cli_usage_error(&c, "--rtol, --atol, --eps-stick, --method, "
                                  "--ntst, --ncol and --tol need --model "
                                  "smooth");
    if (a.max_points == 0)
        a.max_points = 200;
    if (a.equilibrium || a.hopf)
        return cli_usage_error(&c, "--branch equilibrium and --start hopf "
                                  "need --model smooth (the piecewise "
                                  "model's steady rotation is always "
                                  "stable)");

    ss_cycle_map map;
    ss_pw_cycle_ctx ctx;
    int st;
    if (resume.path) {
        /* the start is in the file: no attractor to reach */
        if (resume_load(&c, &a, 3))
            return EXIT_USAGE;
        if ((st = ss_pw_cycle_map_init(&map, &ctx, &c.p, c.rule, a.param,
                                       &err)))
            return cli_fail(&c, &err);
        if (isfinite(resume.first_period) && resume.first_period > 0)
            ctx.max_period = 10 * resume.first_period;
        return cli_run_continuation(&c, &a, &map, resume.x);
    }
    ss_piecewise *pw = ss_piecewise_alloc(&c.p, c.rule, &err);
    if (!pw)
        return cli_fail(&c, &err);
    ss_orbit o;
    st = ss_orbit_from_attractor(pw, c.ic, a.skip, 1, 1e4, &o, &err);
    ss_piecewise_free(pw);
    if (st != SS_OK)
        return cli_fail(&c, &err);
    if ((st = ss_pw_cycle_map_init(&map, &ctx, &c.p, c.rule, a.param, &err)))
        return cli_fail(&c, &err);
    ctx.max_period = 10 * o.period;
    return cli_run_continuation(&c, &a, &map, o.x);
}

/* With --resume (resume.path set by cmd_continue), x0 is ignored: the
 * branch goes on from the file's last regular point. */
static int run_continuation(const cli_common *c, const cli_continue_args *a,
                            const ss_cycle_map *map, const double *x0,
                            int n, cli_branch_fn run, void *rctx);

int cli_run_continuation(const cli_common *c, const cli_continue_args *a,
                         const ss_cycle_map *map, const double *x0)
{
    return run_continuation(c, a, map, x0, map->n, NULL, NULL);
}

int cli_run_branch(const cli_common *c, const cli_continue_args *a, int n,
                   cli_branch_fn run, void *ctx)
{
    if (resume.path)
        return cli_usage_error(c, "--resume %s: only a branch by the "
                                  "section map resumes (smooth model: "
                                  "--method shooting)", resume.path);
    return run_continuation(c, a, NULL, NULL, n, run, ctx);
}

static int run_continuation(const cli_common *c, const cli_continue_args *a,
                            const ss_cycle_map *map, const double *x0,
                            int n, cli_branch_fn run, void *rctx)
{
    ss_cont_opts opts = {.from = a->from, .to = a->to,
                         .max_points = a->max_points, .stop = &interrupted,
                         .on_point = print_point};
    double mu0 = a->from, again[1 + SS_CONT_NMAX];
    double t0 = cli_seconds();
    printer pr = {NULL, c->json, t0, t0, 0, n, 0, NULL};
    cli_out out;
    if (resume.path) {
        if (c->json)
            return cli_usage_error(c, "--resume with --json: only a table "
                                      "can be resumed");
        if (!resume.loaded && resume_load(c, a, map->n))
            return EXIT_USAGE;
        if (resume.n != map->n)
            return cli_usage_error(c, "--resume %s: x1..x%d, but this "
                                      "model's section has %d", resume.path,
                                   resume.n, map->n);
        if (resume_verify(c, map))
            return EXIT_USAGE;
        if (resume.regular >= a->max_points) {
            fprintf(stderr, "stickslip continue: %s already has %d regular "
                            "points (--max-points %d)\n", resume.path,
                    resume.regular, a->max_points);
            return 0;
        }
        if (resume.have_prev_regular) {
            /* from a, the regular point before the last, b, with the step
             * that reached b; a, the special points between, and b are in
             * the file already */
            double h = 0;
            ss_error e = {0, ""};
            int st = resume_step(map, a, &h, &e);
            if (st != SS_OK) {
                fprintf(stderr, "stickslip continue: --resume %s: cannot "
                                "restart the branch at %s = %.17g: %s: %s\n",
                        resume.path, a->param, resume.mu2,
                        ss_status_name(st), e.message);
                return EXIT_FAIL;
            }
            if (h < 0) { /* travelling toward `from` (past a fold) */
                opts.from = a->to;
                opts.to = a->from;
                h = -h;
            }
            opts.h0 = h;
            opts.max_points = a->max_points - resume.regular + 2;
            mu0 = resume.mu2;
            x0 = resume.x2;
            pr.skip = 2;
            again[0] = resume.mu;
            memcpy(again + 1, resume.x, (size_t)map->n * sizeof *again);
            pr.again = again;
        } else { /* only the start point: start there, as the first run */
            opts.max_points = a->max_points;
            mu0 = resume.mu;
            x0 = resume.x;
            pr.skip = 1;
        }
        if (resume_open(c, &out))
            return EXIT_USAGE;
    } else {
        if (cli_out_open(&out, c))
            return EXIT_USAGE;
        if (!c->json) {
            fprintf(out.f, "#%s\tperiod\tstick_duration\tmax_theta_dot\t"
                           "max_abs_multiplier\tstable\tlabel", a->param);
            for (int i = 0; i < n; i++)
                fprintf(out.f, "\tx%d", i + 1);
            fputc('\n', out.f);
        }
    }
    pr.f = out.f;
    opts.cb_ctx = &pr;

    /* SIGINT stops the continuation cleanly (the points are kept) */
    interrupted = 0;
    struct sigaction sa, old_int;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);

    ss_cont_result res;
    ss_error err = {0, ""};
    int st = run ? run(rctx, &opts, &res, &err)
                 : ss_continue_cycles(map, x0, mu0, &opts, &res, &err);
    int stop = res.stop_reason;
    if (c->json)
        cli_write_branch(out.f, &res, stop, err.message);
    ss_cont_point last;
    int have_last = res.npoints > 0;
    if (have_last)
        last = res.points[res.npoints - 1];
    ss_cont_result_free(&res);
    int rc = 0;
    if (stop == SS_EINTERRUPT) {
        fprintf(stderr, "stickslip continue: interrupted; %zu points kept\n",
                pr.count);
        rc = 130;
    } else if (stop == SS_NEVER || stop == SS_EMAXITER)
        fprintf(stderr, "stickslip continue: %s\n", err.message);
    else if (stop == SS_HORIZON && have_last)
        note_max_points(&last, pr.count);
    else if (st < 0)
        rc = cli_fail(c, &err);

    /* Put SIGINT back (to the output's handler, which removes a temporary)
     * with SIGINT blocked until the output is closed: a SIGINT now is
     * acted on once the file is complete and in place. */
    sigset_t block, old_mask;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigprocmask(SIG_BLOCK, &block, &old_mask);
    sigaction(SIGINT, &old_int, NULL);
    int bad;
    if (resume.path && !c->output) {
        bad = fflush(out.f) != 0 || ferror(out.f);
        bad |= fclose(out.f) != 0;
    } else
        bad = cli_out_close(&out, rc == 0 || rc == 130) != 0;
    sigprocmask(SIG_SETMASK, &old_mask, NULL);
    if (bad && rc == 0) {
        fprintf(stderr, "stickslip continue: cannot write the output\n");
        rc = EXIT_FAIL;
    }
    return rc;
}
