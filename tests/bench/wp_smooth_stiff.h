/* wp_smooth_stiff.h: the smooth model's default stepper against each
 * implicit one on stiff settings, and against rk8pd on the benchmark's own
 * scenarios (issue 23); see wp_smooth_stiff.c. */
#ifndef WP_SMOOTH_STIFF_H
#define WP_SMOOTH_STIFF_H

#include <stdio.h>

/* Runs the comparison, prints its table on stdout, writes
 * smooth-stiff.tsv through open_file (a name -> FILE * in the output
 * directory) and summary lines to fsum.  rounds_min: interleaved rounds at
 * least; budget: seconds a configuration may take in all, beyond which
 * rounds stop. */
void wss_run(FILE *fsum, FILE *(*open_file)(const char *name),
             void (*close_file)(FILE *f), int rounds_min, double budget);

#endif
