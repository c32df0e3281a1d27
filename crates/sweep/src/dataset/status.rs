//! `sweep status`: a dataset against its own study: for every grid plan run into it, the runs
//! expected, stored, missing and failed, per shard and in total; runs stored twice; runs of
//! boundary searches; live writers and the journals of dead ones; the boundary tables.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::Serialize;
use wiper_core::Status as RunStatus;

use super::files::{list, parts, state_files};
use super::lock::{self, Liveness, WriterCommand, WriterInfo};
use super::study::Study;
use super::{journal, names};
use crate::error::SweepError;
use crate::exit;
use crate::id::RunId;
use crate::plan::Plan;
use crate::spec::Spec;

/// Counts of one shard, one plan, or the whole dataset.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Counts {
    pub expected: usize,
    pub stored: usize,
    pub missing: usize,
    pub failed: usize,
}

/// One grid plan of the study.
#[derive(Clone, Debug, Serialize)]
pub struct PlanStatus {
    pub name: String,
    pub spec_hash: String,
    pub shards: usize,
    pub per_shard: Vec<Counts>,
    pub total: Counts,
}

/// One boundary search of the study.
#[derive(Clone, Debug, Serialize)]
pub struct BoundaryStatus {
    pub name: String,
    pub shards: usize,
    /// Shards whose part of the table is written.
    pub shards_done: Vec<usize>,
    /// Whether the assembled table (`boundary.parquet`) is there and current.
    pub assembled: bool,
}

/// A writer that is alive, with the runs its journals hold.
#[derive(Clone, Debug, Serialize)]
pub struct LiveWriter {
    pub info: WriterInfo,
    pub journal_rows: usize,
}

/// The status of a dataset.
#[derive(Clone, Debug, Serialize)]
pub struct DatasetStatus {
    pub dir: PathBuf,
    pub plans: Vec<PlanStatus>,
    /// Over all grid plans (a run in two plans counts once).
    pub total: Counts,
    /// Runs stored more than once, and the surplus rows.
    pub duplicated_runs: usize,
    pub duplicate_rows: usize,
    /// Stored runs of no grid plan (boundary searches).
    pub other_runs: usize,
    pub other_failed: usize,
    pub parts: usize,
    pub rows: usize,
    pub live: Vec<LiveWriter>,
    /// Journals of dead writers, and the runs they hold (`--resume` recovers them).
    pub dead_journals: usize,
    pub dead_journal_rows: usize,
    pub boundaries: Vec<BoundaryStatus>,
    pub temp_files: usize,
    /// Lock files of dead writers that have no journals (a killed `compact`'s, say).
    pub dead_locks: usize,
    /// Claims files of dead writers (their claims void; the next writer removes them).
    pub dead_claims: usize,
    /// Parts that cannot be verified (checksum, run ids, study), and `.parquet` files in the
    /// runs directory that are no parts of it, each with why: their runs do not count.
    pub unverified: Vec<String>,
    /// Parts that a resumed writer set aside (they failed verification), in
    /// `runs.state/set-aside/`: not read.
    pub set_aside: Vec<String>,
    /// Compactions killed in their swap (their runs visible twice meanwhile) that this status
    /// completed; and those it could not complete (a read-only copy), each with why.
    pub compactions_completed: usize,
    pub compactions_pending: Vec<String>,
}

impl DatasetStatus {
    /// Every expected run stored, once; no writer left; every boundary table assembled.
    pub fn complete(&self) -> bool {
        self.total.missing == 0
            && self.duplicated_runs == 0
            && self.compactions_pending.is_empty()
            && self.live.is_empty()
            && self.dead_journals == 0
            && self.boundaries.iter().all(|b| b.assembled)
    }

    /// The exit status: 0 complete, 1 incomplete, 2 a part that cannot be verified (or a
    /// stray file), 3 a run stored twice.
    pub fn exit_code(&self) -> u8 {
        if !self.unverified.is_empty() {
            exit::ERROR
        } else if self.duplicated_runs > 0 {
            exit::DUPLICATED
        } else if self.complete() {
            exit::SUCCESS
        } else {
            exit::INCOMPLETE
        }
    }
}

/// Looks up the boundary tables of the study (see [`crate::boundary::table_status`]).
pub type BoundaryProbe<'a> = &'a dyn Fn(&Spec, usize, u32) -> Result<(Vec<usize>, bool), SweepError>;

/// The status of the runs dataset `dir` (holding the lock shared, so that no commit or
/// compaction is seen half-done).
pub fn status(dir: &Path, boundary: BoundaryProbe<'_>) -> Result<DatasetStatus, SweepError> {
    let study = Study::require(dir)?;
    let lock = super::lock::DatasetLock::open(dir)?;
    let (compactions_completed, compactions_pending) = complete_compactions(dir, &lock)?;
    let _held = lock.shared()?;
    let stored = stored_runs(dir, &study)?;
    let unique = &stored.unique;
    let at = |id: RunId| unique.binary_search_by_key(&id, |s| s.0).ok().map(|i| unique[i]);
    let lookup = |id: RunId| at(id).map(|s| s.1);
    let margin = |id: RunId| at(id).map(|s| if s.1 == RunStatus::Failed { None } else { s.2 });

    let mut plans = Vec::new();
    let mut in_plans: HashMap<RunId, ()> = HashMap::new();
    let mut total = Counts::default();
    let mut boundaries = Vec::new();
    for rec in &study.plans {
        let spec = study.plan_spec(rec)?;
        if rec.command == WriterCommand::Boundary {
            let (shards_done, assembled) = boundary(&spec, rec.shards, study.results_version)?;
            boundaries.push(BoundaryStatus { name: rec.name.clone(), shards: rec.shards, shards_done, assembled });
            continue;
        }
        let plan = Plan::expand(spec)?.at_version(study.results_version);
        let n = rec.shards.max(1);
        let mut per_shard = vec![Counts::default(); n];
        let mut t = Counts::default();
        for (id, shard) in expected_runs(&plan, n, &lookup, &margin, &stored.indices) {
            let first = in_plans.insert(id, ()).is_none();
            let s = lookup(id);
            let counts: Vec<&mut Counts> = if first {
                vec![&mut per_shard[shard], &mut t, &mut total]
            } else {
                vec![&mut per_shard[shard], &mut t]
            };
            for c in counts {
                c.count(s);
            }
        }
        plans.push(PlanStatus {
            name: rec.name.clone(),
            spec_hash: rec.spec_hash.clone(),
            shards: n,
            per_shard,
            total: t,
        });
    }
    let others: Vec<&(RunId, RunStatus, Option<f64>)> =
        unique.iter().filter(|s| !in_plans.contains_key(&s.0)).collect();
    let other_failed = others.iter().filter(|s| s.1 == RunStatus::Failed).count();
    let w = writers(dir, study.results_version)?;
    Ok(DatasetStatus {
        dir: dir.to_path_buf(),
        plans,
        total,
        duplicated_runs: stored.duplicated_runs,
        duplicate_rows: stored.duplicate_rows,
        other_runs: others.len(),
        other_failed,
        parts: stored.parts,
        rows: stored.rows,
        live: w.live,
        dead_journals: w.dead_journals,
        dead_journal_rows: w.dead_journal_rows,
        boundaries,
        temp_files: w.temp_files,
        dead_locks: w.dead_locks,
        dead_claims: w.dead_claims,
        unverified: stored.unverified,
        set_aside: super::files::list(&super::verify::set_aside_dir(dir))?,
        compactions_completed,
        compactions_pending,
    })
}

impl Counts {
    /// Counts one expected run, stored with status `s` or missing.
    fn count(&mut self, s: Option<RunStatus>) {
        self.expected += 1;
        match s {
            Some(st) => {
                self.stored += 1;
                self.failed += usize::from(st == RunStatus::Failed);
            }
            None => self.missing += 1,
        }
    }
}

/// Completes the compactions killed after their commit (what any writer would do), so that
/// their parts are counted once, neither lost nor twice; where one cannot be (a read-only
/// copy), it is reported, and the runs it shows twice are counted as duplicates. Returns how
/// many were completed, and the pending ones.
fn complete_compactions(dir: &Path, lock: &super::lock::DatasetLock) -> Result<(usize, Vec<String>), SweepError> {
    let (mut completed, mut pending) = (0, Vec::new());
    let state = names::state_dir(dir);
    let logs: Vec<String> = state_files(dir)?.into_iter().filter(|n| names::compact_log_tag(n).is_some()).collect();
    if !logs.is_empty() {
        let _held = lock.exclusive()?;
        for name in logs {
            let log = state.join(&name);
            match super::swap::complete(dir, &log) {
                Ok(_) => completed += 1,
                Err(e) if log.exists() => pending.push(format!("{}: {e}", log.display())),
                // Completed by another command between the listing and the lock.
                Err(_) => {}
            }
        }
    }
    Ok((completed, pending))
}

/// The stored runs of a dataset.
struct Stored {
    parts: usize,
    rows: usize,
    /// Each stored run once, by id, with its status and jump margin.
    unique: Vec<(RunId, RunStatus, Option<f64>)>,
    duplicated_runs: usize,
    duplicate_rows: usize,
    /// Parts that cannot be verified (their runs do not count), and files that are no parts.
    unverified: Vec<String>,
    /// The stored runs' run indices (AK-MCS reads its rounds from them).
    indices: std::collections::BTreeSet<u64>,
}

/// The runs of every verified part, sorted by id (duplicates are neighbours).
fn stored_runs(dir: &Path, study: &Study) -> Result<Stored, SweepError> {
    let part_names = parts(dir)?;
    let mut stored: Vec<(RunId, RunStatus, Option<f64>)> = Vec::new();
    let mut unverified = Vec::new();
    let mut indices = std::collections::BTreeSet::new();
    for p in &part_names {
        match super::verify::verified_rows(&dir.join(p), study) {
            Ok(rows) => {
                stored.extend(rows.iter().map(|r| (r.run_id, r.summary.status, r.summary.jump_margin)));
                indices.extend(rows.iter().map(|r| r.index));
            }
            Err(e) => unverified.push(e.to_string()),
        }
    }
    for n in list(dir)?.iter().filter(|n| !names::is_part(n)) {
        unverified.push(format!(
            "{}: not a part file of this dataset (readers of the runs directory would read it): move it out",
            dir.join(n).display()
        ));
    }
    let rows = stored.len();
    stored.sort_by_key(|s| s.0);
    let (mut duplicated_runs, mut duplicate_rows) = (0, 0);
    let mut unique: Vec<(RunId, RunStatus, Option<f64>)> = Vec::with_capacity(stored.len());
    for group in stored.chunk_by(|a, b| a.0 == b.0) {
        if group.len() > 1 {
            duplicated_runs += 1;
            duplicate_rows += group.len() - 1;
        }
        unique.push(group[0]);
    }
    Ok(Stored { parts: part_names.len(), rows, unique, duplicated_runs, duplicate_rows, unverified, indices })
}

/// The runs a grid plan in `n` shards expects, as (run id, shard). A sampled plan's repeated
/// run counts once, in the shard of its first index. In rounds, the runs expected are those of
/// the rounds the stored runs (`lookup`) reach, and a grid point belongs to shard g mod n; in
/// a subset simulation or AK-MCS, the runs it has used and asks for next (from the stored
/// runs' `margin`).
fn expected_runs(
    plan: &Plan,
    n: usize,
    lookup: &impl Fn(RunId) -> Option<RunStatus>,
    margin: &impl Fn(RunId) -> Option<crate::design::subset::G>,
    indices: &std::collections::BTreeSet<u64>,
) -> Vec<(RunId, usize)> {
    let id_of = |i: usize| plan.run(i).run_id;
    if plan.spec.sample.as_ref().is_some_and(|d| d.replayed()) {
        return (0..plan.len / plan.per_point)
            .flat_map(|g| {
                let r = crate::replayed::replay(plan, g, margin, indices);
                r.used.into_iter().chain(r.asks.into_iter().map(|a| a.run_id)).map(move |id| (id, g % n))
            })
            .collect();
    }
    match plan.spec.sample.as_ref().and_then(|d| d.rounds()) {
        None => (0..plan.len).filter(|&i| plan.is_first(i)).map(|i| (id_of(i), i % n)).collect(),
        Some(d) => {
            let pp = plan.per_point;
            let mut v = Vec::new();
            for g in 0..plan.len / pp {
                let seen = |j: usize| {
                    lookup(id_of(g * pp + j)).map(|st| crate::design::rounds::SampleResult {
                        failed: st == RunStatus::Failed,
                        jumped: st == RunStatus::Jumped,
                    })
                };
                let p = crate::design::rounds::progress(d, seen);
                let reach = p.next.unwrap_or(p.complete);
                v.extend((g * pp..g * pp + reach).filter(|&i| plan.is_first(i)).map(|i| (id_of(i), g % n)));
            }
            v
        }
    }
}

/// The writers of a dataset, as its state directory shows them.
struct Writers {
    live: Vec<LiveWriter>,
    /// Journals of dead writers, and the runs they hold.
    dead_journals: usize,
    dead_journal_rows: usize,
    temp_files: usize,
    dead_locks: usize,
    dead_claims: usize,
}

fn writers(dir: &Path, version: u32) -> Result<Writers, SweepError> {
    let state = names::state_dir(dir);
    let names_now = state_files(dir)?;
    let mut journal_rows: HashMap<String, usize> = HashMap::new();
    for n in &names_now {
        if let Some(tag) = names::journal_tag(n) {
            let rows = journal::read(&state.join(n), version).map(|r| r.rows.len()).unwrap_or(0);
            *journal_rows.entry(tag.to_string()).or_default() += rows;
        }
    }
    let mut tags: Vec<String> = lock::writer_tags(dir)?;
    tags.extend(journal_rows.keys().cloned());
    tags.sort();
    tags.dedup();
    let (mut live, mut dead_journals, mut dead_journal_rows, mut dead_locks) = (Vec::new(), 0, 0, 0);
    let mut live_tags = std::collections::HashSet::new();
    for tag in tags {
        let rows = journal_rows.get(&tag).copied().unwrap_or(0);
        match lock::probe(dir, &tag)? {
            Liveness::Alive(info) => {
                live_tags.insert(tag.clone());
                live.push(LiveWriter { info, journal_rows: rows });
            }
            Liveness::Dead(file) => {
                let journals = names_now.iter().filter(|n| names::journal_tag(n) == Some(tag.as_str())).count();
                dead_journals += journals;
                dead_journal_rows += rows;
                dead_locks += usize::from(file.is_some() && journals == 0);
            }
        }
    }
    let temp_files = names_now.iter().filter(|n| names::is_temp(n)).count();
    // A claims file whose writer is not alive (its lock free, or gone) is a dead writer's.
    let dead_claims = names_now.iter().filter(|n| names::claims_tag(n).is_some_and(|t| !live_tags.contains(t))).count();
    Ok(Writers { live, dead_journals, dead_journal_rows, temp_files, dead_locks, dead_claims })
}
