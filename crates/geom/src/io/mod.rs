//! Reading and writing geometry files, chosen by extension.
//!
//! | extension | read | write | holds |
//! | --- | --- | --- | --- |
//! | `.ply` | ✓ ([`ply`], own code) | ✓ binary LE (default), ASCII, BE | points + any scalar vertex properties, faces |
//! | `.obj` | ✓ ([`obj`]) | ✓ | vertices, faces (polygons fanned) |
//! | `.stl` | ✓ ASCII and binary ([`stl`], `stl_io`) | ✓ binary | triangles (`f32`, vertices welded on reading) |
//! | `.e57` | ✓ every scan, poses applied ([`e57`], `e57`) | ✓ one scan | points, intensity (raw, limits kept), colour |
//! | `.las` `.laz` | ✓ ([`las`], `las`) | ✓ | points, every field of point formats 0–10, extra bytes, header and (E)VLRs |
//! | `.off` | ✓ OFF, COFF ([`off`], own code) | ✓ | vertices, faces (polygons fanned), vertex colour |
//! | `.glb` | — | ✓ ([`gltf`], export only) | points or triangles, colour |
//!
//! Every reader returns a [`Geometry`]: a [`PointCloud`] (the points or mesh vertices with their
//! properties) plus triangles, empty for scan formats, and the file's [`Metadata`] (what
//! [`write_geometry`] needs to write the same format back without loss). Every writer goes through
//! [`atomic::write_atomic`], so a failed write leaves no file behind. [`Format::losses`]
//! says what a format cannot store. Positions survive exactly in PLY (at their stored precision)
//! and OBJ, at `f32` in STL, to within half the chosen scale in LAS (see [`las`]).

pub mod atomic;
pub mod e57;
pub mod gltf;
pub mod las;
pub mod obj;
pub mod off;
pub mod ply;
pub mod stl;
mod text;

use std::path::Path;

use crate::Vec3;
use crate::cloud::{PointCloud, Property, PropertyValues, Scalar};
use crate::error::GeomError;
use crate::mesh::TriMesh;

pub use self::ply::PlyEncoding;

/// What a geometry file holds: the points (or mesh vertices) with their per-point properties, and
/// the triangles over them (empty for point-cloud formats).
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Points or vertices, with their properties.
    pub cloud: PointCloud,
    /// Vertex indices of each triangle; empty for a bare cloud.
    pub triangles: Vec<[u32; 3]>,
    /// What the file held besides points and triangles.
    pub metadata: Metadata,
}

/// What a file holds besides points, properties and triangles, kept so that writing the same
/// format back loses nothing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Metadata {
    /// The header of a LAS/LAZ file: version, point format, scale/offset, system identifier,
    /// creation date, every VLR and EVLR ([`las`]).
    pub las: Option<Box<::las::Header>>,
    /// The intensity limits `[min, max]` of an E57 file's scans (the union over the scans), the
    /// range its raw `intensity` values are measured in ([`e57`]).
    pub e57_intensity_limits: Option<[f64; 2]>,
    /// What reading changed on the way in, one phrase each (for one `warning:` line naming the
    /// file): empty when every value was kept as stored.
    pub read_warnings: Vec<String>,
}

impl Geometry {
    /// A bare point cloud.
    pub fn from_cloud(cloud: PointCloud) -> Self {
        Geometry {
            cloud,
            triangles: Vec::new(),
            metadata: Metadata::default(),
        }
    }

    /// A mesh's vertices and triangles. The positions are marked `f32` when every coordinate is
    /// exactly an `f32` (so a mesh read from STL or a float PLY is written back as float), else
    /// `f64`: the narrowest type that loses nothing.
    pub fn from_mesh(mesh: TriMesh) -> Self {
        let exact_f32 = mesh
            .vertices
            .iter()
            .flat_map(|v| v.iter())
            .all(|&c| (c as f32) as f64 == c);
        let mut cloud = PointCloud::from_positions(mesh.vertices);
        cloud.position_scalar = if exact_f32 { Scalar::F32 } else { Scalar::F64 };
        Geometry {
            cloud,
            triangles: mesh.triangles,
            metadata: Metadata::default(),
        }
    }

    /// The triangle mesh (vertex properties dropped). `path` names the file in the error raised
    /// when there are no triangles.
    pub fn into_mesh(self, path: &Path) -> Result<TriMesh, GeomError> {
        if self.triangles.is_empty() {
            return Err(GeomError::Degenerate {
                what: path.display().to_string(),
                message: "the file holds points but no faces; read it as a point cloud".into(),
            });
        }
        Ok(TriMesh::new(self.cloud.positions, self.triangles))
    }

    /// Checks the cloud ([`PointCloud::validate`]) and that every triangle index is in range.
    pub fn validate(&self, what: &str) -> Result<(), GeomError> {
        validate(&self.cloud, &self.triangles, what)
    }
}

/// Checks `cloud` ([`PointCloud::validate`]) and that every triangle index is below its length.
pub(crate) fn validate(
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    what: &str,
) -> Result<(), GeomError> {
    cloud.validate(what)?;
    let n = cloud.len();
    match triangles
        .iter()
        .position(|t| t.iter().any(|&i| i as usize >= n))
    {
        Some(t) => Err(GeomError::Degenerate {
            what: what.into(),
            message: format!(
                "triangle {t} refers to vertex {:?}, but there are only {n} vertices",
                triangles[t]
            ),
        }),
        None => Ok(()),
    }
}

/// The `red`, `green`, `blue` properties from three colour channels.
pub(crate) fn rgb_properties(channels: [PropertyValues; 3]) -> impl Iterator<Item = Property> {
    ["red", "green", "blue"]
        .into_iter()
        .zip(channels)
        .map(|(name, values)| Property {
            name: name.into(),
            values,
        })
}

/// A validated scan: `f64` positions and their properties, no triangles.
pub(crate) fn scan(
    path: &Path,
    positions: Vec<Vec3>,
    properties: Vec<Property>,
) -> Result<Geometry, GeomError> {
    let geometry = Geometry::from_cloud(PointCloud {
        positions,
        properties,
        position_scalar: Scalar::F64,
    });
    geometry.validate(&path.display().to_string())?;
    Ok(geometry)
}

/// A geometry file format, named by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Stanford PLY (`.ply`).
    Ply,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// Object File Format (`.off`).
    Off,
    /// Binary glTF 2.0 (`.glb`), written only.
    Glb,
    /// STL, ASCII or binary (`.stl`).
    Stl,
    /// ASTM E57 laser scans (`.e57`).
    E57,
    /// ASPRS LAS (`.las`).
    Las,
    /// LAS compressed with LASzip (`.laz`).
    Laz,
}

impl Format {
    /// The format named by `path`'s extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format, GeomError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        Ok(match ext.as_deref() {
            Some("ply") => Format::Ply,
            Some("obj") => Format::Obj,
            Some("off") => Format::Off,
            Some("glb") => Format::Glb,
            Some("stl") => Format::Stl,
            Some("e57") => Format::E57,
            Some("las") => Format::Las,
            Some("laz") => Format::Laz,
            _ => {
                return Err(GeomError::Unsupported {
                    path: path.into(),
                    message: "unknown extension; use .ply, .obj, .off, .stl, .e57, .las or .laz (or .glb to write)".into(),
                });
            }
        })
    }

    /// The file extension of the format, lower case, without the dot: [`Format::from_path`]
    /// of a file so named gives the format back.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Ply => "ply",
            Format::Obj => "obj",
            Format::Off => "off",
            Format::Glb => "glb",
            Format::Stl => "stl",
            Format::E57 => "e57",
            Format::Las => "las",
            Format::Laz => "laz",
        }
    }

    /// The format's name as users know it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Ply => "PLY",
            Format::Obj => "OBJ",
            Format::Off => "OFF",
            Format::Glb => "glTF",
            Format::Stl => "STL",
            Format::E57 => "E57",
            Format::Las => "LAS",
            Format::Laz => "LAZ",
        }
    }

    /// True for formats that store triangles.
    pub fn holds_triangles(self) -> bool {
        matches!(
            self,
            Format::Ply | Format::Obj | Format::Off | Format::Stl | Format::Glb
        )
    }

    /// True when this format (OFF, glTF) stores property `name` of `cloud`: the colour channels
    /// (and OFF's alpha) when they are `u8` (glTF also `u16`).
    fn keeps_colour(self, cloud: &PointCloud, name: &str) -> bool {
        let rgb = ["red", "green", "blue"].iter().all(|c| {
            cloud.property(c).is_some_and(|p| match p.values {
                PropertyValues::U8(_) => true,
                PropertyValues::U16(_) => self == Format::Glb,
                _ => false,
            })
        });
        rgb && (["red", "green", "blue"].contains(&name))
    }

    /// What writing `geometry` in this format ([`write_geometry`]) cannot keep, one phrase each
    /// (for a single `warning:` line); empty when nothing is lost. Triangles are not counted
    /// (see [`Format::holds_triangles`]).
    pub fn losses(self, geometry: &Geometry) -> Result<Vec<String>, GeomError> {
        let cloud = &geometry.cloud;
        let all = || las::quoted(cloud.properties.iter().map(|p| p.name.as_str()));
        Ok(match self {
            Format::Ply => Vec::new(),
            Format::Las | Format::Laz => las::losses(cloud, &geometry.metadata)?,
            Format::E57 => {
                let dropped: Vec<&str> = cloud
                    .properties
                    .iter()
                    .map(|p| p.name.as_str())
                    .filter(|n| !e57::KEPT.contains(n))
                    .collect();
                if dropped.is_empty() {
                    Vec::new()
                } else {
                    vec![format!(
                        "E57 cannot store {}; dropped",
                        las::quoted(dropped.into_iter())
                    )]
                }
            }
            Format::Off | Format::Glb => {
                let dropped: Vec<&str> = cloud
                    .properties
                    .iter()
                    .map(|p| p.name.as_str())
                    .filter(|n| !self.keeps_colour(cloud, n))
                    .collect();
                if dropped.is_empty() {
                    Vec::new()
                } else {
                    vec![format!(
                        "{} cannot store {}; dropped",
                        self.name(),
                        las::quoted(dropped.into_iter())
                    )]
                }
            }
            Format::Obj | Format::Stl if !cloud.properties.is_empty() => {
                vec![format!("{} cannot store {}; dropped", self.name(), all())]
            }
            Format::Obj | Format::Stl => Vec::new(),
        })
    }
}

/// How to encode formats that have both a text and a binary form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    /// Binary where the format has it (PLY little-endian, STL, LAS); OBJ is always text.
    #[default]
    Binary,
    /// Text: PLY ASCII or OBJ; an error for binary-only formats.
    Ascii,
}

/// Reads any supported file: points or vertices with their properties, and triangles, validated
/// ([`Geometry::validate`]: at least one point, every coordinate finite, every triangle index in
/// range), the error naming the file.
pub fn read(path: &Path) -> Result<Geometry, GeomError> {
    match Format::from_path(path)? {
        Format::Ply => ply::read(path),
        Format::Obj => obj::parse(&read_bytes(path)?, path),
        Format::Off => off::parse(&read_bytes(path)?, path),
        Format::Glb => Err(GeomError::Unsupported {
            path: path.into(),
            message: "ffdkit writes glTF but does not read it; read .ply, .obj, .off, .stl, .e57, .las or .laz".into(),
        }),
        Format::Stl => stl::parse(&read_bytes(path)?, path),
        Format::E57 => e57::read(path),
        Format::Las | Format::Laz => las::read(path),
    }
}

/// The whole file at `path`.
fn read_bytes(path: &Path) -> Result<Vec<u8>, GeomError> {
    std::fs::read(path).map_err(|e| GeomError::io(path, e))
}

/// Writes `cloud` and `triangles` (may be empty) to `path` in the format its extension names, atomically. A cloud without
/// triangles cannot be written as STL, and triangles cannot be written to scan formats: both are
/// errors that say which formats to use instead.
pub fn write(
    path: &Path,
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    encoding: Encoding,
) -> Result<(), GeomError> {
    write_parts(path, cloud, triangles, &Metadata::default(), encoding)
}

/// Writes `geometry` like [`write()`], using its [`Metadata`] where the format has room for it
/// (a LAS/LAZ header when writing LAS/LAZ).
pub fn write_geometry(
    path: &Path,
    geometry: &Geometry,
    encoding: Encoding,
) -> Result<(), GeomError> {
    write_parts(
        path,
        &geometry.cloud,
        &geometry.triangles,
        &geometry.metadata,
        encoding,
    )
}

/// [`write_geometry`] from its parts.
fn write_parts(
    path: &Path,
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    metadata: &Metadata,
    encoding: Encoding,
) -> Result<(), GeomError> {
    let format = Format::from_path(path)?;
    let unsupported = |message: String| {
        Err(GeomError::Unsupported {
            path: path.into(),
            message,
        })
    };
    if !triangles.is_empty() && !format.holds_triangles() {
        return unsupported(format!(
            "{} stores points only; write the mesh as .ply, .obj or .stl, or write its vertices as a point cloud",
            format.name()
        ));
    }
    if format == Format::Stl && triangles.is_empty() {
        return unsupported(
            "STL stores triangles only; write the point cloud as .ply, .las, .laz or .obj".into(),
        );
    }
    match (format, encoding) {
        (Format::Ply, Encoding::Binary) => {
            ply::write(path, cloud, triangles, PlyEncoding::BinaryLittleEndian)
        }
        (Format::Ply, Encoding::Ascii) => ply::write(path, cloud, triangles, PlyEncoding::Ascii),
        (Format::Obj, _) => obj::write(path, cloud, triangles),
        (Format::Off, _) => off::write(path, cloud, triangles),
        (Format::Glb, Encoding::Binary) => gltf::write_glb(path, cloud, triangles),
        (Format::Stl, Encoding::Binary) => stl::write(path, cloud, triangles),
        (
            f @ (Format::Stl | Format::Las | Format::Laz | Format::E57 | Format::Glb),
            Encoding::Ascii,
        ) => unsupported(format!(
            "ffdkit writes {} as binary only; drop the ASCII option",
            f.name()
        )),
        (Format::Las, Encoding::Binary) => las::write(path, cloud, metadata, false),
        (Format::Laz, Encoding::Binary) => las::write(path, cloud, metadata, true),
        (Format::E57, Encoding::Binary) => e57::write(path, cloud, metadata.e57_intensity_limits),
    }
}

/// Coarsest float32 resolution accepted without a warning, as a fraction of the cloud's size.
pub const F32_RESOLUTION: f64 = 1e-4;

/// A warning (one sentence, to print after the file's name) when `cloud`'s positions were
/// stored as `f32` so far from the origin that `f32` resolves them coarsely: the spacing of
/// `f32` values at the largest coordinate magnitude `m`, `2^(⌊log₂ m⌋ − 23)`, exceeds
/// [`F32_RESOLUTION`] of the cloud's extent (at UTM northings of 4.1·10⁶ it is 0.25). The
/// positions are used as read (`f64` from then on); the precision was lost when they were
/// written. `None` for `f64` positions or clouds near the origin.
pub fn coarse_f32_positions(cloud: &PointCloud) -> Option<String> {
    if cloud.position_scalar != Scalar::F32 {
        return None;
    }
    let (lo, hi) = cloud.bounds()?;
    let m = lo.abs().max().max(hi.abs().max());
    let extent = (hi - lo).max();
    let resolution = 2f64.powi(m.log2().floor() as i32 - 23);
    (extent > 0.0 && resolution > F32_RESOLUTION * extent).then(|| {
        format!(
            "positions are stored as float32 at coordinates up to {m:.0}, where float32 resolves only \
             {resolution} file units ({:.1e} of the cloud's size); store them as float64 or subtract an \
             offset before writing them",
            resolution / extent
        )
    })
}

/// What [`read`] would give as the [`Metadata`] of `path` that writing the same format back
/// keeps, without reading its points: a LAS/LAZ file's header ([`las::read_header`]); nothing
/// for the other formats (their [`Metadata`] holds nothing a writer of another file needs).
pub fn read_metadata(path: &Path) -> Result<Metadata, GeomError> {
    Ok(match Format::from_path(path)? {
        Format::Las | Format::Laz => Metadata {
            las: Some(Box::new(las::read_header(path)?)),
            ..Metadata::default()
        },
        _ => Metadata::default(),
    })
}

/// Reads a point cloud (a mesh file gives its vertices), validated: at least one point, all
/// coordinates finite.
pub fn read_cloud(path: &Path) -> Result<PointCloud, GeomError> {
    let cloud = read(path)?.cloud;
    cloud.validate(&path.display().to_string())?;
    Ok(cloud)
}

/// Writes a point cloud (binary where the format has a choice). STL is refused (it stores only
/// triangles).
pub fn write_cloud(path: &Path, cloud: &PointCloud) -> Result<(), GeomError> {
    if Format::from_path(path)? == Format::Stl {
        return Err(GeomError::Unsupported {
            path: path.into(),
            message: "STL stores triangles only; write the point cloud as .ply, .las, .laz or .obj"
                .into(),
        });
    }
    write(path, cloud, &[], Encoding::Binary)
}

/// Reads a triangle mesh (polygons fanned into triangles), validated. A file without faces is an
/// error (read it with [`read_cloud`]).
///
/// ```
/// use ffdkit_geom::io::{read_cloud, read_mesh, write_mesh};
/// use ffdkit_geom::primitives::Primitive;
///
/// // A binary PLY round trip keeps every vertex and triangle; read as a cloud, the same file
/// // gives the vertices.
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("cube.ply");
/// let cube = Primitive::Cube.mesh(4)?;
/// write_mesh(&path, &cube)?;
/// let back = read_mesh(&path)?;
/// assert_eq!(back.triangles, cube.triangles);
/// assert!(back.vertices.iter().zip(&cube.vertices).all(|(a, b)| (a - b).norm() < 1e-6));
/// assert_eq!(read_cloud(&path)?.len(), cube.vertices.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_mesh(path: &Path) -> Result<TriMesh, GeomError> {
    let mesh = read(path)?.into_mesh(path)?;
    mesh.validate(&path.display().to_string())?;
    Ok(mesh)
}

/// Writes a triangle mesh (binary where the format has a choice) to PLY, OBJ or STL.
pub fn write_mesh(path: &Path, mesh: &TriMesh) -> Result<(), GeomError> {
    mesh.validate(&path.display().to_string())?;
    let geometry = Geometry::from_mesh(mesh.clone());
    write(path, &geometry.cloud, &geometry.triangles, Encoding::Binary)
}
