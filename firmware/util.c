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
