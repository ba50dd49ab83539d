//! The rules a scene file's numeric fields must satisfy, and the dotted key of a TOML error's
//! line: what [`SceneSpec::validate`](super::SceneSpec::validate) and its parser name in errors.

/// Friction coefficients: 0 (ice) to 3 (far above rubber on rubber), as in object sidecars.
pub(super) const FRICTION: Rule = Rule::Within(0.0, 3.0);
/// Coarsest time step that still resolves contact, s.
pub(super) const MAX_DT_S: f64 = 0.01;
/// Most solver substeps per step (the cost of a step grows with them; 4 suffices).
pub(super) const MAX_SUBSTEPS: f64 = 64.0;
/// Most extra substeps for the pad's island.
pub(super) const MAX_EXTRA_SUBSTEPS: f64 = 32.0;
/// Largest erosion radius, cells: beyond it the opening removes whole hand-sized objects.
pub(super) const MAX_EROSION_RADIUS: f64 = 10.0;
/// Most points the fit is given (its cost grows with them; the paper used about 2,000).
pub(super) const MAX_TARGET_POINTS: f64 = 100_000.0;

/// Checks one numeric field against its rule: the error is (field, why) as the file spells it.
pub(super) fn check_field(field: &str, value: f64, rule: Rule) -> std::result::Result<(), (String, String)> {
    rule.check(value).map_err(|why| (field.to_string(), format!("{value} {why}")))
}

/// The dotted key (`integration.dt_s`) of the line holding byte `offset`, found by reading
/// back to the line's `key =` and the last `[table]` header above it.
pub(super) fn key_at(text: &str, offset: usize) -> Option<String> {
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next()?;
    let key = line.split_once('=').map(|(k, _)| k.trim()).filter(|k| !k.is_empty() && !k.starts_with('['));
    let table = text[..line_start].lines().rev().find_map(|l| l.trim().strip_prefix('[').and_then(|t| t.split(']').next()).map(str::trim));
    match (table, key) {
        (Some(t), Some(k)) => Some(format!("{t}.{k}")),
        (None, Some(k)) => Some(k.to_string()),
        (Some(t), None) => Some(t.to_string()),
        (None, None) => None,
    }
}

/// What a numeric field must satisfy. Every rule refuses NaN and infinities.
#[derive(Debug, Clone, Copy)]
pub(super) enum Rule {
    /// Any finite number.
    Finite,
    /// More than 0.
    Positive,
    /// 0 or more.
    NonNegative,
    /// From the first to the second bound, both included.
    Within(f64, f64),
}

impl Rule {
    pub(super) fn check(self, v: f64) -> std::result::Result<(), String> {
        match self {
            _ if !v.is_finite() => Err("is not a finite number".into()),
            Rule::Positive if v <= 0.0 => Err("must be positive".into()),
            Rule::NonNegative if v < 0.0 => Err("must not be negative".into()),
            Rule::Within(lo, hi) if !(lo..=hi).contains(&v) => Err(format!("must be from {lo} to {hi}")),
            _ => Ok(()),
        }
    }
}
