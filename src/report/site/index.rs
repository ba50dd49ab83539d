//! The site's front page: the tasks (description, definition hash, ceiling, objects, the
//! best learner), a suite task's objects as thumbnails, and the study runs.

use super::html::{cell, link_cell, num_cell, page, para, table};
use super::model::{objects_phrase, SiteRuns};
use super::objects::ObjectSet;

/// The index page. `objects`: per task (in the site's order), its objects where it is a suite
/// task; `replays`: per replay folder, its name, its index page and its trials.
pub(crate) fn page_of(site: &SiteRuns, objects: &[Option<ObjectSet>], replays: &[(String, String, usize)]) -> String {
    let mut body = para(
        "graspbench benchmarks learners of grasping (IE-ID3 and its baselines, or any program speaking its protocol) \
         on versioned tasks in rapier3d physics. Each task below links to its leaderboard; each learner there to its scores.",
    );
    body.push_str("<h2>Tasks</h2>\n");
    let rows: Vec<Vec<String>> = site
        .tasks
        .iter()
        .map(|t| {
            let ceiling = t.board.rows.iter().find(|r| r.learner == "clairvoyant").map(|r| r.mean_hit_rate);
            let best = t.board.rows.iter().find(|r| !r.failed() && r.learner != "clairvoyant");
            vec![
                link_cell(&t.task.id, &format!("tasks/{}.html", t.stem())),
                cell(&t.task.description),
                format!("<td><code>{}</code></td>", super::esc(&t.board.task_hash[..12])),
                num_cell(&ceiling.map_or_else(|| "not run".into(), |c| format!("{c:.3}")), ceiling),
                cell(&objects_phrase(&t.task)),
                num_cell(
                    &best.map_or_else(|| "—".into(), |b| format!("{} ({:.3})", b.learner, b.mean_hit_rate)),
                    best.map(|b| b.mean_hit_rate),
                ),
                num_cell(&t.board.rows.len().to_string(), Some(t.board.rows.len() as f64)),
            ]
        })
        .collect();
    body.push_str(&table(
        "Benchmark tasks",
        &["task", "description", "hash", "ceiling (clairvoyant)", "objects", "best learner (mean hit rate)", "learners"],
        &rows,
    ));
    for (t, set) in site.tasks.iter().zip(objects) {
        let Some(set) = set else { continue };
        body.push_str(&format!("<h2>Objects of {}</h2>\n", super::esc(&t.task.id)));
        body.push_str(&para("Each links to its page: its mesh, its split, its difficulty and who grasps it."));
        body.push_str(&super::objects::thumbnails(t, set));
    }
    if !site.studies.is_empty() {
        body.push_str("<h2>Study runs</h2>\n");
        let rows: Vec<Vec<String>> = site
            .studies
            .iter()
            .map(|s| {
                vec![
                    link_cell(&s.dir.display().to_string(), &format!("studies/{}.html", s.stem())),
                    cell(&s.study),
                    num_cell(&s.figures.len().to_string(), Some(s.figures.len() as f64)),
                ]
            })
            .collect();
        body.push_str(&table("Study runs (the paper's studies)", &["run", "study", "figures"], &rows));
    }
    if !replays.is_empty() {
        body.push_str("<h2>Replays</h2>\n");
        let rows: Vec<Vec<String>> =
            replays.iter().map(|(dir, page, n)| vec![link_cell(dir, page), num_cell(&n.to_string(), Some(*n as f64))]).collect();
        body.push_str(&table("Recorded trials, failures first", &["replay folder", "trials"], &rows));
    }
    page("graspbench leaderboards", "", &[], &body)
}
