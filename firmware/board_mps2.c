/* The microcontroller side of board.h, for QEMU's mps2-an386 (Cortex-M4F)
 * and mps2-an505 (Cortex-M33, run in its secure state): the vector table
 * and reset code, semihosting output and exit status, SysTick as an
 * instruction counter, a painted stack, and the C library functions the
 * Rust static library and newlib would otherwise bring with an operating
 * system behind them (abort). Nothing here allocates, and no allocator is
 * linked: the firmware has no _sbrk, so any use of malloc fails the link. */
#include <stdint.h>
#include <string.h>

#include "board.h"

/* Linker-script symbols (sections.ld). */
extern uint32_t __stack_bottom[], __stack_top[];
extern uint32_t __data_start[], __data_end[], __data_load[];
extern uint32_t __bss_start[], __bss_end[];

int main(void);

/* ---- semihosting (Arm's "Semihosting for AArch32 and AArch64", v2) ---- */

#define SYS_WRITE0 0x04u
#define SYS_CLOCK 0x10u
#define SYS_EXIT_EXTENDED 0x20u
#define SYS_ELAPSED 0x30u
#define SYS_TICKFREQ 0x31u
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

static uint32_t semihost(uint32_t op, const void *arg) {
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static char out_buf[128];
static unsigned out_len;

static void flush(void) {
    if (out_len > 0) {
        out_buf[out_len] = '\0';
        semihost(SYS_WRITE0, out_buf);
        out_len = 0;
    }
}

void board_puts(const char *s) {
    for (; *s != '\0'; ++s) {
        out_buf[out_len++] = *s;
        if (*s == '\n' || out_len + 1 >= sizeof out_buf) {
            flush();
        }
    }
}

void board_exit(int status) {
    /* SYS_EXIT_EXTENDED carries the status to QEMU's exit code. */
    uint32_t block[2] = {ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status};
    flush();
    semihost(SYS_EXIT_EXTENDED, block);
    for (;;) {
    }
}

uint64_t board_semihost_elapsed(void) {
    uint32_t ticks[2] = {0, 0};
    if (semihost(SYS_ELAPSED, ticks) != 0) {
        return 0;
    }
    return (uint64_t)ticks[1] << 32 | ticks[0];
}

uint32_t board_semihost_tickfreq(void) { return semihost(SYS_TICKFREQ, 0); }

uint32_t board_semihost_clock(void) { return semihost(SYS_CLOCK, 0); }

/* The Rust library's panic handler calls abort (panic = "abort"). */
void abort(void) {
    board_puts("\nabort() called (a Rust panic or a failed check)\n");
    board_exit(134);
}

/* ---- SysTick as an instruction counter ----
 * QEMU clocks SysTick from the board's system clock in its virtual time
 * (25 MHz on the AN386, 20 MHz on the AN505). Under `-icount shift=0` every
 * instruction advances virtual time by exactly 1 ns, so one tick is
 * BOARD_CLOCK_RESOLUTION instructions (40, 50). The 24-bit counter
 * wraps every 2^24 ticks; its interrupt counts the wraps. bench.c checks the
 * conversion against loops of known length. */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_RELOAD 0x00FFFFFFu

static volatile uint32_t systick_wraps;

void systick_handler(void) { systick_wraps += 1; }

static void systick_start(void) {
    SYST_RVR = SYST_RELOAD;
    SYST_CVR = 0;
    /* Enable, interrupt on wrap, processor clock; then wait for the first
     * reload (the counter reads 0 until then) and count wraps from there. */
    SYST_CSR = 0x7u;
    while (SYST_CVR == 0u) {
    }
    systick_wraps = 0;
}

uint64_t board_instructions(void) {
    uint32_t wraps, value;
    do {
        wraps = systick_wraps;
        value = SYST_CVR;
    } while (wraps != systick_wraps);
    return ((uint64_t)wraps * (SYST_RELOAD + 1u) + (SYST_RELOAD - value)) *
           BOARD_CLOCK_RESOLUTION;
}

int board_counts_instructions(void) { return 1; }

/* ---- stack ---- */
#define STACK_PAINT 0xC0FFEE11u

uint32_t board_stack_size(void) {
    return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)__stack_bottom);
}

uint32_t board_stack_used(void) {
    const uint32_t *p = __stack_bottom;
    while (p < __stack_top && *p == STACK_PAINT) {
        ++p;
    }
    return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)p);
}

/* ---- reset and faults ---- */

static void fault(const char *what) {
    board_puts("\nfault: ");
    board_puts(what);
    board_puts("\n");
    board_exit(135);
}

void hardfault_handler(void) { fault("HardFault"); }
void memmanage_handler(void) { fault("MemManage"); }
void busfault_handler(void) { fault("BusFault"); }
void usagefault_handler(void) { fault("UsageFault"); }
void other_handler(void) { fault("unexpected exception"); }

void reset_handler(void) __attribute__((noreturn));
void reset_handler(void) {
    uint32_t *p;
    const uint32_t *q;
    /* Full access to the FPU (CP10, CP11) before any floating-point code;
     * the FPU comes out of reset with round-to-nearest, no flush-to-zero and
     * no default-NaN mode, IEEE 754 arithmetic as on the host. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    /* Paint the stack below this function's frame (at its top), leaving a
     * margin for the calls below. */
    {
        uintptr_t sp;
        __asm__ volatile("mov %0, sp" : "=r"(sp));
        for (p = __stack_bottom; (uintptr_t)p < sp - 256u; ++p) {
            *p = STACK_PAINT;
        }
    }
    for (p = __data_start, q = __data_load; p < __data_end; ++p, ++q) {
        *p = *q;
    }
    for (p = __bss_start; p < __bss_end; ++p) {
        *p = 0;
    }
    /* Bus, memory-management and usage faults get their own handlers. */
    *(volatile uint32_t *)0xE000ED24u |= 0x7u << 16;
    systick_start();
    board_exit(main());
}

typedef void (*vector)(void);

__attribute__((section(".vectors"), used)) static const vector vectors[16] = {
    (vector)(uintptr_t)__stack_top,
    reset_handler,
    other_handler,      /* NMI */
    hardfault_handler,
    memmanage_handler,
    busfault_handler,
    usagefault_handler,
    0,
    0,
    0,
    0,
    other_handler,      /* SVCall */
    other_handler,      /* debug monitor */
    0,
    other_handler,      /* PendSV */
    systick_handler,
};
