//! What the study report reads from a dataset: its study and status, every stored run, the
//! parts' timings and the boundary table.

use std::fs::File;
use std::path::Path;

use arrow_array::{Array, Float64Array, RecordBatch, StringArray};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::columns::RunRow;
use crate::dataset::names::dataset_dirs;
use crate::dataset::parts;
use crate::dataset::status::DatasetStatus;
use crate::dataset::study::Study;
use crate::dataset::timing::{self, Timing};
use crate::error::SweepError;
use crate::parquet_io::{metadata, read_rows};

/// A critical point of a boundary table: the outer axes' values by name, the searched axis, and
/// the critical value along it.
pub type Critical = (Vec<(String, f64)>, String, f64);

/// A dataset as the report shows it.
pub struct Shown {
    pub out: std::path::PathBuf,
    pub study: Study,
    pub status: DatasetStatus,
    pub rows: Vec<RunRow>,
    pub timings: Vec<Timing>,
    /// The boundary table's critical points: (outer axis values by name, searched axis, critical).
    pub boundary: Vec<Critical>,
}

/// Reads the dataset named by `p` (an output directory or its `runs/`); `status` is its status.
pub fn read(p: &Path, status: DatasetStatus) -> Result<Shown, SweepError> {
    let (out, runs) = dataset_dirs(p);
    let study = Study::load(&runs)?.ok_or_else(|| {
        SweepError::dataset(&runs, "has no study (runs.state/study.json): not a runs dataset, or never written")
    })?;
    let (mut rows, mut timings) = (Vec::new(), Vec::new());
    for part in parts(&runs)? {
        let path = runs.join(&part);
        timings.extend(timing::read(&metadata(&path)?));
        rows.extend(read_rows(&path, |_| true)?);
    }
    rows.sort_by_key(|r| (r.index, r.run_id));
    let table = out.join("boundary.parquet");
    let boundary = if table.exists() { boundary_points(&table)? } else { Vec::new() };
    Ok(Shown { out, study, status, rows, timings, boundary })
}

/// The critical points of a boundary table.
fn boundary_points(path: &Path) -> Result<Vec<Critical>, SweepError> {
    let f = File::open(path).map_err(SweepError::io(path))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(f).and_then(|b| b.build()).map_err(SweepError::file(path))?;
    let mut out = Vec::new();
    for batch in reader {
        let batch: RecordBatch = batch.map_err(SweepError::file(path))?;
        let schema = batch.schema();
        let col = |name: &str| batch.column_by_name(name);
        let (Some(axis), Some(crit)) = (col("axis"), col("critical")) else { continue };
        let axis = axis.as_any().downcast_ref::<StringArray>();
        let crit = crit.as_any().downcast_ref::<Float64Array>();
        let (Some(axis), Some(crit)) = (axis, crit) else { continue };
        // The outer axes: the columns named after parameters.
        let outer: Vec<(String, &Float64Array)> = schema
            .fields()
            .iter()
            .filter(|f| wiper_core::param_info(f.name()).is_some())
            .filter_map(|f| Some((f.name().clone(), col(f.name())?.as_any().downcast_ref::<Float64Array>()?)))
            .collect();
        for i in 0..batch.num_rows() {
            if crit.is_null(i) {
                continue;
            }
            let at = outer.iter().map(|(n, a)| (n.clone(), a.value(i))).collect();
            out.push((at, axis.value(i).to_string(), crit.value(i)));
        }
    }
    Ok(out)
}
