/* Host program: makes the data the firmware tests embed (gen_data.h), with
 * the host build of the library, and writes them as C sources to DIR.
 *
 *  1. Trains a DQN with a 4-64-64-2 ReLU Q-network on env.h's CartPole
 *     until the mean return of 100 consecutive episodes reaches 195 (the
 *     configuration of ffi-tests/dqn_cartpole.c); saves that policy, and a
 *     snapshot from episode EARLY_EPISODE.
 *  2. Records 10,000 observations: states the trained policy visits with a
 *     quarter of its actions random (seeded), then states drawn over wide
 *     ranges (to 10^4) so that large sums and cancellations are exercised;
 *     computes the host's outputs for them (rlc_mlp_predict).
 *  3. Runs both policies greedily for LOOP_EPISODES episodes and records
 *     each return and trajectory CRC (episode.h).
 *  4. Exports the trained policy as C source (rlc_mlp_export_c).
 *  5. Exports three networks of other shapes (gen_data.h) with their
 *     initial weights and records the library's outputs for them.
 *
 * Usage: gen_data DIR */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "board.h"
#include "episode.h"
#include "rlcore.h"

#define BUDGET_EPISODES 1500
#define EARLY_EPISODE 150
#define AGENT_BYTES (8u << 20)

static uint64_t agent_mem[AGENT_BYTES / 8];
static uint64_t policy_mem[8192];
static uint8_t trained_bytes[32768], early_bytes[32768];
static size_t trained_len, early_len;
static uint32_t obs_bits[VECTOR_COUNT * 4], out_bits[VECTOR_COUNT * 2];
static char source[1u << 20];
static const char *out_dir;

static void fail(const char *what) {
    fprintf(stderr, "gen_data: %s\n", what);
    exit(1);
}

static void ok(uint32_t status, const char *what) {
    if (status != RLC_OK) {
        fprintf(stderr, "gen_data: %s: %s\n", what, rlc_status_str(status));
        exit(1);
    }
}

static void configure(rlc_dqn_config *cfg) {
    unsigned i;
    ok(rlc_dqn_config_default(cfg), "config");
    cfg->network.inputs = 4;
    cfg->network.layer_count = 3;
    for (i = 0; i < 3; ++i) {
        cfg->network.layers[i].units = i < 2 ? 64u : 2u;
        cfg->network.layers[i].activation = i < 2 ? RLC_ACTIVATION_RELU : RLC_ACTIVATION_LINEAR;
        cfg->network.layers[i].init = i < 2 ? RLC_INIT_HE_UNIFORM : RLC_INIT_XAVIER_UNIFORM;
    }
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
}

static void train(void) {
    rlc_dqn_config cfg;
    rlc_agent *agent = NULL;
    size_t size = 0, align = 0;
    test_rng rng = {12345};
    cartpole env;
    float returns[100], window_sum = 0.0f;
    int episode, solved_at = -1;
    configure(&cfg);
    ok(rlc_dqn_mem_size(&cfg, &size, &align), "mem_size");
    if (size > sizeof agent_mem) {
        fail("agent memory too small");
    }
    ok(rlc_dqn_init(&cfg, 1, agent_mem, sizeof agent_mem, &agent), "init");
    for (episode = 0; episode < BUDGET_EPISODES && solved_at < 0; ++episode) {
        float obs[4], next[4], episode_return = 0.0f;
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        cartpole_obs(&env, obs);
        while (!terminated && !truncated) {
            uint32_t action = 0, updates = 0;
            float reward, loss = 0.0f;
            ok(rlc_agent_act_discrete(agent, obs, 4, &action), "act");
            reward = cartpole_step(&env, action, &terminated, &truncated);
            cartpole_obs(&env, next);
            ok(rlc_agent_observe_discrete(agent, obs, 4, action, reward, next, 4, (uint32_t)terminated,
                               (uint32_t)truncated),
               "observe");
            ok(rlc_agent_train_when_due(agent, &updates, &loss), "train");
            episode_return += reward;
            memcpy(obs, next, sizeof obs);
        }
        if (episode + 1 == EARLY_EPISODE) {
            ok(rlc_agent_save_policy(agent, early_bytes, sizeof early_bytes, &early_len), "save early");
        }
        if (episode >= 100) {
            window_sum -= returns[episode % 100];
        }
        returns[episode % 100] = episode_return;
        window_sum += episode_return;
        if (episode + 1 >= 100 && window_sum / 100.0f >= 195.0f) {
            solved_at = episode + 1;
        }
    }
    ok(rlc_agent_save_policy(agent, trained_bytes, sizeof trained_bytes, &trained_len), "save");
    if (solved_at < 0) {
        fail("the host DQN did not reach the criterion within its budget");
    }
    printf("gen_data: host DQN 4-64-64-2 met the criterion at episode %d\n", solved_at);
}

static rlc_mlp *load(const uint8_t *bytes, size_t len) {
    rlc_saved_info info;
    rlc_mlp *net = NULL;
    size_t size = 0, align = 0;
    ok(rlc_saved_inspect(bytes, len, &info), "inspect");
    ok(rlc_mlp_mem_size(&info.network, &size, &align), "mlp mem_size");
    if (size > sizeof policy_mem) {
        fail("policy memory too small");
    }
    ok(rlc_mlp_init(&info.network, 0, policy_mem, sizeof policy_mem, &net), "mlp init");
    ok(rlc_mlp_load(net, bytes, len), "mlp load");
    return net;
}

static int act_mlp(void *context, const float *obs, uint32_t *action) {
    return (int)rlc_mlp_act((rlc_mlp *)context, obs, 4, action);
}

static FILE *create(const char *name) {
    char path[4096];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", out_dir, name);
    f = fopen(path, "w");
    if (f == NULL) {
        fail(path);
    }
    fprintf(f, "/* Generated by firmware/gen_data.c; do not edit. */\n");
    return f;
}

static void close_file(FILE *f) {
    if (fclose(f) != 0) {
        fail("write failed");
    }
}

static void write_bytes(FILE *f, const char *name, const uint8_t *bytes, size_t len) {
    size_t i;
    fprintf(f, "const size_t %s_len = %zu;\n", name, len);
    fprintf(f, "__attribute__((aligned(4))) const uint8_t %s[%zu] = {", name, len);
    for (i = 0; i < len; ++i) {
        fprintf(f, "%s%u,", i % 20 == 0 ? "\n" : "", bytes[i]);
    }
    fprintf(f, "\n};\n");
}

static void write_words(FILE *f, const char *name, const uint32_t *words, size_t len) {
    size_t i;
    fprintf(f, "const uint32_t %s[%zu] = {", name, len);
    for (i = 0; i < len; ++i) {
        fprintf(f, "%s0x%08xu,", i % 8 == 0 ? "\n" : "", words[i]);
    }
    fprintf(f, "\n};\n");
}

/* Observations: the trained policy's states with a quarter of the actions
 * random, then wide-range draws. */
static void record_vectors(rlc_mlp *net) {
    test_rng rng = {4242}, explore = {31337};
    cartpole env;
    uint32_t n = 0;
    const uint32_t visited = VECTOR_COUNT - 1000u;
    while (n < visited) {
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        while (!terminated && !truncated && n < visited) {
            float obs[4];
            uint32_t action = 0;
            cartpole_obs(&env, obs);
            memcpy(&obs_bits[4 * n], obs, sizeof obs);
            n += 1;
            ok(rlc_mlp_act(net, obs, 4, &action), "act");
            if (test_rng_uniform(&explore, 0.0f, 1.0f) < 0.25f) {
                action = test_rng_next(&explore) & 1u;
            }
            cartpole_step(&env, action, &terminated, &truncated);
        }
    }
    for (; n < VECTOR_COUNT; ++n) {
        /* |value| log-uniform over 10^-6 .. 10^4, either sign. */
        float obs[4];
        int i;
        for (i = 0; i < 4; ++i) {
            float exponent = test_rng_uniform(&explore, -6.0f, 4.0f), magnitude = 1.0f;
            while (exponent >= 1.0f) {
                magnitude *= 10.0f;
                exponent -= 1.0f;
            }
            while (exponent < 0.0f) {
                magnitude *= 0.1f;
                exponent += 1.0f;
            }
            magnitude *= 1.0f + 9.0f * exponent;
            obs[i] = (test_rng_next(&explore) & 1u) ? -magnitude : magnitude;
        }
        memcpy(&obs_bits[4 * n], obs, sizeof obs);
    }
    for (n = 0; n < VECTOR_COUNT; ++n) {
        float obs[4], out[2];
        memcpy(obs, &obs_bits[4 * n], sizeof obs);
        ok(rlc_mlp_predict(net, obs, 4, out, 2), "predict");
        memcpy(&out_bits[2 * n], out, sizeof out);
    }
}

static void write_episodes(FILE *f, const char *name, rlc_mlp *net) {
    test_rng rng = {LOOP_SEED};
    episode_record record;
    unsigned e;
    float total = 0.0f;
    fprintf(f, "const episode_record %s[%u] = {\n", name, LOOP_EPISODES);
    for (e = 0; e < LOOP_EPISODES; ++e) {
        float episode_return;
        if (run_episode(&rng, act_mlp, net, &record) != 0) {
            fail("episode");
        }
        memcpy(&episode_return, &record.return_bits, sizeof episode_return);
        total += episode_return;
        fprintf(f, "    {0x%08xu, 0x%08xu}, /* return %.0f */\n", record.return_bits,
                record.trajectory_crc, (double)episode_return);
    }
    fprintf(f, "};\n");
    printf("gen_data: %s: mean greedy return %.1f over %u episodes\n", name,
           (double)(total / (float)LOOP_EPISODES), LOOP_EPISODES);
}

static uint32_t shape_obs_bits[SHAPE_COUNT * SHAPE_VECTORS * SHAPE_MAX_IN];
static uint32_t shape_out_bits[SHAPE_COUNT * SHAPE_VECTORS * SHAPE_MAX_OUT];

/* Step 5: writes exported_shapes.c. */
static void export_shapes(void) {
    static const uint32_t inputs[SHAPE_COUNT] = {13, 20, 1};
    static const uint32_t units[SHAPE_COUNT][3] = {{15, 3, 1}, {17, 9, 6}, {7, 2, 5}};
    static const uint32_t activation[SHAPE_COUNT][3] = {
        {RLC_ACTIVATION_RELU, RLC_ACTIVATION_LEAKY_RELU, RLC_ACTIVATION_LINEAR},
        {RLC_ACTIVATION_RELU, RLC_ACTIVATION_RELU, RLC_ACTIVATION_LINEAR},
        {RLC_ACTIVATION_RELU, RLC_ACTIVATION_RELU, RLC_ACTIVATION_LINEAR}};
    test_rng rng = {4242};
    FILE *f = create("exported_shapes.c");
    uint32_t s, i, v;
    fprintf(f, "#include \"gen_data.h\"\n");
    for (s = 0; s < SHAPE_COUNT; ++s) {
        rlc_mlp_config cfg;
        rlc_mlp *net = NULL;
        size_t size = 0, align = 0, written = 0;
        char prefix[8];
        ok(rlc_mlp_config_default(&cfg), "shape config");
        cfg.inputs = inputs[s];
        cfg.layer_count = 3;
        for (i = 0; i < 3; ++i) {
            cfg.layers[i].units = units[s][i];
            cfg.layers[i].activation = activation[s][i];
            cfg.layers[i].init = RLC_INIT_HE_UNIFORM;
            cfg.layers[i].dropout = 0.0f;
        }
        ok(rlc_mlp_mem_size(&cfg, &size, &align), "shape mem_size");
        if (size > sizeof policy_mem) {
            fail("shape memory too small");
        }
        ok(rlc_mlp_init(&cfg, 100 + s, policy_mem, sizeof policy_mem, &net), "shape init");
        for (v = 0; v < SHAPE_VECTORS; ++v) {
            float obs[SHAPE_MAX_IN] = {0}, out[SHAPE_MAX_OUT] = {0};
            uint32_t base = s * SHAPE_VECTORS + v;
            for (i = 0; i < inputs[s]; ++i) {
                /* magnitudes from 1e-3 to 1e3 after the first 100 */
                float scale = v < 100 ? 1.0f : powf(10.0f, test_rng_uniform(&rng, -3.0f, 3.0f));
                obs[i] = scale * test_rng_uniform(&rng, -1.0f, 1.0f);
            }
            ok(rlc_mlp_predict(net, obs, inputs[s], out, units[s][2]), "shape predict");
            memcpy(&shape_obs_bits[base * SHAPE_MAX_IN], obs, sizeof obs);
            memcpy(&shape_out_bits[base * SHAPE_MAX_OUT], out, sizeof out);
        }
        snprintf(prefix, sizeof prefix, "shape%u", (unsigned)s);
        ok(rlc_mlp_export_c(net, prefix, strlen(prefix), source, sizeof source, &written),
           "shape export");
        fwrite(source, 1, written, f);
        fprintf(f, "\n\n");
    }
    fprintf(f, "const exported_predict_fn shape_predict[SHAPE_COUNT] = {shape0_predict, "
               "shape1_predict, shape2_predict};\n");
    fprintf(f, "const uint32_t shape_inputs[SHAPE_COUNT] = {%u, %u, %u};\n", (unsigned)inputs[0],
            (unsigned)inputs[1], (unsigned)inputs[2]);
    fprintf(f, "const uint32_t shape_outputs[SHAPE_COUNT] = {%u, %u, %u};\n",
            (unsigned)units[0][2], (unsigned)units[1][2], (unsigned)units[2][2]);
    write_words(f, "shape_obs", shape_obs_bits, SHAPE_COUNT * SHAPE_VECTORS * SHAPE_MAX_IN);
    write_words(f, "shape_out", shape_out_bits, SHAPE_COUNT * SHAPE_VECTORS * SHAPE_MAX_OUT);
    close_file(f);
}

int main(int argc, char **argv) {
    FILE *f;
    rlc_mlp *net;
    size_t written = 0, size = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: gen_data DIR\n");
        return 2;
    }
    out_dir = argv[1];
    train();

    f = create("policy_data.c");
    fprintf(f, "#include \"gen_data.h\"\n");
    write_bytes(f, "trained_policy", trained_bytes, trained_len);
    write_bytes(f, "early_policy", early_bytes, early_len);
    close_file(f);

    net = load(trained_bytes, trained_len);
    record_vectors(net);
    f = create("vectors.c");
    fprintf(f, "#include \"gen_data.h\"\n");
    write_words(f, "vector_obs", obs_bits, VECTOR_COUNT * 4);
    write_words(f, "vector_out", out_bits, VECTOR_COUNT * 2);
    close_file(f);

    f = create("episodes.c");
    fprintf(f, "#include \"gen_data.h\"\n");
    write_episodes(f, "trained_episodes", net);
    write_episodes(f, "early_episodes", load(early_bytes, early_len));
    close_file(f);

    net = load(trained_bytes, trained_len);
    ok(rlc_mlp_export_c_size(net, "exported_policy", 15, &size), "export size");
    if (size > sizeof source) {
        fail("export buffer too small");
    }
    ok(rlc_mlp_export_c(net, "exported_policy", 15, source, sizeof source, &written), "export");
    f = create("exported_policy.c");
    fwrite(source, 1, written, f);
    close_file(f);
    export_shapes();
    printf("gen_data: wrote policy_data.c, vectors.c, episodes.c, exported_policy.c, "
           "exported_shapes.c to %s\n",
           out_dir);
    return 0;
}
