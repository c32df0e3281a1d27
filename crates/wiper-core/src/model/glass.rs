//! The equations of motion on the glass: geometry and tip kinematics (Eqs. 6-7, A10-A20), the
//! three balance equations (Eqs. 2-4), the slip system (Eqs. 18-45) and the stick system
//! (Eqs. 46-51, Appendix B), all in SI units and generic over the scalar type.
//!
//! State `x = [θ, θ̇, φ, φ̇]` (rad, rad/s); time `t` in s.

use super::blade::Model;
use super::friction;
use super::mode::{Contact, Mode, Tip};
use crate::error::SolveError;
use crate::numeric::linalg::solve3;
use crate::numeric::real::Real;

/// The state on the glass, `[θ, θ̇, φ, φ̇]` (rad, rad/s).
pub type State = [f64; 4];

/// Coefficients of Eqs. 2-4 at one state: row i reads
/// `a[i][0] θ̈ + a[i][1] φ̈ = r[i] + n[i] N + q[i] f`.
#[derive(Clone, Copy, Debug)]
pub struct Rows<T> {
    pub a: [[T; 2]; 3],
    pub r: [T; 3],
    pub n: [T; 3],
    pub q: [T; 3],
}

/// The tip's response to a prescribed friction force f (`Model::friction_response`): both are
/// affine in f, v̈3 = a + k f and N = n0 + n_f f.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionResponse {
    /// v̈3 at f = 0 (m/s²).
    pub a: f64,
    /// ∂v̈3/∂f (m/(s² N)).
    pub k: f64,
    /// N at f = 0 (N).
    pub n0: f64,
    /// ∂N/∂f (dimensionless).
    pub n_f: f64,
}

/// The model's terms at one state: the rows of Eqs. 2-4 and the tip kinematics of Eqs. 6, 7.
#[derive(Clone, Copy, Debug)]
pub struct Terms<T> {
    /// The coefficients of Eqs. 2-4.
    pub rows: Rows<T>,
    /// v̈3 = `b4[0]` θ̈ + `b4[1]` φ̈ + `tip.v3dd_rest` (Eq. 57).
    pub b4: [T; 2],
    /// The tip along the glass.
    pub tip: TipKinematics<T>,
}

/// The tip's position along the glass and its rates, where they do not need the accelerations.
#[derive(Clone, Copy, Debug)]
pub struct TipKinematics<T> {
    /// Position v3 (m, Eq. 6).
    pub v3: T,
    /// Velocity v̇3 (m/s, Eq. 7).
    pub v3d: T,
    /// The part of v̈3 without θ̈ and φ̈ (m/s²).
    pub v3dd_rest: T,
}

/// Everything the solver needs at one state: derivative, forces and tip kinematics.
#[derive(Clone, Copy, Debug, Default)]
pub struct Eval<T> {
    /// dx/dt = [θ̇, θ̈, φ̇, φ̈].
    pub xdot: [T; 4],
    /// Normal force N on the tip (N); the blade jumps when it turns negative.
    pub n: T,
    /// Friction force f on the tip along y (N): −μ_d N in slip (Eq. 11), the constraint force in stick.
    pub f: T,
    /// Tip position v3 (Eq. 6, m), velocity v̇3 (Eq. 7, m/s), acceleration v̈3 (Eq. 57, m/s²).
    pub v3: T,
    pub v3d: T,
    pub v3dd: T,
}

impl Model {
    /// The coefficients of Eqs. 2, 3 (corrected) and 4, and the tip kinematics Eqs. 6, 7.
    #[inline(always)]
    pub fn rows<T: Real>(&self, contact: Contact, t: T, x: &[T; 4]) -> Terms<T> {
        self.rows_with_holder(contact, self.holder(t), x)
    }

    /// [`Model::rows`] with the holder position, velocity and acceleration `[y, ẏ, ÿ]` given.
    /// Always inlined, so that its rows stay in registers: the 5° round trip takes 39.3 ms
    /// against 41.3 ms with a call that returns them through memory (side by side).
    #[inline(always)]
    pub fn rows_with_holder<T: Real>(&self, contact: Contact, holder: [T; 3], x: &[T; 4]) -> Terms<T> {
        let p = &self.p;
        let k = T::c;
        let [th, thd, ph, phd] = *x;
        let (st, ct) = th.sin_cos();
        let (sp, cp) = ph.sin_cos();
        // The attack angle: a constant (the paper's equations, bit for bit), or θ0(y(t)).
        let zero = k(0.0);
        let ([q, qd, qdd], (s0, c0)) = if self.moving {
            let a = self.attack(holder);
            (a, a[0].sin_cos())
        } else {
            ([k(p.theta0()), zero, zero], (k(self.s0), k(self.c0)))
        };
        // sin/cos of θ+θ0, φ+θ0, φ−θ by the addition theorems (no further trig calls).
        let s_t = st * c0 + ct * s0;
        let c_t = ct * c0 - st * s0;
        let s_p = sp * c0 + cp * s0;
        let c_p = cp * c0 - sp * s0;
        let inv_c0 = if self.moving { k(1.0) / c0 } else { k(1.0 / self.c0) };
        let [b41, b42] = [k(p.l1) * c_t * inv_c0, k(p.l2) * c_p * inv_c0];
        let s_pt = sp * ct - cp * st;
        let c_pt = cp * ct + sp * st;
        let [y, yd, ydd_holder] = holder;
        // A turning head axis accelerates the head along the glass by vx (derive_model.py,
        // "moving glass"), which enters every equation as the holder's acceleration does.
        let s_cos = if self.moving { k(p.l1) * ct + k(p.l2) * cp } else { zero };
        let (ydd, s_dot_term) = if self.moving {
            let s_dot = -(k(p.l1) * thd * st + k(p.l2) * phd * sp);
            let sec2 = inv_c0 * inv_c0;
            let vx = -k(self.l_axis) * (qdd * c0 - qd * qd * s0)
                + k(2.0) * s_dot * qd * sec2
                + s_cos * (qdd + k(2.0) * qd * qd * s0 * inv_c0) * sec2;
            (ydd_holder + vx, -s_cos * qd * s0 * sec2)
        } else {
            (ydd_holder, zero)
        };
        let (m0, m1, m2, mt, me) = (p.m0, p.m1, p.m2, self.m_tot, self.m_e);
        let (l1, l2, lg1, lg2) = (p.l1, p.l2, p.l_g1, p.l_g2);
        // m_tot sin θ0 and m2 l1 tan θ0 of Eq. 2.
        let (mt_s0, m2l1_tan0) = if self.moving {
            (k(mt) * s0, k(m2 * l1) * s0 * inv_c0)
        } else {
            (k(mt * self.s0), k(m2 * l1 * self.tan0))
        };
        let thd2 = thd * thd;
        let phd2 = phd * phd;
        // Spring compression change Δl (A11) and its rate (A13; with a turning axis, its q' term).
        let dl = k(l1) * (k(1.0) - ct * inv_c0) + k(l2) * (k(1.0) - cp * inv_c0) - k(p.h_d);
        let dl_dot = if self.moving {
            (thd * k(l1) * st + phd * k(l2) * sp) * inv_c0 + s_dot_term
        } else {
            (thd * k(l1) * st + phd * k(l2) * sp) * inv_c0
        };
        // Eq. 2: the head along its free (global vertical) direction, F0 eliminated.
        let a1 = [
            -k((m0 + m1) * l1) * st * inv_c0 + k(m1 * lg1) * s_t + m2l1_tan0 * c_t,
            -k(mt * l2) * sp * inv_c0 + k(m2 * lg2) * s_p,
        ];
        let r1 = thd2 * (k((m0 + m1) * l1) * ct * inv_c0 - k(m1 * lg1) * c_t + m2l1_tan0 * s_t)
            + phd2 * (k(mt * l2) * cp * inv_c0 - k(m2 * lg2) * c_p)
            + k(p.k0) * dl
            + k(p.c0) * dl_dot
            - mt_s0 * ydd;
        // Eq. 3 (its φ̈ coefficient with l_g2, not the printed l_g1: see MODEL.md).
        let a2 = [
            -k(m1 * l1 * lg1) * st * s_t * inv_c0 + k(m2 * l1 * l1) * ct * c_t * inv_c0 + k(m1 * lg1 * lg1 + p.i1),
            k(m2 * l1 * lg2) * c_pt - k(me * l2) * sp * s_t * inv_c0,
        ];
        let r2 = thd2 * (k(me * l1) * ct * s_t * inv_c0)
            + phd2 * (k(me * l2) * cp * s_t * inv_c0 + k(m2 * l1 * lg2) * s_pt)
            + self.m_k1(contact, th, q)
            - k(p.c1) * if self.moving { thd + qd } else { thd }
            + k(p.k2) * (ph - th)
            + k(p.c2) * (phd - thd)
            - k(me) * ct * ydd;
        // Eq. 4: rotation of the second link.
        let a3 =
            [k(m2 * l1 * lg2) * cp * c_t * inv_c0, -k(m2 * l2 * lg2) * sp * s_p * inv_c0 + k(m2 * lg2 * lg2 + p.i2)];
        let r3 = thd2 * (k(m2 * l1 * lg2) * cp * s_t * inv_c0) + phd2 * (k(m2 * l2 * lg2) * cp * s_p * inv_c0)
            - k(p.k2) * (ph - th)
            - k(p.c2) * (phd - thd)
            - k(m2 * lg2) * cp * ydd;
        let rows =
            Rows { a: [a1, a2, a3], r: [r1, r2, r3], n: [c0, k(l1) * st, k(l2) * sp], q: [s0, k(l1) * ct, k(l2) * cp] };
        // Tip kinematics: v3 (Eq. 6, with C = L cos θ0 when θ0 moves), v̇3 (Eq. 7, plus the
        // q' term of a turning axis); and the v̈3 coefficients of Eq. 57.
        let (v3, v3d) = if self.moving {
            let v3 = y - (k(self.l_axis) * c0 - s_cos) * s0 * inv_c0 + k(l1) * st + k(l2) * sp;
            (v3, yd + thd * b41 + phd * b42 + qd * (s_cos * inv_c0 * inv_c0 - k(self.l_axis) * c0))
        } else {
            let v3 = y - (k(self.c_dist) - k(l1) * ct - k(l2) * cp) * k(self.tan0) + k(l1) * st + k(l2) * sp;
            (v3, yd + thd * b41 + phd * b42)
        };
        // v̈3 = b41 θ̈ + b42 φ̈ + v3dd_rest (Eq. 57).
        let v3dd_rest = ydd - (thd2 * k(l1) * s_t + phd2 * k(l2) * s_p) * inv_c0;
        Terms { rows, b4: [b41, b42], tip: TipKinematics { v3, v3d, v3dd_rest } }
    }

    /// Tip velocity v̇3 of Eq. 7 alone (no solve).
    pub fn tip_velocity<T: Real>(&self, t: T, x: &[T; 4]) -> T {
        if self.moving {
            return self.rows(Contact::Free, t, x).tip.v3d;
        }
        let (st, ct) = x[0].sin_cos();
        let (sp, cp) = x[2].sin_cos();
        let (s0, c0) = (T::c(self.s0), T::c(self.c0));
        let inv_c0 = T::c(1.0 / self.c0);
        let (b41, b42) =
            (T::c(self.p.l1) * (ct * c0 - st * s0) * inv_c0, T::c(self.p.l2) * (cp * c0 - sp * s0) * inv_c0);
        self.holder(t)[1] + x[1] * b41 + x[3] * b42
    }

    /// The response of the tip to a prescribed friction force f at (t, x) on branch `contact`:
    /// with f given, Eqs. 2-4 are linear in (θ̈, φ̈, N), so v̈3 = a + k f and N = N0 + n_f f.
    /// `None` if the system is singular. k and n_f decide which slip directions are consistent
    /// (see `switching` and MODEL.md, Painlevé).
    pub fn friction_response(&self, contact: Contact, t: f64, x: &[f64; 4]) -> Option<FrictionResponse> {
        let Terms { rows: rw, b4: [b41, b42], tip } = self.rows(contact, t, x);
        let rest = tip.v3dd_rest;
        let a: [[f64; 3]; 3] = std::array::from_fn(|i| [rw.a[i][0], rw.a[i][1], -rw.n[i]]);
        let at = |f: f64| {
            let r: [f64; 3] = std::array::from_fn(|i| rw.r[i] + rw.q[i] * f);
            solve3(a, r).map(|[thdd, phdd, n]| (b41 * thdd + b42 * phdd + rest, n))
        };
        let ((v0, n0), (v1, n1)) = (at(0.0)?, at(1.0)?);
        Some(FrictionResponse { a: v0, k: v1 - v0, n0, n_f: n1 - n0 })
    }

    /// Evaluates the right-hand side, forces and tip kinematics in the given state (in stick,
    /// with the stuck tip position α of Eq. 46 that the state carries).
    #[inline(always)]
    pub fn eval<T: Real>(&self, mode: Mode, t: T, x: &[T; 4]) -> Result<Eval<T>, SolveError> {
        let Terms { rows: rw, b4: [b41, b42], tip: TipKinematics { v3, v3d, v3dd_rest } } =
            self.rows(mode.contact, t, x);
        let singular = |what| SolveError::Singular { t: t.re(), mode, what };
        let (thdd, phdd, n, f) = match mode.tip {
            Tip::Slip { dir } => {
                // Eqs. 18-20 with f = −μ_d N (Eq. 11): unknowns θ̈, φ̈, N, solved without the
                // division by l2 G2 of Eqs. 33-44 (which vanishes when tan φ = μ_d).
                let mu = friction::mu_dynamic(&self.p, dir, v3d);
                let a: [[T; 3]; 3] = std::array::from_fn(|i| [rw.a[i][0], rw.a[i][1], -(rw.n[i] - mu * rw.q[i])]);
                let [thdd, phdd, n] = solve3(a, rw.r).ok_or_else(|| singular("slip"))?;
                (thdd, phdd, n, -mu * n)
            }
            Tip::Stick { alpha } => {
                // Eq. 49 with unknowns θ̈, φ̈, N, f (the print's Ṅ is a typo), rows A21-A38.
                let phi = v3 - T::c(alpha);
                // Φ̈ + β1 Φ̇ + β2 Φ = 0 (Eq. 47) with Φ̈ = b41 θ̈ + b42 φ̈ + v3dd_rest (Eq. 57): Q4 of A38.
                let q4 = -v3dd_rest - T::c(self.beta1_si) * v3d - T::c(self.beta2_si) * phi;
                // Row 4 (b41 θ̈ + b42 φ̈ = Q4) eliminates one acceleration: with the larger of
                // b41, b42 as pivot, write it as c + d·(the other) and solve rows 1-3 for the rest.
                let swap = b42.re().abs() > b41.re().abs();
                let (piv, oth) = if swap { (b42, b41) } else { (b41, b42) };
                let (cst, lin) = (q4 / piv, -oth / piv);
                let (ip, io) = if swap { (1, 0) } else { (0, 1) };
                let a: [[T; 3]; 3] = std::array::from_fn(|i| [rw.a[i][io] + rw.a[i][ip] * lin, -rw.n[i], -rw.q[i]]);
                let r: [T; 3] = std::array::from_fn(|i| rw.r[i] - rw.a[i][ip] * cst);
                let [other, n, f] = solve3(a, r).ok_or_else(|| singular("stick"))?;
                let first = cst + lin * other;
                let (thdd, phdd) = if swap { (other, first) } else { (first, other) };
                (thdd, phdd, n, f)
            }
            // Never reached: the loop evaluates flight states with `flight_eval`.
            Tip::Flight => return Err(SolveError::Singular { t: t.re(), mode, what: "contact (a flight state)" }),
        };
        let v3dd = b41 * thdd + b42 * phdd + v3dd_rest;
        let out = Eval { xdot: [x[1], thdd, x[3], phdd], n, f, v3, v3d, v3dd };
        if !(thdd.re().is_finite() && phdd.re().is_finite() && n.re().is_finite()) {
            return Err(SolveError::NonFinite { t: t.re(), mode });
        }
        Ok(out)
    }
}
