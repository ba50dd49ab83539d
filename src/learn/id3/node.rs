//! The fitted tree: an arena of nodes, queries over it, and its printed and JSON forms.

use serde::Serialize;
use std::fmt::Write as _;

/// A binary split `attribute <= threshold` (left) versus `> threshold` (right).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Split {
    /// Index of the attribute tested.
    pub attribute: usize,
    /// Rows with a value at or below this go left.
    pub threshold: f64,
    /// Arena index of the left child.
    pub left: usize,
    /// Arena index of the right child.
    pub right: usize,
}

/// A node with the class counts of the training rows that reach it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TreeNode {
    /// Successes among the node's rows.
    pub positives: u32,
    /// Failures among the node's rows.
    pub negatives: u32,
    /// The test, for an internal node; `None` for a leaf.
    pub split: Option<Split>,
}

impl TreeNode {
    pub(super) fn leaf(positives: u32, negatives: u32) -> Self {
        TreeNode { positives, negatives, split: None }
    }
    /// Rows reaching the node.
    pub fn count(&self) -> u32 {
        self.positives + self.negatives
    }
    /// The raw success rate `x/n` (0.5 for an empty node).
    pub fn success_rate(&self) -> f64 {
        if self.count() == 0 {
            0.5
        } else {
            f64::from(self.positives) / f64::from(self.count())
        }
    }
}

/// A leaf reachable from a percept, with its action box clipped to the action space.
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibleLeaf {
    /// Arena index of the leaf.
    pub node: usize,
    /// Lower end of each action interval (exclusive where it comes from a split).
    pub low: Vec<f64>,
    /// Upper end of each action interval.
    pub high: Vec<f64>,
}

/// A fitted classification tree. Node 0 is the root; an empty tree has no nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    pub(super) names: Vec<String>,
    pub(super) nodes: Vec<TreeNode>,
}

impl Tree {
    pub(super) fn empty(names: Vec<String>) -> Self {
        Tree { names, nodes: Vec::new() }
    }

    /// All nodes of the arena (node 0 is the root).
    pub fn nodes(&self) -> &[TreeNode] {
        &self.nodes
    }

    /// Attribute names, in row order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// `true` when the tree was fitted on no rows.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Number of leaves.
    pub fn n_leaves(&self) -> usize {
        self.nodes.iter().filter(|n| n.split.is_none()).count()
    }

    /// Length of the longest root-to-leaf path (0 for a single leaf or an empty tree).
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut stack = if self.is_empty() { vec![] } else { vec![(0usize, 0usize)] };
        while let Some((node, d)) = stack.pop() {
            deepest = deepest.max(d);
            if let Some(s) = self.nodes[node].split {
                stack.push((s.left, d + 1));
                stack.push((s.right, d + 1));
            }
        }
        deepest
    }

    /// The leaf a full row (all attributes) falls into, or `None` for an empty tree.
    pub fn leaf_for(&self, row: &[f64]) -> Option<&TreeNode> {
        let mut node = self.nodes.first()?;
        while let Some(s) = node.split {
            node = &self.nodes[if row[s.attribute] <= s.threshold { s.left } else { s.right }];
        }
        Some(node)
    }

    /// The tree's success probability for a row: the raw rate of its leaf (0.5 when empty).
    pub fn predict(&self, row: &[f64]) -> f64 {
        self.leaf_for(row).map_or(0.5, TreeNode::success_rate)
    }

    /// The feasible set F: every leaf whose perceptual intervals contain `percept`, where the
    /// first `percept.len()` attributes are perceptual and the rest are actions bounded by
    /// `[low, high]`. Leaves whose action box is empty inside those bounds are left out.
    pub fn feasible_leaves(&self, percept: &[f64], low: &[f64], high: &[f64]) -> Vec<FeasibleLeaf> {
        let n_p = percept.len();
        let mut out = Vec::new();
        if self.is_empty() {
            return out;
        }
        let mut stack = vec![(0usize, low.to_vec(), high.to_vec())];
        while let Some((node, lo, hi)) = stack.pop() {
            let Some(s) = self.nodes[node].split else {
                out.push(FeasibleLeaf { node, low: lo, high: hi });
                continue;
            };
            if s.attribute < n_p {
                let next = if percept[s.attribute] <= s.threshold { s.left } else { s.right };
                stack.push((next, lo, hi));
                continue;
            }
            let a = s.attribute - n_p;
            if s.threshold > lo[a] || (lo[a] == hi[a] && s.threshold >= lo[a]) {
                let mut left_hi = hi.clone();
                left_hi[a] = left_hi[a].min(s.threshold);
                stack.push((s.left, lo.clone(), left_hi));
            }
            if s.threshold < hi[a] {
                let mut right_lo = lo;
                right_lo[a] = right_lo[a].max(s.threshold);
                stack.push((s.right, right_lo, hi));
            }
        }
        // Depth-first with the right child on top: restore left-to-right order.
        out.sort_by_key(|l| l.node);
        out
    }

    /// Fraction of rows whose [`predicts_success`](crate::learn::predicts_success) label
    /// matches their outcome.
    pub fn accuracy<'a>(&self, rows: impl IntoIterator<Item = (&'a [f64], bool)>) -> f64 {
        let (mut right, mut total) = (0usize, 0usize);
        for (row, label) in rows {
            total += 1;
            right += usize::from(crate::learn::predicts_success(self.predict(row)) == label);
        }
        if total == 0 {
            f64::NAN
        } else {
            right as f64 / total as f64
        }
    }

    /// A readable indented listing, one line per node.
    pub fn render(&self) -> String {
        let mut out = String::new();
        if self.is_empty() {
            out.push_str("(empty tree: no exemplars)\n");
            return out;
        }
        self.render_node(0, 0, &mut out);
        out
    }

    fn render_node(&self, node: usize, indent: usize, out: &mut String) {
        let n = &self.nodes[node];
        let pad = "  ".repeat(indent);
        match n.split {
            None => {
                let _ = writeln!(out, "{pad}leaf: {} success / {} failure (p = {:.3})", n.positives, n.negatives, n.success_rate());
            }
            Some(s) => {
                let name = &self.names[s.attribute];
                let _ = writeln!(out, "{pad}{name} <= {:.6}  [{} / {}]", s.threshold, n.positives, n.negatives);
                self.render_node(s.left, indent + 1, out);
                let _ = writeln!(out, "{pad}{name} > {:.6}", s.threshold);
                self.render_node(s.right, indent + 1, out);
            }
        }
    }

    /// The tree as nested JSON: internal nodes with attribute, threshold and counts; leaves
    /// with counts and their interval on every attribute (`null` for an unbounded end).
    pub fn to_json(&self) -> serde_json::Value {
        if self.is_empty() {
            return serde_json::Value::Null;
        }
        let k = self.names.len();
        self.node_json(0, vec![f64::NEG_INFINITY; k], vec![f64::INFINITY; k])
    }

    fn node_json(&self, node: usize, lo: Vec<f64>, hi: Vec<f64>) -> serde_json::Value {
        let n = &self.nodes[node];
        let finite = |v: f64| if v.is_finite() { serde_json::json!(v) } else { serde_json::Value::Null };
        match n.split {
            None => {
                let intervals: serde_json::Map<String, serde_json::Value> = self
                    .names
                    .iter()
                    .enumerate()
                    .map(|(a, name)| (name.clone(), serde_json::json!([finite(lo[a]), finite(hi[a])])))
                    .collect();
                serde_json::json!({
                    "leaf": true, "successes": n.positives, "failures": n.negatives,
                    "success_rate": n.success_rate(), "intervals": intervals,
                })
            }
            Some(s) => {
                let (mut left_hi, mut right_lo) = (hi.clone(), lo.clone());
                left_hi[s.attribute] = s.threshold;
                right_lo[s.attribute] = s.threshold;
                serde_json::json!({
                    "leaf": false, "attribute": self.names[s.attribute], "threshold": s.threshold,
                    "successes": n.positives, "failures": n.negatives,
                    "left": self.node_json(s.left, lo, left_hi),
                    "right": self.node_json(s.right, right_lo, hi),
                })
            }
        }
    }
}
