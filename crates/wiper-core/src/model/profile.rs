//! A tabulated shape of the attack angle along the stroke: Δθ0(s) at points s = y/(2a) in
//! [0, 1], joined by a natural cubic spline (C², so θ̈0 is continuous, as the equations of
//! motion need; MODEL.md, "An attack angle along the stroke"). It is added to the linear
//! profile θ0 + swing s.

use crate::error::ParamError;
use crate::numeric::real::Real;

/// The points (s, Δθ0 in degrees) and the spline's second derivatives at them (deg).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Profile {
    points: Vec<(f64, f64)>,
    m: Vec<f64>,
}

impl Profile {
    /// No shape: Δθ0 = 0.
    pub fn none() -> Profile {
        Profile::default()
    }

    /// The natural cubic spline through `points` (s strictly increasing, from 0 to 1, at least
    /// two of them; Δθ0 finite, in degrees). A table that is zero everywhere is no shape at all
    /// ([`Profile::none`]): the same runs, the same run ids.
    pub fn new(points: &[(f64, f64)]) -> Result<Profile, ParamError> {
        let bad = |why: String| ParamError::Profile { why };
        if points.len() < 2 {
            return Err(bad(format!("needs at least 2 points, got {}", points.len())));
        }
        for (i, &(s, d)) in points.iter().enumerate() {
            if !(s.is_finite() && d.is_finite()) {
                return Err(bad(format!("point {i} = [{s}, {d}] is not finite")));
            }
            if !(-60.0..=60.0).contains(&d) {
                return Err(bad(format!("point {i}: Δθ0 = {d} deg is outside [-60, 60]")));
            }
        }
        if let Some(i) = (1..points.len()).find(|&i| points[i].0 <= points[i - 1].0) {
            return Err(bad(format!(
                "s must increase strictly: point {i} has s = {} after {}",
                points[i].0,
                points[i - 1].0
            )));
        }
        let (first, last) = (points[0].0, points[points.len() - 1].0);
        if first != 0.0 || last != 1.0 {
            return Err(bad(format!("s must run from 0 to 1 (y/(2a) over the stroke), got {first} to {last}")));
        }
        if points[0].1 != 0.0 {
            return Err(bad(format!(
                "the first point must be [0, 0] (theta0_deg is the angle at the start of the stroke), got [0, {}]",
                points[0].1
            )));
        }
        if points.iter().all(|p| p.1 == 0.0) {
            return Ok(Profile::none());
        }
        Ok(Profile { points: points.to_vec(), m: natural_second_derivatives(points) })
    }

    /// Whether there is no table (a constant attack angle).
    pub fn is_none(&self) -> bool {
        self.points.is_empty()
    }

    /// The table, `(s = y/(2a), Δθ0 in degrees)`.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    /// Δθ0 and its first two derivatives in s at `s` (degrees), for `s` of any scalar type (a
    /// dual number carries ds/dt through). Outside [0, 1] the end cubics go on.
    pub fn eval<T: Real>(&self, s: T) -> [T; 3] {
        if self.points.is_empty() {
            return [T::c(0.0); 3];
        }
        let p = &self.points;
        let n = p.len();
        let i = p[1..n - 1].partition_point(|q| q.0 <= s.re());
        let (s0, s1) = (p[i].0, p[i + 1].0);
        let (y0, y1, m0, m1) = (p[i].1, p[i + 1].1, self.m[i], self.m[i + 1]);
        let h = s1 - s0;
        let (a, b) = (T::c(s1) - s, s - T::c(s0));
        let c = |v: f64| T::c(v);
        let value = c(m0 / (6.0 * h)) * a * a * a
            + c(m1 / (6.0 * h)) * b * b * b
            + c(y0 / h - m0 * h / 6.0) * a
            + c(y1 / h - m1 * h / 6.0) * b;
        let slope = c(-m0 / (2.0 * h)) * a * a + c(m1 / (2.0 * h)) * b * b + c((y1 - y0) / h - (m1 - m0) * h / 6.0);
        let curve = c(m0 / h) * a + c(m1 / h) * b;
        [value, slope, curve]
    }
}

/// Second derivatives of the natural cubic spline through `p` (zero at both ends), by the
/// tridiagonal (Thomas) solve of the C² conditions at the interior points.
fn natural_second_derivatives(p: &[(f64, f64)]) -> Vec<f64> {
    let n = p.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let h: Vec<f64> = (0..n - 1).map(|i| p[i + 1].0 - p[i].0).collect();
    let (mut diag, mut rhs) = (vec![0.0; n], vec![0.0; n]);
    for i in 1..n - 1 {
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        rhs[i] = 6.0 * ((p[i + 1].1 - p[i].1) / h[i] - (p[i].1 - p[i - 1].1) / h[i - 1]);
    }
    for i in 2..n - 1 {
        let w = h[i - 1] / diag[i - 1];
        diag[i] -= w * h[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    for i in (1..n - 1).rev() {
        m[i] = (rhs[i] - h[i] * m[i + 1]) / diag[i];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_of_zeros_is_no_shape() {
        assert!(Profile::new(&[(0.0, 0.0), (0.5, 0.0), (1.0, -0.0)]).unwrap().is_none());
        assert!(!Profile::new(&[(0.0, 0.0), (0.5, 1e-300), (1.0, 0.0)]).unwrap().is_none());
    }

    fn spline() -> Profile {
        Profile::new(&[(0.0, 0.0), (0.3, 2.0), (0.5, -1.0), (0.8, 4.0), (1.0, 1.0)]).unwrap()
    }

    #[test]
    fn the_spline_interpolates_its_points_and_is_c2_with_natural_ends() {
        let p = spline();
        for &(s, d) in p.points() {
            assert!((p.eval(s)[0] - d).abs() < 1e-13, "{s}");
        }
        let e = 1e-9;
        for &(s, _) in &p.points()[1..p.points().len() - 1] {
            let (l, r) = (p.eval(s - e), p.eval(s + e));
            for k in 0..3 {
                assert!((l[k] - r[k]).abs() < 1e-6 * (1.0 + l[k].abs()), "s = {s}, derivative {k}: {l:?} vs {r:?}");
            }
        }
        assert!(p.eval(0.0)[2].abs() < 1e-12 && p.eval(1.0)[2].abs() < 1e-12);
        // The derivatives are those of the values (central differences).
        for s in [0.1, 0.37, 0.55, 0.93] {
            let h = 1e-5;
            let [v0, d0, c0] = p.eval(s);
            let (vm, vp) = (p.eval(s - h), p.eval(s + h));
            assert!(((vp[0] - vm[0]) / (2.0 * h) - d0).abs() < 1e-6, "{s}");
            assert!(((vp[0] - 2.0 * v0 + vm[0]) / (h * h) - c0).abs() < 1e-3, "{s}");
        }
    }

    #[test]
    fn a_straight_table_is_a_straight_line() {
        let p = Profile::new(&[(0.0, 0.0), (0.25, 1.0), (1.0, 4.0)]).unwrap();
        for s in [0.0, 0.1, 0.6, 1.0] {
            let [v, d, c] = p.eval(s);
            assert!((v - 4.0 * s).abs() < 1e-13 && (d - 4.0).abs() < 1e-12 && c.abs() < 1e-12, "{s}");
        }
    }

    #[test]
    fn bad_tables_are_refused_with_the_reason() {
        for (pts, needle) in [
            (vec![(0.0, 0.0)], "at least 2"),
            (vec![(0.0, 0.0), (0.5, 2.0), (0.5, 3.0), (1.0, 0.0)], "increase strictly"),
            (vec![(0.1, 0.0), (1.0, 2.0)], "from 0 to 1"),
            (vec![(0.0, 0.0), (1.0, f64::NAN)], "not finite"),
            (vec![(0.0, 0.0), (1.0, 70.0)], "[-60, 60]"),
            (vec![(0.0, 1.0), (1.0, 2.0)], "first point must be [0, 0]"),
        ] {
            let e = Profile::new(&pts).unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains("profile"), "{pts:?}: {e}");
        }
    }
}
