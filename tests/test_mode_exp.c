/* tests/test_mode_exp.c: the library's own elementary functions
 * (src/portable_math.c: the slip and stick phases' exponentials and
 * trigonometric functions, log): accurate against long
 * double, exact at the special values, and the same bits when the same
 * source is built for a CPU with AVX2 and FMA, the mechanism by which
 * glibc's libm and libmvec differ between hosts.  (That the default and
 * the libmvec paths agree: tests/test_eig.c, tests/test_stick.c.) */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <setjmp.h>
#include <cmocka.h>
#include "portable_math.h"
#include "support/rng.h"

/* The same source again, built for AVX2 and FMA with contraction asked
 * for (as -std=gnu11 or -ffp-contract=fast would): fma_expm1, fma_sincos.
 * Only the source's own pragma keeps its multiply-adds unfused. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define HAVE_FMA_BUILD 1
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#pragma GCC optimize("fp-contract=fast")
#define SS_PM_NAME(f) fma_##f
#include "../src/portable_math.c"
#undef SS_PM_NAME
#pragma GCC pop_options
#endif

/* long double's own error on this host: under valgrind, whose x87 runs in
 * double precision, the reference is only as good as a double (0.5 ulp
 * more at most, added to the bound) */
static double reference_ulp(void)
{
    volatile long double one = 1, e = LDBL_EPSILON;
    return one + e == one ? 0.5 : 0;
}

static double ulp_error(double v, long double ref)
{
    double r = (double)ref;
    if (r == 0)
        return v == 0 ? 0 : INFINITY;
    double u = nextafter(fabs(r), INFINITY) - fabs(r);
    return (double)(fabsl((long double)v - ref) / u);
}

/* Arguments: the slip phase's sig s (decay and growth, -40 to 709) and
 * |x| < 1 where nothing is reduced, tiny ones, and random ones. */
static void expm1_accuracy(void **state)
{
    (void)state;
    const double bound = 1.5 + reference_ulp(); /* (header: within 2) */
    unsigned long long rs = 26;
    double worst = 0, at = 0;
    for (int i = 0; i < 60000; i++) {
        double u = rng_uniform(&rs), x;
        switch (i % 4) {
        case 0: x = 2 * u - 1; break;
        case 1: x = -40 + 749 * u; break;
        case 2:
            x = (u < 0.5 ? -1 : 1) * rng_log_uniform(&rs, 1e-300, 1);
            break;
        default: x = 60 * u - 30; break;
        }
        double e = ulp_error(ss__pm_expm1(x), expm1l(x));
        if (e > worst) {
            worst = e;
            at = x;
        }
    }
    print_message("    expm1: worst %.3g ulp at %.17g (bound %.2g)\n", worst,
                  at, bound);
    assert_true(worst <= bound);
}

/* sin and cos from tiny arguments to the long phases (|x| to 1.6e6, where
 * the reduction is still exact), near multiples of pi/2 included. */
static void sincos_accuracy(void **state)
{
    (void)state;
    const double bound = 1 + reference_ulp(); /* (header: within 2) */
    unsigned long long rs = 27;
    double worst = 0, at = 0;
    for (int i = 0; i < 60000; i++) {
        double u = rng_uniform(&rs), x;
        switch (i % 4) {
        case 0: x = 8 * u - 4; break;
        case 1:
            x = (u < 0.5 ? -1 : 1) * rng_log_uniform(&rs, 1e-300, 1.6e6);
            break;
        case 2: x = 3.2e6 * u - 1.6e6; break;
        default: /* next to k pi/2 */
            x = floor(1e5 * u) * 1.5707963267948966 + (u - 0.5) * 1e-9;
            break;
        }
        double sn, cs;
        ss__pm_sincos(x, &sn, &cs);
        double es = ulp_error(sn, sinl(x)), ec = ulp_error(cs, cosl(x));
        if (fmax(es, ec) > worst) {
            worst = fmax(es, ec);
            at = x;
        }
    }
    print_message("    sin, cos: worst %.3g ulp at %.17g (bound %.2g)\n",
                  worst, at, bound);
    assert_true(worst <= bound);
}

/* The rest of the set (the stick phase's exp, cosh, sinh; the slip
 * bound's log), each against long double
 * within the bound its header states. */
static void others_accuracy(void **state)
{
    (void)state;
    const double ref = reference_ulp();
    unsigned long long rs = 30;
    double we = 0, wl = 0, wc = 0, wsh = 0;
    for (int i = 0; i < 40000; i++) {
        double u = rng_uniform(&rs);
        double x = i % 2 ? 1400 * u - 700 : 4 * u - 2;
        double y = i % 2 ? 100 * u - 50 : rng_log_uniform(&rs, 1e-300, 1e300);
        we = fmax(we, ulp_error(ss__pm_exp(x), expl(x)));
        wl = fmax(wl, ulp_error(ss__pm_log(y > 0 ? y : -y + 1e-300),
                                logl(y > 0 ? y : -y + 1e-300)));
        wc = fmax(wc, ulp_error(ss__pm_cosh(x), coshl(x)));
        wsh = fmax(wsh, ulp_error(ss__pm_sinh(x), sinhl(x)));
    }
    print_message("    worst: exp %.3g, log %.3g, cosh %.3g, sinh %.3g ulp\n",
                  we, wl, wc, wsh);
    assert_true(we <= 2 + ref);
    assert_true(wl <= 2 + ref);
    assert_true(wc <= 3 + ref);
    assert_true(wsh <= 3 + ref);
    assert_true(ss__pm_exp(-746) == 0 && ss__pm_exp(710) == INFINITY);
    assert_true(ss__pm_exp(-740) > 0 && ss__pm_exp(0) == 1);
    assert_true(ss__pm_log(1) == 0 && ss__pm_log(0) == -INFINITY);
    assert_true(isnan(ss__pm_log(-1)) && signbit(ss__pm_sinh(-0.0)));
}

static void special_values(void **state)
{
    (void)state;
    assert_true(isnan(ss__pm_expm1(NAN)));
    assert_true(ss__pm_expm1(INFINITY) == INFINITY);
    assert_true(ss__pm_expm1(710) == INFINITY);
    assert_true(ss__pm_expm1(-INFINITY) == -1);
    assert_true(ss__pm_expm1(-745) == -1);
    assert_true(ss__pm_expm1(0) == 0);
    assert_true(signbit(ss__pm_expm1(-0.0)));
    assert_true(ss__pm_expm1(1e-300) == 1e-300);
    assert_true(ss__pm_expm1(709.78) < INFINITY);
    double sn, cs;
    ss__pm_sincos(0, &sn, &cs);
    assert_true(sn == 0 && cs == 1 && !signbit(sn));
    ss__pm_sincos(-0.0, &sn, &cs);
    assert_true(sn == 0 && signbit(sn) && cs == 1);
    ss__pm_sincos(1e-200, &sn, &cs);
    assert_true(sn == 1e-200 && cs == 1);
    ss__pm_sincos(INFINITY, &sn, &cs);
    assert_true(isnan(sn) && isnan(cs));
    ss__pm_sincos(NAN, &sn, &cs);
    assert_true(isnan(sn) && isnan(cs));
    /* odd and even, bit for bit */
    unsigned long long rs = 28;
    for (int i = 0; i < 1000; i++) {
        double x = rng_log_uniform(&rs, 1e-10, 1e9), s1, c1, s2, c2;
        ss__pm_sincos(x, &s1, &c1);
        ss__pm_sincos(-x, &s2, &c2);
        assert_true(s1 == -s2 && c1 == c2);
        assert_true(fabs(s1) <= 1 && fabs(c1) <= 1);
    }
}

/* The same bits from the AVX2 and FMA build of the same source: the
 * pragma and -ffp-contract=off keep every multiply-add two roundings.
 * (Without them, that build differs in about 1% of these arguments.) */
static void same_bits_with_fma(void **state)
{
    (void)state;
#ifdef HAVE_FMA_BUILD
    __builtin_cpu_init();
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
        print_message("    no AVX2 and FMA on this CPU: skipped\n");
        skip();
    }
    unsigned long long rs = 29;
    long n = 0;
    for (int i = 0; i < 40000; i++) {
        double u = rng_uniform(&rs);
        double x = i % 2 ? 100 * u - 60 : (u - 0.5) * 1e5;
        double a = ss__pm_expm1(x), b = fma_expm1(x), s1, c1, s2, c2;
        ss__pm_sincos(x, &s1, &c1);
        fma_sincos(x, &s2, &c2);
        assert_memory_equal(&a, &b, sizeof a);
        assert_memory_equal(&s1, &s2, sizeof s1);
        assert_memory_equal(&c1, &c2, sizeof c1);
        double v[4] = {ss__pm_exp(x), ss__pm_log(fabs(x)), ss__pm_cosh(x),
                       ss__pm_sinh(x)};
        double w[4] = {fma_exp(x), fma_log(fabs(x)), fma_cosh(x),
                       fma_sinh(x)};
        assert_memory_equal(v, w, sizeof v);
        n += 7;
    }
    print_message("    %ld values, the same bits\n", n);
#else
    skip();
#endif
}

/* The two-lane functions (the slip's two modes at once): each lane the
 * bits of the scalar call, where both lanes share a range (the vector
 * path) and where they do not (lane by lane), for the AVX2 and FMA build
 * as well. */
static double lane_arg(unsigned long long *rs, int kind)
{
    double u = rng_uniform(rs), sg = rng_uniform(rs) < 0.5 ? -1 : 1;
    switch (kind) {
    case 0: return sg * rng_log_uniform(rs, 0x1p-54, 0.125); /* series */
    case 1: return sg * (0.125 + 0.875 * u);               /* table */
    case 2: return sg * rng_log_uniform(rs, 1e-300, 700);  /* any */
    default: return sg * rng_log_uniform(rs, 0x1p-27, 1e6); /* sincos */
    }
}

static void two_lanes_as_one(void **state)
{
    (void)state;
    unsigned long long rs = 30;
    long vec_e = 0, vec_s = 0, n = 0;
    for (int i = 0; i < 60000; i++) {
        int k0 = i % 4, k1 = (i / 4) % 4;
        double x[2] = {lane_arg(&rs, k0), lane_arg(&rs, k1)};
        double e[2], sn[2], cs[2];
        ss__pm_expm1_2(x, e);
        ss__pm_sincos_2(x, sn, cs);
        for (int j = 0; j < 2; j++) {
            double e1 = ss__pm_expm1(x[j]), s1, c1;
            ss__pm_sincos(x[j], &s1, &c1);
            assert_memory_equal(&e[j], &e1, sizeof e1);
            assert_memory_equal(&sn[j], &s1, sizeof s1);
            assert_memory_equal(&cs[j], &c1, sizeof c1);
#ifdef HAVE_FMA_BUILD
            double ef[2], sf[2], cf[2];
            fma_expm1_2(x, ef);
            fma_sincos_2(x, sf, cf);
            assert_memory_equal(&ef[j], &e1, sizeof e1);
            assert_memory_equal(&sf[j], &s1, sizeof s1);
            assert_memory_equal(&cf[j], &c1, sizeof c1);
#endif
            n += 3;
        }
        /* the ranges of the vector paths (portable_math.c) */
        double a0 = fabs(x[0]), a1 = fabs(x[1]);
        int r0 = a0 >= 0x1p-54 && a0 < 0.125 ? 1 : a0 >= 0.125 && a0 < 1 ? 2
                                                                       : 0;
        int r1 = a1 >= 0x1p-54 && a1 < 0.125 ? 1 : a1 >= 0.125 && a1 < 1 ? 2
                                                                       : 0;
        vec_e += r0 != 0 && r0 == r1;
        vec_s += a0 >= 0x1p-27 && a0 < 0x1p30 && a1 >= 0x1p-27 && a1 < 0x1p30;
    }
    print_message("    %ld values, the same bits; %ld expm1 and %ld sincos "
                  "pairs on the vector path\n", n, vec_e, vec_s);
    assert_true(vec_e > 5000 && vec_s > 20000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(expm1_accuracy),
        cmocka_unit_test(sincos_accuracy),
        cmocka_unit_test(others_accuracy),
        cmocka_unit_test(special_values),
        cmocka_unit_test(same_bits_with_fma),
        cmocka_unit_test(two_lanes_as_one),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
