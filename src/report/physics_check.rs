//! The physics check's files: `REPORT.md` (each test against its closed-form answer, beside
//! another engine's numbers on the same tests when given) and the figures
//! `physics_check.svg`/`.png` (measured over predicted, per test) and `slip.svg`/`.png` (the
//! load test's slip against the fraction of the limit). Pure functions of the results.

use super::plot::draw::write_both;
use super::plot::model::{Figure, IntervalFigure, IntervalRow, LegendEntry, Mark, INK, MID_GRAY, VERMILLION};
use crate::error::Result;
use crate::experiment::physics_check::{EngineResults, PhysicsCheck, ReviewTests};
use std::fmt::Write as _;
use std::path::Path;

/// `REPORT.md` of the physics check; `other` is another engine's run of the same tests
/// (MuJoCo's, from `benches/mujoco/physics_check.py`), `scene` names the scene file.
pub fn physics_check_report(check: &PhysicsCheck, other: Option<&EngineResults>, scene: &str, wall_s: f64) -> String {
    let mut md = String::new();
    let criteria = check.check();
    let passed = criteria.iter().filter(|c| c.pass).count();
    let _ = writeln!(md, "# Contact physics against closed-form answers\n");
    let _ = writeln!(
        md,
        "Scene `{scene}`; a {}×{}×{} mm box (h×w×l) grasped from above by the free gripper; {} bisection steps per threshold; {:.1} s wall.\n",
        crate::experiment::physics_check::TEST_BOX_MM[0],
        crate::experiment::physics_check::TEST_BOX_MM[1],
        crate::experiment::physics_check::TEST_BOX_MM[2],
        check.config.bisect_steps,
        wall_s
    );
    let _ = writeln!(md, "**{passed} of {} criteria hold.**\n", criteria.len());
    let _ = writeln!(md, "| criterion | measured | holds |\n|---|---|---|");
    for c in &criteria {
        let _ = writeln!(md, "| {} | {} | {} |", c.name, c.detail, if c.pass { "yes" } else { "**no**" });
    }
    md.push('\n');
    load_section(&mut md, check, other);
    incline_section(&mut md, check, other);
    grip_section(&mut md, check, other);
    rotation_section(&mut md, check, other);
    if let Some(review) = &check.review {
        review_section(&mut md, review);
    }
    md
}

/// The tests of issue 31 (a scene with a `[physics]` table): readouts, drift, settle, friction.
fn review_section(md: &mut String, r: &ReviewTests) {
    let _ = writeln!(
        md,
        "## The reviewer's tests: readouts, drift, settle and friction
"
    );
    let _ = writeln!(
        md,
        "Objects grasped by the free gripper with the scene's grip, read from the solved contacts.
"
    );
    table_head(
        md,
        &["object", "θ, φ (°)", "outcome", "left (N)", "right (N)", "commanded (N)", "jaws' drift in the hold (mm/s)", "slip (mm)"],
    );
    for g in r.readouts.iter().chain(&r.drift) {
        let _ = writeln!(
            md,
            "| {} | {}, {} | {} | {:.3} | {:.3} | {} | {:.3} | {:.2} |",
            g.object,
            g.theta_phi_deg[0],
            g.theta_phi_deg[1],
            g.outcome,
            g.readout_n[0],
            g.readout_n[1],
            g.commanded_n,
            g.jaw_drift_mm_s,
            g.slip_mm
        );
    }
    let s = &r.settle;
    let _ = writeln!(
        md,
        "
A lying `{}` came to rest after {:.3} s (cap {} s); before the close it moved {:.3} mm in the trial with the glide ({} glided steps, {}) and {:.3} mm with every tick stepped ({}).
",
        s.object, s.settle_s, s.max_settle_s, s.moved_before_close_mm[0], s.glided_steps, s.outcomes[0], s.moved_before_close_mm[1], s.outcomes[1]
    );
    table_head(md, &["box μ", "combined μ", "Coulomb (kg)", "threshold (kg)", "bracket (kg)"]);
    for f in &r.friction {
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3} | {:.3} | [{:.3}, {:.3}] |",
            f.object_mu, f.combined_mu, f.coulomb_kg, f.threshold_kg, f.bracket_kg[0], f.bracket_kg[1]
        );
    }
    md.push('\n');
}

/// A markdown table's header row and its separator.
fn table_head(md: &mut String, columns: &[&str]) {
    let _ = writeln!(md, "| {} |", columns.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(columns.len()));
}

fn engine_name(other: Option<&EngineResults>) -> String {
    other.map_or_else(|| "other engine".to_string(), |o| o.engine.clone())
}

fn load_section(md: &mut String, check: &PhysicsCheck, other: Option<&EngineResults>) {
    let l = &check.load;
    let _ = writeln!(md, "## Load: the drop threshold and the slip\n");
    let _ = writeln!(
        md,
        "Grip {} N per finger, μ = {} (pad and box combined by rapier's Max rule), lift with a trapezoidal velocity profile of peak acceleration a = {} m/s². Coulomb: m = μ·(F₁ + F₂)/(g + a) = **{:.3} kg** ({:.3} kg at rest). Held means `Success` with the box lifted at least half the lift and slipped less than 5 mm in the grasp (over the limit the box slips while the lift accelerates and is caught again as it slows).\n",
        l.grip_n, l.mu, l.lift_accel_m_s2, l.coulomb_kg, l.coulomb_rest_kg
    );
    table_head(md, &["engine", "limit (kg)", "threshold (kg)", "bracket (kg)", "of the limit"]);
    let _ = writeln!(
        md,
        "| rapier (graspbench) | {:.3} | {:.3} | [{:.3}, {:.3}] | {:.1}% |",
        l.coulomb_kg,
        l.threshold_kg,
        l.bracket_kg[0],
        l.bracket_kg[1],
        100.0 * l.threshold_kg / l.coulomb_kg
    );
    if let Some(o) = other.and_then(|o| o.load.as_ref()) {
        let _ = writeln!(
            md,
            "| {} | {:.3} | {:.3} | [{:.3}, {:.3}] | {:.1}% |",
            engine_name(other),
            o.coulomb_kg,
            o.threshold_kg,
            o.bracket_kg[0],
            o.bracket_kg[1],
            100.0 * o.threshold_kg / o.coulomb_kg
        );
    }
    let _ =
        writeln!(md, "\nSlip of the box relative to the fingers from the end of the close, at fractions of each engine's limit (mm):\n");
    let them = engine_name(other);
    table_head(
        md,
        &[
            "fraction",
            "mass (kg)",
            "outcome",
            "lift slip",
            "slip at the check",
            &format!("{them} lift slip"),
            &format!("{them} slip at the check"),
        ],
    );
    for s in &l.slips {
        let theirs = other.and_then(|o| o.load.as_ref()).and_then(|o| o.slips.iter().find(|t| (t.fraction - s.fraction).abs() < 1e-9));
        let cell = |v: Option<f64>| v.map_or_else(|| "–".to_string(), |v| format!("{v:.2}"));
        let _ = writeln!(
            md,
            "| {:.2} | {:.3} | {} | {:.2} | {:.2} | {} | {} |",
            s.fraction,
            s.mass_kg,
            s.outcome,
            s.lift_slip_mm,
            s.total_slip_mm,
            cell(theirs.map(|t| t.lift_slip_mm)),
            cell(theirs.map(|t| t.total_slip_mm))
        );
    }
    if !l.step_slips.is_empty() {
        let _ = writeln!(
            md,
            "\nWhere the creep came from: the same masses lifted with a velocity step (0 to the lift speed within one step, the lift before its trapezoidal profile). The box slips while friction accelerates it to the fingers' speed, by about v²/(2·(μ·(F₁ + F₂)/m − g)), and partly back when the lift stops:\n"
        );
        table_head(md, &["fraction", "mass (kg)", "outcome", "lift slip (mm)", "slip at the check (mm)"]);
        for s in &l.step_slips {
            let _ =
                writeln!(md, "| {:.2} | {:.3} | {} | {:.2} | {:.2} |", s.fraction, s.mass_kg, s.outcome, s.lift_slip_mm, s.total_slip_mm);
        }
    }
    md.push('\n');
}

fn incline_section(md: &mut String, check: &PhysicsCheck, other: Option<&EngineResults>) {
    let _ = writeln!(md, "## Incline: the sliding angle against atan μ\n");
    let _ = writeln!(
        md,
        "The box on a fixed slab (both of friction μ, so rapier's Average rule gives μ); gravity turns at 20°/s to the tilt and holds it 1 s; slid means it moved more than 1 mm.\n"
    );
    let _ = writeln!(
        md,
        "| μ | atan μ (°) | slides at (°) | bracket (°) | creep at the largest held tilt (mm) | {} slides at (°) |",
        engine_name(other)
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for r in &check.incline {
        let theirs = other
            .and_then(|o| o.incline.iter().find(|t| (t.mu - r.mu).abs() < 1e-9))
            .map_or("–".to_string(), |t| format!("{:.2}", t.slide_deg));
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.2} | [{:.2}, {:.2}] | {:.3} | {theirs} |",
            r.mu, r.predicted_deg, r.slide_deg, r.bracket_deg[0], r.bracket_deg[1], r.creep_mm
        );
    }
    md.push('\n');
}

fn grip_section(md: &mut String, check: &PhysicsCheck, other: Option<&EngineResults>) {
    let _ = writeln!(md, "## Grip: the finger-force readout and the resting force\n");
    let them = engine_name(other);
    table_head(md, &["commanded (N)", "outcome", "left (N)", "right (N)", &format!("{them} left (N)"), &format!("{them} right (N)")]);
    for r in &check.grip {
        let theirs = other.and_then(|o| o.grip.iter().find(|t| (t.commanded_n - r.commanded_n).abs() < 1e-9));
        let cell = |k: usize| theirs.map_or("–".to_string(), |t| format!("{:.2}", t.readout_n[k]));
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.2} | {} | {} |",
            r.commanded_n,
            r.outcome,
            r.readout_n[0],
            r.readout_n[1],
            cell(0),
            cell(1)
        );
    }
    let _ = writeln!(md, "\nA box resting on the pad (settled 1.5 s): its contact force against m·g.\n");
    let _ = writeln!(md, "| mass (kg) | m·g (N) | contact force (N) | error |\n|---|---|---|---|");
    for r in &check.rest {
        let _ =
            writeln!(md, "| {} | {:.4} | {:.4} | {:+.2}% |", r.mass_kg, r.weight_n, r.contact_n, 100.0 * (r.contact_n / r.weight_n - 1.0));
    }
    md.push('\n');
}

fn rotation_section(md: &mut String, check: &PhysicsCheck, other: Option<&EngineResults>) {
    let r = &check.rotation;
    let _ = writeln!(md, "## Rotation: a torque about the closing axis\n");
    let _ = writeln!(
        md,
        "The grasp aims {:.0} mm along the box's length from its centre of mass, so gravity and the lift's acceleration turn it about the closing axis with m·(g + a)·d. \
The model assumed is rapier's `Simplified` friction: one tangential row per manifold limited by μ·N, and a twist row limited by μ·Σ Nₖ·dₖ (dₖ: each contact point's distance from the friction centre), independent of each other. \
A pad's patch on the box has its four corners as contact points, so the twist lever arm is the patch's half-diagonal, {:.1} mm, and the limit is m = μ·(F₁ + F₂)·r / ((g + a)·d) = **{:.3} kg**. \
A uniformly pressed patch (the continuum model, lever arm {:.1} mm) would give {:.3} kg. Held means lifted with the box turned less than {}° in the grasp.\n",
        r.offset_m * 1e3,
        r.twist_lever_m * 1e3,
        r.predicted_kg,
        r.continuum_lever_m * 1e3,
        r.continuum_kg,
        crate::experiment::physics_check::TURN_LIMIT_DEG
    );
    let _ =
        writeln!(md, "| engine | four-corner model (kg) | continuum patch (kg) | threshold (kg) | bracket (kg) |\n|---|---|---|---|---|");
    for (name, t) in std::iter::once(("rapier (graspbench)".to_string(), r))
        .chain(other.and_then(|o| o.rotation.as_ref()).map(|t| (engine_name(other), t)))
    {
        let _ = writeln!(
            md,
            "| {name} | {:.3} | {:.3} | {:.3} | [{:.3}, {:.3}] |",
            t.predicted_kg, t.continuum_kg, t.threshold_kg, t.bracket_kg[0], t.bracket_kg[1]
        );
    }
    md.push('\n');
}

/// The ratio figure's rows: every test's measured value over its closed-form answer, with
/// the bisection's bracket as the interval.
fn ratio_rows(check: &PhysicsCheck) -> Vec<IntervalRow> {
    let l = &check.load;
    let mut rows = vec![IntervalRow {
        label: format!("load: drop threshold ({:.2} kg)", l.coulomb_kg),
        value: l.threshold_kg / l.coulomb_kg,
        lo: l.bracket_kg[0] / l.coulomb_kg,
        hi: l.bracket_kg[1] / l.coulomb_kg,
        color: INK,
    }];
    for r in &check.incline {
        rows.push(IntervalRow {
            label: format!("incline: μ = {} ({:.1}°)", r.mu, r.predicted_deg),
            value: r.slide_deg / r.predicted_deg,
            lo: r.bracket_deg[0] / r.predicted_deg,
            hi: r.bracket_deg[1] / r.predicted_deg,
            color: INK,
        });
    }
    for r in &check.grip {
        let (lo, hi) = (r.readout_n[0].min(r.readout_n[1]), r.readout_n[0].max(r.readout_n[1]));
        rows.push(IntervalRow {
            label: format!("grip: {} N", r.commanded_n),
            value: 0.5 * (lo + hi) / r.commanded_n,
            lo: lo / r.commanded_n,
            hi: hi / r.commanded_n,
            color: MID_GRAY,
        });
    }
    for r in &check.rest {
        let v = r.contact_n / r.weight_n;
        rows.push(IntervalRow { label: format!("rest: {} kg", r.mass_kg), value: v, lo: v, hi: v, color: MID_GRAY });
    }
    let rot = &check.rotation;
    rows.push(IntervalRow {
        label: format!("rotation: {:.0} mm off ({:.2} kg)", rot.offset_m * 1e3, rot.predicted_kg),
        value: rot.threshold_kg / rot.predicted_kg,
        lo: rot.bracket_kg[0] / rot.predicted_kg,
        hi: rot.bracket_kg[1] / rot.predicted_kg,
        color: VERMILLION,
    });
    rows
}

/// Writes `physics_check.svg`/`.png` and `slip.svg`/`.png` into `dir`; returns their names.
pub fn write_physics_check_figures(dir: &Path, check: &PhysicsCheck, other: Option<&EngineResults>) -> Result<Vec<String>> {
    let rows = ratio_rows(check);
    let ratio = Figure::Intervals(IntervalFigure {
        title: "Contact physics: measured over the closed-form answer".into(),
        note: "bars: bisection bracket (thresholds) or the two fingers (grip); 1 = exact".into(),
        legend: vec![
            LegendEntry { label: "threshold".into(), mark: Mark::Dot(INK) },
            LegendEntry { label: "force readout".into(), mark: Mark::Dot(MID_GRAY) },
            LegendEntry { label: "torsion (rapier's twist model)".into(), mark: Mark::Dot(VERMILLION) },
        ],
        x_label: "measured / predicted".into(),
        x_range: 0.5..1.5,
        reference: Some(1.0),
        rows: rows.clone(),
    });
    let mut files = write_both(dir, "physics_check", (1000, 160 + 30 * rows.len() as u32), &ratio)?.to_vec();
    let mut slip_rows = Vec::new();
    for s in &check.load.slips {
        let (lo, hi) = (s.lift_slip_mm.min(s.total_slip_mm), s.lift_slip_mm.max(s.total_slip_mm));
        slip_rows.push(IntervalRow {
            label: format!("rapier: {:.0}% of the limit", 100.0 * s.fraction),
            value: s.total_slip_mm,
            lo,
            hi,
            color: INK,
        });
        if let Some(t) = other.and_then(|o| o.load.as_ref()).and_then(|o| o.slips.iter().find(|t| (t.fraction - s.fraction).abs() < 1e-9)) {
            let (lo, hi) = (t.lift_slip_mm.min(t.total_slip_mm), t.lift_slip_mm.max(t.total_slip_mm));
            slip_rows.push(IntervalRow {
                label: format!("{}: {:.0}%", engine_name(other), 100.0 * s.fraction),
                value: t.total_slip_mm,
                lo,
                hi,
                color: VERMILLION,
            });
        }
    }
    let top = slip_rows.iter().map(|r| r.hi).fold(2.0, f64::max);
    let slip = Figure::Intervals(IntervalFigure {
        title: "Slip of the held box relative to the fingers".into(),
        note: "dot: at the check; bar: from the end of the lift to the check".into(),
        legend: vec![
            LegendEntry { label: "rapier (graspbench)".into(), mark: Mark::Dot(INK) },
            LegendEntry { label: engine_name(other), mark: Mark::Dot(VERMILLION) },
        ],
        x_label: "slip, mm".into(),
        x_range: 0.0..top * 1.1,
        reference: Some(crate::experiment::physics_check::HALF_LIMIT_SLIP_MM),
        rows: slip_rows.clone(),
    });
    files.extend(write_both(dir, "slip", (1000, 160 + 30 * slip_rows.len().max(3) as u32), &slip)?);
    Ok(files)
}
