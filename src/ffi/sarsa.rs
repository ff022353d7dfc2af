//! `rlc_sarsa`: episodic semi-gradient SARSA(λ) with a linear action-value
//! function over RBF or tile features (Sutton & Barto 2018, §10.1 and
//! §12.7) in caller memory, following `rlc_dqn`'s pattern.
//!
//! SARSA learns inside `observe` (one TD update per transition);
//! `train_when_due` exists so that a training loop written for DQN runs
//! SARSA unchanged, and never does anything.

use core::ffi::c_void;

use super::args::{array, array_mut, flag, read, Out};
use super::config::{rlc_counters, rlc_schedule};
use super::features::rlc_features;
use super::object::{self, tag, Object, RLC_MEM_ALIGN};
use super::{rlc_status, status_of};
use crate::agents::sarsa::{Sarsa, SarsaConfig, Traces};
use crate::agents::Transition;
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

/// A SARSA agent living in caller memory (opaque; a pointer to the start of
/// that memory). Not thread-safe: one call at a time per agent; distinct
/// agents are independent.
// Not `#[repr(C)]`: cbindgen then declares it as an incomplete type.
pub struct rlc_sarsa {
    _private: [u8; 0],
}

type SarsaObject = Object<Sarsa<'static>>;

/// The agent behind a handle.
///
/// # Safety
/// See [`object::get`].
unsafe fn sarsa<'a>(handle: *const rlc_sarsa) -> Result<&'a mut Sarsa<'static>, rlc_status> {
    // Safety: forwarded contract.
    unsafe { object::get(handle.cast_mut().cast::<SarsaObject>(), tag::SARSA) }
}

/// Fills `*out_config` with the defaults: the preset
/// `RLC_SARSA_PRESET_SEED_MOUNTAIN_CAR` (the seed project's Table I row,
/// which barely learns; `RLC_SARSA_PRESET_MOUNTAIN_CAR_TILES` is the one
/// that solves MountainCar).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_config_default(out_config: *mut rlc_sarsa_config) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        out.write(rlc_sarsa_config::from_core(&SarsaConfig::default()));
        Ok(())
    })())
}

/// Fills `*out_config` with a preset, an `RLC_SARSA_PRESET_*` code.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a `preset` that is no `RLC_SARSA_PRESET_*` code
/// (`RLC_ERR_UNKNOWN_CODE`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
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

/// Validates `config` and writes the bytes (`*out_size`) and alignment
/// (`*out_align`, always `RLC_MEM_ALIGN`) of the memory an agent needs: the
/// weights (features × actions floats), the traces when λ > 0, two feature
/// vectors for RBF, and a header.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config with an unknown feature kind, trace
/// kind, schedule kind or clock (`RLC_ERR_UNKNOWN_CODE`) or a value out of
/// its domain (`RLC_ERR_INVALID_CONFIG`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `out_size` and `out_align`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_mem_size(
    config: *const rlc_sarsa_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (config, size_slot, align_slot) =
            unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
        let cfg = config.to_core()?;
        let size = SarsaObject::mem_size(Sarsa::mem_len(&cfg))
            .ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
        size_slot.write(size);
        align_slot.write(RLC_MEM_ALIGN);
        Ok(())
    })())
}

/// Makes an agent of `config` in `mem` (`mem_len` bytes, at least what
/// [`rlc_sarsa_mem_size`] said, aligned to `RLC_MEM_ALIGN`): zero weights,
/// a generator seeded by `seed` (every random draw comes from it). Writes
/// the handle (`mem` itself) to `*out_agent`.
///
/// The caller owns `mem`; it must stay valid and unmoved, and be used for
/// nothing else, while the agent is in use. After init no call allocates.
/// On failure `*out_agent` is untouched and `mem` holds no agent (calls on
/// it are refused with `RLC_ERR_NOT_INITIALIZED`).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config refused as by [`rlc_sarsa_mem_size`]
/// (`RLC_ERR_UNKNOWN_CODE`, `RLC_ERR_INVALID_CONFIG`); `mem_len` below what
/// `rlc_sarsa_mem_size` says (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `mem` NULL or valid for
/// reads and writes of `mem_len` bytes; `out_agent` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_init(
    config: *const rlc_sarsa_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_sarsa,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        unsafe { object::claim(mem, mem_len)? };
        // Safety: the caller's contract.
        let (config, out) = unsafe { (read(config)?, Out::new(out_agent)?) };
        let cfg = config.to_core()?;
        let build = |arena: &'static mut [f32]| Ok(Sarsa::new(cfg, arena, seed)?);
        // Safety: `mem` was checked by `claim`; its validity is the caller's
        // contract.
        let object =
            unsafe { object::build(mem, mem_len, tag::SARSA, Sarsa::mem_len(&cfg), build)? };
        out.write(object.cast::<rlc_sarsa>());
        Ok(())
    })())
}

/// Writes an ε-greedy action for one observation (`obs_len` floats, the
/// features' `dims`) to `*out_action`: the A′ that the last
/// [`rlc_sarsa_observe`] chose if `obs` is its next observation (SARSA is
/// on-policy), else a new draw; greedy ties are broken at random. Values
/// outside the box are clipped to it.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the features' `dims` (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_act(
    agent: *mut rlc_sarsa,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe { (sarsa(agent)?, array(obs, obs_len)?, Out::new(out_action)?) };
        out.write(a.act(obs)?);
        Ok(())
    })())
}

/// Writes the greedy action (lowest index among the largest Q-values) for
/// one observation to `*out_action`; draws nothing from the generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the features' `dims` (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_act_greedy(
    agent: *mut rlc_sarsa,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe { (sarsa(agent)?, array(obs, obs_len)?, Out::new(out_action)?) };
        out.write(a.act_greedy(obs)?);
        Ok(())
    })())
}

/// Writes q̂(obs, a) for every action to `out_q` (`q_len` must be the
/// number of actions).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the features' `dims` or `q_len` not the number of actions
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_q` NULL or `q_len` writable floats that
/// no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_q_values(
    agent: *mut rlc_sarsa,
    obs: *const f32,
    obs_len: usize,
    out_q: *mut f32,
    q_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                sarsa(agent)?,
                array(obs, obs_len)?,
                array_mut(out_q, q_len)?,
            )
        };
        Ok(a.q_values(obs, out)?)
    })())
}

/// Learns from a transition: `obs` (`obs_len` floats), the `action` taken
/// (below the number of actions), the `reward`, `next_obs` (`next_obs_len`
/// floats), `terminated` (1: `next_obs` is terminal, no bootstrap) and
/// `truncated` (1: a time limit cut the episode; the update bootstraps from
/// `next_obs`). Unless terminated, it chooses A′ at `next_obs`, which the
/// next [`rlc_sarsa_act`] on `next_obs` returns, and updates toward R + γ
/// q̂(S′, A′). Either flag ends the episode (traces cleared, α and ε move
/// along their schedules). A refused transition changes nothing.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` or
/// `next_obs_len` not the features' `dims` (`RLC_ERR_LENGTH`); a NaN or
/// infinite observation, next observation or reward (`RLC_ERR_NON_FINITE`);
/// an action not below the number of actions (`RLC_ERR_INVALID_ACTION`);
/// `terminated` or `truncated` other than 0 or 1
/// (`RLC_ERR_INVALID_ARGUMENT`); an update whose TD error, or any weight or
/// trace it would write, is not finite (`RLC_ERR_DIVERGED`: the agent
/// exactly as before, generator included).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `next_obs` NULL or `next_obs_len` readable
/// floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_sarsa_observe(
    agent: *mut rlc_sarsa,
    obs: *const f32,
    obs_len: usize,
    action: u32,
    reward: f32,
    next_obs: *const f32,
    next_obs_len: usize,
    terminated: u32,
    truncated: u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, next_obs) = unsafe {
            (
                sarsa(agent)?,
                array(obs, obs_len)?,
                array(next_obs, next_obs_len)?,
            )
        };
        let (terminated, truncated) = (flag(terminated)?, flag(truncated)?);
        Ok(a.observe(&Transition {
            obs,
            action,
            reward,
            next_obs,
            terminated,
            truncated,
        })?)
    })())
}

/// For loops written for replay agents: SARSA learns in
/// [`rlc_sarsa_observe`], so nothing is ever due; writes 0 to
/// `*out_updates` and `*out_loss`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_updates` and
/// `out_loss` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_train_when_due(
    agent: *mut rlc_sarsa,
    out_updates: *mut u32,
    out_loss: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, updates_slot, loss_slot) =
            unsafe { (sarsa(agent)?, Out::new(out_updates)?, Out::new(out_loss)?) };
        let loss = a.train_when_due();
        updates_slot.write(0);
        loss_slot.write(loss.unwrap_or(0.0));
        Ok(())
    })())
}

/// Ends an episode that was abandoned without a terminated or truncated
/// transition: clears the traces and the pending A′, counts the episode,
/// moves α and ε along their schedules.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused).
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_end_episode(agent: *mut rlc_sarsa) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { sarsa(agent)? };
        a.end_episode();
        Ok(())
    })())
}

/// Writes the steps, episodes and updates (one per observed transition) so
/// far to `*out_counters`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_counters`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_counters(
    agent: *const rlc_sarsa,
    out_counters: *mut rlc_counters,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sarsa(agent)?, Out::new(out_counters)?) };
        out.write(a.counters().into());
        Ok(())
    })())
}

/// Writes the exploration rate ε now to `*out_epsilon`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_epsilon` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_epsilon(
    agent: *const rlc_sarsa,
    out_epsilon: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sarsa(agent)?, Out::new(out_epsilon)?) };
        out.write(a.alpha_epsilon().1);
        Ok(())
    })())
}

/// Writes the step size α now (before the feature normalisation) to
/// `*out_alpha`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_alpha` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_alpha(
    agent: *const rlc_sarsa,
    out_alpha: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sarsa(agent)?, Out::new(out_alpha)?) };
        out.write(a.alpha_epsilon().0);
        Ok(())
    })())
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_config` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_config_of(
    agent: *const rlc_sarsa,
    out_config: *mut rlc_sarsa_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sarsa(agent)?, Out::new(out_config)?) };
        out.write(rlc_sarsa_config::from_core(a.config()));
        Ok(())
    })())
}

/// Writes the number of weights (features × actions) to `*out_count`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_count` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_weight_count(
    agent: *const rlc_sarsa,
    out_count: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sarsa(agent)?, Out::new(out_count)?) };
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
    agent: *const rlc_sarsa,
    out: *mut f32,
    out_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sarsa(agent)?, array_mut(out, out_len)?) };
        if out.len() != a.weights().len() {
            return Err(rlc_status::RLC_ERR_LENGTH);
        }
        out.copy_from_slice(a.weights());
        Ok(())
    })())
}

/// Writes the bytes of a checkpoint ([`rlc_sarsa_save`]) to `*out_size`;
/// it depends only on the configuration.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_saved_size(
    agent: *const rlc_sarsa,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (sarsa(agent)?, Out::new(out_size)?) };
        out.write(a.saved_len()?);
        Ok(())
    })())
}

/// Saves a checkpoint (the features' description, the weights, the traces,
/// the counters, the pending A′ and the generator: everything an exact
/// resumption needs, mid-episode too; not the hyperparameters) to `out`
/// (`out_len` bytes, at least [`rlc_sarsa_saved_size`]); writes the bytes
/// used to `*out_written`. `out` is untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below
/// [`rlc_sarsa_saved_size`] (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_save(
    agent: *const rlc_sarsa,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out, written) = unsafe {
            (
                sarsa(agent)?,
                array_mut(out, out_len)?,
                Out::new(out_written)?,
            )
        };
        if out.len() < a.saved_len()? {
            return Err(rlc_status::RLC_ERR_BUFFER_TOO_SMALL);
        }
        written.write(a.save(out)?);
        Ok(())
    })())
}

/// Restores a checkpoint from `bytes` (`bytes_len` bytes, possibly more
/// than the checkpoint) into an agent whose configuration has the saved
/// features (kind, dims, bounds, sizes, RBF variance), action count and
/// trace storage (λ > 0 or not). The agent is unchanged on failure; on
/// success it continues exactly as the saved agent would have (given the
/// same configuration; α and ε are this agent's schedules at the loaded
/// episode count).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SARSA agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `bytes_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); bytes that are truncated,
/// damaged or malformed (`RLC_ERR_CORRUPT`), of another format version
/// (`RLC_ERR_VERSION`) or that hold a NaN or infinity
/// (`RLC_ERR_NON_FINITE`); a checkpoint of other features, actions or trace
/// storage (`RLC_ERR_SHAPE_MISMATCH`); a policy or another agent's
/// checkpoint (`RLC_ERR_WRONG_KIND`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_sarsa_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `bytes` NULL or
/// `bytes_len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn rlc_sarsa_load(
    agent: *mut rlc_sarsa,
    bytes: *const u8,
    bytes_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, bytes) = unsafe { (sarsa(agent)?, array(bytes, bytes_len)?) };
        Ok(a.load(bytes)?)
    })())
}
