//! ID3 with real-valued binary splits (Quinlan 1986; the C4.5 treatment of continuous
//! attributes, Quinlan 1992), plus C4.5 pessimistic pruning.
//!
//! * Every attribute, perceptual and action alike, is a candidate at every node.
//! * Candidate thresholds are the midpoints between consecutive distinct sorted values;
//!   rows with `value <= threshold` go left, the others right.
//! * The split with the highest information gain (entropy, in bits) is taken; growth stops
//!   when a node is pure or no split has a gain above [`Id3Params::min_gain`].
//! * **Tie-breaking rule:** a candidate replaces the best so far only if its gain is larger
//!   by more than `1e-12` bits, so among (numerically) equal gains the lowest attribute index
//!   wins, then the lowest threshold. The tree is therefore a pure function of the rows, and
//!   draws nothing from any random stream. Attributes are numbered percept first, then action
//!   (in the studies: h, w, l, θ, φ), so a tie between two attributes that separate the rows
//!   the same way always goes to the perceptual one, and to h before w and l, although h is
//!   irrelevant under the default kinematic reading. Such ties are common early in an epoch:
//!   each object is tried several times with the same extents, so at a node holding the rows
//!   of a few objects h, w and l often order them identically and the cut goes to h.
//! * Each leaf keeps its success/failure counts; its hyper-rectangle is the intersection of
//!   the half-spaces on its path, each interval open below and closed above, `(lo, hi]`.

mod build;
mod incremental;
mod node;
pub mod prune;

pub use incremental::GrowingTree;
pub use node::{FeasibleLeaf, Split, Tree, TreeNode};

use crate::learn::Dataset;

/// Parameters of the tree builder.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Id3Params {
    /// A split is taken only when its information gain exceeds this many bits.
    pub min_gain: f64,
    /// C4.5 pruning confidence factor (the paper's α = 0.025); `None` keeps the full tree.
    pub prune_confidence: Option<f64>,
}

impl Default for Id3Params {
    fn default() -> Self {
        Id3Params { min_gain: 1e-12, prune_confidence: Some(0.025) }
    }
}

impl Id3Params {
    /// Grows the tree on `data`, then prunes it if a confidence factor is set.
    pub fn fit(&self, data: &Dataset) -> Tree {
        self.pruned(build::grow(data, self.min_gain))
    }

    /// An empty [`GrowingTree`] with these parameters' minimum gain.
    pub fn growing(&self) -> GrowingTree {
        GrowingTree::new(self.min_gain)
    }

    /// The tree [`fit`](Self::fit) would give on `data`, from `grown` brought up to date with
    /// `data`'s new rows: the same tree, node for node, at the cost of revisiting only the
    /// nodes the new rows pass through.
    pub fn refit(&self, grown: &mut GrowingTree, data: &Dataset) -> Tree {
        grown.update(data);
        self.pruned(grown.tree(data.names()))
    }

    fn pruned(&self, mut tree: Tree) -> Tree {
        if let Some(cf) = self.prune_confidence {
            prune::prune(&mut tree, cf);
        }
        tree
    }
}

#[cfg(test)]
mod tests;
