//! `sweep summary`: the sampled plans of a dataset reduced per grid point: the probability of a
//! jump with its Wilson interval, quantiles of the jump metrics, and (Saltelli designs) Sobol
//! indices.
//!
//! Every run is found by its id in the verified parts, so the summary is the same whatever the
//! sharding, order or compaction that stored the runs.
//!
//! Failed runs are counted apart (`failed`), never as "no jump": `p_jump` is jumps over the
//! samples that finished (`n − failed − missing`), and its interval counts them both ways (as
//! no jump at its lower end, as jumps at its upper end). In a Saltelli design only the rows of A and B
//! (2n independent points) count for `p_jump` and the quantiles; the AB rows share coordinates
//! with them. A base point enters the indices only when all its d+2 runs finished.

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use crate::columns::{Kind, RunRow, column};
use crate::dataset::lock::WriterCommand;
use crate::dataset::study::Study;
use crate::design::Method;
use crate::design::subset::G;
use crate::error::SweepError;
use crate::id::RunId;
use crate::plan::Plan;
use crate::spec::Spec;
use crate::stats::{Indices, Saltelli, interval_both_ways, quantile, quantile_interval, sobol_indices};

mod json;
mod point;
mod subset;
mod tables;

pub use json::to_json;
pub use point::{DesignCoordinate, PointSummary, Quantile};
pub use tables::write_tables;

/// The quantiles reported for each metric.
pub const QUANTILES: [f64; 3] = [0.05, 0.5, 0.95];

/// The outputs whose Sobol indices are always computed.
pub const DEFAULT_OUTPUTS: [&str; 2] = ["jumped", "jump_margin"];

/// What one stored run contributes.
#[derive(Clone, Debug)]
struct RunOutcome {
    /// Its run index (the last stored, where a run is stored under two).
    index: u64,
    failed: bool,
    jumped: bool,
    t_jump: Option<f64>,
    jump_margin: Option<f64>,
    n_min: f64,
    /// The value of each requested output (NaN where null).
    outputs: Vec<f64>,
}

fn numeric(name: &str) -> Result<&'static crate::columns::Column, SweepError> {
    match column(name) {
        Some(c) if !matches!(c.kind, Kind::Str | Kind::Cat) => Ok(c),
        Some(_) => Err(SweepError::Usage(format!("--output {name}: not a numeric column"))),
        None => Err(SweepError::Usage(format!("--output {name}: no such column (docs/output.md lists them)"))),
    }
}

fn outcome(r: &RunRow, outputs: &[&'static crate::columns::Column]) -> RunOutcome {
    let s = &r.summary;
    let num = |c: &crate::columns::Column| {
        let v = c.value(r);
        v.f64().or(v.i64().map(|i| i as f64)).or(v.bool().map(|b| f64::from(u8::from(b)))).unwrap_or(f64::NAN)
    };
    RunOutcome {
        index: r.index,
        failed: s.status == wiper_core::Status::Failed,
        jumped: s.jumped(),
        t_jump: s.t_jump,
        jump_margin: s.jump_margin,
        n_min: s.n_min,
        outputs: outputs.iter().map(|c| num(c)).collect(),
    }
}

/// Every verified run of the dataset in `runs`, by id, read under the shared lock.
fn stored(
    runs: &Path,
    study: &Study,
    outputs: &[&'static crate::columns::Column],
) -> Result<HashMap<RunId, RunOutcome>, SweepError> {
    let lock = crate::dataset::lock::DatasetLock::open(runs)?;
    let _held = lock.shared()?;
    let mut m = HashMap::new();
    for p in crate::dataset::parts(runs)? {
        for r in crate::dataset::verify::verified_rows(&runs.join(p), study)? {
            m.insert(r.run_id, outcome(&r, outputs));
        }
    }
    Ok(m)
}

/// What the stored runs of the dataset in `runs` tell sampling in rounds, by id.
pub fn seen(runs: &Path, study: &Study) -> Result<HashMap<RunId, crate::design::rounds::SampleResult>, SweepError> {
    Ok(stored(runs, study, &[])?
        .into_iter()
        .map(|(id, o)| (id, crate::design::rounds::SampleResult { failed: o.failed, jumped: o.jumped }))
        .collect())
}

/// The stored runs' jump margins, by id (None where a run failed, or has no margin): the limit
/// state of subset simulation and AK-MCS; and their run indices (AK-MCS's rounds).
pub fn margins(runs: &Path, study: &Study) -> Result<(HashMap<RunId, G>, BTreeSet<u64>), SweepError> {
    let have = stored(runs, study, &[])?;
    let indices = have.values().map(|o| o.index).collect();
    Ok((have.into_iter().map(|(id, o)| (id, if o.failed { None } else { o.jump_margin })).collect(), indices))
}

fn quantiles(mut x: Vec<f64>) -> Vec<Quantile> {
    x.retain(|v| v.is_finite());
    x.sort_by(f64::total_cmp);
    QUANTILES
        .iter()
        .map(|q| {
            let (low, high) = quantile_interval(&x, *q);
            Quantile { value: quantile(&x, *q), low, high }
        })
        .collect()
}

/// Summarises the sampled plans of the dataset in `runs`; `extra` names further numeric
/// columns whose Sobol indices to compute (Saltelli designs).
pub fn summarise(runs: &Path, extra: &[String]) -> Result<Vec<PointSummary>, SweepError> {
    let study = Study::require(runs)?;
    let mut names: Vec<&str> = DEFAULT_OUTPUTS.to_vec();
    names.extend(extra.iter().map(String::as_str).filter(|n| !DEFAULT_OUTPUTS.contains(n)));
    let outputs = names.iter().map(|n| numeric(n)).collect::<Result<Vec<_>, _>>()?;
    let mut sampled: Vec<(String, Spec)> = Vec::new();
    for p in study.plans.iter().filter(|p| p.command == WriterCommand::Run) {
        let spec = study.plan_spec(p)?;
        if spec.sample.is_some() {
            sampled.push((p.spec_hash.clone(), spec));
        }
    }
    if sampled.is_empty() {
        return Err(SweepError::dataset(
            runs,
            "holds no sampled plan (a spec with a `sample` section); `sweep status` describes its grids",
        ));
    }
    let have = stored(runs, &study, &outputs)?;
    let mut out = Vec::new();
    for (spec_hash, spec) in sampled {
        let plan = Plan::expand(spec)?.at_version(study.results_version);
        let margin = |id: RunId| have.get(&id).map(|o| if o.failed { None } else { o.jump_margin });
        let indices: BTreeSet<u64> = have.values().map(|o| o.index).collect();
        for g in 0..plan.len / plan.per_point {
            if plan.spec.sample.as_ref().is_some_and(|d| d.replayed()) {
                out.push(subset::point_summary(&plan, &spec_hash, g, &margin, &indices));
                continue;
            }
            let rows: Vec<Option<&RunOutcome>> =
                (0..plan.per_point).map(|j| have.get(&plan.run(g * plan.per_point + j).run_id)).collect();
            out.push(point_summary(&plan, &spec_hash, g, rows, &names));
        }
    }
    Ok(out)
}

/// The summary of grid point `g` of a sampled plan from its design rows' outcomes (None: not
/// stored); `names` are the outputs whose Sobol indices a Saltelli design gets.
fn point_summary(
    plan: &Plan,
    spec_hash: &str,
    g: usize,
    mut rows: Vec<Option<&RunOutcome>>,
    names: &[&str],
) -> PointSummary {
    let design = plan.spec.sample.as_ref().expect("a sampled plan");
    let d = design.params.len();
    // In rounds, the samples are those of the rounds reached (the last perhaps not finished:
    // its runs not stored yet count as missing).
    let stopped = design.rounds().map(|r| {
        let seen =
            |j: usize| rows[j].map(|o| crate::design::rounds::SampleResult { failed: o.failed, jumped: o.jumped });
        let p = crate::design::rounds::progress(r, seen);
        rows.truncate(p.next.unwrap_or(p.complete));
        p.next.is_none()
    });
    // A Saltelli design's AB rows share coordinates with A and B: only those count.
    let counted: Vec<Option<&RunOutcome>> = if design.method == Method::Saltelli {
        rows.iter().enumerate().filter(|(j, _)| j % (d + 2) == 0 || j % (d + 2) == d + 1).map(|(_, r)| *r).collect()
    } else {
        rows.clone()
    };
    let done: Vec<&RunOutcome> = counted.iter().flatten().copied().collect();
    let fine: Vec<&RunOutcome> = done.iter().copied().filter(|o| !o.failed).collect();
    let jumps = fine.iter().filter(|o| o.jumped).count();
    // A failed run is neither a jump nor none: the lower end counts it as no jump, the upper
    // as a jump (without failures, the Wilson interval of the finished runs).
    let failed = done.len() - fine.len();
    let (ci_low, ci_high) = if design.replicates > 1 {
        // Randomized QMC: the spread of the replicates' estimates.
        let seen =
            |j: usize| rows[j].map(|o| crate::design::rounds::SampleResult { failed: o.failed, jumped: o.jumped });
        crate::design::rounds::interval(design.replicates, rows.len(), &seen)
    } else {
        interval_both_ways(jumps, failed, done.len())
    };
    let p = crate::plan::point(&plan.spec.base, &plan.dims, g);
    let (sobol_n, sobol) =
        if design.method == Method::Saltelli { saltelli_indices(design, &rows, names, g) } else { (0, Vec::new()) };
    PointSummary {
        plan: plan.spec.name.clone(),
        spec_hash: spec_hash.to_string(),
        stopped,
        grid_point: g,
        point: plan.dims.iter().flat_map(|dm| dm.names.iter()).map(|n| (*n, p.get(n).expect("a parameter"))).collect(),
        method: design.method,
        n: counted.len(),
        missing: counted.iter().filter(|r| r.is_none()).count(),
        failed,
        jumps,
        p_jump: (!fine.is_empty()).then(|| jumps as f64 / fine.len() as f64),
        ci_low,
        ci_high,
        t_jump: quantiles(fine.iter().filter_map(|o| o.t_jump).collect()),
        jump_margin: quantiles(fine.iter().filter_map(|o| o.jump_margin).collect()),
        n_min: quantiles(fine.iter().map(|o| o.n_min).collect()),
        sobol_n,
        sobol,
        subset: None,
        kriging: None,
        design_point: Vec::new(),
    }
}

/// The Sobol indices of each output over the base points whose d+2 runs all finished (and give
/// the output a value), with the number of those base points.
#[allow(clippy::type_complexity)]
fn saltelli_indices(
    design: &crate::design::Design,
    rows: &[Option<&RunOutcome>],
    names: &[&str],
    g: usize,
) -> (usize, Vec<(String, Vec<(&'static str, Indices)>)>) {
    let d = design.params.len();
    let base: Vec<usize> = (0..design.n)
        .filter(|k| rows[k * (d + 2)..(k + 1) * (d + 2)].iter().all(|r| r.is_some_and(|o| !o.failed)))
        .collect();
    let mut out = Vec::new();
    for (oi, oname) in names.iter().enumerate() {
        let y = |k: usize, c: usize| rows[k * (d + 2) + c].expect("complete").outputs[oi];
        let usable: Vec<usize> = base.iter().copied().filter(|&k| (0..d + 2).all(|c| y(k, c).is_finite())).collect();
        if usable.len() < 2 {
            continue;
        }
        let a: Vec<f64> = usable.iter().map(|&k| y(k, 0)).collect();
        let b: Vec<f64> = usable.iter().map(|&k| y(k, d + 1)).collect();
        let ab: Vec<Vec<f64>> = (0..d).map(|i| usable.iter().map(|&k| y(k, 1 + i)).collect()).collect();
        let idx = sobol_indices(&Saltelli { a: &a, b: &b, ab: &ab }, design.seed ^ g as u64);
        out.push((oname.to_string(), design.params.iter().map(|(n, _)| *n).zip(idx).collect()));
    }
    (base.len(), out)
}
