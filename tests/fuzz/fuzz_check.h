/* fuzz_check.h: what the libFuzzer harnesses share.  CHECK aborts (which
 * libFuzzer reports as a crash, with the input saved) when a property of
 * the code under test does not hold; the harness is the only place in the
 * project that may abort. */
#ifndef SS_FUZZ_CHECK_H
#define SS_FUZZ_CHECK_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(cond)                                                        \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "%s:%d: property failed: %s\n", __FILE__,      \
                    __LINE__, #cond);                                      \
            abort();                                                       \
        }                                                                  \
    } while (0)

/* An ss_error's message must be a terminated, non-empty string. */
#define CHECK_MESSAGE(e)                                                   \
    do {                                                                   \
        CHECK(memchr((e).message, '\0', sizeof (e).message) != NULL);      \
        CHECK((e).message[0] != '\0');                                     \
    } while (0)

/* Bitwise equality of doubles (tells -0 from 0; NaN payloads). */
static inline int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

#endif
