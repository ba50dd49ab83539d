//! The leaderboard's sections for a suite task: per learner its hit rate on every split and
//! its generalisation gap (`train` − `test_novel`, paired over epochs), and per object every
//! learner's hit rate. Written only when the runs are of a suite task.

use crate::experiment::SuiteScores;
use crate::objects::suite::Split;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The splits and objects tables of the learners' suite scores, in rank order (empty when
/// there are none).
pub fn markdown(suites: &[(&str, &SuiteScores)]) -> String {
    if suites.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "## Splits\n\nHit rate per split (mean over epochs, 95% interval; greedy: the exploit-only attempt), and the generalisation gap \
         `train` − `test_novel` paired over the epochs that met both.\n\n| learner |",
    );
    for s in Split::ALL {
        let _ = write!(out, " {} | {} greedy |", s.as_str(), s.as_str());
    }
    out.push_str(" gap train − novel (95% CI) |\n|---|");
    out.push_str(&"---|".repeat(2 * Split::ALL.len() + 1));
    out.push('\n');
    for (learner, suite) in suites {
        let _ = write!(out, "| `{learner}` |");
        for s in Split::ALL {
            match suite.splits.get(s.as_str()) {
                Some(sc) => {
                    let [lo, hi] = sc.hit_rate_ci95;
                    let _ = write!(out, " {:.3} [{lo:.3}, {hi:.3}] | {:.3} |", sc.mean_hit_rate, sc.greedy_hit_rate);
                }
                None => out.push_str(" not met | not met |"),
            }
        }
        match &suite.generalisation_gap {
            Some(g) => {
                let _ = writeln!(out, " {:+.3} [{:+.3}, {:+.3}] |", g.mean, g.ci95[0], g.ci95[1]);
            }
            None => out.push_str(" no epoch met both |\n"),
        }
    }
    out.push('\n');
    out.push_str(&objects_table(suites));
    out
}

/// Per object (in split, then name order), every learner's pooled hit rate.
fn objects_table(suites: &[(&str, &SuiteScores)]) -> String {
    let mut objects: BTreeMap<(Split, &str), ()> = BTreeMap::new();
    for (_, s) in suites {
        for (name, o) in &s.objects {
            objects.insert((o.split, name.as_str()), ());
        }
    }
    let mut out = String::from("## Objects\n\nHit rate per object, pooled over epochs (interactions in brackets).\n\n| object | split |");
    for (learner, _) in suites {
        let _ = write!(out, " `{learner}` |");
    }
    let _ = writeln!(out, "\n|---|---|{}", "---|".repeat(suites.len()));
    for (split, name) in objects.keys() {
        let _ = write!(out, "| {name} | {} |", split.as_str());
        for (_, s) in suites {
            match s.objects.get(*name) {
                Some(o) => {
                    let _ = write!(out, " {:.3} ({}) |", o.hit_rate, o.interactions);
                }
                None => out.push_str(" not met |"),
            }
        }
        out.push('\n');
    }
    out.push('\n');
    out
}
