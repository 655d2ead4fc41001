/* phase_quad.c: a phase's event function in quadruple precision, for the
 * near-tangent crossings the double closed form cannot place (issue 23.6).
 *
 * Near a tangency of depth D the crossing's slope is sqrt(2 |g''| D), and
 * the rounding tau of g in double (eps times the scale of its terms) moves
 * the root by tau / sqrt(2 |g''| D): 1e-12 of the time needs D far above
 * tau (tests/test_tangent.c measures 5e-10 at D = 1e-13 W S_f).  No solve
 * in double does better, since every value of g near the root carries
 * that rounding; the locator instead takes its last steps on this
 * evaluation (event_locate.c, refine_root), whose rounding is 2^-113 of
 * the same scale, times the growth stated below.
 *
 * Both phases are affine in deviations (piecewise_impl.h): y' = A y + b,
 * A the slip matrix of eq. (18) (with its last row zero in stick, theta
 * frozen: eq. (15)), b = (0, 0, 0, -sigma W C_f / J_B) in slip and 0 in
 * stick.  So y(s) = y0 + dz(s), dz(s) = int_0^s e^{A r} dr f0 with f0 =
 * A y0 + b, the field at the start: Van Loan's block form, the top right
 * column of exp([[A, f0], [0, 0]] s), by scaling and squaring with the
 * Taylor series (no transcendental function: only quad +, *, / of libgcc).
 * From the same parameters and the same double state as the closed form,
 * independently of its modal or 2x2 algebra.  The event function's first
 * four derivatives come from y^(n) = A^(n-1) y', so that the locator
 * solves its local quartic without a second evaluation.  The cost (a few
 * thousand quad operations, some 50 us) is paid only at a near-tangent
 * event.
 */
#include <math.h>
#include "piecewise_impl.h"

#if defined(__SIZEOF_FLOAT128__)
__extension__ typedef __float128 quad;
#define QUAD_EPS 0x1p-112 /* (of __float128: 113 bits) */
#else
typedef long double quad; /* (quadruple on the 64-bit ARM, IBM, RISC-V) */
#define QUAD_EPS LDBL_EPSILON
#endif

/* Taylor terms after scaling |M s|_inf below 1/8: (1/8)^21 / 21! is
 * 2^-128, below quad's rounding. */
#define TAYLOR_TERMS 20

static quad qabs(quad x) { return x < 0 ? -x : x; }

/* dz = int_0^s e^{A r} dr f0 into dz, and 2^k, the squarings' count. */
static double change_quad(const quad A[16], const quad f0[4], double s,
                          quad dz[4])
{
    /* |[[A, f0], [0, 0]] s|_inf */
    quad nm = 0;
    for (int i = 0; i < 4; i++) {
        quad r = qabs(f0[i]);
        for (int j = 0; j < 4; j++)
            r += qabs(A[4 * i + j]);
        if (r > nm)
            nm = r;
    }
    double a = (double)(nm * s) * 8, h = s, scale = 1;
    int k = 0;
    while (a > 1 && k < 1000) {
        a /= 2;
        h /= 2;
        scale *= 2;
        k++;
    }
    /* F = e^{A h} = sum (A h)^j / j!, g = sum_{j >= 0} (A h)^j f0 h /
     * (j + 1)!: column by column, t <- A h t / (j + 1) */
    quad F[16], g[4], B[16], hq = h;
    for (int i = 0; i < 16; i++)
        B[i] = A[i] * hq;
    for (int c = 0; c < 5; c++) {
        quad t[4], acc[4];
        for (int i = 0; i < 4; i++)
            t[i] = acc[i] = c < 4 ? (quad)(i == c) : f0[i] * hq;
        for (int j = 1; j <= TAYLOR_TERMS; j++) {
            quad u[4], den = c < 4 ? j : j + 1;
            for (int i = 0; i < 4; i++) {
                quad v = 0;
                for (int l = 0; l < 4; l++)
                    if (B[4 * i + l] != 0) /* (half of A is zeros) */
                        v += B[4 * i + l] * t[l];
                u[i] = v / den;
            }
            for (int i = 0; i < 4; i++) {
                t[i] = u[i];
                acc[i] += u[i];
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
        quad F2[16], g2[4];
        for (int i = 0; i < 4; i++) {
            quad v = g[i];
            for (int l = 0; l < 4; l++)
                v += F[4 * i + l] * g[l];
            g2[i] = v;
            for (int j = 0; j < 4; j++) {
                quad w = 0;
                for (int l = 0; l < 4; l++)
                    w += F[4 * i + l] * F[4 * l + j];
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

double ss__phase_event_quad(const ss_params *p, int kind, int side,
                            const double y0[4], double s, double dg[4],
                            double *tau)
{
    const quad JT = p->J_T, JB = p->J_B, k = p->k, bv = p->beta_v;
    quad A[16] = {0};
    A[1] = 1;
    A[4] = -((quad)p->kappa_i + k) / JT;
    A[5] = -((quad)p->kappa_p + bv) / JT;
    A[6] = k / JT;
    A[7] = bv / JT;
    A[11] = 1;
    if (kind != SS_STICK) {
        A[12] = k / JB;
        A[13] = bv / JB;
        A[14] = -k / JB;
        A[15] = -bv / JB;
    }
    quad f0[4], y[4], dz[4];
    for (int i = 0; i < 4; i++)
        y[i] = y0[i];
    for (int i = 0; i < 4; i++) {
        quad v = 0;
        for (int j = 0; j < 4; j++)
            v += A[4 * i + j] * y[j];
        f0[i] = v;
    }
    if (kind != SS_STICK)
        f0[3] -= (quad)kind * p->W * (quad)p->C_f / JB;
    double growth = change_quad(A, f0, s, dz);
    /* the terms the result sums, for its rounding bound: the state's, the
     * change's and the field's over the phase */
    quad sc = 0;
    for (int i = 0; i < 4; i++)
        sc += qabs(y[i]) + qabs(dz[i]) + qabs(f0[i]) * s;
    /* the state at s and its derivatives y^(n) = A^(n-1) y' (y' = A y +
     * b), n = 1..4, for the event function's Taylor coefficients there */
    quad ys[5][4];
    for (int i = 0; i < 4; i++)
        ys[0][i] = y[i] + dz[i];
    for (int n = 1; n < 5; n++)
        for (int i = 0; i < 4; i++) {
            quad v = n == 1 && i == 3 && kind != SS_STICK
                         ? -(quad)kind * p->W * (quad)p->C_f / JB
                         : 0;
            for (int j = 0; j < 4; j++)
                if (A[4 * i + j] != 0)
                    v += A[4 * i + j] * ys[n - 1][j];
            ys[n][i] = v;
        }
    quad g, d[5];
    for (int n = 0; n < 5; n++)
        d[n] = kind == SS_STICK ? k * (ys[n][0] - ys[n][2])
                                      + bv * (ys[n][1] - ys[n][3])
                                : ys[n][3];
    if (kind == SS_STICK) {
        quad ws = (quad)p->W * p->S_f; /* (exact: 106 bits) */
        g = side > 0 ? ws - d[0] : ws + d[0];
        for (int n = 1; n < 5; n++)
            d[n] = side > 0 ? -d[n] : d[n];
        sc = (k + bv) * sc + ws;
    } else {
        g = (quad)p->Omega_0 + d[0];
        sc += qabs((quad)p->Omega_0);
    }
    for (int n = 0; n < 4; n++)
        dg[n] = (double)d[n + 1];
    /* Each of the k squarings and the series' terms adds a few units of
     * rounding, which the squarings double at most each (|e^{A r}| <= 1
     * in the energy norm, eqs. (18), (23)): 64 (k + 24) 2^k eps of the
     * terms, far below the double's 64 eps wherever 2^k < 2^40 */
    *tau = (double)(sc * QUAD_EPS) * 64 * (log2(growth) + 24) * growth;
    return (double)g;
}
