//! ASTM E57 laser scans through the `e57` crate (read only).
//!
//! Every point cloud (scan) in the file is read, its pose applied (`e57`'s simple reader
//! rotates and translates into the file's common frame, and converts spherical coordinates to
//! Cartesian), and the scans are concatenated in file order. Points whose Cartesian coordinates
//! are invalid or only a direction are skipped. `intensity` (`f32`, normalised to [0, 1] by the
//! scan's intensity limits) is kept when every scan has it, and so are `red`, `green`, `blue`
//! (`u8`, from colour normalised by the colour limits); a point whose intensity or colour is
//! marked invalid gets 0.

use std::path::Path;

use ::e57::{CartesianCoordinate, E57Reader};

use super::Geometry;
use crate::Vec3;
use crate::cloud::{Property, PropertyValues};
use crate::error::GeomError;

/// Reads every scan of an E57 file into one cloud.
pub fn read(path: &Path) -> Result<Geometry, GeomError> {
    let err = |e: ::e57::Error| GeomError::parse(path, format!("E57: {e}"));
    let mut reader = E57Reader::from_file(path).map_err(err)?;
    let scans = reader.pointclouds();
    let has_intensity = !scans.is_empty() && scans.iter().all(|s| s.has_intensity());
    let has_color = !scans.is_empty() && scans.iter().all(|s| s.has_color());
    let mut positions = Vec::new();
    let mut intensity = Vec::new();
    let mut rgb: [Vec<u8>; 3] = Default::default();
    for scan in &scans {
        let points = reader.pointcloud_simple(scan).map_err(err)?;
        for point in points {
            let point = point.map_err(err)?;
            let CartesianCoordinate::Valid { x, y, z } = point.cartesian else {
                continue;
            };
            positions.push(Vec3::new(x, y, z));
            if has_intensity {
                intensity.push(point.intensity.unwrap_or(0.0));
            }
            if has_color {
                let c = point.color.map_or([0.0; 3], |c| [c.red, c.green, c.blue]);
                for (channel, value) in rgb.iter_mut().zip(c) {
                    channel.push((value.clamp(0.0, 1.0) * 255.0).round() as u8);
                }
            }
        }
    }
    let mut properties = Vec::new();
    if has_intensity {
        properties.push(Property {
            name: "intensity".into(),
            values: PropertyValues::F32(intensity),
        });
    }
    if has_color {
        properties.extend(super::rgb_properties(rgb.map(PropertyValues::U8)));
    }
    super::scan(path, positions, properties)
}
