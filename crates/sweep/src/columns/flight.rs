//! The flight metrics of a run continued after a lift-off (null with `after_jump: stop`).

use wiper_core::FlightSummary;

use super::cell::Cell;
use super::column::{Access, Column};
use super::row::RunRow;
use super::value::{Kind, Value};

/// A column of the field `$field` of the summary's [`FlightSummary`] (null with `after_jump:
/// stop`), read and written as its [`Cell`] type.
macro_rules! flight {
    ($name:literal, $unit:literal, $doc:literal, $field:ident) => {
        Column {
            name: $name,
            unit: $unit,
            doc: $doc,
            kind: kind_in(|f: &FlightSummary| &f.$field),
            nullable: true,
            access: Access::Field { get: |r| get(r, |f| &f.$field), set: |r, v| put(r, v, |f| &mut f.$field) },
        }
    };
}

fn kind_in<T: Cell>(_: fn(&FlightSummary) -> &T) -> Kind {
    T::KIND
}

/// The cell of the flight metric `field` of `r`: null without flight metrics.
fn get<T: Cell>(r: &RunRow, field: fn(&FlightSummary) -> &T) -> Value {
    r.summary.flight.as_ref().map_or(null_of(T::KIND), |f| field(f).to_value())
}

/// Writes a non-null `v` into the flight metric `field` of `r` (a null leaves the row as it is).
fn put<T: Cell>(r: &mut RunRow, v: &Value, field: fn(&mut FlightSummary) -> &mut T) -> Option<()> {
    if is_null(v) {
        return Some(());
    }
    let f = field(r.summary.flight.get_or_insert_with(FlightSummary::default));
    *f = T::from_value(v)?;
    Some(())
}

fn null_of(kind: Kind) -> Value {
    match kind {
        Kind::F64 => Value::F64(None),
        Kind::I64 => Value::I64(None),
        Kind::Bool => Value::Bool(None),
        Kind::Str | Kind::Cat => Value::Str(None),
    }
}

fn is_null(v: &Value) -> bool {
    matches!(v, Value::F64(None) | Value::I64(None) | Value::Bool(None) | Value::Str(None))
}

/// From `lift_offs` to `inconsistent`.
pub(super) fn flight() -> Vec<Column> {
    vec![
        flight!(
            "lift_offs",
            "",
            "times the tip left the glass (at N = 0, or at once after an impact); null with after_jump stop",
            lift_offs
        ),
        flight!(
            "bounces",
            "",
            "impacts after which the tip left the glass at once (a rebound, or a free tip accelerating away)",
            bounces
        ),
        flight!("airborne_time", "s", "time spent off the glass", airborne_time),
        flight!("airborne_fraction", "1", "airborne_time / t_reached", airborne_fraction),
        flight!("max_gap", "m", "largest gap between tip and glass (0 without a flight)", max_gap),
        flight!(
            "max_landing_speed",
            "m/s",
            "largest normal speed of the tip at an impact (null without one)",
            max_landing_speed
        ),
        flight!(
            "t_last_landing",
            "s",
            "when the tip last landed to stay on the glass (null if it never did)",
            t_last_landing
        ),
        flight!(
            "chatter_rate",
            "1/s",
            "lift-offs per second over the episodes in which they repeat (less than period/20 apart); null without one",
            chatter_rate
        ),
        flight!(
            "ends_in_contact",
            "",
            "whether the tip is on the glass at t_reached (null if the run failed)",
            ends_in_contact
        ),
        flight!(
            "without_collision",
            "",
            "impacts without collision: impulses that the stiff limit of a lip gives a sliding tip rigid glass cannot hold (only with contact stiff_limit; MODEL.md, \"What the stiff limit decides\")",
            without_collision
        ),
        flight!(
            "indeterminate",
            "",
            "decisions of rigid glass after a lift-off (a landing's outcome, a lift-off) at which both contact and flight were consistent",
            indeterminate
        ),
        flight!(
            "inconsistent",
            "",
            "decisions of rigid glass after a lift-off at which neither contact nor flight was consistent",
            inconsistent
        ),
    ]
}
