//! Learners chosen by spec, in Rust or in another process: every misbehaviour of an
//! `exec:` learner fails that learner's epoch with one exact line, and nothing else.

use graspbench::experiment::{run_epoch, summarize, SimStudy};
use graspbench::learn::{HostSettings, LearnerSpec};
use std::time::Duration;

/// The spec of the misbehaving fixture learner in `mode` (with its extra arguments).
fn misbehave(args: &str) -> String {
    format!("exec:python3 {}/tests/fixtures/learners/misbehave.py {args}", env!("CARGO_MANIFEST_DIR"))
}

fn small() -> SimStudy {
    SimStudy { epochs: 3, interactions: 5, classification_window: 5, ..SimStudy::default() }
}

/// The error of epoch 0 of `spec` with a `timeout_s` answer timeout.
fn failure(spec: &str, timeout_s: f64) -> String {
    let settings = HostSettings { timeout: Duration::from_secs_f64(timeout_s), ..HostSettings::default() };
    let spec = LearnerSpec::parse(spec).unwrap().with_settings(settings);
    let study = small();
    run_epoch(&study.protocol(), &spec, 0, study.oracle.build().as_ref(), &study.objects).unwrap_err().to_string()
}

/// Asserts that `mode` fails with `learner <spec>, epoch 0: <expected>`.
fn fails_with(mode: &str, expected: &str) {
    let spec = misbehave(mode);
    assert_eq!(failure(&spec, 10.0), format!("learner {spec}, epoch 0: {expected}"));
}

#[test]
fn invalid_json_fails_the_epoch() {
    fails_with("invalid_json", "op select: invalid JSON (key must be a string at line 1 column 2): {action: [1, 2]}");
}

#[test]
fn a_missing_field_fails_the_epoch() {
    fails_with("missing_field", r#"op select: missing field `action`: {"act": [1, 2]}"#);
    fails_with("bad_hello", r#"op hello: missing field `name`: {"schedule": ["learn"]}"#);
}

#[test]
fn a_wrong_length_action_fails_the_epoch() {
    fails_with("wrong_length", r#"op select: the action has 1 values, the action space has 2 (theta_deg, phi_deg): {"action": [1]}"#);
}

#[test]
fn a_nan_action_fails_the_epoch() {
    fails_with("nan_action", r#"op select: invalid JSON (NaN and Infinity are not JSON numbers): {"action": [NaN, 1.0]}"#);
}

#[test]
fn an_action_outside_the_space_fails_the_epoch() {
    fails_with("out_of_space", r#"op select: action theta_deg = 120 is outside [0, 90]: {"action": [120, 10]}"#);
}

#[test]
fn a_probability_outside_0_1_fails_the_epoch() {
    fails_with("bad_p", r#"op predict: p = 1.5 is outside [0, 1]: {"p": 1.5}"#);
}

#[test]
fn an_extra_stdout_line_fails_the_epoch() {
    fails_with("extra_line", r#"op select: an extra line on stdout after the answer: {"action": [20, 20]}"#);
    fails_with("after_end", r#"op end: a line on stdout after end, which takes no answer: {"bye": true}"#);
}

#[test]
fn a_crash_fails_the_epoch() {
    fails_with("crash", "op select: the learner crashed (exit status: 1)");
}

#[test]
fn an_early_exit_fails_the_epoch() {
    fails_with("early_exit", "op select: the learner exited before answering (exit status: 0)");
}

#[test]
fn no_answer_within_the_timeout_fails_the_epoch() {
    let spec = misbehave("timeout");
    assert_eq!(failure(&spec, 3.0), format!("learner {spec}, epoch 0: op select: no answer within 3 s"));
}

#[test]
fn an_error_answer_and_a_missing_program_fail_the_epoch() {
    fails_with("error_answer", r#"op select: the learner reported an error: model diverged: {"error": "model diverged"}"#);
    assert_eq!(
        failure("exec:/nonexistent/learner --flag", 1.0),
        "learner exec:/nonexistent/learner --flag, epoch 0: op hello: cannot start '/nonexistent/learner': No such file or directory (os error 2)"
    );
}

#[test]
fn a_failed_epoch_leaves_every_other_result_intact() {
    // The fixture crashes only in epoch 1.
    let crashing = LearnerSpec::parse(&misbehave("crash 2 1")).unwrap();
    let random = LearnerSpec::parse("random").unwrap();
    let study = SimStudy { learners: vec![random.clone(), crashing.clone()], ..small() };
    let each = study.run_each(study.oracle.build().as_ref(), &study.objects, &|| {});
    assert_eq!(each.len(), 6);
    let failed: Vec<usize> = (0..6).filter(|&i| each[i].is_err()).collect();
    assert_eq!(failed, [4]);
    assert!(each[4].as_ref().unwrap_err().to_string().ends_with("epoch 1: op select: the learner crashed (exit status: 1)"));
    // The random learner's epochs are those of a run without the failing learner.
    let alone = SimStudy { learners: vec![random], ..small() }.run(&|| {}).unwrap();
    let with_failure: Vec<_> = each.into_iter().take(3).map(Result::unwrap).collect();
    assert_eq!(alone, with_failure);
    // And the whole study reports the failure.
    assert!(study.run(&|| {}).is_err());
}

#[test]
fn every_built_in_runs_an_epoch_with_checked_answers() {
    let study = small();
    for b in LearnerSpec::builtins() {
        let spec = LearnerSpec::parse(b.name).unwrap();
        let epoch = run_epoch(&study.protocol(), &spec, 0, study.oracle.build().as_ref(), &study.objects).unwrap();
        assert_eq!(epoch.hit.len(), 5, "{}", b.name);
        assert!(epoch.records.iter().all(|r| study.oracle.build().action_space().contains(&r.action)), "{}", b.name);
    }
}

#[test]
fn the_python_example_beats_random_through_exec() {
    let example = format!("exec:python3 {}/examples/learners/python_tree.py", env!("CARGO_MANIFEST_DIR"));
    let learners = vec![LearnerSpec::parse(&example).unwrap(), LearnerSpec::parse("random").unwrap()];
    let study = SimStudy { epochs: 20, interactions: 300, classification_window: 250, learners, ..SimStudy::default() };
    let summary = summarize(&study, &study.run(&|| {}).unwrap());
    let (python, random) = (summary.learners[example.as_str()].mean_hit_rate, summary.learners["random"].mean_hit_rate);
    assert!(python > random + 0.1, "python {python:.3} vs random {random:.3}");
}

#[test]
fn exec_children_start_with_one_thread_per_maths_library_unless_told_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let report = |threads: Option<u32>| {
        let path = dir.path().join(format!("env-{threads:?}.txt"));
        let spec = format!("exec:python3 {}/tests/fixtures/learners/report_env.py {}", env!("CARGO_MANIFEST_DIR"), path.display());
        let settings = HostSettings { child_threads: threads, ..HostSettings::default() };
        let spec = LearnerSpec::parse(&spec).unwrap().with_settings(settings);
        let study = small();
        run_epoch(&study.protocol(), &spec, 0, study.oracle.build().as_ref(), &study.objects).unwrap();
        std::fs::read_to_string(path).unwrap()
    };
    // What the child reports: the value graspbench set, or the user's own where one is set.
    let expected = |set: &str| {
        ["OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS"]
            .map(|v| match std::env::var(v) {
                Ok(user) => format!("{v}={user}\n"),
                Err(_) if set.is_empty() => format!("{v} unset\n"),
                Err(_) => format!("{v}={set}\n"),
            })
            .concat()
    };
    assert_eq!(report(Some(1)), expected("1"), "the default: one thread each");
    assert_eq!(report(Some(3)), expected("3"), "--learner-threads 3");
    assert_eq!(report(None), expected(""), "--learner-threads 0: the environment as it is");
}

#[test]
fn exec_learners_are_named_by_their_hello_answer_uniquely_and_a_label_wins() {
    let env_file = tempfile::NamedTempFile::new().unwrap();
    let reporter =
        format!("exec:python3 {}/tests/fixtures/learners/report_env.py {}", env!("CARGO_MANIFEST_DIR"), env_file.path().display());
    let specs: Vec<LearnerSpec> = [reporter.clone(), reporter.clone(), format!("mine={reporter}"), "random".to_string()]
        .iter()
        .map(|s| LearnerSpec::parse(s).unwrap())
        .collect();
    let study = small();
    let oracle = study.oracle.build();
    let params = graspbench::learn::LearnerParams::default();
    let (names, fields, space) = (oracle.percept_names(), oracle.percept_fields(), oracle.action_space());
    let ctx = graspbench::learn::LearnerContext::of_epoch(&names, &fields, &space, &params, 1, 0);
    let named = LearnerSpec::named_by_learners(&specs, &ctx).unwrap();
    let keys: Vec<&str> = named.iter().map(LearnerSpec::key).collect();
    assert_eq!(keys, ["report_env", "report_env-2", "mine", "random"]);
    // The command line stays in the spec's text, which parses back to the same learner.
    assert_eq!(named[0].text(), format!("report_env={reporter}"));
    assert_eq!(LearnerSpec::parse(named[1].text()).unwrap().key(), "report_env-2");
    // A named learner runs as before, its results under its name.
    let study = SimStudy { learners: named, ..small() };
    let summary = summarize(&study, &study.run(&|| {}).unwrap());
    assert!(summary.learners.contains_key("report_env") && summary.learners.contains_key("mine"), "{:?}", summary.learners.keys());
}
