/* phase_quad.c: a phase's event function in quadruple precision (double-
 * double arithmetic, 106 bits), for the near-tangent crossings the double
 * closed form cannot place (issue 23.6).
 *
 * Near a tangency of depth D the crossing's slope is sqrt(2 |g''| D), and
 * the rounding tau of g in double (eps times the scale of its terms) moves
 * the root by tau / sqrt(2 |g''| D): 1e-12 of the time needs D far above
 * tau (tests/test_tangent.c measures 5e-10 at D = 1e-13 W S_f).  No solve
 * in double does better, since every value of g near the root carries
 * that rounding; the locator instead takes its last step on this
 * evaluation (event_locate.c, refine_root), whose rounding is about 2^-104
 * of the same scale, times the growth stated below.
 *
 * Both phases are affine in deviations (piecewise_impl.h): y' = A y + b,
 * A the slip matrix of eq. (18) (with its last row zero in stick, theta
 * frozen: eq. (15)), b = (0, 0, 0, -sigma W C_f / J_B) in slip and 0 in
 * stick.  So y(s) = y0 + dz(s), dz(s) = int_0^s e^{A r} dr f0 with f0 =
 * A y0 + b, the field at the start: Van Loan's block form, the top right
 * column of exp([[A, f0], [0, 0]] s), by scaling and squaring with the
 * Taylor series (no transcendental function: only +, *, / of double-double
 * numbers, from two_sum and fma's exact product).  From the same
 * parameters and the same double state as the closed form, independently
 * of its modal or 2x2 algebra.  The event function's first four
 * derivatives come from y^(n) = A^(n-1) y', so that the locator solves its
 * local cubic without a second evaluation.  The cost (some ten thousand
 * flops) is paid only at a near-tangent event.
 */
#include <math.h>
#include "piecewise_impl.h"

/* x = hi + lo, |lo| <= ulp(hi) / 2 */
typedef struct dd {
    double hi, lo;
} dd;
#define DD_EPS 0x1p-104 /* (a few units of 2^-106 per operation) */

/* Taylor terms after scaling |M s|_inf below 1/8: (1/8)^20 / 20! is
 * 2^-121, below the double-double rounding. */
#define TAYLOR_TERMS 19

static dd dd_from(double a) { return (dd){a, 0}; }

static dd quick_two_sum(double a, double b) /* |a| >= |b| */
{
    double s = a + b;
    return (dd){s, b - (s - a)};
}

static dd two_sum(double a, double b)
{
    double s = a + b, bb = s - a;
    return (dd){s, (a - (s - bb)) + (b - bb)};
}

static dd dd_add(dd x, dd y)
{
    dd s = two_sum(x.hi, y.hi), t = two_sum(x.lo, y.lo);
    s.lo += t.hi;
    s = quick_two_sum(s.hi, s.lo);
    s.lo += t.lo;
    return quick_two_sum(s.hi, s.lo);
}

static dd dd_neg(dd x) { return (dd){-x.hi, -x.lo}; }
static dd dd_sub(dd x, dd y) { return dd_add(x, dd_neg(y)); }

static dd dd_mul(dd x, dd y)
{
    double p = x.hi * y.hi, e = fma(x.hi, y.hi, -p);
    e += x.hi * y.lo + x.lo * y.hi;
    return quick_two_sum(p, e);
}

static dd dd_mul_d(dd x, double y)
{
    double p = x.hi * y, e = fma(x.hi, y, -p);
    e += x.lo * y;
    return quick_two_sum(p, e);
}

static dd dd_div(dd x, dd y)
{
    double q1 = x.hi / y.hi;
    dd r = dd_sub(x, dd_mul_d(y, q1));
    double q2 = r.hi / y.hi;
    r = dd_sub(r, dd_mul_d(y, q2));
    double q3 = r.hi / y.hi;
    dd q = quick_two_sum(q1, q2);
    return dd_add(q, dd_from(q3));
}

static double dd_abs(dd x) { return fabs(x.hi); }

/* dz = int_0^s e^{A r} dr f0 into dz; returns 2^k, the squarings' count. */
static double change_dd(const dd A[16], const dd f0[4], double s, dd dz[4])
{
    /* |[[A, f0], [0, 0]] s|_inf */
    double nm = 0;
    for (int i = 0; i < 4; i++) {
        double r = dd_abs(f0[i]);
        for (int j = 0; j < 4; j++)
            r += dd_abs(A[4 * i + j]);
        nm = r > nm ? r : nm;
    }
    double a = nm * s * 8, h = s, scale = 1;
    int k = 0;
    while (a > 1 && k < 1000) {
        a /= 2;
        h /= 2; /* (exact) */
        scale *= 2;
        k++;
    }
    /* F = e^{A h} = sum (A h)^j / j!, g = sum_{j >= 0} (A h)^j f0 h /
     * (j + 1)!: column by column, t <- A h t / (j + 1) */
    dd F[16], g[4], B[16], inv[TAYLOR_TERMS + 2];
    for (int i = 0; i < 16; i++)
        B[i] = dd_mul_d(A[i], h);
    for (int j = 1; j <= TAYLOR_TERMS + 1; j++)
        inv[j] = dd_div(dd_from(1), dd_from(j));
    for (int c = 0; c < 5; c++) {
        dd t[4], acc[4];
        for (int i = 0; i < 4; i++)
            t[i] = acc[i] = c < 4 ? dd_from(i == c) : dd_mul_d(f0[i], h);
        for (int j = 1; j <= TAYLOR_TERMS; j++) {
            dd u[4], f = inv[c < 4 ? j : j + 1];
            for (int i = 0; i < 4; i++) {
                dd v = {0, 0};
                for (int l = 0; l < 4; l++)
                    if (B[4 * i + l].hi != 0) /* (half of A is zeros) */
                        v = dd_add(v, dd_mul(B[4 * i + l], t[l]));
                u[i] = dd_mul(v, f);
            }
            for (int i = 0; i < 4; i++) {
                t[i] = u[i];
                acc[i] = dd_add(acc[i], u[i]);
            }
        }
        for (int i = 0; i < 4; i++) {
            if (c < 4)
                F[4 * i + c] = acc[i];
            else
                g[i] = acc[i];
        }
    }
    /* [[F, g], [0, 1]]^2 = [[F F, F g + g], [0, 1]] */
    for (int n = 0; n < k; n++) {
        dd F2[16], g2[4];
        for (int i = 0; i < 4; i++) {
            dd v = g[i];
            for (int l = 0; l < 4; l++)
                v = dd_add(v, dd_mul(F[4 * i + l], g[l]));
            g2[i] = v;
            for (int j = 0; j < 4; j++) {
                dd w = {0, 0};
                for (int l = 0; l < 4; l++)
                    w = dd_add(w, dd_mul(F[4 * i + l], F[4 * l + j]));
                F2[4 * i + j] = w;
            }
        }
        for (int i = 0; i < 16; i++)
            F[i] = F2[i];
        for (int i = 0; i < 4; i++)
            g[i] = g2[i];
    }
    for (int i = 0; i < 4; i++)
        dz[i] = g[i];
    return scale;
}

static dd ratio(dd a, double b) { return dd_div(a, dd_from(b)); }

double ss__phase_event_quad(const ss_params *p, int kind, int side,
                            const double y0[4], double s, double dg[4],
                            double *tau)
{
    const double JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    dd A[16];
    for (int i = 0; i < 16; i++)
        A[i] = dd_from(0);
    A[1] = A[11] = dd_from(1);
    A[4] = dd_neg(ratio(two_sum(p->kappa_i, k), JT));
    A[5] = dd_neg(ratio(two_sum(p->kappa_p, bv), JT));
    A[6] = ratio(dd_from(k), JT);
    A[7] = ratio(dd_from(bv), JT);
    dd b3 = dd_from(0);
    if (kind != SS_STICK) {
        A[12] = ratio(dd_from(k), JB);
        A[13] = ratio(dd_from(bv), JB);
        A[14] = dd_neg(A[12]);
        A[15] = dd_neg(A[13]);
        /* -sigma W C_f / J_B, the product exact */
        double w = p->W * p->C_f, we = fma(p->W, p->C_f, -w);
        b3 = ratio(quick_two_sum(-kind * w, -kind * we), JB);
    }
    dd f0[4], dz[4], ys[5][4];
    for (int i = 0; i < 4; i++) {
        dd v = i == 3 ? b3 : dd_from(0);
        for (int j = 0; j < 4; j++)
            if (A[4 * i + j].hi != 0)
                v = dd_add(v, dd_mul_d(A[4 * i + j], y0[j]));
        f0[i] = v;
    }
    double growth = change_dd(A, f0, s, dz);
    /* the terms the result sums, for its rounding bound: the state's, the
     * change's and the field's over the phase */
    double sc = 0;
    for (int i = 0; i < 4; i++)
        sc += fabs(y0[i]) + dd_abs(dz[i]) + dd_abs(f0[i]) * s;
    /* the state at s and its derivatives y^(n) = A^(n-1) y' (y' = A y +
     * b), n = 1..4, for the event function's Taylor coefficients there */
    for (int i = 0; i < 4; i++)
        ys[0][i] = dd_add(dd_from(y0[i]), dz[i]);
    for (int n = 1; n < 5; n++)
        for (int i = 0; i < 4; i++) {
            dd v = n == 1 && i == 3 ? b3 : dd_from(0);
            for (int j = 0; j < 4; j++)
                if (A[4 * i + j].hi != 0)
                    v = dd_add(v, dd_mul(A[4 * i + j], ys[n - 1][j]));
            ys[n][i] = v;
        }
    dd g, d[5];
    for (int n = 0; n < 5; n++)
        d[n] = kind == SS_STICK
                   ? dd_add(dd_mul_d(dd_sub(ys[n][0], ys[n][2]), k),
                            dd_mul_d(dd_sub(ys[n][1], ys[n][3]), bv))
                   : ys[n][3];
    if (kind == SS_STICK) {
        /* W S_f exact, as two doubles */
        double ws = p->W * p->S_f;
        dd WS = quick_two_sum(ws, fma(p->W, p->S_f, -ws));
        g = side > 0 ? dd_sub(WS, d[0]) : dd_add(WS, d[0]);
        for (int n = 1; n < 5; n++)
            d[n] = side > 0 ? dd_neg(d[n]) : d[n];
        sc = (k + bv) * sc + ws;
    } else {
        g = dd_add(dd_from(p->Omega_0), d[0]);
        sc += fabs(p->Omega_0);
    }
    for (int n = 0; n < 4; n++)
        dg[n] = d[n + 1].hi + d[n + 1].lo;
    /* Each of the k squarings and the series' terms adds a few units of
     * rounding, which the squarings double at most each: 64 (k + 24) 2^k
     * of 2^-104 of the terms, far below the double's 64 eps wherever 2^k
     * < 2^40 */
    *tau = sc * DD_EPS * 64 * (log2(growth) + 24) * growth;
    return g.hi + g.lo;
}
