//! Event functions ("guards") of each discrete state, each defined once here. A guard is
//! negative while its state is valid and crosses zero upwards at the transition: slip→stick
//! (v̇3 = 0, Eq. 56), stick→slip (|f| = μ_max N, Eq. 58), shoulder contact on/off
//! (θ+θ0 = ±θ_c, Eq. 60 corrected to agree with Eq. 1), and the jump (N = 0).

use crate::mode::{Contact, Friction, Mode};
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
    /// Always: −N, zero when the normal force vanishes and the blade jumps.
    Jump = 7,
}

/// Number of guards.
pub const GUARDS: usize = 8;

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
    ];

    /// The guard's index in [`Guard::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The guards that can end the given state.
    pub fn active(mode: Mode) -> ([Guard; 5], usize) {
        let mut g = [Guard::Jump; 5];
        let mut n = 1;
        let mut push = |x| {
            g[n] = x;
            n += 1;
        };
        match mode.friction {
            Friction::Slip { .. } => push(Guard::SlipToStick),
            Friction::Stick { .. } => {
                push(Guard::StickToSlipNeg);
                push(Guard::StickToSlipPos);
            }
        }
        match mode.contact {
            Contact::Free => {
                push(Guard::ContactOnPlus);
                push(Guard::ContactOnMinus);
            }
            Contact::Plus => push(Guard::ContactOffPlus),
            Contact::Minus => push(Guard::ContactOffMinus),
        }
        (g, n)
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
            Guard::SlipToStick => match mode.friction {
                Friction::Slip { dir } => -(T::c(f64::from(dir)) * i.v3d),
                Friction::Stick { .. } => T::c(-1.0),
            },
            Guard::StickToSlipNeg => forces(|n, f, mu| f - mu * n),
            Guard::StickToSlipPos => forces(|n, f, mu| -f - mu * n),
            Guard::ContactOnPlus => rel - tc,
            Guard::ContactOnMinus => -rel - tc,
            Guard::ContactOffPlus => tc - rel,
            Guard::ContactOffMinus => rel + tc,
            Guard::Jump => forces(|n, _, _| -n),
        }
    }

    /// A natural magnitude of the guard, to state tolerances relative to it.
    pub fn scale(self, model: &Model) -> f64 {
        let p = &model.p;
        match self {
            Guard::SlipToStick => p.amplitude * p.omega,
            Guard::StickToSlipNeg | Guard::StickToSlipPos | Guard::Jump => p.k0 * p.h_d,
            _ => 1.0,
        }
    }
}
