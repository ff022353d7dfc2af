/* Gymnasium's CartPole (classic_control/cartpole.py) in float, with v0's
 * 200-step limit; resets from test_rng.h. Header-only so each test program
 * carries its own copy with no shared state. */
#ifndef FFI_TESTS_CARTPOLE_H
#define FFI_TESTS_CARTPOLE_H

#include <math.h>
#include <stdint.h>

#include "test_rng.h"

#ifndef CARTPOLE_MAX_STEPS
#define CARTPOLE_MAX_STEPS 200
#endif

/* The sine and cosine the step uses: the C library's unless the program
 * names others (the firmware does, so that the host and the Cortex-M4F,
 * whose C libraries differ in the last bits, compute the same episodes). */
#ifndef CARTPOLE_SINF
#define CARTPOLE_SINF sinf
#endif
#ifndef CARTPOLE_COSF
#define CARTPOLE_COSF cosf
#endif

typedef struct {
    float x, x_dot, theta, theta_dot;
    int steps;
} cartpole;

static void cartpole_reset(cartpole *env, test_rng *rng) {
    env->x = test_rng_uniform(rng, -0.05f, 0.05f);
    env->x_dot = test_rng_uniform(rng, -0.05f, 0.05f);
    env->theta = test_rng_uniform(rng, -0.05f, 0.05f);
    env->theta_dot = test_rng_uniform(rng, -0.05f, 0.05f);
    env->steps = 0;
}

static void cartpole_obs(const cartpole *env, float obs[4]) {
    obs[0] = env->x;
    obs[1] = env->x_dot;
    obs[2] = env->theta;
    obs[3] = env->theta_dot;
}

/* One Euler step; reward 1 on every step (the terminating one included). */
static float cartpole_step(cartpole *env, uint32_t action, int *terminated, int *truncated) {
    const float gravity = 9.8f, masscart = 1.0f, masspole = 0.1f;
    const float total_mass = masspole + masscart, length = 0.5f;
    const float polemass_length = masspole * length, force_mag = 10.0f, tau = 0.02f;
    const float theta_threshold = 12.0f * 2.0f * 3.14159265358979f / 360.0f, x_threshold = 2.4f;
    float force = action == 1 ? force_mag : -force_mag;
    float costheta = CARTPOLE_COSF(env->theta), sintheta = CARTPOLE_SINF(env->theta);
    float temp = (force + polemass_length * env->theta_dot * env->theta_dot * sintheta) / total_mass;
    float thetaacc = (gravity * sintheta - costheta * temp) /
                     (length * (4.0f / 3.0f - masspole * costheta * costheta / total_mass));
    float xacc = temp - polemass_length * thetaacc * costheta / total_mass;
    env->x += tau * env->x_dot;
    env->x_dot += tau * xacc;
    env->theta += tau * env->theta_dot;
    env->theta_dot += tau * thetaacc;
    env->steps += 1;
    *terminated = env->x < -x_threshold || env->x > x_threshold || env->theta < -theta_threshold ||
                  env->theta > theta_threshold;
    *truncated = !*terminated && env->steps >= CARTPOLE_MAX_STEPS;
    return 1.0f;
}

#endif
