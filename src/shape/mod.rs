//! Perceiving an object's shape: the superquadric (Solina and Bajcsy 1990), its visible top
//! view, the fit of a superquadric to a range point cloud, and the canonical percept (h, w, l)
//! of the paper's section 3.1.
//!
//! ```text
//! point cloud (x y z, m) ──► check_cloud ──► moment starts ──► MPFIT (Solina–Bajcsy cost,
//!     bounds, Cauchy IRLS) ──► SuperquadricFit ──► CanonicalForm: (h, w, l) + action frame
//! ```

pub use cloud::{check_cloud, moments, non_isolated, parse_xyz, read_xyz, CloudMoments, MIN_POINTS};
pub use percept::CanonicalForm;
pub use superquadric::{Axis, Superquadric};
pub use superquadric_cost::{A_BOUNDS, EPS_BOUNDS};
pub use superquadric_fit::{fit_superquadric, FitOptions, SuperquadricFit};
pub use top_view::{TopView, TopViewGrid};

mod cloud;
mod outline;
mod percept;
mod superquadric;
mod superquadric_cost;
mod superquadric_fit;
mod top_view;
