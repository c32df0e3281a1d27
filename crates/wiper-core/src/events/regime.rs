//! What the generic parts of the hybrid loop (detection and location of events) need of a smooth
//! regime of the system with N continuous states: the blade on the glass (`flow::Flow`, the
//! angles and their rates) or in free flight (`flight::FlightFlow`, with the head's axial
//! position and rate besides).

use crate::error::SolveError;
use crate::events::guard::{GUARDS, Guard};
use crate::integrate::rk::{Jacobian, forward_differences};
use crate::model::mode::Mode;

/// A smooth regime: its right-hand side and guards in each of its discrete modes.
pub trait Regime<const N: usize> {
    /// ẋ at a stage of a step, writing the values of `guards` there into `out` (free samples
    /// for detection: the stage evaluates the model there anyway).
    fn rhs_sampled(
        &self,
        mode: Mode,
        t: f64,
        x: &[f64; N],
        guards: &[Guard],
        out: &mut [f64; GUARDS],
    ) -> Result<[f64; N], SolveError>;
    /// The right-hand side ẋ at (t, x) in `mode`.
    fn rhs(&self, mode: Mode, t: f64, x: &[f64; N]) -> Result<[f64; N], SolveError>;
    /// The value of one guard.
    fn guard(&self, guard: Guard, mode: Mode, t: f64, x: &[f64; N]) -> Result<f64, SolveError>;
    /// ẋ, and the value and exact time derivative of one guard (the slack-variable landing).
    fn guard_rate(&self, guard: Guard, mode: Mode, t: f64, x: &[f64; N]) -> Result<([f64; N], f64, f64), SolveError>;
    /// A natural magnitude of the guard, to state tolerances relative to it.
    fn scale(&self, guard: Guard) -> f64;
    /// The round-off of the guard's value where it is larger than that of a state's
    /// coordinates (in the guard's units; 0 by default): a compliant lip's force, k times the
    /// round-off of the penetration.
    fn resolution(&self, _guard: Guard) -> f64 {
        0.0
    }
    /// ∂ẋ/∂x and ∂ẋ/∂t at (t, x) in `mode`, where ẋ = `xdot` (a stiff method's): by forward
    /// differences unless the regime gives it exactly.
    fn jacobian(&self, mode: Mode, t: f64, x: &[f64; N], xdot: &[f64; N]) -> Result<Jacobian<N>, SolveError> {
        forward_differences(&mut |t, x: &[f64; N]| self.rhs(mode, t, x), t, x, xdot)
    }
}
