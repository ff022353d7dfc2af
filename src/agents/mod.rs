//! Agents: each in its own file, all under one contract ([`Agent`],
//! [`DiscreteAgent`], [`ContinuousAgent`], [`Checkpoint`], in
//! `contract.rs`), which `conformance.rs` tests once over every agent.
//!
//! An agent is built from a configuration (hyperparameters, with `Default`
//! giving the seed project's values and `validate()` giving a clear error)
//! and borrows caller memory for every large buffer: [`Agent::mem_len`]
//! says how many `f32` it needs for a configuration, [`Agent::new`] checks
//! everything and carves the buffers out of the memory. After that, acting
//! and learning never allocate. The verbs:
//!
//! - `act(obs)`: an action with exploration;
//! - `act_greedy(obs)`: the greedy (evaluation) action;
//! - `observe(&Transition)`: records a transition (on-policy agents learn
//!   here); a terminated or truncated transition ends the episode (the
//!   episode counter and per-episode schedules advance);
//! - `train_when_due()`: the updates that the training schedule calls for
//!   now (replay agents), returning their mean loss if any ran;
//! - `end_episode()`: ends an episode the caller abandons without a
//!   terminated or truncated transition;
//! - `counters()`: environment steps, episodes, updates;
//! - `save`, `load` ([`Checkpoint`]): the whole state, from which a loaded
//!   agent continues bit for bit.
//!
//! Each agent's inherent methods are the implementations (and are `const
//! fn` where they can be, as `mem_len`, so a `static` array can be sized
//! from a configuration); the traits let code be written once for every
//! agent:
//!
//! ```
//! use rlcore::agents::dqn::Dqn;
//! use rlcore::agents::{Agent, DiscreteAgent, Transition};
//!
//! /// Ten steps of a one-state problem, for any discrete agent.
//! fn ten_steps<'m, A: DiscreteAgent<'m>>(agent: &mut A) -> Result<u64, rlcore::Error> {
//!     let obs = [0.5, -0.5, 0.0, 0.0];
//!     for _ in 0..10 {
//!         let action = agent.act(&obs)?;
//!         let t = Transition { obs: &obs, action, reward: 1.0, next_obs: &obs, terminated: false, truncated: false };
//!         agent.observe(&t)?;
//!         agent.train_when_due()?;
//!     }
//!     Ok(agent.counters().steps)
//! }
//!
//! let cfg = rlcore::agents::dqn::DqnConfig { replay_capacity: 100, ..Default::default() };
//! let mut memory = vec![0.0f32; <Dqn as Agent>::mem_len(&cfg)];
//! let mut agent = <Dqn as Agent>::new(cfg, &mut memory, 1)?;
//! assert_eq!(ten_steps(&mut agent)?, 10);
//! # Ok::<(), rlcore::Error>(())
//! ```
//!
//! # Non-finite values
//!
//! Observations, actions and rewards that are NaN or infinite are refused
//! with [`Error::NonFinite`], changing nothing.
//! An update is computed before anything is written: if its loss, a
//! gradient, or any parameter, optimizer moment or target value it would
//! write is not finite, it is refused with
//! [`Error::Diverged`] and the agent is left as it
//! was before that update, bit for bit (parameters, targets, optimizer
//! moments and step counts, counters, generator, replay, the updates still
//! due). When several updates are due, those before the refused one stay
//! applied (each left a finite state) and the rest stay due. So no NaN or
//! infinity ever enters an agent's state, and a checkpoint saved after a
//! refusal loads.

/// One environment transition, as an agent observes it.
///
/// `terminated` ends the value bootstrap (the next state is terminal);
/// `truncated` (a time limit) does not: the agent still bootstraps from
/// `next_obs`, which is a real state. Both end the episode.
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a, A> {
    /// Observation before the action.
    pub obs: &'a [f32],
    /// The action taken.
    pub action: A,
    /// The reward received.
    pub reward: f32,
    /// Observation after the action.
    pub next_obs: &'a [f32],
    /// The next state is terminal.
    pub terminated: bool,
    /// The episode was cut by a time limit.
    pub truncated: bool,
}

#[cfg(test)]
mod conformance;
mod contract;
pub use contract::{ActionSpace, Agent, Checkpoint, ContinuousAgent, DiscreteAgent};

use crate::{Error, Rng};

pub mod actor;
pub mod ddpg;
pub mod dqn;
pub mod noise;
pub(crate) mod off_policy;
pub mod ppo;
mod rollout;
pub mod sac;
pub mod squashed_gaussian;
pub mod td3;

/// Counters every agent keeps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Transitions observed.
    pub steps: u64,
    /// Episodes ended (terminated or truncated transitions, and
    /// `end_episode` calls).
    pub episodes: u64,
    /// Gradient (or TD) updates made.
    pub updates: u64,
}

pub mod random;
pub mod sarsa;

/// The mean loss of a training round: summed in `f32` as the losses come,
/// or, if that sum overflows, in `f64`, so that a round of finite losses
/// never reports an infinite mean.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MeanLoss {
    sum: f32,
    wide: f64,
    count: u32,
}

impl MeanLoss {
    pub(crate) fn add(&mut self, loss: f32) {
        self.sum += loss;
        self.wide += f64::from(loss);
        self.count += 1;
    }

    pub(crate) fn mean(&self) -> f32 {
        if self.sum.is_finite() {
            self.sum / self.count as f32
        } else {
            (self.wide / f64::from(self.count)) as f32
        }
    }
}

/// A round of `due` updates, as DQN, DDPG, TD3 and SAC run them: each
/// `update` in turn, their mean loss returned (`None` if none was due).
/// An update that is refused leaves the generator as it was before it (its
/// draws undone) and itself and the updates after it still due
/// (`set_due`); the updates before it stay applied.
pub(crate) fn update_round<A>(
    agent: &mut A,
    due: u32,
    rng: fn(&mut A) -> &mut Rng,
    set_due: fn(&mut A, u32),
    update: fn(&mut A) -> Result<f32, Error>,
) -> Result<Option<f32>, Error> {
    if due == 0 {
        return Ok(None);
    }
    let mut loss = MeanLoss::default();
    for done in 0..due {
        let before = rng(agent).clone();
        match update(agent) {
            Ok(l) => loss.add(l),
            Err(e) => {
                *rng(agent) = before;
                set_due(agent, due - done);
                return Err(e);
            }
        }
    }
    set_due(agent, 0);
    Ok(Some(loss.mean()))
}

/// Test support: a configuration whose memory no slice can address, from
/// a huge replay or a huge batch (`validate(replay_capacity, batch_size)`
/// of an otherwise valid configuration), is refused as too large.
#[cfg(test)]
pub(crate) fn assert_huge_memory_refused(validate: impl Fn(usize, usize) -> Result<(), Error>) {
    for (replay_capacity, batch_size) in [(usize::MAX / 8, 32), (usize::MAX / 2, usize::MAX / 2)] {
        assert!(
            matches!(
                validate(replay_capacity, batch_size),
                Err(Error::InvalidConfig {
                    field: "replay_capacity",
                    ..
                })
            ),
            "replay {replay_capacity}, batch {batch_size}"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Losses that are each finite but whose sum overflows still report a
    /// finite mean.
    #[test]
    fn the_mean_loss_of_a_round_is_finite() {
        let mut mean = MeanLoss::default();
        for _ in 0..4 {
            mean.add(3e38);
        }
        assert!((mean.mean() / 3e38 - 1.0).abs() < 1e-6, "{}", mean.mean());
        let mut mean = MeanLoss::default();
        mean.add(1.0);
        mean.add(2.0);
        assert_eq!(mean.mean(), 1.5);
    }
}
