//! The per-target code behind one seam: fixed-width `f32` vectors for each
//! instruction set, the tile shapes that fit its registers, and the choice
//! of which set runs.
//!
//! Every operation here is exactly rounded as IEEE 754 defines it (a fused
//! multiply-add rounds once), so a vector of any width computes the same
//! bits as the scalar fallback, and the kernels built on them give the same
//! results on every path. The kernels are written once, generic over an
//! [`Isa`] (the vector types and tile shapes of one path), and
//! [`dispatch!`] calls the instance of the path that runs:
//!
//! | target | paths | chosen |
//! |---|---|---|
//! | x86-64 | AVX-512F, AVX2+FMA, portable | at run time from CPUID, once ([`x86`]) |
//! | AArch64 | NEON, portable | NEON (both IEEE, FPCR.FZ off) |
//! | Arm with VFPv4/FPv5 (Cortex-M4F, M7, M33, M55) | the VFP row kernel | at build time (build.rs) |
//! | RISC-V with F | portable, on `fmadd.s` | at build time |
//! | anything else | portable, on libm's exact `fmaf` | |
//!
//! [`force_kernel_path`] makes another available path run, so that a test
//! can compare every path on one machine.

/// A vector of `LANES` floats.
pub(crate) trait Vector: Copy {
    /// Number of lanes.
    const LANES: usize;
    /// All lanes equal to `x`.
    fn splat(x: f32) -> Self;
    /// The first `LANES` elements of `src`.
    fn load(src: &[f32]) -> Self;
    /// Writes the lanes to the first `LANES` elements of `dst`.
    fn store(self, dst: &mut [f32]);
    /// The first `len < LANES` elements of `src`, other lanes zero.
    fn load_partial(src: &[f32], len: usize) -> Self;
    /// Writes the first `len < LANES` lanes to `dst`.
    fn store_partial(self, dst: &mut [f32], len: usize);
    /// `self·b + c` with a single rounding.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `self + b`.
    fn add(self, b: Self) -> Self;
    /// `self · b`.
    fn mul(self, b: Self) -> Self;
    /// `self / b`.
    fn div(self, b: Self) -> Self;
    /// `self − b`.
    fn sub(self, b: Self) -> Self;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// Lanes whose magnitude is below `f32::MIN_POSITIVE` (subnormals)
    /// become zero; others, NaN included, are kept.
    fn flush_subnormal(self) -> Self;
    /// `|self|` (the sign bit cleared).
    fn abs(self) -> Self;
    /// The larger of each pair of lanes' bit patterns read as unsigned
    /// integers. On values of the same sign bit that is their order by
    /// magnitude, and NaN and infinity are larger than every finite
    /// non-negative value, so it finds the largest magnitude and whether
    /// any lane is not finite at once.
    fn max_bits(self, b: Self) -> Self;
}

/// One lane: the fallback of every kernel, and their tails.
#[derive(Clone, Copy)]
pub(crate) struct Scalar(pub f32);

impl Vector for Scalar {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        Scalar(x)
    }
    #[inline(always)]
    fn load(src: &[f32]) -> Self {
        Scalar(src[0])
    }
    #[inline(always)]
    fn store(self, dst: &mut [f32]) {
        dst[0] = self.0;
    }
    #[inline(always)]
    fn load_partial(_: &[f32], _: usize) -> Self {
        Scalar(0.0)
    }
    #[inline(always)]
    fn store_partial(self, _: &mut [f32], _: usize) {}
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Scalar(fmaf(self.0, b.0, c.0))
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        Scalar(self.0 + b.0)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Scalar(self.0 * b.0)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Scalar(self.0 - b.0)
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        Scalar(self.0 / b.0)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Scalar(sqrtf(self.0))
    }
    #[inline(always)]
    fn flush_subnormal(self) -> Self {
        Scalar(if self.0.abs() < f32::MIN_POSITIVE {
            0.0
        } else {
            self.0
        })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Scalar(f32::from_bits(self.0.to_bits() & 0x7fff_ffff))
    }
    #[inline(always)]
    fn max_bits(self, b: Self) -> Self {
        Scalar(f32::from_bits(self.0.to_bits().max(b.0.to_bits())))
    }
}

/// `true` if every lane is zero (of either sign): with a sum of products
/// by zero, whether every value summed was finite.
#[inline(always)]
pub(crate) fn all_zero<V: Vector>(v: V) -> bool {
    let mut lanes = [1.0f32; 16];
    v.store(&mut lanes);
    lanes[..V::LANES].iter().all(|&x| x == 0.0)
}

/// `a·b + c` rounded once: the hardware instruction where the target always
/// has one (AArch64, RISC-V with F, Arm with VFPv4 or later, x86-64 built
/// with FMA enabled), else `libm`'s exact software version (slow, but the
/// same bits). The x86 kernels use their own lane type ([`x86::Fma1`]),
/// whose fused multiply-add the run-time dispatch makes available.
#[inline(always)]
pub(crate) fn fmaf(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma", not(miri)))]
    {
        use core::arch::x86_64::{_mm_cvtss_f32, _mm_fmadd_ss, _mm_set_ss};
        // Safety: the `fma` target feature is enabled at compile time, so
        // the instruction exists; the intrinsics touch no memory.
        unsafe { _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(a), _mm_set_ss(b), _mm_set_ss(c))) }
    }
    #[cfg(all(target_arch = "aarch64", target_feature = "neon", not(miri)))]
    {
        let mut acc = c;
        // Safety: AArch64 with Advanced SIMD has the scalar FMADD; it
        // touches no memory. The accumulator is the in/out operand, so the
        // register allocator needs no copies of the multiplicands.
        unsafe {
            core::arch::asm!(
                "fmadd {acc:s}, {a:s}, {b:s}, {acc:s}",
                acc = inout(vreg) acc,
                a = in(vreg) a,
                b = in(vreg) b,
                options(pure, nomem, nostack),
            );
        }
        acc
    }
    #[cfg(all(rlcore_riscv_f, not(miri)))]
    {
        let mut acc = c;
        // Safety: build.rs sets `rlcore_riscv_f` only when this target's
        // single-precision `freg` operands compile (the F extension), which
        // has FMADD.S; it touches no memory.
        unsafe {
            core::arch::asm!(
                "fmadd.s {acc}, {a}, {b}, {acc}",
                acc = inout(freg) acc,
                a = in(freg) a,
                b = in(freg) b,
                options(pure, nomem, nostack),
            );
        }
        acc
    }
    #[cfg(all(rlcore_arm_vfp, not(miri)))]
    {
        arm::fmaf(a, b, c)
    }
    #[cfg(any(
        miri,
        not(any(
            all(target_arch = "x86_64", target_feature = "fma"),
            all(target_arch = "aarch64", target_feature = "neon"),
            rlcore_riscv_f,
            rlcore_arm_vfp
        ))
    ))]
    {
        libm::fmaf(a, b, c)
    }
}

/// Correctly rounded square root: the hardware instruction where the target
/// has one, else `libm`'s (which uses SSE's on x86-64).
#[inline(always)]
pub(crate) fn sqrtf(x: f32) -> f32 {
    #[cfg(all(target_arch = "aarch64", target_feature = "neon", not(miri)))]
    {
        let mut y = x;
        // Safety: AArch64 with Advanced SIMD has the scalar FSQRT; it
        // touches no memory.
        unsafe {
            core::arch::asm!(
                "fsqrt {y:s}, {y:s}",
                y = inout(vreg) y,
                options(pure, nomem, nostack),
            );
        }
        y
    }
    #[cfg(all(rlcore_riscv_f, not(miri)))]
    {
        let mut y = x;
        // Safety: the F extension (see `fmaf`) has FSQRT.S; no memory.
        unsafe {
            core::arch::asm!(
                "fsqrt.s {y}, {y}",
                y = inout(freg) y,
                options(pure, nomem, nostack),
            );
        }
        y
    }
    #[cfg(all(rlcore_arm_vfp, not(miri)))]
    {
        arm::sqrtf(x)
    }
    #[cfg(any(
        miri,
        not(any(
            all(target_arch = "aarch64", target_feature = "neon"),
            rlcore_riscv_f,
            rlcore_arm_vfp
        ))
    ))]
    {
        libm::sqrtf(x)
    }
}

/// `x` kept in `[lo, hi]` (NaN stays NaN): `f32::clamp` without its check
/// of the bounds, whose panic message formats floats and so links float
/// formatting (23–30 KB of a firmware image's flash) wherever a bound is known
/// only at run time. Callers pass `lo ≤ hi`.
#[inline(always)]
pub(crate) fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x > hi {
        hi
    } else if x < lo {
        lo
    } else {
        x
    }
}

/// The vector types and tile shapes of one kernel path. The kernels are
/// generic over it; only speed depends on the choice.
pub(crate) trait Isa {
    /// The vector of the tiles' bodies.
    type Wide: Vector;
    /// A narrower vector for the last columns (8 lanes under AVX-512).
    type Half: Vector;
    /// The vector of single-row products (a batch-1 forward pass).
    type Row: Vector;
    /// One lane, with this path's scalar fused multiply-add.
    type Lane: Vector;
    /// Rows of `C` that one tile computes when `m > 1`.
    const TILE_ROWS: usize;
    /// Vectors of columns in the widest tile.
    const TILE_VECTORS: usize;
    /// Widest masked tile (in whole vectors) that takes eight rows at once.
    const NARROW_TILE_VECTORS: usize;
    /// Accumulators (vectors of `Wide::LANES` rows by one column) that the
    /// few-columns path keeps in registers at once.
    const NARROW_ACCUMULATORS: usize;
    /// Transposes the 8×8 block at `src` (rows `src_stride` apart) into
    /// `dst` (rows `dst_stride` apart).
    fn transpose8x8(src: &[f32], src_stride: usize, dst: &mut [f32], dst_stride: usize) {
        for r in 0..8 {
            for c in 0..8 {
                dst[c * dst_stride + r] = src[r * src_stride + c];
            }
        }
    }
}

/// The portable path: tiles of single lanes on [`fmaf`], which is the
/// hardware instruction on AArch64, RISC-V with F and Arm VFP, and
/// libm's exact software routine on x86-64 without FMA (correct but about
/// 20 times slower than the vector paths).
pub(crate) struct Portable;

impl Isa for Portable {
    type Wide = Scalar;
    type Half = Scalar;
    type Row = Scalar;
    type Lane = Scalar;
    const TILE_ROWS: usize = 4;
    const TILE_VECTORS: usize = 4;
    const NARROW_TILE_VECTORS: usize = 1;
    const NARROW_ACCUMULATORS: usize = 1;
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod x86;

#[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
pub(crate) mod neon;

#[cfg(rlcore_arm_vfp)]
pub(crate) mod arm;

/// A set of kernels, for [`kernel_path`] and [`force_kernel_path`].
///
/// Every path computes the same bits; they differ in speed. The codes are
/// stable (the C API's `rlc_kernel_path` returns them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum KernelPath {
    /// Single lanes on the target's scalar fused multiply-add: hardware on
    /// AArch64 and RISC-V with F, libm's exact software `fmaf` on x86-64
    /// CPUs without AVX2 and FMA and on targets without an FPU (slow).
    Portable = 0,
    /// x86-64 AVX2 with FMA: 8 lanes, tiles for 16 registers.
    Avx2 = 1,
    /// x86-64 AVX-512F: 16 lanes, tiles for 32 registers.
    Avx512 = 2,
    /// AArch64 Advanced SIMD: 4 lanes with fused `FMLA`.
    Neon = 3,
    /// Arm VFPv4/FPv5 single precision (Cortex-M4F, M7, M33): a row kernel
    /// in assembly on `VFMA.F32`.
    ArmVfp = 4,
}

impl KernelPath {
    /// Every path, in the order of their codes.
    pub const ALL: [KernelPath; 5] = [
        KernelPath::Portable,
        KernelPath::Avx2,
        KernelPath::Avx512,
        KernelPath::Neon,
        KernelPath::ArmVfp,
    ];

    /// The path with the given stable code.
    pub const fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            0 => KernelPath::Portable,
            1 => KernelPath::Avx2,
            2 => KernelPath::Avx512,
            3 => KernelPath::Neon,
            4 => KernelPath::ArmVfp,
            _ => return None,
        })
    }

    /// A short lower-case name: `portable`, `avx2`, `avx512`, `neon`,
    /// `arm-vfp`.
    pub const fn name(self) -> &'static str {
        match self {
            KernelPath::Portable => "portable",
            KernelPath::Avx2 => "avx2",
            KernelPath::Avx512 => "avx512",
            KernelPath::Neon => "neon",
            KernelPath::ArmVfp => "arm-vfp",
        }
    }

    /// The path named `name` (as [`KernelPath::name`] spells it).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether this build can run the path on this CPU.
    pub fn is_available(self) -> bool {
        self == best() || (self == KernelPath::Portable && fallback_compiled()) || {
            #[cfg(all(target_arch = "x86_64", not(miri)))]
            {
                self == KernelPath::Avx2 && best() == KernelPath::Avx512
            }
            #[cfg(not(all(target_arch = "x86_64", not(miri))))]
            {
                false
            }
        }
    }
}

/// Whether the portable kernels are compiled in beside a faster path (on
/// x86-64 and AArch64, not on the microcontrollers, whose flash holds only
/// their own path).
const fn fallback_compiled() -> bool {
    cfg!(not(rlcore_arm_vfp))
}

/// The fastest path of this build on this CPU.
fn best() -> KernelPath {
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    {
        detected()
    }
    #[cfg(all(target_arch = "x86_64", miri))]
    {
        // Miri runs no CPUID: the path its build's target features allow.
        if cfg!(all(target_feature = "avx2", target_feature = "fma")) {
            KernelPath::Avx2
        } else {
            KernelPath::Portable
        }
    }
    #[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
    {
        KernelPath::Neon
    }
    #[cfg(rlcore_arm_vfp)]
    {
        KernelPath::ArmVfp
    }
    #[cfg(not(any(
        target_arch = "x86_64",
        all(target_arch = "aarch64", target_feature = "neon"),
        rlcore_arm_vfp
    )))]
    {
        KernelPath::Portable
    }
}

/// CPUID's answer, read once and kept.
#[cfg(all(target_arch = "x86_64", not(miri)))]
fn detected() -> KernelPath {
    use core::sync::atomic::{AtomicU8, Ordering};
    static DETECTED: AtomicU8 = AtomicU8::new(UNSET);
    match KernelPath::from_code(u32::from(DETECTED.load(Ordering::Relaxed))) {
        Some(path) => path,
        None => {
            let path = x86::detect();
            DETECTED.store(path as u8, Ordering::Relaxed);
            path
        }
    }
}

/// No path chosen yet (not a path's code).
const UNSET: u8 = u8::MAX;

/// The path forced by [`force_kernel_path`], or [`UNSET`].
static FORCED: core::sync::atomic::AtomicU8 = core::sync::atomic::AtomicU8::new(UNSET);

/// The path that the kernels take now: the one [`force_kernel_path`] set,
/// else the fastest this build has for this CPU (found once, on the first
/// call, from CPUID on x86-64; fixed at build time elsewhere).
pub fn kernel_path() -> KernelPath {
    use core::sync::atomic::Ordering;
    match KernelPath::from_code(u32::from(FORCED.load(Ordering::Relaxed))) {
        Some(path) => path,
        None => best(),
    }
}

/// Makes the kernels take `path` (`None`: the fastest again), for tests
/// and benchmarks that compare paths. Every path gives the same bits, so
/// this changes speed only; it holds for the whole process, every thread.
///
/// # Errors
/// [`Error::InvalidConfig`](crate::Error::InvalidConfig) if this build
/// cannot run `path` on this CPU ([`KernelPath::is_available`]); nothing
/// changes.
pub fn force_kernel_path(path: Option<KernelPath>) -> Result<(), crate::Error> {
    use core::sync::atomic::Ordering;
    match path {
        None => FORCED.store(UNSET, Ordering::Relaxed),
        Some(path) if path.is_available() => FORCED.store(path as u8, Ordering::Relaxed),
        Some(_) => {
            return Err(crate::Error::InvalidConfig {
                field: "kernel_path",
                reason: "not available in this build on this CPU",
            })
        }
    }
    Ok(())
}

/// Calls the generic kernel `$f::<I>(args…)` with the [`Isa`] of the path
/// that [`kernel_path`] names (or of `[path]`, which must be available),
/// inside a function compiled with that path's target features, so that
/// the kernel (inlined there) is compiled for them. The arguments are
/// listed with their types, as the function takes them.
macro_rules! dispatch {
    ($f:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?) => {
        $crate::linalg::simd::dispatch!(
            [$crate::linalg::simd::kernel_path()] $f($($arg: $ty),*) $(-> $ret)?
        )
    };
    ([$path:expr] $f:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?) => {{
        #[allow(unused_imports)]
        use $crate::linalg::simd::{self as simd, KernelPath};
        let path: KernelPath = $path;
        debug_assert!(path.is_available());
        match path {
            #[cfg(all(target_arch = "x86_64", not(miri)))]
            KernelPath::Avx512 => {
                #[target_feature(enable = "avx,avx2,fma,avx512f")]
                fn avx512($($arg: $ty),*) $(-> $ret)? {
                    $f::<simd::x86::Avx512>($($arg),*)
                }
                // Safety: the path is available (`kernel_path` names only
                // such paths, and the tests pass only those): CPUID and XCR0
                // showed AVX-512F, AVX2 and FMA with the OS saving their
                // registers (see `x86::detect`).
                unsafe { avx512($($arg),*) }
            }
            #[cfg(target_arch = "x86_64")]
            KernelPath::Avx2 => {
                #[target_feature(enable = "avx,avx2,fma")]
                fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $f::<simd::x86::Avx2>($($arg),*)
                }
                // Safety: the path is available: CPUID and XCR0 showed AVX2
                // and FMA with the OS saving the 256-bit registers (under
                // Miri: the build enables them).
                unsafe { avx2($($arg),*) }
            }
            #[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
            KernelPath::Neon => $f::<simd::neon::Neon>($($arg),*),
            _ => $f::<simd::Portable>($($arg),*),
        }
    }};
}
pub(crate) use dispatch;

#[cfg(test)]
mod tests {
    use super::*;

    /// The vector types agree bit for bit with the scalar operations,
    /// including a multiply-add whose single rounding differs from a
    /// multiply then an add.
    #[test]
    fn vectors_match_scalar_bits() {
        fn check<V: Vector>() {
            let a: [f32; 16] = core::array::from_fn(|i| 1.0 + (i as f32) * 1.1e-4);
            let b: [f32; 16] = core::array::from_fn(|i| 3.0 - (i as f32) * 0.17);
            let c: [f32; 16] = core::array::from_fn(|i| -3.0 + (i as f32) * 0.13);
            let mut out = [0.0f32; 16];
            let lanes = V::LANES;
            let (va, vb, vc) = (V::load(&a), V::load(&b), V::load(&c));
            va.mul_add(vb, vc).store(&mut out);
            for i in 0..lanes {
                assert_eq!(out[i].to_bits(), libm::fmaf(a[i], b[i], c[i]).to_bits());
            }
            va.div(vb).sqrt().add(vc).mul(V::splat(0.5)).store(&mut out);
            for i in 0..lanes {
                let want = (libm::sqrtf(a[i] / b[i]) + c[i]) * 0.5;
                assert_eq!(out[i].to_bits(), want.to_bits());
            }
        }
        fn flush<V: Vector>() {
            let x = [
                1e-39f32,
                -1e-40,
                f32::MIN_POSITIVE,
                -2.0,
                f32::NAN,
                0.0,
                1e-38,
                -1e-38,
                3.0,
                1e-45,
                5.0,
                6.0,
                7.0,
                8.0,
                9.0,
                10.0,
            ];
            let mut out = [0.0f32; 16];
            V::load(&x).flush_subnormal().store(&mut out);
            for i in 0..V::LANES {
                let want = if x[i].abs() < f32::MIN_POSITIVE {
                    0.0
                } else {
                    x[i]
                };
                assert!(
                    out[i].to_bits() == want.to_bits() || (out[i].is_nan() && want.is_nan()),
                    "lane {i}"
                );
            }
        }
        fn max_bits<V: Vector>() {
            let a = [
                1.0f32,
                -1.0,
                f32::NAN,
                f32::INFINITY,
                0.0,
                -0.0,
                3.0e38,
                1e-45,
                2.0,
                7.0,
                -f32::NAN,
                0.5,
                1e-39,
                f32::NEG_INFINITY,
                4.0,
                9.0,
            ];
            let b: [f32; 16] = core::array::from_fn(|i| a[15 - i]);
            let mut out = [0.0f32; 16];
            V::load(&a).max_bits(V::load(&b)).store(&mut out);
            for i in 0..V::LANES {
                assert_eq!(
                    out[i].to_bits(),
                    a[i].to_bits().max(b[i].to_bits()),
                    "lane {i}"
                );
            }
        }
        fn all<V: Vector>() {
            max_bits::<V>();
            flush::<V>();
            check::<V>();
        }
        all::<Scalar>();
        // The vector types of each path this CPU runs (called outside the
        // kernels, their instructions are not inlined, but they exist).
        #[cfg(target_arch = "x86_64")]
        if KernelPath::Avx2.is_available() {
            all::<x86::F32x8>();
            all::<x86::Fma1>();
        }
        #[cfg(target_arch = "x86_64")]
        if KernelPath::Avx512.is_available() {
            all::<x86::F32x16>();
        }
        #[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
        all::<neon::F32x4>();
        // The single rounding is observable: (1 + 2⁻¹²)² − 1 − 2⁻¹¹ = 2⁻²⁴ exactly,
        // which a rounded product loses.
        let x = 1.0 + f32::powi(2.0, -12);
        assert_eq!(fmaf(x, x, -1.0 - f32::powi(2.0, -11)), f32::powi(2.0, -24));
    }

    /// Every path this CPU has can be forced, and the others are refused
    /// without a change.
    #[test]
    fn paths_can_be_forced_when_available() {
        let before = kernel_path();
        assert!(before.is_available());
        for path in KernelPath::ALL {
            assert_eq!(KernelPath::from_code(path as u32), Some(path));
            assert_eq!(KernelPath::from_name(path.name()), Some(path));
            // Another test may force a path meanwhile; only this test's own
            // calls are checked, through their results.
            assert_eq!(force_kernel_path(Some(path)).is_ok(), path.is_available());
        }
        force_kernel_path(None).unwrap();
        assert_eq!(kernel_path(), best());
        assert_eq!(KernelPath::from_code(5), None);
    }
}
