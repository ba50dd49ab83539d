//! The epoch loop's rules on small oracles written for the purpose: when an object is
//! retired, which stream each draw comes from, and what the classification and greedy
//! vectors count.

use super::epoch::{run_epoch, EpochResult, Protocol, RecordKind};
use crate::learn::{predicts_success, Action, ActionSpace, LearnerParams, LearnerSpec, Outcome, Percept, Role};
use crate::objects::{RandomBoxes, TableObject};
use crate::oracle::{Attempt, GraspOracle, KinematicOracle, Sight};
use crate::seed::ExpRng;
use rand::Rng;
use std::sync::Mutex;

fn protocol(interactions: usize, classification_probe: bool) -> Protocol {
    Protocol {
        seed: 3,
        interactions,
        max_attempts_per_object: 10,
        successes_to_retire: 5,
        classification_probe,
        independent_test: false,
        schedule: None,
        learner_params: LearnerParams::default(),
    }
}

/// The kinematic oracle, but its outcomes follow `script` (cycled) in the order the epoch
/// asks for them.
struct Scripted {
    script: Vec<bool>,
    next: Mutex<usize>,
}

impl Scripted {
    fn new(script: &[bool]) -> Self {
        Scripted { script: script.to_vec(), next: Mutex::new(0) }
    }
}

impl GraspOracle for Scripted {
    fn percept_names(&self) -> Vec<String> {
        KinematicOracle::default().percept_names()
    }
    fn action_space(&self) -> ActionSpace {
        KinematicOracle::default().action_space()
    }
    fn perceive(&self, object: &TableObject, rng: &mut ExpRng) -> Sight {
        KinematicOracle::default().perceive(object, rng)
    }
    fn attempt(&self, _object: &TableObject, _sight: &Sight, _action: &Action, _rng: &mut ExpRng) -> Attempt {
        let mut next = self.next.lock().expect("the test oracle's lock is never poisoned");
        let success = self.script[*next % self.script.len()];
        *next += 1;
        Attempt {
            outcome: Outcome::from_success(success),
            mode: if success { "Success" } else { "Failure" },
            closing_extent_mm: 0.0,
            wall_ms: 0.0,
            quality: f64::from(u8::from(success)),
            detail: None,
        }
    }
}

/// The kinematic oracle whose perception draws from its stream, as the physics oracle's
/// re-placement and scan do: the percept is the truth plus up to ±2 mm of noise.
struct NoisyPerception(KinematicOracle);

impl GraspOracle for NoisyPerception {
    fn percept_names(&self) -> Vec<String> {
        self.0.percept_names()
    }
    fn action_space(&self) -> ActionSpace {
        self.0.action_space()
    }
    fn perceive(&self, object: &TableObject, rng: &mut ExpRng) -> Sight {
        let d = object.dims;
        let mut noisy = |v: f64| v + rng.random_range(-2.0..2.0);
        Sight::of_percept(Percept(vec![noisy(d.h_mm), noisy(d.w_mm), noisy(d.l_mm)]))
    }
    fn attempt(&self, object: &TableObject, sight: &Sight, action: &Action, rng: &mut ExpRng) -> Attempt {
        self.0.attempt(object, sight, action, rng)
    }
}

/// The object index of each interaction's first scheduled attempt.
fn objects_per_interaction(result: &EpochResult) -> Vec<u32> {
    let mut seen = Vec::new();
    for r in result.records.iter().filter(|r| matches!(r.kind, RecordKind::Attempt(_))) {
        if seen.len() == r.interaction as usize {
            seen.push(r.object);
        }
    }
    seen
}

fn run_scripted(kind: LearnerSpec, script: &[bool], interactions: usize) -> Vec<u32> {
    let result = run_epoch(&protocol(interactions, false), &kind, 0, &Scripted::new(script), &RandomBoxes::default()).unwrap();
    objects_per_interaction(&result)
}

#[test]
fn an_object_is_retired_after_ten_attempts() {
    let objects = run_scripted(spec("random"), &[false], 25);
    let expected: Vec<u32> = (0..25).map(|i| i / 10).collect();
    assert_eq!(objects, expected);
}

#[test]
fn an_object_is_retired_after_five_successes_in_a_row() {
    // One failure, then five successes: the object leaves after its sixth interaction.
    let objects = run_scripted(spec("random"), &[false, true, true, true, true, true], 12);
    assert_eq!(objects, [0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1]);
    // Four successes, a failure, four more: the run restarts, so ten attempts retire it.
    let script = [true, true, true, true, false, true, true, true, true, false];
    let objects = run_scripted(spec("random"), &script, 11);
    assert_eq!(objects, [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
}

#[test]
fn exploration_attempts_do_not_count_toward_the_run() {
    // Open loop alternates exploration and test. Successful explorations with failed tests
    // never build a run: ten interactions per object.
    let objects = run_scripted(spec("open_loop"), &[true, false], 12);
    assert_eq!(objects, [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1]);
    // Failed explorations with successful tests: five interactions retire the object.
    let objects = run_scripted(spec("open_loop"), &[false, true], 12);
    assert_eq!(objects, [0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 2]);
}

#[test]
fn the_probe_never_shifts_the_learners_own_attempts() {
    // The oracle's perception draws from the rng handed to it, as the physics oracle's
    // re-placements do; probing must draw from the probe stream, not the learner's oracle
    // stream.
    let oracle = NoisyPerception(KinematicOracle::default());
    let own = |probe: bool| {
        let result = run_epoch(&protocol(60, probe), &spec("ie_id3"), 1, &oracle, &RandomBoxes::default()).unwrap();
        let attempts: Vec<_> = result
            .records
            .iter()
            .filter(|r| matches!(r.kind, RecordKind::Attempt(_)))
            .map(|r| (r.object, r.percept.clone(), r.action.clone(), r.success))
            .collect();
        (attempts, result.records.iter().filter(|r| r.kind == RecordKind::Probe).count())
    };
    let (with, probes) = own(true);
    let (without, none) = own(false);
    assert_eq!((probes, none), (60, 0));
    let first_difference = with.iter().zip(&without).position(|(a, b)| a != b);
    assert!(with.len() == without.len() && first_difference.is_none(), "the attempts differ from attempt {first_difference:?} on");
}

#[test]
fn classification_and_greedy_vectors_score_the_greedy_attempt() {
    // A script with successes and failures, under IE-ID3 (probe) and open loop (test action).
    let script = [true, false, false, true, true, false, true];
    for (kind, greedy_kind) in [(spec("ie_id3"), RecordKind::Probe), (spec("open_loop"), RecordKind::Attempt(Role::Test))] {
        let result = run_epoch(&protocol(40, true), &kind, 0, &Scripted::new(&script), &RandomBoxes::default()).unwrap();
        let greedy: Vec<_> = result.records.iter().filter(|r| r.kind == greedy_kind).collect();
        assert_eq!(greedy.len(), 40, "{kind:?}");
        let classified: Vec<bool> = greedy.iter().map(|r| predicts_success(r.predicted) == r.success).collect();
        let succeeded: Vec<bool> = greedy.iter().map(|r| r.success).collect();
        assert_eq!(result.classified, classified, "{kind:?}");
        assert_eq!(result.greedy, succeeded, "{kind:?}");
        assert!(succeeded.contains(&true) && succeeded.contains(&false), "{kind:?}: the script mixes outcomes");
    }
    // Random has no greedy attempt of its own without a probe.
    let result = run_epoch(&protocol(5, false), &spec("random"), 0, &Scripted::new(&script), &RandomBoxes::default()).unwrap();
    assert!(result.classified.is_empty() && result.greedy.is_empty());
}

fn spec(name: &str) -> LearnerSpec {
    LearnerSpec::parse(name).unwrap()
}
