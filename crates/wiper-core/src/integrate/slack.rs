//! The slack-variable method of Section 4.1 (Eqs. 52-55; Hénon 1982): with s = R(t, x) as the
//! independent variable, dt/ds = 1/Ṙ and dx/ds = ẋ/Ṙ, so one Runge-Kutta step of size Δs = −R
//! lands on the event surface R = 0. Repeating it from the landed point drives R to round-off.

use super::dp5::DP5;

/// Result of landing on a surface.
#[derive(Clone, Copy, Debug)]
pub struct Landing<const N: usize> {
    pub t: f64,
    pub x: [f64; N],
    /// R at the landed point.
    pub r: f64,
    /// Number of slack steps taken.
    pub iterations: u32,
}

/// Lands on R = 0 from `(t, x)`. `flow(t, x)` returns `(ẋ, R, Ṙ)` (Ṙ along the flow).
/// Stops when |R| ≤ `tol` or when a step no longer reduces |R|; `None` if Ṙ vanishes or the
/// first step fails, in which case the caller keeps its dense-output estimate. `M` is the size
/// of the augmented state (t, x), N + 1.
pub fn land<const N: usize, const M: usize, E>(
    flow: &impl Fn(f64, &[f64; N]) -> Result<([f64; N], f64, f64), E>,
    t: f64,
    x: &[f64; N],
    tol: f64,
    max_iter: u32,
) -> Result<Option<Landing<N>>, E> {
    const { assert!(M == N + 1, "the augmented state is (t, x)") };
    let (_, r0, _) = flow(t, x)?;
    let mut best = Landing { t, x: *x, r: r0, iterations: 0 };
    let split = |z: &[f64; M]| -> (f64, [f64; N]) { (z[0], std::array::from_fn(|i| z[i + 1])) };
    let join = |t: f64, x: &[f64; N]| -> [f64; M] { std::array::from_fn(|i| if i == 0 { t } else { x[i - 1] }) };
    // Augmented state z = (t, x) with s as independent variable, Eq. 55.
    let mut rhs = |_s: f64, z: &[f64; M]| -> Result<[f64; M], E> {
        let (t, x) = split(z);
        let (xd, _, rd) = flow(t, &x)?;
        let inv = 1.0 / rd;
        Ok(std::array::from_fn(|i| if i == 0 { inv } else { xd[i - 1] * inv }))
    };
    for it in 1..=max_iter {
        if best.r.abs() <= tol {
            break;
        }
        let z0 = join(best.t, &best.x);
        let k1 = rhs(best.r, &z0)?;
        if !k1.iter().all(|v| v.is_finite()) {
            return Ok(if it == 1 { None } else { Some(best) });
        }
        let st = DP5.step(&mut rhs, best.r, &z0, &k1, -best.r)?;
        let z = st.y1;
        if !z.iter().all(|v| v.is_finite()) {
            break;
        }
        let (tn, xn) = split(&z);
        let (_, rn, _) = flow(tn, &xn)?;
        if rn.abs() >= best.r.abs() {
            break;
        }
        best = Landing { t: tn, x: xn, r: rn, iterations: it };
    }
    Ok(Some(best))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lands_on_the_zero_of_cos_to_round_off() {
        // x = (cos t, -sin t, 0, 0); R = x0 = cos t vanishes at t = π/2.
        let flow = |t: f64, x: &[f64; 4]| -> Result<_, ()> { Ok(([x[1], -x[0], 0.0, 0.0], x[0], x[1] + 0.0 * t)) };
        // Started near the root, as the solver does (from the dense-output estimate), the landing
        // is exact to round-off; from far away it is as accurate as one step of that size.
        for (t0, t_tol) in [(1.5706, 1e-15), (1.55, 1e-13), (1.3, 1e-6)] {
            let l = land::<4, 5, _>(&flow, t0, &[t0.cos(), -t0.sin(), 0.0, 0.0], 1e-16, 4).unwrap().unwrap();
            let dt = (l.t - std::f64::consts::FRAC_PI_2).abs();
            assert!(dt < t_tol, "from {t0}: t error {dt:e}");
            assert!(l.r.abs() < 1e-16, "from {t0}: R = {:e}", l.r);
        }
    }
}
