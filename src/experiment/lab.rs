//! The paper's laboratory experiment (sections 3.2 and 3.3) in physics: per object, a fresh
//! learner makes a fixed number of trials, each of which scans the object where it was put
//! back, fits the superquadric, rebuilds and prunes the tree, selects (θ, φ) and runs the
//! rapier grasp trial. The random-approach condition faces the same object, and (by
//! default) a third condition runs the learning condition again with section 4.1's shape
//! attributes (ε1, ε2, concavity) added to its percept, on the same streams. Every
//! (object, condition, run) is an independent job, deterministic from the seed.

use super::epoch::{run_epoch_with, Protocol};
use super::lab_trial::LabTrial;
use crate::error::Result;
use crate::learn::{LearnerParams, LearnerSpec};
use crate::objects::{ObjectSource, TableObject};
use crate::oracle::{GraspOracle, Perception, PhysicsOracle};
use crate::scene::Mount;
use crate::scene::{PerceptAttributes, SceneSpec};
use crate::seed::ExpRng;
use serde::{Deserialize, Serialize};

/// The laboratory experiment as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabStudy {
    /// Master seed of every random stream.
    pub seed: u64,
    /// Independent runs per object and condition.
    pub runs: usize,
    /// Trials per run (the paper: 30 for every object, of which figure 11 shows the spool's
    /// first 25; we run the same number on every object).
    pub trials: usize,
    /// Width of the sliding hit-rate window (the paper: 10).
    pub window: usize,
    /// The learning condition and the baseline, in that order.
    pub conditions: Vec<LearnerSpec>,
    /// The learners' settings (the paper: IE α = 0.125, pruning α = 0.025).
    pub learner_params: LearnerParams,
    /// Standard deviation of the re-placement offset in x and y, m.
    pub place_jitter_m: f64,
    /// Standard deviation of the re-placement yaw, degrees.
    pub place_jitter_yaw_deg: f64,
    /// Upper bound of φ, degrees: figure 8 of the paper shows the laboratory actions in
    /// 0° < φ < 60° (θ in 0–90°, from the scene).
    pub phi_max_deg: f64,
    /// What carries the gripper.
    pub mount: Mount,
    /// What the learner perceives (the paper: the scan).
    pub perception: Perception,
    /// Whether a third condition runs the learning condition with section 4.1's shape
    /// attributes (the scan's ε1, ε2 and concavity beside h, w, l), so that the report can
    /// say whether they change learning. On by default; it needs scan perception and a scene
    /// whose percept is the paper's three extents. Left out of the serialised study when off,
    /// so a study (and a task embedding it) written before the field existed keeps its form,
    /// and reads back as off.
    #[serde(default, skip_serializing_if = "is_false")]
    pub shape_comparison: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

impl Default for LabStudy {
    fn default() -> Self {
        LabStudy {
            seed: 1,
            runs: 20,
            trials: 30,
            window: 10,
            conditions: vec![
                LearnerSpec::parse(LearnerSpec::IE_ID3).expect("invariant: a built-in"),
                LearnerSpec::parse(LearnerSpec::RANDOM).expect("invariant: a built-in"),
            ],
            learner_params: LearnerParams::default(),
            place_jitter_m: 0.005,
            place_jitter_yaw_deg: 5.0,
            phi_max_deg: 60.0,
            mount: Mount::Arm,
            perception: Perception::Scan,
            shape_comparison: true,
        }
    }
}

/// One job of the study: a run of one condition on one object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct LabJob {
    /// Index of the object in the study's object list.
    pub object: usize,
    /// Index of the condition.
    pub condition: usize,
    /// Run index.
    pub run: u32,
}

/// Always the same object (a laboratory run grasps one object again and again).
struct SameObject(TableObject);

impl ObjectSource for SameObject {
    fn next_object(&self, _rng: &mut ExpRng) -> TableObject {
        self.0.clone()
    }
}

impl LabStudy {
    /// Rejects parameters that cannot run, naming the field.
    pub fn check(&self) -> crate::Result<()> {
        if self.conditions.len() != 2 {
            return Err(crate::Error::InvalidParam {
                name: "conditions".into(),
                value: format!("{:?}", self.conditions),
                expected: "a learning condition and a baseline".into(),
            });
        }
        if self.shape_comparison && self.perception != Perception::Scan {
            return Err(crate::Error::InvalidParam {
                name: "shape_comparison".into(),
                value: format!("on with {:?} perception", self.perception),
                expected: "scan perception (true perception has no shape attributes); turn the comparison off".into(),
            });
        }
        self.check_protocol()
    }

    /// Rejects a scene the study cannot compare in: with the shape comparison on, the
    /// scene's percept must be the paper's three extents, or both learning conditions would
    /// see the shape attributes.
    pub fn check_scene(&self, spec: &SceneSpec) -> crate::Result<()> {
        if self.shape_comparison && spec.scanner.attributes != PerceptAttributes::Extents {
            return Err(crate::Error::InvalidParam {
                name: "scanner.attributes".into(),
                value: format!("{:?}", spec.scanner.attributes),
                expected: "\"extents\" with the shape comparison on (it adds the shape attributes itself); or turn the comparison off"
                    .into(),
            });
        }
        Ok(())
    }

    /// How many conditions run: the study's two, and the shape condition if it is on.
    pub fn condition_count(&self) -> usize {
        self.conditions.len() + usize::from(self.shape_comparison)
    }

    /// Whether condition index `condition` is the shape condition (the last, when on).
    pub fn is_shape_condition(&self, condition: usize) -> bool {
        self.shape_comparison && condition == self.conditions.len()
    }

    /// The key of condition `condition` in `trials.csv`: the learner's key, and for the
    /// shape condition the learning condition's key with `_shape` (`ie_id3_shape`).
    pub fn condition_key(&self, condition: usize) -> String {
        if self.is_shape_condition(condition) {
            format!("{}_shape", self.learning_key())
        } else {
            self.conditions.get(condition).map_or_else(|| format!("condition {condition}"), |c| c.key().to_string())
        }
    }

    /// The learning condition's key (`ie_id3` where the study has none).
    pub(super) fn learning_key(&self) -> &str {
        self.conditions.first().map_or("ie_id3", |k| k.key())
    }

    /// [`check`](Self::check) without the conditions: what a benchmark of any learners on
    /// this protocol needs.
    pub fn check_protocol(&self) -> crate::Result<()> {
        let bad = |name: &str, value: String, expected: &str| {
            Err(crate::Error::InvalidParam { name: name.into(), value, expected: expected.into() })
        };
        if self.runs == 0 || self.runs >= 1 << 16 {
            return bad("runs", self.runs.to_string(), "from 1 to 65,535");
        }
        if self.trials < self.window || self.window == 0 {
            return bad(
                "trials",
                self.trials.to_string(),
                &format!("at least the hit-rate window ({}), which must be positive", self.window),
            );
        }
        self.learner_params.check()?;
        if !(self.phi_max_deg.is_finite() && self.phi_max_deg > 0.0) {
            return bad("phi_max_deg", self.phi_max_deg.to_string(), "a positive angle in degrees");
        }
        for (name, v) in [("place_jitter_m", self.place_jitter_m), ("place_jitter_yaw_deg", self.place_jitter_yaw_deg)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v.to_string(), "a finite, non-negative number");
            }
        }
        Ok(())
    }

    /// Every job for `n_objects` objects, in a fixed order (object, condition, run); the
    /// shape condition, when on, is the last condition of each object.
    pub fn jobs(&self, n_objects: usize) -> Vec<LabJob> {
        let mut jobs = Vec::new();
        for object in 0..n_objects {
            for condition in 0..self.condition_count() {
                jobs.extend((0..self.runs as u32).map(|run| LabJob { object, condition, run }));
            }
        }
        jobs
    }

    /// The epoch protocol of one run: `trials` interactions on one object, never retired,
    /// no extra scoring grasps.
    pub fn protocol(&self) -> Protocol {
        Protocol {
            seed: self.seed,
            interactions: self.trials,
            max_attempts_per_object: usize::MAX,
            successes_to_retire: usize::MAX,
            classification_probe: false,
            independent_test: false,
            schedule: None,
            learner_params: self.learner_params,
        }
    }

    /// The physics oracle of the study in scene `spec` (the study's re-placement jitter).
    pub fn oracle(&self, spec: &SceneSpec) -> PhysicsOracle {
        let mut spec = spec.clone();
        spec.object.place_jitter_m = self.place_jitter_m;
        spec.object.place_jitter_yaw_deg = self.place_jitter_yaw_deg;
        spec.action_space.phi_deg[1] = spec.action_space.phi_deg[1].min(self.phi_max_deg);
        PhysicsOracle::new(spec, self.mount, self.perception)
    }

    /// The oracle of the shape condition: `oracle` with the scanner's shape attributes in
    /// the percept. The scan, and so every draw of the oracle's stream, is the same; only the
    /// values handed to the learner grow by ε1, ε2 and the concavity.
    pub fn shape_oracle(oracle: &PhysicsOracle) -> PhysicsOracle {
        let mut shaped = oracle.clone();
        shaped.spec.scanner.attributes = PerceptAttributes::ExtentsAndShape;
        shaped
    }

    /// The random streams' epoch of run `run` on the object called `name`: 16 bits of a hash
    /// of the name, then the run. Every condition shares it, so they meet the same placements
    /// and scans trial by trial (paired runs), and a run on an object draws the same whatever
    /// other objects the study runs.
    pub fn epoch_of(name: &str, run: u32) -> u32 {
        let hash = blake3::hash(name.as_bytes());
        (u32::from(u16::from_le_bytes([hash.as_bytes()[0], hash.as_bytes()[1]])) << 16) | run
    }

    /// The oracle condition `condition` runs on: the study's `oracle` ([`oracle`](Self::oracle)),
    /// or for the shape condition its [`shape_oracle`](Self::shape_oracle).
    pub fn oracle_for<'a>(&self, oracle: &'a PhysicsOracle, condition: usize) -> std::borrow::Cow<'a, PhysicsOracle> {
        if self.is_shape_condition(condition) {
            std::borrow::Cow::Owned(Self::shape_oracle(oracle))
        } else {
            std::borrow::Cow::Borrowed(oracle)
        }
    }

    /// Runs `job` on `object` with `oracle` (the job's [`oracle_for`](Self::oracle_for), or
    /// it wrapped to record replays), calling `tick` after each trial (see
    /// [`epoch_of`](Self::epoch_of) for its streams). The shape condition runs the learning
    /// condition's learner.
    pub fn run_job(&self, oracle: &dyn GraspOracle, object: &TableObject, job: LabJob, tick: &(dyn Fn() + Sync)) -> Result<Vec<LabTrial>> {
        let key = self.condition_key(job.condition);
        let learner = if self.is_shape_condition(job.condition) { self.conditions.first() } else { self.conditions.get(job.condition) };
        let learner = learner.ok_or_else(|| crate::Error::InvalidParam {
            name: "conditions".into(),
            value: format!("job {job:?}"),
            expected: format!("a condition index below {}", self.condition_count()),
        })?;
        self.run_keyed(oracle, object, learner, &key, job.run, tick)
    }

    /// Run `run` of `learner` on `object` (any learner, not only the study's conditions: the
    /// laboratory benchmark task), on the same streams as [`run_job`](Self::run_job).
    pub fn run_learner(
        &self,
        oracle: &dyn GraspOracle,
        object: &TableObject,
        learner: &LearnerSpec,
        run: u32,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<LabTrial>> {
        self.run_keyed(oracle, object, learner, learner.key(), run, tick)
    }

    /// [`run_learner`](Self::run_learner) with the trials' condition called `key`.
    fn run_keyed(
        &self,
        oracle: &dyn GraspOracle,
        object: &TableObject,
        learner: &LearnerSpec,
        key: &str,
        run: u32,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<LabTrial>> {
        let epoch = Self::epoch_of(&object.name, run);
        let result = run_epoch_with(&self.protocol(), learner, epoch, oracle, &SameObject(object.clone()), tick)?;
        Ok(result.records.iter().map(|r| LabTrial::of(r, key, run)).collect())
    }
}
