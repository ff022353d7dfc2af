//! MountainCarContinuous-v0, ported from Gymnasium 1.4.0's
//! `gymnasium/envs/classic_control/continuous_mountain_car.py`.
//!
//! Mountain car (Moore 1990) with a continuous force in `[-1, 1]`, a reward
//! of 100 at the goal minus `0.1 * action²` per step, and a 999-step limit.
//!
//! Precision follows Gymnasium's numpy exactly, which is not uniform: the
//! state is float64 after `reset`, but `step` stores it as float32, and the
//! action arrives as float32. Under numpy 2's promotion rules a float32
//! mixed with a Python float stays float32, so the first step after a reset
//! is mostly float64 arithmetic and every later step is float32 arithmetic
//! (with the hill's `math.cos` in float64). The reference episodes confirm
//! this to the bit.

use super::{float32_observation, Action, Env, RandomSource, Space, StepResult, TimeLimit};
use crate::envs::numpy_ops::pow2_f64;

const MIN_ACTION: f64 = -1.0;
const MAX_ACTION: f64 = 1.0;
const MIN_POSITION: f64 = -1.2;
const MAX_POSITION: f64 = 0.6;
const MAX_SPEED: f64 = 0.07;
const GOAL_POSITION: f64 = 0.45;
const GOAL_VELOCITY: f64 = 0.0;
const POWER: f64 = 0.0015;
const HILL: f64 = 0.0025;

/// MountainCarContinuous-v0: push with a force in `[-1, 1]`.
///
/// Observation `[position, velocity]`; terminates at `position >= 0.45`.
///
/// ```
/// use rlcore_harness::envs::{Action, Env, MountainCarContinuous};
/// use rlcore_harness::np_random::NumpyGenerator;
/// let mut env = MountainCarContinuous::v0();
/// let mut rng = NumpyGenerator::new(0);
/// let mut obs = [0.0; 2];
/// env.reset(&mut rng, &mut obs);
/// // Seed 0, action 0.04277147725224495 (float32), as recorded from Gymnasium.
/// let step = env.step(Action::Continuous(&[0.042771477]), &mut rng, &mut obs);
/// assert_eq!(obs, [-0.47292444109916687, -0.0003167863469570875]);
/// assert_eq!(step.reward, -0.00018293992663393074);
/// ```
#[derive(Clone, Debug)]
pub struct MountainCarContinuous {
    state: [f64; 2],
    /// Whether `state` holds float32 values (after any step) or float64
    /// ones (right after reset), which changes how the next step rounds.
    state_is_f32: bool,
    time_limit: TimeLimit,
}

impl MountainCarContinuous {
    /// `MountainCarContinuous-v0`: 999-step limit.
    pub fn v0() -> Self {
        MountainCarContinuous {
            state: [0.0; 2],
            state_is_f32: false,
            time_limit: TimeLimit::new(Some(999)),
        }
    }

    fn write_obs(&self, obs: &mut [f64]) {
        obs[0] = float32_observation(self.state[0]);
        obs[1] = float32_observation(self.state[1]);
    }

    /// `force * power - 0.0025 * cos(3 * position)` with Gymnasium's types:
    /// float32 when the (unclipped) action is float32, float64 when
    /// `min`/`max` replaced it with a Python float.
    fn velocity_change(action: f32, three_position: f64) -> Increment {
        let hill = HILL * three_position.cos();
        if action < MIN_ACTION as f32 || action > MAX_ACTION as f32 {
            let force = if action < MIN_ACTION as f32 {
                MIN_ACTION
            } else {
                MAX_ACTION
            };
            Increment::F64(force * POWER - hill)
        } else {
            Increment::F32(action * POWER as f32 - hill as f32)
        }
    }

    /// The first step after reset: float64 state, so float64 arithmetic.
    fn step_from_f64(&self, action: f32) -> (f64, f64) {
        let [mut position, mut velocity] = self.state;
        velocity += match Self::velocity_change(action, 3.0 * position) {
            Increment::F32(v) => f64::from(v),
            Increment::F64(v) => v,
        };
        velocity = velocity.clamp(-MAX_SPEED, MAX_SPEED);
        position += velocity;
        position = position.clamp(MIN_POSITION, MAX_POSITION);
        if position == MIN_POSITION && velocity < 0.0 {
            velocity = 0.0;
        }
        (position, velocity)
    }

    /// Every later step: float32 state; Python floats it meets are rounded
    /// to float32 first (NEP 50), comparisons included.
    fn step_from_f32(&self, action: f32) -> (f64, f64) {
        let mut position = self.state[0] as f32;
        let mut velocity = self.state[1] as f32;
        velocity += match Self::velocity_change(action, f64::from(3.0 * position)) {
            Increment::F32(v) => v,
            Increment::F64(v) => v as f32,
        };
        velocity = velocity.clamp(-MAX_SPEED as f32, MAX_SPEED as f32);
        position += velocity;
        position = position.clamp(MIN_POSITION as f32, MAX_POSITION as f32);
        if position == MIN_POSITION as f32 && velocity < 0.0 {
            velocity = 0.0;
        }
        (f64::from(position), f64::from(velocity))
    }
}

/// The type Gymnasium's velocity increment ends up with.
enum Increment {
    F32(f32),
    F64(f64),
}

impl Env for MountainCarContinuous {
    fn id(&self) -> &str {
        "MountainCarContinuous-v0"
    }

    fn observation_space(&self) -> Space {
        Space::Box {
            low: [MIN_POSITION, -MAX_SPEED].map(float32_observation).to_vec(),
            high: [MAX_POSITION, MAX_SPEED].map(float32_observation).to_vec(),
        }
    }

    fn action_space(&self) -> Space {
        Space::Box {
            low: vec![MIN_ACTION],
            high: vec![MAX_ACTION],
        }
    }

    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        self.state = [rng.uniform(-0.6, -0.4), 0.0];
        self.state_is_f32 = false;
        self.time_limit.reset();
        self.write_obs(obs);
    }

    fn step(
        &mut self,
        action: Action<'_>,
        _rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        let action = match action {
            Action::Continuous(&[a]) => a,
            other => panic!("MountainCarContinuous: {other:?} is not a 1-vector"),
        };
        let (position, velocity) = if self.state_is_f32 {
            self.step_from_f32(action)
        } else {
            self.step_from_f64(action)
        };
        // Both comparisons against Python floats: float32 if the value is
        // float32, which after the first step it is (the clipped Python
        // float -1.2 or 0.6 compares the same either way).
        let terminated = if self.state_is_f32 {
            position as f32 >= GOAL_POSITION as f32 && velocity as f32 >= GOAL_VELOCITY as f32
        } else {
            position >= GOAL_POSITION && velocity >= GOAL_VELOCITY
        };
        // `reward -= math.pow(action[0], 2) * 0.1`, in Python floats.
        let base = if terminated { 100.0 } else { 0.0 };
        let reward = base - pow2_f64(f64::from(action)) * 0.1;
        self.state = [position, velocity].map(float32_observation);
        self.state_is_f32 = true;
        let truncated = self.time_limit.tick();
        self.write_obs(obs);
        StepResult {
            reward,
            terminated,
            truncated,
        }
    }

    fn state(&self) -> &[f64] {
        &self.state
    }
}
