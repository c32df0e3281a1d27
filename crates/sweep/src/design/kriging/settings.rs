//! The surrogate's settings, what a replay asks for and what it gives: see the module
//! [`super`].

/// The farthest a ray is searched (standard deviations): P(|z| > 8) is 6.3e-15 in 2
/// dimensions, 6.9e-12 in 6 and 6.2e-10 in [`MAX_DIMS`]; a direction without a jump within it
/// counts up to that much at the interval's upper end.
pub const R_MAX: f64 = 8.0;
/// The most sampled parameters.
pub const MAX_DIMS: usize = 10;
/// The most batches after the initial one (the run index holds the batch in 8 bits).
pub const MAX_BATCHES: usize = 255;
/// Bisection steps of [0, R_MAX] after its end: to 8/2^13 ≈ 1e-3.
pub const STEPS: usize = 13;
/// The width the surrogate may leave in the estimate's interval, relative to the estimate.
pub const SURE: f64 = 0.1;

/// The settings of an estimate at one grid point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kriging {
    /// The initial directions: members 0..n of the population.
    pub n: usize,
    pub population: usize,
    /// Directions per batch.
    pub batch: usize,
    /// The most runs in all (a batch started below it is finished).
    pub max_runs: usize,
    pub seed: u64,
    pub dims: usize,
}

/// A run of the estimate: its batch (0 the initial directions), bisection step (0: the ray's
/// end at R_MAX), position in the batch and member of the population.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Pick {
    pub batch: usize,
    pub step: usize,
    pub position: usize,
    pub member: usize,
}

/// A finished estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct KrigingEstimate {
    pub p: f64,
    /// The coefficient of variation of the estimate over the population's directions.
    pub cov: f64,
    /// The 95 % interval: the surrogate's bounds (ρ ± 2σ, the bisection brackets, failed rays
    /// both ways) widened by 1.96 standard errors over the directions.
    pub ci_low: f64,
    pub ci_high: f64,
    /// Runs it took, of them failed; directions run; batches after the initial one.
    pub runs: usize,
    pub failed: usize,
    pub directions: usize,
    pub rounds: usize,
    /// The surrogate's bounds on the estimate.
    pub surrogate_low: f64,
    pub surrogate_high: f64,
    /// Whether it stopped by [`SURE`] (else by max_runs, or without a process).
    pub converged: bool,
    /// The nominal itself jumps (directional simulation does not apply: p is 1).
    pub nominal_jumps: bool,
    /// Some direction found a jump within R_MAX (else the process has nothing to learn from,
    /// and the upper end is the binomial bound on the share of directions that could jump).
    pub found: bool,
    pub population: usize,
    /// The process's length scales at the end.
    pub length: Vec<f64>,
    /// The most likely way to jump found along the directions run: the nearest known jump
    /// (a bracket's upper end) over them, an upper bound on the reliability index β (no
    /// runs of its own: `runs` is 0). None without a direction that found a jump.
    pub design_point: Option<crate::design::design_point::DesignPoint>,
}

/// Where a replay stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum KrigingReplay {
    /// The runs to do next, with their points (the nominal: batch 0, step 0, member `usize::MAX`).
    Ask(Vec<(Pick, Vec<f64>)>),
    Done(Box<KrigingEstimate>),
}

impl Kriging {
    /// The members there are: the 2d axes, then the population (in one dimension ±1 alone).
    pub fn members(&self) -> usize {
        if self.dims == 1 { 2 } else { 2 * self.dims + self.population }
    }

    /// The members the estimate averages over: the population of uniform directions (in one
    /// dimension ±1, which are that), not the axes, which only teach the process.
    pub fn averaged(&self) -> std::ops::Range<usize> {
        if self.dims == 1 { 0..2 } else { 2 * self.dims..2 * self.dims + self.population }
    }

    /// Direction `m` of the population: the 2d axes first (+e_k at 2k, −e_k at 2k + 1: each
    /// tolerance alone to its extremes, so that the initial directions find a boundary any one
    /// tolerance reaches within R_MAX), then standard normal points of subset simulation's level
    /// 0 with the seed, normalized (in one dimension the axes are the whole population, and the
    /// estimate exact to the bisection).
    pub fn direction(&self, m: usize) -> Vec<f64> {
        let d = self.dims;
        if m < 2 * d || d == 1 {
            let mut a = vec![0.0; d];
            a[(m / 2) % d] = if m.is_multiple_of(2) { 1.0 } else { -1.0 };
            return a;
        }
        let z: Vec<f64> = (0..self.dims).map(|d| crate::design::subset::start(self.seed, m, d)).collect();
        let norm = z.iter().map(|x| x * x).sum::<f64>().sqrt();
        z.iter().map(|x| x / norm).collect()
    }
}
