//! Rapier's own rule for which collider pairs it computes contacts for, for the code that
//! must know in advance what a body could touch (the glide's clearance test, the arm's link
//! gate).

use rapier3d::prelude::*;

/// The type of the body `c` is on (a collider without one is fixed).
pub fn body_type(world: &PhysicsWorld, c: &Collider) -> RigidBodyType {
    c.parent().map_or(RigidBodyType::Fixed, |b| world.bodies[b].body_type())
}

/// Whether rapier computes contacts between `a` on a body of type `ta` and `b` on `tb`: their
/// collision groups and their active collision types.
pub fn interacts(a: &Collider, ta: RigidBodyType, b: &Collider, tb: RigidBodyType) -> bool {
    a.collision_groups().test(b.collision_groups()) && (a.active_collision_types() | b.active_collision_types()).test(ta, tb)
}
