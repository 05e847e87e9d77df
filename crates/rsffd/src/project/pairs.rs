//! Correspondence pairs of a project: a CSV file or an inline TOML array.

use std::path::Path;

use ffdkit_geom::Vec3;

use crate::RsffdError;

/// The CSV header of a pairs file.
const PAIRS_HEADER: [&str; 6] = ["ax", "ay", "az", "bx", "by", "bz"];

/// The column (0–5, as in [`PAIRS_HEADER`]) a header field names, in any case: `ax`, `xa`,
/// `x1`, `a_x`, `x_a` for the x of end a, and likewise.
fn column_of(field: &str) -> Option<usize> {
    let f = field.to_ascii_lowercase().replace('_', "");
    let (axis, end) = match f.as_bytes() {
        [e @ (b'a' | b'b'), x @ (b'x' | b'y' | b'z')]
        | [x @ (b'x' | b'y' | b'z'), e @ (b'a' | b'b')] => (*x, usize::from(*e == b'b')),
        [x @ (b'x' | b'y' | b'z'), e @ (b'1' | b'2')] => (*x, usize::from(*e == b'2')),
        _ => return None,
    };
    Some(3 * end + usize::from(axis - b'x'))
}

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

/// Reads a pairs CSV: the header `ax,ay,az,bx,by,bz` (any case, any column order, or the aliases
/// of `column_of` such as `x1,y1,z1,x2,y2,z2`), then one pair a row (blank lines skipped).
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
    let roles = match lines.next() {
        Some((n, header)) => {
            let roles: Option<Vec<usize>> = header
                .trim_start_matches('\u{feff}')
                .split(',')
                .map(|f| column_of(f.trim()))
                .collect();
            let permutation = roles.filter(|r| {
                let mut seen = [false; 6];
                r.len() == 6 && r.iter().all(|&k| !std::mem::replace(&mut seen[k], true))
            });
            match permutation {
                Some(r) => r,
                None => {
                    return Err(err(
                        n,
                        format!(
                            "header is \"{header}\", expected \"{expected}\" (any case and \
                             order; x1,y1,z1,x2,y2,z2 also accepted)"
                        ),
                    ));
                }
            }
        }
        None => {
            return Err(err(
                1,
                format!("file is empty; expected the header \"{expected}\" and rows"),
            ));
        }
    };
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
        for (&k, f) in roles.iter().zip(&fields) {
            v[k] = f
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_in_any_case_order_or_alias_read_the_same_pairs() {
        let dir = tempfile::tempdir().unwrap();
        let pairs = vec![
            (Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)),
            (Vec3::new(-0.1, 1e-7, 2.5), Vec3::new(7.25, -8.0, 0.0)),
        ];
        let written = dir.path().join("w.csv");
        write_pairs_csv(&written, &pairs).unwrap();
        assert_eq!(read_pairs_csv(&written).unwrap(), pairs);
        let cases = [
            ("X1,Y1,Z1,X2,Y2,Z2", [0, 1, 2, 3, 4, 5]),
            ("AX, Ay, az, BX, by, bZ", [0, 1, 2, 3, 4, 5]),
            ("bx,by,bz,ax,ay,az", [3, 4, 5, 0, 1, 2]),
            ("x_a,x_b,y_a,y_b,z_a,z_b", [0, 3, 1, 4, 2, 5]),
        ];
        for (k, (header, order)) in cases.iter().enumerate() {
            let path = dir.path().join(format!("{k}.csv"));
            let mut text = format!("{header}\n");
            for (a, b) in &pairs {
                let v = [a.x, a.y, a.z, b.x, b.y, b.z];
                let row: Vec<String> = order.iter().map(|&c| v[c].to_string()).collect();
                text.push_str(&(row.join(",") + "\n"));
            }
            std::fs::write(&path, text).unwrap();
            assert_eq!(read_pairs_csv(&path).unwrap(), pairs, "{header}");
        }
        for bad in ["ax,ay,az,bx,by", "ax,ay,az,ax,by,bz", "ax,ay,az,bx,by,bw"] {
            let path = dir.path().join("bad.csv");
            std::fs::write(&path, format!("{bad}\n1,2,3,4,5,6\n")).unwrap();
            let e = read_pairs_csv(&path).unwrap_err().to_string();
            assert!(e.contains("expected \"ax,ay,az,bx,by,bz\""), "{bad}: {e}");
        }
    }
}
