//! The statistics of sampled designs: a binomial proportion's Wilson interval, quantiles, and
//! first-order and total Sobol indices from a Saltelli design with bootstrap intervals.

use crate::design::hash::{bits, open_unit};

/// Φ⁻¹(0.975): the normal quantile of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval (Wilson, JASA 22 (1927) 209) of `k` successes in `n` trials at
/// normal quantile `z`; `(0, 1)` for `n = 0`.
pub fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At k = 0 or k = n an end is exactly 0 or 1; rounding must not move it.
    let lo = if k == 0.0 { 0.0 } else { (centre - half).max(0.0) };
    let hi = if k == n { 1.0 } else { (centre + half).min(1.0) };
    (lo, hi)
}

/// The 95 % interval of a jump probability from `jumps` and `failed` of `done` finished runs:
/// Wilson's, with the failed runs as no jump at its lower end and as jumps at its upper end (a
/// failed run is neither). Without failures, the Wilson interval of the runs.
pub fn interval_both_ways(jumps: usize, failed: usize, done: usize) -> (f64, f64) {
    (wilson(jumps, done, Z95).0, wilson(jumps + failed, done, Z95).1)
}

/// The 95 % interval of a jump probability from R independent randomizations of a
/// quasi-random design (randomized QMC; Owen, "Monte Carlo variance of scrambled net
/// quadrature", SIAM J. Numer. Anal. 34 (1997) 1884): each replicate's `(jumps, failed, done)`,
/// the mean of their fractions ± t_{R−1} · their standard deviation / √R, the failed runs as no
/// jump at the lower end and as jumps at the upper end. Where the replicates all agree, their
/// spread says nothing: if every sample is a jump, or none, the Wilson interval of them pooled;
/// if they agree on a fraction k/m between (a stratified design's fractions are multiples of
/// 1/m), that fraction ± 1/m, the most a replicate of m stratified points can be off where one
/// stratum straddles the onset.
pub fn rqmc_interval(replicates: &[(usize, usize, usize)]) -> (f64, f64) {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    let live: Vec<&(usize, usize, usize)> = replicates.iter().filter(|r| r.2 > 0).collect();
    let r = live.len();
    let pooled = |f: fn(&(usize, usize, usize)) -> usize| live.iter().map(|x| f(x)).sum::<usize>();
    let (jumps, failed, done) = (pooled(|x| x.0), pooled(|x| x.1), pooled(|x| x.2));
    let frac = |k: fn(&(usize, usize, usize)) -> usize| -> Vec<f64> {
        live.iter().map(|x| k(x) as f64 / x.2 as f64).collect()
    };
    let (lo, hi) = (frac(|x| x.0), frac(|x| x.0 + x.1));
    let agree = |v: &[f64]| v.iter().all(|p| *p == v[0]);
    let ends = |v: &[f64]| v[0] == 0.0 || v[0] == 1.0;
    if r < 2 || (agree(&lo) && agree(&hi) && ends(&lo) && ends(&hi)) {
        return interval_both_ways(jumps, failed, done);
    }
    let m = live.iter().map(|x| x.2).max().expect("r ≥ 2") as f64;
    let t = StudentsT::new(0.0, 1.0, (r - 1) as f64).expect("r ≥ 2").inverse_cdf(0.975);
    let mean_sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / r as f64;
        (m, (v.iter().map(|p| (p - m).powi(2)).sum::<f64>() / (r - 1) as f64).sqrt())
    };
    let ((ml, sl), (mh, sh)) = (mean_sd(&lo), mean_sd(&hi));
    let half = |v: &[f64], s: f64| if agree(v) { 1.0 / m } else { t * s / (r as f64).sqrt() };
    ((ml - half(&lo, sl)).max(0.0), (mh + half(&hi, sh)).min(1.0))
}

/// The `q`-quantile of sorted `x` by linear interpolation between order statistics (numpy's
/// default, Hyndman–Fan type 7); `None` when empty.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * q;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(n - 1);
    Some(sorted[lo] + frac * (sorted[hi] - sorted[lo]))
}

/// The 95 % confidence interval of the `q`-quantile from sorted independent draws `x`: the order
/// statistics x_(l) ≤ x_(u) with P(x_(l) > ξ_q) = P(Bin(n, q) < l) ≤ 2.5 % and P(x_(u) < ξ_q) =
/// P(Bin(n, q) ≥ u) ≤ 2.5 %, l the largest and u the smallest such rank (distribution-free;
/// Hahn & Meeker, *Statistical Intervals*, §5.2). An end that n draws cannot bound so (too
/// few for a tail quantile) is None.
pub fn quantile_interval(sorted: &[f64], q: f64) -> (Option<f64>, Option<f64>) {
    use statrs::distribution::{Binomial, DiscreteCDF};
    let n = sorted.len();
    let Ok(b) = Binomial::new(q, n as u64) else { return (None, None) };
    let tail = (1.0 - 0.95) / 2.0;
    // B(k) = P(Bin ≤ k); the lower rank l: B(l − 1) ≤ tail, the largest such l ≥ 1.
    let lower = (1..=n).take_while(|&l| b.cdf(l as u64 - 1) <= tail).last();
    // The upper rank u: 1 − B(u − 1) ≤ tail, the smallest such u ≤ n.
    let upper = (1..=n).find(|&u| 1.0 - b.cdf(u as u64 - 1) <= tail);
    (lower.map(|l| sorted[l - 1]), upper.map(|u| sorted[u - 1]))
}

/// Sobol indices of one output for one input, with the half-widths of their 95 % intervals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Indices {
    /// First-order index S_i.
    pub first: f64,
    pub first_conf: f64,
    /// Total index S_Ti.
    pub total: f64,
    pub total_conf: f64,
}

/// The outputs of a Saltelli design for one output: `a[k]`, `b[k]`, `ab[i][k]` over base points k.
pub struct Saltelli<'a> {
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub ab: &'a [Vec<f64>],
}

/// The number of bootstrap resamples of an index's interval.
pub const BOOTSTRAP: usize = 1000;

/// First-order (Saltelli et al. 2010, eq. (b) of table 2) and total (Jansen 1999) estimators on
/// base points `idx`, the variance that of A and B together, the outputs less `centre` (the
/// mean over every row of the design, taken once before resampling): SALib's `sobol.analyze`,
/// which standardises the outputs so. The total index does not depend on the centre; the
/// first-order one does in a finite sample, and far less once centred.
fn estimate(s: &Saltelli<'_>, i: usize, idx: &[usize], centre: f64, floor: f64) -> (f64, f64) {
    let n = idx.len() as f64;
    let all = idx.iter().flat_map(|&k| [s.a[k], s.b[k]]);
    let mean = all.clone().sum::<f64>() / (2.0 * n);
    // numpy's var (population, ddof 0) over A and B stacked, as SALib computes it.
    let var = all.map(|y| (y - mean) * (y - mean)).sum::<f64>() / (2.0 * n);
    // A variance at the rounding level of the outputs (or a resample that drew only points
    // of one value) gives no index.
    if var <= floor {
        return (f64::NAN, f64::NAN);
    }
    let ab = &s.ab[i];
    let first = idx.iter().map(|&k| (s.b[k] - centre) * (ab[k] - s.a[k])).sum::<f64>() / n / var;
    let total = idx.iter().map(|&k| (s.a[k] - ab[k]).powi(2)).sum::<f64>() / (2.0 * n) / var;
    (first, total)
}

/// Sample standard deviation (ddof 1) of the finite `x`.
fn sd(x: &[f64]) -> f64 {
    let v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    let n = v.len() as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let m = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// The variance of A and B together (numpy's, ddof 0).
fn ab_variance(s: &Saltelli<'_>) -> f64 {
    let all = s.a.iter().chain(s.b);
    let m = all.clone().sum::<f64>() / (2 * s.a.len()) as f64;
    all.map(|y| (y - m) * (y - m)).sum::<f64>() / (2 * s.a.len()) as f64
}

/// A resample whose variance is below this fraction of the sample's drew (nearly) one value
/// only: its indices are 0/0 and it is left out of the interval (SALib keeps it, and its
/// interval can then reach 1e13 on a discrete output with a few base points).
pub const DEGENERATE: f64 = 1e-6;

/// The indices of every input (NaN where the output does not vary over A and B), with
/// bootstrap intervals: `z`·(sd over [`BOOTSTRAP`] resamples of the base points, those of
/// [`DEGENERATE`] variance left out), as SALib gives them; the resamples are drawn from `seed`
/// by counter, so the same outputs give the same intervals.
pub fn sobol_indices(s: &Saltelli<'_>, seed: u64) -> Vec<Indices> {
    let n = s.a.len();
    let all: Vec<usize> = (0..n).collect();
    let rows = s.a.iter().chain(s.b).chain(s.ab.iter().flatten());
    let centre = rows.clone().sum::<f64>() / rows.clone().count() as f64;
    // The rounding level of the outputs' variance: below it a variance is noise.
    let scale = rows.fold(0.0f64, |m, y| m.max((y - centre).abs()));
    let floor = (1e-12 * scale).powi(2).max(f64::MIN_POSITIVE);
    let resample_floor = floor.max(DEGENERATE * ab_variance(s));
    (0..s.ab.len())
        .map(|i| {
            let (first, total) = estimate(s, i, &all, centre, floor);
            let (mut f, mut t) = (Vec::with_capacity(BOOTSTRAP), Vec::with_capacity(BOOTSTRAP));
            for r in 0..BOOTSTRAP {
                let idx: Vec<usize> = (0..n)
                    .map(|k| {
                        ((open_unit(bits(seed, 0x5a17e11, (r * n + k) as u64, i as u64)) * n as f64) as usize)
                            .min(n - 1)
                    })
                    .collect();
                let (a, b) = estimate(s, i, &idx, centre, resample_floor);
                f.push(a);
                t.push(b);
            }
            Indices { first, first_conf: Z95 * sd(&f), total, total_conf: Z95 * sd(&t) }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::points::{Method, coordinate};

    #[test]
    fn wilson_matches_its_closed_form_and_ends() {
        // 5 of 20 at 95 %: (0.1119, 0.4687) (Newcombe, Stat. Med. 17 (1998) 857, table I).
        let (lo, hi) = wilson(5, 20, Z95);
        assert!((lo - 0.1119).abs() < 5e-5 && (hi - 0.4687).abs() < 5e-5, "{lo} {hi}");
        assert_eq!(wilson(0, 10, Z95).0, 0.0);
        assert_eq!(wilson(10, 10, Z95).1, 1.0);
        // 0 of 29: upper end z²/(n+z²).
        let (_, hi) = wilson(0, 29, Z95);
        assert!((hi - Z95 * Z95 / (29.0 + Z95 * Z95)).abs() < 1e-15);
    }

    #[test]
    fn failed_runs_widen_the_interval_both_ways() {
        // 5 jumps and 11 failed of 16: the 5 finished alone say [0.57, 1]; both ways, the lower
        // end is that of 5 in 16.
        let (lo, hi) = interval_both_ways(5, 11, 16);
        assert_eq!((lo, hi), (wilson(5, 16, Z95).0, 1.0));
        assert!((lo - 0.1417).abs() < 1e-3, "{lo}");
        assert_eq!(interval_both_ways(3, 0, 10), wilson(3, 10, Z95));
    }

    #[test]
    fn quantile_intervals_cover_at_95_percent_and_need_enough_draws() {
        // The median of 10 draws: ranks 2 and 9 (P(Bin(10, ½) ≤ 1) = 1.1 %, ≤ 2 is 5.5 %).
        let x: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(quantile_interval(&x, 0.5), (Some(2.0), Some(9.0)));
        // The 5 % quantile of 10 draws has no lower bound (0.95^10 = 60 % > 2.5 %).
        assert_eq!(quantile_interval(&x, 0.05).0, None);
        // Coverage over seeds: the median and the 95 % quantile of 200 uniform draws.
        for (q, truth) in [(0.5, 0.5), (0.95, 0.95), (0.05, 0.05)] {
            let trials = 2000;
            let covered = (0..trials)
                .filter(|&s| {
                    let mut v: Vec<f64> = (0..200).map(|i| open_unit(bits(s, 9, i, 0))).collect();
                    v.sort_by(f64::total_cmp);
                    let (lo, hi) = quantile_interval(&v, q);
                    lo.unwrap() <= truth && truth <= hi.unwrap()
                })
                .count();
            let rate = covered as f64 / trials as f64;
            assert!((0.94..0.985).contains(&rate), "q {q}: coverage {rate}");
        }
    }

    #[test]
    fn quantiles_are_numpys() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&x, 0.5), Some(2.5));
        assert_eq!(quantile(&x, 0.0), Some(1.0));
        assert_eq!(quantile(&x, 1.0), Some(4.0));
        assert!((quantile(&x, 0.05).unwrap() - 1.15).abs() < 1e-15);
        assert_eq!(quantile(&[], 0.5), None);
    }

    /// The Ishigami function f = sin x1 + 7 sin² x2 + 0.1 x3⁴ sin x1 on [−π, π]³ (Ishigami &
    /// Homma 1990) has analytic indices S = (0.3139, 0.4424, 0), S_T = (0.5576, 0.4424, 0.2437)
    /// (Sobol' & Levitan 1999); the estimates from a 2^13-point Saltelli design are within their
    /// intervals and within 0.02 of them.
    #[test]
    fn ishigami_indices_are_the_analytic_ones() {
        let (n, d) = (1usize << 13, 3);
        let pi = std::f64::consts::PI;
        let f = |x: &[f64]| x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin();
        let row = |r: usize| -> Vec<f64> {
            (0..d).map(|j| -pi + 2.0 * pi * coordinate(Method::Saltelli, 7, n, d, r, j)).collect()
        };
        let y: Vec<f64> = (0..n * (d + 2)).map(|r| f(&row(r))).collect();
        let a: Vec<f64> = (0..n).map(|k| y[k * (d + 2)]).collect();
        let b: Vec<f64> = (0..n).map(|k| y[k * (d + 2) + d + 1]).collect();
        let ab: Vec<Vec<f64>> = (0..d).map(|i| (0..n).map(|k| y[k * (d + 2) + 1 + i]).collect()).collect();
        let got = sobol_indices(&Saltelli { a: &a, b: &b, ab: &ab }, 1);
        let (a7, b1) = (7.0f64, 0.1f64);
        let v1 = 0.5 * (1.0 + b1 * pi.powi(4) / 5.0).powi(2);
        let v2 = a7 * a7 / 8.0;
        let v13 = b1 * b1 * pi.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
        let v = v1 + v2 + v13;
        let want = [(v1 / v, (v1 + v13) / v), (v2 / v, v2 / v), (0.0, v13 / v)];
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            eprintln!(
                "x{}: S {:.4} ± {:.4} (exact {:.4}), ST {:.4} ± {:.4} (exact {:.4})",
                i + 1,
                g.first,
                g.first_conf,
                w.0,
                g.total,
                g.total_conf,
                w.1
            );
            assert!((g.first - w.0).abs() < g.first_conf.max(0.005) && (g.first - w.0).abs() < 0.02, "S{}", i + 1);
            assert!((g.total - w.1).abs() < g.total_conf.max(0.005) && (g.total - w.1).abs() < 0.02, "ST{}", i + 1);
            assert!(g.first_conf > 0.0 && g.first_conf < 0.05 && g.total_conf < 0.05);
        }
        // Centred as SALib centres them, the estimates do not move when the output is shifted.
        let up = |v: &[f64]| v.iter().map(|y| y + 100.0).collect::<Vec<f64>>();
        let ab_up: Vec<Vec<f64>> = ab.iter().map(|v| up(v)).collect();
        let shifted = sobol_indices(&Saltelli { a: &up(&a), b: &up(&b), ab: &ab_up }, 1);
        for (g, h) in got.iter().zip(&shifted) {
            assert!((g.first - h.first).abs() < 1e-9 && (g.total - h.total).abs() < 1e-9);
            assert!((g.first_conf - h.first_conf).abs() < 1e-9);
        }
    }
}
