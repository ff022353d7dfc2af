//! MountainCar-v0, ported from Gymnasium 1.4.0's
//! `gymnasium/envs/classic_control/mountain_car.py`.
//!
//! The mountain-car task of A. W. Moore, "Efficient Memory-based Learning for
//! Robot Control" (PhD thesis, Cambridge, 1990), in the form of Sutton &
//! Barto, "Reinforcement Learning: An Introduction" (2nd ed., example 10.1):
//! an underpowered car must rock back and forth to climb the right hill.

use super::{float32_observation, Action, Env, RandomSource, Space, StepResult, TimeLimit};

const MIN_POSITION: f64 = -1.2;
const MAX_POSITION: f64 = 0.6;
const MAX_SPEED: f64 = 0.07;
const GOAL_POSITION: f64 = 0.5;
const GOAL_VELOCITY: f64 = 0.0;
const FORCE: f64 = 0.001;
const GRAVITY: f64 = 0.0025;

/// MountainCar-v0: actions 0 (push left), 1 (none), 2 (push right); reward
/// -1 per step; terminates at `position >= 0.5`; 200-step limit.
///
/// Observation `[position, velocity]`.
///
/// ```
/// use rlcore_harness::envs::{Action, Env, MountainCar};
/// use rlcore_harness::np_random::NumpyGenerator;
/// let mut env = MountainCar::v0();
/// let mut rng = NumpyGenerator::new(0);
/// let mut obs = [0.0; 2];
/// env.reset(&mut rng, &mut obs);
/// // gymnasium.make("MountainCar-v0").reset(seed=0)[0]
/// assert_eq!(obs, [-0.47260767221450806, 0.0]);
/// let step = env.step(Action::Discrete(2), &mut rng, &mut obs);
/// assert_eq!((step.reward, step.terminated), (-1.0, false));
/// ```
#[derive(Clone, Debug)]
pub struct MountainCar {
    state: [f64; 2],
    time_limit: TimeLimit,
}

impl MountainCar {
    /// `MountainCar-v0`: 200-step limit.
    pub fn v0() -> Self {
        MountainCar {
            state: [0.0; 2],
            time_limit: TimeLimit::new(Some(200)),
        }
    }

    fn write_obs(&self, obs: &mut [f64]) {
        obs[0] = float32_observation(self.state[0]);
        obs[1] = float32_observation(self.state[1]);
    }
}

impl Env for MountainCar {
    fn id(&self) -> &str {
        "MountainCar-v0"
    }

    fn observation_space(&self) -> Space {
        Space::Box {
            low: [MIN_POSITION, -MAX_SPEED].map(float32_observation).to_vec(),
            high: [MAX_POSITION, MAX_SPEED].map(float32_observation).to_vec(),
        }
    }

    fn action_space(&self) -> Space {
        Space::Discrete { n: 3 }
    }

    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        self.state = [rng.uniform(-0.6, -0.4), 0.0];
        self.time_limit.reset();
        self.write_obs(obs);
    }

    fn step(
        &mut self,
        action: Action<'_>,
        _rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        let push = match action {
            Action::Discrete(a) if a < 3 => a as f64 - 1.0,
            other => panic!("MountainCar: {other:?} is not in Discrete(3)"),
        };
        let [mut position, mut velocity] = self.state;
        velocity += push * FORCE + (3.0 * position).cos() * -GRAVITY;
        velocity = velocity.clamp(-MAX_SPEED, MAX_SPEED);
        position += velocity;
        position = position.clamp(MIN_POSITION, MAX_POSITION);
        // The left wall is inelastic.
        if position == MIN_POSITION && velocity < 0.0 {
            velocity = 0.0;
        }
        let terminated = position >= GOAL_POSITION && velocity >= GOAL_VELOCITY;
        self.state = [position, velocity];
        let truncated = self.time_limit.tick();
        self.write_obs(obs);
        StepResult {
            reward: -1.0,
            terminated,
            truncated,
        }
    }

    fn state(&self) -> &[f64] {
        &self.state
    }
}
