//! Versioned tasks as data: everything but the learner is fixed (oracle and scene, objects,
//! perception, protocol, epochs, seed), and a hash over the definition's canonical JSON
//! tells scores from different definitions apart. Anything that changes what a task
//! measures makes a new version of its id. Physics tasks embed the whole scene (the copy
//! built into graspbench), so the hash covers the gripper, the pad and the scanner too.

use super::task_scenes::{truth_scene, truth_scene_v2, v1_scene};
use super::{GraspSession, LabStudy, Retirement, SimStudy, TaskRules};
use crate::learn::LearnerParams;
use crate::objects::{RandomBoxes, TaskSuite, PAPER_OBJECTS};
use crate::oracle::{GraspOracle, OracleSpec, Perception};
use crate::scene::{Mount, PerceptAttributes, SceneSpec};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The rules of a section 3.4 epoch.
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

/// What a task runs: the section 3.4 protocol on a stream of objects, or the laboratory
/// protocol (one object grasped again and again per run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum TaskStudy {
    /// Epochs of the section 3.4 protocol: a fresh learner per epoch, random boxes.
    Sim {
        /// The grader.
        oracle: OracleSpec,
        /// The object stream: the random boxes of section 3.4, or an object suite.
        objects: TaskObjects,
        /// The epoch's rules.
        protocol: TaskProtocol,
        /// Epochs per learner.
        epochs: usize,
        /// Master seed.
        seed: u64,
        /// The shared learner settings (the paper's α values).
        learner_params: LearnerParams,
    },
    /// The laboratory experiment: per object, `runs` runs of `trials` grasps, each run a
    /// fresh learner; the learners take the place of the study's conditions.
    Lab {
        /// The scene.
        scene: Box<SceneSpec>,
        /// The objects, by name among the ones built into graspbench.
        objects: Vec<String>,
        /// The protocol (its `conditions` are empty: the benchmark's learners run instead).
        study: LabStudy,
    },
}

/// What a simulation task puts on the table. Untagged: the random boxes serialise as they
/// always did (the v1 hashes stay), a suite by its own fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TaskObjects {
    /// Section 3.4's random boxes.
    Boxes(RandomBoxes),
    /// A folder of objects with their splits ([`TaskSuite`]).
    Suite(TaskSuite),
}

/// A versioned benchmark task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Task {
    /// The id with its version (`sim-kinematic-v1`).
    pub id: String,
    /// One sentence on what it measures.
    pub description: String,
    /// Interactions (laboratory: trials) at which cumulative successes are reported.
    pub checkpoints: Vec<usize>,
    /// What runs.
    pub study: TaskStudy,
    /// The rules of play a version fixes (left out of the JSON, and so of the hash, where
    /// they are the v1 rules: the v1 tasks' definitions stay byte for byte what they were).
    #[serde(default, skip_serializing_if = "TaskRules::is_v1")]
    pub rules: TaskRules,
}

impl Task {
    /// Every task graspbench ships.
    pub fn all() -> Vec<Task> {
        let sim = SimStudy::default();
        let protocol = TaskProtocol {
            interactions: sim.interactions,
            max_attempts_per_object: sim.max_attempts_per_object,
            successes_to_retire: sim.successes_to_retire,
            classification_window: sim.classification_window,
        };
        let sim_study = |oracle, protocol, epochs| TaskStudy::Sim {
            oracle,
            objects: TaskObjects::Boxes(sim.objects),
            protocol,
            epochs,
            seed: sim.seed,
            learner_params: sim.learner_params,
        };
        let physics = OracleSpec::physics_at(truth_scene(), Mount::Arm, Perception::Truth);
        let lab = |id: &str, description: &str, scene: SceneSpec| Task {
            id: id.into(),
            description: description.into(),
            checkpoints: vec![10, 20, 30],
            study: TaskStudy::Lab {
                scene: Box::new(scene),
                objects: PAPER_OBJECTS.iter().map(|s| s.to_string()).collect(),
                study: LabStudy { conditions: Vec::new(), shape_comparison: false, ..LabStudy::default() },
            },
            rules: TaskRules::v1(),
        };
        let mut shape_scene = v1_scene();
        shape_scene.scanner.attributes = PerceptAttributes::ExtentsAndShape;
        let levels = super::task_levels::level_tasks(&sim, &protocol);
        let mut all = vec![
            Task {
                id: "sim-kinematic-v1".into(),
                description: "the section 3.4 study: random boxes, the kinematic oracle, 200 epochs × 300 interactions".into(),
                checkpoints: vec![50, 100, 200, 300],
                study: sim_study(sim.oracle.clone(), protocol.clone(), sim.epochs),
                rules: TaskRules::v1(),
            },
            Task {
                id: "sim-kinematic-v2".into(),
                description: "sim-kinematic-v1 under the v2 rules: one counted, learned-from attempt per interaction for every learner \
                              (its own schedule ignored) and an uncounted greedy probe, verdicts replicated on the evaluation seed, \
                              200 epochs × 300 interactions"
                    .into(),
                checkpoints: vec![50, 100, 200, 300],
                study: sim_study(sim.oracle.clone(), protocol.clone(), sim.epochs),
                rules: TaskRules::v2(),
            },
            Task {
                id: "sim-physics-v1".into(),
                description: "the section 3.4 protocol graded by the rapier trial (arm, true perception) on random boxes, 12 epochs × 200 interactions".into(),
                checkpoints: vec![50, 100, 200],
                study: sim_study(physics, TaskProtocol { interactions: 200, classification_window: 150, ..protocol }, 12),
                rules: TaskRules::v1(),
            },
            Task {
                id: "sim-physics-v2".into(),
                description: "sim-physics-v1 on the validated physics of scenes/lab-v2.toml under the v2 rules (one counted, \
                              learned-from attempt per interaction and an uncounted greedy probe), 12 epochs × 200 interactions"
                    .into(),
                checkpoints: vec![50, 100, 200],
                study: sim_study(
                    OracleSpec::physics_at(truth_scene_v2(), Mount::Arm, Perception::Truth),
                    TaskProtocol { interactions: 200, classification_window: 150, ..protocol.clone() },
                    12,
                ),
                rules: TaskRules::v2(),
            },
            lab("lab-v1", "the laboratory experiment: the paper's six objects, scanned, 20 runs × 30 trials per object", v1_scene()),
            lab(
                "lab-shape-v1",
                "lab-v1 with section 4.1's shape attributes in the percept: h, w, l and the superquadric's ε1, ε2 and a concavity measure",
                shape_scene,
            ),
        ];
        all.extend(levels);
        all.extend(super::task_objects::suite_tasks(&protocol));
        let physics_levels = super::task_physics_levels::physics_level_tasks(&all);
        all.extend(physics_levels);
        all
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

    /// Fresh learners per learner: epochs of a simulation task, objects × runs of a
    /// laboratory task.
    pub fn epochs(&self) -> usize {
        match &self.study {
            TaskStudy::Sim { epochs, .. } => *epochs,
            TaskStudy::Lab { objects, study, .. } => objects.len() * study.runs,
        }
    }

    /// Interactions per epoch (laboratory: trials per run).
    pub fn interactions(&self) -> usize {
        match &self.study {
            TaskStudy::Sim { protocol, .. } => protocol.interactions,
            TaskStudy::Lab { study, .. } => study.trials,
        }
    }

    /// The master seed.
    pub fn seed(&self) -> u64 {
        match &self.study {
            TaskStudy::Sim { seed, .. } => *seed,
            TaskStudy::Lab { study, .. } => study.seed,
        }
    }

    /// The size of a run of this definition in words: `200 epochs × 300 interactions`
    /// (laboratory: `20 runs × 30 trials per object`), as the shipped descriptions end.
    pub fn size_phrase(&self) -> String {
        match &self.study {
            TaskStudy::Sim { epochs, protocol, .. } => format!("{epochs} epochs × {} interactions", protocol.interactions),
            TaskStudy::Lab { study, .. } => format!("{} runs × {} trials per object", study.runs, study.trials),
        }
    }

    /// Applies `change` to the definition and rewrites the description's size to match:
    /// the shipped sentence's own size phrase replaced (or, where it has none, appended).
    fn resized(mut self, change: impl FnOnce(&mut TaskStudy)) -> Task {
        let before = self.size_phrase();
        change(&mut self.study);
        let after = self.size_phrase();
        if after != before {
            let what = self.description.strip_suffix(&format!(", {before}")).unwrap_or(&self.description);
            self.description = format!("{what}, {after}");
        }
        self
    }

    /// The shipped task this one was made from by `--epochs`, `--seed` or `--interactions`
    /// (`None` when it is the shipped definition itself, or no task of its id ships).
    pub fn changed_from_shipped(&self) -> Option<Task> {
        Task::find(&self.id).ok().filter(|shipped| shipped.hash() != self.hash())
    }

    /// What a user is told when their run's definition is not the shipped task's: its scores
    /// rank only beside runs of the same definition (hash), never beside the reference
    /// results; `None` for the shipped definition.
    pub fn changed_notice(&self) -> Option<String> {
        let shipped = self.changed_from_shipped()?;
        let short = |h: String| h[..12].to_string();
        Some(format!(
            "note: this run of {} ({}, seed {}; hash {}) is not the shipped definition ({}, seed {}; hash {}): \
             its scores rank only beside runs of the same settings, never beside the reference results of {}",
            self.id,
            self.size_phrase(),
            self.seed(),
            short(self.hash()),
            shipped.size_phrase(),
            shipped.seed(),
            short(shipped.hash()),
            self.id
        ))
    }

    /// The same task with `epochs` epochs (laboratory: runs per object). It changes the
    /// definition, so the hash, and the description's size.
    pub fn with_epochs(self, n: usize) -> Task {
        self.resized(|study| match study {
            TaskStudy::Sim { epochs, .. } => *epochs = n,
            TaskStudy::Lab { study, .. } => study.runs = n,
        })
    }

    /// The same task with another master seed.
    pub fn with_seed(mut self, s: u64) -> Task {
        match &mut self.study {
            TaskStudy::Sim { seed, .. } => *seed = s,
            TaskStudy::Lab { study, .. } => study.seed = s,
        }
        self
    }

    /// The same task with `n` interactions per epoch (laboratory: trials per run), for quick
    /// checks; windows shrink to fit and checkpoints beyond `n` are dropped.
    pub fn with_interactions(self, n: usize) -> Task {
        let mut task = self.resized(|study| match study {
            TaskStudy::Sim { protocol, .. } => {
                protocol.interactions = n;
                protocol.classification_window = protocol.classification_window.min(n);
            }
            TaskStudy::Lab { study, .. } => {
                study.trials = n;
                study.window = study.window.min(n);
            }
        });
        task.checkpoints.retain(|&c| c <= n);
        task
    }

    /// The oracle that grades this task's grasps (a laboratory task's: its scene with the
    /// study's jitter and φ cap).
    pub fn grader(&self) -> Arc<dyn GraspOracle> {
        match &self.study {
            TaskStudy::Sim { oracle, .. } => Arc::from(oracle.build()),
            TaskStudy::Lab { scene, study, .. } => Arc::new(study.oracle(scene)),
        }
    }

    /// The scene this task's physics trials run in (`None` for a kinematic task): what
    /// `graspbench scene export --task ID` writes, so that `graspbench trial --scene` can
    /// replay one of the task's grasps.
    pub fn scene(&self) -> Option<&SceneSpec> {
        match &self.study {
            TaskStudy::Sim { oracle: OracleSpec::Physics { scene, .. }, .. } | TaskStudy::Lab { scene, .. } => Some(scene),
            TaskStudy::Sim { .. } => None,
        }
    }

    /// When this task replaces an object (a laboratory run never does).
    pub fn retirement(&self) -> Retirement {
        match &self.study {
            TaskStudy::Sim { protocol, .. } => {
                Retirement { max_attempts: protocol.max_attempts_per_object, successes_to_retire: protocol.successes_to_retire }
            }
            TaskStudy::Lab { .. } => Retirement { max_attempts: usize::MAX, successes_to_retire: usize::MAX },
        }
    }

    /// This task's grasps one at a time, from the start of epoch `epoch` of master seed
    /// `seed` (the Python environment's core): the task's oracle, object stream and
    /// retirement rule. Simulation tasks only: a laboratory task's objects are its runs'.
    pub fn session(&self, seed: u64, epoch: u32) -> crate::Result<GraspSession> {
        let Some(objects) = self.object_source()? else {
            return Err(crate::Error::InvalidParam {
                name: "task".into(),
                value: self.id.clone(),
                expected: "a simulation task (sim-kinematic-v1, sim-physics-v1, a suite task) for one grasp at a time".into(),
            });
        };
        Ok(GraspSession::new(self.grader(), objects, self.retirement(), seed, epoch))
    }

    /// The simulation study a simulation task runs (without learners), with its oracle (a
    /// suite task's: its `objects` the default boxes, which it never draws; its objects are
    /// [`TaskSuite::load`]'s).
    pub fn sim_study(&self) -> Option<SimStudy> {
        let TaskStudy::Sim { oracle, objects, protocol, epochs, seed, learner_params } = &self.study else {
            return None;
        };
        Some(SimStudy {
            seed: *seed,
            epochs: *epochs,
            interactions: protocol.interactions,
            max_attempts_per_object: protocol.max_attempts_per_object,
            successes_to_retire: protocol.successes_to_retire,
            classification_window: protocol.classification_window,
            learners: Vec::new(),
            learner_params: *learner_params,
            oracle: oracle.clone(),
            objects: match objects {
                TaskObjects::Boxes(boxes) => *boxes,
                TaskObjects::Suite(_) => RandomBoxes::default(),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::spec::ScannerSpec;

    #[test]
    fn tasks_are_found_by_id_and_hashed_by_definition() {
        let t = Task::find("sim-kinematic-v1").unwrap();
        assert_eq!(t.sim_study().unwrap(), SimStudy { learners: Vec::new(), ..SimStudy::default() });
        assert_eq!(t.hash(), Task::find("sim-kinematic-v1").unwrap().hash());
        assert_ne!(t.clone().with_epochs(100).hash(), t.hash());
        assert_ne!(t.clone().with_seed(2).hash(), t.hash());
        assert_eq!(
            Task::find("nope").unwrap_err(),
            "unknown task 'nope'; the tasks are: sim-kinematic-v1, sim-kinematic-v2, sim-physics-v1, sim-physics-v2, lab-v1, lab-shape-v1, \
             sim-kinematic-range-v1, sim-kinematic-preshape-v1, objects-procedural-v2, objects-pybullet-v2, objects-procedural-range-v2, \
             sim-physics-preshape-v2"
        );
    }

    #[test]
    fn descriptions_follow_the_definition_and_a_changed_one_is_told() {
        let shipped = Task::find("sim-kinematic-v1").unwrap();
        assert!(shipped.description.ends_with(&shipped.size_phrase()), "the shipped sentence is the generated one");
        assert!(shipped.changed_notice().is_none());
        let short = shipped.clone().with_epochs(20);
        assert_eq!(short.description, "the section 3.4 study: random boxes, the kinematic oracle, 20 epochs × 300 interactions");
        assert!(!short.description.contains("200 epochs"));
        let notice = short.changed_notice().unwrap();
        assert!(notice.contains("20 epochs × 300 interactions") && notice.contains("200 epochs × 300 interactions"), "{notice}");
        assert!(notice.contains("never beside the reference results"), "{notice}");
        let quick = Task::find("lab-shape-v1").unwrap().with_epochs(2).with_interactions(12);
        assert!(quick.description.ends_with(", 2 runs × 12 trials per object"), "{}", quick.description);
        let lab = Task::find("lab-v1").unwrap().with_interactions(12);
        assert_eq!(lab.description, "the laboratory experiment: the paper's six objects, scanned, 20 runs × 12 trials per object");
        // A seed changes the hash but not the size.
        let seeded = shipped.clone().with_seed(7);
        assert_eq!(seeded.description, shipped.description);
        assert!(seeded.changed_notice().unwrap().contains("seed 7"));
        // Resized back to the shipped size, the task is the shipped one again.
        assert_eq!(short.with_epochs(200).hash(), shipped.hash());
    }

    #[test]
    fn the_laboratory_task_is_the_paper_lab_study_without_its_conditions() {
        let lab = Task::find("lab-v1").unwrap();
        assert_eq!(lab.epochs(), 6 * 20);
        assert_eq!(lab.interactions(), 30);
        assert!(lab.sim_study().is_none());
        let quick = lab.clone().with_epochs(2).with_interactions(12);
        assert_eq!((quick.epochs(), quick.interactions()), (12, 12));
        assert_eq!(quick.checkpoints, vec![10]);
        let TaskStudy::Lab { study, .. } = &quick.study else { unreachable!() };
        assert_eq!(study.window, 10);
    }

    #[test]
    fn the_shape_task_adds_the_section_4_1_attributes_and_truth_tasks_ignore_the_scanner() {
        let names = |id: &str| Task::find(id).unwrap().grader().percept_names();
        assert_eq!(names("lab-v1"), ["h_mm", "w_mm", "l_mm"]);
        assert_eq!(names("lab-shape-v1"), ["h_mm", "w_mm", "l_mm", "eps1", "eps2", "concavity"]);
        assert_ne!(Task::find("lab-shape-v1").unwrap().hash(), Task::find("lab-v1").unwrap().hash());
        // The truth-perception physics task keeps the v1 scanner whatever the default's; the
        // rest of its scene is the embedded one, stepped every tick (no glide: v1 tasks
        // measure what they always measured, and the field is left out of their hash).
        let TaskStudy::Sim { oracle: OracleSpec::Physics { scene, .. }, .. } = Task::find("sim-physics-v1").unwrap().study else {
            unreachable!()
        };
        assert_eq!(scene.scanner, ScannerSpec::v1());
        assert_eq!(scene.trial.lift_accel_m_s2, None, "the v1 tasks keep the velocity-step lift");
        assert_eq!(SceneSpec { scanner: SceneSpec::embedded().scanner, ..*scene.clone() }, v1_scene());
        assert_eq!(scene.integration.glide_clearance_m, 0.0);
        assert_eq!(scene.integration.held_dt_s, None);
        assert!(!serde_json::to_string(&scene.integration).unwrap().contains("glide"));
        // The default attributes are left out of the serialised scanner: a v1 scene keeps its form.
        assert!(!serde_json::to_string(&ScannerSpec::v1()).unwrap().contains("attributes"));
    }

    #[test]
    fn a_different_scene_is_a_different_physics_task() {
        let t = Task::find("sim-physics-v1").unwrap();
        let mut wider = t.clone();
        if let TaskStudy::Sim { oracle: OracleSpec::Physics { scene, .. }, .. } = &mut wider.study {
            scene.gripper.max_opening_mm += 1.0;
        }
        assert_ne!(wider.hash(), t.hash());
    }
}
