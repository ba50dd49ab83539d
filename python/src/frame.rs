//! The action frame for pictures of a grasp: the closing and approach axes of (θ, φ) from
//! `graspbench::shape` (the code the trial turns the gripper with), and the finger axis of the
//! trial's own gripper built at that pose, which they must agree with.

use graspbench::math::Iso;
use graspbench::scene::{finger_axis as built_finger_axis, SceneSpec};
use graspbench::shape::{approach_axis, approach_rotation, closing_axis};

/// `(closing, approach)`: the finger-closing axis and the approach direction (palm towards
/// the object) of approach (θ, φ) in degrees in an object frame whose w axis has yaw
/// `yaw_deg`, as world-frame unit vectors (x, y, z).
#[pyo3::pyfunction]
pub fn action_axes(yaw_deg: f64, theta_deg: f64, phi_deg: f64) -> ([f64; 3], [f64; 3]) {
    let yaw = yaw_deg.to_radians();
    (closing_axis(yaw, theta_deg, phi_deg), approach_axis(yaw, theta_deg, phi_deg))
}

/// The unit vector from one finger to the other of the built-in scene's gripper built open at
/// the pose the trial gives it for (θ, φ) in a frame of yaw `yaw_deg` (a check of
/// [`action_axes`] against the simulated gripper).
#[pyo3::pyfunction]
pub fn finger_axis(yaw_deg: f64, theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let mut pose = Iso::identity();
    pose.rotation = approach_rotation(yaw_deg.to_radians(), theta_deg, phi_deg);
    built_finger_axis(&SceneSpec::embedded().gripper, &pose).into()
}
