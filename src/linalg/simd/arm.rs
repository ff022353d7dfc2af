//! The kernels of hard-float Arm (Cortex-M4F, M7, M33, M55 scalar): VFP
//! assembly, compiled only under `cfg(rlcore_arm_vfp)`, which build.rs
//! sets when the target's assembler accepts `VFMA.F32` and `VSQRT.F32`
//! (Armv7E-M with FPv4-SP or FPv5, Armv8-M mainline with its FPU): a plain
//! `cargo build --target thumbv7em-none-eabihf` or
//! `thumbv8m.main-none-eabihf` gets them, with no flags.
//!
//! The generic tiles of [`crate::linalg`] compile on these cores to one load
//! per operand and a bounds check per step, about 4.5 instructions per
//! multiply-add. Here one row of `C` (`1×n`) receives `x·B` for a row `x`
//! of `A`, column tile by column tile: the tile's accumulators stay in
//! registers `s0…s15`, eight values of `x` are loaded at once into
//! `s24…s31` (`VLDM`), each row of the tile of `B` is loaded with one or two
//! `VLDM` into `s16…s23`, and each term is one `VFMA.F32` (a fused
//! multiply-add, rounded once, exactly as [`super::fmaf`]). About 1.2
//! instructions per multiply-add for 16-column tiles.
//!
//! The order of the additions is the one every kernel keeps: each element
//! of `C` starts from its current value and receives `x[k]·B[k][j]` for
//! `k = 0, 1, …` in ascending order, so the results are bit-identical to
//! the generic kernels' on every target.
//!
//! The kernels are naked functions (whole functions in assembly, following
//! the AAPCS: arguments in r0–r3 and on the stack, s16–s31 saved): stable
//! Rust accepts VFP register operands in inline assembly only when the
//! unstable `vfp2` target feature is named in RUSTFLAGS, which a crate
//! that depends on rlcore cannot set. Each begins with `.fpu fpv4-sp-d16`
//! because rustc assembles a naked function that is not exported with the
//! target's base features, without the FPU; the instructions used are those
//! of FPv4-SP, which FPv5 (M7, M33, M55) keeps.

use core::arch::{asm, naked_asm};

/// The assembly of one value of `k` for a tile of `$width` columns, whose
/// multiplier (a value of `x`) is in register `$x`: load the tile's row of
/// `B` from r3 (advancing it), one fused multiply-add per column, then
/// move r3 to the next row (r4 bytes on).
macro_rules! k_step {
    (16, $x:literal) => {
        concat!(
            "vldmia r3!, {{s16-s23}}\n",
            k_step!(@fma $x, s0 s16, s1 s17, s2 s18, s3 s19, s4 s20, s5 s21, s6 s22, s7 s23),
            "vldmia r3!, {{s16-s23}}\n",
            k_step!(@fma $x, s8 s16, s9 s17, s10 s18, s11 s19, s12 s20, s13 s21, s14 s22, s15 s23),
            "add r3, r3, r4\n",
        )
    };
    (8, $x:literal) => {
        concat!(
            "vldmia r3!, {{s16-s23}}\n",
            k_step!(@fma $x, s0 s16, s1 s17, s2 s18, s3 s19, s4 s20, s5 s21, s6 s22, s7 s23),
            "add r3, r3, r4\n",
        )
    };
    (4, $x:literal) => {
        concat!(
            "vldmia r3!, {{s16-s19}}\n",
            k_step!(@fma $x, s0 s16, s1 s17, s2 s18, s3 s19),
            "add r3, r3, r4\n",
        )
    };
    (2, $x:literal) => {
        concat!(
            "vldmia r3!, {{s16-s17}}\n",
            k_step!(@fma $x, s0 s16, s1 s17),
            "add r3, r3, r4\n",
        )
    };
    (1, $x:literal) => {
        concat!(
            "vldmia r3!, {{s16}}\n",
            k_step!(@fma $x, s0 s16),
            "add r3, r3, r4\n",
        )
    };
    (@fma $x:literal, $($acc:ident $b:ident),+) => {
        concat!($("vfma.f32 ", stringify!($acc), ", ", $x, ", ", stringify!($b), "\n",)+)
    };
}

/// One tile: `c[0..W] = init[0..W] + Σ_k x[k]·w[k·n + 0..W]`, `k`
/// ascending (`init` may be `c` itself). The accumulators are loaded from
/// `init` and stored to `c` with one `VLDM`/`VSTM`; `k` runs in blocks of
/// eight (one `VLDM` of `x` each), then one by one. Registers: `init` r0,
/// `c` r1, `x` r2, `w` r3; `skip` and `k` come on the stack and go to r4
/// and r5; r6 counts the blocks.
macro_rules! tile_fn {
    ($name:ident, $width:tt, $accs:literal) => {
        /// # Safety
        /// `init` must be valid for reads and `c` for writes of the tile's
        /// width in floats, `x` for reads of `k ≥ 1` floats, and `w` for
        /// reads of `(k − 1)·n + width` floats, where `skip = 4·(n − width)`.
        #[unsafe(naked)]
        unsafe extern "C" fn $name(
            init: *const f32,
            c: *mut f32,
            x: *const f32,
            w: *const f32,
            skip: usize,
            k: usize,
        ) {
            // Safety: the caller's contract bounds every access; r4–r6 and
            // s16–s31 (callee-saved in the AAPCS) are saved and restored.
            naked_asm!(
                ".fpu fpv4-sp-d16",
                "push {{r4, r5, r6, lr}}",
                "vpush {{d8-d15}}",
                // Past the 16 bytes of core and 64 of VFP registers pushed.
                "ldr r4, [sp, #80]",
                "ldr r5, [sp, #84]",
                concat!("vldmia r0, {{", $accs, "}}"),
                "lsrs r6, r5, #3",
                "beq 3f",
                "2:",
                "vldmia r2!, {{s24-s31}}",
                k_step!($width, "s24"),
                k_step!($width, "s25"),
                k_step!($width, "s26"),
                k_step!($width, "s27"),
                k_step!($width, "s28"),
                k_step!($width, "s29"),
                k_step!($width, "s30"),
                k_step!($width, "s31"),
                "subs r6, r6, #1",
                "bne 2b",
                "3:",
                "ands r5, r5, #7",
                "beq 5f",
                "4:",
                "vldmia r2!, {{s24}}",
                k_step!($width, "s24"),
                "subs r5, r5, #1",
                "bne 4b",
                "5:",
                concat!("vstmia r1, {{", $accs, "}}"),
                "vpop {{d8-d15}}",
                "pop {{r4, r5, r6, pc}}",
            )
        }
    };
}

tile_fn!(tile16, 16, "s0-s15");
tile_fn!(tile8, 8, "s0-s7");
tile_fn!(tile4, 4, "s0-s3");
tile_fn!(tile2, 2, "s0-s1");
tile_fn!(tile1, 1, "s0");

/// `c[0..2] = init[0..2] + Σ_k x[k]·w[2k..2k + 2]` for a matrix of exactly
/// two columns (a two-action output layer), whose rows are contiguous:
/// eight rows of `B` come with one `VLDM`, and no pointer moves between
/// rows. Registers: `init` r0, `c` r1, `x` r2, `w` r3, `k` (on the stack)
/// r5, r6 counts the blocks.
///
/// # Safety
/// `init` must be valid for reads and `c` for writes of 2 floats, `x` for
/// reads of `k ≥ 1` floats and `w` of `2k` floats.
#[unsafe(naked)]
unsafe extern "C" fn two_columns(
    init: *const f32,
    c: *mut f32,
    x: *const f32,
    w: *const f32,
    k: usize,
) {
    // Safety: the caller's contract bounds every access; r4–r6 and s16–s31
    // are saved and restored.
    naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4, r5, r6, lr}}",
        "vpush {{d8-d15}}",
        "ldr r5, [sp, #80]",
        "vldmia r0, {{s0-s1}}",
        "lsrs r6, r5, #3",
        "beq 3f",
        "2:",
        "vldmia r2!, {{s24-s31}}",
        "vldmia r3!, {{s8-s23}}",
        k_step!(@fma "s24", s0 s8, s1 s9),
        k_step!(@fma "s25", s0 s10, s1 s11),
        k_step!(@fma "s26", s0 s12, s1 s13),
        k_step!(@fma "s27", s0 s14, s1 s15),
        k_step!(@fma "s28", s0 s16, s1 s17),
        k_step!(@fma "s29", s0 s18, s1 s19),
        k_step!(@fma "s30", s0 s20, s1 s21),
        k_step!(@fma "s31", s0 s22, s1 s23),
        "subs r6, r6, #1",
        "bne 2b",
        "3:",
        "ands r5, r5, #7",
        "beq 5f",
        "4:",
        "vldmia r2!, {{s24}}",
        "vldmia r3!, {{s16-s17}}",
        k_step!(@fma "s24", s0 s16, s1 s17),
        "subs r5, r5, #1",
        "bne 4b",
        "5:",
        "vstmia r1, {{s0-s1}}",
        "vpop {{d8-d15}}",
        "pop {{r4, r5, r6, pc}}",
    )
}

/// `a·b + c` rounded once (`VFMA.F32`), as a leaf function: the single
/// precision arguments and result travel in s0–s2 under the hard-float
/// calling convention, in r0–r2 under the soft-float one.
#[cfg(target_abi = "eabihf")]
#[unsafe(naked)]
extern "C" fn vfma(a: f32, b: f32, c: f32) -> f32 {
    // Safety: only s0–s2, caller-saved, are written; no memory is touched.
    naked_asm!(
        ".fpu fpv4-sp-d16",
        "vfma.f32 s2, s0, s1",
        "vmov.f32 s0, s2",
        "bx lr"
    )
}

/// `a·b + c` rounded once (`VFMA.F32`), soft-float calling convention.
#[cfg(not(target_abi = "eabihf"))]
#[unsafe(naked)]
extern "C" fn vfma(a: f32, b: f32, c: f32) -> f32 {
    // Safety: only r0 and s0–s2, caller-saved, are written.
    naked_asm!(
        ".fpu fpv4-sp-d16",
        "vmov s0, r0",
        "vmov s1, r1",
        "vmov s2, r2",
        "vfma.f32 s2, s0, s1",
        "vmov r0, s2",
        "bx lr"
    )
}

/// The correctly rounded square root (`VSQRT.F32`), hard-float convention.
#[cfg(target_abi = "eabihf")]
#[unsafe(naked)]
extern "C" fn vsqrt(x: f32) -> f32 {
    // Safety: only s0, caller-saved, is written.
    naked_asm!(".fpu fpv4-sp-d16", "vsqrt.f32 s0, s0", "bx lr")
}

/// The correctly rounded square root (`VSQRT.F32`), soft-float convention.
#[cfg(not(target_abi = "eabihf"))]
#[unsafe(naked)]
extern "C" fn vsqrt(x: f32) -> f32 {
    // Safety: only r0 and s0, caller-saved, are written.
    naked_asm!(
        ".fpu fpv4-sp-d16",
        "vmov s0, r0",
        "vsqrt.f32 s0, s0",
        "vmov r0, s0",
        "bx lr"
    )
}

/// `a·b + c` rounded once, on the FPU.
#[inline(always)]
pub(crate) fn fmaf(a: f32, b: f32, c: f32) -> f32 {
    vfma(a, b, c)
}

/// The correctly rounded square root, on the FPU.
#[inline(always)]
pub(crate) fn sqrtf(x: f32) -> f32 {
    vsqrt(x)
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
