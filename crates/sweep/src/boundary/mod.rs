//! `sweep boundary`: the jump boundary along one parameter for every point of the other axes
//! (the outer points), optionally one shard of the outer points. All searches of a shard advance
//! together in rounds (coarse scan, then one bisection step per open bracket); each round runs
//! in parallel. Every run goes into the runs dataset that `sweep run` writes, and a run already
//! stored there (same run id) is read back instead of run again, so a search resumes like a
//! sweep. Memory holds only the runs the searches of this shard ask for, never the dataset.
//!
//! Each shard writes its rows of the boundary table as `OUT/boundary/part-bKKKofNNN.parquet`;
//! whichever shard finishes last assembles them into `OUT/boundary.parquet`.
//! Modules: `layout` (the outer points of a search and how they map to runs) and `table`
//! (the boundary table: its parts, their assembly, its schema).

mod continuation;
mod layout;
mod line;
mod table;

pub use layout::Layout;
use layout::unflatten;
use line::{Line, SearchRun, TableRow};
use table::{assemble, part_name, remove_table_leftovers, table_batch};
pub use table::{assemble_for, merge_tables, table_status};

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use parquet::file::metadata::KeyValue;
use rayon::prelude::*;

use crate::bisect::{BracketState, Outcome, Search};
use crate::columns::RunRow;
use crate::dataset::lock::{WriterCommand, WriterInfo};
use crate::dataset::recover::Recovery;
use crate::dataset::study::{Study, spec_hash};
use crate::dataset::{Dataset, Open, parts};
use crate::error::SweepError;
use crate::execute::{RunArgs, metadata, runs_dir};
use crate::id::{RunId, run_id};
use crate::parquet_io::{read_ids, read_rows, write_file};
use crate::plan::{Dim, MAX_RUNS, PlannedRun, over_cap, point};
use crate::progress::Progress;
use crate::runner::{Done, Workers, run_many};
use crate::shard::Shard;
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
    pub shard: Shard,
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
            let preds = continuation::predict(ta, la.u, tc, lc.u, lines[i].u);
            let (sa, sc) = (la.search.as_ref().expect("done"), lc.search.as_ref().expect("done"));
            let expect = sa.uniform.filter(|&o| sc.uniform == Some(o));
            lines[i].search = Some(Search::continued(b.coarse.clone(), b.tol, &preds, expect));
        }
    }
}

/// The runs among `wanted` stored in the parts of `dir`, read holding the dataset lock shared
/// (so that no compaction replaces the parts meanwhile).
fn scan(
    dir: &Path,
    ds: &crate::dataset::Dataset,
    wanted: &HashSet<RunId>,
) -> Result<HashMap<RunId, SearchRun>, SweepError> {
    let mut found = HashMap::new();
    if wanted.is_empty() {
        return Ok(found);
    }
    let _held = ds.lock.shared()?;
    for p in parts(dir)? {
        let path = dir.join(p);
        if read_ids(&path, &ds.study_key)?.iter().any(|id| wanted.contains(id)) {
            for r in read_rows(&path, |id| wanted.contains(&id))? {
                found.insert(r.run_id, SearchRun::of(&r));
            }
        }
    }
    Ok(found)
}

/// The lines (outer points) of shard `shard`: strands along the last outer axis with more than
/// one value, cut into blocks; each shard searches every n-th block. Returns them and the
/// number of blocks of the whole search.
fn shard_lines(layout: &Layout<'_>, spec: &Spec, shard: Shard) -> (Vec<Line>, usize) {
    let b = spec.boundary.as_ref().expect("checked by Layout");
    let Shard { index: k, count: n } = shard;
    let sd = layout.outer.iter().rposition(|d| d.len() > 1);
    let strand_len = sd.map_or(1, |k| layout.outer[k].len());
    let stride: usize = sd.map_or(1, |k| layout.outer[k + 1..].iter().map(Dim::len).product());
    let blocks = continuation::blocks(strand_len, b.scan_every);
    let mut lines: Vec<Line> = Vec::new();
    let n_blocks = layout.n_outer / strand_len * blocks.len();
    for unit in (k..n_blocks).step_by(n) {
        let (strand, block) = (unit / blocks.len(), blocks[unit % blocks.len()].clone());
        let (above, below) = (strand / stride, strand % stride);
        let first = lines.len();
        for (pos, parents) in block.clone().zip(continuation::parents(block.len())) {
            let o = (above * strand_len + pos) * stride + below;
            let outer_idx = unflatten(&layout.outer, o);
            let u = sd.map_or(0.0, |k| layout.outer[k].values[0][pos]);
            let parents = parents.map(|(a, c)| (first + a, first + c));
            let search = parents.is_none().then(|| Search::new(b.coarse.clone(), b.tol));
            lines.push(Line { o, outer_idx, base: point(&spec.base, &layout.outer, o), search, parents, u, extra: 0 });
        }
    }
    (lines, n_blocks)
}

/// The runs every started search asks for this round, each with the line that asks: a grid
/// point keeps its plan index, any other point gets the next extra index of its line.
fn asks(lines: &mut [Line], layout: &Layout<'_>, spec: &Spec) -> Vec<(usize, PlannedRun)> {
    let b = spec.boundary.as_ref().expect("checked by Layout");
    let mut asks = Vec::new();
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
    asks
}

/// Feeds each search the outcomes of the runs it asked for (in the order it asked).
fn feed(lines: &mut [Line], asks: &[(usize, PlannedRun)], cache: &HashMap<RunId, SearchRun>) {
    let id = |r: &PlannedRun| r.run_id;
    let mut i = 0;
    while i < asks.len() {
        let li = asks[i].0;
        let m = asks[i..].iter().take_while(|a| a.0 == li).count();
        let outs: Vec<Outcome> = asks[i..i + m].iter().map(|a| cache[&id(&a.1)].outcome).collect();
        lines[li].search.as_mut().expect("asked").feed(&outs);
        i += m;
    }
}

/// This shard's rows of the boundary table, in the order of the outer points (lines are in
/// the order of their strands' blocks).
fn table_rows(lines: &[Line], cache: &HashMap<RunId, SearchRun>, spec: &Spec) -> Vec<TableRow> {
    let b = spec.boundary.as_ref().expect("checked by Layout");
    let lookup = |line: &Line, x: f64| -> Option<SearchRun> {
        let mut p = line.base.clone();
        p.set(b.axis, x).ok()?;
        cache.get(&run_id(&p, &spec.solver, spec.span.of(&p))).copied()
    };
    let mut rows = Vec::new();
    for (li, line) in lines.iter().enumerate() {
        let Some(search) = &line.search else { continue };
        for (i, t) in search.transitions.iter().enumerate() {
            let jumped_end = if t.hi_outcome == Outcome::Jump { t.hi } else { t.lo };
            rows.push(TableRow { line: li, index: i, transition: t.clone(), jump: lookup(line, jumped_end) });
        }
    }
    rows.sort_by_key(|r| (lines[r.line].o, r.index));
    rows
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
    let n = args.shard.count;
    // The coarse scan alone: the least a search can cost.
    let least = layout.n_outer.saturating_mul(b.coarse.len());
    if least > MAX_RUNS && !force {
        return Err(over_cap("boundary search (coarse scan alone)", least));
    }
    let (mut lines, n_blocks) = shard_lines(&layout, spec, args.shard);

    let dir = runs_dir(&args.out);
    let study = Study::of(spec, WriterCommand::Boundary, n, Some(b.axis));
    let meta = metadata(spec, WriterCommand::Boundary, args.shard);
    let opened = Dataset::open(
        &dir,
        Open {
            study: &study,
            info: WriterInfo::new(WriterCommand::Boundary, &spec.name, &spec_hash(spec), args.shard),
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
    let mut cache: HashMap<RunId, SearchRun> = HashMap::new();
    // Distinct runs the searches used, and how many of those this process ran.
    let (mut used, mut ran, mut counted) = (0usize, 0usize, HashSet::new());
    let mut interrupted = false;
    let mut round = 0;
    let outcome = loop {
        // The points every search asks for this round.
        start_ready(&mut lines, b);
        let asks = asks(&mut lines, &layout, spec);
        if asks.is_empty() {
            break Ok(());
        }
        let id = |r: &PlannedRun| r.run_id;
        let unknown: HashSet<RunId> = asks.iter().map(|a| id(&a.1)).filter(|i| !cache.contains_key(i)).collect();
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
        let keep = |r: &RunRow| (r.run_id, SearchRun::of(r));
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
        feed(&mut lines, &asks, &cache);
        round += 1;
    };
    let stats = writer.finish();
    progress.finish(true);
    outcome?;
    stats?;

    let rows = table_rows(&lines, &cache, spec);
    let span = b.coarse.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - b.coarse.iter().copied().fold(f64::INFINITY, f64::min);
    let mut report = BoundaryReport {
        dataset: dir.clone(),
        boundary_file: args.out.join("boundary.parquet"),
        outer_points: lines.len(),
        outer_total: layout.n_outer,
        shard: args.shard,
        transitions: rows.len(),
        unresolved: rows.iter().filter(|r| r.transition.state != BracketState::Resolved).count(),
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
