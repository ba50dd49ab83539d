//! The synthetic laser-stripe scanner (the paper's figure 4): a stripe projector and a
//! camera with a baseline, carried by the perceptual arm over the object. Every stripe
//! sample is a ray cast against the scene (its true surfaces: a mesh object's triangle mesh,
//! not its convex hulls; see [`scan()`]); a point is measured only where the laser reaches
//! it and the camera sees it, so triangulation shadows are real dropouts. Range noise,
//! dropouts and spurious returns are drawn from the trial's seeded stream.
//!
//! [`range`] turns the raw range image into the fit's constraints (section 3.1): erosion
//! against spurious measurements, removal of the table and pad, subsampling.

pub use crate::scene::spec::{PerceptAttributes, ScannerSpec};
pub use perceive::{no_percept_reason, perceive, Perceived, ShapePercept};
pub use range::{beyond_outline, process, ProcessedScan, RangeImage};
pub use scanner::{scan, ScanResult};

mod perceive;
pub mod range;
mod scanner;
