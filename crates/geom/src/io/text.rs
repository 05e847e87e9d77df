//! The lines of the text formats (OBJ, OFF), read as bytes.
//!
//! Their data are ASCII, but the names and comments round them are often not UTF-8: an OBJ's
//! `usemtl Terraindæk` in Latin-1 (assimp's `regr01.obj`). Such a line is read where it matters
//! ([`line_text`] on the data) and skipped where it does not, rather than the whole file being
//! refused. A UTF-8 byte-order mark is skipped; UTF-16 text is refused with what to do.

use std::path::Path;

use crate::error::GeomError;

/// The lines of `bytes` (`\n` or `\r\n` ends; a UTF-8 byte-order mark dropped), or an error naming
/// `path` when the text is UTF-16 (a byte-order mark) or the file holds NUL bytes in its first
/// 4 kB, as binary files and UTF-16 without a mark do (`format` names the format in it).
pub(crate) fn lines<'a>(
    bytes: &'a [u8],
    path: &Path,
    format: &str,
) -> Result<impl Iterator<Item = &'a [u8]>, GeomError> {
    if bytes.starts_with(&[0xFE, 0xFF]) || bytes.starts_with(&[0xFF, 0xFE]) {
        return Err(GeomError::parse(
            path,
            format!("{format} is UTF-16 text; save it as UTF-8 or ASCII"),
        ));
    }
    if let Some(at) = bytes.iter().take(4096).position(|&b| b == 0) {
        return Err(GeomError::parse(
            path,
            format!(
                "{format} text holds a NUL byte (byte {at}): the file is binary, or UTF-16 \
                 (save it as UTF-8 or ASCII)"
            ),
        ));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    Ok(bytes
        .split(|&b| b == b'\n')
        .map(|l| l.strip_suffix(b"\r").unwrap_or(l)))
}

/// Line `number` (1-based) of `path` as text, or an error naming both.
pub(crate) fn line_text<'a>(
    line: &'a [u8],
    number: usize,
    path: &Path,
) -> Result<&'a str, GeomError> {
    std::str::from_utf8(line).map_err(|e| {
        GeomError::parse(
            path,
            format!(
                "line {number}: not UTF-8 text (byte {} of the line)",
                e.valid_up_to()
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_order_marks_line_ends_and_utf16() {
        let p = Path::new("t.obj");
        let got: Vec<&[u8]> = lines(b"\xEF\xBB\xBFv 1\r\nf\n\xe6", p, "OBJ")
            .unwrap()
            .collect();
        assert_eq!(got, [&b"v 1"[..], b"f", b"\xe6"]);
        assert_eq!(line_text(b"v 1", 1, p).unwrap(), "v 1");
        let e = line_text(b"v \xe6", 7, p).unwrap_err().to_string();
        assert!(
            e.contains("t.obj") && e.contains("line 7: not UTF-8 text (byte 2"),
            "{e}"
        );
        for utf16 in [&b"\xFE\xFF\0v"[..], b"\xFF\xFEv\0"] {
            let e = lines(utf16, p, "OBJ").err().unwrap().to_string();
            assert!(e.contains("UTF-16 text; save it as UTF-8"), "{e}");
        }
        let e = lines(b"v 1\n\0v\0 ", p, "OBJ").err().unwrap().to_string();
        assert!(e.contains("NUL byte (byte 4)"), "{e}");
    }
}
