//! The eight branches of the PUMA 560's closed-form inverse kinematics (shoulder, elbow,
//! wrist) and one solution on a branch.

use std::fmt;

/// Shoulder configuration: which side of the joint-1 axis the arm reaches from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shoulder {
    /// θ1 = atan2(py, px) + asin(d3/r): the upper arm reaches forward toward the wrist (qz).
    Left,
    /// θ1 = atan2(py, px) + π − asin(d3/r): the arm reaches back over the shoulder.
    Right,
}

/// Elbow configuration, relative to the line from the shoulder to the wrist centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    /// The elbow lies above the shoulder–wrist line.
    Up,
    /// The elbow lies below it (qz is elbow down).
    Down,
}

/// Wrist configuration: the two ZYZ solutions of the spherical wrist.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wrist {
    /// θ5 ∈ [0, π].
    NoFlip,
    /// The flipped wrist: θ4 + π, −θ5, θ6 + π.
    Flip,
}

/// One of the eight inverse-kinematics branches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ArmConfig {
    /// Left or right shoulder.
    pub shoulder: Shoulder,
    /// Elbow up or down.
    pub elbow: Elbow,
    /// Wrist flipped or not.
    pub wrist: Wrist,
}

impl ArmConfig {
    /// The eight branches in the order [`super::Puma560::inverse`] returns them.
    pub const ALL: [ArmConfig; 8] = [
        Self::of(Shoulder::Left, Elbow::Up, Wrist::NoFlip),
        Self::of(Shoulder::Left, Elbow::Up, Wrist::Flip),
        Self::of(Shoulder::Left, Elbow::Down, Wrist::NoFlip),
        Self::of(Shoulder::Left, Elbow::Down, Wrist::Flip),
        Self::of(Shoulder::Right, Elbow::Up, Wrist::NoFlip),
        Self::of(Shoulder::Right, Elbow::Up, Wrist::Flip),
        Self::of(Shoulder::Right, Elbow::Down, Wrist::NoFlip),
        Self::of(Shoulder::Right, Elbow::Down, Wrist::Flip),
    ];

    const fn of(shoulder: Shoulder, elbow: Elbow, wrist: Wrist) -> Self {
        ArmConfig { shoulder, elbow, wrist }
    }

    /// The branch name, e.g. `"left-up-noflip"`.
    pub fn name(&self) -> String {
        self.to_string()
    }
}

impl fmt::Display for ArmConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let shoulder = if self.shoulder == Shoulder::Left { "left" } else { "right" };
        let elbow = if self.elbow == Elbow::Up { "up" } else { "down" };
        let wrist = if self.wrist == Wrist::NoFlip { "noflip" } else { "flip" };
        write!(f, "{shoulder}-{elbow}-{wrist}")
    }
}

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkBranch {
    /// Which of the eight branches this is.
    pub config: ArmConfig,
    /// The joint positions q1..q6, rad, normalised into the limits where a ±2π shift fits.
    pub joint_positions: [f64; 6],
    /// Whether every joint is within its limit.
    pub within_limits: bool,
}

impl IkBranch {
    /// The branch name, e.g. `"left-up-noflip"`.
    pub fn name(&self) -> String {
        self.config.name()
    }
}
