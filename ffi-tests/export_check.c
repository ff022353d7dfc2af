/* The C source exported from two policies, compiled with the test flags,
 * against the library running the same saved bytes: the trained CartPole
 * policy (ReLU and linear layers) must agree bit for bit on every output of
 * 10,000 observations (5,000 recorded from its own CartPole episodes, 5,000
 * uniform over a wide box), and act identically; the network with every
 * activation uses the C library's tanhf/expf where the library uses libm's,
 * whose last bits differ now and then; through six layers that grows to a
 * few hundred ulp of the softmax outputs, so it is checked to 1e-5 absolute
 * (outputs are probabilities), and the figures are printed.
 * Usage: export_check DIR */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cartpole.h"
#include "check.h"
#include "rlcore.h"

/* The generated modules (compiled separately, see the Makefile). */
void cartpole_policy_predict(const float *obs, float *out);
uint32_t cartpole_policy_act(const float *obs);
void mixed_policy_predict(const float *obs, float *out);
uint32_t mixed_policy_act(const float *obs);

#define OBSERVATIONS 10000

static uint64_t mem[1u << 14];
static uint8_t saved[1u << 16];

static size_t read_file(const char *dir, const char *name, uint8_t *out, size_t cap) {
    char path[1024];
    size_t n = 0;
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "rb");
    CHECK(f != NULL);
    if (f != NULL) {
        n = fread(out, 1, cap, f);
        fclose(f);
    }
    return n;
}

static rlc_mlp *load(const char *dir, const char *name) {
    rlc_saved_info info;
    rlc_mlp *net = NULL;
    size_t len = read_file(dir, name, saved, sizeof saved);
    OK(rlc_saved_inspect(saved, len, &info));
    OK(rlc_mlp_init(&info.network, 0, mem, sizeof mem, &net));
    OK(rlc_mlp_load(net, saved, len));
    return net;
}

/* Distance in units in the last place between two finite floats. */
static uint32_t ulps(float a, float b) {
    int32_t ia, ib;
    memcpy(&ia, &a, 4);
    memcpy(&ib, &b, 4);
    if (ia < 0) {
        ia = (int32_t)(0x80000000u - (uint32_t)ia);
    }
    if (ib < 0) {
        ib = (int32_t)(0x80000000u - (uint32_t)ib);
    }
    return ia > ib ? (uint32_t)(ia - ib) : (uint32_t)(ib - ia);
}

int main(int argc, char **argv) {
    rlc_mlp *net;
    test_rng rng = {77};
    cartpole env;
    unsigned long exact = 0, outputs = 0, act_mismatch = 0;
    uint32_t worst = 0;
    double worst_abs = 0.0;
    int i, terminated = 0, truncated = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: export_check DIR\n");
        return 2;
    }

    net = load(argv[1], "cartpole_policy.rlc");
    cartpole_reset(&env, &rng);
    for (i = 0; i < OBSERVATIONS; ++i) {
        float obs[4], lib[2], gen[2];
        uint32_t lib_action = 0;
        if (i < OBSERVATIONS / 2) {
            if (terminated || truncated) {
                cartpole_reset(&env, &rng);
            }
            cartpole_obs(&env, obs);
        } else {
            obs[0] = test_rng_uniform(&rng, -2.4f, 2.4f);
            obs[1] = test_rng_uniform(&rng, -3.0f, 3.0f);
            obs[2] = test_rng_uniform(&rng, -0.21f, 0.21f);
            obs[3] = test_rng_uniform(&rng, -3.5f, 3.5f);
        }
        OK(rlc_mlp_predict(net, obs, 4, lib, 2));
        OK(rlc_mlp_act(net, obs, 4, &lib_action));
        cartpole_policy_predict(obs, gen);
        outputs += 2;
        exact += (memcmp(&lib[0], &gen[0], 4) == 0) + (memcmp(&lib[1], &gen[1], 4) == 0);
        act_mismatch += lib_action != cartpole_policy_act(obs);
        if (i < OBSERVATIONS / 2) {
            cartpole_step(&env, lib_action, &terminated, &truncated);
        }
    }
    printf("CartPole policy (ReLU): %lu of %lu outputs bit-identical, %lu action mismatches\n",
           exact, outputs, act_mismatch);
    CHECK(exact == outputs && act_mismatch == 0);

    net = load(argv[1], "mixed_policy.rlc");
    exact = outputs = 0;
    for (i = 0; i < OBSERVATIONS; ++i) {
        float obs[5], lib[4], gen[4];
        int k;
        for (k = 0; k < 5; ++k) {
            obs[k] = test_rng_uniform(&rng, -3.0f, 3.0f);
        }
        OK(rlc_mlp_predict(net, obs, 5, lib, 4));
        mixed_policy_predict(obs, gen);
        for (k = 0; k < 4; ++k) {
            uint32_t d = ulps(lib[k], gen[k]);
            double diff = fabs((double)lib[k] - (double)gen[k]);
            worst = d > worst ? d : worst;
            worst_abs = diff > worst_abs ? diff : worst_abs;
            exact += d == 0;
            outputs += 1;
        }
    }
    printf("every-activation network: %lu of %lu outputs bit-identical, largest difference %u ulp"
           " (%.2e absolute)\n",
           exact, outputs, (unsigned)worst, worst_abs);
    CHECK(worst_abs <= 1e-5);
    return checks_finish();
}
