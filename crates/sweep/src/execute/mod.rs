//! `sweep run`: one shard of a plan into a runs dataset, resumable, alongside any other writers.

use std::collections::HashSet;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::dataset::names::runs_dir;
use crate::dataset::study::Study;
use crate::error::SweepError;
use crate::id::RunId;
use crate::plan::Plan;
use crate::runner::RunArgs;
use crate::shard::Shard;

mod report;
mod some;
mod subset;

pub use report::RunReport;
use some::run_some;

/// Runs shard `args.shard` of `plan` into `args.out/runs/`.
pub fn run_sweep(plan: &Plan, args: &RunArgs, signal: Arc<AtomicBool>) -> Result<RunReport, SweepError> {
    if plan.spec.sample.as_ref().is_some_and(|d| d.target_ci.is_some()) {
        return run_rounds(plan, args, signal);
    }
    if plan.spec.sample.as_ref().is_some_and(|d| d.replayed()) {
        return subset::run_subset(plan, args, signal);
    }
    let Shard { index: k, count: n } = args.shard;
    run_some(plan, args, signal, (|| plan.shard(k, n), &HashSet::new()), |i| plan.run(i))
}

/// A sampled plan in rounds ([`crate::design::rounds`]): shard k of n takes the grid points
/// g ≡ k (mod n), and runs, round after round, the samples that the stored runs say each
/// still needs, until none does. Resuming reads the same decisions from the same runs.
fn run_rounds(plan: &Plan, args: &RunArgs, signal: Arc<AtomicBool>) -> Result<RunReport, SweepError> {
    use crate::design::rounds::{SampleResult, progress};
    let rounds = plan.spec.sample.as_ref().and_then(|d| d.rounds()).expect("a plan sampled in rounds");
    let dir = runs_dir(&args.out);
    let Shard { index: k, count: n } = args.shard;
    let pp = plan.per_point;
    let id = |i: usize| plan.run(i).run_id;
    let mut total = RunReport { dataset: dir.clone(), ..RunReport::default() };
    for round in 0.. {
        let seen: std::collections::HashMap<RunId, SampleResult> = match Study::load(&dir)? {
            Some(study) => crate::summary::seen(&dir, &study)?,
            None => Default::default(),
        };
        let mut todo = Vec::new();
        for g in (k..plan.len / pp).step_by(n) {
            let p = progress(rounds, |j| seen.get(&id(g * pp + j)).copied());
            if let Some(size) = p.next {
                todo.extend((g * pp + p.complete..g * pp + size).filter(|&i| plan.is_first(i)));
            }
        }
        if todo.is_empty() {
            break;
        }
        let r = RunArgs { resume: args.resume || round > 0, ..args.clone() };
        let got = match run_some(plan, &r, signal.clone(), (|| todo.iter().copied(), &HashSet::new()), |i| plan.run(i))
        {
            // Stopped before this round wrote anything: the rounds before it are stored.
            Err(SweepError::Interrupted) if round > 0 => RunReport { interrupted: true, ..RunReport::default() },
            got => got?,
        };
        total.absorb(got, round == 0);
        if total.interrupted {
            break;
        }
    }
    Ok(total)
}
