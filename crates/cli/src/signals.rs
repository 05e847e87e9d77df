//! Ctrl-C (SIGINT) and SIGTERM: a long command checks a flag between its stages (and the
//! assembly's solver after every step) and stops cleanly, removing what it had half-written;
//! an interrupted run exits with 130, the shell's code for a SIGINT.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// The error of a command that stopped on a signal (exit code 130).
#[derive(Debug, thiserror::Error)]
#[error("interrupted")]
pub(crate) struct Interrupted;

/// Exit code of an interrupted command.
pub(crate) const EXIT_INTERRUPTED: u8 = 130;

/// The process's stop flag, set by SIGINT or SIGTERM; the handler is installed on first use
/// (one per process, shared by every command the demo runs).
pub(crate) fn stop_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = Arc::clone(&flag);
        // Without a handler (a second one cannot be installed) a signal just ends the process.
        let _ = ctrlc::set_handler(move || f.store(true, Ordering::SeqCst));
        flag
    })
    .clone()
}

/// `Err(Interrupted)` once a signal has arrived.
pub(crate) fn check(flag: &AtomicBool) -> anyhow::Result<()> {
    if flag.load(Ordering::SeqCst) {
        return Err(Interrupted.into());
    }
    Ok(())
}
