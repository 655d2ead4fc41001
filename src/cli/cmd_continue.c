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
 * before, a, with the very step that led from a to b (ss_cont_resume):
 * the library then recomputes b (not printed again), and adapts its step
 * from there exactly as the uninterrupted run did, so that the steps fall
 * where they fell (special points, and the end of a branch at an existence
 * boundary, depend on them), and a resume past a fold goes on away from
 * it. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"

enum {
    OPT_PARAM = OPT_FIRST_COMMAND_OPTION, OPT_FROM, OPT_TO, OPT_BRANCH,
    OPT_START, OPT_MAXPTS, OPT_SKIP, OPT_RESUME, OPT_STEP, OPT_STEP_MIN,
    OPT_STEP_MAX, OPT_SWITCH
};

static const char help[] =
    "usage: stickslip continue [-s NAME=VALUE]... [--params FILE] [--ic ...]\n"
    "         [--model piecewise|smooth] [--rule paper|static] --param NAME\n"
    "         --from A --to B [--branch cycle|equilibrium]\n"
    "         [--start attractor|hopf] [--max-points N] [--json]\n"
    "         [--step DS] [--step-min DSMIN] [--step-max DSMAX]\n"
    "         [--switch period-doubling] [--resume FILE]\n\n"
    "Pseudo-arclength continuation in NAME.  The branch starts on the\n"
    "attracting cycle at NAME = A (reached from the initial state after\n"
    "--skip stick onsets; smooth model: or at the Hopf point), heads for B,\n"
    "follows folds, and ends with its last step on B (or on the parameter's\n"
    "domain limit 0), where the branch ends (an existence boundary, a\n"
    "grazing, a Hopf point), where its steps collapse (named: where and the\n"
    "largest multiplier), after N points (a guard, default 2000), or on\n"
    "SIGINT (the points computed are kept).  Rows: param period\n"
    "stick_duration max_theta_dot\n"
    "max_abs_multiplier stable label x1 x2 x3 (--branch equilibrium:\n"
    "max_real_eigenvalue, the largest real part of the steady rotation's\n"
    "eigenvalues, and in JSON \"eigenvalues\" for \"multipliers\");\n"
    "special points are rows with\n"
    "a label (fold, period-doubling, torus, sequence-change, grazing, hopf),\n"
    "'-' otherwise; x1..x3 is the cycle's section state (alpha - Omega_0 t,\n"
    "alpha_dot, theta - Omega_0 t), from which --resume goes on (in\n"
    "kappa_i, piecewise: x1 scaled by kappa_i / A, x3 = x1 + theta - alpha,\n"
    "finite as kappa_i -> 0, so that the branch reaches 0, where the\n"
    "integrator holds the torque -A x1).  JSON:\n"
    "{\"points\":[...], \"special\":[...]}.\n\nOptions:\n"
    "      --param NAME       the parameter continued\n"
    "      --from A, --to B   the parameter interval and direction\n"
    "      --branch cycle|equilibrium   (equilibrium: smooth model only)\n"
    "      --start attractor|hopf       (hopf: smooth model only)\n"
    "      --max-points N     regular points at most, a guard (default 2000)\n"
    "      --skip N           transient stick onsets before the first cycle\n"
    "      --step DS, --step-min DSMIN, --step-max DSMAX\n"
    "                         the first, smallest and largest arclength step\n"
    "                         (AUTO's DS, DSMIN, DSMAX; defaults 0.05, 1e-7,\n"
    "                         0.5), in the scaled unknowns (x1..xn, NAME / s),\n"
    "                         s = |B - A| / 10\n"
    "      --switch period-doubling\n"
    "                         at the branch's first period doubling, go on\n"
    "                         along the doubled cycle (two returns per\n"
    "                         period, a fixed point of P o P) toward the side\n"
    "                         of [A, B] where it exists; JSON: \"switch\"\n"
    "      --resume FILE      go on with the branch in FILE, the table of an\n"
    "                         interrupted run of the same command, appending\n"
    "                         to FILE (or writing all to -o OUT); smooth\n"
    "                         model by collocation: from its last two\n"
    "                         regular rows, solved again (the rows that\n"
    "                         follow fall where the new steps do)\n";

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
    int pd_seen;            /* --switch: the first period doubling came */
    size_t stop_at;         /* STICKSLIP_TEST_STOP_AT (test_stop_at) */
    const cli_common *c;    /* f NULL: the output is opened at the first
                             * point (resume_open into *out), so that a
                             * resume refused by the library leaves its
                             * file as it was */
    cli_out *out;
    int open_failed;
} printer;

static int resume_open(const cli_common *c, cli_out *out);

/* The lazily opened output (see printer.c); 0, or 1 when it failed. */
static int printer_open(printer *pr)
{
    if (pr->f)
        return 0;
    if (pr->open_failed || resume_open(pr->c, pr->out)) {
        pr->open_failed = 1;
        return 1;
    }
    pr->f = pr->out->f;
    return 0;
}

/* For tests only (tests/integrity.sh): STICKSLIP_TEST_STOP_AT=N makes the
 * process stop itself (SIGSTOP) once it has printed and flushed its Nth
 * row, so that a test can signal it at a known point of a run however fast
 * the run or loaded the machine; SIGCONT lets it go on.  Unset, empty or
 * not a positive count: no effect. */
static size_t test_stop_at(void)
{
    const char *v = getenv("STICKSLIP_TEST_STOP_AT");
    char *end;
    if (!v || !*v)
        return 0;
    unsigned long long k = strtoull(v, &end, 10);
    return *end || *v == '-' ? 0 : (size_t)k;
}

static int print_point(const ss_cont_point *p, void *ctx)
{
    printer *pr = ctx;
    if (printer_open(pr))
        return 1;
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
    if (pr->count == pr->stop_at)
        raise(SIGSTOP);
    /* a progress line a second at most, once the run has taken one */
    double now = cli_seconds();
    if (now - pr->start >= 1 && now - pr->last >= 1) {
        fprintf(stderr, "stickslip continue: %zu points, at %.9g\n",
                pr->count, p->param);
        pr->last = now;
    }
    return 0;
}

/* --switch period-doubling: print, and stop at the first period doubling
 * (the branch goes on along the doubled cycle: switch_branch). */
static int print_until_pd(const ss_cont_point *p, void *ctx)
{
    printer *pr = ctx;
    print_point(p, ctx);
    if (p->label && strcmp(p->label, "period-doubling") == 0)
        return pr->pd_seen = 1;
    return 0;
}

/* From the period doubling that ends res (res's last point), the doubled
 * cycle (src/branch_switch.c), followed toward the end of [A, B] on the
 * side where it exists, its points appended to res and printed.  SS_OK,
 * or why not (the first part stays in res). */
static int switch_branch(const cli_continue_args *a, const ss_cycle_map *map,
                         ss_cont_result *res, ss_cont_opts *opts,
                         ss_pd_switch *sw, ss_error *err)
{
    const ss_cont_point pd = res->points[res->npoints - 1];
    ss_cycle_map twice;
    ss_doubled_ctx dctx;
    int st = ss_cycle_map_doubled(&twice, &dctx, map, err);
    if (st == SS_OK)
        st = ss_switch_period_doubling(map, &twice, pd.param, pd.x, 0, sw,
                                       err);
    if (st != SS_OK) {
        char why[sizeof err->message];
        snprintf(why, sizeof why, "%s", err->message);
        return ss_error_set(err, st, "--switch period-doubling at %s = "
                            "%.17g: %s", a->param, pd.param, why);
    }
    double lo = fmin(a->from, a->to), hi = fmax(a->from, a->to);
    double end = sw->side > 0 ? hi : lo;
    fprintf(stderr, "stickslip continue: period doubling at %s = %.17g "
                    "(multiplier %.17g): the doubled cycle (two returns, "
                    "period %.17g) starts at %s = %.17g and is followed "
                    "toward %.17g%s\n", a->param, pd.param, sw->multiplier,
            2 * pd.period, a->param, sw->mu, end,
            (end - pd.param) * (a->to - a->from) < 0
                ? " (it exists on the side the branch came from)" : "");
    size_t regular = 0;
    for (size_t i = 0; i < res->npoints; i++)
        regular += res->points[i].label == NULL;
    ss_cont_opts o2 = *opts;
    o2.from = sw->mu;
    o2.to = end;
    o2.on_point = print_point;
    o2.max_points = a->max_points > (int)regular ? a->max_points
                                                   - (int)regular : 1;
    ss_cont_result r2;
    ss_error e2 = {0, ""};
    int st2 = ss_continue_cycles(&twice, sw->x, sw->mu, &o2, &r2, &e2);
    (void)st2;
    int stop = r2.stop_reason;
    /* the doubled part after the first */
    for (size_t i = 0; i < r2.npoints; i++) {
        if (res->npoints == res->cap) {
            size_t cap = res->cap ? 2 * res->cap : 64;
            ss_cont_point *q = realloc(res->points, cap * sizeof *q);
            if (!q) {
                ss_cont_result_free(&r2);
                return ss_error_set(err, SS_ENOMEM, "out of memory");
            }
            res->points = q;
            res->cap = cap;
        }
        res->points[res->npoints++] = r2.points[i];
    }
    res->nspecial += r2.nspecial;
    res->stop_reason = stop;
    ss_cont_result_free(&r2);
    *err = e2;
    return stop;
}

/* The note where --max-points ends the branch (diagnostics, stderr): where
 * its last point is within 1e-4 of a tangency that the exact monitors
 * watch, a grazing is near (a branch that creeps toward a tangent release
 * with its multipliers in the hundreds, 1e-7 in mu a step). */
static void note_max_points(const ss_cont_point *q, size_t count)
{
    fprintf(stderr, "stickslip continue: --max-points reached after %zu "
                    "points, the last at %.17g\n", count, q->param);
    double release = q->monitor[SS_STALL_RELEASE];
    double end_slope = q->monitor[SS_STALL_SLIP_END];
    if (release > 0 && release < 1e-4)
        fprintf(stderr, "stickslip continue: note: there a stick's release "
                        "is within %.3g W S_f of tangent (largest multiplier "
                        "%.3g): a grazing is near\n", release,
                q->max_abs_multiplier);
    else if (end_slope > 0 && end_slope < 1e-4)
        fprintf(stderr, "stickslip continue: note: there a slip's end is "
                        "within %.3g W S_f of tangent to theta_dot = 0: a "
                        "grazing is near\n", end_slope);
}

/* A branch point in JSON.  On the steady rotation's branch (eq) the
 * stability column is the largest real part of the eigenvalues and the
 * list holds the eigenvalues, so they are named for that. */
static void json_point(yajl_gen g, const ss_cont_point *p, int special,
                       int eq)
{
    yajl_gen_map_open(g);
    if (special) {
        cli_json_key(g, "type");
        cli_json_str(g, p->label);
    }
    const char *const keys[5] = {"param", "period", "stick_duration",
                                 "max_theta_dot",
                                 eq ? "max_real_eigenvalue"
                                    : "max_abs_multiplier"};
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
    cli_json_sequence(g, p->sequence);
    cli_json_key(g, eq ? "eigenvalues" : "multipliers");
    yajl_gen_array_open(g);
    for (int i = 0; i < p->nmult; i++)
        cli_json_multiplier(g, p->mult_re[i], p->mult_im[i], p->trivial[i]);
    yajl_gen_array_close(g);
    yajl_gen_map_close(g);
}

static void write_branch(FILE *f, const ss_cont_result *res,
                         int stop_status, const char *stop_message,
                         const ss_pd_switch *sw, double pd_param, size_t at,
                         int eq);

void cli_write_branch(FILE *f, const ss_cont_result *res, int stop_status,
                      const char *stop_message)
{
    write_branch(f, res, stop_status, stop_message, NULL, 0, 0, 0);
}

void cli_write_branch_switched(FILE *f, const ss_cont_result *res,
                               int stop_status, const char *stop_message,
                               const ss_pd_switch *sw, double pd_param,
                               size_t at)
{
    write_branch(f, res, stop_status, stop_message, sw, pd_param, at, 0);
}

static void write_branch(FILE *f, const ss_cont_result *res,
                         int stop_status, const char *stop_message,
                         const ss_pd_switch *sw, double pd_param, size_t at,
                         int eq)
{
    yajl_gen g = cli_json_open(f);
    yajl_gen_map_open(g);
    cli_json_key(g, "points");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < res->npoints; i++)
        json_point(g, &res->points[i], 0, eq);
    yajl_gen_array_close(g);
    cli_json_key(g, "special");
    yajl_gen_array_open(g);
    for (size_t i = 0; i < res->npoints; i++)
        if (res->points[i].label)
            json_point(g, &res->points[i], 1, eq);
    yajl_gen_array_close(g);
    if (sw) {
        /* points[at] on: the doubled cycle, from sw's point */
        cli_json_key(g, "switch");
        yajl_gen_map_open(g);
        cli_json_key(g, "type");
        cli_json_str(g, "period-doubling");
        cli_json_key(g, "param");
        cli_json_num(g, pd_param);
        cli_json_key(g, "multiplier");
        cli_json_num(g, sw->multiplier);
        cli_json_key(g, "eps");
        cli_json_num(g, sw->eps);
        cli_json_key(g, "start_param");
        cli_json_num(g, sw->mu);
        cli_json_key(g, "first_point");
        yajl_gen_integer(g, (long long)at);
        cli_json_key(g, "returns");
        yajl_gen_integer(g, 2);
        yajl_gen_map_close(g);
    }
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

/* The step settings against each other, the library's defaults standing
 * for those not given (continuation.c: 0.05, 1e-7, 0.5). */
static int cli_check_steps(const cli_common *c, const cli_continue_args *a)
{
    double h0 = a->h0 > 0 ? a->h0 : 0.05, lo = a->hmin > 0 ? a->hmin : 1e-7,
           hi = a->hmax > 0 ? a->hmax : 0.5;
    if (!(lo <= hi))
        return cli_usage_error(c, "--step-min %g exceeds --step-max %g", lo,
                               hi);
    if (!(h0 >= lo && h0 <= hi))
        return cli_usage_error(c, "--step %g outside [--step-min, "
                                  "--step-max] = [%g, %g]", h0, lo, hi);
    return 0;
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
    double period;                        /* b's period */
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
            /* (--start hopf: at the Hopf point found in [--from, --to],
             * labelled hopf by the collocation driver) */
            double lo = fmin(a->from, a->to), hi = fmax(a->from, a->to);
            if (a->hopf ? !(param >= lo && param <= hi)
                        : !regular
                              || !(fabs(param - a->from)
                                   <= 1e-12 * fmax(1.0, fabs(a->from)))) {
                r = cli_usage_error(c, a->hopf
                                           ? "--resume %s: its branch starts "
                                             "at %s = %.17g, outside "
                                             "[--from, --to] (--from "
                                             "%.17g)"
                                           : "--resume %s: its branch starts "
                                             "at %s = %.17g, not at --from "
                                             "%.17g",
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
            resume.period = period;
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
        a->max_points_given = 1;
        return 0;
    case OPT_SKIP:
        if (cli_parse_count(c, "--skip", arg, 0, 1e6, &v))
            return EXIT_USAGE;
        a->skip = (int)v;
        return 0;
    case OPT_STEP:
    case OPT_STEP_MIN:
    case OPT_STEP_MAX: {
        static const char *const names[] = {"--step", "--step-min",
                                            "--step-max"};
        const char *nm = names[opt - OPT_STEP];
        if (cli_parse_double(arg, &v) || !(v > 0) || !(v <= 1e6))
            return cli_usage_error(c, "%s '%s': expected a positive number "
                                      "(a step in the scaled unknowns) up "
                                      "to 1e6", nm, arg);
        *(opt == OPT_STEP ? &a->h0 : opt == OPT_STEP_MIN ? &a->hmin
                                                         : &a->hmax) = v;
        return 0;
    }
    case OPT_SWITCH:
        if (strcmp(arg, "period-doubling") != 0)
            return cli_usage_error(c, "--switch '%s': expected "
                                      "period-doubling", arg);
        a->switch_pd = 1;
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
        {"step", required_argument, NULL, OPT_STEP},
        {"step-min", required_argument, NULL, OPT_STEP_MIN},
        {"step-max", required_argument, NULL, OPT_STEP_MAX},
        {"switch", required_argument, NULL, OPT_SWITCH},
        CLI_SMOOTH_LONGOPTS,
        CLI_CYCLE_LONGOPTS,
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "continue");
    cli_continue_args a = {.param = NULL, .max_points = SS_CONT_MAX_POINTS, .skip = 20};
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
    if (cli_check_steps(&c, &a))
        return EXIT_USAGE;
    if (resume.path && a.switch_pd)
        return cli_usage_error(&c, "--resume %s with --switch: a switched "
                                  "branch is not resumed (run it again)",
                               resume.path);
    if (a.switch_pd && (a.equilibrium || a.hopf))
        return cli_usage_error(&c, "--switch period-doubling follows a "
                                  "branch of cycles from the attractor");
    if (resume.path && a.equilibrium)
        return cli_usage_error(&c, "--resume %s with --branch equilibrium: "
                                  "the steady rotation's branch is a sweep, "
                                  "not resumed (run it again)", resume.path);
    if (resume.path && c.json)
        return cli_usage_error(&c, "--resume %s with --json: only a table "
                                  "can be resumed (JSON is written at the "
                                  "end)", resume.path);
    ss_error err;
    if (ss_params_set(&c.p, a.param, a.from, &err) != SS_OK)
        return cli_usage_error(&c, "--from: %s", err.message);
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    return cli_continue(&c, &a);
}

/* ---- --branch equilibrium ---------------------------------------------- */

typedef struct eq_printer {
    FILE *f;
    int json;
    ss_cont_result res;
    ss_error err;
} eq_printer;

static int eq_point(const ss_cont_point *pt, void *ctx)
{
    eq_printer *e = ctx;
    if (e->json) {
        if (e->res.npoints == e->res.cap) {
            size_t cap = e->res.cap ? 2 * e->res.cap : 256;
            ss_cont_point *q = realloc(e->res.points, cap * sizeof *q);
            if (!q)
                return ss_error_set(&e->err, SS_ENOMEM, "out of memory");
            e->res.points = q;
            e->res.cap = cap;
        }
        e->res.points[e->res.npoints++] = *pt;
        if (pt->label)
            e->res.nspecial++;
        return 0;
    }
    double v[5] = {pt->param, pt->period, pt->stick_duration,
                   pt->max_theta_dot, pt->max_abs_multiplier};
    for (int i = 0; i < 5; i++)
        cli_tsv_num(e->f, v[i], 0);
    fprintf(e->f, "%d\t%s\t", pt->stable, pt->label ? pt->label : "-");
    for (int i = 0; i < 3; i++)
        cli_tsv_num(e->f, pt->x[i], i == 2);
    fflush(e->f);
    return 0;
}

/* The steady rotation's branch, swept (the model's equilibrium_sweep). */
static int equilibrium_branch(const cli_common *c, const cli_continue_args *a,
                              const ss_cycle_model *m)
{
    cli_out out;
    if (cli_out_open(&out, c))
        return EXIT_USAGE;
    eq_printer e = {out.f, c->json, {NULL, 0, 0, 0, 0}, {0, ""}};
    if (!c->json)
        fprintf(out.f, "#%s\tperiod\tstick_duration\tmax_theta_dot\t"
                       "max_real_eigenvalue\tstable\tlabel\tx1\tx2\tx3\n",
                a->param);
    ss_error err = {0, ""};
    int nh = 0;
    int st = m->equilibrium_sweep(&c->p, a->param, a->from, a->to,
                                  a->max_points, eq_point, &e, NULL, 0, &nh,
                                  &err);
    if (st > 0) /* a callback's failure */
        err = e.err, st = e.err.status ? e.err.status : SS_ENOMEM;
    if (c->json)
        write_branch(out.f, &e.res, st, st == SS_OK ? "swept" : err.message,
                     NULL, 0, 0, 1);
    ss_cont_result_free(&e.res);
    int rc = st == SS_OK ? 0 : cli_fail(c, &err);
    if (cli_out_close(&out, st == SS_OK) && rc == 0)
        rc = EXIT_FAIL;
    return rc;
}

/* The model's branch: the equilibrium's, or the cycles' from the file of
 * --resume, from the cycle born at the first Hopf point, or from the
 * attracting cycle at --from. */
int cli_continue(cli_common *c, const cli_continue_args *a)
{
    const ss_cycle_model *m = cli_cycle_model(c);
    if ((a->equilibrium || a->hopf) && !m->equilibrium_sweep)
        return cli_usage_error(c, "--branch equilibrium and --start hopf "
                                  "need --model smooth (the %s "
                                  "model's steady rotation is always "
                                  "stable)", m->name);
    if (a->equilibrium) {
        if (a->hopf)
            return cli_usage_error(c, "--branch equilibrium with --start "
                                      "hopf: the equilibrium branch is a "
                                      "sweep from --from");
        return equilibrium_branch(c, a, m);
    }
    ss_cycle_model_opts mo;
    cli_cycle_opts(c, &mo);
    mo.skip = a->skip;
    ss_error err = {0, ""};
    ss_cycle_ctx ctx;
    ss_cycle o;
    cli_continue_args a2 = *a;
    int st;
    if (m->cont) { /* collocation: the driver finds its start itself */
        if (a->switch_pd)
            return cli_usage_error(c, "--switch period-doubling follows the "
                                      "doubled cycle on the section map: "
                                      "give --method shooting");
        if (!a->max_points_given)
            a2.max_points = CLI_COLLOCATION_MAX_POINTS;
        return cli_run_continuation(c, &a2, m, &mo, NULL, NULL);
    }
    if (resume.path) {
        /* the start is in the file: no attractor to reach */
        if (resume_load(c, a, m->n))
            return EXIT_USAGE;
        resume.loaded = 1;
        if ((st = m->map_init(&ctx, &c->p, a->param, &mo, &err)))
            return cli_fail(c, &err);
        if (isfinite(resume.first_period) && resume.first_period > 0)
            m->set_bound(&ctx, 10 * resume.first_period);
        st = cli_run_continuation(c, a, m, &mo, &ctx.map, NULL);
        ss_cycle_ctx_release(&ctx);
        return st;
    }
    cli_sigint sig; /* the start's flows; the continuation has its own */
    cli_sigint_begin(&sig);
    if (a->hopf) {
        ss_smooth_hopf h;
        double mu;
        st = m->hopf_start(&c->p, &mo, a->param, a->from, a->to, &h, &mu,
                           &o, &err);
        cli_sigint_end(&sig);
        if (st != SS_OK)
            return cli_fail(c, &err);
        fprintf(stderr, "stickslip continue: Hopf point at %s = %.17g "
                        "(period 2 pi / omega = %.17g); cycle branch from "
                        "%s = %.17g\n", a->param, h.param, h.period,
                a->param, mu);
        a2.from = mu;
        ss_params_set(&c->p, a->param, mu, NULL);
    } else {
        st = m->from_attractor(&c->p, &mo, c->ic, &o, &err);
        cli_sigint_end(&sig);
        if (st != SS_OK)
            return cli_fail(c, &err);
    }
    mo.stop = NULL; /* from here on the continuation's flag */
    mo.on_progress = NULL;
    if (m->cont)
        return cli_run_continuation(c, &a2, m, &mo, NULL, &o);
    if ((st = m->map_init(&ctx, &c->p, a->param, &mo, &err)))
        return cli_fail(c, &err);
    m->set_bound(&ctx, 10 * o.period);
    st = cli_run_continuation(c, &a2, m, &mo, &ctx.map, &o);
    ss_cycle_ctx_release(&ctx);
    return st;
}

/* The table to resume has its --max-points regular rows already: said,
 * and nothing to do. */
static int resume_full(const cli_continue_args *a)
{
    if (resume.regular < a->max_points)
        return 0;
    fprintf(stderr, "stickslip continue: %s already has %d regular points "
                    "(--max-points %d)\n", resume.path, resume.regular,
            a->max_points);
    return 1;
}

/* With --resume (resume.path set by cmd_continue), x0 is ignored: the
 * branch goes on from the file's last regular point. */
int cli_run_continuation(const cli_common *c, const cli_continue_args *a,
                         const ss_cycle_model *m,
                         const ss_cycle_model_opts *mo,
                         const ss_cycle_map *map, const ss_cycle *start)
{
    const double *x0 = start ? start->x : NULL;
    int n = map ? map->n : m->n;
    ss_cont_opts opts = {.from = a->from, .to = a->to,
                         .max_points = a->max_points, .h0 = a->h0,
                         .hmin = a->hmin, .hmax = a->hmax,
                         .stop = &interrupted,
                         .on_point = a->switch_pd ? print_until_pd
                                                  : print_point};
    double mu0 = a->from, again[1 + SS_CONT_NMAX];
    double t0 = cli_seconds();
    ss_cont_state state;
    ss_cont_result res;
    ss_error err = {0, ""};
    int resumed = 0;
    cli_out out;
    printer pr = {NULL, c->json, t0, t0, 0, n, 0, NULL, 0, test_stop_at(),
                  c, &out, 0};
    int colloc = 0;    /* a branch of the model's own driver, resumed */
    ss_cycle_restart rr;
    memset(&out, 0, sizeof out);
    if (resume.path && c->json)
        return cli_usage_error(c, "--resume with --json: only a table can "
                                  "be resumed");
    if (resume.path && !map) {
        if (!m->resume)
            return cli_usage_error(c, "--resume: the %s model's branches "
                                      "are not resumed", m->name);
        if (!resume.loaded && resume_load(c, a, m->n))
            return EXIT_USAGE;
        if (resume_full(a))
            return 0;
        /* from the last regular row b, the way the branch went from the
         * one before, a (the library re-solves both from their section
         * states; b is in the file: not printed again) */
        memset(&rr, 0, sizeof rr);
        rr.mub = resume.mu;
        memcpy(rr.xb, resume.x, sizeof rr.xb);
        rr.Tb = isfinite(resume.period) ? resume.period : 0;
        rr.have_a = resume.have_prev_regular;
        rr.mua = resume.mu2;
        memcpy(rr.xa, resume.x2, sizeof rr.xa);
        rr.T0 = isfinite(resume.first_period) ? resume.first_period : 0;
        rr.mu0 = resume.first_param;
        rr.regular = resume.regular;
        colloc = 1;
    } else if (resume.path) {
        if (!resume.loaded && resume_load(c, a, map->n))
            return EXIT_USAGE;
        if (resume.n != map->n)
            return cli_usage_error(c, "--resume %s: x1..x%d, but this "
                                      "model's section has %d", resume.path,
                                   resume.n, map->n);
        if (resume_verify(c, map))
            return EXIT_USAGE;
        if (resume_full(a))
            return 0;
        if (resume.have_prev_regular) {
            /* from a, the regular point before the last, b, with the step
             * that reached b (ss_cont_resume); a, the special points
             * between, and b are in the file already, and b is computed
             * again: not printed */
            int st = ss_cont_resume(map, resume.x2, resume.mu2, resume.x,
                                    resume.mu, resume.regular, &opts,
                                    &state, &res, &err);
            if (st != SS_OK) {
                fprintf(stderr, "stickslip continue: --resume %s: cannot "
                                "restart the branch at %s = %.17g: %s: %s\n",
                        resume.path, a->param, resume.mu2,
                        ss_status_name(st), err.message);
                ss_cont_result_free(&res);
                return EXIT_FAIL;
            }
            resumed = 1;
            pr.skip = 1;
            again[0] = resume.mu;
            memcpy(again + 1, resume.x, (size_t)n * sizeof *again);
            pr.again = again;
        } else { /* only the start point: start there, as the first run */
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
    if (!colloc)
        pr.f = out.f;
    opts.cb_ctx = &pr;

    /* SIGINT stops the continuation cleanly (the points are kept) */
    interrupted = 0;
    struct sigaction sa, old_int;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);

    pr.pd_seen = 0;
    int st = resumed ? ss_cont_run(&state, &opts, &res, &err)
             : colloc ? m->resume(&c->p, mo, a->param, &rr, &opts, &res,
                                  &err)
             : map   ? ss_continue_cycles(map, x0, mu0, &opts, &res, &err)
                     : m->cont(&c->p, mo, a->param, c->ic, a->hopf, &opts, &res,
                               &err);
    int stop = res.stop_reason;
    if (colloc && !pr.f) {
        /* nothing printed: the file is left as it was where the resume
         * failed; else it is cut after its last regular row */
        int failed = stop != SS_OK && stop != SS_HORIZON
                     && stop != SS_EINTERRUPT;
        if (failed || pr.open_failed || printer_open(&pr)) {
            ss_cont_result_free(&res);
            sigaction(SIGINT, &old_int, NULL);
            if (pr.open_failed)
                return EXIT_USAGE;
            if (stop == SS_EINVAL)
                return cli_usage_error(c, "--resume %s: %s (other -s, "
                                          "--params or --method?)",
                                       resume.path, err.message);
            fprintf(stderr, "stickslip continue: --resume %s: cannot "
                            "restart the branch at %s = %.17g: %s: %s\n",
                    resume.path, a->param, resume.mu, ss_status_name(stop),
                    err.message);
            return EXIT_FAIL;
        }
    }
    ss_pd_switch sw;
    double pd_param = 0;
    size_t at = 0;
    int switched = 0;
    if (a->switch_pd && !map) {
        res.stop_reason = stop = ss_error_set(&err, SS_EINVAL,
            "--switch period-doubling follows the doubled cycle on a "
            "section map; the %s model's continuation has none", m->name);
    } else if (a->switch_pd && stop == SS_EINTERRUPT && pr.pd_seen) {
        pd_param = res.points[res.npoints - 1].param;
        at = res.npoints;
        st = switch_branch(a, map, &res, &opts, &sw, &err);
        stop = st < 0 && st != SS_EINTERRUPT ? st : res.stop_reason;
        switched = st >= 0 || st == SS_EINTERRUPT;
        if (!switched) /* why, as a failure of the run */
            res.stop_reason = stop = st;
    } else if (a->switch_pd && stop != SS_EINTERRUPT)
        fprintf(stderr, "stickslip continue: --switch period-doubling: no "
                        "period doubling on the branch; nothing to switch "
                        "to\n");
    if (c->json)
        cli_write_branch_switched(out.f, &res, stop, err.message,
                                  switched ? &sw : NULL, pd_param, at);
    ss_cont_point last;
    memset(&last, 0, sizeof last);
    int have_last = res.npoints > 0;
    if (have_last)
        last = res.points[res.npoints - 1];
    ss_cont_result_free(&res);
    int rc = 0;
    if (stop == SS_EINTERRUPT) {
        fprintf(stderr, "stickslip continue: interrupted; %zu points kept\n",
                pr.count);
        rc = 130;
    } else if (!have_last && stop != SS_OK) {
        /* a start that failed: no branch, exit 1 with the reason */
        if (err.status == SS_OK)
            err.status = stop;
        rc = cli_fail(c, &err);
    } else if (stop == SS_NEVER || stop == SS_EMAXITER
               || stop == SS_STALLED)
        fprintf(stderr, "stickslip continue: %s\n", err.message);
    else if (stop == SS_HORIZON && have_last)
        note_max_points(&last, pr.count);
    else if (st < 0)
        rc = cli_fail(c, &err);
    if (stop == SS_STALLED && have_last && m->explain
        && m->explain(&last) == SS_STALL_SHOOTING)
        fprintf(stderr, "stickslip continue: note: the %s model's single "
                        "shooting: with multipliers of %.3g the section map "
                        "is too nonlinear there for Newton\n", m->name,
                last.max_abs_multiplier);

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
