/* options.c: the option loop every command shares (cli_parse) and the
 * parsers of whole numbers and durations with their messages.  Apart from
 * common.c because it calls the smooth model's option handler
 * (cmd_smooth_simulate.c), which the fuzz targets do not link. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cli.h"

int cli_parse(cli_common *c, int argc, char **argv,
              const struct option *longopts, const char *help, int flags,
              cli_option_fn own, void *ctx)
{
    int opt;
    optind = 1;
    opterr = 0;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts,
                              NULL)) != -1) {
        if (opt == OPT_HELP) {
            printf("%s%s%s%s", help, cli_common_help,
                   flags & CLI_SMOOTH ? cli_smooth_help : "",
                   flags & CLI_CYCLE ? cli_cycle_help : "");
            return 0;
        }
        int r = own ? own(c, opt, optarg, ctx) : 1;
        if (r == 1)
            r = cli_common_option(c, opt, optarg);
        if (r == 1 && (flags & CLI_SMOOTH)
            && !((flags & CLI_NO_STATS) && opt == OPT_STATS))
            r = cli_smooth_option(c, opt, optarg);
        if (r == 1 && (flags & CLI_CYCLE))
            r = cli_cycle_option(c, opt, optarg);
        if (r == EXIT_USAGE)
            return r;
        if (r != 0)
            return cli_bad_option(c, argv);
    }
    if (!(flags & CLI_OPERANDS) && optind < argc)
        return cli_usage_error(c, "unexpected argument '%s'", argv[optind]);
    return -1;
}

/* A bound as users write it: 64, 1e6 (not %g's 1e+06). */
static void bound_text(double b, char *buf, size_t n)
{
    int e = b >= 1e4 ? (int)floor(log10(b) + 0.5) : 0;
    if (e > 0 && b == pow(10, e))
        snprintf(buf, n, "1e%d", e);
    else
        snprintf(buf, n, "%g", b);
}

int cli_parse_count(const cli_common *c, const char *opt, const char *arg,
                    double lo, double hi, double *v)
{
    double x;
    char a[32], b[32];
    bound_text(lo, a, sizeof a);
    bound_text(hi, b, sizeof b);
    if (cli_parse_double(arg, &x) || x < lo || x > hi || x != floor(x))
        return cli_usage_error(c, "%s '%s': expected a whole number from %s "
                                  "to %s", opt, arg, a, b);
    *v = x;
    return 0;
}

int cli_parse_seconds(const cli_common *c, const char *opt, const char *arg,
                      int zero_ok, double *v)
{
    double x;
    if (cli_parse_double(arg, &x) || !(zero_ok ? x >= 0 : x > 0))
        return cli_usage_error(c, "%s '%s': expected a %s number of seconds",
                               opt, arg, zero_ok ? "non-negative"
                                                 : "positive");
    *v = x;
    return 0;
}

int cli_split(const char *text, char *buf, size_t size, char **field, int n)
{
    if (!text || strlen(text) >= size)
        return -1;
    strcpy(buf, text);
    char *s = buf;
    for (int i = 0; i < n; i++) {
        field[i] = s;
        s = strchr(s, ':');
        if ((i < n - 1) != (s != NULL))
            return -1;
        if (s)
            *s++ = '\0';
    }
    return 0;
}
