//! A cell as a part stores it: read from its Arrow array, and compared with a row's own.

use arrow_array::cast::AsArray;
use arrow_array::types::Int32Type;
use arrow_array::{Array, ArrayRef};

use crate::columns::{Column, Kind, Value};

/// Cell `i` of column `c`, stored as the array `a`; `None` if the array is of another type.
pub fn stored_cell(c: &Column, a: &ArrayRef, i: usize) -> Option<Value> {
    Some(match c.kind {
        Kind::F64 => {
            let a = a.as_primitive_opt::<arrow_array::types::Float64Type>()?;
            Value::F64(a.is_valid(i).then(|| a.value(i)))
        }
        Kind::I64 => {
            let a = a.as_primitive_opt::<arrow_array::types::Int64Type>()?;
            Value::I64(a.is_valid(i).then(|| a.value(i)))
        }
        Kind::Bool => {
            let a = a.as_boolean_opt()?;
            Value::Bool(a.is_valid(i).then(|| a.value(i)))
        }
        Kind::Str => {
            let a = a.as_string_opt::<i32>()?;
            Value::Str(a.is_valid(i).then(|| a.value(i).to_string()))
        }
        // Dictionary-encoded, or plain in parts of results version 11 and before.
        Kind::Cat => match a.as_dictionary_opt::<Int32Type>() {
            Some(a) => {
                let values = a.values().as_string_opt::<i32>()?;
                let key = a.is_valid(i).then(|| a.keys().value(i) as usize);
                match key {
                    Some(k) if k >= values.len() => return None,
                    _ => Value::Str(key.map(|k| values.value(k).to_string())),
                }
            }
            None => {
                let a = a.as_string_opt::<i32>()?;
                Value::Str(a.is_valid(i).then(|| a.value(i).to_string()))
            }
        },
    })
}

/// Whether two cells are the same, reals bit for bit.
pub fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::F64(x), Value::F64(y)) => x.map(f64::to_bits) == y.map(f64::to_bits),
        _ => a == b,
    }
}
