//! The Rust field types a column stores, each with its column type and its conversion to and
//! from a cell.

use wiper_core::{AfterJump, ErrorKind, Status};

use super::value::{Kind, Value};
use crate::id::RunId;

/// A Rust field type stored in a column.
pub(super) trait Cell: Sized {
    const KIND: Kind;
    const NULLABLE: bool;
    fn to_value(&self) -> Value;
    /// `None` when the value does not fit the field (wrong type, null in a non-null column).
    fn from_value(v: &Value) -> Option<Self>;
}

impl Cell for f64 {
    const KIND: Kind = Kind::F64;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::F64(Some(*self))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.f64()
    }
}
impl Cell for Option<f64> {
    const KIND: Kind = Kind::F64;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::F64(*self)
    }
    fn from_value(v: &Value) -> Option<Self> {
        matches!(v, Value::F64(_)).then(|| v.f64())
    }
}
impl Cell for u64 {
    const KIND: Kind = Kind::I64;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::I64(Some(*self as i64))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.i64().and_then(|x| u64::try_from(x).ok())
    }
}
impl Cell for Option<i8> {
    const KIND: Kind = Kind::I64;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::I64(self.map(i64::from))
    }
    fn from_value(v: &Value) -> Option<Self> {
        match v {
            Value::I64(None) => Some(None),
            Value::I64(Some(x)) => i8::try_from(*x).ok().map(Some),
            _ => None,
        }
    }
}
impl Cell for String {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.clone()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.str().map(str::to_string)
    }
}
impl Cell for Option<String> {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::Str(self.clone())
    }
    fn from_value(v: &Value) -> Option<Self> {
        matches!(v, Value::Str(_)).then(|| v.str().map(str::to_string))
    }
}
impl Cell for RunId {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.to_string()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.str()?.parse().ok()
    }
}
/// The attack-angle table as JSON text, `[[s, Δθ0], ...]`; null without one.
impl Cell for wiper_core::Profile {
    const KIND: Kind = Kind::Str;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::Str((!self.is_none()).then(|| serde_json::to_string(self.points()).expect("numbers")))
    }
    fn from_value(v: &Value) -> Option<Self> {
        match v {
            Value::Str(None) => Some(wiper_core::Profile::none()),
            Value::Str(Some(s)) => wiper_core::Profile::new(&serde_json::from_str::<Vec<(f64, f64)>>(s).ok()?).ok(),
            _ => None,
        }
    }
}
impl Cell for Status {
    const KIND: Kind = Kind::Cat;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.as_str().into()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        Status::parse(v.str()?)
    }
}
impl Cell for AfterJump {
    const KIND: Kind = Kind::Cat;
    const NULLABLE: bool = false;
    fn to_value(&self) -> Value {
        Value::Str(Some(self.as_str().into()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        AfterJump::parse(v.str()?)
    }
}
impl Cell for Option<ErrorKind> {
    const KIND: Kind = Kind::Cat;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::Str(self.map(|k| k.as_str().to_string()))
    }
    fn from_value(v: &Value) -> Option<Self> {
        match v {
            Value::Str(None) => Some(None),
            Value::Str(Some(s)) => ErrorKind::parse(s).map(Some),
            _ => None,
        }
    }
}
impl Cell for Option<bool> {
    const KIND: Kind = Kind::Bool;
    const NULLABLE: bool = true;
    fn to_value(&self) -> Value {
        Value::Bool(*self)
    }
    fn from_value(v: &Value) -> Option<Self> {
        matches!(v, Value::Bool(_)).then(|| v.bool())
    }
}
