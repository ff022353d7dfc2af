//! Twin Delayed DDPG (Fujimoto et al. 2018, Algorithm 1): DDPG with two
//! critics whose minimum forms the target (clipped double Q-learning),
//! actor and target updates every `policy_delay` critic updates, and
//! clipped Gaussian noise on the target action (target policy smoothing).
//!
//! [`Td3`] is also the update DDPG runs (`Family::Ddpg`: one critic, no
//! smoothing, a policy delay of 1), so the two share every line but their
//! configurations; `ddpg.rs` holds DDPG's configuration and names.

use super::actor::{
    check_deterministic_actor, deterministic_policy_gradient, invalid, ActionBounds, DpgScratch,
    MAX_ACTION_DIM,
};
use super::noise::{Exploration, Noise};
use super::off_policy::{
    clock, experience_len, fitting, slack, sum, take, tape_lens, too_large, ActorCritic, Common,
    Networks, TrainSchedule,
};
use super::{update_round, Counters, Transition};
use crate::error::check_len;
use crate::linalg::simd::clamp;
use crate::nn::loss::Regression;
use crate::nn::{Activation, CriticShape, MlpRef, MlpShape};
use crate::optim::{AdamConfig, Optimizer};
use crate::{Clock, Error, Schedule};

/// Hyperparameters of [`Td3`].
///
/// `Default` is RL-Zoo's Pendulum preset for TD3 and DDPG (actor and
/// critic [400, 300] ReLU, γ = 0.98, replay 200,000, learning and uniform
/// random actions for the first 10,000 steps, Gaussian exploration noise
/// 0.1, learning rate 10⁻³), with Stable-Baselines3's defaults for the rest
/// (batch 256, τ = 0.005, one update per step) and Fujimoto et al.'s
/// policy delay 2, target noise 0.2 clipped at 0.5. Networks take
/// Pendulum-v1's 3 observations and its torque in `[−2, 2]`; the critic is
/// the concatenated form, as in Fujimoto et al.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Td3Config {
    /// The actor `μ(s)`: observation inputs, one tanh output per action
    /// dimension.
    pub actor: MlpShape,
    /// The shape of each of the two critics, over normalised actions.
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
    /// The optimizer of every network; its learning rate is replaced by
    /// the schedules below before every step.
    pub optimizer: Optimizer,
    /// The actor's learning rate.
    pub actor_learning_rate: Schedule,
    /// The critics' learning rate.
    pub critic_learning_rate: Schedule,
    /// What the learning-rate schedules count.
    pub learning_rate_clock: Clock,
    /// Exploration noise of [`Td3::act`].
    pub exploration: Exploration,
    /// Transitions observed before the first update.
    pub learning_starts: u64,
    /// Environment steps at the start whose actions are drawn uniformly
    /// from the bounds (Fujimoto et al.'s `start_timesteps`).
    pub random_steps: u64,
    /// Environment steps between training rounds.
    pub train_every: u32,
    /// Critic updates per training round.
    pub gradient_steps: u32,
    /// The actor and all targets are updated every `policy_delay` critic
    /// updates (Fujimoto et al.'s d).
    pub policy_delay: u32,
    /// Standard deviation σ̃ of the target policy noise, in units of the
    /// half-range.
    pub target_noise: f32,
    /// The target policy noise is clipped to `[−c, c]`.
    pub target_noise_clip: f32,
    /// Regression loss of each critic on the shared target.
    pub loss: Regression,
    /// Clip each network's gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
}

impl Default for Td3Config {
    fn default() -> Self {
        Self {
            actor: MlpShape::new(3)
                .dense(400, Activation::Relu)
                .dense(300, Activation::Relu)
                .dense(1, Activation::Tanh),
            critic: CriticShape::Concat {
                state_dim: 3,
                trunk: MlpShape::new(4)
                    .dense(400, Activation::Relu)
                    .dense(300, Activation::Relu)
                    .dense(1, Activation::Linear),
            },
            action_bounds: ActionBounds::symmetric(1, 2.0),
            replay_capacity: 200_000,
            batch_size: 256,
            gamma: 0.98,
            tau: 0.005,
            optimizer: Optimizer::Adam(AdamConfig::default()),
            actor_learning_rate: Schedule::Constant(1e-3),
            critic_learning_rate: Schedule::Constant(1e-3),
            learning_rate_clock: Clock::Steps,
            exploration: Exploration::gaussian(0.1),
            learning_starts: 10_000,
            random_steps: 10_000,
            train_every: 1,
            gradient_steps: 1,
            policy_delay: 2,
            target_noise: 0.2,
            target_noise_clip: 0.5,
            loss: Regression::Mse,
            max_grad_norm: 0.0,
        }
    }
}

impl Td3Config {
    /// Checks every value and that the sizes fit together.
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_for(Family::Td3)
    }

    /// [`Td3Config::validate`] for the agent `family` builds.
    pub(super) fn validate_for(&self, family: Family) -> Result<(), Error> {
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
        Common {
            replay_capacity: self.replay_capacity,
            batch_size: self.batch_size,
            gamma: self.gamma,
            tau: self.tau,
            train_every: self.train_every,
            gradient_steps: self.gradient_steps,
            max_grad_norm: self.max_grad_norm,
        }
        .validate()?;
        if self.policy_delay == 0 {
            return Err(invalid("policy_delay", "must be > 0"));
        }
        let nonnegative = |v: f32| v.is_finite() && v >= 0.0;
        if !nonnegative(self.target_noise) {
            return Err(invalid("target_noise", "must be finite and >= 0"));
        }
        if !nonnegative(self.target_noise_clip) {
            return Err(invalid("target_noise_clip", "must be finite and >= 0"));
        }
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
        fitting(total_len(self, family)).ok_or_else(too_large)?;
        Ok(())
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

/// The two agents this update is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Family {
    /// One critic, no target policy smoothing; the configuration's
    /// `policy_delay` is 1 (Lillicrap et al. 2015).
    Ddpg,
    /// Twin critics and target policy smoothing (Fujimoto et al. 2018).
    Td3,
}

impl Family {
    const fn twin(self) -> bool {
        matches!(self, Family::Td3)
    }
}

/// Every buffer of [`Work`], in the order [`Td3::new`] carves them, with
/// its length for `cfg`, saturating (see [`crate::memory::sum`]):
/// `next_q2` is empty without twin critics (DDPG).
const fn work_lens(cfg: &Td3Config, family: Family) -> [usize; 8] {
    let b = cfg.batch_size;
    let [actor_tape, critic_tape, scratch] = tape_lens(&cfg.actor, &cfg.critic, b);
    let actions = b.saturating_mul(cfg.action_dim());
    [
        actor_tape,
        critic_tape,
        scratch,
        actions,                    // next actions
        actions,                    // dL/da
        b,                          // the first target critic's values, then the targets
        family.twin() as usize * b, // the second target critic's values
        b,                          // dL/dQ
    ]
}

/// Buffers of [`Work`] that take a cache line's slack: `next_q2` only with
/// twin critics (an empty buffer skips nothing).
const fn work_buffers(family: Family) -> usize {
    7 + family.twin() as usize
}

/// Floats of memory for `cfg`, saturating: the actor and one or two
/// critics with their targets (the first critic's step staged: the actor
/// learns through it before it is taken), the work buffers, the replay and
/// batch.
const fn total_len(cfg: &Td3Config, family: Family) -> usize {
    sum(&[
        networks(cfg, family).mem_len(),
        sum(&work_lens(cfg, family)),
        slack(work_buffers(family)),
        experience_len(
            cfg.replay_capacity,
            cfg.obs_dim(),
            cfg.action_dim(),
            cfg.batch_size,
        ),
    ])
}

/// The networks `family` trains: the actor with its target, one or two
/// critics (the first's step staged: the actor learns through it before
/// it is taken).
const fn networks(cfg: &Td3Config, family: Family) -> Networks<'_> {
    Networks {
        actor: &cfg.actor,
        critic: &cfg.critic,
        optimizer: &cfg.optimizer,
        actor_target: true,
        twin: family.twin(),
        second_staged: false,
    }
}

/// Working buffers of an update.
#[derive(Debug)]
struct Work<'a> {
    actor_tape: &'a mut [f32],
    critic_tape: &'a mut [f32],
    scratch: &'a mut [f32],
    next_actions: &'a mut [f32],
    grad_actions: &'a mut [f32],
    targets: &'a mut [f32],
    /// Empty for DDPG.
    next_q2: &'a mut [f32],
    grad_q: &'a mut [f32],
}

/// A TD3 agent over caller memory.
///
/// Actions handed to and taken from the agent are in environment units;
/// the networks and the replay work in `[−1, 1]`. A terminated transition
/// cuts the bootstrap; a truncated one does not.
///
/// ```
/// use rlcore::agents::td3::{Td3, Td3Config};
/// use rlcore::agents::Transition;
/// use rlcore::nn::{Activation::*, CriticShape, MlpShape};
/// // RLtools' Pendulum configuration: 64-64 networks, batch 100, replay 10,000.
/// let cfg = Td3Config {
///     actor: MlpShape::new(3).dense(64, Relu).dense(64, Relu).dense(1, Tanh),
///     critic: CriticShape::Concat {
///         state_dim: 3,
///         trunk: MlpShape::new(4).dense(64, Relu).dense(64, Relu).dense(1, Linear),
///     },
///     replay_capacity: 10_000,
///     batch_size: 100,
///     gamma: 0.99,
///     learning_starts: 100,
///     random_steps: 0,
///     ..Td3Config::default()
/// };
/// let mut mem = vec![0.0f32; Td3::mem_len(&cfg)];
/// let mut agent = Td3::new(cfg, &mut mem, 6).unwrap();
/// let obs = [1.0, 0.0, 0.0];
/// let mut torque = [0.0];
/// agent.act(&obs, &mut torque).unwrap();
/// let t = Transition { obs: &obs, action: &torque[..], reward: -0.1, next_obs: &obs, terminated: false, truncated: false };
/// agent.observe(&t).unwrap();
/// assert_eq!(agent.train_when_due().unwrap(), None);
/// ```
#[derive(Debug)]
pub struct Td3<'a> {
    cfg: Td3Config,
    // The fields that a checkpoint saves are visible to `crate::persist`.
    /// The networks, experience and generator; one critic for DDPG (which
    /// is how the agent knows its family: no field more in the caller's
    /// memory).
    pub(crate) ac: ActorCritic<'a>,
    pub(crate) noise: Noise,
    work: Work<'a>,
}

impl<'a> Td3<'a> {
    /// Floats of memory an agent with `cfg` needs (assuming `cfg` is valid;
    /// [`Td3::new`] checks).
    pub const fn mem_len(cfg: &Td3Config) -> usize {
        Self::mem_len_for(cfg, Family::Td3)
    }

    /// [`Td3::mem_len`] of the agent `family` builds.
    pub(super) const fn mem_len_for(cfg: &Td3Config, family: Family) -> usize {
        total_len(cfg, family)
    }

    /// An agent with freshly initialised networks (targets equal to them),
    /// an empty replay and a generator seeded from `seed`. `mem` must have
    /// exactly [`Td3::mem_len`] floats; its contents are overwritten.
    pub fn new(cfg: Td3Config, mem: &'a mut [f32], seed: u64) -> Result<Self, Error> {
        Self::new_for(cfg, mem, seed, Family::Td3)
    }

    /// [`Td3::new`] of the agent `family` builds.
    pub(super) fn new_for(
        cfg: Td3Config,
        mem: &'a mut [f32],
        seed: u64,
        family: Family,
    ) -> Result<Self, Error> {
        cfg.validate_for(family)?;
        check_len("agent memory", total_len(&cfg, family), mem.len())?;
        let schedule = TrainSchedule {
            batch_size: cfg.batch_size,
            learning_starts: cfg.learning_starts,
            random_steps: cfg.random_steps,
            train_every: cfg.train_every,
            gradient_steps: cfg.gradient_steps,
        };
        // Before the networks: the firmware's TD3 image is 112 bytes
        // smaller than with the noise built after them.
        let noise = Noise::new(cfg.exploration, cfg.action_dim())?;
        let (ac, work) = ActorCritic::new(
            networks(&cfg, family),
            cfg.obs_dim(),
            cfg.action_bounds,
            cfg.replay_capacity,
            schedule,
            mem,
            seed,
            work_buffers(family),
            |rest| {
                // In `work_lens`'s order.
                let mut lens = work_lens(&cfg, family).into_iter();
                let mut t = || take(rest, lens.next().unwrap_or(0));
                Work {
                    actor_tape: t(),
                    critic_tape: t(),
                    scratch: t(),
                    next_actions: t(),
                    grad_actions: t(),
                    targets: t(),
                    next_q2: t(),
                    grad_q: t(),
                }
            },
        )?;
        Ok(Self {
            cfg,
            ac,
            noise,
            work,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Td3Config {
        &self.cfg
    }

    /// Steps, episodes and (critic) updates so far.
    pub fn counters(&self) -> Counters {
        self.ac.counters()
    }

    /// The actor's parameters.
    pub fn actor_params(&self) -> &[f32] {
        self.ac.actor.params
    }

    /// The target actor's parameters.
    pub fn target_actor_params(&self) -> &[f32] {
        self.ac.actor.target
    }

    /// Critic `index` (0 or 1)'s parameters.
    pub fn critic_params(&self, index: usize) -> &[f32] {
        self.ac.critic(index).params
    }

    /// Target critic `index` (0 or 1)'s parameters.
    pub fn target_critic_params(&self, index: usize) -> &[f32] {
        self.ac.critic(index).target
    }

    /// The replay buffer (actions in `[−1, 1]`).
    pub fn replay(&self) -> &crate::replay::Replay<'a> {
        &self.ac.experience.replay
    }

    /// The actor's loss `−mean Q₁(s, μ(s))` of the last actor update.
    pub fn actor_loss(&self) -> Option<f32> {
        self.ac.actor_loss
    }

    /// The exploration rate now.
    pub fn epsilon(&self) -> f32 {
        let e = &self.cfg.exploration;
        e.epsilon
            .value(clock(&self.ac.experience.counters, e.epsilon_clock))
    }

    fn unit_action(&mut self, obs: &[f32], unit: &mut [f32]) -> Result<(), Error> {
        self.ac
            .actor_row(&self.cfg.actor, obs, unit, self.work.scratch)
    }

    /// The greedy action `μ(s)` in environment units, into `action`.
    pub fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.ac.experience.check_act(obs, action)?;
        let mut unit = [0.0; MAX_ACTION_DIM];
        let unit = &mut unit[..self.cfg.action_dim()];
        self.unit_action(obs, unit)?;
        self.ac.experience.bounds.to_env(unit, action);
        Ok(())
    }

    /// An exploratory action into `action`: uniform in the bounds during
    /// [`Td3Config::random_steps`], else `μ(s)` plus noise, clipped to the
    /// bounds (Fujimoto et al. 2018, Algorithm 1: `a ~ π(s) + ε`).
    pub fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.ac.experience.check_act(obs, action)?;
        if self.ac.random_act(action) {
            return Ok(());
        }
        let mut unit = [0.0; MAX_ACTION_DIM];
        let unit = &mut unit[..self.cfg.action_dim()];
        self.unit_action(obs, unit)?;
        let epsilon = self.epsilon();
        self.noise.perturb(epsilon, &mut self.ac.rng, unit);
        self.ac.experience.bounds.to_env(unit, action);
        Ok(())
    }

    /// Stores a transition. A terminated or truncated transition ends the
    /// episode (the noise process restarts). Refused, changing nothing:
    /// wrong lengths, NaN or infinite values, an action outside the bounds.
    pub fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
        if self.ac.observe(t)? {
            self.noise.reset();
        }
        Ok(())
    }

    /// Ends an episode that the caller abandons without a terminated or
    /// truncated transition.
    pub fn end_episode(&mut self) {
        self.ac.end_episode();
        self.noise.reset();
    }

    /// Runs the updates due now and returns their mean critic loss (the sum
    /// over both critics, as SB3 reports it), or `None` if none was due. An
    /// update whose losses, gradients, or new parameters or optimizer
    /// moments (of either critic, or of the actor when it is due) would not
    /// be finite is refused with [`Error::Diverged`]: the agent is then
    /// exactly as before that update (networks, targets, optimizers,
    /// counters, generator; it and the updates after it stay due), the
    /// updates before it in the round stay applied.
    pub fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        let due = self.ac.experience.due();
        update_round(
            self,
            due,
            |a| &mut a.ac.rng,
            |a, due| a.ac.experience.set_due(due),
            Self::update,
        )
    }

    /// One critic update, and an actor and target update every
    /// `policy_delay` of them (Fujimoto et al. 2018, Algorithm 1).
    fn update(&mut self) -> Result<f32, Error> {
        let t = clock(&self.ac.experience.counters, self.cfg.learning_rate_clock);
        let (actor_lr, critic_lr) = (
            self.cfg.actor_learning_rate.value(t),
            self.cfg.critic_learning_rate.value(t),
        );
        self.ac.experience.sample(&mut self.ac.rng)?;
        let cfg = &self.cfg;
        let b = cfg.batch_size;
        let batch = &self.ac.experience.batch;
        let w = &mut self.work;
        let rng = &mut self.ac.rng;
        let (actor, critic1, critic2) = (
            &mut self.ac.actor,
            &mut self.ac.critic1,
            &mut self.ac.critic2,
        );

        // Target policy smoothing: ã = clip(μ'(s') + clip(N(0, σ̃), −c, c)),
        // clipped to the normalised bounds.
        MlpRef::new(&cfg.actor, actor.target)?.predict(
            batch.next_obs,
            b,
            w.next_actions,
            w.scratch,
        )?;
        if critic2.is_some() {
            let c = cfg.target_noise_clip;
            for a in w.next_actions.iter_mut() {
                let noise = clamp(cfg.target_noise * rng.normal(), -c, c);
                *a = (*a + noise).clamp(-1.0, 1.0);
            }
        }
        // Clipped double Q-learning: y = r + γ·(1 − terminated)·min_j Q'_j(s', ã).
        let critic = &cfg.critic;
        critic.predict(
            critic1.target,
            batch.next_obs,
            w.next_actions,
            b,
            w.targets,
            w.scratch,
        )?;
        if let Some(critic2) = critic2.as_ref() {
            critic.predict(
                critic2.target,
                batch.next_obs,
                w.next_actions,
                b,
                w.next_q2,
                w.scratch,
            )?;
            for (y, &q2) in w.targets.iter_mut().zip(&*w.next_q2) {
                *y = if *y < q2 { *y } else { q2 };
            }
        }
        for ((y, &r), &nd) in w
            .targets
            .iter_mut()
            .zip(&*batch.rewards)
            .zip(&*batch.not_done)
        {
            *y = r + cfg.gamma * nd * *y;
        }

        // Both critics regress to the same targets; they step together.
        let mut loss = 0.0;
        for net in core::iter::once(&mut *critic1).chain(critic2.as_mut()) {
            let q = critic.forward_train(net.params, batch.obs, batch.actions, b, w.critic_tape)?;
            let scale = 1.0 / b as f32;
            let mut total = 0.0;
            for ((g, &q), &y) in w.grad_q.iter_mut().zip(q).zip(&*w.targets) {
                let (value, slope) = cfg.loss.eval(q, y);
                total += value;
                *g = slope * scale;
            }
            loss += total * scale;
            net.grads.fill(0.0);
            critic.backward(
                net.params,
                batch.obs,
                batch.actions,
                b,
                w.critic_tape,
                w.grad_q,
                Some(net.grads),
                None,
            )?;
        }
        if !loss.is_finite() {
            return Err(Error::Diverged);
        }
        // Both critics' steps are checked before either is taken (the
        // first staged when the actor learns through it this time), and
        // taken only once the actor's, if due, is accepted too.
        let updates = self.ac.experience.counters.updates + 1;
        let policy_update = updates.is_multiple_of(u64::from(cfg.policy_delay));
        critic1.check(&cfg.optimizer, critic_lr, cfg.max_grad_norm, policy_update)?;
        if let Some(critic2) = critic2.as_mut() {
            critic2.check(&cfg.optimizer, critic_lr, cfg.max_grad_norm, false)?;
        }

        // Delayed policy updates: the actor follows Q₁ only, through its
        // updated (staged) parameters.
        let mut actor_loss = None;
        if policy_update {
            actor.grads.fill(0.0);
            let mean_q = deterministic_policy_gradient(
                MlpRef::new(&cfg.actor, actor.params)?,
                critic,
                critic1.staged(),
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
            actor_loss = Some(-mean_q);
        }
        critic1.commit(&cfg.optimizer, critic_lr);
        if let Some(critic2) = critic2.as_mut() {
            critic2.commit(&cfg.optimizer, critic_lr);
        }
        self.ac.experience.counters.updates = updates;
        if policy_update {
            self.ac.actor_loss = actor_loss;
            actor.soft_update(cfg.tau);
            critic1.soft_update(cfg.tau);
            if let Some(critic2) = critic2.as_mut() {
                critic2.soft_update(cfg.tau);
            }
        }
        Ok(loss)
    }
}

#[cfg(test)]
mod tests {
    use super::super::off_policy::point::{self, LIMIT};
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// The tests of the update's mechanics run for both families: DDPG
    /// (one critic) is this agent too.
    const FAMILIES: [Family; 2] = [Family::Td3, Family::Ddpg];

    /// An agent of `family` (DDPG's with `cfg`'s fields but its own).
    fn build<'m>(cfg: Td3Config, family: Family, mem: &'m mut Vec<f32>, seed: u64) -> Td3<'m> {
        mem.resize(Td3::mem_len_for(&cfg, family), 0.0);
        Td3::new_for(cfg, mem, seed, family).unwrap()
    }

    /// Every buffer starts on a cache line, whatever the alignment of the
    /// memory: the last one carved (the replay) is aligned only if the
    /// slack counted for the skips before it sufficed.
    #[test]
    fn buffers_start_on_cache_lines() {
        let cfg = point_config();
        for family in FAMILIES {
            crate::memory::assert_carved_on_lines(Td3::mem_len_for(&cfg, family), |mem| {
                let agent = Td3::new_for(cfg, mem, 1, family).unwrap();
                let last_critic = agent.ac.critic2.as_ref().unwrap_or(&agent.ac.critic1);
                [
                    &*agent.ac.actor.params,
                    &*agent.ac.critic1.params,
                    &*last_critic.grads,
                    &*agent.work.critic_tape,
                    &*agent.work.grad_q,
                    &*agent.ac.experience.replay.obs,
                ]
                .map(<[f32]>::as_ptr)
                .to_vec()
            });
        }
    }

    fn point_config() -> Td3Config {
        Td3Config {
            actor: MlpShape::new(1)
                .dense(32, Activation::Relu)
                .dense(32, Activation::Relu)
                .dense(1, Activation::Tanh),
            critic: CriticShape::Concat {
                state_dim: 1,
                trunk: MlpShape::new(2)
                    .dense(32, Activation::Relu)
                    .dense(32, Activation::Relu)
                    .dense(1, Activation::Linear),
            },
            action_bounds: ActionBounds::symmetric(1, LIMIT),
            replay_capacity: 5000,
            batch_size: 64,
            gamma: 0.9,
            tau: 0.02,
            actor_learning_rate: Schedule::Constant(1e-3),
            critic_learning_rate: Schedule::Constant(2e-3),
            exploration: Exploration::gaussian(0.3),
            learning_starts: 200,
            random_steps: 200,
            ..Td3Config::default()
        }
    }

    /// Within 3,000 steps and a fixed seed the greedy policy drives the
    /// point to the origin (see [`point::assert_learned`]).
    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn learns_to_drive_a_point_to_the_target() {
        let cfg = point_config();
        let mut mem = vec![0.0; Td3::mem_len(&cfg)];
        let mut agent = Td3::new(cfg, &mut mem, 1).unwrap();
        let losses = point::train(&mut agent, 3000, 2);
        assert!(!losses.is_empty() && losses.iter().all(|l| l.is_finite()));
        point::assert_learned(&mut agent, "td3");
    }

    /// The actor and every target move only on every `policy_delay`-th
    /// update; the critics on every update.
    #[test]
    fn policy_and_targets_are_delayed() {
        let cfg = Td3Config {
            policy_delay: 3,
            ..point_config()
        };
        let mut mem = vec![0.0; Td3::mem_len(&cfg)];
        let mut agent = Td3::new(cfg, &mut mem, 5).unwrap();
        point::train(&mut agent, 199, 1);
        assert_eq!(agent.counters().updates, 0);
        assert_ne!(agent.critic_params(0), agent.critic_params(1));
        for step in 1..=9u64 {
            let actor: Vec<f32> = agent.actor_params().to_vec();
            let target: Vec<f32> = agent.target_critic_params(1).to_vec();
            let critic: Vec<f32> = agent.critic_params(1).to_vec();
            point::train(&mut agent, 1, 100 + step);
            assert_eq!(agent.counters().updates, step);
            assert_ne!(agent.critic_params(1), &critic[..], "update {step}");
            let delayed = step % 3 == 0;
            assert_eq!(agent.actor_params() != &actor[..], delayed, "update {step}");
            assert_eq!(
                agent.target_critic_params(1) != &target[..],
                delayed,
                "update {step}"
            );
        }
        assert!(agent.actor_loss().is_some());
    }

    #[test]
    fn invalid_configs_are_refused() {
        let ok = point_config();
        assert!(ok.validate().is_ok());
        assert!(Td3Config::default().validate().is_ok());
        let cases = [
            Td3Config {
                policy_delay: 0,
                ..ok
            },
            Td3Config {
                target_noise: -0.1,
                ..ok
            },
            Td3Config {
                target_noise_clip: f32::NAN,
                ..ok
            },
            Td3Config {
                batch_size: 0,
                ..ok
            },
            Td3Config { tau: 1.5, ..ok },
            Td3Config {
                gradient_steps: 0,
                ..ok
            },
            Td3Config {
                actor: MlpShape::new(1).dense(2, Activation::Tanh),
                ..ok
            },
            Td3Config {
                critic: CriticShape::Concat {
                    state_dim: 1,
                    trunk: MlpShape::new(3).dense(1, Activation::Linear),
                },
                ..ok
            },
        ];
        for cfg in cases {
            assert!(cfg.validate().is_err(), "{cfg:?}");
            let mut mem = vec![0.0; Td3::mem_len(&cfg)];
            assert!(Td3::new(cfg, &mut mem, 0).is_err());
        }
    }

    /// The checked size agrees with the one `mem_len` computes, and a
    /// memory larger than a slice can address is refused by `validate`
    /// instead of wrapping around (which a 32-bit target would do with a
    /// large C replay capacity).
    #[test]
    fn layout_is_exact_and_too_large_is_refused() {
        // DDPG's family too, with either critic form.
        for (cfg, family) in [
            (point_config(), Family::Td3),
            (Td3Config::default(), Family::Td3),
            (
                crate::agents::ddpg::DdpgConfig::default().td3(),
                Family::Ddpg,
            ),
            (point_config(), Family::Ddpg),
        ] {
            let (a, c, b) = (&cfg.actor, &cfg.critic, cfg.batch_size);
            let lens = work_lens(&cfg, family);
            assert_eq!(lens[0], a.tape_len(b));
            assert_eq!(lens[1], c.tape_len(b));
            assert_eq!(lens[2], a.scratch_len(b).max(c.scratch_len(b)));
            assert_eq!(
                fitting(total_len(&cfg, family)),
                Some(Td3::mem_len_for(&cfg, family))
            );
        }
        crate::agents::assert_huge_memory_refused(|replay_capacity, batch_size| {
            Td3Config {
                replay_capacity,
                batch_size,
                ..point_config()
            }
            .validate()
        });
    }

    /// Every bit of the agent's state but scratch buffers.
    fn state_bits(a: &Td3<'_>) -> Vec<u32> {
        let mut out: Vec<u32> = a.ac.rng.state().iter().map(|&b| u32::from(b)).collect();
        a.ac.actor.bits(&mut out);
        a.ac.critic1.bits(&mut out);
        if let Some(critic2) = &a.ac.critic2 {
            critic2.bits(&mut out);
        }
        a.ac.experience.bits(&mut out);
        out.push(a.ac.actor_loss.map_or(u32::MAX, f32::to_bits));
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
        for (case, family) in (0..3).flat_map(|c| FAMILIES.map(|f| (c, f))) {
            let cfg = Td3Config {
                learning_starts: 8,
                random_steps: 0,
                batch_size: 4,
                replay_capacity: 16,
                policy_delay: 1,
                ..point_config()
            };
            let mut mem = Vec::new();
            let mut agent = build(cfg, family, &mut mem, 5);
            let reward = if case == 0 { f32::MAX } else { -0.5 };
            for _ in 0..8 {
                agent.observe(&transition(reward)).unwrap();
            }
            assert_eq!(agent.ac.experience.due(), 1);
            match case {
                1 => agent.ac.critic1.params[0] = f32::MAX,
                2 => {
                    poison_action_input(agent.ac.critic1.params);
                }
                _ => {}
            }
            let before = state_bits(&agent);
            for _ in 0..2 {
                assert_eq!(
                    agent.train_when_due(),
                    Err(Error::Diverged),
                    "case {case}, {family:?}"
                );
                assert!(
                    state_bits(&agent) == before,
                    "case {case}, {family:?}: the agent changed"
                );
                assert_eq!(agent.ac.experience.due(), 1);
            }
            if case == 2 {
                assert_ne!(
                    agent.ac.critic1.staged(),
                    &*agent.ac.critic1.params,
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
        use super::super::off_policy::divergence::poison_actor_output;
        let cfg = Td3Config {
            random_steps: 0,
            ..point_config()
        };
        for family in FAMILIES {
            let mut mem = Vec::new();
            let mut agent = build(cfg, family, &mut mem, 5);
            let outputs = agent.cfg.actor.outputs();
            poison_actor_output(agent.ac.actor.params, outputs);
            let mut action = [7.0];
            assert_eq!(agent.act_greedy(&[0.5], &mut action), Err(Error::Diverged));
            assert_eq!(agent.act(&[0.5], &mut action), Err(Error::Diverged));
            assert_eq!(action, [7.0]);
        }
    }

    /// The contract every agent keeps (`src/agents/conformance.rs`), on its
    /// made-up problem.
    mod contract {
        use crate::agents::conformance::*;
        use crate::agents::noise::Exploration;
        use crate::agents::td3::{Td3, Td3Config};
        use crate::nn::Activation;

        #[test]
        fn keeps_the_contract() {
            let cfg = small_actor_critic!(
                Td3Config,
                2,
                Activation::Tanh,
                exploration: Exploration::gaussian(0.3)
            );
            keeps_continuous_contract::<Td3<'static>>(cfg, 2);
        }
    }
}
