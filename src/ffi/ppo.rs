//! `rlc_ppo`: Proximal Policy Optimization (Schulman et al. 2017, in the
//! form of Stable-Baselines3's `PPO`) in caller memory: a categorical or
//! diagonal-Gaussian actor and a critic, a rollout of `n_envs × n_steps`
//! transitions with GAE(λ), the clipped surrogate, optional running
//! normalisation of observations. Its verbs are `rlc_agent`'s: act and
//! observe the `n_envs` environments in turn (environment 0, 1, ...,
//! `n_envs − 1`, 0, ...); `rlc_agent_train_when_due` runs the whole update
//! when the rollout is full.

use core::ffi::c_void;

use super::actor_critic::{count, rlc_action_bounds, RLC_MAX_ACTOR_ACTION_DIMS};
use super::agent::{rlc_agent, Kind};
use super::args::flag;
use super::config::{rlc_mlp_config, rlc_schedule};
use super::object::tag;
use super::rlc_status;
use crate::agents::ppo::{ObsNorm, Ppo, PpoConfig, PpoPolicy, RewardNorm, Sde};
use crate::optim::AdamConfig;
use crate::{Clock, Schedule};

/// `rlc_ppo_config.policy`: a categorical policy over `actor` outputs
/// (its logits), for discrete actions.
pub const RLC_PPO_CATEGORICAL: u32 = 0;
/// `rlc_ppo_config.policy`: a diagonal Gaussian whose mean is the actor's
/// output and whose log standard deviations are learned parameters of
/// their own (independent of the state, as SB3's default), for a box.
pub const RLC_PPO_GAUSSIAN: u32 = 1;
/// `rlc_ppo_config.policy`: `RLC_PPO_GAUSSIAN` squashed by `tanh` onto the
/// bounds (SB3's `squash_output`): the environment gets `low + (tanh u +
/// 1)·(high − low)/2` of the sample `u`, the log-probability subtracts
/// `Σ ln(1 − tanh²u + 10⁻⁶)`, and the entropy bonus uses the estimate
/// `−log π` of the minibatch's actions.
pub const RLC_PPO_SQUASHED_GAUSSIAN: u32 = 2;

/// Hyperparameters of a PPO agent. [`rlc_ppo_config_default`] fills the
/// core's `PpoConfig::default()` (RL-Zoo's CartPole-v1); every field is
/// validated by [`rlc_ppo_mem_size`] and [`rlc_ppo_init`].
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct rlc_ppo_config {
    /// The actor: observation inputs; one linear output per action
    /// (categorical: the logits) or per dimension (Gaussian: the mean).
    pub actor: rlc_mlp_config,
    /// The critic: observation inputs, one linear output (the value).
    pub critic: rlc_mlp_config,
    /// `RLC_PPO_CATEGORICAL`, `RLC_PPO_GAUSSIAN` or
    /// `RLC_PPO_SQUASHED_GAUSSIAN`.
    pub policy: u32,
    /// The box of a Gaussian policy (ignored by a categorical one): actions
    /// are clipped (or squashed) to it for the environment, while the
    /// log-probability uses the sample as drawn.
    pub action_bounds: rlc_action_bounds,
    /// Initial log standard deviation of a Gaussian policy; finite and at
    /// most 86 (`e^86` times a normal draw stays finite).
    pub log_std_init: f32,
    /// Environments stepped in turn, > 0.
    pub n_envs: u32,
    /// Steps of each environment per rollout, > 0.
    pub n_steps: u32,
    /// Transitions per minibatch, 1 to `n_envs × n_steps`.
    pub batch_size: u32,
    /// Passes over the rollout per update, > 0.
    pub n_epochs: u32,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// GAE's λ in `[0, 1]`.
    pub gae_lambda: f32,
    /// The clip range ε of the surrogate, by environment steps (the clock
    /// must be `RLC_CLOCK_STEPS`); values > 0.
    pub clip_range: rlc_schedule,
    /// Clip the value's change to this range; 0 leaves it unclipped.
    pub clip_range_vf: f32,
    /// 1 to normalise advantages per minibatch, else 0.
    pub normalize_advantage: u32,
    /// Entropy bonus coefficient, finite.
    pub ent_coef: f32,
    /// Value loss coefficient, finite and ≥ 0.
    pub vf_coef: f32,
    /// Clip the gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
    /// Stop an update's epochs when the approximate KL divergence passes
    /// 1.5 × this; 0 disables it.
    pub target_kl: f32,
    /// Adam's learning rate, by environment steps (`RLC_CLOCK_STEPS`);
    /// values finite and ≥ 0.
    pub learning_rate: rlc_schedule,
    /// Adam's β₁ and β₂ in `[0, 1)`, ε > 0.
    pub adam_beta1: f32,
    /// See `adam_beta1`.
    pub adam_beta2: f32,
    /// See `adam_beta1`.
    pub adam_eps: f32,
    /// 1 to normalise observations by their running mean and variance
    /// (then clipped to ±`obs_norm_clip`), else 0.
    pub obs_norm: u32,
    /// The clip of normalised observations, > 0.
    pub obs_norm_clip: f32,
    /// Added to the variance before its square root, > 0.
    pub obs_norm_epsilon: f32,
    /// 1 to scale rewards by the running deviation of each environment's
    /// discounted return (SB3's `VecNormalize(norm_reward=True)` with the
    /// agent's `gamma`; then clipped to ±`reward_norm_clip`), else 0.
    pub reward_norm: u32,
    /// The clip of scaled rewards, > 0.
    pub reward_norm_clip: f32,
    /// Added to the return's variance before its square root, > 0.
    pub reward_norm_epsilon: f32,
    /// 1 for generalised state-dependent exploration (gSDE, SB3's
    /// `use_sde=True`; a Gaussian policy and an actor with a hidden layer
    /// only): the noise is `φ(s)·W`, `φ` the actor's last hidden layer and
    /// `W` a matrix per environment, with `latent × dims` learned log
    /// standard deviations; else 0. A library built without the `sde`
    /// feature (the firmware's) refuses 1 with `RLC_ERR_UNSUPPORTED`.
    pub sde: u32,
    /// gSDE's matrices are drawn again every this many steps of each
    /// environment and at each rollout's start; 0 only at a rollout's start
    /// (SB3's `sde_sample_freq=-1`). Ignored without `sde`.
    pub sde_sample_freq: u32,
    /// 1 for one network for policy and value: `actor` has one more
    /// output, linear, the value `V(s)`, and `critic` is unused (given no
    /// memory, though its fields must still describe a network, as
    /// `rlc_ppo_config_default`'s do); else 0.
    pub shared: u32,
}

/// Zero for "off" in the C form of an optional value.
fn optional(value: Option<f32>) -> f32 {
    value.unwrap_or(0.0)
}

impl rlc_ppo_config {
    fn from_core(c: &PpoConfig) -> Self {
        let (policy, bounds, log_std_init) = match &c.policy {
            PpoPolicy::Categorical => (RLC_PPO_CATEGORICAL, None, 0.0),
            PpoPolicy::Gaussian {
                bounds,
                log_std_init,
                squash,
            } => {
                let code = if *squash {
                    RLC_PPO_SQUASHED_GAUSSIAN
                } else {
                    RLC_PPO_GAUSSIAN
                };
                (code, Some(bounds), *log_std_init)
            }
        };
        let norm = c.obs_norm.unwrap_or_default();
        let reward_norm = c.reward_norm.unwrap_or_default();
        Self {
            actor: rlc_mlp_config::from_shape(&c.actor),
            critic: rlc_mlp_config::from_shape(&c.critic),
            policy,
            action_bounds: match bounds {
                Some(b) => rlc_action_bounds::from_core(b),
                None => rlc_action_bounds {
                    dims: 0,
                    low: [0.0; RLC_MAX_ACTOR_ACTION_DIMS],
                    high: [0.0; RLC_MAX_ACTOR_ACTION_DIMS],
                },
            },
            log_std_init,
            n_envs: count(c.n_envs),
            n_steps: count(c.n_steps),
            batch_size: count(c.batch_size),
            n_epochs: c.n_epochs,
            gamma: c.gamma,
            gae_lambda: c.gae_lambda,
            clip_range: rlc_schedule::from_core(&c.clip_range, Clock::Steps),
            clip_range_vf: optional(c.clip_range_vf),
            normalize_advantage: u32::from(c.normalize_advantage),
            ent_coef: c.ent_coef,
            vf_coef: c.vf_coef,
            max_grad_norm: c.max_grad_norm,
            target_kl: optional(c.target_kl),
            learning_rate: rlc_schedule::from_core(&c.learning_rate, Clock::Steps),
            adam_beta1: c.adam.beta1,
            adam_beta2: c.adam.beta2,
            adam_eps: c.adam.eps,
            obs_norm: u32::from(c.obs_norm.is_some()),
            obs_norm_clip: norm.clip,
            obs_norm_epsilon: norm.epsilon,
            reward_norm: u32::from(c.reward_norm.is_some()),
            reward_norm_clip: reward_norm.clip,
            reward_norm_epsilon: reward_norm.epsilon,
            sde: u32::from(c.sde.is_some()),
            sde_sample_freq: c.sde.map_or(0, |s| s.sample_freq),
            shared: u32::from(c.shared),
        }
    }

    /// The core configuration, validated: unknown codes give
    /// `RLC_ERR_UNKNOWN_CODE`, bad network shapes `RLC_ERR_INVALID_SHAPE`,
    /// values out of their domain, a flag other than 0 or 1 and schedules
    /// by episodes `RLC_ERR_INVALID_CONFIG`.
    fn to_core(self) -> Result<PpoConfig, rlc_status> {
        let by_steps = |s: rlc_schedule| -> Result<Schedule, rlc_status> {
            match s.to_core()? {
                (schedule, Clock::Steps) => Ok(schedule),
                _ => Err(rlc_status::RLC_ERR_INVALID_CONFIG),
            }
        };
        let config_flag = |v| flag(v).map_err(|_| rlc_status::RLC_ERR_INVALID_CONFIG);
        let some_if = |v: f32| (v != 0.0).then_some(v);
        let policy = match self.policy {
            RLC_PPO_CATEGORICAL => PpoPolicy::Categorical,
            RLC_PPO_GAUSSIAN | RLC_PPO_SQUASHED_GAUSSIAN => PpoPolicy::Gaussian {
                bounds: self.action_bounds.to_core()?,
                log_std_init: self.log_std_init,
                squash: self.policy == RLC_PPO_SQUASHED_GAUSSIAN,
            },
            _ => return Err(rlc_status::RLC_ERR_UNKNOWN_CODE),
        };
        let learning_rate = by_steps(self.learning_rate)?;
        let cfg = PpoConfig {
            actor: self.actor.to_shape()?,
            critic: self.critic.to_shape()?,
            policy,
            shared: config_flag(self.shared)?,
            n_envs: self.n_envs as usize,
            n_steps: self.n_steps as usize,
            batch_size: self.batch_size as usize,
            n_epochs: self.n_epochs,
            gamma: self.gamma,
            gae_lambda: self.gae_lambda,
            clip_range: by_steps(self.clip_range)?,
            clip_range_vf: some_if(self.clip_range_vf),
            normalize_advantage: config_flag(self.normalize_advantage)?,
            ent_coef: self.ent_coef,
            vf_coef: self.vf_coef,
            max_grad_norm: self.max_grad_norm,
            target_kl: some_if(self.target_kl),
            learning_rate,
            adam: AdamConfig {
                learning_rate: learning_rate.value(0),
                beta1: self.adam_beta1,
                beta2: self.adam_beta2,
                eps: self.adam_eps,
                weight_decay: 0.0,
            },
            obs_norm: config_flag(self.obs_norm)?.then_some(ObsNorm {
                clip: self.obs_norm_clip,
                epsilon: self.obs_norm_epsilon,
            }),
            reward_norm: config_flag(self.reward_norm)?.then_some(RewardNorm {
                clip: self.reward_norm_clip,
                epsilon: self.reward_norm_epsilon,
            }),
            sde: match config_flag(self.sde)? {
                false => None,
                true if !cfg!(feature = "sde") => return Err(rlc_status::RLC_ERR_UNSUPPORTED),
                true => Some(Sde {
                    sample_freq: self.sde_sample_freq,
                }),
            },
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// The kind's tag and configuration conversions.
const PPO: Kind<Ppo<'static>, rlc_ppo_config> = Kind {
    tag: tag::PPO,
    to_core: rlc_ppo_config::to_core,
    from_core: rlc_ppo_config::from_core,
};

/// Fills `*out_config` with the defaults, the core's `PpoConfig::default()`:
/// RL-Zoo's CartPole-v1 (4 observations, 2 actions; actor and critic
/// 64-64 tanh; 8 environments × 32 steps, minibatches of 256, 20 epochs;
/// γ = 0.98, λ = 0.8; clip range and learning rate (10⁻³) decaying
/// linearly to 0 over 100,000 steps; Adam with ε = 10⁻⁵; no
/// normalisation).
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ppo_config_default(out_config: *mut rlc_ppo_config) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { PPO.config_default(out_config) }
}

/// Validates `config` and writes the bytes and alignment of the memory a
/// PPO agent needs (see [`rlc_agent`] for this and the statuses): both
/// networks with their Adam moments and gradients, the rollout, the
/// minibatch buffers, the normaliser's statistics.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG` (also a schedule by
/// episodes, or gSDE with a categorical policy or without a hidden layer),
/// `RLC_ERR_UNSUPPORTED` (gSDE from a library built without it).
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ppo_mem_size(
    config: *const rlc_ppo_config,
    out_size: *mut usize,
    out_align: *mut usize,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { PPO.mem_size(config, out_size, out_align) }
}

/// Makes a PPO agent of `config` in `mem` (see [`rlc_agent`]): both
/// networks drawn from the generator seeded by `seed`, an empty rollout.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_UNKNOWN_CODE`,
/// `RLC_ERR_INVALID_SHAPE`, `RLC_ERR_INVALID_CONFIG`, `RLC_ERR_UNSUPPORTED`
/// (as [`rlc_ppo_mem_size`]), `RLC_ERR_BUFFER_TOO_SMALL`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ppo_init(
    config: *const rlc_ppo_config,
    seed: u64,
    mem: *mut c_void,
    mem_len: usize,
    out_agent: *mut *mut rlc_agent,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { PPO.init(config, seed, mem, mem_len, out_agent) }
}

/// Writes the agent's configuration to `*out_config`.
///
/// Refused: `RLC_ERR_NULL`, `RLC_ERR_MISALIGNED`, `RLC_ERR_NOT_INITIALIZED`
/// (not a PPO agent), `RLC_ERR_MOVED`.
///
/// # Safety
/// As every kind's entry point (see [`rlc_agent`]).
#[no_mangle]
pub unsafe extern "C" fn rlc_ppo_config_of(
    agent: *const rlc_agent,
    out_config: *mut rlc_ppo_config,
) -> rlc_status {
    // Safety: the caller's contract.
    unsafe { PPO.config_of(agent, out_config) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agents::actor::ActionBounds;

    /// gSDE through the C config: read back as it was given where the
    /// library has it, refused with `RLC_ERR_UNSUPPORTED` where it does
    /// not; a flag other than 0 or 1, or gSDE on a categorical policy, is
    /// refused either way.
    #[test]
    fn sde_crosses_the_c_config() {
        let core = PpoConfig {
            actor: PpoConfig::default().actor,
            policy: PpoPolicy::Categorical,
            ..PpoConfig::default()
        };
        let mut c = rlc_ppo_config::from_core(&core);
        assert_eq!((c.sde, c.sde_sample_freq), (0, 0));
        c.sde = 2;
        assert_eq!(c.to_core(), Err(rlc_status::RLC_ERR_INVALID_CONFIG));
        c.sde = 1;
        let expected = if cfg!(feature = "sde") {
            rlc_status::RLC_ERR_INVALID_CONFIG // categorical
        } else {
            rlc_status::RLC_ERR_UNSUPPORTED
        };
        assert_eq!(c.to_core(), Err(expected));
        let gaussian = PpoConfig {
            actor: crate::nn::MlpShape::new(4)
                .dense(8, crate::nn::Activation::Tanh)
                .dense(2, crate::nn::Activation::Linear),
            policy: PpoPolicy::Gaussian {
                bounds: ActionBounds::symmetric(2, 1.0),
                log_std_init: -1.0,
                squash: true,
            },
            ..core
        };
        let mut c = rlc_ppo_config::from_core(&gaussian);
        assert_eq!(c.policy, RLC_PPO_SQUASHED_GAUSSIAN);
        c.sde = 1;
        c.sde_sample_freq = 4;
        if cfg!(feature = "sde") {
            let back = c.to_core().unwrap();
            assert_eq!(back.sde, Some(Sde { sample_freq: 4 }));
            assert_eq!(rlc_ppo_config::from_core(&back), c);
        } else {
            assert_eq!(c.to_core(), Err(rlc_status::RLC_ERR_UNSUPPORTED));
        }
    }
}
