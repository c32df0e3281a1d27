//! The blade of one parameter set: the constants the equations use, the holder's drive (A14), the
//! attack angle along the stroke (MODEL.md, "An attack angle along the stroke") and the shoulder's
//! restoring moment (Eq. 1), shared by the equations on the glass and in flight.

use super::lip::Lip;
use super::mode::Contact;
use super::params::Params;
use crate::numeric::real::Real;

/// Constants of one parameter set, precomputed for the right-hand side.
#[derive(Clone, Debug)]
pub struct Model {
    pub p: Params,
    /// sin θ0, cos θ0, tan θ0.
    pub s0: f64,
    pub c0: f64,
    pub tan0: f64,
    /// Total mass m0 + m1 + m2 (kg).
    pub m_tot: f64,
    /// m1 l_g1 + m2 l1 (kg m), m_e of Eq. 17 before scaling.
    pub m_e: f64,
    /// Distance C from the origin to the glass, Eq. A10 (m).
    pub c_dist: f64,
    /// θ_c (rad).
    pub theta_c: f64,
    /// μ_max = A + E, Eq. 9.
    pub mu_max: f64,
    /// Baumgarte coefficients in SI: β1/T (1/s), β2/T² (1/s²), T from Eq. 17.
    pub beta1_si: f64,
    pub beta2_si: f64,
    /// dθ0/dy of the attack-angle profile (rad/m), and whether it is nonzero (a moving glass;
    /// otherwise the fixed-angle equations, bit for bit).
    pub dq_dy: f64,
    pub moving: bool,
    /// L = l0 + l1 + l2 − h_d, the holder's distance from the glass along the head axis (m).
    pub l_axis: f64,
    /// The compliant lip's law, if the contact is compliant (None: rigid glass).
    pub lip: Option<Lip>,
}

impl Model {
    pub fn new(p: &Params) -> Self {
        let th0 = p.theta0();
        let ts = p.time_scale();
        Model {
            s0: th0.sin(),
            c0: th0.cos(),
            tan0: th0.tan(),
            m_tot: p.m0 + p.m1 + p.m2,
            m_e: p.m1 * p.l_g1 + p.m2 * p.l1,
            c_dist: (p.l0 + p.l1 + p.l2 - p.h_d) * th0.cos(),
            theta_c: p.theta_c(),
            mu_max: p.mu_max(),
            beta1_si: p.beta1 / ts,
            beta2_si: p.beta2 / (ts * ts),
            dq_dy: p.theta0_swing_deg.to_radians() / (2.0 * p.amplitude),
            moving: p.theta0_swing_deg != 0.0 || !p.profile.is_none(),
            l_axis: p.l0 + p.l1 + p.l2 - p.h_d,
            lip: p.contact.is_compliant().then(|| {
                Lip::new(
                    p.contact,
                    p.contact_stiffness,
                    p.contact_damping_ratio,
                    p.contact_exponent,
                    p.contact_dissipation,
                    p.k0 * p.h_d,
                )
            }),
            p: p.clone(),
        }
    }

    /// The attack angle θ0 (rad) and its first two time derivatives, from the holder's
    /// position, velocity and acceleration: θ0 = θ0(0) + (dθ0/dy) y + Δθ0(y/(2a)), the last the
    /// profile's tabulated shape (MODEL.md, "An attack angle along the stroke").
    #[inline]
    pub fn attack<T: Real>(&self, holder: [T; 3]) -> [T; 3] {
        let [y, yd, ydd] = holder;
        let k = T::c(self.dq_dy);
        let linear = [T::c(self.p.theta0()) + k * y, k * yd, k * ydd];
        if self.p.profile.is_none() {
            return linear;
        }
        // The table's shape Δθ0(s), s = y/(2a): θ0' = Δ' s', θ0'' = Δ'' s'² + Δ' s''.
        let inv = T::c(1.0 / (2.0 * self.p.amplitude));
        let (s, sd, sdd) = (y * inv, yd * inv, ydd * inv);
        let [d, d1, d2] = self.p.profile.eval(s);
        let r = T::c(std::f64::consts::PI / 180.0);
        [linear[0] + r * d, linear[1] + r * d1 * sd, linear[2] + r * (d2 * sd * sd + d1 * sdd)]
    }

    /// The attack angle θ0 at time t (rad): the constant itself when the profile is constant.
    #[inline]
    pub fn attack_angle<T: Real>(&self, t: T) -> T {
        if self.moving { self.attack(self.holder(t))[0] } else { T::c(self.p.theta0()) }
    }

    /// Restoring moment M_k1 of the first link on the given branch of Eq. 1 (N m), at attack
    /// angle `q` (rad). The branch is the integrator's discrete state, so the moment is smooth
    /// within a step.
    #[inline]
    pub fn m_k1<T: Real>(&self, contact: Contact, theta: T, q: T) -> T {
        let p = &self.p;
        let rel = theta + q;
        match contact {
            Contact::Free => -T::c(p.k11) * rel,
            Contact::Plus => -T::c(p.k12) * rel + T::c((p.k12 - p.k11) * self.theta_c),
            Contact::Minus => -T::c(p.k12) * rel - T::c((p.k12 - p.k11) * self.theta_c),
        }
    }

    /// Holder position y (Eq. A14) and its first two derivatives at time t.
    #[inline]
    pub fn holder<T: Real>(&self, t: T) -> [T; 3] {
        let (s, c) = (T::c(self.p.omega) * t).sin_cos();
        let a = self.p.amplitude;
        let w = self.p.omega;
        [T::c(a) - T::c(a) * c, T::c(a * w) * s, T::c(a * w * w) * c]
    }
}
