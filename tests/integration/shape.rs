//! Superquadric recovery as the learner meets it: the accuracy of (h, w, l) from synthetic top
//! views of objects resting on a table (clean, with spurious returns, with camera shadows), and
//! the `fit` command with good and bad input.

use super::util::{graspbench, temp_dir, text};
use graspbench::seed::{ExpRng, Purpose, SeedStream};
use graspbench::shape::{fit_superquadric, Axis, CanonicalForm, FitOptions, Superquadric, TopView, TopViewGrid};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use statrs::statistics::{Data, OrderStatistics};
use std::fs;
use std::path::Path;
use std::time::Instant;

/// Range noise of the synthetic scans, m.
const SIGMA: f64 = 0.0005;
/// Grid spacing of the synthetic scans, m.
const STEP: f64 = 0.001;
/// Shapes per kind.
const PER_KIND: u64 = 12;
/// The table the objects rest on, m.
const TABLE_Z: f64 = 0.02;

#[derive(Debug, Clone, Copy)]
enum Kind {
    Box,
    StandingCylinder,
    LyingCylinder,
    Ellipsoid,
}

/// A random object of `kind` resting on the table: semi-axes 15–60 mm, random yaw and a
/// sub-cell offset from the grid.
fn random_object(kind: Kind, rng: &mut ExpRng) -> Superquadric {
    let mut a = || rng.random_range(0.015..0.060);
    let (sizes, eps, vertical) = match kind {
        Kind::Box => ([a(), a(), a()], [0.1, 0.1], Axis::Z),
        Kind::StandingCylinder => {
            let r = a();
            ([r, r, a()], [0.1, 1.0], Axis::Z)
        }
        Kind::LyingCylinder => {
            let r = a();
            ([r, r, a()], [0.1, 1.0], Axis::X)
        }
        Kind::Ellipsoid => ([a(), a(), a()], [1.0, 1.0], Axis::Z),
    };
    let yaw = rng.random_range(0.0..std::f64::consts::PI);
    let (x, y) = (rng.random_range(0.0..STEP), rng.random_range(0.0..STEP));
    Superquadric::resting(sizes, eps, vertical, yaw, TABLE_Z, x, y).unwrap()
}

/// Points with Gaussian range noise (σ = 0.5 mm, along the vertical view direction).
fn noisy(points: &[Point3<f64>], rng: &mut ExpRng) -> Vec<Point3<f64>> {
    let n = Normal::new(0.0, SIGMA).unwrap();
    points.iter().map(|p| Point3::new(p.x, p.y, p.z + n.sample(rng))).collect()
}

/// 3% spurious returns: points uniform over the scanned area from the table to 1.5 h above
/// it, kept only if at least 5 mm from the surface.
fn with_outliers(points: &[Point3<f64>], sq: &Superquadric, view: &TopView, rng: &mut ExpRng) -> Vec<Point3<f64>> {
    let g = view.grid;
    let h = sq.extent_along(&Vector3::z());
    let n_out = (0.03 * points.len() as f64).round() as usize;
    let mut out = points.to_vec();
    while out.len() < points.len() + n_out {
        let x = g.x0 + rng.random_range(0.0..g.nx as f64) * g.step;
        let y = g.y0 + rng.random_range(0.0..g.ny as f64) * g.step;
        let p = Point3::new(x, y, TABLE_Z + rng.random_range(0.0..1.5 * h));
        if sq.radial_distance(&p).abs() > 0.005 {
            out.push(p);
        }
    }
    out
}

/// Camera shadows for a triangulation camera 30° from the vertical on the +x side: cells whose
/// surface faces away from it (slope ∂z/∂x above cot 30°) are lost, and so is a 3 mm band of
/// cells next to the object's −x side in every row (the shadowed rim).
fn shadowed(view: &TopView) -> TopView {
    let g = view.grid;
    let cot = 1.0 / 30f64.to_radians().tan();
    let mut heights = view.heights.clone();
    for j in 0..g.ny {
        let row = &view.heights[j * g.nx..(j + 1) * g.nx];
        let Some(first) = row.iter().position(Option::is_some) else { continue };
        for i in 0..g.nx {
            let steep = matches!((row[i], row.get(i + 1).copied().flatten()), (Some(z), Some(z1)) if (z1 - z) / g.step > cot);
            if steep || (first..first + 3).contains(&i) {
                heights[j * g.nx + i] = None;
            }
        }
    }
    TopView { grid: g, heights }
}

/// The top view of a real (sharp-edged) box resting on the table: the cells whose centres
/// fall inside its footprint, all at the height of its lid. Returns the cloud and (h, w, l).
fn sharp_box(rng: &mut ExpRng) -> (Vec<Point3<f64>>, [f64; 3]) {
    let mut a = || -> f64 { rng.random_range(0.015..0.060) };
    let (hx, hy, hz) = (a(), a(), a());
    let yaw = rng.random_range(0.0..std::f64::consts::PI);
    let (cx, cy) = (rng.random_range(0.0..STEP), rng.random_range(0.0..STEP));
    let to_local = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -yaw);
    let r = (hx * hx + hy * hy).sqrt();
    let n = (r / STEP).ceil() as i64 + 1;
    let mut points = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            let (x, y) = (i as f64 * STEP, j as f64 * STEP);
            let local = to_local * Vector3::new(x - cx, y - cy, 0.0);
            if local.x.abs() <= hx && local.y.abs() <= hy {
                points.push(Point3::new(x, y, TABLE_Z + 2.0 * hz));
            }
        }
    }
    (points, [2.0 * hz, 2.0 * hx.min(hy), 2.0 * hx.max(hy)])
}

/// |fitted − true| of (h, w, l), m.
fn errors(cloud: &[Point3<f64>], truth: [f64; 3], options: &FitOptions) -> [f64; 3] {
    let fit = fit_superquadric(cloud, options).expect("the fit succeeds");
    std::array::from_fn(|k| (fit.hwl[k] - truth[k]).abs())
}

/// Median and 90th percentile of each of h, w, l, mm (statrs' order statistics).
fn summary(errs: &[[f64; 3]]) -> [[f64; 2]; 3] {
    std::array::from_fn(|k| {
        let mut data = Data::new(errs.iter().map(|e| e[k] * 1e3).collect::<Vec<_>>());
        [data.median(), data.quantile(0.9)]
    })
}

fn report(label: &str, errs: &[[f64; 3]]) -> [[f64; 2]; 3] {
    let s = summary(errs);
    let worst = errs.iter().flatten().fold(0.0f64, |m, e| m.max(*e)) * 1e3;
    let [h, w, l] = s;
    println!(
        "{label:<32} n = {:>2}  median / p90 error, mm:  h {:.3} / {:.3}   w {:.3} / {:.3}   l {:.3} / {:.3}   (max {:.2})",
        errs.len(),
        h[0],
        h[1],
        w[0],
        w[1],
        l[0],
        l[1],
        worst
    );
    s
}

/// Errors of one configuration over every kind and condition: (clean by kind, outliers, shadows).
type Study = (Vec<(Kind, Vec<[f64; 3]>)>, Vec<[f64; 3]>, Vec<[f64; 3]>);

fn study(options: &FitOptions) -> Study {
    let seeds = SeedStream::new(2024);
    let (mut by_kind, mut outliers, mut shadows) = (Vec::new(), Vec::new(), Vec::new());
    for (k, kind) in [Kind::Box, Kind::StandingCylinder, Kind::LyingCylinder, Kind::Ellipsoid].into_iter().enumerate() {
        let mut clean = Vec::new();
        for i in 0..PER_KIND {
            let index = k as u64 * 100 + i;
            let sq = random_object(kind, &mut seeds.stream(index, Purpose::Objects));
            let truth = CanonicalForm::of(&sq).hwl_m;
            let view = sq.top_view(&TopViewGrid::covering(&sq, STEP));
            let mut noise = seeds.stream(index, Purpose::Oracle);
            let cloud = noisy(&view.points(), &mut noise);
            clean.push(errors(&cloud, truth, options));
            outliers.push(errors(&with_outliers(&cloud, &sq, &view, &mut noise), truth, options));
            shadows.push(errors(&noisy(&shadowed(&view).points(), &mut noise), truth, options));
        }
        by_kind.push((kind, clean));
    }
    (by_kind, outliers, shadows)
}

#[test]
fn shape_fit_recovers_hwl_of_objects_on_a_table() {
    let started = Instant::now();
    let options = FitOptions::on_table(TABLE_Z);
    let (by_kind, outliers, shadows) = study(&options);
    println!("superquadric top views: 1 mm grid, σ = 0.5 mm range noise, semi-axes 15–60 mm, random yaw, resting on z = {TABLE_Z}");
    for (kind, errs) in &by_kind {
        report(&format!("  clean, {kind:?}"), errs);
    }
    let clean: Vec<[f64; 3]> = by_kind.iter().flat_map(|(_, e)| e.iter().copied()).collect();
    let s = report("clean, all", &clean);
    report("3% outliers", &outliers);
    report("camera shadows", &shadows);

    // For comparison, printed only: the refinement without the volume factor, and real
    // (sharp-edged) boxes, whose top view is an exactly flat patch.
    let unbiased = FitOptions { refine_volume_factor: false, ..options };
    let (nv_kind, nv_outliers, nv_shadows) = study(&unbiased);
    let nv_clean: Vec<[f64; 3]> = nv_kind.iter().flat_map(|(_, e)| e.iter().copied()).collect();
    report("no volume factor: clean", &nv_clean);
    report("no volume factor: 3% outliers", &nv_outliers);
    report("no volume factor: shadows", &nv_shadows);
    let seeds = SeedStream::new(2025);
    let sharp: Vec<[f64; 3]> = (0..PER_KIND)
        .map(|i| {
            let (points, truth) = sharp_box(&mut seeds.stream(i, Purpose::Objects));
            errors(&noisy(&points, &mut seeds.stream(i, Purpose::Oracle)), truth, &options)
        })
        .collect();
    report("sharp boxes, clean", &sharp);
    println!("{} fits in {:.1} s", 6 * clean.len() + sharp.len(), started.elapsed().as_secs_f64());

    for (k, name) in ["h", "w", "l"].iter().enumerate() {
        assert!(s[k][0] < 0.5, "median {name} error {:.3} mm", s[k][0]);
        assert!(s[k][1] < 1.5, "90th percentile {name} error {:.3} mm", s[k][1]);
    }
    // Sanity only for the harder conditions: no fit is wildly off.
    for e in outliers.iter().chain(&shadows).chain(&sharp).flatten() {
        assert!(*e < 0.01, "an error of {:.1} mm", e * 1e3);
    }
}

/// The kinds of the whole-family check: the resting range's shapes and those above it.
#[derive(Debug, Clone, Copy)]
enum Family {
    Box,
    Cylinder,
    Ellipsoid,
    /// ε1 or ε2 (or both) from 1.2 to 1.9: octahedron-like, diamond-shaped or pinched solids.
    Pinched,
    /// ε1 and ε2 anywhere from 0.1 to 1.9.
    Generic,
}

/// A random member of `family` resting on the table (semi-axes 15–60 mm, random yaw, a
/// sub-cell offset, lying on local x or standing on local z by turns).
fn family_object(family: Family, i: u64, rng: &mut ExpRng) -> Superquadric {
    let mut a = || rng.random_range(0.015..0.060);
    let sizes = [a(), a(), a()];
    let vertical = if i % 2 == 0 { Axis::Z } else { Axis::X };
    let eps = match family {
        Family::Box => [0.1, 0.1],
        Family::Cylinder => [0.1, 1.0],
        Family::Ellipsoid => [1.0, 1.0],
        Family::Pinched => {
            let (e1, e2) = (rng.random_range(1.2..1.9), rng.random_range(0.1..1.9));
            [[e1, e2], [e2, e1], [e1, rng.random_range(1.2..1.9)]][(i % 3) as usize]
        }
        Family::Generic => [rng.random_range(0.1..1.9), rng.random_range(0.1..1.9)],
    };
    let sizes = if matches!(family, Family::Cylinder) { [sizes[0], sizes[0], sizes[2]] } else { sizes };
    let yaw = rng.random_range(0.0..std::f64::consts::PI);
    let (x, y) = (rng.random_range(0.0..STEP), rng.random_range(0.0..STEP));
    Superquadric::resting(sizes, eps, vertical, yaw, TABLE_Z, x, y).unwrap()
}

#[test]
fn the_whole_superquadric_family_is_recovered_from_40_held_out_clean_clouds() {
    // Issue 29: with ε bounded to [0.1, 1] for resting fits, 9 of 40 such clouds came out
    // 5–20 mm off, every one with an ε above 1. Seed 2029 was never used to tune the fit.
    let seeds = SeedStream::new(2029);
    let options = FitOptions::on_table(TABLE_Z);
    let mut all = Vec::new();
    let mut resting_only = Vec::new();
    for (k, family) in [Family::Box, Family::Cylinder, Family::Ellipsoid, Family::Pinched, Family::Generic].into_iter().enumerate() {
        let errs: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                let index = k as u64 * 100 + i;
                let sq = family_object(family, i, &mut seeds.stream(index, Purpose::Objects));
                let cloud = noisy(&sq.top_view(&TopViewGrid::covering(&sq, STEP)).points(), &mut seeds.stream(index, Purpose::Oracle));
                let truth = CanonicalForm::of(&sq).hwl_m;
                // For comparison, printed only: the resting range alone, as before issue 29.
                resting_only.push(errors(&cloud, truth, &FitOptions { family_eps_bounds: None, ..options }));
                let e = errors(&cloud, truth, &options);
                if e.iter().any(|x| *x > 1.5e-3) {
                    println!("  {family:?} ε {:.2?}: errors {:.2?} mm", sq.eps, e.map(|x| x * 1e3));
                }
                e
            })
            .collect();
        report(&format!("  whole family, {family:?}"), &errs);
        all.extend(errs);
    }
    report("resting range alone, all 40", &resting_only);
    let s = report("whole family, clean, all 40", &all);
    for (k, name) in ["h", "w", "l"].iter().enumerate() {
        assert!(s[k][0] <= 0.5, "median {name} error {:.3} mm", s[k][0]);
        assert!(s[k][1] <= 1.5, "90th percentile {name} error {:.3} mm", s[k][1]);
    }
}

/// A cloud file: one `x y z` line per point (with a comment line first).
fn write_cloud(path: &Path, points: &[Point3<f64>]) {
    let body: String = points.iter().map(|p| format!("{:.7} {:.7} {:.7}\n", p.x, p.y, p.z)).collect();
    fs::write(path, format!("# x y z, m\n{body}")).unwrap();
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

#[test]
fn shape_fit_command_prints_json_for_a_known_box() {
    // The top view of a 30 × 40 × 60 mm box (h × w × l) on the table z = 0.75, 1 mm cells,
    // turned 0.3 rad: an exactly flat patch of cell centres.
    let dir = temp_dir("shape-fit-json");
    let path = dir.join("box.xyz");
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3);
    let points: Vec<Point3<f64>> = (0..40 * 60)
        .map(|k| Vector3::new(-0.0195 + f64::from(k % 40) * 1e-3, -0.0295 + f64::from(k / 40) * 1e-3, 0.0))
        .map(|v| Point3::from(Vector3::new(0.4, -0.1, 0.78) + turn * v))
        .collect();
    write_cloud(&path, &points);
    let o = graspbench(&["fit", path.to_str().unwrap(), "--json", "--table-z", "0.75"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"));
    for key in ["a", "eps", "translation", "rotation_wxyz", "hwl"] {
        assert!(v.get(key).is_some(), "no {key}: {v}");
    }
    assert_eq!(numbers(&v["a"]).len(), 3);
    assert_eq!(numbers(&v["eps"]).len(), 2);
    assert_eq!(numbers(&v["rotation_wxyz"]).len(), 4);
    let hwl = numbers(&v["hwl"]);
    for (got, want) in hwl.iter().zip([0.03, 0.04, 0.06]) {
        assert!((got - want).abs() < 1e-3, "hwl {hwl:?}");
    }
    let t = numbers(&v["translation"]);
    assert!((t[0] - 0.4).abs() < 1e-3 && (t[1] + 0.1).abs() < 1e-3 && (t[2] - 0.765).abs() < 1e-3, "{t:?}");

    // The text form names every quantity.
    let o = graspbench(&["fit", path.to_str().unwrap(), "--table-z", "0.75"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    for word in ["semi-axes", "eps1 eps2", "translation", "rotation w x y z", "h w l"] {
        assert!(out.contains(word), "{word}: {out}");
    }
}

#[test]
fn shape_fit_command_refuses_bad_clouds_in_one_line() {
    let dir = temp_dir("shape-fit-bad");
    let grid = |f: &dyn Fn(f64, f64) -> (f64, f64, f64)| -> String {
        (0..6)
            .flat_map(|i| (0..6).map(move |j| (f64::from(i) * 0.01, f64::from(j) * 0.01)))
            .map(|(a, b)| f(a, b))
            .map(|(x, y, z)| format!("{x} {y} {z}\n"))
            .collect()
    };
    let few: String = (0..10).map(|i| format!("{} {} {}\n", i, i * i, i * 3 % 7)).collect();
    let cases: Vec<(&str, String, Vec<&str>, &str)> = vec![
        ("empty.xyz", String::new(), vec![], "empty.xyz: empty file"),
        ("comments.xyz", "# nothing\n\n".into(), vec![], "comments.xyz: no points"),
        ("few.xyz", few, vec![], "few.xyz: invalid point cloud = 10 points: expected at least 11"),
        ("nan.xyz", "0 0 0\n1 2 nan\n".into(), vec![], "nan.xyz: line 2, column 'z': 'nan' is not a finite number"),
        ("inf.xyz", "0 0 0\ninf 2 3\n".into(), vec![], "inf.xyz: line 2, column 'x': 'inf' is not a finite number"),
        ("text.xyz", "0 0 0\n\n1 two 3\n".into(), vec![], "text.xyz: line 3, column 'y': 'two' is not a number"),
        ("two.xyz", "0 0 0\n1 2\n".into(), vec![], "two.xyz: line 2: 2 numbers where a point needs 3"),
        ("four.xyz", "# c\n1 2 3 4\n".into(), vec![], "four.xyz: line 2: 4 numbers where a point needs 3"),
        ("flat.xyz", grid(&|a, b| (a, b, 0.05)), vec![], "flat.xyz: invalid point cloud = 36 points on one plane"),
        (
            "tilted.xyz",
            grid(&|a, b| (a, b, 0.05 + a)),
            vec!["--table-z", "0"],
            "tilted.xyz: invalid point cloud = 36 points on one tilted plane",
        ),
        ("low.xyz", grid(&|a, b| (a, b, 0.0)), vec!["--table-z", "0"], "low.xyz: invalid point cloud = highest point"),
        ("line.xyz", grid(&|a, _| (a, 2.0 * a, 3.0 * a)), vec![], "line.xyz: invalid point cloud = 36 points on one line"),
    ];
    for (name, body, extra, expected) in cases {
        let path = dir.join(name);
        fs::write(&path, body).unwrap();
        let mut args = vec!["fit", path.to_str().unwrap()];
        args.extend(extra);
        let o = graspbench(&args);
        let (out, err) = text(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {out}{err}");
        assert_eq!(err.lines().count(), 1, "{name}: one line: {err}");
        assert!(err.starts_with("error: "), "{name}: {err}");
        assert!(err.contains(expected), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    // A missing file and an unusable --table-z.
    let o = graspbench(&["fit", dir.join("absent.xyz").to_str().unwrap()]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("absent.xyz") && err.lines().count() == 1, "{err}");
    let flat = dir.join("flat.xyz");
    let o = graspbench(&["fit", flat.to_str().unwrap(), "--table-z", "nan"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("invalid table z = NaN") && err.lines().count() == 1, "{err}");
}

#[test]
fn shape_fit_command_has_help() {
    let o = graspbench(&["fit", "--help"]);
    assert!(o.status.success());
    let (out, _) = text(&o);
    assert!(out.contains("--table-z") && out.contains("--json"), "{out}");
}
