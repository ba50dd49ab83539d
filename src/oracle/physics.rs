//! The rapier grasp trial as an oracle: the same interface as the kinematic model, so every
//! protocol runs on either. The percept is either the true (h, w, l) or, as in the paper, the
//! extents of a superquadric fitted to a laser scan of the object; with the scan, the
//! approach also aims with the fitted centroid and w axis (section 3.1's object-centred
//! action frame), so perception errors turn into grasp errors as they do on a real robot.

use super::{Attempt, GraspOracle, Sight};
use crate::learn::{Action, ActionSpace, Outcome, Percept};
use crate::objects::{ObjectDims, TableObject};
use crate::scan::perceive;
use crate::scene::Mount;
use crate::scene::{ObjectGeometry, Placement, Primitive, SceneSpec};
use crate::seed::ExpRng;
use crate::shape::{ActionFrame, CanonicalForm};
use crate::trial::{PreparedTrial, TrialOutcome, TrialReport};
use nalgebra::Point3;
use rand::Rng;
use rand_distr::StandardNormal;
use std::sync::Arc;

/// What the physics oracle tells the learner about an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Perception {
    /// The true extents, and the true action frame.
    #[default]
    Truth,
    /// The canonical (h, w, l) of a superquadric fitted to a laser scan (scene `[scanner]`),
    /// and the fitted action frame.
    Scan,
}

/// Grasps objects in the scene, placed with the scene's jitter.
#[derive(Debug, Clone)]
pub struct PhysicsOracle {
    /// The scene.
    pub spec: SceneSpec,
    /// What carries the gripper.
    pub mount: Mount,
    /// What the learner perceives.
    pub perception: Perception,
}

/// What one scan made of the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanPercept {
    /// The fitted (h, w, l), mm (the points' bounding box where the fit failed).
    pub hwl_mm: [f64; 3],
    /// The fitted action frame (where the fit failed: the centre of the points' bounding box
    /// with w along its shorter side; with no points at all, the true frame).
    pub frame: ActionFrame,
    /// Whether the superquadric fit succeeded.
    pub fitted: bool,
    /// Object points the fit used.
    pub points: usize,
}

impl PhysicsOracle {
    /// Where the object goes on the pad for one attempt: the scene's yaw and jitter, drawn
    /// from `rng` (a person putting the object back).
    pub fn placement(&self, rng: &mut ExpRng) -> Placement {
        let o = &self.spec.object;
        let mut normal = || -> f64 { rng.sample(StandardNormal) };
        Placement {
            xy_m: [o.place_jitter_m * normal(), o.place_jitter_m * normal()],
            yaw_rad: (o.yaw_deg + o.place_jitter_yaw_deg * normal()).to_radians(),
        }
    }

    /// Scans the settled scene of `prepared` and fits a superquadric ([`perceive`]). Noise
    /// comes from `rng`. Where the fit fails the percept is the bounding box of the object's
    /// points (still what the robot saw); where the sweep fails or sees no object at all there
    /// is no percept, and the error says why: the robot never falls back on the true pose.
    pub fn scan_prepared(&self, prepared: &PreparedTrial, rng: &mut ExpRng) -> Result<ScanPercept, String> {
        let scene = prepared.scene();
        let seen = perceive(scene, &self.spec, rng).map_err(|e| format!("the scan failed: {e}"))?;
        match seen.fit {
            Ok(fit) => {
                let c: CanonicalForm = fit.canonical();
                let frame = ActionFrame { centroid_m: [c.centroid.x, c.centroid.y, c.centroid.z], w_yaw_rad: c.w_yaw };
                Ok(ScanPercept { hwl_mm: c.hwl_mm, frame, fitted: true, points: seen.points.subsampled.len() })
            }
            Err(fit_error) => match bounding_box(&seen.points.eroded, scene.foam_top_z) {
                Some((hwl_mm, frame)) => Ok(ScanPercept { hwl_mm, frame, fitted: false, points: seen.points.eroded.len() }),
                None => Err(format!("the scan saw no object points ({fit_error})")),
            },
        }
    }

    /// Runs the trial for `object`, placed and aimed as `sight` says, and returns its full
    /// report. The scene is rebuilt from the sight's placement and settled exactly as when it
    /// was scanned (the world is deterministic); should the settled object differ from the one
    /// scanned, the trial is invalid rather than graded against another state.
    pub fn trial(&self, object: &TableObject, sight: &Sight, action: &Action) -> TrialReport {
        let geometry = geometry_of(object);
        let prepared = PreparedTrial::new(&self.spec, geometry.as_ref(), &sight.placement);
        let frame = sight.frame.unwrap_or_else(|| prepared.true_frame());
        let report = prepared.grasp(action.0[0], action.0[1], &frame, self.mount, None);
        match sight.true_frame {
            Some(seen) if seen != report.settled_frame => TrialReport {
                outcome: TrialOutcome::PhysicsInvalid { reason: "the re-placed object did not settle where it was scanned".into() },
                ..report
            },
            _ => report,
        }
    }
}

/// The shape to grasp: the object's own, or a box of its extents.
fn geometry_of(object: &TableObject) -> Arc<dyn ObjectGeometry> {
    match &object.geometry {
        Some(g) => g.clone(),
        None => {
            let ObjectDims { h_mm, w_mm, l_mm } = object.dims;
            Arc::new(Primitive::Box { h: h_mm / 1000.0, w: w_mm / 1000.0, l: l_mm / 1000.0 })
        }
    }
}

/// (h, w, l) in mm of the axis-aligned bounding box of `points` above the plane `table_z`,
/// and a frame at its centre with w along the shorter horizontal side.
fn bounding_box(points: &[Point3<f64>], table_z: f64) -> Option<([f64; 3], ActionFrame)> {
    if points.is_empty() {
        return None;
    }
    let range =
        |f: fn(&Point3<f64>) -> f64| points.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (x, y, z) = (range(|p| p.x), range(|p| p.y), range(|p| p.z));
    let h = z.1 - table_z;
    let (a, b) = (x.1 - x.0, y.1 - y.0);
    let yaw = if a <= b { 0.0 } else { std::f64::consts::FRAC_PI_2 };
    let frame = ActionFrame { centroid_m: [(x.0 + x.1) / 2.0, (y.0 + y.1) / 2.0, table_z + h / 2.0], w_yaw_rad: yaw };
    Some(([h * 1e3, a.min(b) * 1e3, a.max(b) * 1e3], frame))
}

impl GraspOracle for PhysicsOracle {
    fn percept_names(&self) -> Vec<String> {
        vec!["h_mm".into(), "w_mm".into(), "l_mm".into()]
    }

    fn action_space(&self) -> ActionSpace {
        let a = &self.spec.action_space;
        ActionSpace::new(&[("theta_deg", a.theta_deg[0], a.theta_deg[1]), ("phi_deg", a.phi_deg[0], a.phi_deg[1])])
    }

    fn perceive(&self, object: &TableObject, rng: &mut ExpRng) -> Sight {
        let placement = self.placement(rng);
        let d = object.dims;
        match self.perception {
            Perception::Truth => Sight { placement, ..Sight::of_percept(Percept(vec![d.h_mm, d.w_mm, d.l_mm])) },
            Perception::Scan => {
                let geometry = geometry_of(object);
                let prepared = PreparedTrial::new(&self.spec, geometry.as_ref(), &placement);
                let true_frame = Some(prepared.true_frame());
                match self.scan_prepared(&prepared, rng) {
                    Ok(seen) => Sight {
                        percept: Percept(seen.hwl_mm.to_vec()),
                        placement,
                        frame: Some(seen.frame),
                        true_frame,
                        fitted: Some(seen.fitted),
                        failure: None,
                    },
                    Err(reason) => Sight {
                        percept: Percept(vec![f64::NAN; 3]),
                        placement,
                        frame: None,
                        true_frame,
                        fitted: Some(false),
                        failure: Some(reason),
                    },
                }
            }
        }
    }

    fn attempt(&self, object: &TableObject, sight: &Sight, action: &Action, _rng: &mut ExpRng) -> Attempt {
        if sight.failure.is_some() {
            return Attempt::perception_failed();
        }
        let report = self.trial(object, sight, action);
        Attempt {
            outcome: Outcome::from_success(report.outcome.is_success()),
            mode: report.outcome.name(),
            closing_extent_mm: f64::NAN,
            wall_ms: report.wall_ms,
            detail: Some(Arc::new(report)),
        }
    }
}
