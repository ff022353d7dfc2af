/* On-device learning: a DQN (through the C API) learns the CartPole of
 * env.h from scratch until the mean return of 100 consecutive episodes
 * reaches 195 (CartPole-v0's criterion), within a budget of episodes. The
 * agent lives in one static array; nothing allocates.
 *
 * The same file is built for the host (board_host.c), whose run is the
 * reference: the firmware must print the same "digest" line (every
 * episode's return, the final policy's bytes), which holds only if the
 * library computes the same bits on both machines through thousands of
 * training updates. Exit status 0 when the criterion is met. */
#include <string.h>

#include "board.h"
#include "env.h"
#include "rlcore.h"
#include "train_config.h"
#include "util.h"

#ifndef BUDGET_EPISODES
#define BUDGET_EPISODES 1000
#endif
/* 0: exit 0 whether or not the criterion is met (a determinism run). */
#ifndef REQUIRE_CRITERION
#define REQUIRE_CRITERION 1
#endif
#define WINDOW 100
#define CRITERION 195.0f

static uint64_t agent_mem[AGENT_BYTES / 8];
static uint8_t policy_bytes[6144];

int main(void) {
    rlc_dqn_config cfg;
    rlc_agent *agent = 0;
    rlc_counters counters;
    size_t size = 0, align = 0, policy_len = 0;
    test_rng rng = {ENV_SEED};
    cartpole env;
    float returns[WINDOW], window_sum = 0.0f, best_mean = 0.0f;
    uint32_t returns_crc = 0;
    int episode, solved_at = -1;

    train_configure(&cfg);
    require_ok(rlc_dqn_mem_size(&cfg, &size, &align), "rlc_dqn_mem_size");
    print_str("DQN on CartPole-v0 (float, 200 steps): 4-");
    print_u64(HIDDEN);
    print_str("-");
    print_u64(HIDDEN);
    print_str("-2 relu, replay ");
    print_u64(REPLAY_CAPACITY);
    print_str(", batch ");
    print_u64(BATCH_SIZE);
    print_str(", train every ");
    print_u64(TRAIN_EVERY);
    print_str(" steps, Adam ");
    print_fixed(LEARNING_RATE, 4);
    print_str(PRIORITIZED ? ", prioritised replay, " : ", ");
    if (!agent_memory_fits(size, sizeof agent_mem)) {
        return 1;
    }
    require_ok(rlc_dqn_init(&cfg, AGENT_SEED, agent_mem, sizeof agent_mem, &agent), "rlc_dqn_init");

    for (episode = 0; episode < BUDGET_EPISODES && solved_at < 0; ++episode) {
        float obs[4], next[4], episode_return = 0.0f;
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        cartpole_obs(&env, obs);
        while (!terminated && !truncated) {
            uint32_t action = 0, updates = 0;
            float reward, loss = 0.0f;
            require_ok(rlc_agent_act_discrete(agent, obs, 4, &action), "rlc_agent_act_discrete");
            reward = cartpole_step(&env, action, &terminated, &truncated);
            cartpole_obs(&env, next);
            require_ok(rlc_agent_observe_discrete(agent, obs, 4, action, reward, next, 4, (uint32_t)terminated,
                                       (uint32_t)truncated),
                       "rlc_agent_observe_discrete");
            require_ok(rlc_agent_train_when_due(agent, &updates, &loss), "rlc_agent_train_when_due");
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
    require_ok(rlc_agent_save_policy(agent, policy_bytes, sizeof policy_bytes, &policy_len),
               "rlc_agent_save_policy");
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
    print_training_digest(counters.episodes, counters.steps, counters.updates, returns_crc, policy_bytes,
                          policy_len);
    return report_stack() && (solved_at > 0 || !REQUIRE_CRITERION) ? 0 : 1;
}
