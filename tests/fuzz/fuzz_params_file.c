/* fuzz_params_file.c: libFuzzer target for the parameter-file parser
 * (ss_params_read_file), fed through a real file: the library gains no
 * memory interface for the fuzzer's sake.
 *
 * The file is an unlinked temporary, reached by its /proc/self/fd name, so
 * a crash leaves nothing behind.  Properties, besides "no crash, no
 * undefined behaviour":
 *   - all or nothing: a refused file leaves the parameters untouched; the
 *     status is negative and the message, non-empty, names the file;
 *   - an accepted file gives values that each pass ss_params_set's checks;
 *   - `-s` and `--params` agree (README): for a text without NUL bytes and
 *     with short lines (<= 200 bytes), the file is accepted iff every
 *     non-blank line, '#' comment removed (and a UTF-8 byte-order mark at
 *     the head), is an assignment ss_params_assign accepts, and no name
 *     comes twice, with the same result; a refusal names the first bad
 *     line.
 * Build with -DFUZZ_STRICT to also require that a NUL byte (binary data) is
 * refused: ss_params_read_file means to, but reads lines with fgets and
 * strlen, which cannot see a NUL (see the report of the Hardening issue). */
#include <fcntl.h>
#include <unistd.h>
#include "fuzz_check.h"
#include "stickslip/stickslip.h"

static int fd = -1;
static char path[64];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    FILE *f = tmpfile(); /* already unlinked */
    CHECK(f != NULL);
    fd = dup(fileno(f));
    fclose(f);
    CHECK(fd >= 0);
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    return 0;
}

static double *field(ss_params *p, int i)
{
    double *f[SS_NPARAMS] = {&p->J_T, &p->J_B, &p->k, &p->W, &p->Omega_0,
                             &p->kappa_p, &p->kappa_i, &p->beta_v, &p->C_f,
                             &p->S_f, &p->beta, &p->A, &p->B};
    return f[i];
}

/* The oracle: apply the lines one by one with ss_params_assign.  Returns
 * 0 if all are accepted, else the number of the first refused line; -1 when
 * the text is outside the oracle's domain (NUL bytes, long lines). */
static int by_assignments(const uint8_t *data, size_t size, ss_params *q)
{
    if (memchr(data, '\0', size))
        return -1;
    size_t i = 0;
    int lineno = 0, seen[SS_NPARAMS] = {0};
    while (i < size) {
        const uint8_t *nl = memchr(data + i, '\n', size - i);
        size_t len = nl ? (size_t)(nl - (data + i)) : size - i;
        if (len > 200)
            return -1;
        char line[256];
        memcpy(line, data + i, len);
        line[len] = '\0';
        lineno++;
        i += len + (nl != NULL);
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        char *text = line;
        if (lineno == 1 && memcmp(text, "\xEF\xBB\xBF", 3) == 0)
            text += 3; /* a byte-order mark is allowed */
        int blank = 1;
        for (char *c = text; *c; c++)
            blank &= *c == ' ' || (*c >= '\t' && *c <= '\r');
        if (blank)
            continue;
        if (ss_params_assign(q, text, NULL) != SS_OK)
            return lineno;
        /* a name given twice is refused (the assignment parsed, so the
         * name before '=' is one of them, blanks around it) */
        char name[256];
        size_t k = strcspn(text, "=");
        memcpy(name, text, k);
        name[k] = '\0';
        char *a = name + strspn(name, " \t\n\v\f\r"), *b = a + strlen(a);
        while (b > a && (b[-1] == ' ' || (b[-1] >= '\t' && b[-1] <= '\r')))
            *--b = '\0';
        int idx = ss_param_index(a);
        if (idx >= 0 && seen[idx])
            return lineno;
        if (idx >= 0)
            seen[idx] = 1;
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 16)
        return 0;
    CHECK(ftruncate(fd, 0) == 0);
    CHECK(pwrite(fd, data, size, 0) == (ssize_t)size);

    ss_params p, before;
    ss_params_default(&p);
    before = p;
    ss_error err;
    memset(&err, 'x', sizeof err);
    int st = ss_params_read_file(&p, path, &err);

    if (st == SS_OK) {
        for (int i = 0; i < SS_NPARAMS; i++) {
            ss_params t;
            ss_params_default(&t);
            CHECK(ss_params_set(&t, ss_param_name(i), *field(&p, i), NULL)
                  == SS_OK);
        }
    } else {
        CHECK(st < 0);
        CHECK(err.status == st);
        CHECK_MESSAGE(err);
        CHECK(strstr(err.message, path) != NULL);
        CHECK(memcmp(&p, &before, sizeof p) == 0);
    }

    ss_params q;
    ss_params_default(&q);
    int bad = by_assignments(data, size, &q);
    if (bad == 0) {
        CHECK(st == SS_OK);
        CHECK(memcmp(&p, &q, sizeof p) == 0);
    } else if (bad > 0) {
        char where[32];
        snprintf(where, sizeof where, ":%d:", bad);
        CHECK(st != SS_OK);
        CHECK(strstr(err.message, where) != NULL);
    }
#ifdef FUZZ_STRICT
    if (memchr(data, '\0', size))
        CHECK(st != SS_OK);
#endif
    return 0;
}
