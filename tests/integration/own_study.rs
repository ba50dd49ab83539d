//! A study of the test's own (a few lines of jobs and summary) gets the run layer's
//! `--shard`, `--resume` and `merge` by implementing `Study` and one registration line: its
//! shards merge into the folder its whole run writes, a shard whose job failed resumes only
//! that job, and a registry without the line refuses its shards by kind.

use crate::util::temp_dir;
use graspbench::report::RunDir;
use graspbench::run::{finished, run_study, run_study_shard, Build, JobResult, Jobs, Registry, RunMade, RunPlace, Shard, Study};
use graspbench::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Jobs that ran, and whether job 4 fails (a learner that crashes once).
static RAN: AtomicUsize = AtomicUsize::new(0);
static FAIL_JOB_4: AtomicBool = AtomicBool::new(false);

/// The sum of the squares of 0..n.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct SquaresConfig {
    n: u64,
    build: Build,
}

struct Squares {
    config: SquaresConfig,
}

struct SquareJobs {
    names: Vec<String>,
}

impl Jobs for SquareJobs {
    type Out = u64;
    fn names(&self) -> &[String] {
        &self.names
    }
    fn run(&self, k: usize, progress: &(dyn Fn() + Sync)) -> Result<u64> {
        RAN.fetch_add(1, Ordering::SeqCst);
        if k == 4 && FAIL_JOB_4.load(Ordering::SeqCst) {
            return Err(graspbench::Error::InvalidParam { name: "job".into(), value: "4".into(), expected: "a crash".into() });
        }
        progress();
        Ok((k * k) as u64)
    }
    fn valid(&self, k: usize, out: &u64) -> bool {
        *out == (k * k) as u64
    }
    fn ticks(&self, _: &u64) -> usize {
        1
    }
}

impl Study for Squares {
    type Config = SquaresConfig;
    type Out = u64;
    type Jobs<'a> = SquareJobs;
    type Output = PathBuf;
    const KIND: &'static str = "squares";
    const SHARD_STUDY: &'static str = "squares-shard";
    const COMMAND: &'static str = "squares";
    const CONFIG_FIELDS: &'static str = "n";

    fn check(&self) -> Result<()> {
        Ok(())
    }
    fn config(&self) -> &SquaresConfig {
        &self.config
    }
    fn from_config(config: SquaresConfig) -> Result<Self> {
        Ok(Squares { config })
    }
    fn build(config: &SquaresConfig) -> Build {
        config.build.clone()
    }
    fn seed(&self) -> u64 {
        0
    }
    fn jobs(&self, _logs: Option<&Path>) -> Result<SquareJobs> {
        Ok(SquareJobs { names: (0..self.config.n).map(|k| format!("k{k}")).collect() })
    }
    fn write(&self, results: Vec<JobResult<u64>>, run: RunDir, _made: &RunMade) -> Result<PathBuf> {
        let squares = finished(results);
        run.write_json("summary.json", &serde_json::json!({ "squares": squares, "sum": squares.iter().sum::<u64>() }))?;
        run.commit()
    }
}

#[test]
fn a_study_of_its_own_shards_resumes_and_merges_with_one_registration_line() {
    let dir = temp_dir("own-study");
    let study = Squares { config: SquaresConfig { n: 10, build: Build::current() } };
    let place = |name: &str, resume: bool| RunPlace { out: dir.join(name), threads: 2, resume };
    let whole = run_study(&study, &place("whole", false), &|| {}).unwrap();
    let summary = std::fs::read_to_string(whole.join("summary.json")).unwrap();
    let sum: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(sum["sum"], 285, "{summary}");

    // Shard 1/3 (jobs 1, 4, 7) fails job 4; the rerun with --resume runs only that one.
    FAIL_JOB_4.store(true, Ordering::SeqCst);
    let shards: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("s{i}"))).collect();
    let failed = run_study_shard(&study, &place("s1", false), Shard { index: 1, count: 3 }, &|| {}).unwrap();
    assert_eq!((failed.done, failed.failed.len()), (2, 1), "{failed:?}");
    FAIL_JOB_4.store(false, Ordering::SeqCst);
    let before = RAN.load(Ordering::SeqCst);
    let resumed = run_study_shard(&study, &place("s1", true), Shard { index: 1, count: 3 }, &|| {}).unwrap();
    assert_eq!((resumed.done, resumed.failed.len(), RAN.load(Ordering::SeqCst) - before), (3, 0, 1));
    for i in [0, 2] {
        run_study_shard(&study, &place(&format!("s{i}"), false), Shard { index: i, count: 3 }, &|| {}).unwrap();
    }

    // Without the registration a merge names the kind it does not know; with it the merge
    // writes the whole run's folder.
    let err = Registry::builtin().merge(&shards, &dir.join("unknown")).unwrap_err().to_string();
    assert!(err.contains("a shard of study `squares`, which this graspbench does not know"), "{err}");
    let merged = Registry::builtin().with::<Squares>().merge(&shards, &dir.join("merged")).unwrap();
    assert_eq!(merged.kind(), "squares");
    assert_eq!(merged.get::<PathBuf>(), Some(&dir.join("merged")));
    assert_eq!(std::fs::read_to_string(dir.join("merged").join("summary.json")).unwrap(), summary);
}
