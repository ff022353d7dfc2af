//! Deep Q-learning with replay and a target network (Mnih et al. 2015,
//! Algorithm 1; the seed's Algorithm 3), with Double DQN (van Hasselt et
//! al. 2016), Huber loss, gradient clipping and proportional prioritised
//! replay (Schaul et al. 2016) as options.

use super::off_policy::too_large;
use super::{update_round, Counters, Transition};
use crate::error::{check_finite, check_len};
use crate::memory::{batch_len, carved_len, fitting, take};
use crate::nn::loss::Regression;
use crate::nn::{soft_update, Activation, MlpRef, MlpShape};
use crate::optim::{clip_global_norm, AdamConfig, Optimizer};
use crate::prioritized::{Priorities, PrioritizedConfig};
use crate::replay::{Batch, Replay, ReplayShape};
use crate::{Clock, Error, Rng, Schedule};

/// How the target network follows the online network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetUpdate {
    /// Copy the online parameters every `every` gradient updates (Mnih et
    /// al.'s C).
    Hard {
        /// Updates between copies.
        every: u32,
    },
    /// `θ' ← τθ + (1 − τ)θ'` after every gradient update.
    Polyak {
        /// τ in `(0, 1]`.
        tau: f32,
    },
}

/// Hyperparameters of [`Dqn`]. `Default` is the seed project's Table II
/// CartPole row as its code ran it: a 4 → 12 → 24 → 2 ReLU network, Adam at
/// 0.002 decayed linearly by 0.00015 over 300 episodes, γ = 0.95, ε from 1
/// to 0.01 linearly over 300 episodes, batch 32, training from 32
/// transitions on, one update per step, target copied every 4 updates,
/// replay of 80,000, sampled uniformly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DqnConfig {
    /// The Q-network: observation inputs, one linear output per action.
    pub network: MlpShape,
    /// Transitions the replay holds.
    pub replay_capacity: usize,
    /// Transitions per gradient update.
    pub batch_size: usize,
    /// Discount γ in `[0, 1]`.
    pub gamma: f32,
    /// The optimizer; its learning rate is replaced by `learning_rate`
    /// before every update.
    pub optimizer: Optimizer,
    /// Learning-rate schedule.
    pub learning_rate: Schedule,
    /// What the learning-rate schedule counts.
    pub learning_rate_clock: Clock,
    /// Exploration rate ε of ε-greedy.
    pub epsilon: Schedule,
    /// What the ε schedule counts.
    pub epsilon_clock: Clock,
    /// Transitions observed before the first update.
    pub learning_starts: u64,
    /// Environment steps between training rounds (SB3's `train_freq`).
    pub train_every: u32,
    /// Gradient updates per training round (SB3's `gradient_steps`).
    pub gradient_steps: u32,
    /// Target-network updates.
    pub target_update: TargetUpdate,
    /// Regression loss on `Q(s, a)` against its target.
    pub loss: Regression,
    /// Clip the gradient's global norm to this value; 0 disables clipping.
    pub max_grad_norm: f32,
    /// Double DQN: choose the next action with the online network and
    /// evaluate it with the target network.
    pub double_dqn: bool,
    /// Compatibility with the seed's code (report appendix I): regress on
    /// `0.1·Q(s, a) + 0.9·y` instead of `y`. Off by default; it only scales
    /// the gradient by 0.9 under MSE.
    pub seed_blended_target: bool,
    /// Proportional prioritised replay (Schaul et al. 2016; see
    /// [`crate::prioritized`]): transitions are sampled in proportion to
    /// `(|δ| + ε)^α` and each row's loss is weighted by its
    /// importance-sampling weight. `None` (the default) samples uniformly,
    /// with the bits of an agent built before the option existed.
    pub prioritized: Option<PrioritizedConfig>,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self {
            network: MlpShape::new(4)
                .dense(12, Activation::Relu)
                .dense(24, Activation::Relu)
                .dense(2, Activation::Linear),
            replay_capacity: 80_000,
            batch_size: 32,
            gamma: 0.95,
            optimizer: Optimizer::Adam(AdamConfig {
                learning_rate: 0.002,
                ..AdamConfig::default()
            }),
            learning_rate: Schedule::Linear {
                start: 0.002,
                end: 0.00185,
                steps: 300,
            },
            learning_rate_clock: Clock::Episodes,
            epsilon: Schedule::Linear {
                start: 1.0,
                end: 0.01,
                steps: 300,
            },
            epsilon_clock: Clock::Episodes,
            learning_starts: 32,
            train_every: 1,
            gradient_steps: 1,
            target_update: TargetUpdate::Hard { every: 4 },
            loss: Regression::Mse,
            max_grad_norm: 0.0,
            double_dqn: false,
            seed_blended_target: false,
            prioritized: None,
        }
    }
}

fn invalid(field: &'static str, reason: &'static str) -> Error {
    Error::InvalidConfig { field, reason }
}

impl DqnConfig {
    /// Checks every value and that the sizes fit together.
    pub fn validate(&self) -> Result<(), Error> {
        self.network.validate()?;
        if self.network.outputs() < 2 {
            return Err(invalid(
                "network",
                "needs one output per action, at least 2",
            ));
        }
        if self.network.outputs() >= 1 << 24 {
            return Err(invalid("network", "at most 2^24 actions"));
        }
        if self.network.layers()[self.network.depth() - 1].activation != Activation::Linear {
            return Err(invalid(
                "network",
                "the output layer must be linear (Q-values)",
            ));
        }
        if self.replay_capacity == 0 {
            return Err(invalid("replay_capacity", "must be > 0"));
        }
        if self.batch_size == 0 {
            return Err(invalid("batch_size", "must be > 0"));
        }
        if self.batch_size > self.replay_capacity {
            return Err(invalid("batch_size", "must not exceed replay_capacity"));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(invalid("gamma", "must be in [0, 1]"));
        }
        self.optimizer.validate()?;
        self.learning_rate
            .validate("learning_rate", 0.0, f32::MAX)?;
        self.epsilon.validate("epsilon", 0.0, 1.0)?;
        if self.train_every == 0 {
            return Err(invalid("train_every", "must be > 0"));
        }
        if self.gradient_steps == 0 {
            return Err(invalid("gradient_steps", "must be > 0"));
        }
        match self.target_update {
            TargetUpdate::Hard { every: 0 } => {
                return Err(invalid("target_update", "hard updates need every > 0"))
            }
            TargetUpdate::Polyak { tau } if !(tau > 0.0 && tau <= 1.0) => {
                return Err(invalid("target_update", "tau must be in (0, 1]"))
            }
            _ => {}
        }
        if let Regression::Huber { delta } = self.loss {
            if !(delta.is_finite() && delta > 0.0) {
                return Err(invalid("loss", "Huber delta must be finite and > 0"));
            }
        }
        if !(self.max_grad_norm.is_finite() && self.max_grad_norm >= 0.0) {
            return Err(invalid("max_grad_norm", "must be finite and >= 0"));
        }
        if let Some(prioritized) = &self.prioritized {
            prioritized.validate()?;
            // A batch's slots are kept as `u32`.
            if u32::try_from(self.replay_capacity).is_err() {
                return Err(invalid(
                    "replay_capacity",
                    "at most 2^32 - 1 with prioritized replay",
                ));
            }
        }
        checked_total(self).ok_or_else(too_large)?;
        Ok(())
    }

    /// Observation length.
    pub const fn obs_dim(&self) -> usize {
        self.network.inputs()
    }

    /// Number of actions.
    pub const fn actions(&self) -> usize {
        self.network.outputs()
    }

    const fn replay_shape(&self) -> ReplayShape {
        ReplayShape {
            capacity: self.replay_capacity,
            obs_dim: self.obs_dim(),
            action_dim: 1,
        }
    }
}

/// Every buffer [`Dqn::new`] carves out of the caller's memory, in order,
/// with its length for `cfg`, saturating (see [`crate::memory::sum`]): the
/// agent's memory layout, stated once. The prioritised ones are empty
/// without prioritised replay.
const fn buffer_lens(cfg: &DqnConfig) -> [usize; 19] {
    let net = &cfg.network;
    let b = cfg.batch_size;
    let p = net.param_count();
    let q = b.saturating_mul(net.outputs());
    let o = b.saturating_mul(net.inputs());
    let prioritized = cfg.prioritized.is_some() as usize;
    [
        p,                                                      // online network
        p,                                                      // target network
        p,                                                      // gradients
        cfg.optimizer.state_len(p),                             // optimizer state
        batch_len(net.tape_len(0), net.tape_len(1), b),         // training tape
        batch_len(net.scratch_len(0), net.scratch_len(1), b),   // batch scratch
        net.scratch_len(1) + net.outputs(),                     // acting's scratch
        q,                                                      // target's next-state values
        q,                                                      // online's next-state values
        q,                                                      // output gradient
        o,                                                      // observations
        o,                                                      // next observations
        b,                                                      // actions
        b,                                                      // rewards
        b,                                                      // not-done masks
        prioritized * b,                                        // a prioritised batch's weights
        prioritized * b,                                        // its slots (u32)
        cfg.replay_shape().mem_len(),                           // the replay
        prioritized * Priorities::mem_len(cfg.replay_capacity), // its sum tree
    ]
}

/// The floats of memory for `cfg`, if they fit one slice (configurations
/// from outside, the C API, may not). `cfg.network` must be valid (its
/// batch-independent sizes are then below 2^30).
const fn checked_total(cfg: &DqnConfig) -> Option<usize> {
    fitting(carved_len(&buffer_lens(cfg)))
}

/// The buffers of a [`Dqn`] inside the caller's memory.
#[derive(Debug)]
pub(crate) struct Buffers<'a> {
    pub(crate) online: &'a mut [f32],
    pub(crate) target: &'a mut [f32],
    grads: &'a mut [f32],
    pub(crate) optimizer_state: &'a mut [f32],
    tape: &'a mut [f32],
    scratch: &'a mut [f32],
    act_scratch: &'a mut [f32],
    next_q: &'a mut [f32],
    next_q_online: &'a mut [f32],
    grad_q: &'a mut [f32],
    obs: &'a mut [f32],
    next_obs: &'a mut [f32],
    actions: &'a mut [f32],
    rewards: &'a mut [f32],
    not_done: &'a mut [f32],
    /// A prioritised batch's importance-sampling weights, replaced row by
    /// row by the rows' new priorities once used (empty without
    /// prioritised replay).
    weights: &'a mut [f32],
    /// The slots of a prioritised batch.
    slots: &'a mut [u32],
}

/// The same memory as `u32` storage.
fn as_u32s(values: &mut [f32]) -> &mut [u32] {
    // Safety: `f32` and `u32` have the same size and alignment and every
    // bit pattern is a valid value of both; the result borrows `values`
    // mutably for its whole life, so nothing else aliases it.
    unsafe { core::slice::from_raw_parts_mut(values.as_mut_ptr().cast::<u32>(), values.len()) }
}

/// A DQN agent over caller memory.
///
/// ```
/// use rlcore::agents::dqn::{Dqn, DqnConfig};
/// use rlcore::agents::Transition;
/// let cfg = DqnConfig { replay_capacity: 1000, ..DqnConfig::default() };
/// let mut mem = vec![0.0f32; Dqn::mem_len(&cfg)];
/// let mut agent = Dqn::new(cfg, &mut mem, 42).unwrap();
/// let obs = [0.01, -0.02, 0.03, 0.0];
/// let action = agent.act(&obs).unwrap();
/// let next = [0.02, 0.1, 0.03, -0.2];
/// agent
///     .observe(&Transition { obs: &obs, action, reward: 1.0, next_obs: &next, terminated: false, truncated: false })
///     .unwrap();
/// assert_eq!(agent.train_when_due().unwrap(), None); // learning starts at 32 transitions
/// assert_eq!(agent.counters().steps, 1);
/// ```
#[derive(Debug)]
pub struct Dqn<'a> {
    cfg: DqnConfig,
    // The fields that a checkpoint saves are visible to `crate::persist`.
    pub(crate) rng: Rng,
    pub(crate) counters: Counters,
    optimizer: Optimizer,
    pub(crate) optimizer_steps: u32,
    pub(crate) pending_updates: u32,
    pub(crate) buffers: Buffers<'a>,
    pub(crate) replay: Replay<'a>,
    pub(crate) priorities: Option<Priorities<'a>>,
}

impl<'a> Dqn<'a> {
    /// Floats of memory an agent with `cfg` needs (assuming `cfg` is
    /// valid; [`Dqn::new`] checks).
    pub const fn mem_len(cfg: &DqnConfig) -> usize {
        carved_len(&buffer_lens(cfg))
    }

    /// An agent with freshly initialised networks (target = online), an
    /// empty replay, and a generator seeded from `seed`. `mem` must have
    /// exactly [`Dqn::mem_len`] floats; its contents are overwritten.
    pub fn new(cfg: DqnConfig, mem: &'a mut [f32], seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        check_len("agent memory", Self::mem_len(&cfg), mem.len())?;
        let mut rest = mem;
        // In `buffer_lens`'s order.
        let mut lens = buffer_lens(&cfg).into_iter();
        let mut next = || take(&mut rest, lens.next().unwrap_or(0));
        let buffers = Buffers {
            online: next(),
            target: next(),
            grads: next(),
            optimizer_state: next(),
            tape: next(),
            scratch: next(),
            act_scratch: next(),
            next_q: next(),
            next_q_online: next(),
            grad_q: next(),
            obs: next(),
            next_obs: next(),
            actions: next(),
            rewards: next(),
            not_done: next(),
            weights: next(),
            slots: as_u32s(next()),
        };
        let replay = Replay::new(cfg.replay_shape(), next())?;
        let priorities_mem = next();
        let priorities = match &cfg.prioritized {
            Some(p) => Some(Priorities::new(p, cfg.replay_capacity, priorities_mem)?),
            None => None,
        };
        let mut rng = Rng::new(seed);
        cfg.network.init_params(buffers.online, &mut rng)?;
        buffers.target.copy_from_slice(buffers.online);
        buffers.optimizer_state.fill(0.0);
        Ok(Self {
            cfg,
            rng,
            counters: Counters::default(),
            optimizer: cfg.optimizer,
            optimizer_steps: 0,
            pending_updates: 0,
            buffers,
            replay,
            priorities,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DqnConfig {
        &self.cfg
    }

    /// Steps, episodes and updates so far.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The online network's parameters.
    pub fn params(&self) -> &[f32] {
        self.buffers.online
    }

    /// The target network's parameters.
    pub fn target_params(&self) -> &[f32] {
        self.buffers.target
    }

    /// The replay buffer.
    pub fn replay(&self) -> &Replay<'a> {
        &self.replay
    }

    /// The replay's priorities, with prioritised replay.
    pub fn priorities(&self) -> Option<&Priorities<'a>> {
        self.priorities.as_ref()
    }

    fn clock(&self, clock: Clock) -> u32 {
        let count = match clock {
            Clock::Steps => self.counters.steps,
            Clock::Episodes => self.counters.episodes,
        };
        u32::try_from(count).unwrap_or(u32::MAX)
    }

    /// The exploration rate now.
    pub fn epsilon(&self) -> f32 {
        self.cfg.epsilon.value(self.clock(self.cfg.epsilon_clock))
    }

    /// The importance-sampling exponent β now, with prioritised replay.
    pub fn beta(&self) -> Option<f32> {
        let p = self.cfg.prioritized.as_ref()?;
        Some(p.beta.value(self.clock(p.beta_clock)))
    }

    /// The learning rate now.
    pub fn learning_rate(&self) -> f32 {
        self.cfg
            .learning_rate
            .value(self.clock(self.cfg.learning_rate_clock))
    }

    /// Q-values of one observation, into `q` (one per action).
    pub fn q_values(&mut self, obs: &[f32], q: &mut [f32]) -> Result<(), Error> {
        check_len("obs", self.cfg.obs_dim(), obs.len())?;
        check_len("q", self.cfg.actions(), q.len())?;
        check_finite("obs", obs)?;
        let net = MlpRef::trusted(&self.cfg.network, self.buffers.online);
        let scratch_len = self.cfg.network.scratch_len(1);
        net.predict(obs, 1, q, &mut self.buffers.act_scratch[..scratch_len])
    }

    /// The greedy action: the first action with the largest Q-value.
    pub fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        check_len("obs", self.cfg.obs_dim(), obs.len())?;
        check_finite("obs", obs)?;
        let scratch_len = self.cfg.network.scratch_len(1);
        let (scratch, q) = self.buffers.act_scratch.split_at_mut(scratch_len);
        let net = MlpRef::trusted(&self.cfg.network, self.buffers.online);
        net.predict(obs, 1, q, scratch)?;
        Ok(argmax(q) as u32)
    }

    /// An ε-greedy action (Mnih et al. 2015): a uniform random action with
    /// probability ε, else the greedy one. One uniform draw is made whatever
    /// the outcome (and a second for the random action), so the stream of
    /// draws does not depend on the network.
    pub fn act(&mut self, obs: &[f32]) -> Result<u32, Error> {
        check_len("obs", self.cfg.obs_dim(), obs.len())?;
        check_finite("obs", obs)?;
        if self.rng.uniform() < self.epsilon() {
            Ok(self.rng.below(self.cfg.actions() as u32))
        } else {
            self.act_greedy(obs)
        }
    }

    /// Stores a transition. A terminated or truncated transition ends the
    /// episode (the episode counter, and per-episode schedules, advance).
    /// Refused, changing nothing: wrong lengths, NaN or infinite values, an
    /// action outside `0..actions`.
    pub fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error> {
        if t.action as usize >= self.cfg.actions() {
            return Err(Error::InvalidAction);
        }
        let slot = self.replay.head();
        self.replay.push(
            t.obs,
            &[t.action as f32],
            t.reward,
            t.next_obs,
            t.terminated,
            t.truncated,
        )?;
        if let Some(priorities) = &mut self.priorities {
            priorities.on_push(slot);
        }
        self.counters.steps += 1;
        let steps = self.counters.steps;
        if steps >= self.cfg.learning_starts
            && self.replay.len() >= self.cfg.batch_size
            && steps.is_multiple_of(u64::from(self.cfg.train_every))
        {
            self.pending_updates = self.pending_updates.saturating_add(self.cfg.gradient_steps);
        }
        if t.terminated || t.truncated {
            self.counters.episodes += 1;
        }
        Ok(())
    }

    /// Ends an episode that the caller abandons without a terminated or
    /// truncated transition (for example a reset from outside).
    pub fn end_episode(&mut self) {
        self.counters.episodes += 1;
    }

    /// Runs the gradient updates due now and returns their mean loss, or
    /// `None` if none was due. An update whose loss, gradient, new
    /// parameters or optimizer moments would not be finite is refused with
    /// [`Error::Diverged`]: the agent is then exactly as before that update
    /// (networks, optimizer, counters, generator, and with prioritised
    /// replay the priorities; it and the updates after it stay due), the
    /// updates before it in the round stay applied. With prioritised replay
    /// a NaN or infinite TD error is refused the same way.
    pub fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        let due = self.pending_updates;
        update_round(
            self,
            due,
            |a| &mut a.rng,
            |a, due| a.pending_updates = due,
            Self::update,
        )
    }

    /// One gradient update on a sampled batch (uniformly, or by priority
    /// with importance-sampling weights); returns its (weighted) loss.
    /// Changes nothing but the generator and scratch buffers unless it
    /// succeeds: the loss and the rows' new priorities are checked before
    /// the backward pass, the optimizer checks the step before taking it,
    /// the target follows only a finite step (a Polyak average of finite
    /// values is finite), and the priorities are written last.
    fn update(&mut self) -> Result<f32, Error> {
        let cfg = self.cfg;
        let (batch, actions) = (cfg.batch_size, cfg.actions());
        let learning_rate = self.learning_rate();
        let beta = self.beta();
        let b = &mut self.buffers;
        let mut gathered = Batch {
            obs: b.obs,
            actions: b.actions,
            rewards: b.rewards,
            next_obs: b.next_obs,
            not_done: b.not_done,
        };
        match (&self.priorities, beta) {
            (Some(priorities), Some(beta)) => {
                let held = self.replay.len();
                priorities.sample(&mut self.rng, held, beta, b.slots, b.weights)?;
                self.replay.gather_slots(b.slots, &mut gathered)?;
            }
            _ => self.replay.sample(&mut self.rng, batch, &mut gathered)?,
        }

        // Targets y = r + γ·(1 − terminated)·Q'(s', a*), Mnih et al. eq. 2;
        // a* = argmax Q'(s', ·), or argmax Q(s', ·) for Double DQN.
        // The shape was validated and the parameter buffers sized by it in
        // `Dqn::new`; neither changes after.
        let net = &cfg.network;
        MlpRef::trusted(net, b.target).predict(b.next_obs, batch, b.next_q, b.scratch)?;
        if cfg.double_dqn {
            MlpRef::trusted(net, b.online).predict(
                b.next_obs,
                batch,
                b.next_q_online,
                b.scratch,
            )?;
        }
        let online = MlpRef::trusted(net, b.online);
        let q = online.forward_train(b.obs, batch, b.tape, None)?;
        b.grad_q.fill(0.0);
        let mut total = 0.0;
        let scale = 1.0 / batch as f32;
        for row in 0..batch {
            let next = &b.next_q[row * actions..(row + 1) * actions];
            let best = if cfg.double_dqn {
                next[argmax(&b.next_q_online[row * actions..(row + 1) * actions])]
            } else {
                next[argmax(next)]
            };
            let mut y = b.rewards[row] + cfg.gamma * b.not_done[row] * best;
            let a = b.actions[row] as usize;
            let q_sa = q[row * actions + a];
            if cfg.seed_blended_target {
                y = 0.1 * q_sa + 0.9 * y;
            }
            let (value, slope) = cfg.loss.eval(q_sa, y);
            // Schaul et al. 2016, Algorithm 1, line 12: the row's loss
            // scaled by its weight (1 when sampling uniformly, which
            // changes no bit).
            let weight = if self.priorities.is_some() {
                b.weights[row]
            } else {
                1.0
            };
            total += weight * value;
            b.grad_q[row * actions + a] = weight * slope * scale;
            if let Some(priorities) = &self.priorities {
                // Line 11: the row's new priority, kept until the step is
                // taken, in the place of its weight (used above).
                b.weights[row] = priorities.priority(q_sa - y).ok_or(Error::Diverged)?;
            }
        }
        let loss = total * scale;
        if !loss.is_finite() {
            return Err(Error::Diverged);
        }
        b.grads.fill(0.0);
        online.backward(b.obs, batch, b.tape, b.grad_q, Some(b.grads), None)?;
        if cfg.max_grad_norm > 0.0 {
            clip_global_norm(b.grads, cfg.max_grad_norm);
        }
        self.optimizer.set_learning_rate(learning_rate);
        self.optimizer.step(
            b.online,
            b.grads,
            b.optimizer_state,
            &mut self.optimizer_steps,
        )?;
        self.counters.updates += 1;
        match cfg.target_update {
            TargetUpdate::Hard { every } => {
                if self.counters.updates.is_multiple_of(u64::from(every)) {
                    b.target.copy_from_slice(b.online);
                }
            }
            TargetUpdate::Polyak { tau } => soft_update(b.target, b.online, tau),
        }
        if let Some(priorities) = &mut self.priorities {
            priorities.update(b.slots, b.weights);
        }
        Ok(loss)
    }
}

/// Index of the first largest value (NaN never wins).
fn argmax(values: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate() {
        if v > values[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;
    use std::vec::Vec;

    /// A corridor of `LEN` cells, one-hot observations; action 1 moves
    /// right, action 0 left (a wall at 0). Reaching the right end gives +1
    /// and terminates; every other step gives −0.01. Episodes are truncated
    /// after 20 steps. The optimal policy is "always right".
    const LEN: usize = 6;

    struct Corridor {
        pos: usize,
        t: usize,
    }

    impl Corridor {
        fn obs(&self) -> [f32; LEN] {
            let mut o = [0.0; LEN];
            o[self.pos] = 1.0;
            o
        }
        fn step(&mut self, action: u32) -> (f32, bool, bool) {
            self.t += 1;
            if action == 1 {
                self.pos += 1;
            } else if self.pos > 0 {
                self.pos -= 1;
            }
            if self.pos == LEN - 1 {
                return (1.0, true, false);
            }
            (-0.01, false, self.t >= 20)
        }
    }

    fn corridor_config() -> DqnConfig {
        DqnConfig {
            network: MlpShape::new(LEN)
                .dense(16, Activation::Relu)
                .dense(2, Activation::Linear),
            replay_capacity: 2000,
            batch_size: 32,
            gamma: 0.9,
            optimizer: Optimizer::Adam(AdamConfig::default()),
            learning_rate: Schedule::Constant(1e-3),
            epsilon: Schedule::Linear {
                start: 1.0,
                end: 0.05,
                steps: 1500,
            },
            epsilon_clock: Clock::Steps,
            learning_starts: 100,
            target_update: TargetUpdate::Hard { every: 50 },
            ..DqnConfig::default()
        }
    }

    /// Prioritised replay for the corridor: α 0.6, β from 0.4 to 1 over
    /// the 3,000 steps of the learning test.
    fn corridor_prioritized() -> PrioritizedConfig {
        PrioritizedConfig {
            beta: Schedule::Linear {
                start: 0.4,
                end: 1.0,
                steps: 3000,
            },
            ..PrioritizedConfig::default()
        }
    }

    /// Trains for `steps` environment steps; returns the losses seen.
    fn train(agent: &mut Dqn<'_>, steps: usize) -> Vec<f32> {
        let mut env = Corridor { pos: 0, t: 0 };
        let mut losses = Vec::new();
        for _ in 0..steps {
            let obs = env.obs();
            let action = agent.act(&obs).unwrap();
            let (reward, terminated, truncated) = env.step(action);
            let next = env.obs();
            agent
                .observe(&Transition {
                    obs: &obs,
                    action,
                    reward,
                    next_obs: &next,
                    terminated,
                    truncated,
                })
                .unwrap();
            if let Some(loss) = agent.train_when_due().unwrap() {
                losses.push(loss);
            }
            if terminated || truncated {
                env = Corridor { pos: 0, t: 0 };
            }
        }
        losses
    }

    /// Within 3,000 steps and a fixed seed, the greedy policy is optimal in
    /// every non-terminal cell, and Q(s, right) approaches the discounted
    /// return −0.01·(1 − γᵏ⁻¹)/(1 − γ) + γᵏ⁻¹ for k steps to the goal.
    /// Every buffer starts on a cache line, whatever the alignment of the
    /// memory: the last one carved (the replay) is aligned only if the
    /// slack counted for the skips before it sufficed.
    #[test]
    fn buffers_start_on_cache_lines() {
        let cfg = DqnConfig {
            replay_capacity: 100,
            ..DqnConfig::default()
        };
        crate::memory::assert_carved_on_lines(Dqn::mem_len(&cfg), |mem| {
            let agent = Dqn::new(cfg, mem, 1).unwrap();
            [
                &*agent.buffers.online,
                &*agent.buffers.grads,
                &*agent.buffers.optimizer_state,
                &*agent.buffers.tape,
                &*agent.buffers.not_done,
                &*agent.replay.obs,
            ]
            .map(<[f32]>::as_ptr)
            .to_vec()
        });
    }

    #[test]
    #[cfg_attr(
        miri,
        ignore = "a learning run of thousands of updates: hours under Miri; the same code runs in the small tests"
    )]
    fn learns_the_optimal_policy_on_a_corridor() {
        for (double_dqn, prioritized) in [
            (false, None),
            (true, None),
            (false, Some(corridor_prioritized())),
            (true, Some(corridor_prioritized())),
        ] {
            let cfg = DqnConfig {
                double_dqn,
                prioritized,
                ..corridor_config()
            };
            let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
            let mut agent = Dqn::new(cfg, &mut mem, 1).unwrap();
            let losses = train(&mut agent, 3000);
            assert!(!losses.is_empty());
            for pos in 0..LEN - 1 {
                let mut o = [0.0; LEN];
                o[pos] = 1.0;
                assert_eq!(
                    agent.act_greedy(&o).unwrap(),
                    1,
                    "double {double_dqn}, prioritized {prioritized:?}, cell {pos}"
                );
                let mut q = [0.0; 2];
                agent.q_values(&o, &mut q).unwrap();
                let k = (LEN - 1 - pos) as i32;
                let want = -0.01 * (1.0 - 0.9f32.powi(k - 1)) / 0.1 + 0.9f32.powi(k - 1);
                assert!(
                    (q[1] - want).abs() < 0.1,
                    "prioritized {prioritized:?}, cell {pos}: Q {} want {want}",
                    q[1]
                );
            }
        }
    }

    /// With `Hard { every: 3 }` the target equals the online network
    /// exactly after updates 3, 6, … and keeps the old copy in between.
    #[test]
    fn hard_target_copies_exactly_every_c_updates() {
        let cfg = DqnConfig {
            target_update: TargetUpdate::Hard { every: 3 },
            learning_starts: 32,
            ..corridor_config()
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 2).unwrap();
        assert_eq!(agent.params(), agent.target_params());
        let initial: Vec<f32> = agent.target_params().to_vec();
        train(&mut agent, 31);
        assert_eq!(agent.counters().updates, 0);
        let mut copies = 0;
        let mut last_copy = initial;
        for _ in 0..12 {
            train(&mut agent, 1);
            let updates = agent.counters().updates;
            assert!(updates > 0);
            if updates.is_multiple_of(3) {
                assert_eq!(agent.params(), agent.target_params(), "update {updates}");
                last_copy = agent.target_params().to_vec();
                copies += 1;
            } else {
                assert_eq!(agent.target_params(), &last_copy[..], "update {updates}");
                assert_ne!(agent.params(), agent.target_params());
            }
        }
        assert_eq!(copies, 4);
    }

    #[test]
    fn polyak_target_moves_by_tau() {
        let cfg = DqnConfig {
            target_update: TargetUpdate::Polyak { tau: 0.5 },
            ..corridor_config()
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 3).unwrap();
        train(&mut agent, 99);
        assert_eq!(agent.counters().updates, 0);
        let before: Vec<f32> = agent.target_params().to_vec();
        train(&mut agent, 1);
        assert_eq!(agent.counters().updates, 1);
        for ((&t, &b), &o) in agent
            .target_params()
            .iter()
            .zip(&before)
            .zip(agent.params())
        {
            assert_eq!(t, 0.5 * o + 0.5 * b);
        }
    }

    /// The bits of everything a prioritised agent keeps: its priorities
    /// and running maximum (empty for a uniform one).
    fn priority_bits(agent: &Dqn<'_>) -> Vec<u32> {
        agent.priorities().map_or(Vec::new(), |p| {
            let leaves = p.tree().priorities().iter().copied();
            leaves.chain([p.max_priority()]).map(f32::to_bits).collect()
        })
    }

    #[test]
    fn same_seed_same_bits() {
        for prioritized in [None, Some(corridor_prioritized())] {
            // Under Miri: a few updates on a small batch (minutes, not hours).
            let (cfg, steps) = if cfg!(miri) {
                let small = DqnConfig {
                    learning_starts: 16,
                    batch_size: 4,
                    replay_capacity: 64,
                    prioritized,
                    ..corridor_config()
                };
                (small, 40)
            } else {
                let cfg = DqnConfig {
                    prioritized,
                    ..corridor_config()
                };
                (cfg, 500)
            };
            let mut mem_a = vec![0.0; Dqn::mem_len(&cfg)];
            let mut mem_b = vec![0.0; Dqn::mem_len(&cfg)];
            let mut a = Dqn::new(cfg, &mut mem_a, 7).unwrap();
            let mut b = Dqn::new(cfg, &mut mem_b, 7).unwrap();
            let la = train(&mut a, steps);
            let lb = train(&mut b, steps);
            assert!(!la.is_empty() && la.len() == lb.len());
            assert!(la.iter().zip(&lb).all(|(x, y)| x.to_bits() == y.to_bits()));
            assert!(a
                .params()
                .iter()
                .zip(b.params())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
            assert_eq!(priority_bits(&a), priority_bits(&b));
            assert_eq!(priority_bits(&a).is_empty(), prioritized.is_none());
            let mut mem_c = vec![0.0; Dqn::mem_len(&cfg)];
            let mut c = Dqn::new(cfg, &mut mem_c, 8).unwrap();
            train(&mut c, steps);
            assert_ne!(a.params(), c.params());
            if prioritized.is_some() {
                assert_ne!(priority_bits(&a), priority_bits(&c));
            }
        }
    }

    /// Prioritised replay draws other batches than uniform replay from the
    /// same seed (the option is not silently ignored) and, with it off, the
    /// agent needs exactly the memory it needed before the option existed.
    #[test]
    fn prioritized_replay_changes_the_training_and_its_memory() {
        let uniform = corridor_config();
        let per = DqnConfig {
            prioritized: Some(corridor_prioritized()),
            ..uniform
        };
        let (cap, batch) = (uniform.replay_capacity, uniform.batch_size);
        assert_eq!(
            Dqn::mem_len(&per) - Dqn::mem_len(&uniform),
            2 * cap + 2 * batch
        );
        let mut mem_a = vec![0.0; Dqn::mem_len(&uniform)];
        let mut mem_b = vec![0.0; Dqn::mem_len(&per)];
        let mut a = Dqn::new(uniform, &mut mem_a, 7).unwrap();
        let mut b = Dqn::new(per, &mut mem_b, 7).unwrap();
        assert_eq!(a.params(), b.params());
        assert_eq!((a.beta(), b.beta()), (None, Some(0.4)));
        train(&mut a, 300);
        train(&mut b, 300);
        assert_ne!(a.params(), b.params());
    }

    #[test]
    fn bad_inputs_are_refused_and_change_nothing() {
        let cfg = corridor_config();
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 4).unwrap();
        let obs = [0.0; LEN];
        let mut nan = [0.0; LEN];
        nan[2] = f32::NAN;
        assert_eq!(agent.act(&nan), Err(Error::NonFinite("obs")));
        assert!(matches!(
            agent.act(&obs[..3]),
            Err(Error::BufferSize { .. })
        ));
        let t = |action, reward, next: &'static [f32]| Transition {
            obs: &[0.0; LEN],
            action,
            reward,
            next_obs: next,
            terminated: false,
            truncated: false,
        };
        assert_eq!(
            agent.observe(&t(2, 0.0, &[0.0; LEN])),
            Err(Error::InvalidAction)
        );
        assert_eq!(
            agent.observe(&t(0, f32::NAN, &[0.0; LEN])),
            Err(Error::NonFinite("reward"))
        );
        assert!(agent.observe(&t(0, 0.0, &[0.0; 3])).is_err());
        assert_eq!(agent.counters(), Counters::default());
        assert_eq!(agent.replay().len(), 0);
    }

    #[test]
    fn invalid_configs_are_refused() {
        let ok = corridor_config();
        let cases = [
            DqnConfig {
                batch_size: 0,
                ..ok
            },
            DqnConfig {
                replay_capacity: 0,
                ..ok
            },
            DqnConfig {
                batch_size: 3000,
                ..ok
            },
            DqnConfig { gamma: 1.5, ..ok },
            DqnConfig {
                gamma: f32::NAN,
                ..ok
            },
            DqnConfig {
                train_every: 0,
                ..ok
            },
            DqnConfig {
                target_update: TargetUpdate::Hard { every: 0 },
                ..ok
            },
            DqnConfig {
                target_update: TargetUpdate::Polyak { tau: 0.0 },
                ..ok
            },
            DqnConfig {
                learning_rate: Schedule::Constant(-1.0),
                ..ok
            },
            DqnConfig {
                epsilon: Schedule::Constant(2.0),
                ..ok
            },
            DqnConfig {
                loss: Regression::Huber { delta: 0.0 },
                ..ok
            },
            DqnConfig {
                network: MlpShape::new(LEN).dense(1, Activation::Linear),
                ..ok
            },
            DqnConfig {
                network: MlpShape::new(LEN).dense(2, Activation::Tanh),
                ..ok
            },
            DqnConfig {
                network: MlpShape::new(LEN),
                ..ok
            },
            DqnConfig {
                prioritized: Some(PrioritizedConfig {
                    alpha: -0.5,
                    ..PrioritizedConfig::default()
                }),
                ..ok
            },
            DqnConfig {
                prioritized: Some(PrioritizedConfig {
                    beta: Schedule::Constant(1.5),
                    ..PrioritizedConfig::default()
                }),
                ..ok
            },
            DqnConfig {
                prioritized: Some(PrioritizedConfig {
                    epsilon: 0.0,
                    ..PrioritizedConfig::default()
                }),
                ..ok
            },
            DqnConfig {
                prioritized: Some(PrioritizedConfig {
                    alpha: f32::NAN,
                    ..PrioritizedConfig::default()
                }),
                ..ok
            },
        ];
        for cfg in cases {
            assert!(cfg.validate().is_err(), "{cfg:?}");
            let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
            assert!(Dqn::new(cfg, &mut mem, 0).is_err());
        }
        let mut short = vec![0.0; Dqn::mem_len(&ok) - 1];
        assert!(matches!(
            Dqn::new(ok, &mut short, 0),
            Err(Error::BufferSize { .. })
        ));
    }

    /// The layout's saturating lengths, from the network's at 0 and 1 rows,
    /// are its exact lengths at the batch size (the affine decomposition of
    /// the tape is right, dropout included), and a configuration whose
    /// memory cannot be addressed, from a large replay or a large batch, is
    /// refused.
    #[test]
    fn layout_is_exact_and_refuses_overflow() {
        let with_dropout = MlpShape::new(5)
            .dense(33, Activation::Tanh)
            .dropout(0.2)
            .dense(7, Activation::Relu)
            .dense(3, Activation::Linear);
        for (network, batch_size, prioritized) in [
            (corridor_config().network, 32, None),
            (with_dropout, 1, None),
            (with_dropout, 77, None),
            (corridor_config().network, 32, Some(corridor_prioritized())),
            (with_dropout, 77, Some(corridor_prioritized())),
        ] {
            let cfg = DqnConfig {
                network,
                batch_size,
                prioritized,
                ..corridor_config()
            };
            cfg.validate().unwrap();
            let lens = buffer_lens(&cfg);
            assert_eq!(lens[4], network.tape_len(batch_size));
            assert_eq!(lens[5], network.scratch_len(batch_size));
            assert_eq!(checked_total(&cfg), Some(Dqn::mem_len(&cfg)));
        }
        crate::agents::assert_huge_memory_refused(|replay_capacity, batch_size| {
            DqnConfig {
                replay_capacity,
                batch_size,
                ..corridor_config()
            }
            .validate()
        });
    }

    fn checkpoint(agent: &Dqn<'_>) -> Vec<u8> {
        let mut bytes = vec![0u8; agent.saved_len().unwrap()];
        let len = agent.save(&mut bytes).unwrap();
        bytes.truncate(len);
        bytes
    }

    /// An update that diverges is refused and changes no bit of the agent
    /// (its checkpoint: both networks, the optimizer's moments and step
    /// count, counters, the update still due, the generator, the replay),
    /// and is refused again the same way when asked again. Three causes: a
    /// reward of f32::MAX (the loss overflows); a weight of f32::MAX (Q
    /// overflows); a reward of 1.5·10¹⁹, whose loss (2.25·10³⁸) is finite
    /// but whose gradient (3·10¹⁹) squared overflows Adam's second moment.
    /// Before, that last update was taken and left an infinite moment,
    /// which froze its parameter for good (its steps became m/∞ = 0). A
    /// fourth, a target of r + γ·Q' that overflows to ∞, makes the TD error
    /// itself infinite. With prioritised replay, each case also leaves the
    /// priorities and their running maximum as they were.
    #[test]
    fn a_diverged_update_changes_nothing() {
        let cases = [
            (0, TargetUpdate::Hard { every: 1 }),
            (1, TargetUpdate::Polyak { tau: 0.5 }),
            (2, TargetUpdate::Hard { every: 1 }),
            (2, TargetUpdate::Polyak { tau: 0.5 }),
            (3, TargetUpdate::Hard { every: 1 }),
        ];
        for ((case, target_update), prioritized) in cases
            .into_iter()
            .flat_map(|c| [(c, None), (c, Some(corridor_prioritized()))])
        {
            let cfg = DqnConfig {
                replay_capacity: 8,
                batch_size: 1,
                learning_starts: 1,
                target_update,
                prioritized,
                ..corridor_config()
            };
            let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
            let mut agent = Dqn::new(cfg, &mut mem, 6).unwrap();
            let mut obs = [0.0; LEN];
            obs[0] = 1.0;
            let reward = [f32::MAX, -0.01, 1.5e19, f32::MAX][case];
            agent
                .observe(&Transition {
                    obs: &obs,
                    action: 1,
                    reward,
                    next_obs: &obs,
                    terminated: case != 3,
                    truncated: false,
                })
                .unwrap();
            if case == 1 {
                agent.buffers.online[0] = f32::MAX;
            }
            if case == 3 {
                // The output biases of the target network: Q'(s', ·) ≈ 10³².
                let params = agent.buffers.target.len();
                agent.buffers.target[params - 2..].fill(1e32);
            }
            let before = checkpoint(&agent);
            let priorities_before = priority_bits(&agent);
            assert_eq!(priorities_before.is_empty(), prioritized.is_none());
            for _ in 0..2 {
                assert_eq!(agent.train_when_due(), Err(Error::Diverged), "case {case}");
                assert!(
                    checkpoint(&agent) == before,
                    "case {case}: the agent changed"
                );
                assert_eq!(priority_bits(&agent), priorities_before, "case {case}");
                assert_eq!(agent.pending_updates, 1);
            }
        }
    }

    /// A terminated one-step transition: its target is its reward.
    fn terminal(agent: &mut Dqn<'_>, cell: usize, reward: f32) {
        let mut obs = [0.0; LEN];
        obs[cell] = 1.0;
        agent
            .observe(&Transition {
                obs: &obs,
                action: 1,
                reward,
                next_obs: &obs,
                terminated: true,
                truncated: false,
            })
            .unwrap();
    }

    fn q_right(agent: &mut Dqn<'_>, cell: usize) -> f32 {
        let mut obs = [0.0; LEN];
        obs[cell] = 1.0;
        let mut q = [0.0; 2];
        agent.q_values(&obs, &mut q).unwrap();
        q[1]
    }

    /// A new transition gets the largest priority so far (1 at first); after
    /// a gradient step the replayed slot's priority is `(|δ| + ε)^α` of the
    /// TD error before the step, and the running maximum follows it.
    #[test]
    fn priorities_follow_the_td_errors() {
        let (alpha, epsilon) = (0.7, 0.01);
        let cfg = DqnConfig {
            replay_capacity: 4,
            batch_size: 1,
            learning_starts: 1,
            prioritized: Some(PrioritizedConfig {
                alpha,
                epsilon,
                ..PrioritizedConfig::default()
            }),
            ..corridor_config()
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 12).unwrap();
        let leaf = |agent: &Dqn<'_>, i| agent.priorities().unwrap().tree().get(i).unwrap();
        terminal(&mut agent, 0, 5.0);
        assert_eq!((leaf(&agent, 0), leaf(&agent, 1)), (1.0, 0.0));
        let q = q_right(&mut agent, 0);
        assert!(agent.train_when_due().unwrap().is_some());
        let want = libm::powf((q - 5.0).abs() + epsilon, alpha);
        assert!(
            (leaf(&agent, 0) - want).abs() < 1e-5 * want,
            "{} vs {want}",
            leaf(&agent, 0)
        );
        assert!(want > 1.0);
        let max = agent.priorities().unwrap().max_priority();
        assert_eq!(max, leaf(&agent, 0));
        // The next transition gets it too; the tree's total is the sum.
        terminal(&mut agent, 1, 0.0);
        assert_eq!(leaf(&agent, 1), max);
        assert_eq!(agent.priorities().unwrap().tree().total(), 2.0 * max);
    }

    /// The reported loss is the weighted mean `Σ wᵢ·(Qᵢ − yᵢ)² / B` of the
    /// batch the sampler draws (replayed here from a copy of the agent's
    /// generator), with weights that are not all 1.
    #[test]
    fn the_loss_is_weighted_by_importance_sampling() {
        let cfg = DqnConfig {
            replay_capacity: 5,
            batch_size: 4,
            learning_starts: 4,
            prioritized: Some(PrioritizedConfig {
                alpha: 1.0,
                beta: Schedule::Constant(1.0),
                ..PrioritizedConfig::default()
            }),
            ..corridor_config()
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 13).unwrap();
        let rewards = [0.0, 3.0, -2.0, 8.0, 1.0];
        for (cell, &r) in rewards[..4].iter().enumerate() {
            terminal(&mut agent, cell, r);
        }
        // The first update gives the four slots their own priorities
        // (a batch of 4 strata over 4 equal priorities holds each once).
        agent.train_when_due().unwrap();
        terminal(&mut agent, 4, rewards[4]); // priority: the maximum
        let q: Vec<f32> = (0..5).map(|cell| q_right(&mut agent, cell)).collect();
        let mut rng = agent.rng.clone();
        let (mut slots, mut weights) = ([0u32; 4], [0.0f32; 4]);
        agent
            .priorities()
            .unwrap()
            .sample(&mut rng, 5, 1.0, &mut slots, &mut weights)
            .unwrap();
        assert!(weights.iter().any(|&w| w < 0.99), "{weights:?}");
        let want: f32 = slots
            .iter()
            .zip(&weights)
            .map(|(&i, &w)| {
                let i = i as usize;
                w * (q[i] - rewards[i]).powi(2)
            })
            .sum::<f32>()
            / 4.0;
        let loss = agent.train_when_due().unwrap().unwrap();
        assert!(
            (loss - want).abs() < 1e-4 * want,
            "loss {loss}, want {want}"
        );
    }

    /// β follows its schedule on its clock.
    #[test]
    fn beta_is_annealed() {
        let cfg = DqnConfig {
            replay_capacity: 100,
            learning_starts: 1000,
            prioritized: Some(PrioritizedConfig {
                beta: Schedule::Linear {
                    start: 0.4,
                    end: 1.0,
                    steps: 40,
                },
                beta_clock: Clock::Steps,
                ..PrioritizedConfig::default()
            }),
            ..corridor_config()
        };
        let mut mem = vec![0.0; Dqn::mem_len(&cfg)];
        let mut agent = Dqn::new(cfg, &mut mem, 14).unwrap();
        assert_eq!(agent.beta(), Some(0.4));
        for _ in 0..20 {
            terminal(&mut agent, 0, 0.0);
        }
        assert!((agent.beta().unwrap() - 0.7).abs() < 1e-6);
        for _ in 0..30 {
            terminal(&mut agent, 0, 0.0);
        }
        assert_eq!(agent.beta(), Some(1.0));
        let episodes = DqnConfig {
            prioritized: Some(PrioritizedConfig {
                beta_clock: Clock::Episodes,
                ..cfg.prioritized.unwrap()
            }),
            ..cfg
        };
        let mut mem = vec![0.0; Dqn::mem_len(&episodes)];
        let mut agent = Dqn::new(episodes, &mut mem, 14).unwrap();
        agent.end_episode();
        assert!((agent.beta().unwrap() - 0.415).abs() < 1e-6);
    }

    /// The contract every agent keeps (`src/agents/conformance.rs`), on its
    /// made-up problem.
    mod contract {
        use crate::agents::conformance::*;
        use crate::agents::dqn::{Dqn, DqnConfig};
        use crate::nn::{Activation, MlpShape};
        use crate::prioritized::PrioritizedConfig;

        fn dqn_config() -> DqnConfig {
            DqnConfig {
                network: MlpShape::new(OBS)
                    .dense(8, Activation::Relu)
                    .dense(3, Activation::Linear),
                replay_capacity: 128,
                batch_size: 8,
                learning_starts: 40,
                ..DqnConfig::default()
            }
        }

        #[test]
        fn keeps_the_contract() {
            keeps_discrete_contract::<Dqn<'static>>(dqn_config(), 3);
            let per = DqnConfig {
                prioritized: Some(PrioritizedConfig::default()),
                ..dqn_config()
            };
            keeps_discrete_contract::<Dqn<'static>>(per, 3);
        }
    }
}
