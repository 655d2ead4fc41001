/* interrupt.c: SIGINT as a stop request, and progress lines, for the
 * commands that can run long (issue 23).
 *
 * cli_sigint_begin installs a handler that only sets cli_interrupted (no
 * SA_RESTART, nothing else: async-signal-safe), saving the handler it
 * replaces (the shell's, or the output's, which removes a temporary);
 * cli_sigint_end puts that back with SIGINT blocked around the swap, so a
 * SIGINT in between is acted on by the restored handler, not lost.  The
 * library sees only the flag (ss_smooth_options.stop,
 * ss_smooth_cycle_opts.stop, ss_cont_opts.stop) and returns SS_EINTERRUPT;
 * the command then prints the named reason and exits with 130 (128 +
 * SIGINT, as a shell reports an interrupted job).
 *
 * cli_progress_due says when a progress line is owed: once a second, from
 * the first second on; the line is the caller's (stderr). */
#include <signal.h>
#include <string.h>
#include "cli.h"

volatile sig_atomic_t cli_interrupted;

static void on_sigint(int sig)
{
    (void)sig;
    cli_interrupted = 1;
}

void cli_sigint_begin(cli_sigint *s)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    cli_interrupted = 0;
    s->active = sigaction(SIGINT, &sa, &s->old) == 0;
}

void cli_sigint_end(cli_sigint *s)
{
    if (!s->active)
        return;
    sigset_t block, old_mask;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigprocmask(SIG_BLOCK, &block, &old_mask);
    sigaction(SIGINT, &s->old, NULL);
    s->active = 0;
    sigprocmask(SIG_SETMASK, &old_mask, NULL);
}

void cli_progress_init(cli_progress *p)
{
    p->start = p->last = cli_seconds();
}

int cli_progress_due(cli_progress *p)
{
    double now = cli_seconds();
    if (now - p->start < 1 || now - p->last < 1)
        return 0;
    p->last = now;
    return 1;
}
