//! Ctrl-C (SIGINT) and SIGTERM, for every command: the handler is installed before any command
//! runs ([`install`]). A long command that polls ([`stop_flag`], the assembly between its stages
//! and after every solver step) stops cleanly at the next check, removing what it had
//! half-written; any other command is ended by the handler itself, which first removes the
//! temporary files and folders it was writing ([`register_temp`], and on Linux every open
//! `.ffdkit-*.tmp` file of the process: the atomic writes of the file formats). An interrupted
//! run exits with 130, the shell's code for a SIGINT.

use std::ops::Deref;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// The error of a command that stopped on a signal (exit code 130).
#[derive(Debug, thiserror::Error)]
#[error("interrupted")]
pub(crate) struct Interrupted;

/// Exit code of an interrupted command.
pub(crate) const EXIT_INTERRUPTED: u8 = 130;

/// The process's stop flag, set by SIGINT or SIGTERM.
fn flag() -> &'static Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

/// How many [`Stop`] guards are alive: while any is, a signal only sets the flag.
static POLLING: AtomicUsize = AtomicUsize::new(0);

/// Temporary files and folders being written, removed by the handler on a signal.
static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// How many signals have arrived.
static RECEIVED: AtomicUsize = AtomicUsize::new(0);

/// Held by the handler while it decides whether to end the process, and by [`stop_flag`] while
/// it starts a guard: a signal either ends the process before the guard exists or only sets the
/// flag once it does, never both at once (a rename half done by a guarded section).
static DECIDING: Mutex<()> = Mutex::new(());

/// Installs the SIGINT/SIGTERM handler (once per process; a second call does nothing).
pub(crate) fn install() {
    static INSTALLED: OnceLock<()> = OnceLock::new();
    INSTALLED.get_or_init(|| {
        let f = Arc::clone(flag());
        // Without a handler (one cannot be installed) a signal just ends the process.
        let _ = ctrlc::set_handler(move || {
            let _deciding = DECIDING.lock();
            RECEIVED.fetch_add(1, Ordering::SeqCst);
            f.store(true, Ordering::SeqCst);
            if POLLING.load(Ordering::SeqCst) == 0 {
                remove_temps();
                eprintln!("ffdkit: interrupted");
                std::process::exit(i32::from(EXIT_INTERRUPTED));
            }
        });
    });
}

/// How many times the handler tries to remove a temporary folder that is still being written.
const REMOVE_TRIES: usize = 16;

/// Removes every registered temporary path and the process's open `.ffdkit-*.tmp` files.
fn remove_temps() {
    let temps = TEMPS.lock().map(|t| t.clone()).unwrap_or_default();
    for path in temps {
        // The command goes on writing while the handler runs: a file it creates in a folder
        // after `remove_dir_all` listed it makes the last `rmdir` fail, so try again (each pass
        // removes what it listed).
        for _ in 0..REMOVE_TRIES {
            let _ = if path.is_dir() {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
            if std::fs::symlink_metadata(&path).is_err() {
                break;
            }
        }
    }
    // The file formats' atomic writes (`write_atomic`) hold their temporary file open: find
    // them among the process's descriptors, so that no other process's files are touched.
    if let Ok(fds) = std::fs::read_dir("/proc/self/fd") {
        for fd in fds.flatten() {
            let Ok(target) = std::fs::read_link(fd.path()) else {
                continue;
            };
            let ours = target
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| {
                    n.starts_with(".ffdkit-") && n.ends_with(".tmp") && !n.contains('/')
                });
            if ours {
                let _ = std::fs::remove_file(&target);
            }
        }
    }
}

/// Registers `path` (a temporary file or folder) for removal on a signal.
pub(crate) fn register_temp(path: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.push(path.to_path_buf());
    }
}

/// Forgets `path` once it is renamed into place or removed.
pub(crate) fn unregister_temp(path: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.retain(|p| p != path);
    }
}

/// The stop flag of a command that polls it; while the guard lives a signal only sets the flag
/// and the command stops at its next [`check`].
pub(crate) struct Stop(Arc<AtomicBool>);

impl Deref for Stop {
    type Target = AtomicBool;
    fn deref(&self) -> &AtomicBool {
        &self.0
    }
}

impl Drop for Stop {
    fn drop(&mut self) {
        POLLING.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The process's stop flag, for a command that polls it (module documentation).
pub(crate) fn stop_flag() -> Stop {
    install();
    let _deciding = DECIDING.lock();
    POLLING.fetch_add(1, Ordering::SeqCst);
    Stop(Arc::clone(flag()))
}

/// How many SIGINT/SIGTERM have arrived so far (to tell a signal after a point from one before).
pub(crate) fn received() -> usize {
    RECEIVED.load(Ordering::SeqCst)
}

/// Whether a signal has arrived, once a handler that is removing the temporary files is done
/// (it then ends the process itself): a command that fails meanwhile (its files removed under
/// it) is reported as interrupted, not as that failure.
pub(crate) fn interrupted() -> bool {
    let _deciding = DECIDING.lock();
    received() > 0
}

/// `Err(Interrupted)` when a signal has arrived since [`received`] returned `before`.
pub(crate) fn check_since(before: usize) -> anyhow::Result<()> {
    if received() > before {
        return Err(Interrupted.into());
    }
    Ok(())
}

/// `Err(Interrupted)` once a signal has arrived.
pub(crate) fn check(flag: &AtomicBool) -> anyhow::Result<()> {
    if flag.load(Ordering::SeqCst) {
        return Err(Interrupted.into());
    }
    Ok(())
}
