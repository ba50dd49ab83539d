//! The scene file (`scenes/*.toml`): every physical and procedural parameter of the grasp
//! trial, with its unit in its name. Unknown fields are errors, so a typo never silently
//! falls back to a default; [`SceneSpec::validate`] rejects values that cannot work.

pub use super::physics_spec::{ForceReadout, FrictionCombine, PhysicsSpec};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

mod limits;
mod rules;
mod scanner;
pub use limits::{PhaseWork, TrialWork, MAX_SCAN_SAMPLES, MAX_TRIAL_STEPS, MAX_TRIAL_SUBSTEPS, MIN_DT_S};
use rules::{check_field, key_at, Rule, FRICTION, MAX_DT_S, MAX_EROSION_RADIUS, MAX_EXTRA_SUBSTEPS, MAX_SUBSTEPS, MAX_TARGET_POINTS};
pub use scanner::{PerceptAttributes, ScannerSpec};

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
    /// The contact model and the tests of rest beyond v1 (`physics_spec.rs`). Absent (as in
    /// `scenes/lab.toml` and the v1 tasks): the v1 physics, and not written either.
    #[serde(default, skip_serializing_if = "PhysicsSpec::is_v1")]
    pub physics: PhysicsSpec,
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
    /// Largest speed of the lift, m/s.
    pub lift_speed_m_s: f64,
    /// Acceleration (and deceleration) of the lift's trapezoidal velocity profile, m/s²
    /// ([`crate::trial::LiftProfile`]). Absent (scene files written before it existed, and the
    /// v1 benchmark tasks, which keep measuring what they measured): the lift's velocity is a
    /// step, 0 to `lift_speed_m_s` within one physics step, as it was before the profile.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lift_accel_m_s2: Option<f64>,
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
    /// Free-space motion without physics steps, m: while the gripper and its carrier stay at
    /// least this far from everything they could touch, the transit and the approach move
    /// them kinematically (a glide) and step from the first tick that would come nearer.
    /// 0 (the default when the field is absent, as in scene files and manifests written
    /// before it existed, and then not written either) steps every tick. `scenes/lab.toml`
    /// has 0.004, twice rapier's contact prediction distance there (0.02 × `length_unit_m`),
    /// so no contact can begin during a glided tick.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub glide_clearance_m: f64,
    /// The time step once both fingers hold, s: the close's settling wait, the lift and the
    /// hold step with it (still `substeps` solver substeps each), so a quiet grasp costs
    /// fewer steps while the guarded approach and the guarded close, where contacts begin,
    /// keep `dt_s`. Absent (as in scene files and manifests written before it existed, and the
    /// v1 benchmark tasks): `dt_s` throughout. `scenes/lab.toml` has 0.006, three times `dt_s`,
    /// checked against the closed-form answers of `graspbench physics-check`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_dt_s: Option<f64>,
}

impl IntegrationSpec {
    /// The time step of the held phases: `held_dt_s`, or `dt_s` without one.
    pub fn held_dt(&self) -> f64 {
        self.held_dt_s.unwrap_or(self.dt_s)
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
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

/// The default scene's path, relative to the working directory (the repository root).
pub const DEFAULT_SCENE: &str = "scenes/lab.toml";
/// The text of `scenes/lab.toml`, built into the binary so that an installed `graspbench` runs
/// anywhere; [`SceneSpec::locate`] falls back to it.
pub const EMBEDDED_SCENE: &str = include_str!("../../scenes/lab.toml");
/// The source recorded for the built-in scene (and objects) in manifests.
pub const EMBEDDED: &str = "embedded";

impl SceneSpec {
    /// The scene a command runs on, and where it came from (for the manifest): the file
    /// `given`; else [`DEFAULT_SCENE`] if the working directory has one; else the copy built
    /// into the binary ([`EMBEDDED`]).
    pub fn locate(given: Option<&Path>) -> Result<(SceneSpec, String)> {
        let path = match given {
            Some(p) => p,
            None if Path::new(DEFAULT_SCENE).is_file() => Path::new(DEFAULT_SCENE),
            None => return Ok((SceneSpec::embedded(), EMBEDDED.to_string())),
        };
        Ok((SceneSpec::load(path)?, path.display().to_string()))
    }

    /// The built-in default scene (`scenes/lab.toml` as it was when the binary was built).
    pub fn embedded() -> SceneSpec {
        SceneSpec::parse(EMBEDDED_SCENE, Path::new(DEFAULT_SCENE)).expect("invariant: the embedded scene is valid (a unit test parses it)")
    }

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

    /// Checks every value; the error names the field as it is spelled in the file. Every
    /// numeric field (each element of an array) goes through one rule, so NaN is refused
    /// everywhere; then the relations between fields; then the work a trial and a scan would
    /// do, against the caps of [`TrialWork::check`].
    pub fn validate(&self) -> std::result::Result<(), (String, String)> {
        for (field, value, rule) in self.numeric_fields() {
            check_field(&field, value, rule)?;
        }
        self.physics.check()?;
        self.check_relations()?;
        TrialWork::of(self).check()
    }

    /// Every numeric field with its rule, named as in the file.
    fn numeric_fields(&self) -> Vec<(String, f64, Rule)> {
        use Rule::{Finite, NonNegative, Positive, Within};
        let (t, f, o, g, gu, tr, i, sc) =
            (&self.table, &self.foam, &self.object, &self.gripper, &self.guards, &self.trial, &self.integration, &self.scanner);
        let mut fields: Vec<(String, f64, Rule)> = [
            ("table.friction", t.friction, FRICTION),
            ("foam.mass_kg", f.mass_kg, Positive),
            ("foam.stiffness_n_per_m", f.stiffness_n_per_m, Positive),
            ("foam.damping_n_s_per_m", f.damping_n_s_per_m, NonNegative),
            ("foam.max_compression_m", f.max_compression_m, Positive),
            ("foam.friction", f.friction, FRICTION),
            ("foam.extra_substeps", f.extra_substeps as f64, Within(0.0, MAX_EXTRA_SUBSTEPS)),
            ("object.mass_kg", o.mass_kg, Positive),
            ("object.friction", o.friction, FRICTION),
            ("object.yaw_deg", o.yaw_deg, Finite),
            ("object.place_jitter_m", o.place_jitter_m, NonNegative),
            ("object.place_jitter_yaw_deg", o.place_jitter_yaw_deg, NonNegative),
            ("gripper.max_opening_mm", g.max_opening_mm, Positive),
            ("gripper.min_opening_mm", g.min_opening_mm, Positive),
            ("gripper.finger_length_mm", g.finger_length_mm, Positive),
            ("gripper.finger_width_mm", g.finger_width_mm, Positive),
            ("gripper.finger_thickness_mm", g.finger_thickness_mm, Positive),
            ("gripper.finger_mass_kg", g.finger_mass_kg, Positive),
            ("gripper.pad_friction", g.pad_friction, FRICTION),
            ("gripper.flange_offset_mm", g.flange_offset_mm, NonNegative),
            ("gripper.motor_force_limit_n", g.motor_force_limit_n, Positive),
            ("gripper.grip_force_n", g.grip_force_n, Positive),
            ("gripper.close_speed_m_s", g.close_speed_m_s, Positive),
            ("guards.close_contact_n", gu.close_contact_n, Positive),
            ("guards.approach_contact_n", gu.approach_contact_n, Positive),
            ("guards.check_n", gu.check_n, Positive),
            ("trial.settle_s", tr.settle_s, NonNegative),
            ("trial.move_s", tr.move_s, Positive),
            ("trial.standoff_m", tr.standoff_m, Positive),
            ("trial.approach_speed_m_s", tr.approach_speed_m_s, Positive),
            ("trial.grasp_depth_m", tr.grasp_depth_m, Finite),
            ("trial.max_close_s", tr.max_close_s, Positive),
            ("trial.lift_height_m", tr.lift_height_m, Positive),
            ("trial.lift_speed_m_s", tr.lift_speed_m_s, Positive),
            ("trial.hold_s", tr.hold_s, NonNegative),
            ("trial.max_body_speed_m_s", tr.max_body_speed_m_s, Positive),
            ("integration.dt_s", i.dt_s, Within(MIN_DT_S, MAX_DT_S)),
            ("integration.substeps", i.substeps as f64, Within(1.0, MAX_SUBSTEPS)),
            ("integration.contact_frequency_hz", i.contact_frequency_hz, Positive),
            ("integration.contact_damping_ratio", i.contact_damping_ratio, Positive),
            ("integration.length_unit_m", i.length_unit_m, Positive),
            ("integration.glide_clearance_m", i.glide_clearance_m, NonNegative),
            ("scanner.height_m", sc.height_m, Positive),
            ("scanner.baseline_m", sc.baseline_m, Finite),
            ("scanner.resolution_m", sc.resolution_m, Positive),
            ("scanner.range_noise_m", sc.range_noise_m, NonNegative),
            ("scanner.dropout", sc.dropout, Within(0.0, 1.0)),
            ("scanner.outliers", sc.outliers, Within(0.0, 1.0)),
            ("scanner.outlier_max_height_m", sc.outlier_max_height_m, Positive),
            ("scanner.background_tolerance_m", sc.background_tolerance_m, NonNegative),
            ("scanner.erosion_radius", sc.erosion_radius as f64, Within(0.0, MAX_EROSION_RADIUS)),
            ("scanner.target_points", sc.target_points as f64, Within(crate::shape::MIN_POINTS as f64, MAX_TARGET_POINTS)),
        ]
        .into_iter()
        .map(|(n, v, r)| (n.to_string(), v, r))
        .collect();
        if let Some(a) = tr.lift_accel_m_s2 {
            fields.push(("trial.lift_accel_m_s2".to_string(), a, Positive));
        }
        if let Some(dt) = i.held_dt_s {
            fields.push(("integration.held_dt_s".to_string(), dt, Within(MIN_DT_S, MAX_DT_S)));
        }
        let arrays: [(&str, &[f64], Rule); 5] = [
            ("table.size_m", &t.size_m, Positive),
            ("foam.size_m", &f.size_m, Positive),
            ("gripper.palm_size_mm", &g.palm_size_mm, Positive),
            ("scanner.half_window_m", &sc.half_window_m, Positive),
            ("action_space.theta_deg", &self.action_space.theta_deg, Finite),
        ];
        for (name, values, rule) in arrays.into_iter().chain([("action_space.phi_deg", &self.action_space.phi_deg[..], Finite)]) {
            fields.extend(values.iter().map(|&x| (name.to_string(), x, rule)));
        }
        for (name, arm) in [("grasp_arm", &self.grasp_arm), ("scan_arm", &self.scan_arm)] {
            fields.extend(arm.base_xyz_m.iter().map(|&x| (format!("{name}.base_xyz_m"), x, Finite)));
            fields.extend(arm.home_deg.iter().map(|&x| (format!("{name}.home_deg"), x, Finite)));
            fields.push((format!("{name}.base_yaw_deg"), arm.base_yaw_deg, Finite));
            fields.push((format!("{name}.link_radius_m"), arm.link_radius_m, Positive));
        }
        fields
    }

    /// The checks that involve more than one field (each field is already finite).
    fn check_relations(&self) -> std::result::Result<(), (String, String)> {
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
        for (name, r) in [("action_space.theta_deg", self.action_space.theta_deg), ("action_space.phi_deg", self.action_space.phi_deg)] {
            if r[0] >= r[1] {
                return Err((name.into(), format!("{r:?} must be an increasing pair of angles")));
            }
        }
        super::check_object_arg(&self.object.shape).map_err(|e| ("object.shape".to_string(), e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(edit: (&str, &str)) -> std::result::Result<SceneSpec, String> {
        assert!(EMBEDDED_SCENE.contains(edit.0), "{}", edit.0);
        SceneSpec::parse(&EMBEDDED_SCENE.replacen(edit.0, edit.1, 1), Path::new("scenes/bad.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn the_embedded_scene_is_the_committed_file_and_valid() {
        let file = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml")).unwrap();
        assert_eq!(file, EMBEDDED_SCENE);
        assert_eq!(SceneSpec::embedded().integration.substeps, 4);
    }

    #[test]
    fn a_scene_file_from_before_the_held_step_keeps_one_step_throughout() {
        assert_eq!(SceneSpec::embedded().integration.held_dt(), 0.006);
        let line = EMBEDDED_SCENE.lines().find(|l| l.starts_with("held_dt_s")).unwrap();
        let spec = SceneSpec::parse(&EMBEDDED_SCENE.replacen(line, "", 1), Path::new("scenes/old.toml")).unwrap();
        assert_eq!((spec.integration.held_dt_s, spec.integration.held_dt()), (None, 0.002));
        assert!(!serde_json::to_string(&spec).unwrap().contains("held_dt"));
        for (value, expected) in [("0.0", "must be from 0.00001 to 0.01"), ("0.5", "to 0.01"), ("nan", "not a finite number")] {
            let bad = EMBEDDED_SCENE.replacen("held_dt_s = 0.006", &format!("held_dt_s = {value}"), 1);
            let e = SceneSpec::parse(&bad, Path::new("scenes/bad.toml")).unwrap_err().to_string();
            assert!(e.contains("integration.held_dt_s") && e.contains(expected), "{value}: {e}");
        }
    }

    #[test]
    fn a_scene_file_from_before_the_lift_profile_keeps_its_velocity_step() {
        assert_eq!(SceneSpec::embedded().trial.lift_accel_m_s2, Some(2.0));
        let line = EMBEDDED_SCENE.lines().find(|l| l.starts_with("lift_accel_m_s2")).unwrap();
        let old = EMBEDDED_SCENE.replacen(line, "", 1);
        let spec = SceneSpec::parse(&old, Path::new("scenes/old.toml")).unwrap();
        assert_eq!(spec.trial.lift_accel_m_s2, None);
        // It serialises as before the field existed (the v1 tasks' hashes).
        assert!(!serde_json::to_string(&spec).unwrap().contains("lift_accel"));
        let bad = EMBEDDED_SCENE.replacen("lift_accel_m_s2 = 2.0", "lift_accel_m_s2 = 0.0", 1);
        let e = SceneSpec::parse(&bad, Path::new("scenes/bad.toml")).unwrap_err().to_string();
        assert!(e.contains("trial.lift_accel_m_s2") && e.contains("must be positive"), "{e}");
    }

    #[test]
    fn every_field_is_checked_nan_and_bounds_included() {
        let cases = [
            (("half_window_m = [0.16, 0.16]", "half_window_m = [nan, 0.16]"), "field `scanner.half_window_m`: NaN is not a finite number"),
            (("half_window_m = [0.16, 0.16]", "half_window_m = [0.16, -0.1]"), "field `scanner.half_window_m`: -0.1 must be positive"),
            (("erosion_radius = 1 ", "erosion_radius = 1000 "), "field `scanner.erosion_radius`: 1000 must be from 0 to 10"),
            (("target_points = 2000", "target_points = 0"), "field `scanner.target_points`: 0 must be from 11 to 100000"),
            (("extra_substeps = 0", "extra_substeps = 1000"), "field `foam.extra_substeps`: 1000 must be from 0 to 32"),
            (("substeps = 4", "substeps = 100000"), "field `integration.substeps`: 100000 must be from 1 to 64"),
            (("substeps = 4", "substeps = 0"), "field `integration.substeps`: 0 must be from 1 to 64"),
            (("dt_s = 0.002", "dt_s = 0.5"), "field `integration.dt_s`: 0.5 must be from 0.00001 to 0.01"),
            (("dt_s = 0.002", "dt_s = nan"), "field `integration.dt_s`: NaN is not a finite number"),
            (("pad_friction = 0.9", "pad_friction = 50.0"), "field `gripper.pad_friction`: 50 must be from 0 to 3"),
            (("theta_deg = [0.0, 90.0]", "theta_deg = [nan, 90.0]"), "field `action_space.theta_deg`: NaN is not a finite number"),
            (("dropout = 0.01", "dropout = nan"), "field `scanner.dropout`: NaN is not a finite number"),
        ];
        for (edit, expected) in cases {
            let e = parse(edit).unwrap_err();
            assert_eq!(e, format!("scenes/bad.toml: {expected}"), "{edit:?}");
        }
    }

    #[test]
    fn locate_names_its_source() {
        let (_, source) = SceneSpec::locate(Some(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lab.toml")))).unwrap();
        assert!(source.ends_with("scenes/lab.toml"), "{source}");
        let e = SceneSpec::locate(Some(Path::new("no/such/scene.toml"))).unwrap_err().to_string();
        assert_eq!(e, "no/such/scene.toml: No such file or directory (os error 2)");
    }
}
