//! `REPORT.md` of the laboratory experiment (sections 3.2 and 3.3): our cumulative success
//! probabilities beside the paper's, why grasps failed, what the scanner perceived, the
//! figures, the comparison with and without section 4.1's shape attributes
//! ([`super::lab_shape_markdown`]), and prose generated from the numbers. A pure function of the summary and the
//! trials, so it can be regenerated from a run folder without re-running the trials.

use super::lab_figures::{display_name, lab_figure_stem, paper_figure};
use super::lab_shape_markdown::write_shape_comparison;
use super::wording::{claim_or_not_shown, interval, lab_pairing, percent, signed_interval, verdict_of, Verdict};
use crate::experiment::{percentile_rank, run_range95, student_t_interval, LabConditionSummary, LabObjectSummary, LabSummary, LabTrial};
use crate::oracle::Perception;
use crate::stats::difference95;
use std::collections::BTreeSet;
use std::fmt::Write as _;

/// The objects the paper reports only as "similar to the stapler".
const LIKE_THE_STAPLER: [&str; 2] = ["eraser", "screwdriver"];
/// The elevation the paper names as the spool's limit of success (φ < 30°).
const SPOOL_PHI_LIMIT_DEG: f64 = crate::experiment::LOW_PHI_LIMIT_DEG;

fn verdict(o: &LabObjectSummary) -> Verdict {
    verdict_of(o.difference_ci95)
}

/// The paper's column for `name`.
fn paper_cell(name: &str, o: &LabObjectSummary) -> String {
    match o.paper {
        Some([l, r]) => format!("{l:.2} / {r:.2}"),
        None if LIKE_THE_STAPLER.contains(&name) => "\"similar to the stapler\"".into(),
        None => "—".into(),
    }
}

/// The report of a laboratory run. `trials` are its per-trial rows (the spool's φ analysis
/// reads them; an empty slice leaves that analysis out), `files` the figure files written
/// beside the report (as [`super::write_lab_figures`] returns them).
pub fn lab_report(summary: &LabSummary, trials: &[LabTrial], files: &[String]) -> String {
    let mut md = String::new();
    let objects: Vec<(&str, &LabObjectSummary)> =
        summary.object_order.iter().filter_map(|n| summary.objects.get(n).map(|o| (n.as_str(), o))).collect();
    let _ = writeln!(md, "# Sections 3.2–3.3 laboratory experiment: IE-ID3 vs random approach, in physics\n");
    let resumed =
        if summary.resumed_jobs > 0 { format!(" ({} runs loaded from a checkpoint)", summary.resumed_jobs) } else { String::new() };
    let conditions = if objects.iter().any(|(_, o)| o.learning_shape.is_some()) { 3 } else { 2 };
    let total = if trials.is_empty() { summary.runs * summary.trials * conditions * objects.len() } else { trials.len() };
    let timing = if summary.merged_shards > 0 {
        format!(
            "they took {:.1} s wall summed over {} shards, {:.2} trials/s of that sum",
            summary.wall_s, summary.merged_shards, summary.trials_per_s
        )
    } else {
        format!(
            "those run in this session took {:.1} s wall, {:.2} trials/s on {} threads",
            summary.wall_s, summary.trials_per_s, summary.threads
        )
    };
    let _ = writeln!(
        md,
        "{} objects × {conditions} conditions × {} runs × {} trials, hit-rate window {} trials, seed {}; the learner perceived {}. {total} grasp trials{resumed}; {timing}.\n",
        objects.len(),
        summary.runs,
        summary.trials,
        summary.window,
        summary.seed,
        match summary.perception {
            Perception::Scan => "the extents of a laser scan before each trial, enclosed in the frame of a fitted superquadric",
            Perception::Truth => "the true extents (no scan)",
        },
    );
    write_cumulative(&mut md, &objects, summary);
    write_outcomes(&mut md, &objects);
    write_perception(&mut md, &objects);
    write_figures(&mut md, &objects, files, summary.window);
    write_agreement(&mut md, &objects, summary);
    if let Some(spool) = summary.objects.get("spool") {
        write_spool(&mut md, spool, trials, summary);
    }
    write_shape_comparison(&mut md, &objects, files, summary);
    md
}

fn write_cumulative(md: &mut String, objects: &[(&str, &LabObjectSummary)], summary: &LabSummary) {
    let _ = writeln!(md, "## Cumulative success probability\n");
    let _ = writeln!(
        md,
        "Successes over the {} trials of a run, mean over {} runs, with 95% Student-t intervals over runs. {}{}\n",
        summary.trials,
        summary.runs,
        lab_pairing("learning", "random", paired_runs(objects, summary.runs)),
        unpaired_note(objects)
    );
    let _ = writeln!(md, "| object | paper figure | learning (IE-ID3) | random | learning − random | paper: learning / random |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for &(name, o) in objects {
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} {} | {:.2} {} | {:+.2} {} | {} |",
            display_name(name),
            paper_figure(name).map_or("—".to_string(), |n| n.to_string()),
            o.learning.cumulative,
            interval(o.learning.ci95),
            o.random.cumulative,
            interval(o.random.ci95),
            o.difference,
            signed_interval(o.difference_ci95),
            paper_cell(name, o)
        );
    }
    let _ = writeln!(md, "\nDoes learning beat random (95% interval of the difference excluding zero)?\n");
    for &(name, o) in objects {
        let ci = signed_interval(o.difference_ci95);
        let line = match verdict(o) {
            Verdict::LearningBetter => format!("**yes**: learning beats random, {:+.2} with 95% interval {ci} above zero", o.difference),
            Verdict::RandomBetter => format!("**no, random is better**: {:+.2} with 95% interval {ci} below zero", o.difference),
            Verdict::NotSignificant => format!("**not shown**: {:+.2}, but the 95% interval {ci} includes zero", o.difference),
            Verdict::Unknown => format!("**cannot tell**: {:+.2}, no interval (too few runs)", o.difference),
        };
        let _ = writeln!(md, "- {}: {line}.", display_name(name));
    }
    md.push('\n');
}

/// Runs paired on every object (the fewest, where a run is missing from one condition).
fn paired_runs(objects: &[(&str, &LabObjectSummary)], runs: usize) -> usize {
    objects.iter().map(|(_, o)| (o.learning.per_run.len() + o.random.per_run.len() - o.unpaired_runs.len()) / 2).min().unwrap_or(runs)
}

/// Which runs were left out of the pairs, object by object (nothing where every run pairs).
fn unpaired_note(objects: &[(&str, &LabObjectSummary)]) -> String {
    let left: Vec<String> = objects
        .iter()
        .filter(|(_, o)| !o.unpaired_runs.is_empty())
        .map(|(n, o)| format!("{}: run {}", display_name(n), o.unpaired_runs.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")))
        .collect();
    if left.is_empty() {
        String::new()
    } else {
        format!(" Runs held by one condition only, left out of the difference: {}.", left.join("; "))
    }
}

fn write_outcomes(md: &mut String, objects: &[(&str, &LabObjectSummary)]) {
    let _ = writeln!(md, "## How the trials ended\n");
    let _ = writeln!(md, "Outcome counts over every run and trial; every outcome but `Success` is a failed grasp.\n");
    let mut names: BTreeSet<&str> = BTreeSet::new();
    for (_, o) in objects {
        names.extend(o.learning.outcomes.keys().chain(o.random.outcomes.keys()).map(String::as_str));
        names.extend(o.learning_shape.iter().flat_map(|c| c.outcomes.keys()).map(String::as_str));
    }
    // Success first, then the failure modes alphabetically.
    let columns: Vec<&str> =
        names.contains("Success").then_some("Success").into_iter().chain(names.iter().copied().filter(|n| *n != "Success")).collect();
    let _ = writeln!(md, "| object | condition | {} |", columns.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(" | "));
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(columns.len()));
    for &(name, o) in objects {
        for c in [Some(&o.learning), Some(&o.random), o.learning_shape.as_ref()].into_iter().flatten() {
            let counts: Vec<String> = columns.iter().map(|k| c.outcomes.get(*k).copied().unwrap_or(0).to_string()).collect();
            let _ = writeln!(md, "| {} | {} | {} |", display_name(name), condition_name(c), counts.join(" | "));
        }
    }
    md.push('\n');
}

fn condition_name(c: &LabConditionSummary) -> &str {
    match c.learner.as_str() {
        "ie_id3" => "IE-ID3",
        "ie_id3_shape" => "IE-ID3 + shape",
        other => other,
    }
}

fn or_dash(v: Option<f64>, decimals: usize) -> String {
    v.map_or("—".into(), |v| format!("{v:.decimals$}"))
}

fn write_perception(md: &mut String, objects: &[(&str, &LabObjectSummary)]) {
    let _ = writeln!(md, "## What the scanner perceived\n");
    let _ = writeln!(md, "The perceived extents, the enclosing extents of the cleaned scan points in the fitted frame (mean ± sd over every trial, and the sd in % of the true extent), against the object's true overall extents, mm; the median error of the perceived centroid (the centroid of the volume under the scanned surface) and of the w axis' direction; the trials whose superquadric fit failed (their percept was the points' enclosure in their principal frame). `graspbench paper perception` measures the same percept over yaws 0–90° and noise seeds.\n");
    let _ = writeln!(
        md,
        "| object | true h / w / l | seen h | seen w | seen l | spread h / w / l (%) | median centroid error (mm) | median yaw error (deg) | failed fits |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for &(name, o) in objects {
        let [h, w, l] = o.true_hwl_mm;
        let seen: Vec<String> = (0..3).map(|i| format!("{:.1} ± {:.1}", o.seen_hwl_mm[i], o.seen_hwl_sd_mm[i])).collect();
        let spread: Vec<String> = (0..3).map(|i| format!("{:.1}", 100.0 * o.seen_hwl_sd_mm[i] / o.true_hwl_mm[i])).collect();
        let _ = writeln!(
            md,
            "| {} | {h:.1} / {w:.1} / {l:.1} | {} | {} | {} | {} | {} | {} | {} |",
            display_name(name),
            seen[0],
            seen[1],
            seen[2],
            spread.join(" / "),
            or_dash(o.median_centroid_error_mm, 1),
            or_dash(o.median_yaw_error_deg, 1),
            o.fit_failures
        );
    }
    md.push('\n');
}

fn write_figures(md: &mut String, objects: &[(&str, &LabObjectSummary)], files: &[String], window: usize) {
    let _ = writeln!(md, "## Figures\n");
    let _ = writeln!(md, "(a) the hit rate over a sliding {window}-trial window with 95% bands; (b) the chosen (θ, φ), every run pooled, dots for successes and crosses for failures.\n");
    for &(name, _) in objects {
        let stem = lab_figure_stem(name);
        let mine: Vec<&String> = files.iter().filter(|f| f.starts_with(&format!("{stem}_")) && f.ends_with(".svg")).collect();
        if mine.is_empty() {
            continue;
        }
        let heading = match paper_figure(name) {
            Some(n) => format!("{} (paper figure {n})", display_name(name)),
            None => format!("{} (no figure in the paper)", display_name(name)),
        };
        let _ = writeln!(md, "### {heading}\n");
        for f in mine {
            let _ = writeln!(md, "![{f}]({f})\n");
        }
    }
}

/// Where the paper's single-run `value` lies among our single runs `runs`: its percentile
/// rank, and whether it falls inside the middle 95% of them (their 2.5–97.5 percentiles).
fn placed(value: f64, runs: &[f64]) -> String {
    let [lo, hi] = run_range95(runs);
    if runs.is_empty() || !(lo.is_finite() && hi.is_finite()) {
        return "no runs to compare with".into();
    }
    let rank = percentile_rank(value, runs);
    let place = if value > hi {
        "above the middle 95% of our runs"
    } else if value < lo {
        "below the middle 95% of our runs"
    } else {
        "within the middle 95% of our runs"
    };
    format!("{place}, [{lo:.2}, {hi:.2}]; {rank:.0}% of our runs lie below it")
}

fn write_agreement(md: &mut String, objects: &[(&str, &LabObjectSummary)], summary: &LabSummary) {
    let _ = writeln!(md, "## Where we agree with the paper and where not\n");
    let better: Vec<String> = objects.iter().filter(|(_, o)| verdict(o) == Verdict::LearningBetter).map(|(n, _)| display_name(n)).collect();
    let not: Vec<String> = objects.iter().filter(|(_, o)| verdict(o) != Verdict::LearningBetter).map(|(n, _)| display_name(n)).collect();
    let _ = write!(md, "The paper has learning well ahead of random on every object it reports. Here learning beats random with a 95% interval above zero on {} of {} objects", better.len(), objects.len());
    if !not.is_empty() {
        let _ = writeln!(md, "; on the {} this run does not confirm the paper.\n", and_list(&not));
    } else {
        let _ = writeln!(md, ", as in the paper.\n");
    }
    let _ = writeln!(
        md,
        "The paper reports one run per object, so its values are set against the spread of our single runs (the 2.5–97.5 percentiles of the per-run values, and the paper's percentile among them), not against the interval of our mean.\n"
    );
    let stapler = summary.objects.get("stapler");
    for &(name, o) in objects {
        let text = match (o.paper, stapler) {
            (Some([pl, pr]), _) => {
                let gap = pl - pr;
                let diffs: Vec<f64> = o.learning.per_run.iter().zip(&o.random.per_run).map(|(a, b)| a - b).collect();
                format!(
                    "learning {:.2} against the paper's {pl:.2} ({}); random {:.2} against {pr:.2} ({}); the gap {:+.2} against the paper's {gap:+.2} ({}).",
                    o.learning.cumulative,
                    placed(pl, &o.learning.per_run),
                    o.random.cumulative,
                    placed(pr, &o.random.per_run),
                    o.difference,
                    placed(gap, &diffs)
                )
            }
            (None, Some(s)) if LIKE_THE_STAPLER.contains(&name) => format!(
                "the paper says only \"similar to the stapler\". Learning {:.2} {} against our stapler's {:.2} {}: {}; the verdict on learning vs random is {} the stapler's.",
                o.learning.cumulative,
                interval(o.learning.ci95),
                s.learning.cumulative,
                interval(s.learning.ci95),
                like_the_stapler(o, s),
                if verdict(o) == verdict(s) { "the same as" } else { "not the same as" }
            ),
            _ => "not in the paper's numbers.".into(),
        };
        let _ = writeln!(md, "- **{}**: {text} {}", display_name(name), curve_shape(&o.learning, &o.random));
    }
    md.push('\n');
}

/// Whether learning on `o` differs from learning on the stapler `s`, from the interval of
/// the difference itself (two-sample Student-t over runs: runs on two objects do not pair),
/// never from whether the two objects' own intervals overlap.
fn like_the_stapler(o: &LabObjectSummary, s: &LabObjectSummary) -> String {
    let (lo, hi) = student_t_interval(&o.learning.per_run, &s.learning.per_run, 0.05);
    let d = o.learning.cumulative - s.learning.cumulative;
    let what = claim_or_not_shown(
        [lo, hi],
        "learning succeeds more often than on the stapler, so not similar",
        "learning succeeds less often than on the stapler, so not similar",
        "no difference from the stapler is shown",
    );
    format!("the difference {d:+.2} (two-sample Student-t over runs, the objects' runs do not pair): {what}")
}

/// "a", "a and b", "a, b and c".
fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// How the learning curve moved from its first to its last window, against random's.
fn curve_shape(learning: &LabConditionSummary, random: &LabConditionSummary) -> String {
    let ends = |c: &LabConditionSummary| c.hit_rate.first().copied().zip(c.hit_rate.last().copied());
    match (ends(learning), ends(random)) {
        (Some((a, b)), Some((ra, rb))) => {
            let trend = if b > a + 0.05 {
                "rises"
            } else if b < a - 0.05 {
                "falls"
            } else {
                "stays level"
            };
            format!("The learning hit rate {trend} from {a:.2} in the first window to {b:.2} in the last (random: {ra:.2} to {rb:.2}).")
        }
        _ => String::new(),
    }
}

/// Successes and trials of a set of trials.
#[derive(Debug, Clone, Copy, Default)]
struct Tally {
    ok: usize,
    n: usize,
}

impl Tally {
    fn of<'a>(trials: impl Iterator<Item = &'a LabTrial>) -> Self {
        trials.fold(Tally::default(), |t, x| Tally { ok: t.ok + usize::from(x.success), n: t.n + 1 })
    }

    fn rate(self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            self.ok as f64 / self.n as f64
        }
    }

    fn text(self) -> String {
        format!("{} ({} of {})", percent(self.ok, self.n), self.ok, self.n)
    }
}

fn write_spool(md: &mut String, spool: &LabObjectSummary, trials: &[LabTrial], summary: &LabSummary) {
    let _ = writeln!(md, "## The spool\n");
    let [h, w, l] = spool.true_hwl_mm;
    let [sh, sw, sl] = spool.seen_hwl_mm;
    // What the fit made of the concavity: did it span the end caps, or follow the core?
    let covers = sw >= 0.9 * w && sl >= 0.9 * l;
    let fit_text = if covers {
        "The superquadric is convex and follows the core, but the percept encloses the scanned points, so its extents cover the end caps"
    } else {
        "The percept falls short of the end caps here, so it understates the object's overall extents"
    };
    let _ = writeln!(
        md,
        "The spool's end caps are wider than the core between them. {fit_text}: we perceive h / w / l = {sh:.1} / {sw:.1} / {sl:.1} mm against true overall extents of {h:.1} / {w:.1} / {l:.1} mm; with the paper's three extents nothing in the percept tells the learner about the step between caps and core (the `lab-shape-v1` task adds a concavity measure that does). The paper finds that the learner nevertheless picks out φ < 30°, avoiding approaches that hit an end cap, the main cause of its failures on this object.\n"
    );
    // The paper's two conditions (the shape condition has a section of its own).
    let paper_conditions = |t: &&LabTrial| t.condition == spool.learning.learner || t.condition == spool.random.learner;
    let mine: Vec<&LabTrial> = trials.iter().filter(|t| t.object == "spool").filter(paper_conditions).collect();
    if mine.is_empty() {
        let _ = writeln!(md, "No per-trial rows were given, so the split by φ is not computed here.\n");
        return;
    }
    let limit = SPOOL_PHI_LIMIT_DEG;
    let low = |t: &&&LabTrial| t.phi_deg < limit;
    let below = Tally::of(mine.iter().filter(low).copied());
    let above = Tally::of(mine.iter().filter(|t| !low(t)).copied());
    let random: Vec<&LabTrial> = mine.iter().copied().filter(|t| t.condition == spool.random.learner).collect();
    let r_below = Tally::of(random.iter().filter(low).copied());
    let r_above = Tally::of(random.iter().filter(|t| !low(t)).copied());
    let _ = write!(
        md,
        "Both conditions pooled, approaches at φ < {limit:.0}° succeeded in {} of trials and those at φ ≥ {limit:.0}° in {}; under random approach alone, which spreads φ evenly, {} against {}. ",
        below.text(),
        above.text(),
        r_below.text(),
        r_above.text()
    );
    // Judge on random approach alone: the learner's own choices are not spread evenly.
    let _ = writeln!(md, "{}", low_against_high(r_below, r_above));
    write_spool_failures(md, &mine);
    // Did the learner concentrate below the limit in the last third of its runs?
    let late = (summary.trials * 2 / 3) as u32;
    let share = |key: &str| {
        let late: Vec<&&LabTrial> = mine.iter().filter(|t| t.condition == key && t.trial >= late).collect();
        (late.iter().filter(|t| t.phi_deg < limit).count(), late.len())
    };
    let (lo_l, n_l) = share(&spool.learning.learner);
    let (lo_r, n_r) = share(&spool.random.learner);
    let concentrated = n_l > 0 && n_r > 0 && (lo_l as f64 / n_l as f64) > (lo_r as f64 / n_r as f64) + 0.1;
    let _ = writeln!(
        md,
        "In trials {} to {} of each run the learner chose φ < {limit:.0}° in {} of its attempts, random in {}: {}\n",
        late + 1,
        summary.trials,
        percent(lo_l, n_l),
        percent(lo_r, n_r),
        if concentrated {
            "the learner has moved towards the low approaches, as in figure 11."
        } else {
            "the learner has not concentrated on the low approaches, unlike figure 11."
        }
    );
}

/// The sentence on random approach's success below against above the φ limit, from
/// Newcombe's 95% interval of the difference of the two rates (random's trials are
/// independent draws; the learner's are not spread evenly, so they are not pooled in).
fn low_against_high(below: Tally, above: Tally) -> String {
    let Some(ci) = difference95(below.ok, below.n, above.ok, above.n) else {
        return "One side of the split has no random trials, so it says nothing.".into();
    };
    let d = below.rate() - above.rate();
    let limit = SPOOL_PHI_LIMIT_DEG;
    let what = claim_or_not_shown(
        ci,
        "as in the paper, the low approaches are the better ones",
        "unlike the paper, the low approaches are the worse ones here",
        "these trials neither confirm nor contradict the paper's finding that the low approaches are the better ones",
    );
    format!("Under random approach, success at φ < {limit:.0}° minus success at φ ≥ {limit:.0}° is {d:+.2} (Newcombe's interval of two proportions): {what}.")
}

/// The commonest failure at large φ on the spool, and whether it is an approach collision.
fn write_spool_failures(md: &mut String, spool: &[&LabTrial]) {
    let failures: Vec<&&LabTrial> = spool.iter().filter(|t| t.phi_deg >= SPOOL_PHI_LIMIT_DEG && !t.success).collect();
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for t in &failures {
        match counts.iter_mut().find(|(k, _)| *k == t.outcome) {
            Some((_, n)) => *n += 1,
            None => counts.push((&t.outcome, 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    let Some(&(top, n)) = counts.first() else {
        let _ = writeln!(md, "\nNo grasp at φ ≥ {SPOOL_PHI_LIMIT_DEG:.0}° failed.\n");
        return;
    };
    let reading = if top == "ApproachCollision" {
        "the palm or a finger was stopped on the object during the approach, which at large φ is consistent with meeting an end cap (the trial rows do not say which part was hit)"
    } else {
        "not an approach collision, so these data do not show the end caps as the main cause of failure that the paper names"
    };
    let limit = SPOOL_PHI_LIMIT_DEG;
    let _ = if counts.len() == 1 {
        writeln!(md, "\nAll {n} failures at φ ≥ {limit:.0}° are `{top}`: {reading}.\n")
    } else {
        let list = counts.iter().map(|(k, n)| format!("`{k}` {n}")).collect::<Vec<_>>().join(", ");
        writeln!(md, "\nOf the {} failures at φ ≥ {limit:.0}° ({list}), the commonest is `{top}` ({n}): {reading}.\n", failures.len())
    };
}

#[cfg(test)]
#[path = "lab_markdown_tests.rs"]
mod tests;
