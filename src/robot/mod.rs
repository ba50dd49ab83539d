//! The robot arm: a PUMA 560 (Corke's standard-DH model `mdl_puma560`) with forward and
//! closed-form inverse kinematics ([`puma`]), and the joint-space and Cartesian moves the grasp
//! trial drives each physics step ([`trajectory`]).
//!
//! Units are SI throughout: metres and radians (the `arm` command takes degrees and converts).
//!
//! ```
//! use graspbench::robot::Puma560;
//! let arm = Puma560::new();
//! let pose = arm.forward(&[0.0; 6]);
//! // Corke's qz: the upper arm along x, the forearm straight up, offset d3 to the right.
//! assert!((pose.translation.vector - nalgebra::Vector3::new(0.4521, -0.15005, 0.4318)).norm() < 1e-12);
//! let q = arm.nearest_solution(&pose, &[0.1, 0.1, -0.1, 0.2, 0.3, 0.0]).unwrap();
//! assert!((arm.forward(&q).translation.vector - pose.translation.vector).norm() < 1e-12);
//! ```

pub mod branch;
pub mod puma;
pub mod trajectory;

pub use branch::{ArmConfig, Elbow, IkBranch, Shoulder, Wrist};
pub use puma::{DhRow, JointRange, Puma560};
pub use trajectory::{quintic, CartesianPath, JointMove, JointPath, PathParams};

use crate::error::{Error, Result};
use nalgebra::{Quaternion, UnitQuaternion};

/// How far from 1 a quaternion's norm may be and still be accepted (and normalised) by
/// [`unit_quaternion`].
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// The rotation of the quaternion (w, x, y, z), normalised if its norm is within
/// [`QUATERNION_NORM_TOLERANCE`] of 1; any other quaternion (zero, non-unit, not finite) is an
/// [`Error::InvalidParam`].
pub fn unit_quaternion(w: f64, x: f64, y: f64, z: f64) -> Result<UnitQuaternion<f64>> {
    let q = Quaternion::new(w, x, y, z);
    let norm = q.norm();
    if !norm.is_finite() || (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(Error::InvalidParam {
            name: "quaternion (w, x, y, z)".into(),
            value: format!("({w}, {x}, {y}, {z}) with norm {norm}"),
            expected: format!("a unit quaternion (norm within {QUATERNION_NORM_TOLERANCE} of 1)"),
        });
    }
    Ok(UnitQuaternion::from_quaternion(q))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_quaternion_normalises_nearly_unit_and_rejects_the_rest() {
        // 2 · 0.707² = 0.999698, norm 0.99985: nearly unit, normalised to exactly unit.
        let q = unit_quaternion(0.707, 0.0, 0.0, 0.707).unwrap();
        assert!((q.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        for bad in [[0.0; 4], [2.0, 0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0, 1.0], [0.5, 0.5, 0.5, 0.4]] {
            let e = unit_quaternion(bad[0], bad[1], bad[2], bad[3]).unwrap_err().to_string();
            assert!(e.contains("expected a unit quaternion"), "{e}");
        }
    }
}
