//! What DDPG, TD3 and SAC share: experience collected into a replay in
//! normalised action units, the training schedule, and a network trained
//! with its optional target and its optimizer state, all over caller memory.

use super::actor::{invalid, ActionBounds, MAX_ACTION_DIM};
use super::{Counters, Transition};
use crate::error::{check_finite, check_len};
use crate::nn::{soft_update, CriticShape, MlpShape};
use crate::optim::{clip_global_norm, Optimizer};
use crate::replay::{Batch, Replay, ReplayShape};
use crate::{Clock, Error, Rng};

pub(super) use crate::memory::{batch_len, carved_len, fitting, slack, sum, take};

/// The value of a counter for a schedule.
pub(super) fn clock(counters: &Counters, clock: Clock) -> u32 {
    let count = match clock {
        Clock::Steps => counters.steps,
        Clock::Episodes => counters.episodes,
    };
    u32::try_from(count).unwrap_or(u32::MAX)
}

/// The checks every off-policy configuration shares.
pub(super) struct Common {
    pub replay_capacity: usize,
    pub batch_size: usize,
    pub gamma: f32,
    pub tau: f32,
    pub train_every: u32,
    pub gradient_steps: u32,
    pub max_grad_norm: f32,
}

impl Common {
    pub(super) fn validate(&self) -> Result<(), Error> {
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
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(invalid("tau", "must be in (0, 1]"));
        }
        if self.train_every == 0 {
            return Err(invalid("train_every", "must be > 0"));
        }
        if self.gradient_steps == 0 {
            return Err(invalid("gradient_steps", "must be > 0"));
        }
        if !(self.max_grad_norm.is_finite() && self.max_grad_norm >= 0.0) {
            return Err(invalid("max_grad_norm", "must be finite and >= 0"));
        }
        Ok(())
    }
}

/// When updates are due.
#[derive(Clone, Copy, Debug)]
pub(super) struct TrainSchedule {
    pub batch_size: usize,
    pub learning_starts: u64,
    pub random_steps: u64,
    pub train_every: u32,
    pub gradient_steps: u32,
}

/// Floats of the replay and the sampled batch (saturating, as every
/// layout: see [`crate::memory::sum`]).
pub(super) const fn experience_len(
    capacity: usize,
    obs_dim: usize,
    action_dim: usize,
    batch: usize,
) -> usize {
    let shape = ReplayShape {
        capacity,
        obs_dim,
        action_dim,
    };
    carved_len(&experience_lens(shape, batch))
}

/// The first buffers of an actor-critic's work for batches of `b`: the
/// actor's tape, the critics' tape (shared: they train one after the
/// other) and a prediction's scratch (the larger network's); saturating.
pub(super) const fn tape_lens(actor: &MlpShape, critic: &CriticShape, b: usize) -> [usize; 3] {
    let (a, c) = (actor, critic);
    let (actor_scratch, critic_scratch) = (
        batch_len(a.scratch_len(0), a.scratch_len(1), b),
        batch_len(c.scratch_len(0), c.scratch_len(1), b),
    );
    [
        batch_len(a.tape_len(0), a.tape_len(1), b),
        batch_len(c.tape_len(0), c.tape_len(1), b),
        if actor_scratch > critic_scratch {
            actor_scratch
        } else {
            critic_scratch
        },
    ]
}

/// Buffers [`Experience::new`] carves: five of the batch and the replay.
const EXPERIENCE_BUFFERS: usize = 6;

/// Every buffer [`Experience::new`] carves, in order, with its length.
const fn experience_lens(shape: ReplayShape, b: usize) -> [usize; EXPERIENCE_BUFFERS] {
    [
        b.saturating_mul(shape.obs_dim),    // the batch's observations
        b.saturating_mul(shape.action_dim), // actions
        b,                                  // rewards
        b.saturating_mul(shape.obs_dim),    // next observations
        b,                                  // not-done masks
        shape.mem_len(),                    // the replay
    ]
}

/// The alignment slack an agent's layout counts for `networks` trained
/// networks, `work` buffers of its own and its experience: at most this
/// many floats are left over once everything is carved.
pub(super) const fn carved_slack(networks: usize, work: usize) -> usize {
    slack(work + TRAINED_BUFFERS * networks + EXPERIENCE_BUFFERS)
}

/// Buffers [`Trained::carve`] takes.
const TRAINED_BUFFERS: usize = 5;

/// The error of a configuration whose memory does not fit one slice
/// ([`crate::memory::fitting`] refused it).
pub(super) fn too_large() -> Error {
    invalid(
        "replay_capacity",
        "the agent's memory would exceed what one f32 slice can address",
    )
}

/// The replay, the batch it is sampled into, the counters and the
/// training schedule.
#[derive(Debug)]
pub(crate) struct Experience<'a> {
    pub bounds: ActionBounds,
    pub replay: Replay<'a>,
    pub batch: Batch<'a>,
    pub counters: Counters,
    schedule: TrainSchedule,
    // Saved by checkpoints (`crate::persist`), as are the counters.
    pub(crate) pending: u32,
}

impl<'a> Experience<'a> {
    /// Carves the replay and the batch out of `rest`
    /// ([`experience_len`] floats).
    pub(super) fn new(
        obs_dim: usize,
        bounds: ActionBounds,
        replay_capacity: usize,
        schedule: TrainSchedule,
        rest: &mut &'a mut [f32],
    ) -> Result<Self, Error> {
        let shape = ReplayShape {
            capacity: replay_capacity,
            obs_dim,
            action_dim: bounds.dim(),
        };
        // In `experience_lens`'s order.
        let mut lens = experience_lens(shape, schedule.batch_size).into_iter();
        let mut next = || take(rest, lens.next().unwrap_or(0));
        let batch = Batch {
            obs: next(),
            actions: next(),
            rewards: next(),
            next_obs: next(),
            not_done: next(),
        };
        let replay = Replay::new(shape, next())?;
        Ok(Self {
            bounds,
            replay,
            batch,
            counters: Counters::default(),
            schedule,
            pending: 0,
        })
    }

    /// `true` while actions are drawn uniformly from the bounds.
    pub(super) fn in_random_phase(&self) -> bool {
        self.counters.steps < self.schedule.random_steps
    }

    /// Checks an observation handed to `act`.
    pub(super) fn check_act(&self, obs: &[f32], action: &[f32]) -> Result<(), Error> {
        check_len("obs", self.replay.shape().obs_dim, obs.len())?;
        check_finite("obs", obs)?;
        check_len("action", self.bounds.dim(), action.len())
    }

    /// A uniform action in the bounds (SB3's `action_space.sample()`
    /// during `learning_starts`).
    pub(super) fn random_action(&self, rng: &mut Rng, action: &mut [f32]) {
        let mut unit = [0.0; MAX_ACTION_DIM];
        let unit = &mut unit[..self.bounds.dim()];
        for u in unit.iter_mut() {
            *u = rng.uniform_in(-1.0, 1.0);
        }
        self.bounds.to_env(unit, action);
    }

    /// Stores a transition (its action mapped to `[−1, 1]`), counts it and
    /// any updates it makes due; returns `true` if it ended the episode.
    /// Refused, changing nothing: wrong lengths, NaN or infinite values, an
    /// action outside the bounds.
    pub(super) fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<bool, Error> {
        let dim = self.bounds.dim();
        check_len("action", dim, t.action.len())?;
        check_finite("action", t.action)?;
        if !self.bounds.contains(t.action) {
            return Err(Error::InvalidAction);
        }
        let mut unit = [0.0; MAX_ACTION_DIM];
        self.bounds.to_unit(t.action, &mut unit[..dim]);
        self.replay.push(
            t.obs,
            &unit[..dim],
            t.reward,
            t.next_obs,
            t.terminated,
            t.truncated,
        )?;
        self.counters.steps += 1;
        let steps = self.counters.steps;
        let s = &self.schedule;
        if steps >= s.learning_starts
            && self.replay.len() >= s.batch_size
            && steps.is_multiple_of(u64::from(s.train_every))
        {
            self.pending = self.pending.saturating_add(s.gradient_steps);
        }
        let ended = t.terminated || t.truncated;
        if ended {
            self.counters.episodes += 1;
        }
        Ok(ended)
    }

    /// The updates due now.
    pub(super) fn due(&self) -> u32 {
        self.pending
    }

    /// Sets the updates still due (after a training round: 0, or those
    /// left when one diverged).
    pub(super) fn set_due(&mut self, due: u32) {
        self.pending = due;
    }

    /// Draws a batch uniformly with replacement.
    pub(super) fn sample(&mut self, rng: &mut Rng) -> Result<(), Error> {
        self.replay
            .sample(rng, self.schedule.batch_size, &mut self.batch)
    }
}

/// A network's parameters with its target copy (empty if it has none), its
/// gradient, its optimizer state, and the parameters of the step being
/// taken (empty unless the network is read between its step's check and
/// its commit: a critic the actor learns through).
#[derive(Debug)]
pub(crate) struct Trained<'a> {
    pub params: &'a mut [f32],
    pub target: &'a mut [f32],
    pub grads: &'a mut [f32],
    // The optimizer's state and step count, saved by checkpoints
    // (`crate::persist`) with the parameters and the target.
    pub(crate) state: &'a mut [f32],
    staged: &'a mut [f32],
    pub(crate) steps: u32,
}

impl<'a> Trained<'a> {
    pub(super) const fn mem_len(
        params: usize,
        target: bool,
        staged: bool,
        optimizer: &Optimizer,
    ) -> usize {
        carved_len(&Self::buffer_lens(params, target, staged, optimizer))
    }

    /// Every buffer [`Trained::carve`] takes, in order, with its length;
    /// the absent ones empty.
    const fn buffer_lens(
        params: usize,
        target: bool,
        staged: bool,
        optimizer: &Optimizer,
    ) -> [usize; TRAINED_BUFFERS] {
        [
            params,                          // parameters
            if target { params } else { 0 }, // target
            params,                          // gradient
            optimizer.state_len(params),     // optimizer state
            if staged { params } else { 0 }, // the step being taken
        ]
    }

    /// Carves the buffers out of `rest`; parameters, target and state are
    /// zero until [`Trained::init`].
    pub(super) fn carve(
        rest: &mut &'a mut [f32],
        params: usize,
        target: bool,
        staged: bool,
        optimizer: &Optimizer,
    ) -> Self {
        // In `buffer_lens`'s order.
        let mut lens = Self::buffer_lens(params, target, staged, optimizer).into_iter();
        let mut next = || take(rest, lens.next().unwrap_or(0));
        Self {
            params: next(),
            target: next(),
            grads: next(),
            state: next(),
            staged: next(),
            steps: 0,
        }
    }

    /// Copies the freshly drawn parameters to the target, zeroes the state.
    // One copy for the three networks, not one inlined per network: the
    // firmware's TD3 image is 184 bytes smaller.
    #[inline(never)]
    pub(super) fn init(&mut self) {
        if !self.target.is_empty() {
            self.target.copy_from_slice(self.params);
        }
        self.state.fill(0.0);
        self.grads.fill(0.0);
    }

    /// Clips the gradient (if `max_grad_norm > 0`) and checks the optimizer
    /// step at `learning_rate` without taking it: [`Error::Diverged`] if a
    /// parameter or state value would not be finite. With `stage`, the new
    /// parameters are written to the staging buffer ([`Trained::staged`]).
    /// Nothing but the gradient changes; [`Trained::commit`] takes the step.
    pub(super) fn check(
        &mut self,
        optimizer: &Optimizer,
        learning_rate: f32,
        max_grad_norm: f32,
        stage: bool,
    ) -> Result<(), Error> {
        if max_grad_norm > 0.0 {
            clip_global_norm(self.grads, max_grad_norm);
        }
        let out = if stage { Some(&mut *self.staged) } else { None };
        with_rate(optimizer, learning_rate).stage(
            self.params,
            self.grads,
            self.state,
            self.steps,
            out,
        )
    }

    /// The parameters the checked step gives (after `check` with `stage`).
    pub(super) fn staged(&self) -> &[f32] {
        self.staged
    }

    /// Takes the step [`Trained::check`] accepted (same optimizer and
    /// learning rate; the gradient as `check` left it).
    pub(super) fn commit(&mut self, optimizer: &Optimizer, learning_rate: f32) {
        with_rate(optimizer, learning_rate).apply(
            self.params,
            self.grads,
            self.state,
            &mut self.steps,
        );
    }

    /// [`Trained::check`] then [`Trained::commit`]: one optimizer step, or
    /// [`Error::Diverged`] and nothing changed but the gradient.
    pub(super) fn step(
        &mut self,
        optimizer: &Optimizer,
        learning_rate: f32,
        max_grad_norm: f32,
    ) -> Result<(), Error> {
        self.check(optimizer, learning_rate, max_grad_norm, false)?;
        self.commit(optimizer, learning_rate);
        Ok(())
    }

    /// `θ' ← τθ + (1 − τ)θ'` (Lillicrap et al. 2015, Algorithm 1).
    pub(super) fn soft_update(&mut self, tau: f32) {
        soft_update(self.target, self.params, tau);
    }
}

/// The networks of an off-policy actor-critic, for [`ActorCritic::new`]:
/// the actor (with a target copy for DDPG and TD3, without for SAC) and
/// one critic (DDPG) or two (TD3, SAC), each with its target.
#[derive(Clone, Copy, Debug)]
pub(super) struct Networks<'c> {
    pub actor: &'c MlpShape,
    pub critic: &'c CriticShape,
    pub optimizer: &'c Optimizer,
    /// The actor has a target (DDPG, TD3).
    pub actor_target: bool,
    /// A second critic (TD3, SAC).
    pub twin: bool,
    /// The second critic's step is staged too: the actor learns through
    /// both critics' new parameters (SAC), not the first's alone (TD3).
    pub second_staged: bool,
}

impl Networks<'_> {
    /// Floats of the networks' memory, saturating.
    // Inlined into each agent's length (64 bytes of the TD3 firmware image).
    #[inline]
    pub(super) const fn mem_len(&self) -> usize {
        let (a, c, opt) = (
            self.actor.param_count(),
            self.critic.param_count(),
            self.optimizer,
        );
        sum(&[
            Trained::mem_len(a, self.actor_target, false, opt),
            Trained::mem_len(c, true, true, opt),
            self.twin as usize * Trained::mem_len(c, true, self.second_staged, opt),
        ])
    }

    /// Networks it trains.
    pub(super) const fn count(&self) -> usize {
        2 + self.twin as usize
    }
}

/// What DDPG, TD3 and SAC are made of besides their update: the trained
/// networks, the experience and its schedule, the generator every random
/// draw comes from, and the last actor loss. Built, acted, fed and counted
/// here once; each agent adds its work buffers and its update.
#[derive(Debug)]
pub(crate) struct ActorCritic<'a> {
    // Saved by checkpoints (`crate::persist`).
    pub(crate) rng: Rng,
    pub(crate) actor: Trained<'a>,
    pub(crate) critic1: Trained<'a>,
    /// `None` with one critic (DDPG).
    pub(crate) critic2: Option<Trained<'a>>,
    pub(crate) experience: Experience<'a>,
    pub(crate) actor_loss: Option<f32>,
}

impl<'a> ActorCritic<'a> {
    /// Carves from `mem`, in this order, the networks, the agent's own
    /// `work_buffers` buffers (by `carve_work`) and the experience, then
    /// draws the actor's and the critics' parameters, in that order, from
    /// a generator seeded by `seed` (targets equal to them). `mem` must
    /// hold exactly what they take (the agent checked its length).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new<W>(
        nets: Networks<'_>,
        obs_dim: usize,
        bounds: ActionBounds,
        replay_capacity: usize,
        schedule: TrainSchedule,
        mem: &'a mut [f32],
        seed: u64,
        work_buffers: usize,
        carve_work: impl FnOnce(&mut &'a mut [f32]) -> W,
    ) -> Result<(Self, W), Error> {
        let mut rest = mem;
        let opt = nets.optimizer;
        let (a, c) = (nets.actor.param_count(), nets.critic.param_count());
        let mut actor = Trained::carve(&mut rest, a, nets.actor_target, false, opt);
        let mut critic1 = Trained::carve(&mut rest, c, true, true, opt);
        let mut critic2 = nets
            .twin
            .then(|| Trained::carve(&mut rest, c, true, nets.second_staged, opt));
        let work = carve_work(&mut rest);
        let experience = Experience::new(obs_dim, bounds, replay_capacity, schedule, &mut rest)?;
        debug_assert!(
            rest.len() <= carved_slack(nets.count(), work_buffers),
            "the agent's length counts every buffer once"
        );
        let mut rng = Rng::new(seed);
        nets.actor.init_params(actor.params, &mut rng)?;
        nets.critic.init_params(critic1.params, &mut rng)?;
        if let Some(critic2) = &mut critic2 {
            nets.critic.init_params(critic2.params, &mut rng)?;
            critic2.init();
        }
        actor.init();
        critic1.init();
        let ac = Self {
            rng,
            actor,
            critic1,
            critic2,
            experience,
            actor_loss: None,
        };
        Ok((ac, work))
    }

    /// Steps, episodes and (critic) updates so far.
    pub(super) fn counters(&self) -> Counters {
        self.experience.counters
    }

    /// Critic `index` (0 or 1): the first for any index when there is one.
    pub(super) fn critic(&self, index: usize) -> &Trained<'a> {
        match (index, &self.critic2) {
            (1, Some(second)) => second,
            _ => &self.critic1,
        }
    }

    /// The actor's output row for one observation into `row`; a row that
    /// is not finite is refused with [`Error::Diverged`].
    pub(super) fn actor_row(
        &self,
        shape: &MlpShape,
        obs: &[f32],
        row: &mut [f32],
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        let net = crate::nn::MlpRef::new(shape, self.actor.params)?;
        let len = shape.scratch_len(1);
        net.predict(obs, 1, row, &mut scratch[..len])?;
        if crate::linalg::all_finite(row) {
            Ok(())
        } else {
            Err(Error::Diverged)
        }
    }

    /// During the random steps writes a uniform action in the bounds into
    /// `action` (checked by the caller) and returns `true`.
    pub(super) fn random_act(&mut self, action: &mut [f32]) -> bool {
        let random = self.experience.in_random_phase();
        if random {
            self.experience.random_action(&mut self.rng, action);
        }
        random
    }

    /// Stores a transition ([`Experience::observe`]); `true` if it ended
    /// the episode.
    pub(super) fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<bool, Error> {
        self.experience.observe(t)
    }

    /// Counts an episode the caller abandons.
    pub(super) fn end_episode(&mut self) {
        self.experience.counters.episodes += 1;
    }
}

#[cfg(test)]
impl Trained<'_> {
    /// Every bit of the network's state (parameters, target, optimizer
    /// moments and step count; not the gradient or staging scratch).
    pub(super) fn bits(&self, out: &mut std::vec::Vec<u32>) {
        let values = self.params.iter().chain(&*self.target).chain(&*self.state);
        out.extend(values.map(|v| v.to_bits()));
        out.push(self.steps);
    }
}

#[cfg(test)]
impl Experience<'_> {
    /// Every bit of the replay, the counters and the updates due.
    pub(super) fn bits(&self, out: &mut std::vec::Vec<u32>) {
        let r = &self.replay;
        let columns = r.obs.iter().chain(&*r.next_obs).chain(&*r.actions);
        out.extend(
            columns
                .chain(&*r.rewards)
                .chain(&*r.flags)
                .map(|v| v.to_bits()),
        );
        for v in [
            r.len as u64,
            r.head as u64,
            self.counters.steps,
            self.counters.episodes,
        ] {
            out.extend([v as u32, (v >> 32) as u32]);
        }
        out.extend([
            self.counters.updates as u32,
            (self.counters.updates >> 32) as u32,
        ]);
        out.push(self.pending);
    }
}

fn with_rate(optimizer: &Optimizer, learning_rate: f32) -> Optimizer {
    let mut optimizer = *optimizer;
    optimizer.set_learning_rate(learning_rate);
    optimizer
}

/// What the agents' tests of refused updates share.
#[cfg(test)]
pub(super) mod divergence {
    /// Sets the weights from the action input of a concatenated critic with
    /// one state input and 32 first-layer units (the second row of its
    /// first layer) to 10³⁰. With replayed actions of 0 the critic's loss
    /// and step stay finite; through the actor's actions, which are not 0,
    /// dQ/da and the actor's gradient become so large that their squares
    /// overflow Adam's second moment: the actor's step is refused after the
    /// critic's was checked.
    pub fn poison_action_input(critic: &mut [f32]) {
        for w in &mut critic[32..64] {
            *w = 1e30;
        }
    }

    /// Makes an actor's output NaN from finite weights: hidden weights of
    /// f32::MAX make every ReLU unit infinite (ReLU maps NaN to 0, so they
    /// must all be positive); the output layer's weights (after 32 hidden
    /// units, `outputs` of them each) of alternating sign then add +∞ and
    /// −∞.
    pub fn poison_actor_output(actor: &mut [f32], outputs: usize) {
        let n = actor.len();
        let (hidden, last) = actor.split_at_mut(n - 33 * outputs);
        hidden.fill(f32::MAX);
        for (i, w) in last.iter_mut().enumerate() {
            *w = if i % 2 == 0 { f32::MAX } else { -f32::MAX };
        }
    }

    /// The transition every case observes (action 0, the middle of the
    /// bounds).
    pub fn transition(reward: f32) -> super::Transition<'static, &'static [f32]> {
        super::Transition {
            obs: &[0.5],
            action: &[0.0],
            reward,
            next_obs: &[0.4],
            terminated: false,
            truncated: false,
        }
    }
}

/// A one-dimensional control problem for the agents' learning tests:
/// drive a point to the origin.
#[cfg(test)]
pub(super) mod point {
    use super::super::{ContinuousAgent, Transition};
    use crate::Rng;
    use std::vec::Vec;

    /// Action bound: the action is a velocity command in `[−LIMIT, LIMIT]`,
    /// deliberately not `[−1, 1]` so that the scaling is exercised.
    pub const LIMIT: f32 = 2.0;
    /// Position change per unit of action.
    const GAIN: f32 = 0.125;
    /// Episodes are truncated after this many steps.
    pub const HORIZON: u32 = 25;
    /// Within this distance of the origin the episode terminates.
    const GOAL: f32 = 0.05;

    /// Position `x` in `[−1.5, 1.5]`, start uniform in `[−1, 1]`;
    /// `x ← clamp(x + GAIN·a)`, reward `−|x|`; reaching `|x| < GOAL`
    /// terminates (reward 0 from then on, so no bootstrap), else the time
    /// limit truncates. The best policy moves at full speed towards 0 and
    /// then holds; doing nothing from `|x| = 0.5` returns about −12.5.
    pub struct Point {
        pub x: f32,
        t: u32,
    }

    impl Point {
        pub fn new(x: f32) -> Self {
            Self { x, t: 0 }
        }
        pub fn random(rng: &mut Rng) -> Self {
            Self::new(rng.uniform_in(-1.0, 1.0))
        }
        pub fn obs(&self) -> [f32; 1] {
            [self.x]
        }
        /// Returns (reward, terminated, truncated).
        pub fn step(&mut self, action: f32) -> (f32, bool, bool) {
            self.t += 1;
            self.x = (self.x + GAIN * action).clamp(-1.5, 1.5);
            if self.x.abs() < GOAL {
                return (0.0, true, false);
            }
            (-self.x.abs(), false, self.t >= HORIZON)
        }
    }

    /// Trains for `steps` environment steps; returns the losses seen.
    pub fn train<'m>(agent: &mut impl ContinuousAgent<'m>, steps: usize, seed: u64) -> Vec<f32> {
        let mut rng = Rng::new(seed);
        let mut env = Point::random(&mut rng);
        let mut losses = Vec::new();
        for _ in 0..steps {
            let obs = env.obs();
            let mut action = [0.0];
            agent.act(&obs, &mut action).unwrap();
            let (reward, terminated, truncated) = env.step(action[0]);
            let next = env.obs();
            agent
                .observe(&Transition {
                    obs: &obs,
                    action: &action,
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
                env = Point::random(&mut rng);
            }
        }
        losses
    }

    /// Mean return of `policy` from 21 starts evenly spread over `[−1, 1]`.
    pub fn mean_return(mut policy: impl FnMut(f32) -> f32) -> f32 {
        let mut total = 0.0;
        for k in 0..21 {
            let mut env = Point::new(-1.0 + 0.1 * k as f32);
            if env.x.abs() < GOAL {
                continue;
            }
            loop {
                let (reward, terminated, truncated) = env.step(policy(env.x));
                total += reward;
                if terminated || truncated {
                    break;
                }
            }
        }
        total / 21.0
    }

    /// The learning criterion every agent must meet: a greedy return
    /// within 0.25 of the best policy's and far above doing nothing or
    /// acting at random, and greedy actions that point to the origin.
    pub fn assert_learned<'m>(agent: &mut impl ContinuousAgent<'m>, name: &str) {
        let mut greedy = |x: f32| {
            let mut a = [0.0];
            agent.act_greedy(&[x], &mut a).unwrap();
            a[0]
        };
        let learned = mean_return(&mut greedy);
        let best = mean_return(|x| (-x / GAIN).clamp(-LIMIT, LIMIT));
        let idle = mean_return(|_| 0.0);
        let mut rng = Rng::new(99);
        let random = mean_return(|_| rng.uniform_in(-LIMIT, LIMIT));
        assert!(
            learned > best - 0.25 && learned > 0.3 * idle && learned > 0.3 * random,
            "{name}: greedy return {learned}, best {best}, idle {idle}, random {random}"
        );
        for x in [-0.8f32, -0.4, 0.4, 0.8] {
            let a = greedy(x);
            assert!(a * x < 0.0, "{name}: action {a} at x = {x}");
        }
    }
}
