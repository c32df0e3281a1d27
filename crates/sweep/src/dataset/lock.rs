//! Locks of a dataset, with `flock(2)` advisory locks (`std::fs::File::lock`), in its state
//! directory:
//!
//! * `lock`, the dataset lock: held exclusively while a part is committed, dead writers are
//!   recovered, the study is updated or the dataset is compacted; held shared by `sweep status`.
//!   Each of these holds it briefly; computing runs never does.
//! * `writer-{tag}.lock`: each writer holds its own for its whole life. A writer whose lock can
//!   be taken is dead (killed, crashed, or finished), and only then are its journals recovered.
//!   The file is locked under a temporary name before it is renamed into place, so that it is
//!   never seen unlocked while its writer lives.
//!
//! This relies on locks that every machine writing the dataset sees: true on local filesystems,
//! NFSv4 and NFSv3 with lockd, GPFS, BeeGFS and Lustre mounted with `-o flock`.
//!
//! No wait is endless: a wait for the dataset lock gives up after [`timeout`] (an error that
//! names the holder: the exclusive holder writes who it is into `lock` while it holds it), and
//! at once when the process is interrupted.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::names;
use crate::error::SweepError;
use crate::shard::Shard;

fn lock_error(path: &Path, e: std::io::Error) -> SweepError {
    SweepError::dataset(
        path.parent().unwrap_or(path),
        format!(
            "cannot lock {}: {e}. This filesystem does not give file locks (flock); write each shard into its own directory and combine them with `sweep merge` (docs/sharding.md)",
            path.display()
        ),
    )
}

/// The dataset lock (`lock`).
#[derive(Debug)]
pub struct DatasetLock {
    /// The runs directory it locks.
    dir: PathBuf,
    path: PathBuf,
    file: File,
}

/// Holds the dataset lock until dropped.
pub struct Held<'a> {
    file: &'a File,
    /// Whether this holder wrote who it is into the file (removed again on release).
    signed: bool,
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        if self.signed {
            let _ = self.file.set_len(0);
        }
        let _ = self.file.unlock();
    }
}

/// Opens a lock file for reading and writing (NFS emulates flock with fcntl locks, which need
/// a writable descriptor for an exclusive lock and a readable one for a shared lock); where the
/// file may not be written, for reading only (enough for shared locks on local filesystems).
fn open_lock_file(path: &Path, create: bool) -> std::io::Result<File> {
    match OpenOptions::new().create(create).truncate(false).read(true).write(true).open(path) {
        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied || e.raw_os_error() == Some(30) => File::open(path),
        r => r,
    }
}

/// The default of [`timeout`].
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(600);
/// The environment variable that sets [`timeout`], in seconds.
pub const TIMEOUT_VAR: &str = "WIPER_JUMP_LOCK_TIMEOUT";

/// How long a wait for the dataset lock lasts before it fails: `WIPER_JUMP_LOCK_TIMEOUT`
/// seconds (a positive number), or 600 s. Locks are held for milliseconds by commits, and by
/// `sweep compact`, `merge` and `status` for as long as they read the dataset.
pub fn timeout() -> Result<Duration, SweepError> {
    match std::env::var(TIMEOUT_VAR) {
        Err(_) => Ok(DEFAULT_TIMEOUT),
        Ok(v) => v
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|s| *s > 0.0 && *s <= 1e9)
            .map(Duration::from_secs_f64)
            .ok_or_else(|| SweepError::Usage(format!("{TIMEOUT_VAR} = {v:?}: not a number of seconds in (0, 1e9]"))),
    }
}

static WHO: OnceLock<String> = OnceLock::new();

/// Names this process in the locks it holds (the binary calls it with its command line).
pub fn set_holder(command: &str) {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let _ = WHO.set(format!("`{command}` (pid {} on {})", std::process::id(), host.trim()));
}

fn who() -> &'static str {
    WHO.get().map_or("a wiper-jump process", String::as_str)
}

/// How to wait.
#[derive(Clone, Copy, PartialEq)]
enum WaitFor {
    Exclusive,
    Shared,
}

impl DatasetLock {
    /// Opens (creating it if needed) the lock file of the dataset directory `dir`, whose state
    /// directory must exist.
    pub fn open(dir: &Path) -> Result<DatasetLock, SweepError> {
        let path = names::state_dir(dir).join(names::LOCK);
        let file = open_lock_file(&path, true).map_err(SweepError::io(&path))?;
        Ok(DatasetLock { dir: dir.to_path_buf(), path, file })
    }
    /// Waits for the lock, exclusively (see the module docs: not endlessly).
    pub fn exclusive(&self) -> Result<Held<'_>, SweepError> {
        self.wait(WaitFor::Exclusive)
    }
    /// Takes the lock exclusively if no one holds it.
    pub fn try_exclusive(&self) -> Result<Option<Held<'_>>, SweepError> {
        match self.file.try_lock() {
            Ok(()) => Ok(Some(self.sign())),
            Err(TryLockError::WouldBlock) => Ok(None),
            Err(TryLockError::Error(e)) => Err(lock_error(&self.path, e)),
        }
    }
    /// Waits for the lock, shared with other readers (not endlessly).
    pub fn shared(&self) -> Result<Held<'_>, SweepError> {
        self.wait(WaitFor::Shared)
    }

    /// Tries the lock until it is free (polling, from 1 ms to 100 ms apart), the timeout passes,
    /// or the process is interrupted.
    fn wait(&self, kind: WaitFor) -> Result<Held<'_>, SweepError> {
        let (limit, start) = (timeout()?, Instant::now());
        let mut pause = Duration::from_millis(1);
        loop {
            let r = match kind {
                WaitFor::Exclusive => self.file.try_lock(),
                WaitFor::Shared => self.file.try_lock_shared(),
            };
            match r {
                Ok(()) if kind == WaitFor::Exclusive => return Ok(self.sign()),
                Ok(()) => return Ok(Held { file: &self.file, signed: false }),
                Err(TryLockError::WouldBlock) => {}
                Err(TryLockError::Error(e)) => return Err(lock_error(&self.path, e)),
            }
            let dir = &self.dir;
            if crate::signals::interrupted() {
                return Err(SweepError::LockWaitInterrupted { dir: dir.to_path_buf() });
            }
            let waited = start.elapsed();
            if waited >= limit {
                return Err(SweepError::dataset(
                    dir,
                    format!(
                        "waited {:.0} s for the dataset lock ({}), held by {}; wait for it, or set {TIMEOUT_VAR} (seconds) to wait longer",
                        waited.as_secs_f64(),
                        self.path.display(),
                        self.holder()
                    ),
                ));
            }
            std::thread::sleep(pause.min(limit - waited));
            pause = (pause * 2).min(Duration::from_millis(100));
        }
    }

    /// The lock, held exclusively, signed with who holds it (where the file can be written).
    fn sign(&self) -> Held<'_> {
        let line = format!("{} since unix time {}\n", who(), unix_now());
        let mut f = &self.file;
        let signed = f.set_len(0).is_ok() && f.rewind().is_ok() && f.write_all(line.as_bytes()).is_ok();
        Held { file: &self.file, signed }
    }

    /// Who holds the lock, as far as the files tell: the exclusive holder's signature, else the
    /// live writers of the dataset (a shared holder, such as `sweep status`, signs nothing).
    fn holder(&self) -> String {
        let mut s = String::new();
        let _ = (&self.file).rewind().and_then(|_| (&self.file).read_to_string(&mut s));
        let signed = s.trim();
        let stale = if signed.is_empty() {
            String::new()
        } else {
            match signed_by(signed) {
                Signer::Alive | Signer::Unknown => return signed.to_string(),
                Signer::Dead => format!(
                    "; the signature in the lock file, {signed}, is stale: that process is dead (killed while it held the lock, which the system then released)"
                ),
                Signer::OtherHost => format!(
                    "; the signature in the lock file, {signed}, is of another host, whose processes this one cannot see: if that process is gone, it is stale"
                ),
            }
        };
        let dir = &self.dir;
        let live: Vec<String> = writer_tags(dir)
            .unwrap_or_default()
            .iter()
            .filter_map(|tag| match probe(dir, tag) {
                Ok(Liveness::Alive(w)) => Some(format!("sweep {} (pid {} on {})", w.command, w.pid, w.host)),
                _ => None,
            })
            .collect();
        if live.is_empty() {
            format!(
                "a reader that holds it shared (`sweep status`, or a merge reading this dataset as a source){stale}"
            )
        } else {
            format!("a reader that holds it shared (such as `sweep status`); live writers: {}{stale}", live.join(", "))
        }
    }
}

/// Who signed a lock file, as far as this host can tell.
enum Signer {
    Alive,
    Dead,
    OtherHost,
    /// A signature without a pid and host.
    Unknown,
}

/// The process that signed a lock file (`… (pid N on HOST) since …`).
fn signed_by(signed: &str) -> Signer {
    let parsed = (|| {
        let (pid, rest) = signed.rsplit_once("(pid ")?.1.split_once(" on ")?;
        Some((pid.trim().parse::<u32>().ok()?, rest.split_once(')')?.0.trim().to_string()))
    })();
    let Some((pid, host)) = parsed else { return Signer::Unknown };
    let here = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    match (here.trim() == host, Path::new(&format!("/proc/{pid}")).exists()) {
        (false, _) => Signer::OtherHost,
        (true, true) => Signer::Alive,
        (true, false) => Signer::Dead,
    }
}

fn unix_now() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0)
}

/// The command a writer runs: as the study's plans and the writers' lock files spell it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WriterCommand {
    /// `sweep run`: a plan's runs (expected).
    #[default]
    Run,
    /// `sweep boundary`: a search's runs (found as it goes).
    Boundary,
    /// `sweep compact`.
    Compact,
    /// `sweep merge`.
    Merge,
}

impl WriterCommand {
    /// The subcommand's name.
    pub fn as_str(self) -> &'static str {
        match self {
            WriterCommand::Run => "run",
            WriterCommand::Boundary => "boundary",
            WriterCommand::Compact => "compact",
            WriterCommand::Merge => "merge",
        }
    }
}

impl std::fmt::Display for WriterCommand {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a writer says about itself in its lock file (for `sweep status` and for refusals).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WriterInfo {
    pub pid: u32,
    pub host: String,
    /// What it runs.
    pub command: WriterCommand,
    /// The spec's name and the hash of its text.
    pub spec: String,
    pub spec_hash: String,
    /// `K/N`.
    pub shard: String,
    /// Unix time of the start (s).
    pub started: u64,
}

impl WriterInfo {
    pub fn new(command: WriterCommand, spec: &str, spec_hash: &str, shard: Shard) -> WriterInfo {
        WriterInfo {
            pid: std::process::id(),
            host: std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default().trim().to_string(),
            command,
            spec: spec.into(),
            spec_hash: spec_hash.into(),
            shard: shard.to_string(),
            started: unix_now(),
        }
    }
    /// The writer's shard.
    pub fn shard(&self) -> Option<Shard> {
        Shard::parse(&self.shard).ok()
    }
}

/// This process's registration as a writer of a dataset; released when dropped.
#[derive(Debug)]
pub struct WriterLock {
    pub tag: String,
    path: PathBuf,
    file: Option<File>,
}

impl WriterLock {
    /// Registers writer `tag` in `dir`: writes its info under a temporary name, locks it, then
    /// renames it into place. Call it holding the dataset lock, under which temporary files of
    /// others are removed as leftovers.
    pub fn register(dir: &Path, tag: &str, info: &WriterInfo) -> Result<WriterLock, SweepError> {
        let state = names::state_dir(dir);
        let path = state.join(names::writer_lock(tag));
        let tmp = state.join(crate::parquet_io::temp_name(&names::writer_lock(tag)));
        let text = serde_json::to_string(info).expect("plain values");
        std::fs::write(&tmp, text).map_err(SweepError::io(&tmp))?;
        let file = open_lock_file(&tmp, false).map_err(SweepError::io(&tmp))?;
        file.lock().map_err(|e| lock_error(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(SweepError::io(&path))?;
        Ok(WriterLock { tag: tag.to_string(), path, file: Some(file) })
    }
}

impl Drop for WriterLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        drop(self.file.take());
    }
}

/// Whether another writer is alive.
pub enum Liveness {
    Alive(WriterInfo),
    /// Dead; the lock is held (if the file exists) until this is dropped, so that no one else
    /// recovers the same writer.
    Dead(Option<File>),
}

/// Probes writer `tag` of `dir` (never this process's own tag: with POSIX-emulated locks, as on
/// NFS, a process can always take its own lock).
pub fn probe(dir: &Path, tag: &str) -> Result<Liveness, SweepError> {
    let path = names::state_dir(dir).join(names::writer_lock(tag));
    let mut file = match open_lock_file(&path, false) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Liveness::Dead(None)),
        Err(e) => return Err(SweepError::io(&path)(e)),
    };
    match file.try_lock() {
        Ok(()) => Ok(Liveness::Dead(Some(file))),
        Err(TryLockError::WouldBlock) => {
            let mut s = String::new();
            let _ = file.read_to_string(&mut s);
            Ok(Liveness::Alive(serde_json::from_str(&s).unwrap_or_default()))
        }
        Err(TryLockError::Error(e)) => Err(lock_error(&path, e)),
    }
}

/// The tags of every writer lock file of dataset `dir`.
pub fn writer_tags(dir: &Path) -> Result<Vec<String>, SweepError> {
    let mut v: Vec<String> =
        super::files::state_files(dir)?.iter().filter_map(|n| names::writer_lock_tag(n).map(str::to_string)).collect();
    v.sort();
    Ok(v)
}
