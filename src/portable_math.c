/* portable_math.c: e^x - 1, e^x, cosh, sinh, log, sin and cos that give
 * the same bits on every x86-64 host (portable_math.h).
 *
 * Why not libm: glibc picks exp, log, pow, sin and cos at load time by
 * the CPU (sysdeps/x86_64/fpu/multiarch: e_exp.c, e_log.c, s_sin.c
 * choose -fma, -fma4, -avx or -sse2 builds of one source, whose contracted
 * multiply-adds round differently), and libmvec's _ZGVbN2v_* likewise
 * (sse4 or sse2).  A map sharded over hosts of different CPUs would then
 * not merge into exactly the unsharded table.  Here every operation is an
 * IEEE-754 double add, subtract or multiply in round-to-nearest (SSE2,
 * the x86-64 ABI's double arithmetic), with contraction into fused
 * multiply-adds switched off for this file (the pragma below: GCC's holds
 * against -ffp-contract=fast and -march=haswell, clang's STDC pragma
 * against its default but not against an explicit -ffp-contract=fast;
 * and -ffp-contract=off in the Makefile), and no call to any library but
 * the exact fmod: the result is a function of the argument's bits alone.
 * tests/test_mode_exp.c builds this file a second time with AVX2 and FMA
 * enabled and checks the bits agree.
 *
 * Method.  exp: x = (64 k + j) ln2/64 + r, |r| <= ln2/128 (Cody and
 * Waite: ln2/64 as a 36-bit head, exact times |64 k + j| < 2^17, and a
 * tail), 2^(j/64) from a table of heads and tails, e^r - 1 by its Taylor
 * series to r^6.  expm1: for |x| < 1/8 its Taylor series to x^11
 * (truncation below 2^-62 relative); for 1/8 <= |x| < 1 the table's
 * 2^(j/64) 2^k less 1 (exact but below 1/2) plus the rest; beyond, e^x - 1,
 * where nothing cancels.  The polynomials are evaluated in Estrin's
 * scheme, whose independent pairs overlap in the pipeline.  sin, cos:
 * x = k pi/2 + y, |y| <= pi/4, pi/2 as three 33-bit heads and a tail, so
 * that k P1, k P2, k P3 are exact for k < 2^20 (|x| < 1.6e6), and y is
 * kept as a double-double (yh, yl) through the cancellation near a
 * multiple of pi/2; sin y and cos y by their Taylor series to y^17 and
 * y^16.  Beyond |x| = 2^20 pi/2 the product k P1 rounds: the reduced
 * argument's error grows as ulp(x), the rounding x itself carries; from
 * 2^30 on, x is first reduced by fmod (exact, so host-independent) modulo
 * the double nearest 2 pi, a phase no better than x's own.  Measured
 * against long double (tests/test_mode_exp.c): exp 0.51 ulp, expm1 1.0,
 * sin and cos 0.75 (|x| < 1.6e6), log 1.41, cosh 1.45, sinh 1.66.
 */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "portable_math.h"

#ifndef SS_PM_NAME
#define SS_PM_NAME(f) ss__pm_##f
#endif

/* 2^k for -1022 <= k <= 1023, from its bits (no libm's ldexp). */
static double pow2i(int k)
{
    uint64_t u = (uint64_t)(k + 1023) << 52;
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

/* the nearest integer to q, 0 <= q < 2^52 (ties to even) */
static double round_nonneg(double q)
{
    const double two52 = 0x1p52;
    return q < two52 ? (q + two52) - two52 : q;
}

double SS_PM_NAME(exp)(double x);
static double exp_table(double x, double *head, double *tail);

/* The polynomials and reductions below are written once for a double and
 * for both lanes of a vector of two (GCC's and clang's vector types: SSE2
 * on x86-64): the same IEEE operations lane by lane in the same order, so
 * that a lane of ss__pm_expm1_2 or ss__pm_sincos_2 has the bits of the
 * scalar call, which tests/test_mode_exp.c checks. */
typedef double v2d __attribute__((vector_size(16)));

/* e^x - 1 for |x| < 1/8: x + x^2 (1/2! + x/3! + ... + x^9/11!), its
 * Taylor series (truncation below 2^-62 relative), the inner polynomial
 * in Estrin's scheme: its pairs are independent, so that they overlap in
 * the pipeline instead of waiting on each other as Horner's steps do;
 * every term after the first is below x/16, so that the order of the
 * sums moves the result by less than a tenth of an ulp. */
#define SS_PM_EXPM1_SMALL(T, r, out)                                         \
    do {                                                                     \
        T r2 = (r) * (r), r4 = r2 * r2, r8 = r4 * r4;                        \
        T a0 = 0.5 + (r) * (1.0 / 6), a1 = 1.0 / 24 + (r) * (1.0 / 120);      \
        T a2 = 1.0 / 720 + (r) * (1.0 / 5040);                                \
        T a3 = 1.0 / 40320 + (r) * (1.0 / 362880);                            \
        T a4 = 1.0 / 3628800 + (r) * (1.0 / 39916800);                        \
        T t = (a0 + r2 * a1) + r4 * (a2 + r2 * a3) + r8 * a4;                \
        out = (r) + r2 * t;                                                  \
    } while (0)

static double expm1_small(double r)
{
    double e;
    SS_PM_EXPM1_SMALL(double, r, e);
    return e;
}

/* e^x - 1: for |x| < 1/8 the series above; for 1/8 <= |x| < 1, from
 * the table as in exp, e^x = (T + T_lo) (1 + p) with T and T_lo the
 * table's head and tail times 2^k, so e^x - 1 = (T - 1) + (T_lo + T p).
 * T - 1 is exact where 1/2 <= T <= 2 (Sterbenz) and where T > 2 (a
 * multiple of 2^-51 less 1, below 2); below 1/2 (x < -0.69) it rounds
 * once, by at most half an ulp of the result.  T p is below a tenth of the
 * result (|p| < ln2/128, |e^x - 1| > 0.117), so its rounding adds at most
 * a tenth of an ulp.  Beyond |x| = 1, e^x - 1, where nothing cancels. */
double SS_PM_NAME(expm1)(double x)
{
    if (x != x)
        return x + x;
    if (x > 709.782712893384)   /* e^x beyond DBL_MAX */
        return (double)__builtin_inf();
    if (x < -40)                /* e^x < 2^-57: -1 after rounding */
        return -1.0;
    if (x > -0x1p-54 && x < 0x1p-54) /* x + x^2/2 rounds to x; keeps -0 */
        return x;
    if (x <= -1 || x >= 1)      /* e^x - 1 by e^x: nothing cancels */
        return SS_PM_NAME(exp)(x) - 1;
    if (x > -0.125 && x < 0.125)
        return expm1_small(x);
    double th, tl, p = exp_table(x, &th, &tl);
    return (th - 1) + (tl + th * p);
}

/* 2^(j/64), j = 0..63, as head and tail (the tail below the head's
 * rounding), from a 200-bit evaluation. */
static const double EXP2_64[64][2] = {
    {0x1.0000000000000p+0, 0x0.0p+0},
    {0x1.02c9a3e778061p+0, -0x1.19083535b085dp-56},
    {0x1.059b0d3158574p+0, 0x1.d73e2a475b465p-55},
    {0x1.0874518759bc8p+0, 0x1.186be4bb284ffp-57},
    {0x1.0b5586cf9890fp+0, 0x1.8a62e4adc610bp-54},
    {0x1.0e3ec32d3d1a2p+0, 0x1.03a1727c57b53p-59},
    {0x1.11301d0125b51p+0, -0x1.6c51039449b3ap-54},
    {0x1.1429aaea92de0p+0, -0x1.32fbf9af1369ep-54},
    {0x1.172b83c7d517bp+0, -0x1.19041b9d78a76p-55},
    {0x1.1a35beb6fcb75p+0, 0x1.e5b4c7b4968e4p-55},
    {0x1.1d4873168b9aap+0, 0x1.e016e00a2643cp-54},
    {0x1.2063b88628cd6p+0, 0x1.dc775814a8495p-55},
    {0x1.2387a6e756238p+0, 0x1.9b07eb6c70573p-54},
    {0x1.26b4565e27cddp+0, 0x1.2bd339940e9d9p-55},
    {0x1.29e9df51fdee1p+0, 0x1.612e8afad1255p-55},
    {0x1.2d285a6e4030bp+0, 0x1.0024754db41d5p-54},
    {0x1.306fe0a31b715p+0, 0x1.6f46ad23182e4p-55},
    {0x1.33c08b26416ffp+0, 0x1.32721843659a6p-54},
    {0x1.371a7373aa9cbp+0, -0x1.63aeabf42eae2p-54},
    {0x1.3a7db34e59ff7p+0, -0x1.5e436d661f5e3p-56},
    {0x1.3dea64c123422p+0, 0x1.ada0911f09ebcp-55},
    {0x1.4160a21f72e2ap+0, -0x1.ef3691c309278p-58},
    {0x1.44e086061892dp+0, 0x1.89b7a04ef80d0p-59},
    {0x1.486a2b5c13cd0p+0, 0x1.3c1a3b69062f0p-56},
    {0x1.4bfdad5362a27p+0, 0x1.d4397afec42e2p-56},
    {0x1.4f9b2769d2ca7p+0, -0x1.4b309d25957e3p-54},
    {0x1.5342b569d4f82p+0, -0x1.07abe1db13cadp-55},
    {0x1.56f4736b527dap+0, 0x1.9bb2c011d93adp-54},
    {0x1.5ab07dd485429p+0, 0x1.6324c054647adp-54},
    {0x1.5e76f15ad2148p+0, 0x1.ba6f93080e65ep-54},
    {0x1.6247eb03a5585p+0, -0x1.383c17e40b497p-54},
    {0x1.6623882552225p+0, -0x1.bb60987591c34p-54},
    {0x1.6a09e667f3bcdp+0, -0x1.bdd3413b26456p-54},
    {0x1.6dfb23c651a2fp+0, -0x1.bbe3a683c88abp-57},
    {0x1.71f75e8ec5f74p+0, -0x1.16e4786887a99p-55},
    {0x1.75feb564267c9p+0, -0x1.0245957316dd3p-54},
    {0x1.7a11473eb0187p+0, -0x1.41577ee04992fp-55},
    {0x1.7e2f336cf4e62p+0, 0x1.05d02ba15797ep-56},
    {0x1.82589994cce13p+0, -0x1.d4c1dd41532d8p-54},
    {0x1.868d99b4492edp+0, -0x1.fc6f89bd4f6bap-54},
    {0x1.8ace5422aa0dbp+0, 0x1.6e9f156864b27p-54},
    {0x1.8f1ae99157736p+0, 0x1.5cc13a2e3976cp-55},
    {0x1.93737b0cdc5e5p+0, -0x1.75fc781b57ebcp-57},
    {0x1.97d829fde4e50p+0, -0x1.d185b7c1b85d1p-54},
    {0x1.9c49182a3f090p+0, 0x1.c7c46b071f2bep-56},
    {0x1.a0c667b5de565p+0, -0x1.359495d1cd533p-54},
    {0x1.a5503b23e255dp+0, -0x1.d2f6edb8d41e1p-54},
    {0x1.a9e6b5579fdbfp+0, 0x1.0fac90ef7fd31p-54},
    {0x1.ae89f995ad3adp+0, 0x1.7a1cd345dcc81p-54},
    {0x1.b33a2b84f15fbp+0, -0x1.2805e3084d708p-57},
    {0x1.b7f76f2fb5e47p+0, -0x1.5584f7e54ac3bp-56},
    {0x1.bcc1e904bc1d2p+0, 0x1.23dd07a2d9e84p-55},
    {0x1.c199bdd85529cp+0, 0x1.11065895048ddp-55},
    {0x1.c67f12e57d14bp+0, 0x1.2884dff483cadp-54},
    {0x1.cb720dcef9069p+0, 0x1.503cbd1e949dbp-56},
    {0x1.d072d4a07897cp+0, -0x1.cbc3743797a9cp-54},
    {0x1.d5818dcfba487p+0, 0x1.2ed02d75b3707p-55},
    {0x1.da9e603db3285p+0, 0x1.c2300696db532p-54},
    {0x1.dfc97337b9b5fp+0, -0x1.1a5cd4f184b5cp-54},
    {0x1.e502ee78b3ff6p+0, 0x1.39e8980a9cc8fp-55},
    {0x1.ea4afa2a490dap+0, -0x1.e9c23179c2893p-54},
    {0x1.efa1bee615a27p+0, 0x1.dc7f486a4b6b0p-54},
    {0x1.f50765b6e4540p+0, 0x1.9d3e12dd8a18bp-54},
    {0x1.fa7c1819e90d8p+0, 0x1.74853f3a5931ep-55},
};

/* x = (64 k + j) ln2/64 + r, |r| <= ln2/128 (ln2/64 as a 36-bit head,
 * exact times |64 k + j| < 2^17, and a tail); returns e^r - 1 by its
 * Taylor series to r^6 (truncation below 2^-64), its inner polynomial in
 * Estrin's scheme as in expm1_small. */
#define SS_PM_EXP_POLY(T, x, nd, p)                                          \
    do {                                                                     \
        const T L_HI = (T){0} + 0x1.62e42fefa0000p-7;                         \
        const T L_LO = (T){0} + 0x1.cf79abc9e3b3ap-46;                        \
        T r = ((x) - (nd) * L_HI) - (nd) * L_LO, r2 = r * r;                 \
        T t = (0.5 + r * (1.0 / 6)) + r2 * ((1.0 / 24 + r * (1.0 / 120))      \
                                           + r2 * (1.0 / 720));               \
        p = r + r2 * t;                                                      \
    } while (0)

/* n = 64 k + j, the integer nearest x 64 / ln2, as a double */
static double exp_n(double x, int *j, int *k)
{
    double q = x * 0x1.71547652b82fep+6;
    double nd = q >= 0 ? round_nonneg(q) : -round_nonneg(-q);
    int n = (int)nd;
    *j = n & 63;
    *k = (n - *j) / 64;
    return nd;
}

static double exp_reduce(double x, int *j, int *k)
{
    double nd = exp_n(x, j, k), p;
    SS_PM_EXP_POLY(double, x, nd, p);
    return p;
}

/* e^x = 2^k 2^(j/64) e^r, the table's head and tail times 1 + p. */
double SS_PM_NAME(exp)(double x)
{
    if (x != x)
        return x + x;
    if (x > 709.782712893384)
        return (double)__builtin_inf();
    if (x < -745.2)             /* below half the least subnormal */
        return 0;
    int j, k;
    double p = exp_reduce(x, &j, &k);
    double e = EXP2_64[j][0] + (EXP2_64[j][1] + EXP2_64[j][0] * p);
    if (k > 1023)
        return e * pow2i(1023) * 2.0;
    if (k < -1021)              /* subnormal: two steps, each exact or one
                                   rounding */
        return e * pow2i(k + 1000) * pow2i(-1000);
    return e * pow2i(k);
}

/* For |x| < 1: e^x = (head + tail) (1 + p), head and tail the table's
 * 2^(j/64) times 2^k (exact: -2 <= k <= 1); returns p. */
static double exp_table(double x, double *head, double *tail)
{
    int j, k;
    double p = exp_reduce(x, &j, &k), s = pow2i(k);
    *head = EXP2_64[j][0] * s;
    *tail = EXP2_64[j][1] * s;
    return p;
}

/* expm1's ranges: 1 for 2^-54 <= |x| < 1/8 (the series), 2 for
 * 1/8 <= |x| < 1 (the table), 0 otherwise. */
static int expm1_range(double x)
{
    double a = x < 0 ? -x : x;
    return a >= 0x1p-54 && a < 0.125 ? 1 : a >= 0.125 && a < 1 ? 2 : 0;
}

/* Both lanes at once where both lie in one of expm1's ranges 1 and 2;
 * otherwise lane by lane. */
void SS_PM_NAME(expm1_2)(const double x[2], double out[2])
{
    int c = expm1_range(x[0]);
    if (c == 0 || c != expm1_range(x[1])) {
        out[0] = SS_PM_NAME(expm1)(x[0]);
        out[1] = SS_PM_NAME(expm1)(x[1]);
        return;
    }
    v2d X = {x[0], x[1]}, E;
    if (c == 1)
        SS_PM_EXPM1_SMALL(v2d, X, E);
    else {
        int j0, k0, j1, k1;
        double nd0 = exp_n(x[0], &j0, &k0), nd1 = exp_n(x[1], &j1, &k1);
        double s0 = pow2i(k0), s1 = pow2i(k1);
        v2d ND = {nd0, nd1}, P;
        SS_PM_EXP_POLY(v2d, X, ND, P);
        v2d TH = {EXP2_64[j0][0] * s0, EXP2_64[j1][0] * s1};
        v2d TL = {EXP2_64[j0][1] * s0, EXP2_64[j1][1] * s1};
        E = (TH - 1) + (TL + TH * P);
    }
    out[0] = E[0];
    out[1] = E[1];
}

/* log x: x = 2^k m, m in [sqrt(1/2), sqrt(2)), log m = 2 atanh f,
 * f = (m - 1) / (m + 1), |f| < 0.172, by its series to f^23 (truncation
 * below 2^-60); k ln2 as head and tail. */
double SS_PM_NAME(log)(double x)
{
    if (x != x || x < 0)
        return (x - x) / (x - x);       /* NaN */
    if (x == 0)
        return -(double)__builtin_inf();
    if (x > 0x1.fffffffffffffp+1023)
        return x;
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    int k = 0;
    if (u < ((uint64_t)1 << 52)) {      /* subnormal: scale by 2^54 */
        x *= 0x1p54;
        memcpy(&u, &x, sizeof u);
        k = -54;
    }
    k += (int)(u >> 52) - 1023;
    u = (u & (((uint64_t)1 << 52) - 1)) | ((uint64_t)1023 << 52);
    double m;
    memcpy(&m, &u, sizeof m);           /* m in [1, 2) */
    if (m > 1.4142135623730951) {
        m *= 0.5;
        k++;
    }
    double fn = m - 1, f = fn / (m + 1), z = f * f;
    double t = 1.0 / 23;
    t = 1.0 / 21 + z * t;
    t = 1.0 / 19 + z * t;
    t = 1.0 / 17 + z * t;
    t = 1.0 / 15 + z * t;
    t = 1.0 / 13 + z * t;
    t = 1.0 / 11 + z * t;
    t = 1.0 / 9 + z * t;
    t = 1.0 / 7 + z * t;
    t = 1.0 / 5 + z * t;
    t = 1.0 / 3 + z * t;
    /* log m = 2 f + 2 f^3 t(z); 2 f = fn - f fn, the larger part exact */
    double hf = f * fn, lm = (fn - hf) + 2 * f * z * t;
    const double LN2_HI = 0x1.62e42fee00000p-1, LN2_LO = 0x1.a39ef35793c76p-33;
    double kd = k;
    return kd * LN2_HI + (lm + kd * LN2_LO);
}

/* cosh and sinh from e^|x| - 1, so that nothing cancels near 0: cosh =
 * 1 + E^2 / (2 (1 + E)), sinh = (E + E / (1 + E)) / 2; beyond |x| = 22,
 * e^-|x| is below the rounding of e^|x| / 2. */
double SS_PM_NAME(cosh)(double x)
{
    double a = x < 0 ? -x : x;
    if (a != a)
        return a;
    if (a < 22) {
        double E = SS_PM_NAME(expm1)(a);
        return 1 + E * E / (2 * (1 + E));
    }
    /* (e^(a - 1) e / 2: a - 1 is exact, e^a would overflow from 709.78) */
    return a < 709 ? 0.5 * SS_PM_NAME(exp)(a)
                   : SS_PM_NAME(exp)(a - 1) * 1.3591409142295225;
}

double SS_PM_NAME(sinh)(double x)
{
    double a = x < 0 ? -x : x, v;
    if (a != a)
        return x + x;
    if (a < 0x1p-27)            /* x + x^3/6 rounds to x; keeps -0 */
        return x;
    if (a < 22) {
        double E = SS_PM_NAME(expm1)(a);
        v = 0.5 * (E + E / (1 + E));
    } else {
        v = a < 709 ? 0.5 * SS_PM_NAME(exp)(a)
                    : SS_PM_NAME(exp)(a - 1) * 1.3591409142295225;
    }
    return x < 0 ? -v : v;
}


/* y = a - k pi/2 as yh + yl, |y| <= pi/4, and k, for 0 <= a < 2^30
 * (the same for k = 0: every product by k is then 0).  pi/2 as three
 * 33-bit heads and a tail: k P1 is exact for k < 2^20. */
#define SS_PM_REDUCE_PI2(T, a, kd, yh, yl)                                   \
    do {                                                                     \
        const T P1 = (T){0} + 0x1.921fb54400000p+0;                           \
        const T P2 = (T){0} + 0x1.0b4611a600000p-34;                          \
        const T P3 = (T){0} + 0x1.3198a2e000000p-69;                          \
        const T P3T = (T){0} + 0x1.b839a252049c1p-104;                        \
        const T TWO52 = (T){0} + 0x1p52;                                      \
        kd = ((a) * 0x1.45f306dc9c883p-1 + TWO52) - TWO52;                    \
        T r1 = (a) - kd * P1, b = kd * P2, s = r1 - b, bb = s - r1;          \
        T e = (r1 - (s - bb)) - (b + bb); /* two-sum: r1 - b = s + e */      \
        T tl = (e - kd * P3) - kd * P3T;                                     \
        yh = s + tl;                                                         \
        yl = tl - (yh - s);                                                  \
    } while (0)

/* sin y = y + y z ps(z), cos y = 1 - z/2 + z^2 pc(z), z = y^2, the
 * Taylor series to y^17 and y^16, ps and pc in Estrin's scheme (see
 * expm1_small; their terms after the first are below z/12); y = yh + yl:
 * sin(yh + yl) = sin yh + yl cos yh, cos yh = 1 - z/2 to O(z^2). */
#define SS_PM_SINCOS_KERNEL(T, yh, yl, sy, cy)                               \
    do {                                                                     \
        T z = yh * yh, z2 = z * z, z4 = z2 * z2;                             \
        T ps = ((-1.0 / 6 + z * (1.0 / 120))                                  \
                + z2 * (-1.0 / 5040 + z * (1.0 / 362880)))                    \
             + z4 * ((-1.0 / 39916800 + z * (1.0 / 6227020800.0))             \
                     + z2 * (-1.0 / 1307674368000.0                           \
                             + z * (1.0 / 355687428096000.0)));               \
        T pc = ((1.0 / 24 + z * (-1.0 / 720))                                 \
                + z2 * (1.0 / 40320 + z * (-1.0 / 3628800)))                  \
             + z4 * ((1.0 / 479001600 + z * (-1.0 / 87178291200.0))           \
                     + z2 * (1.0 / 20922789888000.0));                        \
        sy = yh + ((yh * z) * ps + yl * (1 - 0.5 * z));                      \
        T hz = 0.5 * z;                                                      \
        cy = (1 - hz) + (((1 - (1 - hz)) - hz) + ((z * z) * pc - yh * yl));  \
    } while (0)

/* sin and cos of x from those of y = |x| - k pi/2 (k mod 4). */
static void quadrant(double x, double kd, double sy, double cy, double *sn,
                     double *cs)
{
    int n = (int)((long long)kd & 3); /* (kd an integer below 2^31) */
    double sv, cv;
    switch (n) {
    case 0: sv = sy; cv = cy; break;
    case 1: sv = cy; cv = -sy; break;
    case 2: sv = -sy; cv = -cy; break;
    default: sv = -cy; cv = sy; break;
    }
    *sn = x < 0 ? -sv : sv;
    *cs = cv;
}

void SS_PM_NAME(sincos)(double x, double *sn, double *cs)
{
    double a = x < 0 ? -x : x;
    if (!(a <= 0x1.fffffffffffffp+1023)) { /* inf, NaN */
        *sn = *cs = x - x;
        return;
    }
    if (a < 0x1p-27) { /* x - x^3/6 rounds to x, 1 - x^2/2 to 1; keeps -0 */
        *sn = x;
        *cs = 1;
        return;
    }
    if (a >= 0x1p30) /* (fmod is exact, so the same bits everywhere) */
        a = fmod(a, 0x1.921fb54442d18p+2);
    double kd, yh, yl, sy, cy;
    SS_PM_REDUCE_PI2(double, a, kd, yh, yl);
    SS_PM_SINCOS_KERNEL(double, yh, yl, sy, cy);
    quadrant(x, kd, sy, cy, sn, cs);
}

/* Both lanes at once where both lie in 2^-27 <= |x| < 2^30, the scalar
 * path's main range; otherwise lane by lane. */
void SS_PM_NAME(sincos_2)(const double x[2], double sn[2], double cs[2])
{
    double a0 = x[0] < 0 ? -x[0] : x[0], a1 = x[1] < 0 ? -x[1] : x[1];
    if (!(a0 >= 0x1p-27 && a0 < 0x1p30 && a1 >= 0x1p-27 && a1 < 0x1p30)) {
        SS_PM_NAME(sincos)(x[0], &sn[0], &cs[0]);
        SS_PM_NAME(sincos)(x[1], &sn[1], &cs[1]);
        return;
    }
    v2d a = {a0, a1}, kd, yh, yl, sy, cy;
    SS_PM_REDUCE_PI2(v2d, a, kd, yh, yl);
    SS_PM_SINCOS_KERNEL(v2d, yh, yl, sy, cy);
    quadrant(x[0], kd[0], sy[0], cy[0], &sn[0], &cs[0]);
    quadrant(x[1], kd[1], sy[1], cy[1], &sn[1], &cs[1]);
}
