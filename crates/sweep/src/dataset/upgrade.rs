//! Datasets of the earlier layout, which kept the study, locks and journals inside `runs/`
//! (`_study.json`, `.lock`, `.writer-*.lock`, `.journal-*.jsonl`), moved to the present one
//! ([`super::names`]) the first time any command opens them.
//!
//! A finished dataset (parts, `_study.json` and `.lock` only) is moved under its old lock: the
//! study is renamed into the new state directory, then the old lock removed. One that holds
//! files of an unfinished writer is refused, naming them: their writer (or its `--resume`)
//! belongs to the version that wrote them.

use std::fs::{File, TryLockError};
use std::path::Path;

use super::files::list;
use super::names;
use crate::error::SweepError;
use crate::parquet_io::sync_dir;

/// Moves dataset `dir` to the present layout if it is of the earlier one (see the module docs).
pub fn upgrade(dir: &Path) -> Result<(), SweepError> {
    if !dir.join(names::OLD_STUDY).exists() {
        return Ok(());
    }
    let unfinished: Vec<String> =
        list(dir)?.into_iter().filter(|n| n.starts_with('.') && n != names::OLD_LOCK).collect();
    if !unfinished.is_empty() {
        return Err(SweepError::dataset(
            dir,
            format!(
                "is of the earlier layout (study and locks inside runs/) and holds files of an unfinished writer ({}); finish it with the wiper-jump that wrote it (`sweep run --resume`), then open it again",
                unfinished.join(", ")
            ),
        ));
    }
    let old_lock = dir.join(names::OLD_LOCK);
    let lock = File::options().create(true).truncate(false).read(true).write(true).open(&old_lock);
    let lock = lock.map_err(SweepError::io(&old_lock))?;
    match lock.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            return Err(SweepError::dataset(
                dir,
                "is of the earlier layout and in use by an earlier wiper-jump (its .lock is held); open it again when that has finished",
            ));
        }
        Err(TryLockError::Error(e)) => return Err(SweepError::io(&old_lock)(e)),
    }
    // Again under the lock: another process may have moved it meanwhile.
    let old_study = dir.join(names::OLD_STUDY);
    if old_study.exists() {
        let state = names::state_dir(dir);
        std::fs::create_dir_all(&state).map_err(SweepError::io(&state))?;
        let study = state.join(names::STUDY);
        std::fs::rename(&old_study, &study).map_err(SweepError::io(&study))?;
        sync_dir(&state)?;
    }
    match std::fs::remove_file(&old_lock) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(SweepError::io(&old_lock)(e)),
    }
    sync_dir(dir)
}
