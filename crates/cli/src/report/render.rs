//! A small deterministic CPU renderer of the reports' still pictures: triangle meshes and point
//! clouds to an RGB [`Image`].
//!
//! Orthographic projection along a view direction ([`View`], or a named [`Preset`]), auto-fitted
//! to the bounds of everything drawn ([`camera`](super::camera)). Meshes go through geom's
//! triangle rasteriser's depth test ([`DepthBuffer::draw_triangle`]); points are depth-tested
//! disc splats written into the same buffer, so a point behind a surface is hidden and a surface
//! behind a point is too. Triangles are lit by [`shade`](super::shade). Each [`Item`] has a solid
//! colour (e.g. [`palette`] for components) or one scalar per vertex/point mapped through
//! [`viridis`](super::colour::viridis), with an optional colour bar (minimum at the bottom,
//! maximum at the top; the numbers belong in the caption, the image carries no text).

use anyhow::{Result, bail};
use ffdkit_geom::image::{Channels, Image};
use ffdkit_geom::raster::DepthBuffer;
use ffdkit_geom::{TriMesh, Vec2, Vec3};

use super::camera::Fit;
pub use super::camera::{Preset, View};
pub use super::colour::palette;
use super::colour::{draw_colour_bar, scalar_range};
use super::shade::{light, shade};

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
    /// One scalar per vertex or point, mapped through viridis over the scene's scalar range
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

/// Rendering options.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels, 1..=16384.
    pub width: usize,
    /// Image height in pixels, 1..=16384.
    pub height: usize,
    /// Background colour.
    pub background: [u8; 3],
    /// Splat radius in pixels (the pixel holding the point is always drawn): pixels whose
    /// centre is within it of the point.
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
            splat_radius: 1.5,
            scalar_range: None,
            colour_bar: true,
            margin: 0.05,
            frame: None,
        }
    }
}

/// Renders `items` seen along `view` into an RGB image of `opts.width × opts.height`.
///
/// The projection is fitted so the bounding rectangle of every projected vertex and point fills
/// the image less the margin (and less the colour bar's strip), with one scale for both axes.
///
/// # Errors
/// An image size outside 1..=16384, nothing to draw, a scalar list whose length differs from its
/// item's positions, a triangle index out of range, or a NaN or infinite position.
pub fn render(items: &[Item], view: &View, opts: &RenderOptions) -> Result<Image> {
    let (w, h) = (opts.width, opts.height);
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        bail!("render: image size {w}×{h} is outside 1..=16384");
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
                    splat(&mut buf, project(p), opts.splat_radius, next + k as u32);
                }
                next += pts.len() as u32;
            }
        }
    }

    // Shade.
    let light = light((r, u, d));
    let mut img = Image::new(w, h, Channels::Rgb, &opts.background);
    for j in 0..h {
        for i in 0..w {
            let id = buf.id[j * w + i];
            if id == DepthBuffer::EMPTY {
                continue;
            }
            let n = starts.partition_point(|&s| s <= id) - 1;
            let local = (id - starts[n]) as usize;
            let colour = shade(&items[n], local, buf.bary[j * w + i], range, &light);
            let at = ((h - 1 - j) * w + i) * 3;
            img.data[at..at + 3].copy_from_slice(&colour);
        }
    }
    if let (Some(bw), Some(_)) = (bar, range) {
        draw_colour_bar(&mut img, bw, margin);
    }
    Ok(img)
}

/// Finite positions, indices in range, one scalar per position, at least one thing to draw.
fn check_items(items: &[Item]) -> Result<()> {
    let mut total = 0usize;
    for (n, item) in items.iter().enumerate() {
        let pos = item.shape.positions();
        if let Some((index, p)) = pos
            .iter()
            .enumerate()
            .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
        {
            bail!("render: item {n}, position {index} is not finite ({p:?})");
        }
        if let Paint::Scalar(s) = item.paint
            && s.len() != pos.len()
        {
            bail!(
                "render: item {n} has {} scalars for {} positions; give one per vertex or point",
                s.len(),
                pos.len()
            );
        }
        total += match item.shape {
            Shape::Mesh(m) => {
                if let Some(t) = m
                    .triangles
                    .iter()
                    .position(|t| t.iter().any(|&i| i as usize >= m.vertices.len()))
                {
                    bail!(
                        "render: item {n}: triangle {t} refers to a vertex past the {} there are",
                        m.vertices.len()
                    );
                }
                m.triangles.len()
            }
            Shape::Points(p) => p.len(),
        };
    }
    if total == 0 {
        bail!("render: nothing to draw: no triangles and no points");
    }
    if total >= DepthBuffer::EMPTY as usize {
        bail!(
            "render: {total} primitives exceed the renderer's {} limit; decimate first",
            DepthBuffer::EMPTY
        );
    }
    Ok(())
}

/// Writes a depth-tested disc splat of `radius` pixels of point `p` (pixel x, y; depth z) with
/// `id` into `buf`.
fn splat(buf: &mut DepthBuffer, p: Vec3, radius: f64, id: u32) {
    let r = radius.max(0.0);
    let (w, h) = (buf.width as isize, buf.height as isize);
    let (pi, pj) = (p.x.floor() as isize, p.y.floor() as isize);
    let reach = r.ceil() as isize;
    for j in (pj - reach).max(0)..=(pj + reach).min(h - 1) {
        for i in (pi - reach).max(0)..=(pi + reach).min(w - 1) {
            let (dx, dy) = (i as f64 + 0.5 - p.x, j as f64 + 0.5 - p.y);
            let inside = dx * dx + dy * dy <= r * r;
            let k = j as usize * buf.width + i as usize;
            if (inside || (i, j) == (pi, pj)) && p.z < buf.depth[k] {
                buf.depth[k] = p.z;
                buf.id[k] = id;
                buf.bary[k] = [1.0, 0.0, 0.0];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::colour::viridis;
    use ffdkit_geom::primitives::Primitive;

    const GREEN: [u8; 3] = [0, 200, 0];
    const RED: [u8; 3] = [220, 0, 0];
    const BLUE: [u8; 3] = [0, 0, 230];
    const WHITE: [u8; 3] = [255; 3];

    fn pixel(img: &Image, col: usize, row: usize) -> [u8; 3] {
        let at = (row * img.width + col) * 3;
        [img.data[at], img.data[at + 1], img.data[at + 2]]
    }

    fn count_of(img: &Image, c: [u8; 3]) -> usize {
        img.data.chunks(3).filter(|p| *p == c).count()
    }

    /// Whether `c` is `of` lit by some factor (Lambert keeps the zero channels zero).
    fn lit(c: [u8; 3], of: [u8; 3]) -> bool {
        c != WHITE && (0..3).all(|k| (c[k] == 0) == (of[k] == 0))
    }

    fn count_lit(img: &Image, of: [u8; 3]) -> usize {
        (0..img.height)
            .flat_map(|r| (0..img.width).map(move |c| (c, r)))
            .filter(|&(c, r)| lit(pixel(img, c, r), of))
            .count()
    }

    fn plain(size: usize, margin: f64) -> RenderOptions {
        RenderOptions {
            width: size,
            height: size,
            background: WHITE,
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
            ..plain(101, 0.0)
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
        let draw = |pts: &[Vec3], opts: &RenderOptions| {
            render(
                &[Item {
                    shape: Shape::Points(pts),
                    paint: Paint::Solid(RED),
                }],
                &view,
                opts,
            )
            .unwrap()
        };
        let a = draw(&one, &opts);
        let b = draw(&two, &opts);
        assert_eq!(column_of(&a), 75);
        assert_eq!(column_of(&a), column_of(&b));
        let own = RenderOptions {
            frame: None,
            ..opts
        };
        assert_eq!(column_of(&draw(&one, &own)), 50);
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
        let m = cube();
        let img = render(
            &[Item {
                shape: Shape::Mesh(&m),
                paint: Paint::Solid(GREEN),
            }],
            &View::preset(Preset::Top),
            &RenderOptions {
                splat_radius: 0.0,
                ..plain(size, 0.1)
            },
        )
        .unwrap();
        let side = 0.8 * size as f64; // 160 px
        let lo = 0.5 * (size as f64 - side);
        let covered = count_lit(&img, GREEN);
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
                assert!(!inner || lit(c, GREEN), "({col}, {row}) should be covered");
                assert!(!outer || c == WHITE, "({col}, {row}) should be background");
            }
        }
    }

    #[test]
    fn a_cube_behind_is_hidden_whatever_the_draw_order() {
        let front = cube();
        // Half the size, 3 units further along the view (−z): inside the front cube's footprint.
        let back = moved(&front, 0.5, Vec3::new(0.0, 0.0, -3.0));
        let view = View::preset(Preset::Top);
        let opts = plain(120, 0.1);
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
            assert_eq!(count_lit(&img, RED), 0, "the back cube shows through");
            assert_eq!(img, alone, "the back cube changes the picture");
        }
        // The back cube is drawn at all: seen from below (+z view direction) it is in front.
        let below = View::along(Vec3::z(), Vec3::y()).unwrap();
        let img = render(&[f, b], &below, &opts).unwrap();
        assert!(count_lit(&img, RED) > 100);
    }

    #[test]
    fn point_splats_are_depth_tested_against_triangles() {
        let m = cube();
        // Both points project inside the cube's footprint, so the fit is the cube's.
        let hidden = [Vec3::new(0.0, 0.0, -5.0)];
        let shown = [Vec3::new(0.5, 0.5, 5.0)];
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
            &View::preset(Preset::Top),
            &plain(200, 0.1),
        )
        .unwrap();
        assert_eq!(
            count_of(&img, RED),
            0,
            "the point behind the cube is visible"
        );
        // 78 px per unit (margin 20 + splat radius 2): x = 0.5 → pixel 139, image row 199 − 139.
        assert_eq!(pixel(&img, 139, 60), BLUE);
        assert!(lit(pixel(&img, 100, 99), GREEN));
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
            colour_bar: true,
            ..plain(0, 0.1)
        };
        let img = render(
            &[Item {
                shape: Shape::Points(&pts),
                paint: Paint::Scalar(&s),
            }],
            &View::preset(Preset::Top),
            &opts,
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
    fn bad_input_is_an_error() {
        let m = cube();
        let opts = plain(64, 0.1);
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
        let e = render(&bad, &view, &opts).unwrap_err().to_string();
        assert!(e.contains("position 0 is not finite"), "{e}");
        let ok = [Item {
            shape: Shape::Mesh(&m),
            paint: Paint::Solid(RED),
        }];
        assert!(render(&ok, &view, &RenderOptions { width: 0, ..opts }).is_err());
    }
}
