//! The axis-restricted planar map `S(a, b) = (s_a(a, b), b)` (beyond the paper; its own proposed
//! fix in [VDM 2007, Sect. 6]).
//!
//! For orthogonal views V2 is an axis of V1's image plane: `a` is measured along it (V1's
//! `right`, [`crate::view::ViewPair`]) and `b` along the axis both image planes share. Vertices
//! move only along `a`, i.e. along V2's line of sight, so the silhouette seen from V2 is unchanged
//! by construction. The outlines are matched row by row (same normalised `b`): in each raster row
//! the base silhouette covers `[lo₁(b), hi₁(b)]` and the target `[lo₂(b), hi₂(b)]` (normalised
//! `a`), and
//!
//! ```text
//! s_a(a, b) = lo₂(b) + (a − lo₁(b)) · (hi₂(b) − lo₂(b)) / (hi₁(b) − lo₁(b))
//! ```
//!
//! is increasing in `a` (no fold), linear between rows. The rows are cut from the exact
//! silhouettes ([`crate::exact`]), not the raster. Rows where either silhouette is not a single
//! interval use its outer extent and are reported.

use ffdkit_geom::Vec2;

use crate::exact::Shapes;
use crate::matching::Normalisation;

/// Slope of the axis map outside a base row's interval (normalised units): a silhouette peak up
/// to a quarter of the width between two rows lands within a pixel of the target's row at 1024².
pub const OUTSIDE_SLOPE: f64 = 1.0 / 256.0;

/// Per row of a silhouette: the covered interval in normalised coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct RowTable {
    /// Normalised `b` of each non-empty row's centre, increasing.
    pub b: Vec<f64>,
    /// Normalised `a` of the row's leftmost covered pixel edge.
    pub lo: Vec<f64>,
    /// Normalised `a` of the row's rightmost covered pixel edge.
    pub hi: Vec<f64>,
    /// Normalised `b` of the rows covered by more than one interval.
    pub split_rows: Vec<f64>,
}

impl RowTable {
    /// `rows` equally spaced rows across the exact silhouette `shapes` ([`crate::exact`]),
    /// normalised by `norm`: each row's interval runs from the leftmost to the rightmost crossing
    /// of the polygon boundary, so it is exact at the row and linear in between (no pixel
    /// staircase); rows that miss the polygon are left out.
    pub fn of_shapes(shapes: &Shapes, norm: &Normalisation, rows: usize) -> Self {
        let edges: Vec<(Vec2, Vec2)> = shapes
            .iter()
            .flatten()
            .flat_map(|c| {
                (0..c.len()).map(move |k| {
                    let (p, q) = (c[k], c[(k + 1) % c.len()]);
                    (Vec2::new(p[0], p[1]), Vec2::new(q[0], q[1]))
                })
            })
            .map(|(p, q)| (norm.apply(p), norm.apply(q)))
            .collect();
        let (ylo, yhi) = edges
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                (lo.min(e.0.y), hi.max(e.0.y))
            });
        let step = (yhi - ylo) / rows as f64;
        let mut lo = vec![f64::INFINITY; rows];
        let mut hi = vec![f64::NEG_INFINITY; rows];
        let mut crossings = vec![0usize; rows];
        for (p, q) in &edges {
            let (a, b) = if p.y <= q.y { (p, q) } else { (q, p) };
            if a.y == b.y {
                continue;
            }
            // Rows whose height lies in [a.y, b.y).
            let first = ((a.y - ylo) / step - 0.5).ceil().max(0.0) as usize;
            for k in first..rows {
                let y = ylo + (k as f64 + 0.5) * step;
                if y >= b.y {
                    break;
                }
                if y < a.y {
                    continue;
                }
                let x = a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x);
                lo[k] = lo[k].min(x);
                hi[k] = hi[k].max(x);
                crossings[k] += 1;
            }
        }
        let mut table = RowTable {
            b: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
            split_rows: Vec::new(),
        };
        for k in (0..rows).filter(|&k| crossings[k] >= 2 && hi[k] > lo[k]) {
            let y = ylo + (k as f64 + 0.5) * step;
            table.b.push(y);
            table.lo.push(lo[k]);
            table.hi.push(hi[k]);
            if crossings[k] > 2 {
                table.split_rows.push(y);
            }
        }
        table
    }

    /// The interval `(lo, hi)` at normalised height `b`: linear between rows, the nearest row
    /// outside them. Panics on an empty table (a programmer error: silhouettes have area).
    pub fn interval(&self, b: f64) -> (f64, f64) {
        let n = self.b.len();
        let k = self.b.partition_point(|&x| x <= b);
        if k == 0 || k == n {
            let i = if k == 0 { 0 } else { n - 1 };
            return (self.lo[i], self.hi[i]);
        }
        let t = (b - self.b[k - 1]) / (self.b[k] - self.b[k - 1]);
        let lerp = |v: &[f64]| v[k - 1] + t * (v[k] - v[k - 1]);
        (lerp(&self.lo), lerp(&self.hi))
    }
}

/// The axis-restricted map from V1's image plane to itself.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisMap {
    /// Rows of the base silhouette (from V1).
    pub base: RowTable,
    /// Rows of the target silhouette (from V2).
    pub target: RowTable,
    /// Normalisation of the base outline box.
    pub base_norm: Normalisation,
    /// Where the normalised target lands ([`crate::extrude::output_box`]).
    pub out: Normalisation,
}

impl AxisMap {
    /// The map taking the rows of the exact silhouette `base` (normalised by `base_norm`) onto
    /// those of `target` (normalised by `target_norm`), `rows` rows each, the target denormalised
    /// into `out`.
    pub fn new(
        (base, base_norm): (&Shapes, Normalisation),
        (target, target_norm): (&Shapes, Normalisation),
        out: Normalisation,
        rows: usize,
    ) -> Self {
        AxisMap {
            base: RowTable::of_shapes(base, &base_norm, rows),
            target: RowTable::of_shapes(target, &target_norm, rows),
            base_norm,
            out,
        }
    }

    /// `(s_a(a, b), b)`: only `a` changes. A vertex outside the base row's interval (a peak of
    /// the silhouette between two rows, where the interpolated interval is narrower) is moved
    /// with the small slope [`OUTSIDE_SLOPE`] from the nearer end, not along the row map
    /// extended, whose slope `(hi₂ − lo₂) / (hi₁ − lo₁)` is unbounded on thin rows: the map stays
    /// increasing in `a` (injective) and such vertices land next to the target's row.
    pub fn map(&self, p: Vec2) -> Vec2 {
        let q = self.base_norm.apply(p);
        let (lo1, hi1) = self.base.interval(q.y);
        let (lo2, hi2) = self.target.interval(q.y);
        let x = if q.x <= lo1 {
            lo2 + (q.x - lo1) * OUTSIDE_SLOPE
        } else if q.x >= hi1 {
            hi2 + (q.x - hi1) * OUTSIDE_SLOPE
        } else {
            lo2 + (q.x - lo1) * (hi2 - lo2) / (hi1 - lo1)
        };
        Vec2::new(self.out.lo.x + x * self.out.size.x, p.y)
    }

    /// `∂s_a/∂a` at each base row: the Jacobian determinant of `S` there (positive: no fold).
    pub fn slopes(&self) -> Vec<f64> {
        let scale = self.out.size.x / self.base_norm.size.x;
        (0..self.base.b.len())
            .map(|k| {
                let (lo2, hi2) = self.target.interval(self.base.b[k]);
                scale * (hi2 - lo2) / (self.base.hi[k] - self.base.lo[k])
            })
            .collect()
    }

    /// `max ‖S(end) − target end‖` over the base rows' two ends, in normalised units: how well the
    /// row ends land on the target's.
    pub fn max_residual(&self) -> f64 {
        let mut worst = 0.0f64;
        for k in 0..self.base.b.len() {
            let (lo2, hi2) = self.target.interval(self.base.b[k]);
            for (a, want) in [(self.base.lo[k], lo2), (self.base.hi[k], hi2)] {
                let p = self.base_norm.invert(Vec2::new(a, self.base.b[k]));
                let got = (self.map(p).x - self.out.lo.x) / self.out.size.x;
                worst = worst.max((got - want).abs());
            }
        }
        worst
    }

    /// Normalised heights of the rows (in either silhouette) that are not a single interval.
    pub fn split_rows(&self) -> Vec<f64> {
        let mut rows: Vec<f64> = self
            .base
            .split_rows
            .iter()
            .chain(&self.target.split_rows)
            .copied()
            .collect();
        rows.sort_by(f64::total_cmp);
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::silhouette;
    use crate::extrude::output_box;
    use ffdkit_geom::primitives::Primitive;

    fn exact_from_z(m: &ffdkit_geom::TriMesh) -> (Shapes, Normalisation) {
        let pts: Vec<Vec2> = m.vertices.iter().map(|p| p.xy()).collect();
        let (lo, hi) = ffdkit_geom::cloud::bounds_of(&pts).unwrap();
        (
            silhouette(&pts, &m.triangles),
            Normalisation::of_box(lo, hi),
        )
    }

    #[test]
    fn disc_rows_map_onto_square_rows() {
        let (disc, nd) = exact_from_z(&Primitive::Cylinder.mesh(96).unwrap());
        let (square, ns) = exact_from_z(&Primitive::Cube.mesh(4).unwrap());
        let box_of = |n: &Normalisation| (n.lo, n.lo + n.size);
        let map = AxisMap::new(
            (&disc, nd),
            (&square, ns),
            output_box(box_of(&nd), box_of(&ns)),
            1024,
        );
        // A point on the disc's rim (the 96-gon) at height b goes to the square's side, x = ±1,
        // up to the row interpolation (rows 2/1024 apart).
        for k in 1..20 {
            let y = -0.9 + 1.8 * k as f64 / 20.0;
            let x = (1.0 - y * y).sqrt() * (96.0f64.recip() * std::f64::consts::PI).cos();
            let right = map.map(Vec2::new(x, y));
            assert!((right.x - 1.0).abs() < 5e-3, "y {y}: {right:?}");
            assert_eq!(right.y, y, "b is untouched");
            assert!((map.map(Vec2::new(-x, y)).x + 1.0).abs() < 5e-3);
        }
        assert!(map.slopes().iter().all(|&s| s > 0.0));
        assert!(map.max_residual() < 1e-12);
        assert!(map.split_rows().is_empty());
    }

    #[test]
    fn torus_side_view_rows_are_reported() {
        // Seen from +z the torus's middle rows cross the hole: two intervals.
        let (torus, norm) = exact_from_z(&Primitive::Torus.mesh(48).unwrap());
        let t = RowTable::of_shapes(&torus, &norm, 128);
        assert!(!t.split_rows.is_empty());
        // The hole spans |y| < 0.4 of the torus's 1.0 radius: normalised b in (0.3, 0.7).
        assert!(
            t.split_rows.iter().all(|&b| b > 0.29 && b < 0.71),
            "{:?}",
            t.split_rows
        );
        // Every row of the annulus's outer 48-gon: its half-width at height y within the
        // polygon's, between the apothem and the radius.
        for (k, &b) in t.b.iter().enumerate() {
            let y = 2.0 * b - 1.0;
            let half = 0.5 * (t.hi[k] - t.lo[k]) * 2.0;
            let apothem = (std::f64::consts::PI / 48.0).cos();
            assert!(half <= (1.0 - y * y).sqrt() + 1e-9, "row {y}: {half}");
            assert!(
                half >= (apothem * apothem - y * y).max(0.0).sqrt() - 1e-9,
                "row {y}: {half}"
            );
        }
    }
}
