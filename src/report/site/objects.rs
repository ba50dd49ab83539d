//! A suite task's objects on the site: each object's view drawn from its mesh (one SVG per
//! distinct mesh, written once per site under `objects/meshes/`), and per object a page with
//! that view, its split, its difficulty (the share of the learners' attempts on it that
//! succeeded) and who grasps it (per learner: hit rate, attempts, main failure modes).
//!
//! The meshes are found where the task's suite names its folder: from the run folder or its
//! parent (a `task new` task's path relative to its file) or from the working directory (a
//! shipped task's `suites/…`), and used only if their bytes hash to the task's hash. Where they are missing
//! or changed the site still renders, with a note saying so instead of the views.

use super::html::{esc, num_cell, page, para, table};
use super::mesh_view::{load_mesh, mesh_svg, VIEW_PX};
use super::model::TaskRuns;
use super::SiteWriter;
use crate::error::Result;
use crate::objects::suite::{Split, SuiteEntry, SuiteFile};
use crate::objects::TaskSuite;
use crate::report::LeaderboardRow;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The learner left out of an object's difficulty: the ceiling, not a learner.
const CEILING: &str = "clairvoyant";

/// One object of a suite task as the site shows it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SiteObject {
    /// Its name.
    pub name: String,
    /// Its split.
    pub split: Split,
    /// Its mesh file, in the suite's folder.
    pub mesh: String,
    /// Its view's path inside the site, where the mesh was found.
    pub view: Option<String>,
    /// Its height, width and length, mm (the percept's convention), where the mesh was found.
    pub hwl_mm: Option<[f64; 3]>,
    /// Its entry in the folder's `suite.toml` (family, complexity, measured difficulty), where
    /// the folder has one.
    pub entry: Option<SuiteEntry>,
}

/// The objects of one suite task, with where their meshes were read.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ObjectSet {
    /// The objects, in the task's (name) order.
    pub objects: Vec<SiteObject>,
    /// The folder the meshes were read from.
    pub folder: Option<PathBuf>,
    /// Why there are no views, where there are none.
    pub note: Option<String>,
}

impl ObjectSet {
    /// The path of `name`'s page inside the site.
    pub fn page_of(task: &TaskRuns, name: &str) -> String {
        format!("objects/{}/{}.html", task.stem(), super::slug(name))
    }
}

/// The objects of `task` (`None` unless it is a suite task), their views written into the site.
pub(crate) fn prepare(w: &mut SiteWriter, task: &TaskRuns) -> Result<Option<ObjectSet>> {
    let Some(suite) = task.task.suite() else { return Ok(None) };
    let mut objects: Vec<SiteObject> = suite
        .objects
        .iter()
        .map(|o| SiteObject { name: o.name.clone(), split: o.split, mesh: o.mesh.clone(), view: None, hwl_mm: None, entry: None })
        .collect();
    let (folder, note) = match find_folder(suite, &task.runs) {
        Ok(folder) => (Some(folder), None),
        Err(note) => (None, Some(note)),
    };
    if let Some(folder) = &folder {
        draw_views(w, folder, &mut objects)?;
        attach_entries(folder, &mut objects)?;
    }
    Ok(Some(ObjectSet { objects, folder, note }))
}

/// The suite's folder (its path relative to the task file, which the run does not record):
/// seen from a run folder, from a run folder's parent (a run beside its task file), else from
/// the working directory (a shipped task's `suites/…`); the note (`Err`) says why none holds
/// the task's meshes.
fn find_folder(suite: &TaskSuite, runs: &[PathBuf]) -> std::result::Result<PathBuf, String> {
    let seen_from = runs.iter().flat_map(|r| [Some(r.as_path()), r.parent()]).flatten();
    let candidates: Vec<PathBuf> =
        seen_from.map(|d| d.join(&suite.folder)).chain([PathBuf::from(&suite.folder)]).filter(|p| p.is_dir()).collect();
    let checked: Vec<std::result::Result<PathBuf, String>> = candidates.iter().map(|folder| check_folder(suite, folder)).collect();
    if let Some(found) = checked.iter().find_map(|c| c.as_ref().ok()) {
        return Ok(found.clone());
    }
    let build = suite.build.as_deref().map(|b| format!(" (`{b}` builds it)")).unwrap_or_default();
    Err(checked.into_iter().find_map(std::result::Result::err).unwrap_or_else(|| {
        format!("The task's object folder {}{build} is not on this machine, so its objects are shown without their meshes.", suite.folder)
    }))
}

/// `folder` if it holds the suite's meshes with the task's hash; else why not.
fn check_folder(suite: &TaskSuite, folder: &Path) -> std::result::Result<PathBuf, String> {
    if let Some(o) = suite.objects.iter().find(|o| !folder.join(&o.mesh).is_file()) {
        return Err(format!("{} lacks the task's mesh {}, so its objects are shown without their meshes.", folder.display(), o.mesh));
    }
    match crate::objects::hash_task_objects(folder, &suite.objects) {
        Ok(hash) if hash == suite.hash => Ok(folder.to_path_buf()),
        Ok(hash) => Err(format!(
            "The meshes in {} hash to {hash}, not to the task's {}: they are not the objects the task grasped, so none is drawn.",
            folder.display(),
            suite.hash
        )),
        Err(e) => Err(format!("The meshes in {} could not be read ({e}), so none is drawn.", folder.display())),
    }
}

/// Draws every object's view (in parallel; each a pure function of its mesh) and writes each
/// distinct one once, named by the blake3 of the mesh's and sidecar's bytes.
fn draw_views(w: &mut SiteWriter, folder: &Path, objects: &mut [SiteObject]) -> Result<()> {
    let drawn: Vec<(String, String, [f64; 3])> = objects
        .par_iter()
        .map(|o| {
            let path = folder.join(&o.mesh);
            let mesh = load_mesh(&path)?;
            let sidecar = std::fs::read(crate::objects::Sidecar::path_for(&path)).unwrap_or_default();
            let bytes = std::fs::read(&path).map_err(|e| crate::error::Error::io(&path, e))?;
            let key = blake3::Hasher::new().update(&bytes).update(&sidecar).finalize().to_hex();
            Ok((format!("objects/meshes/{}.svg", &key[..16]), mesh_svg(&mesh, VIEW_PX, &path)?, mesh.stats.hwl_mm()))
        })
        .collect::<Result<_>>()?;
    for (o, (rel, svg, hwl)) in objects.iter_mut().zip(drawn) {
        w.file_once(&rel, svg.as_bytes())?;
        (o.view, o.hwl_mm) = (Some(rel), Some(hwl));
    }
    Ok(())
}

/// Each object's entry of the folder's `suite.toml`, where it has one.
fn attach_entries(folder: &Path, objects: &mut [SiteObject]) -> Result<()> {
    if !SuiteFile::path_in(folder).is_file() {
        return Ok(());
    }
    let suite = SuiteFile::load(folder)?;
    for o in objects {
        o.entry = suite.objects.iter().find(|e| e.name == o.name).cloned();
    }
    Ok(())
}

/// One learner's results on one object.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Grasped<'a> {
    /// Its leaderboard row.
    pub row: &'a LeaderboardRow,
    /// Successes (from a summary: hit rate × interactions).
    pub successes: f64,
    /// Attempts (from a summary: interactions).
    pub count: usize,
    /// Its main failure modes on the object, where the run kept its trials.
    pub modes: Option<String>,
}

/// What the counts of [`results_on`] are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Counted {
    /// Scheduled attempts, from every run's `trials.csv`.
    Attempts,
    /// Interactions, from the summaries (where a run kept no `trials.csv`).
    Interactions,
}

impl Counted {
    /// The unit's name, plural.
    pub fn noun(self) -> &'static str {
        match self {
            Counted::Attempts => "attempts",
            Counted::Interactions => "interactions",
        }
    }
}

/// Every learner's results on `name`, in the board's order, and what they count: attempts
/// where every run kept its trials, else the summaries' interactions.
pub(crate) fn results_on<'a>(t: &'a TaskRuns, name: &str) -> (Vec<Grasped<'a>>, Counted) {
    let all_trials = t.board.rows.iter().all(|r| t.trials_of(r).is_some());
    let counted = if all_trials { Counted::Attempts } else { Counted::Interactions };
    let results = t
        .board
        .rows
        .iter()
        .filter_map(|row| {
            let tally = t.trials_of(row).and_then(|l| l.per_object.get(name));
            let modes = tally.map(|m| m.main_modes(2));
            match counted {
                Counted::Attempts => tally.map(|m| Grasped { row, successes: m.successes as f64, count: m.attempts, modes }),
                Counted::Interactions => row.suite.as_ref().and_then(|s| s.objects.get(name)).map(|o| Grasped {
                    row,
                    successes: o.hit_rate * o.interactions as f64,
                    count: o.interactions,
                    modes,
                }),
            }
        })
        .collect();
    (results, counted)
}

/// The share of the learners' (the ceiling's left out) counted tries on an object that
/// succeeded, and their number.
pub(crate) fn difficulty(results: &[Grasped]) -> Option<(f64, usize)> {
    let pooled: Vec<&Grasped> = results.iter().filter(|g| g.row.learner != CEILING).collect();
    let count: usize = pooled.iter().map(|g| g.count).sum();
    (count > 0).then(|| (pooled.iter().map(|g| g.successes).sum::<f64>() / count as f64, count))
}

/// Writes every object's page of `t`.
pub(crate) fn write_pages(w: &mut SiteWriter, t: &TaskRuns, set: &ObjectSet) -> Result<()> {
    for o in &set.objects {
        w.page(&ObjectSet::page_of(t, &o.name), &object_page(t, set, o))?;
    }
    Ok(())
}

fn object_page(t: &TaskRuns, set: &ObjectSet, o: &SiteObject) -> String {
    let mut body = view_figure(o, set, "../../");
    body.push_str(&facts(o, set));
    let (results, counted) = results_on(t, &o.name);
    body.push_str(&match difficulty(&results) {
        Some((rate, n)) => para(&format!(
            "Difficulty: {rate:.3} of {n} {} on it succeeded, pooled over the task's learners ({CEILING}, the ceiling, left out).",
            counted.noun()
        )),
        None => para("Difficulty: no learner met this object in the runs shown."),
    });
    body.push_str("<h2>Who grasps it</h2>\n");
    let rows: Vec<Vec<String>> = results
        .iter()
        .map(|g| {
            let rate = g.successes / g.count.max(1) as f64;
            vec![
                super::html::link_cell(&g.row.learner, &format!("../../{}", t.learner_page(g.row))),
                num_cell(&format!("{rate:.3}"), Some(rate)),
                num_cell(&g.count.to_string(), Some(g.count as f64)),
                super::html::cell(g.modes.as_deref().unwrap_or("— (the run kept no trials.csv)")),
            ]
        })
        .collect();
    let header = ["learner", "hit rate", counted.noun(), "main failure modes"];
    body.push_str(&table(&format!("Each learner's {} on {}", counted.noun(), o.name), &header, &rows));
    let crumbs = [("tasks", "../../index.html".to_string()), (t.task.id.as_str(), format!("../../tasks/{}.html", t.stem()))];
    page(&format!("{} in {}", o.name, t.task.id), "../../", &crumbs, &body)
}

/// The object's view as a figure (`root`: the path from the page to the site's root), or the
/// set's note where it has none.
fn view_figure(o: &SiteObject, set: &ObjectSet, root: &str) -> String {
    match (&o.view, o.hwl_mm) {
        (Some(view), Some([h, w, l])) => format!(
            "<figure><img src=\"{root}{}\" width=\"{VIEW_PX}\" height=\"{VIEW_PX}\" alt=\"The mesh of {}, seen from the front left and above\">\
             <figcaption>{}: {h:.0} × {w:.0} × {l:.0} mm (h × w × l), orthographic, flat-shaded.</figcaption></figure>\n",
            esc(view),
            esc(&o.name),
            esc(&o.mesh)
        ),
        _ => para(set.note.as_deref().unwrap_or("No view of this object.")),
    }
}

/// The object's split and, from the suite file, what made it and its measured attributes.
fn facts(o: &SiteObject, set: &ObjectSet) -> String {
    let mut out = format!("<dl><dt>split</dt><dd>{}</dd><dt>mesh</dt><dd><code>{}</code></dd>", o.split.as_str(), esc(&o.mesh));
    if let Some(folder) = &set.folder {
        let _ = write!(out, "<dt>folder</dt><dd><code>{}</code></dd>", esc(&folder.display().to_string()));
    }
    if let Some(e) = &o.entry {
        let _ = write!(
            out,
            "<dt>family</dt><dd>{}</dd><dt>complexity</dt><dd>{:.3}</dd><dt>random-action success (suite)</dt><dd>{:.3}</dd>\
             <dt>grid cell</dt><dd>complexity {}, difficulty {}</dd>",
            esc(&e.family),
            e.complexity,
            e.random_success,
            e.cell[0],
            e.cell[1]
        );
    }
    out.push_str("</dl>\n");
    out
}

/// The thumbnails of a task's objects, grouped by split, each linking to its page (from the
/// site's root); the note instead of images where the meshes are not here.
pub(crate) fn thumbnails(t: &TaskRuns, set: &ObjectSet) -> String {
    let mut out = String::new();
    if let Some(note) = &set.note {
        out.push_str(&para(note));
    }
    for split in Split::ALL {
        let members: Vec<&SiteObject> = set.objects.iter().filter(|o| o.split == split).collect();
        if members.is_empty() {
            continue;
        }
        let _ = writeln!(out, "<h3>{} ({} objects)</h3>\n<ul class=\"thumbs\">", split.as_str(), members.len());
        for o in members {
            let image = o
                .view
                .as_ref()
                .map_or_else(String::new, |v| format!("<img src=\"{}\" width=\"64\" height=\"64\" alt=\"\" loading=\"lazy\">", esc(v)));
            let _ = writeln!(out, "<li><a href=\"{}\">{image}<span>{}</span></a></li>", esc(&ObjectSet::page_of(t, &o.name)), esc(&o.name));
        }
        out.push_str("</ul>\n");
    }
    out
}
