//! `report.html`: one self-contained page per run (assembly or view-dependent model).
//!
//! A run directory is read into a typed [`ReportData`] ([`assemble::collect`] or
//! [`vdm::collect`], chosen by [`collect`] from the files present), which [`html::page`] turns
//! into HTML with every image embedded as a data URI, the plots inline as SVG, and the 3D viewer
//! ([`html`], `viewer.js`) fed from base64 `Float32Array`s in the page. Nothing is fetched: the
//! page works opened from disk without a network. `ffdkit assemble` calls [`write()`] on its
//! output directory and `ffdkit vdm` on its `OUT.json`, unless given `--no-report`.
//!
//! The pictures: [`render`] draws meshes and clouds through geom's depth buffer, with the
//! cameras in [`camera`], the palette and colour map in [`colour`] and the lighting in
//! [`shade`]; [`plot`] draws the charts (SVG and PNG).

pub mod assemble;
pub mod camera;
pub mod colour;
pub mod html;
pub mod plot;
pub mod render;
pub mod results;
pub mod shade;
pub mod sweep;
pub mod vdm;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use base64::Engine;
use ffdkit_geom::Vec3;
use ffdkit_geom::image::Image;
use render::{Item, Preset, RenderOptions, View};

use crate::report::plot::Plot;

/// What kind of run a directory holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunKind {
    /// `ffdkit assemble`: `report.json`, `history.csv`, `components/*.ply`.
    Assembly,
    /// `ffdkit vdm`: a metrics JSON beside its output mesh and silhouette PNGs.
    Vdm,
}

/// Everything a report page shows, in the order it shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportData {
    /// Page title.
    pub title: String,
    /// The run's kind.
    pub kind: RunKind,
    /// The run directory, as given.
    pub run_dir: PathBuf,
    /// Headline results, in titled groups.
    pub summary: Vec<Section>,
    /// Parameters in force (`name`, formatted value).
    pub parameters: Vec<(String, String)>,
    /// Pictures and plots.
    pub figures: Vec<Figure>,
    /// The per-component table (assembly runs: the paper's Table 2).
    pub table: Option<Table>,
    /// Wall-clock seconds per stage.
    pub timings: Vec<(String, f64)>,
    /// The interactive before/after viewer's data.
    pub viewer: Option<Viewer>,
    /// Things the report could not show, and why.
    pub notes: Vec<String>,
}

/// A titled group of result rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Group title ("fit", "lengths", …); empty for an untitled group.
    pub title: String,
    /// `(label, formatted value)` rows; the label says what is measured and what is good.
    pub rows: Vec<(String, String)>,
}

/// One picture or plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem under `RUN_DIR/figures/` (letters, digits, `-`, `_`).
    pub name: String,
    /// Caption under the figure.
    pub caption: String,
    /// The picture.
    pub body: FigureBody,
}

/// A figure's content.
#[derive(Debug, Clone, PartialEq)]
pub enum FigureBody {
    /// A picture: PNG file bytes (embedded as a data URI, saved as `NAME.png`).
    Png(Vec<u8>),
    /// A plot: an SVG document (inlined, saved as `NAME.svg`) and the same plot as PNG bytes
    /// (saved as `NAME.png`).
    Plot {
        /// The SVG document.
        svg: String,
        /// The PNG file bytes.
        png: Vec<u8>,
    },
}

impl Figure {
    /// A figure from a plot, drawn as SVG and PNG.
    pub fn plot(name: &str, caption: &str, plot: Plot) -> Result<Figure> {
        Ok(Figure {
            name: name.into(),
            caption: caption.into(),
            body: FigureBody::Plot {
                svg: plot.svg()?,
                png: png_bytes(&plot.png()?)?,
            },
        })
    }
}

/// A table of text cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Caption above the table.
    pub caption: String,
    /// Column headings.
    pub header: Vec<String>,
    /// Rows of cells, each as long as `header`.
    pub rows: Vec<Vec<String>>,
    /// Per row: highlight it (e.g. a length change outside the band).
    pub flagged: Vec<bool>,
}

/// The 3D viewer's data: named states (e.g. "before", "after") the page toggles between.
#[derive(Debug, Clone, PartialEq)]
pub struct Viewer {
    /// The states, first shown first.
    pub states: Vec<ViewerState>,
}

/// One state of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerState {
    /// Button label.
    pub name: String,
    /// The objects drawn.
    pub objects: Vec<ViewerObject>,
}

/// One object: points (no triangles) or a triangle mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerObject {
    /// Object name.
    pub name: String,
    /// RGB colour.
    pub colour: [u8; 3],
    /// `3 n` coordinates relative to the viewer's common centre.
    pub positions: Vec<f32>,
    /// `3 m` vertex indices; empty for a point cloud.
    pub triangles: Vec<u32>,
}

/// Points the viewer shows at most, over all objects of one state.
pub const VIEWER_POINT_BUDGET: usize = 150_000;
/// Triangles the viewer shows at most, over all objects of one state (beyond it a mesh is shown
/// by its vertices).
pub const VIEWER_TRIANGLE_BUDGET: usize = 400_000;
/// Size of the still renders.
const RENDER_SIZE: (usize, usize) = (720, 480);

/// Reads the run at `path`: a directory holding an assembly (`report.json`)
/// or one vdm result (a JSON beside a mesh), or a vdm result's `NAME.json` itself.
pub fn collect(path: &Path) -> Result<ReportData> {
    if let Some((dir, stem)) = vdm_file(path) {
        return vdm::collect(&dir, &stem);
    }
    if !path.is_dir() {
        bail!(
            "{}: not a directory; give a run directory written by assemble or vdm, or a vdm result's NAME.json",
            path.display()
        );
    }
    if assemble::is_assembly(path) {
        assemble::collect(path)
    } else if let Some(stem) = vdm::find_result(path)? {
        vdm::collect(path, &stem)
    } else {
        bail!(
            "{}: neither an assembly run (report.json) nor a vdm run (NAME.json beside NAME.obj/.ply/.stl)",
            path.display()
        )
    }
}

/// `(directory, stem)` when `path` is a `.json` file.
fn vdm_file(path: &Path) -> Option<(PathBuf, String)> {
    if !path.is_file() || path.extension()? != "json" {
        return None;
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Some((dir, path.file_stem()?.to_str()?.to_string()))
}

/// Writes the report of the run at `path` ([`collect`]) and returns the page's path. For a
/// directory: `DIR/report.html` and every figure as `DIR/figures/NAME.png` (plots also as
/// `NAME.svg`). For a vdm result `DIR/STEM.json`: `DIR/STEM.report.html` and
/// `DIR/STEM.figures/`, so several results can share a directory. Each file is written
/// atomically.
pub fn write(path: &Path) -> Result<PathBuf> {
    let data = collect(path)?;
    let (page, figures) = match vdm_file(path) {
        Some((dir, stem)) => (
            dir.join(format!("{stem}.report.html")),
            dir.join(format!("{stem}.figures")),
        ),
        None => (path.join("report.html"), path.join("figures")),
    };
    std::fs::create_dir_all(&figures).with_context(|| format!("creating {}", figures.display()))?;
    let save = |path: PathBuf, bytes: &[u8]| {
        ffdkit_geom::io::atomic::write_atomic(&path, |w| w.write_all(bytes))
            .with_context(|| format!("writing {}", path.display()))
    };
    for f in &data.figures {
        match &f.body {
            FigureBody::Png(png) => save(figures.join(format!("{}.png", f.name)), png)?,
            FigureBody::Plot { svg, png } => {
                save(figures.join(format!("{}.svg", f.name)), svg.as_bytes())?;
                save(figures.join(format!("{}.png", f.name)), png)?;
            }
        }
    }
    save(page.clone(), html::page(&data).as_bytes())?;
    Ok(page)
}

/// PNG bytes of an image.
fn png_bytes(img: &Image) -> Result<Vec<u8>> {
    img.encode_png().context("encoding a PNG")
}

/// A still render of `items` from `preset`, as PNG bytes.
fn render_png(items: &[Item], preset: Preset) -> Result<Vec<u8>> {
    let opts = RenderOptions {
        width: RENDER_SIZE.0,
        height: RENDER_SIZE.1,
        splat_radius: 1.0,
        ..RenderOptions::default()
    };
    let img = render::render(items, &View::preset(preset), &opts)?;
    png_bytes(&img)
}

/// Base64 (standard alphabet, padded) of `bytes`.
fn base64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Every `step`-th point with `step = ⌈n / budget⌉`: a deterministic, spatially unbiased thinning
/// for scans stored in scan order.
fn decimate(points: &[Vec3], budget: usize) -> impl Iterator<Item = &Vec3> {
    let step = points.len().div_ceil(budget.max(1)).max(1);
    points.iter().step_by(step)
}

/// One object handed to [`viewer`]: name, colour, vertices, triangles (empty for points).
type SceneObject<'a> = (String, [u8; 3], &'a [Vec3], &'a [[u32; 3]]);

/// Builds viewer objects: `(name, colour, vertices, triangles)` per object, centred on the
/// bounding-box centre of everything in every state so toggling states keeps the camera. Point
/// clouds (and meshes past the triangle budget) are thinned to [`VIEWER_POINT_BUDGET`] per state.
fn viewer(states: Vec<(String, Vec<SceneObject>)>) -> Viewer {
    let all = states
        .iter()
        .flat_map(|(_, objs)| objs.iter().flat_map(|o| o.2.iter()));
    let (lo, hi) = all.fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let centre = if lo.x <= hi.x {
        0.5 * (lo + hi)
    } else {
        Vec3::zeros()
    };
    let flat = |p: &Vec3| [0, 1, 2].map(|k| (p[k] - centre[k]) as f32);
    let states = states
        .into_iter()
        .map(|(name, objs)| {
            let tris: usize = objs.iter().map(|o| o.3.len()).sum();
            let points: usize = objs
                .iter()
                .filter(|o| o.3.is_empty() || tris > VIEWER_TRIANGLE_BUDGET)
                .map(|o| o.2.len())
                .sum();
            let objects = objs
                .into_iter()
                .map(|(name, colour, verts, triangles)| {
                    if !triangles.is_empty() && tris <= VIEWER_TRIANGLE_BUDGET {
                        ViewerObject {
                            name,
                            colour,
                            positions: verts.iter().flat_map(flat).collect(),
                            triangles: triangles.as_flattened().to_vec(),
                        }
                    } else {
                        // Each object keeps its share of the budget.
                        let share = VIEWER_POINT_BUDGET * verts.len() / points.max(1);
                        ViewerObject {
                            name,
                            colour,
                            positions: decimate(verts, share).flat_map(flat).collect(),
                            triangles: Vec::new(),
                        }
                    }
                })
                .collect();
            ViewerState { name, objects }
        })
        .collect();
    Viewer { states }
}

/// `value` with 4 significant digits (plain notation between 1e-3 and 1e6).
fn fmt_num(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let a = value.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{value:.decimals$}")
    } else {
        format!("{value:.3e}")
    }
}

/// A JSON value as report text: numbers by [`fmt_num`], strings bare, the rest compact JSON.
fn fmt_json(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.to_string(),
            (None, Some(x)) => fmt_num(x),
            (None, None) => n.to_string(),
        },
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// `(key, text)` rows of a JSON object, nested objects flattened as `outer.inner`.
fn flatten_json(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match v {
        serde_json::Value::Object(map) => {
            for (k, x) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_json(&key, x, out);
            }
        }
        other => out.push((prefix.to_string(), fmt_json(other))),
    }
}

/// Reads the run record `path` as `T`: `what` it should be and the command that `rerun`s it
/// name the problem in the one-line error.
fn read_record<T: serde::de::DeserializeOwned>(path: &Path, what: &str, rerun: &str) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: not {what} of this ffdkit ({e}); re-run `{rerun}`",
            path.display()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_formatted_to_four_significant_digits() {
        assert_eq!(fmt_num(0.123456), "0.1235");
        assert_eq!(fmt_num(12.3456), "12.35");
        assert_eq!(fmt_num(1234.5), "1234");
        assert_eq!(fmt_num(1.5e-5), "1.500e-5");
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_json(&serde_json::json!(42)), "42");
    }

    #[test]
    fn viewer_thins_clouds_to_the_budget_and_centres_them() {
        let big: Vec<Vec3> = (0..2 * VIEWER_POINT_BUDGET + 1)
            .map(|i| Vec3::new(i as f64, 10.0, -4.0))
            .collect();
        let v = viewer(vec![(
            "after".into(),
            vec![("a".into(), [1, 2, 3], &big[..], &[][..])],
        )]);
        let pos = &v.states[0].objects[0].positions;
        assert!(pos.len() / 3 <= VIEWER_POINT_BUDGET, "{}", pos.len() / 3);
        assert!(pos.len() / 3 >= VIEWER_POINT_BUDGET / 2);
        // Centred: x from −n/2, y and z zero.
        assert_eq!(pos[0], -(VIEWER_POINT_BUDGET as f32));
        assert_eq!((pos[1], pos[2]), (0.0, 0.0));
    }

    #[test]
    fn collect_refuses_what_is_not_a_run() {
        let dir = tempfile::tempdir().unwrap();
        let err = collect(dir.path()).unwrap_err().to_string();
        assert!(err.contains("neither an assembly run"), "{err}");
        assert!(collect(&dir.path().join("missing")).is_err());
        std::fs::write(dir.path().join("report.json"), "{ not json").unwrap();
        let err = format!("{:#}", collect(dir.path()).unwrap_err());
        assert!(
            err.contains("report.json: not an assembly report of this ffdkit"),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
