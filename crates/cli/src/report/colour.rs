//! Colours of the still pictures: the categorical palette, the viridis map, the scalar range it
//! spans and the colour bar that explains it.

use ffdkit_geom::image::Image;

use super::render::{Item, Paint};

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

/// The colour of scalar `v` on the viridis map over `(lo, hi)` (the middle when the range is
/// empty).
pub fn on_map(v: f64, (lo, hi): (f64, f64)) -> [u8; 3] {
    viridis(if hi > lo { (v - lo) / (hi - lo) } else { 0.5 })
}

/// The colour map range: the one given, else the min/max of all finite scalars (`None` when
/// no item is coloured by scalar).
pub fn scalar_range(items: &[Item], given: Option<(f64, f64)>) -> Option<(f64, f64)> {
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

/// A vertical viridis strip `bar_w` wide at the right edge, inset by `margin`, low end at the
/// bottom, with a one-pixel dark frame.
pub fn draw_colour_bar(img: &mut Image, bar_w: usize, margin: f64) {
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
    use crate::report::render::Shape;
    use ffdkit_geom::Vec3;

    #[test]
    fn viridis_and_palette_ends() {
        assert_eq!(viridis(0.0), [68, 1, 84]);
        assert_eq!(viridis(1.0), [253, 231, 37]);
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Halfway between the first two stops: (68 + 71) / 2, (1 + 44) / 2, (84 + 122) / 2.
        assert_eq!(viridis(0.0625), [70, 23, 103]);
        assert_eq!(on_map(5.0, (3.0, 7.0)), viridis(0.5));
        assert_eq!(on_map(5.0, (5.0, 5.0)), viridis(0.5));
        assert_eq!(palette(0), palette(10));
        assert_ne!(palette(0), palette(1));
    }

    #[test]
    fn the_range_is_the_given_one_else_the_finite_extremes() {
        let p = [Vec3::zeros(); 3];
        let s = [2.0, f64::NAN, -1.0];
        let scalar = Item {
            shape: Shape::Points(&p),
            paint: Paint::Scalar(&s),
        };
        let solid = Item {
            shape: Shape::Points(&p),
            paint: Paint::Solid([0; 3]),
        };
        assert_eq!(scalar_range(&[solid], None), None);
        assert_eq!(scalar_range(&[solid, scalar], None), Some((-1.0, 2.0)));
        assert_eq!(scalar_range(&[scalar], Some((0.0, 9.0))), Some((0.0, 9.0)));
    }
}
