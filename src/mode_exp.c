/* mode_exp.c: e^{lambda s} - 1 of the kept slip modes, eq. (18), and the
 * stick phase's cos and sin (omega_d s).
 *
 * Every slip evaluation (event function, state, the locator's steps) needs
 * e^{lambda_j s} for its one or two kept modes, and those exponentials are
 * its costliest step.  They are formed as
 *     e^{lambda s} - 1 = expm1(sig s) cos(2h) - 2 sin^2 h + i e^{sig s} sin(2h),
 * h = om s / 2, so that nothing cancels for small |lambda s| (huge W,
 * where z0 nearly cancels the particular solution; tests/test_stiff.c).
 *
 * The default path (SS_MODE_EXP_SCALAR) takes expm1, sin and cos from
 * portable_math.c, whose bits do not depend on the CPU: glibc's libm and
 * libmvec choose their code by the CPU at load time, and a map sharded
 * over hosts must merge into exactly the unsharded table (README).  Two
 * oscillating modes take both lanes of its two-lane functions at once,
 * whose lanes have the scalar calls' bits.
 *
 * Opt-in (make MODE_EXP=mvec, which defines SS_MODE_EXP_MVEC): glibc's
 * vector math library (libmvec, x86-64), the two modes' expm1 in one
 * call and sin on (h_0, h_1, h_0 + pi/2, h_1 + pi/2) in another, faster
 * but CPU-dependent in the last bits.  libmvec's functions are within
 * 4 ulp; the shift by pi/2 adds an absolute error of ulp(h), no more than
 * h itself carries.  The cosine only enters the imaginary part, times
 * sin h, so a real mode (om = 0, sin h = 0) stays exact.  The vector
 * paths stay compiled wherever libmvec exists, so that tests/test_eig.c
 * and tests/test_stick.c compare every path with the default whichever
 * the build chose (ss__mode_exp_fastest).
 */
#include <math.h>
#include "slip_phase.h"
#include "stick_phase.h"
#include "portable_math.h"

#if defined(__x86_64__) && defined(__GLIBC__) && defined(__GLIBC_PREREQ)
#if __GLIBC_PREREQ(2, 35) /* _ZGVbN2v_expm1 */
#define SS_HAVE_MVEC 1
#endif
#endif

#ifdef SS_HAVE_MVEC
#include <immintrin.h>

/* glibc's vector ABI names (libmvec): b = SSE2, d = AVX2. */
__m128d _ZGVbN2v_expm1(__m128d x);
__m128d _ZGVbN2v_sin(__m128d x);
__m128d _ZGVbN2v_cos(__m128d x);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_sin(__m256d x);

/* sin and cos of both lanes of h with one AVX2 call. */
__attribute__((target("avx2"))) static void sincos_avx2(__m128d h,
                                                        __m128d *sn,
                                                        __m128d *cs)
{
    const __m128d half_pi = _mm_set1_pd(1.5707963267948966);
    __m256d r = _ZGVdN4v_sin(_mm256_set_m128d(_mm_add_pd(h, half_pi), h));
    *sn = _mm256_castpd256_pd128(r);
    *cs = _mm256_extractf128_pd(r, 1);
}

static void mode_expm1_vec(const slip_basis *b, double s, double em1r[4],
                           double em1i[4], double ed[4])
{
    const __m128d one = _mm_set1_pd(1), S = _mm_set1_pd(s);
    __m128d sig = _mm_loadu_pd(b->sig), om = _mm_loadu_pd(b->om);
    if (b->nm == 1) { /* (the unused lane: a zero rate) */
        sig = _mm_set_pd(0, b->sig[0]);
        om = _mm_set_pd(0, b->om[0]);
    }
    __m128d e1 = _ZGVbN2v_expm1(_mm_mul_pd(sig, S));
    __m128d h = _mm_mul_pd(_mm_mul_pd(om, S), _mm_set1_pd(0.5)), sh, ch;
    if (b->vec == SS_MODE_EXP_AVX2)
        sincos_avx2(h, &sh, &ch);
    else {
        sh = _ZGVbN2v_sin(h);
        ch = _ZGVbN2v_cos(h);
    }
    __m128d e = _mm_add_pd(one, e1);
    __m128d cm1 = _mm_mul_pd(_mm_set1_pd(-2), _mm_mul_pd(sh, sh));
    double r[2], i[2], d[2];
    _mm_storeu_pd(d, e);
    _mm_storeu_pd(r, _mm_add_pd(_mm_mul_pd(e1, _mm_add_pd(one, cm1)), cm1));
    _mm_storeu_pd(i, _mm_mul_pd(e, _mm_mul_pd(_mm_set1_pd(2),
                                              _mm_mul_pd(sh, ch))));
    for (int j = 0; j < b->nm; j++) {
        em1r[j] = r[j];
        em1i[j] = b->om[j] == 0 ? 0 : i[j];
        ed[j] = d[j];
    }
}

/* sin and cos of x by libmvec's two-lane functions (lane 0). */
static void sincos_vec(double x, double *sn, double *cs)
{
    __m128d v = _mm_set1_pd(x);
    *sn = _mm_cvtsd_f64(_ZGVbN2v_sin(v));
    *cs = _mm_cvtsd_f64(_ZGVbN2v_cos(v));
}

/* sin x and cos x = sin(x + pi/2) from one AVX2 call, the shift without
 * its rounding: y = fl(x + P) with P = fl(pi/2), e = x + pi/2 - y exactly
 * up to pi/2's own tail (Knuth's two-sum and P_LO = pi/2 - P), so that
 * cos x = sin(y + e) = sin y + e cos y = sin y - e sin x to O(e^2); e is
 * at most half an ulp of y, so e^2 < 1e-24 even at x = 1e4.  Within
 * libmvec's error of sin, as the two calls of sincos_vec are, up to
 * x = 1e4 (tests/test_stick.c), where the shifted argument alone would be
 * off by ulp(x), 2e-12; one call instead of two. */
__attribute__((target("avx2"))) static void sincos_avx2_1(double x,
                                                          double *sn,
                                                          double *cs)
{
    const double P = 1.5707963267948966, P_LO = 6.123233995736766e-17;
    double y = x + P, bb = y - x;
    double e = ((x - (y - bb)) + (P - bb)) + P_LO;
    double r[4];
    _mm256_storeu_pd(r, _ZGVdN4v_sin(_mm256_set_pd(0, 0, y, x)));
    *sn = r[0];
    *cs = r[1] - e * r[0];
}
#endif

void ss__sincos(int vec, double x, double *sn, double *cs)
{
#ifdef SS_HAVE_MVEC
    if (vec == SS_MODE_EXP_AVX2) {
        sincos_avx2_1(x, sn, cs);
        return;
    }
    if (vec != SS_MODE_EXP_SCALAR) {
        sincos_vec(x, sn, cs);
        return;
    }
#endif
    (void)vec;
    ss__pm_sincos(x, sn, cs);
}

int ss__mode_exp_fastest(int nm)
{
#ifdef SS_HAVE_MVEC
    if (nm <= 2) {
        __builtin_cpu_init(); /* (idempotent; needed before main runs) */
        return __builtin_cpu_supports("avx2") ? SS_MODE_EXP_AVX2
                                              : SS_MODE_EXP_SSE2;
    }
#endif
    (void)nm;
    return SS_MODE_EXP_SCALAR;
}

int ss__mode_exp_kind(int nm)
{
#ifdef SS_MODE_EXP_MVEC
    return ss__mode_exp_fastest(nm);
#else
    (void)nm;
    return SS_MODE_EXP_SCALAR;
#endif
}

void ss__mode_expm1(const slip_basis *b, double s, double em1r[4],
                    double em1i[4], double ed[4])
{
    if (s == 0) { /* the phase start, where every search begins */
        for (int j = 0; j < b->nm; j++) {
            em1r[j] = em1i[j] = 0;
            ed[j] = 1;
        }
        return;
    }
#ifdef SS_HAVE_MVEC
    if (b->vec != SS_MODE_EXP_SCALAR) {
        mode_expm1_vec(b, s, em1r, em1i, ed);
        return;
    }
#endif
    /* e^{sig s} - 1 and sin, cos of h = om s / 2 for each mode; two
     * oscillating modes (the slip-stick case) in both lanes of the
     * portable functions at once, each lane the bits of its scalar call */
    double e1[4], sh[4], ch[4];
    if (b->nm == 2 && b->om[0] != 0 && b->om[1] != 0) {
        double x2[2] = {b->sig[0] * s, b->sig[1] * s};
        double h2[2] = {0.5 * b->om[0] * s, 0.5 * b->om[1] * s};
        ss__pm_expm1_2(x2, e1);
        ss__pm_sincos_2(h2, sh, ch);
    } else
        for (int j = 0; j < b->nm; j++) {
            e1[j] = ss__pm_expm1(b->sig[j] * s);
            if (b->om[j] != 0)
                ss__pm_sincos(0.5 * b->om[j] * s, &sh[j], &ch[j]);
        }
    for (int j = 0; j < b->nm; j++) {
        ed[j] = 1 + e1[j];
        if (b->om[j] == 0) {
            em1r[j] = e1[j];
            em1i[j] = 0;
            continue;
        }
        double cm1 = -2 * sh[j] * sh[j]; /* cos(2h) - 1 */
        em1r[j] = e1[j] * (1 + cm1) + cm1;
        em1i[j] = ed[j] * 2 * sh[j] * ch[j];
    }
}
