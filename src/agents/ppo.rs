//! Proximal Policy Optimization (Schulman et al. 2017), clipped surrogate
//! objective, as Stable-Baselines3's `PPO` computes it: a rollout of
//! `n_steps` transitions from each of `n_envs` environments, GAE(λ)
//! advantages, then `n_epochs` passes over shuffled minibatches, each one
//! Adam step on `policy loss + ent_coef · (−entropy) + vf_coef · value
//! loss` with the gradient clipped to a global norm; optionally an early
//! stop when the approximate KL divergence passes `1.5 · target_kl`,
//! running normalisation of observations, and scaling of rewards by the
//! running deviation of each environment's discounted return.
//!
//! The policy is categorical over the actor's outputs (discrete actions)
//! or a diagonal Gaussian whose mean the actor outputs and whose log
//! standard deviation is one learned parameter per dimension, independent
//! of the state (SB3's default). Gaussian actions go to the environment
//! clipped to the bounds; the rollout keeps the sample as drawn, and its
//! log-probability is that of the unclipped sample (as SB3). With
//! [`Sde`] (gSDE, SB3's `use_sde`) the Gaussian's noise is instead a
//! function of the state, `φ(s)·W`, from the actor's last hidden layer and
//! a matrix per environment held for several steps, with `latent × dims`
//! learned log standard deviations.
//!
//! The actor and the critic are separate networks (SB3's default), or with
//! [`PpoConfig::shared`] one network whose last output is the value.
//!
//! Environments are stepped in lockstep: `act` and `observe` take turns
//! over environment 0, 1, …, `n_envs − 1`, then 0 again. The rollout is
//! full after `n_steps · n_envs` transitions; `train_when_due` then makes
//! the update and starts the next rollout. A transition cut by a time
//! limit bootstraps from `V` of its observation, terminated ≠ truncated.
//!
//! # Memory
//!
//! In caller memory, each buffer on a 64-byte line: the parameters `θ`
//! (actor, then the log standard deviations, then the critic, if not
//! shared), their
//! gradients, Adam's moments, a copy of `θ` and the moments for refusing a
//! diverged update, the observation statistics, each environment's
//! discounted return (with reward normalisation), the rollout (observations,
//! actions, log-probabilities, values, rewards, episode ends, advantages,
//! returns, last values), the minibatch buffers and tapes, the shuffled
//! indices, and with gSDE each environment's exploration matrix.
//!
//! # Divergence
//!
//! One call of `train_when_due` makes every step of an update. If any
//! step would make a value non-finite, the whole update is refused with
//! [`Error::Diverged`]: parameters, moments, generator and counters are
//! those before it, and the rollout is still full (the update stays due).

use super::actor::{invalid, ActionBounds, MAX_ACTION_DIM};
use super::contract::{ActionSpace, Agent, Checkpoint, ContinuousAgent, DiscreteAgent};
use super::rollout::gae;
use super::{Counters, MeanLoss, Transition};
use crate::error::{check_finite, check_len};
use crate::memory::{batch_len, carved_len_of_nonempty, fitting, take};
use crate::nn::{Activation, MlpRef, MlpShape};
use crate::optim::{clip_global_norm, AdamConfig, Optimizer};
use crate::{Error, Rng, Schedule};

/// How the actor's outputs become actions.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // a configuration, copied rarely
pub enum PpoPolicy {
    /// A softmax over the actor's outputs, one per action.
    Categorical,
    /// A diagonal Gaussian: the actor outputs the mean of each of the
    /// bounds' dimensions; `log_std_init` starts every learned log standard
    /// deviation (SB3: 0).
    Gaussian {
        /// The action box. Unsquashed, actions sent to the environment are
        /// the sample clipped to it.
        bounds: ActionBounds,
        /// Initial log standard deviation of every dimension, at most
        /// 86 (`e^86` times a normal draw stays finite).
        log_std_init: f32,
        /// Squash the sample `u` by `tanh` onto the bounds (SB3's
        /// `squash_output`): the environment gets `low + (tanh u + 1)·(high
        /// − low)/2`, the greedy action is that of the mean, and the
        /// log-probability is the Gaussian's less `Σ ln(1 − tanh²u +
        /// 10⁻⁶)`. The rollout keeps `u` itself, so the update needs no
        /// `atanh` of a stored action (SB3 inverts its stored `tanh u`,
        /// clamped near ±1). A squashed Gaussian's entropy has no closed
        /// form: the entropy bonus uses SB3's estimate, `−log π` of the
        /// minibatch's actions.
        squash: bool,
    },
}

/// Running normalisation of observations (SB3's `VecNormalize(norm_obs=True)`):
/// each observation `act` sees while exploring updates a running mean and
/// variance (from count 10⁻⁴, mean 0, variance 1); the networks see
/// `clip((o − mean) / √(var + epsilon), −clip, clip)`. Greedy acting uses
/// the statistics without changing them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObsNorm {
    /// Bound of the normalised values (SB3: 10).
    pub clip: f32,
    /// Added to the variance (SB3: 10⁻⁸).
    pub epsilon: f32,
}

impl Default for ObsNorm {
    fn default() -> Self {
        Self {
            clip: 10.0,
            epsilon: 1e-8,
        }
    }
}

/// Generalised state-dependent exploration (gSDE; Raffin et al. 2022, as
/// SB3's `use_sde=True` with its defaults: `full_std`, no `expln`, the
/// features not learned): a Gaussian policy's noise is `φ(s)·W`, with
/// `φ(s)` the actor's last hidden layer (a constant for the gradient) and
/// `W` a `latent × dims` matrix drawn from `N(0, σ)` for each environment,
/// held for `sample_freq` steps (0: for the whole rollout) so that
/// exploration is smooth in time. The learned parameters are the `latent ×
/// dims` log standard deviations `ln σ`; an action's variance is
/// `φ(s)²·σ² + 10⁻⁶`. Greedy actions are the mean, as without it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sde {
    /// Draw new exploration matrices every this many steps of each
    /// environment (and at every rollout's start); 0 only at a rollout's
    /// start (SB3's `sde_sample_freq=-1`).
    pub sample_freq: u32,
}

/// The variance SB3's gSDE adds to every action's (its `epsilon`).
const SDE_EPSILON: f32 = 1e-6;

/// Reward normalisation (SB3's `VecNormalize(norm_reward=True)`, with
/// RL-Zoo's discount, the agent's `gamma`): each environment keeps a
/// discounted return `R ← γ·R + r`, zeroed when its episode ends; every
/// transition `observe` stores updates a running variance of `R` (from
/// count 10⁻⁴, mean 0, variance 1) and stores the reward as
/// `clip(r / √(var + epsilon), −clip, clip)`. A time limit's bootstrap
/// `γ·V(s')` is added after the scaling, in the value's own units (as SB3
/// adds it to the normalised reward).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardNorm {
    /// Bound of the scaled rewards (SB3: 10).
    pub clip: f32,
    /// Added to the variance (SB3: 10⁻⁸).
    pub epsilon: f32,
}

impl Default for RewardNorm {
    fn default() -> Self {
        Self {
            clip: 10.0,
            epsilon: 1e-8,
        }
    }
}

/// Hyperparameters of [`Ppo`]. `Default` is RL-Zoo's CartPole-v1 PPO
/// (`hyperparams/ppo.yml`: 8 environments of 32 steps, minibatches of 256,
/// 20 epochs, γ 0.98, λ 0.8, learning rate and clip range linear from
/// 10⁻³ and 0.2 to 0 over 100,000 steps, no entropy bonus) with SB3's
/// default networks (64-64 tanh, separate actor and critic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PpoConfig {
    /// The actor: observation inputs; one output per action (categorical)
    /// or per action dimension (the Gaussian's mean), best linear.
    pub actor: MlpShape,
    /// The critic `V(s)`: observation inputs, one linear output. Unused
    /// (neither validated nor given memory) with `shared`.
    pub critic: MlpShape,
    /// One network for both (SB3's shared `net_arch`, whose action and
    /// value heads are both linear on the shared latent): the actor has
    /// one more output, linear, the value `V(s)`, and the value loss's
    /// gradient reaches its hidden layers with the policy's. Its last
    /// layer's initialiser serves both heads (SB3 scales the action head's
    /// orthogonal init by 0.01 and the value head's by 1).
    pub shared: bool,
    /// The action distribution.
    pub policy: PpoPolicy,
    /// Environments stepped in lockstep, ≥ 1.
    pub n_envs: usize,
    /// Steps from each environment per rollout, ≥ 1.
    pub n_steps: usize,
    /// Transitions per minibatch, 1 to `n_envs · n_steps` (a last,
    /// smaller minibatch takes the rest, as SB3).
    pub batch_size: usize,
    /// Passes over the rollout per update, ≥ 1.
    pub n_epochs: u32,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// GAE's λ in `[0, 1]`.
    pub gae_lambda: f32,
    /// The policy's clip range ε, on the clock of environment steps; ≥ 0
    /// (SB3's linear schedules end at 0).
    pub clip_range: Schedule,
    /// Clip the value prediction to within this of the rollout's value
    /// (SB3's `clip_range_vf`); `None` does not.
    pub clip_range_vf: Option<f32>,
    /// Normalise the advantages of each minibatch (mean 0, standard
    /// deviation 1, with the sample deviation as torch's `std`).
    pub normalize_advantage: bool,
    /// Weight of the entropy bonus, ≥ 0.
    pub ent_coef: f32,
    /// Weight of the value loss, ≥ 0.
    pub vf_coef: f32,
    /// Clip the whole gradient to this global norm; 0 does not.
    pub max_grad_norm: f32,
    /// Stop the update's epochs once a minibatch's approximate KL
    /// divergence exceeds `1.5 · target_kl` (before its step); `None`
    /// never stops.
    pub target_kl: Option<f32>,
    /// Adam's learning rate, on the clock of environment steps.
    pub learning_rate: Schedule,
    /// Adam's other hyperparameters (its `learning_rate` is replaced by the
    /// schedule's value); SB3's PPO uses ε = 10⁻⁵.
    pub adam: AdamConfig,
    /// Running normalisation of observations; `None` does not.
    pub obs_norm: Option<ObsNorm>,
    /// Scaling of rewards by the running deviation of the discounted
    /// return; `None` does not.
    pub reward_norm: Option<RewardNorm>,
    /// Generalised state-dependent exploration for a Gaussian policy;
    /// `None`: independent noise at every step.
    pub sde: Option<Sde>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            actor: MlpShape::new(4)
                .dense(64, Activation::Tanh)
                .dense(64, Activation::Tanh)
                .dense(2, Activation::Linear),
            critic: MlpShape::new(4)
                .dense(64, Activation::Tanh)
                .dense(64, Activation::Tanh)
                .dense(1, Activation::Linear),
            policy: PpoPolicy::Categorical,
            shared: false,
            n_envs: 8,
            n_steps: 32,
            batch_size: 256,
            n_epochs: 20,
            gamma: 0.98,
            gae_lambda: 0.8,
            clip_range: Schedule::Linear {
                start: 0.2,
                end: 0.0,
                steps: 100_000,
            },
            clip_range_vf: None,
            normalize_advantage: true,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            target_kl: None,
            learning_rate: Schedule::Linear {
                start: 1e-3,
                end: 0.0,
                steps: 100_000,
            },
            adam: AdamConfig {
                eps: 1e-5,
                ..AdamConfig::default()
            },
            obs_norm: None,
            reward_norm: None,
            sde: None,
        }
    }
}

/// Largest rollout (`n_envs · n_steps`): indices are kept exactly in `f32`.
pub const MAX_ROLLOUT: usize = 1 << 24;

impl PpoConfig {
    /// Observation length.
    pub const fn obs_dim(&self) -> usize {
        self.actor.inputs()
    }

    /// The action space.
    pub const fn action_space(&self) -> ActionSpace {
        match self.policy {
            PpoPolicy::Categorical => ActionSpace::Discrete(self.policy_outputs()),
            PpoPolicy::Gaussian { bounds, .. } => ActionSpace::Continuous(bounds.dim()),
        }
    }

    /// Transitions per rollout.
    pub const fn rollout_len(&self) -> usize {
        self.n_envs.saturating_mul(self.n_steps)
    }

    const fn log_std_len(&self) -> usize {
        match self.policy {
            PpoPolicy::Categorical => 0,
            PpoPolicy::Gaussian { bounds, .. } => {
                bounds.dim().saturating_mul(if self.sde.is_some() {
                    self.sde_latent()
                } else {
                    1
                })
            }
        }
    }

    /// gSDE's features: the actor's last hidden layer's width (0 without
    /// gSDE).
    const fn sde_latent(&self) -> usize {
        let depth = self.actor.depth();
        if !cfg!(feature = "sde") || self.sde.is_none() || depth < 2 {
            0
        } else {
            self.actor.units_of(depth - 2)
        }
    }

    /// gSDE's exploration matrices: one per environment (0 without gSDE).
    const fn sde_matrices_len(&self) -> usize {
        match self.policy {
            PpoPolicy::Gaussian { bounds, .. } => self
                .n_envs
                .saturating_mul(self.sde_latent())
                .saturating_mul(bounds.dim()),
            PpoPolicy::Categorical => 0,
        }
    }

    const fn param_len(&self) -> usize {
        self.actor.param_count() + self.log_std_len() + self.critic_len()
    }

    /// The actor's outputs that are the policy's: all but the value with
    /// `shared`.
    const fn policy_outputs(&self) -> usize {
        self.actor.outputs().saturating_sub(self.shared as usize)
    }

    /// The critic's parameters (none with `shared`).
    const fn critic_len(&self) -> usize {
        if self.shared {
            0
        } else {
            self.critic.param_count()
        }
    }

    /// Floats per stored action.
    const fn action_width(&self) -> usize {
        match self.policy {
            PpoPolicy::Categorical => 1,
            PpoPolicy::Gaussian { bounds, .. } => bounds.dim(),
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), Error> {
        self.actor.validate()?;
        if self.shared {
            let last = self.actor.layers()[self.actor.depth() - 1];
            if last.activation != Activation::Linear {
                return Err(invalid("actor", "shared: its last layer must be linear"));
            }
        } else {
            self.critic.validate()?;
            if self.critic.inputs() != self.actor.inputs() {
                return Err(invalid("critic", "must take the actor's inputs"));
            }
            if self.critic.outputs() != 1 {
                return Err(invalid("critic", "must have one output"));
            }
        }
        match self.policy {
            PpoPolicy::Categorical => {
                if self.policy_outputs() < 2 {
                    return Err(invalid(
                        "actor",
                        "needs an output per action, at least 2 (and the value's, shared)",
                    ));
                }
                if self.policy_outputs() > u32::MAX as usize {
                    return Err(invalid("actor", "at most 2^32 - 1 actions"));
                }
            }
            PpoPolicy::Gaussian {
                bounds,
                log_std_init,
                ..
            } => {
                bounds.validate()?;
                if self.policy_outputs() != bounds.dim() {
                    return Err(invalid(
                        "actor",
                        "needs one output per action dimension (and the value's, shared)",
                    ));
                }
                if !(log_std_init.is_finite() && log_std_init <= MAX_LOG_STD) {
                    return Err(invalid("log_std_init", "must be finite and at most 86"));
                }
            }
        }
        if self.sde.is_some() {
            if !cfg!(feature = "sde") {
                return Err(invalid("sde", "this build has no gSDE (the `sde` feature)"));
            }
            if !matches!(self.policy, PpoPolicy::Gaussian { .. }) {
                return Err(invalid("sde", "needs a Gaussian policy"));
            }
            if self.actor.depth() < 2 {
                return Err(invalid("sde", "needs an actor with a hidden layer"));
            }
        }
        if self.n_envs == 0 || self.n_steps == 0 {
            return Err(invalid("n_envs, n_steps", "must be at least 1"));
        }
        if self.rollout_len() > MAX_ROLLOUT {
            return Err(invalid(
                "n_envs, n_steps",
                "at most 2^24 transitions a rollout",
            ));
        }
        if self.batch_size == 0 || self.batch_size > self.rollout_len() {
            return Err(invalid("batch_size", "must be 1 to n_envs * n_steps"));
        }
        if self.n_epochs == 0 {
            return Err(invalid("n_epochs", "must be at least 1"));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(invalid("gamma", "must be in [0, 1]"));
        }
        if !(0.0..=1.0).contains(&self.gae_lambda) {
            return Err(invalid("gae_lambda", "must be in [0, 1]"));
        }
        self.clip_range.validate("clip_range", 0.0, f32::MAX)?;
        if let Some(c) = self.clip_range_vf {
            if !(c > 0.0 && c.is_finite()) {
                return Err(invalid("clip_range_vf", "must be finite and > 0"));
            }
        }
        for (field, v) in [
            ("ent_coef", self.ent_coef),
            ("vf_coef", self.vf_coef),
            ("max_grad_norm", self.max_grad_norm),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(invalid(field, "must be finite and >= 0"));
            }
        }
        if let Some(k) = self.target_kl {
            if !(k > 0.0 && k.is_finite()) {
                return Err(invalid("target_kl", "must be finite and > 0"));
            }
        }
        self.learning_rate
            .validate("learning_rate", 0.0, f32::MAX)?;
        self.adam.validate()?;
        let positive = |v: f32| v > 0.0 && v.is_finite();
        if let Some(n) = self.obs_norm {
            if !(positive(n.clip) && positive(n.epsilon)) {
                return Err(invalid(
                    "obs_norm",
                    "clip and epsilon must be finite and > 0",
                ));
            }
        }
        if let Some(n) = self.reward_norm {
            if !(positive(n.clip) && positive(n.epsilon)) {
                return Err(invalid(
                    "reward_norm",
                    "clip and epsilon must be finite and > 0",
                ));
            }
        }
        if fitting(Ppo::mem_len(self)).is_none() {
            return Err(invalid(
                "n_envs, n_steps",
                "the agent's memory would exceed what one f32 slice can address",
            ));
        }
        Ok(())
    }
}

/// Buffers carved from the caller's memory, in this order: the last three,
/// each environment's return and gSDE's exploration matrices and
/// variances, are empty without reward normalisation and gSDE (and need no
/// slack then).
const BUFFERS: usize = 27;

/// Lengths of the buffers, in the order [`Ppo::new`] carves them,
/// saturating (see [`crate::memory::sum`]).
const fn buffer_lens(cfg: &PpoConfig) -> [usize; BUFFERS] {
    let p = cfg.param_len();
    let n = cfg.rollout_len();
    let o = cfg.obs_dim();
    let b = cfg.batch_size;
    let out = cfg.actor.outputs();
    let (a, c) = (&cfg.actor, &cfg.critic);
    let actor_tape = batch_len(a.tape_len(0), a.tape_len(1), b);
    // No critic of its own with `shared` (its shape not even read).
    let (critic_out, critic_tape, critic_scratch) = if cfg.shared {
        (0, 0, 0)
    } else {
        (
            b,
            batch_len(c.tape_len(0), c.tape_len(1), b),
            c.scratch_len(1),
        )
    };
    [
        p,                                    // params
        p,                                    // grads
        p.saturating_mul(2),                  // Adam moments
        p.saturating_mul(3),                  // the copy for a refused update
        o,                                    // observation mean
        o,                                    // observation variance
        n.saturating_mul(o),                  // rollout observations
        n.saturating_mul(cfg.action_width()), // rollout actions
        n,                                    // log-probabilities
        n,                                    // values
        n,                                    // rewards
        n,                                    // episode ends
        n,                                    // advantages
        n,                                    // returns
        cfg.n_envs,                           // last values
        n,                                    // shuffled indices
        b.saturating_mul(o),                  // minibatch observations
        b.saturating_mul(out),                // actor output gradients
        critic_out,                           // critic output gradients
        actor_tape,                           // actor tape (also acting's scratch)
        critic_tape,                          // critic tape
        o,                                    // a normalised observation
        out,                                  // the actor's outputs for one observation
        critic_scratch,                       // the critic's scratch for one observation
        if cfg.reward_norm.is_some() {
            cfg.n_envs // each environment's discounted return
        } else {
            0
        },
        cfg.sde_matrices_len(), // gSDE's exploration matrices
        if cfg.sde_latent() > 0 {
            cfg.log_std_len() // gSDE's σ², from the log standard deviations
        } else {
            0
        },
    ]
}

/// RunningMeanStd's update with a batch of one (its variance 0), from a
/// mean and variance over `count` observations. The variance saturates at
/// `f32::MAX`: observations near `f32::MAX` would make it infinite, and no
/// non-finite value enters an agent (no ordinary observation gets near it).
fn running_stats(mean: f32, var: f32, x: f32, count: f64) -> (f32, f32) {
    let total = count + 1.0;
    let (mean, var) = (f64::from(mean), f64::from(var));
    let delta = f64::from(x) - mean;
    let new_mean = mean + delta / total;
    let m2 = var * count + delta * delta * count / total;
    (
        new_mean as f32,
        (m2 / total).min(f64::from(f32::MAX)) as f32,
    )
}

/// A running mean and variance of one value (the discounted return).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RunningStats {
    pub(crate) mean: f32,
    pub(crate) var: f32,
    pub(crate) count: f64,
}

impl RunningStats {
    /// SB3's `RunningMeanStd()`: count 10⁻⁴, mean 0, variance 1.
    pub(crate) const START: Self = Self {
        mean: 0.0,
        var: 1.0,
        count: 1e-4,
    };

    /// The statistics with `x` added.
    fn with(self, x: f32) -> Self {
        let (mean, var) = running_stats(self.mean, self.var, x, self.count);
        Self {
            mean,
            var,
            count: self.count + 1.0,
        }
    }
}

/// PPO in caller memory. See the module documentation.
pub struct Ppo<'a> {
    cfg: PpoConfig,
    params: &'a mut [f32],
    grads: &'a mut [f32],
    moments: &'a mut [f32],
    backup: &'a mut [f32],
    obs_mean: &'a mut [f32],
    obs_var: &'a mut [f32],
    obs_count: f64,
    roll_obs: &'a mut [f32],
    roll_actions: &'a mut [f32],
    roll_logp: &'a mut [f32],
    roll_values: &'a mut [f32],
    roll_rewards: &'a mut [f32],
    roll_ends: &'a mut [f32],
    advantages: &'a mut [f32],
    returns: &'a mut [f32],
    last_values: &'a mut [f32],
    order: &'a mut [f32],
    batch_obs: &'a mut [f32],
    actor_grad_out: &'a mut [f32],
    critic_grad_out: &'a mut [f32],
    actor_tape: &'a mut [f32],
    critic_tape: &'a mut [f32],
    one_obs: &'a mut [f32],
    one_out: &'a mut [f32],
    critic_scratch: &'a mut [f32],
    /// Each environment's discounted return (empty without reward
    /// normalisation).
    env_returns: &'a mut [f32],
    /// The running variance of those returns.
    return_stats: RunningStats,
    /// gSDE's exploration matrix of each environment, `latent × dims`
    /// (empty without gSDE).
    sde_matrices: &'a mut [f32],
    /// gSDE's σ² for the current log standard deviations, `latent × dims`
    /// (working space, empty without gSDE).
    sde_var: &'a mut [f32],
    /// Transitions stored in the current rollout; the next slot.
    filled: usize,
    /// `act` chose the action of slot `filled`, which `observe` completes.
    pending: bool,
    /// Adam's step count.
    adam_steps: u32,
    rng: Rng,
    counters: Counters,
    /// The last update's approximate KL divergence and epochs run.
    last_kl: f32,
    last_epochs: u32,
}

/// Numbers of one minibatch: its loss and approximate KL divergence.
struct Minibatch {
    loss: f32,
    approx_kl: f32,
}

impl<'a> Ppo<'a> {
    /// Floats of memory for `cfg`.
    pub const fn mem_len(cfg: &PpoConfig) -> usize {
        carved_len_of_nonempty(&buffer_lens(cfg))
    }

    /// Validates `cfg` and builds the agent in `mem` (at least
    /// [`Ppo::mem_len`] floats): the networks drawn from `seed`'s
    /// generator, actor first, then the critic.
    pub fn new(cfg: PpoConfig, mem: &'a mut [f32], seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        crate::error::check_min_len("memory", Self::mem_len(&cfg), mem.len())?;
        let lens = buffer_lens(&cfg);
        let mut rest = mem;
        let mut next = |i: usize| take(&mut rest, lens[i]);
        let mut agent = Ppo {
            cfg,
            params: next(0),
            grads: next(1),
            moments: next(2),
            backup: next(3),
            obs_mean: next(4),
            obs_var: next(5),
            obs_count: 1e-4,
            roll_obs: next(6),
            roll_actions: next(7),
            roll_logp: next(8),
            roll_values: next(9),
            roll_rewards: next(10),
            roll_ends: next(11),
            advantages: next(12),
            returns: next(13),
            last_values: next(14),
            order: next(15),
            batch_obs: next(16),
            actor_grad_out: next(17),
            critic_grad_out: next(18),
            actor_tape: next(19),
            critic_tape: next(20),
            one_obs: next(21),
            one_out: next(22),
            critic_scratch: next(23),
            env_returns: next(24),
            return_stats: RunningStats::START,
            sde_matrices: next(25),
            sde_var: next(26),
            filled: 0,
            pending: false,
            adam_steps: 0,
            rng: Rng::new(seed),
            counters: Counters::default(),
            last_kl: 0.0,
            last_epochs: 0,
        };
        agent.reset(seed)?;
        Ok(agent)
    }

    fn reset(&mut self, seed: u64) -> Result<(), Error> {
        let mut rng = Rng::new(seed);
        let (a, c) = (self.cfg.actor.param_count(), self.cfg.critic_len());
        let (actor, rest) = self.params.split_at_mut(a);
        let (log_std, critic) = rest.split_at_mut(self.cfg.log_std_len());
        self.cfg.actor.init_params(actor, &mut rng)?;
        if let PpoPolicy::Gaussian { log_std_init, .. } = self.cfg.policy {
            log_std.fill(log_std_init);
        }
        if !self.cfg.shared {
            self.cfg.critic.init_params(&mut critic[..c], &mut rng)?;
        }
        self.moments.fill(0.0);
        self.obs_mean.fill(0.0);
        self.obs_var.fill(1.0);
        self.env_returns.fill(0.0);
        self.return_stats = RunningStats::START;
        self.rng = rng;
        self.draw_sde_matrices();
        Ok(())
    }

    /// Every log standard deviation at most [`MAX_LOG_STD`].
    fn log_std_within_bound(&self) -> bool {
        self.log_std().iter().all(|&l| l <= MAX_LOG_STD)
    }

    /// gSDE's σ² of every log standard deviation, into `sde_var`.
    fn fill_sde_var(&mut self) {
        let a = self.cfg.actor.param_count();
        let log_std = &self.params[a..a + self.sde_var.len()];
        for (v, &l) in self.sde_var.iter_mut().zip(log_std) {
            let std = libm::expf(l);
            *v = std * std;
        }
    }

    /// New gSDE exploration matrices for every environment, from the
    /// current standard deviations (nothing without gSDE).
    fn draw_sde_matrices(&mut self) {
        if !cfg!(feature = "sde") {
            return;
        }
        let a = self.cfg.actor.param_count();
        let log_std = &self.params[a..a + self.cfg.log_std_len()];
        for matrix in self.sde_matrices.chunks_exact_mut(log_std.len().max(1)) {
            for (w, &l) in matrix.iter_mut().zip(log_std) {
                *w = self.rng.normal() * libm::expf(l);
            }
        }
    }

    /// After the transition that completed slot `filled − 1`: the next
    /// exploration matrices if the next round starts a sampling interval
    /// (a rollout's first round draws them after the update, from its
    /// standard deviations, as SB3 does at each rollout's start).
    fn resample_sde_if_due(&mut self) {
        let Some(sde) = self.cfg.sde.filter(|_| self.cfg.sde_latent() > 0) else {
            return;
        };
        if !self.filled.is_multiple_of(self.cfg.n_envs) || self.update_due() {
            return;
        }
        let step = self.filled / self.cfg.n_envs;
        let freq = sde.sample_freq as usize;
        if freq > 0 && step.is_multiple_of(freq) {
            self.draw_sde_matrices();
        }
    }

    /// gSDE's features of the observation just passed through the actor
    /// (`actor_of_one`): its last hidden layer, in the actor's scratch.
    fn sde_features_of_one(&self) -> &[f32] {
        let depth = self.cfg.actor.depth();
        let start = self.cfg.actor.scratch_output_start(depth - 2, 1);
        &self.actor_tape[start..start + self.cfg.sde_latent()]
    }

    /// The configuration.
    pub fn config(&self) -> &PpoConfig {
        &self.cfg
    }

    /// Steps, episodes, optimizer steps.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The actor's parameters.
    pub fn actor_params(&self) -> &[f32] {
        &self.params[..self.cfg.actor.param_count()]
    }

    /// The critic's parameters (none with `shared`).
    pub fn critic_params(&self) -> &[f32] {
        &self.params[self.cfg.actor.param_count() + self.cfg.log_std_len()..]
    }

    /// The Gaussian's log standard deviations (empty for a categorical
    /// policy).
    pub fn log_std(&self) -> &[f32] {
        let a = self.cfg.actor.param_count();
        &self.params[a..a + self.cfg.log_std_len()]
    }

    /// The observation statistics: mean and variance (`None` without
    /// normalisation).
    pub fn obs_stats(&self) -> Option<(&[f32], &[f32])> {
        self.cfg.obs_norm.map(|_| (&*self.obs_mean, &*self.obs_var))
    }

    /// The approximate KL divergence of the last update's last minibatch
    /// and the epochs it ran (fewer than `n_epochs` after an early stop).
    pub fn last_update(&self) -> (f32, u32) {
        (self.last_kl, self.last_epochs)
    }

    /// The environment whose turn it is (0 to `n_envs − 1`).
    pub fn next_env(&self) -> usize {
        self.filled % self.cfg.n_envs
    }

    /// Transitions in the current rollout.
    pub fn rollout_filled(&self) -> usize {
        self.filled
    }

    /// The value `V(s)` of an observation (normalised with the current
    /// statistics, which it does not change).
    pub fn value(&mut self, obs: &[f32]) -> Result<f32, Error> {
        self.check_obs(obs)?;
        self.normalise(obs, false);
        Ok(self.value_of_one())
    }

    fn check_obs(&self, obs: &[f32]) -> Result<(), Error> {
        check_len("observation", self.cfg.obs_dim(), obs.len())?;
        check_finite("observation", obs)
    }

    /// Writes `obs` normalised into `one_obs`, first updating the running
    /// statistics if `update`.
    fn normalise(&mut self, obs: &[f32], update: bool) {
        let Some(norm) = self.cfg.obs_norm else {
            self.one_obs.copy_from_slice(obs);
            return;
        };
        let count = self.obs_count;
        for (i, (y, &x)) in self.one_obs.iter_mut().zip(obs).enumerate() {
            let (m, v) = if update {
                running_stats(self.obs_mean[i], self.obs_var[i], x, count)
            } else {
                (self.obs_mean[i], self.obs_var[i])
            };
            let z = (x - m) / crate::linalg::simd::sqrtf(v + norm.epsilon);
            *y = z.clamp(-norm.clip, norm.clip);
        }
    }

    /// Writes the statistics `normalise(obs, true)` used (once an act that
    /// drew on them succeeded).
    fn commit_stats(&mut self, obs: &[f32]) {
        if self.cfg.obs_norm.is_none() {
            return;
        }
        let count = self.obs_count;
        for ((m, v), &x) in self
            .obs_mean
            .iter_mut()
            .zip(self.obs_var.iter_mut())
            .zip(obs)
        {
            (*m, *v) = running_stats(*m, *v, x, count);
        }
        self.obs_count = count + 1.0;
    }

    /// The actor's outputs for `one_obs`, into `one_out`.
    fn actor_of_one(&mut self) {
        let a = self.cfg.actor.param_count();
        let net = MlpRef::new(&self.cfg.actor, &self.params[..a]).expect("validated shape");
        net.predict(self.one_obs, 1, self.one_out, self.actor_tape)
            .expect("sized buffers");
    }

    /// `V` of `one_obs`.
    fn value_of_one(&mut self) -> f32 {
        if self.cfg.shared {
            self.actor_of_one();
        }
        self.value_after_actor()
    }

    /// `V` of `one_obs` once [`Ppo::actor_of_one`] has run on it: a shared
    /// network's last output, else the critic's pass.
    fn value_after_actor(&mut self) -> f32 {
        if self.cfg.shared {
            return self.one_out[self.cfg.policy_outputs()];
        }
        let start = self.cfg.actor.param_count() + self.cfg.log_std_len();
        let net = MlpRef::new(&self.cfg.critic, &self.params[start..]).expect("validated shape");
        let mut v = [0.0f32];
        net.predict(self.one_obs, 1, &mut v, self.critic_scratch)
            .expect("sized buffers");
        v[0]
    }

    /// Starts a transition: the slot's observation, value and, from the
    /// actor's outputs already in `one_out`, nothing else yet.
    fn begin(&mut self, obs: &[f32], value: f32) -> usize {
        self.commit_stats(obs);
        let slot = self.filled;
        let o = self.cfg.obs_dim();
        self.roll_obs[slot * o..(slot + 1) * o].copy_from_slice(self.one_obs);
        self.roll_values[slot] = value;
        slot
    }

    fn act_discrete(&mut self, obs: &[f32], explore: bool) -> Result<u32, Error> {
        self.check_obs(obs)?;
        if !explore {
            self.normalise(obs, false);
            self.actor_of_one();
            self.check_outputs()?;
            return Ok(argmax(&self.one_out[..self.cfg.policy_outputs()]) as u32);
        }
        self.check_room()?;
        self.normalise(obs, true);
        self.actor_of_one();
        // Everything the rollout stores is checked before anything is
        // written: a network whose outputs overflow refuses the act.
        let value = self.value_after_actor();
        if !value.is_finite() || !self.one_out.iter().all(|v| v.is_finite()) {
            return Err(Error::Diverged);
        }
        let slot = self.begin(obs, value);
        let logits = &self.one_out[..self.cfg.policy_outputs()];
        let (max, log_z) = log_normaliser(logits);
        // Inverse transform sampling over the softmax, one uniform draw.
        let u = self.rng.uniform();
        let mut cumulative = 0.0f32;
        let mut action = logits.len() - 1;
        for (i, &z) in logits.iter().enumerate() {
            cumulative += libm::expf(z - max - log_z);
            if u < cumulative {
                action = i;
                break;
            }
        }
        self.roll_actions[slot] = action as f32;
        self.roll_logp[slot] = logits[action] - max - log_z;
        self.pending = true;
        Ok(action as u32)
    }

    fn act_continuous(&mut self, obs: &[f32], out: &mut [f32], explore: bool) -> Result<(), Error> {
        let PpoPolicy::Gaussian { bounds, .. } = self.cfg.policy else {
            return Err(Error::InvalidAction);
        };
        let d = bounds.dim();
        check_len("action", d, out.len())?;
        self.check_obs(obs)?;
        if !explore {
            self.normalise(obs, false);
            self.actor_of_one();
            self.check_outputs()?;
            to_env(&self.cfg.policy, &self.one_out[..d], out);
            return Ok(());
        }
        self.check_room()?;
        self.normalise(obs, true);
        self.actor_of_one();
        let value = self.value_after_actor();
        let a = self.cfg.actor.param_count();
        let before = self.rng.clone();
        let mut logp = 0.0f32;
        let mut sample = [0.0f32; MAX_ACTION_DIM];
        if self.cfg.sde_latent() > 0 {
            // The noise φ·W of this environment's matrix, its variance
            // φ²·σ² + ε.
            self.fill_sde_var();
            let h = self.cfg.sde_latent();
            let env = self.filled % self.cfg.n_envs;
            let features = self.sde_features_of_one();
            let matrix = &self.sde_matrices[env * h * d..(env + 1) * h * d];
            for (j, s) in sample[..d].iter_mut().enumerate() {
                let noise = sde_noise(features, matrix, d, j);
                let var = sde_variance(features, self.sde_var, d, j);
                *s = self.one_out[j] + noise;
                logp += -0.5 * noise * noise / var - 0.5 * libm::logf(var) - HALF_LN_2PI;
            }
        } else {
            for (j, s) in sample[..d].iter_mut().enumerate() {
                let log_std = self.params[a + j];
                let eps = self.rng.normal();
                *s = self.one_out[j] + libm::expf(log_std) * eps;
                logp += -0.5 * eps * eps - log_std - HALF_LN_2PI;
            }
        }
        if squashes(&self.cfg.policy) {
            logp -= tanh_log_jacobian(&sample[..d]);
        }
        // Checked before anything is written; the draws are undone.
        if !value.is_finite() || !logp.is_finite() || !sample[..d].iter().all(|v| v.is_finite()) {
            self.rng = before;
            return Err(Error::Diverged);
        }
        let slot = self.begin(obs, value);
        self.roll_actions[slot * d..(slot + 1) * d].copy_from_slice(&sample[..d]);
        self.roll_logp[slot] = logp;
        to_env(&self.cfg.policy, &sample[..d], out);
        self.pending = true;
        Ok(())
    }

    /// A greedy action needs finite outputs of the actor (an overflowing
    /// network's NaN would pass the bounds' clamp): else
    /// [`Error::Diverged`], as the other agents' greedy actions.
    fn check_outputs(&self) -> Result<(), Error> {
        if self.one_out.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(Error::Diverged)
        }
    }

    /// A full rollout waits for its update before more transitions.
    fn check_room(&self) -> Result<(), Error> {
        if self.filled == self.cfg.rollout_len() {
            return Err(Error::InvalidConfig {
                field: "rollout",
                reason: "is full: call train_when_due before acting again",
            });
        }
        Ok(())
    }

    /// Completes the pending slot. `matches` says whether the transition's
    /// action is the one `act` returned.
    fn finish(
        &mut self,
        obs: &[f32],
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
        truncated: bool,
        matches: bool,
    ) -> Result<(), Error> {
        self.check_obs(obs)?;
        self.check_obs(next_obs)?;
        check_finite("reward", &[reward])?;
        if !self.pending || !matches {
            return Err(Error::InvalidAction);
        }
        let slot = self.filled;
        let last_step = slot + self.cfg.n_envs >= self.cfg.rollout_len();
        // V(s') is needed for a time limit's bootstrap, and after the last
        // step of a rollout that goes on.
        let needs_next = !terminated && (truncated || last_step);
        let next_value = if needs_next {
            self.normalise(next_obs, false);
            let v = self.value_of_one();
            if !v.is_finite() {
                return Err(Error::Diverged);
            }
            v
        } else {
            0.0
        };
        let ended = terminated || truncated;
        let env = slot % self.cfg.n_envs;
        // Reward normalisation: the return and its statistics, kept until
        // every check has passed.
        let (reward, returns) = match self.cfg.reward_norm {
            None => (reward, None),
            Some(norm) => {
                let ret = self.cfg.gamma * self.env_returns[env] + reward;
                if !ret.is_finite() {
                    return Err(Error::NonFinite("reward"));
                }
                let stats = self.return_stats.with(ret);
                let scale = crate::linalg::simd::sqrtf(stats.var + norm.epsilon);
                let scaled = (reward / scale).clamp(-norm.clip, norm.clip);
                (scaled, Some((ret, stats)))
            }
        };
        // A time limit: bootstrap from the cut-off state inside the reward.
        let reward = if truncated && !terminated {
            reward + self.cfg.gamma * next_value
        } else {
            reward
        };
        if !reward.is_finite() {
            return Err(Error::NonFinite("reward"));
        }
        if let Some((ret, stats)) = returns {
            self.env_returns[env] = if ended { 0.0 } else { ret };
            self.return_stats = stats;
        }
        self.roll_rewards[slot] = reward;
        self.roll_ends[slot] = if ended { 1.0 } else { 0.0 };
        if last_step {
            self.last_values[env] = if ended { 0.0 } else { next_value };
        }
        self.filled += 1;
        self.pending = false;
        self.counters.steps += 1;
        if ended {
            self.counters.episodes += 1;
        }
        self.resample_sde_if_due();
        Ok(())
    }

    /// Whether the rollout is full and its update due.
    pub fn update_due(&self) -> bool {
        self.filled == self.cfg.rollout_len()
    }

    /// The update if the rollout is full: its mean minibatch loss.
    pub fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        if !self.update_due() {
            return Ok(None);
        }
        let p = self.cfg.param_len();
        self.backup[..p].copy_from_slice(self.params);
        self.backup[p..].copy_from_slice(self.moments);
        let (rng, steps, counters) = (self.rng.clone(), self.adam_steps, self.counters);
        let (kl, epochs) = (self.last_kl, self.last_epochs);
        // With gSDE, a step that leaves a log standard deviation above
        // MAX_LOG_STD is refused like any other diverged update: the
        // exploration matrices drawn from it would not be finite. (Without
        // it such a policy's acts are refused, and nothing is stored.)
        let result = match self.update() {
            Ok(_) if self.cfg.sde_latent() > 0 && !self.log_std_within_bound() => {
                Err(Error::Diverged)
            }
            result => result,
        };
        match result {
            Ok(loss) => {
                self.filled = 0;
                if self.cfg.sde_latent() > 0 {
                    self.draw_sde_matrices();
                }
                Ok(Some(loss))
            }
            Err(e) => {
                self.params.copy_from_slice(&self.backup[..p]);
                self.moments.copy_from_slice(&self.backup[p..]);
                self.rng = rng;
                self.adam_steps = steps;
                self.counters = counters;
                (self.last_kl, self.last_epochs) = (kl, epochs);
                Err(e)
            }
        }
    }

    fn update(&mut self) -> Result<f32, Error> {
        let cfg = self.cfg;
        let n = cfg.rollout_len();
        gae(
            cfg.n_envs,
            cfg.n_steps,
            cfg.gamma,
            cfg.gae_lambda,
            self.roll_rewards,
            self.roll_values,
            self.roll_ends,
            self.last_values,
            self.advantages,
            self.returns,
        );
        let t = u32::try_from(self.counters.steps).unwrap_or(u32::MAX);
        let clip = cfg.clip_range.value(t);
        let optimizer = Optimizer::Adam(AdamConfig {
            learning_rate: cfg.learning_rate.value(t),
            ..cfg.adam
        });
        let mut loss = MeanLoss::default();
        let mut steps = 0u32;
        let mut epochs = 0;
        'epochs: for _ in 0..cfg.n_epochs {
            for (i, slot) in self.order.iter_mut().enumerate() {
                *slot = i as f32;
            }
            // Fisher–Yates from the last position down.
            for i in (1..n).rev() {
                let j = self.rng.index(i + 1);
                self.order.swap(i, j);
            }
            epochs += 1;
            let mut start = 0;
            while start < n {
                let b = cfg.batch_size.min(n - start);
                let batch = self.minibatch(start, b, clip)?;
                self.last_kl = batch.approx_kl;
                if let Some(k) = cfg.target_kl {
                    if batch.approx_kl > 1.5 * k {
                        break 'epochs;
                    }
                }
                if cfg.max_grad_norm > 0.0 {
                    clip_global_norm(self.grads, cfg.max_grad_norm);
                }
                optimizer.step(self.params, self.grads, self.moments, &mut self.adam_steps)?;
                self.counters.updates += 1;
                loss.add(batch.loss);
                steps += 1;
                start += b;
            }
        }
        self.last_epochs = epochs;
        let mean = if steps == 0 { 0.0 } else { loss.mean() };
        if !mean.is_finite() {
            return Err(Error::Diverged);
        }
        Ok(mean)
    }

    /// The loss and gradient (into `grads`) of the `b` rollout slots at
    /// `order[start..start + b]`.
    fn minibatch(&mut self, start: usize, b: usize, clip: f32) -> Result<Minibatch, Error> {
        let cfg = self.cfg;
        // The actor's row is `w` wide: the policy's `out` outputs, then the
        // value with `shared`.
        let (o, w, out) = (cfg.obs_dim(), cfg.actor.outputs(), cfg.policy_outputs());
        for r in 0..b {
            let slot = self.order[start + r] as usize;
            self.batch_obs[r * o..(r + 1) * o]
                .copy_from_slice(&self.roll_obs[slot * o..(slot + 1) * o]);
        }
        // Advantages of the minibatch, normalised.
        let (mut mean, mut std) = (0.0f32, 1.0f32);
        if cfg.normalize_advantage && b > 1 {
            let mut sum = 0.0f32;
            for r in 0..b {
                sum += self.advantages[self.order[start + r] as usize];
            }
            mean = sum / b as f32;
            let mut sq = 0.0f32;
            for r in 0..b {
                let d = self.advantages[self.order[start + r] as usize] - mean;
                sq += d * d;
            }
            std = crate::linalg::simd::sqrtf(sq / (b - 1) as f32) + 1e-8;
        } else if cfg.normalize_advantage {
            std = 1.0;
        }

        let a_len = cfg.actor.param_count();
        let log_std_len = cfg.log_std_len();
        if cfg.sde_latent() > 0 {
            self.fill_sde_var();
        }
        let sde_var = &*self.sde_var;
        let (actor_params, rest) = self.params.split_at(a_len);
        let (log_std, critic_params) = rest.split_at(log_std_len);
        let actor = MlpRef::new(&cfg.actor, actor_params)?;
        let batch_obs = &self.batch_obs[..b * o];
        actor.forward_train(batch_obs, b, self.actor_tape, None)?;
        // The outputs, and gSDE's features (the last hidden layer), on the
        // tape.
        let depth = cfg.actor.depth();
        let tape = &*self.actor_tape;
        let at = cfg.actor.tape_output_start(depth - 1, b);
        let outputs = &tape[at..at + b * w];
        let h = cfg.sde_latent();
        let features = if h > 0 {
            let at = cfg.actor.tape_output_start(depth - 2, b);
            &tape[at..at + b * h]
        } else {
            &[][..]
        };
        let grad_out = &mut self.actor_grad_out[..b * w];
        let inv_b = 1.0 / b as f32;
        let (mut pg_sum, mut entropy_sum, mut kl_sum) = (0.0f32, 0.0f32, 0.0f32);
        let mut value_sum = 0.0f32;
        self.grads.fill(0.0);
        let (actor_grads, rest) = self.grads.split_at_mut(a_len);
        let (log_std_grads, critic_grads) = rest.split_at_mut(log_std_len);
        // gSDE's variance of each dimension of the row, computed for its
        // log-probability and used again for its gradient.
        let mut sde_vars = [0.0f32; MAX_ACTION_DIM];
        let squash = squashes(&cfg.policy);
        for r in 0..b {
            let slot = self.order[start + r] as usize;
            let advantage = (self.advantages[slot] - mean) / std;
            let old_logp = self.roll_logp[slot];
            let row = &outputs[r * w..r * w + out];
            let g = &mut grad_out[r * w..(r + 1) * w];
            // The categorical normaliser, once per row (the gradient reuses it).
            let (max, log_z) = match cfg.policy {
                PpoPolicy::Categorical => log_normaliser(row),
                PpoPolicy::Gaussian { .. } => (0.0, 0.0),
            };
            let (logp, entropy) = match cfg.policy {
                PpoPolicy::Categorical => {
                    let action = self.roll_actions[slot] as usize;
                    let mut entropy = 0.0f32;
                    for &z in row {
                        let lp = z - max - log_z;
                        entropy -= libm::expf(lp) * lp;
                    }
                    (row[action] - max - log_z, entropy)
                }
                PpoPolicy::Gaussian { bounds, .. } if h > 0 => {
                    let d = bounds.dim();
                    let actions = &self.roll_actions[slot * d..(slot + 1) * d];
                    let phi = &features[r * h..(r + 1) * h];
                    let (mut logp, mut entropy) = (0.0f32, 0.0f32);
                    for j in 0..d {
                        let var = sde_variance(phi, sde_var, d, j);
                        sde_vars[j] = var;
                        let diff = actions[j] - row[j];
                        let half_ln_var = 0.5 * libm::logf(var);
                        logp += -0.5 * diff * diff / var - half_ln_var - HALF_LN_2PI;
                        entropy += 0.5 + HALF_LN_2PI + half_ln_var;
                    }
                    (logp, entropy)
                }
                PpoPolicy::Gaussian { bounds, .. } => {
                    let d = bounds.dim();
                    let actions = &self.roll_actions[slot * d..(slot + 1) * d];
                    let (mut logp, mut entropy) = (0.0f32, 0.0f32);
                    for j in 0..d {
                        let z = (actions[j] - row[j]) * libm::expf(-log_std[j]);
                        logp += -0.5 * z * z - log_std[j] - HALF_LN_2PI;
                        entropy += 0.5 + HALF_LN_2PI + log_std[j];
                    }
                    (logp, entropy)
                }
            };
            // Squashed: the Jacobian of the stored sample (a constant of
            // the parameters), and SB3's estimate of the entropy, −log π.
            let (logp, entropy) = if squash {
                let d = cfg.action_width();
                let logp = logp - tanh_log_jacobian(&self.roll_actions[slot * d..(slot + 1) * d]);
                (logp, -logp)
            } else {
                (logp, entropy)
            };
            let log_ratio = logp - old_logp;
            let ratio = libm::expf(log_ratio);
            let unclipped = ratio * advantage;
            let clipped = ratio.clamp(1.0 - clip, 1.0 + clip) * advantage;
            pg_sum += -unclipped.min(clipped);
            entropy_sum += entropy;
            kl_sum += (ratio - 1.0) - log_ratio;
            // dL/d logp of this row: the surrogate's, through the ratio.
            let d_logp = if unclipped <= clipped {
                -advantage * ratio * inv_b
            } else {
                0.0
            };
            // dL/d entropy of this row: −ent_coef / b. Squashed, the
            // entropy is −log π, so it moves dL/d logp instead, and the
            // closed form's own terms below are left out.
            let (d_logp, d_entropy) = if squash {
                (d_logp + cfg.ent_coef * inv_b, 0.0)
            } else {
                (d_logp, -cfg.ent_coef * inv_b)
            };
            match cfg.policy {
                PpoPolicy::Categorical => {
                    let action = self.roll_actions[slot] as usize;
                    for (i, (gi, &z)) in g.iter_mut().zip(row).enumerate() {
                        let lp = z - max - log_z;
                        let p = libm::expf(lp);
                        let onehot = if i == action { 1.0 } else { 0.0 };
                        // dH/dz_i = −p_i (ln p_i + H).
                        *gi = d_logp * (onehot - p) + d_entropy * (-p * (lp + entropy));
                    }
                }
                PpoPolicy::Gaussian { bounds, .. } if h > 0 => {
                    // The variance s² = φ²·σ² + ε of each dimension: d logp/ds²
                    // = diff²/(2s⁴) − 1/(2s²), dH/ds² = 1/(2s²), and
                    // ds²/d ln σᵢⱼ = 2 φᵢ² σᵢⱼ² (φ a constant, as SB3's).
                    let d = bounds.dim();
                    let actions = &self.roll_actions[slot * d..(slot + 1) * d];
                    let phi = &features[r * h..(r + 1) * h];
                    for j in 0..d {
                        let var = sde_vars[j];
                        let diff = actions[j] - row[j];
                        g[j] = d_logp * diff / var;
                        let d_var = d_logp * (0.5 * diff * diff / (var * var) - 0.5 / var)
                            + d_entropy * (0.5 / var);
                        for (i, &f) in phi.iter().enumerate() {
                            let k = i * d + j;
                            log_std_grads[k] += d_var * 2.0 * (f * f) * sde_var[k];
                        }
                    }
                }
                PpoPolicy::Gaussian { bounds, .. } => {
                    let d = bounds.dim();
                    let actions = &self.roll_actions[slot * d..(slot + 1) * d];
                    for j in 0..d {
                        let inv_var = libm::expf(-2.0 * log_std[j]);
                        let diff = actions[j] - row[j];
                        g[j] = d_logp * diff * inv_var;
                        log_std_grads[j] += d_logp * (diff * diff * inv_var - 1.0) + d_entropy;
                    }
                }
            }
            if cfg.shared {
                let v = outputs[r * w + out];
                let (sq, dv) =
                    value_term(&cfg, v, self.returns[slot], self.roll_values[slot], inv_b);
                value_sum += sq;
                g[out] = dv;
            }
        }
        actor.backward(
            batch_obs,
            b,
            self.actor_tape,
            grad_out,
            Some(actor_grads),
            None,
        )?;

        if !cfg.shared {
            let critic = MlpRef::new(&cfg.critic, critic_params)?;
            let values = critic.forward_train(batch_obs, b, self.critic_tape, None)?;
            let critic_out = &mut self.critic_grad_out[..b];
            for r in 0..b {
                let slot = self.order[start + r] as usize;
                let (target, old) = (self.returns[slot], self.roll_values[slot]);
                let (sq, dv) = value_term(&cfg, values[r], target, old, inv_b);
                value_sum += sq;
                critic_out[r] = dv;
            }
            critic.backward(
                batch_obs,
                b,
                self.critic_tape,
                critic_out,
                Some(critic_grads),
                None,
            )?;
        }

        let loss = (pg_sum - cfg.ent_coef * entropy_sum + cfg.vf_coef * value_sum) * inv_b;
        if !loss.is_finite() {
            return Err(Error::Diverged);
        }
        Ok(Minibatch {
            loss,
            approx_kl: kl_sum * inv_b,
        })
    }

    /// Ends an episode the caller abandons: the transitions so far stay
    /// in the rollout; a pending action is dropped.
    pub fn end_episode(&mut self) {
        self.pending = false;
        self.counters.episodes += 1;
    }
}

/// ½ ln 2π.
const HALF_LN_2PI: f32 = 0.918_938_5;

/// The largest log standard deviation a Gaussian policy starts from or an
/// update may leave: the generator's normal draws ([`crate::Rng::normal`])
/// are below 6 in magnitude, so gSDE's exploration matrices (`ε·e^log σ`)
/// stay finite below `ln(f32::MAX / 6) ≈ 86.9`.
const MAX_LOG_STD: f32 = 86.0;

/// gSDE's noise `Σᵢ φᵢ·W[i, j]` of action dimension `j` (of `d`), from
/// the features `φ` and an exploration matrix `W` (`latent × d`).
fn sde_noise(features: &[f32], matrix: &[f32], d: usize, j: usize) -> f32 {
    let mut noise = 0.0f32;
    for (i, &f) in features.iter().enumerate() {
        noise += f * matrix[i * d + j];
    }
    noise
}

/// gSDE's variance `Σᵢ φᵢ²·σ[i, j]² + ε` of action dimension `j` (of
/// `d`), from the features `φ` and `σ²` (`latent × d`).
fn sde_variance(features: &[f32], sq_std: &[f32], d: usize, j: usize) -> f32 {
    let mut var = 0.0f32;
    for (i, &f) in features.iter().enumerate() {
        var += (f * f) * sq_std[i * d + j];
    }
    var + SDE_EPSILON
}

/// `(max, ln Σ exp(z − max))`.
fn log_normaliser(z: &[f32]) -> (f32, f32) {
    let max = z.iter().fold(f32::NEG_INFINITY, |m, &v| m.max(v));
    let mut sum = 0.0f32;
    for &v in z {
        sum += libm::expf(v - max);
    }
    (max, libm::logf(sum))
}

/// The first index of the largest value.
fn argmax(z: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in z.iter().enumerate() {
        if v > z[best] {
            best = i;
        }
    }
    best
}

/// One row's squared value error and `dL/dV` (the value loss's
/// `vf_coef · mean((V − R)²)`, its prediction clipped to within
/// `clip_range_vf` of the rollout's value, whose gradient is then 0 outside
/// it, as SB3's).
fn value_term(cfg: &PpoConfig, v: f32, target: f32, old: f32, inv_b: f32) -> (f32, f32) {
    let (predicted, passes) = match cfg.clip_range_vf {
        Some(c) => {
            let delta = v - old;
            (old + delta.clamp(-c, c), delta > -c && delta < c)
        }
        None => (v, true),
    };
    let err = predicted - target;
    let grad = if passes {
        cfg.vf_coef * 2.0 * err * inv_b
    } else {
        0.0
    };
    (err * err, grad)
}

/// The environment's action of a Gaussian's sample (or mean): clipped to
/// the bounds, or squashed by `tanh` onto them.
fn to_env(policy: &PpoPolicy, sample: &[f32], out: &mut [f32]) {
    let PpoPolicy::Gaussian { bounds, squash, .. } = policy else {
        return;
    };
    if *squash {
        let mut unit = [0.0f32; MAX_ACTION_DIM];
        for (u, &s) in unit.iter_mut().zip(sample) {
            *u = libm::tanhf(s);
        }
        bounds.to_env(&unit[..sample.len()], out);
        return;
    }
    for ((o, &s), (&lo, &hi)) in out
        .iter_mut()
        .zip(sample)
        .zip(bounds.low().iter().zip(bounds.high()))
    {
        *o = s.max(lo).min(hi);
    }
}

/// Whether a policy squashes its samples by `tanh`.
const fn squashes(policy: &PpoPolicy) -> bool {
    matches!(policy, PpoPolicy::Gaussian { squash: true, .. })
}

/// `Σ ln(1 − tanh²u + 10⁻⁶)`, what squashing subtracts from a sample's
/// Gaussian log-probability (SB3's `TanhBijector`, its epsilon).
fn tanh_log_jacobian(u: &[f32]) -> f32 {
    u.iter()
        .map(|&u| {
            let t = libm::tanhf(u);
            libm::logf(1.0 - t * t + 1e-6)
        })
        .sum()
}

impl<'m> Agent<'m> for Ppo<'m> {
    type Config = PpoConfig;
    const NAME: &'static str = "PPO";
    fn mem_len(cfg: &PpoConfig) -> usize {
        Ppo::mem_len(cfg)
    }
    fn new(cfg: PpoConfig, mem: &'m mut [f32], seed: u64) -> Result<Self, Error> {
        Ppo::new(cfg, mem, seed)
    }
    fn validate(cfg: &PpoConfig) -> Result<(), Error> {
        cfg.validate()
    }
    fn spaces(cfg: &PpoConfig) -> (usize, ActionSpace) {
        (cfg.obs_dim(), cfg.action_space())
    }
    fn config(&self) -> &PpoConfig {
        &self.cfg
    }
    fn counters(&self) -> Counters {
        self.counters
    }
    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        Ppo::train_when_due(self)
    }
    fn end_episode(&mut self) {
        Ppo::end_episode(self)
    }
}

impl Checkpoint for Ppo<'_> {
    fn saved_len(&self) -> Result<usize, Error> {
        Ppo::saved_len(self)
    }
    fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        Ppo::save(self, out)
    }
    fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
        Ppo::load(self, bytes)
    }
    fn policy(&self) -> Option<(&MlpShape, &[f32])> {
        Some((&self.cfg.actor, self.actor_params()))
    }
    fn policy_acts_alone(&self) -> bool {
        self.cfg.obs_norm.is_none()
            && !self.cfg.shared
            && matches!(self.cfg.policy, PpoPolicy::Categorical)
    }
}

/// A categorical PPO; a Gaussian one refuses these calls with
/// [`Error::InvalidAction`].
impl<'m> DiscreteAgent<'m> for Ppo<'m> {
    fn act(&mut self, obs: &[f32]) -> Result<u32, Error> {
        self.require_categorical()?;
        self.act_discrete(obs, true)
    }
    fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        self.require_categorical()?;
        self.act_discrete(obs, false)
    }
    fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error> {
        self.require_categorical()?;
        if t.action as usize >= self.cfg.policy_outputs() {
            return Err(Error::InvalidAction);
        }
        let matches = self.pending && self.roll_actions[self.filled] == t.action as f32;
        self.finish(
            t.obs,
            t.reward,
            t.next_obs,
            t.terminated,
            t.truncated,
            matches,
        )
    }
}

/// A Gaussian PPO; a categorical one refuses these calls with
/// [`Error::InvalidAction`].
impl<'m> ContinuousAgent<'m> for Ppo<'m> {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.act_continuous(obs, action, true)
    }
    fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.act_continuous(obs, action, false)
    }
    fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
        let PpoPolicy::Gaussian { bounds, .. } = self.cfg.policy else {
            return Err(Error::InvalidAction);
        };
        let d = bounds.dim();
        check_len("action", d, t.action.len())?;
        check_finite("action", t.action)?;
        if !bounds.contains(t.action) {
            return Err(Error::InvalidAction);
        }
        let matches = self.pending && {
            let mut sent = [0.0f32; MAX_ACTION_DIM];
            let slot = self.filled;
            to_env(
                &self.cfg.policy,
                &self.roll_actions[slot * d..(slot + 1) * d],
                &mut sent[..d],
            );
            sent[..d]
                .iter()
                .zip(t.action)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        };
        self.finish(
            t.obs,
            t.reward,
            t.next_obs,
            t.terminated,
            t.truncated,
            matches,
        )
    }
}

/// The agent's state as its checkpoint writes and reads it.
pub(crate) struct StateMut<'s> {
    pub(crate) params: &'s mut [f32],
    pub(crate) moments: &'s mut [f32],
    pub(crate) obs_mean: &'s mut [f32],
    pub(crate) obs_var: &'s mut [f32],
    /// Observations, actions, log-probabilities, values, rewards, episode
    /// ends, last values.
    pub(crate) rollout: [&'s mut [f32]; 7],
    pub(crate) filled: &'s mut usize,
    pub(crate) pending: &'s mut bool,
    pub(crate) adam_steps: &'s mut u32,
    pub(crate) rng: &'s mut Rng,
    pub(crate) obs_count: &'s mut f64,
    pub(crate) env_returns: &'s mut [f32],
    pub(crate) return_stats: &'s mut RunningStats,
    pub(crate) sde_matrices: &'s mut [f32],
    pub(crate) last_kl: &'s mut f32,
    pub(crate) last_epochs: &'s mut u32,
    pub(crate) counters: &'s mut Counters,
}

/// For `persist`.
impl<'a> Ppo<'a> {
    pub(crate) fn all_params(&self) -> &[f32] {
        self.params
    }
    pub(crate) fn moments(&self) -> &[f32] {
        self.moments
    }
    pub(crate) fn adam_steps(&self) -> u32 {
        self.adam_steps
    }
    pub(crate) fn raw_obs_stats(&self) -> (&[f32], &[f32]) {
        (self.obs_mean, self.obs_var)
    }
    pub(crate) fn pending(&self) -> bool {
        self.pending
    }
    pub(crate) fn rng(&self) -> &Rng {
        &self.rng
    }
    pub(crate) fn obs_count(&self) -> f64 {
        self.obs_count
    }
    pub(crate) fn returns(&self) -> (&[f32], RunningStats) {
        (self.env_returns, self.return_stats)
    }
    pub(crate) fn sde_matrices(&self) -> &[f32] {
        self.sde_matrices
    }
    pub(crate) fn rollout_actions(&self) -> &[f32] {
        self.roll_actions
    }
    pub(crate) fn rollout_parts(&self) -> [&[f32]; 7] {
        [
            self.roll_obs,
            self.roll_actions,
            self.roll_logp,
            self.roll_values,
            self.roll_rewards,
            self.roll_ends,
            self.last_values,
        ]
    }
    pub(crate) fn state_mut(&mut self) -> StateMut<'_> {
        StateMut {
            params: self.params,
            moments: self.moments,
            obs_mean: self.obs_mean,
            obs_var: self.obs_var,
            rollout: [
                self.roll_obs,
                self.roll_actions,
                self.roll_logp,
                self.roll_values,
                self.roll_rewards,
                self.roll_ends,
                self.last_values,
            ],
            filled: &mut self.filled,
            pending: &mut self.pending,
            adam_steps: &mut self.adam_steps,
            rng: &mut self.rng,
            obs_count: &mut self.obs_count,
            env_returns: self.env_returns,
            return_stats: &mut self.return_stats,
            sde_matrices: self.sde_matrices,
            last_kl: &mut self.last_kl,
            last_epochs: &mut self.last_epochs,
            counters: &mut self.counters,
        }
    }
}

impl Ppo<'_> {
    fn require_categorical(&self) -> Result<(), Error> {
        match self.cfg.policy {
            PpoPolicy::Categorical => Ok(()),
            PpoPolicy::Gaussian { .. } => Err(Error::InvalidAction),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;
    use std::vec::Vec;

    fn small(policy: PpoPolicy, outputs: usize) -> PpoConfig {
        PpoConfig {
            actor: MlpShape::new(3)
                .dense(8, Activation::Tanh)
                .dense(outputs, Activation::Linear),
            critic: MlpShape::new(3)
                .dense(8, Activation::Tanh)
                .dense(1, Activation::Linear),
            policy,
            n_envs: 2,
            n_steps: 8,
            batch_size: 16,
            n_epochs: 4,
            gamma: 0.9,
            gae_lambda: 0.95,
            clip_range: Schedule::Constant(0.2),
            ent_coef: 0.1,
            learning_rate: Schedule::Constant(3e-3),
            ..PpoConfig::default()
        }
    }

    #[test]
    fn observations_near_f32_max_keep_the_statistics_finite() {
        // Found by the ffi_ppo fuzz target: two exploring acts on
        // observations of ±3·10³⁸ made the running variance infinite.
        let cfg = PpoConfig {
            obs_norm: Some(ObsNorm::default()),
            ..small(PpoPolicy::Categorical, 2)
        };
        let mut mem = vec![0.0; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 1).unwrap();
        for obs in [[3e38f32, -3e38, 0.0], [-3e38, 3e38, f32::MAX]] {
            DiscreteAgent::act(&mut agent, &obs).unwrap();
            agent.end_episode();
        }
        let (mean, var) = agent.obs_stats().unwrap();
        assert!(mean.iter().chain(var).all(|v| v.is_finite()));
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        let n = agent.save(&mut bytes).unwrap();
        crate::persist::inspect(&bytes[..n]).unwrap();
    }

    #[test]
    fn an_act_whose_network_overflows_is_refused_and_changes_nothing() {
        // Found by the ffi_ppo fuzz target: weights near f32::MAX made the
        // logits infinite, and the act stored them in the rollout.
        // The greedy acts too (a squashed mean of NaN, found by ffi_ppo,
        // came out of the bounds' clamp as NaN).
        for policy in [PpoPolicy::Categorical, gaussian(), squashed()] {
            let outputs = if policy == PpoPolicy::Categorical {
                3
            } else {
                2
            };
            let cfg = PpoConfig {
                obs_norm: Some(ObsNorm::default()),
                ..small(policy, outputs)
            };
            let mut mem = vec![0.0; Ppo::mem_len(&cfg)];
            let mut agent = Ppo::new(cfg, &mut mem, 1).unwrap();
            let a = agent.cfg.actor.param_count();
            agent.params[..a].fill(1e38);
            let mut before = vec![0u8; agent.saved_len().unwrap()];
            agent.save(&mut before).unwrap();
            let obs = [1.0f32, -1.0, 0.5];
            let refused = if policy == PpoPolicy::Categorical {
                [
                    DiscreteAgent::act(&mut agent, &obs).map(|_| ()),
                    DiscreteAgent::act_greedy(&mut agent, &obs).map(|_| ()),
                ]
            } else {
                [
                    ContinuousAgent::act(&mut agent, &obs, &mut [0.0; 2]),
                    ContinuousAgent::act_greedy(&mut agent, &obs, &mut [0.0; 2]),
                ]
            };
            assert_eq!(refused, [Err(Error::Diverged); 2]);
            let mut after = vec![0u8; before.len()];
            agent.save(&mut after).unwrap();
            assert!(before == after, "a refused act changed the agent");
        }
    }

    fn gaussian() -> PpoPolicy {
        PpoPolicy::Gaussian {
            bounds: ActionBounds::symmetric(2, 1.0),
            log_std_init: -0.5,
            squash: false,
        }
    }

    fn squashed() -> PpoPolicy {
        PpoPolicy::Gaussian {
            bounds: ActionBounds::new(&[-2.0, 0.0], &[2.0, 3.0]).unwrap(),
            log_std_init: -0.5,
            squash: true,
        }
    }

    fn obs_at(t: usize) -> [f32; 3] {
        let x = libm::sinf(t as f32 * 0.7);
        [x, libm::cosf(t as f32 * 1.3), 1.0]
    }

    fn transition<'t, A>(
        obs: &'t [f32],
        next: &'t [f32],
        action: A,
        t: usize,
    ) -> Transition<'t, A> {
        Transition {
            obs,
            action,
            reward: obs[0],
            next_obs: next,
            terminated: t % 5 == 4,
            truncated: t % 7 == 6,
        }
    }

    /// Fills the rollout with acting, each transition ending at random.
    fn fill(agent: &mut Ppo<'_>) {
        let mut action = [0.0f32; 2];
        for t in 0..agent.cfg.rollout_len() {
            let (obs, next) = (obs_at(t), obs_at(t + 1));
            match agent.cfg.policy {
                PpoPolicy::Categorical => {
                    let a = DiscreteAgent::act(agent, &obs).unwrap();
                    DiscreteAgent::observe(agent, &transition(&obs, &next, a, t)).unwrap();
                }
                PpoPolicy::Gaussian { .. } => {
                    ContinuousAgent::act(agent, &obs, &mut action).unwrap();
                    let tr = transition(&obs, &next, &action[..], t);
                    ContinuousAgent::observe(agent, &tr).unwrap();
                }
            }
        }
        assert!(agent.update_due());
    }

    /// The minibatch's gradient against central differences of its loss,
    /// on every third parameter from `from` on.
    fn gradient_check(cfg: PpoConfig) {
        gradient_check_from(cfg, 0);
    }

    fn gradient_check_from(cfg: PpoConfig, from: usize) {
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 11).unwrap();
        fill(&mut agent);
        // Move the parameters off the rollout's so that ratios differ from 1
        // (within the clip range), as in every minibatch after the first.
        for (i, p) in agent.params.iter_mut().enumerate() {
            *p += 0.01 * libm::sinf(i as f32);
        }
        let n = cfg.rollout_len();
        gae(
            cfg.n_envs,
            cfg.n_steps,
            cfg.gamma,
            cfg.gae_lambda,
            agent.roll_rewards,
            agent.roll_values,
            agent.roll_ends,
            agent.last_values,
            agent.advantages,
            agent.returns,
        );
        for (i, slot) in agent.order.iter_mut().enumerate() {
            *slot = i as f32;
        }
        let clip = 0.2;
        agent.minibatch(0, n, clip).unwrap();
        let analytic: Vec<f32> = agent.grads.to_vec();
        let h = 1e-2f32;
        let mut checked = 0;
        for i in (from..agent.params.len()).step_by(3) {
            let keep = agent.params[i];
            agent.params[i] = keep + h;
            let up = agent.minibatch(0, n, clip).unwrap().loss;
            agent.params[i] = keep - h;
            let down = agent.minibatch(0, n, clip).unwrap().loss;
            agent.params[i] = keep;
            let numeric = (up - down) / (2.0 * h);
            let scale = analytic[i].abs().max(numeric.abs()).max(1e-2);
            assert!(
                (analytic[i] - numeric).abs() / scale < 0.03,
                "parameter {i}: analytic {} numeric {numeric}",
                analytic[i]
            );
            checked += 1;
        }
        assert!(checked > 20);
    }

    #[test]
    fn categorical_gradient_matches_differences() {
        gradient_check(small(PpoPolicy::Categorical, 3));
    }

    #[test]
    fn gaussian_gradient_matches_differences() {
        gradient_check(small(gaussian(), 2));
    }

    /// One network with a value output: the value loss's gradient reaches
    /// the hidden layers with the policy's.
    #[test]
    fn shared_gradient_matches_differences() {
        for (policy, outputs) in [
            (PpoPolicy::Categorical, 3),
            (gaussian(), 2),
            (squashed(), 2),
        ] {
            let cfg = PpoConfig {
                shared: true,
                clip_range_vf: Some(0.3),
                ..small(policy, outputs + 1)
            };
            assert_eq!(cfg.critic_len(), 0);
            gradient_check(cfg);
        }
    }

    /// Squashed, the entropy bonus is the estimate `−log π`, whose
    /// gradient the differences check with the surrogate's.
    #[test]
    fn squashed_gradient_matches_differences() {
        gradient_check(small(squashed(), 2));
    }

    #[cfg(feature = "sde")]
    #[test]
    fn squashed_sde_gradient_matches_differences() {
        let cfg = PpoConfig {
            sde: Some(Sde { sample_freq: 3 }),
            ..small(squashed(), 2)
        };
        let depth = cfg.actor.depth();
        let output_layer = (cfg.actor.layer_inputs(depth - 1) + 1) * cfg.actor.outputs();
        gradient_check_from(cfg, cfg.actor.param_count() - output_layer);
    }

    /// Squashed: the environment gets `tanh` of the stored sample mapped
    /// onto the bounds, the log-probability is the Gaussian's less the
    /// Jacobian, and the greedy action is the mean's, squashed.
    #[test]
    fn squashed_actions_are_tanh_of_the_sample_on_the_bounds() {
        let cfg = small(squashed(), 2);
        let PpoPolicy::Gaussian { bounds, .. } = cfg.policy else {
            unreachable!()
        };
        let on_bounds = |u: &[f32]| -> [f32; 2] {
            core::array::from_fn(|j| {
                let (lo, hi) = (bounds.low()[j], bounds.high()[j]);
                (lo + (libm::tanhf(u[j]) + 1.0) * (0.5 * (hi - lo))).clamp(lo, hi)
            })
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 3).unwrap();
        let mut action = [0.0f32; 2];
        let a = cfg.actor.param_count();
        for t in 0..cfg.rollout_len() {
            let (obs, next) = (obs_at(t), obs_at(t + 1));
            ContinuousAgent::act_greedy(&mut agent, &obs, &mut action).unwrap();
            let mean = [agent.one_out[0], agent.one_out[1]];
            assert_eq!(action, on_bounds(&mean));
            ContinuousAgent::act(&mut agent, &obs, &mut action).unwrap();
            let u = [agent.roll_actions[2 * t], agent.roll_actions[2 * t + 1]];
            assert_eq!(action, on_bounds(&u));
            assert!(bounds.contains(&action));
            let mut expected = 0.0f32;
            for j in 0..2 {
                let log_std = agent.params[a + j];
                let z = (u[j] - mean[j]) * libm::expf(-log_std);
                let t = libm::tanhf(u[j]);
                expected += -0.5 * z * z - log_std - HALF_LN_2PI - libm::logf(1.0 - t * t + 1e-6);
            }
            let logp = agent.roll_logp[t];
            assert!((logp - expected).abs() < 1e-4, "{logp} against {expected}");
            ContinuousAgent::observe(&mut agent, &transition(&obs, &next, &action[..], t)).unwrap();
        }
    }

    #[cfg(feature = "sde")]
    /// gSDE's gradient treats its features (the actor's last hidden
    /// layer) as constants, as SB3's does: the differences agree on the
    /// parameters they do not move, the output layer's, the `latent ×
    /// dims` log standard deviations and the critic's.
    #[test]
    fn sde_gradient_matches_differences() {
        let cfg = PpoConfig {
            sde: Some(Sde { sample_freq: 3 }),
            ..small(gaussian(), 2)
        };
        assert_eq!(cfg.log_std_len(), 8 * 2);
        let depth = cfg.actor.depth();
        let output_layer = (cfg.actor.layer_inputs(depth - 1) + 1) * cfg.actor.outputs();
        gradient_check_from(cfg, cfg.actor.param_count() - output_layer);
    }

    #[cfg(feature = "sde")]
    /// gSDE's noise comes from one matrix per environment, held for
    /// `sample_freq` rounds and drawn again at each rollout's start: on a
    /// constant observation, an environment's noise (its action less the
    /// greedy one) changes exactly there.
    #[test]
    fn sde_noise_is_held_for_its_interval() {
        for freq in [0u32, 3] {
            let cfg = PpoConfig {
                sde: Some(Sde { sample_freq: freq }),
                policy: PpoPolicy::Gaussian {
                    bounds: ActionBounds::symmetric(2, 100.0),
                    log_std_init: -0.5,
                    squash: false,
                },
                ..small(gaussian(), 2)
            };
            let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
            let mut agent = Ppo::new(cfg, &mut mem, 4).unwrap();
            let obs = [0.3f32, -0.2, 1.0];
            let mut greedy = [0.0f32; 2];
            let mut action = [0.0f32; 2];
            // (rollout, step, env) → noise of the first dimension.
            let mut noise = Vec::new();
            for rollout in 0..2 {
                ContinuousAgent::act_greedy(&mut agent, &obs, &mut greedy).unwrap();
                for t in 0..cfg.rollout_len() {
                    ContinuousAgent::act(&mut agent, &obs, &mut action).unwrap();
                    noise.push((
                        rollout,
                        t / cfg.n_envs,
                        t % cfg.n_envs,
                        action[0] - greedy[0],
                    ));
                    let tr = Transition {
                        obs: &obs[..],
                        action: &action[..],
                        reward: 0.0,
                        next_obs: &obs[..],
                        terminated: false,
                        truncated: false,
                    };
                    ContinuousAgent::observe(&mut agent, &tr).unwrap();
                }
                agent.train_when_due().unwrap().unwrap();
            }
            for &(r, step, env, n) in &noise {
                let interval = if freq == 0 { 0 } else { step / freq as usize };
                for &(r2, step2, env2, n2) in &noise {
                    let interval2 = if freq == 0 { 0 } else { step2 / freq as usize };
                    if env != env2 {
                        assert_ne!(n, n2, "environments share a matrix");
                    } else if (r, interval) == (r2, interval2) {
                        assert_eq!(n, n2, "freq {freq}: noise changed inside an interval");
                    } else {
                        assert_ne!(n, n2, "freq {freq}: noise held across intervals");
                    }
                }
            }
        }
    }

    #[test]
    fn clipped_value_gradient_matches_differences() {
        let cfg = PpoConfig {
            clip_range_vf: Some(0.05),
            ..small(PpoPolicy::Categorical, 3)
        };
        gradient_check(cfg);
    }

    /// A contextual bandit: the right action is the sign of the first
    /// observation; every episode is one step.
    #[test]
    fn categorical_learns_a_contextual_bandit() {
        learns_a_contextual_bandit(false);
    }

    /// The same with one network whose third output is the value.
    #[test]
    fn a_shared_network_learns_a_contextual_bandit() {
        learns_a_contextual_bandit(true);
    }

    fn learns_a_contextual_bandit(shared: bool) {
        let cfg = PpoConfig {
            n_envs: 4,
            n_steps: 32,
            batch_size: 32,
            ent_coef: 0.0,
            shared,
            ..small(PpoPolicy::Categorical, 2 + shared as usize)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 3).unwrap();
        let mut rng = Rng::new(9);
        for _ in 0..30 * cfg.rollout_len() {
            let obs = [rng.uniform_in(-1.0, 1.0), rng.uniform_in(-1.0, 1.0), 1.0];
            let a = DiscreteAgent::act(&mut agent, &obs).unwrap();
            let right = u32::from(obs[0] < 0.0);
            let reward = if a == right { 1.0 } else { 0.0 };
            let t = Transition {
                obs: &obs,
                action: a,
                reward,
                next_obs: &obs,
                terminated: true,
                truncated: false,
            };
            DiscreteAgent::observe(&mut agent, &t).unwrap();
            agent.train_when_due().unwrap();
        }
        let mut correct = 0;
        for i in 0..200 {
            let x = -1.0 + (i as f32 + 0.5) / 100.0;
            let a = DiscreteAgent::act_greedy(&mut agent, &[x, 0.3, 1.0]).unwrap();
            correct += usize::from(a == u32::from(x < 0.0));
        }
        assert!(correct >= 190, "{correct} of 200");
        assert!(agent.counters().updates > 0);
    }

    /// One-step episodes whose best action is the bounds' centre plus
    /// `0.5·x` in each dimension.
    #[test]
    fn gaussian_learns_to_track_a_target() {
        tracks_a_target(gaussian());
    }

    #[test]
    fn squashed_gaussian_learns_to_track_a_target() {
        tracks_a_target(squashed());
    }

    fn tracks_a_target(policy: PpoPolicy) {
        let PpoPolicy::Gaussian { bounds, .. } = policy else {
            unreachable!()
        };
        let target =
            |obs: &[f32], j: usize| 0.5 * (bounds.low()[j] + bounds.high()[j]) + 0.5 * obs[j];
        let cfg = PpoConfig {
            n_envs: 4,
            n_steps: 64,
            batch_size: 64,
            n_epochs: 10,
            ent_coef: 0.0,
            learning_rate: Schedule::Constant(3e-3),
            ..small(policy, 2)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 4).unwrap();
        let mut rng = Rng::new(10);
        let mut action = [0.0f32; 2];
        for _ in 0..60 * cfg.rollout_len() {
            let obs = [rng.uniform_in(-1.0, 1.0), rng.uniform_in(-1.0, 1.0), 1.0];
            ContinuousAgent::act(&mut agent, &obs, &mut action).unwrap();
            let err: f32 = (0..2)
                .map(|j| (action[j] - target(&obs, j)) * (action[j] - target(&obs, j)))
                .sum();
            let t = Transition {
                obs: &obs,
                action: &action[..],
                reward: -err,
                next_obs: &obs,
                terminated: true,
                truncated: false,
            };
            ContinuousAgent::observe(&mut agent, &t).unwrap();
            agent.train_when_due().unwrap();
        }
        let mut worst = 0.0f32;
        for i in 0..50 {
            let obs = [-0.9 + i as f32 * 0.036, 0.9 - i as f32 * 0.036, 1.0];
            ContinuousAgent::act_greedy(&mut agent, &obs, &mut action).unwrap();
            for (j, a) in action.iter().enumerate() {
                worst = worst.max((a - target(&obs, j)).abs());
            }
        }
        assert!(worst < 0.1, "worst error {worst}");
        // The learned standard deviations shrank from e^-0.5.
        assert!(
            agent.log_std().iter().all(|&s| s < -0.5),
            "{:?}",
            agent.log_std()
        );
    }

    #[test]
    fn truncation_bootstraps_and_termination_does_not() {
        let cfg = PpoConfig {
            n_envs: 1,
            n_steps: 3,
            batch_size: 3,
            ..small(PpoPolicy::Categorical, 3)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 5).unwrap();
        let (o, next) = (obs_at(0), obs_at(1));
        let v_next = agent.value(&next).unwrap();
        for (terminated, truncated) in [(false, true), (true, false), (false, false)] {
            let a = DiscreteAgent::act(&mut agent, &o).unwrap();
            let t = Transition {
                obs: &o,
                action: a,
                reward: 1.0,
                next_obs: &next,
                terminated,
                truncated,
            };
            DiscreteAgent::observe(&mut agent, &t).unwrap();
        }
        assert_eq!(agent.roll_rewards[0], 1.0 + 0.9 * v_next);
        assert_eq!(agent.roll_rewards[1], 1.0);
        assert_eq!(&agent.roll_ends[..3], &[1.0, 1.0, 0.0]);
        // The last step of the rollout goes on: its value bootstraps GAE.
        assert_eq!(agent.last_values[0], v_next);
    }

    #[test]
    fn a_diverged_update_changes_nothing() {
        for (policy, outputs) in [
            (PpoPolicy::Categorical, 3),
            (gaussian(), 2),
            (squashed(), 2),
        ] {
            let cfg = PpoConfig {
                learning_rate: Schedule::Constant(f32::MAX),
                ..small(policy, outputs)
            };
            let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
            let mut agent = Ppo::new(cfg, &mut mem, 6).unwrap();
            fill(&mut agent);
            let (params, moments, counters) = (
                agent.params.to_vec(),
                agent.moments.to_vec(),
                agent.counters(),
            );
            let rng = agent.rng.clone();
            let saved = |agent: &Ppo<'_>| {
                let mut bytes = vec![0u8; agent.saved_len().unwrap()];
                agent.save(&mut bytes).unwrap();
                bytes
            };
            // Log-probabilities a little off the current policy's (as
            // batched and one-row products may round them), so that the
            // first minibatch's KL is not 0 before the step that diverges.
            for logp in agent.roll_logp.iter_mut() {
                *logp += 1e-3;
            }
            let before = saved(&agent);
            assert_eq!(agent.train_when_due(), Err(Error::Diverged));
            assert_eq!(agent.params, &params[..]);
            assert_eq!(agent.moments, &moments[..]);
            assert_eq!(agent.counters(), counters);
            assert_eq!(agent.rng.state(), rng.state());
            assert!(agent.update_due());
            // Every saved byte, the last update's KL and epochs too.
            assert!(
                saved(&agent) == before,
                "the refused update changed the agent"
            );
        }
    }

    /// A gSDE update that would leave a log standard deviation above
    /// `MAX_LOG_STD` (Adam's one step of 100 along a strong entropy bonus,
    /// from 40, where the policy's variances are still finite) is
    /// refused, the agent unchanged: the next exploration matrices would
    /// not be finite.
    #[test]
    #[cfg(feature = "sde")]
    fn an_update_past_the_largest_log_std_changes_nothing() {
        let cfg = PpoConfig {
            ent_coef: 1e6,
            learning_rate: Schedule::Constant(100.0),
            sde: Some(Sde { sample_freq: 0 }),
            // One step: the first, from variances still finite.
            n_epochs: 1,
            ..small(gaussian(), 2)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 6).unwrap();
        fill(&mut agent);
        let (a, d) = (agent.cfg.actor.param_count(), agent.log_std().len());
        agent.params[a..a + d].fill(40.0);
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        agent.save(&mut bytes).unwrap();
        assert_eq!(agent.train_when_due(), Err(Error::Diverged));
        let mut after = vec![0u8; bytes.len()];
        agent.save(&mut after).unwrap();
        assert!(after == bytes, "the refused update changed the agent");
        // From lower down, at a smaller rate, the same update is taken.
        agent.params[a..a + d].fill(0.0);
        agent.cfg.learning_rate = Schedule::Constant(1e-3);
        assert!(agent.train_when_due().unwrap().is_some());
        assert!(agent.log_std_within_bound());
    }

    #[test]
    fn target_kl_stops_the_epochs() {
        let cfg = PpoConfig {
            target_kl: Some(1e-6),
            n_epochs: 10,
            batch_size: 4,
            learning_rate: Schedule::Constant(1e-2),
            ..small(PpoPolicy::Categorical, 3)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 7).unwrap();
        fill(&mut agent);
        agent.train_when_due().unwrap();
        let (kl, epochs) = agent.last_update();
        assert!(kl > 1.5e-6 && epochs < 10, "kl {kl}, epochs {epochs}");
    }

    #[test]
    fn observation_statistics_follow_welford() {
        let cfg = PpoConfig {
            obs_norm: Some(ObsNorm::default()),
            ..small(PpoPolicy::Categorical, 3)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 8).unwrap();
        let xs: Vec<[f32; 3]> = (0..10).map(obs_at).collect();
        for (t, x) in xs.iter().enumerate() {
            let a = DiscreteAgent::act(&mut agent, x).unwrap();
            let tr = Transition {
                obs: x,
                action: a,
                reward: 0.0,
                next_obs: &xs[(t + 1) % 10],
                terminated: false,
                truncated: false,
            };
            DiscreteAgent::observe(&mut agent, &tr).unwrap();
        }
        let (mean, var) = agent.obs_stats().unwrap();
        // From count 1e-4 at mean 0, variance 1: almost the sample moments.
        for j in 0..2 {
            let m: f64 = xs.iter().map(|x| f64::from(x[j])).sum::<f64>() / 10.0;
            let v: f64 = xs
                .iter()
                .map(|x| (f64::from(x[j]) - m).powi(2))
                .sum::<f64>()
                / 10.0;
            assert!((f64::from(mean[j]) - m).abs() < 1e-4, "mean {j}");
            assert!(
                (f64::from(var[j]) - v).abs() < 1e-3,
                "var {j}: {} {v}",
                var[j]
            );
        }
        // Greedy acting does not move them.
        let before = (mean.to_vec(), var.to_vec());
        DiscreteAgent::act_greedy(&mut agent, &[5.0, 5.0, 5.0]).unwrap();
        let (mean, var) = agent.obs_stats().unwrap();
        assert_eq!((mean.to_vec(), var.to_vec()), before);
    }

    /// Reward normalisation against SB3's `VecNormalize` computed here in
    /// f64: per environment `R ← γR + r` (zeroed at an episode's end), a
    /// running variance of `R` from count 10⁻⁴, and the stored reward
    /// `clip(r / √(var + ε), ±clip)`, the time limit's bootstrap added
    /// after.
    #[test]
    fn rewards_are_scaled_by_the_running_return_deviation() {
        let cfg = PpoConfig {
            reward_norm: Some(RewardNorm {
                clip: 2.5,
                epsilon: 1e-8,
            }),
            ..small(PpoPolicy::Categorical, 3)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 9).unwrap();
        let (n_envs, gamma) = (cfg.n_envs, f64::from(cfg.gamma));
        let (mut returns, mut mean, mut var, mut count) = (vec![0.0f64; n_envs], 0.0, 1.0, 1e-4);
        for t in 0..cfg.rollout_len() {
            let (o, next) = (obs_at(t), obs_at(t + 1));
            // Rewards of both signs and sizes, one of them past the clip;
            // episodes of each environment end by termination or by a
            // time limit.
            let reward = [3.0f32, -0.5, 12.0, 0.25, -7.0][t % 5];
            let (terminated, truncated) = (t == 6, t == 9);
            let v_next = agent.value(&next).unwrap();
            let a = DiscreteAgent::act(&mut agent, &o).unwrap();
            let tr = Transition {
                obs: &o,
                action: a,
                reward,
                next_obs: &next,
                terminated,
                truncated,
            };
            DiscreteAgent::observe(&mut agent, &tr).unwrap();

            let env = t % n_envs;
            returns[env] = gamma * returns[env] + f64::from(reward);
            let total = count + 1.0;
            let delta = returns[env] - mean;
            mean += delta / total;
            var = (var * count + delta * delta * count / total) / total;
            count = total;
            let mut want = (f64::from(reward) / (var + 1e-8).sqrt()).clamp(-2.5, 2.5);
            if truncated {
                want += gamma * f64::from(v_next);
            }
            if terminated || truncated {
                returns[env] = 0.0;
            }
            let got = f64::from(agent.roll_rewards[t]);
            assert!((got - want).abs() < 1e-5, "step {t}: {got} against {want}");
            let stored: Vec<f64> = agent.env_returns.iter().map(|&r| f64::from(r)).collect();
            for (g, w) in stored.iter().zip(&returns) {
                assert!(
                    (g - w).abs() < 1e-4,
                    "step {t}: returns {stored:?} against {returns:?}"
                );
            }
        }
        assert!(agent.roll_rewards.contains(&2.5), "one reward was clipped");
    }

    /// A finite reward whose discounted return overflows is refused, and
    /// nothing changes; without reward normalisation the memory is what it
    /// was before the option existed (no buffer, no slack).
    #[test]
    fn a_return_that_overflows_is_refused_and_changes_nothing() {
        let cfg = PpoConfig {
            reward_norm: Some(RewardNorm::default()),
            n_envs: 1,
            batch_size: 8,
            ..small(PpoPolicy::Categorical, 3)
        };
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 10).unwrap();
        let (o, next) = (obs_at(0), obs_at(1));
        let a = DiscreteAgent::act(&mut agent, &o).unwrap();
        let first = Transition {
            obs: &o,
            action: a,
            reward: f32::MAX,
            next_obs: &next,
            terminated: false,
            truncated: false,
        };
        DiscreteAgent::observe(&mut agent, &first).unwrap();
        let a = DiscreteAgent::act(&mut agent, &o).unwrap();
        let mut pending = vec![0u8; agent.saved_len().unwrap()];
        agent.save(&mut pending).unwrap();
        let t = Transition {
            obs: &o,
            action: a,
            reward: f32::MAX,
            next_obs: &next,
            terminated: false,
            truncated: false,
        };
        assert_eq!(
            DiscreteAgent::observe(&mut agent, &t),
            Err(Error::NonFinite("reward"))
        );
        let mut after = vec![0u8; pending.len()];
        agent.save(&mut after).unwrap();
        assert!(after == pending, "a refused observe changed the agent");
        // The transition can still be completed with a reward that fits.
        let t = Transition { reward: 1.0, ..t };
        DiscreteAgent::observe(&mut agent, &t).unwrap();

        let plain = PpoConfig {
            reward_norm: None,
            ..cfg
        };
        assert_eq!(
            Ppo::mem_len(&cfg),
            Ppo::mem_len(&plain) + cfg.n_envs + crate::memory::slack(1)
        );
        // A checkpoint with returns loads only into an agent that keeps
        // them.
        let mut other_mem = vec![0.0f32; Ppo::mem_len(&plain)];
        let mut other = Ppo::new(plain, &mut other_mem, 11).unwrap();
        assert_eq!(other.load(&after), Err(Error::ShapeMismatch));
    }

    #[test]
    fn invalid_configs_are_refused() {
        PpoConfig::default().validate().unwrap();
        let good = small(PpoPolicy::Categorical, 3);
        let bad = [
            PpoConfig { n_envs: 0, ..good },
            PpoConfig {
                batch_size: 17,
                ..good
            },
            PpoConfig {
                n_epochs: 0,
                ..good
            },
            PpoConfig { gamma: 1.5, ..good },
            PpoConfig {
                gae_lambda: -0.1,
                ..good
            },
            PpoConfig {
                ent_coef: f32::NAN,
                ..good
            },
            PpoConfig {
                target_kl: Some(0.0),
                ..good
            },
            PpoConfig {
                clip_range_vf: Some(-1.0),
                ..good
            },
            PpoConfig {
                clip_range: Schedule::Constant(-0.1),
                ..good
            },
            PpoConfig {
                critic: MlpShape::new(3).dense(2, Activation::Linear),
                ..good
            },
            // Shared: the value needs its own linear output.
            PpoConfig {
                shared: true,
                ..small(PpoPolicy::Categorical, 2)
            },
            PpoConfig {
                shared: true,
                actor: MlpShape::new(3)
                    .dense(8, Activation::Tanh)
                    .dense(4, Activation::Tanh),
                ..good
            },
            PpoConfig {
                policy: gaussian(),
                ..good
            },
            // e^86.5 times a normal draw may overflow (the ffi_ppo fuzz
            // target's gSDE agent with 1.7·10³⁸ saved infinite matrices).
            PpoConfig {
                policy: PpoPolicy::Gaussian {
                    bounds: ActionBounds::symmetric(2, 1.0),
                    log_std_init: 86.5,
                    squash: false,
                },
                ..small(gaussian(), 2)
            },
            // gSDE needs a Gaussian policy, and a hidden layer for its
            // features.
            PpoConfig {
                sde: Some(Sde { sample_freq: 0 }),
                ..good
            },
            PpoConfig {
                sde: Some(Sde { sample_freq: 0 }),
                actor: MlpShape::new(3).dense(2, Activation::Linear),
                ..small(gaussian(), 2)
            },
        ];
        for cfg in bad {
            assert!(
                matches!(
                    cfg.validate(),
                    Err(Error::InvalidConfig { .. }) | Err(Error::InvalidShape(_))
                ),
                "{cfg:?}"
            );
            let mut mem = vec![0.0f32; 1 << 16];
            assert!(Ppo::new(cfg, &mut mem, 0).is_err());
        }
    }

    #[test]
    fn a_checkpoint_loads_as_the_actors_policy() {
        let cfg = small(gaussian(), 2);
        let mut mem = vec![0.0f32; Ppo::mem_len(&cfg)];
        let mut agent = Ppo::new(cfg, &mut mem, 12).unwrap();
        fill(&mut agent);
        agent.train_when_due().unwrap();
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        agent.save(&mut bytes).unwrap();
        let info = crate::persist::inspect(&bytes).unwrap();
        assert_eq!(info.kind, crate::persist::SavedKind::PpoCheckpoint);
        assert_eq!(info.shape, cfg.actor);
        let mut params = vec![0.0f32; cfg.actor.param_count()];
        crate::persist::load_policy(&bytes, &cfg.actor, &mut params).unwrap();
        assert_eq!(params, agent.actor_params());
    }

    #[test]
    fn buffers_start_on_cache_lines() {
        let cfg = small(gaussian(), 2);
        crate::memory::assert_carved_on_lines(Ppo::mem_len(&cfg), |mem| {
            let a = Ppo::new(cfg, mem, 1).unwrap();
            vec![
                a.params.as_ptr(),
                a.roll_obs.as_ptr(),
                a.actor_tape.as_ptr(),
                a.critic_scratch.as_ptr(),
            ]
        });
    }

    /// The contract every agent keeps (`src/agents/conformance.rs`), on its
    /// made-up problem.
    mod contract {
        use crate::agents::actor::ActionBounds;
        use crate::agents::conformance::*;
        use crate::agents::ppo::{ObsNorm, Ppo, PpoConfig, PpoPolicy, RewardNorm};
        use crate::nn::{Activation, MlpShape};

        fn ppo_config(policy: PpoPolicy) -> PpoConfig {
            let outputs = match policy {
                PpoPolicy::Categorical => 3,
                PpoPolicy::Gaussian { bounds, .. } => bounds.dim(),
            };
            PpoConfig {
                actor: actor(outputs, Activation::Linear),
                critic: MlpShape::new(OBS)
                    .dense(8, Activation::Tanh)
                    .dense(1, Activation::Linear),
                policy,
                n_envs: 2,
                n_steps: 16,
                batch_size: 8,
                n_epochs: 2,
                ..PpoConfig::default()
            }
        }

        #[test]
        fn keeps_the_contract() {
            keeps_discrete_contract::<Ppo<'static>>(ppo_config(PpoPolicy::Categorical), 3);
            let gaussian = PpoPolicy::Gaussian {
                bounds: ActionBounds::symmetric(2, LIMIT),
                log_std_init: 0.0,
                squash: false,
            };
            keeps_continuous_contract::<Ppo<'static>>(ppo_config(gaussian), 2);
            // With both normalisers, whose statistics the checkpoint carries.
            let normalised = PpoConfig {
                obs_norm: Some(ObsNorm::default()),
                reward_norm: Some(RewardNorm::default()),
                ..ppo_config(gaussian)
            };
            continuous_contract::<Ppo<'static>>(normalised, 2, LIMIT);
            continuous_checkpoint::<Ppo<'static>>(normalised, 2);
            // gSDE, whose exploration matrices the checkpoint carries.
            #[cfg(feature = "sde")]
            let sde = PpoConfig {
                sde: Some(crate::agents::ppo::Sde { sample_freq: 3 }),
                ..ppo_config(gaussian)
            };
            #[cfg(feature = "sde")]
            {
                continuous_contract::<Ppo<'static>>(sde, 2, LIMIT);
                continuous_checkpoint::<Ppo<'static>>(sde, 2);
            }
            // One network with the value as its last output.
            let shared = |policy, outputs: usize| PpoConfig {
                shared: true,
                actor: actor(outputs + 1, Activation::Linear),
                ..ppo_config(policy)
            };
            discrete_contract::<Ppo<'static>>(shared(PpoPolicy::Categorical, 3), 3);
            discrete_checkpoint::<Ppo<'static>>(shared(PpoPolicy::Categorical, 3));
            continuous_contract::<Ppo<'static>>(shared(gaussian, 2), 2, LIMIT);
            continuous_checkpoint::<Ppo<'static>>(shared(gaussian, 2), 2);
            // Squashed by tanh onto the bounds, with and without gSDE.
            let squashed = PpoPolicy::Gaussian {
                bounds: ActionBounds::symmetric(2, LIMIT),
                log_std_init: 0.0,
                squash: true,
            };
            continuous_contract::<Ppo<'static>>(ppo_config(squashed), 2, LIMIT);
            continuous_checkpoint::<Ppo<'static>>(ppo_config(squashed), 2);
            #[cfg(feature = "sde")]
            {
                let cfg = PpoConfig {
                    policy: squashed,
                    ..sde
                };
                continuous_contract::<Ppo<'static>>(cfg, 2, LIMIT);
                continuous_checkpoint::<Ppo<'static>>(cfg, 2);
            }
        }
    }
}
