//! Correspondence pairs of a project: a CSV file or an inline TOML array.

use std::path::Path;

use ffdkit_geom::Vec3;

use crate::RsffdError;

/// The CSV header of a pairs file.
const PAIRS_HEADER: [&str; 6] = ["ax", "ay", "az", "bx", "by", "bz"];

/// Six finite numbers as a pair of points.
fn to_pair(v: [f64; 6]) -> (Vec3, Vec3) {
    (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
}

/// Inline `pairs = [[ax, ay, az, bx, by, bz], …]` (integers allowed).
pub(super) fn inline_pairs(
    rows: &[toml::Value],
    file: &Path,
    line: usize,
) -> Result<Vec<(Vec3, Vec3)>, RsffdError> {
    let err = |message: String| RsffdError::InlinePairs {
        file: file.to_path_buf(),
        line,
        message,
    };
    if rows.is_empty() {
        return Err(err(
            "pairs is empty; give at least one [ax, ay, az, bx, by, bz] row".into(),
        ));
    }
    rows.iter()
        .enumerate()
        .map(|(r, row)| {
            let values = row.as_array().filter(|v| v.len() == 6).ok_or_else(|| {
                err(format!(
                    "pair {} is not a row of 6 numbers [ax, ay, az, bx, by, bz]",
                    r + 1
                ))
            })?;
            let mut out = [0.0; 6];
            for (k, (o, v)) in out.iter_mut().zip(values).enumerate() {
                *o = match v {
                    toml::Value::Float(x) => *x,
                    toml::Value::Integer(i) => *i as f64,
                    _ => {
                        return Err(err(format!(
                            "pair {}, column {}: not a number",
                            r + 1,
                            PAIRS_HEADER[k]
                        )));
                    }
                };
                if !o.is_finite() {
                    return Err(err(format!(
                        "pair {}, column {}: {} is not finite",
                        r + 1,
                        PAIRS_HEADER[k],
                        o
                    )));
                }
            }
            Ok(to_pair(out))
        })
        .collect()
}

/// Reads a pairs CSV: the header `ax,ay,az,bx,by,bz`, then one pair a row (blank lines skipped).
///
/// # Errors
/// [`RsffdError::PairsFile`] naming the file and line: unreadable, wrong header, wrong column
/// count, a field that is not a finite number, or no rows.
pub fn read_pairs_csv(path: &Path) -> Result<Vec<(Vec3, Vec3)>, RsffdError> {
    let err = |line: usize, message: String| RsffdError::PairsFile {
        file: path.to_path_buf(),
        line,
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(0, format!("cannot read: {e}")))?;
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let expected = PAIRS_HEADER.join(",");
    match lines.next() {
        Some((n, header)) => {
            let fields: Vec<&str> = header
                .trim_start_matches('\u{feff}')
                .split(',')
                .map(str::trim)
                .collect();
            if fields != PAIRS_HEADER {
                return Err(err(
                    n,
                    format!("header is \"{header}\", expected \"{expected}\""),
                ));
            }
        }
        None => {
            return Err(err(
                1,
                format!("file is empty; expected the header \"{expected}\" and rows"),
            ));
        }
    }
    let mut pairs = Vec::new();
    for (n, l) in lines {
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        if fields.len() != 6 {
            return Err(err(
                n,
                format!("{} columns, expected 6 ({expected})", fields.len()),
            ));
        }
        let mut v = [0.0; 6];
        for (k, (o, f)) in v.iter_mut().zip(&fields).enumerate() {
            *o = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    err(
                        n,
                        format!("column {}: \"{f}\" is not a finite number", PAIRS_HEADER[k]),
                    )
                })?;
        }
        pairs.push(to_pair(v));
    }
    if pairs.is_empty() {
        return Err(err(1, "no pairs after the header".into()));
    }
    Ok(pairs)
}

/// Writes `pairs` as a pairs CSV ([`read_pairs_csv`] reads it back exactly: shortest
/// round-trip decimals), atomically.
///
/// # Errors
/// [`RsffdError::Geom`] when the file cannot be written.
pub fn write_pairs_csv(path: &Path, pairs: &[(Vec3, Vec3)]) -> Result<(), RsffdError> {
    ffdkit_geom::io::atomic::write_atomic(path, |w| {
        writeln!(w, "{}", PAIRS_HEADER.join(","))?;
        for (x, y) in pairs {
            writeln!(w, "{},{},{},{},{},{}", x.x, x.y, x.z, y.x, y.y, y.z)?;
        }
        Ok(())
    })?;
    Ok(())
}
