//! The C API: the only module with `#[no_mangle]` and raw pointers. A thin
//! skin over the Rust API; `include/rlcore.h` is generated from it by
//! cbindgen (`cbindgen.toml`), and `docs/c-api.md` shows how to use it.
//!
//! # Conventions
//!
//! - Names are `rlc_<type>_<verb>`; constants `RLC_*`.
//! - Every fallible call returns an [`rlc_status`] (a `uint32_t` in C, its
//!   values stable); [`rlc_status_str`] describes one.
//! - Arguments: the object, then inputs, then outputs; every array is
//!   followed by its length. Every pointer is checked for NULL and
//!   alignment; outputs are written only on success.
//! - Memory: the library never allocates and keeps no global state. An
//!   object type has a size query (`_mem_size`: bytes and alignment, after
//!   validating the config) and an `_init` that validates everything and
//!   builds the object in memory the caller owns (a `static` array on a
//!   microcontroller). The object holds pointers into that memory, so the
//!   memory must not be moved (a moved object is refused with
//!   `RLC_ERR_MOVED`); when it is no longer used the caller simply reuses
//!   it. A failed init leaves no object: calls on that memory are refused
//!   with `RLC_ERR_NOT_INITIALIZED`.
//! - Statuses: each entry point's doc comment names every status it
//!   returns and what returns it (`ffi-tests/check-status-docs` fails when
//!   a status the C tests get from a function is not named there); what
//!   all share is on [`rlc_status`].
//! - Threads: objects are not thread-safe; one call at a time per object.
//!   Distinct objects share nothing.
//! - Panics: inputs are validated at this edge; this module and the saved
//!   format's parser are written without panicking operations (the lints
//!   below forbid indexing, `unwrap`, `expect`, `panic!` and unchecked
//!   arithmetic); the core's kernels index slices whose sizes the
//!   validation fixed (`scripts/check-lib` lists which entry points can
//!   reach such a bounds check in the machine code); and the static library
//!   is built with `panic = "abort"`, so even a bug aborts instead of
//!   unwinding into C.

#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented,
        clippy::arithmetic_side_effects
    )
)]
// The C names are the API.
#![allow(non_camel_case_types)]

mod actor_critic;
mod agent;
mod args;
mod config;
mod ddpg;
mod dqn;
mod features;
mod kernels;
mod mlp;
mod object;
mod persist;
mod ppo;
mod random;
mod sac;
mod sarsa;
mod status;
mod td3;
mod version;

pub use actor_critic::{
    rlc_action_bounds, rlc_critic_config, rlc_exploration, RLC_CRITIC_BRANCHED, RLC_CRITIC_CONCAT,
    RLC_EPSILON_GATE, RLC_EPSILON_SCALE, RLC_MAX_ACTOR_ACTION_DIMS, RLC_NOISE_GAUSSIAN,
    RLC_NOISE_NONE, RLC_NOISE_ORNSTEIN_UHLENBECK,
};
pub use agent::*;
pub use config::*;
pub use ddpg::*;
pub use dqn::*;
pub use features::*;
pub use kernels::*;
pub use mlp::{
    rlc_mlp, rlc_mlp_act, rlc_mlp_config_default, rlc_mlp_config_of, rlc_mlp_export_c,
    rlc_mlp_export_c_size, rlc_mlp_init, rlc_mlp_load, rlc_mlp_mem_size, rlc_mlp_param_count,
    rlc_mlp_params, rlc_mlp_predict, rlc_mlp_save, rlc_mlp_saved_size, rlc_mlp_set_params,
};
pub use object::RLC_MEM_ALIGN;
pub use persist::*;
pub use ppo::*;
pub use random::*;
pub use sac::*;
pub use sarsa::*;
pub(crate) use status::status_of;
pub use status::{rlc_status, rlc_status_str, RLC_STATUS_COUNT};
pub use td3::*;
pub use version::*;

/// The unwinding personality routine that the host's precompiled `core`
/// refers to (its unwind tables name it even though this library is built
/// with `panic = "abort"` and never unwinds). Without `std`, nothing else
/// defines it and a C program linking the static library would fail to
/// link; since no frame ever unwinds, it is never called. Targets whose
/// `core` is built for abort (the Cortex-M4F's) do not refer to it.
#[cfg(all(not(any(test, feature = "std")), not(target_os = "none")))]
#[no_mangle]
pub extern "C" fn rust_eh_personality() {}
