//! CartPole-v0 and CartPole-v1, ported from Gymnasium 1.4.0's
//! `gymnasium/envs/classic_control/cartpole.py`.
//!
//! The cart-pole task of A. G. Barto, R. S. Sutton and C. W. Anderson,
//! "Neuronlike adaptive elements that can solve difficult learning control
//! problems", IEEE Trans. SMC 13(5), 1983, with Gymnasium's explicit-Euler
//! integration of the equations of motion in that paper's appendix. v0 and
//! v1 differ only in the time limit (200 and 500 steps).

use std::f64::consts::PI;

use super::{float32_observation, Action, Env, RandomSource, Space, StepResult, TimeLimit};

const GRAVITY: f64 = 9.8;
const MASS_CART: f64 = 1.0;
const MASS_POLE: f64 = 0.1;
const TOTAL_MASS: f64 = MASS_POLE + MASS_CART;
/// Half the pole's length, as in Gymnasium.
const LENGTH: f64 = 0.5;
const POLE_MASS_LENGTH: f64 = MASS_POLE * LENGTH;
const FORCE_MAG: f64 = 10.0;
/// Seconds between state updates.
const TAU: f64 = 0.02;
/// 12 degrees, written as Gymnasium computes it.
const THETA_THRESHOLD_RADIANS: f64 = 12.0 * 2.0 * PI / 360.0;
const X_THRESHOLD: f64 = 2.4;

/// CartPole: push a cart left or right to keep a pole upright.
///
/// Observation `[x, x_dot, theta, theta_dot]`; actions 0 (push left) and 1
/// (push right); reward 1 per step, including the terminating one; the
/// episode terminates when `|x| > 2.4` or `|theta| > 12°`.
///
/// ```
/// use rlcore_harness::envs::{Action, CartPole, Env};
/// use rlcore_harness::np_random::NumpyGenerator;
/// let mut env = CartPole::v1();
/// let mut rng = NumpyGenerator::new(0);
/// let mut obs = [0.0; 4];
/// env.reset(&mut rng, &mut obs);
/// // gymnasium.make("CartPole-v1").reset(seed=0)[0][0]
/// assert_eq!(obs[0] as f32, 0.013696169_f32);
/// let step = env.step(Action::Discrete(1), &mut rng, &mut obs);
/// assert_eq!(step.reward, 1.0);
/// ```
#[derive(Clone, Debug)]
pub struct CartPole {
    id: &'static str,
    state: [f64; 4],
    /// Gymnasium's `steps_beyond_terminated`: after the terminating step,
    /// further steps earn 0.
    steps_beyond_terminated: Option<u32>,
    time_limit: TimeLimit,
}

impl CartPole {
    /// `CartPole-v0`: 200-step limit.
    pub fn v0() -> Self {
        Self::with_limit("CartPole-v0", 200)
    }

    /// `CartPole-v1`: 500-step limit.
    pub fn v1() -> Self {
        Self::with_limit("CartPole-v1", 500)
    }

    fn with_limit(id: &'static str, max_episode_steps: u32) -> Self {
        CartPole {
            id,
            state: [0.0; 4],
            steps_beyond_terminated: None,
            time_limit: TimeLimit::new(Some(max_episode_steps)),
        }
    }

    fn write_obs(&self, obs: &mut [f64]) {
        for (o, &s) in obs[..4].iter_mut().zip(&self.state) {
            *o = float32_observation(s);
        }
    }
}

impl Env for CartPole {
    fn id(&self) -> &str {
        self.id
    }

    fn observation_space(&self) -> Space {
        let high = [
            X_THRESHOLD * 2.0,
            f64::INFINITY,
            THETA_THRESHOLD_RADIANS * 2.0,
            f64::INFINITY,
        ]
        .map(float32_observation);
        Space::Box {
            low: high.iter().map(|h| -h).collect(),
            high: high.to_vec(),
        }
    }

    fn action_space(&self) -> Space {
        Space::Discrete { n: 2 }
    }

    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        for s in &mut self.state {
            *s = rng.uniform(-0.05, 0.05);
        }
        self.steps_beyond_terminated = None;
        self.time_limit.reset();
        self.write_obs(obs);
    }

    fn step(
        &mut self,
        action: Action<'_>,
        _rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        let force = match action {
            Action::Discrete(1) => FORCE_MAG,
            Action::Discrete(0) => -FORCE_MAG,
            other => panic!("CartPole: {other:?} is not in Discrete(2)"),
        };
        let [x, x_dot, theta, theta_dot] = self.state;
        let costheta = theta.cos();
        let sintheta = theta.sin();
        // Barto, Sutton & Anderson (1983), appendix, with Gymnasium's
        // grouping of the terms (it decides the rounding).
        let temp = (force + POLE_MASS_LENGTH * (theta_dot * theta_dot) * sintheta) / TOTAL_MASS;
        let thetaacc = (GRAVITY * sintheta - costheta * temp)
            / (LENGTH * (4.0 / 3.0 - MASS_POLE * (costheta * costheta) / TOTAL_MASS));
        let xacc = temp - POLE_MASS_LENGTH * thetaacc * costheta / TOTAL_MASS;
        // Gymnasium's default `kinematics_integrator = "euler"`.
        let x = x + TAU * x_dot;
        let x_dot = x_dot + TAU * xacc;
        let theta = theta + TAU * theta_dot;
        let theta_dot = theta_dot + TAU * thetaacc;
        self.state = [x, x_dot, theta, theta_dot];

        // Gymnasium's comparisons, not a range check: a NaN state does not
        // terminate, as in Python.
        #[allow(clippy::manual_range_contains)]
        let terminated = x < -X_THRESHOLD
            || x > X_THRESHOLD
            || theta < -THETA_THRESHOLD_RADIANS
            || theta > THETA_THRESHOLD_RADIANS;
        let reward = if !terminated {
            1.0
        } else if let Some(beyond) = self.steps_beyond_terminated.as_mut() {
            *beyond += 1;
            0.0
        } else {
            self.steps_beyond_terminated = Some(0);
            1.0
        };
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
