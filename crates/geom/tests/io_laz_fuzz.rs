//! The LAZ fuzz corpus: seeded mutants of a small LAZ file written by laspy/lazrs. Every mutant
//! is read without a crash (a panic in the decoder comes back as an error naming the file) and
//! in bounded memory; the long mode is `cargo run --release -p ffdkit-geom --example laz_fuzz`.

#[path = "io_support/laz_mutants.rs"]
mod laz_mutants;

use std::path::Path;

use ffdkit_geom::io;

/// Mutants run in `cargo test`.
const CASES: u64 = 2000;

#[test]
fn laz_mutants_are_read_or_rejected_cleanly_in_bounded_memory() {
    let seed = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/las/fuzz_seed.laz"),
    )
    .unwrap();
    let original = io::read_cloud(&tempfile_with(&seed, "seed.laz").1).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (mut rejected, mut same, mut differ) = (0, 0, 0);
    for case in 0..CASES {
        let path = dir.path().join(format!("m{case}.laz"));
        std::fs::write(&path, laz_mutants::mutant(&seed, case)).unwrap();
        match io::read_cloud(&path) {
            Err(e) => {
                let e = e.to_string();
                assert!(
                    e.contains(&format!("m{case}.laz")) && !e.contains('\n'),
                    "{e}"
                );
                rejected += 1;
            }
            Ok(c) if c.positions == original.positions => same += 1,
            Ok(_) => differ += 1,
        }
    }
    eprintln!(
        "{CASES} LAZ mutants: {rejected} rejected, {same} read as the seed, {differ} read differently"
    );
    assert_eq!(rejected + same + differ, CASES);
    // Most mutants break the file; the guard and the decoder must notice.
    assert!(rejected > CASES / 2, "{rejected}");
    #[cfg(target_os = "linux")]
    {
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let peak_kb: u64 = status
            .lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .unwrap();
        assert!(peak_kb < 1 << 20, "peak resident memory {peak_kb} kB");
    }
}

fn tempfile_with(bytes: &[u8], name: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    (dir, path)
}
