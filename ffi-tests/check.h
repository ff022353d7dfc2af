/* Minimal test bookkeeping for the C programs: every check is counted, a
 * failure is printed with its location, and the program ends with the line
 * "N passed, N failed" and exit status 0 only if nothing failed. */
#ifndef FFI_TESTS_CHECK_H
#define FFI_TESTS_CHECK_H

#include <stdio.h>
#include <stdlib.h>

#include "rlcore.h"

static unsigned long checks_passed = 0, checks_failed = 0;

static void check_true(int ok, const char *what, const char *file, int line) {
    if (ok) {
        checks_passed += 1;
    } else {
        checks_failed += 1;
        fprintf(stderr, "%s:%d: check failed: %s\n", file, line, what);
    }
}

static void check_status(rlc_status got, rlc_status want, const char *call, const char *file,
                         int line) {
    if (got == want) {
        checks_passed += 1;
    } else {
        checks_failed += 1;
        fprintf(stderr, "%s:%d: %s returned %u (%s), expected %u (%s)\n", file, line, call,
                (unsigned)got, rlc_status_str(got), (unsigned)want, rlc_status_str(want));
    }
}

#define CHECK(cond) check_true((cond) ? 1 : 0, #cond, __FILE__, __LINE__)
#define EXPECT(want, call) check_status((call), (want), #call, __FILE__, __LINE__)
#define OK(call) EXPECT(RLC_OK, call)

static int checks_finish(void) {
    printf("%lu passed, %lu failed\n", checks_passed, checks_failed);
    return checks_failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}

#endif
