//! `sweep run`: one shard of a plan into a runs dataset, resumable, alongside any other writers.

use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use crate::dataset::lock::{WriterCommand, WriterInfo};
use crate::dataset::names::runs_dir;
use crate::dataset::recover::Recovery;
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

/// What a sweep did.
#[derive(Clone, Debug, Default)]
pub struct RunReport {
    pub dataset: PathBuf,
    /// Runs of this shard in the plan.
    pub planned: usize,
    /// Of those, already stored when this invocation started (recovered ones included).
    pub already_done: usize,
    /// What recovering the journals of dead writers gave.
    pub recovery: Recovery,
    pub ran: usize,
    /// Runs not started because another writer stored them meanwhile.
    pub stored_elsewhere: usize,
    /// Runs computed here but committed first by another writer (dropped).
    pub duplicates_dropped: usize,
    pub jumped: usize,
    pub failed: usize,
    pub parts: usize,
    pub interrupted: bool,
    /// Rounds run (a sampled plan with `target_ci`; 0 otherwise).
    pub rounds: usize,
}

/// Runs shard `args.shard` of `plan` into `args.out/runs/`.
pub fn run_sweep(plan: &Plan, args: &RunArgs, signal: Arc<AtomicBool>) -> Result<RunReport, SweepError> {
    if plan.spec.sample.as_ref().is_some_and(|d| d.target_ci.is_some()) {
        return run_rounds(plan, args, signal);
    }
    if plan.spec.sample.as_ref().is_some_and(|d| d.subset.is_some()) {
        return run_subset(plan, args, signal);
    }
    let Shard { index: k, count: n } = args.shard;
    run_some(plan, args, signal, || plan.shard(k, n), |i| plan.run(i))
}

/// A plan sampled by subset simulation ([`crate::subset_plan`]): shard k of n takes the grid
/// points g ≡ k (mod n) and runs, round after round, what each point's simulation asks for
/// next, until every one has its estimate. Resuming replays the same simulation from the same
/// runs.
fn run_subset(plan: &Plan, args: &RunArgs, signal: Arc<AtomicBool>) -> Result<RunReport, SweepError> {
    let dir = runs_dir(&args.out);
    let Shard { index: k, count: n } = args.shard;
    let mut total = RunReport { dataset: dir.clone(), ..RunReport::default() };
    for round in 0.. {
        let margins = match Study::load(&dir)? {
            Some(study) => crate::summary::margins(&dir, &study)?,
            None => Default::default(),
        };
        let margin = |id: RunId| margins.get(&id).copied();
        let (mut used, mut asks) = (0, Vec::new());
        for g in (k..plan.len / plan.per_point).step_by(n) {
            let r = crate::subset_plan::replay(plan, g, &margin);
            used += r.used.len();
            asks.extend(r.asks);
        }
        if round == 0 {
            // The runs the simulations found stored count as already done.
            (total.planned, total.already_done) = (used, used);
        }
        if asks.is_empty() {
            break;
        }
        let r = RunArgs { resume: args.resume || round > 0, ..args.clone() };
        let got = run_some(plan, &r, signal.clone(), || 0..asks.len(), |i| asks[i].clone())?;
        total.absorb(got, round == 0);
        if total.interrupted {
            break;
        }
    }
    Ok(total)
}

/// A sampled plan in rounds ([`crate::design::rounds`]): shard k of n takes the grid points
/// g ≡ k (mod n), and runs, round after round, the samples that the stored runs say each
/// still needs, until none does. Resuming reads the same decisions from the same runs.
fn run_rounds(plan: &Plan, args: &RunArgs, signal: Arc<AtomicBool>) -> Result<RunReport, SweepError> {
    use crate::design::rounds::{SampleResult, progress};
    let rounds = plan.spec.sample.as_ref().and_then(|d| d.rounds()).expect("a plan sampled in rounds");
    let dir = runs_dir(&args.out);
    let Shard { index: k, count: n } = args.shard;
    let pp = plan.per_point;
    let id = |i: usize| plan.run(i).run_id;
    let mut total = RunReport { dataset: dir.clone(), ..RunReport::default() };
    for round in 0.. {
        let seen: std::collections::HashMap<RunId, SampleResult> = match Study::load(&dir)? {
            Some(study) => crate::summary::seen(&dir, &study)?,
            None => Default::default(),
        };
        let mut todo = Vec::new();
        for g in (k..plan.len / pp).step_by(n) {
            let p = progress(rounds, |j| seen.get(&id(g * pp + j)).copied());
            if let Some(size) = p.next {
                todo.extend((g * pp + p.complete..g * pp + size).filter(|&i| plan.is_first(i)));
            }
        }
        if todo.is_empty() {
            break;
        }
        let r = RunArgs { resume: args.resume || round > 0, ..args.clone() };
        let got = run_some(plan, &r, signal.clone(), || todo.iter().copied(), |i| plan.run(i))?;
        total.absorb(got, round == 0);
        if total.interrupted {
            break;
        }
    }
    Ok(total)
}

impl RunReport {
    /// Adds what a further round of the same shard did.
    fn absorb(&mut self, r: RunReport, first: bool) {
        if first {
            self.recovery = r.recovery;
        }
        self.planned += r.planned;
        self.already_done += r.already_done;
        self.ran += r.ran;
        self.stored_elsewhere += r.stored_elsewhere;
        self.duplicates_dropped += r.duplicates_dropped;
        self.jumped += r.jumped;
        self.failed += r.failed;
        self.parts += r.parts;
        self.interrupted |= r.interrupted;
        self.rounds += 1;
    }
}

/// Runs `make(i)` for the indices `select()` gives (each a distinct run) of shard `args.shard`
/// of `plan`.
fn run_some<I: Iterator<Item = usize>>(
    plan: &Plan,
    args: &RunArgs,
    signal: Arc<AtomicBool>,
    select: impl Fn() -> I,
    make: impl Fn(usize) -> crate::plan::PlannedRun + Sync,
) -> Result<RunReport, SweepError> {
    let dir = runs_dir(&args.out);
    let Shard { index: k, count: n } = args.shard;
    let id = |i: usize| make(i).run_id;
    let mut wanted: HashSet<RunId> = HashSet::new();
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
        };
        run_many(runs, &w, keep)
    };
    let stats = writer.finish();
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
