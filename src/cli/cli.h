/* cli.h: shared pieces of the stickslip command-line interface.
 * The CLI is a thin layer: it parses, calls libstickslip, and prints.
 * Exit statuses: 0 success, 1 a computation failed (named status on
 * stderr), 2 bad input (nothing on stdout). */
#ifndef SS_CLI_H
#define SS_CLI_H

#include <signal.h>
#include <stdio.h>
#include <getopt.h>
#include <yajl/yajl_gen.h>
#include "stickslip/stickslip.h"

#define EXIT_FAIL 1
#define EXIT_USAGE 2

/* (in the order of the library's table of cycle models, ss_cycle_models) */
typedef enum { MODEL_PIECEWISE, MODEL_SMOOTH } cli_model;

/* Options every command shares. */
typedef struct cli_common {
    const char *cmd;        /* command name, for messages */
    ss_params p;
    double ic[4];
    ss_rule rule;
    cli_model model;
    int json;
    const char *output;     /* -o FILE, or NULL for stdout */
    /* smooth model (--model smooth) */
    const char *stepper;    /* --stepper NAME, NULL: the default */
    double rtol, atol;      /* --rtol, --atol; 0: the default */
    double eps_stick;       /* --eps-stick; < 0: automatic */
    int stats;              /* --stats */
    int smooth_opts_given;  /* any of the above was given */
    /* cycles of the smooth model (orbit, continue): collocation */
    int method_shooting;    /* --method shooting (default collocation) */
    int ntst, ncol;         /* --ntst, --ncol; 0: the defaults */
    double bvp_tol;         /* --tol; 0: the default */
    double mesh_tol;        /* --mesh-tol; 0: the default, < 0: NTST fixed */
    int cycle_opts_given;
} cli_common;

/* getopt_long codes of the shared options (values above 255). */
enum {
    OPT_PARAMS = 256, OPT_IC, OPT_RULE, OPT_MODEL, OPT_JSON, OPT_HELP,
    OPT_FIRST_COMMAND_OPTION = 300
};

#define CLI_COMMON_LONGOPTS                                                \
    {"set", required_argument, NULL, 's'},                                 \
    {"params", required_argument, NULL, OPT_PARAMS},                       \
    {"ic", required_argument, NULL, OPT_IC},                               \
    {"rule", required_argument, NULL, OPT_RULE},                           \
    {"model", required_argument, NULL, OPT_MODEL},                         \
    {"json", no_argument, NULL, OPT_JSON},                                 \
    {"output", required_argument, NULL, 'o'},                              \
    {"help", no_argument, NULL, OPT_HELP}

#define CLI_COMMON_SHORTOPTS "s:o:"

void cli_common_init(cli_common *c, const char *cmd);
/* Seconds on the monotonic clock (progress notes: wall-clock seconds
 * would tick over after a few milliseconds). */
double cli_seconds(void);
/* Handle one shared option; returns 0 if handled, 1 if not a shared option,
 * EXIT_USAGE after printing a message on error. */
int cli_common_option(cli_common *c, int opt, const char *arg);
/* After parsing: cross-checks (S_f > C_f, ...); EXIT_USAGE on error. */
int cli_common_finish(cli_common *c);

/* The smooth-model options of simulate and compare: --stepper, --rtol,
 * --atol, --eps-stick, --stats.  Same return convention as
 * cli_common_option. */
enum { OPT_STEPPER = 280, OPT_RTOL, OPT_ATOL, OPT_EPS_STICK, OPT_STATS };
#define CLI_SMOOTH_LONGOPTS                                                \
    {"stepper", required_argument, NULL, OPT_STEPPER},                     \
    {"rtol", required_argument, NULL, OPT_RTOL},                           \
    {"atol", required_argument, NULL, OPT_ATOL},                           \
    {"eps-stick", required_argument, NULL, OPT_EPS_STICK},                 \
    {"stats", no_argument, NULL, OPT_STATS}
int cli_smooth_option(cli_common *c, int opt, const char *arg);
/* The cycle options of orbit and continue (smooth model): --method,
 * --ntst, --ncol, --tol, --mesh-tol (flag CLI_CYCLE of cli_parse;
 * cycle_opts.c). */
enum { OPT_METHOD = 290, OPT_NTST, OPT_NCOL, OPT_BVP_TOL, OPT_MESH_TOL };
#define CLI_CYCLE_LONGOPTS                                                 \
    {"method", required_argument, NULL, OPT_METHOD},                       \
    {"ntst", required_argument, NULL, OPT_NTST},                           \
    {"ncol", required_argument, NULL, OPT_NCOL},                           \
    {"tol", required_argument, NULL, OPT_BVP_TOL},                         \
    {"mesh-tol", required_argument, NULL, OPT_MESH_TOL}
int cli_cycle_option(cli_common *c, int opt, const char *arg);
extern const char cli_cycle_help[];
/* Options of a smooth run from the command line's. */
void cli_smooth_options_from(const cli_common *c, ss_smooth_options *o);
extern const char cli_smooth_help[];

/* Message helpers: "stickslip CMD: ..." on stderr. */
int cli_usage_error(const cli_common *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
int cli_fail(const cli_common *c, const ss_error *err);
/* Report an unknown option or a missing argument from getopt. */
int cli_bad_option(const cli_common *c, char **argv);

/* A command's own options: 0 handled, 1 not one of them, EXIT_USAGE after
 * a message.  Called before the shared ones, so it may also refuse one. */
typedef int (*cli_option_fn)(cli_common *c, int opt, const char *arg,
                             void *ctx);
enum {
    CLI_SMOOTH = 1,      /* the smooth model's options and help */
    CLI_NO_STATS = 2,    /* ... but not --stats */
    CLI_OPERANDS = 4,    /* operands allowed: from argv[optind] on */
    CLI_CYCLE = 8        /* the smooth cycles' options and help */
};
/* The option loop every command shares: --help (its text, the shared
 * options' and, with CLI_SMOOTH, the smooth model's), the command's own
 * options (own, may be NULL), the shared ones, the smooth model's.  -1:
 * parsed, go on (optind at the first operand); 0: --help was printed;
 * EXIT_USAGE: refused, with a message.  cli_common_finish stays the
 * caller's (after its own cross-checks). */
int cli_parse(cli_common *c, int argc, char **argv,
              const struct option *longopts, const char *help, int flags,
              cli_option_fn own, void *ctx);

/* Whole numbers and durations of options, with the message that names the
 * option: 0, or EXIT_USAGE after the message. */
int cli_parse_count(const cli_common *c, const char *opt, const char *arg,
                    double lo, double hi, double *v);
int cli_parse_seconds(const cli_common *c, const char *opt, const char *arg,
                      int zero_ok, double *v);

/* Split text at ':' into exactly n fields, in buf (size bytes, which the
 * fields point into); 0, or -1 when text is too long or has another
 * number of fields. */
int cli_split(const char *text, char *buf, size_t size, char **field, int n);

/* Parse a whole string as a finite number; 0 on success. */
int cli_parse_double(const char *text, double *v);
/* Parse a comma-separated list of exactly n numbers. */
int cli_parse_list(const char *text, double *v, int n);

/* Output: stdout, or a temporary file renamed into place on success. */
typedef struct cli_out {
    FILE *f;
    char *final_path, *tmp_path;
} cli_out;
int cli_out_open(cli_out *o, const cli_common *c);
int cli_out_close(cli_out *o, int ok);    /* rename if ok, else remove */
/* mkstemp(tmpl), the file's mode then 0666 less the umask (as fopen's),
 * not mkstemp's 0600; -1 with errno. */
int cli_mkstemp(char *tmpl);
/* Why a file cannot be created at path (errno e), in buf: a missing
 * directory named as such. */
const char *cli_create_failure(const char *path, int e, char *buf,
                               size_t n);

/* Number as %.17g (on a terminal %.10g: cli_on_screen), then a tab or,
 * last, a newline; JSON generator writing to a FILE. */
int cli_on_screen(FILE *f);
void cli_num(FILE *f, double v);
void cli_tsv_num(FILE *f, double v, int last);
yajl_gen cli_json_open(FILE *f);
void cli_json_num(yajl_gen g, double v);
void cli_json_str(yajl_gen g, const char *s);
void cli_json_key(yajl_gen g, const char *key);
void cli_json_close(yajl_gen g);
/* The shapes every command writes alike (doc/stickslip.schema.json): a
 * phase sequence given as text ("stick slip+") as an array of its words,
 * and a multiplier {re, im, abs, trivial} (trivial: exactly 0 by the
 * model, a boolean). */
void cli_json_sequence(yajl_gen g, const char *text);
void cli_json_multiplier(yajl_gen g, double re, double im, int trivial);

/* Help text of the shared options. */
extern const char cli_common_help[];

/* Continuation arguments shared by both models. */
typedef struct cli_continue_args {
    const char *param;
    double from, to;
    int equilibrium, hopf;
    int max_points, skip;
    double h0, hmin, hmax;    /* --step, --step-min, --step-max (AUTO's DS,
                               * DSMIN, DSMAX); 0: the library's */
    int switch_pd;            /* --switch period-doubling */
    int max_points_given;     /* --max-points was given */
} cli_continue_args;

/* The guard on a collocation branch's points when --max-points is not
 * given: the W branch to 1e7 takes 6381 (its seven narrow fold pairs). */
#define CLI_COLLOCATION_MAX_POINTS 20000

/* The cycle model behind orbit, poincare and continue (piecewise; smooth:
 * collocation, or with --method shooting the section map), and its
 * settings from the common options. */
const ss_cycle_model *cli_cycle_model(const cli_common *c);
void cli_cycle_opts(const cli_common *c, ss_cycle_model_opts *o);

/* A cycle as orbit prints it: JSON (doc/stickslip.schema.json, "orbit")
 * or one TSV row with its header; the section state as the absolute
 * frame has it (m->to_state). */
int cli_write_cycle(FILE *f, int json, const ss_params *p,
                    const ss_cycle_model *m, const ss_cycle *c);
/* orbit as the CLI and the shell run it: the attracting cycle (after
 * skip transient returns) or Newton from guess (NULL: none), m returns a
 * cycle, written to the output (-o) or stdout. */
int cli_orbit(const cli_common *c, int skip, int m, const double *guess);
/* One row of the poincare table (n t tau alpha_dev alpha_dot theta_dev),
 * as TSV on f or, when g is non-NULL, as a JSON object; row NULL: the
 * TSV header line naming the columns. */
void cli_poincare_row(FILE *f, yajl_gen g, const double row[6]);
/* Run a branch of model m (with its options mo) through map (NULL: the
 * model's own driver from start), writing it as it comes; with --resume
 * (cmd_continue.c) start is ignored: the branch goes on from the file. */
int cli_run_continuation(const cli_common *c, const cli_continue_args *a,
                         const ss_cycle_model *m,
                         const ss_cycle_model_opts *mo,
                         const ss_cycle_map *map, const ss_cycle *start);
/* continue as the CLI and the shell run it (the equilibrium branch, the
 * Hopf start, the attractor), written to the output or stdout. */
int cli_continue(cli_common *c, const cli_continue_args *a);
void cli_write_branch(FILE *f, const ss_cont_result *res, int stop_status,
                      const char *stop_message);
/* The same with the switch of --switch period-doubling: points from
 * `at` on are the doubled cycle's (sw NULL: no switch). */
void cli_write_branch_switched(FILE *f, const ss_cont_result *res,
                               int stop_status, const char *stop_message,
                               const ss_pd_switch *sw, double pd_param,
                               size_t at);

/* The smooth model's simulate (cmd_smooth_simulate.c). */
int cli_smooth_simulate(cli_common *c, double t_end, double h,
                        int events_only);

/* SIGINT as a stop request (interrupt.c): between begin and end, SIGINT
 * sets cli_interrupted (cleared by begin), to be passed to the library as
 * its stop flag; end restores the handler begin replaced. */
extern volatile sig_atomic_t cli_interrupted;
typedef struct cli_sigint {
    struct sigaction old;
    int active;
} cli_sigint;
void cli_sigint_begin(cli_sigint *s);
void cli_sigint_end(cli_sigint *s);
#define EXIT_INTERRUPT 130 /* 128 + SIGINT */
/* Progress lines on stderr: due once a second from the first second on. */
typedef struct cli_progress {
    double start, last;
} cli_progress;
void cli_progress_init(cli_progress *p);
int cli_progress_due(cli_progress *p);

int cmd_eig(int argc, char **argv);
int cmd_curve(int argc, char **argv);
/* The table of stickslip curve: x y period residual branch x1 x2 x3. */
void cli_write_curve(FILE *f, const char *xname, const char *yname,
                     const ss_curve_result *r);
int cmd_simulate(int argc, char **argv);
int cmd_poincare(int argc, char **argv);
int cmd_orbit(int argc, char **argv);
int cmd_continue(int argc, char **argv);
int cmd_compare(int argc, char **argv);
int cmd_map(int argc, char **argv);
int cmd_merge(int argc, char **argv);
int cmd_shell(int argc, char **argv);

#endif
