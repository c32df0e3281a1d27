//! The trace of one run (`sweep simulate --trace`) as a Parquet file.

use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use wiper_core::{Run, TracePoint};

use crate::error::SweepError;
use crate::parquet_io::{base_metadata, write_file};

/// Trace columns: name, unit, value.
type Extract = fn(&TracePoint) -> f64;
const NUMERIC: &[(&str, &str, Extract)] = &[
    ("t", "s", |p| p.t),
    ("theta_deg", "deg", |p| p.x[0].to_degrees()),
    ("phi_deg", "deg", |p| p.x[2].to_degrees()),
    ("theta_dot", "rad/s", |p| p.x[1]),
    ("phi_dot", "rad/s", |p| p.x[3]),
    ("n", "N", |p| p.n),
    ("f", "N", |p| p.f),
    ("v3", "m", |p| p.v3),
    ("v3_dot", "m/s", |p| p.v3d),
    ("v3_ddot", "m/s^2", |p| p.v3dd),
    ("gap", "m", |p| p.gap),
    ("head_r", "m", |p| p.head_r),
    ("head_r_dot", "m/s", |p| p.head_r_dot),
];

/// Column names and units of the trace, for the README.
pub fn trace_columns() -> Vec<(&'static str, &'static str)> {
    let mut v: Vec<_> = NUMERIC.iter().map(|(n, u, _)| (*n, *u)).collect();
    v.extend([
        ("state", "stick | slip+ | slip- | flight"),
        ("contact", "free | contact+ | contact-"),
        ("event", "bool"),
    ]);
    v
}

/// Writes the trace of `run` (sampled points and every event point) to `path`.
pub fn write_trace(run: &Run, path: &Path, meta_json: String) -> Result<(), SweepError> {
    let pts = &run.trace;
    let mut fields: Vec<Field> = NUMERIC.iter().map(|(n, _, _)| Field::new(*n, DataType::Float64, false)).collect();
    let mut arrays: Vec<ArrayRef> =
        NUMERIC.iter().map(|(_, _, f)| Arc::new(pts.iter().map(f).collect::<Float64Array>()) as ArrayRef).collect();
    fields.push(Field::new("state", DataType::Utf8, false));
    arrays.push(Arc::new(pts.iter().map(|p| Some(p.mode.tip.as_str())).collect::<StringArray>()));
    fields.push(Field::new("contact", DataType::Utf8, false));
    arrays.push(Arc::new(pts.iter().map(|p| Some(p.mode.contact.as_str())).collect::<StringArray>()));
    fields.push(Field::new("event", DataType::Boolean, false));
    arrays.push(Arc::new(pts.iter().map(|p| Some(p.event)).collect::<BooleanArray>()));
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).map_err(SweepError::file(path))?;
    let (dir, name) = output_path(path)?;
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    let mut meta = base_metadata();
    meta.push(parquet::file::metadata::KeyValue::new("wiper_jump.summary".to_string(), meta_json));
    write_file(dir, name, &batch, meta)?;
    Ok(())
}

/// The directory and file name of an output file, refused unless it is new or a regular file
/// (never a device, a directory, or a symbolic link, whose target would be replaced).
pub fn output_path(path: &Path) -> Result<(&Path, &str), SweepError> {
    let refuse = |why: &str| SweepError::Usage(format!("refusing to write {}: {why}", path.display()));
    let name = path.file_name().and_then(|n| n.to_str()).ok_or_else(|| refuse("it does not name a file"))?;
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            return Err(refuse("it is a symbolic link; give the path of the file itself"));
        }
        Ok(m) if !m.file_type().is_file() => return Err(refuse("it exists and is not a regular file")),
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(SweepError::io(path)(e)),
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Ok((dir, name))
}
