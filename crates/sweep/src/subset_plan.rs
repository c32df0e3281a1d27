//! The runs of a plan sampled by subset simulation ([`crate::design::subset`]): at each grid
//! point the algorithm replayed against the stored runs, what it has used and what it asks for
//! next. `sweep run` runs the asks round after round, `sweep status` counts the runs, `sweep
//! summary` reads the estimate, all from the same [`replay`].
//!
//! Level 0 is the plan's rows (run `g · n + j`); a later level's run gets the index
//! 2^40 + g·2^32 + level·2^26 + step·2^16 + chain (the `run_index` column), so that every run
//! of a grid point's simulation has its own; the design point's search and its importance
//! samples are levels 61-63 ([`crate::design::design_point`]), importance sample j at step 0
//! and position j.

use wiper_core::Params;

use crate::columns::SEARCH_INDEX;
use crate::design::subset::{Ask, G, Replay};
use crate::id::RunId;
use crate::plan::{Plan, PlannedRun, point};

/// A grid point's simulation as the stored runs take it.
pub struct PointReplay {
    /// The runs it has used, stored (level 0's rows and every chain's moves so far).
    pub used: Vec<RunId>,
    /// Where it stands: the runs it asks for next, or its estimate.
    pub replay: Replay,
    /// The asks as runs of the plan.
    pub asks: Vec<PlannedRun>,
}

/// The run index of chain `chain`'s move at `step` of `level` (≥ 1) at grid point `g`.
fn index(g: usize, level: usize, step: usize, chain: usize) -> u64 {
    SEARCH_INDEX + ((g as u64) << 32) + ((level as u64) << 26) + ((step as u64) << 16) + chain as u64
}

/// The simulation of grid point `g` of `plan` (a subset design) against the stored runs'
/// margins `margin(id)` (None: not stored; Some(None): failed).
pub fn replay(plan: &Plan, g: usize, margin: &impl Fn(RunId) -> Option<G>) -> PointReplay {
    let design = plan.spec.sample.as_ref().expect("a sampled plan");
    let sub = design.subset().expect("a subset design");
    let base = point(&plan.spec.base, &plan.dims, g);
    let params = |z: &[f64]| -> Params {
        let mut p = base.clone();
        design.apply_z(&mut p, z);
        p
    };
    let mut used = Vec::new();
    let replay = sub.replay(&mut |z: &[f64]| {
        let id = plan.run_with(params(z), 0).run_id;
        let m = margin(id);
        if m.is_some() {
            used.push(id);
        }
        m
    });
    let asks = match &replay {
        Replay::Ask(Ask { level: 0, z, .. }) => {
            z.iter().map(|(j, z)| plan.run_with(params(z), (g * sub.n + j) as u64)).collect()
        }
        Replay::Ask(Ask { level, step, z }) => {
            z.iter().map(|(c, z)| plan.run_with(params(z), index(g, *level, *step, *c))).collect()
        }
        Replay::Done(_) => Vec::new(),
    };
    used.sort_unstable();
    used.dedup();
    PointReplay { used, replay, asks }
}
