//! Versioned tasks as data: everything but the learner is fixed (oracle, objects,
//! perception, protocol, epochs, seed), and a hash over the definition's canonical JSON
//! tells scores from different definitions apart. Anything that changes what a task
//! measures makes a new version of its id.

use crate::experiment::{GraspSession, Retirement, SimStudy};
use crate::learn::LearnerParams;
use crate::objects::RandomBoxes;
use crate::oracle::{GraspOracle, KinematicOracle, Perception, PhysicsOracle};
use crate::scene::{Mount, SceneSpec, DEFAULT_SCENE};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which oracle grades a task's grasps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TaskOracle {
    /// The section 3.4 clearance model.
    Kinematic(KinematicOracle),
    /// The rapier grasp trial of a scene file.
    Physics {
        /// The scene file, relative to the working directory.
        scene: PathBuf,
        /// What carries the gripper.
        mount: Mount,
        /// What the learner perceives.
        perception: Perception,
    },
}

/// The rules of an epoch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskProtocol {
    /// Interactions per epoch.
    pub interactions: usize,
    /// An object is replaced after this many interactions...
    pub max_attempts_per_object: usize,
    /// ...or after this many consecutive successes of the counted attempts.
    pub successes_to_retire: usize,
    /// Interactions counted in the classification test.
    pub classification_window: usize,
}

/// A versioned benchmark task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Task {
    /// The id with its version (`sim-kinematic-v1`).
    pub id: String,
    /// One sentence on what it measures.
    pub description: String,
    /// The grader.
    pub oracle: TaskOracle,
    /// The object stream (the random boxes of section 3.4).
    pub objects: RandomBoxes,
    /// The epoch's rules.
    pub protocol: TaskProtocol,
    /// Epochs per learner.
    pub epochs: usize,
    /// Master seed.
    pub seed: u64,
    /// The shared learner settings (the paper's α values).
    pub learner_params: LearnerParams,
    /// Interactions at which cumulative successes are reported.
    pub checkpoints: Vec<usize>,
}

impl Task {
    /// Every task graspbench ships.
    pub fn all() -> Vec<Task> {
        let sim = SimStudy::default();
        let kinematic = Task {
            id: "sim-kinematic-v1".into(),
            description: "the section 3.4 study: random boxes, the kinematic oracle, 200 epochs × 300 interactions".into(),
            oracle: TaskOracle::Kinematic(sim.oracle),
            objects: sim.objects,
            protocol: TaskProtocol {
                interactions: sim.interactions,
                max_attempts_per_object: sim.max_attempts_per_object,
                successes_to_retire: sim.successes_to_retire,
                classification_window: sim.classification_window,
            },
            epochs: sim.epochs,
            seed: sim.seed,
            learner_params: sim.learner_params,
            checkpoints: vec![50, 100, 200, 300],
        };
        let physics = Task {
            id: "sim-physics-v1".into(),
            description:
                "the section 3.4 protocol graded by the rapier trial (arm, true perception) on random boxes, 12 epochs × 200 interactions"
                    .into(),
            oracle: TaskOracle::Physics { scene: PathBuf::from("scenes/lab.toml"), mount: Mount::Arm, perception: Perception::Truth },
            protocol: TaskProtocol { interactions: 200, classification_window: 150, ..kinematic.protocol.clone() },
            epochs: 12,
            checkpoints: vec![50, 100, 200],
            ..kinematic.clone()
        };
        vec![kinematic, physics]
    }

    /// The task called `id`; the error lists the known ids.
    pub fn find(id: &str) -> Result<Task, String> {
        let all = Task::all();
        let known: Vec<String> = all.iter().map(|t| t.id.clone()).collect();
        all.into_iter().find(|t| t.id == id).ok_or_else(|| format!("unknown task '{id}'; the tasks are: {}", known.join(", ")))
    }

    /// blake3 of the definition's canonical JSON (fields in declaration order, no spaces).
    pub fn hash(&self) -> String {
        let json = serde_json::to_string(self).expect("invariant: a task serialises");
        blake3::hash(json.as_bytes()).to_hex().to_string()
    }

    /// The oracle that grades this task's grasps. A physics task's scene file is read
    /// relative to the working directory; the default scene (`scenes/lab.toml`) falls back
    /// to the copy built into graspbench (the same bytes) where the working directory has
    /// none, so a task runs from any folder.
    pub fn grader(&self) -> crate::Result<Arc<dyn GraspOracle>> {
        Ok(match &self.oracle {
            TaskOracle::Kinematic(k) => Arc::new(*k),
            TaskOracle::Physics { scene, mount, perception } => {
                let spec = if scene == Path::new(DEFAULT_SCENE) { SceneSpec::locate(None)?.0 } else { SceneSpec::load(scene)? };
                Arc::new(PhysicsOracle { spec, mount: *mount, perception: *perception })
            }
        })
    }

    /// When this task replaces an object.
    pub fn retirement(&self) -> Retirement {
        Retirement { max_attempts: self.protocol.max_attempts_per_object, successes_to_retire: self.protocol.successes_to_retire }
    }

    /// This task's grasps one at a time, from the start of epoch `epoch` of master seed
    /// `seed` (the Python environment's core): the task's oracle, object stream and
    /// retirement rule.
    pub fn session(&self, seed: u64, epoch: u32) -> crate::Result<GraspSession> {
        Ok(GraspSession::new(self.grader()?, Arc::new(self.objects), self.retirement(), seed, epoch))
    }

    /// The simulation study this task runs (without learners).
    pub fn study(&self) -> SimStudy {
        let oracle = match &self.oracle {
            TaskOracle::Kinematic(k) => *k,
            TaskOracle::Physics { .. } => KinematicOracle::default(),
        };
        SimStudy {
            seed: self.seed,
            epochs: self.epochs,
            interactions: self.protocol.interactions,
            max_attempts_per_object: self.protocol.max_attempts_per_object,
            successes_to_retire: self.protocol.successes_to_retire,
            classification_window: self.protocol.classification_window,
            learners: Vec::new(),
            learner_params: self.learner_params,
            oracle,
            objects: self.objects,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tasks_are_found_by_id_and_hashed_by_definition() {
        let t = Task::find("sim-kinematic-v1").unwrap();
        assert_eq!(t.study(), SimStudy { learners: Vec::new(), ..SimStudy::default() });
        assert_eq!(t.hash(), Task::find("sim-kinematic-v1").unwrap().hash());
        let changed = Task { epochs: 100, ..t.clone() };
        assert_ne!(changed.hash(), t.hash());
        assert_eq!(Task::find("nope").unwrap_err(), "unknown task 'nope'; the tasks are: sim-kinematic-v1, sim-physics-v1");
    }
}
