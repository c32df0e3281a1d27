//! Event functions ("guards") of each discrete state. A guard is negative while its state is
//! valid and crosses zero upwards at the transition: slip→stick (v̇3 = 0, Eq. 56), stick→slip
//! (|f| = μ_max N, Eq. 58), shoulder contact on/off (θ+θ0 = ±θ_c, Eq. 60 corrected to agree with
//! Eq. 1), and the jump (N = 0).

use crate::mode::{Contact, Friction, Mode};
use crate::model::{Eval, Model};
use crate::real::Real;

/// One event function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Guard {
    /// In slip with direction d: −d v̇3 (Eq. 56), zero when the tip comes to rest.
    SlipToStick,
    /// In stick: f − μ_max N (Eq. 58 for f > 0); the tip then slips in −y.
    StickToSlipNeg,
    /// In stick: −f − μ_max N (Eq. 58 for f < 0); the tip then slips in +y.
    StickToSlipPos,
    /// Without contact: θ+θ0 − θ_c, the shoulder touches on the positive side.
    ContactOnPlus,
    /// Without contact: −(θ+θ0) − θ_c, the shoulder touches on the negative side.
    ContactOnMinus,
    /// In positive contact: θ_c − (θ+θ0).
    ContactOffPlus,
    /// In negative contact: (θ+θ0) + θ_c.
    ContactOffMinus,
    /// Always: −N, zero when the normal force vanishes and the blade jumps.
    Jump,
}

impl Guard {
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
            Friction::Stick => {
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

    /// The guard's value in the state `mode` at `x` with evaluation `ev`.
    pub fn value<T: Real>(self, model: &Model, mode: Mode, x: &[T; 4], ev: &Eval<T>) -> T {
        let rel = x[0] + T::c(model.p.theta0());
        let tc = T::c(model.theta_c);
        let mu = T::c(model.mu_max);
        match self {
            Guard::SlipToStick => match mode.friction {
                Friction::Slip { dir } => -(T::c(f64::from(dir)) * ev.v3d),
                // Not a guard of stick (see `active`); a constant keeps it inert there.
                Friction::Stick => T::c(-1.0),
            },
            Guard::StickToSlipNeg => ev.f - mu * ev.n,
            Guard::StickToSlipPos => -ev.f - mu * ev.n,
            Guard::ContactOnPlus => rel - tc,
            Guard::ContactOnMinus => -rel - tc,
            Guard::ContactOffPlus => tc - rel,
            Guard::ContactOffMinus => rel + tc,
            Guard::Jump => -ev.n,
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
