/* wp_smooth_stiff.c: the smooth model's stepper "auto" (the default)
 * against bsimp, msbdf and rk4imp on stiff settings, and against rk8pd (its
 * explicit half, the default before issue 23) on Table 2 and the
 * slip-stick case: the targets are auto within 3x of the fastest
 * implicit stepper on the stiff cases, and no slower than rk8pd on the
 * others.
 *
 * Each run is ss_smooth_run from rest with events (as `stickslip simulate
 * --model smooth` runs it) at the default tolerances.  Runs are timed in
 * interleaved rounds (each configuration once a round, in turn), so that
 * the drift of a shared machine's speed enters every configuration alike;
 * the median over the rounds and the ratios of medians are reported.
 * rk8pd is not run on the stiff cases (J_B = 0.01 took it 84 s). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "stickslip/stickslip.h"
#include "stickslip/smooth.h"
#include "wp_smooth_stiff.h"

#define NSTEP 5
#define RMAX 41

static const char *const STEPPERS[NSTEP] = {"auto", "bsimp", "msbdf",
                                            "rk4imp", "rk8pd"};

typedef struct wcase {
    const char *name;
    const char *param[2];
    double value[2];
    double t_end;
    int stiff;
} wcase;

static const wcase CASES[] = {
    {"J_B=0.01", {"J_B", NULL}, {0.01, 0}, 10, 1},
    {"J_B=1e-6", {"J_B", NULL}, {1e-6, 0}, 10, 1},
    {"W=1e9", {"W", NULL}, {1e9, 0}, 10, 1},
    {"table2", {NULL, NULL}, {0, 0}, 30, 0},
    {"slipstick", {"kappa_p", "kappa_i"}, {50, 750}, 30, 0},
};
#define NCASE (sizeof CASES / sizeof CASES[0])

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int count_event(const ss_smooth_event *ev, void *ctx)
{
    (void)ev;
    ++*(unsigned long *)ctx;
    return 0;
}

typedef struct wres {
    int status;
    unsigned long events;
    ss_smooth_stats stats;
    double dt;
} wres;

static void run1(const ss_params *p, const char *stepper, double t_end,
                 wres *w)
{
    ss_smooth_options o;
    ss_smooth_options_default(&o);
    o.stepper = stepper;
    o.on_event = count_event;
    w->events = 0;
    o.ctx = &w->events;
    o.max_steps = 20000; /* rk4imp on J_B = 1e-6 would take 1e7 steps */
    const double x0[4] = {0, 0, 0, 0};
    ss_smooth_result r;
    double t0 = wall();
    w->status = ss_smooth_run(p, 0, x0, t_end, &o, &r, NULL);
    w->dt = wall() - t0;
    w->stats = r.stats;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void wss_run(FILE *fsum, FILE *(*open_file)(const char *name),
             void (*close_file)(FILE *f), int rounds_min, double budget)
{
    FILE *f = open_file("smooth-stiff.tsv");
    fprintf(f, "# case\tstepper\tstatus\trounds\tt_median\tsteps\t"
               "implicit_steps\tto_implicit\tto_explicit\trhs\tjac\t"
               "aux_rhs\tevents\n");
    printf("\n== smooth model, default stepper (auto) against the implicit "
           "steppers (stiff cases) and rk8pd (the others); events on, "
           "default tolerances; median of interleaved rounds\n");
    printf("%-10s %-7s %-10s %6s %10s %7s %9s %8s %8s\n", "case", "stepper",
           "status", "rounds", "median ms", "steps", "implicit", "switches",
           "events");
    for (size_t c = 0; c < NCASE; c++) {
        const wcase *k = &CASES[c];
        ss_params p;
        ss_params_default(&p);
        for (int i = 0; i < 2; i++)
            if (k->param[i])
                ss_params_set(&p, k->param[i], k->value[i], NULL);
        int use[NSTEP];
        for (int s = 0; s < NSTEP; s++)
            use[s] = k->stiff ? s < 4 : (s == 0 || s == 4);
        static double dt[NSTEP][RMAX];
        wres last[NSTEP];
        int rounds = 0;
        double spent = 0;
        for (int s = 0; s < NSTEP; s++) /* warm-up */
            if (use[s])
                run1(&p, STEPPERS[s], k->t_end, &last[s]);
        while (rounds < RMAX && (rounds < rounds_min || spent < budget)) {
            for (int s = 0; s < NSTEP; s++)
                if (use[s]) {
                    run1(&p, STEPPERS[s], k->t_end, &last[s]);
                    dt[s][rounds] = last[s].dt;
                    spent += last[s].dt;
                }
            rounds++;
        }
        double med[NSTEP], best_imp = INFINITY;
        const char *best_name = "-";
        for (int s = 0; s < NSTEP; s++) {
            if (!use[s])
                continue;
            med[s] = median(dt[s], rounds);
            const wres *w = &last[s];
            if (k->stiff && s > 0 && w->status == SS_OK && med[s] < best_imp)
                best_imp = med[s], best_name = STEPPERS[s];
            printf("%-10s %-7s %-10s %6d %10.3f %7lu %9lu %4lu/%-3lu %8lu\n",
                   k->name, STEPPERS[s], ss_status_name(w->status), rounds,
                   1e3 * med[s], w->stats.steps, w->stats.implicit_steps,
                   w->stats.to_implicit, w->stats.to_explicit, w->events);
            fprintf(f, "%s\t%s\t%s\t%d\t%.6g\t%lu\t%lu\t%lu\t%lu\t%lu\t%lu\t"
                       "%lu\t%lu\n",
                    k->name, STEPPERS[s], ss_status_name(w->status), rounds,
                    med[s], w->stats.steps, w->stats.implicit_steps,
                    w->stats.to_implicit, w->stats.to_explicit,
                    w->stats.rhs_evals, w->stats.jac_evals,
                    w->stats.aux_rhs_evals, w->events);
        }
        double ratio = k->stiff ? med[0] / best_imp : med[0] / med[4];
        printf("%-10s auto / %s = %.2f (target: %s)\n", k->name,
               k->stiff ? best_name : "rk8pd", ratio,
               k->stiff ? "<= 3" : "<= 1");
        fprintf(fsum, "smooth-stiff\t%s_ratio\t%.6g\n", k->name, ratio);
        fprintf(fsum, "smooth-stiff\t%s_peer\t%s\n", k->name,
                k->stiff ? best_name : "rk8pd");
    }
    close_file(f);
}
