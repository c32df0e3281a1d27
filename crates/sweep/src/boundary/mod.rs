//! `sweep boundary`: the jump boundary along one parameter for every point of the other axes
//! (the outer points), optionally one shard of the outer points.
//!
//! All searches of a shard advance together in rounds (coarse scan, then one bisection step per
//! open bracket); each round runs in parallel. Every run goes into the runs dataset that `sweep
//! run` writes, and a run already stored there (same run id) is read back instead of run again,
//! so a search resumes like a sweep. Memory holds only the runs the searches of this shard ask
//! for, never the dataset.
//!
//! Each shard writes its rows of the boundary table as `OUT/boundary/part-bKKKofNNN.parquet`;
//! whichever shard finishes last assembles them into `OUT/boundary.parquet`.
//! Modules: `layout` (the outer points of a search and how they map to runs), `line` (one line
//! of the search), `rounds` (the searches of a shard, round after round), `continuation` (lines
//! searched from their neighbours) and `table` (the boundary table: its parts, their assembly,
//! its schema).

mod continuation;
mod layout;
mod line;
mod rounds;
mod table;

pub use layout::Layout;
use layout::unflatten;
use line::{Line, SearchRun, TableRow};
use rounds::{Searched, search};
use table::{assemble, part_name, remove_table_leftovers, table_batch};
pub use table::{assemble_for, merge_tables, table_status};

use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use parquet::file::metadata::KeyValue;

use crate::bisect::{BracketState, Outcome, Search};
use crate::dataset::lock::{WriterCommand, WriterInfo};
use crate::dataset::names::runs_dir;
use crate::dataset::recover::Recovery;
use crate::dataset::study::{Study, spec_hash};
use crate::dataset::{Dataset, Open, meta};
use crate::error::SweepError;
use crate::halt::Halt;
use crate::id::{RunId, run_id};
use crate::parquet_io::write_file;
use crate::plan::{Dim, MAX_RUNS, over_cap, point};
use crate::progress::Progress;
use crate::runner::{RunArgs, Workers};
use crate::shard::Shard;
use crate::skip::Skip;
use crate::spec::Spec;
use crate::writer::DatasetWriter;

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
    let meta = meta::of_spec(spec, WriterCommand::Boundary, args.shard);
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
    let searched = {
        let tx = writer.sender();
        let workers = Workers {
            solver: &spec.solver,
            jobs: args.jobs,
            tx: &tx,
            progress: &progress,
            halt: &halt,
            skip: &skip,
            claims: &ds.claims,
        };
        search(&mut lines, &layout, spec, (&dir, &ds), &workers, args.quiet)
    };
    let stats = writer.finish();
    // Every run claimed is committed: the claims file goes (before the writer lock does).
    if stats.is_ok() {
        ds.claims.release()?;
    }
    progress.finish(true);
    let Searched { cache, used, ran, interrupted } = searched?;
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
        report.waiting_for = write_table(&layout, &lines, &rows, (args, n), meta, &ds)?;
        report.assembled = report.waiting_for.is_empty();
    }
    Ok(report)
}

/// Writes this shard's part of the boundary table (shard `args.shard` of `n`) and assembles the
/// table if it was the last; returns the shards (1-based) the table still waits for.
fn write_table(
    layout: &Layout<'_>,
    lines: &[Line],
    rows: &[TableRow],
    (args, n): (&RunArgs, usize),
    mut meta: Vec<KeyValue>,
    ds: &Dataset,
) -> Result<Vec<usize>, SweepError> {
    let b = layout.spec.boundary.as_ref().expect("checked by Layout");
    let key = layout.key();
    let batch = table_batch(layout, lines, rows)?;
    meta.push(KeyValue::new("wiper_jump.boundary_key".to_string(), key.clone()));
    meta.push(KeyValue::new("wiper_jump.boundary_tol".to_string(), b.tol.to_string()));
    let _held = ds.lock.exclusive()?;
    let bdir = args.out.join("boundary");
    std::fs::create_dir_all(&bdir).map_err(SweepError::io(&bdir))?;
    write_file(&bdir, &part_name(args.shard), &batch, meta.clone())?;
    assemble(&args.out, &key, n, meta)
}
