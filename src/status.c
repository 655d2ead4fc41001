/* status.c: names and messages of the status codes (stickslip/status.h). */
#include <stdarg.h>
#include <stdio.h>
#include "stickslip/stickslip.h"

static const struct {
    int code;
    const char *name, *message;
} status_table[] = {
    {SS_OK, "SS_OK", "success"},
    {SS_HORIZON, "SS_HORIZON", "no event before the horizon"},
    {SS_NEVER, "SS_NEVER", "the phase never ends"},
    {SS_STALLED, "SS_STALLED", "the method can go no further"},
    {SS_EINVAL, "SS_EINVAL", "invalid argument"},
    {SS_ENOMEM, "SS_ENOMEM", "out of memory"},
    {SS_EDOMAIN, "SS_EDOMAIN", "parameters outside the method's domain"},
    {SS_ECASCADE, "SS_ECASCADE", "events pile up at one instant"},
    {SS_ENUMERIC, "SS_ENUMERIC", "a non-finite number appeared"},
    {SS_ELAPACK, "SS_ELAPACK", "a LAPACK routine failed"},
    {SS_EGSL, "SS_EGSL", "a GSL routine failed"},
    {SS_EMAXITER, "SS_EMAXITER", "iteration budget exhausted"},
    {SS_ESTATE, "SS_ESTATE", "state inconsistent with the phase"},
    {SS_EIO, "SS_EIO", "input/output failure"},
    {SS_ESTEP, "SS_ESTEP", "integrator step size underflow"},
    {SS_EINTERRUPT, "SS_EINTERRUPT", "interrupted"},
};

#define NSTATUS (sizeof status_table / sizeof status_table[0])

const char *ss_status_name(int status)
{
    for (size_t i = 0; i < NSTATUS; i++)
        if (status_table[i].code == status)
            return status_table[i].name;
    return "SS_UNKNOWN";
}

const char *ss_status_message(int status)
{
    for (size_t i = 0; i < NSTATUS; i++)
        if (status_table[i].code == status)
            return status_table[i].message;
    return "unknown status";
}

int ss_error_set(ss_error *err, int status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->status = status;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return status;
}

const char *ss_version(void) { return SS_VERSION_STRING; }
