//! The object-centred action frame of section 3.1: where the approach aims (the visual
//! centroid) and the axis θ is measured from (the object's w axis), with the rotation that
//! turns an approach (θ, φ) into a gripper orientation. The trial takes a frame from its
//! caller, so a protocol can aim with what the scanner saw rather than with the true pose.

use super::axis_angle;
use crate::math::Iso;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// The gripper's orientation for approach (θ, φ) in an object frame whose yaw is `yaw_rad`:
/// starting straight down with the fingers closing along the object's w axis, then
/// `Rz(θ)·Rx(φ)` in the object frame (the kinematic oracle's default reading).
pub fn approach_rotation(yaw_rad: f64, theta_deg: f64, phi_deg: f64) -> UnitQuaternion<f64> {
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta_deg.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), phi_deg.to_radians())
        * down
}

/// The finger-closing axis of approach (θ, φ) in an object frame of yaw `yaw_rad`, world
/// frame: the gripper's x axis under [`approach_rotation`], `(cos(yaw + θ), sin(yaw + θ), 0)`
/// (φ turns the approach about this axis, so it stays horizontal). Pictures of a grasp draw
/// the jaws along it (`graspbench.render`).
pub fn closing_axis(yaw_rad: f64, theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    (approach_rotation(yaw_rad, theta_deg, phi_deg) * Vector3::x()).into()
}

/// The approach direction (palm towards the object) of approach (θ, φ) in an object frame of
/// yaw `yaw_rad`, world frame: the gripper's z axis under [`approach_rotation`], straight
/// down at φ = 0.
pub fn approach_axis(yaw_rad: f64, theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    (approach_rotation(yaw_rad, theta_deg, phi_deg) * Vector3::z()).into()
}

/// The object-centred action frame of section 3.1: θ is measured from the object's w axis,
/// φ from the vertical, and the approach aims at the visual centroid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActionFrame {
    /// The point the approach aims at (the visual centroid), world frame, m.
    pub centroid_m: [f64; 3],
    /// Yaw of the w axis about the world z axis, rad (at θ = 0 the fingers close along it).
    pub w_yaw_rad: f64,
}

impl ActionFrame {
    /// The frame of an object at `pose`: its origin and the yaw of its x (w) axis.
    pub fn of_pose(pose: &Iso) -> Self {
        let t = pose.translation.vector;
        // An axis, like a fitted one.
        ActionFrame { centroid_m: [t.x, t.y, t.z], w_yaw_rad: axis_angle(yaw_of(pose)) }
    }

    /// The same frame with its w axis turned a quarter turn (to the object's y axis): the
    /// canonical frame of an object whose x extent is the longer one, since the canonical w
    /// is the shorter horizontal extent.
    pub fn turned_quarter(&self) -> Self {
        ActionFrame { w_yaw_rad: axis_angle(self.w_yaw_rad + std::f64::consts::FRAC_PI_2), ..*self }
    }

    /// How far this frame is from `truth`: the centroid distance (m) and the angle between
    /// the two w axes (degrees, in [0, 90]; an axis has no direction).
    pub fn error_to(&self, truth: &ActionFrame) -> (f64, f64) {
        let d = Vector3::from(self.centroid_m) - Vector3::from(truth.centroid_m);
        let yaw = wrap_deg((self.w_yaw_rad - truth.w_yaw_rad).to_degrees()).abs();
        (d.norm(), if yaw > 90.0 { 180.0 - yaw } else { yaw })
    }
}

/// An angle in degrees wrapped into [−180, 180).
pub fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

/// Rotation about the vertical of a pose's x axis, rad.
pub fn yaw_of(pose: &Iso) -> f64 {
    let x = pose.rotation * Vector3::x();
    x.y.atan2(x.x)
}
