//! The rapier grasp trial as an oracle: the same interface as the kinematic model, so every
//! protocol runs on either. The percept is either the true (h, w, l) or, as in the paper, what
//! a laser scan of the object shows: the overall extents of its cleaned points in the frame of
//! a fitted superquadric (and, with `[scanner] attributes = "extents_and_shape"`, the
//! superquadric's ε1, ε2 and a concavity measure); with the scan, the approach also aims with
//! the perceived centre and w axis (section 3.1's object-centred action frame), so perception
//! errors turn into grasp errors as they do on a real robot. At richer levels (issue 34) the
//! percept is a superquadric, a range image or points (`physics_levels.rs`) and the action
//! adds a grasp point and a preshape ([`PreparedTrial::grasp_action`]).

use super::{Attempt, GraspOracle, Sight};
use crate::learn::{Action, ActionSpace, Percept, SuccessRule};
use crate::objects::{ObjectDims, TableObject};
use crate::scan::{no_percept_reason, perceive};
use crate::scene::Mount;
use crate::scene::{ObjectGeometry, PerceptAttributes, Placement, Primitive, SceneSpec};
use crate::seed::ExpRng;
use crate::shape::{ActionFrame, ActionLevel, PerceptLevel};
use crate::trial::{PreparedTrial, Replay, TrialOutcome, TrialReport};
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
    /// A laser scan (scene `[scanner]`): the enclosing (h, w, l) of its points in the fitted
    /// frame (and the scanner's extra attributes), and the perceived action frame.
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
    /// What the learner is shown of it (`physics_levels.rs`); at the default `extents`, the
    /// percept this module's docs describe.
    pub percept: PerceptLevel,
    /// What the learner chooses: the approach, a grasp point, a preshape.
    pub action: ActionLevel,
}

/// What one scan made of the object.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanPercept {
    /// The learner's percept, in the order of the scanner's [`PerceptAttributes::names`]:
    /// the enclosing (h, w, l), mm, then (with the shape attributes) ε1, ε2 and the
    /// concavity. Where the fit failed: the points' enclosure in their principal frame, with
    /// ε1 = ε2 = 1 (the fit's ellipsoid start: no shape was recovered).
    pub values: Vec<f64>,
    /// The fitted superquadric's own (h, w, l), mm (`None` where the fit failed).
    pub superquadric_hwl_mm: Option<[f64; 3]>,
    /// The action frame: the visual centroid and the enclosure's w axis.
    pub frame: ActionFrame,
    /// Whether the superquadric fit succeeded.
    pub fitted: bool,
    /// Object points the fit used.
    pub points: usize,
}

impl PhysicsOracle {
    /// The oracle at the paper's levels (the extents, the approach).
    pub fn new(spec: SceneSpec, mount: Mount, perception: Perception) -> Self {
        PhysicsOracle { spec, mount, perception, percept: PerceptLevel::Extents, action: ActionLevel::Approach }
    }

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
    /// comes from `rng`. Where the fit fails the percept is perception's fallback, the
    /// enclosure of the object's points in their principal frame ([`crate::scan::Perceived::fallback`]:
    /// still what the robot saw); where the sweep fails or
    /// sees too few object points of `geometry` (the object scanned) there is no percept, and the error says why, naming the
    /// object and its size: the robot never falls back on the true pose.
    pub fn scan_prepared(&self, prepared: &PreparedTrial, geometry: &dyn ObjectGeometry, rng: &mut ExpRng) -> Result<ScanPercept, String> {
        let scene = prepared.scene();
        let seen = perceive(scene, &self.spec, rng).map_err(|e| format!("the scan failed: {e}"))?;
        let attributes = self.spec.scanner.attributes;
        let surface_z = scene.foam_top_z;
        if let Some(p) = seen.percept() {
            let points = seen.points.subsampled.len();
            return Ok(ScanPercept {
                values: self.level_values(&seen, &p.frame, surface_z).unwrap_or_else(|| p.values(attributes)),
                superquadric_hwl_mm: Some(p.superquadric_hwl_mm),
                frame: p.frame,
                fitted: true,
                points,
            });
        }
        let fit_error = match &seen.fit {
            Err(e) => e.to_string(),
            Ok(_) => "no enclosure of the points".into(),
        };
        let reason = || {
            let error =
                crate::error::Error::InvalidParam { name: "fit".into(), value: fit_error.clone(), expected: "a superquadric".into() };
            no_percept_reason(&geometry.name(), geometry.extents(), self.spec.scanner.resolution_m, seen.points.eroded.len(), &error)
        };
        let (values, frame) = seen.fallback_percept(attributes).ok_or_else(reason)?;
        let values = self.level_values(&seen, &frame, surface_z).unwrap_or(values);
        Ok(ScanPercept { values, superquadric_hwl_mm: None, frame, fitted: false, points: seen.points.eroded.len() })
    }

    /// Runs the trial for `object`, placed and aimed as `sight` says, and returns its full
    /// report. The scene is rebuilt from the sight's placement and settled exactly as when it
    /// was scanned (the world is deterministic); should the settled object differ from the one
    /// scanned, the trial is invalid rather than graded against another state.
    pub fn trial(&self, object: &TableObject, sight: &Sight, action: &Action) -> TrialReport {
        self.trial_replayed(object, sight, action, None)
    }

    /// [`trial`](Self::trial), recording it into `replay` when given (the same trial: a
    /// replay only reads the world).
    pub fn trial_replayed(&self, object: &TableObject, sight: &Sight, action: &Action, replay: Option<&mut Replay>) -> TrialReport {
        let geometry = geometry_of(object);
        let prepared = PreparedTrial::new(&self.spec, geometry.as_ref(), &sight.placement);
        let frame = sight.frame.unwrap_or_else(|| prepared.true_frame());
        let report = prepared.grasp_action(&self.action.read(action), &frame, self.mount, replay);
        match sight.true_frame {
            Some(seen) if seen != report.settled_frame => TrialReport {
                outcome: TrialOutcome::PhysicsInvalid { reason: "the re-placed object did not settle where it was scanned".into() },
                quality: 0.0,
                ..report
            },
            _ => report,
        }
    }
}

/// The shape to grasp: the object's own, or a box of its extents.
pub(super) fn geometry_of(object: &TableObject) -> Arc<dyn ObjectGeometry> {
    match &object.geometry {
        Some(g) => g.clone(),
        None => {
            let ObjectDims { h_mm, w_mm, l_mm } = object.dims;
            Arc::new(Primitive::Box { h: h_mm / 1000.0, w: w_mm / 1000.0, l: l_mm / 1000.0 })
        }
    }
}

impl GraspOracle for PhysicsOracle {
    /// The paper's h, w, l; with scan perception, whatever the scanner's `attributes` add
    /// (true perception knows no shape exponents, so it keeps the three).
    /// At another level than `extents`, that level's values (`physics_levels.rs`).
    fn percept_names(&self) -> Vec<String> {
        match (self.percept, self.perception) {
            (PerceptLevel::Extents, Perception::Truth) => PerceptAttributes::Extents.names(),
            (PerceptLevel::Extents, Perception::Scan) => self.spec.scanner.attributes.names(),
            (level, _) => crate::learn::flat_names(&level.fields()),
        }
    }

    fn percept_fields(&self) -> Vec<crate::learn::Field> {
        match self.percept {
            PerceptLevel::Extents => crate::learn::scalar_fields(&self.percept_names()),
            level => level.fields(),
        }
    }

    /// The scene's ranges of θ and φ, and the level's other parameters.
    fn action_space(&self) -> ActionSpace {
        let a = &self.spec.action_space;
        self.action.space(a.theta_deg, a.phi_deg)
    }

    fn perceive(&self, object: &TableObject, rng: &mut ExpRng) -> Sight {
        let placement = self.placement(rng);
        let d = object.dims;
        match self.perception {
            Perception::Truth if !self.percept.is_extents() => self.true_level_sight(object, placement, rng),
            Perception::Truth => Sight { placement, ..Sight::of_percept(Percept(vec![d.h_mm, d.w_mm, d.l_mm])) },
            Perception::Scan => {
                let geometry = geometry_of(object);
                let prepared = PreparedTrial::new(&self.spec, geometry.as_ref(), &placement);
                let true_frame = Some(prepared.true_frame());
                match self.scan_prepared(&prepared, geometry.as_ref(), rng) {
                    Ok(seen) => Sight {
                        percept: Percept(seen.values),
                        placement,
                        frame: Some(seen.frame),
                        true_frame,
                        fitted: Some(seen.fitted),
                        failure: None,
                    },
                    Err(reason) => Sight {
                        percept: Percept(vec![f64::NAN; self.percept_names().len()]),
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
        Attempt::of_trial(self.trial(object, sight, action))
    }

    fn gripper_span_mm(&self) -> Option<f64> {
        Some(self.spec.gripper.max_opening_mm)
    }

    fn foresees(&self) -> bool {
        true
    }

    fn situation_rule(&self, object: &TableObject, sight: &Sight) -> Option<Arc<dyn SuccessRule>> {
        let situation = Situation { oracle: self.clone(), object: object.clone(), sight: sight.clone() };
        Some(Arc::new(situation))
    }
}

/// Trials a clairvoyant search may spend per choice on a physics task: 3 × 3 cell centres of
/// (θ, φ), then 6 × 6 (the search stops at the first success).
pub const CEILING_TRIALS: usize = 45;

/// One object as it lies and was seen: the rule of success the physics ceiling searches,
/// each candidate graded by the very trial an attempt with it would run.
struct Situation {
    oracle: PhysicsOracle,
    object: TableObject,
    sight: Sight,
}

impl SuccessRule for Situation {
    fn success_probability(&self, _percept: &Percept, action: &Action) -> f64 {
        let success = self.sight.failure.is_none() && self.oracle.trial(&self.object, &self.sight, action).outcome.is_success();
        f64::from(u8::from(success))
    }

    fn evaluation_budget(&self) -> Option<usize> {
        Some(CEILING_TRIALS)
    }
}
