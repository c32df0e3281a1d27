//! A column: its name, type, unit and meaning, and how it reads and writes a row; the `field!`
//! column of a [`RunRow`] field, and the results version that added each later column.

use wiper_core::{MethodName, OptionInfo, OptionValue, ParamInfo};

use super::cell::Cell;
use super::row::RunRow;
use super::value::{Kind, Value};

/// How a column reads and writes its row.
pub(super) enum Access {
    Param(&'static ParamInfo),
    Option(&'static OptionInfo),
    Field { get: fn(&RunRow) -> Value, set: fn(&mut RunRow, &Value) -> Option<()> },
}

/// A column: name, type, unit and meaning.
pub struct Column {
    pub name: &'static str,
    pub kind: Kind,
    pub unit: &'static str,
    pub doc: &'static str,
    pub nullable: bool,
    pub(super) access: Access,
}

impl Column {
    /// The cell of this column in `row`.
    pub fn value(&self, row: &RunRow) -> Value {
        match &self.access {
            Access::Param(info) => Value::F64(Some(info.get(&row.params))),
            Access::Option(info) => match info.get(&row.options) {
                OptionValue::Method(m) => Value::Str(Some(m.as_str().into())),
                OptionValue::Real(x) => Value::F64(Some(x)),
                OptionValue::MaybeReal(x) => Value::F64(x),
                OptionValue::Count(n) => Value::I64(Some(n as i64)),
            },
            Access::Field { get, .. } => get(row),
        }
    }

    /// The results version that added the column (0: it was there from the start). Files of
    /// earlier versions lack it; see [`ADDED`].
    pub fn since(&self) -> u32 {
        ADDED.iter().find(|(name, _)| *name == self.name).map_or(0, |a| a.1)
    }

    /// Whether the column is derived from others (`origin`, `stroke_jump`): recomputed from the
    /// row, and optional in the files of earlier versions.
    pub fn derived(&self) -> bool {
        matches!(self.name, "origin" | "stroke_jump")
    }

    /// Writes `v` into `row`; `None` if it does not fit the column. Derived columns
    /// (`stroke_jump`) accept any value of their type and are recomputed from the row.
    pub fn set(&self, row: &mut RunRow, v: &Value) -> Option<()> {
        match &self.access {
            Access::Param(info) => row.params.set(info.name, v.f64()?).ok(),
            Access::Option(info) => {
                let v = match (info.default_value(), v) {
                    (OptionValue::Method(_), Value::Str(Some(s))) => OptionValue::Method(MethodName::parse(s)?),
                    (OptionValue::Real(_), Value::F64(Some(x))) => OptionValue::Real(*x),
                    (OptionValue::MaybeReal(_), Value::F64(x)) => OptionValue::MaybeReal(*x),
                    (OptionValue::Count(_), Value::I64(Some(n))) => OptionValue::Count(u64::try_from(*n).ok()?),
                    _ => return None,
                };
                info.set(&mut row.options, v)
            }
            Access::Field { set, .. } => set(row, v),
        }
    }
}

/// A column stored in the field at `$($path).+` of a [`RunRow`].
macro_rules! field {
    ($name:literal, $unit:literal, $doc:literal, $($path:ident).+) => {
        $crate::columns::column::Column {
            name: $name,
            unit: $unit,
            doc: $doc,
            kind: $crate::columns::column::kind_of(|r: &$crate::columns::row::RunRow| &r.$($path).+),
            nullable: $crate::columns::column::nullable_of(|r: &$crate::columns::row::RunRow| &r.$($path).+),
            access: $crate::columns::column::Access::Field {
                get: |r| $crate::columns::cell::Cell::to_value(&r.$($path).+),
                set: |r, v| {
                    r.$($path).+ = $crate::columns::cell::Cell::from_value(v)?;
                    Some(())
                },
            },
        }
    };
}
pub(super) use field;

pub(super) fn kind_of<T: Cell>(_: fn(&RunRow) -> &T) -> Kind {
    T::KIND
}
pub(super) fn nullable_of<T: Cell>(_: fn(&RunRow) -> &T) -> bool {
    T::NULLABLE
}

/// The columns added since row checksums were introduced (results version 11), with the version
/// that added each: `origin` (derived), the solver options that had been kept only in the study
/// (a row of version 12 is completed from its study's options), and the contact with the lip's
/// parameters and the outputs of version 14 (a row of 12 or 13 reads as one on rigid glass).
/// The parts of a version hold only the columns of their version, and their row checksums
/// leave the later ones out, so that the parts of every version verify.
pub const ADDED: &[(&str, u32)] = &[
    ("origin", 12),
    ("h_max", 13),
    ("max_steps", 13),
    ("max_events", 13),
    ("contact_stiffness", 14),
    ("contact_damping_ratio", 14),
    ("contact_exponent", 14),
    ("contact_dissipation", 14),
    ("contact", 14),
    ("max_penetration", 14),
    ("without_collision", 14),
    ("indeterminate", 14),
    ("inconsistent", 14),
];
