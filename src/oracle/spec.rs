//! An oracle chosen by data: a task or a configuration file names which oracle grades the
//! grasps and with what parameters, and [`OracleSpec::build`] makes the trait object. A new
//! oracle is a new variant here and its own type beside it; no study matches on it.

use super::{GraspOracle, KinematicOracle, Perception, PhysicsOracle};
use crate::scene::{Mount, SceneSpec};
use crate::shape::{ActionLevel, PerceptLevel};
use serde::{Deserialize, Serialize};

/// Which oracle grades a study's grasps, with everything it needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum OracleSpec {
    /// The section 3.4 clearance model (its span read from a scene: [`KinematicOracle::from_scene`]).
    Kinematic(KinematicOracle),
    /// The rapier grasp trial in a scene.
    Physics {
        /// The whole scene, so a definition that embeds it is hashed with it.
        scene: Box<SceneSpec>,
        /// What carries the gripper.
        mount: Mount,
        /// What the learner perceives.
        perception: Perception,
        /// What the learner is shown (left out of the JSON at the default, so the hashes of
        /// the tasks defined before the levels stay).
        #[serde(default, skip_serializing_if = "PerceptLevel::is_extents")]
        percept: PerceptLevel,
        /// What the learner chooses (left out of the JSON at the default).
        #[serde(default, skip_serializing_if = "ActionLevel::is_approach")]
        action: ActionLevel,
    },
}

impl OracleSpec {
    /// The rapier trial in `scene` at the paper's levels (the extents, the approach).
    pub fn physics_at(scene: SceneSpec, mount: Mount, perception: Perception) -> Self {
        OracleSpec::Physics { scene: Box::new(scene), mount, perception, percept: PerceptLevel::Extents, action: ActionLevel::Approach }
    }

    /// The oracle this spec describes.
    pub fn build(&self) -> Box<dyn GraspOracle> {
        match self {
            OracleSpec::Kinematic(k) => Box::new(*k),
            OracleSpec::Physics { .. } => Box::new(self.physics().expect("invariant: a physics spec builds a physics oracle")),
        }
    }

    /// The physics oracle this spec builds, or `None` for another oracle (replays need a
    /// physics trial to record).
    pub fn physics(&self) -> Option<PhysicsOracle> {
        match self {
            OracleSpec::Physics { scene, mount, perception, percept, action } => {
                Some(PhysicsOracle { spec: (**scene).clone(), mount: *mount, perception: *perception, percept: *percept, action: *action })
            }
            OracleSpec::Kinematic(_) => None,
        }
    }

    /// A short label for reports: `kinematic` or `physics`.
    pub fn label(&self) -> &'static str {
        match self {
            OracleSpec::Kinematic(_) => "kinematic",
            OracleSpec::Physics { .. } => "physics",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_build_the_oracle_they_name_and_round_trip_as_json() {
        let kinematic = OracleSpec::Kinematic(KinematicOracle::default());
        assert_eq!(kinematic.build().percept_names(), KinematicOracle::default().percept_names());
        let physics = OracleSpec::physics_at(SceneSpec::embedded(), Mount::Free, Perception::Truth);
        assert_eq!(
            physics.build().action_space(),
            PhysicsOracle::new(SceneSpec::embedded(), Mount::Free, Perception::Truth).action_space()
        );
        for spec in [kinematic, physics] {
            let json = serde_json::to_string(&spec).unwrap();
            assert_eq!(serde_json::from_str::<OracleSpec>(&json).unwrap(), spec);
        }
    }
}
