//! The incline test: a box on a fixed slab whose gravity is turned slowly (equivalent to
//! tilting the slab); the angle where it starts to slide against atan μ.

use super::{bisect, G, TEST_BOX_MM};
use crate::scene::configure_integration;
use crate::scene::spec::SceneSpec;
use serde::{Deserialize, Serialize};

/// One friction coefficient of the incline test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InclineRow {
    /// Friction coefficient of both the slab and the box.
    pub mu: f64,
    /// atan μ, degrees.
    pub predicted_deg: f64,
    /// The smallest tilt at which the box slid (bisection's upper end), degrees.
    pub slide_deg: f64,
    /// The bisection's bracket [stuck, slid], degrees.
    pub bracket_deg: [f64; 2],
    /// How far the box crept at the largest tilt it held, mm.
    pub creep_mm: f64,
}

/// Incline timing: the tilt grows at this rate, then holds for [`INCLINE_HOLD_S`].
const INCLINE_RATE_DEG_S: f64 = 20.0;
const INCLINE_HOLD_S: f64 = 1.0;
/// A box that moved more than this along the slope slid, m.
const SLID_M: f64 = 0.001;

/// How far the test box on a fixed slab (both of friction `mu`) moves while gravity turns
/// slowly from vertical to `tilt_deg` about the x axis and holds there, m.
pub fn incline_creep(spec: &SceneSpec, mu: f64, tilt_deg: f64) -> f64 {
    use rapier3d::prelude::*;
    let mut world = PhysicsWorld::new();
    configure_integration(&mut world.integration_parameters, spec);
    let [h, w, l] = TEST_BOX_MM.map(|v| (v * 1e-3) as f32);
    world.insert_collider(ColliderBuilder::cuboid(0.5, 0.5, 0.025).translation(Vector::new(0.0, 0.0, -0.025)).friction(mu as f32), None);
    let body = world.insert_body(RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 0.0, h / 2.0 + 0.0002)).can_sleep(false));
    world.insert_collider(
        ColliderBuilder::cuboid(w / 2.0, l / 2.0, h / 2.0).mass(spec.object.mass_kg as f32).friction(mu as f32),
        Some(body),
    );
    let dt = spec.integration.dt_s;
    let gravity = |deg: f64| {
        let (s, c) = deg.to_radians().sin_cos();
        Vector::new(0.0, (-G * s) as f32, (-G * c) as f32)
    };
    world.gravity = gravity(0.0);
    for _ in 0..(0.2 / dt) as usize {
        world.step();
    }
    let start = crate::math::from_vector(world.bodies[body].translation());
    let ramp = (tilt_deg / INCLINE_RATE_DEG_S / dt).ceil().max(1.0) as usize;
    for k in 1..=ramp {
        world.gravity = gravity(tilt_deg * k as f64 / ramp as f64);
        world.step();
    }
    for _ in 0..(INCLINE_HOLD_S / dt) as usize {
        world.step();
    }
    (crate::math::from_vector(world.bodies[body].translation()) - start).norm()
}

pub(super) fn incline_test(spec: &SceneSpec, mu: f64, steps: usize) -> InclineRow {
    let predicted = mu.atan().to_degrees();
    // Bracket ±10° around the prediction, bisected twice as finely as the load (cheap worlds).
    let bracket = bisect((predicted - 10.0).max(0.0), predicted + 10.0, steps + 3, &|deg| incline_creep(spec, mu, deg) < SLID_M);
    InclineRow {
        mu,
        predicted_deg: predicted,
        slide_deg: bracket[1],
        bracket_deg: bracket,
        creep_mm: incline_creep(spec, mu, bracket[0]) * 1e3,
    }
}
