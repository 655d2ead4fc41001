/* shell_plot.c: `plot branch|orbit|trajectory|returnmap [...] [to FILE]`.
 *
 * The data come from the library directly (branches kept by the session;
 * cycles and trajectories sampled with ss_piecewise_state inside each
 * phase's closed form, and at every event), are written into a gnuplot
 * script as inline data blocks ($name << EOD), and the script is piped to
 * gnuplot.  With `to FILE` the terminal of FILE's extension (.pdf
 * pdfcairo, .png pngcairo, .svg svg; another is refused) writes a
 * temporary file next to FILE (mode 0666 less the umask), renamed into
 * place once gnuplot has succeeded and the file starts as its format
 * does; otherwise,
 * when DISPLAY is set, gnuplot's default terminal opens a window (gnuplot
 * runs in the background with -persist, so the shell does not wait for the
 * window to close). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include "shell.h"

#define MAX_ROWS 2000000L

/* ---- data -------------------------------------------------------------- */

typedef struct sampler {
    FILE *f;
    double h, omega;   /* grid step, Omega_0 (rotating-frame columns) */
    long k, rows;      /* next grid index; rows written */
} sampler;

static void sample_row(sampler *s, double t, const double x[4])
{
    fprintf(s->f, "%.17g %.17g %.17g %.17g %.17g\n", t, x[0] - s->omega * t,
            x[1], x[2] - s->omega * t, x[3]);
    s->rows++;
}

/* Rows t, alpha - Omega_0 t, alpha_dot, theta - Omega_0 t, theta_dot on
 * the grid k h inside each phase, and at every event. */
static int sample_phase(const ss_piecewise *pw, const ss_event *ev,
                        double t_stop, void *ctx)
{
    sampler *s = ctx;
    if (sh_interrupted)
        return SS_EINTERRUPT;
    for (;; s->k++) {
        double t = (double)s->k * s->h, x[4];
        if (ev ? t >= t_stop : t > t_stop)
            break;
        if (s->rows >= MAX_ROWS)
            return SS_EDOMAIN;
        if (ss_piecewise_state(pw, t, x) != SS_OK)
            return SS_ENUMERIC;
        sample_row(s, t, x);
    }
    if (ev)
        sample_row(s, ev->t, ev->x);
    else if ((double)(s->k - 1) * s->h < t_stop) {
        double x[4];
        if (ss_piecewise_state(pw, t_stop, x) != SS_OK)
            return SS_ENUMERIC;
        sample_row(s, t_stop, x);
    }
    return 0;
}

static int run_samples(sh_session *s, FILE *f, const ss_params *p,
                       ss_rule rule, const double x0[4], double t_end,
                       double h)
{
    ss_error err = {0, ""};
    ss_piecewise *pw = ss_piecewise_alloc(p, rule, &err);
    if (!pw)
        return sh_fail(s, &err);
    sampler sm = {f, h, p->Omega_0, 0, 0};
    int st = ss_piecewise_reset(pw, 0.0, x0, &err);
    if (st == SS_OK)
        st = ss_piecewise_run(pw, t_end, sample_phase, &sm, &err);
    ss_piecewise_free(pw);
    if (st == SS_OK)
        return 0;
    if (st == SS_EINTERRUPT)
        ss_error_set(&err, st, "interrupted");
    else if (st == SS_EDOMAIN && sm.rows >= MAX_ROWS)
        ss_error_set(&err, st, "more than %ld samples: raise dt_out",
                     MAX_ROWS);
    else if (err.status != st)
        ss_error_set(&err, st, "%s", ss_status_message(st));
    return sh_fail(s, &err);
}

/* Axis texts in gnuplot's enhanced syntax (a_b subscript, a^2
 * superscript), UTF-8 Greek: the terminals used (pdfcairo, pngcairo, svg
 * and the window ones) render both. */
static const struct {
    const char *name, *text;
} param_text[] = {
    {"J_T", "J_T (kg m^2)"},       {"J_B", "J_B (kg m^2)"},
    {"k", "k (N m/rad)"},          {"W", "W (N)"},
    {"Omega_0", "Ω_0 (rad/s)"},    {"kappa_p", "κ_p (N m s)"},
    {"kappa_i", "κ_i (N m)"},      {"beta_v", "β_v (N m s)"},
    {"C_f", "C_f (m)"},            {"S_f", "S_f (m)"},
    {"beta", "β (m)"},             {"A", "A (1)"},
    {"B", "B (1)"}};

/* The symbol alone ("J_B"), for a title. */
static const char *symbol_text(const char *param, char *buf, size_t n)
{
    const char *t = NULL;
    for (size_t i = 0; i < sizeof param_text / sizeof param_text[0]; i++)
        if (strcmp(param_text[i].name, param) == 0)
            t = param_text[i].text;
    if (!t)
        return param;
    size_t k = strcspn(t, " ");
    snprintf(buf, n, "%.*s", (int)k, t);
    return buf;
}

static const char *axis_text(const char *param)
{
    for (size_t i = 0; i < sizeof param_text / sizeof param_text[0]; i++)
        if (strcmp(param_text[i].name, param) == 0)
            return param_text[i].text;
    return param;
}

static const char *const branch_texts[] = {
    "period (s)", "stick duration (s)", "max dθ/dt (rad/s)",
    "max |multiplier| (non-trivial)"};

/* A label's text offset (in characters) so that no two overprint: labels
 * within 4 % of the plot's width and 5 % of its height of one placed
 * before stack upward, a line each. */
typedef struct placed {
    double x, y;
    int row;
} placed;

static int label_row(const placed *pl, int n, double x, double y)
{
    for (int row = 0;; row++) {
        int taken = 0;
        for (int i = 0; i < n && !taken; i++)
            taken = pl[i].row == row && fabs(pl[i].x - x) < 0.04
                    && fabs(pl[i].y - y) < 0.05;
        if (!taken)
            return row;
    }
}

static const char *const branch_columns[] = {
    "period", "stick_duration", "max_theta_dot", "max_abs_multiplier", NULL};

static double branch_value(const ss_cont_point *p, int col)
{
    switch (col) {
    case 1: return p->stick_duration;
    case 2: return p->max_theta_dot;
    case 3: return p->max_abs_multiplier;
    default: return p->period;
    }
}

static int plot_branch(sh_session *s, int argc, char **argv, FILE *g)
{
    const sh_branch *only = NULL;
    int col = 0;
    for (int i = 1; i < argc; i++) {
        long id;
        int found = -1;
        for (int c = 0; branch_columns[c]; c++)
            if (strcmp(argv[i], branch_columns[c]) == 0)
                found = c;
        if (found >= 0)
            col = found;
        else if (!only && sh_parse_int(argv[i], 1, 1000000000, &id) == 0) {
            for (size_t b = 0; b < s->nbranches; b++)
                if (s->branches[b].id == id)
                    only = &s->branches[b];
            if (!only)
                return sh_error(s, "no branch %s (branches lists them)",
                                argv[i]);
        } else
            return sh_error(s, "usage: plot branch [N] [period|"
                               "stick_duration|max_theta_dot|"
                               "max_abs_multiplier] [to FILE]");
    }
    if (s->nbranches == 0)
        return sh_error(s, "no branch yet (continue NAME A B computes one)");
    const char *param = only ? only->param
                             : s->branches[s->nbranches - 1].param;
    char sym[32];
    fprintf(g, "set offsets graph 0.02, graph 0.08, graph 0.05, graph 0.08\n"
               "set xlabel '%s'\nset ylabel '%s'\nset key below\n"
               "set title 'branches in %s (dashed: unstable)'\n",
            axis_text(param), branch_texts[col],
            symbol_text(param, sym, sizeof sym));
    /* the data's box, for the labels' spacing */
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t b = 0; b < s->nbranches; b++) {
        const sh_branch *br = &s->branches[b];
        if (only ? br != only : strcmp(br->param, param) != 0)
            continue;
        fprintf(g, "$b%d << EOD\n", br->id);
        for (size_t i = 0; i < br->res.npoints; i++) {
            const ss_cont_point *p = &br->res.points[i];
            double v = branch_value(p, col);
            fprintf(g, "%.17g %.17g %d\n", p->param, v, p->stable);
            x0 = fmin(x0, p->param), x1 = fmax(x1, p->param);
            y0 = fmin(y0, v), y1 = fmax(y1, v);
        }
        fprintf(g, "EOD\n");
    }
    double dx = x1 > x0 ? x1 - x0 : 1, dy = y1 > y0 ? y1 - y0 : 1;
    placed *pl = malloc((s->nlabels + 1) * sizeof *pl);
    if (!pl)
        return sh_error(s, "out of memory");
    int nl = 0;
    for (size_t i = 0; i < s->nlabels; i++) {
        const sh_label *l = &s->labels[i];
        const sh_branch *br = &s->branches[l->branch];
        if (only ? br != only : strcmp(br->param, param) != 0)
            continue;
        const ss_cont_point *p = &br->res.points[l->point];
        double v = branch_value(p, col), u = (p->param - x0) / dx,
               w = (v - y0) / dy;
        int row = label_row(pl, nl, u, w);
        pl[nl++] = (placed){u, w, row};
        fprintf(g, "set label %d '%d' at %.17g,%.17g point pt 7 ps 0.6 "
                   "lc 'black' offset char 0.8,%.1f front\n", nl, l->lab,
                p->param, v, 0.6 + 1.1 * row);
    }
    free(pl);
    fprintf(g, "plot ");
    int k = 0;
    for (size_t b = 0; b < s->nbranches; b++) {
        const sh_branch *br = &s->branches[b];
        if (only ? br != only : strcmp(br->param, param) != 0)
            continue;
        int stable = 0, unstable = 0;
        for (size_t i = 0; i < br->res.npoints; i++)
            br->res.points[i].stable ? stable++ : unstable++;
        /* the key names each branch once, on a part that is drawn (a
         * one-point part is drawn as a point) */
        const char *with = br->res.npoints > 1 ? "lines" : "points pt 6";
        char title[64];
        snprintf(title, sizeof title, "title 'branch %d%s'", br->id,
                 br->returns > 1 ? " (doubled)" : "");
        k++;
        if (stable)
            fprintf(g, "%s$b%d using 1:($3 > 0 ? $2 : 1/0) with %s lc %d "
                       "lw 2 %s", k > 1 ? ", " : "", br->id, with, k,
                    title);
        if (unstable)
            fprintf(g, "%s$b%d using 1:($3 > 0 ? 1/0 : $2) with %s lc %d "
                       "dt 2 %s", k > 1 || stable ? ", " : "", br->id, with,
                    k, stable ? "notitle" : title);
    }
    fputc('\n', g);
    return 0;
}

static int plot_orbit(sh_session *s, int argc, char **argv, FILE *g)
{
    if (argc > 2)
        return sh_error(s, "usage: plot orbit [LABEL] [to FILE]");
    if (argc == 1 && s->model == MODEL_SMOOTH)
        return sh_error(s, "the smooth model's cycle is not plotted by the "
                           "shell (model piecewise, or plot orbit LABEL)");
    ss_params p;
    ss_rule rule;
    ss_orbit o;
    if (sh_orbit(s, argc == 2 ? argv[1] : NULL, &p, &rule, &o))
        return 1;
    char seq[256];
    ss_return r = o.last;
    r.nphases = o.nphases;
    memcpy(r.seq, o.seq, sizeof r.seq);
    ss_sequence_text(&r, seq, sizeof seq);
    fprintf(g, "set xlabel 'θ − Ω_0 t (rad)'\n"
               "set ylabel 'dθ/dt (rad/s)'\nunset key\n"
               "set title 'cycle%s%s: period %.6g s, stick %.6g s, %s, %s'\n"
               "$cycle << EOD\n",
            argc == 2 ? " at label " : "", argc == 2 ? argv[1] : "",
            o.period, o.stick_duration, seq,
            o.stable ? "stable" : "unstable");
    double x0[4] = {o.x[0], o.x[1], o.x[2], 0};
    if (run_samples(s, g, &p, rule, x0, o.period, o.period / 2000))
        return 1;
    fprintf(g, "EOD\nplot $cycle using 4:5 with lines lw 2\n");
    return 0;
}

static int plot_trajectory(sh_session *s, int argc, char **argv, FILE *g)
{
    double t_end = s->t_end;
    if (argc > 2 || (argc == 2 && (cli_parse_double(argv[1], &t_end)
                                   || !(t_end >= 0))))
        return sh_error(s, "usage: plot trajectory [T] [to FILE] (T a "
                           "non-negative number of seconds)");
    if (s->model == MODEL_SMOOTH)
        return sh_error(s, "the smooth model's trajectory is not plotted by "
                           "the shell (model piecewise)");
    ss_error err;
    if (ss_params_check(&s->p, &err) != SS_OK)
        return sh_fail(s, &err);
    if (t_end / s->dt_out > (double)MAX_ROWS)
        return sh_error(s, "T / dt_out = %.3g samples is too many (at most "
                           "%ld): raise dt_out", t_end / s->dt_out, MAX_ROWS);
    fprintf(g, "set xlabel 't (s)'\nset ylabel 'angular speed (rad/s)'\n"
               "set key right top\n"
               "set title 'trajectory from (%.6g, %.6g, %.6g, %.6g), %s rule'"
               "\n$traj << EOD\n", s->ic[0], s->ic[1], s->ic[2], s->ic[3],
            ss_rule_name(s->rule));
    if (run_samples(s, g, &s->p, s->rule, s->ic, t_end, s->dt_out))
        return 1;
    fprintf(g, "EOD\nplot $traj using 1:3 with lines title 'dα/dt (top "
               "drive)', $traj using 1:5 with lines title 'dθ/dt (bit)'\n");
    return 0;
}

static int plot_returnmap(sh_session *s, int argc, char **argv, FILE *g)
{
    long nret = s->returns;
    if (argc > 2 || (argc == 2 && sh_parse_int(argv[1], 2, 10000000, &nret)))
        return sh_error(s, "usage: plot returnmap [N] [to FILE] (N from "
                           "2 to 1e7 returns)");
    if (s->model == MODEL_SMOOTH)
        return sh_error(s, "the smooth model's return map is not plotted by "
                           "the shell (model piecewise)");
    ss_error err = {0, ""};
    if (ss_params_check(&s->p, &err) != SS_OK)
        return sh_fail(s, &err);
    ss_piecewise *pw = ss_piecewise_alloc(&s->p, s->rule, &err);
    if (!pw)
        return sh_fail(s, &err);
    /* as stickslip poincare: the first stick onset, then N returns */
    const double horizon = SS_MAX_PERIOD;
    double xs[3] = {0, 0, 0}, t = 0, prev = NAN;
    int st = ss_piecewise_reset(pw, 0, s->ic, &err);
    while (st == SS_OK) {
        ss_event ev;
        st = ss_piecewise_find_event(pw, t + horizon, &ev, &err);
        if (st != SS_OK)
            break;
        t = ev.t;
        if (ev.to == SS_STICK && ev.from != SS_STICK) {
            ss_section_from_state(&s->p, ev.t, ev.x, xs);
            break;
        }
        st = ss_piecewise_apply(pw, &ev, &err);
    }
    fprintf(g, "set xlabel 'τ_n (s)'\nset ylabel 'τ_{n+1} (s)'\n"
               "unset key\nset title 'stick durations, %ld returns from the "
               "initial state'\n$taus << EOD\n", nret);
    long n = 0, pairs = 0;
    while (st == SS_OK && n < nret) {
        if (sh_interrupted) {
            st = ss_error_set(&err, SS_EINTERRUPT, "interrupted after %ld "
                              "returns", n);
            break;
        }
        ss_return r;
        st = ss_return_map(pw, xs, horizon, &r, NULL, &err);
        if (st != SS_OK)
            break;
        if (n > 0) {
            fprintf(g, "%.17g %.17g\n", prev, r.tau);
            pairs++;
        }
        prev = r.tau;
        memcpy(xs, r.x, sizeof xs);
        n++;
    }
    ss_piecewise_free(pw);
    if (st == SS_NEVER || st == SS_HORIZON)
        st = SS_OK; /* the motion settles into steady rotation */
    if (st != SS_OK)
        return sh_fail(s, &err);
    if (pairs == 0)
        return sh_error(s, "fewer than two stick phases from the initial "
                           "state (the motion settles into steady rotation)");
    fprintf(g, "EOD\nplot x with lines dt 2 lc 'gray', $taus using 1:2 "
               "with linespoints pt 7 ps 0.5\n");
    return 0;
}

/* ---- gnuplot ----------------------------------------------------------- */

/* The file formats, by extension: the terminal and the bytes a file of
 * that kind starts with. */
static const struct {
    const char *ext, *terminal, *magic;
    size_t nmagic;
} formats[] = {
    {".pdf", "pdfcairo enhanced size 6in,4in", "%PDF", 4},
    {".png", "pngcairo enhanced size 1200,800", "\x89PNG", 4},
    {".svg", "svg enhanced size 900,600", "<?xml", 5},
};

static int format_of(const char *file)
{
    size_t n = strlen(file);
    for (int i = 0; i < (int)(sizeof formats / sizeof formats[0]); i++) {
        size_t k = strlen(formats[i].ext);
        if (n > k && strcasecmp(file + n - k, formats[i].ext) == 0)
            return i;
    }
    return -1;
}

static int gnuplot(sh_session *s, const char *script, size_t len,
                   const char *file, int fmt)
{
    char *tmp = NULL;
    if (file) {
        if (strpbrk(file, "'\n\r"))
            return sh_error(s, "'%s': a file name with a quote or a newline "
                               "is refused", file);
        size_t n = strlen(file) + 16;
        if (!(tmp = malloc(n)))
            return sh_error(s, "out of memory");
        snprintf(tmp, n, "%s.tmp.XXXXXX", file);
        int fd = cli_mkstemp(tmp); /* (its mode: 0666 less the umask) */
        if (fd < 0) {
            int e = errno;
            char why[512];
            free(tmp);
            return sh_error(s, "SS_EIO: cannot write '%s': %s", file,
                            cli_create_failure(file, e, why, sizeof why));
        }
        close(fd);
    }
    fflush(stdout);
    fflush(stderr);
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &old);
    /* gnuplot's stdout goes to stderr: stdout carries tables only.  A window
     * is left to a background gnuplot (fd 3 keeps the pipe as its input). */
    FILE *g = popen(file ? "gnuplot >&2"
                         : "exec 3<&0; gnuplot -persist <&3 3<&- >&2 &",
                    "w");
    int rc = 0;
    if (!g)
        rc = sh_error(s, "cannot run gnuplot: %s", strerror(errno));
    else {
        fprintf(g, "set encoding utf8\n");
        if (file)
            fprintf(g, "set terminal %s\nset output '%s'\n",
                    formats[fmt].terminal, tmp);
        /* the axis texts are written in enhanced syntax (tau_{n+1}) */
        fprintf(g, "set termoption enhanced\n");
        fwrite(script, 1, len, g);
        if (file)
            fprintf(g, "unset output\n");
        int st = pclose(g);
        if (st != 0)
            rc = sh_error(s, "gnuplot failed (status %d%s)", st,
                          st == 127 << 8 ? ": is gnuplot installed?" : "");
    }
    sigaction(SIGPIPE, &old, NULL);
    if (file) {
        char head[8] = {0};
        size_t k = formats[fmt].nmagic;
        FILE *f = rc == 0 ? fopen(tmp, "rb") : NULL;
        if (f) {
            if (fread(head, 1, k, f) != k)
                head[0] = 0;
            fclose(f);
        }
        if (rc == 0 && memcmp(head, formats[fmt].magic, k) != 0)
            rc = sh_error(s, "gnuplot wrote no %s file (is its terminal, %s, "
                             "there?)", formats[fmt].ext + 1,
                          formats[fmt].terminal);
        if (rc == 0 && rename(tmp, file) != 0)
            rc = sh_error(s, "SS_EIO: cannot write '%s': %s", file,
                          strerror(errno));
        if (rc)
            unlink(tmp);
        free(tmp);
    }
    return rc;
}

int sh_cmd_plot(sh_session *s, int argc, char **argv)
{
    const char *file = NULL;
    int fmt = 0;
    if (argc >= 3 && strcmp(argv[argc - 2], "to") == 0) {
        file = argv[argc - 1];
        argc -= 2;
        if (!*file)
            return sh_error(s, "to: empty file name");
        if ((fmt = format_of(file)) < 0)
            return sh_error(s, "'%s': the format comes from the extension: "
                               ".pdf, .png or .svg", file);
    }
    if (argc < 2)
        return sh_error(s, "usage: plot branch|orbit|trajectory|returnmap "
                           "[...] [to FILE]");
    const char *what = argv[1];
    int (*make)(sh_session *, int, char **, FILE *) =
        strcmp(what, "branch") == 0       ? plot_branch
        : strcmp(what, "orbit") == 0      ? plot_orbit
        : strcmp(what, "trajectory") == 0 ? plot_trajectory
        : strcmp(what, "returnmap") == 0  ? plot_returnmap
                                          : NULL;
    if (!make)
        return sh_error(s, "'%s': expected branch, orbit, trajectory or "
                           "returnmap", what);
    if (!file && !getenv("DISPLAY"))
        return sh_error(s, "no DISPLAY for a window: write a file with "
                           "plot %s ... to FILE.pdf (or .png, .svg)", what);
    /* the whole script first: a failing computation starts no gnuplot */
    char *script = NULL;
    size_t len = 0;
    FILE *g = open_memstream(&script, &len);
    if (!g)
        return sh_error(s, "out of memory");
    int rc = make(s, argc - 1, argv + 1, g);
    if (fclose(g) != 0 && rc == 0)
        rc = sh_error(s, "out of memory");
    if (rc == 0)
        rc = gnuplot(s, script, len, file, fmt);
    free(script);
    if (rc == 0 && file)
        sh_note(s, "wrote %s", file);
    return rc;
}
