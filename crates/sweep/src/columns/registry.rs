//! The column registry: every column in order (identity, parameters, solver options, outcome,
//! flight metrics, effort), built once from the groups; and lookup by name.

use std::sync::OnceLock;

use super::column::Column;
use super::flight::flight;
use super::identity::{identity, options, parameters};
use super::outcome::{effort, outcome};

fn build() -> Vec<Column> {
    [identity(), parameters(), options(), outcome(), flight(), effort()].into_iter().flatten().collect()
}

/// All columns, in order: identity, parameters, solver options, outcome, metrics.
pub fn columns() -> &'static [Column] {
    static COLUMNS: OnceLock<Vec<Column>> = OnceLock::new();
    COLUMNS.get_or_init(build)
}

/// The column named `name`.
pub fn column(name: &str) -> Option<&'static Column> {
    columns().iter().find(|c| c.name == name)
}
