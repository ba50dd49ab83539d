//! The shipped object-suite tasks (issue 33): the section 3.4 protocol graded by the rapier
//! trial in the physics of `scenes/lab-v2.toml` under the v2 rules, on an object suite with
//! frozen splits: each epoch trains online on `train` objects, then meets `test_similar` and
//! `test_novel` objects it has never seen, scored while learning and by the uncounted greedy
//! (zero-shot) probe.
//!
//! A task's objects are its suite's manifest, committed under `tasks/` and built into the
//! binary (names, meshes, splits and the hash of the meshes' and sidecars' bytes), so the task's
//! definition and hash never depend on what is on disk. The meshes are not committed (the
//! procedural ones are regenerated deterministically, PyBullet's are downloaded under their
//! licence): the folder is read from `suites/` in the working directory, checked against the
//! hash, and where it is missing the error names the script that builds it.

use super::task_scenes::truth_scene_v2;
use super::{Task, TaskObjects, TaskProtocol, TaskRules, TaskStudy};
use crate::learn::LearnerParams;
use crate::objects::suite::{Split, SuiteFile};
use crate::objects::TaskSuite;
use crate::oracle::{OracleSpec, Perception};
use crate::scene::Mount;

/// One shipped suite task: its id, the suite it grasps and how that suite is built.
struct SuiteTask {
    /// The task id.
    id: &'static str,
    /// What its objects are, for the description.
    what: &'static str,
    /// The committed manifest (`tasks/<id>.suite.toml`), a copy of the suite's `suite.toml`.
    manifest: &'static str,
    /// The manifest's path in the repository, for the invariant's message.
    manifest_path: &'static str,
    /// The suite folder, relative to the working directory.
    folder: &'static str,
    /// The command that builds the folder.
    build: &'static str,
}

/// The shipped suite tasks.
const SUITE_TASKS: [SuiteTask; 2] = [
    SuiteTask {
        id: "objects-procedural-v2",
        what: "256 procedural shapes (superquadrics, tapered and bent; L, T, U and H extrusions; spools, tools, bottles, cups)",
        manifest: include_str!("../../tasks/objects-procedural-v2.suite.toml"),
        manifest_path: "tasks/objects-procedural-v2.suite.toml",
        folder: "suites/procedural-v2",
        build: "scripts/procedural-suite",
    },
    SuiteTask {
        id: "objects-pybullet-v2",
        what: "PyBullet's random objects (pybullet_data/random_urdfs, zlib licence)",
        manifest: include_str!("../../tasks/objects-pybullet-v2.suite.toml"),
        manifest_path: "tasks/objects-pybullet-v2.suite.toml",
        folder: "suites/pybullet-random",
        build: "scripts/pybullet-suite",
    },
];

/// Epochs of a suite task: with [`SUITE_TASK_INTERACTIONS`], the size of `sim-physics-v2`.
const SUITE_TASK_EPOCHS: usize = 12;

/// Interactions per epoch of a suite task: the first `interactions / (2 × 10)` objects are
/// training objects (at most half the interactions), the rest the two test splits in turn.
const SUITE_TASK_INTERACTIONS: usize = 200;

/// The suite tasks graspbench ships, on `protocol`'s retirement rule.
pub(super) fn suite_tasks(protocol: &TaskProtocol) -> Vec<Task> {
    SUITE_TASKS.iter().map(|t| suite_task(t, protocol)).collect()
}

fn suite_task(t: &SuiteTask, protocol: &TaskProtocol) -> Task {
    let manifest: SuiteFile = toml::from_str(t.manifest)
        .unwrap_or_else(|e| panic!("invariant: the committed {} parses (the task tests load it): {e}", t.manifest_path));
    let protocol =
        TaskProtocol { interactions: SUITE_TASK_INTERACTIONS, classification_window: SUITE_TASK_INTERACTIONS * 3 / 4, ..protocol.clone() };
    let train_objects = (SUITE_TASK_INTERACTIONS / (2 * protocol.max_attempts_per_object)) as u32;
    let suite = TaskSuite::from_suite_file(&manifest, t.folder, train_objects, t.build);
    let [train, similar, novel] = Split::ALL.map(|s| suite.split(s).count());
    Task {
        id: t.id.into(),
        description: format!(
            "{} ({train} train, {similar} test_similar, {novel} test_novel) graded by the rapier trial on the validated physics of \
             scenes/lab-v2.toml (arm, true perception) under the v2 rules, {SUITE_TASK_EPOCHS} epochs × {SUITE_TASK_INTERACTIONS} \
             interactions",
            t.what
        ),
        checkpoints: vec![50, 100, SUITE_TASK_INTERACTIONS],
        study: TaskStudy::Sim {
            oracle: OracleSpec::physics_at(truth_scene_v2(), Mount::Arm, Perception::Truth),
            objects: TaskObjects::Suite(suite),
            protocol,
            epochs: SUITE_TASK_EPOCHS,
            seed: 1,
            learner_params: LearnerParams::default(),
        },
        rules: TaskRules::v2(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suite_tasks_hold_every_split_and_name_how_to_build_their_folder() {
        for t in &SUITE_TASKS {
            let task = Task::find(t.id).unwrap();
            let suite = task.suite().unwrap();
            assert!(Split::ALL.iter().all(|&s| suite.split(s).count() > 0), "{}", t.id);
            assert_eq!(suite.build.as_deref(), Some(t.build));
            assert!(task.description.ends_with(&task.size_phrase()), "{}", task.description);
            assert!(task.grader().percept_names().contains(&"w_mm".to_string()));
        }
    }

    #[test]
    fn a_missing_suite_folder_names_the_command_that_builds_it() {
        let task = Task::find("objects-procedural-v2").unwrap();
        let mut suite = task.suite().unwrap().clone();
        suite.locate(std::path::Path::new("/nonexistent-graspbench-folder"));
        let err = suite.load(&crate::objects::LoadOptions::default()).unwrap_err().to_string();
        assert!(err.contains("`scripts/procedural-suite`") && err.contains("does not exist"), "{err}");
    }
}
