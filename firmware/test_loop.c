/* Closed-loop test: the firmware runs the CartPole of env.h with the
 * host-trained policies (loaded from saved bytes through the C API, and the
 * trained one also as exported C source) for the episodes the host ran
 * from the same seed; each episode's return and trajectory CRC must equal
 * the host's. */
#include <string.h>

#include "board.h"
#include "episode.h"
#include "rlcore.h"

static uint64_t policy_mem[2416]; /* a 4-64-64-2 policy needs 19,280 bytes here */

static int act_mlp(void *context, const float *obs, uint32_t *action) {
    return (int)rlc_mlp_act((rlc_mlp *)context, obs, 4, action);
}

static int act_exported(void *context, const float *obs, uint32_t *action) {
    (void)context;
    *action = exported_policy_act(obs);
    return 0;
}

static rlc_mlp *load(const uint8_t *bytes, size_t len) {
    rlc_saved_info info;
    rlc_mlp *net = 0;
    size_t size = 0, align = 0;
    require_ok(rlc_saved_inspect(bytes, len, &info), "rlc_saved_inspect");
    require_ok(rlc_mlp_mem_size(&info.network, &size, &align), "rlc_mlp_mem_size");
    if (size > sizeof policy_mem) {
        print_str("policy memory too small\n");
        board_exit(1);
    }
    require_ok(rlc_mlp_init(&info.network, 0, policy_mem, sizeof policy_mem, &net), "rlc_mlp_init");
    require_ok(rlc_mlp_load(net, bytes, len), "rlc_mlp_load");
    return net;
}

/* Runs the episodes and compares them with the host's; returns the number
 * of episodes that differ. */
static uint32_t compare(const char *what, policy_fn policy, void *context,
                        const episode_record *host) {
    test_rng rng = {LOOP_SEED};
    uint32_t e, differ = 0;
    print_str(what);
    print_str(": returns");
    for (e = 0; e < LOOP_EPISODES; ++e) {
        episode_record record = {0, 0};
        float ret;
        require_ok((uint32_t)run_episode(&rng, policy, context, &record), "policy");
        memcpy(&ret, &record.return_bits, sizeof ret);
        print_str(" ");
        print_fixed(ret, 0);
        if (record.return_bits != host[e].return_bits ||
            record.trajectory_crc != host[e].trajectory_crc) {
            differ += 1;
            print_str("(host: different)");
        }
    }
    print_str("\n");
    print_str(what);
    print_str(": ");
    print_u64(LOOP_EPISODES - differ);
    print_str(" of ");
    print_u64(LOOP_EPISODES);
    print_str(" episodes equal to the host's (return and trajectory CRC)\n");
    return differ;
}

int main(void) {
    uint32_t differ = 0;
    differ += compare("trained policy, library", act_mlp, load(trained_policy, trained_policy_len),
                      trained_episodes);
    differ += compare("trained policy, exported C", act_exported, 0, trained_episodes);
    differ += compare("episode-150 policy, library", act_mlp,
                      load(early_policy, early_policy_len), early_episodes);
    return report_stack() && differ == 0 ? 0 : 1;
}
