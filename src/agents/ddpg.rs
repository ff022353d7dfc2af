//! Deep Deterministic Policy Gradient (Lillicrap et al. 2015, Algorithm 1;
//! the seed's Algorithm 4): a tanh actor scaled to the action bounds, a
//! critic `Q(s, a)` in either [`CriticShape`] form, replay, soft target
//! updates, and exploration noise.

use super::actor::{
    check_deterministic_actor, deterministic_policy_gradient, invalid, ActionBounds, DpgScratch,
    MAX_ACTION_DIM,
};
use super::noise::{EpsilonUse, Exploration, Noise, NoiseProcess};
use super::off_policy::{
    carved_slack, checked_batch_len, checked_experience_len, checked_sum, clock, experience_len,
    slack, take, too_large, Common, Experience, TrainSchedule, Trained,
};
use super::{Counters, MeanLoss, Transition};
use crate::error::check_len;
use crate::nn::loss::Regression;
use crate::nn::{Activation, CriticShape, Init, MlpRef, MlpShape};
use crate::optim::{AdamConfig, Optimizer};
use crate::replay::ReplayShape;
use crate::{Clock, Error, Rng, Schedule};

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
        self.action_bounds.validate()?;
        self.critic.validate()?;
        if self.critic.action_dim() != self.action_bounds.dim() {
            return Err(invalid(
                "critic",
                "action inputs must equal the action dimension",
            ));
        }
        check_deterministic_actor(
            &self.actor,
            self.critic.state_dim(),
            self.action_bounds.dim(),
        )?;
        self.common().validate()?;
        self.optimizer.validate()?;
        self.actor_learning_rate
            .validate("actor_learning_rate", 0.0, f32::MAX)?;
        self.critic_learning_rate
            .validate("critic_learning_rate", 0.0, f32::MAX)?;
        self.exploration.validate()?;
        if let Regression::Huber { delta } = self.loss {
            if !(delta.is_finite() && delta > 0.0) {
                return Err(invalid("loss", "Huber delta must be finite and > 0"));
            }
        }
        Layout::checked_total(self).ok_or_else(too_large)?;
        Ok(())
    }

    fn common(&self) -> Common {
        Common {
            replay_capacity: self.replay_capacity,
            batch_size: self.batch_size,
            gamma: self.gamma,
            tau: self.tau,
            train_every: self.train_every,
            gradient_steps: self.gradient_steps,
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

/// Lengths of the buffers carved out of the caller's memory, in order.
struct Layout {
    actor: usize,
    critic: usize,
    actor_tape: usize,
    critic_tape: usize,
    scratch: usize,
    batch_actions: usize,
    batch: usize,
    experience: usize,
}

impl Layout {
    const fn of(cfg: &DdpgConfig) -> Self {
        let b = cfg.batch_size;
        let (a, c) = (&cfg.actor, &cfg.critic);
        let scratch = if a.scratch_len(b) > c.scratch_len(b) {
            a.scratch_len(b)
        } else {
            c.scratch_len(b)
        };
        let replay = ReplayShape {
            capacity: cfg.replay_capacity,
            obs_dim: cfg.obs_dim(),
            action_dim: cfg.action_dim(),
        };
        Layout {
            actor: Trained::mem_len(a.param_count(), true, false, &cfg.optimizer),
            // The critic's step is staged: the actor learns through it
            // before it is taken.
            critic: Trained::mem_len(c.param_count(), true, true, &cfg.optimizer),
            actor_tape: a.tape_len(b),
            critic_tape: c.tape_len(b),
            scratch,
            batch_actions: b * cfg.action_dim(),
            batch: b,
            experience: experience_len(replay, b),
        }
    }

    /// [`Layout::total`] with every product and sum checked (`None` if the
    /// memory would not fit one slice: a large replay or batch on a 32-bit
    /// target).
    fn checked_total(cfg: &DdpgConfig) -> Option<usize> {
        let (a, c, b) = (&cfg.actor, &cfg.critic, cfg.batch_size);
        let replay = ReplayShape {
            capacity: cfg.replay_capacity,
            obs_dim: cfg.obs_dim(),
            action_dim: cfg.action_dim(),
        };
        checked_sum(&[
            Some(slack(WORK_BUFFERS)),
            Some(Trained::mem_len(
                a.param_count(),
                true,
                false,
                &cfg.optimizer,
            )),
            Some(Trained::mem_len(
                c.param_count(),
                true,
                true,
                &cfg.optimizer,
            )),
            checked_batch_len(|n| a.tape_len(n), b),
            checked_batch_len(|n| c.tape_len(n), b),
            checked_batch_len(|n| a.scratch_len(n).max(c.scratch_len(n)), b),
            b.checked_mul(2 * cfg.action_dim() + 2),
            checked_experience_len(replay, b),
        ])
    }

    const fn total(&self) -> usize {
        // Two networks; two tapes and a prediction scratch; next actions
        // and dL/da; next-state values (then targets) and dL/dQ; replay and
        // batch.
        slack(WORK_BUFFERS)
            + self.actor
            + self.critic
            + self.actor_tape
            + self.critic_tape
            + self.scratch
            + 2 * self.batch_actions
            + 2 * self.batch
            + self.experience
    }
}

/// Buffers of [`Work`], each on a cache line.
const WORK_BUFFERS: usize = 7;

/// Working buffers of an update.
#[derive(Debug)]
struct Work<'a> {
    actor_tape: &'a mut [f32],
    critic_tape: &'a mut [f32],
    scratch: &'a mut [f32],
    next_actions: &'a mut [f32],
    grad_actions: &'a mut [f32],
    targets: &'a mut [f32],
    grad_q: &'a mut [f32],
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
    // The fields that a checkpoint saves are visible to `crate::persist`.
    pub(crate) rng: Rng,
    pub(crate) noise: Noise,
    pub(crate) actor: Trained<'a>,
    pub(crate) critic: Trained<'a>,
    work: Work<'a>,
    pub(crate) experience: Experience<'a>,
    pub(crate) actor_loss: Option<f32>,
}

impl<'a> Ddpg<'a> {
    /// Floats of memory an agent with `cfg` needs (assuming `cfg` is valid;
    /// [`Ddpg::new`] checks).
    pub const fn mem_len(cfg: &DdpgConfig) -> usize {
        Layout::of(cfg).total()
    }

    /// An agent with freshly initialised networks (targets equal to them),
    /// an empty replay and a generator seeded from `seed`. `mem` must have
    /// exactly [`Ddpg::mem_len`] floats; its contents are overwritten.
    pub fn new(cfg: DdpgConfig, mem: &'a mut [f32], seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        let layout = Layout::of(&cfg);
        check_len("agent memory", layout.total(), mem.len())?;
        let mut rest = mem;
        let opt = &cfg.optimizer;
        let mut actor = Trained::carve(&mut rest, cfg.actor.param_count(), true, false, opt);
        let mut critic = Trained::carve(&mut rest, cfg.critic.param_count(), true, true, opt);
        let work = Work {
            actor_tape: take(&mut rest, layout.actor_tape),
            critic_tape: take(&mut rest, layout.critic_tape),
            scratch: take(&mut rest, layout.scratch),
            next_actions: take(&mut rest, layout.batch_actions),
            grad_actions: take(&mut rest, layout.batch_actions),
            targets: take(&mut rest, layout.batch),
            grad_q: take(&mut rest, layout.batch),
        };
        let schedule = TrainSchedule {
            batch_size: cfg.batch_size,
            learning_starts: cfg.learning_starts,
            random_steps: cfg.random_steps,
            train_every: cfg.train_every,
            gradient_steps: cfg.gradient_steps,
        };
        let experience = Experience::new(
            cfg.obs_dim(),
            cfg.action_bounds,
            cfg.replay_capacity,
            schedule,
            &mut rest,
        )?;
        debug_assert!(
            rest.len() <= carved_slack(2, WORK_BUFFERS),
            "Layout::total counts every buffer once"
        );
        let mut rng = Rng::new(seed);
        cfg.actor.init_params(actor.params, &mut rng)?;
        cfg.critic.init_params(critic.params, &mut rng)?;
        actor.init();
        critic.init();
        Ok(Self {
            cfg,
            rng,
            noise: Noise::new(cfg.exploration, cfg.action_dim())?,
            actor,
            critic,
            work,
            experience,
            actor_loss: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DdpgConfig {
        &self.cfg
    }

    /// Steps, episodes and updates so far.
    pub fn counters(&self) -> Counters {
        self.experience.counters
    }

    /// The actor's parameters.
    pub fn actor_params(&self) -> &[f32] {
        self.actor.params
    }

    /// The critic's parameters.
    pub fn critic_params(&self) -> &[f32] {
        self.critic.params
    }

    /// The target actor's parameters.
    pub fn target_actor_params(&self) -> &[f32] {
        self.actor.target
    }

    /// The target critic's parameters.
    pub fn target_critic_params(&self) -> &[f32] {
        self.critic.target
    }

    /// The replay buffer (actions in `[−1, 1]`).
    pub fn replay(&self) -> &crate::replay::Replay<'a> {
        &self.experience.replay
    }

    /// The actor's loss `−mean Q(s, μ(s))` of the last update, if any.
    pub fn actor_loss(&self) -> Option<f32> {
        self.actor_loss
    }

    /// The exploration rate now.
    pub fn epsilon(&self) -> f32 {
        let e = &self.cfg.exploration;
        e.epsilon
            .value(clock(&self.experience.counters, e.epsilon_clock))
    }

    fn learning_rates(&self) -> (f32, f32) {
        let t = clock(&self.experience.counters, self.cfg.learning_rate_clock);
        (
            self.cfg.actor_learning_rate.value(t),
            self.cfg.critic_learning_rate.value(t),
        )
    }

    /// The actor's action in `[−1, 1]` into `unit`.
    fn unit_action(&mut self, obs: &[f32], unit: &mut [f32]) -> Result<(), Error> {
        let net = MlpRef::new(&self.cfg.actor, self.actor.params)?;
        let len = self.cfg.actor.scratch_len(1);
        net.predict(obs, 1, unit, &mut self.work.scratch[..len])?;
        if crate::linalg::all_finite(unit) {
            Ok(())
        } else {
            Err(Error::Diverged)
        }
    }

    /// The greedy action `μ(s)` in environment units, into `action`.
    pub fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.experience.check_act(obs, action)?;
        let mut unit = [0.0; MAX_ACTION_DIM];
        let unit = &mut unit[..self.cfg.action_dim()];
        self.unit_action(obs, unit)?;
        self.experience.bounds.to_env(unit, action);
        Ok(())
    }

    /// An exploratory action into `action`: uniform in the bounds during
    /// [`DdpgConfig::random_steps`], else `μ(s)` plus noise, clipped to the
    /// bounds (Lillicrap et al. 2015, Algorithm 1: `a = μ(s) + N`).
    pub fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.experience.check_act(obs, action)?;
        if self.experience.in_random_phase() {
            self.experience.random_action(&mut self.rng, action);
            return Ok(());
        }
        let mut unit = [0.0; MAX_ACTION_DIM];
        let unit = &mut unit[..self.cfg.action_dim()];
        self.unit_action(obs, unit)?;
        let epsilon = self.epsilon();
        self.noise.perturb(epsilon, &mut self.rng, unit);
        self.experience.bounds.to_env(unit, action);
        Ok(())
    }

    /// Stores a transition. A terminated or truncated transition ends the
    /// episode (the counter and per-episode schedules advance, the noise
    /// process restarts). Refused, changing nothing: wrong lengths, NaN or
    /// infinite values, an action outside the bounds.
    pub fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
        if self.experience.observe(t)? {
            self.noise.reset();
        }
        Ok(())
    }

    /// Ends an episode that the caller abandons without a terminated or
    /// truncated transition.
    pub fn end_episode(&mut self) {
        self.experience.counters.episodes += 1;
        self.noise.reset();
    }

    /// Runs the updates due now and returns their mean critic loss, or
    /// `None` if none was due. An update whose losses, gradients, or new
    /// parameters or optimizer moments (actor's or critic's) would not be
    /// finite is refused with [`Error::Diverged`]: the agent is then exactly
    /// as before that update (networks, targets, optimizers, counters,
    /// generator; it and the updates after it stay due), the updates before
    /// it in the round stay applied.
    pub fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        let due = self.experience.due();
        if due == 0 {
            return Ok(None);
        }
        let mut loss = MeanLoss::default();
        for done in 0..due {
            let rng = self.rng.clone();
            match self.update() {
                Ok(l) => loss.add(l),
                Err(e) => {
                    self.rng = rng;
                    self.experience.set_due(due - done);
                    return Err(e);
                }
            }
        }
        self.experience.set_due(0);
        Ok(Some(loss.mean()))
    }

    /// One update (Lillicrap et al. 2015, Algorithm 1, inner loop); returns
    /// the critic loss.
    fn update(&mut self) -> Result<f32, Error> {
        let cfg = &self.cfg;
        let (actor_lr, critic_lr) = self.learning_rates();
        self.experience.sample(&mut self.rng)?;
        let b = cfg.batch_size;
        let batch = &self.experience.batch;
        let w = &mut self.work;
        let (actor, critic) = (&mut self.actor, &mut self.critic);

        // y = r + γ·(1 − terminated)·Q'(s', μ'(s')).
        let target_actor = MlpRef::new(&cfg.actor, actor.target)?;
        target_actor.predict(batch.next_obs, b, w.next_actions, w.scratch)?;
        cfg.critic.predict(
            critic.target,
            batch.next_obs,
            w.next_actions,
            b,
            w.targets,
            w.scratch,
        )?;
        for ((y, &r), &nd) in w
            .targets
            .iter_mut()
            .zip(&*batch.rewards)
            .zip(&*batch.not_done)
        {
            *y = r + cfg.gamma * nd * *y;
        }

        // Critic: minimise mean L(Q(s, a), y).
        let q =
            cfg.critic
                .forward_train(critic.params, batch.obs, batch.actions, b, w.critic_tape)?;
        let scale = 1.0 / b as f32;
        let mut total = 0.0;
        for ((g, &q), &y) in w.grad_q.iter_mut().zip(q).zip(&*w.targets) {
            let (value, slope) = cfg.loss.eval(q, y);
            total += value;
            *g = slope * scale;
        }
        let loss = total * scale;
        if !loss.is_finite() {
            return Err(Error::Diverged);
        }
        critic.grads.fill(0.0);
        cfg.critic.backward(
            critic.params,
            batch.obs,
            batch.actions,
            b,
            w.critic_tape,
            w.grad_q,
            Some(critic.grads),
            None,
        )?;
        // The critic's step is checked and staged, not taken: if the
        // actor's diverges, neither is.
        critic.check(&cfg.optimizer, critic_lr, cfg.max_grad_norm, true)?;

        // Actor: the deterministic policy gradient through the updated
        // critic (its staged parameters).
        actor.grads.fill(0.0);
        let mean_q = deterministic_policy_gradient(
            MlpRef::new(&cfg.actor, actor.params)?,
            &cfg.critic,
            critic.staged(),
            batch.obs,
            b,
            DpgScratch {
                actor_tape: w.actor_tape,
                critic_tape: w.critic_tape,
                grad_q: w.grad_q,
                grad_actions: w.grad_actions,
            },
            actor.grads,
        )?;
        actor.step(&cfg.optimizer, actor_lr, cfg.max_grad_norm)?;
        critic.commit(&cfg.optimizer, critic_lr);
        self.experience.counters.updates += 1;
        self.actor_loss = Some(-mean_q);

        actor.soft_update(cfg.tau);
        critic.soft_update(cfg.tau);
        Ok(loss)
    }
}

#[cfg(test)]
mod tests {
    use super::super::off_policy::point::{self, LIMIT};
    use super::*;
    use std::vec;
    use std::vec::Vec;

    impl point::Agent for Ddpg<'_> {
        fn act(&mut self, obs: &[f32], action: &mut [f32]) {
            Ddpg::act(self, obs, action).unwrap()
        }
        fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) {
            Ddpg::act_greedy(self, obs, action).unwrap()
        }
        fn observe(&mut self, t: &Transition<'_, &[f32]>) {
            Ddpg::observe(self, t).unwrap()
        }
        fn train_when_due(&mut self) -> Option<f32> {
            Ddpg::train_when_due(self).unwrap()
        }
    }

    /// A DDPG for the point problem with either critic form.
    /// Every buffer starts on a cache line, whatever the alignment of the
    /// memory: the last one carved (the replay) is aligned only if the
    /// slack counted for the skips before it sufficed.
    #[test]
    fn buffers_start_on_cache_lines() {
        let cfg = point_config(branched());
        crate::memory::assert_carved_on_lines(Ddpg::mem_len(&cfg), |mem| {
            let agent = Ddpg::new(cfg, mem, 1).unwrap();
            [
                &*agent.actor.params,
                &*agent.critic.params,
                &*agent.critic.grads,
                &*agent.work.grad_q,
                &*agent.experience.replay.obs,
            ]
            .map(<[f32]>::as_ptr)
            .to_vec()
        });
    }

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

    #[test]
    fn same_seed_same_bits() {
        // Under Miri: a few updates on a small batch (minutes, not days).
        let (cfg, steps) = if cfg!(miri) {
            (
                DdpgConfig {
                    learning_starts: 16,
                    random_steps: 16,
                    batch_size: 4,
                    ..point_config(branched())
                },
                40,
            )
        } else {
            (point_config(branched()), 600)
        };
        let run = |seed| {
            let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
            let mut agent = Ddpg::new(cfg, &mut mem, seed).unwrap();
            let losses = point::train(&mut agent, steps, 3);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (
                bits(&losses),
                bits(agent.actor_params()),
                bits(agent.target_critic_params()),
            )
        };
        let (a, b, c) = (run(7), run(7), run(8));
        assert!(!a.0.is_empty());
        assert_eq!(a, b);
        assert_ne!(a.1, c.1);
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
    fn bad_inputs_are_refused_and_change_nothing() {
        let cfg = point_config(concat());
        let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
        let mut agent = Ddpg::new(cfg, &mut mem, 4).unwrap();
        let mut action = [7.0];
        assert_eq!(
            agent.act(&[f32::NAN], &mut action),
            Err(Error::NonFinite("obs"))
        );
        assert!(matches!(
            agent.act(&[0.0, 0.0], &mut action),
            Err(Error::BufferSize { .. })
        ));
        assert!(matches!(
            agent.act_greedy(&[0.0], &mut [0.0, 0.0]),
            Err(Error::BufferSize { .. })
        ));
        assert_eq!(action, [7.0], "outputs are written only on success");
        let t = |action: &'static [f32], reward, next: &'static [f32]| Transition {
            obs: &[0.0],
            action,
            reward,
            next_obs: next,
            terminated: false,
            truncated: false,
        };
        assert_eq!(
            agent.observe(&t(&[2.5], 0.0, &[0.0])),
            Err(Error::InvalidAction)
        );
        assert_eq!(
            agent.observe(&t(&[f32::NAN], 0.0, &[0.0])),
            Err(Error::NonFinite("action"))
        );
        assert_eq!(
            agent.observe(&t(&[0.0], f32::INFINITY, &[0.0])),
            Err(Error::NonFinite("reward"))
        );
        assert!(agent.observe(&t(&[0.0, 0.0], 0.0, &[0.0])).is_err());
        assert!(agent.observe(&t(&[0.0], 0.0, &[f32::NAN])).is_err());
        assert_eq!(agent.counters(), Counters::default());
        assert_eq!(agent.replay().len(), 0);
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

    /// The checked size agrees with the one `mem_len` computes, and a
    /// memory larger than a slice can address is refused by `validate`
    /// instead of wrapping around (which a 32-bit target would do with a
    /// large C replay capacity).
    #[test]
    fn checked_size_is_the_size_and_too_large_is_refused() {
        for cfg in [
            point_config(concat()),
            point_config(branched()),
            DdpgConfig::default(),
        ] {
            assert_eq!(Layout::checked_total(&cfg), Some(Ddpg::mem_len(&cfg)));
        }
        let huge = DdpgConfig {
            replay_capacity: usize::MAX / 8,
            ..point_config(concat())
        };
        assert!(matches!(
            huge.validate(),
            Err(Error::InvalidConfig {
                field: "replay_capacity",
                ..
            })
        ));
    }

    /// Every bit of the agent's state but scratch buffers.
    fn state_bits(a: &Ddpg<'_>) -> Vec<u32> {
        let mut out: Vec<u32> = a.rng.state().iter().map(|&b| u32::from(b)).collect();
        a.actor.bits(&mut out);
        a.critic.bits(&mut out);
        a.experience.bits(&mut out);
        out.push(a.actor_loss.map_or(u32::MAX, f32::to_bits));
        out
    }

    /// An update that diverges (a reward of f32::MAX, whose loss overflows;
    /// a critic weight of f32::MAX, whose Q overflows; an actor gradient
    /// whose square overflows Adam's moment after the critic's step was
    /// checked and staged) is refused, and changes no bit of the agent:
    /// networks, targets, optimizer moments and step counts, replay,
    /// counters, the update still due, the generator. Asked again, it is
    /// refused again the same way.
    #[test]
    fn a_diverged_update_changes_nothing() {
        use super::super::off_policy::divergence::{poison_action_input, transition};
        for case in 0..3 {
            let cfg = DdpgConfig {
                learning_starts: 8,
                random_steps: 0,
                batch_size: 4,
                replay_capacity: 16,
                ..point_config(concat())
            };
            let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
            let mut agent = Ddpg::new(cfg, &mut mem, 5).unwrap();
            let reward = if case == 0 { f32::MAX } else { -0.5 };
            for _ in 0..8 {
                agent.observe(&transition(reward)).unwrap();
            }
            assert_eq!(agent.experience.due(), 1);
            match case {
                1 => agent.critic.params[0] = f32::MAX,
                2 => {
                    poison_action_input(agent.critic.params);
                }
                _ => {}
            }
            let before = state_bits(&agent);
            for _ in 0..2 {
                assert_eq!(agent.train_when_due(), Err(Error::Diverged), "case {case}");
                assert!(
                    state_bits(&agent) == before,
                    "case {case}: the agent changed"
                );
                assert_eq!(agent.experience.due(), 1);
            }
            if case == 2 {
                assert_ne!(
                    agent.critic.staged(),
                    &*agent.critic.params,
                    "staged, then dropped"
                );
            }
        }
    }

    /// An actor whose output is not finite (finite weights whose sums
    /// overflow and cancel into NaN) gives no action: `Diverged`, the output
    /// untouched.
    #[test]
    fn a_non_finite_action_is_refused() {
        let cfg = DdpgConfig {
            random_steps: 0,
            ..point_config(concat())
        };
        let mut mem = vec![0.0; Ddpg::mem_len(&cfg)];
        let mut agent = Ddpg::new(cfg, &mut mem, 5).unwrap();
        // Hidden weights of f32::MAX make every ReLU unit infinite (ReLU
        // maps NaN to 0, so they must all be positive); output weights of
        // alternating sign then add +∞ and −∞.
        let n = agent.actor.params.len();
        let outputs = agent.cfg.actor.outputs();
        let (hidden, last) = agent.actor.params.split_at_mut(n - 33 * outputs);
        hidden.fill(f32::MAX);
        for (i, w) in last.iter_mut().enumerate() {
            *w = if i % 2 == 0 { f32::MAX } else { -f32::MAX };
        }
        let mut action = [7.0];
        assert_eq!(agent.act_greedy(&[0.5], &mut action), Err(Error::Diverged));
        assert_eq!(agent.act(&[0.5], &mut action), Err(Error::Diverged));
        assert_eq!(action, [7.0]);
    }
}
