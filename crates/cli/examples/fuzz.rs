//! The fuzz corpus, long mode: `cargo run --release -p ffdkit --example fuzz -- --format F
//! --cases N [--from K]` reads mutants K..K+N of format F's seed (`ply-ascii`, `ply-binary`,
//! `ply-binary-be`, `obj`, `stl-ascii`, `stl-binary`, `off`, `e57`, `las`, `laz`, `toml`, `csv`,
//! `ruled-json`, `target-json`)
//! and prints how many were rejected, read as the seed or read differently, the panics and the
//! peak resident memory; exit code 1 on any panic or multi-line message, 3 on a hang.

#[path = "../../geom/tests/io_support/fuzz.rs"]
mod fuzz;
#[path = "../tests/common/fuzz_readers.rs"]
mod fuzz_readers;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let number = |name: &str, default: u64| {
        value(name).map_or(default, |v| v.parse().expect("a whole number"))
    };
    let (cases, from) = (number("--cases", 100_000), number("--from", 0));
    let Some(format) = value("--format") else {
        eprintln!("usage: fuzz --format F [--cases N] [--from K]");
        return ExitCode::from(2);
    };
    let Some(seed) = fuzz_readers::seed(format) else {
        eprintln!("fuzz: unknown format {format}");
        return ExitCode::from(2);
    };
    let bytes = std::fs::read(fuzz_readers::geom_dir().join(seed.file)).expect("the seed file");
    let dir = fuzz::scratch_dir();
    fuzz_readers::prepare(dir.path());
    let original = dir.path().join(format!("seed.{}", seed.ext()));
    std::fs::write(&original, &bytes).expect("a writable temporary folder");
    // Panics are caught and counted; keep their messages off the terminal.
    std::panic::set_hook(Box::new(|_| {}));
    let mut read = fuzz_readers::reader(seed, &original);
    let mut total = fuzz::Tally::default();
    let chunk = 10_000;
    let mut at = from;
    while at < from + cases {
        let n = chunk.min(from + cases - at);
        let t = fuzz::run(&bytes, seed.ext(), at, n, dir.path(), &mut read);
        total.rejected += t.rejected;
        total.same += t.same;
        total.differ += t.differ;
        total.panicked.extend(t.panicked);
        total.bad_messages.extend(t.bad_messages);
        at += n;
        eprintln!(
            "{format} case {at}: {} rejected, {} same, {} differ, {} panics",
            total.rejected,
            total.same,
            total.differ,
            total.panicked.len()
        );
    }
    let peak = fuzz::peak_memory_kb().map_or("unknown".into(), |kb| format!("{} MB", kb / 1024));
    println!(
        "{cases} {format} mutants from {from}: {} rejected, {} read as the seed, {} read differently, {} panics, {} bad messages; peak memory {peak}",
        total.rejected,
        total.same,
        total.differ,
        total.panicked.len(),
        total.bad_messages.len()
    );
    for (case, m) in total.panicked.iter().chain(&total.bad_messages).take(10) {
        println!("  mutant {case}: {m}");
    }
    if total.panicked.is_empty() && total.bad_messages.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
