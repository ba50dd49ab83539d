//! Rolling resistance of the object on its support. rapier 0.36 has no rolling-resistance
//! coefficient, and a lying cylinder on the pad is not in equilibrium in it: from the
//! millirad/s its landing leaves, its roll grows by itself to about 8 mm/s (measured; the
//! scene's angular damping only bounds that speed, and the cylinder rolled 4.9 mm within the
//! 1 s settle cap). A real cylinder on foam stops: its support's normal force acts ahead of its
//! lowest line, a torque of at most e·N against the roll (e the rolling-resistance lever arm,
//! of the order of the deformed contact's half-width). [`Scene::resist_rolling`] applies that
//! torque as an impulse before a step, capped at the impulse that stops the roll in the step
//! (static rolling friction, which never reverses a roll), with N the object's weight (it rests
//! on the pad or the table while it is applied: the settle and the moves before the close).

use super::Scene;
use rapier3d::prelude::*;

impl Scene {
    /// One step's rolling resistance on the object with lever arm `lever_m` (m), if it presses
    /// on the pad or the table: an angular impulse against the horizontal part of its angular
    /// velocity, at most `lever_m`·m·g·dt, and no more than stops that part.
    pub fn resist_rolling(&mut self, lever_m: f64) {
        if lever_m <= 0.0 || !self.object_on_support() {
            return;
        }
        let dt = self.world.integration_parameters.dt;
        let g = self.world.gravity.length();
        let body = &mut self.world.bodies[self.object.0];
        let w = body.angvel();
        let rolling = Vector::new(w.x, w.y, 0.0);
        let speed = rolling.length();
        if speed <= 0.0 {
            return;
        }
        let axis = rolling / speed;
        // The angular speed along `axis` that a unit angular impulse along it removes.
        let per_impulse = (body.mass_properties().effective_world_inv_inertia * axis).dot(axis);
        let most = lever_m as f32 * body.mass() * g * dt;
        let impulse = if per_impulse > 0.0 { most.min(speed / per_impulse) } else { most };
        body.apply_torque_impulse(-axis * impulse, false);
    }

    /// Whether the object touches the pad or the table (a contact pair with an active contact).
    pub fn object_on_support(&self) -> bool {
        [self.foam.1, self.table]
            .iter()
            .filter_map(|&c| self.world.narrow_phase.contact_pair(self.object.1, c))
            .any(|p| p.has_any_active_contact())
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::spec::SceneSpec;
    use crate::scene::{point_speed, Placement, Primitive, Scene};

    /// The lying cylinder that rolled in the v2 scene (its angular damping on): without a lever
    /// arm it rolls millimetres in 1 s, with 0.5 mm it moves less than 0.1 mm and its fastest
    /// point is two orders of magnitude slower (the settle's rest test holds after 0.118 s).
    #[test]
    fn a_lying_cylinder_stops_rolling() {
        let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab-v2.toml"));
        let spec = SceneSpec::load(path).unwrap();
        let cylinder = Primitive::parse("cylinder:30x120").unwrap();
        let rolled = |lever_m: f64| {
            let mut scene = Scene::build(&spec, &cylinder, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 });
            for _ in 0..500 {
                scene.resist_rolling(lever_m);
                scene.world.step();
            }
            (scene.object_pose().translation.x.abs(), point_speed(&scene.world, scene.object.0))
        };
        let (free_m, free_speed) = rolled(0.0);
        let (resisted_m, resisted_speed) = rolled(5e-4);
        assert!(free_m > 1e-3 && free_speed > 1e-3, "without resistance it rolls: {free_m} m, {free_speed} m/s");
        assert!(resisted_m < 1e-4 && resisted_speed < 0.01 * free_speed, "with it, it stops: {resisted_m} m, {resisted_speed} m/s");
    }
}
