//! A column's physical type and one cell's value.

/// Physical type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    F64,
    I64,
    Bool,
    Str,
    /// A string from a small fixed set (status, method, …), stored dictionary-encoded: a
    /// categorical column in pandas and polars.
    Cat,
}

/// One cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    F64(Option<f64>),
    I64(Option<i64>),
    Bool(Option<bool>),
    Str(Option<String>),
}

impl Value {
    pub fn f64(&self) -> Option<f64> {
        if let Value::F64(v) = self { *v } else { None }
    }
    pub fn i64(&self) -> Option<i64> {
        if let Value::I64(v) = self { *v } else { None }
    }
    pub fn bool(&self) -> Option<bool> {
        if let Value::Bool(v) = self { *v } else { None }
    }
    pub fn str(&self) -> Option<&str> {
        if let Value::Str(v) = self { v.as_deref() } else { None }
    }
}
