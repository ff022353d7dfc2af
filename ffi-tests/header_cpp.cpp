// The header compiled as C++17 (with -Wall -Wextra -Werror), and a few
// calls through it, so that the extern "C" linkage is exercised too.
#include "rlcore.h"

#include <cstdint>
#include <cstdio>

static std::uint64_t memory[1 << 12];

int main() {
    rlc_mlp_config config;
    rlc_mlp *net = nullptr;
    std::size_t size = 0, align = 0;
    std::uint32_t action = 9;
    const float obs[4] = {0.0f, 0.1f, -0.1f, 0.2f};
    bool ok = rlc_version() == RLC_VERSION && rlc_abi_version() == RLC_ABI_VERSION;
    ok = ok && rlc_mlp_config_default(&config) == RLC_OK;
    ok = ok && rlc_mlp_mem_size(&config, &size, &align) == RLC_OK && size <= sizeof memory;
    ok = ok && rlc_mlp_init(&config, 3, memory, sizeof memory, &net) == RLC_OK;
    ok = ok && rlc_mlp_act(net, obs, 4, &action) == RLC_OK && action < 2;
    ok = ok && rlc_mlp_act(nullptr, obs, 4, &action) == RLC_ERR_NULL;
    std::printf("C++17: rlcore %s, header and library agree: %s\n", rlc_version_string(),
                ok ? "yes" : "no");
    std::printf("%d passed, %d failed\n", ok ? 1 : 0, ok ? 0 : 1);
    return ok ? 0 : 1;
}
