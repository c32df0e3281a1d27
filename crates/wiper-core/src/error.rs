//! Errors of the model crate: bad input ([`ParamError`]) and numerical failure of a run
//! ([`SolveError`]), each carrying where it happened.

use crate::model::mode::Mode;
use thiserror::Error;

/// Invalid parameters or solver options; the message names the field and its allowed range.
#[derive(Debug, Error, Clone, PartialEq)]
#[allow(missing_docs)] // the fields: each message names them
pub enum ParamError {
    /// A name that is no parameter, with the closest that is.
    #[error("unknown parameter `{name}`{}", suggestion.as_ref().map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default())]
    Unknown { name: String, suggestion: Option<String> },
    /// A value outside the parameter's range; `hint` names a likely slip of units.
    #[error("parameter `{name}` = {value} is outside its allowed range {range} {unit}{hint}")]
    OutOfRange { name: &'static str, value: f64, range: String, unit: &'static str, hint: String },
    /// A value that breaks a relation between parameters.
    #[error("parameter `{name}` = {value} must lie in {range}: {why}")]
    Relation { name: &'static str, value: f64, range: String, why: &'static str },
    /// An attack-angle table that is not a valid profile.
    #[error("attack-angle profile: {why}")]
    Profile { why: String },
    /// A solver option outside its range.
    #[error("solver option `{name}` = {value} is outside its allowed range {range}")]
    Option { name: &'static str, value: f64, range: &'static str },
}

impl ParamError {
    /// `value` of `name` outside `range`; where a length fits once read as millimetres
    /// (`fits_in_mm`), the message says so.
    pub(crate) fn out_of_range(
        name: &'static str,
        value: f64,
        range: String,
        unit: &'static str,
        fits_in_mm: bool,
    ) -> Self {
        let hint = if unit == "m" && fits_in_mm {
            format!(" (lengths are in metres: {value} mm is {:e} m)", value * 1e-3)
        } else {
            String::new()
        };
        ParamError::OutOfRange { name, value, range, unit, hint }
    }
}

/// A run that could not be completed numerically.
#[derive(Debug, Error, Clone, PartialEq)]
#[allow(missing_docs)] // the fields: each message names them
pub enum SolveError {
    /// The step size fell below what the time resolves.
    #[error("step size underflow at t = {t} s in state {mode}: h = {h:e} s")]
    StepSizeTooSmall { t: f64, h: f64, mode: Mode },
    /// A linear system of the model had no unique solution.
    #[error("singular {what} system at t = {t} s in state {mode}")]
    Singular { t: f64, mode: Mode, what: &'static str },
    /// The state became infinite or NaN.
    #[error("non-finite state at t = {t} s in state {mode}")]
    NonFinite { t: f64, mode: Mode },
    /// More steps than `max_steps`.
    #[error("more than {max} steps before t = {t} s")]
    TooManySteps { t: f64, max: u64 },
    /// More events than `max_events`.
    #[error("more than {max} events before t = {t} s")]
    TooManyEvents { t: f64, max: u64 },
    /// The state switched back and forth without settling.
    #[error("state switched {count} times at t = {t} s without settling (last state {mode})")]
    Chattering { t: f64, count: u32, mode: Mode },
    #[error(
        "no consistent friction state at t = {t} s: stick needs |f| = {f_needed:e} N > μ_max N = {f_max:e} N, and slip in either direction decelerates to rest"
    )]
    /// Neither stick nor slip is consistent (Painlevé, with friction).
    InconsistentFriction { t: f64, f_needed: f64, f_max: f64 },
    #[error(
        "no consistent contact state at the {at} at t = {t} s: with friction, N changes the gap's acceleration by D = {d:e} per newton (not > 0), so contact and free flight are not exclusive (Painlevé)"
    )]
    /// At a lift-off or landing neither contact nor flight is consistent.
    InconsistentContact { t: f64, at: &'static str, d: f64 },
    /// No static equilibrium to start from.
    #[error("no static equilibrium of the stuck blade at t = 0: {reason}")]
    InitialState { reason: String },
    /// An event the slack-variable method could not locate to 1e-9 of its scale.
    #[error("the event {guard:?} at t = {t} s could not be located: |R|/scale = {residual:e} after the landing")]
    EventNotLocated { t: f64, guard: crate::events::guard::Guard, residual: f64 },
    /// Events accumulate in time.
    #[error("{count} events within {span:e} s before t = {t} s (Zeno: events accumulate; last state {mode})")]
    Zeno { t: f64, count: usize, span: f64, mode: Mode },
}

impl SolveError {
    /// The kind of failure, for the `error_kind` result column.
    pub fn kind(&self) -> ErrorKind {
        match self {
            SolveError::StepSizeTooSmall { .. } => ErrorKind::StepSizeTooSmall,
            SolveError::Singular { .. } => ErrorKind::Singular,
            SolveError::NonFinite { .. } => ErrorKind::NonFinite,
            SolveError::TooManySteps { .. } => ErrorKind::TooManySteps,
            SolveError::TooManyEvents { .. } => ErrorKind::TooManyEvents,
            SolveError::Chattering { .. } => ErrorKind::Chattering,
            SolveError::InconsistentFriction { .. } => ErrorKind::InconsistentFriction,
            SolveError::InconsistentContact { .. } => ErrorKind::InconsistentContact,
            SolveError::InitialState { .. } => ErrorKind::InitialState,
            SolveError::EventNotLocated { .. } => ErrorKind::EventNotLocated,
            SolveError::Zeno { .. } => ErrorKind::Zeno,
        }
    }
}

/// Why a run failed, as a machine-readable kind (the `error_kind` result column).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// Neither stick nor slip is consistent (Painlevé).
    InconsistentFriction,
    /// At a lift-off or a landing neither contact nor flight, or both, are consistent.
    InconsistentContact,
    /// The state switched without settling.
    Chattering,
    /// The step size underflowed.
    StepSizeTooSmall,
    /// A singular linear system.
    Singular,
    /// A non-finite state.
    NonFinite,
    /// Too many steps.
    TooManySteps,
    /// Too many events.
    TooManyEvents,
    /// No initial equilibrium.
    InitialState,
    /// An event that could not be located.
    EventNotLocated,
    /// Events accumulating (Zeno).
    Zeno,
    /// The parameters were rejected before the run started.
    InvalidInput,
    /// The solver panicked (a bug); the sweep goes on.
    Panic,
}

impl ErrorKind {
    /// Every kind, in the order docs/output.md lists them.
    pub const ALL: [ErrorKind; 13] = [
        ErrorKind::InconsistentFriction,
        ErrorKind::InconsistentContact,
        ErrorKind::Chattering,
        ErrorKind::StepSizeTooSmall,
        ErrorKind::Singular,
        ErrorKind::NonFinite,
        ErrorKind::TooManySteps,
        ErrorKind::TooManyEvents,
        ErrorKind::InitialState,
        ErrorKind::EventNotLocated,
        ErrorKind::Zeno,
        ErrorKind::InvalidInput,
        ErrorKind::Panic,
    ];

    /// Its name in the `error_kind` column.
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorKind::InconsistentFriction => "inconsistent_friction",
            ErrorKind::InconsistentContact => "inconsistent_contact",
            ErrorKind::Chattering => "chattering",
            ErrorKind::StepSizeTooSmall => "step_size_too_small",
            ErrorKind::Singular => "singular",
            ErrorKind::NonFinite => "non_finite",
            ErrorKind::TooManySteps => "too_many_steps",
            ErrorKind::TooManyEvents => "too_many_events",
            ErrorKind::InitialState => "initial_state",
            ErrorKind::EventNotLocated => "event_not_located",
            ErrorKind::Zeno => "zeno",
            ErrorKind::InvalidInput => "invalid_input",
            ErrorKind::Panic => "panic",
        }
    }

    /// The kind named `s` (the inverse of [`ErrorKind::as_str`]).
    pub fn parse(s: &str) -> Option<ErrorKind> {
        ErrorKind::ALL.into_iter().find(|k| k.as_str() == s)
    }
}
