//! Orthographic views: direction parsing and image-plane frames.
//!
//! A view direction `d` points from the object towards the viewer (`+z` looks down on the `xy`
//! plane with `x` right and `y` up). A [`ViewFrame`] is the right-handed orthonormal frame
//! `(right, up, toward)`, `right × up = toward`; projecting a point gives its image-plane
//! coordinates `(p · right, p · up)`.

use std::fmt;

use ffdkit_geom::{TriMesh, Vec2, Vec3};

use crate::error::VdmError;

/// Largest `|V1 · V2|` accepted as orthogonal.
pub const ORTHOGONAL_TOLERANCE: f64 = 1e-9;

/// Reads `+x -x +y -y +z -z` (also without `+`) or `a,b,c`; returns the vector as given (not yet
/// normalised). `which` names the option in errors.
pub fn parse_view(text: &str, which: &'static str) -> Result<Vec3, VdmError> {
    let t = text.trim();
    let axis = |s: &str| match s {
        "x" => Some(Vec3::x()),
        "y" => Some(Vec3::y()),
        "z" => Some(Vec3::z()),
        _ => None,
    };
    let named = match t.strip_prefix('-') {
        Some(rest) => axis(rest).map(|v| -v),
        None => axis(t.strip_prefix('+').unwrap_or(t)),
    };
    if let Some(v) = named {
        return Ok(v);
    }
    let parts: Vec<f64> = t
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| VdmError::ViewSyntax {
            which,
            text: text.to_string(),
        })?;
    match parts[..] {
        [a, b, c] => Ok(Vec3::new(a, b, c)),
        _ => Err(VdmError::ViewSyntax {
            which,
            text: text.to_string(),
        }),
    }
}

/// The unit vector along `v`, or [`VdmError::ZeroView`].
fn unit(v: Vec3, which: &'static str) -> Result<Vec3, VdmError> {
    let n = v.norm();
    if !n.is_finite() || n < 1e-300 || !v.iter().all(|c| c.is_finite()) {
        return Err(VdmError::ZeroView {
            which,
            value: [v.x, v.y, v.z],
        });
    }
    Ok(v / n)
}

/// A right-handed orthonormal image frame: `right × up = toward`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewFrame {
    /// Image-plane horizontal axis.
    pub right: Vec3,
    /// Image-plane vertical axis.
    pub up: Vec3,
    /// Unit view direction, from the object towards the viewer.
    pub toward: Vec3,
}

impl ViewFrame {
    /// The frame looking along `dir` with `up` the world `z` projected into the image plane (world
    /// `y` when `dir` is along `z`): `right = normalise(up₀ × toward)`, `up = toward × right`.
    pub fn new(dir: Vec3, which: &'static str) -> Result<Self, VdmError> {
        let toward = unit(dir, which)?;
        let right = (default_up(toward).cross(&toward)).normalize();
        Ok(ViewFrame {
            right,
            up: toward.cross(&right),
            toward,
        })
    }

    /// Image-plane coordinates `(p · right, p · up)`.
    pub fn project(&self, p: &Vec3) -> Vec2 {
        Vec2::new(p.dot(&self.right), p.dot(&self.up))
    }

    /// Depth `p · toward` (larger is nearer the viewer).
    pub fn depth(&self, p: &Vec3) -> f64 {
        p.dot(&self.toward)
    }

    /// The world point with image coordinates `q` and depth `depth`.
    pub fn unproject(&self, q: Vec2, depth: f64) -> Vec3 {
        q.x * self.right + q.y * self.up + depth * self.toward
    }
}

impl fmt::Display for ViewFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = self.toward;
        for (axis, name) in [(Vec3::x(), "x"), (Vec3::y(), "y"), (Vec3::z(), "z")] {
            if (t - axis).norm() < 1e-12 {
                return write!(f, "+{name}");
            }
            if (t + axis).norm() < 1e-12 {
                return write!(f, "-{name}");
            }
        }
        write!(f, "{},{},{}", t.x, t.y, t.z)
    }
}

/// World `z`, or world `y` for views within 1e-6 of `±z`.
fn default_up(toward: Vec3) -> Vec3 {
    if toward.z.abs() > 1.0 - 1e-6 {
        Vec3::y()
    } else {
        Vec3::z()
    }
}

/// The two views of a view-dependent model, framed so that they share their vertical axis:
/// `up = ±normalise(V1 × V2)` (the sign that agrees with [`ViewFrame::new`]'s up for V1), and
/// each view's `right = up × toward`. For orthogonal views V1's `right` is `±V2`, so moving a point
/// along V1's `right` moves it along V2's line of sight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewPair {
    /// The base model's view (the output shows the target's silhouette from here).
    pub v1: ViewFrame,
    /// The target's view (the output keeps the base's silhouette from here).
    pub v2: ViewFrame,
    /// `V1 · V2` of the unit views.
    pub dot: f64,
}

impl ViewPair {
    /// Frames for views `d1`, `d2`. Errors on zero vectors, parallel views, and non-orthogonal
    /// views unless `allow_oblique`.
    pub fn new(d1: Vec3, d2: Vec3, allow_oblique: bool) -> Result<Self, VdmError> {
        let (w1, w2) = (unit(d1, "view1")?, unit(d2, "view2")?);
        let dot = w1.dot(&w2);
        let cross = w1.cross(&w2);
        if cross.norm() < 1e-6 {
            return Err(VdmError::ParallelViews { dot });
        }
        if dot.abs() > ORTHOGONAL_TOLERANCE && !allow_oblique {
            return Err(VdmError::NotOrthogonal {
                dot,
                angle_deg: dot.clamp(-1.0, 1.0).acos().to_degrees(),
            });
        }
        let mut up = cross.normalize();
        if up.dot(&default_up(w1)) < 0.0 {
            up = -up;
        }
        let frame = |toward: Vec3| ViewFrame {
            right: up.cross(&toward),
            up,
            toward,
        };
        Ok(ViewPair {
            v1: frame(w1),
            v2: frame(w2),
            dot,
        })
    }

    /// Whether the views are orthogonal within [`ORTHOGONAL_TOLERANCE`].
    pub fn is_orthogonal(&self) -> bool {
        self.dot.abs() <= ORTHOGONAL_TOLERANCE
    }
}

/// The shear `H = I − cot θ · V1 rᵀ` that maps two oblique views to orthogonal ones, `θ` the angle
/// between the unit views and `r` the unit component of V2 orthogonal to V1
/// (`V2 = cos θ V1 + sin θ r`). `H` moves points only along V1, so the view from V1 is unchanged,
/// and `H V2 = sin θ r`: lines along V2 become lines along `r`, so the silhouette from V2 becomes
/// the silhouette from `r` (stretched horizontally by `1 / sin θ`). A model built for the
/// orthogonal views `(V1, r)` from `H M` is mapped back by `H⁻¹ = I + cot θ · V1 rᵀ`. Identity for
/// orthogonal views.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shear {
    v1: Vec3,
    r: Vec3,
    /// `−cot θ` (0 for orthogonal views).
    c: f64,
}

impl Shear {
    /// The shear of the pair's views.
    pub fn between(pair: &ViewPair) -> Self {
        let (v1, v2) = (pair.v1.toward, pair.v2.toward);
        let perp = v2 - pair.dot * v1;
        let sin = perp.norm();
        let c = if pair.is_orthogonal() {
            0.0
        } else {
            -pair.dot / sin
        };
        Shear {
            v1,
            r: perp / sin,
            c,
        }
    }

    /// `r`, the orthogonal stand-in for V2.
    pub fn orthogonal_view2(&self) -> Vec3 {
        self.r
    }

    /// `H p` for every vertex of `m`.
    pub fn apply(&self, m: &TriMesh) -> TriMesh {
        self.moved(m, self.c)
    }

    /// `H⁻¹ p` for every vertex of `m`.
    pub fn invert(&self, m: &TriMesh) -> TriMesh {
        self.moved(m, -self.c)
    }

    fn moved(&self, m: &TriMesh, c: f64) -> TriMesh {
        // (H p)·r = p·r as r ⊥ V1, so the inverse just flips the sign of c.
        let vertices = m
            .vertices
            .iter()
            .map(|p| p + c * p.dot(&self.r) * self.v1)
            .collect();
        TriMesh::new(vertices, m.triangles.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn parses_axes_and_vectors() {
        assert_eq!(parse_view("+x", "view1").unwrap(), Vec3::x());
        assert_eq!(parse_view("-z", "view1").unwrap(), -Vec3::z());
        assert_eq!(parse_view("y", "view1").unwrap(), Vec3::y());
        assert_eq!(
            parse_view(" 1, 2 ,3", "view1").unwrap(),
            Vec3::new(1.0, 2.0, 3.0)
        );
        for bad in ["", "+w", "1,2", "1,2,3,4", "a,b,c"] {
            assert!(
                matches!(
                    parse_view(bad, "view2"),
                    Err(VdmError::ViewSyntax { which: "view2", .. })
                ),
                "{bad}"
            );
        }
    }

    #[test]
    fn frames_are_right_handed_and_familiar() {
        let f = ViewFrame::new(Vec3::z(), "v").unwrap();
        assert!(close(f.right, Vec3::x()) && close(f.up, Vec3::y()));
        let f = ViewFrame::new(Vec3::x(), "v").unwrap();
        assert!(close(f.right, Vec3::y()) && close(f.up, Vec3::z()));
        for d in [Vec3::new(1.0, -2.0, 0.5), -Vec3::z(), -Vec3::y()] {
            let f = ViewFrame::new(d, "v").unwrap();
            assert!(close(f.right.cross(&f.up), f.toward));
            let p = Vec3::new(0.3, -1.2, 2.5);
            assert!(close(f.unproject(f.project(&p), f.depth(&p)), p));
        }
        assert!(matches!(
            ViewFrame::new(Vec3::zeros(), "view1"),
            Err(VdmError::ZeroView { .. })
        ));
        assert!(matches!(
            ViewFrame::new(Vec3::new(f64::NAN, 0.0, 1.0), "view1"),
            Err(VdmError::ZeroView { .. })
        ));
        assert_eq!(ViewFrame::new(-Vec3::y(), "v").unwrap().to_string(), "-y");
    }

    #[test]
    fn pair_shares_the_up_axis() {
        let p = ViewPair::new(Vec3::z(), Vec3::x(), false).unwrap();
        assert!(close(p.v1.up, Vec3::y()) && close(p.v2.up, Vec3::y()));
        assert!(close(p.v1.right, Vec3::x()), "V1's right is along V2");
        assert!(close(p.v2.right, -Vec3::z()));
        for f in [p.v1, p.v2] {
            assert!(close(f.right.cross(&f.up), f.toward));
        }
        let e = ViewPair::new(Vec3::z(), Vec3::new(1.0, 0.0, 0.1), false).unwrap_err();
        assert!(matches!(e, VdmError::NotOrthogonal { .. }));
        assert!(ViewPair::new(Vec3::z(), Vec3::new(1.0, 0.0, 0.1), true).is_ok());
        assert!(matches!(
            ViewPair::new(Vec3::z(), -Vec3::z(), true),
            Err(VdmError::ParallelViews { .. })
        ));
    }
}
#[cfg(test)]
mod shear_tests {
    use super::*;

    #[test]
    fn shear_makes_views_orthogonal_and_keeps_v1() {
        for d2 in [
            Vec3::new(1.0, 0.0, 0.577),
            Vec3::new(0.5, 0.0, 0.866),
            Vec3::new(0.3, -0.8, -0.5),
        ] {
            let pair = ViewPair::new(Vec3::z(), d2, true).unwrap();
            let h = Shear::between(&pair);
            let r = h.orthogonal_view2();
            assert!(r.dot(&Vec3::z()).abs() < 1e-12 && (r.norm() - 1.0).abs() < 1e-12);
            let m = TriMesh::new(
                vec![Vec3::zeros(), pair.v2.toward, Vec3::new(0.3, 0.2, 0.1)],
                vec![[0, 1, 2]],
            );
            let s = h.apply(&m);
            // H V2 ∥ r, points move along V1 only, and H⁻¹ undoes H.
            assert!(
                s.vertices[1].cross(&r).norm() < 1e-12,
                "{:?}",
                s.vertices[1]
            );
            for (a, b) in m.vertices.iter().zip(&s.vertices) {
                assert!((a - b).cross(&Vec3::z()).norm() < 1e-12);
            }
            let back = h.invert(&s);
            for (a, b) in m.vertices.iter().zip(&back.vertices) {
                assert!((a - b).norm() < 1e-12);
            }
            ViewPair::new(Vec3::z(), r, false).unwrap();
        }
    }
}
