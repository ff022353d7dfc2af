/* On-device learning with SARSA(λ) over tile coding (the library's
 * CARTPOLE_TILES preset: 16 tilings of 4^4 tiles, replacing traces, λ 0.8)
 * on the CartPole of env.h, from scratch, until the mean return of 100
 * consecutive episodes reaches 195 (CartPole-v0's criterion). The agent
 * lives in one static array; nothing allocates.
 *
 * Built for the host too (board_host.c): the firmware must print the same
 * "digest" line (every episode's return, the final weights), which holds
 * only if the library computes the same bits on both machines. Exit status
 * 0 when the criterion is met. */
#include <string.h>

#include "board.h"
#include "env.h"
#include "rlcore.h"
#include "util.h"

#ifndef BUDGET_EPISODES
#define BUDGET_EPISODES 1000
#endif
#ifndef AGENT_SEED
#define AGENT_SEED 11u
#endif
#ifndef ENV_SEED
#define ENV_SEED 12u
#endif
#ifndef AGENT_BYTES
#define AGENT_BYTES (158u * 1024u)
#endif
#define WINDOW 100
#define CRITERION 195.0f

static uint64_t agent_mem[AGENT_BYTES / 8];

int main(void) {
    rlc_sarsa_config cfg;
    rlc_agent *agent = 0;
    rlc_counters counters;
    size_t size = 0, align = 0;
    uint32_t q_crc = 0;
    test_rng probe = {99};
    test_rng rng = {ENV_SEED};
    cartpole env;
    float returns[WINDOW], window_sum = 0.0f, best_mean = 0.0f;
    uint32_t returns_crc = 0;
    int episode, solved_at = -1;

    require_ok(rlc_sarsa_config_preset(RLC_SARSA_PRESET_CARTPOLE_TILES, &cfg), "rlc_sarsa_config_preset");
    require_ok(rlc_sarsa_mem_size(&cfg, &size, &align), "rlc_sarsa_mem_size");
    print_str("SARSA(lambda) with 16 tilings on CartPole-v0 (float, 200 steps), ");
    if (!agent_memory_fits(size, sizeof agent_mem)) {
        return 1;
    }
    require_ok(rlc_sarsa_init(&cfg, AGENT_SEED, agent_mem, sizeof agent_mem, &agent), "rlc_sarsa_init");

    for (episode = 0; episode < BUDGET_EPISODES && solved_at < 0; ++episode) {
        float obs[4], next[4], episode_return = 0.0f;
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        cartpole_obs(&env, obs);
        while (!terminated && !truncated) {
            uint32_t action = 0;
            float reward;
            require_ok(rlc_agent_act_discrete(agent, obs, 4, &action), "rlc_agent_act_discrete");
            reward = cartpole_step(&env, action, &terminated, &truncated);
            cartpole_obs(&env, next);
            require_ok(rlc_agent_observe_discrete(agent, obs, 4, action, reward, next, 4, (uint32_t)terminated,
                                         (uint32_t)truncated),
                       "rlc_agent_observe_discrete");
            episode_return += reward;
            memcpy(obs, next, sizeof obs);
        }
        {
            uint32_t bits = float_bits(episode_return);
            returns_crc = crc32_update(returns_crc, &bits, sizeof bits);
        }
        if (episode >= WINDOW) {
            window_sum -= returns[episode % WINDOW];
        }
        returns[episode % WINDOW] = episode_return;
        window_sum += episode_return;
        if (episode + 1 >= WINDOW) {
            float mean = window_sum / (float)WINDOW;
            best_mean = mean > best_mean ? mean : best_mean;
            if (mean >= CRITERION) {
                solved_at = episode + 1;
            }
        }
        if ((episode + 1) % 50 == 0) {
            print_str("episode ");
            print_u64((uint64_t)episode + 1);
            print_str(": return ");
            print_fixed(episode_return, 0);
            print_str(", best 100-episode mean so far ");
            print_fixed(best_mean, 1);
            print_nl();
        }
    }
    require_ok(rlc_agent_counters(agent, &counters), "rlc_agent_counters");
    /* The learnt values at 256 probe states stand for the weights (a copy of
     * all 20,000 would not fit beside the agent in 192 KiB). */
    for (episode = 0; episode < 256; ++episode) {
        float state[4], q[2];
        cartpole_reset(&env, &probe);
        cartpole_obs(&env, state);
        state[1] *= 40.0f; /* spread the probes over the velocities too */
        state[3] *= 40.0f;
        require_ok(rlc_agent_q_values(agent, state, 4, q, 2), "rlc_agent_q_values");
        q_crc = crc32_update(q_crc, q, sizeof q);
    }
    if (solved_at > 0) {
        print_str("solved: mean return of episodes ");
        print_u64((uint64_t)(solved_at - WINDOW + 1));
        print_str("..");
        print_u64((uint64_t)solved_at);
        print_str(" is ");
        print_fixed(window_sum / (float)WINDOW, 2);
        print_str(" >= 195\n");
    } else {
        print_str("NOT solved within ");
        print_u64(BUDGET_EPISODES);
        print_str(" episodes (best 100-episode mean ");
        print_fixed(best_mean, 1);
        print_str(")\n");
    }
    print_str("digest: episodes ");
    print_u64(counters.episodes);
    print_str(", steps ");
    print_u64(counters.steps);
    print_str(", returns crc32 ");
    print_hex32(returns_crc);
    print_str(", probe q-values crc32 ");
    print_hex32(q_crc);
    print_nl();
    return report_stack() && solved_at > 0 ? 0 : 1;
}
