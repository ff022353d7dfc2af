//! Environments: ports of Gymnasium's environments behind one trait.
//!
//! An environment is a pure step function over its own state. Every random
//! number it needs comes from a [`RandomSource`] passed to `reset` and `step`,
//! so that an experiment seeds everything from one number and a test can feed
//! the draws that Gymnasium recorded. Observations are computed in `f64`, as
//! Gymnasium computes them; agents receive them as `f32`.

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
}

pub mod bipedal_walker;
pub mod lunar_lander;
