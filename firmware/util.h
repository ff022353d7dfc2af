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

/* Prints "agent memory <needed> bytes (static array of <capacity>)" and a
 * newline; returns 1 if the agent fits, else also prints "agent memory too
 * small" and returns 0 (the training programs then exit with 1). */
int agent_memory_fits(size_t needed, size_t capacity);

/* The training programs' digest line, which run-tests compares between the
 * host build and the firmware: the agent's counters, the CRC of every
 * episode's return, and the CRC of the saved policy (without its own
 * trailing CRC). */
void print_training_digest(uint64_t episodes, uint64_t steps, uint64_t updates, uint32_t returns_crc,
                           const uint8_t *policy, size_t policy_len);

#endif
