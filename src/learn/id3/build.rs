//! Growing the tree: the split search and the partition of presorted row orders.

use super::node::{Split, Tree, TreeNode};
use crate::learn::Dataset;

/// Gains must beat the incumbent by this much (bits) to replace it: the tie-break margin.
const TIE_MARGIN: f64 = 1e-12;

/// The best split found at a node.
struct Candidate {
    attribute: usize,
    threshold: f64,
    gain: f64,
}

/// Grows an unpruned tree on all rows of `data`.
pub(super) fn grow(data: &Dataset, min_gain: f64) -> Tree {
    let n = data.len();
    let k = data.n_attributes();
    let mut tree = Tree::empty(data.names().to_vec());
    if n == 0 {
        return tree;
    }
    // x·ln x for every count the builder can meet, so no logarithm is taken while searching.
    let xlnx: Vec<f64> = (0..=n).map(|c| if c == 0 { 0.0 } else { c as f64 * (c as f64).ln() }).collect();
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
        let Some(best) = best_split(data, &orders, start, end, positives, &xlnx) else { continue };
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
/// constant on the node's rows.
fn best_split(data: &Dataset, orders: &[Vec<u32>], start: usize, end: usize, positives: usize, xlnx: &[f64]) -> Option<Candidate> {
    let labels = data.labels();
    let count = end - start;
    let entropy_term = |n: usize, p: usize| xlnx[n] - xlnx[p] - xlnx[n - p];
    let parent = entropy_term(count, positives);
    let to_bits = 1.0 / (count as f64 * std::f64::consts::LN_2);
    let mut best: Option<Candidate> = None;
    for (attribute, order) in orders.iter().enumerate() {
        let column = data.column(attribute);
        let rows = &order[start..end];
        let mut left_pos = 0usize;
        for i in 0..count - 1 {
            let row = rows[i] as usize;
            left_pos += usize::from(labels[row]);
            let v = column[row];
            let next = column[rows[i + 1] as usize];
            if v >= next {
                continue;
            }
            let n_left = i + 1;
            let children = entropy_term(n_left, left_pos) + entropy_term(count - n_left, positives - left_pos);
            let gain = (parent - children) * to_bits;
            if best.as_ref().is_none_or(|b| gain > b.gain + TIE_MARGIN) {
                best = Some(Candidate { attribute, threshold: midpoint(v, next), gain });
            }
        }
    }
    best
}

/// The midpoint of two consecutive distinct values, guarded so that rounding never puts
/// the threshold on the upper value.
fn midpoint(v: f64, next: f64) -> f64 {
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
