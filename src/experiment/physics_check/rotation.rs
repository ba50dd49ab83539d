//! The rotation test: a box held off its centre of mass (a torque about the closing axis)
//! against the torsional limit of rapier's twist-friction model and of a uniformly pressed
//! patch.

use super::{bisect, box_trial, held, lift_accel, pad_mu, PhysicsCheckConfig, G, TEST_BOX_MM};
use crate::scene::spec::SceneSpec;
use serde::{Deserialize, Serialize};

/// The rotation test's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotationTest {
    /// Offset of the grasp from the centre of mass, along the box's length, m.
    pub offset_m: f64,
    /// The twist lever arm of rapier's model for the pad's contact patch, m.
    pub twist_lever_m: f64,
    /// The mean lever arm of a uniformly pressed patch (a continuum model), m.
    pub continuum_lever_m: f64,
    /// rapier's torsional limit: m = μ·(F₁ + F₂)·r_twist / ((g + a)·d), kg.
    pub predicted_kg: f64,
    /// The same with the continuum lever arm, kg.
    pub continuum_kg: f64,
    /// The heaviest box held without turning more than [`TURN_LIMIT_DEG`], kg.
    pub threshold_kg: f64,
    /// The bisection's bracket, kg.
    pub bracket_kg: [f64; 2],
    /// Whether the pads' twist friction is the uniformly pressed patch's (the scene's
    /// `physics.pad_twist_patch`): the threshold is then checked against the continuum model.
    /// Absent (false) for a v1 scene.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub patch_model: bool,
}

/// A box that turned more than this in the grasp counts as not held by the rotation test, deg.
pub const TURN_LIMIT_DEG: f64 = 5.0;

/// The contact patch of a pad on the test box grasped from above: the finger's width along
/// the box's length, and from the finger tips (at the aim point, `grasp_depth_m` below the
/// centroid) up to the box's top, m.
fn pad_patch_m(spec: &SceneSpec) -> [f64; 2] {
    let width = spec.gripper.finger_width_mm * 1e-3;
    let height = (TEST_BOX_MM[0] * 1e-3 / 2.0 + spec.trial.grasp_depth_m).min(spec.gripper.finger_length_mm * 1e-3);
    [width, height]
}

/// The twist lever arm rapier's `Simplified` friction model gives a flat patch: its twist
/// limit is μ·Σ Nₖ·dₖ over the manifold's points, dₖ their distance from the friction centre;
/// a face-on-face manifold has the patch's four corners with equal normal impulses at rest, so
/// the limit is μ·N times the half-diagonal of the patch.
pub fn twist_lever_m(patch_m: [f64; 2]) -> f64 {
    0.5 * patch_m[0].hypot(patch_m[1])
}

/// The mean distance from the centre of a uniformly pressed `a`×`b` rectangle: the
/// continuum model's torsional lever arm (μ·N times it is the patch's pivoting friction).
pub fn continuum_lever_m(patch_m: [f64; 2]) -> f64 {
    // Numerical mean over a fine grid (closed forms exist but are unwieldy for a ≠ b).
    let n = 200;
    let [a, b] = patch_m;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let x = ((i as f64 + 0.5) / n as f64 - 0.5) * a;
            let y = ((j as f64 + 0.5) / n as f64 - 0.5) * b;
            sum += x.hypot(y);
        }
    }
    sum / (n * n) as f64
}

pub(super) fn rotation_test(spec: &SceneSpec, config: &PhysicsCheckConfig) -> RotationTest {
    let mu = pad_mu(spec);
    let grip = spec.gripper.grip_force_n;
    let a = lift_accel(spec);
    let d = config.rotation_offset_m;
    let patch = pad_patch_m(spec);
    let (r_twist, r_cont) = (twist_lever_m(patch), continuum_lever_m(patch));
    let predicted = mu * 2.0 * grip * r_twist / ((G + a) * d);
    let continuum = mu * 2.0 * grip * r_cont / ((G + a) * d);
    let ok = |m: f64| {
        let r = box_trial(spec, m, d);
        held(&r, spec) && r.turned_in_grasp_deg < TURN_LIMIT_DEG
    };
    let bracket = bisect(0.25 * predicted, 2.0 * predicted, config.bisect_steps, &ok);
    RotationTest {
        offset_m: d,
        twist_lever_m: r_twist,
        continuum_lever_m: r_cont,
        predicted_kg: predicted,
        continuum_kg: continuum,
        threshold_kg: bracket[0],
        bracket_kg: bracket,
        patch_model: spec.physics.pad_twist_patch,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_patch_hooks_closed_form_agrees_with_the_grid() {
        for patch in [[0.02, 0.02], [0.02, 0.045], [0.06, 0.01]] {
            let closed = crate::scene::rectangle_mean_distance(patch[0], patch[1]);
            assert!((closed / continuum_lever_m(patch) - 1.0).abs() < 1e-4, "{patch:?}");
        }
    }
}
