/* One greedy CartPole episode with a policy given as a function, and the
 * record the closed-loop test compares: the return and a CRC-32 of the
 * trajectory (each observation's bits, then the action taken). The host
 * generator and the firmware run exactly this code. */
#ifndef FIRMWARE_EPISODE_H
#define FIRMWARE_EPISODE_H

#include "env.h"
#include "gen_data.h"
#include "util.h"

typedef int (*policy_fn)(void *context, const float *obs, uint32_t *action);

/* Runs one episode from the generator's next reset; returns 0, or the
 * policy's non-zero failure. */
static int run_episode(test_rng *rng, policy_fn policy, void *context, episode_record *record) {
    cartpole env;
    float obs[4], episode_return = 0.0f;
    int terminated = 0, truncated = 0, failed;
    uint32_t crc = 0, action = 0;
    cartpole_reset(&env, rng);
    while (!terminated && !truncated) {
        cartpole_obs(&env, obs);
        failed = policy(context, obs, &action);
        if (failed) {
            return failed;
        }
        crc = crc32_update(crc, obs, sizeof obs);
        crc = crc32_update(crc, &action, sizeof action);
        episode_return += cartpole_step(&env, action, &terminated, &truncated);
    }
    record->return_bits = float_bits(episode_return);
    record->trajectory_crc = crc;
    return 0;
}

#endif
