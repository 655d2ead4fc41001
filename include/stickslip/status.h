/* stickslip/status.h: status codes shared by every libstickslip call.
 *
 * The library never prints and never exits.  Every fallible call returns an
 * int status: 0 is success, a positive value is informational (the call did
 * what was asked and reports how it ended), a negative value is a failure.
 * Each code has a name (ss_status_name) and a sentence (ss_status_message).
 * Calls that can explain a failure in more detail take an ss_error *, which
 * may be NULL; when given, it receives the status and a message that names
 * the offending input.
 */
#ifndef STICKSLIP_STATUS_H
#define STICKSLIP_STATUS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

enum ss_status {
    SS_OK = 0,          /* success */
    SS_HORIZON = 1,     /* no event before the requested horizon */
    SS_NEVER = 2,       /* the phase provably never ends */
    SS_STALLED = 3,     /* the method can go no further there (a
                         * continuation whose steps collapse); the
                         * message says where and why */

    SS_EINVAL = -1,     /* invalid argument or parameter value */
    SS_ENOMEM = -2,     /* out of memory */
    SS_EDOMAIN = -3,    /* parameters outside what the method supports */
    SS_ECASCADE = -4,   /* events pile up at one instant (Zeno-like) */
    SS_ENUMERIC = -5,   /* a non-finite number appeared */
    SS_ELAPACK = -6,    /* a LAPACK routine failed */
    SS_EGSL = -7,       /* a GSL routine failed */
    SS_EMAXITER = -8,   /* an iteration did not converge in its budget */
    SS_ESTATE = -9,     /* the state is inconsistent with the phase */
    SS_EIO = -10,       /* input/output failure */
    SS_ESTEP = -11,     /* an integrator step size underflowed */
    SS_EINTERRUPT = -12 /* interrupted on request (SIGINT) */
};

typedef struct ss_error {
    int status;
    char message[256];
} ss_error;

/* "SS_OK", "SS_ECASCADE", ...; "SS_UNKNOWN" for a code not listed above. */
const char *ss_status_name(int status);
/* A sentence describing the code (no trailing newline). */
const char *ss_status_message(int status);

/* Fill err (if non-NULL) with status and a printf-style message; returns
 * status so that callers can write `return ss_error_set(err, ...)`. */
int ss_error_set(ss_error *err, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif
