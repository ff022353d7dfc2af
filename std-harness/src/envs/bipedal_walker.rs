//! BipedalWalker-v3 and BipedalWalkerHardcore-v3, ported from Gymnasium
//! 1.4.0's `gymnasium/envs/box2d/bipedal_walker.py` onto the same Box2D 2.3
//! engine.
//!
//! As in the LunarLander port, Python-side numbers are `f64`, rounded to
//! `f32` where pybox2d receives them. Two numpy details shape the numbers:
//! - the reward becomes `float32` as soon as the `float32` action's torque
//!   cost is subtracted (numpy 2 treats the Python float as a weak scalar,
//!   NEP 50), so the reward is rounded to `f32` and the costs are
//!   subtracted in `f32`;
//! - `np.sign` and `np.clip` of the `float32` action stay `float32`.
//!
//! Gymnasium keeps one `b2World` for the environment's life and destroys the
//! previous episode's bodies at reset in a fixed order (terrain in its list
//! order, then the hull, then the legs); the order matters because Box2D
//! reuses broad-phase proxies last-freed first. This port does the same.
//!
//! Differences, on inputs Gymnasium does not define or on rendering only:
//! - a discrete action, or missing components of the 4-vector, act as 0;
//! - `step` before the first `reset` returns a zero observation with
//!   `terminated` set (Gymnasium asserts).

use crate::box2d::{
    BodyDef, BodyId, BodyKind, ContactEvent, FixtureDef, JointId, RevoluteJointDef, Shape, Vec2,
    World,
};
use crate::envs::{Action, Env, RandomSource, Space, StepResult};
use crate::render::{Canvas, Render, Rgb};

const FPS: f64 = 50.0;
const SCALE: f64 = 30.0;
const MOTORS_TORQUE: f64 = 80.0;
const SPEED_HIP: f64 = 4.0;
const SPEED_KNEE: f64 = 6.0;
const LIDAR_RANGE: f64 = 160.0 / SCALE;
const INITIAL_RANDOM: f64 = 5.0;
const HULL_POLY: [(f64, f64); 5] = [
    (-30.0, 9.0),
    (6.0, 9.0),
    (34.0, 1.0),
    (34.0, -8.0),
    (-30.0, -8.0),
];
const LEG_DOWN: f64 = -8.0 / SCALE;
const LEG_W: f64 = 8.0 / SCALE;
const LEG_H: f64 = 34.0 / SCALE;
const VIEWPORT_W: f64 = 600.0;
const VIEWPORT_H: f64 = 400.0;
const TERRAIN_STEP: f64 = 14.0 / SCALE;
const TERRAIN_LENGTH: usize = 200;
const TERRAIN_HEIGHT: f64 = VIEWPORT_H / SCALE / 4.0;
const TERRAIN_GRASS: i64 = 10;
const TERRAIN_STARTPAD: i64 = 20;
const FRICTION: f64 = 2.5;
const VELOCITY_ITERATIONS: i32 = 6 * 30;
const POSITION_ITERATIONS: i32 = 2 * 30;
const LIDAR_COUNT: usize = 10;

/// `max_episode_steps` of `BipedalWalker-v3`.
pub const MAX_EPISODE_STEPS: usize = 1600;
/// `max_episode_steps` of `BipedalWalkerHardcore-v3`.
pub const MAX_EPISODE_STEPS_HARDCORE: usize = 2000;

/// Terrain states of `_generate_terrain`: `GRASS, STUMP, STAIRS, PIT,
/// _STATES_ = range(5)`, so `_STATES_` is 4 and `integers(1, _STATES_)`
/// picks a stump, stairs or a pit.
const GRASS: i64 = 0;
const STUMP: i64 = 1;
const STAIRS: i64 = 2;
const PIT: i64 = 3;
const STATES: i64 = 4;

/// Gymnasium's `BipedalWalker`, wrapped in its `TimeLimit` (1600 steps, or
/// 2000 in hardcore).
///
/// ```
/// use rlcore_harness::envs::bipedal_walker::BipedalWalker;
/// use rlcore_harness::envs::{Action, Env, RandomSource};
///
/// struct Middle;
/// impl RandomSource for Middle {
///     fn uniform(&mut self, low: f64, high: f64) -> f64 { 0.5 * (low + high) }
///     fn integers(&mut self, low: i64, _high: i64) -> i64 { low }
/// }
///
/// let mut env = BipedalWalker::new(false);
/// let mut obs = [0.0; 24];
/// env.reset(&mut Middle, &mut obs);
/// let r = env.step(Action::Continuous(&[0.0; 4]), &mut Middle, &mut obs);
/// assert!(!r.terminated);
/// // The lidar fractions (the last ten values) lie in (0, 1].
/// assert!(obs[14..].iter().all(|&f| f > 0.0 && f <= 1.0));
/// ```
pub struct BipedalWalker {
    hardcore: bool,
    world: World,
    /// In Gymnasium's `self.terrain` order: reversed creation order.
    terrain: Vec<BodyId>,
    terrain_x: Vec<f64>,
    terrain_y: Vec<f64>,
    terrain_poly: Vec<([(f64, f64); 4], Rgb)>,
    /// Obstacles (pits, stumps, stairs) for rendering.
    obstacles: Vec<[(f64, f64); 4]>,
    cloud_poly: Vec<Cloud>,
    hull: Option<BodyId>,
    legs: [BodyId; 4],
    joints: [Option<JointId>; 4],
    leg_contact: [bool; 4],
    game_over: bool,
    prev_shaping: Option<f64>,
    scroll: f64,
    lidar: [(Vec2, Vec2, f32); LIDAR_COUNT],
    elapsed_steps: usize,
    events: Vec<ContactEvent>,
}

/// A cloud: its outline and the least and greatest x of it.
type Cloud = ([(f64, f64); 5], f64, f64);

/// numpy's `np.sign` for a `float32`: NaN stays NaN, both zeros give +0.
fn np_sign(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else if x == 0.0 {
        0.0
    } else {
        x
    }
}

impl BipedalWalker {
    /// The normal (`hardcore = false`) or hardcore environment, before its
    /// first reset.
    pub fn new(hardcore: bool) -> BipedalWalker {
        BipedalWalker {
            hardcore,
            // Box2D.b2World(): gravity (0, -10), sleeping allowed.
            world: World::new(Vec2::new(0.0, -10.0)),
            terrain: Vec::new(),
            terrain_x: Vec::new(),
            terrain_y: Vec::new(),
            terrain_poly: Vec::new(),
            obstacles: Vec::new(),
            cloud_poly: Vec::new(),
            hull: None,
            legs: [BodyId::NONE; 4],
            joints: [None; 4],
            leg_contact: [false; 4],
            game_over: false,
            prev_shaping: None,
            scroll: 0.0,
            lidar: [(Vec2::default(), Vec2::default(), 1.0); LIDAR_COUNT],
            elapsed_steps: 0,
            events: Vec::new(),
        }
    }

    /// Whether this is BipedalWalkerHardcore.
    pub fn hardcore(&self) -> bool {
        self.hardcore
    }

    /// The terrain profile the last reset generated: Gymnasium's
    /// `terrain_x` and `terrain_y` (200 points each; empty before a reset).
    pub fn terrain_profile(&self) -> (&[f64], &[f64]) {
        (&self.terrain_x, &self.terrain_y)
    }

    /// The clouds' outlines (five points each), drawn only when rendering.
    pub fn clouds(&self) -> impl Iterator<Item = &[(f64, f64); 5]> + '_ {
        self.cloud_poly.iter().map(|(poly, _, _)| poly)
    }

    fn max_episode_steps(&self) -> usize {
        if self.hardcore {
            MAX_EPISODE_STEPS_HARDCORE
        } else {
            MAX_EPISODE_STEPS
        }
    }

    /// Gymnasium's `_destroy`.
    fn destroy(&mut self) {
        if self.terrain.is_empty() {
            return;
        }
        self.world.set_contact_listener(false);
        for &t in &self.terrain {
            self.world.destroy_body(t);
        }
        self.terrain.clear();
        if let Some(hull) = self.hull.take() {
            self.world.destroy_body(hull);
        }
        for leg in self.legs {
            self.world.destroy_body(leg);
        }
        self.legs = [BodyId::NONE; 4];
        self.joints = [None; 4];
    }

    fn static_polygon(&mut self, poly: [(f64, f64); 4]) {
        let fd = FixtureDef {
            friction: FRICTION as f32,
            ..FixtureDef::default()
        };
        let body =
            self.world
                .create_body(&BodyDef::new(BodyKind::Static, Vec2::new(0.0, 0.0), 0.0));
        let vertices = poly.map(|(x, y)| Vec2::from_f64(x, y));
        self.world
            .add_fixture(body, &Shape::Polygon(&vertices), &fd);
        self.terrain.push(body);
        self.obstacles.push(poly);
    }

    /// Gymnasium's `_generate_terrain`.
    fn generate_terrain(&mut self, rng: &mut dyn RandomSource) {
        let hardcore = self.hardcore;
        let mut state = GRASS;
        let mut velocity = 0.0f64;
        let mut y = TERRAIN_HEIGHT;
        let mut counter = TERRAIN_STARTPAD;
        let mut oneshot = false;
        self.terrain.clear();
        self.obstacles.clear();
        let mut terrain_x = std::mem::take(&mut self.terrain_x);
        let mut terrain_y = std::mem::take(&mut self.terrain_y);
        terrain_x.clear();
        terrain_y.clear();
        let (mut stair_steps, mut stair_width, mut stair_height) = (0i64, 0i64, 0i64);
        let mut original_y = 0.0f64;
        let ts = TERRAIN_STEP;

        for i in 0..TERRAIN_LENGTH {
            let x = i as f64 * ts;
            terrain_x.push(x);

            if state == GRASS && !oneshot {
                velocity = 0.8 * velocity + 0.01 * (TERRAIN_HEIGHT - y).signum_np();
                if i as i64 > TERRAIN_STARTPAD {
                    velocity += rng.uniform(-1.0, 1.0) / SCALE;
                }
                y += velocity;
            } else if state == PIT && oneshot {
                counter = rng.integers(3, 5);
                let poly = [
                    (x, y),
                    (x + ts, y),
                    (x + ts, y - 4.0 * ts),
                    (x, y - 4.0 * ts),
                ];
                self.static_polygon(poly);
                let shifted = poly.map(|p| (p.0 + ts * counter as f64, p.1));
                self.static_polygon(shifted);
                counter += 2;
                original_y = y;
            } else if state == PIT && !oneshot {
                y = original_y;
                if counter > 1 {
                    y -= 4.0 * ts;
                }
            } else if state == STUMP && oneshot {
                counter = rng.integers(1, 3);
                let c = counter as f64;
                let poly = [
                    (x, y),
                    (x + c * ts, y),
                    (x + c * ts, y + c * ts),
                    (x, y + c * ts),
                ];
                self.static_polygon(poly);
            } else if state == STAIRS && oneshot {
                stair_height = if rng.random() > 0.5 { 1 } else { -1 };
                stair_width = rng.integers(4, 5);
                stair_steps = rng.integers(3, 5);
                original_y = y;
                for s in 0..stair_steps {
                    let x0 = x + ((s * stair_width) as f64) * ts;
                    let x1 = x + (((1 + s) * stair_width) as f64) * ts;
                    let y0 = y + ((s * stair_height) as f64) * ts;
                    let y1 = y + ((-1 + s * stair_height) as f64) * ts;
                    self.static_polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)]);
                }
                counter = stair_steps * stair_width;
            } else if state == STAIRS && !oneshot {
                let s = stair_steps * stair_width - counter - stair_height;
                let n = s as f64 / stair_width as f64;
                y = original_y + (n * stair_height as f64) * ts;
            }

            oneshot = false;
            terrain_y.push(y);
            counter -= 1;
            if counter == 0 {
                counter = rng.integers(TERRAIN_GRASS / 2, TERRAIN_GRASS);
                if state == GRASS && hardcore {
                    state = rng.integers(1, STATES);
                } else {
                    state = GRASS;
                }
                oneshot = true;
            }
        }

        self.terrain_poly.clear();
        let fd = FixtureDef {
            friction: FRICTION as f32,
            category_bits: 0x0001,
            ..FixtureDef::default()
        };
        for i in 0..TERRAIN_LENGTH - 1 {
            let (p0, p1) = (
                (terrain_x[i], terrain_y[i]),
                (terrain_x[i + 1], terrain_y[i + 1]),
            );
            let body =
                self.world
                    .create_body(&BodyDef::new(BodyKind::Static, Vec2::new(0.0, 0.0), 0.0));
            self.world.add_fixture(
                body,
                &Shape::Edge(Vec2::from_f64(p0.0, p0.1), Vec2::from_f64(p1.0, p1.1)),
                &fd,
            );
            self.terrain.push(body);
            self.terrain_poly
                .push(([p0, p1, (p1.0, 0.0), (p0.0, 0.0)], Rgb(102, 153, 76)));
        }
        self.terrain.reverse();
        self.terrain_x = terrain_x;
        self.terrain_y = terrain_y;
    }

    /// Gymnasium's `_generate_clouds`: drawn only when rendering, but its
    /// draws come from the same generator, so they are always made.
    fn generate_clouds(&mut self, rng: &mut dyn RandomSource) {
        self.cloud_poly.clear();
        for _ in 0..TERRAIN_LENGTH / 20 {
            let x = rng.uniform(0.0, TERRAIN_LENGTH as f64) * TERRAIN_STEP;
            let y = VIEWPORT_H / SCALE * 3.0 / 4.0;
            let mut poly = [(0.0, 0.0); 5];
            for (a, p) in poly.iter_mut().enumerate() {
                // Gymnasium's literal 3.14, not pi.
                #[allow(clippy::approx_constant)]
                let t = 3.14 * 2.0 * a as f64 / 5.0;
                let px = x + 15.0 * TERRAIN_STEP * t.sin() + rng.uniform(0.0, 5.0 * TERRAIN_STEP);
                let py = y + 5.0 * TERRAIN_STEP * t.cos() + rng.uniform(0.0, 5.0 * TERRAIN_STEP);
                *p = (px, py);
            }
            let x1 = poly.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            let x2 = poly.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
            self.cloud_poly.push((poly, x1, x2));
        }
    }

    /// Gymnasium's `reset` up to its final `self.step(np.array([0, 0, 0, 0]))`.
    fn build(&mut self, rng: &mut dyn RandomSource) {
        self.destroy();
        self.world.set_contact_listener(true);
        self.game_over = false;
        self.prev_shaping = None;
        self.scroll = 0.0;
        self.leg_contact = [false; 4];

        self.generate_terrain(rng);
        self.generate_clouds(rng);

        let init_x = TERRAIN_STEP * TERRAIN_STARTPAD as f64 / 2.0;
        let init_y = TERRAIN_HEIGHT + 2.0 * LEG_H;
        let hull = self.world.create_body(&BodyDef::new(
            BodyKind::Dynamic,
            Vec2::from_f64(init_x, init_y),
            0.0,
        ));
        let hull_poly = HULL_POLY.map(|(x, y)| Vec2::from_f64(x / SCALE, y / SCALE));
        self.world.add_fixture(
            hull,
            &Shape::Polygon(&hull_poly),
            &FixtureDef {
                density: 5.0,
                friction: 0.1,
                category_bits: 0x0020,
                mask_bits: 0x001,
                restitution: 0.0,
                ..FixtureDef::default()
            },
        );
        let force = rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM);
        self.world
            .apply_force_to_center(hull, Vec2::from_f64(force, 0.0), true);
        self.hull = Some(hull);

        let leg_fd = FixtureDef {
            density: 1.0,
            restitution: 0.0,
            category_bits: 0x0020,
            mask_bits: 0x001,
            ..FixtureDef::default()
        };
        for (k, i) in [-1.0f64, 1.0].into_iter().enumerate() {
            let leg = self.world.create_body(&BodyDef::new(
                BodyKind::Dynamic,
                Vec2::from_f64(init_x, init_y - LEG_H / 2.0 - LEG_DOWN),
                (i * 0.05) as f32,
            ));
            self.world.add_fixture(
                leg,
                &Shape::Box {
                    half_width: (LEG_W / 2.0) as f32,
                    half_height: (LEG_H / 2.0) as f32,
                },
                &leg_fd,
            );
            let hip = RevoluteJointDef {
                body_a: hull,
                body_b: leg,
                local_anchor_a: Vec2::from_f64(0.0, LEG_DOWN),
                local_anchor_b: Vec2::from_f64(0.0, LEG_H / 2.0),
                reference_angle: self.world.pybox2d_reference_angle(hull, leg),
                enable_motor: true,
                enable_limit: true,
                max_motor_torque: MOTORS_TORQUE as f32,
                motor_speed: i as f32,
                lower_angle: -0.8,
                upper_angle: 1.1,
                collide_connected: false,
            };
            self.legs[2 * k] = leg;
            self.joints[2 * k] = self.world.create_revolute_joint(&hip);

            let lower = self.world.create_body(&BodyDef::new(
                BodyKind::Dynamic,
                Vec2::from_f64(init_x, init_y - LEG_H * 3.0 / 2.0 - LEG_DOWN),
                (i * 0.05) as f32,
            ));
            self.world.add_fixture(
                lower,
                &Shape::Box {
                    half_width: (0.8 * LEG_W / 2.0) as f32,
                    half_height: (LEG_H / 2.0) as f32,
                },
                &leg_fd,
            );
            let knee = RevoluteJointDef {
                body_a: leg,
                body_b: lower,
                local_anchor_a: Vec2::from_f64(0.0, -LEG_H / 2.0),
                local_anchor_b: Vec2::from_f64(0.0, LEG_H / 2.0),
                reference_angle: self.world.pybox2d_reference_angle(leg, lower),
                enable_motor: true,
                enable_limit: true,
                max_motor_torque: MOTORS_TORQUE as f32,
                motor_speed: 1.0,
                lower_angle: -1.6,
                upper_angle: -0.1,
                collide_connected: false,
            };
            self.legs[2 * k + 1] = lower;
            self.joints[2 * k + 1] = self.world.create_revolute_joint(&knee);
        }
    }

    /// Gymnasium's `BipedalWalker.step` without the time limit; `None`
    /// before the first reset.
    fn physics_step(&mut self, action: [f32; 4], obs: &mut [f64]) -> Option<(f64, bool)> {
        let hull = self.hull?;
        for (j, &a) in action.iter().enumerate() {
            let speed = if j % 2 == 0 { SPEED_HIP } else { SPEED_KNEE };
            if let Some(joint) = self.joints[j] {
                // float(SPEED * np.sign(a)) and float(MOTORS_TORQUE *
                // np.clip(np.abs(a), 0, 1)): float32 products.
                self.world.set_motor_speed(joint, speed as f32 * np_sign(a));
                self.world
                    .set_max_motor_torque(joint, MOTORS_TORQUE as f32 * a.abs().clamp(0.0, 1.0));
            }
        }

        self.world
            .step((1.0 / FPS) as f32, VELOCITY_ITERATIONS, POSITION_ITERATIONS);

        self.events.clear();
        self.world.take_contact_events(&mut self.events);
        for e in &self.events {
            if e.begin && e.involves(hull) {
                self.game_over = true;
            }
            for leg in [1, 3] {
                if e.involves(self.legs[leg]) {
                    self.leg_contact[leg] = e.begin;
                }
            }
        }

        let body = self.world.body_state(hull);
        let (pos, vel) = (body.position, body.linear_velocity);
        for (i, lidar) in self.lidar.iter_mut().enumerate() {
            let t = 1.5 * i as f64 / 10.0;
            let p1 = pos;
            let p2 = Vec2::from_f64(
                f64::from(pos.x) + t.sin() * LIDAR_RANGE,
                f64::from(pos.y) - t.cos() * LIDAR_RANGE,
            );
            let fraction = self.world.ray_cast(p1, p2, 0x0001);
            *lidar = (p1, p2, fraction);
        }

        let joint_angle = |j: usize| self.joints[j].map_or(0.0, |id| self.world.joint_angle(id));
        let joint_speed = |j: usize| self.joints[j].map_or(0.0, |id| self.world.joint_speed(id));
        let contact = |leg: usize| if self.leg_contact[leg] { 1.0 } else { 0.0 };
        let mut state = [0.0f64; 24];
        let head = [
            f64::from(body.angle),
            2.0 * f64::from(body.angular_velocity) / FPS,
            0.3 * f64::from(vel.x) * (VIEWPORT_W / SCALE) / FPS,
            0.3 * f64::from(vel.y) * (VIEWPORT_H / SCALE) / FPS,
            f64::from(joint_angle(0)),
            f64::from(joint_speed(0)) / SPEED_HIP,
            f64::from(joint_angle(1)) + 1.0,
            f64::from(joint_speed(1)) / SPEED_KNEE,
            contact(1),
            f64::from(joint_angle(2)),
            f64::from(joint_speed(2)) / SPEED_HIP,
            f64::from(joint_angle(3)) + 1.0,
            f64::from(joint_speed(3)) / SPEED_KNEE,
            contact(3),
        ];
        state[..14].copy_from_slice(&head);
        for (s, lidar) in state[14..].iter_mut().zip(&self.lidar) {
            *s = f64::from(lidar.2);
        }

        let px = f64::from(pos.x);
        self.scroll = px - VIEWPORT_W / SCALE / 5.0;

        let mut shaping = 130.0 * px / SCALE;
        shaping -= 5.0 * state[0].abs();
        let reward64 = match self.prev_shaping {
            Some(prev) => shaping - prev,
            None => 0.0,
        };
        self.prev_shaping = Some(shaping);

        // `reward -= 0.00035 * MOTORS_TORQUE * np.clip(np.abs(a), 0, 1)` for
        // each float32 component: the cost is float32 and so is the reward
        // from the first subtraction on (NEP 50).
        let cost_per_unit = (0.00035 * MOTORS_TORQUE) as f32;
        let mut reward32 = reward64 as f32;
        for a in action {
            reward32 -= cost_per_unit * a.abs().clamp(0.0, 1.0);
        }
        let mut reward = f64::from(reward32);

        let mut terminated = false;
        if self.game_over || px < 0.0 {
            reward = -100.0;
            terminated = true;
        }
        if px > (TERRAIN_LENGTH as f64 - TERRAIN_GRASS as f64) * TERRAIN_STEP {
            terminated = true;
        }

        for (o, v) in obs.iter_mut().zip(state) {
            *o = f64::from(v as f32);
        }
        Some((reward, terminated))
    }
}

/// numpy's `np.sign` for a float64.
trait SignumNp {
    fn signum_np(self) -> f64;
}

impl SignumNp for f64 {
    fn signum_np(self) -> f64 {
        if self > 0.0 {
            1.0
        } else if self < 0.0 {
            -1.0
        } else if self == 0.0 {
            0.0
        } else {
            self
        }
    }
}

/// A bound of Gymnasium's spaces, which are `float32`.
fn f32_bounds(values: &[f64]) -> Vec<f64> {
    values.iter().map(|&v| f64::from(v as f32)).collect()
}

impl Env for BipedalWalker {
    fn id(&self) -> &str {
        if self.hardcore {
            "BipedalWalkerHardcore-v3"
        } else {
            "BipedalWalker-v3"
        }
    }

    fn observation_space(&self) -> Space {
        use std::f64::consts::PI;
        let mut low = vec![
            -PI, -5.0, -5.0, -5.0, -PI, -5.0, -PI, -5.0, -0.0, -PI, -5.0, -PI, -5.0, -0.0,
        ];
        let mut high = vec![
            PI, 5.0, 5.0, 5.0, PI, 5.0, PI, 5.0, 5.0, PI, 5.0, PI, 5.0, 5.0,
        ];
        low.extend([-1.0; LIDAR_COUNT]);
        high.extend([1.0; LIDAR_COUNT]);
        Space::Box {
            low: f32_bounds(&low),
            high: f32_bounds(&high),
        }
    }

    fn action_space(&self) -> Space {
        Space::Box {
            low: vec![-1.0; 4],
            high: vec![1.0; 4],
        }
    }

    /// The one world, whose broad phase remembers every episode's bodies.
    fn carries_history(&self) -> bool {
        true
    }

    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        self.build(rng);
        self.elapsed_steps = 0;
        // reset() returns self.step(np.array([0, 0, 0, 0]))[0]; that step
        // also sets prev_shaping.
        let _ = self.physics_step([0.0; 4], obs);
    }

    fn step(
        &mut self,
        action: Action<'_>,
        _rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        let mut a = [0.0f32; 4];
        if let Action::Continuous(values) = action {
            for (dst, src) in a.iter_mut().zip(values) {
                *dst = *src;
            }
        }
        let Some((reward, terminated)) = self.physics_step(a, obs) else {
            obs.iter_mut().for_each(|o| *o = 0.0);
            return StepResult {
                reward: 0.0,
                terminated: true,
                truncated: false,
            };
        };
        self.elapsed_steps += 1;
        StepResult {
            reward,
            terminated,
            truncated: self.elapsed_steps >= self.max_episode_steps(),
        }
    }
}

impl Render for BipedalWalker {
    fn frame_size(&self) -> (u32, u32) {
        (VIEWPORT_W as u32, VIEWPORT_H as u32)
    }

    /// Gymnasium's `render` in `rgb_array` mode: the camera follows the
    /// hull; sky, clouds (with half parallax), terrain, one lidar ray,
    /// the walker and the start flag.
    fn draw(&self, canvas: &mut Canvas) {
        let s = SCALE as f32;
        let scroll = self.scroll.max(0.0) as f32;
        canvas.clear(Rgb(215, 215, 255));
        canvas.set_scroll(scroll * s);
        for (poly, x1, x2) in &self.cloud_poly {
            if *x2 < self.scroll / 2.0 || *x1 > self.scroll / 2.0 + VIEWPORT_W / SCALE {
                continue;
            }
            let points: Vec<(f32, f32)> = poly
                .iter()
                .map(|p| (p.0 as f32 * s + scroll * s / 2.0, p.1 as f32 * s))
                .collect();
            canvas.fill_polygon(&points, Rgb(255, 255, 255));
        }
        canvas.set_anti_alias(false);
        for (poly, color) in &self.terrain_poly {
            if poly[1].0 < self.scroll || poly[0].0 > self.scroll + VIEWPORT_W / SCALE {
                continue;
            }
            let points: Vec<(f32, f32)> = poly
                .iter()
                .map(|p| (p.0 as f32 * s, p.1 as f32 * s))
                .collect();
            canvas.fill_polygon(&points, *color);
        }
        canvas.set_anti_alias(true);
        for poly in &self.obstacles {
            let points: Vec<(f32, f32)> = poly
                .iter()
                .map(|p| (p.0 as f32 * s, p.1 as f32 * s))
                .collect();
            canvas.fill_polygon(&points, Rgb(255, 255, 255));
            canvas.stroke_polygon(&points, Rgb(153, 153, 153), 1.0);
        }
        // Gymnasium sweeps one ray per frame; a still frame shows them all.
        for (p1, p2, fraction) in &self.lidar {
            let hit = (
                p1.x + (p2.x - p1.x) * fraction,
                p1.y + (p2.y - p1.y) * fraction,
            );
            canvas.line(
                (p1.x * s, p1.y * s),
                (hit.0 * s, hit.1 * s),
                Rgb(255, 0, 0),
                1.0,
            );
        }
        let leg_colors = [
            (Rgb(178, 101, 152), Rgb(127, 76, 101)),
            (Rgb(128, 51, 102), Rgb(77, 26, 51)),
        ];
        // Far leg first, so that the near one is drawn over it.
        let draw_order = [2, 3, 0, 1];
        let bodies = draw_order
            .iter()
            .map(|&k| (self.legs[k], leg_colors[k / 2]))
            .chain(
                self.hull
                    .map(|h| (h, (Rgb(127, 51, 229), Rgb(76, 76, 127)))),
            );
        for (body, (fill, outline)) in bodies {
            self.world.for_each_outline(body, |o| {
                let path: Vec<(f32, f32)> = o.points.iter().map(|p| (p.x * s, p.y * s)).collect();
                canvas.fill_polygon(&path, fill);
                canvas.stroke_polygon(&path, outline, 1.0);
            });
        }
        let flagy1 = (TERRAIN_HEIGHT * SCALE) as f32;
        let flagy2 = flagy1 + 50.0;
        let x = (TERRAIN_STEP * 3.0 * SCALE) as f32;
        canvas.line((x, flagy1), (x, flagy2), Rgb(0, 0, 0), 1.0);
        let flag = [(x, flagy2), (x, flagy2 - 10.0), (x + 25.0, flagy2 - 5.0)];
        canvas.fill_polygon(&flag, Rgb(230, 51, 0));
        canvas.stroke_polygon(&flag, Rgb(0, 0, 0), 1.0);
    }
}

/// A number of the demo controller that numpy holds either as a Python
/// float or as a `float32` scalar, depending on where it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum PyNumber {
    Float(f64),
    Float32(f32),
}

impl PyNumber {
    /// Python truthiness (`if knee_targ[0]:`): nonzero.
    fn truthy(self) -> bool {
        match self {
            PyNumber::Float(x) => x != 0.0,
            PyNumber::Float32(x) => x != 0.0,
        }
    }

    /// `self - s` with `s` a `float32` element of the observation: always
    /// `float32`, a Python float being a weak scalar.
    fn minus_f32(self, s: f32) -> f32 {
        match self {
            PyNumber::Float(x) => x as f32 - s,
            PyNumber::Float32(x) => x - s,
        }
    }

    /// `self += c` for a Python float `c`.
    fn add_py(self, c: f64) -> PyNumber {
        match self {
            PyNumber::Float(x) => PyNumber::Float(x + c),
            PyNumber::Float32(x) => PyNumber::Float32(x + c as f32),
        }
    }

    /// Python's `min(self, c)` for a Python float `c`: `c` only if
    /// `c < self` (compared in `float32` when `self` is one).
    fn min_py(self, c: f64) -> PyNumber {
        let c_smaller = match self {
            PyNumber::Float(x) => c < x,
            PyNumber::Float32(x) => (c as f32) < x,
        };
        if c_smaller {
            PyNumber::Float(c)
        } else {
            self
        }
    }
}

/// Gymnasium's BipedalWalker demo controller (`BipedalWalkerHeuristics`,
/// as `tools/gym_reference.py` restates it): three phases per stride, a PD
/// law on hip and knee angles, actions clipped to `[-1, 1]` and handed over
/// as `float32`.
///
/// It keeps its phase between calls; make a new one for each episode.
#[derive(Clone, Debug)]
pub struct WalkerHeuristic {
    state: u8,
    moving_leg: usize,
    supporting_leg: usize,
    supporting_knee_angle: PyNumber,
}

impl Default for WalkerHeuristic {
    fn default() -> WalkerHeuristic {
        WalkerHeuristic::new()
    }
}

impl WalkerHeuristic {
    const STAY_ON_ONE_LEG: u8 = 1;
    const PUT_OTHER_DOWN: u8 = 2;
    const PUSH_OFF: u8 = 3;
    const SPEED: f64 = 0.29;
    const SUPPORT_KNEE_ANGLE: f64 = 0.1;

    /// The controller at the start of an episode.
    pub fn new() -> WalkerHeuristic {
        WalkerHeuristic {
            state: Self::STAY_ON_ONE_LEG,
            moving_leg: 0,
            supporting_leg: 1,
            supporting_knee_angle: PyNumber::Float(Self::SUPPORT_KNEE_ANGLE),
        }
    }

    /// The action for observation `obs` (24 `float32` values, as the
    /// environment returned them).
    pub fn act(&mut self, obs: &[f64]) -> [f32; 4] {
        let s = |i: usize| obs.get(i).copied().unwrap_or(0.0) as f32;
        // Comparisons of float32 elements with Python floats are made in
        // float32 (NEP 50).
        let speed = Self::SPEED as f32;
        let moving_base = 4 + 5 * self.moving_leg;
        let supporting_base = 4 + 5 * self.supporting_leg;
        let mut hip_targ: [Option<PyNumber>; 2] = [None, None];
        let mut knee_targ: [Option<PyNumber>; 2] = [None, None];
        let mut hip_todo = [0.0f32; 2];
        let mut knee_todo = [0.0f32; 2];

        if self.state == Self::STAY_ON_ONE_LEG {
            hip_targ[self.moving_leg] = Some(PyNumber::Float(1.1));
            knee_targ[self.moving_leg] = Some(PyNumber::Float(-0.6));
            self.supporting_knee_angle = self.supporting_knee_angle.add_py(0.03);
            if s(2) > speed {
                self.supporting_knee_angle = self.supporting_knee_angle.add_py(0.03);
            }
            self.supporting_knee_angle =
                self.supporting_knee_angle.min_py(Self::SUPPORT_KNEE_ANGLE);
            knee_targ[self.supporting_leg] = Some(self.supporting_knee_angle);
            if s(supporting_base) < 0.10 {
                self.state = Self::PUT_OTHER_DOWN;
            }
        }
        if self.state == Self::PUT_OTHER_DOWN {
            hip_targ[self.moving_leg] = Some(PyNumber::Float(0.1));
            knee_targ[self.moving_leg] = Some(PyNumber::Float(Self::SUPPORT_KNEE_ANGLE));
            knee_targ[self.supporting_leg] = Some(self.supporting_knee_angle);
            if s(moving_base + 4) != 0.0 {
                self.state = Self::PUSH_OFF;
                self.supporting_knee_angle =
                    PyNumber::Float32(s(moving_base + 2)).min_py(Self::SUPPORT_KNEE_ANGLE);
            }
        }
        if self.state == Self::PUSH_OFF {
            knee_targ[self.moving_leg] = Some(self.supporting_knee_angle);
            knee_targ[self.supporting_leg] = Some(PyNumber::Float(1.0));
            if s(supporting_base + 2) > 0.88 || s(2) > (1.2 * Self::SPEED) as f32 {
                self.state = Self::STAY_ON_ONE_LEG;
                self.moving_leg = 1 - self.moving_leg;
                self.supporting_leg = 1 - self.moving_leg;
            }
        }

        for leg in 0..2 {
            let base = 4 + 5 * leg;
            if let Some(t) = hip_targ[leg].filter(|t| t.truthy()) {
                hip_todo[leg] = 0.9 * t.minus_f32(s(base)) - 0.25 * s(base + 1);
            }
            if let Some(t) = knee_targ[leg].filter(|t| t.truthy()) {
                knee_todo[leg] = 4.0 * t.minus_f32(s(base + 2)) - 0.25 * s(base + 3);
            }
        }
        // PD to keep the head straight, and damping of vertical speed.
        for leg in 0..2 {
            hip_todo[leg] -= 0.9 * (0.0 - s(0)) - 1.5 * s(1);
            knee_todo[leg] -= 15.0 * s(3);
        }
        // np.clip(0.5 * a, -1.0, 1.0).astype(np.float32): a is float64 but
        // holds float32 values, so halving and clipping are exact in f32.
        [hip_todo[0], knee_todo[0], hip_todo[1], knee_todo[1]].map(|v| (0.5 * v).clamp(-1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_number_rules() {
        // min(0.13, 0.1) is the Python float 0.1.
        assert_eq!(PyNumber::Float(0.13).min_py(0.1), PyNumber::Float(0.1));
        // A float32 smaller than 0.1 stays a float32.
        assert_eq!(PyNumber::Float32(0.05).min_py(0.1), PyNumber::Float32(0.05));
        // float32(0.1) is not smaller than itself: the float32 is kept.
        assert_eq!(PyNumber::Float32(0.1).min_py(0.1), PyNumber::Float32(0.1));
        assert_eq!(
            PyNumber::Float32(0.07).add_py(0.03),
            PyNumber::Float32(0.07f32 + 0.03f32)
        );
        assert!(!PyNumber::Float(0.0).truthy());
    }

    #[test]
    fn numpy_sign_of_zero_and_nan() {
        assert_eq!(np_sign(-0.0).to_bits(), 0.0f32.to_bits());
        assert!(np_sign(f32::NAN).is_nan());
        assert_eq!(np_sign(-3.0), -1.0);
        assert_eq!((-0.0f64).signum_np().to_bits(), 0.0f64.to_bits());
    }

    #[test]
    fn nan_actions_do_not_panic() {
        struct Middle;
        impl RandomSource for Middle {
            fn uniform(&mut self, low: f64, high: f64) -> f64 {
                0.5 * (low + high)
            }
            fn integers(&mut self, low: i64, _high: i64) -> i64 {
                low
            }
        }
        let mut env = BipedalWalker::new(false);
        let mut obs = [0.0; 24];
        env.reset(&mut Middle, &mut obs);
        for _ in 0..5 {
            env.step(Action::Continuous(&[f32::NAN; 4]), &mut Middle, &mut obs);
        }
        // A wrong-kind action is the zero action.
        let r = env.step(Action::Discrete(3), &mut Middle, &mut obs);
        assert!(!r.truncated);
    }
}
