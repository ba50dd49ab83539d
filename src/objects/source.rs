//! What a protocol puts on the table: an object's true extents ([`ObjectDims`]), the object
//! itself ([`TableObject`]: its name, extents and shape), and the streams of objects that
//! protocols draw from ([`ObjectSource`]): section 3.4's [`RandomBoxes`] here, the paper's six
//! objects or a folder of meshes in [`super::ObjectCatalog`].

use crate::scene::ObjectGeometry;
use crate::seed::ExpRng;
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// An object presented to the learner, described by its true extents.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObjectDims {
    /// Vertical extent h, mm.
    pub h_mm: f64,
    /// Horizontal extent w along the object's x axis (the fingers close across it at θ = 0), mm.
    pub w_mm: f64,
    /// Horizontal extent l along the object's y axis, mm.
    pub l_mm: f64,
}

/// An object put on the table for a protocol: its true extents and, for the physics oracle,
/// its shape. Cheap to clone (the shape is shared).
#[derive(Clone)]
pub struct TableObject {
    /// A name for results (`box`, `stapler`).
    pub name: Arc<str>,
    /// The true extents.
    pub dims: ObjectDims,
    /// The shape the physics trial grasps; `None` stands for a box of `dims`.
    pub geometry: Option<Arc<dyn ObjectGeometry>>,
}

impl std::fmt::Debug for TableObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TableObject").field("name", &self.name).field("dims", &self.dims).finish_non_exhaustive()
    }
}

impl TableObject {
    /// A box of the given extents (the objects of section 3.4).
    pub fn boxed(dims: ObjectDims) -> Self {
        TableObject { name: Arc::from("box"), dims, geometry: None }
    }

    /// An object with a shape of its own (a mesh, a primitive).
    pub fn shaped(name: &str, geometry: Arc<dyn ObjectGeometry>) -> Self {
        let [h, w, l] = geometry.extents().map(|v| v * 1e3);
        TableObject { name: Arc::from(name), dims: ObjectDims { h_mm: h, w_mm: w, l_mm: l }, geometry: Some(geometry) }
    }
}

/// A stream of objects for a protocol (the random boxes of section 3.4, the paper's six...).
pub trait ObjectSource: Send + Sync {
    /// The next object, drawn from `rng`.
    fn next_object(&self, rng: &mut ExpRng) -> TableObject;

    /// The `index`-th object of an epoch's stream (0-based), drawn from `rng`: a source with
    /// phases (an object suite's training objects, then its unseen test objects) decides by
    /// the index; every other source draws [`next_object`](Self::next_object).
    fn object_at(&self, index: u32, rng: &mut ExpRng) -> TableObject {
        let _ = index;
        self.next_object(rng)
    }
}

/// Section 3.4's objects: h uniform in 35–90 mm; exactly one of w, l (each with probability
/// ½) clears the 70 mm gripper with at least 5 mm to spare, uniform in 35–65 mm, while the
/// other is uniform in 70–90 mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RandomBoxes {
    /// Range of h, mm.
    pub h_mm: (f64, f64),
    /// Range of the side that clears the gripper, mm.
    pub clearing_mm: (f64, f64),
    /// Range of the side that does not, mm.
    pub blocking_mm: (f64, f64),
}

impl Default for RandomBoxes {
    fn default() -> Self {
        RandomBoxes { h_mm: (35.0, 90.0), clearing_mm: (35.0, 65.0), blocking_mm: (70.0, 90.0) }
    }
}

impl ObjectSource for RandomBoxes {
    fn next_object(&self, rng: &mut ExpRng) -> TableObject {
        let h = rng.random_range(self.h_mm.0..self.h_mm.1);
        let w_clears: bool = rng.random_bool(0.5);
        let clearing = rng.random_range(self.clearing_mm.0..self.clearing_mm.1);
        let blocking = rng.random_range(self.blocking_mm.0..self.blocking_mm.1);
        let (w, l) = if w_clears { (clearing, blocking) } else { (blocking, clearing) };
        TableObject::boxed(ObjectDims { h_mm: h, w_mm: w, l_mm: l })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{Purpose, SeedStream};

    #[test]
    fn random_boxes_follow_the_papers_distribution() {
        let mut rng = SeedStream::new(5).stream(0, Purpose::Objects);
        let src = RandomBoxes::default();
        for _ in 0..2000 {
            let o = src.next_object(&mut rng).dims;
            assert!((35.0..90.0).contains(&o.h_mm));
            let (narrow, wide) = if o.w_mm < o.l_mm { (o.w_mm, o.l_mm) } else { (o.l_mm, o.w_mm) };
            assert!((35.0..65.0).contains(&narrow) && (70.0..90.0).contains(&wide));
        }
    }
}
