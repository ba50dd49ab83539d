use super::*;
use std::collections::BTreeSet;

fn committed_runs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    ["results/bench/sim-kinematic-v1", "results/bench/sim-physics-v1", "results/reference/sim"].iter().map(|r| root.join(r)).collect()
}

/// Every `href` and `src` of a page.
fn links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["href=\"", "src=\""] {
        for (i, _) in html.match_indices(attr) {
            let rest = &html[i + attr.len()..];
            out.push(rest[..rest.find('"').unwrap()].replace("&amp;", "&"));
        }
    }
    out
}

#[test]
fn the_site_of_the_committed_runs_has_every_page_and_every_link_resolves() {
    let dir = tempfile::tempdir().unwrap();
    let report = build_site(&committed_runs(), dir.path()).unwrap();
    // index + 2 tasks + 7 and 4 learners + 1 study
    let index = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(index.contains("sim-kinematic-v1") && index.contains("sim-physics-v1"), "{index}");
    assert!(index.contains("6f3b199e4111"), "the short hash of sim-kinematic-v1");
    let mut pages = BTreeSet::new();
    let mut todo = vec![dir.path().join("index.html")];
    while let Some(page) = todo.pop() {
        if !pages.insert(page.clone()) {
            continue;
        }
        let html = std::fs::read_to_string(&page).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>"), "{}", page.display());
        for link in links(&html).into_iter().filter(|l| l != "data:,") {
            assert!(!link.starts_with("http") && !link.starts_with('/'), "{link} in {}", page.display());
            let target = page.parent().unwrap().join(&link);
            assert!(target.exists(), "{link} in {} resolves to nothing", page.display());
            if link.ends_with(".html") {
                todo.push(target.canonicalize().unwrap());
            }
        }
    }
    assert_eq!(pages.len(), report.pages, "every page is reached from the index");
    assert!(report.bytes > 10_000);
}

#[test]
fn a_leaderboard_page_holds_the_leaderboards_numbers() {
    let dir = tempfile::tempdir().unwrap();
    build_site(&committed_runs()[..1], dir.path()).unwrap();
    let board = crate::report::leaderboard(&committed_runs()[..1]).unwrap();
    let page = std::fs::read_to_string(dir.path().join("tasks/sim-kinematic-v1-6f3b199e4111.html")).unwrap();
    for r in &board.rows {
        let cell = crate::report::hit_rate_cell(r.mean_hit_rate, r.hit_rate_ci95, r.failed_epochs, r.epochs);
        assert!(page.contains(&cell), "{} {cell}", r.learner);
    }
    assert!(page.contains("class=\"sortable\""));
}

#[test]
fn a_folder_that_is_not_a_run_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("summary.json"), "{}").unwrap();
    let err = build_site(&[dir.path().to_path_buf()], &dir.path().join("site")).unwrap_err().to_string();
    assert!(err.contains("manifest.json"), "{err}");
}
