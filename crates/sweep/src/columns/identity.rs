//! The columns that say which run a row is: its id, its place in its plan and where it comes
//! from, every parameter, the contact, the attack-angle profile and every solver option.

use wiper_core::{AfterJump, ContactLaw, OPTIONS, OptionValue, PARAMS};

use super::column::{Access, Column, field};
use super::value::{Kind, Value};

/// The first `run_index` of the runs a boundary search adds beyond its plan (coarse points off
/// the grid, continuation steps, bisection): their `origin` is `search`.
pub const SEARCH_INDEX: u64 = 1 << 40;

/// `run_id`, `run_index` and `origin`.
pub(super) fn identity() -> Vec<Column> {
    vec![
        field!("run_id", "", "stable hash of parameters, solver options, span and results version", run_id),
        field!(
            "run_index",
            "",
            "position of the run in its plan; the runs a boundary search adds count from 2^40",
            index
        ),
        Column {
            name: "origin",
            kind: Kind::Cat,
            unit: "",
            doc: "where the run comes from: `plan` (a point of the spec's grid or sample) or `search` (a run a boundary search added: coarse points off the grid, continuation steps, bisection)",
            nullable: false,
            // Derived from `run_index`.
            access: Access::Field {
                get: |r| Value::Str(Some(if r.index >= SEARCH_INDEX { "search" } else { "plan" }.into())),
                set: |_, v| matches!(v, Value::Str(Some(_))).then_some(()),
            },
        },
    ]
}

/// Every parameter, the contact, then the attack angle's profile.
pub(super) fn parameters() -> Vec<Column> {
    let mut c: Vec<Column> = PARAMS
        .iter()
        .map(|p| Column {
            name: p.name,
            kind: Kind::F64,
            unit: p.unit,
            doc: p.doc,
            nullable: false,
            access: Access::Param(p),
        })
        .collect();
    c.push(Column {
        name: "contact",
        kind: Kind::Cat,
        unit: "",
        doc: "the contact of tip and glass as it acts on the run: rigid (the paper's rigid glass, the default), stiff_limit (rigid glass whose impacts follow the stiff limit of a lip; after_jump continue only), kelvin_voigt or hunt_crossley (a compliant lip, which the contact_* parameters set; MODEL.md, \"A compliant lip\")",
        nullable: false,
        // The stiff limit acts only after a lift-off: a run that stops at the jump is one on
        // rigid glass, and has its id.
        access: Access::Field {
            get: |r| Value::Str(Some(r.params.acting_contact(r.after_jump == AfterJump::Continue).as_str().into())),
            set: |r, v| {
                r.params.contact = ContactLaw::parse(v.str()?)?;
                Some(())
            },
        },
    });
    c.push(field!(
        "theta0_profile",
        "deg",
        "the attack angle's tabulated shape along the stroke, [[s = y/(2a), Δθ0], ...] as JSON; null without one",
        params.profile
    ));
    c
}

/// Every solver option.
pub(super) fn options() -> Vec<Column> {
    OPTIONS
        .iter()
        .map(|o| Column {
            name: o.name,
            kind: match o.default_value() {
                OptionValue::Method(_) => Kind::Cat,
                OptionValue::Real(_) | OptionValue::MaybeReal(_) => Kind::F64,
                OptionValue::Count(_) => Kind::I64,
            },
            unit: o.unit,
            doc: o.doc,
            nullable: matches!(o.default_value(), OptionValue::MaybeReal(_)),
            access: Access::Option(o),
        })
        .collect()
}
