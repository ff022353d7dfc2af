/* Interposes the C allocator so that a test can assert that the library
 * makes no call to it at all. Define RLC_TEST_HEAP_HOOKS in exactly one
 * translation unit of a program built without sanitizers (AddressSanitizer
 * and Valgrind bring their own allocator); elsewhere the counters exist
 * but stay 0 and heap_hooks_active() says so. */
#ifndef FFI_TESTS_HEAP_HOOKS_H
#define FFI_TESTS_HEAP_HOOKS_H

#include <stddef.h>

/* Calls counted while watching. */
extern volatile unsigned long heap_calls;
/* Nonzero while calls are counted. */
extern volatile int heap_watching;
/* 1 if this program's allocator is interposed. */
int heap_hooks_active(void);

#ifdef RLC_TEST_HEAP_HOOKS
volatile unsigned long heap_calls = 0;
volatile int heap_watching = 0;
int heap_hooks_active(void) { return 1; }

/* glibc's own entry points, which these replacements forward to. */
extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t count, size_t size);
extern void *__libc_realloc(void *ptr, size_t size);
extern void __libc_free(void *ptr);
extern void *__libc_memalign(size_t alignment, size_t size);

#define HEAP_COUNT() \
    do { \
        if (heap_watching) { \
            heap_calls += 1; \
        } \
    } while (0)

void *malloc(size_t size);
void *calloc(size_t count, size_t size);
void *realloc(void *ptr, size_t size);
void free(void *ptr);
int posix_memalign(void **out, size_t alignment, size_t size);
void *aligned_alloc(size_t alignment, size_t size);
void *memalign(size_t alignment, size_t size);

void *malloc(size_t size) {
    HEAP_COUNT();
    return __libc_malloc(size);
}
void *calloc(size_t count, size_t size) {
    HEAP_COUNT();
    return __libc_calloc(count, size);
}
void *realloc(void *ptr, size_t size) {
    HEAP_COUNT();
    return __libc_realloc(ptr, size);
}
void free(void *ptr) {
    HEAP_COUNT();
    __libc_free(ptr);
}
int posix_memalign(void **out, size_t alignment, size_t size) {
    void *p;
    HEAP_COUNT();
    p = __libc_memalign(alignment, size);
    if (p == NULL) {
        return 12; /* ENOMEM */
    }
    *out = p;
    return 0;
}
void *aligned_alloc(size_t alignment, size_t size) {
    HEAP_COUNT();
    return __libc_memalign(alignment, size);
}
void *memalign(size_t alignment, size_t size) {
    HEAP_COUNT();
    return __libc_memalign(alignment, size);
}
#else
volatile unsigned long heap_calls = 0;
volatile int heap_watching = 0;
int heap_hooks_active(void) { return 0; }
#endif

#endif
