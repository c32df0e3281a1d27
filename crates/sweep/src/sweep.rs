//! `sweep run`: one shard of a plan into a runs dataset, resumable.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use crate::dataset::open_for_writing;
use crate::error::SweepError;
use rayon::prelude::*;

use crate::plan::Plan;
use crate::progress::Progress;
use crate::runner::{DatasetWriter, metadata, run_many, runs_dir, session_tag};

/// How to run a plan.
#[derive(Clone, Debug)]
pub struct RunArgs {
    /// Output directory; the runs dataset is `out/runs/`.
    pub out: PathBuf,
    pub jobs: Option<usize>,
    pub resume: bool,
    /// Shard (k, n), 0-based k.
    pub shard: (usize, usize),
    pub quiet: bool,
}

/// What a sweep did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub dataset: PathBuf,
    /// Runs of this shard in the plan.
    pub planned: usize,
    /// Of those, already in the dataset before this invocation.
    pub already_done: usize,
    /// Runs recovered from the journals of an interrupted sweep.
    pub recovered: usize,
    pub ran: usize,
    pub jumped: usize,
    pub failed: usize,
    pub parts: usize,
    pub interrupted: bool,
}

/// Parses `K/N` (1-based K) into a 0-based shard.
pub fn parse_shard(s: &str) -> Result<(usize, usize), SweepError> {
    let bad = || SweepError::Usage(format!("--shard expects K/N with 1 ≤ K ≤ N (e.g. 2/8), got `{s}`"));
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok((k - 1, n))
}

/// Prepares the dataset directory ([`open_for_writing`]); without `resume` it also refuses a
/// directory that already holds runs of this shard. Returns the ids already present and how many
/// were recovered from journals.
pub fn prepare(
    dir: &Path,
    plan: &Plan,
    shard: (usize, usize),
    resume: bool,
    meta: Vec<parquet::file::metadata::KeyValue>,
    tag: &str,
) -> Result<(std::collections::HashSet<String>, usize), SweepError> {
    let (ids, recovered) = open_for_writing(dir, resume, meta, tag)?;
    if !resume && !ids.is_empty() {
        let done = plan.shard(shard.0, shard.1).filter(|&i| ids.contains(&plan.run(i).run_id)).count();
        if done > 0 {
            return Err(SweepError::Usage(format!(
                "{} already holds {done} of the {} runs of this plan; use --resume to complete it, or choose another --out",
                dir.display(),
                plan.shard(shard.0, shard.1).count()
            )));
        }
    }
    Ok((ids, recovered))
}

/// Runs shard `args.shard` of `plan` into `args.out/runs/`.
pub fn run_sweep(plan: &Plan, args: &RunArgs, stop: &AtomicBool) -> Result<Report, SweepError> {
    let dir = runs_dir(&args.out);
    let (k, n) = args.shard;
    let tag = session_tag(args.shard);
    let meta = metadata(&plan.spec, args.shard);
    let (ids, recovered) = prepare(&dir, plan, (k, n), args.resume, meta.clone(), &tag)?;
    let planned = plan.shard(k, n).count();
    // Only the indices still to do are kept (8 bytes a run); runs are rebuilt from them.
    let todo: Vec<usize> = plan.shard(k, n).filter(|&i| !ids.contains(&plan.run(i).run_id)).collect();
    let already_done = planned - todo.len() - recovered.min(planned - todo.len());
    let label = if n > 1 { format!("{} shard {}/{}", plan.spec.name, k + 1, n) } else { plan.spec.name.clone() };
    let progress = Progress::new(todo.len() as u64, &label, args.quiet);
    let writer = DatasetWriter::start(&dir, tag, meta);
    let keep = |r: &crate::columns::RunRow| (r.summary.jumped(), r.summary.status == wiper_core::Status::Failed);
    let runs = todo.par_iter().map(|&i| plan.run(i));
    let rows = run_many(runs, &plan.spec.solver, args.jobs, &writer.sender(), &progress, stop, keep);
    let parts = writer.finish();
    progress.finish(args.quiet);
    let rows = rows?;
    let parts = parts?;
    let done: Vec<_> = rows.iter().flatten().collect();
    Ok(Report {
        dataset: dir,
        planned,
        already_done,
        recovered,
        ran: done.len(),
        jumped: done.iter().filter(|r| r.0).count(),
        failed: done.iter().filter(|r| r.1).count(),
        parts,
        interrupted: done.len() < todo.len(),
    })
}
