//! The axis-restricted planar map `S(a, b) = (s_a(a, b), b)` (beyond the paper; its own proposed
//! fix in [VDM 2007, Sect. 6]).
//!
//! For orthogonal views V2 is an axis of V1's image plane: `a` is measured along it (V1's
//! `right`, [`crate::view::ViewPair`]) and `b` along the axis both image planes share. Vertices
//! move only along `a`, i.e. along V2's line of sight, so the silhouette seen from V2 is unchanged
//! by construction. The outlines are matched row by row (same normalised `b`): in row `k` the
//! base silhouette is enclosed by `[lo₁ₖ, hi₁ₖ]` ([`Fit::Enclosing`]) and the target covers
//! `[lo₂ₖ, hi₂ₖ]` (normalised `a`), and
//!
//! ```text
//! s_a(a, b_k) = lo₂ₖ + (a − lo₁ₖ) · (hi₂ₖ − lo₂ₖ) / (hi₁ₖ − lo₁ₖ)
//! ```
//!
//! is increasing in `a` (no fold). Between rows the map is affine on the two triangles of each
//! strip ([`AxisMap::map`]), so the mesh can be cut along these cells ([`crate::cells`]) and the
//! output is then the exact image of the base under an injective map of space: it adds no
//! self-intersections. (Interpolating the row maps instead, linear in `b` but not affine, let
//! the output's triangles cross where the base's outline is nearly level — a row's interval
//! jumps there and triangles spanning it were sheared past their neighbours — and squeezing
//! vertices outside the interpolated interval with a small slope did the same at the rim.) The
//! rows are cut from the exact silhouettes ([`crate::exact`]), not the raster, and thinned where
//! the outlines are straight ([`ROW_TOLERANCE`]). Rows where either silhouette is not a single
//! interval use its outer extent and are reported.

use ffdkit_geom::Vec2;

use crate::cells::Cells;
use crate::exact::Shapes;
use crate::matching::Normalisation;

/// How a row table's intervals are cut from the silhouette.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fit {
    /// From the leftmost to the rightmost crossing of the outline at the row's height: exact at
    /// the row, a chord of the outline in between (the target's rows, which the map lands on).
    Crossing,
    /// The crossings, widened until the intervals interpolated between rows hold every point of
    /// the silhouette (the base's rows; a row that crosses no edge takes the silhouette's extent
    /// over the two strips around it), so that no vertex lies beyond its row's ends.
    Enclosing,
}

/// Per row of a silhouette: the covered interval in normalised coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct RowTable {
    /// Normalised `b` of each non-empty row's centre, increasing.
    pub b: Vec<f64>,
    /// Normalised `a` of the row interval's left end.
    pub lo: Vec<f64>,
    /// Normalised `a` of the row interval's right end.
    pub hi: Vec<f64>,
    /// Normalised `b` of the rows covered by more than one interval.
    pub split_rows: Vec<f64>,
}

impl RowTable {
    /// `rows` equally spaced rows across the exact silhouette `shapes` ([`crate::exact`]),
    /// normalised by `norm`, their intervals cut as `fit` says; rows that miss the polygon are
    /// left out. Either fit is exact at the polygon's vertices' heights only up to the row
    /// spacing, and linear in between (no pixel staircase).
    ///
    /// With [`Fit::Enclosing`] a row that crosses no edge takes `lo_k = min { a : (a, b) ∈ Ω,
    /// b_{k−1} ≤ b ≤ b_{k+1} }` (and `hi_k` the max) over the silhouette `Ω`, and then every row
    /// is widened by the most its chords miss the outline's vertices by (`RowTable::enclose`).
    pub fn of_shapes(shapes: &Shapes, norm: &Normalisation, rows: usize, fit: Fit) -> Self {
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
            .map(|(p, q)| if p.y <= q.y { (p, q) } else { (q, p) })
            .collect();
        let (ylo, yhi) = edges
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                (lo.min(e.0.y), hi.max(e.1.y))
            });
        let step = (yhi - ylo) / rows as f64;
        let centre = |k: usize| ylo + (k as f64 + 0.5) * step;
        let mut lo = vec![f64::INFINITY; rows];
        let mut hi = vec![f64::NEG_INFINITY; rows];
        let mut crossings = vec![0usize; rows];
        for (a, b) in edges.iter().filter(|(a, b)| a.y < b.y) {
            // Rows whose height lies in [a.y, b.y).
            let first = ((a.y - ylo) / step - 0.5).ceil().max(0.0) as usize;
            for k in first..rows {
                let y = centre(k);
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
        if fit == Fit::Enclosing {
            // Strip j runs from row j − 1's centre to row j's (strip 0 from the bottom, strip
            // `rows` to the top); each edge's part in it widens the strip's extent.
            let mut strip_lo = vec![f64::INFINITY; rows + 1];
            let mut strip_hi = vec![f64::NEG_INFINITY; rows + 1];
            let strip = |y: f64| (((y - ylo) / step + 0.5).floor().max(0.0) as usize).min(rows);
            for (a, b) in &edges {
                for j in strip(a.y)..=strip(b.y) {
                    let y0 = a.y.max(if j == 0 { ylo } else { centre(j - 1) });
                    let y1 = b.y.min(if j == rows { yhi } else { centre(j) });
                    let (x0, x1) = if b.y > a.y {
                        let x_at = |y: f64| a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x);
                        (x_at(y0), x_at(y1))
                    } else {
                        (a.x, b.x)
                    };
                    strip_lo[j] = strip_lo[j].min(x0.min(x1));
                    strip_hi[j] = strip_hi[j].max(x0.max(x1));
                }
            }
            for k in (0..rows).filter(|&k| crossings[k] < 2) {
                lo[k] = strip_lo[k].min(strip_lo[k + 1]);
                hi[k] = strip_hi[k].max(strip_hi[k + 1]);
            }
        }
        let mut table = RowTable {
            b: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
            split_rows: Vec::new(),
        };
        let keep = |k: usize| match fit {
            Fit::Crossing => crossings[k] >= 2 && hi[k] > lo[k],
            Fit::Enclosing => hi[k] > lo[k],
        };
        for k in (0..rows).filter(|&k| keep(k)) {
            table.b.push(centre(k));
            table.lo.push(lo[k]);
            table.hi.push(hi[k]);
            if crossings[k] > 2 {
                table.split_rows.push(centre(k));
            }
        }
        if fit == Fit::Enclosing {
            table.enclose(edges.iter().flat_map(|&(a, b)| [a, b]));
        }
        table
    }

    /// Widens rows so that the intervals, interpolated between rows (held beyond the first and
    /// last), hold every point of `vertices`: a row's chord misses the outline most at one of its
    /// vertices (the outline is straight in between and the rows are exact at their heights), and
    /// lowering both ends of a chord by the largest miss in its strip lowers all of it by as much.
    fn enclose(&mut self, vertices: impl Iterator<Item = Vec2>) {
        let n = self.b.len();
        if n == 0 {
            return;
        }
        let (mut dlo, mut dhi) = (vec![0.0f64; n], vec![0.0f64; n]);
        for v in vertices {
            let k = self.b.partition_point(|&y| y <= v.y);
            let (i, j) = (k.max(1) - 1, k.min(n - 1));
            let (lo, hi) = self.interval(v.y);
            for r in [i, j] {
                dlo[r] = dlo[r].max(lo - v.x);
                dhi[r] = dhi[r].max(v.x - hi);
            }
        }
        for r in 0..n {
            self.lo[r] -= dlo[r];
            self.hi[r] += dhi[r];
        }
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
    /// The target's interval `(lo₂, hi₂)` at each base row's height.
    pub onto: Vec<(f64, f64)>,
}

impl AxisMap {
    /// The map taking the rows of the exact silhouette `base` (normalised by `base_norm`) onto
    /// those of `target` (normalised by `target_norm`), `rows` rows each, the target denormalised
    /// into `out`. The base's rows are thinned (`thinned`, tolerance `tol` = [`ROW_TOLERANCE`]
    /// row spacings) and the kept ones widened by `tol` on both sides: a dropped row's ends lay
    /// within `tol` of the chords, so the kept rows still enclose the silhouette.
    pub fn new(
        (base, base_norm): (&Shapes, Normalisation),
        (target, target_norm): (&Shapes, Normalisation),
        out: Normalisation,
        rows: usize,
    ) -> Self {
        let mut base = RowTable::of_shapes(base, &base_norm, rows, Fit::Enclosing);
        let target = RowTable::of_shapes(target, &target_norm, rows, Fit::Crossing);
        let onto: Vec<(f64, f64)> = base.b.iter().map(|&b| target.interval(b)).collect();
        let tol = ROW_TOLERANCE / rows as f64;
        let kept = thinned(&base, &onto, tol);
        let pick = |v: &[f64]| kept.iter().map(|&k| v[k]).collect();
        base.b = pick(&base.b);
        base.lo = pick(&base.lo).into_iter().map(|v: f64| v - tol).collect();
        base.hi = pick(&base.hi).into_iter().map(|v: f64| v + tol).collect();
        let onto = kept.iter().map(|&k| onto[k]).collect();
        AxisMap {
            base,
            target,
            base_norm,
            out,
            onto,
        }
    }

    /// `(s_a(a, b), b)`: only `a` changes, piecewise affinely. Row `k`'s interval
    /// `[L_k, R_k]` goes affinely onto the target's, `s_a = lo₂ + σ_k (a − lo₁)` with slope
    /// `σ_k = (hi₂ − lo₂) / (hi₁ − lo₁) > 0`; beyond the first and last rows that row's map holds.
    /// The strip between rows `k` and `k + 1` is split by its diagonal `L_k R_{k+1}` into the
    /// triangles `L_k R_k R_{k+1}` (slope `σ_k`) and `L_k R_{k+1} L_{k+1}` (slope `σ_{k+1}`), each
    /// mapped affinely onto its image, with `t = (b − b_k) / (b_{k+1} − b_k)`:
    ///
    /// ```text
    /// below the diagonal: s_a = lo₂ₖ + σ_k (a − lo₁ₖ) + t (hi₂ₖ₊₁ − lo₂ₖ − σ_k (hi₁ₖ₊₁ − lo₁ₖ))
    /// above it:           s_a = lo₂ₖ₊₁ + σ_{k+1} (a − lo₁ₖ₊₁)
    ///                           + (1 − t) (lo₂ₖ − lo₂ₖ₊₁ − σ_{k+1} (lo₁ₖ − lo₁ₖ₊₁))
    /// ```
    ///
    /// Continuous, increasing in `a` (no fold), `b` unchanged: the map of space
    /// `(a, b, w) ↦ (s_a(a, b), b, w)` is injective. Every point of the base's silhouette lies in
    /// its row's (enclosing, [`Fit::Enclosing`]) interval, so no vertex is extrapolated and each
    /// lands within the target's extent; [`AxisMap::cells`] are where the map is affine.
    pub fn map(&self, p: Vec2) -> Vec2 {
        let q = self.base_norm.apply(p);
        let (b, lo1, hi1) = (&self.base.b, &self.base.lo, &self.base.hi);
        let row = |k: usize, a: f64| {
            let (lo2, hi2) = self.onto[k];
            lo2 + (a - lo1[k]) * (hi2 - lo2) / (hi1[k] - lo1[k])
        };
        let k = b.partition_point(|&y| y <= q.y);
        let x = if k == 0 || k == b.len() {
            row(k.min(b.len() - 1), q.x)
        } else {
            let (i, j) = (k - 1, k);
            let t = (q.y - b[i]) / (b[j] - b[i]);
            let d = Vec2::new(hi1[j] - lo1[i], b[j] - b[i]);
            let above = d.x * (q.y - b[i]) - d.y * (q.x - lo1[i]) > 0.0;
            if above {
                row(j, q.x) + (1.0 - t) * (self.onto[i].0 - row(j, lo1[i]))
            } else {
                row(i, q.x) + t * (self.onto[j].1 - row(i, hi1[j]))
            }
        };
        Vec2::new(self.out.lo.x + x * self.out.size.x, p.y)
    }

    /// The cells where [`AxisMap::map`] is affine, in V1's image plane: the base rows' lines and
    /// each strip's diagonal ([`crate::cells`]).
    pub fn cells(&self) -> Cells {
        let at = |a: f64, b: f64| self.base_norm.invert(Vec2::new(a, b));
        let b = &self.base.b;
        Cells {
            rows: b.iter().map(|&y| at(0.0, y).y).collect(),
            diagonals: (1..b.len())
                .map(|k| (at(self.base.lo[k - 1], b[k - 1]), at(self.base.hi[k], b[k])))
                .collect(),
        }
    }

    /// `∂s_a/∂a` at each base row: the Jacobian determinant of `S` there (positive: no fold).
    pub fn slopes(&self) -> Vec<f64> {
        let scale = self.out.size.x / self.base_norm.size.x;
        (0..self.base.b.len())
            .map(|k| {
                let (lo2, hi2) = self.onto[k];
                scale * (hi2 - lo2) / (self.base.hi[k] - self.base.lo[k])
            })
            .collect()
    }

    /// `max ‖S(end) − target end‖` over the base rows' two ends, in normalised units: how well the
    /// row ends land on the target's.
    pub fn max_residual(&self) -> f64 {
        let mut worst = 0.0f64;
        for k in 0..self.base.b.len() {
            let (lo2, hi2) = self.onto[k];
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

/// How far a dropped row's ends may lie from the chords through the kept rows, in row spacings
/// (`thinned`): half a pixel at the default `--resolution`, where the rows are a pixel apart.
pub const ROW_TOLERANCE: f64 = 0.5;

/// The rows of `base` (with the target's intervals `onto` at their heights) that are kept when a
/// row is dropped wherever its four ends lie within `tol` of the chords through the kept rows
/// around it. Greedy from the bottom: each kept row is followed by the farthest row that the
/// chords from it reach; the first and last rows are kept. Fewer rows are fewer cells to cut the
/// mesh along ([`crate::cells`]).
fn thinned(base: &RowTable, onto: &[(f64, f64)], tol: f64) -> Vec<usize> {
    let n = base.b.len();
    let fits = |i: usize, e: usize| {
        (i + 1..e).all(|k| {
            let t = (base.b[k] - base.b[i]) / (base.b[e] - base.b[i]);
            let chord = |v: &dyn Fn(usize) -> f64| v(i) + t * (v(e) - v(i));
            let inside_lo = base.lo[k] - chord(&|m| base.lo[m]);
            let inside_hi = chord(&|m| base.hi[m]) - base.hi[k];
            inside_lo.abs() <= tol
                && inside_hi.abs() <= tol
                && (onto[k].0 - chord(&|m| onto[m].0)).abs() <= tol
                && (onto[k].1 - chord(&|m| onto[m].1)).abs() <= tol
        })
    };
    let mut kept = vec![0];
    let mut i = 0;
    while i + 1 < n {
        let mut e = i + 1;
        while e + 1 < n && fits(i, e + 1) {
            e += 1;
        }
        kept.push(e);
        i = e;
    }
    kept.truncate(n);
    kept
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
        // from inside: the disc's rows enclose it, by at most the outline's change over two row
        // spacings (rows 2/1024 apart) plus the widening, and the polygon's sagitta, all
        // stretched by the row's slope 1/w.
        let rim = |y: f64| {
            disc.iter()
                .flatten()
                .flat_map(|c| (0..c.len()).map(move |k| (c[k], c[(k + 1) % c.len()])))
                .filter(|(p, q)| (p[1] <= y) != (q[1] <= y))
                .map(|(p, q)| p[0] + (y - p[1]) / (q[1] - p[1]) * (q[0] - p[0]))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        for k in 1..20 {
            let y = -0.9 + 1.8 * k as f64 / 20.0;
            let w = (1.0 - y * y).sqrt();
            let cos = (96.0f64.recip() * std::f64::consts::PI).cos();
            // On the polygon's outline, just inside (the disc is symmetric about a = 0).
            let x = rim(y) - 1e-12;
            // Between the polygon's incircle and circumcircle.
            let inner = (cos * cos - y * y).sqrt();
            assert!((inner..=w).contains(&(x + 1e-12)), "y {y}: rim at {x}");
            let wn = (1.0 - (y.abs() + 4.0 / 1024.0).powi(2)).sqrt();
            let bound = ((w - wn) + 1.0 / 1024.0 + w * (1.0 - cos)) / w;
            let right = map.map(Vec2::new(x, y));
            assert!(
                right.x <= 1.0 + 1e-12 && 1.0 - right.x < bound,
                "y {y}: {right:?}"
            );
            assert_eq!(right.y, y, "b is untouched");
            let left = map.map(Vec2::new(-x, y));
            assert!(
                left.x >= -1.0 - 1e-12 && left.x + 1.0 < bound,
                "y {y}: {left:?}"
            );
        }
        // Continuous and increasing along every row, also between the base's rows and across
        // each strip's diagonal.
        for k in 0..400 {
            let y = -0.99 + 1.98 * k as f64 / 400.0;
            let xs: Vec<f64> = (0..=200)
                .map(|i| map.map(Vec2::new(-1.0 + i as f64 / 100.0, y)).x)
                .collect();
            assert!(xs.windows(2).all(|w| w[1] > w[0]), "row {y}");
            let below = map.map(Vec2::new(0.3, y - 1e-9)).x;
            assert!((map.map(Vec2::new(0.3, y)).x - below).abs() < 1e-6);
        }
        assert!(map.slopes().iter().all(|&s| s > 0.0));
        assert!(map.max_residual() < 1e-12);
        assert!(map.split_rows().is_empty());
    }

    #[test]
    fn torus_side_view_rows_are_reported() {
        // Seen from +z the torus's middle rows cross the hole: two intervals.
        let (torus, norm) = exact_from_z(&Primitive::Torus.mesh(48).unwrap());
        let t = RowTable::of_shapes(&torus, &norm, 128, Fit::Crossing);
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
