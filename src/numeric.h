/* numeric.h: small numerical helpers shared by the piecewise engine's
 * files: C11's CMPLX where the compiler lacks it, inline fmax/fmin, and
 * the terms of a short exponential series. */
#ifndef SS_NUMERIC_H
#define SS_NUMERIC_H

#include <complex.h>

/* C11's CMPLX, which glibc defines for GCC only; elsewhere (clang) through
 * the layout C11 gives a complex, two doubles real first (6.2.5), so that
 * neither multiplies by I. */
#ifndef CMPLX
static inline double complex ss__cmplx(double re, double im)
{
    union {
        double complex z;
        double p[2];
    } u = {.p = {re, im}};
    return u.z;
}
#define CMPLX(re, im) ss__cmplx((re), (im))
#endif

/* fmax and fmin as C defines them (a NaN argument yields the other one),
 * inline: the engine's one idiom for a larger or smaller of two doubles.
 * GCC compiles libm's as calls, and a call clobbers every xmm register,
 * so the hot paths (a slip's start, the set-up's loops) spilled around
 * them.  Only the sign of an equal zero may differ from libm's, which no
 * caller reads. */
static inline double ss__fmax(double a, double b)
{
    return a > b || b != b ? a : b;
}
static inline double ss__fmin(double a, double b)
{
    return a < b || b != b ? a : b;
}

/* Terms of the exponential series of an argument of norm a <= 2^-6 that
 * leave its truncation, the next term's bound a^(K+1)/(K+1)!, below 1e-17
 * (eps / 20) of the unit the series adds to, and the reciprocals 1/k the
 * series takes. */
static inline int ss__series_terms(double a)
{
    return a < 1e-4 ? 3 : a < 1e-3 ? 4 : a < 1e-2 ? 6 : 8;
}
static const double ss__series_inv[9] = {0,       1,       1.0 / 2,
                                         1.0 / 3, 1.0 / 4, 1.0 / 5,
                                         1.0 / 6, 1.0 / 7, 1.0 / 8};

#endif
