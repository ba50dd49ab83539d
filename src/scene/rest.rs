//! The test of rest: how fast a body's fastest point moves, and whether every dynamic body
//! of a world but some is slower than a bound (the settle's end, the glide's condition).

use rapier3d::prelude::*;

/// An upper bound on the speed of any point of body `handle`, m/s: its centre of mass's speed
/// plus its angular speed times the radius of its colliders' bounding sphere about it.
pub fn point_speed(world: &PhysicsWorld, handle: RigidBodyHandle) -> f64 {
    let body = &world.bodies[handle];
    let com = body.center_of_mass();
    let radius = body
        .colliders()
        .iter()
        .filter_map(|&c| world.colliders.get(c))
        .map(|c| {
            let aabb = c.compute_aabb();
            f64::from((aabb.center() - com).length() + aabb.half_extents().length())
        })
        .fold(0.0, f64::max);
    f64::from(body.linvel().length()) + f64::from(body.angvel().length()) * radius
}

/// Whether every dynamic body of `world` not in `except` has no point faster than
/// `speed_m_s` (a sleeping body is at rest).
pub fn at_rest(world: &PhysicsWorld, except: &[RigidBodyHandle], speed_m_s: f64) -> bool {
    world
        .bodies
        .iter()
        .filter(|(h, b)| b.is_dynamic() && !except.contains(h))
        .all(|(h, b)| b.is_sleeping() || point_speed(world, h) < speed_m_s)
}
