//! The commands, as the command line (`src/main.rs`) and the Python package (`crates/wiper-py`)
//! both run them: each from what a front end is given to what it tells, with its exit status.
//!
//! Each takes what a front end is given (a spec's path, the flags of `sweep simulate`, a
//! dataset's directory) and returns what it tells, a report or JSON, with its exit status. A
//! front end parses its arguments, prints or returns the text, and maps the errors.
//!
//! Modules: `simulate`, `plan`, `write` (`run`, `boundary`), `inspect` (`status`, `summary`,
//! `report`, `params`), `maintain` (`compact`, `merge`), and `output` (what a command tells).

mod inspect;
mod maintain;
mod output;
mod plan;
mod simulate;
mod write;

pub use inspect::{dataset_status, params, report, status, summary};
pub use maintain::{compact, merge, rebuild_study};
pub use output::{Output, Told};
pub use plan::plan;
pub use simulate::{Simulate, TraceTable, simulate, simulate_traced, solver_options, span};
pub use write::{MAX_JOBS, Request, boundary, default_out, parse_jobs, run};
