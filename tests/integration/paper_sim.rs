//! The section 3.4 claims at the paper's full scale (200 epochs × 300 interactions). These
//! check what the simulation measures; nothing in the learner or oracle is tuned to them.

use graspbench::experiment::{summarize, SimStudy, SimSummary};
use std::sync::OnceLock;

fn paper_scale() -> &'static SimSummary {
    static SUMMARY: OnceLock<SimSummary> = OnceLock::new();
    SUMMARY.get_or_init(|| {
        let study = SimStudy::default();
        summarize(&study, &study.run(&|| {}).unwrap())
    })
}

#[test]
fn ie_id3_hit_rate_is_at_least_1_6_times_open_loop() {
    let s = paper_scale();
    let (ie, ol) = (s.learners["ie_id3"].mean_hit_rate, s.learners["open_loop"].mean_hit_rate);
    assert!(ie >= 1.6 * ol, "IE-ID3 {ie:.3} vs open loop {ol:.3}");
}

#[test]
fn cumulative_successes_are_ordered_at_every_50th_interaction() {
    let s = paper_scale();
    for i in (49..300).step_by(50) {
        let c = |k: &str| s.learners[k].cumulative_successes[i];
        assert!(
            c("ie_id3") > c("open_loop") && c("open_loop") > c("random"),
            "at {}: {} {} {}",
            i + 1,
            c("ie_id3"),
            c("open_loop"),
            c("random")
        );
    }
}

#[test]
fn classification_interval_excludes_zero_with_ie_id3_ahead() {
    let c = paper_scale().classification.as_ref().expect("both tree learners ran");
    assert!(c.ci99[0] > 0.0, "{c:?}");
    assert!(c.mean_ie_id3 > c.mean_open_loop);
}

#[test]
fn open_loop_exploration_is_worse_than_its_tests() {
    let ol = &paper_scale().learners["open_loop"];
    let mean = |k: &str| ol.streams[k].iter().sum::<f64>() / 300.0;
    assert!(mean("test") > 2.0 * mean("explore"), "test {} explore {}", mean("test"), mean("explore"));
}
