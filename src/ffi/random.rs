//! `rlc_random_discrete` and `rlc_random_continuous`: the random agents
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

use super::args::{array, array_mut, flag, read, Out};
use super::config::rlc_counters;
use super::object::{self, tag, Object, RLC_MEM_ALIGN};
use super::{rlc_status, status_of};
use crate::agents::random::{
    ContinuousRandom, ContinuousRandomConfig, DiscreteRandom, DiscreteRandomConfig, MAX_ACTION_DIMS,
};
use crate::agents::Transition;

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

/// A discrete random agent in caller memory (opaque). Not thread-safe.
// Not `#[repr(C)]`: cbindgen then declares it as an incomplete type.
pub struct rlc_random_discrete {
    _private: [u8; 0],
}

/// A continuous random agent in caller memory (opaque). Not thread-safe.
pub struct rlc_random_continuous {
    _private: [u8; 0],
}

type DiscreteObject = Object<DiscreteRandom>;
type ContinuousObject = Object<ContinuousRandom>;

/// The agent behind a handle.
///
/// # Safety
/// See [`object::get`].
unsafe fn discrete<'a>(
    handle: *const rlc_random_discrete,
) -> Result<&'a mut DiscreteRandom, rlc_status> {
    // Safety: forwarded contract.
    unsafe {
        object::get(
            handle.cast_mut().cast::<DiscreteObject>(),
            tag::RANDOM_DISCRETE,
        )
    }
}

/// The agent behind a handle.
///
/// # Safety
/// See [`object::get`].
unsafe fn continuous<'a>(
    handle: *const rlc_random_continuous,
) -> Result<&'a mut ContinuousRandom, rlc_status> {
    // Safety: forwarded contract.
    unsafe {
        object::get(
            handle.cast_mut().cast::<ContinuousObject>(),
            tag::RANDOM_CONTINUOUS,
        )
    }
}

// ---- discrete ----------------------------------------------------------

/// Fills `*out_config` with the defaults: 2 actions (CartPole, the seed's
/// baseline).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_config_default(
    out_config: *mut rlc_random_discrete_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        out.write(rlc_random_discrete_config {
            actions: DiscreteRandomConfig::default().actions,
        });
        Ok(())
    })())
}

/// Validates `config` and writes the bytes (`*out_size`) and alignment
/// (`*out_align`, `RLC_MEM_ALIGN`) an agent needs.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config of 0 actions (`RLC_ERR_INVALID_CONFIG`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `out_size` and `out_align`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_mem_size(
    config: *const rlc_random_discrete_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (config, size_slot, align_slot) =
            unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
        let cfg = DiscreteRandomConfig {
            actions: config.actions,
        };
        cfg.validate()?;
        let size = DiscreteObject::mem_size(DiscreteRandom::mem_len(&cfg))
            .ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
        size_slot.write(size);
        align_slot.write(RLC_MEM_ALIGN);
        Ok(())
    })())
}

/// Makes an agent of `config` in `mem` (`mem_len` bytes, at least what
/// [`rlc_random_discrete_mem_size`] said, aligned to `RLC_MEM_ALIGN`),
/// drawing from a generator seeded by `seed`; writes the handle (`mem`
/// itself) to `*out_agent`. `mem` must stay valid and unmoved while the
/// agent is in use; on failure `*out_agent` is untouched and `mem` holds no
/// agent.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config of 0 actions (`RLC_ERR_INVALID_CONFIG`);
/// `mem_len` below what `rlc_random_discrete_mem_size` says
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `mem` NULL or valid for
/// reads and writes of `mem_len` bytes; `out_agent` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_init(
    config: *const rlc_random_discrete_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_random_discrete,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        unsafe { object::claim(mem, mem_len)? };
        // Safety: the caller's contract.
        let (config, out) = unsafe { (read(config)?, Out::new(out_agent)?) };
        let cfg = DiscreteRandomConfig {
            actions: config.actions,
        };
        cfg.validate()?;
        let floats = DiscreteRandom::mem_len(&cfg);
        let build = |arena: &'static mut [f32]| Ok(DiscreteRandom::new(cfg, arena, seed)?);
        // Safety: `mem` was checked by `claim`; its validity is the caller's
        // contract.
        let object = unsafe { object::build(mem, mem_len, tag::RANDOM_DISCRETE, floats, build)? };
        out.write(object.cast::<rlc_random_discrete>());
        Ok(())
    })())
}

/// Writes a uniform action to `*out_action`, whatever the observation
/// (`obs_len` floats, any length).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised discrete random agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_discrete_init`] (or
/// any memory of at least 8 readable bytes, which is then refused); `obs`
/// NULL or `obs_len` readable floats; `out_action` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_act(
    agent: *mut rlc_random_discrete,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                discrete(agent)?,
                array(obs, obs_len)?,
                Out::new(out_action)?,
            )
        };
        out.write(a.act(obs)?);
        Ok(())
    })())
}

/// Writes a uniform action to `*out_action`, as [`rlc_random_discrete_act`]
/// does (a random policy is its own evaluation policy): it draws from the
/// generator too.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised discrete random agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_discrete_init`] (or
/// any memory of at least 8 readable bytes, which is then refused); `obs`
/// NULL or `obs_len` readable floats; `out_action` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_act_greedy(
    agent: *mut rlc_random_discrete,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                discrete(agent)?,
                array(obs, obs_len)?,
                Out::new(out_action)?,
            )
        };
        out.write(a.act_greedy(obs)?);
        Ok(())
    })())
}

/// Checks and counts a transition: `obs` (`obs_len` floats, any length),
/// the `action` taken, the `reward`, `next_obs` (`next_obs_len` floats),
/// `terminated` and `truncated` (0 or 1; either one counts an episode).
/// Nothing is learned.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised discrete random agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` or
/// `next_obs_len` above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); a NaN or infinite
/// observation, next observation or reward (`RLC_ERR_NON_FINITE`); an
/// action not below the number of actions (`RLC_ERR_INVALID_ACTION`);
/// `terminated` or `truncated` other than 0 or 1
/// (`RLC_ERR_INVALID_ARGUMENT`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_discrete_init`] (or
/// any memory of at least 8 readable bytes, which is then refused); `obs`
/// NULL or `obs_len` readable floats; `next_obs` NULL or `next_obs_len`
/// readable floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_random_discrete_observe(
    agent: *mut rlc_random_discrete,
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
                discrete(agent)?,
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

/// Nothing is ever due: writes 0 to `*out_updates` and `*out_loss`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised discrete random agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_discrete_init`] (or
/// any memory of at least 8 readable bytes, which is then refused);
/// `out_updates` and `out_loss` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_train_when_due(
    agent: *mut rlc_random_discrete,
    out_updates: *mut u32,
    out_loss: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, updates_slot, loss_slot) = unsafe {
            (
                discrete(agent)?,
                Out::new(out_updates)?,
                Out::new(out_loss)?,
            )
        };
        let loss = a.train_when_due();
        updates_slot.write(0);
        loss_slot.write(loss.unwrap_or(0.0));
        Ok(())
    })())
}

/// Counts an episode abandoned without a terminated or truncated
/// transition.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised discrete random agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_discrete_init`] (or
/// any memory of at least 8 readable bytes, which is then refused).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_end_episode(
    agent: *mut rlc_random_discrete,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { discrete(agent)? };
        a.end_episode();
        Ok(())
    })())
}

/// Writes the steps and episodes so far (updates: always 0) to
/// `*out_counters`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised discrete random agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_discrete_init`] (or
/// any memory of at least 8 readable bytes, which is then refused);
/// `out_counters` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_discrete_counters(
    agent: *const rlc_random_discrete,
    out_counters: *mut rlc_counters,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (discrete(agent)?, Out::new(out_counters)?) };
        out.write(a.counters().into());
        Ok(())
    })())
}

// ---- continuous --------------------------------------------------------

/// Fills `*out_config` with the defaults: one action in `[−1, 1]`
/// (MountainCarContinuous-v0).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_config_default(
    out_config: *mut rlc_random_continuous_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        out.write(rlc_random_continuous_config::from_core(
            &ContinuousRandomConfig::default(),
        ));
        Ok(())
    })())
}

/// Validates `config` and writes the bytes (`*out_size`) and alignment
/// (`*out_align`, `RLC_MEM_ALIGN`) an agent needs.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config whose `dims` is not 1 to
/// `RLC_MAX_ACTION_DIMS` or whose bounds are not finite with `low < high`
/// (`RLC_ERR_INVALID_CONFIG`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `out_size` and `out_align`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_mem_size(
    config: *const rlc_random_continuous_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (config, size_slot, align_slot) =
            unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
        let cfg = config.to_core()?;
        let size = ContinuousObject::mem_size(ContinuousRandom::mem_len(&cfg))
            .ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
        size_slot.write(size);
        align_slot.write(RLC_MEM_ALIGN);
        Ok(())
    })())
}

/// Makes an agent of `config` in `mem` (`mem_len` bytes, at least what
/// [`rlc_random_continuous_mem_size`] said, aligned to `RLC_MEM_ALIGN`),
/// drawing from a generator seeded by `seed`; writes the handle (`mem`
/// itself) to `*out_agent`. `mem` must stay valid and unmoved while the
/// agent is in use; on failure `*out_agent` is untouched and `mem` holds no
/// agent.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config refused as by
/// [`rlc_random_continuous_mem_size`] (`RLC_ERR_INVALID_CONFIG`); `mem_len`
/// below what `rlc_random_continuous_mem_size` says
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `mem` NULL or valid for
/// reads and writes of `mem_len` bytes; `out_agent` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_init(
    config: *const rlc_random_continuous_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_random_continuous,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        unsafe { object::claim(mem, mem_len)? };
        // Safety: the caller's contract.
        let (config, out) = unsafe { (read(config)?, Out::new(out_agent)?) };
        let cfg = config.to_core()?;
        let floats = ContinuousRandom::mem_len(&cfg);
        let build = |arena: &'static mut [f32]| Ok(ContinuousRandom::new(cfg, arena, seed)?);
        // Safety: `mem` was checked by `claim`; its validity is the caller's
        // contract.
        let object = unsafe { object::build(mem, mem_len, tag::RANDOM_CONTINUOUS, floats, build)? };
        out.write(object.cast::<rlc_random_continuous>());
        Ok(())
    })())
}

/// Writes a uniform action in the box to `out_action` (`action_len` must be
/// the config's `dims`), whatever the observation (`obs_len` finite
/// floats, any length).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised continuous random
/// agent (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`);
/// `action_len` not the config's `dims`, or `obs_len` above `PTRDIFF_MAX`
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_continuous_init`] (or
/// any memory of at least 8 readable bytes, which is then refused); `obs`
/// NULL or `obs_len` readable floats; `out_action` NULL or `action_len`
/// writable floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_act(
    agent: *mut rlc_random_continuous,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                continuous(agent)?,
                array(obs, obs_len)?,
                array_mut(out_action, action_len)?,
            )
        };
        Ok(a.act(obs, out)?)
    })())
}

/// Writes a uniform action in the box to `out_action`, as
/// [`rlc_random_continuous_act`] does (it draws from the generator too).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised continuous random
/// agent (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`);
/// `action_len` not the config's `dims`, or `obs_len` above `PTRDIFF_MAX`
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_continuous_init`] (or
/// any memory of at least 8 readable bytes, which is then refused); `obs`
/// NULL or `obs_len` readable floats; `out_action` NULL or `action_len`
/// writable floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_act_greedy(
    agent: *mut rlc_random_continuous,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe {
            (
                continuous(agent)?,
                array(obs, obs_len)?,
                array_mut(out_action, action_len)?,
            )
        };
        Ok(a.act_greedy(obs, out)?)
    })())
}

/// Checks and counts a transition: `obs` (`obs_len` floats, any length),
/// the `action` taken (`action_len` floats, each within `[low, high]`), the
/// `reward`, `next_obs` (`next_obs_len` floats), `terminated` and
/// `truncated` (0 or 1; either one counts an episode). Nothing is learned.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised continuous random
/// agent (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`);
/// `action_len` not the config's `dims`, or `obs_len` or `next_obs_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); a NaN or infinite observation,
/// next observation or reward (`RLC_ERR_NON_FINITE`); an action outside
/// `[low, high]`, NaN included (`RLC_ERR_INVALID_ACTION`); `terminated` or
/// `truncated` other than 0 or 1 (`RLC_ERR_INVALID_ARGUMENT`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_continuous_init`] (or
/// any memory of at least 8 readable bytes, which is then refused); `obs`
/// NULL or `obs_len` readable floats; `action` NULL or `action_len`
/// readable floats; `next_obs` NULL or `next_obs_len` readable floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_random_continuous_observe(
    agent: *mut rlc_random_continuous,
    obs: *const f32,
    obs_len: usize,
    action: *const f32,
    action_len: usize,
    reward: f32,
    next_obs: *const f32,
    next_obs_len: usize,
    terminated: u32,
    truncated: u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, action, next_obs) = unsafe {
            (
                continuous(agent)?,
                array(obs, obs_len)?,
                array(action, action_len)?,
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

/// Nothing is ever due: writes 0 to `*out_updates` and `*out_loss`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised continuous random
/// agent (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_continuous_init`] (or
/// any memory of at least 8 readable bytes, which is then refused);
/// `out_updates` and `out_loss` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_train_when_due(
    agent: *mut rlc_random_continuous,
    out_updates: *mut u32,
    out_loss: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, updates_slot, loss_slot) = unsafe {
            (
                continuous(agent)?,
                Out::new(out_updates)?,
                Out::new(out_loss)?,
            )
        };
        let loss = a.train_when_due();
        updates_slot.write(0);
        loss_slot.write(loss.unwrap_or(0.0));
        Ok(())
    })())
}

/// Counts an episode abandoned without a terminated or truncated
/// transition.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised continuous random
/// agent (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_continuous_init`] (or
/// any memory of at least 8 readable bytes, which is then refused).
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_end_episode(
    agent: *mut rlc_random_continuous,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { continuous(agent)? };
        a.end_episode();
        Ok(())
    })())
}

/// Writes the steps and episodes so far (updates: always 0) to
/// `*out_counters`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised continuous random
/// agent (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_random_continuous_init`] (or
/// any memory of at least 8 readable bytes, which is then refused);
/// `out_counters` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_random_continuous_counters(
    agent: *const rlc_random_continuous,
    out_counters: *mut rlc_counters,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (continuous(agent)?, Out::new(out_counters)?) };
        out.write(a.counters().into());
        Ok(())
    })())
}
