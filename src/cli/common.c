/* common.c: options shared by every command: -s, --params, --ic, --rule,
 * --model, --json, -o.
 *
 * Bad input is refused before any computation, with a message naming it:
 * a parameter file must be a regular file of at most 1 MiB without NUL
 * bytes (a pipe or a device such as /dev/zero could be read forever, and
 * the library's line reader cannot see a NUL); -o must name a place where
 * a file can be created, checked by creating and removing a temporary
 * there, so that an unwritable output is reported before a long run, not
 * after it. */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"

#define PARAMS_FILE_MAX (1L << 20)

const char cli_common_help[] =
    "  -s, --set NAME=VALUE   set a parameter (repeatable); names:\n"
    "                         J_T J_B k W Omega_0 kappa_p kappa_i beta_v\n"
    "                         C_f S_f beta A B (SI units, Table 2 defaults)\n"
    "      --params FILE      read NAME = VALUE lines ('#' comments)\n"
    "      --ic A,AD,TH,THD   initial alpha, alpha_dot, theta, theta_dot\n"
    "                         (default 0,0,0,0: the bit starts stuck)\n"
    "      --rule paper|static  stick rule at theta_dot = 0 (default paper)\n"
    "      --model piecewise|smooth  friction model (default piecewise)\n"
    "      --json             one JSON document instead of a table\n"
    "  -o, --output FILE      write to FILE (atomically) instead of stdout\n"
    "      --help             this help\n";

void cli_common_init(cli_common *c, const char *cmd)
{
    memset(c, 0, sizeof *c);
    c->cmd = cmd;
    ss_params_default(&c->p);
    c->rule = SS_RULE_PAPER;
    c->model = MODEL_PIECEWISE;
    c->eps_stick = -1;
}

int cli_usage_error(const cli_common *c, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "stickslip %s: ", c->cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return EXIT_USAGE;
}

int cli_fail(const cli_common *c, const ss_error *err)
{
    fprintf(stderr, "stickslip %s: %s: %s\n", c->cmd,
            ss_status_name(err->status), err->message);
    return err->status == SS_EINVAL ? EXIT_USAGE
         : err->status == SS_EINTERRUPT ? EXIT_INTERRUPT : EXIT_FAIL;
}

/* Is the short option ch in the cluster arg ("-xs")? */
static int in_cluster(const char *arg, int ch)
{
    return arg && arg[0] == '-' && arg[1] != '-' && arg[1]
           && strchr(arg + 1, ch);
}

/* getopt_long leaves optind past the element for a long option, but on it
 * for a short one inside a cluster ("-xs"); optopt is the short option, the
 * long option's value, or 0 for an unknown long option. */
int cli_bad_option(const cli_common *c, char **argv)
{
    const char *prev = optind > 0 ? argv[optind - 1] : NULL;
    const char *cur = argv[optind];
    if (optopt > 0 && optopt < 256
        && (in_cluster(prev, optopt) || in_cluster(cur, optopt))) {
        if (strchr(CLI_COMMON_SHORTOPTS, optopt))
            return cli_usage_error(c, "option -%c needs an argument (see "
                                      "stickslip %s --help)", optopt,
                                   c->cmd);
        return cli_usage_error(c, "unknown option -%c (see stickslip %s "
                                  "--help)", optopt, c->cmd);
    }
    if (!prev)
        prev = "?";
    int n = (int)strcspn(prev, "=");
    if (optopt == 0)
        return cli_usage_error(c, "unknown or ambiguous option '%.*s' (see "
                                  "stickslip %s --help)", n, prev, c->cmd);
    if (prev[n] == '=')
        return cli_usage_error(c, "option '%.*s' takes no argument (see "
                                  "stickslip %s --help)", n, prev, c->cmd);
    return cli_usage_error(c, "option '%s' needs an argument (see "
                              "stickslip %s --help)", prev, c->cmd);
}

int cli_parse_double(const char *text, double *v)
{
    char *end;
    if (!text || !*text)
        return -1;
    /* decimal only, as parameter values (params.c): no 0x10, nor " 0x10"
     * (strtod skips leading blanks) */
    const char *t = text;
    while (isspace((unsigned char)*t))
        t++;
    const char *digits = t + (*t == '+' || *t == '-');
    if (digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X'))
        return -1;
    errno = 0;
    *v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(*v) ||
        (errno == ERANGE && fabs(*v) > 1))
        return -1;
    return 0;
}

/* All or nothing: v is written only when the whole list is good. */
int cli_parse_list(const char *text, double *v, int n)
{
    char buf[512];
    double w[16];
    if (!text || strlen(text) >= sizeof buf || n < 1 || n > 16)
        return -1;
    strcpy(buf, text);
    char *s = buf;
    for (int i = 0; i < n; i++) {
        char *comma = strchr(s, ',');
        if ((i < n - 1) != (comma != NULL))
            return -1;
        if (comma)
            *comma = '\0';
        if (cli_parse_double(s, &w[i]) != 0)
            return -1;
        s = comma ? comma + 1 : s;
    }
    memcpy(v, w, (size_t)n * sizeof *v);
    return 0;
}

/* Refuse what ss_params_read_file should not be given: anything but a
 * regular file, a file over PARAMS_FILE_MAX, a NUL byte (binary data). */
static int check_params_file(const cli_common *c, const char *path)
{
    /* O_NONBLOCK: opening a FIFO must not wait for a writer */
    int fd = open(path, O_RDONLY | O_NOCTTY | O_NONBLOCK);
    FILE *f = fd >= 0 ? fdopen(fd, "r") : NULL;
    if (!f) {
        int e = errno;
        if (fd >= 0)
            close(fd);
        return cli_usage_error(c, "--params %s: cannot open: %s", path,
                               strerror(e));
    }
    struct stat sb;
    int r = 0;
    if (fstat(fd, &sb) != 0)
        r = cli_usage_error(c, "--params %s: %s", path, strerror(errno));
    else if (S_ISDIR(sb.st_mode))
        r = cli_usage_error(c, "--params %s: is a directory", path);
    else if (!S_ISREG(sb.st_mode))
        r = cli_usage_error(c, "--params %s: not a regular file (pipes and "
                               "devices are not read)", path);
    else if (sb.st_size > PARAMS_FILE_MAX)
        r = cli_usage_error(c, "--params %s: %lld bytes is too large for a "
                               "parameter file (at most %ld)", path,
                            (long long)sb.st_size, PARAMS_FILE_MAX);
    long line = 1;
    int ch;
    while (r == 0 && (ch = getc(f)) != EOF) {
        if (ch == '\n')
            line++;
        else if (ch == '\0')
            r = cli_usage_error(c, "--params %s:%ld: binary data (a NUL "
                                   "byte)", path, line);
    }
    if (r == 0 && ferror(f))
        r = cli_usage_error(c, "--params %s: cannot read: %s", path,
                            strerror(errno));
    fclose(f);
    return r;
}

/* Can -o's file be written?  A directory cannot; a device or a pipe is
 * written directly (output.c); otherwise a temporary is created beside it
 * and removed (with the signals that would leave it behind blocked). */
static int check_output(const cli_common *c)
{
    const char *path = c->output;
    struct stat sb;
    if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        if (S_ISDIR(sb.st_mode))
            return cli_usage_error(c, "-o %s: is a directory", path);
        if (S_ISFIFO(sb.st_mode))
            return 0;
        int fd = open(path, O_WRONLY | O_NOCTTY | O_NONBLOCK);
        if (fd < 0)
            return cli_usage_error(c, "-o %s: cannot write: %s", path,
                                   strerror(errno));
        close(fd);
        return 0;
    }
    size_t n = strlen(path);
    if (n + 16 > 4096)
        return cli_usage_error(c, "-o %.40s...: file name too long", path);
    char *probe = malloc(n + 16);
    if (!probe)
        return cli_usage_error(c, "out of memory");
    snprintf(probe, n + 16, "%s.tmp.XXXXXX", path);
    sigset_t set, old;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    sigprocmask(SIG_BLOCK, &set, &old);
    int fd = mkstemp(probe), e = errno;
    if (fd >= 0) {
        close(fd);
        unlink(probe);
    }
    sigprocmask(SIG_SETMASK, &old, NULL);
    free(probe);
    char why[512];
    if (fd < 0)
        return cli_usage_error(c, "-o %s: cannot create a file there: %s",
                               path, cli_create_failure(path, e, why,
                                                        sizeof why));
    return 0;
}

int cli_common_option(cli_common *c, int opt, const char *arg)
{
    ss_error err;
    switch (opt) {
    case 's':
        if (ss_params_assign(&c->p, arg, &err) != SS_OK)
            return cli_usage_error(c, "-s %s: %s", arg, err.message);
        return 0;
    case OPT_PARAMS:
        if (check_params_file(c, arg))
            return EXIT_USAGE;
        if (ss_params_read_file(&c->p, arg, &err) != SS_OK)
            return cli_usage_error(c, "--params: %s", err.message);
        return 0;
    case OPT_IC:
        if (cli_parse_list(arg, c->ic, 4) != 0)
            return cli_usage_error(c, "--ic '%s': expected four finite "
                                      "numbers alpha,alpha_dot,theta,"
                                      "theta_dot", arg);
        return 0;
    case OPT_RULE:
        if (ss_rule_parse(arg, &c->rule) != SS_OK)
            return cli_usage_error(c, "--rule '%s': expected paper or static",
                                   arg);
        return 0;
    case OPT_MODEL:
        if (strcmp(arg, "piecewise") == 0)
            c->model = MODEL_PIECEWISE;
        else if (strcmp(arg, "smooth") == 0)
            c->model = MODEL_SMOOTH;
        else
            return cli_usage_error(c, "--model '%s': expected piecewise or "
                                      "smooth", arg);
        return 0;
    case OPT_JSON:
        c->json = 1;
        return 0;
    case 'o':
        if (!*arg)
            return cli_usage_error(c, "-o: empty file name");
        if (c->output)
            return cli_usage_error(c, "-o given twice ('%s' and '%s')",
                                   c->output, arg);
        c->output = arg;
        return 0;
    default:
        return 1;
    }
}

int cli_common_finish(cli_common *c)
{
    ss_error err;
    if (ss_params_check(&c->p, &err) != SS_OK)
        return cli_usage_error(c, "%s", err.message);
    if (c->output && check_output(c))
        return EXIT_USAGE;
    return 0;
}

double cli_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The piecewise model, or the smooth one's cycles by collocation (the
 * default) or by shooting on the section map (--method shooting). */
const ss_cycle_model *cli_cycle_model(const cli_common *c)
{
    if (c->model == MODEL_SMOOTH)
        return c->method_shooting ? ss_cycle_smooth : ss_cycle_collocation;
    return ss_cycle_piecewise;
}

/* A progress line a second (stderr) from a cycle search's long flow. */
typedef struct cycle_progress_ctx {
    const char *cmd;
    int piecewise; /* its calls count stick onsets, not steps */
    cli_progress pr;
} cycle_progress_ctx;

static cycle_progress_ctx cycle_progress_state;

static int cycle_progress(double t, double t_max, unsigned long steps,
                          void *ctx)
{
    cycle_progress_ctx *p = ctx;
    if (!cli_progress_due(&p->pr))
        return 0;
    if (p->piecewise)
        fprintf(stderr, "stickslip %s: transient at t = %.6g s, %lu stick "
                        "onsets (Ctrl-C stops)\n", p->cmd, t, steps);
    else
        fprintf(stderr, "stickslip %s: flow at t = %.6g of %.6g s, %lu "
                        "steps\n", p->cmd, t, t_max, steps);
    return 0;
}

/* The model's settings from the command line, with SIGINT (cli_interrupted,
 * armed by cli_sigint_begin) and a progress line a second for its flows. */
void cli_cycle_opts(const cli_common *c, ss_cycle_model_opts *o)
{
    ss_cycle_model_opts_default(o);
    cycle_progress_state.cmd = c->cmd;
    cycle_progress_state.piecewise = c->model != MODEL_SMOOTH;
    cli_progress_init(&cycle_progress_state.pr);
    o->ntst = c->ntst;
    o->ncol = c->ncol;
    o->bvp_tol = c->bvp_tol;
    o->mesh_tol = c->mesh_tol;
    o->stop = &cli_interrupted;
    o->on_progress = cycle_progress;
    o->progress_ctx = &cycle_progress_state;
    o->rule = c->rule;
    o->rtol = c->rtol;
    o->atol = c->atol;
    o->eps_stick = c->eps_stick;
}
