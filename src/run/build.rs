//! Which graspbench made a run: a resume or a merge must be made by the same.

use serde::{Deserialize, Serialize};

/// The graspbench that made a run: its crate version and commit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Build {
    /// The crate version.
    pub crate_version: String,
    /// The git commit it was built from, when known.
    pub commit: Option<String>,
}

impl Build {
    /// This binary's.
    pub fn current() -> Build {
        Build {
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            commit: option_env!("GRASPBENCH_GIT_COMMIT").filter(|c| !c.is_empty()).map(String::from),
        }
    }
}
