/* Sine and cosine in single precision from + - * only (Cephes' sinf and
 * cosf: reduction by multiples of pi/4 in three parts, then minimax
 * polynomials on [-pi/4, pi/4]; about 1 ulp), so that any IEEE 754 machine
 * computes the same bits when the code is compiled without contraction
 * (-ffp-contract=off). The C libraries of the host (glibc) and of the
 * firmware (newlib) use different algorithms and disagree in the last bit
 * for some angles, which would make the two CartPoles drift apart. */
#ifndef FIRMWARE_PORTABLE_MATH_H
#define FIRMWARE_PORTABLE_MATH_H

#include <stdint.h>

/* x reduced to [-pi/4, pi/4] and its octant j (0 to 7) of |x| = j*pi/4 + r. */
static float pm_reduce(float x, uint32_t *octant) {
    const float four_over_pi = 1.27323954473516f;
    const float dp1 = 0.78515625f, dp2 = 2.4187564849853515625e-4f,
                dp3 = 3.77489497744594108e-8f;
    uint32_t j = (uint32_t)(four_over_pi * x);
    float y = (float)j;
    if (j & 1u) {
        j += 1u;
        y += 1.0f;
    }
    *octant = j & 7u;
    return ((x - y * dp1) - y * dp2) - y * dp3;
}

static float pm_sin_poly(float x, float z) {
    return ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f) * z * x + x;
}

static float pm_cos_poly(float z) {
    return ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f) * z *
               z -
           0.5f * z + 1.0f;
}

/* sin(x) for |x| < 8192 (CartPole's angles stay below 0.25). */
static float pm_sinf(float x) {
    int negative = x < 0.0f;
    uint32_t j;
    float r, z, y;
    if (negative) {
        x = -x;
    }
    r = pm_reduce(x, &j);
    if (j > 3u) {
        negative = !negative;
        j -= 4u;
    }
    z = r * r;
    y = (j == 1u || j == 2u) ? pm_cos_poly(z) : pm_sin_poly(r, z);
    return negative ? -y : y;
}

/* cos(x) for |x| < 8192. */
static float pm_cosf(float x) {
    int negative = 0;
    uint32_t j;
    float r, z, y;
    if (x < 0.0f) {
        x = -x;
    }
    r = pm_reduce(x, &j);
    if (j > 3u) {
        j -= 4u;
        negative = 1;
    }
    if (j > 1u) {
        negative = !negative;
    }
    z = r * r;
    y = (j == 1u || j == 2u) ? pm_sin_poly(r, z) : pm_cos_poly(z);
    return negative ? -y : y;
}

#endif
