//! The grasp quality (issue 34): after the check has decided a trial's outcome, a load ramp
//! pulls the held object down harder and harder until it slips, and the load at which it
//! broke, against what Coulomb friction predicts the grip can carry, grades the grasp.
//!
//! The grip of two pads, each pressing with the scene's `gripper.grip_force_n` F, with the
//! pads' friction combined with the object's μ (the scene's `physics.pad_friction_combine`,
//! as rapier combines them), carries at most 2·μ·F along the pads' plane. The object of mass
//! m hangs with its weight m·g, so an extra downward acceleration a of the object (a force
//! m·a on its body, at its centre of mass) breaks the grip at the Coulomb prediction
//!
//! ```text
//! a* = 2·μ·F / m − g.
//! ```
//!
//! The ramp raises a linearly from 0 to a* in [`RAMP_S`] (the rate a*/[`RAMP_S`]), the gripper
//! held still, and stops at the first step at which the object has slipped farther than the
//! slip threshold since the ramp began (the scene's `physics.held_max_slip_m`, the success
//! check's; [`DEFAULT_SLIP_M`] where the scene has none), or when a reaches a* (the cap). The
//! quality is the breaking acceleration over the prediction, `a_break / a*`, clipped to
//! [0, 1]: 1 for a grip that carries what its friction can carry (or more: a caged object),
//! near 0 for one that only just holds its weight (off its centre of mass the load turns the
//! object in the pads, which costs it their torsional friction). A failed grasp has quality 0.
//! Where a* ≤ 0 (Coulomb says the grip cannot even hold the weight, yet it held), the ramp
//! runs to g instead and the quality is `a_break / g`.
//!
//! The ramp runs after the verdict, so no outcome depends on it, and the report's time, steps
//! and force trace are the trial's up to its check; nothing of it is recorded in a replay. It
//! takes at most [`ramp_steps`] physics steps, ⌈[`RAMP_S`] / held step⌉: 34 at
//! `scenes/lab.toml`'s 6 ms held step, 50 at `scenes/lab-v2.toml`'s 4 ms.

use super::phases::Run;
use super::TrialOutcome;
use nalgebra::Vector3;
use rapier3d::prelude::{CoefficientCombineRule, Vector};

/// How long the ramp takes to reach the Coulomb prediction (its cap), s.
pub const RAMP_S: f64 = 0.2;

/// The slip that ends the ramp where the scene's success check has no slip threshold (the v1
/// scenes), m: `scenes/lab-v2.toml`'s `physics.held_max_slip_m`.
pub const DEFAULT_SLIP_M: f64 = 0.005;

/// The Coulomb prediction of the extra downward acceleration a grip of two pads pressing with
/// `grip_n` each, at friction `mu`, carries on an object of `mass_kg` under gravity `g`, m/s².
pub fn coulomb_break_m_s2(mu: f64, grip_n: f64, mass_kg: f64, g: f64) -> f64 {
    2.0 * mu * grip_n / mass_kg - g
}

/// The acceleration the ramp reaches: the Coulomb prediction, or `g` where that is not positive.
pub fn ramp_top_m_s2(coulomb_m_s2: f64, g: f64) -> f64 {
    if coulomb_m_s2 > 0.0 {
        coulomb_m_s2
    } else {
        g
    }
}

/// The quality of a grip that broke at `break_m_s2` on a ramp to `top_m_s2`: their ratio in
/// [0, 1] (a NaN, which no ramp makes, is 0).
pub fn quality_of(break_m_s2: f64, top_m_s2: f64) -> f64 {
    let q = break_m_s2 / top_m_s2;
    if q.is_nan() {
        0.0
    } else {
        q.clamp(0.0, 1.0)
    }
}

/// The physics steps of a ramp at the held step `held_dt_s` (its cap).
pub fn ramp_steps(held_dt_s: f64) -> usize {
    (RAMP_S / held_dt_s).ceil().max(1.0) as usize
}

impl Run<'_> {
    /// The grasp's quality after its verdict and the ramp's physics steps: 0 (and none) for a
    /// failure, the load ramp's otherwise.
    pub(super) fn quality_after(&mut self, outcome: &TrialOutcome) -> (f64, usize) {
        if !outcome.is_success() {
            return (0.0, 0);
        }
        let recorder = self.recorder.take();
        let phase = std::mem::replace(&mut self.phase, "load");
        let quality = self.load_ramp();
        self.phase = phase;
        self.recorder = recorder;
        quality
    }

    /// Runs the ramp (module docs) and returns the quality and the physics steps it took.
    /// Not inlined, so that a profile shows its inclusive cost (docs/PERFORMANCE.md).
    #[inline(never)]
    fn load_ramp(&mut self) -> (f64, usize) {
        let g = f64::from(self.scene.world.gravity.length());
        let mass = f64::from(self.scene.world.bodies[self.scene.object.0].mass());
        let top = ramp_top_m_s2(coulomb_break_m_s2(self.pad_mu(), self.spec.gripper.grip_force_n, mass, g), g);
        let threshold = if self.spec.physics.held_max_slip_m > 0.0 { self.spec.physics.held_max_slip_m } else { DEFAULT_SLIP_M };
        let start = self.object_centre_in_gripper();
        let steps = ramp_steps(self.dt_s);
        let (mut broke_at, mut taken) = (top, steps);
        for k in 1..=steps {
            let a = top * k as f64 / steps as f64;
            self.pull_object(mass * a);
            let stepped = self.step_to(self.pose).is_ok();
            if !stepped || self.slip_since(&start) > threshold {
                (broke_at, taken) = (a, k);
                break;
            }
        }
        self.pull_object(0.0);
        (quality_of(broke_at, top), taken)
    }

    /// Sets the extra downward force on the object, N (replacing the last one).
    fn pull_object(&mut self, force_n: f64) {
        let body = &mut self.scene.world.bodies[self.scene.object.0];
        body.reset_forces(true);
        if force_n > 0.0 {
            body.add_force(Vector::new(0.0, 0.0, -force_n as f32), true);
        }
    }

    /// The object's centre in the gripper frame, m (where [`Run::slip_since`] measures from).
    fn object_centre_in_gripper(&self) -> Vector3<f64> {
        self.pose.inverse_transform_point(&self.scene.object_pose().translation.vector.into()).coords
    }

    /// The pads' friction with the object, combined as rapier combines them.
    fn pad_mu(&self) -> f64 {
        let w = &self.scene.world;
        let (pad, object) = (&w.colliders[self.gripper.finger_colliders[0]], &w.colliders[self.scene.object.1]);
        f64::from(CoefficientCombineRule::combine(
            pad.friction(),
            object.friction(),
            pad.friction_combine_rule(),
            object.friction_combine_rule(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coulomb_prediction_balances_friction_against_the_load() {
        // 0.2 kg between two 10 N pads at μ 0.9: 18 N carries 0.2·(9.81 + a) up to a = 80.19.
        let a = coulomb_break_m_s2(0.9, 10.0, 0.2, 9.81);
        assert!((a - 80.19).abs() < 1e-9, "{a}");
        assert!((0.2 * (9.81 + a) - 2.0 * 0.9 * 10.0).abs() < 1e-9);
        // Too heavy for the grip: the ramp runs to g.
        assert!(coulomb_break_m_s2(0.3, 1.0, 1.0, 9.81) < 0.0);
        assert_eq!(ramp_top_m_s2(-3.8, 9.81), 9.81);
        assert_eq!(ramp_top_m_s2(80.19, 9.81), 80.19);
    }

    #[test]
    fn the_quality_is_the_ratio_clipped() {
        assert_eq!(quality_of(40.0, 80.0), 0.5);
        assert_eq!(quality_of(90.0, 80.0), 1.0);
        assert_eq!(quality_of(-1.0, 80.0), 0.0);
        assert_eq!(quality_of(f64::NAN, 80.0), 0.0);
        assert_eq!(ramp_steps(0.004), 50);
        assert_eq!(ramp_steps(0.006), 34);
    }
}
