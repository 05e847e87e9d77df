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

/// The rows of a pairs file: coordinates, or point indices into the two clouds (resolved by
/// [`Project::load`](super::Project::load), which reads the clouds for them).
#[derive(Debug, Clone, PartialEq)]
pub enum PairRows {
    /// `(x_a, x_b)` pairs, input units.
    Points(Vec<(Vec3, Vec3)>),
    /// `(line, i_a, i_b)`: 0-based point indices into clouds a and b, with the file's 1-based
    /// line for errors.
    Indices(Vec<(usize, usize, usize)>),
}

/// A pairs file as read: its rows and at most one warning (a file without a header).
#[derive(Debug, Clone, PartialEq)]
pub struct PairsCsv {
    /// The pairs.
    pub rows: PairRows,
    /// One line (without the `warning:` prefix) when the file was read by guesswork.
    pub warning: Option<String>,
}

/// The index column (0 for end a, 1 for b) a header field names, in any case: `ia`, `ai`,
/// `i_a`, `index_a`, `i1`, `index1`.
fn index_column_of(field: &str) -> Option<usize> {
    let f = field.to_ascii_lowercase().replace('_', "");
    match f.as_str() {
        "ia" | "ai" | "indexa" | "i1" | "index1" => Some(0),
        "ib" | "bi" | "indexb" | "i2" | "index2" => Some(1),
        _ => None,
    }
}

/// `roles` when they name each of `n` columns exactly once.
fn permutation<const N: usize>(roles: Option<Vec<usize>>) -> Option<Vec<usize>> {
    roles.filter(|r| {
        let mut seen = [false; N];
        r.len() == N && r.iter().all(|&k| !std::mem::replace(&mut seen[k], true))
    })
}

/// The non-blank lines of a text file as `(1-based line, trimmed text)`, a leading byte-order
/// mark removed.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim().trim_start_matches('\u{feff}')))
        .filter(|(_, l)| !l.is_empty())
}

/// Reads a pairs CSV: a header, then one pair a row (blank lines skipped). The header is
/// `ax,ay,az,bx,by,bz` (any case, any column order, or the aliases of `column_of` such as
/// `x1,y1,z1,x2,y2,z2`), or `ia,ib` for 0-based point indices into the two clouds (also `i1,i2`,
/// `index_a,index_b`). A file whose first row is six numbers has no header: it is read as
/// `ax,ay,az,bx,by,bz` with a warning.
///
/// # Errors
/// [`RsffdError::PairsFile`] naming the file and line: unreadable, wrong header, wrong column
/// count, a field that is not a finite number (an index: not a whole number ≥ 0), or no rows.
pub fn read_pairs_csv(path: &Path) -> Result<PairsCsv, RsffdError> {
    let err = |line: usize, message: String| RsffdError::PairsFile {
        file: path.to_path_buf(),
        line,
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(0, format!("cannot read: {e}")))?;
    let mut lines = data_lines(&text).peekable();
    let expected = PAIRS_HEADER.join(",");
    let Some(&(n, header)) = lines.peek() else {
        return Err(err(
            1,
            format!("file is empty; expected the header \"{expected}\" and rows"),
        ));
    };
    let fields: Vec<&str> = header.split(',').map(str::trim).collect();
    let numeric = fields.iter().all(|f| f.parse::<f64>().is_ok());
    let mut warning = None;
    let roles = if numeric && fields.len() == 6 {
        warning = Some(format!(
            "{}: no header; its six columns are read as {expected} (add that header line, or \
             ia,ib for point indices, to say so)",
            path.display()
        ));
        Some([0, 1, 2, 3, 4, 5].to_vec())
    } else {
        lines.next();
        permutation::<6>(fields.iter().map(|f| column_of(f)).collect())
    };
    if roles.is_none() {
        let Some(roles) = permutation::<2>(fields.iter().map(|f| index_column_of(f)).collect())
        else {
            return Err(err(
                n,
                format!(
                    "header is \"{header}\", expected \"{expected}\" (any case and order; \
                     x1,y1,z1,x2,y2,z2 also accepted) or \"ia,ib\" for point indices"
                ),
            ));
        };
        let rows = parse_rows(
            lines,
            &roles,
            &["ia", "ib"],
            "a point index (a whole number ≥ 0)",
            |f| f.parse::<usize>().ok(),
            &err,
        )?
        .into_iter()
        .map(|(n, [ia, ib])| (n, ia, ib))
        .collect();
        return Ok(PairsCsv {
            rows: PairRows::Indices(rows),
            warning,
        });
    }
    let roles = roles.unwrap_or_default();
    let pairs = parse_rows(
        lines,
        &roles,
        &PAIRS_HEADER,
        "a finite number",
        |f| f.parse::<f64>().ok().filter(|x| x.is_finite()),
        &err,
    )?
    .into_iter()
    .map(|(_, v)| to_pair(v))
    .collect();
    Ok(PairsCsv {
        rows: PairRows::Points(pairs),
        warning,
    })
}

/// The data rows of a pairs CSV as `(line, values)`: each row has `N` comma-separated fields, file
/// column `c` holding value `roles[c]` (named `names[roles[c]]` in errors), each accepted by
/// `parse` (a field it refuses is "not WHAT"); at least one row.
fn parse_rows<'a, T: Copy + Default, const N: usize>(
    lines: impl Iterator<Item = (usize, &'a str)>,
    roles: &[usize],
    names: &[&str; N],
    what: &str,
    parse: impl Fn(&str) -> Option<T>,
    err: &impl Fn(usize, String) -> RsffdError,
) -> Result<Vec<(usize, [T; N])>, RsffdError> {
    let mut rows = Vec::new();
    for (n, l) in lines {
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        if fields.len() != N {
            return Err(err(
                n,
                format!(
                    "{} columns, expected {N} ({})",
                    fields.len(),
                    names.join(",")
                ),
            ));
        }
        let mut v = [T::default(); N];
        for (&k, f) in roles.iter().zip(&fields) {
            v[k] = parse(f)
                .ok_or_else(|| err(n, format!("column {}: \"{f}\" is not {what}", names[k])))?;
        }
        rows.push((n, v));
    }
    if rows.is_empty() {
        return Err(err(1, "no pairs after the header".into()));
    }
    Ok(rows)
}

/// One row of a picking list: a point index into the cloud picked on, or a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pick {
    /// 0-based index into the component's cloud.
    Index(usize),
    /// A point, input units.
    Point(Vec3),
}

/// The columns of a picking list that are read.
enum Columns {
    /// The index column.
    Index(usize),
    /// The x, y, z columns.
    Xyz([usize; 3]),
    /// A label (any text, commas included) and then x, y, z: the last three fields.
    LabelXyz,
}

/// The fields of one picking-list row: split at commas when it has any (CloudCompare's
/// separator, so that a label such as `Point #3` stays whole), else at semicolons, else at blanks.
fn pick_fields(line: &str) -> Vec<&str> {
    let fields: Vec<&str> = if line.contains(',') {
        line.split(',').collect()
    } else if line.contains(';') {
        line.split(';').collect()
    } else {
        line.split_whitespace().collect()
    };
    fields.into_iter().map(str::trim).collect()
}

/// Whether `field` is a finite number.
fn is_number(field: &str) -> bool {
    field.parse::<f64>().is_ok_and(f64::is_finite)
}

/// Reads a picking list as CloudCompare's point-list picking tool exports it
/// (`qCC/ccPointListPickingDlg.cpp`, `exportToASCII`: no header, one picked point a line, comma
/// separated, 12 significant digits), in each of its four forms:
///
/// ```text
/// x,y,z                    "x,y,z"
/// local index,x,y,z        "local index,x,y,z"   (the row's place in the list + the start index)
/// global index,x,y,z       "global index,x,y,z"  (the point's index in the cloud)
/// label name,x,y,z         "label name,x,y,z"    (Point #0, Point #1, … unless renamed)
/// ```
///
/// The coordinates are what is read: they are the point in every form (the first column is not
/// used: local and global indices look alike). Also read, though CloudCompare does not write
/// them: a header line naming the columns in any case (`index`/`idx`/`id`, `x`, `y`, `z`),
/// semicolons or blanks between the fields, and a list of 0-based point indices alone, one a
/// line. Returns `(line, pick)` in file order.
///
/// # Errors
/// [`RsffdError::PairsFile`] naming the file and line: unreadable, a header without `index` or
/// `x,y,z`, a row of another column count, a field that is not a finite number (an index: not a
/// whole number ≥ 0), or no rows.
pub fn read_pick_list(path: &Path) -> Result<Vec<(usize, Pick)>, RsffdError> {
    let err = |line: usize, message: String| RsffdError::PairsFile {
        file: path.to_path_buf(),
        line,
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(0, format!("cannot read: {e}")))?;
    let mut lines = data_lines(&text)
        .map(|(n, l)| (n, pick_fields(l)))
        .peekable();
    const FORMS: &str = "x,y,z, index,x,y,z, label,x,y,z or index";
    // The columns read (x, y, z when present, else the index) and the row width (0: any ≥ 4).
    let (width, columns) = match lines.peek() {
        None => return Err(err(1, format!("file is empty; expected rows of {FORMS}"))),
        Some((_, fields))
            if fields.len() >= 4
                && !is_number(fields[0])
                && fields[fields.len() - 3..].iter().all(|f| is_number(f)) =>
        {
            (0, Columns::LabelXyz)
        }
        Some((n, fields)) if fields.iter().any(|f| f.parse::<f64>().is_err()) => {
            let n = *n;
            let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
            let at = |keys: &[&str]| names.iter().position(|f| keys.contains(&f.as_str()));
            let (index, x, y, z) = (
                at(&["index", "idx", "id", "i"]),
                at(&["x"]),
                at(&["y"]),
                at(&["z"]),
            );
            let columns = match (x, y, z, index) {
                (Some(x), Some(y), Some(z), _) => Some(Columns::Xyz([x, y, z])),
                (.., Some(i)) => Some(Columns::Index(i)),
                _ => None,
            };
            let Some(columns) = columns else {
                return Err(err(
                    n,
                    format!(
                        "header is \"{}\", expected columns {FORMS} (any case)",
                        fields.join(",")
                    ),
                ));
            };
            let width = names.len();
            lines.next();
            (width, columns)
        }
        Some((n, fields)) => match fields.len() {
            1 => (1, Columns::Index(0)),
            3 => (3, Columns::Xyz([0, 1, 2])),
            4 => (4, Columns::Xyz([1, 2, 3])),
            k => {
                return Err(err(
                    *n,
                    format!("{k} columns, expected {FORMS} (with or without a header)"),
                ));
            }
        },
    };
    let mut picks = Vec::new();
    for (n, fields) in lines {
        if (width > 0 && fields.len() != width) || (width == 0 && fields.len() < 4) {
            let expected = if width > 0 {
                width.to_string()
            } else {
                "a label and x,y,z".into()
            };
            return Err(err(
                n,
                format!("{} columns, expected {expected}", fields.len()),
            ));
        }
        let xyz = |cols: [usize; 3]| {
            let mut v = [0.0; 3];
            for (o, &c) in v.iter_mut().zip(&cols) {
                *o = fields[c]
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| err(n, format!("\"{}\" is not a finite number", fields[c])))?;
            }
            Ok::<_, RsffdError>(Pick::Point(Vec3::new(v[0], v[1], v[2])))
        };
        let pick = match columns {
            Columns::Xyz(cols) => xyz(cols)?,
            Columns::LabelXyz => {
                let k = fields.len();
                xyz([k - 3, k - 2, k - 1])?
            }
            Columns::Index(c) => Pick::Index(fields[c].parse::<usize>().map_err(|_| {
                err(
                    n,
                    format!(
                        "index \"{}\" is not a point index (a whole number ≥ 0)",
                        fields[c]
                    ),
                )
            })?),
        };
        picks.push((n, pick));
    }
    if picks.is_empty() {
        return Err(err(1, "no picked points".into()));
    }
    Ok(picks)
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
        assert_eq!(
            read_pairs_csv(&written).unwrap().rows,
            PairRows::Points(pairs.clone())
        );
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
            let read = read_pairs_csv(&path).unwrap();
            assert_eq!(read.rows, PairRows::Points(pairs.clone()), "{header}");
            assert_eq!(read.warning, None);
        }
        for bad in ["ax,ay,az,bx,by", "ax,ay,az,ax,by,bz", "ax,ay,az,bx,by,bw"] {
            let path = dir.path().join("bad.csv");
            std::fs::write(&path, format!("{bad}\n1,2,3,4,5,6\n")).unwrap();
            let e = read_pairs_csv(&path).unwrap_err().to_string();
            assert!(e.contains("expected \"ax,ay,az,bx,by,bz\""), "{bad}: {e}");
        }
    }

    #[test]
    fn index_files_headerless_files_and_their_malformed_variants() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.csv");
        let read = |text: &str| {
            std::fs::write(&path, text).unwrap();
            read_pairs_csv(&path)
        };
        let r = read("IA,ib\n0,5\n\n12,3\n").unwrap();
        assert_eq!(r.rows, PairRows::Indices(vec![(2, 0, 5), (4, 12, 3)]));
        assert_eq!(r.warning, None);
        let r = read("index_b,index_a\n7,1\n").unwrap();
        assert_eq!(r.rows, PairRows::Indices(vec![(2, 1, 7)]));
        // No header, six numbers: read as a,b with one warning naming the file.
        let r = read("1,2,3,4,5,6\n7,8,9,10,11,12\n").unwrap();
        assert_eq!(
            r.rows,
            PairRows::Points(vec![
                to_pair([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
                to_pair([7.0, 8.0, 9.0, 10.0, 11.0, 12.0])
            ])
        );
        let w = r.warning.unwrap();
        assert!(w.contains("p.csv") && w.contains("no header"), "{w}");
        for (bad, what) in [
            (
                "ia,ib\n0,-1\n",
                "p.csv:2: column ib: \"-1\" is not a point index",
            ),
            ("ia,ib\n0,1.5\n", "not a point index"),
            ("ia,ib\n0,1,2\n", "3 columns, expected 2"),
            ("ia,ib\n", "no pairs"),
            ("ia,ia\n0,1\n", "expected"),
            ("0,1\n", "\"ia,ib\" for point indices"),
            ("1,2,3,4,5,6\n1,2,3\n", "p.csv:2: 3 columns"),
            ("1,2,3,4,5,6\n1,2,3,4,5,x\n", "not a finite number"),
        ] {
            let e = read(bad).unwrap_err().to_string();
            assert!(e.contains(what) && e.contains("p.csv"), "{bad:?}: {e}");
        }
    }

    /// CloudCompare's four exports of one picking list (written as its `exportToASCII` writes
    /// them, by `scripts/cloudcompare_picks.py`) read as the same points: the picked points
    /// within the float precision CloudCompare keeps them in.
    #[test]
    fn cloudcompare_exports_in_all_four_forms_read_as_the_picked_points() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cloudcompare");
        let picked = [
            Vec3::new(500123.2468, 4649876.5123, 102.3391),
            Vec3::new(500124.0071, 4649877.7502, 101.9688),
            Vec3::new(500119.5013, 4649871.1249, 0.00001234),
            Vec3::new(500120.6251, 4649880.0037, -3.4999),
        ];
        let read = |form: &str| read_pick_list(&dir.join(format!("picks_{form}.txt"))).unwrap();
        let xyz = read("xyz");
        for (k, ((line, pick), want)) in xyz.iter().zip(&picked).enumerate() {
            assert_eq!(*line, k + 1);
            let Pick::Point(p) = pick else {
                panic!("{pick:?}")
            };
            // Shifted by (-500000, -4649000, 0) as floats: ~6e-5 apart at 877 m.
            assert!((p - want).amax() < 1e-4, "{p} {want}");
            assert!((p - want).amax() > 0.0 || want.z == 0.0);
        }
        for form in ["ixyz", "gxyz", "lxyz"] {
            assert_eq!(read(form), xyz, "{form}");
        }
    }

    #[test]
    fn picking_lists_in_each_form_with_and_without_a_header() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("picks.txt");
        let read = |text: &str| {
            std::fs::write(&path, text).unwrap();
            read_pick_list(&path)
        };
        let p = |x, y, z| Pick::Point(Vec3::new(x, y, z));
        let points = vec![(1, p(1.0, 2.0, 3.0)), (2, p(-4.5, 0.0, 1e-3))];
        assert_eq!(read("1,2,3\n-4.5,0,1e-3\n").unwrap(), points);
        assert_eq!(read("1 2 3\n-4.5\t0 1e-3\n").unwrap(), points);
        assert_eq!(read("1;2;3\n-4.5;0;1e-3\n").unwrap(), points);
        // index,x,y,z: the coordinates are used.
        assert_eq!(read("17,1,2,3\n4,-4.5,0,1e-3\n").unwrap(), points);
        let shifted: Vec<_> = points.iter().map(|(n, q)| (n + 1, *q)).collect();
        assert_eq!(
            read("Index,X,Y,Z\n17,1,2,3\n4,-4.5,0,1e-3\n").unwrap(),
            shifted
        );
        assert_eq!(read("z,x,y\n3,1,2\n1e-3,-4.5,0\n").unwrap(), shifted);
        assert_eq!(
            read("9\n0\n").unwrap(),
            vec![(1, Pick::Index(9)), (2, Pick::Index(0))]
        );
        assert_eq!(read("INDEX\n9\n").unwrap(), vec![(2, Pick::Index(9))]);
        // label,x,y,z: the label may hold blanks and commas.
        assert_eq!(
            read("Point #0,1,2,3\nhole 2, aft,-4.5,0,1e-3\n").unwrap(),
            points
        );
        for (bad, what) in [
            ("", "empty"),
            ("index\n", "no picked points"),
            ("name,colour\nx,y\n", "expected columns"),
            ("1,2\n", "2 columns"),
            ("1,2,3\n1,2\n", "picks.txt:2: 2 columns, expected 3"),
            ("1,2,3\n1,2,nan\n", "not a finite number"),
            ("index\n-3\n", "not a point index"),
            (
                "Point #0,1,2,3\nPoint #1,1,2\n",
                "expected a label and x,y,z",
            ),
            ("Point #0,1,2,3\nPoint #1,1,2,z\n", "not a finite number"),
        ] {
            let e = read(bad).unwrap_err().to_string();
            assert!(e.contains(what) && e.contains("picks.txt"), "{bad:?}: {e}");
        }
    }
}
