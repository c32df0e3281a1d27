//! The summary of a grid point sampled by subset simulation or AK-MCS.

use std::collections::BTreeSet;

use super::point::{DesignCoordinate, PointSummary};
use crate::design::subset::G;
use crate::id::RunId;
use crate::plan::{Plan, point};
use crate::replayed::{Done, replay};

/// The summary of grid point `g` (see [`replay`]): its estimate once the simulation has
/// finished (`stopped`), else how many runs its next round still needs (`missing`). `n` is the
/// runs it took; `jumps` those with a jump. The quantiles are left empty: the samples of the
/// levels past the first are conditional ones, not draws of the distribution.
pub fn point_summary(
    plan: &Plan,
    spec_hash: &str,
    g: usize,
    margin: &impl Fn(RunId) -> Option<G>,
    indices: &BTreeSet<u64>,
) -> PointSummary {
    let r = replay(plan, g, margin, indices);
    let jumps = r.used.iter().filter(|id| margin(**id).flatten().is_some_and(|m| m <= 0.0)).count();
    let failed = r.used.iter().filter(|id| margin(**id).is_some_and(|m| m.is_none())).count();
    let base = point(&plan.spec.base, &plan.dims, g);
    let (est, kriging) = match r.done {
        Some(Done::Subset(e)) => (Some(*e), None),
        Some(Done::Kriging(e)) => (None, Some(*e)),
        None => (None, None),
    };
    let design = plan.spec.sample.as_ref().expect("a sampled plan");
    let (p_jump, ci_low, ci_high) = match (&est, &kriging) {
        (Some(e), _) => (Some(e.p), e.ci_low, e.ci_high),
        (_, Some(k)) => (Some(k.p), k.ci_low, k.ci_high),
        _ => (None, 0.0, 1.0),
    };
    let found = est.as_ref().and_then(|e| e.design_point.as_ref());
    let design_point = match found.or(kriging.as_ref().and_then(|k| k.design_point.as_ref())) {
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
        stopped: Some(r.asks.is_empty()),
        grid_point: g,
        point: plan.dims.iter().flat_map(|d| d.names.iter()).map(|n| (*n, base.get(n).expect("a parameter"))).collect(),
        method: design.method,
        n: r.used.len(),
        missing: r.asks.len(),
        failed,
        jumps,
        p_jump,
        ci_low,
        ci_high,
        t_jump: vec![Default::default(); 3],
        jump_margin: vec![Default::default(); 3],
        n_min: vec![Default::default(); 3],
        sobol_n: 0,
        sobol: Vec::new(),
        subset: est,
        kriging,
        design_point,
    }
}
