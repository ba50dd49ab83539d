//! Worked examples for the tree builder and the pruner; the expected values are derived by
//! hand (arithmetic in the comments) or quoted from Quinlan's C4.5 book.

use super::node::{Split, Tree, TreeNode};
use super::prune::{add_errs, c45_deviate, prune};
use super::Id3Params;
use crate::learn::Dataset;

fn data(names: &[&str], rows: &[(&[f64], bool)]) -> Dataset {
    let mut d = Dataset::new(names.iter().map(|s| s.to_string()).collect());
    for (row, label) in rows {
        d.push(row, *label).unwrap();
    }
    d
}

const UNPRUNED: Id3Params = Id3Params { min_gain: 1e-12, prune_confidence: None };

#[test]
fn perfect_separation_splits_at_the_midpoint() {
    let d = data(&["x"], &[(&[1.0], false), (&[2.0], false), (&[3.0], true), (&[4.0], true)]);
    let t = UNPRUNED.fit(&d);
    let s = t.nodes()[0].split.expect("root splits");
    assert_eq!((s.attribute, s.threshold), (0, 2.5));
    assert_eq!(t.n_leaves(), 2);
    assert_eq!(t.predict(&[2.4]), 0.0);
    assert_eq!(t.predict(&[2.6]), 1.0);
    // Gain of the root split is the full parent entropy, 1 bit; pruning keeps it.
    assert_eq!(Id3Params::default().fit(&d).n_leaves(), 2);
}

#[test]
fn constant_attributes_give_one_leaf() {
    let d = data(&["x", "y"], &[(&[1.0, 5.0], true), (&[1.0, 5.0], false), (&[1.0, 5.0], true)]);
    let t = UNPRUNED.fit(&d);
    assert_eq!(t.n_leaves(), 1);
    assert_eq!((t.nodes()[0].positives, t.nodes()[0].negatives), (2, 1));
}

#[test]
fn conflicting_duplicate_rows_stay_in_one_leaf() {
    // Rows 1 and 2 are identical with opposite labels: no threshold can separate them.
    let d = data(&["x"], &[(&[0.0], false), (&[1.0], true), (&[1.0], false), (&[2.0], true)]);
    let t = UNPRUNED.fit(&d);
    let leaf = t.leaf_for(&[1.0]).unwrap();
    assert_eq!((leaf.positives, leaf.negatives), (1, 1));
    assert!(t.n_leaves() <= 3);
}

#[test]
fn one_informative_attribute_among_noise() {
    // Attribute 1 decides the label (success iff y > 50); attributes 0 and 2 are a
    // deterministic scramble unrelated to it.
    let rows: Vec<(Vec<f64>, bool)> = (0..40)
        .map(|i| {
            let y = f64::from((i * 37) % 100);
            (vec![f64::from((i * 13) % 17), y, f64::from((i * 7) % 11)], y > 50.0)
        })
        .collect();
    let borrowed: Vec<(&[f64], bool)> = rows.iter().map(|(r, l)| (r.as_slice(), *l)).collect();
    let t = UNPRUNED.fit(&data(&["noise_a", "signal", "noise_b"], &borrowed));
    let s = t.nodes()[0].split.unwrap();
    assert_eq!(s.attribute, 1);
    assert!(s.threshold > 49.0 && s.threshold < 52.0, "{}", s.threshold);
    assert_eq!(t.n_leaves(), 2, "a perfect split leaves nothing to grow:\n{}", t.render());
}

#[test]
fn equal_gains_break_toward_the_lowest_attribute() {
    // Both attributes separate the classes perfectly; attribute 0 must win.
    let d = data(&["a", "b"], &[(&[1.0, 10.0], false), (&[2.0, 20.0], true)]);
    let s = UNPRUNED.fit(&d).nodes()[0].split.unwrap();
    assert_eq!((s.attribute, s.threshold), (0, 1.5));
}

#[test]
fn hand_computed_gain_picks_the_better_threshold() {
    // x: 1 2 3 4 5 6, labels F F T F T T. Candidates (entropy of children, bits):
    //  t=1.5: 1/6·0 + 5/6·H(3/5)=0.809 → gain 0.191;  t=2.5: 4/6·H(3/4)=0.541 → gain 0.459;
    //  t=3.5: 2·3/6·H(1/3)=0.918 → 0.082;  t=4.5: 4/6·H(1/4)=0.541 → 0.459;  t=5.5: → 0.191.
    // t=2.5 and t=4.5 tie exactly; the lower threshold wins.
    let d = data(&["x"], &[(&[1.0], false), (&[2.0], false), (&[3.0], true), (&[4.0], false), (&[5.0], true), (&[6.0], true)]);
    let s = UNPRUNED.fit(&d).nodes()[0].split.unwrap();
    assert_eq!(s.threshold, 2.5);
}

#[test]
fn leaves_know_their_hyper_rectangles() {
    // Perception attribute p, action attribute a: success iff a > 5 when p <= 0, never otherwise.
    let rows: Vec<(Vec<f64>, bool)> = (0..20)
        .map(|i| {
            let p = if i % 2 == 0 { -1.0 } else { 1.0 };
            let a = f64::from(i / 2);
            (vec![p, a], p < 0.0 && a > 5.0)
        })
        .collect();
    let borrowed: Vec<(&[f64], bool)> = rows.iter().map(|(r, l)| (r.as_slice(), *l)).collect();
    let t = UNPRUNED.fit(&data(&["p", "a"], &borrowed));
    let left = t.feasible_leaves(&[-1.0], &[0.0], &[10.0]);
    // For p = −1 the action axis is cut at 5.5: (0, 5.5] fails, (5.5, 10] succeeds.
    assert_eq!(left.len(), 2, "{}", t.render());
    let best = left.iter().max_by(|x, y| t.nodes()[x.node].success_rate().total_cmp(&t.nodes()[y.node].success_rate())).unwrap();
    assert_eq!((best.low[0], best.high[0]), (5.5, 10.0));
    let right = t.feasible_leaves(&[1.0], &[0.0], &[10.0]);
    assert!(right.iter().all(|l| t.nodes()[l.node].positives == 0));
}

#[test]
fn c45_bound_special_cases() {
    // Quinlan (1993), ch. 4: U25%(0,1) = 0.750, U25%(0,6) = 0.206, U25%(0,9) = 0.143,
    // U25%(1,16) = 0.157 (errors = N·U − E).
    assert!((add_errs(1.0, 0.0, 0.25) - 0.750).abs() < 5e-4);
    assert!((add_errs(6.0, 0.0, 0.25) / 6.0 - 0.206).abs() < 5e-4);
    assert!((add_errs(9.0, 0.0, 0.25) / 9.0 - 0.143).abs() < 5e-4);
    assert!(((1.0 + add_errs(16.0, 1.0, 0.25)) / 16.0 - 0.157).abs() < 5e-4);
    // C4.5's interpolated deviate: CF = 0.025 lies between 0.01 (2.33) and 0.05 (1.65):
    // 2.33 − 0.68·(0.015/0.04) = 2.075.
    assert!((c45_deviate(0.025) - 2.075).abs() < 1e-12);
    // 0 < E < 1 interpolates linearly between E = 0 and E = 1.
    let (e0, e1) = (add_errs(10.0, 0.0, 0.025), add_errs(10.0, 1.0, 0.025));
    assert!((add_errs(10.0, 0.5, 0.025) - (e0 + 0.5 * (e1 - e0))).abs() < 1e-12);
    // E + 0.5 ≥ N: 0.67·(N − E).
    assert!((add_errs(3.0, 2.5, 0.025) - 0.67 * 0.5).abs() < 1e-12);
}

#[test]
fn pruning_collapses_the_books_example() {
    // Quinlan's example (binary form): leaves of 6 and 9 successes and 1 failure. As a
    // subtree: 6·0.206 + 9·0.143 + 0.750 = 3.27 pessimistic errors at CF = 0.25; as one
    // leaf of 16 rows with 1 error: 16·0.157 = 2.51. The subtree is collapsed.
    let mut t = Tree {
        names: vec!["x".into()],
        nodes: vec![
            TreeNode { positives: 15, negatives: 1, split: Some(Split { attribute: 0, threshold: 0.0, left: 1, right: 2 }) },
            TreeNode::leaf(6, 0),
            TreeNode { positives: 9, negatives: 1, split: Some(Split { attribute: 0, threshold: 1.0, left: 3, right: 4 }) },
            TreeNode::leaf(9, 0),
            TreeNode::leaf(0, 1),
        ],
    };
    prune(&mut t, 0.25);
    assert_eq!(t.nodes().len(), 1);
    assert_eq!((t.nodes()[0].positives, t.nodes()[0].negatives), (15, 1));
}

#[test]
fn pruning_keeps_a_well_supported_split_and_removes_noise() {
    // 30 failures at x < 0 and 30 successes at x > 0 with one failure inside the successes.
    let mut rows: Vec<(Vec<f64>, bool)> = (0..30).map(|i| (vec![-1.0 - f64::from(i)], false)).collect();
    rows.extend((0..30).map(|i| (vec![1.0 + f64::from(i)], i != 15)));
    let borrowed: Vec<(&[f64], bool)> = rows.iter().map(|(r, l)| (r.as_slice(), *l)).collect();
    let d = data(&["x"], &borrowed);
    let full = UNPRUNED.fit(&d);
    assert!(full.n_leaves() >= 4, "the noisy row is isolated:\n{}", full.render());
    let pruned = Id3Params::default().fit(&d);
    assert_eq!(pruned.n_leaves(), 2, "{}", pruned.render());
    assert_eq!(pruned.nodes()[0].split.unwrap().threshold, 0.0);
}

#[test]
fn empty_data_gives_an_empty_tree() {
    let t = Id3Params::default().fit(&Dataset::new(vec!["x".into()]));
    assert!(t.is_empty());
    assert_eq!(t.predict(&[1.0]), 0.5);
    assert!(t.feasible_leaves(&[], &[0.0], &[1.0]).is_empty());
}

mod incremental {
    //! The incremental builder against the full rebuild, after every row.
    use super::*;
    use proptest::prelude::*;

    use crate::learn::id3::incremental::{GrowingTree, WatchPolicy};

    /// Watches on every node of two rows or more, narrow to wide, so that small data
    /// exercises every path of the watch (decided, searched afresh, cuts let go).
    const NARROW_WATCHES: [WatchPolicy; 3] =
        [WatchPolicy { rows: 2, band: 0.3 }, WatchPolicy { rows: 2, band: 3.0 }, WatchPolicy { rows: 8, band: 24.0 }];

    /// Grows `rows` one at a time and checks after each that the incremental tree is the
    /// full rebuild's, unpruned and pruned, with the default watch and narrow ones. Returns
    /// the default tree's (decisions, full searches).
    fn same_as_full_rebuild(k: usize, rows: &[(Vec<f64>, bool)]) -> (u64, u64) {
        let names: Vec<String> = (0..k).map(|a| format!("x{a}")).collect();
        let mut d = Dataset::new(names);
        let pruned = Id3Params::default();
        let (mut grown_full, mut grown_pruned) = (UNPRUNED.growing(), pruned.growing());
        let mut narrow: Vec<GrowingTree> = NARROW_WATCHES.iter().map(|&w| GrowingTree::with_watch(UNPRUNED.min_gain, w)).collect();
        for (i, (row, label)) in rows.iter().enumerate() {
            d.push(row, *label).unwrap();
            let full = UNPRUNED.fit(&d);
            assert_eq!(UNPRUNED.refit(&mut grown_full, &d), full, "unpruned, after row {i}");
            assert_eq!(pruned.refit(&mut grown_pruned, &d), pruned.fit(&d), "pruned, after row {i}");
            for (w, grown) in NARROW_WATCHES.iter().zip(&mut narrow) {
                assert_eq!(UNPRUNED.refit(grown, &d), full, "unpruned with {w:?}, after row {i}");
            }
            same_split_as_every_cut(&d);
        }
        grown_full.search_counts()
    }

    /// The boundary-point search against the exhaustive one on all of `d`'s rows.
    fn same_split_as_every_cut(d: &Dataset) {
        let positives = d.labels().iter().filter(|&&l| l).count();
        if positives == 0 || positives == d.len() {
            return;
        }
        let xlnx = crate::learn::id3::build::xlnx_table(d.len());
        let orders: Vec<&[u32]> = (0..d.n_attributes()).map(|a| d.order(a)).collect();
        let fast = crate::learn::id3::build::best_split(d, &orders, positives, &xlnx);
        let every = crate::learn::id3::build::best_split_every_cut(d, &orders, positives, &xlnx);
        let key = |c: Option<crate::learn::id3::build::Candidate>| c.map(|c| (c.attribute, c.threshold.to_bits(), c.gain.to_bits()));
        assert_eq!(key(fast), key(every));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn boundary_points_give_the_exhaustive_split(
            k in 1usize..4,
            raw in prop::collection::vec((prop::collection::vec(0u8..12, 3), prop::bool::weighted(0.3)), 2..200),
        ) {
            let mut d = Dataset::new((0..k).map(|a| format!("x{a}")).collect());
            for (v, l) in raw {
                d.push(&v[..k].iter().map(|&x| f64::from(x) * 0.5).collect::<Vec<_>>(), l).unwrap();
                same_split_as_every_cut(&d);
            }
        }

        #[test]
        fn equals_the_full_rebuild_after_every_row(
            k in 1usize..4,
            raw in prop::collection::vec((prop::collection::vec(0u8..12, 3), any::<bool>()), 1..90),
        ) {
            // Few distinct values, so ties and duplicate rows are common.
            let rows: Vec<(Vec<f64>, bool)> = raw.into_iter().map(|(v, l)| (v[..k].iter().map(|&x| f64::from(x) * 0.5).collect(), l)).collect();
            same_as_full_rebuild(k, &rows);
        }
    }

    #[test]
    fn equals_the_full_rebuild_on_a_grasping_like_epoch() {
        // Labels decided by a clearance rule on (w, l, phi) with a little label noise: the
        // kind of data IE-ID3 grows on, long enough for restructuring deep in the tree.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let rows: Vec<(Vec<f64>, bool)> = (0..700)
            .map(|_| {
                let (h, w, l) = ((35.0 + 55.0 * next()).round(), (35.0 + 55.0 * next()).round(), (70.0 + 20.0 * next()).round());
                let (theta, phi) = (90.0 * next(), 90.0 * next());
                let extent = w * phi.to_radians().cos() + l * phi.to_radians().sin();
                (vec![h, w, l, theta, phi], (extent < 70.0) != (next() < 0.05))
            })
            .collect();
        let (decisions, searches) = same_as_full_rebuild(5, &rows);
        // The watch decides most splits of the big nodes without a search.
        assert!(searches * 2 < decisions, "{searches} full searches for {decisions} decisions");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        #[test]
        fn equals_the_full_rebuild_on_long_noisy_streams(
            raw in prop::collection::vec((prop::collection::vec(0u16..400, 4), 0u8..100), 150..320),
        ) {
            // Many distinct values and a noisy threshold rule: big nodes whose best cut
            // drifts, so the default watch decides, searches afresh and lets cuts go.
            let rows: Vec<(Vec<f64>, bool)> = raw
                .into_iter()
                .map(|(v, noise)| {
                    let x: Vec<f64> = v.iter().map(|&x| f64::from(x) * 0.25).collect();
                    let label = (x[0] + 0.5 * x[1] < 90.0) != (noise < 15);
                    (x, label)
                })
                .collect();
            same_as_full_rebuild(4, &rows);
        }
    }
}
