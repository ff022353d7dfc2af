#![no_std]
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
//! # rlcore
//!
//! A reinforcement-learning core for products: `no_std`, no allocation,
//! `f32` networks, fixed-size buffers, a C ABI.
//!
//! - [`nn`]: dense multi-layer perceptrons and two-input critics, losses;
//! - [`optim`]: SGD with momentum, Adam with bias correction, clipping;
//! - [`linalg`]: the kernels under both, with one summation order on every
//!   target (see its documentation for the determinism contract);
//! - [`Rng`]: the one seeded generator every random draw comes from;
//! - [`Schedule`]: exploration and learning-rate schedules;
//! - [`features`]: radial basis functions and tile coding for linear agents;
//! - [`agents`]: DQN (optionally with prioritised replay), SARSA(λ) over
//!   RBF or tile-coded features, DDPG, TD3, SAC, PPO and random baselines,
//!   all under one contract ([`agents::Agent`]);
//! - [`replay`], [`prioritized`], [`sum_tree`]: the replay ring buffer and
//!   proportional prioritised replay over a sum tree;
//! - [`ffi`]: the C API (`include/rlcore.h`);
//! - [`persist`]: saved policies and agents (one byte format on every
//!   target) and export of a policy as C source.
//!
//! Every size is fixed when a value is built, in memory the caller gives
//! (each agent's `mem_len(&cfg)` says how many `f32`, a `const fn`, so a
//! `static` array will do; the C API's `_mem_size` says how many bytes)
//! and nothing allocates afterwards. The kernels are chosen for the CPU
//! without flags: [`linalg::kernel_path`].

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod agents;
mod error;
pub mod features;
pub mod ffi;
pub mod linalg;
mod memory;
pub mod nn;
pub mod optim;
pub mod persist;
pub mod prioritized;
pub mod replay;
mod rng;
mod schedule;
pub mod sum_tree;

pub use error::Error;
pub use rng::{Rng, RNG_STATE_BYTES};
pub use schedule::{Clock, Schedule};

/// The README's Rust examples, compiled and run by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The crate version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[cfg(not(any(test, feature = "std")))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    extern "C" {
        fn abort() -> !;
    }
    // Safety: `abort` is the C library's, which every program that links
    // this static library has (newlib on the microcontroller); it never returns.
    unsafe { abort() }
}
