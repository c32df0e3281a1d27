//! The summary of a grid point sampled by subset simulation.

use super::point::{DesignCoordinate, PointSummary};
use crate::design::Method;
use crate::design::subset::{G, Replay};
use crate::id::RunId;
use crate::plan::{Plan, point};
use crate::subset_plan::replay;

/// The summary of grid point `g` (see [`replay`]): its estimate once the simulation has
/// finished (`stopped`), else how many runs its next round still needs (`missing`). `n` is the
/// runs it took; `jumps` those with a jump. The quantiles are left empty: the samples of the
/// levels past the first are conditional ones, not draws of the distribution.
pub fn point_summary(plan: &Plan, spec_hash: &str, g: usize, margin: &impl Fn(RunId) -> Option<G>) -> PointSummary {
    let r = replay(plan, g, margin);
    let jumps = r.used.iter().filter(|id| margin(**id).flatten().is_some_and(|m| m <= 0.0)).count();
    let failed = r.used.iter().filter(|id| margin(**id).is_some_and(|m| m.is_none())).count();
    let base = point(&plan.spec.base, &plan.dims, g);
    let est = match r.replay {
        Replay::Done(e) => Some(*e),
        Replay::Ask(_) => None,
    };
    let design = plan.spec.sample.as_ref().expect("a sampled plan");
    let design_point = match est.as_ref().and_then(|e| e.design_point.as_ref()) {
        Some(dp) => {
            let mut at = base.clone();
            design.apply_z(&mut at, &dp.z);
            design
                .params
                .iter()
                .zip(dp.z.iter().zip(dp.importance()))
                .map(|((name, _), (&z, importance))| DesignCoordinate {
                    param: name,
                    value: at.get(name).expect("a parameter"),
                    z,
                    importance,
                })
                .collect()
        }
        None => Vec::new(),
    };
    PointSummary {
        plan: plan.spec.name.clone(),
        spec_hash: spec_hash.to_string(),
        stopped: Some(est.is_some()),
        grid_point: g,
        point: plan.dims.iter().flat_map(|d| d.names.iter()).map(|n| (*n, base.get(n).expect("a parameter"))).collect(),
        method: Method::Subset,
        n: r.used.len(),
        missing: r.asks.len(),
        failed,
        jumps,
        p_jump: est.as_ref().map(|e| e.p),
        ci_low: est.as_ref().map_or(0.0, |e| e.ci_low),
        ci_high: est.as_ref().map_or(1.0, |e| e.ci_high),
        t_jump: vec![Default::default(); 3],
        jump_margin: vec![Default::default(); 3],
        n_min: vec![Default::default(); 3],
        sobol_n: 0,
        sobol: Vec::new(),
        subset: est,
        design_point,
    }
}
