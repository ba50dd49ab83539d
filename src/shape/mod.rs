//! Perceiving an object's shape: the superquadric (Solina and Bajcsy 1990), its visible top
//! view, the fit of a superquadric to a range point cloud, and the canonical percept (h, w, l)
//! of the paper's section 3.1.
//!
//! ```text
//! point cloud (x y z, m) ──► check_cloud ──► isolated points set aside ──► moment starts
//!     ──► MPFIT on the Solina–Bajcsy cost (bounds; free space beside a top view)
//!     ──► Cauchy-reweighted refinement ──► SuperquadricFit ──► CanonicalForm: (h, w, l) + action frame
//! ```
//!
//! Facets: [`Superquadric`] (inside–outside function, surface, support function) in
//! `superquadric.rs`, its top view in `top_view.rs`, point clouds in `cloud.rs`, the cost and
//! its Jacobian in `superquadric_cost.rs`, the starts in `superquadric_start.rs`, the fit in
//! `superquadric_fit.rs`, the top view's outline in `outline.rs`, the canonical form in
//! `percept.rs` and the enclosing extents a scan percept reports in `enclosure.rs`.

pub use cloud::{check_cloud, moments, non_isolated, parse_xyz, read_xyz, CloudMoments, MIN_POINTS};
pub use enclosure::{enclose, Enclosure, SweepGrid, YAW_SEARCH_DEG};
pub use frame::{approach_axis, approach_rotation, closing_axis, wrap_deg, yaw_of, ActionFrame};
pub use levels::{cell_centre_mm, cell_of_mm, ActionLevel, GraspAction, PerceptLevel, GRID_CELLS, GRID_PITCH_MM, POINT_COUNT};
pub use outline::convex_hull_2d;
pub use percept::{axis_angle, CanonicalForm};
pub use scan_levels::{object_centred_mm, point_values, range_image_values};
pub use superquadric::{Axis, Superquadric};
pub use superquadric_cost::{A_BOUNDS, EPS_BOUNDS};
pub use superquadric_fit::{fit_superquadric, FitOptions, SuperquadricFit, AT_BOUND, FAMILY_PENALTY, RESTING_EPS_BOUNDS, START_TIE};
pub use top_view::{TopView, TopViewGrid};

mod cloud;
mod enclosure;
mod frame;
mod levels;
mod outline;
mod percept;
mod scan_levels;
mod superquadric;
mod superquadric_cost;
mod superquadric_fit;
mod superquadric_start;
mod top_view;
