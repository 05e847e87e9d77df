//! PLY (Stanford polygon file format): ASCII, binary little- and big-endian, version 1.0.
//!
//! Our own reader and writer. `ply-rs` 0.1 carries CVE-2020-25573, and `ply-rs-bw` decodes
//! element by element into hash maps of boxed values, an order of magnitude below the
//! ≥ 50 M points/s this reader targets. Here the whole file is read once and the vertex element
//! is decoded in bulk from the byte slice: one monomorphised loop per column (type × byte order),
//! with a tight loop for packed `x y z` floats (see `benches/ply.rs`).
//!
//! What is kept: the `vertex` element's `x`, `y`, `z` as positions (their type is remembered in
//! [`PointCloud::position_scalar`]) and every other scalar vertex property in its own type and
//! order (colours, normals, intensity…); the `face` element's `vertex_indices` (or
//! `vertex_index`) lists, fanned into triangles `(i0, ik, ik+1)`. Other elements, and other face
//! properties, are skipped. A binary write → read → write is byte-exact for files this writer
//! produced; ASCII floats are printed in Rust's shortest round-trip form, so ASCII round trips are
//! exact too.

mod ascii;
mod binary;
mod fast;
mod header;
mod value;

use std::io::Write;
use std::path::Path;

use self::header::{Element, Header, Kind, parse_header};
use self::value::{ply_name, size_of};
use super::Geometry;
use super::atomic::write_atomic;
use crate::cloud::{PointCloud, Scalar};
use crate::error::GeomError;

/// How a PLY body is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Text, one record per line.
    Ascii,
    /// Binary, little-endian (the default for writing).
    BinaryLittleEndian,
    /// Binary, big-endian.
    BinaryBigEndian,
}

impl PlyEncoding {
    /// The keyword on the `format` line.
    fn keyword(self) -> &'static str {
        match self {
            PlyEncoding::Ascii => "ascii",
            PlyEncoding::BinaryLittleEndian => "binary_little_endian",
            PlyEncoding::BinaryBigEndian => "binary_big_endian",
        }
    }
}

/// Where the data the reader keeps sits in the header.
#[derive(Debug)]
pub(crate) struct Layout {
    /// Index of the `vertex` element.
    pub vertex: usize,
    /// Indices of `x`, `y`, `z` among the vertex properties.
    pub xyz: [usize; 3],
    /// Index of the `face` element and of its vertex-index list property.
    pub face: Option<(usize, usize)>,
}

impl Layout {
    /// Finds the vertex positions and face lists in `header`, or says what is missing.
    fn of(header: &Header, path: &Path) -> Result<Layout, GeomError> {
        let unsupported = |message: String| GeomError::Unsupported {
            path: path.into(),
            message,
        };
        let vertex = header
            .elements
            .iter()
            .position(|e| e.name == "vertex")
            .ok_or_else(|| GeomError::parse(path, "PLY file has no 'vertex' element"))?;
        let el = &header.elements[vertex];
        if let Some(p) = el
            .properties
            .iter()
            .find(|p| matches!(p.kind, Kind::List { .. }))
        {
            return Err(unsupported(format!(
                "vertex property '{}' is a list; only scalar vertex properties are supported",
                p.name
            )));
        }
        let find = |name: &str| {
            el.find(name).ok_or_else(|| {
                GeomError::parse(path, format!("PLY vertex element has no '{name}' property"))
            })
        };
        let xyz = [find("x")?, find("y")?, find("z")?];
        let face = match header.elements.iter().position(|e| e.name == "face") {
            None => None,
            Some(f) => {
                let el = &header.elements[f];
                let list = el
                    .find("vertex_indices")
                    .or_else(|| el.find("vertex_index"))
                    .ok_or_else(|| {
                        GeomError::parse(path, "PLY face element has no 'vertex_indices' list")
                    })?;
                match el.properties[list].kind {
                    Kind::List {
                        item: Scalar::F32 | Scalar::F64,
                        ..
                    }
                    | Kind::Scalar(_) => {
                        return Err(GeomError::parse(
                            path,
                            "PLY face vertex indices must be a list of integers",
                        ));
                    }
                    Kind::List { .. } => Some((f, list)),
                }
            }
        };
        Ok(Layout { vertex, xyz, face })
    }
}

/// Collects polygons as triangles (fan from the first corner), checking every index.
pub(crate) struct Faces {
    vertices: usize,
    corners: Vec<u32>,
    /// The triangles so far.
    pub triangles: Vec<[u32; 3]>,
}

impl Faces {
    /// A collector for faces over `vertices` vertices, with room for about `capacity` triangles.
    pub fn new(vertices: usize, capacity: usize) -> Self {
        Faces {
            vertices,
            corners: Vec::new(),
            triangles: Vec::with_capacity(capacity),
        }
    }

    /// Starts a new face.
    pub fn begin(&mut self) {
        self.corners.clear();
    }

    /// Adds corner `index` of face `face`.
    pub fn corner(&mut self, face: usize, index: f64) -> Result<(), String> {
        if index < 0.0 || index >= self.vertices as f64 || index.fract() != 0.0 {
            return Err(format!(
                "face {face}: vertex index {index} is out of range (there are {} vertices)",
                self.vertices
            ));
        }
        self.corners.push(index as u32);
        Ok(())
    }

    /// Ends face `face` and fans it into triangles.
    pub fn end(&mut self, face: usize) -> Result<(), String> {
        let c = &self.corners;
        if c.len() < 3 {
            return Err(format!(
                "face {face} has {} corners; a face needs at least 3",
                c.len()
            ));
        }
        self.triangles
            .extend(c.windows(2).skip(1).map(|w| [c[0], w[0], w[1]]));
        Ok(())
    }
}

/// Decodes a whole PLY file held in `bytes` (header and body). `path` only names the file in
/// errors, which give the header line, the ASCII line or the binary byte offset.
///
/// The vertex block of a binary file is decoded straight from the slice; no per-point allocation.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Geometry, GeomError> {
    let header = parse_header(bytes, path)?;
    let layout = Layout::of(&header, path)?;
    let geometry = match header.encoding {
        PlyEncoding::Ascii => ascii::decode(&header, bytes, &layout, path)?,
        PlyEncoding::BinaryLittleEndian => binary::decode::<false>(&header, bytes, &layout, path)?,
        PlyEncoding::BinaryBigEndian => binary::decode::<true>(&header, bytes, &layout, path)?,
    };
    geometry.cloud.validate(&path.display().to_string())?;
    Ok(geometry)
}

/// Reads the PLY file at `path`: a binary file holding only packed `x y z` vertices (the common
/// scan layout) is read straight into its positions, any other in one read of the whole file,
/// then [`parse`]; both give the same geometry and errors.
pub fn read(path: &Path) -> Result<Geometry, GeomError> {
    if let Some(geometry) = fast::read(path)? {
        return Ok(geometry);
    }
    let bytes = std::fs::read(path).map_err(|e| GeomError::io(path, e))?;
    parse(&bytes, path)
}

/// Writes `cloud` and `triangles` (may be empty) to `path` as PLY in `encoding`, atomically
/// (temp file + rename).
///
/// Positions are written in `cloud.position_scalar`, properties in their own types, triangles
/// (if any) as `element face` with `property list uchar int vertex_indices`.
pub fn write(
    path: &Path,
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    encoding: PlyEncoding,
) -> Result<(), GeomError> {
    check_writable(cloud, triangles, path)?;
    write_atomic(path, |w| encode(cloud, triangles, encoding, w))
}

/// Encodes `cloud` and `triangles` as PLY into `w`. They must be valid ([`Geometry::validate`])
/// and the property names single words other than `x`, `y`, `z` ([`write()`] checks both).
pub fn encode(
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    encoding: PlyEncoding,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    write_header(cloud, triangles.len(), encoding, w)?;
    match encoding {
        PlyEncoding::Ascii => ascii::encode(cloud, triangles, w),
        PlyEncoding::BinaryLittleEndian => binary::encode::<false>(cloud, triangles, w),
        PlyEncoding::BinaryBigEndian => binary::encode::<true>(cloud, triangles, w),
    }
}

/// Checks what [`encode`] assumes: valid geometry, indices that fit `int`, property names that
/// are single words and do not clash with the positions.
fn check_writable(
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    path: &Path,
) -> Result<(), GeomError> {
    super::validate(cloud, triangles, &path.display().to_string())?;
    if cloud.len() > i32::MAX as usize {
        return Err(GeomError::Unsupported {
            path: path.into(),
            message: "more than 2^31 - 1 vertices".into(),
        });
    }
    for p in &cloud.properties {
        let n = &p.name;
        if n.is_empty()
            || n.chars().any(|c| c.is_whitespace() || c.is_control())
            || ["x", "y", "z"].contains(&n.as_str())
        {
            return Err(GeomError::Unsupported {
                path: path.into(),
                message: format!(
                    "property name '{n}' cannot be written to PLY (it must be one word other than x, y, z)"
                ),
            });
        }
    }
    Ok(())
}

fn write_header(
    cloud: &PointCloud,
    triangles: usize,
    encoding: PlyEncoding,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let position = ply_name(cloud.position_scalar);
    writeln!(
        w,
        "ply\nformat {} 1.0\ncomment written by ffdkit",
        encoding.keyword()
    )?;
    writeln!(w, "element vertex {}", cloud.len())?;
    writeln!(
        w,
        "property {position} x\nproperty {position} y\nproperty {position} z"
    )?;
    for p in &cloud.properties {
        writeln!(w, "property {} {}", ply_name(p.values.scalar()), p.name)?;
    }
    if triangles > 0 {
        writeln!(
            w,
            "element face {triangles}\nproperty list uchar int vertex_indices"
        )?;
    }
    writeln!(w, "end_header")
}

/// Byte offsets of each property within a binary record of `element` (all scalar).
pub(crate) fn offsets(element: &Element) -> Vec<usize> {
    element
        .properties
        .iter()
        .scan(0, |offset, p| {
            let at = *offset;
            *offset += match p.kind {
                Kind::Scalar(s) => size_of(s),
                Kind::List { .. } => 0,
            };
            Some(at)
        })
        .collect()
}
