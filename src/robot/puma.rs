//! The PUMA 560: Corke's standard-DH model, forward kinematics and the closed-form inverse
//! kinematics of Paul and Zhang, with all eight branches.
//!
//! # Source
//!
//! The kinematic parameters are those of Peter Corke's Robotics Toolbox for MATLAB,
//! `models/mdl_puma560.m` (standard Denavit–Hartenberg, SI units; kinematics after Corke and
//! Armstrong-Hélouvry, *A search for consensus among model parameters reported for the PUMA 560
//! robot*, ICRA 1994; joint limits from Wang and Chen, IEEE Trans. RA 7(4), 1991):
//!
//! | joint | a (m) | d (m) | α (rad) | limits (deg) |
//! |---|---|---|---|---|
//! | 1 | 0 | 0 | π/2 | −160 … 160 |
//! | 2 | 0.4318 | 0 | 0 | −45 … 225 |
//! | 3 | 0.0203 | 0.15005 | −π/2 | −225 … 45 |
//! | 4 | 0 | 0.4318 | π/2 | −110 … 170 |
//! | 5 | 0 | 0 | −π/2 | −100 … 100 |
//! | 6 | 0 | 0 | 0 | −266 … 266 |
//!
//! The inverse kinematics follows the `'puma'` case of the toolbox's `SerialLink.ikine6s`
//! (Paul and Zhang, *Computationally efficient kinematics for manipulators with spherical
//! wrists*, IJRR 5(2), 1986, pp. 32–44): θ1 from the shoulder offset d3, θ2 and θ3 from the
//! triangle shoulder–elbow–wrist, θ4..θ6 as ZYZ Euler angles of the wrist rotation.
//!
//! # Deviations from the toolbox
//!
//! - Corke's `ikine6s` maps `'u'` to the same sign of Ψ for both shoulders, so its `"ru"` is
//!   physically elbow *down*. Here "up" always means the elbow lies above the shoulder–wrist-centre
//!   line (as in the toolbox's older `ikine560`, which swapped the sign for the right shoulder).
//! - "left"/"right" and "noflip"/"flip" are Corke's `'l'`/`'r'` and `'n'`/`'f'` of `ikine6s`:
//!   left is θ1 = atan2(py, px) + asin(d3/r) (it contains the zero pose qz), noflip is θ5 ≥ 0.
//! - All eight branches are returned at once, each normalised into the joint limits where a
//!   ±2π shift makes it fit; at a wrist singularity (θ5 = 0) θ4 is set to a hint (0, or the
//!   current θ4 in [`Puma560::nearest_solution`]) and θ6 takes the rest of the rotation.
//! - Unreachable targets give no branch instead of a warning and NaN joints.

use super::branch::{ArmConfig, Elbow, IkBranch, Shoulder, Wrist};
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::sync::LazyLock;

/// One row of a standard Denavit–Hartenberg table: the link transform is
/// A(θ) = Rz(θ) · Tz(d) · Tx(a) · Rx(α), from frame i−1 to frame i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    /// Link length a, m (along the new x axis).
    pub a: f64,
    /// Link offset d, m (along the previous z axis, the joint axis).
    pub d: f64,
    /// Link twist α, rad (about the new x axis).
    pub alpha: f64,
}

impl DhRow {
    /// The link transform A(θ) for joint position `theta` (rad).
    pub fn transform(&self, theta: f64) -> Isometry3<f64> {
        self.transform_twisted(theta, &self.twist())
    }

    /// Rx(α), the link's fixed twist.
    fn twist(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha)
    }

    /// A(θ) with Rx(α) given (the PUMA's are worked out once, in [`PUMA560_TWISTS`]).
    fn transform_twisted(&self, theta: f64, twist: &UnitQuaternion<f64>) -> Isometry3<f64> {
        let (s, c) = theta.sin_cos();
        Isometry3::from_parts(Translation3::new(self.a * c, self.a * s, self.d), rotation_twisted(theta, twist))
    }
}

/// The rotation of a link transform, Rz(θ) · Rx(α) with Rx(α) given: all that the wrist's
/// inverse kinematics needs of the first three links.
fn rotation_twisted(theta: f64, twist: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta) * twist
}

/// The PUMA 560 standard DH table of Corke's `mdl_puma560` (m, rad).
pub const PUMA560_DH: [DhRow; 6] = [
    DhRow { a: 0.0, d: 0.0, alpha: FRAC_PI_2 },
    DhRow { a: 0.4318, d: 0.0, alpha: 0.0 },
    DhRow { a: 0.0203, d: 0.15005, alpha: -FRAC_PI_2 },
    DhRow { a: 0.0, d: 0.4318, alpha: FRAC_PI_2 },
    DhRow { a: 0.0, d: 0.0, alpha: -FRAC_PI_2 },
    DhRow { a: 0.0, d: 0.0, alpha: 0.0 },
];

/// Rx(α) of each row of [`PUMA560_DH`], worked out once: forward and inverse kinematics run
/// on every tick of a trial with the arm, and these are a third of their sines and cosines.
static PUMA560_TWISTS: LazyLock<[UnitQuaternion<f64>; 6]> = LazyLock::new(|| PUMA560_DH.map(|row| row.twist()));

/// The forearm's reach from the elbow to the wrist centre, m, and its angle off the link-3 x
/// axis, rad (|(a3, d4)| and atan2(d4, a3)), worked out once.
static FOREARM: LazyLock<(f64, f64)> = LazyLock::new(|| {
    let (a3, d4) = (PUMA560_DH[2].a, PUMA560_DH[3].d);
    (a3.hypot(d4), d4.atan2(a3))
});

/// Link transform `i` of the PUMA 560, A_i(θ) (as [`DhRow::transform`], to the bit).
fn puma_link(i: usize, theta: f64) -> Isometry3<f64> {
    PUMA560_DH[i].transform_twisted(theta, &PUMA560_TWISTS[i])
}

/// The joint limits of Corke's `mdl_puma560`, degrees, `[min, max]` per joint.
pub const PUMA560_LIMITS_DEG: [[f64; 2]; 6] =
    [[-160.0, 160.0], [-45.0, 225.0], [-225.0, 45.0], [-110.0, 170.0], [-100.0, 100.0], [-266.0, 266.0]];

/// Slack when testing a joint position against its limits, rad (absorbs rounding at a limit).
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// Below this |sin θ5| the wrist is treated as singular (θ4 and θ6 turn about the same axis)
/// and θ4 takes the hint.
const WRIST_SINGULAR: f64 = 1e-10;

/// Slack on the asin/acos arguments of the reach tests (a fully stretched arm stays reachable).
const REACH_SLACK: f64 = 1e-12;

/// A joint's travel, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRange {
    /// Lowest position, rad.
    pub min: f64,
    /// Highest position, rad.
    pub max: f64,
}

impl JointRange {
    /// Whether `q` (rad) is within the range, up to [`LIMIT_TOLERANCE`].
    pub fn contains(&self, q: f64) -> bool {
        q >= self.min - LIMIT_TOLERANCE && q <= self.max + LIMIT_TOLERANCE
    }
}

/// A PUMA 560 arm placed in the world, with a tool on its flange.
///
/// Frames: the *base frame* is Corke's frame 0 (origin where the joint-1 and joint-2 axes meet,
/// z up along joint 1, x forward at q1 = 0); the *flange* is frame 6, whose origin is the wrist
/// centre (Corke's model has d6 = 0); the *tool* is the tool centre point.
#[derive(Debug, Clone, PartialEq)]
pub struct Puma560 {
    /// The base frame's pose in the world (identity: the world is the base frame).
    pub base: Isometry3<f64>,
    /// The tool centre point's pose in the flange frame (identity: the bare flange).
    pub tool: Isometry3<f64>,
    /// Joint limits q1..q6, rad (default: Corke's `qlim`).
    pub joint_limits: [JointRange; 6],
}

impl Default for Puma560 {
    fn default() -> Self {
        Self::new()
    }
}

impl Puma560 {
    /// The bare arm of Corke's model: base at the world origin, no tool, Corke's limits.
    pub fn new() -> Self {
        let joint_limits = PUMA560_LIMITS_DEG.map(|[lo, hi]| JointRange { min: lo.to_radians(), max: hi.to_radians() });
        Puma560 { base: Isometry3::identity(), tool: Isometry3::identity(), joint_limits }
    }

    /// Sets the base frame's pose in the world.
    pub fn base(mut self, base: Isometry3<f64>) -> Self {
        self.base = base;
        self
    }

    /// Sets the tool centre point's pose in the flange frame.
    pub fn tool(mut self, tool: Isometry3<f64>) -> Self {
        self.tool = tool;
        self
    }

    /// The DH table (Corke's `mdl_puma560`).
    pub fn dh(&self) -> &'static [DhRow; 6] {
        &PUMA560_DH
    }

    /// Number of joints: 6.
    pub fn dof(&self) -> usize {
        PUMA560_DH.len()
    }

    /// The flange pose in the base frame for joint positions `q` (rad): A1(q1)···A6(q6).
    pub fn flange_pose(&self, q: &[f64; 6]) -> Isometry3<f64> {
        q.iter().enumerate().fold(Isometry3::identity(), |t, (i, &qi)| t * puma_link(i, qi))
    }

    /// Forward kinematics: the tool pose in the base frame (m, rad), flange pose · tool.
    pub fn forward(&self, q: &[f64; 6]) -> Isometry3<f64> {
        self.flange_pose(q) * self.tool
    }

    /// The tool pose in the world: base · [`forward`](Self::forward).
    pub fn world_pose(&self, q: &[f64; 6]) -> Isometry3<f64> {
        self.base * self.forward(q)
    }

    /// A world pose expressed in the base frame (what [`inverse`](Self::inverse) takes).
    pub fn to_base(&self, world: &Isometry3<f64>) -> Isometry3<f64> {
        self.base.inverse() * world
    }

    /// The DH frames 0..6 in the world (frame 0 is the base, frame i moves with joint i,
    /// frame 6 is the flange; the tool is not included), for placing link colliders.
    pub fn link_frames(&self, q: &[f64; 6]) -> [Isometry3<f64>; 7] {
        Self::chain(self.base, &std::array::from_fn(|i| puma_link(i, q[i])))
    }

    /// [`world_pose`](Self::world_pose) and [`link_frames`](Self::link_frames) of the same
    /// joints, to the bit, with each link's transform worked out once for both (a planned
    /// move needs both on every tick).
    pub fn world_pose_and_link_frames(&self, q: &[f64; 6]) -> (Isometry3<f64>, [Isometry3<f64>; 7]) {
        let links = std::array::from_fn(|i| puma_link(i, q[i]));
        let flange = links.iter().fold(Isometry3::identity(), |t, a| t * a);
        (self.base * (flange * self.tool), Self::chain(self.base, &links))
    }

    /// The frames `start`, `start`·A1, `start`·A1·A2, …
    fn chain(start: Isometry3<f64>, links: &[Isometry3<f64>; 6]) -> [Isometry3<f64>; 7] {
        let mut frames = [start; 7];
        for (i, a) in links.iter().enumerate() {
            frames[i + 1] = frames[i] * a;
        }
        frames
    }

    /// The joints (0-based) whose position in `q` (rad) is outside its limits.
    pub fn limit_violations(&self, q: &[f64; 6]) -> Vec<usize> {
        (0..6).filter(|&i| !self.joint_limits[i].contains(q[i])).collect()
    }

    /// Whether every joint of `q` (rad) is within its limits.
    pub fn within_limits(&self, q: &[f64; 6]) -> bool {
        self.joint_limits.iter().zip(q).all(|(range, &qi)| range.contains(qi))
    }

    /// Closed-form inverse kinematics of a tool pose `target` in the base frame: all eight
    /// branches in [`ArmConfig::ALL`] order, or none if the wrist centre is out of reach
    /// (farther than the stretched arm, nearer than d3 to the joint-1 axis, or inside the
    /// elbow's dead zone). A non-finite target is an [`Error::InvalidParam`].
    pub fn inverse(&self, target: &Isometry3<f64>) -> Result<Vec<IkBranch>> {
        self.inverse_with_hint(target, 0.0)
    }

    /// The within-limits branch nearest to `current` (rad), or `None` if no branch is within
    /// the limits (or the input is not finite). Each joint is first moved by ±2π to the
    /// equivalent position nearest `current` that stays within its limit; the branch with the
    /// smallest plain Euclidean joint-space distance (rad, all joints weighted 1) wins (the
    /// first in [`ArmConfig::ALL`] order on a tie). At a wrist singularity θ4 is kept at
    /// `current[3]`.
    ///
    /// The answer is [`inverse`](Self::inverse)'s eight branches searched, to the bit, but the
    /// wrist is solved only for arm branches that can still win: a branch's distance over
    /// θ1..θ3 alone bounds its whole distance from below, and the arm's own branch is usually
    /// the only one near `current`. The IK runs on every tick of a trial with the arm.
    pub fn nearest_solution(&self, target: &Isometry3<f64>, current: &[f64; 6]) -> Option<[f64; 6]> {
        if current.iter().any(|q| !q.is_finite()) {
            return None;
        }
        let flange = self.flange_target(target).ok()?;
        let arms = self.arm_solutions(&flange)?;
        let distance = |q: &[f64]| q.iter().zip(current).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        let equivalent = |q: &[f64; 6]| -> [f64; 6] { std::array::from_fn(|i| self.nearest_equivalent(i, q[i], current[i])) };
        // Each arm branch's θ1..θ3 as the branches will have them, and their distance.
        let shoulders: [[f64; 3]; 4] = arms.map(|(_, _, q)| std::array::from_fn(|i| self.normalise(i, q[i])));
        let prefix: [f64; 4] = std::array::from_fn(|k| {
            let near: [f64; 3] = std::array::from_fn(|i| self.nearest_equivalent(i, shoulders[k][i], current[i]));
            distance(&near)
        });
        let mut order = [0, 1, 2, 3];
        order.sort_by(|&a, &b| prefix[a].total_cmp(&prefix[b]));
        let mut shoulder_rotations = [None; 2];
        // The best so far: (distance, branch index in `ArmConfig::ALL` order, joints).
        let mut best: Option<(f64, usize, [f64; 6])> = None;
        for k in order {
            if best.is_some_and(|(d, _, _)| prefix[k].total_cmp(&d).is_gt()) {
                break;
            }
            let within = (0..3).all(|i| self.joint_limits[i].contains(shoulders[k][i]));
            if !within {
                continue;
            }
            let r01 = *shoulder_rotations[k / 2].get_or_insert_with(|| rotation_twisted(arms[k].2[0], &PUMA560_TWISTS[0]));
            for (w, branch) in self.wrist_branches(arms[k], r01, &flange, current[3]).into_iter().enumerate() {
                if !branch.within_limits {
                    continue;
                }
                let q = equivalent(&branch.joint_positions);
                let candidate = (distance(&q), 2 * k + w);
                if best.is_none_or(|(d, i, _)| candidate.0.total_cmp(&d).then(candidate.1.cmp(&i)).is_lt()) {
                    best = Some((candidate.0, candidate.1, q));
                }
            }
        }
        best.map(|(_, _, q)| q)
    }

    /// `q` or `q ± 2π`, whichever is within joint `i`'s limits and nearest `reference`.
    fn nearest_equivalent(&self, i: usize, q: f64, reference: f64) -> f64 {
        [q, q + TAU, q - TAU]
            .into_iter()
            .filter(|&c| self.joint_limits[i].contains(c))
            .min_by(|a, b| (a - reference).abs().total_cmp(&(b - reference).abs()))
            .unwrap_or(q)
    }

    /// `q` wrapped into (−π, π], then shifted by ±2π if that brings it within joint `i`'s limits.
    fn normalise(&self, i: usize, q: f64) -> f64 {
        let wrapped = PI - rem_tau(PI - q);
        [wrapped, wrapped + TAU, wrapped - TAU].into_iter().find(|&c| self.joint_limits[i].contains(c)).unwrap_or(wrapped)
    }

    /// All eight branches; `wrist_hint` is θ4 at a wrist singularity.
    fn inverse_with_hint(&self, target: &Isometry3<f64>, wrist_hint: f64) -> Result<Vec<IkBranch>> {
        let flange = self.flange_target(target)?;
        let Some(arms) = self.arm_solutions(&flange) else { return Ok(Vec::new()) };
        let mut branches = Vec::with_capacity(8);
        let mut shoulder_rotations = [None; 2];
        for (k, arm) in arms.into_iter().enumerate() {
            // Both elbows of a shoulder share θ1, and so its rotation.
            let r01 = *shoulder_rotations[k / 2].get_or_insert_with(|| rotation_twisted(arm.2[0], &PUMA560_TWISTS[0]));
            branches.extend(self.wrist_branches(arm, r01, &flange, wrist_hint));
        }
        Ok(branches)
    }

    /// The flange pose for the tool at `target` (base frame), or an error naming a
    /// non-finite target.
    fn flange_target(&self, target: &Isometry3<f64>) -> Result<Isometry3<f64>> {
        let finite = target.translation.vector.iter().chain(target.rotation.coords.iter()).all(|v| v.is_finite());
        if !finite {
            let t = target.translation.vector;
            let r = target.rotation.coords;
            return Err(Error::InvalidParam {
                name: "IK target pose".into(),
                value: format!("position ({}, {}, {}), quaternion (w, x, y, z) ({}, {}, {}, {})", t.x, t.y, t.z, r.w, r.x, r.y, r.z),
                expected: "finite numbers".into(),
            });
        }
        Ok(target * self.tool.inverse())
    }

    /// The no-flip and flip branches of one arm branch (θ1..θ3 from
    /// [`arm_solutions`](Self::arm_solutions), `r01` the rotation of its first link).
    fn wrist_branches(
        &self,
        (shoulder, elbow, [q1, q2, q3]): (Shoulder, Elbow, [f64; 3]),
        r01: UnitQuaternion<f64>,
        flange: &Isometry3<f64>,
        wrist_hint: f64,
    ) -> [IkBranch; 2] {
        let r03 = r01 * rotation_twisted(q2, &PUMA560_TWISTS[1]) * rotation_twisted(q3, &PUMA560_TWISTS[2]);
        let wrist = (r03.inverse() * flange.rotation).to_rotation_matrix();
        let [q4, q5, q6] = wrist_noflip(&wrist, wrist_hint);
        [(Wrist::NoFlip, [q4, q5, q6]), (Wrist::Flip, [q4 + PI, -q5, q6 + PI])].map(|(w, [q4, q5, q6])| {
            let raw = [q1, q2, q3, q4, q5, q6];
            let joint_positions: [f64; 6] = std::array::from_fn(|i| self.normalise(i, raw[i]));
            let config = ArmConfig { shoulder, elbow, wrist: w };
            IkBranch { config, joint_positions, within_limits: self.within_limits(&joint_positions) }
        })
    }

    /// θ1..θ3 for the four arm branches placing the wrist centre at the flange origin, or
    /// `None` if it is out of reach.
    fn arm_solutions(&self, flange: &Isometry3<f64>) -> Option<[(Shoulder, Elbow, [f64; 3]); 4]> {
        let [l1, l2, l3, ..] = PUMA560_DH;
        let (a2, d3) = (l2.a, l3.d);
        // Spherical wrist (a4 = a5 = a6 = d5 = d6 = 0): the flange origin is the wrist centre.
        let p = flange.translation.vector;
        let (px, py, pz) = (p.x, p.y, p.z - l1.d);
        let r = px.hypot(py);
        let delta = clamped(d3 / r)?.asin();
        let phi = py.atan2(px);
        let (forearm, elbow_offset) = *FOREARM;
        let mut out = [(Shoulder::Left, Elbow::Up, [0.0; 3]); 4];
        for (k, shoulder) in [Shoulder::Left, Shoulder::Right].into_iter().enumerate() {
            let q1 = if shoulder == Shoulder::Left { phi + delta } else { phi + PI - delta };
            let (s1, c1) = q1.sin_cos();
            // The wrist centre in the arm's vertical plane: u along x1 (horizontal), v up.
            let u = c1 * px + s1 * py;
            let rho = u.hypot(pz);
            let psi = clamped((a2 * a2 + rho * rho - forearm * forearm) / (2.0 * a2 * rho))?.acos();
            for (j, elbow) in [Elbow::Up, Elbow::Down].into_iter().enumerate() {
                // Ψ turns the upper arm from the shoulder–wrist line toward +v; mirrored when the
                // arm reaches back (right shoulder), so "up" stays above the line.
                let above = (shoulder == Shoulder::Left) == (elbow == Elbow::Up);
                let q2 = pz.atan2(u) + if above { psi } else { -psi };
                let (s2, c2) = q2.sin_cos();
                // The wrist centre seen from the elbow, in frame 2: a3 along x, d4 along y (after θ3).
                let (w1, w2) = (c2 * u + s2 * pz - a2, c2 * pz - s2 * u);
                let q3 = w2.atan2(w1) - elbow_offset;
                out[2 * k + j] = (shoulder, elbow, [q1, q2, q3]);
            }
        }
        Some(out)
    }
}

/// `x.rem_euclid(TAU)`, without the division when `x` is already in [0, 2π) (almost every
/// joint angle: the remainder is then `x` itself, to the bit).
fn rem_tau(x: f64) -> f64 {
    if (0.0..TAU).contains(&x) {
        x
    } else {
        x.rem_euclid(TAU)
    }
}

/// `x` if it is a valid sine/cosine, clamped to [−1, 1] within [`REACH_SLACK`]; else `None`.
fn clamped(x: f64) -> Option<f64> {
    (x.is_finite() && x.abs() <= 1.0 + REACH_SLACK).then(|| x.clamp(-1.0, 1.0))
}

/// The no-flip wrist angles (θ5 ≥ 0) for the wrist rotation R36 = Rz(θ4) · Ry(−θ5) · Rz(θ6)
/// (rows 4..6 have α = π/2, −π/2, 0, and Rx(π/2) Rz(θ) Rx(−π/2) = Ry(−θ)).
fn wrist_noflip(r36: &Rotation3<f64>, hint: f64) -> [f64; 3] {
    let m = r36.matrix();
    let s5 = m[(0, 2)].hypot(m[(1, 2)]);
    let q5 = s5.atan2(m[(2, 2)]);
    let q4 = if s5 > WRIST_SINGULAR { (-m[(1, 2)]).atan2(-m[(0, 2)]) } else { hint };
    // Rz(θ6) = Ry(θ5) · Rz(−θ4) · R36.
    let rest = Rotation3::from_axis_angle(&Vector3::y_axis(), q5) * Rotation3::from_axis_angle(&Vector3::z_axis(), -q4) * r36;
    let rest = rest.matrix();
    [q4, q5, rest[(1, 0)].atan2(rest[(0, 0)])]
}

#[cfg(test)]
#[path = "puma_tests.rs"]
mod tests;
