//! A committed compaction's swap: the log that lists its new parts and the old ones they
//! replace, and its completion, by the compaction itself or, if its writer died, by the next
//! holder of the dataset lock (recovery, `sweep status`).
//!
//! The new runs directory is assembled beside the old one, in the state directory (`next/`:
//! the new parts, and links to anything else the old directory holds), and the two are
//! exchanged in one `renameat2(RENAME_EXCHANGE)`: a reader listing the runs directory sees
//! the old parts or the new ones, never both, whenever the compaction is killed, SIGKILL
//! included. A reader that listed the old directory and opens a part after the exchange finds
//! it gone (and retries). Where the filesystem cannot exchange (not Linux, or no support), the
//! swap falls back to renaming the parts one by one, the one moment a listing can see a run
//! twice; it runs with nothing else in between, in a [`Critical`] section that no signal cuts.
//!
//! A swap is completed from any state it was killed in: before the exchange the runs directory
//! holds no new part, after it every new part and no old one.

use std::path::Path;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::files::list;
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

/// How a swap went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Swap {
    /// How long the swap itself took (the exchange, or the renames of the fallback).
    pub took: Duration,
    /// Whether the directories were exchanged at once (no reader could see a run twice).
    pub exchanged: bool,
}

/// The staging directory of a swap, in the state directory of `dir`.
fn next_dir(dir: &Path) -> std::path::PathBuf {
    names::state_dir(dir).join("next")
}

/// The errors of `renameat2(RENAME_EXCHANGE)` that mean it cannot be done here.
#[cfg(target_os = "linux")]
const CANNOT: [rustix::io::Errno; 6] = {
    use rustix::io::Errno;
    [Errno::INVAL, Errno::NOSYS, Errno::OPNOTSUPP, Errno::BUSY, Errno::XDEV, Errno::PERM]
};

/// Exchanges the directories `a` and `b` in one step; `Ok(false)` where the filesystem cannot.
fn exchange(a: &Path, b: &Path) -> Result<bool, SweepError> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
            Ok(()) => Ok(true),
            // No support, a runs directory in use as a working directory or mount point, or
            // another filesystem: the one-by-one swap.
            Err(e) if CANNOT.contains(&e) => Ok(false),
            Err(e) => Err(SweepError::io(b)(e.into())),
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (a, b);
        Ok(false)
    }
}

/// Renames `from` to `to`; one that is gone already (renamed before a kill) is fine.
fn rename_if_there(from: &Path, to: &Path) -> Result<(), SweepError> {
    match std::fs::rename(from, to) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::io(to)(e)),
        _ => Ok(()),
    }
}

/// Completes the compaction of dataset `dir` logged at `log` (see the module docs). Call it
/// holding the lock.
pub fn complete(dir: &Path, log: &Path) -> Result<Swap, SweepError> {
    let state = names::state_dir(dir);
    let text = std::fs::read_to_string(log).map_err(SweepError::io(log))?;
    let l: Log = serde_json::from_str(&text)
        .map_err(|e| SweepError::dataset(dir, format!("{} is not a compaction log: {e}", log.display())))?;
    let next = next_dir(dir);
    let in_dir = list(dir)?;
    let (new_in, old_in) = (l.new.iter().any(|(_, n)| in_dir.contains(n)), l.old.iter().any(|n| in_dir.contains(n)));
    let mut swap = Swap { took: Duration::ZERO, exchanged: true };
    if new_in && old_in {
        // Killed inside a swap without an exchange: it goes on the same way.
        let _uncut = Critical::enter();
        fallback(dir, &next, &l)?;
        swap.exchanged = false;
    } else if !new_in {
        // The new directory: the new parts, and links to whatever other files the old one holds.
        // Where it cannot be the old one's twin (a link, a subdirectory in it, an owner or group
        // this process cannot give), the parts are swapped one by one instead.
        let twin = stage(dir, &next, &l, &in_dir)?;
        let _uncut = Critical::enter();
        let start = Instant::now();
        swap.exchanged = twin && exchange(&next, dir)?;
        if !swap.exchanged {
            fallback(dir, &next, &l)?;
        }
        swap.took = start.elapsed();
    }
    // The old directory (now `next/`) or the hidden old parts go.
    if next.exists() {
        std::fs::remove_dir_all(&next).map_err(SweepError::io(&next))?;
    }
    for old in &l.old {
        let p = state.join(temp_name(old));
        match std::fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(SweepError::io(&p)(e)),
            _ => {}
        }
    }
    std::fs::remove_file(log).map_err(SweepError::io(log))?;
    sync_dir(dir)?;
    sync_dir(&state)?;
    Ok(swap)
}

/// Stages the new runs directory of `dir` in `next` ([`complete`]): whether it is the old one's
/// twin (its owner, group and permissions, every file), so that the two may be exchanged.
fn stage(dir: &Path, next: &Path, l: &Log, in_dir: &[String]) -> Result<bool, SweepError> {
    use std::os::unix::fs::MetadataExt;
    let state = names::state_dir(dir);
    std::fs::create_dir_all(next).map_err(SweepError::io(next))?;
    for (tmp, name) in &l.new {
        rename_if_there(&state.join(tmp), &next.join(name))?;
    }
    let old = std::fs::symlink_metadata(dir).map_err(SweepError::io(dir))?;
    let others: Vec<&String> = in_dir.iter().filter(|n| !l.old.contains(n)).collect();
    let plain = others.iter().all(|n| std::fs::symlink_metadata(dir.join(n)).is_ok_and(|m| m.is_file()));
    if old.file_type().is_symlink() || !plain {
        return Ok(false);
    }
    let new = std::fs::metadata(next).map_err(SweepError::io(next))?;
    if (new.uid(), new.gid()) != (old.uid(), old.gid())
        && std::os::unix::fs::chown(next, Some(old.uid()), Some(old.gid())).is_err()
    {
        return Ok(false);
    }
    std::fs::set_permissions(next, old.permissions()).map_err(SweepError::io(next))?;
    let staged = list(next)?;
    for name in others.into_iter().filter(|n| !staged.contains(n)) {
        std::fs::hard_link(dir.join(name), next.join(name)).map_err(SweepError::io(&next.join(name)))?;
    }
    sync_dir(next)?;
    Ok(true)
}

/// The swap without an exchange: the new parts renamed into place (from `next`, or from their
/// temporary names), then the old ones out of sight (a rename is several times faster than a
/// removal), removed afterwards.
fn fallback(dir: &Path, next: &Path, l: &Log) -> Result<(), SweepError> {
    let state = names::state_dir(dir);
    for (tmp, name) in &l.new {
        rename_if_there(&next.join(name), &dir.join(name))?;
        rename_if_there(&state.join(tmp), &dir.join(name))?;
    }
    for old in &l.old {
        rename_if_there(&dir.join(old), &state.join(temp_name(old)))?;
    }
    Ok(())
}
