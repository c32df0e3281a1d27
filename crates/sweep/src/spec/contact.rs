//! The `contact` section (the law of the tip on the glass, and the lip's parameters), and the
//! check that every parameter a spec sets, sweeps, searches or samples acts on its runs.
//!
//! A parameter that a run's contact and span never read ([`Params::acts`]: restitution on a
//! compliant lip or where runs stop at the jump, a lip's stiffness on rigid glass) would only
//! split identical runs, so setting it is an error that names the field and where it acts. The
//! command line (`sweep simulate`) refuses the same, in its own words ([`Front`]).

use serde_json::{Map, Value};
use wiper_core::{ContactLaw, PARAMS, Params};

use super::axes::Axis;
use super::read::{SpecResult, check_keys, check_value, err, num};
use crate::error::SweepError;

/// The keys of the object form of `contact`: `law` and the lip's parameters without their
/// `contact_` prefix.
const KEYS: [&str; 5] = ["law", "stiffness", "damping_ratio", "exponent", "dissipation"];

/// The names a contact law may be given by, for messages.
pub fn law_names() -> String {
    let names: Vec<&str> = ContactLaw::ALL.iter().map(|l| l.as_str()).collect();
    format!("{} (compliant: kelvin_voigt)", names.join(", "))
}

/// The law named `s` at `path`, or an error listing the names.
fn law(v: &Value, path: &str) -> SpecResult<ContactLaw> {
    v.as_str()
        .and_then(ContactLaw::parse)
        .ok_or_else(|| SweepError::spec(path, format!("must be one of {}, got {v}", law_names())))
}

/// The `contact` section: a law's name, or `{"law": NAME, "stiffness": ..., "damping_ratio":
/// ..., "exponent": ..., "dissipation": ...}`, into `p` (each value checked against its range);
/// `base` is the spec's `base` section, which must not set the same parameter. Returns the
/// parameters the section set, each with its path.
pub(super) fn parse_contact(
    v: &Value,
    base: Option<&Value>,
    p: &mut Params,
) -> SpecResult<Vec<(&'static str, String)>> {
    let path = "contact";
    let m: &Map<String, Value> = match v {
        Value::String(_) => {
            p.contact = law(v, path)?;
            return Ok(Vec::new());
        }
        Value::Object(m) => m,
        _ => return err(path, format!("must be a law's name ({}) or an object with `law`, got {v}", law_names())),
    };
    check_keys(m, path, &KEYS)?;
    p.contact = law(m.get("law").ok_or_else(|| SweepError::spec("contact.law", "is required"))?, "contact.law")?;
    let in_base = |name: &str| base.and_then(Value::as_object).is_some_and(|b| b.contains_key(name));
    let mut set = Vec::new();
    for key in &KEYS[1..] {
        let Some(x) = m.get(*key) else { continue };
        let at = format!("{path}.{key}");
        let name =
            PARAMS.iter().find(|i| i.name.strip_prefix("contact_") == Some(*key)).expect("a lip's parameter").name;
        if in_base(name) {
            return err(&at, format!("and base.{name} both set {name}: give it once"));
        }
        let x = num(x, &at)?;
        check_value(name, x, &at)?;
        p.set(name, x)?;
        set.push((name, at));
    }
    Ok(set)
}

/// Who is told that a parameter does not act, and how they fix it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Front {
    /// A spec's field.
    Spec,
    /// `sweep simulate`'s flags.
    Cli,
}

impl Front {
    fn runs(self) -> &'static str {
        match self {
            Front::Spec => "this spec's runs have",
            Front::Cli => "this run has",
        }
    }
    fn continue_fix(self) -> &'static str {
        match self {
            Front::Spec => "set span.after_jump to \"continue\"",
            Front::Cli => "add --after-jump continue",
        }
    }
    fn contact_fix(self) -> &'static str {
        match self {
            Front::Spec => "leave it out, or set `contact` to a law it acts on",
            Front::Cli => "leave it out, or give --contact a law it acts on",
        }
    }
}

/// Why the contact of `p` cannot be run with `continued` (whether runs go on after a jump):
/// the stiff limit's rules act only after a lift-off (stopping at the jump, its runs would be
/// those on rigid glass).
pub fn contact_inert(p: &Params, continued: bool, front: Front) -> Option<String> {
    (p.contact != p.acting_contact(continued)).then(|| {
        format!(
            "{} acts only after a lift-off (after_jump continue): stopping at the jump, its runs are those on rigid glass; {}",
            p.contact.as_str(),
            front.continue_fix()
        )
    })
}

/// Why parameter `name` does not act on runs of `p` (`continued`: they go on after a jump),
/// if it does not: where it acts, what the runs have, and the fix.
pub fn inert(p: &Params, name: &str, continued: bool, front: Front) -> Option<String> {
    if p.acts(name, continued) {
        return None;
    }
    let fix = if p.acts(name, true) { front.continue_fix() } else { front.contact_fix() };
    Some(format!(
        "acts {}; {} contact {} and after_jump {}: {fix}",
        Params::acts_where(name).unwrap_or("elsewhere"),
        front.runs(),
        p.acting_contact(continued).as_str(),
        if continued { "continue" } else { "stop" },
    ))
}

/// Every parameter that the spec sweeps (`axes`), samples, sets in `contact` (`in_contact`,
/// with its paths) or sets in `base` away from its default acts on its runs ([`inert`]); and
/// the contact can be run with the span. The error names the first field that does not.
pub(super) fn check_acting(
    base: &Params,
    in_contact: &[(&'static str, String)],
    axes: &[Axis],
    sample: Option<&crate::design::Design>,
    continued: bool,
) -> SpecResult<()> {
    if let Some(why) = contact_inert(base, continued, Front::Spec) {
        return err("contact", why);
    }
    let table1 = Params::table1();
    for info in PARAMS {
        let name = info.name;
        let path = if axes.iter().any(|a| a.name == name) {
            format!("axes.{name}")
        } else if sample.is_some_and(|d| d.params.iter().any(|(n, _)| *n == name)) {
            format!("sample.params.{name}")
        } else if let Some((_, at)) = in_contact.iter().find(|(n, _)| *n == name) {
            at.clone()
        } else if info.get(base) != info.get(&table1) {
            format!("base.{name}")
        } else {
            continue;
        };
        if let Some(why) = inert(base, name, continued, Front::Spec) {
            return err(&path, why);
        }
    }
    Ok(())
}

/// The parameter a boundary search varies acts on its runs.
pub(super) fn check_searched(base: &Params, axis: &str, continued: bool) -> SpecResult<()> {
    match inert(base, axis, continued, Front::Spec) {
        Some(why) => err("boundary.axis", format!("names `{axis}`, which {why}")),
        None => Ok(()),
    }
}
