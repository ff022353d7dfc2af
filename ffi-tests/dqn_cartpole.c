/* Trains a DQN through the C API on a CartPole written in C until the mean
 * return of 100 consecutive episodes reaches 195 (the seed's criterion for
 * CartPole-v0), within a fixed budget of episodes, from a fixed seed, with
 * every byte of the agent in one static array. The allocator is watched
 * from init to the end of training: the library must not call it once.
 * Then the trained policy is saved, loaded into an inference-only rlc_mlp,
 * and must act exactly as the agent's greedy policy; with --out DIR the
 * policy is written as saved bytes and as C source for export_check.
 * The allocator is watched through the policy checks and export too.
 *
 * Usage: dqn_cartpole [--seed S] [--episodes N] [--out DIR] [--prioritized 1]
 * With --episodes (a smoke run, e.g. under Valgrind) the criterion is not
 * required. With --prioritized 1 the agent samples its replay by priority
 * (Schaul et al.'s proportional variant, the library's defaults: alpha 0.6,
 * beta from 0.4 to 1 over the first 20,000 steps here) and must meet the
 * same criterion. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "cartpole.h"
#include "check.h"
#include "heap_hooks.h"
#include "rlcore.h"

#define BUDGET_EPISODES 1500
#define WINDOW 100
#define AGENT_BYTES (4u << 20)

static uint64_t agent_mem[AGENT_BYTES / 8];
static uint64_t policy_mem[8192];
static uint8_t policy_bytes[32768];
static char policy_source[1u << 20];
static size_t policy_len = 0, source_len = 0;



static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void configure(rlc_dqn_config *cfg, int prioritized) {
    OK(rlc_dqn_config_default(cfg));
    cfg->network.inputs = 4;
    cfg->network.layer_count = 3;
    cfg->network.layers[0].units = 64;
    cfg->network.layers[0].activation = RLC_ACTIVATION_RELU;
    cfg->network.layers[0].init = RLC_INIT_HE_UNIFORM;
    cfg->network.layers[1].units = 64;
    cfg->network.layers[1].activation = RLC_ACTIVATION_RELU;
    cfg->network.layers[1].init = RLC_INIT_HE_UNIFORM;
    cfg->network.layers[2].units = 2;
    cfg->network.layers[2].activation = RLC_ACTIVATION_LINEAR;
    cfg->network.layers[2].init = RLC_INIT_XAVIER_UNIFORM;
    cfg->replay_capacity = 50000;
    cfg->batch_size = 64;
    cfg->gamma = 0.99f;
    cfg->learning_rate.kind = RLC_SCHEDULE_CONSTANT;
    cfg->learning_rate.start = 5e-4f;
    cfg->epsilon.kind = RLC_SCHEDULE_LINEAR;
    cfg->epsilon.clock = RLC_CLOCK_STEPS;
    cfg->epsilon.start = 1.0f;
    cfg->epsilon.end = 0.01f;
    cfg->epsilon.steps = 10000;
    cfg->learning_starts = 1000;
    cfg->target_update = RLC_TARGET_UPDATE_HARD;
    cfg->target_update_every = 500;
    cfg->loss = RLC_LOSS_HUBER;
    cfg->huber_delta = 1.0f;
    cfg->max_grad_norm = 10.0f;
    cfg->double_dqn = 1;
    /* The defaults fill the other prioritised-replay fields (alpha 0.6,
     * epsilon 1e-6, a linear beta from 0.4 to 1 on the step clock). */
    CHECK(cfg->prioritized == 0 && cfg->priority_beta.kind == RLC_SCHEDULE_LINEAR);
    cfg->prioritized = (uint32_t)prioritized;
    cfg->priority_beta.steps = 20000;
}

/* Writes `len` bytes to DIR/NAME. */
static void write_file(const char *dir, const char *name, const void *data, size_t len) {
    char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f != NULL) {
        CHECK(fwrite(data, 1, len, f) == len);
        CHECK(fclose(f) == 0);
    }
}

/* Saves the greedy policy, loads it into an rlc_mlp, and checks that the
 * two act identically over greedy evaluation episodes; returns their mean
 * return. */
static float check_policy(rlc_agent *agent) {
    rlc_saved_info info;
    rlc_mlp *policy = NULL;
    size_t len = 0, size = 0, align = 0, text_len = 0;
    test_rng rng = {999};
    cartpole env;
    float total = 0.0f;
    int episode;
    unsigned long mismatches = 0;

    OK(rlc_agent_save_policy(agent, policy_bytes, sizeof policy_bytes, &len));
    OK(rlc_saved_inspect(policy_bytes, len, &info));
    OK(rlc_mlp_mem_size(&info.network, &size, &align));
    CHECK(size <= sizeof policy_mem);
    OK(rlc_mlp_init(&info.network, 0, policy_mem, sizeof policy_mem, &policy));
    OK(rlc_mlp_load(policy, policy_bytes, len));
    for (episode = 0; episode < 20; ++episode) {
        float obs[4];
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        while (!terminated && !truncated) {
            uint32_t a = 0, b = 1;
            cartpole_obs(&env, obs);
            OK(rlc_agent_act_greedy_discrete(agent, obs, 4, &a));
            OK(rlc_mlp_act(policy, obs, 4, &b));
            mismatches += a != b;
            total += cartpole_step(&env, a, &terminated, &truncated);
        }
    }
    CHECK(mismatches == 0);
    OK(rlc_mlp_export_c_size(policy, "cartpole_policy", 15, &text_len));
    CHECK(text_len <= sizeof policy_source);
    OK(rlc_mlp_export_c(policy, "cartpole_policy", 15, policy_source, sizeof policy_source,
                        &source_len));
    policy_len = len;
    return total / 20.0f;
}

int main(int argc, char **argv) {
    rlc_dqn_config cfg;
    rlc_agent *agent = NULL;
    size_t size = 0, align = 0;
    test_rng rng = {12345};
    cartpole env;
    float returns[WINDOW];
    float window_sum = 0.0f, best_mean = 0.0f;
    int episode, solved_at = -1;
    unsigned long total_steps = 0;
    double start;
    uint64_t seed = 1;
    int budget = BUDGET_EPISODES, smoke = 0, prioritized = 0, arg;
    const char *out_dir = NULL;

    for (arg = 1; arg + 1 < argc; arg += 2) {
        if (strcmp(argv[arg], "--seed") == 0) {
            seed = strtoull(argv[arg + 1], NULL, 10);
        } else if (strcmp(argv[arg], "--episodes") == 0) {
            budget = atoi(argv[arg + 1]);
            smoke = 1;
        } else if (strcmp(argv[arg], "--out") == 0) {
            out_dir = argv[arg + 1];
        } else if (strcmp(argv[arg], "--prioritized") == 0) {
            prioritized = atoi(argv[arg + 1]) != 0;
        }
    }

    configure(&cfg, prioritized);
    OK(rlc_dqn_mem_size(&cfg, &size, &align));
    CHECK(size <= sizeof agent_mem && align == RLC_MEM_ALIGN);
    printf("DQN on CartPole-v0 in C: 4-64-64-2 ReLU, %s replay, %zu bytes of agent memory, seed "
           "%llu\n",
           prioritized ? "prioritised" : "uniform", size, (unsigned long long)seed);

    start = seconds();
    heap_calls = 0;
    heap_watching = 1;
    OK(rlc_dqn_init(&cfg, seed, agent_mem, sizeof agent_mem, &agent));
    for (episode = 0; episode < budget && solved_at < 0; ++episode) {
        float obs[4], next[4], episode_return = 0.0f;
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        cartpole_obs(&env, obs);
        while (!terminated && !truncated) {
            uint32_t action = 0, updates = 0;
            float reward, loss = 0.0f;
            OK(rlc_agent_act_discrete(agent, obs, 4, &action));
            reward = cartpole_step(&env, action, &terminated, &truncated);
            cartpole_obs(&env, next);
            OK(rlc_agent_observe_discrete(agent, obs, 4, action, reward, next, 4, (uint32_t)terminated,
                               (uint32_t)truncated));
            OK(rlc_agent_train_when_due(agent, &updates, &loss));
            episode_return += reward;
            memcpy(obs, next, sizeof obs);
            total_steps += 1;
        }
        if (episode >= WINDOW) {
            window_sum -= returns[episode % WINDOW];
        }
        returns[episode % WINDOW] = episode_return;
        window_sum += episode_return;
        if (episode + 1 >= WINDOW) {
            float mean = window_sum / (float)WINDOW;
            best_mean = mean > best_mean ? mean : best_mean;
            if (mean >= 195.0f) {
                solved_at = episode + 1;
            }
        }
    }
    if (!smoke || out_dir != NULL) {
        float greedy = check_policy(agent);
        printf("greedy policy, loaded into an rlc_mlp: mean return %.1f over 20 episodes\n",
               (double)greedy);
    }
    heap_watching = 0;
    printf("episodes run: %d, steps: %lu, best 100-episode mean: %.1f, wall time %.2f s\n", episode,
           total_steps, (double)best_mean, seconds() - start);
    if (out_dir != NULL && policy_len > 0) {
        write_file(out_dir, "cartpole_policy.rlc", policy_bytes, policy_len);
        write_file(out_dir, "cartpole_policy.c", policy_source, source_len);
    }
    if (solved_at > 0) {
        printf("solved: mean of episodes %d..%d >= 195\n", solved_at - WINDOW + 1, solved_at);
    }
    CHECK(smoke || solved_at > 0);
    if (heap_hooks_active()) {
        printf("allocator calls by the library from init through training and export: %lu\n",
               heap_calls);
        CHECK(heap_calls == 0);
    }
    return checks_finish();
}
