/* fuzz_params_assign.c: libFuzzer target for `-s NAME=VALUE`
 * (ss_params_assign).
 *
 * The input, cut at its first NUL, is the assignment.  Besides "no crash,
 * no undefined behaviour", the result is checked against an independent
 * statement of the contract (README, "The CLI contract"; params.h):
 *   - accepted iff shorter than 256 bytes, of the form NAME=VALUE with NAME
 *     (blanks trimmed) one of the 13 names, VALUE (blanks around it
 *     allowed) wholly a decimal number (no 0x) that is finite, not an
 *     overflow, and of the parameter's sign (> 0 or >= 0);
 *   - when accepted, exactly that field changes, to strtod's value bit for
 *     bit; when refused, nothing changes and the message is a non-empty
 *     string that names the parameter (when the name is known). */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include "fuzz_check.h"
#include "stickslip/stickslip.h"

static const struct {
    const char *name;
    int positive; /* 1: > 0, 0: >= 0 */
} names[SS_NPARAMS] = {
    {"J_T", 1}, {"J_B", 1}, {"k", 1}, {"W", 1}, {"Omega_0", 0},
    {"kappa_p", 0}, {"kappa_i", 0}, {"beta_v", 0}, {"C_f", 1},
    {"S_f", 1}, {"beta", 1}, {"A", 0}, {"B", 0},
};

static double *field(ss_params *p, int i)
{
    double *f[SS_NPARAMS] = {&p->J_T, &p->J_B, &p->k, &p->W, &p->Omega_0,
                             &p->kappa_p, &p->kappa_i, &p->beta_v, &p->C_f,
                             &p->S_f, &p->beta, &p->A, &p->B};
    return f[i];
}

/* The oracle: index of the parameter and its value, or -1 if refused. */
static int expected(const char *s, double *value, int *known)
{
    *known = -1;
    if (strlen(s) >= 256)
        return -1;
    const char *eq = strchr(s, '=');
    if (!eq)
        return -1;
    const char *a = s, *b = eq;
    while (a < b && isspace((unsigned char)*a))
        a++;
    while (b > a && isspace((unsigned char)b[-1]))
        b--;
    int idx = -1;
    for (int i = 0; i < SS_NPARAMS; i++)
        if (strlen(names[i].name) == (size_t)(b - a)
            && memcmp(names[i].name, a, (size_t)(b - a)) == 0)
            idx = i;
    *known = idx;
    if (idx < 0)
        return -1;
    const char *v = eq + 1;
    while (isspace((unsigned char)*v))
        v++;
    if (!*v)
        return -1;
    const char *d = v + (*v == '+' || *v == '-');
    if (d[0] == '0' && (d[1] == 'x' || d[1] == 'X'))
        return -1; /* decimal only: hexadecimal is refused */
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    if (end == v)
        return -1;
    int overflow = errno == ERANGE && fabs(x) > 1;
    while (isspace((unsigned char)*end))
        end++;
    if (*end || overflow || !isfinite(x))
        return -1;
    if (names[idx].positive ? !(x > 0) : x < 0)
        return -1;
    *value = x;
    return idx;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    for (int i = 0; i < SS_NPARAMS; i++) /* the oracle's table is right */
        CHECK(strcmp(ss_param_name(i), names[i].name) == 0);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 4096)
        return 0;
    char *s = malloc(size + 1);
    if (!s)
        return 0;
    memcpy(s, data, size);
    s[size] = '\0';

    ss_params p, before;
    ss_params_default(&p);
    before = p;
    ss_error err;
    memset(&err, 'x', sizeof err); /* an unterminated message is caught */
    int st = ss_params_assign(&p, s, &err);

    double v = 0;
    int known, idx = expected(s, &v, &known);
    if (idx >= 0) {
        CHECK(st == SS_OK);
        for (int i = 0; i < SS_NPARAMS; i++)
            CHECK(same_bits(*field(&p, i),
                            i == idx ? v : *field(&before, i)));
    } else {
        CHECK(st == SS_EINVAL);
        CHECK(err.status == st);
        CHECK_MESSAGE(err);
        CHECK(memcmp(&p, &before, sizeof p) == 0);
        if (known >= 0)
            CHECK(strstr(err.message, names[known].name) != NULL);
    }
    /* a NULL error pointer is allowed */
    ss_params q;
    ss_params_default(&q);
    CHECK(ss_params_assign(&q, s, NULL) == st);
    free(s);
    return 0;
}
