//! The matrix-product microkernel of hard-float Arm (Cortex-M4F, M7, M33):
//! VFP inline assembly, compiled only under `cfg(rlcore_vfp_asm)` (see
//! build.rs).
//!
//! The generic tiles of [`super::gemm`] compile on these cores to one load
//! per operand and a bounds check per step, about 4.5 instructions per
//! multiply-add. Here one row of `C` (`1×n`) receives `x·B` for a row `x`
//! of `A`, column tile by column tile: the tile's accumulators stay in
//! registers `s0…s15`, eight values of `x` are loaded at once into
//! `s24…s31` (`VLDM`), each row of the tile of `B` is loaded with one or two
//! `VLDM` into `s16…s23`, and each term is one `VFMA.F32` (a fused
//! multiply-add, rounded once, exactly as [`super::simd::fmaf`]). About 1.2
//! instructions per multiply-add for 16-column tiles.
//!
//! The order of the additions is the one every kernel keeps: each element
//! of `C` starts from its current value and receives `x[k]·B[k][j]` for
//! `k = 0, 1, …` in ascending order, so the results are bit-identical to
//! the generic kernels' on every target.

use core::arch::asm;

/// The assembly of one value of `k` for a tile of `$width` columns, whose
/// multiplier (a value of `x`) is in register `$x`: load the tile's row of
/// `B` from `{w}` (advancing it), one fused multiply-add per column, then
/// move `{w}` to the next row (`{skip}` bytes on).
macro_rules! k_step {
    (16, $x:literal) => {
        concat!(
            "vldmia {w}!, {{s16-s23}}\n",
            k_step!(@fma $x, s0 s16, s1 s17, s2 s18, s3 s19, s4 s20, s5 s21, s6 s22, s7 s23),
            "vldmia {w}!, {{s16-s23}}\n",
            k_step!(@fma $x, s8 s16, s9 s17, s10 s18, s11 s19, s12 s20, s13 s21, s14 s22, s15 s23),
            "add {w}, {w}, {skip}\n",
        )
    };
    (8, $x:literal) => {
        concat!(
            "vldmia {w}!, {{s16-s23}}\n",
            k_step!(@fma $x, s0 s16, s1 s17, s2 s18, s3 s19, s4 s20, s5 s21, s6 s22, s7 s23),
            "add {w}, {w}, {skip}\n",
        )
    };
    (4, $x:literal) => {
        concat!(
            "vldmia {w}!, {{s16-s19}}\n",
            k_step!(@fma $x, s0 s16, s1 s17, s2 s18, s3 s19),
            "add {w}, {w}, {skip}\n",
        )
    };
    (2, $x:literal) => {
        concat!(
            "vldmia {w}!, {{s16-s17}}\n",
            k_step!(@fma $x, s0 s16, s1 s17),
            "add {w}, {w}, {skip}\n",
        )
    };
    (1, $x:literal) => {
        concat!(
            "vldmia {w}!, {{s16}}\n",
            k_step!(@fma $x, s0 s16),
            "add {w}, {w}, {skip}\n",
        )
    };
    (@fma $x:literal, $($acc:ident $b:ident),+) => {
        concat!($("vfma.f32 ", stringify!($acc), ", ", $x, ", ", stringify!($b), "\n",)+)
    };
}

/// One tile: `c[0..W] = init[0..W] + Σ_k x[k]·w[k·n + 0..W]`, `k`
/// ascending (`init` may be `c` itself). The accumulators are loaded from
/// `init` and stored to `c` with one `VLDM`/`VSTM`; `k` runs in blocks of
/// eight (one `VLDM` of `x` each), then one by one.
macro_rules! tile_fn {
    ($name:ident, $width:tt, $accs:literal) => {
        /// # Safety
        /// `init` must be valid for reads and `c` for writes of the tile's
        /// width in floats, `x` for reads of `k` floats, and `w` for reads
        /// of `(k − 1)·n + width` floats, where `skip = 4·(n − width)`.
        #[inline(always)]
        unsafe fn $name(
            init: *const f32,
            c: *mut f32,
            x: *const f32,
            w: *const f32,
            skip: usize,
            k: usize,
        ) {
            // Safety: the caller's contract bounds every access; the
            // registers written are declared clobbered; no stack is used.
            unsafe {
                asm!(
                    concat!("vldmia {init}, {{", $accs, "}}"),
                    "lsrs {blocks}, {k}, #3",
                    "beq 3f",
                    "2:",
                    "vldmia {x}!, {{s24-s31}}",
                    k_step!($width, "s24"),
                    k_step!($width, "s25"),
                    k_step!($width, "s26"),
                    k_step!($width, "s27"),
                    k_step!($width, "s28"),
                    k_step!($width, "s29"),
                    k_step!($width, "s30"),
                    k_step!($width, "s31"),
                    "subs {blocks}, {blocks}, #1",
                    "bne 2b",
                    "3:",
                    "ands {k}, {k}, #7",
                    "beq 5f",
                    "4:",
                    "vldmia {x}!, {{s24}}",
                    k_step!($width, "s24"),
                    "subs {k}, {k}, #1",
                    "bne 4b",
                    "5:",
                    concat!("vstmia {c}, {{", $accs, "}}"),
                    init = in(reg) init,
                    c = in(reg) c,
                    x = inout(reg) x => _,
                    w = inout(reg) w => _,
                    skip = in(reg) skip,
                    k = inout(reg) k => _,
                    blocks = out(reg) _,
                    out("d0") _, out("d1") _, out("d2") _, out("d3") _,
                    out("d4") _, out("d5") _, out("d6") _, out("d7") _,
                    out("d8") _, out("d9") _, out("d10") _, out("d11") _,
                    out("d12") _, out("d13") _, out("d14") _, out("d15") _,
                    options(nostack),
                );
            }
        }
    };
}

tile_fn!(tile16, 16, "s0-s15");
tile_fn!(tile8, 8, "s0-s7");
tile_fn!(tile4, 4, "s0-s3");
tile_fn!(tile2, 2, "s0-s1");
tile_fn!(tile1, 1, "s0");

/// `c[0..2] = init[0..2] + Σ_k x[k]·w[2k..2k + 2]` for a matrix of exactly two columns
/// (a two-action output layer), whose rows are contiguous: eight rows of
/// `B` come with one `VLDM`, and no pointer moves between rows.
///
/// # Safety
/// `init` must be valid for reads and `c` for writes of 2 floats, `x` for
/// reads of `k` floats and `w` of `2k` floats.
#[inline(always)]
unsafe fn two_columns(init: *const f32, c: *mut f32, x: *const f32, w: *const f32, k: usize) {
    // Safety: the caller's contract bounds every access; the registers
    // written are declared clobbered; no stack is used.
    unsafe {
        asm!(
            "vldmia {init}, {{s0-s1}}",
            "lsrs {blocks}, {k}, #3",
            "beq 3f",
            "2:",
            "vldmia {x}!, {{s24-s31}}",
            "vldmia {w}!, {{s8-s23}}",
            k_step!(@fma "s24", s0 s8, s1 s9),
            k_step!(@fma "s25", s0 s10, s1 s11),
            k_step!(@fma "s26", s0 s12, s1 s13),
            k_step!(@fma "s27", s0 s14, s1 s15),
            k_step!(@fma "s28", s0 s16, s1 s17),
            k_step!(@fma "s29", s0 s18, s1 s19),
            k_step!(@fma "s30", s0 s20, s1 s21),
            k_step!(@fma "s31", s0 s22, s1 s23),
            "subs {blocks}, {blocks}, #1",
            "bne 2b",
            "3:",
            "ands {k}, {k}, #7",
            "beq 5f",
            "4:",
            "vldmia {x}!, {{s24}}",
            "vldmia {w}!, {{s16-s17}}",
            k_step!(@fma "s24", s0 s16, s1 s17),
            "subs {k}, {k}, #1",
            "bne 4b",
            "5:",
            "vstmia {c}, {{s0-s1}}",
            init = in(reg) init,
            c = in(reg) c,
            x = inout(reg) x => _,
            w = inout(reg) w => _,
            k = inout(reg) k => _,
            blocks = out(reg) _,
            out("d0") _, out("d1") _, out("d2") _, out("d3") _,
            out("d4") _, out("d5") _, out("d6") _, out("d7") _,
            out("d8") _, out("d9") _, out("d10") _, out("d11") _,
            out("d12") _, out("d13") _, out("d14") _, out("d15") _,
            options(nostack),
        );
    }
}

/// `c (1×n) = init + x (1×k) · b (k×n)`, `b` row-major, where `init` is
/// `Some(row)` (a bias) or `None` (start from `c`'s own values): column
/// tiles of 16, then 8, 4, 2 and 1 for the last columns (two columns alone
/// take a kernel of their own).
///
/// # Panics
/// If a slice is shorter than its dimensions require.
pub(crate) fn gemv(n: usize, k: usize, x: &[f32], b: &[f32], init: Option<&[f32]>, c: &mut [f32]) {
    let (x, b, c) = (&x[..k], &b[..k * n], &mut c[..n]);
    let cp = c.as_mut_ptr();
    // The starting values: a bias row, or `c` itself (then through the same
    // pointer the kernel writes with).
    let from: *const f32 = match init {
        Some(row) => row[..n].as_ptr(),
        None => cp,
    };
    if k == 0 {
        // Safety: `from` and `cp` point to n floats (they may be equal).
        unsafe { core::ptr::copy(from, cp, n) };
        return;
    }
    let (xp, wp) = (x.as_ptr(), b.as_ptr());
    if n == 2 {
        // Safety: `from` and `c` hold 2 floats, `x` k and `b` 2k.
        unsafe { two_columns(from, cp, xp, wp, k) };
        return;
    }
    let mut j = 0;
    while j < n {
        let width = match n - j {
            16.. => 16,
            8.. => 8,
            4.. => 4,
            2.. => 2,
            _ => 1,
        };
        let skip = 4 * (n - width);
        // Safety: `from[j..j + width]` and `c[j..j + width]` exist (width ≤
        // n − j); `x` holds `k` floats; the last row of the tile ends at
        // `(k − 1)·n + j + width ≤ k·n`, inside `b`.
        unsafe {
            let (from, cp, wp) = (from.add(j), cp.add(j), wp.add(j));
            match width {
                16 => tile16(from, cp, xp, wp, skip, k),
                8 => tile8(from, cp, xp, wp, skip, k),
                4 => tile4(from, cp, xp, wp, skip, k),
                2 => tile2(from, cp, xp, wp, skip, k),
                _ => tile1(from, cp, xp, wp, skip, k),
            }
        }
        j += width;
    }
}

/// ReLU of the four floats at `{p}`, advancing it.
macro_rules! relu_four {
    () => {
        concat!(
            "ldm {p}, {{r0-r3}}\n",
            "cmp r0, {inf}\n",
            "it hi\n",
            "movhi r0, #0\n",
            "cmp r1, {inf}\n",
            "it hi\n",
            "movhi r1, #0\n",
            "cmp r2, {inf}\n",
            "it hi\n",
            "movhi r2, #0\n",
            "cmp r3, {inf}\n",
            "it hi\n",
            "movhi r3, #0\n",
            "stm {p}!, {{r0-r3}}\n",
        )
    };
}

/// ReLU in place, with the semantics of
/// [`Activation::Relu`](crate::nn::Activation::Relu) (`z > 0 ? z : +0`, so
/// NaN and −0 give +0): on the bits, `z` stays exactly when its pattern is
/// at most that of +∞. Eight values per pass (two `LDM`/`STM` of four) and
/// three instructions each (compare, `IT`, conditional move), against seven
/// for the compiled loop, which moves every value through a VFP register.
pub(crate) fn relu_in_place(x: &mut [f32]) {
    let passes = x.len() / 8;
    if passes > 0 {
        // Safety: the loop reads and writes `8·passes ≤ x.len()` floats
        // from the start of `x`; r0–r3 are declared clobbered.
        unsafe {
            asm!(
                "2:",
                relu_four!(),
                relu_four!(),
                "subs {n}, {n}, #1",
                "bne 2b",
                p = inout(reg) x.as_mut_ptr() => _,
                n = inout(reg) passes => _,
                inf = in(reg) f32::INFINITY.to_bits(),
                out("r0") _, out("r1") _, out("r2") _, out("r3") _,
                options(nostack),
            );
        }
    }
    for v in &mut x[passes * 8..] {
        if v.to_bits() > f32::INFINITY.to_bits() {
            *v = 0.0;
        }
    }
}
