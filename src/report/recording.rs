//! Rerun recordings (`.rrd`) of a trial's replay and of a scan. The crate writes what a
//! recording shows as plain JSON (the replay: [`crate::trial::Replay`]; the scan:
//! [`scan_json`]); the converter `python/graspbench/recording.py`, embedded here, turns
//! that into a recording with the Python `rerun-sdk`. So a recording costs a user one
//! `pip install` and costs CI no Rust build of the Rerun SDK (415 crates, 14 minutes on two
//! cores), and the converter needs nothing of graspbench's own: it runs on any interpreter
//! that has `rerun-sdk` and numpy.

use crate::error::{Error, Result};
use crate::scan::Perceived;
use crate::scene::{shape_meshes, Scene};
use crate::shape::SuperquadricFit;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// The `rerun-sdk` the converter is written and tested against (its `rerun rrd verify` and
/// `rrd print` read the recordings back in the tests).
pub const RERUN_SDK: &str = "rerun-sdk==0.36.3";

/// The environment variable naming the Python interpreter that runs the converter
/// (default `python3`).
pub const PYTHON_ENV: &str = "GRASPBENCH_PYTHON";

/// The converter's source: `python/graspbench/recording.py`, run with `python -c`.
const CONVERTER: &str = include_str!("../../python/graspbench/recording.py");

/// The converter's exit code when `rerun` or numpy cannot be imported.
const EXIT_MISSING_SDK: i32 = 3;

/// Whether `path` asks for a Rerun recording (`.rrd`, any case) rather than JSON.
pub fn is_recording(path: &Path) -> bool {
    path.extension().and_then(|x| x.to_str()).is_some_and(|x| x.eq_ignore_ascii_case("rrd"))
}

/// The interpreter that runs the converter: `$GRASPBENCH_PYTHON`, or `python3`.
pub fn python() -> String {
    std::env::var(PYTHON_ENV).unwrap_or_else(|_| "python3".to_string())
}

/// Converts the JSON written at `json` (a trial's replay or a scan) into the recording `rrd`
/// with the embedded converter run by the interpreter `python` (see [`python`]), and returns
/// the conversion's wall time, s. The recording appears whole or not at all (the converter
/// writes a hidden file and renames it).
pub fn write_rrd(python: &str, json: &Path, rrd: &Path) -> Result<f64> {
    write_rrds(python, &[(json.to_path_buf(), rrd.to_path_buf())])
}

/// [`write_rrd`] for several (JSON, recording) pairs in one Python process (the interpreter's
/// start and the SDK's import are most of a conversion's time). An error names the first
/// recording of the batch.
pub fn write_rrds(python: &str, pairs: &[(PathBuf, PathBuf)]) -> Result<f64> {
    let Some((_, first)) = pairs.first() else { return Ok(0.0) };
    let fail = |reason: String| Error::Recording { path: first.clone(), reason };
    let started = Instant::now();
    // `-c` passes the script as an argument: no pipe the interpreter could close early.
    let out = Command::new(python)
        .arg("-c")
        .arg(CONVERTER)
        .args(pairs.iter().flat_map(|(json, rrd)| [json.as_os_str(), rrd.as_os_str()]))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| fail(no_interpreter(python, &e)))?;
    let stderr = String::from_utf8_lossy(&out.stderr).trim().to_string();
    match out.status.code() {
        Some(0) => Ok(started.elapsed().as_secs_f64()),
        Some(EXIT_MISSING_SDK) => Err(fail(no_sdk(python, &stderr))),
        _ => Err(fail(format!("the converter failed with {}: {stderr}", out.status))),
    }
}

/// Checks before a study runs that the interpreter `python` can write the recordings into
/// `dir` (it imports the Rerun SDK and numpy), so a missing SDK fails at once, not after the
/// study.
pub fn check_python(python: &str, dir: &Path) -> Result<()> {
    let fail = |reason: String| Error::Recording { path: dir.to_path_buf(), reason };
    let out = Command::new(python)
        .arg("-c")
        .arg("import numpy, rerun")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| fail(no_interpreter(python, &e)))?;
    if out.status.success() {
        return Ok(());
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    Err(fail(no_sdk(python, stderr.trim().lines().last().unwrap_or(""))))
}

/// Why the interpreter did not start, and what to do.
fn no_interpreter(python: &str, e: &std::io::Error) -> String {
    format!("cannot run the Python interpreter '{python}' ({e}): install Python 3 and `pip install {RERUN_SDK}`, or set {PYTHON_ENV} to an interpreter that has it")
}

/// Why the interpreter cannot convert (`detail`: its import error), and what to install.
fn no_sdk(python: &str, detail: &str) -> String {
    format!("'{python}' cannot import the Rerun SDK ({detail}): `pip install {RERUN_SDK}` into it, or set {PYTHON_ENV} to an interpreter that has it")
}

/// What a scan's recording shows, as JSON for the converter: the range image (heights, m,
/// `null` where nothing was measured), the measured and the used points, the object's true
/// surface where it settled, and the fitted superquadric as a mesh (absent if the fit failed,
/// with the reason).
pub fn scan_json(scene: &Scene, perceived: &Perceived, object: &str, yaw_deg: f64) -> serde_json::Value {
    let image = &perceived.scan.image;
    let heights: Vec<Vec<Option<f64>>> =
        (0..image.n_y).map(|iy| (0..image.n_x).map(|ix| image.get(ix, iy).map(|p| p.z)).collect()).collect();
    let xyz = |points: &[nalgebra::Point3<f64>]| points.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>();
    let surface = scene.object_visual.unwrap_or(scene.object.1);
    let object_meshes = scene.world.colliders.get(surface).map_or_else(Vec::new, |c| shape_meshes(c.shape(), c.position()));
    let fit = match &perceived.fit {
        Ok(fit) => fit_json(fit),
        Err(e) => serde_json::json!({ "error": e.to_string() }),
    };
    serde_json::json!({
        "kind": "scan",
        "object": object,
        "yaw_deg": yaw_deg,
        "range_image": {
            "n_x": image.n_x, "n_y": image.n_y, "resolution_m": image.resolution_m, "origin_m": image.origin_m,
            "heights_m": heights,
        },
        "points_raw_m": xyz(&perceived.points.raw),
        "points_used_m": xyz(&perceived.points.subsampled),
        "object_meshes": object_meshes,
        "fit": fit,
    })
}

/// A fit's parameters and its surface as a mesh (world frame).
fn fit_json(fit: &SuperquadricFit) -> serde_json::Value {
    let (vertices, triangles) = fit.superquadric().surface_mesh(24, 48);
    let vertices: Vec<[f64; 3]> = vertices.iter().map(|p| [p.x, p.y, p.z]).collect();
    serde_json::json!({
        "a": fit.a, "eps": fit.eps, "translation": fit.translation, "rotation_wxyz": fit.rotation_wxyz, "hwl": fit.hwl,
        "mesh": { "vertices": vertices, "triangles": triangles },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rrd_by_extension() {
        assert!(is_recording(Path::new("a/trial.rrd")) && is_recording(Path::new("T.RRD")));
        assert!(!is_recording(Path::new("trial.json")) && !is_recording(Path::new("rrd")));
    }

    #[test]
    fn the_converter_and_the_tests_pin_this_rerun_sdk() {
        assert!(CONVERTER.contains(&format!("RERUN_SDK = \"{RERUN_SDK}\"")));
        assert!(include_str!("../../scripts/test").contains(RERUN_SDK));
    }

    #[test]
    fn a_missing_interpreter_says_what_to_install() {
        let e = write_rrd("/nonexistent/python3", Path::new("t.json"), Path::new("t.rrd")).unwrap_err().to_string();
        assert!(e.starts_with("recording t.rrd: cannot run the Python interpreter '/nonexistent/python3'"), "{e}");
        assert!(e.contains("pip install rerun-sdk==0.36.3") && e.contains("GRASPBENCH_PYTHON"), "{e}");
    }

    #[test]
    fn a_failing_converter_is_an_error_with_its_status() {
        // `false` ignores its arguments and exits 1: the converter's failure, not a missing SDK.
        let e = write_rrd("false", Path::new("t.json"), Path::new("t.rrd")).unwrap_err().to_string();
        assert!(e.starts_with("recording t.rrd: the converter failed with exit status: 1"), "{e}");
    }
}
