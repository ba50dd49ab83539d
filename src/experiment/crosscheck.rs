//! Physics against the kinematic model: random boxes of the section 3.4 distribution,
//! random approaches in bands of φ, each tried in rapier and judged by the kinematic
//! oracle's default reading and by the width-aware clearance rule.

use crate::learn::Action;
use crate::objects::{ObjectSource, RandomBoxes};
use crate::oracle::{band_extent, GraspOracle, KinematicOracle, OracleReading, Perception, PhysicsOracle};
use crate::scene::Mount;
use crate::scene::SceneSpec;
use crate::seed::{Purpose, SeedStream};
use crate::shape::approach_rotation;
use nalgebra::Vector3;
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One compared trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossCheckRow {
    /// Index of the trial (its random stream).
    pub index: usize,
    /// The φ band, degrees.
    pub band_deg: [f64; 2],
    /// Box extents h, w, l, mm.
    pub hwl_mm: [f64; 3],
    /// θ, degrees.
    pub theta_deg: f64,
    /// φ, degrees.
    pub phi_deg: f64,
    /// The physics outcome (`Success` or the failure mode).
    pub physics: String,
    /// The kinematic oracle's verdict (default reading).
    pub kinematic: bool,
    /// The width-aware clearance rule's verdict.
    pub band_rule: bool,
    /// Projected extent along the closing axis, mm.
    pub extent_mm: f64,
    /// Extent within the band the fingers sweep (their width), mm.
    pub band_extent_mm: f64,
    /// How far the object was pushed before the close, mm.
    pub pushed_mm: f64,
    /// How far it turned before the close, degrees.
    pub pushed_yaw_deg: f64,
    /// Distance between the finger pads at the check, mm.
    pub final_gap_mm: f64,
    /// How far it turned while the fingers closed, degrees.
    pub turned_in_close_deg: f64,
    /// Whether the guarded approach stopped early.
    pub approach_stopped_early: bool,
    /// Wall time of the physics trial, ms.
    pub wall_ms: f64,
}

impl CrossCheckRow {
    /// Whether the object moved noticeably (5 mm or 5°) before the fingers closed.
    pub fn was_pushed(&self) -> bool {
        self.pushed_mm >= 5.0 || self.pushed_yaw_deg.abs() >= 5.0
    }
}

/// Agreement of a rule with physics in one band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Agreement {
    /// Trials.
    pub n: usize,
    /// Fraction where the rule and physics agree.
    pub agreement: f64,
    /// `[[rule ✓ physics ✓, rule ✓ physics ✗], [rule ✗ physics ✓, rule ✗ physics ✗]]`.
    pub confusion: [[usize; 2]; 2],
    /// Disagreements by (rule verdict, physics outcome).
    pub disagreements: BTreeMap<String, usize>,
}

/// Per band: the kinematic rule's and the band rule's agreement with physics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandSummary {
    /// The φ band, degrees.
    pub band_deg: [f64; 2],
    /// The kinematic oracle's default reading.
    pub kinematic: Agreement,
    /// The width-aware clearance.
    pub band_rule: Agreement,
    /// Physics outcomes by name.
    pub outcomes: BTreeMap<String, usize>,
}

/// Runs `per_band` trials in each φ band, in parallel on the current rayon pool.
pub fn cross_check(
    spec: &SceneSpec,
    mount: Mount,
    per_band: usize,
    bands: &[[f64; 2]],
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Vec<CrossCheckRow> {
    let trials = CrossCheckTrials::new(spec, mount, per_band, bands, seed);
    (0..trials.len())
        .into_par_iter()
        .map(|k| {
            let row = trials.run(k);
            progress();
            row
        })
        .collect()
}

/// The cross-check's trials as a list of independent jobs: trial `k` is in band
/// `k / per_band` and draws from the streams of index `k`, so any subset runs alone.
#[derive(Debug, Clone)]
pub struct CrossCheckTrials {
    physics: PhysicsOracle,
    kinematic: KinematicOracle,
    seeds: SeedStream,
    /// The band of each trial, in trial order.
    bands: Vec<[f64; 2]>,
}

impl CrossCheckTrials {
    /// `per_band` trials in each of `bands`, in scene `spec` with `mount`, from master seed `seed`.
    pub fn new(spec: &SceneSpec, mount: Mount, per_band: usize, bands: &[[f64; 2]], seed: u64) -> Self {
        CrossCheckTrials {
            physics: PhysicsOracle::new(spec.clone(), mount, Perception::Truth),
            kinematic: KinematicOracle::from_scene(spec, OracleReading::default()),
            seeds: SeedStream::new(seed),
            bands: bands.iter().flat_map(|&b| std::iter::repeat_n(b, per_band)).collect(),
        }
    }

    /// How many trials.
    pub fn len(&self) -> usize {
        self.bands.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.bands.is_empty()
    }

    /// Trial `index`, tried in rapier and judged by both rules.
    pub fn run(&self, index: usize) -> CrossCheckRow {
        let band = self.bands[index];
        let spec = &self.physics.spec;
        let half_band_mm = spec.gripper.finger_width_mm / 2.0;
        // One stream per purpose: changing how the object, the approach or the perception
        // is drawn never shifts the others.
        let stream = |purpose| self.seeds.stream(index as u64, purpose);
        let (mut objects, mut actions, mut oracle) = (stream(Purpose::Objects), stream(Purpose::Actions), stream(Purpose::Oracle));
        let object = RandomBoxes::default().next_object(&mut objects);
        let dims = object.dims;
        let theta = actions.random_range(0.0..90.0);
        let phi = actions.random_range(band[0]..band[1]);
        let action = Action(vec![theta, phi]);
        let sight = self.physics.perceive(&object, &mut oracle);
        let report = self.physics.trial(&object, &sight, &action);
        let k = self.kinematic.attempt(&object, &sight, &action, &mut oracle);
        // The gripper frame in the object frame (yaw 0): x closes, y is the band axis.
        let r = approach_rotation(0.0, theta, phi);
        let closing: Vector3<f64> = r * Vector3::x();
        let band_axis: Vector3<f64> = r * Vector3::y();
        let band_extent_mm = band_extent([dims.w_mm, dims.l_mm, dims.h_mm], &closing, &band_axis, half_band_mm);
        CrossCheckRow {
            index,
            band_deg: band,
            hwl_mm: [dims.h_mm, dims.w_mm, dims.l_mm],
            theta_deg: theta,
            phi_deg: phi,
            physics: report.outcome.name().to_string(),
            kinematic: k.outcome.is_success(),
            band_rule: band_extent_mm < spec.gripper.max_opening_mm,
            extent_mm: k.closing_extent_mm,
            band_extent_mm,
            pushed_mm: report.pushed_m * 1e3,
            pushed_yaw_deg: report.pushed_yaw_deg,
            turned_in_close_deg: report.turned_in_close_deg,
            final_gap_mm: report.final_gap_m * 1e3,
            approach_stopped_early: report.approach_stopped_early,
            wall_ms: report.wall_ms,
        }
    }
}

fn agreement(rows: &[&CrossCheckRow], rule: impl Fn(&CrossCheckRow) -> bool) -> Agreement {
    let mut confusion = [[0usize; 2]; 2];
    let mut disagreements = BTreeMap::new();
    for r in rows {
        let (says, real) = (rule(r), r.physics == "Success");
        confusion[usize::from(!says)][usize::from(!real)] += 1;
        if says != real {
            let squeezed = r.turned_in_close_deg.abs() >= 5.0;
            let pinched = r.final_gap_mm < r.hwl_mm[1].min(r.hwl_mm[2]) - 5.0;
            let cause = match (r.physics.as_str(), r.was_pushed(), r.approach_stopped_early) {
                ("Success", true, _) => "the object was pushed or turned into the grasp (≥ 5 mm or ≥ 5°) before the close",
                ("Success", false, _) if pinched => {
                    "the fingers pinched an edge or corner (pads closer than the box's narrow side less 5 mm)"
                }
                ("Success", false, _) if squeezed => "the closing fingers turned the object into line with the jaws (≥ 5°), then held it",
                ("Success", false, _) => "gripped where the rule sees too wide an extent",
                ("ApproachCollision", _, true) => "the guarded approach stopped on the object or the pad",
                ("Unreachable", _, _) => "the arm cannot reach the approach",
                ("ArmCollision", _, _) => "an arm link hit the table",
                _ => "other",
            };
            let key = format!("rule says {}, physics {}: {cause}", if says { "success" } else { "failure" }, r.physics);
            *disagreements.entry(key).or_insert(0) += 1;
        }
    }
    let n = rows.len();
    let agree = confusion[0][0] + confusion[1][1];
    Agreement { n, agreement: agree as f64 / n.max(1) as f64, confusion, disagreements }
}

/// Summaries per band.
pub fn summarize_cross_check(rows: &[CrossCheckRow], bands: &[[f64; 2]]) -> Vec<BandSummary> {
    bands
        .iter()
        .map(|&band| {
            let mine: Vec<&CrossCheckRow> = rows.iter().filter(|r| r.band_deg == band).collect();
            let mut outcomes = BTreeMap::new();
            for r in &mine {
                *outcomes.entry(r.physics.clone()).or_insert(0) += 1;
            }
            BandSummary {
                band_deg: band,
                kinematic: agreement(&mine, |r| r.kinematic),
                band_rule: agreement(&mine, |r| r.band_rule),
                outcomes,
            }
        })
        .collect()
}
