/* Minimal test bookkeeping for the C programs: every check is counted, a
 * failure is printed with its location, and the program ends with the line
 * "N passed, N failed" and exit status 0 only if nothing failed. */
#ifndef FFI_TESTS_CHECK_H
#define FFI_TESTS_CHECK_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rlcore.h"

static unsigned long checks_passed = 0, checks_failed = 0;

/* Every (entry point, status) pair the checks saw, written at the end to
 * the file $RLC_STATUS_LOG names (appended, one "name code" line each), so
 * that check-status-docs can require each entry point's comment in
 * rlcore.h to name every status the tests got from it. A fixed table: it
 * is filled while the allocator is watched. */
#define CHECK_MAX_SEEN 4096
static struct {
    char name[48];
    unsigned code;
} checks_seen[CHECK_MAX_SEEN];
static unsigned checks_seen_len = 0, checks_seen_dropped = 0;

/* Notes that entry point `name` (or the call text starting with it)
 * returned `got`; returns `got`. */
static rlc_status check_note(const char *name, rlc_status got) {
    size_t len = 0;
    unsigned i;
    if (strncmp(name, "rlc_", 4) != 0) {
        return got;
    }
    while (len < sizeof checks_seen[0].name - 1 &&
           (name[len] == '_' || (name[len] >= 'a' && name[len] <= 'z') ||
            (name[len] >= '0' && name[len] <= '9'))) {
        len += 1;
    }
    if (name[len] != '\0' && name[len] != '(') {
        return got; /* not a call of an entry point */
    }
    for (i = 0; i < checks_seen_len; ++i) {
        if (checks_seen[i].code == (unsigned)got && strncmp(checks_seen[i].name, name, len) == 0 &&
            checks_seen[i].name[len] == '\0') {
            return got;
        }
    }
    if (checks_seen_len == CHECK_MAX_SEEN) {
        checks_seen_dropped += 1;
        return got;
    }
    memcpy(checks_seen[checks_seen_len].name, name, len);
    checks_seen[checks_seen_len].name[len] = '\0';
    checks_seen[checks_seen_len].code = (unsigned)got;
    checks_seen_len += 1;
    return got;
}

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
    check_note(call, got);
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
    const char *log = getenv("RLC_STATUS_LOG");
    if (log != NULL && log[0] != '\0') {
        FILE *f = fopen(log, "a");
        unsigned i;
        if (f == NULL) {
            perror(log);
            checks_failed += 1;
        } else {
            for (i = 0; i < checks_seen_len; ++i) {
                fprintf(f, "%s %u\n", checks_seen[i].name, checks_seen[i].code);
            }
            fclose(f);
        }
        if (checks_seen_dropped > 0) {
            fprintf(stderr, "check.h: %u (entry point, status) pairs beyond CHECK_MAX_SEEN\n",
                    checks_seen_dropped);
            checks_failed += 1;
        }
    }
    printf("%lu passed, %lu failed\n", checks_passed, checks_failed);
    return checks_failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}

#endif
