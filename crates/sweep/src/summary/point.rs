//! What `sweep summary` says of one grid point.

use crate::design::Method;
use crate::stats::Indices;

/// The summary of one grid point of one sampled plan.
#[derive(Clone, Debug)]
pub struct PointSummary {
    pub plan: String,
    /// The hash of the plan's spec, which tells plans of one name apart.
    pub spec_hash: String,
    /// Sampling in rounds: whether the point has stopped (its interval narrow enough, or n
    /// reached); subset simulation: whether it has its estimate; None for a fixed n.
    pub stopped: Option<bool>,
    /// The grid point's index in its plan's grid.
    pub grid_point: usize,
    /// The grid point's axis values, in the spec's order.
    pub point: Vec<(&'static str, f64)>,
    pub method: Method,
    /// Samples counted (all rows, or A and B for Saltelli; subset simulation: the runs it took).
    pub n: usize,
    pub missing: usize,
    pub failed: usize,
    pub jumps: usize,
    pub p_jump: Option<f64>,
    pub ci_low: f64,
    pub ci_high: f64,
    /// Quantiles ([`super::QUANTILES`]) of `t_jump` (jumped runs), `jump_margin` and `n_min` (finished runs).
    pub t_jump: Vec<Quantile>,
    pub jump_margin: Vec<Quantile>,
    pub n_min: Vec<Quantile>,
    /// Saltelli designs: base points used, and per output the indices of every parameter.
    pub sobol_n: usize,
    pub sobol: Vec<(String, Vec<(&'static str, Indices)>)>,
    /// Subset simulation: its estimate (its levels), once finished.
    pub subset: Option<crate::design::subset::Estimate>,
    /// AK-MCS: its estimate, once finished.
    pub kriging: Option<crate::design::kriging::KrigingEstimate>,
    /// Subset simulation: the design point, each sampled parameter's value there, its
    /// coordinate in standard normal space and its importance α².
    pub design_point: Vec<DesignCoordinate>,
}

/// A quantile of an output over a grid point's samples, with its 95 % interval
/// ([`crate::stats::quantile_interval`]); None where there are no samples, or too few for an end.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Quantile {
    pub value: Option<f64>,
    pub low: Option<f64>,
    pub high: Option<f64>,
}

/// One parameter at the design point.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignCoordinate {
    pub param: &'static str,
    pub value: f64,
    pub z: f64,
    pub importance: f64,
}
