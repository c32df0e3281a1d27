//! Solver options, kept apart from the physical parameters.

use crate::error::ParamError;

/// The Runge-Kutta pair that integrates a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MethodName {
    /// Dormand-Prince 5(4), the pair of MATLAB's ODE45 that the paper used.
    Dp5,
    /// Tsitouras 5(4): the default, chosen by the work-precision study and the property tests
    /// (MODEL.md, "Choosing the integrator").
    #[default]
    Tsit5,
    /// Verner's efficient 6(5).
    Vern6,
    /// Dormand-Prince 8(5,3), Hairer's DOP853.
    Dop853,
}

impl MethodName {
    /// Every method, in the order `--help` lists them.
    pub const ALL: [MethodName; 4] = [MethodName::Dp5, MethodName::Tsit5, MethodName::Vern6, MethodName::Dop853];

    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            MethodName::Dp5 => "dp5",
            MethodName::Tsit5 => "tsit5",
            MethodName::Vern6 => "vern6",
            MethodName::Dop853 => "dop853",
        }
    }

    /// The method named `s` (the inverse of [`MethodName::as_str`]).
    pub fn parse(s: &str) -> Option<MethodName> {
        MethodName::ALL.into_iter().find(|m| m.as_str() == s)
    }
}

/// What a run does when the blade lifts off the glass (N = 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum AfterJump {
    /// The run ends at the first lift-off, as in the paper.
    #[default]
    Stop,
    /// The run goes on: free flight, landing and chatter (MODEL.md, "After the lift-off").
    Continue,
}

impl AfterJump {
    /// Both modes.
    pub const ALL: [AfterJump; 2] = [AfterJump::Stop, AfterJump::Continue];

    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            AfterJump::Stop => "stop",
            AfterJump::Continue => "continue",
        }
    }

    /// The choice named `s` (the inverse of [`AfterJump::as_str`]).
    pub fn parse(s: &str) -> Option<AfterJump> {
        AfterJump::ALL.into_iter().find(|m| m.as_str() == s)
    }
}

/// The span of one run: its end, and what happens after a lift-off. A bare `f64` is a span to
/// that end in the paper's mode (`AfterJump::Stop`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// End of the run (s).
    pub t_end: f64,
    /// What the run does after the first lift-off.
    pub after_jump: AfterJump,
}

impl From<f64> for Span {
    fn from(t_end: f64) -> Span {
        Span { t_end, after_jump: AfterJump::Stop }
    }
}

/// Tolerances and limits of the integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// The Runge-Kutta pair.
    pub method: MethodName,
    /// Relative tolerance of the local error (default 1e-8, allowed [1e-14, 1e-2]).
    pub rtol: f64,
    /// Absolute tolerance on the angles θ, φ in rad (default 1e-9, allowed (0, 1e-2]); the rates
    /// θ̇, φ̇ use atol/T with T the time scale of Eq. 17.
    pub atol: f64,
    /// Largest step (s); `None` for period/200.
    pub h_max: Option<f64>,
    /// Largest number of accepted plus rejected steps (default 5,000,000).
    pub max_steps: u64,
    /// Largest number of events (default 1,000,000).
    pub max_events: u64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            method: MethodName::default(),
            rtol: 1e-8,
            atol: 1e-9,
            h_max: None,
            max_steps: 5_000_000,
            max_events: 1_000_000,
        }
    }
}

impl SolverOptions {
    /// Checks each option against its range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let bad = |name, value, range| Err(ParamError::Option { name, value, range });
        if !(self.rtol >= 1e-14 && self.rtol <= 1e-2) {
            return bad("rtol", self.rtol, "[1e-14, 1e-2]");
        }
        if !(self.atol > 0.0 && self.atol <= 1e-2) {
            return bad("atol", self.atol, "(0, 1e-2]");
        }
        if let Some(h) = self.h_max.filter(|h| !(*h > 0.0 && h.is_finite())) {
            return bad("h_max", h, "(0, inf) s");
        }
        if self.max_steps == 0 {
            return bad("max_steps", 0.0, "[1, 2^64)");
        }
        if self.max_events == 0 {
            return bad("max_events", 0.0, "[1, 2^64)");
        }
        Ok(())
    }
}
