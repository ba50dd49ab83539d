//! A trial's replay as files: the JSON document (`kind: trial`) that `trial --replay` writes
//! and the converter reads, the SVG strip beside it and, on request, the Rerun recording.
//! The studies (`--replay-dir DIR`) write each recorded trial as
//! `DIR/<job>-<index>-<outcome>.{json,svg[,rrd]}`: the job's name as in a shard's `jobs/`,
//! the trial's index among its job's records and its outcome in snake case, so the replays
//! of every shard of a run go into one folder without colliding.

use super::recording::{python, write_rrds};
use super::replay_svg::write_strip;
use crate::error::{Error, Result};
use crate::files::write_atomic;
use crate::oracle::RecordedTrial;
use crate::scene::SceneSpec;
use crate::trial::{snake_case, Replay, TrialReport};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which files a study writes per recorded trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ReplayFormat {
    /// The replay's JSON and its SVG strip.
    #[default]
    Json,
    /// Those and a Rerun recording (`.rrd`), converted by Python with rerun-sdk.
    Rrd,
}

/// A trial's replay document: the scene's shapes, what the trial was (`trial`: the object,
/// the action and, in a study, the trial's identity), its report, the meshes and the frames.
pub fn trial_json(spec: &SceneSpec, object: &str, trial: serde_json::Value, report: &TrialReport, replay: &Replay) -> serde_json::Value {
    let g = &spec.gripper;
    serde_json::json!({
        "kind": "trial",
        "dt_s": spec.integration.dt_s,
        "pose_format": "[x, y, z, qw, qx, qy, qz] in metres, world frame (z up, table top z = 0)",
        "shapes": {
            "object": object,
            "foam_size_m": spec.foam.size_m,
            "palm_size_m": g.palm_size_mm.map(|v| v * 1e-3),
            "finger_size_m": [g.finger_thickness_mm * 1e-3, g.finger_width_mm * 1e-3, g.finger_length_mm * 1e-3],
        },
        "trial": trial,
        "report": report,
        "meshes": replay.meshes,
        "frames": replay.frames,
    })
}

/// Writes `doc` (a [`trial_json`]) to `path` atomically.
pub fn write_replay_json(path: &Path, doc: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string(doc).map_err(|e| Error::Results { path: path.to_path_buf(), reason: e.to_string() })?;
    write_atomic(path, text.as_bytes())
}

/// Who a study's recorded trial is: its job, and what the replay's `trial` block says of it.
#[derive(Debug, Clone)]
pub struct ReplayJob<'a> {
    /// The study (`lab`, `sim`, `bench`).
    pub study: &'a str,
    /// The job's name (`o2-c0-r0`, `l1-e3`): the first part of the file names.
    pub name: &'a str,
    /// The learner's key.
    pub learner: &'a str,
    /// The epoch (the laboratory: the run).
    pub epoch: u32,
}

/// The file stem of trial `index` of job `job` that ended in `outcome` (an outcome name).
///
/// ```
/// use graspbench::report::replays::replay_stem;
/// assert_eq!(replay_stem("o2-c0-r0", 7, "ApproachCollision"), "o2-c0-r0-7-approach_collision");
/// ```
pub fn replay_stem(job: &str, index: u32, outcome: &str) -> String {
    format!("{job}-{index}-{}", snake_case(outcome))
}

/// Writes the trials one job recorded into `dir` (created if missing) as `format` asks, in
/// the scene `spec`, and returns the files written. With [`ReplayFormat::Rrd`] one Python
/// process converts the job's replays ([`python`] names the interpreter).
pub fn write_job_replays(
    dir: &Path,
    spec: &SceneSpec,
    job: &ReplayJob,
    trials: &[RecordedTrial],
    format: ReplayFormat,
) -> Result<Vec<PathBuf>> {
    if trials.is_empty() {
        return Ok(Vec::new());
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    let mut conversions = Vec::new();
    for t in trials {
        let stem = dir.join(replay_stem(job.name, t.index, t.report.outcome.name()));
        let json = stem.with_extension("json");
        let identity = serde_json::json!({
            "study": job.study,
            "job": job.name,
            "index": t.index,
            "learner": job.learner,
            "epoch": job.epoch,
            "object": t.object,
            "percept": t.percept.0,
            "action": t.action.0,
            "outcome": t.report.outcome.name(),
        });
        write_replay_json(&json, &trial_json(spec, &t.object, identity, &t.report, &t.replay))?;
        let svg = stem.with_extension("svg");
        write_strip(&svg, &t.replay.meshes, &t.replay.frames)?;
        if format == ReplayFormat::Rrd {
            conversions.push((json.clone(), stem.with_extension("rrd")));
        }
        written.extend([json, svg]);
    }
    if !conversions.is_empty() {
        write_rrds(&python(), &conversions)?;
        written.extend(conversions.into_iter().map(|(_, rrd)| rrd));
    }
    Ok(written)
}
