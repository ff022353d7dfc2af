//! Dense linear algebra over `f32` slices with one summation order.
//!
//! Every kernel here adds its terms in an order fixed by the source code,
//! never by the vector width or the optimiser. Matrix products accumulate
//! with fused multiply-adds (one rounding each, exactly as IEEE 754 defines
//! `fma`), which every kernel path computes the same way: AVX-512 and
//! AVX2+FMA vectors on x86-64 (chosen at run time from CPUID), NEON on
//! AArch64, VFMA.F32 on Arm's Cortex-M4F, M7 and M33, `fmadd.s` on RISC-V
//! with F, `libm::fmaf` elsewhere. The same inputs therefore give the same
//! bits on every target and path, in debug and in release builds. The
//! price is that one output element is a serial chain of multiply-adds
//! (the kernels hide that latency by computing many elements at once), and
//! that a CPU without hardware FMA is slow.
//!
//! [`kernel_path`] says which path runs; [`force_kernel_path`] makes another
//! run (tests compare them). On hard-float Arm (`cfg(rlcore_arm_vfp)`, set
//! by build.rs when the target's assembler has VFPv4) the products run on a
//! row kernel in assembly (`simd/arm.rs`) instead of the generic tiles, with
//! the same order of additions.

mod gemm;
mod reduce;
pub(crate) mod simd;

pub use gemm::{column_sums, gemm_nn, gemm_nn_bias, gemm_nn_set, gemm_tn, transpose};
pub use reduce::{all_finite, dot, sum, sum_sq};
#[cfg(rlcore_arm_vfp)]
pub(crate) use simd::arm::relu_in_place;
pub use simd::{force_kernel_path, kernel_path, KernelPath};
