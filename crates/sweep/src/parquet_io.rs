//! Parquet files of runs: typed rows to Arrow record batches and back (through
//! [`crate::columns`]), and files written atomically: a hidden temporary name, fsync, rename, then
//! an fsync of the directory so that the rename survives a crash. Every error names its file.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::types::Int32Type;
use arrow_array::{
    Array, ArrayRef, BooleanArray, DictionaryArray, Float64Array, Int64Array, RecordBatch, StringArray, cast::AsArray,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::columns::{Column, Kind, RunRow, Value, columns};
use crate::error::SweepError;
use crate::id::RunId;
use crate::stored::{same, stored_cell};

/// The Arrow type of a column kind.
pub fn data_type(kind: Kind) -> DataType {
    match kind {
        Kind::F64 => DataType::Float64,
        Kind::I64 => DataType::Int64,
        Kind::Bool => DataType::Boolean,
        Kind::Str => DataType::Utf8,
        Kind::Cat => DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8)),
    }
}

/// The Arrow schema of the runs dataset, each field with its `unit` (where it has one) and
/// `description` in its metadata, so that `pyarrow.parquet.read_schema(p).field(name).metadata`
/// tells what a column holds.
pub fn runs_schema() -> Arc<Schema> {
    runs_schema_of(wiper_core::RESULTS_VERSION)
}

/// The columns a part of results version `version` holds ([`Column::since`]).
fn columns_of(version: u32) -> impl Iterator<Item = &'static Column> {
    columns().iter().filter(move |c| c.since() <= version)
}

/// The type of a column in parts of results version `version`: the enum-like columns are
/// dictionary-encoded from version 12 on, plain strings before.
fn data_type_of(kind: Kind, version: u32) -> DataType {
    if kind == Kind::Cat && version < 12 { DataType::Utf8 } else { data_type(kind) }
}

/// The schema of the parts of a dataset of results version `version`: a dataset of an earlier
/// version is written in its own schema (its parts stay one schema for directory readers).
pub fn runs_schema_of(version: u32) -> Arc<Schema> {
    Arc::new(Schema::new(
        columns_of(version)
            .map(|c| {
                let mut m = std::collections::HashMap::from([("description".to_string(), c.doc.trim().to_string())]);
                if !c.unit.is_empty() {
                    m.insert("unit".to_string(), c.unit.to_string());
                }
                Field::new(c.name, data_type_of(c.kind, version), c.nullable).with_metadata(m)
            })
            .collect::<Vec<_>>(),
    ))
}

/// `schema` with the file's key-value metadata as its own, so that readers of the Arrow schema
/// (`pq.read_table(p).schema.metadata`, polars) see the study beside the Parquet footer.
pub fn with_file_metadata(schema: &Schema, meta: &[KeyValue]) -> Arc<Schema> {
    let m: std::collections::HashMap<String, String> =
        meta.iter().filter_map(|kv| Some((kv.key.clone(), kv.value.clone()?))).collect();
    Arc::new(schema.clone().with_metadata(m))
}

/// Rows to one record batch.
pub fn runs_batch(rows: &[RunRow]) -> Result<RecordBatch, arrow_schema::ArrowError> {
    runs_batch_of(rows, wiper_core::RESULTS_VERSION)
}

/// Rows to one record batch of the schema of results version `version` ([`runs_schema_of`]).
pub fn runs_batch_of(rows: &[RunRow], version: u32) -> Result<RecordBatch, arrow_schema::ArrowError> {
    let arrays: Vec<ArrayRef> = columns_of(version)
        .map(|c| {
            let vals = rows.iter().map(|r| c.value(r));
            let a: ArrayRef = match c.kind {
                Kind::F64 => Arc::new(vals.map(|v| v.f64()).collect::<Float64Array>()),
                Kind::I64 => Arc::new(vals.map(|v| v.i64()).collect::<Int64Array>()),
                Kind::Bool => Arc::new(vals.map(|v| v.bool()).collect::<BooleanArray>()),
                Kind::Str => Arc::new(vals.map(|v| v.str().map(str::to_string)).collect::<StringArray>()),
                Kind::Cat if version < 12 => {
                    Arc::new(vals.map(|v| v.str().map(str::to_string)).collect::<StringArray>())
                }
                Kind::Cat => {
                    let vals: Vec<Value> = vals.collect();
                    Arc::new(vals.iter().map(Value::str).collect::<DictionaryArray<Int32Type>>())
                }
            };
            a
        })
        .collect();
    RecordBatch::try_new(runs_schema_of(version), arrays)
}

/// The metadata key of a file's results version: that of its values, ids and schema.
pub const RESULTS_VERSION_KEY: &str = "wiper_jump.results_version";

/// The results version that `meta` (a file's, or a writer's) names; this build's without one.
pub fn version_in(meta: &[KeyValue]) -> u32 {
    metadata_value(meta, RESULTS_VERSION_KEY).and_then(|v| v.parse().ok()).unwrap_or(wiper_core::RESULTS_VERSION)
}

/// Key-value metadata common to every file: tool version, git commit and results version.
pub fn base_metadata() -> Vec<KeyValue> {
    base_metadata_of(wiper_core::RESULTS_VERSION)
}

/// [`base_metadata`] of a file of results version `version` (a part of a dataset of that version).
pub fn base_metadata_of(version: u32) -> Vec<KeyValue> {
    vec![
        KeyValue::new("wiper_jump.version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        KeyValue::new("wiper_jump.git_commit".to_string(), env!("WIPER_GIT_COMMIT").to_string()),
        KeyValue::new(RESULTS_VERSION_KEY.to_string(), version.to_string()),
    ]
}

/// Syncs a directory, so that a rename or removal inside it is durable.
pub fn sync_dir(dir: &Path) -> Result<(), SweepError> {
    File::open(dir).and_then(|d| d.sync_all()).map_err(SweepError::io(dir))
}

/// The hidden temporary name under which `name` is written before it is renamed into place.
pub fn temp_name(name: &str) -> String {
    format!(".{name}.tmp")
}

/// Writes `batch` to `dir/name` atomically (see the module docs) and returns its path.
pub fn write_file(dir: &Path, name: &str, batch: &RecordBatch, meta: Vec<KeyValue>) -> Result<PathBuf, SweepError> {
    write_file_via(dir, dir, name, batch, meta)
}

/// [`write_file`], written under a temporary name in `tmp_dir` (on the same filesystem), so
/// that `dir` never holds an unfinished file.
pub fn write_file_via(
    tmp_dir: &Path,
    dir: &Path,
    name: &str,
    batch: &RecordBatch,
    meta: Vec<KeyValue>,
) -> Result<PathBuf, SweepError> {
    let tmp = tmp_dir.join(temp_name(name));
    let dst = dir.join(name);
    crate::signals::track_temp(&tmp);
    let result = (|| {
        let file = File::create(&tmp).map_err(SweepError::io(&tmp))?;
        // The batch's fields, with this file's metadata (not what the batch was read with; the
        // seal is the footer's alone).
        let sealed = crate::dataset::seal::wanted(&meta);
        let in_schema: Vec<KeyValue> =
            meta.iter().filter(|kv| kv.key != crate::dataset::seal::SEAL_KEY).cloned().collect();
        let schema = with_file_metadata(&Schema::new(batch.schema().fields().clone()), &in_schema);
        let batch = RecordBatch::try_new(schema.clone(), batch.columns().to_vec()).map_err(SweepError::file(&tmp))?;
        let props =
            WriterProperties::builder().set_compression(Compression::SNAPPY).set_key_value_metadata(Some(meta)).build();
        let mut w = ArrowWriter::try_new(file, schema, Some(props)).map_err(SweepError::file(&tmp))?;
        w.write(&batch).map_err(SweepError::file(&tmp))?;
        let file = w.into_inner().map_err(SweepError::file(&tmp))?;
        if sealed {
            drop(file);
            crate::dataset::seal::seal(&tmp)?;
        } else {
            file.sync_all().map_err(SweepError::io(&tmp))?;
        }
        std::fs::rename(&tmp, &dst).map_err(SweepError::io(&dst))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    crate::signals::untrack_temp(&tmp);
    result?;
    sync_dir(dir)?;
    Ok(dst)
}

fn open(path: &Path) -> Result<ParquetRecordBatchReaderBuilder<File>, SweepError> {
    let file = File::open(path).map_err(SweepError::io(path))?;
    ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| corrupt(path, e))
}

fn corrupt(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::File {
        path: path.to_path_buf(),
        msg: format!(
            "{e}: this part file is unreadable; move it out of the dataset and run again with --resume to recompute its runs"
        ),
    }
}

/// The key-value metadata of a Parquet file.
fn metadata_unguarded(path: &Path) -> Result<Vec<KeyValue>, SweepError> {
    let b = open(path)?;
    Ok(b.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default())
}

/// One metadata value of a Parquet file.
pub fn metadata_value(meta: &[KeyValue], key: &str) -> Option<String> {
    meta.iter().find(|kv| kv.key == key).and_then(|kv| kv.value.clone())
}

/// The key of a part's study fingerprint in its metadata ([`crate::dataset::study::Study::fingerprint`]).
pub const STUDY_KEY: &str = "wiper_jump.study";

/// The error for a part of another study (or of none).
pub fn foreign(path: &Path, found: Option<&str>, want: &str) -> SweepError {
    let what = match found {
        Some(f) => format!("it is a part of another study (fingerprint {f}, this dataset's is {want})"),
        None => "it carries no study fingerprint (not a part of this wiper-jump)".to_string(),
    };
    SweepError::File {
        path: path.to_path_buf(),
        msg: format!("{what}: move it out of the dataset and run again with --resume to recompute its runs"),
    }
}

/// The run ids of a part file of the study `study` (its fingerprint; only the `run_id` column
/// is read); a part of another study is refused.
fn read_ids_unguarded(path: &Path, study: &str) -> Result<Vec<RunId>, SweepError> {
    let b = open(path)?;
    let meta = b.metadata().file_metadata().key_value_metadata();
    let found = meta.and_then(|m| metadata_value(m, STUDY_KEY));
    if found.as_deref() != Some(study) {
        return Err(foreign(path, found.as_deref(), study));
    }
    let idx = b.schema().index_of("run_id").map_err(|_| corrupt(path, "no run_id column: not a runs dataset"))?;
    let mask = ProjectionMask::roots(b.parquet_schema(), [idx]);
    let mut out = Vec::new();
    for batch in b.with_projection(mask).build().map_err(|e| corrupt(path, e))? {
        let batch = batch.map_err(|e| corrupt(path, e))?;
        let col =
            batch.column(0).as_string_opt::<i32>().ok_or_else(|| corrupt(path, "run_id is not a string column"))?;
        for i in 0..col.len() {
            let id = col
                .value(i)
                .parse::<RunId>()
                .ok()
                .ok_or_else(|| corrupt(path, format!("bad run_id {:?}", col.value(i))))?;
            out.push(id);
        }
    }
    Ok(out)
}

/// Every row of a part file, in file order. `keep(id)` selects the rows to decode (all others
/// are skipped after their id is read).
fn read_rows_unguarded(path: &Path, keep: impl Fn(RunId) -> bool) -> Result<Vec<RunRow>, SweepError> {
    rows_of(path, open(path)?, keep)
}

/// The rows of the part at `path` read by `b` (see [`read_rows`]).
fn rows_of<R: parquet::file::reader::ChunkReader + 'static>(
    path: &Path,
    b: ParquetRecordBatchReaderBuilder<R>,
    keep: impl Fn(RunId) -> bool,
) -> Result<Vec<RunRow>, SweepError> {
    // The file's results version: the columns added after it are absent.
    let version =
        b.metadata().file_metadata().key_value_metadata().map_or(wiper_core::RESULTS_VERSION, |m| version_in(m));
    let mut out = Vec::new();
    for batch in b.build().map_err(|e| corrupt(path, e))? {
        let batch = batch.map_err(|e| corrupt(path, e))?;
        let ids = batch
            .column_by_name("run_id")
            .and_then(|c| c.as_string_opt::<i32>())
            .ok_or_else(|| corrupt(path, "no run_id string column: not a runs dataset"))?;
        let mut wanted = Vec::new();
        for i in 0..batch.num_rows() {
            let id = ids
                .value(i)
                .parse::<RunId>()
                .ok()
                .ok_or_else(|| corrupt(path, format!("bad run_id {:?}", ids.value(i))))?;
            if keep(id) {
                wanted.push(i);
            }
        }
        if wanted.is_empty() {
            continue;
        }
        let mut rows: Vec<RunRow> = vec![RunRow::blank(); wanted.len()];
        let present: Vec<_> = columns()
            .iter()
            .filter_map(|c| match batch.column_by_name(c.name) {
                Some(a) => Some(Ok((c, a))),
                None if c.derived() || c.since() > version => None,
                None => Some(Err(corrupt(path, format!("column {} is missing", c.name)))),
            })
            .collect::<Result<_, _>>()?;
        for (c, a) in &present {
            for (row, &i) in rows.iter_mut().zip(&wanted) {
                let v = stored_cell(c, a, i)
                    .ok_or_else(|| corrupt(path, format!("column {} is of the wrong type", c.name)))?;
                c.set(row, &v).ok_or_else(|| corrupt(path, format!("column {} holds {v:?}", c.name)))?;
            }
        }
        // What readers read is what the row says: each stored cell, derived ones included
        // (`jumped`, `stroke_jump`, `origin`), is the row's own value.
        for (c, a) in &present {
            for (row, &i) in rows.iter().zip(&wanted) {
                let stored = stored_cell(c, a, i)
                    .ok_or_else(|| corrupt(path, format!("column {} is of the wrong type", c.name)))?;
                let own = c.value(row);
                if !same(&stored, &own) {
                    return Err(corrupt(
                        path,
                        format!("column {} of run {} holds {stored:?}, but its row gives {own:?}", c.name, row.run_id),
                    ));
                }
            }
        }
        out.extend(rows);
    }
    Ok(out)
}

thread_local! {
    /// Whether this thread is inside [`guarded`]: its panics are reported as errors, not printed.
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs a read of `path`, a panic of the Parquet decoder on a corrupt file (seen on flipped
/// bits: "Decoder for dict should have been set") becoming an error that names the file, with
/// nothing printed (the panic hook stays quiet inside).
fn guarded<T>(path: &Path, read: impl FnOnce() -> Result<T, SweepError>) -> Result<T, SweepError> {
    static QUIET_HOOK: std::sync::Once = std::sync::Once::new();
    QUIET_HOOK.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !GUARDED.with(|g| g.get()) {
                default(info)
            }
        }));
    });
    GUARDED.with(|g| g.set(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(read));
    GUARDED.with(|g| g.set(false));
    r.unwrap_or_else(|panic| {
        let msg = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "the decoder failed".into());
        Err(corrupt(path, msg))
    })
}

/// The key-value metadata of a Parquet file.
pub fn metadata(path: &Path) -> Result<Vec<KeyValue>, SweepError> {
    guarded(path, || metadata_unguarded(path))
}

/// The run ids of a part file of the study with fingerprint `study` (only its `run_id` column
/// is read); a part of another study is refused with its name.
pub fn read_ids(path: &Path, study: &str) -> Result<Vec<RunId>, SweepError> {
    guarded(path, || read_ids_unguarded(path, study))
}

/// Every row of a part file, in file order. `keep(id)` selects the rows to decode (all others
/// are skipped after their id is read).
pub fn read_rows(path: &Path, keep: impl Fn(RunId) -> bool) -> Result<Vec<RunRow>, SweepError> {
    guarded(path, || read_rows_unguarded(path, keep))
}

/// The key-value metadata and every row of the part at `path`, whose bytes are `data` (read
/// once, and checked by the caller), as [`read_rows`] reads them.
pub fn read_bytes(path: &Path, data: bytes::Bytes) -> Result<(Vec<KeyValue>, Vec<RunRow>), SweepError> {
    guarded(path, || {
        let b = ParquetRecordBatchReaderBuilder::try_new(data).map_err(|e| corrupt(path, e))?;
        let meta = b.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default();
        Ok((meta, rows_of(path, b, |_| true)?))
    })
}

/// The key-value metadata of the Parquet file at `path` whose bytes are `data`.
pub fn metadata_of_bytes(path: &Path, data: bytes::Bytes) -> Result<Vec<KeyValue>, SweepError> {
    guarded(path, || {
        let b = ParquetRecordBatchReaderBuilder::try_new(data).map_err(|e| corrupt(path, e))?;
        Ok(b.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default())
    })
}
