//! Point clouds: the plain-text `.xyz` format, the second moments a fit starts from, and the
//! checks that refuse clouds no superquadric can be fitted to.

use crate::error::{Error, Result};
use nalgebra::{Matrix2, Matrix3, Point3, SymmetricEigen, Vector3};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::path::Path;

/// Reads a plain-text point cloud: one point a line, `x y z` in metres separated by any
/// whitespace (or commas); blank lines and everything after a `#` are ignored.
///
/// Errors name the file and, where one line is at fault, the line (1-based) and the column:
/// a token that is not a number, a non-finite number, a line with other than three numbers, or
/// a file with no points at all.
pub fn read_xyz(path: &Path) -> Result<Vec<Point3<f64>>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_xyz(&text, path)
}

/// [`read_xyz`] on text already read; `path` is only used in error messages.
///
/// ```
/// use graspbench::shape::parse_xyz;
/// use std::path::Path;
/// let cloud = parse_xyz("# x y z\n0 0 0.1\n\n0.01\t0.02  0.03 # a comment\n", Path::new("c.xyz")).unwrap();
/// assert_eq!(cloud.len(), 2);
/// let err = parse_xyz("0 0 0\n1 2\n", Path::new("c.xyz")).unwrap_err();
/// assert_eq!(err.to_string(), "c.xyz: line 2: 2 numbers where a point needs 3 (x y z)");
/// ```
pub fn parse_xyz(text: &str, path: &Path) -> Result<Vec<Point3<f64>>> {
    let mut points = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let data = line.split('#').next().unwrap_or_default();
        let tokens: Vec<&str> = data.split(|c: char| c.is_whitespace() || c == ',').filter(|t| !t.is_empty()).collect();
        if tokens.is_empty() {
            continue;
        }
        let bad = |column: Option<&str>, reason: String| Error::Data {
            path: path.into(),
            row: Some(index + 1),
            column: column.map(Into::into),
            reason,
        };
        if tokens.len() != 3 {
            let n = tokens.len();
            return Err(bad(None, format!("{n} number{} where a point needs 3 (x y z)", if n == 1 { "" } else { "s" })));
        }
        let mut xyz = [0.0; 3];
        for ((v, token), name) in xyz.iter_mut().zip(&tokens).zip(["x", "y", "z"]) {
            *v = token.parse::<f64>().map_err(|_| bad(Some(name), format!("'{token}' is not a number")))?;
            if !v.is_finite() {
                return Err(bad(Some(name), format!("'{token}' is not a finite number")));
            }
        }
        points.push(Point3::from(xyz));
    }
    if points.is_empty() {
        let reason = if text.trim().is_empty() { "empty file: no points" } else { "no points (only blank lines and comments)" };
        return Err(Error::Data { path: path.into(), row: None, column: None, reason: reason.into() });
    }
    Ok(points)
}

/// The second moments of a cloud.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloudMoments {
    /// The centroid, m.
    pub centroid: Point3<f64>,
    /// The principal axes (unit columns, a right-handed frame), widest spread first.
    pub axes: Matrix3<f64>,
    /// The standard deviation of the points along each principal axis, m, descending.
    pub spread: [f64; 3],
}

/// The centroid and principal axes of `points` (at least one point).
pub fn moments(points: &[Point3<f64>]) -> CloudMoments {
    let n = points.len().max(1) as f64;
    let centroid = Point3::from(points.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n);
    let cov = points.iter().fold(Matrix3::zeros(), |s, p| {
        let d = p - centroid;
        s + d * d.transpose()
    }) / n;
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let mut axes =
        Matrix3::from_columns(&[eig.eigenvectors.column(order[0]), eig.eigenvectors.column(order[1]), eig.eigenvectors.column(order[2])]);
    if axes.determinant() < 0.0 {
        axes.set_column(2, &-axes.column(2));
    }
    let spread = order.map(|i| eig.eigenvalues[i].max(0.0).sqrt());
    CloudMoments { centroid, axes, spread }
}

/// The horizontal (xy) principal axes of `points` about `centroid`: unit vectors (widest
/// first) and the standard deviations along them.
pub(crate) fn horizontal_axes(points: &[Point3<f64>], centroid: &Point3<f64>) -> ([Vector3<f64>; 2], [f64; 2]) {
    let n = points.len().max(1) as f64;
    let cov = points.iter().fold(Matrix2::zeros(), |s, p| {
        let d = nalgebra::Vector2::new(p.x - centroid.x, p.y - centroid.y);
        s + d * d.transpose()
    }) / n;
    let eig = SymmetricEigen::new(cov);
    let (i, j) = if eig.eigenvalues[0] >= eig.eigenvalues[1] { (0, 1) } else { (1, 0) };
    let axis = |k: usize| Vector3::new(eig.eigenvectors[(0, k)], eig.eigenvectors[(1, k)], 0.0).normalize();
    ([axis(i), axis(j)], [eig.eigenvalues[i].max(0.0).sqrt(), eig.eigenvalues[j].max(0.0).sqrt()])
}

/// The points of `points` that are not isolated, as indices. The cloud is binned into cubes
/// of two typical spacings, the spacing being `sqrt(area / n)` for the area `12 s0 s1` of a
/// uniform patch with the cloud's two widest principal spreads; a point is isolated when the
/// 3 × 3 × 3 cubes around its own hold fewer than 4 other points. This is the point-cloud
/// analogue of the paper's morphological erosion of the range image, which removes "spurious
/// outlying measurements" before the fit: a spurious return far from the surface has no
/// neighbours, a surface point has dozens.
///
/// Nothing is removed when more than 10% of the points would be (the cloud is then not evenly
/// dense, e.g. a parametric sample crowded at the edges, and the robust loss has to cope).
pub fn non_isolated(points: &[Point3<f64>], m: &CloudMoments) -> Vec<usize> {
    let all: Vec<usize> = (0..points.len()).collect();
    let h = 2.0 * (12.0 * m.spread[0] * m.spread[1] / points.len().max(1) as f64).sqrt();
    if !(h > 0.0 && h.is_finite()) {
        return all;
    }
    let lo = points.iter().fold(points[0].coords, |lo, p| lo.inf(&p.coords));
    // Cube indices from 1, so that every neighbour index is at least 0.
    let cells: Vec<[i64; 3]> =
        points.iter().map(|p| ((p.coords - lo) / h).map(|v| v.floor() as i64 + 1)).map(|c| [c.x, c.y, c.z]).collect();
    let dims = (0..3).map(|k| cells.iter().map(|c| c[k]).max().unwrap_or(0) + 2).collect::<Vec<i64>>();
    let others = |count: &dyn Fn([i64; 3]) -> u32, c: [i64; 3]| -> u32 {
        (0..27).map(|d| count([c[0] + d % 3 - 1, c[1] + d / 3 % 3 - 1, c[2] + d / 9 - 1])).sum::<u32>() - 1
    };
    let keep: Vec<usize> = if dims.iter().product::<i64>() <= 1 << 22 {
        // A dense grid of counts (a top view is a few thousand cubes).
        let index = |c: [i64; 3]| (c[0] + dims[0] * (c[1] + dims[1] * c[2])) as usize;
        let mut grid = vec![0u32; dims.iter().product::<i64>() as usize];
        for c in &cells {
            grid[index(*c)] += 1;
        }
        let count = |c: [i64; 3]| grid[index(c)];
        all.iter().copied().filter(|&i| others(&count, cells[i]) >= 4).collect()
    } else {
        // 21 bits per axis: 2 million cubes along each, more than the span check allows.
        let key = |c: [i64; 3]| c.iter().fold(0u64, |k, v| (k << 21) | (*v as u64 & 0x1F_FFFF));
        let mut counts: HashMap<u64, u32, BuildHasherDefault<CellHasher>> = HashMap::default();
        for c in &cells {
            *counts.entry(key(*c)).or_default() += 1;
        }
        let count = |c: [i64; 3]| counts.get(&key(c)).copied().unwrap_or(0);
        all.iter().copied().filter(|&i| others(&count, cells[i]) >= 4).collect()
    };
    if keep.len() * 10 < points.len() * 9 || keep.len() < MIN_POINTS {
        all
    } else {
        keep
    }
}

/// A fast hasher for packed cell keys (the SplitMix64 finaliser): SipHash's resistance to
/// crafted keys buys nothing here and would cost a tenth of a fit.
#[derive(Default)]
struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 << 8) ^ u64::from(*b);
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = v;
    }
}

/// The fewest points a fit accepts: one per superquadric parameter (3 semi-axes, 2 shape
/// exponents, 3 translations, 3 rotations).
pub const MIN_POINTS: usize = 11;

/// A spread below this fraction of the widest one counts as none (the points are flat or on
/// a line to rounding error).
const FLAT: f64 = 1e-6;

/// Refuses clouds no superquadric can be fitted to, and returns their moments: fewer than
/// [`MIN_POINTS`], non-finite coordinates, a span under 1 mm or over what the semi-axis bound
/// (1 m) allows, all points on one line, all on one plane (unless a table plane `table_z` gives
/// the missing height and the plane is horizontal), nothing above the table, or a footprint
/// with no width.
pub fn check_cloud(points: &[Point3<f64>], table_z: Option<f64>) -> Result<CloudMoments> {
    let refuse = |value: String, expected: &str| Error::InvalidParam { name: "point cloud".into(), value, expected: expected.into() };
    let n = points.len();
    if n < MIN_POINTS {
        return Err(refuse(format!("{n} points"), "at least 11 points, one per superquadric parameter"));
    }
    if let Some(k) = points.iter().position(|p| !p.coords.iter().all(|v| v.is_finite())) {
        return Err(refuse(format!("point {} = {}", k + 1, points[k]), "finite coordinates"));
    }
    if let Some(z) = table_z {
        if !z.is_finite() {
            return Err(Error::InvalidParam { name: "table z".into(), value: z.to_string(), expected: "a finite height (m)".into() });
        }
    }
    let (lo, hi) = points.iter().fold((points[0].coords, points[0].coords), |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)));
    // The widest side of the bounding box (a norm would underflow for tiny clouds).
    let span = (hi - lo).amax();
    if span == 0.0 {
        return Err(refuse(format!("{n} copies of one point"), "points spread in three dimensions"));
    }
    let [a_min, a_max] = super::A_BOUNDS;
    if span < a_min {
        return Err(refuse(
            format!("{n} points within {span:.3e} m"),
            "an object at least 2 mm across (semi-axes of 1 mm or more; coordinates in metres)",
        ));
    }
    if span > 2.0 * 3f64.sqrt() * a_max {
        return Err(refuse(
            format!("{n} points spanning {span:.3e} m"),
            "an object within the 1 m semi-axis bound (coordinates in metres)",
        ));
    }
    let m = moments(points);
    let [s0, s1, s2] = m.spread;
    if s1 < FLAT * s0 {
        return Err(refuse(format!("{n} points on one line"), "points spread in three dimensions"));
    }
    match table_z {
        None if s2 < FLAT * s0 => Err(refuse(
            format!("{n} points on one plane (no thickness)"),
            "points spread in three dimensions, or a table plane (--table-z) below a horizontal top",
        )),
        None => Ok(m),
        Some(z) => {
            let top = points.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
            if top - z < 1e-3 {
                return Err(refuse(
                    format!("highest point {:.6} m, {:.6} m above the table z = {z}", top, top - z),
                    "points at least 1 mm above the table",
                ));
            }
            if top - z > 2.0 * a_max {
                return Err(refuse(
                    format!("highest point {:.3} m above the table z = {z}", top - z),
                    "an object at most 2 m tall (the 1 m semi-axis bound)",
                ));
            }
            let (_, hs) = horizontal_axes(points, &m.centroid);
            if hs[1] < FLAT * hs[0] {
                return Err(refuse(format!("{n} points whose footprint on the table is a line"), "a footprint with width and length"));
            }
            if s2 < FLAT * s0 && m.axes.column(2).z.abs() < 1.0 - 1e-6 {
                return Err(refuse(format!("{n} points on one tilted plane"), "points spread in three dimensions, or a horizontal top"));
            }
            Ok(m)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    #[test]
    fn parses_whitespace_commas_and_comments() {
        let c = parse_xyz("#header\n  1 2 3\n4,5,6\n\n7\t8 9   # tail\n", Path::new("a.xyz")).unwrap();
        assert_eq!(c, vec![p(1.0, 2.0, 3.0), p(4.0, 5.0, 6.0), p(7.0, 8.0, 9.0)]);
    }

    #[test]
    fn parse_errors_name_line_and_column() {
        let err = |t: &str| parse_xyz(t, Path::new("a.xyz")).unwrap_err().to_string();
        assert_eq!(err(""), "a.xyz: empty file: no points");
        assert_eq!(err("# only\n\n"), "a.xyz: no points (only blank lines and comments)");
        assert_eq!(err("1 2 3\n1 two 3\n"), "a.xyz: line 2, column 'y': 'two' is not a number");
        assert_eq!(err("1 2 NaN\n"), "a.xyz: line 1, column 'z': 'NaN' is not a finite number");
        assert_eq!(err("1 2 3 4\n"), "a.xyz: line 1: 4 numbers where a point needs 3 (x y z)");
        assert_eq!(err("\n\n7\n"), "a.xyz: line 3: 1 number where a point needs 3 (x y z)");
    }

    #[test]
    fn moments_of_a_stretched_cross() {
        // Points ±3 on x, ±2 on y, ±1 on z around (1, 1, 1): variances 9·2/6 = 3, 4/3, 1/3.
        let pts: Vec<_> = [(3.0, 0.0, 0.0), (0.0, 2.0, 0.0), (0.0, 0.0, 1.0)]
            .iter()
            .flat_map(|&(x, y, z)| [p(1.0 + x, 1.0 + y, 1.0 + z), p(1.0 - x, 1.0 - y, 1.0 - z)])
            .collect();
        let m = moments(&pts);
        assert!((m.centroid - p(1.0, 1.0, 1.0)).norm() < 1e-12);
        assert!((m.spread[0] - 3f64.sqrt()).abs() < 1e-12);
        assert!((m.spread[1] - (4.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((m.spread[2] - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((m.axes.column(0).x.abs() - 1.0).abs() < 1e-12);
        assert!((m.axes.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn isolated_points_are_told_apart_from_the_surface() {
        // A 40 × 40 patch on a 1 mm grid with a gentle bump, plus 5 spurious returns 10–30 mm
        // above it: the spacing estimate is about 1 mm, the cubes 2 mm, and a surface point has
        // some 10–20 others in its 27 cubes while a lone return has none.
        let mut pts: Vec<Point3<f64>> = (0..1600)
            .map(|k| (f64::from(k % 40) * 1e-3, f64::from(k / 40) * 1e-3))
            .map(|(x, y)| p(x, y, 0.03 + 0.002 * (60.0 * x).sin()))
            .collect();
        let spurious = [p(0.005, 0.005, 0.05), p(0.02, 0.03, 0.06), p(0.035, 0.01, 0.045), p(0.01, 0.035, 0.07), p(0.03, 0.02, 0.055)];
        pts.extend(spurious);
        let keep = non_isolated(&pts, &moments(&pts));
        assert_eq!(keep, (0..1600).collect::<Vec<_>>());
        // More than 10% isolated: the cloud is not evenly dense, and nothing is removed.
        let sparse: Vec<Point3<f64>> = (0..20).map(|k| p(f64::from(k) * 0.01, f64::from(k % 3) * 0.02, f64::from(k % 5) * 0.01)).collect();
        assert_eq!(non_isolated(&sparse, &moments(&sparse)).len(), 20);
    }

    #[test]
    fn degenerate_clouds_are_refused_with_a_reason() {
        let grid = |f: &dyn Fn(f64, f64) -> Point3<f64>| -> Vec<Point3<f64>> {
            (0..5).flat_map(|i| (0..5).map(move |j| (i as f64 * 0.01, j as f64 * 0.01))).map(|(a, b)| f(a, b)).collect()
        };
        let msg = |pts: &[Point3<f64>], z| check_cloud(pts, z).unwrap_err().to_string();
        assert!(msg(&grid(&|a, _| p(a, 0.0, 0.0))[..10], None).contains("10 points: expected at least 11"));
        assert!(msg(&grid(&|a, b| p(a, 2.0 * a, 3.0 * a + b * 0.0)), None).contains("on one line"));
        let flat = grid(&|a, b| p(a, b, 0.05));
        assert!(msg(&flat, None).contains("on one plane"));
        // A horizontal plane above a table is the top of a box: accepted.
        assert!(check_cloud(&flat, Some(0.0)).is_ok());
        assert!(msg(&flat, Some(0.05)).contains("at least 1 mm above the table"));
        assert!(msg(&flat, Some(-3.0)).contains("at most 2 m tall"));
        let tilted = grid(&|a, b| p(a, b, 0.05 + a));
        assert!(msg(&tilted, Some(0.0)).contains("tilted plane"));
        let wall = grid(&|a, b| p(a, a, 0.05 + b));
        assert!(msg(&wall, Some(0.0)).contains("footprint on the table is a line"));
        let mut nan = grid(&|a, b| p(a, b, a * b));
        nan[3].z = f64::NAN;
        assert!(msg(&nan, None).contains("point 4"));
        assert!(msg(&grid(&|a, b| p(a * 1e-3, b * 1e-3, a * b * 1e-3)), None).contains("at least 2 mm across"));
        assert!(msg(&grid(&|a, b| p(a * 1e-300, b * 1e-300, a * b * 1e-300)), None).contains("at least 2 mm across"));
        assert!(msg(&grid(&|a, b| p(a * 1e3, b * 1e3, a * b * 1e6)), None).contains("within the 1 m semi-axis bound"));
        assert!(msg(&vec![p(1.0, 2.0, 3.0); 12], None).contains("12 copies of one point"));
    }
}
