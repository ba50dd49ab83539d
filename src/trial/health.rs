//! A body's health during a trial: a non-finite state or a runaway speed ends the trial as
//! invalid with its reason, instead of letting a physics blow-up pass as an outcome.

use crate::math::from_vector;

/// `Err` with the reason when the body `handle` (called `name`) has a non-finite state or
/// moves faster than `max_speed` m/s.
pub(super) fn body_health(
    world: &rapier3d::prelude::PhysicsWorld,
    name: &str,
    handle: rapier3d::prelude::RigidBodyHandle,
    max_speed: f64,
) -> Result<(), String> {
    let b = &world.bodies[handle];
    let v = from_vector(b.linvel());
    let p = from_vector(b.translation());
    if !(v.iter().all(|x| x.is_finite()) && p.iter().all(|x| x.is_finite())) {
        return Err(format!("NaN in the {name}'s state"));
    }
    if v.norm() > max_speed {
        return Err(format!("runaway {name}: {:.1} m/s", v.norm()));
    }
    Ok(())
}
