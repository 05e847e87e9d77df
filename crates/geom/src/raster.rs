//! Triangle rasterisation on a pixel grid: coverage masks and a depth buffer.
//!
//! One rasteriser serves both the silhouette extraction (coverage only) and renderers (nearest
//! triangle per pixel through a depth test). Coordinates are *pixel coordinates*: pixel `(i, j)`
//! is the unit square `[i, i + 1] × [j, j + 1]`, its centre `(i + ½, j + ½)`, and `j` grows with
//! `y` (row 0 is the bottom row; image writers flip it). A pixel is inside a triangle when its
//! centre is, edges included, so two triangles sharing an edge leave no gap between them.

use crate::{Vec2, Vec3};

/// A binary image: `data[j * width + i]` is pixel `(i, j)`, row 0 at the bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
    /// `width * height` flags, row-major from the bottom row.
    pub data: Vec<bool>,
}

impl Mask {
    /// An all-`false` mask.
    pub fn new(width: usize, height: usize) -> Self {
        Mask {
            width,
            height,
            data: vec![false; width * height],
        }
    }

    /// Pixel `(i, j)`; `false` outside the grid (so callers can read one pixel past the border).
    pub fn get(&self, i: isize, j: isize) -> bool {
        if i < 0 || j < 0 || i as usize >= self.width || j as usize >= self.height {
            return false;
        }
        self.data[j as usize * self.width + i as usize]
    }

    /// Number of set pixels.
    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }

    /// Sets every pixel whose centre lies in triangle `tri` (pixel coordinates, either winding).
    pub fn fill_triangle(&mut self, tri: [Vec2; 3]) {
        let width = self.width;
        let data = &mut self.data;
        for_each_pixel(tri, self.width, self.height, |i, j, _| {
            data[j * width + i] = true
        });
    }

    /// The coverage of all `triangles` (pixel coordinates) on a `width × height` grid.
    pub fn of_triangles(
        width: usize,
        height: usize,
        triangles: impl IntoIterator<Item = [Vec2; 3]>,
    ) -> Self {
        let mut mask = Mask::new(width, height);
        for tri in triangles {
            mask.fill_triangle(tri);
        }
        mask
    }

    /// Intersection-over-union `|A ∩ B| / |A ∪ B|` of two masks of the same size (1 when both are
    /// empty). Panics if the sizes differ (a programmer error).
    pub fn iou(&self, other: &Mask) -> f64 {
        assert_eq!(
            (self.width, self.height),
            (other.width, other.height),
            "masks of different sizes"
        );
        let (mut inter, mut union) = (0usize, 0usize);
        for (&a, &b) in self.data.iter().zip(&other.data) {
            inter += usize::from(a && b);
            union += usize::from(a || b);
        }
        if union == 0 {
            1.0
        } else {
            inter as f64 / union as f64
        }
    }
}

/// A depth buffer that keeps, per pixel, the nearest triangle drawn so far: smaller depth is
/// nearer. A renderer draws every triangle with its id, then shades each pixel from `id` (flat
/// shading) or from the stored barycentric coordinates (interpolated attributes).
#[derive(Debug, Clone, PartialEq)]
pub struct DepthBuffer {
    /// Number of columns.
    pub width: usize,
    /// Number of rows.
    pub height: usize,
    /// Depth of the nearest surface per pixel, `f64::INFINITY` where nothing was drawn.
    pub depth: Vec<f64>,
    /// Id of the nearest triangle per pixel, [`DepthBuffer::EMPTY`] where nothing was drawn.
    pub id: Vec<u32>,
    /// Barycentric coordinates of the pixel centre in the nearest triangle.
    pub bary: Vec<[f64; 3]>,
}

impl DepthBuffer {
    /// The id stored where no triangle covers the pixel.
    pub const EMPTY: u32 = u32::MAX;

    /// An empty buffer.
    pub fn new(width: usize, height: usize) -> Self {
        let n = width * height;
        DepthBuffer {
            width,
            height,
            depth: vec![f64::INFINITY; n],
            id: vec![Self::EMPTY; n],
            bary: vec![[0.0; 3]; n],
        }
    }

    /// Draws triangle `tri` (x, y in pixel coordinates, z = depth) with id `id`: every covered
    /// pixel whose interpolated depth `z = Σ λ_k z_k` is smaller than the stored one takes it.
    /// Ties keep the triangle drawn first, so the result does not depend on floating noise order.
    pub fn draw_triangle(&mut self, tri: [Vec3; 3], id: u32) {
        let flat = tri.map(|p| Vec2::new(p.x, p.y));
        let width = self.width;
        for_each_pixel(flat, self.width, self.height, |i, j, l| {
            let z = l[0] * tri[0].z + l[1] * tri[1].z + l[2] * tri[2].z;
            let k = j * width + i;
            if z < self.depth[k] {
                self.depth[k] = z;
                self.id[k] = id;
                self.bary[k] = l;
            }
        });
    }

    /// The coverage of everything drawn.
    pub fn coverage(&self) -> Mask {
        Mask {
            width: self.width,
            height: self.height,
            data: self.id.iter().map(|&t| t != Self::EMPTY).collect(),
        }
    }
}

/// Calls `visit(i, j, λ)` for every pixel `(i, j)` of a `width × height` grid whose centre lies in
/// the triangle `tri` (pixel coordinates, either winding, edges included), with `λ` the centre's
/// barycentric coordinates (`Σ λ = 1`, `λ_k` weighting corner `k`). Degenerate (zero-area) and
/// non-finite triangles cover nothing.
///
/// Edge functions `e_k(p) = (b − a) × (p − a)` for each edge `a → b`, evaluated incrementally
/// along each row of the triangle's bounding box.
pub fn for_each_pixel(
    tri: [Vec2; 3],
    width: usize,
    height: usize,
    mut visit: impl FnMut(usize, usize, [f64; 3]),
) {
    let [a, b, c] = tri;
    let area2 = (b - a).perp(&(c - a));
    if !area2.is_finite() || area2 == 0.0 || width == 0 || height == 0 {
        return;
    }
    let lo = a.inf(&b).inf(&c);
    let hi = a.sup(&b).sup(&c);
    // Pixel (i, j) has centre (i + 0.5, j + 0.5): the candidates are the centres inside [lo, hi].
    let first = |v: f64| (v - 0.5).ceil().max(0.0);
    let last = |v: f64, n: usize| (v - 0.5).floor().min(n as f64 - 1.0);
    let (i0, i1) = (first(lo.x), last(hi.x, width));
    let (j0, j1) = (first(lo.y), last(hi.y, height));
    if i0 > i1 || j0 > j1 {
        return;
    }
    let inv = 1.0 / area2;
    // λ_0 ∝ e(b→c), λ_1 ∝ e(c→a), λ_2 ∝ e(a→b); each affine in the pixel centre.
    let edges = [(b, c), (c, a), (a, b)];
    for j in j0 as usize..=j1 as usize {
        let y = j as f64 + 0.5;
        for i in i0 as usize..=i1 as usize {
            let p = Vec2::new(i as f64 + 0.5, y);
            let l = edges.map(|(s, e)| (e - s).perp(&(p - s)) * inv);
            if l.iter().all(|&x| x >= 0.0) {
                visit(i, j, l);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn v(x: f64, y: f64) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn square_of_two_triangles_covers_every_pixel_once() {
        // The square [2, 12]² split along its diagonal: exactly 100 pixel centres, no gap.
        let (p, q, r, s) = (v(2.0, 2.0), v(12.0, 2.0), v(12.0, 12.0), v(2.0, 12.0));
        let mut hits = vec![0u32; 16 * 16];
        for tri in [[p, q, r], [p, r, s]] {
            for_each_pixel(tri, 16, 16, |i, j, _| hits[j * 16 + i] += 1);
        }
        let mask = Mask::of_triangles(16, 16, [[p, q, r], [p, s, r]]);
        assert_eq!(mask.count(), 100);
        for j in 0..16 {
            for i in 0..16 {
                let inside = (2..12).contains(&i) && (2..12).contains(&j);
                assert_eq!(mask.get(i as isize, j as isize), inside, "pixel ({i}, {j})");
                assert!(!inside || hits[j * 16 + i] >= 1);
            }
        }
    }

    #[test]
    fn disc_coverage_matches_area() {
        // A 256-gon of radius 40 as a fan: pixel count ≈ polygon area within the boundary band.
        let n = 256;
        let c = v(50.0, 50.0);
        let pt = |k: usize| {
            let t = std::f64::consts::TAU * k as f64 / n as f64;
            c + 40.0 * v(t.cos(), t.sin())
        };
        let mask = Mask::of_triangles(100, 100, (0..n).map(|k| [c, pt(k), pt(k + 1)]));
        let area = 0.5 * n as f64 * 40.0f64.powi(2) * (std::f64::consts::TAU / n as f64).sin();
        let perimeter = std::f64::consts::TAU * 40.0;
        assert!(
            (mask.count() as f64 - area).abs() < 0.1 * perimeter,
            "{} vs {area}",
            mask.count()
        );
    }

    #[test]
    fn barycentric_coordinates_reproduce_the_pixel_centre() {
        let tri = [v(1.3, 0.7), v(20.2, 4.1), v(6.6, 17.9)];
        let mut n = 0;
        for_each_pixel(tri, 32, 32, |i, j, l| {
            let p = l[0] * tri[0] + l[1] * tri[1] + l[2] * tri[2];
            assert!((p - v(i as f64 + 0.5, j as f64 + 0.5)).norm() < 1e-9);
            assert_relative_eq!(l.iter().sum::<f64>(), 1.0, epsilon = 1e-12);
            n += 1;
        });
        // Shoelace area of the triangle ≈ number of centres inside.
        let area = 0.5 * (tri[1] - tri[0]).perp(&(tri[2] - tri[0])).abs();
        assert!((n as f64 - area).abs() < 30.0, "{n} vs {area}");
    }

    #[test]
    fn degenerate_and_offscreen_triangles_cover_nothing() {
        let mut n = 0;
        for_each_pixel(
            [v(1.0, 1.0), v(5.0, 5.0), v(9.0, 9.0)],
            16,
            16,
            |_, _, _| n += 1,
        );
        for_each_pixel(
            [v(-9.0, -9.0), v(-5.0, -9.0), v(-5.0, -5.0)],
            16,
            16,
            |_, _, _| n += 1,
        );
        for_each_pixel(
            [v(f64::NAN, 1.0), v(5.0, 1.0), v(5.0, 5.0)],
            16,
            16,
            |_, _, _| n += 1,
        );
        assert_eq!(n, 0);
    }

    #[test]
    fn depth_buffer_keeps_the_nearest_triangle() {
        let mut buf = DepthBuffer::new(8, 8);
        let far = [
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::new(8.0, 0.0, 5.0),
            Vec3::new(0.0, 8.0, 5.0),
        ];
        let near = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(4.0, 0.0, 1.0),
            Vec3::new(0.0, 4.0, 1.0),
        ];
        buf.draw_triangle(far, 0);
        buf.draw_triangle(near, 1);
        assert_eq!(buf.id[0], 1);
        assert_eq!(buf.depth[0], 1.0);
        assert_eq!(buf.id[5], 0, "pixel (5, 0) is only under the far triangle");
        assert_eq!(buf.id[7 * 8 + 7], DepthBuffer::EMPTY);
        // Drawing the far one again changes nothing.
        let before = buf.clone();
        buf.draw_triangle(far, 2);
        assert_eq!(buf.id.iter().filter(|&&t| t == 2).count(), 0);
        assert_eq!(buf.coverage(), before.coverage());
    }

    #[test]
    fn iou_of_shifted_squares() {
        let sq = |x0: f64| {
            let (p, q, r, s) = (v(x0, 0.0), v(x0 + 4.0, 0.0), v(x0 + 4.0, 4.0), v(x0, 4.0));
            Mask::of_triangles(10, 4, [[p, q, r], [p, r, s]])
        };
        // Overlap 2 columns of 4 rows, union 6 columns.
        assert_relative_eq!(sq(0.0).iou(&sq(2.0)), 8.0 / 24.0);
        assert_relative_eq!(sq(1.0).iou(&sq(1.0)), 1.0);
    }
}
