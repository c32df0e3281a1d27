//! The runs of a plan whose runs follow from the stored ones: subset simulation
//! ([`crate::design::subset`]) and AK-MCS ([`crate::design::kriging`]). At each grid point the
//! algorithm is replayed against the stored runs: what it has used and what it asks for next.
//! `sweep run` runs the asks round after round, `sweep status` counts the runs, `sweep summary`
//! reads the estimate, all from the same [`replay`].
//!
//! Level 0 (the initial design) is the plan's rows (run `g · n + j`). A later level's run of a
//! subset simulation gets the index 2^40 + g·2^32 + level·2^26 + step·2^16 + chain (the
//! `run_index` column), so that every run of a grid point's simulation has its own; the design
//! point's search and its importance samples are levels 61-63
//! ([`crate::design::design_point`]), importance sample j at step 0 and position j. The
//! surrogate's (directional simulation) plan rows are the nominal (row 0) and its initial
//! directions' ends (row 1 + j); its later runs get 2^62 + g·2^40 + batch·2^32 + step·2^28 +
//! position·2^22 + member: the replay reads its batches back from the stored run indices.

use std::collections::BTreeSet;

use wiper_core::Params;

use crate::columns::SEARCH_INDEX;
use crate::design::kriging::{KrigingEstimate, KrigingReplay, Pick};
use crate::design::subset::{Ask, Estimate, G, Replay};
use crate::id::RunId;
use crate::plan::{Plan, PlannedRun, point};

/// The first run index of AK-MCS's rounds.
pub const KRIGING_INDEX: u64 = 1 << 62;

/// A finished estimate.
#[derive(Clone, Debug, PartialEq)]
pub enum Done {
    Subset(Box<Estimate>),
    Kriging(Box<KrigingEstimate>),
}

/// A grid point's simulation as the stored runs take it.
pub struct PointReplay {
    /// The runs it has used, stored (level 0's rows and every later run so far).
    pub used: Vec<RunId>,
    /// Its estimate, once it has one.
    pub done: Option<Done>,
    /// The runs it asks for next, as runs of the plan.
    pub asks: Vec<PlannedRun>,
}

/// The run index of chain `chain`'s move at `step` of `level` (≥ 1) at grid point `g`.
fn index(g: usize, level: usize, step: usize, chain: usize) -> u64 {
    SEARCH_INDEX + ((g as u64) << 32) + ((level as u64) << 26) + ((step as u64) << 16) + chain as u64
}

/// The run index of the surrogate's `pick` at grid point `g` (of `rows` plan rows per point).
fn kriging_index(g: usize, rows: usize, p: &Pick) -> u64 {
    match (p.batch, p.step) {
        (0, 0) if p.member == usize::MAX => (g * rows) as u64,
        (0, 0) => (g * rows + 1 + p.position) as u64,
        _ => {
            KRIGING_INDEX
                + ((g as u64) << 40)
                + ((p.batch as u64) << 32)
                + ((p.step as u64) << 28)
                + ((p.position as u64) << 22)
                + p.member as u64
        }
    }
}

/// The surrogate's picks of grid point `g` among the stored run indices.
fn kriging_picks(g: usize, indices: &BTreeSet<u64>) -> Vec<Pick> {
    let lo = KRIGING_INDEX + ((g as u64) << 40);
    indices
        .range(lo..lo + (1 << 40))
        .map(|i| {
            let x = i - lo;
            Pick {
                batch: (x >> 32) as usize,
                step: ((x >> 28) & 15) as usize,
                position: ((x >> 22) & 63) as usize,
                member: (x & ((1 << 22) - 1)) as usize,
            }
        })
        .collect()
}

/// The simulation of grid point `g` of `plan` (a replayed design) against the stored runs'
/// margins `margin(id)` (None: not stored; Some(None): failed) and their run indices.
pub fn replay(plan: &Plan, g: usize, margin: &impl Fn(RunId) -> Option<G>, indices: &BTreeSet<u64>) -> PointReplay {
    let design = plan.spec.sample.as_ref().expect("a sampled plan");
    let base = point(&plan.spec.base, &plan.dims, g);
    let params = |z: &[f64]| -> Params {
        let mut p = base.clone();
        design.apply_z(&mut p, z);
        p
    };
    let mut used = Vec::new();
    let mut look = |z: &[f64]| {
        let id = plan.run_with(params(z), 0).run_id;
        let m = margin(id);
        if m.is_some() {
            used.push(id);
        }
        m
    };
    let (done, asks) = if let Some(k) = design.kriging() {
        match k.replay(&mut look, &kriging_picks(g, indices)) {
            KrigingReplay::Ask(z) => {
                (None, z.iter().map(|(p, z)| plan.run_with(params(z), kriging_index(g, plan.per_point, p))).collect())
            }
            KrigingReplay::Done(e) => (Some(Done::Kriging(e)), Vec::new()),
        }
    } else {
        let sub = design.subset().expect("a subset design");
        match sub.replay(&mut look) {
            Replay::Ask(Ask { level: 0, z, .. }) => {
                (None, z.iter().map(|(j, z)| plan.run_with(params(z), (g * sub.n + j) as u64)).collect())
            }
            Replay::Ask(Ask { level, step, z }) => {
                (None, z.iter().map(|(c, z)| plan.run_with(params(z), index(g, level, step, *c))).collect())
            }
            Replay::Done(e) => (Some(Done::Subset(e)), Vec::new()),
        }
    };
    used.sort_unstable();
    used.dedup();
    PointReplay { used, done, asks }
}
