//! Dense linear algebra over `f32` slices with one summation order.
//!
//! Every kernel here adds its terms in an order fixed by the source code,
//! never by the vector width or the optimiser, and never fuses a multiply
//! with an add. The same inputs therefore give the same bits on x86-64 with
//! or without AVX-512, on the Cortex-M4F, in debug and in release builds.
//! The price is that a single dot product is a serial chain of additions
//! (latency-bound) and that peak throughput is that of separate multiply and
//! add instructions, about half of what fused multiply-add would give.

mod gemm;
mod reduce;

pub use gemm::{gemm_nn, gemm_tn, transpose};
pub use reduce::{dot, sum, sum_sq};
