/* Number formatting over board_puts, shared by both boards. */
#include "board.h"

void print_str(const char *s) { board_puts(s); }

void print_nl(void) { board_puts("\n"); }

void print_u64(uint64_t v) {
    char buf[21];
    int i = 20;
    buf[i] = '\0';
    do {
        buf[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    board_puts(&buf[i]);
}

void print_i32(int32_t v) {
    if (v < 0) {
        board_puts("-");
        print_u64((uint64_t)(-(int64_t)v));
    } else {
        print_u64((uint64_t)v);
    }
}

void print_hex32(uint32_t v) {
    static const char digits[] = "0123456789abcdef";
    char buf[11];
    int i;
    buf[0] = '0';
    buf[1] = 'x';
    for (i = 0; i < 8; ++i) {
        buf[2 + i] = digits[(v >> (28 - 4 * i)) & 0xfu];
    }
    buf[10] = '\0';
    board_puts(buf);
}

void print_fixed(float v, unsigned decimals) {
    uint64_t scale = 1, whole, frac;
    unsigned i;
    char buf[24];
    if (v != v) {
        board_puts("nan");
        return;
    }
    if (v < 0.0f) {
        board_puts("-");
        v = -v;
    }
    if (v > 1e15f) {
        board_puts("inf");
        return;
    }
    for (i = 0; i < decimals; ++i) {
        scale *= 10u;
    }
    whole = (uint64_t)v;
    frac = (uint64_t)((double)(v - (float)whole) * (double)scale);
    print_u64(whole);
    if (decimals > 0) {
        buf[0] = '.';
        for (i = 0; i < decimals; ++i) {
            buf[decimals - i] = (char)('0' + (int)(frac % 10u));
            frac /= 10u;
        }
        buf[decimals + 1] = '\0';
        board_puts(buf);
    }
}

int report_stack(void) {
    uint32_t used = board_stack_used(), size = board_stack_size();
    if (size == 0) {
        return 1;
    }
    print_str("stack: ");
    print_u64(used);
    print_str(" of ");
    print_u64(size);
    print_str(" bytes used (high-water mark)\n");
    if (used + 256u > size) {
        print_str("stack: reservation nearly or wholly used: possible overflow\n");
        return 0;
    }
    return 1;
}
