/* stickslip/stickslip.h: libstickslip, friction-induced torsional vibration
 * of a drill-string's bottom-hole assembly.
 *
 * One include for the whole library.  Names carry the prefix ss_.  The model
 * and its notation are those of "On the modelling of Coulomb friction"
 * (equation numbers in comments refer to it); its defects are listed in the
 * report's errata chapter.
 *
 * No process-wide state.  The library never calls gsl_set_error_handler:
 * GSL's error handler, one for the whole process, stays the
 * application's, and calls on different threads do not race over it.
 * Every GSL call that GSL could answer through gsl_error is checked
 * first (its arguments, and the values GSL's solvers would reject), so
 * that failures come back as status codes and the handler is not called.
 * What the library cannot check is GSL's own out-of-memory, an exactly
 * singular Newton matrix inside an implicit stepper (rk1imp, rk2imp,
 * rk4imp, bsimp, msbdf: a zero pivot of I - h gamma J; or, with atol = 0,
 * GSL's error level at a component exactly 0) and GSL's internal
 * consistency checks (msadams, msbdf): those call the application's
 * handler, as its own GSL calls would.  GSL's default handler aborts, so
 * an application that must never abort there calls
 * gsl_set_error_handler_off() (or installs a handler of its own) once,
 * before starting threads; the stickslip command does.
 *
 * Results that do not depend on the CPU.  The elementary functions of the
 * piecewise solution (e^x - 1, e^x, cosh, sinh, log, sin, cos) are the
 * library's own (src/portable_math.c), not glibc's, whose libm and
 * libmvec choose their code by the CPU: the same bits on every x86-64
 * host, so that a map sharded across hosts merges into exactly the
 * unsharded table.  make MODE_EXP=mvec takes glibc's vector math for the
 * slip and stick phases instead (faster; the last bits then depend on the
 * CPU).
 */
#ifndef STICKSLIP_STICKSLIP_H
#define STICKSLIP_STICKSLIP_H

#define SS_VERSION_MAJOR 0
#define SS_VERSION_MINOR 1
#define SS_VERSION_PATCH 0
#define SS_VERSION_STRING "0.1.0"

#include "status.h"
#include "params.h"
#include "eig.h"
#include "piecewise.h"
#include "friction.h"
#include "returnmap.h"
#include "smooth.h"
#include "orbit.h"
#include "continuation.h"
#include "compare.h"
#include "smooth_cycles.h"
#include "opmap.h"
#include "curve2.h"
#include "branch_switch.h"
#include "cycle_model.h"
#include "bvp.h"
#include "smooth_bvp.h"
#include "shard.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Version of the library actually linked (may differ from the header). */
const char *ss_version(void);

#ifdef __cplusplus
}
#endif
#endif
