//! A Gaussian process (universal kriging) for the jump margin in standard normal space: a linear
//! trend β₀ + Σ βᵢ zᵢ fitted by generalized least squares, and a stationary residual with the
//! anisotropic squared-exponential correlation exp(−Σ (zᵢ − z'ᵢ)² / (2 ℓᵢ²)), its length scales
//! ℓᵢ those of the largest concentrated likelihood (Nelder-Mead on ln ℓ from the best of an
//! isotropic scan), the process variance and β profiled out (Santner, Williams & Notz, *The
//! Design and Analysis of Computer Experiments*, §3.3; DACE's formulation).
//!
//! The linear trend makes the tail sane: far from the runs the prediction follows the plane
//! through them, as the margin nearly does, rather than the data's mean. Every step is a
//! function of the training points in their order, so a fit is the same wherever it runs.

use nalgebra::{DMatrix, DVector};

/// The smallest and largest length scale (standard deviations of the inputs).
const LN_L_MIN: f64 = -3.0; // 0.05
const LN_L_MAX: f64 = 4.0; // 55
/// The nugget on the correlation matrix's diagonal (relative; raised tenfold until it factors).
const NUGGET: f64 = 1e-10;
/// Likelihood evaluations of the Nelder-Mead search, per input dimension.
const EVALS_PER_DIM: usize = 60;

/// A fitted process.
#[derive(Clone, Debug)]
pub struct Gp {
    x: Vec<Vec<f64>>,
    /// 1 / (2 ℓᵢ²).
    inv: Vec<f64>,
    /// The length scales ℓᵢ.
    pub length: Vec<f64>,
    /// The outputs' centre and scale (the fit is of the standardized outputs).
    centre: f64,
    scale: f64,
    /// Cholesky factor L of the correlation matrix R = L Lᵀ.
    l: DMatrix<f64>,
    /// R⁻¹ (y − F β).
    alpha: DVector<f64>,
    beta: DVector<f64>,
    /// The process variance σ² (standardized).
    sigma2: f64,
    /// L⁻¹ F, and the Cholesky factor of A = Fᵀ R⁻¹ F.
    lf: DMatrix<f64>,
    la: DMatrix<f64>,
}

/// The solution of one likelihood evaluation.
struct Solved {
    l: DMatrix<f64>,
    alpha: DVector<f64>,
    beta: DVector<f64>,
    sigma2: f64,
    lf: DMatrix<f64>,
    la: DMatrix<f64>,
    /// n ln σ² + ln det R: twice the negative concentrated log-likelihood, less constants.
    objective: f64,
}

fn trend(z: &[f64]) -> impl Iterator<Item = f64> + '_ {
    std::iter::once(1.0).chain(z.iter().copied())
}

fn correlation(a: &[f64], b: &[f64], inv: &[f64]) -> f64 {
    let s: f64 = a.iter().zip(b).zip(inv).map(|((x, y), w)| (x - y) * (x - y) * w).sum();
    (-s).exp()
}

fn solve(x: &[Vec<f64>], y: &DVector<f64>, inv: &[f64]) -> Option<Solved> {
    let n = x.len();
    let p = x[0].len() + 1;
    let mut r = DMatrix::from_fn(n, n, |i, j| correlation(&x[i], &x[j], inv));
    let mut nugget = NUGGET;
    let l = loop {
        let mut m = r.clone();
        for i in 0..n {
            m[(i, i)] += nugget;
        }
        if let Some(c) = m.cholesky() {
            break c.unpack();
        }
        nugget *= 10.0;
        if nugget > 1e-4 {
            return None;
        }
        r = DMatrix::from_fn(n, n, |i, j| correlation(&x[i], &x[j], inv));
    };
    let f = DMatrix::from_fn(n, p, |i, k| if k == 0 { 1.0 } else { x[i][k - 1] });
    let lf = l.solve_lower_triangular(&f)?;
    let ly = l.solve_lower_triangular(y)?;
    let a = lf.transpose() * &lf;
    let la = a.cholesky()?.unpack();
    // β = A⁻¹ (L⁻¹F)ᵀ L⁻¹y.
    let beta = {
        let rhs = lf.transpose() * &ly;
        let t = la.solve_lower_triangular(&rhs)?;
        la.transpose().solve_upper_triangular(&t)?
    };
    let resid = &ly - &lf * &beta;
    let sigma2 = resid.norm_squared() / n as f64;
    let alpha = l.transpose().solve_upper_triangular(&resid)?;
    let log_det: f64 = 2.0 * l.diagonal().iter().map(|d| d.ln()).sum::<f64>();
    let objective = n as f64 * sigma2.max(1e-300).ln() + log_det;
    objective.is_finite().then_some(Solved { l, alpha, beta, sigma2, lf, la, objective })
}

fn inv_of(ln_l: &[f64]) -> Vec<f64> {
    ln_l.iter().map(|v| 0.5 * (-2.0 * v.clamp(LN_L_MIN, LN_L_MAX)).exp()).collect()
}

/// Nelder-Mead minimization of `f` from `x0` with initial steps `step`, `evals` evaluations.
fn nelder_mead(f: &mut impl FnMut(&[f64]) -> f64, x0: &[f64], step: f64, evals: usize) -> Vec<f64> {
    let d = x0.len();
    let mut simplex: Vec<(Vec<f64>, f64)> = (0..=d)
        .map(|i| {
            let mut x = x0.to_vec();
            if i > 0 {
                x[i - 1] += step;
            }
            let v = f(&x);
            (x, v)
        })
        .collect();
    let mut used = d + 1;
    let point = |c: &[f64], w: &[f64], t: f64| -> Vec<f64> { c.iter().zip(w).map(|(a, b)| a + t * (b - a)).collect() };
    while used < evals {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let centroid: Vec<f64> = (0..d).map(|k| simplex[..d].iter().map(|s| s.0[k]).sum::<f64>() / d as f64).collect();
        let worst = simplex[d].clone();
        let reflected = point(&centroid, &worst.0, -1.0);
        let fr = f(&reflected);
        used += 1;
        if fr < simplex[0].1 {
            let expanded = point(&centroid, &worst.0, -2.0);
            let fe = f(&expanded);
            used += 1;
            simplex[d] = if fe < fr { (expanded, fe) } else { (reflected, fr) };
        } else if fr < simplex[d - 1].1 {
            simplex[d] = (reflected, fr);
        } else {
            let contracted = point(&centroid, &worst.0, 0.5);
            let fc = f(&contracted);
            used += 1;
            if fc < worst.1 {
                simplex[d] = (contracted, fc);
            } else {
                let best = simplex[0].0.clone();
                for s in simplex.iter_mut().skip(1) {
                    s.0 = point(&best, &s.0, 0.5);
                    s.1 = f(&s.0);
                    used += 1;
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex.swap_remove(0).0
}

impl Gp {
    /// Fits the process to the outputs `y` at the points `x` (at least d + 2 of them, distinct),
    /// or None where no length scales give a correlation matrix that factors.
    pub fn fit(x: &[Vec<f64>], y: &[f64]) -> Option<Gp> {
        let d = x.first()?.len();
        if x.len() < d + 2 {
            return None;
        }
        let n = y.len() as f64;
        let centre = y.iter().sum::<f64>() / n;
        let scale = (y.iter().map(|v| (v - centre).powi(2)).sum::<f64>() / n).sqrt().max(1e-300);
        let ys = DVector::from_iterator(y.len(), y.iter().map(|v| (v - centre) / scale));
        let mut objective = |ln_l: &[f64]| solve(x, &ys, &inv_of(ln_l)).map_or(f64::INFINITY, |s| s.objective);
        let start = [-1.0, 0.0, 1.0, 2.0, 3.0]
            .iter()
            .map(|&v| vec![v; d])
            .map(|x| (objective(&x), x))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("five starts")
            .1;
        let best = nelder_mead(&mut objective, &start, 0.5, EVALS_PER_DIM * d);
        let ln_l: Vec<f64> = best.iter().map(|v| v.clamp(LN_L_MIN, LN_L_MAX)).collect();
        let inv = inv_of(&ln_l);
        let s = solve(x, &ys, &inv)?;
        Some(Gp {
            x: x.to_vec(),
            length: ln_l.iter().map(|v| v.exp()).collect(),
            inv,
            centre,
            scale,
            l: s.l,
            alpha: s.alpha,
            beta: s.beta,
            sigma2: s.sigma2,
            lf: s.lf,
            la: s.la,
        })
    }

    fn r(&self, z: &[f64]) -> DVector<f64> {
        DVector::from_iterator(self.x.len(), self.x.iter().map(|xi| correlation(xi, z, &self.inv)))
    }

    /// The predicted mean at `z`.
    pub fn mean(&self, z: &[f64]) -> f64 {
        let t: f64 = trend(z).zip(self.beta.iter()).map(|(f, b)| f * b).sum();
        let s: f64 = self.x.iter().zip(self.alpha.iter()).map(|(xi, a)| a * correlation(xi, z, &self.inv)).sum();
        self.centre + self.scale * (t + s)
    }

    /// The predicted mean and standard deviation at `z` (universal kriging's variance, with the
    /// trend's uncertainty).
    pub fn predict(&self, z: &[f64]) -> (f64, f64) {
        let r = self.r(z);
        let s = self.l.solve_lower_triangular(&r).expect("a factor");
        let f = DVector::from_iterator(z.len() + 1, trend(z));
        let u = self.lf.transpose() * &s - f;
        let au = self.la.solve_lower_triangular(&u).expect("a factor");
        let var = self.sigma2 * (1.0 - s.norm_squared() + au.norm_squared());
        (self.mean(z), self.scale * var.max(0.0).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<Vec<f64>> {
        (0..n)
            .flat_map(|i| {
                (0..n)
                    .map(move |j| vec![-3.0 + 6.0 * i as f64 / (n - 1) as f64, -3.0 + 6.0 * j as f64 / (n - 1) as f64])
            })
            .collect()
    }

    #[test]
    fn it_interpolates_and_its_sd_vanishes_at_the_runs() {
        let x = grid(6);
        let g = |z: &[f64]| (z[0]).sin() + 0.3 * z[1] * z[1];
        let y: Vec<f64> = x.iter().map(|z| g(z)).collect();
        let gp = Gp::fit(&x, &y).expect("a fit");
        for (z, v) in x.iter().zip(&y) {
            let (m, s) = gp.predict(z);
            assert!((m - v).abs() < 1e-4, "at a run: {m} vs {v}");
            assert!(s < 1e-3, "sd at a run: {s}");
        }
        // Between the runs it is close, with a finite sd.
        let mut worst: f64 = 0.0;
        for k in 0..200 {
            let z = [-2.9 + 5.8 * ((k * 37) % 200) as f64 / 200.0, -2.9 + 5.8 * ((k * 91) % 200) as f64 / 200.0];
            let (m, s) = gp.predict(&z);
            worst = worst.max((m - g(&z)).abs());
            assert!(s.is_finite() && s >= 0.0, "sd at {z:?}: {s}");
        }
        assert!(worst < 0.05, "largest error between the runs {worst}");
    }

    #[test]
    fn a_plane_is_its_trend_far_away() {
        let x = grid(4);
        let g = |z: &[f64]| 3.0 - 0.6 * z[0] - 0.8 * z[1];
        let y: Vec<f64> = x.iter().map(|z| g(z)).collect();
        let gp = Gp::fit(&x, &y).expect("a fit");
        for z in [[8.0, 0.0], [0.0, -9.0], [6.0, 6.0]] {
            assert!((gp.mean(&z) - g(&z)).abs() < 1e-6 * (1.0 + g(&z).abs()), "at {z:?}: {}", gp.mean(&z));
            assert!(gp.predict(&z).1.is_finite());
        }
    }
}
