/* fuzz_json.c: libFuzzer target for the CLI's JSON writers (cli_json_num,
 * cli_json_str, cli_json_key over yajl_gen), read back by yajl's parser.
 *
 * The input is a little program: each byte chooses what comes next in a
 * document (a raw 8-byte double, one of the awkward doubles below, a string
 * of arbitrary bytes, a boolean, an integer, null, an array, an object),
 * whose top level is an object, as every CLI document is.  The document is
 * written with the CLI's writers into memory, parsed by yajl_tree_parse,
 * and the same program is run again against the tree:
 *   - the document parses (always: JSON has no NaN or infinity, and
 *     strings must be valid UTF-8);
 *   - a finite double comes back bit for bit (from the number's text; and
 *     yajl's own value whenever yajl marks it valid, which it must for
 *     every normal number and zero); NaN and +-inf come back as null;
 *   - a string of valid UTF-8 comes back byte for byte; any other comes
 *     back as the same text with each stray byte replaced by U+FFFD;
 *   - keys, order, nesting, booleans, integers and nulls come back. */
#include <float.h>
#include <math.h>
#include <yajl/yajl_tree.h>
#include "fuzz_check.h"
#include "cli.h"

typedef struct prog {
    const uint8_t *d;
    size_t n, i;
} prog;

static unsigned byte(prog *p) { return p->i < p->n ? p->d[p->i++] : 0; }
static int more(const prog *p) { return p->i < p->n; }

static void take(prog *p, void *out, size_t len)
{
    unsigned char *o = out;
    for (size_t k = 0; k < len; k++)
        o[k] = (unsigned char)byte(p);
}

static const double awkward[] = {
    0.0, -0.0, 1.0, -1.0, 0.1, 1.0 / 3, DBL_MAX, -DBL_MAX, DBL_MIN,
    DBL_EPSILON, 4.9406564584124654e-324, 2.2250738585072009e-308,
    1e308, 1e-308, 1e22, 1e23, 9007199254740993.0, 123456789012345680.0,
    HUGE_VAL, -HUGE_VAL, NAN, -NAN, 13.09, 1.0 / 27.0,
};
#define NAWKWARD (sizeof awkward / sizeof awkward[0])

/* A string of up to 63 bytes (a NUL ends it: the writers take C strings). */
static void text(prog *p, char s[64])
{
    size_t len = byte(p) % 64;
    take(p, s, len);
    s[len] = '\0';
}

/* The harness's own statement of well-formed UTF-8, by decoding (the
 * writer's is by byte ranges): the code point is checked against the
 * shortest form, the surrogates and U+10FFFF. */
static size_t decode(const unsigned char *s, size_t n)
{
    if (s[0] < 0x80)
        return 1;
    size_t len;
    unsigned long cp, min;
    if ((s[0] & 0xE0) == 0xC0)
        len = 2, cp = s[0] & 0x1F, min = 0x80;
    else if ((s[0] & 0xF0) == 0xE0)
        len = 3, cp = s[0] & 0x0F, min = 0x800;
    else if ((s[0] & 0xF8) == 0xF0)
        len = 4, cp = s[0] & 0x07, min = 0x10000;
    else
        return 0;
    if (len > n)
        return 0;
    for (size_t k = 1; k < len; k++) {
        if ((s[k] & 0xC0) != 0x80)
            return 0;
        cp = cp << 6 | (s[k] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
        return 0;
    return len;
}

/* What the string must come back as. */
static void expected_text(const char *s, char *out)
{
    const unsigned char *u = (const unsigned char *)s;
    size_t n = strlen(s), m = 0, k;
    for (size_t i = 0; i < n; i += k ? k : 1) {
        if ((k = decode(u + i, n - i)) != 0) {
            memcpy(out + m, u + i, k);
            m += k;
        } else {
            memcpy(out + m, "\xEF\xBF\xBD", 3);
            m += 3;
        }
    }
    out[m] = '\0';
}

static void check_string(yajl_val v, const char *s)
{
    char want[3 * 64 + 1];
    expected_text(s, want);
    CHECK(YAJL_IS_STRING(v));
    CHECK(strcmp(YAJL_GET_STRING(v), want) == 0);
}

static long subnormals; /* numbers yajl does not mark valid (reported) */

static void check_double(yajl_val v, double x)
{
    if (!isfinite(x)) {
        CHECK(YAJL_IS_NULL(v));
        return;
    }
    CHECK(YAJL_IS_NUMBER(v));
    char *end;
    double back = strtod(YAJL_GET_NUMBER(v), &end);
    CHECK(*end == '\0');
    CHECK(same_bits(back, x));
    if (YAJL_IS_DOUBLE(v))
        CHECK(same_bits(YAJL_GET_DOUBLE(v), x));
    else {
        CHECK(fpclassify(x) == FP_SUBNORMAL);
        subnormals++;
    }
}

/* One value: written (g != NULL) or checked against v. */
static void value(prog *p, yajl_gen g, yajl_val v, int depth)
{
    unsigned op = byte(p) % 8;
    if (depth >= 16 && (op == 6 || op == 7))
        op = 5;
    switch (op) {
    case 0:
    case 1: {
        double x;
        if (op == 0)
            take(p, &x, sizeof x);
        else
            x = awkward[byte(p) % NAWKWARD];
        if (g)
            cli_json_num(g, x);
        else
            check_double(v, x);
        break;
    }
    case 2: {
        char s[64];
        text(p, s);
        if (g)
            cli_json_str(g, s);
        else
            check_string(v, s);
        break;
    }
    case 3: {
        int b = byte(p) & 1;
        if (g)
            yajl_gen_bool(g, b);
        else
            CHECK(b ? YAJL_IS_TRUE(v) : YAJL_IS_FALSE(v));
        break;
    }
    case 4: {
        long long k;
        take(p, &k, sizeof k);
        if (g)
            yajl_gen_integer(g, k);
        else {
            char want[32];
            snprintf(want, sizeof want, "%lld", k);
            CHECK(YAJL_IS_NUMBER(v));
            CHECK(strcmp(YAJL_GET_NUMBER(v), want) == 0);
            if (YAJL_IS_INTEGER(v))
                CHECK(YAJL_GET_INTEGER(v) == k);
        }
        break;
    }
    case 5:
        if (g)
            yajl_gen_null(g);
        else
            CHECK(YAJL_IS_NULL(v));
        break;
    case 6: {
        size_t len = byte(p) % 8;
        if (g)
            yajl_gen_array_open(g);
        else
            CHECK(YAJL_IS_ARRAY(v) && YAJL_GET_ARRAY(v)->len == len);
        for (size_t k = 0; k < len; k++)
            value(p, g, g ? NULL : YAJL_GET_ARRAY(v)->values[k], depth + 1);
        if (g)
            yajl_gen_array_close(g);
        break;
    }
    default: {
        size_t len = byte(p) % 8;
        if (g)
            yajl_gen_map_open(g);
        else
            CHECK(YAJL_IS_OBJECT(v) && YAJL_GET_OBJECT(v)->len == len);
        for (size_t k = 0; k < len; k++) {
            char key[64];
            text(p, key);
            if (g)
                cli_json_key(g, key);
            else {
                char want[3 * 64 + 1];
                expected_text(key, want);
                CHECK(strcmp(YAJL_GET_OBJECT(v)->keys[k], want) == 0);
            }
            value(p, g, g ? NULL : YAJL_GET_OBJECT(v)->values[k], depth + 1);
        }
        if (g)
            yajl_gen_map_close(g);
        break;
    }
    }
}

/* The top-level object: key/value pairs while the program lasts. */
static size_t document(prog *p, yajl_gen g, yajl_val root)
{
    size_t k = 0;
    if (g)
        yajl_gen_map_open(g);
    else
        CHECK(YAJL_IS_OBJECT(root));
    while (more(p)) {
        char key[64];
        text(p, key);
        if (g)
            cli_json_key(g, key);
        else {
            char want[3 * 64 + 1];
            expected_text(key, want);
            CHECK(k < YAJL_GET_OBJECT(root)->len);
            CHECK(strcmp(YAJL_GET_OBJECT(root)->keys[k], want) == 0);
        }
        value(p, g, g ? NULL : YAJL_GET_OBJECT(root)->values[k], 1);
        k++;
    }
    if (g)
        yajl_gen_map_close(g);
    else
        CHECK(YAJL_GET_OBJECT(root)->len == k);
    return k;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 8192)
        return 0;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return 0;
    yajl_gen g = cli_json_open(f);
    CHECK(g != NULL);
    prog p = {data, size, 0};
    document(&p, g, NULL);
    cli_json_close(g);
    fputc('\n', f); /* as the commands do */
    CHECK(fclose(f) == 0);

    char err[256];
    yajl_val root = yajl_tree_parse(buf, err, sizeof err);
    if (!root)
        fprintf(stderr, "yajl: %s\ndocument: %s\n", err, buf);
    CHECK(root != NULL);
    prog q = {data, size, 0};
    document(&q, NULL, root);
    yajl_tree_free(root);
    free(buf);
    return 0;
}
