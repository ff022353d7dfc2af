/* The C API of the actor-critic agents (rlc_ddpg_*, rlc_td3_*, rlc_sac_*): every
 * status they can return, provoked through each entry point that returns
 * it, with outputs checked untouched on failure; invalid configurations
 * (shared parts, then each agent's own); the verbs over continuous actions;
 * the saved actor run by an rlc_mlp with the documented action mapping;
 * checkpoints resumed bit for bit; saved bytes truncated, bit-flipped, of
 * another version, of another shape and of another kind. The allocator is
 * watched throughout (in the build with heap hooks). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "heap_hooks.h"
#include "rlcore.h"
#include "test_util.h"

#define MEM_WORDS (1u << 17) /* 1 MiB per buffer */
#define OBS 3
#define ACT 2

static uint64_t mem_a[MEM_WORDS], mem_b[MEM_WORDS], mem_c[MEM_WORDS];
static uint8_t bytes_a[1u << 18], bytes_b[1u << 18], other_kind[1u << 18];
static size_t other_kind_len = 0;
/* What saved_policy measured, printed once the allocator is not watched. */
static unsigned long policy_mismatches[3];
static float policy_worst[3];

/* The action box of every small agent here: deliberately not symmetric. */
static const float LOW[ACT] = {-2.0f, 0.0f}, HIGH[ACT] = {2.0f, 1.0f};

static void layer(rlc_mlp_config *c, unsigned i, uint32_t units, uint32_t activation) {
    c->layers[i].units = units;
    c->layers[i].activation = activation;
    c->layers[i].init = RLC_INIT_XAVIER_UNIFORM;
    c->layers[i].init_limit = 0.0f;
    c->layers[i].dropout = 0.0f;
}

/* inputs -> hidden ReLU -> outputs. */
static rlc_mlp_config mlp(uint32_t inputs, uint32_t hidden, uint32_t outputs, uint32_t activation) {
    rlc_mlp_config c;
    memset(&c, 0, sizeof c);
    c.inputs = inputs;
    c.layer_count = 2;
    layer(&c, 0, hidden, RLC_ACTIVATION_RELU);
    layer(&c, 1, outputs, activation);
    return c;
}

static rlc_critic_config concat_critic(void) {
    rlc_critic_config c;
    memset(&c, 0, sizeof c);
    c.form = RLC_CRITIC_CONCAT;
    c.state_dim = OBS;
    c.trunk = mlp(OBS + ACT, 16, 1, RLC_ACTIVATION_LINEAR);
    return c;
}

static rlc_critic_config branched_critic(void) {
    rlc_critic_config c;
    memset(&c, 0, sizeof c);
    c.form = RLC_CRITIC_BRANCHED;
    c.state = mlp(OBS, 8, 8, RLC_ACTIVATION_RELU);
    c.state.layer_count = 1; /* 3 -> 8 ReLU */
    c.action = mlp(ACT, 8, 8, RLC_ACTIVATION_RELU);
    c.action.layer_count = 1;
    c.trunk = mlp(16, 16, 1, RLC_ACTIVATION_LINEAR);
    return c;
}

static rlc_action_bounds box(void) {
    rlc_action_bounds b;
    memset(&b, 0, sizeof b);
    b.dims = ACT;
    memcpy(b.low, LOW, sizeof LOW);
    memcpy(b.high, HIGH, sizeof HIGH);
    return b;
}

static rlc_schedule constant(float value) {
    rlc_schedule s;
    memset(&s, 0, sizeof s);
    s.kind = RLC_SCHEDULE_CONSTANT;
    s.clock = RLC_CLOCK_STEPS;
    s.start = value;
    s.end = value;
    s.decay = 1.0f;
    return s;
}

/* DDPG with a branched critic and Ornstein-Uhlenbeck noise. */
static rlc_ddpg_config small_ddpg(void) {
    rlc_ddpg_config c;
    rlc_ddpg_config_default(&c);
    c.actor = mlp(OBS, 16, ACT, RLC_ACTIVATION_TANH);
    c.critic = branched_critic();
    c.action_bounds = box();
    c.replay_capacity = 64;
    c.batch_size = 8;
    c.learning_starts = 8;
    c.random_steps = 4;
    c.actor_learning_rate = constant(1e-3f);
    c.critic_learning_rate = constant(1e-3f);
    c.exploration.noise = RLC_NOISE_ORNSTEIN_UHLENBECK;
    c.exploration.std_dev = 0.3f;
    c.exploration.theta = 0.15f;
    c.exploration.dt = 0.1f;
    c.exploration.epsilon = constant(1.0f);
    c.exploration.epsilon_use = RLC_EPSILON_SCALE;
    return c;
}

static rlc_td3_config small_td3(void) {
    rlc_td3_config c;
    rlc_td3_config_default(&c);
    c.actor = mlp(OBS, 16, ACT, RLC_ACTIVATION_TANH);
    c.critic = concat_critic();
    c.action_bounds = box();
    c.replay_capacity = 64;
    c.batch_size = 8;
    c.learning_starts = 8;
    c.random_steps = 4;
    c.policy_delay = 3;
    return c;
}

static rlc_sac_config small_sac(void) {
    rlc_sac_config c;
    rlc_sac_config_default(&c);
    c.actor = mlp(OBS, 16, 2 * ACT, RLC_ACTIVATION_LINEAR);
    c.critic = concat_critic();
    c.action_bounds = box();
    c.replay_capacity = 64;
    c.batch_size = 8;
    c.learning_starts = 8;
    c.random_steps = 4;
    return c;
}

static int same_network(const rlc_mlp_config *a, const rlc_mlp_config *b) {
    return a->inputs == b->inputs && a->layer_count == b->layer_count &&
           a->layer_count <= RLC_MAX_LAYERS &&
           memcmp(a->layers, b->layers, a->layer_count * sizeof a->layers[0]) == 0;
}

static int in_box(const float a[ACT]) {
    return a[0] >= LOW[0] && a[0] <= HIGH[0] && a[1] >= LOW[1] && a[1] <= HIGH[1];
}

/* ---- configurations ---------------------------------------------------- */

/* Pointers to the fields the three configs share. */
typedef struct {
    rlc_mlp_config *actor;
    rlc_critic_config *critic;
    rlc_action_bounds *bounds;
    uint32_t *replay_capacity, *batch_size, *train_every, *gradient_steps;
    float *gamma, *tau, *max_grad_norm;
    rlc_optimizer *optimizer;
    rlc_schedule *actor_lr, *critic_lr;
} shared_fields;

#define SHARED_FIELDS(c)                                                                        \
    {&(c).actor,          &(c).critic,         &(c).action_bounds,        &(c).replay_capacity, \
     &(c).batch_size,     &(c).train_every,    &(c).gradient_steps,       &(c).gamma,           \
     &(c).tau,            &(c).max_grad_norm,  &(c).optimizer,            &(c).actor_learning_rate, \
     &(c).critic_learning_rate}

/* Applies invalid case `i` of the shared fields and returns the status it
 * must give, or RLC_OK when there are no more cases. */
static rlc_status shared_case(int i, shared_fields f) {
    switch (i) {
    case 0: f.actor->layer_count = 0; return RLC_ERR_INVALID_SHAPE; /* zero layers */
    case 1: f.actor->layer_count = RLC_MAX_LAYERS + 1; return RLC_ERR_INVALID_SHAPE;
    case 2: f.actor->layers[0].units = 0; return RLC_ERR_INVALID_SHAPE; /* zero units */
    case 3: f.actor->layers[0].activation = 42; return RLC_ERR_UNKNOWN_CODE;
    case 4: f.actor->layers[1].init = 9; return RLC_ERR_UNKNOWN_CODE;
    case 5: f.actor->inputs = OBS + 1; return RLC_ERR_INVALID_CONFIG; /* not the critic's */
    case 6: f.critic->form = 2; return RLC_ERR_UNKNOWN_CODE;
    case 7: f.critic->trunk.layer_count = 0; return RLC_ERR_INVALID_SHAPE;
    case 8: f.critic->trunk.layers[0].units = 0; return RLC_ERR_INVALID_SHAPE;
    case 9: f.critic->trunk.layers[1].units = 2; return RLC_ERR_INVALID_SHAPE; /* 1 output */
    case 10: f.critic->trunk.layers[0].activation = 99; return RLC_ERR_UNKNOWN_CODE;
    case 11: f.bounds->dims = 0; return RLC_ERR_INVALID_CONFIG;
    case 12: f.bounds->dims = RLC_MAX_ACTOR_ACTION_DIMS + 1; return RLC_ERR_INVALID_CONFIG;
    case 13: f.bounds->dims = 1; return RLC_ERR_INVALID_CONFIG; /* not the actor's */
    case 14: f.bounds->low[1] = f.bounds->high[1]; return RLC_ERR_INVALID_CONFIG; /* low = high */
    case 15: f.bounds->low[0] = 3.0f; return RLC_ERR_INVALID_CONFIG; /* low > high */
    case 16: f.bounds->high[0] = (float)NAN; return RLC_ERR_INVALID_CONFIG;
    case 17: f.bounds->low[1] = -(float)INFINITY; return RLC_ERR_INVALID_CONFIG;
    case 18: *f.replay_capacity = 0; return RLC_ERR_INVALID_CONFIG; /* capacity 0 */
    case 19: *f.batch_size = *f.replay_capacity + 1; return RLC_ERR_INVALID_CONFIG;
    case 20: *f.batch_size = 0; return RLC_ERR_INVALID_CONFIG;
    case 21: *f.gamma = 1.5f; return RLC_ERR_INVALID_CONFIG;
    case 22: *f.gamma = (float)NAN; return RLC_ERR_INVALID_CONFIG;
    case 23: *f.tau = 0.0f; return RLC_ERR_INVALID_CONFIG;
    case 24: *f.tau = 1.5f; return RLC_ERR_INVALID_CONFIG;
    case 25: *f.train_every = 0; return RLC_ERR_INVALID_CONFIG;
    case 26: *f.gradient_steps = 0; return RLC_ERR_INVALID_CONFIG;
    case 27: *f.max_grad_norm = -1.0f; return RLC_ERR_INVALID_CONFIG;
    case 28: *f.max_grad_norm = (float)INFINITY; return RLC_ERR_INVALID_CONFIG;
    case 29: f.actor_lr->start = (float)NAN; return RLC_ERR_INVALID_CONFIG; /* NaN rate */
    case 30: *f.actor_lr = constant(-1e-3f); return RLC_ERR_INVALID_CONFIG; /* negative */
    case 31:
        f.critic_lr->kind = RLC_SCHEDULE_LINEAR, f.critic_lr->end = (float)INFINITY;
        return RLC_ERR_INVALID_CONFIG;
    case 32: *f.critic_lr = constant(-0.5f); return RLC_ERR_INVALID_CONFIG;
    case 33: /* the learning rates share one clock */
        f.critic_lr->clock = RLC_CLOCK_EPISODES;
        return RLC_ERR_INVALID_CONFIG;
    case 34: f.actor_lr->kind = 3; return RLC_ERR_UNKNOWN_CODE;
    case 35: f.critic_lr->clock = 2; return RLC_ERR_UNKNOWN_CODE;
    case 36:
        f.actor_lr->kind = RLC_SCHEDULE_EXPONENTIAL, f.actor_lr->decay = 0.0f;
        return RLC_ERR_INVALID_CONFIG;
    case 37: f.optimizer->kind = 2; return RLC_ERR_UNKNOWN_CODE;
    case 38: f.optimizer->beta1 = 1.0f; return RLC_ERR_INVALID_CONFIG;
    case 39: f.optimizer->eps = 0.0f; return RLC_ERR_INVALID_CONFIG;
    case 40:
        f.optimizer->kind = RLC_OPTIMIZER_SGD, f.optimizer->nesterov = 5;
        return RLC_ERR_INVALID_CONFIG;
    case 41: f.optimizer->weight_decay = -1.0f; return RLC_ERR_INVALID_CONFIG;
    default: return RLC_OK;
    }
}

/* A DDPG config that fails mem_size and init with `want`, init leaving *out
 * untouched and the memory without an agent. */
static void refused_ddpg(const rlc_ddpg_config *c, rlc_status want, int line) {
    size_t size = 7, align = 7;
    rlc_agent *out = (rlc_agent *)offset_ptr(NULL, 0x40);
    rlc_counters counters;
    check_status(rlc_ddpg_mem_size(c, &size, &align), want, "rlc_ddpg_mem_size", __FILE__, line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_ddpg_init(c, 1, mem_c, sizeof mem_c, &out), want, "rlc_ddpg_init", __FILE__,
                 line);
    check_true(out == (rlc_agent *)offset_ptr(NULL, 0x40), "init output untouched", __FILE__, line);
    check_status(rlc_agent_counters((rlc_agent *)mem_c, &counters), RLC_ERR_NOT_INITIALIZED,
                 "counters after failed init", __FILE__, line);
}

static void refused_td3(const rlc_td3_config *c, rlc_status want, int line) {
    size_t size = 7, align = 7;
    rlc_agent *out = (rlc_agent *)offset_ptr(NULL, 0x40);
    rlc_counters counters;
    check_status(rlc_td3_mem_size(c, &size, &align), want, "rlc_td3_mem_size", __FILE__, line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_td3_init(c, 1, mem_c, sizeof mem_c, &out), want, "rlc_td3_init", __FILE__,
                 line);
    check_true(out == (rlc_agent *)offset_ptr(NULL, 0x40), "init output untouched", __FILE__, line);
    check_status(rlc_agent_counters((rlc_agent *)mem_c, &counters), RLC_ERR_NOT_INITIALIZED,
                 "counters after failed init", __FILE__, line);
}

static void refused_sac(const rlc_sac_config *c, rlc_status want, int line) {
    size_t size = 7, align = 7;
    rlc_agent *out = (rlc_agent *)offset_ptr(NULL, 0x40);
    rlc_counters counters;
    check_status(rlc_sac_mem_size(c, &size, &align), want, "rlc_sac_mem_size", __FILE__, line);
    check_true(size == 7 && align == 7, "size query outputs untouched", __FILE__, line);
    check_status(rlc_sac_init(c, 1, mem_c, sizeof mem_c, &out), want, "rlc_sac_init", __FILE__,
                 line);
    check_true(out == (rlc_agent *)offset_ptr(NULL, 0x40), "init output untouched", __FILE__, line);
    check_status(rlc_agent_counters((rlc_agent *)mem_c, &counters), RLC_ERR_NOT_INITIALIZED,
                 "counters after failed init", __FILE__, line);
}

/* The shared cases, then the exploration's and the loss's (DDPG and TD3). */
#define EXPLORATION_CASES(T, base)                                                            \
    do {                                                                                       \
        rlc_##T##_config c;                                                                    \
        int i;                                                                                 \
        rlc_status want;                                                                       \
        for (i = 0;; ++i) {                                                                    \
            shared_fields f = SHARED_FIELDS(c);                                                \
            c = (base);                                                                        \
            want = shared_case(i, f);                                                          \
            if (want == RLC_OK) {                                                              \
                break;                                                                         \
            }                                                                                  \
            refused_##T(&c, want, 1000 + i); /* "line" 1000 + i: shared case i */             \
        }                                                                                      \
        c = (base), c.actor.layers[1].activation = RLC_ACTIVATION_LINEAR;                      \
        refused_##T(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* the actor's output is tanh */    \
        c = (base), c.exploration.noise = 3;                                                   \
        refused_##T(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);                                       \
        c = (base), c.exploration.epsilon_use = 2;                                             \
        refused_##T(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);                                       \
        c = (base), c.exploration.noise = RLC_NOISE_GAUSSIAN, c.exploration.std_dev = -0.1f;   \
        refused_##T(&c, RLC_ERR_INVALID_CONFIG, __LINE__);                                     \
        c = (base), c.exploration.noise = RLC_NOISE_ORNSTEIN_UHLENBECK;                        \
        c.exploration.dt = 0.0f;                                                               \
        refused_##T(&c, RLC_ERR_INVALID_CONFIG, __LINE__);                                     \
        c = (base), c.exploration.noise = RLC_NOISE_ORNSTEIN_UHLENBECK;                        \
        c.exploration.theta = (float)NAN;                                                      \
        refused_##T(&c, RLC_ERR_INVALID_CONFIG, __LINE__);                                     \
        c = (base), c.exploration.epsilon.start = 1.5f;                                        \
        refused_##T(&c, RLC_ERR_INVALID_CONFIG, __LINE__);                                     \
        c = (base), c.exploration.epsilon.clock = 2;                                           \
        refused_##T(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);                                       \
        c = (base), c.loss = 2;                                                                \
        refused_##T(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);                                       \
        c = (base), c.loss = RLC_LOSS_HUBER, c.huber_delta = (float)NAN;                       \
        refused_##T(&c, RLC_ERR_INVALID_CONFIG, __LINE__);                                     \
        c = (base), c.loss = RLC_LOSS_HUBER, c.huber_delta = 0.0f;                             \
        refused_##T(&c, RLC_ERR_INVALID_CONFIG, __LINE__);                                     \
    } while (0)

static void ddpg_configs(void) {
    rlc_ddpg_config c, base = small_ddpg(), got;
    rlc_agent *agent = NULL, *untouched = (rlc_agent *)offset_ptr(NULL, 0x80);
    size_t size = 0, align = 0;
    unsigned char raw[sizeof(rlc_ddpg_config) + 8];
    float eps = -1.0f;

    EXPECT(RLC_ERR_NULL, rlc_ddpg_config_default(NULL));
    OK(rlc_ddpg_config_default(&c)); /* the seed's Pendulum row */
    CHECK(c.actor.inputs == 3 && c.actor.layer_count == 3 && c.actor.layers[0].units == 256);
    CHECK(c.actor.layers[2].units == 1 && c.actor.layers[2].activation == RLC_ACTIVATION_TANH);
    CHECK(c.critic.form == RLC_CRITIC_BRANCHED && c.critic.state.layers[1].units == 32);
    CHECK(c.critic.action.layers[0].units == 32 && c.critic.trunk.inputs == 64);
    CHECK(c.action_bounds.dims == 1 && c.action_bounds.low[0] == -2.0f);
    CHECK(c.action_bounds.high[0] == 2.0f && c.replay_capacity == 1000000);
    CHECK(c.batch_size == 64 && c.gamma == 0.99f && c.tau == 0.001f && c.learning_starts == 65);
    CHECK(c.actor_learning_rate.kind == RLC_SCHEDULE_EXPONENTIAL);
    CHECK(c.actor_learning_rate.start == 1e-4f && c.actor_learning_rate.decay == 0.99995f);
    CHECK(c.critic_learning_rate.start == 1e-3f);
    CHECK(c.actor_learning_rate.clock == RLC_CLOCK_EPISODES);
    CHECK(c.exploration.noise == RLC_NOISE_GAUSSIAN && c.exploration.std_dev == 1.0f);
    CHECK(c.exploration.epsilon_use == RLC_EPSILON_GATE && c.exploration.epsilon.end == 0.01f);
    CHECK(c.optimizer.kind == RLC_OPTIMIZER_ADAM && c.loss == RLC_LOSS_MSE);
    OK(rlc_ddpg_mem_size(&c, &size, &align)); /* the defaults are valid */
    CHECK(size > 36000000 && align == RLC_MEM_ALIGN); /* a replay of 10^6 x 9 floats */

    OK(rlc_ddpg_mem_size(&base, &size, &align));
    CHECK(size <= sizeof mem_a);
    EXPECT(RLC_ERR_NULL, rlc_ddpg_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_ddpg_mem_size(&base, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_ddpg_mem_size(&base, &size, NULL));
    memcpy(raw + 1, &base, sizeof base);
    EXPECT(RLC_ERR_MISALIGNED,
           rlc_ddpg_mem_size((const rlc_ddpg_config *)offset_ptr(raw, 1), &size, &align));
    EXPECT(RLC_ERR_MISALIGNED, rlc_ddpg_mem_size(&base, &size, (size_t *)offset_ptr(&align, 1)));

    /* init: every pointer, the size, the alignment. */
    EXPECT(RLC_ERR_NULL, rlc_ddpg_init(NULL, 1, mem_a, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_ddpg_init(&base, 1, NULL, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_ddpg_init(&base, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_ddpg_init(&base, 1, offset_ptr(mem_a, 4), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_ddpg_init(&base, 1, mem_a, size - 1, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_ddpg_init(&base, 1, mem_a, 0, &untouched));
    CHECK(untouched == (rlc_agent *)offset_ptr(NULL, 0x80));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_end_episode((rlc_agent *)mem_a));
    OK(rlc_ddpg_init(&base, 1, mem_a, size, &agent));
    CHECK((void *)agent == (void *)mem_a);
    OK(rlc_ddpg_config_of(agent, &got));
    CHECK(same_network(&got.actor, &base.actor) && got.critic.form == RLC_CRITIC_BRANCHED);
    CHECK(same_network(&got.critic.state, &base.critic.state));
    CHECK(same_network(&got.critic.action, &base.critic.action));
    CHECK(same_network(&got.critic.trunk, &base.critic.trunk) && got.critic.state_dim == OBS);
    CHECK(got.action_bounds.dims == ACT && got.action_bounds.low[1] == 0.0f);
    CHECK(got.action_bounds.high[1] == 1.0f && got.replay_capacity == 64 && got.batch_size == 8);
    CHECK(got.exploration.noise == RLC_NOISE_ORNSTEIN_UHLENBECK && got.exploration.dt == 0.1f);
    CHECK(got.random_steps == 4 && got.learning_starts == 8);
    EXPECT(RLC_ERR_NULL, rlc_ddpg_config_of(agent, NULL));
    OK(rlc_agent_epsilon(agent, &eps));
    CHECK(eps == 1.0f);
    EXPECT(RLC_ERR_NULL, rlc_agent_epsilon(agent, NULL));
    /* A failed re-init over a live agent leaves no agent behind. */
    OK(rlc_ddpg_init(&base, 1, mem_c, sizeof mem_c, &agent));

    EXPLORATION_CASES(ddpg, base);
    c = base, c.critic.state.layer_count = 0;
    refused_ddpg(&c, RLC_ERR_INVALID_SHAPE, __LINE__); /* a branch without layers */
    c = base, c.critic.action.layers[0].units = 0;
    refused_ddpg(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.critic.trunk.inputs = 15;
    refused_ddpg(&c, RLC_ERR_INVALID_SHAPE, __LINE__); /* not the branches' outputs */
    c = base, c.critic.action.inputs = 1;
    refused_ddpg(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* not the action's dimensions */
}

static void td3_configs(void) {
    rlc_td3_config c, base = small_td3(), got;
    rlc_agent *agent = NULL, *untouched = (rlc_agent *)offset_ptr(NULL, 0x80);
    size_t size = 0, align = 0;
    float eps = -1.0f;

    EXPECT(RLC_ERR_NULL, rlc_td3_config_default(NULL));
    OK(rlc_td3_config_default(&c)); /* RL-Zoo's Pendulum TD3 */
    CHECK(c.actor.layers[0].units == 400 && c.actor.layers[1].units == 300);
    CHECK(c.critic.form == RLC_CRITIC_CONCAT && c.critic.state_dim == 3);
    CHECK(c.critic.trunk.inputs == 4 && c.replay_capacity == 200000 && c.batch_size == 256);
    CHECK(c.gamma == 0.98f && c.tau == 0.005f && c.learning_starts == 10000);
    CHECK(c.random_steps == 10000 && c.policy_delay == 2 && c.target_noise == 0.2f);
    CHECK(c.target_noise_clip == 0.5f && c.exploration.noise == RLC_NOISE_GAUSSIAN);
    CHECK(c.exploration.std_dev == 0.1f && c.exploration.epsilon_use == RLC_EPSILON_SCALE);
    CHECK(c.actor_learning_rate.kind == RLC_SCHEDULE_CONSTANT);
    CHECK(c.actor_learning_rate.start == 1e-3f);
    OK(rlc_td3_mem_size(&c, &size, &align));

    OK(rlc_td3_mem_size(&base, &size, &align));
    CHECK(size <= sizeof mem_a && align == RLC_MEM_ALIGN);
    EXPECT(RLC_ERR_NULL, rlc_td3_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_td3_mem_size(&base, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_td3_mem_size(&base, &size, NULL));
    EXPECT(RLC_ERR_NULL, rlc_td3_init(NULL, 1, mem_a, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_td3_init(&base, 1, NULL, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_td3_init(&base, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_td3_init(&base, 1, offset_ptr(mem_a, 2), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_td3_init(&base, 1, mem_a, size - 1, &untouched));
    CHECK(untouched == (rlc_agent *)offset_ptr(NULL, 0x80));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_end_episode((rlc_agent *)mem_a));
    OK(rlc_td3_init(&base, 1, mem_a, size, &agent));
    OK(rlc_td3_config_of(agent, &got));
    CHECK(same_network(&got.actor, &base.actor) && got.critic.form == RLC_CRITIC_CONCAT);
    CHECK(same_network(&got.critic.trunk, &base.critic.trunk) && got.critic.state_dim == OBS);
    CHECK(got.policy_delay == 3 && got.target_noise == 0.2f && got.action_bounds.dims == ACT);
    EXPECT(RLC_ERR_NULL, rlc_td3_config_of(agent, NULL));
    OK(rlc_agent_epsilon(agent, &eps));
    CHECK(eps == 1.0f);
    EXPECT(RLC_ERR_NULL, rlc_agent_epsilon(NULL, &eps));
    OK(rlc_td3_init(&base, 1, mem_c, sizeof mem_c, &agent));

    EXPLORATION_CASES(td3, base);
    c = base, c.critic.state_dim = OBS + ACT;
    refused_td3(&c, RLC_ERR_INVALID_SHAPE, __LINE__); /* no action inputs left */
    c = base, c.critic.state_dim = 0;
    refused_td3(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.critic.trunk.inputs = OBS + ACT + 1;
    refused_td3(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* 3 action inputs, 2 dimensions */
    c = base, c.policy_delay = 0;
    refused_td3(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.target_noise = -0.1f;
    refused_td3(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.target_noise_clip = (float)NAN;
    refused_td3(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    /* Petabytes of replay: a valid size on a 64-bit host (too large for the
     * buffer given), more than the address space on a 32-bit target. */
    c = base, c.replay_capacity = UINT32_MAX, c.actor.inputs = 60000;
    c.critic.state_dim = 60000, c.critic.trunk.inputs = 60000 + ACT;
    if (sizeof(size_t) >= 8) {
        OK(rlc_td3_mem_size(&c, &size, &align));
        CHECK(size > ((size_t)1 << 50));
        EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_td3_init(&c, 1, mem_c, sizeof mem_c, &agent));
    } else {
        refused_td3(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    }
}

static void sac_configs(void) {
    rlc_sac_config c, base = small_sac(), got;
    rlc_agent *agent = NULL, *untouched = (rlc_agent *)offset_ptr(NULL, 0x80);
    size_t size = 0, align = 0;
    float alpha = -1.0f;
    int i;

    EXPECT(RLC_ERR_NULL, rlc_sac_config_default(NULL));
    OK(rlc_sac_config_default(&c)); /* RL-Zoo's Pendulum SAC */
    CHECK(c.actor.layers[0].units == 256 && c.actor.layers[2].units == 2);
    CHECK(c.actor.layers[2].activation == RLC_ACTIVATION_LINEAR);
    CHECK(c.critic.form == RLC_CRITIC_CONCAT && c.replay_capacity == 1000000);
    CHECK(c.batch_size == 256 && c.gamma == 0.99f && c.tau == 0.005f);
    CHECK(c.entropy == RLC_ENTROPY_AUTO && c.alpha == 1.0f && c.auto_target_entropy == 1);
    CHECK(c.target_entropy == -1.0f && c.learning_starts == 100 && c.random_steps == 100);
    CHECK(c.target_update_every == 1 && c.alpha_learning_rate.start == 1e-3f);
    OK(rlc_sac_mem_size(&c, &size, &align));

    OK(rlc_sac_mem_size(&base, &size, &align));
    CHECK(size <= sizeof mem_a && align == RLC_MEM_ALIGN);
    EXPECT(RLC_ERR_NULL, rlc_sac_mem_size(NULL, &size, &align));
    EXPECT(RLC_ERR_NULL, rlc_sac_mem_size(&base, NULL, &align));
    EXPECT(RLC_ERR_NULL, rlc_sac_mem_size(&base, &size, NULL));
    EXPECT(RLC_ERR_NULL, rlc_sac_init(NULL, 1, mem_a, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_sac_init(&base, 1, NULL, size, &agent));
    EXPECT(RLC_ERR_NULL, rlc_sac_init(&base, 1, mem_a, size, NULL));
    EXPECT(RLC_ERR_MISALIGNED, rlc_sac_init(&base, 1, offset_ptr(mem_a, 1), size, &untouched));
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, rlc_sac_init(&base, 1, mem_a, size - 1, &untouched));
    CHECK(untouched == (rlc_agent *)offset_ptr(NULL, 0x80));
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_agent_end_episode((rlc_agent *)mem_a));
    OK(rlc_sac_init(&base, 1, mem_a, size, &agent));
    OK(rlc_sac_config_of(agent, &got));
    CHECK(same_network(&got.actor, &base.actor) && got.entropy == RLC_ENTROPY_AUTO);
    CHECK(got.alpha == 1.0f && got.auto_target_entropy == 1 && got.target_entropy == -2.0f);
    EXPECT(RLC_ERR_NULL, rlc_sac_config_of(agent, NULL));
    OK(rlc_sac_alpha(agent, &alpha));
    CHECK(alpha == 1.0f);
    EXPECT(RLC_ERR_NULL, rlc_sac_alpha(agent, NULL));
    c = base, c.entropy = RLC_ENTROPY_FIXED, c.alpha = 0.25f;
    OK(rlc_sac_init(&c, 1, mem_c, sizeof mem_c, &agent));
    OK(rlc_sac_alpha(agent, &alpha));
    CHECK(alpha == 0.25f);
    c = base, c.auto_target_entropy = 0, c.target_entropy = -0.5f;
    OK(rlc_sac_init(&c, 1, mem_c, sizeof mem_c, &agent));
    OK(rlc_sac_config_of(agent, &got));
    CHECK(got.auto_target_entropy == 0 && got.target_entropy == -0.5f);

    for (i = 0;; ++i) {
        shared_fields f = SHARED_FIELDS(c);
        rlc_status want;
        c = base;
        want = shared_case(i, f);
        if (want == RLC_OK) {
            break;
        }
        refused_sac(&c, want, 1000 + i); /* "line" 1000 + i: shared case i */
    }
    c = base, c.actor.layers[1].units = ACT;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* needs 2 outputs per dimension */
    c = base, c.actor.layers[1].activation = RLC_ACTIVATION_TANH;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__); /* the outputs are linear */
    c = base, c.critic.state_dim = OBS + ACT;
    refused_sac(&c, RLC_ERR_INVALID_SHAPE, __LINE__);
    c = base, c.entropy = 2;
    refused_sac(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
    c = base, c.entropy = RLC_ENTROPY_FIXED, c.alpha = -0.1f;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.entropy = RLC_ENTROPY_FIXED, c.alpha = (float)INFINITY;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.alpha = 0.0f; /* automatic: the initial value must be > 0 */
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.auto_target_entropy = 2;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.auto_target_entropy = 0, c.target_entropy = (float)NAN;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.target_update_every = 0;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.alpha_learning_rate.start = (float)NAN;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.alpha_learning_rate.clock = RLC_CLOCK_EPISODES;
    refused_sac(&c, RLC_ERR_INVALID_CONFIG, __LINE__);
    c = base, c.alpha_learning_rate.kind = 7;
    refused_sac(&c, RLC_ERR_UNKNOWN_CODE, __LINE__);
}

/* ---- the verbs, the same for the three agents --------------------------- */

/* Each agent's entry points behind `void *` handles, so that one test
 * drives all three; the wrappers only convert the handle. */
typedef struct {
    const char *name;
    uint32_t saved_kind;
    int sac; /* the policy's outputs are means then log standard deviations */
    void *(*init)(uint64_t seed, void *mem, size_t len, int other_capacity);
    rlc_status (*act)(void *a, const float *obs, size_t obs_len, float *out, size_t out_len);
    rlc_status (*act_greedy)(void *a, const float *obs, size_t obs_len, float *out, size_t len);
    rlc_status (*observe)(void *a, const float *obs, size_t obs_len, const float *action,
                          size_t action_len, float reward, const float *next, size_t next_len,
                          uint32_t terminated, uint32_t truncated);
    rlc_status (*train)(void *a, uint32_t *updates, float *loss);
    rlc_status (*end_episode)(void *a);
    rlc_status (*counters)(const void *a, rlc_counters *out);
    rlc_status (*policy_saved_size)(const void *a, size_t *out);
    rlc_status (*save_policy)(const void *a, uint8_t *out, size_t len, size_t *written);
    rlc_status (*saved_size)(const void *a, size_t *out);
    rlc_status (*save)(const void *a, uint8_t *out, size_t len, size_t *written);
    rlc_status (*load)(void *a, const uint8_t *bytes, size_t len);
} agent_ops;

/* A call of rlc_agent_<verb>, noted under that name for check-status-docs
 * (the checks see only "ops->verb"). */
#define NOTED(verb, args) check_note("rlc_agent_" #verb, rlc_agent_##verb args)

/* The verbs are rlc_agent's, the same for the three kinds; the wrappers
 * only convert the handle. */
static rlc_status act_w(void *a, const float *o, size_t n, float *out, size_t m) {
    return NOTED(act_continuous, ((rlc_agent *)a, o, n, out, m));
}
static rlc_status greedy_w(void *a, const float *o, size_t n, float *out, size_t m) {
    return NOTED(act_greedy_continuous, ((rlc_agent *)a, o, n, out, m));
}
static rlc_status observe_w(void *a, const float *o, size_t n, const float *act, size_t m,
                            float r, const float *next, size_t k, uint32_t term, uint32_t trunc) {
    return NOTED(observe_continuous, ((rlc_agent *)a, o, n, act, m, r, next, k, term, trunc));
}
static rlc_status train_w(void *a, uint32_t *u, float *l) {
    return NOTED(train_when_due, ((rlc_agent *)a, u, l));
}
static rlc_status end_w(void *a) { return NOTED(end_episode, ((rlc_agent *)a)); }
static rlc_status counters_w(const void *a, rlc_counters *out) {
    return NOTED(counters, ((const rlc_agent *)a, out));
}
static rlc_status policy_size_w(const void *a, size_t *out) {
    return NOTED(policy_saved_size, ((const rlc_agent *)a, out));
}
static rlc_status save_policy_w(const void *a, uint8_t *out, size_t n, size_t *w) {
    return NOTED(save_policy, ((const rlc_agent *)a, out, n, w));
}
static rlc_status saved_size_w(const void *a, size_t *out) {
    return NOTED(saved_size, ((const rlc_agent *)a, out));
}
static rlc_status save_w(const void *a, uint8_t *out, size_t n, size_t *w) {
    return NOTED(save, ((const rlc_agent *)a, out, n, w));
}
static rlc_status load_w(void *a, const uint8_t *bytes, size_t n) {
    return NOTED(load, ((rlc_agent *)a, bytes, n));
}

#define AGENT_OPS(T, KIND, SAC)                                                                 \
    static void *T##_init_w(uint64_t seed, void *mem, size_t len, int other_capacity) {       \
        rlc_##T##_config c = small_##T();                                                      \
        rlc_agent *h = NULL;                                                                   \
        if (other_capacity) {                                                                  \
            c.replay_capacity = 65;                                                            \
        }                                                                                      \
        OK(rlc_##T##_init(&c, seed, mem, len, &h));                                            \
        return h;                                                                              \
    }                                                                                          \
    static const agent_ops T##_ops = {#T,         KIND,          SAC,         T##_init_w,     \
                                      act_w,      greedy_w,      observe_w,   train_w,        \
                                      end_w,      counters_w,    policy_size_w, save_policy_w, \
                                      saved_size_w, save_w,      load_w}

AGENT_OPS(ddpg, RLC_SAVED_DDPG_CHECKPOINT, 0);
AGENT_OPS(td3, RLC_SAVED_TD3_CHECKPOINT, 0);
AGENT_OPS(sac, RLC_SAVED_SAC_CHECKPOINT, 1);

/* A deterministic walk: observation i, and episodes ended by termination
 * (every 11th step) and truncation (every 13th). */
static void obs_at(unsigned i, float obs[OBS]) {
    obs[0] = (float)(i % 7) * 0.1f;
    obs[1] = (float)(i % 3);
    obs[2] = -0.5f;
}

/* `steps` transitions of the walk from step `start`; with `trace`, the
 * actions and then every loss are stored there (`*n` values). */
static void run(const agent_ops *ops, void *a, unsigned start, unsigned steps, float *trace,
                size_t *n) {
    unsigned i;
    for (i = start; i < start + steps; ++i) {
        float obs[OBS], next[OBS], action[ACT] = {99.0f, 99.0f}, loss = -1.0f;
        uint32_t updates = 99;
        obs_at(i, obs);
        obs_at(i + 1, next);
        OK(ops->act(a, obs, OBS, action, ACT));
        CHECK(in_box(action));
        OK(ops->observe(a, obs, OBS, action, ACT, action[1] - fabsf(action[0]) - obs[0], next, OBS,
                        i % 11 == 10, i % 13 == 12));
        OK(ops->train(a, &updates, &loss));
        if (trace != NULL) {
            trace[(*n)++] = action[0];
            trace[(*n)++] = action[1];
            trace[(*n)++] = loss;
        }
    }
}

/* The saved policy's output for `obs` mapped to the action the way the
 * documentation says firmware should: u in [-1, 1] (SAC: tanh of the
 * mean), then low + (u + 1)(high - low)/2, clamped. */
static void policy_action(const agent_ops *ops, rlc_mlp *policy, const float obs[OBS],
                          float action[ACT]) {
    float out[2 * ACT];
    unsigned i;
    OK(rlc_mlp_predict(policy, obs, OBS, out, ops->sac ? 2 * ACT : ACT));
    for (i = 0; i < ACT; ++i) {
        float u = ops->sac ? tanhf(out[i]) : out[i];
        float a = LOW[i] + (u + 1.0f) * (0.5f * (HIGH[i] - LOW[i]));
        action[i] = a < LOW[i] ? LOW[i] : (a > HIGH[i] ? HIGH[i] : a);
    }
}

static void act_and_observe(const agent_ops *ops) {
    void *a = ops->init(1, mem_a, sizeof mem_a, 0);
    rlc_counters counters, before;
    float obs[OBS] = {0.1f, 0.2f, -0.3f}, next[OBS] = {0.2f, 0.1f, -0.2f}, bad[OBS];
    float action[ACT] = {0.5f, 0.5f}, out[ACT + 1] = {42.0f, 42.0f, 42.0f};
    float loss = -1.0f;
    uint32_t updates = 99;
    unsigned char raw[64];
    int i;

    /* Acting: pointers, lengths, non-finite observations; outputs untouched. */
    EXPECT(RLC_ERR_NULL, ops->act(NULL, obs, OBS, out, ACT));
    EXPECT(RLC_ERR_NULL, ops->act(a, NULL, OBS, out, ACT));
    EXPECT(RLC_ERR_NULL, ops->act(a, obs, OBS, NULL, ACT));
    EXPECT(RLC_ERR_NULL, ops->act_greedy(a, NULL, OBS, out, ACT));
    EXPECT(RLC_ERR_NULL, ops->act_greedy(a, obs, OBS, NULL, ACT));
    EXPECT(RLC_ERR_MISALIGNED, ops->act(offset_ptr(mem_a, 4), obs, OBS, out, ACT));
    EXPECT(RLC_ERR_MISALIGNED, ops->act(a, (const float *)offset_ptr(raw, 1), OBS, out, ACT));
    EXPECT(RLC_ERR_MISALIGNED, ops->act(a, obs, OBS, (float *)offset_ptr(raw, 2), ACT));
    EXPECT(RLC_ERR_MISALIGNED, ops->act_greedy(a, obs, OBS, (float *)offset_ptr(raw, 1), ACT));
    EXPECT(RLC_ERR_LENGTH, ops->act(a, obs, OBS - 1, out, ACT));
    EXPECT(RLC_ERR_LENGTH, ops->act(a, obs, OBS + 1, out, ACT));
    EXPECT(RLC_ERR_LENGTH, ops->act(a, obs, SIZE_MAX, out, ACT));
    EXPECT(RLC_ERR_LENGTH, ops->act(a, obs, OBS, out, ACT - 1));
    EXPECT(RLC_ERR_LENGTH, ops->act(a, obs, OBS, out, ACT + 1));
    EXPECT(RLC_ERR_LENGTH, ops->act(a, obs, OBS, out, 0));
    EXPECT(RLC_ERR_LENGTH, ops->act_greedy(a, obs, OBS, out, ACT + 1));
    EXPECT(RLC_ERR_LENGTH, ops->act_greedy(a, obs, 2, out, ACT));
    memcpy(bad, obs, sizeof bad);
    bad[1] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, ops->act(a, bad, OBS, out, ACT));
    EXPECT(RLC_ERR_NON_FINITE, ops->act_greedy(a, bad, OBS, out, ACT));
    bad[1] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, ops->act(a, bad, OBS, out, ACT));
    bad[1] = -(float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, ops->act_greedy(a, bad, OBS, out, ACT));
    CHECK(out[0] == 42.0f && out[1] == 42.0f && out[2] == 42.0f);
    memset(mem_b, 0, sizeof mem_b);
    EXPECT(RLC_ERR_NOT_INITIALIZED, ops->act(mem_b, obs, OBS, out, ACT));

    /* The random phase (4 steps), then the actor: every action in the box;
     * the greedy action is the same twice and draws nothing. */
    for (i = 0; i < 6; ++i) {
        OK(ops->act(a, obs, OBS, out, ACT));
        CHECK(in_box(out) && out[2] == 42.0f);
        OK(ops->observe(a, obs, OBS, out, ACT, 0.0f, next, OBS, 0, 0));
    }
    OK(ops->act_greedy(a, obs, OBS, out, ACT));
    OK(ops->act_greedy(a, obs, OBS, action, ACT));
    CHECK(in_box(out) && memcmp(out, action, sizeof action) == 0);

    /* Observing: every refusal changes nothing. */
    OK(ops->counters(a, &before));
    CHECK(before.steps == 6 && before.updates == 0 && before.episodes == 0);
    action[0] = -2.5f, action[1] = 0.5f; /* below the first dimension's bound */
    EXPECT(RLC_ERR_INVALID_ACTION, ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    action[0] = 0.0f, action[1] = 1.01f; /* above the second's */
    EXPECT(RLC_ERR_INVALID_ACTION, ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    action[1] = -0.01f; /* the second's low bound is 0, not -1 */
    EXPECT(RLC_ERR_INVALID_ACTION, ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    action[1] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    action[1] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    action[0] = LOW[0], action[1] = HIGH[1]; /* the bounds themselves are inside */
    EXPECT(RLC_ERR_NON_FINITE,
           ops->observe(a, obs, OBS, action, ACT, (float)NAN, next, OBS, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           ops->observe(a, obs, OBS, action, ACT, (float)INFINITY, next, OBS, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE,
           ops->observe(a, obs, OBS, action, ACT, -(float)INFINITY, next, OBS, 1, 0));
    bad[1] = (float)NAN;
    EXPECT(RLC_ERR_NON_FINITE, ops->observe(a, bad, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    EXPECT(RLC_ERR_NON_FINITE, ops->observe(a, obs, OBS, action, ACT, 1.0f, bad, OBS, 0, 0));
    bad[1] = (float)INFINITY;
    EXPECT(RLC_ERR_NON_FINITE, ops->observe(a, obs, OBS, action, ACT, 1.0f, bad, OBS, 0, 1));
    EXPECT(RLC_ERR_INVALID_ARGUMENT,
           ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS, 2, 0));
    EXPECT(RLC_ERR_INVALID_ARGUMENT,
           ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS, 0, 7));
    EXPECT(RLC_ERR_LENGTH, ops->observe(a, obs, OBS - 1, action, ACT, 1.0f, next, OBS, 0, 0));
    EXPECT(RLC_ERR_LENGTH, ops->observe(a, obs, OBS, action, ACT - 1, 1.0f, next, OBS, 0, 0));
    EXPECT(RLC_ERR_LENGTH, ops->observe(a, obs, OBS, action, ACT, 1.0f, next, OBS + 1, 0, 0));
    EXPECT(RLC_ERR_NULL, ops->observe(NULL, obs, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    EXPECT(RLC_ERR_NULL, ops->observe(a, NULL, OBS, action, ACT, 1.0f, next, OBS, 0, 0));
    EXPECT(RLC_ERR_NULL, ops->observe(a, obs, OBS, NULL, ACT, 1.0f, next, OBS, 0, 0));
    EXPECT(RLC_ERR_NULL, ops->observe(a, obs, OBS, action, ACT, 1.0f, NULL, OBS, 0, 0));
    EXPECT(RLC_ERR_MISALIGNED, ops->observe(a, obs, OBS, (const float *)offset_ptr(raw, 3), ACT,
                                            1.0f, next, OBS, 0, 0));
    OK(ops->counters(a, &counters));
    CHECK(memcmp(&counters, &before, sizeof counters) == 0);
    EXPECT(RLC_ERR_NULL, ops->counters(a, NULL));
    EXPECT(RLC_ERR_NULL, ops->counters(NULL, &counters));

    /* Training: nothing before learning starts, then one update per step. */
    EXPECT(RLC_ERR_NULL, ops->train(a, NULL, &loss));
    EXPECT(RLC_ERR_NULL, ops->train(a, &updates, NULL));
    EXPECT(RLC_ERR_NULL, ops->train(NULL, &updates, &loss));
    OK(ops->train(a, &updates, &loss));
    CHECK(updates == 0 && loss == 0.0f);
    run(ops, a, 0, 40, NULL, NULL);
    OK(ops->counters(a, &counters));
    /* Steps 8 to 46 make one update each; 40 walk steps end 3 + 3 episodes. */
    CHECK(counters.steps == 46 && counters.updates == 39 && counters.episodes == 6);
    OK(ops->observe(a, obs, OBS, out, ACT, 0.5f, next, OBS, 0, 0));
    OK(ops->train(a, &updates, &loss));
    CHECK(updates == 1 && isfinite(loss) && loss > 0.0f);
    EXPECT(RLC_ERR_NULL, ops->end_episode(NULL));
    OK(ops->end_episode(a));
    OK(ops->counters(a, &counters));
    CHECK(counters.episodes == 7 && counters.updates == 40);

    /* Another type's object, and a moved agent. */
    EXPECT(RLC_ERR_NOT_INITIALIZED, rlc_mlp_predict((rlc_mlp *)a, obs, OBS, out, ACT));
    memcpy(mem_b, mem_a, sizeof mem_b);
    EXPECT(RLC_ERR_MOVED, ops->act(mem_b, obs, OBS, out, ACT));
    EXPECT(RLC_ERR_MOVED, ops->observe(mem_b, obs, OBS, out, ACT, 0.0f, next, OBS, 0, 0));
    EXPECT(RLC_ERR_MOVED, ops->train(mem_b, &updates, &loss));
}

/* The actor saved as a policy, in an rlc_mlp, mapped as documented. */
static void saved_policy(const agent_ops *ops) {
    void *a = ops->init(2, mem_a, sizeof mem_a, 0);
    rlc_saved_info info;
    rlc_counters counters;
    rlc_mlp *policy = NULL;
    size_t len = 0, written = 777, size = 0, align = 0, checkpoint_len = 0;
    float worst = 0.0f;
    unsigned long mismatches = 0;
    unsigned i;

    run(ops, a, 0, 30, NULL, NULL);
    OK(ops->policy_saved_size(a, &len));
    EXPECT(RLC_ERR_NULL, ops->policy_saved_size(a, NULL));
    EXPECT(RLC_ERR_NULL, ops->policy_saved_size(NULL, &len));
    memset(bytes_a, 0xab, len + 8);
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, ops->save_policy(a, bytes_a, len - 1, &written));
    EXPECT(RLC_ERR_NULL, ops->save_policy(a, NULL, len, &written));
    EXPECT(RLC_ERR_NULL, ops->save_policy(a, bytes_a, len, NULL));
    CHECK(written == 777 && bytes_a[0] == 0xab && bytes_a[len - 1] == 0xab);
    OK(ops->save_policy(a, bytes_a, len + 8, &written));
    CHECK(written == len && bytes_a[len] == 0xab);
    OK(rlc_saved_inspect(bytes_a, len, &info));
    CHECK(info.kind == RLC_SAVED_POLICY && info.size == len && info.network.inputs == OBS);
    CHECK(info.network.layers[info.network.layer_count - 1].units == (ops->sac ? 2u : 1u) * ACT);
    OK(rlc_mlp_mem_size(&info.network, &size, &align));
    CHECK(size <= sizeof mem_c);
    OK(rlc_mlp_init(&info.network, 0, mem_c, sizeof mem_c, &policy));
    OK(rlc_mlp_load(policy, bytes_a, len));
    for (i = 0; i < 200; ++i) {
        float obs[OBS], from_agent[ACT], from_policy[ACT];
        unsigned d;
        obs[0] = (float)i * 0.07f - 7.0f;
        obs[1] = (float)(i % 9) * 0.5f - 2.0f;
        obs[2] = (float)(i % 5) - 2.0f;
        OK(ops->act_greedy(a, obs, OBS, from_agent, ACT));
        policy_action(ops, policy, obs, from_policy);
        for (d = 0; d < ACT; ++d) {
            float diff = fabsf(from_agent[d] - from_policy[d]);
            worst = diff > worst ? diff : worst;
        }
        mismatches += memcmp(from_agent, from_policy, sizeof from_agent) != 0;
    }
    /* DDPG and TD3: the library's own arithmetic, bit for bit. SAC's tanh
     * is the C library's here, the agent's libm's: within a few ulp. */
    CHECK(ops->sac ? worst < 1e-5f : mismatches == 0);
    policy_mismatches[ops->saved_kind - RLC_SAVED_DDPG_CHECKPOINT] = mismatches;
    policy_worst[ops->saved_kind - RLC_SAVED_DDPG_CHECKPOINT] = worst;

    /* A checkpoint loads as the same policy; the policy is no checkpoint. */
    OK(ops->save(a, bytes_b, sizeof bytes_b, &checkpoint_len));
    OK(rlc_saved_inspect(bytes_b, checkpoint_len, &info));
    CHECK(info.kind == ops->saved_kind && info.size == checkpoint_len);
    CHECK(info.network.inputs == OBS);
    OK(ops->counters(a, &counters));
    CHECK(counters.steps > 0 && counters.steps < 64); /* the replay holds them all */
    CHECK(info.replay_capacity == 64 && info.replay_len == counters.steps && !info.prioritized);
    OK(rlc_mlp_load(policy, bytes_b, checkpoint_len));
    EXPECT(RLC_ERR_WRONG_KIND, ops->load(a, bytes_a, len));
    /* Another architecture refuses the policy. */
    info.network.layers[0].units += 1;
    OK(rlc_mlp_init(&info.network, 0, mem_c, sizeof mem_c, &policy));
    EXPECT(RLC_ERR_SHAPE_MISMATCH, rlc_mlp_load(policy, bytes_a, len));
}

/* Checkpoints: resumed bit for bit; damaged bytes refused, the agent
 * unchanged. */
static void checkpoints(const agent_ops *ops) {
    static float trace_a[4096], trace_b[4096];
    void *a = ops->init(3, mem_a, sizeof mem_a, 0), *b = NULL;
    size_t len = 0, written = 4321, len_b = 0, before_len = 0, n_a = 0, n_b = 0, i;
    rlc_counters ca, cb;

    run(ops, a, 0, 25, NULL, NULL);
    OK(ops->saved_size(a, &len));
    EXPECT(RLC_ERR_NULL, ops->saved_size(a, NULL));
    EXPECT(RLC_ERR_NULL, ops->saved_size(NULL, &len));
    CHECK(len <= sizeof bytes_a);
    memset(bytes_a, 0xcd, len);
    EXPECT(RLC_ERR_BUFFER_TOO_SMALL, ops->save(a, bytes_a, len - 1, &written));
    EXPECT(RLC_ERR_NULL, ops->save(a, NULL, len, &written));
    EXPECT(RLC_ERR_NULL, ops->save(a, bytes_a, len, NULL));
    EXPECT(RLC_ERR_NULL, ops->save(NULL, bytes_a, len, &written));
    CHECK(written == 4321 && bytes_a[0] == 0xcd && bytes_a[len - 1] == 0xcd);
    OK(ops->save(a, bytes_a, len, &written));
    CHECK(written == len && memcmp(bytes_a, "RLCSAVE\x1a", 8) == 0);
    CHECK(read_u32(bytes_a + 12) == ops->saved_kind);

    /* Into an agent of another seed: the same bytes, then the same future. */
    b = ops->init(77, mem_b, sizeof mem_b, 0);
    OK(ops->load(b, bytes_a, len));
    OK(ops->save(b, bytes_b, sizeof bytes_b, &len_b));
    CHECK(len_b == len && memcmp(bytes_a, bytes_b, len) == 0);
    run(ops, a, 25, 60, trace_a, &n_a); /* past the replay's capacity of 64 */
    run(ops, b, 25, 60, trace_b, &n_b);
    CHECK(n_a == 180 && n_a == n_b && memcmp(trace_a, trace_b, n_a * sizeof trace_a[0]) == 0);
    OK(ops->counters(a, &ca));
    OK(ops->counters(b, &cb));
    CHECK(memcmp(&ca, &cb, sizeof ca) == 0 && ca.steps == 85);
    OK(ops->save(a, bytes_a, sizeof bytes_a, &len));
    OK(ops->save(b, bytes_b, sizeof bytes_b, &len_b));
    CHECK(len == len_b && memcmp(bytes_a, bytes_b, len) == 0);

    /* Damaged bytes: refused with their status, the agent unchanged. */
    b = ops->init(5, mem_b, sizeof mem_b, 0);
    run(ops, b, 0, 10, NULL, NULL);
    OK(ops->save(b, bytes_b, sizeof bytes_b, &before_len));
    EXPECT(RLC_ERR_NULL, ops->load(b, NULL, len));
    EXPECT(RLC_ERR_NULL, ops->load(NULL, bytes_a, len));
    EXPECT(RLC_ERR_CORRUPT, ops->load(b, bytes_a, len - 1)); /* truncated */
    EXPECT(RLC_ERR_CORRUPT, ops->load(b, bytes_a, 27));
    EXPECT(RLC_ERR_CORRUPT, ops->load(b, bytes_a, 0));
    for (i = 12; i < len; i += 89) { /* bit flips everywhere but the version */
        bytes_a[i] ^= 0x04;
        EXPECT(RLC_ERR_CORRUPT, ops->load(b, bytes_a, len));
        bytes_a[i] ^= 0x04;
    }
    bytes_a[8] ^= 0x02; /* another version */
    EXPECT(RLC_ERR_VERSION, ops->load(b, bytes_a, len));
    bytes_a[8] ^= 0x02;
    /* A stored action outside [-1, 1], resealed: corrupt. The replay's
     * columns end the file: ... actions, rewards, flags (64 each), CRC. */
    {
        size_t last_action = len - 4 - 64 * 4 * 2 - 4;
        uint8_t saved[4];
        memcpy(saved, bytes_a + last_action, 4);
        write_u32(bytes_a + last_action, 0x3fc00000u); /* 1.5f */
        reseal(bytes_a, len);
        EXPECT(RLC_ERR_CORRUPT, ops->load(b, bytes_a, len));
        memcpy(bytes_a + last_action, saved, 4);
        write_u32(bytes_a + last_action, 0x7fc00000u); /* NaN */
        reseal(bytes_a, len);
        EXPECT(RLC_ERR_NON_FINITE, ops->load(b, bytes_a, len));
        memcpy(bytes_a + last_action, saved, 4);
        reseal(bytes_a, len);
    }
    bytes_a[12] = 3; /* another kind, resealed: SARSA's section count differs */
    reseal(bytes_a, len);
    EXPECT(RLC_ERR_CORRUPT, ops->load(b, bytes_a, len));
    bytes_a[12] = (uint8_t)ops->saved_kind;
    reseal(bytes_a, len);
    /* Another agent's checkpoint (a DQN's first): another kind. */
    EXPECT(RLC_ERR_WRONG_KIND, ops->load(b, other_kind, other_kind_len));
    OK(ops->save(b, bytes_b + before_len, sizeof bytes_b - before_len, &len_b));
    CHECK(len_b == before_len && memcmp(bytes_b, bytes_b + before_len, len_b) == 0);
    /* Another replay capacity: the sizes do not match. */
    b = ops->init(5, mem_b, sizeof mem_b, 1);
    EXPECT(RLC_ERR_SHAPE_MISMATCH, ops->load(b, bytes_a, len));
    /* Longer input (a whole flash sector): fine. */
    b = ops->init(5, mem_b, sizeof mem_b, 0);
    OK(ops->load(b, bytes_a, sizeof bytes_a));
    memcpy(other_kind, bytes_a, len); /* the next agent's "other kind" */
    other_kind_len = len;
}

/* Rewards so large that the critic's loss overflows: the update is refused
 * with RLC_ERR_DIVERGED, the outputs and the networks unchanged. */
static void divergence(const agent_ops *ops) {
    void *a = ops->init(9, mem_a, sizeof mem_a, 0);
    float obs[OBS] = {0.5f, -0.5f, 0.25f}, action[ACT] = {1.0f, 0.5f}, loss = 123.0f;
    uint32_t updates = 77;
    size_t len = 0, len2 = 0;
    int i;

    for (i = 0; i < 8; ++i) {
        OK(ops->observe(a, obs, OBS, action, ACT, 3.0e38f, obs, OBS, 1, 0));
    }
    OK(ops->save_policy(a, bytes_a, sizeof bytes_a, &len));
    EXPECT(RLC_ERR_DIVERGED, ops->train(a, &updates, &loss));
    CHECK(updates == 77 && loss == 123.0f);
    OK(ops->save_policy(a, bytes_b, sizeof bytes_b, &len2));
    CHECK(len2 == len && memcmp(bytes_a, bytes_b, len) == 0);
}

/* A DQN checkpoint, the first "other kind" the actor-critic agents refuse. */
static void dqn_checkpoint(void) {
    rlc_dqn_config c;
    rlc_agent *agent = NULL;
    rlc_dqn_config_default(&c);
    c.network.inputs = OBS;
    c.replay_capacity = 16;
    c.batch_size = 4;
    OK(rlc_dqn_init(&c, 1, mem_a, sizeof mem_a, &agent));
    OK(rlc_agent_save(agent, other_kind, sizeof other_kind, &other_kind_len));
}

int main(void) {
    const agent_ops *agents[] = {&ddpg_ops, &td3_ops, &sac_ops};
    unsigned k;
    heap_calls = 0;
    heap_watching = 1;
    ddpg_configs();
    td3_configs();
    sac_configs();
    dqn_checkpoint();
    heap_watching = 0;
    for (k = 0; k < 3; ++k) {
        printf("%s: act, observe, train, saved policy, checkpoints, divergence\n",
               agents[k]->name);
        heap_watching = 1;
        act_and_observe(agents[k]);
        saved_policy(agents[k]);
        checkpoints(agents[k]);
        divergence(agents[k]);
        heap_watching = 0;
        printf("  %s's greedy actions through rlc_mlp: %lu of 200 not bit-identical, largest "
               "difference %g\n",
               agents[k]->name, policy_mismatches[k], (double)policy_worst[k]);
    }
    if (heap_hooks_active()) {
        printf("allocator calls during the watched tests: %lu\n", heap_calls);
        CHECK(heap_calls == 0);
    } else {
        printf("allocator not interposed in this build (sanitizer or Valgrind run)\n");
    }
    return checks_finish();
}
