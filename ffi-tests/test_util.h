/* Helpers shared by the API tests: misaligned pointers, and resealing
 * deliberately edited saved bytes with a new CRC. */
#ifndef FFI_TESTS_TEST_UTIL_H
#define FFI_TESTS_TEST_UTIL_H

#include <stddef.h>
#include <stdint.h>

/* A pointer `offset` bytes past `p`, for misaligned arguments (made through
 * an integer, so that no misaligned pointer is dereferenced by this code). */
static inline void *offset_ptr(void *p, size_t offset) {
    return (void *)((uintptr_t)p + offset);
}

/* CRC-32 (IEEE), bitwise, to reseal deliberately edited saved bytes. */
static inline uint32_t crc32(const uint8_t *data, size_t len) {
    uint32_t crc = 0xffffffffu;
    size_t i;
    int bit;
    for (i = 0; i < len; ++i) {
        crc ^= data[i];
        for (bit = 0; bit < 8; ++bit) {
            crc = (crc & 1u) ? 0xedb88320u ^ (crc >> 1) : crc >> 1;
        }
    }
    return ~crc;
}

static inline uint32_t read_u32(const uint8_t *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static inline void write_u32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static inline void reseal(uint8_t *saved, size_t len) {
    write_u32(saved + len - 4, crc32(saved, len - 4));
}

#endif
