/* cmd_eig.c: `stickslip eig`: the slip-phase eigen-structure, eqs. (19)-(22). */
#include <stdio.h>
#include "cli.h"

static const char help[] =
    "usage: stickslip eig [-s NAME=VALUE]... [--params FILE] [--json]\n\n"
    "Roots lambda_r of det f(lambda) = 0 (eq. 19), the vectors k0(lambda_r)\n"
    "(eq. 20, unit norm, larger component real), d (eq. 21 with its sign\n"
    "corrected, for slip+; slip- uses -d), e (eq. 22) and the condition\n"
    "number |V|_F |V^-1|_F of the unit modes (above 1e4 the slip phase uses\n"
    "the matrix exponential).  Table: one row per root, with\n"
    "d, e and the condition repeated.\n\nOptions:\n";

static void write_tsv(FILE *f, const ss_slip_modes *m)
{
    fprintf(f, "#lambda_re\tlambda_im\tk0_alpha_re\tk0_alpha_im\t"
               "k0_theta_re\tk0_theta_im\td_alpha\td_theta\te_alpha\t"
               "e_theta\tcondition\n");
    for (int r = 0; r < 4; r++) {
        double row[11] = {m->lambda_re[r], m->lambda_im[r], m->k0_re[r][0],
                          m->k0_im[r][0], m->k0_re[r][1], m->k0_im[r][1],
                          m->d[0], m->d[1], m->e[0], m->e[1], m->condition};
        for (int j = 0; j < 11; j++)
            cli_tsv_num(f, row[j], j == 10);
    }
}

static void complex_obj(yajl_gen g, double re, double im)
{
    yajl_gen_map_open(g);
    cli_json_key(g, "re");
    cli_json_num(g, re);
    cli_json_key(g, "im");
    cli_json_num(g, im);
    yajl_gen_map_close(g);
}

static void pair(yajl_gen g, const char *key, const double v[2])
{
    cli_json_key(g, key);
    yajl_gen_array_open(g);
    cli_json_num(g, v[0]);
    cli_json_num(g, v[1]);
    yajl_gen_array_close(g);
}

static void write_json(FILE *f, const ss_slip_modes *m)
{
    yajl_gen g = cli_json_open(f);
    yajl_gen_map_open(g);
    cli_json_key(g, "eigenvalues");
    yajl_gen_array_open(g);
    for (int r = 0; r < 4; r++)
        complex_obj(g, m->lambda_re[r], m->lambda_im[r]);
    yajl_gen_array_close(g);
    cli_json_key(g, "eigenvectors");
    yajl_gen_array_open(g);
    for (int r = 0; r < 4; r++) {
        yajl_gen_array_open(g);
        complex_obj(g, m->k0_re[r][0], m->k0_im[r][0]);
        complex_obj(g, m->k0_re[r][1], m->k0_im[r][1]);
        yajl_gen_array_close(g);
    }
    yajl_gen_array_close(g);
    pair(g, "d", m->d);
    pair(g, "e", m->e);
    cli_json_key(g, "condition");
    cli_json_num(g, m->condition);
    cli_json_key(g, "modal");
    yajl_gen_bool(g, m->modal);
    yajl_gen_map_close(g);
    cli_json_close(g);
    fputc('\n', f);
}

int cmd_eig(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_COMMON_LONGOPTS, {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "eig");
    int r = cli_parse(&c, argc, argv, longopts, help, 0, NULL, NULL);
    if (r >= 0)
        return r;
    if (cli_common_finish(&c))
        return EXIT_USAGE;

    ss_slip_modes m;
    ss_error err;
    if (ss_slip_modes_compute(&c.p, &m, &err) != SS_OK)
        return cli_fail(&c, &err);
    cli_out o;
    if (cli_out_open(&o, &c))
        return EXIT_USAGE;
    if (c.json)
        write_json(o.f, &m);
    else
        write_tsv(o.f, &m);
    return cli_out_close(&o, 1) ? EXIT_FAIL : 0;
}
