//! The writer thread of one process: journals every finished run at once, and commits the runs
//! as a part every [`PART_ROWS`] runs or [`PART_EVERY`].
//!
//! A commit holds the dataset lock, reads the parts that other writers committed since the last
//! look, drops the runs they already stored, and writes the rest; so however many writers share
//! the dataset, no run is stored twice. Any I/O error (a full disk, a vanished directory) ends
//! the thread and raises [`Halt::writer_failed`](crate::halt::Halt::writer_failed), so that the
//! workers stop within a run.

use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::columns::RunRow;
use crate::dataset::journal::Journal;
use crate::dataset::timing::Timing;
use crate::dataset::{Dataset, names, parts};
use crate::error::SweepError;
use crate::halt::Halt;
use crate::id::RunId;
use crate::parquet_io::{read_ids, runs_batch_of, version_in, write_file_via};
use crate::skip::Skip;

/// Runs per part file.
pub const PART_ROWS: usize = 256;
/// A part is also cut after this long, so a long sweep shows results as it goes.
pub const PART_EVERY: Duration = Duration::from_secs(30);
/// How often the writer checks that its journal still exists and looks for runs stored by others.
const TICK: Duration = Duration::from_millis(250);
const LOOK_EVERY: Duration = Duration::from_secs(5);

/// What the writer did.
#[derive(Clone, Debug, Default)]
pub struct WriterStats {
    pub parts: usize,
    pub rows: usize,
    /// Runs this process computed that another writer had committed first (dropped).
    pub duplicates: usize,
}

/// The writer thread.
pub struct DatasetWriter {
    tx: Sender<RunRow>,
    handle: JoinHandle<Result<WriterStats, SweepError>>,
}

struct Writing {
    ds: Arc<Dataset>,
    skip: Arc<Skip>,
    halt: Arc<Halt>,
    /// Parts whose ids have been read (this writer's own among them).
    known: HashSet<String>,
    buf: Vec<RunRow>,
    /// When each buffered run arrived (Unix time, s).
    arrived: HashMap<RunId, f64>,
    journal: Option<Journal>,
    stats: WriterStats,
}

impl DatasetWriter {
    /// Starts the writer of `ds`. `known` are the parts already read at the start.
    pub fn start(ds: Arc<Dataset>, known: HashSet<String>, skip: Arc<Skip>, halt: Arc<Halt>) -> DatasetWriter {
        let (tx, rx) = channel::<RunRow>();
        let handle = std::thread::spawn(move || {
            let halt2 = halt.clone();
            let mut st = Writing {
                ds,
                skip,
                halt,
                known,
                buf: Vec::new(),
                arrived: HashMap::new(),
                journal: None,
                stats: WriterStats::default(),
            };
            let r = st.run(rx);
            if r.is_err() {
                halt2.writer_failed.store(true, Ordering::SeqCst);
            }
            r
        });
        DatasetWriter { tx, handle }
    }

    pub fn sender(&self) -> Sender<RunRow> {
        self.tx.clone()
    }

    /// Commits the last part and returns what the writer did, or its error.
    pub fn finish(self) -> Result<WriterStats, SweepError> {
        drop(self.tx);
        self.handle.join().map_err(|_| SweepError::Usage("the dataset writer panicked".into()))?
    }
}

impl Writing {
    fn run(&mut self, rx: Receiver<RunRow>) -> Result<WriterStats, SweepError> {
        let (mut last_part, mut last_look, mut last_check) = (Instant::now(), Instant::now(), Instant::now());
        let mut asked = crate::dataset::claims::commit_asked(&self.ds.dir);
        loop {
            match rx.recv_timeout(TICK) {
                Ok(r) => {
                    if self.journal.is_none() {
                        let path = names::state_dir(&self.ds.dir)
                            .join(names::journal(&self.ds.namer.tag, self.ds.namer.next()));
                        self.journal = Some(Journal::create(path)?);
                    }
                    self.journal.as_mut().expect("created above").append(&r)?;
                    self.arrived.insert(r.run_id, crate::dataset::timing::now());
                    self.buf.push(r);
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    self.commit(true)?;
                    return Ok(self.stats.clone());
                }
            }
            // Periodic work, whether runs arrive or not.
            let mut now = false;
            if last_check.elapsed() >= TICK {
                self.check_journal()?;
                last_check = Instant::now();
                // A writer waits for runs that others claimed: commit, and look, now.
                let a = crate::dataset::claims::commit_asked(&self.ds.dir);
                now = a != asked;
                asked = a;
            }
            if !self.buf.is_empty() && (now || self.buf.len() >= PART_ROWS || last_part.elapsed() >= PART_EVERY) {
                // While another process holds the lock (a compaction, say), runs go on being
                // journalled, and the commit is tried again at the next tick.
                if self.commit(false)? {
                    last_part = Instant::now();
                }
            } else if (now || last_look.elapsed() >= LOOK_EVERY) && !self.halt.halted() {
                self.look(None)?;
                last_look = Instant::now();
            }
        }
    }

    /// A journal (or runs directory) that no longer exists means the dataset was removed or
    /// replaced.
    fn check_journal(&self) -> Result<(), SweepError> {
        let journal: PathBuf = match &self.journal {
            Some(j) => j.path.clone(),
            None => names::state_dir(&self.ds.dir),
        };
        for path in [&journal, &self.ds.dir] {
            std::fs::metadata(path).map_err(|e| SweepError::Dataset {
                dir: self.ds.dir.clone(),
                msg: format!("{} vanished while the sweep was writing ({e}); the sweep stops", path.display()),
            })?;
        }
        Ok(())
    }

    /// Reads the ids of the parts not read yet; returns which of `buf` they hold.
    fn look(&mut self, buf: Option<&HashSet<RunId>>) -> Result<HashSet<RunId>, SweepError> {
        let mut dup = HashSet::new();
        for p in parts(&self.ds.dir)? {
            if self.known.contains(&p) {
                continue;
            }
            let ids = match read_ids(&self.ds.dir.join(&p), &self.ds.study_key) {
                Ok(ids) => ids,
                // Replaced by a compaction between the listing and the read: its rows are in
                // the new parts, which the next look reads.
                Err(SweepError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(e),
            };
            if let Some(buf) = buf {
                dup.extend(ids.iter().copied().filter(|id| buf.contains(id)));
            }
            self.skip.note(&ids);
            self.known.insert(p);
        }
        Ok(dup)
    }

    /// Commits the buffered runs as one part (see the module docs), then removes the journal.
    /// Without `wait`, does nothing (returns false) while another process holds the lock.
    fn commit(&mut self, wait: bool) -> Result<bool, SweepError> {
        if self.buf.is_empty() {
            return Ok(true);
        }
        let lock = self.ds.lock.clone();
        let held = if wait {
            lock.exclusive()?
        } else {
            match lock.try_exclusive()? {
                Some(h) => h,
                None => return Ok(false),
            }
        };
        let ids: HashSet<RunId> = self.buf.iter().map(|r| r.run_id).collect();
        let mut dup = self.look(Some(&ids))?;
        dup.extend(ids.iter().copied().filter(|&id| self.skip.contains(id)));
        let mut rows = std::mem::take(&mut self.buf);
        rows.retain(|r| !dup.contains(&r.run_id));
        self.stats.duplicates += dup.len();
        if !rows.is_empty() {
            rows.sort_by_key(|r| (r.index, r.run_id));
            let name = names::part(&self.ds.namer.tag, self.ds.namer.next());
            let path = self.ds.dir.join(&name);
            let batch = runs_batch_of(&rows, version_in(&self.ds.meta)).map_err(SweepError::file(&path))?;
            let state = names::state_dir(&self.ds.dir);
            let mut meta = crate::dataset::verify::with_digest(&self.ds.meta, &rows);
            let arrived = std::mem::take(&mut self.arrived);
            if let Some(t) = Timing::of(&self.ds.namer.tag, &rows, |r| arrived.get(&r.run_id).copied()) {
                meta.push(crate::dataset::timing::entry(&[t]));
            }
            write_file_via(&state, &self.ds.dir, &name, &batch, meta)?;
            self.known.insert(name);
            self.stats.parts += 1;
            self.stats.rows += rows.len();
        }
        drop(held);
        if let Some(j) = self.journal.take() {
            j.remove()?;
        }
        Ok(true)
    }
}
