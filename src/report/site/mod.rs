//! The benchmark's static website (`graspbench site`): from run folders, an index of the
//! tasks (a suite task's objects as thumbnails drawn from their meshes), per task its
//! leaderboard, per learner its scores, curve, per-split and per-object results and failure
//! modes, per object of a suite task its view, difficulty and who grasps it, and per study run
//! (`paper …`) its report's figures. Plain HTML files with
//! relative links: they open from `file://` or any static host, read in full without
//! JavaScript (the one script sorts tables), and every number is read from the runs' files.

pub use html::{esc, slug};
pub use model::{read_runs, SiteRuns, StudyRun, TaskRuns};
pub use replays::{find_replays, Replay, VIEWER_FILES};

mod html;
mod index;
mod learner_page;
mod mesh_view;
mod model;
mod objects;
mod replays;
mod study_page;
mod task_page;
mod trials;

use crate::error::{Error, Result};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// What [`build_site`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteReport {
    /// The site's folder.
    pub out: PathBuf,
    /// The HTML pages written.
    pub pages: usize,
    /// Every file written, bytes in all.
    pub bytes: u64,
}

/// What goes into the site beside the runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SiteOptions {
    /// Replay folders (a study's `--replay-dir`), each with an index page and a page per trial.
    pub replays: Vec<PathBuf>,
    /// The folder holding Rerun's web viewer ([`VIEWER_FILES`], the `static/` folder of the
    /// `rerun-notebook` wheel of the release that wrote the recordings), vendored into the
    /// site; without it the replays show their SVG strips only.
    pub viewer: Option<PathBuf>,
}

/// Renders the site of `runs` (benchmark run folders, grouped by task definition, and study
/// run folders) into `out`, replacing the files it writes there.
pub fn build_site(runs: &[PathBuf], out: &Path) -> Result<SiteReport> {
    build_site_with(runs, out, &SiteOptions::default())
}

/// [`build_site`] with replays and the viewer.
pub fn build_site_with(runs: &[PathBuf], out: &Path, options: &SiteOptions) -> Result<SiteReport> {
    let site = read_runs(runs)?;
    let mut w = SiteWriter { out: out.to_path_buf(), pages: 0, bytes: 0, written: BTreeSet::new() };
    w.file("assets/site.css", html::CSS.as_bytes())?;
    w.file("assets/sort.js", html::SORT_JS.as_bytes())?;
    if let Some(viewer) = &options.viewer {
        replays::vendor_viewer(&mut w, viewer)?;
    }
    let mut object_sets = Vec::new();
    for task in &site.tasks {
        let objects = objects::prepare(&mut w, task)?;
        task_page::write(&mut w, task)?;
        for row in &task.board.rows {
            learner_page::write(&mut w, task, objects.as_ref(), row)?;
        }
        if let Some(set) = &objects {
            objects::write_pages(&mut w, task, set)?;
        }
        object_sets.push(objects);
    }
    for study in &site.studies {
        study_page::write(&mut w, study)?;
    }
    let mut replay_index = Vec::new();
    for (n, dir) in options.replays.iter().enumerate() {
        let (page, count) = replays::write(&mut w, n, dir, options.viewer.is_some())?;
        replay_index.push((dir.display().to_string(), page, count));
    }
    let index = index::page_of(&site, &object_sets, &replay_index);
    w.page("index.html", &index)?;
    Ok(SiteReport { out: out.to_path_buf(), pages: w.pages, bytes: w.bytes })
}

/// Writes the site's files under its folder, counting them.
pub(crate) struct SiteWriter {
    out: PathBuf,
    pages: usize,
    bytes: u64,
    /// The files written so far, by their path inside the site.
    written: BTreeSet<String>,
}

impl SiteWriter {
    /// Writes `bytes` at `rel` (a `/`-separated path inside the site), atomically.
    pub(crate) fn file(&mut self, rel: &str, bytes: &[u8]) -> Result<()> {
        let path = self.out.join(rel);
        let dir = path.parent().unwrap_or(&self.out);
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        crate::files::write_atomic(&path, bytes)?;
        self.bytes += bytes.len() as u64;
        self.written.insert(rel.to_string());
        Ok(())
    }

    /// Writes `bytes` at `rel` unless this site already wrote it (an object view shared by
    /// several tasks is written once).
    pub(crate) fn file_once(&mut self, rel: &str, bytes: &[u8]) -> Result<()> {
        if self.written.contains(rel) {
            return Ok(());
        }
        self.file(rel, bytes)
    }

    /// Writes the HTML page `text` at `rel`.
    pub(crate) fn page(&mut self, rel: &str, text: &str) -> Result<()> {
        self.pages += 1;
        self.file(rel, text.as_bytes())
    }

    /// Copies the file at `from` to `rel`.
    pub(crate) fn copy(&mut self, from: &Path, rel: &str) -> Result<()> {
        let bytes = std::fs::read(from).map_err(|e| Error::io(from, e))?;
        self.file(rel, &bytes)
    }
}

#[cfg(test)]
mod tests;
