//! Synthetic timbers for ffdkit's tests, benchmarks and demos (not published): planks bent along
//! a curve, twisted, sampled on their faces with noise and missing patches, together with their
//! ground truth; [`boat`]: a hull of such planks with correspondences, written as an assembly
//! project that `ffdkit_rsffd::project::Project` reads; [`fidelity`]: a restoration of such a
//! boat measured against its truth.
//!
//! Its own crate so that the random generators (`rand`, `rand_chacha`, `rand_distr`) are not
//! runtime dependencies of the libraries; `ffdkit-rsffd` and `ffdkit-geom` take it as a
//! dev-dependency only.
//!
//! A [`PlankShape`] (centreline + twist + frame; its documentation gives the frame
//! convention) places *flat local coordinates* `(x along, y across, z through)` in world space.
//! [`sample_plank`] draws points on the flat plank's faces, removes the hole patches, adds noise
//! in local coordinates and places them. Because the per-point local coordinates are returned,
//! the same points, in the same order, can be placed by any other shape (a distorted state and
//! the truth, say) with [`PlankShape::place`].
//!
//! ```
//! use ffdkit_synth::{sample_plank, Bend, PlankDims, PlankShape, SampleOptions, Twist};
//! let dims = PlankDims { length: 4.0, width: 0.3, thickness: 0.04 };
//! let bent = PlankShape::new(dims, Bend::Arc { sagitta: 0.2 }, Twist::Linear { total: 0.1 })?;
//! let plank = sample_plank(bent, &SampleOptions { density: 500.0, ..SampleOptions::default() })?;
//! assert_eq!(plank.points.len(), 600); // 500 points/m² on the 4 m × 0.3 m outer face
//! let flat = PlankShape::new(dims, Bend::Straight, Twist::None)?;
//! let same_points_flat = flat.place(&plank.local);
//! assert_eq!(same_points_flat.len(), plank.points.len());
//! # Ok::<(), ffdkit_synth::SynthError>(())
//! ```

pub mod boat;
mod centreline;
pub mod cut;
mod error;
pub mod fidelity;
mod plank;

pub use error::SynthError;
pub use plank::{Bend, Frame, PlankDims, PlankShape, Twist};

use ffdkit_geom::Vec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Which faces of the plank are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Faces {
    /// The outer face `z = +T/2` only (the convex side for a positive sagitta), as a scan of a
    /// plank lying in a boat would see it.
    #[default]
    Outer,
    /// All six faces: outer and inner (`z = ±T/2`), both edges (`y = ±W/2`), both ends
    /// (`x = 0, L`).
    All,
}

/// How [`sample_plank`] draws the points.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleOptions {
    /// Faces sampled (default [`Faces::Outer`]).
    pub faces: Faces,
    /// Points per unit area of the *flat* faces (points/m² for metres; default 2 000). Each
    /// face gets `round(density · area)` uniformly random points before the holes are cut.
    pub density: f64,
    /// Standard deviation `σ` of the isotropic Gaussian noise added to every point's local
    /// coordinates, in length units (default 0: no noise).
    pub noise: f64,
    /// Number of missing patches (default 0).
    pub holes: usize,
    /// Radius of each missing patch, in length units: every point within this distance (in flat
    /// local coordinates) of a patch centre is removed (default 0.05).
    pub hole_radius: f64,
    /// Seed of the random generator (`ChaCha8Rng::seed_from_u64`); default 0.
    pub seed: u64,
}

impl Default for SampleOptions {
    fn default() -> Self {
        SampleOptions {
            faces: Faces::Outer,
            density: 2000.0,
            noise: 0.0,
            holes: 0,
            hole_radius: 0.05,
            seed: 0,
        }
    }
}

/// A sampled synthetic plank and its ground truth. `points[i] == shape.place_point(&local[i])`.
#[derive(Debug, Clone)]
pub struct SyntheticPlank {
    /// The true shape: its [`PlankShape::directrix`] is the true directrix and its
    /// [`PlankShape::generators`] the true generator along it.
    pub shape: PlankShape,
    /// World positions of the points, `n`.
    pub points: Vec<Vec3>,
    /// Flat local coordinates `(x, y, z)` of the points including the noise, `n`.
    pub local: Vec<Vec3>,
    /// Flat local coordinates of the points on the faces, before the noise, `n`.
    pub surface_local: Vec<Vec3>,
    /// Flat local coordinates of the hole-patch centres (on the sampled faces), `holes`.
    pub hole_centres: Vec<Vec3>,
}

/// A rectangle `corner + a·edge_a + b·edge_b`, `a, b ∈ [0, 1]`, in flat local coordinates.
struct Face {
    corner: Vec3,
    edge_a: Vec3,
    edge_b: Vec3,
}

impl Face {
    fn area(&self) -> f64 {
        self.edge_a.cross(&self.edge_b).norm()
    }

    fn point(&self, rng: &mut ChaCha8Rng) -> Vec3 {
        let a: f64 = rng.random();
        let b: f64 = rng.random();
        self.corner + a * self.edge_a + b * self.edge_b
    }
}

/// The sampled faces of a plank of size `d`.
fn faces(d: PlankDims, which: Faces) -> Vec<Face> {
    let (l, w, t) = (d.length, d.width, d.thickness);
    let face = |corner: [f64; 3], a: [f64; 3], b: [f64; 3]| Face {
        corner: Vec3::from(corner),
        edge_a: Vec3::from(a),
        edge_b: Vec3::from(b),
    };
    let outer = face([0.0, -w / 2.0, t / 2.0], [l, 0.0, 0.0], [0.0, w, 0.0]);
    match which {
        Faces::Outer => vec![outer],
        Faces::All => vec![
            outer,
            face([0.0, -w / 2.0, -t / 2.0], [l, 0.0, 0.0], [0.0, w, 0.0]),
            face([0.0, w / 2.0, -t / 2.0], [l, 0.0, 0.0], [0.0, 0.0, t]),
            face([0.0, -w / 2.0, -t / 2.0], [l, 0.0, 0.0], [0.0, 0.0, t]),
            face([0.0, -w / 2.0, -t / 2.0], [0.0, w, 0.0], [0.0, 0.0, t]),
            face([l, -w / 2.0, -t / 2.0], [0.0, w, 0.0], [0.0, 0.0, t]),
        ],
    }
}

/// Most points [`sample_plank`] will draw (a guard against a mistyped density).
pub const MAX_SAMPLES: usize = 50_000_000;

/// Samples `shape` as `opts` says (seeded, deterministic).
///
/// Steps, all in flat local coordinates: draw `opts.holes` patch centres uniformly on the
/// sampled faces (area-weighted); draw `round(density · area)` uniform points per face, in the
/// face order of [`Faces`]; drop those within `hole_radius` of a centre; add `N(0, σ² I)` noise;
/// place with [`PlankShape::place`].
///
/// # Errors
/// [`SynthError::InvalidParameter`] for a density that is not positive and finite or that asks
/// for more than [`MAX_SAMPLES`] points, a negative or non-finite noise or hole radius.
pub fn sample_plank(shape: PlankShape, opts: &SampleOptions) -> Result<SyntheticPlank, SynthError> {
    if !(opts.density.is_finite() && opts.density > 0.0) {
        return Err(SynthError::invalid(
            "sampling density",
            opts.density,
            "must be a positive finite number of points per unit area",
        ));
    }
    for (name, value) in [
        ("noise sigma", opts.noise),
        ("hole radius", opts.hole_radius),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(SynthError::invalid(name, value, "must be finite and ≥ 0"));
        }
    }
    let faces = faces(shape.dims(), opts.faces);
    let counts: Vec<f64> = faces
        .iter()
        .map(|f| (opts.density * f.area()).round())
        .collect();
    let total: f64 = counts.iter().sum();
    if total > MAX_SAMPLES as f64 {
        return Err(SynthError::invalid(
            "sampling density",
            opts.density,
            format!("asks for {total} points, more than {MAX_SAMPLES}: lower it"),
        ));
    }

    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let area: f64 = faces.iter().map(Face::area).sum();
    let hole_centres: Vec<Vec3> = (0..opts.holes)
        .map(|_| {
            let mut pick = rng.random::<f64>() * area;
            let face = faces
                .iter()
                .find(|f| {
                    pick -= f.area();
                    pick < 0.0
                })
                .unwrap_or(&faces[faces.len() - 1]);
            face.point(&mut rng)
        })
        .collect();

    let mut surface_local = Vec::with_capacity(total as usize);
    for (face, &count) in faces.iter().zip(&counts) {
        for _ in 0..count as usize {
            let p = face.point(&mut rng);
            if hole_centres
                .iter()
                .all(|c| (p - c).norm() > opts.hole_radius)
            {
                surface_local.push(p);
            }
        }
    }
    let local: Vec<Vec3> = if opts.noise > 0.0 {
        surface_local
            .iter()
            .map(|p| {
                let e = Vec3::from_fn(|_, _| rng.sample::<f64, _>(StandardNormal));
                p + opts.noise * e
            })
            .collect()
    } else {
        surface_local.clone()
    };
    let points = shape.place(&local);
    Ok(SyntheticPlank {
        shape,
        points,
        local,
        surface_local,
        hole_centres,
    })
}

/// A plank of size `dims` bent on a circular arc of `sagitta` and twisted linearly by `twist`
/// radians from end to end, sampled as `opts` says: [`sample_plank`] of
/// `PlankShape::new(dims, Bend::Arc { sagitta }, Twist::Linear { total: twist })`. The planks
/// of the benchmarks and the CLI tests are made so.
///
/// # Errors
/// Those of [`PlankShape::new`] and [`sample_plank`].
pub fn sample_arc_plank(
    dims: PlankDims,
    sagitta: f64,
    twist: f64,
    opts: &SampleOptions,
) -> Result<SyntheticPlank, SynthError> {
    let shape = PlankShape::new(dims, Bend::Arc { sagitta }, Twist::Linear { total: twist })?;
    sample_plank(shape, opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const DIMS: PlankDims = PlankDims {
        length: 6.0,
        width: 0.4,
        thickness: 0.05,
    };

    fn bent() -> PlankShape {
        PlankShape::new(
            DIMS,
            Bend::Arc { sagitta: 0.4 },
            Twist::Linear { total: 0.3 },
        )
        .unwrap()
    }

    #[test]
    fn outer_face_points_lie_on_it_and_are_placed_by_the_shape() {
        let opts = SampleOptions {
            density: 1000.0,
            ..SampleOptions::default()
        };
        let plank = sample_plank(bent(), &opts).unwrap();
        assert_eq!(plank.points.len(), 2400);
        assert_eq!(plank.local, plank.surface_local);
        for (p, l) in plank.points.iter().zip(&plank.local) {
            assert_relative_eq!(l.z, 0.025, epsilon = 1e-15);
            assert!((0.0..=6.0).contains(&l.x) && l.y.abs() <= 0.2);
            // The world point is `frame.origin + y·width + z·thickness`, independently recomputed.
            let f = plank.shape.frame(l.x);
            let want = f.origin + l.y * f.width + 0.025 * f.thickness;
            assert!((p - want).norm() < 1e-12);
        }
    }

    #[test]
    fn all_faces_get_their_share() {
        let opts = SampleOptions {
            faces: Faces::All,
            density: 5000.0,
            ..SampleOptions::default()
        };
        let plank = sample_plank(bent(), &opts).unwrap();
        let (l, w, t) = (6.0, 0.4, 0.05);
        let on = |f: &dyn Fn(&Vec3) -> bool| plank.surface_local.iter().filter(|p| f(p)).count();
        let eps = 1e-12;
        assert_eq!(on(&|p| (p.z - t / 2.0).abs() < eps), 12_000);
        assert_eq!(on(&|p| (p.z + t / 2.0).abs() < eps), 12_000);
        assert_eq!(on(&|p| (p.y - w / 2.0).abs() < eps), 1500);
        assert_eq!(on(&|p| (p.y + w / 2.0).abs() < eps), 1500);
        assert_eq!(on(&|p| p.x.abs() < eps), 100);
        assert_eq!(on(&|p| (p.x - l).abs() < eps), 100);
        assert_eq!(plank.points.len(), 27_200);
    }

    #[test]
    fn noise_has_the_requested_statistics() {
        let sigma = 0.003;
        let opts = SampleOptions {
            density: 5000.0,
            noise: sigma,
            seed: 7,
            ..Default::default()
        };
        let plank = sample_plank(bent(), &opts).unwrap();
        let e: Vec<f64> = plank
            .local
            .iter()
            .zip(&plank.surface_local)
            .flat_map(|(a, b)| (a - b).iter().copied().collect::<Vec<_>>())
            .collect();
        let n = e.len() as f64;
        let mean = e.iter().sum::<f64>() / n;
        let var = e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        // Five standard errors: of the mean σ/√n, of the variance σ²·√(2/n).
        assert!(mean.abs() < 5.0 * sigma / n.sqrt(), "mean {mean}");
        assert!(
            (var / (sigma * sigma) - 1.0).abs() < 5.0 * (2.0 / n).sqrt(),
            "var {var}"
        );
        // Placed noise: distance of each world point from the outer face stays ~σ in z.
        let dz: f64 = plank
            .local
            .iter()
            .map(|l| (l.z - 0.025).powi(2))
            .sum::<f64>()
            / plank.local.len() as f64;
        assert_relative_eq!(dz.sqrt(), sigma, max_relative = 0.05);
    }

    #[test]
    fn hole_patches_are_empty() {
        let opts = SampleOptions {
            faces: Faces::All,
            density: 4000.0,
            holes: 5,
            hole_radius: 0.1,
            seed: 3,
            ..SampleOptions::default()
        };
        let plank = sample_plank(bent(), &opts).unwrap();
        let full = sample_plank(
            bent(),
            &SampleOptions {
                holes: 0,
                ..opts.clone()
            },
        )
        .unwrap();
        assert_eq!(plank.hole_centres.len(), 5);
        for c in &plank.hole_centres {
            assert!(plank.surface_local.iter().all(|p| (p - c).norm() > 0.1));
            // A centre lies on a face, so the full sampling has points near it.
            assert!(full.surface_local.iter().any(|p| (p - c).norm() < 0.05));
        }
        assert!(plank.points.len() < full.points.len());
    }

    #[test]
    fn the_seed_decides_everything() {
        let opts = SampleOptions {
            noise: 0.001,
            holes: 2,
            seed: 11,
            ..SampleOptions::default()
        };
        let a = sample_plank(bent(), &opts).unwrap();
        let b = sample_plank(bent(), &opts).unwrap();
        assert_eq!(a.points, b.points);
        assert_eq!(a.hole_centres, b.hole_centres);
        let c = sample_plank(bent(), &SampleOptions { seed: 12, ..opts }).unwrap();
        assert_ne!(a.points, c.points);
    }

    #[test]
    fn bad_options_are_refused() {
        let err = |o: SampleOptions| sample_plank(bent(), &o).unwrap_err().to_string();
        let d = SampleOptions::default();
        assert!(
            err(SampleOptions {
                density: 0.0,
                ..d.clone()
            })
            .contains("sampling density = 0")
        );
        assert!(
            err(SampleOptions {
                density: 1e12,
                ..d.clone()
            })
            .contains("lower it")
        );
        assert!(
            err(SampleOptions {
                noise: -1.0,
                ..d.clone()
            })
            .contains("noise sigma = -1")
        );
        assert!(
            err(SampleOptions {
                hole_radius: f64::NAN,
                ..d
            })
            .contains("hole radius = NaN")
        );
    }

    #[test]
    fn an_arc_plank_is_the_arc_shape_sampled() {
        let opts = SampleOptions {
            density: 300.0,
            noise: 0.001,
            holes: 2,
            seed: 9,
            ..SampleOptions::default()
        };
        let plank = sample_arc_plank(DIMS, 0.3, 0.2, &opts).unwrap();
        let shape = PlankShape::new(
            DIMS,
            Bend::Arc { sagitta: 0.3 },
            Twist::Linear { total: 0.2 },
        )
        .unwrap();
        let mid = shape.frame(DIMS.length / 2.0).origin;
        assert_eq!(plank.shape.frame(DIMS.length / 2.0).origin, mid);
        assert_relative_eq!(plank.shape.twist_angle(DIMS.length), 0.2, epsilon = 1e-12);
        assert_eq!(plank.points, sample_plank(shape, &opts).unwrap().points);
        assert!(sample_arc_plank(DIMS, 0.3, f64::NAN, &opts).is_err());
    }
}
