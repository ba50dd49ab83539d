//! The richer percept and action levels on the rapier trial (issue 34): tasks made from two
//! shipped v2 tasks by changing only what the learner sees and chooses, so that their scores
//! compare with those of the task they come from.
//!
//! * `objects-procedural-range-v2`: `objects-procedural-v2` (the procedural suite and its
//!   frozen novel split, the arm, the v2 rules) scanned by `scenes/lab-v2.toml`'s own scanner,
//!   the learner shown the scan as a 64 × 64 range image in the perceived object-centred frame
//!   and choosing the approach and a grasp point along the perceived long axis.
//! * `sim-physics-preshape-v2`: `sim-physics-v2` (random boxes, true perception) with the
//!   learner choosing the approach, a grasp point, the opening before the close and the grip
//!   force.
//!
//! Their levels live in the oracle's definition (`oracle.percept`, `oracle.action`), so they
//! are hashed with it, and the tasks they come from keep their definitions.

use super::task_scenes::lab_v2_scene;
use super::{Task, TaskStudy};
use crate::oracle::{OracleSpec, Perception};
use crate::scene::Mount;
use crate::shape::{ActionLevel, PerceptLevel};

/// The grasp point's range on the procedural suite, ±mm: half its longest objects (turned
/// parts up to 170 mm long, objects/procedural.rs), so that every point on every object can
/// be chosen; a point beyond a shorter object's end closes on nothing.
const PROCEDURAL_OFFSET_MAX_MM: f64 = 85.0;

/// The grasp point's range on the random boxes, ±mm: half the longest box (90 mm), as for
/// the kinematic level tasks.
const BOX_OFFSET_MAX_MM: f64 = 45.0;

/// The physics level tasks, made from the shipped tasks in `shipped` (their ids are
/// invariants of the task list; the task tests load every task).
pub(super) fn physics_level_tasks(shipped: &[Task]) -> Vec<Task> {
    let base =
        |id: &str| shipped.iter().find(|t| t.id == id).cloned().unwrap_or_else(|| panic!("invariant: graspbench ships the task {id}"));
    vec![range_task(base("objects-procedural-v2")), preshape_task(base("sim-physics-v2"))]
}

/// `objects-procedural-v2` scanned, shown as a range image, grasped at a chosen point.
fn range_task(mut task: Task) -> Task {
    let TaskStudy::Sim { oracle, .. } = &mut task.study else { unreachable!("invariant: objects-procedural-v2 is a simulation task") };
    *oracle = OracleSpec::Physics {
        scene: Box::new(lab_v2_scene()),
        mount: Mount::Arm,
        perception: Perception::Scan,
        percept: PerceptLevel::RangeImage,
        action: ActionLevel::ApproachPoint { offset_max_mm: PROCEDURAL_OFFSET_MAX_MM },
    };
    task.id = "objects-procedural-range-v2".into();
    task.description = format!(
        "objects-procedural-v2 (the procedural suite and its frozen splits, the arm, the v2 rules) scanned by scenes/lab-v2.toml's \
         scanner and shown as a 64 × 64 range image (heights above the pad, mm, and a validity mask, in the perceived object-centred \
         frame); the action is the approach and a grasp point within ±{PROCEDURAL_OFFSET_MAX_MM} mm along the perceived long axis, {}",
        task.size_phrase()
    );
    task
}

/// `sim-physics-v2` with the preshape: a grasp point, the opening and the grip force.
fn preshape_task(mut task: Task) -> Task {
    let TaskStudy::Sim { oracle: OracleSpec::Physics { scene, action, .. }, .. } = &mut task.study else {
        unreachable!("invariant: sim-physics-v2 is a physics simulation task")
    };
    let g = &scene.gripper;
    // A grip below the check's threshold fails its own check: the range starts there.
    *action = ActionLevel::Preshape {
        offset_max_mm: BOX_OFFSET_MAX_MM,
        opening_mm: [g.min_opening_mm, g.max_opening_mm],
        grip_force_n: [scene.guards.check_n, g.motor_force_limit_n],
    };
    task.id = "sim-physics-preshape-v2".into();
    task.description = format!(
        "sim-physics-v2 (random boxes, the arm, true perception, scenes/lab-v2.toml, the v2 rules) with the action the approach, \
         a grasp point within ±{BOX_OFFSET_MAX_MM} mm along the long axis, the fingers' opening before the close (mm, the gripper's \
         range) and the grip force (N, from the check's threshold to the finger motor's limit), {}",
        task.size_phrase()
    );
    task
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_physics_level_tasks_show_and_take_what_they_say() {
        let range = Task::find("objects-procedural-range-v2").unwrap();
        let grader = range.grader();
        assert_eq!(grader.percept_fields(), PerceptLevel::RangeImage.fields());
        assert_eq!(grader.action_space().names, ["theta_deg", "phi_deg", "offset_mm"]);
        assert_eq!(grader.action_space().high[2], PROCEDURAL_OFFSET_MAX_MM);
        assert_eq!(range.suite(), Task::find("objects-procedural-v2").unwrap().suite(), "the same objects and splits");
        let pre = Task::find("sim-physics-preshape-v2").unwrap();
        let space = pre.grader().action_space();
        assert_eq!(space.names, ["theta_deg", "phi_deg", "offset_mm", "opening_mm", "grip_force_n"]);
        assert_eq!((space.low[3], space.high[3], space.low[4], space.high[4]), (5.0, 70.0, 1.0, 15.0));
        assert_eq!(pre.grader().percept_names(), ["h_mm", "w_mm", "l_mm"]);
        let json = serde_json::to_string(&range).unwrap();
        assert!(json.contains(r#""perception":"scan","percept":"range_image","action":{"level":"approach_point","offset_max_mm":85.0}"#));
        for t in [&range, &pre] {
            assert!(t.description.ends_with(&t.size_phrase()), "{}", t.description);
        }
    }
}
