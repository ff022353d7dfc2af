//! A safe wrapper over Box2D 2.3, the physics engine of Gymnasium's Box2D
//! environments.
//!
//! The engine is the C++ Box2D 2.3 tree that Gymnasium's `box2d` wheel is
//! built from (see `build.rs`), reached through our C shim
//! (`box2d-shim/shim.cpp`). Only what the environments use is exposed, with
//! pybox2d's semantics where they differ from raw Box2D (see
//! [`World::pybox2d_reference_angle`]).
//!
//! Bodies and joints are named by [`BodyId`] and [`JointId`], generational
//! indices into the world that made them: a handle of a destroyed body (or
//! of another world) is ignored by commands and reads as
//! [`BodyState::default`], so no handle can reach freed memory.
//!
//! ```
//! use rlcore_harness::box2d::{BodyDef, BodyKind, FixtureDef, Shape, Vec2, World};
//!
//! let mut world = World::new(Vec2::new(0.0, -10.0));
//! let ground = world.create_body(&BodyDef::new(BodyKind::Static, Vec2::new(0.0, 0.0), 0.0));
//! world.add_fixture(ground, &Shape::Edge(Vec2::new(-10.0, 0.0), Vec2::new(10.0, 0.0)), &FixtureDef::default());
//! let ball = world.create_body(&BodyDef::new(BodyKind::Dynamic, Vec2::new(0.0, 2.0), 0.0));
//! world.add_fixture(ball, &Shape::Circle { radius: 0.5, center: Vec2::new(0.0, 0.0) },
//!                   &FixtureDef { density: 1.0, ..FixtureDef::default() });
//! for _ in 0..50 {
//!     world.step(1.0 / 50.0, 6, 2);
//! }
//! assert!(world.body_state(ball).position.y < 2.0);
//! ```

mod sys;

use std::ptr::NonNull;

pub use sys::MAX_POLYGON_VERTICES;

/// A 2-vector in Box2D's `float32`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec2 {
    /// x.
    pub x: f32,
    /// y.
    pub y: f32,
}

impl Vec2 {
    /// `(x, y)`.
    pub const fn new(x: f32, y: f32) -> Vec2 {
        Vec2 { x, y }
    }

    /// Rounds a Python-side (`f64`) pair to `float32`, as pybox2d does when
    /// it receives a tuple.
    pub fn from_f64(x: f64, y: f64) -> Vec2 {
        Vec2 {
            x: x as f32,
            y: y as f32,
        }
    }
}

/// `b2BodyType`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// Zero mass, does not move.
    Static = 0,
    /// Moves by its velocity only.
    Kinematic = 1,
    /// Moved by forces and contacts.
    Dynamic = 2,
}

/// What a body starts with (`b2BodyDef`; Box2D's defaults for the rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyDef {
    /// Static, kinematic or dynamic.
    pub kind: BodyKind,
    /// World position of the body's origin.
    pub position: Vec2,
    /// Angle in radians.
    pub angle: f32,
}

impl BodyDef {
    /// A body of `kind` at `position`, turned by `angle`.
    pub const fn new(kind: BodyKind, position: Vec2, angle: f32) -> BodyDef {
        BodyDef {
            kind,
            position,
            angle,
        }
    }
}

/// A collision shape, given in the body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape<'a> {
    /// A convex polygon through `b2PolygonShape::Set` (which computes the
    /// hull and may reorder the points), as pybox2d's `vertices` setter.
    /// At most [`MAX_POLYGON_VERTICES`] points are used.
    Polygon(&'a [Vec2]),
    /// `b2PolygonShape::SetAsBox(half_width, half_height)`.
    Box {
        /// Half the width.
        half_width: f32,
        /// Half the height.
        half_height: f32,
    },
    /// A segment, `b2EdgeShape::Set(a, b)` (no ghost vertices).
    Edge(Vec2, Vec2),
    /// A circle.
    Circle {
        /// Radius.
        radius: f32,
        /// Centre in the body's frame.
        center: Vec2,
    },
}

/// `b2FixtureDef` without its shape. [`Default`] is Box2D's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixtureDef {
    /// Coulomb friction coefficient.
    pub friction: f32,
    /// Bounciness.
    pub restitution: f32,
    /// Mass per area.
    pub density: f32,
    /// Collision category bits.
    pub category_bits: u16,
    /// Categories this fixture collides with.
    pub mask_bits: u16,
    /// Collision group.
    pub group_index: i16,
}

impl Default for FixtureDef {
    fn default() -> FixtureDef {
        FixtureDef {
            friction: 0.2,
            restitution: 0.0,
            density: 0.0,
            category_bits: 0x0001,
            mask_bits: 0xFFFF,
            group_index: 0,
        }
    }
}

impl FixtureDef {
    fn raw(&self) -> sys::RawFixtureDef {
        sys::RawFixtureDef {
            friction: self.friction,
            restitution: self.restitution,
            density: self.density,
            category_bits: self.category_bits,
            mask_bits: self.mask_bits,
            group_index: self.group_index,
        }
    }
}

/// `b2RevoluteJointDef`. [`Default`] is Box2D's defaults (with no bodies
/// set, [`World::create_revolute_joint`] refuses it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RevoluteJointDef {
    /// First body.
    pub body_a: BodyId,
    /// Second body.
    pub body_b: BodyId,
    /// Anchor in `body_a`'s frame.
    pub local_anchor_a: Vec2,
    /// Anchor in `body_b`'s frame.
    pub local_anchor_b: Vec2,
    /// `angle_b - angle_a` at which the joint angle is zero. Raw Box2D
    /// defaults to 0; pybox2d sets it from the bodies, see
    /// [`World::pybox2d_reference_angle`].
    pub reference_angle: f32,
    /// Whether the angle is limited to `[lower_angle, upper_angle]`.
    pub enable_limit: bool,
    /// Lower limit (radians).
    pub lower_angle: f32,
    /// Upper limit (radians).
    pub upper_angle: f32,
    /// Whether the motor runs.
    pub enable_motor: bool,
    /// Motor speed (radians per second).
    pub motor_speed: f32,
    /// Largest torque the motor applies.
    pub max_motor_torque: f32,
    /// Whether the two bodies collide with each other.
    pub collide_connected: bool,
}

impl Default for RevoluteJointDef {
    fn default() -> RevoluteJointDef {
        RevoluteJointDef {
            body_a: BodyId::NONE,
            body_b: BodyId::NONE,
            local_anchor_a: Vec2::default(),
            local_anchor_b: Vec2::default(),
            reference_angle: 0.0,
            enable_limit: false,
            lower_angle: 0.0,
            upper_angle: 0.0,
            enable_motor: false,
            motor_speed: 0.0,
            max_motor_torque: 0.0,
            collide_connected: false,
        }
    }
}

/// A body of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BodyId {
    index: u32,
    generation: u32,
}

impl BodyId {
    /// A handle that names no body.
    pub const NONE: BodyId = BodyId {
        index: u32::MAX,
        generation: 0,
    };

    fn tag(self) -> u64 {
        u64::from(self.index) | (u64::from(self.generation) << 32)
    }

    fn from_tag(tag: u64) -> BodyId {
        BodyId {
            index: tag as u32,
            generation: (tag >> 32) as u32,
        }
    }
}

/// A revolute joint of a [`World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct JointId {
    index: u32,
    generation: u32,
}

/// Where a body is and how it moves, as Box2D stores it (`float32`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyState {
    /// Position of the body's origin.
    pub position: Vec2,
    /// Angle (radians).
    pub angle: f32,
    /// Velocity of the centre of mass.
    pub linear_velocity: Vec2,
    /// Angular velocity (radians per second).
    pub angular_velocity: f32,
    /// `b2Body::IsAwake`.
    pub awake: bool,
}

/// A contact that began or ended, in the order Box2D reported it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContactEvent {
    /// `BeginContact` (true) or `EndContact` (false).
    pub begin: bool,
    /// The body of the contact's fixture A.
    pub body_a: BodyId,
    /// The body of the contact's fixture B.
    pub body_b: BodyId,
}

impl ContactEvent {
    /// Whether `body` is one of the two bodies.
    pub fn involves(&self, body: BodyId) -> bool {
        self.body_a == body || self.body_b == body
    }
}

/// The outline of one fixture in world coordinates, for drawing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outline<'a> {
    /// A polygon's vertices, an edge's two ends, or a circle's centre.
    pub points: &'a [Vec2],
    /// A circle's radius; 0 for other shapes.
    pub radius: f32,
}

struct Slot<T> {
    generation: u32,
    item: Option<T>,
}

struct JointEntry {
    raw: NonNull<sys::RawJoint>,
    body_a: BodyId,
    body_b: BodyId,
}

/// A Box2D world (`b2World`) and the bodies and joints in it.
///
/// The contact listener is off when the world is made; while it is on
/// ([`World::set_contact_listener`]), every `BeginContact` and `EndContact`
/// is kept, in order, until [`World::take_contact_events`] collects it.
///
/// Not `Send`: Box2D 2.3 counts GJK and TOI calls in unsynchronised global
/// variables, so two worlds may not step on two threads at once.
pub struct World {
    raw: NonNull<sys::RawWorld>,
    bodies: Vec<Slot<NonNull<sys::RawBody>>>,
    free_bodies: Vec<u32>,
    joints: Vec<Slot<JointEntry>>,
    free_joints: Vec<u32>,
}

impl World {
    /// An empty world with gravity `gravity` (sleeping allowed, as
    /// pybox2d's `b2World(gravity, doSleep=True)`).
    ///
    /// Stops the process if the C++ allocation fails, as Rust's own
    /// allocations do.
    pub fn new(gravity: Vec2) -> World {
        // Safety: rlb2_world_new has no preconditions; it returns null only
        // when `new (std::nothrow)` fails, handled below.
        let raw = unsafe { sys::rlb2_world_new(gravity.x, gravity.y) };
        let Some(raw) = NonNull::new(raw) else {
            std::alloc::handle_alloc_error(std::alloc::Layout::new::<[u8; 1024]>());
        };
        World {
            raw,
            bodies: Vec::new(),
            free_bodies: Vec::new(),
            joints: Vec::new(),
            free_joints: Vec::new(),
        }
    }

    fn body_ptr(&self, id: BodyId) -> Option<NonNull<sys::RawBody>> {
        let slot = self.bodies.get(id.index as usize)?;
        if slot.generation != id.generation {
            return None;
        }
        slot.item
    }

    fn joint_ptr(&self, id: JointId) -> Option<NonNull<sys::RawJoint>> {
        let slot = self.joints.get(id.index as usize)?;
        if slot.generation != id.generation {
            return None;
        }
        slot.item.as_ref().map(|j| j.raw)
    }

    /// Turns the contact listener on or off (`world.contactListener = ...`
    /// or `None` in pybox2d). Events kept so far stay until taken.
    pub fn set_contact_listener(&mut self, enabled: bool) {
        // Safety: self.raw is a live world owned by self.
        unsafe { sys::rlb2_world_set_listener(self.raw.as_ptr(), i32::from(enabled)) }
    }

    /// Appends the contact events kept since the last call to `out`, in the
    /// order Box2D reported them, and forgets them.
    pub fn take_contact_events(&mut self, out: &mut Vec<ContactEvent>) {
        // Safety: self.raw is live; the shim returns the vector's length and
        // its data pointer, valid until the vector changes, which nothing
        // does before clear below.
        unsafe {
            let n = sys::rlb2_world_event_count(self.raw.as_ptr());
            if n > 0 {
                let events =
                    std::slice::from_raw_parts(sys::rlb2_world_events(self.raw.as_ptr()), n);
                out.extend(events.iter().map(|e| ContactEvent {
                    begin: e.begin != 0,
                    body_a: BodyId::from_tag(e.tag_a),
                    body_b: BodyId::from_tag(e.tag_b),
                }));
            }
            sys::rlb2_world_clear_events(self.raw.as_ptr());
        }
    }

    /// `b2World::Step`.
    pub fn step(&mut self, dt: f32, velocity_iterations: i32, position_iterations: i32) {
        // Safety: self.raw is live; Step calls back only into the shim's own
        // listener, which does not re-enter the world.
        unsafe {
            sys::rlb2_world_step(
                self.raw.as_ptr(),
                dt,
                velocity_iterations,
                position_iterations,
            )
        }
    }

    /// Creates a body without fixtures.
    pub fn create_body(&mut self, def: &BodyDef) -> BodyId {
        let index = match self.free_bodies.pop() {
            Some(index) => index,
            None => {
                self.bodies.push(Slot {
                    generation: 0,
                    item: None,
                });
                (self.bodies.len() - 1) as u32
            }
        };
        let generation = self.bodies[index as usize].generation;
        let id = BodyId { index, generation };
        // Safety: self.raw is live and not stepping (we hold &mut self).
        let raw = unsafe {
            sys::rlb2_body_create(
                self.raw.as_ptr(),
                def.kind as i32,
                def.position.x,
                def.position.y,
                def.angle,
                id.tag(),
            )
        };
        let Some(raw) = NonNull::new(raw) else {
            std::alloc::handle_alloc_error(std::alloc::Layout::new::<[u8; 256]>());
        };
        self.bodies[index as usize].item = Some(raw);
        id
    }

    /// `b2World::DestroyBody`: destroys the body, its fixtures and its
    /// joints (their [`JointId`]s go stale). Emits `EndContact` for its
    /// touching contacts if the listener is on, as Box2D does.
    pub fn destroy_body(&mut self, id: BodyId) {
        let Some(raw) = self.body_ptr(id) else {
            return;
        };
        // Safety: raw is a live body of this world (checked by generation).
        unsafe { sys::rlb2_body_destroy(self.raw.as_ptr(), raw.as_ptr()) };
        let slot = &mut self.bodies[id.index as usize];
        slot.item = None;
        slot.generation = slot.generation.wrapping_add(1);
        self.free_bodies.push(id.index);
        for (index, slot) in self.joints.iter_mut().enumerate() {
            if slot
                .item
                .as_ref()
                .is_some_and(|j| j.body_a == id || j.body_b == id)
            {
                slot.item = None;
                slot.generation = slot.generation.wrapping_add(1);
                self.free_joints.push(index as u32);
            }
        }
    }

    /// Adds a fixture to `body` (`b2Body::CreateFixture`, which updates the
    /// body's mass when the density is positive).
    pub fn add_fixture(&mut self, body: BodyId, shape: &Shape<'_>, def: &FixtureDef) {
        let Some(raw) = self.body_ptr(body) else {
            return;
        };
        let fd = def.raw();
        let b = raw.as_ptr();
        // Safety: b is a live body of this world; fd lives across the call;
        // the polygon buffer holds `count` points and the shim reads no more
        // than b2_maxPolygonVertices of them.
        unsafe {
            match *shape {
                Shape::Polygon(points) => {
                    let count = points.len().min(MAX_POLYGON_VERTICES);
                    let mut xy = [0.0f32; 2 * MAX_POLYGON_VERTICES];
                    for (i, p) in points.iter().take(count).enumerate() {
                        xy[2 * i] = p.x;
                        xy[2 * i + 1] = p.y;
                    }
                    sys::rlb2_body_add_polygon(b, xy.as_ptr(), count as i32, &fd);
                }
                Shape::Box {
                    half_width,
                    half_height,
                } => sys::rlb2_body_add_box(b, half_width, half_height, &fd),
                Shape::Edge(p, q) => sys::rlb2_body_add_edge(b, p.x, p.y, q.x, q.y, &fd),
                Shape::Circle { radius, center } => {
                    sys::rlb2_body_add_circle(b, radius, center.x, center.y, &fd)
                }
            }
        }
    }

    /// The joint's reference angle as pybox2d's `revoluteJointDef(bodyA=,
    /// bodyB=)` sets it when none is given: `bodyB.angle - bodyA.angle`,
    /// computed in Python floats and rounded to `float32`.
    pub fn pybox2d_reference_angle(&self, body_a: BodyId, body_b: BodyId) -> f32 {
        let a = f64::from(self.body_state(body_a).angle);
        let b = f64::from(self.body_state(body_b).angle);
        (b - a) as f32
    }

    /// Creates a revolute joint; `None` if either body is not alive.
    pub fn create_revolute_joint(&mut self, def: &RevoluteJointDef) -> Option<JointId> {
        let a = self.body_ptr(def.body_a)?;
        let b = self.body_ptr(def.body_b)?;
        let raw_def = sys::RawRevoluteDef {
            body_a: a.as_ptr(),
            body_b: b.as_ptr(),
            local_anchor_a_x: def.local_anchor_a.x,
            local_anchor_a_y: def.local_anchor_a.y,
            local_anchor_b_x: def.local_anchor_b.x,
            local_anchor_b_y: def.local_anchor_b.y,
            reference_angle: def.reference_angle,
            enable_limit: i32::from(def.enable_limit),
            lower_angle: def.lower_angle,
            upper_angle: def.upper_angle,
            enable_motor: i32::from(def.enable_motor),
            motor_speed: def.motor_speed,
            max_motor_torque: def.max_motor_torque,
            collide_connected: i32::from(def.collide_connected),
        };
        // Safety: both bodies are live bodies of this world; raw_def lives
        // across the call.
        let raw = unsafe { sys::rlb2_revolute_create(self.raw.as_ptr(), &raw_def) };
        let raw = NonNull::new(raw)?;
        let index = match self.free_joints.pop() {
            Some(index) => index,
            None => {
                self.joints.push(Slot {
                    generation: 0,
                    item: None,
                });
                (self.joints.len() - 1) as u32
            }
        };
        let slot = &mut self.joints[index as usize];
        slot.item = Some(JointEntry {
            raw,
            body_a: def.body_a,
            body_b: def.body_b,
        });
        Some(JointId {
            index,
            generation: slot.generation,
        })
    }

    /// Where `body` is and how it moves.
    pub fn body_state(&self, body: BodyId) -> BodyState {
        let Some(raw) = self.body_ptr(body) else {
            return BodyState::default();
        };
        let mut s = sys::RawBodyState::default();
        // Safety: raw is a live body; s is a valid place to write.
        unsafe { sys::rlb2_body_state(raw.as_ptr(), &mut s) };
        BodyState {
            position: Vec2::new(s.x, s.y),
            angle: s.angle,
            linear_velocity: Vec2::new(s.vx, s.vy),
            angular_velocity: s.angular_velocity,
            awake: s.awake != 0,
        }
    }

    /// `b2Body::ApplyForceToCenter`.
    pub fn apply_force_to_center(&mut self, body: BodyId, force: Vec2, wake: bool) {
        if let Some(raw) = self.body_ptr(body) {
            // Safety: raw is a live body of this world.
            unsafe {
                sys::rlb2_body_apply_force_to_center(
                    raw.as_ptr(),
                    force.x,
                    force.y,
                    i32::from(wake),
                )
            }
        }
    }

    /// `b2Body::ApplyTorque`.
    pub fn apply_torque(&mut self, body: BodyId, torque: f32, wake: bool) {
        if let Some(raw) = self.body_ptr(body) {
            // Safety: raw is a live body of this world.
            unsafe { sys::rlb2_body_apply_torque(raw.as_ptr(), torque, i32::from(wake)) }
        }
    }

    /// `b2Body::ApplyLinearImpulse` at world point `point`.
    pub fn apply_linear_impulse(&mut self, body: BodyId, impulse: Vec2, point: Vec2, wake: bool) {
        if let Some(raw) = self.body_ptr(body) {
            // Safety: raw is a live body of this world.
            unsafe {
                sys::rlb2_body_apply_linear_impulse(
                    raw.as_ptr(),
                    impulse.x,
                    impulse.y,
                    point.x,
                    point.y,
                    i32::from(wake),
                )
            }
        }
    }

    /// `b2RevoluteJoint::SetMotorSpeed` (wakes both bodies).
    pub fn set_motor_speed(&mut self, joint: JointId, speed: f32) {
        if let Some(raw) = self.joint_ptr(joint) {
            // Safety: raw is a live revolute joint of this world.
            unsafe { sys::rlb2_revolute_set_motor_speed(raw.as_ptr(), speed) }
        }
    }

    /// `b2RevoluteJoint::SetMaxMotorTorque` (wakes both bodies).
    pub fn set_max_motor_torque(&mut self, joint: JointId, torque: f32) {
        if let Some(raw) = self.joint_ptr(joint) {
            // Safety: raw is a live revolute joint of this world.
            unsafe { sys::rlb2_revolute_set_max_motor_torque(raw.as_ptr(), torque) }
        }
    }

    /// `b2RevoluteJoint::GetJointAngle`; 0 for a stale handle.
    pub fn joint_angle(&self, joint: JointId) -> f32 {
        match self.joint_ptr(joint) {
            // Safety: raw is a live revolute joint of this world.
            Some(raw) => unsafe { sys::rlb2_revolute_angle(raw.as_ptr()) },
            None => 0.0,
        }
    }

    /// `b2RevoluteJoint::GetJointSpeed`; 0 for a stale handle.
    pub fn joint_speed(&self, joint: JointId) -> f32 {
        match self.joint_ptr(joint) {
            // Safety: raw is a live revolute joint of this world.
            Some(raw) => unsafe { sys::rlb2_revolute_speed(raw.as_ptr()) },
            None => 0.0,
        }
    }

    /// `b2World::RayCast` from `p1` to `p2` with a callback that skips
    /// fixtures whose category shares no bit with `category_mask` and
    /// clips the ray at every other hit: the fraction of the closest hit,
    /// or 1 when there is none (BipedalWalker's `LidarCallback`).
    pub fn ray_cast(&self, p1: Vec2, p2: Vec2, category_mask: u16) -> f32 {
        // Safety: self.raw is live; the callback lives on the shim's stack
        // for the duration of the call.
        unsafe {
            sys::rlb2_world_ray_cast(self.raw.as_ptr(), p1.x, p1.y, p2.x, p2.y, category_mask)
        }
    }

    /// Calls `f` with the world-space outline of each fixture of `body`, in
    /// Box2D's fixture-list order (the newest fixture first).
    pub fn for_each_outline(&self, body: BodyId, mut f: impl FnMut(Outline<'_>)) {
        let Some(raw) = self.body_ptr(body) else {
            return;
        };
        // Safety: raw is a live body; the buffer holds
        // MAX_POLYGON_VERTICES points, the capacity passed.
        unsafe {
            let count = sys::rlb2_body_fixture_count(raw.as_ptr());
            for index in 0..count {
                let mut xy = [0.0f32; 2 * MAX_POLYGON_VERTICES];
                let mut radius = 0.0f32;
                let n = sys::rlb2_body_fixture_outline(
                    raw.as_ptr(),
                    index,
                    xy.as_mut_ptr(),
                    MAX_POLYGON_VERTICES as i32,
                    &mut radius,
                );
                let n = (n.max(0) as usize).min(MAX_POLYGON_VERTICES);
                let mut points = [Vec2::default(); MAX_POLYGON_VERTICES];
                for (i, p) in points.iter_mut().take(n).enumerate() {
                    *p = Vec2::new(xy[2 * i], xy[2 * i + 1]);
                }
                f(Outline {
                    points: &points[..n],
                    radius,
                });
            }
        }
    }
}

impl Drop for World {
    fn drop(&mut self) {
        // Safety: self.raw came from rlb2_world_new and is freed only here;
        // deleting the b2World frees its bodies and joints, whose handles
        // die with self.
        unsafe { sys::rlb2_world_free(self.raw.as_ptr()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_falls_onto_the_ground_and_reports_contact() {
        let mut world = World::new(Vec2::new(0.0, -10.0));
        world.set_contact_listener(true);
        let ground = world.create_body(&BodyDef::new(BodyKind::Static, Vec2::new(0.0, 0.0), 0.0));
        world.add_fixture(
            ground,
            &Shape::Edge(Vec2::new(-5.0, 0.0), Vec2::new(5.0, 0.0)),
            &FixtureDef::default(),
        );
        let body = world.create_body(&BodyDef::new(BodyKind::Dynamic, Vec2::new(0.0, 1.0), 0.0));
        world.add_fixture(
            body,
            &Shape::Box {
                half_width: 0.5,
                half_height: 0.25,
            },
            &FixtureDef {
                density: 1.0,
                ..FixtureDef::default()
            },
        );
        let mut events = Vec::new();
        for _ in 0..100 {
            world.step(1.0 / 50.0, 8, 3);
            world.take_contact_events(&mut events);
        }
        let s = world.body_state(body);
        assert!(
            (s.position.y - 0.25).abs() < 0.02,
            "rests on the ground: {s:?}"
        );
        assert!(events
            .iter()
            .any(|e| e.begin && e.involves(body) && e.involves(ground)));
        // The ray from above hits the box's top face at y = 0.5.
        let f = world.ray_cast(Vec2::new(0.0, 2.0), Vec2::new(0.0, -1.0), 0xFFFF);
        assert!((f - 0.5).abs() < 0.01, "fraction {f}");
        // Masked out: the ray passes through everything.
        assert_eq!(
            world.ray_cast(Vec2::new(0.0, 2.0), Vec2::new(0.0, -1.0), 0x0100),
            1.0
        );
    }

    #[test]
    fn stale_handles_are_ignored() {
        let mut world = World::new(Vec2::new(0.0, -10.0));
        let a = world.create_body(&BodyDef::new(BodyKind::Dynamic, Vec2::new(1.0, 2.0), 0.5));
        let b = world.create_body(&BodyDef::new(BodyKind::Dynamic, Vec2::new(1.0, 2.0), 0.0));
        let joint = world
            .create_revolute_joint(&RevoluteJointDef {
                body_a: a,
                body_b: b,
                ..RevoluteJointDef::default()
            })
            .expect("both bodies are alive");
        assert_eq!(world.body_state(a).position, Vec2::new(1.0, 2.0));
        assert_eq!(world.pybox2d_reference_angle(a, b), -0.5);
        world.destroy_body(a);
        assert_eq!(world.body_state(a), BodyState::default());
        // The joint went with the body.
        assert_eq!(world.joint_angle(joint), 0.0);
        world.set_motor_speed(joint, 1.0);
        // A new body reuses the slot under a new generation.
        let c = world.create_body(&BodyDef::new(BodyKind::Dynamic, Vec2::new(3.0, 0.0), 0.0));
        assert_ne!(a, c);
        assert_eq!(world.body_state(a), BodyState::default());
        assert_eq!(world.body_state(c).position.x, 3.0);
        assert!(world
            .create_revolute_joint(&RevoluteJointDef {
                body_a: a,
                body_b: c,
                ..RevoluteJointDef::default()
            })
            .is_none());
    }
}
