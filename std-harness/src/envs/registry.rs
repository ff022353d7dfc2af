//! Environments by Gymnasium id, as `gymnasium.make(id)` builds them.
//!
//! Time limits are those of `gymnasium/envs/__init__.py` (`register(...,
//! max_episode_steps=...)`). To add an environment, add a row to
//! [`REGISTRY`]. Ids that start with `gym:` are not looked up here: they
//! name a Gymnasium environment run through [`GymBridge`].

use std::fmt;

use super::bipedal_walker::{self, BipedalWalker};
use super::gym_bridge::{BridgeError, GymBridge, GYM_PREFIX};
use super::lunar_lander::{self, LunarLander, LunarLanderConfig};
use super::{Acrobot, CartPole, Env, MountainCar, MountainCarContinuous, Pendulum};

/// One registered environment.
#[derive(Clone, Copy, Debug)]
pub struct Registration {
    /// Gymnasium's id.
    pub id: &'static str,
    /// The `TimeLimit` Gymnasium registers, if any.
    pub max_episode_steps: Option<u32>,
    /// Builds a fresh environment (call `reset` before stepping it).
    pub make: fn() -> Box<dyn Env>,
}

/// Every environment [`make`] knows.
pub const REGISTRY: &[Registration] = &[
    Registration {
        id: "CartPole-v0",
        max_episode_steps: Some(200),
        make: || Box::new(CartPole::v0()),
    },
    Registration {
        id: "CartPole-v1",
        max_episode_steps: Some(500),
        make: || Box::new(CartPole::v1()),
    },
    Registration {
        id: "MountainCar-v0",
        max_episode_steps: Some(200),
        make: || Box::new(MountainCar::v0()),
    },
    Registration {
        id: "MountainCarContinuous-v0",
        max_episode_steps: Some(999),
        make: || Box::new(MountainCarContinuous::v0()),
    },
    Registration {
        id: "Pendulum-v1",
        max_episode_steps: Some(200),
        make: || Box::new(Pendulum::v1()),
    },
    Registration {
        id: "Acrobot-v1",
        max_episode_steps: Some(500),
        make: || Box::new(Acrobot::v1()),
    },
    Registration {
        id: "LunarLander-v3",
        max_episode_steps: Some(lunar_lander::MAX_EPISODE_STEPS as u32),
        make: || Box::new(lunar_lander_with(LunarLanderConfig::discrete())),
    },
    Registration {
        id: "LunarLanderContinuous-v3",
        max_episode_steps: Some(lunar_lander::MAX_EPISODE_STEPS as u32),
        make: || Box::new(lunar_lander_with(LunarLanderConfig::continuous())),
    },
    Registration {
        id: "BipedalWalker-v3",
        max_episode_steps: Some(bipedal_walker::MAX_EPISODE_STEPS as u32),
        make: || Box::new(BipedalWalker::new(false)),
    },
    Registration {
        id: "BipedalWalkerHardcore-v3",
        max_episode_steps: Some(bipedal_walker::MAX_EPISODE_STEPS_HARDCORE as u32),
        make: || Box::new(BipedalWalker::new(true)),
    },
];

/// A lander with one of the two default configurations, which are valid.
fn lunar_lander_with(config: LunarLanderConfig) -> LunarLander {
    match LunarLander::new(config) {
        Ok(lander) => lander,
        Err(e) => unreachable!("default lunar lander configuration refused: {e:?}"),
    }
}

/// The ids [`make`] accepts, in registration order.
pub fn ids() -> impl Iterator<Item = &'static str> {
    REGISTRY.iter().map(|r| r.id)
}

/// The registered time limit of `id`, or `None` if it has none or is unknown.
pub fn max_episode_steps(id: &str) -> Option<u32> {
    REGISTRY.iter().find(|r| r.id == id)?.max_episode_steps
}

/// An id that no row of [`REGISTRY`] has.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownEnv {
    /// The id asked for.
    pub id: String,
}

impl fmt::Display for UnknownEnv {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown environment id `{}`; known ids: ", self.id)?;
        for (i, id) in ids().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(id)?;
        }
        write!(
            f,
            "; or `{GYM_PREFIX}ID[,key=value...]` for any Gymnasium environment through the bridge"
        )
    }
}

impl std::error::Error for UnknownEnv {}

/// Why [`make`] built no environment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MakeError {
    /// Neither a registered id nor a `gym:` spec.
    Unknown(UnknownEnv),
    /// A `gym:` spec whose bridge did not start.
    Bridge(BridgeError),
}

impl fmt::Display for MakeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MakeError::Unknown(e) => e.fmt(f),
            MakeError::Bridge(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for MakeError {}

/// `gymnasium.make(id)`: the environment with its registered time limit;
/// for `gym:ID[,key=value...]`, Gymnasium's own environment through
/// [`GymBridge`].
///
/// ```
/// use rlcore_harness::envs::{make, Space};
/// let env = make("CartPole-v1").unwrap();
/// assert_eq!(env.action_space(), Space::Discrete { n: 2 });
/// let err = make("CartPole-v9").err().unwrap();
/// assert!(err.to_string().contains("known ids: CartPole-v0, CartPole-v1"));
/// ```
pub fn make(id: &str) -> Result<Box<dyn Env>, MakeError> {
    if id.starts_with(GYM_PREFIX) {
        return match GymBridge::new(id) {
            Ok(bridge) => Ok(Box::new(bridge)),
            Err(e) => Err(MakeError::Bridge(e)),
        };
    }
    REGISTRY
        .iter()
        .find(|r| r.id == id)
        .map(|r| (r.make)())
        .ok_or_else(|| MakeError::Unknown(UnknownEnv { id: id.to_string() }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registration_builds_the_env_it_names() {
        for r in REGISTRY {
            assert_eq!(make(r.id).unwrap().id(), r.id);
        }
    }
}
