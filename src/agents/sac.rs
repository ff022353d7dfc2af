//! Soft Actor-Critic (Haarnoja et al. 2018a, Algorithm 1, in the form of
//! Haarnoja et al. 2018b, "Soft Actor-Critic Algorithms and Applications":
//! two critics and their soft targets, no value network, and automatic
//! tuning of the entropy coefficient α, §5).
//!
//! The policy is a tanh-squashed Gaussian ([`super::squashed_gaussian`]).
//! The order of one update follows Stable-Baselines3's: the policy is
//! sampled on the batch, the critics regress to the soft targets (with α
//! as it was before this update), then the actor descends
//! `mean(α·log π(ã|s) − min_j Q_j(s, ã))` through the updated critics, and
//! the targets move by τ.

use super::actor::{invalid, ActionBounds, MAX_ACTION_DIM};
use super::off_policy::{
    carved_len, clock, experience_len, fitting, sum, take, tape_lens, too_large, ActorCritic,
    Common, Networks, TrainSchedule,
};
use super::squashed_gaussian;
use super::{update_round, Counters, Transition};
use crate::error::check_len;
use crate::nn::{Activation, CriticShape, MlpRef, MlpShape};
use crate::optim::{AdamConfig, Optimizer};
use crate::{Clock, Error, Schedule};

/// The entropy coefficient α of the soft objective.
///
/// ```
/// use rlcore::agents::sac::{EntropyCoefficient, Sac, SacConfig};
/// let fixed = SacConfig { entropy: EntropyCoefficient::Fixed(0.2), replay_capacity: 500, ..SacConfig::default() };
/// let mut mem = vec![0.0f32; Sac::mem_len(&fixed)];
/// let agent = Sac::new(fixed, &mut mem, 0).unwrap();
/// assert_eq!((agent.alpha(), agent.target_entropy()), (0.2, None));
/// let auto = SacConfig { replay_capacity: 500, ..SacConfig::default() };
/// let mut mem = vec![0.0f32; Sac::mem_len(&auto)];
/// let agent = Sac::new(auto, &mut mem, 0).unwrap();
/// assert_eq!((agent.alpha(), agent.target_entropy()), (1.0, Some(-1.0)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EntropyCoefficient {
    /// A constant α ≥ 0 (Haarnoja et al. 2018a).
    Fixed(f32),
    /// α learned by gradient steps on `ln α` to hold the policy's entropy
    /// at a target (Haarnoja et al. 2018b, eq. 18; SB3's `ent_coef="auto"`).
    Auto {
        /// α at the start, > 0 (SB3: 1).
        initial: f32,
        /// The entropy target H̄; `None` gives `−action_dim`
        /// (Haarnoja et al. 2018b, §5).
        target_entropy: Option<f32>,
    },
}

/// Hyperparameters of [`Sac`].
///
/// `Default` is RL-Zoo's Pendulum-v1 row for SAC (learning rate 10⁻³) over
/// Stable-Baselines3's defaults: policy and critics [256, 256] ReLU (the
/// critics over `[s, a]`), replay 10⁶, batch 256, γ = 0.99, τ = 0.005,
/// uniform random actions and no learning for the first 100 steps, one
/// update per step, α learned from 1 towards the entropy target
/// `−action_dim`. Networks take Pendulum-v1's 3 observations and its torque
/// in `[−2, 2]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SacConfig {
    /// The policy network: observation inputs, `2·action_dim` linear
    /// outputs (the means, then the log standard deviations).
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
    /// The optimizer of the networks and of `ln α`; its learning rate is
    /// replaced by the schedules below before every step.
    pub optimizer: Optimizer,
    /// The policy's learning rate.
    pub actor_learning_rate: Schedule,
    /// The critics' learning rate.
    pub critic_learning_rate: Schedule,
    /// The learning rate of `ln α` (with [`EntropyCoefficient::Auto`]).
    pub alpha_learning_rate: Schedule,
    /// What the learning-rate schedules count.
    pub learning_rate_clock: Clock,
    /// The entropy coefficient.
    pub entropy: EntropyCoefficient,
    /// Transitions observed before the first update.
    pub learning_starts: u64,
    /// Environment steps at the start whose actions are drawn uniformly
    /// from the bounds.
    pub random_steps: u64,
    /// Environment steps between training rounds.
    pub train_every: u32,
    /// Updates per training round.
    pub gradient_steps: u32,
    /// The target critics move every this many updates.
    pub target_update_every: u32,
    /// Clip each network's gradient to this global norm; 0 disables it.
    pub max_grad_norm: f32,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            actor: MlpShape::new(3)
                .dense(256, Activation::Relu)
                .dense(256, Activation::Relu)
                .dense(2, Activation::Linear),
            critic: CriticShape::Concat {
                state_dim: 3,
                trunk: MlpShape::new(4)
                    .dense(256, Activation::Relu)
                    .dense(256, Activation::Relu)
                    .dense(1, Activation::Linear),
            },
            action_bounds: ActionBounds::symmetric(1, 2.0),
            replay_capacity: 1_000_000,
            batch_size: 256,
            gamma: 0.99,
            tau: 0.005,
            optimizer: Optimizer::Adam(AdamConfig::default()),
            actor_learning_rate: Schedule::Constant(1e-3),
            critic_learning_rate: Schedule::Constant(1e-3),
            alpha_learning_rate: Schedule::Constant(1e-3),
            learning_rate_clock: Clock::Steps,
            entropy: EntropyCoefficient::Auto {
                initial: 1.0,
                target_entropy: None,
            },
            learning_starts: 100,
            random_steps: 100,
            train_every: 1,
            gradient_steps: 1,
            target_update_every: 1,
            max_grad_norm: 0.0,
        }
    }
}

impl SacConfig {
    /// Checks every value and that the sizes fit together.
    pub fn validate(&self) -> Result<(), Error> {
        self.action_bounds.validate()?;
        self.critic.validate()?;
        let dim = self.action_bounds.dim();
        if self.critic.action_dim() != dim {
            return Err(invalid(
                "critic",
                "action inputs must equal the action dimension",
            ));
        }
        self.actor.validate()?;
        if self.actor.inputs() != self.critic.state_dim() {
            return Err(invalid("actor", "inputs must equal the critic's state_dim"));
        }
        if self.actor.outputs() != 2 * dim {
            return Err(invalid(
                "actor",
                "needs 2 outputs per action dimension (mean, log std)",
            ));
        }
        if self.actor.layers()[self.actor.depth() - 1].activation != Activation::Linear {
            return Err(invalid("actor", "the output layer must be linear"));
        }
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
        if self.target_update_every == 0 {
            return Err(invalid("target_update_every", "must be > 0"));
        }
        match self.entropy {
            EntropyCoefficient::Fixed(alpha) if !(alpha.is_finite() && alpha >= 0.0) => {
                return Err(invalid("entropy", "a fixed alpha must be finite and >= 0"));
            }
            EntropyCoefficient::Auto {
                initial,
                target_entropy,
            } => {
                if !(initial.is_finite() && initial > 0.0) {
                    return Err(invalid(
                        "entropy",
                        "the initial alpha must be finite and > 0",
                    ));
                }
                if target_entropy.is_some_and(|h| !h.is_finite()) {
                    return Err(invalid("entropy", "the target entropy must be finite"));
                }
            }
            _ => {}
        }
        self.optimizer.validate()?;
        for (field, schedule) in [
            ("actor_learning_rate", self.actor_learning_rate),
            ("critic_learning_rate", self.critic_learning_rate),
            ("alpha_learning_rate", self.alpha_learning_rate),
        ] {
            schedule.validate(field, 0.0, f32::MAX)?;
        }
        fitting(total_len(self)).ok_or_else(too_large)?;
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

/// Buffers of [`Work`], each on a cache line.
const WORK_BUFFERS: usize = 17;

/// Every buffer of [`Work`], in the order [`Sac::new`] carves them, with
/// its length for `cfg`, saturating (see [`crate::memory::sum`]).
const fn work_lens(cfg: &SacConfig) -> [usize; WORK_BUFFERS] {
    let b = cfg.batch_size;
    let [actor_tape, critic_tape, scratch] = tape_lens(&cfg.actor, &cfg.critic, b);
    let rows = b.saturating_mul(2 * cfg.action_dim());
    let actions = b.saturating_mul(cfg.action_dim());
    [
        actor_tape,
        critic_tape,
        scratch,
        rows,    // the policy's rows on s
        rows,    // its rows on s' (then dL/d row)
        actions, // ε
        actions, // ã
        actions, // a'
        actions, // dQ₁/da
        actions, // dQ₂/da
        b,       // log π(ã|s)
        b,       // log π(a'|s')
        b,       // the targets
        b,       // the second target critic's values
        b,       // dL/dQ
        b,       // Q₁ at ã
        b,       // Q₂ at ã
    ]
}

/// Floats of memory for `cfg`, saturating: the policy (no target) and two
/// critics (their steps staged: the policy learns through them before
/// they are taken), the work buffers, the replay and batch.
const fn total_len(cfg: &SacConfig) -> usize {
    sum(&[
        networks(cfg).mem_len(),
        carved_len(&work_lens(cfg)),
        experience_len(
            cfg.replay_capacity,
            cfg.obs_dim(),
            cfg.action_dim(),
            cfg.batch_size,
        ),
    ])
}

/// The policy (no target) and two critics, both steps staged: the policy
/// learns through them before they are taken.
const fn networks(cfg: &SacConfig) -> Networks<'_> {
    Networks {
        actor: &cfg.actor,
        critic: &cfg.critic,
        optimizer: &cfg.optimizer,
        actor_target: false,
        twin: true,
        second_staged: true,
    }
}

/// Working buffers of an update.
#[derive(Debug)]
struct Work<'a> {
    actor_tape: &'a mut [f32],
    critic_tape: &'a mut [f32],
    scratch: &'a mut [f32],
    pi_rows: &'a mut [f32],
    next_rows: &'a mut [f32],
    pi_eps: &'a mut [f32],
    pi_actions: &'a mut [f32],
    next_actions: &'a mut [f32],
    grad_actions1: &'a mut [f32],
    grad_actions2: &'a mut [f32],
    pi_log_prob: &'a mut [f32],
    next_log_prob: &'a mut [f32],
    targets: &'a mut [f32],
    next_q2: &'a mut [f32],
    grad_q: &'a mut [f32],
    q_pi1: &'a mut [f32],
    q_pi2: &'a mut [f32],
}

/// A SAC agent over caller memory.
///
/// Actions handed to and taken from the agent are in environment units;
/// the networks and the replay work in `[−1, 1]`. A terminated transition
/// cuts the bootstrap; a truncated one does not. [`Sac::act`] samples the
/// policy; [`Sac::act_greedy`] is `tanh(mean)`, the deterministic action
/// used for evaluation.
///
/// ```
/// use rlcore::agents::sac::{Sac, SacConfig};
/// use rlcore::agents::Transition;
/// let cfg = SacConfig { replay_capacity: 1000, ..SacConfig::default() };
/// let mut mem = vec![0.0f32; Sac::mem_len(&cfg)];
/// let mut agent = Sac::new(cfg, &mut mem, 1).unwrap();
/// let obs = [1.0, 0.0, 0.0];
/// let mut torque = [0.0];
/// agent.act(&obs, &mut torque).unwrap();
/// assert!((-2.0..=2.0).contains(&torque[0]));
/// let t = Transition { obs: &obs, action: &torque[..], reward: -0.1, next_obs: &obs, terminated: false, truncated: false };
/// agent.observe(&t).unwrap();
/// assert_eq!(agent.alpha(), 1.0);
/// ```
#[derive(Debug)]
pub struct Sac<'a> {
    cfg: SacConfig,
    // The fields that a checkpoint saves are visible to `crate::persist`.
    /// The policy, both critics, the experience and the generator.
    pub(crate) ac: ActorCritic<'a>,
    pub(crate) log_alpha: f32,
    pub(crate) alpha_state: [f32; 2],
    pub(crate) alpha_steps: u32,
    work: Work<'a>,
}

impl<'a> Sac<'a> {
    /// Floats of memory an agent with `cfg` needs (assuming `cfg` is valid;
    /// [`Sac::new`] checks).
    pub const fn mem_len(cfg: &SacConfig) -> usize {
        total_len(cfg)
    }

    /// An agent with freshly initialised networks (critic targets equal to
    /// the critics), an empty replay and a generator seeded from `seed`.
    /// `mem` must have exactly [`Sac::mem_len`] floats; its contents are
    /// overwritten.
    pub fn new(cfg: SacConfig, mem: &'a mut [f32], seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        check_len("agent memory", total_len(&cfg), mem.len())?;
        let schedule = TrainSchedule {
            batch_size: cfg.batch_size,
            learning_starts: cfg.learning_starts,
            random_steps: cfg.random_steps,
            train_every: cfg.train_every,
            gradient_steps: cfg.gradient_steps,
        };
        let (ac, work) = ActorCritic::new(
            networks(&cfg),
            cfg.obs_dim(),
            cfg.action_bounds,
            cfg.replay_capacity,
            schedule,
            mem,
            seed,
            WORK_BUFFERS,
            |rest| {
                // In `work_lens`'s order.
                let mut lens = work_lens(&cfg).into_iter();
                let mut t = || take(rest, lens.next().unwrap_or(0));
                Work {
                    actor_tape: t(),
                    critic_tape: t(),
                    scratch: t(),
                    pi_rows: t(),
                    next_rows: t(),
                    pi_eps: t(),
                    pi_actions: t(),
                    next_actions: t(),
                    grad_actions1: t(),
                    grad_actions2: t(),
                    pi_log_prob: t(),
                    next_log_prob: t(),
                    targets: t(),
                    next_q2: t(),
                    grad_q: t(),
                    q_pi1: t(),
                    q_pi2: t(),
                }
            },
        )?;
        let log_alpha = match cfg.entropy {
            // Unused by a fixed α but saved: ln 0 = −∞ is clamped to the
            // most negative finite value, so that the checkpoint of a
            // fixed α of 0 holds only finite values (and loads).
            EntropyCoefficient::Fixed(alpha) => libm::logf(alpha).max(f32::MIN),
            EntropyCoefficient::Auto { initial, .. } => libm::logf(initial),
        };
        Ok(Self {
            cfg,
            ac,
            log_alpha,
            alpha_state: [0.0; 2],
            alpha_steps: 0,
            work,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SacConfig {
        &self.cfg
    }

    /// Steps, episodes and updates so far.
    pub fn counters(&self) -> Counters {
        self.ac.counters()
    }

    /// The policy network's parameters.
    pub fn actor_params(&self) -> &[f32] {
        self.ac.actor.params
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

    /// The entropy coefficient α now.
    pub fn alpha(&self) -> f32 {
        match self.cfg.entropy {
            EntropyCoefficient::Fixed(alpha) => alpha,
            EntropyCoefficient::Auto { .. } => libm::expf(self.log_alpha),
        }
    }

    /// The entropy target H̄ (automatic tuning only).
    pub fn target_entropy(&self) -> Option<f32> {
        match self.cfg.entropy {
            EntropyCoefficient::Fixed(_) => None,
            EntropyCoefficient::Auto { target_entropy, .. } => {
                Some(target_entropy.unwrap_or(-(self.cfg.action_dim() as f32)))
            }
        }
    }

    /// The policy's loss `mean(α·log π(ã|s) − min_j Q_j(s, ã))` of the last
    /// update.
    pub fn actor_loss(&self) -> Option<f32> {
        self.ac.actor_loss
    }

    /// The policy network's output row for one observation.
    fn row(&mut self, obs: &[f32], row: &mut [f32]) -> Result<(), Error> {
        self.ac
            .actor_row(&self.cfg.actor, obs, row, self.work.scratch)
    }

    /// The deterministic action `tanh(mean(s))` in environment units.
    pub fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.ac.experience.check_act(obs, action)?;
        let dim = self.cfg.action_dim();
        let mut row = [0.0; 2 * MAX_ACTION_DIM];
        self.row(obs, &mut row[..2 * dim])?;
        let mut unit = [0.0; MAX_ACTION_DIM];
        squashed_gaussian::mode(&row[..2 * dim], &mut unit[..dim]);
        self.ac.experience.bounds.to_env(&unit[..dim], action);
        Ok(())
    }

    /// A sampled action `tanh(mean + σ·ε)` in environment units (uniform in
    /// the bounds during [`SacConfig::random_steps`]).
    pub fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        self.ac.experience.check_act(obs, action)?;
        if self.ac.random_act(action) {
            return Ok(());
        }
        let dim = self.cfg.action_dim();
        let mut row = [0.0; 2 * MAX_ACTION_DIM];
        self.row(obs, &mut row[..2 * dim])?;
        let mut eps = [0.0; MAX_ACTION_DIM];
        for e in &mut eps[..dim] {
            *e = self.ac.rng.normal();
        }
        let mut unit = [0.0; MAX_ACTION_DIM];
        squashed_gaussian::sample(&row[..2 * dim], &eps[..dim], &mut unit[..dim]);
        self.ac.experience.bounds.to_env(&unit[..dim], action);
        Ok(())
    }

    /// Stores a transition; a terminated or truncated one ends the episode.
    /// Refused, changing nothing: wrong lengths, NaN or infinite values, an
    /// action outside the bounds.
    pub fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
        self.ac.observe(t).map(|_| ())
    }

    /// Ends an episode that the caller abandons without a terminated or
    /// truncated transition.
    pub fn end_episode(&mut self) {
        self.ac.end_episode();
    }

    /// Runs the updates due now and returns their mean critic loss (the sum
    /// over both critics of `½·mean (Q − y)²`, Haarnoja et al. 2018a eq. 5,
    /// as SB3 reports it), or `None` if none was due. An update whose
    /// losses, gradients, α, or new parameters or optimizer moments
    /// (critics', α's or the policy's) would not be finite is refused with
    /// [`Error::Diverged`]: the agent is then exactly as before that update
    /// (networks, targets, α, optimizers, counters, generator; it and the
    /// updates after it stay due), the updates before it in the round stay
    /// applied.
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

    /// One update; returns the critic loss.
    fn update(&mut self) -> Result<f32, Error> {
        let t = clock(&self.ac.experience.counters, self.cfg.learning_rate_clock);
        let (actor_lr, critic_lr, alpha_lr) = (
            self.cfg.actor_learning_rate.value(t),
            self.cfg.critic_learning_rate.value(t),
            self.cfg.alpha_learning_rate.value(t),
        );
        let alpha = self.alpha();
        let target_entropy = self.target_entropy();
        self.ac.experience.sample(&mut self.ac.rng)?;
        let cfg = &self.cfg;
        let (b, dim) = (cfg.batch_size, cfg.action_dim());
        let batch = &self.ac.experience.batch;
        let w = &mut self.work;
        let rng = &mut self.ac.rng;
        let (actor, critic1, critic2) = (
            &mut self.ac.actor,
            &mut self.ac.critic1,
            &mut self.ac.critic2,
        );
        // Never `None`: `new` builds two critics.
        let critic2 = critic2.as_mut().ok_or(Error::ShapeMismatch)?;
        let policy = MlpRef::new(&cfg.actor, actor.params)?;

        // ã ~ π(·|s), reparameterised (Haarnoja et al. 2018a, eq. 11).
        let rows = policy.forward_train(batch.obs, b, w.actor_tape, None)?;
        w.pi_rows.copy_from_slice(rows);
        for e in w.pi_eps.iter_mut() {
            *e = rng.normal();
        }
        for (((row, eps), a), lp) in w
            .pi_rows
            .chunks_exact(2 * dim)
            .zip(w.pi_eps.chunks_exact(dim))
            .zip(w.pi_actions.chunks_exact_mut(dim))
            .zip(w.pi_log_prob.iter_mut())
        {
            *lp = squashed_gaussian::sample(row, eps, a);
        }

        // Soft targets y = r + γ·(1 − terminated)·(min_j Q'_j(s', a') −
        // α·log π(a'|s')), a' ~ π(·|s') (Haarnoja et al. 2018b, eq. 3 and 5).
        policy.predict(batch.next_obs, b, w.next_rows, w.scratch)?;
        for ((row, a), lp) in w
            .next_rows
            .chunks_exact(2 * dim)
            .zip(w.next_actions.chunks_exact_mut(dim))
            .zip(w.next_log_prob.iter_mut())
        {
            let mut eps = [0.0; MAX_ACTION_DIM];
            for e in &mut eps[..dim] {
                *e = rng.normal();
            }
            *lp = squashed_gaussian::sample(row, &eps[..dim], a);
        }
        let critic = &cfg.critic;
        critic.predict(
            critic1.target,
            batch.next_obs,
            w.next_actions,
            b,
            w.targets,
            w.scratch,
        )?;
        critic.predict(
            critic2.target,
            batch.next_obs,
            w.next_actions,
            b,
            w.next_q2,
            w.scratch,
        )?;
        for ((((y, &q2), &lp), &r), &nd) in w
            .targets
            .iter_mut()
            .zip(&*w.next_q2)
            .zip(&*w.next_log_prob)
            .zip(&*batch.rewards)
            .zip(&*batch.not_done)
        {
            let next = if *y < q2 { *y } else { q2 };
            *y = r + cfg.gamma * nd * (next - alpha * lp);
        }

        // Critics: J_Q = ½·mean (Q(s, a) − y)² each (Haarnoja et al. 2018a, eq. 5).
        let scale = 1.0 / b as f32;
        let mut loss = 0.0;
        for net in [&mut *critic1, &mut *critic2] {
            let q = critic.forward_train(net.params, batch.obs, batch.actions, b, w.critic_tape)?;
            let mut total = 0.0;
            for ((g, &q), &y) in w.grad_q.iter_mut().zip(q).zip(&*w.targets) {
                let d = q - y;
                total += 0.5 * d * d;
                *g = d * scale;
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
        // α: J(α) = mean(−α·(log π(ã|s) + H̄)) (Haarnoja et al. 2018b,
        // eq. 18), descended in ln α as SB3 does, so α stays positive:
        // ∂J/∂ ln α = −mean(log π + H̄) with α's factor dropped.
        let alpha_grad = target_entropy.map(|h| {
            let mut total = 0.0;
            for &lp in w.pi_log_prob.iter() {
                total += lp + h;
            }
            -total * scale
        });
        if !(loss.is_finite() && alpha_grad.is_none_or(f32::is_finite)) {
            return Err(Error::Diverged);
        }
        // The critics' and α's steps are checked (the critics' staged, α's
        // on a copy) and taken only once the policy's is accepted too.
        critic1.check(&cfg.optimizer, critic_lr, cfg.max_grad_norm, true)?;
        critic2.check(&cfg.optimizer, critic_lr, cfg.max_grad_norm, true)?;
        let mut alpha_opt = cfg.optimizer;
        alpha_opt.set_learning_rate(alpha_lr);
        let alpha_state_len = alpha_opt.state_len(1);
        let mut new_alpha = ([self.log_alpha], self.alpha_state, self.alpha_steps);
        if let Some(grad) = alpha_grad {
            let (log_alpha, state, steps) = &mut new_alpha;
            alpha_opt.step(log_alpha, &[grad], &mut state[..alpha_state_len], steps)?;
            // α = exp(ln α) must be finite too (ln α above 88.7 overflows).
            if !libm::expf(log_alpha[0]).is_finite() {
                return Err(Error::Diverged);
            }
        }

        // Policy: J_π = mean(α·log π(ã|s) − min_j Q_j(s, ã)) through the
        // updated critics (Haarnoja et al. 2018b, eq. 7), differentiated
        // along ã = tanh(mean + σ·ε).
        w.grad_q.fill(1.0);
        for (net, q_pi, grad_a) in [
            (&*critic1, &mut *w.q_pi1, &mut *w.grad_actions1),
            (&*critic2, &mut *w.q_pi2, &mut *w.grad_actions2),
        ] {
            let params = net.staged();
            let q = critic.forward_train(params, batch.obs, w.pi_actions, b, w.critic_tape)?;
            q_pi.copy_from_slice(q);
            // With dL/dQ = 1 each row's dQ/da comes out on its own.
            critic.backward(
                params,
                batch.obs,
                w.pi_actions,
                b,
                w.critic_tape,
                w.grad_q,
                None,
                Some(grad_a),
            )?;
        }
        let mut objective = 0.0;
        let grad_rows = &mut *w.next_rows;
        for i in 0..b {
            let (row, eps, a) = (
                &w.pi_rows[i * 2 * dim..(i + 1) * 2 * dim],
                &w.pi_eps[i * dim..(i + 1) * dim],
                &w.pi_actions[i * dim..(i + 1) * dim],
            );
            // The gradient of a minimum flows to the smaller critic (Q₁ on ties).
            let (q_min, dq) = if w.q_pi1[i] <= w.q_pi2[i] {
                (w.q_pi1[i], &w.grad_actions1[i * dim..(i + 1) * dim])
            } else {
                (w.q_pi2[i], &w.grad_actions2[i * dim..(i + 1) * dim])
            };
            objective += alpha * w.pi_log_prob[i] - q_min;
            let mut grad_a = [0.0; MAX_ACTION_DIM];
            for (g, &d) in grad_a[..dim].iter_mut().zip(dq) {
                *g = -d * scale;
            }
            squashed_gaussian::backward(
                row,
                eps,
                a,
                &grad_a[..dim],
                alpha * scale,
                &mut grad_rows[i * 2 * dim..(i + 1) * 2 * dim],
            );
        }
        actor.grads.fill(0.0);
        MlpRef::new(&cfg.actor, actor.params)?.backward(
            batch.obs,
            b,
            w.actor_tape,
            grad_rows,
            Some(actor.grads),
            None,
        )?;
        actor.step(&cfg.optimizer, actor_lr, cfg.max_grad_norm)?;
        critic1.commit(&cfg.optimizer, critic_lr);
        critic2.commit(&cfg.optimizer, critic_lr);
        if alpha_grad.is_some() {
            let ([log_alpha], state, steps) = new_alpha;
            (self.log_alpha, self.alpha_state, self.alpha_steps) = (log_alpha, state, steps);
        }
        self.ac.experience.counters.updates += 1;
        self.ac.actor_loss = Some(objective * scale);

        if self
            .ac
            .experience
            .counters
            .updates
            .is_multiple_of(u64::from(cfg.target_update_every))
        {
            critic1.soft_update(cfg.tau);
            critic2.soft_update(cfg.tau);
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

    /// Every buffer starts on a cache line, whatever the alignment of the
    /// memory: the last one carved (the replay) is aligned only if the
    /// slack counted for the skips before it sufficed.
    #[test]
    fn buffers_start_on_cache_lines() {
        let cfg = point_config();
        crate::memory::assert_carved_on_lines(Sac::mem_len(&cfg), |mem| {
            let agent = Sac::new(cfg, mem, 1).unwrap();
            [
                &*agent.ac.actor.params,
                &*agent.ac.critic1.params,
                &*agent.ac.critic2.as_ref().unwrap().grads,
                &*agent.work.q_pi2,
                &*agent.ac.experience.replay.obs,
            ]
            .map(<[f32]>::as_ptr)
            .to_vec()
        });
    }

    fn point_config() -> SacConfig {
        SacConfig {
            actor: MlpShape::new(1)
                .dense(32, Activation::Relu)
                .dense(32, Activation::Relu)
                .dense(2, Activation::Linear),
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
            alpha_learning_rate: Schedule::Constant(3e-3),
            learning_starts: 200,
            random_steps: 200,
            ..SacConfig::default()
        }
    }

    /// Within 3,000 steps and a fixed seed the deterministic policy drives
    /// the point to the origin (see [`point::assert_learned`]), and the
    /// learned α has fallen from 1 (the entropy target pulls it down once
    /// the policy concentrates).
    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn learns_to_drive_a_point_to_the_target() {
        let cfg = point_config();
        let mut mem = vec![0.0; Sac::mem_len(&cfg)];
        let mut agent = Sac::new(cfg, &mut mem, 1).unwrap();
        let losses = point::train(&mut agent, 3000, 2);
        assert!(!losses.is_empty() && losses.iter().all(|l| l.is_finite()));
        point::assert_learned(&mut agent, "sac");
        assert!(agent.alpha() < 0.5, "alpha {}", agent.alpha());
    }

    /// α moves in the direction of eq. 18: up while the policy's entropy is
    /// below the target, down while above. A target far above any entropy
    /// the policy can reach makes α grow; one far below makes it shrink.
    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn alpha_follows_the_entropy_target() {
        for (target, grows) in [(50.0f32, true), (-50.0, false)] {
            let cfg = SacConfig {
                entropy: EntropyCoefficient::Auto {
                    initial: 1.0,
                    target_entropy: Some(target),
                },
                ..point_config()
            };
            let mut mem = vec![0.0; Sac::mem_len(&cfg)];
            let mut agent = Sac::new(cfg, &mut mem, 2).unwrap();
            point::train(&mut agent, 300, 1);
            assert_eq!(agent.counters().updates, 101);
            assert_eq!(
                agent.alpha() > 1.0,
                grows,
                "target {target}: alpha {}",
                agent.alpha()
            );
        }
        let cfg = SacConfig {
            entropy: EntropyCoefficient::Fixed(0.2),
            ..point_config()
        };
        let mut mem = vec![0.0; Sac::mem_len(&cfg)];
        let mut agent = Sac::new(cfg, &mut mem, 2).unwrap();
        point::train(&mut agent, 300, 1);
        assert_eq!(agent.alpha(), 0.2);
        assert_eq!(agent.target_entropy(), None);
    }

    /// The gradient one update hands the policy network equals central
    /// differences of `J_π(θ) = mean_i(α·log π(ãᵢ|sᵢ) − min_j Q_j(sᵢ, ãᵢ))`
    /// with ε fixed, at the policy's parameters before the update, α before
    /// the update and the critics after it (the order of the update). Tanh
    /// networks keep the differences smooth.
    #[test]
    fn policy_gradient_matches_finite_differences_of_the_objective() {
        let cfg = SacConfig {
            actor: MlpShape::new(1)
                .dense(8, Activation::Tanh)
                .dense(2, Activation::Linear),
            critic: CriticShape::Concat {
                state_dim: 1,
                trunk: MlpShape::new(2)
                    .dense(8, Activation::Tanh)
                    .dense(1, Activation::Linear),
            },
            batch_size: 16,
            learning_starts: 50,
            random_steps: 50,
            entropy: EntropyCoefficient::Auto {
                initial: 0.7,
                target_entropy: None,
            },
            ..point_config()
        };
        let mut mem = vec![0.0; Sac::mem_len(&cfg)];
        let mut agent = Sac::new(cfg, &mut mem, 12).unwrap();
        point::train(&mut agent, 49, 4);
        let theta: Vec<f32> = agent.actor_params().to_vec();
        let alpha = agent.alpha();
        point::train(&mut agent, 1, 5);
        assert_eq!(agent.counters().updates, 1);
        assert!(agent.alpha() != alpha, "alpha was tuned in the update");
        let obs: Vec<f32> = agent.ac.experience.batch.obs.to_vec();
        let eps: Vec<f32> = agent.work.pi_eps.to_vec();
        let grads: Vec<f32> = agent.ac.actor.grads.to_vec();
        let (c1, c2) = (
            agent.critic_params(0).to_vec(),
            agent.critic_params(1).to_vec(),
        );
        let b = cfg.batch_size;
        let objective = |theta: &[f32]| -> f64 {
            let mut rows = vec![0.0; 2 * b];
            let mut scratch = vec![0.0; cfg.actor.scratch_len(b)];
            MlpRef::new(&cfg.actor, theta)
                .unwrap()
                .predict(&obs, b, &mut rows, &mut scratch)
                .unwrap();
            let mut actions = vec![0.0; b];
            let mut log_probs = vec![0.0; b];
            for i in 0..b {
                log_probs[i] = squashed_gaussian::sample(
                    &rows[2 * i..2 * i + 2],
                    &eps[i..i + 1],
                    &mut actions[i..i + 1],
                );
            }
            let mut scratch = vec![0.0; cfg.critic.scratch_len(b)];
            let (mut q1, mut q2) = (vec![0.0; b], vec![0.0; b]);
            cfg.critic
                .predict(&c1, &obs, &actions, b, &mut q1, &mut scratch)
                .unwrap();
            cfg.critic
                .predict(&c2, &obs, &actions, b, &mut q2, &mut scratch)
                .unwrap();
            (0..b)
                .map(|i| f64::from(alpha * log_probs[i] - q1[i].min(q2[i])))
                .sum::<f64>()
                / b as f64
        };
        let h = 1e-3;
        for i in 0..theta.len() {
            let (mut p, mut m) = (theta.clone(), theta.clone());
            p[i] += h;
            m[i] -= h;
            let numeric = (objective(&p) - objective(&m)) / f64::from(2.0 * h);
            assert!(
                (f64::from(grads[i]) - numeric).abs() < 1e-3 + 1e-2 * numeric.abs(),
                "param {i}: analytic {} numeric {numeric}",
                grads[i]
            );
        }
        assert!(grads.iter().filter(|g| g.abs() > 1e-3).count() > theta.len() / 2);
    }

    #[test]
    fn invalid_configs_are_refused() {
        let ok = point_config();
        assert!(ok.validate().is_ok());
        assert!(SacConfig::default().validate().is_ok());
        let cases = [
            SacConfig {
                entropy: EntropyCoefficient::Fixed(-0.1),
                ..ok
            },
            SacConfig {
                entropy: EntropyCoefficient::Auto {
                    initial: 0.0,
                    target_entropy: None,
                },
                ..ok
            },
            SacConfig {
                entropy: EntropyCoefficient::Auto {
                    initial: 1.0,
                    target_entropy: Some(f32::NAN),
                },
                ..ok
            },
            SacConfig {
                target_update_every: 0,
                ..ok
            },
            SacConfig {
                alpha_learning_rate: Schedule::Constant(f32::NAN),
                ..ok
            },
            // One output per action is DDPG's actor, not SAC's.
            SacConfig {
                actor: MlpShape::new(1).dense(1, Activation::Linear),
                ..ok
            },
            SacConfig {
                actor: MlpShape::new(1).dense(2, Activation::Tanh),
                ..ok
            },
            SacConfig {
                batch_size: 10_000,
                ..ok
            },
        ];
        for cfg in cases {
            assert!(cfg.validate().is_err(), "{cfg:?}");
            let mut mem = vec![0.0; Sac::mem_len(&cfg)];
            assert!(Sac::new(cfg, &mut mem, 0).is_err());
        }
    }

    /// The checked size agrees with the one `mem_len` computes, and a
    /// memory larger than a slice can address is refused by `validate`
    /// instead of wrapping around (which a 32-bit target would do with a
    /// large C replay capacity).
    #[test]
    fn layout_is_exact_and_too_large_is_refused() {
        for cfg in [point_config(), SacConfig::default()] {
            let (a, c, b) = (&cfg.actor, &cfg.critic, cfg.batch_size);
            let lens = work_lens(&cfg);
            assert_eq!(lens[0], a.tape_len(b));
            assert_eq!(lens[1], c.tape_len(b));
            assert_eq!(lens[2], a.scratch_len(b).max(c.scratch_len(b)));
            assert_eq!(fitting(total_len(&cfg)), Some(Sac::mem_len(&cfg)));
        }
        crate::agents::assert_huge_memory_refused(|replay_capacity, batch_size| {
            SacConfig {
                replay_capacity,
                batch_size,
                ..point_config()
            }
            .validate()
        });
    }

    /// Every bit of the agent's state but scratch buffers.
    fn state_bits(a: &Sac<'_>) -> Vec<u32> {
        let mut out: Vec<u32> = a.ac.rng.state().iter().map(|&b| u32::from(b)).collect();
        a.ac.actor.bits(&mut out);
        a.ac.critic1.bits(&mut out);
        a.ac.critic2.as_ref().unwrap().bits(&mut out);
        a.ac.experience.bits(&mut out);
        out.push(a.ac.actor_loss.map_or(u32::MAX, f32::to_bits));
        out.push(a.log_alpha.to_bits());
        out.extend(a.alpha_state.iter().map(|v| v.to_bits()));
        out.push(a.alpha_steps);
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
            let cfg = SacConfig {
                learning_starts: 8,
                random_steps: 0,
                batch_size: 4,
                replay_capacity: 16,
                ..point_config()
            };
            let mut mem = vec![0.0; Sac::mem_len(&cfg)];
            let mut agent = Sac::new(cfg, &mut mem, 5).unwrap();
            let reward = if case == 0 { f32::MAX } else { -0.5 };
            for _ in 0..8 {
                agent.observe(&transition(reward)).unwrap();
            }
            assert_eq!(agent.ac.experience.due(), 1);
            match case {
                1 => agent.ac.critic1.params[0] = f32::MAX,
                2 => {
                    poison_action_input(agent.ac.critic1.params);
                    poison_action_input(agent.ac.critic2.as_mut().unwrap().params);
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

    /// A step of ln α whose α = exp(ln α) overflows (ln α finite, above
    /// 88.7) is refused like any other diverged update: α stays finite,
    /// the agent unchanged (found by the `ffi_actor_critic` fuzz target,
    /// where `rlc_sac_alpha` then reported an infinite α).
    #[test]
    fn an_alpha_step_that_overflows_alpha_changes_nothing() {
        use super::super::off_policy::divergence::transition;
        let cfg = SacConfig {
            learning_starts: 8,
            random_steps: 0,
            batch_size: 4,
            replay_capacity: 16,
            entropy: EntropyCoefficient::Auto {
                initial: 1.0,
                target_entropy: Some(50.0),
            },
            alpha_learning_rate: Schedule::Constant(1000.0),
            ..point_config()
        };
        let mut mem = vec![0.0; Sac::mem_len(&cfg)];
        let mut agent = Sac::new(cfg, &mut mem, 5).unwrap();
        for _ in 0..8 {
            agent.observe(&transition(-0.5)).unwrap();
        }
        let before = state_bits(&agent);
        for _ in 0..2 {
            assert_eq!(agent.train_when_due(), Err(Error::Diverged));
            assert!(state_bits(&agent) == before, "the agent changed");
            assert_eq!(agent.ac.experience.due(), 1);
            assert_eq!(agent.alpha(), 1.0);
        }
    }

    /// An actor whose output is not finite (finite weights whose sums
    /// overflow and cancel into NaN) gives no action: `Diverged`, the output
    /// untouched.
    #[test]
    fn a_non_finite_action_is_refused() {
        use super::super::off_policy::divergence::poison_actor_output;
        let cfg = SacConfig {
            random_steps: 0,
            ..point_config()
        };
        let mut mem = vec![0.0; Sac::mem_len(&cfg)];
        let mut agent = Sac::new(cfg, &mut mem, 5).unwrap();
        let outputs = agent.cfg.actor.outputs();
        poison_actor_output(agent.ac.actor.params, outputs);
        let mut action = [7.0];
        assert_eq!(agent.act_greedy(&[0.5], &mut action), Err(Error::Diverged));
        assert_eq!(agent.act(&[0.5], &mut action), Err(Error::Diverged));
        assert_eq!(action, [7.0]);
    }

    /// The contract every agent keeps (`src/agents/conformance.rs`), on its
    /// made-up problem.
    mod contract {
        use crate::agents::conformance::*;
        use crate::agents::sac::{Sac, SacConfig};
        use crate::nn::Activation;

        #[test]
        fn keeps_the_contract() {
            let cfg = small_actor_critic!(SacConfig, 4, Activation::Linear);
            keeps_continuous_contract::<Sac<'static>>(cfg, 2);
        }
    }
}
