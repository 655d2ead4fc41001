/* tests/support/rng.c: see rng.h. */
#include <math.h>
#include "rng.h"

double rng_uniform(unsigned long long *state)
{
    *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((double)(*state >> 11) + 0.5) / 9007199254740992.0;
}

double rng_log_uniform(unsigned long long *state, double a, double b)
{
    return exp(log(a) + (log(b) - log(a)) * rng_uniform(state));
}
