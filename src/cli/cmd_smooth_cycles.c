/* cmd_smooth_cycles.c: smooth-model poincare, orbit and continue (not yet
 * in this build). */
#include "cli.h"

static int unavailable(cli_common *c)
{
    return cli_usage_error(c, "--model smooth: not available for this "
                              "command in this build yet");
}

int cli_smooth_poincare(cli_common *c, long returns)
{
    (void)returns;
    return unavailable(c);
}
int cli_smooth_orbit(cli_common *c) { return unavailable(c); }
int cli_smooth_continue(cli_common *c, const cli_continue_args *a)
{
    (void)a;
    return unavailable(c);
}
