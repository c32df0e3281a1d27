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
                    // The law written out here (not through `Lip::force`).
                    let (delta, rate) = (-rw.gap, -rw.gap_dot);
                    let want = match law {
                        ContactLaw::HuntCrossley => {
                            lip.k * delta.abs().powf(lip.n) * delta.signum() * (1.0 + lip.damping * rate)
                        }
                        _ => lip.k * delta + 2.0 * lip.damping * (lip.k / w_nn).sqrt() * rate,
                    };
                    assert!((e.n - want).abs() <= 1e-13 * want.abs(), "{law:?}: N {} vs {want}", e.n);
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

    /// With the holder at rest and the blade's dampers off, along a solution on the lip the
    /// energy T + V + V_c (V_c the lip's spring's) changes by the work of friction f v̇3 less the
    /// lip's dissipation (c δ̇² with Kelvin-Voigt's c = 2 ζ √(k/w_NN), k d δ^n δ̇² for
    /// Hunt-Crossley): integrated with DOP853 in fixed steps, the balance holds to 1e-9 of the
    /// kinetic and the lip's energy in slip and in stick, on both laws (through a shoulder
    /// contact, whose branch each evaluation takes where the blade is), while friction and the
    /// lip's damping do work; half Kelvin-Voigt's dissipation breaks it.
    #[test]
    fn on_the_lip_energy_changes_by_the_work_of_friction_and_damping() {
        use crate::integrate::dop853::DOP853;
        use crate::model::flight::tests::{kinetic, potential};
        for (law, k, theta0) in [
            (ContactLaw::KelvinVoigt, 2e5, 12.0),
            (ContactLaw::HuntCrossley, 3e8, 12.0),
            (ContactLaw::KelvinVoigt, 3e6, 6.0),
            (ContactLaw::HuntCrossley, 1e9, 16.0),
        ] {
            let mut p = Params::table1();
            (p.theta0_deg, p.contact, p.contact_stiffness, p.contact_damping_ratio) = (theta0, law, k, 0.3);
            (p.amplitude, p.c0, p.c1, p.c2) = (0.0, 0.0, 0.0, 0.0);
            // Friction low enough that neither slide jams the lip or pulls the tip out of it.
            (p.mu_a, p.mu_e) = (0.1, 0.1);
            let m = Model::new(&p);
            let lip = m.lip.unwrap();
            // From the static equilibrium on the lip, set moving: the tip pressed in, the lip turning.
            let mut z0 = crate::model::equilibrium::press_lip(&p).unwrap().z;
            (z0[1], z0[3], z0[5]) = (z0[1] - 2.0, z0[3] - 2.0, z0[5] + 0.1);
            let contact = Contact::of(z0[0] + m.attack_angle(0.0), m.theta_c);
            let rw0 = m.flight_rows(contact, m.holder(0.0), &z0);
            let dir = if rw0.v3d > 0.0 { 1 } else { -1 };
            let slip = Tip::Slip { dir };
            for (tip, half) in [(slip, false), (Tip::Stick { alpha: rw0.v3 }, false), (slip, true)] {
                // The shoulder's branch where the blade is (the run switches it at an event).
                let mode_at = |z: &[f64; 6]| Mode { tip, contact: Contact::of(z[0] + m.attack_angle(0.0), m.theta_c) };
                // [z, the work of friction so far, the lip's dissipation so far].
                let f = |t: f64, y: &[f64; 8]| -> Result<[f64; 8], SolveError> {
                    let z = [y[0], y[1], y[2], y[3], y[4], y[5]];
                    let e = m.lip_eval(mode_at(&z), t, &z)?;
                    let rw = m.flight_rows(contact, m.holder(t), &z);
                    let loss = lip.dissipation(-rw.gap, -rw.gap_dot, e.w_nn) * if half { 0.5 } else { 1.0 };
                    let mut d = [0.0; 8];
                    d[..6].copy_from_slice(&e.zdot);
                    (d[6], d[7]) = (e.f * rw.v3d, loss);
                    Ok(d)
                };
                let energy = |y: &[f64; 8]| {
                    let z = [y[0], y[1], y[2], y[3], y[4], y[5]];
                    kinetic(&m, &z) + potential(&m, &z) + lip.potential(-m.flight_rows(contact, m.holder(0.0), &z).gap)
                };
                let mut y = [z0[0], z0[1], z0[2], z0[3], z0[4], z0[5], 0.0, 0.0];
                let (e0, h) = (energy(&y), 2e-7);
                // What friction and damping can take: the kinetic energy and the lip's spring's.
                let free = kinetic(&m, &z0) + lip.potential(-rw0.gap);
                // Until the lip lets go (N continues below zero smoothly; V_c does not).
                let (mut worst, mut steps) = (0.0f64, 0);
                while steps < 1000 {
                    let t = steps as f64 * h;
                    let k1 = f(t, &y).unwrap();
                    let next = DOP853.step(&mut |t, y: &[f64; 8]| f(t, y), t, &y, &k1, h).unwrap().y1;
                    let z = [next[0], next[1], next[2], next[3], next[4], next[5]];
                    if m.lip_eval(mode_at(&z), t + h, &z).unwrap().n <= 0.0 {
                        break;
                    }
                    (y, steps) = (next, steps + 1);
                    worst = worst.max((energy(&y) - e0 - y[6] + y[7]).abs());
                }
                assert!(steps > 100, "{law:?} {tip:?}: the tip left the lip after {steps} steps");
                assert!(y[7] > 1e-5 * free, "{law:?} {tip:?}: the lip's damping took only {:e} of {free:e}", y[7]);
                if !tip.is_stick() {
                    assert!(y[6].abs() > 1e-5 * free, "{law:?}: friction worked only {:e} of {free:e}", y[6]);
                }
                if half {
                    assert!(
                        worst > 0.4 * y[7],
                        "{law:?}: half the dissipation balances too: {worst:e}, dissipated {:e}",
                        y[7]
                    );
                } else {
                    assert!(worst < 1e-9 * free, "{law:?} {tip:?}: the balance is off by {worst:e} of {free:e}");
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
