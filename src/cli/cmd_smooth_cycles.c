/* cmd_smooth_cycles.c: smooth-model poincare, orbit and continue
 * (--model smooth), on the section theta_dot = Omega_0 crossed upward
 * (stickslip/smooth_cycles.h), under the piecewise commands' output
 * contract: the same columns and JSON keys.  Differences: the section
 * state is (alpha - Omega_0 t, alpha_dot - Omega_0, theta - Omega_0 t) at
 * theta_dot = Omega_0; tau and stick_duration are quasi-stick times
 * (|theta_dot| < eps_stick); no multiplier is trivial.  poincare and
 * orbit print alpha_dot itself; continue's x2 is the map's coordinate
 * alpha_dot - Omega_0 (what --resume feeds back to it). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "stickslip/smooth_cycles.h"

#define T_SKIP 300.0     /* s of transient before the attracting cycle */

static void cycle_opts(const cli_common *c, ss_smooth_cycle_opts *o)
{
    ss_smooth_cycle_opts_default(o);
    if (c->rtol > 0)
        o->rtol = c->rtol;
    if (c->atol > 0)
        o->atol = c->atol;
    if (c->eps_stick > 0)
        o->eps_stick = c->eps_stick;
}

/* A progress line a second (stderr) from a long flow. */
typedef struct cycle_progress_ctx {
    const char *cmd;
    cli_progress pr;
} cycle_progress_ctx;

static int cycle_progress(double t, double t_max, unsigned long steps,
                          void *ctx)
{
    cycle_progress_ctx *p = ctx;
    if (cli_progress_due(&p->pr))
        fprintf(stderr, "stickslip %s: flow at t = %.6g of %.6g s, %lu "
                        "steps\n", p->cmd, t, t_max, steps);
    return 0;
}

/* SIGINT, progress and work bound for a smooth cycle computation. */
static void cycle_watch(const cli_common *c, ss_smooth_cycle_opts *so,
                        cycle_progress_ctx *pc)
{
    pc->cmd = c->cmd;
    cli_progress_init(&pc->pr);
    so->stop = &cli_interrupted;
    so->on_progress = cycle_progress;
    so->progress_ctx = pc;
}

int cli_smooth_poincare(cli_common *c, long returns)
{
    ss_smooth_cycle_opts so;
    cycle_opts(c, &so);
    ss_error err = {0, ""};
    cli_out o;
    if (cli_out_open(&o, c))
        return EXIT_USAGE;
    yajl_gen g = NULL;
    if (c->json) {
        g = cli_json_open(o.f);
        yajl_gen_map_open(g);
        cli_json_key(g, "returns");
        yajl_gen_array_open(g);
    } else
        cli_poincare_row(o.f, NULL, NULL); /* the header */
    double y[4], xs[3], t = 0;
    ss_smooth_to_rotating(&c->p, 0, c->ic, y);
    cycle_progress_ctx pc;
    cycle_watch(c, &so, &pc);
    cli_sigint sig;
    cli_sigint_begin(&sig);
    int st = ss_smooth_flow_to_section(&c->p, &so, y, 0, xs, &t, &err);
    long n = 0;
    int settled = st == SS_NEVER;
    while (st == SS_OK && n < returns) {
        ss_smooth_return r;
        double Px[3];
        st = ss_smooth_return_map(&c->p, &so, xs, Px, NULL, &r, &err);
        if (st == SS_NEVER) {
            settled = 1;
            break;
        }
        if (st != SS_OK)
            break;
        /* alpha_dot absolute, as the piecewise table has it */
        double row[6] = {(double)n, t, r.stick_duration, xs[0],
                         xs[1] + c->p.Omega_0, xs[2]};
        cli_poincare_row(o.f, g, row);
        t += r.period;
        memcpy(xs, Px, sizeof xs);
        n++;
    }
    cli_sigint_end(&sig);
    if (settled) {
        fprintf(stderr, "stickslip poincare: after %ld returns theta_dot "
                        "no longer crosses Omega_0 (steady rotation)\n", n);
        st = SS_OK;
    }
    if (g) {
        yajl_gen_array_close(g);
        yajl_gen_map_close(g);
        cli_json_close(g);
        fputc('\n', o.f);
    }
    int rc = st == SS_OK ? 0 : cli_fail(c, &err);
    if (st == SS_EINTERRUPT)
        rc = EXIT_INTERRUPT;
    cli_out_close(&o, st == SS_OK);
    return rc;
}

/* The piecewise orbit record, for cli_write_orbit. */
static void to_orbit(const ss_smooth_orbit *s, double omega, ss_orbit *o)
{
    memset(o, 0, sizeof *o);
    memcpy(o->x, s->x, sizeof o->x);
    o->x[1] += omega;    /* alpha_dot, as the piecewise record has it */
    o->m = 1;
    o->period = s->period;
    o->stick_duration = s->stick_duration;
    o->max_theta_dot = s->max_theta_dot;
    o->nphases = s->ret.nphases;
    memcpy(o->seq, s->ret.seq, sizeof o->seq);
    o->last.nphases = s->ret.nphases;
    memcpy(o->last.seq, s->ret.seq, sizeof o->last.seq);
    o->last.period = s->period;
    memcpy(o->last.x, s->x, sizeof o->last.x);
    memcpy(o->mult_re, s->mult_re, sizeof o->mult_re);
    memcpy(o->mult_im, s->mult_im, sizeof o->mult_im);
    o->stable = s->stable;
    o->iterations = s->iterations;
    o->residual = s->residual;
}

int cli_smooth_orbit(cli_common *c)
{
    ss_smooth_cycle_opts so;
    cycle_opts(c, &so);
    cycle_progress_ctx pc;
    cycle_watch(c, &so, &pc);
    ss_error err = {0, ""};
    ss_smooth_orbit s;
    cli_sigint sig;
    cli_sigint_begin(&sig);
    int st = ss_smooth_orbit_from_attractor(&c->p, &so, c->ic, T_SKIP, &s,
                                            &err);
    cli_sigint_end(&sig);
    if (st == SS_EINTERRUPT) {
        cli_fail(c, &err);
        return EXIT_INTERRUPT;
    }
    if (st == SS_NEVER) {
        fprintf(stderr, "stickslip orbit: the motion settles into steady "
                        "rotation: no limit cycle is reached\n");
        return cli_fail(c, &err);
    }
    if (st != SS_OK)
        return cli_fail(c, &err);
    ss_orbit o;
    to_orbit(&s, c->p.Omega_0, &o);
    cli_out out;
    if (cli_out_open(&out, c))
        return EXIT_USAGE;
    cli_write_orbit(out.f, c->json, &o);
    return cli_out_close(&out, 1) ? EXIT_FAIL : 0;
}

/* ---- continue --branch equilibrium -------------------------------------- */

typedef struct eq_printer {
    FILE *f;
    int json;
    ss_cont_result res;
    ss_error err;
} eq_printer;

static int eq_point(const ss_cont_point *pt, void *ctx)
{
    eq_printer *e = ctx;
    if (e->json) {
        if (e->res.npoints == e->res.cap) {
            size_t cap = e->res.cap ? 2 * e->res.cap : 256;
            ss_cont_point *q = realloc(e->res.points, cap * sizeof *q);
            if (!q)
                return ss_error_set(&e->err, SS_ENOMEM, "out of memory");
            e->res.points = q;
            e->res.cap = cap;
        }
        e->res.points[e->res.npoints++] = *pt;
        if (pt->label)
            e->res.nspecial++;
        return 0;
    }
    double v[5] = {pt->param, pt->period, pt->stick_duration,
                   pt->max_theta_dot, pt->max_abs_multiplier};
    for (int i = 0; i < 5; i++)
        cli_tsv_num(e->f, v[i], 0);
    fprintf(e->f, "%d\t%s\t", pt->stable, pt->label ? pt->label : "-");
    for (int i = 0; i < 3; i++)
        cli_tsv_num(e->f, pt->x[i], i == 2);
    fflush(e->f);
    return 0;
}

static int equilibrium_branch(cli_common *c, const cli_continue_args *a)
{
    cli_out out;
    if (cli_out_open(&out, c))
        return EXIT_USAGE;
    eq_printer e = {out.f, c->json, {NULL, 0, 0, 0, 0}, {0, ""}};
    if (!c->json)
        fprintf(out.f, "#%s\tperiod\tstick_duration\tmax_theta_dot\t"
                       "max_abs_multiplier\tstable\tlabel\tx1\tx2\tx3\n",
                a->param);
    ss_error err = {0, ""};
    int nh = 0;
    int st = ss_smooth_equilibrium_sweep(&c->p, a->param, a->from, a->to,
                                         a->max_points, eq_point, &e, NULL,
                                         0, &nh, &err);
    if (st > 0) /* a callback's failure */
        err = e.err, st = e.err.status ? e.err.status : SS_ENOMEM;
    if (c->json)
        cli_write_branch(out.f, &e.res, st, st == SS_OK ? "swept" :
                         err.message);
    ss_cont_result_free(&e.res);
    int rc = st == SS_OK ? 0 : cli_fail(c, &err);
    if (cli_out_close(&out, st == SS_OK) && rc == 0)
        rc = EXIT_FAIL;
    return rc;
}

int cli_smooth_continue(cli_common *c, const cli_continue_args *a)
{
    if (a->equilibrium) {
        if (a->hopf)
            return cli_usage_error(c, "--branch equilibrium with --start "
                                      "hopf: the equilibrium branch is a "
                                      "sweep from --from");
        return equilibrium_branch(c, a);
    }
    ss_smooth_cycle_opts so;
    cycle_opts(c, &so);
    ss_error err = {0, ""};
    ss_smooth_orbit o;
    cli_continue_args a2 = *a;
    int index = ss_param_index(a->param), st;
    if (a->hopf) {
        /* the first Hopf point of the equilibrium branch on [from, to] */
        ss_smooth_hopf h;
        int nh = 0;
        st = ss_smooth_equilibrium_sweep(&c->p, a->param, a->from, a->to,
                                         201, NULL, NULL, &h, 1, &nh, &err);
        if (st != SS_OK)
            return cli_fail(c, &err);
        if (nh == 0) {
            ss_error_set(&err, SS_NEVER, "no Hopf point of the steady "
                         "rotation in %s on [%g, %g]", a->param, a->from,
                         a->to);
            return cli_fail(c, &err);
        }
        double mu;
        st = ss_smooth_hopf_cycle(&c->p, index, &so, &h, 0, &mu, &o, &err);
        if (st != SS_OK)
            return cli_fail(c, &err);
        fprintf(stderr, "stickslip continue: Hopf point at %s = %.17g "
                        "(period 2 pi / omega = %.17g); cycle branch from "
                        "%s = %.17g\n", a->param, h.param, h.period,
                a->param, mu);
        a2.from = mu;
        ss_params_set(&c->p, a->param, mu, NULL);
    } else {
        cycle_progress_ctx pc;
        cycle_watch(c, &so, &pc);
        cli_sigint sig;
        cli_sigint_begin(&sig);
        st = ss_smooth_orbit_from_attractor(&c->p, &so, c->ic, T_SKIP, &o,
                                            &err);
        cli_sigint_end(&sig);
        so.stop = NULL; /* the continuation has its own (cmd_continue.c) */
        so.on_progress = NULL;
        if (st != SS_OK) {
            int rc = cli_fail(c, &err);
            return st == SS_EINTERRUPT ? EXIT_INTERRUPT : rc;
        }
    }
    ss_cycle_map map;
    ss_smooth_cycle_ctx ctx;
    if ((st = ss_smooth_cycle_map_init(&map, &ctx, &c->p, a->param, &so,
                                       &err)))
        return cli_fail(c, &err);
    ctx.opts.max_period = 10 * o.period;
    return cli_run_continuation(c, &a2, &map, o.x);
}
