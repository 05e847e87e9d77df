//! Run folders written as a whole: a command fills a hidden temporary sibling of its output
//! folder and renames it into place only when everything is written, replacing an earlier run
//! of the same name only then. A failure, a full disk or an interrupt leaves the earlier run as
//! it was and no half-written folder behind (the temporary folder is removed when dropped).
//! [`FileSet`] does the same for loose files written side by side (`vdm`'s model and its side
//! files, `flatten`'s two outputs). A signal during the final renames is held until they are
//! done, and the command then ends as interrupted with its outputs complete.

use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// The file that marks a folder as an ffdkit run and names its kind (the only thing that lets a
/// later run replace it).
pub(crate) const MARKER: &str = ".ffdkit-run";

/// The contents of [`MARKER`] for a run of `kind`.
fn marker_text(kind: &str) -> String {
    format!("ffdkit {kind}\n")
}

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

/// A hidden temporary folder beside `target` (its parent created if need be), registered with
/// the signal handler so an interrupt removes it (a folder dropped without commit removes
/// itself, and removing it again is then a no-op).
fn stage_beside(target: &Path) -> anyhow::Result<tempfile::TempDir> {
    let parent = parent_of(target);
    std::fs::create_dir_all(parent)
        .with_context(|| format!("{}: cannot create", parent.display()))?;
    // Created and registered with a signal held off, so that no signal ends the process
    // between the two (leaving the folder behind); one that came meanwhile stops the command
    // here, the folder removed as `tmp` drops.
    let held = crate::signals::stop_flag();
    let before = crate::signals::received();
    let tmp = tempfile::Builder::new()
        .prefix(&prefix(target, "new"))
        .tempdir_in(parent)
        .with_context(|| format!("{}: cannot write here", parent.display()))?;
    crate::signals::register_temp(tmp.path());
    drop(held);
    crate::signals::check_since(before)?;
    Ok(tmp)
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
    /// Starts writing the run folder `target` of `kind` (`assemble`, `synth`, …): creates its
    /// parent if needed and the temporary sibling, which proves the place writable before any
    /// work, and marks the run with the file [`MARKER`] naming its kind. An existing `target` is
    /// replaced at the end only when it is empty or an earlier run of the same kind (its marker
    /// names `kind`); anything else — a folder ffdkit did not write, such as a project's own
    /// `pairs/` of hand-picked pairs, even one holding files of the names a run writes — is
    /// refused here.
    pub(crate) fn create(target: &Path, kind: &str) -> anyhow::Result<RunFolder> {
        if target.exists() && !target.is_dir() {
            bail!(
                "{}: exists and is not a folder; choose another output folder",
                target.display()
            );
        }
        let empty = std::fs::read_dir(target).map_or(true, |mut d| d.next().is_none());
        let mark = marker_text(kind);
        if target.is_dir()
            && !empty
            && std::fs::read_to_string(target.join(MARKER)).ok().as_deref() != Some(mark.as_str())
        {
            bail!(
                "{}: exists and is not an earlier ffdkit {kind} run (it has no {MARKER} naming \
                 one), so it is not replaced; choose a new or empty folder",
                target.display()
            );
        }
        let tmp = stage_beside(target)?;
        let marker = tmp.path().join(MARKER);
        std::fs::write(&marker, mark)
            .with_context(|| format!("{}: cannot write", marker.display()))?;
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
    /// existing run folder of that name. A signal during the renames ends the command as
    /// interrupted (`Err(Interrupted)`) once the folder is in place.
    pub(crate) fn commit(self) -> anyhow::Result<PathBuf> {
        let held = crate::signals::stop_flag();
        let before = crate::signals::received();
        let target = self.place()?;
        drop(held);
        crate::signals::check_since(before)?;
        Ok(target)
    }

    /// The renames of [`RunFolder::commit`].
    fn place(self) -> anyhow::Result<PathBuf> {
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

/// Files written as a set (module documentation): each is written to the path
/// [`FileSet::path`] gives, in a hidden folder beside it, and all are renamed into place by
/// [`FileSet::commit`]; dropped without a commit, nothing of them is left and every earlier file
/// of those names is as it was.
#[derive(Debug)]
pub(crate) struct FileSet {
    /// The files to write, each with the staging folder (an index into `stages`) it waits in.
    files: Vec<(PathBuf, usize)>,
    /// One staging folder per folder the files go to (a rename never crosses file systems).
    stages: Vec<(PathBuf, tempfile::TempDir)>,
}

impl FileSet {
    /// Starts writing `targets` (distinct files, checked by [`crate::paths::check_outputs`]):
    /// creates their folders if needed and a staging folder in each, which proves them
    /// writable before any work. A target that is an existing folder is refused.
    pub(crate) fn create(targets: &[&Path]) -> anyhow::Result<FileSet> {
        let mut set = FileSet {
            files: Vec::new(),
            stages: Vec::new(),
        };
        for &target in targets {
            if target.is_dir() || target.file_name().is_none() {
                bail!("{}: is a folder; name a file to write", target.display());
            }
            let parent = parent_of(target);
            let stage = match set.stages.iter().position(|(p, _)| p == parent) {
                Some(i) => i,
                None => {
                    let tmp = stage_beside(target)?;
                    set.stages.push((parent.to_path_buf(), tmp));
                    set.stages.len() - 1
                }
            };
            set.files.push((target.to_path_buf(), stage));
        }
        Ok(set)
    }

    /// Where `target` (one of those given to [`FileSet::create`]) is written until the commit:
    /// a file of the same name in its staging folder.
    pub(crate) fn path(&self, target: &Path) -> PathBuf {
        let (file, stage) = self
            .files
            .iter()
            .find(|(f, _)| f == target)
            .expect("a file of the set");
        self.stages[*stage]
            .1
            .path()
            .join(file.file_name().expect("files have names"))
    }

    /// Flushes every file of the set to disk and renames them into place, replacing earlier
    /// files of those names. If a rename fails, those already made are undone (every earlier
    /// file restored). A signal during the renames ends the command as interrupted
    /// (`Err(Interrupted)`) once all are in place.
    pub(crate) fn commit(self) -> anyhow::Result<()> {
        let held = crate::signals::stop_flag();
        let before = crate::signals::received();
        self.place()?;
        drop(held);
        crate::signals::check_since(before)
    }

    /// The renames of [`FileSet::commit`]: each earlier file is first hard-linked (or copied)
    /// into an `old` folder beside it, so that every target always holds either its earlier or
    /// its new content, and a failure puts the earlier ones back.
    fn place(self) -> anyhow::Result<()> {
        for (_, stage) in &self.stages {
            sync_tree(stage.path())
                .with_context(|| format!("{}: cannot write", stage.path().display()))?;
        }
        let mut olds = Vec::with_capacity(self.stages.len());
        for (parent, _) in &self.stages {
            let old = tempfile::Builder::new()
                .prefix(".ffdkit-old-")
                .tempdir_in(parent)
                .with_context(|| format!("{}: cannot write here", parent.display()))?;
            olds.push(old);
        }
        // Each target placed, with its earlier content's copy when it had one.
        let mut placed: Vec<(&Path, Option<PathBuf>)> = Vec::new();
        let mut outcome = Ok(());
        for (target, stage) in &self.files {
            let name = target.file_name().expect("files have names");
            let kept = olds[*stage].path().join(name);
            let step = || -> std::io::Result<Option<PathBuf>> {
                let earlier = if target.exists() {
                    if std::fs::hard_link(target, &kept).is_err() {
                        std::fs::copy(target, &kept)?;
                    }
                    Some(kept.clone())
                } else {
                    None
                };
                std::fs::rename(self.stages[*stage].1.path().join(name), target)?;
                Ok(earlier)
            };
            match step() {
                Ok(earlier) => placed.push((target, earlier)),
                Err(e) => {
                    outcome = Err(anyhow::anyhow!("{}: cannot write: {e}", target.display()));
                    break;
                }
            }
        }
        if outcome.is_err() {
            for (target, earlier) in placed.iter().rev() {
                let _ = match earlier {
                    Some(old) => std::fs::rename(old, target),
                    None => std::fs::remove_file(target),
                };
            }
        }
        for (parent, stage) in &self.stages {
            crate::signals::unregister_temp(stage.path());
            if let Ok(dir) = File::open(parent) {
                let _ = dir.sync_all();
            }
        }
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dropped_run_leaves_the_old_one_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let marker = marker_text("assemble");
        let target = folder_with(
            dir.path(),
            "run",
            &[("report.json", b"old"), (MARKER, marker.as_bytes())],
        );
        {
            let run = RunFolder::create(&target, "assemble").unwrap();
            std::fs::write(run.path().join("report.json"), b"new").unwrap();
        }
        assert_eq!(std::fs::read(target.join("report.json")).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_committed_run_replaces_the_old_one_whole() {
        let dir = tempfile::tempdir().unwrap();
        let marker = marker_text("assemble");
        let target = folder_with(
            dir.path(),
            "run",
            &[
                ("components/stale.ply", b"old"),
                ("report.json", b"old"),
                (MARKER, marker.as_bytes()),
            ],
        );
        let run = RunFolder::create(&target, "assemble").unwrap();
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
        assert!(RunFolder::create(&target, "assemble").is_err());
    }

    #[test]
    fn a_folder_that_is_not_an_earlier_run_is_not_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let target = folder_with(dir.path(), "photos", &[("holiday.jpg", b"x")]);
        let e = RunFolder::create(&target, "assemble").unwrap_err();
        assert!(
            e.to_string().contains("not an earlier ffdkit assemble run"),
            "{e}"
        );
        let empty = dir.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        RunFolder::create(&empty, "assemble").unwrap();
    }

    #[test]
    fn only_a_run_of_the_same_kind_is_replaced_whatever_files_it_holds() {
        let dir = tempfile::tempdir().unwrap();
        // A folder holding the very files a run writes, but not written by ffdkit.
        let target = folder_with(dir.path(), "pairs", &[("p01-p02.csv", b"hand-picked")]);
        let e = RunFolder::create(&target, "pairs propose").unwrap_err();
        assert!(
            e.to_string()
                .contains("not an earlier ffdkit pairs propose run"),
            "{e}"
        );
        // An earlier run, of this kind and of another.
        let run = RunFolder::create(&dir.path().join("run"), "assemble").unwrap();
        let run = run.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(run.join(MARKER)).unwrap(),
            "ffdkit assemble\n"
        );
        assert!(RunFolder::create(&run, "synth").is_err());
        RunFolder::create(&run, "assemble")
            .unwrap()
            .commit()
            .unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    /// The folder `root/name` holding `files` (paths within it, contents).
    fn folder_with(root: &Path, name: &str, files: &[(&str, &[u8])]) -> PathBuf {
        let folder = root.join(name);
        for (path, bytes) in files {
            let file = folder.join(path);
            std::fs::create_dir_all(file.parent().unwrap()).unwrap();
            std::fs::write(file, bytes).unwrap();
        }
        std::fs::create_dir_all(&folder).unwrap();
        folder
    }

    /// `dir`'s entries, sorted.
    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_file_set_replaces_its_files_together_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("m.obj"), dir.path().join("m.json"));
        let other = dir.path().join("sub/r.json");
        std::fs::write(&a, b"old a").unwrap();
        // Dropped without a commit: nothing new, the old file as it was.
        {
            let set = FileSet::create(&[&a, &b, &other]).unwrap();
            std::fs::write(set.path(&a), b"new a").unwrap();
            std::fs::write(set.path(&b), b"new b").unwrap();
        }
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert_eq!(entries(dir.path()), ["m.obj", "sub"]);
        assert!(entries(&dir.path().join("sub")).is_empty());
        // Committed: all three in place, nothing else left.
        let set = FileSet::create(&[&a, &b, &other]).unwrap();
        for (p, text) in [(&a, "new a"), (&b, "new b"), (&other, "new r")] {
            std::fs::write(set.path(p), text).unwrap();
        }
        set.commit().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        assert_eq!(std::fs::read(&b).unwrap(), b"new b");
        assert_eq!(std::fs::read(&other).unwrap(), b"new r");
        assert_eq!(entries(dir.path()), ["m.json", "m.obj", "sub"]);
        assert_eq!(entries(&dir.path().join("sub")), ["r.json"]);
    }

    #[test]
    fn a_rename_that_fails_puts_every_earlier_file_back() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b, c) = (
            dir.path().join("m.obj"),
            dir.path().join("m.json"),
            dir.path().join("m.png"),
        );
        std::fs::write(&a, b"old a").unwrap();
        let set = FileSet::create(&[&a, &b, &c]).unwrap();
        for p in [&a, &b, &c] {
            std::fs::write(set.path(p), b"new").unwrap();
        }
        // The third target becomes a non-empty folder after the check: its rename fails
        // after the first two are in place.
        std::fs::create_dir(&c).unwrap();
        std::fs::write(c.join("x"), b"x").unwrap();
        let e = set.commit().unwrap_err();
        assert!(e.to_string().contains("m.png: cannot write"), "{e}");
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert!(!b.exists());
        assert_eq!(entries(dir.path()), ["m.obj", "m.png"]);
    }

    #[test]
    fn a_file_set_refuses_a_folder_as_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let e = FileSet::create(&[dir.path()]).unwrap_err();
        assert!(e.to_string().contains("is a folder"), "{e}");
    }
}
