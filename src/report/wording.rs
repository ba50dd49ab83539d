//! The wording the reports share: what a difference's 95% interval says (a verdict) and
//! how intervals and shares are written, so every report says them alike.

/// What the 95% interval of a difference (learning − random, or with − without the shape
/// attributes) says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The interval lies above zero.
    LearningBetter,
    /// The interval lies below zero.
    RandomBetter,
    /// The interval contains zero.
    NotSignificant,
    /// No interval (fewer than two runs in all).
    Unknown,
}

/// The verdict of a difference's 95% interval `[lo, hi]` (the first of the two is above zero).
pub fn verdict_of([lo, hi]: [f64; 2]) -> Verdict {
    if !(lo.is_finite() && hi.is_finite()) {
        Verdict::Unknown
    } else if lo > 0.0 {
        Verdict::LearningBetter
    } else if hi < 0.0 {
        Verdict::RandomBetter
    } else {
        Verdict::NotSignificant
    }
}

/// A 95% interval, two decimals: `[0.12, 0.34]`.
pub fn interval(ci: [f64; 2]) -> String {
    format!("[{:.2}, {:.2}]", ci[0], ci[1])
}

/// A difference's interval with signs: `[+0.12, -0.34]`.
pub fn signed_interval(ci: [f64; 2]) -> String {
    format!("[{:+.2}, {:+.2}]", ci[0], ci[1])
}

/// `ok` of `n` as a whole percentage (`n/a` of none).
pub fn percent(ok: usize, n: usize) -> String {
    if n == 0 {
        "n/a".into()
    } else {
        format!("{:.0}%", 100.0 * ok as f64 / n as f64)
    }
}

/// How a benchmark run's learners are paired, as the leaderboard states it: which epochs
/// pair, what the paired interval is over, and what the pairing shares and does not.
pub const BENCH_PAIRING: &str = "Pairing: epoch i of every learner ranked here draws its objects and placements from the same seeds (one task definition, one master seed), and the paired interval of a learner against IE-ID3 is the Student-t interval of the per-epoch differences (learner − IE-ID3, a failed epoch scored 0) over the epochs i that both hold. What is shared is the object sequence, not the object met at each interaction: an object retires after the learner's own successes or attempts, so two learners' streams part after the first few interactions and pairing narrows the interval by little.";

/// How the laboratory experiment pairs two conditions on one object: run `i` of one with run
/// `i` of the other (matched on the run index, never on position), over `pairs` such runs.
pub fn lab_pairing(first: &str, second: &str, pairs: usize) -> String {
    format!(
        "Run i of {first} and run i of {second} are paired, matched on the run index (a run present in one condition only is left out): both meet the same re-placements and the same scans, so the difference's interval is the Student-t interval of the {pairs} per-run differences ({first} − {second}), not a two-sample interval."
    )
}

/// The sentence a difference's interval allows: `claim` only where the interval excludes
/// zero on the side it names, and otherwise "not shown" with the interval.
pub fn claim_or_not_shown(ci: [f64; 2], above: &str, below: &str, neither: &str) -> String {
    let text = signed_interval(ci);
    match verdict_of(ci) {
        Verdict::LearningBetter => format!("{above} (95% interval {text}, above zero)"),
        Verdict::RandomBetter => format!("{below} (95% interval {text}, below zero)"),
        Verdict::NotSignificant => format!("{neither} (95% interval {text} includes zero)"),
        Verdict::Unknown => format!("{neither} (no interval: too few samples)"),
    }
}

#[cfg(test)]
#[path = "wording_tests.rs"]
mod tests;
