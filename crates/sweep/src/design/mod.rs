//! Sampled designs: what the `sample` section of a spec describes (the spec reads it): `n`
//! samples of the uncertain parameters at every point of the outer grid.
//!
//! At every point of the outer grid (the spec's axes, or its base alone) the design draws `n`
//! samples of the uncertain parameters, each from its distribution ([`dist`]) at a point of the
//! unit cube ([`points`]). Sample j at grid point g is run `g · rows + j` of the plan; its values
//! depend on (seed, j, dimension) and the grid point only, so the plan is as deterministic and
//! shardable as a grid.

pub mod ask;
pub mod copula;
pub mod design_point;
pub mod dist;
pub mod gp;
pub mod hash;
pub mod kriging;
pub mod points;
pub mod rounds;
pub mod subset;

use wiper_core::{Params, param_info};

pub use dist::Dist;
pub use points::Method;

use crate::error::SweepError;

/// The most samples per grid point for `random` and `lhs`.
pub const MAX_SAMPLES: usize = 1 << 24;

/// A parsed `sample` section.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// Samples per grid point (for `saltelli`, base points: n·(d+2) runs).
    pub n: usize,
    pub method: Method,
    pub seed: u64,
    /// The uncertain parameters in the spec's order (dimension k is the k-th).
    pub params: Vec<(&'static str, Dist)>,
    /// Sample in rounds until p_jump's interval is at most this half-width ([`rounds`]).
    pub target_ci: Option<f64>,
    /// The first round's samples (with `target_ci`; otherwise `n`).
    pub n0: usize,
    /// Subset simulation's settings (`"method": "subset"`).
    pub subset: Option<SubsetLevels>,
    /// The surrogate's settings (`"method": "kriging"`; `n` is its initial directions).
    pub kriging: Option<KrigingSettings>,
    /// The parameters' correlation (a Gaussian copula), if any.
    pub correlation: Option<copula::Copula>,
    /// Independent randomizations of a `sobol` or `lhs` design (randomized QMC): sample j is
    /// point j / R of replicate j mod R, each replicate scrambled with its own seed; 1: one.
    pub replicates: usize,
}

/// A subset simulation's conditional probability per level and its most levels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubsetLevels {
    pub p0: f64,
    pub levels: usize,
}

/// A surrogate estimate's population of directions, directions per batch and most runs
/// ([`kriging`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KrigingSettings {
    pub population: usize,
    pub batch: usize,
    pub max_runs: usize,
}

impl KrigingSettings {
    pub const DEFAULT_POPULATION: usize = 10_000;
    pub const DEFAULT_BATCH: usize = 4;
    pub const DEFAULT_MAX_RUNS: usize = 1000;
    /// The run index holds the member (the 2d axes, then the population) in 22 bits, the
    /// position in 6 and the batch in 8 ([`kriging::MAX_BATCHES`]).
    pub const MAX_POPULATION: usize = (1 << 22) - 2 * kriging::MAX_DIMS;
    pub const MAX_BATCH: usize = 63;
}

impl SubsetLevels {
    pub const DEFAULT_P0: f64 = 0.1;
    /// Down to p0^10: 1e-10 at the default p0.
    pub const DEFAULT_LEVELS: usize = 10;
}

impl Design {
    /// Runs per grid point.
    pub fn rows(&self) -> usize {
        points::rows(self.method, self.n, self.params.len())
    }

    /// Its rounds, when it samples in rounds (`target_ci`).
    pub fn rounds(&self) -> Option<rounds::Rounds> {
        self.target_ci.map(|target_ci| rounds::Rounds {
            n0: self.n0,
            n: self.n,
            target_ci,
            replicates: self.replicates,
        })
    }

    /// Its subset simulation, if it is one.
    pub fn subset(&self) -> Option<subset::Subset> {
        let s = self.subset?;
        Some(subset::Subset { n: self.n, p0: s.p0, levels: s.levels, seed: self.seed, dims: self.params.len() })
    }

    /// Its AK-MCS estimate, if it is one.
    pub fn kriging(&self) -> Option<kriging::Kriging> {
        let k = self.kriging?;
        Some(kriging::Kriging {
            n: self.n,
            population: k.population,
            batch: k.batch,
            max_runs: k.max_runs,
            seed: self.seed,
            dims: self.params.len(),
        })
    }

    /// Whether its runs follow from the stored ones (subset simulation, AK-MCS): the plan's
    /// rows are only its first round.
    pub fn replayed(&self) -> bool {
        self.subset.is_some() || self.kriging.is_some()
    }

    /// Sets the uncertain parameters of `p` (a grid point) to those of the point `z` of
    /// (independent) standard normal space: each its distribution's quantile at Φ(y_k), y = z or,
    /// with a correlation, y = L z ([`copula`]).
    pub fn apply_z(&self, p: &mut Params, z: &[f64]) {
        let y = match &self.correlation {
            Some(c) => c.correlate(z),
            None => z.to_vec(),
        };
        for ((name, dist), &zk) in self.params.iter().zip(&y) {
            let info = param_info(name).expect("checked name");
            let x = dist.quantile(subset::unit(zk), info.get(p), &info.range);
            p.set(name, x).expect("checked name");
        }
    }

    /// Sets the uncertain parameters of `p` (a grid point) to those of design row `j`.
    pub fn apply(&self, p: &mut Params, j: usize) {
        let dims = self.params.len();
        if let Some(k) = self.kriging() {
            // The nominal, then each initial direction's end.
            let z: Vec<f64> =
                if j == 0 { vec![0.0; dims] } else { k.direction(j - 1).iter().map(|x| kriging::R_MAX * x).collect() };
            return self.apply_z(p, &z);
        }
        if self.replayed() {
            let z: Vec<f64> = (0..dims).map(|d| subset::start(self.seed, j, d)).collect();
            return self.apply_z(p, &z);
        }
        if self.correlation.is_some() {
            let n = statrs::distribution::Normal::standard();
            use statrs::distribution::ContinuousCDF;
            let z: Vec<f64> = (0..dims).map(|d| n.inverse_cdf(self.coordinate(j, d))).collect();
            return self.apply_z(p, &z);
        }
        for (d, (name, dist)) in self.params.iter().enumerate() {
            let info = param_info(name).expect("checked name");
            let u = self.coordinate(j, d);
            let x = dist.quantile(u, info.get(p), &info.range);
            p.set(name, x).expect("checked name");
        }
    }

    /// Coordinate `d` of design row `j` in the unit cube (with replicates, of point j / R of
    /// replicate j mod R).
    fn coordinate(&self, j: usize, d: usize) -> f64 {
        let dims = self.params.len();
        if self.replicates <= 1 {
            return points::coordinate(self.method, self.seed, self.n, dims, j, d);
        }
        let r = self.replicates;
        let seed = hash::mix(self.seed ^ ((j % r + 1) as u64 * 0x9e37_79b9_7f4a_7c15)) & 0xffff_ffff;
        points::coordinate(self.method, seed, self.n / r, dims, j / r, d)
    }

    /// The replicate of design row `j` (0 without replicates).
    pub fn replicate(&self, j: usize) -> usize {
        j % self.replicates.max(1)
    }

    /// Whether every distribution fits its parameter's range at grid point `p`; the error names
    /// the path and the grid point (`at`).
    pub fn check_at(&self, p: &Params, at: &str) -> Result<(), SweepError> {
        for (name, dist) in &self.params {
            let info = param_info(name).expect("checked name");
            if let Some(why) = dist.misfit(info.get(p), &info.range) {
                return Err(SweepError::spec(format!("sample.params.{name}"), format!("{why} (at {at})")));
            }
        }
        Ok(())
    }
}
