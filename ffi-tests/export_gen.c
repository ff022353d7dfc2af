/* Writes a network that uses every activation (5 -> 24 tanh -> 16 sigmoid
 * -> 12 silu -> 10 leaky_relu -> 8 relu -> 4 softmax), from a fixed seed,
 * as saved bytes and as C source, for export_check.
 * Usage: export_gen DIR */
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "rlcore.h"

static uint64_t mem[1u << 14];
static uint8_t saved[1u << 16];
static char source[1u << 20];

static void write_file(const char *dir, const char *name, const void *data, size_t len) {
    char path[1024];
    FILE *f;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f != NULL) {
        CHECK(fwrite(data, 1, len, f) == len);
        CHECK(fclose(f) == 0);
    }
}

int main(int argc, char **argv) {
    static const uint32_t units[6] = {24, 16, 12, 10, 8, 4};
    static const uint32_t activations[6] = {RLC_ACTIVATION_TANH,       RLC_ACTIVATION_SIGMOID,
                                            RLC_ACTIVATION_SILU,       RLC_ACTIVATION_LEAKY_RELU,
                                            RLC_ACTIVATION_RELU,       RLC_ACTIVATION_SOFTMAX};
    rlc_mlp_config cfg;
    rlc_mlp *net = NULL;
    size_t len = 0, text_len = 0;
    unsigned i;
    if (argc != 2) {
        fprintf(stderr, "usage: export_gen DIR\n");
        return 2;
    }
    memset(&cfg, 0, sizeof cfg);
    cfg.inputs = 5;
    cfg.layer_count = 6;
    for (i = 0; i < 6; ++i) {
        cfg.layers[i].units = units[i];
        cfg.layers[i].activation = activations[i];
        /* Wide weights, so that the nonlinear parts of every activation,
         * and negative inputs of the leaky ReLU, are exercised. */
        cfg.layers[i].init = RLC_INIT_UNIFORM;
        cfg.layers[i].init_limit = 1.5f;
    }
    OK(rlc_mlp_init(&cfg, 2024, mem, sizeof mem, &net));
    OK(rlc_mlp_save(net, saved, sizeof saved, &len));
    OK(rlc_mlp_export_c(net, "mixed_policy", 12, source, sizeof source, &text_len));
    write_file(argv[1], "mixed_policy.rlc", saved, len);
    write_file(argv[1], "mixed_policy.c", source, text_len);
    return checks_finish();
}
