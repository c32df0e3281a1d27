//! What a signal asks of this process, and the sections it must not cut.
//!
//! The binary's handler calls [`interrupt`]: lock waits then give up at once, and commands stop
//! (their own stop flags). A section that readers must never see half-done (the swap of a
//! compaction's parts) runs inside [`Critical`]; an exit forced by a signal waits for it with
//! [`exit_after_critical`]. Only SIGKILL (or power loss) can cut one. A file being written
//! under a temporary name outside a dataset's state directory (a trace) is registered with
//! [`track_temp`], and a forced exit removes it.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Registers a temporary file that a forced exit removes.
pub fn track_temp(path: &Path) {
    TEMPS.lock().unwrap_or_else(|e| e.into_inner()).push(path.to_path_buf());
}

/// Forgets a temporary file (renamed into place, or removed).
pub fn untrack_temp(path: &Path) {
    TEMPS.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| p != path);
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static CRITICAL: AtomicUsize = AtomicUsize::new(0);
static EXITING: AtomicBool = AtomicBool::new(false);

/// Records an interrupt; returns whether one came before.
pub fn interrupt() -> bool {
    INTERRUPTED.swap(true, Ordering::SeqCst)
}

/// Whether the process was interrupted.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// A section that an exit forced by a signal waits for; ends when dropped.
pub struct Critical(());

impl Critical {
    pub fn enter() -> Critical {
        CRITICAL.fetch_add(1, Ordering::SeqCst);
        if EXITING.load(Ordering::SeqCst) {
            // The process exits: no section starts any more.
            CRITICAL.fetch_sub(1, Ordering::SeqCst);
            loop {
                std::thread::park();
            }
        }
        Critical(())
    }
}

impl Drop for Critical {
    fn drop(&mut self) {
        CRITICAL.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Exits with `code` once no critical section runs (they last microseconds to milliseconds);
/// none starts after this is called.
pub fn exit_after_critical(code: i32) -> ! {
    EXITING.store(true, Ordering::SeqCst);
    while CRITICAL.load(Ordering::SeqCst) > 0 {
        std::thread::sleep(Duration::from_micros(200));
    }
    for p in TEMPS.lock().unwrap_or_else(|e| e.into_inner()).iter() {
        let _ = std::fs::remove_file(p);
    }
    std::process::exit(code)
}
