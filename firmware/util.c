#include <string.h>

#include "board.h"
#include "rlcore.h"
#include "util.h"

uint32_t crc32_update(uint32_t crc, const void *data, size_t len) {
    const uint8_t *p = (const uint8_t *)data;
    size_t i;
    int bit;
    crc = ~crc;
    for (i = 0; i < len; ++i) {
        crc ^= p[i];
        for (bit = 0; bit < 8; ++bit) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return ~crc;
}

uint32_t float_bits(float v) {
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    return bits;
}

uint32_t ulp_distance(float a, float b) {
    uint32_t x = float_bits(a), y = float_bits(b);
    if ((x ^ y) >> 31) {
        return (x << 1 == 0 && y << 1 == 0) ? 0u : 0xFFFFFFFFu;
    }
    return x > y ? x - y : y - x;
}

void require_ok(uint32_t status, const char *label) {
    if (status != RLC_OK) {
        print_str(label);
        print_str(": ");
        print_str(rlc_status_str(status));
        print_nl();
        board_exit(1);
    }
}

int agent_memory_fits(size_t needed, size_t capacity) {
    print_str("agent memory ");
    print_u64(needed);
    print_str(" bytes (static array of ");
    print_u64(capacity);
    print_str(")\n");
    if (needed > capacity) {
        print_str("agent memory too small\n");
        return 0;
    }
    return 1;
}

void print_training_digest(uint64_t episodes, uint64_t steps, uint64_t updates, uint32_t returns_crc,
                           const uint8_t *policy, size_t policy_len) {
    print_str("digest: episodes ");
    print_u64(episodes);
    print_str(", steps ");
    print_u64(steps);
    print_str(", updates ");
    print_u64(updates);
    print_str(", returns crc32 ");
    print_hex32(returns_crc);
    print_str(", policy crc32 ");
    print_hex32(crc32_update(0, policy, policy_len - 4u)); /* the saved CRC */
    print_nl();
}
