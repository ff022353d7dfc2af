/* The inference-only firmware whose footprint the README reports: a
 * policy's saved bytes in flash, loaded at start-up into a static rlc_mlp
 * (weights and one activation buffer; no training memory), then one greedy
 * action per observation. Here the observations are a few fixed states; a
 * product reads its sensors instead. Exits 0 if every call succeeded. */
#include "board.h"
#include "gen_data.h"
#include "rlcore.h"
#include "util.h"

/* 19,288 bytes: what rlc_mlp_mem_size asks for a 4-64-64-2 policy on this
 * target (checked at start-up). */
static uint64_t policy_mem[2411];

int main(void) {
    static const float states[3][4] = {
        {0.0f, 0.0f, 0.05f, 0.0f}, {0.0f, 0.0f, -0.05f, 0.0f}, {0.1f, 0.5f, 0.0f, -0.3f}};
    rlc_saved_info info;
    rlc_mlp *net = 0;
    size_t size = 0, align = 0;
    uint32_t i, action = 0;
    if (rlc_saved_inspect(trained_policy, trained_policy_len, &info) != RLC_OK ||
        rlc_mlp_mem_size(&info.network, &size, &align) != RLC_OK || size > sizeof policy_mem ||
        rlc_mlp_init(&info.network, 0, policy_mem, sizeof policy_mem, &net) != RLC_OK ||
        rlc_mlp_load(net, trained_policy, trained_policy_len) != RLC_OK) {
        print_str("policy load failed\n");
        return 1;
    }
    print_str("actions:");
    for (i = 0; i < 3; ++i) {
        if (rlc_mlp_act(net, states[i], 4, &action) != RLC_OK) {
            return 1;
        }
        print_str(" ");
        print_u64(action);
    }
    print_nl();
    return report_stack() ? 0 : 1;
}
