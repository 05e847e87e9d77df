//! Nothing crashes, nothing is left behind: bounded options and project keys (one range each,
//! exit 2 naming it), one-line usage errors, negative numbers without `=`, quiet broken pipes,
//! and SIGINT/SIGTERM in commands that poll and in commands that do not.

mod common;

use std::io::Write;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{ffdkit, files_in, snapshot, stderr};

/// Runs `args`, expects exit 2 with one stderr line holding every piece of `expect`, and
/// returns how long the run took.
fn refused(args: &[&str], expect: &[&str]) -> Duration {
    let t = Instant::now();
    let out = ffdkit(args);
    let took = t.elapsed();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "{args:?}: {err} lacks {e}");
    }
    took
}

#[test]
fn numeric_options_out_of_range_are_refused_with_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    let cloud = dir.path().join("c.ply");
    let c = cloud.to_str().unwrap();
    let json = dir.path().join("r.json");
    let j = json.to_str().unwrap();
    // The panic (capacity overflow) and the huge allocations of the issue.
    refused(
        &[
            "fit",
            c,
            "--out",
            j,
            "--control-points",
            "9223372036854775807",
        ],
        &["control_points = 9223372036854775807", "[2, 64]"],
    );
    refused(
        &["fit", c, "--out", j, "--control-points", "1000000000"],
        &["[2, 64]"],
    );
    refused(
        &["fit", c, "--out", j, "--discrete-points", "1000000000000"],
        &["discrete_points", "[2, 100000]"],
    );
    for a in ["-1,5,10", "0,0,0", "1,nan,2"] {
        refused(
            &["fit", c, "--out", j, &format!("--anisotropy={a}")],
            &["anisotropy", "(0, 1000000]"],
        );
    }
    // A negative value needs no `=`: it is out of range, not an unknown option.
    refused(
        &["fit", c, "--out", j, "--anisotropy", "-1,5,10"],
        &["anisotropy = -1 is out of range"],
    );
    refused(
        &["synth", "boat", "--out", o, "--planks", "1000000000"],
        &["planks", "[2, 10000]"],
    );
    // Endless before: the spacing is bounded below, and the pair count in all.
    let took = refused(
        &["synth", "boat", "--out", o, "--pair-spacing", "1e-12"],
        &["pair_spacing", "[0.001, 1000]"],
    );
    assert!(took < Duration::from_secs(10), "{took:?}");
    refused(
        &[
            "synth",
            "boat",
            "--out",
            o,
            "--planks",
            "100",
            "--pair-spacing",
            "0.001",
        ],
        &["pairs exceed 1000000", "pair spacing of at least"],
    );
    refused(
        &[
            "synth",
            "boat",
            "--out",
            o,
            "--planks",
            "10000",
            "--points-per-plank",
            "1000000",
        ],
        &["exceed 20000000 points"],
    );
    // 100 points per plank made a project the assembly rejects.
    refused(
        &["synth", "boat", "--out", o, "--points-per-plank", "100"],
        &["points_per_plank = 100", "[150, 1000000]"],
    );
    refused(
        &[
            "vdm",
            "--base",
            "builtin:sphere",
            "--target",
            "builtin:cube",
            "--out",
            j,
            "--subdivide",
            "1000000000",
        ],
        &["subdivide = 1000000000", "[1, 1000]"],
    );
    // The subdivision's triangle budget, from the base's own triangles (960 on the default
    // sphere; its longest edge needs 7 halvings to reach 1/1000 of the diagonal): refused
    // before any work, where it used to build a 15 M-triangle mesh.
    let model = dir.path().join("m.obj");
    let m = model.to_str().unwrap();
    let vdm = |extra: &[&'static str]| {
        let mut a = vec![
            "vdm",
            "--base",
            "builtin:sphere",
            "--target",
            "builtin:cube",
            "--out",
            m,
        ];
        a.extend(extra);
        a
    };
    let took = refused(
        &vdm(&["--subdivide", "1000"]),
        &[
            "builtin:sphere: cannot subdivide",
            "4^7 × 960",
            "at most 1000000 triangles",
        ],
    );
    assert!(took < Duration::from_secs(10), "{took:?}");
    refused(
        &vdm(&["--samples", "5000"]),
        &["samples = 5000", "[8, 2304]"],
    );
    refused(
        &vdm(&["--builtin-resolution", "5000"]),
        &["builtin_resolution = 5000", "[3, 1024]"],
    );
    refused(
        &[
            "vdm",
            "--base",
            "builtin:sphere?res=5000",
            "--target",
            "builtin:cube",
            "--out",
            m,
        ],
        &[
            "builtin:sphere?res=5000: cannot use res=5000",
            "builtin_resolution = 5000",
            "[3, 1024]",
        ],
    );
    refused(
        &["assemble", "p.toml", "--out", o, "--max-iterations", "-3"],
        &["max_iterations = -3", "[0, 1000000]"],
    );
    assert!(!out.exists());
    assert_eq!(files_in(dir.path()), Vec::<String>::new());
}

#[test]
fn project_keys_share_the_options_ranges() {
    let dir = tempfile::tempdir().unwrap();
    for (key, value, range) in [
        ("control_points", "100000000", "[2, 64]"),
        ("control_points", "9223372036854775807", "[2, 64]"),
        ("discrete_points", "1000000000000", "[2, 100000]"),
        ("anisotropy", "[0.0, 0.0, 0.0]", "(0, 1000000]"),
        ("max_iterations", "100000000", "[0, 1000000]"),
    ] {
        let project = dir.path().join("project.toml");
        std::fs::write(&project, format!("[parameters]\n{key} = {value}\n")).unwrap();
        let t = Instant::now();
        refused(
            &[
                "assemble",
                project.to_str().unwrap(),
                "--out",
                dir.path().join("run").to_str().unwrap(),
            ],
            &["project.toml", key, range],
        );
        assert!(t.elapsed() < Duration::from_secs(10));
    }
}

#[test]
fn the_smallest_synthetic_boat_is_one_the_assembly_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let boat = dir.path().join("boat");
    let out = ffdkit(&[
        "synth",
        "boat",
        "--out",
        boat.to_str().unwrap(),
        "--planks",
        "3",
        "--length",
        "6",
        "--points-per-plank",
        "150",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let run = dir.path().join("run");
    let out = ffdkit(&[
        "assemble",
        boat.join("project.toml").to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--max-iterations",
        "2",
        "--quiet",
        "--no-report",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(run.join("report.json").is_file());
}

#[test]
fn usage_errors_are_one_line() {
    for args in [
        &["fit"][..],
        &["frobnicate"],
        &["fit", "c.ply", "--out", "r.json", "--bogus"],
        &["synth", "boat", "--out", "o", "--planks", "many"],
    ] {
        refused(args, &["ffdkit: error: ", "--help"]);
    }
    let help = ffdkit(&["--help"]);
    assert!(help.status.success());
    assert!(String::from_utf8_lossy(&help.stdout).lines().count() > 5);
}

/// Starts `ffdkit args` with stdout closed on its reading end as soon as it starts.
fn into_closed_pipe(args: &[&str]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ffdkit"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = dir.path().join("c.ply");
    big_ply(&cloud, 1000);
    let out = into_closed_pipe(&["info", cloud.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
    let obj = dir.path().join("v.obj");
    let out = into_closed_pipe(&[
        "vdm",
        "--base",
        "builtin:sphere?res=8",
        "--target",
        "builtin:cube?res=4",
        "--out",
        obj.to_str().unwrap(),
        "--resolution",
        "64",
        "--no-report",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
}

/// A binary little-endian PLY of `n` points (float x, y, z on a helix).
fn big_ply(path: &Path, n: usize) {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    write!(
        f,
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    )
    .unwrap();
    for i in 0..n {
        let t = i as f32 * 1e-3;
        for v in [t.cos(), t.sin(), t * 0.01] {
            f.write_all(&v.to_le_bytes()).unwrap();
        }
    }
}

/// Sends `signal` (`INT`, `TERM`) to `child` once `ready` holds (checked every 5 ms, at most
/// 60 s) and returns its exit code and stderr.
fn signal_when(mut child: Child, signal: &str, ready: impl Fn() -> bool) -> (Option<i32>, String) {
    let t = Instant::now();
    while !ready() {
        assert!(t.elapsed() < Duration::from_secs(60), "never ready");
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended before the signal"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    (out.status.code(), stderr(&out))
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_ffdkit"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Whether `dir` holds an entry whose name contains `part`.
fn holds(dir: &Path, part: &str) -> bool {
    files_in(dir).iter().any(|f| f.contains(part))
}

#[test]
fn convert_interrupted_mid_write_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.ply");
    big_ply(&input, 3_000_000);
    for signal in ["INT", "TERM"] {
        let output = dir.path().join("out.ply");
        let child = spawn(&[
            "convert",
            input.to_str().unwrap(),
            output.to_str().unwrap(),
            "--ascii",
        ]);
        let (code, err) = signal_when(child, signal, || holds(dir.path(), ".ffdkit-"));
        assert_eq!(code, Some(130), "SIG{signal}: {err}");
        assert_eq!(err.trim(), "ffdkit: interrupted");
        assert_eq!(
            files_in(dir.path()),
            vec!["in.ply".to_string()],
            "SIG{signal}"
        );
    }
}

#[test]
fn synth_and_assemble_interrupted_leave_no_half_written_folder() {
    let dir = tempfile::tempdir().unwrap();
    let boat = dir.path().join("boat");
    let child = spawn(&["synth", "boat", "--out", boat.to_str().unwrap()]);
    let (code, err) = signal_when(child, "TERM", || holds(dir.path(), ".boat.ffdkit-new-"));
    assert_eq!(code, Some(130), "{err}");
    assert_eq!(files_in(dir.path()), Vec::<String>::new());

    // A small boat, then its assembly interrupted during the setup (before the solve).
    let out = ffdkit(&[
        "synth",
        "boat",
        "--out",
        boat.to_str().unwrap(),
        "--points-per-plank",
        "20000",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let run = dir.path().join("run");
    let child = spawn(&[
        "assemble",
        boat.join("project.toml").to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    let (code, err) = signal_when(child, "INT", || holds(dir.path(), ".run.ffdkit-new-"));
    assert_eq!(code, Some(130), "{err}");
    assert!(err.trim().ends_with("ffdkit: interrupted"), "{err}");
    if !err.contains("solving") {
        assert_eq!(files_in(dir.path()), vec!["boat".to_string()], "{err}");
    }
}

/// Whether `run` is a complete assembly run folder of `planks` components: its report reads
/// back, names them all, and every component PLY reads with `ffdkit info`.
fn complete_run(run: &Path, planks: usize) -> bool {
    let Ok(text) = std::fs::read_to_string(run.join("report.json")) else {
        return false;
    };
    let Ok(report) = serde_json::from_str::<serde_json::Value>(&text) else {
        return false;
    };
    let components = report["components"].as_array().map_or(0, Vec::len);
    let plys = files_in(&run.join("components"));
    components == planks
        && plys.len() == planks
        && plys.iter().all(|p| {
            ffdkit(&["info", run.join("components").join(p).to_str().unwrap()])
                .status
                .success()
        })
        && run.join("params.json").is_file()
        && run.join("history.csv").is_file()
        && run.join("report.html").is_file()
}

/// `ffdkit ARGS`, `signal` (`INT`, `TERM`) sent once `when` says so; its exit code, 130 also
/// when the signal ended it by default (it came before the handler was installed: the shell's
/// code for that is 130 too).
fn interrupted(args: &[&str], signal: &str, when: impl Fn() -> bool) -> Option<i32> {
    let mut child = spawn(args);
    let t = Instant::now();
    let mut ended = false;
    while !when() {
        assert!(t.elapsed() < Duration::from_secs(120), "never ready");
        // Once reaped its process id is no longer ours to signal.
        if child.try_wait().unwrap().is_some() {
            ended = true;
            break;
        }
        std::thread::sleep(Duration::from_micros(500));
    }
    if !ended {
        let kill = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
    }
    let out = child.wait_with_output().unwrap();
    use std::os::unix::process::ExitStatusExt;
    match out.status.signal() {
        Some(2 | 15) => Some(130),
        _ => out.status.code(),
    }
}

#[test]
fn assemble_interrupted_while_writing_exits_130_with_its_folder_whole_or_absent() {
    let dir = tempfile::tempdir().unwrap();
    let boat = dir.path().join("boat");
    common::synth_boat(&boat, 3, 600, 0);
    let run = dir.path().join("run");
    let first = ffdkit(&[
        "assemble",
        boat.join("project.toml").to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(first.status.success(), "{}", stderr(&first));
    assert!(complete_run(&run, 3));
    let project = boat.join("project.toml");
    let assemble = [
        "assemble",
        project.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ];
    // Every outcome: exit 0 with a complete new run, or exit 130 with the earlier run as it
    // was or a complete new one; never a half-written folder, never a temporary one left.
    let check = |code: Option<i32>, earlier: &[(String, Vec<u8>)], what: &str| {
        assert_eq!(
            files_in(dir.path()),
            ["boat", "run"],
            "{what}: temporary folders left"
        );
        let now = snapshot(&run);
        match code {
            Some(0) => assert!(complete_run(&run, 3), "{what}: exit 0, incomplete run"),
            Some(130) => assert!(
                now == earlier || complete_run(&run, 3),
                "{what}: exit 130 with a half-written run"
            ),
            other => panic!("{what}: exit {other:?}"),
        }
        now == earlier
    };

    // Once the writing has begun (the temporary folder holds `components/`): before, the
    // signal was ignored and the run exited 0.
    let mut kept = 0;
    for trial in 0..5 {
        let earlier = snapshot(&run);
        let code = interrupted(&assemble, "INT", || {
            std::fs::read_dir(dir.path()).unwrap().flatten().any(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(".run.ffdkit-new-")
                    && e.path().join("components").is_dir()
            })
        });
        assert_eq!(code, Some(130), "writing, trial {trial}");
        kept += usize::from(check(code, &earlier, &format!("writing, trial {trial}")));
    }
    eprintln!("interrupted while writing: {kept} of 5 left the earlier run");

    // At delays over the whole run, from start to end.
    let t = Instant::now();
    let again = ffdkit(&[
        "assemble",
        boat.join("project.toml").to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(again.status.success(), "{}", stderr(&again));
    let whole = t.elapsed();
    let mut outcomes = Vec::new();
    for step in 0..=12 {
        let delay = whole.mul_f64(f64::from(step) / 10.0);
        let earlier = snapshot(&run);
        let start = Instant::now();
        let code = interrupted(&assemble, "INT", || start.elapsed() >= delay);
        let kept = check(code, &earlier, &format!("after {delay:?}"));
        outcomes.push(format!(
            "{:?} {code:?}{}",
            delay,
            if kept { " kept" } else { "" }
        ));
    }
    eprintln!("delays over a {whole:?} run: {}", outcomes.join(", "));
}

#[test]
fn vdm_option_ranges_are_the_pipelines_own() {
    use ffdkit_rsffd::ranges::SAMPLES;
    assert_eq!(SAMPLES.min, ffdkit_vdm::pipeline::MIN_SAMPLES);
    assert_eq!(SAMPLES.max, ffdkit_vdm::fairmap::MAX_GRID.pow(2));
    use ffdkit_rsffd::ranges::{GRID, RESOLUTION};
    assert_eq!(
        (RESOLUTION.min, RESOLUTION.max),
        (
            ffdkit_vdm::silhouette::MIN_RESOLUTION,
            ffdkit_vdm::silhouette::MAX_RESOLUTION
        )
    );
    assert_eq!(
        (GRID.min, GRID.max),
        (ffdkit_vdm::fairmap::MIN_GRID, ffdkit_vdm::fairmap::MAX_GRID)
    );
}

/// Whether `dir` holds a complete `vdm` model `m.obj`: the mesh reads, the JSON record reads
/// and names the mesh and four pictures, each a PNG.
fn complete_model(dir: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("m.json")) else {
        return false;
    };
    let Ok(record) = serde_json::from_str::<serde_json::Value>(&text) else {
        return false;
    };
    let images = record["images"].as_array().cloned().unwrap_or_default();
    record["output"] == "m.obj"
        && images.len() == 4
        && images.iter().all(|i| {
            std::fs::read(dir.join(i.as_str().unwrap_or("?")))
                .is_ok_and(|b| b.starts_with(b"\x89PNG"))
        })
        && ffdkit(&["info", dir.join("m.obj").to_str().unwrap()])
            .status
            .success()
}

#[test]
fn vdm_interrupted_leaves_its_earlier_model_or_a_whole_new_one() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).unwrap();
    let model = dir.join("m.obj");
    let vdm = |view1: &'static str| {
        [
            "vdm",
            "--base",
            "builtin:sphere",
            "--target",
            "builtin:cube",
            "--resolution",
            "128",
            "--view1",
            view1,
            "--no-report",
            "--out",
            model.to_str().unwrap(),
        ]
        .map(String::from)
    };
    let t = Instant::now();
    let first = ffdkit(&vdm("+z"));
    let whole = t.elapsed();
    assert!(first.status.success(), "{}", stderr(&first));
    assert!(complete_model(&dir));
    let mut outcomes = Vec::new();
    for (step, signal) in (0..=12).zip(["INT", "TERM"].into_iter().cycle()) {
        let delay = whole.mul_f64(f64::from(step) / 10.0);
        let earlier = snapshot(&dir);
        // A view that changes the model, so that a new one is told from the earlier one.
        let args = vdm(if step % 2 == 0 { "-z" } else { "+z" });
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let start = Instant::now();
        let code = interrupted(&args, signal, || start.elapsed() >= delay);
        let what = format!("SIG{signal} after {delay:?}");
        assert!(
            files_in(&dir).iter().all(|f| f.starts_with("m.")),
            "{what}: left {:?}",
            files_in(&dir)
        );
        let kept = snapshot(&dir) == earlier;
        match code {
            Some(0) => assert!(complete_model(&dir) && !kept, "{what}: exit 0"),
            Some(130) => assert!(kept || complete_model(&dir), "{what}: half-written"),
            other => panic!("{what}: exit {other:?}"),
        }
        outcomes.push(format!(
            "{delay:?} {code:?}{}",
            if kept { " kept" } else { "" }
        ));
    }
    eprintln!("vdm, delays over a {whole:?} run: {}", outcomes.join(", "));
}
