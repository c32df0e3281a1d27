//! A surrogate-assisted estimate: directional simulation (Bjerager, J. Eng. Mech. 114 (1988)
//! 1285) with a Gaussian process of the jump boundary's distance along each direction, learnt
//! where it matters (active learning as in AK-MCS, Echard et al., Struct. Saf. 33 (2011) 145, on
//! the boundary instead of the margin: the margin is flat until just before an onset, MODEL.md).
//!
//! In standard normal space z = r a, r = |z| ~ χ_d and a uniform on the sphere, independent.
//! Where the blade jumps along a direction a beyond a distance r*(a) (the nominal safe, one
//! crossing per ray), P(jump) = E_a[Q_d(r*(a))], Q_d(r) = P(χ²_d > r²). Each direction run is a
//! bisection of the outcome along its ray on [0, [`R_MAX`]] to 1e-3; a population of
//! `population` directions is classified by the process of ρ(a) = 1/r* − 1/R_MAX (0 where no
//! jump within R_MAX), and the next `batch` directions are those whose contribution the process
//! is least sure of (Q_d at ρ ± 2σ), until the surrogate's share of the interval is below
//! [`SURE`] of the estimate, or the runs reach `max_runs`.
//!
//! The initial directions are the 2d axes and `n − 2d` random ones.
//!
//! Replayed from the stored runs: a ray's bisection follows from its outcomes, and a run of
//! direction batch k ≥ 1 carries (k, step, position, member) in its run index, so a replay fits
//! the process once (to the complete batches), not once per batch.

mod replay;
mod scan;
mod settings;

pub use settings::{Kriging, KrigingEstimate, KrigingReplay, MAX_BATCHES, MAX_DIMS, Pick, R_MAX, STEPS, SURE};

#[cfg(test)]
#[path = "tests.rs"]
mod tests;
