//! Tasks as files: a user's folder of objects made into a versioned suite task
//! ([`Task::from_folder`], `graspbench task new`), read back from its JSON file
//! ([`Task::load`], `bench --task-file`), and a task named by id or by file ([`Task::lookup`]).

use super::task::{TaskObjects, TaskProtocol, TaskStudy};
use super::{SimStudy, Task};
use crate::error::{Error, Result};
use crate::learn::LearnerParams;
use crate::objects::{LoadOptions, ObjectSource, SplitRule, TaskSuite};
use crate::oracle::{OracleSpec, Perception};
use crate::scene::{Mount, SceneSpec};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What `graspbench task new` makes a task of.
#[derive(Debug, Clone)]
pub struct FolderTask {
    /// The task's id (`my-objects-v1`).
    pub id: String,
    /// The folder of meshes.
    pub objects: PathBuf,
    /// Where the task file goes (its folder anchors the objects' relative path).
    pub out: PathBuf,
    /// How the objects are split.
    pub split: SplitRule,
    /// The master seed (splits and every epoch's streams).
    pub seed: u64,
    /// Epochs per learner.
    pub epochs: usize,
    /// Interactions per epoch.
    pub interactions: usize,
    /// What the learner perceives.
    pub perception: Perception,
}

impl Task {
    /// The suite task of a folder: the section 3.4 protocol graded by the rapier trial in the
    /// embedded scene (arm, `perception`), its epochs training on the `train` objects for the
    /// first `interactions / (2 × max attempts)` objects, then meeting the unseen test objects.
    pub fn from_folder(spec: &FolderTask) -> Result<Task> {
        crate::objects::check_name(&spec.id).map_err(|reason| Error::InvalidParam {
            name: "id".into(),
            value: spec.id.clone(),
            expected: reason,
        })?;
        let sim = SimStudy::default();
        let protocol = TaskProtocol {
            interactions: spec.interactions,
            max_attempts_per_object: sim.max_attempts_per_object,
            successes_to_retire: sim.successes_to_retire,
            classification_window: spec.interactions * 3 / 4,
        };
        let train_objects = (spec.interactions / (2 * protocol.max_attempts_per_object)).max(1) as u32;
        let task_dir = spec.out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let suite = TaskSuite::from_folder(&spec.objects, task_dir, spec.split, spec.seed, train_objects)?;
        let counts = crate::objects::suite::Split::ALL.map(|s| suite.split(s).count());
        let study = TaskStudy::Sim {
            oracle: OracleSpec::physics_at(SceneSpec::embedded(), Mount::Arm, spec.perception),
            objects: TaskObjects::Suite(suite),
            protocol,
            epochs: spec.epochs,
            seed: spec.seed,
            learner_params: LearnerParams::default(),
        };
        let task = Task {
            id: spec.id.clone(),
            description: format!(
                "the objects of {} ({} train, {} test_similar, {} test_novel) graded by the rapier trial, {} epochs × {} interactions",
                spec.objects.display(),
                counts[0],
                counts[1],
                counts[2],
                spec.epochs,
                spec.interactions
            ),
            checkpoints: [50, 100, 200, 300].into_iter().filter(|&c| c < spec.interactions).chain([spec.interactions]).collect(),
            study,
            // A new task plays by the task-fixed budget of the v2 rules.
            rules: super::TaskRules::v2(),
        };
        Ok(task)
    }

    /// Reads a task file (`task new`'s, or a run's `task.json`); a suite's folder is found
    /// relative to the file. Unreadable or malformed files are errors naming the file.
    pub fn load(path: &Path) -> Result<Task> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut task: Task = serde_json::from_str(&text).map_err(|e| Error::Config {
            path: path.to_path_buf(),
            line: Some(e.line()),
            field: None,
            reason: format!("not a task definition: {e}"),
        })?;
        if let Some(suite) = task.suite_mut() {
            suite.locate(path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")));
        }
        Ok(task)
    }

    /// Writes the task file at `path` (pretty JSON), atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        let json = serde_json::to_string_pretty(self).expect("invariant: a task serialises");
        crate::files::write_atomic(path, format!("{json}\n").as_bytes())
    }

    /// The task `text` names: a shipped id, or a task file (a path ending in `.json`).
    pub fn lookup(text: &str) -> Result<Task> {
        if text.ends_with(".json") || Path::new(text).is_file() {
            return Task::load(Path::new(text));
        }
        Task::find(text).map_err(|reason| Error::InvalidParam { name: "task".into(), value: text.into(), expected: reason })
    }

    /// The suite of a suite task.
    pub fn suite(&self) -> Option<&TaskSuite> {
        match &self.study {
            TaskStudy::Sim { objects: TaskObjects::Suite(suite), .. } => Some(suite),
            _ => None,
        }
    }

    fn suite_mut(&mut self) -> Option<&mut TaskSuite> {
        match &mut self.study {
            TaskStudy::Sim { objects: TaskObjects::Suite(suite), .. } => Some(suite),
            _ => None,
        }
    }

    /// The object stream of a simulation task's epochs: its random boxes, or its suite's
    /// objects checked against their hash and loaded (`None` for a laboratory task).
    pub fn object_source(&self) -> Result<Option<Arc<dyn ObjectSource>>> {
        Ok(match &self.study {
            TaskStudy::Sim { objects: TaskObjects::Boxes(boxes), .. } => Some(Arc::new(*boxes)),
            TaskStudy::Sim { objects: TaskObjects::Suite(suite), .. } => Some(Arc::new(suite.load(&LoadOptions::default())?)),
            TaskStudy::Lab { .. } => None,
        })
    }
}
