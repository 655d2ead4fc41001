/* fuzz_ic_list.c: libFuzzer target for the CLI's list and number parsing
 * (cli_parse_list, cli_parse_double in src/cli/common.c: --ic, --guess,
 * --from, ...) and the shared options that take text (cli_common_option:
 * --ic, --rule, --model, -s).
 *
 * The first byte chooses the list length n (1 to 4, bits 0-1) and the
 * option exercised through cli_common_option (bits 2-3); the rest, cut at a
 * NUL, is the argument.  Properties, besides "no crash, no undefined
 * behaviour":
 *   - cli_parse_list accepts exactly what an independent reading of its
 *     contract accepts (shorter than 512 bytes; n comma-separated fields,
 *     each wholly a finite decimal number (no 0x), not an overflow; strtod's leading blanks
 *     allowed, trailing ones not) and gives the same values bit for bit;
 *   - an accepted list, written back with %.17g, reads back to the same
 *     bits (what the CLI writes, it reads);
 *   - cli_common_option returns 0 or EXIT_USAGE, and on EXIT_USAGE leaves
 *     the options as they were.  (Its messages on stderr go to /dev/null
 *     for the call: fd 2 is libFuzzer's.) */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <unistd.h>
#include "fuzz_check.h"
#include "cli.h"

static int expected(const char *s, double *v, int n)
{
    if (strlen(s) >= 512)
        return -1;
    int fields = 1;
    for (const char *c = s; *c; c++)
        fields += *c == ',';
    if (fields != n)
        return -1;
    const char *f = s;
    for (int i = 0; i < n; i++) {
        const char *comma = strchr(f, ',');
        size_t len = comma ? (size_t)(comma - f) : strlen(f);
        char buf[512];
        memcpy(buf, f, len);
        buf[len] = '\0';
        if (len == 0)
            return -1;
        const char *d = buf + strspn(buf, " \t\n\v\f\r");
        d += *d == '+' || *d == '-';
        if (d[0] == '0' && (d[1] == 'x' || d[1] == 'X'))
            return -1; /* decimal only: hexadecimal is refused */
        char *end;
        errno = 0;
        v[i] = strtod(buf, &end);
        if (end == buf || *end || !isfinite(v[i])
            || (errno == ERANGE && fabs(v[i]) > 1))
            return -1;
        f = comma ? comma + 1 : f + len;
    }
    return 0;
}

static int devnull = -1, fd2 = -1;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    devnull = open("/dev/null", O_WRONLY);
    fd2 = dup(2);
    CHECK(devnull >= 0 && fd2 >= 0);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 || size > 4096)
        return 0;
    int n = data[0] % 4 + 1, which = data[0] / 4 % 4;
    char *s = malloc(size);
    if (!s)
        return 0;
    memcpy(s, data + 1, size - 1);
    s[size - 1] = '\0';

    double v[4], w[4];
    memset(v, 0, sizeof v);
    int r = cli_parse_list(s, v, n), e = expected(s, w, n);
    CHECK((r == 0) == (e == 0));
    if (r == 0) {
        char back[4 * 32];
        size_t m = 0;
        for (int i = 0; i < n; i++) {
            CHECK(same_bits(v[i], w[i]));
            m += (size_t)snprintf(back + m, sizeof back - m, "%s%.17g",
                                  i ? "," : "", v[i]);
        }
        double u[4];
        CHECK(cli_parse_list(back, u, n) == 0);
        for (int i = 0; i < n; i++)
            CHECK(same_bits(u[i], v[i]));
    }
    double x;
    if (cli_parse_double(s, &x) == 0)
        CHECK(isfinite(x));

    static const int opts[4] = {OPT_IC, OPT_RULE, OPT_MODEL, 's'};
    cli_common c, before;
    cli_common_init(&c, "fuzz");
    before = c;
    fflush(stderr);
    dup2(devnull, 2);
    int rc = cli_common_option(&c, opts[which], s);
    fflush(stderr);
    dup2(fd2, 2);
    CHECK(rc == 0 || rc == EXIT_USAGE);
    if (rc == EXIT_USAGE) {
        CHECK(memcmp(&c.p, &before.p, sizeof c.p) == 0);
        CHECK(memcmp(c.ic, before.ic, sizeof c.ic) == 0);
        CHECK(c.rule == before.rule && c.model == before.model);
    }
    if (rc == 0 && opts[which] == OPT_IC) {
        CHECK(expected(s, w, 4) == 0);
        for (int i = 0; i < 4; i++)
            CHECK(same_bits(c.ic[i], w[i]));
    }
    free(s);
    return 0;
}
