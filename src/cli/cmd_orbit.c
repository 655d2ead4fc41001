/* cmd_orbit.c: `stickslip orbit`: the slip-stick limit cycle (a fixed point
 * of the return map), its period, stick duration, phase sequence and Floquet
 * multipliers. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"

enum { OPT_SKIP = OPT_FIRST_COMMAND_OPTION, OPT_GUESS, OPT_MULTIPLE };

static const char help[] =
    "usage: stickslip orbit [-s NAME=VALUE]... [--params FILE] [--ic ...]\n"
    "         [--rule paper|static] [--skip N] [--guess P,AD,Q]\n"
    "         [--multiple M] [--json]\n\n"
    "The limit cycle as a fixed point of the return map at stick onset (P^M),\n"
    "by Newton's method with the analytic Jacobian, started from the state\n"
    "reached after N stick onsets (default 20) from the initial state, or\n"
    "from the section state --guess (alpha - Omega_0 t, alpha_dot,\n"
    "theta - Omega_0 t).  Prints the period, the stick duration, the phase\n"
    "sequence, max theta_dot, the Floquet multipliers (eigenvalues of the\n"
    "section map's Jacobian; the trivial one, 0 in exact arithmetic because\n"
    "releases lie on |u| = W S_f and printed as computed, about 1e-15, is\n"
    "marked) and stability.\n\nOptions:\n"
    "      --skip N           transient stick onsets before Newton (20)\n"
    "      --guess P,AD,Q     start Newton from this section state\n"
    "      --multiple M       returns per cycle (default 1)\n";

int cli_write_cycle(FILE *f, int json, const ss_params *p,
                    const ss_cycle_model *m, const ss_cycle *o)
{
    char seq[SS_SEQ_TEXT_MAX];
    double xs[3];
    ss_phases_text(o->seq, o->nphases, seq, sizeof seq);
    m->to_state(p, o->x, xs);
    if (json) {
        yajl_gen g = cli_json_open(f);
        yajl_gen_map_open(g);
        cli_json_key(g, "period");
        cli_json_num(g, o->period);
        cli_json_key(g, "stick_duration");
        cli_json_num(g, o->stick_duration);
        cli_json_key(g, "sequence");
        cli_json_sequence(g, seq);
        cli_json_key(g, "max_theta_dot");
        cli_json_num(g, o->max_theta_dot);
        cli_json_key(g, "multipliers");
        yajl_gen_array_open(g);
        for (int i = 0; i < o->nmult; i++)
            cli_json_multiplier(g, o->mult_re[i], o->mult_im[i],
                                o->trivial[i]);
        yajl_gen_array_close(g);
        cli_json_key(g, "stable");
        yajl_gen_bool(g, o->stable);
        cli_json_key(g, "returns");
        yajl_gen_integer(g, o->m);
        cli_json_key(g, "section_state");
        yajl_gen_array_open(g);
        for (int i = 0; i < 3; i++)
            cli_json_num(g, xs[i]);
        yajl_gen_array_close(g);
        cli_json_key(g, "newton_iterations");
        yajl_gen_integer(g, o->iterations);
        cli_json_key(g, "residual");
        cli_json_num(g, o->residual);
        yajl_gen_map_close(g);
        cli_json_close(g);
        fputc('\n', f);
        return 0;
    }
    if (cli_on_screen(f)) { /* 17 columns wrap: one field a line */
        static const char *const name[] = {"period", "stick_duration",
                                            "max_theta_dot", "alpha_dev",
                                            "alpha_dot", "theta_dev"};
        double v[6] = {o->period, o->stick_duration, o->max_theta_dot,
                       o->x[0], o->x[1], o->x[2]};
        fprintf(f, "#field\tvalue\n");
        for (int i = 0; i < 6; i++) {
            fprintf(f, "%s\t", name[i]);
            cli_tsv_num(f, v[i], 1);
            if (i == 2)
                fprintf(f, "stable\t%d\nsequence\t%s\n", o->stable, seq);
        }
        for (int i = 0; i < 3; i++) {
            fprintf(f, "mult%d_re\t", i + 1);
            cli_tsv_num(f, o->mult_re[i], 1);
            fprintf(f, "mult%d_im\t", i + 1);
            cli_tsv_num(f, o->mult_im[i], 1);
            fprintf(f, "mult%d_trivial\t%d\n", i + 1, o->trivial[i]);
        }
        return 0;
    }
    fprintf(f, "#period\tstick_duration\tmax_theta_dot\tstable\tsequence\t"
               "alpha_dev\talpha_dot\ttheta_dev");
    for (int i = 1; i <= o->nmult; i++)
        fprintf(f, "\tmult%d_re\tmult%d_im\tmult%d_trivial", i, i, i);
    fputc('\n', f);
    cli_tsv_num(f, o->period, 0);
    cli_tsv_num(f, o->stick_duration, 0);
    cli_tsv_num(f, o->max_theta_dot, 0);
    fprintf(f, "%d\t%s\t", o->stable, seq);
    for (int i = 0; i < 3; i++)
        cli_tsv_num(f, xs[i], 0);
    for (int i = 0; i < o->nmult; i++) {
        cli_tsv_num(f, o->mult_re[i], 0);
        cli_tsv_num(f, o->mult_im[i], 0);
        fprintf(f, "%d%c", o->trivial[i], i == o->nmult - 1 ? '\n' : '\t');
    }
    return 0;
}

/* What the smooth model's attractor is, where the cycle search stopped on
 * its work bound (issue 23.3: W = 1e9, J_B = 1e-6, whose section map's
 * rk8pd crawls at its stability limit; since the collocation starts such
 * cycles from the auto stepper's attractor, --method shooting and what
 * the collocation's stiff start does not reach): the motion by the
 * simulation's
 * default stepper (auto, bsimp while stiff), to the 20th stick onset or
 * 1e7 s, named on stderr.  A note, not a result: exit status stays 1. */
typedef struct onsets {
    int n;
    double t[20], slip;
} onsets;

static int onset_event(const ss_smooth_event *ev, void *ctx)
{
    onsets *o = ctx;
    if (ev->to == SS_STICK && ev->from != SS_STICK) {
        o->t[o->n++] = ev->t;
        return o->n == 20;
    }
    if (ev->from == SS_STICK && ev->to != SS_STICK)
        o->slip = ev->t; /* the last release */
    return 0;
}

static void smooth_attractor_note(const cli_common *c)
{
    ss_smooth_options so;
    ss_smooth_options_default(&so);
    if (c->stepper)
        so.stepper = c->stepper;
    so.stop = &cli_interrupted;
    onsets on = {0, {0}, NAN};
    so.on_event = onset_event;
    so.ctx = &on;
    ss_smooth_result res;
    ss_error err = {0, ""};
    int st = ss_smooth_run(&c->p, 0, c->ic, 1e7, &so, &res, &err);
    if (st != SS_OK && st != 1)
        return;
    if (on.n >= 3) {
        double T = on.t[on.n - 1] - on.t[on.n - 2],
               T0 = on.t[on.n - 2] - on.t[on.n - 3],
               slip = on.t[on.n - 1] - on.slip;
        int repeats = fabs(T - T0) <= 1e-3 * T;
        fprintf(stderr, "stickslip %s: note: simulated with the default "
                "stepper (%s) to t = %.6g s, the motion is slip-stick: its "
                "last stick onsets %.6g s apart (the interval before %.6g "
                "s), the last slip %.3g s long%s; no cycle is reported\n",
                c->cmd, so.stepper ? so.stepper : "auto", res.t, T, T0,
                slip, repeats ? ": a cycle, which the section map's "
                               "explicit integration cannot follow (stiff)"
                             : ", not yet repeating");
    } else
        fprintf(stderr, "stickslip %s: note: simulated with the default "
                "stepper to t = %.6g s, the motion has %d stick onsets: "
                "%s\n", c->cmd, res.t, on.n,
                on.n ? "no cycle seen yet" : "it does not stick (steady "
                "rotation, or a slip that has not ended)");
}

int cli_orbit(const cli_common *c, int skip, int mult, const double *guess)
{
    const ss_cycle_model *m = cli_cycle_model(c);
    if (mult > m->max_returns)
        return cli_usage_error(c, "--multiple %d: the %s model's cycles are "
                                  "found with %d return%s a period", mult,
                               m->name, m->max_returns,
                               m->max_returns == 1 ? "" : "s");
    ss_cycle_model_opts mo;
    cli_cycle_opts(c, &mo);
    mo.skip = skip;
    mo.m = mult;
    ss_error err = {0, ""};
    ss_cycle o;
    int st;
    cli_sigint sig;
    cli_sigint_begin(&sig);
    if (guess) {
        double x[SS_CONT_NMAX];
        m->from_state(&c->p, guess, x);
        st = m->newton(&c->p, &mo, x, &o, &err);
    } else
        st = m->from_attractor(&c->p, &mo, c->ic, &o, &err);
    cli_sigint_end(&sig);
    if (st == SS_NEVER && m->no_cycle)
        fprintf(stderr, "stickslip %s: %s\n", c->cmd, m->no_cycle);
    if (st != SS_OK) {
        int rc = cli_fail(c, &err);
        if (st == SS_EMAXITER && c->model == MODEL_SMOOTH && !guess
            && strstr(err.message, "stiff")) {
            cli_sigint_begin(&sig);
            smooth_attractor_note(c);
            cli_sigint_end(&sig);
        }
        return rc;
    }
    cli_out out;
    if (cli_out_open(&out, c))
        return EXIT_USAGE;
    cli_write_cycle(out.f, c->json, &c->p, m, &o);
    return cli_out_close(&out, 1) ? EXIT_FAIL : 0;
}

typedef struct orbit_args {
    double skip, mult, guess[3];
    int have_guess;
} orbit_args;

static int orbit_option(cli_common *c, int opt, const char *arg, void *ctx)
{
    orbit_args *a = ctx;
    switch (opt) {
    case OPT_SKIP:
        return cli_parse_count(c, "--skip", arg, 0, 1e9, &a->skip);
    case OPT_MULTIPLE:
        return cli_parse_count(c, "--multiple", arg, 1, 64, &a->mult);
    case OPT_GUESS:
        if (cli_parse_list(arg, a->guess, 3))
            return cli_usage_error(c, "--guess '%s': expected three finite "
                                      "numbers P,AD,Q", arg);
        a->have_guess = 1;
        return 0;
    }
    return 1;
}

int cmd_orbit(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_SMOOTH_LONGOPTS,
        CLI_CYCLE_LONGOPTS,
        {"skip", required_argument, NULL, OPT_SKIP},
        {"guess", required_argument, NULL, OPT_GUESS},
        {"multiple", required_argument, NULL, OPT_MULTIPLE},
        {0, 0, 0, 0}};
    cli_common c;
    cli_common_init(&c, "orbit");
    orbit_args oa = {20, 1, {0, 0, 0}, 0};
    int r = cli_parse(&c, argc, argv, longopts, help,
                      CLI_SMOOTH | CLI_NO_STATS | CLI_CYCLE, orbit_option,
                      &oa);
    if (r >= 0)
        return r;
    double skip = oa.skip, mult = oa.mult, guess[3];
    int have_guess = oa.have_guess;
    memcpy(guess, oa.guess, sizeof guess);
    if (cli_common_finish(&c))
        return EXIT_USAGE;
    if ((c.smooth_opts_given || c.cycle_opts_given)
        && c.model != MODEL_SMOOTH)
        return cli_usage_error(&c, "--stepper, --rtol, --atol, --eps-stick, "
                                  "--method, --ntst, --ncol, --tol and "
                                  "--mesh-tol need --model smooth");
    return cli_orbit(&c, (int)skip, (int)mult, have_guess ? guess : NULL);
}
