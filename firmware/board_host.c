/* The host side of board.h: the same test programs built natively, which
 * computes the host's half of every comparison. */
#include <stdio.h>
#include <stdlib.h>

#include "board.h"

void board_puts(const char *s) { fputs(s, stdout); }

void board_exit(int status) {
    fflush(stdout);
    exit(status);
}

uint64_t board_instructions(void) { return 0; }
int board_counts_instructions(void) { return 0; }
uint32_t board_stack_used(void) { return 0; }
uint32_t board_stack_size(void) { return 0; }
uint64_t board_semihost_elapsed(void) { return 0; }
uint32_t board_semihost_tickfreq(void) { return 0; }
uint32_t board_semihost_clock(void) { return 0; }
