//! `graspbench trial`: one rapier grasp trial, or the same trial repeated for profiling.

use super::flags::{ObjectFlags, SceneFlag};
use super::objects::object_arg;
use anyhow::{Context, Result};
use clap::Args;
use graspbench::report::recording::{is_recording, python, write_rrd};
use graspbench::report::replays::{trial_json, write_replay_json};
use graspbench::scene::Mount;
use graspbench::scene::{ObjectGeometry, Placement, SceneSpec};
use graspbench::trial::{run_trial, Replay, TrialReport};
use std::path::PathBuf;

/// `graspbench trial`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench trial --object box:40x60x100 --theta 0 --phi 0      # fingers close across w: Success\n  graspbench trial --object stapler --theta 0 --phi 0           # objects/stapler.toml and its mesh\n  graspbench trial --object box:40x60x100 --theta 90 --phi 0 --json\n  graspbench trial --object sphere:50 --repeat 50                  # median wall time and trials/s on one core\n\nAt θ = 0, φ = 0 the gripper comes from above and its fingers close across w; θ turns the\napproach about the vertical, φ tilts it from the vertical."
)]
pub struct TrialArgs {
    /// The scene.
    #[command(flatten)]
    pub scene: SceneFlag,
    /// The object.
    #[command(flatten)]
    pub object: ObjectFlags,
    /// Azimuth of the approach from the object's w axis, degrees.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub theta: f64,
    /// Tilt of the approach from the vertical, degrees.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub phi: f64,
    /// The object's yaw on the pad, degrees (default: the scene's).
    #[arg(long, allow_negative_numbers = true)]
    pub yaw: Option<f64>,
    /// The object's offset from the pad's centre, metres, as X,Y (default: 0,0; write
    /// `--xy=-0.01,0.02` for a negative X). With --yaw it reproduces a placement from a
    /// task's trials (the Python environment's `placement_xy_m` and `placement_yaw_deg`).
    #[arg(long, value_name = "X,Y", value_parser = parse_xy)]
    pub xy: Option<[f64; 2]>,
    /// What carries the gripper: the scene's PUMA 560, or a free-flying gripper.
    #[arg(long, value_enum, default_value_t = Mount::Arm)]
    pub mount: Mount,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Run the trial N times on this thread and report the median wall time and trials/s.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Write the trial's replay: FILE.json holds every body's mesh once and, every few steps,
    /// the poses, contacts, finger forces, opening, lift, slip and phase (with an SVG strip of
    /// key frames beside it, FILE.svg); FILE.rrd is a Rerun recording, written from that JSON
    /// (kept beside it) by Python with rerun-sdk (`pip install rerun-sdk==0.36.3`; the
    /// interpreter is $GRASPBENCH_PYTHON or python3). Open it with `rerun FILE.rrd`.
    #[arg(long, value_name = "FILE")]
    pub replay: Option<PathBuf>,
}

pub(super) fn trial(args: &TrialArgs) -> Result<()> {
    let (spec, _) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let object = object_arg(args.object.object.as_deref(), &spec, args.object.objects.as_deref(), &args.object.load)?;
    for (name, v) in [("--theta", args.theta), ("--phi", args.phi), ("--yaw", args.yaw.unwrap_or(0.0))] {
        anyhow::ensure!(v.is_finite(), "{name} {v} is not a finite angle");
    }
    anyhow::ensure!(args.repeat >= 1, "--repeat must be at least 1");
    let placement = Placement { xy_m: args.xy.unwrap_or([0.0, 0.0]), yaw_rad: args.yaw.unwrap_or(spec.object.yaw_deg).to_radians() };
    let mut replay = Replay::default();
    let mut walls = Vec::with_capacity(args.repeat);
    let mut report: Option<TrialReport> = None;
    for i in 0..args.repeat {
        let record = (i == 0 && args.replay.is_some()).then_some(&mut replay);
        let r = run_trial(&spec, &object, &placement, args.theta, args.phi, args.mount, record);
        walls.push(r.wall_ms);
        if let Some(first) = &report {
            anyhow::ensure!(
                first.outcome == r.outcome && first.finger_forces_n == r.finger_forces_n,
                "repeat {i} differs from the first run: the trial is not deterministic"
            );
        }
        report.get_or_insert(r);
    }
    let report = report.expect("invariant: at least one run");
    walls.sort_by(f64::total_cmp);
    let median = walls[walls.len() / 2];
    if let Some(path) = &args.replay {
        write_replay(path, &spec, &object, &replay, &report, args)?;
    }
    if args.json {
        let mut v = serde_json::to_value(&report).context("serialising the report")?;
        let obj = v.as_object_mut().expect("invariant: a report is an object");
        obj.insert("object".into(), serde_json::json!(object.name()));
        obj.insert("theta_deg".into(), serde_json::json!(args.theta));
        obj.insert("phi_deg".into(), serde_json::json!(args.phi));
        obj.insert("dt_s".into(), serde_json::json!(spec.integration.dt_s));
        let by_phase: serde_json::Map<_, _> =
            graspbench::trial::phase_time_steps(&spec).iter().map(|(p, dt)| (p.to_string(), serde_json::json!(dt))).collect();
        obj.insert("dt_s_by_phase".into(), serde_json::Value::Object(by_phase));
        obj.insert("substeps".into(), serde_json::json!(spec.integration.substeps));
        if args.repeat > 1 {
            obj.insert("median_wall_ms".into(), serde_json::json!(median));
            obj.insert("trials_per_s".into(), serde_json::json!(1000.0 / median));
        }
        println!("{v}");
    } else {
        print_report(&report, &object, args);
        if args.repeat > 1 {
            println!(
                "{} runs: median wall {median:.2} ms per trial, {:.1} trials/s on one core (dt {} s, {} substeps, {} steps)",
                args.repeat,
                1000.0 / median,
                spec.integration.dt_s,
                spec.integration.substeps,
                report.steps
            );
        }
    }
    Ok(())
}

/// `X,Y` as two finite numbers.
fn parse_xy(text: &str) -> std::result::Result<[f64; 2], String> {
    let values: Vec<f64> =
        text.split(',').map(|v| v.trim().parse::<f64>()).collect::<std::result::Result<_, _>>().map_err(|e| format!("'{text}': {e}"))?;
    match values[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => Err(format!("'{text}' is not two finite numbers X,Y (metres)")),
    }
}

fn print_report(r: &TrialReport, object: &dyn ObjectGeometry, args: &TrialArgs) {
    let reason = match &r.outcome {
        graspbench::trial::TrialOutcome::Unreachable { reason }
        | graspbench::trial::TrialOutcome::ArmCollision { reason }
        | graspbench::trial::TrialOutcome::PhysicsInvalid { reason } => format!(" ({reason})"),
        _ => String::new(),
    };
    println!("{} at θ = {}°, φ = {}° ({:?} mount): {}{reason}", object.name(), args.theta, args.phi, args.mount, r.outcome.name());
    println!("  finger forces at the check: {:.2} N, {:.2} N", r.finger_forces_n[0], r.finger_forces_n[1]);
    println!("  final gap {:.1} mm, object lift {:.1} mm, slip in the grasp {:.2} mm", r.final_gap_m * 1e3, r.lift_m * 1e3, r.slip_m * 1e3);
    println!("  approach stopped early: {}, fingers touched the object: {:?}", r.approach_stopped_early, r.touched);
    println!("  simulated {:.3} s in {} steps, wall {:.2} ms", r.sim_s, r.steps, r.wall_ms);
}

fn write_replay(
    path: &std::path::Path,
    spec: &SceneSpec,
    object: &dyn ObjectGeometry,
    replay: &Replay,
    report: &TrialReport,
    args: &TrialArgs,
) -> Result<()> {
    let trial = serde_json::json!({ "object": object.name(), "theta_deg": args.theta, "phi_deg": args.phi, "mount": args.mount });
    let value = trial_json(spec, &object.name(), trial, report, replay);
    let json = if is_recording(path) { path.with_extension("json") } else { path.to_path_buf() };
    let started = std::time::Instant::now();
    write_replay_json(&json, &value)?;
    let write_ms = started.elapsed().as_secs_f64() * 1e3;
    let svg = path.with_extension("svg");
    graspbench::report::replay_svg::write_strip(&svg, &replay.meshes, &replay.frames)
        .with_context(|| format!("{}: cannot draw the replay", svg.display()))?;
    let cost = format!(
        "recording in the trial took {:.1} ms of its {:.1} ms ({:.1} %), writing the JSON {write_ms:.1} ms",
        replay.record_s * 1e3,
        report.wall_ms,
        100.0 * replay.record_s * 1e3 / report.wall_ms.max(1e-9)
    );
    eprintln!("replay: {} ({} frames, {} meshes) and {}; {cost}", json.display(), replay.frames.len(), replay.meshes.len(), svg.display());
    if is_recording(path) {
        let seconds = write_rrd(&python(), &json, path)?;
        eprintln!("recording: {} (converted by Python in {:.2} s); open it with `rerun {}`", path.display(), seconds, path.display());
    }
    Ok(())
}
