//! `ffdkit vdm --base M1 --view1 +z --target M2 --view2 +x --out OUT.obj`: a view-dependent
//! model [VDM 2007] — M1 deformed so that from V1 it shows M2's silhouette seen from V2, while
//! from V2 it still shows its own.
//!
//! Writes `OUT` (OBJ, PLY or STL by extension), `OUT.json` (parameters and metrics), and PNG
//! silhouettes `OUT.base-view1.png`, `OUT.target-view2.png`, `OUT.output-view1.png`,
//! `OUT.output-view2.png` beside it, and with `--gltf` `OUT.glb` (the output mesh as binary
//! glTF). Everything is computed before anything is written, and the files are written as a set
//! ([`FileSet`]): a failure or a signal leaves no new file and every earlier one as it was. Last, unless `--no-report`, `OUT.report.html` for `OUT.json`
//! ([`crate::report::write`]); a report failure is an error that leaves the model's files in place.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use ffdkit_geom::image::Image;
use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_geom::io::gltf::write_glb_mesh;
use ffdkit_geom::io::{self, Encoding, Format, Geometry};
use ffdkit_geom::primitives::Primitive;
use ffdkit_rsffd::ranges::{MAX_TRIANGLES, check_subdivision};
use ffdkit_vdm::certificate::Printability;
use ffdkit_vdm::pipeline::{MIN_SAMPLES, MapKind};
use ffdkit_vdm::{Metrics, Mode, VdmOptions, build, parse_view};

use crate::input::MeshSource;
use crate::paths::refuse_input_as_output;
use crate::report::vdm::{RecordedInputs, RunRecord};
use crate::run_folder::FileSet;

/// Arguments of `ffdkit vdm`.
#[derive(clap::Args)]
pub struct Args {
    /// The mesh to deform (M1): a PLY/OBJ/STL file or `builtin:NAME[?res=N]` (sphere, cube,
    /// cylinder, cone, torus, tri-prism).
    #[arg(long)]
    pub base: String,
    /// The view the output shows the target's silhouette from: +x -x +y -y +z -z or a,b,c.
    #[arg(long, default_value = "+z", allow_hyphen_values = true)]
    pub view1: String,
    /// The mesh whose silhouette the output takes on (M2), a file or `builtin:NAME[?res=N]`.
    #[arg(long)]
    pub target: String,
    /// The view the target is seen from, and from which the output keeps M1's own silhouette.
    #[arg(long, default_value = "+x", allow_hyphen_values = true)]
    pub view2: String,
    /// Output mesh (.obj, .ply or .stl); OUT.json and the PNGs go beside it.
    #[arg(long)]
    pub out: PathBuf,
    /// Silhouette raster resolution, pixels per side, in [64, 16384].
    #[arg(long, default_value_t = 1024, value_parser = |s: &str| ffdkit_rsffd::ranges::RESOLUTION.parse(s))]
    pub resolution: usize,
    /// Fair-map control grid (`--map bspline`), control points per side, in [4, 48].
    #[arg(long, default_value_t = 16, value_parser = |s: &str| ffdkit_rsffd::ranges::GRID.parse(s))]
    pub grid: usize,
    /// Constraint samples along the outlines, in [8, 2304] (and at most the grid squared).
    #[arg(long, default_value_t = 200, value_parser = |s: &str| ffdkit_rsffd::ranges::SAMPLES.parse(s))]
    pub samples: usize,
    /// `free`: the paper's fair planar map; `axis`: vertices move only along V2, so the view
    /// from V2 stays exactly as it was.
    #[arg(long, default_value = "free")]
    pub mode: Mode,
    /// Free mode's planar map: `cdt`, a triangulation of the base's silhouette carried onto the
    /// target's outline and untangled to be fold-free; `bspline`, the paper's fair B-spline map.
    #[arg(long, default_value = "cdt")]
    pub map: MapKind,
    /// Triangle budget (at most 1 000 000) of the cut along the cdt map's kinks or the axis map's
    /// cells, which makes the output the exact image of the base (0: 1 000 000, and through the
    /// disc the cut kept only where no more of the base's faces intersect than uncut), or of the
    /// bspline map's refinement that splits edges whose image is off the map's by more than half a
    /// pixel (0: none).
    #[arg(long, default_value_t = 0, value_parser = |s: &str| MAX_TRIANGLES.parse(s))]
    pub max_triangles: usize,
    /// Split edges longer than 1/N of the base's bounding-box diagonal before deforming; N in
    /// [1, 1000], and refused when the split base could exceed 1 000 000 triangles (4^rounds ×
    /// the base's triangles, each round halving the longest edge).
    #[arg(long, value_name = "N", value_parser = |s: &str| ffdkit_rsffd::ranges::SUBDIVIDE.parse(s))]
    pub subdivide: Option<usize>,
    /// Accept views that are not orthogonal (sheared to orthogonal ones and back).
    #[arg(long)]
    pub allow_oblique: bool,
    /// Resolution of built-in shapes without `?res=N`, in [3, 1024] (as is N).
    #[arg(long, default_value_t = Primitive::DEFAULT_RESOLUTION, value_parser = |s: &str| ffdkit_rsffd::ranges::BUILTIN_RESOLUTION.parse(s))]
    pub builtin_resolution: usize,
    /// Do not write `OUT.report.html`.
    #[arg(long)]
    pub no_report: bool,
    /// Also write the output mesh as binary glTF, `OUT.glb`.
    #[arg(long)]
    pub gltf: bool,
}

/// The files one model was written to, and its metrics.
pub(crate) struct Written {
    /// `OUT.json`.
    pub json: PathBuf,
    /// The four silhouette PNGs, in the order of `RunRecord::images`.
    pub pngs: [PathBuf; 4],
    /// `OUT.glb` when `--gltf` asked for it.
    pub glb: Option<PathBuf>,
    /// What was measured.
    pub metrics: Metrics,
    /// The `warning:` line when the output adds self-intersections (naming the option that
    /// avoids them, if one of those tried does).
    pub warning: Option<String>,
}

/// Builds the model and writes its files, then prints what it wrote.
pub fn run(args: Args) -> anyhow::Result<()> {
    let written = build_and_write(&args)?;
    let m = &written.metrics;
    println!(
        "{}: {} vertices, {} triangles ({} mode, {:.2} s)",
        args.out.display(),
        m.vertices,
        m.triangles,
        m.mode,
        m.seconds.total
    );
    println!(
        "IoU from V1 vs target {:.4}, from V2 vs original {:.4}; Hausdorff {:.4} / {:.4} of the diagonal; min det {:.3}{}",
        m.iou_view1,
        m.iou_view2,
        m.hausdorff_view1,
        m.hausdorff_view2,
        m.min_jacobian_det,
        if m.folds {
            " (not shown fold-free)"
        } else {
            ""
        }
    );
    if let Some(w) = &written.warning {
        eprintln!("{w}");
    }
    println!("{}", written.json.display());
    for p in written.pngs.iter().chain(&written.glb) {
        println!("{}", p.display());
    }
    if !args.no_report {
        let page = crate::report::write(&written.json).with_context(|| {
            format!(
                "the model's files are in place ({} and beside it), but its report could not be \
                 written (retry with `ffdkit report {}`)",
                args.out.display(),
                written.json.display()
            )
        })?;
        println!("{}", page.display());
    }
    Ok(())
}

/// Builds the model `args` describe and writes its files as a set (module documentation),
/// printing nothing.
pub(crate) fn build_and_write(args: &Args) -> anyhow::Result<Written> {
    let format = Format::from_path(&args.out)?;
    if !format.holds_triangles() {
        bail!(
            "{}: {} stores points only; write the model as .obj, .ply or .stl",
            args.out.display(),
            format.name()
        );
    }
    let base_source = MeshSource::parse(&args.base, args.builtin_resolution)?;
    let target_source = MeshSource::parse(&args.target, args.builtin_resolution)?;
    let inputs: Vec<&Path> = [&base_source, &target_source]
        .into_iter()
        .filter_map(MeshSource::path)
        .collect();
    refuse_input_as_output(&args.out, &inputs, "--out")?;
    let view1 = parse_view(&args.view1, "view1")?;
    let view2 = parse_view(&args.view2, "view2")?;
    let opts = VdmOptions {
        resolution: args.resolution,
        grid: args.grid,
        samples: args.samples,
        mode: args.mode,
        map: args.map,
        max_triangles: args.max_triangles,
        subdivide: args.subdivide,
        allow_oblique: args.allow_oblique,
        ..VdmOptions::default()
    };
    opts.validate()?;
    let base = base_source.load()?;
    let target = target_source.load()?;
    let recorded = RecordedInputs {
        base: base_source,
        target: target_source,
        view1: view1.into(),
        view2: view2.into(),
        mode: args.mode,
        map: args.map,
        subdivide: args.subdivide,
        allow_oblique: args.allow_oblique,
    };
    if let (Some(n), Some((lo, hi))) = (args.subdivide, base.bounds()) {
        let longest = (0..base.triangles.len())
            .flat_map(|t| {
                let c = base.corners(t);
                [
                    (c[0] - c[1]).norm(),
                    (c[1] - c[2]).norm(),
                    (c[2] - c[0]).norm(),
                ]
            })
            .fold(0.0, f64::max);
        check_subdivision(n, base.triangles.len(), longest, (hi - lo).norm())
            .with_context(|| format!("{}: cannot subdivide", args.base))?;
    }
    let result = build(&base, &target, view1, view2, &opts)?;
    for w in &result.warnings {
        eprintln!("{w}");
    }
    let warning = added_intersections(&result.metrics).then(|| {
        let (before, count) = intersecting(&result.metrics.input, &result.metrics.output);
        let tried = alternatives(&opts);
        let avoids = tried.iter().find(|(_, alt)| {
            build(&base, &target, view1, view2, alt)
                .is_ok_and(|r| !added_intersections(&r.metrics))
        });
        let head = format!(
            "warning: {}: {count} faces intersect others ({before} in the base)",
            args.out.display()
        );
        match avoids {
            Some((flag, _)) => format!("{head}; rerun with {flag}, which adds none"),
            None => format!(
                "{head}; none of the options tried ({}) avoids them; choose a base closer in shape to the target",
                tried
                    .iter()
                    .map(|(f, _)| f.as_str())
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
        }
    });

    let json_path = args.out.with_extension("json");
    let glb_path = args.gltf.then(|| args.out.with_extension("glb"));
    let names = ["base-view1", "target-view2", "output-view1", "output-view2"];
    let png_paths = names.map(|n| args.out.with_extension(format!("{n}.png")));
    let im = &result.images;
    let pngs = [
        &im.base_view1,
        &im.target_view2,
        &im.output_view1,
        &im.output_view2,
    ]
    .map(|m| Image::from_mask(m, 0, 255).encode_png());
    let record = RunRecord {
        base: args.base.clone(),
        target: args.target.clone(),
        inputs: Some(recorded),
        output: file_name(&args.out),
        images: png_paths.clone().map(|p| file_name(&p)),
        metrics: result.metrics.clone(),
    };
    let json = serde_json::to_string_pretty(&record)? + "\n";

    let mut targets = vec![args.out.as_path(), json_path.as_path()];
    targets.extend(png_paths.iter().map(PathBuf::as_path));
    targets.extend(glb_path.as_deref());
    let set = FileSet::create(&targets)?;
    let geometry = Geometry::from_mesh(result.mesh.clone());
    io::write(
        &set.path(&args.out),
        &geometry.cloud,
        &geometry.triangles,
        Encoding::Binary,
    )?;
    write_atomic(&set.path(&json_path), |w| w.write_all(json.as_bytes()))?;
    for (path, png) in png_paths.iter().zip(pngs) {
        let bytes = png.with_context(|| format!("{}: encoding PNG", path.display()))?;
        write_atomic(&set.path(path), |w| w.write_all(&bytes))?;
    }
    if let Some(path) = &glb_path {
        write_glb_mesh(&set.path(path), &result.mesh)?;
    }
    set.commit()?;
    Ok(Written {
        json: json_path,
        pngs: png_paths,
        glb: glb_path,
        metrics: result.metrics,
        warning,
    })
}

/// Self-intersecting faces of the base and the output, `(input, output)`: counted as the base's
/// faces where the mesh was cut (a face counts when one of its pieces intersects another), so that
/// pieces of a face that intersected already are not new ones (the dragon onto the jeep: 31 649
/// → 32 939 pieces, 908 → 908 faces); else as triangles.
fn intersecting(input: &Printability, output: &Printability) -> (usize, usize) {
    match (
        input.self_intersecting_base_faces,
        output.self_intersecting_base_faces,
    ) {
        (Some(i), Some(o)) => (i, o),
        _ => (
            input.self_intersecting_faces,
            output.self_intersecting_faces,
        ),
    }
}

/// Whether the output has more self-intersecting faces than the base ([`intersecting`]).
fn added_intersections(m: &Metrics) -> bool {
    let (before, after) = intersecting(&m.input, &m.output);
    after > before
}

/// The option changes tried when the output adds self-intersections, with the flag that names
/// each: the other mode, and in free mode the other map (with the fair map, also a quarter of the
/// constraint samples: a smoother map).
fn alternatives(opts: &VdmOptions) -> Vec<(String, VdmOptions)> {
    let with = |f: &dyn Fn(&mut VdmOptions)| {
        let mut o = opts.clone();
        f(&mut o);
        o
    };
    let other_mode = match opts.mode {
        Mode::Free => ("--mode axis".to_string(), with(&|o| o.mode = Mode::Axis)),
        Mode::Axis => ("--mode free".to_string(), with(&|o| o.mode = Mode::Free)),
    };
    match (opts.mode, opts.map) {
        (Mode::Free, MapKind::Cdt) => vec![
            other_mode,
            (
                "--map bspline".to_string(),
                with(&|o| o.map = MapKind::Bspline),
            ),
        ],
        (Mode::Free, MapKind::Bspline) => {
            let fewer = (opts.samples / 4).max(MIN_SAMPLES);
            vec![
                other_mode,
                ("--map cdt".to_string(), with(&|o| o.map = MapKind::Cdt)),
                (format!("--samples {fewer}"), with(&|o| o.samples = fewer)),
            ]
        }
        (Mode::Axis, _) => vec![other_mode],
    }
}

/// The last component of `p`, for the JSON record.
fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_of_faces_that_intersected_already_are_no_new_intersections() {
        let counts = |pieces: usize, faces: Option<usize>| Printability {
            self_intersecting_faces: pieces,
            self_intersecting_base_faces: faces,
            watertight: true,
            manifold: true,
        };
        // Cut: more pieces, the same faces; one face more.
        let (before, after) = (counts(31_649, Some(908)), counts(32_939, Some(908)));
        assert_eq!(intersecting(&before, &after), (908, 908));
        assert_eq!(intersecting(&before, &counts(100, Some(909))), (908, 909));
        // Not cut: the triangles.
        assert_eq!(intersecting(&counts(3, None), &counts(5, None)), (3, 5));
    }
}
