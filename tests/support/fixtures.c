/* tests/support/fixtures.c: see fixtures.h. */
#include "fixtures.h"

void fixture_controller(ss_params *p)
{
    ss_params_default(p);
    p->kappa_p = 50;
    p->kappa_i = 750;
}

ss_params fixture_slip_stick(double beta_v)
{
    ss_params p;
    fixture_controller(&p);
    p.beta_v = beta_v;
    return p;
}
