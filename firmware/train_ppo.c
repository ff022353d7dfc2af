/* On-device learning with PPO (through the C API): a categorical policy
 * learns the CartPole of env.h (CartPole-v0, 200-step episodes) from
 * scratch, ENVS environments stepped in turn as PPO's rollout wants them,
 * until the greedy policy's mean return over EVAL_EPISODES evaluation
 * episodes reaches 195 (v0's threshold), within a budget of rollouts. The
 * agent lives in one static array; nothing allocates.
 *
 * As train.c, the same file is built for the host (board_host.c), whose
 * run is the reference: the firmware must print the same "digest" line
 * (the counters, every evaluation's returns, the final policy's bytes),
 * which holds only if the library computes the same bits on both machines
 * through every PPO update (tanh networks, softmax, GAE, Adam, the
 * shuffled minibatches). Exit status 0 when the criterion is met. */
#include <string.h>

#include "board.h"
#include "env.h"
#include "rlcore.h"
#include "util.h"

#define ENVS 4u
#define N_STEPS 64u
#define HIDDEN 16u
#define BUDGET_ROLLOUTS 200u
#define EVAL_EVERY 4u /* rollouts */
#define EVAL_EPISODES 10
#define CRITERION 195.0f
#define AGENT_SEED 3u
#define ENV_SEED 5u
#define EVAL_SEED 77u
#define AGENT_BYTES (96 * 1024)

static uint64_t agent_mem[AGENT_BYTES / 8];
static uint8_t policy_bytes[4096];

static void configure(rlc_ppo_config *cfg) {
    uint32_t i;
    require_ok(rlc_ppo_config_default(cfg), "rlc_ppo_config_default");
    /* RL-Zoo's CartPole-v1 PPO (64-64 tanh, 8 x 32 steps, batch 256, 20
     * epochs, gamma 0.98, lambda 0.8, linear decays) made small for the
     * device: 16-16, 4 x 64 steps, batch 64, 10 epochs. */
    for (i = 0; i < 2; ++i) {
        cfg->actor.layers[i].units = HIDDEN;
        cfg->critic.layers[i].units = HIDDEN;
    }
    cfg->n_envs = ENVS;
    cfg->n_steps = N_STEPS;
    cfg->batch_size = 64;
    cfg->n_epochs = 10;
    cfg->learning_rate.steps = BUDGET_ROLLOUTS * ENVS * N_STEPS;
    cfg->clip_range.steps = BUDGET_ROLLOUTS * ENVS * N_STEPS;
}

/* Mean greedy return over EVAL_EPISODES episodes from EVAL_SEED; each
 * return goes into the digest's CRC. */
static float evaluate(rlc_agent *agent, uint32_t *crc) {
    test_rng rng = {EVAL_SEED};
    float total = 0.0f;
    int e;
    for (e = 0; e < EVAL_EPISODES; ++e) {
        cartpole env;
        float episode_return = 0.0f;
        int terminated = 0, truncated = 0;
        uint32_t bits;
        cartpole_reset(&env, &rng);
        while (!terminated && !truncated) {
            float obs[4];
            uint32_t action = 0;
            cartpole_obs(&env, obs);
            require_ok(rlc_agent_act_greedy_discrete(agent, obs, 4, &action),
                       "rlc_agent_act_greedy_discrete");
            episode_return += cartpole_step(&env, action, &terminated, &truncated);
        }
        bits = float_bits(episode_return);
        *crc = crc32_update(*crc, &bits, sizeof bits);
        total += episode_return;
    }
    return total / (float)EVAL_EPISODES;
}

int main(void) {
    rlc_ppo_config cfg;
    rlc_agent *agent = 0;
    rlc_counters counters;
    size_t size = 0, align = 0, policy_len = 0;
    test_rng rng = {ENV_SEED};
    cartpole env[ENVS];
    float obs[ENVS][4], best = 0.0f;
    uint32_t returns_crc = 0, rollout, e;
    int solved_at = -1;

    configure(&cfg);
    require_ok(rlc_ppo_mem_size(&cfg, &size, &align), "rlc_ppo_mem_size");
    print_str("PPO on CartPole-v0 (float, 200 steps): actor 4-16-16-2 and critic 4-16-16-1 tanh, ");
    print_u64(ENVS);
    print_str(" environments x ");
    print_u64(N_STEPS);
    print_str(" steps a rollout, ");
    if (!agent_memory_fits(size, sizeof agent_mem)) {
        return 1;
    }
    require_ok(rlc_ppo_init(&cfg, AGENT_SEED, agent_mem, sizeof agent_mem, &agent), "rlc_ppo_init");
    for (e = 0; e < ENVS; ++e) {
        cartpole_reset(&env[e], &rng);
        cartpole_obs(&env[e], obs[e]);
    }
    for (rollout = 1; rollout <= BUDGET_ROLLOUTS && solved_at < 0; ++rollout) {
        uint32_t t;
        for (t = 0; t < ENVS * N_STEPS; ++t) {
            uint32_t i = t % ENVS, action = 0, updates = 0;
            float next[4], reward, loss = 0.0f;
            int terminated = 0, truncated = 0;
            require_ok(rlc_agent_act_discrete(agent, obs[i], 4, &action), "rlc_agent_act_discrete");
            reward = cartpole_step(&env[i], action, &terminated, &truncated);
            cartpole_obs(&env[i], next);
            require_ok(rlc_agent_observe_discrete(agent, obs[i], 4, action, reward, next, 4,
                                                  (uint32_t)terminated, (uint32_t)truncated),
                       "rlc_agent_observe_discrete");
            if (terminated || truncated) {
                cartpole_reset(&env[i], &rng);
                cartpole_obs(&env[i], next);
            }
            memcpy(obs[i], next, sizeof next);
            /* The last observe filled the rollout: the whole update runs here. */
            require_ok(rlc_agent_train_when_due(agent, &updates, &loss), "rlc_agent_train_when_due");
        }
        if (rollout % EVAL_EVERY == 0) {
            float mean = evaluate(agent, &returns_crc);
            best = mean > best ? mean : best;
            print_str("rollout ");
            print_u64(rollout);
            print_str(": greedy mean return ");
            print_fixed(mean, 1);
            print_nl();
            if (mean >= CRITERION) {
                solved_at = (int)rollout;
            }
        }
    }
    require_ok(rlc_agent_counters(agent, &counters), "rlc_agent_counters");
    require_ok(rlc_agent_save_policy(agent, policy_bytes, sizeof policy_bytes, &policy_len),
               "rlc_agent_save_policy");
    if (solved_at > 0) {
        print_str("solved: greedy mean return >= 195 after ");
        print_u64((uint64_t)solved_at);
        print_str(" rollouts (");
        print_u64(counters.steps);
        print_str(" steps)\n");
    } else {
        print_str("NOT solved within ");
        print_u64(BUDGET_ROLLOUTS);
        print_str(" rollouts (best greedy mean ");
        print_fixed(best, 1);
        print_str(")\n");
    }
    print_training_digest(counters.episodes, counters.steps, counters.updates, returns_crc, policy_bytes,
                          policy_len);
    return report_stack() && solved_at > 0 ? 0 : 1;
}
