//! The PLY header: format line, comments, elements and their properties.
//!
//! ```text
//! ply
//! format binary_little_endian 1.0
//! comment any text
//! obj_info any text
//! element vertex 3
//! property float x            (types: char uchar short ushort int uint float double,
//! property uint8 red           or the aliases int8 uint8 int16 uint16 int32 uint32 float32 float64)
//! element face 1
//! property list uchar int vertex_indices
//! end_header
//! ```
//!
//! Some writers put other text in the header: Blender 2.4's exporter wrote a bare
//! `Created by Blender3D 247 - www.blender.org, source file: …` line (assimp's `Wuson.ply`), and
//! comments in Latin-1 are common. A line before the first `element` whose first word is no PLY
//! keyword, and a comment that is not UTF-8, are read as comments: nothing there can change how
//! the body is read (a misspelt `element` leaves its properties before any element, an error).
//! After the first `element` an unknown keyword is an error, since a misspelt `property` there
//! would shift every value of the body.

use std::path::Path;

use super::PlyEncoding;
use super::value::{parse_ply_name, size_of};
use crate::cloud::Scalar;
use crate::error::GeomError;

/// What a property holds: one scalar, or a list (a count followed by that many items).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    /// One value of this type.
    Scalar(Scalar),
    /// A count of type `count`, then `count` values of type `item`.
    List {
        /// The type of the count.
        count: Scalar,
        /// The type of each item.
        item: Scalar,
    },
}

/// One `property` line.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PropertyDef {
    /// The property's name.
    pub name: String,
    /// Its type.
    pub kind: Kind,
}

/// One `element` line and its properties.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Element {
    /// The element's name (`vertex`, `face`, anything else).
    pub name: String,
    /// Number of records.
    pub count: usize,
    /// Properties in record order.
    pub properties: Vec<PropertyDef>,
}

impl Element {
    /// Bytes per binary record when no property is a list, else `None`.
    pub fn stride(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => Some(size_of(s)),
                Kind::List { .. } => None,
            })
            .sum()
    }

    /// The fewest bytes one binary record can take (lists empty).
    pub fn min_record_bytes(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) | Kind::List { count: s, .. } => size_of(s),
            })
            .sum()
    }

    /// Index of the property called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.properties.iter().position(|p| p.name == name)
    }
}

/// A parsed header.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Header {
    /// The body's encoding.
    pub encoding: PlyEncoding,
    /// Elements in file order.
    pub elements: Vec<Element>,
    /// Byte offset of the body (just after the `end_header` line).
    pub body_start: usize,
}

/// Parses the header at the start of `bytes`. `path` names the file in errors; errors give the
/// header line number.
pub(crate) fn parse_header(bytes: &[u8], path: &Path) -> Result<Header, GeomError> {
    let err = |line: usize, message: String| {
        GeomError::parse(path, format!("PLY header line {line}: {message}"))
    };
    if !bytes.starts_with(b"ply") || !matches!(bytes.get(3), Some(b'\n' | b'\r')) {
        return Err(GeomError::parse(
            path,
            "not a PLY file (it does not start with the line 'ply')",
        ));
    }
    let end = find_subslice(bytes, b"end_header")
        .ok_or_else(|| GeomError::parse(path, "truncated PLY header: no 'end_header' line"))?;
    // The body starts after the end_header line's terminator, which matches the first line's.
    let crlf = bytes[3] == b'\r';
    let terminator: &[u8] = if crlf { b"\r\n" } else { b"\n" };
    let after = end + b"end_header".len();
    if !bytes[after..].starts_with(terminator) {
        return Err(GeomError::parse(
            path,
            "truncated PLY header: 'end_header' is not followed by a line end",
        ));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let lines = bytes[..end].split(|&b| b == b'\n');
    for (i, raw) in lines.enumerate().skip(1) {
        let line = i + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let comment = raw.starts_with(b"comment") || raw.starts_with(b"obj_info");
        let raw = match std::str::from_utf8(raw) {
            Ok(raw) => raw,
            Err(_) if comment || elements.is_empty() => continue,
            Err(e) => {
                return Err(err(
                    line,
                    format!("not text (byte {} of the line)", e.valid_up_to()),
                ));
            }
        };
        let mut words = raw.split_ascii_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let rest: Vec<&str> = words.collect();
        match keyword {
            "comment" | "obj_info" => {}
            "format" => {
                let [kind, version] = rest[..] else {
                    return Err(err(
                        line,
                        format!("expected 'format KIND 1.0', found '{raw}'"),
                    ));
                };
                if version != "1.0" {
                    return Err(err(
                        line,
                        format!("PLY version '{version}' is not supported (only 1.0)"),
                    ));
                }
                encoding = Some(match kind {
                    "ascii" => PlyEncoding::Ascii,
                    "binary_little_endian" => PlyEncoding::BinaryLittleEndian,
                    "binary_big_endian" => PlyEncoding::BinaryBigEndian,
                    _ => return Err(err(line, format!("unknown format '{kind}'"))),
                });
            }
            "element" => {
                let [name, count] = rest[..] else {
                    return Err(err(
                        line,
                        format!("expected 'element NAME COUNT', found '{raw}'"),
                    ));
                };
                let count = count.parse().map_err(|_| {
                    err(
                        line,
                        format!("element count '{count}' is not a non-negative integer"),
                    )
                })?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(line, "property before any element".into()));
                };
                let scalar = |name: &str| {
                    parse_ply_name(name)
                        .ok_or_else(|| err(line, format!("unknown property type '{name}'")))
                };
                let (kind, name) = match rest[..] {
                    ["list", count, item, name] => (
                        Kind::List {
                            count: scalar(count)?,
                            item: scalar(item)?,
                        },
                        name,
                    ),
                    [ty, name] if ty != "list" => (Kind::Scalar(scalar(ty)?), name),
                    _ => {
                        return Err(err(
                            line,
                            format!(
                                "expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME', found '{raw}'"
                            ),
                        ));
                    }
                };
                if let Kind::List {
                    count: Scalar::F32 | Scalar::F64,
                    ..
                } = kind
                {
                    return Err(err(
                        line,
                        format!("list '{name}' has a floating-point count type"),
                    ));
                }
                if element.find(name).is_some() {
                    return Err(err(
                        line,
                        format!(
                            "element '{}' has two properties called '{name}'",
                            element.name
                        ),
                    ));
                }
                element.properties.push(PropertyDef {
                    name: name.to_string(),
                    kind,
                });
            }
            _ if elements.is_empty() => {}
            _ => return Err(err(line, format!("unknown header keyword '{keyword}'"))),
        }
    }
    let encoding =
        encoding.ok_or_else(|| GeomError::parse(path, "PLY header has no 'format' line"))?;
    Ok(Header {
        encoding,
        elements,
        body_start: after + terminator.len(),
    })
}

/// Position of the first `needle` in `haystack` that starts a line.
fn find_subslice(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack
        .windows(needle.len())
        .enumerate()
        .find(|&(i, w)| w == needle && i > 0 && haystack[i - 1] == b'\n')
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Header, GeomError> {
        parse_header(text.as_bytes(), Path::new("t.ply"))
    }

    #[test]
    fn reads_elements_properties_and_aliases() {
        let text = "ply\nformat binary_big_endian 1.0\ncomment hi\nobj_info scanner\nelement vertex 2\nproperty float32 x\nproperty uint8 red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\nBODY";
        let h = parse(text).unwrap();
        assert_eq!(h.encoding, PlyEncoding::BinaryBigEndian);
        assert_eq!(h.elements.len(), 2);
        assert_eq!(h.elements[0].count, 2);
        assert_eq!(
            h.elements[0].properties[1],
            PropertyDef {
                name: "red".into(),
                kind: Kind::Scalar(Scalar::U8)
            }
        );
        assert_eq!(h.elements[0].stride(), Some(5));
        assert_eq!(h.elements[1].stride(), None);
        assert_eq!(h.elements[1].min_record_bytes(), 1);
        assert_eq!(&text.as_bytes()[h.body_start..], b"BODY");
    }

    #[test]
    fn crlf_header() {
        let text =
            "ply\r\nformat ascii 1.0\r\nelement vertex 0\r\nproperty double x\r\nend_header\r\n1";
        let h = parse(text).unwrap();
        assert_eq!(h.elements[0].properties[0].name, "x");
        assert_eq!(&text.as_bytes()[h.body_start..], b"1");
    }

    #[test]
    fn other_text_before_the_first_element_and_latin1_comments_are_comments() {
        // Blender 2.47's bare line (assimp's Wuson.ply) and a Latin-1 comment.
        let mut bytes = b"ply\nformat ascii 1.0\nCreated by Blender3D 247 - www.blender.org\n\
            comment cr\xe9\xe9\nelement vertex 1\nproperty float x\nend_header\n1\n"
            .to_vec();
        let h = parse_header(&bytes, Path::new("t.ply")).unwrap();
        assert_eq!(h.elements.len(), 1);
        assert_eq!(h.elements[0].properties.len(), 1);
        // After the first element, an unknown keyword is still an error, and so is a line that
        // is not text.
        let e = parse("ply\nformat ascii 1.0\nelement vertex 1\nproprety float x\nend_header\n")
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("line 4: unknown header keyword 'proprety'"),
            "{e}"
        );
        bytes =
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float \xe9\nend_header\n".to_vec();
        let e = parse_header(&bytes, Path::new("t.ply")).unwrap_err();
        assert!(e.to_string().contains("line 4: not text"), "{e}");
    }

    #[test]
    fn errors_name_the_line() {
        let bad_type =
            parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n")
                .unwrap_err();
        assert!(bad_type.to_string().contains("line 4"), "{bad_type}");
        let truncated = parse("ply\nformat ascii 1.0\nelement vertex 1\nprop").unwrap_err();
        assert!(
            truncated.to_string().contains("no 'end_header'"),
            "{truncated}"
        );
        let not_ply = parse("solid x\n").unwrap_err();
        assert!(not_ply.to_string().contains("not a PLY file"), "{not_ply}");
        let count = parse("ply\nformat ascii 1.0\nelement vertex -1\nend_header\n").unwrap_err();
        assert!(count.to_string().contains("line 3"), "{count}");
        let no_format = parse("ply\nelement vertex 1\nend_header\n").unwrap_err();
        assert!(no_format.to_string().contains("no 'format'"), "{no_format}");
    }
}
