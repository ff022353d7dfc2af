//! The one interface the experiment loop drives, over the core's agents.
//!
//! Core agents borrow caller memory and differ in their action types; this
//! trait hides both so that one loop (see [`crate::experiments`]) trains and
//! evaluates any of them on any environment.

use rlcore::agents::random::{
    ContinuousRandom, ContinuousRandomConfig, DiscreteRandom, DiscreteRandomConfig,
};
use rlcore::agents::{Checkpoint, ContinuousAgent, DiscreteAgent, Transition};
use rlcore::Error;

use crate::envs::{Action, Space};

/// An action as the loop carries it between the agent and the environment.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionBuf {
    /// An index into a discrete space.
    Discrete(u32),
    /// A point in a box (the vector is allocated once per run).
    Continuous(Vec<f32>),
}

impl ActionBuf {
    /// An action buffer shaped for `space`.
    pub fn for_space(space: &Space) -> Self {
        match space {
            Space::Discrete { .. } => ActionBuf::Discrete(0),
            Space::Box { low, .. } => ActionBuf::Continuous(vec![0.0; low.len()]),
        }
    }

    /// The environment's view of the action.
    pub fn as_env_action(&self) -> Action<'_> {
        match self {
            ActionBuf::Discrete(a) => Action::Discrete(*a as usize),
            ActionBuf::Continuous(v) => Action::Continuous(v),
        }
    }
}

/// What the experiment loop needs from an agent.
pub trait Learner {
    /// Chooses an action for `obs`: with exploration when `explore`, the
    /// greedy (evaluation) action otherwise.
    fn act(&mut self, obs: &[f32], explore: bool, action: &mut ActionBuf) -> Result<(), Error>;
    /// Records a transition.
    #[allow(clippy::too_many_arguments)]
    fn observe(
        &mut self,
        obs: &[f32],
        action: &ActionBuf,
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
        truncated: bool,
    ) -> Result<(), Error>;
    /// Runs the updates due now; their mean loss if any ran.
    fn train_when_due(&mut self) -> Result<Option<f32>, Error>;
    /// The action values of `obs`, for agents that have them (`None`
    /// otherwise).
    fn q_values(&mut self, _obs: &[f32], _q: &mut [f32]) -> Option<Result<(), Error>> {
        None
    }
    /// The agent in the format of a run's `agent.rlc`, which `eval`, the C
    /// API and the firmware load: the policy network (the Q-network, the
    /// actor), or SARSA's checkpoint. `None` for learners with nothing to
    /// save.
    fn save(&self) -> Option<Result<Vec<u8>, Error>> {
        None
    }
    /// The agent's whole state (the C API's checkpoint: networks, optimizer
    /// moments, replay, generator, counters), from which
    /// [`Learner::restore`] continues bit for bit; `None` for learners that
    /// have none.
    fn checkpoint(&self) -> Option<Result<Vec<u8>, Error>> {
        None
    }
    /// Restores a [`Learner::checkpoint`]; `None` for learners that have
    /// none.
    fn restore(&mut self, _bytes: &[u8]) -> Option<Result<(), Error>> {
        None
    }
}

/// The saved form of a policy network.
fn saved_policy(shape: &rlcore::nn::MlpShape, params: &[f32]) -> Result<Vec<u8>, Error> {
    let net = rlcore::nn::MlpRef::new(shape, params)?;
    let mut bytes = vec![0u8; rlcore::persist::policy_saved_len(shape)];
    let len = rlcore::persist::save_policy(net, &mut bytes)?;
    bytes.truncate(len);
    Ok(bytes)
}

/// An agent's whole state, as [`Learner::checkpoint`] hands it out.
fn saved_checkpoint(agent: &impl Checkpoint) -> Result<Vec<u8>, Error> {
    let mut bytes = vec![0u8; agent.saved_len()?];
    let len = agent.save(&mut bytes)?;
    bytes.truncate(len);
    Ok(bytes)
}

/// What a run saves as `agent.rlc`: the policy network where the agent's
/// policy is one (the Q-network, the actor), else the whole checkpoint
/// (SARSA; PPO normalising its observations, whose statistics are in the
/// checkpoint only, or over a box, whose actor's outputs are not read as
/// a saved policy's).
fn saved_agent(agent: &impl Checkpoint) -> Result<Vec<u8>, Error> {
    match agent.policy() {
        Some((shape, params)) if agent.policy_acts_alone() => saved_policy(shape, params),
        _ => saved_checkpoint(agent),
    }
}

/// A core agent over discrete actions (DQN, SARSA), through the core's
/// agent contract.
pub struct Discrete<A>(pub A);

impl<'m, A: DiscreteAgent<'m> + Checkpoint> Learner for Discrete<A> {
    fn act(&mut self, obs: &[f32], explore: bool, action: &mut ActionBuf) -> Result<(), Error> {
        let a = if explore {
            self.0.act(obs)?
        } else {
            self.0.act_greedy(obs)?
        };
        *action = ActionBuf::Discrete(a);
        Ok(())
    }

    fn observe(
        &mut self,
        obs: &[f32],
        action: &ActionBuf,
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
        truncated: bool,
    ) -> Result<(), Error> {
        let ActionBuf::Discrete(action) = *action else {
            return Err(Error::InvalidAction);
        };
        self.0.observe(&Transition {
            obs,
            action,
            reward,
            next_obs,
            terminated,
            truncated,
        })
    }

    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        self.0.train_when_due()
    }

    fn q_values(&mut self, obs: &[f32], q: &mut [f32]) -> Option<Result<(), Error>> {
        self.0.q_values(obs, q)
    }

    fn save(&self) -> Option<Result<Vec<u8>, Error>> {
        Some(saved_agent(&self.0))
    }

    fn checkpoint(&self) -> Option<Result<Vec<u8>, Error>> {
        Some(saved_checkpoint(&self.0))
    }

    fn restore(&mut self, bytes: &[u8]) -> Option<Result<(), Error>> {
        Some(self.0.load(bytes))
    }
}

/// A core agent over a box of actions (DDPG, TD3, SAC), through the
/// core's agent contract.
pub struct Continuous<A>(pub A);

impl<'m, A: ContinuousAgent<'m> + Checkpoint> Learner for Continuous<A> {
    fn act(&mut self, obs: &[f32], explore: bool, action: &mut ActionBuf) -> Result<(), Error> {
        let ActionBuf::Continuous(a) = action else {
            return Err(Error::InvalidAction);
        };
        if explore {
            self.0.act(obs, a)
        } else {
            self.0.act_greedy(obs, a)
        }
    }

    fn observe(
        &mut self,
        obs: &[f32],
        action: &ActionBuf,
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
        truncated: bool,
    ) -> Result<(), Error> {
        let ActionBuf::Continuous(action) = action else {
            return Err(Error::InvalidAction);
        };
        self.0.observe(&Transition {
            obs,
            action,
            reward,
            next_obs,
            terminated,
            truncated,
        })
    }

    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        self.0.train_when_due()
    }

    fn save(&self) -> Option<Result<Vec<u8>, Error>> {
        Some(saved_agent(&self.0))
    }

    fn checkpoint(&self) -> Option<Result<Vec<u8>, Error>> {
        Some(saved_checkpoint(&self.0))
    }

    fn restore(&mut self, bytes: &[u8]) -> Option<Result<(), Error>> {
        Some(self.0.load(bytes))
    }
}

/// The seed project's baseline, the core's random agents: uniform random
/// actions (discrete, or uniform in a box's bounds), learning nothing.
#[derive(Clone, Debug)]
pub enum RandomLearner {
    /// Over a discrete space.
    Discrete(DiscreteRandom),
    /// Over a box.
    Continuous(ContinuousRandom),
}

impl RandomLearner {
    /// A random agent over `space`, seeded from `seed`.
    pub fn new(space: Space, seed: u64) -> Result<Self, Error> {
        Ok(match space {
            Space::Discrete { n } => RandomLearner::Discrete(DiscreteRandom::new(
                DiscreteRandomConfig {
                    actions: u32::try_from(n).map_err(|_| Error::InvalidAction)?,
                },
                &mut [],
                seed,
            )?),
            Space::Box { low, high } => {
                let low: Vec<f32> = low.iter().map(|&v| v as f32).collect();
                let high: Vec<f32> = high.iter().map(|&v| v as f32).collect();
                RandomLearner::Continuous(ContinuousRandom::new(
                    ContinuousRandomConfig::new(&low, &high)?,
                    &mut [],
                    seed,
                )?)
            }
        })
    }
}

impl Learner for RandomLearner {
    fn act(&mut self, obs: &[f32], _: bool, action: &mut ActionBuf) -> Result<(), Error> {
        match (self, action) {
            (RandomLearner::Discrete(agent), ActionBuf::Discrete(a)) => *a = agent.act(obs)?,
            (RandomLearner::Continuous(agent), ActionBuf::Continuous(v)) => agent.act(obs, v)?,
            _ => return Err(Error::InvalidAction),
        }
        Ok(())
    }

    fn observe(
        &mut self,
        _: &[f32],
        _: &ActionBuf,
        _: f32,
        _: &[f32],
        _: bool,
        _: bool,
    ) -> Result<(), Error> {
        Ok(())
    }

    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        Ok(None)
    }
}

/// A saved policy network acting greedily: the argmax output for a discrete
/// space; for a box of `d` dimensions, the outputs mapped from `[-1, 1]`
/// onto the box's bounds (the convention of DDPG's and TD3's tanh actors),
/// or, for a network with `2d` outputs (SAC's mean and log standard
/// deviation), `tanh` of the mean so mapped (SAC's deterministic action).
/// Learns nothing.
#[derive(Clone, Debug)]
pub struct PolicyLearner {
    shape: rlcore::nn::MlpShape,
    params: Vec<f32>,
    scratch: Vec<f32>,
    out: Vec<f32>,
    space: Space,
    bounds: Option<rlcore::agents::actor::ActionBounds>,
}

impl PolicyLearner {
    /// Loads the policy of saved bytes (any saved kind) for `space`.
    pub fn load(bytes: &[u8], space: Space) -> Result<Self, String> {
        let info =
            rlcore::persist::inspect(bytes).map_err(|e| format!("not a loadable agent: {e}"))?;
        let shape = info.shape;
        let mut params = vec![0.0; shape.param_count()];
        rlcore::persist::load_policy(bytes, &shape, &mut params)
            .map_err(|e| format!("loading the policy: {e}"))?;
        let expected = match &space {
            Space::Discrete { n } => *n,
            Space::Box { low, .. } if shape.outputs() == 2 * low.len() => 2 * low.len(),
            Space::Box { low, .. } => low.len(),
        };
        if shape.outputs() != expected {
            return Err(format!(
                "the saved policy has {} outputs; the environment's action space needs {expected}",
                shape.outputs()
            ));
        }
        let bounds = match &space {
            Space::Box { low, high } => {
                let low: Vec<f32> = low.iter().map(|&v| v as f32).collect();
                let high: Vec<f32> = high.iter().map(|&v| v as f32).collect();
                let bounds = rlcore::agents::actor::ActionBounds::new(&low, &high)
                    .map_err(|e| format!("action bounds: {e}"))?;
                Some(bounds)
            }
            Space::Discrete { .. } => None,
        };
        Ok(Self {
            scratch: vec![0.0; shape.scratch_len(1)],
            out: vec![0.0; shape.outputs()],
            shape,
            params,
            space,
            bounds,
        })
    }

    /// Inputs the policy expects.
    pub fn inputs(&self) -> usize {
        self.shape.inputs()
    }
}

impl Learner for PolicyLearner {
    fn act(&mut self, obs: &[f32], _: bool, action: &mut ActionBuf) -> Result<(), Error> {
        let net = rlcore::nn::MlpRef::new(&self.shape, &self.params)?;
        net.predict(obs, 1, &mut self.out, &mut self.scratch)?;
        match (&self.space, action) {
            (Space::Discrete { .. }, ActionBuf::Discrete(a)) => {
                let mut best = 0;
                for (i, &v) in self.out.iter().enumerate() {
                    if v > self.out[best] {
                        best = i;
                    }
                }
                *a = best as u32;
            }
            (Space::Box { low, .. }, ActionBuf::Continuous(v)) => {
                let squashed = self.out.len() == 2 * low.len();
                let unit = &mut self.out[..low.len()];
                for u in unit.iter_mut() {
                    *u = if squashed {
                        libm::tanhf(*u)
                    } else {
                        u.clamp(-1.0, 1.0)
                    };
                }
                match &self.bounds {
                    Some(bounds) => bounds.to_env(unit, v),
                    None => return Err(Error::InvalidAction),
                }
            }
            _ => return Err(Error::InvalidAction),
        }
        Ok(())
    }

    fn observe(
        &mut self,
        _: &[f32],
        _: &ActionBuf,
        _: f32,
        _: &[f32],
        _: bool,
        _: bool,
    ) -> Result<(), Error> {
        Ok(())
    }

    fn train_when_due(&mut self) -> Result<Option<f32>, Error> {
        Ok(None)
    }
}
