//! A runs dataset on disk: a directory of `part-*.parquet` files and, while a sweep is running,
//! hidden journals (`.journal-*.jsonl`, one completed run per line) that make a killed sweep lose
//! only the runs in flight. `--resume` turns leftover journals into parts and skips done runs.

use std::collections::HashSet;
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use arrow_array::{Array, StringArray};
use parquet::arrow::ProjectionMask;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::error::SweepError;
use crate::output::{Record, record_from_json, record_to_json, runs_batch, write_parquet};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |e| SweepError::Io { path: path.to_path_buf(), source: e }
}

/// The part files of a dataset directory, sorted by name.
pub fn part_files(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    list(dir, |n| n.starts_with("part-") && n.ends_with(".parquet"))
}

/// The leftover journals of a dataset directory.
pub fn journals(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    list(dir, |n| n.starts_with(".journal-") && n.ends_with(".jsonl"))
}

fn list(dir: &Path, keep: impl Fn(&str) -> bool) -> Result<Vec<PathBuf>, SweepError> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(&keep))
        .collect();
    v.sort();
    Ok(v)
}

/// The run ids already stored in the dataset's part files.
pub fn existing_ids(dir: &Path) -> Result<HashSet<String>, SweepError> {
    let mut ids = HashSet::new();
    for path in part_files(dir)? {
        let file = File::open(&path).map_err(io(&path))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file)?;
        let idx = builder
            .schema()
            .index_of("run_id")
            .map_err(|_| SweepError::Usage(format!("{} has no run_id column: not a runs dataset", path.display())))?;
        let mask = ProjectionMask::roots(builder.parquet_schema(), [idx]);
        for batch in builder.with_projection(mask).build()? {
            let batch = batch?;
            let col = batch
                .column(0)
                .as_any()
                .downcast_ref::<StringArray>()
                .ok_or_else(|| SweepError::Usage(format!("{}: run_id is not a string column", path.display())))?;
            ids.extend((0..col.len()).map(|i| col.value(i).to_string()));
        }
    }
    Ok(ids)
}

/// A journal being appended to: one JSON line per completed run, written through to the OS at
/// once so that a killed process keeps it.
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    pub fn create(path: PathBuf) -> Result<Journal, SweepError> {
        let file = File::create(&path).map_err(io(&path))?;
        Ok(Journal { path, file })
    }
    pub fn append(&mut self, r: &Record) -> Result<(), SweepError> {
        let mut line = record_to_json(r).to_string();
        line.push('\n');
        self.file.write_all(line.as_bytes()).map_err(io(&self.path))
    }
    pub fn remove(self) -> Result<(), SweepError> {
        drop(self.file);
        std::fs::remove_file(&self.path).map_err(io(&self.path))
    }
}

/// Reads the complete records of a journal (a torn last line is skipped).
pub fn read_journal(path: &Path) -> Result<Vec<Record>, SweepError> {
    let f = File::open(path).map_err(io(path))?;
    let mut out = Vec::new();
    for line in BufReader::new(f).lines() {
        let line = line.map_err(io(path))?;
        if let Some(r) = serde_json::from_str(&line).ok().as_ref().and_then(record_from_json) {
            out.push(r);
        }
    }
    Ok(out)
}

/// Turns leftover journals into one part (runs not yet in `ids`), then removes them.
pub fn recover_journals(
    dir: &Path,
    ids: &mut HashSet<String>,
    name: &str,
    meta: Vec<parquet::file::metadata::KeyValue>,
) -> Result<usize, SweepError> {
    let mut recs = Vec::new();
    let js = journals(dir)?;
    for j in &js {
        for r in read_journal(j)? {
            let id = match &r[0] {
                crate::columns::Value::Str(Some(s)) => s.clone(),
                _ => continue,
            };
            if ids.insert(id) {
                recs.push(r);
            }
        }
    }
    let n = recs.len();
    if n > 0 {
        sort_by_index(&mut recs);
        write_parquet(dir, name, &runs_batch(&recs)?, meta)?;
    }
    for j in js {
        std::fs::remove_file(&j).map_err(io(&j))?;
    }
    Ok(n)
}

/// Opens a dataset directory for writing: creates it, and turns the journals of an interrupted
/// invocation into a part with `resume` (refuses them without). Returns the ids already stored
/// and how many runs the journals held.
pub fn open_for_writing(
    dir: &Path,
    resume: bool,
    meta: Vec<parquet::file::metadata::KeyValue>,
    tag: &str,
) -> Result<(HashSet<String>, usize), SweepError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut ids = existing_ids(dir)?;
    let leftover = journals(dir)?;
    if leftover.is_empty() {
        return Ok((ids, 0));
    }
    if !resume {
        return Err(SweepError::Usage(format!(
            "{} holds an interrupted run ({} journal file(s)); run again with --resume to finish it, or choose another --out",
            dir.display(),
            leftover.len()
        )));
    }
    let recovered = recover_journals(dir, &mut ids, &format!("part-{tag}-recovered.parquet"), meta)?;
    Ok((ids, recovered))
}

/// Sorts records by `run_index` (column 1), so parts read in plan order.
pub fn sort_by_index(recs: &mut [Record]) {
    recs.sort_by_key(|r| match r[1] {
        crate::columns::Value::I64(Some(i)) => i,
        _ => i64::MAX,
    });
}

/// Reads every record of the dataset's part files (any order).
pub fn read_records(dir: &Path) -> Result<Vec<Record>, SweepError> {
    use crate::columns::{Kind, Value, columns};
    use arrow_array::{BooleanArray, Float64Array, Int64Array};
    let cols = columns();
    let mut out = Vec::new();
    for path in part_files(dir)? {
        let file = File::open(&path).map_err(io(&path))?;
        for batch in ParquetRecordBatchReaderBuilder::try_new(file)?.build()? {
            let batch = batch?;
            let mut recs: Vec<Record> = vec![Vec::with_capacity(cols.len()); batch.num_rows()];
            for c in &cols {
                let bad = || {
                    SweepError::Usage(format!("{}: column {} is missing or of the wrong type", path.display(), c.name))
                };
                let a = batch.column_by_name(c.name).ok_or_else(bad)?.as_any();
                let cells: Vec<Value> = match c.kind {
                    Kind::F64 => a.downcast_ref::<Float64Array>().ok_or_else(bad)?.iter().map(Value::F64).collect(),
                    Kind::I64 => a.downcast_ref::<Int64Array>().ok_or_else(bad)?.iter().map(Value::I64).collect(),
                    Kind::Bool => a.downcast_ref::<BooleanArray>().ok_or_else(bad)?.iter().map(Value::Bool).collect(),
                    Kind::Str => a
                        .downcast_ref::<StringArray>()
                        .ok_or_else(bad)?
                        .iter()
                        .map(|v| Value::Str(v.map(str::to_string)))
                        .collect(),
                };
                for (rec, cell) in recs.iter_mut().zip(cells) {
                    rec.push(cell);
                }
            }
            out.extend(recs);
        }
    }
    Ok(out)
}
