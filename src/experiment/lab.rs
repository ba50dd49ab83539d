//! The paper's laboratory experiment (sections 3.2 and 3.3) in physics: per object, a fresh
//! learner makes a fixed number of trials, each of which scans the object where it was put
//! back, fits the superquadric, rebuilds and prunes the tree, selects (θ, φ) and runs the
//! rapier grasp trial. The random-approach condition faces the same object, and (by
//! default) a third condition runs the learning condition again with section 4.1's shape
//! attributes (ε1, ε2, concavity) added to its percept, on the same streams. Every
//! (object, condition, run) is an independent job, deterministic from the seed.

use super::epoch::{run_epoch_with, Protocol, TrialRecord};
use super::lab_shape::{compare_shape, ShapeComparison};
use super::metrics::{mean_var, t_quantile};
use crate::error::Result;
use crate::learn::{LearnerParams, LearnerSpec};
use crate::objects::{ObjectSource, TableObject};
use crate::oracle::{GraspOracle, Perception, PhysicsOracle};
use crate::scene::Mount;
use crate::scene::{PerceptAttributes, SceneSpec};
use crate::seed::ExpRng;
use serde::{Deserialize, Serialize};
use statrs::statistics::{Data, OrderStatistics};
use std::collections::BTreeMap;

/// The paper's cumulative success probabilities (learning, random) of section 3.3. The eraser
/// and the screwdriver are reported only as "similar to the stapler".
pub const PAPER_CUMULATIVE: [(&str, f64, f64); 4] =
    [("balsa_block", 0.83, 0.43), ("flashlight", 0.67, 0.23), ("stapler", 0.83, 0.40), ("spool", 0.80, 0.27)];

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

/// The elevation below which the paper finds the spool's grasps succeed (section 3.3:
/// "φ < 30 degrees"), degrees.
pub const LOW_PHI_LIMIT_DEG: f64 = 30.0;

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

/// One trial of the laboratory experiment (a row of `trials.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabTrial {
    /// The object's name.
    pub object: String,
    /// The condition's key (`ie_id3`, `random`, and `ie_id3_shape` for the learning condition
    /// with the shape attributes).
    pub condition: String,
    /// Run index.
    pub run: u32,
    /// Trial index within the run (0-based).
    pub trial: u32,
    /// The true (h, w, l), mm.
    pub true_h_mm: f64,
    /// See `true_h_mm`.
    pub true_w_mm: f64,
    /// See `true_h_mm`.
    pub true_l_mm: f64,
    /// The perceived (fitted) (h, w, l), mm.
    pub seen_h_mm: f64,
    /// See `seen_h_mm`.
    pub seen_w_mm: f64,
    /// See `seen_h_mm`.
    pub seen_l_mm: f64,
    /// Perceived centroid's distance from the true one, mm (empty with true perception).
    pub centroid_error_mm: Option<f64>,
    /// Angle between the perceived and the true w axis, degrees.
    pub yaw_error_deg: Option<f64>,
    /// Whether the superquadric fit succeeded (empty with true perception); where it failed
    /// the percept is the bounding box of the scanned points.
    pub fitted: Option<bool>,
    /// The chosen θ, degrees.
    pub theta_deg: f64,
    /// The chosen φ, degrees.
    pub phi_deg: f64,
    /// The learner's predicted success probability before the trial.
    pub predicted: f64,
    /// Whether the grasp passed the force check.
    pub success: bool,
    /// How the trial ended (`Success`, `EmptyClose`, `ApproachCollision`, ...).
    pub outcome: String,
    /// The percept's ε1, where the learner saw the shape attributes (empty otherwise).
    #[serde(default)]
    pub eps1: Option<f64>,
    /// The percept's ε2, as `eps1`.
    #[serde(default)]
    pub eps2: Option<f64>,
    /// The percept's concavity measure (the enclosing box's volume fraction not under the
    /// scanned surface), as `eps1`.
    #[serde(default)]
    pub concavity: Option<f64>,
}

impl LabTrial {
    fn of(record: &TrialRecord, condition: &str, run: u32) -> Self {
        let p = &record.percept.0;
        let shape = |i: usize| p.get(i).copied();
        LabTrial {
            object: record.object_name.to_string(),
            condition: condition.to_string(),
            run,
            trial: record.interaction,
            true_h_mm: record.dims.h_mm,
            true_w_mm: record.dims.w_mm,
            true_l_mm: record.dims.l_mm,
            seen_h_mm: p[0],
            seen_w_mm: p[1],
            seen_l_mm: p[2],
            centroid_error_mm: record.centroid_error_mm,
            yaw_error_deg: record.yaw_error_deg,
            fitted: record.fitted,
            theta_deg: record.action.0[0],
            phi_deg: record.action.0[1],
            predicted: record.predicted,
            success: record.success,
            outcome: record.mode.to_string(),
            eps1: shape(3),
            eps2: shape(4),
            concavity: shape(5),
        }
    }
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
    fn learning_key(&self) -> &str {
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
            learner_params: self.learner_params,
        }
    }

    /// The physics oracle of the study in scene `spec` (the study's re-placement jitter).
    pub fn oracle(&self, spec: &SceneSpec) -> PhysicsOracle {
        let mut spec = spec.clone();
        spec.object.place_jitter_m = self.place_jitter_m;
        spec.object.place_jitter_yaw_deg = self.place_jitter_yaw_deg;
        spec.action_space.phi_deg[1] = spec.action_space.phi_deg[1].min(self.phi_max_deg);
        PhysicsOracle { spec, mount: self.mount, perception: self.perception }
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

/// One condition on one object, over runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabConditionSummary {
    /// The condition's key.
    pub learner: String,
    /// The cumulative success probability: successes over trials, averaged over runs.
    pub cumulative: f64,
    /// 95% Student-t interval of `cumulative` over runs.
    pub ci95: [f64; 2],
    /// 95% Student-t prediction interval for one more run's cumulative probability. It
    /// assumes normal runs and can pass 0 or 1; the report uses `run_range95` instead.
    pub run_pi95: [f64; 2],
    /// The 2.5 and 97.5 percentiles of `per_run`: where the middle 95% of our single runs
    /// lie (the paper reports one run per object, so its values are set against this).
    #[serde(default)]
    pub run_range95: [f64; 2],
    /// Each run's cumulative success probability.
    pub per_run: Vec<f64>,
    /// The windowed hit rate averaged over runs: entry k covers trials k..k+window (1-based
    /// trial k+1 in the paper's words).
    pub hit_rate: Vec<f64>,
    /// 95% interval of the mean hit rate at each window position.
    pub hit_rate_ci95: Vec<[f64; 2]>,
    /// How the trials ended: outcome name → count over all runs.
    pub outcomes: BTreeMap<String, usize>,
}

/// One object of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabObjectSummary {
    /// True (h, w, l), mm.
    pub true_hwl_mm: [f64; 3],
    /// Mean perceived (h, w, l) over every trial, mm.
    pub seen_hwl_mm: [f64; 3],
    /// Standard deviation of the perceived (h, w, l) over trials, mm.
    pub seen_hwl_sd_mm: [f64; 3],
    /// Median distance of the perceived centroid from the true one, mm.
    pub median_centroid_error_mm: Option<f64>,
    /// Median angle between the perceived and the true w axis, degrees.
    pub median_yaw_error_deg: Option<f64>,
    /// Trials whose superquadric fit failed (their percept was the points' bounding box).
    pub fit_failures: usize,
    /// The learning condition.
    pub learning: LabConditionSummary,
    /// The random-approach condition.
    pub random: LabConditionSummary,
    /// `learning.cumulative − random.cumulative`.
    pub difference: f64,
    /// 95% paired Student-t interval of the difference: run i of both conditions meets the
    /// same placements and scans, so the per-run differences are the samples.
    pub difference_ci95: [f64; 2],
    /// The paper's (learning, random), where it reports them.
    pub paper: Option<[f64; 2]>,
    /// The learning condition with the shape attributes (with the study's shape comparison on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learning_shape: Option<LabConditionSummary>,
    /// With against without the shape attributes (with the shape comparison on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape_comparison: Option<ShapeComparison>,
}

/// The whole study's summary (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabSummary {
    /// Master seed.
    pub seed: u64,
    /// Runs per object and condition.
    pub runs: usize,
    /// Trials per run.
    pub trials: usize,
    /// Hit-rate window.
    pub window: usize,
    /// Per object, in the study's order.
    pub objects: BTreeMap<String, LabObjectSummary>,
    /// The objects' order in the study.
    pub object_order: Vec<String>,
    /// Wall time of the trials, s.
    pub wall_s: f64,
    /// Grasp trials (each with its perception) run in this session per second of `wall_s`.
    pub trials_per_s: f64,
    /// Jobs (runs of one condition on one object) loaded from a checkpoint rather than run.
    pub resumed_jobs: usize,
    /// What the learner perceived (`scan` or `truth`).
    pub perception: Perception,
    /// Worker threads.
    pub threads: usize,
    /// The shard folders a `graspbench merge` joined into this run (0, and then not written:
    /// run in one process). For a merge `wall_s` is the shards' wall times summed and
    /// `trials_per_s` is per second of that sum, whatever ran side by side.
    #[serde(default, skip_serializing_if = "super::run_in_one_process")]
    pub merged_shards: usize,
}

/// mean ± t(0.975, n−1)·s·√`scale(n)` over the samples `x` (a point where there is one).
fn t_interval95(x: &[f64], scale: fn(f64) -> f64) -> [f64; 2] {
    let (mean, var) = mean_var(x);
    if x.len() < 2 {
        return [mean, mean];
    }
    let n = x.len() as f64;
    let t = t_quantile(n - 1.0, 0.975);
    let half = t * (var * scale(n)).sqrt();
    [mean - half, mean + half]
}

/// The 95% Student-t interval of the mean of `x` (a point where there is one sample).
pub fn mean_ci95(x: &[f64]) -> [f64; 2] {
    t_interval95(x, |n| 1.0 / n)
}

/// The 95% Student-t prediction interval for one more sample like `x`:
/// mean ± t(0.975, n−1)·s·√(1 + 1/n) (a point where there is one sample).
pub fn prediction_interval95(x: &[f64]) -> [f64; 2] {
    t_interval95(x, |n| 1.0 + 1.0 / n)
}

/// The 2.5 and 97.5 percentiles of `x` (statrs' median-unbiased quantiles): the middle 95%
/// of the samples, always inside their range. NaN where `x` is empty.
///
/// ```
/// use graspbench::experiment::run_range95;
/// let runs: Vec<f64> = (0..=40).map(|k| f64::from(k) / 40.0).collect();
/// let [lo, hi] = run_range95(&runs);
/// assert!(lo >= 0.0 && lo < 0.05 && hi > 0.95 && hi <= 1.0);
/// ```
pub fn run_range95(x: &[f64]) -> [f64; 2] {
    let mut data = Data::new(x.to_vec());
    [data.quantile(0.025), data.quantile(0.975)]
}

/// The percentile rank of `value` among `x`: the percentage of samples below it, ties
/// counting half. NaN where `x` is empty.
///
/// ```
/// use graspbench::experiment::percentile_rank;
/// assert_eq!(percentile_rank(0.5, &[0.2, 0.5, 0.7, 0.9]), 37.5);
/// assert_eq!(percentile_rank(1.0, &[0.2, 0.5]), 100.0);
/// ```
pub fn percentile_rank(value: f64, x: &[f64]) -> f64 {
    let below = x.iter().filter(|&&v| v < value).count() as f64;
    let ties = x.iter().filter(|&&v| v == value).count() as f64;
    100.0 * (below + ties / 2.0) / x.len() as f64
}

fn median(mut x: Vec<f64>) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    x.sort_by(f64::total_cmp);
    let n = x.len();
    Some(if n % 2 == 1 { x[n / 2] } else { (x[n / 2 - 1] + x[n / 2]) / 2.0 })
}

/// Summarises one condition: `runs[i]` is run i's trials in order.
fn summarize_condition(learner: &str, runs: &[Vec<&LabTrial>], window: usize) -> LabConditionSummary {
    let per_run: Vec<f64> = runs.iter().map(|r| r.iter().filter(|t| t.success).count() as f64 / r.len().max(1) as f64).collect();
    let (cumulative, _) = mean_var(&per_run);
    let trials = runs.iter().map(Vec::len).min().unwrap_or(0);
    let positions = if trials >= window { trials - window + 1 } else { 0 };
    let windowed = |k: usize| -> Vec<f64> {
        runs.iter().map(|r| r[k..k + window].iter().filter(|t| t.success).count() as f64 / window as f64).collect()
    };
    let hit_rate = (0..positions).map(|k| mean_var(&windowed(k)).0).collect();
    let hit_rate_ci95 = (0..positions).map(|k| mean_ci95(&windowed(k))).collect();
    let mut outcomes = BTreeMap::new();
    for t in runs.iter().flatten() {
        *outcomes.entry(t.outcome.clone()).or_insert(0) += 1;
    }
    LabConditionSummary {
        learner: learner.to_string(),
        cumulative,
        ci95: mean_ci95(&per_run),
        run_pi95: prediction_interval95(&per_run),
        run_range95: run_range95(&per_run),
        per_run,
        hit_rate,
        hit_rate_ci95,
        outcomes,
    }
}

/// Groups `trials` of one object and condition by run, each run in trial order.
fn by_run<'a>(trials: &[&'a LabTrial]) -> Vec<Vec<&'a LabTrial>> {
    let mut runs: BTreeMap<u32, Vec<&LabTrial>> = BTreeMap::new();
    for t in trials {
        runs.entry(t.run).or_default().push(t);
    }
    runs.into_values()
        .map(|mut r| {
            r.sort_by_key(|t| t.trial);
            r
        })
        .collect()
}

/// Summarises every object of the study from all its trials. `objects` gives the order.
/// The perception statistics come from the learning and the random condition's trials (the
/// shape condition's scans are the same ones again).
pub fn summarize_lab(study: &LabStudy, objects: &[String], trials: &[LabTrial], wall_s: f64, threads: usize) -> LabSummary {
    let learning_key = study.learning_key();
    let random_key = study.conditions.get(1).map_or("random", |k| k.key());
    let shape_key = study.shape_comparison.then(|| study.condition_key(study.conditions.len()));
    let mut out = BTreeMap::new();
    for name in objects {
        let all: Vec<&LabTrial> = trials.iter().filter(|t| &t.object == name).collect();
        let of = |key: &str| by_run(&all.iter().copied().filter(|t| t.condition == key).collect::<Vec<_>>());
        let mine: Vec<&LabTrial> = all.iter().copied().filter(|t| t.condition == learning_key || t.condition == random_key).collect();
        let learning_runs = of(learning_key);
        let learning = summarize_condition(learning_key, &learning_runs, study.window);
        let random = summarize_condition(random_key, &of(random_key), study.window);
        let shape_runs = shape_key.as_deref().map(|k| (k, of(k)));
        let learning_shape = shape_runs.as_ref().map(|(k, runs)| summarize_condition(k, runs, study.window));
        let shape_comparison =
            shape_runs.as_ref().map(|(k, runs)| compare_shape((learning_key, &learning_runs), (k, runs), study.trials, study.window));
        let paired: Vec<f64> = learning.per_run.iter().zip(&random.per_run).map(|(a, b)| a - b).collect();
        let [lo, hi] = mean_ci95(&paired);
        let column = |f: fn(&LabTrial) -> f64| mine.iter().map(|t| f(t)).collect::<Vec<f64>>();
        let stats = [column(|t| t.seen_h_mm), column(|t| t.seen_w_mm), column(|t| t.seen_l_mm)].map(|c| mean_var(&c));
        let first = mine.first();
        out.insert(
            name.clone(),
            LabObjectSummary {
                true_hwl_mm: first.map_or([f64::NAN; 3], |t| [t.true_h_mm, t.true_w_mm, t.true_l_mm]),
                seen_hwl_mm: stats.map(|s| s.0),
                seen_hwl_sd_mm: stats.map(|s| s.1.sqrt()),
                median_centroid_error_mm: median(mine.iter().filter_map(|t| t.centroid_error_mm).collect()),
                median_yaw_error_deg: median(mine.iter().filter_map(|t| t.yaw_error_deg).collect()),
                fit_failures: mine.iter().filter(|t| t.fitted == Some(false)).count(),
                difference: learning.cumulative - random.cumulative,
                difference_ci95: [lo, hi],
                paper: PAPER_CUMULATIVE.iter().find(|p| p.0 == name).map(|p| [p.1, p.2]),
                learning,
                random,
                learning_shape,
                shape_comparison,
            },
        );
    }
    LabSummary {
        seed: study.seed,
        runs: study.runs,
        trials: study.trials,
        window: study.window,
        objects: out,
        object_order: objects.to_vec(),
        wall_s,
        trials_per_s: trials.len() as f64 / wall_s.max(1e-9),
        resumed_jobs: 0,
        perception: study.perception,
        threads,
        merged_shards: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(run: u32, trial: u32, success: bool, condition: &str) -> LabTrial {
        LabTrial {
            object: "o".into(),
            condition: condition.into(),
            run,
            trial,
            true_h_mm: 40.0,
            true_w_mm: 60.0,
            true_l_mm: 100.0,
            seen_h_mm: 40.0,
            seen_w_mm: 60.0,
            seen_l_mm: 100.0,
            centroid_error_mm: Some(1.0),
            yaw_error_deg: Some(2.0),
            fitted: Some(true),
            theta_deg: 0.0,
            phi_deg: 0.0,
            predicted: 0.5,
            success,
            outcome: if success { "Success".into() } else { "EmptyClose".into() },
            eps1: None,
            eps2: None,
            concavity: None,
        }
    }

    #[test]
    fn windowed_hit_rate_and_cumulative_probability() {
        // Two runs of 4 trials, window 2: run 0 = 1100, run 1 = 0110.
        let study = LabStudy { runs: 2, trials: 4, window: 2, ..LabStudy::default() };
        let mut trials = Vec::new();
        for (run, pattern) in [(0, [true, true, false, false]), (1, [false, true, true, false])] {
            for (k, &s) in pattern.iter().enumerate() {
                trials.push(trial(run, k as u32, s, "ie_id3"));
                trials.push(trial(run, k as u32, k == 0, "random"));
            }
        }
        let s = summarize_lab(&study, &["o".into()], &trials, 1.0, 1);
        let o = &s.objects["o"];
        // Windows: run 0 → 1, .5, 0; run 1 → .5, 1, .5; mean → .75, .75, .25.
        assert_eq!(o.learning.hit_rate, vec![0.75, 0.75, 0.25]);
        assert_eq!(o.learning.cumulative, 0.5);
        assert_eq!(o.random.cumulative, 0.25);
        assert!((o.difference - 0.25).abs() < 1e-12);
        assert_eq!(o.learning.outcomes["Success"], 4);
        assert_eq!(s.trials_per_s, 16.0);
        // Both runs of the learner have 0.5: a zero-width interval.
        assert_eq!(o.learning.ci95, [0.5, 0.5]);
        // Paired differences 0.25 and 0.25: a zero-width interval at +0.25.
        assert_eq!(o.difference_ci95, [0.25, 0.25]);
    }

    #[test]
    fn the_shape_condition_is_a_third_job_per_object_and_run() {
        let study = LabStudy { runs: 2, ..LabStudy::default() };
        assert_eq!(study.condition_count(), 3);
        assert_eq!((0..3).map(|c| study.condition_key(c)).collect::<Vec<_>>(), ["ie_id3", "random", "ie_id3_shape"]);
        let jobs = study.jobs(2);
        assert_eq!(jobs.len(), 2 * 3 * 2);
        assert_eq!(jobs[4], LabJob { object: 0, condition: 2, run: 0 });
        assert!(study.is_shape_condition(2) && !study.is_shape_condition(0));
        let off = LabStudy { shape_comparison: false, ..study.clone() };
        assert_eq!((off.condition_count(), off.jobs(2).len()), (2, 8));
        // True perception has no shape attributes; a scene that already adds them leaves nothing to compare.
        let truth = LabStudy { perception: Perception::Truth, ..study.clone() };
        assert!(truth.check().unwrap_err().to_string().contains("shape_comparison"));
        assert!(LabStudy { shape_comparison: false, ..truth }.check().is_ok());
        let mut scene = SceneSpec::embedded();
        assert!(study.check_scene(&scene).is_ok());
        scene.scanner.attributes = PerceptAttributes::ExtentsAndShape;
        assert!(study.check_scene(&scene).unwrap_err().to_string().contains("scanner.attributes"));
        assert!(off.check_scene(&scene).is_ok());
    }

    #[test]
    fn a_study_written_without_the_shape_field_reads_back_without_it() {
        let off = LabStudy { shape_comparison: false, ..LabStudy::default() };
        let json = serde_json::to_string(&off).unwrap();
        assert!(!json.contains("shape_comparison"), "{json}");
        let back: LabStudy = serde_json::from_str(&json).unwrap();
        assert!(!back.shape_comparison);
        let on = serde_json::to_string(&LabStudy::default()).unwrap();
        assert!(on.contains("\"shape_comparison\":true"), "{on}");
    }

    #[test]
    fn prediction_interval_is_wider_by_the_square_root_of_one_plus_one_over_n() {
        // mean 2, s = 1, n = 3: 4.3027 · sqrt(4/3) = 4.9683.
        let [lo, hi] = prediction_interval95(&[1.0, 2.0, 3.0]);
        assert!((lo - (2.0 - 4.968_3)).abs() < 1e-3 && (hi - (2.0 + 4.968_3)).abs() < 1e-3);
    }

    #[test]
    fn epochs_depend_on_the_name_and_run_only() {
        // The run fills the low 16 bits; the name alone the high ones.
        assert_eq!(LabStudy::epoch_of("spool", 3) & 0xFFFF, 3);
        assert_eq!(LabStudy::epoch_of("spool", 3) >> 16, LabStudy::epoch_of("spool", 0) >> 16);
        assert_ne!(LabStudy::epoch_of("spool", 3), LabStudy::epoch_of("spool", 4));
        let names = crate::objects::PAPER_OBJECTS;
        let high: std::collections::BTreeSet<u32> = names.iter().map(|n| LabStudy::epoch_of(n, 0) >> 16).collect();
        assert_eq!(high.len(), names.len(), "the six objects' streams are distinct");
    }

    #[test]
    fn mean_interval_matches_the_t_table() {
        // mean 2, s = 1, n = 3: t(0.975, 2) = 4.3027, half-width 4.3027/sqrt(3) = 2.4841.
        let [lo, hi] = mean_ci95(&[1.0, 2.0, 3.0]);
        assert!((lo - (2.0 - 2.484_1)).abs() < 1e-3 && (hi - (2.0 + 2.484_1)).abs() < 1e-3);
    }
}
