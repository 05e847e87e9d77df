//! Binary PLY bodies, either byte order (`BE` = big-endian), decoded and encoded in bulk.

use std::io::Write;
use std::path::Path;

use super::header::{Element, Header, Kind};
use super::value::{Num, read_f64, size_of, with_num};
use super::{Faces, Layout, offsets};
use crate::Vec3;
use crate::cloud::{PointCloud, Property, Scalar};
use crate::error::GeomError;
use crate::io::Geometry;

/// Decodes the body of `bytes` (the whole file) as described by `header`.
pub(super) fn decode<const BE: bool>(
    header: &Header,
    bytes: &[u8],
    layout: &Layout,
    path: &Path,
) -> Result<Geometry, GeomError> {
    let mut pos = header.body_start;
    let mut cloud = None;
    let vertices = header.elements[layout.vertex].count;
    let mut faces = Faces::new(vertices, 0);
    for (e, el) in header.elements.iter().enumerate() {
        let truncated = |at: usize, need: usize| {
            GeomError::parse(
                path,
                format!(
                    "truncated PLY body: element '{}' ({} records) needs {need} bytes from byte {at}, the file has {}",
                    el.name,
                    el.count,
                    bytes.len() - at.min(bytes.len())
                ),
            )
        };
        if e == layout.vertex {
            let stride = el.stride().expect("Layout::of rejects vertex lists");
            let len = el
                .count
                .checked_mul(stride)
                .filter(|&l| l <= bytes.len() - pos)
                .ok_or_else(|| truncated(pos, el.count.saturating_mul(stride)))?;
            cloud = Some(decode_vertices::<BE>(&bytes[pos..pos + len], el, layout));
            pos += len;
        } else if let Some(stride) = el
            .stride()
            .filter(|_| layout.face.is_none_or(|(f, _)| f != e))
        {
            let len = el
                .count
                .checked_mul(stride)
                .filter(|&l| l <= bytes.len() - pos)
                .ok_or_else(|| truncated(pos, el.count.saturating_mul(stride)))?;
            pos += len;
        } else {
            // Records of varying size: walk them, collecting faces if this is the face element.
            if el
                .count
                .checked_mul(el.min_record_bytes())
                .is_none_or(|l| l > bytes.len() - pos)
            {
                return Err(truncated(
                    pos,
                    el.count.saturating_mul(el.min_record_bytes()),
                ));
            }
            let list = layout.face.filter(|&(f, _)| f == e).map(|(_, p)| p);
            if list.is_some() {
                faces = Faces::new(vertices, el.count);
            }
            pos = walk::<BE>(bytes, pos, el, list, &mut faces, path)?;
        }
    }
    if pos != bytes.len() {
        return Err(GeomError::parse(
            path,
            format!(
                "{} bytes after the last PLY element at byte {pos} (are the header's counts right?)",
                bytes.len() - pos
            ),
        ));
    }
    let cloud = cloud.expect("Layout::of found the vertex element");
    Ok(Geometry {
        cloud,
        triangles: faces.triangles,
        metadata: Default::default(),
    })
}

/// Walks the records of `el` starting at byte `pos`, handing list property `list` (if any) to
/// `faces`. Returns the byte after the last record.
fn walk<const BE: bool>(
    bytes: &[u8],
    mut pos: usize,
    el: &Element,
    list: Option<usize>,
    faces: &mut Faces,
    path: &Path,
) -> Result<usize, GeomError> {
    let err = |at: usize, message: String| {
        GeomError::parse(
            path,
            format!("PLY element '{}' at byte {at}: {message}", el.name),
        )
    };
    let take = |pos: usize, n: usize| -> Result<&[u8], GeomError> {
        bytes
            .get(pos..pos.saturating_add(n))
            .ok_or_else(|| err(pos, "the file ends inside this element (truncated)".into()))
    };
    for record in 0..el.count {
        for (p, prop) in el.properties.iter().enumerate() {
            match prop.kind {
                Kind::Scalar(s) => {
                    take(pos, size_of(s))?;
                    pos += size_of(s);
                }
                Kind::List { count, item } => {
                    let n = read_f64(count, take(pos, size_of(count))?, BE);
                    if n < 0.0 {
                        return Err(err(
                            pos,
                            format!(
                                "record {record}: list '{}' has negative length {n}",
                                prop.name
                            ),
                        ));
                    }
                    pos += size_of(count);
                    let n = n as usize;
                    let isize = size_of(item);
                    let items = take(pos, n * isize)?;
                    if list == Some(p) {
                        faces.begin();
                        for c in items.chunks_exact(isize) {
                            faces
                                .corner(record, read_f64(item, c, BE))
                                .map_err(|m| err(pos, m))?;
                        }
                        faces.end(record).map_err(|m| err(pos, m))?;
                    }
                    pos += n * isize;
                }
            }
        }
    }
    Ok(pos)
}

/// Decodes the vertex block (exactly `count × stride` bytes) column by column.
fn decode_vertices<const BE: bool>(block: &[u8], el: &Element, layout: &Layout) -> PointCloud {
    let stride = el.stride().expect("vertex properties are scalars");
    let offsets = offsets(el);
    let scalar = |i: usize| match el.properties[i].kind {
        Kind::Scalar(s) => s,
        Kind::List { .. } => unreachable!("vertex properties are scalars"),
    };
    let [ix, iy, iz] = layout.xyz;
    let o = [offsets[ix], offsets[iy], offsets[iz]];
    let (sx, sy, sz) = (scalar(ix), scalar(iy), scalar(iz));
    let (positions, position_scalar) = if sx == sy && sy == sz {
        let packed = o == [0, size_of(sx), 2 * size_of(sx)] && stride == 3 * size_of(sx);
        let positions = if packed {
            packed_decode(block, sx, BE)
        } else {
            with_num!(sx, T => positions::<T, BE>(block, stride, o))
        };
        (positions, sx)
    } else {
        let positions = block
            .chunks_exact(stride)
            .map(|r| {
                let at = |k: usize, s: Scalar| read_f64(s, &r[o[k]..o[k] + size_of(s)], BE);
                Vec3::new(at(0, sx), at(1, sy), at(2, sz))
            })
            .collect();
        (positions, Scalar::F64)
    };
    let properties = el
        .properties
        .iter()
        .enumerate()
        .filter(|(i, _)| !layout.xyz.contains(i))
        .map(|(i, p)| Property {
            name: p.name.clone(),
            values: with_num!(scalar(i), T => T::wrap(column::<T, BE>(block, stride, offsets[i]))),
        })
        .collect();
    PointCloud {
        positions,
        properties,
        position_scalar,
    }
}

/// Positions from a block of records of exactly three `scalar` values (big-endian when `big`).
pub(super) fn packed_decode(block: &[u8], scalar: Scalar, big: bool) -> Vec<Vec3> {
    let s = size_of(scalar);
    match (scalar, big) {
        (Scalar::F32, false) => packed_positions::<f32, 12, false>(block),
        (Scalar::F32, true) => packed_positions::<f32, 12, true>(block),
        (Scalar::F64, false) => packed_positions::<f64, 24, false>(block),
        (Scalar::F64, true) => packed_positions::<f64, 24, true>(block),
        (_, false) => with_num!(scalar, T => positions::<T, false>(block, 3 * s, [0, s, 2 * s])),
        (_, true) => with_num!(scalar, T => positions::<T, true>(block, 3 * s, [0, s, 2 * s])),
    }
}

/// Positions from records of exactly three `T` (`N = 3 × T::SIZE` bytes): the hot loop.
fn packed_positions<T: Num, const N: usize, const BE: bool>(block: &[u8]) -> Vec<Vec3> {
    let (records, _) = block.as_chunks::<N>();
    let s = T::SIZE;
    records
        .iter()
        .map(|r| {
            Vec3::new(
                T::read::<BE>(&r[..s]).to_f64(),
                T::read::<BE>(&r[s..2 * s]).to_f64(),
                T::read::<BE>(&r[2 * s..]).to_f64(),
            )
        })
        .collect()
}

/// Positions from records of `stride` bytes with `x`, `y`, `z` of type `T` at offsets `o`.
fn positions<T: Num, const BE: bool>(block: &[u8], stride: usize, o: [usize; 3]) -> Vec<Vec3> {
    let at = |r: &[u8], k: usize| T::read::<BE>(&r[o[k]..o[k] + T::SIZE]).to_f64();
    block
        .chunks_exact(stride)
        .map(|r| Vec3::new(at(r, 0), at(r, 1), at(r, 2)))
        .collect()
}

/// One column of type `T` at byte `offset` of each `stride`-byte record.
fn column<T: Num, const BE: bool>(block: &[u8], stride: usize, offset: usize) -> Vec<T> {
    block
        .chunks_exact(stride)
        .map(|r| T::read::<BE>(&r[offset..offset + T::SIZE]))
        .collect()
}

/// Records encoded per buffer fill: the vertex block goes out in pieces of this many records,
/// so writing a large cloud needs no buffer of its size.
const RECORDS_PER_WRITE: usize = 1 << 15;

/// Encodes the body: the vertex block filled column by column ([`RECORDS_PER_WRITE`] records at
/// a time), then the faces. Packed `double` positions in the machine's byte order and no other
/// property (the common scan layout) are written straight from the positions.
pub(super) fn encode<const BE: bool>(
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let native = BE == cfg!(target_endian = "big");
    if native && cloud.position_scalar == Scalar::F64 && cloud.properties.is_empty() {
        w.write_all(bytemuck::cast_slice(&cloud.positions))?;
    } else {
        encode_vertices::<BE>(cloud, w)?;
    }
    let mut faces = vec![0u8; triangles.len() * 13];
    for (r, t) in faces.chunks_exact_mut(13).zip(triangles) {
        r[0] = 3;
        for k in 0..3 {
            (t[k] as i32).write::<BE>(&mut r[1 + 4 * k..5 + 4 * k]);
        }
    }
    w.write_all(&faces)
}

/// The vertex block, column by column into a buffer of [`RECORDS_PER_WRITE`] records.
fn encode_vertices<const BE: bool>(cloud: &PointCloud, w: &mut dyn Write) -> std::io::Result<()> {
    let ps = size_of(cloud.position_scalar);
    let stride = 3 * ps
        + cloud
            .properties
            .iter()
            .map(|p| size_of(p.values.scalar()))
            .sum::<usize>();
    let mut block = vec![0u8; cloud.len().min(RECORDS_PER_WRITE) * stride];
    for first in (0..cloud.len()).step_by(RECORDS_PER_WRITE) {
        let records = (cloud.len() - first).min(RECORDS_PER_WRITE);
        let block = &mut block[..records * stride];
        let range = first..first + records;
        with_num!(cloud.position_scalar, T => {
            for (r, p) in block.chunks_exact_mut(stride).zip(&cloud.positions[range.clone()]) {
                for k in 0..3 {
                    T::from_f64(p[k]).write::<BE>(&mut r[k * ps..(k + 1) * ps]);
                }
            }
        });
        let mut offset = 3 * ps;
        for p in &cloud.properties {
            with_num!(p.values.scalar(), T => {
                let values = T::unwrap(&p.values).expect("scalar() names the variant");
                for (r, &v) in block.chunks_exact_mut(stride).zip(&values[range.clone()]) {
                    v.write::<BE>(&mut r[offset..offset + T::SIZE]);
                }
                offset += T::SIZE;
            });
        }
        w.write_all(block)?;
    }
    Ok(())
}
