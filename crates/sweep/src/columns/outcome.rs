//! The columns of a run's outcome: its span, status and failure, the jump and where it happened,
//! the normal force, the angles, the stick-slip and contact counts and the solver's checks; and
//! the integrator's effort.

use super::column::{Access, Column, field};
use super::value::{Kind, Value};

/// N-valued metrics are NaN in the summary when the run never got a normal force; null here.
fn nan_null(v: f64) -> Value {
    Value::F64(v.is_finite().then_some(v))
}

/// A float column that stores a summary value, NaN as null.
macro_rules! nan_field {
    ($name:literal, $unit:literal, $doc:literal, $field:ident) => {
        Column {
            name: $name,
            unit: $unit,
            doc: $doc,
            kind: Kind::F64,
            nullable: true,
            access: Access::Field {
                get: |r| nan_null(r.summary.$field),
                set: |r, v| {
                    let Value::F64(x) = v else { return None };
                    r.summary.$field = x.unwrap_or(f64::NAN);
                    Some(())
                },
            },
        }
    };
}

/// From `t_end` to `max_event_residual`.
pub(super) fn outcome() -> Vec<Column> {
    vec![
        field!("t_end", "s", "end of the simulated span", summary.t_end),
        field!(
            "after_jump",
            "",
            "what the run did after the first lift-off: stop (the paper's mode) or continue (flight, landing, chatter)",
            after_jump
        ),
        field!("status", "", "no_jump, jumped or failed", summary.status),
        Column {
            name: "jumped",
            kind: Kind::Bool,
            unit: "",
            doc: "whether N reached 0 within the span",
            nullable: false,
            // Derived from `status`.
            access: Access::Field { get: |r| Value::Bool(Some(r.summary.jumped())), set: |_, v| v.bool().map(|_| ()) },
        },
        field!("error", "", "why the run failed (null unless failed)", summary.error),
        field!("error_kind", "", "kind of failure (null unless failed)", summary.error_kind),
        field!("t_reached", "s", "time reached: t_end, t_jump, or the time of failure", summary.t_reached),
        field!("t_jump", "s", "time at which N = 0 (null without a jump)", summary.t_jump),
        field!("y_jump", "m", "holder position a(1 - cos ωt) at the jump, 0..2a", summary.y_jump),
        Column {
            name: "stroke_jump",
            kind: Kind::F64,
            unit: "1",
            doc: "y_jump / (2a): where in the stroke the jump happens",
            nullable: true,
            // Derived from `y_jump` and `amplitude`.
            access: Access::Field {
                get: |r| Value::F64(r.summary.y_jump.map(|y| y / (2.0 * r.params.amplitude))),
                set: |_, v| matches!(v, Value::F64(_)).then_some(()),
            },
        },
        field!("dir_jump", "", "holder travel at the jump: +1 outbound, -1 return", summary.dir_jump),
        field!("theta_jump_deg", "deg", "θ at the jump", summary.theta_jump_deg),
        field!("phi_jump_deg", "deg", "φ at the jump", summary.phi_jump_deg),
        field!(
            "theta0_jump_deg",
            "deg",
            "attack angle θ0 at the jump (θ0 unless theta0_swing_deg ≠ 0)",
            summary.theta0_jump_deg
        ),
        nan_field!(
            "n_initial",
            "N",
            "normal force at t = 0, stuck at rest, with the holder's starting acceleration",
            n_initial
        ),
        nan_field!("n_min", "N", "smallest N over step ends and events", n_min),
        nan_field!("n_max", "N", "largest N over step ends and events", n_max),
        field!(
            "jump_margin",
            "N",
            "without a jump, the smallest N over the run (> 0); with one, the smallest N were the blade held on the glass without friction (< 0); continuous through an onset; null if the run failed",
            summary.jump_margin
        ),
        field!("max_abs_theta_deg", "deg", "largest |θ|", summary.max_abs_theta_deg),
        field!("max_abs_phi_deg", "deg", "largest |φ|", summary.max_abs_phi_deg),
        field!("slip_to_stick", "", "slip→stick transitions", summary.slip_to_stick),
        field!("stick_to_slip", "", "stick→slip transitions", summary.stick_to_slip),
        field!("slip_reversals", "", "slip reversals at v̇3 = 0 where stick cannot hold", summary.slip_reversals),
        field!("contact_on", "", "shoulder-contact onsets", summary.contact_on),
        field!("contact_off", "", "shoulder-contact releases", summary.contact_off),
        field!("stick_fraction", "1", "fraction of t_reached spent in stick", summary.stick_fraction),
        field!("max_stick_drift", "m", "largest |v3 - α| in stick (Baumgarte drift)", summary.max_stick_drift),
        field!(
            "max_penetration",
            "m",
            "largest penetration of the tip into a compliant lip (the trace's -gap); null on rigid glass",
            summary.max_penetration
        ),
        field!("max_event_residual", "1", "largest |R|/scale at located events", summary.max_event_residual),
    ]
}

/// The integrator's effort: steps and evaluations.
pub(super) fn effort() -> Vec<Column> {
    vec![
        field!("steps_accepted", "", "accepted integrator steps", summary.steps_accepted),
        field!("steps_rejected", "", "rejected integrator steps", summary.steps_rejected),
        field!("rhs_evals", "", "right-hand-side evaluations", summary.rhs_evals),
        field!("dual_evals", "", "evaluations with a time derivative (event functions)", summary.dual_evals),
    ]
}
