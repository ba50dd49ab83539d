//! `graspbench arm`: forward and inverse kinematics of the PUMA 560.

use anyhow::Result;
use clap::{Args, Subcommand};

/// `graspbench arm`.
#[derive(Debug, Args)]
pub struct ArmArgs {
    /// Forward or inverse kinematics.
    #[command(subcommand)]
    pub command: ArmCommand,
}

/// The `arm` commands.
#[derive(Debug, Subcommand)]
pub enum ArmCommand {
    /// Forward kinematics: six joint angles to the flange pose (a 4x4 homogeneous transform).
    Fk(ArmFkArgs),
    /// Inverse kinematics: a flange pose to all eight closed-form joint solutions (shoulder
    /// left/right x elbow up/down x wrist noflip/flip), each marked within or outside the limits.
    Ik(ArmIkArgs),
}

/// `graspbench arm fk`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench arm fk 0 0 0 0 0 0             # Corke's qz: flange at (0.4521, -0.15005, 0.4318) m\n  graspbench arm fk 0 -90 90 0 45 0 --json\n\nThe model (Corke's mdl_puma560), the base frame and the units: graspbench arm --help"
)]
pub struct ArmFkArgs {
    /// The joint angles q1 .. q6, in degrees (radians with --radians); negative values are fine.
    #[arg(num_args = 6, required = true, allow_negative_numbers = true, value_names = ["Q1", "Q2", "Q3", "Q4", "Q5", "Q6"])]
    pub q: Vec<f64>,
    /// Read the joint angles as radians instead of degrees.
    #[arg(long)]
    pub radians: bool,
    /// Print {"pose": [16 numbers]}: the 4x4 transform base frame -> flange, row-major, metres.
    #[arg(long)]
    pub json: bool,
}

/// `graspbench arm ik`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench arm ik 0.4521 -0.15005 0.4318 1 0 0 0     # the qz pose: one branch is q = 0\n  graspbench arm ik 0.5 0.1 0.2 0 0 1 0 --json         # flange pointing down (180 deg about y)\n\nThe model (Corke's mdl_puma560), the base frame and the units: graspbench arm --help"
)]
pub struct ArmIkArgs {
    /// Flange position X Y Z (metres) and orientation as a unit quaternion QW QX QY QZ, in the
    /// base frame. A quaternion whose norm is within 0.001 of 1 is normalised; others are refused.
    #[arg(num_args = 7, required = true, allow_negative_numbers = true, value_names = ["X", "Y", "Z", "QW", "QX", "QY", "QZ"])]
    pub pose: Vec<f64>,
    /// Print {"branches": [{"name", "q": [6 radians], "within_limits"}], "reachable"} instead of a
    /// table; reachable means at least one branch is within the joint limits.
    #[arg(long)]
    pub json: bool,
}

pub(super) fn arm(args: &ArmArgs) -> Result<()> {
    match &args.command {
        ArmCommand::Fk(fk) => arm_fk(fk),
        ArmCommand::Ik(ik) => arm_ik(ik),
    }
}

/// `values[i]` must be finite; `names[i]` and `unit` say what it is in the error.
fn check_finite(values: &[f64], names: &[&str], unit: &str) -> Result<()> {
    match values.iter().zip(names).find(|(v, _)| !v.is_finite()) {
        Some((v, name)) => Err(graspbench::Error::InvalidParam {
            name: (*name).into(),
            value: v.to_string(),
            expected: format!("a finite number ({unit})"),
        }
        .into()),
        None => Ok(()),
    }
}

/// A value for a fixed-decimal table, with rounding noise (|v| < 5e-13) shown as 0.
fn tidy(v: f64) -> f64 {
    if v.abs() < 5e-13 {
        0.0
    } else {
        v
    }
}

/// "q3 outside [-225, 45] deg; ..." for the joints of `q` (rad) outside the limits, or "ok".
fn limit_status(arm: &graspbench::robot::Puma560, q: &[f64; 6]) -> String {
    let out: Vec<String> = arm
        .limit_violations(q)
        .into_iter()
        .map(|i| {
            format!("q{} outside [{:.0}, {:.0}] deg", i + 1, arm.joint_limits[i].min.to_degrees(), arm.joint_limits[i].max.to_degrees())
        })
        .collect();
    if out.is_empty() {
        "ok".into()
    } else {
        out.join("; ")
    }
}

fn arm_fk(args: &ArmFkArgs) -> Result<()> {
    let unit = if args.radians { "rad" } else { "deg" };
    check_finite(&args.q, &["Q1", "Q2", "Q3", "Q4", "Q5", "Q6"], unit)?;
    let q: [f64; 6] = std::array::from_fn(|i| if args.radians { args.q[i] } else { args.q[i].to_radians() });
    let arm = graspbench::robot::Puma560::new();
    let pose = arm.forward(&q);
    let m = pose.to_homogeneous();
    if args.json {
        let flat: Vec<f64> = (0..4).flat_map(|r| (0..4).map(move |c| m[(r, c)])).collect();
        println!("{}", serde_json::json!({ "pose": flat }));
        return Ok(());
    }
    let given: Vec<String> = args.q.iter().map(|v| v.to_string()).collect();
    println!("PUMA 560 (Corke mdl_puma560) flange pose in the base frame at q = [{}] {unit}", given.join(", "));
    println!("4x4 homogeneous transform (rotation | translation in m):");
    for r in 0..4 {
        let row: Vec<String> = (0..4).map(|c| format!("{:>10.6}", tidy(m[(r, c)]))).collect();
        println!("  {}", row.join(" "));
    }
    let t = pose.translation.vector;
    let w = pose.rotation.coords;
    let s = if w.w < 0.0 { -1.0 } else { 1.0 };
    println!("position (m): x {:.6}, y {:.6}, z {:.6}", tidy(t.x), tidy(t.y), tidy(t.z));
    println!("orientation (unit quaternion w x y z): {:.6} {:.6} {:.6} {:.6}", tidy(s * w.w), tidy(s * w.x), tidy(s * w.y), tidy(s * w.z));
    println!("joint limits: {}", limit_status(&arm, &q));
    Ok(())
}

fn arm_ik(args: &ArmIkArgs) -> Result<()> {
    let p = &args.pose;
    check_finite(&p[..3], &["X", "Y", "Z"], "m")?;
    let rotation = graspbench::robot::unit_quaternion(p[3], p[4], p[5], p[6])?;
    let target = nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(p[0], p[1], p[2]), rotation);
    let arm = graspbench::robot::Puma560::new();
    let branches = arm.inverse(&target)?;
    let within = branches.iter().filter(|b| b.within_limits).count();
    if args.json {
        let list: Vec<serde_json::Value> = branches
            .iter()
            .map(|b| serde_json::json!({ "name": b.name(), "q": b.joint_positions, "within_limits": b.within_limits }))
            .collect();
        println!("{}", serde_json::json!({ "branches": list, "reachable": within > 0 }));
        return Ok(());
    }
    println!("PUMA 560 (Corke mdl_puma560) inverse kinematics of the flange pose in the base frame");
    let r = rotation.coords;
    println!("  position (m) {} {} {}, orientation (w x y z) {:.6} {:.6} {:.6} {:.6}", p[0], p[1], p[2], r.w, r.x, r.y, r.z);
    if branches.is_empty() {
        println!("no solution: the wrist centre is outside the workspace (beyond the stretched arm, about 0.88 m from the shoulder, or nearer than d3 = 0.15005 m to the joint-1 axis)");
        println!("reachable: no");
        return Ok(());
    }
    let heads: Vec<String> = (1..=6).map(|i| format!("{:>9}", format!("q{i}"))).collect();
    println!("{:<18} {}   joint limits (angles in deg)", "branch", heads.join(""));
    for b in &branches {
        let q: Vec<String> = b.joint_positions.iter().map(|v| format!("{:>9.3}", tidy(v.to_degrees()))).collect();
        println!("{:<18} {}   {}", b.name(), q.join(""), limit_status(&arm, &b.joint_positions));
    }
    let verdict = if within > 0 { "yes" } else { "no" };
    println!("reachable: {verdict} ({within} of {} branches within the joint limits)", branches.len());
    Ok(())
}
