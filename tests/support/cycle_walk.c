/* tests/support/cycle_walk.c: see cycle_walk.h. */
#include <math.h>
#include <string.h>
#include <stickslip/opmap.h>
#include "cycle_walk.h"

double cycle_walk(const ss_params *p, ss_model model, const char *name,
                  double a, double b, double h, double start[4])
{
    ss_params q = *p;
    double last = a - h;
    for (double v = a; v <= b; v += h) {
        ss_opmap_point pt;
        if (ss_params_set(&q, name, v, NULL) != SS_OK
            || ss_opmap_classify(&q, model, NULL, start, &pt, NULL) != SS_OK)
            return NAN;
        if (pt.cls != SS_OPMAP_SLIPSTICK && pt.cls != SS_OPMAP_BACKSPIN)
            break;
        last = v;
        memcpy(start, pt.start, 4 * sizeof start[0]);
    }
    return last;
}
