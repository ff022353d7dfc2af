/* Kernel test: networks of random shapes (1 to 20 inputs, 1 to 3 layers of
 * 1 to 40 units, so that every column tile of the Arm kernel, 16, 8, 4, 2
 * and 1 wide, the two-column kernel, and every remainder of the inputs
 * modulo 8 are exercised) with ReLU, leaky-ReLU and linear layers, through
 * rlc_mlp_predict, against a plain C reference of the library's contract:
 * each output starts from its bias and receives the products in ascending
 * input order, each by fmaf (one rounding); then the activation. Every
 * output must be equal bit for bit, for weights of ordinary, very large
 * and very small magnitudes. */
#include <string.h>

#include <math.h>

#include "board.h"
#include "rlcore.h"
#include "util.h"

#define NETWORKS 300u
#define INPUTS_PER_NETWORK 20u
#define MAX_UNITS 40u

static uint64_t mem[4096];
static float params[8192];

static float reference_activation(uint32_t code, float v) {
    switch (code) {
    case RLC_ACTIVATION_RELU:
        return v > 0.0f ? v : 0.0f;
    case RLC_ACTIVATION_LEAKY_RELU:
        return v <= 0.0f ? v * 0.01f : v;
    default:
        return v;
    }
}

/* The contract, written plainly (params as rlc_mlp_params lays them out). */
static void reference(const rlc_mlp_config *cfg, const float *x0, float *out) {
    float a[MAX_UNITS], b[MAX_UNITS];
    const float *p = params, *x = x0;
    uint32_t layer, j, k, fan_in = cfg->inputs;
    for (layer = 0; layer < cfg->layer_count; ++layer) {
        uint32_t units = cfg->layers[layer].units;
        const float *w = p, *bias = p + fan_in * units;
        float *y = (layer + 1 == cfg->layer_count) ? out : (layer % 2 == 0 ? a : b);
        for (j = 0; j < units; ++j) {
            float acc = bias[j];
            for (k = 0; k < fan_in; ++k) {
                acc = fmaf(x[k], w[k * units + j], acc);
            }
            y[j] = reference_activation(cfg->layers[layer].activation, acc);
        }
        p += (fan_in + 1) * units;
        x = y;
        fan_in = units;
    }
}

/* SplitMix64 (Vigna), as ffi-tests/cartpole.h's generator. */
static uint64_t next(uint64_t *state) {
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* Which paths of the Arm kernel (src/linalg/vfp.rs) a layer of `units`
 * outputs and `fan_in` inputs takes: bits 0-4 the column tiles of 16, 8,
 * 4, 2 and 1, bit 5 the two-column kernel, bits 8-15 the remainder of
 * `fan_in` modulo 8 (0 to 7), bit 16 at least one block of eight inputs. */
static uint32_t kernel_paths(uint32_t units, uint32_t fan_in) {
    uint32_t paths = (1u << (8 + fan_in % 8)) | (fan_in >= 8 ? 1u << 16 : 0u), j = 0;
    if (units == 2) {
        return paths | 1u << 5;
    }
    while (j < units) {
        uint32_t left = units - j, bit = left >= 16 ? 0 : left >= 8 ? 1 : left >= 4 ? 2 : left >= 2 ? 3 : 4;
        paths |= 1u << bit;
        j += 16u >> bit;
    }
    return paths;
}

static uint32_t draw(uint64_t *rng, uint32_t below) { return (uint32_t)(next(rng) % below); }

/* Uniform in [-2, 2). */
static float uniform2(uint64_t *rng) {
    return -2.0f + 4.0f * ((float)(next(rng) >> 40) * (1.0f / 16777216.0f));
}

int main(void) {
    static const uint32_t activations[3] = {RLC_ACTIVATION_RELU, RLC_ACTIVATION_LEAKY_RELU,
                                            RLC_ACTIVATION_LINEAR};
    uint64_t rng = 2718;
    uint32_t net_index, compared = 0, differ = 0, paths = 0;
    const uint32_t all_paths = 0x1FF3Fu;
    for (net_index = 0; net_index < NETWORKS; ++net_index) {
        rlc_mlp_config cfg;
        rlc_mlp *net = 0;
        size_t size = 0, align = 0, count = 0;
        uint32_t i, s;
        /* One network in ten has weights up to 10^18, so that the sums of
         * later layers overflow and cancel (infinities, NaNs), and one in
         * ten weights down to 10^-20, so that products are subnormal. */
        float scale = net_index % 10 == 9 ? 1e18f : (net_index % 10 == 8 ? 1e-20f : 1.0f);
        memset(&cfg, 0, sizeof cfg);
        cfg.inputs = 1 + draw(&rng, 20);
        cfg.layer_count = 1 + draw(&rng, 3);
        for (i = 0; i < cfg.layer_count; ++i) {
            cfg.layers[i].units = 1 + draw(&rng, MAX_UNITS);
            cfg.layers[i].activation = activations[draw(&rng, 3)];
            cfg.layers[i].init = RLC_INIT_UNIFORM;
            cfg.layers[i].init_limit = 1.0f;
            paths |= kernel_paths(cfg.layers[i].units, i == 0 ? cfg.inputs : cfg.layers[i - 1].units);
        }
        require_ok(rlc_mlp_mem_size(&cfg, &size, &align), "rlc_mlp_mem_size");
        if (size > sizeof mem) {
            print_str("memory too small\n");
            return 1;
        }
        require_ok(rlc_mlp_init(&cfg, net_index, mem, sizeof mem, &net), "rlc_mlp_init");
        require_ok(rlc_mlp_param_count(net, &count), "rlc_mlp_param_count");
        if (count > sizeof params / sizeof params[0]) {
            print_str("parameter buffer too small\n");
            return 1;
        }
        require_ok(rlc_mlp_params(net, params, count), "rlc_mlp_params");
        for (i = 0; i < count; ++i) {
            params[i] *= scale;
        }
        require_ok(rlc_mlp_set_params(net, params, count), "rlc_mlp_set_params");
        for (s = 0; s < INPUTS_PER_NETWORK; ++s) {
            float x[20], got[MAX_UNITS], want[MAX_UNITS];
            uint32_t outputs = cfg.layers[cfg.layer_count - 1].units;
            for (i = 0; i < cfg.inputs; ++i) {
                x[i] = uniform2(&rng);
            }
            require_ok(rlc_mlp_predict(net, x, cfg.inputs, got, outputs), "rlc_mlp_predict");
            reference(&cfg, x, want);
            for (i = 0; i < outputs; ++i) {
                compared += 1;
                differ += float_bits(got[i]) != float_bits(want[i]);
            }
        }
    }
    print_str("kernels: ");
    print_u64(NETWORKS);
    print_str(" networks of random shapes, ");
    print_u64(compared - differ);
    print_str(" of ");
    print_u64(compared);
    print_str(" outputs equal to the C reference bit for bit; kernel paths covered: ");
    print_hex32(paths);
    print_str(paths == all_paths ? " (all)\n" : " (NOT all)\n");
    return report_stack() && differ == 0 && compared > 0 && paths == all_paths ? 0 : 1;
}
