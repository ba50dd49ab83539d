//! The rapier grasp trial as an oracle: the same interface as the kinematic model, so every
//! protocol runs on either. Until the scanner lands the percept is the true (h, w, l).

use super::{Attempt, GraspOracle, ObjectDims};
use crate::learn::{Action, ActionSpace, Outcome, Percept};
use crate::scene::{Placement, Primitive, SceneSpec};
use crate::seed::ExpRng;
use crate::trial::{run_trial, Mount, TrialReport};
use rand::Rng;
use rand_distr::StandardNormal;

/// Grasps boxes of the given extents in the scene, placed with the scene's jitter.
#[derive(Debug, Clone)]
pub struct PhysicsOracle {
    /// The scene.
    pub spec: SceneSpec,
    /// What carries the gripper.
    pub mount: Mount,
}

impl PhysicsOracle {
    /// Runs the trial for `object` and returns its full report.
    pub fn trial(&self, object: &ObjectDims, action: &Action, rng: &mut ExpRng) -> TrialReport {
        let primitive = Primitive::Box { h: object.h_mm / 1000.0, w: object.w_mm / 1000.0, l: object.l_mm / 1000.0 };
        let o = &self.spec.object;
        let mut normal = || -> f64 { rng.sample(StandardNormal) };
        let placement = Placement {
            xy_m: [o.place_jitter_m * normal(), o.place_jitter_m * normal()],
            yaw_rad: (o.yaw_deg + o.place_jitter_yaw_deg * normal()).to_radians(),
        };
        run_trial(&self.spec, &primitive, &placement, action.0[0], action.0[1], self.mount, None)
    }
}

impl GraspOracle for PhysicsOracle {
    fn percept_names(&self) -> Vec<String> {
        vec!["h_mm".into(), "w_mm".into(), "l_mm".into()]
    }

    fn action_space(&self) -> ActionSpace {
        let a = &self.spec.action_space;
        ActionSpace::new(&[("theta_deg", a.theta_deg[0], a.theta_deg[1]), ("phi_deg", a.phi_deg[0], a.phi_deg[1])])
    }

    fn perceive(&self, object: &ObjectDims, _rng: &mut ExpRng) -> Percept {
        Percept(vec![object.h_mm, object.w_mm, object.l_mm])
    }

    fn attempt(&self, object: &ObjectDims, action: &Action, rng: &mut ExpRng) -> Attempt {
        let report = self.trial(object, action, rng);
        Attempt { outcome: Outcome::from_success(report.outcome.is_success()), closing_extent_mm: f64::NAN }
    }
}
