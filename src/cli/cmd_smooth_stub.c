/* cmd_smooth_stub.c: smooth-model commands not yet in this build. */
#include "cli.h"

static int unavailable(cli_common *c)
{
    return cli_usage_error(c, "--model smooth: not available in this build "
                              "yet");
}

int cli_smooth_simulate(cli_common *c, double t_end, double h, int events_only)
{
    (void)t_end, (void)h, (void)events_only;
    return unavailable(c);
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
