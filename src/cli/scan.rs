//! `graspbench scan`: sweep the laser-stripe scanner over an object, process the range
//! image and fit a superquadric.

use super::flags::{ObjectFlags, SceneFlag};
use super::objects::object_arg;
use anyhow::{Context, Result};
use clap::Args;
use graspbench::report::recording::{is_recording, python, scan_json, write_rrd};
use graspbench::report::scan_figure::write_figure5;
use graspbench::report::RunDir;
use graspbench::scan::{no_percept_reason, perceive, Perceived};
use graspbench::scene::{ObjectGeometry, Placement, SceneSpec};
use graspbench::seed::{Purpose, SeedStream};
use graspbench::trial::PreparedTrial;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `graspbench scan`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  graspbench scan --object box:40x60x100 --yaw 30 --out results/scan-box\n  graspbench scan --object spool --out results/scan-spool     # objects/spool.toml: the scanner sees its triangle mesh\n\nWrites range.png and range.csv (the range image, heights in mm), points_raw.xyz,\npoints_object.xyz (after range processing) and points_used.xyz (the fit's subsample; x y z in metres), fit.json and figure5.svg."
)]
pub struct ScanArgs {
    /// The scene (its [scanner] table sets the sweep, noise and processing).
    #[command(flatten)]
    pub scene: SceneFlag,
    /// The object.
    #[command(flatten)]
    pub object: ObjectFlags,
    /// The object's yaw on the pad, degrees.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub yaw: f64,
    /// Seed of the scanner's noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Folder for the outputs (replaced if it exists).
    #[arg(long, default_value = "results/scan")]
    pub out: PathBuf,
    /// Also write the scan for a viewer: FILE.json holds the range image, the measured and
    /// used points, the object's surface and the fitted superquadric as a mesh; FILE.rrd is
    /// a Rerun recording of them, written from that JSON (kept beside it) by Python with
    /// rerun-sdk (`pip install rerun-sdk==0.36.3`; the interpreter is $GRASPBENCH_PYTHON or
    /// python3). Open it with `rerun FILE.rrd`.
    #[arg(long, value_name = "FILE")]
    pub replay: Option<PathBuf>,
}

pub(super) fn scan_cmd(args: &ScanArgs) -> Result<()> {
    let (spec, _) = SceneSpec::locate(args.scene.scene.as_deref())?;
    let object = object_arg(args.object.object.as_deref(), &spec, args.object.objects.as_deref(), &args.object.load)?;
    anyhow::ensure!(args.yaw.is_finite(), "--yaw {} is not a finite angle", args.yaw);
    // Settled as a trial settles it, so this is the scan a protocol would take.
    let prepared = PreparedTrial::new(&spec, &object, &Placement { xy_m: [0.0, 0.0], yaw_rad: args.yaw.to_radians() });
    let mut rng = SeedStream::new(args.seed).stream(0, Purpose::Oracle);
    let perceived = perceive(prepared.scene(), &spec, &mut rng)?;
    if let Some(path) = &args.replay {
        write_scan_replay(path, &scan_json(prepared.scene(), &perceived, &object.name(), args.yaw))?;
    }
    let percept = perceived.percept();
    let Perceived { scan: result, points: processed, fit, sweep_s, fit_s, .. } = perceived;
    let truth = object.extents();
    let fit =
        fit.map_err(|e| anyhow::anyhow!(no_percept_reason(&object.name(), truth, spec.scanner.resolution_m, processed.eroded.len(), &e)))?;
    let percept = percept.context("enclosing the scanned points")?;
    let (scan_ms, total_ms) = (sweep_s * 1e3, (sweep_s + fit_s) * 1e3);

    let run = RunDir::create(&args.out)?;
    result.image.write_png(&run.path().join("range.png"))?;
    run.write_text("range.csv", &result.image.to_csv())?;
    run.write_text("points_raw.xyz", &xyz(&processed.raw))?;
    run.write_text("points_object.xyz", &xyz(&processed.eroded))?;
    run.write_text("points_used.xyz", &xyz(&processed.subsampled))?;
    let value = serde_json::json!({
        "a": fit.a, "eps": fit.eps, "translation": fit.translation, "rotation_wxyz": fit.rotation_wxyz, "hwl": fit.hwl,
        "percept_hwl_mm": percept.hwl_mm, "concavity": percept.concavity, "percept_w_yaw_rad": percept.frame.w_yaw_rad,
        "true_hwl": truth, "object": object.name(), "yaw_deg": args.yaw,
        "points": { "measured": processed.raw.len(), "shadowed": result.shadowed, "eroded": processed.eroded.len(), "used": processed.subsampled.len() },
        "rays": result.rays, "scan_ms": scan_ms, "total_ms": total_ms,
    });
    run.write_json("fit.json", &value)?;
    let fitted = fit.superquadric();
    let surface = fitted.top_view(&graspbench::shape::TopViewGrid::covering(&fitted, 0.003)).points();
    let title = format!(
        "{} at yaw {}°: perceived h, w, l = {:.1}, {:.1}, {:.1} mm",
        object.name(),
        args.yaw,
        percept.hwl_mm[0],
        percept.hwl_mm[1],
        percept.hwl_mm[2]
    );
    write_figure5(&run.path().join("figure5.svg"), &processed.raw, &processed.subsampled, &surface, &title)?;
    let path = run.commit()?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "scanned {} at yaw {}°: {} rays, {} points measured, {} in triangulation shadow, {} on the object after erosion, {} used",
        object.name(),
        args.yaw,
        result.rays,
        processed.raw.len(),
        result.shadowed,
        processed.eroded.len(),
        processed.subsampled.len()
    );
    let [h, w, l] = percept.hwl_mm;
    let [th, tw, tl] = truth.map(|v| v * 1e3);
    let _ = writeln!(out, "percept: h, w, l = {h:.1}, {w:.1}, {l:.1} mm (true {th:.1}, {tw:.1}, {tl:.1}): the enclosing extents of the cleaned points in the fitted frame; concavity {:.2}", percept.concavity);
    let [sh, sw, sl] = percept.superquadric_hwl_mm;
    let _ = writeln!(out, "superquadric: h, w, l = {sh:.1}, {sw:.1}, {sl:.1} mm; ε = {:.2}, {:.2}", fit.eps[0], fit.eps[1]);
    let _ = writeln!(out, "scan and processing {scan_ms:.1} ms, with the fit {total_ms:.1} ms; outputs in {}", path.display());
    print!("{out}");
    Ok(())
}

/// Writes the scan's JSON to `path` (or beside it, for a `.rrd`) and, for a `.rrd`, the
/// recording.
fn write_scan_replay(path: &std::path::Path, value: &serde_json::Value) -> Result<()> {
    let json = if is_recording(path) { path.with_extension("json") } else { path.to_path_buf() };
    let text = serde_json::to_string(value).context("serialising the scan")?;
    graspbench::files::write_atomic(&json, text.as_bytes())?;
    eprintln!("scan replay: {}", json.display());
    if is_recording(path) {
        let seconds = write_rrd(&python(), &json, path)?;
        eprintln!("recording: {} (converted by Python in {seconds:.2} s); open it with `rerun {}`", path.display(), path.display());
    }
    Ok(())
}

fn xyz(points: &[nalgebra::Point3<f64>]) -> String {
    let mut s = String::with_capacity(points.len() * 30);
    for p in points {
        let _ = writeln!(s, "{:.6} {:.6} {:.6}", p.x, p.y, p.z);
    }
    s
}
