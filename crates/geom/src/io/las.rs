//! LAS and LAZ (LASzip-compressed LAS) through the `las` crate, with its `laz` feature (the
//! `laz` crate is pure Rust and adds only `byteorder` and `num-traits`, already in our tree).
//!
//! Reading keeps, besides positions, `intensity` (`u16`), `classification` (`u8`), `gps_time`
//! (`f64`, when the point format has it) and `red`, `green`, `blue` (`u16`, when it has colour).
//! Points are read in batches of 2^20, so a header that claims more points than the file holds
//! gives an error, not a giant allocation.
//!
//! LAS stores coordinates as 32-bit integers `X = offset + scale · n`. Writing picks, per axis,
//! `offset` = the middle of the bounding box and `scale` = the finest power of ten from 10⁻⁹ at
//! which the half-extent fits, so positions come back within `scale / 2`. The properties above
//! are written when present: integer intensity and colour as they are (8-bit colour scaled by
//! 257 to 16 bits), floating-point ones taken as normalised to [0, 1] (E57's convention) and
//! scaled to 0..65535. Other properties are dropped ([`KEPT`]).

use std::io::Cursor;
use std::path::Path;

use super::Geometry;
use super::atomic::write_atomic;
use crate::Vec3;
use crate::cloud::{PointCloud, Property, PropertyValues};
use crate::error::GeomError;

/// The properties a LAS file stores.
pub const KEPT: [&str; 6] = [
    "intensity",
    "classification",
    "gps_time",
    "red",
    "green",
    "blue",
];

/// Points read per batch.
const BATCH: u64 = 1 << 20;

/// Reads a LAS or LAZ file.
pub fn read(path: &Path) -> Result<Geometry, GeomError> {
    let err = |e: ::las::Error| GeomError::parse(path, format!("LAS: {e}"));
    let mut reader = ::las::Reader::from_path(path).map_err(err)?;
    let format = *reader.header().point_format();
    let total = reader.header().number_of_points();
    let mut positions = Vec::new();
    let (mut intensity, mut classification, mut gps_time) = (Vec::new(), Vec::new(), Vec::new());
    let mut rgb: [Vec<u16>; 3] = Default::default();
    let mut batch = ::las::PointDataBuilder::new()
        .for_header(reader.header())
        .build();
    let mut read = 0;
    while read < total {
        let n = reader.fill_points(BATCH, &mut batch).map_err(err)?;
        if n == 0 {
            return Err(GeomError::parse(
                path,
                format!("LAS: the header says {total} points, the file holds {read}"),
            ));
        }
        read += n;
        positions.extend(
            batch
                .x()
                .zip(batch.y())
                .zip(batch.z())
                .map(|((x, y), z)| Vec3::new(x, y, z)),
        );
        intensity.extend(batch.intensity());
        classification.extend(batch.classification());
        if let Some(t) = batch.gps_time() {
            gps_time.extend(t);
        }
        if let Some(colours) = batch.rgb() {
            for (r, g, b) in colours {
                rgb[0].push(r);
                rgb[1].push(g);
                rgb[2].push(b);
            }
        }
    }
    let property = |name: &str, values: PropertyValues| Property {
        name: name.into(),
        values,
    };
    let mut properties = vec![
        property("intensity", PropertyValues::U16(intensity)),
        property("classification", PropertyValues::U8(classification)),
    ];
    if format.has_gps_time {
        properties.push(property("gps_time", PropertyValues::F64(gps_time)));
    }
    if format.has_color {
        properties.extend(super::rgb_properties(rgb.map(PropertyValues::U16)));
    }
    super::scan(path, positions, properties)
}

/// Writes `cloud` as LAS 1.4, LASzip-compressed when `compressed`, atomically.
pub fn write(path: &Path, cloud: &PointCloud, compressed: bool) -> Result<(), GeomError> {
    let what = path.display().to_string();
    cloud.validate(&what)?;
    let err = |e: ::las::Error| GeomError::parse(path, format!("LAS: {e}"));
    let (lo, hi) = cloud.bounds().expect("validate rejects empty clouds");
    let transform = |k: usize| {
        let offset = (lo[k] + hi[k]) / 2.0;
        let half = (hi[k] - lo[k]) / 2.0;
        let scale = SCALES
            .into_iter()
            .find(|s| half / s < 2.0e9)
            .ok_or_else(|| GeomError::Degenerate {
                what: what.clone(),
                message: format!(
                    "the extent {:e} along axis {k} is too large for LAS",
                    hi[k] - lo[k]
                ),
            })?;
        Ok::<_, GeomError>(::las::Transform { scale, offset })
    };
    let colour = ["red", "green", "blue"].map(|n| cloud.property(n));
    let has_color = colour.iter().all(Option::is_some);
    let gps_time = cloud.property("gps_time");
    let mut builder = ::las::Builder::from((1, 4));
    builder.point_format = ::las::point::Format::new(match (gps_time.is_some(), has_color) {
        (false, false) => 0,
        (true, false) => 1,
        (false, true) => 2,
        (true, true) => 3,
    })
    .map_err(err)?;
    builder.point_format.is_compressed = compressed;
    builder.transforms = ::las::Vector {
        x: transform(0)?,
        y: transform(1)?,
        z: transform(2)?,
    };
    builder.generating_software = "ffdkit".into();
    let header = builder.into_header().map_err(err)?;
    let mut writer = ::las::Writer::new(Cursor::new(Vec::new()), header).map_err(err)?;
    let intensity = cloud.property("intensity");
    let classification = cloud.property("classification");
    for (i, p) in cloud.positions.iter().enumerate() {
        let class = classification.map_or(0.0, |c| c.values.get_f64(i));
        if !(0.0..=31.0).contains(&class) || class.fract() != 0.0 {
            return Err(GeomError::Unsupported {
                path: path.into(),
                message: format!(
                    "classification {class} of point {i} does not fit LAS point formats 0-3 (integers 0..31)"
                ),
            });
        }
        // The `las` crate encodes class 12 (overlap) through its overlap flag.
        let overlap = class == 12.0;
        let point = ::las::Point {
            x: p.x,
            y: p.y,
            z: p.z,
            intensity: intensity.map_or(0, |p| to_u16(&p.values, i, false)),
            classification: ::las::point::Classification::new(if overlap {
                1
            } else {
                class as u8
            })
            .map_err(err)?,
            is_overlap: overlap,
            gps_time: gps_time.map(|t| t.values.get_f64(i)),
            color: has_color.then(|| {
                let [r, g, b] = colour.map(|c| to_u16(&c.expect("all present").values, i, true));
                ::las::Color::new(r, g, b)
            }),
            ..Default::default()
        };
        writer.write_point(point).map_err(err)?;
    }
    let bytes = writer.into_inner().map_err(err)?.into_inner();
    write_atomic(path, |w| w.write_all(&bytes))
}

/// Powers of ten from 10⁻⁹ to 10⁹, exactly as parsed from their decimal form.
const SCALES: [f64; 19] = [
    1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7,
    1e8, 1e9,
];

/// Value `i` as a 16-bit LAS value: integers as they are (8-bit colour × 257 when
/// `widen_u8`), floats as normalised to [0, 1] (× 65535), clamped to 0..65535.
fn to_u16(values: &PropertyValues, i: usize, widen_u8: bool) -> u16 {
    let v = match values {
        PropertyValues::U8(v) if widen_u8 => return v[i] as u16 * 257,
        PropertyValues::F32(_) | PropertyValues::F64(_) => values.get_f64(i) * 65535.0,
        _ => values.get_f64(i),
    };
    v.round().clamp(0.0, 65535.0) as u16
}
