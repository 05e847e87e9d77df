//! ASCII PLY bodies: whitespace-separated numbers, one record per line by convention (the reader
//! only needs the tokens in order). Floats are printed in Rust's shortest round-trip form.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use super::header::{Header, Kind};
use super::value::{Num, ply_name, with_num};
use super::{Faces, Layout};
use crate::Vec3;
use crate::cloud::{PointCloud, Property, PropertyValues, Scalar};
use crate::error::GeomError;
use crate::io::Geometry;

/// Whitespace-separated tokens of a byte slice, counting lines for messages.
struct Tokens<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self) -> Option<&'a [u8]> {
        while let Some(&b) = self.bytes.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            self.line += (b == b'\n') as usize;
            self.pos += 1;
        }
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|b| !b.is_ascii_whitespace())
        {
            self.pos += 1;
        }
        (self.pos > start).then(|| &self.bytes[start..self.pos])
    }
}

/// Decodes the ASCII body of `bytes` (the whole file) as described by `header`.
pub(super) fn decode(
    header: &Header,
    bytes: &[u8],
    layout: &Layout,
    path: &Path,
) -> Result<Geometry, GeomError> {
    let header_lines = bytes[..header.body_start]
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    let mut tokens = Tokens {
        bytes,
        pos: header.body_start,
        line: header_lines + 1,
    };
    let vertices = header.elements[layout.vertex].count;
    // Each value takes at least two bytes ("0 "), which bounds what we may reserve.
    let room =
        |count: usize, per: usize| count.min((bytes.len() - header.body_start) / (2 * per.max(1)));
    let mut columns: Vec<PropertyValues> = Vec::new();
    let mut faces = Faces::new(vertices, 0);
    for (e, el) in header.elements.iter().enumerate() {
        let is_vertex = e == layout.vertex;
        let list = layout.face.filter(|&(f, _)| f == e).map(|(_, p)| p);
        if is_vertex {
            columns = el
                .properties
                .iter()
                .map(|p| match p.kind {
                    Kind::Scalar(s) => with_num!(s, T => T::wrap(Vec::with_capacity(room(el.count, el.properties.len())))),
                    Kind::List { .. } => unreachable!("Layout::of rejects vertex lists"),
                })
                .collect();
        }
        if list.is_some() {
            faces = Faces::new(vertices, room(el.count, 4));
        }
        for record in 0..el.count {
            let eof = |line: usize, what: &str| {
                GeomError::parse(
                    path,
                    format!(
                        "line {line}: the file ends inside element '{}' record {record} ({what}; the header says {} records)",
                        el.name, el.count
                    ),
                )
            };
            for (p, prop) in el.properties.iter().enumerate() {
                let bad = |line: usize, token: &[u8], ty: Scalar| {
                    GeomError::parse(
                        path,
                        format!(
                            "line {line}: '{}' is not a valid {} for property '{}' of element '{}' record {record}",
                            String::from_utf8_lossy(token),
                            ply_name(ty),
                            prop.name,
                            el.name
                        ),
                    )
                };
                let token = tokens.next().ok_or_else(|| eof(tokens.line, &prop.name))?;
                match prop.kind {
                    Kind::Scalar(s) => {
                        if is_vertex && !push(&mut columns[p], token) {
                            return Err(bad(tokens.line, token, s));
                        }
                    }
                    Kind::List { count, item } => {
                        let n =
                            parse::<u32>(token).ok_or_else(|| bad(tokens.line, token, count))?;
                        let is_faces = list == Some(p);
                        if is_faces {
                            faces.begin();
                        }
                        for _ in 0..n {
                            let token =
                                tokens.next().ok_or_else(|| eof(tokens.line, &prop.name))?;
                            if is_faces {
                                let index = parse::<i64>(token)
                                    .ok_or_else(|| bad(tokens.line, token, item))?;
                                faces
                                    .corner(record, index as f64)
                                    .map_err(|m| at_line(path, tokens.line, m))?;
                            }
                        }
                        if is_faces {
                            faces
                                .end(record)
                                .map_err(|m| at_line(path, tokens.line, m))?;
                        }
                    }
                }
            }
        }
    }
    if tokens.next().is_some() {
        return Err(GeomError::parse(
            path,
            format!(
                "line {}: data after the last PLY element (are the header's counts right?)",
                tokens.line
            ),
        ));
    }
    let [ix, iy, iz] = layout.xyz;
    let positions = (0..vertices)
        .map(|i| {
            Vec3::new(
                columns[ix].get_f64(i),
                columns[iy].get_f64(i),
                columns[iz].get_f64(i),
            )
        })
        .collect();
    let scalars = [
        columns[ix].scalar(),
        columns[iy].scalar(),
        columns[iz].scalar(),
    ];
    let position_scalar = if scalars.iter().all(|&s| s == scalars[0]) {
        scalars[0]
    } else {
        Scalar::F64
    };
    let names = &header.elements[layout.vertex].properties;
    let properties = columns
        .into_iter()
        .zip(names)
        .enumerate()
        .filter(|(i, _)| !layout.xyz.contains(i))
        .map(|(_, (values, def))| Property {
            name: def.name.clone(),
            values,
        })
        .collect();
    Ok(Geometry {
        cloud: PointCloud {
            positions,
            properties,
            position_scalar,
        },
        triangles: faces.triangles,
        metadata: Default::default(),
    })
}

/// A parse error at `line`.
fn at_line(path: &Path, line: usize, message: String) -> GeomError {
    GeomError::parse(path, format!("line {line}: {message}"))
}

/// Parses an ASCII token as `T`.
fn parse<T: std::str::FromStr>(token: &[u8]) -> Option<T> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

/// Parses `token` into the column's type and appends it; false if it does not parse.
fn push(column: &mut PropertyValues, token: &[u8]) -> bool {
    fn add<T: std::str::FromStr>(v: &mut Vec<T>, token: &[u8]) -> bool {
        parse(token).map(|x| v.push(x)).is_some()
    }
    match column {
        PropertyValues::I8(v) => add(v, token),
        PropertyValues::U8(v) => add(v, token),
        PropertyValues::I16(v) => add(v, token),
        PropertyValues::U16(v) => add(v, token),
        PropertyValues::I32(v) => add(v, token),
        PropertyValues::U32(v) => add(v, token),
        PropertyValues::F32(v) => add(v, token),
        PropertyValues::F64(v) => add(v, token),
    }
}

/// Encodes the body: one line per vertex (positions in their type, then each property), one line
/// per triangle.
pub(super) fn encode(
    cloud: &PointCloud,
    triangles: &[[u32; 3]],
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let mut line = String::new();
    for (i, p) in cloud.positions.iter().enumerate() {
        line.clear();
        with_num!(cloud.position_scalar, T => {
            // `{:?}` prints floats in their shortest round-trip form (and keeps a `.0`).
            let _ = write!(line, "{:?} {:?} {:?}", T::from_f64(p.x), T::from_f64(p.y), T::from_f64(p.z));
        });
        for prop in &cloud.properties {
            with_num!(prop.values.scalar(), T => {
                let _ = write!(line, " {:?}", T::unwrap(&prop.values).expect("scalar() names the variant")[i]);
            });
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    for t in triangles {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    Ok(())
}
