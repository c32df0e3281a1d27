//! Event functions ("guards") of each discrete state, each defined once here. A guard is
//! negative while its state is valid and crosses zero upwards at the transition: slip→stick
//! (v̇3 = 0, Eq. 56), stick→slip (|f| = μ_max N, Eq. 58), shoulder contact on/off
//! (θ+θ0 = ±θ_c, Eq. 60 corrected to agree with Eq. 1), the jump (N = 0), and in flight the
//! landing (the gap between tip and glass closes).

use crate::mode::{Contact, Mode, Tip};
use crate::model::Model;
use crate::real::Real;

/// One event function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Guard {
    /// In slip with direction d: −d v̇3 (Eq. 56), zero when the tip comes to rest.
    SlipToStick = 0,
    /// In stick: f − μ_max N (Eq. 58 for f > 0); the tip then slips in −y.
    StickToSlipNeg = 1,
    /// In stick: −f − μ_max N (Eq. 58 for f < 0); the tip then slips in +y.
    StickToSlipPos = 2,
    /// Without contact: θ+θ0 − θ_c, the shoulder touches on the positive side.
    ContactOnPlus = 3,
    /// Without contact: −(θ+θ0) − θ_c, the shoulder touches on the negative side.
    ContactOnMinus = 4,
    /// In positive contact: θ_c − (θ+θ0).
    ContactOffPlus = 5,
    /// In negative contact: (θ+θ0) + θ_c.
    ContactOffMinus = 6,
    /// On the glass: −N, zero when the normal force vanishes and the blade jumps.
    Jump = 7,
    /// In flight: −gap, zero when the tip lands on the glass.
    Landing = 8,
}

/// Number of guards.
pub const GUARDS: usize = 9;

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
    /// The gap between tip and glass (m): zero on the glass.
    pub gap: T,
}

impl Guard {
    pub const ALL: [Guard; GUARDS] = [
        Guard::SlipToStick,
        Guard::StickToSlipNeg,
        Guard::StickToSlipPos,
        Guard::ContactOnPlus,
        Guard::ContactOnMinus,
        Guard::ContactOffPlus,
        Guard::ContactOffMinus,
        Guard::Jump,
        Guard::Landing,
    ];

    /// The guard's name, as its variant is spelled (in error messages).
    pub fn name(self) -> &'static str {
        match self {
            Guard::SlipToStick => "SlipToStick",
            Guard::StickToSlipNeg => "StickToSlipNeg",
            Guard::StickToSlipPos => "StickToSlipPos",
            Guard::ContactOnPlus => "ContactOnPlus",
            Guard::ContactOnMinus => "ContactOnMinus",
            Guard::ContactOffPlus => "ContactOffPlus",
            Guard::ContactOffMinus => "ContactOffMinus",
            Guard::Jump => "Jump",
            Guard::Landing => "Landing",
        }
    }

    /// The guard's index in [`Guard::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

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
            Guard::Jump => forces(|n, _, _| -n),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_guard_is_named_as_its_variant_is_spelled() {
        for g in Guard::ALL {
            assert_eq!(g.name(), format!("{g:?}"));
        }
    }
}
