//! `sweep compact` and `sweep merge`: many small parts into a few, and datasets written in
//! separate directories into one. Both run under the dataset lock and drop duplicate runs.
//!
//! Compaction writes the new parts under temporary names in the state directory, then commits
//! by renaming a log (`compact-{tag}.json`) that lists the new parts and the old ones they replace; only then
//! are the new parts renamed into place and the old ones removed. Killed before the log, the
//! temporary files are removed by the next holder of the lock; killed after it, the next holder
//! completes the log. No row is lost either way.
//!
//! The swap itself is in [`super::swap`].

use std::collections::HashSet;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use super::files::parts;
use super::names::{self, Namer};
use super::recover::Recovery;
use super::study::Study;
use super::swap::{Log, complete};
use crate::columns::{Digest, RunRow};
use crate::error::SweepError;
use crate::parquet_io::{read_ids, runs_batch_of, runs_schema_of, sync_dir, temp_name, version_in};

/// Rows per record batch (and row group) while streaming.
const BATCH_ROWS: usize = 8192;

/// What a compaction or merge did.
#[derive(Clone, Debug, Default)]
pub struct CompactReport {
    pub parts_before: usize,
    pub parts_after: usize,
    pub rows_before: usize,
    pub rows_after: usize,
    /// Rows dropped because their run was stored already.
    pub duplicates: usize,
    pub recovery: Recovery,
    pub interrupted: bool,
    /// How the swap of a compaction's parts went: one exchange of directories, or the renames
    /// in which a reader listing the directory could see runs twice ([`super::swap`]).
    pub swap: Option<super::swap::Swap>,
    /// Whether this compaction sealed a dataset begun before seals (every part rewritten).
    pub sealed_now: bool,
}

/// Streams rows into part files of at most `max_rows` rows each, written in the state directory.
struct Sink {
    dir: PathBuf,
    state: PathBuf,
    namer: Namer,
    meta: Vec<KeyValue>,
    max_rows: usize,
    /// Write under temporary names (compaction) or publish each file when it is complete (merge).
    hidden: bool,
    buf: Vec<RunRow>,
    /// The file being written: its writer, name, rows and their checksum.
    current: Option<(ArrowWriter<File>, String, usize, Digest)>,
    /// (temporary name, final name) of every file completed.
    done: Vec<(String, String)>,
    /// The timings of the parts read since the last part closed, for the next one to carry.
    timing: Vec<super::timing::Timing>,
}

impl Sink {
    /// The results version of the parts it writes (that of the dataset's study).
    fn version(&self) -> u32 {
        version_in(&self.meta)
    }

    fn new(dir: &Path, namer: &Namer, meta: &[KeyValue], max_rows: usize, hidden: bool) -> Sink {
        Sink {
            dir: dir.to_path_buf(),
            state: names::state_dir(dir),
            namer: namer.clone(),
            meta: meta.to_vec(),
            max_rows,
            hidden,
            buf: Vec::new(),
            current: None,
            done: Vec::new(),
            timing: Vec::new(),
        }
    }

    fn push(&mut self, row: RunRow) -> Result<(), SweepError> {
        self.buf.push(row);
        let room = self.max_rows - self.current.as_ref().map_or(0, |c| c.2);
        if self.buf.len() >= BATCH_ROWS.min(room) {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), SweepError> {
        if self.buf.is_empty() {
            return Ok(());
        }
        if self.current.is_none() {
            let name = names::part(&self.namer.tag, self.namer.next());
            let tmp = self.state.join(temp_name(&name));
            let file = File::create(&tmp).map_err(SweepError::io(&tmp))?;
            let props = WriterProperties::builder()
                .set_compression(Compression::SNAPPY)
                .set_max_row_group_row_count(Some(BATCH_ROWS * 8))
                .set_key_value_metadata(Some(self.meta.clone()))
                .build();
            let schema = crate::parquet_io::with_file_metadata(&runs_schema_of(self.version()), &self.meta);
            let w = ArrowWriter::try_new(file, schema, Some(props)).map_err(SweepError::file(&tmp))?;
            self.current = Some((w, name, 0, Digest::new(self.version())));
        }
        let version = self.version();
        let (w, name, n, digest) = self.current.as_mut().expect("opened above");
        let tmp = self.state.join(temp_name(name));
        let schema = crate::parquet_io::with_file_metadata(&runs_schema_of(version), &self.meta);
        let batch =
            runs_batch_of(&self.buf, version).and_then(|b| b.with_schema(schema)).map_err(SweepError::file(&tmp))?;
        w.write(&batch).map_err(SweepError::file(&tmp))?;
        self.buf.iter().for_each(|r| digest.add(r));
        *n += self.buf.len();
        self.buf.clear();
        if *n >= self.max_rows {
            self.close()?;
        }
        Ok(())
    }

    fn close(&mut self) -> Result<(), SweepError> {
        let Some((mut w, name, _, digest)) = self.current.take() else { return Ok(()) };
        w.append_key_value_metadata(super::verify::digest_entry(&digest));
        if !self.timing.is_empty() {
            w.append_key_value_metadata(super::timing::entry(&std::mem::take(&mut self.timing)));
        }
        w.append_key_value_metadata(super::seal::placeholder());
        let tmp_name = temp_name(&name);
        let tmp = self.state.join(&tmp_name);
        drop(w.into_inner().map_err(SweepError::file(&tmp))?);
        super::seal::seal(&tmp)?;
        if !self.hidden {
            let dst = self.dir.join(&name);
            std::fs::rename(&tmp, &dst).map_err(SweepError::io(&dst))?;
            sync_dir(&self.dir)?;
        }
        self.done.push((tmp_name, name));
        Ok(())
    }

    fn finish(mut self) -> Result<Vec<(String, String)>, SweepError> {
        self.flush()?;
        self.close()?;
        Ok(self.done)
    }
}

/// Compacts dataset `dir` (held under its lock by the caller's [`super::Dataset`]) into parts of
/// at most `max_rows` rows, dropping duplicate runs. Stops without a change when `stop` is set.
pub fn compact(
    dir: &Path,
    study: &Study,
    namer: &Namer,
    meta: &[KeyValue],
    max_rows: usize,
    stop: &AtomicBool,
) -> Result<CompactReport, SweepError> {
    let mut r = CompactReport::default();
    let old = parts(dir)?;
    r.parts_before = old.len();
    let mut seen = HashSet::new();
    let mut sink = Sink::new(dir, namer, meta, max_rows, true);
    let state = names::state_dir(dir);
    let abort = |sink: Sink| {
        for (tmp, _) in sink.done {
            let _ = std::fs::remove_file(state.join(tmp));
        }
        if let Some((_, name, _, _)) = sink.current {
            let _ = std::fs::remove_file(state.join(temp_name(&name)));
        }
    };
    // A part without a seal (of a dataset begun before seals) is rewritten, sealed, even alone.
    let mut all_sealed = true;
    for p in &old {
        if stop.load(Ordering::Relaxed) {
            abort(sink);
            r.interrupted = true;
            return Ok(r);
        }
        all_sealed &= matches!(super::seal::check(&dir.join(p)), Ok(super::seal::Seal::Intact));
        sink.timing
            .extend(crate::parquet_io::metadata(&dir.join(p)).map(|m| super::timing::read(&m)).unwrap_or_default());
        let rows = match super::verify::verified_rows(&dir.join(p), study) {
            Ok(rows) => rows,
            Err(e) => {
                abort(sink);
                return Err(e);
            }
        };
        for row in rows {
            r.rows_before += 1;
            if seen.insert(row.run_id) {
                r.rows_after += 1;
                if let Err(e) = sink.push(row) {
                    abort(sink);
                    return Err(e);
                }
            } else {
                r.duplicates += 1;
            }
        }
    }
    if old.len() <= 1 && r.duplicates == 0 && all_sealed {
        abort(sink);
        r.parts_after = old.len();
        return Ok(r);
    }
    let new = sink.finish()?;
    r.parts_after = new.len();
    let log_name = names::compact_log(&namer.tag);
    let log = state.join(&log_name);
    let tmp = state.join(temp_name(&log_name));
    let text = serde_json::to_string(&Log { new, old }).expect("plain values");
    (|| {
        let mut f = File::create(&tmp)?;
        std::io::Write::write_all(&mut f, text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, &log)
    })()
    .map_err(SweepError::io(&log))?;
    sync_dir(&state)?;
    r.swap = Some(complete(dir, &log)?);
    Ok(r)
}

/// A dataset a merge reads: its runs directory and its study.
pub struct MergeSource<'a> {
    pub runs: &'a Path,
    pub study: &'a Study,
}

/// Merges the runs of `sources` into `dir`,
/// dropping runs already stored; each new part is published when complete, and a source part
/// that cannot be verified stops the merge. Call it holding the lock of `dir`.
pub fn merge(
    dir: &Path,
    sources: &[MergeSource<'_>],
    namer: &Namer,
    meta: &[KeyValue],
    max_rows: usize,
    stop: &AtomicBool,
) -> Result<CompactReport, SweepError> {
    let mut r = CompactReport::default();
    let mut seen = HashSet::new();
    let key = crate::parquet_io::metadata_value(meta, crate::parquet_io::STUDY_KEY).unwrap_or_default();
    for p in parts(dir)? {
        seen.extend(read_ids(&dir.join(p), &key)?);
    }
    let mut sink = Sink::new(dir, namer, meta, max_rows, false);
    for &MergeSource { runs: src, study } in sources {
        // Held shared while the source is read, so that no compaction of it interferes.
        let lock = super::lock::DatasetLock::open(src).ok();
        let _held = lock.as_ref().map(|l| l.shared()).transpose()?;
        for p in parts(src)? {
            if stop.load(Ordering::Relaxed) {
                r.interrupted = true;
                break;
            }
            r.parts_before += 1;
            sink.timing.extend(
                crate::parquet_io::metadata(&src.join(&p)).map(|m| super::timing::read(&m)).unwrap_or_default(),
            );
            for row in super::verify::verified_rows(&src.join(&p), study)? {
                r.rows_before += 1;
                if seen.insert(row.run_id) {
                    r.rows_after += 1;
                    sink.push(row)?;
                } else {
                    r.duplicates += 1;
                }
            }
        }
    }
    let new = sink.finish()?;
    r.parts_after = new.len();
    Ok(r)
}
