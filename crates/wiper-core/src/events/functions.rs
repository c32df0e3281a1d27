//! Event functions ("guards") of each discrete state, each defined once here. A guard is
//! negative while its state is valid and crosses zero upwards at the transition: slip→stick
//! (v̇3 = 0, Eq. 56), stick→slip (|f| = μ_max N, Eq. 58), shoulder contact on/off
//! (θ+θ0 = ±θ_c, Eq. 60 corrected to agree with Eq. 1), the jump (N = 0), and in flight the
//! landing (the gap between tip and glass closes).

use crate::events::guard::Guard;
use crate::model::blade::Model;
use crate::model::mode::{Contact, Mode, Tip};
use crate::numeric::real::Real;

/// The guards of one state, in a fixed order (at most five: the jump or the landing, the
/// friction state's, the shoulder's).
#[derive(Clone, Copy, Debug)]
pub struct ActiveGuards {
    list: [Guard; 5],
    len: usize,
}

impl ActiveGuards {
    fn push(&mut self, g: Guard) {
        self.list[self.len] = g;
        self.len += 1;
    }
    /// The guards.
    pub fn as_slice(&self) -> &[Guard] {
        &self.list[..self.len]
    }
}

/// What the guards are functions of: θ, the tip velocity v̇3 (Eq. 7), and, for the force
/// guards, N and f from the solve of the current state.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<T> {
    pub theta: T,
    /// The attack angle θ0 at that time (rad): `Model::attack_angle`.
    pub theta0: T,
    pub v3d: T,
    /// (N, f), when the solve was done.
    pub forces: Option<(T, T)>,
    /// The gap between tip and glass (m): zero on the glass; in flight from a compliant lip,
    /// the gap to its relaxing surface.
    pub gap: T,
    /// On a compliant lip, its release function (`Lip::release`, N), whose zero is the lift-off
    /// in place of N's; None on rigid glass.
    pub lift: Option<T>,
}

impl Guard {
    /// The guards that can end the given state (the jump or the landing first).
    pub fn active(mode: Mode) -> ActiveGuards {
        let first = if mode.tip.is_flight() { Guard::Landing } else { Guard::Jump };
        let mut set = ActiveGuards { list: [first; 5], len: 1 };
        match mode.tip {
            Tip::Slip { .. } => set.push(Guard::SlipToStick),
            Tip::Stick { .. } => {
                set.push(Guard::StickToSlipNeg);
                set.push(Guard::StickToSlipPos);
            }
            // Off the glass N is no guard: the landing takes its place.
            Tip::Flight => {}
        }
        match mode.contact {
            Contact::Free => {
                set.push(Guard::ContactOnPlus);
                set.push(Guard::ContactOnMinus);
            }
            Contact::Plus => set.push(Guard::ContactOffPlus),
            Contact::Minus => set.push(Guard::ContactOffMinus),
        }
        set
    }

    /// Whether the guard needs N and f (a solve of the state's linear system).
    pub fn needs_forces(self) -> bool {
        matches!(self, Guard::StickToSlipNeg | Guard::StickToSlipPos | Guard::Jump)
    }

    /// The guard's value in state `mode`. A force guard given no forces, or the slip guard in
    /// stick, is inert (−1): neither is ever active there.
    #[inline(always)]
    pub fn value<T: Real>(self, model: &Model, mode: Mode, i: &Inputs<T>) -> T {
        let rel = i.theta + i.theta0;
        let tc = T::c(model.theta_c);
        let mu = T::c(model.mu_max);
        let forces = |g: fn(T, T, T) -> T| i.forces.map_or(T::c(-1.0), |(n, f)| g(n, f, mu));
        match self {
            Guard::SlipToStick => match mode.tip {
                Tip::Slip { dir } => -(T::c(f64::from(dir)) * i.v3d),
                Tip::Stick { .. } | Tip::Flight => T::c(-1.0),
            },
            Guard::StickToSlipNeg => forces(|n, f, mu| f - mu * n),
            Guard::StickToSlipPos => forces(|n, f, mu| -f - mu * n),
            Guard::ContactOnPlus => rel - tc,
            Guard::ContactOnMinus => -rel - tc,
            Guard::ContactOffPlus => tc - rel,
            Guard::ContactOffMinus => rel + tc,
            Guard::Jump => match i.lift {
                Some(l) => -l,
                None => forces(|n, _, _| -n),
            },
            Guard::Landing => -i.gap,
        }
    }

    /// A natural magnitude of the guard, to state tolerances relative to it.
    pub fn scale(self, model: &Model) -> f64 {
        let p = &model.p;
        match self {
            Guard::SlipToStick => p.amplitude * p.omega,
            Guard::StickToSlipNeg | Guard::StickToSlipPos | Guard::Jump => p.k0 * p.h_d,
            Guard::Landing => p.l2,
            _ => 1.0,
        }
    }
}
