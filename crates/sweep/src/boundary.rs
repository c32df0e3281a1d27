//! `sweep boundary`: the jump boundary along one parameter for every point of the other axes
//! (the outer points), optionally one shard of the outer points. All searches of a shard advance
//! together in rounds (coarse scan, then one bisection step per open bracket); each round runs
//! in parallel. Every run goes into the runs dataset that `sweep run` writes, and a run already
//! stored there (same run id) is read back instead of run again, so a search resumes like a
//! sweep. Memory holds only the runs the searches of this shard ask for, never the dataset.
//!
//! Each shard writes its rows of the boundary table as `OUT/boundary/part-bKKKofNNN.parquet`;
//! whichever shard finishes last assembles them into `OUT/boundary.parquet`.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray, UInt32Array, cast::AsArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::file::metadata::KeyValue;
use rayon::prelude::*;
use wiper_core::{Params, Status};

use crate::bisect::{BracketState, Outcome, Search, Transition};
use crate::columns::{RunRow, parse_id};
use crate::dataset::lock::{DatasetLock, WriterInfo};
use crate::dataset::recover::Recovery;
use crate::dataset::study::{Study, spec_hash};
use crate::dataset::{Dataset, Open, list, parts};
use crate::error::SweepError;
use crate::execute::{RunArgs, metadata, runs_dir};
use crate::id::{run_id, short_hash};
use crate::parquet_io::{metadata as file_metadata, metadata_value, read_ids, read_rows, write_file};
use crate::plan::{Dim, MAX_RUNS, PlannedRun, dims, over_cap, point, product_len};
use crate::progress::Progress;
use crate::runner::{Done, Workers, run_many};
use crate::spec::Spec;
use crate::writer::{DatasetWriter, Halt, Skip};

/// Index offset of runs that are not grid points of the spec (bisection runs).
const EXTRA_INDEX: u64 = crate::columns::SEARCH_INDEX;
/// Index stride per outer point among the extra runs.
const EXTRA_STRIDE: u64 = 1 << 20;

/// What a boundary search did.
#[derive(Clone, Debug, Default)]
pub struct BoundaryReport {
    pub dataset: PathBuf,
    pub boundary_file: PathBuf,
    /// Outer points of this shard, and of the whole search.
    pub outer_points: usize,
    pub outer_total: usize,
    /// Blocks of lines the search has, shared out among its shards.
    pub blocks: usize,
    pub shard: (usize, usize),
    pub transitions: usize,
    pub unresolved: usize,
    /// Runs the search used, and of those, how many were already in the dataset.
    pub runs_used: usize,
    pub runs_reused: usize,
    /// Runs a dense grid at the same resolution (spacing = tol) would take for these outer points.
    pub dense_equivalent: usize,
    pub recovery: Recovery,
    /// Whether `boundary.parquet` was assembled, or which shards (1-based) it still waits for.
    pub assembled: bool,
    pub waiting_for: Vec<usize>,
    pub interrupted: bool,
}

/// What a search needs to know of a run.
#[derive(Clone, Copy, Debug)]
struct SearchRun {
    outcome: Outcome,
    t_jump: Option<f64>,
    y_jump: Option<f64>,
    dir_jump: Option<i8>,
    amplitude: f64,
}

impl SearchRun {
    fn of(r: &RunRow) -> SearchRun {
        let outcome = match r.summary.status {
            Status::Jumped => Outcome::Jump,
            Status::NoJump => Outcome::NoJump,
            Status::Failed => Outcome::Failed,
        };
        SearchRun {
            outcome,
            t_jump: r.summary.t_jump,
            y_jump: r.summary.y_jump,
            dir_jump: r.summary.dir_jump,
            amplitude: r.params.amplitude,
        }
    }
}

/// Index of a point of the full product over `all` given its index in every dimension.
fn flat_index(all: &[Dim], idx: &[usize]) -> usize {
    all.iter().zip(idx).fold(0, |acc, (d, &i)| acc * d.len() + i)
}

/// The index in every dimension of point `o` of the product over `dims`.
fn unflatten(dims: &[Dim], mut o: usize) -> Vec<usize> {
    let mut idx = vec![0; dims.len()];
    for (k, d) in dims.iter().enumerate().rev() {
        idx[k] = o % d.len();
        o /= d.len();
    }
    idx
}

struct Line {
    /// Index of the outer point among all outer points.
    o: usize,
    /// Index of each outer dimension.
    outer_idx: Vec<usize>,
    base: Params,
    /// The search, once it has started: anchors at once, other lines once their parents are done.
    search: Option<Search>,
    /// The lines (indices into this shard's lines) it is continued from; `None` for an anchor.
    parents: Option<(usize, usize)>,
    /// Its value of the last outer axis, along which lines are continued.
    u: f64,
    /// Runs asked for so far that are not grid points.
    extra: u64,
}

impl Line {
    fn done(&self) -> bool {
        self.search.as_ref().is_some_and(|s| s.pending().is_empty())
    }
}

/// Starts the search of every waiting line whose parents are done, predicted from them.
fn start_ready(lines: &mut [Line], b: &crate::spec::BoundarySpec) {
    loop {
        let ready: Vec<usize> = (0..lines.len())
            .filter(|&i| lines[i].search.is_none())
            .filter(|&i| lines[i].parents.is_some_and(|(a, c)| lines[a].done() && lines[c].done()))
            .collect();
        if ready.is_empty() {
            return;
        }
        for i in ready {
            let (a, c) = lines[i].parents.expect("filtered");
            let (la, lc) = (&lines[a], &lines[c]);
            let ta = &la.search.as_ref().expect("done").transitions;
            let tc = &lc.search.as_ref().expect("done").transitions;
            let preds = crate::continuation::predict(ta, la.u, tc, lc.u, lines[i].u);
            let (sa, sc) = (la.search.as_ref().expect("done"), lc.search.as_ref().expect("done"));
            let expect = sa.uniform.filter(|&o| sc.uniform == Some(o));
            lines[i].search = Some(Search::continued(b.coarse.clone(), b.tol, &preds, expect));
        }
    }
}

/// The search of a spec: its outer points and how they map to runs.
pub struct Layout<'a> {
    spec: &'a Spec,
    all: Vec<Dim>,
    axis_dim: Option<usize>,
    pub outer: Vec<Dim>,
    pub n_outer: usize,
}

impl<'a> Layout<'a> {
    /// The layout of `spec`'s boundary search (its `boundary` section is required).
    pub fn new(spec: &'a Spec) -> Result<Layout<'a>, SweepError> {
        let b = spec
            .boundary
            .as_ref()
            .ok_or_else(|| SweepError::spec("boundary", "is missing: this spec has no boundary section"))?;
        let all = dims(spec);
        product_len(&all, "axes")?;
        let axis_dim = all.iter().position(|d| d.names.contains(&b.axis));
        let outer: Vec<Dim> = all.iter().filter(|d| !d.names.contains(&b.axis)).cloned().collect();
        let n_outer = product_len(&outer, "axes")?;
        Ok(Layout { spec, all, axis_dim, outer, n_outer })
    }

    /// The key of the search: what makes two searches the same (study, base, outer points,
    /// boundary section). Boundary parts and tables carry it.
    pub fn key(&self) -> String {
        self.key_of(wiper_core::RESULTS_VERSION)
    }

    /// [`Layout::key`] as it was at results version `version` (a stored study's).
    pub fn key_of(&self, version: u32) -> String {
        let b = self.spec.boundary.as_ref().expect("checked in new");
        let base: Vec<(String, f64)> =
            wiper_core::PARAMS.iter().map(|p| (p.name.to_string(), p.get(&self.spec.base))).collect();
        let outer: Vec<(Vec<&str>, &Vec<Vec<f64>>)> = self.outer.iter().map(|d| (d.names.clone(), &d.values)).collect();
        let text = serde_json::json!({
            "results_version": version,
            "span": self.spec.span,
            "solver": crate::dataset::study::SolverRecord::from(&self.spec.solver),
            "base": base,
            "profile": self.spec.base.profile.points(),
            "outer": outer,
            "axis": b.axis,
            "coarse": b.coarse,
            "tol": b.tol,
            "scan_every": b.scan_every,
        });
        short_hash(&text.to_string())
    }

    /// The grid index of a coarse point that is also a point of `sweep run`'s plan.
    fn grid_index(&self, line: &Line, x: f64) -> Option<u64> {
        let k = self.axis_dim?;
        let j = self.all[k].values[0].iter().position(|&v| v == x)?;
        let mut idx = line.outer_idx.clone();
        idx.insert(k, j);
        Some(flat_index(&self.all, &idx) as u64)
    }
}

/// The runs among `wanted` stored in the parts of `dir`, read holding the dataset lock shared
/// (so that no compaction replaces the parts meanwhile).
fn scan(
    dir: &Path,
    ds: &crate::dataset::Dataset,
    wanted: &HashSet<u64>,
) -> Result<HashMap<u64, SearchRun>, SweepError> {
    let mut found = HashMap::new();
    if wanted.is_empty() {
        return Ok(found);
    }
    let _held = ds.lock.shared()?;
    for p in parts(dir)? {
        let path = dir.join(p);
        if read_ids(&path, &ds.study_key)?.iter().any(|id| wanted.contains(id)) {
            for r in read_rows(&path, |id| wanted.contains(&id))? {
                found.insert(r.id().expect("read ids parse"), SearchRun::of(&r));
            }
        }
    }
    Ok(found)
}

/// Runs the boundary search of `spec` (shard `args.shard` of its outer points) into `args.out`.
pub fn run_boundary(
    spec: &Spec,
    args: &RunArgs,
    force: bool,
    signal: Arc<AtomicBool>,
) -> Result<BoundaryReport, SweepError> {
    let layout = Layout::new(spec)?;
    let b = spec.boundary.as_ref().expect("checked by Layout");
    let (k, n) = args.shard;
    // The coarse scan alone: the least a search can cost.
    let least = layout.n_outer.saturating_mul(b.coarse.len());
    if least > MAX_RUNS && !force {
        return Err(over_cap("boundary search (coarse scan alone)", least));
    }
    // Strands along the last outer axis with more than one value, cut into blocks; each shard
    // searches every n-th block.
    let sd = layout.outer.iter().rposition(|d| d.len() > 1);
    let strand_len = sd.map_or(1, |k| layout.outer[k].len());
    let stride: usize = sd.map_or(1, |k| layout.outer[k + 1..].iter().map(Dim::len).product());
    let blocks = crate::continuation::blocks(strand_len, b.scan_every);
    let mut lines: Vec<Line> = Vec::new();
    let n_blocks = layout.n_outer / strand_len * blocks.len();
    for unit in (k..n_blocks).step_by(n) {
        let (strand, block) = (unit / blocks.len(), blocks[unit % blocks.len()].clone());
        let (above, below) = (strand / stride, strand % stride);
        let first = lines.len();
        for (pos, parents) in block.clone().zip(crate::continuation::parents(block.len())) {
            let o = (above * strand_len + pos) * stride + below;
            let outer_idx = unflatten(&layout.outer, o);
            let u = sd.map_or(0.0, |k| layout.outer[k].values[0][pos]);
            let parents = parents.map(|(a, c)| (first + a, first + c));
            let search = parents.is_none().then(|| Search::new(b.coarse.clone(), b.tol));
            lines.push(Line { o, outer_idx, base: point(&spec.base, &layout.outer, o), search, parents, u, extra: 0 });
        }
    }

    let dir = runs_dir(&args.out);
    let study = Study::of(spec, "boundary", n, Some(b.axis));
    let meta = metadata(spec, "boundary", args.shard);
    let opened = Dataset::open(
        &dir,
        Open {
            study: &study,
            info: WriterInfo::new("boundary", &spec.name, &spec_hash(spec), args.shard),
            resume: args.resume,
            meta: meta.clone(),
            wanted: &HashSet::new(),
        },
    )?;
    let ds = Arc::new(opened.ds);
    remove_table_leftovers(&args.out, &ds.lock)?;
    let halt = Arc::new(Halt::new(signal));
    let skip = Arc::new(Skip::default());
    let writer = DatasetWriter::start(ds.clone(), opened.parts_seen, skip.clone(), halt.clone());
    let progress = Progress::new(0, &format!("{} boundary", spec.name), true);
    let mut cache: HashMap<u64, SearchRun> = HashMap::new();
    // Distinct runs the searches used, and how many of those this process ran.
    let (mut used, mut ran, mut counted) = (0usize, 0usize, HashSet::new());
    let mut interrupted = false;
    let mut round = 0;
    let outcome = loop {
        // The points every search asks for this round.
        start_ready(&mut lines, b);
        let mut asks: Vec<(usize, PlannedRun)> = Vec::new();
        for (li, line) in lines.iter_mut().enumerate() {
            let Some(search) = &line.search else { continue };
            for x in search.pending() {
                let mut p = line.base.clone();
                p.set(b.axis, x).expect("checked axis");
                let span = spec.span.of(&p);
                let id = run_id(&p, &spec.solver, span);
                let index = match layout.grid_index(line, x) {
                    Some(i) => i,
                    None => {
                        line.extra += 1;
                        EXTRA_INDEX + line.o as u64 * EXTRA_STRIDE + line.extra - 1
                    }
                };
                asks.push((li, PlannedRun { index, params: p, span, run_id: id }));
            }
        }
        if asks.is_empty() {
            break Ok(());
        }
        let id = |r: &PlannedRun| parse_id(&r.run_id).expect("our own ids");
        let unknown: HashSet<u64> = asks.iter().map(|a| id(&a.1)).filter(|i| !cache.contains_key(i)).collect();
        // Wanted before the look, so that a part committed after it is noted by the writer.
        skip.want(unknown.iter().copied());
        match scan(&dir, &ds, &unknown) {
            Ok(found) => cache.extend(found),
            Err(e) => break Err(e),
        }
        // Each new point once, however many searches (or predictions of one search) ask for it.
        let mut first = HashSet::new();
        let todo: Vec<PlannedRun> =
            asks.iter().map(|a| a.1.clone()).filter(|r| !cache.contains_key(&id(r)) && first.insert(id(r))).collect();
        // Each distinct run once: a point asked again in a later round is not counted again.
        used += asks.iter().filter(|a| counted.insert(id(&a.1))).count();
        if !args.quiet {
            eprintln!("{} boundary: round {round}: {} points ({} new)", spec.name, asks.len(), todo.len());
        }
        // Invalid parameter combinations (e.g. h_d ≥ l0) become failed rows, like any failure.
        let keep = |r: &RunRow| (r.id().expect("our own ids"), SearchRun::of(r));
        let workers = Workers {
            solver: &spec.solver,
            jobs: args.jobs,
            tx: &writer.sender(),
            progress: &progress,
            halt: &halt,
            skip: &skip,
        };
        let done = match run_many(todo.into_par_iter(), &workers, keep) {
            Ok(d) => d,
            Err(e) => break Err(e),
        };
        let mut elsewhere = HashSet::new();
        for d in done {
            match d {
                Done::Ran((id, seen)) => {
                    ran += 1;
                    cache.insert(id, seen);
                }
                Done::StoredElsewhere(id) => {
                    elsewhere.insert(id);
                }
                Done::Halted => interrupted = true,
            }
        }
        if interrupted || halt.halted() {
            interrupted = true;
            break Ok(());
        }
        // Runs another writer stored while this round ran: read back.
        match scan(&dir, &ds, &elsewhere) {
            Ok(found) if found.len() == elsewhere.len() => cache.extend(found),
            Ok(_) => break Err(SweepError::dataset(&dir, "a run stored by another writer vanished from the dataset")),
            Err(e) => break Err(e),
        }
        let mut i = 0;
        while i < asks.len() {
            let li = asks[i].0;
            let m = asks[i..].iter().take_while(|a| a.0 == li).count();
            let outs: Vec<Outcome> = asks[i..i + m].iter().map(|a| cache[&id(&a.1)].outcome).collect();
            lines[li].search.as_mut().expect("asked").feed(&outs);
            i += m;
        }
        round += 1;
    };
    let stats = writer.finish();
    progress.finish(true);
    outcome?;
    stats?;

    // This shard's rows of the boundary table.
    let lookup = |line: &Line, x: f64| -> Option<SearchRun> {
        let mut p = line.base.clone();
        p.set(b.axis, x).ok()?;
        cache.get(&parse_id(&run_id(&p, &spec.solver, spec.span.of(&p)))?).copied()
    };
    let mut rows: Vec<(usize, usize, Transition, Option<SearchRun>)> = Vec::new();
    for (li, line) in lines.iter().enumerate() {
        let Some(search) = &line.search else { continue };
        for (i, t) in search.transitions.iter().enumerate() {
            let jumped_end = if t.hi_outcome == Outcome::Jump { t.hi } else { t.lo };
            rows.push((li, i, t.clone(), lookup(line, jumped_end)));
        }
    }
    // In the order of the outer points (lines are in the order of their strands' blocks).
    rows.sort_by_key(|r| (lines[r.0].o, r.1));
    let span = b.coarse.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - b.coarse.iter().copied().fold(f64::INFINITY, f64::min);
    let mut report = BoundaryReport {
        dataset: dir.clone(),
        boundary_file: args.out.join("boundary.parquet"),
        outer_points: lines.len(),
        outer_total: layout.n_outer,
        shard: args.shard,
        transitions: rows.len(),
        unresolved: rows.iter().filter(|r| r.2.state != BracketState::Resolved).count(),
        blocks: n_blocks,
        runs_used: used,
        runs_reused: used - ran,
        dense_equivalent: lines.len().saturating_mul((span / b.tol).ceil() as usize + 1),
        recovery: opened.recovery,
        interrupted,
        ..BoundaryReport::default()
    };
    if !interrupted {
        let key = layout.key();
        let batch = table_batch(&layout, &lines, &rows)?;
        let mut meta = meta;
        meta.push(KeyValue::new("wiper_jump.boundary_key".to_string(), key.clone()));
        meta.push(KeyValue::new("wiper_jump.boundary_tol".to_string(), b.tol.to_string()));
        let _held = ds.lock.exclusive()?;
        let bdir = args.out.join("boundary");
        std::fs::create_dir_all(&bdir).map_err(SweepError::io(&bdir))?;
        write_file(&bdir, &part_name(args.shard), &batch, meta.clone())?;
        report.waiting_for = assemble(&args.out, &key, n, meta)?;
        report.assembled = report.waiting_for.is_empty();
    }
    Ok(report)
}

/// Removes the temporary files of table writes that a killed search left (`OUT/boundary/.*.tmp`,
/// `OUT/.boundary.parquet.tmp`); every table is written holding the dataset lock.
fn remove_table_leftovers(out: &Path, lock: &DatasetLock) -> Result<(), SweepError> {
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
fn part_name((k, n): (usize, usize)) -> String {
    format!("part-b{:03}of{:03}.parquet", k + 1, n)
}

/// The shards (1-based) of search `key` in `n` shards whose table parts are in `bdir`.
fn parts_done(bdir: &Path, key: &str, n: usize) -> Result<Vec<usize>, SweepError> {
    let mut done = Vec::new();
    for k in 0..n {
        let p = bdir.join(part_name((k, n)));
        if p.exists() && metadata_value(&file_metadata(&p)?, "wiper_jump.boundary_key").as_deref() == Some(key) {
            done.push(k + 1);
        }
    }
    Ok(done)
}

/// Assembles `out/boundary.parquet` from the parts of search `key` in `n` shards, if all are
/// there (holding the dataset lock); returns the shards (1-based) still missing. Parts of other
/// searches in `out/boundary/` are removed: the current search supersedes them.
fn assemble(out: &Path, key: &str, n: usize, mut meta: Vec<KeyValue>) -> Result<Vec<usize>, SweepError> {
    let bdir = out.join("boundary");
    let done = parts_done(&bdir, key, n)?;
    let missing: Vec<usize> = (1..=n).filter(|k| !done.contains(k)).collect();
    if !missing.is_empty() {
        return Ok(missing);
    }
    let mut batches = Vec::new();
    let mut schema = None;
    for k in 0..n {
        let p = bdir.join(part_name((k, n)));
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
    let Some(first) = parts_done(&bdir, &key, n)?.first().map(|k| bdir.join(part_name((k - 1, n)))) else {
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
fn table_batch(
    layout: &Layout<'_>,
    lines: &[Line],
    rows: &[(usize, usize, Transition, Option<SearchRun>)],
) -> Result<RecordBatch, SweepError> {
    let b = layout.spec.boundary.as_ref().expect("boundary section");
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let f64col = |v: Vec<Option<f64>>| Arc::new(Float64Array::from(v)) as ArrayRef;
    for name in layout.outer.iter().flat_map(|d| d.names.iter()) {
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
    push_f("t_jump", true, rows.iter().map(|r| r.3.and_then(|x| x.t_jump)).collect());
    push_f("y_jump", true, rows.iter().map(|r| r.3.and_then(|x| x.y_jump)).collect());
    push_f(
        "stroke_jump",
        true,
        rows.iter().map(|r| r.3.and_then(|x| x.y_jump.map(|y| y / (2.0 * x.amplitude)))).collect(),
    );
    let mut strs = |name: &str, v: Vec<&str>| {
        fields.push(Field::new(name, DataType::Utf8, false));
        arrays.push(Arc::new(StringArray::from(v)) as ArrayRef);
    };
    strs("axis", rows.iter().map(|_| b.axis).collect());
    strs(
        "search",
        rows.iter()
            .map(|r| if lines[r.0].search.as_ref().is_some_and(|s| s.continued) { "continuation" } else { "scan" })
            .collect(),
    );
    strs("direction", rows.iter().map(|r| r.2.direction()).collect());
    strs(
        "status",
        rows.iter()
            .map(|r| match r.2.state {
                BracketState::Resolved => "resolved",
                BracketState::Stopped => "stopped_by_failed_run",
                BracketState::FloatResolution => "float_resolution",
                BracketState::Open => "open",
            })
            .collect(),
    );
    let mut ints = |name: &str, nullable: bool, v: Vec<Option<i64>>| {
        fields.push(Field::new(name, DataType::Int64, nullable));
        arrays.push(Arc::new(Int64Array::from(v)) as ArrayRef);
    };
    ints("outer_index", false, rows.iter().map(|r| Some(lines[r.0].o as i64)).collect());
    ints("transition", false, rows.iter().map(|r| Some(r.1 as i64)).collect());
    ints("bisection_runs", false, rows.iter().map(|r| Some(r.2.evals as i64)).collect());
    ints("outer_runs", false, rows.iter().map(|r| lines[r.0].search.as_ref().map(|s| s.evals as i64)).collect());
    ints("dir_jump", true, rows.iter().map(|r| r.3.and_then(|x| x.dir_jump).map(i64::from)).collect());
    RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).map_err(|e| SweepError::Usage(e.to_string()))
}
