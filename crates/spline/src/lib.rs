//! B-spline bases, curves, tensor-product surfaces, least-squares fitting and thin-plate fairing.
//!
//! The shared spline core of ffdkit; it knows nothing about timbers or views.
//!
//! - [`KnotVector`]: validated knot vectors, Cox–de Boor basis functions and derivatives
//!   (degree `p`; the RS-FFD paper's *order* is `ρ = p + 1`).
//! - [`Curve`]: open and periodic curves in `R^D`: evaluation, derivatives, arc length,
//!   closest-point projection.
//! - [`fit_curve`], [`fit_reparametrised`], [`fit_periodic`]: least-squares curve fitting.
//! - [`Surface`]: tensor-product surfaces, partial derivatives, Jacobian determinant.
//! - [`Fairing`]: exact thin-plate energy and constrained fair surfaces (KKT with fallback).
//!
//! ```
//! use ffdkit_spline::{Vector, fit_periodic};
//! use std::f64::consts::TAU;
//!
//! // A closed cubic fitted to 64 samples of the unit circle stays on it within 1e-3, and its
//! // arc length is 2π within the same margin.
//! let pts: Vec<Vector<2>> = (0..64)
//!     .map(|k| {
//!         let t = TAU * k as f64 / 64.0;
//!         Vector::<2>::new(t.cos(), t.sin())
//!     })
//!     .collect();
//! let c = fit_periodic(&pts, 3, 16)?;
//! for k in 0..100 {
//!     let (lo, hi) = c.domain();
//!     let p = c.eval(lo + (hi - lo) * k as f64 / 100.0);
//!     assert!((p.norm() - 1.0).abs() < 1e-3, "{p:?}");
//! }
//! assert!((c.arc_length() - TAU).abs() < 1e-3 * TAU);
//! # Ok::<(), ffdkit_spline::SplineError>(())
//! ```
//!
//! References: "[RS-FFD, Eq. N]" is "Virtual Restoration of Ancient Wooden Ships Through
//! Non-rigid 3D Shape Assembly with Ruled-Surface FFD", "[VDM 2007, Eq. N]" is
//! "Generation of view dependent models using free form deformation" (docs/design.md).

pub mod arc_length;
pub mod curve;
pub mod error;
pub mod fair;
pub mod fit;
pub mod knots;
pub mod project;
pub mod project_table;
mod quadrature;
pub mod reparam;
pub mod surface;
pub mod tolerance;

pub use curve::{Curve, Curve2, Curve3};
pub use error::SplineError;
pub use fair::{FairSolution, Fairing, SolvePath};
pub use fit::{chord_length_params, closed_chord_length_params, fit_curve, fit_periodic};
pub use knots::{KnotVector, MAX_DEGREE, MAX_ORDER};
pub use project::Projection;
pub use project_table::ProjectionTable;
pub use reparam::{FitOptions, FitResult, fit_reparametrised};
pub use surface::{Surface, SurfacePartials};

/// A point or vector in `R^D`.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;
