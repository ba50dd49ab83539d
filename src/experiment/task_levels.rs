//! The tasks of the richer percept and action levels (issue 34): the section 3.4 protocol on
//! random boxes, graded by the kinematic model, with the learner shown a range image or
//! choosing a grasp point and a preshape. Their levels live in the oracle's definition
//! (`oracle.percept`, `oracle.action`), so they are hashed with it; the v1 tasks, at the
//! default levels, serialise as they always did.

use super::{SimStudy, Task, TaskObjects, TaskProtocol, TaskRules, TaskStudy};
use crate::oracle::{KinematicOracle, OracleSpec};
use crate::scene::SceneSpec;
use crate::shape::{ActionLevel, PerceptLevel};

/// Epochs of a level task: fewer than the v1 study's 200, as a range-image learner does
/// more per choice.
const EPOCHS: usize = 50;

/// The kinematic model at `percept` and `action`, with the embedded scene's gripper.
fn kinematic(percept: PerceptLevel, action: ActionLevel) -> OracleSpec {
    let scene = SceneSpec::embedded();
    OracleSpec::Kinematic(KinematicOracle::default().with_levels(&scene, percept, action))
}

/// The level tasks graspbench ships, after the v1 ones.
pub(super) fn level_tasks(sim: &SimStudy, protocol: &TaskProtocol) -> Vec<Task> {
    let scene = SceneSpec::embedded();
    let offset_max_mm = sim.objects.blocking_mm.1.max(sim.objects.clearing_mm.1) / 2.0;
    let g = &scene.gripper;
    let preshape = ActionLevel::Preshape {
        offset_max_mm,
        opening_mm: [g.min_opening_mm, g.max_opening_mm],
        grip_force_n: [0.5, g.motor_force_limit_n],
    };
    let task = |id: &str, description: &str, oracle: OracleSpec| Task {
        id: id.into(),
        description: format!("{description}, {EPOCHS} epochs × {} interactions", protocol.interactions),
        checkpoints: vec![50, 100, 200, 300],
        study: TaskStudy::Sim {
            oracle,
            objects: TaskObjects::Boxes(sim.objects),
            protocol: protocol.clone(),
            epochs: EPOCHS,
            seed: sim.seed,
            learner_params: sim.learner_params,
        },
        rules: TaskRules::v1(),
    };
    vec![
        task(
            "sim-kinematic-range-v1",
            "random boxes seen as a 64 × 64 range image (heights, mm, and a validity mask, object-centred), the approach and \
             a grasp point along the long axis, graded by the kinematic model",
            kinematic(PerceptLevel::RangeImage, ActionLevel::ApproachPoint { offset_max_mm }),
        ),
        task(
            "sim-kinematic-preshape-v1",
            "random boxes seen as their extents, the approach, a grasp point, the opening before the close and the grip force, \
             graded by the kinematic model with a Coulomb hold force",
            kinematic(PerceptLevel::Extents, preshape),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_tasks_show_and_take_what_they_say() {
        let range = Task::find("sim-kinematic-range-v1").unwrap();
        let grader = range.grader();
        assert_eq!(grader.percept_fields(), PerceptLevel::RangeImage.fields());
        assert_eq!(grader.action_space().names, ["theta_deg", "phi_deg", "offset_mm"]);
        assert_eq!(grader.action_space().high[2], 45.0);
        let pre = Task::find("sim-kinematic-preshape-v1").unwrap().grader().action_space();
        assert_eq!(pre.names, ["theta_deg", "phi_deg", "offset_mm", "opening_mm", "grip_force_n"]);
        assert_eq!((pre.low[3], pre.high[3], pre.high[4]), (5.0, 70.0, 15.0));
        let json = serde_json::to_string(&range).unwrap();
        assert!(json.contains(r#""percept":"range_image","action":{"level":"approach_point","offset_max_mm":45.0}"#), "{json}");
        assert_ne!(range.hash(), Task::find("sim-kinematic-v1").unwrap().hash());
    }
}
