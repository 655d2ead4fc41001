/* slip_scan.c: a root-free scan of a slip phase from its start, without
 * transcendental calls.
 *
 * The locator (event_locate.c) proves a slip free of its event one safe
 * step at a time, and every step costs an evaluation of eq. (18): the
 * exponentials of the modes, then a square root and a division before the
 * next one.  Across a slip-stick slip that is three to four evaluations
 * before the end is bracketed.  Yet the slip's event function is a fixed
 * combination of the same exponentials in every slip,
 *     G(s) = sigma (c + sum_j Re(v_j E_j(s))),  E_j(s) = e^{lambda_j s},
 * and on the grid s_i = i h the exponentials obey E_j(s_{i+1}) = E_j(s_i)
 * x_j, x_j = e^{lambda_j h}, once per parameter set (ss__slip_scan_init).
 * A point of the grid costs a complex product per mode and two modal sums,
 * no transcendental call.
 *
 * At each point the concave Taylor bound
 *     G(s_i + x) >= A + B x - m2 x^2 / 2,  0 <= x <= h,
 * with A, B lower bounds of G(s_i), G'(s_i) (the computed values less the
 * rounding of the sums and the recurrence's error) and m2 >= sup |G''|
 * from the phase start on, proves G > 0 on [s_i, s_i + h] when it is
 * positive at both ends: A >= 0 and A + B h - m2 h^2 / 2 > tau.  The scan
 * stops at the first point where that fails (near the slip's end, or a
 * dip) and hands the locator a start proven root-free before it, with the
 * event function's value there from the same sums; the locator brackets
 * and polishes from there as before.
 *
 * The recurrence's error: x_j carries that of ss__mode_expm1 (libmvec,
 * within 4 ulp on components of modulus <= 2; 16 eps each is generous),
 * and each complex product adds at most 3 eps |E||x| (two products and a
 * sum per component).  With |E|, |x| <= 1 (Re lambda <= 0, required), a
 * step adds at most SS_SCAN_STEP_ERR = 32 eps to |E_j(s_i) - computed| on
 * top of what it propagates (times |x_j| <= 1): after i steps, i 32 eps.
 * G's error is then at most i 32 eps sum_j |v_j|, G''s i 32 eps sum_j
 * |v_j lambda_j|.  tests/test_slip_scan.c checks that no scan passes a
 * root located in long double, on dips, tangencies and crossings placed
 * against the grid, and that the value handed on is below G and G' in
 * long double after 256 steps of undamped modes, which fails without the
 * budget.
 */
#include <float.h>
#include <math.h>
#include "slip_phase.h"

/* The grid step, in units of 1 / max |lambda_j|: long enough that a
 * slip-stick slip takes a dozen points or so, short enough that the bound
 * A + B h - m2 h^2 / 2 stays positive until the end is near, where the
 * locator's first step then brackets it; longer steps cost the locator
 * evaluations after the scan. */
#define SCAN_H 0.7
/* Points at most: beyond them the locator's safe steps go on. */
#define SCAN_MAX 256
/* A scan pays off only where the locator's steps would be short against
 * the grid: none when the first safe step is longer than this many grid
 * steps (a fast mode of little weight, which makes h small). */
#define SCAN_WORTH 32.0

void ss__slip_scan_init(slip_basis *b)
{
    b->scan_h = 0;
    if (!b->modal || b->nm > 2)
        return;
    double lmax = b->lam_max, em1r[4], em1i[4], ed[4];
    for (int j = 0; j < b->nm; j++)
        if (!(b->sig[j] <= 0))
            return; /* |E| would grow: no bound on the recurrence */
    if (!(lmax > 0) || !isfinite(lmax))
        return;
    double h = SCAN_H / lmax;
    ss__mode_expm1(b, h, em1r, em1i, ed);
    for (int j = 0; j < 2; j++) {
        b->scan_xr[j] = j < b->nm ? 1 + em1r[j] : 1;
        b->scan_xi[j] = j < b->nm ? em1i[j] : 0;
    }
    b->scan_h = h;
}

/* GCC's and clang's vector types: SSE2 on x86-64, NEON on arm64. */
typedef double v2d __attribute__((vector_size(16)));

/* Re(v E) of one mode. */
static inline double re_mul(double complex v, double er, double ei)
{
    return creal(v) * er - cimag(v) * ei;
}

double ss__slip_scan(const slip_basis *b, const slip_scan_in *in,
                     double s_cap, unsigned long *points, event_value *at)
{
    double h = b->scan_h;
    *points = 0;
    at->g = NAN;
    if (!(h > 0))
        return 0;
    /* two modes, the second of weight zero where there is one */
    double vr[2] = {0, 0}, vi[2] = {0, 0}, wr[2] = {0, 0}, wi[2] = {0, 0};
    double sa = in->va, sl = in->vla, c = in->g0, mb = 0;
    for (int j = 0; j < b->nm; j++) {
        vr[j] = creal(in->v[j]);
        vi[j] = cimag(in->v[j]);
        wr[j] = creal(in->vl[0][j]);
        wi[j] = cimag(in->vl[0][j]);
        c -= vr[j]; /* g = g0 + sum Re(v (E - 1)) */
        mb += in->bn[0][j];
    }
    double sg = in->sigma, m2 = ss__fmin(mb, in->m2e);
    double G = sg * in->g0, G1 = sg * in->dg0;
    /* rounding of the sums: their terms are at most |c| + sum |v| */
    double sc = fabs(in->g0) + 3 * sa;
    double tg = SS_ROUNDING * DBL_EPSILON * sc;
    double tg1 = SS_ROUNDING * DBL_EPSILON * (fabs(in->dg0) + 3 * sl);
    if (!(G >= -tg) || !(m2 >= 0) || !isfinite(m2 + sa + sl))
        return 0; /* past the event at once: the locator says so */
    if (G < 0)
        G = 0; /* rounding at the phase start, as the locator takes it */
    double q = h * (0.5 * m2 * h) + tg; /* what the bound must exceed */
    /* at s = 0, E = 1 exactly: G(x) >= G + G1 x - m2 x^2 / 2 */
    if (!(G + h * G1 > q) || (m2 > 0 && 2 * G1 / m2 > SCAN_WORTH * h))
        return 0;
    double cg = SS_SCAN_STEP_ERR * sa, cg1 = SS_SCAN_STEP_ERR * sl;
    /* Both modes at once (lanes j = 0, 1) and both tests at once (lane 0:
     * A = sigma g - err; lane 1: A + h B - q = sigma (g + h g') - err' - q,
     * one sum with u = v + h vl), one grid point a step: E_{i+1} = E_i x.
     * The test at s_i proves [s_i, s_i + h]; the last point, s_n, is
     * proven by the test before it and not tested itself. */
    v2d XR = {b->scan_xr[0], b->scan_xr[1]};
    v2d XI = {b->scan_xi[0], b->scan_xi[1]};
    v2d VR = {sg * vr[0], sg * vr[1]}, VI = {sg * vi[0], sg * vi[1]};
    v2d UR = VR + h * (v2d){sg * wr[0], sg * wr[1]};
    v2d UI = VI + h * (v2d){sg * wi[0], sg * wi[1]};
    v2d ER = {1, 1}, EI = {0, 0};
    v2d C = {sg * c - tg, sg * c - tg - h * tg1 - q};
    v2d DE = {cg, cg + h * cg1}, ERR = {0, 0};
    double n = ss__fmin(SCAN_MAX, s_cap / h - 1);
    int i = 0;
    while (i + 1 <= n) {
        v2d AR = ER * XR - EI * XI, AI = ER * XI + EI * XR;
        ER = AR;
        EI = AI;
        ERR += DE;
        i += 1;
        if (!(i + 1 <= n))
            break;
        v2d GV = VR * ER - VI * EI, PV = UR * ER - UI * EI;
        v2d W = (v2d){GV[0], PV[0]} + (v2d){GV[1], PV[1]} + C - ERR;
        if (!(W[0] > 0 && W[1] > 0))
            break; /* [0, s_i] is proven; [s_i, s_i + h] is not */
    }
    double e0r = ER[0], e0i = EI[0], e1r = ER[1], e1i = EI[1];
    double g = c + (vr[0] * e0r - vi[0] * e0i) + (vr[1] * e1r - vi[1] * e1i);
    double d = (wr[0] * e0r - wi[0] * e0i) + (wr[1] * e1r - wi[1] * e1i);
    double A = sg * g - (tg + i * cg), B = sg * d - (tg1 + i * cg1);
    *points = (unsigned long)i;
    double s = i * h;
    /* The locator takes a root within its rounding (64 eps of the scale)
     * at its first point: a start that close to zero is left to its own
     * evaluation. */
    if (i == 0 || !(A > tg))
        return s;
    /* The event function at s_i, which the locator would otherwise
     * evaluate: G and G' as their lower bounds A and B (a safe step from
     * them is safe), g'' and g''' for its model step (any step is safe
     * there: the polish charges its residual), and the modal bounds from
     * s_i on, with e^{sig s_i} = |E| (plus the recurrence's error). */
    double ed0 = sqrt(e0r * e0r + e0i * e0i) + i * SS_SCAN_STEP_ERR;
    double ed1 = sqrt(e1r * e1r + e1i * e1i) + i * SS_SCAN_STEP_ERR;
    double m[3];
    for (int k = 0; k < 3; k++)
        m[k] = in->bn[k][0] * ed0 + (b->nm > 1 ? in->bn[k][1] * ed1 : 0);
    at->g = sg * A;
    at->dg = sg * B;
    at->d2g = re_mul(in->vl[1][0], e0r, e0i)
              + (b->nm > 1 ? re_mul(in->vl[1][1], e1r, e1i) : 0);
    at->d3g = re_mul(in->vl[2][0], e0r, e0i)
              + (b->nm > 1 ? re_mul(in->vl[2][1], e1r, e1i) : 0);
    at->m2 = ss__fmin(m[0], in->m2e);
    at->m3 = m[1];
    at->m4 = m[2];
    at->scale = sc;
    return s;
}
