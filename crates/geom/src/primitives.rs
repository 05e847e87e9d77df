//! Built-in closed manifold meshes (sphere, cube, cylinder, cone, torus, triangular prism) and
//! the checks that a mesh is closed.
//!
//! Every shape is a surface of revolution about `z` swept from a profile `(ρ, z)` (top to
//! bottom), with the radius at angle `θ` scaled by the polar equation of a regular `n`-gon for the
//! polygonal prisms, `ρ_n(θ) = cos(π/n) / cos((θ mod 2π/n) − π/n)`, so one generator gives them
//! all. Sizes: the shapes fill `[-1, 1]³` (the torus: major radius 0.7, tube radius 0.3, so
//! `[-1, 1]² × [-0.3, 0.3]`; the prism: an equilateral triangle of circumradius 1). Triangles are
//! counter-clockwise seen from outside, profile ends with `ρ = 0` are single pole vertices.

use std::collections::HashMap;
use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

use crate::error::GeomError;
use crate::{TriMesh, Vec3};

/// A built-in shape, named as in `builtin:NAME`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// Unit sphere (UV sphere, poles on `z`).
    Sphere,
    /// The cube `[-1, 1]³`.
    Cube,
    /// Cylinder of radius 1 along `z`, `z ∈ [-1, 1]`.
    Cylinder,
    /// Cone with base radius 1 at `z = -1` and apex at `z = 1`.
    Cone,
    /// Torus about `z`: major radius 0.7, tube radius 0.3.
    Torus,
    /// Prism over an equilateral triangle of circumradius 1 (a corner on `+x`), `z ∈ [-1, 1]`.
    TriPrism,
}

impl Primitive {
    /// Every built-in shape.
    pub const ALL: [Primitive; 6] = [
        Primitive::Sphere,
        Primitive::Cube,
        Primitive::Cylinder,
        Primitive::Cone,
        Primitive::Torus,
        Primitive::TriPrism,
    ];

    /// The resolution used when none is given.
    pub const DEFAULT_RESOLUTION: usize = 32;

    /// The name used in `builtin:NAME`.
    pub fn name(self) -> &'static str {
        match self {
            Primitive::Sphere => "sphere",
            Primitive::Cube => "cube",
            Primitive::Cylinder => "cylinder",
            Primitive::Cone => "cone",
            Primitive::Torus => "torus",
            Primitive::TriPrism => "tri-prism",
        }
    }

    /// The mesh at resolution `res` (segments around `z`, rounded up to a multiple of the sides of
    /// a polygonal prism; about `res / 2` steps along the profile), `res ∈ [3, 4096]`.
    pub fn mesh(self, res: usize) -> Result<TriMesh, GeomError> {
        if !(3..=4096).contains(&res) {
            return Err(GeomError::Degenerate {
                what: format!("builtin:{}", self.name()),
                message: format!("resolution {res} is outside [3, 4096]"),
            });
        }
        let half = (res / 2).max(2);
        let steps = |n: usize, from: [f64; 2], to: [f64; 2]| {
            (1..=n).map(move |k| {
                let t = k as f64 / n as f64;
                [
                    from[0] + t * (to[0] - from[0]),
                    from[1] + t * (to[1] - from[1]),
                ]
            })
        };
        let round = |sides: usize| res.div_ceil(sides) * sides;
        // Profiles from the top pole (or a point) downward.
        // A prism profile: cap rings, `m` steps down the side, cap rings.
        let prism = |m: usize| {
            let caps = m.div_ceil(2).max(1);
            let mut p = vec![[0.0, 1.0]];
            p.extend(steps(caps, [0.0, 1.0], [1.0, 1.0]));
            p.extend(steps(m.max(2), [1.0, 1.0], [1.0, -1.0]));
            p.extend(steps(caps, [1.0, -1.0], [0.0, -1.0]));
            p
        };
        let mesh = match self {
            Primitive::Sphere => {
                let p: Vec<[f64; 2]> = (0..=half)
                    .map(|k| {
                        let a = PI * k as f64 / half as f64;
                        [if k == 0 || k == half { 0.0 } else { a.sin() }, a.cos()]
                    })
                    .collect();
                lathe(&p, false, res, |_| 1.0)
            }
            Primitive::Cylinder => lathe(&prism(half), false, res, |_| 1.0),
            Primitive::Cone => {
                let caps = half.div_ceil(2).max(1);
                let mut p = vec![[0.0, 1.0]];
                p.extend(steps(half, [0.0, 1.0], [1.0, -1.0]));
                p.extend(steps(caps, [1.0, -1.0], [0.0, -1.0]));
                lathe(&p, false, res, |_| 1.0)
            }
            Primitive::Torus => {
                let p: Vec<[f64; 2]> = (0..res)
                    .map(|k| -TAU * k as f64 / res as f64)
                    .map(|a| [0.7 + 0.3 * a.cos(), 0.3 * a.sin()])
                    .collect();
                lathe(&p, true, res, |_| 1.0)
            }
            Primitive::Cube => {
                // A square of circumradius √2 with corners on the axes, turned by 45°.
                let segs = round(4);
                let mut mesh = lathe(&prism(segs / 4), false, segs, |t| {
                    2f64.sqrt() * polygon_radius(4, t)
                });
                let rot = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), PI / 4.0);
                mesh.vertices.iter_mut().for_each(|v| *v = rot * *v);
                mesh
            }
            Primitive::TriPrism => {
                let segs = round(3);
                lathe(&prism(segs / 3), false, segs, |t| polygon_radius(3, t))
            }
        };
        Ok(mesh)
    }
}

impl fmt::Display for Primitive {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Primitive {
    type Err = GeomError;

    fn from_str(s: &str) -> Result<Self, GeomError> {
        Primitive::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| GeomError::Degenerate {
                what: format!("builtin:{s}"),
                message: format!(
                    "unknown built-in shape; choose one of {}",
                    Primitive::ALL.map(Primitive::name).join(", ")
                ),
            })
    }
}

/// Polar radius of the regular `n`-gon of circumradius 1 with a corner at angle 0.
fn polygon_radius(n: usize, theta: f64) -> f64 {
    let sector = TAU / n as f64;
    (PI / n as f64).cos() / (theta.rem_euclid(sector) - sector / 2.0).cos()
}

/// Sweeps `profile` (`(ρ, z)` pairs, top to bottom) about `z` in `segments` steps, the radius at
/// angle `θ` scaled by `radius(θ)`. A profile end with `ρ = 0` becomes a single pole vertex;
/// `closed` joins the last profile point back to the first (torus).
fn lathe(
    profile: &[[f64; 2]],
    closed: bool,
    segments: usize,
    radius: impl Fn(f64) -> f64,
) -> TriMesh {
    let angles: Vec<f64> = (0..segments)
        .map(|s| TAU * s as f64 / segments as f64)
        .collect();
    let mut vertices = Vec::new();
    // rings[k][s]: vertex index of profile point k at segment s.
    let mut rings: Vec<Vec<u32>> = Vec::with_capacity(profile.len());
    for &[rho, z] in profile {
        if rho == 0.0 {
            rings.push(vec![vertices.len() as u32; segments]);
            vertices.push(Vec3::new(0.0, 0.0, z));
        } else {
            let first = vertices.len() as u32;
            vertices.extend(angles.iter().map(|&t| {
                let r = rho * radius(t);
                Vec3::new(r * t.cos(), r * t.sin(), z)
            }));
            rings.push((0..segments as u32).map(|s| first + s).collect());
        }
    }
    let bands = if closed {
        profile.len()
    } else {
        profile.len() - 1
    };
    let mut triangles = Vec::new();
    for k in 0..bands {
        let (top, bottom) = (&rings[k], &rings[(k + 1) % profile.len()]);
        for s in 0..segments {
            let s1 = (s + 1) % segments;
            // Quad A (top, s), B (top, s1), C (bottom, s1), D (bottom, s): CCW from outside is
            // A → D → C → B; drop the halves that collapse at a pole.
            let (a, b, c, d) = (top[s], top[s1], bottom[s1], bottom[s]);
            if a != b || c != d {
                if c != d {
                    triangles.push([a, d, c]);
                }
                if a != b {
                    triangles.push([a, c, b]);
                }
            }
        }
    }
    TriMesh::new(vertices, triangles)
}

/// Whether `mesh` is a closed, consistently oriented 2-manifold (watertight): no triangle repeats
/// a vertex, and every directed edge `a → b` occurs exactly once with its reverse `b → a` also
/// occurring exactly once.
pub fn is_watertight(mesh: &TriMesh) -> bool {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * mesh.triangles.len());
    for t in &mesh.triangles {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return false;
        }
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    !mesh.triangles.is_empty()
        && directed
            .iter()
            .all(|(&(a, b), &n)| n == 1 && directed.get(&(b, a)) == Some(&1))
}

/// Signed volume `Σ_t (a_t · (b_t × c_t)) / 6` enclosed by a closed mesh (positive when the
/// triangles are counter-clockwise seen from outside).
pub fn signed_volume(mesh: &TriMesh) -> f64 {
    (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            a.dot(&b.cross(&c))
        })
        .sum::<f64>()
        / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn every_shape_is_closed_and_outward() {
        for p in Primitive::ALL {
            for res in [3, 8, 33] {
                let m = p.mesh(res).unwrap();
                m.validate(p.name()).unwrap();
                assert!(is_watertight(&m), "{p} at {res}");
                assert!(signed_volume(&m) > 0.0, "{p} at {res} is inside out");
                // Euler characteristic: 2 for the sphere-like shapes, 0 for the torus.
                let edges = 3 * m.triangles.len() / 2;
                let chi = m.vertices.len() as i64 - edges as i64 + m.triangles.len() as i64;
                assert_eq!(
                    chi,
                    if p == Primitive::Torus { 0 } else { 2 },
                    "{p} at {res}"
                );
            }
        }
    }

    #[test]
    fn volumes_match_closed_forms() {
        let v = |p: Primitive, res| signed_volume(&p.mesh(res).unwrap());
        // Flat-faced shapes are exact at any resolution.
        assert_relative_eq!(v(Primitive::Cube, 5), 8.0, epsilon = 1e-12);
        let tri_area = 3.0 * 3f64.sqrt() / 4.0;
        assert_relative_eq!(v(Primitive::TriPrism, 7), 2.0 * tri_area, epsilon = 1e-12);
        // Curved ones converge to the smooth volume as O(1/res²).
        assert_relative_eq!(
            v(Primitive::Sphere, 256),
            4.0 / 3.0 * PI,
            max_relative = 1e-3
        );
        assert_relative_eq!(v(Primitive::Cylinder, 256), 2.0 * PI, max_relative = 1e-3);
        assert_relative_eq!(v(Primitive::Cone, 256), 2.0 * PI / 3.0, max_relative = 1e-3);
        assert_relative_eq!(
            v(Primitive::Torus, 256),
            2.0 * PI * PI * 0.7 * 0.09,
            max_relative = 1e-3
        );
    }

    #[test]
    fn bounds_and_names() {
        let (lo, hi) = Primitive::Cube.mesh(8).unwrap().bounds().unwrap();
        assert!((lo - Vec3::new(-1.0, -1.0, -1.0)).norm() < 1e-12, "{lo:?}");
        assert!((hi - Vec3::new(1.0, 1.0, 1.0)).norm() < 1e-12, "{hi:?}");
        for p in Primitive::ALL {
            assert_eq!(p.name().parse::<Primitive>().unwrap(), p);
        }
        assert!("teapot".parse::<Primitive>().is_err());
        assert!(Primitive::Sphere.mesh(2).is_err());
    }

    #[test]
    fn open_or_flipped_meshes_are_not_watertight() {
        let mut m = Primitive::Sphere.mesh(8).unwrap();
        assert!(is_watertight(&m));
        m.triangles.pop();
        assert!(!is_watertight(&m));
        let mut m = Primitive::Cube.mesh(4).unwrap();
        m.triangles[0].swap(0, 1);
        assert!(!is_watertight(&m));
    }
}
