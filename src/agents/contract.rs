//! The agent contract: what every agent offers, as traits.
//!
//! [`Agent`] is the part every agent shares (its configuration, memory and
//! construction, counters, the training schedule); [`DiscreteAgent`] and
//! [`ContinuousAgent`] add acting and observing for each kind of action;
//! [`Checkpoint`] is saving and loading the whole state. Each agent's
//! inherent methods of the same names are the implementations, so code
//! that knows the agent calls them directly, and code that does not (the
//! harness's experiment loop, the conformance tests in this module's
//! sibling `conformance.rs`) is written once over the traits.

use crate::nn::MlpShape;
use crate::Error;

use super::ddpg::{Ddpg, DdpgConfig};
use super::dqn::{Dqn, DqnConfig};
use super::random::{
    ContinuousRandom, ContinuousRandomConfig, DiscreteRandom, DiscreteRandomConfig,
};
use super::sac::{Sac, SacConfig};
use super::sarsa::{Sarsa, SarsaConfig};
use super::td3::{Td3, Td3Config};
use super::{Counters, Transition};

/// The actions an agent takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionSpace {
    /// One of `n` actions, `0..n`.
    Discrete(usize),
    /// A point in a box of this many dimensions.
    Continuous(usize),
}

/// What every agent shares. `'m` is the caller memory the agent borrows.
pub trait Agent<'m>: Sized {
    /// Hyperparameters: `Default` gives the seed project's values where it
    /// had them.
    type Config: Clone + Default;

    /// The agent's name, as the docs and the harness print it.
    const NAME: &'static str;

    /// The `f32` of caller memory the agent needs for `cfg` (at most 15
    /// more than its buffers, so that each can start on a 64-byte line).
    fn mem_len(cfg: &Self::Config) -> usize;

    /// Checks `cfg`, carves the buffers out of `mem` and initialises them
    /// from `seed`; nothing is allocated, then or later.
    fn new(cfg: Self::Config, mem: &'m mut [f32], seed: u64) -> Result<Self, Error>;

    /// Checks a configuration without building anything.
    fn validate(cfg: &Self::Config) -> Result<(), Error>;

    /// Observation length and action space of a configuration (length 0:
    /// the agent reads no observation and takes one of any length).
    fn spaces(cfg: &Self::Config) -> (usize, ActionSpace);

    /// The configuration the agent was built with.
    fn config(&self) -> &Self::Config;

    /// Steps, episodes and updates so far.
    fn counters(&self) -> Counters;

    /// The updates the training schedule calls for now; their mean loss
    /// if any ran. Agents that learn in `observe` (SARSA) or not at all
    /// (random) report the last step's TD error or nothing.
    fn train_when_due(&mut self) -> Result<Option<f32>, Error>;

    /// Ends an episode the caller abandons without a terminated or
    /// truncated transition.
    fn end_episode(&mut self);

    /// The exploration rate ε now, for agents that explore by an ε
    /// schedule (DQN, SARSA, DDPG and TD3); `None` for the others.
    fn epsilon(&self) -> Option<f32> {
        None
    }
}

/// An agent over a discrete action space.
pub trait DiscreteAgent<'m>: Agent<'m> {
    /// An action for `obs`, with exploration.
    fn act(&mut self, obs: &[f32]) -> Result<u32, Error>;
    /// The greedy (evaluation) action for `obs`; changes no state.
    fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error>;
    /// Records a transition; a terminated or truncated one ends the episode.
    fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error>;
    /// The action values of `obs` into `q` (one per action), for agents
    /// that have them; `None` for those that do not.
    fn q_values(&mut self, _obs: &[f32], _q: &mut [f32]) -> Option<Result<(), Error>> {
        None
    }
}

/// An agent over a box of continuous actions.
pub trait ContinuousAgent<'m>: Agent<'m> {
    /// An action for `obs` into `action`, with exploration.
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error>;
    /// The greedy (evaluation) action for `obs`; changes no state.
    fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error>;
    /// Records a transition; a terminated or truncated one ends the episode.
    fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error>;
}

/// Saving and loading an agent's whole state (the C API's checkpoints):
/// networks, optimizer moments, replay, generator, counters, schedules.
/// A loaded agent continues bit for bit as the saved one would have.
pub trait Checkpoint {
    /// Bytes [`Checkpoint::save`] writes.
    fn saved_len(&self) -> Result<usize, Error>;
    /// Writes the checkpoint to `out`; the bytes written.
    fn save(&self, out: &mut [u8]) -> Result<usize, Error>;
    /// Replaces the state with a checkpoint of an agent of the same
    /// configuration; refused bytes change nothing.
    fn load(&mut self, bytes: &[u8]) -> Result<(), Error>;
    /// The network that acts greedily, with its parameters, for agents
    /// whose policy is one network (saved alone by `persist::save_policy`,
    /// loaded by `rlc_mlp_load` and the firmware); `None` otherwise.
    fn policy(&self) -> Option<(&MlpShape, &[f32])>;
    /// Whether [`Checkpoint::policy`]'s network alone, read as a saved
    /// policy is read, acts as the agent's greedy policy: on the
    /// observations as they are, its argmax for discrete actions, and for
    /// a box outputs in `[−1, 1]` (clamped) or `tanh` of a mean and log
    /// standard deviation pair's first half, mapped onto the bounds.
    /// `false` for PPO normalising its observations (the statistics are in
    /// the checkpoint only) and for a Gaussian PPO (its mean is in the
    /// bounds' own units, or squashed from them): only the checkpoint acts
    /// as the agent does.
    fn policy_acts_alone(&self) -> bool {
        true
    }
}

impl<'m> Agent<'m> for Dqn<'m> {
    type Config = DqnConfig;
    const NAME: &'static str = "DQN";
    fn mem_len(cfg: &DqnConfig) -> usize {
        Dqn::mem_len(cfg)
    }
    fn new(cfg: DqnConfig, mem: &'m mut [f32], seed: u64) -> Result<Self, Error> {
        Dqn::new(cfg, mem, seed)
    }
    fn validate(cfg: &DqnConfig) -> Result<(), Error> {
        cfg.validate()
    }
    fn spaces(cfg: &DqnConfig) -> (usize, ActionSpace) {
        (cfg.obs_dim(), ActionSpace::Discrete(cfg.actions()))
    }
    fn config(&self) -> &DqnConfig {
        Dqn::config(self)
    }
    fn counters(&self) -> Counters {
        Dqn::counters(self)
    }
    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        Dqn::train_when_due(self)
    }
    fn end_episode(&mut self) {
        Dqn::end_episode(self)
    }
    fn epsilon(&self) -> Option<f32> {
        Some(Dqn::epsilon(self))
    }
}

impl<'m> DiscreteAgent<'m> for Dqn<'m> {
    fn act(&mut self, obs: &[f32]) -> Result<u32, Error> {
        Dqn::act(self, obs)
    }
    fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        Dqn::act_greedy(self, obs)
    }
    fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error> {
        Dqn::observe(self, t)
    }
    fn q_values(&mut self, obs: &[f32], q: &mut [f32]) -> Option<Result<(), Error>> {
        Some(Dqn::q_values(self, obs, q))
    }
}

impl Checkpoint for Dqn<'_> {
    fn saved_len(&self) -> Result<usize, Error> {
        Dqn::saved_len(self)
    }
    fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        Dqn::save(self, out)
    }
    fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
        Dqn::load(self, bytes)
    }
    fn policy(&self) -> Option<(&MlpShape, &[f32])> {
        Some((&Dqn::config(self).network, self.params()))
    }
}

impl<'m> Agent<'m> for Sarsa<'m> {
    type Config = SarsaConfig;
    const NAME: &'static str = "SARSA";
    fn mem_len(cfg: &SarsaConfig) -> usize {
        Sarsa::mem_len(cfg)
    }
    fn new(cfg: SarsaConfig, mem: &'m mut [f32], seed: u64) -> Result<Self, Error> {
        Sarsa::new(cfg, mem, seed)
    }
    fn validate(cfg: &SarsaConfig) -> Result<(), Error> {
        cfg.validate()
    }
    fn spaces(cfg: &SarsaConfig) -> (usize, ActionSpace) {
        let obs_dim = cfg.features.bounds().dims();
        (obs_dim, ActionSpace::Discrete(cfg.actions as usize))
    }
    fn config(&self) -> &SarsaConfig {
        Sarsa::config(self)
    }
    fn counters(&self) -> Counters {
        Sarsa::counters(self)
    }
    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        Ok(Sarsa::train_when_due(self))
    }
    fn end_episode(&mut self) {
        Sarsa::end_episode(self)
    }
    fn epsilon(&self) -> Option<f32> {
        Some(self.alpha_epsilon().1)
    }
}

impl<'m> DiscreteAgent<'m> for Sarsa<'m> {
    fn act(&mut self, obs: &[f32]) -> Result<u32, Error> {
        Sarsa::act(self, obs)
    }
    fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        Sarsa::act_greedy(self, obs)
    }
    fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error> {
        Sarsa::observe(self, t)
    }
    fn q_values(&mut self, obs: &[f32], q: &mut [f32]) -> Option<Result<(), Error>> {
        Some(Sarsa::q_values(self, obs, q))
    }
}

impl Checkpoint for Sarsa<'_> {
    fn saved_len(&self) -> Result<usize, Error> {
        Sarsa::saved_len(self)
    }
    fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
        Sarsa::save(self, out)
    }
    fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
        Sarsa::load(self, bytes)
    }
    fn policy(&self) -> Option<(&MlpShape, &[f32])> {
        None
    }
}

impl<'m> Agent<'m> for DiscreteRandom {
    type Config = DiscreteRandomConfig;
    const NAME: &'static str = "random (discrete)";
    fn mem_len(cfg: &DiscreteRandomConfig) -> usize {
        DiscreteRandom::mem_len(cfg)
    }
    fn new(cfg: DiscreteRandomConfig, mem: &'m mut [f32], seed: u64) -> Result<Self, Error> {
        DiscreteRandom::new(cfg, mem, seed)
    }
    fn validate(cfg: &DiscreteRandomConfig) -> Result<(), Error> {
        cfg.validate()
    }
    fn spaces(cfg: &DiscreteRandomConfig) -> (usize, ActionSpace) {
        (0, ActionSpace::Discrete(cfg.actions as usize))
    }
    fn config(&self) -> &DiscreteRandomConfig {
        DiscreteRandom::config(self)
    }
    fn counters(&self) -> Counters {
        DiscreteRandom::counters(self)
    }
    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        Ok(DiscreteRandom::train_when_due(self))
    }
    fn end_episode(&mut self) {
        DiscreteRandom::end_episode(self)
    }
}

impl<'m> DiscreteAgent<'m> for DiscreteRandom {
    fn act(&mut self, obs: &[f32]) -> Result<u32, Error> {
        DiscreteRandom::act(self, obs)
    }
    fn act_greedy(&mut self, obs: &[f32]) -> Result<u32, Error> {
        DiscreteRandom::act_greedy(self, obs)
    }
    fn observe(&mut self, t: &Transition<'_, u32>) -> Result<(), Error> {
        DiscreteRandom::observe(self, t)
    }
}

/// DDPG, TD3 and SAC: the same contract over their inherent methods.
macro_rules! actor_critic_contract {
    ($agent:ident, $config:ty, $name:literal, |$a:ident| $epsilon:expr) => {
        impl<'m> Agent<'m> for $agent<'m> {
            type Config = $config;
            const NAME: &'static str = $name;
            fn mem_len(cfg: &$config) -> usize {
                $agent::mem_len(cfg)
            }
            fn new(cfg: $config, mem: &'m mut [f32], seed: u64) -> Result<Self, Error> {
                $agent::new(cfg, mem, seed)
            }
            fn validate(cfg: &$config) -> Result<(), Error> {
                cfg.validate()
            }
            fn spaces(cfg: &$config) -> (usize, ActionSpace) {
                (cfg.obs_dim(), ActionSpace::Continuous(cfg.action_dim()))
            }
            fn config(&self) -> &$config {
                $agent::config(self)
            }
            fn counters(&self) -> Counters {
                $agent::counters(self)
            }
            fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
                $agent::train_when_due(self)
            }
            fn end_episode(&mut self) {
                $agent::end_episode(self)
            }
            fn epsilon(&self) -> Option<f32> {
                let $a = self;
                $epsilon
            }
        }

        impl<'m> ContinuousAgent<'m> for $agent<'m> {
            fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
                $agent::act(self, obs, action)
            }
            fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
                $agent::act_greedy(self, obs, action)
            }
            fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
                $agent::observe(self, t)
            }
        }

        impl Checkpoint for $agent<'_> {
            fn saved_len(&self) -> Result<usize, Error> {
                $agent::saved_len(self)
            }
            fn save(&self, out: &mut [u8]) -> Result<usize, Error> {
                $agent::save(self, out)
            }
            fn load(&mut self, bytes: &[u8]) -> Result<(), Error> {
                $agent::load(self, bytes)
            }
            fn policy(&self) -> Option<(&MlpShape, &[f32])> {
                Some((&$agent::config(self).actor, self.actor_params()))
            }
        }
    };
}

actor_critic_contract!(Ddpg, DdpgConfig, "DDPG", |a| Some(a.epsilon()));
actor_critic_contract!(Td3, Td3Config, "TD3", |a| Some(a.epsilon()));
actor_critic_contract!(Sac, SacConfig, "SAC", |_a| None);

impl<'m> Agent<'m> for ContinuousRandom {
    type Config = ContinuousRandomConfig;
    const NAME: &'static str = "random (continuous)";
    fn mem_len(cfg: &ContinuousRandomConfig) -> usize {
        ContinuousRandom::mem_len(cfg)
    }
    fn new(cfg: ContinuousRandomConfig, mem: &'m mut [f32], seed: u64) -> Result<Self, Error> {
        ContinuousRandom::new(cfg, mem, seed)
    }
    fn validate(cfg: &ContinuousRandomConfig) -> Result<(), Error> {
        cfg.validate()
    }
    fn spaces(cfg: &ContinuousRandomConfig) -> (usize, ActionSpace) {
        (0, ActionSpace::Continuous(cfg.dims()))
    }
    fn config(&self) -> &ContinuousRandomConfig {
        ContinuousRandom::config(self)
    }
    fn counters(&self) -> Counters {
        ContinuousRandom::counters(self)
    }
    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        Ok(ContinuousRandom::train_when_due(self))
    }
    fn end_episode(&mut self) {
        ContinuousRandom::end_episode(self)
    }
}

impl<'m> ContinuousAgent<'m> for ContinuousRandom {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        ContinuousRandom::act(self, obs, action)
    }
    fn act_greedy(&mut self, obs: &[f32], action: &mut [f32]) -> Result<(), Error> {
        ContinuousRandom::act_greedy(self, obs, action)
    }
    fn observe(&mut self, t: &Transition<'_, &[f32]>) -> Result<(), Error> {
        ContinuousRandom::observe(self, t)
    }
}
