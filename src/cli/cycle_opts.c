/* cycle_opts.c: the options of the smooth model's cycles (orbit, continue
 * --model smooth): the periodic boundary-value problem by orthogonal
 * collocation (stickslip/bvp.h) by default, or Newton on the section map
 * (--method shooting), and the collocation's mesh and tolerance. */
#include <string.h>
#include "cli.h"
#include "stickslip/bvp.h"

const char cli_cycle_help[] =
    "Smooth model's cycles (orbit, continue --model smooth):\n"
    "      --method collocation|shooting   the periodic boundary-value\n"
    "                         problem by orthogonal collocation (default),\n"
    "                         or Newton on the section map (shooting;\n"
    "                         integration --rtol/--atol default 1e-11)\n"
    "      --ntst N           collocation mesh intervals (default 100;\n"
    "                         raised, up to 16 N, where the mesh's error\n"
    "                         estimate asks for more)\n"
    "      --ncol M           Gauss points per interval, 1..7 (default 4)\n"
    "      --tol E            collocation Newton tolerance (default 1e-10)\n"
    "      --mesh-tol E       local error estimate above which NTST is\n"
    "                         raised (default 1e-3; 0: NTST stays N)\n"
    "      collocation integrates only the first cycle from the attractor\n"
    "      (rk8pd, --rtol/--atol default 1e-10, 300 s of transient)\n";

int cli_cycle_option(cli_common *c, int opt, const char *arg)
{
    double v;
    switch (opt) {
    case OPT_METHOD:
        if (strcmp(arg, "collocation") && strcmp(arg, "shooting"))
            return cli_usage_error(c, "--method '%s': expected collocation "
                                      "or shooting", arg);
        c->method_shooting = strcmp(arg, "shooting") == 0;
        break;
    case OPT_NTST:
        if (cli_parse_count(c, "--ntst", arg, 4, 10000, &v))
            return EXIT_USAGE;
        c->ntst = (int)v;
        break;
    case OPT_NCOL:
        if (cli_parse_count(c, "--ncol", arg, 1, SS_BVP_NCOL_MAX, &v))
            return EXIT_USAGE;
        c->ncol = (int)v;
        break;
    case OPT_MESH_TOL:
        if (cli_parse_double(arg, &v) || !(v >= 0 && v <= 1))
            return cli_usage_error(c, "--mesh-tol '%s': expected a number in "
                                      "[0, 1]", arg);
        c->mesh_tol = v > 0 ? v : -1;
        break;
    case OPT_BVP_TOL:
        if (cli_parse_double(arg, &v) || !(v >= 1e-14 && v <= 1e-3))
            return cli_usage_error(c, "--tol '%s': expected a number in "
                                      "[1e-14, 1e-3]", arg);
        c->bvp_tol = v;
        break;
    default:
        return 1;
    }
    c->cycle_opts_given = 1;
    return 0;
}
