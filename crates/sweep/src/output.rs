//! Parquet output: runs to Arrow record batches (from [`crate::columns`]) and part files
//! written under a hidden temporary name, synced, then renamed, so readers never see a partial file.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::columns::{Kind, RunRow, Value, columns};
use crate::error::SweepError;
use serde_json::Value as Json;

/// The Arrow type of a column kind.
pub fn data_type(kind: Kind) -> DataType {
    match kind {
        Kind::F64 => DataType::Float64,
        Kind::I64 => DataType::Int64,
        Kind::Bool => DataType::Boolean,
        Kind::Str => DataType::Utf8,
    }
}

/// The Arrow schema of the runs dataset.
pub fn runs_schema() -> Arc<Schema> {
    Arc::new(Schema::new(
        columns().iter().map(|c| Field::new(c.name, data_type(c.kind), c.nullable)).collect::<Vec<_>>(),
    ))
}

/// A row as cell values in column order.
pub type Record = Vec<Value>;

/// A run's record.
pub fn record(row: &RunRow) -> Record {
    columns().iter().map(|c| c.value(row)).collect()
}

/// Records to one record batch.
pub fn runs_batch(rows: &[Record]) -> Result<RecordBatch, SweepError> {
    let arrays: Vec<ArrayRef> = columns()
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let vals = rows.iter().map(|r| r[j].clone());
            let a: ArrayRef = match c.kind {
                Kind::F64 => {
                    Arc::new(vals.map(|v| if let Value::F64(x) = v { x } else { None }).collect::<Float64Array>())
                }
                Kind::I64 => {
                    Arc::new(vals.map(|v| if let Value::I64(x) = v { x } else { None }).collect::<Int64Array>())
                }
                Kind::Bool => {
                    Arc::new(vals.map(|v| if let Value::Bool(x) = v { x } else { None }).collect::<BooleanArray>())
                }
                Kind::Str => {
                    Arc::new(vals.map(|v| if let Value::Str(x) = v { x } else { None }).collect::<StringArray>())
                }
            };
            a
        })
        .collect();
    Ok(RecordBatch::try_new(runs_schema(), arrays)?)
}

/// Key-value metadata common to every file: tool version and git commit.
pub fn base_metadata() -> Vec<KeyValue> {
    vec![
        KeyValue::new("wiper_jump.version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        KeyValue::new("wiper_jump.git_commit".to_string(), env!("WIPER_GIT_COMMIT").to_string()),
    ]
}

/// Writes `batch` to `dir/name` atomically: `dir/.name.tmp`, fsync, rename.
pub fn write_parquet(dir: &Path, name: &str, batch: &RecordBatch, meta: Vec<KeyValue>) -> Result<PathBuf, SweepError> {
    let tmp = dir.join(format!(".{name}.tmp"));
    let dst = dir.join(name);
    let io = |e: std::io::Error, p: &Path| SweepError::Io { path: p.to_path_buf(), source: e };
    let file = File::create(&tmp).map_err(|e| io(e, &tmp))?;
    let props =
        WriterProperties::builder().set_compression(Compression::SNAPPY).set_key_value_metadata(Some(meta)).build();
    let mut w = ArrowWriter::try_new(file, batch.schema(), Some(props))?;
    w.write(batch)?;
    let file = w.into_inner()?;
    file.sync_all().map_err(|e| io(e, &tmp))?;
    std::fs::rename(&tmp, &dst).map_err(|e| io(e, &dst))?;
    Ok(dst)
}

/// FNV-1a 64-bit hash, stable across platforms and versions (used for run ids).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x100000001b3))
}

/// The stable id of a run: its parameters, solver options and span, bit for bit.
pub fn run_id(p: &wiper_core::Params, o: &wiper_core::SolverOptions, t_end: f64) -> String {
    let mut s = String::new();
    for info in wiper_core::PARAMS {
        s.push_str(&format!("{}={:016x};", info.name, info.get(p).to_bits()));
    }
    s.push_str(&format!(
        "rtol={:016x};atol={:016x};h_max={:?};max_steps={};max_events={};t_end={:016x}",
        o.rtol.to_bits(),
        o.atol.to_bits(),
        o.h_max.map(f64::to_bits),
        o.max_steps,
        o.max_events,
        t_end.to_bits()
    ));
    format!("{:016x}", fnv1a(s.as_bytes()))
}

/// A record as one JSON object (a journal line), keys in column order.
pub fn record_to_json(r: &Record) -> Json {
    let mut m = serde_json::Map::new();
    for (c, v) in columns().iter().zip(r) {
        let j = match v {
            Value::F64(x) => x.map_or(Json::Null, |x| serde_json::json!(x)),
            Value::I64(x) => x.map_or(Json::Null, |x| serde_json::json!(x)),
            Value::Bool(x) => x.map_or(Json::Null, Json::Bool),
            Value::Str(x) => x.clone().map_or(Json::Null, Json::String),
        };
        m.insert(c.name.to_string(), j);
    }
    Json::Object(m)
}

/// The record of a journal line; `None` if the line is not a complete record (a torn write).
pub fn record_from_json(j: &Json) -> Option<Record> {
    let m = j.as_object()?;
    columns()
        .iter()
        .map(|c| {
            let v = m.get(c.name)?;
            let cell = match (c.kind, v) {
                (_, Json::Null) if c.nullable => match c.kind {
                    Kind::F64 => Value::F64(None),
                    Kind::I64 => Value::I64(None),
                    Kind::Bool => Value::Bool(None),
                    Kind::Str => Value::Str(None),
                },
                (Kind::F64, x) => Value::F64(Some(x.as_f64()?)),
                (Kind::I64, x) => Value::I64(Some(x.as_i64()?)),
                (Kind::Bool, x) => Value::Bool(Some(x.as_bool()?)),
                (Kind::Str, x) => Value::Str(Some(x.as_str()?.to_string())),
            };
            Some(cell)
        })
        .collect()
}
