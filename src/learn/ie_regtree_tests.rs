use super::*;
use crate::learn::scalar_fields;
use crate::seed::{Purpose, SeedStream};
use rand::Rng;

fn space() -> ActionSpace {
    ActionSpace::new(&[("theta_deg", 0.0, 90.0), ("phi_deg", 0.0, 90.0)])
}

fn learner() -> IeRegTree {
    IeRegTree::new(IeRegTreeParams::default(), &scalar_fields(&["w_mm".to_string()]))
}

/// The planted step: quality 0.8 above θ = 30°, 0.2 below, ±0.05 of uniform noise.
fn step(theta: f64, rng: &mut ExpRng) -> f64 {
    (if theta > 30.0 { 0.8 } else { 0.2 }) + rng.random_range(-0.05..0.05)
}

#[test]
fn the_tree_finds_a_planted_step_and_ignores_the_irrelevant_attributes() {
    let mut l = learner();
    let mut rng = SeedStream::new(7).stream(0, Purpose::Learner);
    for _ in 0..120 {
        let (w, theta, phi) = (rng.random_range(20.0..80.0), rng.random_range(0.0..90.0), rng.random_range(0.0..90.0));
        let q = step(theta, &mut rng);
        l.observe_graded(&Percept(vec![w]), &Action(vec![theta, phi]), Outcome::from_success(q > 0.5), q).unwrap();
    }
    let tree = l.tree();
    match tree.nodes[0] {
        Node::Split { feature, threshold, .. } => {
            assert_eq!(feature, 1, "the root splits on θ (feature 1), not w or φ");
            assert!((threshold - 30.0).abs() < 3.0, "θ split at {threshold}");
        }
        Node::Leaf(_) => panic!("no split on a planted step"),
    }
    // The noise (±0.05) is not worth a significant split: two leaves, one per side of the step.
    assert_eq!(tree.n_leaves(), 2);
    let high = tree.leaf_of(&[50.0, 60.0, 10.0]).unwrap();
    let low = tree.leaf_of(&[50.0, 10.0, 10.0]).unwrap();
    assert!((high.mean - 0.8).abs() < 0.02 && (low.mean - 0.2).abs() < 0.02, "{high:?} {low:?}");
    // Prediction is the leaf's success rate; the greedy choice the high leaf.
    assert_eq!(l.predict(&Percept(vec![50.0]), &Action(vec![60.0, 10.0])), Ok(1.0));
    assert_eq!(l.predict(&Percept(vec![50.0]), &Action(vec![10.0, 10.0])), Ok(0.0));
    let greedy = l.exploit(&Percept(vec![50.0]), &space(), &mut rng).unwrap();
    assert!(greedy.0[0] > 29.0, "{greedy:?}");
}

#[test]
fn bounds_shrink_with_data_and_unexplored_leaves_come_first() {
    let bound = |n: usize| upper_bound(&LeafStats { n, mean: 0.5, sse: 0.01 * (n as f64 - 1.0), successes: 0 }, 0.125, 0.5) - 0.5;
    let widths: Vec<f64> = [2, 5, 20, 100].map(bound).to_vec();
    assert!(widths.windows(2).all(|w| w[1] < w[0]), "{widths:?}");
    assert!(widths[3] < 0.05 && widths[0] > 0.5, "{widths:?}");
    assert_eq!(upper_bound(&LeafStats { n: 1, mean: 0.0, sse: 0.0, successes: 0 }, 0.125, 0.5), f64::INFINITY);
    // Three equal failures are not yet certain (the prior pseudo-deviation), ten nearly are.
    let zeros = |n: usize| upper_bound(&LeafStats { n, mean: 0.0, sse: 0.0, successes: 0 }, 0.125, 0.5);
    assert!(zeros(3) > 0.3 && zeros(10) < 0.15 && zeros(10) > 0.0, "{} {}", zeros(3), zeros(10));
    // A smaller α (more exploratory) widens the bound.
    let s = LeafStats { n: 10, mean: 0.5, sse: 0.5, successes: 5 };
    assert!(upper_bound(&s, 0.01, 0.5) > upper_bound(&s, 0.125, 0.5));
}

#[test]
fn it_learns_to_choose_the_high_quality_region() {
    let mut l = learner();
    let mut rng = SeedStream::new(3).stream(0, Purpose::Learner);
    let mut world = SeedStream::new(3).stream(0, Purpose::Oracle);
    let p = Percept(vec![50.0]);
    let mut late = 0;
    for i in 0..300 {
        let a = l.select(&p, &space(), &mut rng).unwrap();
        assert!(space().contains(&a));
        let q = step(a.0[0], &mut world);
        l.observe_graded(&p, &a, Outcome::from_success(q > 0.5), q).unwrap();
        late += usize::from(i >= 200 && a.0[0] > 30.0);
    }
    assert_eq!(l.n_observed(), 300);
    // The high region is two thirds of θ's range: a learner that found it goes there more.
    assert!(late > 85, "{late} of the last 100 choices in the high region");
    assert!(l.propensity().is_some_and(|d| d > 0.0));
}

#[test]
fn it_is_deterministic_given_its_stream() {
    let run = |seed: u64| {
        let mut l = learner();
        let mut rng = SeedStream::new(seed).stream(4, Purpose::Learner);
        let p = Percept(vec![40.0]);
        (0..60)
            .map(|_| {
                let a = l.select(&p, &space(), &mut rng).unwrap();
                let q = if a.0[1] < 45.0 { 0.9 } else { 0.1 };
                l.observe_graded(&p, &a, Outcome::from_success(q > 0.5), q).unwrap();
                a.0
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(11), run(11));
    assert_ne!(run(11), run(12));
}

#[test]
fn a_binary_outcome_is_learned_as_zero_or_one() {
    let mut l = learner();
    let p = Percept(vec![50.0]);
    for i in 0..10 {
        l.observe(&p, &Action(vec![f64::from(i), 0.0]), Outcome::from_success(i % 2 == 0)).unwrap();
    }
    let leaf = l.tree().leaf_of(&[50.0, 1.0, 0.0]).unwrap();
    assert_eq!((leaf.n, leaf.successes), (10, 5));
    assert!((leaf.mean - 0.5).abs() < 1e-12);
    // A non-finite percept is not learned from; a NaN quality counts as the outcome.
    l.observe_graded(&Percept(vec![f64::NAN]), &Action(vec![1.0, 0.0]), Outcome::Success, 1.0).unwrap();
    l.observe_graded(&p, &Action(vec![1.0, 0.0]), Outcome::Success, f64::NAN).unwrap();
    assert_eq!(l.n_observed(), 11);
    assert_eq!(l.rows.last().map(|r| r.quality), Some(1.0));
}

#[test]
fn array_fields_enter_as_summaries() {
    let fields = vec![Field::scalar("h_mm", "mm"), Field::array("points_mm", &[3, 3], "mm"), Field::array("img", &[8, 8], "mm")];
    let f = Features::new(&fields);
    let mut percept = vec![7.0];
    percept.extend([1.0, 10.0, 100.0, -1.0, 20.0, 50.0, 0.0, 30.0, 70.0]);
    percept.extend((0..64).map(|i| f64::from(i / 8)));
    let x = f.of(&percept);
    // h; the points' per-column least and greatest; 16 block means of the image's rows 0..7.
    assert_eq!(x.len(), 1 + 6 + 16);
    assert_eq!(&x[..7], &[7.0, -1.0, 1.0, 10.0, 30.0, 50.0, 100.0]);
    assert_eq!(x[7], 0.5, "block (0, 0) covers rows 0 and 1");
    assert_eq!(x[7 + 15], 6.5, "block (3, 3) covers rows 6 and 7");
}
