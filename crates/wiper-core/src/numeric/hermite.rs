//! The cubic Hermite interpolant of a function's values and rates at the ends of a step, on
//! [0, 1]: its value, stationary points, lowest interior value and bounds. Detection samples
//! the guards on it, the observers find the lowest normal force and margin on it.

/// Cubic Hermite interpolant on [0, 1] with values g0, g1 and (scaled) slopes d0, d1.
pub fn hermite(g0: f64, d0: f64, g1: f64, d1: f64, s: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * g0 + (s3 - 2.0 * s2 + s) * d0 + (-2.0 * s3 + 3.0 * s2) * g1 + (s3 - s2) * d1
}

/// The smallest value of a function at its stationary points inside a segment of length `h`,
/// on the cubic Hermite interpolant of its values and rates at the ends, `(value, rate)`;
/// infinite if it has none there (or h ≤ 0).
pub fn interior_min(h: f64, start: (f64, f64), end: (f64, f64)) -> f64 {
    interior_min_at(h, start, end).map_or(f64::INFINITY, |(_, v)| v)
}

/// [`interior_min`] with where it is: `(s, value)`, s in (0, 1) the fraction of the segment;
/// `None` if the cubic has no stationary point inside (or h ≤ 0).
pub fn interior_min_at(h: f64, (g0, r0): (f64, f64), (g1, r1): (f64, f64)) -> Option<(f64, f64)> {
    if h.is_nan() || h <= 0.0 {
        return None;
    }
    let (d0, d1) = (r0 * h, r1 * h);
    let (ext, k) = hermite_extrema(g0, d0, g1, d1);
    ext[..k].iter().map(|&s| (s, hermite(g0, d0, g1, d1, s))).min_by(|a, b| a.1.total_cmp(&b.1))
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

/// Bounds `(lower, upper)` of [`hermite`] on the whole of [0, 1]: min(g0, g1) − 4/27 (|d0| +
/// |d1|) and max(g0, g1) + 4/27 (|d0| + |d1|) (its basis functions for the values are
/// nonnegative and sum to 1, those for the slopes are at most 4/27 in magnitude), widened by a
/// margin for the rounding of the cubic's evaluation. NaN if any input is.
pub fn hermite_bounds(g0: f64, d0: f64, g1: f64, d1: f64) -> (f64, f64) {
    let slopes = (4.0 / 27.0) * (d0.abs() + d1.abs());
    let margin = 1e-12 * (g0.abs() + g1.abs() + d0.abs() + d1.abs());
    (g0.min(g1) - slopes - margin, g0.max(g1) + slopes + margin)
}
