//! wiper-core: the two-link wiper-blade model of "Dynamic Analysis of a Wiper Blade in
//! Consideration of Attack Angle and Clarification of the Jumping Phenomenon", solved with an
//! adaptive Runge-Kutta pair (Tsitouras 5(4) by default) and exact (slack-variable) location of every state
//! transition. Pure and deterministic: no I/O, no threads. See `MODEL.md` for the equations as
//! implemented and every deviation from the print.

pub mod detect;
pub mod equilibrium;
pub mod error;
pub mod events;
pub mod flight;
pub mod flow;
pub mod friction;
pub mod integrate;
pub mod linalg;
pub mod locate;
pub mod margin;
pub mod mode;
pub mod model;
pub mod options;
pub mod params;
pub mod profile;
pub mod real;
pub mod record;
pub mod recorder;
pub mod regime;
pub mod simulate;
pub mod summary;
pub mod switching;

pub use error::{ErrorKind, ParamError, SolveError};
pub use mode::{Contact, Mode, Tip};
pub use options::{AfterJump, MethodName, SolverOptions, Span};
pub use params::{PARAMS, ParamInfo, Params, RELATED, Range, closest_name, param_info};
pub use profile::Profile;
pub use record::{Event, EventKind, Run, TracePoint};
pub use recorder::{Observer, StepView, TraceSink};
pub use simulate::{Start, simulate, simulate_from, simulate_observed, simulate_streamed};
pub use summary::{FlightSummary, Status, Summary};

/// The version of the results: bumped whenever a change alters any value a run produces, bit
/// for bit (`tests/results_version.rs` fails until it is), or the types of the stored row (so
/// that no dataset mixes two schemas). It is part of every run id, and a dataset refuses runs
/// of another version. 12: the values of 11, with the enum-like columns dictionary-encoded.
pub const RESULTS_VERSION: u32 = 12;
