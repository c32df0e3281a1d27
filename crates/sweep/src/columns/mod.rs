//! The result schema, defined once: one row per run with its id, every parameter, the solver
//! options and every summary metric, each column reading and writing a field of a [`RunRow`].
//!
//! So the Parquet writer and reader, the journals, the JSON output of `simulate` and the column
//! table of docs/output.md all come from [`columns`], and no code indexes a row by position.
//!
//! Modules: `row` (the typed row), `value` and `cell` (cell values and the field types stored in
//! them), `column` (a column and how it accesses its row), the groups of columns (`identity`:
//! id, parameters, solver options; `outcome`; `flight`), `registry` (all columns, in order),
//! `json` (a row as JSON and back) and `digest` (the row checksum of a part).

mod cell;
mod column;
mod digest;
mod flight;
mod identity;
mod json;
mod outcome;
mod registry;
mod row;
mod value;

pub use column::{ADDED, Column};
pub use digest::Digest;
pub use identity::SEARCH_INDEX;
pub use json::{from_json, to_json};
pub use registry::{column, columns};
pub use row::RunRow;
pub use value::{Kind, Value};

#[cfg(test)]
mod tests;
