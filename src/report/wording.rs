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
