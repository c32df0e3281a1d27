//! The searches of one shard, all advancing together in rounds: the runs every search asks for,
//! read back where the dataset has them, the rest run in parallel and written, the outcomes fed
//! back; until every search is done or the sweep is halted.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use rayon::prelude::*;

use super::continuation;
use super::layout::Layout;
use super::line::{Line, SearchRun};
use crate::bisect::{Outcome, Search};
use crate::columns::RunRow;
use crate::dataset::{Dataset, parts};
use crate::error::SweepError;
use crate::id::{RunId, run_id};
use crate::parquet_io::{read_ids, read_rows};
use crate::plan::PlannedRun;
use crate::runner::{Done, Workers, run_many};
use crate::spec::Spec;

/// Index offset of runs that are not grid points of the spec (bisection runs).
const EXTRA_INDEX: u64 = crate::columns::SEARCH_INDEX;
/// Index stride per outer point among the extra runs.
const EXTRA_STRIDE: u64 = 1 << 20;

/// What the searches of a shard found and what they cost.
pub(super) struct Searched {
    /// Every run the searches used, by id.
    pub(super) cache: HashMap<RunId, SearchRun>,
    /// Distinct runs the searches used, and how many of those this process ran.
    pub(super) used: usize,
    pub(super) ran: usize,
    pub(super) interrupted: bool,
}

/// Runs the searches of `lines` round after round into the dataset `ds` (in `dir`), each round's
/// new runs on `workers`; says each round unless `quiet`.
pub(super) fn search(
    lines: &mut [Line],
    layout: &Layout<'_>,
    spec: &Spec,
    (dir, ds): (&Path, &Dataset),
    workers: &Workers<'_>,
    quiet: bool,
) -> Result<Searched, SweepError> {
    let b = spec.boundary.as_ref().expect("checked by Layout");
    let mut cache: HashMap<RunId, SearchRun> = HashMap::new();
    // Distinct runs the searches used, and how many of those this process ran.
    let (mut used, mut ran, mut counted) = (0usize, 0usize, HashSet::new());
    let mut interrupted = false;
    let mut round = 0;
    loop {
        // The points every search asks for this round.
        start_ready(lines, b);
        let asks = asks(lines, layout, spec);
        if asks.is_empty() {
            break;
        }
        let id = |r: &PlannedRun| r.run_id;
        let unknown: HashSet<RunId> = asks.iter().map(|a| id(&a.1)).filter(|i| !cache.contains_key(i)).collect();
        // Wanted before the look, so that a part committed after it is noted by the writer.
        workers.skip.want(unknown.iter().copied());
        cache.extend(scan(dir, ds, &unknown)?);
        // Each new point once, however many searches (or predictions of one search) ask for it.
        let mut first = HashSet::new();
        let todo: Vec<PlannedRun> =
            asks.iter().map(|a| a.1.clone()).filter(|r| !cache.contains_key(&id(r)) && first.insert(id(r))).collect();
        // Each distinct run once: a point asked again in a later round is not counted again.
        used += asks.iter().filter(|a| counted.insert(id(&a.1))).count();
        if !quiet {
            eprintln!("{} boundary: round {round}: {} points ({} new)", spec.name, asks.len(), todo.len());
        }
        // Invalid parameter combinations (e.g. h_d ≥ l0) become failed rows, like any failure.
        let keep = |r: &RunRow| (r.run_id, SearchRun::of(r));
        let done = run_many(todo.into_par_iter(), workers, keep)?;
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
        if interrupted || workers.halt.halted() {
            interrupted = true;
            break;
        }
        // Runs another writer stored while this round ran: read back.
        let found = scan(dir, ds, &elsewhere)?;
        if found.len() != elsewhere.len() {
            return Err(SweepError::dataset(dir, "a run stored by another writer vanished from the dataset"));
        }
        cache.extend(found);
        feed(lines, &asks, &cache);
        round += 1;
    }
    Ok(Searched { cache, used, ran, interrupted })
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
fn scan(dir: &Path, ds: &Dataset, wanted: &HashSet<RunId>) -> Result<HashMap<RunId, SearchRun>, SweepError> {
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
