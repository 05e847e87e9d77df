//! The report of an `ffdkit assemble` run directory.
//!
//! Reads `report.json` as the typed [`Report`] `ffdkit assemble` writes (a file that does not
//! parse is refused naming it), `history.csv` (`iteration,mean_distance,constraint_cost,overlaps`)
//! and `components/NAME.ply`. The report's `project` (absolute or relative to the run directory)
//! gives the "before" state (its component clouds) and the pairs; `distances_initial` and
//! `distances_final` the Fig. 15 histogram. The results are labelled rows grouped as fit,
//! lengths, overlaps, convergence and timing, each saying its unit and what is good.

use std::path::{Path, PathBuf};

use super::render::{Item, Paint, Preset, Shape, palette};
use anyhow::{Context, Result, bail};
use ffdkit_geom::{PointCloud, Vec3};
use ffdkit_rsffd::assembly::pair_check::{CloudIndex, check_set};
use ffdkit_rsffd::assembly::report::{ComponentReport, Report};
use ffdkit_rsffd::assembly::solve::HistoryRow;
use ffdkit_rsffd::project::Project;

use super::plot::{LengthChange, Plot};
use super::{
    Figure, FigureBody, ReportData, RunKind, SceneObject, Table, flatten_json, fmt_num,
    read_record, render_png, results, viewer,
};

/// Whether `dir` holds an assembly run: its `report.json` (read by [`collect`], which names the
/// file when it is not an assembly report).
pub fn is_assembly(dir: &Path) -> bool {
    dir.join("report.json").is_file()
}

/// Reads `report.json` as the typed [`Report`].
///
/// # Errors
/// When the file cannot be read, or does not parse as a report (one line naming the file).
pub fn read_report(path: &Path) -> Result<Report> {
    read_record(path, "an assembly report", "ffdkit assemble")
}

/// The cells of a component's table row after its name.
fn cells(c: &ComponentReport) -> Vec<String> {
    vec![
        c.points.to_string(),
        fmt_num(c.initial_length),
        fmt_num(c.final_length),
        fmt_num(c.length_change_pct),
    ]
}

/// Parses `history.csv` (columns found by header name).
pub fn read_history(path: &Path) -> Result<Vec<HistoryRow>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines().enumerate();
    let header: Vec<&str> = match lines.next() {
        Some((_, h)) => h.split(',').map(str::trim).collect(),
        None => bail!("{}: empty file; expected a header line", path.display()),
    };
    let col = |name: &str| {
        header.iter().position(|h| *h == name).with_context(|| {
            format!(
                "{}: no `{name}` column in the header `{}`",
                path.display(),
                header.join(",")
            )
        })
    };
    let (it, md, cc, ov) = (
        col("iteration")?,
        col("mean_distance")?,
        col("constraint_cost")?,
        col("overlaps")?,
    );
    lines
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, line)| {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            let bad = || {
                format!(
                    "{}:{}: expected {} numeric columns",
                    path.display(),
                    n + 1,
                    header.len()
                )
            };
            let num = |k: usize| {
                cells
                    .get(k)
                    .and_then(|c| c.parse::<f64>().ok())
                    .with_context(bad)
            };
            Ok(HistoryRow {
                iteration: num(it)? as usize,
                mean_distance: num(md)?,
                constraint_cost: num(cc)?,
                overlaps: num(ov)? as usize,
            })
        })
        .collect()
}

/// The project file `report.project` names, resolved against the run directory; `None` when
/// it names none.
fn project_path(dir: &Path, report: &Report) -> Option<PathBuf> {
    if report.project.is_empty() {
        return None;
    }
    let p = PathBuf::from(&report.project);
    Some(if p.is_absolute() { p } else { dir.join(p) })
}

/// The palette colour of component `name` (its index in the table).
fn colour(rows: &[ComponentReport], name: &str) -> [u8; 3] {
    palette(rows.iter().position(|r| r.name == name).unwrap_or(0))
}

/// Render items: every cloud as points in its component's colour.
fn items<'a>(clouds: &'a [(String, PointCloud)], rows: &[ComponentReport]) -> Vec<Item<'a>> {
    clouds
        .iter()
        .map(|(name, c)| Item {
            shape: Shape::Points(&c.positions),
            paint: Paint::Solid(colour(rows, name)),
        })
        .collect()
}

/// Viewer objects: every cloud as points in its component's colour.
fn objects<'a>(
    clouds: &'a [(String, PointCloud)],
    rows: &[ComponentReport],
) -> Vec<SceneObject<'a>> {
    clouds
        .iter()
        .map(|(name, c)| (name.clone(), colour(rows, name), &c.positions[..], &[][..]))
        .collect()
}

/// Colours of the pair layer's distance classes, from the shortest quarter (green) to the
/// longest (red) of the longest distance in either state.
const PAIR_CLASSES: [[u8; 3]; 4] = [[30, 150, 60], [160, 180, 30], [240, 140, 20], [210, 30, 30]];

/// Colour of the pairs with an end far from its own cloud (the `pairs check` flag).
const FAR_PAIR: [u8; 3] = [230, 0, 230];

/// Every pair of `project` as a segment, as given (before) and carried to the run (after: each
/// end follows the input point of its component nearest it, offset kept, to that point's place
/// in `after`), with whether it has an end far from its own cloud. `None` when a cloud is
/// missing from either state.
type PairStates = (Vec<(Vec3, Vec3)>, Vec<(Vec3, Vec3)>, Vec<bool>);

fn pair_states(
    project: &Project,
    before: &[(String, PointCloud)],
    after: &[(String, PointCloud)],
) -> Option<PairStates> {
    fn find<'c>(clouds: &'c [(String, PointCloud)], name: &str) -> Option<&'c Vec<Vec3>> {
        clouds
            .iter()
            .find(|(n, c)| n == name && !c.positions.is_empty())
            .map(|(_, c)| &c.positions)
    }
    let mut index = Vec::new();
    for c in &project.components {
        let (b, a) = (find(before, &c.name)?, find(after, &c.name)?);
        if a.len() != b.len() {
            return None;
        }
        index.push((CloudIndex::new(b, project.parameters.lambda), a));
    }
    let carry = |c: usize, x: &Vec3| {
        let (i, _) = index[c].0.nearest(x);
        let scanned = find(before, &project.components[c].name).map_or(*x, |b| b[i]);
        index[c].1[i] + (x - scanned)
    };
    let (mut given, mut carried, mut far) = (Vec::new(), Vec::new(), Vec::new());
    for c in &project.correspondences {
        let check = check_set(&c.pairs, &index[c.a].0, &index[c.b].0);
        let mut flags = vec![false; c.pairs.len()];
        for f in &check.far {
            flags[f.row] = true;
        }
        for (x, y) in &c.pairs {
            given.push((*x, *y));
            carried.push((carry(c.a, x), carry(c.b, y)));
        }
        far.extend(flags);
    }
    Some((given, carried, far))
}

/// The pair layer of one state: one object of segments (two vertices each) per distance class
/// up to `longest`, and one of the far pairs; empty classes left out.
fn pair_layer(
    segments: &[(Vec3, Vec3)],
    far: &[bool],
    longest: f64,
) -> Vec<(String, [u8; 3], Vec<Vec3>)> {
    let n = PAIR_CLASSES.len();
    let mut classes: Vec<Vec<Vec3>> = vec![Vec::new(); n + 1];
    for ((x, y), far) in segments.iter().zip(far) {
        let k = if *far {
            n
        } else {
            (((x - y).norm() / longest.max(f64::MIN_POSITIVE) * n as f64) as usize).min(n - 1)
        };
        classes[k].extend([*x, *y]);
    }
    classes
        .into_iter()
        .enumerate()
        .filter(|(_, v)| !v.is_empty())
        .map(|(k, v)| {
            let count = v.len() / 2;
            if k == n {
                (
                    format!("pairs far from their clouds ({count})"),
                    FAR_PAIR,
                    v,
                )
            } else {
                let (lo, hi) = (
                    longest * k as f64 / n as f64,
                    longest * (k + 1) as f64 / n as f64,
                );
                (
                    format!("pairs {}–{} ({count})", fmt_num(lo), fmt_num(hi)),
                    PAIR_CLASSES[k],
                    v,
                )
            }
        })
        .collect()
}

/// Reads the assembly run in `dir`.
pub fn collect(dir: &Path) -> Result<ReportData> {
    let report_path = dir.join("report.json");
    let report = read_report(&report_path)?;
    let mut notes = Vec::new();
    if report.from_flat {
        notes.push("the solve started from the flattened state (Exp. 2); \"before\" shows the scanned input".into());
    }
    let rows = &report.components;
    for d in &report.determinacy.undetermined {
        notes.push(format!(
            "not determined by the pairs and constraints: {} (singular value ratio {})",
            d.description,
            fmt_num(d.singular_value_ratio)
        ));
    }

    let summary = results::sections(&report);
    let mut parameters = Vec::new();
    flatten_json(
        "",
        &serde_json::to_value(&report.parameters)?,
        &mut parameters,
    );
    parameters.retain(|(k, _)| !k.is_empty());
    let threshold_pct = results::band_pct(&report);

    let table = Table {
        caption: format!("Components (length change band ±{threshold_pct:.2} %)"),
        header: [
            "component",
            "points",
            "initial length",
            "final length",
            "change %",
        ]
        .map(String::from)
        .to_vec(),
        flagged: rows
            .iter()
            .map(|r| r.length_change_pct.abs() > threshold_pct)
            .collect(),
        rows: rows
            .iter()
            .map(|r| std::iter::once(r.name.clone()).chain(cells(r)).collect())
            .collect(),
    };

    // Clouds after (the run's output): the run folder must be whole, every component readable
    // with the count report.json gives, before anything is written.
    let mut after = Vec::new();
    for r in rows {
        let p = crate::cmd::compare::component_file(dir, &r.name);
        let cloud = ffdkit_geom::io::read_cloud(&p).with_context(|| {
            format!(
                "{}: the run is incomplete (component {} unreadable); re-run the assembly",
                dir.display(),
                r.name
            )
        })?;
        if cloud.len() != r.points {
            bail!(
                "{}: {} points, but report.json gives {} for component {}; the run is incomplete, re-run the assembly",
                p.display(),
                cloud.len(),
                r.points,
                r.name
            );
        }
        after.push((r.name.clone(), cloud));
    }
    // Before (the project's inputs).
    let project = match project_path(dir, &report) {
        Some(p) => match Project::load(&p) {
            Ok(project) => Some(project),
            Err(e) => {
                notes.push(format!("before state not shown: {e}"));
                None
            }
        },
        None => {
            notes.push(
                "report.json names no `project`: before state and initial distances not shown"
                    .into(),
            );
            None
        }
    };
    let mut before: Vec<(String, PointCloud)> = Vec::new();
    if let Some(project) = &project {
        for c in &project.components {
            match ffdkit_geom::io::read_cloud(&c.points) {
                Ok(cloud) => before.push((c.name.clone(), cloud)),
                Err(e) => notes.push(format!("input of {} not shown: {e}", c.name)),
            }
        }
    }

    let mut figures = Vec::new();
    for (label, clouds) in [("before", &before), ("after", &after)] {
        if clouds.is_empty() {
            continue;
        }
        for preset in [Preset::Front, Preset::Top, Preset::ThreeQuarter] {
            figures.push(Figure {
                name: format!("{label}-{preset}"),
                caption: format!("{label}, {preset} view (one colour per component)"),
                body: FigureBody::Png(render_png(&items(clouds, rows), preset)?),
            });
        }
    }
    // Displacement of every point, where before and after hold the same points.
    let moved: Vec<(&PointCloud, Vec<f64>)> = after
        .iter()
        .filter_map(|(name, a)| {
            let (_, b) = before.iter().find(|(n, _)| n == name)?;
            (b.len() == a.len()).then(|| {
                (
                    a,
                    a.positions
                        .iter()
                        .zip(&b.positions)
                        .map(|(p, q)| (p - q).norm())
                        .collect(),
                )
            })
        })
        .collect();
    if !moved.is_empty() {
        let disp: Vec<Item> = moved
            .iter()
            .map(|(c, d)| Item {
                shape: Shape::Points(&c.positions),
                paint: Paint::Scalar(d),
            })
            .collect();
        let max = moved
            .iter()
            .flat_map(|(_, d)| d)
            .fold(0.0f64, |m, &x| m.max(x));
        let min = moved
            .iter()
            .flat_map(|(_, d)| d)
            .fold(f64::INFINITY, |m, &x| m.min(x));
        figures.push(Figure {
            name: "displacement".into(),
            caption: format!(
                "displacement per point, three-quarter view (viridis, {} to {} input units, bar at the right)",
                fmt_num(min),
                fmt_num(max)
            ),
            body: FigureBody::Png(render_png(&disp, Preset::ThreeQuarter)?),
        });
    }

    let history_path = dir.join("history.csv");
    match read_history(&history_path) {
        Ok(h) => figures.push(Figure::plot(
            "convergence",
            "ε_reg (Eq. 13) and constraint cost per iteration (cf. the paper's Fig. 13 / 16)",
            Plot::Convergence(&h),
        )?),
        Err(e) => notes.push(format!("no convergence plot: {e:#}")),
    }
    let listed = |d: &Vec<f64>| (!d.is_empty()).then(|| d.clone());
    let initial = listed(&report.distances_initial).or_else(|| {
        let p = project.as_ref()?;
        Some(
            p.correspondences
                .iter()
                .flat_map(|c| c.pairs.iter().map(|(a, b)| (a - b).norm()))
                .collect(),
        )
    });
    match (initial, listed(&report.distances_final)) {
        (Some(before), Some(after)) => figures.push(Figure::plot(
            "distances",
            "correspondence distances before and after (cf. Fig. 15)",
            Plot::Distances {
                before: &before,
                after: &after,
            },
        )?),
        _ => notes.push(
            "no distance histogram: report.json lacks `distances_final` (or the initial distances)"
                .into(),
        ),
    }
    let changes: Vec<LengthChange> = rows
        .iter()
        .map(|r| LengthChange {
            name: r.name.clone(),
            change_pct: r.length_change_pct,
        })
        .collect();
    figures.push(Figure::plot(
        "length-change",
        "length change per component against the ±ξ_th band (cf. Table 2)",
        Plot::LengthChanges {
            components: &changes,
            threshold_pct,
        },
    )?);

    // The pair layers go to viewer() as states of their own (so that they share the scene's
    // centre but are never thinned with the clouds), then join the before and after states.
    let layers = project
        .as_ref()
        .and_then(|p| pair_states(p, &before, &after))
        .map(|(given, carried, far)| {
            let longest = given
                .iter()
                .chain(&carried)
                .zip(far.iter().chain(&far))
                .filter(|(_, f)| !**f)
                .map(|((x, y), _)| (x - y).norm())
                .fold(0.0, f64::max);
            [
                pair_layer(&given, &far, longest),
                pair_layer(&carried, &far, longest),
            ]
        });
    let mut states = Vec::new();
    if !before.is_empty() {
        states.push(("before".to_string(), objects(&before, rows)));
    }
    if !after.is_empty() {
        states.push(("after".to_string(), objects(&after, rows)));
    }
    let clouds = states.len();
    if let Some(layers) = &layers {
        for layer in layers {
            let objects = layer
                .iter()
                .map(|(name, colour, v)| (name.clone(), *colour, &v[..], &[][..]))
                .collect();
            states.push(("pairs".to_string(), objects));
        }
    }
    let mut viewer = (!states.is_empty()).then(|| viewer(states));
    if let Some(v) = &mut viewer
        && clouds == 2
        && v.states.len() == 4
    {
        let layers = v.states.split_off(clouds);
        for (state, layer) in v.states.iter_mut().zip(layers) {
            state.objects.extend(layer.objects);
        }
    }

    Ok(ReportData {
        title: format!(
            "ffdkit assembly: {}",
            dir.file_name()
                .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into())
        ),
        kind: RunKind::Assembly,
        run_dir: dir.to_path_buf(),
        summary,
        parameters,
        figures,
        table: Some(table),
        timings: results::timings(&report.seconds),
        viewer,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(text: &str) -> Result<Vec<HistoryRow>> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("history.csv");
        std::fs::write(&path, text).unwrap();
        read_history(&path)
    }

    #[test]
    fn history_columns_are_found_by_name() {
        let rows = history(
            "overlaps,iteration,constraint_cost,mean_distance\n3,0,0.5,0.25\n\n1,7,0.125,0.0625\n",
        )
        .unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(
            rows[1],
            HistoryRow {
                iteration: 7,
                mean_distance: 0.0625,
                constraint_cost: 0.125,
                overlaps: 1
            }
        );
    }

    #[test]
    fn bad_history_names_the_column_or_line() {
        let e = history("iteration,mean_distance,overlaps\n0,1,2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no `constraint_cost` column"), "{e}");
        let e = history("iteration,mean_distance,constraint_cost,overlaps\n0,1,2,3\n1,x,2,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("history.csv:3:"), "{e}");
        assert!(history("").is_err());
    }

    #[test]
    fn pair_layer_classes_pairs_by_distance_and_sets_the_far_ones_apart() {
        let seg = |d: f64| (Vec3::zeros(), Vec3::new(d, 0.0, 0.0));
        let segments = [seg(0.1), seg(0.3), seg(0.35), seg(1.0), seg(5.0)];
        let far = [false, false, false, false, true];
        let layer = pair_layer(&segments, &far, 1.0);
        let summary: Vec<(&str, [u8; 3], usize)> = layer
            .iter()
            .map(|(n, c, v)| (n.as_str(), *c, v.len()))
            .collect();
        assert_eq!(
            summary,
            [
                ("pairs 0–0.2500 (1)", PAIR_CLASSES[0], 2),
                ("pairs 0.2500–0.5000 (2)", PAIR_CLASSES[1], 4),
                ("pairs 0.7500–1.000 (1)", PAIR_CLASSES[3], 2),
                ("pairs far from their clouds (1)", FAR_PAIR, 2),
            ]
        );
        assert_eq!(layer[1].2[3], Vec3::new(0.35, 0.0, 0.0));
    }
}
