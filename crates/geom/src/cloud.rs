//! Point clouds: positions plus any extra per-point properties, kept as they were read.

use nalgebra::SVector;

use crate::Vec3;
use crate::error::GeomError;

/// The scalar type a property (or the positions) had in its file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    /// Signed 8-bit integer.
    I8,
    /// Unsigned 8-bit integer.
    U8,
    /// Signed 16-bit integer.
    I16,
    /// Unsigned 16-bit integer.
    U16,
    /// Signed 32-bit integer.
    I32,
    /// Unsigned 32-bit integer.
    U32,
    /// 32-bit float.
    F32,
    /// 64-bit float.
    F64,
}

/// The values of one per-point property, in the type they were read as.
#[derive(Debug, Clone, PartialEq)]
pub enum PropertyValues {
    /// Signed 8-bit values.
    I8(Vec<i8>),
    /// Unsigned 8-bit values (colours, usually).
    U8(Vec<u8>),
    /// Signed 16-bit values.
    I16(Vec<i16>),
    /// Unsigned 16-bit values (LAS intensity, usually).
    U16(Vec<u16>),
    /// Signed 32-bit values.
    I32(Vec<i32>),
    /// Unsigned 32-bit values.
    U32(Vec<u32>),
    /// 32-bit float values.
    F32(Vec<f32>),
    /// 64-bit float values.
    F64(Vec<f64>),
}

impl PropertyValues {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            PropertyValues::I8(v) => v.len(),
            PropertyValues::U8(v) => v.len(),
            PropertyValues::I16(v) => v.len(),
            PropertyValues::U16(v) => v.len(),
            PropertyValues::I32(v) => v.len(),
            PropertyValues::U32(v) => v.len(),
            PropertyValues::F32(v) => v.len(),
            PropertyValues::F64(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The scalar type of the values.
    pub fn scalar(&self) -> Scalar {
        match self {
            PropertyValues::I8(_) => Scalar::I8,
            PropertyValues::U8(_) => Scalar::U8,
            PropertyValues::I16(_) => Scalar::I16,
            PropertyValues::U16(_) => Scalar::U16,
            PropertyValues::I32(_) => Scalar::I32,
            PropertyValues::U32(_) => Scalar::U32,
            PropertyValues::F32(_) => Scalar::F32,
            PropertyValues::F64(_) => Scalar::F64,
        }
    }

    /// Value `i` widened to `f64` (exact for every type held here).
    pub fn get_f64(&self, i: usize) -> f64 {
        match self {
            PropertyValues::I8(v) => v[i] as f64,
            PropertyValues::U8(v) => v[i] as f64,
            PropertyValues::I16(v) => v[i] as f64,
            PropertyValues::U16(v) => v[i] as f64,
            PropertyValues::I32(v) => v[i] as f64,
            PropertyValues::U32(v) => v[i] as f64,
            PropertyValues::F32(v) => v[i] as f64,
            PropertyValues::F64(v) => v[i],
        }
    }
}

/// One named per-point property (`red`, `nx`, `intensity`, …).
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// The property's name as it appeared in the file.
    pub name: String,
    /// One value per point.
    pub values: PropertyValues,
}

/// A point cloud: positions plus extra per-point properties in file order.
///
/// Invariant: every property holds exactly `positions.len()` values ([`PointCloud::validate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PointCloud {
    /// Point positions.
    pub positions: Vec<Vec3>,
    /// Extra per-point properties, in the order they were read.
    pub properties: Vec<Property>,
    /// The precision the positions were stored at; writers keep it so round trips are exact.
    pub position_scalar: Scalar,
}

impl PointCloud {
    /// A cloud of bare positions, stored as `f64`.
    pub fn from_positions(positions: Vec<Vec3>) -> Self {
        PointCloud {
            positions,
            properties: Vec::new(),
            position_scalar: Scalar::F64,
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The points at `indices` (in that order) with their properties, stored as this cloud's.
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn select(&self, indices: &[usize]) -> PointCloud {
        fn pick<T: Copy>(v: &[T], indices: &[usize]) -> Vec<T> {
            indices.iter().map(|&i| v[i]).collect()
        }
        let values = |v: &PropertyValues| match v {
            PropertyValues::I8(v) => PropertyValues::I8(pick(v, indices)),
            PropertyValues::U8(v) => PropertyValues::U8(pick(v, indices)),
            PropertyValues::I16(v) => PropertyValues::I16(pick(v, indices)),
            PropertyValues::U16(v) => PropertyValues::U16(pick(v, indices)),
            PropertyValues::I32(v) => PropertyValues::I32(pick(v, indices)),
            PropertyValues::U32(v) => PropertyValues::U32(pick(v, indices)),
            PropertyValues::F32(v) => PropertyValues::F32(pick(v, indices)),
            PropertyValues::F64(v) => PropertyValues::F64(pick(v, indices)),
        };
        PointCloud {
            positions: pick(&self.positions, indices),
            properties: self
                .properties
                .iter()
                .map(|p| Property {
                    name: p.name.clone(),
                    values: values(&p.values),
                })
                .collect(),
            position_scalar: self.position_scalar,
        }
    }

    /// The property called `name`, if any.
    pub fn property(&self, name: &str) -> Option<&Property> {
        self.properties.iter().find(|p| p.name == name)
    }

    /// Checks the invariants: at least one point, every coordinate finite and within
    /// ±[`MAX_COORDINATE`], every property as long as the positions. `what` names the data in the
    /// error (usually the file path).
    pub fn validate(&self, what: &str) -> Result<(), GeomError> {
        if self.positions.is_empty() {
            return Err(GeomError::Degenerate {
                what: what.into(),
                message: "it holds no points (no vertices)".into(),
            });
        }
        if let Some((index, value)) = first_out_of_range(&self.positions) {
            let what = what.into();
            return Err(if value.is_finite() {
                GeomError::OutOfRange { what, index, value }
            } else {
                GeomError::NonFinite { what, index, value }
            });
        }
        for prop in &self.properties {
            if prop.values.len() != self.positions.len() {
                return Err(GeomError::Degenerate {
                    what: what.into(),
                    message: format!(
                        "property '{}' has {} values for {} points",
                        prop.name,
                        prop.values.len(),
                        self.positions.len()
                    ),
                });
            }
        }
        Ok(())
    }

    /// Axis-aligned bounding box `(min, max)`, or `None` for an empty cloud.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        bounds_of(&self.positions)
    }
}

/// Axis-aligned bounding box `(min, max)` of `points` in R^D (`D` = 3 for clouds and meshes, 2
/// for points on an image plane): `min_k = min_i p_i[k]`, `max_k = max_i p_i[k]`; `None` when
/// there are none.
pub fn bounds_of<const D: usize>(
    points: &[SVector<f64, D>],
) -> Option<(SVector<f64, D>, SVector<f64, D>)> {
    let first = *points.first()?;
    Some(
        points
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))),
    )
}

/// The largest coordinate magnitude a cloud may hold. Squared distances of coordinates beyond it
/// could overflow (`(10¹⁵)² · 10⁶` points is still far below `f64::MAX`, `(10¹⁶⁰)²` is not), and
/// no survey needs more: the Earth in micrometres is 6.4 · 10¹².
pub const MAX_COORDINATE: f64 = 1e15;

/// The first point of `positions` with a coordinate that is not finite or beyond
/// ±[`MAX_COORDINATE`], and that coordinate. The coordinates are scanned as one flat slice, a
/// block of them at a time with a branch-free test (a vectorised loop; the per-point search it
/// replaces called a closure per coordinate), and only a block that fails is searched point by
/// point.
pub(crate) fn first_out_of_range(positions: &[Vec3]) -> Option<(usize, f64)> {
    /// Coordinates per block (a multiple of 3: blocks start on a point).
    const BLOCK: usize = 3 * 1024;
    let values: &[f64] = bytemuck::cast_slice(positions);
    values.chunks(BLOCK).enumerate().find_map(|(k, block)| {
        let in_range = |v: &f64| v.abs() <= MAX_COORDINATE;
        let all = block.iter().fold(true, |ok, v| ok & in_range(v));
        (!all).then(|| {
            let i = block
                .iter()
                .position(|v| !in_range(v))
                .expect("a block that failed");
            ((k * BLOCK + i) / 3, block[i])
        })
    })
}

#[cfg(test)]
mod tests {
    use super::{
        MAX_COORDINATE, PointCloud, Property, PropertyValues, Scalar, bounds_of, first_out_of_range,
    };
    use crate::{Vec2, Vec3};

    #[test]
    fn select_takes_the_points_and_their_values_in_the_order_given() {
        let mut cloud =
            PointCloud::from_positions((0..5).map(|i| Vec3::repeat(i as f64)).collect());
        cloud.position_scalar = Scalar::F32;
        cloud.properties = vec![
            Property {
                name: "intensity".into(),
                values: PropertyValues::U16(vec![10, 11, 12, 13, 14]),
            },
            Property {
                name: "t".into(),
                values: PropertyValues::F64(vec![0.5, 1.5, 2.5, 3.5, 4.5]),
            },
        ];
        let picked = cloud.select(&[4, 1, 1]);
        assert_eq!(
            picked.positions,
            vec![Vec3::repeat(4.0), Vec3::repeat(1.0), Vec3::repeat(1.0)]
        );
        assert_eq!(
            picked.properties[0].values,
            PropertyValues::U16(vec![14, 11, 11])
        );
        assert_eq!(
            picked.properties[1].values,
            PropertyValues::F64(vec![4.5, 1.5, 1.5])
        );
        assert_eq!(picked.properties[1].name, "t");
        assert_eq!(picked.position_scalar, Scalar::F32);
        picked.validate("picked").unwrap();
        assert!(cloud.select(&[]).is_empty());
    }

    #[test]
    fn the_block_scan_finds_the_first_coordinate_out_of_range() {
        // Oracle: the point-by-point search, for bad values at block edges and inside blocks.
        let naive = |p: &[Vec3]| {
            p.iter().enumerate().find_map(|(i, x)| {
                x.iter()
                    .find(|c| !c.is_finite() || c.abs() > MAX_COORDINATE)
                    .map(|&c| (i, c))
            })
        };
        let good: Vec<Vec3> = (0..5000)
            .map(|i| Vec3::new(i as f64, -0.5 * i as f64, -MAX_COORDINATE))
            .collect();
        assert_eq!(first_out_of_range(&good), None);
        assert_eq!(first_out_of_range(&[]), None);
        for (at, axis, value) in [
            (0, 0, f64::NAN),
            (1023, 2, f64::INFINITY),
            (1024, 0, f64::NEG_INFINITY),
            (2000, 0, 1e300),
            (2500, 1, -2.0 * MAX_COORDINATE),
            (3333, 1, f64::NAN),
            (4999, 2, f64::INFINITY),
        ] {
            let mut p = good.clone();
            p[at][axis] = value;
            p[4999 - at / 2][(axis + 1) % 3] = f64::NAN;
            let found = first_out_of_range(&p).expect("a bad coordinate");
            let expected = naive(&p).expect("a bad coordinate");
            assert_eq!(found.0, expected.0, "{at} {axis}");
            assert!(found.1.to_bits() == expected.1.to_bits(), "{at} {axis}");
        }
    }

    #[test]
    fn bounds_are_the_coordinate_wise_extremes_in_2d_and_3d() {
        let planar = [
            Vec2::new(1.0, -2.0),
            Vec2::new(-3.0, 4.0),
            Vec2::new(0.5, 0.0),
        ];
        assert_eq!(
            bounds_of(&planar),
            Some((Vec2::new(-3.0, -2.0), Vec2::new(1.0, 4.0)))
        );
        let spatial = [Vec3::new(1.0, 2.0, -1.0), Vec3::new(0.0, 5.0, 3.0)];
        assert_eq!(
            bounds_of(&spatial),
            Some((Vec3::new(0.0, 2.0, -1.0), Vec3::new(1.0, 5.0, 3.0)))
        );
        assert_eq!(bounds_of::<2>(&[]), None);
    }
}
