//! Subset simulation (Au & Beck, Prob. Eng. Mech. 16 (2001) 263): P(g ≤ 0) as the product of
//! the conditional probabilities of nested events F_i = {g ≤ b_i}, each about p0, the samples of
//! each level drawn by Markov chains (the component-wise "modified Metropolis" of the paper)
//! started from the previous level's samples in F_i.
//!
//! It works in standard normal space: a sample is z ∈ R^d, its coordinates u_k = Φ(z_k), and a
//! parameter's value is its distribution's quantile at u_k ([`super::Design::apply_z`]). g is the
//! jump margin (N; ≤ 0 is a jump); a failed run has no g and counts as no jump in the estimate
//! and as a jump in the upper bound ([`Estimate::ci_high`]).
//!
//! The algorithm is *replayed* ([`Subset::replay`]): run from its start against the outcomes
//! stored so far, it stops at the first round (level 0, or one step of every chain of a level)
//! whose runs are not all stored and returns them. Every random number is a hash of (seed,
//! level, chain, step, dimension), so the samples are a function of the stored runs only, and
//! any sharding, order or resume gives the same runs.

use statrs::distribution::{ContinuousCDF, Normal};

use super::hash::{bits, open_unit};
use crate::stats::Z95;

// Streams of the hash (those of `points` are 1-4).
const START: u64 = 11;
const MOVE: u64 = 12;
const ACCEPT: u64 = 13;

/// Half-width of the uniform proposal of one coordinate (in standard deviations): Au & Beck's
/// choice, and OpenTURNS' `SubsetSampling` default (a proposal range of 2).
pub const SPREAD: f64 = 1.0;

/// −ln(0.025): the upper end of a 97.5 % bound on a proportion of 0 in n is about this over n.
const ZERO_BOUND: f64 = 3.688_879_454_113_936;

/// A subset simulation: `n` samples per level, the conditional probability `p0` of each
/// intermediate level, at most `levels` levels, over `dims` standard normal coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subset {
    pub n: usize,
    pub p0: f64,
    pub levels: usize,
    pub seed: u64,
    pub dims: usize,
}

pub use super::ask::{Ask, G};

/// One level of an estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Its threshold b (0 for the last level).
    pub threshold: f64,
    /// The fraction of its samples with g ≤ b (the conditional probability).
    pub p: f64,
    /// The coefficient of variation of `p` (Au & Beck's Eq. 28, chains' correlation included).
    pub cov: f64,
    /// The chains' correlation factor γ (0 at level 0, whose samples are independent).
    pub gamma: f64,
    /// Runs of the level that failed (level 0: samples; later: chains' candidates, rejected).
    pub failed: usize,
}

/// A finished estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub p: f64,
    /// The coefficient of variation of `p`: Σ δ_i, Au & Beck's bound for fully correlated
    /// levels (the levels' estimates are correlated through the seeds that pass from one level
    /// to the next; √(Σ δ_i²), their bound for uncorrelated levels, was half the spread of the
    /// estimates on a plane at 1e-6, Σ δ_i within 10 % of it: MODEL.md's tables).
    pub cov: f64,
    /// The 95 % interval: log-normal about `p` with that coefficient of variation; its upper end
    /// counts every failed run as a jump.
    pub ci_low: f64,
    pub ci_high: f64,
    pub levels: Vec<Level>,
    /// Distinct runs its levels took.
    pub runs: usize,
    /// Of those, failed.
    pub failed: usize,
    /// The most likely way to jump, where a level holds a jump.
    pub design_point: Option<super::design_point::DesignPoint>,
    /// The second, independent estimate: importance sampling about the design point.
    pub importance: Option<super::design_point::Importance>,
}

/// Where a replay stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum Replay {
    /// The runs of the next round not stored yet (level 0: by sample; later: by chain).
    Ask(Ask),
    Done(Box<Estimate>),
}

fn std_normal() -> Normal {
    Normal::standard()
}

/// Coordinate `d` of level 0's sample `j` with `seed`, in standard normal space.
pub fn start(seed: u64, j: usize, d: usize) -> f64 {
    std_normal().inverse_cdf(open_unit(bits(seed, START, j as u64, d as u64)))
}

/// Φ(z), the coordinate in the unit interval of a standard normal value.
pub fn unit(z: f64) -> f64 {
    std_normal().cdf(z)
}

impl Subset {
    /// Markov chains per level (seeds of the next level): p0·n.
    pub fn chains(&self) -> usize {
        (self.p0 * self.n as f64).round() as usize
    }

    /// Samples per chain (the seed included): 1/p0.
    pub fn steps(&self) -> usize {
        self.n / self.chains()
    }

    /// Level 0's sample `j`: independent standard normal coordinates.
    pub fn start(&self, j: usize) -> Vec<f64> {
        (0..self.dims).map(|d| start(self.seed, j, d)).collect()
    }

    /// The candidate of chain `chain` at step `step` of level `level` from its state `z`: each
    /// coordinate moved by a uniform step of ±[`SPREAD`] and kept with probability
    /// min(1, φ(ξ)/φ(z)) (Au & Beck's modified Metropolis; otherwise it stays).
    fn propose(&self, z: &[f64], level: usize, chain: usize, step: usize) -> Vec<f64> {
        let key = ((level as u64) << 44) | ((chain as u64) << 22) | step as u64;
        let mut out = z.to_vec();
        for (d, x) in out.iter_mut().enumerate() {
            let xi = *x + SPREAD * (2.0 * open_unit(bits(self.seed, MOVE, key, d as u64)) - 1.0);
            let ratio = (-(xi * xi - *x * *x) / 2.0).exp();
            if open_unit(bits(self.seed, ACCEPT, key, d as u64)) < ratio {
                *x = xi;
            }
        }
        out
    }

    /// Runs the algorithm against the stored outcomes `look(z)` (None: not stored), up to the
    /// first round with runs still to do (see the module docs): the levels, then the design
    /// point and importance sampling about it ([`super::design_point`]).
    pub fn replay(&self, look: &mut impl FnMut(&[f64]) -> Option<G>) -> Replay {
        let phases = |look: &mut _| -> Result<Estimate, Ask> {
            let (mut est, failures) = self.levels(look)?;
            est.design_point = super::design_point::find(self.dims, &failures, look)?;
            if let Some(dp) = est.design_point.as_ref().filter(|dp| dp.beta > 0.0) {
                est.importance = Some(super::design_point::importance((self.n, self.seed), dp, look)?);
            }
            Ok(est)
        };
        match phases(look) {
            Ok(est) => Replay::Done(Box::new(est)),
            Err(ask) => Replay::Ask(ask),
        }
    }

    /// The levels of the simulation: its estimate, and the last level's samples with a jump
    /// (g ≤ 0), in standard normal space; or the round still to do.
    fn levels(&self, look: &mut impl FnMut(&[f64]) -> Option<G>) -> Result<(Estimate, Vec<Vec<f64>>), Ask> {
        let (nc, ns) = (self.chains(), self.steps());
        let z: Vec<Vec<f64>> = (0..self.n).map(|j| self.start(j)).collect();
        let got: Vec<Option<G>> = z.iter().map(|zj| look(zj)).collect();
        let missing: Vec<(usize, Vec<f64>)> =
            (0..self.n).filter(|&j| got[j].is_none()).map(|j| (j, z[j].clone())).collect();
        if !missing.is_empty() {
            return Err(Ask { level: 0, step: 0, z: missing });
        }
        let (mut z, mut g): (Vec<Vec<f64>>, Vec<G>) = (z, got.into_iter().map(|g| g.expect("all stored")).collect());
        let mut runs = self.n;
        let mut failed = g.iter().filter(|g| g.is_none()).count();
        let mut level_failed = failed;
        let mut levels: Vec<Level> = Vec::new();
        loop {
            let key = |g: &G| g.unwrap_or(f64::INFINITY);
            let mut order: Vec<usize> = (0..self.n).collect();
            order.sort_by(|&a, &b| key(&g[a]).total_cmp(&key(&g[b])).then(a.cmp(&b)));
            let b = 0.5 * (key(&g[order[nc - 1]]) + key(&g[order[nc]]));
            let last = !b.is_finite() || b <= 0.0 || levels.len() + 1 == self.levels;
            let threshold = if last { 0.0 } else { b };
            let inside: Vec<bool> = g.iter().map(|v| key(v) <= threshold).collect();
            let chained = !levels.is_empty();
            levels.push(level_stats(&inside, level_failed, threshold, if chained { (nc, ns) } else { (self.n, 1) }));
            if last {
                let failures = z.into_iter().zip(&g).filter(|(_, v)| key(v) <= 0.0).map(|(z, _)| z).collect();
                return Ok((estimate(levels, self.n, runs, failed), failures));
            }
            // The next level: nc chains from the nc samples with the smallest g.
            let level = levels.len();
            let mut state: Vec<(Vec<f64>, G)> = order[..nc].iter().map(|&i| (z[i].clone(), g[i])).collect();
            let mut next: Vec<Vec<(Vec<f64>, G)>> = state.iter().map(|s| vec![s.clone()]).collect();
            level_failed = 0;
            for step in 1..ns {
                let cand: Vec<Vec<f64>> =
                    state.iter().enumerate().map(|(c, (zc, _))| self.propose(zc, level, c, step)).collect();
                let moved: Vec<bool> = (0..nc).map(|c| cand[c] != state[c].0).collect();
                let seen: Vec<Option<G>> =
                    (0..nc).map(|c| if moved[c] { look(&cand[c]) } else { Some(state[c].1) }).collect();
                let missing: Vec<(usize, Vec<f64>)> =
                    (0..nc).filter(|&c| seen[c].is_none()).map(|c| (c, cand[c].clone())).collect();
                if !missing.is_empty() {
                    return Err(Ask { level, step, z: missing });
                }
                for c in 0..nc {
                    let gc = seen[c].expect("all stored");
                    if moved[c] {
                        runs += 1;
                        level_failed += usize::from(gc.is_none());
                        if key(&gc) <= b {
                            state[c] = (cand[c].clone(), gc);
                        }
                    }
                    next[c].push(state[c].clone());
                }
            }
            failed += level_failed;
            (z, g) = next.into_iter().flatten().unzip();
        }
    }
}

/// The statistics of one level from its samples' indicators `inside` (chain-major: chain c's
/// samples at c·ns..(c + 1)·ns; `(n, 1)` for independent samples).
fn level_stats(inside: &[bool], failed: usize, threshold: f64, (nc, ns): (usize, usize)) -> Level {
    let n = inside.len();
    let p = inside.iter().filter(|i| **i).count() as f64 / n as f64;
    let gamma = gamma(inside, p, (nc, ns));
    let cov = if p > 0.0 { ((1.0 - p) / (n as f64 * p) * (1.0 + gamma)).sqrt() } else { f64::INFINITY };
    Level { threshold, p, cov, gamma, failed }
}

/// Au & Beck's γ (Eq. 29): 2 Σ_k (1 − k·nc/n) ρ(k) over the lags k of the chains, ρ(k) the
/// indicator's correlation at lag k estimated from all chains.
fn gamma(inside: &[bool], p: f64, (nc, ns): (usize, usize)) -> f64 {
    let n = (nc * ns) as f64;
    let r0 = p * (1.0 - p);
    if r0 == 0.0 || ns < 2 {
        return 0.0;
    }
    let at = |c: usize, l: usize| f64::from(u8::from(inside[c * ns + l]));
    let mut gamma = 0.0;
    for k in 1..ns {
        let pairs = (nc * (ns - k)) as f64;
        let sum: f64 = (0..nc).map(|c| (0..ns - k).map(|l| at(c, l) * at(c, l + k)).sum::<f64>()).sum();
        let rho = (sum / pairs - p * p) / r0;
        gamma += 2.0 * (1.0 - k as f64 * nc as f64 / n) * rho;
    }
    gamma
}

/// The estimate of finished levels, each of `n` samples.
fn estimate(levels: Vec<Level>, n: usize, runs: usize, failed: usize) -> Estimate {
    let p: f64 = levels.iter().map(|l| l.p).product();
    let cov = levels.iter().map(|l| l.cov).sum::<f64>();
    let spread = (Z95 * (1.0 + cov * cov).ln().sqrt()).exp();
    // Every failed run a jump: a sample inside the level's event (a candidate so would have
    // been accepted).
    let share = |l: &Level| l.p + l.failed as f64 / n as f64;
    let last = levels.last().expect("a level");
    let upper_last = if share(last) > 0.0 { share(last) } else { ZERO_BOUND / n as f64 };
    let upper: f64 = levels[..levels.len() - 1].iter().map(share).product::<f64>() * upper_last.min(1.0);
    let (ci_low, ci_high) = if p > 0.0 { (p / spread, (upper * spread).min(1.0)) } else { (0.0, upper.min(1.0)) };
    Estimate { p, cov, ci_low, ci_high, levels, runs, failed, design_point: None, importance: None }
}

#[cfg(test)]
#[path = "subset_tests.rs"]
mod tests;
