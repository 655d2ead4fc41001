/* main.c: the stickslip command: dispatch to sub-commands. */
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include <gsl/gsl_errno.h>
#include "cli.h"

static const struct {
    const char *name;
    int (*run)(int, char **);
    const char *summary;
} commands[] = {
    {"eig", cmd_eig, "slip-phase eigen-structure, eqs. (19)-(22)"},
    {"simulate", cmd_simulate, "trajectory and events from an initial state"},
    {"poincare", cmd_poincare, "returns to the section theta_dot = 0 at stick onset"},
    {"orbit", cmd_orbit, "the slip-stick limit cycle and its multipliers"},
    {"continue", cmd_continue, "a branch of cycles in one parameter"},
    {"curve", cmd_curve, "a fold, grazing or Hopf curve in two parameters"},
    {"compare", cmd_compare, "the piecewise model against the smooth one"},
    {"map", cmd_map, "the attractor over a two-parameter grid (operating map)"},
    {"merge", cmd_merge, "join the parts of a sharded map"},
    {"shell", cmd_shell, "an interactive continuation session, or a script on stdin"},
};

#define NCOMMANDS (sizeof commands / sizeof commands[0])

static void usage(FILE *f)
{
    fprintf(f, "usage: stickslip COMMAND [OPTIONS]\n"
               "       stickslip COMMAND --help | --help | --version\n\n"
               "Slip-stick of a drill-string's bottom-hole assembly: exact "
               "piecewise solution\nand smooth-friction integration.\n\n"
               "Commands:\n");
    for (size_t i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\nExit status: 0 success, 1 computation failed, 2 bad input."
               "\nSee stickslip(1).\n");
}

int main(int argc, char **argv)
{
    /* The application's choice, once before any thread: what GSL cannot
     * avoid on the library's paths (its own out-of-memory, stickslip.h)
     * is reported as a status, not an abort. */
    gsl_set_error_handler_off();
    if (argc < 2) {
        if (isatty(0) && isatty(1)) /* on a terminal: the shell */
            return cmd_shell(argc, argv);
        usage(stderr);
        return EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("stickslip %s (libstickslip %s)\n", SS_VERSION_STRING,
               ss_version());
        return 0;
    }
    for (size_t i = 0; i < NCOMMANDS; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "stickslip: unknown command '%s' (see stickslip --help)\n",
            argv[1]);
    return EXIT_USAGE;
}
