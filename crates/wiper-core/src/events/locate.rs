//! Locating a detected crossing: Illinois root finding of the true guard along the step's dense
//! output, a fresh step from the start of the step to that root, then the slack-variable landing
//! of Section 4.1 (Eqs. 52-55) on R = 0. Where the landing moves the event by more than
//! [`LAND_SMALL`] of the step (the dense output is less accurate than the step itself, e.g. over
//! a step that spans much of a lip oscillation), the re-integration and landing are repeated
//! from the step's start to the landed time, so that the last landing is a short correction on
//! the re-integrated trajectory. A landed point is kept only inside the step and finite. An event
//! whose residual stays above [`LOCATED`] is an error: no event is reported that was not located.

use crate::error::SolveError;
use crate::events::detect::Crossing;
use crate::events::regime::Regime;
use crate::integrate::rk::{Jacobian, Rhs, Step, Tableau};
use crate::integrate::slack;
use crate::model::mode::Mode;

/// Iterations of the Illinois root finder on the dense output.
pub const ROOT_ITER: usize = 80;
/// Slack-variable steps at most.
pub const SLACK_ITER: u32 = 4;
/// Slack steps stop at |R| ≤ this many ulps of the guard's scale.
pub const SLACK_TOL_ULPS: f64 = 4.0;
/// Largest |R|/scale of a located event (or the guard's round-off, `Regime::resolution`, if
/// larger).
pub const LOCATED: f64 = 1e-9;
/// Passes of re-integration and landing at most, and the fraction of the step by which the last
/// landing may move the event.
pub const LOCATE_PASSES: usize = 4;
pub const LAND_SMALL: f64 = 1e-3;

/// A located event.
#[derive(Clone, Copy, Debug)]
pub struct Located<const N: usize> {
    pub t: f64,
    pub x: [f64; N],
    /// The root on the dense output (s), before the landing.
    pub t_dense: f64,
    /// Slack steps taken (0: the dense-output root was kept).
    pub iterations: u32,
}

/// A regime in one mode as the right-hand side of a step (with its own Jacobian).
struct Along<'r, R> {
    regime: &'r R,
    mode: Mode,
}

impl<const N: usize, R: Regime<N>> Rhs<N, SolveError> for Along<'_, R> {
    fn eval(&mut self, t: f64, x: &[f64; N]) -> Result<[f64; N], SolveError> {
        self.regime.rhs(self.mode, t, x)
    }
    fn jacobian(&mut self, t: f64, x: &[f64; N], fx: &[f64; N]) -> Result<Jacobian<N>, SolveError> {
        self.regime.jacobian(self.mode, t, x, fx)
    }
}

/// Illinois root finding of `c.guard` along the dense output of `step` in (c.t_lo, c.t_hi].
pub fn root_on_dense<const N: usize, const S: usize>(
    flow: &impl Regime<N>,
    mode: Mode,
    step: &Step<N, S>,
    c: &Crossing,
) -> Result<f64, SolveError> {
    let (mut a, mut ga, mut b, mut gb) = (c.t_lo, c.g_lo, c.t_hi, c.g_hi);
    let mut side = 0i8;
    for _ in 0..ROOT_ITER {
        if b - a <= 4.0 * f64::EPSILON * b.abs().max(1e-3) {
            break;
        }
        let mut t = (a * gb - b * ga) / (gb - ga);
        if !(t > a && t < b) {
            t = 0.5 * (a + b);
        }
        let g = flow.guard(c.guard, mode, t, &step.dense(t))?;
        if g.is_nan() {
            return Err(SolveError::NonFinite { t, mode });
        }
        if g < 0.0 {
            (a, ga) = (t, g);
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            (b, gb) = (t, g);
            if g == 0.0 {
                break;
            }
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    Ok(b)
}

/// The crossing among `found` whose root on the dense output comes first, with that root.
pub fn first_root<const N: usize, const S: usize>(
    flow: &impl Regime<N>,
    mode: Mode,
    step: &Step<N, S>,
    found: &[Crossing],
) -> Result<Option<(Crossing, f64)>, SolveError> {
    let mut best: Option<(Crossing, f64)> = None;
    for c in found {
        if best.is_some_and(|(_, tb)| c.t_lo >= tb) {
            continue;
        }
        let root =
            if c.kind == crate::events::detect::Kind::Bracket { root_on_dense(flow, mode, step, c)? } else { c.t_lo };
        if best.is_none_or(|(_, tb)| root < tb) {
            best = Some((*c, root));
        }
    }
    Ok(best)
}

/// Locates crossing `c` of `step` (taken with `k1` at its start), whose root on the dense output
/// is `t_dense`; see the module docs.
pub fn locate<const N: usize, const M: usize, const S: usize>(
    flow: &impl Regime<N>,
    method: &'static Tableau<S>,
    mode: Mode,
    step: &Step<N, S>,
    k1: &[f64; N],
    c: &Crossing,
    t_dense: f64,
) -> Result<Located<N>, SolveError> {
    let land = |t: f64, x: &[f64; N]| flow.guard_rate(c.guard, mode, t, x);
    let scale = flow.scale(c.guard);
    let tol = SLACK_TOL_ULPS * f64::EPSILON * scale;
    let inside = |t: f64| t >= step.t0 && t <= step.t1();
    let fresh = |t: f64| -> Result<[f64; N], SolveError> {
        let ha = t - step.t0;
        if ha > 0.0 {
            Ok(method.step(&mut Along { regime: flow, mode }, step.t0, &step.y0, k1, ha)?.y1)
        } else {
            Ok(step.y0)
        }
    };
    // Re-integrate from the step's start to the guess, land, and again from the start to the
    // landed time while the landing moves it by more than LAND_SMALL of the step: the final
    // landing is a short correction on the re-integrated trajectory.
    let (mut guess, mut x_guess) = (t_dense, fresh(t_dense)?);
    let mut landed = None;
    for _ in 0..LOCATE_PASSES {
        match slack::land::<N, M, _>(&land, guess, &x_guess, tol, SLACK_ITER)? {
            Some(l) if inside(l.t) && l.x.iter().all(|v| v.is_finite()) => {
                let moved = (l.t - guess).abs();
                landed = Some((l.t, l.x, l.iterations));
                if moved <= LAND_SMALL * step.h {
                    break;
                }
                guess = l.t;
                x_guess = fresh(guess)?;
            }
            _ => break,
        }
    }
    // The last landing is on the surface even where the passes did not settle.
    let (t, x, iterations) = landed.unwrap_or((guess, x_guess, 0));
    if !x.iter().all(|v| v.is_finite()) {
        return Err(SolveError::NonFinite { t, mode });
    }
    let r = flow.guard(c.guard, mode, t, &x)?.abs() / scale;
    if r.is_nan() || r > LOCATED.max(flow.resolution(c.guard) / scale) {
        return Err(SolveError::EventNotLocated { t, guard: c.guard, residual: r });
    }
    Ok(Located { t, x, t_dense, iterations })
}
