//! Recovery, under the dataset lock: temporary files and compaction logs left by dead writers,
//! and the journals of writers whose lock shows them dead, turned into one part (runs already
//! stored are dropped). Live writers' journals are never touched.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use parquet::file::metadata::KeyValue;

use super::files::{state_files, stored_among};
use super::journal;
use super::lock::{self, Liveness};
use super::names::{self, Namer};
use crate::columns::RunRow;
use crate::error::SweepError;
use crate::parquet_io::{runs_batch_of, sync_dir, version_in, write_file_via};

/// What a recovery did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recovery {
    /// Runs recovered from journals into a part.
    pub rows: usize,
    /// Journals recovered, of how many dead writers.
    pub journals: usize,
    pub writers: usize,
    /// A note for every journal line skipped (torn or corrupt).
    pub skipped: Vec<String>,
    /// Recovered runs that were already stored (dropped).
    pub duplicates: usize,
    /// Temporary files removed.
    pub temps_removed: usize,
    /// Compactions completed for a writer that died after committing them.
    pub compactions_completed: usize,
    /// Lock files of dead writers removed (a killed `compact`'s, say).
    pub locks_removed: usize,
    /// Claims files of dead writers removed (their claims were void already).
    pub claims_removed: usize,
    /// Parts that failed verification, moved to the state directory's `set-aside/` (never
    /// deleted), with why: their runs are computed again.
    pub set_aside: Vec<(String, String)>,
}

impl Recovery {
    pub fn add(&mut self, o: Recovery) {
        self.rows += o.rows;
        self.journals += o.journals;
        self.writers += o.writers;
        self.skipped.extend(o.skipped);
        self.duplicates += o.duplicates;
        self.temps_removed += o.temps_removed;
        self.compactions_completed += o.compactions_completed;
        self.set_aside.extend(o.set_aside);
        self.locks_removed += o.locks_removed;
        self.claims_removed += o.claims_removed;
    }
}

/// Completes committed compactions of dead writers and removes temporary files. Every file is
/// written under a temporary name only while its writer holds the dataset lock, so whoever
/// holds it finds only leftovers.
pub fn leftovers(dir: &Path) -> Result<Recovery, SweepError> {
    let mut r = Recovery::default();
    let state = names::state_dir(dir);
    for name in state_files(dir)? {
        if names::compact_log_tag(&name).is_some() {
            super::swap::complete(dir, &state.join(&name))?;
            r.compactions_completed += 1;
        }
    }
    for name in state_files(dir)?.into_iter().filter(|n| names::is_temp(n)) {
        let p = state.join(&name);
        std::fs::remove_file(&p).map_err(SweepError::io(&p))?;
        r.temps_removed += 1;
    }
    // The lock files of dead writers with no journals (a killed `compact`'s, say): removed
    // while held, so that no writer of that tag can be alive.
    let journals = journals_by_tag(dir, "")?;
    for tag in lock::writer_tags(dir)?.into_iter().filter(|t| !journals.contains_key(t)) {
        if let Liveness::Dead(Some(_held)) = lock::probe(dir, &tag)? {
            let p = state.join(names::writer_lock(&tag));
            std::fs::remove_file(&p).map_err(SweepError::io(&p))?;
            r.locks_removed += 1;
        }
    }
    for name in state_files(dir)? {
        if let Some(tag) = names::claims_tag(&name)
            && let Liveness::Dead(_held) = lock::probe(dir, tag)?
        {
            let p = state.join(&name);
            std::fs::remove_file(&p).map_err(SweepError::io(&p))?;
            r.claims_removed += 1;
        }
    }
    if r.temps_removed + r.compactions_completed + r.locks_removed + r.claims_removed > 0 {
        sync_dir(&state)?;
    }
    Ok(r)
}

/// The journals of dataset `dir` by writer tag (other than `own`).
fn journals_by_tag(dir: &Path, own: &str) -> Result<BTreeMap<String, Vec<String>>, SweepError> {
    let mut m: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for name in state_files(dir)? {
        if let Some(tag) = names::journal_tag(&name)
            && tag != own
        {
            m.entry(tag.to_string()).or_default().push(name.clone());
        }
    }
    Ok(m)
}

/// The journals of dead writers (not `own`).
pub fn dead_journals(dir: &Path, own: &str) -> Result<Vec<String>, SweepError> {
    let mut out = Vec::new();
    for (tag, js) in journals_by_tag(dir, own)? {
        if let Liveness::Dead(_) = lock::probe(dir, &tag)? {
            out.extend(js);
        }
    }
    Ok(out)
}

/// Recovers the journals of every dead writer into one part named by `namer`; see the module docs.
pub fn recover_dead(dir: &Path, namer: &Namer, meta: &[KeyValue]) -> Result<Recovery, SweepError> {
    let mut r = Recovery::default();
    let state = names::state_dir(dir);
    let mut held = Vec::new();
    let mut done_journals = Vec::new();
    let mut dead_locks = Vec::new();
    let mut rows: Vec<RunRow> = Vec::new();
    let mut seen = HashSet::new();
    let by_tag = journals_by_tag(dir, &namer.tag)?;
    for tag in
        lock::writer_tags(dir)?.into_iter().chain(by_tag.keys().cloned()).collect::<std::collections::BTreeSet<_>>()
    {
        if tag == namer.tag {
            continue;
        }
        let Liveness::Dead(file) = lock::probe(dir, &tag)? else { continue };
        held.push(file);
        dead_locks.push(names::writer_lock(&tag));
        let Some(js) = by_tag.get(&tag) else { continue };
        r.writers += 1;
        for j in js {
            let read = journal::read(&state.join(j), version_in(meta))?;
            r.skipped.extend(read.skipped);
            for row in read.rows {
                if seen.insert(row.run_id) {
                    rows.push(row);
                } else {
                    r.duplicates += 1;
                }
            }
            done_journals.push(j.clone());
        }
    }
    r.journals = done_journals.len();
    if !rows.is_empty() {
        let key = crate::parquet_io::metadata_value(meta, crate::parquet_io::STUDY_KEY).unwrap_or_default();
        let stored = stored_among(dir, &key, &seen, |_| false)?;
        let before = rows.len();
        rows.retain(|row| !stored.contains(&row.run_id));
        r.duplicates += before - rows.len();
        rows.sort_by_key(|r| (r.index, r.run_id));
        if !rows.is_empty() {
            let name = names::part(&namer.tag, namer.next());
            let path = dir.join(&name);
            let batch = runs_batch_of(&rows, version_in(meta)).map_err(SweepError::file(&path))?;
            write_file_via(&state, dir, &name, &batch, super::verify::with_digest(meta, &rows))?;
        }
        r.rows = rows.len();
    }
    // The runs are in a part (or were stored already): the journals, then the locks, go.
    for name in done_journals.iter().chain(&dead_locks) {
        let p = state.join(name);
        match std::fs::remove_file(&p) {
            Ok(()) if names::writer_lock_tag(name).is_some() => r.locks_removed += 1,
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(SweepError::io(&p)(e)),
        }
    }
    if !done_journals.is_empty() || !dead_locks.is_empty() {
        sync_dir(&state)?;
    }
    drop(held);
    Ok(r)
}
