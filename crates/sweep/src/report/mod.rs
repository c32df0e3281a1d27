//! What the commands tell people: the text of every report, in one place (`main.rs` prints it,
//! the Python package returns it). The JSON outputs are data, and live with their types.
//!
//! Modules, one a command: `params`, `plan`, `writing` (run, boundary, compact, merge),
//! `status` and `summary`.

mod params;
mod plan;
mod status;
mod summary;
mod writing;

pub use params::params;
pub use plan::{Estimate, plan};
pub use status::status;
pub use summary::summary;
pub use writing::{boundary, compaction, recovery, run};
