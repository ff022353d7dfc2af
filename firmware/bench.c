/* Instruction counts on the Cortex-M4F, run under QEMU with
 * `-icount shift=0` (one virtual nanosecond per instruction):
 *
 *  1. the clock itself: SysTick against loops of known length (and
 *     semihosting's SYS_ELAPSED and SYS_CLOCK beside it);
 *  2. one inference of a 4 -> 64 -> 64 -> 2 ReLU network through the C API;
 *  3. one DQN training step (train.c's configuration).
 *
 * Exits non-zero if the clock check fails. */
#include <string.h>

#include "board.h"
#include "env.h"
#include "gen_data.h"
#include "rlcore.h"
#include "train_config.h"

#define REPEAT 200u
#define MEASURED_UPDATES 100u

static uint64_t mlp_mem[2416];
static uint64_t agent_mem[AGENT_BYTES / 8];

/* `iterations` passes of a two-instruction loop (subs, bne). */
static void __attribute__((noinline)) spin(uint32_t iterations) {
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(iterations)::"cc");
}

static uint64_t measure_spin(uint32_t iterations) {
    uint64_t start = board_instructions();
    spin(iterations);
    return board_instructions() - start;
}

static int check_clock(void) {
    const uint32_t n = 1000000u;
    uint64_t one = measure_spin(n), two = measure_spin(2u * n), diff = two - one;
    uint64_t want = 2u * (uint64_t)n, slack = 2u * BOARD_CLOCK_RESOLUTION;
    uint64_t e0, e1, freq = board_semihost_tickfreq();
    uint32_t c0, c1;
    int ok = diff + slack >= want && diff <= want + slack;
    print_str("clock: SysTick counts ");
    print_u64(one);
    print_str(" and ");
    print_u64(two);
    print_str(" instructions for 2,000,000 and 4,000,000 loop instructions; difference ");
    print_u64(diff);
    print_str(ok ? " (expected 2,000,000 +- 80: ok)\n" : " (expected 2,000,000 +- 80: FAILED)\n");
    e0 = board_semihost_elapsed();
    c0 = board_semihost_clock();
    spin(50u * n);
    e1 = board_semihost_elapsed();
    c1 = board_semihost_clock();
    print_str("clock: semihosting SYS_ELAPSED over 100,000,000 loop instructions: ");
    print_u64(e1 - e0);
    print_str(" ticks at ");
    print_u64(freq);
    print_str(" Hz; SYS_CLOCK: ");
    print_u64(c1 - c0);
    print_str(" cs (host time, not instructions)\n");
    return ok;
}

static void bench_inference(void) {
    rlc_mlp_config cfg;
    rlc_mlp *net = 0;
    size_t size = 0, align = 0;
    float obs[4] = {0.01f, -0.2f, 0.03f, 0.4f}, out[2];
    uint64_t start, total;
    uint32_t action = 0, i;
    if (rlc_mlp_config_default(&cfg) != RLC_OK || rlc_mlp_mem_size(&cfg, &size, &align) != RLC_OK ||
        size > sizeof mlp_mem ||
        rlc_mlp_init(&cfg, 7, mlp_mem, sizeof mlp_mem, &net) != RLC_OK) {
        print_str("inference: setup failed\n");
        board_exit(1);
    }
    start = board_instructions();
    for (i = 0; i < REPEAT; ++i) {
        (void)rlc_mlp_predict(net, obs, 4, out, 2);
    }
    total = board_instructions() - start;
    print_str("inference 4-64-64-2 relu, rlc_mlp_predict: ");
    print_u64(total / REPEAT);
    print_str(" instructions per call (4,480 multiply-adds)\n");
    start = board_instructions();
    for (i = 0; i < REPEAT; ++i) {
        (void)rlc_mlp_act(net, obs, 4, &action);
    }
    total = board_instructions() - start;
    print_str("inference 4-64-64-2 relu, rlc_mlp_act: ");
    print_u64(total / REPEAT);
    print_str(" instructions per call\n");
    start = board_instructions();
    for (i = 0; i < REPEAT; ++i) {
        exported_policy_predict(obs, out);
    }
    total = board_instructions() - start;
    print_str("inference 4-64-64-2 relu, exported C source (exported_policy_predict, gcc -O2): ");
    print_u64(total / REPEAT);
    print_str(" instructions per call\n");
}

/* Steps CartPole with the agent until MEASURED_UPDATES updates have run,
 * counting the instructions of the calls that made them. */
static void bench_training(void) {
    rlc_dqn_config cfg;
    rlc_agent *agent = 0;
    size_t size = 0, align = 0;
    test_rng rng = {5};
    cartpole env;
    uint64_t update_total = 0, act_total = 0, observe_total = 0, steps = 0, t0;
    uint32_t updates_done = 0;
    train_configure(&cfg);
    require_ok(rlc_dqn_mem_size(&cfg, &size, &align), "rlc_dqn_mem_size");
    if (size > sizeof agent_mem) {
        print_str("training: agent memory too small\n");
        board_exit(1);
    }
    require_ok(rlc_dqn_init(&cfg, AGENT_SEED, agent_mem, sizeof agent_mem, &agent), "rlc_dqn_init");
    while (updates_done < MEASURED_UPDATES) {
        float obs[4], next[4];
        int terminated = 0, truncated = 0;
        cartpole_reset(&env, &rng);
        cartpole_obs(&env, obs);
        while (!terminated && !truncated && updates_done < MEASURED_UPDATES) {
            uint32_t action = 0, updates = 0;
            float reward, loss = 0.0f;
            t0 = board_instructions();
            require_ok(rlc_agent_act_discrete(agent, obs, 4, &action), "rlc_agent_act_discrete");
            act_total += board_instructions() - t0;
            reward = cartpole_step(&env, action, &terminated, &truncated);
            cartpole_obs(&env, next);
            t0 = board_instructions();
            require_ok(rlc_agent_observe_discrete(agent, obs, 4, action, reward, next, 4,
                                       (uint32_t)terminated, (uint32_t)truncated),
                       "rlc_agent_observe_discrete");
            observe_total += board_instructions() - t0;
            t0 = board_instructions();
            require_ok(rlc_agent_train_when_due(agent, &updates, &loss), "rlc_agent_train_when_due");
            if (updates > 0) {
                update_total += board_instructions() - t0;
                updates_done += updates;
            }
            steps += 1;
            memcpy(obs, next, sizeof obs);
        }
    }
    print_str("DQN 4-");
    print_u64(HIDDEN);
    print_str("-");
    print_u64(HIDDEN);
    print_str("-2, batch ");
    print_u64(BATCH_SIZE);
    print_str(", double DQN, Adam (train.c): ");
    print_u64(update_total / updates_done);
    print_str(" instructions per training update (mean of ");
    print_u64(updates_done);
    print_str("); rlc_agent_act_discrete ");
    print_u64(act_total / steps);
    print_str(", rlc_agent_observe_discrete ");
    print_u64(observe_total / steps);
    print_str(" per environment step\n");
}

int main(void) {
    int ok = check_clock();
    bench_inference();
    bench_training();
    return report_stack() && ok ? 0 : 1;
}
