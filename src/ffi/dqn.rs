//! `rlc_dqn_*`: a DQN agent (Mnih et al. 2015) in caller memory.
//!
//! The pattern every agent of the C API follows: a `#[repr(C)]` config made
//! of the shared pieces (`rlc_mlp_config`, `rlc_schedule`, `rlc_optimizer`)
//! and the agent's own values; `_config_default`; `_mem_size` (validates,
//! gives bytes and alignment); `_init` into caller memory; the verbs `act`,
//! `act_greedy`, `observe`, `train_when_due`, `end_episode`, `counters`;
//! `_saved_size`/`_save`/`_load` for checkpoints, and `_save_policy` for the
//! acting network alone.

use core::ffi::c_void;

use super::agent::{rlc_agent, Kind};

use super::args::flag;
use super::config::{rlc_mlp_config, rlc_optimizer, rlc_schedule};
use super::object::tag;
use super::rlc_status;
use crate::agents::dqn::{Dqn, DqnConfig, TargetUpdate};
use crate::nn::loss::Regression;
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

/// The kind's tag and configuration conversions.
const DQN: Kind<Dqn<'static>, rlc_dqn_config> = Kind {
    tag: tag::DQN,
    to_core: rlc_dqn_config::to_core,
    from_core: rlc_dqn_config::from_core,
};

/// Fills `*out_config` with the defaults: the seed project's CartPole row
/// (4 → 12 → 24 → 2 ReLU, Adam at 0.002 decayed linearly to 0.00185 over
/// 300 episodes, γ = 0.95, ε from 1 to 0.01 over 300 episodes, batch 32,
/// learning from 32 transitions, target copied every 4 updates, replay of
/// 80,000, MSE).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_config_default(out_config: *mut rlc_dqn_config) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DQN.config_default(out_config) }
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// DQN agent needs (see [`rlc_agent`] for this and the statuses).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_mem_size(
    config: *const rlc_dqn_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DQN.mem_size(config, out_size, out_align) }
}

/// Makes a DQN agent of `config` in `mem` (see [`rlc_agent`]): networks
/// drawn from the generator seeded by `seed`, target = online, an empty
/// replay.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`,
/// `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_init(
    config: *const rlc_dqn_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DQN.init(config, seed, mem, mem_len, out_agent) }
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_NOT_INITIALIZED`
/// (not a DQN agent), `RLC_ERR_MOVED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_dqn_config_of(
    agent: *const rlc_agent,
    out_config: *mut rlc_dqn_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { DQN.config_of(agent, out_config) }
}
