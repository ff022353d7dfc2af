//! Environments: ports of Gymnasium's environments behind one trait.
//!
//! An environment is a pure step function over its own state. Every random
//! number it needs comes from a [`RandomSource`] passed to `reset` and `step`,
//! so that an experiment seeds everything from one number and a test can feed
//! the draws that Gymnasium recorded. Observations are computed in `f64`, as
//! Gymnasium computes them; agents receive them as `f32`.
//!
//! The classic-control ports are bit-exact with Gymnasium 1.4.0: the same
//! seed gives the same initial state (through [`crate::np_random`]), and the
//! same actions give the same observations, rewards and flags. What writes
//! into `obs` is Gymnasium's float32 observation, widened exactly to `f64`,
//! so `obs[i] as f32` loses nothing.
//!
//! [`make`] builds an environment from its Gymnasium id; `gym:ID[,key=value...]`
//! runs any Gymnasium environment in a Python subprocess ([`gym_bridge`]).

mod acrobot;
mod cartpole;
mod continuous_mountain_car;
pub mod gym_bridge;
mod mountain_car;
pub mod numpy_ops;
mod pendulum;
mod registry;
mod time_limit;

pub use acrobot::Acrobot;
pub use cartpole::CartPole;
pub use continuous_mountain_car::MountainCarContinuous;
pub use mountain_car::MountainCar;
pub use pendulum::Pendulum;
pub use registry::{ids, make, max_episode_steps, MakeError, Registration, UnknownEnv, REGISTRY};
pub use time_limit::TimeLimit;

/// A space of observations or actions, as Gymnasium describes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Space {
    /// `Discrete(n)`: the integers `0..n`.
    Discrete {
        /// Number of values.
        n: usize,
    },
    /// `Box(low, high)`: a vector with per-dimension bounds (may be infinite).
    Box {
        /// Lower bound of each dimension.
        low: Vec<f64>,
        /// Upper bound of each dimension.
        high: Vec<f64>,
    },
}

impl Space {
    /// Number of dimensions of a box, or 1 for a discrete space.
    pub fn dim(&self) -> usize {
        match self {
            Space::Discrete { .. } => 1,
            Space::Box { low, .. } => low.len(),
        }
    }

    /// Whether `action` has this space's kind and shape, and, for a discrete
    /// space, is one of its values. Box bounds are not checked: Gymnasium's
    /// continuous environments clip or accept out-of-bounds actions.
    pub fn accepts(&self, action: &Action<'_>) -> bool {
        match (self, action) {
            (Space::Discrete { n }, Action::Discrete(a)) => a < n,
            (Space::Box { low, .. }, Action::Continuous(a)) => a.len() == low.len(),
            _ => false,
        }
    }
}

/// An action handed to [`Env::step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action<'a> {
    /// An index into a discrete action space.
    Discrete(usize),
    /// A point in a box action space, in `f32` as agents (and Gymnasium's
    /// `action_space.sample()`) produce it.
    Continuous(&'a [f32]),
}

/// What one step returned besides the observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    /// The reward for the transition.
    pub reward: f64,
    /// The episode reached a terminal state: the value bootstrap stops here.
    pub terminated: bool,
    /// The episode was cut by a time limit: the state is not terminal.
    pub truncated: bool,
}

/// The random numbers an environment draws, with the semantics of numpy's
/// `Generator` methods that Gymnasium's environments call on `np_random`.
pub trait RandomSource {
    /// `Generator.uniform(low, high)`: one draw in `[low, high)`.
    fn uniform(&mut self, low: f64, high: f64) -> f64;
    /// `Generator.integers(low, high)`: one integer in `[low, high)`.
    fn integers(&mut self, low: i64, high: i64) -> i64;
    /// `Generator.random()`: one draw in `[0, 1)`.
    fn random(&mut self) -> f64 {
        self.uniform(0.0, 1.0)
    }
}

/// A Gymnasium environment ported to Rust.
///
/// `reset` and `step` write the observation into `obs`, whose length is
/// `observation_space().dim()`. Time limits (Gymnasium's `TimeLimit`
/// wrapper, as the environment is registered) are part of the port and are
/// reported as `truncated`, never as `terminated`.
pub trait Env {
    /// Gymnasium's id, e.g. `CartPole-v1`.
    fn id(&self) -> &str;
    /// The observation space.
    fn observation_space(&self) -> Space;
    /// The action space.
    fn action_space(&self) -> Space;
    /// Starts an episode, drawing the initial state from `rng`.
    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]);
    /// Applies `action`, drawing any noise from `rng`.
    fn step(
        &mut self,
        action: Action<'_>,
        rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult;
    /// The simulator's internal state, as Gymnasium's `env.unwrapped.state`
    /// holds it (widened to `f64`), for environments that keep one in that
    /// form (classic control); empty otherwise. For diagnostics and tests:
    /// agents see only the observation.
    fn state(&self) -> &[f64] {
        &[]
    }
    /// `true` if an episode's numbers depend on the episodes before it on
    /// the same environment, not only on the generator: the BipedalWalker
    /// port keeps Gymnasium's one `b2World` for the environment's life, and
    /// Box2D's broad phase reuses destroyed bodies' proxies. A checkpoint of
    /// a run on such an environment keeps the actions taken, and a resumed
    /// run replays them on a new environment to rebuild that history.
    fn carries_history(&self) -> bool {
        false
    }
}

/// Rounds a computed value to the float32 that Gymnasium's observation
/// holds, kept as `f64`.
#[inline]
pub(crate) fn float32_observation(value: f64) -> f64 {
    value as f32 as f64
}

pub mod bipedal_walker;
pub mod lunar_lander;
