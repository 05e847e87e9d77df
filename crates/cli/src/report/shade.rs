//! Shading of the still pictures' triangles: two-sided Lambert (scans have no reliable winding),
//! `I = a + (1 − a)·|n·l|` with ambient `a = 0.25` and a light `l` from the viewer's upper left.

use ffdkit_geom::Vec3;

use super::colour::on_map;
use super::render::{Item, Paint, Shape};

/// Ambient term of the Lambert shading.
const AMBIENT: f64 = 0.25;

/// The light of a camera frame `(r, u, d)`: from the viewer (`−d`), above (`u`) and to the left
/// (`−r`).
pub fn light((r, u, d): (Vec3, Vec3, Vec3)) -> Vec3 {
    (-d + 0.5 * u - 0.35 * r).normalize()
}

/// `colour` lit by `light` on a face of normal `n` (any length; a zero normal is unlit).
pub fn lambert(colour: [u8; 3], n: Vec3, light: &Vec3) -> [u8; 3] {
    let cos = if n.norm() > 0.0 {
        n.normalize().dot(light).abs()
    } else {
        1.0
    };
    let f = AMBIENT + (1.0 - AMBIENT) * cos;
    colour.map(|c| (c as f64 * f).round() as u8)
}

/// The colour of primitive `local` of `item` at barycentric `bary`: points take their colour as
/// it is, triangles are lit by `light`. `range` is the scene's scalar range (given whenever an
/// item is coloured by scalar).
pub fn shade(
    item: &Item,
    local: usize,
    bary: [f64; 3],
    range: Option<(f64, f64)>,
    light: &Vec3,
) -> [u8; 3] {
    let to_colour = |v: f64| on_map(v, range.expect("a scalar item implies a range"));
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
            let [a, b, c] = tri.map(|i| m.vertices[i]);
            lambert(base, (b - a).cross(&(c - a)), light)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambert_runs_from_ambient_to_full_on_both_sides() {
        let l = Vec3::z();
        assert_eq!(
            lambert([200, 100, 0], Vec3::new(0.0, 0.0, 3.0), &l),
            [200, 100, 0]
        );
        assert_eq!(lambert([200, 100, 0], -Vec3::z(), &l), [200, 100, 0]);
        assert_eq!(lambert([200, 100, 0], Vec3::x(), &l), [50, 25, 0]);
        // 60° off the light: 0.25 + 0.75 · 0.5 = 0.625.
        let n = Vec3::new(3f64.sqrt(), 0.0, 1.0);
        assert_eq!(lambert([200, 100, 0], n, &l), [125, 63, 0]);
        assert_eq!(lambert([200, 100, 0], Vec3::zeros(), &l), [200, 100, 0]);
        let (r, u, d) = (Vec3::x(), Vec3::y(), -Vec3::z());
        let k = light((r, u, d));
        assert!((k.norm() - 1.0).abs() < 1e-12 && k.z > 0.0 && k.y > 0.0 && k.x < 0.0);
    }
}
