//! A compliant lip (beyond the paper; MODEL.md, "A compliant lip"): the law that makes the glass
//! push back on the tip's penetration δ = −gap, N = max(0, ·) of a Kelvin-Voigt (of a given damping
//! ratio) or a Hunt-Crossley form, with the potential of its spring, what its damping dissipates, and how the rubber's
//! surface relaxes after the tip has left it. The rigid glass of the paper is the default.

use crate::numeric::real::Real;

/// Which contact the tip makes with the glass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ContactLaw {
    /// Rigid glass, the paper's: the tip held on it by a constraint, N its reaction; after a
    /// lift-off its impacts are Routh's process with Stronge's energetic restitution
    /// `restitution` (`contact::impact`, MODEL.md "After the lift-off").
    #[default]
    Rigid,
    /// Rigid glass whose impacts, and the impulses of a sliding tip it cannot hold (impacts
    /// without collision), are those of the stiff limit of a Kelvin-Voigt lip of damping ratio
    /// `contact_damping_ratio` (`contact::limit`, MODEL.md "What the stiff limit decides").
    StiffLimit,
    /// A compliant lip, Kelvin-Voigt: N = max(0, k δ + c δ̇), c = 2 ζ √(k m) with m = 1/w_NN
    /// the tip's effective mass normal to the glass.
    KelvinVoigt,
    /// A compliant lip, Hunt-Crossley: N = max(0, k δ^n (1 + d δ̇)).
    HuntCrossley,
}

impl ContactLaw {
    /// Every law, in the order of the manual.
    pub const ALL: [ContactLaw; 4] =
        [ContactLaw::Rigid, ContactLaw::StiffLimit, ContactLaw::KelvinVoigt, ContactLaw::HuntCrossley];

    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            ContactLaw::Rigid => "rigid",
            ContactLaw::StiffLimit => "stiff_limit",
            ContactLaw::KelvinVoigt => "kelvin_voigt",
            ContactLaw::HuntCrossley => "hunt_crossley",
        }
    }

    /// The law named `s` (the inverse of [`ContactLaw::as_str`]; `compliant` is Kelvin-Voigt).
    pub fn parse(s: &str) -> Option<ContactLaw> {
        if s == "compliant" {
            return Some(ContactLaw::KelvinVoigt);
        }
        ContactLaw::ALL.into_iter().find(|m| m.as_str() == s)
    }

    /// Whether the lip is compliant.
    pub fn is_compliant(self) -> bool {
        matches!(self, ContactLaw::KelvinVoigt | ContactLaw::HuntCrossley)
    }
}

/// The constants of a compliant lip's law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lip {
    /// Kelvin-Voigt or Hunt-Crossley.
    pub law: ContactLaw,
    /// k (N/m for Kelvin-Voigt, N/m^n for Hunt-Crossley).
    pub k: f64,
    /// The exponent n (1 for Kelvin-Voigt).
    pub n: f64,
    /// The damping: Kelvin-Voigt's damping ratio ζ, or Hunt-Crossley's d (s/m).
    pub damping: f64,
    /// The penetration under the force `n_ref` (m): the scale of the release guard.
    pub depth_ref: f64,
}

impl Lip {
    /// The lip of `law` (compliant), with stiffness `k`, damping ratio `zeta` (Kelvin-Voigt),
    /// exponent `n` and dissipation `d` (Hunt-Crossley); `n_ref` (N) a typical normal force.
    pub fn new(law: ContactLaw, k: f64, zeta: f64, n: f64, d: f64, n_ref: f64) -> Lip {
        let (n, damping) = match law {
            ContactLaw::HuntCrossley => (n, d),
            _ => (1.0, zeta),
        };
        Lip { law, k, n, damping, depth_ref: (n_ref / k).powf(1.0 / n) }
    }

    /// Kelvin-Voigt's damping coefficient c = 2 ζ √(k / w_NN) (N s/m) where the tip's inverse
    /// effective mass normal to the glass is `w_nn` (1/kg): the damping ratio of the tip's bounce
    /// on the lip is ζ in every configuration, as for a material whose loss factor (2 ζ) does
    /// not depend on frequency; 0 for Hunt-Crossley.
    #[inline(always)]
    pub fn damper<T: Real>(&self, w_nn: T) -> T {
        match self.law {
            ContactLaw::HuntCrossley => T::c(0.0),
            _ => T::c(2.0 * self.damping * self.k.sqrt()) / w_nn.sqrt(),
        }
    }

    /// The force of the law at penetration `delta` (m) and its rate (m/s), with the tip's inverse
    /// normal mass `w_nn` (1/kg), without the clip at zero, continued smoothly to δ < 0 (an odd
    /// power): the state says whether the tip is in contact, and the release guard
    /// ([`Lip::release`]) where that ends.
    #[inline(always)]
    pub fn force<T: Real>(&self, delta: T, delta_dot: T, w_nn: T) -> T {
        let k = T::c(self.k);
        match self.law {
            ContactLaw::HuntCrossley => k * delta.spow(self.n) * (T::c(1.0) + T::c(self.damping) * delta_dot),
            _ => k * delta + self.damper(w_nn) * delta_dot,
        }
    }

    /// A function that is positive while the lip pushes and crosses zero where the contact ends,
    /// in newtons: the force itself for Kelvin-Voigt; for Hunt-Crossley k δ_ref^(n−1) δ (1 + d δ̇),
    /// which vanishes where N does but crosses zero at δ = 0 with a nonzero rate (N ∝ δ^n does not).
    #[inline(always)]
    pub fn release<T: Real>(&self, delta: T, delta_dot: T, w_nn: T) -> T {
        match self.law {
            ContactLaw::HuntCrossley => {
                let k_lin = T::c(self.k * self.depth_ref.powf(self.n - 1.0));
                k_lin * delta * (T::c(1.0) + T::c(self.damping) * delta_dot)
            }
            _ => self.force(delta, delta_dot, w_nn),
        }
    }

    /// How the lip's surface relaxes once the tip has left it with inverse normal mass `w_nn`:
    /// Kelvin-Voigt's time constant c/k (s), Hunt-Crossley's d (s/m) (see [`Lip::surface`]).
    pub fn relaxation(&self, w_nn: f64) -> f64 {
        match self.law {
            ContactLaw::HuntCrossley => self.damping,
            _ => self.damper(w_nn) / self.k,
        }
    }

    /// The energy its spring stores at penetration δ ≥ 0 (J): k δ^(n+1)/(n+1).
    pub fn potential(&self, delta: f64) -> f64 {
        self.k * delta.max(0.0).powf(self.n + 1.0) / (self.n + 1.0)
    }

    /// The power its damping takes at (δ, δ̇) in contact (W, ≥ 0): c δ̇² or k d δ^n δ̇².
    pub fn dissipation(&self, delta: f64, delta_dot: f64, w_nn: f64) -> f64 {
        match self.law {
            ContactLaw::HuntCrossley => self.k * self.damping * delta.max(0.0).powf(self.n) * delta_dot * delta_dot,
            _ => self.damper(w_nn) * delta_dot * delta_dot,
        }
    }

    /// The rubber's own penetration `since` seconds after the tip left it at penetration `depth`,
    /// with the lip's `relax` at that moment ([`Lip::relaxation`]): with no force on it the law's
    /// surface relaxes by itself, Kelvin-Voigt's as k δ + c δ̇ = 0 (δ e^(−t k/c)), Hunt-Crossley's
    /// as 1 + d δ̇ = 0 (at the speed 1/d, to zero). The tip comes back into contact where it
    /// reaches that surface.
    #[inline(always)]
    pub fn surface<T: Real>(&self, depth: f64, since: T, relax: f64) -> T {
        match self.law {
            ContactLaw::HuntCrossley => {
                let s = T::c(depth) - since / T::c(relax);
                if s.re() > 0.0 { s } else { T::c(0.0) }
            }
            _ if relax > 0.0 => T::c(depth) * (-(since / T::c(relax))).exp(),
            _ => T::c(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::real::Dual;

    fn lips() -> [Lip; 2] {
        [
            Lip::new(ContactLaw::KelvinVoigt, 2e4, 0.15, 1.5, 2.0, 0.2),
            Lip::new(ContactLaw::HuntCrossley, 6e6, 0.15, 1.5, 2.0, 0.2),
        ]
    }

    /// An inverse normal mass of the tip (1/kg).
    const W: f64 = 2.5e4;

    #[test]
    fn the_laws_push_as_written_and_the_release_guard_shares_their_zeros() {
        for lip in lips() {
            // The reference depth carries the reference force.
            assert!((lip.force(lip.depth_ref, 0.0, W) - 0.2).abs() < 1e-12, "{lip:?}");
            for (delta, rate) in [(1e-5, 0.0), (2e-6, 0.3), (3e-6, -0.4), (1e-4, -1e-3)] {
                let n = lip.force(delta, rate, W);
                let expect = match lip.law {
                    ContactLaw::HuntCrossley => lip.k * f64::powf(delta, 1.5) * (1.0 + 2.0 * rate),
                    _ => lip.k * delta + 2.0 * 0.15 * (lip.k / W).sqrt() * rate,
                };
                assert!((n - expect).abs() < 1e-12 * expect.abs().max(1e-9));
                assert_eq!(n > 0.0, lip.release(delta, rate, W) > 0.0);
            }
            // Hunt-Crossley's force leaves zero with zero slope at δ = 0, its release guard does not.
            let at_surface =
                |f: fn(&Lip, Dual, Dual, Dual) -> Dual| f(&lip, Dual::new(0.0, -0.1), Dual::c(-0.1), Dual::c(W)).d;
            assert!(at_surface(Lip::release) < 0.0);
            if lip.law == ContactLaw::HuntCrossley {
                assert_eq!(at_surface(Lip::force), 0.0);
            }
        }
    }

    #[test]
    fn the_surface_relaxes_by_the_law_with_no_force() {
        for lip in lips() {
            let depth = 3e-6;
            let relax = lip.relaxation(W);
            for since in [0.0, 1e-6, 5e-5] {
                let s = Dual::new(lip.surface(depth, since, relax), lip.surface(depth, Dual::new(since, 1.0), relax).d);
                if s.v > 0.0 {
                    // On the surface, the law's force with the surface's own rate is zero.
                    assert!(lip.force(s.v, s.d, W).abs() < 1e-12 * lip.force(depth, 0.0, W), "{lip:?} at {since}");
                }
            }
            assert_eq!(lip.surface(depth, 0.0, relax), depth);
        }
        assert_eq!(lips()[1].surface(3e-6, 1.0, 2.0), 0.0);
    }

    #[test]
    fn laws_are_named_and_compliant_is_kelvin_voigt() {
        for law in ContactLaw::ALL {
            assert_eq!(ContactLaw::parse(law.as_str()), Some(law));
        }
        assert_eq!(ContactLaw::parse("compliant"), Some(ContactLaw::KelvinVoigt));
        assert!(ContactLaw::parse("soft").is_none() && !ContactLaw::Rigid.is_compliant());
        assert!(!ContactLaw::StiffLimit.is_compliant() && ContactLaw::HuntCrossley.is_compliant());
    }
}
