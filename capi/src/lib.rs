//! The rlcore C library.
//!
//! A crate of its own so that cargo builds the static and shared libraries
//! with the release profile's link-time optimisation (a crate that is also
//! an `rlib` is built without it): the C API is [`rlcore_core::ffi`], whose
//! `#[no_mangle]` functions this library exports, and `include/rlcore.h`
//! declares them. Build it with `cargo build -p rlcore-capi --release`
//! (`--target thumbv7em-none-eabihf` and so on for a microcontroller);
//! `scripts/install` puts the header, the libraries, a pkg-config file and
//! a CMake package under a prefix.

#![no_std]

pub use rlcore_core::ffi::*;
