//! The bulk read of the common scan layout: a binary file whose only element is `vertex` with
//! exactly `x`, `y`, `z` of one scalar type, in that order. Such a body is `count × 3` values
//! and nothing else, so it is read straight into its destination instead of into a copy of the
//! whole file: `double` coordinates land in the positions themselves (byte-swapped in place
//! when the file's byte order is not the machine's, with the finiteness check in the same
//! pass), other types into one body buffer decoded by the packed loop. The result equals the
//! general decoder's ([`super::parse`]) bit for bit; any other layout, and any file whose size
//! does not match its header (the general path names the problem), takes the general path.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use super::PlyEncoding;
use super::binary::packed_decode;
use super::header::{Header, Kind, parse_header};
use super::value::size_of;
use crate::Vec3;
use crate::cloud::{PointCloud, Scalar};
use crate::error::GeomError;
use crate::io::Geometry;

/// Bytes read to find the header; a longer header takes the general path.
const PREFIX: u64 = 64 * 1024;

/// The scalar type of the packed `x y z` layout [`read`] takes, and whether it is big-endian,
/// or `None` for any other header.
fn packed_layout(header: &Header) -> Option<(Scalar, bool)> {
    let big = match header.encoding {
        PlyEncoding::Ascii => return None,
        PlyEncoding::BinaryLittleEndian => false,
        PlyEncoding::BinaryBigEndian => true,
    };
    let [vertex] = &header.elements[..] else {
        return None;
    };
    let [x, y, z] = &vertex.properties[..] else {
        return None;
    };
    if vertex.name != "vertex" || [&x.name, &y.name, &z.name] != ["x", "y", "z"] {
        return None;
    }
    match (x.kind, y.kind, z.kind) {
        (Kind::Scalar(s), Kind::Scalar(t), Kind::Scalar(u)) if s == t && t == u => Some((s, big)),
        _ => None,
    }
}

/// The file at `path` read by the bulk path, or `Ok(None)` when its layout is not the packed
/// one (or its size does not match the header): the caller then takes the general path.
/// The cloud is validated ([`PointCloud::validate`], one pass over the coordinates).
pub(super) fn read(path: &Path) -> Result<Option<Geometry>, GeomError> {
    let io = |e| GeomError::io(path, e);
    let mut file = File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    let mut prefix = Vec::with_capacity(size.min(PREFIX) as usize);
    (&mut file)
        .take(PREFIX)
        .read_to_end(&mut prefix)
        .map_err(io)?;
    let Ok(header) = parse_header(&prefix, path) else {
        return Ok(None);
    };
    let Some((scalar, big)) = packed_layout(&header) else {
        return Ok(None);
    };
    let count = header.elements[0].count;
    let body = count.checked_mul(3 * size_of(scalar));
    if body.and_then(|b| b.checked_add(header.body_start)) != usize::try_from(size).ok() {
        return Ok(None);
    }
    let body = body.expect("checked above");
    // The part of the body the prefix already holds.
    let start = prefix.len().min(header.body_start + body);
    let mut read_body = |into: &mut [u8]| -> Result<(), GeomError> {
        let have = start - header.body_start;
        into[..have].copy_from_slice(&prefix[header.body_start..start]);
        file.read_exact(&mut into[have..]).map_err(io)
    };
    let positions = if scalar == Scalar::F64 {
        let mut positions: Vec<Vec3> = bytemuck::zeroed_vec(count);
        read_body(bytemuck::cast_slice_mut(&mut positions))?;
        if big != cfg!(target_endian = "big") {
            let values: &mut [f64] = bytemuck::cast_slice_mut(&mut positions);
            values
                .iter_mut()
                .for_each(|v| *v = f64::from_bits(v.to_bits().swap_bytes()));
        }
        positions
    } else {
        let mut bytes = vec![0u8; body];
        read_body(&mut bytes)?;
        packed_decode(&bytes, scalar, big)
    };
    let cloud = PointCloud {
        positions,
        properties: Vec::new(),
        position_scalar: scalar,
    };
    cloud.validate(&path.display().to_string())?;
    Ok(Some(Geometry::from_cloud(cloud)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::{Property, PropertyValues};
    use crate::io::ply;
    use crate::io::ply::value::SCALARS;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// `n` seeded points whose coordinates every scalar type holds exactly (small integers for
    /// the integer types, floats of that precision otherwise).
    fn cloud(scalar: Scalar, n: usize, seed: u64) -> PointCloud {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let positions = (0..n)
            .map(|_| {
                Vec3::from_fn(|_, _| match scalar {
                    Scalar::F64 => rng.random_range(-1e3..1e3),
                    Scalar::F32 => rng.random_range(-1e3f32..1e3) as f64,
                    _ => rng.random_range(0..100) as f64,
                })
            })
            .collect();
        PointCloud {
            positions,
            properties: Vec::new(),
            position_scalar: scalar,
        }
    }

    /// Writes `cloud` to a file and returns the bulk read, the general decoder's result on the
    /// same bytes, and the bytes.
    fn both(
        cloud: &PointCloud,
        encoding: PlyEncoding,
    ) -> (Option<Geometry>, Result<Geometry, GeomError>, Vec<u8>) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.ply");
        ply::write(&path, cloud, &[], encoding).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let fast = read(&path).unwrap();
        (fast, ply::parse(&bytes, &path), bytes)
    }

    #[test]
    fn the_bulk_read_equals_the_general_decoder_for_every_type_and_byte_order() {
        for (k, scalar) in SCALARS.into_iter().enumerate() {
            for encoding in [
                PlyEncoding::BinaryLittleEndian,
                PlyEncoding::BinaryBigEndian,
            ] {
                // Bodies shorter and longer than the header prefix.
                for n in [5, 40_000] {
                    let c = cloud(scalar, n, k as u64);
                    let (fast, general, bytes) = both(&c, encoding);
                    let fast = fast.unwrap_or_else(|| panic!("{scalar:?} {encoding:?} fell back"));
                    assert_eq!(fast, general.unwrap(), "{scalar:?} {encoding:?}");
                    assert_eq!(fast.cloud, c, "{scalar:?} {encoding:?}");
                    // And it writes back byte for byte.
                    let mut again = Vec::new();
                    ply::encode(&fast.cloud, &[], encoding, &mut again).unwrap();
                    assert_eq!(again, bytes);
                }
            }
        }
    }

    #[test]
    fn other_layouts_fall_back_to_the_general_path() {
        let mut with_colour = cloud(Scalar::F64, 10, 1);
        with_colour.properties.push(Property {
            name: "red".into(),
            values: PropertyValues::U8((0..10).collect()),
        });
        let (fast, general, _) = both(&with_colour, PlyEncoding::BinaryLittleEndian);
        assert!(fast.is_none(), "an extra property");
        assert_eq!(general.unwrap().cloud, with_colour);
        let (fast, _, _) = both(&cloud(Scalar::F64, 10, 2), PlyEncoding::Ascii);
        assert!(fast.is_none(), "ASCII");
        // x, y, z of mixed types, reordered, or followed by faces.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.ply");
        let mixed = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty double z\nend_header\n";
        let reordered = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float y\nproperty float x\nproperty float z\nend_header\n";
        let faces = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
        for (header, body) in [(mixed, 16), (reordered, 12), (faces, 12)] {
            let mut bytes = header.as_bytes().to_vec();
            bytes.extend(std::iter::repeat_n(0u8, body));
            std::fs::write(&path, &bytes).unwrap();
            assert!(read(&path).unwrap().is_none(), "{header}");
            assert_eq!(
                ply::read(&path).unwrap(),
                ply::parse(&bytes, &path).unwrap()
            );
        }
    }

    #[test]
    fn truncated_or_padded_files_get_the_general_error() {
        let (_, _, bytes) = both(&cloud(Scalar::F64, 100, 3), PlyEncoding::BinaryBigEndian);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.ply");
        let mut padded = bytes.clone();
        padded.push(0);
        for file in [&bytes[..bytes.len() - 1], &padded[..]] {
            std::fs::write(&path, file).unwrap();
            assert!(read(&path).unwrap().is_none());
            let general = ply::parse(file, &path).unwrap_err().to_string();
            assert_eq!(ply::read(&path).unwrap_err().to_string(), general);
        }
    }

    #[test]
    fn non_finite_coordinates_are_the_validation_error_in_either_byte_order() {
        for encoding in [
            PlyEncoding::BinaryLittleEndian,
            PlyEncoding::BinaryBigEndian,
        ] {
            for scalar in [Scalar::F32, Scalar::F64] {
                let mut c = cloud(scalar, 50, 4);
                c.positions[17].y = f64::NAN;
                let dir = tempfile::tempdir().unwrap();
                let path = dir.path().join("c.ply");
                // The writer refuses a non-finite cloud: encode by hand.
                let mut bytes = Vec::new();
                ply::encode(&c, &[], encoding, &mut bytes).unwrap();
                std::fs::write(&path, &bytes).unwrap();
                let fast = read(&path).unwrap_err().to_string();
                assert_eq!(fast, ply::parse(&bytes, &path).unwrap_err().to_string());
                assert!(fast.contains("17"), "{fast}");
            }
        }
    }
}
