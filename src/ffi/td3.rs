//! `rlc_td3_*`: Twin Delayed DDPG (Fujimoto et al. 2018, Algorithm 1) in
//! caller memory, following `rlc_ddpg_*`'s pattern: two critics whose minimum
//! forms the target, actor and target updates every `policy_delay` critic
//! updates, and clipped noise on the target action.

use core::ffi::c_void;

use super::agent::{rlc_agent, Kind};

use super::actor_critic::{
    count, learning_rates, rlc_action_bounds, rlc_critic_config, rlc_exploration,
};
use super::config::{rlc_mlp_config, rlc_optimizer, rlc_schedule};
use super::ddpg::{loss_from_core, loss_to_core};
use super::object::tag;
use super::rlc_status;
use crate::agents::td3::{Td3, Td3Config};

/// Hyperparameters of a TD3 agent. [`rlc_td3_config_default`] fills the
/// core's `Td3Config::default()`; every field is validated by
/// [`rlc_td3_mem_size`] and [`rlc_td3_init`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_td3_config {
    /// The actor `μ(s)`: observation inputs, one `RLC_ACTIVATION_TANH`
    /// output per action dimension (in `[−1, 1]`, mapped onto the bounds).
    pub actor: rlc_mlp_config,
    /// The shape of each of the two critics `Q₁, Q₂(s, a)`: its state
    /// inputs the observation length, its action inputs the action
    /// dimensions.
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
    /// The optimizer of every network (its learning rates are the
    /// schedules below).
    pub optimizer: rlc_optimizer,
    /// The actor's learning rate; values finite and ≥ 0.
    pub actor_learning_rate: rlc_schedule,
    /// The critics' learning rate; values finite and ≥ 0, the same clock as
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
    /// Critic updates per training round, > 0.
    pub gradient_steps: u32,
    /// The actor and every target are updated every `policy_delay` critic
    /// updates (Fujimoto et al.'s d), > 0.
    pub policy_delay: u32,
    /// Standard deviation σ̃ of the noise on the target action, in units of
    /// the half-range; finite and ≥ 0.
    pub target_noise: f32,
    /// The target noise is clipped to `[−c, c]`; finite and ≥ 0.
    pub target_noise_clip: f32,
    /// Each critic's loss: `RLC_LOSS_MSE` or `RLC_LOSS_HUBER`.
    pub loss: u32,
    /// Huber threshold δ, finite and > 0 (Huber loss).
    pub huber_delta: f32,
    /// Clip each network's gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
}

impl rlc_td3_config {
    fn from_core(c: &Td3Config) -> Self {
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
            policy_delay: c.policy_delay,
            target_noise: c.target_noise,
            target_noise_clip: c.target_noise_clip,
            loss,
            huber_delta,
            max_grad_norm: c.max_grad_norm,
        }
    }

    /// The core configuration, validated: unknown codes give
    /// `RLC_ERR_UNKNOWN_CODE`, bad network shapes `RLC_ERR_INVALID_SHAPE`,
    /// values out of their domain (and shapes that do not fit together)
    /// `RLC_ERR_INVALID_CONFIG`.
    fn to_core(self) -> Result<Td3Config, rlc_status> {
        let ([actor_learning_rate, critic_learning_rate], learning_rate_clock) =
            learning_rates([self.actor_learning_rate, self.critic_learning_rate])?;
        let cfg = Td3Config {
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
            policy_delay: self.policy_delay,
            target_noise: self.target_noise,
            target_noise_clip: self.target_noise_clip,
            loss: loss_to_core(self.loss, self.huber_delta)?,
            max_grad_norm: self.max_grad_norm,
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// The kind's tag and configuration conversions.
const TD3: Kind<Td3<'static>, rlc_td3_config> = Kind {
    tag: tag::TD3,
    to_core: rlc_td3_config::to_core,
    from_core: rlc_td3_config::from_core,
};

/// Fills `*out_config` with the defaults, the core's `Td3Config::default()`:
/// RL-Zoo's Pendulum preset (3 observations, one torque in `[−2, 2]`; actor
/// and concatenated critics 400 → 300 ReLU; Adam at 10⁻³ for all; γ = 0.98,
/// τ = 0.005, batch 256, replay 200,000; the first 10,000 steps uniform
/// random actions and no learning, then one update per step; Gaussian
/// noise 0.1; policy delay 2, target noise 0.2 clipped at 0.5; MSE). Its
/// replay needs about 7 MB; RLtools' smaller Pendulum configuration
/// (64-64, batch 100, replay 10,000) is what the tests train.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_td3_config_default(out_config: *mut rlc_td3_config) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { TD3.config_default(out_config) }
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// TD3 agent needs (see [`rlc_agent`] for this and the statuses).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_td3_mem_size(
    config: *const rlc_td3_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { TD3.mem_size(config, out_size, out_align) }
}

/// Makes a TD3 agent of `config` in `mem` (see [`rlc_agent`]): the actor
/// and both critics drawn from the generator seeded by `seed`, targets
/// equal to them, an empty replay.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`,
/// `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_td3_init(
    config: *const rlc_td3_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { TD3.init(config, seed, mem, mem_len, out_agent) }
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_NOT_INITIALIZED`
/// (not a TD3 agent), `RLC_ERR_MOVED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_td3_config_of(
    agent: *const rlc_agent,
    out_config: *mut rlc_td3_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { TD3.config_of(agent, out_config) }
}
