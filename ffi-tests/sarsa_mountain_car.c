/* SARSA with tile coding learns a MountainCar written in C (mountain_car.h:
 * Gymnasium's MountainCar-v0 dynamics, 200-step limit), through the C API,
 * from a fixed seed, with every byte of the agent in one static array:
 * the preset RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES (8 tilings of 8 x 8 tiles,
 * alpha 0.5, gamma 1, epsilon 0, one-step SARSA) for a fixed number of
 * episodes, and the mean return of the last 100 must reach THRESHOLD. The
 * random agent (rlc_random_discrete_*) runs the same episodes for comparison;
 * its return is -200 but for the rare episode that reaches the goal. The
 * allocator is watched from init to the end: the library must not call it.
 *
 * Usage: sarsa_mountain_car [--seed S] [--episodes N]
 * With --episodes (a smoke run, e.g. under Valgrind) the threshold is not
 * required. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "heap_hooks.h"
#include "mountain_car.h"
#include "rlcore.h"

#define EPISODES 1000
#define WINDOW 100
#define THRESHOLD (-150.0)

static uint64_t agent_mem[4096]; /* 32 KiB; the preset needs about 8 KiB */
static uint64_t random_mem[64];

static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* One training episode of a SARSA agent; returns its return. */
static double sarsa_episode(rlc_agent *agent, mountain_car *env, test_rng *rng,
                            unsigned long *steps) {
    float obs[2], next[2];
    int terminated = 0, truncated = 0;
    double episode_return = 0.0;
    mountain_car_reset(env, rng);
    mountain_car_obs(env, obs);
    while (!terminated && !truncated) {
        uint32_t action = 99;
        float reward;
        OK(rlc_agent_act_discrete(agent, obs, 2, &action));
        reward = mountain_car_step(env, action, &terminated, &truncated);
        mountain_car_obs(env, next);
        OK(rlc_agent_observe_discrete(agent, obs, 2, action, reward, next, 2, (uint32_t)terminated,
                             (uint32_t)truncated));
        episode_return += reward;
        memcpy(obs, next, sizeof obs);
        *steps += 1;
    }
    return episode_return;
}

/* One episode of the random agent, through the same verbs. */
static double random_episode(rlc_agent *agent, mountain_car *env, test_rng *rng) {
    float obs[2], next[2];
    int terminated = 0, truncated = 0;
    double episode_return = 0.0;
    mountain_car_reset(env, rng);
    mountain_car_obs(env, obs);
    while (!terminated && !truncated) {
        uint32_t action = 99;
        float reward;
        OK(rlc_agent_act_discrete(agent, obs, 2, &action));
        reward = mountain_car_step(env, action, &terminated, &truncated);
        mountain_car_obs(env, next);
        OK(rlc_agent_observe_discrete(agent, obs, 2, action, reward, next, 2,
                                       (uint32_t)terminated, (uint32_t)truncated));
        episode_return += reward;
        memcpy(obs, next, sizeof obs);
    }
    return episode_return;
}

/* Mean greedy return of `episodes` evaluation episodes (no learning). */
static double greedy_mean(rlc_agent *agent, int episodes) {
    test_rng rng = {777};
    mountain_car env;
    double total = 0.0;
    int e;
    for (e = 0; e < episodes; ++e) {
        float obs[2];
        int terminated = 0, truncated = 0;
        mountain_car_reset(&env, &rng);
        while (!terminated && !truncated) {
            uint32_t action = 99;
            mountain_car_obs(&env, obs);
            OK(rlc_agent_act_greedy_discrete(agent, obs, 2, &action));
            total += mountain_car_step(&env, action, &terminated, &truncated);
        }
    }
    return total / (double)episodes;
}

int main(int argc, char **argv) {
    rlc_sarsa_config cfg;
    rlc_agent *agent = NULL;
    rlc_random_discrete_config random_cfg;
    rlc_agent *random_agent = NULL;
    rlc_counters counters;
    size_t size = 0, align = 0, random_size = 0;
    test_rng rng = {2024}, random_rng = {2024};
    mountain_car env;
    double sarsa_last = 0.0, sarsa_first = 0.0, random_last = 0.0, greedy, start;
    unsigned long steps = 0;
    uint64_t seed = 1;
    int episodes = EPISODES, smoke = 0, arg, e;

    for (arg = 1; arg + 1 < argc; arg += 2) {
        if (strcmp(argv[arg], "--seed") == 0) {
            seed = strtoull(argv[arg + 1], NULL, 10);
        } else if (strcmp(argv[arg], "--episodes") == 0) {
            episodes = atoi(argv[arg + 1]);
            smoke = 1;
        }
    }
    if (episodes < WINDOW) {
        episodes = WINDOW;
    }

    OK(rlc_sarsa_config_preset(RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES, &cfg));
    /* The preset's values, as the issue and the Rust preset state them. */
    CHECK(cfg.features.kind == RLC_FEATURES_TILES && cfg.features.dims == 2);
    CHECK(cfg.features.tilings == 8 && cfg.features.tiles_per_dim == 8);
    CHECK(cfg.features.tile_table == 0 && cfg.actions == 3);
    CHECK(cfg.features.low[0] == -1.2f && cfg.features.high[0] == 0.6f);
    CHECK(cfg.features.low[1] == -0.07f && cfg.features.high[1] == 0.07f);
    CHECK(cfg.gamma == 1.0f && cfg.lambda == 0.0f);
    CHECK(cfg.alpha.kind == RLC_SCHEDULE_CONSTANT && cfg.alpha.start == 0.5f);
    CHECK(cfg.epsilon.kind == RLC_SCHEDULE_CONSTANT && cfg.epsilon.start == 0.0f);
    OK(rlc_sarsa_mem_size(&cfg, &size, &align));
    CHECK(size <= sizeof agent_mem && align == RLC_MEM_ALIGN);
    OK(rlc_random_discrete_config_default(&random_cfg));
    random_cfg.actions = 3;
    OK(rlc_random_discrete_mem_size(&random_cfg, &random_size, &align));
    CHECK(random_size <= sizeof random_mem);
    printf("SARSA (tiles, preset MOUNTAIN_CAR_TILES) on MountainCar-v0 in C: %zu bytes of agent "
           "memory, seed %llu, %d episodes\n",
           size, (unsigned long long)seed, episodes);

    start = seconds();
    heap_calls = 0;
    heap_watching = 1;
    OK(rlc_sarsa_init(&cfg, seed, agent_mem, sizeof agent_mem, &agent));
    OK(rlc_random_discrete_init(&random_cfg, seed, random_mem, sizeof random_mem, &random_agent));
    for (e = 0; e < episodes; ++e) {
        double r = sarsa_episode(agent, &env, &rng, &steps);
        double q = random_episode(random_agent, &env, &random_rng);
        if (e < WINDOW) {
            sarsa_first += r;
        }
        if (e >= episodes - WINDOW) {
            sarsa_last += r;
            random_last += q;
        }
    }
    greedy = greedy_mean(agent, 100);
    OK(rlc_agent_counters(agent, &counters));
    heap_watching = 0;
    sarsa_first /= WINDOW;
    sarsa_last /= WINDOW;
    random_last /= WINDOW;

    CHECK(counters.episodes == (uint64_t)episodes && counters.steps == steps);
    CHECK(counters.updates == steps);
    printf("SARSA: mean return of episodes 1-%d: %.2f; of episodes %d-%d: %.2f (threshold %.0f)\n",
           WINDOW, sarsa_first, episodes - WINDOW + 1, episodes, sarsa_last, THRESHOLD);
    printf("random agent: mean return of episodes %d-%d: %.2f\n", episodes - WINDOW + 1, episodes,
           random_last);
    printf("SARSA greedy policy after training: mean return %.2f over 100 episodes\n", greedy);
    printf("steps: %lu, wall time %.2f s\n", steps, seconds() - start);
    CHECK(random_last <= -195.0);
    CHECK(smoke || sarsa_last >= THRESHOLD);
    CHECK(smoke || sarsa_last >= random_last + 40.0);
    if (heap_hooks_active()) {
        printf("allocator calls by the library from init through training: %lu\n", heap_calls);
        CHECK(heap_calls == 0);
    }
    return checks_finish();
}
