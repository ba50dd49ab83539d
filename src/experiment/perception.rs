//! The perception study: how far the scan percept can be trusted. Each object is scanned on
//! the pad at yaws 0°, 7.5°, …, 90° with several noise seeds, exactly as `graspbench scan`
//! scans it (seed s is `scan --seed s`), and its perceived overall extents are compared with
//! the true ones: their error, and their spread over yaws and seeds, which is the noise floor
//! every scan-perceiving learner faces.
//!
//! **The criteria** (issue 14): every perceived extent within max(5%, 3 mm) of the true
//! overall extent, and the spread, the standard deviation over all yaws and seeds, at most
//! 3% of it. The table also gives the range (max − min) and the superquadric's own extents.

use crate::error::{Error, Result};
use crate::objects::TableObject;
use crate::scan::{no_percept_reason, perceive};
use crate::scene::{Placement, SceneSpec};
use crate::seed::{Purpose, SeedStream};
use crate::shape::{axis_angle, yaw_of};
use crate::trial::PreparedTrial;
use serde::{Deserialize, Serialize};

/// The study as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionStudy {
    /// Yaws scanned, degrees: 0, `yaw_step_deg`, … up to `yaw_max_deg`.
    pub yaw_step_deg: f64,
    /// The last yaw, degrees.
    pub yaw_max_deg: f64,
    /// Noise seeds per yaw (seed s draws as `graspbench scan --seed s`).
    pub seeds: Vec<u64>,
    /// Allowed error of an extent, percent of the true one...
    pub tolerance_pct: f64,
    /// ...or this many mm, whichever is larger.
    pub tolerance_mm: f64,
    /// Allowed spread (standard deviation over yaws and seeds), percent of the true extent.
    pub spread_pct: f64,
}

impl Default for PerceptionStudy {
    fn default() -> Self {
        PerceptionStudy {
            yaw_step_deg: 7.5,
            yaw_max_deg: 90.0,
            seeds: vec![1, 2, 3],
            tolerance_pct: 5.0,
            tolerance_mm: 3.0,
            spread_pct: 3.0,
        }
    }
}

/// One scan of the study (a row of `scans.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionScan {
    /// The object's name.
    pub object: String,
    /// Its yaw on the pad, degrees.
    pub yaw_deg: f64,
    /// The noise seed.
    pub seed: u64,
    /// The true overall extents (h, w, l), mm.
    pub true_hwl_mm: [f64; 3],
    /// The perceived extents (the enclosing extents in the fitted frame), mm; `None`: no
    /// percept (see `failure`).
    pub hwl_mm: Option<[f64; 3]>,
    /// The fitted superquadric's own canonical extents, mm.
    pub superquadric_hwl_mm: Option<[f64; 3]>,
    /// The superquadric's ε1, ε2.
    pub eps: Option<[f64; 2]>,
    /// The concavity measure.
    pub concavity: Option<f64>,
    /// Angle between the perceived and the true w axis, degrees (0–90).
    pub yaw_error_deg: Option<f64>,
    /// Object points after range processing.
    pub points: usize,
    /// Why there is no percept.
    pub failure: Option<String>,
}

/// One object's line of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionObjectSummary {
    /// The object's name.
    pub object: String,
    /// The true overall extents (h, w, l), mm.
    pub true_hwl_mm: [f64; 3],
    /// Scans taken, and how many gave no percept.
    pub scans: usize,
    /// See `scans`.
    pub failed: usize,
    /// The first failure's reason.
    pub failure: Option<String>,
    /// Mean perceived (h, w, l), mm.
    pub mean_hwl_mm: [f64; 3],
    /// Standard deviation over yaws and seeds, percent of the true extent.
    pub spread_pct: [f64; 3],
    /// max − min over yaws and seeds, mm.
    pub range_mm: [f64; 3],
    /// The largest error against the true extent, mm (signed: perceived − true).
    pub worst_error_mm: [f64; 3],
    /// The largest |error|, percent of the true extent.
    pub worst_error_pct: [f64; 3],
    /// Mean of the superquadric's own (h, w, l), mm.
    pub superquadric_mean_hwl_mm: [f64; 3],
    /// Mean ε1, ε2 and their standard deviations.
    pub eps_mean: [f64; 2],
    /// See `eps_mean`.
    pub eps_sd: [f64; 2],
    /// Mean concavity and its standard deviation.
    pub concavity_mean: f64,
    /// See `concavity_mean`.
    pub concavity_sd: f64,
    /// The largest w-axis error, degrees.
    pub worst_yaw_error_deg: f64,
    /// Every extent of every scan within the tolerance (and no scan failed).
    pub accurate: bool,
    /// Every extent's spread within `spread_pct`.
    pub steady: bool,
}

/// The study's summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionSummary {
    /// The study.
    pub study: PerceptionStudy,
    /// One line per object, in the study's order.
    pub objects: Vec<PerceptionObjectSummary>,
    /// Every object accurate and steady.
    pub passed: bool,
    /// Wall time of the scans, s (under whatever else the machine ran).
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
}

impl PerceptionStudy {
    /// Rejects configurations that cannot run, naming the field.
    pub fn check(&self) -> Result<()> {
        let bad =
            |name: &str, value: String, expected: &str| Err(Error::InvalidParam { name: name.into(), value, expected: expected.into() });
        if !(self.yaw_step_deg.is_finite() && self.yaw_step_deg > 0.0) {
            return bad("yaw_step_deg", self.yaw_step_deg.to_string(), "a positive angle");
        }
        if !(self.yaw_max_deg.is_finite() && (0.0..=360.0).contains(&self.yaw_max_deg)) {
            return bad("yaw_max_deg", self.yaw_max_deg.to_string(), "an angle from 0 to 360");
        }
        if self.yaws().len() > 10_000 {
            return bad("yaw_step_deg", self.yaw_step_deg.to_string(), "a step giving at most 10,000 yaws");
        }
        if self.seeds.is_empty() {
            return bad("seeds", "none".into(), "at least one seed");
        }
        for (name, v) in [("tolerance_pct", self.tolerance_pct), ("tolerance_mm", self.tolerance_mm), ("spread_pct", self.spread_pct)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v.to_string(), "a number of 0 or more");
            }
        }
        Ok(())
    }

    /// The yaws, degrees.
    pub fn yaws(&self) -> Vec<f64> {
        let n = (self.yaw_max_deg / self.yaw_step_deg + 1e-9).floor() as usize;
        (0..=n).map(|k| k as f64 * self.yaw_step_deg).collect()
    }

    /// Every (object index, yaw, seed) scan, object by object, then yaw, then seed.
    pub fn jobs(&self, objects: usize) -> Vec<(usize, f64, u64)> {
        let yaws = self.yaws();
        (0..objects).flat_map(|o| yaws.iter().flat_map(move |&y| self.seeds.iter().map(move |&s| (o, y, s)))).collect()
    }

    /// The allowed error of an extent of `true_mm`, mm.
    pub fn tolerance_of(&self, true_mm: f64) -> f64 {
        (self.tolerance_pct / 100.0 * true_mm).max(self.tolerance_mm)
    }
}

/// Scans `object` at `yaw_deg` with noise seed `seed` in scene `spec`, settled as a trial
/// settles it, as `graspbench scan` does. An error only when the sweep cannot run; a scan with
/// no percept is a row with its reason.
pub fn scan_once(spec: &SceneSpec, object: &TableObject, yaw_deg: f64, seed: u64) -> Result<PerceptionScan> {
    let geometry = object.geometry.clone().unwrap_or_else(|| {
        let d = object.dims;
        std::sync::Arc::new(crate::scene::Primitive::Box { h: d.h_mm / 1e3, w: d.w_mm / 1e3, l: d.l_mm / 1e3 })
    });
    let prepared = PreparedTrial::new(spec, geometry.as_ref(), &Placement { xy_m: [0.0, 0.0], yaw_rad: yaw_deg.to_radians() });
    let mut rng = SeedStream::new(seed).stream(0, Purpose::Oracle);
    let seen = perceive(prepared.scene(), spec, &mut rng)?;
    let truth = geometry.extents();
    let true_yaw = yaw_of(&prepared.scene().object_pose());
    let percept = seen.percept();
    let failure = match (&seen.fit, &percept) {
        (Err(e), _) => Some(no_percept_reason(&object.name, truth, spec.scanner.resolution_m, seen.points.eroded.len(), e)),
        (Ok(_), None) => Some(format!("{}: too few object points to enclose", object.name)),
        _ => None,
    };
    // The true w axis is the object's x axis, or its y axis where that is the shorter one.
    let true_w_yaw = if truth[1] <= truth[2] { true_yaw } else { true_yaw + std::f64::consts::FRAC_PI_2 };
    Ok(PerceptionScan {
        object: object.name.to_string(),
        yaw_deg,
        seed,
        true_hwl_mm: truth.map(|v| v * 1e3),
        hwl_mm: percept.map(|p| p.hwl_mm),
        superquadric_hwl_mm: percept.map(|p| p.superquadric_hwl_mm),
        eps: percept.map(|p| p.eps),
        concavity: percept.map(|p| p.concavity),
        yaw_error_deg: percept.map(|p| axis_angle(p.frame.w_yaw_rad - true_w_yaw).abs().to_degrees()),
        points: seen.points.eroded.len(),
        failure,
    })
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The sample standard deviation (0 for fewer than two values).
fn sd(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

/// One object's line from its scans (at least one).
pub fn summarize_object(study: &PerceptionStudy, scans: &[PerceptionScan]) -> PerceptionObjectSummary {
    let truth = scans[0].true_hwl_mm;
    let ok: Vec<&PerceptionScan> = scans.iter().filter(|s| s.hwl_mm.is_some()).collect();
    let column = |f: &dyn Fn(&PerceptionScan) -> Option<f64>| -> Vec<f64> { ok.iter().filter_map(|s| f(s)).collect() };
    let per_axis = |k: usize| column(&|s| s.hwl_mm.map(|h| h[k]));
    let sq_axis = |k: usize| column(&|s| s.superquadric_hwl_mm.map(|h| h[k]));
    let extents: [Vec<f64>; 3] = std::array::from_fn(per_axis);
    let worst = |k: usize| extents[k].iter().map(|v| v - truth[k]).fold(0.0, |a: f64, e| if e.abs() > a.abs() { e } else { a });
    let worst_error_mm: [f64; 3] = std::array::from_fn(worst);
    let accurate =
        ok.len() == scans.len() && (0..3).all(|k| extents[k].iter().all(|v| (v - truth[k]).abs() <= study.tolerance_of(truth[k])));
    let spread_pct: [f64; 3] = std::array::from_fn(|k| 100.0 * sd(&extents[k]) / truth[k]);
    let eps = |k: usize| column(&|s| s.eps.map(|e| e[k]));
    let range = |v: &[f64]| v.iter().fold(f64::NEG_INFINITY, |a, b| a.max(*b)) - v.iter().fold(f64::INFINITY, |a, b| a.min(*b));
    let concavity = column(&|s| s.concavity);
    PerceptionObjectSummary {
        object: scans[0].object.clone(),
        true_hwl_mm: truth,
        scans: scans.len(),
        failed: scans.len() - ok.len(),
        failure: scans.iter().find_map(|s| s.failure.clone()),
        mean_hwl_mm: std::array::from_fn(|k| mean(&extents[k])),
        spread_pct,
        range_mm: std::array::from_fn(|k| if extents[k].is_empty() { 0.0 } else { range(&extents[k]) }),
        worst_error_mm,
        worst_error_pct: std::array::from_fn(|k| 100.0 * worst_error_mm[k].abs() / truth[k]),
        superquadric_mean_hwl_mm: std::array::from_fn(|k| mean(&sq_axis(k))),
        eps_mean: [mean(&eps(0)), mean(&eps(1))],
        eps_sd: [sd(&eps(0)), sd(&eps(1))],
        concavity_mean: mean(&concavity),
        concavity_sd: sd(&concavity),
        worst_yaw_error_deg: column(&|s| s.yaw_error_deg).into_iter().fold(0.0, f64::max),
        accurate,
        steady: !ok.is_empty() && spread_pct.iter().all(|s| *s <= study.spread_pct),
    }
}

/// The study's summary from its scans in [`PerceptionStudy::jobs`] order.
pub fn summarize_perception(study: &PerceptionStudy, scans: &[PerceptionScan], wall_s: f64, threads: usize) -> PerceptionSummary {
    let mut names: Vec<&str> = Vec::new();
    for s in scans {
        if !names.contains(&s.object.as_str()) {
            names.push(&s.object);
        }
    }
    let objects: Vec<PerceptionObjectSummary> = names
        .iter()
        .map(|n| scans.iter().filter(|s| s.object == *n).cloned().collect::<Vec<_>>())
        .map(|of| summarize_object(study, &of))
        .collect();
    let passed = !objects.is_empty() && objects.iter().all(|o| o.accurate && o.steady);
    PerceptionSummary { study: study.clone(), objects, passed, wall_s, threads }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(yaw: f64, seed: u64, hwl: Option<[f64; 3]>) -> PerceptionScan {
        PerceptionScan {
            object: "block".into(),
            yaw_deg: yaw,
            seed,
            true_hwl_mm: [40.0, 50.0, 100.0],
            hwl_mm: hwl,
            superquadric_hwl_mm: hwl,
            eps: hwl.map(|_| [0.1, 0.1]),
            concavity: hwl.map(|_| 0.0),
            yaw_error_deg: hwl.map(|_| 0.5),
            points: 100,
            failure: hwl.is_none().then(|| "too small".into()),
        }
    }

    #[test]
    fn yaws_and_jobs_cover_the_grid() {
        let s = PerceptionStudy::default();
        assert_eq!(s.yaws().len(), 13);
        assert_eq!(s.yaws()[12], 90.0);
        assert_eq!(s.jobs(6).len(), 6 * 13 * 3);
        assert_eq!(s.jobs(2)[39], (1, 0.0, 1));
        // 5% of 40 mm is 2 mm: the 3 mm floor holds; 5% of 100 mm is 5 mm.
        assert_eq!(s.tolerance_of(40.0), 3.0);
        assert_eq!(s.tolerance_of(100.0), 5.0);
        assert!(PerceptionStudy { seeds: vec![], ..s.clone() }.check().unwrap_err().to_string().contains("seeds"));
        assert!(PerceptionStudy { yaw_step_deg: 0.0, ..s }.check().is_err());
    }

    #[test]
    fn the_summary_measures_error_and_spread() {
        let study = PerceptionStudy::default();
        // l: 100 and 104 mm: sd 2√2 = 2.83 mm = 2.83% of 100; worst error +4 mm, within 5 mm.
        let scans = vec![scan(0.0, 1, Some([40.0, 50.0, 100.0])), scan(7.5, 1, Some([40.0, 50.0, 104.0]))];
        let o = summarize_object(&study, &scans);
        assert!((o.spread_pct[2] - 8f64.sqrt()).abs() < 1e-9, "{:?}", o.spread_pct);
        assert_eq!(o.worst_error_mm, [0.0, 0.0, 4.0]);
        assert!(o.accurate && o.steady);
        // A third at 106 mm: error 6 mm > 5 mm; sd of (100, 104, 106) = 3.06 mm > 3%.
        let mut more = scans.clone();
        more.push(scan(15.0, 1, Some([40.0, 50.0, 106.0])));
        let o = summarize_object(&study, &more);
        assert!(!o.accurate && !o.steady);
        // A failed scan fails the object, and its reason is kept.
        let mut failed = scans;
        failed.push(scan(15.0, 1, None));
        let o = summarize_object(&study, &failed);
        assert!(!o.accurate && o.failed == 1 && o.failure.as_deref() == Some("too small"));
        let s = summarize_perception(&study, &failed, 1.0, 1);
        assert!(!s.passed && s.objects.len() == 1);
    }
}
