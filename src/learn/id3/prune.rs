//! C4.5 pessimistic (error-based) pruning, as section 3.2 step 4 of the paper prescribes.
//!
//! **Source followed:** Quinlan, *C4.5: Programs for Machine Learning* (1993), release 8
//! `stats.c`, function `AddErrs` (also printed in the book, pp. 278–279). For a node with `N`
//! training rows of which `E` are misclassified by its majority class, the pessimistic
//! error count is `E + AddErrs(N, E)`, the upper limit of a binomial confidence interval
//! at confidence factor `CF`:
//!
//! * `E = 0`: `N·(1 − CF^(1/N))` (the exact binomial bound);
//! * `0 < E < 1`: linear interpolation between the `E = 0` and `E = 1` values;
//! * `E + 0.5 ≥ N`: `0.67·(N − E)`;
//! * otherwise the normal approximation with continuity correction,
//!   `N·(E + 0.5 + z²/2 + z·sqrt(z²/4 + (E + 0.5)(1 − (E + 0.5)/N))) / (N + z²) − E`,
//!   where `z` is **interpolated linearly in C4.5's table** of normal deviates
//!   (`CF = 0.025` gives `z = 2.075`, not the exact 1.960).
//!
//! **Differences from Weka's J48** (`weka.classifiers.trees.j48.Stats.addErrs`): J48 takes the
//! exact deviate `Φ⁻¹(1 − CF)` instead of C4.5's interpolated table, returns `max(N − E, 0)`
//! instead of `0.67·(N − E)` when `E + 0.5 ≥ N`, and also performs subtree raising and
//! collapses with a 0.1 slack (`leaf ≤ tree + 0.1`). Here, following the paper's wording,
//! a node's children are collapsed when the sum of their pessimistic errors strictly
//! exceeds the node's own; there is no subtree raising.

use super::node::Tree;

/// C4.5's table of confidence factors and the normal deviates C4.5 associates with them.
const CF_TABLE: [f64; 9] = [0.0, 0.001, 0.005, 0.01, 0.05, 0.10, 0.20, 0.40, 1.00];
const DEV_TABLE: [f64; 9] = [4.0, 3.09, 2.58, 2.33, 1.65, 1.28, 0.84, 0.25, 0.00];

/// C4.5's deviate for confidence factor `cf`, interpolated linearly in its table.
pub fn c45_deviate(cf: f64) -> f64 {
    let i = CF_TABLE.iter().position(|&v| cf <= v).unwrap_or(CF_TABLE.len() - 1).max(1);
    DEV_TABLE[i - 1] + (DEV_TABLE[i] - DEV_TABLE[i - 1]) * (cf - CF_TABLE[i - 1]) / (CF_TABLE[i] - CF_TABLE[i - 1])
}

/// `AddErrs(N, E)`: the extra errors if the error rate rises to the upper confidence limit.
///
/// ```
/// use graspbench::learn::prune::add_errs;
/// // No errors among 1 row at CF = 0.25: 1 − 0.25 = 0.75 extra errors.
/// assert!((add_errs(1.0, 0.0, 0.25) - 0.75).abs() < 1e-12);
/// ```
pub fn add_errs(n: f64, e: f64, cf: f64) -> f64 {
    if e < 1e-6 {
        return n * (1.0 - (cf.ln() / n).exp());
    }
    if e < 0.9999 {
        let base = n * (1.0 - (cf.ln() / n).exp());
        return base + e * (add_errs(n, 1.0, cf) - base);
    }
    if e + 0.5 >= n {
        return 0.67 * (n - e);
    }
    let z = c45_deviate(cf);
    let coeff = z * z;
    let pr = (e + 0.5 + coeff / 2.0 + (coeff * ((e + 0.5) * (1.0 - (e + 0.5) / n) + coeff / 4.0)).sqrt()) / (n + coeff);
    n * pr - e
}

/// The pessimistic error count of a node treated as a leaf.
fn leaf_errors(positives: u32, negatives: u32, cf: f64) -> f64 {
    let n = f64::from(positives + negatives);
    let e = f64::from(positives.min(negatives));
    e + add_errs(n, e, cf)
}

/// Prunes `tree` bottom-up at confidence factor `cf`, then drops the orphaned nodes.
pub fn prune(tree: &mut Tree, cf: f64) {
    // Children always have larger arena indices than their parent, so a reverse sweep
    // visits every subtree before its root.
    let mut estimate = vec![0.0; tree.nodes.len()];
    for i in (0..tree.nodes.len()).rev() {
        let node = tree.nodes[i];
        let as_leaf = leaf_errors(node.positives, node.negatives, cf);
        estimate[i] = match node.split {
            None => as_leaf,
            Some(s) => {
                let subtree = estimate[s.left] + estimate[s.right];
                if subtree > as_leaf {
                    tree.nodes[i].split = None;
                    as_leaf
                } else {
                    subtree
                }
            }
        };
    }
    compact(tree);
}

/// Renumbers the reachable nodes in depth-first order (left first), dropping the rest.
fn compact(tree: &mut Tree) {
    if tree.nodes.is_empty() {
        return;
    }
    let old = std::mem::take(&mut tree.nodes);
    let mut stack = vec![(0usize, usize::MAX, false)];
    while let Some((i, parent, is_right)) = stack.pop() {
        let new_index = tree.nodes.len();
        tree.nodes.push(old[i]);
        if parent != usize::MAX {
            let split = tree.nodes[parent].split.as_mut().expect("invariant: parent is a split");
            if is_right {
                split.right = new_index;
            } else {
                split.left = new_index;
            }
        }
        if let Some(s) = old[i].split {
            stack.push((s.right, new_index, true));
            stack.push((s.left, new_index, false));
        }
    }
}
