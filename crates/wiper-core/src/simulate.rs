//! The hybrid simulation loop: step → detect → locate → switch → record, until t_end, a jump
//! (in the paper's mode), or a failure. On the glass the state is the two angles and their rates
//! (`Flow`); with `after_jump: continue` a lift-off hands the run to free flight, which adds the
//! head's axial position and rate (`FlightFlow`), until a landing hands it back. Each part
//! lives in its own module: the adaptive step (`integrate::stepper`), crossing detection
//! (`detect`), location (`locate`), the switching rules of Section 4.2 and of the landing
//! (`switching`, `flight::impact`), the recorder (`recorder`) and the jump margin's held flow
//! (`margin`). What the loop guarantees is stated in MODEL.md ("Guarantees of the event
//! machinery"); every loop below has a named bound.

use crate::detect::{self, Crossing, Ends, ON_SURFACE};
use crate::equilibrium;
use crate::error::{ParamError, SolveError};
use crate::events::{GUARDS, Guard};
use crate::flight::{self, FlightState};
use crate::flow::{FlightFlow, FlightObs, Flow, Obs};
use crate::integrate::State;
use crate::integrate::dop853::DOP853;
use crate::integrate::dopri5::DP5;
use crate::integrate::lazy::LazyStep;
use crate::integrate::rk::{MAX_STAGES, Method, Step};
use crate::integrate::stepper::{Limits, Stages, Stepper};
use crate::integrate::tsit5::TSIT5;
use crate::integrate::vern6::VERN6;
use crate::locate::{self, Located};
use crate::margin::{self, normal};
use crate::mode::{Contact, Mode, Tip};
use crate::model::Model;
use crate::options::{AfterJump, MethodName, SolverOptions, Span};
use crate::params::Params;
use crate::record::{Event, EventKind, Run};
use crate::recorder::{self, Observer, Recorder, StepView, TraceSink};
use crate::regime::Regime;
use crate::summary::Status;
use crate::switching::{self, Fired};

/// Most switches allowed at one instant before the run is declared chattering.
pub const MAX_SWITCHES_AT_ONCE: u32 = 4;
/// Events accumulate (Zeno) when this many fall within [`ZENO_SPAN`] time scales T.
pub const ZENO_EVENTS: usize = 16;
pub const ZENO_SPAN: f64 = 1e-3;
/// An impact whose normal approach speed is below this fraction of aω is a landing at rest: no
/// rebound, whatever the restitution, and the tip stays on the glass where contact is
/// consistent, so bounces and hops that accumulate end in contact (30 times the accuracy of the
/// tip's speed at the default tolerances, atol/T times the links' length).
pub const REST_IMPACT: f64 = 1e-5;
/// The first step, in time scales T.
const FIRST_STEP: f64 = 0.1;
/// A step too long to show a guard leave its surface (a slip from rest begin, say), or to decide
/// a grazing crossing, is retried this much smaller, down to [`REST_STEP_FLOOR`] time scales T;
/// below that, the guard fires at the start, or the run fails as `event_not_located`.
const SHRINK_FROM_REST: f64 = 0.25;
const REST_STEP_FLOOR: f64 = 1e-6;

/// N (N) of the model at one point.
fn true_n(flow: &Flow<'_>, mode: Mode, t: f64, x: &State) -> Result<f64, SolveError> {
    Ok(-flow.guard(Guard::Jump, mode, t, x)?)
}

/// The state at t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Start {
    /// In stick, in the static equilibrium of the blade pressed onto the glass (MODEL.md).
    #[default]
    Equilibrium,
    /// In stick at these angles (rad), at rest, with the tip held where it is.
    Stuck { theta: f64, phi: f64 },
    /// In flight, at rest, the links along the head's axis (θ = φ = −θ0) and the tip `gap` (m)
    /// above the glass: the blade dropped onto it (a test of landings and bounces).
    Dropped { gap: f64 },
}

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
        method: &'static Method<S>,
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
    })
}

/// The stages of a trial step in one mode of a regime, each also sampling the mode's guards at
/// its point: free samples for detection (only the guards of the mode, as detection reads no
/// others).
struct Sampled<'f, R, const S: usize> {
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
type Interior<const S: usize> = [(f64, [f64; GUARDS]); S];

impl<'f, R, const S: usize> Sampled<'f, R, S> {
    fn new(regime: &'f R, mode: Mode, guards: &'f [Guard], interior: &'f mut Interior<S>) -> Self {
        const { assert!(S <= MAX_STAGES) };
        Sampled { regime, mode, guards, t0: 0.0, h: 0.0, interior, n: 0 }
    }

    /// The samples of the last trial, in time order.
    fn sorted(&mut self) -> &[(f64, [f64; GUARDS])] {
        let interior = &mut self.interior[..self.n];
        interior.sort_by(|a, b| a.0.total_cmp(&b.0));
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
        let (at, values) = &mut self.interior[self.n];
        let xdot = self.regime.rhs_sampled(self.mode, t, x, self.guards, values)?;
        *at = s;
        self.n += 1;
        Ok(xdot)
    }
}

/// Where one step of the loop left the run.
enum Stepped {
    /// The run goes on (a step accepted or retried shorter, or an event switched).
    On,
    /// The blade jumped, and the run ends there (the paper's mode).
    Jumped,
}

/// What one trial step holds: no crossing, the first crossing located inside it, or a crossing
/// it is too long to decide (to be retried shorter).
enum Found<const N: usize> {
    None,
    Event(Crossing, Located<N>),
    TooLong,
}

/// What applying a rule on the glass did.
enum Applied {
    /// A new state on the glass; whether it is a slip from rest.
    Switched(bool),
    /// N reached zero: the run ends (the paper's mode), or the blade lifts off; `release` where
    /// no friction state is consistent and the free tip leaves the glass.
    Jumped,
    LiftOff {
        release: bool,
    },
}

/// The guard samples of a trial's ends.
struct EndObs<'a> {
    g0: &'a [f64; GUARDS],
    d0: &'a [f64; GUARDS],
    g1: &'a [f64; GUARDS],
    d1: &'a [f64; GUARDS],
}

/// The first crossing of `guards` in the trial of `lazy` (from `k1` with `method`), located; or
/// that the trial is too long to decide one (a guard rising from its surface with no sample
/// below it, or a grazing crossing the re-integrated trajectory does not reach), above the step
/// floor. `M` is N + 1 (the slack variable's augmented state). With it, whether the trial
/// counts as an accepted step: from when detection has passed it (also where location then
/// fails), unless it is retried shorter.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn find<R, F, const N: usize, const M: usize, const S: usize>(
    regime: &R,
    mode: Mode,
    method: &'static Method<S>,
    k1: &[f64; N],
    lazy: &LazyStep<'_, '_, N, S, F>,
    interior: &[(f64, [f64; GUARDS])],
    ends: EndObs<'_>,
    armed: Option<(Guard, f64)>,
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

/// The angles and their rates of a flight state.
fn angles(z: &FlightState) -> State {
    [z[0], z[1], z[2], z[3]]
}

/// The state of one run.
struct Sim<'a, 's, const S: usize> {
    flow: &'a Flow<'a>,
    flight: FlightFlow<'a>,
    opts: &'a SolverOptions,
    span: Span,
    /// The integrator on the glass and in flight; `mode.tip` says which one is live.
    glass: Stepper<4, S>,
    air: Stepper<6, S>,
    mode: Mode,
    /// The guards and the evaluation at the current point, on the glass and in flight.
    obs: Obs,
    air_obs: FlightObs,
    rec: Recorder<'s>,
    /// Whether an observer sees every step's interpolant (which then is always prepared).
    observed: bool,
    /// The slip→stick guard of a slip from rest, armed with its band until it has left its
    /// surface (the tip moves its way) or another event happens.
    armed: Option<(Guard, f64)>,
    /// The jump margin of a run that jumped, from its first lift-off.
    held: Option<f64>,
    /// The buffer of the interior stages' guard samples.
    interior: Interior<S>,
}

impl<'a, 's, const S: usize> Sim<'a, 's, S> {
    fn new(
        flow: &'a Flow<'a>,
        method: &'static Method<S>,
        opts: &'a SolverOptions,
        span: Span,
        (trace_dt, sink): (Option<f64>, Option<TraceSink<'s>>),
        observed: bool,
    ) -> Self {
        let p = &flow.model.p;
        let ts = p.time_scale();
        let (a, l) = (opts.atol, p.l2);
        fn limits<const N: usize>(opts: &SolverOptions, p: &Params, atol: [f64; N]) -> Limits<N> {
            Limits {
                rtol: opts.rtol,
                atol,
                h_max: opts.h_max.unwrap_or(p.period() / 200.0),
                max_steps: opts.max_steps,
                time_scale: p.time_scale(),
                fail_on_stage_error: false,
            }
        }
        // In flight the head's position is held to atol times the lip's length.
        let air = limits(opts, p, [a, a / ts, a, a / ts, a * l, a * l / ts]);
        Sim {
            flow,
            flight: FlightFlow { flow },
            opts,
            span,
            glass: Stepper::new(method, limits(opts, p, [a, a / ts, a, a / ts]), 0.0, [0.0; 4], FIRST_STEP * ts),
            air: Stepper::new(method, air, 0.0, [0.0; 6], FIRST_STEP * ts),
            mode: Mode { tip: Tip::Stick { alpha: 0.0 }, contact: Contact::Free },
            obs: Obs::default(),
            air_obs: FlightObs::default(),
            rec: Recorder::new(span.t_end, trace_dt, sink),
            observed,
            armed: None,
            held: None,
            interior: [(0.0, [0.0; GUARDS]); S],
        }
    }

    fn model(&self) -> &'a Model {
        self.flow.model
    }

    /// The live integrator's time, and whether its state is finite.
    fn point(&self) -> (f64, bool) {
        if self.mode.tip.is_flight() {
            (self.air.t, self.air.x.iter().all(|v| v.is_finite()))
        } else {
            (self.glass.t, self.glass.x.iter().all(|v| v.is_finite()))
        }
    }

    fn run(&mut self, start: Start, observer: Observer<'_>) -> Result<(), SolveError> {
        self.start(start)?;
        loop {
            let (t, finite) = self.point();
            if !(t.is_finite() && finite) {
                return Err(SolveError::NonFinite { t, mode: self.mode });
            }
            if t >= self.span.t_end {
                return Ok(());
            }
            let stepped = if self.mode.tip.is_flight() { self.fly(observer)? } else { self.step(observer)? };
            if let Stepped::Jumped = stepped {
                return Ok(());
            }
        }
    }

    /// One step on the glass: a trial that passes the error test, then accepted to its end, up
    /// to an event in it (which switches), or retried shorter where it is too long for its
    /// events.
    fn step(&mut self, observer: Observer<'_>) -> Result<Stepped, SolveError> {
        let (flow, mode, model) = (self.flow, self.mode, self.model());
        let guards = Guard::active(mode);
        let mut stages = Sampled::<_, S>::new(flow, mode, guards.as_slice(), &mut self.interior);
        self.glass.trial(&mut stages, self.span.t_end, mode)?;
        let st = self.glass.current();
        let obs1 = flow.observe_with(mode, st.t1(), &st.y1, &st.f1)?;
        // The interpolant, its extra stages computed when first used (or always, if observed).
        let rhs = |t: f64, x: &State| flow.eval(mode, t, x).map(|e| e.xdot);
        let lazy = LazyStep::new(st, self.observed, &rhs)?;
        let ends = EndObs { g0: &self.obs.g, d0: &self.obs.gd, g1: &obs1.g, d1: &obs1.gd };
        let floor = REST_STEP_FLOOR * model.p.time_scale();
        let (method, k1, armed) = (self.glass.method, &self.glass.k1, self.armed);
        let (counted, found) = find::<_, _, 4, 5, S>(
            flow,
            mode,
            method,
            k1,
            &lazy,
            stages.sorted(),
            ends,
            armed,
            guards.as_slice(),
            floor,
        );
        if counted {
            self.glass.count_accepted();
        }
        let found = found?;
        let (t0, t1) = (st.t0, st.t1());
        let point_at = |dense: &dyn Fn(f64) -> State, t: f64| {
            let x = dense(t);
            Ok(recorder::glass_point(model, t, &x, mode, &flow.eval(mode, t, &x)?, false))
        };
        match found {
            Found::TooLong => {
                self.glass.retry_shorter(SHRINK_FROM_REST);
                Ok(Stepped::On)
            }
            Found::None => {
                if self.rec.traces() || self.observed {
                    let st = lazy.prepared()?;
                    let dense = |t: f64| st.dense(t);
                    self.rec.segment(mode, t0, t1, |t| point_at(&dense, t))?;
                    observer(&StepView {
                        t0,
                        t1,
                        mode,
                        dense: &dense,
                        flight: None,
                        event: None,
                        t_dense: None,
                        armed,
                        stiffness: st.stiffness(),
                    });
                } else {
                    self.rec.segment_time(mode, t0, t1);
                }
                self.rec.point(model, t1, &st.y1, mode, &obs1.ev, false);
                let dense = |t: f64| lazy.dense(t);
                self.rec.dips(t0, st.h, normal(&self.obs), normal(&obs1), |t| true_n(flow, mode, t, &dense(t)?))?;
                self.glass.accept();
                self.obs = obs1;
                // The armed guard stays armed until it has left its surface.
                self.armed = armed.filter(|&(g, band)| obs1.of(g).0 >= -band);
                Ok(Stepped::On)
            }
            Found::Event(c, at) => {
                let st = lazy.prepared()?;
                let dense = |t: f64| st.dense(t);
                self.rec.segment(mode, t0, at.t.min(t1), |t| point_at(&dense, t))?;
                observer(&StepView {
                    t0,
                    t1: at.t,
                    mode,
                    dense: &dense,
                    flight: None,
                    event: Some(c.guard),
                    t_dense: Some(at.t_dense),
                    armed,
                    stiffness: st.stiffness(),
                });
                // The event point's guards, and N's dips in the segment up to it.
                let obs = flow.observe(mode, at.t, &at.x)?;
                self.rec.dips(t0, at.t - t0, normal(&self.obs), normal(&obs), |t| true_n(flow, mode, t, &dense(t)))?;
                self.glass.accept_to(at.t, at.x);
                match self.apply(c.guard, &obs, at.t_dense, at.iterations)? {
                    Applied::Jumped => Ok(Stepped::Jumped),
                    Applied::LiftOff { release } => self.lift_off(1, release),
                    Applied::Switched(from_rest) => self.settle(1, from_rest),
                }
            }
        }
    }

    /// One step in flight, as [`Sim::step`] on the glass: the landing and the shoulder's
    /// guards, the time in the air and the gap's peaks.
    fn fly(&mut self, observer: Observer<'_>) -> Result<Stepped, SolveError> {
        let (ff, mode, model) = (&self.flight, self.mode, self.model());
        let guards = Guard::active(mode);
        let mut stages = Sampled::<_, S>::new(ff, mode, guards.as_slice(), &mut self.interior);
        self.air.trial(&mut stages, self.span.t_end, mode)?;
        let st = self.air.current();
        let obs1 = ff.observe_with(mode, st.t1(), &st.y1, model.flight_eval_with(mode, st.t1(), &st.y1, &st.f1));
        let rhs = |t: f64, z: &FlightState| ff.rhs(mode, t, z);
        let lazy = LazyStep::new(st, self.observed, &rhs)?;
        let ends = EndObs { g0: &self.air_obs.g, d0: &self.air_obs.gd, g1: &obs1.g, d1: &obs1.gd };
        let floor = REST_STEP_FLOOR * model.p.time_scale();
        let (counted, found) = find::<_, _, 6, 7, S>(
            ff,
            mode,
            self.air.method,
            &self.air.k1,
            &lazy,
            stages.sorted(),
            ends,
            None,
            guards.as_slice(),
            floor,
        );
        if counted {
            self.air.count_accepted();
        }
        let found = found?;
        let (t0, t1) = (st.t0, st.t1());
        let point_at = |dense: &dyn Fn(f64) -> FlightState, t: f64| {
            let z = dense(t);
            Ok(recorder::flight_point(t, &z, mode, &ff.eval(mode, t, &z)?, false))
        };
        let gap = |o: &FlightObs| (o.ev.gap, o.ev.gap_dot);
        let true_gap = |t: f64, z: &FlightState| Ok(model.flight_rows(mode.contact, model.holder(t), z).gap);
        match found {
            Found::TooLong => {
                self.air.retry_shorter(SHRINK_FROM_REST);
                Ok(Stepped::On)
            }
            Found::None => {
                if self.rec.traces() || self.observed {
                    let st = lazy.prepared()?;
                    let dense = |t: f64| st.dense(t);
                    self.rec.segment(mode, t0, t1, |t| point_at(&dense, t))?;
                    observer(&StepView {
                        t0,
                        t1,
                        mode,
                        dense: &|t| angles(&dense(t)),
                        flight: Some(&dense),
                        event: None,
                        t_dense: None,
                        armed: None,
                        stiffness: st.stiffness(),
                    });
                } else {
                    self.rec.segment_time(mode, t0, t1);
                }
                self.rec.flight_point(t1, &st.y1, mode, &obs1.ev, false);
                let dense = |t: f64| lazy.dense(t);
                self.rec.gap_peaks(t0, st.h, gap(&self.air_obs), gap(&obs1), |t| true_gap(t, &dense(t)?))?;
                self.air.accept();
                self.air_obs = obs1;
                Ok(Stepped::On)
            }
            Found::Event(c, at) => {
                let st = lazy.prepared()?;
                let dense = |t: f64| st.dense(t);
                self.rec.segment(mode, t0, at.t.min(t1), |t| point_at(&dense, t))?;
                observer(&StepView {
                    t0,
                    t1: at.t,
                    mode,
                    dense: &|t| angles(&dense(t)),
                    flight: Some(&dense),
                    event: Some(c.guard),
                    t_dense: Some(at.t_dense),
                    armed: None,
                    stiffness: st.stiffness(),
                });
                let obs = ff.observe(mode, at.t, &at.x)?;
                self.rec.gap_peaks(t0, at.t - t0, gap(&self.air_obs), gap(&obs), |t| true_gap(t, &dense(t)))?;
                self.air.accept_to(at.t, at.x);
                self.apply_in_flight(c.guard, &obs, at.t_dense, at.iterations, 1)
            }
        }
    }

    /// The initial state in stick (by default the static equilibrium), then whatever switches
    /// it needs at t = 0.
    fn start(&mut self, start: Start) -> Result<(), SolveError> {
        let model = self.model();
        if let Start::Dropped { gap } = start {
            let q = model.p.theta0();
            let mut z = model.lift(0.0, &[-q, 0.0, -q, 0.0]);
            z[4] -= gap / q.cos();
            self.air.x = z;
            self.mode = Mode { tip: Tip::Flight, contact: Contact::Free };
            self.rec.summary.n_initial = 0.0;
            self.settle_in_flight(0)?;
            let ev = self.flight.eval(self.mode, 0.0, &z)?;
            self.rec.start_trace(recorder::flight_point(0.0, &z, self.mode, &ev, false));
            return Ok(());
        }
        let (theta, phi, contact) = match start {
            Start::Equilibrium => {
                let eq = equilibrium::press(&model.p)?;
                (eq.theta, eq.phi, eq.contact)
            }
            Start::Stuck { theta, phi } => (theta, phi, Contact::of(theta + model.p.theta0(), model.theta_c)),
            Start::Dropped { .. } => unreachable!("started above"),
        };
        let x = [theta, 0.0, phi, 0.0];
        self.glass.x = x;
        let alpha = model.rows(contact, 0.0, &x).2[0];
        self.mode = Mode { tip: Tip::Stick { alpha }, contact };
        self.rec.summary.n_initial = self.flow.eval(self.mode, 0.0, &x)?.n;
        if let Stepped::Jumped = self.settle(0, false)? {
            return Err(SolveError::InitialState { reason: "the blade jumps at t = 0".into() });
        }
        if self.mode.tip.is_flight() || self.rec.summary.t_jump.is_some() {
            return Err(SolveError::InitialState { reason: "the blade lifts off at t = 0".into() });
        }
        // The first trace point is the state after any switch at t = 0.
        self.rec.start_trace(recorder::glass_point(model, 0.0, &self.glass.x, self.mode, &self.obs.ev, false));
        Ok(())
    }

    /// Applies the rule for `guard` on the glass at the current point and records the event.
    fn apply(&mut self, guard: Guard, obs: &Obs, t_dense: f64, iterations: u32) -> Result<Applied, SolveError> {
        let (before, t, x, model) = (self.mode, self.glass.t, self.glass.x, self.model());
        let (fired, release) = match switching::fire(self.flow, self.mode, guard, t, &x, obs) {
            // After the first lift-off, where no friction state is consistent but the free tip
            // would accelerate away from the glass, it leaves it (MODEL.md, "After the lift-off").
            Err(e @ SolveError::InconsistentFriction { .. })
                if self.span.after_jump == AfterJump::Continue && self.rec.summary.t_jump.is_some() =>
            {
                if !self.leaves_glass(t, &x)? {
                    return Err(e);
                }
                (Fired::Jump, true)
            }
            r => (r?, false),
        };
        let (kind, after) = match fired {
            Fired::Jump => (EventKind::Jump, before),
            Fired::Switch(m, k) => (k, m),
        };
        self.mode = after;
        let (v, d) = obs.of(guard);
        // Located by the landing, or switched at once where the guard was already violated.
        self.record(Event {
            kind,
            guard,
            t,
            x,
            before,
            after,
            residual: v.abs() / guard.scale(model),
            rate: d / guard.scale(model),
            t_dense,
            slack_iterations: iterations,
        })?;
        if kind != EventKind::Jump {
            return Ok(Applied::Switched(matches!(
                kind,
                EventKind::StickToSlip | EventKind::SlipRest | EventKind::SlipReversal
            )));
        }
        if self.rec.summary.t_jump.is_none() {
            let [y, yd, _] = model.holder(t);
            let s = &mut self.rec.summary;
            s.status = Status::Jumped;
            s.t_jump = Some(t);
            s.y_jump = Some(y);
            s.dir_jump = Some(if yd >= 0.0 { 1 } else { -1 });
            s.theta_jump_deg = Some(x[0].to_degrees());
            s.phi_jump_deg = Some(x[2].to_degrees());
            s.theta0_jump_deg = Some(model.attack_angle(t).to_degrees());
            let g = &self.glass;
            self.held = margin::held_min(&model.p, before.contact, g.method, g.limits, (t, x, g.h), self.span.t_end);
        }
        self.rec.point(model, t, &x, self.mode, &obs.ev, true);
        Ok(match self.span.after_jump {
            AfterJump::Stop => Applied::Jumped,
            AfterJump::Continue => Applied::LiftOff { release },
        })
    }

    /// Whether the free tip at (t, x) on the glass would accelerate away from it.
    fn leaves_glass(&self, t: f64, x: &State) -> Result<bool, SolveError> {
        let p = &self.model().p;
        let free = self.flight.eval(Mode { tip: Tip::Flight, ..self.mode }, t, &self.model().lift(t, x))?;
        Ok(free.gap_acc > ON_SURFACE * p.l2 / (p.time_scale() * p.time_scale()))
    }

    /// Records an event; too many events, or events accumulating in a short span, end the run.
    fn record(&mut self, e: Event) -> Result<(), SolveError> {
        let located = e.slack_iterations > 0 || e.t_dense != e.t;
        let (kind, t) = (e.kind, e.t);
        self.rec.event(e, located);
        if kind == EventKind::Jump && self.span.after_jump == AfterJump::Stop {
            return Ok(());
        }
        let ev = &self.rec.events;
        if ev.len() as u64 > self.opts.max_events {
            return Err(SolveError::TooManyEvents { t, max: self.opts.max_events });
        }
        let span = ZENO_SPAN * self.model().p.time_scale();
        if ev.len() >= ZENO_EVENTS && t - ev[ev.len() - ZENO_EVENTS].t < span {
            return Err(SolveError::Zeno { t, count: ZENO_EVENTS, span, mode: self.mode });
        }
        Ok(())
    }

    /// Switches while a guard of the current state on the glass must fire at the current point,
    /// at most [`MAX_SWITCHES_AT_ONCE`] times in all; then restarts the integrator there.
    fn settle(&mut self, mut count: u32, mut from_rest: bool) -> Result<Stepped, SolveError> {
        loop {
            let (t, x, model) = (self.glass.t, self.glass.x, self.model());
            let obs = self.flow.observe(self.mode, t, &x)?;
            let armed = if from_rest { switching::armed_from_rest(self.flow, self.mode, &obs) } else { None };
            if let Some(g) = switching::violated(model, self.mode, &obs, armed, |_| true) {
                count += 1;
                if count > MAX_SWITCHES_AT_ONCE {
                    return Err(SolveError::Chattering { t, count, mode: self.mode });
                }
                let (before, recorded) = (self.mode, self.rec.events.len());
                match self.apply(g, &obs, t, 0)? {
                    Applied::Jumped => return Ok(Stepped::Jumped),
                    Applied::LiftOff { release } => return self.lift_off(count, release),
                    Applied::Switched(rest) if self.mode != before => {
                        from_rest = rest;
                        continue;
                    }
                    // The switch left the state as it was (the tip, at rest only within the
                    // stick drift, slips on the same way): the state is settled.
                    Applied::Switched(_) => self.rec.events.truncate(recorded),
                }
            }
            self.glass.restart(obs.ev.xdot);
            self.obs = obs;
            self.armed = armed;
            self.rec.point(model, t, &x, self.mode, &obs.ev, t > 0.0);
            return Ok(Stepped::On);
        }
    }

    /// The blade leaves the glass at the current point (N = 0, `after_jump: continue`): the
    /// flight starts with the head where the tip on the glass put it, where flight and contact
    /// are exclusive there (`switching::check_exclusive`; a `release` from a state with no
    /// consistent friction is checked by `leaves_glass`); `count` switches so far at this
    /// instant.
    fn lift_off(&mut self, count: u32, release: bool) -> Result<Stepped, SolveError> {
        let (t, x) = (self.glass.t, self.glass.x);
        if !release {
            switching::check_exclusive(self.flow, self.mode, t, &x, "lift-off")?;
        }
        self.air = Stepper::carry_on(&self.glass, self.air.limits, self.model().lift(t, &x));
        self.mode = Mode { tip: Tip::Flight, contact: self.mode.contact };
        self.armed = None;
        self.settle_in_flight(count)
    }

    /// Switches while a guard in flight must fire at the current point (counting on from
    /// `count`), then restarts the integrator there.
    fn settle_in_flight(&mut self, mut count: u32) -> Result<Stepped, SolveError> {
        let (t, z) = (self.air.t, self.air.x);
        let obs = self.flight.observe(self.mode, t, &z)?;
        if let Some(g) = switching::violated(self.model(), self.mode, &obs, None, |_| true) {
            count += 1;
            if count > MAX_SWITCHES_AT_ONCE {
                return Err(SolveError::Chattering { t, count, mode: self.mode });
            }
            return self.apply_in_flight(g, &obs, t, 0, count);
        }
        self.air.restart(obs.ev.zdot);
        self.air_obs = obs;
        self.rec.flight_point(t, &z, self.mode, &obs.ev, true);
        Ok(Stepped::On)
    }

    /// Applies the rule for `guard` in flight at the current point, whose guards are `obs`: a
    /// landing (an impact, then a rebound or the tip on the glass) or a shoulder contact.
    fn apply_in_flight(
        &mut self,
        guard: Guard,
        obs: &FlightObs,
        t_dense: f64,
        iterations: u32,
        count: u32,
    ) -> Result<Stepped, SolveError> {
        let (before, t, z, model) = (self.mode, self.air.t, self.air.x, self.model());
        let (v, d) = obs.of(guard);
        let mut event = Event {
            kind: EventKind::ContactOn,
            guard,
            t,
            x: angles(&z),
            before,
            after: before,
            residual: v.abs() / guard.scale(model),
            rate: d / guard.scale(model),
            t_dense,
            slack_iterations: iterations,
        };
        if let Some((after, kind)) = switching::shoulder(before, guard) {
            self.mode = after;
            self.record(Event { kind, after, ..event })?;
            return self.settle_in_flight(count);
        }
        debug_assert_eq!(guard, Guard::Landing);
        // The impact (Routh's process, energetic restitution). After it the tip leaves the glass
        // again where it rebounds, or, without a rebound, where the free tip would accelerate
        // away from the glass (the limit of a vanishing restitution: MODEL.md, "Landing"). A
        // landing at rest (slower than REST_IMPACT) does not rebound and stays on the glass
        // where contact is consistent: there bounces and hops accumulate, and they end in
        // contact.
        let p = &model.p;
        let speed = -obs.ev.gap_dot;
        let at_rest = speed <= REST_IMPACT * p.amplitude * p.omega;
        let e = if at_rest { 0.0 } else { p.restitution };
        let impact = flight::impact(model, before, t, &z, e, model.mu_max)?;
        self.rec.impact(speed.max(0.0));
        let leaves = if at_rest {
            false
        } else if e > 0.0 && impact.gap_dot_after > 0.0 {
            true
        } else {
            let free = self.flight.eval(before, t, &impact.after)?;
            free.gap_acc > ON_SURFACE * p.l2 / (p.time_scale() * p.time_scale())
        };
        if leaves {
            self.air.x = impact.after;
            self.record(Event { kind: EventKind::Bounce, ..event })?;
            return self.settle_in_flight(count);
        }
        // On the glass: slip the way the tip moves, or the slip→stick rule where it lands at rest.
        let x = angles(&impact.after);
        let (after, from_rest) = switching::landed(self.flow, before.contact, t, &x)?;
        if !after.tip.is_stick() {
            switching::check_exclusive(self.flow, after, t, &x, "landing")?;
        }
        self.glass = Stepper::carry_on(&self.air, self.glass.limits, x);
        self.mode = after;
        event.kind = EventKind::Landing;
        event.after = after;
        self.record(event)?;
        self.settle(count, from_rest)
    }

    fn finish(mut self, outcome: Result<(), SolveError>) -> Run {
        let (stick_time, dip_min) = (self.rec.stick_time(), self.rec.dip_min());
        let counts = self.flow.counts();
        let (t, live) = if self.mode.tip.is_flight() {
            (self.air.t, (self.air.accepted(), self.air.rejected))
        } else {
            (self.glass.t, (self.glass.accepted(), self.glass.rejected))
        };
        let failed = outcome.is_err();
        let flight = (self.span.after_jump == AfterJump::Continue).then(|| {
            let on_glass = (!failed).then_some(!self.mode.tip.is_flight());
            self.rec.flight_summary(t, on_glass, self.model().p.period())
        });
        let s = &mut self.rec.summary;
        match outcome {
            Ok(()) if s.t_jump.is_some() => s.status = Status::Jumped,
            Ok(()) => s.status = Status::NoJump,
            Err(e) => {
                s.status = Status::Failed;
                s.error_kind = Some(e.kind());
                s.error = Some(e.to_string());
            }
        }
        s.t_reached = t;
        s.stick_fraction = if t > 0.0 { stick_time / t } else { 0.0 };
        (s.rhs_evals, s.dual_evals) = counts;
        (s.steps_accepted, s.steps_rejected) = live;
        s.flight = flight;
        let margin = s.n_min.min(dip_min);
        s.jump_margin = match s.status {
            Status::NoJump => Some(margin).filter(|m| m.is_finite()),
            Status::Jumped => self.held,
            Status::Failed => None,
        };
        if !s.n_min.is_finite() {
            s.n_min = f64::NAN;
            s.n_max = f64::NAN;
        }
        Run { events: self.rec.events, trace: self.rec.trace, summary: self.rec.summary }
    }
}
