//! Runs many simulations in parallel (rayon) and streams each finished run to the dataset
//! writer, so memory stays flat. A run that fails numerically, or panics, becomes a failed row.
//! [`RunArgs`] say how `sweep run` and `sweep boundary` run: where, on how many threads, which shard.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::mpsc::Sender;
use std::time::Duration;

use rayon::prelude::*;
use wiper_core::{ErrorKind, SolverOptions, Status, Summary, simulate};

use crate::columns::RunRow;
use crate::dataset::claims::{Claim, Claims};
use crate::error::SweepError;
use crate::halt::Halt;
use crate::id::RunId;
use crate::plan::PlannedRun;
use crate::progress::Progress;
use crate::shard::Shard;
use crate::skip::Skip;

/// How to run a plan (or a boundary search): the output directory, threads, resuming, shard.
#[derive(Clone, Debug)]
pub struct RunArgs {
    /// Output directory; the runs dataset is `out/runs/`.
    pub out: PathBuf,
    pub jobs: Option<usize>,
    pub resume: bool,
    /// Shard (k, n), 0-based k.
    pub shard: Shard,
    pub quiet: bool,
}

/// Runs one planned simulation; never panics.
pub fn execute(run: &PlannedRun, opts: &SolverOptions) -> RunRow {
    let start = std::time::Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| simulate(&run.params, opts, run.span, None)));
    let seconds = Some(start.elapsed().as_secs_f64());
    let summary = match outcome {
        Ok(Ok(r)) => r.summary,
        Ok(Err(e)) => Summary::failed(run.span.t_end, ErrorKind::InvalidInput, e.to_string()),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Summary::failed(run.span.t_end, ErrorKind::Panic, format!("solver panicked: {msg}"))
        }
    };
    RunRow {
        run_id: run.run_id,
        index: run.index,
        params: run.params.clone(),
        options: opts.clone(),
        after_jump: run.span.after_jump,
        summary,
        seconds,
    }
}

/// What happened to one run of [`run_many`].
pub enum Done<T> {
    /// Computed and sent to the writer.
    Ran(T),
    /// Not started: another writer stored it meanwhile (its id).
    StoredElsewhere(RunId),
    /// Not started: halted (a signal, or the writer failed).
    Halted,
}

/// Where the runs of [`run_many`] go and what stops them.
pub struct Workers<'a> {
    pub solver: &'a SolverOptions,
    /// Threads (all cores when `None`).
    pub jobs: Option<usize>,
    /// The writer's channel.
    pub tx: &'a Sender<RunRow>,
    pub progress: &'a Progress,
    pub halt: &'a Halt,
    pub skip: &'a Skip,
    /// This writer's claims: a run is computed only once claimed.
    pub claims: &'a Claims,
}

/// A run of [`run_many`] that a live writer claimed first: waited for.
enum Step<T> {
    Done(Done<T>),
    Claimed(Box<PlannedRun>, String),
}

/// How often a writer waiting for another's claimed runs looks again.
const WAIT: Duration = Duration::from_millis(200);

/// Runs `runs` on a pool of threads, sending each finished run to the writer and returning
/// `keep` of each, in the order of `runs`. Keep little, so that memory stays flat in long sweeps.
/// A run is computed only once this writer has claimed it ([`Claims`]); those another live
/// writer claimed first are waited for until they are stored (asking every writer to commit),
/// or taken over if that writer dies.
pub fn run_many<T: Send>(
    runs: impl IndexedParallelIterator<Item = PlannedRun>,
    w: &Workers<'_>,
    keep: impl Fn(&RunRow) -> T + Sync,
) -> Result<Vec<Done<T>>, SweepError> {
    let Workers { solver, jobs, tx, progress, halt, skip, claims } = *w;
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        b = b.num_threads(j);
    }
    let pool = b.build().map_err(|e| SweepError::Usage(format!("cannot start {jobs:?} threads: {e}")))?;
    let attempt = |tx: &mut Sender<RunRow>, run: PlannedRun| -> Result<Step<T>, SweepError> {
        if halt.halted() {
            return Ok(Step::Done(Done::Halted));
        }
        if skip.contains(run.run_id) {
            progress.inc(false, false);
            return Ok(Step::Done(Done::StoredElsewhere(run.run_id)));
        }
        match claims.take(run.run_id)? {
            Claim::Theirs(tag) => return Ok(Step::Claimed(Box::new(run), tag)),
            Claim::Stored => {
                skip.note_stored(run.run_id);
                progress.inc(false, false);
                return Ok(Step::Done(Done::StoredElsewhere(run.run_id)));
            }
            Claim::Mine => {}
        }
        let row = execute(&run, solver);
        progress.inc(row.summary.jumped(), row.summary.status == Status::Failed);
        let kept = keep(&row);
        // A closed channel means the writer failed; its error is reported by finish().
        if tx.send(row).is_err() {
            halt.writer_failed.store(true, std::sync::atomic::Ordering::SeqCst);
            return Ok(Step::Done(Done::Halted));
        }
        Ok(Step::Done(Done::Ran(kept)))
    };
    // One task per run: runs differ in length (a jump ends a run early), and coarse chunks
    // would leave a thread idle at the end (measured: 1.5x instead of 2x on 2 cores).
    let mut steps: Vec<Step<T>> = pool.install(|| {
        runs.with_max_len(1).map_with(tx.clone(), |tx, run| attempt(tx, run)).collect::<Result<Vec<_>, _>>()
    })?;
    let mut said = false;
    loop {
        let waiting: Vec<&str> =
            steps.iter().filter_map(|s| if let Step::Claimed(_, t) = s { Some(t.as_str()) } else { None }).collect();
        if waiting.is_empty() {
            break;
        }
        if !said {
            progress.say(&format!(
                "waiting for {} run(s) that other writers claimed ({}) to be stored",
                waiting.len(),
                waiting[0]
            ));
            said = true;
        }
        claims.ask_commit()?;
        std::thread::sleep(WAIT);
        pool.install(|| {
            steps.par_iter_mut().with_max_len(1).try_for_each_with(tx.clone(), |tx, s| {
                if let Step::Claimed(run, _) = s {
                    *s = attempt(tx, (**run).clone())?;
                }
                Ok::<(), SweepError>(())
            })
        })?;
    }
    Ok(steps.into_iter().map(|s| if let Step::Done(d) = s { d } else { unreachable!("waited for above") }).collect())
}
