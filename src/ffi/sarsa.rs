//! `rlc_sarsa_*`: episodic semi-gradient SARSA(λ) with a linear action-value
//! function over RBF or tile features (Sutton & Barto 2018, §10.1 and
//! §12.7) in caller memory, following `rlc_dqn_*`'s pattern.
//!
//! SARSA learns inside `observe` (one TD update per transition);
//! `train_when_due` exists so that a training loop written for DQN runs
//! SARSA unchanged, and never does anything.

use core::ffi::c_void;

use super::agent::{rlc_agent, Kind};

use super::args::{array_mut, Out};
use super::config::rlc_schedule;
use super::features::rlc_features;
use super::object::tag;
use super::{rlc_status, status_of};
use crate::agents::sarsa::{Sarsa, SarsaConfig, Traces};
use crate::{Clock, Schedule};

/// Traces `z ← γλz + ∇q̂`: valid for either feature kind.
pub const RLC_TRACES_ACCUMULATING: u32 = 0;
/// Traces set to 1 for the active tiles: tile coding only.
pub const RLC_TRACES_REPLACING: u32 = 1;

/// Preset: the seed's Table I for MountainCar-v0 (RBF, n = 6 per dimension
/// over the MountainCar box, σ² = 0.4, α = 0.05, γ = 1, ε from 1 times 0.995
/// per episode down to 0.1, one-step SARSA). What
/// [`rlc_sarsa_config_default`] fills.
pub const RLC_SARSA_PRESET_SEED_MOUNTAIN_CAR: u32 = 0;
/// Preset: the seed's Table I for CartPole-v1 (as the MountainCar row with
/// 6⁴ RBF features over the CartPole box, 2 actions).
pub const RLC_SARSA_PRESET_SEED_CARTPOLE: u32 = 1;
/// Preset: tile coding for MountainCar-v0 (Sutton & Barto's Example 10.1:
/// 8 tilings of 8 × 8 tiles, α = 0.5, γ = 1, ε = 0, one-step SARSA).
pub const RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES: u32 = 2;
/// Preset: SARSA(λ) with tile coding for CartPole-v1 (16 tilings of 4⁴
/// tiles, λ = 0.8 replacing traces, α = 0.7, γ = 0.99, ε = 0.03).
pub const RLC_SARSA_PRESET_CARTPOLE_TILES: u32 = 3;

/// Hyperparameters of a SARSA agent. [`rlc_sarsa_config_default`] and
/// [`rlc_sarsa_config_preset`] fill them; every field is validated by
/// [`rlc_sarsa_mem_size`] and [`rlc_sarsa_init`].
///
/// The step size is normalised by the features (each of the k active tile
/// weights moves by α/k; RBF weights by α/max‖x‖²), so α ∈ `[0, 1]` is the
/// fraction of the TD error one update removes at most.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_sarsa_config {
    /// The feature constructor x(s); its `dims` is the observation length.
    pub features: rlc_features,
    /// Actions |A|, 1 to 65536.
    pub actions: u32,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// Trace decay λ in `[0, 1]`; 0 is one-step SARSA and keeps no traces
    /// (no memory for them either).
    pub lambda: f32,
    /// `RLC_TRACES_ACCUMULATING` or `RLC_TRACES_REPLACING` (tiles only,
    /// when λ > 0).
    pub traces: u32,
    /// Step size α, values in `[0, 1]`; its clock must be
    /// `RLC_CLOCK_EPISODES` (SARSA's schedules move once per episode).
    pub alpha: rlc_schedule,
    /// ε-greedy exploration, values in `[0, 1]`; clock
    /// `RLC_CLOCK_EPISODES`.
    pub epsilon: rlc_schedule,
}

impl rlc_sarsa_config {
    fn from_core(c: &SarsaConfig) -> Self {
        Self {
            features: rlc_features::from_core(&c.features),
            actions: c.actions,
            gamma: c.gamma,
            lambda: c.lambda,
            traces: match c.traces {
                Traces::Accumulating => RLC_TRACES_ACCUMULATING,
                Traces::Replacing => RLC_TRACES_REPLACING,
            },
            alpha: rlc_schedule::from_core(&c.alpha, Clock::Episodes),
            epsilon: rlc_schedule::from_core(&c.epsilon, Clock::Episodes),
        }
    }

    /// The core configuration, validated: unknown codes give
    /// `RLC_ERR_UNKNOWN_CODE`, values out of their domain (a steps clock
    /// included) `RLC_ERR_INVALID_CONFIG`.
    fn to_core(self) -> Result<SarsaConfig, rlc_status> {
        let features = self.features.to_core()?;
        let per_episode = |s: rlc_schedule| -> Result<Schedule, rlc_status> {
            match s.to_core()? {
                (schedule, Clock::Episodes) => Ok(schedule),
                (_, Clock::Steps) => Err(rlc_status::RLC_ERR_INVALID_CONFIG),
            }
        };
        let traces = match self.traces {
            RLC_TRACES_ACCUMULATING => Traces::Accumulating,
            RLC_TRACES_REPLACING => Traces::Replacing,
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let cfg = SarsaConfig {
            features,
            actions: self.actions,
            gamma: self.gamma,
            lambda: self.lambda,
            traces,
            alpha: per_episode(self.alpha)?,
            epsilon: per_episode(self.epsilon)?,
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// The kind's tag and configuration conversions.
const SARSA: Kind<Sarsa<'static>, rlc_sarsa_config> = Kind {
    tag: tag::SARSA,
    to_core: rlc_sarsa_config::to_core,
    from_core: rlc_sarsa_config::from_core,
};

/// Fills `*out_config` with the defaults: the preset
/// `RLC_SARSA_PRESET_SEED_MOUNTAIN_CAR` (the seed project's Table I row,
/// which barely learns; `RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES` is the one
/// that solves MountainCar).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_config_default(out_config: *mut rlc_sarsa_config) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SARSA.config_default(out_config) }
}

/// Fills `*out_config` with a preset, an `RLC_SARSA_PRESET_*` code.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a `preset` that is no `RLC_SARSA_PRESET_*` code
/// (`RLC_ERR_UNKNOWN_CODE`).
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_config_preset(
    preset: u32,
    out_config: *mut rlc_sarsa_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        let cfg = match preset {
            RLC_SARSA_PRESET_SEED_MOUNTAIN_CAR => SarsaConfig::SEED_MOUNTAIN_CAR,
            RLC_SARSA_PRESET_SEED_CARTPOLE => SarsaConfig::SEED_CARTPOLE,
            RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES => SarsaConfig::MOUNTAIN_CAR_TILES,
            RLC_SARSA_PRESET_CARTPOLE_TILES => SarsaConfig::CARTPOLE_TILES,
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        out.write(rlc_sarsa_config::from_core(&cfg));
        Ok(())
    })())
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// SARSA agent needs (see [`rlc_agent`] for this and the statuses): the
/// weights (features × actions floats), the traces when λ > 0, two feature
/// vectors for RBF, and a header.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE` (a
/// feature, trace or schedule kind, or a clock), `RLC_ERR_INVALID_CONFIG`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_mem_size(
    config: *const rlc_sarsa_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SARSA.mem_size(config, out_size, out_align) }
}

/// Makes a SARSA agent of `config` in `mem` (see [`rlc_agent`]), its
/// weights zero.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_CONFIG`, `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_init(
    config: *const rlc_sarsa_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SARSA.init(config, seed, mem, mem_len, out_agent) }
}

/// Writes the step size α now (before the feature normalisation) to
/// `*out_alpha`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_alpha(
    agent: *const rlc_agent,
    out_alpha: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (SARSA.get(agent)?, Out::new(out_alpha)?) };
        out.write(a.alpha_epsilon().0);
        Ok(())
    })())
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_NOT_INITIALIZED`
/// (not a SARSA agent), `RLC_ERR_MOVED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_config_of(
    agent: *const rlc_agent,
    out_config: *mut rlc_sarsa_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SARSA.config_of(agent, out_config) }
}

/// Writes the number of weights (features × actions) to `*out_count`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_weight_count(
    agent: *const rlc_agent,
    out_count: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (SARSA.get(agent)?, Out::new(out_count)?) };
        out.write(a.weights().len());
        Ok(())
    })())
}

/// Copies the weights to `out` (`out_len` must be
/// [`rlc_sarsa_weight_count`]), action by action: `out[a·F + i]` is the
/// weight of feature `i` for action `a`, F the feature count.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` not
/// the weight count (`RLC_ERR_LENGTH`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_weights(
    agent: *const rlc_agent,
    out: *mut f32,
    out_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (SARSA.get(agent)?, array_mut(out, out_len)?) };
        if out.len() != a.weights().len() {
            return Err(rlc_status::RLC_ERR_LENGTH);
        }
        out.copy_from_slice(a.weights());
        Ok(())
    })())
}
