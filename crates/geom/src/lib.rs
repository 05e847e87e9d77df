//! Point clouds, triangle meshes and the geometry ffdkit's algorithms stand on.
//!
//! Positions are `nalgebra::Vector3<f64>` ([`Vec3`]) throughout: scans arrive as `f32` or `f64`
//! and are widened once on reading; writers narrow them back to the precision they were read at,
//! so a binary round trip is exact. Nothing here knows about timbers or views.
//!
//! Modules, in the order a scan meets them:
//! - [`io`]: reading and writing PLY, OBJ, OFF, STL, E57, LAS/LAZ (and glTF out), losslessly,
//!   atomically; [`cloud`] and [`mesh`] are what they read into ([`PointCloud`], [`TriMesh`]).
//! - [`knn`]: kd-trees (nearest neighbours, radius queries); [`pca`]: principal axes;
//!   [`plane`]: plane fits.
//! - [`skeleton`]: medial skeletons of a cloud (L1-medial, slices), the start of a timber's fit.
//! - [`thin`]: thinning that does not depend on the point order or the coordinates' writing.
//! - [`polygon`], [`alpha_shape`], [`hull`]: 2D polygons, winding numbers, alpha shapes and
//!   convex hulls (the assembly's overlap test).
//! - [`raster`], [`contour`], [`image`]: the coverage rasteriser and depth buffer, boundary
//!   tracing and images (the view-dependent models' silhouettes; the program's report pictures
//!   draw through the same depth buffer).
//! - [`self_intersection`]: the exact self-intersection test of a mesh;
//!   [`primitives`]: built-in shapes.
//! - [`cg`]: conjugate gradients for the sparse solves built on these (graph Laplacians).
//! - [`error`]: the crate's error type [`GeomError`].
//!
//! ```
//! use ffdkit_geom::knn::KdTree3;
//! use ffdkit_geom::pca::Pca;
//! use ffdkit_geom::{PointCloud, Vec3};
//!
//! // A 10 m × 1 m × 0.1 m slab of points: its first principal axis is its length, and the
//! // nearest neighbour of a point just off a corner is that corner.
//! let mut points = Vec::new();
//! for i in 0..=100 {
//!     for j in 0..=10 {
//!         points.push(Vec3::new(0.1 * i as f64, 0.1 * j as f64, 0.0));
//!         points.push(Vec3::new(0.1 * i as f64, 0.1 * j as f64, 0.1));
//!     }
//! }
//! let cloud = PointCloud::from_positions(points);
//! let pca = Pca::of(&cloud.positions)?;
//! assert!(pca.axes[0].x.abs() > 0.999);
//! let tree = KdTree3::new(&cloud.positions);
//! let (i, d) = tree.nearest(&Vec3::new(-0.01, 0.0, 0.0));
//! assert_eq!(cloud.positions[i], Vec3::zeros());
//! assert!((d - 0.01).abs() < 1e-12);
//! # Ok::<(), ffdkit_geom::GeomError>(())
//! ```

pub mod alpha_shape;
pub mod cg;
pub mod cloud;
pub mod contour;
pub mod error;
pub mod hull;
pub mod image;
pub mod io;
pub mod knn;
pub mod mesh;
pub mod pca;
pub mod plane;
pub mod polygon;
pub mod primitives;
pub mod raster;
pub mod self_intersection;
pub mod skeleton;
pub mod thin;

pub use cloud::{PointCloud, Property, PropertyValues, Scalar};
pub use error::GeomError;
pub use mesh::TriMesh;

/// A point or vector in R³.
pub type Vec3 = nalgebra::Vector3<f64>;
/// A point or vector in R².
pub type Vec2 = nalgebra::Vector2<f64>;
