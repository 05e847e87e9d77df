//! The axis-restricted planar map `S(a, b) = (s_a(a, b), b)` (beyond the paper; its own proposed
//! fix in [VDM 2007, Sect. 6]).
//!
//! For orthogonal views V2 is an axis of V1's image plane: `a` is measured along it (V1's
//! `right`, [`crate::view::ViewPair`]) and `b` along the axis both image planes share. Vertices
//! move only along `a`, i.e. along V2's line of sight, so the silhouette seen from V2 is unchanged
//! by construction. The outlines are matched row by row (same normalised `b`): in row `k` the
//! base silhouette is enclosed by `[lo₁ₖ, hi₁ₖ]` ([`Fit::Enclosing`]) and the target covers
//! `[lo₂ₖ, hi₂ₖ]` (normalised `a`). Where a row of either silhouette has gaps (the bunny's ears,
//! the teapot's handle), the row map `s_a(·, b_k)` is piecewise linear: each base gap kept open
//! goes affinely onto a target gap, and between them the base's intervals share the target's
//! span in proportion to their widths (`row_knots`). A row of the base with more gaps than the
//! target's closes the narrowest ones (squeezed by [`SQUEEZE`]; no silhouette lies in a gap at its
//! row); a target row with more gaps than the base's keeps its widest ones open, which is what
//! covers least of the target's gaps (a continuous map of one interval is one interval, so the
//! others cannot be shown), and each run of the base between them goes onto the stretch of the
//! target's intervals there whose widths outweigh the gaps between them (near IoU 1, covering
//! an interval of width `w` across a gap `g` adds `w` to the intersection and `g` to the union).
//! Each piece is increasing in `a`, so no row folds.
//!
//! Between rows the map is affine on the triangles of each strip, which join the two rows'
//! breakpoints (knots) in order ([`AxisMap::map`]), so the mesh can be cut along these cells
//! ([`crate::cells`]) and the output is then the exact image of the base under an injective map
//! of space: it adds no self-intersections. (Interpolating the row maps instead, linear in `b`
//! but not affine, let the output's triangles cross where the base's outline is nearly level — a
//! row's interval jumps there and triangles spanning it were sheared past their neighbours — and
//! squeezing vertices outside the interpolated interval with a small slope did the same at the
//! rim.) The rows are cut from the exact silhouettes ([`crate::exact`]), not the raster, and
//! thinned where the outlines are straight and have no gaps ([`ROW_TOLERANCE`]). Rows where
//! either silhouette is not a single interval are reported.

use ffdkit_geom::Vec2;

use crate::cells::{Cells, Segment};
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
    /// The gaps `(left, right)` inside each row's interval, left to right: where the row's
    /// crossings of the outline leave the silhouette and enter it again (narrowed by
    /// [`GAP_MARGIN`] with [`Fit::Enclosing`]).
    pub gaps: Vec<Vec<(f64, f64)>>,
    /// Normalised `b` of the rows covered by more than one interval.
    pub split_rows: Vec<f64>,
}

/// The outline's edges of `shapes`, normalised by `norm`, each from its lower end.
fn edges(shapes: &Shapes, norm: &Normalisation) -> Vec<(Vec2, Vec2)> {
    shapes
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
        .collect()
}

/// Where a row crosses the outline: how often, its first and last crossings (infinite when
/// none), and the gaps between them, each from where the row leaves the silhouette to where it
/// enters it again (the widest [`MAX_ROW_GAPS`], left to right; none with an odd count, from a
/// degenerate outline).
#[derive(Debug, Clone, PartialEq)]
struct Row {
    count: usize,
    lo: f64,
    hi: f64,
    gaps: Vec<(f64, f64)>,
}

/// Most gaps of a row that its map carries, the widest: bounds the knots of a row, and so the
/// segments its strips are cut along, on a silhouette like a comb's.
pub const MAX_ROW_GAPS: usize = 64;

/// The crossings of the outline `edges` with the lines `b = heights[k]` (`heights` increasing),
/// row by row ([`Row`]): an edge crosses the heights in `[lower end, upper end)`, so each closed
/// loop crosses a line an even number of times. A sweep over the edges sorted by their lower
/// ends, so that memory stays `O(edges + rows · MAX_ROW_GAPS)` however many crossings there are.
fn crossings(edges: &[(Vec2, Vec2)], heights: &[f64]) -> Vec<Row> {
    let mut order: Vec<usize> = (0..edges.len())
        .filter(|&e| edges[e].0.y < edges[e].1.y)
        .collect();
    order.sort_by(|&i, &j| edges[i].0.y.total_cmp(&edges[j].0.y));
    let (mut next, mut active, mut xs) = (0, Vec::new(), Vec::new());
    heights
        .iter()
        .map(|&y| {
            while next < order.len() && edges[order[next]].0.y <= y {
                active.push(order[next]);
                next += 1;
            }
            active.retain(|&e| edges[e].1.y > y);
            xs.clear();
            xs.extend(active.iter().map(|&e| {
                let (a, b) = edges[e];
                a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x)
            }));
            xs.sort_by(f64::total_cmp);
            let mut gaps: Vec<(f64, f64)> = if xs.len() >= 4 && xs.len().is_multiple_of(2) {
                xs[1..xs.len() - 1]
                    .chunks_exact(2)
                    .map(|g| (g[0], g[1]))
                    .collect()
            } else {
                Vec::new()
            };
            if gaps.len() > MAX_ROW_GAPS {
                gaps.sort_by(|g, h| (h.1 - h.0).total_cmp(&(g.1 - g.0)));
                gaps.truncate(MAX_ROW_GAPS);
                gaps.sort_by(|g, h| g.0.total_cmp(&h.0));
            }
            Row {
                count: xs.len(),
                lo: xs.first().copied().unwrap_or(f64::INFINITY),
                hi: xs.last().copied().unwrap_or(f64::NEG_INFINITY),
                gaps,
            }
        })
        .collect()
}

/// The gaps of `row`, each narrowed by `margin` at both ends, strictly inside `(lo, hi)` and
/// wider than [`MIN_GAP`] (crossings of parts that touch leave no gap).
fn gaps_of(row: &Row, (lo, hi): (f64, f64), margin: f64) -> Vec<(f64, f64)> {
    let mut gaps = Vec::new();
    let mut last = lo;
    for &(g0, g1) in &row.gaps {
        let (g0, g1) = (g0 + margin, g1 - margin);
        if g0 > last + MIN_GAP && g1 > g0 + MIN_GAP && g1 < hi - MIN_GAP {
            gaps.push((g0, g1));
            last = g1;
        }
    }
    gaps
}

/// Narrowest gap (and nearest crossings) taken as a gap, in normalised units.
pub const MIN_GAP: f64 = 1e-9;

/// How far inside its crossings a base gap's knots lie, in normalised units: a thousand times
/// the exact silhouette's rounding (`i_overlay`'s grid, ~10⁻¹⁰), so that no point of the mesh
/// lies in a squeezed gap at its row, where a face's corner rounded across the knot would be
/// moved [`SQUEEZE`] times less than its neighbours' and its face sheared across them.
pub const GAP_MARGIN: f64 = 1e-7;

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
        let edges = edges(shapes, norm);
        let (ylo, yhi) = edges
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| {
                (lo.min(e.0.y), hi.max(e.1.y))
            });
        let step = (yhi - ylo) / rows as f64;
        let centre = |k: usize| ylo + (k as f64 + 0.5) * step;
        let centres: Vec<f64> = (0..rows).map(centre).collect();
        let xs = crossings(&edges, &centres);
        let mut lo: Vec<f64> = xs.iter().map(|r| r.lo).collect();
        let mut hi: Vec<f64> = xs.iter().map(|r| r.hi).collect();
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
            for k in (0..rows).filter(|&k| xs[k].count < 2) {
                lo[k] = strip_lo[k].min(strip_lo[k + 1]);
                hi[k] = strip_hi[k].max(strip_hi[k + 1]);
            }
        }
        let mut table = RowTable {
            b: Vec::new(),
            lo: Vec::new(),
            hi: Vec::new(),
            gaps: Vec::new(),
            split_rows: Vec::new(),
        };
        let keep = |k: usize| match fit {
            Fit::Crossing => xs[k].count >= 2 && hi[k] > lo[k],
            Fit::Enclosing => hi[k] > lo[k],
        };
        for k in (0..rows).filter(|&k| keep(k)) {
            table.b.push(centre(k));
            table.lo.push(lo[k]);
            table.hi.push(hi[k]);
            let margin = if fit == Fit::Enclosing {
                GAP_MARGIN
            } else {
                0.0
            };
            table.gaps.push(gaps_of(&xs[k], (lo[k], hi[k]), margin));
            if xs[k].count > 2 {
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

/// How much narrower than its own width a closed gap of the base is mapped, relative to the
/// intervals around it (`row_knots`): small enough that the hole it leaves is far below a pixel,
/// large enough that the map stays well inside floating point's range of slopes.
pub const SQUEEZE: f64 = 1e-3;

/// The knots `(a, s_a(a))` of one row's map, increasing in both: the base row `[lo, hi]` with
/// `gaps` onto the target row `[lo2, hi2]` with `target_gaps` (module documentation). With `m`
/// = min(#gaps, #target gaps), the `m` widest gaps of the side that has more are kept open and
/// matched in order with all of the other side's; a matched base gap `(g₀, g₁)` goes onto its
/// target gap `(h₀, h₁)`, `s_a(g₀) = h₀`, `s_a(g₁) = h₁`. Between two matched gaps (or a row
/// end) a run of the base `[u, v]` goes onto the target's `[u₂, v₂]`: the stretch of the target
/// intervals between them that maximises their widths less the gaps' widths within it (where
/// there the target has gaps not kept open; each matched gap then widens onto the intervals
/// left out beside it), with slope
/// `σ = (v₂ − u₂) / (Σ intervals' widths + SQUEEZE · Σ closed gaps' widths)` on its intervals
/// and `SQUEEZE · σ` across its closed gaps; `σ > 0` because every run of the target has width.
fn row_knots(
    (lo, hi, gaps): (f64, f64, &[(f64, f64)]),
    (lo2, hi2, target_gaps): (f64, f64, &[(f64, f64)]),
) -> Vec<(f64, f64)> {
    let widest = |g: &[(f64, f64)], m: usize| {
        let mut order: Vec<usize> = (0..g.len()).collect();
        order.sort_by(|&i, &j| {
            (g[j].1 - g[j].0)
                .total_cmp(&(g[i].1 - g[i].0))
                .then(i.cmp(&j))
        });
        order.truncate(m);
        order.sort_unstable();
        order
    };
    let m = gaps.len().min(target_gaps.len());
    let (open, onto): (Vec<usize>, Vec<usize>) = if gaps.len() <= target_gaps.len() {
        ((0..m).collect(), widest(target_gaps, m))
    } else {
        (widest(gaps, m), (0..m).collect())
    };
    let mut knots = vec![(lo, lo2)];
    // Run r: from the end of open gap r − 1 (or the row's start) to the start of open gap r (or
    // the row's end), with the closed gaps inside it.
    for r in 0..=m {
        let (u, mut u2) = *knots.last().expect("starts with the row's left end");
        let (v, mut v2) = if r < m {
            (gaps[open[r]].0, target_gaps[onto[r]].0)
        } else {
            (hi, hi2)
        };
        // The target's gaps not kept open within the run: its run covers only the stretch of
        // target intervals whose widths outweigh the gaps between them.
        let inside: Vec<(f64, f64)> = target_gaps
            .iter()
            .copied()
            .filter(|g| g.0 > u2 && g.1 < v2)
            .collect();
        if !inside.is_empty() {
            let ends: Vec<f64> = std::iter::once(u2)
                .chain(inside.iter().flat_map(|g| [g.0, g.1]))
                .chain(std::iter::once(v2))
                .collect();
            let k = inside.len() + 1;
            let (mut best, mut span) = (f64::NEG_INFINITY, (0, k - 1));
            for i in 0..k {
                for j in i..k {
                    let covered: f64 = (i..=j).map(|t| ends[2 * t + 1] - ends[2 * t]).sum();
                    let skipped: f64 = (i..j).map(|t| inside[t].1 - inside[t].0).sum();
                    if covered - skipped > best {
                        (best, span) = (covered - skipped, (i, j));
                    }
                }
            }
            (u2, v2) = (ends[2 * span.0], ends[2 * span.1 + 1]);
            knots.last_mut().expect("starts with the row's left end").1 = u2;
        }
        let first = if r == 0 { 0 } else { open[r - 1] + 1 };
        let last = if r < m { open[r] } else { gaps.len() };
        let closed = &gaps[first..last];
        let shut: f64 = closed.iter().map(|g| g.1 - g.0).sum();
        let sigma = (v2 - u2) / ((v - u) - shut + SQUEEZE * shut);
        let mut x = u2;
        let mut at = u;
        for g in closed {
            x += sigma * (g.0 - at);
            knots.push((g.0, x));
            x += SQUEEZE * sigma * (g.1 - g.0);
            knots.push((g.1, x));
            at = g.1;
        }
        knots.push((v, v2));
        if r < m {
            knots.push((gaps[open[r]].1, target_gaps[onto[r]].1));
        }
    }
    knots
}

/// The zipper triangulation of a strip between rows whose knots' `a` are `lower` and `upper`
/// (each increasing): the segments `(i, j)` joining lower knot `i` to upper knot `j`, from
/// `(0, 0)` to the two last knots, each step advancing the side whose next knot lies further
/// left relative to its row's extent. Consecutive segments bound one triangle; segments do not
/// cross.
pub(crate) fn zipper(lower: &[f64], upper: &[f64]) -> Vec<(usize, usize)> {
    let rel = |v: &[f64], i: usize| (v[i] - v[0]) / (v[v.len() - 1] - v[0]);
    let (mut i, mut j) = (0, 0);
    let mut segments = vec![(0, 0)];
    while i + 1 < lower.len() || j + 1 < upper.len() {
        if j + 1 == upper.len() || (i + 1 < lower.len() && rel(lower, i + 1) < rel(upper, j + 1)) {
            i += 1;
        } else {
            j += 1;
        }
        segments.push((i, j));
    }
    segments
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
    /// Each base row's map: its knots `(a, s_a(a))` in normalised units (`row_knots`), the
    /// first and last at the row's ends.
    pub knots: Vec<Vec<(f64, f64)>>,
    /// Each strip's triangulation (`zipper`), between rows `k` and `k + 1`.
    strips: Vec<Vec<(usize, usize)>>,
}

impl AxisMap {
    /// The map taking the rows of the exact silhouette `base` (normalised by `base_norm`) onto
    /// those of `target` (normalised by `target_norm`), `rows` rows each, the target denormalised
    /// into `out`. The base's rows are thinned (`thinned`, tolerance `tol` = [`ROW_TOLERANCE`]
    /// row spacings) and the kept ones widened by `tol` on both sides: a dropped row's ends lay
    /// within `tol` of the chords, so the kept rows still enclose the silhouette. Each kept row's
    /// map matches its gaps with the target's gaps at the same height (`row_knots`); the first
    /// and last rows, beyond which their maps hold, are affine.
    pub fn new(
        (base, base_norm): (&Shapes, Normalisation),
        (target, target_norm): (&Shapes, Normalisation),
        out: Normalisation,
        rows: usize,
    ) -> Self {
        let mut base = RowTable::of_shapes(base, &base_norm, rows, Fit::Enclosing);
        let target_table = RowTable::of_shapes(target, &target_norm, rows, Fit::Crossing);
        let onto: Vec<(f64, f64)> = base.b.iter().map(|&b| target_table.interval(b)).collect();
        let target_xs = crossings(&edges(target, &target_norm), &base.b);
        let tol = ROW_TOLERANCE / rows as f64;
        let n = base.b.len();
        let target_gaps: Vec<Vec<(f64, f64)>> = (0..n)
            .map(|k| match k {
                0 => Vec::new(),
                k if k + 1 == n => Vec::new(),
                k => gaps_of(&target_xs[k], onto[k], 0.0),
            })
            .collect();
        if let Some(g) = base.gaps.first_mut() {
            g.clear();
        }
        if let Some(g) = base.gaps.last_mut() {
            g.clear();
        }
        let all: Vec<Vec<(f64, f64)>> = (0..n)
            .map(|k| {
                row_knots(
                    (base.lo[k], base.hi[k], &base.gaps[k]),
                    (onto[k].0, onto[k].1, &target_gaps[k]),
                )
            })
            .collect();
        let kept = thinned(&base.b, &all, tol);
        let pick = |v: &[f64]| kept.iter().map(|&k| v[k]).collect();
        base.b = pick(&base.b);
        base.lo = pick(&base.lo).into_iter().map(|v: f64| v - tol).collect();
        base.hi = pick(&base.hi).into_iter().map(|v: f64| v + tol).collect();
        base.gaps = kept
            .iter()
            .map(|&k| std::mem::take(&mut base.gaps[k]))
            .collect();
        let onto: Vec<(f64, f64)> = kept.iter().map(|&k| onto[k]).collect();
        // The kept rows' ends widened by `tol`, their images kept.
        let knots: Vec<Vec<(f64, f64)>> = kept
            .iter()
            .map(|&k| {
                let mut row = all[k].clone();
                let last = row.len() - 1;
                row[0].0 -= tol;
                row[last].0 += tol;
                row
            })
            .collect();
        let along = |k: usize| knots[k].iter().map(|q| q.0).collect::<Vec<f64>>();
        let strips = (1..knots.len())
            .map(|k| zipper(&along(k - 1), &along(k)))
            .collect();
        AxisMap {
            base,
            target: target_table,
            base_norm,
            out,
            onto,
            knots,
            strips,
        }
    }

    /// `s_a` in normalised units at the normalised point `q` on row `k`, beyond the rows
    /// included: the row's knots interpolated, the end pieces extended.
    fn on_row(&self, k: usize, a: f64) -> f64 {
        let knots = &self.knots[k];
        let i = knots
            .partition_point(|q| q.0 <= a)
            .clamp(1, knots.len() - 1);
        let ((a0, x0), (a1, x1)) = (knots[i - 1], knots[i]);
        x0 + (a - a0) * (x1 - x0) / (a1 - a0)
    }

    /// `(s_a(a, b), b)`: only `a` changes, piecewise affinely. On each row `k` the map is the
    /// row's knots interpolated (`row_knots`, increasing); beyond the first and last rows that
    /// row's (affine) map holds. The strip between rows `k` and `k + 1` is cut into triangles by
    /// the segments joining their knots (`zipper`); on each triangle, with two corners on one row
    /// and one on the other, `s_a` is the affine function through its corners' images, extended
    /// beyond the strip's first and last segments:
    ///
    /// ```text
    /// s_a(q) = Σᵢ λᵢ(q) xᵢ      (λ the barycentric coordinates of q in the triangle)
    /// ```
    ///
    /// Continuous, and increasing in `a` on every triangle: its slope is that of the row piece
    /// between its two corners on one row, `b` unchanged, so the map of space
    /// `(a, b, w) ↦ (s_a(a, b), b, w)` is injective. Every point of the base's silhouette lies in
    /// its row's (enclosing, [`Fit::Enclosing`]) interval, so no vertex is extrapolated and each
    /// lands within the target's extent; [`AxisMap::cells`] are where the map is affine.
    pub fn map(&self, p: Vec2) -> Vec2 {
        let q = self.base_norm.apply(p);
        let b = &self.base.b;
        let k = b.partition_point(|&y| y <= q.y);
        let x = if k == 0 || k == b.len() {
            self.on_row(k.min(b.len() - 1), q.x)
        } else {
            let (lower, upper) = (&self.knots[k - 1], &self.knots[k]);
            let at = |(i, j): (usize, usize)| {
                (Vec2::new(lower[i].0, b[k - 1]), Vec2::new(upper[j].0, b[k]))
            };
            let segments = &self.strips[k - 1];
            let right_of = |s: (usize, usize)| {
                let (p0, p1) = at(s);
                let d = p1 - p0;
                d.x * (q.y - p0.y) - d.y * (q.x - p0.x) <= 0.0
            };
            let c = segments.partition_point(|&s| right_of(s));
            let t = c.clamp(1, segments.len() - 1) - 1;
            let ((i0, j0), (i1, j1)) = (segments[t], segments[t + 1]);
            // The triangle's corners: both ends of segment t and the knot segment t + 1 adds.
            let corners = [
                (Vec2::new(lower[i0].0, b[k - 1]), lower[i0].1),
                (Vec2::new(upper[j0].0, b[k]), upper[j0].1),
                if i1 > i0 {
                    (Vec2::new(lower[i1].0, b[k - 1]), lower[i1].1)
                } else {
                    (Vec2::new(upper[j1].0, b[k]), upper[j1].1)
                },
            ];
            affine_through(corners, q)
        };
        Vec2::new(self.out.lo.x + x * self.out.size.x, p.y)
    }

    /// The cells where [`AxisMap::map`] is affine, in V1's image plane: the base rows' lines and
    /// each strip's inner segments (its first and last bound the triangles extended beyond
    /// them, [`crate::cells`]).
    pub fn cells(&self) -> Cells {
        let at = |a: f64, b: f64| self.base_norm.invert(Vec2::new(a, b));
        let b = &self.base.b;
        // Knot ids: row k's knots numbered after those of the rows below.
        let mut first = vec![0usize; self.knots.len() + 1];
        for (k, row) in self.knots.iter().enumerate() {
            first[k + 1] = first[k] + row.len();
        }
        Cells {
            rows: b.iter().map(|&y| at(0.0, y).y).collect(),
            strips: self
                .strips
                .iter()
                .enumerate()
                .map(|(k, segments)| {
                    segments[1..segments.len() - 1]
                        .iter()
                        .map(|&(i, j)| Segment {
                            from: at(self.knots[k][i].0, b[k]),
                            to: at(self.knots[k + 1][j].0, b[k + 1]),
                            knots: (first[k] + i, first[k + 1] + j),
                        })
                        .collect()
                })
                .collect(),
        }
    }

    /// `∂s_a/∂a` at each base row, its least over the row's pieces: the Jacobian determinant of
    /// `S` there (positive: no fold; every triangle's slope is one of its rows' pieces').
    pub fn slopes(&self) -> Vec<f64> {
        let scale = self.out.size.x / self.base_norm.size.x;
        self.knots
            .iter()
            .map(|row| {
                row.windows(2)
                    .map(|w| scale * (w[1].1 - w[0].1) / (w[1].0 - w[0].0))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    /// `max ‖S(knot) − its image‖` over every base row's knots (its ends among them), in
    /// normalised units: how well the rows land on the target's ends and gaps.
    pub fn max_residual(&self) -> f64 {
        let mut worst = 0.0f64;
        for (k, row) in self.knots.iter().enumerate() {
            for &(a, want) in row {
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

/// The affine function through `corners` (`(point, value)`, a non-degenerate triangle) at `q`.
fn affine_through(corners: [(Vec2, f64); 3], q: Vec2) -> f64 {
    let [(p0, x0), (p1, x1), (p2, x2)] = corners;
    let (e1, e2, d) = (p1 - p0, p2 - p0, q - p0);
    let det = e1.x * e2.y - e1.y * e2.x;
    let l1 = (d.x * e2.y - d.y * e2.x) / det;
    let l2 = (e1.x * d.y - e1.y * d.x) / det;
    x0 + l1 * (x1 - x0) + l2 * (x2 - x0)
}

/// How far a dropped row's ends may lie from the chords through the kept rows, in row spacings
/// (`thinned`): half a pixel at the default `--resolution`, where the rows are a pixel apart.
pub const ROW_TOLERANCE: f64 = 0.5;

/// The rows (at heights `b`, with their maps' knots `knots`) that are kept when a row is dropped
/// wherever each of its knots, `a` and image alike, lies within `tol` of the chord through the
/// same knot of the kept rows around it; rows with a different number of knots are not dropped
/// between each other, so a strip's triangles join two rows' gaps only where the gaps' course
/// between them is straight. Greedy from the bottom: each kept row is followed by the farthest
/// row that the chords from it reach; the first and last rows are kept. Fewer rows are fewer
/// cells to cut the mesh along ([`crate::cells`]).
fn thinned(b: &[f64], knots: &[Vec<(f64, f64)>], tol: f64) -> Vec<usize> {
    let n = b.len();
    let fits = |i: usize, e: usize| {
        (i..=e).all(|k| knots[k].len() == knots[i].len())
            && (i + 1..e).all(|k| {
                let t = (b[k] - b[i]) / (b[e] - b[i]);
                knots[k]
                    .iter()
                    .zip(&knots[i])
                    .zip(&knots[e])
                    .all(|((q, p), r)| {
                        (q.0 - (p.0 + t * (r.0 - p.0))).abs() <= tol
                            && (q.1 - (p.1 + t * (r.1 - p.1))).abs() <= tol
                    })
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

    /// The axis map of `rows` rows from `base` onto `target`, into the output box of both.
    fn map_onto(
        (base, nb): (&Shapes, Normalisation),
        (target, nt): (&Shapes, Normalisation),
        rows: usize,
    ) -> AxisMap {
        let box_of = |n: &Normalisation| (n.lo, n.lo + n.size);
        let out = output_box(box_of(&nb), box_of(&nt));
        AxisMap::new((base, nb), (target, nt), out, rows)
    }

    /// Where the outline of `shapes` crosses the height `y` (unnormalised).
    fn crossings_at(shapes: &Shapes, y: f64) -> Row {
        let unit = Normalisation::of_box(Vec2::zeros(), Vec2::new(1.0, 1.0));
        crossings(&edges(shapes, &unit), &[y]).remove(0)
    }

    #[test]
    fn disc_rows_map_onto_square_rows() {
        let (disc, nd) = exact_from_z(&Primitive::Cylinder.mesh(96).unwrap());
        let (square, ns) = exact_from_z(&Primitive::Cube.mesh(4).unwrap());
        let map = map_onto((&disc, nd), (&square, ns), 1024);
        // A point on the disc's rim (the 96-gon) at height b goes to the square's side, x = ±1,
        // from inside: the disc's rows enclose it, by at most the outline's change over two row
        // spacings (rows 2/1024 apart) plus the widening, and the polygon's sagitta, all
        // stretched by the row's slope 1/w.
        let rim = |y: f64| crossings_at(&disc, y).hi;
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
        // each strip's segments.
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
    fn row_maps_carry_gaps_onto_gaps_and_close_the_rest() {
        let close = |got: &[(f64, f64)], want: &[(f64, f64)]| {
            got.len() == want.len()
                && got
                    .iter()
                    .zip(want)
                    .all(|(g, w)| (g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12)
        };
        // As many gaps on both sides: each onto its own, the intervals affinely between them.
        let k = row_knots((0.0, 1.0, &[(0.4, 0.5)]), (0.0, 2.0, &[(1.0, 1.5)]));
        assert!(
            close(&k, &[(0.0, 0.0), (0.4, 1.0), (0.5, 1.5), (1.0, 2.0)]),
            "{k:?}"
        );
        // More target gaps: the widest is kept open.
        let k = row_knots(
            (0.0, 1.0, &[(0.4, 0.5)]),
            (0.0, 2.0, &[(0.5, 0.6), (1.2, 1.5)]),
        );
        assert!(
            close(&k, &[(0.0, 0.0), (0.4, 1.2), (0.5, 1.5), (1.0, 2.0)]),
            "{k:?}"
        );
        // More target gaps, one not kept open and wider than the interval beyond it: the
        // base's run goes onto the interval before it alone, not across the gap.
        let k = row_knots((0.0, 1.0, &[]), (0.0, 2.0, &[(0.6, 1.7)]));
        assert!(close(&k, &[(0.0, 0.0), (1.0, 0.6)]), "{k:?}");
        // Narrower than the interval beyond it: across (the run's whole span).
        let k = row_knots((0.0, 1.0, &[]), (0.0, 2.0, &[(0.6, 0.8)]));
        assert!(close(&k, &[(0.0, 0.0), (1.0, 2.0)]), "{k:?}");
        // More base gaps: all closed onto a gap-free target, squeezed SQUEEZE times, the
        // intervals sharing the target in proportion to their widths.
        let k = row_knots((0.0, 1.0, &[(0.2, 0.3), (0.6, 0.7)]), (0.0, 2.0, &[]));
        let sigma = 2.0 / (0.8 + SQUEEZE * 0.2);
        let (g1, g2) = (0.2 * sigma, 0.1 * SQUEEZE * sigma);
        let want = [
            (0.0, 0.0),
            (0.2, g1),
            (0.3, g1 + g2),
            (0.6, 0.5 * sigma + g2),
            (0.7, 0.5 * sigma + 2.0 * g2),
            (1.0, 2.0),
        ];
        assert!(close(&k, &want), "{k:?}");
        // Two base gaps, one target gap: the wider base gap is the one kept open.
        let k = row_knots(
            (0.0, 1.0, &[(0.2, 0.25), (0.6, 0.8)]),
            (0.0, 1.0, &[(0.5, 0.7)]),
        );
        assert_eq!(k.len(), 6);
        assert!(close(&k[3..5], &[(0.6, 0.5), (0.8, 0.7)]), "{k:?}");
        assert!(k.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1));
    }

    #[test]
    fn zipper_joins_every_knot_without_crossing() {
        let (lower, upper) = ([0.0, 0.1, 0.5, 0.55, 1.0], [-0.2, 0.9, 1.2]);
        let z = zipper(&lower, &upper);
        assert_eq!(z.first(), Some(&(0, 0)));
        assert_eq!(z.last(), Some(&(4, 2)));
        assert_eq!(z.len(), lower.len() + upper.len() - 1);
        // One knot further at each step (so consecutive segments bound a triangle and no two
        // cross), the side whose next knot lies further left relative to its row: the lower
        // row's up to 0.55 before the upper row's at (0.9 + 0.2) / 1.4 = 0.79.
        assert!(
            z.windows(2)
                .all(|w| (w[1].0 - w[0].0) + (w[1].1 - w[0].1) == 1)
        );
        assert_eq!(z, [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (4, 2)]);
    }

    /// A square of side 2 with a square hole of side `h` in the middle, as exact shapes.
    fn frame(h: f64) -> Shapes {
        let sq = |r: f64| vec![[-r, -r], [r, -r], [r, r], [-r, r]];
        let mut hole = sq(0.5 * h);
        hole.reverse();
        vec![vec![sq(1.0), hole]]
    }

    #[test]
    fn a_ring_onto_a_frame_carries_the_hole_onto_the_hole() {
        // The torus from +z (an annulus, the hole |r| < 0.4 of its 1.0 radius, a 48-gon) onto a
        // square frame whose hole is a square of side 1: rows through both holes are mapped gap
        // onto gap, so the ring's inner rim lands on the frame's hole, not inside its material.
        let (ring, nr) = exact_from_z(&Primitive::Torus.mesh(48).unwrap());
        let target = frame(1.0);
        let nt = Normalisation::of_box(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
        let map = map_onto((&ring, nr), (&target, nt), 512);
        assert!(map.max_residual() < 1e-12, "{}", map.max_residual());
        assert!(map.slopes().iter().all(|&s| s > 0.0));
        assert!(
            map.knots.iter().any(|k| k.len() == 4),
            "rows with the holes' gaps"
        );
        // The right end of the ring's hole at height y: its one gap's.
        let inner = |y: f64| {
            let row = crossings_at(&ring, y);
            assert_eq!((row.count, row.gaps.len()), (4, 1), "y {y}");
            row.gaps[0].1
        };
        let out = |p: Vec2| map.map(p).x;
        for k in 0..9 {
            // Heights well inside both holes (the frame's spans |y| < 0.5 of its normalised
            // box, the ring's |y| < 0.4 of its radius 1.4).
            let y = -0.12 + 0.03 * k as f64;
            let x = inner(y);
            // The hole's right rim (exact at the rows, within the chord between rows) onto the
            // frame's hole's right side, x = 0.5 of the output box, the hole itself inside.
            let (lo, size) = (map.out.lo.x, map.out.size.x);
            let rim = (out(Vec2::new(x, y)) - lo) / size;
            assert!((rim - 0.75).abs() < 2e-3, "y {y}: rim at {rim}");
            let centre = (out(Vec2::new(0.0, y)) - lo) / size;
            assert!(
                centre > 0.25 && centre < 0.75,
                "y {y}: hole centre at {centre}"
            );
            let material = (out(Vec2::new(x + 0.05, y)) - lo) / size;
            assert!(material > 0.75, "y {y}: {material}");
        }
        // Continuous and increasing along every row, between rows and across every segment.
        for k in 0..300 {
            let y = -1.35 + 2.7 * k as f64 / 300.0;
            let xs: Vec<f64> = (0..=400)
                .map(|i| out(Vec2::new(-1.5 + i as f64 / 133.0, y)))
                .collect();
            assert!(xs.windows(2).all(|w| w[1] > w[0]), "row {y}");
            for i in 0..=40 {
                let p = Vec2::new(-1.5 + 3.0 * i as f64 / 40.0, y);
                let step = out(p + Vec2::new(0.0, 1e-9)) - out(p);
                assert!(step.abs() < 1e-5, "at {p:?}: {step}");
            }
        }
    }

    #[test]
    fn a_combs_rows_keep_their_widest_gaps() {
        // 200 teeth on a bar, the gap after tooth i as wide as (i mod 7) + 1 units: a row through
        // the teeth crosses the outline 400 times; its map carries the 64 widest gaps, in order.
        let (mut x, mut outline) = (0.0, vec![[0.0, 0.0]]);
        let mut widths = Vec::new();
        for i in 0..200 {
            outline.extend([[x, 1.0], [x, 2.0], [x + 1.0, 2.0], [x + 1.0, 1.0]]);
            let w = if i < 199 { (i % 7) as f64 + 1.0 } else { 0.0 };
            widths.push(w);
            x += 1.0 + w;
        }
        outline.push([x, 0.0]);
        // Counter-clockwise: along the bottom, then back over the teeth.
        outline.reverse();
        let comb: Shapes = vec![vec![outline]];
        let row = crossings_at(&comb, 1.5);
        assert_eq!(row.count, 400);
        assert_eq!(row.gaps.len(), MAX_ROW_GAPS);
        assert!(
            row.gaps.windows(2).all(|w| w[0].1 < w[1].0),
            "left to right"
        );
        // 199 gaps of widths 1..7 (28 or 29 of each): the 64 widest are the 7s (28), the 6s
        // (28) and 8 of the 5s.
        let count = |w: f64| {
            row.gaps
                .iter()
                .filter(|g| (g.1 - g.0 - w).abs() < 1e-9)
                .count()
        };
        assert_eq!((count(7.0), count(6.0), count(5.0)), (28, 28, 8));
        // Below the teeth the bar is one interval.
        let bar = crossings_at(&comb, 0.5);
        assert_eq!((bar.count, bar.gaps.len()), (2, 0));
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
