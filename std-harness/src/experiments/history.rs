//! The actions of a run's training episodes, kept in its checkpoints when
//! the environment carries history ([`Env::carries_history`]), so that a
//! resumed run can rebuild that history exactly.
//!
//! A checkpoint holds the agent and the environment's generator, which is
//! all most environments need: their episodes depend on nothing else. The
//! BipedalWalker port keeps one `b2World` for its life, and Box2D's broad
//! phase reuses the proxies of destroyed bodies, so an episode's numbers
//! depend on every episode before it on that world. Saving the world is not
//! possible through Box2D's interface, but replaying is: a new environment,
//! reset from the run's seed and stepped with the recorded actions, goes
//! through the same bodies, proxies and contacts, and ends in the state the
//! checkpointed run had. [`History::replay`] does that and checks it on the
//! way: every episode's length and return, and the generator's final state,
//! must be the checkpoint's, or the resume is refused.

use super::EpisodeRecord;
use crate::envs::{Action, Env, Space};
use crate::learners::ActionBuf;
use crate::np_random::NumpyGenerator;

/// The actions of every training step so far, `width` floats each (a
/// discrete action is its index, exact in `f32` below 2²⁴).
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    width: usize,
    actions: Vec<f32>,
}

impl History {
    /// An empty history for actions of `space`.
    pub fn new(space: &Space) -> Self {
        Self::from_actions(space, Vec::new())
    }

    /// The history whose actions, `width` floats each, are `actions`.
    pub fn from_actions(space: &Space, actions: Vec<f32>) -> Self {
        let width = match space {
            Space::Discrete { .. } => 1,
            Space::Box { low, .. } => low.len(),
        };
        History { width, actions }
    }

    /// Records one step's action.
    pub fn push(&mut self, action: &ActionBuf) {
        match action {
            ActionBuf::Discrete(a) => self.actions.push(*a as f32),
            ActionBuf::Continuous(v) => self.actions.extend_from_slice(v),
        }
    }

    /// The recorded actions, `width` floats a step.
    pub fn actions(&self) -> &[f32] {
        &self.actions
    }

    /// Takes `env` (a new one) through the recorded `episodes`, resetting it
    /// from `env_seed` as training did, and returns the generator as it then
    /// stands. Refuses a history that does not reproduce the episodes: a
    /// length that does not match their steps, an episode that ends at
    /// another step or with another return (bit for bit).
    pub fn replay(
        &self,
        env: &mut dyn Env,
        env_seed: u64,
        episodes: &[EpisodeRecord],
    ) -> Result<NumpyGenerator, String> {
        let total: u64 = episodes.iter().map(|e| u64::from(e.steps)).sum();
        if self.width == 0 || self.actions.len() as u64 != total * self.width as u64 {
            return Err(format!(
                "the checkpoint's action history holds {} values, not the {} its {total} steps of {} take",
                self.actions.len(),
                total * self.width as u64,
                self.width
            ));
        }
        let dim = env.observation_space().dim();
        let discrete = matches!(env.action_space(), Space::Discrete { .. });
        let mut obs = vec![0.0; dim];
        let mut rng = NumpyGenerator::new(env_seed);
        let mut steps = self.actions.chunks_exact(self.width);
        for e in episodes {
            env.reset(&mut rng, &mut obs);
            let mut reward = 0.0;
            for step in 1..=e.steps {
                let a = steps.next().expect("the length was checked above");
                let action = if discrete {
                    Action::Discrete(a[0] as usize)
                } else {
                    Action::Continuous(a)
                };
                let r = env.step(action, &mut rng, &mut obs);
                reward += r.reward;
                let ended = r.terminated || r.truncated;
                if ended != (step == e.steps) {
                    return Err(format!(
                        "replaying the checkpoint's action history: episode {} ended after {step} steps, not {}",
                        e.episode, e.steps
                    ));
                }
            }
            if reward.to_bits() != e.reward.to_bits() {
                return Err(format!(
                    "replaying the checkpoint's action history: episode {} returned {reward}, not {}",
                    e.episode, e.reward
                ));
            }
        }
        Ok(rng)
    }

    /// Actions as little-endian bytes (a checkpoint's `actions-S.bin`).
    pub fn actions_to_bytes(actions: &[f32]) -> Vec<u8> {
        actions.iter().flat_map(|a| a.to_le_bytes()).collect()
    }

    /// The actions of [`History::actions_to_bytes`]; `None` if `bytes` is
    /// not a whole number of floats.
    pub fn actions_from_bytes(bytes: &[u8]) -> Option<Vec<f32>> {
        let chunks = bytes.chunks_exact(4);
        chunks.remainder().is_empty().then(|| {
            chunks
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect()
        })
    }
}
