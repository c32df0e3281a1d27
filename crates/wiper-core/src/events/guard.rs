//! The event functions' names: one per transition the solver locates (the functions
//! themselves, their values and the states they are active in, are in `events`).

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

impl Guard {
    /// Every guard, in index order.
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

/// A guard armed with a band wider than the on-surface tolerance: the slip→stick guard of a
/// slip from rest, which counts as on its surface while |g| stays within `band`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Armed {
    /// The guard.
    pub guard: Guard,
    /// Its band (absolute, in the guard's units).
    pub band: f64,
}
