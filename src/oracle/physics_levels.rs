//! The physics oracle's percept levels (issue 34; [`PerceptLevel`]). With scan perception
//! each level is read off the one perception chain ([`crate::scan::perceive`]) in the frame
//! the robot perceived:
//!
//! * `shape`: the fitted superquadric's semi-axes a1 (along w), a2 (along l), a3 (vertical),
//!   mm, its exponents ε1, ε2 and the concavity measure of the cleaned points' enclosure; where
//!   the fit failed, perception's fallback (the enclosure of the points in their principal
//!   frame) with ε1 = ε2 = 1, the fit's ellipsoid start, as the `extents_and_shape` percept has;
//! * `range_image`: the cleaned (eroded) scan points in the perceived object-centred frame
//!   binned onto the fixed 64 × 64 grid, the highest point of each cell, mm above the pad's
//!   top, with the validity mask ([`crate::shape::range_image_values`]);
//! * `points`: `POINT_COUNT` of the cleaned points, object-centred, mm, taken evenly through
//!   the scan's order ([`crate::shape::point_values`]).
//!
//! With true perception the levels come from a **noise-free scan** of the settled object (the
//! scene's scanner with no range noise, no dropouts and no spurious returns: what the sensor
//! sees of the true geometry at its resolution, occlusions included) read in the object's
//! **true** frame. The same chain makes both, so a truth task and a scan task differ only in
//! the sensor's errors and the frame's, as their extents percepts do. Where a scan sees too
//! few object points there is no percept: the attempt is `PerceptionFailed`.

use super::physics::geometry_of;
use super::{PhysicsOracle, Sight};
use crate::learn::Percept;
use crate::objects::TableObject;
use crate::scan::{no_percept_reason, perceive, Perceived};
use crate::scene::{Placement, SceneSpec};
use crate::seed::ExpRng;
use crate::shape::{object_centred_mm, point_values, range_image_values, ActionFrame, PerceptLevel, MIN_POINTS};
use crate::trial::PreparedTrial;

impl PhysicsOracle {
    /// The percept level's values of what the chain made of a scan, in `frame`, heights above
    /// `surface_z_m`; `None` at the default `extents` (the caller keeps the scanner's
    /// attributes) and where the level has nothing to read (no fit and no fallback for
    /// `shape`, no cleaned point for `points`).
    pub(super) fn level_values(&self, seen: &Perceived, frame: &ActionFrame, surface_z_m: f64) -> Option<Vec<f64>> {
        let centred = || object_centred_mm(&seen.points.eroded, frame, surface_z_m);
        match self.percept {
            PerceptLevel::Extents => None,
            PerceptLevel::Shape => shape_values(seen),
            PerceptLevel::RangeImage => Some(range_image_values(&centred())),
            PerceptLevel::Points => point_values(&centred()),
        }
    }

    /// What true perception shows at a level other than `extents`: a noise-free scan of
    /// `object` settled at `placement`, read in its true frame (see the module docs); a
    /// failed sight, naming why, where the scan saw too little.
    pub(super) fn true_level_sight(&self, object: &TableObject, placement: Placement, rng: &mut ExpRng) -> Sight {
        let geometry = geometry_of(object);
        let prepared = PreparedTrial::new(&self.spec, geometry.as_ref(), &placement);
        let scene = prepared.scene();
        let seen = perceive(scene, &noise_free(&self.spec), rng).map_err(|e| format!("the noise-free scan failed: {e}"));
        let values = seen.and_then(|seen| {
            let eroded = seen.points.eroded.len();
            let values = if eroded >= MIN_POINTS { self.level_values(&seen, &prepared.true_frame(), scene.foam_top_z) } else { None };
            values.ok_or_else(|| {
                let error = crate::error::Error::InvalidParam {
                    name: "scan".into(),
                    value: format!("{eroded} points"),
                    expected: "a percept".into(),
                };
                no_percept_reason(&geometry.name(), geometry.extents(), self.spec.scanner.resolution_m, eroded, &error)
            })
        });
        match values {
            Ok(values) => Sight { placement, ..Sight::of_percept(Percept(values)) },
            Err(reason) => Sight {
                failure: Some(reason),
                placement,
                ..Sight::of_percept(Percept(vec![f64::NAN; crate::learn::values_len(&self.percept.fields())]))
            },
        }
    }
}

/// The shape level's values: a1, a2, a3 (mm), ε1, ε2 and the concavity (see the module docs).
fn shape_values(seen: &Perceived) -> Option<Vec<f64>> {
    let (hwl_mm, eps, concavity) = match seen.percept() {
        Some(p) => (p.superquadric_hwl_mm, p.eps, p.concavity),
        None => {
            let e = seen.fallback?;
            (e.hwl_m.map(|v| v * 1e3), [1.0, 1.0], e.concavity)
        }
    };
    let [h, w, l] = hwl_mm;
    Some(vec![w / 2.0, l / 2.0, h / 2.0, eps[0], eps[1], concavity])
}

/// `spec` with a perfect sensor: no range noise, no dropouts, no spurious returns.
fn noise_free(spec: &SceneSpec) -> SceneSpec {
    let mut clean = spec.clone();
    clean.scanner.range_noise_m = 0.0;
    clean.scanner.dropout = 0.0;
    clean.scanner.outliers = 0.0;
    clean
}
