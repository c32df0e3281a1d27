//! The distribution of one uncertain parameter, drawn by its inverse distribution function from
//! a point of the unit interval (so that Latin-hypercube and Sobol points keep their balance).
//!
//! A distribution that gives no centre (`normal` without `mean`, `lognormal` without `median`,
//! `uniform` or `triangular` as `offset`, `truncnormal` with `offset` bounds) is centred on the
//! grid point's value of the parameter (or the base value). Bounded distributions must lie in the
//! parameter's allowed range at every grid point; the unbounded ones (`normal`, `lognormal`) are
//! truncated to it, and refused where that cuts off more than [`MAX_CUT`] of their probability.

use statrs::distribution::{ContinuousCDF, Normal};
use wiper_core::params::Range;

/// The largest probability an unbounded distribution may lose to the parameter's range.
pub const MAX_CUT: f64 = 1e-6;

/// Where a distribution's centre comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Centre {
    /// Given in the spec.
    Given(f64),
    /// The grid point's (or base) value.
    Point,
}

impl Centre {
    fn at(self, point: f64) -> f64 {
        match self {
            Centre::Given(c) => c,
            Centre::Point => point,
        }
    }
}

/// A distribution, as the spec gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    /// Uniform over `[c + lo, c + hi]` (`{"offset": [lo, hi]}`, centre the point) or `[lo, hi]`.
    Uniform { centre: Centre, lo: f64, hi: f64 },
    /// Normal with mean `mean` and standard deviation `sd`.
    Normal { mean: Centre, sd: f64 },
    /// Normal cut to `[c + lo, c + hi]` (bounds given as `offset`, or absolute with `Given(0)`).
    TruncNormal { mean: Centre, sd: f64, lo: f64, hi: f64, relative: bool },
    /// `median · exp(sigma · z)`, z standard normal.
    LogNormal { median: Centre, sigma: f64 },
    /// Triangular over `[c + lo, c + hi]` with its mode at `c + mode`.
    Triangular { centre: Centre, lo: f64, mode: f64, hi: f64 },
    /// One of `values`, each with probability proportional to its weight.
    Choice { values: Vec<f64>, weights: Vec<f64> },
}

fn std_normal() -> Normal {
    Normal::standard()
}

/// `x` of a standard normal cut to `[a, b]` (in standard units) at the quantile `u` ∈ (0, 1).
fn cut_normal(u: f64, a: f64, b: f64) -> f64 {
    if b < 0.0 {
        return -cut_normal(1.0 - u, -b, -a);
    }
    let n = std_normal();
    // In the upper tail, work with the survival function, where it keeps its digits.
    let x = if a > 0.0 {
        let (sa, sb) = (n.sf(a), n.sf(b));
        -n.inverse_cdf(sa - u * (sa - sb))
    } else {
        let (fa, fb) = (n.cdf(a), n.cdf(b));
        n.inverse_cdf(fa + u * (fb - fa))
    };
    if x.is_finite() && x >= a && x <= b {
        return x;
    }
    // Beyond about 37 sd the tail's probability underflows: there the density is
    // exp(−x²/2) ∝ exp(−a(x − a)) to a factor exp(−(x − a)²/2) ≈ 1 over the few 1/a that hold
    // its mass, so the cut tail is an exponential of rate a cut at b (its quantiles within
    // about 1e-3 of their distance from a).
    let w = b - a;
    (a - (u * (-(a * w)).exp_m1()).ln_1p() / a).clamp(a, b)
}

/// The probability of a standard normal outside `[a, b]`.
fn outside(a: f64, b: f64) -> f64 {
    let n = std_normal();
    n.cdf(a) + n.sf(b)
}

impl Dist {
    /// Whether the spec gives the distribution's position absolutely (then it must not be set
    /// on a swept parameter, whose grid values it would overwrite).
    pub fn absolute(&self) -> bool {
        match self {
            Dist::Uniform { centre, .. } | Dist::Triangular { centre, .. } => *centre != Centre::Point,
            Dist::Normal { mean, .. } | Dist::TruncNormal { mean, .. } => *mean != Centre::Point,
            Dist::LogNormal { median, .. } => *median != Centre::Point,
            Dist::Choice { .. } => true,
        }
    }

    /// The value at the quantile `u` ∈ (0, 1), with the grid point's value `point`, inside `range`.
    pub fn quantile(&self, u: f64, point: f64, range: &Range) -> f64 {
        match *self {
            Dist::Uniform { centre, lo, hi } => {
                let c = centre.at(point);
                (c + lo) + u * (hi - lo)
            }
            Dist::Normal { mean, sd } => {
                let m = mean.at(point);
                m + sd * cut_normal(u, (range.min - m) / sd, (range.max - m) / sd)
            }
            Dist::TruncNormal { mean, sd, lo, hi, relative } => {
                let m = mean.at(point);
                let (lo, hi) = if relative { (m + lo, m + hi) } else { (lo, hi) };
                m + sd * cut_normal(u, (lo - m) / sd, (hi - m) / sd)
            }
            Dist::LogNormal { median, sigma } => {
                let m = median.at(point);
                let a = if range.min > 0.0 { (range.min / m).ln() / sigma } else { f64::NEG_INFINITY };
                m * (sigma * cut_normal(u, a, (range.max / m).ln() / sigma)).exp()
            }
            Dist::Triangular { centre, lo, mode, hi } => {
                let c = centre.at(point);
                let (a, m, b) = (c + lo, c + mode, c + hi);
                let f = (m - a) / (b - a);
                if u < f { a + (u * (b - a) * (m - a)).sqrt() } else { b - ((1.0 - u) * (b - a) * (b - m)).sqrt() }
            }
            Dist::Choice { ref values, ref weights } => {
                let total: f64 = weights.iter().sum();
                let mut acc = 0.0;
                for (v, w) in values.iter().zip(weights) {
                    acc += w;
                    if u * total < acc {
                        return *v;
                    }
                }
                *values.last().expect("a choice has values")
            }
        }
    }

    /// Why the distribution does not fit in `range` at the grid point's value `point`, if it
    /// does not (see the module docs).
    pub fn misfit(&self, point: f64, range: &Range) -> Option<String> {
        let (lo, hi) = match *self {
            Dist::Uniform { centre, lo, hi } => (centre.at(point) + lo, centre.at(point) + hi),
            Dist::Triangular { centre, lo, hi, .. } => (centre.at(point) + lo, centre.at(point) + hi),
            Dist::TruncNormal { mean, lo, hi, relative, .. } => {
                let m = mean.at(point);
                if relative { (m + lo, m + hi) } else { (lo, hi) }
            }
            Dist::Choice { ref values, .. } => {
                let bad = values.iter().find(|v| !range.contains(**v))?;
                return Some(format!("offers {bad}, outside the allowed range {range}"));
            }
            Dist::Normal { mean, sd } => {
                let m = mean.at(point);
                let cut = outside((range.min - m) / sd, (range.max - m) / sd);
                return (cut > MAX_CUT || !m.is_finite()).then(|| {
                    format!(
                        "with mean {m} puts {cut:.3e} of its probability outside the allowed range {range} (at most {MAX_CUT}); give a truncnormal with bounds inside it"
                    )
                });
            }
            Dist::LogNormal { median, sigma } => {
                let m = median.at(point);
                if m <= 0.0 {
                    return Some(format!("has median {m}; a lognormal needs a median > 0"));
                }
                let a = if range.min > 0.0 { (range.min / m).ln() / sigma } else { f64::NEG_INFINITY };
                let cut = outside(a, (range.max / m).ln() / sigma);
                return (cut > MAX_CUT).then(|| {
                    format!(
                        "with median {m} puts {cut:.3e} of its probability outside the allowed range {range} (at most {MAX_CUT})"
                    )
                });
            }
        };
        let inside = |x: f64| x.is_finite() && x >= range.min && x <= range.max;
        let ends_ok = (range.min_inclusive || lo > range.min) && (range.max_inclusive || hi < range.max);
        (!(inside(lo) && inside(hi) && ends_ok))
            .then(|| format!("spans [{lo}, {hi}], which leaves the allowed range {range}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::dist::parse;

    fn open() -> Range {
        Range { min: f64::NEG_INFINITY, max: f64::INFINITY, min_inclusive: false, max_inclusive: false }
    }

    #[test]
    fn quantiles_match_the_closed_forms() {
        let r = open();
        let n = Dist::Normal { mean: Centre::Point, sd: 2.0 };
        assert!((n.quantile(0.975, 1.0, &r) - (1.0 + 2.0 * 1.959963984540054)).abs() < 1e-12);
        assert_eq!(n.quantile(0.5, 1.0, &r), 1.0);
        let t = Dist::Triangular { centre: Centre::Given(0.0), lo: 0.0, mode: 1.0, hi: 2.0 };
        assert!((t.quantile(0.5, 0.0, &r) - 1.0).abs() < 1e-15);
        assert!((t.quantile(0.125, 0.0, &r) - 0.5).abs() < 1e-15);
        let l = Dist::LogNormal { median: Centre::Given(3.0), sigma: 0.5 };
        assert!((l.quantile(0.5, 0.0, &r) - 3.0).abs() < 1e-15);
        let c = Dist::Choice { values: vec![1.0, 2.0, 3.0], weights: vec![1.0, 2.0, 1.0] };
        let got: Vec<f64> = [0.1, 0.3, 0.7, 0.9].iter().map(|u| c.quantile(*u, 0.0, &r)).collect();
        assert_eq!(got, [1.0, 2.0, 2.0, 3.0]);
        // Weights whose sum would overflow still split evenly.
        let Dist::Choice { values, weights } =
            parse(&serde_json::json!({"choice": {"values": [1, 2], "weights": [1e308, 1e308]}})).unwrap()
        else {
            panic!("a choice")
        };
        let big = Dist::Choice { values, weights };
        assert_eq!([big.quantile(0.25, 0.0, &r), big.quantile(0.75, 0.0, &r)], [1.0, 2.0]);
    }

    #[test]
    fn a_cut_normal_stays_in_its_bounds_and_keeps_its_shape() {
        // Cut at one sd above the mean, deep in the upper tail and symmetric about it.
        for (a, b) in [(-1.0, 1.0), (5.0, 9.0), (-9.0, -5.0), (-f64::INFINITY, 0.0)] {
            let xs: Vec<f64> = (1..1000).map(|i| cut_normal(i as f64 / 1000.0, a, b)).collect();
            assert!(xs.iter().all(|x| *x >= a && *x <= b), "[{a}, {b}]");
            assert!(xs.windows(2).all(|w| w[0] < w[1]), "monotone on [{a}, {b}]");
        }
        // The median of the normal cut to [0, inf) is Φ⁻¹(0.75).
        assert!((cut_normal(0.5, 0.0, f64::INFINITY) - 0.6744897501960817).abs() < 1e-12);
        // Far in a tail, where its probability underflows: inside the bounds, monotone, and
        // close to the exact inverse where that still works (a = 30: 1.5e-3 of the distance from a).
        for (a, b) in [(100.0, 110.0), (-110.0, -100.0), (40.0, f64::INFINITY)] {
            let xs: Vec<f64> = (1..100).map(|i| cut_normal(i as f64 / 100.0, a, b)).collect();
            assert!(xs.iter().all(|x| x.is_finite() && *x >= a && *x <= b), "[{a}, {b}]: {xs:?}");
            assert!(xs.windows(2).all(|w| w[0] <= w[1]), "[{a}, {b}]");
        }
        let w = 0.5;
        let exact = cut_normal(0.5, 30.0, 30.0 + w);
        let tail = 30.0 - (0.5 * (-(30.0 * w)).exp_m1()).ln_1p() / 30.0;
        assert!((exact - tail).abs() < 3e-3 * (exact - 30.0), "{exact} {tail}");
    }

    #[test]
    fn misfits_name_the_range() {
        let r = Range { min: 0.0, max: 10.0, min_inclusive: true, max_inclusive: true };
        assert!(
            Dist::Uniform { centre: Centre::Point, lo: -1.0, hi: 1.0 }.misfit(0.5, &r).unwrap().contains("[0, 10]")
        );
        assert!(Dist::Uniform { centre: Centre::Point, lo: -1.0, hi: 1.0 }.misfit(5.0, &r).is_none());
        assert!(Dist::Normal { mean: Centre::Point, sd: 1.0 }.misfit(1.0, &r).is_some());
        assert!(Dist::Normal { mean: Centre::Point, sd: 1.0 }.misfit(5.0, &r).is_none());
        let err = parse(&serde_json::json!({"normal": {"sd": 0}})).unwrap_err();
        assert_eq!(err, ".normal.sd: must be > 0, got 0");
        let err = parse(&serde_json::json!({"uniform": [2, 1]})).unwrap_err();
        assert!(err.contains("lo < hi"), "{err}");
    }
}
