//! What the surrogate's process says of the population ([`super::settings::Kriging`]): each ray's end,
//! each direction's contribution with its bounds, the next batch, and the estimate.

use std::collections::HashMap;

use statrs::distribution::{ChiSquared, ContinuousCDF};

use super::settings::{Kriging, KrigingEstimate, KrigingReplay, R_MAX, SURE};
use crate::design::design_point::DesignPoint;
use crate::design::gp::Gp;
use crate::stats::Z95;

/// Two directions of one batch are at least this far apart (in length scales).
const BATCH_SPACING: f64 = 0.5;

/// Where a ray's bisection ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Ray {
    /// No jump at R_MAX.
    Safe,
    /// The boundary between `lo` (no jump) and `hi` (a jump).
    Found { lo: f64, hi: f64 },
    /// A run failed: no jump at `lo`; a jump at `hi` if `jump_at_hi` (else unknown beyond lo).
    Failed { lo: f64, hi: f64, jump_at_hi: bool },
}

/// Q_d(r) = P(χ²_d > r²).
pub(super) fn tail(d: usize, r: f64) -> f64 {
    ChiSquared::new(d as f64).expect("d ≥ 1").sf(r * r)
}

/// The contribution at ρ (0 where ρ ≤ 0: no jump within R_MAX).
fn contribution(d: usize, rho: f64) -> f64 {
    if rho <= 0.0 { 0.0 } else { tail(d, 1.0 / (rho + 1.0 / R_MAX)) }
}

/// A contribution's upper bound: at least what lies beyond R_MAX, which no ray looks at.
fn upper(d: usize, c: f64) -> f64 {
    c.max(tail(d, R_MAX))
}

impl Ray {
    /// The bounds of its contribution, and the estimate's (a failed run counts as no jump: at
    /// a known jump at `hi`, its contribution is that of `hi`).
    fn bounds(&self, d: usize) -> (f64, f64, f64) {
        match *self {
            Ray::Safe => (0.0, 0.0, tail(d, R_MAX)),
            Ray::Found { lo, hi } => (tail(d, hi), tail(d, 0.5 * (lo + hi)), tail(d, lo)),
            Ray::Failed { lo, hi, jump_at_hi: true } => (tail(d, hi), tail(d, hi), tail(d, lo)),
            Ray::Failed { lo, .. } => (0.0, 0.0, tail(d, lo)),
        }
    }

    pub(super) fn found(&self) -> bool {
        matches!(self, Ray::Found { .. } | Ray::Failed { jump_at_hi: true, .. })
    }

    /// The process's target, None for a failed ray.
    fn rho(&self) -> Option<f64> {
        match *self {
            Ray::Safe => Some(0.0),
            Ray::Found { lo, hi } => Some(2.0 / (lo + hi) - 1.0 / R_MAX),
            Ray::Failed { .. } => None,
        }
    }
}

/// The state of the replay: every ray finished so far, the runs (distinct points) and failures.
pub(super) struct Walked {
    pub(super) rays: HashMap<usize, Ray>,
    pub(super) seen: std::collections::HashSet<Vec<u64>>,
    pub(super) runs: usize,
    pub(super) failed: usize,
}

impl Walked {
    /// Counts the run at `z` once.
    pub(super) fn count(&mut self, z: &[f64], failed: bool) {
        if self.seen.insert(z.iter().map(|x| x.to_bits()).collect()) {
            self.runs += 1;
            self.failed += usize::from(failed);
        }
    }
}

impl Kriging {
    /// The process fitted to the rays run (one per distinct direction; none where every
    /// member's direction ran), and each member's contribution bounds: exact (the bracket's)
    /// where its direction ran, else the process's. None where a process is needed and cannot
    /// be fitted.
    pub(super) fn scan(&self, pop: &[Vec<f64>], w: &Walked) -> Option<(Option<Gp>, Scan)> {
        let key = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        let mut by_dir: HashMap<Vec<u64>, Ray> = HashMap::new();
        let mut ms: Vec<&usize> = w.rays.keys().collect();
        ms.sort();
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for &m in ms {
            let ray = w.rays[&m];
            if by_dir.insert(key(&pop[m]), ray).is_none()
                && let Some(rho) = ray.rho()
            {
                x.push(pop[m].clone());
                y.push(rho);
            }
        }
        let d = self.dims;
        let range = self.averaged();
        let gp = match pop[range.clone()].iter().any(|a| !by_dir.contains_key(&key(a))) {
            true => Some(Gp::fit(&x, &y)?),
            false => None,
        };
        let mut s = Scan { first: range.start, low: Vec::new(), mid: Vec::new(), high: Vec::new(), unsure: Vec::new() };
        for a in &pop[range] {
            let (lo, mid, hi, u) = match by_dir.get(&key(a)) {
                Some(ray) => {
                    let (lo, mid, hi) = ray.bounds(d);
                    (lo, mid, hi, 0.0)
                }
                None => {
                    let gp = gp.as_ref()?;
                    let (mu, sd) = gp.predict(a);
                    let (lo, hi) = (contribution(d, mu - 2.0 * sd), upper(d, contribution(d, mu + 2.0 * sd)));
                    (lo, contribution(d, mu), hi, hi - lo)
                }
            };
            s.low.push(lo);
            s.mid.push(mid);
            s.high.push(hi);
            s.unsure.push(u);
        }
        Some((gp, s))
    }

    /// The next batch, of members not run: those of largest uncertainty (ties by member), each
    /// at least [`BATCH_SPACING`] length scales from those picked before it, then the next by
    /// uncertainty, then (exploring) the next not run in member order. Empty where every member
    /// has run.
    pub(super) fn pick(&self, pop: &[Vec<f64>], scan: &Scan, w: &Walked, length: &[f64]) -> Vec<usize> {
        let unrun = |m: &usize| !w.rays.contains_key(m);
        let mut order: Vec<usize> =
            (0..scan.unsure.len()).filter(|&i| scan.unsure[i] > 0.0).map(|i| i + scan.first).filter(unrun).collect();
        order.sort_by(|&a, &b| scan.unsure[b - scan.first].total_cmp(&scan.unsure[a - scan.first]).then(a.cmp(&b)));
        let far = |a: &[f64], b: &[f64]| {
            let d2: f64 = a.iter().zip(b).zip(length).map(|((x, y), l)| ((x - y) / l).powi(2)).sum();
            d2 >= BATCH_SPACING * BATCH_SPACING
        };
        let mut picks: Vec<usize> = Vec::new();
        for &m in &order {
            if picks.len() == self.batch {
                break;
            }
            if picks.iter().all(|&p| far(&pop[p], &pop[m])) {
                picks.push(m);
            }
        }
        for m in order.iter().copied().chain(self.averaged().filter(unrun)) {
            if picks.len() == self.batch {
                break;
            }
            if !picks.contains(&m) {
                picks.push(m);
            }
        }
        picks
    }

    /// The estimate where the runs stopped without the surrogate sure (max_runs, no process).
    pub(super) fn finish(&self, pop: &[Vec<f64>], w: &Walked, rounds: usize, converged: bool) -> KrigingReplay {
        match self.scan(pop, w) {
            Some((gp, scan)) => self.done(pop, &scan, w, (rounds, converged), gp.map(|g| g.length).unwrap_or_default()),
            None => {
                // No process: the directions run count by their brackets, the others anywhere
                // in [0, 1].
                let n = self.averaged().len() as f64;
                let (mut low, mut mid, mut high) = (0.0, 0.0, 0.0);
                let mut known = 0.0;
                for m in self.averaged() {
                    if let Some(ray) = w.rays.get(&m) {
                        let (l, c, h) = ray.bounds(self.dims);
                        (low, mid, high, known) = (low + l, mid + c, high + h, known + 1.0);
                    }
                }
                KrigingReplay::Done(Box::new(KrigingEstimate {
                    p: mid / n,
                    cov: f64::INFINITY,
                    ci_low: low / n,
                    ci_high: ((high + n - known) / n).min(1.0),
                    runs: w.runs,
                    failed: w.failed,
                    directions: w.rays.len(),
                    rounds,
                    surrogate_low: low / n,
                    surrogate_high: ((high + n - known) / n).min(1.0),
                    converged: false,
                    nominal_jumps: false,
                    found: w.rays.values().any(Ray::found),
                    population: self.population,
                    length: Vec::new(),
                    design_point: design_point(pop, w),
                }))
            }
        }
    }

    pub(super) fn done(
        &self,
        pop: &[Vec<f64>],
        scan: &Scan,
        w: &Walked,
        (rounds, converged): (usize, bool),
        length: Vec<f64>,
    ) -> KrigingReplay {
        let n = scan.mid.len() as f64;
        let mean = |v: &[f64]| v.iter().sum::<f64>() / n;
        let p = mean(&scan.mid);
        let sd = (scan.mid.iter().map(|c| (c - p).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        // In one dimension ±1 are the whole distribution of directions: no sampling error.
        let se = if self.dims == 1 { 0.0 } else { sd / n.sqrt() };
        let (low, mut high) = (mean(&scan.low), mean(&scan.high));
        let found = w.rays.values().any(Ray::found);
        if !found {
            // No direction found a jump: the process has learnt nothing, and the share of
            // directions that could jump within R_MAX is bounded only by the k run (random
            // ones): 1 − 0.025^(1/k) at 97.5 %.
            let k = self.averaged().filter(|m| w.rays.contains_key(m)).count().max(1) as f64;
            high = high.max(1.0 - 0.025f64.powf(1.0 / k));
        }
        KrigingReplay::Done(Box::new(KrigingEstimate {
            p,
            cov: if p > 0.0 { se / p } else { f64::INFINITY },
            ci_low: (low - Z95 * se).max(0.0),
            ci_high: (high + Z95 * se).min(1.0),
            runs: w.runs,
            failed: w.failed,
            directions: w.rays.len(),
            rounds,
            surrogate_low: low,
            surrogate_high: high,
            converged: converged && found,
            nominal_jumps: false,
            found,
            population: self.population,
            length,
            design_point: design_point(pop, w),
        }))
    }
}

/// The nearest known jump along the directions run (a bracket's upper end, or a failed ray's
/// known jump): see [`KrigingEstimate::design_point`].
fn design_point(pop: &[Vec<f64>], w: &Walked) -> Option<DesignPoint> {
    let mut best: Option<(f64, usize)> = None;
    let mut ms: Vec<&usize> = w.rays.keys().collect();
    ms.sort();
    for &m in ms {
        let r = match w.rays[&m] {
            Ray::Found { hi, .. } | Ray::Failed { hi, jump_at_hi: true, .. } => hi,
            _ => continue,
        };
        if best.is_none_or(|(b, _)| r < b) {
            best = Some((r, m));
        }
    }
    best.map(|(beta, m)| DesignPoint { beta, z: pop[m].iter().map(|a| a * beta).collect(), runs: 0 })
}

/// Each averaged member's contribution (member `first + i` at i): its bounds and estimate,
/// and the width the process leaves.
pub(super) struct Scan {
    pub(super) first: usize,
    pub(super) low: Vec<f64>,
    pub(super) mid: Vec<f64>,
    pub(super) high: Vec<f64>,
    pub(super) unsure: Vec<f64>,
}

impl Scan {
    /// Whether the surrogate's bounds are within [`SURE`] of the estimate (or all zero).
    pub(super) fn sure(&self) -> bool {
        let (lo, mid, hi) = (self.low.iter().sum::<f64>(), self.mid.iter().sum::<f64>(), self.high.iter().sum::<f64>());
        hi - lo <= SURE * mid || hi == 0.0
    }
}
