//! Fixed-width `f32` vectors over the instruction set at hand.
//!
//! Every operation here is exactly rounded as IEEE 754 defines it (a fused
//! multiply-add rounds once), so a vector of any width computes the same
//! bits as the scalar fallback, and the kernels built on them give the same
//! results on every target. Which types exist is decided at compile time
//! from the target's features; there is no run-time dispatch.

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

/// `a·b + c` rounded once: the hardware instruction where the target has
/// one, else `libm`'s exact software version (slow, but the same bits).
#[inline(always)]
pub(crate) fn fmaf(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "fma"))]
    {
        use core::arch::x86_64::{_mm_cvtss_f32, _mm_fmadd_ss, _mm_set_ss};
        // Safety: the `fma` target feature is enabled at compile time, so
        // the instruction exists; the intrinsics touch no memory.
        unsafe { _mm_cvtss_f32(_mm_fmadd_ss(_mm_set_ss(a), _mm_set_ss(b), _mm_set_ss(c))) }
    }
    #[cfg(rlcore_vfp_asm)]
    {
        let mut acc = c;
        // Safety: `rlcore_vfp_asm` is set by build.rs only for hard-float
        // bare-metal Arm built with the VFP feature enabled (Cortex-M4F, M7,
        // M33: VFPv4 or later), whose VFMA.F32 is a fused multiply-add on
        // single-precision registers; it touches no memory or stack.
        unsafe {
            core::arch::asm!(
                "vfma.f32 {acc}, {a}, {b}",
                acc = inout(sreg) acc,
                a = in(sreg) a,
                b = in(sreg) b,
                options(pure, nomem, nostack),
            );
        }
        acc
    }
    #[cfg(not(any(all(target_arch = "x86_64", target_feature = "fma"), rlcore_vfp_asm)))]
    {
        libm::fmaf(a, b, c)
    }
}

/// Correctly rounded square root: the hardware instruction where the target
/// has one, else `libm`'s.
#[inline(always)]
pub(crate) fn sqrtf(x: f32) -> f32 {
    #[cfg(rlcore_vfp_asm)]
    {
        let mut y = x;
        // Safety: VSQRT.F32 exists on every VFP unit; it touches no memory.
        unsafe {
            core::arch::asm!(
                "vsqrt.f32 {y}, {y}",
                y = inout(sreg) y,
                options(pure, nomem, nostack),
            );
        }
        y
    }
    #[cfg(not(rlcore_vfp_asm))]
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

#[cfg(all(target_arch = "x86_64", target_feature = "fma", target_feature = "avx"))]
mod x86 {
    use super::Vector;
    use core::arch::x86_64::*;

    /// The AVX mask selecting the first `len` of eight lanes.
    #[inline(always)]
    fn mask8(len: usize) -> __m256i {
        const LANE: [i32; 8] = [0, 1, 2, 3, 4, 5, 6, 7];
        // Safety: AVX is enabled at compile time; the array holds 8 lanes.
        unsafe {
            let lane = _mm256_loadu_si256(LANE.as_ptr().cast());
            _mm256_cmpgt_epi32(_mm256_set1_epi32(len as i32), lane)
        }
    }

    /// Eight lanes (AVX with FMA).
    #[derive(Clone, Copy)]
    pub(crate) struct F32x8(__m256);

    // Safety (for every block below): the `avx` and `fma` target features
    // are enabled at compile time, so the instructions exist; loads and
    // stores go through slices of at least `LANES` elements (indexing
    // checks the length first).
    impl Vector for F32x8 {
        const LANES: usize = 8;
        #[inline(always)]
        fn splat(x: f32) -> Self {
            unsafe { F32x8(_mm256_set1_ps(x)) }
        }
        #[inline(always)]
        fn load(src: &[f32]) -> Self {
            let src = &src[..8];
            unsafe { F32x8(_mm256_loadu_ps(src.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, dst: &mut [f32]) {
            let dst = &mut dst[..8];
            unsafe { _mm256_storeu_ps(dst.as_mut_ptr(), self.0) }
        }
        // Masked lanes are neither read nor written (AVX's VMASKMOVPS
        // suppresses their faults), so only `len` elements must exist.
        #[inline(always)]
        fn load_partial(src: &[f32], len: usize) -> Self {
            let src = &src[..len.min(8)];
            unsafe { F32x8(_mm256_maskload_ps(src.as_ptr(), mask8(src.len()))) }
        }
        #[inline(always)]
        fn store_partial(self, dst: &mut [f32], len: usize) {
            let dst = &mut dst[..len.min(8)];
            unsafe { _mm256_maskstore_ps(dst.as_mut_ptr(), mask8(dst.len()), self.0) }
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            unsafe { F32x8(_mm256_fmadd_ps(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn add(self, b: Self) -> Self {
            unsafe { F32x8(_mm256_add_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            unsafe { F32x8(_mm256_mul_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn sub(self, b: Self) -> Self {
            unsafe { F32x8(_mm256_sub_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn div(self, b: Self) -> Self {
            unsafe { F32x8(_mm256_div_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { F32x8(_mm256_sqrt_ps(self.0)) }
        }
        #[inline(always)]
        fn flush_subnormal(self) -> Self {
            unsafe {
                let magnitude = _mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0);
                let tiny =
                    _mm256_cmp_ps::<_CMP_LT_OQ>(magnitude, _mm256_set1_ps(f32::MIN_POSITIVE));
                F32x8(_mm256_andnot_ps(tiny, self.0))
            }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { F32x8(_mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0)) }
        }
        // AVX2's integer maximum where the target has it, else two SSE4.1
        // halves (AVX alone has no 256-bit integer operations).
        #[inline(always)]
        fn max_bits(self, b: Self) -> Self {
            #[cfg(target_feature = "avx2")]
            unsafe {
                F32x8(_mm256_castsi256_ps(_mm256_max_epu32(
                    _mm256_castps_si256(self.0),
                    _mm256_castps_si256(b.0),
                )))
            }
            #[cfg(not(target_feature = "avx2"))]
            unsafe {
                let (a, b) = (_mm256_castps_si256(self.0), _mm256_castps_si256(b.0));
                let lo = _mm_max_epu32(_mm256_castsi256_si128(a), _mm256_castsi256_si128(b));
                let hi = _mm_max_epu32(
                    _mm256_extractf128_si256::<1>(a),
                    _mm256_extractf128_si256::<1>(b),
                );
                F32x8(_mm256_castsi256_ps(_mm256_set_m128i(hi, lo)))
            }
        }
    }

    /// Sixteen lanes (AVX-512F).
    #[cfg(target_feature = "avx512f")]
    #[derive(Clone, Copy)]
    pub(crate) struct F32x16(__m512);

    // Safety: as above, with the `avx512f` target feature enabled.
    #[cfg(target_feature = "avx512f")]
    impl Vector for F32x16 {
        const LANES: usize = 16;
        #[inline(always)]
        fn splat(x: f32) -> Self {
            unsafe { F32x16(_mm512_set1_ps(x)) }
        }
        #[inline(always)]
        fn load(src: &[f32]) -> Self {
            let src = &src[..16];
            unsafe { F32x16(_mm512_loadu_ps(src.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, dst: &mut [f32]) {
            let dst = &mut dst[..16];
            unsafe { _mm512_storeu_ps(dst.as_mut_ptr(), self.0) }
        }
        // Masked lanes are neither read nor written (AVX-512 suppresses
        // their faults), so only `len` elements must exist.
        #[inline(always)]
        fn load_partial(src: &[f32], len: usize) -> Self {
            let src = &src[..len.min(16)];
            let mask = ((1u32 << src.len()) - 1) as u16;
            unsafe { F32x16(_mm512_maskz_loadu_ps(mask, src.as_ptr())) }
        }
        #[inline(always)]
        fn store_partial(self, dst: &mut [f32], len: usize) {
            let dst = &mut dst[..len.min(16)];
            let mask = ((1u32 << dst.len()) - 1) as u16;
            unsafe { _mm512_mask_storeu_ps(dst.as_mut_ptr(), mask, self.0) }
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            unsafe { F32x16(_mm512_fmadd_ps(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn add(self, b: Self) -> Self {
            unsafe { F32x16(_mm512_add_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            unsafe { F32x16(_mm512_mul_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn sub(self, b: Self) -> Self {
            unsafe { F32x16(_mm512_sub_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn div(self, b: Self) -> Self {
            unsafe { F32x16(_mm512_div_ps(self.0, b.0)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { F32x16(_mm512_sqrt_ps(self.0)) }
        }
        #[inline(always)]
        fn flush_subnormal(self) -> Self {
            unsafe {
                let magnitude = _mm512_abs_ps(self.0);
                let tiny =
                    _mm512_cmp_ps_mask::<_CMP_LT_OQ>(magnitude, _mm512_set1_ps(f32::MIN_POSITIVE));
                F32x16(_mm512_mask_mov_ps(self.0, tiny, _mm512_setzero_ps()))
            }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { F32x16(_mm512_abs_ps(self.0)) }
        }
        #[inline(always)]
        fn max_bits(self, b: Self) -> Self {
            unsafe {
                F32x16(_mm512_castsi512_ps(_mm512_max_epu32(
                    _mm512_castps_si512(self.0),
                    _mm512_castps_si512(b.0),
                )))
            }
        }
    }
}

/// Transposes the 8×8 block at `src` (rows `src_stride` apart) into `dst`
/// (rows `dst_stride` apart): eight loads, 24 shuffles and eight stores
/// instead of 64 scalar moves.
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
#[inline(always)]
pub(crate) fn transpose8x8(src: &[f32], src_stride: usize, dst: &mut [f32], dst_stride: usize) {
    use core::arch::x86_64::*;
    let src = &src[..7 * src_stride + 8];
    let dst = &mut dst[..7 * dst_stride + 8];
    // Safety: `avx` is enabled at compile time; the slices above hold all
    // eight rows of eight floats on each side (indexing checked their
    // lengths), so every unaligned load and store is in bounds.
    unsafe {
        let p = src.as_ptr();
        let r: [__m256; 8] = core::array::from_fn(|i| _mm256_loadu_ps(p.add(i * src_stride)));
        let t0 = _mm256_unpacklo_ps(r[0], r[1]);
        let t1 = _mm256_unpackhi_ps(r[0], r[1]);
        let t2 = _mm256_unpacklo_ps(r[2], r[3]);
        let t3 = _mm256_unpackhi_ps(r[2], r[3]);
        let t4 = _mm256_unpacklo_ps(r[4], r[5]);
        let t5 = _mm256_unpackhi_ps(r[4], r[5]);
        let t6 = _mm256_unpacklo_ps(r[6], r[7]);
        let t7 = _mm256_unpackhi_ps(r[6], r[7]);
        let u0 = _mm256_shuffle_ps::<0x44>(t0, t2);
        let u1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
        let u2 = _mm256_shuffle_ps::<0x44>(t1, t3);
        let u3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
        let u4 = _mm256_shuffle_ps::<0x44>(t4, t6);
        let u5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
        let u6 = _mm256_shuffle_ps::<0x44>(t5, t7);
        let u7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
        let out = [
            _mm256_permute2f128_ps::<0x20>(u0, u4),
            _mm256_permute2f128_ps::<0x20>(u1, u5),
            _mm256_permute2f128_ps::<0x20>(u2, u6),
            _mm256_permute2f128_ps::<0x20>(u3, u7),
            _mm256_permute2f128_ps::<0x31>(u0, u4),
            _mm256_permute2f128_ps::<0x31>(u1, u5),
            _mm256_permute2f128_ps::<0x31>(u2, u6),
            _mm256_permute2f128_ps::<0x31>(u3, u7),
        ];
        let q = dst.as_mut_ptr();
        for (i, row) in out.iter().enumerate() {
            _mm256_storeu_ps(q.add(i * dst_stride), *row);
        }
    }
}

/// Transposes the 8×8 block at `src` into `dst` (portable version).
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
#[inline(always)]
pub(crate) fn transpose8x8(src: &[f32], src_stride: usize, dst: &mut [f32], dst_stride: usize) {
    for r in 0..8 {
        for c in 0..8 {
            dst[c * dst_stride + r] = src[r * src_stride + c];
        }
    }
}

/// The widest vector of the target, used for the body of every kernel.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx512f"
))]
pub(crate) type Wide = x86::F32x16;
/// The widest vector of the target, used for the body of every kernel.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx",
    not(target_feature = "avx512f")
))]
pub(crate) type Wide = x86::F32x8;
/// The widest vector of the target, used for the body of every kernel.
#[cfg(not(all(target_arch = "x86_64", target_feature = "fma", target_feature = "avx")))]
pub(crate) type Wide = Scalar;

/// The vector of single-row products (`m = 1`, a batch-1 forward pass):
/// eight lanes wherever AVX is, also under AVX-512. Such a row loads one
/// vector of `B` per multiply-add, and 64-byte loads that straddle two
/// cache lines (any row of `B` not 64-byte aligned) take twice the load
/// slots; 32-byte loads straddle half as often and issue two a cycle.
#[cfg(all(target_arch = "x86_64", target_feature = "fma", target_feature = "avx"))]
pub(crate) type RowVector = x86::F32x8;
/// The vector of single-row products.
#[cfg(not(all(target_arch = "x86_64", target_feature = "fma", target_feature = "avx")))]
pub(crate) type RowVector = Scalar;

/// A narrower vector for the tails of kernels (8 lanes on AVX-512).
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx512f"
))]
pub(crate) type Half = x86::F32x8;
/// A narrower vector for the tails of kernels.
#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "fma",
    target_feature = "avx512f"
)))]
pub(crate) type Half = Scalar;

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
        max_bits::<Scalar>();
        max_bits::<Wide>();
        max_bits::<Half>();
        flush::<Scalar>();
        flush::<Wide>();
        flush::<Half>();
        check::<Scalar>();
        check::<Wide>();
        check::<Half>();
        // The single rounding is observable: (1 + 2⁻¹²)² − 1 − 2⁻¹¹ = 2⁻²⁴ exactly,
        // which a rounded product loses.
        let x = 1.0 + f32::powi(2.0, -12);
        assert_eq!(fmaf(x, x, -1.0 - f32::powi(2.0, -11)), f32::powi(2.0, -24));
    }
}
