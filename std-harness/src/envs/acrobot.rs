//! Acrobot-v1, ported from Gymnasium 1.4.0's
//! `gymnasium/envs/classic_control/acrobot.py`.
//!
//! The two-link underactuated pendulum of R. S. Sutton, "Generalization in
//! Reinforcement Learning: Successful Examples Using Sparse Coarse Coding",
//! NIPS 1996, with the equations of motion of Sutton & Barto, "Reinforcement
//! Learning: An Introduction" (1998, section 11.3): Gymnasium's default
//! `book_or_nips = "book"`. Torque -1, 0 or +1 on the second joint, one RK4
//! step of 0.2 s per action, no torque noise (`torque_noise_max = 0`), reward
//! -1 per step until the tip swings above the bar, 500-step limit.

use std::f64::consts::PI;

use super::numpy_ops::{cos_f32, pow2_f64, sin_f32};
use super::{float32_observation, Action, Env, RandomSource, Space, StepResult, TimeLimit};

const DT: f64 = 0.2;
const LINK_LENGTH_1: f64 = 1.0;
const LINK_MASS_1: f64 = 1.0;
const LINK_MASS_2: f64 = 1.0;
/// Positions of the links' centres of mass.
const LINK_COM_POS_1: f64 = 0.5;
const LINK_COM_POS_2: f64 = 0.5;
/// Moment of inertia of both links.
const LINK_MOI: f64 = 1.0;
const MAX_VEL_1: f64 = 4.0 * PI;
const MAX_VEL_2: f64 = 9.0 * PI;
const AVAIL_TORQUE: [f64; 3] = [-1.0, 0.0, 1.0];
const G: f64 = 9.8;

/// Acrobot-v1. Observation `[cos θ1, sin θ1, cos θ2, sin θ2, θ̇1, θ̇2]`.
///
/// ```
/// use rlcore_harness::envs::{Action, Acrobot, Env};
/// use rlcore_harness::np_random::NumpyGenerator;
/// let mut env = Acrobot::v1();
/// let mut rng = NumpyGenerator::new(0);
/// let mut obs = [0.0; 6];
/// env.reset(&mut rng, &mut obs);
/// // gymnasium.make("Acrobot-v1").reset(seed=0)[0][:2]
/// assert_eq!(obs[..2], [0.9996248483657837, 0.027388911694288254]);
/// let step = env.step(Action::Discrete(0), &mut rng, &mut obs);
/// assert_eq!((step.reward, step.terminated), (-1.0, false));
/// assert_eq!(obs[0], 0.9998245239257812);
/// ```
#[derive(Clone, Debug)]
pub struct Acrobot {
    /// `[θ1, θ2, θ̇1, θ̇2]`.
    state: [f64; 4],
    time_limit: TimeLimit,
}

/// Gymnasium's `wrap`: shift by whole periods into `[m, M]`.
fn wrap(mut x: f64, m: f64, big_m: f64) -> f64 {
    let diff = big_m - m;
    while x > big_m {
        x -= diff;
    }
    while x < m {
        x += diff;
    }
    x
}

/// Gymnasium's `bound`: Python's `min(max(x, m), M)`.
fn bound(x: f64, m: f64, big_m: f64) -> f64 {
    let low = if m > x { m } else { x };
    if big_m < low {
        big_m
    } else {
        low
    }
}

/// Time derivative of `[θ1, θ2, θ̇1, θ̇2]` under torque `a` (Gymnasium's
/// `_dsdt`, book dynamics). Squares of state values go through `pow`, as
/// numpy's `**` does; those of the constants are exact either way.
#[inline]
fn dsdt(s: &[f64; 4], a: f64) -> [f64; 4] {
    let (m1, m2, l1) = (LINK_MASS_1, LINK_MASS_2, LINK_LENGTH_1);
    let (lc1, lc2) = (LINK_COM_POS_1, LINK_COM_POS_2);
    let (i1, i2) = (LINK_MOI, LINK_MOI);
    let [theta1, theta2, dtheta1, dtheta2] = *s;
    let cos2 = theta2.cos();
    let sin2 = theta2.sin();
    let d1 = m1 * (lc1 * lc1) + m2 * ((l1 * l1) + (lc2 * lc2) + 2.0 * l1 * lc2 * cos2) + i1 + i2;
    let d2 = m2 * ((lc2 * lc2) + l1 * lc2 * cos2) + i2;
    let phi2 = m2 * lc2 * G * (theta1 + theta2 - PI / 2.0).cos();
    let phi1 = -m2 * l1 * lc2 * pow2_f64(dtheta2) * sin2
        - 2.0 * m2 * l1 * lc2 * dtheta2 * dtheta1 * sin2
        + (m1 * lc1 + m2 * l1) * G * (theta1 - PI / 2.0).cos()
        + phi2;
    let ddtheta2 = (a + d2 / d1 * phi1 - m2 * l1 * lc2 * pow2_f64(dtheta1) * sin2 - phi2)
        / (m2 * (lc2 * lc2) + i2 - pow2_f64(d2) / d1);
    let ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
    [dtheta1, dtheta2, ddtheta1, ddtheta2]
}

/// One classical Runge-Kutta step of `dt` (Gymnasium's `rk4` over
/// `[0, dt]`), with its element-wise order of operations.
#[inline]
fn rk4(y0: &[f64; 4], a: f64, dt: f64) -> [f64; 4] {
    let dt2 = dt / 2.0;
    let along = |k: &[f64; 4], h: f64| core::array::from_fn(|i| y0[i] + h * k[i]);
    let k1 = dsdt(y0, a);
    let k2 = dsdt(&along(&k1, dt2), a);
    let k3 = dsdt(&along(&k2, dt2), a);
    let k4 = dsdt(&along(&k3, dt), a);
    let sixth = dt / 6.0;
    core::array::from_fn(|i| y0[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

impl Acrobot {
    /// `Acrobot-v1`: 500-step limit.
    pub fn v1() -> Self {
        Acrobot {
            state: [0.0; 4],
            time_limit: TimeLimit::new(Some(500)),
        }
    }

    fn terminal(&self) -> bool {
        let [theta1, theta2, ..] = self.state;
        -theta1.cos() - (theta2 + theta1).cos() > 1.0
    }
}

impl Env for Acrobot {
    fn id(&self) -> &str {
        "Acrobot-v1"
    }

    fn observation_space(&self) -> Space {
        let high = [1.0, 1.0, 1.0, 1.0, MAX_VEL_1, MAX_VEL_2].map(float32_observation);
        Space::Box {
            low: high.iter().map(|h| -h).collect(),
            high: high.to_vec(),
        }
    }

    fn action_space(&self) -> Space {
        Space::Discrete { n: 3 }
    }

    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        // Gymnasium keeps the initial state as float32 ...
        let state: [f32; 4] = core::array::from_fn(|_| rng.uniform(-0.1, 0.1) as f32);
        self.state = state.map(f64::from);
        self.time_limit.reset();
        // ... so the first observation's trigonometry is numpy's float32 one.
        let values = [
            cos_f32(state[0]),
            sin_f32(state[0]),
            cos_f32(state[1]),
            sin_f32(state[1]),
            state[2],
            state[3],
        ];
        for (o, v) in obs[..6].iter_mut().zip(values) {
            *o = f64::from(v);
        }
    }

    fn step(
        &mut self,
        action: Action<'_>,
        _rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        let torque = match action {
            Action::Discrete(a) if a < 3 => AVAIL_TORQUE[a],
            other => panic!("Acrobot: {other:?} is not in Discrete(3)"),
        };
        let mut ns = rk4(&self.state, torque, DT);
        ns[0] = wrap(ns[0], -PI, PI);
        ns[1] = wrap(ns[1], -PI, PI);
        ns[2] = bound(ns[2], -MAX_VEL_1, MAX_VEL_1);
        ns[3] = bound(ns[3], -MAX_VEL_2, MAX_VEL_2);
        self.state = ns;
        let terminated = self.terminal();
        let reward = if terminated { 0.0 } else { -1.0 };
        let truncated = self.time_limit.tick();
        let [theta1, theta2, dtheta1, dtheta2] = ns;
        let values = [
            theta1.cos(),
            theta1.sin(),
            theta2.cos(),
            theta2.sin(),
            dtheta1,
            dtheta2,
        ];
        for (o, v) in obs[..6].iter_mut().zip(values) {
            *o = float32_observation(v);
        }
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
