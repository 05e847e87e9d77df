//! The LAZ fuzz corpus, long mode: `cargo run --release -p ffdkit-geom --example laz_fuzz --
//! --cases N [--from K]` reads mutants K..K+N of `tests/fixtures/las/fuzz_seed.laz` and prints
//! how many were rejected, read as the seed, or read differently, and the peak resident memory.
//! A crash or abort ends the run; with `--trace` the case number printed last names the mutant.

#[path = "../tests/io_support/laz_mutants.rs"]
mod laz_mutants;

use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str, default: u64| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .map_or(default, |v| v.parse().expect("a whole number"))
    };
    let (cases, from) = (flag("--cases", 100_000), flag("--from", 0));
    let seed = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/las/fuzz_seed.laz"),
    )
    .expect("the seed file");
    let original = ffdkit_geom::io::read_cloud(&write(&seed, u64::MAX)).expect("the seed reads");
    // Panics are caught and counted as rejections; keep their messages off the terminal.
    std::panic::set_hook(Box::new(|_| {}));
    let (mut rejected, mut same, mut differ) = (0u64, 0u64, 0u64);
    let trace = args.iter().any(|a| a == "--trace");
    for case in from..from + cases {
        if trace {
            eprintln!("case {case}");
        }
        let path = write(&laz_mutants::mutant(&seed, case), case % 64);
        match ffdkit_geom::io::read_cloud(&path) {
            Err(_) => rejected += 1,
            Ok(c) if c.positions == original.positions => same += 1,
            Ok(_) => differ += 1,
        }
        if (case + 1) % 10_000 == 0 {
            eprintln!(
                "case {}: {rejected} rejected, {same} same, {differ} differ",
                case + 1
            );
        }
    }
    let peak = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .map(|v| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    for k in 0..64 {
        let _ = std::fs::remove_file(scratch(k));
    }
    let _ = std::fs::remove_file(scratch(u64::MAX));
    println!(
        "{cases} LAZ mutants from {from}: {rejected} rejected, {same} read as the seed, {differ} read differently; peak memory {peak}"
    );
}

/// Writes `bytes` to a scratch file in the temp directory (slot `k`) and returns its path.
fn write(bytes: &[u8], k: u64) -> std::path::PathBuf {
    let path = scratch(k);
    std::fs::write(&path, bytes).expect("writable temp dir");
    path
}

/// The scratch file of slot `k`.
fn scratch(k: u64) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("ffdkit-laz-fuzz-{}-{k}.laz", std::process::id()))
}
