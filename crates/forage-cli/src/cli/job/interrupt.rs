//! Ctrl-C: the first SIGINT asks the job to stop (workers check [`requested`] between runs and
//! between steps); a second one ends the process at once. The library never sees signals: it
//! is handed a "keep going" check.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// The exit code of a job stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub const EXIT_CODE: u8 = 130;

/// Installs the handler. Failing to install it is not fatal: the job then cannot be stopped
/// cleanly, only killed, which leaves at most temporary files.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        if REQUESTED.swap(true, Ordering::SeqCst) {
            // A second Ctrl-C: the user does not want to wait for a clean stop.
            eprintln!("forage: interrupted again; stopping now (only temporary files are left)");
            std::process::exit(i32::from(EXIT_CODE));
        }
        eprintln!("forage: interrupted; stopping the runs in progress (Ctrl-C again to stop at once)");
    });
}

/// Whether Ctrl-C was pressed.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Whether a job should go on: the `keep_going` check that every runner and writer is handed.
pub fn keep_going() -> bool {
    !requested()
}

/// A job that Ctrl-C stopped before it finished: exit code 130; the message says what was
/// kept and how to go on.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);
