//! Crossing detection inside one step: a guard's cubic Hermite interpolant from its values and
//! exact time derivatives at both ends, its interior extrema, and the first upward sign change
//! among the samples, so that a guard crossing zero and back within a step is not missed.

/// The first `(s_lo, g_lo, s_hi, g_hi)` with g_lo < 0 ≤ g_hi among consecutive-in-time samples.
pub fn first_crossing(pts: &[(f64, f64, bool)]) -> Option<(f64, f64, f64, f64)> {
    let mut lo = None;
    for &(s, v, _) in pts {
        if v < 0.0 {
            lo = Some((s, v));
        } else if let Some((sl, vl)) = lo {
            return Some((sl, vl, s, v));
        }
    }
    None
}

/// Cubic Hermite interpolant on [0, 1] with values g0, g1 and (scaled) slopes d0, d1.
pub fn hermite(g0: f64, d0: f64, g1: f64, d1: f64, s: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * g0 + (s3 - 2.0 * s2 + s) * d0 + (-2.0 * s3 + 3.0 * s2) * g1 + (s3 - s2) * d1
}

/// The stationary points of [`hermite`] inside (0, 1), in increasing order, and their count.
pub fn hermite_extrema(g0: f64, d0: f64, g1: f64, d1: f64) -> ([f64; 2], usize) {
    // p'(s) = 3a s² + 2b s + c with p = a s³ + b s² + c s + g0.
    let a = 2.0 * g0 + d0 - 2.0 * g1 + d1;
    let b = -3.0 * g0 - 2.0 * d0 + 3.0 * g1 - d1;
    let c = d0;
    let (qa, qb, qc) = (3.0 * a, 2.0 * b, c);
    let scale = qa.abs().max(qb.abs()).max(qc.abs());
    let cand = if scale == 0.0 {
        [f64::NAN; 2]
    } else if qa.abs() <= 1e-12 * scale {
        [if qb != 0.0 { -qc / qb } else { f64::NAN }, f64::NAN]
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        let q = -0.5 * (qb + qb.signum() * disc.sqrt());
        if disc < 0.0 || q == 0.0 { [f64::NAN; 2] } else { [q / qa, qc / q] }
    };
    let mut out = [0.0; 2];
    let mut n = 0;
    for s in cand {
        if s > 0.0 && s < 1.0 {
            out[n] = s;
            n += 1;
        }
    }
    if n == 2 && out[0] > out[1] {
        out.swap(0, 1);
    }
    (out, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_interpolates_and_finds_the_hidden_double_crossing() {
        // g(s) = (s - 0.3)(s - 0.6) − small: negative at both ends? No: positive at ends, so use −g.
        let g = |s: f64| -((s - 0.3) * (s - 0.6)) + 0.0;
        let dg = |s: f64| -(2.0 * s - 0.9);
        let (g0, d0, g1, d1) = (g(0.0), dg(0.0), g(1.0), dg(1.0));
        assert!(g0 < 0.0 && g1 < 0.0);
        for s in [0.1, 0.45, 0.9] {
            assert!((hermite(g0, d0, g1, d1, s) - g(s)).abs() < 1e-14);
        }
        let (ext, n) = hermite_extrema(g0, d0, g1, d1);
        assert_eq!(n, 1);
        assert!((ext[0] - 0.45).abs() < 1e-14 && hermite(g0, d0, g1, d1, ext[0]) > 0.0);
    }
}
