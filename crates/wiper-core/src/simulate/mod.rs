//! The run: the hybrid simulation loop, step → detect → locate → switch → record, until t_end, a
//! jump (in the paper's mode), or a failure, with the options that set it. On the glass the state
//! is the two angles and their rates (`flow::Flow`); with `after_jump: continue` a lift-off hands
//! the run to free flight, which adds the head's axial position and rate (`flow::FlightFlow`),
//! until a landing hands it back. Its parts: the solver options and the span (`options`), the
//! model with its evaluation counters as the loop sees it (`flow`), the switching rules of
//! Section 4.2 and of the landing (`switching`), the jump margin's held flow (`margin`), the run's
//! state with its start, loop and record (`sim`), a step on the glass with its switching and the
//! lift-off (`glass`), a step in the air with the landing (`air`), and the first event of a trial
//! step (`search`). What the loop guarantees is stated in MODEL.md ("Guarantees of the event
//! machinery"); every loop has a named bound. Uses every other part of the crate; none uses it.

mod air;
pub mod flow;
mod glass;
mod limit;
mod lip;
pub mod margin;
pub mod options;
mod phase;
mod search;
mod sim;
mod step;
pub mod switching;

use sim::Sim;
pub use sim::Start;

use crate::error::ParamError;
use crate::integrate::dop853::DOP853;
use crate::integrate::dp5::DP5;
use crate::integrate::rk::Tableau;
use crate::integrate::rodas4::RODAS4;
use crate::integrate::tsit5::TSIT5;
use crate::integrate::vern6::VERN6;
use crate::model::blade::Model;
use crate::model::params::Params;
use crate::output::record::Run;
use crate::output::recorder::{Observer, StepView, TraceSink};
use crate::simulate::flow::Flow;
use crate::simulate::options::{MethodName, SolverOptions, Span};

/// Runs one simulation over the span (an end time, in the paper's mode, or a [`Span`]) from
/// the static equilibrium. Invalid input is an error; a numerical failure is a run with
/// `status = Failed` and its reason.
pub fn simulate(
    p: &Params,
    opts: &SolverOptions,
    span: impl Into<Span>,
    trace_dt: Option<f64>,
) -> Result<Run, ParamError> {
    simulate_from(p, opts, span, trace_dt, Start::Equilibrium)
}

/// [`simulate`] from a given start.
pub fn simulate_from(
    p: &Params,
    opts: &SolverOptions,
    span: impl Into<Span>,
    trace_dt: Option<f64>,
    start: Start,
) -> Result<Run, ParamError> {
    run(p, opts, span.into(), trace_dt, start, None, None)
}

/// [`simulate`] with the trace (a point every `trace_dt` s and at every event) handed to `sink`
/// as it comes instead of kept in the run, so that its memory does not grow with its length.
pub fn simulate_streamed(
    p: &Params,
    opts: &SolverOptions,
    span: impl Into<Span>,
    trace_dt: f64,
    sink: TraceSink<'_>,
) -> Result<Run, ParamError> {
    run(p, opts, span.into(), Some(trace_dt), Start::Equilibrium, None, Some(sink))
}

/// [`simulate_from`], calling `observer` with every accepted step (the property tests scan it).
pub fn simulate_observed(
    p: &Params,
    opts: &SolverOptions,
    span: impl Into<Span>,
    trace_dt: Option<f64>,
    start: Start,
    observer: Observer<'_>,
) -> Result<Run, ParamError> {
    run(p, opts, span.into(), trace_dt, start, Some(observer), None)
}

fn run(
    p: &Params,
    opts: &SolverOptions,
    span: Span,
    trace_dt: Option<f64>,
    start: Start,
    observer: Option<Observer<'_>>,
    sink: Option<TraceSink<'_>>,
) -> Result<Run, ParamError> {
    p.validate()?;
    opts.validate()?;
    let t_end = span.t_end;
    if !(t_end > 0.0 && t_end.is_finite()) {
        return Err(ParamError::Option { name: "t_end", value: t_end, range: "(0, inf) s" });
    }
    if let Some(dt) = trace_dt.filter(|dt| !(*dt > 0.0 && dt.is_finite())) {
        return Err(ParamError::Option { name: "dt", value: dt, range: "(0, inf) s" });
    }
    if let Start::Stuck { theta, phi } = start
        && !(theta.is_finite() && phi.is_finite())
    {
        return Err(ParamError::Option { name: "start", value: theta + phi, range: "finite angles" });
    }
    if let Start::At { t, z, .. } = start
        && !(t.is_finite() && t < t_end && z.iter().all(|v| v.is_finite()))
    {
        return Err(ParamError::Option { name: "start", value: t, range: "a finite state before t_end" });
    }
    if let Start::Dropped { gap } = start
        && !(gap > 0.0 && gap < p.l0 - p.h_d)
    {
        return Err(ParamError::Option { name: "start gap", value: gap, range: "(0, l0 - h_d) m" });
    }
    let model = Model::new(p);
    let flow = Flow::new(&model);
    /// Runs the loop with one method (the loop is generic over its stage count).
    #[allow(clippy::too_many_arguments)]
    fn with<const S: usize>(
        flow: &Flow<'_>,
        method: &'static Tableau<S>,
        opts: &SolverOptions,
        span: Span,
        trace_dt: Option<f64>,
        start: Start,
        observer: Option<Observer<'_>>,
        sink: Option<TraceSink<'_>>,
    ) -> Run {
        let mut sim = Sim::new(flow, method, opts, span, (trace_dt, sink), observer.is_some());
        let mut none = |_: &StepView<'_>| {};
        let outcome = sim.run(start, observer.unwrap_or(&mut none));
        sim.finish(outcome)
    }
    Ok(match opts.method {
        MethodName::Dp5 => with(&flow, &DP5, opts, span, trace_dt, start, observer, sink),
        MethodName::Tsit5 => with(&flow, &TSIT5, opts, span, trace_dt, start, observer, sink),
        MethodName::Vern6 => with(&flow, &VERN6, opts, span, trace_dt, start, observer, sink),
        MethodName::Dop853 => with(&flow, &DOP853, opts, span, trace_dt, start, observer, sink),
        MethodName::Rodas4 => with(&flow, &RODAS4, opts, span, trace_dt, start, observer, sink),
    })
}
