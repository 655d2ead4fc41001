/* tests/support/cycle_sets.c: parameter sets of the return-map and
 * continuation tests (test_returnmap.c, test_continuation.c), each with
 * the story of what it exercises. */
#include <string.h>
#include "cycle_sets.h"

ss_params fixture_slip_stick(double beta_v)
{
    ss_params p;
    ss_params_default(&p);
    p.J_T = 500;
    p.kappa_p = 50;
    p.kappa_i = 750;
    p.beta_v = beta_v;
    return p;
}

/* A slip whose theta_dot dips towards 0 inside it as kappa_i falls. */
void fixture_dip_set(ss_params *p)
{
    ss_params_default(p);
    p->J_T = 163.46086061400976;
    p->J_B = 753.9721240139711;
    p->k = 370.92121731268207;
    p->W = 8008.2741270717006;
    p->Omega_0 = 3.6463729459423542;
    p->kappa_p = 63.427158681256216;
    p->kappa_i = 57.83317957746614;
    p->beta_v = 13.391393246034438;
    p->C_f = 0.038222697112136127;
    p->S_f = 0.28934113990261778;
}

/* Two random parameter sets (static rule) used below: a stick whose
 * maxima of u come up to W S_f before its release as kappa_i changes
 * (from 49.23), and a release that turns tangent as Omega_0 falls (from
 * 0.0669). */
void fixture_shoulder_set(ss_params *p)
{
    ss_params_default(p);
    p->J_T = 207.90288695461186;
    p->J_B = 97.780429418962882;
    p->k = 299.89110373476279;
    p->W = 24230.702531681261;
    p->Omega_0 = 2.2690371974822083;
    p->kappa_p = 16.86357515267694;
    p->kappa_i = 49.231542540796532;
    p->beta_v = 0;
    p->C_f = 0.016675781078572736;
    p->S_f = 0.14431083460596816;
}

void fixture_tangent_release_set(ss_params *p)
{
    ss_params_default(p);
    p->J_T = 12254.732444617948;
    p->J_B = 300.43205156953616;
    p->k = 296.69996391012472;
    p->W = 1333.6521092729006;
    p->Omega_0 = 0.066899952201955798;
    p->kappa_p = 0.15429020263211152;
    p->kappa_i = 512.58306227271203;
    p->beta_v = 0;
    p->C_f = 0.083369879199912678;
    p->S_f = 0.30053328120950734;
}

/* A random set's branch in k (3 folds, then multipliers up to 62) whose
 * corrector stalled, unnamed, at k = 824.12027: a maximum of u comes up to
 * W S_f 0.17 s before the release of a 61.5 s stick, within the last
 * interval of the 274 samples the monitor took, and just beyond, the
 * stick releases there (0.17 s shorter).  The monitor now locates every
 * extremum of u (the roots of u'); the reference's u, sampled every
 * 0.1 ms around the maximum, has the same margin, and the branch ends
 * there, named, with the jump in the reference. */
void fixture_stick_set_49(ss_params *p)
{
    ss_params_default(p);
    p->J_T = 267.90289034488063;
    p->J_B = 3306.1322684539646;
    p->k = 690.3251339533598;
    p->W = 2556.443649331386;
    p->Omega_0 = 1.4134022487695339;
    p->kappa_p = 10.340860073355717;
    p->kappa_i = 8.4232880370504635;
    p->beta_v = 1.5770953111155828;
    p->C_f = 0.075806635231689623;
    p->S_f = 0.2330610308196458;
}
