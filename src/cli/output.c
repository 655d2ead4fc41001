/* output.c: tables, JSON and atomic files for the CLI.
 *
 * Numbers leave as %.17g.  A file given with -o is written to a temporary
 * name in the same directory and renamed into place only when the command
 * succeeds; SIGINT/SIGTERM remove the temporary file, so an interrupted run
 * never leaves half a file. */
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "cli.h"

static volatile sig_atomic_t have_tmp;
static char tmp_for_signal[4096];

static void remove_tmp_and_die(int sig)
{
    if (have_tmp)
        unlink(tmp_for_signal);
    signal(sig, SIG_DFL);
    raise(sig);
}

int cli_out_open(cli_out *o, const cli_common *c)
{
    memset(o, 0, sizeof *o);
    if (!c->output) {
        o->f = stdout;
        return 0;
    }
    size_t n = strlen(c->output);
    if (n + 16 > sizeof tmp_for_signal)
        return cli_usage_error(c, "-o: file name too long");
    o->final_path = strdup(c->output);
    o->tmp_path = malloc(n + 16);
    if (!o->final_path || !o->tmp_path) {
        free(o->final_path);
        free(o->tmp_path);
        return cli_usage_error(c, "out of memory");
    }
    snprintf(o->tmp_path, n + 16, "%s.tmp.XXXXXX", c->output);
    int fd = mkstemp(o->tmp_path);
    if (fd < 0 || !(o->f = fdopen(fd, "w"))) {
        if (fd >= 0)
            close(fd), unlink(o->tmp_path);
        int r = cli_usage_error(c, "-o %s: cannot write there", c->output);
        free(o->final_path);
        free(o->tmp_path);
        memset(o, 0, sizeof *o);
        return r;
    }
    strcpy(tmp_for_signal, o->tmp_path);
    have_tmp = 1;
    signal(SIGINT, remove_tmp_and_die);
    signal(SIGTERM, remove_tmp_and_die);
    return 0;
}

int cli_out_close(cli_out *o, int ok)
{
    int r = 0;
    if (!o->f)
        return 0;
    if (o->f == stdout) {
        if (fflush(stdout) != 0)
            r = -1;
        return r;
    }
    if (fclose(o->f) != 0)
        ok = 0, r = -1;
    if (ok && rename(o->tmp_path, o->final_path) != 0)
        r = -1, ok = 0;
    if (!ok)
        unlink(o->tmp_path);
    have_tmp = 0;
    free(o->final_path);
    free(o->tmp_path);
    memset(o, 0, sizeof *o);
    return r;
}

void cli_tsv_num(FILE *f, double v, int last)
{
    fprintf(f, "%.17g%c", v, last ? '\n' : '\t');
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

void cli_json_str(yajl_gen g, const char *s)
{
    yajl_gen_string(g, (const unsigned char *)s, strlen(s));
}

void cli_json_key(yajl_gen g, const char *key) { cli_json_str(g, key); }

void cli_json_close(yajl_gen g)
{
    const unsigned char *buf;
    size_t len;
    yajl_gen_get_buf(g, &buf, &len); /* flushed by the print callback */
    yajl_gen_free(g);
}
