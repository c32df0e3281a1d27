//! The trace of one run (`sweep simulate --trace`) as a Parquet file, streamed: the points go to
//! disk in row groups as the run makes them, so memory stays flat however long the trace; or
//! as Arrow record batches in memory ([`TraceBatches`], for Python).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::types::Int32Type;
use arrow_array::{ArrayRef, BooleanArray, DictionaryArray, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use wiper_core::TracePoint;

use crate::error::SweepError;
use crate::parquet_io::{base_metadata, sync_dir, temp_name};

/// Trace columns: name, unit, value at a point (`lip`: on a compliant lip).
type Extract = fn(&TracePoint, bool) -> f64;
const NUMERIC: &[(&str, &str, Extract)] = &[
    ("t", "s", |p, _| p.t),
    ("theta_deg", "deg", |p, _| p.x[0].to_degrees()),
    ("phi_deg", "deg", |p, _| p.x[2].to_degrees()),
    ("theta_dot", "rad/s", |p, _| p.x[1]),
    ("phi_dot", "rad/s", |p, _| p.x[3]),
    ("n", "N", |p, _| p.n),
    ("f", "N", |p, _| p.f),
    ("v3", "m", |p, _| p.v3),
    ("v3_dot", "m/s", |p, _| p.v3d),
    ("v3_ddot", "m/s^2", |p, _| p.v3dd),
    ("gap", "m", |p, _| p.gap),
    // How deep the tip is in a compliant lip (where the gap is negative); 0 on rigid glass.
    ("penetration", "m", |p, lip| if lip { (-p.gap).max(0.0) } else { 0.0 }),
    ("head_r", "m", |p, _| p.head_r),
    ("head_r_dot", "m/s", |p, _| p.head_r_dot),
];

/// Points per row group: what the writer holds in memory at most (about 10 MB).
pub const ROWS: usize = 65_536;
/// The most points a trace may have (about 6 GB on disk at the 117 bytes a point measured with
/// snappy, Table 1, dt = 1e-6 s): a `--dt` that would exceed it is refused before the run.
pub const MAX_POINTS: f64 = 5e7;
/// Bytes a trace point takes on disk, as measured (for the estimate of a refusal).
const POINT_BYTES: f64 = 117.0;

/// Column names and units of the trace, for docs/cli.md.
pub fn trace_columns() -> Vec<(&'static str, &'static str)> {
    let mut v: Vec<_> = NUMERIC.iter().map(|(n, u, _)| (*n, *u)).collect();
    v.extend([
        ("state", "stick | slip+ | slip- | flight"),
        ("contact", "free | contact+ | contact-"),
        ("event", "bool"),
    ]);
    v
}

/// The schema of a trace: the numeric columns with their units in the field metadata, the
/// state columns dictionary-encoded (categorical in pandas and polars).
fn schema() -> Arc<Schema> {
    let unit = |u: &str| std::collections::HashMap::from([("unit".to_string(), u.to_string())]);
    let mut fields: Vec<Field> =
        NUMERIC.iter().map(|(n, u, _)| Field::new(*n, DataType::Float64, false).with_metadata(unit(u))).collect();
    let cat = DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8));
    fields.push(Field::new("state", cat.clone(), false));
    fields.push(Field::new("contact", cat, false));
    fields.push(Field::new("event", DataType::Boolean, false));
    Arc::new(Schema::new(fields))
}

/// The batch of `pts`, of a run on a compliant lip (`lip`) or on rigid glass.
fn batch(pts: &[TracePoint], lip: bool) -> Result<RecordBatch, arrow_schema::ArrowError> {
    let mut arrays: Vec<ArrayRef> = NUMERIC
        .iter()
        .map(|(_, _, f)| Arc::new(pts.iter().map(|p| f(p, lip)).collect::<Float64Array>()) as ArrayRef)
        .collect();
    arrays.push(Arc::new(pts.iter().map(|p| p.mode.tip.as_str()).collect::<DictionaryArray<Int32Type>>()));
    arrays.push(Arc::new(pts.iter().map(|p| p.mode.contact.as_str()).collect::<DictionaryArray<Int32Type>>()));
    arrays.push(Arc::new(pts.iter().map(|p| Some(p.event)).collect::<BooleanArray>()));
    RecordBatch::try_new(schema(), arrays)
}

/// A trace kept in memory as record batches of [`ROWS`] points, built as the run makes them.
pub struct TraceBatches {
    buf: Vec<TracePoint>,
    batches: Vec<RecordBatch>,
    err: Option<arrow_schema::ArrowError>,
    /// Whether the run is on a compliant lip.
    lip: bool,
}

impl TraceBatches {
    /// No points yet, of a run on a compliant lip (`lip`) or on rigid glass.
    pub fn new(lip: bool) -> TraceBatches {
        TraceBatches { buf: Vec::new(), batches: Vec::new(), err: None, lip }
    }

    /// Takes one point.
    pub fn push(&mut self, p: &TracePoint) {
        self.buf.push(*p);
        if self.buf.len() >= ROWS {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if self.err.is_none() && !self.buf.is_empty() {
            match batch(&self.buf, self.lip) {
                Ok(b) => self.batches.push(b),
                Err(e) => self.err = Some(e),
            }
        }
        self.buf.clear();
    }

    /// The schema (with the tool's metadata and `summary`, JSON, under `wiper_jump.summary`) and
    /// the batches.
    pub fn finish(mut self, summary: String) -> Result<(Arc<Schema>, Vec<RecordBatch>), SweepError> {
        self.flush();
        let bad = |e: arrow_schema::ArrowError| SweepError::Usage(format!("the trace could not be built: {e}"));
        if let Some(e) = self.err.take() {
            return Err(bad(e));
        }
        let mut meta = base_metadata();
        meta.push(KeyValue::new("wiper_jump.summary".to_string(), summary));
        let schema = crate::parquet_io::with_file_metadata(&schema(), &meta);
        let batches = self.batches.into_iter().map(|b| b.with_schema(schema.clone())).collect::<Result<_, _>>();
        Ok((schema, batches.map_err(bad)?))
    }
}

/// Refuses a trace of about `t_end / dt` points above [`MAX_POINTS`], naming the estimate.
pub fn check_size(t_end: f64, dt: f64) -> Result<(), SweepError> {
    let points = t_end / dt;
    if points > MAX_POINTS {
        return Err(SweepError::Usage(format!(
            "--dt {dt:e} s over {t_end} s would trace about {points:.2e} points (about {:.1} GB); the limit is {MAX_POINTS:e} points: use a larger --dt or a shorter span",
            points * POINT_BYTES / 1e9
        )));
    }
    Ok(())
}

/// A trace file being written: points go to a hidden temporary file in row groups of [`ROWS`];
/// [`TraceWriter::finish`] adds the run's summary to the footer and renames it into place.
pub struct TraceWriter {
    dir: PathBuf,
    tmp: PathBuf,
    dst: PathBuf,
    writer: Option<ArrowWriter<File>>,
    buf: Vec<TracePoint>,
    /// The first error on the way (the run goes on; it is reported by `finish`).
    err: Option<SweepError>,
    points: u64,
    /// Whether the run is on a compliant lip.
    lip: bool,
}

impl TraceWriter {
    /// Starts writing the trace to `path` (refused unless new or a regular file), of a run on a
    /// compliant lip (`lip`) or on rigid glass.
    pub fn create(path: &Path, lip: bool) -> Result<TraceWriter, SweepError> {
        let (dir, name) = output_path(path)?;
        std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
        let (tmp, dst) = (dir.join(temp_name(name)), dir.join(name));
        let file = File::create(&tmp).map_err(SweepError::io(&tmp))?;
        crate::signals::track_temp(&tmp);
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(ROWS))
            .set_key_value_metadata(Some(base_metadata()))
            .build();
        let writer = ArrowWriter::try_new(file, schema(), Some(props)).map_err(SweepError::file(&tmp))?;
        Ok(TraceWriter {
            dir: dir.to_path_buf(),
            tmp,
            dst,
            writer: Some(writer),
            buf: Vec::with_capacity(ROWS),
            err: None,
            points: 0,
            lip,
        })
    }

    /// Takes one point (writes a row group when [`ROWS`] are buffered).
    pub fn push(&mut self, p: &TracePoint) {
        self.buf.push(*p);
        self.points += 1;
        if self.buf.len() >= ROWS {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if self.err.is_none()
            && !self.buf.is_empty()
            && let Some(w) = &mut self.writer
            && let Err(e) = batch(&self.buf, self.lip)
                .map_err(SweepError::file(&self.tmp))
                .and_then(|b| w.write(&b).map_err(SweepError::file(&self.tmp)))
        {
            self.err = Some(e);
        }
        self.buf.clear();
    }

    /// Writes the rest and the footer with `summary` (JSON) under `wiper_jump.summary`, and moves
    /// the file into place; the number of points written.
    pub fn finish(mut self, summary: String) -> Result<u64, SweepError> {
        self.flush();
        let mut w = self.writer.take().expect("finished once");
        let result = match self.err.take() {
            Some(e) => Err(e),
            None => (|| {
                w.append_key_value_metadata(KeyValue::new("wiper_jump.summary".to_string(), summary));
                let file = w.into_inner().map_err(SweepError::file(&self.tmp))?;
                file.sync_all().map_err(SweepError::io(&self.tmp))?;
                std::fs::rename(&self.tmp, &self.dst).map_err(SweepError::io(&self.dst))
            })(),
        };
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        crate::signals::untrack_temp(&self.tmp);
        result?;
        sync_dir(&self.dir)?;
        Ok(self.points)
    }
}

impl Drop for TraceWriter {
    /// An unfinished trace (a failed run, a panic) leaves no temporary file behind.
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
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
