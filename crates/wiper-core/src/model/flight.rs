//! Free flight (beyond the paper; MODEL.md, "After the lift-off"): the tip off the glass, so the
//! constraint x_tip = C (A15) is released and the head's position r along its axis (from the
//! holder, the spring's length) is a third coordinate. The same free-body diagram (A1-A9, the
//! holder force F0 eliminated by projecting A1, A2 on the head's axis) then gives, in the
//! coordinates q = (θ, φ, r),
//!
//!   M(q) q̈ = R(q, q̇, t) + Gᵀ N + Tᵀ f,
//!
//! with the mass matrix M of the head and both links, G = ∂gap/∂q and T = ∂v3/∂q the normal
//! and tangential rows of the tip (N and f vanish in flight; they are kept to show that the
//! contact equations, Eqs. 2-4, are these with gap ≡ 0: `scripts/derive_model.py`, "free
//! flight", and the tests below). State `z = [θ, θ̇, φ, φ̇, r, ṙ]` (rad, rad/s, m, m/s).

use crate::error::SolveError;
use crate::model::blade::Model;
use crate::model::mode::{Contact, Mode};
use crate::numeric::linalg::solve3;
use crate::numeric::real::Real;

/// The flight state [θ, θ̇, φ, φ̇, r, ṙ].
pub type FlightState = [f64; 6];

/// The flight equations at one state: `m q̈ = rhs + g N + tng f` for q = (θ, φ, r), and the
/// tip's kinematics.
#[derive(Clone, Copy, Debug)]
pub struct FlightRows<T> {
    /// The mass matrix M (symmetric, positive definite).
    pub m: [[T; 3]; 3],
    /// R: springs, dampers, shoulder moment, and the velocity and holder terms (N, N m).
    pub rhs: [T; 3],
    /// G = ∂gap/∂q = (l1 sin θ, l2 sin φ, −cos θ0): the generalized force of a unit N.
    pub g: [T; 3],
    /// T = ∂v3/∂q = (l1 cos θ, l2 cos φ, −sin θ0): the generalized force of a unit f.
    pub tng: [T; 3],
    /// The gap between tip and glass (m) and its rate (m/s).
    pub gap: T,
    pub gap_dot: T,
    /// g̈ = G q̈ + `gap_acc_rest` (m/s²).
    pub gap_acc_rest: T,
    /// The tip's position along the glass v3 (m, Eq. 6's meaning) and its velocity (m/s).
    pub v3: T,
    pub v3d: T,
    /// v̈3 = T q̈ + `v3_acc_rest` (m/s²).
    pub v3_acc_rest: T,
}

/// The right-hand side in flight with the gap and the tip's kinematics.
#[derive(Clone, Copy, Debug, Default)]
pub struct FlightEval<T> {
    /// dz/dt = [θ̇, θ̈, φ̇, φ̈, ṙ, r̈].
    pub zdot: [T; 6],
    /// The normal and friction forces on the tip (N): zero in flight, those of a compliant lip
    /// in contact (`contact::compliant`).
    pub n: T,
    pub f: T,
    /// Ṅ (N/s), where an observation on a lip computed it (zero otherwise).
    pub n_dot: T,
    /// On a lip: its release function (`Lip::release`, N; positive while it pushes) and the
    /// tip's inverse effective mass normal to the glass w_NN = G M⁻¹ Gᵀ (1/kg); zero otherwise.
    pub release: T,
    pub w_nn: T,
    pub gap: T,
    pub gap_dot: T,
    pub gap_acc: T,
    pub v3: T,
    pub v3d: T,
    pub v3dd: T,
}

impl Model {
    /// The flight equations on shoulder branch `contact` with the holder at `[y, ẏ, ÿ]`.
    #[inline]
    pub fn flight_rows<T: Real>(&self, contact: Contact, holder: [T; 3], z: &[T; 6]) -> FlightRows<T> {
        let p = &self.p;
        let k = T::c;
        let [th, thd, ph, phd, r, rd] = *z;
        let (st, ct) = th.sin_cos();
        let (sp, cp) = ph.sin_cos();
        let [q, qd, qdd] = if self.moving { self.attack(holder) } else { [k(p.theta0()), k(0.0), k(0.0)] };
        let (s0, c0) = if self.moving { q.sin_cos() } else { (k(self.s0), k(self.c0)) };
        let [y, yd, ydd] = holder;
        let s_t = st * c0 + ct * s0;
        let c_t = ct * c0 - st * s0;
        let s_p = sp * c0 + cp * s0;
        let c_p = cp * c0 - sp * s0;
        let s_pt = sp * ct - cp * st;
        let c_pt = cp * ct + sp * st;
        let (m2, mt, me) = (p.m2, self.m_tot, self.m_e);
        let (l1, l2, lg2) = (p.l1, p.l2, p.l_g2);
        let i_th = k(p.m1 * p.l_g1 * p.l_g1 + m2 * l1 * l1 + p.i1);
        let i_ph = k(m2 * lg2 * lg2 + p.i2);
        let m_tp = k(m2 * l1 * lg2) * c_pt;
        let m_tr = -k(me) * s_t;
        let m_pr = -k(m2 * lg2) * s_p;
        let m = [[i_th, m_tp, m_tr], [m_tp, i_ph, m_pr], [m_tr, m_pr, k(mt)]];
        // The head's acceleration A0 without its r̈ e part: the holder's H(t) = (C0 − L cos θ0,
        // y), so Ḧ = (L (θ0'' sin θ0 + θ0'² cos θ0), ÿ), and the turning axis e(θ0), e' = de/dθ0:
        // A0 = Ḧ + (2 ṙ θ0' + r θ0'') e' − r θ0'² e, projected on e, n1 = (−sin θ, cos θ) and n2.
        let kh = k(self.l_axis) * (qdd * s0 + qd * qd * c0);
        let pe = k(2.0) * rd * qd + r * qdd;
        let w = r * qd * qd;
        let a0_e = kh * c0 - ydd * s0 - w;
        let a0_n1 = -kh * st + ydd * ct - pe * c_t + w * s_t;
        let a0_n2 = -kh * sp + ydd * cp - pe * c_p + w * s_p;
        let thd2 = thd * thd;
        let phd2 = phd * phd;
        let m_theta = self.m_k1(contact, th, q) - k(p.c1) * (thd + qd) + k(p.k2) * (ph - th) + k(p.c2) * (phd - thd);
        let m_phi = -k(p.k2) * (ph - th) - k(p.c2) * (phd - thd);
        let rhs = [
            m_theta - k(me) * a0_n1 + k(m2 * l1 * lg2) * phd2 * s_pt,
            m_phi - k(m2 * lg2) * a0_n2 - k(m2 * l1 * lg2) * thd2 * s_pt,
            -k(p.k0) * (r - k(p.l0)) - k(p.c0) * rd - k(mt) * a0_e + k(me) * thd2 * c_t + k(m2 * lg2) * phd2 * c_p,
        ];
        // The gap g = (L − r) cos θ0 − l1 cos θ − l2 cos φ, its rate and the rest of g̈.
        let lr = k(self.l_axis) - r;
        let g = [k(l1) * st, k(l2) * sp, -c0];
        let gap = lr * c0 - k(l1) * ct - k(l2) * cp;
        let gap_dot = g[0] * thd + g[1] * phd + g[2] * rd - lr * qd * s0;
        let gap_acc_rest =
            k(l1) * thd2 * ct + k(l2) * phd2 * cp + k(2.0) * rd * qd * s0 - lr * (qdd * s0 + qd * qd * c0);
        let tng = [k(l1) * ct, k(l2) * cp, -s0];
        let v3 = y - r * s0 + k(l1) * st + k(l2) * sp;
        let v3d = yd + tng[0] * thd + tng[1] * phd + tng[2] * rd - r * qd * c0;
        let v3_acc_rest =
            ydd - k(2.0) * rd * qd * c0 - r * (qdd * c0 - qd * qd * s0) - k(l1) * thd2 * st - k(l2) * phd2 * sp;
        FlightRows { m, rhs, g, tng, gap, gap_dot, gap_acc_rest, v3, v3d, v3_acc_rest }
    }

    /// The right-hand side in flight (N = f = 0) at time t, with the gap and tip kinematics.
    pub fn flight_eval<T: Real>(&self, mode: Mode, t: T, z: &[T; 6]) -> Result<FlightEval<T>, SolveError> {
        let rw = self.flight_rows(mode.contact, self.holder(t), z);
        let [thdd, phdd, rdd] = solve3(rw.m, rw.rhs).ok_or(SolveError::Singular { t: t.re(), mode, what: "flight" })?;
        if !(thdd.re().is_finite() && phdd.re().is_finite() && rdd.re().is_finite()) {
            return Err(SolveError::NonFinite { t: t.re(), mode });
        }
        Ok(Self::flight_kinematics(&rw, [z[1], thdd, z[3], phdd, z[5], rdd]))
    }

    /// [`Model::flight_eval`] where the right-hand side `zdot` is known (no solve).
    pub fn flight_eval_with(&self, mode: Mode, t: f64, z: &FlightState, zdot: &FlightState) -> FlightEval<f64> {
        Self::flight_kinematics(&self.flight_rows(mode.contact, self.holder(t), z), *zdot)
    }

    /// The gap's and the tip's rates and accelerations from the rows and the right-hand side.
    pub fn flight_kinematics<T: Real>(rw: &FlightRows<T>, zdot: [T; 6]) -> FlightEval<T> {
        let acc = [zdot[1], zdot[3], zdot[5]];
        let gap_acc = rw.g[0] * acc[0] + rw.g[1] * acc[1] + rw.g[2] * acc[2] + rw.gap_acc_rest;
        let v3dd = rw.tng[0] * acc[0] + rw.tng[1] * acc[1] + rw.tng[2] * acc[2] + rw.v3_acc_rest;
        FlightEval {
            zdot,
            n: T::c(0.0),
            f: T::c(0.0),
            n_dot: T::c(0.0),
            release: T::c(0.0),
            w_nn: T::c(0.0),
            gap: rw.gap,
            gap_dot: rw.gap_dot,
            gap_acc,
            v3: rw.v3,
            v3d: rw.v3d,
            v3dd,
        }
    }

    /// The head's position along its axis r = L − (l1 cos θ + l2 cos φ)/cos θ0 and its rate
    /// with the tip on the glass (gap ≡ 0) at time t: where flight starts from contact.
    pub fn head_on_glass<T: Real>(&self, t: T, x: &[T; 4]) -> (T, T) {
        let k = T::c;
        let p = &self.p;
        let [th, thd, ph, phd] = *x;
        let (st, ct) = th.sin_cos();
        let (sp, cp) = ph.sin_cos();
        let (q, qd) = if self.moving {
            let a = self.attack(self.holder(t));
            (a[0], a[1])
        } else {
            (k(p.theta0()), k(0.0))
        };
        let (s0, c0) = q.sin_cos();
        let s = k(p.l1) * ct + k(p.l2) * cp;
        let s_dot = -(k(p.l1) * thd * st + k(p.l2) * phd * sp);
        (k(self.l_axis) - s / c0, -s_dot / c0 - s * qd * s0 / (c0 * c0))
    }

    /// The flight state at a point of contact (gap and its rate zero).
    pub fn lift(&self, t: f64, x: &[f64; 4]) -> FlightState {
        let (r, rd) = self.head_on_glass(t, x);
        [x[0], x[1], x[2], x[3], r, rd]
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::integrate::dop853::DOP853;
    use crate::model::mode::Tip;
    use crate::model::params::Params;
    use crate::numeric::real::Dual;

    pub(crate) fn model(theta0: f64, swing: f64) -> Model {
        let mut p = Params::table1();
        p.theta0_deg = theta0;
        p.theta0_swing_deg = swing;
        Model::new(&p)
    }

    /// A pseudo-random state near the operating range (angles up to ±40°, rates up to ±50 rad/s).
    pub(crate) fn state(seed: &mut u64) -> [f64; 4] {
        let mut u = || {
            *seed ^= *seed << 13;
            *seed ^= *seed >> 7;
            *seed ^= *seed << 17;
            (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        [0.7 * u(), 50.0 * u(), 0.7 * u(), 50.0 * u()]
    }

    /// With the gap and its derivatives held at zero, the flight equations are the contact ones:
    /// the contact solution (θ̈, φ̈, N, f) in slip and in stick, put into the flight equations
    /// with r, ṙ of the tip on the glass, balances them with the r̈ of the constraint, and the
    /// tip's kinematics are Eqs. 6-7 and 57.
    #[test]
    fn the_contact_equations_are_flight_with_the_gap_held_at_zero() {
        let mut seed = 0x9e3779b97f4a7c15;
        for (theta0, swing) in [(10.0, 0.0), (-7.0, 0.0), (5.0, 15.0), (20.0, -25.0)] {
            let m = model(theta0, swing);
            for k in 0..200 {
                let x = state(&mut seed);
                let t = 0.013 * k as f64;
                let contact = Contact::of(x[0] + m.attack_angle(t), m.theta_c);
                let crate::model::glass::TipKinematics { v3, v3d, .. } = m.rows(contact, t, &x).tip;
                let tip = if k % 2 == 0 { Tip::Slip { dir: 1 } } else { Tip::Stick { alpha: v3 + 1e-6 } };
                let mode = Mode { tip, contact };
                let Ok(e) = m.eval(mode, t, &x) else { continue };
                // r̈ of the constraint: the derivative of ṙ along the contact flow (dual numbers).
                let xd: [Dual; 4] = std::array::from_fn(|i| Dual::new(x[i], e.xdot[i]));
                let (r, rd) = m.head_on_glass(Dual::new(t, 1.0), &xd);
                let z = [x[0], x[1], x[2], x[3], r.v, rd.v];
                let rw = m.flight_rows(contact, m.holder(t), &z);
                assert!(rw.gap.abs() < 1e-17 && rw.gap_dot.abs() < 1e-14, "gap {:e}, rate {:e}", rw.gap, rw.gap_dot);
                assert!((rw.v3 - v3).abs() < 1e-15 && (rw.v3d - v3d).abs() < 1e-13, "v3 {} vs {v3}", rw.v3);
                let acc = [e.xdot[1], e.xdot[3], rd.d];
                let scale = rw.rhs.iter().chain(&[e.n, e.f]).fold(1e-6f64, |a, v| a.max(v.abs()));
                for i in 0..3 {
                    let lhs: f64 = (0..3).map(|j| rw.m[i][j] * acc[j]).sum();
                    let res = lhs - rw.rhs[i] - rw.g[i] * e.n - rw.tng[i] * e.f;
                    assert!(res.abs() < 1e-9 * scale, "row {i} at θ0 = {theta0}, swing {swing}: {res:e} of {scale:e}");
                }
                // And the gap's acceleration vanishes on the contact flow, where the tip's is Eq. 57.
                let g2: f64 = (0..3).map(|j| rw.g[j] * acc[j]).sum::<f64>() + rw.gap_acc_rest;
                assert!(g2.abs() < 1e-9 * (1.0 + e.v3dd.abs()), "g̈ = {g2:e}");
                let v2: f64 = (0..3).map(|j| rw.tng[j] * acc[j]).sum::<f64>() + rw.v3_acc_rest;
                assert!((v2 - e.v3dd).abs() < 1e-9 * (1.0 + e.v3dd.abs()), "v̈3 = {v2:e} vs {:e}", e.v3dd);
            }
        }
    }

    /// Potential energy of the springs (J): head spring, shoulder (Eq. 1 integrated, continuous
    /// at ±θ_c), and lip.
    pub(crate) fn potential(m: &Model, z: &FlightState) -> f64 {
        let p = &m.p;
        let rel = z[0] + p.theta0();
        let tc = m.theta_c;
        let shoulder = match Contact::of(rel, tc) {
            Contact::Free => 0.5 * p.k11 * rel * rel,
            c => {
                let s = if c == Contact::Plus { 1.0 } else { -1.0 };
                0.5 * p.k12 * rel * rel - s * (p.k12 - p.k11) * tc * rel + 0.5 * (p.k12 - p.k11) * tc * tc
            }
        };
        0.5 * p.k0 * (z[4] - p.l0).powi(2) + shoulder + 0.5 * p.k2 * (z[2] - z[0]).powi(2)
    }

    pub(crate) fn kinetic(m: &Model, z: &FlightState) -> f64 {
        let rw = m.flight_rows(Contact::Free, [0.0; 3], z);
        let v = [z[1], z[3], z[5]];
        0.5 * (0..3).map(|i| (0..3).map(|j| v[i] * rw.m[i][j] * v[j]).sum::<f64>()).sum::<f64>()
    }

    /// With no damping and the holder at rest, flight conserves energy: integrated with DOP853
    /// in fixed steps, kinetic plus potential energy stays constant while energy moves between
    /// the two; a wrong sign or factor in any term of the mass matrix or the forcing breaks this
    /// at the first percent. Through shoulder contact (the branch chosen per step by θ + θ0, at a
    /// cost of O(h²) per crossing) the bound is looser.
    #[test]
    fn flight_conserves_energy_without_damping_or_drive() {
        let mut p = Params::table1();
        (p.c0, p.c1, p.c2, p.theta0_deg) = (0.0, 0.0, 0.0, 12.0);
        let m = Model::new(&p);
        for (start, kick, crossings, bound) in
            [([-0.2, 3.0, -0.2, -4.0], 0.01, false, 1e-10), ([0.12, 300.0, 0.1, -40.0], 0.05, true, 1e-6)]
        {
            let mut z = m.lift(0.0, &start);
            z[5] += kick; // the head pushed towards the glass
            let e0 = kinetic(&m, &z) + potential(&m, &z);
            let (mut branches, mut ke) = (std::collections::BTreeSet::new(), (f64::INFINITY, 0.0f64));
            for _ in 0..20_000 {
                let c = Contact::of(z[0] + p.theta0(), m.theta_c);
                branches.insert(format!("{c:?}"));
                let rhs = |_: f64, z: &FlightState| -> Result<FlightState, SolveError> {
                    let rw = m.flight_rows(c, [0.0; 3], z);
                    let [a, b, r] = solve3(rw.m, rw.rhs).unwrap();
                    Ok([z[1], a, z[3], b, z[5], r])
                };
                let k1 = rhs(0.0, &z).unwrap();
                z = DOP853.step(&mut |t, z: &FlightState| rhs(t, z), 0.0, &z, &k1, 2e-7).unwrap().y1;
                let k = kinetic(&m, &z);
                ke = (ke.0.min(k), ke.1.max(k));
                let e = k + potential(&m, &z);
                assert!((e - e0).abs() < bound * e0, "energy {e} vs {e0}: {:e} relative", (e - e0) / e0);
            }
            assert!(ke.1 - ke.0 > 0.01 * e0, "kinetic energy {ke:?} of {e0}: energy must move");
            assert_eq!(branches.len() > 1, crossings, "branches {branches:?}");
        }
    }
}
