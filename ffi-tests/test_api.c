/* Every status of the C API, provoked through the entry points that can
 * return it, with outputs checked untouched on failure; versions; saved
 * bytes damaged in every way the format guards against; checkpoint and
 * policy round trips. The allocator is watched throughout (in the build
 * with heap hooks): the library must never call it. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "heap_hooks.h"
#include "rlcore.h"
#include "test_util.h"

#define MEM_WORDS (1u << 17) /* 1 MiB per buffer */

static uint64_t mem_a[MEM_WORDS], mem_b[MEM_WORDS], mem_c[MEM_WORDS];
static uint8_t bytes_a[1u << 20], bytes_b[1u << 20];
static char text[1u << 16];

/* Equal architectures: the layers past layer_count are ignored. */
static int same_network(const rlc_mlp_config *a, const rlc_mlp_config *b) {
    return a->inputs == b->inputs && a->layer_count == b->layer_count &&
           a->layer_count <= RLC_MAX_LAYERS &&
           memcmp(a->layers, b->layers, a->layer_count * sizeof a->layers[0]) == 0;
}

static void layer(rlc_mlp_config *c, unsigned i, uint32_t units, uint32_t activation) {
    c->layers[i].units = units;
    c->layers[i].activation = activation;
    c->layers[i].init = RLC_INIT_XAVIER_UNIFORM;
    c->layers[i].init_limit = 0.0f;
    c->layers[i].dropout = 0.0f;
}

/* 4 -> 16 tanh -> 3 linear. */
static rlc_mlp_config small_mlp(void) {
    rlc_mlp_config c;
    memset(&c, 0, sizeof c);
    c.inputs = 4;
    c.layer_count = 2;
    layer(&c, 0, 16, RLC_ACTIVATION_TANH);
    layer(&c, 1, 3, RLC_ACTIVATION_LINEAR);
    return c;
}

static rlc_dqn_config small_dqn(void) {
    rlc_dqn_config c;
    rlc_dqn_config_default(&c);
    c.network.inputs = 3;
    c.network.layer_count = 2;
    layer(&c.network, 0, 8, RLC_ACTIVATION_RELU);
    layer(&c.network, 1, 2, RLC_ACTIVATION_LINEAR);
    c.replay_capacity = 64;
    c.batch_size = 8;
    c.learning_starts = 8;
    return c;
}

static void versions(void) {
    char want[32];
    unsigned code;
    CHECK(rlc_version() == RLC_VERSION);
    CHECK(rlc_abi_version() == RLC_ABI_VERSION);
    CHECK(RLC_VERSION == ((RLC_VERSION_MAJOR << 16) | (RLC_VERSION_MINOR << 8) | RLC_VERSION_PATCH));
    sprintf(want, "%u.%u.%u", (unsigned)RLC_VERSION_MAJOR, (unsigned)RLC_VERSION_MINOR,
            (unsigned)RLC_VERSION_PATCH);
    CHECK(strcmp(rlc_version_string(), want) == 0);
    /* Every status has its own message; unknown codes have one too. */
    for (code = 0; code < RLC_STATUS_COUNT; ++code) {
        unsigned other;
        CHECK(rlc_status_str(code) != NULL);
        CHECK(strcmp(rlc_status_str(code), "unknown status") != 0);
        for (other = 0; other < code; ++other) {
            CHECK(strcmp(rlc_status_str(code), rlc_status_str(other)) != 0);
        }
    }
    CHECK(strcmp(rlc_status_str(RLC_STATUS_COUNT), "unknown status") == 0);
    CHECK(strcmp(rlc_status_str(UINT32_MAX), "unknown status") == 0);
    CHECK(RLC_ERR_UNSUPPORTED + 1 == RLC_STATUS_COUNT);
}

/* A config that fails mem_size and init with `want`, init leaving *out and
 * the memory's usability as documented. */
static void refused_mlp_config(const rlc_mlp_config *c, rlc_status want, int line) {
    size_t size = 7, align = 7;
    rlc_mlp *out = (rlc_mlp *)offset_ptr(NULL, 0x40);
    float obs[4] = {0}, y[3];
    check_status(rlc_mlp_mem_size(c, &size, &align), want, "rlc_mlp_mem_size", __FILE__, line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_mlp_init(c, 1, mem_c, sizeof mem_c, &out), want, "rlc_mlp_init", __FILE__,
                 line);
    check_true(out == (rlc_mlp *)offset_ptr(NULL, 0x40), "init output untouched", __FILE__, line);
    check_status(rlc_mlp_predict((rlc_mlp *)mem_c, obs, 4, y, 3), RLC_ERR_NOT_INITIALIZED,
                 "predict after failed init", __FILE__, line);
}

static void mlp_configs(void) {
    rlc_mlp_config c, base = small_mlp();
    size_t size = 0, align = 0;
    unsigned char raw[sizeof(rlc_mlp_config) + 8];

    EXPECT(RLC_ERR_NULL, rlc_mlp_config_default(NULL));
    OK(rlc_mlp_config_default(&c));
    CHECK(c.inputs == 4 && c.layer_count == 3 && c.layers[2].units == 2);
    OK(rlc_mlp_mem_size(&base, &size, &align));
    CHECK(size > 0 && align == RLC_MEM_ALIGN);
    EXPECT(RLC_ERR_NULL, rlc_mlp_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_mlp_mem_size(&base, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_mlp_mem_size(&base, &size, NULL));
    memcpy(raw + 1, &base, sizeof base);
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_mlp_mem_size((const rlc_mlp_config *)offset_ptr(raw, 1), &size, &align));
    EXPECT(RLC_ERR_MISALIGNED, rlc_mlp_mem_size(&base, (size_t *)offset_ptr(&size, 1), &align));

    c = base, c.layer_count = 0;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__); /* zero layers */
    c = base, c.layer_count = RLC_MAX_LAYERS + 1;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.layers[0].units = 0;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__); /* zero units */
    c = base, c.inputs = 0;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.layers[0].units = 1u << 17;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.layers[1].dropout = 1.0f;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.layers[1].init = RLC_INIT_UNIFORM, c.layers[1].init_limit = 0.0f;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    /* A limit whose interval 2*limit overflows (init used to draw for ever). */
    c = base, c.layers[1].init = RLC_INIT_UNIFORM, c.layers[1].init_limit = 3.0e38f;
    refused_mlp_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.layers[1].activation = 7;
    refused_mlp_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__); /* unknown activation */
    c = base, c.layers[0].activation = UINT32_MAX;
    refused_mlp_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.layers[0].init = 3;
    refused_mlp_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
}

static void mlp_objects(void) {
    rlc_mlp_config c = small_mlp(), got, other = small_mlp();
    rlc_mlp *net = NULL, *net2 = NULL, *untouched = (rlc_mlp *)offset_ptr(NULL, 0x80);
    size_t size = 0, align = 0, n = 0, written = 0, saved_len = 0, count = 0;
    float obs[4] = {0.1f, -0.2f, 0.3f, 0.05f}, bad[4], y[3], y2[3];
    float params[16 * 4 + 16 + 16 * 3 + 3], params2[sizeof params / sizeof params[0]];
    uint32_t action = 99;
    unsigned char raw[64];
    rlc_saved_info info;
    size_t i;

    OK(rlc_mlp_mem_size(&c, &size, &align));
    /* init: every pointer, the size, the alignment. */
    EXPECT(RLC_ERR_NULL, rlc_mlp_init(NULL, 1, mem_a, size, &net));
    EXPECT(RLC_ERR_NULL, rlc_mlp_init(&c, 1, NULL, size, &net));
    EXPECT(RLC_ERR_NULL, rlc_mlp_init(&c, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_mlp_init(&c, 1, offset_ptr(mem_a, 4), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_mlp_init(&c, 1, mem_a, size - 1, &untouched));
    CHECK(untouched == (rlc_mlp *)offset_ptr(NULL, 0x80));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_mlp_predict((rlc_mlp *)mem_a, obs, 4, y, 3));
    OK(rlc_mlp_init(&c, 1, mem_a, size, &net));
    CHECK((void *)net == (void *)mem_a);
    OK(rlc_mlp_config_of(net, &got));
    CHECK(same_network(&got, &c));
    EXPECT(RLC_ERR_NULL, rlc_mlp_config_of(net, NULL));

    /* predict and act. */
    OK(rlc_mlp_predict(net, obs, 4, y, 3));
    OK(rlc_mlp_act(net, obs, 4, &action));
    CHECK(action < 3 && y[action] >= y[0] && y[action] >= y[1] && y[action] >= y[2]);
    y2[0] = y2[1] = y2[2] = 42.0f;
    action = 99;
    EXPECT(RLC_ERR_NULL, rlc_mlp_predict(NULL, obs, 4, y2, 3));
    EXPECT(RLC_ERR_NULL, rlc_mlp_predict(net, NULL, 4, y2, 3));
    EXPECT(RLC_ERR_NULL, rlc_mlp_predict(net, obs, 4, NULL, 3));
    EXPECT(RLC_ERR_NULL, rlc_mlp_act(net, obs, 4, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_mlp_predict((rlc_mlp *)offset_ptr(mem_a, 4), obs, 4, y2, 3));
    EXPECT(RLC_ERR_MISALIGNED, rlc_mlp_predict(net, (const float *)offset_ptr(raw, 1), 4, y2, 3));
    EXPECT(RLC_ERR_MISALIGNED, rlc_mlp_predict(net, obs, 4, (float *)offset_ptr(raw, 2), 3));
    EXPECT(RLC_ERR_MISALIGNED, rlc_mlp_act(net, obs, 4, (uint32_t *)offset_ptr(raw, 1)));
    EXPECT(RLC_ERR_LENGTH, rlc_mlp_predict(net, obs, 3, y2, 3));
    EXPECT(RLC_ERR_LENGTH, rlc_mlp_predict(net, obs, 4, y2, 2));
    EXPECT(RLC_ERR_LENGTH, rlc_mlp_predict(net, obs, SIZE_MAX, y2, 3));
    memcpy(bad, obs, sizeof bad);
    bad[2] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, rlc_mlp_predict(net, bad, 4, y2, 3));
    EXPECT(RLC_ERR_NON_FINITE, rlc_mlp_act(net, bad, 4, &action));
    bad[2] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, rlc_mlp_predict(net, bad, 4, y2, 3));
    bad[2] = -(float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, rlc_mlp_act(net, bad, 4, &action));
    CHECK(y2[0] == 42.0f && y2[1] == 42.0f && y2[2] == 42.0f && action == 99);

    /* Parameters. */
    OK(rlc_mlp_param_count(net, &count));
    CHECK(count == sizeof params / sizeof params[0]);
    EXPECT(RLC_ERR_NULL, rlc_mlp_param_count(net, NULL));
    OK(rlc_mlp_params(net, params, count));
    EXPECT(RLC_ERR_LENGTH, rlc_mlp_params(net, params2, count - 1));
    EXPECT(RLC_ERR_NULL, rlc_mlp_params(net, NULL, count));
    memcpy(params2, params, sizeof params);
    params2[5] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, rlc_mlp_set_params(net, params2, count));
    EXPECT(RLC_ERR_LENGTH, rlc_mlp_set_params(net, params, count + 1));
    EXPECT(RLC_ERR_NULL, rlc_mlp_set_params(net, NULL, count));
    OK(rlc_mlp_params(net, params2, count));
    CHECK(memcmp(params, params2, sizeof params) == 0); /* refused: unchanged */

    /* Another type's object, and a moved object, are refused. */
    memcpy(mem_b, mem_a, size);
    EXPECT(RLC_ERR_MOVED, rlc_mlp_predict((rlc_mlp *)mem_b, obs, 4, y2, 3));
    EXPECT(RLC_ERR_MOVED, rlc_mlp_act((rlc_mlp *)mem_b, obs, 4, &action));
    memset(mem_b, 0, sizeof mem_b);
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_mlp_predict((rlc_mlp *)mem_b, obs, 4, y2, 3));

    /* Save: size query, too small, every pointer; bytes untouched. */
    OK(rlc_mlp_saved_size(net, &saved_len));
    EXPECT(RLC_ERR_NULL, rlc_mlp_saved_size(net, NULL));
    memset(bytes_a, 0xab, saved_len + 8);
    written = 12345;
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_mlp_save(net, bytes_a, saved_len - 1, &written));
    EXPECT(RLC_ERR_NULL, rlc_mlp_save(net, NULL, saved_len, &written));
    EXPECT(RLC_ERR_NULL, rlc_mlp_save(net, bytes_a, saved_len, NULL));
    CHECK(written == 12345 && bytes_a[0] == 0xab && bytes_a[saved_len - 1] == 0xab);
    OK(rlc_mlp_save(net, bytes_a, saved_len + 8, &written));
    CHECK(written == saved_len && bytes_a[saved_len] == 0xab);
    CHECK(memcmp(bytes_a, "RLCSAVE\x1a", 8) == 0);
    CHECK(read_u32(bytes_a + 8) == RLC_SAVE_FORMAT_VERSION);

    OK(rlc_saved_inspect(bytes_a, saved_len, &info));
    CHECK(info.kind == RLC_SAVED_POLICY && info.version == RLC_SAVE_FORMAT_VERSION);
    CHECK(info.size == saved_len && same_network(&info.network, &c));
    CHECK(info.replay_capacity == 0 && info.replay_len == 0 && info.prioritized == 0);
    EXPECT(RLC_ERR_NULL, rlc_saved_inspect(NULL, saved_len, &info));
    EXPECT(RLC_ERR_NULL, rlc_saved_inspect(bytes_a, saved_len, NULL));

    /* Load into a second network: bit-exact weights, identical outputs. */
    OK(rlc_mlp_init(&c, 2, mem_b, size, &net2));
    OK(rlc_mlp_load(net2, bytes_a, saved_len));
    OK(rlc_mlp_params(net2, params2, count));
    CHECK(memcmp(params, params2, sizeof params) == 0);
    OK(rlc_mlp_predict(net2, obs, 4, y2, 3));
    CHECK(memcmp(y, y2, sizeof y) == 0);

    /* Damaged bytes, each refused with its status, the network unchanged. */
    OK(rlc_mlp_init(&c, 3, mem_b, size, &net2));
    OK(rlc_mlp_params(net2, params, count));
    EXPECT(RLC_ERR_NULL, rlc_mlp_load(net2, NULL, saved_len));
    EXPECT(RLC_ERR_CORRUPT, rlc_mlp_load(net2, bytes_a, saved_len - 1)); /* truncated */
    EXPECT(RLC_ERR_CORRUPT, rlc_mlp_load(net2, bytes_a, 10));
    EXPECT(RLC_ERR_CORRUPT, rlc_mlp_load(net2, bytes_a, 0));
    EXPECT(RLC_ERR_CORRUPT, rlc_saved_inspect(bytes_a, saved_len / 2, &info));
    memcpy(bytes_b, bytes_a, saved_len);
    for (i = 0; i < saved_len * 8; i += 7) { /* bit flips everywhere */
        bytes_b[i / 8] ^= (uint8_t)(1u << (i % 8));
        if (i / 8 >= 8 && i / 8 < 12) {
            EXPECT(RLC_ERR_VERSION, rlc_mlp_load(net2, bytes_b, saved_len));
        } else {
            EXPECT(RLC_ERR_CORRUPT, rlc_mlp_load(net2, bytes_b, saved_len));
        }
        bytes_b[i / 8] ^= (uint8_t)(1u << (i % 8));
    }
    bytes_b[8] = RLC_SAVE_FORMAT_VERSION + 1; /* a future version, resealed */
    reseal(bytes_b, saved_len);
    EXPECT(RLC_ERR_VERSION, rlc_mlp_load(net2, bytes_b, saved_len));
    EXPECT(RLC_ERR_VERSION, rlc_saved_inspect(bytes_b, saved_len, &info));
    memcpy(bytes_b, bytes_a, saved_len);
    bytes_b[saved_len - 8] = 0x00, bytes_b[saved_len - 7] = 0x00; /* last weight: NaN */
    bytes_b[saved_len - 6] = 0xc0, bytes_b[saved_len - 5] = 0x7f;
    reseal(bytes_b, saved_len);
    EXPECT(RLC_ERR_NON_FINITE, rlc_mlp_load(net2, bytes_b, saved_len));
    other.layers[0].units = 17; /* wrong shape */
    OK(rlc_mlp_mem_size(&other, &n, &align));
    OK(rlc_mlp_init(&other, 1, mem_c, sizeof mem_c, &net));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_mlp_load(net, bytes_a, saved_len));
    other = small_mlp();
    other.layers[0].activation = RLC_ACTIVATION_RELU; /* same sizes, other function */
    OK(rlc_mlp_init(&other, 1, mem_c, sizeof mem_c, &net));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_mlp_load(net, bytes_a, saved_len));
    OK(rlc_mlp_params(net2, params2, count));
    CHECK(memcmp(params, params2, sizeof params) == 0);
    OK(rlc_mlp_load(net2, bytes_a, sizeof bytes_a)); /* longer input: fine */

    /* Export as C source. */
    net = (rlc_mlp *)mem_a;
    EXPECT(RLC_ERR_NULL, rlc_mlp_export_c_size(net, NULL, 3, &n));
    EXPECT(RLC_ERR_NULL, rlc_mlp_export_c_size(net, "pol", 3, NULL));
    EXPECT(RLC_ERR_INVALID_ARGUMENT, rlc_mlp_export_c_size(net, "1pol", 4, &n));
    EXPECT(RLC_ERR_INVALID_ARGUMENT, rlc_mlp_export_c_size(net, "po l", 4, &n));
    EXPECT(RLC_ERR_INVALID_ARGUMENT, rlc_mlp_export_c_size(net, "", 0, &n));
    OK(rlc_mlp_export_c_size(net, "pol", 3, &n));
    CHECK(n > 100 && n <= sizeof text);
    memset(text, 'x', sizeof text);
    written = 777;
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_mlp_export_c(net, "pol", 3, text, n - 1, &written));
    EXPECT(RLC_ERR_NULL, rlc_mlp_export_c(net, "pol", 3, NULL, n, &written));
    EXPECT(RLC_ERR_NULL, rlc_mlp_export_c(net, "pol", 3, text, n, NULL));
    CHECK(written == 777 && text[0] == 'x');
    OK(rlc_mlp_export_c(net, "pol", 3, text, n, &written));
    CHECK(written + 1 == n && text[written] == '\0' && strlen(text) == written);
    CHECK(strstr(text, "uint32_t pol_act(const float *obs)") != NULL);
    CHECK(strstr(text, "#define POL_INPUTS 4u") != NULL);
}

/* A DQN config that fails mem_size and init with `want`. */
static void refused_dqn_config(const rlc_dqn_config *c, rlc_status want, int line) {
    size_t size = 7, align = 7;
    rlc_agent *out = (rlc_agent *)offset_ptr(NULL, 0x40);
    rlc_counters counters;
    check_status(rlc_dqn_mem_size(c, &size, &align), want, "rlc_dqn_mem_size", __FILE__, line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_dqn_init(c, 1, mem_c, sizeof mem_c, &out), want, "rlc_dqn_init", __FILE__,
                 line);
    check_true(out == (rlc_agent *)offset_ptr(NULL, 0x40), "init output untouched", __FILE__, line);
    check_status(rlc_agent_counters((rlc_agent *)mem_c, &counters), RLC_ERR_NOT_INITIALIZED,
                 "counters after failed init", __FILE__, line);
}

static void dqn_configs(void) {
    rlc_dqn_config c, base = small_dqn();
    rlc_agent *agent = NULL;
    size_t size = 0, align = 0;

    EXPECT(RLC_ERR_NULL, rlc_dqn_config_default(NULL));
    OK(rlc_dqn_config_default(&c));
    CHECK(c.network.inputs == 4 && c.network.layer_count == 3 && c.replay_capacity == 80000);
    CHECK(c.batch_size == 32 && c.gamma == 0.95f && c.learning_rate.start == 0.002f);
    OK(rlc_dqn_mem_size(&base, &size, &align));
    CHECK(align == RLC_MEM_ALIGN && size <= sizeof mem_c);
    EXPECT(RLC_ERR_NULL, rlc_dqn_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_dqn_mem_size(&base, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_dqn_mem_size(&base, &size, NULL));
    /* A failed re-init over a live agent leaves no agent behind. */
    OK(rlc_dqn_init(&base, 1, mem_c, sizeof mem_c, &agent));

    c = base, c.network.layer_count = 0;
    refused_dqn_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__); /* zero layers */
    c = base, c.network.layers[0].units = 0;
    refused_dqn_config(&c, RLC_ERR_INVALID_SHAPE, __LINE__); /* zero units */
    c = base, c.network.layers[0].activation = 42;
    refused_dqn_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__); /* unknown activation */
    c = base, c.learning_rate.start = (float)NAN;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* NaN learning rate */
    c = base, c.learning_rate.kind = RLC_SCHEDULE_CONSTANT, c.learning_rate.start = -1e-3f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* negative learning rate */
    c = base, c.learning_rate.end = (float)INFINITY;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.replay_capacity = 0;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* capacity 0 */
    c = base, c.batch_size = c.replay_capacity + 1;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* batch > capacity */
    c = base, c.batch_size = 0;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.gamma = 1.5f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.gamma = (float)NAN;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.epsilon.start = 1.5f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.network.layers[1].units = 1;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* one action */
    c = base, c.network.layers[1].activation = RLC_ACTIVATION_TANH;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* Q outputs must be linear */
    c = base, c.train_every = 0;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.gradient_steps = 0;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.target_update_every = 0;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.target_update = RLC_TARGET_UPDATE_POLYAK, c.tau = 0.0f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.loss = RLC_LOSS_HUBER, c.huber_delta = (float)NAN;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.max_grad_norm = -1.0f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.double_dqn = 2;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.optimizer.beta1 = 1.0f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.optimizer.kind = RLC_OPTIMIZER_SGD, c.optimizer.nesterov = 5;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.optimizer.kind = 2;
    refused_dqn_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.epsilon.kind = 3;
    refused_dqn_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.epsilon.clock = 2;
    refused_dqn_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.target_update = 2;
    refused_dqn_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.loss = 2;
    refused_dqn_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    /* Prioritised replay: off by default with Schaul et al.'s values ready;
     * each bad value refused once it is on, ignored while it is off. */
    CHECK(base.prioritized == 0 && base.priority_alpha == 0.6f && base.priority_epsilon == 1e-6f);
    CHECK(base.priority_beta.kind == RLC_SCHEDULE_LINEAR && base.priority_beta.start == 0.4f);
    CHECK(base.priority_beta.end == 1.0f && base.priority_beta.clock == RLC_CLOCK_STEPS);
    {
        size_t uniform_size = 0, per_size = 0;
        c = base, c.prioritized = 1;
        OK(rlc_dqn_mem_size(&base, &uniform_size, &align));
        OK(rlc_dqn_mem_size(&c, &per_size, &align));
        /* The sum tree (2 floats a slot) and a batch's weights and slots. */
        CHECK(per_size == uniform_size + 4 * (2 * 64 + 2 * 8));
    }
    c = base, c.prioritized = 2;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.prioritized = 1, c.priority_alpha = -0.1f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* alpha < 0 */
    c = base, c.prioritized = 1, c.priority_alpha = (float)NAN;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.prioritized = 1, c.priority_beta.end = 1.5f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* beta > 1 */
    c = base, c.prioritized = 1, c.priority_beta.start = -0.5f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* beta < 0 */
    c = base, c.prioritized = 1, c.priority_epsilon = 0.0f;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* epsilon <= 0 */
    c = base, c.prioritized = 1, c.priority_epsilon = (float)INFINITY;
    refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.prioritized = 1, c.priority_beta.kind = 9;
    refused_dqn_config(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.priority_alpha = -1.0f, c.priority_beta.kind = 9, c.priority_epsilon = 0.0f;
    OK(rlc_dqn_mem_size(&c, &size, &align)); /* off: the fields are ignored */
    /* Petabytes of replay: a valid size on a 64-bit host (too large for the
     * buffer given), more than the address space on a 32-bit target. */
    c = base, c.replay_capacity = UINT32_MAX, c.batch_size = 32, c.network.inputs = 60000;
    if (sizeof(size_t) >= 8) {
        OK(rlc_dqn_mem_size(&c, &size, &align));
        CHECK(size > ((size_t)1 << 50));
        EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_dqn_init(&c, 1, mem_c, sizeof mem_c, &agent));
    } else {
        refused_dqn_config(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    }
}

static void dqn_agents(void) {
    rlc_dqn_config c = small_dqn(), got;
    rlc_agent *agent = NULL, *agent2 = NULL, *untouched = (rlc_agent *)offset_ptr(NULL, 0x80);
    rlc_mlp *policy = NULL;
    rlc_counters counters, before;
    rlc_saved_info info;
    size_t size = 0, align = 0, saved_len = 0, saved_len2 = 0, policy_len = 0, written = 0;
    size_t mlp_size = 0;
    float obs[3] = {0.1f, 0.2f, -0.3f}, next[3] = {0.2f, 0.1f, -0.2f}, bad[3], q[2], q2[2];
    float loss = -1.0f, eps = -1.0f;
    uint32_t action = 99, action2 = 98, updates = 99;
    unsigned char raw[64];
    int i;

    OK(rlc_dqn_mem_size(&c, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_dqn_init(NULL, 1, mem_a, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_dqn_init(&c, 1, NULL, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_dqn_init(&c, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_dqn_init(&c, 1, offset_ptr(mem_a, 4), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_dqn_init(&c, 1, mem_a, size - 1, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_dqn_init(&c, 1, mem_a, 0, &untouched));
    CHECK(untouched == (rlc_agent *)offset_ptr(NULL, 0x80));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_act_discrete((rlc_agent *)mem_a, obs, 3, &action));
    OK(rlc_dqn_init(&c, 1, mem_a, size, &agent));
    OK(rlc_dqn_config_of(agent, &got));
    CHECK(same_network(&got.network, &c.network) && got.batch_size == 8);

    /* act, act_greedy, q_values: pointers, lengths, non-finite values. */
    OK(rlc_agent_act_discrete(agent, obs, 3, &action));
    CHECK(action < 2);
    OK(rlc_agent_act_greedy_discrete(agent, obs, 3, &action));
    OK(rlc_agent_q_values(agent, obs, 3, q, 2));
    CHECK(q[action] >= q[1 - action]);
    action = 99;
    q2[0] = q2[1] = 42.0f;
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(NULL, obs, 3, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(agent, NULL, 3, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_discrete(agent, obs, 3, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_greedy_discrete(agent, NULL, 3, &action));
    EXPECT(RLC_ERR_NULL, rlc_agent_act_greedy_discrete(agent, obs, 3, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_q_values(agent, obs, 3, NULL, 2));
    EXPECT(RLC_ERR_MISALIGNED, rlc_agent_act_discrete((rlc_agent *)offset_ptr(mem_a, 2), obs, 3, &action));
    EXPECT(RLC_ERR_MISALIGNED, rlc_agent_act_discrete(agent, (const float *)offset_ptr(raw, 1), 3, &action));
    EXPECT(RLC_ERR_MISALIGNED, rlc_agent_act_discrete(agent, obs, 3, (uint32_t *)offset_ptr(raw, 3)));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_discrete(agent, obs, 2, &action));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_act_greedy_discrete(agent, obs, 4, &action));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_q_values(agent, obs, 3, q2, 3));
    memcpy(bad, obs, sizeof bad);
    bad[0] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_discrete(agent, bad, 3, &action));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_q_values(agent, bad, 3, q2, 2));
    bad[0] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_act_greedy_discrete(agent, bad, 3, &action));
    CHECK(action == 99 && q2[0] == 42.0f && q2[1] == 42.0f);
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_act_discrete((rlc_agent *)mem_b, obs, 3, &action));

    /* observe: every refusal changes nothing. */
    OK(rlc_agent_counters(agent, &before));
    EXPECT(RLC_ERR_INVALID_ACTION, rlc_agent_observe_discrete(agent, obs, 3, 2, 1.0f, next, 3, 0, 0));
    EXPECT(RLC_ERR_INVALID_ACTION, rlc_agent_observe_discrete(agent, obs, 3, UINT32_MAX, 1.0f, next, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 3, 1, (float)NAN, next, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 3, 1, (float)INFINITY, next, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 3, 1, -(float)INFINITY, next, 3, 0, 0));
    bad[0] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, bad, 3, 1, 1.0f, next, 3, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 3, 1, 1.0f, bad, 3, 0, 0));
    bad[0] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, rlc_agent_observe_discrete(agent, obs, 3, 1, 1.0f, bad, 3, 1, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT, rlc_agent_observe_discrete(agent, obs, 3, 1, 1.0f, next, 3, 2, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT, rlc_agent_observe_discrete(agent, obs, 3, 1, 1.0f, next, 3, 0, 7));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_observe_discrete(agent, obs, 2, 1, 1.0f, next, 3, 0, 0));
    EXPECT(RLC_ERR_LENGTH, rlc_agent_observe_discrete(agent, obs, 3, 1, 1.0f, next, 4, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(NULL, obs, 3, 1, 1.0f, next, 3, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(agent, NULL, 3, 1, 1.0f, next, 3, 0, 0));
    EXPECT(RLC_ERR_NULL, rlc_agent_observe_discrete(agent, obs, 3, 1, 1.0f, NULL, 3, 0, 0));
    OK(rlc_agent_counters(agent, &counters));
    CHECK(memcmp(&counters, &before, sizeof counters) == 0 && counters.steps == 0);
    EXPECT(RLC_ERR_NULL, rlc_agent_counters(agent, NULL));
    EXPECT(RLC_ERR_NULL, rlc_agent_counters(NULL, &counters));

    /* train_when_due before learning starts: nothing ran. */
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(agent, NULL, &loss));
    EXPECT(RLC_ERR_NULL, rlc_agent_train_when_due(agent, &updates, NULL));
    OK(rlc_agent_train_when_due(agent, &updates, &loss));
    CHECK(updates == 0 && loss == 0.0f);
    for (i = 0; i < 40; ++i) {
        obs[0] = (float)(i % 5) * 0.1f;
        OK(rlc_agent_act_discrete(agent, obs, 3, &action));
        OK(rlc_agent_observe_discrete(agent, obs, 3, action, (float)(action == (uint32_t)(i % 2)), next, 3,
                           (uint32_t)(i % 9 == 8), (uint32_t)(i % 13 == 12)));
        OK(rlc_agent_train_when_due(agent, &updates, &loss));
    }
    CHECK(updates == 1 && loss > 0.0f && isfinite(loss));
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.steps == 40 && counters.updates == 33 && counters.episodes == 4 + 3);
    EXPECT(RLC_ERR_NULL, rlc_agent_end_episode(NULL));
    OK(rlc_agent_end_episode(agent));
    OK(rlc_agent_counters(agent, &counters));
    CHECK(counters.episodes == 8);
    OK(rlc_agent_epsilon(agent, &eps));
    CHECK(eps > 0.9f && eps <= 1.0f);
    EXPECT(RLC_ERR_NULL, rlc_agent_epsilon(agent, NULL));

    /* Checkpoint: save, load into a fresh agent, same bytes and actions. */
    OK(rlc_agent_saved_size(agent, &saved_len));
    EXPECT(RLC_ERR_NULL, rlc_agent_saved_size(agent, NULL));
    memset(bytes_a, 0xcd, saved_len);
    written = 4321;
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_agent_save(agent, bytes_a, saved_len - 1, &written));
    EXPECT(RLC_ERR_NULL, rlc_agent_save(agent, NULL, saved_len, &written));
    EXPECT(RLC_ERR_NULL, rlc_agent_save(agent, bytes_a, saved_len, NULL));
    CHECK(written == 4321 && bytes_a[0] == 0xcd);
    OK(rlc_agent_save(agent, bytes_a, saved_len, &written));
    CHECK(written == saved_len);
    OK(rlc_saved_inspect(bytes_a, saved_len, &info));
    CHECK(info.kind == RLC_SAVED_DQN_CHECKPOINT && info.size == saved_len);
    /* 40 transitions in a replay of 64, no priorities. */
    CHECK(info.replay_capacity == 64 && info.replay_len == 40 && info.prioritized == 0);
    OK(rlc_dqn_init(&c, 77, mem_b, size, &agent2));
    OK(rlc_agent_load(agent2, bytes_a, saved_len));
    OK(rlc_agent_save(agent2, bytes_b, sizeof bytes_b, &saved_len2));
    CHECK(saved_len2 == saved_len && memcmp(bytes_a, bytes_b, saved_len) == 0);
    for (i = 0; i < 30; ++i) { /* the two continue identically */
        obs[1] = (float)(i % 4) * 0.2f;
        OK(rlc_agent_act_discrete(agent, obs, 3, &action));
        OK(rlc_agent_act_discrete(agent2, obs, 3, &action2));
        CHECK(action == action2);
        OK(rlc_agent_observe_discrete(agent, obs, 3, action, 0.5f, next, 3, 0, 0));
        OK(rlc_agent_observe_discrete(agent2, obs, 3, action2, 0.5f, next, 3, 0, 0));
        OK(rlc_agent_train_when_due(agent, &updates, &loss));
        OK(rlc_agent_train_when_due(agent2, &updates, &eps));
        CHECK(loss == eps);
    }
    OK(rlc_agent_q_values(agent, obs, 3, q, 2));
    OK(rlc_agent_q_values(agent2, obs, 3, q2, 2));
    CHECK(memcmp(q, q2, sizeof q) == 0);

    /* Damaged checkpoints: refused, the agent unchanged. */
    OK(rlc_dqn_init(&c, 5, mem_b, size, &agent2));
    OK(rlc_agent_save(agent2, bytes_b, sizeof bytes_b, &saved_len2));
    EXPECT(RLC_ERR_NULL, rlc_agent_load(agent2, NULL, saved_len));
    EXPECT(RLC_ERR_NULL, rlc_agent_load(NULL, bytes_a, saved_len));
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, saved_len - 1));
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, 27));
    for (i = 12; i < (int)saved_len; i += 97) {
        bytes_a[i] ^= 0x04;
        EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(agent2, bytes_a, saved_len));
        bytes_a[i] ^= 0x04;
    }
    bytes_a[8] ^= 0x02;
    EXPECT(RLC_ERR_VERSION, rlc_agent_load(agent2, bytes_a, saved_len));
    bytes_a[8] ^= 0x02;
    {
        size_t check_len = 0;
        OK(rlc_agent_save(agent2, bytes_a + saved_len, sizeof bytes_a - saved_len, &check_len));
        CHECK(check_len == saved_len2 && memcmp(bytes_a + saved_len, bytes_b, saved_len2) == 0);
    }
    /* Another capacity: the sizes do not match. */
    {
        rlc_dqn_config other = c;
        rlc_agent *agent3 = NULL;
        other.replay_capacity = 65;
        OK(rlc_dqn_init(&other, 1, mem_c, sizeof mem_c, &agent3));
        EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
        other = c;
        other.network.layers[0].units = 9;
        OK(rlc_dqn_init(&other, 1, mem_c, sizeof mem_c, &agent3));
        EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(agent3, bytes_a, saved_len));
    }

    /* The policy alone: loads into an rlc_mlp and acts as the agent does;
     * it is not a checkpoint. */
    OK(rlc_agent_policy_saved_size(agent, &policy_len));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_agent_save_policy(agent, bytes_b, policy_len - 1, &written));
    OK(rlc_agent_save_policy(agent, bytes_b, sizeof bytes_b, &written));
    CHECK(written == policy_len);
    EXPECT(RLC_ERR_WRONG_KIND, rlc_agent_load(agent2, bytes_b, policy_len));
    OK(rlc_saved_inspect(bytes_b, policy_len, &info));
    CHECK(info.kind == RLC_SAVED_POLICY && same_network(&info.network, &c.network));
    CHECK(info.replay_capacity == 0 && info.replay_len == 0 && info.prioritized == 0);
    OK(rlc_mlp_mem_size(&info.network, &mlp_size, &align));
    OK(rlc_mlp_init(&info.network, 0, mem_c, sizeof mem_c, &policy));
    OK(rlc_mlp_load(policy, bytes_b, policy_len));
    for (i = 0; i < 50; ++i) {
        obs[0] = (float)i * 0.03f - 0.7f;
        obs[2] = (float)(i % 7) * 0.1f;
        OK(rlc_agent_act_greedy_discrete(agent, obs, 3, &action));
        OK(rlc_mlp_act(policy, obs, 3, &action2));
        CHECK(action == action2);
        OK(rlc_agent_q_values(agent, obs, 3, q, 2));
        OK(rlc_mlp_predict(policy, obs, 3, q2, 2));
        CHECK(memcmp(q, q2, sizeof q) == 0);
    }
    /* A whole checkpoint also loads as a policy. */
    OK(rlc_agent_save(agent, bytes_a, sizeof bytes_a, &written));
    OK(rlc_mlp_load(policy, bytes_a, written));

    /* Wrong object types and moved memory. */
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_act_discrete((rlc_agent *)policy, obs, 3, &action));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_mlp_act((rlc_mlp *)agent, obs, 3, &action));
    memcpy(mem_b, mem_a, size);
    EXPECT(RLC_ERR_MOVED, rlc_agent_act_discrete((rlc_agent *)mem_b, obs, 3, &action));
    EXPECT(RLC_ERR_MOVED, rlc_agent_observe_discrete((rlc_agent *)mem_b, obs, 3, 0, 0.0f, next, 3, 0, 0));
}

/* Saves the agent's whole checkpoint to `out` (networks, optimizer
 * moments and step count, counters, updates due, generator, replay). */
static size_t checkpoint(const rlc_agent *agent, uint8_t *out, size_t len) {
    size_t size = 0, written = 0;
    OK(rlc_agent_saved_size(agent, &size));
    CHECK(size <= len);
    OK(rlc_agent_save(agent, out, len, &written));
    CHECK(written == size);
    return written;
}

/* A prioritised agent through the C API: its config reads back, it trains,
 * its checkpoint (with the priorities) resumes bit for bit in another
 * prioritised agent and is refused by a uniform one (and the other way
 * round), and its memory was enough. */
static void dqn_prioritized(void) {
    rlc_dqn_config c = small_dqn(), uniform = small_dqn(), got;
    rlc_agent *agent = NULL, *copy = NULL, *plain = NULL;
    rlc_saved_info info;
    size_t size = 0, align = 0, len = 0, len2 = 0, plain_len = 0;
    float obs[3] = {0.1f, 0.2f, -0.3f}, next[3] = {0.2f, 0.1f, -0.2f}, loss = 0.0f, loss2 = 0.0f;
    uint32_t action = 0, action2 = 0, updates = 0;
    int i;

    c.prioritized = 1;
    c.priority_alpha = 0.7f;
    c.priority_beta.steps = 50;
    OK(rlc_dqn_mem_size(&c, &size, &align));
    OK(rlc_dqn_init(&c, 3, mem_a, size, &agent));
    OK(rlc_dqn_config_of(agent, &got));
    CHECK(got.prioritized == 1 && got.priority_alpha == 0.7f && got.priority_beta.steps == 50);
    for (i = 0; i < 60; ++i) {
        obs[0] = (float)(i % 5) * 0.1f;
        OK(rlc_agent_act_discrete(agent, obs, 3, &action));
        OK(rlc_agent_observe_discrete(agent, obs, 3, action, (float)(action == (uint32_t)(i % 2)), next, 3,
                           (uint32_t)(i % 9 == 8), 0));
        OK(rlc_agent_train_when_due(agent, &updates, &loss));
    }
    CHECK(updates == 1 && loss > 0.0f && isfinite(loss));
    len = checkpoint(agent, bytes_a, sizeof bytes_a);
    OK(rlc_dqn_init(&c, 99, mem_b, size, &copy));
    OK(rlc_agent_load(copy, bytes_a, len));
    len2 = checkpoint(copy, bytes_b, sizeof bytes_b);
    CHECK(len2 == len && memcmp(bytes_a, bytes_b, len) == 0);
    for (i = 0; i < 40; ++i) { /* the same batches, priorities and losses */
        obs[1] = (float)(i % 4) * 0.2f;
        OK(rlc_agent_act_discrete(agent, obs, 3, &action));
        OK(rlc_agent_act_discrete(copy, obs, 3, &action2));
        CHECK(action == action2);
        OK(rlc_agent_observe_discrete(agent, obs, 3, action, (float)(i % 3), next, 3, 0, 0));
        OK(rlc_agent_observe_discrete(copy, obs, 3, action2, (float)(i % 3), next, 3, 0, 0));
        OK(rlc_agent_train_when_due(agent, &updates, &loss));
        OK(rlc_agent_train_when_due(copy, &updates, &loss2));
        CHECK(loss == loss2);
    }
    len = checkpoint(agent, bytes_a, sizeof bytes_a);
    len2 = checkpoint(copy, bytes_b, sizeof bytes_b);
    CHECK(len2 == len && memcmp(bytes_a, bytes_b, len) == 0);
    /* 100 transitions filled the 64 slots; inspect says it needs PER. */
    OK(rlc_saved_inspect(bytes_a, len, &info));
    CHECK(info.kind == RLC_SAVED_DQN_CHECKPOINT && info.prioritized == 1);
    CHECK(info.replay_capacity == 64 && info.replay_len == 64);

    OK(rlc_dqn_init(&uniform, 3, mem_c, sizeof mem_c, &plain));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(plain, bytes_a, len));
    plain_len = checkpoint(plain, bytes_b, sizeof bytes_b);
    OK(rlc_saved_inspect(bytes_b, plain_len, &info));
    CHECK(info.prioritized == 0 && info.replay_capacity == 64 && info.replay_len == 0);
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_agent_load(copy, bytes_b, plain_len));
    bytes_a[len - 8] ^= 0x01; /* a priority's bit */
    EXPECT(RLC_ERR_CORRUPT, rlc_agent_load(copy, bytes_a, len));

    /* The sizes docs/c-api.md gives: prioritised replay adds 8 bytes per
     * replay slot and 8 per batch row to the agent's memory, and 4 per
     * transition held and 20 more to a checkpoint. */
    OK(rlc_dqn_mem_size(&uniform, &plain_len, &align));
    CHECK(size == plain_len + 8 * 64 + 8 * 8);
    OK(rlc_dqn_init(&c, 3, mem_b, size, &copy));
    for (i = 0; i < 5; ++i) {
        OK(rlc_agent_observe_discrete(plain, obs, 3, 0, 0.5f, next, 3, 0, 0));
        OK(rlc_agent_observe_discrete(copy, obs, 3, 0, 0.5f, next, 3, 0, 0));
    }
    CHECK(checkpoint(copy, bytes_a, sizeof bytes_a) ==
          checkpoint(plain, bytes_b, sizeof bytes_b) + 4 * 5 + 20);
}

/* An update that diverges is refused with RLC_ERR_DIVERGED, writes no
 * output, and leaves every byte of the agent's checkpoint as it was; asked
 * again, it is refused again the same way. Two causes: rewards so large
 * that the squared error overflows; and, with one transition per batch, a
 * reward of 1.5e19, whose squared error (2.25e38) is finite but whose
 * gradient (3e19) squared overflows Adam's second moment (an update the
 * library used to take, leaving an infinite moment). */
static void divergence(void) {
    const float rewards[2] = {3.0e38f, 1.5e19f};
    float obs[3] = {0.5f, -0.5f, 0.25f}, loss = 123.0f;
    unsigned k;
    int i;

    for (k = 0; k < 2; ++k) {
        rlc_dqn_config c = small_dqn();
        rlc_agent *agent = NULL;
        uint32_t updates = 77;
        size_t len, len2;
        int attempt;
        c.learning_starts = 8;
        c.batch_size = k == 0 ? 8 : 1;
        OK(rlc_dqn_init(&c, 9, mem_a, sizeof mem_a, &agent));
        for (i = 0; i < 8; ++i) {
            uint32_t action = 0;
            OK(rlc_agent_act_discrete(agent, obs, 3, &action));
            OK(rlc_agent_observe_discrete(agent, obs, 3, action, rewards[k], obs, 3, 1, 0));
            if (i < 7) {
                OK(rlc_agent_train_when_due(agent, &updates, &loss));
                CHECK(updates == 0);
            }
        }
        updates = 77;
        loss = 123.0f;
        len = checkpoint(agent, bytes_a, sizeof bytes_a);
        for (attempt = 0; attempt < 2; ++attempt) {
            EXPECT(RLC_ERR_DIVERGED, rlc_agent_train_when_due(agent, &updates, &loss));
            CHECK(updates == 77 && loss == 123.0f);
            len2 = checkpoint(agent, bytes_b, sizeof bytes_b);
            CHECK(len2 == len && memcmp(bytes_a, bytes_b, len) == 0);
        }
    }
}

static unsigned paths_available;

/* Every kernel path this CPU runs can be forced and gives the same bits;
 * unknown codes and paths the CPU lacks are refused with nothing changed. */
static void kernel_paths(void) {
    rlc_mlp_config c = small_mlp();
    rlc_mlp *net = NULL;
    size_t size = 0, align = 0;
    float obs[4] = {0.1f, -0.2f, 0.3f, 0.05f}, want[3], y[3];
    uint32_t path, before = rlc_kernel_path(), available = 0;

    CHECK(rlc_kernel_path_available(before) == 1);
    CHECK(strcmp(rlc_kernel_path_name(99), "unknown") == 0);
    CHECK(rlc_kernel_path_available(99) == 0);
    EXPECT(RLC_ERR_UNKNOWN_CODE, rlc_kernel_path_force(99));
    CHECK(rlc_kernel_path() == before);
    OK(rlc_mlp_mem_size(&c, &size, &align));
    OK(rlc_mlp_init(&c, 7, mem_a, size, &net));
    OK(rlc_mlp_predict(net, obs, 4, want, 3));
    for (path = RLC_KERNEL_PORTABLE; path <= RLC_KERNEL_ARM_VFP; ++path) {
        CHECK(strcmp(rlc_kernel_path_name(path), "unknown") != 0);
        if (!rlc_kernel_path_available(path)) {
            EXPECT(RLC_ERR_INVALID_ARGUMENT, rlc_kernel_path_force(path));
            CHECK(rlc_kernel_path() == before);
            continue;
        }
        available += 1;
        OK(rlc_kernel_path_force(path));
        CHECK(rlc_kernel_path() == path);
        OK(rlc_mlp_predict(net, obs, 4, y, 3));
        CHECK(memcmp(y, want, sizeof y) == 0);
    }
    CHECK(available >= 1);
    OK(rlc_kernel_path_force(RLC_KERNEL_AUTO));
    CHECK(rlc_kernel_path() == before);
    paths_available = available;
}

int main(void) {
    heap_calls = 0;
    heap_watching = 1;
    versions();
    kernel_paths();
    mlp_configs();
    mlp_objects();
    dqn_configs();
    dqn_agents();
    dqn_prioritized();
    divergence();
    heap_watching = 0;
    printf("kernel paths: %s runs; %u available\n", rlc_kernel_path_name(rlc_kernel_path()),
           paths_available);
    if (heap_hooks_active()) {
        printf("allocator calls during the API tests: %lu\n", heap_calls);
        CHECK(heap_calls == 0);
    } else {
        printf("allocator not interposed in this build (sanitizer or Valgrind run)\n");
    }
    return checks_finish();
}
