//! Issue 14's Must-show criteria on the scan percept: for each of the paper's six objects, at
//! yaws 0°, 7.5°, …, 90° and 3 noise seeds, every perceived overall extent within max(5%, 3 mm)
//! of the true one and its spread (sd over yaws and seeds) at most 3% of it.
//!
//! The full grid (234 scans) takes about 6 s in the test profile, so it runs with every test;
//! `graspbench paper perception` makes the same check with its table and figure (and exits
//! non-zero when an object fails).

use super::util::temp_dir;
use graspbench::experiment::{scan_once, summarize_perception, PerceptionStudy, PerceptionSummary};
use graspbench::objects::{LoadOptions, ObjectCatalog, TableObject};
use graspbench::scene::{Primitive, SceneSpec};
use std::path::PathBuf;
use std::sync::Arc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn paper_objects(cache: &str) -> Vec<TableObject> {
    let cache = temp_dir(cache);
    let options = LoadOptions { cache_dir: Some(cache.to_path_buf()), ..LoadOptions::default() };
    let catalog = ObjectCatalog::paper(&root().join("objects"), &options).unwrap();
    catalog.objects().iter().map(|o| TableObject::shaped(&o.sidecar.name, o.clone())).collect()
}

fn study_on(study: &PerceptionStudy, objects: &[TableObject]) -> PerceptionSummary {
    let spec = SceneSpec::embedded();
    let scans: Vec<_> =
        study.jobs(objects.len()).into_iter().map(|(o, yaw, seed)| scan_once(&spec, &objects[o], yaw, seed).unwrap()).collect();
    summarize_perception(study, &scans, 0.0, 1)
}

fn assert_passes(summary: &PerceptionSummary) {
    for o in &summary.objects {
        eprintln!(
            "{}: true {:.1?}, mean {:.1?} mm, spread {:.2?} %, worst error {:+.1?} mm, concavity {:.3}",
            o.object, o.true_hwl_mm, o.mean_hwl_mm, o.spread_pct, o.worst_error_mm, o.concavity_mean
        );
    }
    for o in &summary.objects {
        assert!(
            o.accurate,
            "{}: an extent off by more than max(5%, 3 mm): worst {:+.1?} mm of {:.1?}",
            o.object, o.worst_error_mm, o.true_hwl_mm
        );
        assert!(o.steady, "{}: spread {:.2?} % of {:.1?} mm exceeds 3%", o.object, o.spread_pct, o.true_hwl_mm);
    }
    assert!(summary.passed);
}

#[test]
fn every_paper_object_is_perceived_within_tolerance_at_every_yaw_and_seed() {
    let objects = paper_objects("perception-full");
    let summary = study_on(&PerceptionStudy::default(), &objects);
    assert_eq!(summary.objects.iter().map(|o| o.scans).sum::<usize>(), 6 * 13 * 3);
    assert_passes(&summary);
}

#[test]
fn an_object_too_small_for_the_scanner_is_named_with_its_size() {
    let tiny = TableObject::shaped("box:2x2x2", Arc::new(Primitive::parse("box:2x2x2").unwrap()));
    let scan = scan_once(&SceneSpec::embedded(), &tiny, 0.0, 1).unwrap();
    assert!(scan.hwl_mm.is_none());
    let reason = scan.failure.unwrap();
    assert!(reason.starts_with("box:2x2x2 (2.0 × 2.0 × 2.0 mm) is too small for the scanner:"), "{reason}");
    assert!(reason.contains("1.5 mm resolution"), "{reason}");
}

#[test]
fn a_scanned_box_cylinder_and_sphere_keep_their_extents_in_the_percept() {
    // The primitives the scan and fit tests hold the superquadric to: the percept (the
    // enclosure) is as close, within 2 mm, at a yaw off the grid.
    let spec = SceneSpec::embedded();
    for (shape, truth) in [("box:40x60x100", [40.0, 60.0, 100.0]), ("cylinder:40x100", [40.0, 40.0, 100.0]), ("sphere:50", [50.0; 3])] {
        let object = TableObject::shaped(shape, Arc::new(Primitive::parse(shape).unwrap()));
        let scan = scan_once(&spec, &object, 30.0, 1).unwrap();
        let hwl = scan.hwl_mm.unwrap_or_else(|| panic!("{shape}: {:?}", scan.failure));
        for (g, t) in hwl.iter().zip(truth) {
            assert!((g - t).abs() < 2.0, "{shape}: perceived {hwl:.1?} vs {truth:?}");
        }
    }
}
