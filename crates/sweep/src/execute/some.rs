//! Running a selection of a plan's runs into its dataset, alongside any other writers.

use std::collections::HashSet;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use super::report::RunReport;
use crate::dataset::lock::{WriterCommand, WriterInfo};
use crate::dataset::names::runs_dir;
use crate::dataset::study::{Study, spec_hash};
use crate::dataset::{Dataset, Open, meta};
use crate::error::SweepError;
use crate::halt::Halt;
use crate::id::RunId;
use crate::plan::Plan;
use crate::progress::Progress;
use crate::runner::{Done, RunArgs, Workers, run_many};
use crate::shard::Shard;
use crate::skip::Skip;
use crate::writer::DatasetWriter;

/// Runs `make(i)` for the indices `select()` gives (each a distinct run) of shard `args.shard`
/// of `plan`; `also` names runs the request asks for besides (stored ones that a subset
/// simulation has used: without `--resume` they are a refusal, and they count as already
/// stored).
pub(super) fn run_some<I: Iterator<Item = usize>>(
    plan: &Plan,
    args: &RunArgs,
    signal: Arc<AtomicBool>,
    (select, also): (impl Fn() -> I, &HashSet<RunId>),
    make: impl Fn(usize) -> crate::plan::PlannedRun + Sync,
) -> Result<RunReport, SweepError> {
    let dir = runs_dir(&args.out);
    let Shard { index: k, count: n } = args.shard;
    let id = |i: usize| make(i).run_id;
    let mut wanted: HashSet<RunId> = also.clone();
    for (j, i) in select().enumerate() {
        if j % 65_536 == 0 && signal.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(SweepError::Interrupted);
        }
        wanted.insert(id(i));
    }
    let study = Study::of(&plan.spec, WriterCommand::Run, n, None);
    let opened = Dataset::open(
        &dir,
        Open {
            study: &study,
            info: WriterInfo::new(WriterCommand::Run, &plan.spec.name, &spec_hash(&plan.spec), args.shard),
            resume: args.resume,
            meta: meta::of_spec(&plan.spec, WriterCommand::Run, args.shard),
            wanted: &wanted,
        },
    )?;
    let planned = wanted.len();
    // Only the indices still to do are kept (8 bytes a run); runs are rebuilt from them.
    let todo: Vec<usize> = select().filter(|&i| !opened.stored.contains(&id(i))).collect();
    let todo = crate::progress::spread(&todo);
    let still: HashSet<RunId> = wanted.difference(&opened.stored).copied().collect();
    drop(wanted);
    let label = if n > 1 { format!("{} shard {}/{}", plan.spec.name, k + 1, n) } else { plan.spec.name.clone() };
    let progress = Progress::new(todo.len() as u64, &label, args.quiet);
    let skip = Arc::new(Skip::new(still));
    let halt = Arc::new(Halt::new(signal));
    let ds = Arc::new(opened.ds);
    let writer = DatasetWriter::start(ds.clone(), opened.parts_seen, skip.clone(), halt.clone());
    let keep = |r: &crate::columns::RunRow| (r.summary.jumped(), r.summary.status == wiper_core::Status::Failed);
    let runs = todo.par_iter().map(|&i| make(i));
    let done = {
        let tx = writer.sender();
        let w = Workers {
            solver: &plan.spec.solver,
            jobs: args.jobs,
            tx: &tx,
            progress: &progress,
            halt: &halt,
            skip: &skip,
            claims: &ds.claims,
        };
        run_many(runs, &w, keep)
    };
    let stats = writer.finish();
    // Every run claimed is committed: the claims file goes (before the writer lock does).
    if stats.is_ok() {
        ds.claims.release()?;
    }
    progress.finish(args.quiet);
    let (done, stats) = (done?, stats?);
    let ran: Vec<(bool, bool)> =
        done.iter().filter_map(|d| if let Done::Ran(x) = d { Some(*x) } else { None }).collect();
    Ok(RunReport {
        dataset: dir,
        planned,
        already_done: opened.stored.len(),
        recovery: opened.recovery,
        ran: ran.len(),
        stored_elsewhere: done.iter().filter(|d| matches!(d, Done::StoredElsewhere(_))).count(),
        duplicates_dropped: stats.duplicates,
        jumped: ran.iter().filter(|r| r.0).count(),
        failed: ran.iter().filter(|r| r.1).count(),
        parts: stats.parts,
        interrupted: done.iter().any(|d| matches!(d, Done::Halted)),
        rounds: 0,
    })
}
