//! The design point of a subset simulation, the most likely way to jump: the point of the jump
//! boundary {g = 0} nearest the nominal (z = 0) in standard normal space, its distance β (the
//! reliability index) and the direction cosines α = z*/β (each parameter's importance α_k²);
//! and importance sampling about it, a second estimate of P(jump) independent of the levels'.
//!
//! It is found with the sign of g alone (g, the jump margin, is steep near an onset), as the
//! boundary search finds an onset: bisection along rays from the nominal through the last
//! level's jumping samples nearest it (d + 1 of them, at most [`MAX_RAYS`]), to [`TOL`]; then,
//! where those boundary points span a plane (d ≥ 2), bisection along the plane's normal through
//! the nominal, where it brackets a jump. The nearest of the boundary points found is the design
//! point: exact where the boundary is a plane, an upper bound on β where it curves.
//!
//! Runs are asked for as the levels' are ([`Ask`]) at the levels
//! [`RAYS`], [`NORMAL`] and [`IMPORTANCE`], so that they replay from the stored runs alike.

use statrs::distribution::{ContinuousCDF, Normal};

use super::ask::{Ask, G};
use super::hash::{bits, open_unit};
use crate::stats::Z95;

/// The levels of the asks: the rays (and the nominal, at step 0), the normal, the importance
/// samples.
pub const RAYS: usize = 61;
pub const NORMAL: usize = 62;
pub const IMPORTANCE: usize = 63;
/// How closely the bisections place a boundary point (in standard deviations).
pub const TOL: f64 = 1e-3;
/// The most rays.
pub const MAX_RAYS: usize = 32;
const IS_STREAM: u64 = 14;

/// The most likely way to jump.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignPoint {
    /// Its distance from the nominal in standard normal space (0: the nominal jumps).
    pub beta: f64,
    /// The point, in the design's independent standard normal coordinates (with a correlation,
    /// the parameters' normal scores are L z).
    pub z: Vec<f64>,
    /// Runs its search took.
    pub runs: usize,
}

impl DesignPoint {
    /// Each coordinate's importance α_k² = (z_k/β)² (they sum to 1; 0 at β = 0).
    pub fn importance(&self) -> Vec<f64> {
        self.z.iter().map(|z| if self.beta > 0.0 { (z / self.beta).powi(2) } else { 0.0 }).collect()
    }
}

/// Importance sampling about the design point: P = (1/n) Σ 1[g ≤ 0] w, the samples
/// z = z* + ξ (ξ standard normal) weighted by w = φ(z)/φ(z − z*) = exp(−ξ·z* − β²/2).
#[derive(Clone, Debug, PartialEq)]
pub struct Importance {
    pub p: f64,
    pub cov: f64,
    /// The normal 95 % interval; its upper end counts failed runs as jumps.
    pub ci_low: f64,
    pub ci_high: f64,
    pub runs: usize,
    pub failed: usize,
}

fn jumps(g: G) -> bool {
    g.is_some_and(|v| v <= 0.0)
}

fn along(u: &[f64], t: f64) -> Vec<f64> {
    u.iter().map(|x| x * t).collect()
}

/// Bisects g's sign along the rays `t·u`, t from 0 (no jump) to `hi` (a jump), all rays a
/// step per round at `level`; returns the jumping end of each, within [`TOL`].
fn bisect(
    rays: &[(Vec<f64>, f64)],
    level: usize,
    look: &mut impl FnMut(&[f64]) -> Option<G>,
    runs: &mut usize,
) -> Result<Vec<f64>, Ask> {
    let (mut lo, mut hi): (Vec<f64>, Vec<f64>) = (vec![0.0; rays.len()], rays.iter().map(|r| r.1).collect());
    for step in 1.. {
        let open: Vec<usize> = (0..rays.len()).filter(|&r| hi[r] - lo[r] > TOL).collect();
        if open.is_empty() {
            break;
        }
        let mids: Vec<(usize, Vec<f64>)> =
            open.iter().map(|&r| (r, along(&rays[r].0, 0.5 * (lo[r] + hi[r])))).collect();
        let seen: Vec<Option<G>> = mids.iter().map(|(_, z)| look(z)).collect();
        let missing: Vec<(usize, Vec<f64>)> =
            mids.iter().zip(&seen).filter(|(_, s)| s.is_none()).map(|(m, _)| m.clone()).collect();
        if !missing.is_empty() {
            return Err(Ask { level, step, z: missing });
        }
        for (&r, g) in open.iter().zip(seen) {
            *runs += 1;
            let mid = 0.5 * (lo[r] + hi[r]);
            if jumps(g.expect("all stored")) { hi[r] = mid } else { lo[r] = mid }
        }
    }
    Ok(hi)
}

/// The unit normal of the plane nearest the points `p` (total least squares: the direction of
/// least spread), turned away from the origin, and the plane's distance from it.
fn plane(p: &[Vec<f64>]) -> Option<(Vec<f64>, f64)> {
    let (k, d) = (p.len(), p[0].len());
    let mean: Vec<f64> = (0..d).map(|j| p.iter().map(|x| x[j]).sum::<f64>() / k as f64).collect();
    let cov =
        nalgebra::DMatrix::from_fn(d, d, |a, b| p.iter().map(|x| (x[a] - mean[a]) * (x[b] - mean[b])).sum::<f64>());
    let e = cov.symmetric_eigen();
    let i = e.eigenvalues.imin();
    let mut a: Vec<f64> = e.eigenvectors.column(i).iter().copied().collect();
    let c: f64 = a.iter().zip(&mean).map(|(x, m)| x * m).sum();
    if c < 0.0 {
        a.iter_mut().for_each(|x| *x = -*x);
    }
    (c.abs() > 0.0).then_some((a, c.abs()))
}

/// The design point from the last level's jumping samples `failures` (see the module docs);
/// None where there is none; or the round still to do.
pub fn find(
    dims: usize,
    failures: &[Vec<f64>],
    look: &mut impl FnMut(&[f64]) -> Option<G>,
) -> Result<Option<DesignPoint>, Ask> {
    if failures.is_empty() {
        return Ok(None);
    }
    let nominal = vec![0.0; dims];
    let Some(g0) = look(&nominal) else {
        return Err(Ask { level: RAYS, step: 0, z: vec![(0, nominal)] });
    };
    let mut runs = 1;
    if jumps(g0) {
        return Ok(Some(DesignPoint { beta: 0.0, z: nominal, runs }));
    }
    let norm = |z: &[f64]| z.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut nearest: Vec<&Vec<f64>> = failures.iter().collect();
    nearest.sort_by(|a, b| norm(a).total_cmp(&norm(b)));
    nearest.dedup();
    nearest.truncate((dims + 1).min(MAX_RAYS));
    let rays: Vec<(Vec<f64>, f64)> = nearest.iter().map(|f| (along(f, 1.0 / norm(f)), norm(f))).collect();
    let t = bisect(&rays, RAYS, look, &mut runs)?;
    let points: Vec<Vec<f64>> = rays.iter().zip(&t).map(|(r, &t)| along(&r.0, t)).collect();
    let mut best = points.iter().min_by(|a, b| norm(a).total_cmp(&norm(b))).expect("a ray").clone();
    if dims >= 2
        && points.len() >= dims
        && let Some((a, c)) = plane(&points)
    {
        {
            // A bracket along the normal: its far end must jump.
            let far = along(&a, 2.0 * c);
            let Some(g_far) = look(&far) else {
                return Err(Ask { level: NORMAL, step: 0, z: vec![(0, far)] });
            };
            runs += 1;
            if jumps(g_far) {
                let t = bisect(&[(a.clone(), 2.0 * c)], NORMAL, look, &mut runs)?;
                let z = along(&a, t[0]);
                if norm(&z) < norm(&best) {
                    best = z;
                }
            }
        }
    }
    Ok(Some(DesignPoint { beta: norm(&best), z: best, runs }))
}

/// Importance sampling about `dp` with `count` samples (a level's) drawn with `seed` (see
/// [`Importance`]); or the round still to do (one round: the samples are independent).
pub fn importance(
    (count, seed): (usize, u64),
    dp: &DesignPoint,
    look: &mut impl FnMut(&[f64]) -> Option<G>,
) -> Result<Importance, Ask> {
    let n = Normal::standard();
    let dims = dp.z.len();
    let beta2 = dp.beta * dp.beta;
    let samples: Vec<(Vec<f64>, f64)> = (0..count)
        .map(|j| {
            let xi: Vec<f64> =
                (0..dims).map(|d| n.inverse_cdf(open_unit(bits(seed, IS_STREAM, j as u64, d as u64)))).collect();
            let w = (-xi.iter().zip(&dp.z).map(|(a, b)| a * b).sum::<f64>() - beta2 / 2.0).exp();
            (xi.iter().zip(&dp.z).map(|(a, b)| a + b).collect(), w)
        })
        .collect();
    let seen: Vec<Option<G>> = samples.iter().map(|(z, _)| look(z)).collect();
    let missing: Vec<(usize, Vec<f64>)> =
        (0..count).filter(|&j| seen[j].is_none()).map(|j| (j, samples[j].0.clone())).collect();
    if !missing.is_empty() {
        return Err(Ask { level: IMPORTANCE, step: 0, z: missing });
    }
    let m = count as f64;
    let (mut s1, mut s2, mut lost, mut failed) = (0.0, 0.0, 0.0, 0);
    for ((_, w), g) in samples.iter().zip(seen) {
        match g.expect("all stored") {
            None => {
                failed += 1;
                lost += w;
            }
            Some(v) if v <= 0.0 => {
                s1 += w;
                s2 += w * w;
            }
            Some(_) => {}
        }
    }
    let p = s1 / m;
    let sd = ((s2 / m - p * p).max(0.0) / m).sqrt();
    let cov = if p > 0.0 { sd / p } else { f64::INFINITY };
    let (ci_low, ci_high) = ((p - Z95 * sd).max(0.0), (p + Z95 * sd + lost / m).min(1.0));
    Ok(Importance { p, cov, ci_low, ci_high, runs: count, failed })
}
