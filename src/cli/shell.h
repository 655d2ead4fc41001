/* shell.h: private to src/cli/shell*.c: `stickslip shell`, an interactive
 * continuation session in the manner of AUTO-07p's Python shell, without
 * its constants files: the state is a parameter set, a model, a stick rule,
 * an initial state and the branches computed so far, with their labelled
 * points numbered 1, 2, ... (AUTO's LAB) across all branches.
 *
 * Files: shell.c (entry point, line reading, dispatch, save/load),
 * shell_cmds.c (the commands), shell_plot.c (gnuplot), shell_complete.c
 * (readline completion).  Commands print tables on stdout in the CLI's
 * conventions (one '#' header, tab-separated, %.17g) and messages on stderr
 * through sh_error / sh_note. */
#ifndef SS_CLI_SHELL_H
#define SS_CLI_SHELL_H

#include <signal.h>
#include <stddef.h>
#include "cli.h"

#define SH_MAXARGS 32

/* Set by the SIGINT handler; also the continuation's stop flag. */
extern volatile sig_atomic_t sh_interrupted;
/* (Re)install that handler (after the CLI's code replaced it). */
void sh_sigint_install(void);

typedef struct sh_branch {
    int id;                     /* 1, 2, ... */
    char param[16];             /* the parameter continued */
    ss_params base;             /* parameters, param = its start value */
    ss_rule rule;
    const ss_cycle_model *model;    /* the branch's model and its settings */
    ss_cycle_model_opts mopts;
    double from, to;            /* start value and target */
    double max_period;
    int max_points;
    char origin[48];            /* "continue" or "from LAB" */
    int returns;                /* returns per cycle: 1, or 2, 4 on a
                                 * branch switched at a period doubling
                                 * (a fixed point of P o P, ...) */
    ss_cont_result res;
    int stop_status;            /* res.stop_reason */
    char stop_message[256];
} sh_branch;

typedef struct sh_label {
    int lab;                    /* 1, 2, ... */
    size_t branch;              /* index into branches */
    size_t point;               /* index into that branch's points */
    const char *type;           /* "start", "end" or the library's label */
} sh_label;

typedef struct sh_session {
    /* what the next computation uses */
    ss_params p;
    ss_rule rule;
    cli_model model;
    double ic[4];
    int max_points, skip, returns;
    double h0, hmin, hmax;      /* continuation steps (ds, dsmin, dsmax;
                                 * 0: the library's) */
    double t_end, dt_out;
    /* results */
    sh_branch *branches;
    size_t nbranches, capb;
    sh_label *labels;
    size_t nlabels, capl;
    /* the commands that ran (or changed the state), for save */
    char **log;
    size_t nlog, caplog;
    char record[1024];          /* a command's own replacement for its line
                                 * in the log ("" = the line as typed; may
                                 * hold several lines) */
    int norecord;               /* set by a command: leave it out */
    /* how the session runs */
    int interactive, keep_going, depth, quit, failures;
    const char *where;          /* "<stdin>", a file name, or NULL */
    long lineno;
    const char *cmd;            /* the command running, for messages */
} sh_session;

typedef int (*sh_fn)(sh_session *s, int argc, char **argv);

typedef struct sh_command {
    const char *name, *synopsis, *summary, *help;
    sh_fn run;
} sh_command;

extern const sh_command sh_commands[];
extern const size_t sh_ncommands;
const sh_command *sh_find_command(const char *name);

/* Messages on stderr: "stickslip shell: [FILE:LINE: ][CMD: ]...".
 * sh_error returns 1 (the command failed); sh_fail adds the status name. */
int sh_error(const sh_session *s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
int sh_fail(const sh_session *s, const ss_error *err);
void sh_note(const sh_session *s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Run one line (comments and blank lines are no-ops); 0 or 1 (failed). */
int sh_run_line(sh_session *s, const char *line);
/* Run a script file; 0, or 1 if a command failed (stops there unless
 * keep_going). */
int sh_run_file(sh_session *s, const char *path);
/* Write the log as a script. */
int sh_save(sh_session *s, const char *path);

/* Shell settings (not model parameters): max_points skip returns t_end
 * dt_out. */
extern const char *const sh_setting_names[];
/* Words completed after a command (NULL-terminated lists). */
extern const char *const sh_model_words[], *const sh_rule_words[],
    *const sh_plot_words[];

/* Session state helpers (shell_cmds.c). */
void sh_session_init(sh_session *s);
void sh_session_free(sh_session *s);
int sh_parse_int(const char *text, long lo, long hi, long *v);
/* The label numbered lab, or NULL. */
const sh_label *sh_find_label(const sh_session *s, long lab);
/* The piecewise cycle of the session (from the initial state after `skip`
 * stick onsets, Newton) or, with label, at a labelled point (the return
 * map at its section state, as the continuation converged it); p and rule
 * receive the parameters used.  0, or 1 after a message. */
int sh_orbit(sh_session *s, const char *label, ss_params *p, ss_rule *rule,
             ss_orbit *o);
/* A cli_common for the CLI's entry points (smooth model). */
void sh_common(const sh_session *s, cli_common *c, const char *cmd);

/* Plotting (shell_plot.c). */
int sh_cmd_plot(sh_session *s, int argc, char **argv);
/* Install the readline completion (shell_complete.c). */
void sh_complete_init(const sh_session *s);

#endif
