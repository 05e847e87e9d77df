//! The fuzz corpus of the assembly's text inputs: seeded mutants of the fixture project file,
//! of a pairs CSV and of a ruled surface's JSON (as `deform --ruled` and `--target` read it)
//! are each loaded without a panic or a hang, rejected in one line naming
//! the file, in bounded memory (the geometry formats' corpus is the geometry crate's
//! `io_fuzz.rs`; the long mode for all is `cargo run --release -p ffdkit --example fuzz`).

#[path = "../../geom/tests/io_support/fuzz.rs"]
mod fuzz;
#[path = "common/fuzz_readers.rs"]
mod fuzz_readers;

/// Mutants per format in `cargo test`.
const CASES: u64 = 2000;

/// Mutants the long mode found at fault, by format: the project's mutant 2920 names a pairs
/// CSV that does not exist, once rejected without naming the project file; 45950, 61510 and
/// 394080 name a component file whose path holds a line break, once printed verbatim (an error
/// on two lines); the ruled surface's mutant 771535 has `discrete_points = 429496729620`, once
/// loaded for hours (now out of range at once); the target's 17289 holds a line break in an
/// enum value, which serde quotes verbatim.
const REGRESSIONS: &[(&str, u64)] = &[
    ("toml", 2920),
    ("toml", 4601),
    ("toml", 45950),
    ("toml", 61510),
    ("toml", 394080),
    ("ruled-json", 771535),
    ("target-json", 17289),
];

fn corpus(format: &str) {
    let seed = fuzz_readers::seed(format).unwrap();
    let bytes = std::fs::read(fuzz_readers::geom_dir().join(seed.file)).unwrap();
    let dir = fuzz::scratch_dir();
    fuzz_readers::prepare(dir.path());
    let original = dir.path().join(format!("seed.{}", seed.ext()));
    std::fs::write(&original, &bytes).unwrap();
    let mut read = fuzz_readers::reader(seed, &original);
    for &(_, case) in REGRESSIONS.iter().filter(|(f, _)| *f == format) {
        let t = fuzz::run(&bytes, seed.ext(), case, 1, dir.path(), &mut read);
        assert_eq!(t.rejected, 1, "mutant {case}: {t:?}");
        assert!(t.bad_messages.is_empty(), "mutant {case}: {t:?}");
    }
    let tally = fuzz::run(&bytes, seed.ext(), 0, CASES, dir.path(), &mut read);
    eprintln!("{format}: {CASES} mutants: {tally:?}");
    assert_eq!(tally.total(), CASES);
    assert!(tally.panicked.is_empty(), "{:?}", tally.panicked);
    assert!(
        tally.bad_messages.is_empty(),
        "{:?}",
        &tally.bad_messages[..]
    );
    assert!(tally.rejected > CASES / 4, "{tally:?}");
    assert!(tally.same > 0, "{tally:?}");
    if let Some(peak) = fuzz::peak_memory_kb() {
        assert!(peak < 1 << 20, "peak resident memory {peak} kB");
    }
}

#[test]
fn project_file_mutants_are_loaded_or_rejected_cleanly() {
    corpus("toml");
}

#[test]
fn pairs_csv_mutants_are_read_or_rejected_cleanly() {
    corpus("csv");
}

#[test]
fn ruled_surface_json_mutants_are_read_or_rejected_cleanly() {
    corpus("ruled-json");
}

#[test]
fn target_json_mutants_are_read_or_rejected_cleanly() {
    corpus("target-json");
}
