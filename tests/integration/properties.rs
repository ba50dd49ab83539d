//! Properties of the tree and the bounds on random data.

use graspbench::learn::{wilson_interval, ActionSpace, Dataset, Id3Params};
use graspbench::seed::{Purpose, SeedStream};
use proptest::prelude::*;

fn rows() -> impl Strategy<Value = Vec<(Vec<f64>, bool)>> {
    prop::collection::vec((prop::collection::vec(-5i32..5, 3), any::<bool>()), 1..80)
        .prop_map(|v| v.into_iter().map(|(r, l)| (r.into_iter().map(f64::from).collect(), l)).collect())
}

fn dataset(rows: &[(Vec<f64>, bool)]) -> Dataset {
    let mut d = Dataset::new(vec!["p".into(), "a0".into(), "a1".into()]);
    for (r, l) in rows {
        d.push(r, *l).unwrap();
    }
    d
}

proptest! {
    #[test]
    fn pruning_never_improves_training_accuracy_and_no_tree_is_worse_than_the_majority(rows in rows()) {
        // Collapsing a subtree replaces its leaves' majority votes by one vote, which can only
        // add training errors; and the root leaf alone already gets the majority right.
        let d = dataset(&rows);
        let pairs = || rows.iter().map(|(r, l)| (r.as_slice(), *l));
        let full_tree = Id3Params { prune_confidence: None, ..Id3Params::default() }.fit(&d);
        // An unsplit tree has nothing to prune: the property says nothing there.
        prop_assume!(full_tree.nodes().len() > 1);
        let pruned_tree = Id3Params::default().fit(&d);
        prop_assert!(pruned_tree.nodes().len() <= full_tree.nodes().len());
        let (full, pruned) = (full_tree.accuracy(pairs()), pruned_tree.accuracy(pairs()));
        let positives = rows.iter().filter(|r| r.1).count() as f64 / rows.len() as f64;
        let majority = positives.max(1.0 - positives);
        prop_assert!(full >= pruned - 1e-12, "full {full} pruned {pruned}");
        prop_assert!(pruned >= majority - 1e-12, "pruned {pruned} majority {majority}");
    }

    #[test]
    fn leaves_partition_the_rows(rows in rows(), prune in any::<bool>()) {
        let params = Id3Params { prune_confidence: prune.then_some(0.025), ..Id3Params::default() };
        let tree = params.fit(&dataset(&rows));
        let total: u32 = tree.nodes().iter().filter(|n| n.split.is_none()).map(|n| n.count()).sum();
        prop_assert_eq!(total as usize, rows.len());
        prop_assert_eq!(tree.nodes()[0].count() as usize, rows.len());
    }

    #[test]
    fn feasible_leaf_boxes_lie_in_the_space_and_hold_their_draws(rows in rows(), p in -6.0f64..6.0, seed in any::<u64>()) {
        let tree = Id3Params::default().fit(&dataset(&rows));
        let space = ActionSpace::new(&[("a0", -5.0, 5.0), ("a1", -5.0, 5.0)]);
        let leaves = tree.feasible_leaves(&[p], &space.low, &space.high);
        prop_assert!(!leaves.is_empty());
        let mut rng = SeedStream::new(seed).stream(0, Purpose::Learner);
        for leaf in &leaves {
            for d in 0..2 {
                prop_assert!(leaf.low[d] >= -5.0 && leaf.high[d] <= 5.0 && leaf.low[d] < leaf.high[d]);
            }
            let a = space.sample_in(&leaf.low, &leaf.high, &mut rng);
            prop_assert!(space.contains(&a));
            // The draw falls in this very leaf.
            let row = [p, a.0[0], a.0[1]];
            let landed = tree.leaf_for(&row).unwrap();
            prop_assert_eq!(landed, &tree.nodes()[leaf.node]);
        }
        // No leaf is missing: any action, with this percept, lands in one of the listed leaves.
        for _ in 0..32 {
            let a = space.sample(&mut rng);
            let landed = tree.leaf_for(&[p, a.0[0], a.0[1]]).unwrap();
            prop_assert!(leaves.iter().any(|l| std::ptr::eq(&tree.nodes()[l.node], landed)), "{:?} lands in no listed leaf", a.0);
        }
    }

    #[test]
    fn wilson_interval_brackets_the_rate(n in 1u32..500, frac in 0.0f64..=1.0, z in 0.1f64..4.0) {
        let x = ((f64::from(n) * frac).round() as u32).min(n);
        let (lo, hi) = wilson_interval(x, n, z);
        let p = f64::from(x) / f64::from(n);
        prop_assert!((0.0..=1.0).contains(&lo) && (0.0..=1.0).contains(&hi));
        prop_assert!(lo <= p + 1e-12 && p <= hi + 1e-12);
    }
}
