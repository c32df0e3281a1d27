//! The hybrid simulation loop: step → detect → locate → switch → record, until t_end, a jump,
//! or a failure. Each part lives in its own module: the adaptive step (`integrate::stepper`),
//! crossing detection (`detect`), location (`locate`), the switching rules of Section 4.2
//! (`switching`), the recorder (`recorder`) and the jump margin's held flow (`margin`). What the
//! loop guarantees is stated in MODEL.md ("Guarantees of the event machinery"); every loop
//! below has a named bound.

use crate::detect::{self, Crossing, Ends};
use crate::equilibrium;
use crate::error::{ParamError, SolveError};
use crate::events::{GUARDS, Guard, Inputs};
use crate::flow::{Flow, Obs};
use crate::integrate::State;
use crate::integrate::dop853::DOP853;
use crate::integrate::dopri5::DP5;
use crate::integrate::lazy::LazyStep;
use crate::integrate::rk::Step;
use crate::integrate::rk::{MAX_STAGES, Method};
use crate::integrate::stepper::{Limits, Stages, Stepper};
use crate::integrate::tsit5::TSIT5;
use crate::integrate::vern6::VERN6;
use crate::locate::{self, Located};
use crate::margin::{self, normal};
use crate::mode::{Contact, Friction, Mode};
use crate::model::Model;
use crate::options::{MethodName, SolverOptions};
use crate::params::Params;
use crate::record::{Event, EventKind, Run};
use crate::recorder::{Observer, Recorder, StepView};
use crate::summary::Status;
use crate::switching::{self, Fired};

/// Most switches allowed at one instant before the run is declared chattering.
pub const MAX_SWITCHES_AT_ONCE: u32 = 4;
/// Events accumulate (Zeno) when this many fall within [`ZENO_SPAN`] time scales T.
pub const ZENO_EVENTS: usize = 16;
pub const ZENO_SPAN: f64 = 1e-3;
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
}

/// Runs one simulation over [0, t_end] from the static equilibrium. Invalid input is an error; a
/// numerical failure is a run with `status = Failed` and its reason.
pub fn simulate(p: &Params, opts: &SolverOptions, t_end: f64, trace_dt: Option<f64>) -> Result<Run, ParamError> {
    simulate_from(p, opts, t_end, trace_dt, Start::Equilibrium)
}

/// [`simulate`] from a given start.
pub fn simulate_from(
    p: &Params,
    opts: &SolverOptions,
    t_end: f64,
    trace_dt: Option<f64>,
    start: Start,
) -> Result<Run, ParamError> {
    run(p, opts, t_end, trace_dt, start, None)
}

/// [`simulate_from`], calling `observer` with every accepted step (the property tests scan it).
pub fn simulate_observed(
    p: &Params,
    opts: &SolverOptions,
    t_end: f64,
    trace_dt: Option<f64>,
    start: Start,
    observer: Observer<'_>,
) -> Result<Run, ParamError> {
    run(p, opts, t_end, trace_dt, start, Some(observer))
}

fn run(
    p: &Params,
    opts: &SolverOptions,
    t_end: f64,
    trace_dt: Option<f64>,
    start: Start,
    observer: Option<Observer<'_>>,
) -> Result<Run, ParamError> {
    p.validate()?;
    opts.validate()?;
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
    let model = Model::new(p);
    let flow = Flow::new(&model);
    /// Runs the loop with one method (the loop is generic over its stage count).
    fn with<const S: usize>(
        flow: &Flow<'_>,
        method: &'static Method<S>,
        opts: &SolverOptions,
        t_end: f64,
        trace_dt: Option<f64>,
        start: Start,
        observer: Option<Observer<'_>>,
    ) -> Run {
        let mut sim = Sim::new(flow, method, opts, t_end, trace_dt, observer.is_some());
        let mut none = |_: &StepView<'_>| {};
        let outcome = sim.run(start, observer.unwrap_or(&mut none));
        sim.finish(outcome)
    }
    Ok(match opts.method {
        MethodName::Dp5 => with(&flow, &DP5, opts, t_end, trace_dt, start, observer),
        MethodName::Tsit5 => with(&flow, &TSIT5, opts, t_end, trace_dt, start, observer),
        MethodName::Vern6 => with(&flow, &VERN6, opts, t_end, trace_dt, start, observer),
        MethodName::Dop853 => with(&flow, &DOP853, opts, t_end, trace_dt, start, observer),
    })
}

/// The stages of a trial step in one mode, each also sampling the mode's guards at its point:
/// free samples for detection (the stages evaluate the model there anyway; only the guards of
/// the mode are sampled, as detection reads no others).
struct Sampled<'f, const S: usize> {
    flow: &'f Flow<'f>,
    mode: Mode,
    guards: &'f [Guard],
    t0: f64,
    h: f64,
    /// (s in (0, 1), guard values) of the interior stages so far.
    interior: [(f64, [f64; GUARDS]); S],
    n: usize,
}

impl<'f, const S: usize> Sampled<'f, S> {
    fn new(flow: &'f Flow<'f>, mode: Mode, guards: &'f [Guard]) -> Self {
        const { assert!(S <= MAX_STAGES) };
        Sampled { flow, mode, guards, t0: 0.0, h: 0.0, interior: [(0.0, [0.0; GUARDS]); S], n: 0 }
    }

    /// The samples of the last trial, in time order.
    fn sorted(&mut self) -> &[(f64, [f64; GUARDS])] {
        let interior = &mut self.interior[..self.n];
        interior.sort_by(|a, b| a.0.total_cmp(&b.0));
        interior
    }
}

impl<const S: usize> Stages<4> for Sampled<'_, S> {
    fn begin(&mut self, t0: f64, h: f64) {
        (self.t0, self.h, self.n) = (t0, h, 0);
    }
    fn eval(&mut self, t: f64, x: &State) -> Result<State, SolveError> {
        let (flow, mode, model) = (self.flow, self.mode, self.flow.model);
        let e = flow.eval(mode, t, x)?;
        let s = (t - self.t0) / self.h;
        if s > 0.0 && s < 1.0 {
            let inputs = Inputs { theta: x[0], theta0: model.attack_angle(t), v3d: e.v3d, forces: Some((e.n, e.f)) };
            let (at, values) = &mut self.interior[self.n];
            *at = s;
            for g in self.guards {
                values[g.index()] = g.value(model, mode, &inputs);
            }
            self.n += 1;
        }
        Ok(e.xdot)
    }
}

/// Where one step of the loop left the run.
enum Stepped {
    /// The run goes on (a step accepted or retried shorter, or an event switched).
    On,
    /// The blade jumped.
    Jumped,
}

/// What one trial step holds: no crossing, the first crossing located inside it, or a crossing
/// it is too long to decide (to be retried shorter).
enum Found {
    None,
    Event(Crossing, Located<4>),
    TooLong,
}

/// The state of one run.
struct Sim<'a, const S: usize> {
    flow: &'a Flow<'a>,
    opts: &'a SolverOptions,
    t_end: f64,
    stepper: Stepper<4, S>,
    mode: Mode,
    /// The guards and the evaluation at the current point.
    obs: Obs,
    rec: Recorder,
    /// Whether an observer sees every step's interpolant (which then is always prepared).
    observed: bool,
    /// The slip→stick guard of a slip from rest, armed with its band until it has left its
    /// surface (the tip moves its way) or another event happens.
    armed: Option<(Guard, f64)>,
}

impl<'a, const S: usize> Sim<'a, S> {
    fn new(
        flow: &'a Flow<'a>,
        method: &'static Method<S>,
        opts: &'a SolverOptions,
        t_end: f64,
        trace_dt: Option<f64>,
        observed: bool,
    ) -> Self {
        let p = &flow.model.p;
        let ts = p.time_scale();
        let limits = Limits {
            rtol: opts.rtol,
            atol: [opts.atol, opts.atol / ts, opts.atol, opts.atol / ts],
            h_max: opts.h_max.unwrap_or(p.period() / 200.0),
            max_steps: opts.max_steps,
            time_scale: ts,
            fail_on_stage_error: false,
        };
        Sim {
            flow,
            opts,
            t_end,
            stepper: Stepper::new(method, limits, 0.0, [0.0; 4], FIRST_STEP * ts),
            mode: Mode { friction: Friction::Stick { alpha: 0.0 }, contact: Contact::Free },
            obs: Obs::default(),
            rec: Recorder::new(t_end, trace_dt),
            observed,
            armed: None,
        }
    }

    fn t(&self) -> f64 {
        self.stepper.t
    }

    fn run(&mut self, start: Start, observer: Observer<'_>) -> Result<(), SolveError> {
        self.start(start)?;
        loop {
            let (t, x) = (self.stepper.t, self.stepper.x);
            if !(t.is_finite() && x.iter().all(|v| v.is_finite())) {
                return Err(SolveError::NonFinite { t, mode: self.mode });
            }
            if t >= self.t_end {
                return Ok(());
            }
            if let Stepped::Jumped = self.step(observer)? {
                self.rec.summary.status = Status::Jumped;
                return Ok(());
            }
        }
    }

    /// One step: a trial that passes the error test, then accepted to its end, up to an event
    /// in it (which switches), or retried shorter where it is too long for its events.
    fn step(&mut self, observer: Observer<'_>) -> Result<Stepped, SolveError> {
        let (flow, mode) = (self.flow, self.mode);
        let (guards, n_guards) = Guard::active(mode);
        let mut stages = Sampled::<S>::new(flow, mode, &guards[..n_guards]);
        self.stepper.trial(&mut stages, self.t_end, mode)?;
        let st = self.stepper.current();
        let obs1 = flow.observe_with(mode, st.t1(), &st.y1, &st.f1)?;
        // The interpolant, its extra stages computed when first used (or always, if observed).
        let rhs = |t: f64, x: &State| flow.eval(mode, t, x).map(|e| e.xdot);
        let lazy = LazyStep::new(st, self.observed, &rhs)?;
        let found = self.find(&lazy, stages.sorted(), &obs1, &guards[..n_guards])?;
        let (t0, t1) = (st.t0, st.t1());
        match found {
            Found::TooLong => {
                self.stepper.retry_shorter(SHRINK_FROM_REST);
                Ok(Stepped::On)
            }
            Found::None => {
                if self.rec.traces() || self.observed {
                    let st = lazy.prepared()?;
                    let dense = |t: f64| st.dense(t);
                    self.rec.segment(flow, mode, t0, t1, &dense)?;
                    let view = StepView { t0, t1, mode, dense: &dense, event: None, t_dense: None, armed: self.armed };
                    observer(&view);
                } else {
                    self.rec.segment_time(mode, t0, t1);
                }
                self.rec.point(t1, &st.y1, mode, &obs1.ev, false);
                let dense = |t: f64| lazy.dense(t);
                self.rec.dips(t0, st.h, normal(&self.obs), normal(&obs1), |t| true_n(flow, mode, t, &dense(t)?))?;
                self.stepper.accept();
                self.obs = obs1;
                // The armed guard stays armed until it has left its surface.
                self.armed = self.armed.filter(|&(g, band)| obs1.of(g).0 >= -band);
                Ok(Stepped::On)
            }
            Found::Event(c, at) => {
                let st = lazy.prepared()?;
                let dense = |t: f64| st.dense(t);
                self.rec.segment(flow, mode, t0, at.t.min(t1), &dense)?;
                let view = StepView {
                    t0,
                    t1: at.t,
                    mode,
                    dense: &dense,
                    event: Some(c.guard),
                    t_dense: Some(at.t_dense),
                    armed: self.armed,
                };
                observer(&view);
                // The event point's guards, and N's dips in the segment up to it.
                let obs = flow.observe(mode, at.t, &at.x)?;
                self.rec.dips(t0, at.t - t0, normal(&self.obs), normal(&obs), |t| true_n(flow, mode, t, &dense(t)))?;
                self.stepper.accept_to(at.t, at.x);
                self.switch(c.guard, &at, &obs)
            }
        }
    }

    /// The first crossing of the mode's `guards` in a trial, located; or that the trial is too
    /// long to decide one (a guard rising from its surface with no sample below it, or a
    /// grazing crossing the re-integrated trajectory does not reach), above the step floor.
    fn find<F>(
        &self,
        lazy: &LazyStep<'_, '_, 4, S, F>,
        interior: &[(f64, [f64; GUARDS])],
        obs1: &Obs,
        guards: &[Guard],
    ) -> Result<Found, SolveError>
    where
        F: Fn(f64, &State) -> Result<State, SolveError>,
    {
        let (flow, mode, model) = (self.flow, self.mode, self.flow.model);
        let st: &Step<4, S> = lazy.raw();
        let long = st.h > REST_STEP_FLOOR * model.p.time_scale();
        let ends = Ends {
            t0: st.t0,
            h: st.h,
            g0: &self.obs.g,
            d0: &self.obs.gd,
            g1: &obs1.g,
            d1: &obs1.gd,
            interior,
            armed: self.armed,
        };
        let found =
            detect::crossings(guards, &ends, mode, |g| g.scale(model), |g, t| flow.guard(g, mode, t, &lazy.dense(t)?))?;
        if found.iter().any(|c| c.kind == detect::Kind::Unresolved) && long {
            return Ok(Found::TooLong);
        }
        let first = if found.is_empty() { None } else { locate::first_root(flow, mode, lazy.prepared()?, &found)? };
        let Some((c, t_dense)) = first else { return Ok(Found::None) };
        let st = lazy.prepared()?;
        let at = if c.kind != detect::Kind::Bracket {
            // Past its surface at the step's start: it switches there.
            Located { t: st.t0, x: st.y0, t_dense: st.t0, iterations: 0 }
        } else {
            match locate::locate::<4, 5, S>(flow, self.stepper.method, mode, st, &self.stepper.k1, &c, t_dense) {
                // A crossing the re-integrated trajectory does not reach (a grazing touch on the
                // interpolant): the step is too coarse to decide it; retry it shorter.
                Err(SolveError::EventNotLocated { .. }) if long => return Ok(Found::TooLong),
                r => r?,
            }
        };
        Ok(Found::Event(c, at))
    }

    /// The initial state in stick (by default the static equilibrium), then whatever switches
    /// it needs at t = 0.
    fn start(&mut self, start: Start) -> Result<(), SolveError> {
        let model = self.flow.model;
        let (theta, phi, contact) = match start {
            Start::Equilibrium => {
                let eq = equilibrium::press(&model.p)?;
                (eq.theta, eq.phi, eq.contact)
            }
            Start::Stuck { theta, phi } => (theta, phi, Contact::of(theta + model.p.theta0(), model.theta_c)),
        };
        let x = [theta, 0.0, phi, 0.0];
        self.stepper.x = x;
        let alpha = model.rows(contact, 0.0, &x).2[0];
        self.mode = Mode { friction: Friction::Stick { alpha }, contact };
        self.rec.summary.n_initial = self.flow.eval(self.mode, 0.0, &x)?.n;
        if let Stepped::Jumped = self.settle(0, false)? {
            return Err(SolveError::InitialState { reason: "the blade jumps at t = 0".into() });
        }
        // The first trace point is the state after any switch at t = 0.
        self.rec.start_trace(&self.stepper.x, self.mode, &self.obs.ev);
        Ok(())
    }

    /// Fires `guard` at the located point, whose guards are `obs`, records the event, then
    /// settles.
    fn switch(&mut self, guard: Guard, at: &Located<4>, obs: &Obs) -> Result<Stepped, SolveError> {
        match self.apply(guard, obs, at.t_dense, at.iterations)? {
            None => Ok(Stepped::Jumped),
            Some(from_rest) => self.settle(1, from_rest),
        }
    }

    /// Applies the rule for `guard` at the current point and records the event. `None` when the
    /// blade jumped; otherwise whether the new state is a slip from rest.
    fn apply(&mut self, guard: Guard, obs: &Obs, t_dense: f64, iterations: u32) -> Result<Option<bool>, SolveError> {
        let (before, t, x) = (self.mode, self.stepper.t, self.stepper.x);
        let fired = switching::fire(self.flow, self.mode, guard, t, &x, obs)?;
        let (kind, after) = match fired {
            Fired::Jump => (EventKind::Jump, before),
            Fired::Switch(m, k) => (k, m),
        };
        self.mode = after;
        let (v, d) = obs.of(guard);
        let scale = guard.scale(self.flow.model);
        // Located by the landing, or switched at once where the guard was already violated.
        let located = iterations > 0 || t_dense != t;
        let event = Event {
            kind,
            guard,
            t,
            x,
            before,
            after,
            residual: v.abs() / scale,
            rate: d / scale,
            t_dense,
            slack_iterations: iterations,
        };
        self.rec.event(event, located);
        if kind != EventKind::Jump {
            self.check_accumulation()?;
        }
        if kind == EventKind::Jump {
            let model = self.flow.model;
            let [y, yd, _] = model.holder(t);
            let s = &mut self.rec.summary;
            s.t_jump = Some(t);
            s.y_jump = Some(y);
            s.dir_jump = Some(if yd >= 0.0 { 1 } else { -1 });
            s.theta_jump_deg = Some(x[0].to_degrees());
            s.phi_jump_deg = Some(x[2].to_degrees());
            s.theta0_jump_deg = Some(model.attack_angle(t).to_degrees());
            self.rec.point(t, &x, self.mode, &obs.ev, true);
            return Ok(None);
        }
        Ok(Some(matches!(kind, EventKind::StickToSlip | EventKind::SlipRest | EventKind::SlipReversal)))
    }

    /// Too many events, or events accumulating in a short span, end the run.
    fn check_accumulation(&self) -> Result<(), SolveError> {
        let ev = &self.rec.events;
        let t = self.t();
        if ev.len() as u64 > self.opts.max_events {
            return Err(SolveError::TooManyEvents { t, max: self.opts.max_events });
        }
        let span = ZENO_SPAN * self.flow.model.p.time_scale();
        if ev.len() >= ZENO_EVENTS && t - ev[ev.len() - ZENO_EVENTS].t < span {
            return Err(SolveError::Zeno { t, count: ZENO_EVENTS, span, mode: self.mode });
        }
        Ok(())
    }

    /// Switches while a guard of the current state must fire at the current point, at most
    /// [`MAX_SWITCHES_AT_ONCE`] times in all; then restarts the integrator there.
    fn settle(&mut self, mut count: u32, mut from_rest: bool) -> Result<Stepped, SolveError> {
        loop {
            let (t, x) = (self.stepper.t, self.stepper.x);
            let obs = self.flow.observe(self.mode, t, &x)?;
            let armed = if from_rest { switching::armed_from_rest(self.flow, self.mode, &obs) } else { None };
            if let Some(g) = switching::violated(self.flow, self.mode, &obs, armed, |_| true) {
                count += 1;
                if count > MAX_SWITCHES_AT_ONCE {
                    return Err(SolveError::Chattering { t, count, mode: self.mode });
                }
                let (before, recorded) = (self.mode, self.rec.events.len());
                let Some(rest) = self.apply(g, &obs, t, 0)? else { return Ok(Stepped::Jumped) };
                if self.mode != before {
                    from_rest = rest;
                    continue;
                }
                // The switch left the state as it was (the tip, at rest only within the stick
                // drift, slips on the same way): the state is settled.
                self.rec.events.truncate(recorded);
            }
            self.stepper.restart(obs.ev.xdot);
            self.obs = obs;
            self.armed = armed;
            self.rec.point(t, &x, self.mode, &obs.ev, t > 0.0);
            return Ok(Stepped::On);
        }
    }

    fn finish(mut self, outcome: Result<(), SolveError>) -> Run {
        let (stick_time, dip_min) = (self.rec.stick_time(), self.rec.dip_min());
        // After the counts: the held flow is not part of the run.
        let counts = self.flow.counts();
        let jumped = outcome.is_ok() && self.rec.summary.status == Status::Jumped;
        let held = if jumped {
            let (p, st) = (&self.flow.model.p, &self.stepper);
            let at = (st.t, st.x, st.h);
            margin::held_min(p, self.mode.contact, st.method, st.limits, at, self.t_end)
        } else {
            None
        };
        let t = self.t();
        let s = &mut self.rec.summary;
        match outcome {
            Ok(()) if jumped => {}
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
        (s.steps_accepted, s.steps_rejected) = (self.stepper.accepted, self.stepper.rejected);
        let margin = s.n_min.min(dip_min);
        s.jump_margin = match s.status {
            Status::NoJump => Some(margin).filter(|m| m.is_finite()),
            Status::Jumped => held,
            Status::Failed => None,
        };
        if !s.n_min.is_finite() {
            s.n_min = f64::NAN;
            s.n_max = f64::NAN;
        }
        Run { events: self.rec.events, trace: self.rec.trace, summary: self.rec.summary }
    }
}
