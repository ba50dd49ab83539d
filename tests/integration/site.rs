//! `graspbench site` on a small suite task: its objects as thumbnails drawn from their meshes on
//! the index, a page per object (its view, split, difficulty and who grasps it), the learner
//! pages' per-split and per-object tables linking to them, the same bytes from the same runs,
//! and a note instead of the views where the meshes are not on this machine.

use crate::task_files::five_meshes;
use crate::util::{graspbench, temp_dir, text};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Every file under `dir` with its bytes, by path relative to it.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.insert(p.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// A task of the five meshes, run for one epoch by two learners; returns (root, run).
fn small_suite_run() -> (crate::util::TestDir, PathBuf) {
    let root = temp_dir("site-objects");
    five_meshes(&root.join("objs"));
    let task = root.join("my-task.json");
    let (objs, tf) = (root.join("objs"), task.to_str().unwrap().to_string());
    let args = ["task", "new", "--objects", objs.to_str().unwrap(), "--seed", "3", "--out", &tf, "--epochs", "1", "--interactions", "24"];
    let o = graspbench(&args);
    assert!(o.status.success(), "{:?}", text(&o));
    let run = root.join("run");
    let o = graspbench(&["bench", "--task-file", &tf, "--learner", "ie_id3", "--learner", "random", "--out", run.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    (root, run)
}

/// The scheduled attempts and successes on `object` in `run`'s trials.csv, over its learners.
fn attempts_on(run: &Path, object: &str) -> (usize, usize) {
    let mut reader = csv::Reader::from_path(run.join("trials.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let (name, role, success) = (col("object_name"), col("role"), col("success"));
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let on: Vec<&csv::StringRecord> = rows.iter().filter(|r| &r[name] == object && !["probe", "independent"].contains(&&r[role])).collect();
    (on.len(), on.iter().filter(|r| &r[success] == "1").count())
}

#[test]
fn a_suite_tasks_objects_have_thumbnails_pages_and_links_from_the_learner_pages() {
    let (root, run) = small_suite_run();
    let site = root.join("site");
    let o = graspbench(&["site", run.to_str().unwrap(), "--out", site.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let index = std::fs::read_to_string(site.join("index.html")).unwrap();
    let stem = index.split("objects/my-task-").nth(1).expect("the index links to object pages").split('/').next().unwrap().to_string();
    let page_dir = site.join("objects").join(format!("my-task-{stem}"));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let met: Vec<String> = summary["learners"]["random"]["objects"].as_object().unwrap().keys().cloned().collect();
    for name in ["balsa_block", "eraser", "flashlight", "spool", "stapler"] {
        let page = std::fs::read_to_string(page_dir.join(format!("{name}.html"))).unwrap();
        let view = page.split("<img src=\"../../").nth(1).expect("a view").split('"').next().unwrap();
        assert!(
            view.starts_with("objects/meshes/") && index.contains(&format!("<img src=\"{view}\"")),
            "{name}: the index's thumbnail is the page's view"
        );
        let svg = std::fs::read_to_string(site.join(view)).unwrap();
        assert!(svg.starts_with("<svg") && svg.matches("<polygon").count() >= 3, "{name}: a drawn mesh");
        assert!(page.contains("<dt>split</dt>") && page.contains("Who grasps it"), "{name}");
        let (attempts, successes) = attempts_on(&run, name);
        if met.contains(&name.to_string()) {
            let rate = successes as f64 / attempts as f64;
            assert!(page.contains(&format!("Difficulty: {rate:.3} of {attempts} attempts on it succeeded")), "{name}: {page}");
            assert!(page.contains("../../learners/") && page.contains(">random</a>"), "{name}: who grasps it links the learners");
        }
    }
    let learner = std::fs::read_to_string(site.join("learners").join(format!("my-task-{stem}")).join("random.html")).unwrap();
    assert!(learner.contains("<h2>Per split</h2>") && learner.contains("Generalisation gap"), "{learner}");
    for name in &met {
        assert!(learner.contains(&format!("href=\"../../objects/my-task-{stem}/{name}.html\"")), "{name} is linked from the learner page");
    }

    // The same runs give the same site, byte for byte.
    let again = root.join("again");
    let o = graspbench(&["site", run.to_str().unwrap(), "--out", again.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(files(&site) == files(&again), "the site renders byte-identically from the same runs");

    // Without the meshes the site still renders its object pages, with a note and no views.
    std::fs::rename(root.join("objs"), root.join("elsewhere")).unwrap();
    let bare = root.join("bare");
    let o = graspbench(&["site", run.to_str().unwrap(), "--out", bare.to_str().unwrap()]);
    assert!(o.status.success(), "{:?}", text(&o));
    let index = std::fs::read_to_string(bare.join("index.html")).unwrap();
    assert!(index.contains("is not on this machine") && !index.contains("objects/meshes/"), "{index}");
    assert!(bare.join("objects").join(format!("my-task-{stem}")).join("spool.html").is_file());
}
