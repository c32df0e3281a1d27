//! Runs many simulations in parallel (rayon) and streams each finished run to the dataset
//! writer, so memory stays flat. A run that fails numerically, or panics, becomes a failed row.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use wiper_core::{SolverOptions, Status, Summary, simulate};

use crate::columns::RunRow;
use crate::dataset::{Journal, sort_by_index};
use crate::error::SweepError;
use crate::output::{Record, base_metadata, record, runs_batch, write_parquet};
use crate::plan::PlannedRun;
use crate::progress::Progress;

/// Runs per part file.
pub const PART_ROWS: usize = 256;
/// A part is also cut after this long, so a long sweep shows results as it goes.
pub const PART_EVERY: Duration = Duration::from_secs(30);

/// Runs one planned simulation; never panics.
pub fn execute(run: &PlannedRun, opts: &SolverOptions) -> RunRow {
    let outcome = catch_unwind(AssertUnwindSafe(|| simulate(&run.params, opts, run.t_end, None)));
    let summary = match outcome {
        Ok(Ok(r)) => r.summary,
        Ok(Err(e)) => Summary::failed(run.t_end, "invalid_input", e.to_string()),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Summary::failed(run.t_end, "panic", format!("solver panicked: {msg}"))
        }
    };
    RunRow { run_id: run.run_id.clone(), index: run.index, params: run.params.clone(), options: opts.clone(), summary }
}

/// The writer thread of one dataset directory: journals every record at once, cuts parts.
pub struct DatasetWriter {
    tx: Sender<Record>,
    handle: JoinHandle<Result<usize, SweepError>>,
}

impl DatasetWriter {
    /// Starts writing parts named `part-{tag}-{seq}.parquet` into `dir`, with `meta` on each.
    pub fn start(dir: &Path, tag: String, meta: Vec<parquet::file::metadata::KeyValue>) -> DatasetWriter {
        let (tx, rx) = channel::<Record>();
        let dir = dir.to_path_buf();
        let handle = std::thread::spawn(move || write_loop(&dir, &tag, meta, rx));
        DatasetWriter { tx, handle }
    }

    pub fn sender(&self) -> Sender<Record> {
        self.tx.clone()
    }

    /// Flushes the last part and returns the number of parts written.
    pub fn finish(self) -> Result<usize, SweepError> {
        drop(self.tx);
        self.handle.join().map_err(|_| SweepError::Usage("the dataset writer panicked".into()))?
    }
}

fn write_loop(
    dir: &Path,
    tag: &str,
    meta: Vec<parquet::file::metadata::KeyValue>,
    rx: Receiver<Record>,
) -> Result<usize, SweepError> {
    let journal_path = |seq: usize| dir.join(format!(".journal-{tag}-{seq:05}.jsonl"));
    let mut seq = 0;
    let mut parts = 0;
    let mut buf: Vec<Record> = Vec::new();
    let mut journal: Option<Journal> = None;
    let mut last = Instant::now();
    let mut flush = |buf: &mut Vec<Record>, journal: &mut Option<Journal>, seq: &mut usize| -> Result<(), SweepError> {
        if buf.is_empty() {
            return Ok(());
        }
        sort_by_index(buf);
        write_parquet(dir, &format!("part-{tag}-{:05}.parquet", *seq), &runs_batch(buf)?, meta.clone())?;
        buf.clear();
        if let Some(j) = journal.take() {
            j.remove()?;
        }
        *seq += 1;
        parts += 1;
        Ok(())
    };
    loop {
        match rx.recv_timeout(Duration::from_millis(500)) {
            Ok(r) => {
                if journal.is_none() {
                    journal = Some(Journal::create(journal_path(seq))?);
                }
                journal.as_mut().expect("journal").append(&r)?;
                buf.push(r);
                if buf.len() >= PART_ROWS || last.elapsed() >= PART_EVERY {
                    flush(&mut buf, &mut journal, &mut seq)?;
                    last = Instant::now();
                }
            }
            Err(RecvTimeoutError::Timeout) => {
                if !buf.is_empty() && last.elapsed() >= PART_EVERY {
                    flush(&mut buf, &mut journal, &mut seq)?;
                    last = Instant::now();
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                flush(&mut buf, &mut journal, &mut seq)?;
                return Ok(parts);
            }
        }
    }
}

/// Runs `runs` on a pool of `jobs` threads (all cores when `None`), sending each finished run to
/// `tx` and returning `keep` of each, in the order of `runs` (`None` for runs not started because
/// `stop` was set). Keep little, so that memory stays flat in long sweeps.
pub fn run_many<T: Send>(
    runs: impl IndexedParallelIterator<Item = PlannedRun>,
    solver: &SolverOptions,
    jobs: Option<usize>,
    tx: &Sender<Record>,
    progress: &Progress,
    stop: &AtomicBool,
    keep: impl Fn(&RunRow) -> T + Sync,
) -> Result<Vec<Option<T>>, SweepError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(j) = jobs {
        b = b.num_threads(j);
    }
    let pool = b.build().map_err(|e| SweepError::Usage(format!("cannot start {jobs:?} threads: {e}")))?;
    let rows = pool.install(|| {
        // One task per run: runs differ in length (a jump ends a run early), and coarse chunks
        // would leave a thread idle at the end (measured: 1.5x instead of 2x on 2 cores).
        runs.with_max_len(1)
            .map_with(tx.clone(), |tx, run| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                let row = execute(&run, solver);
                progress.inc(row.summary.jumped(), row.summary.status == Status::Failed);
                // A closed channel means the writer failed; its error is reported by finish().
                let _ = tx.send(record(&row));
                Some(keep(&row))
            })
            .collect()
    });
    Ok(rows)
}

/// Metadata for the part files of a spec: the spec itself, solver options, shard, and the tool.
pub fn metadata(spec: &crate::spec::Spec, shard: (usize, usize)) -> Vec<parquet::file::metadata::KeyValue> {
    use parquet::file::metadata::KeyValue;
    let o = &spec.solver;
    let mut m = base_metadata();
    m.push(KeyValue::new("wiper_jump.spec".to_string(), spec.source.to_string()));
    m.push(KeyValue::new(
        "wiper_jump.solver".to_string(),
        serde_json::json!({"rtol": o.rtol, "atol": o.atol, "h_max": o.h_max, "max_steps": o.max_steps, "max_events": o.max_events})
            .to_string(),
    ));
    m.push(KeyValue::new("wiper_jump.shard".to_string(), format!("{}/{}", shard.0 + 1, shard.1)));
    m
}

/// A unique tag for the part files of one invocation: shard and start time.
pub fn session_tag(shard: (usize, usize)) -> String {
    let t = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    format!("s{:03}of{:03}-{:x}", shard.0 + 1, shard.1, t)
}

/// The directory of the runs dataset for output directory `out`.
pub fn runs_dir(out: &Path) -> PathBuf {
    out.join("runs")
}
