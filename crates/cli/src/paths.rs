//! The one rule every subcommand follows for its outputs: an output is never an input, never
//! lies inside an output folder that holds an input, and no two outputs are the same file.
//! Checked before any work, by file identity (device and inode, so hard links and other
//! spellings of a path are caught), not by name.

use std::path::{Component, Path, PathBuf};

use anyhow::bail;

/// What a command will write: a file, or a folder it fills (and may replace as a whole).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Output<'a> {
    /// A file, and the option that names it (`--out`).
    File(&'a Path, &'a str),
    /// A folder, and the option that names it.
    Dir(&'a Path, &'a str),
}

impl Output<'_> {
    /// The file or folder.
    pub(crate) fn path(&self) -> &Path {
        match self {
            Output::File(p, _) | Output::Dir(p, _) => p,
        }
    }

    fn option(&self) -> &str {
        match self {
            Output::File(_, o) | Output::Dir(_, o) => o,
        }
    }
}

/// `(device, inode)` of an existing file (Unix), for identity tests across links.
#[cfg(unix)]
fn identity(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(path: &Path) -> Option<PathBuf> {
    path.canonicalize().ok()
}

/// True when `a` and `b` name the same existing file; false when either does not exist.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    match (identity(a), identity(b)) {
        (Some(a), Some(b)) => a == b,
        _ => false,
    }
}

/// `path` made absolute with every existing part resolved (links, `..`) and the part that does
/// not exist yet appended as written (`.` and `..` folded).
fn resolve(path: &Path) -> PathBuf {
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .unwrap_or_else(|_| PathBuf::from("/"))
            .join(path)
    };
    let mut existing = absolute.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(real) = existing.canonicalize() {
            let mut out = real;
            for part in rest.iter().rev() {
                match part {
                    Component::ParentDir => {
                        out.pop();
                    }
                    Component::CurDir => {}
                    other => out.push(other.as_os_str()),
                }
            }
            return out;
        }
        match (existing.parent(), existing.components().next_back()) {
            (Some(parent), Some(last)) => {
                rest.push(last);
                existing = parent;
            }
            _ => return absolute,
        }
    }
}

/// Checks `outputs` against `inputs` and each other (module documentation), before any work.
/// The error names both paths and the option to change, e.g.
/// `OUT: refusing to overwrite the input IN; choose another --out`.
pub(crate) fn check_outputs(inputs: &[&Path], outputs: &[Output<'_>]) -> anyhow::Result<()> {
    for (i, out) in outputs.iter().enumerate() {
        let path = out.path();
        for input in inputs {
            match out {
                Output::File(..) if same_file(input, path) => bail!(
                    "{}: refusing to overwrite the input {}; choose another {}",
                    path.display(),
                    input.display(),
                    out.option()
                ),
                Output::Dir(..) if input.exists() && resolve(input).starts_with(resolve(path)) => {
                    bail!(
                        "{}: refusing to write into a folder that holds the input {}; choose \
                         another {}",
                        path.display(),
                        input.display(),
                        out.option()
                    )
                }
                _ => {}
            }
        }
        for other in &outputs[..i] {
            let (a, b) = (resolve(path), resolve(other.path()));
            let clash = match (out, other) {
                (Output::File(..), Output::File(..)) => a == b,
                (Output::File(..), Output::Dir(..)) => a.starts_with(&b) && a != b,
                (Output::Dir(..), Output::File(..)) => b.starts_with(&a),
                (Output::Dir(..), Output::Dir(..)) => a.starts_with(&b) || b.starts_with(&a),
            };
            if clash || same_file(path, other.path()) {
                bail!(
                    "{}: given as both {} and {} ({}); choose different outputs",
                    path.display(),
                    other.option(),
                    out.option(),
                    other.path().display()
                );
            }
        }
    }
    Ok(())
}

/// [`check_outputs`] for one output file: refuses to write `output` when it is one of `inputs`.
/// `what` names the option to change, e.g. `--out`.
pub(crate) fn refuse_input_as_output(
    output: &Path,
    inputs: &[&Path],
    what: &str,
) -> anyhow::Result<()> {
    check_outputs(inputs, &[Output::File(output, what)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_that_is_an_input_by_any_name_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.ply");
        std::fs::write(&input, b"x").unwrap();
        let link = dir.path().join("link.ply");
        std::fs::hard_link(&input, &link).unwrap();
        let dotted = dir.path().join("sub/../in.ply");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        for out in [&input, &link, &dotted] {
            let e = check_outputs(&[&input], &[Output::File(out, "--out")]).unwrap_err();
            assert!(e.to_string().contains("refusing to overwrite"), "{e}");
        }
        let fresh = dir.path().join("out.ply");
        check_outputs(&[&input], &[Output::File(&fresh, "--out")]).unwrap();
    }

    #[test]
    fn a_folder_holding_an_input_is_refused_however_it_is_spelled() {
        let dir = tempfile::tempdir().unwrap();
        let nested = dir.path().join("p/components");
        std::fs::create_dir_all(&nested).unwrap();
        let input = nested.join("a.ply");
        std::fs::write(&input, b"x").unwrap();
        for out in [
            dir.path().join("p"),
            dir.path().join("p/components"),
            dir.path().join("p/components/../."),
            dir.path().to_path_buf(),
        ] {
            let e = check_outputs(&[&input], &[Output::Dir(&out, "--out")]).unwrap_err();
            assert!(e.to_string().contains("holds the input"), "{e}");
        }
        let beside = dir.path().join("run");
        check_outputs(&[&input], &[Output::Dir(&beside, "--out")]).unwrap();
        // A folder that does not exist yet under one that does not hold the input.
        let deeper = dir.path().join("runs/new/run1");
        check_outputs(&[&input], &[Output::Dir(&deeper, "--out")]).unwrap();
    }

    #[test]
    fn two_outputs_that_are_one_file_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("o.ply");
        let b = dir.path().join("./o.ply");
        let e = check_outputs(
            &[],
            &[Output::File(&a, "--out"), Output::File(&b, "--ruled-out")],
        )
        .unwrap_err();
        assert!(e.to_string().contains("both --out and --ruled-out"), "{e}");
        let run = dir.path().join("run");
        let inside = run.join("x.json");
        assert!(
            check_outputs(
                &[],
                &[Output::Dir(&run, "--out"), Output::File(&inside, "--json")]
            )
            .is_err()
        );
    }
}
