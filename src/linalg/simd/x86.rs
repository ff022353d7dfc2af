//! x86-64: AVX2 with FMA (8 lanes) and AVX-512F (16 lanes), chosen at run
//! time from CPUID.
//!
//! The vector types below are compiled into every x86-64 build, whatever
//! the target CPU: their methods call the intrinsics of AVX, AVX2, FMA and
//! AVX-512F, and are inlined only into the kernels' entry points that
//! [`dispatch!`](super::dispatch) compiles with those target features, and
//! calls only after [`detect`] found them. A build for the x86-64 baseline
//! therefore runs the AVX-512 kernels on a CPU that has AVX-512, the AVX2
//! ones on a CPU with AVX2 and FMA, and the portable kernels elsewhere.

use super::{Isa, Vector};
use core::arch::x86_64::*;

/// The kernel path this CPU supports best, from CPUID and from the
/// extended control register XCR0 (the operating system must save the
/// vector registers on a context switch, or the instructions fault):
///
/// - AVX-512: AVX-512F, AVX2 and FMA, with the OS saving the opmask and
///   all 512 bits of the 32 vector registers (XCR0 bits 1, 2 and 5–7);
/// - AVX2: AVX, AVX2 and FMA, with the OS saving the 256-bit registers
///   (XCR0 bits 1 and 2);
/// - else the portable kernels (libm's exact, slow `fmaf`). A CPU with FMA
///   but no AVX2 (AMD's Piledriver) takes this path too.
pub(super) fn detect() -> super::KernelPath {
    use super::KernelPath;
    const FMA: u32 = 1 << 12;
    const OSXSAVE: u32 = 1 << 27;
    const AVX: u32 = 1 << 28;
    const AVX2: u32 = 1 << 5;
    const AVX512F: u32 = 1 << 16;
    const XCR0_YMM: u64 = 0b110;
    const XCR0_ZMM: u64 = 0b1110_0110;
    let max_leaf = __cpuid(0).eax;
    let leaf1 = __cpuid(1);
    if leaf1.ecx & (FMA | OSXSAVE | AVX) != FMA | OSXSAVE | AVX || max_leaf < 7 {
        return KernelPath::Portable;
    }
    // Safety: OSXSAVE (checked above) says that the OS has enabled XGETBV
    // and XSAVE, so the instruction exists and reads XCR0.
    let xcr0 = unsafe { _xgetbv(0) };
    let leaf7 = __cpuid_count(7, 0);
    if leaf7.ebx & AVX2 == 0 || xcr0 & XCR0_YMM != XCR0_YMM {
        return KernelPath::Portable;
    }
    if leaf7.ebx & AVX512F != 0 && xcr0 & XCR0_ZMM == XCR0_ZMM {
        KernelPath::Avx512
    } else {
        KernelPath::Avx2
    }
}

/// The AVX2 path: 8-lane tiles of 6 rows by 2 vectors (12 of the 16 `ymm`
/// registers accumulate; two hold the row of `B`, one the broadcast of
/// `A`), so the inner loop never spills.
pub(crate) struct Avx2;

impl Isa for Avx2 {
    type Wide = F32x8;
    type Half = Fma1;
    type Row = F32x8;
    type Lane = Fma1;
    const TILE_ROWS: usize = 6;
    const TILE_VECTORS: usize = 2;
    const NARROW_TILE_VECTORS: usize = 1;
    const NARROW_ACCUMULATORS: usize = 8;
    #[inline(always)]
    fn transpose8x8(src: &[f32], src_stride: usize, dst: &mut [f32], dst_stride: usize) {
        transpose8x8(src, src_stride, dst, dst_stride);
    }
}

/// The AVX-512 path: 16-lane tiles of 6 rows by 4 vectors (24 of the 32
/// `zmm` registers accumulate).
pub(crate) struct Avx512;

impl Isa for Avx512 {
    type Wide = F32x16;
    type Half = F32x8;
    type Row = F32x8;
    type Lane = Fma1;
    const TILE_ROWS: usize = 6;
    const TILE_VECTORS: usize = 4;
    const NARROW_TILE_VECTORS: usize = 2;
    const NARROW_ACCUMULATORS: usize = 16;
    #[inline(always)]
    fn transpose8x8(src: &[f32], src_stride: usize, dst: &mut [f32], dst_stride: usize) {
        transpose8x8(src, src_stride, dst, dst_stride);
    }
}

/// The AVX mask selecting the first `len` of eight lanes.
#[inline(always)]
fn mask8(len: usize) -> __m256i {
    const LANE: [i32; 8] = [0, 1, 2, 3, 4, 5, 6, 7];
    // Safety: called only from the AVX paths' kernels (see the module
    // documentation); the array holds 8 lanes.
    unsafe {
        let lane = _mm256_loadu_si256(LANE.as_ptr().cast());
        _mm256_cmpgt_epi32(_mm256_set1_epi32(len as i32), lane)
    }
}

/// One lane with the hardware fused multiply-add (`VFMADD231SS`): the
/// tails of the AVX paths.
#[derive(Clone, Copy)]
pub(crate) struct Fma1(f32);

// Safety (for every block below): these methods run only inside the
// kernels that `dispatch!` compiles with the AVX2 or AVX-512 path's target
// features, after `detect` found them on this CPU, so the instructions
// exist. Loads and stores go through slices of at least `LANES` elements
// (indexing checks the length first).
impl Vector for Fma1 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        Fma1(x)
    }
    #[inline(always)]
    fn load(src: &[f32]) -> Self {
        Fma1(src[0])
    }
    #[inline(always)]
    fn store(self, dst: &mut [f32]) {
        dst[0] = self.0;
    }
    #[inline(always)]
    fn load_partial(_: &[f32], _: usize) -> Self {
        Fma1(0.0)
    }
    #[inline(always)]
    fn store_partial(self, _: &mut [f32], _: usize) {}
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        unsafe {
            Fma1(_mm_cvtss_f32(_mm_fmadd_ss(
                _mm_set_ss(self.0),
                _mm_set_ss(b.0),
                _mm_set_ss(c.0),
            )))
        }
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        Fma1(self.0 + b.0)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Fma1(self.0 * b.0)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Fma1(self.0 - b.0)
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        Fma1(self.0 / b.0)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Fma1(_mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(self.0)))) }
    }
    #[inline(always)]
    fn flush_subnormal(self) -> Self {
        Fma1(super::Scalar(self.0).flush_subnormal().0)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Fma1(f32::from_bits(self.0.to_bits() & 0x7fff_ffff))
    }
    #[inline(always)]
    fn max_bits(self, b: Self) -> Self {
        Fma1(f32::from_bits(self.0.to_bits().max(b.0.to_bits())))
    }
}

/// Eight lanes (AVX2 with FMA).
#[derive(Clone, Copy)]
pub(crate) struct F32x8(__m256);

// Safety: as for `Fma1`.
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
            let tiny = _mm256_cmp_ps::<_CMP_LT_OQ>(magnitude, _mm256_set1_ps(f32::MIN_POSITIVE));
            F32x8(_mm256_andnot_ps(tiny, self.0))
        }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { F32x8(_mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0)) }
    }
    #[inline(always)]
    fn max_bits(self, b: Self) -> Self {
        unsafe {
            F32x8(_mm256_castsi256_ps(_mm256_max_epu32(
                _mm256_castps_si256(self.0),
                _mm256_castps_si256(b.0),
            )))
        }
    }
}

/// Sixteen lanes (AVX-512F).
#[derive(Clone, Copy)]
pub(crate) struct F32x16(__m512);

// Safety: as for `Fma1`, on the AVX-512 path.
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
    // Masked lanes are neither read nor written (AVX-512 suppresses their
    // faults), so only `len` elements must exist.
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

/// Transposes the 8×8 block at `src` (rows `src_stride` apart) into `dst`
/// (rows `dst_stride` apart): eight loads, 24 shuffles and eight stores
/// instead of 64 scalar moves.
#[inline(always)]
fn transpose8x8(src: &[f32], src_stride: usize, dst: &mut [f32], dst_stride: usize) {
    let src = &src[..7 * src_stride + 8];
    let dst = &mut dst[..7 * dst_stride + 8];
    // Safety: called only on the AVX paths (see `Fma1`); the slices above
    // hold all eight rows of eight floats on each side (indexing checked
    // their lengths), so every unaligned load and store is in bounds.
    unsafe {
        let p = src.as_ptr();
        // Written out (not through a closure, whose body would be compiled
        // without the path's target features and call the intrinsic).
        let r = [
            _mm256_loadu_ps(p),
            _mm256_loadu_ps(p.add(src_stride)),
            _mm256_loadu_ps(p.add(2 * src_stride)),
            _mm256_loadu_ps(p.add(3 * src_stride)),
            _mm256_loadu_ps(p.add(4 * src_stride)),
            _mm256_loadu_ps(p.add(5 * src_stride)),
            _mm256_loadu_ps(p.add(6 * src_stride)),
            _mm256_loadu_ps(p.add(7 * src_stride)),
        ];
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
