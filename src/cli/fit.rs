//! `graspbench fit`: fit a superquadric to a point cloud and print it with its canonical
//! (h, w, l).

use anyhow::{Context, Result};
use clap::Args;
use graspbench::shape::{fit_superquadric, read_xyz, FitOptions};
use std::path::PathBuf;

/// `graspbench fit`.
#[derive(Debug, Args)]
#[command(
    after_help = "The cloud is plain text, one point a line: x y z in metres, separated by any whitespace;\nblank lines and # comments are ignored. It should hold the object's points only (the table\nremoved). With --table-z the points are taken as a top view: the object's outline is where\nthe table stopped showing through.\n\nExamples:\n  graspbench fit scan.xyz --table-z 0.0        # a top view of an object resting on the table z = 0\n  graspbench fit full_surface.xyz --json\n\nJSON: {\"a\": [a1, a2, a3], \"eps\": [e1, e2], \"translation\": [x, y, z], \"rotation_wxyz\": [w, x, y, z],\n\"hwl\": [h, w, l], ...} in metres; hwl are the full extents: h along gravity, w <= l horizontal."
)]
pub struct FitArgs {
    /// The point cloud (x y z in metres, one point a line).
    pub file: PathBuf,
    /// The table plane z = Z (metres) the object rests on, gravity along -z. The object's
    /// lowest point is put on it and one superquadric axis is kept vertical, so a top view,
    /// which does not show the height by itself, still gives h.
    #[arg(long, value_name = "Z", allow_negative_numbers = true)]
    pub table_z: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub(super) fn fit(args: &FitArgs) -> Result<()> {
    let points = read_xyz(&args.file)?;
    let options = args.table_z.map_or_else(FitOptions::default, FitOptions::on_table);
    let fit = fit_superquadric(&points, &options).with_context(|| args.file.display().to_string())?;
    let canonical = fit.canonical();
    if args.json {
        let value = serde_json::json!({
            "a": fit.a, "eps": fit.eps, "translation": fit.translation, "rotation_wxyz": fit.rotation_wxyz,
            "hwl": fit.hwl, "hwl_mm": canonical.hwl_mm, "w_yaw_rad": canonical.w_yaw,
            "table_z": args.table_z, "cost": fit.cost, "iterations": fit.iterations, "n_points": fit.n_points,
            "n_isolated": fit.n_isolated,
        });
        println!("{}", serde_json::to_string_pretty(&value).context("serialising the fit")?);
        return Ok(());
    }
    let [a1, a2, a3] = fit.a;
    let [e1, e2] = fit.eps;
    let [x, y, z] = fit.translation;
    let [qw, qx, qy, qz] = fit.rotation_wxyz;
    let [h, w, l] = fit.hwl;
    let [hm, wm, lm] = canonical.hwl_mm;
    println!("superquadric fit of {} ({} points, {} iterations, cost {:.3e})", args.file.display(), fit.n_points, fit.iterations, fit.cost);
    println!("  semi-axes a1 a2 a3   {a1:.6} {a2:.6} {a3:.6} m");
    println!("  shape eps1 eps2      {e1:.4} {e2:.4}");
    println!("  translation x y z    {x:.6} {y:.6} {z:.6} m");
    println!("  rotation w x y z     {qw:.6} {qx:.6} {qy:.6} {qz:.6}");
    println!("  h w l                {h:.6} {w:.6} {l:.6} m  ({hm:.2} {wm:.2} {lm:.2} mm)");
    println!("  w axis yaw           {:.2} deg", canonical.w_yaw.to_degrees());
    Ok(())
}
