//! A row as a JSON object and back: the journals' lines, the output of `simulate`, and the text
//! that row checksums hash.

use super::column::Column;
use super::registry::columns;
use super::row::RunRow;
use super::value::{Kind, Value};

/// The row as a JSON object, keys in column order; non-finite floats as the strings `NaN`,
/// `inf`, `-inf` (JSON has no such numbers).
pub fn to_json(row: &RunRow) -> serde_json::Value {
    json_of(row, |_| true)
}

/// [`to_json`] of the columns `keep` selects.
pub(super) fn json_of(row: &RunRow, keep: impl Fn(&Column) -> bool) -> serde_json::Value {
    use serde_json::Value as Json;
    let mut m = serde_json::Map::new();
    for c in columns().iter().filter(|c| keep(c)) {
        let j = match c.value(row) {
            Value::F64(Some(x)) if x.is_finite() => serde_json::json!(x),
            Value::F64(Some(x)) => Json::String(non_finite_name(x).into()),
            Value::I64(Some(x)) => serde_json::json!(x),
            Value::Bool(Some(x)) => Json::Bool(x),
            Value::Str(Some(x)) => Json::String(x),
            Value::F64(None) | Value::I64(None) | Value::Bool(None) | Value::Str(None) => Json::Null,
        };
        m.insert(c.name.to_string(), j);
    }
    Json::Object(m)
}

fn non_finite_name(x: f64) -> &'static str {
    if x.is_nan() {
        "NaN"
    } else if x > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// The row of a JSON object written by [`to_json`]; the name of the first column that is missing
/// or does not fit, if any.
/// `version` is the results version of the text (a journal's dataset's): the columns added
/// after it, and derived ones, may be absent.
pub fn from_json(j: &serde_json::Value, version: u32) -> Result<RunRow, String> {
    use serde_json::Value as Json;
    let m = j.as_object().ok_or("not a JSON object")?;
    let mut row = RunRow::blank();
    for c in columns() {
        let v = match m.get(c.name) {
            Some(v) => v,
            None if c.derived() || c.since() > version => continue,
            None => return Err(format!("column {} is missing", c.name)),
        };
        let cell = match (c.kind, v) {
            (Kind::F64, Json::Null) => Some(Value::F64(None)),
            (Kind::I64, Json::Null) => Some(Value::I64(None)),
            (Kind::Bool, Json::Null) => Some(Value::Bool(None)),
            (Kind::Str | Kind::Cat, Json::Null) => Some(Value::Str(None)),
            (Kind::F64, Json::String(s)) => match s.as_str() {
                "NaN" => Some(f64::NAN),
                "inf" => Some(f64::INFINITY),
                "-inf" => Some(f64::NEG_INFINITY),
                _ => None,
            }
            .map(|x| Value::F64(Some(x))),
            (Kind::F64, x) => x.as_f64().map(|x| Value::F64(Some(x))),
            (Kind::I64, x) => x.as_i64().map(|x| Value::I64(Some(x))),
            (Kind::Bool, x) => x.as_bool().map(|x| Value::Bool(Some(x))),
            (Kind::Str | Kind::Cat, x) => x.as_str().map(|x| Value::Str(Some(x.to_string()))),
        };
        // The setters refuse a null where the field has no null.
        if cell.and_then(|cell| c.set(&mut row, &cell)).is_none() {
            return Err(format!("column {} = {v} does not fit", c.name));
        }
    }
    Ok(row)
}
