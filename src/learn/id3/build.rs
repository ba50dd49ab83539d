//! Growing the tree: the split search and the partition of presorted row orders.

use super::node::{Split, Tree, TreeNode};
use crate::learn::Dataset;

/// Gains must beat the incumbent by this much (bits) to replace it: the tie-break margin.
const TIE_MARGIN: f64 = 1e-12;

/// The best split found at a node.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidate {
    pub(super) attribute: usize,
    pub(super) threshold: f64,
    pub(super) gain: f64,
}

/// `c·ln c` for every count `c` up to `n` (0 for 0), so no logarithm is taken while searching.
pub(super) fn xlnx_table(n: usize) -> Vec<f64> {
    let mut table = Vec::with_capacity(n + 1);
    extend_xlnx(&mut table, n);
    table
}

/// Extends an `xlnx_table` to cover counts up to `n`.
pub(super) fn extend_xlnx(table: &mut Vec<f64>, n: usize) {
    for c in table.len()..=n {
        table.push(if c == 0 { 0.0 } else { c as f64 * (c as f64).ln() });
    }
}

/// Grows an unpruned tree on all rows of `data`.
pub(super) fn grow(data: &Dataset, min_gain: f64) -> Tree {
    let n = data.len();
    let k = data.n_attributes();
    let mut tree = Tree::empty(data.names().to_vec());
    if n == 0 {
        return tree;
    }
    let xlnx = xlnx_table(n);
    let mut orders: Vec<Vec<u32>> = (0..k).map(|a| data.order(a).to_vec()).collect();
    let mut goes_left = vec![false; n];
    let mut scratch = vec![0u32; n];
    let labels = data.labels();

    tree.nodes.push(TreeNode::leaf(0, 0));
    let mut work = vec![(0usize, 0usize, n)];
    while let Some((node, start, end)) = work.pop() {
        let positives = orders[0][start..end].iter().filter(|&&i| labels[i as usize]).count();
        let count = end - start;
        tree.nodes[node] = TreeNode::leaf(positives as u32, (count - positives) as u32);
        if positives == 0 || positives == count {
            continue;
        }
        let rows: Vec<&[u32]> = orders.iter().map(|o| &o[start..end]).collect();
        let Some(best) = best_split(data, &rows, positives, &xlnx) else { continue };
        if best.gain <= min_gain {
            continue;
        }
        let column = data.column(best.attribute);
        for &i in &orders[0][start..end] {
            goes_left[i as usize] = column[i as usize] <= best.threshold;
        }
        let n_left = partition_all(&mut orders, start, end, &goes_left, &mut scratch);
        let left = tree.nodes.len();
        tree.nodes.push(TreeNode::leaf(0, 0));
        tree.nodes.push(TreeNode::leaf(0, 0));
        tree.nodes[node].split = Some(Split { attribute: best.attribute, threshold: best.threshold, left, right: left + 1 });
        // Right first so the left subtree is grown (and numbered) first.
        work.push((left + 1, start + n_left, end));
        work.push((left, start, start + n_left));
    }
    tree
}

/// The split with the highest gain over all attributes, or `None` when every attribute is
/// constant on the node's rows. `orders[a]` holds the node's rows sorted by (value of
/// attribute `a`, row index); the result depends on nothing else, so a subtree is a pure
/// function of its rows (what the incremental builder relies on).
///
/// Only *boundary points* are scored (Fayyad and Irani 1992, "On the handling of
/// continuous-valued attributes in decision tree generation"): a cut between two runs of
/// equal values that are both of one and the same class lies inside a run of that class,
/// where the children's entropy is strictly concave in the cut's position, so such a cut
/// is strictly worse than one end of its run and can never be the best, nor (its gain
/// being far more than [`TIE_MARGIN`] below the best) change which cut the scan keeps.
/// The cuts that are scored are scored in the same order as in an exhaustive scan, so the
/// result is the exhaustive scan's, split for split (a unit test compares the two).
pub(super) fn best_split(data: &Dataset, orders: &[&[u32]], positives: usize, xlnx: &[f64]) -> Option<Candidate> {
    best_split_seeing(data, orders, positives, xlnx, |_, _, _| {})
}

/// [`best_split`], also handing every scored (boundary) cut with its children's term
/// ([`children_nats`]) to `seen`: one pass for the incremental builder's watch.
pub(super) fn best_split_seeing(
    data: &Dataset,
    orders: &[&[u32]],
    positives: usize,
    xlnx: &[f64],
    mut seen: impl FnMut(usize, &Cut, f64),
) -> Option<Candidate> {
    let mut search = Search::new(orders[0].len(), positives, xlnx);
    boundary_cuts(data, orders, |attribute, cut| {
        let children = children_nats(xlnx, search.count, positives, cut);
        search.offer_scored(attribute, cut, children);
        seen(attribute, cut, children);
    });
    search.best
}

/// Calls `each` on every boundary point of every attribute, attribute by attribute, in the
/// order of the node's rows (`orders` as for [`best_split`]).
fn boundary_cuts(data: &Dataset, orders: &[&[u32]], mut each: impl FnMut(usize, &Cut)) {
    let labels = data.labels();
    for (attribute, rows) in orders.iter().enumerate() {
        let column = data.column(attribute);
        let mut left_pos = 0usize;
        // The run of equal values being read, and the cut before it (waiting to learn
        // whether this run's class makes it a boundary point) with the run before that.
        let (mut run_start, mut run_pos) = (0usize, 0usize);
        let mut pending: Option<(Cut, RunClass)> = None;
        for i in 0..rows.len() {
            let row = rows[i] as usize;
            let positive = usize::from(labels[row]);
            left_pos += positive;
            run_pos += positive;
            let v = column[row];
            let next = rows.get(i + 1).map(|&r| column[r as usize]);
            if next.is_some_and(|next| v >= next) {
                continue;
            }
            let class = RunClass::of(run_pos, i + 1 - run_start);
            if let Some((cut, before)) = pending.take() {
                if class == RunClass::Mixed || class != before {
                    each(attribute, &cut);
                }
            }
            if let Some(next) = next {
                pending = Some((Cut { n_left: i + 1, left_pos, below: v, above: next }, class));
            }
            (run_start, run_pos) = (i + 1, 0);
        }
    }
}

/// The best cut so far of one node's search, with the node's parent entropy.
struct Search<'a> {
    count: usize,
    positives: usize,
    parent: f64,
    to_bits: f64,
    xlnx: &'a [f64],
    best: Option<Candidate>,
}

impl<'a> Search<'a> {
    fn new(count: usize, positives: usize, xlnx: &'a [f64]) -> Self {
        let mut s = Search { count, positives, parent: 0.0, to_bits: 1.0 / (count as f64 * std::f64::consts::LN_2), xlnx, best: None };
        s.parent = s.entropy_term(count, positives);
        s
    }

    /// `n·H(p/n)` in nats.
    fn entropy_term(&self, n: usize, p: usize) -> f64 {
        self.xlnx[n] - self.xlnx[p] - self.xlnx[n - p]
    }

    /// Keeps `cut` of `attribute` if its gain beats the best so far by the tie margin.
    fn offer(&mut self, attribute: usize, cut: &Cut) {
        let children = children_nats(self.xlnx, self.count, self.positives, cut);
        self.offer_scored(attribute, cut, children);
    }

    /// [`Search::offer`] for a cut whose children's term is known.
    fn offer_scored(&mut self, attribute: usize, cut: &Cut, children: f64) {
        let gain = (self.parent - children) * self.to_bits;
        if self.best.as_ref().is_none_or(|b| gain > b.gain + TIE_MARGIN) {
            self.best = Some(Candidate { attribute, threshold: midpoint(cut.below, cut.above), gain });
        }
    }
}

/// A cut between two consecutive distinct values of one attribute at a node: the rows
/// below it (`n_left`) and their successes, and the values either side of it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Cut {
    pub(super) n_left: usize,
    pub(super) left_pos: usize,
    pub(super) below: f64,
    pub(super) above: f64,
}

/// The children's entropy term of `cut` at a node of `count` rows with `positives`
/// successes, `Σ n_side·H(side)` in nats: the lower, the higher the cut's gain. The one
/// formula every scorer uses, so gains compare bit for bit.
pub(super) fn children_nats(xlnx: &[f64], count: usize, positives: usize, cut: &Cut) -> f64 {
    let term = |n: usize, p: usize| xlnx[n] - xlnx[p] - xlnx[n - p];
    term(cut.n_left, cut.left_pos) + term(count - cut.n_left, positives - cut.left_pos)
}

/// `cut` of `attribute` as the split search reports it: its threshold and its gain,
/// computed exactly as [`best_split`] computes them.
pub(super) fn candidate(count: usize, positives: usize, xlnx: &[f64], attribute: usize, cut: &Cut) -> Candidate {
    let mut search = Search::new(count, positives, xlnx);
    search.offer(attribute, cut);
    search.best.expect("invariant: a search offered one cut keeps it")
}

/// Calls `each` on every cut between distinct values, attribute by attribute, in the order
/// of the node's rows (`orders` as for [`best_split`]).
#[cfg(test)]
pub(super) fn every_cut(data: &Dataset, orders: &[&[u32]], mut each: impl FnMut(usize, Cut)) {
    let labels = data.labels();
    for (attribute, rows) in orders.iter().enumerate() {
        let column = data.column(attribute);
        let mut left_pos = 0usize;
        for (i, pair) in rows.windows(2).enumerate() {
            left_pos += usize::from(labels[pair[0] as usize]);
            let (v, next) = (column[pair[0] as usize], column[pair[1] as usize]);
            if v < next {
                each(attribute, Cut { n_left: i + 1, left_pos, below: v, above: next });
            }
        }
    }
}

/// The classes in a run of equal values.
#[derive(Debug, Clone, Copy, PartialEq)]
enum RunClass {
    Positive,
    Negative,
    Mixed,
}

impl RunClass {
    fn of(positives: usize, n: usize) -> Self {
        match positives {
            0 => RunClass::Negative,
            p if p == n => RunClass::Positive,
            _ => RunClass::Mixed,
        }
    }
}

/// [`best_split`] scoring every cut between distinct values: the reference it is tested
/// against.
#[cfg(test)]
pub(super) fn best_split_every_cut(data: &Dataset, orders: &[&[u32]], positives: usize, xlnx: &[f64]) -> Option<Candidate> {
    let mut search = Search::new(orders[0].len(), positives, xlnx);
    every_cut(data, orders, |attribute, cut| search.offer(attribute, &cut));
    search.best
}

/// The midpoint of two consecutive distinct values, guarded so that rounding never puts
/// the threshold on the upper value.
pub(super) fn midpoint(v: f64, next: f64) -> f64 {
    let m = v + (next - v) / 2.0;
    if m >= next {
        v
    } else {
        m
    }
}

/// Stably partitions every attribute's order on `start..end` by `goes_left`; returns the
/// number of rows that went left.
fn partition_all(orders: &mut [Vec<u32>], start: usize, end: usize, goes_left: &[bool], scratch: &mut [u32]) -> usize {
    let mut n_left = 0;
    for order in orders.iter_mut() {
        let rows = &mut order[start..end];
        let mut l = 0;
        let mut r = 0;
        let right = &mut scratch[..rows.len()];
        for idx in 0..rows.len() {
            let row = rows[idx];
            if goes_left[row as usize] {
                rows[l] = row;
                l += 1;
            } else {
                right[r] = row;
                r += 1;
            }
        }
        rows[l..].copy_from_slice(&right[..r]);
        n_left = l;
    }
    n_left
}
