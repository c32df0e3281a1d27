//! One trial step's events: the stages sample the guards, detection finds the crossings, and
//! the first one is located (the slack-variable method).

use crate::error::SolveError;
use crate::events::detect::{self, Crossing, Ends, StageSample};
use crate::events::guard::{Armed, GUARDS, Guard};
use crate::events::locate::{self, Located};
use crate::events::regime::Regime;
use crate::integrate::lazy::LazyStep;
use crate::integrate::rk::{Jacobian, MAX_STAGES, Step, Tableau};
use crate::integrate::stepper::Stages;
use crate::model::mode::Mode;

/// The stages of a trial step in one mode of a regime, each also sampling the mode's guards at
/// its point: free samples for detection (only the guards of the mode, as detection reads no
/// others).
pub(super) struct Sampled<'f, R, const S: usize> {
    regime: &'f R,
    mode: Mode,
    guards: &'f [Guard],
    t0: f64,
    h: f64,
    /// (s in (0, 1), guard values) of the interior stages so far (a buffer kept across steps).
    interior: &'f mut Interior<S>,
    n: usize,
}

/// The interior stages' guard samples of one trial step.
pub(super) type Interior<const S: usize> = [StageSample; S];

impl<'f, R, const S: usize> Sampled<'f, R, S> {
    pub(super) fn new(regime: &'f R, mode: Mode, guards: &'f [Guard], interior: &'f mut Interior<S>) -> Self {
        const { assert!(S <= MAX_STAGES) };
        Sampled { regime, mode, guards, t0: 0.0, h: 0.0, interior, n: 0 }
    }

    /// The samples of the last trial, in time order.
    pub(super) fn sorted(&mut self) -> &[StageSample] {
        let interior = &mut self.interior[..self.n];
        interior.sort_by(|a, b| a.s.total_cmp(&b.s));
        interior
    }
}

impl<R: Regime<N>, const N: usize, const S: usize> Stages<N> for Sampled<'_, R, S> {
    fn begin(&mut self, t0: f64, h: f64) {
        (self.t0, self.h, self.n) = (t0, h, 0);
    }
    fn eval(&mut self, t: f64, x: &[f64; N]) -> Result<[f64; N], SolveError> {
        let s = (t - self.t0) / self.h;
        if !(s > 0.0 && s < 1.0) {
            return self.regime.rhs(self.mode, t, x);
        }
        let sample = &mut self.interior[self.n];
        let xdot = self.regime.rhs_sampled(self.mode, t, x, self.guards, &mut sample.g)?;
        sample.s = s;
        self.n += 1;
        Ok(xdot)
    }
    fn jacobian(&mut self, t: f64, x: &[f64; N], fx: &[f64; N]) -> Result<Jacobian<N>, SolveError> {
        self.regime.jacobian(self.mode, t, x, fx)
    }
}

/// What one trial step holds: no crossing, the first crossing located inside it, or a crossing
/// it is too long to decide (to be retried shorter).
pub(super) enum Found<const N: usize> {
    None,
    Event(Crossing, Located<N>),
    TooLong,
}

/// The guard samples of a trial's ends.
pub(super) struct EndObs<'a> {
    pub(super) g0: &'a [f64; GUARDS],
    pub(super) d0: &'a [f64; GUARDS],
    pub(super) g1: &'a [f64; GUARDS],
    pub(super) d1: &'a [f64; GUARDS],
}

/// The first crossing of `guards` in the trial of `lazy` (from `k1` with `method`), located; or
/// that the trial is too long to decide one (a guard rising from its surface with no sample
/// below it, or a grazing crossing the re-integrated trajectory does not reach), above the step
/// floor. `M` is N + 1 (the slack variable's augmented state). With it, whether the trial
/// counts as an accepted step: from when detection has passed it (also where location then
/// fails), unless it is retried shorter.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn find<R, F, const N: usize, const M: usize, const S: usize>(
    regime: &R,
    mode: Mode,
    method: &'static Tableau<S>,
    k1: &[f64; N],
    lazy: &LazyStep<'_, '_, N, S, F>,
    interior: &[StageSample],
    ends: EndObs<'_>,
    armed: Option<Armed>,
    guards: &[Guard],
    floor: f64,
) -> (bool, Result<Found<N>, SolveError>)
where
    R: Regime<N>,
    F: Fn(f64, &[f64; N]) -> Result<[f64; N], SolveError>,
{
    let st: &Step<N, S> = lazy.raw();
    let long = st.h > floor;
    let samples = Ends { t0: st.t0, h: st.h, g0: ends.g0, d0: ends.d0, g1: ends.g1, d1: ends.d1, interior, armed };
    let found = match detect::crossings(
        guards,
        &samples,
        mode,
        |g| regime.scale(g),
        |g, t| regime.guard(g, mode, t, &lazy.dense(t)?),
    ) {
        Ok(found) => found,
        Err(e) => return (false, Err(e)),
    };
    if found.iter().any(|c| c.kind == detect::Kind::Unresolved) && long {
        return (false, Ok(Found::TooLong));
    }
    let locate_first = || -> Result<Found<N>, SolveError> {
        let first = if found.is_empty() { None } else { locate::first_root(regime, mode, lazy.prepared()?, &found)? };
        let Some((c, t_dense)) = first else { return Ok(Found::None) };
        let st = lazy.prepared()?;
        let at = if c.kind != detect::Kind::Bracket {
            // Past its surface at the step's start: it switches there.
            Located { t: st.t0, x: st.y0, t_dense: st.t0, iterations: 0 }
        } else {
            match locate::locate::<N, M, S>(regime, method, mode, st, k1, &c, t_dense) {
                // A crossing the re-integrated trajectory does not reach (a grazing touch on the
                // interpolant): the step is too coarse to decide it; retry it shorter.
                Err(SolveError::EventNotLocated { .. }) if long => return Ok(Found::TooLong),
                r => r?,
            }
        };
        Ok(Found::Event(c, at))
    };
    let r = locate_first();
    (!matches!(r, Ok(Found::TooLong)), r)
}
