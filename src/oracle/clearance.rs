//! Width-aware clearance: the extent, along the closing axis, of the part of a box that lies
//! in the band the fingers sweep. The section 3.4 rule compares the box's whole projected
//! extent with the span, which is too strict for boxes turned in plan: fingers only sweep a
//! band as wide as themselves.

use nalgebra::Vector3;

/// The extent along unit `closing` of the box (full extents `w`, `l`, `h` along x, y, z,
/// centred at the origin) intersected with the slab `|band·p| ≤ half_width`, where `band` is
/// a unit vector orthogonal to `closing`. Exact: the intersection is a convex polytope, and
/// its extreme points are box vertices inside the slab or box edges cut by the slab's faces.
pub fn band_extent(extents_wlh: [f64; 3], closing: &Vector3<f64>, band: &Vector3<f64>, half_width: f64) -> f64 {
    let half = Vector3::new(extents_wlh[0] / 2.0, extents_wlh[1] / 2.0, extents_wlh[2] / 2.0);
    let corner = |i: usize| Vector3::new(sign(i, 0) * half.x, sign(i, 1) * half.y, sign(i, 2) * half.z);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut take = |p: Vector3<f64>| {
        let x = closing.dot(&p);
        lo = lo.min(x);
        hi = hi.max(x);
    };
    let eps = 1e-12;
    for i in 0..8 {
        let p = corner(i);
        if band.dot(&p).abs() <= half_width + eps {
            take(p);
        }
    }
    // Edges: corner pairs that differ in one coordinate.
    for i in 0..8 {
        for bit in 0..3 {
            let j = i | (1 << bit);
            if j == i {
                continue;
            }
            let (a, b) = (corner(i), corner(j));
            let (da, db) = (band.dot(&a), band.dot(&b));
            for plane in [-half_width, half_width] {
                if (da - plane) * (db - plane) < 0.0 {
                    let t = (plane - da) / (db - da);
                    take(a + (b - a) * t);
                }
            }
        }
    }
    if hi >= lo {
        hi - lo
    } else {
        0.0
    }
}

fn sign(i: usize, bit: usize) -> f64 {
    if i & (1 << bit) == 0 {
        -1.0
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligned_box_is_its_width() {
        // Closing along x across a 60 mm width: the band does not matter.
        let e = band_extent([60.0, 100.0, 40.0], &Vector3::x(), &Vector3::y(), 10.0);
        assert!((e - 60.0).abs() < 1e-9);
    }

    #[test]
    fn turned_box_in_a_narrow_band() {
        // A 60 × 100 box turned 30° in plan; closing along world x, band along y, 20 mm wide.
        // Whole projected extent: 60·cos 30° + 100·sin 30° = 101.96 mm. Within |y| ≤ 10 mm the
        // slab cuts the long faces: along x the cut spans w / cos 30° = 69.28 mm plus the
        // band's slant 20·tan 30° = 11.55 mm → 80.83 mm.
        let (s, c) = 30f64.to_radians().sin_cos();
        // Express world axes in the box frame (rotate by −30°).
        let closing = Vector3::new(c, -s, 0.0);
        let band = Vector3::new(s, c, 0.0);
        let e = band_extent([60.0, 100.0, 40.0], &closing, &band, 10.0);
        assert!((e - (60.0 / c + 20.0 * s / c)).abs() < 1e-9, "{e}");
        let whole = band_extent([60.0, 100.0, 40.0], &closing, &band, 1e6);
        assert!((whole - (60.0 * c + 100.0 * s)).abs() < 1e-9);
    }
}
