//! The blade on a compliant lip (MODEL.md, "A compliant lip"): the flight equations
//! M q̈ = R + G N + T f (`model::flight`) with N the lip's law at the penetration δ = −gap and its
//! rate (`model::lip`), and friction by the paper's rules acting on that N: in slip f = −μ_d N
//! (Eqs. 8, 11), in stick the tip held along the glass by the Baumgarte row of Eq. 47, f its
//! reaction (the closed form of `scripts/derive_model.py`, "compliant lip"). Off the glass it is
//! free flight. The state is the flight state z = [θ, θ̇, φ, φ̇, r, ṙ] throughout.

use crate::error::SolveError;
use crate::model::blade::Model;
use crate::model::flight::FlightEval;
use crate::model::friction::mu_dynamic;
use crate::model::mode::{Mode, Tip};
use crate::numeric::linalg::solve3;
use crate::numeric::real::Real;

impl Model {
    /// The right-hand side on a compliant lip in `mode` at (t, z), with the forces, the gap and
    /// the tip's kinematics; free flight where the tip is off the glass.
    #[inline(always)]
    pub fn lip_eval<T: Real>(&self, mode: Mode, t: T, z: &[T; 6]) -> Result<FlightEval<T>, SolveError> {
        let lip = self.lip.ok_or(SolveError::Singular { t: t.re(), mode, what: "lip (a rigid contact)" })?;
        if mode.tip.is_flight() {
            return self.flight_eval(mode, t, z);
        }
        let rw = self.flight_rows(mode.contact, self.holder(t), z);
        let singular = SolveError::Singular { t: t.re(), mode, what: "lip" };
        let dot = |a: &[T; 3], b: &[T; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        // The tip's inverse effective mass normal to the glass, w_NN = G M⁻¹ Gᵀ (the damper's).
        let w_nn = dot(&rw.g, &solve3(rw.m, rw.g).ok_or(singular.clone())?);
        let (delta, delta_dot) = (-rw.gap, -rw.gap_dot);
        let n = lip.force(delta, delta_dot, w_nn);
        let (acc, f) = match mode.tip {
            Tip::Slip { dir } => {
                let f = -mu_dynamic(&self.p, dir, rw.v3d) * n;
                let rhs: [T; 3] = std::array::from_fn(|i| rw.rhs[i] + rw.g[i] * n + rw.tng[i] * f);
                (solve3(rw.m, rhs).ok_or(singular)?, f)
            }
            Tip::Stick { alpha } => {
                // Φ̈ + β1 Φ̇ + β2 Φ = 0 (Eq. 47) on Φ = v3 − α: T q̈ = b.
                let phi = rw.v3 - T::c(alpha);
                let b = -rw.v3_acc_rest - T::c(self.beta1_si) * rw.v3d - T::c(self.beta2_si) * phi;
                let pushed: [T; 3] = std::array::from_fn(|i| rw.rhs[i] + rw.g[i] * n);
                let u = solve3(rw.m, pushed).ok_or(singular.clone())?;
                let w = solve3(rw.m, rw.tng).ok_or(singular)?;
                let f = (b - dot(&rw.tng, &u)) / dot(&rw.tng, &w);
                (std::array::from_fn(|i| u[i] + w[i] * f), f)
            }
            Tip::Flight => unreachable!("returned above"),
        };
        if !(acc.iter().all(|a| a.re().is_finite()) && n.re().is_finite() && f.re().is_finite()) {
            return Err(SolveError::NonFinite { t: t.re(), mode });
        }
        let zdot = [z[1], acc[0], z[3], acc[1], z[5], acc[2]];
        let release = lip.release(delta, delta_dot, w_nn);
        Ok(FlightEval { n, f, release, w_nn, ..Model::flight_kinematics(&rw, zdot) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::lip::ContactLaw;
    use crate::model::mode::Contact;
    use crate::model::params::Params;

    fn lip_model(law: ContactLaw, theta0: f64, swing: f64) -> Model {
        let mut p = Params::table1();
        (p.theta0_deg, p.theta0_swing_deg, p.contact) = (theta0, swing, law);
        if law == ContactLaw::HuntCrossley {
            p.contact_stiffness = 6e6;
        }
        Model::new(&p)
    }

    fn uniform(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// On random states pressed into the lip: the solution balances M q̈ = R + G N + T f with N
    /// the law's at the penetration; in slip f = −μ_d N; in stick the tip's acceleration along
    /// the glass is the Baumgarte row's; and N is the law at δ = −gap.
    #[test]
    fn the_lip_equations_balance_with_the_law_and_the_friction_rules() {
        let mut seed = 0x9e3779b97f4a7c15u64;
        for law in [ContactLaw::KelvinVoigt, ContactLaw::HuntCrossley] {
            for (theta0, swing) in [(10.0, 0.0), (-5.0, 0.0), (8.0, 12.0)] {
                let m = lip_model(law, theta0, swing);
                let lip = m.lip.unwrap();
                for k in 0..200 {
                    let u = &mut seed;
                    let x = [0.6 * uniform(u), 30.0 * uniform(u), 0.6 * uniform(u), 30.0 * uniform(u)];
                    let t = 0.011 * k as f64;
                    let mut z = m.lift(t, &x);
                    // Pressed in by up to 3 reference depths, moving in or out.
                    z[4] += (1.5 + 1.5 * uniform(u)) * lip.depth_ref / m.c0;
                    z[5] += 0.05 * uniform(u);
                    let contact = Contact::of(x[0] + m.attack_angle(t), m.theta_c);
                    let rw = m.flight_rows(contact, m.holder(t), &z);
                    let tip = if k % 2 == 0 {
                        Tip::Slip { dir: if k % 4 == 0 { 1 } else { -1 } }
                    } else {
                        Tip::Stick { alpha: rw.v3 - 1e-7 }
                    };
                    let mode = Mode { tip, contact };
                    let e = m.lip_eval(mode, t, &z).unwrap();
                    let u_g = solve3(rw.m, rw.g).unwrap();
                    let w_nn: f64 = (0..3).map(|i| rw.g[i] * u_g[i]).sum();
                    assert!((e.n - lip.force(-rw.gap, -rw.gap_dot, w_nn)).abs() <= 1e-15 * e.n.abs());
                    assert_eq!((e.w_nn, e.release > 0.0), (w_nn, e.n > 0.0));
                    let acc = [e.zdot[1], e.zdot[3], e.zdot[5]];
                    let scale = rw.rhs.iter().chain(&[e.n, e.f]).fold(1e-9f64, |a, v| a.max(v.abs()));
                    for i in 0..3 {
                        let lhs: f64 = (0..3).map(|j| rw.m[i][j] * acc[j]).sum();
                        let res = lhs - rw.rhs[i] - rw.g[i] * e.n - rw.tng[i] * e.f;
                        assert!(res.abs() < 1e-9 * scale, "{law:?} row {i}: {res:e} of {scale:e}");
                    }
                    match tip {
                        Tip::Slip { dir } => assert_eq!(e.f, -mu_dynamic(&m.p, dir, rw.v3d) * e.n),
                        Tip::Stick { alpha } => {
                            let want = -m.beta1_si * rw.v3d - m.beta2_si * (rw.v3 - alpha);
                            assert!(
                                (e.v3dd - want).abs() < 1e-9 * (1.0 + rw.v3_acc_rest.abs()),
                                "{} vs {want}",
                                e.v3dd
                            );
                        }
                        Tip::Flight => unreachable!(),
                    }
                }
            }
        }
    }

    /// In flight the lip's equations are free flight's, bit for bit, and a rigid model has none.
    #[test]
    fn off_the_glass_the_lip_is_free_flight() {
        let m = lip_model(ContactLaw::KelvinVoigt, 10.0, 0.0);
        let z = m.lift(0.3, &[-0.2, 1.0, -0.1, 2.0]);
        let mode = Mode { tip: Tip::Flight, contact: Contact::Free };
        let (a, b) = (m.lip_eval(mode, 0.3, &z).unwrap(), m.flight_eval(mode, 0.3, &z).unwrap());
        assert_eq!((a.zdot, a.n, a.f), (b.zdot, 0.0, 0.0));
        assert!(lip_model(ContactLaw::Rigid, 10.0, 0.0).lip_eval(mode, 0.3, &z).is_err());
    }
}
