//! View-dependent models [VDM 2007]: a mesh that shows one silhouette from one view and another
//! from an orthogonal view.
//!
//! The pipeline ([VDM 2007]: "Generation of view dependent models using free form deformation",
//! Sect. 4): [`silhouette`] extraction of the base mesh from V1 and the target from V2,
//! [`matching`] of the two outlines and sampling of constraint pairs, a [`fairmap`] — a planar
//! thin-plate-fair B-spline map interpolating the pairs — [`extrude`]d along V1 into a 3D FFD of
//! the base mesh; or the [`axis`]-restricted mode that moves vertices only along V2, keeping V2's
//! silhouette exactly. The default free-mode map is instead the [`cdt_map`]: a triangulation of
//! the base's silhouette region ([`region`]; parts and the target's holes joined into one outline
//! by [`bridge`], the base's holes first closed continuously by [`fill`]) whose boundary lands on
//! the target's outline, made fold-free by [`untangle`] or,
//! where that leaves folds, composed through the unit disc ([`disc`]); the mesh is [`cut`] along
//! that map's kinks, and [`refine`] can split it where the fair map bends its edges ([`follow`]). Oblique views are sheared to orthogonal ones
//! ([`view::Shear`]). [`metrics`] measures the result; [`pipeline::build`] runs it all.
//!
//! "[VDM 2007, Eq. N]" refers to that paper (The Visual Computer, 2007; docs/design.md).
//!
//! ```
//! use ffdkit_geom::{Vec3, primitives::Primitive};
//! use ffdkit_vdm::{VdmOptions, build};
//! // The paper's sphube: a sphere that shows a square from +z.
//! let sphere = Primitive::Sphere.mesh(32).unwrap();
//! let cube = Primitive::Cube.mesh(4).unwrap();
//! let opts = VdmOptions { resolution: 256, ..VdmOptions::default() };
//! let r = build(&sphere, &cube, Vec3::z(), Vec3::x(), &opts).unwrap();
//! assert!(r.metrics.iou_view1 > 0.95 && r.metrics.output.self_intersecting_faces == 0);
//! ```

pub mod axis;
pub mod bridge;
pub mod cdt_map;
pub mod cells;
pub mod certificate;
pub mod cut;
pub mod disc;
pub mod error;
pub mod exact;
pub mod extrude;
pub mod fairmap;
pub mod fill;
pub mod follow;
pub mod injectivity;
pub mod matching;
pub mod metrics;
pub mod partition;
pub mod pipeline;
pub mod refine;
pub mod region;
pub mod silhouette;
pub mod untangle;
pub mod view;

pub use error::VdmError;
pub use metrics::Metrics;
pub use pipeline::{Mode, VdmOptions, VdmResult, build};
pub use view::{ViewFrame, ViewPair, parse_view};
