/* The CartPole every firmware test runs: ffi-tests/cartpole.h (Gymnasium's
 * CartPole-v0 in float, 200-step episodes, with its seeded SplitMix64
 * resets), with the portable sine and cosine, so that the host and the
 * Cortex-M4F step through the same states bit for bit. */
#ifndef FIRMWARE_ENV_H
#define FIRMWARE_ENV_H

#include "portable_math.h"

#define CARTPOLE_SINF pm_sinf
#define CARTPOLE_COSF pm_cosf
#include "cartpole.h"

#endif
