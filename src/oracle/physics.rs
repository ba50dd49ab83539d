//! The rapier grasp trial as an oracle: the same interface as the kinematic model, so every
//! protocol runs on either. The percept is either the true (h, w, l) or, as in the paper, the
//! extents of a superquadric fitted to a laser scan of the object.

use super::{Attempt, GraspOracle, ObjectDims};
use crate::learn::{Action, ActionSpace, Outcome, Percept};
use crate::scan::{process, scan};
use crate::scene::{Placement, Primitive, Scene, SceneSpec};
use crate::seed::ExpRng;
use crate::shape::{fit_superquadric, FitOptions};
use crate::trial::{run_trial, Mount, TrialReport};
use rand::Rng;
use rand_distr::StandardNormal;

/// What the physics oracle tells the learner about an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Perception {
    /// The true extents.
    #[default]
    Truth,
    /// The canonical (h, w, l) of a superquadric fitted to a laser scan (scene `[scanner]`).
    Scan,
}

/// Grasps boxes of the given extents in the scene, placed with the scene's jitter.
#[derive(Debug, Clone)]
pub struct PhysicsOracle {
    /// The scene.
    pub spec: SceneSpec,
    /// What carries the gripper.
    pub mount: Mount,
    /// What the learner perceives.
    pub perception: Perception,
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

impl PhysicsOracle {
    /// Scans the object where the scene puts it and fits a superquadric: its (h, w, l) in mm.
    /// Where the fit fails (too few points seen), the extents of the object points' bounding
    /// box stand in, so that a percept is always finite.
    pub fn scanned_hwl_mm(&self, object: &ObjectDims, rng: &mut ExpRng) -> [f64; 3] {
        let primitive = Primitive::Box { h: object.h_mm / 1000.0, w: object.w_mm / 1000.0, l: object.l_mm / 1000.0 };
        let placement = Placement { xy_m: [0.0, 0.0], yaw_rad: self.spec.object.yaw_deg.to_radians() };
        let mut scene = Scene::build(&self.spec, &primitive, &placement);
        for _ in 0..20 {
            scene.world.step();
        }
        let sc = &self.spec.scanner;
        let Ok(result) = scan(&scene.world, &self.spec.scan_arm, sc, &[], rng) else { return [0.0; 3] };
        let points = process(&result.image, scene.foam_top_z, sc.background_tolerance_m, sc.erosion_radius, sc.target_points);
        match fit_superquadric(&points.subsampled, &FitOptions::on_table(scene.foam_top_z)) {
            Ok(fit) => fit.hwl.map(|v| v * 1e3),
            Err(_) => bounding_hwl_mm(&points.eroded, scene.foam_top_z),
        }
    }
}

/// (h, w, l) of the axis-aligned bounding box of `points` above the plane `table_z`, mm.
fn bounding_hwl_mm(points: &[nalgebra::Point3<f64>], table_z: f64) -> [f64; 3] {
    if points.is_empty() {
        return [0.0; 3];
    }
    let span = |f: fn(&nalgebra::Point3<f64>) -> f64| {
        let (lo, hi) = points.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        hi - lo
    };
    let h = points.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max) - table_z;
    let (a, b) = (span(|p| p.x), span(|p| p.y));
    [h * 1e3, a.min(b) * 1e3, a.max(b) * 1e3]
}

impl GraspOracle for PhysicsOracle {
    fn percept_names(&self) -> Vec<String> {
        vec!["h_mm".into(), "w_mm".into(), "l_mm".into()]
    }

    fn action_space(&self) -> ActionSpace {
        let a = &self.spec.action_space;
        ActionSpace::new(&[("theta_deg", a.theta_deg[0], a.theta_deg[1]), ("phi_deg", a.phi_deg[0], a.phi_deg[1])])
    }

    fn perceive(&self, object: &ObjectDims, rng: &mut ExpRng) -> Percept {
        match self.perception {
            Perception::Truth => Percept(vec![object.h_mm, object.w_mm, object.l_mm]),
            Perception::Scan => Percept(self.scanned_hwl_mm(object, rng).to_vec()),
        }
    }

    fn attempt(&self, object: &ObjectDims, action: &Action, rng: &mut ExpRng) -> Attempt {
        let report = self.trial(object, action, rng);
        Attempt { outcome: Outcome::from_success(report.outcome.is_success()), closing_extent_mm: f64::NAN }
    }
}
