//! Plotting for every figure of the run folders: the model ([`model`]: a figure as data) and
//! the drawing ([`draw`]: plotters code, the embedded font, SVG and PNG writing).

pub mod draw;
pub mod model;
