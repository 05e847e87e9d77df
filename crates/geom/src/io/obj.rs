//! Wavefront OBJ: vertices (`v x y z`) and faces (`f a b c …`), polygons fanned into triangles.
//!
//! Our own small reader rather than `tobj`: `tobj` keeps only vertices that faces use, renumbers
//! them in order of first use, and reports errors without line numbers; an OBJ point cloud (only
//! `v` lines) would come back empty. Here every vertex is kept in file order, face corners may be
//! `v`, `v/vt`, `v//vn` or `v/vt/vn` with 1-based or negative (relative) indices, and everything
//! else (texture coordinates, normals, groups, materials, lines) is skipped; skipped normals,
//! texture coordinates and vertex colours (`v x y z r g b`) are reported in
//! [`Metadata::read_warnings`](super::Metadata::read_warnings). Coordinates are read
//! and written as `f64` in Rust's shortest round-trip form, so a round trip is exact.

use std::io::Write;
use std::path::Path;

use super::Geometry;
use super::atomic::write_atomic;
use crate::Vec3;
use crate::cloud::PointCloud;
use crate::error::GeomError;

/// Parses OBJ text. `path` names the file in errors, which give the line.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Geometry, GeomError> {
    let mut positions: Vec<Vec3> = Vec::new();
    let mut triangles = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    // Lines holding data that is not read: `vn`, `vt`, and `v` with colour after x, y, z.
    let (mut normals, mut texture, mut coloured) = (0usize, 0usize, 0usize);
    for (i, raw) in super::text::lines(bytes, path, "OBJ")?.enumerate() {
        // Only the data lines need be text; names and comments may be in any encoding.
        let line = match super::text::line_text(raw, i + 1, path) {
            Ok(line) => line,
            Err(e) => {
                let keyword = raw.split(u8::is_ascii_whitespace).find(|w| !w.is_empty());
                if matches!(keyword, Some(b"v" | b"vn" | b"vt" | b"f")) {
                    return Err(e);
                }
                continue;
            }
        };
        let err = |message: String| GeomError::parse(path, format!("line {}: {message}", i + 1));
        let mut words = line.split_ascii_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    let w = words
                        .next()
                        .ok_or_else(|| err(format!("vertex has {k} coordinates; it needs 3")))?;
                    *slot = w
                        .parse()
                        .map_err(|_| err(format!("'{w}' is not a number")))?;
                }
                positions.push(Vec3::new(c[0], c[1], c[2]));
                // `v x y z w` is homogeneous (w read as 1); three more numbers are a colour.
                coloured += usize::from(words.count() >= 3);
            }
            Some("vn") => normals += 1,
            Some("vt") => texture += 1,
            Some("f") => {
                corners.clear();
                for w in words {
                    let v = w.split('/').next().unwrap_or_default();
                    let index: i64 = v.parse().map_err(|_| {
                        err(format!(
                            "'{w}' is not a face corner (v, v/vt, v//vn or v/vt/vn)"
                        ))
                    })?;
                    let n = positions.len() as i64;
                    let zero_based = if index < 0 { n + index } else { index - 1 };
                    if index == 0 || zero_based < 0 || zero_based >= n {
                        return Err(err(format!(
                            "vertex index {index} is out of range (there are {n} vertices so far)"
                        )));
                    }
                    corners.push(zero_based as u32);
                }
                if corners.len() < 3 {
                    return Err(err(format!(
                        "face has {} corners; a face needs at least 3",
                        corners.len()
                    )));
                }
                triangles.extend(corners.windows(2).skip(1).map(|w| [corners[0], w[0], w[1]]));
            }
            _ => {}
        }
    }
    let mut geometry = Geometry {
        cloud: PointCloud::from_positions(positions),
        triangles,
        metadata: Default::default(),
    };
    geometry.validate(&path.display().to_string())?;
    let skipped: Vec<String> = [
        (normals, "normals (vn)"),
        (texture, "texture coordinates (vt)"),
        (coloured, "vertex colours (v x y z r g b)"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
    .collect();
    if !skipped.is_empty() {
        geometry.metadata.read_warnings.push(format!(
            "OBJ {} are not read (positions and faces only); convert the file to PLY with a tool \
             that keeps them",
            skipped.join(", ")
        ));
    }
    Ok(geometry)
}

/// Writes `cloud`'s positions (properties are not stored) and `triangles` as OBJ, atomically.
pub fn write(path: &Path, cloud: &PointCloud, triangles: &[[u32; 3]]) -> Result<(), GeomError> {
    super::validate(cloud, triangles, &path.display().to_string())?;
    write_atomic(path, |w| encode(cloud, triangles, w))
}

/// Encodes positions and triangles as OBJ text into `w`.
fn encode(cloud: &PointCloud, triangles: &[[u32; 3]], w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(w, "# written by ffdkit")?;
    for p in &cloud.positions {
        // `{:?}` is the shortest form that parses back to the same f64.
        writeln!(w, "v {:?} {:?} {:?}", p.x, p.y, p.z)?;
    }
    for t in triangles {
        writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(text: &str) -> Result<Geometry, GeomError> {
        parse(text.as_bytes(), Path::new("t.obj"))
    }

    #[test]
    fn corners_in_every_form_and_polygons_fanned() {
        let g = parse_str(
            "# cube corner\nmtllib a.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nusemtl m\ns off\n\
             f 1/1/1 2//1 3/1 4\nf -4 -2 -1\nl 1 2\n",
        )
        .unwrap();
        assert_eq!(g.cloud.len(), 4);
        assert_eq!(g.cloud.positions[2], Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(g.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
    }

    #[test]
    fn points_only_file_keeps_every_vertex() {
        let g = parse_str("v 1 2 3\nv 4 5 6\n").unwrap();
        assert_eq!(g.cloud.len(), 2);
        assert!(g.triangles.is_empty());
    }

    #[test]
    fn errors_give_the_line() {
        let e = parse_str("v 0 0 0\nv 1 0 0\nv 0 x 0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.obj: line 3: 'x' is not a number"), "{e}");
        let e = parse_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 4: vertex index 4 is out of range"), "{e}");
        let e = parse_str("v 0 0 0\nf 0 1 1\n").unwrap_err().to_string();
        assert!(e.contains("vertex index 0"), "{e}");
        let e = parse_str("v 0 0\n").unwrap_err().to_string();
        assert!(e.contains("line 1: vertex has 2 coordinates"), "{e}");
        let e = parse_str("v 0 0 0\nv 1 0 0\nf 1 2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("face has 2 corners"), "{e}");
        let e = parse_str("v 0 inf 0\n").unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
        let e = parse_str("# nothing\n").unwrap_err().to_string();
        assert!(e.contains("no points"), "{e}");
        let e = parse(b"v 0 0 \xe6\n", Path::new("t.obj"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 1: not UTF-8"), "{e}");
    }

    #[test]
    fn names_and_comments_in_latin1_are_skipped() {
        // assimp's regr01.obj: `usemtl Terraind\xe6k`.
        let g = parse(
            b"\xEF\xBB\xBFv 0 0 0\nv 1 0 0\r\nv 0 1 0\n# \xe9\nusemtl Terraind\xe6k\n  f 1 2 3\n",
            Path::new("t.obj"),
        )
        .unwrap();
        assert_eq!(g.cloud.len(), 3);
        assert_eq!(g.triangles, [[0, 1, 2]]);
    }
}
