//! Another engine's numbers on the same tests, read to be put beside rapier's.

use super::{GripRow, InclineRow, LoadTest, RotationTest};
use serde::{Deserialize, Serialize};

/// Another engine's numbers on the same tests (MuJoCo's, written by
/// `benches/mujoco/physics_check.py`), read for the report to put beside rapier's. Every part
/// is optional: an engine that cannot run a test leaves it out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EngineResults {
    /// The engine and its version (`mujoco 4.1.0`).
    pub engine: String,
    /// Its load test.
    #[serde(default)]
    pub load: Option<LoadTest>,
    /// Its incline test.
    #[serde(default)]
    pub incline: Vec<InclineRow>,
    /// Its grip readout.
    #[serde(default)]
    pub grip: Vec<GripRow>,
    /// Its rotation test.
    #[serde(default)]
    pub rotation: Option<RotationTest>,
}

impl EngineResults {
    /// Reads an engine's results file; the error names the file.
    pub fn read(path: &std::path::Path) -> crate::error::Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| crate::error::Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| crate::error::Error::Results {
            path: path.to_path_buf(),
            reason: format!("not an engine's physics-check results: {e}"),
        })
    }
}
