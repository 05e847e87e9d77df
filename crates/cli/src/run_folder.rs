//! Run folders written as a whole: a command fills a hidden temporary sibling of its output
//! folder and renames it into place only when everything is written, replacing an earlier run
//! of the same name only then. A failure, a full disk or an interrupt leaves the earlier run as
//! it was and no half-written folder behind (the temporary folder is removed when dropped).

use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// A run folder being written (module documentation).
#[derive(Debug)]
pub(crate) struct RunFolder {
    target: PathBuf,
    tmp: tempfile::TempDir,
}

/// The folder `path` lives in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A hidden name beside `target`: `.NAME.ffdkit-WHAT-`.
fn prefix(target: &Path, what: &str) -> String {
    let name = target
        .file_name()
        .map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
    format!(".{name}.ffdkit-{what}-")
}

/// Flushes every file under `dir` and `dir` itself to disk.
fn sync_tree(dir: &Path) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            sync_tree(&path)?;
        } else {
            File::open(&path)?.sync_all()?;
        }
    }
    File::open(dir)?.sync_all()
}

impl RunFolder {
    /// Starts writing the run folder `target`: creates its parent if needed and the temporary
    /// sibling, which proves the place writable before any work. An existing `target` is
    /// replaced at the end only when it is empty or an earlier run of the same kind, one that
    /// holds the file `marker` (`report.json`, `project.toml`); anything else is refused here.
    pub(crate) fn create(target: &Path, marker: &str) -> anyhow::Result<RunFolder> {
        if target.exists() && !target.is_dir() {
            bail!(
                "{}: exists and is not a folder; choose another output folder",
                target.display()
            );
        }
        let empty = std::fs::read_dir(target).map_or(true, |mut d| d.next().is_none());
        if target.is_dir() && !empty && !target.join(marker).is_file() {
            bail!(
                "{}: exists and is not an earlier ffdkit run (it has no {marker}), so it is not \
                 replaced; choose a new or empty folder",
                target.display()
            );
        }
        let parent = parent_of(target);
        std::fs::create_dir_all(parent)
            .with_context(|| format!("{}: cannot create", parent.display()))?;
        let tmp = tempfile::Builder::new()
            .prefix(&prefix(target, "new"))
            .tempdir_in(parent)
            .with_context(|| format!("{}: cannot write here", parent.display()))?;
        // Removed by the signal handler if the command is ended mid-way (a folder dropped
        // without commit removes itself, and removing it again is then a no-op).
        crate::signals::register_temp(tmp.path());
        Ok(RunFolder {
            target: target.to_path_buf(),
            tmp,
        })
    }

    /// Where the run's files go until [`RunFolder::commit`].
    pub(crate) fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// Flushes the written files to disk and renames the folder into place, replacing an
    /// existing run folder of that name.
    pub(crate) fn commit(self) -> anyhow::Result<PathBuf> {
        let target = self.target.clone();
        let fail = |e: std::io::Error| anyhow::anyhow!("{}: cannot write: {e}", target.display());
        sync_tree(self.tmp.path()).map_err(fail)?;
        let old = if target.exists() {
            let old = tempfile::Builder::new()
                .prefix(&prefix(&target, "old"))
                .tempdir_in(parent_of(&target))
                .map_err(fail)?;
            let old = old.keep();
            std::fs::remove_dir(&old).map_err(fail)?;
            std::fs::rename(&target, &old).map_err(fail)?;
            Some(old)
        } else {
            None
        };
        let tmp = self.tmp.keep();
        crate::signals::unregister_temp(&tmp);
        if let Err(e) = std::fs::rename(&tmp, &target) {
            if let Some(old) = &old {
                let _ = std::fs::rename(old, &target);
            }
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(fail(e));
        }
        if let Some(old) = old {
            std::fs::remove_dir_all(&old).map_err(fail)?;
        }
        if let Ok(dir) = File::open(parent_of(&target)) {
            let _ = dir.sync_all();
        }
        Ok(target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dropped_run_leaves_the_old_one_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("run");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("report.json"), b"old").unwrap();
        {
            let run = RunFolder::create(&target, "report.json").unwrap();
            std::fs::write(run.path().join("report.json"), b"new").unwrap();
        }
        assert_eq!(std::fs::read(target.join("report.json")).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_committed_run_replaces_the_old_one_whole() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("run");
        std::fs::create_dir_all(target.join("components")).unwrap();
        std::fs::write(target.join("components/stale.ply"), b"old").unwrap();
        std::fs::write(target.join("report.json"), b"old").unwrap();
        let run = RunFolder::create(&target, "report.json").unwrap();
        std::fs::create_dir(run.path().join("components")).unwrap();
        std::fs::write(run.path().join("components/a.ply"), b"new").unwrap();
        assert_eq!(run.commit().unwrap(), target);
        assert!(!target.join("components/stale.ply").exists());
        assert_eq!(
            std::fs::read(target.join("components/a.ply")).unwrap(),
            b"new"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_file_in_the_way_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("run");
        std::fs::write(&target, b"x").unwrap();
        assert!(RunFolder::create(&target, "report.json").is_err());
    }

    #[test]
    fn a_folder_that_is_not_an_earlier_run_is_not_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("photos");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("holiday.jpg"), b"x").unwrap();
        let e = RunFolder::create(&target, "report.json").unwrap_err();
        assert!(e.to_string().contains("not an earlier ffdkit run"), "{e}");
        let empty = dir.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        RunFolder::create(&empty, "report.json").unwrap();
    }
}
