//! The readers of the fuzz corpus, by `--format` name: the geometry formats through
//! `ffdkit_geom::io::read`, the project file through `Project::load` (its mutants sit in a copy
//! of the fixture project, so the files it names exist), the pairs CSV through
//! `read_pairs_csv` and a ruled surface's JSON as `ffdkit deform` reads its `--ruled` and its
//! `--target` (against the seed's surface). Shared by `fuzz_project.rs` and the long mode (`examples/fuzz.rs`).

use std::path::{Path, PathBuf};

use ffdkit_rsffd::deform::DeformedModel;
use ffdkit_rsffd::file::RuledSurfaceFile;
use ffdkit_rsffd::project::{Project, read_pairs_csv};
use ffdkit_rsffd::ruled::RuledSurface;

use super::fuzz::{GEOMETRY_SEEDS, Outcome, PROJECT_SEEDS, Seed};

/// The geometry crate's folder, which the seeds' paths are relative to.
pub fn geom_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../geom")
}

/// The seed of `format`.
pub fn seed(format: &str) -> Option<Seed> {
    GEOMETRY_SEEDS
        .iter()
        .chain(PROJECT_SEEDS)
        .find(|s| s.format == format)
        .copied()
}

/// Copies the fixture project's clouds and pairs into `dir`, where project mutants are written.
pub fn prepare(dir: &Path) {
    let project = geom_dir().join("../rsffd/tests/fixtures/project");
    for sub in ["components", "flat", "pairs"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
        for f in std::fs::read_dir(project.join(sub)).unwrap() {
            let f = f.unwrap();
            std::fs::copy(f.path(), dir.join(sub).join(f.file_name())).unwrap();
        }
    }
}

/// A JSON file read as `ffdkit deform` reads `--ruled` and `--target`: the error prefixed with
/// the file, as the command's context does, and on one line as the command prints it (serde
/// quotes a bad value verbatim, line breaks included).
fn json<T: serde::de::DeserializeOwned>(p: &Path) -> Result<T, String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", p.display()).replace('\n', " ");
    let text = std::fs::read_to_string(p).map_err(|e| fail(&e))?;
    serde_json::from_str(&text).map_err(|e| fail(&e))
}

/// The reader of `seed`'s format; `original` is what it makes of the seed itself.
pub fn reader(seed: Seed, original: &Path) -> impl FnMut(&Path) -> Outcome {
    type Read = fn(&Path) -> Result<String, String>;
    let read: Read = match seed.format {
        "toml" => |p| {
            Project::load(p)
                .map(|pr| format!("{:?}{:?}", pr.parameters, pr.correspondences))
                .map_err(|e| e.to_string())
        },
        "csv" => |p| {
            read_pairs_csv(p)
                .map(|pairs| format!("{pairs:?}"))
                .map_err(|e| e.to_string())
        },
        "ruled-json" => |p| json::<RuledSurface>(p).map(|r| format!("{r:?}")),
        "target-json" => |p| {
            let rest: RuledSurface = json(&geom_dir().join("tests/fixtures/fuzz/seed_ruled.json"))
                .expect("the seed reads");
            let target: RuledSurfaceFile = json(p)?;
            let params = rest
                .params_from_file(&target)
                .map_err(|e| format!("{}: {e}", p.display()))?;
            let model =
                DeformedModel::new(&rest, &params).map_err(|e| format!("{}: {e}", p.display()))?;
            Ok(format!("{:?}", model.length()))
        },
        _ => |p| {
            ffdkit_geom::io::read(p)
                .map(|g| format!("{:?}", g.cloud.positions))
                .map_err(|e| e.to_string())
        },
    };
    let expected = read(original).expect("the seed reads");
    move |p| match read(p) {
        Err(e) => Outcome::Rejected(e),
        Ok(r) if r == expected => Outcome::Same,
        Ok(_) => Outcome::Differ,
    }
}
