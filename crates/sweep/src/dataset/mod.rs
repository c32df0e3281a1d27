//! A runs dataset on disk: one directory of Parquet part files that any number of writers
//! (`sweep run` of any shard, `sweep boundary`, `sweep compact`, `sweep merge`) may fill at
//! once, each killed at any moment, with every run stored exactly once in the end.
//!
//! How: each writer journals its runs ([`journal`]) and commits them as parts under the dataset
//! lock ([`lock`]), dropping the runs another writer committed first; a writer's journals are
//! recovered only once its own lock shows it dead ([`recover`]); the study file refuses runs of
//! another study ([`study`]). [`names`] lists every file: the runs directory holds only
//! finished parts, everything else is in its state directory beside it.

pub mod claims;
pub mod compact;
pub mod files;
pub mod journal;
pub mod lock;
pub mod meta;
pub mod names;
pub mod rebuild;
pub mod recover;
pub mod seal;
pub mod status;
pub mod study;
pub mod swap;
pub mod timing;
pub mod upgrade;
pub mod verify;

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::file::metadata::KeyValue;

use crate::error::SweepError;
use crate::id::RunId;
use crate::parquet_io::STUDY_KEY;
pub use files::{list, parts, state_files, stored_among};
use lock::{DatasetLock, Liveness, WriterCommand, WriterInfo, WriterLock};
use names::Namer;
use recover::Recovery;
use study::{Study, refusal};

/// A dataset opened by one writer: the directory, its lock, this writer's registration.
pub struct Dataset {
    pub dir: PathBuf,
    pub lock: Arc<DatasetLock>,
    pub namer: Namer,
    /// Key-value metadata for every part this writer writes (with the study's fingerprint).
    pub meta: Vec<KeyValue>,
    /// The study's fingerprint, which every part of the dataset carries.
    pub study_key: String,
    /// The runs this writer claimed; dropped before its writer lock.
    pub claims: claims::Claims,
    _writer: WriterLock,
}

/// How to open a dataset.
pub struct Open<'a> {
    /// The study the request's runs belong to ([`Study::of`]).
    pub study: &'a Study,
    /// This writer, as it registers.
    pub info: WriterInfo,
    /// Recover the journals of dead writers; without it they are refused, as are stored runs
    /// and live writers of the same plan and shard (see [`Dataset::open`]).
    pub resume: bool,
    pub meta: Vec<KeyValue>,
    /// The runs the request would compute; those already stored are returned, and without
    /// `resume` any of them stored is a refusal.
    pub wanted: &'a HashSet<RunId>,
}

/// An opened dataset, and what was found while opening it.
pub struct Opened {
    pub ds: Dataset,
    pub recovery: Recovery,
    /// The wanted runs already stored.
    pub stored: HashSet<RunId>,
    /// The parts read while opening (their ids are known).
    pub parts_seen: HashSet<String>,
}

impl Dataset {
    /// Creates `dir` if needed and, holding the dataset lock: checks the study (another study is
    /// refused, nothing written); without `resume`, refuses leftover journals of dead writers and
    /// a live writer running the same spec on an overlapping shard; with it, recovers the dead
    /// writers' journals; cleans up leftovers; finds which wanted runs are stored (refused
    /// without `resume`); registers this writer and its plan.
    pub fn open(dir: &Path, mut req: Open<'_>) -> Result<Opened, SweepError> {
        let study_key = req.study.fingerprint();
        req.meta.retain(|kv| kv.key != STUDY_KEY);
        req.meta.push(KeyValue::new(STUDY_KEY.to_string(), study_key.clone()));
        let existed = dir.exists();
        if let Some(study) = Study::load(dir)? {
            let diffs = study.differences(req.study);
            if !diffs.is_empty() {
                return Err(refusal(dir, &diffs));
            }
        } else if existed && !parts(dir)?.is_empty() {
            return Err(SweepError::dataset(
                dir,
                format!(
                    "holds part files but no {} (written by an older wiper-jump?); use another --out",
                    names::STUDY
                ),
            ));
        }
        std::fs::create_dir_all(dir).map_err(|e| create_error(dir, e))?;
        let state = names::state_dir(dir);
        std::fs::create_dir_all(&state).map_err(|e| create_error(&state, e))?;
        let lock = Arc::new(DatasetLock::open(dir)?);
        let held = lock.exclusive()?;
        // Again under the lock: another writer may have created the study meanwhile.
        let mut study = Study::load(dir)?;
        if let Some(s) = &study {
            let diffs = s.differences(req.study);
            if !diffs.is_empty() {
                return Err(refusal(dir, &diffs));
            }
        }
        let namer = Namer::new(names::new_tag(&role(&req.info)));
        // Refusals first, so that a refused request changes nothing.
        let computes = matches!(req.info.command, WriterCommand::Run | WriterCommand::Boundary);
        if !req.resume {
            refuse_without_resume(dir, &namer.tag, &req.info)?;
            // The stored runs this writer may read (a boundary search reuses them) are verified.
            if let Some(s) = study.as_ref().filter(|_| computes) {
                verify::require_trusted(dir, s)?;
            }
            let stored = stored_among(dir, &study_key, req.wanted, |_| false)?;
            if !stored.is_empty() {
                return Err(SweepError::dataset(
                    dir,
                    format!(
                        "already holds {} of the {} runs asked for; use --resume to complete it, or choose another --out",
                        stored.len(),
                        req.wanted.len()
                    ),
                ));
            }
        }
        let mut recovery = recover::leftovers(dir)?;
        if req.resume {
            // What a resumed writer of runs trusts is verified first: a part that fails is set
            // aside and its runs are computed again (maintenance commands refuse it instead).
            if let Some(s) = study.as_ref().filter(|_| computes) {
                recovery.set_aside = verify::set_aside_unverified(dir, s)?;
            }
            recovery.add(recover::recover_dead(dir, &namer, &req.meta)?);
        }
        let parts_seen: HashSet<String> = parts(dir)?.into_iter().collect();
        let stored = stored_among(dir, &study_key, req.wanted, |_| false)?;
        let writer = WriterLock::register(dir, &namer.tag, &req.info)?;
        match &mut study {
            Some(s) => s.extend(req.study),
            None => study = Some(req.study.clone()),
        }
        study.expect("set above").save(dir)?;
        drop(held);
        let claims = claims::Claims::new(dir, &namer.tag, &study_key, parts_seen.clone());
        let ds = Dataset { dir: dir.to_path_buf(), lock, namer, meta: req.meta, study_key, claims, _writer: writer };
        Ok(Opened { ds, recovery, stored, parts_seen })
    }
}

/// The role part of a writer's tag: `s002of008` for a shard, or the command.
fn role(info: &WriterInfo) -> String {
    match info.shard() {
        Some(s) if matches!(info.command, WriterCommand::Run | WriterCommand::Boundary) => {
            let c = if info.command == WriterCommand::Run { 's' } else { 'b' };
            format!("{c}{:03}of{:03}", s.index + 1, s.count)
        }
        _ => info.command.to_string(),
    }
}

fn refuse_without_resume(dir: &Path, own: &str, me: &WriterInfo) -> Result<(), SweepError> {
    let dead = recover::dead_journals(dir, own)?;
    if !dead.is_empty() {
        return Err(SweepError::dataset(
            dir,
            format!(
                "holds {} journal file(s) of interrupted writers; run again with --resume to recover them and finish, or choose another --out",
                dead.len()
            ),
        ));
    }
    for tag in lock::writer_tags(dir)? {
        if tag == own {
            continue;
        }
        if let Liveness::Alive(w) = lock::probe(dir, &tag)?
            && w.command == me.command
            && w.spec_hash == me.spec_hash
            && let (Some(a), Some(b)) = (w.shard(), me.shard())
            && a.overlaps(b)
        {
            return Err(SweepError::dataset(
                dir,
                format!(
                    "is being written by a live `sweep {}` of the same spec (pid {} on {}, shard {}); run with --resume to work alongside it, or choose another --out",
                    w.command, w.pid, w.host, w.shard
                ),
            ));
        }
    }
    Ok(())
}

/// Why the dataset directory `dir` cannot be created, naming a dangling link on the way.
fn create_error(dir: &Path, e: std::io::Error) -> SweepError {
    let dangling = dir.ancestors().find(|a| {
        std::fs::symlink_metadata(a).is_ok_and(|m| m.file_type().is_symlink()) && std::fs::metadata(a).is_err()
    });
    match dangling {
        Some(link) => SweepError::dataset(
            dir,
            format!(
                "cannot be created: {} is a symbolic link to {}, which does not exist (create its target or use another --out)",
                link.display(),
                std::fs::read_link(link).map(|t| t.display().to_string()).unwrap_or_else(|_| "?".into())
            ),
        ),
        None => SweepError::io(dir)(e),
    }
}
