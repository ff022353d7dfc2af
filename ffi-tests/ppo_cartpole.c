/* Trains PPO through the C API on CartPole-v1 written in C (cartpole.h with
 * v1's 500-step limit), with RL-Zoo's hyperparameters (rlc_ppo_config_default:
 * 8 environments stepped in turn, 32 steps each per rollout), every byte of
 * the agent in one static array. Every 8,192 steps the greedy policy is
 * evaluated over 20 episodes seeded apart from training; it must reach a
 * mean of 475 within the budget (100,000 steps).
 *
 * Then, on the trained agent: the policy saved alone and loaded into an
 * rlc_mlp must choose the greedy action bit for bit; a checkpoint loaded
 * into a second agent must continue bit for bit (the same actions, and the
 * same checkpoint bytes after two more rollouts and updates); the verbs it
 * lacks and bad inputs are refused with their statuses and change nothing;
 * a Gaussian PPO on Pendulum acts in its box. The allocator is watched from
 * init to the end: the library must not call it once.
 *
 * Usage: ppo_cartpole [--seed S] [--steps N]
 * With either (a smoke run, e.g. under Valgrind) the score is reported, not
 * required. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CARTPOLE_MAX_STEPS 500
#include "cartpole.h"
#include "check.h"
#include "heap_hooks.h"
#include "pendulum.h"
#include "rlcore.h"

#define ENVS 8
#define EVAL_EVERY 8192
#define EVAL_EPISODES 20

static uint64_t mem_a[(1 << 21) / 8];
static uint64_t mem_b[(1 << 21) / 8];
static uint8_t saved_a[1 << 20];
static uint8_t saved_b[1 << 20];
static uint8_t policy_bytes[1 << 16];
static uint64_t policy_mem[(1 << 16) / 8];

static double seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* Mean greedy return over EVAL_EPISODES episodes from their own seed. */
static float evaluate(rlc_agent *agent) {
    test_rng rng = {0x5eed0fe7a1ULL};
    float total = 0.0f;
    int e;
    for (e = 0; e < EVAL_EPISODES; ++e) {
        cartpole env;
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        while (!terminated && !truncated) {
            float obs[4];
            uint32_t a = 0;
            cartpole_obs(&env, obs);
            OK(rlc_agent_act_greedy_discrete(agent, obs, 4, &a));
            total += cartpole_step(&env, a, &terminated, &truncated);
        }
    }
    return total / (float)EVAL_EPISODES;
}

/* The lockstep loop: `steps` transitions, the environments in turn, the
 * update when it is due. */
typedef struct {
    cartpole env[ENVS];
    float obs[ENVS][4];
    test_rng rng;
    unsigned next;
} vec_env;

static void vec_reset(vec_env *v, uint64_t seed) {
    unsigned e;
    v->rng.state = seed;
    v->next = 0;
    for (e = 0; e < ENVS; ++e) {
        cartpole_reset(&v->env[e], &v->rng);
        cartpole_obs(&v->env[e], v->obs[e]);
    }
}

static void vec_run(vec_env *v, rlc_agent *agent, unsigned long steps, uint32_t *actions) {
    unsigned long t;
    for (t = 0; t < steps; ++t) {
        unsigned e = v->next;
        float next[4], loss = 0.0f, reward;
        uint32_t a = 0, updates = 0;
        int terminated = 0, truncated = 0;
        OK(rlc_agent_act_discrete(agent, v->obs[e], 4, &a));
        if (actions != NULL) {
            actions[t] = a;
        }
        reward = cartpole_step(&v->env[e], a, &terminated, &truncated);
        cartpole_obs(&v->env[e], next);
        OK(rlc_agent_observe_discrete(agent, v->obs[e], 4, a, reward, next, 4,
                                      (uint32_t)terminated, (uint32_t)truncated));
        if (terminated || truncated) {
            cartpole_reset(&v->env[e], &v->rng);
            cartpole_obs(&v->env[e], next);
        }
        memcpy(v->obs[e], next, sizeof next);
        v->next = (e + 1) % ENVS;
        OK(rlc_agent_train_when_due(agent, &updates, &loss));
    }
}

/* The configuration checks: each bad field is refused by mem_size and init. */
static void refused(const rlc_ppo_config *c, rlc_status want, int line) {
    size_t size = 0, align = 0;
    rlc_agent *h = NULL;
    check_status(rlc_ppo_mem_size(c, &size, &align), want, "rlc_ppo_mem_size", __FILE__, line);
    check_status(rlc_ppo_init(c, 1, mem_b, sizeof mem_b, &h), want, "rlc_ppo_init", __FILE__, line);
    CHECK(h == NULL);
}

static void config_checks(void) {
    rlc_ppo_config base, c;
    OK(rlc_ppo_config_default(&base));
    CHECK(base.n_envs == ENVS && base.n_steps == 32 && base.policy == RLC_PPO_CATEGORICAL);
    c = base, c.n_envs = 0;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.batch_size = 257;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.gamma = 1.5f;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.policy = 9;
    refused(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.policy = RLC_PPO_SQUASHED_GAUSSIAN + 1;
    refused(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.clip_range.clock = RLC_CLOCK_EPISODES;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.learning_rate.kind = 7;
    refused(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.obs_norm = 2;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.reward_norm = 2;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.sde = 2;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.sde = 1; /* a categorical policy has no gSDE */
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.reward_norm = 1, c.reward_norm_clip = 0.0f;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.reward_norm = 1, c.reward_norm_epsilon = -1.0f;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.normalize_advantage = 2;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.actor.layers[c.actor.layer_count - 1].units = 3; /* 3 logits, critic fine */
    {
        size_t size = 0, align = 0;
        OK(rlc_ppo_mem_size(&c, &size, &align)); /* three actions is a valid agent */
    }
    c = base, c.critic.layers[c.critic.layer_count - 1].units = 2;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.actor.layer_count = 0;
    refused(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    EXPECT(RLC_ERR_NULL, rlc_ppo_config_default(NULL));
    {
        size_t size = 0, align = 0;
        rlc_agent *h = NULL;
        EXPECT(RLC_ERR_NULL, rlc_ppo_mem_size(NULL, &size, &align));
        OK(rlc_ppo_mem_size(&base, &size, &align));
        EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_ppo_init(&base, 1, mem_b, size - 8, &h));
        EXPECT(RLC_ERR_MISALIGNED,
               rlc_ppo_init(&base, 1, (uint8_t *)mem_b + 4, sizeof mem_b - 8, &h));
        CHECK(h == NULL);
        /* The failed init left no agent behind. */
        EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_end_episode((rlc_agent *)mem_b));
    }
}

/* Bad inputs and missing verbs on a live agent: refused, nothing changed
 * (the checkpoint bytes before and after are the same). */
static void refusal_checks(rlc_agent *agent) {
    float obs[4] = {0.01f, 0.0f, -0.02f, 0.0f}, nan_obs[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    float box[1] = {0.0f}, eps = 0.0f;
    uint32_t a = 0, kind = 0, space = 9;
    size_t before = 0, after = 0, obs_len = 0, n = 0;
    rlc_ppo_config got, want;
    nan_obs[2] = (float)NAN;
    OK(rlc_agent_save(agent, saved_a, sizeof saved_a, &before));
    OK(rlc_agent_kind(agent, &kind));
    CHECK(kind == RLC_AGENT_PPO);
    OK(rlc_agent_spaces(agent, &obs_len, &space, &n));
    CHECK(obs_len == 4 && space == RLC_ACTIONS_DISCRETE && n == 2);
    OK(rlc_ppo_config_of(agent, &got));
    OK(rlc_ppo_config_default(&want));
    CHECK(got.n_envs == want.n_envs && got.batch_size == want.batch_size &&
          got.gamma == want.gamma && got.clip_range.start == want.clip_range.start);
    EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_act_continuous(agent, obs, 4, box, 1));
    EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_act_greedy_continuous(agent, obs, 4, box, 1));
    EXPECT(RLC_ERR_UNSUPPORTED,
           rlc_agent_observe_continuous(agent, obs, 4, box, 1, 1.0f, obs, 4, 0, 0));
    EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_q_values(agent, obs, 4, box, 1));
    EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_epsilon(agent, &eps));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_discrete(agent, nan_obs, 4, &a));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_discrete(agent, obs, 3, &a));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(agent, NULL, 4, &a));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(NULL, obs, 4, &a));
    /* An action it did not draw. */
    EXPECT(RLC_ERR_INVALID_ACTION,
           rlc_agent_observe_discrete(agent, obs, 4, 7, 1.0f, obs, 4, 0, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT,
           rlc_agent_observe_discrete(agent, obs, 4, 0, 1.0f, obs, 4, 2, 0));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_sarsa_weight_count(agent, &n));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_dqn_config_of(agent, NULL));
    OK(rlc_agent_save(agent, saved_b, sizeof saved_b, &after));
    CHECK(before == after && memcmp(saved_a, saved_b, before) == 0);
    /* Corrupt bytes are refused and change nothing either. */
    saved_b[before / 2] ^= 0x40;
    CHECK(rlc_agent_load(agent, saved_b, after) != RLC_OK);
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent, saved_b, before / 3));
    OK(rlc_agent_save(agent, saved_b, sizeof saved_b, &after));
    CHECK(before == after && memcmp(saved_a, saved_b, before) == 0);
}

/* The policy alone, through rlc_mlp, chooses as act_greedy does. */
static void policy_checks(rlc_agent *agent) {
    rlc_saved_info info;
    rlc_mlp *mlp = NULL;
    size_t len = 0, size = 0, align = 0;
    test_rng rng = {77};
    int i, same = 0;
    OK(rlc_agent_save_policy(agent, policy_bytes, sizeof policy_bytes, &len));
    OK(rlc_saved_inspect(policy_bytes, len, &info));
    CHECK(info.kind == RLC_SAVED_POLICY);
    OK(rlc_mlp_mem_size(&info.network, &size, &align));
    CHECK(size <= sizeof policy_mem);
    OK(rlc_mlp_init(&info.network, 0, policy_mem, sizeof policy_mem, &mlp));
    OK(rlc_mlp_load(mlp, policy_bytes, len));
    for (i = 0; i < 200; ++i) {
        float obs[4];
        uint32_t a = 0, b = 1;
        obs[0] = test_rng_uniform(&rng, -2.4f, 2.4f);
        obs[1] = test_rng_uniform(&rng, -2.0f, 2.0f);
        obs[2] = test_rng_uniform(&rng, -0.2f, 0.2f);
        obs[3] = test_rng_uniform(&rng, -2.0f, 2.0f);
        OK(rlc_agent_act_greedy_discrete(agent, obs, 4, &a));
        OK(rlc_mlp_act(mlp, obs, 4, &b));
        same += a == b;
    }
    printf("greedy actions through rlc_mlp: %d of 200 the same\n", same);
    CHECK(same == 200);
}

/* A checkpoint continues bit for bit in another agent. */
static void resume_checks(rlc_agent *agent, const rlc_ppo_config *cfg, vec_env *v) {
    static uint32_t actions_a[512], actions_b[512];
    rlc_agent *copy = NULL;
    vec_env va = *v, vb = *v;
    size_t len = 0, len_a = 0, len_b = 0;
    OK(rlc_agent_saved_size(agent, &len));
    CHECK(len <= sizeof saved_a);
    OK(rlc_agent_save(agent, saved_a, sizeof saved_a, &len));
    OK(rlc_ppo_init(cfg, 999, mem_b, sizeof mem_b, &copy));
    OK(rlc_agent_load(copy, saved_a, len));
    vec_run(&va, agent, 512, actions_a);
    vec_run(&vb, copy, 512, actions_b);
    CHECK(memcmp(actions_a, actions_b, sizeof actions_a) == 0);
    OK(rlc_agent_save(agent, saved_a, sizeof saved_a, &len_a));
    OK(rlc_agent_save(copy, saved_b, sizeof saved_b, &len_b));
    CHECK(len_a == len_b && memcmp(saved_a, saved_b, len_a) == 0);
    printf("checkpoint of %zu bytes: the loaded agent continued bit for bit over 2 rollouts\n",
           len);
}

/* A Gaussian PPO on Pendulum (clipped or squashed onto the box, with or
 * without gSDE): actions in the box, one update runs, the configuration reads
 * back. */
static void gaussian_checks(uint32_t policy, uint32_t sde) {
    rlc_ppo_config back;
    rlc_ppo_config c;
    rlc_agent *agent = NULL;
    pendulum env;
    test_rng rng = {3};
    size_t size = 0, align = 0;
    uint32_t a = 0, space = 0, updates_total = 0;
    int t, terminated = 0, truncated = 0;
    float obs[3];
    OK(rlc_ppo_config_default(&c));
    c.actor.inputs = 3;
    c.actor.layers[c.actor.layer_count - 1].units = 1;
    c.critic.inputs = 3;
    c.policy = policy;
    c.action_bounds.dims = 1;
    c.action_bounds.low[0] = -2.0f;
    c.action_bounds.high[0] = 2.0f;
    c.log_std_init = 0.0f;
    c.n_envs = 1;
    c.n_steps = 64;
    c.batch_size = 32;
    c.n_epochs = 2;
    c.obs_norm = 1;
    c.reward_norm = 1; /* Pendulum's rewards, scaled by the return's deviation */
    c.sde = sde;
    c.sde_sample_freq = 4;
    OK(rlc_ppo_mem_size(&c, &size, &align));
    OK(rlc_ppo_init(&c, 5, mem_b, sizeof mem_b, &agent));
    OK(rlc_ppo_config_of(agent, &back));
    CHECK(back.policy == policy && back.sde == sde && (!sde || back.sde_sample_freq == 4));
    OK(rlc_agent_spaces(agent, &size, &space, &size));
    CHECK(space == RLC_ACTIONS_CONTINUOUS);
    pendulum_reset(&env, &rng);
    pendulum_obs(&env, obs);
    EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_act_discrete(agent, obs, 3, &a));
    for (t = 0; t < 200; ++t) {
        float u[1] = {99.0f}, next[3], reward, loss = 0.0f;
        uint32_t updates = 0;
        OK(rlc_agent_act_continuous(agent, obs, 3, u, 1));
        CHECK(u[0] >= -2.0f && u[0] <= 2.0f);
        reward = pendulum_step(&env, u[0], &terminated, &truncated);
        pendulum_obs(&env, next);
        OK(rlc_agent_observe_continuous(agent, obs, 3, u, 1, reward, next, 3,
                                        (uint32_t)terminated, (uint32_t)truncated));
        OK(rlc_agent_train_when_due(agent, &updates, &loss));
        updates_total += updates;
        memcpy(obs, next, sizeof obs);
    }
    CHECK(updates_total > 0);
    {
        float u[1] = {99.0f};
        OK(rlc_agent_act_greedy_continuous(agent, obs, 3, u, 1));
        CHECK(u[0] >= -2.0f && u[0] <= 2.0f);
        EXPECT(RLC_ERR_LENGTH, rlc_agent_act_continuous(agent, obs, 3, u, 2));
        u[0] = 3.0f; /* outside the box */
        EXPECT(RLC_ERR_INVALID_ACTION,
               rlc_agent_observe_continuous(agent, obs, 3, u, 1, 0.0f, obs, 3, 0, 0));
    }
}

/* One network for policy and value (`shared`): the actor's third output is
 * the value. It trains, reads back, and its checkpoint (which has no critic
 * section) continues bit for bit in another agent. */
static void shared_checks(void) {
    rlc_ppo_config c, back;
    rlc_agent *agent = NULL;
    rlc_saved_info info;
    rlc_counters counters;
    vec_env v;
    size_t len = 0;
    OK(rlc_ppo_config_default(&c));
    c.shared = 2;
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c.shared = 1; /* two outputs: one action and the value */
    refused(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c.actor.layers[c.actor.layer_count - 1].units = 3;
    OK(rlc_ppo_init(&c, 5, mem_a, sizeof mem_a, &agent));
    OK(rlc_ppo_config_of(agent, &back));
    CHECK(back.shared == 1);
    vec_reset(&v, 11);
    vec_run(&v, agent, 512, NULL);
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.updates > 0);
    OK(rlc_agent_save(agent, saved_a, sizeof saved_a, &len));
    OK(rlc_saved_inspect(saved_a, len, &info));
    CHECK(info.kind == RLC_SAVED_PPO_CHECKPOINT);
    printf("shared network: %llu updates; ", (unsigned long long)counters.updates);
    resume_checks(agent, &c, &v);
}

int main(int argc, char **argv) {
    rlc_ppo_config cfg;
    rlc_agent *agent = NULL;
    vec_env v;
    size_t size = 0, align = 0;
    unsigned long budget = 100000, done = 0, solved_at = 0;
    uint64_t seed = 1;
    int smoke = 0, arg;
    float score = 0.0f;
    double start;
    for (arg = 1; arg + 1 < argc; arg += 2) {
        if (strcmp(argv[arg], "--seed") == 0) {
            seed = strtoull(argv[arg + 1], NULL, 10);
            smoke = 1;
        } else if (strcmp(argv[arg], "--steps") == 0) {
            budget = strtoul(argv[arg + 1], NULL, 10);
            smoke = 1;
        }
    }
    config_checks();
    OK(rlc_ppo_config_default(&cfg));
    OK(rlc_ppo_mem_size(&cfg, &size, &align));
    CHECK(size <= sizeof mem_a && align == RLC_MEM_ALIGN);
    printf("PPO on CartPole-v1 in C: 64-64 tanh actor and critic, %d environments, %zu bytes of "
           "agent memory, seed %llu\n",
           ENVS, size, (unsigned long long)seed);

    start = seconds();
    heap_calls = 0;
    heap_watching = 1;
    OK(rlc_ppo_init(&cfg, seed, mem_a, sizeof mem_a, &agent));
    vec_reset(&v, seed * 7919u + 1u);
    while (done < budget && solved_at == 0) {
        unsigned long chunk = budget - done < EVAL_EVERY ? budget - done : EVAL_EVERY;
        vec_run(&v, agent, chunk, NULL);
        done += chunk;
        score = evaluate(agent);
        printf("  %6lu steps: greedy mean return %.1f\n", done, (double)score);
        if (score >= 475.0f) {
            solved_at = done;
        }
    }
    printf("%s after %lu steps, %.2f s of wall time\n", solved_at ? "solved" : "NOT solved", done,
           seconds() - start);
    CHECK(smoke || solved_at > 0);
    policy_checks(agent);
    resume_checks(agent, &cfg, &v);
    refusal_checks(agent);
    gaussian_checks(RLC_PPO_GAUSSIAN, 0);
    gaussian_checks(RLC_PPO_SQUASHED_GAUSSIAN, 0);
    gaussian_checks(RLC_PPO_GAUSSIAN, 1);
    gaussian_checks(RLC_PPO_SQUASHED_GAUSSIAN, 1);
    shared_checks();
    heap_watching = 0;
    if (heap_hooks_active()) {
        printf("allocator calls by the library from init to the end: %lu\n", heap_calls);
        CHECK(heap_calls == 0);
    }
    return checks_finish();
}
