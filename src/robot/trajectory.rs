//! Arm motions sampled in time, for the grasp trial to read a joint target each physics step:
//! a smooth joint-space move ([`JointMove`]) and a straight-line tool path ([`CartesianPath`])
//! solved into joint positions up front ([`JointPath`]), so an unreachable or discontinuous
//! path fails before the arm moves.
//!
//! Both use the quintic time scaling s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (τ = t / duration), which
//! starts and ends with zero velocity and zero acceleration.

use super::puma::Puma560;
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

/// Quintic time scaling of `tau` ∈ [0, 1] (clamped; NaN gives 0): 10τ³ − 15τ⁴ + 6τ⁵, with
/// s(0) = 0 and s(1) = 1 exactly and zero first and second derivatives at both ends.
pub fn quintic(tau: f64) -> f64 {
    if tau.is_nan() || tau <= 0.0 {
        return 0.0;
    }
    if tau >= 1.0 {
        return 1.0;
    }
    tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
}

/// A duration that must be finite and positive, s.
fn check_duration(duration: f64) -> Result<()> {
    if duration.is_finite() && duration > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParam { name: "duration".into(), value: duration.to_string(), expected: "a finite time > 0 s".into() })
    }
}

/// `(1 − s)·a + s·b`, exact at s = 0 and s = 1.
fn lerp(a: f64, b: f64, s: f64) -> f64 {
    (1.0 - s) * a + s * b
}

/// A joint-space move from `start` to `end` (rad) over `duration` (s), with quintic timing.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMove {
    start: [f64; 6],
    end: [f64; 6],
    duration: f64,
}

impl JointMove {
    /// A move between two joint vectors (rad, finite) taking `duration` s (finite, > 0).
    pub fn new(start: [f64; 6], end: [f64; 6], duration: f64) -> Result<Self> {
        check_duration(duration)?;
        if let Some(v) = start.iter().chain(&end).find(|v| !v.is_finite()) {
            return Err(Error::InvalidParam {
                name: "joint move position".into(),
                value: v.to_string(),
                expected: "finite radians".into(),
            });
        }
        Ok(JointMove { start, end, duration })
    }

    /// The joint positions at the start, rad.
    pub fn start(&self) -> [f64; 6] {
        self.start
    }

    /// The joint positions at the end, rad.
    pub fn end(&self) -> [f64; 6] {
        self.end
    }

    /// How long the move takes, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The joint positions at time `t` s after the start (held at the ends outside [0, duration]).
    pub fn sample(&self, t: f64) -> [f64; 6] {
        let s = quintic(t / self.duration);
        std::array::from_fn(|i| lerp(self.start[i], self.end[i], s))
    }
}

/// How a [`CartesianPath`] is solved into joint positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathParams {
    /// Intervals between solved samples (≥ 1); the path is solved at `steps + 1` poses equally
    /// spaced in time. Use one per physics step to follow the line at every step.
    pub steps: usize,
    /// Largest change of any joint between consecutive samples, rad; a bigger step means the
    /// nearest IK branch jumped (typically near a singularity) and the path is rejected.
    pub max_joint_step: f64,
}

impl Default for PathParams {
    /// 100 steps, at most 0.25 rad (≈ 14°) per joint per step.
    fn default() -> Self {
        PathParams { steps: 100, max_joint_step: 0.25 }
    }
}

/// A straight-line tool path between two tool poses in the arm's base frame (the frame of
/// [`Puma560::forward`]; convert world poses with [`Puma560::to_base`]): position interpolated
/// linearly, orientation by slerp (shortest rotation), both with quintic timing over `duration`.
#[derive(Debug, Clone, PartialEq)]
pub struct CartesianPath {
    start: Isometry3<f64>,
    end: Isometry3<f64>,
    duration: f64,
}

impl CartesianPath {
    /// A path from `start` to `end` (tool poses in the base frame, m) taking `duration` s.
    pub fn new(start: Isometry3<f64>, end: Isometry3<f64>, duration: f64) -> Result<Self> {
        check_duration(duration)?;
        for (name, pose) in [("path start pose", &start), ("path end pose", &end)] {
            if !pose.translation.vector.iter().chain(pose.rotation.coords.iter()).all(|v| v.is_finite()) {
                return Err(Error::InvalidParam { name: name.into(), value: format!("{pose}"), expected: "finite numbers".into() });
            }
        }
        Ok(CartesianPath { start, end, duration })
    }

    /// How long the path takes, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The tool pose at path fraction `s` ∈ [0, 1] (clamped): exactly `start` at 0 and `end` at 1.
    pub fn pose_at_fraction(&self, s: f64) -> Isometry3<f64> {
        if s.is_nan() || s <= 0.0 {
            return self.start;
        }
        if s >= 1.0 {
            return self.end;
        }
        let (a, b) = (self.start.translation.vector, self.end.translation.vector);
        let position = Translation3::new(lerp(a.x, b.x, s), lerp(a.y, b.y, s), lerp(a.z, b.z, s));
        // Slerp as q0 · exp(s · log(q0⁻¹ q1)): `angle()` takes the shortest rotation and is
        // accurate for tiny angles (nalgebra's `slerp` panics on nearly equal rotations).
        let delta = self.start.rotation.inverse() * self.end.rotation;
        let rotation = self.start.rotation * UnitQuaternion::from_scaled_axis(delta.scaled_axis() * s);
        Isometry3::from_parts(position, rotation)
    }

    /// The tool pose at time `t` s after the start (held at the ends outside [0, duration]).
    pub fn pose_at(&self, t: f64) -> Isometry3<f64> {
        self.pose_at_fraction(quintic(t / self.duration))
    }

    /// Solves the path for `arm` starting from joint positions `current` (rad): at each of the
    /// `steps + 1` sample times, the within-limits IK branch nearest the previous sample
    /// ([`Puma560::nearest_solution`]; the first is compared with `current`). Fails with
    /// [`Error::InvalidParam`] naming the sample and the reason if a pose is out of reach, has
    /// no branch within the joint limits, or needs a joint step above `params.max_joint_step`.
    pub fn plan(&self, arm: &Puma560, current: &[f64; 6], params: &PathParams) -> Result<JointPath> {
        if params.steps == 0 {
            return Err(Error::InvalidParam { name: "path steps".into(), value: "0".into(), expected: "at least 1".into() });
        }
        if !(params.max_joint_step.is_finite() && params.max_joint_step > 0.0) {
            let value = params.max_joint_step.to_string();
            return Err(Error::InvalidParam { name: "max joint step".into(), value, expected: "a finite angle > 0 rad".into() });
        }
        if let Some(v) = current.iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidParam {
                name: "current joint position".into(),
                value: v.to_string(),
                expected: "finite radians".into(),
            });
        }
        let dt = self.duration / params.steps as f64;
        let mut previous = *current;
        let mut joint_positions = Vec::with_capacity(params.steps + 1);
        for i in 0..=params.steps {
            let t = if i == params.steps { self.duration } else { i as f64 * dt };
            let pose = self.pose_at(t);
            let fail = |expected: String| {
                let p = pose.translation.vector;
                Error::InvalidParam {
                    name: format!("Cartesian path sample {i} of 0..={} (t = {t:.4} s)", params.steps),
                    value: format!("tool at ({:.4}, {:.4}, {:.4}) m in the base frame", p.x, p.y, p.z),
                    expected,
                }
            };
            let Some(q) = arm.nearest_solution(&pose, &previous) else {
                let reachable = arm.inverse(&pose).map(|b| !b.is_empty()).unwrap_or(false);
                return Err(fail(if reachable {
                    "a pose with an IK branch within the joint limits (every branch violates a limit)".into()
                } else {
                    "a pose inside the arm's workspace (this one is out of reach)".into()
                }));
            };
            let (joint, step) = (0..6).map(|j| (j, (q[j] - previous[j]).abs())).fold((0, 0.0), |m, c| if c.1 > m.1 { c } else { m });
            if step > params.max_joint_step {
                return Err(fail(format!(
                    "a joint step of at most {} rad (joint {} would move {step:.4} rad: the nearest IK branch jumps, e.g. near a singularity)",
                    params.max_joint_step,
                    joint + 1
                )));
            }
            joint_positions.push(q);
            previous = q;
        }
        Ok(JointPath { dt, joint_positions })
    }
}

/// Joint positions solved at equally spaced times, read back by piecewise-linear interpolation.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPath {
    dt: f64,
    joint_positions: Vec<[f64; 6]>,
}

impl JointPath {
    /// The solved joint positions (rad), one per sample, the first at t = 0 and the last at the end.
    pub fn joint_positions(&self) -> &[[f64; 6]] {
        &self.joint_positions
    }

    /// The time of sample `i`, s.
    pub fn time_of(&self, i: usize) -> f64 {
        i as f64 * self.dt
    }

    /// The duration, s.
    pub fn duration(&self) -> f64 {
        self.time_of(self.joint_positions.len() - 1)
    }

    /// The joint positions at time `t` s (exact at the sample times; linear in between; held
    /// at the ends outside the path). Between samples the tool leaves the line by O(step²).
    pub fn sample(&self, t: f64) -> [f64; 6] {
        let last = self.joint_positions.len() - 1;
        let x = if t.is_nan() { 0.0 } else { (t / self.dt).clamp(0.0, last as f64) };
        let i = (x.floor() as usize).min(last.saturating_sub(1));
        let f = x - i as f64;
        if last == 0 || f <= 0.0 {
            return self.joint_positions[i];
        }
        let (a, b) = (self.joint_positions[i], self.joint_positions[i + 1]);
        std::array::from_fn(|j| lerp(a[j], b[j], f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};

    #[test]
    fn quintic_is_exact_at_the_ends_and_symmetric() {
        assert_eq!(quintic(0.0), 0.0);
        assert_eq!(quintic(1.0), 1.0);
        assert_eq!(quintic(-1.0), 0.0);
        assert_eq!(quintic(2.0), 1.0);
        assert_eq!(quintic(f64::NAN), 0.0);
        // s(1/2) = 10/8 − 15/16 + 6/32 = 0.5.
        assert!((quintic(0.5) - 0.5).abs() < 1e-15);
        // s(τ) + s(1 − τ) = 1.
        for tau in [0.1, 0.27, 0.4] {
            assert!((quintic(tau) + quintic(1.0 - tau) - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn joint_move_hits_its_endpoints_exactly() {
        let (q0, q1) = ([0.1, -0.2, 0.3, 1.0, -1.3, 2.0], [0.7, 0.4, -1.1, -0.5, 0.9, -3.0]);
        let m = JointMove::new(q0, q1, 2.0).unwrap();
        assert_eq!(m.sample(0.0), q0);
        assert_eq!(m.sample(2.0), q1);
        assert_eq!(m.sample(5.0), q1);
        // Halfway in time is halfway in space: q1·0.5 + q0·0.5 for joint 1 = 0.4.
        assert!((m.sample(1.0)[0] - 0.4).abs() < 1e-15);
        assert!(JointMove::new(q0, q1, 0.0).is_err());
        assert!(JointMove::new([f64::NAN; 6], q1, 1.0).is_err());
    }

    #[test]
    fn cartesian_samples_lie_on_the_line_and_the_ends_are_exact() {
        let arm = Puma560::new();
        let q0 = [0.2, 0.6, -2.6, 0.3, 0.7, -0.4];
        let start = arm.forward(&q0);
        let end = Isometry3::from_parts(
            Translation3::from(start.translation.vector + Vector3::new(0.08, -0.05, -0.12)),
            UnitQuaternion::from_euler_angles(0.2, -0.1, 0.3) * start.rotation,
        );
        let path = CartesianPath::new(start, end, 1.5).unwrap();
        assert_eq!(path.pose_at(0.0), start);
        assert_eq!(path.pose_at(1.5), end);
        let params = PathParams { steps: 60, max_joint_step: 0.1 };
        let planned = path.plan(&arm, &q0, &params).unwrap();
        assert_eq!(planned.joint_positions().len(), 61);
        let (a, b) = (Point3::from(start.translation.vector), Point3::from(end.translation.vector));
        let dir = (b - a).normalize();
        for (i, q) in planned.joint_positions().iter().enumerate() {
            let tool = arm.forward(q);
            let p = Point3::from(tool.translation.vector);
            let off_line = ((p - a) - dir * (p - a).dot(&dir)).norm();
            assert!(off_line < 1e-9, "sample {i}: {off_line} m off the line");
            let want = path.pose_at(planned.time_of(i));
            assert!((p - Point3::from(want.translation.vector)).norm() < 1e-9, "sample {i}");
            assert!(tool.rotation.angle_to(&want.rotation) < 1e-9, "sample {i}");
        }
        assert!(arm.forward(&planned.sample(0.0)).translation.vector.relative_eq(&start.translation.vector, 1e-12, 1e-12));
        assert!((arm.forward(&planned.sample(1.5)).translation.vector - end.translation.vector).norm() < 1e-12);
        assert!(planned.joint_positions()[0].iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-9), "starts where the arm is");
    }

    #[test]
    fn unreachable_and_jumping_paths_name_the_sample() {
        let arm = Puma560::new();
        let q0 = [0.0, 0.5, -2.6, 0.0, 0.6, 0.0];
        let start = arm.forward(&q0);
        let far = Isometry3::from_parts(Translation3::new(2.0, 0.0, 0.3), start.rotation);
        let e = CartesianPath::new(start, far, 1.0).unwrap().plan(&arm, &q0, &PathParams::default()).unwrap_err().to_string();
        assert!(e.contains("Cartesian path sample") && e.contains("out of reach"), "{e}");
        // Starting from a configuration far from the path's first pose: the first step jumps.
        let e = CartesianPath::new(start, start, 1.0).unwrap().plan(&arm, &[0.0, 0.5, -2.6, 1.5, 0.6, 0.0], &PathParams::default());
        let e = e.unwrap_err().to_string();
        assert!(e.contains("sample 0 of 0..=100") && e.contains("joint 4"), "{e}");
    }
}
