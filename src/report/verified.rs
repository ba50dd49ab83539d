//! The mark a run folder carries when `graspbench verify` accepted its bundle:
//! `verified.json`, naming the bundle's hash, the epochs re-run and the verifying binary, and
//! the blake3 of the `summary.json` it vouches for (so an edit after verification unmarks it).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `verified.json` of a run folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifiedMark {
    /// blake3 of the bundle that was verified.
    pub bundle_hash: String,
    /// blake3 of the run's `summary.json` as verified.
    pub summary_blake3: String,
    /// The (learner, epoch) jobs re-run, each reproduced byte for byte.
    pub rerun: Vec<(String, u32)>,
    /// The verifying graspbench: crate version and commit.
    pub verifier: String,
}

/// The file's name in a run folder.
pub const VERIFIED_FILE: &str = "verified.json";

/// Whether `run` carries a mark whose summary hash is that of its `summary.json`.
pub fn is_verified(run: &Path) -> bool {
    let read = |name: &str| std::fs::read(run.join(name)).ok();
    let (Some(mark), Some(summary)) = (read(VERIFIED_FILE), read("summary.json")) else { return false };
    serde_json::from_slice::<VerifiedMark>(&mark).is_ok_and(|m| m.summary_blake3 == blake3::hash(&summary).to_hex().to_string())
}

/// Writes `mark` into `run`, atomically.
pub fn write_mark(run: &Path, mark: &VerifiedMark) -> Result<()> {
    let path = run.join(VERIFIED_FILE);
    let json = serde_json::to_string_pretty(mark).map_err(|e| Error::Results { path: path.clone(), reason: e.to_string() })?;
    crate::files::write_atomic(&path, (json + "\n").as_bytes())
}
