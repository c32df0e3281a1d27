//! wiper-core: the two-link wiper-blade model of "Dynamic Analysis of a Wiper Blade in
//! Consideration of Attack Angle and Clarification of the Jumping Phenomenon", solved with an
//! adaptive Runge-Kutta pair (Tsitouras 5(4) by default) and exact (slack-variable) location of every state
//! transition. Pure and deterministic: no I/O, no threads. See `MODEL.md` for the equations as
//! implemented and every deviation from the print.

#![warn(missing_docs)]

// The front door: the re-exports below and [`params`]. The modules behind it are private.
mod detect;
mod error;
mod flight;
mod flow;
mod guard;
mod hermite;
mod locate;
mod margin;
mod mode;
mod observer;
mod options;
pub mod params;
mod profile;
mod record;
mod regime;
mod simulate;
mod summary;
mod switching;

// Machinery that the benches, examples and tests measure directly: public, but not part of the
// documented API.
#[doc(hidden)]
pub mod equilibrium;
#[doc(hidden)]
pub mod events;
#[doc(hidden)]
pub mod friction;
#[doc(hidden)]
pub mod integrate;
#[doc(hidden)]
pub mod linalg;
#[doc(hidden)]
pub mod model;
#[doc(hidden)]
pub mod real;

pub use error::{ErrorKind, ParamError, SolveError};
pub use mode::{Contact, Mode, Tip};
pub use observer::{Observer, StepView, TraceSink};
pub use options::{AfterJump, MethodName, OPTIONS, OptionInfo, OptionValue, SolverOptions, Span, option_info};
pub use params::{PARAMS, ParamInfo, Params, RELATED, Range, closest_name, param_info};
pub use profile::Profile;
pub use record::{Event, EventKind, Run, TracePoint};
pub use simulate::{Start, simulate, simulate_from, simulate_observed, simulate_streamed};
pub use summary::{FlightSummary, Status, Summary};

/// The version of the results: bumped whenever a change alters any value a run produces, bit
/// for bit (`tests/results_version.rs` fails until it is), or the types of the stored row (so
/// that no dataset mixes two schemas). It is part of every run id, and a dataset refuses runs
/// of another version. 12: the values of 11, with the enum-like columns dictionary-encoded and
/// the derived column `origin`. 13: the values of 12, with every solver option a column
/// (`h_max`, `max_steps`, `max_events` had been kept only in the study).
pub const RESULTS_VERSION: u32 = 13;
