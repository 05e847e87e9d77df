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
