//! A small deterministic CPU renderer: triangle meshes and point clouds to an RGB [`Image`].
//!
//! Orthographic projection along a view direction ([`View`], or a named [`Preset`]), auto-fitted
//! to the bounds of everything drawn. Meshes go through the shared triangle rasteriser's depth
//! test ([`DepthBuffer::draw_triangle`]); points are depth-tested square or disc splats written
//! into the same buffer, so a point behind a surface is hidden and a surface behind a point is
//! too. Each [`Item`] has a solid colour (e.g. [`palette`] for components) or one scalar per
//! vertex/point mapped through [`viridis`], with an optional colour bar (minimum at the bottom,
//! maximum at the top; the numbers belong in the caption, the image carries no text).
//!
//! Camera frame: `d` = the unit view direction (from the eye into the scene), `r = d × up`
//! normalised, `u = r × d`. A point `p` lands at `(p·r, p·u)` on the image plane with depth `p·d`
//! (smaller is nearer). Lambert shading is two-sided (scans have no reliable winding):
//! `I = a + (1 − a)·|n·l|` with ambient `a = 0.25` and a light `l` from the viewer's upper left.

use std::fmt;
use std::str::FromStr;

use crate::error::GeomError;
use crate::image::{Channels, Image};
use crate::raster::DepthBuffer;
use crate::{TriMesh, Vec2, Vec3};

/// A named view. The world's `+z` is up, except for [`Preset::Top`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Preset {
    /// From `−y` looking along `+y`, `+z` up.
    Front,
    /// From `+x` looking along `−x`, `+z` up.
    Side,
    /// From `+z` looking down along `−z`, `+y` up.
    Top,
    /// From `(+1, −1, +0.8)` towards the origin, `+z` up.
    ThreeQuarter,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 4] = [
        Preset::Front,
        Preset::Side,
        Preset::Top,
        Preset::ThreeQuarter,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Front => "front",
            Preset::Side => "side",
            Preset::Top => "top",
            Preset::ThreeQuarter => "three-quarter",
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = GeomError;

    fn from_str(s: &str) -> Result<Self, GeomError> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| GeomError::Degenerate {
                what: format!("view `{s}`"),
                message: "unknown view; use front, side, top or three-quarter".into(),
            })
    }
}

/// An orthographic view: the direction the camera looks along and the world direction that
/// should point up in the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Unit view direction, from the eye into the scene.
    pub direction: Vec3,
    /// Unit vector orthogonal to `direction`, up in the image.
    pub up: Vec3,
}

impl View {
    /// The view of a preset.
    pub fn preset(preset: Preset) -> View {
        let (d, up) = match preset {
            Preset::Front => (Vec3::y(), Vec3::z()),
            Preset::Side => (-Vec3::x(), Vec3::z()),
            Preset::Top => (-Vec3::z(), Vec3::y()),
            Preset::ThreeQuarter => (Vec3::new(-1.0, 1.0, -0.8), Vec3::z()),
        };
        View::along(d, up).expect("presets are valid views")
    }

    /// A view along `direction` (any length) with `up` made orthogonal to it (Gram–Schmidt).
    /// When `up` is (nearly) parallel to `direction`, the world axis least aligned with it is used.
    ///
    /// # Errors
    /// [`GeomError::Degenerate`] when `direction` is zero or not finite.
    pub fn along(direction: Vec3, up: Vec3) -> Result<View, GeomError> {
        let n = direction.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(GeomError::Degenerate {
                what: format!("view direction {direction:?}"),
                message: "a view direction must be a finite non-zero vector".into(),
            });
        }
        let d = direction / n;
        let orth = |v: Vec3| v - d * d.dot(&v);
        let mut u = orth(up);
        if u.norm() <= 1e-9 {
            let axis = (0..3)
                .min_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs()))
                .expect("three axes");
            u = orth(Vec3::ith(axis, 1.0));
        }
        Ok(View {
            direction: d,
            up: u.normalize(),
        })
    }

    /// `(r, u, d)`: image right, image up, view direction (a right-handed orthonormal frame
    /// with `r × u = −d`).
    fn frame(&self) -> (Vec3, Vec3, Vec3) {
        let r = self.direction.cross(&self.up);
        (r, self.up, self.direction)
    }
}

/// What an [`Item`] draws.
#[derive(Debug, Clone, Copy)]
pub enum Shape<'a> {
    /// A triangle mesh.
    Mesh(&'a TriMesh),
    /// Points, drawn as splats.
    Points(&'a [Vec3]),
}

impl Shape<'_> {
    /// The positions the item's scalars refer to (mesh vertices or points).
    fn positions(&self) -> &[Vec3] {
        match self {
            Shape::Mesh(m) => &m.vertices,
            Shape::Points(p) => p,
        }
    }
}

/// How an [`Item`] is coloured.
#[derive(Debug, Clone, Copy)]
pub enum Paint<'a> {
    /// One RGB colour.
    Solid([u8; 3]),
    /// One scalar per vertex or point, mapped through [`viridis`] over the scene's scalar range
    /// (interpolated across triangles).
    Scalar(&'a [f64]),
}

/// One thing to draw.
#[derive(Debug, Clone, Copy)]
pub struct Item<'a> {
    /// The geometry.
    pub shape: Shape<'a>,
    /// Its colouring.
    pub paint: Paint<'a>,
}

/// How triangles are lit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shading {
    /// Unlit: every pixel has the item's colour.
    Flat,
    /// Per-face two-sided Lambert shading (see the module docs).
    Lambert,
}

/// The footprint of a point splat.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Splat {
    /// Pixels whose centre is within `radius` of the point in both image axes.
    Square,
    /// Pixels whose centre is within `radius` of the point.
    Disc,
}

/// Rendering options.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels, 1..=16384.
    pub width: usize,
    /// Image height in pixels, 1..=16384.
    pub height: usize,
    /// Background colour.
    pub background: [u8; 3],
    /// Triangle lighting.
    pub shading: Shading,
    /// Splat footprint for points.
    pub splat: Splat,
    /// Splat radius in pixels (the pixel holding the point is always drawn).
    pub splat_radius: f64,
    /// The scalar range mapped to the colour map's ends; `None` = min/max of all scalars drawn.
    pub scalar_range: Option<(f64, f64)>,
    /// Draw a colour bar on the right when any item is coloured by scalar.
    pub colour_bar: bool,
    /// Empty border around the drawing, as a fraction of the image's smaller side.
    pub margin: f64,
    /// A box `[lo, hi]` to fit instead of the bounds of what is drawn, so that several
    /// pictures share one camera (e.g. alternatives of one assembly side by side).
    pub frame: Option<[Vec3; 2]>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 800,
            height: 600,
            background: [255, 255, 255],
            shading: Shading::Lambert,
            splat: Splat::Disc,
            splat_radius: 1.5,
            scalar_range: None,
            colour_bar: true,
            margin: 0.05,
            frame: None,
        }
    }
}

/// Colour `index` of a 10-colour categorical palette (Tableau 10), cycling.
pub fn palette(index: usize) -> [u8; 3] {
    const TAB10: [[u8; 3]; 10] = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [127, 127, 127],
        [188, 189, 34],
        [23, 190, 207],
    ];
    TAB10[index % TAB10.len()]
}

/// The viridis colour map at `t ∈ [0, 1]` (clamped; NaN gives the low end): piecewise-linear
/// through nine samples of matplotlib's viridis.
pub fn viridis(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 9] = [
        [68.0, 1.0, 84.0],
        [71.0, 44.0, 122.0],
        [59.0, 81.0, 139.0],
        [44.0, 113.0, 142.0],
        [33.0, 144.0, 141.0],
        [39.0, 173.0, 129.0],
        [92.0, 200.0, 99.0],
        [170.0, 220.0, 50.0],
        [253.0, 231.0, 37.0],
    ];
    let x = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    [0, 1, 2].map(|c| (a[c] + f * (b[c] - a[c])).round() as u8)
}

/// Ambient term of the Lambert shading.
const AMBIENT: f64 = 0.25;

/// Renders `items` seen along `view` into an RGB image of `opts.width × opts.height`.
///
/// The projection is fitted so the bounding rectangle of every projected vertex and point fills
/// the image less the margin (and less the colour bar's strip), with one scale for both axes.
///
/// # Errors
/// [`GeomError::Degenerate`] for an image size outside 1..=16384, nothing to draw, a scalar list
/// whose length differs from its item's positions, or a triangle index out of range;
/// [`GeomError::NonFinite`] for a NaN or infinite position.
pub fn render(items: &[Item], view: &View, opts: &RenderOptions) -> Result<Image, GeomError> {
    let (w, h) = (opts.width, opts.height);
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(degenerate(format!(
            "image size {w}×{h} is outside 1..=16384"
        )));
    }
    check_items(items)?;
    let range = scalar_range(items, opts.scalar_range);
    let bar = (range.is_some() && opts.colour_bar).then(|| (w / 40).max(6));
    let margin = opts.margin.max(0.0) * w.min(h) as f64 + opts.splat_radius.max(0.0);
    let plot_w = match bar {
        Some(bw) => w.saturating_sub(bw + margin.ceil() as usize),
        None => w,
    };
    let (r, u, d) = view.frame();
    let fit = match opts.frame {
        Some([lo, hi]) => {
            let corner = |k: usize| {
                Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                )
            };
            let corners: Vec<Vec3> = (0..8).map(corner).collect();
            Fit::new(corners.iter(), (r, u), plot_w as f64, h as f64, margin)?
        }
        None => Fit::new(
            items.iter().flat_map(|it| it.shape.positions()),
            (r, u),
            plot_w as f64,
            h as f64,
            margin,
        )?,
    };
    let project = |p: &Vec3| {
        let q = fit.to_pixels(Vec2::new(p.dot(&r), p.dot(&u)));
        Vec3::new(q.x, q.y, p.dot(&d))
    };

    // Rasterise: one id per triangle or point, items in order.
    let mut buf = DepthBuffer::new(w, h);
    let mut starts = Vec::with_capacity(items.len());
    let mut next = 0u32;
    for item in items {
        starts.push(next);
        match item.shape {
            Shape::Mesh(m) => {
                for (t, tri) in m.triangles.iter().enumerate() {
                    let c = tri.map(|i| project(&m.vertices[i as usize]));
                    buf.draw_triangle(c, next + t as u32);
                }
                next += m.triangles.len() as u32;
            }
            Shape::Points(pts) => {
                for (k, p) in pts.iter().enumerate() {
                    splat(&mut buf, project(p), opts, next + k as u32);
                }
                next += pts.len() as u32;
            }
        }
    }

    // Shade.
    let light = (-d + 0.5 * u - 0.35 * r).normalize();
    let mut img = Image::new(w, h, Channels::Rgb, &opts.background);
    for j in 0..h {
        for i in 0..w {
            let id = buf.id[j * w + i];
            if id == DepthBuffer::EMPTY {
                continue;
            }
            let n = starts.partition_point(|&s| s <= id) - 1;
            let local = (id - starts[n]) as usize;
            let colour = shade(&items[n], local, buf.bary[j * w + i], range, opts, &light);
            let at = ((h - 1 - j) * w + i) * 3;
            img.data[at..at + 3].copy_from_slice(&colour);
        }
    }
    if let (Some(bw), Some(_)) = (bar, range) {
        draw_colour_bar(&mut img, bw, margin);
    }
    Ok(img)
}

fn degenerate(message: String) -> GeomError {
    GeomError::Degenerate {
        what: "render".into(),
        message,
    }
}

/// Finite positions, indices in range, one scalar per position, at least one thing to draw.
fn check_items(items: &[Item]) -> Result<(), GeomError> {
    let mut total = 0usize;
    for (n, item) in items.iter().enumerate() {
        let pos = item.shape.positions();
        if let Some((index, p)) = pos
            .iter()
            .enumerate()
            .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
        {
            return Err(GeomError::NonFinite {
                what: format!("render item {n}"),
                index,
                value: p.iter().copied().find(|c| !c.is_finite()).unwrap_or(0.0),
            });
        }
        if let Paint::Scalar(s) = item.paint
            && s.len() != pos.len()
        {
            return Err(degenerate(format!(
                "item {n} has {} scalars for {} positions; give one per vertex or point",
                s.len(),
                pos.len()
            )));
        }
        total += match item.shape {
            Shape::Mesh(m) => {
                if let Some(t) = m
                    .triangles
                    .iter()
                    .position(|t| t.iter().any(|&i| i as usize >= m.vertices.len()))
                {
                    return Err(degenerate(format!(
                        "item {n}: triangle {t} refers to a vertex past the {} there are",
                        m.vertices.len()
                    )));
                }
                m.triangles.len()
            }
            Shape::Points(p) => p.len(),
        };
    }
    if total == 0 {
        return Err(degenerate(
            "nothing to draw: no triangles and no points".into(),
        ));
    }
    if total >= DepthBuffer::EMPTY as usize {
        return Err(degenerate(format!(
            "{total} primitives exceed the renderer's {} limit; decimate first",
            DepthBuffer::EMPTY
        )));
    }
    Ok(())
}

/// The colour map range: the one given, else the min/max of all finite scalars (`None` when
/// no item is coloured by scalar).
fn scalar_range(items: &[Item], given: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let mut values = items
        .iter()
        .filter_map(|it| match it.paint {
            Paint::Scalar(s) => Some(s),
            Paint::Solid(_) => None,
        })
        .peekable();
    values.peek()?;
    given.or_else(|| {
        let (lo, hi) = values
            .flatten()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        Some(if lo <= hi { (lo, hi) } else { (0.0, 1.0) })
    })
}

/// Image-plane to pixel mapping: `q ↦ c + s·(q − m)`.
struct Fit {
    scale: f64,
    mid: Vec2,
    centre: Vec2,
}

impl Fit {
    /// Fits the projected bounds of `positions` into `[margin, width − margin] × [margin,
    /// height − margin]`.
    fn new<'a>(
        positions: impl Iterator<Item = &'a Vec3>,
        (r, u): (Vec3, Vec3),
        width: f64,
        height: f64,
        margin: f64,
    ) -> Result<Fit, GeomError> {
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        for p in positions {
            let q = Vec2::new(p.dot(&r), p.dot(&u));
            lo = lo.inf(&q);
            hi = hi.sup(&q);
        }
        let ext = hi - lo;
        let avail = Vec2::new(width - 2.0 * margin, height - 2.0 * margin);
        if avail.x < 1.0 || avail.y < 1.0 {
            return Err(degenerate(format!(
                "a {width}×{height} drawing area leaves no room inside a {margin:.1}-pixel margin"
            )));
        }
        let sx = if ext.x > 0.0 {
            avail.x / ext.x
        } else {
            f64::INFINITY
        };
        let sy = if ext.y > 0.0 {
            avail.y / ext.y
        } else {
            f64::INFINITY
        };
        let scale = match sx.min(sy) {
            s if s.is_finite() => s,
            _ => 1.0,
        };
        Ok(Fit {
            scale,
            mid: 0.5 * (lo + hi),
            centre: Vec2::new(0.5 * width, 0.5 * height),
        })
    }

    fn to_pixels(&self, q: Vec2) -> Vec2 {
        self.centre + self.scale * (q - self.mid)
    }
}

/// Writes a depth-tested splat of point `p` (pixel x, y; depth z) with `id` into `buf`.
fn splat(buf: &mut DepthBuffer, p: Vec3, opts: &RenderOptions, id: u32) {
    let r = opts.splat_radius.max(0.0);
    let (w, h) = (buf.width as isize, buf.height as isize);
    let (pi, pj) = (p.x.floor() as isize, p.y.floor() as isize);
    let reach = r.ceil() as isize;
    for j in (pj - reach).max(0)..=(pj + reach).min(h - 1) {
        for i in (pi - reach).max(0)..=(pi + reach).min(w - 1) {
            let (dx, dy) = (i as f64 + 0.5 - p.x, j as f64 + 0.5 - p.y);
            let inside = match opts.splat {
                Splat::Square => dx.abs() <= r && dy.abs() <= r,
                Splat::Disc => dx * dx + dy * dy <= r * r,
            };
            let k = j as usize * buf.width + i as usize;
            if (inside || (i, j) == (pi, pj)) && p.z < buf.depth[k] {
                buf.depth[k] = p.z;
                buf.id[k] = id;
                buf.bary[k] = [1.0, 0.0, 0.0];
            }
        }
    }
}

/// The colour of primitive `local` of `item` at barycentric `bary`.
fn shade(
    item: &Item,
    local: usize,
    bary: [f64; 3],
    range: Option<(f64, f64)>,
    opts: &RenderOptions,
    light: &Vec3,
) -> [u8; 3] {
    let to_colour = |v: f64| {
        let (lo, hi) = range.expect("a scalar item implies a range");
        viridis(if hi > lo { (v - lo) / (hi - lo) } else { 0.5 })
    };
    match item.shape {
        Shape::Points(_) => match item.paint {
            Paint::Solid(c) => c,
            Paint::Scalar(s) => to_colour(s[local]),
        },
        Shape::Mesh(m) => {
            let tri = m.triangles[local].map(|i| i as usize);
            let base = match item.paint {
                Paint::Solid(c) => c,
                Paint::Scalar(s) => to_colour((0..3).map(|k| bary[k] * s[tri[k]]).sum()),
            };
            match opts.shading {
                Shading::Flat => base,
                Shading::Lambert => {
                    let [a, b, c] = tri.map(|i| m.vertices[i]);
                    let n = (b - a).cross(&(c - a));
                    let cos = if n.norm() > 0.0 {
                        n.normalize().dot(light).abs()
                    } else {
                        1.0
                    };
                    let f = AMBIENT + (1.0 - AMBIENT) * cos;
                    base.map(|c| (c as f64 * f).round() as u8)
                }
            }
        }
    }
}

/// A vertical viridis strip `bar_w` wide at the right edge, inset by `margin`, low end at the
/// bottom, with a one-pixel dark frame.
fn draw_colour_bar(img: &mut Image, bar_w: usize, margin: f64) {
    let (w, h) = (img.width, img.height);
    let m = margin.round() as usize;
    if w < bar_w + m + 2 || h < 2 * m + 3 {
        return;
    }
    let (x0, x1) = (w - m - bar_w, w - m);
    let (y0, y1) = (m, h - m); // image rows, top to bottom
    for y in y0..y1 {
        // Interior rows y0 + 1 ..= y1 − 2 run from 1 (top) to 0 (bottom).
        let t = (y1 as f64 - 2.0 - y as f64) / (y1 - y0 - 3) as f64;
        for x in x0..x1 {
            let frame = x == x0 || x == x1 - 1 || y == y0 || y == y1 - 1;
            let c = if frame { [40, 40, 40] } else { viridis(t) };
            let at = (y * w + x) * 3;
            img.data[at..at + 3].copy_from_slice(&c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::Primitive;

    const GREEN: [u8; 3] = [0, 200, 0];
    const RED: [u8; 3] = [220, 0, 0];
    const BLUE: [u8; 3] = [0, 0, 230];

    fn pixel(img: &Image, col: usize, row: usize) -> [u8; 3] {
        let at = (row * img.width + col) * 3;
        [img.data[at], img.data[at + 1], img.data[at + 2]]
    }

    fn count_of(img: &Image, c: [u8; 3]) -> usize {
        img.data.chunks(3).filter(|p| *p == c).count()
    }

    fn flat(size: usize, margin: f64) -> RenderOptions {
        RenderOptions {
            width: size,
            height: size,
            background: [255, 255, 255],
            shading: Shading::Flat,
            splat: Splat::Disc,
            splat_radius: 2.0,
            scalar_range: None,
            colour_bar: false,
            margin,
            frame: None,
        }
    }

    #[test]
    fn a_frame_fixes_the_camera_whatever_is_drawn() {
        // Front view: image x = world x, image y = world z. The frame [-1, 1]³ maps x = 0.5 to
        // pixel column 3/4 of the width whether or not the point at x = -1 is drawn too; fitted
        // to its own bounds, a lone point is centred instead.
        let opts = RenderOptions {
            splat_radius: 0.0,
            frame: Some([Vec3::repeat(-1.0), Vec3::repeat(1.0)]),
            ..flat(101, 0.0)
        };
        let one = [Vec3::new(0.5, 0.0, 0.0)];
        let two = [Vec3::new(0.5, 0.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)];
        // The rightmost drawn column: the point at x = 0.5.
        let column_of = |img: &Image| {
            (0..img.width)
                .rev()
                .find(|&c| (0..img.height).any(|r| pixel(img, c, r) == RED))
                .expect("the point is drawn")
        };
        let view = View::preset(Preset::Front);
        let a = render(
            &[Item {
                shape: Shape::Points(&one),
                paint: Paint::Solid(RED),
            }],
            &view,
            &opts,
        )
        .unwrap();
        let b = render(
            &[Item {
                shape: Shape::Points(&two),
                paint: Paint::Solid(RED),
            }],
            &view,
            &opts,
        )
        .unwrap();
        assert_eq!(column_of(&a), 75);
        assert_eq!(column_of(&a), column_of(&b));
        let own = RenderOptions {
            frame: None,
            ..opts
        };
        let c = render(
            &[Item {
                shape: Shape::Points(&one),
                paint: Paint::Solid(RED),
            }],
            &view,
            &own,
        )
        .unwrap();
        assert_eq!(column_of(&c), 50);
    }

    fn cube() -> TriMesh {
        Primitive::Cube.mesh(8).unwrap()
    }

    fn moved(m: &TriMesh, scale: f64, offset: Vec3) -> TriMesh {
        TriMesh::new(
            m.vertices.iter().map(|v| scale * v + offset).collect(),
            m.triangles.clone(),
        )
    }

    #[test]
    fn cube_from_above_covers_its_projected_square() {
        // The cube [-1, 1]³ seen from +z fills a square of side (1 − 2·margin)·size pixels,
        // centred; every pixel off the square's one-pixel border band is decided exactly.
        let size = 200;
        let opts = flat(size, 0.1);
        let m = cube();
        let img = render(
            &[Item {
                shape: Shape::Mesh(&m),
                paint: Paint::Solid(GREEN),
            }],
            &View::preset(Preset::Top),
            &RenderOptions {
                splat_radius: 0.0,
                ..opts
            },
        )
        .unwrap();
        let side = 0.8 * size as f64; // 160 px
        let lo = 0.5 * (size as f64 - side);
        let covered = count_of(&img, GREEN);
        let border = 4.0 * side + 4.0;
        assert!(
            (covered as f64 - side * side).abs() <= border,
            "{covered} pixels vs {}",
            side * side
        );
        for row in 0..size {
            for col in 0..size {
                let (x, y) = (col as f64 + 0.5, row as f64 + 0.5);
                let inner =
                    x > lo + 1.0 && x < lo + side - 1.0 && y > lo + 1.0 && y < lo + side - 1.0;
                let outer =
                    x < lo - 1.0 || x > lo + side + 1.0 || y < lo - 1.0 || y > lo + side + 1.0;
                let c = pixel(&img, col, row);
                assert!(!inner || c == GREEN, "({col}, {row}) should be covered");
                assert!(
                    !outer || c == [255; 3],
                    "({col}, {row}) should be background"
                );
            }
        }
    }

    #[test]
    fn a_cube_behind_is_hidden_whatever_the_draw_order() {
        let front = cube();
        // Half the size, 3 units further along the view (−z): inside the front cube's footprint.
        let back = moved(&front, 0.5, Vec3::new(0.0, 0.0, -3.0));
        let view = View::preset(Preset::Top);
        let opts = flat(120, 0.1);
        let f = Item {
            shape: Shape::Mesh(&front),
            paint: Paint::Solid(GREEN),
        };
        let b = Item {
            shape: Shape::Mesh(&back),
            paint: Paint::Solid(RED),
        };
        let alone = render(&[f], &view, &opts).unwrap();
        for order in [[f, b], [b, f]] {
            let img = render(&order, &view, &opts).unwrap();
            assert_eq!(count_of(&img, RED), 0, "the back cube shows through");
            assert_eq!(img, alone, "the back cube changes the picture");
        }
        // The back cube is drawn at all: seen from below (+z view direction) it is in front.
        let below = View::along(Vec3::z(), Vec3::y()).unwrap();
        let img = render(&[f, b], &below, &opts).unwrap();
        assert!(count_of(&img, RED) > 100);
    }

    #[test]
    fn point_splats_are_depth_tested_against_triangles() {
        let m = cube();
        // Both points project inside the cube's footprint, so the fit is the cube's.
        let pts = [Vec3::new(0.0, 0.0, -5.0), Vec3::new(0.5, 0.5, 5.0)];
        let hidden = [pts[0]];
        let shown = [pts[1]];
        let view = View::preset(Preset::Top);
        let opts = flat(200, 0.1);
        let img = render(
            &[
                Item {
                    shape: Shape::Points(&hidden),
                    paint: Paint::Solid(RED),
                },
                Item {
                    shape: Shape::Mesh(&m),
                    paint: Paint::Solid(GREEN),
                },
                Item {
                    shape: Shape::Points(&shown),
                    paint: Paint::Solid(BLUE),
                },
            ],
            &view,
            &opts,
        )
        .unwrap();
        assert_eq!(
            count_of(&img, RED),
            0,
            "the point behind the cube is visible"
        );
        // 78 px per unit (margin 20 + splat radius 2): x = 0.5 → pixel 139, image row 199 − 139.
        assert_eq!(pixel(&img, 139, 60), BLUE);
        assert_eq!(pixel(&img, 100, 99), GREEN);
        // A disc of radius 2 around (139, 139) covers the 12 pixel centres within 2 of it.
        assert_eq!(count_of(&img, BLUE), 12);
    }

    #[test]
    fn renders_are_deterministic_and_lambert_separates_faces() {
        let m = cube();
        let s: Vec<f64> = m.vertices.iter().map(|v| v.x + 2.0 * v.z).collect();
        let items = [Item {
            shape: Shape::Mesh(&m),
            paint: Paint::Solid([200, 200, 200]),
        }];
        let opts = RenderOptions {
            width: 160,
            height: 120,
            ..RenderOptions::default()
        };
        let view = View::preset(Preset::ThreeQuarter);
        let a = render(&items, &view, &opts).unwrap();
        assert_eq!(a, render(&items, &view, &opts).unwrap());
        // Three visible faces, three different Lambert intensities (and the background).
        let mut colours: Vec<&[u8]> = a.data.chunks(3).collect();
        colours.sort();
        colours.dedup();
        assert_eq!(colours.len(), 4, "{colours:?}");
        let scalar = [Item {
            shape: Shape::Mesh(&m),
            paint: Paint::Scalar(&s),
        }];
        let b = render(&scalar, &view, &opts).unwrap();
        assert_eq!(b, render(&scalar, &view, &opts).unwrap());
    }

    #[test]
    fn colour_bar_runs_from_low_at_the_bottom_to_high_at_the_top() {
        let pts = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0)];
        let s = [3.0, 7.0];
        let opts = RenderOptions {
            width: 200,
            height: 100,
            margin: 0.1,
            ..flat(0, 0.1)
        };
        let img = render(
            &[Item {
                shape: Shape::Points(&pts),
                paint: Paint::Scalar(&s),
            }],
            &View::preset(Preset::Top),
            &RenderOptions {
                colour_bar: true,
                ..opts
            },
        )
        .unwrap();
        // Bar: 6 px wide ending 12 px (margin 10 + splat radius 2) from the right edge.
        let col = 200 - 12 - 3;
        assert_eq!(pixel(&img, col, 13), viridis(1.0));
        assert_eq!(pixel(&img, col, 100 - 14), viridis(0.0));
        // The points take the map's ends: plot area 182 × 100 less 12 px, 76 px per unit,
        // centred on (91, 50): (0, 0) → pixel (53, 12), (1, 1) → pixel (129, 88).
        assert_eq!(pixel(&img, 53, 99 - 12), viridis(0.0));
        assert_eq!(pixel(&img, 129, 99 - 88), viridis(1.0));
    }

    #[test]
    fn viridis_and_palette_ends() {
        assert_eq!(viridis(0.0), [68, 1, 84]);
        assert_eq!(viridis(1.0), [253, 231, 37]);
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(0.0625), [70, 23, 103]);
        assert_eq!(palette(0), palette(10));
        assert_ne!(palette(0), palette(1));
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(View::along(Vec3::zeros(), Vec3::z()).is_err());
        assert!(View::along(Vec3::new(f64::NAN, 0.0, 1.0), Vec3::z()).is_err());
        // Up parallel to the view: another up is chosen, orthogonal to it.
        let v = View::along(Vec3::z(), Vec3::z()).unwrap();
        assert!(v.up.dot(&v.direction).abs() < 1e-12);
        for p in Preset::ALL {
            assert_eq!(p.name().parse::<Preset>().unwrap(), p);
            let v = View::preset(p);
            let (r, u, d) = v.frame();
            assert!(
                (r.cross(&u) + d).norm() < 1e-12,
                "{p}: frame not right-handed"
            );
        }
        assert!("diagonal".parse::<Preset>().is_err());
        let m = cube();
        let opts = flat(64, 0.1);
        let view = View::preset(Preset::Top);
        let short = [1.0];
        let bad = [Item {
            shape: Shape::Mesh(&m),
            paint: Paint::Scalar(&short),
        }];
        assert!(render(&bad, &view, &opts).is_err());
        assert!(render(&[], &view, &opts).is_err());
        let nan = [Vec3::new(f64::NAN, 0.0, 0.0)];
        let bad = [Item {
            shape: Shape::Points(&nan),
            paint: Paint::Solid(RED),
        }];
        assert!(matches!(
            render(&bad, &view, &opts),
            Err(GeomError::NonFinite { .. })
        ));
        let ok = [Item {
            shape: Shape::Mesh(&m),
            paint: Paint::Solid(RED),
        }];
        assert!(render(&ok, &view, &RenderOptions { width: 0, ..opts }).is_err());
    }
}
