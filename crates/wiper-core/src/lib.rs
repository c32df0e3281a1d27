//! wiper-core: the two-link wiper-blade model of "Dynamic Analysis of a Wiper Blade in
//! Consideration of Attack Angle and Clarification of the Jumping Phenomenon", solved with an
//! adaptive Runge-Kutta pair (Tsitouras 5(4) by default) and exact (slack-variable) location of every state
//! transition. Pure and deterministic: no I/O, no threads. See `MODEL.md` for the equations as
//! implemented and every deviation from the print.
//!
//! The crate is in folders by concern, each depending only on those before it: `numeric`
//! (scalars, solves, the cubic Hermite), `model` (parameters and the equations), `contact` (what
//! happens where tip meets glass), `integrate` (the Runge-Kutta pairs and their step loop),
//! `events` (event functions, detection, location), `output` (what a run records) and
//! `simulate` (the run itself). `scripts/check_imports.py` checks that no import goes the other
//! way or in a circle.

#![warn(missing_docs)]

// The front door: the re-exports below and [`params`]. The modules behind it are private.
mod error;
mod output;
mod simulate;

// Machinery that the benches, examples and tests measure directly: public, but not part of the
// documented API.
#[doc(hidden)]
pub mod contact;
#[doc(hidden)]
pub mod events;
#[doc(hidden)]
pub mod integrate;
#[doc(hidden)]
pub mod model;
#[doc(hidden)]
pub mod numeric;

pub use error::{ErrorKind, ParamError, SolveError};
pub use model::lip::ContactLaw;
pub use model::mode::{Contact, Mode, Tip};
pub use model::params;
pub use model::params::{PARAMS, ParamInfo, Params, RELATED, Range, closest_name, param_info};
pub use model::profile::Profile;
pub use output::record::{Event, EventKind, Run, TracePoint};
pub use output::recorder::{Observer, StepView, TraceSink};
pub use output::summary::{FlightSummary, Status, Summary};
pub use simulate::options::{
    AfterJump, MethodName, OPTIONS, OptionInfo, OptionValue, SolverOptions, Span, option_info,
};
pub use simulate::{Start, simulate, simulate_from, simulate_observed, simulate_streamed};

/// The version of the results: bumped whenever a change alters any value a run produces, bit
/// for bit (`tests/results_version.rs` fails until it is), or the types of the stored row (so
/// that no dataset mixes two schemas). It is part of every run id, and a dataset refuses runs
/// of another version. 12: the values of 11, with the enum-like columns dictionary-encoded and
/// the derived column `origin`. 13: the values of 12, with every solver option a column
/// (`h_max`, `max_steps`, `max_events` had been kept only in the study). 14: the values of 13
/// on rigid glass, with the contact a run chooses (`contact` and the lip's parameters), the
/// largest penetration and the decisions after a lift-off as columns.
pub const RESULTS_VERSION: u32 = 14;
