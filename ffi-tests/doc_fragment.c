/* The program around each example of docs/c-api.md that is a fragment (no
 * main() of its own): the fragment, extracted from the guide into the file
 * DOC_FRAGMENT names, is the body of main(), with the #includes and the
 * TRY macro of the guide's first example, as the guide says. The Makefile
 * compiles it with the strict flags and checks its exit status and its
 * output against the guide. */
#include <stdio.h>
#include <stdlib.h>

#include "rlcore.h"

/* Stops at the first call that is refused, saying which and why. */
#define TRY(call) do { rlc_status s_ = (call); if (s_ != RLC_OK) { \
    fprintf(stderr, "%s: %s\n", #call, rlc_status_str(s_)); return 1; } } while (0)

int main(void) {
#include DOC_FRAGMENT
    return 0;
}
