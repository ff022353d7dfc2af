//! `rlc_ddpg`: Deep Deterministic Policy Gradient (Lillicrap et al. 2015,
//! Algorithm 1) in caller memory, following `rlc_dqn`'s pattern with
//! continuous actions (`float` arrays in environment units).

use core::ffi::c_void;

use super::actor_critic::{
    self as ac, count, learning_rates, rlc_action_bounds, rlc_critic_config, rlc_exploration,
};
use super::args::{read, Out};
use super::config::{rlc_counters, rlc_mlp_config, rlc_optimizer, rlc_schedule};
use super::dqn::{RLC_LOSS_HUBER, RLC_LOSS_MSE};
use super::object::{self, tag, Object, RLC_MEM_ALIGN};
use super::{rlc_status, status_of};
use crate::agents::ddpg::{Ddpg, DdpgConfig};
use crate::nn::loss::Regression;

/// Hyperparameters of a DDPG agent. [`rlc_ddpg_config_default`] fills the
/// core's `DdpgConfig::default()`; every field is validated by
/// [`rlc_ddpg_mem_size`] and [`rlc_ddpg_init`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_ddpg_config {
    /// The actor `μ(s)`: observation inputs, one `RLC_ACTIVATION_TANH`
    /// output per action dimension (in `[−1, 1]`, mapped onto the bounds).
    pub actor: rlc_mlp_config,
    /// The critic `Q(s, a)`: its state inputs the observation length, its
    /// action inputs the action dimensions.
    pub critic: rlc_critic_config,
    /// The action space.
    pub action_bounds: rlc_action_bounds,
    /// Transitions the replay holds, > 0.
    pub replay_capacity: u32,
    /// Transitions per update, 1 to `replay_capacity`.
    pub batch_size: u32,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// Soft target update rate τ in `(0, 1]`.
    pub tau: f32,
    /// The optimizer of both networks (its learning rates are the
    /// schedules below).
    pub optimizer: rlc_optimizer,
    /// The actor's learning rate; values finite and ≥ 0.
    pub actor_learning_rate: rlc_schedule,
    /// The critic's learning rate; values finite and ≥ 0, the same clock as
    /// `actor_learning_rate`.
    pub critic_learning_rate: rlc_schedule,
    /// Exploration noise of [`rlc_ddpg_act`].
    pub exploration: rlc_exploration,
    /// Transitions observed before the first update.
    pub learning_starts: u32,
    /// Steps at the start whose actions are drawn uniformly from the bounds.
    pub random_steps: u32,
    /// Environment steps between training rounds, > 0.
    pub train_every: u32,
    /// Updates per training round, > 0.
    pub gradient_steps: u32,
    /// The critic's loss: `RLC_LOSS_MSE` or `RLC_LOSS_HUBER`.
    pub loss: u32,
    /// Huber threshold δ, finite and > 0 (Huber loss).
    pub huber_delta: f32,
    /// Clip each network's gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
}

/// The C codes of a regression loss.
pub(crate) fn loss_from_core(loss: Regression) -> (u32, f32) {
    match loss {
        Regression::Mse => (RLC_LOSS_MSE, 1.0),
        Regression::Huber { delta } => (RLC_LOSS_HUBER, delta),
    }
}

/// The regression loss of C codes.
pub(crate) fn loss_to_core(loss: u32, huber_delta: f32) -> Result<Regression, rlc_status> {
    match loss {
        RLC_LOSS_MSE => Ok(Regression::Mse),
        RLC_LOSS_HUBER => Ok(Regression::Huber { delta: huber_delta }),
        _ => Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
    }
}

impl rlc_ddpg_config {
    fn from_core(c: &DdpgConfig) -> Self {
        let (loss, huber_delta) = loss_from_core(c.loss);
        Self {
            actor: rlc_mlp_config::from_shape(&c.actor),
            critic: rlc_critic_config::from_core(&c.critic),
            action_bounds: rlc_action_bounds::from_core(&c.action_bounds),
            replay_capacity: count(c.replay_capacity),
            batch_size: count(c.batch_size),
            gamma: c.gamma,
            tau: c.tau,
            optimizer: rlc_optimizer::from_core(&c.optimizer),
            actor_learning_rate: rlc_schedule::from_core(
                &c.actor_learning_rate,
                c.learning_rate_clock,
            ),
            critic_learning_rate: rlc_schedule::from_core(
                &c.critic_learning_rate,
                c.learning_rate_clock,
            ),
            exploration: rlc_exploration::from_core(&c.exploration),
            learning_starts: count(c.learning_starts),
            random_steps: count(c.random_steps),
            train_every: c.train_every,
            gradient_steps: c.gradient_steps,
            loss,
            huber_delta,
            max_grad_norm: c.max_grad_norm,
        }
    }

    /// The core configuration, validated: unknown codes give
    /// `RLC_ERR_UNKNOWN_CODE`, bad network shapes `RLC_ERR_INVALID_SHAPE`,
    /// values out of their domain (and shapes that do not fit together)
    /// `RLC_ERR_INVALID_CONFIG`.
    fn to_core(self) -> Result<DdpgConfig, rlc_status> {
        let ([actor_learning_rate, critic_learning_rate], learning_rate_clock) =
            learning_rates([self.actor_learning_rate, self.critic_learning_rate])?;
        let cfg = DdpgConfig {
            actor: self.actor.to_shape()?,
            critic: self.critic.to_core()?,
            action_bounds: self.action_bounds.to_core()?,
            replay_capacity: self.replay_capacity as usize,
            batch_size: self.batch_size as usize,
            gamma: self.gamma,
            tau: self.tau,
            optimizer: self.optimizer.to_core(actor_learning_rate.value(0))?,
            actor_learning_rate,
            critic_learning_rate,
            learning_rate_clock,
            exploration: self.exploration.to_core()?,
            learning_starts: u64::from(self.learning_starts),
            random_steps: u64::from(self.random_steps),
            train_every: self.train_every,
            gradient_steps: self.gradient_steps,
            loss: loss_to_core(self.loss, self.huber_delta)?,
            max_grad_norm: self.max_grad_norm,
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// A DDPG agent living in caller memory (opaque; a pointer to the start of
/// that memory). Not thread-safe: one call at a time per agent; distinct
/// agents are independent.
// Not `#[repr(C)]`: cbindgen then declares it as an incomplete type.
pub struct rlc_ddpg {
    _private: [u8; 0],
}

type DdpgObject = Object<Ddpg<'static>>;

/// The agent behind a handle.
///
/// # Safety
/// See [`object::get`].
unsafe fn ddpg<'a>(handle: *const rlc_ddpg) -> Result<&'a mut Ddpg<'static>, rlc_status> {
    // Safety: forwarded contract.
    unsafe { object::get(handle.cast_mut().cast::<DdpgObject>(), tag::DDPG) }
}

/// Fills `*out_config` with the defaults, the core's `DdpgConfig::default()`:
/// the seed project's Table III Pendulum row (3 observations, one torque in
/// `[−2, 2]`; actor 3 → 256 → 256 → 1 tanh; branched critic with a state
/// branch 16 → 32, an action branch 32 and a trunk 256 → 256 → 1; output
/// layers drawn from ±3·10⁻³; Adam, actor α = 10⁻⁴, critic α = 10⁻³, both
/// × 0.99995 per episode; γ = 0.99, τ = 0.001, batch 64, replay 10⁶;
/// learning from 65 transitions, one update per step; unit Gaussian noise
/// gated by ε from 1, × 0.993 per episode, floor 0.01; MSE). Its replay
/// needs about 36 MB; the tests use 64-64 networks and a replay of 10,000.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_config_default(out_config: *mut rlc_ddpg_config) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        out.write(rlc_ddpg_config::from_core(&DdpgConfig::default()));
        Ok(())
    })())
}

/// Validates `config` and writes the bytes (`*out_size`) and alignment
/// (`*out_align`, always `RLC_MEM_ALIGN`) of the memory an agent needs.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config with an unknown code
/// (`RLC_ERR_UNKNOWN_CODE`), a network that cannot be built
/// (`RLC_ERR_INVALID_SHAPE`), or a value out of its domain, a flag other
/// than 0 or 1, networks that do not fit the agent or a memory larger than
/// the address space (`RLC_ERR_INVALID_CONFIG`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `out_size` and `out_align`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_mem_size(
    config: *const rlc_ddpg_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (config, size_slot, align_slot) =
            unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
        let cfg = config.to_core()?;
        let size =
            DdpgObject::mem_size(Ddpg::mem_len(&cfg)).ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
        size_slot.write(size);
        align_slot.write(RLC_MEM_ALIGN);
        Ok(())
    })())
}

/// Makes an agent of `config` in `mem` (`mem_len` bytes, at least what
/// [`rlc_ddpg_mem_size`] said, aligned to `RLC_MEM_ALIGN`): actor and
/// critic drawn from a generator seeded by `seed` (every later random draw
/// comes from it too), targets equal to them, an empty replay. Writes the
/// handle (`mem` itself) to `*out_agent`. The caller owns `mem`; it must
/// stay valid and unmoved, and be used for nothing else, while the agent is
/// in use. After init no call allocates. On failure `*out_agent` is
/// untouched and `mem` holds no agent (calls on it are refused with
/// `RLC_ERR_NOT_INITIALIZED`).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config refused as by [`rlc_ddpg_mem_size`]
/// (`RLC_ERR_UNKNOWN_CODE`, `RLC_ERR_INVALID_SHAPE`,
/// `RLC_ERR_INVALID_CONFIG`); `mem_len` below what `rlc_ddpg_mem_size` says
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `mem` NULL or valid for
/// reads and writes of `mem_len` bytes; `out_agent` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_init(
    config: *const rlc_ddpg_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_ddpg,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        unsafe { object::claim(mem, mem_len)? };
        // Safety: the caller's contract.
        let (config, out) = unsafe { (read(config)?, Out::new(out_agent)?) };
        let cfg = config.to_core()?;
        let build = |arena: &'static mut [f32]| Ok(Ddpg::new(cfg, arena, seed)?);
        // Safety: `mem` was checked by `claim`; its validity is the caller's
        // contract.
        let object = unsafe { object::build(mem, mem_len, tag::DDPG, Ddpg::mem_len(&cfg), build)? };
        out.write(object.cast::<rlc_ddpg>());
        Ok(())
    })())
}

/// Writes an exploratory action for one observation (`obs_len` floats, the
/// actor's inputs) to `out_action` (`action_len` floats, the bounds'
/// `dims`): uniform in the bounds during the first `random_steps` steps,
/// else `μ(s)` plus the exploration noise, within the bounds.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the actor's inputs or `action_len` not the bounds' `dims`
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); an actor output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or `action_len` writable
/// floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_act(
    agent: *mut rlc_ddpg,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { ddpg(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::act(a, false, obs, obs_len, out_action, action_len) }
    })())
}

/// Writes the greedy action `μ(s)`, mapped onto the bounds, to `out_action`;
/// draws nothing from the generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the actor's inputs or `action_len` not the bounds' `dims`
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`); an actor output that is not finite
/// (`RLC_ERR_DIVERGED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or `action_len` writable
/// floats that no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_act_greedy(
    agent: *mut rlc_ddpg,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut f32,
    action_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { ddpg(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::act(a, true, obs, obs_len, out_action, action_len) }
    })())
}

/// Records a transition: `obs` (`obs_len` floats), the `action` taken
/// (`action_len` floats, each within its bounds), the `reward`, `next_obs`
/// (`next_obs_len` floats), `terminated` (1 if `next_obs` is terminal: no
/// bootstrap) and `truncated` (1 if a time limit cut the episode: the
/// bootstrap is kept). Either flag ends the episode (and restarts the noise
/// process). A refused transition changes nothing.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` or
/// `next_obs_len` not the actor's inputs or `action_len` not the bounds'
/// `dims` (`RLC_ERR_LENGTH`); a NaN or infinite observation, next
/// observation, reward or action (`RLC_ERR_NON_FINITE`); an action outside
/// the bounds (`RLC_ERR_INVALID_ACTION`); `terminated` or `truncated` other
/// than 0 or 1 (`RLC_ERR_INVALID_ARGUMENT`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `action` NULL or `action_len` readable
/// floats; `next_obs` NULL or `next_obs_len` readable floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_ddpg_observe(
    agent: *mut rlc_ddpg,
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
        let a = unsafe { ddpg(agent)? };
        // Safety: the caller's contract.
        unsafe {
            ac::observe(
                a,
                obs,
                obs_len,
                action,
                action_len,
                reward,
                next_obs,
                next_obs_len,
                terminated,
                truncated,
            )
        }
    })())
}

/// Runs the updates the schedule calls for now (each: the critic, then the
/// actor through the updated critic, then both targets by τ); writes how
/// many ran to `*out_updates` and their mean critic loss to `*out_loss` (0
/// when none ran). On `RLC_ERR_DIVERGED` no non-finite value has entered a
/// network, target or optimizer state, and the outputs are untouched.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an update that
/// would write a value that is not finite (`RLC_ERR_DIVERGED`, as above).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_updates` and
/// `out_loss` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_train_when_due(
    agent: *mut rlc_ddpg,
    out_updates: *mut u32,
    out_loss: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { ddpg(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::train_when_due(a, out_updates, out_loss) }
    })())
}

/// Ends an episode abandoned without a terminated or truncated transition:
/// the episode counter and per-episode schedules advance, the noise
/// process restarts.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused).
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_end_episode(agent: *mut rlc_ddpg) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { ddpg(agent)? };
        a.end_episode();
        Ok(())
    })())
}

/// Writes the steps, episodes and updates so far to `*out_counters`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_counters`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_counters(
    agent: *const rlc_ddpg,
    out_counters: *mut rlc_counters,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (ddpg(agent)?, Out::new(out_counters)?) };
        out.write(a.counters().into());
        Ok(())
    })())
}

/// Writes the exploration rate ε now to `*out_epsilon`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_epsilon` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_epsilon(
    agent: *const rlc_ddpg,
    out_epsilon: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (ddpg(agent)?, Out::new(out_epsilon)?) };
        out.write(a.epsilon());
        Ok(())
    })())
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_config` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_config_of(
    agent: *const rlc_ddpg,
    out_config: *mut rlc_ddpg_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (ddpg(agent)?, Out::new(out_config)?) };
        out.write(rlc_ddpg_config::from_core(a.config()));
        Ok(())
    })())
}

/// Writes the bytes of the actor saved as a policy
/// ([`rlc_ddpg_save_policy`]) to `*out_size`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_policy_saved_size(
    agent: *const rlc_ddpg,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (ddpg(agent)?, Out::new(out_size)?) };
        out.write(ac::policy_saved_len(a));
        Ok(())
    })())
}

/// Saves the actor alone as a policy (loadable by `rlc_mlp_load` on any
/// target) to `out` (`out_len` bytes, at least
/// [`rlc_ddpg_policy_saved_size`]); writes the bytes used to
/// `*out_written`. `rlc_mlp_predict` on it gives the actor's outputs
/// `u[i]` in `[−1, 1]`; the action is
/// `low[i] + (u[i] + 1)·(high[i] − low[i])/2`, what [`rlc_ddpg_act_greedy`]
/// returns. `out` is untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below
/// [`rlc_ddpg_policy_saved_size`] (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_save_policy(
    agent: *const rlc_ddpg,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { ddpg(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::save_policy(a, out, out_len, out_written) }
    })())
}

/// Writes the bytes of a checkpoint now ([`rlc_ddpg_save`]) to `*out_size`.
/// It grows with the replay until the replay is full.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_saved_size(
    agent: *const rlc_ddpg,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (ddpg(agent)?, Out::new(out_size)?) };
        out.write(a.saved_len()?);
        Ok(())
    })())
}

/// Saves a checkpoint (actor, critic, both targets, both optimizers,
/// counters, generator, noise state, replay: everything an exact resumption
/// needs; not the hyperparameters) to `out` (`out_len` bytes, at least
/// [`rlc_ddpg_saved_size`]); writes the bytes used to `*out_written`. It
/// also loads as a policy (`rlc_mlp_load`: the actor). `out` is untouched
/// on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below
/// [`rlc_ddpg_saved_size`] (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_save(
    agent: *const rlc_ddpg,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { ddpg(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::save(a, out, out_len, out_written) }
    })())
}

/// Restores a checkpoint from `bytes` (`bytes_len` bytes, possibly more
/// than the checkpoint) into an agent whose configuration has the saved
/// actor and critic shapes, optimizer kind and replay capacity. The agent
/// is unchanged on failure; on success it continues exactly as the saved
/// agent would have (given the same configuration).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DDPG agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `bytes_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); bytes that are truncated,
/// damaged or malformed (`RLC_ERR_CORRUPT`), of another format version
/// (`RLC_ERR_VERSION`) or that hold a NaN or infinity
/// (`RLC_ERR_NON_FINITE`); a checkpoint of other actor or critic shapes,
/// optimizer kind or replay capacity (`RLC_ERR_SHAPE_MISMATCH`); a policy
/// or another agent's checkpoint (`RLC_ERR_WRONG_KIND`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_ddpg_init`] (or any memory
/// of at least 8 readable bytes, which is then refused); `bytes` NULL or
/// `bytes_len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_load(
    agent: *mut rlc_ddpg,
    bytes: *const u8,
    bytes_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { ddpg(agent)? };
        // Safety: the caller's contract.
        unsafe { ac::load(a, bytes, bytes_len) }
    })())
}
