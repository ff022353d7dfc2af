/* The inference-only firmware with the policy exported as C source
 * (rlc_mlp_export_c): the weights are const arrays in flash, and neither
 * the library nor any RAM for weights is needed. Exits 0. */
#include "board.h"
#include "gen_data.h"

int main(void) {
    static const float states[3][4] = {
        {0.0f, 0.0f, 0.05f, 0.0f}, {0.0f, 0.0f, -0.05f, 0.0f}, {0.1f, 0.5f, 0.0f, -0.3f}};
    uint32_t i;
    print_str("actions:");
    for (i = 0; i < 3; ++i) {
        print_str(" ");
        print_u64(exported_policy_act(states[i]));
    }
    print_nl();
    return report_stack() ? 0 : 1;
}
