//! Ruled-surface free-form deformation (RS-FFD) of timbers and their constrained non-rigid
//! assembly, after "Virtual Restoration of Ancient Wooden Ships Through Non-rigid 3D Shape Assembly
//! with Ruled-Surface FFD" (`shared/seeds/000_*.txt`, Sect. 3–4).
//!
//! A scanned timber is embedded in a ruled surface `r(β, γ) = d(β) + γ g(β)` (Eq. 1): a B-spline
//! directrix `d` fitted to the cloud's medial skeleton plus a generator `g` along the timber's
//! width. Moving the directrix's control points, twisting the generator and scaling
//! anisotropically deforms the timber. Where the paper is loose, `DESIGN.md` ("RS-FFD: decisions
//! where the paper is loose") settles the defaults.
//!
//! Modules:
//! - [`assembly`]: the non-rigid assembly of many timbers (Sect. 4): setup, overlap, solver,
//!   report.
//! - [`compare`]: point-by-point distances between same-named clouds of two directories.
//! - [`constraints`]: the physical constraint terms (total, uniform elasticity, bending, Eq. 14–21)
//!   as least-squares residuals with their exact Jacobian; [`euler`]: the Euler angles of Eq. 16.
//! - [`lm`]: Levenberg–Marquardt on the normal equations, for problems with sparse Jacobian rows.
//! - [`project`]: the assembly project file (TOML): parameters, components, correspondences.
//! - [`ranges`]: the accepted range of every numeric option and project key.
//! - [`error`]: the crate's error type [`RsffdError`].
//! - [`ruled`]: the rest ruled surface (directrix, generator, frames, rest length);
//!   [`fit`] estimates it from a cloud; [`file`](mod@file) is its JSON form.
//! - [`embed`]: a cloud's foot-point parameters and local coordinates (embed once).
//! - [`deform`]: deformation by control points, twist and anisotropy ([`twist`], [`carry`]);
//!   [`derivative`]: its exact derivatives with respect to the parameters; [`edit`]: parameters
//!   edited by moves, twists and a length factor.
//! - [`flatten`]: straightening a timber's directrix (Exp. 2).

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
