//! A committed compaction's swap: the log that lists its new parts and the old ones they
//! replace, and its completion, by the compaction itself or, if its writer died, by the next
//! holder of the dataset lock (recovery, `sweep status`).
//!
//! The swap (the new parts renamed into place, then the old ones out of sight, into the state
//! directory) is the one moment a reader listing the directory
//! can see a run twice: no set of files in one directory changes at once. It runs with nothing
//! else in between, in a [`Critical`] section that no signal cuts (only SIGKILL can), and its
//! length is measured and reported ([`super::compact::CompactReport::swap`]).

use std::path::Path;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::names;
use crate::error::SweepError;
use crate::parquet_io::{sync_dir, temp_name};
use crate::signals::Critical;

/// A log of a committed compaction.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct Log {
    /// (temporary name, final name) of each new part.
    pub(super) new: Vec<(String, String)>,
    /// The parts the new ones replace.
    pub(super) old: Vec<String>,
}

/// Completes the compaction of dataset `dir` logged at `log` (see the module docs), and returns
/// how long its swap took. Call it holding the lock.
pub fn complete(dir: &Path, log: &Path) -> Result<Duration, SweepError> {
    let state = names::state_dir(dir);
    let text = std::fs::read_to_string(log).map_err(SweepError::io(log))?;
    let l: Log = serde_json::from_str(&text)
        .map_err(|e| SweepError::dataset(dir, format!("{} is not a compaction log: {e}", log.display())))?;
    let swap = {
        let _uncut = Critical::enter();
        let start = Instant::now();
        for (tmp, name) in &l.new {
            let n = dir.join(name);
            match std::fs::rename(state.join(tmp), &n) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {} // renamed before a kill
                Err(e) => return Err(SweepError::io(&n)(e)),
            }
        }
        // Hidden first (a rename is several times faster than a removal of a written file),
        // removed after the swap.
        for old in &l.old {
            let (p, hidden) = (dir.join(old), state.join(temp_name(old)));
            match std::fs::rename(&p, &hidden) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(SweepError::io(&p)(e)),
            }
        }
        start.elapsed()
    };
    for old in &l.old {
        let p = state.join(temp_name(old));
        match std::fs::remove_file(&p) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(SweepError::io(&p)(e)),
        }
    }
    std::fs::remove_file(log).map_err(SweepError::io(log))?;
    sync_dir(dir)?;
    sync_dir(&state)?;
    Ok(swap)
}
