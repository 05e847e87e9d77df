//! `ffdkit report RUN_DIR` on synthetic run directories laid out as `ffdkit assemble` and
//! `ffdkit vdm` write them, and the checks
//! `scripts/browser_check.sh` runs on a headless browser's output (`#[ignore]`d here).

mod common;

use std::path::{Path, PathBuf};

use base64::Engine;
use common::{ffdkit, stderr};
use ffdkit_geom::{PointCloud, Vec3, io};
use ffdkit_rsffd::project::Parameters;

/// A bent plank-like cloud of `n × 5` points along x, offset by `dy`.
fn plank(n: usize, dy: f64, bend: f64) -> PointCloud {
    let positions = (0..n)
        .flat_map(|i| {
            (0..5).map(move |k| {
                let x = i as f64 * 0.1;
                Vec3::new(x, dy + k as f64 * 0.05, bend * (x - 1.0).powi(2))
            })
        })
        .collect();
    PointCloud::from_positions(positions)
}

/// An assembly run directory beside its project: two components, inputs bent, outputs
/// straight; p02 outside the ±0.5 % band.
fn assembly_run(root: &Path) -> PathBuf {
    let proj = root.join("project");
    std::fs::create_dir_all(proj.join("components")).unwrap();
    for (name, dy) in [("p01", 0.0), ("p02", 0.3)] {
        io::write_cloud(
            &proj.join(format!("components/{name}.ply")),
            &plank(21, dy, 0.1),
        )
        .unwrap();
    }
    std::fs::write(
        proj.join("project.toml"),
        "[[component]]\nname = \"p01\"\npoints = \"components/p01.ply\"\n\
         [[component]]\nname = \"p02\"\npoints = \"components/p02.ply\"\n\
         [[correspondence]]\na = \"p01\"\nb = \"p02\"\npairs = [[0.5, 0.2, 0.0, 0.5, 0.3, 0.1], [1.5, 0.2, 0.0, 1.5, 0.3, 0.2]]\n",
    )
    .unwrap();
    let run = root.join("run");
    std::fs::create_dir_all(run.join("components")).unwrap();
    for (name, dy) in [("p01", 0.0), ("p02", 0.3)] {
        io::write_cloud(
            &run.join(format!("components/{name}.ply")),
            &plank(21, dy, 0.0),
        )
        .unwrap();
    }
    let quality = |rms: f64, coverage: f64| {
        serde_json::json!({"coverage": coverage, "rms_residual": rms, "elongation": 20.0,
            "branches": 1, "outside": 0.01})
    };
    let mut parameters = serde_json::to_value(Parameters::default()).unwrap();
    parameters["penalty"] = serde_json::json!(5.0);
    let report = serde_json::json!({
        "project": "../project/project.toml",
        "components": [
            {"name": "p01", "piece": "p01", "points": 105, "fixed": true, "initial_length": 2.0,
             "final_length": 2.004, "length_change_pct": 0.2, "quality": quality(0.002, 0.99)},
            {"name": "p02", "piece": "p02", "points": 105, "fixed": false, "initial_length": 2.0,
             "final_length": 2.016, "length_change_pct": 0.8, "quality": quality(0.004, 0.97)},
        ],
        "mean_distance_initial": 0.15, "mean_distance_final": 0.01,
        "constraint_cost_initial": 0.0, "constraint_cost_final": 0.016,
        "overlaps_initial": 12, "overlaps_final": 3,
        "iterations": 3, "rounds": 2, "converged": true, "stop_reason": "converged",
        "convergence_test": "ftol", "rounds_end": "flags_repeated",
        "seconds": {"setup": 0.5, "solve": 2.25, "writing": 0.1},
        "parameters": parameters,
        "distances_final": [0.01, 0.012],
    });
    std::fs::write(
        run.join("report.json"),
        serde_json::to_string_pretty(&report).unwrap(),
    )
    .unwrap();
    std::fs::write(
        run.join("history.csv"),
        "iteration,mean_distance,constraint_cost,overlaps\n0,0.15,0,12\n1,0.06,0.01,6\n2,0.02,0.015,4\n3,0.01,0.016,3\n",
    )
    .unwrap();
    std::fs::write(run.join("params.json"), "{}").unwrap();
    run
}

/// A vdm result directory written by `ffdkit vdm --out DIR/OUT.obj --no-report` (a sphere that
/// shows a cube's square from +z, at a low resolution).
fn vdm_run(root: &Path) -> PathBuf {
    let dir = root.join("vdm");
    std::fs::create_dir_all(&dir).unwrap();
    let args = [
        "vdm",
        "--base",
        "builtin:sphere?res=16",
        "--view1",
        "+z",
        "--target",
        "builtin:cube",
        "--view2",
        "+x",
        "--resolution",
        "128",
        "--no-report",
        "--out",
    ];
    let mut args: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
    let out_path = dir.join("OUT.obj");
    args.push(out_path.as_os_str());
    let out = ffdkit(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    dir
}

/// The run record of [`vdm_run`], as JSON.
fn vdm_record(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("OUT.json")).unwrap()).unwrap()
}

/// The PNGs embedded in a page, decoded to RGB(A)/gray bytes.
fn embedded_pngs(html: &str) -> Vec<Vec<u8>> {
    html.split("data:image/png;base64,")
        .skip(1)
        .map(|rest| {
            let b64 = &rest[..rest.find('"').expect("closing quote")];
            let bytes = base64::engine::general_purpose::STANDARD
                .decode(b64)
                .unwrap();
            let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
                .read_info()
                .unwrap();
            let mut buf = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut buf).unwrap();
            buf.truncate(info.buffer_size());
            buf
        })
        .collect()
}

/// True when the bytes are not all one value per channel (a picture, not a blank sheet).
fn non_uniform(pixels: &[u8]) -> bool {
    pixels.iter().any(|&b| b != pixels[0])
}

fn run_report(dir: &Path) -> String {
    let out = ffdkit(&[Path::new("report"), dir]);
    assert!(out.status.success(), "{}", stderr(&out));
    let path = dir.join("report.html");
    assert_eq!(
        String::from_utf8_lossy(&out.stdout).trim(),
        path.display().to_string()
    );
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn assembly_report_shows_table_plots_renders_and_viewer() {
    let root = tempfile::tempdir().unwrap();
    let run = assembly_run(root.path());
    let html = run_report(&run);
    // Table 2: both components, p02 flagged (0.8 % > 0.5 %), p01 not.
    assert!(
        html.contains(
            "<tr><td>p01</td><td>105</td><td>2.000</td><td>2.004</td><td>0.2000</td></tr>"
        ),
        "p01 row"
    );
    assert!(
        html.contains("<tr class=\"flag\"><td>p02</td>"),
        "p02 not flagged"
    );
    // Results: labelled rows with units and what is good, grouped, in this order.
    let groups = ["fit", "lengths", "overlaps", "convergence", "timing"].map(|g| {
        html.find(&format!("<h3>{g}</h3>"))
            .unwrap_or_else(|| panic!("no group {g}"))
    });
    assert!(groups.is_sorted(), "{groups:?}");
    for row in [
        "<td>ε_reg (mean pair distance), scanned → restored (lower is better)</td>\
         <td>0.1500 → 0.01000 input units (−93 %)</td>",
        "<td>ε_cons above its floor (Eq. 18), start → end (0: undeformed; steep past a threshold)</td><td>0 → 0.01600</td>",
        "<td>ruled-surface fit, largest RMS residual of a piece (lower is better)</td>\
         <td>0.004000 input units (p02)</td>",
        "<td>directrix coverage, lowest of a piece (1: reaches both ends)</td><td>0.9700 (p02)</td>",
        "<td>largest length change (inside the band is good)</td>\
         <td>+0.80 % (p02; band ±0.50 %)</td>",
        "<td>components outside the band (0 is good)</td><td>1 of 2 (p02)</td>",
        "<td>overlapping pairs, start → end (fewer is better)</td><td>12 → 3</td>",
        "<td>pair ends far from their own cloud (0 is good)</td><td>0</td>",
        "<td>stop</td><td>converged (ftol; overlap flags repeated)</td>",
        "<td>trial steps / overlap rounds</td><td>3 / 2</td>",
        "<td>wall clock</td><td>2.850 s (setup 0.5000 s, solve 2.250 s, writing 0.1000 s)</td>",
    ] {
        assert!(html.contains(row), "missing row {row}");
    }
    // No raw keys or long arrays among the results.
    let results =
        &html[html.find("<h2>Results</h2>").unwrap()..html.find("<h2>Components").unwrap()];
    for raw in [
        "mean_distance_initial",
        "overlaps_final",
        "distances_final",
        "0.012",
    ] {
        assert!(!results.contains(raw), "raw {raw} in the results");
    }
    assert!(html.contains("<td>weights.total</td><td>1.000</td>"));
    assert!(html.contains("<td>solve</td><td>2.250 s</td>"));
    // Plots inline: convergence, histogram (initial distances from the project's pairs), bars.
    assert_eq!(html.matches("<svg").count(), 3);
    assert!(
        html.contains("constraint cost")
            && html.contains("before")
            && html.contains("+ξ_th = 0.50 %")
    );
    // Renders: before and after from three views each, and the displacement map.
    let pngs = embedded_pngs(&html);
    assert_eq!(pngs.len(), 7);
    assert!(pngs.iter().all(|p| non_uniform(p)), "a blank render");
    assert!(html.contains("displacement per point"));
    // Viewer with both states, and no network reference in the page's own code.
    assert!(html.contains("\"name\":\"before\"") && html.contains("\"name\":\"after\""));
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
}

#[test]
fn assembly_report_without_project_says_what_it_left_out() {
    let root = tempfile::tempdir().unwrap();
    let run = assembly_run(root.path());
    std::fs::remove_dir_all(root.path().join("project")).unwrap();
    let html = run_report(&run);
    assert!(html.contains("before state not shown"), "missing note");
    assert!(html.contains("no distance histogram"));
    assert_eq!(embedded_pngs(&html).len(), 3, "after renders only");
}

#[test]
fn vdm_report_shows_silhouettes_metrics_and_viewer() {
    let root = tempfile::tempdir().unwrap();
    let dir = vdm_run(root.path());
    let record = vdm_record(&dir);
    let html = run_report(&dir);
    let iou = record["metrics"]["iou_view1"].as_f64().unwrap();
    assert!((0.9..=1.0).contains(&iou), "{iou}");
    for needle in [
        "silhouette base view1".to_string(),
        "silhouette output view2".to_string(),
        format!("IoU from V1 against the target&#39;s silhouette (1: exact)</td><td>{iou:.4}"),
        "self-intersecting faces (no more than the base&#39;s is good)</td><td>0 → 0".to_string(),
        "<td>fair map</td><td>".to_string(),
        "output seen along view2".to_string(),
        "built-in sphere at resolution 16".to_string(),
    ] {
        assert!(html.contains(&needle), "missing {needle}");
    }
    // Four silhouettes in the record's order (inputs first), a three-quarter render, renders
    // along both views.
    let at = |n: &str| html.find(n).unwrap_or_else(|| panic!("no {n}"));
    assert!(at("silhouette target view2") < at("silhouette output view1"));
    let pngs = embedded_pngs(&html);
    assert_eq!(pngs.len(), 7);
    assert!(pngs.iter().all(|p| non_uniform(p)));
    assert!(html.contains("\"name\":\"base\"") && html.contains("\"name\":\"output\""));
}

#[test]
fn an_older_report_reads_and_a_foreign_one_is_refused_in_one_line() {
    let root = tempfile::tempdir().unwrap();
    let run = assembly_run(root.path());
    let path = run.join("report.json");
    let mut report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    // An older run: no convergence test, rounds end, far pairs or distances.
    for key in ["convergence_test", "rounds_end", "distances_final"] {
        report.as_object_mut().unwrap().remove(key);
    }
    report["stop_reason"] = serde_json::json!("max_iterations");
    report["converged"] = serde_json::json!(false);
    std::fs::write(&path, report.to_string()).unwrap();
    let html = run_report(&run);
    assert!(html.contains("<td>stop</td><td>not converged: iteration limit reached</td>"));
    assert!(html.contains("no distance histogram"));
    // A field of the wrong type: refused naming the file and the field, nothing written.
    std::fs::remove_file(run.join("report.html")).unwrap();
    std::fs::remove_dir_all(run.join("figures")).unwrap();
    report["overlaps_final"] = serde_json::json!("three");
    std::fs::write(&path, report.to_string()).unwrap();
    let out = ffdkit(&[Path::new("report"), &run]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("report.json: not an assembly report") && err.contains("invalid type"),
        "{err}"
    );
    assert!(!run.join("report.html").exists() && !run.join("figures").exists());
}

#[test]
fn an_older_vdm_record_reads_and_a_broken_one_is_refused_in_one_line() {
    let root = tempfile::tempdir().unwrap();
    let dir = vdm_run(root.path());
    let path = dir.join("OUT.json");
    // Written before the inputs and the map were recorded: the base is rebuilt from `base`
    // (`?res=16`), and the map is the B-spline one.
    let mut record = vdm_record(&dir);
    record.as_object_mut().unwrap().remove("inputs");
    record["metrics"].as_object_mut().unwrap().remove("map");
    std::fs::write(&path, record.to_string()).unwrap();
    let html = run_report(&dir);
    assert!(
        html.contains("map</td><td>bspline"),
        "older map not read as bspline"
    );
    assert!(!html.contains("built-in sphere at resolution"));
    assert!(html.contains("\"name\":\"base\""), "no base state");
    assert!(!html.contains("base mesh not shown"));
    // A metric of the wrong type: refused naming the file and the field, nothing written.
    std::fs::remove_file(dir.join("report.html")).unwrap();
    std::fs::remove_dir_all(dir.join("figures")).unwrap();
    record["metrics"]["iou_view1"] = serde_json::json!("high");
    std::fs::write(&path, record.to_string()).unwrap();
    let out = ffdkit(&[Path::new("report"), &dir]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("OUT.json: not a vdm run record") && err.contains("invalid type"),
        "{err}"
    );
    assert!(!dir.join("report.html").exists() && !dir.join("figures").exists());
}

#[test]
fn a_run_with_a_truncated_or_short_component_is_refused_naming_it() {
    let root = tempfile::tempdir().unwrap();
    let run = assembly_run(root.path());
    let p02 = run.join("components/p02.ply");
    let bytes = std::fs::read(&p02).unwrap();
    std::fs::write(&p02, &bytes[..bytes.len() - 100]).unwrap();
    let out = ffdkit(&[Path::new("report"), &run]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("p02.ply") && err.contains("incomplete"),
        "{err}"
    );
    assert!(!run.join("report.html").exists());
    assert!(!run.join("figures").exists());
    // Readable, but fewer points than report.json says.
    io::write_cloud(&p02, &plank(20, 0.3, 0.0)).unwrap();
    let out = ffdkit(&[Path::new("report"), &run]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("p02.ply: 100 points, but report.json gives 105"),
        "{err}"
    );
    assert!(!run.join("report.html").exists());
}

#[test]
fn bad_run_directories_fail_with_one_line() {
    let root = tempfile::tempdir().unwrap();
    for dir in [root.path().to_path_buf(), root.path().join("missing")] {
        let out = ffdkit(&[Path::new("report"), &dir]);
        assert_eq!(out.status.code(), Some(2));
        let err = stderr(&out);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!dir.join("report.html").exists());
    }
    // Two vdm results in one directory: name them.
    let dir = vdm_run(root.path());
    std::fs::copy(dir.join("OUT.json"), dir.join("B.json")).unwrap();
    std::fs::copy(dir.join("OUT.obj"), dir.join("B.obj")).unwrap();
    let out = ffdkit(&[Path::new("report"), &dir]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("several vdm results (B, OUT)"));
    // Naming one result works, beside the other.
    let out = ffdkit(&[Path::new("report"), &dir.join("B.json")]);
    assert!(out.status.success(), "{}", stderr(&out));
    let page = std::fs::read_to_string(dir.join("B.report.html")).unwrap();
    assert!(page.contains("ffdkit view-dependent model: B"));
    assert!(dir.join("B.figures/output-three-quarter.png").is_file());
    assert!(!dir.join("report.html").exists());
}

/// Run by `scripts/browser_check.sh` after headless Chromium loaded `FFDKIT_REPORT`, dumped its
/// DOM to `FFDKIT_DOM` and took the screenshot `FFDKIT_SCREENSHOT`: every image decoded in the
/// browser and is non-blank, and the viewer's canvas shows more than a uniform background.
#[test]
#[ignore = "needs a headless browser's output: run scripts/browser_check.sh REPORT.html"]
fn browser_output_shows_images_and_viewer() {
    let var = |k: &str| std::env::var(k).unwrap_or_else(|_| panic!("{k} is not set"));
    let (report, dom, shot) = (
        var("FFDKIT_REPORT"),
        var("FFDKIT_DOM"),
        var("FFDKIT_SCREENSHOT"),
    );
    let html = std::fs::read_to_string(report).unwrap();
    let dom = std::fs::read_to_string(dom).unwrap();
    let pngs = embedded_pngs(&html);
    assert!(!pngs.is_empty(), "the report embeds no image");
    assert!(
        pngs.iter().all(|p| non_uniform(p)),
        "an embedded image is blank"
    );
    let attr = |name: &str| -> String {
        let at = dom
            .find(&format!("{name}=\""))
            .unwrap_or_else(|| panic!("the DOM has no {name}"));
        let rest = &dom[at + name.len() + 2..];
        rest[..rest.find('"').unwrap()].to_string()
    };
    assert_eq!(
        attr("data-images"),
        format!("{0}/{0}", pngs.len()),
        "images the browser decoded"
    );
    assert!(
        attr("data-drawn").parse::<usize>().unwrap() > 0,
        "the viewer drew nothing"
    );
    let rect: Vec<usize> = attr("data-rect")
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let mut reader = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(shot).unwrap()))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let (x0, y0, w, h) = (rect[0], rect[1], rect[2], rect[3]);
    assert!(
        x0 + w <= info.width as usize && y0 + h <= info.height as usize,
        "the canvas is off the screenshot"
    );
    // Count distinct colours inside the canvas (inset by 2 px to skip its border).
    let mut colours: Vec<&[u8]> = (y0 + 2..y0 + h - 2)
        .flat_map(|y| (x0 + 2..x0 + w - 2).map(move |x| (y, x)))
        .map(|(y, x)| {
            let at = (y * info.width as usize + x) * channels;
            &buf[at..at + 3]
        })
        .collect();
    colours.sort();
    colours.dedup();
    assert!(
        colours.len() >= 3,
        "the canvas is uniform: {} colours",
        colours.len()
    );
}
