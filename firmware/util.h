/* Small helpers shared by the test programs. */
#ifndef FIRMWARE_UTIL_H
#define FIRMWARE_UTIL_H

#include <stddef.h>
#include <stdint.h>

/* CRC-32 (IEEE 802.3, zlib's crc32) of `len` bytes, continuing from `crc`
 * (start from 0). Bitwise: no table in flash. */
uint32_t crc32_update(uint32_t crc, const void *data, size_t len);

/* The bits of a float, for exact comparisons and digests. */
uint32_t float_bits(float v);

/* Units in the last place between two finite floats of the same sign
 * (saturating; a sign change counts as a large distance). */
uint32_t ulp_distance(float a, float b);

/* Prints "label: <status string>" and exits with 1 unless `status` is OK. */
void require_ok(uint32_t status, const char *label);

#endif
