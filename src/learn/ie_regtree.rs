//! IE over a regression tree: the paper's section 4.3 proposal. Kaelbling's real-valued
//! interval estimation (1990, pp. 74–75) over a CART-style regression tree (Breiman et al.
//! 1984) of the graded outcome, the grasp quality in [0, 1], over the joint
//! perception–action space.
//!
//! The tree is rebuilt from every exemplar after each one, as IE-ID3 rebuilds its tree (the
//! paper's footnote: fast enough). A node splits on the feature and threshold that most
//! reduce the sum of squared deviations of the qualities (CART's variance reduction), kept
//! only where the reduction is significant: the split's F statistic, reduction over the
//! children's mean square with n − 2 degrees of freedom, above the F(1, n − 2) quantile at
//! `split_alpha` over the number of candidate splits compared (Bonferroni), and each child
//! with at least `min_leaf` exemplars. Choosing works as
//! IE-ID3's (section 2.1): the percept fixes the feasible leaves, each an action box; the
//! learner draws uniformly in the leaf whose upper bound of the mean quality is highest,
//! ties broken uniformly. The bound is Student's t: `mean + t(1 − α/2, n − 1)·s/√n`, with
//! `s² = (SSE + σ₀²)/n`, the leaf's squared deviations and one prior pseudo-deviation of σ₀
//! = `prior_sd` (0.5, the largest standard deviation a quantity in [0, 1] has), so a leaf of
//! three equal qualities is not yet certain; a leaf with fewer than two exemplars has an
//! infinite bound and is tried first. Prediction (a success probability) is the raw success
//! rate of the leaf (½ before any data); the greedy choice takes the leaf of highest mean
//! quality. On a task whose oracle grades nothing finer than success, the quality is the
//! outcome as 0 or 1 and the tree is a regression tree of the success rate.
//!
//! Percept fields with many values (a range image, points) enter through a few summaries
//! each ([`Features`]), so the tree reads every percept level at a cost that does not grow
//! with the image.

use super::id3::FeasibleLeaf;
use super::ie_id3::{choose_leaf, Choice};
use super::{Action, ActionSpace, Field, Learner, LearnerError, Outcome, Percept};
use crate::seed::ExpRng;
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

/// Settings of [`IeRegTree`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IeRegTreeParams {
    /// Interval-estimation confidence α: the bound uses t(1 − α/2) (IE-ID3's 0.125).
    pub alpha: f64,
    /// Significance a split's variance reduction must reach (its F test's level).
    pub split_alpha: f64,
    /// Fewest exemplars in a child of a split.
    pub min_leaf: usize,
    /// Deepest a leaf may lie (the root is depth 0).
    pub max_depth: usize,
    /// The prior pseudo-deviation σ₀ added to each leaf's squared deviations.
    pub prior_sd: f64,
}

impl Default for IeRegTreeParams {
    fn default() -> Self {
        IeRegTreeParams { alpha: 0.125, split_alpha: 0.05, min_leaf: 3, max_depth: 12, prior_sd: 0.5 }
    }
}

/// How a percept becomes the tree's percept features: a scalar field as it is; an array of
/// shape `[n, c]` with `c ≤ 4` (points) the least and the greatest value of each column (the
/// points' bounding box); another two-dimensional array (an image) the means of its 4 × 4
/// blocks; any other array the means of 16 equal runs of its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    parts: Vec<Part>,
}

/// One field's place in the percept and how it is summarised.
#[derive(Debug, Clone, PartialEq)]
enum Part {
    Scalar(usize),
    Columns { start: usize, rows: usize, cols: usize },
    Blocks { start: usize, rows: usize, cols: usize },
    Runs { start: usize, len: usize },
}

/// Blocks per side of an image.
const POOL: usize = 4;
/// Runs of an array of another shape.
const RUNS: usize = 16;

impl Features {
    /// The features of percepts made of `fields`.
    pub fn new(fields: &[Field]) -> Self {
        let mut start = 0;
        let parts = fields
            .iter()
            .map(|f| {
                let part = match f.shape.as_slice() {
                    [] => Part::Scalar(start),
                    &[rows, cols] if cols <= 4 => Part::Columns { start, rows, cols },
                    &[rows, cols] => Part::Blocks { start, rows, cols },
                    _ => Part::Runs { start, len: f.len() },
                };
                start += f.len();
                part
            })
            .collect();
        Features { parts }
    }

    /// The features of `percept` (a value missing from a short percept counts as 0).
    pub fn of(&self, percept: &[f64]) -> Vec<f64> {
        let at = |i: usize| percept.get(i).copied().unwrap_or(0.0);
        let mut out = Vec::new();
        for part in &self.parts {
            match *part {
                Part::Scalar(i) => out.push(at(i)),
                Part::Columns { start, rows, cols } => {
                    for c in 0..cols {
                        let column = (0..rows).map(|r| at(start + r * cols + c));
                        let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
                        out.extend([lo, hi].map(|v| if v.is_finite() { v } else { 0.0 }));
                    }
                }
                Part::Blocks { start, rows, cols } => out.extend(block_means(|r, c| at(start + r * cols + c), rows, cols)),
                Part::Runs { start, len } => {
                    out.extend((0..RUNS).map(|k| mean_of((k * len / RUNS..(k + 1) * len / RUNS).map(|i| at(start + i)))))
                }
            }
        }
        out
    }
}

/// The means of an image's [`POOL`] × [`POOL`] blocks, row by row.
fn block_means(at: impl Fn(usize, usize) -> f64, rows: usize, cols: usize) -> Vec<f64> {
    let span = |k: usize, n: usize| k * n / POOL..(k + 1) * n / POOL;
    let mut out = Vec::with_capacity(POOL * POOL);
    for br in 0..POOL {
        for bc in 0..POOL {
            out.push(mean_of(span(br, rows).flat_map(|r| span(bc, cols).map(move |c| (r, c))).map(|(r, c)| at(r, c))));
        }
    }
    out
}

/// The mean of `values`, 0 for none.
fn mean_of(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// One exemplar: its features (percept features, then the action), quality and success.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    x: Vec<f64>,
    quality: f64,
    success: bool,
}

/// A node of the regression tree.
#[derive(Debug, Clone, PartialEq)]
enum Node {
    /// A leaf with the statistics of its exemplars.
    Leaf(LeafStats),
    /// `x[feature] <= threshold` goes to `left`, otherwise to `right` (arena indices).
    Split { feature: usize, threshold: f64, left: usize, right: usize },
}

/// What a leaf knows of its exemplars.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeafStats {
    /// How many.
    pub n: usize,
    /// Their mean quality.
    pub mean: f64,
    /// The sum of their squared deviations from it.
    pub sse: f64,
    /// How many succeeded.
    pub successes: usize,
}

impl LeafStats {
    fn of(rows: &[&Row]) -> Self {
        let n = rows.len();
        let mean = mean_of(rows.iter().map(|r| r.quality));
        let sse = rows.iter().map(|r| (r.quality - mean).powi(2)).sum();
        LeafStats { n, mean, sse, successes: rows.iter().filter(|r| r.success).count() }
    }
}

/// The best split of a node's rows: feature, threshold and the reduction of squared deviations.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Split {
    feature: usize,
    threshold: f64,
    gain: f64,
    sse_children: f64,
    /// How many (feature, threshold) pairs were compared to find it.
    candidates: usize,
}

/// A regression tree of the quality (node 0 the root; no nodes before any data).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RegTree {
    nodes: Vec<Node>,
}

impl RegTree {
    /// The tree of `rows` grown with `params`.
    fn fit(rows: &[Row], params: &IeRegTreeParams) -> Self {
        let mut tree = RegTree::default();
        if !rows.is_empty() {
            let all: Vec<&Row> = rows.iter().collect();
            tree.grow(all, 0, params);
        }
        tree
    }

    /// Adds the subtree of `rows` at `depth`, returning its index.
    fn grow(&mut self, rows: Vec<&Row>, depth: usize, params: &IeRegTreeParams) -> usize {
        let at = self.nodes.len();
        self.nodes.push(Node::Leaf(LeafStats::of(&rows)));
        if depth >= params.max_depth {
            return at;
        }
        let Some(split) = best_split(&rows, params.min_leaf).filter(|s| significant(s, rows.len(), params.split_alpha)) else {
            return at;
        };
        let (left, right): (Vec<&Row>, Vec<&Row>) = rows.into_iter().partition(|r| r.x[split.feature] <= split.threshold);
        let left = self.grow(left, depth + 1, params);
        let right = self.grow(right, depth + 1, params);
        self.nodes[at] = Node::Split { feature: split.feature, threshold: split.threshold, left, right };
        at
    }

    /// Number of leaves.
    pub fn n_leaves(&self) -> usize {
        self.nodes.iter().filter(|n| matches!(n, Node::Leaf(_))).count()
    }

    /// The statistics of leaf `node` (`None` for a split or no such node).
    pub fn leaf(&self, node: usize) -> Option<LeafStats> {
        match self.nodes.get(node) {
            Some(Node::Leaf(stats)) => Some(*stats),
            _ => None,
        }
    }

    /// The leaf `x` falls in (`None` before any data).
    pub fn leaf_of(&self, x: &[f64]) -> Option<LeafStats> {
        let mut at = 0;
        loop {
            match self.nodes.get(at)? {
                Node::Leaf(stats) => return Some(*stats),
                Node::Split { feature, threshold, left, right } => at = if x[*feature] <= *threshold { *left } else { *right },
            }
        }
    }

    /// The leaves reachable with the percept features `p` fixed and the action (features
    /// from `p.len()` on) free in `[low, high]`, each with its action box (section 2.1).
    pub fn feasible(&self, p: &[f64], low: &[f64], high: &[f64]) -> Vec<FeasibleLeaf> {
        let mut out = Vec::new();
        if !self.nodes.is_empty() {
            self.collect(0, p, FeasibleLeaf { node: 0, low: low.to_vec(), high: high.to_vec() }, &mut out);
        }
        out
    }

    fn collect(&self, at: usize, p: &[f64], mut leaf: FeasibleLeaf, out: &mut Vec<FeasibleLeaf>) {
        match self.nodes[at] {
            Node::Leaf(_) => {
                leaf.node = at;
                out.push(leaf);
            }
            Node::Split { feature, threshold, left, right } if feature < p.len() => {
                self.collect(if p[feature] <= threshold { left } else { right }, p, leaf, out);
            }
            Node::Split { feature, threshold, left, right } => {
                let a = feature - p.len();
                if leaf.low[a] < threshold {
                    let mut l = leaf.clone();
                    l.high[a] = l.high[a].min(threshold);
                    self.collect(left, p, l, out);
                }
                if leaf.high[a] > threshold {
                    leaf.low[a] = leaf.low[a].max(threshold);
                    self.collect(right, p, leaf, out);
                }
            }
        }
    }
}

/// CART's split of `rows`: over every feature and every threshold halfway between two
/// neighbouring distinct values, with `min_leaf` rows on each side, the one with the largest
/// reduction of the squared deviations (the first feature, then the lowest threshold, of ties).
fn best_split(rows: &[&Row], min_leaf: usize) -> Option<Split> {
    let n = rows.len();
    if n < 2 * min_leaf.max(1) {
        return None;
    }
    let total: f64 = rows.iter().map(|r| r.quality).sum();
    let total_sq: f64 = rows.iter().map(|r| r.quality * r.quality).sum();
    let sse = |s: f64, s2: f64, k: usize| (s2 - s * s / k as f64).max(0.0);
    let parent = sse(total, total_sq, n);
    let mut best: Option<Split> = None;
    let mut candidates = 0;
    let mut order: Vec<usize> = (0..n).collect();
    for feature in 0..rows[0].x.len() {
        order.sort_by(|&a, &b| rows[a].x[feature].total_cmp(&rows[b].x[feature]).then(a.cmp(&b)));
        let (mut s, mut s2) = (0.0, 0.0);
        for k in 1..n {
            let q = rows[order[k - 1]].quality;
            s += q;
            s2 += q * q;
            let (lo, hi) = (rows[order[k - 1]].x[feature], rows[order[k]].x[feature]);
            if k < min_leaf || n - k < min_leaf || lo >= hi {
                continue;
            }
            candidates += 1;
            let children = sse(s, s2, k) + sse(total - s, total_sq - s2, n - k);
            let gain = parent - children;
            if best.is_none_or(|b| gain > b.gain) {
                best = Some(Split { feature, threshold: lo + 0.5 * (hi - lo), gain, sse_children: children, candidates: 0 });
            }
        }
    }
    best.filter(|b| b.gain > 1e-12).map(|b| Split { candidates, ..b })
}

/// Whether `split` of `n` rows reduces the squared deviations significantly at `alpha`: its
/// F statistic (one degree of freedom against n − 2) above the F(1, n − 2) quantile at
/// `alpha` over the number of candidate splits it was the best of (Bonferroni's correction:
/// the best of many noise splits looks significant at `alpha` alone).
fn significant(split: &Split, n: usize, alpha: f64) -> bool {
    if n < 3 {
        return false;
    }
    let df = (n - 2) as f64;
    if split.sse_children <= 1e-12 {
        return true;
    }
    let f = split.gain / (split.sse_children / df);
    let level = alpha / split.candidates.max(1) as f64;
    FisherSnedecor::new(1.0, df).is_ok_and(|d| f > d.inverse_cdf(1.0 - level))
}

/// The upper bound of a leaf's mean quality: Student's t at `alpha` with `prior_sd` (module
/// docs); infinite for fewer than two exemplars.
pub fn upper_bound(stats: &LeafStats, alpha: f64, prior_sd: f64) -> f64 {
    if stats.n < 2 {
        return f64::INFINITY;
    }
    let n = stats.n as f64;
    let s = ((stats.sse + prior_sd * prior_sd) / n).sqrt();
    let t = StudentsT::new(0.0, 1.0, n - 1.0).map_or(f64::INFINITY, |d| d.inverse_cdf(1.0 - alpha / 2.0));
    stats.mean + t * s / n.sqrt()
}

/// The IE regression-tree learner.
#[derive(Debug, Clone)]
pub struct IeRegTree {
    params: IeRegTreeParams,
    features: Features,
    rows: Vec<Row>,
    tree: RegTree,
    propensity: Option<f64>,
}

impl IeRegTree {
    /// A fresh learner for percepts of `fields` (their summaries: [`Features`]).
    pub fn new(params: IeRegTreeParams, fields: &[Field]) -> Self {
        IeRegTree { params, features: Features::new(fields), rows: Vec::new(), tree: RegTree::default(), propensity: None }
    }

    /// The current tree.
    pub fn tree(&self) -> &RegTree {
        &self.tree
    }

    fn row(&self, percept: &Percept, action: &Action) -> Vec<f64> {
        let mut x = self.features.of(&percept.0);
        x.extend(&action.0);
        x
    }

    /// Draws in the feasible leaf with the highest `score` (ties uniformly); the whole space
    /// before any data.
    fn choose(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng, score: impl Fn(&LeafStats) -> f64) -> Action {
        let p = self.features.of(&percept.0);
        let leaves = self.tree.feasible(&p, &space.low, &space.high);
        let scores: Vec<f64> = leaves.iter().map(|l| self.tree.leaf(l.node).map_or(f64::NEG_INFINITY, |s| score(&s))).collect();
        let Choice { action, propensity } = choose_leaf(&leaves, &scores, space, rng);
        self.propensity = propensity;
        action
    }
}

impl Learner for IeRegTree {
    fn name(&self) -> &str {
        "ie_regtree"
    }

    fn select(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        let (alpha, prior) = (self.params.alpha, self.params.prior_sd);
        Ok(self.choose(percept, space, rng, |s| upper_bound(s, alpha, prior)))
    }

    fn observe(&mut self, percept: &Percept, action: &Action, outcome: Outcome) -> Result<(), LearnerError> {
        self.observe_graded(percept, action, outcome, f64::from(u8::from(outcome.is_success())))
    }

    /// Learns the quality (a NaN quality counts as the outcome's 0 or 1; one outside [0, 1]
    /// is clipped to it); rows with a non-finite value are not learned from.
    fn observe_graded(&mut self, percept: &Percept, action: &Action, outcome: Outcome, quality: f64) -> Result<(), LearnerError> {
        let x = self.row(percept, action);
        if x.iter().all(|v| v.is_finite()) {
            let quality = if quality.is_nan() { f64::from(u8::from(outcome.is_success())) } else { quality.clamp(0.0, 1.0) };
            self.rows.push(Row { x, quality, success: outcome.is_success() });
            self.tree = RegTree::fit(&self.rows, &self.params);
        }
        Ok(())
    }

    fn predict(&mut self, percept: &Percept, action: &Action) -> Result<f64, LearnerError> {
        let leaf = self.tree.leaf_of(&self.row(percept, action));
        Ok(leaf.map_or(0.5, |s| s.successes as f64 / s.n.max(1) as f64))
    }

    fn exploit(&mut self, percept: &Percept, space: &ActionSpace, rng: &mut ExpRng) -> Result<Action, LearnerError> {
        Ok(self.choose(percept, space, rng, |s| s.mean))
    }

    fn propensity(&self) -> Option<f64> {
        self.propensity
    }

    fn n_observed(&self) -> usize {
        self.rows.len()
    }
}

#[cfg(test)]
#[path = "ie_regtree_tests.rs"]
mod tests;
