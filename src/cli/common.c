/* common.c: options shared by every command: -s, --params, --ic, --rule,
 * --model, --json, -o. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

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
    return err->status == SS_EINVAL ? EXIT_USAGE : EXIT_FAIL;
}

int cli_bad_option(const cli_common *c, char **argv)
{
    const char *o = argv[optind - 1];
    return cli_usage_error(c, "unknown option or missing argument '%s' "
                              "(see stickslip %s --help)", o ? o : "?",
                           c->cmd);
}

int cli_parse_double(const char *text, double *v)
{
    char *end;
    if (!text || !*text)
        return -1;
    errno = 0;
    *v = strtod(text, &end);
    if (end == text || *end != '\0' || !isfinite(*v) ||
        (errno == ERANGE && fabs(*v) > 1))
        return -1;
    return 0;
}

int cli_parse_list(const char *text, double *v, int n)
{
    char buf[512];
    if (!text || strlen(text) >= sizeof buf)
        return -1;
    strcpy(buf, text);
    char *s = buf;
    for (int i = 0; i < n; i++) {
        char *comma = strchr(s, ',');
        if ((i < n - 1) != (comma != NULL))
            return -1;
        if (comma)
            *comma = '\0';
        if (cli_parse_double(s, &v[i]) != 0)
            return -1;
        s = comma ? comma + 1 : s;
    }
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
    return 0;
}
