/* A small seeded generator for the environments' resets in the C tests
 * (header-only: each program carries its own copy, no shared state). */
#ifndef FFI_TESTS_TEST_RNG_H
#define FFI_TESTS_TEST_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t state;
} test_rng;

/* SplitMix64 (Vigna). */
static inline uint64_t test_rng_next(test_rng *r) {
    uint64_t z = (r->state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* Uniform in [lo, hi): the top 24 bits as a float in [0, 1). */
static inline float test_rng_uniform(test_rng *r, float lo, float hi) {
    float u = (float)(test_rng_next(r) >> 40) * (1.0f / 16777216.0f);
    return lo + (hi - lo) * u;
}

/* Uniform in [lo, hi) in double precision: the top 53 bits. */
static inline double test_rng_uniform_f64(test_rng *r, double lo, double hi) {
    double u = (double)(test_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
}

#endif
