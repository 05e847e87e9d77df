//! Point clouds, triangle meshes and the geometry ffdkit's algorithms stand on.
//!
//! Positions are `nalgebra::Vector3<f64>` ([`Vec3`]) throughout: scans arrive as `f32` or `f64`
//! and are widened once on reading; writers narrow them back to the precision they were read at,
//! so a binary round trip is exact. Nothing here knows about timbers or views.

pub mod alpha_shape;
pub mod cloud;
pub mod contour;
pub mod error;
pub mod image;
pub mod io;
pub mod knn;
pub mod mesh;
pub mod pca;
pub mod plane;
pub mod polygon;
pub mod primitives;
pub mod raster;
pub mod render;
pub mod self_intersection;
pub mod skeleton;

pub use cloud::{PointCloud, Property, PropertyValues, Scalar};
pub use error::GeomError;
pub use mesh::TriMesh;

/// A point or vector in R³.
pub type Vec3 = nalgebra::Vector3<f64>;
/// A point or vector in R².
pub type Vec2 = nalgebra::Vector2<f64>;
