/* portable_math.h: e^x - 1, e^x, cosh, sinh, sin and cos of the same bits
 * on every x86-64 host, for the slip and stick phases' default path (mode_exp.c;
 * why and how: portable_math.c). */
#ifndef SS_PORTABLE_MATH_H
#define SS_PORTABLE_MATH_H

/* e^x - 1, within 2 ulp (inf beyond 709.78, -1 below -40, NaN kept). */
double ss__pm_expm1(double x);
/* e^x, within 2 ulp (0 below -745.2); cosh x and sinh x from expm1,
 * within 3 ulp. */
double ss__pm_exp(double x);
double ss__pm_cosh(double x);
double ss__pm_sinh(double x);
/* log x, within 2 ulp. */
double ss__pm_log(double x);
/* sin x and cos x, within 2 ulp for |x| < 1.6e6 (NaN for inf, NaN). */
void ss__pm_sincos(double x, double *sn, double *cs);
/* Two arguments at once (the slip's two modes), each lane the same bits
 * as the scalar call's. */
void ss__pm_expm1_2(const double x[2], double out[2]);
void ss__pm_sincos_2(const double x[2], double sn[2], double cs[2]);

#endif
