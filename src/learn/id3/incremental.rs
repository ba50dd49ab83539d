//! Growing the tree one exemplar at a time, with the result of growing it afresh.
//!
//! IE-ID3 rebuilds its tree from all exemplars after every trial (section 2 of the paper).
//! Rebuilding from scratch costs O(k·n·depth) per exemplar, so long epochs slow down
//! quadratically. [`GrowingTree`] keeps the unpruned tree together with every node's rows
//! (sorted per attribute) and, for a new exemplar, revisits only the nodes on its path:
//!
//! * A node's split is a pure function of its rows ([`best_split`] reads nothing else), and a
//!   subtree a pure function of its root's rows. A new row changes the rows of exactly the
//!   nodes it passes through, so every other subtree stays as it was.
//! * On the path, each node's best split is searched again on its rows plus the new one. If
//!   it is the same split (attribute and threshold, bit for bit) the row goes on to the child
//!   it falls in; otherwise the node's subtree is grown afresh from its rows.
//!
//! [`GrowingTree::tree`] numbers the nodes exactly as [`super::build::grow`] does, so the
//! unpruned tree, and hence the pruned one, equals the full rebuild's node for node (a
//! property test checks this after every row).

use super::build::{best_split, extend_xlnx, Candidate};
use super::node::{Split, Tree, TreeNode};
use crate::learn::Dataset;

/// A split of a [`GrowingTree`] node, with its children's arena indices.
#[derive(Debug, Clone, Copy)]
struct GrowingSplit {
    attribute: usize,
    threshold: f64,
    left: usize,
    right: usize,
}

/// A node with its rows, sorted by (value, row index) for every attribute.
#[derive(Debug, Clone)]
struct GrowingNode {
    positives: u32,
    orders: Vec<Vec<u32>>,
    split: Option<GrowingSplit>,
}

impl GrowingNode {
    fn count(&self) -> usize {
        self.orders[0].len()
    }
}

/// The unpruned ID3 tree of a [`Dataset`], kept up to date row by row.
#[derive(Debug, Clone)]
pub struct GrowingTree {
    min_gain: f64,
    /// Arena of nodes; `free` lists the slots of subtrees that were grown afresh.
    nodes: Vec<GrowingNode>,
    free: Vec<usize>,
    root: Option<usize>,
    /// Rows inserted so far (rows `0..rows` of the dataset).
    rows: usize,
    xlnx: Vec<f64>,
}

impl GrowingTree {
    /// An empty tree that splits only on gains above `min_gain` bits.
    pub fn new(min_gain: f64) -> Self {
        GrowingTree { min_gain, nodes: Vec::new(), free: Vec::new(), root: None, rows: 0, xlnx: vec![0.0] }
    }

    /// Takes in every row of `data` not inserted yet, in row order, updating only the
    /// nodes each new row passes through.
    pub fn update(&mut self, data: &Dataset) {
        extend_xlnx(&mut self.xlnx, data.len());
        while self.rows < data.len() {
            let row = u32::try_from(self.rows).expect("invariant: the dataset holds fewer than 2^32 rows");
            self.insert(data, row);
            self.rows += 1;
        }
    }

    /// Inserts `row`, the dataset's newest row so far.
    fn insert(&mut self, data: &Dataset, row: u32) {
        let label = data.labels()[row as usize];
        let mut at = match self.root {
            Some(root) => root,
            None => {
                let root = self.alloc(GrowingNode { positives: 0, orders: vec![Vec::new(); data.n_attributes()], split: None });
                self.root = Some(root);
                root
            }
        };
        loop {
            let node = &mut self.nodes[at];
            for (a, order) in node.orders.iter_mut().enumerate() {
                let column = data.column(a);
                let v = column[row as usize];
                // The new row has the largest index, so it goes after every equal value.
                let pos = order.partition_point(|&j| column[j as usize] <= v);
                order.insert(pos, row);
            }
            node.positives += u32::from(label);
            let best = self.best(data, at);
            match (best, self.nodes[at].split) {
                (Some(b), Some(s)) if b.attribute == s.attribute && b.threshold.to_bits() == s.threshold.to_bits() => {
                    at = if data.column(s.attribute)[row as usize] <= s.threshold { s.left } else { s.right };
                }
                _ => {
                    self.regrow(data, at, best);
                    return;
                }
            }
        }
    }

    /// The split node `at` takes, as the full builder decides it: none when the node is
    /// pure, when every attribute is constant on it, or when the best gain is too small.
    fn best(&self, data: &Dataset, at: usize) -> Option<Candidate> {
        let node = &self.nodes[at];
        let (positives, count) = (node.positives as usize, node.count());
        if positives == 0 || positives == count {
            return None;
        }
        let rows: Vec<&[u32]> = node.orders.iter().map(Vec::as_slice).collect();
        best_split(data, &rows, positives, &self.xlnx).filter(|b| b.gain > self.min_gain)
    }

    /// Grows the subtree at `at` afresh from its rows, its own split being `best`.
    fn regrow(&mut self, data: &Dataset, at: usize, best: Option<Candidate>) {
        self.release_children(at);
        let mut work = vec![(at, best)];
        while let Some((node, best)) = work.pop() {
            let Some(b) = best else { continue };
            let column = data.column(b.attribute);
            let (left, right) = partition(&self.nodes[node].orders, |r| column[r as usize] <= b.threshold);
            let positives = |orders: &[Vec<u32>]| orders[0].iter().filter(|&&r| data.labels()[r as usize]).count() as u32;
            let (pl, pr) = (positives(&left), positives(&right));
            let l = self.alloc(GrowingNode { positives: pl, orders: left, split: None });
            let r = self.alloc(GrowingNode { positives: pr, orders: right, split: None });
            self.nodes[node].split = Some(GrowingSplit { attribute: b.attribute, threshold: b.threshold, left: l, right: r });
            work.push((l, self.best(data, l)));
            work.push((r, self.best(data, r)));
        }
    }

    /// Turns `at` into a leaf, returning its descendants' slots to the free list.
    fn release_children(&mut self, at: usize) {
        let mut stack: Vec<usize> = self.nodes[at].split.take().map(|s| vec![s.left, s.right]).unwrap_or_default();
        while let Some(i) = stack.pop() {
            if let Some(s) = self.nodes[i].split.take() {
                stack.extend([s.left, s.right]);
            }
            self.nodes[i].orders = Vec::new();
            self.free.push(i);
        }
    }

    fn alloc(&mut self, node: GrowingNode) -> usize {
        match self.free.pop() {
            Some(i) => {
                self.nodes[i] = node;
                i
            }
            None => {
                self.nodes.push(node);
                self.nodes.len() - 1
            }
        }
    }

    /// The unpruned tree over attributes `names`, numbered as the full builder numbers it
    /// (children in pairs, the left subtree first).
    pub fn tree(&self, names: &[String]) -> Tree {
        let mut tree = Tree::empty(names.to_vec());
        let Some(root) = self.root else { return tree };
        tree.nodes.push(TreeNode::leaf(0, 0));
        let mut work = vec![(root, 0usize)];
        while let Some((g, t)) = work.pop() {
            let node = &self.nodes[g];
            tree.nodes[t] = TreeNode::leaf(node.positives, node.count() as u32 - node.positives);
            if let Some(s) = node.split {
                let left = tree.nodes.len();
                tree.nodes.push(TreeNode::leaf(0, 0));
                tree.nodes.push(TreeNode::leaf(0, 0));
                tree.nodes[t].split = Some(Split { attribute: s.attribute, threshold: s.threshold, left, right: left + 1 });
                work.push((s.right, left + 1));
                work.push((s.left, left));
            }
        }
        tree
    }
}

/// Every attribute's order split stably into the rows where `goes_left` holds and the rest.
fn partition(orders: &[Vec<u32>], goes_left: impl Fn(u32) -> bool) -> (Vec<Vec<u32>>, Vec<Vec<u32>>) {
    orders.iter().map(|order| order.iter().partition::<Vec<u32>, _>(|&&r| goes_left(r))).unzip()
}
