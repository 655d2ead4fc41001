/* opmap_shard.c: a map's parts, their description, reading and merging
 * (stickslip/shard.h). */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "stickslip/stickslip.h"
#include "stickslip/shard.h"

/* printf into a growing string; -1 when out of memory */
static int add(char **s, size_t *len, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int add(char **s, size_t *len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (k < 0)
        return -1;
    char *r = realloc(*s, *len + (size_t)k + 1);
    if (!r)
        return -1;
    va_start(ap, fmt);
    vsnprintf(r + *len, (size_t)k + 1, fmt, ap);
    va_end(ap);
    *s = r;
    *len += (size_t)k;
    return 0;
}

char *ss_shard_describe(const ss_shard_desc *d)
{
    char *s = NULL;
    size_t n = 0;
    int bad = add(&s, &n, "## stickslip map part\n");
    bad |= add(&s, &n, "## x %s %.17g %.17g %d\n", d->xname, d->xa, d->xb,
               d->nx);
    bad |= add(&s, &n, "## y %s %.17g %.17g %d\n", d->yname, d->ya, d->yb,
               d->ny);
    bad |= add(&s, &n, "## model %s rule %s t_end %.17g bistable %d\n",
               d->model, ss_rule_name(d->rule), d->t_end, d->bistable);
    bad |= add(&s, &n, "## ic %.17g %.17g %.17g %.17g\n", d->ic[0], d->ic[1],
               d->ic[2], d->ic[3]);
    if (d->stepper)
        bad |= add(&s, &n, "## smooth stepper %s rtol %.17g atol %.17g "
                   "eps_stick %.17g\n", d->stepper, d->rtol, d->atol,
                   d->eps_stick);
    bad |= add(&s, &n, "## params");
    for (int i = 0; i < SS_NPARAMS; i++) {
        double v;
        ss_params_get(&d->p, ss_param_name(i), &v, NULL);
        bad |= add(&s, &n, " %s=%.17g", ss_param_name(i), v);
    }
    bad |= add(&s, &n, "\n## shard %d %d\n", d->shard, d->nshards);
    if (bad) {
        free(s);
        return NULL;
    }
    return s;
}

static char *read_line(FILE *f)
{
    size_t cap = 0;
    char *line = NULL;
    ssize_t len = getline(&line, &cap, f);
    if (len < 0) {
        free(line);
        return NULL;
    }
    return line;
}

static int append(char **s, const char *t)
{
    size_t a = *s ? strlen(*s) : 0, b = strlen(t);
    char *r = realloc(*s, a + b + 1);
    if (!r)
        return -1;
    memcpy(r + a, t, b + 1);
    *s = r;
    return 0;
}

void ss_shard_part_free(ss_shard_part *pt)
{
    free(pt->desc);
    free(pt->header);
    for (long i = 0; i < pt->nrows; i++)
        free(pt->rows[i]);
    free(pt->rows);
    free(pt->index);
    memset(pt, 0, sizeof *pt);
}

int ss_shard_read(const char *path, ss_shard_part *pt, ss_error *err)
{
    memset(pt, 0, sizeof *pt);
    pt->shard = -1;
    FILE *f = fopen(path, "r");
    if (!f)
        return ss_error_set(err, SS_EIO, "%s: %s", path, strerror(errno));
    char *line;
    int ok = 1, have_x = 0, have_y = 0;
    long cap = 0;
    while (ok && (line = read_line(f))) {
        if (strncmp(line, "## ", 3) == 0) {
            if (strncmp(line, "## shard ", 9) == 0) {
                if (sscanf(line + 9, "%d %d", &pt->shard, &pt->nshards) != 2)
                    ok = 0;
            } else {
                if (strncmp(line, "## x ", 5) == 0)
                    have_x = sscanf(line + 5, "%*s %*s %*s %ld", &pt->nx) == 1;
                if (strncmp(line, "## y ", 5) == 0)
                    have_y = sscanf(line + 5, "%*s %*s %*s %ld", &pt->ny) == 1;
                if (append(&pt->desc, line))
                    ok = 0;
            }
        } else if (strncmp(line, "#index\t", 7) == 0) {
            pt->header = malloc(strlen(line));
            if (pt->header) {
                pt->header[0] = '#';
                strcpy(pt->header + 1, line + 7);
            } else
                ok = 0;
        } else if (line[0] != '#' && pt->header) {
            char *end;
            errno = 0;
            long k = strtol(line, &end, 10);
            if (errno || end == line || *end != '\t') {
                int st = ss_error_set(err, SS_EINVAL, "%s: row %ld has no "
                                      "index", path, pt->nrows + 1);
                free(line);
                fclose(f);
                return st;
            }
            if (pt->nrows == cap) {
                cap = cap ? 2 * cap : 256;
                char **r = realloc(pt->rows, (size_t)cap * sizeof *r);
                long *x = r ? realloc(pt->index, (size_t)cap * sizeof *x)
                            : NULL;
                if (r)
                    pt->rows = r;
                if (!r || !x) {
                    free(line);
                    fclose(f);
                    return ss_error_set(err, SS_ENOMEM, "%s: out of memory",
                                        path);
                }
                pt->index = x;
            }
            pt->index[pt->nrows] = k;
            pt->rows[pt->nrows] = strdup(end + 1);
            if (!pt->rows[pt->nrows])
                ok = 0;
            pt->nrows++;
        } else
            ok = 0;
        free(line);
    }
    int bad = ferror(f);
    fclose(f);
    if (!ok || bad || !pt->desc || !pt->header || pt->shard < 0 || !have_x
        || !have_y || strncmp(pt->desc, "## stickslip map part\n", 22) != 0)
        return ss_error_set(err, SS_EINVAL, "%s: not a part written by "
                            "`stickslip map --shard`", path);
    return SS_OK;
}

int ss_shard_merge(const ss_shard_part *parts, const char *const *paths,
                   int nparts, char ***table_out, long *npoints_out,
                   ss_error *err)
{
    const ss_shard_part *p0 = &parts[0];
    long npoints = p0->nx * p0->ny;
    int *seen = calloc((size_t)(p0->nshards > 0 ? p0->nshards : 1),
                       sizeof *seen);
    char **table = calloc((size_t)(npoints > 0 ? npoints : 1),
                          sizeof *table);
    int st = SS_OK;
    *table_out = NULL;
    *npoints_out = 0;
    if (!seen || !table)
        st = ss_error_set(err, SS_ENOMEM, "out of memory");
    for (int i = 0; i < nparts && !st; i++) {
        const ss_shard_part *pi = &parts[i];
        const char *path = paths[i];
        if (strcmp(pi->desc, p0->desc) || strcmp(pi->header, p0->header)
            || pi->nshards != p0->nshards)
            st = ss_error_set(err, SS_EINVAL, "%s: not a part of the same "
                              "map as %s", path, paths[0]);
        else if (pi->shard >= pi->nshards)
            st = ss_error_set(err, SS_EINVAL, "%s: shard %d/%d: no such "
                              "shard", path, pi->shard, pi->nshards);
        else if (seen[pi->shard]++)
            st = ss_error_set(err, SS_EINVAL, "%s: shard %d/%d given twice",
                              path, pi->shard, pi->nshards);
        for (long r = 0; r < pi->nrows && !st; r++) {
            long k = pi->index[r];
            if (k < 0 || k >= npoints || k % pi->nshards != pi->shard)
                st = ss_error_set(err, SS_EINVAL, "%s: point %ld does not "
                                  "belong to shard %d/%d", path, k,
                                  pi->shard, pi->nshards);
            else if (table[k])
                st = ss_error_set(err, SS_EINVAL, "%s: point %ld given "
                                  "twice", path, k);
            else
                table[k] = pi->rows[r];
        }
    }
    for (int s = 0; s < p0->nshards && !st; s++)
        if (!seen[s])
            st = ss_error_set(err, SS_EINVAL, "shard %d/%d is missing", s,
                              p0->nshards);
    for (long k = 0; k < npoints && !st; k++)
        if (!table[k])
            st = ss_error_set(err, SS_EINVAL, "point %ld is missing (a "
                              "truncated part?)", k);
    free(seen);
    if (st) {
        free(table);
        return st;
    }
    *table_out = table;
    *npoints_out = npoints;
    return SS_OK;
}
