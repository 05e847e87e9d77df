//! ASTM E57 laser scans through the `e57` crate.
//!
//! Reading: every point cloud (scan) in the file is read, its pose applied (`e57`'s simple
//! reader rotates and translates into the file's common frame, and converts spherical
//! coordinates to Cartesian), and the scans are concatenated in file order. Points whose
//! Cartesian coordinates are invalid or only a direction are skipped. `intensity` (`f32`) is kept
//! when every scan has it, as stored (not rescaled), and the scans' intensity limits (their
//! `intensityLimits`, else the range of the intensity's type; the union over the scans) go to
//! [`Metadata::e57_intensity_limits`](super::Metadata::e57_intensity_limits); `red`, `green`,
//! `blue` (`u8`, from colour normalised by the colour limits) are kept when every scan has
//! them; when a scan's colour limits are not `[0, 255]` (16-bit or float colour) that scaling is
//! reported in [`Metadata::read_warnings`](super::Metadata::read_warnings). A point whose
//! intensity or colour is marked invalid gets 0.
//!
//! Writing: one scan holding the cloud, positions as `f64`, `intensity` in its own type
//! (integers with their type's range; floats with the kept limits, else the data's range, as
//! the scan's `intensityLimits`) and `red`, `green`, `blue` (integers with their type's range,
//! floats as normalised to [0, 1]). Other properties are not written ([`KEPT`]).

use std::io::Cursor;
use std::path::Path;

use ::e57::{
    CartesianCoordinate, E57Reader, E57Writer, IntensityLimits, Record, RecordDataType, RecordName,
    RecordValue,
};

use super::Geometry;
use super::atomic::write_atomic;
use crate::Vec3;
use crate::cloud::{PointCloud, Property, PropertyValues};
use crate::error::GeomError;

/// The properties an E57 file written by ffdkit stores.
pub const KEPT: [&str; 4] = ["intensity", "red", "green", "blue"];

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
    let mut limits: Option<[f64; 2]> = None;
    // The union of the colour limits that are not 8-bit's [0, 255]: colour scaled to u8.
    let mut colour_scaled: Option<[f64; 2]> = None;
    for scan in &scans {
        if has_color {
            for [lo, hi] in colour_limits(scan).into_iter().flatten() {
                if [lo, hi] != [0.0, 255.0] {
                    colour_scaled =
                        Some(colour_scaled.map_or([lo, hi], |[a, b]| [a.min(lo), b.max(hi)]));
                }
            }
        }
        if let Some([lo, hi]) = intensity_limits(scan) {
            limits = Some(limits.map_or([lo, hi], |[a, b]| [a.min(lo), b.max(hi)]));
        }
        let mut points = reader.pointcloud_simple(scan).map_err(err)?;
        points.normalize_intensity(false);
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
    let mut geometry = super::scan(path, positions, properties)?;
    geometry.metadata.e57_intensity_limits = limits.filter(|_| has_intensity);
    if let Some([lo, hi]) = colour_scaled {
        geometry.metadata.read_warnings.push(format!(
            "E57 colour is stored in [{lo}, {hi}] (its colour limits), not [0, 255]: red, green, \
             blue are scaled to 8 bits; keep the E57 file where the exact colour values matter"
        ));
    }
    Ok(geometry)
}

/// A scan's intensity limits: its `intensityLimits`, else the range of its intensity's type.
fn intensity_limits(scan: &::e57::PointCloud) -> Option<[f64; 2]> {
    let kept = scan.intensity_limits.as_ref();
    record_limits(
        scan,
        RecordName::Intensity,
        kept.and_then(|l| l.intensity_min.as_ref()),
        kept.and_then(|l| l.intensity_max.as_ref()),
    )
}

/// A scan's red, green and blue limits: its `colorLimits`, else the range of each channel's type.
fn colour_limits(scan: &::e57::PointCloud) -> [Option<[f64; 2]>; 3] {
    let kept = scan.color_limits.as_ref();
    [
        (
            RecordName::ColorRed,
            kept.and_then(|l| l.red_min.as_ref()),
            kept.and_then(|l| l.red_max.as_ref()),
        ),
        (
            RecordName::ColorGreen,
            kept.and_then(|l| l.green_min.as_ref()),
            kept.and_then(|l| l.green_max.as_ref()),
        ),
        (
            RecordName::ColorBlue,
            kept.and_then(|l| l.blue_min.as_ref()),
            kept.and_then(|l| l.blue_max.as_ref()),
        ),
    ]
    .map(|(name, lo, hi)| record_limits(scan, name, lo, hi))
}

/// The limits `[min, max]` of record `name` in `scan`: the stored `min`/`max` values, else the
/// range of the record's type; `None` without the record or an unbounded float type.
fn record_limits(
    scan: &::e57::PointCloud,
    name: RecordName,
    min: Option<&RecordValue>,
    max: Option<&RecordValue>,
) -> Option<[f64; 2]> {
    let dt = &scan.prototype.iter().find(|r| r.name == name)?.data_type;
    let of_type = match *dt {
        RecordDataType::Single { min, max } => (min.map(f64::from), max.map(f64::from)),
        RecordDataType::Double { min, max } => (min, max),
        RecordDataType::ScaledInteger {
            min,
            max,
            scale,
            offset,
        } => (
            Some(min as f64 * scale + offset),
            Some(max as f64 * scale + offset),
        ),
        RecordDataType::Integer { min, max } => (Some(min as f64), Some(max as f64)),
    };
    let limit = |v: Option<&RecordValue>| v.and_then(|v| v.to_f64(dt).ok());
    let lo = limit(min).or(of_type.0)?;
    let hi = limit(max).or(of_type.1)?;
    Some([lo, hi])
}

/// The E57 record for property `values` named `name`: integers with their type's range, floats
/// as `f32`/`f64` (colour floats as unit `f32`).
fn record(name: RecordName, values: &PropertyValues, limits: Option<[f64; 2]>) -> Record {
    let int = |min: i64, max: i64| RecordDataType::Integer { min, max };
    let data_type = match values {
        PropertyValues::I8(_) => int(i8::MIN.into(), i8::MAX.into()),
        PropertyValues::U8(_) => int(0, u8::MAX.into()),
        PropertyValues::I16(_) => int(i16::MIN.into(), i16::MAX.into()),
        PropertyValues::U16(_) => int(0, u16::MAX.into()),
        PropertyValues::I32(_) => int(i32::MIN.into(), i32::MAX.into()),
        PropertyValues::U32(_) => int(0, u32::MAX.into()),
        PropertyValues::F32(_) | PropertyValues::F64(_) if name != RecordName::Intensity => {
            RecordDataType::Single {
                min: Some(0.0),
                max: Some(1.0),
            }
        }
        PropertyValues::F32(_) => RecordDataType::Single {
            min: limits.map(|l| l[0] as f32),
            max: limits.map(|l| l[1] as f32),
        },
        PropertyValues::F64(_) => RecordDataType::Double {
            min: limits.map(|l| l[0]),
            max: limits.map(|l| l[1]),
        },
    };
    Record { name, data_type }
}

/// Value `i` as an E57 record value of `record`'s type (colour floats clamped to [0, 1]).
fn value(record: &Record, values: &PropertyValues, i: usize) -> RecordValue {
    let v = values.get_f64(i);
    match record.data_type {
        RecordDataType::Integer { .. } => RecordValue::Integer(v as i64),
        RecordDataType::Double { .. } => RecordValue::Double(v),
        _ if record.name == RecordName::Intensity => RecordValue::Single(v as f32),
        _ => RecordValue::Single(v.clamp(0.0, 1.0) as f32),
    }
}

/// A GUID for `cloud`, the same for the same positions (FNV-1a over their bits), so writing is
/// deterministic.
fn guid(cloud: &PointCloud) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in cloud
        .positions
        .iter()
        .flat_map(|p| p.iter().flat_map(|c| c.to_bits().to_le_bytes()))
    {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{{ffdkit-{h:016x}}}")
}

/// Writes `cloud` as an E57 file with one scan, atomically. `limits` are the intensity limits
/// kept from the source (else the data's range is used for float intensity).
pub fn write(path: &Path, cloud: &PointCloud, limits: Option<[f64; 2]>) -> Result<(), GeomError> {
    let what = path.display().to_string();
    cloud.validate(&what)?;
    let err = |e: ::e57::Error| GeomError::parse(path, format!("E57: {e}"));
    let mut columns: Vec<(Record, &PropertyValues)> = Vec::new();
    if let Some(p) = cloud.property("intensity") {
        let data_range = || {
            let v = (0..p.values.len()).map(|i| p.values.get_f64(i));
            [
                v.clone().fold(f64::INFINITY, f64::min),
                v.fold(f64::NEG_INFINITY, f64::max),
            ]
        };
        let limits = limits.unwrap_or_else(data_range);
        columns.push((
            record(RecordName::Intensity, &p.values, Some(limits)),
            &p.values,
        ));
    }
    let colour = ["red", "green", "blue"].map(|n| cloud.property(n));
    if let [Some(r), Some(g), Some(b)] = colour {
        for (name, p) in [
            (RecordName::ColorRed, r),
            (RecordName::ColorGreen, g),
            (RecordName::ColorBlue, b),
        ] {
            columns.push((record(name, &p.values, None), &p.values));
        }
    }
    let gid = guid(cloud);
    let mut bytes = Cursor::new(Vec::new());
    let mut writer = E57Writer::new(&mut bytes, &gid).map_err(err)?;
    let mut prototype = vec![
        Record::CARTESIAN_X_F64,
        Record::CARTESIAN_Y_F64,
        Record::CARTESIAN_Z_F64,
    ];
    prototype.extend(columns.iter().map(|(r, _)| r.clone()));
    let mut scan = writer
        .add_pointcloud(&format!("{gid}-scan"), prototype)
        .map_err(err)?;
    scan.set_name(Some("ffdkit".into()));
    if let Some((r, _)) = columns
        .iter()
        .find(|(r, _)| r.name == RecordName::Intensity)
    {
        let (lo, hi) = match r.data_type {
            RecordDataType::Single { min, max } => {
                (min.map(RecordValue::Single), max.map(RecordValue::Single))
            }
            RecordDataType::Double { min, max } => {
                (min.map(RecordValue::Double), max.map(RecordValue::Double))
            }
            RecordDataType::Integer { min, max } => (
                Some(RecordValue::Integer(min)),
                Some(RecordValue::Integer(max)),
            ),
            RecordDataType::ScaledInteger { .. } => (None, None),
        };
        scan.set_intensity_limits(Some(IntensityLimits {
            intensity_min: lo,
            intensity_max: hi,
        }));
    }
    for (i, p) in cloud.positions.iter().enumerate() {
        let mut values = vec![
            RecordValue::Double(p.x),
            RecordValue::Double(p.y),
            RecordValue::Double(p.z),
        ];
        values.extend(columns.iter().map(|(r, v)| value(r, v, i)));
        scan.add_point(values).map_err(err)?;
    }
    scan.finalize().map_err(err)?;
    writer.finalize().map_err(err)?;
    drop(writer);
    let bytes = bytes.into_inner();
    write_atomic(path, |w| w.write_all(&bytes))
}
