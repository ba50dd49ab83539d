//! What the richer action levels change in a trial ([`GraspAction`], issue 34): a grasp point
//! off the object's centre along the frame's l axis moves where the approach aims; a preshape
//! sets the fingers' opening before the close and the grip force they hold after it. The
//! trial's phases read both from the scene they run in, so a preshape is the scene with its
//! gripper's `max_opening_mm` and `grip_force_n` set to the action's (the fingers start, glide
//! and approach at that opening and close from it to the same minimum opening); the paper's
//! action changes nothing, so its trials stay bit for bit what they were.

use crate::scene::spec::SceneSpec;
use crate::shape::{ActionFrame, GraspAction};
use nalgebra::Vector3;

/// Where the approach aims for `action` in `frame`: the frame's centroid, moved
/// `action.offset_mm` along its l axis (a quarter turn anticlockwise from w, horizontal).
pub(super) fn aim_point(frame: &ActionFrame, action: &GraspAction) -> Vector3<f64> {
    let centroid = Vector3::from(frame.centroid_m);
    if action.offset_mm == 0.0 {
        return centroid;
    }
    let (sin, cos) = frame.w_yaw_rad.sin_cos();
    centroid + Vector3::new(-sin, cos, 0.0) * (action.offset_mm * 1e-3)
}

/// The scene `spec` with `action`'s preshape: the gripper opened to its `opening_mm` (kept
/// within the gripper's own smallest and largest opening) and holding its `grip_force_n`
/// (kept within 0 and the finger motor's limit); `None` where the action sets neither.
pub(super) fn preshaped_scene(spec: &SceneSpec, action: &GraspAction) -> Option<SceneSpec> {
    if action.opening_mm.is_none() && action.grip_force_n.is_none() {
        return None;
    }
    let mut tuned = spec.clone();
    let g = &mut tuned.gripper;
    if let Some(opening) = action.opening_mm {
        g.max_opening_mm = opening.clamp(g.min_opening_mm, spec.gripper.max_opening_mm);
    }
    if let Some(force) = action.grip_force_n {
        g.grip_force_n = force.clamp(0.0, g.motor_force_limit_n);
    }
    Some(tuned)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_action_keeps_the_scene_and_the_centroid() {
        let frame = ActionFrame { centroid_m: [0.1, -0.2, 0.05], w_yaw_rad: 0.3 };
        let action = GraspAction::approach(10.0, 20.0);
        assert_eq!(aim_point(&frame, &action), Vector3::new(0.1, -0.2, 0.05));
        assert!(preshaped_scene(&SceneSpec::embedded(), &action).is_none());
    }

    #[test]
    fn a_grasp_point_moves_along_l_and_a_preshape_sets_the_gripper() {
        let frame = ActionFrame { centroid_m: [0.0, 0.0, 0.05], w_yaw_rad: std::f64::consts::FRAC_PI_2 };
        let action = GraspAction { offset_mm: 20.0, opening_mm: Some(40.0), grip_force_n: Some(99.0), ..GraspAction::approach(0.0, 0.0) };
        // w along world y, so l along world −x.
        assert!((aim_point(&frame, &action) - Vector3::new(-0.02, 0.0, 0.05)).norm() < 1e-12);
        let spec = SceneSpec::embedded();
        let tuned = preshaped_scene(&spec, &action).unwrap();
        assert_eq!(tuned.gripper.max_opening_mm, 40.0);
        assert_eq!(tuned.gripper.grip_force_n, spec.gripper.motor_force_limit_n, "kept within the motor's limit");
        assert_eq!(tuned.gripper.min_opening_mm, spec.gripper.min_opening_mm);
    }
}
