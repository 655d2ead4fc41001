/* shell.c: `stickslip shell`: read commands from a terminal (GNU readline,
 * with history and completion) or from a file or pipe, run them, and keep
 * the log that `save` writes back as a script.
 *
 * Reading from a terminal uses readline's callback interface under
 * select(2), so that SIGINT is handled in one place: our handler only sets
 * sh_interrupted (async-signal-safe); at the prompt the main loop then
 * throws the partial line away and prompts again, and during a command the
 * same flag is the continuation's stop flag (ss_cont_opts.stop), so a
 * running continuation stops cleanly with its points kept.
 *
 * From a file or a pipe there is no prompt and no readline.  The shell stops
 * at the first failing command with status 1; with --keep-going it runs
 * every command and exits 1 if any failed.  SIGINT there stops the script
 * (status 130) after the command running has stopped. */
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <unistd.h>
#include <readline/readline.h>
#include <readline/history.h>
#include "shell.h"

volatile sig_atomic_t sh_interrupted;
static volatile sig_atomic_t resized;

static void on_sigint(int sig)
{
    (void)sig;
    sh_interrupted = 1;
}

static void on_sigwinch(int sig)
{
    (void)sig;
    resized = 1;
}

void sh_sigint_install(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: select and read return EINTR */
    sigaction(SIGINT, &sa, NULL);
}

/* ---- messages ---------------------------------------------------------- */

static void vmessage(const sh_session *s, const char *fmt, va_list ap)
{
    fflush(stdout); /* keep a terminal's lines in order */
    fputs("stickslip shell: ", stderr);
    if (s->where)
        fprintf(stderr, "%s:%ld: ", s->where, s->lineno);
    if (s->cmd)
        fprintf(stderr, "%s: ", s->cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

int sh_error(const sh_session *s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmessage(s, fmt, ap);
    va_end(ap);
    return 1;
}

void sh_note(const sh_session *s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vmessage(s, fmt, ap);
    va_end(ap);
}

int sh_fail(const sh_session *s, const ss_error *err)
{
    return sh_error(s, "%s: %s", ss_status_name(err->status),
                    err->message[0] ? err->message
                                    : ss_status_message(err->status));
}

/* ---- one line ---------------------------------------------------------- */

/* Split buf in place into words: blanks separate, '...' and "..." quote,
 * an unquoted '#' at the start of a word begins a comment.  Returns the
 * number of words, -1 for an unbalanced quote, -2 for too many words. */
static int split_words(char *buf, char **argv, int max)
{
    int argc = 0;
    char *r = buf, *w = buf;
    for (;;) {
        while (*r == ' ' || *r == '\t' || *r == '\r' || *r == '\n')
            r++;
        if (*r == '\0' || *r == '#')
            return argc;
        if (argc == max)
            return -2;
        argv[argc++] = w;
        char quote = 0;
        for (; *r; r++) {
            if (quote) {
                if (*r == quote)
                    quote = 0;
                else
                    *w++ = *r;
            } else if (*r == '\'' || *r == '"')
                quote = *r;
            else if (*r == ' ' || *r == '\t' || *r == '\r' || *r == '\n')
                break;
            else
                *w++ = *r;
        }
        if (quote)
            return -1;
        int end = *r == '\0';
        *w++ = '\0';
        if (end)
            return argc;
        r++;
    }
}

static int log_add(sh_session *s, const char *line)
{
    if (s->nlog == s->caplog) {
        size_t cap = s->caplog ? 2 * s->caplog : 64;
        char **l = realloc(s->log, cap * sizeof *l);
        if (!l)
            return -1;
        s->log = l;
        s->caplog = cap;
    }
    char *copy = strdup(line);
    if (!copy)
        return -1;
    s->log[s->nlog++] = copy;
    return 0;
}

int sh_run_line(sh_session *s, const char *line)
{
    char buf[4096], *argv[SH_MAXARGS + 1];
    size_t len = strlen(line);
    while (len && (line[len - 1] == '\n' || line[len - 1] == '\r'
                   || line[len - 1] == ' ' || line[len - 1] == '\t'))
        len--;
    while (len && (*line == ' ' || *line == '\t'))
        line++, len--;
    if (len >= sizeof buf) {
        s->failures++;
        return sh_error(s, "line too long (at most %zu characters)",
                        sizeof buf - 1);
    }
    memcpy(buf, line, len);
    buf[len] = '\0';
    char trimmed[sizeof buf];
    memcpy(trimmed, buf, len + 1);
    int argc = split_words(buf, argv, SH_MAXARGS);
    if (argc == 0)
        return 0;
    if (argc < 0) {
        s->failures++;
        return sh_error(s, argc == -1 ? "unbalanced quote"
                                      : "too many words (at most %d)",
                        SH_MAXARGS);
    }
    argv[argc] = NULL;
    const sh_command *c = sh_find_command(argv[0]);
    if (!c) {
        s->failures++;
        return sh_error(s, "unknown command '%s' (type help for the list)",
                        argv[0]);
    }
    s->cmd = c->name;
    s->record[0] = '\0';
    s->norecord = 0;
    int rc = c->run(s, argc, argv) ? 1 : 0;
    fflush(stdout);
    s->cmd = NULL;
    if (rc == 0 && !s->norecord
        && log_add(s, s->record[0] ? s->record : trimmed) != 0)
        rc = sh_error(s, "out of memory (the command ran but is not logged "
                         "for save)");
    if (rc)
        s->failures++;
    return rc;
}

/* ---- scripts ----------------------------------------------------------- */

static int run_stream(sh_session *s, FILE *f, const char *name)
{
    const char *where = s->where;
    long lineno = s->lineno;
    char *line = NULL;
    size_t cap = 0;
    int rc = 0;
    s->where = name;
    s->lineno = 0;
    for (;;) {
        errno = 0;
        ssize_t n = getline(&line, &cap, f);
        if (n < 0) {
            if (errno == EINTR || sh_interrupted)
                rc = 1;
            else if (ferror(f))
                rc = sh_error(s, "cannot read: %s", strerror(errno));
            break;
        }
        s->lineno++;
        if (memchr(line, '\0', (size_t)n)) {
            rc = sh_error(s, "binary data");
            s->failures++;
            if (!s->keep_going)
                break;
            continue;
        }
        if (sh_run_line(s, line) != 0) {
            rc = 1;
            if (!s->keep_going)
                break;
        }
        if (s->quit || sh_interrupted)
            break;
    }
    if (sh_interrupted)
        rc = 1;
    free(line);
    s->where = where;
    s->lineno = lineno;
    return rc;
}

int sh_run_file(sh_session *s, const char *path)
{
    if (s->depth >= 16)
        return sh_error(s, "%s: scripts nested more than 16 deep", path);
    FILE *f = fopen(path, "r");
    if (!f)
        return sh_error(s, "SS_EIO: cannot open '%s': %s", path,
                        strerror(errno));
    const char *cmd = s->cmd;
    s->cmd = NULL;
    s->depth++;
    int rc = run_stream(s, f, path);
    s->depth--;
    s->cmd = cmd;
    fclose(f);
    return rc;
}

int sh_save(sh_session *s, const char *path)
{
    size_t n = strlen(path);
    char *tmp = malloc(n + 16);
    if (!tmp)
        return sh_error(s, "out of memory");
    snprintf(tmp, n + 16, "%s.tmp.XXXXXX", path);
    int fd = cli_mkstemp(tmp);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        int e = errno;
        char why[512];
        if (fd >= 0)
            close(fd), unlink(tmp);
        free(tmp);
        return sh_error(s, "SS_EIO: cannot write '%s': %s", path,
                        cli_create_failure(path, e, why, sizeof why));
    }
    fprintf(f, "# stickslip shell session (stickslip %s); replay with\n"
               "#   stickslip shell < FILE   or   load FILE\n",
            SS_VERSION_STRING);
    for (size_t i = 0; i < s->nlog; i++)
        fprintf(f, "%s\n", s->log[i]);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        free(tmp);
        return sh_error(s, "SS_EIO: cannot write '%s': %s", path,
                        strerror(e));
    }
    free(tmp);
    return 0;
}

/* ---- the terminal ------------------------------------------------------ */

static const char prompt[] = "stickslip> ";
static char *tty_line;
static int tty_done;

static void on_line(char *line)
{
    rl_callback_handler_remove(); /* no prompt until the command has run */
    tty_line = line;
    tty_done = 1;
}

/* One line from the terminal (malloc'd), or NULL at EOF.  SIGINT and
 * SIGWINCH are blocked except inside pselect, so that one arriving while
 * readline handles a key is seen before the next wait, not lost in it. */
static char *read_tty(void)
{
    sigset_t block, wait_mask;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGWINCH);
    sigprocmask(SIG_BLOCK, &block, &wait_mask);
    sigdelset(&wait_mask, SIGINT);
    sigdelset(&wait_mask, SIGWINCH);
    tty_done = 0;
    tty_line = NULL;
    sh_interrupted = 0;
    rl_callback_handler_install(prompt, on_line);
    int fd = fileno(rl_instream ? rl_instream : stdin);
    while (!tty_done) {
        if (resized) {
            resized = 0;
            rl_resize_terminal();
        }
        if (sh_interrupted) { /* Ctrl-C: drop the line, prompt again */
            sh_interrupted = 0;
            rl_free_line_state();
            rl_callback_sigcleanup();
            rl_callback_handler_remove();
            fputs("^C\n", rl_outstream ? rl_outstream : stdout);
            rl_callback_handler_install(prompt, on_line);
        }
        fd_set fds;
        FD_ZERO(&fds);
        FD_SET(fd, &fds);
        int r = pselect(fd + 1, &fds, NULL, NULL, NULL, &wait_mask);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            rl_callback_handler_remove();
            break;
        }
        rl_callback_read_char();
    }
    sigprocmask(SIG_UNBLOCK, &block, NULL); /* a command can be stopped */
    return tty_line;
}

static char *history_path(void)
{
    const char *h = getenv("STICKSLIP_HISTORY");
    if (h && *h)
        return strdup(h);
    const char *home = getenv("HOME");
    if (!home || !*home)
        return NULL;
    size_t n = strlen(home) + sizeof "/.stickslip_history";
    char *p = malloc(n);
    if (p)
        snprintf(p, n, "%s/.stickslip_history", home);
    return p;
}

static int run_tty(sh_session *s)
{
    char *hist = history_path();
    int hist_warned = 0;
    rl_readline_name = "stickslip";
    rl_catch_signals = 0; /* SIGINT and SIGWINCH are ours (read_tty) */
    rl_catch_sigwinch = 0;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigwinch;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGWINCH, &sa, NULL);
    if (!isatty(1))
        rl_outstream = stderr; /* keep stdout for tables */
    sh_complete_init(s);
    using_history();
    stifle_history(1000);
    if (hist)
        read_history(hist); /* a missing or unreadable file is no error */
    s->where = NULL;
    while (!s->quit) {
        char *line = read_tty();
        if (!line) {
            fputc('\n', rl_outstream ? rl_outstream : stdout);
            break;
        }
        const char *t = line + strspn(line, " \t");
        if (*t) {
            HIST_ENTRY *last = history_length > 0
                                   ? history_get(history_base
                                                 + history_length - 1)
                                   : NULL;
            if (!last || strcmp(last->line, line) != 0) {
                add_history(line);
                if (hist && append_history(1, hist) != 0
                    && write_history(hist) != 0 && !hist_warned) {
                    hist_warned = 1;
                    sh_note(s, "cannot write the history file %s (history "
                               "is kept for this session only)", hist);
                }
            }
        }
        sh_interrupted = 0;
        sh_run_line(s, line);
        sh_interrupted = 0;
        free(line);
    }
    if (hist && !hist_warned)
        history_truncate_file(hist, 1000);
    clear_history();
    free(hist);
    return 0;
}

/* ---- the command ------------------------------------------------------- */

static const char help[] =
    "usage: stickslip shell [--keep-going] [-s NAME=VALUE]... [--params FILE]\n"
    "         [--ic A,AD,TH,THD] [--rule paper|static]\n"
    "         [--model piecewise|smooth]\n\n"
    "An interactive continuation session.  On a terminal: a prompt with\n"
    "history ($STICKSLIP_HISTORY, default ~/.stickslip_history) and TAB\n"
    "completion of commands, parameter names and words; Ctrl-C clears the\n"
    "line, or stops a running continuation keeping its points.  Otherwise\n"
    "the commands are read from standard input (stickslip shell < script):\n"
    "the shell stops at the first failing command with status 1, or with\n"
    "--keep-going runs them all and exits 1 if any failed.  Tables go to\n"
    "stdout, messages to stderr.  Type help in the shell for its commands.\n\n"
    "Options:\n"
    "  -k, --keep-going       do not stop at a failing command\n"
    "  -s, --set NAME=VALUE, --params FILE, --ic, --rule, --model\n"
    "                         the initial state, as for every command\n"
    "      --help             this help\n";

enum { OPT_KEEP = OPT_FIRST_COMMAND_OPTION };

/* The state given by options, as commands at the head of the log, so that
 * save writes a script that starts from the same state. */
static int log_initial(sh_session *s)
{
    ss_params d;
    ss_params_default(&d);
    char line[256];
    for (int i = 0; i < SS_NPARAMS; i++) {
        double a, b;
        ss_params_get(&s->p, ss_param_name(i), &a, NULL);
        ss_params_get(&d, ss_param_name(i), &b, NULL);
        if (a != b || (a == 0 && 1 / a != 1 / b)) {
            snprintf(line, sizeof line, "set %s %.17g", ss_param_name(i), a);
            if (log_add(s, line))
                return -1;
        }
    }
    if (s->rule != SS_RULE_PAPER && log_add(s, "rule static"))
        return -1;
    if (s->model != MODEL_PIECEWISE && log_add(s, "model smooth"))
        return -1;
    if (s->ic[0] || s->ic[1] || s->ic[2] || s->ic[3]) {
        snprintf(line, sizeof line, "ic %.17g,%.17g,%.17g,%.17g", s->ic[0],
                 s->ic[1], s->ic[2], s->ic[3]);
        if (log_add(s, line))
            return -1;
    }
    return 0;
}

int cmd_shell(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"set", required_argument, NULL, 's'},
        {"params", required_argument, NULL, OPT_PARAMS},
        {"ic", required_argument, NULL, OPT_IC},
        {"rule", required_argument, NULL, OPT_RULE},
        {"model", required_argument, NULL, OPT_MODEL},
        {"keep-going", no_argument, NULL, OPT_KEEP},
        {"help", no_argument, NULL, OPT_HELP},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "shell");
    int keep_going = 0, opt;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, "s:k", longopts, NULL)) != -1) {
        if (opt == OPT_HELP) {
            fputs(help, stdout);
            return 0;
        }
        if (opt == OPT_KEEP || opt == 'k') {
            keep_going = 1;
            continue;
        }
        int r = cli_common_option(&c, opt, optarg);
        if (r == EXIT_USAGE)
            return r;
        if (r != 0)
            return cli_bad_option(&c, argv);
    }
    if (optind < argc)
        return cli_usage_error(&c, "unexpected argument '%s' (scripts are "
                                   "read from standard input: stickslip "
                                   "shell < %s)", argv[optind], argv[optind]);

    sh_session s;
    sh_session_init(&s);
    s.p = c.p;
    s.rule = c.rule;
    s.model = c.model;
    memcpy(s.ic, c.ic, sizeof s.ic);
    s.keep_going = keep_going;
    s.interactive = isatty(0);
    if (log_initial(&s)) {
        sh_session_free(&s);
        return cli_usage_error(&c, "out of memory");
    }
    sh_sigint_install();
    int rc;
    if (s.interactive)
        rc = run_tty(&s);
    else {
        run_stream(&s, stdin, "<stdin>");
        rc = sh_interrupted ? 130 : s.failures ? EXIT_FAIL : 0;
    }
    fflush(stdout);
    sh_session_free(&s);
    signal(SIGINT, SIG_DFL);
    return rc;
}
