//! Claims: each writer of a dataset names a run in `claims-{tag}.bin` (its id, 8 bytes) before
//! it computes it, holding `claims.lock`, so that writers sharing a dataset compute each run
//! once, whatever its size (without claims they saw each other's runs only at a commit: 256
//! runs or 30 s). A claim binds while its writer lives (its writer lock is held); a writer
//! that finished cleanly ([`Claims::release`] removed its file once its runs were committed)
//! stored its runs, which a look at the parts finds (the claims files are listed first); a dead
//! writer's claims (its file left, its lock free: killed, or failed; or its file removed by
//! another opener and the run in no part) are void, and its runs are taken over.
//!
//! Costs per claim, under `claims.lock`: a listing of the state directory, a look at each other
//! live writer's lock and claims file, and a look at the runs directory (listed when it
//! changed in the last 3 s). On a filesystem that caches directory attributes across machines
//! (NFS), a run can be computed twice (never stored twice: the commit drops it).

use std::collections::{HashMap, HashSet};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::lock::{self, Liveness};
use super::names;
use crate::error::SweepError;
use crate::id::RunId;

/// Who may compute a run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Claim {
    /// This writer: it claimed the run now or before.
    Mine,
    /// A live writer with this tag claimed it first.
    Theirs(String),
    /// A part committed since this writer opened the dataset stores it.
    Stored,
}

/// This writer's claims and what it has read of the others'.
pub struct Claims {
    dir: PathBuf,
    tag: String,
    inner: Mutex<Inner>,
}

struct Inner {
    /// `claims.lock`, opened at the first claim.
    lock: Option<File>,
    /// This writer's claims file, created at its first claim.
    own: Option<File>,
    mine: HashSet<RunId>,
    /// Every other claims file read so far: how far, and the ids it names.
    others: HashMap<String, Theirs>,
    /// The parts read (those seen at the open among them), and the runs they store.
    parts: Parts,
    /// Writers found dead: never probed again (a probe takes a dead writer's lock for a moment,
    /// during which another process would take it for alive).
    dead: HashSet<String>,
}

/// The parts a writer has read, so that a run another writer committed and then released its
/// claim on is never taken: the claims files are listed before the runs directory is looked at,
/// and a writer commits its runs before it removes its claims file.
struct Parts {
    study_key: String,
    /// The prefix of this writer's own part names: its runs are in `mine` already.
    own: String,
    seen: HashSet<String>,
    stored: HashSet<RunId>,
    /// The runs directory's modification time at the last listing.
    mtime: Option<std::time::SystemTime>,
}

#[derive(Default)]
struct Theirs {
    read: u64,
    ids: HashSet<RunId>,
    /// Its file is gone: the writer finished, its runs committed.
    finished: bool,
}

impl Claims {
    /// The claims of writer `tag` of dataset `dir` (registered: its writer lock is held), whose
    /// parts are of the study `study_key`; `seen` are the parts read at the open.
    pub fn new(dir: &Path, tag: &str, study_key: &str, seen: HashSet<String>) -> Claims {
        let own = format!("part-{tag}-");
        let parts = Parts { study_key: study_key.to_string(), own, seen, stored: HashSet::new(), mtime: None };
        let inner =
            Inner { lock: None, own: None, mine: HashSet::new(), others: HashMap::new(), parts, dead: HashSet::new() };
        Claims { dir: dir.to_path_buf(), tag: tag.to_string(), inner: Mutex::new(inner) }
    }

    /// Claims run `id` for this writer, unless a live writer claimed it first.
    pub fn take(&self, id: RunId) -> Result<Claim, SweepError> {
        let mut inner = self.inner.lock().expect("not poisoned");
        if inner.mine.contains(&id) {
            return Ok(Claim::Mine);
        }
        let state = names::state_dir(&self.dir);
        if inner.lock.is_none() {
            let p = state.join(names::CLAIMS_LOCK);
            let f = File::options().read(true).write(true).create(true).truncate(false).open(&p);
            inner.lock = Some(f.map_err(SweepError::io(&p))?);
        }
        let lock = inner.lock.take().expect("opened above");
        if let Err(e) = self.wait(&lock) {
            inner.lock = Some(lock);
            return Err(e);
        }
        let r = self.take_locked(&mut inner, &state, id);
        let _ = lock.unlock();
        inner.lock = Some(lock);
        r
    }

    /// Removes this writer's claims file: call it once every run it claimed is committed, and
    /// before its writer lock is released (a claims file beside a free lock reads as a dead
    /// writer's). A writer that fails or is killed leaves its file, and its claims are void.
    pub fn release(&self) -> Result<(), SweepError> {
        let mut inner = self.inner.lock().expect("not poisoned");
        if inner.own.take().is_some() {
            let p = names::state_dir(&self.dir).join(names::claims(&self.tag));
            std::fs::remove_file(&p).map_err(SweepError::io(&p))?;
        }
        Ok(())
    }

    /// Takes `claims.lock`; as no wait is endless, gives up after the dataset lock's timeout
    /// ([`lock::timeout`]), and at once when the process is interrupted.
    fn wait(&self, lock: &File) -> Result<(), SweepError> {
        let p = names::state_dir(&self.dir).join(names::CLAIMS_LOCK);
        let (limit, start) = (lock::timeout()?, std::time::Instant::now());
        let mut pause = std::time::Duration::from_micros(100);
        loop {
            match lock.try_lock() {
                Ok(()) => return Ok(()),
                Err(std::fs::TryLockError::WouldBlock) => {}
                Err(std::fs::TryLockError::Error(e)) => return Err(SweepError::io(&p)(e)),
            }
            if crate::signals::interrupted() {
                return Err(SweepError::LockWaitInterrupted { dir: self.dir.clone() });
            }
            if start.elapsed() >= limit {
                return Err(SweepError::dataset(
                    &self.dir,
                    format!(
                        "waited {:.0} s for {} (a writer claiming a run holds it for microseconds: is one stopped?)",
                        start.elapsed().as_secs_f64(),
                        p.display()
                    ),
                ));
            }
            std::thread::sleep(pause);
            pause = (pause * 2).min(std::time::Duration::from_millis(50));
        }
    }

    /// Asks every writer of the dataset (this one too) to commit its buffered runs now, by
    /// writing a byte to `claims.lock`, which sets its modification time ([`commit_asked`]):
    /// called by a writer that waits for runs others claimed. (A write needs only the right to
    /// write, where setting the time would need the file's owner.)
    pub fn ask_commit(&self) -> Result<(), SweepError> {
        use std::os::unix::fs::FileExt;
        let p = names::state_dir(&self.dir).join(names::CLAIMS_LOCK);
        let f = File::options().write(true).create(true).truncate(false).open(&p).map_err(SweepError::io(&p))?;
        f.write_at(b"!", 0).map(|_| ()).map_err(SweepError::io(&p))
    }

    fn take_locked(&self, inner: &mut Inner, state: &Path, id: RunId) -> Result<Claim, SweepError> {
        refresh(&self.dir, &self.tag, &mut inner.others, &mut inner.dead)?;
        // After the claims: a writer that released its claims committed its runs before.
        inner.parts.look(&self.dir)?;
        if inner.parts.stored.contains(&id) {
            return Ok(Claim::Stored);
        }
        // A writer whose claims file vanished without its runs in a part did not finish
        // cleanly (killed, and its file removed by another opener): its claims are void.
        if let Some((tag, _)) = inner.others.iter().find(|(_, t)| !t.finished && t.ids.contains(&id)) {
            return Ok(Claim::Theirs(tag.clone()));
        }
        let p = state.join(names::claims(&self.tag));
        if inner.own.is_none() {
            inner.own = Some(File::options().append(true).create(true).open(&p).map_err(SweepError::io(&p))?);
        }
        inner.own.as_mut().expect("created above").write_all(&id.0.to_le_bytes()).map_err(SweepError::io(&p))?;
        inner.mine.insert(id);
        Ok(Claim::Mine)
    }
}

impl Parts {
    /// Reads the ids of the parts committed since the last look. The runs directory is listed
    /// when its modification time changed, or is too recent to tell (the kernel stamps it from
    /// a clock of a few milliseconds' resolution; some filesystems keep whole seconds).
    fn look(&mut self, dir: &Path) -> Result<(), SweepError> {
        let m = std::fs::metadata(dir).and_then(|m| m.modified()).ok();
        let recent = m.and_then(|m| m.elapsed().ok()).is_none_or(|e| e < std::time::Duration::from_secs(3));
        if m == self.mtime && !recent {
            return Ok(());
        }
        self.mtime = m;
        for p in super::files::parts(dir)? {
            if self.seen.contains(&p) || p.starts_with(&self.own) {
                continue;
            }
            match crate::parquet_io::read_ids(&dir.join(&p), &self.study_key) {
                Ok(ids) => self.stored.extend(ids),
                // Compacted away between the listing and the read: its runs are in new parts.
                Err(SweepError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(e),
            }
            self.seen.insert(p);
        }
        Ok(())
    }
}

/// When a writer last asked the writers of dataset `dir` to commit ([`Claims::ask_commit`]):
/// a writer commits when this changes.
pub fn commit_asked(dir: &Path) -> Option<std::time::SystemTime> {
    std::fs::metadata(names::state_dir(dir).join(names::CLAIMS_LOCK)).and_then(|m| m.modified()).ok()
}

/// Reads what the other writers' claims files gained since the last read, and forgets the
/// claims of every writer that is no longer alive (its claims file gone, or its lock free).
fn refresh(
    dir: &Path,
    own: &str,
    others: &mut HashMap<String, Theirs>,
    dead: &mut HashSet<String>,
) -> Result<(), SweepError> {
    let state = names::state_dir(dir);
    let tags: HashSet<String> = super::files::state_files(dir)?
        .iter()
        .filter_map(|n| names::claims_tag(n))
        .filter(|t| *t != own && !dead.contains(*t))
        .map(str::to_string)
        .collect();
    for (t, th) in others.iter_mut() {
        th.finished |= !tags.contains(t);
    }
    for tag in tags {
        let file = state.join(names::claims(&tag));
        // Dead: its lock free and its claims file still there (a writer removes the file
        // before it frees the lock).
        if let Liveness::Dead(_) = lock::probe(dir, &tag)?
            && file.exists()
        {
            others.remove(&tag);
            dead.insert(tag);
            continue;
        }
        let t = others.entry(tag.clone()).or_default();
        let p = state.join(names::claims(&tag));
        let mut f = match File::open(&p) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                t.finished = true;
                continue;
            }
            Err(e) => return Err(SweepError::io(&p)(e)),
        };
        f.seek(SeekFrom::Start(t.read)).map_err(SweepError::io(&p))?;
        let mut buf = Vec::new();
        f.read_to_end(&mut buf).map_err(SweepError::io(&p))?;
        // Whole ids only: a claim being written is read at the next refresh.
        let whole = buf.len() / 8 * 8;
        t.ids.extend(buf[..whole].chunks_exact(8).map(|c| RunId(u64::from_le_bytes(c.try_into().expect("8 bytes")))));
        t.read += whole as u64;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::lock::{WriterCommand, WriterInfo, WriterLock};
    use crate::shard::Shard;

    fn writer(dir: &Path, tag: &str) -> WriterLock {
        std::fs::create_dir_all(names::state_dir(dir)).unwrap();
        let info = WriterInfo::new(WriterCommand::Run, "t", "h", Shard { index: 0, count: 1 });
        WriterLock::register(dir, tag, &info).unwrap()
    }

    #[test]
    fn a_live_writers_claim_binds_and_a_dead_ones_is_taken_over() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("runs");
        let (wa, _wb) = (writer(&dir, "s001of001-a"), writer(&dir, "s001of001-b"));
        let new = |tag: &str| Claims::new(&dir, tag, "k", HashSet::new());
        let (a, b) = (new("s001of001-a"), new("s001of001-b"));
        assert_eq!(a.take(RunId(1)).unwrap(), Claim::Mine);
        assert_eq!(a.take(RunId(1)).unwrap(), Claim::Mine, "a claim is kept");
        assert_eq!(b.take(RunId(1)).unwrap(), Claim::Theirs("s001of001-a".into()));
        assert_eq!(b.take(RunId(2)).unwrap(), Claim::Mine);
        assert_eq!(a.take(RunId(2)).unwrap(), Claim::Theirs("s001of001-b".into()));
        // Writer a dies (its lock released, its claims file left behind, as by SIGKILL).
        drop(a);
        drop(wa);
        assert!(names::state_dir(&dir).join(names::claims("s001of001-a")).exists());
        assert_eq!(b.take(RunId(1)).unwrap(), Claim::Mine, "a dead writer's claim is void");
        // A claims file gone: the runs in parts are stored (the integration tests), a claimed
        // run in none is void (its writer did not finish cleanly: another opener removed the
        // file of a killed writer), so that no one waits for it forever.
        let (_wc, c) = (writer(&dir, "s001of001-c"), new("s001of001-c"));
        assert_eq!(c.take(RunId(2)).unwrap(), Claim::Theirs("s001of001-b".into()));
        b.release().unwrap();
        assert!(!names::state_dir(&dir).join(names::claims("s001of001-b")).exists());
        assert_eq!(c.take(RunId(2)).unwrap(), Claim::Mine);
    }

    /// The cost of a claim, beside one other live writer with 10,000 claims and 50 parts in the
    /// runs directory: `cargo test --release -p sweep --lib claim_cost -- --ignored --nocapture`.
    #[test]
    #[ignore = "prints the cost of a claim"]
    fn claim_cost() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("runs");
        std::fs::create_dir_all(&dir).unwrap();
        for i in 0..50 {
            std::fs::write(dir.join(format!(".x{i}")), b"").unwrap();
        }
        let (_wa, _wb) = (writer(&dir, "s001of001-a"), writer(&dir, "s001of001-b"));
        let (a, b) = (
            Claims::new(&dir, "s001of001-a", "k", HashSet::new()),
            Claims::new(&dir, "s001of001-b", "k", HashSet::new()),
        );
        for i in 0..10_000 {
            a.take(RunId(i)).unwrap();
        }
        let t = std::time::Instant::now();
        for i in 10_000..20_000 {
            assert_eq!(b.take(RunId(i)).unwrap(), Claim::Mine);
        }
        eprintln!("{:.1} µs per claim beside one other live writer", t.elapsed().as_secs_f64() / 1e4 * 1e6);
    }
}
