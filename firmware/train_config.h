/* The on-device DQN's configuration, shared by train.c (which learns with
 * it) and bench.c (which counts the instructions of one of its updates). */
#ifndef FIRMWARE_TRAIN_CONFIG_H
#define FIRMWARE_TRAIN_CONFIG_H

#include "rlcore.h"
#include "util.h"

/* Hyperparameters, tuned on the host build of this file (each may be
 * overridden with -D for such a sweep). */
#ifndef HIDDEN
#define HIDDEN 32u
#endif
#ifndef REPLAY_CAPACITY
#define REPLAY_CAPACITY 2000u
#endif
#ifndef BATCH_SIZE
#define BATCH_SIZE 32u
#endif
#ifndef GAMMA
#define GAMMA 0.995f
#endif
#ifndef LEARNING_RATE
#define LEARNING_RATE 2e-3f
#endif
#ifndef LEARNING_RATE_END
#define LEARNING_RATE_END 1e-5f
#endif
#ifndef LEARNING_RATE_STEPS
#define LEARNING_RATE_STEPS 60000u
#endif
#ifndef EPSILON_STEPS
#define EPSILON_STEPS 6000u
#endif
#ifndef EPSILON_END
#define EPSILON_END 0.0f
#endif
#ifndef LEARNING_STARTS
#define LEARNING_STARTS 500u
#endif
#ifndef TRAIN_EVERY
#define TRAIN_EVERY 4u
#endif
#ifndef TARGET_UPDATE_EVERY
#define TARGET_UPDATE_EVERY 200u
#endif
#ifndef TAU_X1000
#define TAU_X1000 0
#endif
#ifndef MAX_GRAD_NORM
#define MAX_GRAD_NORM 10.0f
#endif
/* 1: proportional prioritised replay with the library's defaults (alpha
 * 0.6, beta 0.4 -> 1 over 100,000 steps), which adds a sum tree of 8 bytes
 * a replay slot. */
#ifndef PRIORITIZED
#define PRIORITIZED 0u
#endif
/* The agent's memory, a static array: enough for this configuration on the
 * M4F (rlc_dqn_mem_size says 155,220 bytes, 171,476 with prioritised
 * replay; checked before init). */
#ifndef AGENT_BYTES
#if PRIORITIZED
#define AGENT_BYTES (168u * 1024u)
#else
#define AGENT_BYTES (156u * 1024u)
#endif
#endif
#ifndef AGENT_SEED
#define AGENT_SEED 11u
#endif
#ifndef ENV_SEED
#define ENV_SEED 12u
#endif
static void train_configure(rlc_dqn_config *cfg) {
    unsigned i;
    require_ok(rlc_dqn_config_default(cfg), "rlc_dqn_config_default");
    cfg->network.inputs = 4;
    cfg->network.layer_count = 3;
    for (i = 0; i < 3; ++i) {
        cfg->network.layers[i].units = i < 2 ? HIDDEN : 2u;
        cfg->network.layers[i].activation = i < 2 ? RLC_ACTIVATION_RELU : RLC_ACTIVATION_LINEAR;
        cfg->network.layers[i].init = i < 2 ? RLC_INIT_HE_UNIFORM : RLC_INIT_XAVIER_UNIFORM;
        cfg->network.layers[i].dropout = 0.0f;
    }
    cfg->replay_capacity = REPLAY_CAPACITY;
    cfg->batch_size = BATCH_SIZE;
    cfg->gamma = GAMMA;
    cfg->optimizer.kind = RLC_OPTIMIZER_ADAM;
    cfg->learning_rate.kind = LEARNING_RATE_STEPS > 0 ? RLC_SCHEDULE_LINEAR : RLC_SCHEDULE_CONSTANT;
    cfg->learning_rate.clock = RLC_CLOCK_STEPS;
    cfg->learning_rate.start = LEARNING_RATE;
    cfg->learning_rate.end = LEARNING_RATE_END;
    cfg->learning_rate.steps = LEARNING_RATE_STEPS;
    cfg->epsilon.kind = RLC_SCHEDULE_LINEAR;
    cfg->epsilon.clock = RLC_CLOCK_STEPS;
    cfg->epsilon.start = 1.0f;
    cfg->epsilon.end = EPSILON_END;
    cfg->epsilon.steps = EPSILON_STEPS;
    cfg->learning_starts = LEARNING_STARTS;
    cfg->train_every = TRAIN_EVERY;
    cfg->gradient_steps = 1;
#if TAU_X1000 > 0
    cfg->target_update = RLC_TARGET_UPDATE_POLYAK;
    cfg->tau = (float)TAU_X1000 / 1000.0f;
#else
    cfg->target_update = RLC_TARGET_UPDATE_HARD;
#endif
    cfg->target_update_every = TARGET_UPDATE_EVERY;
    cfg->loss = RLC_LOSS_HUBER;
    cfg->huber_delta = 1.0f;
    cfg->max_grad_norm = MAX_GRAD_NORM;
    cfg->double_dqn = 1;
    cfg->seed_blended_target = 0;
    cfg->prioritized = PRIORITIZED;
}

#endif
