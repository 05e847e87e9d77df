//! The fuzz corpus: seeded mutants of small committed seed files of every format, read by the
//! format's reader, which must be total (a clean one-line rejection naming the file, or a
//! result; never a panic, a hang or unbounded memory). Shared by the tests (`io_fuzz.rs` here,
//! the project TOML and pairs CSV in the CLI's `fuzz_project.rs`) and the long mode
//! (`cargo run --release -p ffdkit --example fuzz -- --format F --cases N`).
//!
//! The mutator is written here, not taken from a fuzzing crate: cargo-fuzz and its kin need a
//! nightly compiler, and the corpus must run in a plain stable `cargo test`.

// Each user of the harness needs a part of it.
#![allow(dead_code)]

use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Tokens a text mutant splices in: extreme and malformed numbers, quotes and brackets of the
/// text formats (TOML, CSV, PLY/OBJ/OFF/STL headers), line breaks.
const TOKENS: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "18446744073709551615",
    "9223372036854775807",
    "4294967296",
    "1e-320",
    "0.",
    ".",
    "-",
    "+",
    "\"",
    "'",
    "\"\"\"",
    "'''",
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "=",
    ",",
    "#",
    "\n",
    "\r\n",
    "\0",
    "\\u{0}",
    "\\",
    " ",
    "\t",
    "é",
    "\u{feff}",
    "element vertex 1000000000\n",
    "property list uint uint vertex_indices\n",
    "f 1 2 3\n",
    "facet normal",
    "control_points",
    "discrete_points",
    "pairs",
    "[[component]]\n",
    "[[correspondence]]\n",
    "ax,ay,az,bx,by,bz\n",
];

/// Mutant `case` of `seed` (deterministic): random byte flips, 16/32/64-bit fields overwritten
/// with extreme values (the counts and offsets the decoder trusts), truncation, a spliced copy
/// of a stretch of the file, a random byte, or (what breaks text formats best) a token of
/// [`TOKENS`] inserted or put in place of a few bytes.
pub fn mutant(seed: &[u8], case: u64) -> Vec<u8> {
    let mut rng = ChaCha8Rng::seed_from_u64(case);
    let mut b = seed.to_vec();
    for _ in 0..rng.random_range(1..=4u32) {
        let n = b.len().max(1);
        match rng.random_range(0..7u32) {
            5 | 6 => {
                let token = TOKENS[rng.random_range(0..TOKENS.len())].as_bytes();
                let at = rng.random_range(0..=b.len());
                let cut = if rng.random_bool(0.5) {
                    rng.random_range(0..=8usize).min(b.len() - at)
                } else {
                    0
                };
                b.splice(at..at + cut, token.iter().copied());
            }
            0 => {
                for _ in 0..rng.random_range(1..=8u32) {
                    let i = rng.random_range(0..n);
                    if let Some(x) = b.get_mut(i) {
                        *x ^= 1 << rng.random_range(0..8u32);
                    }
                }
            }
            1 => {
                let width = [2usize, 4, 8][rng.random_range(0..3usize)];
                let value: u64 = match rng.random_range(0..4u32) {
                    0 => 0,
                    1 => u64::MAX,
                    2 => 1 << rng.random_range(0..64u32),
                    _ => rng.random(),
                };
                let i = rng.random_range(0..n);
                for (k, byte) in value.to_le_bytes()[..width].iter().enumerate() {
                    if let Some(x) = b.get_mut(i + k) {
                        *x = *byte;
                    }
                }
            }
            2 => b.truncate(rng.random_range(0..n)),
            3 => {
                let (from, to) = (rng.random_range(0..n), rng.random_range(0..n));
                let len = rng
                    .random_range(1..=64usize)
                    .min(b.len().saturating_sub(from.max(to)));
                let piece = b[from..from + len].to_vec();
                b[to..to + len].copy_from_slice(&piece);
            }
            _ => {
                let i = rng.random_range(0..n);
                if i < b.len() {
                    b[i] = rng.random();
                }
            }
        }
    }
    b
}

/// One seed file of the corpus.
#[derive(Debug, Clone, Copy)]
pub struct Seed {
    /// The `--format` name of the long mode.
    pub format: &'static str,
    /// The file, relative to the geometry crate's folder (`crates/geom`).
    pub file: &'static str,
}

impl Seed {
    /// The seed's extension (what its mutants are named with).
    pub fn ext(&self) -> &'static str {
        Path::new(self.file)
            .extension()
            .and_then(|e| e.to_str())
            .expect("seed files have an extension")
    }
}

/// The geometry formats' seeds (read with `ffdkit_geom::io::read`).
pub const GEOMETRY_SEEDS: &[Seed] = &[
    Seed {
        format: "ply-ascii",
        file: "tests/fixtures/ply/plyfile_ascii.ply",
    },
    Seed {
        format: "ply-binary",
        file: "tests/fixtures/ply/plyfile_binary_little_endian.ply",
    },
    Seed {
        format: "ply-binary-be",
        file: "tests/fixtures/ply/plyfile_binary_big_endian.ply",
    },
    Seed {
        format: "obj",
        file: "tests/fixtures/fuzz/seed.obj",
    },
    Seed {
        format: "stl-ascii",
        file: "tests/fixtures/fuzz/seed.stl",
    },
    Seed {
        format: "stl-binary",
        file: "tests/fixtures/fuzz/seed_binary.stl",
    },
    Seed {
        format: "off",
        file: "tests/fixtures/fuzz/seed.off",
    },
    Seed {
        format: "e57",
        file: "tests/fixtures/e57/ffdkit_written.e57",
    },
    Seed {
        format: "las",
        file: "tests/fixtures/las/pf6.las",
    },
    Seed {
        format: "laz",
        file: "tests/fixtures/las/fuzz_seed.laz",
    },
];

/// The project file's, the pairs CSV's and the ruled-surface JSON's seeds (read by the assembly
/// crate, relative to `crates/geom` like the others; the JSON is read both as `deform --ruled`
/// and as `deform --target` reads it).
pub const PROJECT_SEEDS: &[Seed] = &[
    Seed {
        format: "toml",
        file: "../rsffd/tests/fixtures/project/project.toml",
    },
    Seed {
        format: "csv",
        file: "../rsffd/tests/fixtures/project/pairs/p01-p02.csv",
    },
    Seed {
        format: "ruled-json",
        file: "tests/fixtures/fuzz/seed_ruled.json",
    },
    Seed {
        format: "target-json",
        file: "tests/fixtures/fuzz/seed_ruled.json",
    },
];

/// What a reader made of one mutant.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Rejected with this message.
    Rejected(String),
    /// Read, and equal to the seed's result.
    Same,
    /// Read, and different from the seed's result.
    Differ,
}

/// Counts of a run of mutants.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Tally {
    /// Mutants rejected cleanly.
    pub rejected: u64,
    /// Mutants read as the seed.
    pub same: u64,
    /// Mutants read differently.
    pub differ: u64,
    /// Mutants whose reader panicked, with the panic message.
    pub panicked: Vec<(u64, String)>,
    /// Mutants rejected with a message on several lines or not naming the file.
    pub bad_messages: Vec<(u64, String)>,
}

impl Tally {
    /// All mutants counted.
    pub fn total(&self) -> u64 {
        self.rejected + self.same + self.differ + self.panicked.len() as u64
    }
}

/// Longest a single mutant may take before the run is declared hung (and the process ends
/// with the case number on stderr).
pub const HANG_LIMIT: Duration = Duration::from_secs(60);

/// Runs mutants `from..from + cases` of `seed`, each written to `dir/mutant.EXT` and handed to
/// `read`. A panic is caught and counted; a mutant that takes longer than [`HANG_LIMIT`] ends
/// the process (exit code 3) naming the case.
pub fn run(
    seed: &[u8],
    ext: &str,
    from: u64,
    cases: u64,
    dir: &Path,
    mut read: impl FnMut(&Path) -> Outcome,
) -> Tally {
    let path: PathBuf = dir.join(format!("mutant.{ext}"));
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let current = Arc::new(AtomicU64::new(from));
    let done = Arc::new(AtomicBool::new(false));
    let watchdog = {
        let (current, done, ext) = (Arc::clone(&current), Arc::clone(&done), ext.to_string());
        std::thread::spawn(move || {
            let (mut seen, mut since) = (u64::MAX, Instant::now());
            while !done.load(Ordering::SeqCst) {
                let now = current.load(Ordering::SeqCst);
                if now != seen {
                    (seen, since) = (now, Instant::now());
                } else if since.elapsed() > HANG_LIMIT {
                    eprintln!("fuzz: {ext} mutant {now} hangs (over {HANG_LIMIT:?})");
                    std::process::exit(3);
                }
                std::thread::sleep(Duration::from_millis(50));
            }
        })
    };
    let mut tally = Tally::default();
    for case in from..from + cases {
        current.store(case, Ordering::SeqCst);
        std::fs::write(&path, mutant(seed, case)).expect("a writable scratch folder");
        match std::panic::catch_unwind(AssertUnwindSafe(|| read(&path))) {
            Ok(Outcome::Rejected(e)) => {
                if e.contains('\n') || !e.contains(&name) {
                    tally.bad_messages.push((case, e));
                }
                tally.rejected += 1;
            }
            Ok(Outcome::Same) => tally.same += 1,
            Ok(Outcome::Differ) => tally.differ += 1,
            Err(p) => {
                let message = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| (*s).to_string()))
                    .unwrap_or_default();
                tally.panicked.push((case, message));
            }
        }
    }
    done.store(true, Ordering::SeqCst);
    watchdog.join().expect("the watchdog ends");
    tally
}

/// A scratch folder for the mutants, in memory (`/dev/shm`) where there is one: on ext4 a file
/// rewritten in place (`O_TRUNC`) is flushed to disk when closed, which held the long mode to
/// 200 cases a second on a busy disk instead of about 25 000.
pub fn scratch_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("ffdkit-fuzz-")
        .tempdir_in("/dev/shm")
        .or_else(|_| tempfile::tempdir())
        .expect("a temporary folder")
}

/// The process's peak resident memory in kB (Linux; `None` elsewhere).
pub fn peak_memory_kb() -> Option<u64> {
    std::fs::read_to_string("/proc/self/status")
        .ok()?
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}
