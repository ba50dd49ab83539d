//! The grip test (the finger-force readout against the commanded grip) and the resting-force
//! test (a resting object's contact force against m·g).

use super::{box_trial, G, TEST_BOX_MM};
use crate::scene::spec::SceneSpec;
use crate::scene::{pair_normal_impulse, Placement, Primitive};
use crate::trial::PreparedTrial;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One commanded grip of the grip test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GripRow {
    /// Commanded force of each finger, N.
    pub commanded_n: f64,
    /// Each finger's readout at the check (the box lifted), N.
    pub readout_n: [f64; 2],
    /// The trial's outcome.
    pub outcome: String,
}

/// One mass of the resting-force test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestRow {
    /// Mass of the box, kg.
    pub mass_kg: f64,
    /// m·g, N.
    pub weight_n: f64,
    /// The box's contact force on the pad after settling, N.
    pub contact_n: f64,
}

pub(super) fn grip_test(spec: &SceneSpec, forces: &[f64]) -> Vec<GripRow> {
    forces
        .par_iter()
        .map(|&f| {
            let mut s = spec.clone();
            s.gripper.grip_force_n = f;
            let r = box_trial(&s, spec.object.mass_kg, 0.0);
            GripRow { commanded_n: f, readout_n: r.finger_forces_n, outcome: r.outcome.name().into() }
        })
        .collect()
}

/// Settling time of the resting-force test, s (the pad's spring under 2 kg rings for tenths of
/// a second).
const REST_SETTLE_S: f64 = 1.5;

pub(super) fn rest_test(spec: &SceneSpec, masses: &[f64]) -> Vec<RestRow> {
    masses
        .par_iter()
        .map(|&m| {
            let mut s = spec.clone();
            s.object.mass_kg = m;
            s.trial.settle_s = REST_SETTLE_S;
            let [h, w, l] = TEST_BOX_MM.map(|v| v * 1e-3);
            let prepared = PreparedTrial::new(&s, &Primitive::Box { h, w, l }, &Placement { xy_m: [0.0, 0.0], yaw_rad: 0.0 });
            let scene = prepared.scene();
            let dt = f64::from(scene.world.integration_parameters.dt);
            let contact: f64 = scene
                .world
                .narrow_phase
                .contact_pairs_with(scene.object.1)
                .map(|p| pair_normal_impulse(p, s.physics.force_readout) / dt)
                .sum();
            RestRow { mass_kg: m, weight_n: m * G, contact_n: contact }
        })
        .collect()
}
