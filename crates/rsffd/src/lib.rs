//! Ruled-surface free-form deformation (RS-FFD) of timbers and their constrained non-rigid
//! assembly, after "Virtual Restoration of Ancient Wooden Ships Through Non-rigid 3D Shape Assembly
//! with Ruled-Surface FFD" (cited as `[RS-FFD, Eq. N]`; Sect. 3–4).
//!
//! A scanned timber is embedded in a ruled surface `r(β, γ) = d(β) + γ g(β)` [RS-FFD, Eq. 1]: a
//! B-spline directrix `d` fitted to the cloud's medial skeleton plus a generator `g` along the
//! timber's width. Moving the directrix's control points, twisting the generator and scaling
//! anisotropically deforms the timber. Where the paper is loose, docs/design.md records the
//! defaults and the evidence.
//!
//! Modules, in pipeline order:
//! 1. [`project`]: the assembly project file (TOML: parameters, components, correspondences, the
//!    `[sweep]` grid), checked against [`ranges`] (the accepted range of every option and key).
//! 2. [`fit`]: the rest ruled surface of a cloud ([`ruled`]: directrix, generator, frames, rest
//!    length; [`file`](mod@file): its JSON form).
//! 3. [`embed`]: a cloud's foot-point parameters and local coordinates, once [Eq. 7].
//! 4. [`deform`]: deformation by control points, twist and anisotropy [Eq. 8–11] ([`twist`],
//!    [`carry`]); [`derivative`]: its exact derivatives with respect to the parameters;
//!    [`edit`]: parameters edited by moves, twists and a length factor.
//! 5. [`constraints`]: the physical constraint terms (total and uniform elasticity, bending,
//!    Eq. 14–21) as least-squares residuals with their exact Jacobian; [`euler`]: the Euler
//!    angles of Eq. 16.
//! 6. [`lm`]: Levenberg–Marquardt (after MINPACK's `lmder`) for problems with sparse rows.
//! 7. [`assembly`]: the non-rigid assembly of many timbers (Sect. 4): solver frame, pair checks
//!    and proposals, overlap rounds, the solve, what the data do not determine, the report.
//! 8. [`flatten`]: straightening a timber's directrix (Exp. 2); [`compare`]: point-by-point
//!    distances between two sets of clouds.
//!
//! [`error`] holds the crate's error type [`RsffdError`].
//!
//! One timber, fitted, embedded and bent (its control points moved), keeps its points and
//! changes length as its directrix does:
//!
//! ```
//! use ffdkit_geom::Vec3;
//! use ffdkit_rsffd::deform::DeformedModel;
//! use ffdkit_rsffd::embed::embed;
//! use ffdkit_rsffd::fit::FitSettings;
//! use ffdkit_rsffd::ruled::RuledSurface;
//!
//! // A 4 m × 0.3 m × 0.05 m plank along x, sampled on a grid.
//! let mut points = Vec::new();
//! for i in 0..200 {
//!     for j in 0..7 {
//!         for k in 0..3 {
//!             points.push(Vec3::new(0.02 * i as f64, 0.05 * j as f64 - 0.15, 0.025 * k as f64 - 0.025));
//!         }
//!     }
//! }
//! let ruled = RuledSurface::fit(&points, &FitSettings::default())?;
//! let embedding = embed(&ruled, &points);
//! let mut params = ruled.rest_params();
//! // At rest nothing moves.
//! let rest = DeformedModel::new(&ruled, &params)?.deform(&embedding);
//! let worst = rest.iter().zip(&points).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
//! assert!(worst < 1e-6, "{worst}");
//! // Lift the middle control points by 0.1 m: the plank bends and its middle rises.
//! let n = params.control_points.len();
//! for q in &mut params.control_points[1..n - 1] {
//!     q.z += 0.1;
//! }
//! let bent = DeformedModel::new(&ruled, &params)?;
//! let moved = bent.deform(&embedding);
//! let middle = points.iter().position(|p| (p.x - 2.0).abs() < 0.011).unwrap();
//! assert!(moved[middle].z - points[middle].z > 0.05);
//! assert!(bent.length() > ruled.length());
//! # Ok::<(), ffdkit_rsffd::RsffdError>(())
//! ```

pub mod assembly;
pub mod carry;
pub mod compare;
pub mod constraints;
pub mod deform;
pub mod derivative;
pub mod edit;
pub mod embed;
pub mod error;
pub mod euler;
pub mod file;
pub mod fit;
pub mod flatten;
pub mod lm;
pub mod project;
pub mod ranges;
pub mod ruled;
pub mod twist;

pub use error::RsffdError;
