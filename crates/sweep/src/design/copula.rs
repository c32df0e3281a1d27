//! Correlated inputs: a Gaussian copula (the Nataf transformation). The uncertain parameters
//! keep their distributions; their dependence is that of standard normals y = L z with the
//! correlation matrix R = L Lᵀ (L its Cholesky factor), each parameter its distribution's
//! quantile at Φ(y_k). R is the correlation of the normal scores; the parameters' own (Pearson)
//! correlation is R's for normal marginals, and their rank (Spearman) correlation
//! (6/π) asin(R/2) for any continuous ones.

use nalgebra::DMatrix;

/// A validated correlation matrix, by its Cholesky factor.
#[derive(Clone, Debug, PartialEq)]
pub struct Copula {
    /// The correlations as the spec gives them: (dimension, dimension, ρ).
    pub pairs: Vec<(usize, usize, f64)>,
    /// L, lower triangular, row-major.
    l: Vec<f64>,
    d: usize,
}

impl Copula {
    /// The copula of `d` dimensions with the correlations `pairs` (the rest 0), or R's smallest
    /// eigenvalue where R is not positive definite.
    pub fn new(d: usize, pairs: Vec<(usize, usize, f64)>) -> Result<Copula, f64> {
        let mut r = DMatrix::<f64>::identity(d, d);
        for &(a, b, rho) in &pairs {
            r[(a, b)] = rho;
            r[(b, a)] = rho;
        }
        match r.clone().cholesky() {
            Some(c) => {
                let l = c.l();
                let l = (0..d).flat_map(|i| (0..d).map(move |j| (i, j))).map(|(i, j)| l[(i, j)]).collect();
                Ok(Copula { pairs, l, d })
            }
            None => Err(r.symmetric_eigenvalues().min()),
        }
    }

    /// y = L z: independent standard normals made correlated.
    pub fn correlate(&self, z: &[f64]) -> Vec<f64> {
        (0..self.d).map(|i| (0..=i).map(|j| self.l[i * self.d + j] * z[j]).sum()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn its_factor_reproduces_the_matrix_and_refuses_a_contradiction() {
        let c = Copula::new(3, vec![(0, 1, 0.6), (1, 2, -0.3)]).unwrap();
        // Columns of L are the images of the unit vectors; R = L Lᵀ.
        let col = |j: usize| c.correlate(&(0..3).map(|k| f64::from(u8::from(k == j))).collect::<Vec<_>>());
        let cols: Vec<Vec<f64>> = (0..3).map(col).collect();
        let r = |a: usize, b: usize| (0..3).map(|j| cols[j][a] * cols[j][b]).sum::<f64>();
        for (a, b, want) in [(0, 0, 1.0), (0, 1, 0.6), (1, 2, -0.3), (0, 2, 0.0), (2, 2, 1.0)] {
            assert!((r(a, b) - want).abs() < 1e-15, "R[{a},{b}] = {}", r(a, b));
        }
        // Three parameters each strongly tied to the others, one pair the wrong way round.
        let e = Copula::new(3, vec![(0, 1, 0.9), (0, 2, 0.9), (1, 2, -0.9)]).unwrap_err();
        assert!(e < 0.0, "{e}");
    }

    fn ranks(x: &[f64]) -> Vec<f64> {
        let mut idx: Vec<usize> = (0..x.len()).collect();
        idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let mut r = vec![0.0; x.len()];
        for (k, &i) in idx.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    }

    fn pearson(x: &[f64], y: &[f64]) -> f64 {
        let n = x.len() as f64;
        let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
        let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
        let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
        sxy / (sxx * syy).sqrt()
    }

    /// Every method's samples have the declared dependence: h_d and k2 (normal) the Pearson
    /// correlation 0.6, A and B (uniform) the rank correlation (6/π) asin(−0.5/2), within three
    /// standard errors ((1 − ρ²)/√n); the marginals are unchanged (a uniform's mean and range).
    #[test]
    fn sampled_parameters_have_the_declared_correlation() {
        let spec = |method: &str, n: usize| {
            serde_json::json!({"n": n, "method": method, "seed": 5,
                "params": {"h_d": {"normal": {"sd": 0.0002}}, "k2": {"normal": {"sd": 0.0001}},
                    "A": {"uniform": [0.3, 0.5]}, "B": {"uniform": [3, 7]}},
                "correlation": [["h_d", "k2", 0.6], ["B", "A", -0.5]]})
        };
        let spearman = (6.0 / std::f64::consts::PI) * (-0.25f64).asin();
        for (method, n) in [("random", 4096), ("lhs", 4096), ("sobol", 4096), ("subset", 4000)] {
            let d = crate::spec::sample::parse(&spec(method, n), &[]).unwrap();
            let draws: Vec<wiper_core::Params> = (0..n)
                .map(|j| {
                    let mut p = wiper_core::Params::table1();
                    d.apply(&mut p, j);
                    p
                })
                .collect();
            let col = |name: &str| draws.iter().map(|p| p.get(name).unwrap()).collect::<Vec<f64>>();
            let (h, k, a, b) = (col("h_d"), col("k2"), col("A"), col("B"));
            let se = |rho: f64| 3.0 * (1.0 - rho * rho) / (n as f64).sqrt();
            let r = pearson(&h, &k);
            assert!((r - 0.6).abs() < se(0.6), "{method}: Pearson {r}");
            let rs = pearson(&ranks(&a), &ranks(&b));
            assert!((rs - spearman).abs() < se(spearman), "{method}: Spearman {rs} against {spearman}");
            let mean_a = a.iter().sum::<f64>() / n as f64;
            assert!((mean_a - 0.4).abs() < 0.005 && a.iter().all(|x| (0.3..=0.5).contains(x)), "{method}: A");
        }
    }
}
