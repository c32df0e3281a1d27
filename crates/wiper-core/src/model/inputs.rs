//! Which parameters are inputs of a run: a parameter that a run's contact and span never read
//! (restitution on a compliant lip, a lip's stiffness on rigid glass) is no input of it, so that
//! run ids, study diffs and checks of a spec leave it out.

use super::lip::ContactLaw;
use super::params::Params;

impl Params {
    /// The contact as it acts on a run that continues after a jump (`continued`) or not: the
    /// stiff limit's rules act only after a lift-off, so a run that stops at the jump is one on
    /// rigid glass.
    pub fn acting_contact(&self, continued: bool) -> ContactLaw {
        match self.contact {
            ContactLaw::StiffLimit if !continued => ContactLaw::Rigid,
            law => law,
        }
    }

    /// Whether parameter `name` is an input of a run of these parameters (`continued`: after a
    /// jump it goes on): `restitution` on rigid glass after a lift-off; `contact_stiffness` on
    /// a compliant lip; `contact_damping_ratio` on a Kelvin-Voigt lip and in the stiff limit's
    /// rules; `contact_exponent` and `contact_dissipation` on a Hunt-Crossley lip; every other
    /// parameter always.
    pub fn acts(&self, name: &str, continued: bool) -> bool {
        let law = self.acting_contact(continued);
        match name {
            "restitution" => continued && law == ContactLaw::Rigid,
            "contact_stiffness" => law.is_compliant(),
            "contact_damping_ratio" => matches!(law, ContactLaw::KelvinVoigt | ContactLaw::StiffLimit),
            "contact_exponent" | "contact_dissipation" => law == ContactLaw::HuntCrossley,
            _ => true,
        }
    }

    /// Where parameter `name` acts, for messages about one set where it does not.
    pub fn acts_where(name: &str) -> Option<&'static str> {
        Some(match name {
            "restitution" => "only on rigid glass (contact rigid) after a lift-off (after_jump continue)",
            "contact_stiffness" => "only on a compliant lip (contact kelvin_voigt or hunt_crossley)",
            "contact_damping_ratio" => {
                "only on a Kelvin-Voigt lip (contact kelvin_voigt) or in the stiff limit's rules (contact stiff_limit, after_jump continue)"
            }
            "contact_exponent" | "contact_dissipation" => "only on a Hunt-Crossley lip (contact hunt_crossley)",
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PARAMS;

    #[test]
    fn each_contact_reads_its_own_parameters() {
        let mut p = Params::table1();
        let reads = |p: &Params, continued| {
            PARAMS
                .iter()
                .filter(|i| i.name.starts_with("contact_") || i.name == "restitution")
                .filter(|i| p.acts(i.name, continued))
                .map(|i| i.name)
                .collect::<Vec<_>>()
        };
        assert_eq!(reads(&p, false), Vec::<&str>::new());
        assert_eq!(reads(&p, true), ["restitution"]);
        p.contact = ContactLaw::StiffLimit;
        assert_eq!((p.acting_contact(false), reads(&p, false)), (ContactLaw::Rigid, vec![]));
        assert_eq!(reads(&p, true), ["contact_damping_ratio"]);
        p.contact = ContactLaw::KelvinVoigt;
        assert_eq!(reads(&p, false), ["contact_stiffness", "contact_damping_ratio"]);
        p.contact = ContactLaw::HuntCrossley;
        assert_eq!(reads(&p, true), ["contact_stiffness", "contact_exponent", "contact_dissipation"]);
        assert!(PARAMS.iter().all(|i| p.acts(i.name, true) || Params::acts_where(i.name).is_some()));
    }
}
