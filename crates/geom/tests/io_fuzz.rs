//! The fuzz corpus of the geometry formats: seeded mutants of a small seed file of every format
//! (PLY ascii and binary, OBJ, STL ascii and binary, OFF, E57, LAS, LAZ) are each read without a
//! panic, rejected in one line naming the file, in bounded memory. The long mode is
//! `cargo run --release -p ffdkit --example fuzz -- --format F --cases N`.

#[path = "io_support/fuzz.rs"]
mod fuzz;

use std::path::Path;

use ffdkit_geom::io;
use fuzz::{GEOMETRY_SEEDS, Outcome};

/// Mutants per format in `cargo test`.
const CASES: u64 = 1000;

#[test]
fn mutants_of_every_format_are_read_or_rejected_cleanly_in_bounded_memory() {
    let dir = fuzz::scratch_dir();
    let mut failures = Vec::new();
    for seed in GEOMETRY_SEEDS {
        let bytes = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(seed.file)).unwrap();
        let original_path = dir.path().join(format!("seed.{}", seed.ext()));
        std::fs::write(&original_path, &bytes).unwrap();
        let original = io::read(&original_path).unwrap().cloud.positions;
        let tally = fuzz::run(
            &bytes,
            seed.ext(),
            0,
            CASES,
            dir.path(),
            |p| match io::read(p) {
                Err(e) => Outcome::Rejected(e.to_string()),
                Ok(g) if g.cloud.positions == original => Outcome::Same,
                Ok(_) => Outcome::Differ,
            },
        );
        eprintln!(
            "{}: {CASES} mutants, {} rejected, {} read as the seed, {} read differently",
            seed.format, tally.rejected, tally.same, tally.differ
        );
        assert_eq!(tally.total(), CASES);
        // Most mutants break a file; the readers must notice.
        if tally.rejected < CASES / 4 {
            failures.push(format!("{}: only {} rejected", seed.format, tally.rejected));
        }
        for (case, message) in tally.panicked.iter().chain(&tally.bad_messages).take(3) {
            failures.push(format!("{} mutant {case}: {message}", seed.format));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    if let Some(peak) = fuzz::peak_memory_kb() {
        assert!(peak < 1 << 20, "peak resident memory {peak} kB");
    }
}
