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
#include "stickslip/smooth_bvp.h"

#define T_SKIP 300.0     /* s of transient before the attracting cycle */
#define CYCLE_RTOL 1e-10 /* integration of the first cycle (collocation) */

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

static void bvp_opts(const cli_common *c, ss_bvp_opts *o)
{
    ss_bvp_opts_default(o);
    if (c->ntst > 0)
        o->ntst = c->ntst;
    if (c->ncol > 0)
        o->ncol = c->ncol;
    if (c->bvp_tol > 0)
        o->tol = c->bvp_tol;
    if (c->mesh_tol != 0)
        o->mesh_tol = c->mesh_tol;
}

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

/* The orbit record from a collocation cycle. */
static int bvp_to_orbit(const cli_common *c, const ss_bvp_system *sys,
                        const ss_bvp_orbit *b, ss_orbit *o, ss_error *err)
{
    ss_cont_point pt;
    memset(&pt, 0, sizeof pt);
    int st = ss_smooth_bvp_describe(sys->ctx, b, &pt, err);
    double re[4], im[4];
    int tr;
    if (st == SS_OK)
        st = ss_bvp_multipliers(sys, b, re, im, &tr, err);
    if (st != SS_OK)
        return st;
    memset(o, 0, sizeof *o);
    memcpy(o->x, pt.x, sizeof o->x);
    o->x[1] += c->p.Omega_0;
    o->m = 1;
    o->period = b->T;
    o->stick_duration = pt.stick_duration;
    o->max_theta_dot = pt.max_theta_dot;
    char buf[SS_SEQ_TEXT_MAX], *save = NULL;
    snprintf(buf, sizeof buf, "%s", pt.sequence);
    for (char *w = strtok_r(buf, " ", &save); w && o->nphases < SS_SEQ_MAX;
         w = strtok_r(NULL, " ", &save))
        o->seq[o->nphases++] = strcmp(w, "stick") == 0 ? SS_STICK
                               : strcmp(w, "slip-") == 0 ? SS_SLIP_NEG
                                                         : SS_SLIP_POS;
    o->last.nphases = o->nphases;
    memcpy(o->last.seq, o->seq, sizeof o->last.seq);
    o->last.period = o->period;
    memcpy(o->last.x, pt.x, sizeof o->last.x);
    o->stable = 1;
    for (int i = 0, k = 0; i < 4; i++) {
        if (i == tr)
            continue;
        o->mult_re[k] = re[i];
        o->mult_im[k] = im[i];
        if (!(hypot(re[i], im[i]) < 1))
            o->stable = 0;
        k++;
    }
    return SS_OK;
}

int cli_smooth_orbit(cli_common *c)
{
    ss_error err = {0, ""};
    ss_orbit o;
    if (c->method_shooting) {
        ss_smooth_cycle_opts so;
        cycle_opts(c, &so);
        ss_smooth_orbit s;
        int st = ss_smooth_orbit_from_attractor(&c->p, &so, c->ic, T_SKIP,
                                                &s, &err);
        if (st == SS_OK && !(s.max_theta_dot - c->p.Omega_0
                             > 1e-6 * (1 + c->p.Omega_0)))
            st = ss_error_set(&err, SS_NEVER, "the fixed point found is the "
                              "steady rotation (theta_dot at most %.3g above "
                              "Omega_0): no limit cycle",
                              s.max_theta_dot - c->p.Omega_0);
        if (st != SS_OK)
            return cli_fail(c, &err);
        to_orbit(&s, c->p.Omega_0, &o);
    } else {
        ss_bvp_system sys;
        ss_smooth_bvp_ctx ctx;
        ss_bvp_opts bo;
        bvp_opts(c, &bo);
        int st = ss_smooth_bvp_init(&sys, NULL, &ctx, &c->p, "beta_v",
                                    c->eps_stick > 0 ? c->eps_stick : -1,
                                    &err);
        ss_bvp_orbit b = {0};
        if (st == SS_OK)
            st = ss_smooth_bvp_from_attractor(&sys, &bo, c->rtol > 0 ? c->rtol
                                              : CYCLE_RTOL, c->atol > 0
                                              ? c->atol : CYCLE_RTOL, c->ic,
                                              T_SKIP, &b, &err);
        if (st == SS_OK) {
            st = bvp_to_orbit(c, &sys, &b, &o, &err);
            ss_bvp_orbit_free(&b);
        }
        if (st != SS_OK)
            return cli_fail(c, &err);
    }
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
                       "max_re_eigenvalue\tstable\tlabel\tx1\tx2\tx3\n",
                a->param);
    ss_error err = {0, ""};
    int nh = 0;
    int st = ss_smooth_equilibrium_sweep(&c->p, a->param, a->from, a->to,
                                         a->max_points, eq_point, &e, NULL,
                                         0, &nh, &err);
    if (st > 0) /* a callback's failure */
        err = e.err, st = e.err.status ? e.err.status : SS_ENOMEM;
    if (c->json)
        cli_write_branch_keyed(out.f, &e.res, st, st == SS_OK ? "swept" :
                               err.message, "max_re_eigenvalue");
    ss_cont_result_free(&e.res);
    int rc = st == SS_OK ? 0 : cli_fail(c, &err);
    if (cli_out_close(&out, st == SS_OK) && rc == 0)
        rc = EXIT_FAIL;
    return rc;
}

typedef struct bvp_run {
    ss_bvp_system sys;
    ss_bvp_hooks hk;
    ss_smooth_bvp_ctx ctx;
    ss_bvp_opts bo;
    ss_bvp_orbit o, tan;
    int from_hopf;
} bvp_run;

static int bvp_branch(void *vr, const ss_cont_opts *opts, ss_cont_result *res,
                      ss_error *err)
{
    bvp_run *r = vr;
    return ss_bvp_continue(&r->sys, &r->bo, &r->hk, &r->o,
                           r->from_hopf ? &r->tan : NULL, opts, res, err);
}

static int first_hopf(cli_common *c, const cli_continue_args *a,
                      ss_smooth_hopf *h, ss_error *err)
{
    int nh = 0;
    int st = ss_smooth_equilibrium_sweep(&c->p, a->param, a->from, a->to,
                                         201, NULL, NULL, h, 1, &nh, err);
    if (st != SS_OK)
        return st;
    if (nh == 0)
        return ss_error_set(err, SS_NEVER, "no Hopf point of the steady "
                            "rotation in %s on [%g, %g]", a->param, a->from,
                            a->to);
    return SS_OK;
}

static int shooting_continue(cli_common *c, const cli_continue_args *a)
{
    ss_smooth_cycle_opts so;
    cycle_opts(c, &so);
    ss_error err = {0, ""};
    ss_smooth_orbit o;
    cli_continue_args a2 = *a;
    int index = ss_param_index(a->param), st;
    if (a->hopf) {
        ss_smooth_hopf h;
        if ((st = first_hopf(c, a, &h, &err)) != SS_OK)
            return cli_fail(c, &err);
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
        st = ss_smooth_orbit_from_attractor(&c->p, &so, c->ic, T_SKIP, &o,
                                            &err);
        if (st == SS_OK && !(o.max_theta_dot - c->p.Omega_0
                             > 1e-6 * (1 + c->p.Omega_0)))
            st = ss_error_set(&err, SS_NEVER, "at %s = %g the fixed point "
                              "found is the steady rotation: no cycle to "
                              "start from", a->param, a->from);
        if (st != SS_OK)
            return cli_fail(c, &err);
    }
    ss_cycle_map map;
    ss_smooth_cycle_ctx ctx;
    if ((st = ss_smooth_cycle_map_init(&map, &ctx, &c->p, a->param, &so,
                                       &err)))
        return cli_fail(c, &err);
    ctx.opts.max_period = 10 * o.period;
    if (a2.max_points == 0)
        a2.max_points = 200;
    return cli_run_continuation(c, &a2, &map, o.x);
}

int cli_smooth_continue(cli_common *c, const cli_continue_args *a)
{
    if (a->equilibrium) {
        if (a->hopf)
            return cli_usage_error(c, "--branch equilibrium with --start "
                                      "hopf: the equilibrium branch is a "
                                      "sweep from --from");
        cli_continue_args a2 = *a;
        if (a2.max_points == 0)
            a2.max_points = 200;
        return equilibrium_branch(c, &a2);
    }
    if (c->method_shooting)
        return shooting_continue(c, a);
    ss_error err = {0, ""};
    bvp_run r;
    memset(&r, 0, sizeof r);
    bvp_opts(c, &r.bo);
    cli_continue_args a2 = *a;
    if (a2.max_points == 0)
        a2.max_points = 20000;
    int st = ss_smooth_bvp_init(&r.sys, &r.hk, &r.ctx, &c->p, a->param,
                                c->eps_stick > 0 ? c->eps_stick : -1, &err);
    if (st != SS_OK)
        return cli_fail(c, &err);
    if (a->hopf) {
        ss_smooth_hopf h;
        if ((st = first_hopf(c, a, &h, &err)) != SS_OK)
            return cli_fail(c, &err);
        st = ss_smooth_bvp_hopf_start(&r.sys, &r.bo, &h, &r.o, &r.tan, &err);
        if (st != SS_OK)
            return cli_fail(c, &err);
        r.from_hopf = 1;
        fprintf(stderr, "stickslip continue: Hopf point at %s = %.17g "
                        "(period 2 pi / omega = %.17g): the cycle branch "
                        "starts there\n", a->param, h.param, h.period);
    } else {
        st = ss_smooth_bvp_from_attractor(&r.sys, &r.bo, c->rtol > 0
                                          ? c->rtol : CYCLE_RTOL, c->atol > 0
                                          ? c->atol : CYCLE_RTOL, c->ic,
                                          T_SKIP, &r.o, &err);
        if (st != SS_OK)
            return cli_fail(c, &err);
    }
    int rc = cli_run_branch(c, &a2, 3, bvp_branch, &r);
    ss_bvp_orbit_free(&r.o);
    ss_bvp_orbit_free(&r.tan);
    return rc;
}
