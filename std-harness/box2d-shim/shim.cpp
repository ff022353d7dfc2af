// A thin C ABI over Box2D 2.3, for the Rust wrapper in src/box2d/.
//
// Only what Gymnasium's Box2D environments use through pybox2d is exposed,
// and each call does what the pybox2d call it stands for does, so that the
// physics is Gymnasium's bit for bit:
// - shapes go through b2PolygonShape::Set / SetAsBox and b2EdgeShape::Set,
//   as pybox2d's `vertices` and `box` setters do;
// - contact begin and end events are recorded in callback order (pybox2d
//   delivers them to Python in that order, inside b2World::Step);
// - the lidar ray cast keeps the last fraction reported by a fixture whose
//   category matches and clips the ray there, as BipedalWalker's
//   LidarCallback does.
//
// No function here throws: Box2D is built without USE_EXCEPTIONS, and the
// event buffer is a std::vector whose growth failing would end the process.

#include <Box2D/Box2D.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

extern "C" {

struct rlb2_contact_event {
    // 1 for BeginContact, 0 for EndContact.
    uint32_t begin;
    uint32_t reserved;
    // The tags that the Rust side gave the two bodies.
    uint64_t tag_a;
    uint64_t tag_b;
};

struct rlb2_fixture_def {
    float friction;
    float restitution;
    float density;
    uint16_t category_bits;
    uint16_t mask_bits;
    int16_t group_index;
};

struct rlb2_body_state {
    float x;
    float y;
    float angle;
    float vx;
    float vy;
    float angular_velocity;
    int32_t awake;
};

struct rlb2_revolute_def {
    b2Body* body_a;
    b2Body* body_b;
    float local_anchor_a_x;
    float local_anchor_a_y;
    float local_anchor_b_x;
    float local_anchor_b_y;
    float reference_angle;
    int32_t enable_limit;
    float lower_angle;
    float upper_angle;
    int32_t enable_motor;
    float motor_speed;
    float max_motor_torque;
    int32_t collide_connected;
};

}  // extern "C"

namespace {

uint64_t tag_of(const b2Fixture* fixture) {
    return static_cast<uint64_t>(
        reinterpret_cast<uintptr_t>(fixture->GetBody()->GetUserData()));
}

// Records BeginContact and EndContact in the order Box2D calls them.
class EventRecorder : public b2ContactListener {
public:
    std::vector<rlb2_contact_event> events;

    void BeginContact(b2Contact* contact) override { push(1, contact); }
    void EndContact(b2Contact* contact) override { push(0, contact); }

private:
    void push(uint32_t begin, b2Contact* contact) {
        rlb2_contact_event e;
        e.begin = begin;
        e.reserved = 0;
        e.tag_a = tag_of(contact->GetFixtureA());
        e.tag_b = tag_of(contact->GetFixtureB());
        events.push_back(e);
    }
};

// BipedalWalker's LidarCallback: ignore fixtures outside `mask`, otherwise
// keep the fraction and clip the ray to it.
class Lidar : public b2RayCastCallback {
public:
    explicit Lidar(uint16_t mask) : fraction(1.0f), mask_(mask) {}
    float32 fraction;

    float32 ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&,
                          float32 f) override {
        if ((fixture->GetFilterData().categoryBits & mask_) == 0) {
            return -1.0f;
        }
        fraction = f;
        return f;
    }

private:
    uint16_t mask_;
};

void apply(b2FixtureDef* fd, const rlb2_fixture_def* def) {
    fd->friction = def->friction;
    fd->restitution = def->restitution;
    fd->density = def->density;
    fd->filter.categoryBits = def->category_bits;
    fd->filter.maskBits = def->mask_bits;
    fd->filter.groupIndex = def->group_index;
}

}  // namespace

struct rlb2_world {
    explicit rlb2_world(const b2Vec2& gravity) : world(gravity) {}
    b2World world;
    EventRecorder recorder;
};

extern "C" {

rlb2_world* rlb2_world_new(float gx, float gy) noexcept {
    return new (std::nothrow) rlb2_world(b2Vec2(gx, gy));
}

void rlb2_world_free(rlb2_world* w) noexcept { delete w; }

void rlb2_world_set_listener(rlb2_world* w, int32_t enabled) noexcept {
    w->world.SetContactListener(enabled ? &w->recorder : nullptr);
}

void rlb2_world_step(rlb2_world* w, float dt, int32_t velocity_iterations,
                     int32_t position_iterations) noexcept {
    w->world.Step(dt, velocity_iterations, position_iterations);
}

size_t rlb2_world_event_count(const rlb2_world* w) noexcept {
    return w->recorder.events.size();
}

const rlb2_contact_event* rlb2_world_events(const rlb2_world* w) noexcept {
    return w->recorder.events.data();
}

void rlb2_world_clear_events(rlb2_world* w) noexcept { w->recorder.events.clear(); }

float rlb2_world_ray_cast(const rlb2_world* w, float x1, float y1, float x2, float y2,
                          uint16_t category_mask) noexcept {
    Lidar lidar(category_mask);
    w->world.RayCast(&lidar, b2Vec2(x1, y1), b2Vec2(x2, y2));
    return lidar.fraction;
}

// type: 0 static, 1 kinematic, 2 dynamic (b2BodyType's values).
b2Body* rlb2_body_create(rlb2_world* w, int32_t type, float x, float y, float angle,
                         uint64_t tag) noexcept {
    b2BodyDef def;
    def.type = static_cast<b2BodyType>(type);
    def.position.Set(x, y);
    def.angle = angle;
    def.userData = reinterpret_cast<void*>(static_cast<uintptr_t>(tag));
    return w->world.CreateBody(&def);
}

void rlb2_body_destroy(rlb2_world* w, b2Body* b) noexcept { w->world.DestroyBody(b); }

void rlb2_body_add_polygon(b2Body* b, const float* xy, int32_t count,
                           const rlb2_fixture_def* def) noexcept {
    b2Vec2 vertices[b2_maxPolygonVertices];
    int32 n = count < b2_maxPolygonVertices ? count : b2_maxPolygonVertices;
    for (int32 i = 0; i < n; ++i) {
        vertices[i].Set(xy[2 * i], xy[2 * i + 1]);
    }
    b2PolygonShape shape;
    shape.Set(vertices, n);
    b2FixtureDef fd;
    apply(&fd, def);
    fd.shape = &shape;
    b->CreateFixture(&fd);
}

void rlb2_body_add_box(b2Body* b, float hx, float hy, const rlb2_fixture_def* def) noexcept {
    b2PolygonShape shape;
    shape.SetAsBox(hx, hy);
    b2FixtureDef fd;
    apply(&fd, def);
    fd.shape = &shape;
    b->CreateFixture(&fd);
}

void rlb2_body_add_edge(b2Body* b, float x1, float y1, float x2, float y2,
                        const rlb2_fixture_def* def) noexcept {
    b2EdgeShape shape;
    shape.Set(b2Vec2(x1, y1), b2Vec2(x2, y2));
    b2FixtureDef fd;
    apply(&fd, def);
    fd.shape = &shape;
    b->CreateFixture(&fd);
}

void rlb2_body_add_circle(b2Body* b, float radius, float px, float py,
                          const rlb2_fixture_def* def) noexcept {
    b2CircleShape shape;
    shape.m_radius = radius;
    shape.m_p.Set(px, py);
    b2FixtureDef fd;
    apply(&fd, def);
    fd.shape = &shape;
    b->CreateFixture(&fd);
}

void rlb2_body_apply_force_to_center(b2Body* b, float fx, float fy, int32_t wake) noexcept {
    b->ApplyForceToCenter(b2Vec2(fx, fy), wake != 0);
}

void rlb2_body_apply_torque(b2Body* b, float torque, int32_t wake) noexcept {
    b->ApplyTorque(torque, wake != 0);
}

void rlb2_body_apply_linear_impulse(b2Body* b, float ix, float iy, float px, float py,
                                    int32_t wake) noexcept {
    b->ApplyLinearImpulse(b2Vec2(ix, iy), b2Vec2(px, py), wake != 0);
}

void rlb2_body_state(const b2Body* b, rlb2_body_state* out) noexcept {
    const b2Vec2& p = b->GetPosition();
    const b2Vec2& v = b->GetLinearVelocity();
    out->x = p.x;
    out->y = p.y;
    out->angle = b->GetAngle();
    out->vx = v.x;
    out->vy = v.y;
    out->angular_velocity = b->GetAngularVelocity();
    out->awake = b->IsAwake() ? 1 : 0;
}

int32_t rlb2_body_fixture_count(const b2Body* b) noexcept {
    int32_t n = 0;
    for (const b2Fixture* f = b->GetFixtureList(); f != nullptr; f = f->GetNext()) {
        ++n;
    }
    return n;
}

// The outline of fixture `index` (in Box2D's list order) in world
// coordinates, for drawing: writes up to `capacity` points into `xy` and
// returns how many the shape has (0 past the end). A circle gives its
// centre, with its radius in `*radius`; other shapes set `*radius` to 0.
int32_t rlb2_body_fixture_outline(const b2Body* b, int32_t index, float* xy, int32_t capacity,
                                  float* radius) noexcept {
    const b2Fixture* f = b->GetFixtureList();
    for (int32_t i = 0; f != nullptr && i < index; ++i) {
        f = f->GetNext();
    }
    *radius = 0.0f;
    if (f == nullptr) {
        return 0;
    }
    const b2Transform& t = b->GetTransform();
    b2Vec2 points[b2_maxPolygonVertices];
    int32_t n = 0;
    const b2Shape* shape = f->GetShape();
    switch (shape->GetType()) {
        case b2Shape::e_circle: {
            const b2CircleShape* c = static_cast<const b2CircleShape*>(shape);
            points[0] = b2Mul(t, c->m_p);
            *radius = c->m_radius;
            n = 1;
            break;
        }
        case b2Shape::e_edge: {
            const b2EdgeShape* e = static_cast<const b2EdgeShape*>(shape);
            points[0] = b2Mul(t, e->m_vertex1);
            points[1] = b2Mul(t, e->m_vertex2);
            n = 2;
            break;
        }
        case b2Shape::e_polygon: {
            const b2PolygonShape* p = static_cast<const b2PolygonShape*>(shape);
            n = p->m_count;
            for (int32_t i = 0; i < n; ++i) {
                points[i] = b2Mul(t, p->m_vertices[i]);
            }
            break;
        }
        default:
            n = 0;
    }
    for (int32_t i = 0; i < n && i < capacity; ++i) {
        xy[2 * i] = points[i].x;
        xy[2 * i + 1] = points[i].y;
    }
    return n;
}

b2Joint* rlb2_revolute_create(rlb2_world* w, const rlb2_revolute_def* d) noexcept {
    b2RevoluteJointDef def;
    def.bodyA = d->body_a;
    def.bodyB = d->body_b;
    def.localAnchorA.Set(d->local_anchor_a_x, d->local_anchor_a_y);
    def.localAnchorB.Set(d->local_anchor_b_x, d->local_anchor_b_y);
    def.referenceAngle = d->reference_angle;
    def.enableLimit = d->enable_limit != 0;
    def.lowerAngle = d->lower_angle;
    def.upperAngle = d->upper_angle;
    def.enableMotor = d->enable_motor != 0;
    def.motorSpeed = d->motor_speed;
    def.maxMotorTorque = d->max_motor_torque;
    def.collideConnected = d->collide_connected != 0;
    return w->world.CreateJoint(&def);
}

void rlb2_revolute_set_motor_speed(b2Joint* j, float speed) noexcept {
    static_cast<b2RevoluteJoint*>(j)->SetMotorSpeed(speed);
}

void rlb2_revolute_set_max_motor_torque(b2Joint* j, float torque) noexcept {
    static_cast<b2RevoluteJoint*>(j)->SetMaxMotorTorque(torque);
}

float rlb2_revolute_angle(const b2Joint* j) noexcept {
    return static_cast<const b2RevoluteJoint*>(j)->GetJointAngle();
}

float rlb2_revolute_speed(const b2Joint* j) noexcept {
    return static_cast<const b2RevoluteJoint*>(j)->GetJointSpeed();
}

}  // extern "C"
