//! Range images and the processing of section 3.1: remove the table and the pad, erode
//! the object's mask against spurious measurements, subsample.

use crate::error::{Error, Result};
use nalgebra::Point3;
use std::fmt::Write as _;
use std::path::Path;

/// Measured points on the sweep grid: cell (ix, iy) holds the world point seen by sample ix
/// of stripe iy, or nothing (shadow, dropout, nothing hit).
#[derive(Debug, Clone, PartialEq)]
pub struct RangeImage {
    /// Samples per stripe.
    pub n_x: usize,
    /// Stripes.
    pub n_y: usize,
    /// Grid spacing, m.
    pub resolution_m: f64,
    /// World (x, y) of cell (0, 0), m.
    pub origin_m: [f64; 2],
    cells: Vec<Option<Point3<f64>>>,
}

impl RangeImage {
    /// An empty image.
    pub fn new(n_x: usize, n_y: usize, resolution_m: f64, origin_m: [f64; 2]) -> Self {
        RangeImage { n_x, n_y, resolution_m, origin_m, cells: vec![None; n_x * n_y] }
    }

    /// Sets cell (ix, iy).
    pub fn set(&mut self, ix: usize, iy: usize, p: Point3<f64>) {
        self.cells[iy * self.n_x + ix] = Some(p);
    }

    /// Cell (ix, iy).
    pub fn get(&self, ix: usize, iy: usize) -> Option<Point3<f64>> {
        self.cells[iy * self.n_x + ix]
    }

    /// Every measured point.
    pub fn points(&self) -> Vec<Point3<f64>> {
        self.cells.iter().flatten().copied().collect()
    }

    /// Measured cells.
    pub fn measured(&self) -> usize {
        self.cells.iter().flatten().count()
    }

    /// Heights as CSV: one row per stripe, one column per sample, empty where unmeasured (mm).
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for iy in 0..self.n_y {
            let row: Vec<String> =
                (0..self.n_x).map(|ix| self.get(ix, iy).map_or(String::new(), |p| format!("{:.3}", p.z * 1e3))).collect();
            let _ = writeln!(out, "{}", row.join(","));
        }
        out
    }

    /// Writes the heights as a grey-level PNG (white = highest, black = unmeasured).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        use plotters::prelude::*;
        let err = |e: String| Error::Figure { path: path.to_path_buf(), reason: e };
        let top = self.cells.iter().flatten().map(|p| p.z).fold(1e-9, f64::max);
        let root = BitMapBackend::new(path, (self.n_x as u32, self.n_y as u32)).into_drawing_area();
        root.fill(&BLACK).map_err(|e| err(e.to_string()))?;
        for iy in 0..self.n_y {
            for ix in 0..self.n_x {
                if let Some(p) = self.get(ix, iy) {
                    let g = (40.0 + 215.0 * (p.z / top).clamp(0.0, 1.0)) as u8;
                    root.draw_pixel((ix as i32, (self.n_y - 1 - iy) as i32), &RGBColor(g, g, g)).map_err(|e| err(e.to_string()))?;
                }
            }
        }
        root.present().map_err(|e| err(e.to_string()))
    }
}

/// What range processing produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ProcessedScan {
    /// Every measured point (figure 5a).
    pub raw: Vec<Point3<f64>>,
    /// Points on the object after removing the table and pad and eroding.
    pub eroded: Vec<Point3<f64>>,
    /// The eroded points subsampled: the fit's constraints (figure 5b).
    pub subsampled: Vec<Point3<f64>>,
    /// The grid cells (ix, iy) of `eroded`, in the same order.
    pub cells: Vec<(usize, usize)>,
}

/// Cleans the image in three morphological steps and subsamples it:
///
/// 1. cells within `tolerance` of `background_z` (the pad's top) or below are background;
/// 2. the object mask is **opened** with a square of radius `radius`: eroded (a cell survives
///    only if every cell within the radius is an object cell, which removes isolated spurious
///    returns) and dilated back inside the original mask (which restores the outline the
///    erosion took, so the object does not shrink);
/// 3. a cell with fewer than two object cells within 5 mm of its height among its 3 × 3
///    neighbours is a spurious return inside the object and is dropped;
///
/// then the surviving cells are subsampled on a regular stride to about `target` points.
pub fn process(image: &RangeImage, background_z: f64, tolerance: f64, radius: usize, target: usize) -> ProcessedScan {
    let is_object = |ix: usize, iy: usize| image.get(ix, iy).is_some_and(|p| p.z > background_z + tolerance);
    let mask: Vec<bool> = (0..image.n_y).flat_map(|iy| (0..image.n_x).map(move |ix| (ix, iy))).map(|(ix, iy)| is_object(ix, iy)).collect();
    let opened = open(&mask, image.n_x, image.n_y, radius);
    let mut kept = Vec::new();
    for iy in 0..image.n_y {
        for ix in 0..image.n_x {
            if opened[iy * image.n_x + ix] && !is_spike(image, &mask, ix, iy, SPIKE_M) {
                kept.push((ix, iy));
            }
        }
    }
    let stride = ((kept.len() as f64 / target.max(1) as f64).sqrt().floor() as usize).max(1);
    let eroded: Vec<Point3<f64>> = kept.iter().filter_map(|&(ix, iy)| image.get(ix, iy)).collect();
    let subsampled =
        kept.iter().filter(|(ix, iy)| ix % stride == 0 && iy % stride == 0).filter_map(|&(ix, iy)| image.get(ix, iy)).collect();
    ProcessedScan { raw: image.points(), eroded, subsampled, cells: kept }
}

/// Where the table showed through just outside the object: for every cell 4-adjacent to an
/// object cell of `scan` but not on the object itself (table, pad, shadow or dropout), the
/// point its laser ray passes at the height of that object neighbour. The laser sits
/// `height_m` above the table over x = 0 of its stripe, so the ray to table point (x, y)
/// passes height z at (x (1 − z/H), y). The object's true edge lies between the outermost
/// object point and these: half a cell out from the points on average for an edge along the
/// grid, next to nothing for a slanted one, whose outermost points come close to it.
pub fn beyond_outline(image: &RangeImage, scan: &ProcessedScan, height_m: f64) -> Vec<Point3<f64>> {
    let mut object = vec![false; image.n_x * image.n_y];
    for &(ix, iy) in &scan.cells {
        object[iy * image.n_x + ix] = true;
    }
    let mut out = Vec::new();
    for (&(ix, iy), p) in scan.cells.iter().zip(&scan.eroded) {
        let neighbours = [(ix.wrapping_sub(1), iy), (ix + 1, iy), (ix, iy.wrapping_sub(1)), (ix, iy + 1)];
        for (x, y) in neighbours {
            if x < image.n_x && y < image.n_y && !object[y * image.n_x + x] {
                let (tx, ty) = (image.origin_m[0] + x as f64 * image.resolution_m, image.origin_m[1] + y as f64 * image.resolution_m);
                out.push(Point3::new(tx * (1.0 - p.z / height_m), ty, p.z));
            }
        }
    }
    out
}

/// Height difference within which a neighbour supports a cell as a real surface point, m.
const SPIKE_M: f64 = 0.005;

/// The opening of a mask with a square of radius `r`, within the mask: a cell of the mask
/// survives if some (2r + 1)² square of mask cells lying wholly inside the image covers it
/// (the square's erosion, then its dilation; outside the image counts as background).
///
/// Both steps count cells in windows through summed-area tables, so the cost is two passes
/// over the image whatever `r`, and the windows are counted only at mask cells: a cell off the
/// mask is never eroded and is not kept.
fn open(mask: &[bool], n_x: usize, n_y: usize, r: usize) -> Vec<bool> {
    let full = (2 * r + 1) * (2 * r + 1);
    let inside = |x: usize, y: usize| x >= r && y >= r && x + r < n_x && y + r < n_y;
    let in_mask = SummedArea::of(mask, n_x, n_y);
    let eroded: Vec<bool> =
        (0..mask.len()).map(|i| mask[i] && inside(i % n_x, i / n_x) && in_mask.window(i % n_x, i / n_x, r) == full).collect();
    let in_eroded = SummedArea::of(&eroded, n_x, n_y);
    (0..mask.len()).map(|i| mask[i] && in_eroded.window(i % n_x, i / n_x, r) > 0).collect()
}

/// A summed-area table of a mask of `n_x` × `n_y` cells: entry (x, y) of the
/// (n_x + 1) × (n_y + 1) table counts the set cells with x' < x and y' < y.
struct SummedArea {
    n_x: usize,
    n_y: usize,
    table: Vec<usize>,
}

impl SummedArea {
    fn of(mask: &[bool], n_x: usize, n_y: usize) -> Self {
        let w = n_x + 1;
        let mut table = vec![0usize; w * (n_y + 1)];
        for y in 0..n_y {
            let mut row = 0;
            for x in 0..n_x {
                row += usize::from(mask[y * n_x + x]);
                table[(y + 1) * w + x + 1] = table[y * w + x + 1] + row;
            }
        }
        SummedArea { n_x, n_y, table }
    }

    /// Set cells in the square of radius `r` around (x, y), clipped to the mask.
    fn window(&self, x: usize, y: usize, r: usize) -> usize {
        let (x0, y0, x1, y1) = (x.saturating_sub(r), y.saturating_sub(r), (x + r + 1).min(self.n_x), (y + r + 1).min(self.n_y));
        let w = self.n_x + 1;
        let at = |x: usize, y: usize| self.table[y * w + x];
        at(x1, y1) + at(x0, y0) - at(x0, y1) - at(x1, y0)
    }
}

/// Whether cell (ix, iy) is a spurious return: fewer than two of the object cells among its
/// 3 × 3 neighbours lie within `limit` of its height. A point on a real surface has
/// neighbours at its own height, however narrow the surface (a one-cell ledge along an edge
/// has two, the cells before and after it along the edge); a return at a random height has
/// none. (Comparing with the neighbours' median instead would drop a narrow ledge beside a
/// taller part, such as the eraser's felt base beside its body, whose median is the body's.)
/// Background cells are left out, and a cell with fewer than three object neighbours is
/// kept (an outline corner has nothing to compare with).
fn is_spike(image: &RangeImage, mask: &[bool], ix: usize, iy: usize, limit: f64) -> bool {
    let Some(p) = image.get(ix, iy) else { return false };
    let (mut neighbours, mut near) = (0, 0);
    for dy in -1isize..=1 {
        for dx in -1isize..=1 {
            let (x, y) = (ix as isize + dx, iy as isize + dy);
            if (dx, dy) != (0, 0)
                && x >= 0
                && y >= 0
                && (x as usize) < image.n_x
                && (y as usize) < image.n_y
                && mask[y as usize * image.n_x + x as usize]
            {
                if let Some(q) = image.get(x as usize, y as usize) {
                    neighbours += 1;
                    near += usize::from((q.z - p.z).abs() <= limit);
                }
            }
        }
    }
    neighbours >= 3 && near < 2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erosion_removes_isolated_points_and_keeps_the_core() {
        let mut img = RangeImage::new(20, 20, 0.001, [0.0, 0.0]);
        for iy in 0..20 {
            for ix in 0..20 {
                img.set(ix, iy, Point3::new(ix as f64 * 1e-3, iy as f64 * 1e-3, 0.0));
            }
        }
        // A 6 × 6 object and one spurious return far from it.
        for iy in 5..11 {
            for ix in 5..11 {
                img.set(ix, iy, Point3::new(ix as f64 * 1e-3, iy as f64 * 1e-3, 0.03));
            }
        }
        img.set(17, 17, Point3::new(0.017, 0.017, 0.05));
        // A spurious return inside the object.
        img.set(7, 7, Point3::new(0.007, 0.007, 0.09));
        let p = process(&img, 0.0, 0.002, 1, 1000);
        // Opening keeps the whole 6 × 6 object (less the inner spike); the far spike is gone.
        assert_eq!(p.eroded.len(), 35);
        assert!(p.eroded.iter().all(|q| (q.z - 0.03).abs() < 1e-12));
        assert_eq!(p.raw.len(), 400);
        // Subsampling to about 4: stride ⌊√(35 / 4)⌋ = 2 keeps every other row and column of
        // the 6 × 6 object, 3 × 3 = 9 cells.
        let sub = process(&img, 0.0, 0.002, 1, 4);
        assert_eq!(sub.subsampled.len(), 9);
    }

    /// The opening against the (2r + 1)² window tested cell by cell (erosion, then dilation,
    /// within the mask), on random masks of several sizes and radii, edges included.
    #[test]
    fn summed_area_opening_equals_the_square_window() {
        use rand::{Rng, SeedableRng};
        let brute = |mask: &[bool], n_x: usize, n_y: usize, r: usize, erode: bool| -> Vec<bool> {
            let r = r as isize;
            let at =
                |x: isize, y: isize| x >= 0 && y >= 0 && (x as usize) < n_x && (y as usize) < n_y && mask[y as usize * n_x + x as usize];
            (0..n_y as isize)
                .flat_map(|y| (0..n_x as isize).map(move |x| (x, y)))
                .map(|(x, y)| {
                    let mut window = (-r..=r).flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)));
                    if erode {
                        window.all(|(dx, dy)| at(x + dx, y + dy))
                    } else {
                        window.any(|(dx, dy)| at(x + dx, y + dy))
                    }
                })
                .collect()
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (n_x, n_y) in [(1, 1), (3, 7), (12, 9), (31, 20)] {
            for density in [0.3, 0.8, 0.97] {
                let mask: Vec<bool> = (0..n_x * n_y).map(|_| rng.random::<f64>() < density).collect();
                for r in 0..4 {
                    let dilated = brute(&brute(&mask, n_x, n_y, r, true), n_x, n_y, r, false);
                    let want: Vec<bool> = mask.iter().zip(&dilated).map(|(m, d)| *m && *d).collect();
                    assert_eq!(open(&mask, n_x, n_y, r), want, "{n_x}×{n_y} r {r}");
                }
            }
        }
    }
}
