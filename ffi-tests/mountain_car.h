/* Gymnasium's MountainCar-v0 (classic_control/mountain_car.py, Moore 1990 in
 * the form of Sutton & Barto's Example 10.1) in double precision, as
 * Gymnasium computes it with numpy, with float observations (Gymnasium's
 * observation space is float32) and the v0 200-step limit as truncation.
 * Resets from test_rng.h. Header-only, no shared state. */
#ifndef FFI_TESTS_MOUNTAIN_CAR_H
#define FFI_TESTS_MOUNTAIN_CAR_H

#include <math.h>
#include <stdint.h>

#include "test_rng.h"

#define MOUNTAIN_CAR_MAX_STEPS 200

typedef struct {
    double position, velocity;
    int steps;
} mountain_car;

static inline void mountain_car_reset(mountain_car *env, test_rng *rng) {
    env->position = test_rng_uniform_f64(rng, -0.6, -0.4);
    env->velocity = 0.0;
    env->steps = 0;
}

static inline void mountain_car_obs(const mountain_car *env, float obs[2]) {
    obs[0] = (float)env->position;
    obs[1] = (float)env->velocity;
}

/* Actions 0 (push left), 1 (no push), 2 (push right); reward -1 on every
 * step; terminated at position >= 0.5 with velocity >= 0. */
static inline float mountain_car_step(mountain_car *env, uint32_t action, int *terminated,
                                      int *truncated) {
    const double min_position = -1.2, max_position = 0.6, max_speed = 0.07;
    const double goal_position = 0.5, goal_velocity = 0.0, force = 0.001, gravity = 0.0025;
    double velocity = env->velocity, position = env->position;
    velocity += ((double)action - 1.0) * force + cos(3.0 * position) * -gravity;
    velocity = velocity < -max_speed ? -max_speed : velocity > max_speed ? max_speed : velocity;
    position += velocity;
    position = position < min_position ? min_position
             : position > max_position ? max_position
                                       : position;
    if (position == min_position && velocity < 0.0) {
        velocity = 0.0; /* the left wall is inelastic */
    }
    env->position = position;
    env->velocity = velocity;
    env->steps += 1;
    *terminated = position >= goal_position && velocity >= goal_velocity;
    *truncated = !*terminated && env->steps >= MOUNTAIN_CAR_MAX_STEPS;
    return -1.0f;
}

#endif
