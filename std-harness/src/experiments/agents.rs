//! The agents the harness trains: one configuration type over every kind,
//! and the one place that turns a configuration into a core agent driven
//! through the contract (`learners::Discrete` or `learners::Continuous`).
//!
//! Adding an agent to the harness is a variant here (its name, memory,
//! default sizes for `train --agent`, and the adapter it is driven
//! through, in [`AgentConfig::drive`]) and its presets in `presets.rs`;
//! the episode loop, evaluation, checkpoints and `reproduce` need nothing.

use rlcore::agents::actor::ActionBounds;
use rlcore::agents::ddpg::{Ddpg, DdpgConfig};
use rlcore::agents::dqn::{Dqn, DqnConfig};
use rlcore::agents::ppo::{Ppo, PpoConfig, PpoPolicy};
use rlcore::agents::sac::{Sac, SacConfig};
use rlcore::agents::sarsa::{Sarsa, SarsaConfig};
use rlcore::agents::td3::{Td3, Td3Config};
use rlcore::agents::{ActionSpace, Agent};
use rlcore::nn::{Activation, MlpShape};

use super::presets;
use crate::envs::{make, Env, Space};
use crate::learners::{Continuous, Discrete, Learner, PolicyLearner, RandomLearner};

/// An agent's configuration, whichever the agent. (Configurations are
/// small plain values built once per run; boxing them would buy nothing.)
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum AgentConfig {
    /// Deep Q-learning.
    Dqn(DqnConfig),
    /// Semi-gradient SARSA(λ) over RBF or tile features.
    Sarsa(SarsaConfig),
    /// Deep deterministic policy gradient.
    Ddpg(DdpgConfig),
    /// Twin delayed DDPG.
    Td3(Td3Config),
    /// Soft actor-critic.
    Sac(SacConfig),
    /// Proximal policy optimization over `n_envs` environments in lockstep.
    Ppo(PpoConfig),
    /// Uniform random actions.
    Random,
}

impl AgentConfig {
    /// The agent's name as the CLI spells it.
    pub fn agent_name(&self) -> &'static str {
        match self {
            AgentConfig::Dqn(_) => "dqn",
            AgentConfig::Sarsa(_) => "sarsa",
            AgentConfig::Ddpg(_) => "ddpg",
            AgentConfig::Td3(_) => "td3",
            AgentConfig::Sac(_) => "sac",
            AgentConfig::Ppo(_) => "ppo",
            AgentConfig::Random => "random",
        }
    }

    /// Bytes of caller memory the agent is built in (its `mem_len` floats),
    /// or `None` for the random agent, which needs none.
    pub fn mem_bytes(&self) -> Option<usize> {
        let floats = match self {
            AgentConfig::Dqn(c) => Dqn::mem_len(c),
            AgentConfig::Sarsa(c) => Sarsa::mem_len(c),
            AgentConfig::Ddpg(c) => Ddpg::mem_len(c),
            AgentConfig::Td3(c) => Td3::mem_len(c),
            AgentConfig::Sac(c) => Sac::mem_len(c),
            AgentConfig::Ppo(c) => Ppo::mem_len(c),
            AgentConfig::Random => return None,
        };
        Some(floats * core::mem::size_of::<f32>())
    }

    /// Environments the agent steps in lockstep (PPO's `n_envs`; 1 for
    /// every other agent).
    pub fn lanes(&self) -> usize {
        match self {
            AgentConfig::Ppo(cfg) => cfg.n_envs,
            _ => 1,
        }
    }

    /// Builds the agent from `seed` in memory of its own, after checking
    /// that it fits `env`, and calls `f` with it as a [`Learner`].
    pub fn drive<R>(
        &self,
        seed: u64,
        env: &mut dyn Env,
        f: impl FnOnce(&mut dyn Learner, &mut dyn Env) -> R,
    ) -> Result<R, String> {
        let mut mem = Vec::new();
        Ok(match self {
            AgentConfig::Dqn(cfg) => f(&mut Discrete(build::<Dqn>(cfg, &mut mem, seed, env)?), env),
            AgentConfig::Sarsa(cfg) => f(
                &mut Discrete(build::<Sarsa>(cfg, &mut mem, seed, env)?),
                env,
            ),
            AgentConfig::Ddpg(cfg) => f(
                &mut Continuous(build::<Ddpg>(cfg, &mut mem, seed, env)?),
                env,
            ),
            AgentConfig::Td3(cfg) => f(
                &mut Continuous(build::<Td3>(cfg, &mut mem, seed, env)?),
                env,
            ),
            AgentConfig::Sac(cfg) => f(
                &mut Continuous(build::<Sac>(cfg, &mut mem, seed, env)?),
                env,
            ),
            AgentConfig::Ppo(cfg) => {
                let agent = build::<Ppo>(cfg, &mut mem, seed, env)?;
                match cfg.policy {
                    PpoPolicy::Categorical => f(&mut Discrete(agent), env),
                    PpoPolicy::Gaussian { .. } => f(&mut Continuous(agent), env),
                }
            }
            AgentConfig::Random => {
                let mut agent = RandomLearner::new(env.action_space(), seed)
                    .map_err(|e| format!("random agent for {}: {e}", env.id()))?;
                f(&mut agent, env)
            }
        })
    }

    /// Calls `f` with the agent in `saved`, as a run of this agent saves it
    /// (`agent.rlc`, `best.rlc`), and `env`: a SARSA or PPO checkpoint is
    /// loaded into an agent of this configuration (a PPO one normalises
    /// observations with its saved statistics, as the agent did); any other
    /// bytes act as their policy network.
    pub fn with_saved<R>(
        &self,
        saved: &[u8],
        env: &mut dyn Env,
        f: impl FnOnce(&mut dyn Learner, &mut dyn Env) -> R,
    ) -> Result<R, String> {
        let kind = rlcore::persist::inspect(saved)
            .map_err(|e| format!("not a loadable agent: {e}"))?
            .kind;
        let loading = |e: rlcore::Error| format!("loading the agent: {e}");
        let mut mem = Vec::new();
        Ok(match (self, kind) {
            (AgentConfig::Sarsa(cfg), _) => {
                let mut agent = build::<Sarsa>(cfg, &mut mem, 0, env)?;
                agent.load(saved).map_err(loading)?;
                f(&mut Discrete(agent), env)
            }
            (AgentConfig::Ppo(cfg), rlcore::persist::SavedKind::PpoCheckpoint) => {
                let mut agent = build::<Ppo>(cfg, &mut mem, 0, env)?;
                agent.load(saved).map_err(loading)?;
                match cfg.policy {
                    PpoPolicy::Categorical => f(&mut Discrete(agent), env),
                    PpoPolicy::Gaussian { .. } => f(&mut Continuous(agent), env),
                }
            }
            _ => f(&mut PolicyLearner::load(saved, env.action_space())?, env),
        })
    }

    /// A default configuration of the agent named `agent` (as the CLI
    /// spells it) sized for `env`.
    pub fn default_for(agent: &str, env: &str) -> Result<AgentConfig, String> {
        let e = make(env).map_err(|e| e.to_string())?;
        let obs = e.observation_space().dim();
        let discrete = |agent: &str| match e.action_space() {
            Space::Discrete { n } => Ok(n),
            Space::Box { .. } => Err(format!(
                "{agent} needs a discrete action space; {env} has a continuous one"
            )),
        };
        let continuous = |agent: &str| match e.action_space() {
            Space::Box { low, high } => {
                let (low, high): (Vec<f32>, Vec<f32>) = (
                    low.iter().map(|&v| v as f32).collect(),
                    high.iter().map(|&v| v as f32).collect(),
                );
                ActionBounds::new(&low, &high).map_err(|e| format!("{env}'s action bounds: {e}"))
            }
            Space::Discrete { .. } => Err(format!(
                "{agent} needs a continuous action space; {env} has a discrete one (try dqn or ppo)"
            )),
        };
        Ok(match agent {
            "random" => AgentConfig::Random,
            "dqn" => {
                let n = discrete(agent)?;
                let mut cfg = presets::fast_cartpole_dqn();
                let hidden = cfg.network.layers()[0].units;
                cfg.network = MlpShape::new(obs)
                    .dense(hidden, Activation::Relu)
                    .dense(hidden, Activation::Relu)
                    .dense(n, Activation::Linear);
                AgentConfig::Dqn(cfg)
            }
            // RLtools' sizes: 64-64 networks, batch 100, replay 10,000.
            "ddpg" => {
                let b = continuous(agent)?;
                AgentConfig::Ddpg(presets::small_ddpg(obs, b.dim(), b))
            }
            "td3" => {
                let b = continuous(agent)?;
                AgentConfig::Td3(presets::rltools_td3(obs, b.dim(), b))
            }
            "sac" => {
                let b = continuous(agent)?;
                AgentConfig::Sac(presets::small_sac(obs, b.dim(), b))
            }
            "ppo" => AgentConfig::Ppo(match e.action_space() {
                Space::Discrete { n } => presets::sb3_default_ppo(obs, PpoPolicy::Categorical, n),
                Space::Box { .. } => {
                    let bounds = continuous(agent)?;
                    let dim = bounds.dim();
                    let policy = PpoPolicy::Gaussian {
                        bounds,
                        log_std_init: 0.0,
                        squash: false,
                    };
                    presets::sb3_default_ppo(obs, policy, dim)
                }
            }),
            "sarsa" => return Err(
                "sarsa's features depend on the environment: give a preset (`rlcore-harness presets` lists the SARSA ones, e.g. tiles-mountaincar-sarsa)"
                    .to_string(),
            ),
            other => return Err(format!(
                "unknown agent `{other}`; known agents: dqn, ddpg, td3, sac, ppo, random (sarsa through its presets)"
            )),
        })
    }
}

/// A core agent for `cfg` in `mem`, after checking that it fits `env`.
fn build<'m, A: Agent<'m>>(
    cfg: &A::Config,
    mem: &'m mut Vec<f32>,
    seed: u64,
    env: &dyn Env,
) -> Result<A, String> {
    let (agent_obs, actions) = A::spaces(cfg);
    let env_obs = env.observation_space().dim();
    match (env.action_space(), actions) {
        (Space::Discrete { n }, ActionSpace::Discrete(a)) if n == a && env_obs == agent_obs => {}
        (Space::Discrete { n }, ActionSpace::Discrete(a)) => {
            return Err(format!(
                "the agent expects {agent_obs} observations and {a} actions; the environment has {env_obs} and {n}"
            ))
        }
        (Space::Box { low, .. }, ActionSpace::Continuous(d))
            if low.len() == d && env_obs == agent_obs => {}
        (Space::Box { low, .. }, ActionSpace::Continuous(d)) => {
            return Err(format!(
                "the agent expects {agent_obs} observations and {d} action dimensions; the environment has {env_obs} and {}",
                low.len()
            ))
        }
        (Space::Box { .. }, ActionSpace::Discrete(_)) => {
            return Err("this agent needs a discrete action space".into())
        }
        (Space::Discrete { .. }, ActionSpace::Continuous(_)) => {
            return Err("this agent needs a continuous (box) action space".into())
        }
    }
    *mem = vec![0.0f32; A::mem_len(cfg)];
    A::new(cfg.clone(), mem, seed).map_err(|e| format!("invalid {} configuration: {e}", A::NAME))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_agents_fit_their_environments() {
        match AgentConfig::default_for("td3", "Pendulum-v1") {
            Ok(AgentConfig::Td3(cfg)) => {
                assert_eq!(cfg.actor.inputs(), 3);
                assert_eq!(cfg.action_bounds.dim(), 1);
            }
            other => panic!("td3 on Pendulum: {other:?}"),
        }
        assert!(matches!(
            AgentConfig::default_for("sac", "LunarLanderContinuous-v3"),
            Ok(AgentConfig::Sac(_))
        ));
        assert!(matches!(
            AgentConfig::default_for("ddpg", "MountainCarContinuous-v0"),
            Ok(AgentConfig::Ddpg(_))
        ));
        let wrong = AgentConfig::default_for("td3", "CartPole-v1").unwrap_err();
        assert!(wrong.contains("continuous action space"), "{wrong}");
        let wrong = AgentConfig::default_for("dqn", "Pendulum-v1").unwrap_err();
        assert!(wrong.contains("discrete action space"), "{wrong}");
        let unknown = AgentConfig::default_for("a2c", "CartPole-v1").unwrap_err();
        assert!(unknown.contains("known agents"), "{unknown}");
        assert!(AgentConfig::default_for("sarsa", "MountainCar-v0").is_err());
    }

    /// `train --agent ppo` builds SB3's default PPO for either action
    /// space, and every default agent is one the harness can build.
    #[test]
    fn default_ppo_fits_both_action_spaces() {
        for (env, discrete) in [("CartPole-v1", true), ("Pendulum-v1", false)] {
            let Ok(AgentConfig::Ppo(cfg)) = AgentConfig::default_for("ppo", env) else {
                panic!("ppo on {env}");
            };
            assert_eq!(
                (cfg.n_envs, cfg.n_steps, cfg.batch_size),
                (1, 2048, 64),
                "{env}"
            );
            assert_eq!(
                matches!(cfg.policy, PpoPolicy::Categorical),
                discrete,
                "{env}"
            );
        }
        for (agent, env) in [
            ("dqn", "CartPole-v1"),
            ("ppo", "CartPole-v1"),
            ("ppo", "Pendulum-v1"),
            ("ddpg", "Pendulum-v1"),
            ("td3", "Pendulum-v1"),
            ("sac", "Pendulum-v1"),
            ("random", "Pendulum-v1"),
        ] {
            let cfg = AgentConfig::default_for(agent, env).unwrap();
            let mut e = make(env).unwrap();
            let built = cfg.drive(0, &mut *e, |_, _| ());
            assert!(built.is_ok(), "{agent} on {env}: {built:?}");
        }
    }
}
