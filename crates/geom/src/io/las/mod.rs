//! LAS and LAZ (LASzip-compressed LAS) through the `las` crate, with its `laz` feature (the
//! `laz` crate is pure Rust and adds only `byteorder` and `num-traits`, already in our tree).
//!
//! Reading keeps everything: every standard field of point formats 0–10 as a property of its
//! stored type (`fields` names them, after laspy), every extra-bytes dimension (`extra`),
//! and the whole header in [`Metadata::las`](super::Metadata::las): version, point format,
//! scale and offset, system identifier, generating software, creation date, GPS time type, GUID,
//! every VLR and EVLR (so the coordinate system survives). Points are decoded from the raw
//! records in batches (at most 2^20 points, 64 MiB), so a header that claims more points than the file holds gives an
//! error, not a giant allocation.
//!
//! Writing with a kept header keeps its VLRs and EVLRs (the coordinate system) and its header
//! fields whatever the cloud holds, reuses its point format when the cloud still has every
//! field the format holds, its scale and offset when every coordinate still fits their 32-bit
//! grid, and its extra-bytes descriptors when they still describe the cloud: LAS → LAS, LAZ → LAZ
//! and LAS → LAZ reproduce every point record bit for bit. Otherwise the point format is the smallest one that holds
//! the cloud's standard fields (0–3, or 6–10 when a field needs the extended records), and per
//! axis `offset` = the middle of the bounding box and `scale` = the finest power of ten from
//! 10⁻⁹ at which the half-extent fits, so positions come back within `scale / 2`. Integer
//! intensity and colour are written as they are (8-bit colour scaled by 257 to 16 bits),
//! floating-point colour taken as normalised to [0, 1] (× 65535), floating-point intensity
//! mapped from the source's E57 intensity limits (else [0, 1]) to 0..65535, with a note in
//! [`losses`]; every other property the format
//! has no field for becomes an extra-bytes dimension of its own type. Only properties whose
//! names do not fit a descriptor (32 bytes) are dropped ([`losses`] says so).

mod extra;
mod fields;
mod guard;

use std::io::Cursor;
use std::path::Path;

use ::las::point::Format;
use ::las::{Builder, Header, PointDataBuilder, Transform, Vector, raw};

use self::extra::{Layout, is_extra_bytes_vlr};
use super::atomic::write_atomic;
use super::{Geometry, Metadata};
use crate::Vec3;
use crate::cloud::{PointCloud, Property, PropertyValues};
use crate::error::GeomError;

/// Points read or written per batch, at most.
const BATCH: u64 = 1 << 20;

/// Bytes of point records decoded per batch, at most (64 MiB).
const BATCH_BYTES: u64 = 1 << 26;

/// Reads a LAS or LAZ file: every point field and extra byte, and the header. The file's
/// records are checked against its size first (`guard`), and a panic in the decoder is caught
/// and returned as an error naming the file.
pub fn read(path: &Path) -> Result<Geometry, GeomError> {
    guard::check(path)?;
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| decode(path))).unwrap_or_else(
        |panic| {
            let message = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(GeomError::parse(
                path,
                format!("LAS: the decoder failed on malformed data ({message})"),
            ))
        },
    )
}

/// The header of a LAS or LAZ file (version, point format, scale/offset, VLRs and EVLRs: the
/// coordinate system), without its points: what [`write()`] keeps when the points it is given
/// came from that file.
pub fn read_header(path: &Path) -> Result<Header, GeomError> {
    guard::check(path)?;
    let err = |e: ::las::Error| GeomError::parse(path, format!("LAS: {e}"));
    std::panic::catch_unwind(|| {
        ::las::Reader::from_path(path)
            .map(|r| r.header().clone())
            .map_err(err)
    })
    .unwrap_or_else(|_| {
        Err(GeomError::parse(
            path,
            "LAS: the decoder failed on a malformed header",
        ))
    })
}

/// [`read`] after the checks.
fn decode(path: &Path) -> Result<Geometry, GeomError> {
    let err = |e: ::las::Error| GeomError::parse(path, format!("LAS: {e}"));
    let mut reader = ::las::Reader::from_path(path).map_err(err)?;
    let header = reader.header().clone();
    let format = *header.point_format();
    let standard = fields::fields(&format);
    let layout = Layout::read(&all_vlrs(&header), format.extra_bytes as usize);
    let total = header.number_of_points();
    let batch_points = BATCH
        .min(BATCH_BYTES / u64::from(format.len()).max(1))
        .max(1);
    let room = total.min(batch_points) as usize;
    let mut properties: Vec<Property> = standard
        .iter()
        .map(|&(name, scalar)| fields::empty(name, scalar, room))
        .chain(
            layout
                .slots
                .iter()
                .map(|s| fields::empty(&s.name, s.scalar, room)),
        )
        .collect();
    let mut positions = Vec::with_capacity(room);
    let transforms = *header.transforms();
    let mut batch = PointDataBuilder::new().for_header(&header).build();
    let mut read = 0;
    while read < total {
        let n = reader
            .fill_points(batch_points.min(total - read), &mut batch)
            .map_err(err)?;
        if n == 0 {
            return Err(GeomError::parse(
                path,
                format!("LAS: the header says {total} points, the file holds {read}"),
            ));
        }
        read += n;
        for record in batch.raw_bytes().chunks_exact(batch.record_len()) {
            let p = raw::Point::read_from(record, &format).map_err(err)?;
            positions.push(Vec3::new(
                transforms.x.direct(p.x),
                transforms.y.direct(p.y),
                transforms.z.direct(p.z),
            ));
            let (std_props, extra_props) = properties.split_at_mut(standard.len());
            for (prop, (name, _)) in std_props.iter_mut().zip(&standard) {
                fields::push(&mut prop.values, fields::get(&p, name));
            }
            for (prop, slot) in extra_props.iter_mut().zip(&layout.slots) {
                fields::push(&mut prop.values, slot.get(&p.extra_bytes));
            }
        }
    }
    let mut geometry = super::scan(path, positions, properties)?;
    geometry.metadata.las = Some(Box::new(header));
    Ok(geometry)
}

/// The header's VLRs then EVLRs.
fn all_vlrs(header: &Header) -> Vec<::las::Vlr> {
    header.all_vlrs().cloned().collect()
}

/// How a cloud is written: point format, transforms, extra bytes and what is lost.
struct Plan<'a> {
    format: Format,
    transforms: Vector<Transform>,
    /// The properties stored in the extra bytes, in layout order.
    extras: Vec<&'a Property>,
    layout: Layout,
    /// The kept header to start from (its records and fields; its point format only when
    /// `format` is it).
    kept: Option<&'a Header>,
    /// The range float intensity is measured in, mapped to 0..65535.
    intensity_range: [f64; 2],
    /// Write LAS 1.4 whatever the kept header's version (it cannot count the returns).
    needs_1_4: bool,
    /// What the write cannot keep, one phrase each.
    losses: Vec<String>,
}

/// What writing `cloud` as LAS (with the [`Metadata`] of its source) cannot keep,
/// one phrase each; empty when the write is lossless (positions at the file's scale).
pub fn losses(cloud: &PointCloud, metadata: &Metadata) -> Result<Vec<String>, GeomError> {
    Ok(plan(cloud, metadata, "")?.losses)
}

/// Chooses point format, transforms and extra bytes for `cloud`.
fn plan<'a>(
    cloud: &'a PointCloud,
    metadata: &'a Metadata,
    what: &str,
) -> Result<Plan<'a>, GeomError> {
    let kept = metadata.las.as_deref();
    let has = |name: &str| cloud.property(name).is_some();
    let exceeds = |name: &str, max: f64| {
        cloud
            .property(name)
            .is_some_and(|p| (0..p.values.len()).any(|i| p.values.get_f64(i) > max))
    };
    let extended = ["overlap", "scanner_channel", "scan_angle", "nir"]
        .into_iter()
        .any(has)
        || exceeds("classification", 31.0)
        || exceeds("return_number", 7.0)
        || exceeds("number_of_returns", 7.0);
    let kept_format = kept
        .map(|h| *h.point_format())
        .filter(|f| fields::fields(f).iter().all(|(name, _)| has(name)))
        .filter(|f| f.is_extended || !extended);
    let mut format = kept_format.unwrap_or_else(|| fresh_format(cloud, extended));
    let standard = fields::fields(&format);
    let mut losses = Vec::new();
    let (extras, long): (Vec<&Property>, Vec<&Property>) = cloud
        .properties
        .iter()
        .filter(|p| !standard.iter().any(|(name, _)| *name == p.name))
        .partition(|p| p.name.len() <= 32);
    if !long.is_empty() {
        losses.push(format!(
            "LAS cannot store {} (extra-bytes names hold at most 32 bytes); dropped",
            quoted(long.iter().map(|p| p.name.as_str()))
        ));
    }
    let layout = kept
        .map(|h| Layout::read(&all_vlrs(h), h.point_format().extra_bytes as usize))
        .filter(|l| l.stores(&extras))
        .unwrap_or_else(|| Layout::new(&extras));
    format.extra_bytes = u16::try_from(layout.size).map_err(|_| GeomError::Degenerate {
        what: what.into(),
        message: format!(
            "{} bytes of extra properties per point do not fit LAS (at most 65535)",
            layout.size
        ),
    })?;
    let float_intensity = cloud
        .property("intensity")
        .is_some_and(|p| matches!(p.values, PropertyValues::F32(_) | PropertyValues::F64(_)));
    let intensity_range = match metadata.e57_intensity_limits {
        Some([lo, hi]) if hi > lo => [lo, hi],
        _ => [0.0, 1.0],
    };
    if float_intensity {
        losses.push(format!(
            "LAS stores intensity as 16-bit integers; the float intensity is rescaled from [{}, {}] to 0..65535",
            intensity_range[0], intensity_range[1]
        ));
    }
    // Before 1.4 the header counts points by return number 1 to 5 only, in 32 bits.
    let legacy = kept.is_some_and(|h| h.version() < ::las::Version::new(1, 4));
    let needs_1_4 = legacy && (exceeds("return_number", 5.0) || cloud.len() > u32::MAX as usize);
    if needs_1_4 {
        losses.push(
            "return numbers above 5 (or over 2^32 points) need LAS 1.4; the file is written as 1.4"
                .into(),
        );
    }
    let transforms = match kept.map(|h| *h.transforms()) {
        Some(t) if fits(cloud, &t) => t,
        other => {
            if let Some(t) = other {
                losses.push(format!(
                    "the source's LAS scale/offset ({} {} {}) no longer fit the coordinates; new ones chosen",
                    t.x, t.y, t.z
                ));
            }
            fresh_transforms(cloud, what)?
        }
    };
    Ok(Plan {
        format,
        transforms,
        extras,
        layout,
        kept,
        needs_1_4,
        intensity_range,
        losses,
    })
}

/// `names` quoted and joined with commas.
pub(super) fn quoted<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The smallest point format holding the standard fields `cloud` has: 0–5 unless `extended`.
fn fresh_format(cloud: &PointCloud, extended: bool) -> Format {
    let has = |name: &str| cloud.property(name).is_some();
    let gps = has("gps_time");
    let colour = ["red", "green", "blue"].into_iter().all(has);
    let nir = has("nir");
    let wave = [
        "wavepacket_index",
        "wavepacket_offset",
        "wavepacket_size",
        "return_point_wave_location",
        "x_t",
        "y_t",
        "z_t",
    ]
    .into_iter()
    .all(has);
    let n = match (extended, wave, colour) {
        (false, false, _) => u8::from(gps) + 2 * u8::from(colour),
        (false, true, false) => 4,
        (false, true, true) => 5,
        (true, false, false) => 6,
        (true, false, true) if nir => 8,
        (true, false, true) => 7,
        (true, true, false) => 9,
        (true, true, true) => 10,
    };
    Format::new(n).expect("point formats 0-10 exist")
}

/// True when every position of `cloud` lies on the 32-bit grid of `t`.
fn fits(cloud: &PointCloud, t: &Vector<Transform>) -> bool {
    let ok = |t: &Transform, x: f64| {
        let n = ((x - t.offset) / t.scale).round();
        (f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&n)
    };
    cloud
        .positions
        .iter()
        .all(|p| ok(&t.x, p.x) && ok(&t.y, p.y) && ok(&t.z, p.z))
}

/// Per axis: offset at the middle of the bounds, the finest power-of-ten scale that fits.
fn fresh_transforms(cloud: &PointCloud, what: &str) -> Result<Vector<Transform>, GeomError> {
    let (lo, hi) = cloud.bounds().ok_or_else(|| GeomError::Degenerate {
        what: what.into(),
        message: "the cloud has no points".into(),
    })?;
    let transform = |k: usize| {
        let offset = (lo[k] + hi[k]) / 2.0;
        let half = (hi[k] - lo[k]) / 2.0;
        let scale = SCALES
            .into_iter()
            .find(|s| half / s < 2.0e9)
            .ok_or_else(|| GeomError::Degenerate {
                what: what.into(),
                message: format!(
                    "the extent {:e} along axis {k} is too large for LAS",
                    hi[k] - lo[k]
                ),
            })?;
        Ok::<_, GeomError>(Transform { scale, offset })
    };
    Ok(Vector {
        x: transform(0)?,
        y: transform(1)?,
        z: transform(2)?,
    })
}

/// Writes `cloud` as LAS (LAS 1.4 unless a kept header says otherwise), LASzip-compressed when
/// `compressed`, atomically. `metadata` is that of the file the cloud was read from (its LAS
/// header, its E57 intensity limits), if any.
pub fn write(
    path: &Path,
    cloud: &PointCloud,
    metadata: &Metadata,
    compressed: bool,
) -> Result<(), GeomError> {
    let what = path.display().to_string();
    cloud.validate(&what)?;
    let err = |e: ::las::Error| GeomError::parse(path, format!("LAS: {e}"));
    let mut plan = plan(cloud, metadata, &what)?;
    plan.format.is_compressed = compressed;
    let header = header(&plan).map_err(err)?;
    let standard = fields::fields(&plan.format);
    let columns: Vec<(&str, Option<&Property>)> = standard
        .iter()
        .map(|&(name, _)| (name, cloud.property(name)))
        .collect();
    let mut values = vec![0.0; columns.len()];
    let mut writer = ::las::Writer::new(Cursor::new(Vec::new()), header).map_err(err)?;
    let mut extra = vec![0u8; plan.layout.size];
    for start in (0..cloud.len()).step_by(BATCH as usize) {
        let end = (start + BATCH as usize).min(cloud.len());
        let mut bytes = Vec::with_capacity((end - start) * plan.format.len() as usize);
        for i in start..end {
            for (v, &(name, prop)) in values.iter_mut().zip(&columns) {
                *v = match prop {
                    Some(p) => standard_value(path, name, &p.values, i, &plan)?,
                    None => 0.0,
                };
            }
            let mut p = fields::encode(&plan.format, |name| {
                columns
                    .iter()
                    .position(|(n, _)| *n == name)
                    .map_or(0.0, |k| values[k])
            });
            let q = cloud.positions[i];
            p.x = plan.transforms.x.inverse(q.x).map_err(err)?;
            p.y = plan.transforms.y.inverse(q.y).map_err(err)?;
            p.z = plan.transforms.z.inverse(q.z).map_err(err)?;
            for (slot, prop) in plan.layout.slots.iter().zip(&plan.extras) {
                slot.put(&mut extra, prop.values.get_f64(i));
            }
            p.extra_bytes.clone_from(&extra);
            p.write_to(&mut bytes, &plan.format).map_err(err)?;
        }
        let data = PointDataBuilder::new()
            .with_format(plan.format)
            .with_transforms(plan.transforms)
            .build_from_bytes(bytes)
            .map_err(err)?;
        writer.write_points(&data).map_err(err)?;
    }
    let bytes = writer.into_inner().map_err(err)?.into_inner();
    write_atomic(path, |w| w.write_all(&bytes))
}

/// The header for `plan`: the kept one (without its LASzip and extra-bytes records, which the
/// writer and the layout supply) or a new LAS 1.4 one.
fn header(plan: &Plan) -> Result<Header, ::las::Error> {
    let mut builder = match plan.kept {
        Some(h) => Builder::from(h.clone()),
        None => {
            let mut b = Builder::from((1, 4));
            b.generating_software = "ffdkit".into();
            b
        }
    };
    let position = builder.vlrs.iter().position(is_extra_bytes_vlr);
    let drop = |v: &::las::Vlr| !is_extra_bytes_vlr(v) && !::las::laz::is_laszip_vlr(v);
    builder.vlrs.retain(drop);
    builder.evlrs.retain(drop);
    if let Some(vlr) = &plan.layout.vlr {
        let at = position
            .unwrap_or(builder.vlrs.len())
            .min(builder.vlrs.len());
        builder.vlrs.insert(at, vlr.clone());
    }
    builder.point_format = plan.format;
    builder.transforms = plan.transforms;
    if plan.needs_1_4 || !builder.version.supports_point_format(plan.format) {
        builder.version = ::las::Version::new(1, 4);
    }
    builder.into_header()
}

/// Value `i` of the standard field `name`, checked against the field's range in `format`.
/// Intensity and colour convert as the module documentation says; other integer fields must
/// hold integers.
fn standard_value(
    path: &Path,
    name: &str,
    values: &PropertyValues,
    i: usize,
    plan: &Plan,
) -> Result<f64, GeomError> {
    let format = &plan.format;
    if name == "intensity" {
        return Ok(to_u16(values, i, false, plan.intensity_range).into());
    }
    if matches!(name, "red" | "green" | "blue") {
        return Ok(to_u16(values, i, true, [0.0, 1.0]).into());
    }
    let v = values.get_f64(i);
    let (lo, hi) = fields::range(name, format);
    let integer = !matches!(
        name,
        "gps_time" | "return_point_wave_location" | "x_t" | "y_t" | "z_t"
    );
    if integer && (!(lo..=hi).contains(&v) || v.fract() != 0.0) {
        return Err(GeomError::Unsupported {
            path: path.into(),
            message: format!(
                "{name} {v} of point {i} does not fit LAS point format {} (integers {lo}..{hi})",
                format.to_u8().unwrap_or(0)
            ),
        });
    }
    Ok(v)
}

/// Powers of ten from 10⁻⁹ to 10⁹, exactly as parsed from their decimal form.
const SCALES: [f64; 19] = [
    1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7,
    1e8, 1e9,
];

/// Value `i` as a 16-bit LAS value: integers as they are (8-bit colour × 257 when
/// `widen_u8`), floats mapped from `[lo, hi]` to 0..65535, clamped to 0..65535.
fn to_u16(values: &PropertyValues, i: usize, widen_u8: bool, [lo, hi]: [f64; 2]) -> u16 {
    let v = match values {
        PropertyValues::U8(v) if widen_u8 => return v[i] as u16 * 257,
        PropertyValues::F32(_) | PropertyValues::F64(_) => {
            (values.get_f64(i) - lo) / (hi - lo) * 65535.0
        }
        _ => values.get_f64(i),
    };
    v.round().clamp(0.0, 65535.0) as u16
}
