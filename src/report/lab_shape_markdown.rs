//! The laboratory report's section "With and without the section 4.1 shape attributes": per
//! object the learning condition's cumulative and last-window success both ways with the
//! paired difference, a sentence per object that follows the intervals, and the spool's
//! φ < 30° region both ways. Every sentence is generated from the numbers.

use super::lab_figures::{display_name, lab_figure_stem};
use super::wording::{lab_pairing, signed_interval, verdict_of, Verdict};
use crate::experiment::{LabObjectSummary, LabSummary, PairedDifference, PhiRegion, ShapeComparison};
use crate::stats::simultaneous_from_ci95;
use std::fmt::Write as _;

/// The section's title, as the report heads it.
pub const SHAPE_SECTION: &str = "With and without the section 4.1 shape attributes";

fn region(r: PhiRegion) -> String {
    if r.trials == 0 {
        "n/a (no trials)".into()
    } else {
        format!("{:.0}% ({} of {})", 100.0 * r.rate(), r.successes, r.trials)
    }
}

/// `0.62 → 0.61, −0.01 [−0.05, +0.03]`: without, with, and the paired difference.
fn paired_cell(p: &PairedDifference) -> String {
    format!("{:.2} → {:.2}, {:+.2} {}", p.without, p.with, p.difference, signed_interval(p.difference_ci95))
}

/// What a paired difference's interval says of `what` ("the cumulative success"), in words.
fn effect(what: &str, p: &PairedDifference) -> String {
    let ci = signed_interval(p.difference_ci95);
    if p.difference_ci95 == [0.0, 0.0] {
        return format!("no difference in {what} in any run (every per-run difference is zero)");
    }
    match verdict_of(p.difference_ci95) {
        Verdict::LearningBetter => format!("the shape attributes raise {what} by {:+.2} (95% interval {ci}, above zero)", p.difference),
        Verdict::RandomBetter => format!("the shape attributes lower {what} by {:+.2} (95% interval {ci}, below zero)", p.difference),
        Verdict::NotSignificant => format!("no detectable difference in {what} ({:+.2}, 95% interval {ci} includes zero)", p.difference),
        Verdict::Unknown => format!("{what} cannot be compared (too few runs for an interval)"),
    }
}

/// The sentence for one object: whether the shape attributes change its learning. Each
/// measure (the cumulative and the last-window success) is described by its paired 95%
/// interval; the conclusion rests on the simultaneous (Bonferroni) intervals over the
/// section's `comparisons` intervals (two per object), since among a dozen 95% intervals one
/// excludes zero by chance about half the time.
pub fn shape_sentence(c: &ShapeComparison, comparisons: usize) -> String {
    let cumulative = effect("the cumulative success", &c.cumulative);
    let last = effect("the last window's hit rate", &c.final_hit_rate);
    let both = [c.cumulative.difference_ci95, c.final_hit_rate.difference_ci95];
    let simultaneous = both.map(|ci| simultaneous_from_ci95(ci, c.runs, comparisons.max(1), 0.05));
    let conclusion = if both.iter().any(|&ci| verdict_of(ci) == Verdict::Unknown) {
        "too few runs to tell".to_string()
    } else if let Some(ci) = simultaneous.iter().flatten().find(|&&ci| verdict_of(ci) != Verdict::NotSignificant && ci[0] != ci[1]) {
        format!(
            "the extra attributes change learning on this object (simultaneous 95% interval over the section's {comparisons} intervals {}, excluding zero)",
            signed_interval(*ci)
        )
    } else if both.iter().any(|&ci| verdict_of(ci) != Verdict::NotSignificant && ci != [0.0, 0.0]) {
        let widened: Vec<String> = simultaneous.iter().flatten().map(|&ci| signed_interval(ci)).collect();
        format!(
            "no change in learning is shown, as the simultaneous 95% intervals over the section's {comparisons} intervals, {}, include zero (among {comparisons} intervals at 95% one excludes zero by chance often)",
            widened.join(" and ")
        )
    } else {
        "the extra attributes do not detectably change learning on this object".to_string()
    };
    format!("{cumulative}; {last}: {conclusion}.")
}

/// The sentence on the spool's low-elevation region both ways: whether the learner with the
/// shape attributes concentrates on φ below the limit more or less than without.
pub fn low_phi_sentence(c: &ShapeComparison) -> String {
    let l = &c.low_phi;
    let share = &l.late_share;
    let ci = signed_interval(share.difference_ci95);
    let verdict = match verdict_of(share.difference_ci95) {
        Verdict::LearningBetter => format!("with the shape attributes the learner keeps more of its late attempts below {:.0}° (95% interval {ci}, above zero)", l.limit_deg),
        Verdict::RandomBetter => format!("with the shape attributes the learner keeps fewer of its late attempts below {:.0}° (95% interval {ci}, below zero)", l.limit_deg),
        Verdict::NotSignificant => format!("the shape attributes do not detectably move the learner towards or away from the low approaches (95% interval {ci} includes zero)"),
        Verdict::Unknown => "too few runs to compare the shares".into(),
    };
    format!(
        "In trials {} to the last of each run the learner chose φ < {:.0}° in {:.0}% of its attempts without the shape attributes and {:.0}% with them (paired difference {:+.2}): {verdict}.",
        l.late_from_trial + 1,
        l.limit_deg,
        100.0 * share.without,
        100.0 * share.with,
        share.difference
    )
}

/// Writes the section (nothing where no object has the comparison). `files` are the figure
/// files written beside the report.
pub fn write_shape_comparison(md: &mut String, objects: &[(&str, &LabObjectSummary)], files: &[String], summary: &LabSummary) {
    let compared: Vec<(&str, &ShapeComparison)> =
        objects.iter().filter_map(|(n, o)| o.shape_comparison.as_ref().map(|c| (*n, c))).collect();
    let Some(&(_, first)) = compared.first() else { return };
    let _ = writeln!(md, "## {SHAPE_SECTION}\n");
    let _ = writeln!(
        md,
        "A third condition, `{}`, runs the learning condition again with the scan's ε1, ε2 and concavity measure beside h, w and l in its percept (the `lab-shape-v1` percept; the paper's section 4.1 asks for such attributes). {} They also start their learner streams from the same seed, so the extents in their percepts are the same trial by trial{}. Their actions, and so their outcomes, part as soon as the two trees differ: the pairing is by run, not by trial.\n",
        first.with,
        lab_pairing(&format!("`{}`", first.with), &format!("`{}`", first.without), first.runs),
        match compared.iter().fold((0, 0), |(s, n), (_, c)| (s + c.same_extents_trials, n + c.paired_trials)) {
            (_, 0) => String::new(),
            (same, n) => format!(" (here {same} of the {n} paired trials saw bit-identical extents)"),
        },
    );
    let _ = writeln!(
        md,
        "| object | cumulative: without → with, difference [95%] | last {}-trial window: without → with, difference [95%] | same action in both | concavity seen: mean, sd within a run |",
        summary.window
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for &(name, c) in &compared {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} of {} trials | {:.3}, {:.3} |",
            display_name(name),
            paired_cell(&c.cumulative),
            paired_cell(&c.final_hit_rate),
            c.same_action_trials,
            c.paired_trials,
            c.shape_mean[2],
            c.shape_within_run_sd[2]
        );
    }
    md.push('\n');
    for &(name, c) in &compared {
        let _ = writeln!(md, "- **{}**: {}", display_name(name), shape_sentence(c, 2 * compared.len()));
    }
    md.push('\n');
    let (most, least) = spread_range(&compared);
    let _ = writeln!(
        md,
        "Each run of this protocol (the paper's) grasps one object, so within a run the shape attributes vary only with the scan: the concavity's standard deviation within a run is {least:.3} to {most:.3} across the objects, against means from {:.3} to {:.3}. The tree can use them only by splitting on that variation; the paper's concern in section 3.3, generalising from one object to others with similar extents but another shape, needs objects mixed within a run, which this experiment does not test.\n",
        compared.iter().map(|(_, c)| c.shape_mean[2]).fold(f64::INFINITY, f64::min),
        compared.iter().map(|(_, c)| c.shape_mean[2]).fold(f64::NEG_INFINITY, f64::max)
    );
    if let Some(&(_, spool)) = compared.iter().find(|(n, _)| *n == "spool") {
        write_spool_both_ways(md, spool);
    }
    write_shape_figures(md, &compared, files);
}

/// The largest and the smallest mean within-run concavity sd among `compared`.
fn spread_range(compared: &[(&str, &ShapeComparison)]) -> (f64, f64) {
    let sds = compared.iter().map(|(_, c)| c.shape_within_run_sd[2]);
    (sds.clone().fold(f64::NEG_INFINITY, f64::max), sds.fold(f64::INFINITY, f64::min))
}

fn write_spool_both_ways(md: &mut String, c: &ShapeComparison) {
    let l = &c.low_phi;
    let _ = writeln!(md, "### The spool's φ < {:.0}° region both ways\n", l.limit_deg);
    let _ = writeln!(
        md,
        "The paper finds that on the spool the learner picks out φ < {0:.0}°, approaches that avoid the end caps, and argues that the superquadric cannot describe the concavity that makes it so (section 3.3) and that richer attributes are needed (section 4.1). Here, every run pooled, approaches at φ < {0:.0}° succeeded in {1} of trials and those at φ ≥ {0:.0}° in {2} without the shape attributes; with them, {3} and {4}. {5}\n",
        l.limit_deg,
        region(l.without_below),
        region(l.without_above),
        region(l.with_below),
        region(l.with_above),
        low_phi_sentence(c)
    );
}

fn write_shape_figures(md: &mut String, compared: &[(&str, &ShapeComparison)], files: &[String]) {
    let figures: Vec<(&str, String)> = compared
        .iter()
        .map(|(n, _)| (*n, format!("{}_shape_hit_rate.svg", lab_figure_stem(n))))
        .filter(|(_, f)| files.contains(f))
        .collect();
    if figures.is_empty() {
        return;
    }
    let _ = writeln!(md, "### Figures: the learner's hit rate with and without the shape attributes\n");
    for (name, f) in figures {
        let _ = writeln!(md, "{}:\n\n![{f}]({f})\n", display_name(name));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{LowPhiComparison, LOW_PHI_LIMIT_DEG};

    fn paired(without: f64, with: f64, ci: [f64; 2]) -> PairedDifference {
        PairedDifference { without, with, difference: with - without, difference_ci95: ci }
    }

    /// A made-up comparison: cumulative and last-window differences with the given intervals,
    /// and the late share below 30° going from 0.46 to `late_with` with interval `late_ci`.
    fn comparison(cumulative_ci: [f64; 2], final_ci: [f64; 2], late_with: f64, late_ci: [f64; 2]) -> ShapeComparison {
        let mid = |ci: [f64; 2]| (ci[0] + ci[1]) / 2.0;
        let region = PhiRegion { successes: 3, trials: 6 };
        ShapeComparison {
            without: "ie_id3".into(),
            with: "ie_id3_shape".into(),
            runs: 20,
            cumulative: paired(0.60, 0.60 + mid(cumulative_ci), cumulative_ci),
            final_hit_rate: paired(0.80, 0.80 + mid(final_ci), final_ci),
            low_phi: LowPhiComparison {
                limit_deg: LOW_PHI_LIMIT_DEG,
                late_from_trial: 20,
                late_share: paired(0.46, late_with, late_ci),
                without_below: region,
                without_above: region,
                with_below: region,
                with_above: PhiRegion::default(),
            },
            shape_mean: [0.5, 1.0, 0.3],
            shape_sd: [0.1, 0.1, 0.01],
            shape_within_run_sd: [0.1, 0.1, 0.01],
            paired_trials: 600,
            same_extents_trials: 600,
            same_action_trials: 12,
        }
    }

    #[test]
    fn no_detectable_difference_where_both_intervals_cover_zero() {
        let s = shape_sentence(&comparison([-0.05, 0.03], [-0.10, 0.08], 0.46, [-0.1, 0.1]), 12);
        assert!(s.contains("no detectable difference in the cumulative success (-0.01, 95% interval [-0.05, +0.03] includes zero)"), "{s}");
        assert!(s.contains("no detectable difference in the last window's hit rate"), "{s}");
        assert!(s.ends_with("the extra attributes do not detectably change learning on this object."), "{s}");
    }

    #[test]
    fn a_change_is_claimed_only_where_the_simultaneous_interval_excludes_zero() {
        // 20 runs: the simultaneous interval over 12 is about 1.53 times as wide as the 95%
        // one (t(1 − 0.05/24, 19) / t(0.975, 19)), so [+0.10, +0.20] stays above zero.
        let strong = comparison([0.10, 0.20], [-0.10, 0.08], 0.46, [-0.1, 0.1]);
        let up = shape_sentence(&strong, 12);
        assert!(
            up.contains("the shape attributes raise the cumulative success by +0.15 (95% interval [+0.10, +0.20], above zero)"),
            "{up}"
        );
        let widened = simultaneous_from_ci95([0.10, 0.20], 20, 12, 0.05).unwrap();
        assert!(widened[0] > 0.0 && widened[1] - widened[0] > 1.5 * 0.10, "{widened:?}");
        assert!(
            up.ends_with(&format!(
                "the extra attributes change learning on this object (simultaneous 95% interval over the section's 12 intervals {}, excluding zero).",
                signed_interval(widened)
            )),
            "{up}"
        );
        // With one comparison the simultaneous interval is the 95% one.
        assert!(shape_sentence(&strong, 1).contains("the section's 1 intervals [+0.10, +0.20], excluding zero"));
        let down = shape_sentence(&comparison([-0.05, 0.03], [-0.30, -0.14], 0.46, [-0.1, 0.1]), 12);
        assert!(
            down.contains("the shape attributes lower the last window's hit rate by -0.22 (95% interval [-0.30, -0.14], below zero)"),
            "{down}"
        );
        assert!(down.contains("the extra attributes change learning on this object"), "{down}");
        let zero = shape_sentence(&comparison([0.0, 0.0], [-0.10, 0.08], 0.46, [-0.1, 0.1]), 12);
        assert!(zero.starts_with("no difference in the cumulative success in any run"), "{zero}");
        assert!(zero.ends_with("the extra attributes do not detectably change learning on this object."), "{zero}");
        let unknown = shape_sentence(&comparison([f64::NAN, f64::NAN], [f64::NAN, f64::NAN], 0.46, [-0.1, 0.1]), 12);
        assert!(unknown.ends_with("too few runs to tell."), "{unknown}");
    }

    #[test]
    fn one_interval_of_twelve_barely_excluding_zero_is_no_claim() {
        // The reference run's screwdriver: cumulative [−0.029, −0.001], last window
        // [−0.05, +0.00], 20 paired runs, 12 intervals in the section.
        let s = shape_sentence(&comparison([-0.029, -0.001], [-0.05, 0.004], 0.46, [-0.1, 0.1]), 12);
        assert!(
            s.contains("the shape attributes lower the cumulative success by ") && s.contains("(95% interval [-0.03, -0.00], below zero)"),
            "{s}"
        );
        assert!(!s.contains("change learning on this object"), "{s}");
        let widened = simultaneous_from_ci95([-0.029, -0.001], 20, 12, 0.05).unwrap();
        assert!(widened[0] < 0.0 && widened[1] > 0.0, "{widened:?}");
        assert!(
            s.contains(&format!(
                "no change in learning is shown, as the simultaneous 95% intervals over the section's 12 intervals, {} and",
                signed_interval(widened)
            )),
            "{s}"
        );
    }

    #[test]
    fn the_low_phi_sentence_follows_the_paired_share() {
        let same = low_phi_sentence(&comparison([-0.05, 0.03], [-0.1, 0.1], 0.43, [-0.12, 0.06]));
        assert!(same.starts_with("In trials 21 to the last of each run the learner chose φ < 30° in 46% of its attempts without the shape attributes and 43% with them"), "{same}");
        assert!(same.contains("do not detectably move the learner"), "{same}");
        let more = low_phi_sentence(&comparison([-0.05, 0.03], [-0.1, 0.1], 0.70, [0.10, 0.38]));
        assert!(more.contains("keeps more of its late attempts below 30° (95% interval [+0.10, +0.38], above zero)"), "{more}");
        let fewer = low_phi_sentence(&comparison([-0.05, 0.03], [-0.1, 0.1], 0.20, [-0.40, -0.12]));
        assert!(fewer.contains("keeps fewer of its late attempts below 30°"), "{fewer}");
    }

    #[test]
    fn the_report_has_the_section_with_a_sentence_per_object_from_the_summary() {
        use crate::report::lab_figures::tests::{synthetic_summary, synthetic_trials, SIX};
        let trials = synthetic_trials(&SIX, 6, 30, 1.0);
        let summary = synthetic_summary(&SIX, &trials, 6, 30, 10);
        let md = crate::report::lab_report(&summary, &trials, &[]);
        assert!(md.contains(&format!("## {SHAPE_SECTION}")), "{md}");
        assert!(md.contains("6 objects × 3 conditions"), "{md}");
        for name in SIX {
            let c = summary.objects[name].shape_comparison.as_ref().unwrap();
            let line = format!("- **{}**: {}", display_name(name), shape_sentence(c, 2 * SIX.len()));
            assert!(md.contains(&line), "{name}: {line}");
        }
        let spool = summary.objects["spool"].shape_comparison.as_ref().unwrap();
        assert!(md.contains(&low_phi_sentence(spool)));
        // Without the comparison the section is left out.
        let mut off = summary.clone();
        off.objects.values_mut().for_each(|o| o.shape_comparison = None);
        assert!(!crate::report::lab_report(&off, &trials, &[]).contains(SHAPE_SECTION));
    }

    #[test]
    fn the_spool_region_both_ways_is_written_from_the_counts() {
        let c = comparison([-0.05, 0.03], [-0.1, 0.1], 0.43, [-0.12, 0.06]);
        let mut md = String::new();
        write_spool_both_ways(&mut md, &c);
        assert!(md.contains("without the shape attributes; with them, 50% (3 of 6) and n/a (no trials)."), "{md}");
    }
}
