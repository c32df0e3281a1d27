//! Why the workers stop starting runs: a signal, or the dataset writer failed.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why workers stop starting runs: a signal, or the writer failed.
#[derive(Debug, Default)]
pub struct Halt {
    pub signal: Arc<AtomicBool>,
    pub writer_failed: AtomicBool,
}

impl Halt {
    pub fn new(signal: Arc<AtomicBool>) -> Halt {
        Halt { signal, writer_failed: AtomicBool::new(false) }
    }
    pub fn halted(&self) -> bool {
        self.signal.load(Ordering::Relaxed) || self.writer_failed.load(Ordering::Relaxed)
    }
}
