//! Cameras of the still pictures: named views, orthographic view frames, and the fit of a
//! scene's projected bounds into the image.
//!
//! Camera frame: `d` = the unit view direction (from the eye into the scene), `r = d × up`
//! normalised, `u = r × d`. A point `p` lands at `(p·r, p·u)` on the image plane with depth `p·d`
//! (smaller is nearer).

use std::fmt;

use anyhow::{Result, bail};
use ffdkit_geom::{Vec2, Vec3};

/// A named view. The world's `+z` is up, except for [`Preset::Top`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Preset {
    /// From `−y` looking along `+y`, `+z` up.
    Front,
    /// From `+z` looking down along `−z`, `+y` up.
    Top,
    /// From `(+1, −1, +0.8)` towards the origin, `+z` up.
    ThreeQuarter,
}

impl Preset {
    /// The name used in figure names and captions.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Front => "front",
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
            Preset::Top => (-Vec3::z(), Vec3::y()),
            Preset::ThreeQuarter => (Vec3::new(-1.0, 1.0, -0.8), Vec3::z()),
        };
        View::along(d, up).expect("presets are valid views")
    }

    /// A view along `direction` (any length) with `up` made orthogonal to it (Gram–Schmidt).
    /// When `up` is (nearly) parallel to `direction`, the world axis least aligned with it is used.
    ///
    /// # Errors
    /// When `direction` is zero or not finite.
    pub fn along(direction: Vec3, up: Vec3) -> Result<View> {
        let n = direction.norm();
        if !(n.is_finite() && n > 0.0) {
            bail!(
                "view direction {direction:?}: a view direction must be a finite non-zero vector"
            );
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
    pub fn frame(&self) -> (Vec3, Vec3, Vec3) {
        let r = self.direction.cross(&self.up);
        (r, self.up, self.direction)
    }
}

/// Image-plane to pixel mapping: `q ↦ c + s·(q − m)`, one scale `s` for both axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    scale: f64,
    mid: Vec2,
    centre: Vec2,
}

impl Fit {
    /// Fits the bounds of `positions` projected on `(r, u)` into `[margin, width − margin] ×
    /// [margin, height − margin]` pixels.
    ///
    /// # Errors
    /// When the margin leaves less than one pixel of drawing area.
    pub fn new<'a>(
        positions: impl Iterator<Item = &'a Vec3>,
        (r, u): (Vec3, Vec3),
        width: f64,
        height: f64,
        margin: f64,
    ) -> Result<Fit> {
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
            bail!(
                "render: a {width}×{height} drawing area leaves no room inside a {margin:.1}-pixel margin"
            );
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

    /// The pixel coordinates of image-plane point `q`.
    pub fn to_pixels(&self, q: Vec2) -> Vec2 {
        self.centre + self.scale * (q - self.mid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_are_right_handed_frames_and_bad_directions_are_errors() {
        assert!(View::along(Vec3::zeros(), Vec3::z()).is_err());
        assert!(View::along(Vec3::new(f64::NAN, 0.0, 1.0), Vec3::z()).is_err());
        // Up parallel to the view: another up is chosen, orthogonal to it.
        let v = View::along(Vec3::z(), Vec3::z()).unwrap();
        assert!(v.up.dot(&v.direction).abs() < 1e-12);
        for p in [Preset::Front, Preset::Top, Preset::ThreeQuarter] {
            let (r, u, d) = View::preset(p).frame();
            assert!(
                (r.cross(&u) + d).norm() < 1e-12,
                "{p}: frame not right-handed"
            );
            assert!((r.norm() - 1.0).abs() < 1e-12 && r.dot(&u).abs() < 1e-12);
        }
        assert_eq!(Preset::ThreeQuarter.to_string(), "three-quarter");
    }

    #[test]
    fn a_fit_maps_the_bounds_onto_the_margins_with_one_scale() {
        // Bounds x ∈ [0, 4], y ∈ [0, 1] into 100 × 100 less 10 px: the wider axis sets the
        // scale, 80 / 4 = 20 px per unit, centred on (50, 50).
        let pts = [Vec3::new(0.0, 0.0, 7.0), Vec3::new(4.0, 1.0, -3.0)];
        let fit = Fit::new(pts.iter(), (Vec3::x(), Vec3::y()), 100.0, 100.0, 10.0).unwrap();
        assert_eq!(fit.to_pixels(Vec2::new(0.0, 0.0)), Vec2::new(10.0, 40.0));
        assert_eq!(fit.to_pixels(Vec2::new(4.0, 1.0)), Vec2::new(90.0, 60.0));
        assert!(Fit::new(pts.iter(), (Vec3::x(), Vec3::y()), 20.0, 100.0, 10.0).is_err());
    }
}
