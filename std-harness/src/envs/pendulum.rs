//! Pendulum-v1, ported from Gymnasium 1.4.0's
//! `gymnasium/envs/classic_control/pendulum.py`.
//!
//! The inverted-pendulum swing-up: a torque in `[-2, 2]` on a unit pendulum
//! under gravity `g` (10 by default), semi-implicit Euler with `dt = 0.05`,
//! cost `angle² + 0.1·speed² + 0.001·torque²`, never terminating, cut at 200
//! steps. The torque arrives as float32 and Gymnasium keeps it float32 in the
//! terms it enters (numpy 2 promotion), so those terms round in float32.

use std::f64::consts::PI;

use super::numpy_ops::{pow2_f32, pow2_f64, remainder};
use super::{float32_observation, Action, Env, RandomSource, Space, StepResult, TimeLimit};

const MAX_SPEED: f64 = 8.0;
const MAX_TORQUE: f64 = 2.0;
const DT: f64 = 0.05;
const MASS: f64 = 1.0;
const LENGTH: f64 = 1.0;

/// Pendulum-v1. Observation `[cos θ, sin θ, θ̇]`, action `[torque]`.
///
/// ```
/// use rlcore_harness::envs::{Action, Env, Pendulum};
/// use rlcore_harness::np_random::NumpyGenerator;
/// let mut env = Pendulum::v1();
/// let mut rng = NumpyGenerator::new(0);
/// let mut obs = [0.0; 3];
/// env.reset(&mut rng, &mut obs);
/// // gymnasium.make("Pendulum-v1").reset(seed=0)[0]
/// assert_eq!(obs, [0.652016282081604, 0.758204996585846, -0.46042656898498535]);
/// let step = env.step(Action::Continuous(&[0.085542955]), &mut rng, &mut obs);
/// assert_eq!(step.reward, -0.7617626268713995);
/// ```
#[derive(Clone, Debug)]
pub struct Pendulum {
    g: f64,
    state: [f64; 2],
    time_limit: TimeLimit,
}

/// `angle_normalize` in Gymnasium: into `[-π, π)`, with numpy's `%`.
fn angle_normalize(x: f64) -> f64 {
    remainder(x + PI, 2.0 * PI) - PI
}

impl Pendulum {
    /// `Pendulum-v1` as registered: `g = 10`, 200-step limit.
    pub fn v1() -> Self {
        Self::with_gravity(10.0)
    }

    /// `gymnasium.make("Pendulum-v1", g=g)`.
    pub fn with_gravity(g: f64) -> Self {
        Pendulum {
            g,
            state: [0.0; 2],
            time_limit: TimeLimit::new(Some(200)),
        }
    }

    fn write_obs(&self, obs: &mut [f64]) {
        let [theta, theta_dot] = self.state;
        obs[0] = float32_observation(theta.cos());
        obs[1] = float32_observation(theta.sin());
        obs[2] = float32_observation(theta_dot);
    }
}

impl Env for Pendulum {
    fn id(&self) -> &str {
        "Pendulum-v1"
    }

    fn observation_space(&self) -> Space {
        Space::Box {
            low: vec![-1.0, -1.0, -MAX_SPEED],
            high: vec![1.0, 1.0, MAX_SPEED],
        }
    }

    fn action_space(&self) -> Space {
        Space::Box {
            low: vec![-MAX_TORQUE],
            high: vec![MAX_TORQUE],
        }
    }

    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        // uniform(low=-[π, 1], high=[π, 1]): one draw per component.
        self.state = [rng.uniform(-PI, PI), rng.uniform(-1.0, 1.0)];
        self.time_limit.reset();
        self.write_obs(obs);
    }

    fn step(
        &mut self,
        action: Action<'_>,
        _rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        let u = match action {
            Action::Continuous(&[u]) => u,
            other => panic!("Pendulum: {other:?} is not a 1-vector"),
        };
        let u = u.clamp(-MAX_TORQUE as f32, MAX_TORQUE as f32);
        let [th, thdot] = self.state;
        let g = self.g;
        // `0.001 * u**2` stays float32; the sum widens it.
        let torque_cost = 0.001f32 * pow2_f32(u);
        let costs = pow2_f64(angle_normalize(th)) + 0.1 * pow2_f64(thdot) + f64::from(torque_cost);
        // `3.0 / (m * l**2) * u` is float32 too.
        let torque_term = (3.0 / (MASS * LENGTH * LENGTH)) as f32 * u;
        let newthdot = thdot + (3.0 * g / (2.0 * LENGTH) * th.sin() + f64::from(torque_term)) * DT;
        let newthdot = newthdot.clamp(-MAX_SPEED, MAX_SPEED);
        let newth = th + newthdot * DT;
        self.state = [newth, newthdot];
        let truncated = self.time_limit.tick();
        self.write_obs(obs);
        StepResult {
            reward: -costs,
            terminated: false,
            truncated,
        }
    }

    fn state(&self) -> &[f64] {
        &self.state
    }
}
