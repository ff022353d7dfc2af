//! Raw declarations of the C ABI in `box2d-shim/shim.cpp`.
//!
//! Everything here is unsafe to call; [`super::World`] is the safe surface.

/// `rlb2_world`: a `b2World` with its contact-event recorder.
#[repr(C)]
pub struct RawWorld {
    _private: [u8; 0],
}

/// `b2Body`.
#[repr(C)]
pub struct RawBody {
    _private: [u8; 0],
}

/// `b2Joint` (always a `b2RevoluteJoint` here).
#[repr(C)]
pub struct RawJoint {
    _private: [u8; 0],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RawContactEvent {
    pub begin: u32,
    pub reserved: u32,
    pub tag_a: u64,
    pub tag_b: u64,
}

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawFixtureDef {
    pub friction: f32,
    pub restitution: f32,
    pub density: f32,
    pub category_bits: u16,
    pub mask_bits: u16,
    pub group_index: i16,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct RawBodyState {
    pub x: f32,
    pub y: f32,
    pub angle: f32,
    pub vx: f32,
    pub vy: f32,
    pub angular_velocity: f32,
    pub awake: i32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawRevoluteDef {
    pub body_a: *mut RawBody,
    pub body_b: *mut RawBody,
    pub local_anchor_a_x: f32,
    pub local_anchor_a_y: f32,
    pub local_anchor_b_x: f32,
    pub local_anchor_b_y: f32,
    pub reference_angle: f32,
    pub enable_limit: i32,
    pub lower_angle: f32,
    pub upper_angle: f32,
    pub enable_motor: i32,
    pub motor_speed: f32,
    pub max_motor_torque: f32,
    pub collide_connected: i32,
}

extern "C" {
    pub fn rlb2_world_new(gx: f32, gy: f32) -> *mut RawWorld;
    pub fn rlb2_world_free(w: *mut RawWorld);
    pub fn rlb2_world_set_listener(w: *mut RawWorld, enabled: i32);
    pub fn rlb2_world_step(
        w: *mut RawWorld,
        dt: f32,
        velocity_iterations: i32,
        position_iterations: i32,
    );
    pub fn rlb2_world_event_count(w: *const RawWorld) -> usize;
    pub fn rlb2_world_events(w: *const RawWorld) -> *const RawContactEvent;
    pub fn rlb2_world_clear_events(w: *mut RawWorld);
    pub fn rlb2_world_ray_cast(
        w: *const RawWorld,
        x1: f32,
        y1: f32,
        x2: f32,
        y2: f32,
        category_mask: u16,
    ) -> f32;

    pub fn rlb2_body_create(
        w: *mut RawWorld,
        kind: i32,
        x: f32,
        y: f32,
        angle: f32,
        tag: u64,
    ) -> *mut RawBody;
    pub fn rlb2_body_destroy(w: *mut RawWorld, b: *mut RawBody);
    pub fn rlb2_body_add_polygon(
        b: *mut RawBody,
        xy: *const f32,
        count: i32,
        def: *const RawFixtureDef,
    );
    pub fn rlb2_body_add_box(b: *mut RawBody, hx: f32, hy: f32, def: *const RawFixtureDef);
    pub fn rlb2_body_add_edge(
        b: *mut RawBody,
        x1: f32,
        y1: f32,
        x2: f32,
        y2: f32,
        def: *const RawFixtureDef,
    );
    pub fn rlb2_body_add_circle(
        b: *mut RawBody,
        radius: f32,
        px: f32,
        py: f32,
        def: *const RawFixtureDef,
    );
    pub fn rlb2_body_apply_force_to_center(b: *mut RawBody, fx: f32, fy: f32, wake: i32);
    pub fn rlb2_body_apply_torque(b: *mut RawBody, torque: f32, wake: i32);
    pub fn rlb2_body_apply_linear_impulse(
        b: *mut RawBody,
        ix: f32,
        iy: f32,
        px: f32,
        py: f32,
        wake: i32,
    );
    pub fn rlb2_body_state(b: *const RawBody, out: *mut RawBodyState);
    pub fn rlb2_body_fixture_count(b: *const RawBody) -> i32;
    pub fn rlb2_body_fixture_outline(
        b: *const RawBody,
        index: i32,
        xy: *mut f32,
        capacity: i32,
        radius: *mut f32,
    ) -> i32;

    pub fn rlb2_revolute_create(w: *mut RawWorld, def: *const RawRevoluteDef) -> *mut RawJoint;
    pub fn rlb2_revolute_set_motor_speed(j: *mut RawJoint, speed: f32);
    pub fn rlb2_revolute_set_max_motor_torque(j: *mut RawJoint, torque: f32);
    pub fn rlb2_revolute_angle(j: *const RawJoint) -> f32;
    pub fn rlb2_revolute_speed(j: *const RawJoint) -> f32;
}

/// `b2_maxPolygonVertices` in Box2D 2.3's `b2Settings.h`.
pub const MAX_POLYGON_VERTICES: usize = 8;
