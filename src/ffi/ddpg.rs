//! `rlc_ddpg_*`: Deep Deterministic Policy Gradient (Lillicrap et al. 2015,
//! Algorithm 1) in caller memory, following `rlc_dqn_*`'s pattern with
//! continuous actions (`float` arrays in environment units).

use core::ffi::c_void;

use super::agent::{rlc_agent, Kind};

use super::actor_critic::{
    count, learning_rates, rlc_action_bounds, rlc_critic_config, rlc_exploration,
};
use super::config::{rlc_mlp_config, rlc_optimizer, rlc_schedule};
use super::dqn::{RLC_LOSS_HUBER, RLC_LOSS_MSE};
use super::object::tag;
use super::rlc_status;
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
    /// Exploration noise of `rlc_agent_act_continuous`.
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

/// The kind's tag and configuration conversions.
const DDPG: Kind<Ddpg<'static>, rlc_ddpg_config> = Kind {
    tag: tag::DDPG,
    to_core: rlc_ddpg_config::to_core,
    from_core: rlc_ddpg_config::from_core,
};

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
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_config_default(out_config: *mut rlc_ddpg_config) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DDPG.config_default(out_config) }
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// DDPG agent needs (see [`rlc_agent`] for this and the statuses).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_mem_size(
    config: *const rlc_ddpg_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DDPG.mem_size(config, out_size, out_align) }
}

/// Makes a DDPG agent of `config` in `mem` (see [`rlc_agent`]): actor and
/// critic drawn from the generator seeded by `seed`, targets equal to them,
/// an empty replay.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`,
/// `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_init(
    config: *const rlc_ddpg_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DDPG.init(config, seed, mem, mem_len, out_agent) }
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_NOT_INITIALIZED`
/// (not a DDPG agent), `RLC_ERR_MOVED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ddpg_config_of(
    agent: *const rlc_agent,
    out_config: *mut rlc_ddpg_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DDPG.config_of(agent, out_config) }
}
