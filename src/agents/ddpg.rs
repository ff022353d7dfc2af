//! Deep Deterministic Policy Gradient (Lillicrap et al. 2015, Algorithm 1;
//! the seed's Algorithm 4): a tanh actor scaled to the action bounds, a
//! critic `Q(s, a)` in either [`CriticShape`] form, replay, soft target
//! updates, and exploration noise.
//!
//! DDPG's update is TD3's with one critic, no target policy smoothing and
//! a policy delay of 1, so [`Ddpg`] is a [`Td3`] built that way
//! (`td3::Family::Ddpg`): this file holds its configuration, its defaults
//! and its names. The determinism hashes (`examples/determinism.rs`) are
//! the same bits as when DDPG had an update of its own.

use super::actor::ActionBounds;
use super::noise::{EpsilonUse, Exploration, NoiseProcess};
use super::td3::{Family, Td3, Td3Config};
use super::{Counters, Transition};
use crate::nn::loss::Regression;
use crate::nn::{Activation, CriticShape, Init, MlpShape};
use crate::optim::{AdamConfig, Optimizer};
use crate::{Clock, Error, Schedule};

/// Hyperparameters of [`Ddpg`].
///
/// `Default` is the seed's Table III Pendulum row as its code ran it
/// (report appendices J–L and T), for Pendulum-v1's 3 observations and one
/// torque in `[−2, 2]`:
/// - actor 3 → 256 → 256 → 1 (ReLU, tanh output), critic in the seed's
///   branched form (state 3 → 16 → 32, action 1 → 32, trunk 64 → 256 → 256
///   → 1), output layers drawn from ±3·10⁻³ (Lillicrap et al. §7);
/// - Adam, actor α = 10⁻⁴ and critic α = 10⁻³, each decayed by 0.99995 per
///   episode as the code does; γ = 0.99, τ = 0.001, batch 64;
/// - replay of 10⁶ (the code's `buffer_size`; 36 MB here, and its
///   120-episode run stores only 24,000 transitions, so any capacity from
///   24,000 up behaves the same for that run);
/// - training from the 65th transition on (the code trains once its buffer
///   holds more than a batch), one update per step;
/// - exploration as the code meant it, zero-mean: with probability ε the
///   action gets unit-deviation Gaussian noise (in units of the half-range,
///   then clipped to the bounds), ε from 1 decayed by 0.993 per episode
///   with a floor of 0.01 (Table III: "1 → 0.01").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DdpgConfig {
    /// The actor `μ(s)`: observation inputs, one tanh output per action
    /// dimension.
    pub actor: MlpShape,
    /// The critic `Q(s, a)`, over normalised actions in `[−1, 1]`.
    pub critic: CriticShape,
    /// The action space.
    pub action_bounds: ActionBounds,
    /// Transitions the replay holds.
    pub replay_capacity: usize,
    /// Transitions per update.
    pub batch_size: usize,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// Soft target update rate τ in `(0, 1]`.
    pub tau: f32,
    /// The optimizer of both networks; its learning rate is replaced by the
    /// schedules below before every step.
    pub optimizer: Optimizer,
    /// The actor's learning rate.
    pub actor_learning_rate: Schedule,
    /// The critic's learning rate.
    pub critic_learning_rate: Schedule,
    /// What the learning-rate schedules count.
    pub learning_rate_clock: Clock,
    /// Exploration noise of [`Ddpg::act`].
    pub exploration: Exploration,
    /// Transitions observed before the first update.
    pub learning_starts: u64,
    /// Environment steps at the start whose actions are drawn uniformly
    /// from the bounds instead of from the actor (SB3 does this during
    /// `learning_starts`).
    pub random_steps: u64,
    /// Environment steps between training rounds (SB3's `train_freq`).
    pub train_every: u32,
    /// Updates per training round (SB3's `gradient_steps`).
    pub gradient_steps: u32,
    /// Regression loss of the critic on its target.
    pub loss: Regression,
    /// Clip each network's gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
}

/// The seed's Pendulum actor: 3 → 256 → 256 → 1.
const SEED_ACTOR: MlpShape = MlpShape::new(3)
    .dense(256, Activation::Relu)
    .dense(256, Activation::Relu)
    .dense(1, Activation::Tanh)
    .init(Init::DDPG_OUTPUT);

/// The seed's Pendulum critic (report §II.D.2; appendix T).
const SEED_CRITIC: CriticShape = CriticShape::Branched {
    state: MlpShape::new(3)
        .dense(16, Activation::Relu)
        .dense(32, Activation::Relu),
    action: MlpShape::new(1).dense(32, Activation::Relu),
    trunk: MlpShape::new(64)
        .dense(256, Activation::Relu)
        .dense(256, Activation::Relu)
        .dense(1, Activation::Linear)
        .init(Init::DDPG_OUTPUT),
};

impl Default for DdpgConfig {
    fn default() -> Self {
        Self {
            actor: SEED_ACTOR,
            critic: SEED_CRITIC,
            action_bounds: ActionBounds::symmetric(1, 2.0),
            replay_capacity: 1_000_000,
            batch_size: 64,
            gamma: 0.99,
            tau: 0.001,
            optimizer: Optimizer::Adam(AdamConfig::default()),
            actor_learning_rate: Schedule::Exponential {
                start: 1e-4,
                decay: 0.99995,
                floor: 0.0,
            },
            critic_learning_rate: Schedule::Exponential {
                start: 1e-3,
                decay: 0.99995,
                floor: 0.0,
            },
            learning_rate_clock: Clock::Episodes,
            exploration: Exploration {
                noise: NoiseProcess::Gaussian { std_dev: 1.0 },
                epsilon: Schedule::Exponential {
                    start: 1.0,
                    decay: 0.993,
                    floor: 0.01,
                },
                epsilon_clock: Clock::Episodes,
                epsilon_use: EpsilonUse::Gate,
            },
            learning_starts: 65,
            random_steps: 0,
            train_every: 1,
            gradient_steps: 1,
            loss: Regression::Mse,
            max_grad_norm: 0.0,
        }
    }
}

impl DdpgConfig {
    /// Checks every value and that the sizes fit together.
    pub fn validate(&self) -> Result<(), Error> {
        self.td3().validate_for(Family::Ddpg)
    }

    /// The TD3 configuration that runs this DDPG: one critic (the family
    /// says so), a policy delay of 1, no target noise.
    pub(crate) const fn td3(&self) -> Td3Config {
        Td3Config {
            actor: self.actor,
            critic: self.critic,
            action_bounds: self.action_bounds,
            replay_capacity: self.replay_capacity,
            batch_size: self.batch_size,
            gamma: self.gamma,
            tau: self.tau,
            optimizer: self.optimizer,
            actor_learning_rate: self.actor_learning_rate,
            critic_learning_rate: self.critic_learning_rate,
            learning_rate_clock: self.learning_rate_clock,
            exploration: self.exploration,
            learning_starts: self.learning_starts,
            random_steps: self.random_steps,
            train_every: self.train_every,
            gradient_steps: self.gradient_steps,
            policy_delay: 1,
            target_noise: 0.0,
            target_noise_clip: 0.0,
            loss: self.loss,
            max_grad_norm: self.max_grad_norm,
        }
    }

    /// Observation length.
    pub const fn obs_dim(&self) -> usize {
        self.actor.inputs()
    }

    /// Action length.
    pub const fn action_dim(&self) -> usize {
        self.action_bounds.dim()
    }
}

/// A DDPG agent over caller memory.
///
/// Actions handed to and taken from the agent are in environment units
/// (within [`DdpgConfig::action_bounds`]); the networks and the replay work
/// in `[−1, 1]`. A terminated transition cuts the bootstrap; a truncated one
/// does not.
///
/// ```
/// use rlcore::agents::ddpg::{Ddpg, DdpgConfig};
/// use rlcore::agents::Transition;
/// let cfg = DdpgConfig { replay_capacity: 1000, ..DdpgConfig::default() };
/// let mut mem = vec![0.0f32; Ddpg::mem_len(&cfg)];
/// let mut agent = Ddpg::new(cfg, &mut mem, 42).unwrap();
/// let obs = [1.0, 0.0, 0.0]; // Pendulum-v1: cos θ, sin θ, θ̇
/// let mut torque = [0.0];
/// agent.act(&obs, &mut torque).unwrap();
/// assert!((-2.0..=2.0).contains(&torque[0]));
/// let next = [0.99, 0.1, 0.5];
/// let t = Transition { obs: &obs, action: &torque[..], reward: -0.1, next_obs: &next, terminated: false, truncated: false };
/// agent.observe(&t).unwrap();
/// assert_eq!(agent.train_when_due().unwrap(), None); // learning starts at 65 transitions
/// ```
#[derive(Debug)]
pub struct Ddpg<'a> {
    cfg: DdpgConfig,
    /// The agent: `cfg.td3()` with one critic. Its fields are what a
    /// checkpoint saves.
    pub(crate) td3: Td3<'a>,
}

impl<'a> Ddpg<'a> {
    /// Floats of memory an agent with `cfg` needs (assuming `cfg` is valid;
    /// [`Ddpg::new`] checks).
    pub const fn mem_len(cfg: &DdpgConfig) -> usize {
        Td3::mem_len_for(&cfg.td3(), Family::Ddpg)
    }

    /// An agent with freshly initialised networks (targets equal to them),
    /// an empty replay and a generator seeded from `seed`. `mem` must have
    /// exactly [`Ddpg::mem_len`] floats; its contents are overwritten.
    pub fn new(cfg: DdpgConfig, mem: &'a mut [f32], seed: u64) -> Result<Self, Error> {
        let td3 = Td3::new_for(cfg.td3(), mem, seed, Family::Ddpg)?;
        Ok(Self { cfg, td3 })
    }

    /// The configuration.
    pub fn config(&self) -> &DdpgConfig {
        &self.cfg
    }

    /// Steps, episodes and updates so far.
    pub fn counters(&self) -> Counters {
        self.td3.counters()
    }

    /// The actor's parameters.
    pub fn actor_params(&self) -> &[f32] {
        self.td3.actor_params()
    }

    /// The critic's parameters.
    pub fn critic_params(&self) -> &[f32] {
        self.td3.critic_params(0)
    }

    /// The target actor's parameters.
    pub fn target_actor_params(&self) -> &[f32] {
        self.td3.target_actor_params()
    }

    /// The target critic's parameters.
    pub fn target_critic_params(&self) -> &[f32] {
        self.td3.target_critic_params(0)
    }

    /// The replay buffer (actions in `[−1, 1]`).
    pub fn replay(&self) -> &crate::replay::Replay<'a> {
        self.td3.replay()
    }

    /// The actor's loss `−mean Q(s, μ(s))` of the last update.
    pub fn actor_loss(&self) -> Option<f32> {
        self.td3.actor_loss()
    }

    /// The exploration rate now.
    pub fn epsilon(&self) -> f32 {
        self.td3.epsilon()
    }

    /// The greedy action `μ(s)` in environment units, into `action`.
    pub fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.td3.act_greedy(obs, action)
    }

    /// An exploratory action into `action`: uniform in the bounds during
    /// [`DdpgConfig::random_steps`], else `μ(s)` plus noise, clipped to the
    /// bounds (Lillicrap et al. 2015, Algorithm 1: `a = μ(s) + N`).
    pub fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.td3.act(obs, action)
    }

    /// Stores a transition. A terminated or truncated transition ends the
    /// episode (the counter and per-episode schedules advance, the noise
    /// process restarts). Refused, changing nothing: wrong lengths, NaN or
    /// infinite values, an action outside the bounds.
    pub fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
        self.td3.observe(t)
    }

    /// Ends an episode that the caller abandons without a terminated or
    /// truncated transition.
    pub fn end_episode(&mut self) {
        self.td3.end_episode()
    }

    /// Runs the updates due now (Lillicrap et al. 2015, Algorithm 1, inner
    /// loop) and returns their mean critic loss, or `None` if none was due.
    /// An update whose losses, gradients, or new parameters or optimizer
    /// moments (actor's or critic's) would not be finite is refused with
    /// [`Error::Diverged`]: the agent is then exactly as before that update
    /// (networks, targets, optimizers, counters, generator; it and the
    /// updates after it stay due), the updates before it in the round stay
    /// applied.
    pub fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        self.td3.train_when_due()
    }
}

#[cfg(test)]
mod tests {
    use super::super::off_policy::point::{self, LIMIT};
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// A DDPG for the point problem with either critic form.
    fn point_config(critic: CriticShape) -> DdpgConfig {
        DdpgConfig {
            actor: MlpShape::new(1)
                .dense(32, Activation::Relu)
                .dense(32, Activation::Relu)
                .dense(1, Activation::Tanh)
                .init(Init::DDPG_OUTPUT),
            critic,
            action_bounds: ActionBounds::symmetric(1, LIMIT),
            replay_capacity: 5000,
            batch_size: 64,
            gamma: 0.9,
            tau: 0.01,
            optimizer: Optimizer::Adam(AdamConfig::default()),
            actor_learning_rate: Schedule::Constant(1e-3),
            critic_learning_rate: Schedule::Constant(2e-3),
            learning_rate_clock: Clock::Steps,
            exploration: Exploration::gaussian(0.3),
            learning_starts: 200,
            random_steps: 200,
            ..DdpgConfig::default()
        }
    }

    fn concat() -> CriticShape {
        CriticShape::Concat {
            state_dim: 1,
            trunk: MlpShape::new(2)
                .dense(32, Activation::Relu)
                .dense(32, Activation::Relu)
                .dense(1, Activation::Linear),
        }
    }

    fn branched() -> CriticShape {
        CriticShape::Branched {
            state: MlpShape::new(1).dense(16, Activation::Relu),
            action: MlpShape::new(1).dense(16, Activation::Relu),
            trunk: MlpShape::new(32)
                .dense(32, Activation::Relu)
                .dense(1, Activation::Linear),
        }
    }

    /// Within 3,000 steps and a fixed seed, with either critic form, the
    /// greedy policy drives the point to the origin (see
    /// [`point::assert_learned`]).
    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn learns_to_drive_a_point_to_the_target() {
        for (name, critic) in [("concat", concat()), ("branched", branched())] {
            let cfg = point_config(critic);
            let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
            let mut agent = Ddpg::new(cfg, &mut mem, 1).unwrap();
            let losses = point::train(&mut agent, 3000, 2);
            assert!(!losses.is_empty() && losses.iter().all(|l| l.is_finite()));
            point::assert_learned(&mut agent, name);
        }
    }

    /// After one update, targets have moved by exactly τ towards the
    /// networks (Polyak averaging) from their initial copies.
    #[test]
    fn targets_follow_by_tau() {
        let cfg = DdpgConfig {
            tau: 0.25,
            ..point_config(concat())
        };
        let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
        let mut agent = Ddpg::new(cfg, &mut mem, 3).unwrap();
        assert_eq!(agent.actor_params(), agent.target_actor_params());
        let before: Vec<f32> = agent.target_critic_params().to_vec();
        point::train(&mut agent, 199, 1);
        assert_eq!(agent.counters().updates, 0);
        point::train(&mut agent, 1, 1);
        assert_eq!(agent.counters().updates, 1);
        for ((&t, &b), &p) in agent
            .target_critic_params()
            .iter()
            .zip(&before)
            .zip(agent.critic_params())
        {
            assert_eq!(t, 0.25 * p + 0.75 * b);
        }
    }

    /// Bootstrapping is cut by `terminated` only: a truncated transition
    /// is stored as not done.
    #[test]
    fn truncation_keeps_the_bootstrap() {
        let cfg = point_config(concat());
        let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
        let mut agent = Ddpg::new(cfg, &mut mem, 3).unwrap();
        for (terminated, truncated) in [(false, true), (true, false)] {
            agent
                .observe(&Transition {
                    obs: &[0.5],
                    action: &[1.0],
                    reward: -0.5,
                    next_obs: &[0.6],
                    terminated,
                    truncated,
                })
                .unwrap();
        }
        assert_eq!(agent.counters().episodes, 2);
        let mut o = [0.0; 2];
        let mut a = [0.0; 2];
        let (mut r, mut nd) = ([0.0; 2], [0.0; 2]);
        let mut n = [0.0; 2];
        let mut batch = crate::replay::Batch {
            obs: &mut o,
            actions: &mut a,
            rewards: &mut r,
            next_obs: &mut n,
            not_done: &mut nd,
        };
        agent.replay().gather(&[0, 1], &mut batch).unwrap();
        assert_eq!(nd, [1.0, 0.0]);
        // Actions are stored normalised: 1.0 of a ±2 range is 0.5.
        assert_eq!(a, [0.5, 0.5]);
    }

    #[test]
    fn invalid_configs_are_refused() {
        let ok = point_config(concat());
        assert!(ok.validate().is_ok());
        assert!(DdpgConfig::default().validate().is_ok());
        let cases = [
            DdpgConfig {
                batch_size: 0,
                ..ok
            },
            DdpgConfig {
                batch_size: 6000,
                ..ok
            },
            DdpgConfig { gamma: 1.5, ..ok },
            DdpgConfig { tau: 0.0, ..ok },
            DdpgConfig {
                tau: f32::NAN,
                ..ok
            },
            DdpgConfig {
                train_every: 0,
                ..ok
            },
            DdpgConfig {
                actor_learning_rate: Schedule::Constant(-1.0),
                ..ok
            },
            DdpgConfig {
                exploration: Exploration::gaussian(-1.0),
                ..ok
            },
            DdpgConfig {
                action_bounds: ActionBounds::symmetric(2, 1.0),
                ..ok
            },
            DdpgConfig {
                action_bounds: ActionBounds::symmetric(1, 0.0),
                ..ok
            },
            // The actor's output must be tanh, its inputs the critic's states.
            DdpgConfig {
                actor: MlpShape::new(1).dense(1, Activation::Linear),
                ..ok
            },
            DdpgConfig {
                actor: MlpShape::new(2).dense(1, Activation::Tanh),
                ..ok
            },
            DdpgConfig {
                loss: Regression::Huber { delta: -1.0 },
                ..ok
            },
            DdpgConfig {
                max_grad_norm: f32::INFINITY,
                ..ok
            },
        ];
        for cfg in cases {
            assert!(cfg.validate().is_err(), "{cfg:?}");
            let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
            assert!(Ddpg::new(cfg, &mut mem, 0).is_err());
        }
        let mut short = vec![0.0; Ddpg::mem_len(&ok) - 1];
        assert!(matches!(
            Ddpg::new(ok, &mut short, 0),
            Err(Error::BufferSize { .. })
        ));
    }

    /// A memory larger than a slice can address is refused by `validate`
    /// instead of wrapping around (which a 32-bit target would do with a
    /// large C replay capacity).
    #[test]
    fn too_large_is_refused() {
        // (td3.rs checks the layout for DDPG too.)
        crate::agents::assert_huge_memory_refused(|replay_capacity, batch_size| {
            DdpgConfig {
                replay_capacity,
                batch_size,
                ..point_config(concat())
            }
            .validate()
        });
    }

    // The update's mechanics (buffers on cache lines, a diverged update
    // changing nothing, a non-finite action refused) are TD3's tests, run
    // there for both families.

    /// The contract every agent keeps (`src/agents/conformance.rs`), on its
    /// made-up problem.
    mod contract {
        use crate::agents::conformance::*;
        use crate::agents::ddpg::{Ddpg, DdpgConfig};
        use crate::agents::noise::Exploration;
        use crate::nn::Activation;

        #[test]
        fn keeps_the_contract() {
            let cfg = small_actor_critic!(
                DdpgConfig,
                2,
                Activation::Tanh,
                exploration: Exploration::gaussian(0.3)
            );
            keeps_continuous_contract::<Ddpg<'static>>(cfg, 2);
        }
    }
}
