//! Fuzzing the JSON-lines protocol's parsers (a child module of `exec`, so it reaches its
//! private parse functions without changing them), bounded by case count: arbitrary lines
//! and mutations of valid answers never panic, and every refusal is a non-empty message that
//! `LearnerError` quotes on one line.

use super::*;
use proptest::prelude::*;

/// Valid answers of each op, to mutate.
const ANSWERS: [&str; 7] = [
    r#"{"error":"line one\nline two"}"#,
    r#"{"schedule":["learn","explore","test"]}"#,
    r#"{"action":[45.0,30.0]}"#,
    r#"{"action":[0,90],"propensity":0.25}"#,
    r#"{"p":0.5}"#,
    r#"{"ok":true}"#,
    r#"{"error":"no model"}"#,
];

/// Pieces spliced into a line: JSON's syntax, its edge values, and the protocol's keys.
fn piece() -> impl Strategy<Value = String> {
    let fixed = prop::sample::select(vec![
        "{",
        "}",
        "[",
        "]",
        ",",
        ":",
        "\"",
        "\\",
        "\\u0000",
        "\\ud800",
        "null",
        "true",
        "NaN",
        "Infinity",
        "-0",
        "1e999",
        "-1e999",
        "1e-400",
        "18446744073709551616",
        "\"action\"",
        "\"schedule\"",
        "\"p\"",
        "\"propensity\"",
        "\"error\"",
        "[[[[[[[[",
        "\u{feff}",
        "\n",
        "\r",
        "é",
        "\\n",
        "\\r\\n",
    ])
    .prop_map(str::to_string);
    prop_oneof![3 => fixed, 1 => "\\PC{0,8}", 1 => any::<f64>().prop_map(|x| format!("{x:?}"))]
}

fn line() -> impl Strategy<Value = String> {
    let mutated = (0..ANSWERS.len(), prop::collection::vec((any::<usize>(), 0usize..6, piece()), 1..5)).prop_map(|(k, edits)| {
        let mut s = ANSWERS[k].to_string();
        for (at, cut, p) in edits {
            let a = (0..=at % (s.len() + 1)).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0);
            let b = (a + cut..=s.len()).find(|&i| s.is_char_boundary(i)).unwrap_or(s.len());
            s.replace_range(a..b, &p);
        }
        s
    });
    prop_oneof![3 => mutated, 1 => prop::collection::vec(piece(), 0..12).prop_map(|v| v.concat())]
}

/// A refusal as the learner error shows it: one line, naming the op.
fn shown(op: &str, reason: String, line: &str) -> Result<(), TestCaseError> {
    prop_assert!(!reason.is_empty());
    let text = LearnerError::call_with_text(op, reason, line).to_string();
    prop_assert!(text.contains(op) && !text.contains('\n'), "{text}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn any_answer_line_parses_or_is_refused_with_a_message(line in line()) {
        let space = ActionSpace::new(&[("theta_deg", 0.0, 90.0), ("phi_deg", 0.0, 90.0)]);
        match parse_answer(&line) {
            Err(reason) => shown("select", reason, &line)?,
            Ok(answer) => {
                match answer_action(&answer, &space) {
                    Ok(a) => prop_assert!(space.contains(&a), "{a:?}"),
                    Err(reason) => shown("select", reason, &line)?,
                }
                match answer_propensity(&answer) {
                    Ok(p) => prop_assert!(p.is_none_or(|p| p.is_finite() && p >= 0.0)),
                    Err(reason) => shown("select", reason, &line)?,
                }
                if let Some(s) = answer.get("schedule") {
                    match parse_schedule(s) {
                        Ok(roles) => prop_assert!(!roles.is_empty()),
                        Err(reason) => shown("hello", reason, &line)?,
                    }
                }
            }
        }
    }
}
