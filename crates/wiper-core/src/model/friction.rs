//! Friction law: dynamic friction coefficient (Eqs. 8-11) and the static bound (Eqs. 9, 12-13).

use crate::model::params::Params;
use crate::numeric::real::Real;

/// μ_d = sign(v̇3) (A exp(−B|v̇3|) + E) of Eq. 8, written for slip in direction `dir` (±1) as
/// `dir (A exp(−B dir v̇3) + E)`, smooth on the whole slip branch (|v̇3| = dir v̇3 there).
#[inline]
pub fn mu_dynamic<T: Real>(p: &Params, dir: i8, v3d: T) -> T {
    let d = f64::from(dir);
    T::c(d) * (T::c(p.mu_a) * (-(T::c(p.mu_b * d) * v3d)).exp() + T::c(p.mu_e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dynamic_friction_starts_at_the_static_maximum_and_decays() {
        let p = Params::table1();
        let m0: f64 = mu_dynamic(&p, 1, 0.0);
        assert!((m0 - p.mu_max()).abs() < 1e-15);
        let m: f64 = mu_dynamic(&p, -1, -0.1);
        assert!((m + (0.4 * (-0.5f64).exp() + 0.2)).abs() < 1e-15);
        let fast: f64 = mu_dynamic(&p, 1, 10.0);
        assert!((fast - p.mu_e).abs() < 1e-9);
    }
}
