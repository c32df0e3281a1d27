//! The boundary table: each shard's part (`OUT/boundary/part-bKKKofNNN.parquet`), their
//! assembly into `OUT/boundary.parquet` by whichever shard finishes last, and its schema.

use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray, UInt32Array, cast::AsArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::file::metadata::KeyValue;

use super::layout::Layout;
use super::line::{Line, TableRow};
use crate::dataset::list;
use crate::dataset::lock::{DatasetLock, WriterCommand};
use crate::dataset::study::Study;
use crate::error::SweepError;
use crate::parquet_io::{metadata as file_metadata, metadata_value, write_file};
use crate::shard::Shard;
use crate::spec::Spec;

/// Removes the temporary files of table writes that a killed search left (`OUT/boundary/.*.tmp`,
/// `OUT/.boundary.parquet.tmp`); every table is written holding the dataset lock.
pub(super) fn remove_table_leftovers(out: &Path, lock: &DatasetLock) -> Result<(), SweepError> {
    let _held = lock.exclusive()?;
    let bdir = out.join("boundary");
    let mut tmps: Vec<std::path::PathBuf> =
        list(&bdir)?.into_iter().filter(|n| crate::dataset::names::is_temp(n)).map(|n| bdir.join(n)).collect();
    tmps.push(out.join(crate::parquet_io::temp_name("boundary.parquet")));
    for t in tmps.into_iter().filter(|t| t.exists()) {
        std::fs::remove_file(&t).map_err(SweepError::io(&t))?;
    }
    Ok(())
}

/// The name of shard `(k, n)`'s part of the boundary table.
pub(super) fn part_name(s: Shard) -> String {
    format!("part-b{:03}of{:03}.parquet", s.index + 1, s.count)
}

/// The shards (1-based) of search `key` in `n` shards whose table parts are in `bdir`.
fn parts_done(bdir: &Path, key: &str, n: usize) -> Result<Vec<usize>, SweepError> {
    let mut done = Vec::new();
    for k in 0..n {
        let p = bdir.join(part_name(Shard { index: k, count: n }));
        if p.exists() && metadata_value(&file_metadata(&p)?, "wiper_jump.boundary_key").as_deref() == Some(key) {
            done.push(k + 1);
        }
    }
    Ok(done)
}

/// Assembles `out/boundary.parquet` from the parts of search `key` in `n` shards, if all are
/// there (holding the dataset lock); returns the shards (1-based) still missing. Parts of other
/// searches in `out/boundary/` are removed: the current search supersedes them.
pub(super) fn assemble(out: &Path, key: &str, n: usize, mut meta: Vec<KeyValue>) -> Result<Vec<usize>, SweepError> {
    let bdir = out.join("boundary");
    let done = parts_done(&bdir, key, n)?;
    let missing: Vec<usize> = (1..=n).filter(|k| !done.contains(k)).collect();
    if !missing.is_empty() {
        return Ok(missing);
    }
    let mut batches = Vec::new();
    let mut schema = None;
    for k in 0..n {
        let p = bdir.join(part_name(Shard { index: k, count: n }));
        let f = std::fs::File::open(&p).map_err(SweepError::io(&p))?;
        let b =
            parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).map_err(SweepError::file(&p))?;
        schema.get_or_insert_with(|| b.schema().clone());
        for batch in b.build().map_err(SweepError::file(&p))? {
            batches.push(batch.map_err(SweepError::file(&p))?);
        }
    }
    let path = out.join("boundary.parquet");
    let schema = schema.expect("n ≥ 1 parts");
    let all = arrow_select::concat::concat_batches(&schema, &batches).map_err(SweepError::file(&path))?;
    // Order by outer point, then transition, as an unsharded search writes it.
    let col = |name: &str| all.column_by_name(name).and_then(|c| c.as_primitive_opt::<arrow_array::types::Int64Type>());
    let (oi, ti) = (col("outer_index"), col("transition"));
    let (Some(oi), Some(ti)) = (oi, ti) else {
        return Err(SweepError::file(&path)("boundary parts lack their index columns"));
    };
    let mut order: Vec<u32> = (0..all.num_rows() as u32).collect();
    order.sort_by_key(|&i| (oi.value(i as usize), ti.value(i as usize)));
    let sorted =
        arrow_select::take::take_record_batch(&all, &UInt32Array::from(order)).map_err(SweepError::file(&path))?;
    meta.retain(|kv| kv.key != "wiper_jump.shard");
    meta.push(KeyValue::new("wiper_jump.shards".to_string(), n.to_string()));
    write_file(out, "boundary.parquet", &sorted, meta)?;
    for name in list(&bdir)? {
        let p = bdir.join(&name);
        if name.ends_with(".parquet")
            && metadata_value(&file_metadata(&p)?, "wiper_jump.boundary_key").as_deref() != Some(key)
        {
            std::fs::remove_file(&p).map_err(SweepError::io(&p))?;
        }
    }
    Ok(Vec::new())
}

/// Assembles the table of `spec`'s search in `n` shards under `out` if all its parts are there
/// (for `sweep merge`); returns the shards still missing. Call it holding the dataset lock.
pub fn assemble_for(out: &Path, spec: &Spec, n: usize) -> Result<Vec<usize>, SweepError> {
    let key = Layout::new(spec)?.key();
    let bdir = out.join("boundary");
    let Some(first) =
        parts_done(&bdir, &key, n)?.first().map(|k| bdir.join(part_name(Shard { index: k - 1, count: n })))
    else {
        return Ok((1..=n).collect());
    };
    assemble(out, &key, n, file_metadata(&first)?)
}

/// For `sweep status`: the shards (1-based) of `spec`'s search in `n` shards whose parts are
/// written under `out`, and whether `boundary.parquet` is the assembled table of that search.
pub fn table_status(out: &Path, spec: &Spec, n: usize, version: u32) -> Result<(Vec<usize>, bool), SweepError> {
    let key = Layout::new(spec)?.key_of(version);
    let done = parts_done(&out.join("boundary"), &key, n)?;
    let table = out.join("boundary.parquet");
    let assembled =
        table.exists() && metadata_value(&file_metadata(&table)?, "wiper_jump.boundary_key").as_deref() == Some(&key);
    Ok((done, assembled))
}

/// One row per transition of this shard's searches.
pub(super) fn table_batch(layout: &Layout<'_>, lines: &[Line], rows: &[TableRow]) -> Result<RecordBatch, SweepError> {
    let b = layout.spec.boundary.as_ref().expect("boundary section");
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let f64col = |v: Vec<Option<f64>>| Arc::new(Float64Array::from(v)) as ArrayRef;
    for name in layout.outer.iter().flat_map(|d| d.names.iter()) {
        fields.push(Field::new(*name, DataType::Float64, false));
        arrays.push(f64col(rows.iter().map(|r| lines[r.line].base.get(name)).collect()));
    }
    let mut push_f = |name: &str, nullable: bool, v: Vec<Option<f64>>| {
        fields.push(Field::new(name, DataType::Float64, nullable));
        arrays.push(f64col(v));
    };
    push_f("critical", false, rows.iter().map(|r| Some(r.transition.critical())).collect());
    push_f("lo", false, rows.iter().map(|r| Some(r.transition.lo)).collect());
    push_f("hi", false, rows.iter().map(|r| Some(r.transition.hi)).collect());
    push_f("width", false, rows.iter().map(|r| Some(r.transition.hi - r.transition.lo)).collect());
    push_f("t_jump", true, rows.iter().map(|r| r.jump.and_then(|x| x.t_jump)).collect());
    push_f("y_jump", true, rows.iter().map(|r| r.jump.and_then(|x| x.y_jump)).collect());
    push_f(
        "stroke_jump",
        true,
        rows.iter().map(|r| r.jump.and_then(|x| x.y_jump.map(|y| y / (2.0 * x.amplitude)))).collect(),
    );
    let mut strs = |name: &str, v: Vec<&str>| {
        fields.push(Field::new(name, DataType::Utf8, false));
        arrays.push(Arc::new(StringArray::from(v)) as ArrayRef);
    };
    strs("axis", rows.iter().map(|_| b.axis).collect());
    strs(
        "search",
        rows.iter()
            .map(|r| if lines[r.line].search.as_ref().is_some_and(|s| s.continued) { "continuation" } else { "scan" })
            .collect(),
    );
    strs("direction", rows.iter().map(|r| r.transition.direction()).collect());
    strs("status", rows.iter().map(|r| r.transition.state.as_str()).collect());
    let mut ints = |name: &str, nullable: bool, v: Vec<Option<i64>>| {
        fields.push(Field::new(name, DataType::Int64, nullable));
        arrays.push(Arc::new(Int64Array::from(v)) as ArrayRef);
    };
    ints("outer_index", false, rows.iter().map(|r| Some(lines[r.line].o as i64)).collect());
    ints("transition", false, rows.iter().map(|r| Some(r.index as i64)).collect());
    ints("bisection_runs", false, rows.iter().map(|r| Some(r.transition.evals as i64)).collect());
    ints("outer_runs", false, rows.iter().map(|r| lines[r.line].search.as_ref().map(|s| s.evals as i64)).collect());
    ints("dir_jump", true, rows.iter().map(|r| r.jump.and_then(|x| x.dir_jump).map(i64::from)).collect());
    RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).map_err(|e| SweepError::Usage(e.to_string()))
}

/// `sweep merge`'s part for boundary tables: the table parts of each source's output directory
/// (`src_outs`) copied into `out` (each through a temporary file, those already there kept),
/// then every boundary plan's table assembled once all its parts are there.
pub fn merge_tables(out: &Path, src_outs: &[&Path], study: &Study) -> Result<(), SweepError> {
    let bdir = out.join("boundary");
    for src_out in src_outs {
        for name in list(&src_out.join("boundary"))?.into_iter().filter(|n| n.ends_with(".parquet")) {
            let dst = bdir.join(&name);
            if !dst.exists() {
                std::fs::create_dir_all(&bdir).map_err(SweepError::io(&bdir))?;
                let tmp = bdir.join(crate::parquet_io::temp_name(&name));
                std::fs::copy(src_out.join("boundary").join(&name), &tmp).map_err(SweepError::io(&tmp))?;
                std::fs::rename(&tmp, &dst).map_err(SweepError::io(&dst))?;
            }
        }
    }
    for plan in study.plans.iter().filter(|p| p.command == WriterCommand::Boundary) {
        let spec = Spec::from_value(plan.spec.clone())?;
        assemble_for(out, &spec, plan.shards)?;
    }
    Ok(())
}
