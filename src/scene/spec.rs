//! The scene file (`scenes/*.toml`): every physical and procedural parameter of the grasp
//! trial, with its unit in its name. Unknown fields are errors, so a typo never silently
//! falls back to a default; [`SceneSpec::validate`] rejects values that cannot work.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A whole scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// The table (fixed).
    pub table: TableSpec,
    /// The compliant foam pad on the table, under the object.
    pub foam: FoamSpec,
    /// The default object and how it is placed.
    pub object: ObjectSpec,
    /// The arm that grasps.
    pub grasp_arm: ArmSpec,
    /// The arm that carries the scanner.
    pub scan_arm: ArmSpec,
    /// The parallel-jaw gripper.
    pub gripper: GripperSpec,
    /// Force thresholds of the guarded motions and the final check.
    pub guards: GuardSpec,
    /// Durations, speeds and distances of the trial's phases.
    pub trial: TrialSpec,
    /// Physics integration.
    pub integration: IntegrationSpec,
    /// Bounds of the action (θ, φ).
    pub action_space: ActionSpaceSpec,
    /// The laser-stripe scanner on the perceptual arm.
    pub scanner: ScannerSpec,
}

/// The table: a fixed slab whose top face is the plane z = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Extent along x, along y, and thickness, m.
    pub size_m: [f64; 3],
    /// Coulomb friction coefficient.
    pub friction: f64,
}

/// The foam pad: a slab centred on the table's origin, held by a vertical spring-damper so
/// that it yields under a stubbed finger and springs back. (rapier has no per-collider
/// stiffness; the pad's compliance is this joint, its surface contact is rigid.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoamSpec {
    /// Extent along x, along y, and thickness, m.
    pub size_m: [f64; 3],
    /// Mass of the pad, kg.
    pub mass_kg: f64,
    /// Spring stiffness of the pad against the table, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping of the pad against the table, N·s/m.
    pub damping_n_s_per_m: f64,
    /// How far the pad can be pressed down, m.
    pub max_compression_m: f64,
    /// Coulomb friction coefficient of its top.
    pub friction: f64,
    /// Extra solver substeps for the pad's island (the pad, the object and whatever touches
    /// them). While the pad also rested on the table, its spring and that stiff contact rang
    /// together (±7% in the object's resting force at 4 substeps) unless given 2 more; hanging
    /// on its spring alone it needs none, and `scenes/lab.toml` sets 0.
    pub extra_substeps: usize,
}

/// The object placed on the foam.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// The default object: a primitive `box:HxWxL`, `cylinder:DxL` (lying, axis along l) or
    /// `sphere:D` in mm, the name of an object in the objects folder (`stapler`), or a mesh
    /// file (see [`crate::objects::resolve_object`]).
    pub shape: String,
    /// Mass of a primitive object, kg (a mesh object has its sidecar's).
    pub mass_kg: f64,
    /// Coulomb friction coefficient of a primitive object (a mesh object has its sidecar's).
    pub friction: f64,
    /// Rotation of the object about the vertical, degrees (its w axis from the world x axis).
    pub yaw_deg: f64,
    /// Standard deviation of the placement error in x and y, m (a person putting it back).
    pub place_jitter_m: f64,
    /// Standard deviation of the placement error in yaw, degrees.
    pub place_jitter_yaw_deg: f64,
}

/// An arm's mounting: the pose of its DH base frame in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Position of the base frame (at the shoulder), m.
    pub base_xyz_m: [f64; 3],
    /// Rotation of the base frame about the vertical, degrees.
    pub base_yaw_deg: f64,
    /// The configuration the arm starts from, degrees.
    pub home_deg: [f64; 6],
    /// Radius of the capsules that stand for the links, m.
    pub link_radius_m: f64,
}

/// The parallel-jaw gripper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperSpec {
    /// Largest distance between the finger pads, mm (70 in the paper).
    pub max_opening_mm: f64,
    /// Smallest distance between the finger pads, mm (5 in the paper).
    pub min_opening_mm: f64,
    /// Finger length along the approach, mm.
    pub finger_length_mm: f64,
    /// Finger width across the closing axis, mm: the band the fingers sweep.
    pub finger_width_mm: f64,
    /// Finger thickness along the closing axis, mm.
    pub finger_thickness_mm: f64,
    /// Mass of each finger, kg.
    pub finger_mass_kg: f64,
    /// Friction coefficient of the finger pads (combined with the object's by the maximum).
    pub pad_friction: f64,
    /// Palm extent along the closing axis, across it, and along the approach, mm.
    pub palm_size_mm: [f64; 3],
    /// Distance from the wrist flange to the palm's back face, mm.
    pub flange_offset_mm: f64,
    /// Force limit of each finger motor while closing, N.
    pub motor_force_limit_n: f64,
    /// Constant force each finger holds after contact, N.
    pub grip_force_n: f64,
    /// Closing speed of each finger, m/s.
    pub close_speed_m_s: f64,
}

/// Force thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuardSpec {
    /// A closing finger stops and holds when its contact force exceeds this, N.
    pub close_contact_n: f64,
    /// The approach stops when the palm or a finger meets anything with more than this, N.
    pub approach_contact_n: f64,
    /// After the lift, each finger must press the object with more than this for success, N.
    pub check_n: f64,
}

/// The trial's phases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    /// Time the object is left to settle on the foam before anything moves, s.
    pub settle_s: f64,
    /// Duration of the joint-space move from home to the pre-grasp pose, s.
    pub move_s: f64,
    /// Distance of the pre-grasp pose from the grasp pose, along the approach, m.
    pub standoff_m: f64,
    /// Speed of the straight-line approach, m/s.
    pub approach_speed_m_s: f64,
    /// How far past the visual centroid the finger tips aim, along the approach, m.
    pub grasp_depth_m: f64,
    /// Longest time the fingers may take to close, s.
    pub max_close_s: f64,
    /// Height of the lift, m.
    pub lift_height_m: f64,
    /// Speed of the lift, m/s.
    pub lift_speed_m_s: f64,
    /// Time the object is held up before the check, s.
    pub hold_s: f64,
    /// A body faster than this is a physics blow-up, m/s.
    pub max_body_speed_m_s: f64,
}

/// Physics integration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegrationSpec {
    /// Time step, s.
    pub dt_s: f64,
    /// Solver substeps per step (rapier's `num_solver_iterations`).
    pub substeps: usize,
    /// Natural frequency of the contact springs, Hz (rapier's default 30 lets light fingers sink).
    pub contact_frequency_hz: f64,
    /// Damping ratio of the contact springs.
    pub contact_damping_ratio: f64,
    /// The scene's length scale, m (rapier's `length_unit`; 0.1 for a table-top scene).
    pub length_unit_m: f64,
}

/// Bounds of the action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpaceSpec {
    /// Range of θ (azimuth of the approach, from the object's w axis), degrees.
    pub theta_deg: [f64; 2],
    /// Range of φ (tilt of the approach from the vertical), degrees.
    pub phi_deg: [f64; 2],
}

impl SceneSpec {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses and validates scene text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let spec: SceneSpec = toml::from_str(text).map_err(|e| {
            let start = e.span().map(|s| s.start);
            Error::Config {
                path: path.to_path_buf(),
                line: start.map(|s| text[..s].matches('\n').count() + 1),
                field: start.and_then(|s| key_at(text, s)),
                reason: e.message().to_string(),
            }
        })?;
        spec.validate().map_err(|(field, reason)| Error::Config { path: path.to_path_buf(), line: None, field: Some(field), reason })?;
        Ok(spec)
    }

    /// Checks every value; the error names the field as it is spelled in the file.
    pub fn validate(&self) -> std::result::Result<(), (String, String)> {
        let mut checks: Vec<(String, f64, Rule)> = [
            ("table.friction", self.table.friction, Rule::NonNegative),
            ("foam.mass_kg", self.foam.mass_kg, Rule::Positive),
            ("foam.stiffness_n_per_m", self.foam.stiffness_n_per_m, Rule::Positive),
            ("foam.damping_n_s_per_m", self.foam.damping_n_s_per_m, Rule::NonNegative),
            ("foam.max_compression_m", self.foam.max_compression_m, Rule::Positive),
            ("foam.friction", self.foam.friction, Rule::NonNegative),
            ("object.mass_kg", self.object.mass_kg, Rule::Positive),
            ("object.friction", self.object.friction, Rule::NonNegative),
            ("object.yaw_deg", self.object.yaw_deg, Rule::Finite),
            ("object.place_jitter_m", self.object.place_jitter_m, Rule::NonNegative),
            ("object.place_jitter_yaw_deg", self.object.place_jitter_yaw_deg, Rule::NonNegative),
            ("gripper.max_opening_mm", self.gripper.max_opening_mm, Rule::Positive),
            ("gripper.min_opening_mm", self.gripper.min_opening_mm, Rule::Positive),
            ("gripper.finger_length_mm", self.gripper.finger_length_mm, Rule::Positive),
            ("gripper.finger_width_mm", self.gripper.finger_width_mm, Rule::Positive),
            ("gripper.finger_thickness_mm", self.gripper.finger_thickness_mm, Rule::Positive),
            ("gripper.finger_mass_kg", self.gripper.finger_mass_kg, Rule::Positive),
            ("gripper.pad_friction", self.gripper.pad_friction, Rule::NonNegative),
            ("gripper.flange_offset_mm", self.gripper.flange_offset_mm, Rule::NonNegative),
            ("gripper.motor_force_limit_n", self.gripper.motor_force_limit_n, Rule::Positive),
            ("gripper.grip_force_n", self.gripper.grip_force_n, Rule::Positive),
            ("gripper.close_speed_m_s", self.gripper.close_speed_m_s, Rule::Positive),
            ("guards.close_contact_n", self.guards.close_contact_n, Rule::Positive),
            ("guards.approach_contact_n", self.guards.approach_contact_n, Rule::Positive),
            ("guards.check_n", self.guards.check_n, Rule::Positive),
            ("trial.settle_s", self.trial.settle_s, Rule::NonNegative),
            ("trial.move_s", self.trial.move_s, Rule::Positive),
            ("trial.standoff_m", self.trial.standoff_m, Rule::Positive),
            ("trial.approach_speed_m_s", self.trial.approach_speed_m_s, Rule::Positive),
            ("trial.grasp_depth_m", self.trial.grasp_depth_m, Rule::Finite),
            ("trial.max_close_s", self.trial.max_close_s, Rule::Positive),
            ("trial.lift_height_m", self.trial.lift_height_m, Rule::Positive),
            ("trial.lift_speed_m_s", self.trial.lift_speed_m_s, Rule::Positive),
            ("trial.hold_s", self.trial.hold_s, Rule::NonNegative),
            ("trial.max_body_speed_m_s", self.trial.max_body_speed_m_s, Rule::Positive),
            ("integration.dt_s", self.integration.dt_s, Rule::Positive),
            ("integration.contact_frequency_hz", self.integration.contact_frequency_hz, Rule::Positive),
            ("integration.contact_damping_ratio", self.integration.contact_damping_ratio, Rule::Positive),
            ("integration.length_unit_m", self.integration.length_unit_m, Rule::Positive),
        ]
        .into_iter()
        .map(|(n, v, r)| (n.to_string(), v, r))
        .collect();
        for (name, v) in [("table.size_m", &self.table.size_m), ("foam.size_m", &self.foam.size_m)] {
            checks.extend(v.iter().map(|&x| (name.to_string(), x, Rule::Positive)));
        }
        checks.extend(self.gripper.palm_size_mm.iter().map(|&x| ("gripper.palm_size_mm".to_string(), x, Rule::Positive)));
        for (name, arm) in [("grasp_arm", &self.grasp_arm), ("scan_arm", &self.scan_arm)] {
            checks.extend(arm.base_xyz_m.iter().map(|&x| (format!("{name}.base_xyz_m"), x, Rule::Finite)));
            checks.extend(arm.home_deg.iter().map(|&x| (format!("{name}.home_deg"), x, Rule::Finite)));
            checks.push((format!("{name}.base_yaw_deg"), arm.base_yaw_deg, Rule::Finite));
            checks.push((format!("{name}.link_radius_m"), arm.link_radius_m, Rule::Positive));
        }
        for (name, value, rule) in checks {
            rule.check(value).map_err(|why| (name, format!("{value} {why}")))?;
        }
        let g = &self.gripper;
        if g.min_opening_mm >= g.max_opening_mm {
            return Err((
                "gripper.min_opening_mm".into(),
                format!("{} must be below max_opening_mm ({})", g.min_opening_mm, g.max_opening_mm),
            ));
        }
        if g.grip_force_n > g.motor_force_limit_n {
            return Err((
                "gripper.grip_force_n".into(),
                format!("{} exceeds motor_force_limit_n ({})", g.grip_force_n, g.motor_force_limit_n),
            ));
        }
        if self.integration.substeps == 0 {
            return Err(("integration.substeps".into(), "0 must be at least 1".into()));
        }
        if self.integration.dt_s > 0.01 {
            return Err(("integration.dt_s".into(), format!("{} s is too coarse for contact (at most 0.01)", self.integration.dt_s)));
        }
        for (name, r) in [("action_space.theta_deg", self.action_space.theta_deg), ("action_space.phi_deg", self.action_space.phi_deg)] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                return Err((name.into(), format!("{r:?} must be an increasing pair of finite angles")));
            }
        }
        super::check_object_arg(&self.object.shape).map_err(|e| ("object.shape".to_string(), e))?;
        let sc = &self.scanner;
        for (name, v, rule) in [
            ("scanner.height_m", sc.height_m, Rule::Positive),
            ("scanner.baseline_m", sc.baseline_m, Rule::Finite),
            ("scanner.resolution_m", sc.resolution_m, Rule::Positive),
            ("scanner.range_noise_m", sc.range_noise_m, Rule::NonNegative),
            ("scanner.outlier_max_height_m", sc.outlier_max_height_m, Rule::Positive),
            ("scanner.background_tolerance_m", sc.background_tolerance_m, Rule::NonNegative),
            ("scanner.half_window_m", sc.half_window_m[0].min(sc.half_window_m[1]), Rule::Positive),
        ] {
            rule.check(v).map_err(|why| (name.to_string(), format!("{v} {why}")))?;
        }
        for (name, p) in [("scanner.dropout", sc.dropout), ("scanner.outliers", sc.outliers)] {
            if !(0.0..=1.0).contains(&p) {
                return Err((name.into(), format!("{p} must be a probability in [0, 1]")));
            }
        }
        let cells = (2.0 * sc.half_window_m[0] / sc.resolution_m) * (2.0 * sc.half_window_m[1] / sc.resolution_m);
        if cells > 4e6 {
            return Err(("scanner.resolution_m".into(), format!("{} m gives {cells:.0} samples: at most 4 million", sc.resolution_m)));
        }
        Ok(())
    }
}

/// The dotted key (`integration.dt_s`) of the line holding byte `offset`, found by reading
/// back to the line's `key =` and the last `[table]` header above it.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next()?;
    let key = line.split_once('=').map(|(k, _)| k.trim()).filter(|k| !k.is_empty() && !k.starts_with('['));
    let table = text[..line_start].lines().rev().find_map(|l| l.trim().strip_prefix('[').and_then(|t| t.split(']').next()).map(str::trim));
    match (table, key) {
        (Some(t), Some(k)) => Some(format!("{t}.{k}")),
        (None, Some(k)) => Some(k.to_string()),
        (Some(t), None) => Some(t.to_string()),
        (None, None) => None,
    }
}

/// What a numeric field must satisfy.
#[derive(Debug, Clone, Copy)]
enum Rule {
    Finite,
    Positive,
    NonNegative,
}

impl Rule {
    fn check(self, v: f64) -> std::result::Result<(), &'static str> {
        match self {
            _ if !v.is_finite() => Err("is not a finite number"),
            Rule::Positive if v <= 0.0 => Err("must be positive"),
            Rule::NonNegative if v < 0.0 => Err("must not be negative"),
            _ => Ok(()),
        }
    }
}

/// The scanner's geometry and its imperfections (the scene file's `[scanner]` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScannerSpec {
    /// Height of the scanner head above the table top during the sweep, m.
    pub height_m: f64,
    /// Distance from the laser to the camera along the sweep direction, m.
    pub baseline_m: f64,
    /// Half-width of the scanned window in x and half-length in y, centred on the pad, m.
    pub half_window_m: [f64; 2],
    /// Spacing of the samples along a stripe and of the stripes along the sweep, m.
    pub resolution_m: f64,
    /// Standard deviation of the range (height) noise, m.
    pub range_noise_m: f64,
    /// Probability that a visible point is not measured.
    pub dropout: f64,
    /// Probability that a sample is a spurious return at a random height.
    pub outliers: f64,
    /// Highest spurious return above the table, m.
    pub outlier_max_height_m: f64,
    /// Points closer than this to the pad's top are background, m.
    pub background_tolerance_m: f64,
    /// Radius of the square structuring element of the erosion, cells.
    pub erosion_radius: usize,
    /// Subsample the object's points to about this many.
    pub target_points: usize,
}
