/* The C API of the SARSA agent (rlc_sarsa_*) and of the random agents
 * (rlc_random_discrete_*, rlc_random_continuous_*): every status they can
 * return, provoked through each entry point that returns it, with outputs
 * checked untouched on failure; invalid configurations; checkpoints saved
 * mid-episode and resumed bit for bit; saved bytes truncated, bit-flipped,
 * of another version, of another shape and of another kind. The allocator
 * is watched throughout (in the build with heap hooks). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "heap_hooks.h"
#include "rlcore.h"
#include "test_util.h"

#define MEM_WORDS (1u << 16) /* 512 KiB per buffer */

static uint64_t mem_a[MEM_WORDS], mem_b[MEM_WORDS], mem_c[MEM_WORDS];
static uint8_t bytes_a[1u << 19], bytes_b[1u << 19];
static float weights_a[1u << 16], weights_b[1u << 16];

/* Offsets in a checkpoint of the MountainCar tile preset (2 dimensions;
 * the layout in docs/c-api.md). */
#define AT_FEATURE_KIND 32
#define AT_TILINGS 60
#define AT_FIRST_WEIGHT 88

static rlc_sarsa_config tiles_preset(void) {
    rlc_sarsa_config c;
    rlc_sarsa_config_preset(RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES, &c);
    return c;
}

/* SARSA(lambda) with tiles and exploration: traces, the pending A' and the
 * generator all matter for resumption. */
static rlc_sarsa_config tiles_lambda(void) {
    rlc_sarsa_config c = tiles_preset();
    c.lambda = 0.8f;
    c.epsilon.kind = RLC_SCHEDULE_EXPONENTIAL;
    c.epsilon.start = 0.5f;
    c.epsilon.decay = 0.9f;
    c.epsilon.end = 0.05f;
    return c;
}

/* A deterministic walk over the MountainCar box. */
static void obs_at(unsigned i, float obs[2]) {
    obs[0] = -1.0f + (float)(i % 17) * 0.09f;
    obs[1] = ((float)(i % 5) - 2.0f) * 0.03f;
}

/* `steps` transitions of the walk from step `start`, in episodes of 17
 * steps (terminated and truncated in turn); with `trace`, the actions are
 * stored. */
static void run(rlc_agent *agent, unsigned start, unsigned steps, uint32_t *trace) {
    unsigned i;
    for (i = start; i < start + steps; ++i) {
        float obs[2], next[2];
        uint32_t action = 99, end = i % 17 == 16;
        obs_at(i, obs);
        obs_at(i + 1, next);
        OK(rlc_agent_act_discrete(agent, obs, 2, &action));
        OK(rlc_agent_observe_discrete(agent, obs, 2, action, action == 2 ? -0.5f : -1.0f, next, 2,
                             end && i % 2 == 0, end && i % 2 == 1));
        if (trace != NULL) {
            trace[i - start] = action;
        }
    }
}

/* A SARSA config that fails mem_size and init with `want`, init leaving
 * *out untouched and the memory without an agent. */
static void refused_sarsa_config(const rlc_sarsa_config *c, rlc_status want, int line) {
    size_t size = 7, align = 7;
    rlc_agent *out = (rlc_agent *)offset_ptr(NULL, 0x40);
    rlc_counters counters;
    check_status(rlc_sarsa_mem_size(c, &size, &align), want, "rlc_sarsa_mem_size", __FILE__,
                 line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_sarsa_init(c, 1, mem_c, sizeof mem_c, &out), want, "rlc_sarsa_init",
                 __FILE__, line);
    check_true(out == (rlc_agent *)offset_ptr(NULL, 0x40), "init output untouched", __FILE__,
               line);
    check_status(rlc_agent_counters((rlc_agent *)mem_c, &counters), RLC_ERR_NOT_INITIALIZED,
                 "counters after failed init", __FILE__, line);
}

static void sarsa_configs(void) {
    rlc_sarsa_config c, tiles = tiles_preset(), rbf, got;
    rlc_agent *agent = NULL;
    size_t size = 0, align = 0;
    uint32_t preset;
    unsigned char raw[sizeof(rlc_sarsa_config) + 8];

    /* Defaults and presets. */
    EXPECT(RLC_ERR_NULL, rlc_sarsa_config_default(NULL));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_config_preset(RLC_SARSA_PRESET_CARTPOLE_TILES, NULL));
    OK(rlc_sarsa_config_default(&rbf));
    OK(rlc_sarsa_config_preset(RLC_SARSA_PRESET_SEED_MOUNTAIN_CAR, &c));
    CHECK(memcmp(&c, &rbf, sizeof c) == 0); /* the default is the seed's MountainCar row */
    CHECK(rbf.features.kind == RLC_FEATURES_RBF && rbf.features.dims == 2);
    CHECK(rbf.features.rbf_per_dim == 6 && rbf.features.rbf_variance == 0.0f);
    CHECK(rbf.actions == 3 && rbf.gamma == 1.0f && rbf.lambda == 0.0f);
    CHECK(rbf.alpha.start == 0.05f && rbf.epsilon.kind == RLC_SCHEDULE_EXPONENTIAL);
    CHECK(rbf.epsilon.start == 1.0f && rbf.epsilon.decay == 0.995f && rbf.epsilon.end == 0.1f);
    CHECK(rbf.epsilon.clock == RLC_CLOCK_EPISODES && rbf.alpha.clock == RLC_CLOCK_EPISODES);
    OK(rlc_sarsa_config_preset(RLC_SARSA_PRESET_SEED_CARTPOLE, &c));
    CHECK(c.features.dims == 4 && c.actions == 2 && c.features.high[3] == 3.5f);
    OK(rlc_sarsa_config_preset(RLC_SARSA_PRESET_CARTPOLE_TILES, &c));
    CHECK(c.features.kind == RLC_FEATURES_TILES && c.features.tilings == 16);
    CHECK(c.features.tiles_per_dim == 4 && c.lambda == 0.8f && c.traces == RLC_TRACES_REPLACING);
    CHECK(c.gamma == 0.99f && c.alpha.start == 0.7f && c.epsilon.start == 0.03f);
    for (preset = 0; preset <= RLC_SARSA_PRESET_CARTPOLE_TILES; ++preset) {
        OK(rlc_sarsa_config_preset(preset, &c));
        OK(rlc_sarsa_mem_size(&c, &size, &align));
        CHECK(align == RLC_MEM_ALIGN && size > 0 && size <= sizeof mem_a);
        OK(rlc_sarsa_init(&c, 3, mem_a, sizeof mem_a, &agent));
        OK(rlc_sarsa_config_of(agent, &got));
        CHECK(memcmp(&got, &c, sizeof c) == 0); /* the config round-trips exactly */
    }
    memset(&c, 0x5a, sizeof c);
    EXPECT(RLC_ERR_UNKNOWN_CODE, rlc_sarsa_config_preset(4, &c));
    EXPECT(RLC_ERR_UNKNOWN_CODE, rlc_sarsa_config_preset(UINT32_MAX, &c));
    CHECK(c.actions == 0x5a5a5a5au); /* untouched */

    /* Sizes: the tile preset is 3 actions x 8 tilings x 9 x 9 tiles of
     * weights plus a header; RBF adds two feature vectors. */
    OK(rlc_sarsa_mem_size(&tiles, &size, &align));
    CHECK(size >= 1944 * sizeof(float) && size < 1944 * sizeof(float) + 4096);
    EXPECT(RLC_ERR_NULL, rlc_sarsa_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_mem_size(&tiles, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_mem_size(&tiles, &size, NULL));
    memcpy(raw + 1, &tiles, sizeof tiles);
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_sarsa_mem_size((const rlc_sarsa_config *)offset_ptr(raw, 1), &size, &align));
    EXPECT(RLC_ERR_MISALIGNED, rlc_sarsa_mem_size(&tiles, (size_t *)offset_ptr(&size, 1), &align));
    {
        size_t traced = 0;
        c = tiles, c.lambda = 0.5f;
        OK(rlc_sarsa_mem_size(&c, &traced, &align));
        CHECK(traced == size + 1944 * sizeof(float)); /* traces: one float per weight */
    }
    /* A failed re-init over a live agent leaves no agent behind. */
    OK(rlc_sarsa_init(&tiles, 1, mem_c, sizeof mem_c, &agent));

    /* Unknown codes. */
    c = tiles, c.features.kind = 2;
    refused_sarsa_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = tiles, c.traces = 2;
    refused_sarsa_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = tiles, c.alpha.kind = 3;
    refused_sarsa_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = tiles, c.epsilon.clock = 2;
    refused_sarsa_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);

    /* Tile coding out of its domain. */
    c = tiles, c.features.tilings = 0;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* zero tilings */
    c = tiles, c.features.tilings = RLC_MAX_TILINGS + 1;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.tiles_per_dim = 0;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.tiles_per_dim = 5000; /* 8 x 5001^2 tiles: hash them */
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c.features.tile_table = 4096; /* hashed, the same tiles are fine */
    OK(rlc_sarsa_mem_size(&c, &size, &align));
    c.features.tile_table = (1u << 24) + 1;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    /* RBF out of its domain. */
    c = rbf, c.features.rbf_per_dim = 1;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* RBF order 1 */
    c = rbf, c.features.rbf_per_dim = 0;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = rbf, c.features.rbf_per_dim = RLC_MAX_RBF_PER_DIM + 1;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = rbf, c.features.rbf_variance = -0.1f;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = rbf, c.features.rbf_variance = (float)NAN;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = rbf, c.features.rbf_variance = (float)INFINITY;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = rbf, c.features.rbf_variance = 0.05f;
    OK(rlc_sarsa_mem_size(&c, &size, &align));
    /* The box. */
    c = tiles, c.features.dims = 0;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.dims = RLC_MAX_OBS_DIMS + 1;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.low[1] = c.features.high[1];
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.low[0] = 1.0f;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.low[0] = (float)NAN;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.high[1] = (float)INFINITY;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.low[0] = -3.0e38f, c.features.high[0] = 3.0e38f; /* width overflows */
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.features.low[5] = (float)NAN; /* past dims: ignored */
    OK(rlc_sarsa_mem_size(&c, &size, &align));
    /* The agent's values. */
    c = tiles, c.actions = 0;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.actions = 65537;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.gamma = (float)NAN;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.gamma = 1.5f;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.lambda = -0.1f;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = rbf, c.lambda = 0.5f, c.traces = RLC_TRACES_REPLACING;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* replacing needs tiles */
    c = tiles, c.alpha.start = 1.5f;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.alpha.start = (float)NAN;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.epsilon.start = -0.1f;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = rbf, c.epsilon.decay = 0.0f;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.alpha.clock = RLC_CLOCK_STEPS; /* SARSA's schedules count episodes */
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = tiles, c.epsilon.clock = RLC_CLOCK_STEPS;
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    /* 8^8 = 2^24 RBF features x 64 actions: above the memory limit. */
    c = rbf, c.features.dims = 8, c.features.rbf_per_dim = 8, c.actions = 64;
    {
        unsigned j;
        for (j = 0; j < 8; ++j) {
            c.features.low[j] = 0.0f, c.features.high[j] = 1.0f;
        }
    }
    refused_sarsa_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
}

static void sarsa_agents(void) {
    rlc_sarsa_config c = tiles_preset();
    rlc_agent *agent = NULL, *untouched = (rlc_agent *)offset_ptr(NULL, 0x80);
    rlc_counters counters, before;
    size_t size = 0, align = 0, count = 0;
    float obs[2] = {-0.5f, 0.01f}, next[2] = {-0.49f, 0.02f}, bad[2], q[3], q2[3];
    float alpha = -1.0f, eps = -1.0f, loss = -1.0f;
    uint32_t action = 99, updates = 99;
    unsigned char raw[64];
    int i;

    OK(rlc_sarsa_mem_size(&c, &size, &align));
    /* init: every pointer, the size, the alignment. */
    EXPECT(RLC_ERR_NULL, rlc_sarsa_init(NULL, 1, mem_a, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_init(&c, 1, NULL, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_init(&c, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_sarsa_init(&c, 1, offset_ptr(mem_a, 4), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_sarsa_init(&c, 1, mem_a, size - 1, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_sarsa_init(&c, 1, mem_a, 0, &untouched));
    CHECK(untouched == (rlc_agent *)offset_ptr(NULL, 0x80));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_act_discrete((rlc_agent *)mem_a, obs, 2, &action));
    OK(rlc_sarsa_init(&c, 1, mem_a, size, &agent));
    CHECK((void *)agent == (void *)mem_a);
    /* The checkpoint's size, from the layout in docs/c-api.md: header and
     * CRC, 4 section headers, features (d = 2), weights, no traces, state. */
    OK(rlc_agent_saved_size(agent, &count));
    CHECK(count == 24 + 4 + 4 * 8 + (28 + 8 * 2) + (4 + 4 * 1944) + 4 + (56 + 4 * 2));

    /* act, act_greedy, q_values: pointers, lengths, non-finite values. */
    OK(rlc_agent_act_discrete(agent, obs, 2, &action));
    CHECK(action < 3);
    OK(rlc_agent_act_greedy_discrete(agent, obs, 2, &action));
    CHECK(action == 0); /* zero weights: the lowest tied action */
    OK(rlc_agent_q_values(agent, obs, 2, q, 3));
    CHECK(q[0] == 0.0f && q[1] == 0.0f && q[2] == 0.0f);
    action = 99;
    q2[0] = q2[1] = q2[2] = 42.0f;
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(NULL, obs, 2, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(agent, NULL, 2, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(agent, obs, 2, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_greedy_discrete(NULL, obs, 2, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_greedy_discrete(agent, NULL, 2, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_greedy_discrete(agent, obs, 2, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_q_values(NULL, obs, 2, q2, 3));
    EXPECT(RLC_ERR_NULL, rlc_agent_q_values(agent, NULL, 2, q2, 3));
    EXPECT(RLC_ERR_NULL, rlc_agent_q_values(agent, obs, 2, NULL, 3));
    EXPECT(RLC_ERR_MISALIGNED, rlc_agent_act_discrete((rlc_agent *)offset_ptr(mem_a, 2), obs, 2, &action));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_agent_act_discrete(agent, (const float *)offset_ptr(raw, 1), 2, &action));
    EXPECT(RLC_ERR_MISALIGNED, rlc_agent_act_discrete(agent, obs, 2, (uint32_t *)offset_ptr(raw, 3)));
    EXPECT(RLC_ERR_MISALIGNED, rlc_agent_q_values(agent, obs, 2, (float *)offset_ptr(raw, 2), 3));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_discrete(agent, obs, 1, &action));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_greedy_discrete(agent, obs, 3, &action));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_discrete(agent, obs, SIZE_MAX, &action));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_q_values(agent, obs, 2, q2, 2));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_q_values(agent, obs, 2, q2, 4));
    memcpy(bad, obs, sizeof bad);
    bad[1] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_discrete(agent, bad, 2, &action));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_q_values(agent, bad, 2, q2, 3));
    bad[1] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_greedy_discrete(agent, bad, 2, &action));
    bad[1] = -(float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_discrete(agent, bad, 2, &action));
    CHECK(action == 99 && q2[0] == 42.0f && q2[1] == 42.0f && q2[2] == 42.0f);
    /* Outside the box is fine (clipped to it). */
    bad[0] = 100.0f, bad[1] = -100.0f;
    OK(rlc_agent_act_greedy_discrete(agent, bad, 2, &action));

    /* observe: every refusal changes nothing. */
    OK(rlc_agent_counters(agent, &before));
    EXPECT(RLC_ERR_INVALID_ACTION, rlc_agent_observe_discrete(agent, obs, 2, 3, -1.0f, next, 2, 0, 0));
    EXPECT(RLC_ERR_INVALID_ACTION,
           rlc_agent_observe_discrete(agent, obs, 2, UINT32_MAX, -1.0f, next, 2, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 2, 1, (float)NAN, next, 2, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           rlc_agent_observe_discrete(agent, obs, 2, 1, (float)INFINITY, next, 2, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           rlc_agent_observe_discrete(agent, obs, 2, 1, -(float)INFINITY, next, 2, 1, 0));
    bad[0] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, bad, 2, 1, -1.0f, next, 2, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 2, 1, -1.0f, bad, 2, 0, 0));
    bad[0] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 2, 1, -1.0f, bad, 2, 1, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT, rlc_agent_observe_discrete(agent, obs, 2, 1, -1.0f, next, 2, 2, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT,
           rlc_agent_observe_discrete(agent, obs, 2, 1, -1.0f, next, 2, 0, UINT32_MAX));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_observe_discrete(agent, obs, 1, 1, -1.0f, next, 2, 0, 0));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_observe_discrete(agent, obs, 2, 1, -1.0f, next, 3, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(NULL, obs, 2, 1, -1.0f, next, 2, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(agent, NULL, 2, 1, -1.0f, next, 2, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(agent, obs, 2, 1, -1.0f, NULL, 2, 0, 0));
    EXPECT(RLC_ERR_MISALIGNED, rlc_agent_observe_discrete(agent, obs, 2, 1, -1.0f,
                                                 (const float *)offset_ptr(raw, 1), 2, 0, 0));
    OK(rlc_agent_counters(agent, &counters));
    CHECK(memcmp(&counters, &before, sizeof counters) == 0 && counters.steps == 0);
    OK(rlc_agent_q_values(agent, obs, 2, q, 3));
    CHECK(q[0] == 0.0f && q[1] == 0.0f && q[2] == 0.0f);
    EXPECT(RLC_ERR_NULL, rlc_agent_counters(agent, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_counters(NULL, &counters));

    /* One terminal update with alpha 0.5: q(obs, 2) moves by 0.5 * delta. */
    OK(rlc_agent_observe_discrete(agent, obs, 2, 2, -8.0f, next, 2, 1, 0));
    OK(rlc_agent_q_values(agent, obs, 2, q, 3));
    CHECK(q[0] == 0.0f && q[1] == 0.0f && q[2] == -4.0f);
    /* A non-terminal one: A' is chosen at next, and act on next returns it. */
    OK(rlc_agent_observe_discrete(agent, next, 2, 2, -1.0f, obs, 2, 0, 0));
    for (i = 0; i < 5; ++i) {
        uint32_t again = 98;
        OK(rlc_agent_act_discrete(agent, obs, 2, &action));
        OK(rlc_agent_act_discrete(agent, obs, 2, &again));
        CHECK(action == again && action < 2); /* greedy at obs: not action 2 */
    }
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.steps == 2 && counters.updates == 2 && counters.episodes == 1);

    /* train_when_due: nothing is ever due. */
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(NULL, &updates, &loss));
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(agent, NULL, &loss));
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(agent, &updates, NULL));
    CHECK(updates == 99 && loss == -1.0f);
    OK(rlc_agent_train_when_due(agent, &updates, &loss));
    CHECK(updates == 0 && loss == 0.0f);
    EXPECT(RLC_ERR_NULL, rlc_agent_end_episode(NULL));
    OK(rlc_agent_end_episode(agent));
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.episodes == 2);
    OK(rlc_sarsa_alpha(agent, &alpha));
    OK(rlc_agent_epsilon(agent, &eps));
    CHECK(alpha == 0.5f && eps == 0.0f);
    EXPECT(RLC_ERR_NULL, rlc_sarsa_alpha(agent, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_epsilon(agent, NULL));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_alpha(NULL, &alpha));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_config_of(agent, NULL));

    /* Weights: action by action, 8 of action 2 moved by -8 * 0.5 / 8. */
    OK(rlc_sarsa_weight_count(agent, &count));
    CHECK(count == 1944);
    EXPECT(RLC_ERR_NULL, rlc_sarsa_weight_count(agent, NULL));
    weights_a[0] = 42.0f;
    EXPECT(RLC_ERR_LENGTH, rlc_sarsa_weights(agent, weights_a, count - 1));
    EXPECT(RLC_ERR_LENGTH, rlc_sarsa_weights(agent, weights_a, count + 1));
    EXPECT(RLC_ERR_NULL, rlc_sarsa_weights(agent, NULL, count));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_sarsa_weights(agent, (float *)offset_ptr(weights_a, 2), count));
    CHECK(weights_a[0] == 42.0f);
    OK(rlc_sarsa_weights(agent, weights_a, count));
    {
        size_t j, moved = 0, in_action_2 = 0;
        for (j = 0; j < count; ++j) {
            if (weights_a[j] != 0.0f) {
                moved += 1;
                in_action_2 += j >= 2 * 648;
            }
        }
        CHECK(moved >= 8 && in_action_2 >= 8);
    }

    /* Schedules move per episode (the seed's epsilon: 0.995 per episode). */
    {
        rlc_sarsa_config seed_cfg;
        rlc_agent *seed_agent = NULL;
        OK(rlc_sarsa_config_default(&seed_cfg));
        OK(rlc_sarsa_init(&seed_cfg, 2, mem_b, sizeof mem_b, &seed_agent));
        OK(rlc_agent_epsilon(seed_agent, &eps));
        CHECK(eps == 1.0f);
        OK(rlc_agent_end_episode(seed_agent));
        OK(rlc_agent_epsilon(seed_agent, &eps));
        CHECK(fabsf(eps - 0.995f) < 1e-6f);
        /* RBF features: the verbs work the same way. */
        OK(rlc_agent_act_discrete(seed_agent, obs, 2, &action));
        OK(rlc_agent_observe_discrete(seed_agent, obs, 2, action, -1.0f, next, 2, 0, 0));
        OK(rlc_agent_q_values(seed_agent, obs, 2, q, 3));
        CHECK(q[action] < 0.0f && isfinite(q[action]));
    }

    /* One handle for every kind: the verbs take any agent; a verb the kind
     * lacks is refused with RLC_ERR_UNSUPPORTED, a kind's own entry point
     * on another kind, and an agent as a network, with
     * RLC_ERR_NOT_INITIALIZED. */
    {
        rlc_random_discrete_config rc;
        rlc_sarsa_config got;
        rlc_agent *r = NULL;
        uint32_t kind = 0, space = 9;
        size_t obs_len = 9, n_actions = 0, count = 0, bytes = 0;
        float alpha = 0.0f;
        rc.actions = 3;
        OK(rlc_random_discrete_init(&rc, 1, mem_b, sizeof mem_b, &r));
        OK(rlc_agent_kind(r, &kind));
        CHECK(kind == RLC_AGENT_RANDOM_DISCRETE);
        OK(rlc_agent_kind(agent, &kind));
        CHECK(kind == RLC_AGENT_SARSA);
        OK(rlc_agent_spaces(r, &obs_len, &space, &n_actions));
        CHECK(obs_len == 0 && space == RLC_ACTIONS_DISCRETE && n_actions == 3);
        OK(rlc_agent_spaces(agent, &obs_len, &space, &n_actions));
        CHECK(obs_len == 2 && space == RLC_ACTIONS_DISCRETE && n_actions == 3);
        OK(rlc_agent_act_discrete(r, obs, 2, &action));
        CHECK(action < 3);
        EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_act_continuous(r, obs, 2, q, 1));
        EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_act_greedy_continuous(agent, obs, 2, q, 1));
        EXPECT(RLC_ERR_UNSUPPORTED,
               rlc_agent_observe_continuous(agent, obs, 2, q, 1, -1.0f, next, 2, 0, 0));
        EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_q_values(r, obs, 2, q, 3));
        EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_epsilon(r, &alpha));
        EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_saved_size(r, &bytes));
        EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_policy_saved_size(agent, &bytes));
        EXPECT(RLC_ERR_UNSUPPORTED, rlc_agent_policy_saved_size(r, &bytes));
        EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_sarsa_weight_count(r, &count));
        EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_sarsa_alpha(r, &alpha));
        EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_sarsa_config_of(r, &got));
        EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_mlp_act((rlc_mlp *)agent, obs, 2, &action));
    }
    memcpy(mem_b, mem_a, size);
    EXPECT(RLC_ERR_MOVED, rlc_agent_act_discrete((rlc_agent *)mem_b, obs, 2, &action));
    EXPECT(RLC_ERR_MOVED, rlc_agent_observe_discrete((rlc_agent *)mem_b, obs, 2, 0, -1.0f, next, 2, 0, 0));
    EXPECT(RLC_ERR_MOVED, rlc_agent_save((rlc_agent *)mem_b, bytes_a, sizeof bytes_a, &count));
    memset(mem_b, 0, sizeof mem_b);
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_end_episode((rlc_agent *)mem_b));
}

/* A TD error that overflows is refused with RLC_ERR_DIVERGED, the agent
 * unchanged: alpha = 1 puts q(A, 0) = 3e38 (each of 8 tiles 3e38/8), then a
 * non-terminal transition into A with reward 3e38 has R + q(A, A') = inf. */
static void divergence(void) {
    rlc_sarsa_config c = tiles_preset();
    rlc_agent *agent = NULL;
    float a[2] = {-0.5f, 0.0f}, b[2] = {0.2f, 0.03f}, q[3];
    size_t count = 0, len = 0, len2 = 0;
    rlc_counters counters;

    c.alpha.start = 1.0f;
    OK(rlc_sarsa_init(&c, 4, mem_a, sizeof mem_a, &agent));
    OK(rlc_agent_observe_discrete(agent, a, 2, 0, 3.0e38f, b, 2, 1, 0));
    OK(rlc_agent_q_values(agent, a, 2, q, 3));
    CHECK(q[0] > 2.9e38f && isfinite(q[0]));
    OK(rlc_sarsa_weight_count(agent, &count));
    OK(rlc_sarsa_weights(agent, weights_a, count));
    OK(rlc_agent_saved_size(agent, &len));
    OK(rlc_agent_save(agent, bytes_a, sizeof bytes_a, &len));
    EXPECT(RLC_ERR_DIVERGED, rlc_agent_observe_discrete(agent, b, 2, 1, 3.0e38f, a, 2, 0, 0));
    OK(rlc_sarsa_weights(agent, weights_b, count));
    CHECK(memcmp(weights_a, weights_b, count * sizeof(float)) == 0);
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.updates == 1 && counters.steps == 1);
    /* Every byte of the checkpoint (weights, counters, generator). */
    OK(rlc_agent_save(agent, bytes_b, sizeof bytes_b, &len2));
    CHECK(len2 == len && memcmp(bytes_a, bytes_b, len) == 0);
}

/* Checkpoints: saved mid-episode (traces live, an A' pending), loaded into
 * an agent with another seed and another history, the two continue bit for
 * bit; every damage is refused with its status, the agent unchanged. */
static void sarsa_checkpoints(void) {
    rlc_sarsa_config c = tiles_lambda(), other;
    rlc_agent *agent = NULL, *agent2 = NULL, *agent3 = NULL;
    rlc_saved_info info;
    size_t size = 0, align = 0, saved_len = 0, len2 = 0, written = 0, count = 0, i;
    uint32_t trace_a[200], trace_b[200];

    OK(rlc_sarsa_mem_size(&c, &size, &align));
    OK(rlc_sarsa_init(&c, 5, mem_a, sizeof mem_a, &agent));
    run(agent, 0, 40, NULL); /* mid-episode: step 40 of an episode of 17 */
    OK(rlc_agent_saved_size(agent, &saved_len));
    EXPECT(RLC_ERR_NULL, rlc_agent_saved_size(agent, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_saved_size(NULL, &saved_len));
    CHECK(saved_len > 2 * 1944 * sizeof(float) && saved_len < sizeof bytes_a);
    memset(bytes_a, 0xcd, saved_len + 8);
    written = 4321;
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_agent_save(agent, bytes_a, saved_len - 1, &written));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_agent_save(agent, bytes_a, 0, &written));
    EXPECT(RLC_ERR_NULL, rlc_agent_save(agent, NULL, saved_len, &written));
    EXPECT(RLC_ERR_NULL, rlc_agent_save(agent, bytes_a, saved_len, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_save(NULL, bytes_a, saved_len, &written));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_agent_save(agent, bytes_a, saved_len, (size_t *)offset_ptr(&written, 1)));
    CHECK(written == 4321 && bytes_a[0] == 0xcd && bytes_a[saved_len - 1] == 0xcd);
    OK(rlc_agent_save(agent, bytes_a, saved_len + 8, &written));
    CHECK(written == saved_len && bytes_a[saved_len] == 0xcd);
    CHECK(memcmp(bytes_a, "RLCSAVE\x1a", 8) == 0);
    CHECK(read_u32(bytes_a + 8) == RLC_SAVE_FORMAT_VERSION);
    CHECK(read_u32(bytes_a + 12) == RLC_SAVED_SARSA_CHECKPOINT);
    CHECK(read_u32(bytes_a + AT_FEATURE_KIND) == RLC_FEATURES_TILES);
    CHECK(read_u32(bytes_a + AT_TILINGS) == 8);
    OK(rlc_saved_inspect(bytes_a, saved_len, &info));
    CHECK(info.kind == RLC_SAVED_SARSA_CHECKPOINT && info.size == saved_len);
    CHECK(info.version == RLC_SAVE_FORMAT_VERSION);
    CHECK(info.network.inputs == 0 && info.network.layer_count == 0); /* no network */
    CHECK(info.replay_capacity == 0 && info.replay_len == 0 && info.prioritized == 0);

    /* Resumption: another seed, another history, then the load. */
    OK(rlc_sarsa_init(&c, 77, mem_b, sizeof mem_b, &agent2));
    run(agent2, 3, 9, NULL);
    OK(rlc_agent_load(agent2, bytes_a, saved_len));
    OK(rlc_agent_save(agent2, bytes_b, sizeof bytes_b, &len2));
    CHECK(len2 == saved_len && memcmp(bytes_a, bytes_b, saved_len) == 0);
    run(agent, 40, 200, trace_a);
    run(agent2, 40, 200, trace_b);
    CHECK(memcmp(trace_a, trace_b, sizeof trace_a) == 0);
    OK(rlc_sarsa_weight_count(agent, &count));
    OK(rlc_sarsa_weights(agent, weights_a, count));
    OK(rlc_sarsa_weights(agent2, weights_b, count));
    CHECK(memcmp(weights_a, weights_b, count * sizeof(float)) == 0);
    {
        rlc_counters ca, cb;
        float ea = 0.0f, eb = 1.0f;
        OK(rlc_agent_counters(agent, &ca));
        OK(rlc_agent_counters(agent2, &cb));
        CHECK(memcmp(&ca, &cb, sizeof ca) == 0 && ca.steps == 240);
        OK(rlc_agent_epsilon(agent, &ea));
        OK(rlc_agent_epsilon(agent2, &eb));
        CHECK(ea == eb && ea < 0.5f);
    }

    /* Damaged checkpoints: each refused, the agent unchanged. */
    OK(rlc_sarsa_init(&c, 6, mem_b, sizeof mem_b, &agent2));
    run(agent2, 0, 5, NULL);
    OK(rlc_agent_save(agent2, bytes_b, sizeof bytes_b, &len2));
    EXPECT(RLC_ERR_NULL, rlc_agent_load(agent2, NULL, saved_len));
    EXPECT(RLC_ERR_NULL, rlc_agent_load(NULL, bytes_a, saved_len));
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, saved_len - 1)); /* truncated */
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, 27));
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, 0));
    EXPECT(RLC_ERR_CORRUPT, rlc_saved_inspect(bytes_a, saved_len / 2, &info));
    for (i = 0; i < saved_len * 8; i += 61) { /* bit flips everywhere */
        bytes_a[i / 8] ^= (uint8_t)(1u << (i % 8));
        if (i / 8 >= 8 && i / 8 < 12) {
            EXPECT(RLC_ERR_VERSION, rlc_agent_load(agent2, bytes_a, saved_len));
        } else {
            EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, saved_len));
        }
        bytes_a[i / 8] ^= (uint8_t)(1u << (i % 8));
    }
    bytes_a[8] = RLC_SAVE_FORMAT_VERSION + 1; /* a future version, resealed */
    reseal(bytes_a, saved_len);
    EXPECT(RLC_ERR_VERSION, rlc_agent_load(agent2, bytes_a, saved_len));
    EXPECT(RLC_ERR_VERSION, rlc_saved_inspect(bytes_a, saved_len, &info));
    bytes_a[8] = RLC_SAVE_FORMAT_VERSION;
    reseal(bytes_a, saved_len);
    write_u32(bytes_a + AT_FIRST_WEIGHT, 0x7fc00000u); /* a NaN weight, resealed */
    reseal(bytes_a, saved_len);
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_load(agent2, bytes_a, saved_len));
    EXPECT(RLC_ERR_NON_FINITE, rlc_saved_inspect(bytes_a, saved_len, &info));
    OK(rlc_agent_save(agent, bytes_a, sizeof bytes_a, &saved_len)); /* undamaged again */
    write_u32(bytes_a + AT_TILINGS, 0); /* zero tilings, resealed */
    reseal(bytes_a, saved_len);
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, saved_len));
    write_u32(bytes_a + AT_TILINGS, 8);
    write_u32(bytes_a + AT_FEATURE_KIND, 7); /* an unknown feature kind, resealed */
    reseal(bytes_a, saved_len);
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, saved_len));
    write_u32(bytes_a + AT_FEATURE_KIND, RLC_FEATURES_TILES);
    reseal(bytes_a, saved_len);
    {
        size_t check_len = 0;
        OK(rlc_agent_save(agent2, bytes_b + len2, sizeof bytes_b - len2, &check_len));
        CHECK(check_len == len2 && memcmp(bytes_b, bytes_b + len2, len2) == 0); /* unchanged */
    }
    OK(rlc_agent_load(agent2, bytes_a, sizeof bytes_a)); /* longer input: fine */

    /* Another shape: tiles, box, traces, actions, feature kind. */
    other = c, other.features.tiles_per_dim = 7;
    OK(rlc_sarsa_init(&other, 1, mem_c, sizeof mem_c, &agent3));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
    other = c, other.features.low[1] = -0.08f;
    OK(rlc_sarsa_init(&other, 1, mem_c, sizeof mem_c, &agent3));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
    other = c, other.features.tile_table = 648;
    OK(rlc_sarsa_init(&other, 1, mem_c, sizeof mem_c, &agent3));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
    other = c, other.lambda = 0.0f; /* no traces kept */
    OK(rlc_sarsa_init(&other, 1, mem_c, sizeof mem_c, &agent3));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
    other = c, other.actions = 4;
    OK(rlc_sarsa_init(&other, 1, mem_c, sizeof mem_c, &agent3));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
    OK(rlc_sarsa_config_default(&other)); /* RBF */
    OK(rlc_sarsa_init(&other, 1, mem_c, sizeof mem_c, &agent3));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
    /* Hyperparameters are not part of the shape. */
    other = c, other.gamma = 0.9f, other.alpha.start = 0.1f, other.traces = RLC_TRACES_ACCUMULATING;
    OK(rlc_sarsa_init(&other, 1, mem_c, sizeof mem_c, &agent3));
    OK(rlc_agent_load(agent3, bytes_a, saved_len));

    /* Another kind: a SARSA checkpoint is no policy or DQN checkpoint, and
     * neither is a SARSA checkpoint. */
    {
        rlc_mlp_config mc;
        rlc_mlp *net = NULL;
        rlc_dqn_config dc;
        rlc_agent *dqn = NULL;
        size_t policy_len = 0, dqn_len = 0;
        OK(rlc_mlp_config_default(&mc));
        OK(rlc_mlp_init(&mc, 1, mem_c, sizeof mem_c, &net));
        EXPECT(RLC_ERR_WRONG_KIND, rlc_mlp_load(net, bytes_a, saved_len));
        OK(rlc_mlp_save(net, bytes_b, sizeof bytes_b, &policy_len));
        EXPECT(RLC_ERR_WRONG_KIND, rlc_agent_load(agent2, bytes_b, policy_len));
        OK(rlc_dqn_config_default(&dc));
        dc.replay_capacity = 100;
        OK(rlc_dqn_init(&dc, 1, mem_c, sizeof mem_c, &dqn));
        EXPECT(RLC_ERR_WRONG_KIND, rlc_agent_load(dqn, bytes_a, saved_len));
        OK(rlc_agent_save(dqn, bytes_b, sizeof bytes_b, &dqn_len));
        EXPECT(RLC_ERR_WRONG_KIND, rlc_agent_load(agent2, bytes_b, dqn_len));
    }
}

/* A random-agent config that fails mem_size and init. */
static void refused_discrete(uint32_t actions, int line) {
    rlc_random_discrete_config c;
    rlc_agent *out = (rlc_agent *)offset_ptr(NULL, 0x40);
    rlc_counters counters;
    size_t size = 7, align = 7;
    c.actions = actions;
    check_status(rlc_random_discrete_mem_size(&c, &size, &align), RLC_ERR_INVALID_CONFIG,
                 "rlc_random_discrete_mem_size", __FILE__, line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_random_discrete_init(&c, 1, mem_c, sizeof mem_c, &out),
                 RLC_ERR_INVALID_CONFIG, "rlc_random_discrete_init", __FILE__, line);
    check_true(out == (rlc_agent *)offset_ptr(NULL, 0x40), "init output untouched",
               __FILE__, line);
    check_status(rlc_agent_counters((rlc_agent *)mem_c, &counters),
                 RLC_ERR_NOT_INITIALIZED, "counters after failed init", __FILE__, line);
}

static void random_discrete(void) {
    rlc_random_discrete_config c;
    rlc_agent *agent = NULL, *twin = NULL;
    rlc_agent *untouched = (rlc_agent *)offset_ptr(NULL, 0x80);
    rlc_counters counters;
    size_t size = 0, align = 0;
    float obs[3] = {0.1f, -0.2f, 0.3f}, bad[3] = {0.0f, (float)NAN, 0.0f}, loss = -1.0f;
    uint32_t action = 99, twin_action = 98, updates = 99, seen[3] = {0, 0, 0};
    unsigned char raw[16];
    int i;

    EXPECT(RLC_ERR_NULL, rlc_random_discrete_config_default(NULL));
    OK(rlc_random_discrete_config_default(&c));
    CHECK(c.actions == 2);
    c.actions = 3;
    OK(rlc_random_discrete_mem_size(&c, &size, &align));
    CHECK(size > 0 && size <= 256 && align == RLC_MEM_ALIGN);
    EXPECT(RLC_ERR_NULL, rlc_random_discrete_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_random_discrete_mem_size(&c, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_random_discrete_mem_size(&c, &size, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_random_discrete_mem_size(
                                   (const rlc_random_discrete_config *)offset_ptr(raw, 1), &size,
                                   &align));
    OK(rlc_random_discrete_init(&c, 1, mem_a, sizeof mem_a, &agent));
    refused_discrete(0, __LINE__); /* zero actions */
    EXPECT(RLC_ERR_NULL, rlc_random_discrete_init(NULL, 1, mem_a, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_random_discrete_init(&c, 1, NULL, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_random_discrete_init(&c, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_random_discrete_init(&c, 1, offset_ptr(mem_a, 4), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_random_discrete_init(&c, 1, mem_a, size - 1, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_random_discrete_init(&c, 1, mem_a, 0, &untouched));
    CHECK(untouched == (rlc_agent *)offset_ptr(NULL, 0x80));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_act_discrete((rlc_agent *)mem_a, obs, 3,
                                                            &action));
    OK(rlc_random_discrete_init(&c, 1, mem_a, size, &agent));
    OK(rlc_random_discrete_init(&c, 1, mem_b, size, &twin));

    /* Uniform over the actions, the same draws from the same seed, greedy
     * is the same policy; any observation length. */
    for (i = 0; i < 3000; ++i) {
        OK(rlc_agent_act_discrete(agent, obs, (size_t)(i % 4), &action));
        OK(rlc_agent_act_greedy_discrete(twin, obs, 3, &twin_action));
        CHECK(action == twin_action && action < 3);
        seen[action < 3 ? action : 0] += 1;
    }
    CHECK(seen[0] > 850 && seen[1] > 850 && seen[2] > 850); /* each ~1000, sd ~26 */
    action = 99;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_discrete(agent, bad, 3, &action));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_greedy_discrete(agent, bad, 2, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(NULL, obs, 3, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(agent, NULL, 3, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(agent, obs, 3, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_greedy_discrete(agent, obs, 3, NULL));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_agent_act_discrete(agent, (const float *)offset_ptr(raw, 1), 3, &action));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_agent_act_discrete(agent, obs, 3, (uint32_t *)offset_ptr(raw, 2)));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_discrete(agent, obs, SIZE_MAX, &action));
    CHECK(action == 99);

    /* observe: checks and counts. */
    EXPECT(RLC_ERR_INVALID_ACTION, rlc_agent_observe_discrete(agent, obs, 3, 3, 1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           rlc_agent_observe_discrete(agent, obs, 3, 0, (float)NAN, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           rlc_agent_observe_discrete(agent, obs, 3, 0, (float)INFINITY, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, bad, 3, 0, 1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 3, 0, 1.0f, bad, 3, 0, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT,
           rlc_agent_observe_discrete(agent, obs, 3, 0, 1.0f, obs, 3, 2, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT,
           rlc_agent_observe_discrete(agent, obs, 3, 0, 1.0f, obs, 3, 0, 9));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(NULL, obs, 3, 0, 1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(agent, NULL, 3, 0, 1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(agent, obs, 3, 0, 1.0f, NULL, 3, 0, 0));
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.steps == 0 && counters.episodes == 0 && counters.updates == 0);
    OK(rlc_agent_observe_discrete(agent, obs, 3, 2, 1.0f, obs, 3, 0, 0));
    OK(rlc_agent_observe_discrete(agent, obs, 3, 0, 1.0f, obs, 3, 0, 1));
    OK(rlc_agent_observe_discrete(agent, obs, 3, 1, 1.0f, obs, 3, 1, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_end_episode(NULL));
    OK(rlc_agent_end_episode(agent));
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(agent, NULL, &loss));
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(agent, &updates, NULL));
    OK(rlc_agent_train_when_due(agent, &updates, &loss));
    CHECK(updates == 0 && loss == 0.0f);
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.steps == 3 && counters.episodes == 3 && counters.updates == 0);
    EXPECT(RLC_ERR_NULL, rlc_agent_counters(agent, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_counters(NULL, &counters));
    memcpy(mem_c, mem_a, size);
    EXPECT(RLC_ERR_MOVED, rlc_agent_act_discrete((rlc_agent *)mem_c, obs, 3, &action));
}

static void refused_continuous(const rlc_random_continuous_config *c, int line) {
    rlc_agent *out = (rlc_agent *)offset_ptr(NULL, 0x40);
    rlc_counters counters;
    size_t size = 7, align = 7;
    check_status(rlc_random_continuous_mem_size(c, &size, &align), RLC_ERR_INVALID_CONFIG,
                 "rlc_random_continuous_mem_size", __FILE__, line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_random_continuous_init(c, 1, mem_c, sizeof mem_c, &out),
                 RLC_ERR_INVALID_CONFIG, "rlc_random_continuous_init", __FILE__, line);
    check_true(out == (rlc_agent *)offset_ptr(NULL, 0x40), "init output untouched",
               __FILE__, line);
    check_status(rlc_agent_counters((rlc_agent *)mem_c, &counters),
                 RLC_ERR_NOT_INITIALIZED, "counters after failed init", __FILE__, line);
}

static void random_continuous(void) {
    rlc_random_continuous_config c, base;
    rlc_agent *agent = NULL, *twin = NULL;
    rlc_agent *untouched = (rlc_agent *)offset_ptr(NULL, 0x80);
    rlc_counters counters;
    size_t size = 0, align = 0;
    float obs[3] = {1.0f, 0.0f, 0.5f}, bad[3] = {(float)INFINITY, 0.0f, 0.0f};
    float act[2], act2[2], lo[2] = {1e9f, 1e9f}, hi[2] = {-1e9f, -1e9f}, loss = -1.0f;
    float inside[2] = {2.0f, 0.0f}, outside[2] = {2.5f, 0.0f}, nan_action[2] = {0.0f, (float)NAN};
    uint32_t updates = 99;
    int i;

    EXPECT(RLC_ERR_NULL, rlc_random_continuous_config_default(NULL));
    OK(rlc_random_continuous_config_default(&c));
    CHECK(c.dims == 1 && c.low[0] == -1.0f && c.high[0] == 1.0f);
    base = c;
    base.dims = 2;
    base.low[0] = -2.0f, base.high[0] = 2.0f; /* a Pendulum torque */
    base.low[1] = 0.0f, base.high[1] = 0.5f;
    c = base, c.dims = 0;
    refused_continuous(&c, __LINE__);
    c = base, c.dims = RLC_MAX_ACTION_DIMS + 1;
    refused_continuous(&c, __LINE__);
    c = base, c.low[1] = 0.5f;
    refused_continuous(&c, __LINE__);
    c = base, c.low[0] = (float)NAN;
    refused_continuous(&c, __LINE__);
    c = base, c.high[1] = (float)INFINITY;
    refused_continuous(&c, __LINE__);
    OK(rlc_random_continuous_mem_size(&base, &size, &align));
    CHECK(size > 0 && size <= 256 && align == RLC_MEM_ALIGN);
    EXPECT(RLC_ERR_NULL, rlc_random_continuous_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_random_continuous_mem_size(&base, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_random_continuous_mem_size(&base, &size, NULL));
    EXPECT(RLC_ERR_NULL, rlc_random_continuous_init(NULL, 1, mem_a, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_random_continuous_init(&base, 1, NULL, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_random_continuous_init(&base, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_random_continuous_init(&base, 1, offset_ptr(mem_a, 4), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL,
           rlc_random_continuous_init(&base, 1, mem_a, size - 1, &untouched));
    CHECK(untouched == (rlc_agent *)offset_ptr(NULL, 0x80));
    OK(rlc_random_continuous_init(&base, 4, mem_a, size, &agent));
    OK(rlc_random_continuous_init(&base, 4, mem_b, size, &twin));

    /* In the box, covering it; the same draws from the same seed. */
    for (i = 0; i < 4000; ++i) {
        int j;
        OK(rlc_agent_act_continuous(agent, obs, 3, act, 2));
        OK(rlc_agent_act_greedy_continuous(twin, obs, 3, act2, 2));
        CHECK(memcmp(act, act2, sizeof act) == 0);
        for (j = 0; j < 2; ++j) {
            CHECK(act[j] >= base.low[j] && act[j] < base.high[j]);
            lo[j] = act[j] < lo[j] ? act[j] : lo[j];
            hi[j] = act[j] > hi[j] ? act[j] : hi[j];
        }
    }
    CHECK(lo[0] < -1.99f && hi[0] > 1.99f && lo[1] < 0.001f && hi[1] > 0.499f);
    act[0] = act[1] = 42.0f;
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_continuous(agent, obs, 3, act, 1));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_greedy_continuous(agent, obs, 3, act, 3));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_continuous(agent, bad, 3, act, 2));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_continuous(NULL, obs, 3, act, 2));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_continuous(agent, NULL, 3, act, 2));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_continuous(agent, obs, 3, NULL, 2));
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_agent_act_continuous(agent, obs, 3, (float *)offset_ptr(act2, 1), 2));
    CHECK(act[0] == 42.0f && act[1] == 42.0f);

    /* observe: the action must lie in the closed box. */
    OK(rlc_agent_observe_continuous(agent, obs, 3, inside, 2, -1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_INVALID_ACTION,
           rlc_agent_observe_continuous(agent, obs, 3, outside, 2, -1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_INVALID_ACTION,
           rlc_agent_observe_continuous(agent, obs, 3, nan_action, 2, -1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_LENGTH,
           rlc_agent_observe_continuous(agent, obs, 3, inside, 1, -1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           rlc_agent_observe_continuous(agent, obs, 3, inside, 2, (float)NAN, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           rlc_agent_observe_continuous(agent, bad, 3, inside, 2, -1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           rlc_agent_observe_continuous(agent, obs, 3, inside, 2, -1.0f, bad, 3, 0, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT,
           rlc_agent_observe_continuous(agent, obs, 3, inside, 2, -1.0f, obs, 3, 3, 0));
    EXPECT(RLC_ERR_NULL,
           rlc_agent_observe_continuous(agent, obs, 3, NULL, 2, -1.0f, obs, 3, 0, 0));
    EXPECT(RLC_ERR_NULL,
           rlc_agent_observe_continuous(NULL, obs, 3, inside, 2, -1.0f, obs, 3, 0, 0));
    OK(rlc_agent_observe_continuous(agent, obs, 3, inside, 2, -1.0f, obs, 3, 1, 0));
    OK(rlc_agent_end_episode(agent));
    EXPECT(RLC_ERR_NULL, rlc_agent_end_episode(NULL));
    OK(rlc_agent_train_when_due(agent, &updates, &loss));
    CHECK(updates == 0 && loss == 0.0f);
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(agent, NULL, &loss));
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.steps == 2 && counters.episodes == 2 && counters.updates == 0);
    EXPECT(RLC_ERR_NULL, rlc_agent_counters(agent, NULL));
    memcpy(mem_c, mem_a, size);
    EXPECT(RLC_ERR_MOVED,
           rlc_agent_act_continuous((rlc_agent *)mem_c, obs, 3, act, 2));
}

int main(void) {
    heap_calls = 0;
    heap_watching = 1;
    sarsa_configs();
    sarsa_agents();
    divergence();
    sarsa_checkpoints();
    random_discrete();
    random_continuous();
    heap_watching = 0;
    if (heap_hooks_active()) {
        printf("allocator calls during the SARSA and random-agent API tests: %lu\n", heap_calls);
        CHECK(heap_calls == 0);
    } else {
        printf("allocator not interposed in this build (sanitizer or Valgrind run)\n");
    }
    return checks_finish();
}
