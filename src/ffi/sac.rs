//! `rlc_sac_*`: Soft Actor-Critic (Haarnoja et al. 2018a, in the form of
//! Haarnoja et al. 2018b: two critics and their soft targets, the entropy
//! coefficient fixed or tuned automatically) in caller memory, following
//! `rlc_ddpg_*`'s pattern. The policy is a tanh-squashed Gaussian: its
//! network outputs the means and then the log standard deviations.

use core::ffi::c_void;

use super::agent::{rlc_agent, Kind};

use super::actor_critic::{count, learning_rates, rlc_action_bounds, rlc_critic_config};
use super::args::{flag, Out};
use super::config::{rlc_mlp_config, rlc_optimizer, rlc_schedule};
use super::object::tag;
use super::{rlc_status, status_of};
use crate::agents::sac::{EntropyCoefficient, Sac, SacConfig};

/// The entropy coefficient α is constant, `alpha`.
pub const RLC_ENTROPY_FIXED: u32 = 0;
/// α is learned (by gradient steps on `ln α`, from `alpha`) to hold the
/// policy's entropy at a target (Haarnoja et al. 2018b, eq. 18).
pub const RLC_ENTROPY_AUTO: u32 = 1;

/// Hyperparameters of a SAC agent. [`rlc_sac_config_default`] fills the
/// core's `SacConfig::default()`; every field is validated by
/// [`rlc_sac_mem_size`] and [`rlc_sac_init`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_sac_config {
    /// The policy network: observation inputs, `2·dims` outputs with
    /// `RLC_ACTIVATION_LINEAR`: the means of the Gaussian before squashing,
    /// then the log standard deviations (clamped to `[−20, 2]`).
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
    /// The optimizer of the networks and of `ln α` (its learning rates are
    /// the schedules below).
    pub optimizer: rlc_optimizer,
    /// The policy's learning rate; values finite and ≥ 0.
    pub actor_learning_rate: rlc_schedule,
    /// The critics' learning rate; values finite and ≥ 0, the same clock as
    /// `actor_learning_rate`.
    pub critic_learning_rate: rlc_schedule,
    /// The learning rate of `ln α` (`RLC_ENTROPY_AUTO`); values finite and
    /// ≥ 0, the same clock as `actor_learning_rate`.
    pub alpha_learning_rate: rlc_schedule,
    /// `RLC_ENTROPY_FIXED` or `RLC_ENTROPY_AUTO`.
    pub entropy: u32,
    /// Fixed: α, finite and ≥ 0. Auto: α at the start, finite and > 0.
    pub alpha: f32,
    /// Auto: 1 for the target entropy `−dims` (Haarnoja et al. 2018b, §5),
    /// 0 for `target_entropy` (any other value: `RLC_ERR_INVALID_CONFIG`).
    /// Ignored when fixed.
    pub auto_target_entropy: u32,
    /// Auto, with `auto_target_entropy` 0: the entropy target H̄, finite.
    pub target_entropy: f32,
    /// Transitions observed before the first update.
    pub learning_starts: u32,
    /// Steps at the start whose actions are drawn uniformly from the bounds.
    pub random_steps: u32,
    /// Environment steps between training rounds, > 0.
    pub train_every: u32,
    /// Updates per training round, > 0.
    pub gradient_steps: u32,
    /// The target critics move every this many updates, > 0.
    pub target_update_every: u32,
    /// Clip each network's gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
}

impl rlc_sac_config {
    fn from_core(c: &SacConfig) -> Self {
        let dims = c.action_dim() as f32;
        let (entropy, alpha, auto_target_entropy, target_entropy) = match c.entropy {
            EntropyCoefficient::Fixed(alpha) => (RLC_ENTROPY_FIXED, alpha, 1, -dims),
            EntropyCoefficient::Auto {
                initial,
                target_entropy,
            } => (
                RLC_ENTROPY_AUTO,
                initial,
                u32::from(target_entropy.is_none()),
                target_entropy.unwrap_or(-dims),
            ),
        };
        let schedule = |s| rlc_schedule::from_core(s, c.learning_rate_clock);
        Self {
            actor: rlc_mlp_config::from_shape(&c.actor),
            critic: rlc_critic_config::from_core(&c.critic),
            action_bounds: rlc_action_bounds::from_core(&c.action_bounds),
            replay_capacity: count(c.replay_capacity),
            batch_size: count(c.batch_size),
            gamma: c.gamma,
            tau: c.tau,
            optimizer: rlc_optimizer::from_core(&c.optimizer),
            actor_learning_rate: schedule(&c.actor_learning_rate),
            critic_learning_rate: schedule(&c.critic_learning_rate),
            alpha_learning_rate: schedule(&c.alpha_learning_rate),
            entropy,
            alpha,
            auto_target_entropy,
            target_entropy,
            learning_starts: count(c.learning_starts),
            random_steps: count(c.random_steps),
            train_every: c.train_every,
            gradient_steps: c.gradient_steps,
            target_update_every: c.target_update_every,
            max_grad_norm: c.max_grad_norm,
        }
    }

    /// The core configuration, validated: unknown codes give
    /// `RLC_ERR_UNKNOWN_CODE`, bad network shapes `RLC_ERR_INVALID_SHAPE`,
    /// values out of their domain (a flag other than 0 or 1, shapes that do
    /// not fit together) `RLC_ERR_INVALID_CONFIG`.
    fn to_core(self) -> Result<SacConfig, rlc_status> {
        let ([actor_learning_rate, critic_learning_rate, alpha_learning_rate], learning_rate_clock) =
            learning_rates([
                self.actor_learning_rate,
                self.critic_learning_rate,
                self.alpha_learning_rate,
            ])?;
        let entropy = match self.entropy {
            RLC_ENTROPY_FIXED => EntropyCoefficient::Fixed(self.alpha),
            RLC_ENTROPY_AUTO => EntropyCoefficient::Auto {
                initial: self.alpha,
                target_entropy: match flag(self.auto_target_entropy) {
                    Ok(true) => None,
                    Ok(false) => Some(self.target_entropy),
                    Err(_) => return Err(rlc_status::RLC_ERR_INVALID_CONFIG),
                },
            },
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let cfg = SacConfig {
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
            alpha_learning_rate,
            learning_rate_clock,
            entropy,
            learning_starts: u64::from(self.learning_starts),
            random_steps: u64::from(self.random_steps),
            train_every: self.train_every,
            gradient_steps: self.gradient_steps,
            target_update_every: self.target_update_every,
            max_grad_norm: self.max_grad_norm,
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// The kind's tag and configuration conversions.
const SAC: Kind<Sac<'static>, rlc_sac_config> = Kind {
    tag: tag::SAC,
    to_core: rlc_sac_config::to_core,
    from_core: rlc_sac_config::from_core,
};

/// Fills `*out_config` with the defaults, the core's `SacConfig::default()`:
/// RL-Zoo's Pendulum-v1 row over Stable-Baselines3's defaults (3
/// observations, one torque in `[−2, 2]`; policy 256 → 256 → 2 and
/// concatenated critics 256 → 256 → 1, ReLU; Adam at 10⁻³ for the networks
/// and `ln α`; γ = 0.99, τ = 0.005, batch 256, replay 10⁶; the first 100
/// steps uniform random actions and no learning, then one update per step,
/// targets every update; α learned from 1 towards the target entropy
/// −1). Its replay needs about 36 MB; the tests use 64-64 networks and a
/// replay of 10,000.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_config_default(out_config: *mut rlc_sac_config) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SAC.config_default(out_config) }
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// SAC agent needs (see [`rlc_agent`] for this and the statuses).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_mem_size(
    config: *const rlc_sac_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SAC.mem_size(config, out_size, out_align) }
}

/// Makes a SAC agent of `config` in `mem` (see [`rlc_agent`]): the policy
/// and both critics drawn from the generator seeded by `seed`, the target
/// critics equal to the critics, α at its initial value, an empty replay.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`,
/// `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_init(
    config: *const rlc_sac_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SAC.init(config, seed, mem, mem_len, out_agent) }
}

/// Writes the entropy coefficient α now to `*out_alpha`.
///
/// Refused: a NULL or misaligned pointer (`RLC_ERR_NULL`,
/// `RLC_ERR_MISALIGNED`); `agent` not an initialised SAC agent
/// (`RLC_ERR_NOT_INITIALIZED`) or moved (`RLC_ERR_MOVED`).
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_alpha(agent: *const rlc_agent, out_alpha: *mut f32) -> rlc_status {
    status_of((|| {
        // Safety: the caller's contract.
        let (a, out) = unsafe { (SAC.get(agent)?, Out::new(out_alpha)?) };
        out.write(a.alpha());
        Ok(())
    })())
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_NOT_INITIALIZED`
/// (not a SAC agent), `RLC_ERR_MOVED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_sac_config_of(
    agent: *const rlc_agent,
    out_config: *mut rlc_sac_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { SAC.config_of(agent, out_config) }
}
