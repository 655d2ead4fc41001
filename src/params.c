/* params.c: the parameter set of Table 2 (plus J_T), named access and
 * validation.  Every refusal names the input. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include "stickslip/stickslip.h"

enum sign_rule { POSITIVE, NONNEGATIVE };

static const struct {
    const char *name;
    size_t offset;
    enum sign_rule rule;
    const char *unit;
} param_table[SS_NPARAMS] = {
    {"J_T", offsetof(ss_params, J_T), POSITIVE, "kg m^2"},
    {"J_B", offsetof(ss_params, J_B), POSITIVE, "kg m^2"},
    {"k", offsetof(ss_params, k), POSITIVE, "N m/rad"},
    {"W", offsetof(ss_params, W), POSITIVE, "N"},
    {"Omega_0", offsetof(ss_params, Omega_0), NONNEGATIVE, "rad/s"},
    {"kappa_p", offsetof(ss_params, kappa_p), NONNEGATIVE, "N m s"},
    {"kappa_i", offsetof(ss_params, kappa_i), NONNEGATIVE, "N m"},
    {"beta_v", offsetof(ss_params, beta_v), NONNEGATIVE, "N m s"},
    {"C_f", offsetof(ss_params, C_f), POSITIVE, "m"},
    {"S_f", offsetof(ss_params, S_f), POSITIVE, "m"},
    {"beta", offsetof(ss_params, beta), POSITIVE, "m"},
    {"A", offsetof(ss_params, A), NONNEGATIVE, "1"},
    {"B", offsetof(ss_params, B), NONNEGATIVE, "1"},
};

const char *ss_param_name(int index)
{
    return index >= 0 && index < SS_NPARAMS ? param_table[index].name : NULL;
}

int ss_param_index(const char *name)
{
    if (!name)
        return -1;
    for (int i = 0; i < SS_NPARAMS; i++)
        if (strcmp(param_table[i].name, name) == 0)
            return i;
    return -1;
}

static double *field(ss_params *p, int i)
{
    return (double *)((char *)p + param_table[i].offset);
}

void ss_params_default(ss_params *p)
{
    /* Table 2; J_T identified in doc/J_T.md (ERRATA item 1). */
    p->J_T = SS_DEFAULT_J_T;
    p->J_B = 446.0;
    p->k = 315.0;
    p->W = 1e5;
    p->Omega_0 = 13.09;
    p->kappa_p = 750.0;
    p->kappa_i = 50.0;
    p->beta_v = 0.0;
    p->C_f = 0.041;
    p->S_f = 0.100;
    p->beta = 1.0 / 27.0;
    p->A = 20.0;
    p->B = 20.0;
}

static int unknown(const char *name, ss_error *err)
{
    return ss_error_set(err, SS_EINVAL,
                        "unknown parameter '%s' (known: J_T J_B k W Omega_0 "
                        "kappa_p kappa_i beta_v C_f S_f beta A B)",
                        name ? name : "(null)");
}

int ss_params_get(const ss_params *p, const char *name, double *value,
                  ss_error *err)
{
    int i = ss_param_index(name);
    if (i < 0)
        return unknown(name, err);
    *value = *field((ss_params *)p, i);
    return SS_OK;
}

static int check_value(int i, double v, ss_error *err)
{
    const char *n = param_table[i].name;
    if (!isfinite(v))
        return ss_error_set(err, SS_EINVAL, "parameter %s = %g is not finite",
                            n, v);
    if (param_table[i].rule == POSITIVE && !(v > 0))
        return ss_error_set(err, SS_EINVAL,
                            "parameter %s = %g must be positive (%s)", n, v,
                            param_table[i].unit);
    if (param_table[i].rule == NONNEGATIVE && v < 0)
        return ss_error_set(err, SS_EINVAL,
                            "parameter %s = %g must not be negative (%s)", n,
                            v, param_table[i].unit);
    return SS_OK;
}

int ss_params_set(ss_params *p, const char *name, double value, ss_error *err)
{
    int i = ss_param_index(name);
    if (i < 0)
        return unknown(name, err);
    int st = check_value(i, value, err);
    if (st == SS_OK)
        *field(p, i) = value;
    return st;
}

/* Parse a whole string as a finite double; leading/trailing blanks allowed. */
static int parse_number(const char *text, double *v)
{
    char *end;
    if (!text)
        return -1;
    while (isspace((unsigned char)*text))
        text++;
    if (*text == '\0')
        return -1;
    /* decimal only: strtod's hexadecimal (0x10 = 16) is refused */
    const char *digits = text + (*text == '+' || *text == '-');
    if (digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X'))
        return -3;
    errno = 0;
    *v = strtod(text, &end);
    if (end == text)
        return -1;
    while (isspace((unsigned char)*end))
        end++;
    if (*end != '\0')
        return -1;
    if (errno == ERANGE && fabs(*v) > 1.0)
        return -2; /* overflow: 1e309 */
    return 0;
}

int ss_params_set_text(ss_params *p, const char *name, const char *text,
                       ss_error *err)
{
    int i = ss_param_index(name);
    if (i < 0)
        return unknown(name, err);
    double v;
    int r = parse_number(text, &v);
    if (r == -2)
        return ss_error_set(err, SS_EINVAL,
                            "parameter %s = '%s' is out of range", name, text);
    if (r == -3)
        return ss_error_set(err, SS_EINVAL, "parameter %s = '%s' is "
                            "hexadecimal: write the value in decimal", name,
                            text);
    if (r < 0)
        return ss_error_set(err, SS_EINVAL,
                            "parameter %s = '%s' is not a number", name,
                            text ? text : "");
    return ss_params_set(p, name, v, err);
}

/* Split "NAME = VALUE" into trimmed name and value (modifies buf). */
static int split_assignment(char *buf, char **name, char **value)
{
    char *eq = strchr(buf, '=');
    if (!eq)
        return -1;
    *eq = '\0';
    char *n = buf, *v = eq + 1;
    while (isspace((unsigned char)*n))
        n++;
    char *e = n + strlen(n);
    while (e > n && isspace((unsigned char)e[-1]))
        *--e = '\0';
    while (isspace((unsigned char)*v))
        v++;
    e = v + strlen(v);
    while (e > v && isspace((unsigned char)e[-1]))
        *--e = '\0';
    *name = n;
    *value = v;
    return 0;
}

int ss_params_assign(ss_params *p, const char *assignment, ss_error *err)
{
    char buf[256];
    if (!assignment || strlen(assignment) >= sizeof buf)
        return ss_error_set(err, SS_EINVAL,
                            "assignment '%.40s' is too long or missing",
                            assignment ? assignment : "");
    strcpy(buf, assignment);
    char *name, *value;
    if (split_assignment(buf, &name, &value) < 0)
        return ss_error_set(err, SS_EINVAL,
                            "'%s' is not of the form NAME=VALUE", assignment);
    return ss_params_set_text(p, name, value, err);
}

/* At most this many bytes are read from a parameter file: a device such as
 * /dev/zero or a runaway file is refused instead of read forever. */
#define PARAMS_FILE_MAX (1L << 20)

int ss_params_read_file(ss_params *p, const char *path, ss_error *err)
{
    /* Non-blocking open, so that a FIFO cannot hang us; only regular files */
    int fd = open(path, O_RDONLY | O_NONBLOCK);
    if (fd < 0)
        return ss_error_set(err, SS_EIO, "cannot open parameter file '%s'",
                            path);
    struct stat sb;
    if (fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
        close(fd);
        return ss_error_set(err, SS_EIO, "parameter file '%s' is not a "
                            "regular file", path);
    }
    FILE *f = fdopen(fd, "r");
    if (!f) {
        close(fd);
        return ss_error_set(err, SS_EIO, "cannot read parameter file '%s'",
                            path);
    }
    char *line = NULL;
    size_t cap = 0;
    long total = 0;
    int lineno = 0, st = SS_OK;
    ss_params trial = *p; /* all or nothing */
    int seen[SS_NPARAMS] = {0}; /* the line that set each name */
    ssize_t got;
    while (st == SS_OK && (got = getline(&line, &cap, f)) >= 0) {
        lineno++;
        total += got;
        if (total > PARAMS_FILE_MAX) {
            st = ss_error_set(err, SS_EINVAL, "%s: larger than %ld bytes",
                              path, PARAMS_FILE_MAX);
            break;
        }
        if ((size_t)got != strlen(line)) {
            st = ss_error_set(err, SS_EINVAL, "%s:%d: binary data (a NUL "
                              "byte)", path, lineno);
            break;
        }
        if (got > 255) {
            st = ss_error_set(err, SS_EINVAL, "%s:%d: line too long", path,
                              lineno);
            break;
        }
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        char *s = line;
        if (lineno == 1 && strncmp(s, "\xEF\xBB\xBF", 3) == 0)
            s += 3; /* a UTF-8 byte-order mark (editors write one) */
        while (isspace((unsigned char)*s))
            s++;
        if (*s == '\0')
            continue;
        char *name, *value;
        ss_error e1;
        if (split_assignment(s, &name, &value) < 0)
            st = ss_error_set(err, SS_EINVAL,
                              "%s:%d: expected NAME = VALUE", path, lineno);
        else if (ss_param_index(name) >= 0
                 && seen[ss_param_index(name)])
            /* a name twice is a mistake more often than an override */
            st = ss_error_set(err, SS_EINVAL, "%s:%d: %s is set again (first "
                              "at line %d)", path, lineno, name,
                              seen[ss_param_index(name)]);
        else if ((st = ss_params_set_text(&trial, name, value, &e1)) != SS_OK)
            ss_error_set(err, st, "%s:%d: %s", path, lineno, e1.message);
        else
            seen[ss_param_index(name)] = lineno;
    }
    if (st == SS_OK && ferror(f))
        st = ss_error_set(err, SS_EIO, "cannot read parameter file '%s'",
                          path);
    free(line);
    fclose(f);
    if (st == SS_OK)
        *p = trial;
    return st;
}

int ss_params_check(const ss_params *p, ss_error *err)
{
    for (int i = 0; i < SS_NPARAMS; i++) {
        int st = check_value(i, *field((ss_params *)p, i), err);
        if (st != SS_OK)
            return st;
    }
    /* The closed form's rates: the slip system's eigenvalues (eq. 19) are
     * of the order of these, and its eigenvectors (eq. 20) carry their
     * cubes times an inertia, squared in a norm: beyond 1e30 1/s they
     * overflow (J_B = 1e-100 gave |lambda| = 1.8e51 and no finite
     * eigenvector).  No drill string comes near. */
    const struct { const char *what; double v; } rate[] = {
        {"sqrt(k / J_B)", sqrt(p->k / p->J_B)},
        {"sqrt(k / J_T)", sqrt(p->k / p->J_T)},
        {"beta_v / J_B", p->beta_v / p->J_B},
        {"beta_v / J_T", p->beta_v / p->J_T},
        {"kappa_p / J_T", p->kappa_p / p->J_T},
        {"sqrt(kappa_i / J_T)", sqrt(p->kappa_i / p->J_T)}};
    for (size_t i = 0; i < sizeof rate / sizeof rate[0]; i++)
        if (!(rate[i].v <= 1e30))
            return ss_error_set(err, SS_EINVAL, "the rate %s = %g 1/s "
                                "exceeds 1e30 1/s: the closed form's "
                                "eigenvectors cannot be represented (k = %g, "
                                "J_T = %g, J_B = %g, beta_v = %g, kappa_p = "
                                "%g, kappa_i = %g)", rate[i].what, rate[i].v,
                                p->k, p->J_T, p->J_B, p->beta_v, p->kappa_p,
                                p->kappa_i);
    if (!(p->S_f > p->C_f))
        return ss_error_set(err, SS_EINVAL,
                            "static friction S_f = %g must exceed kinetic "
                            "friction C_f = %g",
                            p->S_f, p->C_f);
    return SS_OK;
}
