//! `rlc_random_discrete_*` and `rlc_random_continuous_*`: the random agents
//! (the seed project's baseline, `env.action_space.sample()`) in caller
//! memory, with the verbs of the learning agents so that a training loop
//! can swap one in. They learn nothing: `observe` checks and counts
//! transitions, `act_greedy` is `act`, nothing is ever due. They need no
//! arena, only the object header, but still take a size query and an
//! `init`, like every object.
//!
//! They do not know the observation's length: any length is accepted
//! (the values must be finite, the pointer non-NULL and aligned).

use core::ffi::c_void;

use super::agent::{rlc_agent, Kind};

use super::object::tag;
use super::rlc_status;
use crate::agents::random::{
    ContinuousRandom, ContinuousRandomConfig, DiscreteRandom, DiscreteRandomConfig, MAX_ACTION_DIMS,
};

/// Most action dimensions of a continuous random agent (the length of
/// `rlc_random_continuous_config.low` and `.high`).
pub const RLC_MAX_ACTION_DIMS: usize = 8;
const _: () = assert!(RLC_MAX_ACTION_DIMS == MAX_ACTION_DIMS);

/// Configuration of a discrete random agent.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct rlc_random_discrete_config {
    /// Actions, at least 1; each act draws uniformly from `0 .. actions`.
    pub actions: u32,
}

/// Configuration of a continuous random agent: the action box.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_random_continuous_config {
    /// Action dimensions, 1 to `RLC_MAX_ACTION_DIMS`.
    pub dims: u32,
    /// Lower bounds, `low[0 .. dims]` (the rest is ignored); finite.
    pub low: [f32; RLC_MAX_ACTION_DIMS],
    /// Upper bounds, each finite and above its lower bound; actions are
    /// drawn uniformly in `[low, high)`.
    pub high: [f32; RLC_MAX_ACTION_DIMS],
}

impl rlc_random_discrete_config {
    fn from_core(c: &DiscreteRandomConfig) -> Self {
        Self { actions: c.actions }
    }

    fn to_core(self) -> Result<DiscreteRandomConfig, rlc_status> {
        let cfg = DiscreteRandomConfig {
            actions: self.actions,
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

impl rlc_random_continuous_config {
    fn from_core(c: &ContinuousRandomConfig) -> Self {
        let mut out = Self {
            dims: u32::try_from(c.dims()).unwrap_or(u32::MAX),
            low: [0.0; RLC_MAX_ACTION_DIMS],
            high: [0.0; RLC_MAX_ACTION_DIMS],
        };
        for (slot, &v) in out.low.iter_mut().zip(c.low()) {
            *slot = v;
        }
        for (slot, &v) in out.high.iter_mut().zip(c.high()) {
            *slot = v;
        }
        out
    }

    fn to_core(self) -> Result<ContinuousRandomConfig, rlc_status> {
        let dims = self.dims as usize;
        match (self.low.get(..dims), self.high.get(..dims)) {
            (Some(low), Some(high)) => Ok(ContinuousRandomConfig::new(low, high)?),
            _ => Err(rlc_status::RLC_ERR_INVALID_CONFIG),
        }
    }
}

// ---- discrete ----------------------------------------------------------

/// The kind's tag and configuration conversions.
const RANDOM_DISCRETE: Kind<DiscreteRandom, rlc_random_discrete_config> = Kind {
    tag: tag::RANDOM_DISCRETE,
    to_core: rlc_random_discrete_config::to_core,
    from_core: rlc_random_discrete_config::from_core,
};

/// The kind's tag and configuration conversions.
const RANDOM_CONTINUOUS: Kind<ContinuousRandom, rlc_random_continuous_config> = Kind {
    tag: tag::RANDOM_CONTINUOUS,
    to_core: rlc_random_continuous_config::to_core,
    from_core: rlc_random_continuous_config::from_core,
};

/// Fills `*out_config` with the defaults: 2 actions (CartPole, the seed's
/// baseline).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_config_default(
    out_config: *mut rlc_random_discrete_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { RANDOM_DISCRETE.config_default(out_config) }
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// discrete random agent needs (see [`rlc_agent`] for this and the
/// statuses).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_INVALID_CONFIG` (a
/// config of 0 actions).
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_mem_size(
    config: *const rlc_random_discrete_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { RANDOM_DISCRETE.mem_size(config, out_size, out_align) }
}

/// Makes a discrete random agent of `config` in `mem` (see [`rlc_agent`]),
/// its actions drawn from the generator seeded by `seed`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_INVALID_CONFIG` (a
/// config of 0 actions), `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_init(
    config: *const rlc_random_discrete_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { RANDOM_DISCRETE.init(config, seed, mem, mem_len, out_agent) }
}

// ---- continuous --------------------------------------------------------

/// Fills `*out_config` with the defaults: one action in `[−1, 1]`
/// (MountainCarContinuous-v0).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_config_default(
    out_config: *mut rlc_random_continuous_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { RANDOM_CONTINUOUS.config_default(out_config) }
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// continuous random agent needs (see [`rlc_agent`] for this and the
/// statuses).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_INVALID_CONFIG` (a
/// `dims` not 1 to `RLC_MAX_ACTION_DIMS`, or bounds not finite with
/// `low < high`).
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_mem_size(
    config: *const rlc_random_continuous_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { RANDOM_CONTINUOUS.mem_size(config, out_size, out_align) }
}

/// Makes a continuous random agent of `config` in `mem` (see
/// [`rlc_agent`]), its actions drawn from the generator seeded by `seed`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_INVALID_CONFIG` (as
/// [`rlc_random_continuous_mem_size`]), `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_init(
    config: *const rlc_random_continuous_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { RANDOM_CONTINUOUS.init(config, seed, mem, mem_len, out_agent) }
}
