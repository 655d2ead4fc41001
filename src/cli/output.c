/* output.c: tables, JSON and atomic files for the CLI.
 *
 * Numbers leave as %.17g (on a terminal as %.10g: cli_on_screen).  A file
 * given with -o is written to a temporary
 * name in the same directory (FILE.tmp.XXXXXX) and renamed into place only
 * when the command succeeds, after its data are flushed, checked and synced;
 * SIGINT, SIGTERM and SIGHUP remove the temporary file and then end the
 * process as the signal would, so an interrupted or failed run never leaves
 * half a file, nor a temporary one.  The signals are blocked from the
 * temporary's creation to the installation of the handler, so that no
 * instant is uncovered.  The file gets the mode a shell's `>` would give
 * (0666 less the umask), not mkstemp's 0600.
 *
 * An existing -o target that is not a regular file (/dev/null, /dev/stdout,
 * a FIFO) is written directly: renaming over it would replace a device node
 * with a regular file.  A directory is refused.
 *
 * JSON strings are written as valid UTF-8 whatever the bytes given: a byte
 * that does not begin a well-formed sequence (Unicode, Table 3-7) becomes
 * U+FFFD, so that every document the CLI writes parses. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "cli.h"

static volatile sig_atomic_t have_tmp;
static char tmp_for_signal[4096];

static const int cleanup_signals[] = {SIGINT, SIGTERM, SIGHUP};
#define NCLEANUP (sizeof cleanup_signals / sizeof cleanup_signals[0])
static struct sigaction saved_action[NCLEANUP];

static void remove_tmp_and_die(int sig)
{
    if (have_tmp)
        unlink(tmp_for_signal);
    signal(sig, SIG_DFL);
    raise(sig); /* delivered, with the default action, on return */
}

static void block_cleanup_signals(sigset_t *old)
{
    sigset_t set;
    sigemptyset(&set);
    for (size_t i = 0; i < NCLEANUP; i++)
        sigaddset(&set, cleanup_signals[i]);
    sigprocmask(SIG_BLOCK, &set, old);
}

int cli_out_open(cli_out *o, const cli_common *c)
{
    memset(o, 0, sizeof *o);
    if (!c->output) {
        o->f = stdout;
        return 0;
    }
    struct stat sb;
    if (stat(c->output, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        if (S_ISDIR(sb.st_mode))
            return cli_usage_error(c, "-o %s: is a directory", c->output);
        o->f = fopen(c->output, "w"); /* a device or a pipe: no rename */
        if (!o->f)
            return cli_usage_error(c, "-o %s: cannot write: %s", c->output,
                                   strerror(errno));
        return 0;
    }
    size_t n = strlen(c->output);
    if (n + 16 > sizeof tmp_for_signal)
        return cli_usage_error(c, "-o %s: file name too long", c->output);
    o->final_path = strdup(c->output);
    o->tmp_path = malloc(n + 16);
    if (!o->final_path || !o->tmp_path) {
        free(o->final_path);
        free(o->tmp_path);
        memset(o, 0, sizeof *o);
        return cli_usage_error(c, "out of memory");
    }
    snprintf(o->tmp_path, n + 16, "%s.tmp.XXXXXX", c->output);

    sigset_t old;
    block_cleanup_signals(&old);
    int fd = cli_mkstemp(o->tmp_path), e = errno;
    if (fd >= 0) {
        if (!(o->f = fdopen(fd, "w"))) {
            e = errno;
            close(fd);
            unlink(o->tmp_path);
            fd = -1;
        }
    }
    if (fd < 0) {
        sigprocmask(SIG_SETMASK, &old, NULL);
        char why[512];
        int r = cli_usage_error(c, "-o %s: cannot create a file there: %s",
                                c->output,
                                cli_create_failure(c->output, e, why,
                                                   sizeof why));
        free(o->final_path);
        free(o->tmp_path);
        memset(o, 0, sizeof *o);
        return r;
    }
    strcpy(tmp_for_signal, o->tmp_path);
    have_tmp = 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = remove_tmp_and_die;
    sigemptyset(&sa.sa_mask);
    for (size_t i = 0; i < NCLEANUP; i++)
        sigaddset(&sa.sa_mask, cleanup_signals[i]);
    for (size_t i = 0; i < NCLEANUP; i++)
        sigaction(cleanup_signals[i], &sa, &saved_action[i]);
    sigprocmask(SIG_SETMASK, &old, NULL);
    return 0;
}

int cli_out_close(cli_out *o, int ok)
{
    int r = 0;
    if (!o->f)
        return 0;
    if (o->f == stdout) {
        if (fflush(stdout) != 0 || ferror(stdout))
            r = -1;
        return r;
    }
    if (fflush(o->f) != 0 || ferror(o->f))
        ok = 0, r = -1;
    if (!o->tmp_path) { /* written directly */
        if (fclose(o->f) != 0)
            r = -1;
        memset(o, 0, sizeof *o);
        return r;
    }
    if (ok && fsync(fileno(o->f)) != 0 && errno != EINVAL)
        ok = 0, r = -1;
    if (fclose(o->f) != 0)
        ok = 0, r = -1;
    if (ok && rename(o->tmp_path, o->final_path) != 0)
        ok = 0, r = -1;
    sigset_t old;
    block_cleanup_signals(&old);
    if (!ok)
        unlink(o->tmp_path);
    have_tmp = 0;
    for (size_t i = 0; i < NCLEANUP; i++)
        sigaction(cleanup_signals[i], &saved_action[i], NULL);
    sigprocmask(SIG_SETMASK, &old, NULL);
    free(o->final_path);
    free(o->tmp_path);
    memset(o, 0, sizeof *o);
    return r;
}

int cli_mkstemp(char *tmpl)
{
    int fd = mkstemp(tmpl);
    if (fd < 0)
        return -1;
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0) {
        int e = errno;
        close(fd);
        unlink(tmpl);
        errno = e;
        return -1;
    }
    return fd;
}

const char *cli_create_failure(const char *path, int e, char *buf,
                               size_t n)
{
    char dir[4096];
    const char *slash = strrchr(path, '/');
    size_t len = slash ? (size_t)(slash - path) : 0;
    if (slash && len == 0)
        len = 1; /* "/x": the root */
    if (len >= sizeof dir)
        len = sizeof dir - 1;
    memcpy(dir, slash ? path : ".", slash ? len : 1);
    dir[slash ? len : 1] = '\0';
    struct stat sb;
    if (e == ENOENT && stat(dir, &sb) != 0)
        snprintf(buf, n, "the directory '%s' does not exist", dir);
    else if (e == ENOTDIR)
        snprintf(buf, n, "'%s' is not a directory", dir);
    else if (e == EACCES || e == EPERM)
        snprintf(buf, n, "the directory '%s' is not writable (%s)", dir,
                 strerror(e));
    else
        snprintf(buf, n, "%s", strerror(e));
    return buf;
}

/* On a terminal numbers are for reading: 10 significant digits, so that
 * a row fits the screen; files, pipes and -o keep %.17g, every bit.  The
 * answer is kept for the last descriptor asked about (one isatty per
 * table, not per number). */
int cli_on_screen(FILE *f)
{
    static int fd = -1, tty;
    int k = fileno(f);
    if (k != fd) {
        fd = k;
        tty = k >= 0 && isatty(k);
    }
    return tty;
}

void cli_num(FILE *f, double v)
{
    fprintf(f, cli_on_screen(f) ? "%.10g" : "%.17g", v);
}

void cli_tsv_num(FILE *f, double v, int last)
{
    cli_num(f, v);
    fputc(last ? '\n' : '\t', f);
}

static void write_to_file(void *ctx, const char *s, size_t len)
{
    fwrite(s, 1, len, ctx);
}

yajl_gen cli_json_open(FILE *f)
{
    yajl_gen g = yajl_gen_alloc(NULL);
    if (g)
        yajl_gen_config(g, yajl_gen_print_callback, write_to_file, f);
    return g;
}

void cli_json_num(yajl_gen g, double v)
{
    char buf[40];
    if (!isfinite(v)) { /* JSON has no NaN/inf */
        yajl_gen_null(g);
        return;
    }
    int n = snprintf(buf, sizeof buf, "%.17g", v);
    yajl_gen_number(g, buf, (size_t)n);
}

/* Length of the well-formed UTF-8 sequence that starts s (Unicode,
 * Table 3-7: no overlong forms, no surrogates, nothing above U+10FFFF), or
 * 0 if none does.  s is NUL-terminated, so a truncated sequence stops at
 * the NUL, which is no continuation byte. */
static size_t utf8_sequence(const unsigned char *s)
{
    unsigned c = s[0], lo = 0x80, hi = 0xBF;
    if (c < 0x80)
        return 1;
    if (c < 0xC2 || c > 0xF4)
        return 0;
    size_t n = c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
    if (c == 0xE0)
        lo = 0xA0;
    else if (c == 0xED)
        hi = 0x9F;
    else if (c == 0xF0)
        lo = 0x90;
    else if (c == 0xF4)
        hi = 0x8F;
    if (s[1] < lo || s[1] > hi)
        return 0;
    for (size_t i = 2; i < n; i++)
        if ((s[i] & 0xC0) != 0x80)
            return 0;
    return n;
}

void cli_json_str(yajl_gen g, const char *s)
{
    static const unsigned char replacement[3] = {0xEF, 0xBF, 0xBD};
    const unsigned char *u = (const unsigned char *)s;
    size_t n = strlen(s), bad = 0;
    for (size_t i = 0, k; i < n; i += k ? k : 1)
        bad += (k = utf8_sequence(u + i)) == 0;
    if (bad == 0) {
        yajl_gen_string(g, u, n);
        return;
    }
    unsigned char *t = malloc(n + 2 * bad);
    if (!t) {
        yajl_gen_string(g, replacement, sizeof replacement);
        return;
    }
    size_t m = 0;
    for (size_t i = 0, k; i < n; i += k ? k : 1) {
        if ((k = utf8_sequence(u + i)) != 0) {
            memcpy(t + m, u + i, k);
            m += k;
        } else {
            memcpy(t + m, replacement, sizeof replacement);
            m += sizeof replacement;
        }
    }
    yajl_gen_string(g, t, m);
    free(t);
}

void cli_json_key(yajl_gen g, const char *key) { cli_json_str(g, key); }

void cli_json_close(yajl_gen g)
{
    const unsigned char *buf;
    size_t len;
    yajl_gen_get_buf(g, &buf, &len); /* flushed by the print callback */
    yajl_gen_free(g);
}

void cli_json_sequence(yajl_gen g, const char *text)
{
    yajl_gen_array_open(g);
    while (*text) {
        size_t k = strcspn(text, " ");
        if (k)
            yajl_gen_string(g, (const unsigned char *)text, k);
        text += k;
        text += strspn(text, " ");
    }
    yajl_gen_array_close(g);
}

void cli_json_multiplier(yajl_gen g, double re, double im, int trivial)
{
    yajl_gen_map_open(g);
    cli_json_key(g, "re");
    cli_json_num(g, re);
    cli_json_key(g, "im");
    cli_json_num(g, im);
    cli_json_key(g, "abs");
    cli_json_num(g, hypot(re, im));
    cli_json_key(g, "trivial");
    yajl_gen_bool(g, trivial != 0);
    if (trivial) { /* why it is exact: 1 a stick's collapse (0), 2 the
                    * kappa_i = 0 string's drift (1) */
        cli_json_key(g, "trivial_kind");
        cli_json_str(g, trivial == 2 ? "drift" : "stick");
    }
    yajl_gen_map_close(g);
}
