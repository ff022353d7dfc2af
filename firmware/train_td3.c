/* On-device learning with continuous actions: TD3 (through the C API)
 * trains on a float Pendulum (Gymnasium's Pendulum-v1 dynamics, 200-step
 * episodes) from scratch, its agent in one static array; nothing
 * allocates.
 *
 * As train.c, the same file is built for the host (board_host.c), whose
 * run is the reference: the firmware must print the same "digest" line
 * (every episode's return, the final policy's bytes), which holds only if
 * the library computes the same bits on both machines through thousands
 * of actor and twin-critic updates. The learning figure (the last episodes'
 * mean return against the first's) is printed, not required: the budget
 * is sized for QEMU's run time, not for a solved Pendulum. */
#include <string.h>

#include "board.h"
#include "portable_math.h"
#include "rlcore.h"
#include "test_rng.h"
#include "util.h"

#define EPISODES 20
#define EPISODE_STEPS 200
#define HIDDEN 32
#define REPLAY_CAPACITY 1000
#define BATCH_SIZE 16
#define AGENT_SEED 7u
#define ENV_SEED 11u
#define AGENT_BYTES (155 * 1024)

static uint64_t agent_mem[AGENT_BYTES / 8];
static uint8_t policy_bytes[8192];

/* Pendulum-v1 in float: g = 10, m = l = 1, dt = 0.05, |u| <= 2, |thdot| <= 8. */
typedef struct {
    float th, thdot;
} pendulum;

static const float PI_F = 3.14159265358979f;

static float angle_normalize(float x) {
    /* ((x + pi) mod 2pi) - pi, for the angles a 200-step episode reaches. */
    while (x > PI_F) {
        x -= 2.0f * PI_F;
    }
    while (x < -PI_F) {
        x += 2.0f * PI_F;
    }
    return x;
}

static void pendulum_obs(const pendulum *p, float obs[3]) {
    obs[0] = pm_cosf(p->th);
    obs[1] = pm_sinf(p->th);
    obs[2] = p->thdot;
}

static float pendulum_step(pendulum *p, float u) {
    const float g = 10.0f, dt = 0.05f;
    float th = angle_normalize(p->th), cost, thdot;
    u = u > 2.0f ? 2.0f : (u < -2.0f ? -2.0f : u);
    cost = th * th + 0.1f * p->thdot * p->thdot + 0.001f * u * u;
    thdot = p->thdot + (3.0f * g / 2.0f * pm_sinf(p->th) + 3.0f * u) * dt;
    thdot = thdot > 8.0f ? 8.0f : (thdot < -8.0f ? -8.0f : thdot);
    p->th = p->th + thdot * dt;
    p->thdot = thdot;
    return -cost;
}

static void configure(rlc_td3_config *c) {
    rlc_td3_config_default(c);
    c->actor.inputs = 3;
    c->actor.layer_count = 3;
    c->actor.layers[0].units = HIDDEN;
    c->actor.layers[1].units = HIDDEN;
    c->actor.layers[2].units = 1;
    c->critic.form = RLC_CRITIC_CONCAT;
    c->critic.state_dim = 3;
    c->critic.trunk.inputs = 4;
    c->critic.trunk.layer_count = 3;
    c->critic.trunk.layers[0].units = HIDDEN;
    c->critic.trunk.layers[1].units = HIDDEN;
    c->critic.trunk.layers[2].units = 1;
    c->action_bounds.dims = 1;
    c->action_bounds.low[0] = -2.0f;
    c->action_bounds.high[0] = 2.0f;
    c->replay_capacity = REPLAY_CAPACITY;
    c->batch_size = BATCH_SIZE;
    c->learning_starts = 200;
    c->random_steps = 200;
}

int main(void) {
    rlc_td3_config cfg;
    rlc_agent *agent = 0;
    rlc_counters counters;
    size_t size = 0, align = 0, policy_len = 0;
    test_rng rng = {ENV_SEED};
    float first = 0.0f, last = 0.0f;
    uint32_t returns_crc = 0;
    uint64_t start = board_instructions();
    int episode;

    configure(&cfg);
    require_ok(rlc_td3_mem_size(&cfg, &size, &align), "rlc_td3_mem_size");
    print_str("TD3 on Pendulum (float, 200 steps): actor 3-");
    print_u64(HIDDEN);
    print_str("-");
    print_u64(HIDDEN);
    print_str("-1, twin critics 4-");
    print_u64(HIDDEN);
    print_str("-");
    print_u64(HIDDEN);
    print_str("-1, replay ");
    print_u64(REPLAY_CAPACITY);
    print_str(", batch ");
    print_u64(BATCH_SIZE);
    print_str(", ");
    if (!agent_memory_fits(size, sizeof agent_mem)) {
        return 1;
    }
    require_ok(rlc_td3_init(&cfg, AGENT_SEED, agent_mem, sizeof agent_mem, &agent), "rlc_td3_init");

    for (episode = 0; episode < EPISODES; ++episode) {
        pendulum env;
        float obs[3], next[3], episode_return = 0.0f;
        int t;
        env.th = test_rng_uniform(&rng, -PI_F, PI_F);
        env.thdot = test_rng_uniform(&rng, -1.0f, 1.0f);
        pendulum_obs(&env, obs);
        for (t = 0; t < EPISODE_STEPS; ++t) {
            float action[1], reward, loss = 0.0f;
            uint32_t updates = 0;
            require_ok(rlc_agent_act_continuous(agent, obs, 3, action, 1), "rlc_agent_act_continuous");
            reward = pendulum_step(&env, action[0]);
            pendulum_obs(&env, next);
            require_ok(rlc_agent_observe_continuous(agent, obs, 3, action, 1, reward, next, 3, 0,
                                       (uint32_t)(t + 1 == EPISODE_STEPS)),
                       "rlc_agent_observe_continuous");
            require_ok(rlc_agent_train_when_due(agent, &updates, &loss), "rlc_agent_train_when_due");
            episode_return += reward;
            memcpy(obs, next, sizeof obs);
        }
        {
            uint32_t bits = float_bits(episode_return);
            returns_crc = crc32_update(returns_crc, &bits, sizeof bits);
        }
        if (episode < 5) {
            first += episode_return / 5.0f;
        }
        if (episode >= EPISODES - 5) {
            last += episode_return / 5.0f;
        }
        if ((episode + 1) % 5 == 0) {
            print_str("episode ");
            print_u64((uint64_t)episode + 1);
            print_str(": return ");
            print_fixed(episode_return, 1);
            print_nl();
        }
    }
    require_ok(rlc_agent_counters(agent, &counters), "rlc_agent_counters");
    require_ok(rlc_agent_save_policy(agent, policy_bytes, sizeof policy_bytes, &policy_len),
               "rlc_agent_save_policy");
    print_str("mean return of episodes 1-5 ");
    print_fixed(first, 1);
    print_str(", of episodes 16-20 ");
    print_fixed(last, 1);
    print_nl();
    /* Exact under QEMU's -icount shift=0, as run-tests runs this image. */
    if (board_counts_instructions() && counters.steps > 0) {
        print_str("instructions per environment step, acting and training included: ");
        print_u64((board_instructions() - start) / counters.steps);
        print_nl();
    }
    print_training_digest(counters.episodes, counters.steps, counters.updates, returns_crc, policy_bytes,
                          policy_len);
    return report_stack() ? 0 : 1;
}
