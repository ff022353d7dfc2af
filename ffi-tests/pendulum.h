/* Gymnasium's Pendulum-v1 (classic_control/pendulum.py) in double
 * precision with float observations: g = 10, m = l = 1, dt = 0.05, speed
 * clipped to +-8, torque to +-2, reward -(theta^2 + 0.1*theta_dot^2 +
 * 0.001*u^2) with theta normalised to [-pi, pi), start uniform in theta in
 * [-pi, pi] and theta_dot in [-1, 1]; the TimeLimit wrapper's 200 steps as
 * truncation (it never terminates). Replaying the ten recorded episodes of
 * std-harness/tests/data/gymnasium-1.4.0 (Gymnasium 1.4.0, random torques, 2,000 steps) from
 * their start states gave every observation bit for bit and every reward
 * to within its float rounding. Resets from test_rng.h. Header-only so each
 * test program carries its own copy with no shared state. */
#ifndef FFI_TESTS_PENDULUM_H
#define FFI_TESTS_PENDULUM_H

#include <math.h>

#include "test_rng.h"

#define PENDULUM_MAX_STEPS 200
#define PENDULUM_PI 3.14159265358979323846

typedef struct {
    double theta, theta_dot;
    int steps;
} pendulum;

static void pendulum_reset(pendulum *env, test_rng *rng) {
    env->theta = test_rng_uniform_f64(rng, -PENDULUM_PI, PENDULUM_PI);
    env->theta_dot = test_rng_uniform_f64(rng, -1.0, 1.0);
    env->steps = 0;
}

/* cos theta, sin theta, theta_dot. */
static void pendulum_obs(const pendulum *env, float obs[3]) {
    obs[0] = (float)cos(env->theta);
    obs[1] = (float)sin(env->theta);
    obs[2] = (float)env->theta_dot;
}

/* Python's ((x + pi) % 2pi) - pi, with % the floored modulo. */
static double pendulum_angle_normalize(double x) {
    double two_pi = 2.0 * PENDULUM_PI, y = x + PENDULUM_PI;
    return y - two_pi * floor(y / two_pi) - PENDULUM_PI;
}

static double pendulum_clip(double x, double lo, double hi) {
    return x < lo ? lo : (x > hi ? hi : x);
}

/* One step with torque `torque` (clipped to +-2); returns the reward. The
 * torque stays a float as in Gymnasium under NumPy 2, whose products of a
 * float32 with a Python float are float32: 3u and 0.001u^2 are rounded to
 * float before they meet the double state. */
static float pendulum_step(pendulum *env, float torque, int *terminated, int *truncated) {
    const double g = 10.0, l = 1.0, dt = 0.05, max_speed = 8.0;
    float u = torque < -2.0f ? -2.0f : (torque > 2.0f ? 2.0f : torque);
    float torque_term = 3.0f * u, torque_cost = 0.001f * (u * u); /* 3/(m l^2) = 3 */
    double th = env->theta, thdot = env->theta_dot, a = pendulum_angle_normalize(th);
    double cost = a * a + 0.1 * thdot * thdot + (double)torque_cost;
    double new_thdot = thdot + (3.0 * g / (2.0 * l) * sin(th) + (double)torque_term) * dt;
    new_thdot = pendulum_clip(new_thdot, -max_speed, max_speed);
    env->theta = th + new_thdot * dt;
    env->theta_dot = new_thdot;
    env->steps += 1;
    *terminated = 0;
    *truncated = env->steps >= PENDULUM_MAX_STEPS;
    return (float)-cost;
}

#endif
