/* friction.c: friction profiles, eqs. (5) and (6). */
#include <math.h>
#include "stickslip/friction.h"

double ss_friction_piecewise(const ss_params *p, double theta_dot, double u)
{
    if (theta_dot > 0)
        return p->C_f;
    if (theta_dot < 0)
        return -p->C_f;
    double f = u / p->W; /* stick: friction balances the torque, eq. (5) */
    return f > p->S_f ? p->S_f : f < -p->S_f ? -p->S_f : f;
}

double ss_friction_smooth(const ss_params *p, double v)
{
    return p->beta * (tanh(v) + p->A * v / (1.0 + p->B * v * v));
}

double ss_friction_smooth_deriv(const ss_params *p, double v)
{
    double t = tanh(v), den = 1.0 + p->B * v * v;
    /* d/dv [A v / (1 + B v^2)] = A (1 - B v^2) / (1 + B v^2)^2 */
    return p->beta * ((1.0 - t * t) + p->A * (1.0 - p->B * v * v) / (den * den));
}
