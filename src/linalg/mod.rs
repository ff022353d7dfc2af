//! Dense linear algebra over `f32` slices with one summation order.
//!
//! Every kernel here adds its terms in an order fixed by the source code,
//! never by the vector width or the optimiser. Matrix products accumulate
//! with fused multiply-adds (one rounding each, exactly as IEEE 754 defines
//! `fma`), which every target computes the same way: AVX-512 and AVX2+FMA
//! vectors on x86-64, VFMA.F32 on the Cortex-M4F, `libm::fmaf` elsewhere.
//! The same inputs therefore give the same bits on every target, in debug
//! and in release builds. The price is that one output element is a serial
//! chain of multiply-adds (the kernels hide that latency by computing many
//! elements at once), and that a target without hardware FMA is slow.
//!
//! On hard-float Arm (`cfg(rlcore_vfp_asm)`, see build.rs) the products run
//! on a row kernel in VFP assembly (`vfp.rs`) instead of the generic tiles,
//! with the same order of additions.

mod gemm;
mod reduce;
pub(crate) mod simd;
#[cfg(rlcore_vfp_asm)]
mod vfp;

pub(crate) use gemm::column_sums;
pub use gemm::{gemm_nn, gemm_nn_bias, gemm_nn_set, gemm_tn, transpose};
pub use reduce::{all_finite, dot, sum, sum_sq};
#[cfg(rlcore_vfp_asm)]
pub(crate) use vfp::relu_in_place;
