//! `sweep run` of a plan whose runs follow from the stored ones: subset simulation and AK-MCS
//! ([`crate::replayed`]).

use std::collections::HashSet;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::report::RunReport;
use super::some::run_some;
use crate::dataset::names::runs_dir;
use crate::dataset::study::Study;
use crate::error::SweepError;
use crate::id::RunId;
use crate::plan::{Plan, PlannedRun};
use crate::runner::RunArgs;
use crate::shard::Shard;

/// Shard k of n takes the grid points g ≡ k (mod n) and runs, round after round, what each
/// point's simulation asks for next, until every one has its estimate. Resuming replays the same
/// simulation from the same runs. The first round asks for the runs the simulations have used
/// too, so that without `--resume` a dataset that holds some is refused, and the plan is
/// recorded even where every run is stored. The report counts the runs the simulations used in
/// the end (`planned`), of them those not run here as already stored.
pub(super) fn run_subset(plan: &Plan, args: &RunArgs, signal: Arc<AtomicBool>) -> Result<RunReport, SweepError> {
    let dir = runs_dir(&args.out);
    let Shard { index: k, count: n } = args.shard;
    let mut total = RunReport { dataset: dir.clone(), ..RunReport::default() };
    let mut used_now = 0;
    for round in 0.. {
        if round > 0 && signal.load(Ordering::Relaxed) {
            total.interrupted = true;
            break;
        }
        let (margins, indices) = match Study::load(&dir)? {
            Some(study) => crate::summary::margins(&dir, &study)?,
            None => Default::default(),
        };
        let margin = |id: RunId| margins.get(&id).copied();
        let (mut used, mut asks): (HashSet<RunId>, Vec<PlannedRun>) = (HashSet::new(), Vec::new());
        for g in (k..plan.len / plan.per_point).step_by(n) {
            let r = crate::replayed::replay(plan, g, &margin, &indices);
            used.extend(r.used);
            asks.extend(r.asks);
        }
        used_now = used.len() + asks.len();
        if asks.is_empty() && round > 0 {
            break;
        }
        let also = if round == 0 { used } else { HashSet::new() };
        let r = RunArgs { resume: args.resume || round > 0, ..args.clone() };
        let got = match run_some(plan, &r, signal.clone(), (|| 0..asks.len(), &also), |i| asks[i].clone()) {
            // Stopped before this round wrote anything: the rounds before it are stored.
            Err(SweepError::Interrupted) if round > 0 => RunReport { interrupted: true, ..RunReport::default() },
            got => got?,
        };
        total.absorb(got, round == 0);
        if total.interrupted || asks.is_empty() {
            break;
        }
    }
    total.planned = used_now;
    total.already_done = used_now.saturating_sub(total.ran - total.duplicates_dropped);
    Ok(total)
}
