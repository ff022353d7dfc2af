/* Inference test: the policy trained on the host, loaded from its saved
 * bytes (in flash) into an rlc_mlp, runs the 10,000 observations the host
 * recorded; every output must equal the host's bit for bit. The same check
 * for the policy exported as C source (compiled here by arm-none-eabi-gcc),
 * and for three exported networks of other shapes against the library's
 * outputs on the host (every path of the exported Arm kernels).
 * Prints how many outputs are equal and the largest difference in ulp. */
#include <string.h>

#include "board.h"
#include "gen_data.h"
#include "rlcore.h"
#include "util.h"

static uint64_t policy_mem[2416]; /* a 4-64-64-2 policy needs 19,280 bytes here */

typedef struct {
    uint32_t equal, total, max_ulp, first_bad;
} tally;

/* Compares the n outputs for observation `index` with the host's bits. */
static void count(tally *t, uint32_t index, const float *got, const uint32_t *want_bits,
                  uint32_t n) {
    uint32_t j;
    for (j = 0; j < n; ++j) {
        float want;
        uint32_t d;
        memcpy(&want, &want_bits[j], sizeof want);
        t->total += 1;
        if (float_bits(got[j]) == want_bits[j]) {
            t->equal += 1;
            continue;
        }
        if (t->equal + 1 == t->total) {
            t->first_bad = index; /* every output before this one was equal */
        }
        d = ulp_distance(got[j], want);
        t->max_ulp = d > t->max_ulp ? d : t->max_ulp;
    }
}

static int report(const char *what, const tally *t) {
    print_str(what);
    print_str(": ");
    print_u64(t->equal);
    print_str(" of ");
    print_u64(t->total);
    print_str(" outputs equal to the host's bit for bit; largest difference ");
    print_u64(t->max_ulp);
    print_str(" ulp\n");
    return t->equal == t->total;
}

int main(void) {
    rlc_saved_info info;
    rlc_mlp *net = 0;
    size_t size = 0, align = 0;
    tally library = {0, 0, 0, 0}, exported = {0, 0, 0, 0};
    uint32_t i, actions_differ = 0;
    int ok;

    require_ok(rlc_saved_inspect(trained_policy, trained_policy_len, &info), "rlc_saved_inspect");
    require_ok(rlc_mlp_mem_size(&info.network, &size, &align), "rlc_mlp_mem_size");
    if (size > sizeof policy_mem) {
        print_str("policy memory too small\n");
        return 1;
    }
    require_ok(rlc_mlp_init(&info.network, 0, policy_mem, sizeof policy_mem, &net), "rlc_mlp_init");
    require_ok(rlc_mlp_load(net, trained_policy, trained_policy_len), "rlc_mlp_load");
    print_str("policy: ");
    print_u64(info.network.inputs);
    for (i = 0; i < info.network.layer_count; ++i) {
        print_str("-");
        print_u64(info.network.layers[i].units);
    }
    print_str(", ");
    print_u64(trained_policy_len);
    print_str(" saved bytes loaded from flash into ");
    print_u64(size);
    print_str(" bytes of RAM\n");

    for (i = 0; i < VECTOR_COUNT; ++i) {
        float obs[4], out[2], out_c[2];
        uint32_t action = 2;
        memcpy(obs, &vector_obs[4 * i], sizeof obs);
        require_ok(rlc_mlp_predict(net, obs, 4, out, 2), "rlc_mlp_predict");
        count(&library, i, out, &vector_out[2 * i], 2);
        require_ok(rlc_mlp_act(net, obs, 4, &action), "rlc_mlp_act");
        exported_policy_predict(obs, out_c);
        count(&exported, i, out_c, &vector_out[2 * i], 2);
        actions_differ += action != exported_policy_act(obs);
    }
    ok = report("library (rlc_mlp_predict)", &library);
    ok = report("exported C source (exported_policy_predict)", &exported) && ok;
    if (library.equal != library.total) {
        print_str("first observation with a difference: ");
        print_u64(library.first_bad);
        print_nl();
    }
    for (i = 0; i < SHAPE_COUNT; ++i) {
        tally shape = {0, 0, 0, 0};
        uint32_t v, n_out = shape_outputs[i];
        for (v = 0; v < SHAPE_VECTORS; ++v) {
            uint32_t base = i * SHAPE_VECTORS + v;
            float obs[SHAPE_MAX_IN], out_s[SHAPE_MAX_OUT];
            memcpy(obs, &shape_obs[base * SHAPE_MAX_IN], sizeof obs);
            shape_predict[i](obs, out_s);
            count(&shape, v, out_s, &shape_out[base * SHAPE_MAX_OUT], n_out);
        }
        print_str("exported shape ");
        print_u64(i);
        print_str(" (");
        print_u64(shape_inputs[i]);
        print_str(" inputs, ");
        print_u64(n_out);
        print_str(" outputs)");
        ok = report("", &shape) && ok;
    }
    print_str("greedy actions of the library and the exported source differ on ");
    print_u64(actions_differ);
    print_str(" observations\n");
    return report_stack() && ok && actions_differ == 0 ? 0 : 1;
}
