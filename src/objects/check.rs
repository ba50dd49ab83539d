//! One verdict line per mesh (`graspbench objects check`): `ok`, `warning: ...` or
//! `error: ...`, naming the file. A check never panics, whatever the bytes: a panic inside a
//! dependency becomes an error line.

use super::decompose::panic_text;
use super::read::Format;
use super::settle::{settle, SettleReport};
use super::{LoadOptions, MeshObject};
use crate::error::{Error, Result};
use crate::scene::SceneSpec;
use rayon::prelude::*;
use std::fmt;
use std::path::{Path, PathBuf};

/// How usable a mesh is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Loads, decomposes (and settles, if asked) with nothing to report.
    Ok,
    /// Usable, with problems worth knowing.
    Warning,
    /// Unusable.
    Error,
}

/// The verdict on one file.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckLine {
    /// The mesh (or orphan sidecar).
    pub path: PathBuf,
    /// The verdict.
    pub verdict: Verdict,
    /// What is wrong, or the object's summary.
    pub text: String,
}

impl fmt::Display for CheckLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let word = match self.verdict {
            Verdict::Ok => "ok",
            Verdict::Warning => "warning",
            Verdict::Error => "error",
        };
        write!(f, "{}: {word}: {}", self.path.display(), self.text)
    }
}

/// The mesh files (`.obj`, `.stl`, `.ply`, any case) in `dir`, by name; hidden files skipped.
pub fn mesh_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && Format::of(p).is_some() && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')))
        .collect();
    files.sort();
    Ok(files)
}

/// Whether `path` is a suite folder's `suite.toml` (not a sidecar).
fn is_suite_file(path: &Path) -> bool {
    path.file_name().is_some_and(|n| n == super::suite::SUITE_FILE)
}

/// Checks a mesh, a sidecar (its mesh) or every mesh in a folder, with the drop test on
/// `scene`'s pad if given. Errors only if `path` is missing or holds no mesh.
pub fn check_path(path: &Path, options: &LoadOptions, scene: Option<&SceneSpec>) -> Result<Vec<CheckLine>> {
    if path.is_dir() {
        let files = mesh_files(path)?;
        let mut orphans: Vec<CheckLine> = std::fs::read_dir(path)
            .map_err(|e| Error::io(path, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|x| x == "toml") && !is_suite_file(p) && !files.iter().any(|f| f.with_extension("toml") == *p)
            })
            .map(|p| CheckLine {
                text: "a sidecar with no mesh of the same name (.obj, .stl or .ply) beside it".into(),
                path: p,
                verdict: Verdict::Error,
            })
            .collect();
        if files.is_empty() && orphans.is_empty() {
            return Err(Error::Mesh { path: path.to_path_buf(), reason: "no meshes (.obj, .stl or .ply) in this folder".into() });
        }
        let mut lines: Vec<CheckLine> = files.par_iter().map(|f| check_file(f, options, scene)).collect();
        orphans.sort_by(|a, b| a.path.cmp(&b.path));
        lines.append(&mut orphans);
        return Ok(lines);
    }
    if !path.exists() {
        return Err(Error::Mesh { path: path.to_path_buf(), reason: "no such file or folder".into() });
    }
    if path.extension().is_some_and(|x| x == "toml") {
        return match super::Sidecar::load(path) {
            Ok(s) => Ok(vec![check_file(&path.with_file_name(&s.mesh), options, scene)]),
            Err(e) => Ok(vec![CheckLine { path: path.to_path_buf(), verdict: Verdict::Error, text: reason(&e, path) }]),
        };
    }
    Ok(vec![check_file(path, options, scene)])
}

/// Checks one mesh file.
pub fn check_file(path: &Path, options: &LoadOptions, scene: Option<&SceneSpec>) -> CheckLine {
    let run = std::panic::catch_unwind(|| {
        let object = MeshObject::load(path, options)?;
        let rest = scene.map(|s| settle(s, &object, 2.0));
        Ok::<_, Error>((object, rest))
    });
    let line = |verdict, text: String| CheckLine { path: path.to_path_buf(), verdict, text: text.replace(['\n', '\r'], " ") };
    let (object, rest) = match run {
        Ok(Ok(r)) => r,
        Ok(Err(e)) => return line(Verdict::Error, reason(&e, path)),
        Err(p) => return line(Verdict::Error, format!("internal failure: {}", panic_text(&*p))),
    };
    let mut summary = summary(&object);
    let mut warnings = object.warnings.clone();
    if let Some(r) = rest {
        settle_verdict(&r, &mut summary, &mut warnings);
    }
    if warnings.is_empty() {
        line(Verdict::Ok, summary)
    } else {
        line(Verdict::Warning, format!("{} [{summary}]", warnings.join("; ")))
    }
}

/// What the drop test says, judged as a trial meets the object: at rest over the span of a
/// trial that needs it still is fine (a later roll is noted: the trial never sees it), moving
/// in that span is a warning.
fn settle_verdict(r: &SettleReport, summary: &mut String, warnings: &mut Vec<String>) {
    let [from, to] = r.trial_window_s;
    if r.settled {
        summary.push_str(&format!(", rests tilted {:.1} deg after {:.2} s", r.tilt_deg, r.rest_time_s));
    } else if r.still_for_a_trial() {
        summary.push_str(&format!(
            ", at rest through a trial's approach ({from:.2}-{to:.2} s), then moves: up to {:.1} mm/s and {:.1} deg/s in the last 0.5 s of 2 s \
             (a round section resting on an edge rolls once disturbed; a flat facet at its bottom keeps it still)",
            r.late_max_speed_mm_s, r.late_max_spin_deg_s
        ));
    } else {
        warnings.push(format!(
            "does not come to rest on the pad: up to {:.1} mm/s and {:.1} deg/s while a trial approaches it ({from:.2}-{to:.2} s), \
             {:.1} mm/s and {:.1} deg/s in the last 0.5 s of 2 s",
            r.trial_max_speed_mm_s, r.trial_max_spin_deg_s, r.late_max_speed_mm_s, r.late_max_spin_deg_s
        ));
    }
}

/// The reason of an error, without the file name when it is the checked file's.
fn reason(e: &Error, path: &Path) -> String {
    match e {
        Error::Mesh { path: p, reason } if p == path => reason.clone(),
        other => other.to_string(),
    }
}

/// `stapler: 40 x 40 x 150 mm (h x w x l), 0.250 kg, 612 triangles, 3 hulls (hull/mesh volume 1.01)`.
fn summary(o: &MeshObject) -> String {
    let [h, w, l] = o.mesh.stats.hwl_mm();
    let r = &o.decomposition.report;
    let ratio = if o.mesh.stats.closed && r.volume_ratio.is_finite() {
        format!("{:.2}, its convex hull {:.2}", r.volume_ratio, r.convex_hull_ratio)
    } else {
        "n/a: open surface".into()
    };
    let mut s = format!(
        "{}: {h:.1} x {w:.1} x {l:.1} mm (h x w x l), {:.3} kg, friction {}, {} triangles, {} hull{} (hull/mesh volume {ratio}){}",
        o.sidecar.name,
        o.mass_kg,
        o.sidecar.friction,
        o.mesh.stats.triangles,
        r.hulls,
        if r.hulls == 1 { "" } else { "s" },
        if r.from_cache { ", cached" } else { "" }
    );
    for n in &o.notes {
        s.push_str(&format!("; {n}"));
    }
    if let Some(n) = &r.cache_note {
        s.push_str(&format!("; {n}"));
    }
    s
}
