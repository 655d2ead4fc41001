/* stickslip/params.h: the model's parameters (paper, Table 2, plus J_T).
 *
 * Names are the paper's symbols in ASCII; units are SI as in Table 2.
 *   J_T      top-drive inertia               kg m^2   (> 0; Table 2 omits it)
 *   J_B      BHA inertia                     kg m^2   (> 0)
 *   k        string torsional stiffness      N m/rad  (> 0)
 *   W        weight on bit                   N        (> 0)
 *   Omega_0  target rotary speed             rad/s    (>= 0)
 *   kappa_p  proportional gain, eq. (3)      N m s    (>= 0)
 *   kappa_i  integral gain, eq. (3)          N m      (>= 0)
 *   beta_v   viscous damping, eq. (4)        N m s    (>= 0)
 *   C_f      kinetic friction, eq. (5)       m        (> 0)
 *   S_f      static friction, eq. (5)        m        (> C_f)
 *   beta     smooth profile scale, eq. (6)   m        (> 0)
 *   A, B     smooth profile shape, eq. (6)   1        (>= 0)
 *
 * ss_params_default fills Table 2; J_T gets SS_DEFAULT_J_T, identified in
 * doc/J_T.md from the paper's qualitative statements (ERRATA item 1).
 */
#ifndef STICKSLIP_PARAMS_H
#define STICKSLIP_PARAMS_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Identified default for the top-drive inertia; see doc/J_T.md. */
#define SS_DEFAULT_J_T 500.0

/* Which friction model a computation uses: the paper's discontinuous
 * friction solved piecewise in closed form, or the smoothed friction law
 * integrated numerically (smooth.h).  Calls that serve both (operating
 * maps, two-parameter curves) take one of these. */
typedef enum ss_model {
    SS_MODEL_PIECEWISE = 0,
    SS_MODEL_SMOOTH = 1
} ss_model;

typedef struct ss_params {
    double J_T, J_B, k, W, Omega_0, kappa_p, kappa_i, beta_v, C_f, S_f;
    double beta, A, B;
} ss_params;

/* Number of named parameters and their names, in the order listed above. */
#define SS_NPARAMS 13
const char *ss_param_name(int index);      /* NULL when out of range */
int ss_param_index(const char *name);      /* -1 when unknown */

void ss_params_default(ss_params *p);

/* Read or write a parameter by name.  ss_params_set checks the single value
 * (finite, sign); ss_params_set_text also parses the text as a number (the
 * whole text must be a number).  Neither checks relations between values
 * (S_f > C_f): call ss_params_check once all values are in. */
int ss_params_get(const ss_params *p, const char *name, double *value,
                  ss_error *err);
int ss_params_set(ss_params *p, const char *name, double value, ss_error *err);
int ss_params_set_text(ss_params *p, const char *name, const char *text,
                       ss_error *err);

/* Parse "NAME=VALUE" (spaces around '=' allowed). */
int ss_params_assign(ss_params *p, const char *assignment, ss_error *err);

/* Read a file of "NAME = VALUE" lines; '#' starts a comment; blank lines are
 * ignored.  Messages name the file and the line. */
int ss_params_read_file(ss_params *p, const char *path, ss_error *err);

/* Check every value and the relations between them. */
int ss_params_check(const ss_params *p, ss_error *err);

#ifdef __cplusplus
}
#endif
#endif
