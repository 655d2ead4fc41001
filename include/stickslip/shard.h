/* stickslip/shard.h: a map computed in parts (shards) and joined again.
 * Grid point k (k = i + nx j, i along x) belongs to shard k mod N.  A part
 * is a text table: "## " lines describing everything its rows depend on
 * (the grid, the model and its settings, the initial state, the
 * parameters; then "## shard I N"), the column header with an index
 * column first ("#index\t..."), and its rows, each led by its point's
 * index.  Parts of one map agree in every description line but the
 * shard's; merging them orders the rows by index, without the index,
 * under the header without it: the table an unsharded run writes. */
#ifndef STICKSLIP_SHARD_H
#define STICKSLIP_SHARD_H

#include <stddef.h>
#include "params.h"
#include "piecewise.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ss_shard_desc {
    const char *xname, *yname;      /* the axes: NAME from A to B, N points */
    double xa, xb, ya, yb;
    int nx, ny;
    const char *model;              /* the cycle model's name */
    ss_rule rule;
    double t_end;
    int bistable;
    double ic[4];
    const char *stepper;            /* an integrator's settings (NULL: the
                                     * model integrates nothing) */
    double rtol, atol, eps_stick;
    ss_params p;
    int shard, nshards;
} ss_shard_desc;

/* The description's "## " lines (malloc'd, NUL-terminated; NULL when out
 * of memory). */
char *ss_shard_describe(const ss_shard_desc *d);

typedef struct ss_shard_part {
    char *desc;           /* the "## " lines but the shard's */
    char *header;         /* the column header, without "index\t" */
    int shard, nshards;
    long nx, ny;
    char **rows;          /* rows (each with its newline), without the
                           * index column */
    long *index;
    long nrows;
} ss_shard_part;

/* Read a part: SS_OK, SS_EIO (cannot open: the message names the path
 * and why) or SS_EINVAL (not a part, a row without its index). */
int ss_shard_read(const char *path, ss_shard_part *pt, ss_error *err);
void ss_shard_part_free(ss_shard_part *pt);

/* Join nparts parts (paths: their names, for messages): *table (malloc'd,
 * the caller frees it, not its strings, which are the parts') receives
 * the nx ny rows in index order.  SS_EINVAL, naming the part, where one
 * is of another map, a shard comes twice, a point is outside its shard or
 * twice, or a shard or a point is missing. */
int ss_shard_merge(const ss_shard_part *parts, const char *const *paths,
                   int nparts, char ***table, long *npoints, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
