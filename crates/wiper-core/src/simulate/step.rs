//! One step of either regime ([`Phase`]): a trial that passes the error test, then accepted to
//! its end, up to the first event in it (which the caller's rules then switch), or retried
//! shorter where it is too long for its events; with what the recorder and an observer see of it.

use super::flow::Obs;
use super::phase::Phase;
use super::search::{EndObs, Found, Interior, Sampled, find};
use super::sim::{REST_STEP_FLOOR, SHRINK_FROM_REST};
use crate::error::SolveError;
use crate::events::guard::{Armed, Guard};
use crate::integrate::lazy::LazyStep;
use crate::integrate::stepper::Stepper;
use crate::model::mode::Mode;
use crate::output::recorder::{Observer, Recorder, StepView};

/// The parts of the run that a step of one regime changes.
pub(super) struct Parts<'r, 's, const N: usize, const S: usize, E> {
    /// The regime's integrator.
    pub(super) stepper: &'r mut Stepper<N, S>,
    /// The guards and the evaluation at its current point.
    pub(super) obs: &'r mut Obs<E>,
    pub(super) rec: &'r mut Recorder<'s>,
    /// The buffer of the interior stages' guard samples.
    pub(super) interior: &'r mut Interior<S>,
    /// The guard armed at a slip from rest (on the glass; none in flight), kept while it stays on
    /// its surface.
    pub(super) armed: &'r mut Option<Armed>,
}

/// Where a step left the regime.
pub(super) enum Advanced<E> {
    /// Accepted to its end, or to be retried shorter.
    On,
    /// Accepted up to an event of `guard`, whose observation is `obs`; `t_dense` is its root on
    /// the dense output and `iterations` the slack steps of its landing.
    Event { guard: Guard, obs: Obs<E>, t_dense: f64, iterations: u32 },
}

/// One step of `phase` in `mode` towards `t_end` (see the module docs). `M` is N + 1, the slack
/// variable's augmented state; `observed`: an observer sees every step's interpolant.
#[inline(always)]
pub(super) fn advance<P, const N: usize, const M: usize, const S: usize>(
    phase: &P,
    mode: Mode,
    t_end: f64,
    observed: bool,
    parts: Parts<'_, '_, N, S, P::Ev>,
    observer: Observer<'_>,
) -> Result<Advanced<P::Ev>, SolveError>
where
    P: Phase<N>,
{
    let Parts { stepper, obs, rec, interior, armed } = parts;
    let guards = Guard::active(mode);
    let mut stages = Sampled::<_, S>::new(phase, mode, guards.as_slice(), interior);
    stepper.trial(&mut stages, t_end, mode)?;
    let st = stepper.current();
    let obs1 = phase.observe_end(mode, st.t1(), &st.y1, &st.f1)?;
    // The interpolant, its extra stages computed when first used (or always, if observed).
    let rhs = |t: f64, x: &[f64; N]| phase.rhs(mode, t, x);
    let lazy = LazyStep::new(st, observed, &rhs)?;
    let ends = EndObs { g0: &obs.g, d0: &obs.gd, g1: &obs1.g, d1: &obs1.gd };
    let floor = REST_STEP_FLOOR * stepper.limits.time_scale;
    let held = *armed;
    let (counted, found) = find::<_, _, N, M, S>(
        phase,
        mode,
        stepper.method,
        &stepper.k1,
        &lazy,
        stages.sorted(),
        ends,
        held,
        guards.as_slice(),
        floor,
    );
    if counted {
        stepper.count_accepted();
    }
    let found = found?;
    let (t0, t1) = (st.t0, st.t1());
    let point_at = |dense: &dyn Fn(f64) -> [f64; N], t: f64| phase.trace_point(mode, t, &dense(t));
    let mut show = |dense: &dyn Fn(f64) -> [f64; N], t1: f64, event: Option<(Guard, f64)>, stiffness: f64| {
        P::view(dense, &mut |dense, flight| {
            observer(&StepView {
                t0,
                t1,
                mode,
                dense,
                flight,
                event: event.map(|e| e.0),
                t_dense: event.map(|e| e.1),
                armed: held,
                stiffness,
            })
        })
    };
    match found {
        Found::TooLong => {
            stepper.retry_shorter(SHRINK_FROM_REST);
            Ok(Advanced::On)
        }
        Found::None => {
            if rec.traces() || observed {
                let st = lazy.prepared()?;
                let dense = |t: f64| st.dense(t);
                rec.segment(mode, t0, t1, |t| point_at(&dense, t))?;
                show(&dense, t1, None, st.stiffness());
            } else {
                rec.segment_time(mode, t0, t1);
            }
            phase.reached(rec, t1, &st.y1, mode, &obs1.ev, false);
            phase.inside(rec, mode, t0, st.h, &*obs, &obs1, &|t| lazy.dense(t))?;
            stepper.accept();
            *obs = obs1;
            // The armed guard stays armed until it has left its surface.
            *armed = held.filter(|a| obs1.of(a.guard).0 >= -a.band);
            Ok(Advanced::On)
        }
        Found::Event(c, at) => {
            let st = lazy.prepared()?;
            let dense = |t: f64| st.dense(t);
            rec.segment(mode, t0, at.t.min(t1), |t| point_at(&dense, t))?;
            show(&dense, at.t, Some((c.guard, at.t_dense)), st.stiffness());
            // The event point's guards, and what the segment up to it holds.
            let event_obs = phase.observe_at(mode, at.t, &at.x)?;
            phase.inside(rec, mode, t0, at.t - t0, &*obs, &event_obs, &|t| Ok(dense(t)))?;
            stepper.accept_to(at.t, at.x);
            Ok(Advanced::Event { guard: c.guard, obs: event_obs, t_dense: at.t_dense, iterations: at.iterations })
        }
    }
}
