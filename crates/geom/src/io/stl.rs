//! STL through `stl_io`: ASCII and binary reading, binary writing.
//!
//! STL stores unindexed triangles with `f32` corners; `stl_io` welds corners with identical bits
//! into shared vertices, which gives back the indexed mesh. Positions are therefore `f32`
//! ([`Scalar::F32`]); writing narrows `f64` vertices to `f32`.
//!
//! Before handing bytes to `stl_io` we decide ASCII or binary ourselves: `stl_io` calls any file
//! whose first line starts with `solid ` ASCII, yet many binary exporters begin their 80-byte
//! header with `solid`, and it calls a file starting with a bare `solid` line binary. A file is
//! binary when its size is exactly `84 + 50 × count`; the triangle count in the header is
//! checked against the size first, so a truncated file is an error naming both.

use std::io::Cursor;
use std::path::Path;

use super::Geometry;
use super::atomic::write_atomic;
use crate::cloud::{PointCloud, Scalar};
use crate::error::GeomError;
use crate::{Vec3, mesh::TriMesh};

/// Parses an ASCII or binary STL file held in `bytes`. `path` names the file in errors.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Geometry, GeomError> {
    let count = bytes
        .get(80..84)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as u64);
    let binary_len = count.map(|c| 84 + 50 * c);
    let mut input = bytes.to_vec();
    if binary_len == Some(bytes.len() as u64) {
        // The header is free text; blank it so `stl_io` cannot mistake it for ASCII.
        input[..80].fill(0);
    } else if bytes.starts_with(b"solid") {
        if bytes.get(5).is_none_or(|&b| b != b' ') {
            input.insert(5, b' ');
        }
    } else {
        return Err(GeomError::parse(
            path,
            match binary_len {
                Some(need) => format!(
                    "binary STL header says {} triangles ({need} bytes), but the file has {} bytes (truncated?)",
                    count.unwrap_or_default(),
                    bytes.len()
                ),
                None => format!("{} bytes is too short for STL", bytes.len()),
            },
        ));
    }
    let mesh = stl_io::read_stl(&mut Cursor::new(input))
        .map_err(|e| GeomError::parse(path, format!("STL: {e}")))?;
    let positions = mesh
        .vertices
        .iter()
        .map(|v| Vec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
        .collect();
    let triangles = mesh
        .faces
        .iter()
        .map(|f| {
            f.vertices.map(|i| {
                u32::try_from(i)
                    .map_err(|_| GeomError::parse(path, "STL has more than 2^32 vertices"))
            })
        })
        .map(|[a, b, c]| Ok([a?, b?, c?]))
        .collect::<Result<Vec<_>, GeomError>>()?;
    let mut cloud = PointCloud::from_positions(positions);
    cloud.position_scalar = Scalar::F32;
    let geometry = Geometry {
        cloud,
        triangles,
        metadata: Default::default(),
    };
    geometry.validate(&path.display().to_string())?;
    if geometry.triangles.is_empty() {
        return Err(GeomError::Degenerate {
            what: path.display().to_string(),
            message: "the STL file has no triangles".into(),
        });
    }
    Ok(geometry)
}

/// Writes the triangles over `cloud`'s positions as binary STL (corners narrowed to `f32`,
/// facet normals from the corners' cross product, zero for degenerate triangles), atomically.
pub fn write(path: &Path, cloud: &PointCloud, triangles: &[[u32; 3]]) -> Result<(), GeomError> {
    super::validate(cloud, triangles, &path.display().to_string())?;
    let mesh = TriMesh::new(cloud.positions.clone(), triangles.to_vec());
    mesh.validate(&path.display().to_string())?;
    let vertex = |p: Vec3| stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32]);
    let facets: Vec<stl_io::Triangle> = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            let n = (b - a)
                .cross(&(c - a))
                .try_normalize(0.0)
                .unwrap_or_else(Vec3::zeros);
            stl_io::Triangle {
                normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                vertices: [vertex(a), vertex(b), vertex(c)],
            }
        })
        .collect();
    write_atomic(path, |mut w| stl_io::write_stl(&mut w, facets.iter()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n\
facet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";

    fn parse_bytes(bytes: &[u8]) -> Result<Geometry, GeomError> {
        parse(bytes, Path::new("t.stl"))
    }

    #[test]
    fn ascii_with_bare_solid_line_is_welded() {
        let g = parse_bytes(ASCII.as_bytes()).unwrap();
        assert_eq!(g.cloud.len(), 4, "shared corners welded");
        assert_eq!(g.triangles, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn binary_whose_header_starts_with_solid() {
        let mut bytes = b"solid exported by a CAD program".to_vec();
        bytes.resize(80, b' ');
        bytes.extend(1u32.to_le_bytes());
        for c in [
            0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0, 0.0,
        ] {
            bytes.extend(c.to_le_bytes());
        }
        bytes.extend([0, 0]);
        let g = parse_bytes(&bytes).unwrap();
        assert_eq!(g.cloud.positions[1], Vec3::new(2.0, 0.0, 0.0));
        assert_eq!(g.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn malformed_files_are_errors() {
        let mut bytes = vec![0u8; 80];
        bytes.extend(2u32.to_le_bytes());
        bytes.extend([0u8; 60]);
        let e = parse_bytes(&bytes).unwrap_err().to_string();
        assert!(
            e.contains("says 2 triangles (184 bytes), but the file has 144 bytes"),
            "{e}"
        );
        let e = parse_bytes(&ASCII.as_bytes()[..ASCII.len() - 40])
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.stl: STL:"), "{e}");
        let e = parse_bytes(ASCII.replace("vertex 1 1 0", "vertex 1 x 0").as_bytes())
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.stl"), "{e}");
        assert!(
            parse_bytes(b"abc")
                .unwrap_err()
                .to_string()
                .contains("too short")
        );
        let e = parse_bytes(b"solid empty\nendsolid empty\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no points") || e.contains("no triangles"), "{e}");
    }
}
