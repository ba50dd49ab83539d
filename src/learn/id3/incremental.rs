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
//! * On the path, each node's best split is decided again on its rows plus the new one. If
//!   it is the same split (attribute and threshold, bit for bit) the row goes on to the child
//!   it falls in; otherwise the node's subtree is grown afresh from its rows.
//! * On big nodes the split search itself is mostly skipped. A cut's children's entropy
//!   term (in count form, `Σ n_side·H(side)`, [`children_nats`]; the lower, the higher the
//!   gain) never decreases when a row is added, and on average grows by less than ln 2 per
//!   row. So after a full search a node of [`WATCHED_NODE_ROWS`] rows or more keeps, in a
//!   [`Watch`], every boundary point within [`WATCH_BAND`] nats of the best, with exact
//!   counts updated row by row, and a floor under all the others. While the best watched
//!   cut stays ahead of the second and of the floor by more than a rounding margin, it is
//!   the split the full search would return (the same cut, threshold and gain, bit for bit);
//!   otherwise the node is searched afresh. A long epoch's root then costs about one search
//!   per few dozen rows instead of one per row.
//!
//! [`GrowingTree::tree`] numbers the nodes exactly as [`super::build::grow`] does, so the
//! unpruned tree, and hence the pruned one, equals the full rebuild's node for node (a
//! property test checks this after every row).

use super::build::{best_split, best_split_seeing, candidate, children_nats, extend_xlnx, Candidate, Cut};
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
    /// The cuts that could become the best since the last full search (none while the node
    /// is pure or before its first search).
    watch: Option<Watch>,
}

impl GrowingNode {
    fn count(&self) -> usize {
        self.orders[0].len()
    }
}

/// How far (in nats of the children's entropy term) behind the best cut a cut may be and
/// still be watched. Wider: fewer full searches, more cuts updated per row.
const WATCH_BAND: f64 = 24.0;

/// Nodes with fewer rows are searched afresh every time: their search is cheaper than the
/// watch's bookkeeping.
const WATCHED_NODE_ROWS: usize = 200;

/// When a node keeps a [`Watch`] and how wide it is: [`WATCHED_NODE_ROWS`] and [`WATCH_BAND`]
/// (tests narrow both to exercise the watch on small data).
#[derive(Debug, Clone, Copy)]
pub(super) struct WatchPolicy {
    pub(super) rows: usize,
    pub(super) band: f64,
}

/// A node's candidate cuts between full searches (each a boundary point when it was taken
/// in, Fayyad and Irani: only boundary points can be the best), kept with exact counts, and a
/// lower bound on the children's term of every other boundary point.
///
/// A new row changes which cuts are boundary points only next to its own value: the cut
/// just below the run of its value and the cut just above (a cut elsewhere keeps the runs
/// either side of it). Those two are taken in, exactly, with every row, so the watched cuts
/// and the floor together always cover every boundary point of the node.
#[derive(Debug, Clone)]
struct Watch {
    /// Each cut with its attribute and its children's term as last computed.
    cuts: Vec<(usize, Cut, f64)>,
    /// No unwatched boundary point has a lower children's term (terms only grow as rows
    /// are added).
    floor: f64,
}

impl Watch {
    /// The full search on a node's rows, and the watch it leaves behind.
    fn search(data: &Dataset, orders: &[&[u32]], positives: usize, xlnx: &[f64], band: f64) -> (Option<Candidate>, Watch) {
        let mut watch = Watch { cuts: Vec::new(), floor: f64::INFINITY };
        let mut lowest = f64::INFINITY;
        let best = best_split_seeing(data, orders, positives, xlnx, |attribute, cut, term| {
            lowest = lowest.min(term);
            watch.cuts.push((attribute, *cut, term));
        });
        watch.keep_within(lowest + band);
        (best, watch)
    }

    /// Lets the cuts whose last term exceeds `limit` go, into the floor.
    fn keep_within(&mut self, limit: f64) {
        let floor = &mut self.floor;
        self.cuts.retain(|&(_, _, term)| {
            if term > limit {
                *floor = floor.min(term);
            }
            term <= limit
        });
    }

    /// Takes `row` (with success `label`) into the watch of a node whose rows are `orders`
    /// (`positives` successes) before the row joins them: every watched cut counts the row
    /// on its side (a cut the row's value falls inside becomes two), and the cuts either
    /// side of the row's value are taken in.
    fn take_row(&mut self, data: &Dataset, orders: &[Vec<u32>], positives: usize, row: u32, label: bool) {
        let y = usize::from(label);
        for i in 0..self.cuts.len() {
            let (attribute, cut, term) = &mut self.cuts[i];
            let v = data.column(*attribute)[row as usize];
            if v <= cut.below {
                cut.n_left += 1;
                cut.left_pos += y;
            } else if v < cut.above {
                let upper = (*attribute, Cut { n_left: cut.n_left + 1, left_pos: cut.left_pos + y, below: v, above: cut.above }, *term);
                cut.above = v;
                self.cuts.push(upper);
            }
        }
        for (attribute, order) in orders.iter().enumerate() {
            for cut in cuts_beside(data, attribute, order, positives, row, y) {
                if !self.cuts.iter().any(|(a, c, _)| *a == attribute && c.below.to_bits() == cut.below.to_bits()) {
                    self.cuts.push((attribute, cut, f64::NEG_INFINITY));
                }
            }
        }
    }

    /// The full search's result on the node's current rows, when the watch can prove it:
    /// the best watched cut ahead of the second and of the floor by more than a margin that
    /// dwarfs both rounding and the search's tie margin. `None`: search afresh. Cuts that
    /// fell more than `band` behind the best leave the watch for the floor.
    fn decide(&mut self, count: usize, positives: usize, xlnx: &[f64], band: f64) -> Option<Option<Candidate>> {
        let (mut best, mut lowest, mut second) = (0, f64::INFINITY, f64::INFINITY);
        for (i, (_, cut, term)) in self.cuts.iter_mut().enumerate() {
            *term = children_nats(xlnx, count, positives, cut);
            if *term < lowest {
                (best, lowest, second) = (i, *term, lowest);
            } else {
                second = second.min(*term);
            }
        }
        if self.cuts.is_empty() {
            return self.floor.is_infinite().then_some(None);
        }
        let margin = 1e-7 * count as f64;
        let found = (second - lowest > margin && self.floor - lowest > margin).then(|| {
            let (attribute, cut, _) = &self.cuts[best];
            candidate(count, positives, xlnx, *attribute, cut)
        });
        self.keep_within(lowest + band);
        found.map(Some)
    }
}

/// The cuts of `attribute` just below and just above the value of `row` at a node whose rows
/// (sorted on the attribute, `positives` successes) are `order`, counted as they are once the
/// row (success `y`) has joined.
fn cuts_beside(data: &Dataset, attribute: usize, order: &[u32], positives: usize, row: u32, y: usize) -> impl Iterator<Item = Cut> {
    let (column, labels) = (data.column(attribute), data.labels());
    let v = column[row as usize];
    let below = order.partition_point(|&j| column[j as usize] < v);
    let through = order.partition_point(|&j| column[j as usize] <= v);
    let successes = |rows: &[u32]| rows.iter().filter(|&&j| labels[j as usize]).count();
    // Successes strictly below v, counted from the nearer end.
    let pos_below = if below <= order.len() / 2 { successes(&order[..below]) } else { positives - successes(&order[below..]) };
    let pos_through = pos_below + successes(&order[below..through]);
    let under = (below > 0).then(|| Cut { n_left: below, left_pos: pos_below, below: column[order[below - 1] as usize], above: v });
    let over = (through < order.len()).then(|| Cut {
        n_left: through + 1,
        left_pos: pos_through + y,
        below: v,
        above: column[order[through] as usize],
    });
    under.into_iter().chain(over)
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
    /// Splits decided on watched-size mixed nodes, and how many of them took a full search.
    decisions: u64,
    searches: u64,
    watch: WatchPolicy,
}

impl GrowingTree {
    /// An empty tree that splits only on gains above `min_gain` bits.
    pub fn new(min_gain: f64) -> Self {
        Self::with_watch(min_gain, WatchPolicy { rows: WATCHED_NODE_ROWS, band: WATCH_BAND })
    }

    /// [`GrowingTree::new`] with another watch policy.
    pub(super) fn with_watch(min_gain: f64, watch: WatchPolicy) -> Self {
        let xlnx = vec![0.0];
        GrowingTree { min_gain, nodes: Vec::new(), free: Vec::new(), root: None, rows: 0, xlnx, decisions: 0, searches: 0, watch }
    }

    /// How many splits were decided so far on mixed nodes big enough to keep a watch, and how
    /// many of those needed a full split search (the watch decided the rest): what the
    /// watches save. Smaller nodes are always searched and not counted.
    pub fn search_counts(&self) -> (u64, u64) {
        (self.decisions, self.searches)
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
                let root =
                    self.alloc(GrowingNode { positives: 0, orders: vec![Vec::new(); data.n_attributes()], split: None, watch: None });
                self.root = Some(root);
                root
            }
        };
        loop {
            let node = &mut self.nodes[at];
            if let Some(watch) = node.watch.as_mut() {
                watch.take_row(data, &node.orders, node.positives as usize, row, label);
            }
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
    /// Decided by the node's [`Watch`] where it can, by a full search (which renews the watch)
    /// where it cannot.
    fn best(&mut self, data: &Dataset, at: usize) -> Option<Candidate> {
        let node = &mut self.nodes[at];
        let (positives, count) = (node.positives as usize, node.count());
        if positives == 0 || positives == count {
            node.watch = None;
            return None;
        }
        let rows: Vec<&[u32]> = node.orders.iter().map(Vec::as_slice).collect();
        if count < self.watch.rows {
            node.watch = None;
            return best_split(data, &rows, positives, &self.xlnx).filter(|b| b.gain > self.min_gain);
        }
        self.decisions += 1;
        let decided = node.watch.as_mut().and_then(|w| w.decide(count, positives, &self.xlnx, self.watch.band));
        let best = decided.unwrap_or_else(|| {
            self.searches += 1;
            let (best, watch) = Watch::search(data, &rows, positives, &self.xlnx, self.watch.band);
            node.watch = Some(watch);
            best
        });
        best.filter(|b| b.gain > self.min_gain)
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
            let l = self.alloc(GrowingNode { positives: pl, orders: left, split: None, watch: None });
            let r = self.alloc(GrowingNode { positives: pr, orders: right, split: None, watch: None });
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
            self.nodes[i].watch = None;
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
