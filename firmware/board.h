/* What a test program needs from the machine it runs on: text output, an
 * exit status, and a clock that counts instructions. Two implementations:
 * board_mps2.c (the Cortex-M4F under QEMU: semihosting and SysTick) and
 * board_host.c (the same programs built natively, which gives the host's
 * side of every comparison). */
#ifndef FIRMWARE_BOARD_H
#define FIRMWARE_BOARD_H

#include <stdint.h>

/* Writes a NUL-terminated string to the console (buffered until a newline). */
void board_puts(const char *s);

/* Ends the program with `status` (0 success); flushes the output first. */
void board_exit(int status) __attribute__((noreturn));

/* Instructions executed since start-up, read from SysTick (see
 * board_mps2.c: exact to within BOARD_CLOCK_RESOLUTION under QEMU's
 * `-icount shift=0`); 0 on the host, which does not measure. */
uint64_t board_instructions(void);

/* 1 where board_instructions() measures something. */
int board_counts_instructions(void);

/* Instructions per tick of the clock behind board_instructions(): QEMU
 * clocks SysTick from the board's system clock, 25 MHz on the AN386 (one
 * tick, 40 ns, is 40 instructions at one per virtual ns) and 20 MHz on the
 * AN505 (50); the Makefile passes the AN505's. */
#ifndef BOARD_CLOCK_RESOLUTION
#define BOARD_CLOCK_RESOLUTION 40u
#endif

/* Semihosting's clocks, SYS_ELAPSED (ticks of SYS_TICKFREQ per second)
 * and SYS_CLOCK (centiseconds), for bench.c's check of which clock follows
 * QEMU's instruction count; 0 on the host. */
uint64_t board_semihost_elapsed(void);
uint32_t board_semihost_tickfreq(void);
uint32_t board_semihost_clock(void);

/* Bytes of stack used so far (high-water mark of the painted stack) and
 * reserved; 0 on the host. */
uint32_t board_stack_used(void);
uint32_t board_stack_size(void);

/* Prints the stack's high-water mark (on the M4F); returns 0 if it came
 * within 256 bytes of the reservation's end (an overflow would run into
 * the unmapped space below RAM, whose writes QEMU ignores), else 1. */
int report_stack(void);

/* Formatting helpers (no printf: newlib's pulls in malloc). */
void print_str(const char *s);
void print_u64(uint64_t v);
void print_i32(int32_t v);
void print_hex32(uint32_t v);
/* `v` with `decimals` digits after the point (rounded toward zero);
 * enough for reports, never used for comparisons (those use the bits). */
void print_fixed(float v, unsigned decimals);
void print_nl(void);

#endif
