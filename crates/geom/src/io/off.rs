//! Object File Format (`.off`, Geomview): `OFF` (or `COFF` with per-vertex colour), a line of
//! counts `vertices faces edges`, the vertices `x y z` (`COFF`: then `r g b a`), the faces
//! `n i₁ … iₙ` (0-based; any trailing face colour skipped, and reported in
//! [`Metadata::read_warnings`](super::Metadata::read_warnings)), polygons fanned into triangles.
//! `#` starts a comment. Written by hand: it is twenty lines of text, no crate needed.
//!
//! `COFF` colours read as `red`, `green`, `blue`, `alpha`: `u8` when every value is an integer
//! in 0..255, else `f32` (the 0..1 convention). Writing gives `COFF` when the cloud has `u8`
//! `red`, `green`, `blue` (alpha 255), else `OFF`; coordinates in Rust's shortest round-trip
//! form, so a round trip is exact.

use std::path::Path;

use super::Geometry;
use super::atomic::write_atomic;
use crate::Vec3;
use crate::cloud::{PointCloud, Property, PropertyValues};
use crate::error::GeomError;

/// Parses OFF text. `path` names the file in errors.
pub fn parse(bytes: &[u8], path: &Path) -> Result<Geometry, GeomError> {
    let err = |message: String| GeomError::parse(path, format!("OFF: {message}"));
    // The text before each line's `#` (a comment may be in any encoding), with its line number.
    let mut data = Vec::new();
    for (i, raw) in super::text::lines(bytes, path, "OFF")?.enumerate() {
        let before = raw.split(|&b| b == b'#').next().unwrap_or_default();
        data.push((i, super::text::line_text(before, i + 1, path)?));
    }
    // Words with their line numbers: a face's colour is the rest of its line.
    let mut words = data
        .iter()
        .flat_map(|&(i, l)| l.split_ascii_whitespace().map(move |w| (i, w)))
        .peekable();
    let colour = match words.next().map(|(_, w)| w) {
        Some("OFF") => false,
        Some("COFF") => true,
        Some(other) => {
            return Err(err(format!(
                "the file starts with '{other}', not OFF or COFF"
            )));
        }
        None => return Err(err("the file is empty".into())),
    };
    let mut count = |what: &str| -> Result<usize, GeomError> {
        let (_, w) = words.next().ok_or_else(|| err(format!("missing {what}")))?;
        w.parse()
            .map_err(|_| err(format!("{what} '{w}' is not a whole number")))
    };
    let (nv, nf, _edges) = (
        count("vertex count")?,
        count("face count")?,
        count("edge count")?,
    );
    // Each vertex takes at least 6 bytes of text and each face 6: a count beyond that is a lie.
    if nv.saturating_add(nf) > bytes.len() / 6 + 1 {
        return Err(err(format!(
            "{nv} vertices and {nf} faces cannot fit in {} bytes",
            bytes.len()
        )));
    }
    let mut number = |what: &str| -> Result<f64, GeomError> {
        let (_, w) = words
            .next()
            .ok_or_else(|| err(format!("the file ends in {what}")))?;
        w.parse()
            .map_err(|_| err(format!("'{w}' in {what} is not a number")))
    };
    let mut positions = Vec::with_capacity(nv);
    let mut rgba: [Vec<f64>; 4] = Default::default();
    for v in 0..nv {
        let what = format!("vertex {v}");
        positions.push(Vec3::new(number(&what)?, number(&what)?, number(&what)?));
        if colour {
            for c in &mut rgba {
                c.push(number(&what)?);
            }
        }
    }
    let mut triangles = Vec::new();
    let mut face_colours = 0usize;
    for f in 0..nf {
        let what = format!("face {f}");
        let (line, count) = words
            .next()
            .ok_or_else(|| err(format!("the file ends in face {f}")))?;
        let n = count
            .parse::<usize>()
            .map_err(|_| err(format!("face {f} has no corner count")))?;
        let mut index = || -> Result<u32, GeomError> {
            let (_, w) = words
                .next()
                .ok_or_else(|| err(format!("the file ends in {what}")))?;
            let i: u32 = w
                .parse()
                .map_err(|_| err(format!("'{w}' in {what} is not a vertex index")))?;
            if i as usize >= nv {
                return Err(err(format!("{what} refers to vertex {i}, there are {nv}")));
            }
            Ok(i)
        };
        if n < 3 {
            return Err(err(format!(
                "face {f} has {n} corners; a face needs at least 3"
            )));
        }
        let first = index()?;
        let mut previous = index()?;
        for _ in 2..n {
            let next = index()?;
            triangles.push([first, previous, next]);
            previous = next;
        }
        // A face colour may follow on the face's line: skipped (and counted).
        let mut rest = false;
        while words.next_if(|&(l, _)| l == line).is_some() {
            rest = true;
        }
        face_colours += usize::from(rest);
    }
    let mut cloud = PointCloud::from_positions(positions);
    if colour {
        let bytes = rgba
            .iter()
            .flatten()
            .all(|&c| c.fract() == 0.0 && (0.0..=255.0).contains(&c));
        for (name, values) in ["red", "green", "blue", "alpha"].into_iter().zip(rgba) {
            cloud.properties.push(Property {
                name: name.into(),
                values: if bytes {
                    PropertyValues::U8(values.iter().map(|&c| c as u8).collect())
                } else {
                    PropertyValues::F32(values.iter().map(|&c| c as f32).collect())
                },
            });
        }
    }
    let mut geometry = Geometry {
        cloud,
        triangles,
        metadata: Default::default(),
    };
    geometry.validate(&path.display().to_string())?;
    if face_colours > 0 {
        geometry.metadata.read_warnings.push(format!(
            "OFF face colours ({face_colours} faces) are not read (vertex colours only, COFF); \
             convert the file with a tool that moves them to the vertices if they matter"
        ));
    }
    Ok(geometry)
}

/// Writes `cloud` and `triangles` as OFF (COFF with `u8` colours), atomically.
pub fn write(path: &Path, cloud: &PointCloud, triangles: &[[u32; 3]]) -> Result<(), GeomError> {
    super::validate(cloud, triangles, &path.display().to_string())?;
    let colour = ["red", "green", "blue"].map(|n| match cloud.property(n).map(|p| &p.values) {
        Some(PropertyValues::U8(v)) => Some(v),
        _ => None,
    });
    let colour = match colour {
        [Some(r), Some(g), Some(b)] => Some([r, g, b]),
        _ => None,
    };
    write_atomic(path, |w| {
        writeln!(w, "{}", if colour.is_some() { "COFF" } else { "OFF" })?;
        writeln!(w, "{} {} 0", cloud.len(), triangles.len())?;
        for (i, p) in cloud.positions.iter().enumerate() {
            write!(w, "{:?} {:?} {:?}", p.x, p.y, p.z)?;
            if let Some([r, g, b]) = colour {
                write!(w, " {} {} {} 255", r[i], g[i], b[i])?;
            }
            writeln!(w)?;
        }
        for t in triangles {
            writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
        }
        Ok(())
    })
}
