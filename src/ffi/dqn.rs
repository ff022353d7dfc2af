//! `rlc_dqn`: a DQN agent (Mnih et al. 2015) in caller memory.
//!
//! The pattern every agent of the C API follows: a `#[repr(C)]` config made
//! of the shared pieces (`rlc_mlp_config`, `rlc_schedule`, `rlc_optimizer`)
//! and the agent's own values; `_config_default`; `_mem_size` (validates,
//! gives bytes and alignment); `_init` into caller memory; the verbs `act`,
//! `act_greedy`, `observe`, `train_when_due`, `end_episode`, `counters`;
//! `_saved_size`/`_save`/`_load` for checkpoints, and `_save_policy` for the
//! acting network alone.

use core::ffi::c_void;

use super::args::{array, array_mut, flag, read, Out};
use super::config::{rlc_counters, rlc_mlp_config, rlc_optimizer, rlc_schedule};
use super::object::{self, tag, Object, RLC_MEM_ALIGN};
use super::{rlc_status, status_of};
use crate::agents::dqn::{Dqn, DqnConfig, TargetUpdate};
use crate::agents::Transition;
use crate::nn::loss::Regression;
use crate::nn::MlpRef;
use crate::persist;
use crate::prioritized::PrioritizedConfig;

/// Target network copied every `target_update_every` updates.
pub const RLC_TARGET_UPDATE_HARD: u32 = 0;
/// Target network averaged with factor `tau` after every update.
pub const RLC_TARGET_UPDATE_POLYAK: u32 = 1;
/// Loss: squared error.
pub const RLC_LOSS_MSE: u32 = 0;
/// Loss: Huber with threshold `huber_delta`.
pub const RLC_LOSS_HUBER: u32 = 1;

/// Hyperparameters of a DQN agent. [`rlc_dqn_config_default`] fills the
/// seed project's CartPole values; every field is validated by
/// [`rlc_dqn_mem_size`] and [`rlc_dqn_init`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_dqn_config {
    /// The Q-network: observation inputs, one linear output per action
    /// (at least 2).
    pub network: rlc_mlp_config,
    /// Transitions the replay holds, > 0.
    pub replay_capacity: u32,
    /// Transitions per update, 1 to `replay_capacity`.
    pub batch_size: u32,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// The optimizer (its learning rate is `learning_rate`).
    pub optimizer: rlc_optimizer,
    /// Learning-rate schedule; values finite and ≥ 0.
    pub learning_rate: rlc_schedule,
    /// ε-greedy exploration schedule; values in `[0, 1]`.
    pub epsilon: rlc_schedule,
    /// Transitions observed before the first update.
    pub learning_starts: u32,
    /// Environment steps between training rounds, > 0.
    pub train_every: u32,
    /// Updates per training round, > 0.
    pub gradient_steps: u32,
    /// `RLC_TARGET_UPDATE_HARD` or `RLC_TARGET_UPDATE_POLYAK`.
    pub target_update: u32,
    /// Updates between hard copies, > 0 (hard updates).
    pub target_update_every: u32,
    /// Polyak factor τ in `(0, 1]` (Polyak updates).
    pub tau: f32,
    /// `RLC_LOSS_MSE` or `RLC_LOSS_HUBER`.
    pub loss: u32,
    /// Huber threshold δ, finite and > 0 (Huber loss).
    pub huber_delta: f32,
    /// Clip the gradient's global norm to this; 0 disables clipping.
    pub max_grad_norm: f32,
    /// 1 for Double DQN (van Hasselt et al. 2016), 0 for plain DQN (any
    /// other value: `RLC_ERR_INVALID_CONFIG`).
    pub double_dqn: u32,
    /// 1 to regress on the seed's blended target `0.1·Q + 0.9·y`, else 0
    /// (any other value: `RLC_ERR_INVALID_CONFIG`).
    pub seed_blended_target: u32,
    // Appended after ABI version 1: a program built against an older
    // header passes a shorter struct (`RLC_ABI_VERSION` says so).
    /// 1 for proportional prioritised replay (Schaul et al. 2016), 0 for
    /// uniform sampling (the default; any other value:
    /// `RLC_ERR_INVALID_CONFIG`); the three fields below are ignored when 0.
    /// [`rlc_dqn_config_default`] fills them with Schaul et al.'s α = 0.6
    /// and β 0.4 → 1 (over 100,000 steps), ε = 10⁻⁶.
    pub prioritized: u32,
    /// Prioritisation exponent α, finite and ≥ 0 (0: uniform).
    pub priority_alpha: f32,
    /// Importance-sampling exponent β; values in `[0, 1]`.
    pub priority_beta: rlc_schedule,
    /// ε added to `|δ|` in a priority `(|δ| + ε)^α`, finite and > 0.
    pub priority_epsilon: f32,
}

fn count(value: usize) -> u32 {
    u32::try_from(value).unwrap_or(u32::MAX)
}

impl rlc_dqn_config {
    fn from_core(c: &DqnConfig) -> Self {
        let (target_update, target_update_every, tau) = match c.target_update {
            TargetUpdate::Hard { every } => (RLC_TARGET_UPDATE_HARD, every, 0.005),
            TargetUpdate::Polyak { tau } => (RLC_TARGET_UPDATE_POLYAK, 1, tau),
        };
        let (loss, huber_delta) = match c.loss {
            Regression::Mse => (RLC_LOSS_MSE, 1.0),
            Regression::Huber { delta } => (RLC_LOSS_HUBER, delta),
        };
        let per = c.prioritized.unwrap_or_default();
        Self {
            network: rlc_mlp_config::from_shape(&c.network),
            replay_capacity: count(c.replay_capacity),
            batch_size: count(c.batch_size),
            gamma: c.gamma,
            optimizer: rlc_optimizer::from_core(&c.optimizer),
            learning_rate: rlc_schedule::from_core(&c.learning_rate, c.learning_rate_clock),
            epsilon: rlc_schedule::from_core(&c.epsilon, c.epsilon_clock),
            learning_starts: u32::try_from(c.learning_starts).unwrap_or(u32::MAX),
            train_every: c.train_every,
            gradient_steps: c.gradient_steps,
            target_update,
            target_update_every,
            tau,
            loss,
            huber_delta,
            max_grad_norm: c.max_grad_norm,
            double_dqn: u32::from(c.double_dqn),
            seed_blended_target: u32::from(c.seed_blended_target),
            prioritized: u32::from(c.prioritized.is_some()),
            priority_alpha: per.alpha,
            priority_beta: rlc_schedule::from_core(&per.beta, per.beta_clock),
            priority_epsilon: per.epsilon,
        }
    }

    /// The core configuration, validated: unknown codes give
    /// `RLC_ERR_UNKNOWN_CODE`, flags other than 0/1 and values out of their
    /// domain `RLC_ERR_INVALID_CONFIG`, bad shapes `RLC_ERR_INVALID_SHAPE`.
    fn to_core(self) -> Result<DqnConfig, rlc_status> {
        let network = self.network.to_shape()?;
        let (learning_rate, learning_rate_clock) = self.learning_rate.to_core()?;
        let (epsilon, epsilon_clock) = self.epsilon.to_core()?;
        let optimizer = self.optimizer.to_core(learning_rate.value(0))?;
        let target_update = match self.target_update {
            RLC_TARGET_UPDATE_HARD => TargetUpdate::Hard {
                every: self.target_update_every,
            },
            RLC_TARGET_UPDATE_POLYAK => TargetUpdate::Polyak { tau: self.tau },
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let loss = match self.loss {
            RLC_LOSS_MSE => Regression::Mse,
            RLC_LOSS_HUBER => Regression::Huber {
                delta: self.huber_delta,
            },
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let config_flag = |v| flag(v).map_err(|_| rlc_status::RLC_ERR_INVALID_CONFIG);
        let prioritized = if config_flag(self.prioritized)? {
            let (beta, beta_clock) = self.priority_beta.to_core()?;
            Some(PrioritizedConfig {
                alpha: self.priority_alpha,
                beta,
                beta_clock,
                epsilon: self.priority_epsilon,
            })
        } else {
            None
        };
        let cfg = DqnConfig {
            network,
            replay_capacity: self.replay_capacity as usize,
            batch_size: self.batch_size as usize,
            gamma: self.gamma,
            optimizer,
            learning_rate,
            learning_rate_clock,
            epsilon,
            epsilon_clock,
            learning_starts: u64::from(self.learning_starts),
            train_every: self.train_every,
            gradient_steps: self.gradient_steps,
            target_update,
            loss,
            max_grad_norm: self.max_grad_norm,
            double_dqn: config_flag(self.double_dqn)?,
            seed_blended_target: config_flag(self.seed_blended_target)?,
            prioritized,
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// A DQN agent living in caller memory (opaque; a pointer to the start of
/// that memory). Not thread-safe: one call at a time per agent; distinct
/// agents are independent (the library has no global state).
// Not `#[repr(C)]`: cbindgen then declares it as an incomplete type.
pub struct rlc_dqn {
    _private: [u8; 0],
}

type DqnObject = Object<Dqn<'static>>;

/// The agent behind a handle.
///
/// # Safety
/// See [`object::get`].
unsafe fn dqn<'a>(handle: *const rlc_dqn) -> Result<&'a mut Dqn<'static>, rlc_status> {
    // Safety: forwarded contract.
    unsafe { object::get(handle.cast_mut().cast::<DqnObject>(), tag::DQN) }
}

/// Fills `*out_config` with the defaults: the seed project's CartPole row
/// (4 → 12 → 24 → 2 ReLU, Adam at 0.002 decayed linearly to 0.00185 over
/// 300 episodes, γ = 0.95, ε from 1 to 0.01 over 300 episodes, batch 32,
/// learning from 32 transitions, target copied every 4 updates, replay of
/// 80,000, MSE).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`).
///
/// # Safety
/// `out_config` must be NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_config_default(out_config: *mut rlc_dqn_config) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let out = unsafe { Out::new(out_config)? };
        out.write(rlc_dqn_config::from_core(&DqnConfig::default()));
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
pub unsafe extern "C" fn rlc_dqn_mem_size(
    config: *const rlc_dqn_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (config, size_slot, align_slot) =
            unsafe { (read(config)?, Out::new(out_size)?, Out::new(out_align)?) };
        let cfg = config.to_core()?;
        let size =
            DqnObject::mem_size(Dqn::mem_len(&cfg)).ok_or(rlc_status::RLC_ERR_INVALID_CONFIG)?;
        size_slot.write(size);
        align_slot.write(RLC_MEM_ALIGN);
        Ok(())
    })())
}

/// Makes an agent of `config` in `mem` (`mem_len` bytes, at least what
/// [`rlc_dqn_mem_size`] said, aligned to `RLC_MEM_ALIGN`): networks drawn
/// from a generator seeded by `seed` (every later random draw comes from it
/// too), target = online, an empty replay. Writes the handle (`mem` itself)
/// to `*out_agent`.
///
/// The caller owns `mem`; it must stay valid and unmoved, and be used for
/// nothing else, while the agent is in use (a `static` array works). After
/// init no call allocates. On failure `*out_agent` is untouched and `mem`
/// holds no agent (calls on it are refused with `RLC_ERR_NOT_INITIALIZED`).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); a config refused as by [`rlc_dqn_mem_size`]
/// (`RLC_ERR_UNKNOWN_CODE`, `RLC_ERR_INVALID_SHAPE`,
/// `RLC_ERR_INVALID_CONFIG`); `mem_len` below what `rlc_dqn_mem_size` says
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `config` must be NULL or valid for reading; `mem` NULL or valid for
/// reads and writes of `mem_len` bytes; `out_agent` NULL or valid for
/// writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_init(
    config: *const rlc_dqn_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_dqn,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        unsafe { object::claim(mem, mem_len)? };
        // Safety: the caller's contract.
        let (config, out) = unsafe { (read(config)?, Out::new(out_agent)?) };
        let cfg = config.to_core()?;
        let build = |arena: &'static mut [f32]| Ok(Dqn::new(cfg, arena, seed)?);
        // Safety: `mem` was checked by `claim`; its validity is the caller's
        // contract.
        let object = unsafe { object::build(mem, mem_len, tag::DQN, Dqn::mem_len(&cfg), build)? };
        out.write(object.cast::<rlc_dqn>());
        Ok(())
    })())
}

/// Writes an ε-greedy action for one observation (`obs_len` floats, the
/// network's input count) to `*out_action`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the network's inputs (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_act(
    agent: *mut rlc_dqn,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe { (dqn(agent)?, array(obs, obs_len)?, Out::new(out_action)?) };
        out.write(a.act(obs)?);
        Ok(())
    })())
}

/// Writes the greedy action (first largest Q-value) for one observation to
/// `*out_action`; draws nothing from the generator.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the network's inputs (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_action` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_act_greedy(
    agent: *mut rlc_dqn,
    obs: *const f32,
    obs_len: usize,
    out_action: *mut u32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) = unsafe { (dqn(agent)?, array(obs, obs_len)?, Out::new(out_action)?) };
        out.write(a.act_greedy(obs)?);
        Ok(())
    })())
}

/// Writes the online network's Q-values for one observation to `out_q`
/// (`q_len` must be the number of actions).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` not
/// the network's inputs or `q_len` not the number of actions
/// (`RLC_ERR_LENGTH`); a NaN or infinite observation
/// (`RLC_ERR_NON_FINITE`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `out_q` NULL or `q_len` writable floats that
/// no other argument overlaps.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_q_values(
    agent: *mut rlc_dqn,
    obs: *const f32,
    obs_len: usize,
    out_q: *mut f32,
    q_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, obs, out) =
            unsafe { (dqn(agent)?, array(obs, obs_len)?, array_mut(out_q, q_len)?) };
        Ok(a.q_values(obs, out)?)
    })())
}

/// Records a transition: `obs` (`obs_len` floats), the `action` taken
/// (below the number of actions), the `reward`, `next_obs` (`next_obs_len`
/// floats), `terminated` (1 if `next_obs` is terminal: no bootstrap) and
/// `truncated` (1 if a time limit cut the episode: the bootstrap is kept).
/// Either flag ends the episode. A refused transition changes nothing.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `obs_len` or
/// `next_obs_len` not the network's inputs (`RLC_ERR_LENGTH`); a NaN or
/// infinite observation, next observation or reward (`RLC_ERR_NON_FINITE`);
/// an action not below the number of actions (`RLC_ERR_INVALID_ACTION`);
/// `terminated` or `truncated` other than 0 or 1
/// (`RLC_ERR_INVALID_ARGUMENT`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `obs` NULL or
/// `obs_len` readable floats; `next_obs` NULL or `next_obs_len` readable
/// floats.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // one per field of a transition
pub unsafe extern "C" fn rlc_dqn_observe(
    agent: *mut rlc_dqn,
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
                dqn(agent)?,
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

/// Runs the updates the schedule calls for now; writes how many ran to
/// `*out_updates` and their mean loss to `*out_loss` (0 when none ran). An
/// update whose loss, gradient, or any weight, optimizer moment or target
/// value it would write is not finite is refused with `RLC_ERR_DIVERGED`:
/// the agent is then exactly as before that update (networks, optimizer,
/// counters, generator, replay and its priorities; it stays due), the
/// updates before it in this call stay applied, and the outputs are
/// untouched.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); an update that
/// would write a value that is not finite (`RLC_ERR_DIVERGED`, as above).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_updates` and
/// `out_loss` NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_train_when_due(
    agent: *mut rlc_dqn,
    out_updates: *mut u32,
    out_loss: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, updates_slot, loss_slot) =
            unsafe { (dqn(agent)?, Out::new(out_updates)?, Out::new(out_loss)?) };
        let before = a.counters().updates;
        let loss = a.train_when_due()?;
        let ran = a.counters().updates.saturating_sub(before);
        updates_slot.write(u32::try_from(ran).unwrap_or(u32::MAX));
        loss_slot.write(loss.unwrap_or(0.0));
        Ok(())
    })())
}

/// Ends an episode that was abandoned without a terminated or truncated
/// transition (a reset from outside); the episode counter and per-episode
/// schedules advance.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused).
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_end_episode(agent: *mut rlc_dqn) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let a = unsafe { dqn(agent)? };
        a.end_episode();
        Ok(())
    })())
}

/// Writes the steps, episodes and updates so far to `*out_counters`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_counters` NULL
/// or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_counters(
    agent: *const rlc_dqn,
    out_counters: *mut rlc_counters,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (dqn(agent)?, Out::new(out_counters)?) };
        out.write(a.counters().into());
        Ok(())
    })())
}

/// Writes the exploration rate ε now to `*out_epsilon`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_epsilon` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_epsilon(
    agent: *const rlc_dqn,
    out_epsilon: *mut f32,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (dqn(agent)?, Out::new(out_epsilon)?) };
        out.write(a.epsilon());
        Ok(())
    })())
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_config` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_config_of(
    agent: *const rlc_dqn,
    out_config: *mut rlc_dqn_config,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (dqn(agent)?, Out::new(out_config)?) };
        out.write(rlc_dqn_config::from_core(a.config()));
        Ok(())
    })())
}

/// Writes the bytes of a checkpoint now ([`rlc_dqn_save`]) to `*out_size`.
/// It grows with the replay until the replay is full.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_saved_size(
    agent: *const rlc_dqn,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (dqn(agent)?, Out::new(out_size)?) };
        out.write(a.saved_len()?);
        Ok(())
    })())
}

/// Saves a checkpoint (networks, optimizer, counters, generator, replay:
/// everything an exact resumption needs; not the hyperparameters) to `out`
/// (`out_len` bytes, at least [`rlc_dqn_saved_size`]); writes the bytes
/// used to `*out_written`. `out` is untouched on failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below [`rlc_dqn_saved_size`]
/// (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_save(
    agent: *const rlc_dqn,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out, written) = unsafe {
            (
                dqn(agent)?,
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
/// network, optimizer kind, replay capacity and prioritised replay or not.
/// The agent is unchanged on failure; on success it continues exactly as
/// the saved agent would have (given the same configuration).
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `bytes_len`
/// above `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); bytes that are truncated,
/// damaged or malformed (`RLC_ERR_CORRUPT`), of another format version
/// (`RLC_ERR_VERSION`) or that hold a NaN or infinity
/// (`RLC_ERR_NON_FINITE`); a checkpoint of another network, optimizer kind
/// or replay capacity, or with priorities into an agent without prioritised
/// replay or the other way round (`RLC_ERR_SHAPE_MISMATCH`); a policy or
/// another agent's checkpoint (`RLC_ERR_WRONG_KIND`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `bytes` NULL or
/// `bytes_len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_load(
    agent: *mut rlc_dqn,
    bytes: *const u8,
    bytes_len: usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, bytes) = unsafe { (dqn(agent)?, array(bytes, bytes_len)?) };
        Ok(a.load(bytes)?)
    })())
}

/// Writes the bytes of the online network saved as a policy
/// ([`rlc_dqn_save_policy`]) to `*out_size`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out_size` NULL or
/// valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_policy_saved_size(
    agent: *const rlc_dqn,
    out_size: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (dqn(agent)?, Out::new(out_size)?) };
        out.write(persist::policy_saved_len(&a.config().network));
        Ok(())
    })())
}

/// Saves the online network alone as a policy (architecture and weights,
/// the kind `RLC_SAVED_POLICY`; loadable by `rlc_mlp_load` on any target)
/// to `out` (`out_len` bytes, at least [`rlc_dqn_policy_saved_size`]);
/// writes the bytes used to `*out_written`. `rlc_mlp_act` on the loaded
/// network gives [`rlc_dqn_act_greedy`]'s action. `out` is untouched on
/// failure.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised DQN agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`); `out_len` above
/// `PTRDIFF_MAX` (`RLC_ERR_LENGTH`); `out_len` below
/// [`rlc_dqn_policy_saved_size`] (`RLC_ERR_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `agent` must be NULL or a handle from [`rlc_dqn_init`] (or any memory of
/// at least 8 readable bytes, which is then refused); `out` NULL or
/// `out_len` writable bytes that no other argument overlaps; `out_written`
/// NULL or valid for writing.
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_save_policy(
    agent: *const rlc_dqn,
    out: *mut u8,
    out_len: usize,
    out_written: *mut usize,
) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out, written) = unsafe {
            (
                dqn(agent)?,
                array_mut(out, out_len)?,
                Out::new(out_written)?,
            )
        };
        let network = &a.config().network;
        if out.len() < persist::policy_saved_len(network) {
            return Err(rlc_status::RLC_ERR_BUFFER_TOO_SMALL);
        }
        written.write(persist::save_policy(
            MlpRef::new(network, a.params())?,
            out,
        )?);
        Ok(())
    })())
}
