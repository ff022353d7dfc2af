/* A program that finds rlcore as an installed C library (pkg-config or
 * CMake's find_package), as a user's program would; scripts/check-install
 * builds it against the shared and the static library of a fresh install
 * and, with RLCORE_CONSUMER_BOARD, for the Cortex-M4F under QEMU (output
 * through firmware/board.h).
 *
 * It makes the default policy network (4-64-64-2) in static memory of the
 * size rlc_mlp_mem_size gives, acts once, and prints each call's status,
 * the action, the outputs' bits and the kernel path. Exits 0 only if
 * header and library agree and every call succeeded. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "rlcore.h"

#ifdef RLCORE_CONSUMER_BOARD
#include "board.h"
static void say(const char *s) { board_puts(s); }
#else
#include <stdio.h>
static void say(const char *s) { fputs(s, stdout); }
#endif

/* No printf: the board has none (newlib's allocates). */
static void say_u32(uint32_t v) {
    char buf[11];
    int i = 10;
    buf[i] = '\0';
    do {
        buf[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    say(&buf[i]);
}

static void say_bits(float v) {
    static const char digits[] = "0123456789abcdef";
    char buf[11] = "0x";
    uint32_t bits;
    int i;
    memcpy(&bits, &v, sizeof bits);
    for (i = 0; i < 8; ++i) {
        buf[2 + i] = digits[(bits >> (28 - 4 * i)) & 0xFu];
    }
    buf[10] = '\0';
    say(buf);
}

/* Prints "what: <status string>"; 1 on RLC_OK. */
static int check(const char *what, rlc_status status) {
    say(what);
    say(": ");
    say(rlc_status_str(status));
    say("\n");
    return status == RLC_OK;
}

/* The network's memory, caller-owned as the C API wants it; the union
 * aligns it for RLC_MEM_ALIGN (8). */
static union {
    uint64_t align;
    unsigned char bytes[48 * 1024];
} mem;

int main(void) {
    rlc_mlp_config config;
    rlc_mlp *mlp = NULL;
    size_t size = 0, align = 0;
    const float obs[4] = {0.01f, -0.02f, 0.03f, 0.04f};
    float out[2] = {0.0f, 0.0f};
    uint32_t action = 0;

    say("rlcore ");
    say(rlc_version_string());
    say("\n");
    if (rlc_version() != RLC_VERSION || rlc_abi_version() != RLC_ABI_VERSION) {
        say("header and library disagree on the version\n");
        return 1;
    }
    if (!check("config_default", rlc_mlp_config_default(&config)) ||
        !check("mem_size", rlc_mlp_mem_size(&config, &size, &align))) {
        return 1;
    }
    say("memory: ");
    say_u32((uint32_t)size);
    say(" bytes\n");
    if (size > sizeof mem.bytes || (uintptr_t)mem.bytes % align != 0u) {
        say("the static memory is too small or misaligned\n");
        return 1;
    }
    if (!check("init", rlc_mlp_init(&config, 7u, mem.bytes, size, &mlp)) ||
        !check("act", rlc_mlp_act(mlp, obs, 4, &action)) ||
        !check("predict", rlc_mlp_predict(mlp, obs, 4, out, 2))) {
        return 1;
    }
    say("action: ");
    say_u32(action);
    say("\noutputs: ");
    say_bits(out[0]);
    say(" ");
    say_bits(out[1]);
    say("\nkernel path: ");
    say(rlc_kernel_path_name(rlc_kernel_path()));
    say("\n");
    return 0;
}
