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
//! is increasing in `a` (no fold), linear between rows. Rows where either silhouette is not a
//! single interval use its outer extent and are reported.

use ffdkit_geom::Vec2;

use crate::matching::Normalisation;
use crate::silhouette::Silhouette;

/// Per raster row of a silhouette: the covered interval in normalised coordinates.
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
    /// The rows of `sil`'s raster, normalised by `norm` (its outline box).
    pub fn of(sil: &Silhouette, norm: &Normalisation) -> Self {
        let mask = &sil.mask;
        let mut table = RowTable {
            b: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
            split_rows: Vec::new(),
        };
        for j in 0..mask.height {
            let row = &mask.data[j * mask.width..(j + 1) * mask.width];
            let Some(first) = row.iter().position(|&c| c) else {
                continue;
            };
            let last = row.iter().rposition(|&c| c).expect("row has a set pixel");
            let runs = row.windows(2).filter(|w| !w[0] && w[1]).count() + usize::from(row[0]);
            let y = j as f64 + 0.5;
            let lo = norm.apply(sil.framing.to_plane(Vec2::new(first as f64, y)));
            let hi = norm.apply(sil.framing.to_plane(Vec2::new(last as f64 + 1.0, y)));
            table.b.push(lo.y);
            table.lo.push(lo.x);
            table.hi.push(hi.x);
            if runs > 1 {
                table.split_rows.push(lo.y);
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
    /// The map taking `base`'s rows onto `target`'s, each normalised by its outline box, the
    /// target denormalised into `out`.
    pub fn new(base: &Silhouette, target: &Silhouette, out: Normalisation) -> Self {
        let base_norm = Normalisation::of_box(base.bounds.0, base.bounds.1);
        let target_norm = Normalisation::of_box(target.bounds.0, target.bounds.1);
        AxisMap {
            base: RowTable::of(base, &base_norm),
            target: RowTable::of(target, &target_norm),
            base_norm,
            out,
        }
    }

    /// `(s_a(a, b), b)`: only `a` changes. A vertex outside the base row's interval (between
    /// two rows of different width, or a pixel outside the traced silhouette) keeps its distance
    /// to the nearer end (slope 1 in normalised units) instead of following the row map extended,
    /// whose slope `(hi₂ − lo₂) / (hi₁ − lo₁)` is unbounded on thin rows: such vertices land as
    /// far outside the target's row as they were outside the base's, and the map stays
    /// increasing in `a` (injective).
    pub fn map(&self, p: Vec2) -> Vec2 {
        let q = self.base_norm.apply(p);
        let (lo1, hi1) = self.base.interval(q.y);
        let (lo2, hi2) = self.target.interval(q.y);
        let x = if q.x <= lo1 {
            lo2 + (q.x - lo1)
        } else if q.x >= hi1 {
            hi2 + (q.x - hi1)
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
    use crate::extrude::output_box;
    use crate::silhouette::extract;
    use crate::view::ViewFrame;
    use ffdkit_geom::Vec3;
    use ffdkit_geom::primitives::Primitive;

    #[test]
    fn disc_rows_map_onto_square_rows() {
        let view = ViewFrame::new(Vec3::z(), "v").unwrap();
        let disc = extract(&Primitive::Cylinder.mesh(96).unwrap(), &view, 256, "cyl").unwrap();
        let square = extract(&Primitive::Cube.mesh(4).unwrap(), &view, 256, "cube").unwrap();
        let map = AxisMap::new(&disc, &square, output_box(disc.bounds, square.bounds));
        // A point on the disc's rim at height b goes to the square's side, x = ±1.
        for k in 1..20 {
            let y = -0.9 + 1.8 * k as f64 / 20.0;
            let x = (1.0 - y * y).sqrt() * (96.0f64.recip() * std::f64::consts::PI).cos();
            let px = 1.0 / disc.framing.scale;
            let right = map.map(Vec2::new(x, y));
            assert!((right.x - 1.0).abs() < 3.0 * px, "y {y}: {right:?}");
            assert_eq!(right.y, y, "b is untouched");
            assert!((map.map(Vec2::new(-x, y)).x + 1.0).abs() < 3.0 * px);
        }
        assert!(map.slopes().iter().all(|&s| s > 0.0));
        assert!(map.max_residual() < 1e-12);
        assert!(map.split_rows().is_empty());
    }

    #[test]
    fn torus_side_view_rows_are_reported() {
        // Seen from +z the torus's middle rows cross the hole: two intervals.
        let view = ViewFrame::new(Vec3::z(), "v").unwrap();
        let torus = extract(&Primitive::Torus.mesh(48).unwrap(), &view, 128, "torus").unwrap();
        let norm = Normalisation::of_box(torus.bounds.0, torus.bounds.1);
        let t = RowTable::of(&torus, &norm);
        assert!(!t.split_rows.is_empty());
        // The hole spans |y| < 0.4 of the torus's 1.0 radius: normalised b in (0.3, 0.7).
        assert!(
            t.split_rows.iter().all(|&b| b > 0.25 && b < 0.75),
            "{:?}",
            t.split_rows
        );
    }
}
