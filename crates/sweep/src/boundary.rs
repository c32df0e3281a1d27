//! `sweep boundary`: the jump boundary along one parameter for every point of the other axes.
//! All searches advance together in rounds (coarse scan, then one bisection step per open
//! bracket); each round runs in parallel. Every run goes into the same runs dataset as
//! `sweep run`, and runs already there (same run_id) are reused, so a search resumes like a sweep.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use wiper_core::Params;

use crate::bisect::{Outcome, Search, State, Transition};
use crate::columns::{Value, columns};
use crate::dataset::read_records;
use crate::error::SweepError;
use crate::output::{Record, record, run_id, write_parquet};
use crate::plan::{Dim, PlannedRun, dims, point};
use crate::progress::Progress;
use crate::runner::{DatasetWriter, metadata, run_many, runs_dir, session_tag};
use crate::spec::Spec;
use rayon::prelude::*;

use crate::dataset::open_for_writing;
use crate::sweep::RunArgs;

/// Index offset of runs that are not grid points of the spec (bisection runs).
const EXTRA_INDEX: u64 = 1 << 40;
/// Index stride per outer point among the extra runs.
const EXTRA_STRIDE: u64 = 1 << 20;

/// What a boundary search did.
#[derive(Clone, Debug, Default)]
pub struct BoundaryReport {
    pub dataset: PathBuf,
    pub boundary_file: PathBuf,
    pub outer_points: usize,
    pub transitions: usize,
    pub unresolved: usize,
    /// Runs the search used, and of those, how many were already in the dataset.
    pub runs_used: usize,
    pub runs_reused: usize,
    /// Runs a dense grid at the same resolution (spacing = tol) would take.
    pub dense_equivalent: usize,
    pub interrupted: bool,
}

fn col(name: &str) -> usize {
    columns().iter().position(|c| c.name == name).expect("known column")
}

fn outcome(r: &Record, status: usize) -> Outcome {
    match &r[status] {
        Value::Str(Some(s)) if s == "jumped" => Outcome::Jump,
        Value::Str(Some(s)) if s == "no_jump" => Outcome::NoJump,
        _ => Outcome::Failed,
    }
}

fn f64_of(r: &Record, name: &str) -> Option<f64> {
    match r[col(name)] {
        Value::F64(v) => v,
        Value::I64(v) => v.map(|x| x as f64),
        _ => None,
    }
}

/// Index of a point of the full product over `all` given its index in every dimension.
fn flat_index(all: &[Dim], idx: &[usize]) -> usize {
    all.iter().zip(idx).fold(0, |acc, (d, &i)| acc * d.len() + i)
}

struct Line {
    /// Index of each outer dimension.
    outer_idx: Vec<usize>,
    base: Params,
    search: Search,
    /// Runs asked for so far that are not grid points.
    extra: u64,
}

/// Runs the boundary search of `spec` into `args.out`.
pub fn run_boundary(spec: &Spec, args: &RunArgs, stop: &AtomicBool) -> Result<BoundaryReport, SweepError> {
    let b = spec
        .boundary
        .as_ref()
        .ok_or_else(|| SweepError::spec("boundary", "is missing: this spec has no boundary section"))?;
    let all = dims(spec);
    let axis_dim = all.iter().position(|d| d.names.contains(&b.axis));
    let outer: Vec<Dim> = all.iter().filter(|d| !d.names.contains(&b.axis)).cloned().collect();
    let n_outer: usize = outer.iter().map(Dim::len).product();
    let mut lines: Vec<Line> = (0..n_outer)
        .map(|o| {
            let mut idx = vec![0; outer.len()];
            let mut rest = o;
            for (k, d) in outer.iter().enumerate().rev() {
                idx[k] = rest % d.len();
                rest /= d.len();
            }
            Line {
                outer_idx: idx,
                base: point(&spec.base, &outer, o),
                search: Search::new(b.coarse.clone(), b.tol),
                extra: 0,
            }
        })
        .collect();
    // The grid index of a coarse point that is also a point of `sweep run`'s plan.
    let grid_values: Option<&Vec<f64>> = axis_dim.map(|k| &all[k].values[0]);
    let grid_index = |line: &Line, x: f64| -> Option<u64> {
        let k = axis_dim?;
        let j = grid_values?.iter().position(|&v| v == x)?;
        let mut idx = line.outer_idx.clone();
        idx.insert(k, j);
        Some(flat_index(&all, &idx) as u64)
    };

    let dir = runs_dir(&args.out);
    let tag = session_tag((0, 1));
    let meta = metadata(spec, (0, 1));
    // Runs already in the dataset are always reused; only journals need --resume.
    open_for_writing(&dir, args.resume, meta.clone(), &tag)?;
    let mut cache: HashMap<String, Record> = HashMap::new();
    for r in read_records(&dir)? {
        if let Value::Str(Some(id)) = &r[0] {
            cache.insert(id.clone(), r);
        }
    }
    let writer = DatasetWriter::start(&dir, tag, meta.clone());
    let progress = Progress::new(0, &format!("{} boundary", spec.name), true);
    let (mut used, mut reused) = (0usize, 0usize);
    let mut interrupted = false;
    let mut round = 0;
    let status = col("status");
    loop {
        // The points every search asks for this round.
        let mut asks: Vec<(usize, f64, PlannedRun)> = Vec::new();
        for (o, line) in lines.iter_mut().enumerate() {
            for x in line.search.pending() {
                let mut p = line.base.clone();
                p.set(b.axis, x).expect("checked axis");
                let t_end = spec.span.t_end(&p);
                let id = run_id(&p, &spec.solver, t_end);
                let index = match grid_index(line, x) {
                    Some(i) => i,
                    None => {
                        line.extra += 1;
                        EXTRA_INDEX + o as u64 * EXTRA_STRIDE + line.extra - 1
                    }
                };
                asks.push((o, x, PlannedRun { index, params: p, t_end, run_id: id }));
            }
        }
        if asks.is_empty() {
            break;
        }
        let todo: Vec<PlannedRun> =
            asks.iter().map(|a| a.2.clone()).filter(|r| !cache.contains_key(&r.run_id)).collect();
        used += asks.len();
        reused += asks.len() - todo.len();
        if !args.quiet {
            eprintln!("{} boundary: round {round}: {} points ({} new)", spec.name, asks.len(), todo.len());
        }
        // Invalid parameter combinations (e.g. h_d ≥ l0) become failed rows, like any failure.
        let keep = |r: &crate::columns::RunRow| (r.run_id.clone(), record(r));
        for (id, rec) in
            run_many(todo.into_par_iter(), &spec.solver, args.jobs, &writer.sender(), &progress, stop, keep)?
                .into_iter()
                .flatten()
        {
            cache.insert(id, rec);
        }
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        let mut k = 0;
        while k < asks.len() {
            let o = asks[k].0;
            let n = asks[k..].iter().take_while(|a| a.0 == o).count();
            let outs: Vec<Outcome> = asks[k..k + n].iter().map(|a| outcome(&cache[&a.2.run_id], status)).collect();
            lines[o].search.feed(&outs);
            k += n;
        }
        round += 1;
    }
    writer.finish()?;
    progress.finish(true);

    // The boundary table.
    let lookup = |line: &Line, x: f64| -> Option<&Record> {
        let mut p = line.base.clone();
        p.set(b.axis, x).ok()?;
        cache.get(&run_id(&p, &spec.solver, spec.span.t_end(&p)))
    };
    let mut rows: Vec<(usize, usize, Transition, Option<&Record>)> = Vec::new();
    for (o, line) in lines.iter().enumerate() {
        for (i, t) in line.search.transitions.iter().enumerate() {
            let jumped_end = if t.hi_outcome == Outcome::Jump { t.hi } else { t.lo };
            rows.push((o, i, t.clone(), lookup(line, jumped_end)));
        }
    }
    let boundary_file = args.out.join("boundary.parquet");
    if !interrupted {
        write_boundary(&args.out, spec, &outer, &lines, &rows, &meta)?;
    }
    let span = b.coarse.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - b.coarse.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(BoundaryReport {
        dataset: dir,
        boundary_file,
        outer_points: n_outer,
        transitions: rows.len(),
        unresolved: rows.iter().filter(|r| r.2.state != State::Resolved).count(),
        runs_used: used,
        runs_reused: reused,
        dense_equivalent: n_outer * ((span / b.tol).ceil() as usize + 1),
        interrupted,
    })
}

/// Writes `out/boundary.parquet`: one row per transition.
fn write_boundary(
    out: &std::path::Path,
    spec: &Spec,
    outer: &[Dim],
    lines: &[Line],
    rows: &[(usize, usize, Transition, Option<&Record>)],
    meta: &[parquet::file::metadata::KeyValue],
) -> Result<(), SweepError> {
    let b = spec.boundary.as_ref().expect("boundary section");
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let f64col = |v: Vec<Option<f64>>| Arc::new(Float64Array::from(v)) as ArrayRef;
    for name in outer.iter().flat_map(|d| d.names.iter()) {
        fields.push(Field::new(*name, DataType::Float64, false));
        arrays.push(f64col(rows.iter().map(|r| lines[r.0].base.get(name)).collect()));
    }
    let mut push_f = |name: &str, nullable: bool, v: Vec<Option<f64>>| {
        fields.push(Field::new(name, DataType::Float64, nullable));
        arrays.push(f64col(v));
    };
    push_f("critical", false, rows.iter().map(|r| Some(r.2.critical())).collect());
    push_f("lo", false, rows.iter().map(|r| Some(r.2.lo)).collect());
    push_f("hi", false, rows.iter().map(|r| Some(r.2.hi)).collect());
    push_f("width", false, rows.iter().map(|r| Some(r.2.hi - r.2.lo)).collect());
    push_f("t_jump", true, rows.iter().map(|r| r.3.and_then(|x| f64_of(x, "t_jump"))).collect());
    push_f("y_jump", true, rows.iter().map(|r| r.3.and_then(|x| f64_of(x, "y_jump"))).collect());
    push_f("stroke_jump", true, rows.iter().map(|r| r.3.and_then(|x| f64_of(x, "stroke_jump"))).collect());
    let mut strs = |name: &str, v: Vec<&str>| {
        fields.push(Field::new(name, DataType::Utf8, false));
        arrays.push(Arc::new(StringArray::from(v)) as ArrayRef);
    };
    strs("axis", rows.iter().map(|_| b.axis).collect());
    strs("direction", rows.iter().map(|r| r.2.direction()).collect());
    strs(
        "status",
        rows.iter()
            .map(|r| match r.2.state {
                State::Resolved => "resolved",
                State::Stopped => "stopped_by_failed_run",
                State::Open => "open",
            })
            .collect(),
    );
    let mut ints = |name: &str, nullable: bool, v: Vec<Option<i64>>| {
        fields.push(Field::new(name, DataType::Int64, nullable));
        arrays.push(Arc::new(Int64Array::from(v)) as ArrayRef);
    };
    ints("outer_index", false, rows.iter().map(|r| Some(r.0 as i64)).collect());
    ints("transition", false, rows.iter().map(|r| Some(r.1 as i64)).collect());
    ints("bisection_runs", false, rows.iter().map(|r| Some(r.2.evals as i64)).collect());
    ints("outer_runs", false, rows.iter().map(|r| Some(lines[r.0].search.evals as i64)).collect());
    ints("dir_jump", true, rows.iter().map(|r| r.3.and_then(|x| f64_of(x, "dir_jump")).map(|v| v as i64)).collect());
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays)?;
    let mut meta = meta.to_vec();
    meta.push(parquet::file::metadata::KeyValue::new("wiper_jump.boundary_tol".to_string(), b.tol.to_string()));
    write_parquet(out, "boundary.parquet", &batch, meta)?;
    Ok(())
}
