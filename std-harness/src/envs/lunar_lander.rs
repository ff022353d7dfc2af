//! LunarLander-v3 and LunarLanderContinuous-v3, ported from Gymnasium 1.4.0's
//! `gymnasium/envs/box2d/lunar_lander.py` onto the same Box2D 2.3 engine.
//!
//! Every quantity is computed as Gymnasium computes it: Python-side numbers
//! in `f64`, rounded to `f32` exactly where pybox2d receives them, and the
//! engine's own `float32` results widened back. With the engine built as
//! `build.rs` builds it, observations, rewards and flags agree bit for bit
//! with Gymnasium's (see `tests/box2d_reference.rs`).
//!
//! Differences, all on inputs Gymnasium rejects or on rendering only:
//! - Gymnasium asserts that a discrete action is in `0..4`; the trait has no
//!   error channel, so any other index, an action of the wrong kind, or a
//!   missing continuous component acts as "engines off" (0 / 0.0).
//! - `step` before the first `reset` returns a zero observation with
//!   `terminated` set (Gymnasium asserts).
//! - Exhaust particles, which Gymnasium creates only when rendering (and
//!   which do not touch the lander), are not simulated.

use crate::box2d::{
    BodyDef, BodyId, BodyKind, ContactEvent, FixtureDef, RevoluteJointDef, Shape, Vec2, World,
};
use crate::envs::{Action, Env, RandomSource, Space, StepResult};
use crate::render::{Canvas, Render, Rgb};

const FPS: f64 = 50.0;
const SCALE: f64 = 30.0;
const MAIN_ENGINE_POWER: f64 = 13.0;
const SIDE_ENGINE_POWER: f64 = 0.6;
const INITIAL_RANDOM: f64 = 1000.0;
const LANDER_POLY: [(f64, f64); 6] = [
    (-14.0, 17.0),
    (-17.0, 0.0),
    (-17.0, -10.0),
    (17.0, -10.0),
    (17.0, 0.0),
    (14.0, 17.0),
];
const LEG_AWAY: f64 = 20.0;
const LEG_DOWN: f64 = 18.0;
const LEG_W: f64 = 2.0;
const LEG_H: f64 = 8.0;
const LEG_SPRING_TORQUE: f64 = 40.0;
const SIDE_ENGINE_HEIGHT: f64 = 14.0;
const SIDE_ENGINE_AWAY: f64 = 12.0;
const MAIN_ENGINE_Y_LOCATION: f64 = 4.0;
const VIEWPORT_W: f64 = 600.0;
const VIEWPORT_H: f64 = 400.0;
const CHUNKS: usize = 11;
/// `world.Step(1.0 / FPS, 6 * 30, 2 * 30)`.
const VELOCITY_ITERATIONS: i32 = 6 * 30;
const POSITION_ITERATIONS: i32 = 2 * 30;
/// `max_episode_steps` in Gymnasium's registration of both ids.
pub const MAX_EPISODE_STEPS: usize = 1000;

/// The constructor arguments of Gymnasium's `LunarLander`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LunarLanderConfig {
    /// `Box(-1, 1, (2,))` actions (main, lateral throttle) instead of
    /// `Discrete(4)`.
    pub continuous: bool,
    /// Gravity along y; Gymnasium requires `-12 < gravity < 0`.
    pub gravity: f64,
    /// Apply wind and turbulence while neither leg touches the ground.
    pub enable_wind: bool,
    /// Largest wind force (recommended 0..20).
    pub wind_power: f64,
    /// Largest turbulence torque (recommended 0..2).
    pub turbulence_power: f64,
}

impl Default for LunarLanderConfig {
    fn default() -> LunarLanderConfig {
        LunarLanderConfig {
            continuous: false,
            gravity: -10.0,
            enable_wind: false,
            wind_power: 15.0,
            turbulence_power: 1.5,
        }
    }
}

/// A configuration Gymnasium would refuse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConfigError {
    /// Gravity outside `(-12, 0)`.
    Gravity(f64),
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConfigError::Gravity(g) => write!(f, "gravity ({g}) must be between -12 and 0"),
        }
    }
}

impl std::error::Error for ConfigError {}

impl LunarLanderConfig {
    /// The discrete environment, `LunarLander-v3`.
    pub fn discrete() -> LunarLanderConfig {
        LunarLanderConfig::default()
    }

    /// The continuous environment, `LunarLanderContinuous-v3`.
    pub fn continuous() -> LunarLanderConfig {
        LunarLanderConfig {
            continuous: true,
            ..LunarLanderConfig::default()
        }
    }

    /// Checks what Gymnasium asserts (gravity); wind and turbulence outside
    /// their recommended ranges only draw a warning there, and are accepted.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.gravity > -12.0 && self.gravity < 0.0 {
            Ok(())
        } else {
            Err(ConfigError::Gravity(self.gravity))
        }
    }
}

/// The bodies of one episode.
struct Scene {
    world: World,
    lander: BodyId,
    legs: [BodyId; 2],
    /// `sky_polys`' lower edges: the terrain polyline, for rendering.
    terrain: [(f64, f64); CHUNKS],
}

/// Gymnasium's `LunarLander`, wrapped in its `TimeLimit` of 1000 steps.
///
/// ```
/// use rlcore_harness::envs::lunar_lander::{LunarLander, LunarLanderConfig};
/// use rlcore_harness::envs::{Action, Env, RandomSource};
///
/// // Any RandomSource will do; this one always draws the middle of the range.
/// struct Middle;
/// impl RandomSource for Middle {
///     fn uniform(&mut self, low: f64, high: f64) -> f64 { 0.5 * (low + high) }
///     fn integers(&mut self, low: i64, _high: i64) -> i64 { low }
/// }
///
/// let mut env = LunarLander::new(LunarLanderConfig::discrete()).unwrap();
/// let mut obs = [0.0; 8];
/// env.reset(&mut Middle, &mut obs);
/// let mut steps = 0;
/// loop {
///     steps += 1;
///     let r = env.step(Action::Discrete(0), &mut Middle, &mut obs);
///     if r.terminated || r.truncated {
///         break;
///     }
/// }
/// // Falling freely from the top, the lander crashes well before the limit.
/// assert!(steps < 1000);
/// ```
pub struct LunarLander {
    config: LunarLanderConfig,
    scene: Option<Scene>,
    leg_contact: [bool; 2],
    game_over: bool,
    prev_shaping: Option<f64>,
    wind_idx: i64,
    torque_idx: i64,
    helipad_x1: f64,
    helipad_x2: f64,
    helipad_y: f64,
    elapsed_steps: usize,
    events: Vec<ContactEvent>,
    /// Engine powers of the last step, for rendering the exhaust.
    last_powers: (f64, f64),
}

/// An action of the heuristic controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HeuristicAction {
    /// For the discrete environment.
    Discrete(usize),
    /// For the continuous environment.
    Continuous([f32; 2]),
}

impl HeuristicAction {
    /// As an [`Action`] for [`Env::step`].
    pub fn as_action(&self) -> Action<'_> {
        match self {
            HeuristicAction::Discrete(a) => Action::Discrete(*a),
            HeuristicAction::Continuous(a) => Action::Continuous(a),
        }
    }
}

/// Gymnasium's `lunar_lander.heuristic(env, s)`.
///
/// `obs` is the observation the environment returned (`float32` values);
/// numpy computes the controller in `float32` because `s` is a `float32`
/// array and Python's constants are weak scalars (NEP 50), so this does too.
pub fn heuristic(continuous: bool, obs: &[f64]) -> HeuristicAction {
    let s = |i: usize| obs.get(i).copied().unwrap_or(0.0) as f32;
    // "more than 0.4 radians (22 degrees) is bad" (Gymnasium's comment).
    let angle_targ = (s(0) * 0.5 + s(2) * 1.0).clamp(-0.4, 0.4);
    let hover_targ = 0.55 * s(0).abs();
    let mut angle_todo = (angle_targ - s(4)) * 0.5 - s(5) * 1.0;
    let mut hover_todo = (hover_targ - s(1)) * 0.5 - s(3) * 0.5;
    if s(6) != 0.0 || s(7) != 0.0 {
        angle_todo = 0.0;
        hover_todo = -s(3) * 0.5;
    }
    if continuous {
        let a = [
            (hover_todo * 20.0 - 1.0).clamp(-1.0, 1.0),
            (-angle_todo * 20.0).clamp(-1.0, 1.0),
        ];
        HeuristicAction::Continuous(a)
    } else {
        let a = if hover_todo > angle_todo.abs() && hover_todo > 0.05 {
            2
        } else if angle_todo < -0.05 {
            3
        } else if angle_todo > 0.05 {
            1
        } else {
            0
        };
        HeuristicAction::Discrete(a)
    }
}

/// numpy's `np.sign` for one float: NaN stays NaN, both zeros give +0.
fn np_sign(x: f64) -> f64 {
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

impl LunarLander {
    /// An environment with `config`, before its first reset.
    pub fn new(config: LunarLanderConfig) -> Result<LunarLander, ConfigError> {
        config.validate()?;
        Ok(LunarLander {
            config,
            scene: None,
            leg_contact: [false; 2],
            game_over: false,
            prev_shaping: None,
            wind_idx: 0,
            torque_idx: 0,
            helipad_x1: 0.0,
            helipad_x2: 0.0,
            helipad_y: 0.0,
            elapsed_steps: 0,
            events: Vec::new(),
            last_powers: (0.0, 0.0),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LunarLanderConfig {
        &self.config
    }

    /// The terrain polyline that the last reset built: 11 points
    /// `(chunk_x[i], smooth_y[i])` (Gymnasium's `sky_polys` lower edges);
    /// `None` before the first reset.
    pub fn terrain(&self) -> Option<&[(f64, f64)]> {
        self.scene.as_ref().map(|s| &s.terrain[..])
    }

    /// Whether each leg touches the ground (`legs[i].ground_contact`).
    pub fn leg_contact(&self) -> [bool; 2] {
        self.leg_contact
    }

    /// Builds the episode's world: Gymnasium's `reset` up to its final
    /// `self.step(0)`.
    fn build(&mut self, rng: &mut dyn RandomSource) {
        // Gymnasium makes a new b2World at every reset (its fix for
        // Gymnasium issue 728); dropping the old one destroys its bodies.
        self.scene = None;
        let mut world = World::new(Vec2::from_f64(0.0, self.config.gravity));
        world.set_contact_listener(true);
        self.game_over = false;
        self.prev_shaping = None;
        self.leg_contact = [false; 2];

        let w = VIEWPORT_W / SCALE;
        let h = VIEWPORT_H / SCALE;

        let mut height = [0.0f64; CHUNKS + 1];
        for v in height.iter_mut() {
            *v = rng.uniform(0.0, h / 2.0);
        }
        let chunk_x: [f64; CHUNKS] = std::array::from_fn(|i| w / (CHUNKS as f64 - 1.0) * i as f64);
        self.helipad_x1 = chunk_x[CHUNKS / 2 - 1];
        self.helipad_x2 = chunk_x[CHUNKS / 2 + 1];
        self.helipad_y = h / 4.0;
        for v in &mut height[CHUNKS / 2 - 2..=CHUNKS / 2 + 2] {
            *v = self.helipad_y;
        }
        // Python's height[i - 1] at i = 0 is height[-1], the last element.
        let smooth_y: [f64; CHUNKS] = std::array::from_fn(|i| {
            let before = if i == 0 {
                height[CHUNKS]
            } else {
                height[i - 1]
            };
            0.33 * (before + height[i] + height[i + 1])
        });

        let moon = world.create_body(&BodyDef::new(BodyKind::Static, Vec2::new(0.0, 0.0), 0.0));
        world.add_fixture(
            moon,
            &Shape::Edge(Vec2::new(0.0, 0.0), Vec2::from_f64(w, 0.0)),
            &FixtureDef::default(),
        );
        let edge = FixtureDef {
            density: 0.0,
            friction: 0.1,
            ..FixtureDef::default()
        };
        for i in 0..CHUNKS - 1 {
            world.add_fixture(
                moon,
                &Shape::Edge(
                    Vec2::from_f64(chunk_x[i], smooth_y[i]),
                    Vec2::from_f64(chunk_x[i + 1], smooth_y[i + 1]),
                ),
                &edge,
            );
        }

        let initial_y = VIEWPORT_H / SCALE;
        let initial_x = VIEWPORT_W / SCALE / 2.0;
        let lander = world.create_body(&BodyDef::new(
            BodyKind::Dynamic,
            Vec2::from_f64(initial_x, initial_y),
            0.0,
        ));
        let poly = LANDER_POLY.map(|(x, y)| Vec2::from_f64(x / SCALE, y / SCALE));
        world.add_fixture(
            lander,
            &Shape::Polygon(&poly),
            &FixtureDef {
                density: 5.0,
                friction: 0.1,
                category_bits: 0x0010,
                mask_bits: 0x001,
                restitution: 0.0,
                ..FixtureDef::default()
            },
        );
        let fx = rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM);
        let fy = rng.uniform(-INITIAL_RANDOM, INITIAL_RANDOM);
        world.apply_force_to_center(lander, Vec2::from_f64(fx, fy), true);

        if self.config.enable_wind {
            self.wind_idx = rng.integers(-9999, 9999);
            self.torque_idx = rng.integers(-9999, 9999);
        }

        let mut legs = [BodyId::NONE; 2];
        for (slot, i) in legs.iter_mut().zip([-1.0f64, 1.0]) {
            let leg = world.create_body(&BodyDef::new(
                BodyKind::Dynamic,
                Vec2::from_f64(initial_x - i * LEG_AWAY / SCALE, initial_y),
                (i * 0.05) as f32,
            ));
            world.add_fixture(
                leg,
                &Shape::Box {
                    half_width: (LEG_W / SCALE) as f32,
                    half_height: (LEG_H / SCALE) as f32,
                },
                &FixtureDef {
                    density: 1.0,
                    restitution: 0.0,
                    category_bits: 0x0020,
                    mask_bits: 0x001,
                    ..FixtureDef::default()
                },
            );
            // "The most esoteric numbers here, angled legs have freedom to
            // travel within" (Gymnasium's comment).
            let (lower, upper) = if i < 0.0 {
                (0.9 - 0.5, 0.9)
            } else {
                (-0.9, -0.9 + 0.5)
            };
            let def = RevoluteJointDef {
                body_a: lander,
                body_b: leg,
                local_anchor_a: Vec2::new(0.0, 0.0),
                local_anchor_b: Vec2::from_f64(i * LEG_AWAY / SCALE, LEG_DOWN / SCALE),
                reference_angle: world.pybox2d_reference_angle(lander, leg),
                enable_motor: true,
                enable_limit: true,
                max_motor_torque: LEG_SPRING_TORQUE as f32,
                motor_speed: (0.3 * i) as f32,
                lower_angle: lower as f32,
                upper_angle: upper as f32,
                collide_connected: false,
            };
            world.create_revolute_joint(&def);
            *slot = leg;
        }

        let terrain = std::array::from_fn(|i| (chunk_x[i], smooth_y[i]));
        self.scene = Some(Scene {
            world,
            lander,
            legs,
            terrain,
        });
    }

    /// Gymnasium's `LunarLander.step` (without the time limit), with the
    /// action already mapped to engine powers by [`LunarLander::engines`];
    /// returns the reward and `terminated`, or `None` before the first reset.
    fn physics_step(
        &mut self,
        engines: Engines,
        rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> Option<(f64, bool)> {
        let scene = self.scene.as_mut()?;
        let world = &mut scene.world;
        let lander = scene.lander;

        if self.config.enable_wind && !(self.leg_contact[0] || self.leg_contact[1]) {
            // tanh(sin(2 k x) + sin(pi k x)), k = 0.01: "proven to never be
            // periodic" (Gymnasium's comment).
            let wind_idx = self.wind_idx as f64;
            let wind_mag =
                ((0.02 * wind_idx).sin() + (std::f64::consts::PI * 0.01 * wind_idx).sin()).tanh()
                    * self.config.wind_power;
            self.wind_idx += 1;
            world.apply_force_to_center(lander, Vec2::from_f64(wind_mag, 0.0), true);
            let torque_idx = self.torque_idx as f64;
            let torque_mag = ((0.02 * torque_idx).sin()
                + (std::f64::consts::PI * 0.01 * torque_idx).sin())
            .tanh()
                * self.config.turbulence_power;
            self.torque_idx += 1;
            world.apply_torque(lander, torque_mag as f32, true);
        }

        let body = world.body_state(lander);
        let angle = f64::from(body.angle);
        let tip = (angle.sin(), angle.cos());
        let side = (-tip.1, tip.0);
        let dispersion = [
            rng.uniform(-1.0, 1.0) / SCALE,
            rng.uniform(-1.0, 1.0) / SCALE,
        ];

        let mut m_power = 0.0;
        if let Some(power) = engines.main {
            m_power = power;
            let ox = tip.0 * (MAIN_ENGINE_Y_LOCATION / SCALE + 2.0 * dispersion[0])
                + side.0 * dispersion[1];
            let oy = -tip.1 * (MAIN_ENGINE_Y_LOCATION / SCALE + 2.0 * dispersion[0])
                - side.1 * dispersion[1];
            let pos = world.body_state(lander).position;
            let impulse_pos = (f64::from(pos.x) + ox, f64::from(pos.y) + oy);
            world.apply_linear_impulse(
                lander,
                Vec2::from_f64(
                    -ox * MAIN_ENGINE_POWER * m_power,
                    -oy * MAIN_ENGINE_POWER * m_power,
                ),
                Vec2::from_f64(impulse_pos.0, impulse_pos.1),
                true,
            );
        }

        let mut s_power = 0.0;
        if let Some((direction, power)) = engines.side {
            s_power = power;
            let ox = tip.0 * dispersion[0]
                + side.0 * (3.0 * dispersion[1] + direction * SIDE_ENGINE_AWAY / SCALE);
            let oy = -tip.1 * dispersion[0]
                - side.1 * (3.0 * dispersion[1] + direction * SIDE_ENGINE_AWAY / SCALE);
            // Gymnasium uses 17 here where SIDE_ENGINE_HEIGHT is 14, so the
            // thrust point moves with the lander's orientation (its note 1).
            let pos = world.body_state(lander).position;
            let impulse_pos = (
                f64::from(pos.x) + ox - tip.0 * 17.0 / SCALE,
                f64::from(pos.y) + oy + tip.1 * SIDE_ENGINE_HEIGHT / SCALE,
            );
            world.apply_linear_impulse(
                lander,
                Vec2::from_f64(
                    -ox * SIDE_ENGINE_POWER * s_power,
                    -oy * SIDE_ENGINE_POWER * s_power,
                ),
                Vec2::from_f64(impulse_pos.0, impulse_pos.1),
                true,
            );
        }
        self.last_powers = (m_power, s_power);

        world.step((1.0 / FPS) as f32, VELOCITY_ITERATIONS, POSITION_ITERATIONS);

        // pybox2d runs the contact listener inside Step; its effects are
        // read only after Step, so replaying the events in order is the same.
        self.events.clear();
        world.take_contact_events(&mut self.events);
        for e in &self.events {
            if e.begin && e.involves(lander) {
                self.game_over = true;
            }
            for (i, leg) in scene.legs.iter().enumerate() {
                if e.involves(*leg) {
                    self.leg_contact[i] = e.begin;
                }
            }
        }

        let body = world.body_state(lander);
        let (pos, vel) = (body.position, body.linear_velocity);
        let state = [
            (f64::from(pos.x) - VIEWPORT_W / SCALE / 2.0) / (VIEWPORT_W / SCALE / 2.0),
            (f64::from(pos.y) - (self.helipad_y + LEG_DOWN / SCALE)) / (VIEWPORT_H / SCALE / 2.0),
            f64::from(vel.x) * (VIEWPORT_W / SCALE / 2.0) / FPS,
            f64::from(vel.y) * (VIEWPORT_H / SCALE / 2.0) / FPS,
            f64::from(body.angle),
            20.0 * f64::from(body.angular_velocity) / FPS,
            if self.leg_contact[0] { 1.0 } else { 0.0 },
            if self.leg_contact[1] { 1.0 } else { 0.0 },
        ];

        let shaping = -100.0 * (state[0] * state[0] + state[1] * state[1]).sqrt()
            - 100.0 * (state[2] * state[2] + state[3] * state[3]).sqrt()
            - 100.0 * state[4].abs()
            + 10.0 * state[6]
            + 10.0 * state[7];
        let mut reward = match self.prev_shaping {
            Some(prev) => shaping - prev,
            None => 0.0,
        };
        self.prev_shaping = Some(shaping);
        reward -= m_power * 0.30;
        reward -= s_power * 0.03;

        let mut terminated = false;
        if self.game_over || state[0].abs() >= 1.0 {
            terminated = true;
            reward = -100.0;
        }
        if !body.awake {
            terminated = true;
            reward = 100.0;
        }

        for (o, v) in obs.iter_mut().zip(state) {
            // The observation is np.array(state, dtype=np.float32).
            *o = f64::from(v as f32);
        }
        Some((reward, terminated))
    }

    /// Maps an action to engine powers as Gymnasium's `step` does.
    fn engines(&self, action: Action<'_>) -> Engines {
        match (self.config.continuous, action) {
            (false, Action::Discrete(a)) => Engines {
                main: (a == 2).then_some(1.0),
                side: (a == 1 || a == 3).then_some((a as f64 - 2.0, 1.0)),
            },
            (true, Action::Continuous(a)) => {
                // np.clip(action, -1, +1) on float32, then .astype(np.float64).
                let main = f64::from(a.first().copied().unwrap_or(0.0).clamp(-1.0, 1.0));
                let lateral = f64::from(a.get(1).copied().unwrap_or(0.0).clamp(-1.0, 1.0));
                Engines {
                    main: (main > 0.0).then(|| (main.clamp(0.0, 1.0) + 1.0) * 0.5),
                    side: (lateral.abs() > 0.5)
                        .then(|| (np_sign(lateral), lateral.abs().clamp(0.5, 1.0))),
                }
            }
            _ => Engines::OFF,
        }
    }
}

impl Render for LunarLander {
    fn frame_size(&self) -> (u32, u32) {
        (VIEWPORT_W as u32, VIEWPORT_H as u32)
    }

    /// Gymnasium's `render`: black sky above the terrain, the lander and its
    /// legs, the helipad flags; a flame stands in for the exhaust particles.
    fn draw(&self, canvas: &mut Canvas) {
        canvas.clear(Rgb(255, 255, 255));
        let Some(scene) = &self.scene else {
            return;
        };
        let s = SCALE as f32;
        let h = (VIEWPORT_H / SCALE) as f32;
        // The sky: black above the terrain polyline, white (the moon) below.
        canvas.set_anti_alias(false);
        for pair in scene.terrain.windows(2) {
            let (p1, p2) = (pair[0], pair[1]);
            canvas.fill_polygon(
                &[
                    (p1.0 as f32 * s, p1.1 as f32 * s),
                    (p2.0 as f32 * s, p2.1 as f32 * s),
                    (p2.0 as f32 * s, h * s),
                    (p1.0 as f32 * s, h * s),
                ],
                Rgb(0, 0, 0),
            );
        }
        canvas.set_anti_alias(true);
        // Exhaust: a flame under the lander while an engine fires (Gymnasium
        // draws particles instead).
        let body = scene.world.body_state(scene.lander);
        let (m_power, s_power) = self.last_powers;
        if m_power > 0.0 || s_power > 0.0 {
            let angle = f64::from(body.angle);
            let (tx, ty) = (angle.sin() as f32, angle.cos() as f32);
            let (px, py) = (body.position.x * s, body.position.y * s);
            if m_power > 0.0 {
                let len = 20.0 * m_power as f32;
                canvas.fill_circle(
                    (px + tx * (8.0 + len), py - ty * (8.0 + len)),
                    4.0,
                    Rgb(255, 140, 60),
                );
            }
            if s_power > 0.0 {
                canvas.fill_circle((px - ty * 17.0, py + tx * 17.0), 2.5, Rgb(255, 200, 120));
                canvas.fill_circle((px + ty * 17.0, py - tx * 17.0), 2.5, Rgb(255, 200, 120));
            }
        }
        for &id in [scene.lander, scene.legs[0], scene.legs[1]].iter() {
            scene.world.for_each_outline(id, |outline| {
                let path: Vec<(f32, f32)> =
                    outline.points.iter().map(|p| (p.x * s, p.y * s)).collect();
                canvas.fill_polygon(&path, Rgb(128, 102, 230));
                canvas.stroke_polygon(&path, Rgb(77, 77, 128), 1.0);
            });
        }
        for x in [self.helipad_x1, self.helipad_x2] {
            let x = x as f32 * s;
            let flagy1 = self.helipad_y as f32 * s;
            let flagy2 = flagy1 + 50.0;
            canvas.line((x, flagy1), (x, flagy2), Rgb(255, 255, 255), 1.0);
            canvas.fill_polygon(
                &[(x, flagy2), (x, flagy2 - 10.0), (x + 25.0, flagy2 - 5.0)],
                Rgb(204, 204, 0),
            );
        }
    }
}

/// Which engines fire in a step: the main engine's power, and the side
/// engine's direction and power.
#[derive(Clone, Copy, Debug)]
struct Engines {
    main: Option<f64>,
    side: Option<(f64, f64)>,
}

impl Engines {
    const OFF: Engines = Engines {
        main: None,
        side: None,
    };
}

/// A bound of Gymnasium's spaces, which are `float32`.
fn f32_bounds(values: &[f64]) -> Vec<f64> {
    values.iter().map(|&v| f64::from(v as f32)).collect()
}

impl Env for LunarLander {
    fn id(&self) -> &str {
        if self.config.continuous {
            "LunarLanderContinuous-v3"
        } else {
            "LunarLander-v3"
        }
    }

    fn observation_space(&self) -> Space {
        let tau = 2.0 * std::f64::consts::PI;
        Space::Box {
            low: f32_bounds(&[-2.5, -2.5, -10.0, -10.0, -tau, -10.0, -0.0, -0.0]),
            high: f32_bounds(&[2.5, 2.5, 10.0, 10.0, tau, 10.0, 1.0, 1.0]),
        }
    }

    fn action_space(&self) -> Space {
        if self.config.continuous {
            Space::Box {
                low: vec![-1.0; 2],
                high: vec![1.0; 2],
            }
        } else {
            Space::Discrete { n: 4 }
        }
    }

    fn reset(&mut self, rng: &mut dyn RandomSource, obs: &mut [f64]) {
        self.build(rng);
        self.elapsed_steps = 0;
        // Gymnasium's reset ends with self.step(0) (or [0, 0]): its
        // observation is the first one, and it sets prev_shaping.
        let _ = self.physics_step(Engines::OFF, rng, obs);
    }

    fn step(
        &mut self,
        action: Action<'_>,
        rng: &mut dyn RandomSource,
        obs: &mut [f64],
    ) -> StepResult {
        let engines = self.engines(action);
        let Some((reward, terminated)) = self.physics_step(engines, rng, obs) else {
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
            truncated: self.elapsed_steps >= MAX_EPISODE_STEPS,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_outside_gymnasiums_range_is_refused() {
        for g in [0.0, 1.0, -12.0, -13.0, f64::NAN] {
            let config = LunarLanderConfig {
                gravity: g,
                ..LunarLanderConfig::default()
            };
            assert!(LunarLander::new(config).is_err(), "gravity {g}");
        }
        assert!(LunarLander::new(LunarLanderConfig {
            gravity: -11.99,
            ..LunarLanderConfig::default()
        })
        .is_ok());
    }

    #[test]
    fn heuristic_fires_the_main_engine_when_falling_below_its_hover_target() {
        // hover_todo = (0 - 0.5) * 0.5 - (-1) * 0.5 = 0.25 > 0.05.
        let low = [0.0, 0.5, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(heuristic(false, &low), HeuristicAction::Discrete(2));
        assert_eq!(
            heuristic(true, &low),
            HeuristicAction::Continuous([1.0, 0.0])
        );
        // hover_todo = (0 - 1) * 0.5 + 0.5 = 0: engines off (-1 after clipping).
        let high = [0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(heuristic(false, &high), HeuristicAction::Discrete(0));
        assert_eq!(
            heuristic(true, &high),
            HeuristicAction::Continuous([-1.0, 0.0])
        );
        // Tilted right of the target: fire the right engine (3).
        let tilted = [0.0, 1.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0];
        assert_eq!(heuristic(false, &tilted), HeuristicAction::Discrete(3));
    }

    #[test]
    fn engines_follow_gymnasiums_thresholds() {
        let env = LunarLander::new(LunarLanderConfig::continuous()).unwrap();
        let e = env.engines(Action::Continuous(&[0.0, 0.5]));
        assert!(
            e.main.is_none() && e.side.is_none(),
            "0 and 0.5 fire nothing"
        );
        let e = env.engines(Action::Continuous(&[2.0, -0.75]));
        assert_eq!(e.main, Some(1.0));
        assert_eq!(e.side, Some((-1.0, 0.75)));
        let e = env.engines(Action::Continuous(&[f32::NAN, f32::NAN]));
        assert!(
            e.main.is_none() && e.side.is_none(),
            "NaN fires nothing, as in numpy"
        );
        let discrete = LunarLander::new(LunarLanderConfig::discrete()).unwrap();
        assert_eq!(discrete.engines(Action::Discrete(3)).side, Some((1.0, 1.0)));
        assert!(discrete.engines(Action::Discrete(7)).main.is_none());
    }

    #[test]
    fn step_before_reset_does_not_panic() {
        struct Zero;
        impl RandomSource for Zero {
            fn uniform(&mut self, low: f64, _high: f64) -> f64 {
                low
            }
            fn integers(&mut self, low: i64, _high: i64) -> i64 {
                low
            }
        }
        let mut env = LunarLander::new(LunarLanderConfig::discrete()).unwrap();
        let mut obs = [1.0; 8];
        let r = env.step(Action::Discrete(0), &mut Zero, &mut obs);
        assert!(r.terminated);
        assert_eq!(obs, [0.0; 8]);
    }
}
