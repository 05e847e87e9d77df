//! The report of an `ffdkit vdm` result: `NAME.json` beside the output mesh
//! `NAME.obj|.ply|.stl` and the silhouette pictures `NAME*.png` (`NAME.base-view1.png`, …).
//!
//! `NAME.json` is the typed [`RunRecord`] `ffdkit vdm` writes: the inputs as given and resolved,
//! the files written and the [`Metrics`]. `inputs` ([`RecordedInputs`]) holds every input
//! resolved, so the viewer's "base" state is the very mesh that was deformed; older records
//! without it fall back to `base` (a mesh path, as given or relative to the directory, or
//! `builtin:NAME[?res=N]` at the default resolution), and those without a map read as the
//! B-spline map. A record that does not parse is a one-line error naming the file. `view1`,
//! `view2` give renders along both views.

use std::path::{Path, PathBuf};

use super::render::{self, Item, Paint, Preset, RenderOptions, Shape, View, palette};
use anyhow::{Context, Result, bail};
use ffdkit_geom::primitives::Primitive;
use ffdkit_geom::{TriMesh, Vec3};
use ffdkit_vdm::Metrics;
use ffdkit_vdm::pipeline::{MapKind, Mode};
use serde::{Deserialize, Serialize};

use crate::input::MeshSource;

use super::{
    Figure, FigureBody, ReportData, RunKind, Section, fmt_num, png_bytes, read_record, render_png,
    viewer,
};

/// Mesh extensions a vdm result may have.
const MESH_EXTENSIONS: [&str; 3] = ["obj", "ply", "stl"];
/// The output mesh beside `dir/STEM.json`, if any.
fn mesh_of(dir: &Path, stem: &str) -> Option<PathBuf> {
    MESH_EXTENSIONS
        .iter()
        .map(|e| dir.join(format!("{stem}.{e}")))
        .find(|p| p.is_file())
}

/// The stem of the one vdm result in `dir` (a `STEM.json` beside a mesh `STEM.*`),
/// `None` when there is none.
///
/// # Errors
/// When `dir` cannot be listed, or holds several results (name them).
pub fn find_result(dir: &Path) -> Result<Option<String>> {
    let mut stems = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))? {
        let path = entry
            .with_context(|| format!("listing {}", dir.display()))?
            .path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
            continue;
        };
        if mesh_of(dir, stem).is_some() {
            stems.push(stem.to_string());
        }
    }
    stems.sort();
    match stems.len() {
        0 => Ok(None),
        1 => Ok(stems.pop()),
        _ => bail!(
            "{}: holds several vdm results ({}); give one NAME.json instead of the directory",
            dir.display(),
            stems.join(", ")
        ),
    }
}

/// The inputs of a vdm run as resolved, in `NAME.json` under `inputs`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedInputs {
    /// The mesh deformed (M1).
    pub base: MeshSource,
    /// The mesh whose silhouette the output takes on (M2).
    pub target: MeshSource,
    /// V1, unit vector.
    pub view1: [f64; 3],
    /// V2, unit vector.
    pub view2: [f64; 3],
    /// How vertices may move.
    pub mode: Mode,
    /// Free mode's planar map.
    pub map: MapKind,
    /// `--subdivide N`, if given.
    pub subdivide: Option<usize>,
    /// Whether oblique views were accepted.
    pub allow_oblique: bool,
}

/// What `NAME.json` of an `ffdkit vdm` run holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// `--base` as given.
    pub base: String,
    /// `--target` as given.
    pub target: String,
    /// Every input as resolved (absent from records written before they were recorded).
    pub inputs: Option<RecordedInputs>,
    /// The output mesh's file name.
    pub output: String,
    /// The silhouette pictures' file names: base from V1, target from V2, output from V1 and V2.
    pub images: [String; 4],
    /// What was measured.
    pub metrics: Metrics,
}

impl RunRecord {
    /// Reads `path`.
    ///
    /// # Errors
    /// When it cannot be read or does not parse as a record (one line naming the file).
    pub fn read(path: &Path) -> Result<RunRecord> {
        read_record(path, "a vdm run record", "ffdkit vdm")
    }
}

/// How a source reads in the report: the file, or the shape and its resolution.
fn describe(source: &MeshSource) -> String {
    match source {
        MeshSource::File { path } => path.display().to_string(),
        MeshSource::Builtin { shape, resolution } => {
            format!("built-in {shape} at resolution {resolution}")
        }
    }
}

/// The base mesh: the recorded source when the record has `inputs`, else the one named by
/// `record.base`, a built-in at the default resolution without `?res=N`, or a mesh file as
/// given or relative to `dir`.
fn base_mesh(dir: &Path, record: &RunRecord) -> Result<TriMesh> {
    if let Some(inputs) = &record.inputs {
        return inputs.base.load();
    }
    let name = &record.base;
    if name.starts_with("builtin:") {
        return MeshSource::parse(name, Primitive::DEFAULT_RESOLUTION).and_then(|s| s.load());
    }
    let given = PathBuf::from(name);
    let path = if given.is_file() {
        given
    } else {
        dir.join(name)
    };
    Ok(ffdkit_geom::io::read_mesh(&path)?)
}

/// Reads the vdm result `dir/STEM.json`.
pub fn collect(dir: &Path, stem: &str) -> Result<ReportData> {
    let record_path = dir.join(format!("{stem}.json"));
    let record = RunRecord::read(&record_path)?;
    let inputs = record.inputs.as_ref();
    let metrics = &record.metrics;
    let mesh_path = mesh_of(dir, stem).context("the result's mesh vanished")?;
    let output = ffdkit_geom::io::read_mesh(&mesh_path)?;
    let mut notes = Vec::new();

    let mut parameters = Vec::new();
    parameters.extend([
        ("base".to_string(), record.base.clone()),
        ("target".to_string(), record.target.clone()),
        ("output".to_string(), record.output.clone()),
    ]);
    if let Some(i) = inputs {
        let view = |v: &[f64; 3]| format!("({:.3}, {:.3}, {:.3})", v[0], v[1], v[2]);
        parameters.extend([
            ("base (M1), as read".to_string(), describe(&i.base)),
            ("target (M2), as read".to_string(), describe(&i.target)),
            ("V1 (shows the target)".to_string(), view(&i.view1)),
            ("V2 (keeps the base)".to_string(), view(&i.view2)),
        ]);
    }
    parameters.extend(setting_rows(metrics));
    let summary = outcome_sections(metrics);
    let mut figures = Vec::new();
    // The pictures the record lists, in its order (inputs first), else every STEM*.png.
    let listed: Vec<PathBuf> = record
        .images
        .iter()
        .map(|n| dir.join(n))
        .filter(|p| p.is_file())
        .collect();
    let pngs = match listed {
        l if !l.is_empty() => l,
        _ => {
            let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
                .with_context(|| format!("listing {}", dir.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension().and_then(|e| e.to_str()) == Some("png")
                        && p.file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| n.starts_with(stem))
                })
                .collect();
            found.sort();
            found
        }
    };
    for p in &pngs {
        let bytes = std::fs::read(p).with_context(|| format!("reading {}", p.display()))?;
        let name = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        let label = name
            .strip_prefix(stem)
            .unwrap_or(name)
            .trim_matches(|c| c == '_' || c == '-' || c == '.');
        figures.push(Figure {
            name: format!("silhouette-{label}"),
            caption: format!("silhouette {}", label.replace(['_', '-'], " ")),
            body: FigureBody::Png(bytes),
        });
    }
    if pngs.is_empty() {
        notes.push(format!(
            "no silhouette pictures {stem}*.png beside the result"
        ));
    }
    let item = [Item {
        shape: Shape::Mesh(&output),
        paint: Paint::Solid(palette(0)),
    }];
    figures.push(Figure {
        name: "output-three-quarter".into(),
        caption: "output, three-quarter view".into(),
        body: FigureBody::Png(render_png(&item, Preset::ThreeQuarter)?),
    });
    for (key, d) in [("view1", metrics.view1), ("view2", metrics.view2)] {
        let d = Vec3::from(d);
        let view = View::along(d, Vec3::z())?;
        let opts = RenderOptions {
            width: 480,
            height: 480,
            ..RenderOptions::default()
        };
        let img = render::render(&item, &view, &opts)?;
        figures.push(Figure {
            name: format!("output-{key}"),
            caption: format!(
                "output seen along {key} ({:.3}, {:.3}, {:.3})",
                d.x, d.y, d.z
            ),
            body: FigureBody::Png(png_bytes(&img)?),
        });
    }

    let base = match base_mesh(dir, &record) {
        Ok(m) => Some(m),
        Err(e) => {
            notes.push(format!("base mesh not shown: {e:#}"));
            None
        }
    };
    let mut states = Vec::new();
    if let Some(b) = &base {
        states.push((
            "base".to_string(),
            vec![(
                "base".to_string(),
                palette(1),
                &b.vertices[..],
                &b.triangles[..],
            )],
        ));
    }
    states.push((
        "output".to_string(),
        vec![(
            "output".to_string(),
            palette(0),
            &output.vertices[..],
            &output.triangles[..],
        )],
    ));

    Ok(ReportData {
        title: format!("ffdkit view-dependent model: {stem}"),
        kind: RunKind::Vdm,
        run_dir: dir.to_path_buf(),
        summary,
        parameters,
        figures,
        table: None,
        timings: timings(&metrics.seconds),
        viewer: Some(viewer(states)),
        notes,
    })
}

/// Seconds per stage, for the timings table.
fn timings(s: &ffdkit_vdm::metrics::Seconds) -> Vec<(String, f64)> {
    [
        ("subdivide", s.subdivide),
        ("silhouettes", s.silhouettes),
        ("matching", s.matching),
        ("fair map", s.fair_map),
        ("deform", s.deform),
        ("metrics", s.metrics),
        ("total", s.total),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// The run's settings, labelled.
fn setting_rows(m: &Metrics) -> Vec<(String, String)> {
    let mut rows = vec![
        ("mode".to_string(), m.mode.to_string()),
        (
            "raster resolution (pixels per side)".to_string(),
            m.resolution.to_string(),
        ),
    ];
    if m.mode == Mode::Free {
        rows.push(("planar map".to_string(), m.map.to_string()));
        if m.map == MapKind::Bspline {
            rows.push((
                "fair-map grid (control points per side)".to_string(),
                m.grid.to_string(),
            ));
            rows.push((
                "constraint samples asked for".to_string(),
                m.samples.to_string(),
            ));
        }
    }
    rows
}

/// The outcome, grouped and labelled with what is good (the record's numbers, formatted).
fn outcome_sections(m: &Metrics) -> Vec<Section> {
    let n = |v: f64| fmt_num(v);
    let yes = |b: bool| if b { "yes" } else { "no" }.to_string();
    let fidelity = Section {
        title: "fidelity (exact polygon evaluation)".into(),
        rows: vec![
            (
                "IoU from V1 against the target's silhouette (1: exact)".into(),
                format!("{:.4}", m.iou_view1),
            ),
            (
                "IoU from V2 against the base's silhouette (1: kept)".into(),
                format!("{:.4}", m.iou_view2),
            ),
            (
                "Hausdorff from V1, of the target's box diagonal (0: exact)".into(),
                n(m.hausdorff_view1),
            ),
            (
                "Hausdorff from V2, of the base's box diagonal (0: kept)".into(),
                n(m.hausdorff_view2),
            ),
        ],
    };
    let mut map_rows = vec![
        (
            "folds (no: the map is shown injective)".into(),
            yes(m.folds),
        ),
        (
            "smallest Jacobian determinant where the mesh is (> 0: no fold)".into(),
            n(m.min_jacobian_det),
        ),
        (
            "largest constraint residual (normalised units; 0: on the target)".into(),
            n(m.max_constraint_residual),
        ),
        ("solver".into(), m.solver.clone()),
    ];
    if m.mode == Mode::Free && m.map == MapKind::Bspline {
        map_rows.push((
            "constraint samples kept / asked for".into(),
            format!("{} / {}", m.samples_used, m.samples),
        ));
    }
    let faces = |i: usize, o: usize| format!("{i} → {o}");
    let base_faces = match (
        m.input.self_intersecting_base_faces,
        m.output.self_intersecting_base_faces,
    ) {
        (Some(i), Some(o)) => format!(" (pieces of {} → {} of the base's faces)", i, o),
        _ => String::new(),
    };
    let printability = Section {
        title: "printability, base → output".into(),
        rows: vec![
            (
                "self-intersecting faces (no more than the base's is good)".into(),
                faces(
                    m.input.self_intersecting_faces,
                    m.output.self_intersecting_faces,
                ) + &base_faces,
            ),
            (
                "watertight".into(),
                format!("{} → {}", yes(m.input.watertight), yes(m.output.watertight)),
            ),
            (
                "manifold".into(),
                format!("{} → {}", yes(m.input.manifold), yes(m.output.manifold)),
            ),
            (
                "enclosed volume, output over base".into(),
                n(m.volume_ratio),
            ),
        ],
    };
    let silhouettes = Section {
        title: "silhouettes".into(),
        rows: vec![
            (
                "base from V1: parts, holes".into(),
                format!("{}, {}", m.base_components, m.base_holes),
            ),
            (
                "target from V2: parts, holes".into(),
                format!("{}, {}", m.target_components, m.target_holes),
            ),
            (
                "output: vertices, triangles".into(),
                format!("{}, {}", m.vertices, m.triangles),
            ),
        ],
    };
    vec![
        fidelity,
        Section {
            title: "planar map".into(),
            rows: map_rows,
        },
        printability,
        silhouettes,
    ]
}
