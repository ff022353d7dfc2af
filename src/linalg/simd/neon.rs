//! AArch64 Advanced SIMD: four lanes with the fused `FMLA`.
//!
//! AArch64's vector arithmetic is IEEE 754 (FPCR.FZ is off in every
//! operating system's default, so subnormals are kept) and `FMLA` rounds
//! once, as every other path's multiply-add does. AArch32's NEON is not:
//! it flushes subnormals to zero whatever the FPSCR says, which would
//! change bits, so 32-bit Arm never uses vector instructions here.

use super::{Isa, Scalar, Vector};
use core::arch::aarch64::*;

/// The NEON path: 4-lane tiles of 4 rows by 4 vectors: 16 of the 32
/// vector registers accumulate, four hold the row of `B` and four the
/// broadcasts of `A`, so nothing spills (6 rows by 4 needed 34 registers
/// and took 31% more instructions per 4-64-64-2 training step under
/// QEMU), and batches of 32 and 64 split into whole tiles.
pub(crate) struct Neon;

impl Isa for Neon {
    type Wide = F32x4;
    type Half = Scalar;
    type Row = F32x4;
    type Lane = Scalar;
    const TILE_ROWS: usize = 4;
    const TILE_VECTORS: usize = 4;
    const NARROW_TILE_VECTORS: usize = 2;
    const NARROW_ACCUMULATORS: usize = 16;
}

/// Four lanes.
#[derive(Clone, Copy)]
pub(crate) struct F32x4(float32x4_t);

// Safety (for every block below): Advanced SIMD is enabled at compile time
// (this module exists only under `target_feature = "neon"`); loads and
// stores go through slices of at least `LANES` elements (indexing checks
// the length first).
impl Vector for F32x4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        unsafe { F32x4(vdupq_n_f32(x)) }
    }
    #[inline(always)]
    fn load(src: &[f32]) -> Self {
        let src = &src[..4];
        unsafe { F32x4(vld1q_f32(src.as_ptr())) }
    }
    #[inline(always)]
    fn store(self, dst: &mut [f32]) {
        let dst = &mut dst[..4];
        unsafe { vst1q_f32(dst.as_mut_ptr(), self.0) }
    }
    // NEON has no masked loads: the lanes go through a small array.
    #[inline(always)]
    fn load_partial(src: &[f32], len: usize) -> Self {
        let mut lanes = [0.0f32; 4];
        let len = len.min(4);
        lanes[..len].copy_from_slice(&src[..len]);
        Self::load(&lanes)
    }
    #[inline(always)]
    fn store_partial(self, dst: &mut [f32], len: usize) {
        let mut lanes = [0.0f32; 4];
        self.store(&mut lanes);
        let len = len.min(4);
        dst[..len].copy_from_slice(&lanes[..len]);
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        // vfmaq_f32(acc, x, y) is acc + x·y, rounded once.
        unsafe { F32x4(vfmaq_f32(c.0, self.0, b.0)) }
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        unsafe { F32x4(vaddq_f32(self.0, b.0)) }
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        unsafe { F32x4(vmulq_f32(self.0, b.0)) }
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        unsafe { F32x4(vsubq_f32(self.0, b.0)) }
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        unsafe { F32x4(vdivq_f32(self.0, b.0)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { F32x4(vsqrtq_f32(self.0)) }
    }
    #[inline(always)]
    fn flush_subnormal(self) -> Self {
        unsafe {
            let tiny = vcltq_f32(vabsq_f32(self.0), vdupq_n_f32(f32::MIN_POSITIVE));
            F32x4(vreinterpretq_f32_u32(vbicq_u32(
                vreinterpretq_u32_f32(self.0),
                tiny,
            )))
        }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { F32x4(vabsq_f32(self.0)) }
    }
    #[inline(always)]
    fn max_bits(self, b: Self) -> Self {
        unsafe {
            F32x4(vreinterpretq_f32_u32(vmaxq_u32(
                vreinterpretq_u32_f32(self.0),
                vreinterpretq_u32_f32(b.0),
            )))
        }
    }
}
