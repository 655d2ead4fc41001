/* tests/support/rng.h: the tests' reproducible random numbers, from Knuth's
 * MMIX linear congruential generator (a state of their own per test, so
 * that each test's cases do not depend on which ran before). */
#ifndef TESTS_SUPPORT_RNG_H
#define TESTS_SUPPORT_RNG_H

/* Uniform in (0, 1): the state's top 53 bits, centred in their interval. */
double rng_uniform(unsigned long long *state);
/* Log-uniform in (a, b), 0 < a < b. */
double rng_log_uniform(unsigned long long *state, double a, double b);

#endif
