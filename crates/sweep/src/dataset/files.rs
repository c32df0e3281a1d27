//! What a dataset directory holds: its names, its part files, its state files, and which of a
//! set of runs its parts store.

use std::collections::HashSet;
use std::path::Path;

use super::names;
use crate::error::SweepError;
use crate::id::RunId;
use crate::parquet_io::read_ids;

/// The names in a directory (empty if it does not exist), sorted.
pub fn list(dir: &Path) -> Result<Vec<String>, SweepError> {
    let rd = match std::fs::read_dir(dir) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(SweepError::io(dir)(e)),
    };
    let mut v = Vec::new();
    for e in rd {
        let e = e.map_err(SweepError::io(dir))?;
        if let Some(n) = e.file_name().to_str() {
            v.push(n.to_string());
        }
    }
    v.sort();
    Ok(v)
}

/// The part files of a dataset directory, sorted by name.
pub fn parts(dir: &Path) -> Result<Vec<String>, SweepError> {
    Ok(list(dir)?.into_iter().filter(|n| names::is_part(n)).collect())
}

/// The files in the state directory of dataset directory `dir`, sorted by name.
pub fn state_files(dir: &Path) -> Result<Vec<String>, SweepError> {
    list(&names::state_dir(dir))
}

/// The ids among `wanted` that the parts of `dir` (other than those `skip` names) hold; each
/// part must be of the study with fingerprint `study`.
pub fn stored_among(
    dir: &Path,
    study: &str,
    wanted: &HashSet<RunId>,
    skip: impl Fn(&str) -> bool,
) -> Result<HashSet<RunId>, SweepError> {
    let mut found = HashSet::new();
    if wanted.is_empty() {
        return Ok(found);
    }
    for p in parts(dir)?.iter().filter(|p| !skip(p)) {
        found.extend(read_ids(&dir.join(p), study)?.into_iter().filter(|id| wanted.contains(id)));
    }
    Ok(found)
}
