//! What a search finds: the outcome of a run, a bracket between two outcomes and its state, and
//! a transition predicted from neighbouring lines.

/// The outcome of one run, as the search sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Jump,
    NoJump,
    /// The run failed: no outcome. A bracket that needs it stays unresolved.
    Failed,
}

/// Where a bracket stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BracketState {
    /// Wider than the tolerance: being bisected.
    Open,
    /// Narrower than the tolerance.
    Resolved,
    /// A failed run inside it: cannot be narrowed further.
    Stopped,
    /// One float wide: no number lies between its ends, so it cannot be narrowed further.
    FloatResolution,
}

impl BracketState {
    /// Every state, in the order of the manual.
    pub const ALL: [BracketState; 4] =
        [BracketState::Resolved, BracketState::Stopped, BracketState::FloatResolution, BracketState::Open];

    /// Its name in the boundary table's `status` column.
    pub fn as_str(self) -> &'static str {
        match self {
            BracketState::Resolved => "resolved",
            BracketState::Stopped => "stopped_by_failed_run",
            BracketState::FloatResolution => "float_resolution",
            BracketState::Open => "open",
        }
    }
}

/// One transition between two outcomes along the search axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// Bracket [lo, hi], lo < hi, with different outcomes at its ends.
    pub lo: f64,
    pub hi: f64,
    pub lo_outcome: Outcome,
    pub hi_outcome: Outcome,
    pub state: BracketState,
    /// Bisection runs spent on this bracket.
    pub evals: usize,
}

impl Transition {
    /// The estimate of the critical value: the middle of the bracket.
    pub fn critical(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
    /// `onset` when the jump starts as the axis value grows, `offset` when it stops.
    pub fn direction(&self) -> &'static str {
        if self.hi_outcome == Outcome::Jump { "onset" } else { "offset" }
    }
}

/// Whether a number lies strictly between `lo` and `hi` (their midpoint is neither).
pub(super) fn splittable(lo: f64, hi: f64) -> bool {
    let mid = 0.5 * (lo + hi);
    mid > lo && mid < hi
}

/// A transition expected on a line, predicted from neighbouring lines (continuation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// Where the transition is expected.
    pub x: f64,
    /// The outcomes below and above it.
    pub lo_outcome: Outcome,
    pub hi_outcome: Outcome,
}
