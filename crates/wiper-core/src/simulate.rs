//! The hybrid simulation loop: step → detect → locate → switch → record, until t_end, a jump,
//! or a failure. Each part lives in its own module: the step and its controller
//! (`integrate`), crossing detection (`detect`), location (`locate`), the switching rules of
//! Section 4.2 (`switching`) and the recorder (`recorder`). What the loop guarantees is stated
//! in MODEL.md ("Guarantees of the event machinery"); every loop below has a named bound.

use crate::detect::{self, Crossing, Ends};
use crate::equilibrium;
use crate::error::{ParamError, SolveError};
use crate::events::{GUARDS, Guard, Inputs};
use crate::flow::{Flow, Obs};
use crate::integrate::State;
use crate::integrate::controller::{Controller, step_error_norm};
use crate::integrate::dop853::DOP853;
use crate::integrate::dopri5::DP5;
use crate::integrate::rk::Method;
use crate::integrate::tsit5::TSIT5;
use crate::integrate::vern6::VERN6;
use crate::locate::{self, Located};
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
/// A step that fails in a stage (a singular or non-finite system) is retried this much smaller.
const SHRINK_ON_FAILURE: f64 = 0.25;
/// The first step, in time scales T.
const FIRST_STEP: f64 = 0.1;
/// The smallest step, in ulps of max(|t|, T).
const MIN_STEP_ULPS: f64 = 16.0;
/// A step too long to show a guard leave its surface (a slip from rest begin, say), or to decide
/// a grazing crossing, is retried this much smaller, down to [`REST_STEP_FLOOR`] time scales T;
/// below that, the guard fires at the start, or the run fails as `event_not_located`.
const SHRINK_FROM_REST: f64 = 0.25;
const REST_STEP_FLOOR: f64 = 1e-6;
/// Steps of the held flow after a jump (`Sim::held_min`) before its margin is given up.
const HELD_STEPS: usize = 20_000;
/// N and Ṅ (N, N/s) from the guards: the jump guard is −N.
fn normal(obs: &Obs) -> (f64, f64) {
    let (g, d) = obs.of(Guard::Jump);
    (-g, -d)
}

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

/// A step whose interpolant's extra stages are computed when first needed (into a copy; a
/// method without extra stages uses the step itself, uncopied).
struct LazyStep<'s, 'f, const S: usize, F> {
    step: std::cell::OnceCell<crate::integrate::rk::Step<4, S>>,
    raw: &'s crate::integrate::rk::Step<4, S>,
    rhs: &'f F,
}

impl<'s, 'f, const S: usize, F: Fn(f64, &State) -> Result<State, SolveError>> LazyStep<'s, 'f, S, F> {
    fn new(raw: &'s crate::integrate::rk::Step<4, S>, eager: bool, rhs: &'f F) -> Result<Self, SolveError> {
        let lazy = LazyStep { step: std::cell::OnceCell::new(), raw, rhs };
        if eager {
            lazy.prepared()?;
        }
        Ok(lazy)
    }
    /// The step with its interpolant ready.
    fn prepared(&self) -> Result<&crate::integrate::rk::Step<4, S>, SolveError> {
        if self.raw.dense_ready() {
            return Ok(self.raw);
        }
        if let Some(s) = self.step.get() {
            return Ok(s);
        }
        let mut s = *self.raw;
        s.prepare_dense(&mut |t, x: &State| (self.rhs)(t, x))?;
        Ok(self.step.get_or_init(|| s))
    }
    fn dense(&self, t: f64) -> Result<State, SolveError> {
        Ok(self.prepared()?.dense(t))
    }
}

/// How a run ended without failing.
enum End {
    Reached,
    Jumped,
}

/// The state of one run.
struct Sim<'a, const S: usize> {
    flow: &'a Flow<'a>,
    method: &'static Method<S>,
    opts: &'a SolverOptions,
    atol: State,
    h_max: f64,
    t_end: f64,
    t: f64,
    x: State,
    mode: Mode,
    /// f and the guards at the current point.
    k1: State,
    obs: Obs,
    h: f64,
    ctrl: Controller,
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
        Sim {
            flow,
            method,
            opts,
            atol: [opts.atol, opts.atol / ts, opts.atol, opts.atol / ts],
            h_max: opts.h_max.unwrap_or(p.period() / 200.0),
            t_end,
            t: 0.0,
            x: [0.0; 4],
            mode: Mode { friction: Friction::Stick { alpha: 0.0 }, contact: Contact::Free },
            k1: [0.0; 4],
            obs: Obs::default(),
            h: FIRST_STEP * ts,
            ctrl: Controller::new(method.error_order),
            rec: Recorder::new(t_end, trace_dt),
            observed,
            armed: None,
        }
    }

    fn run(&mut self, start: Start, observer: Observer<'_>) -> Result<End, SolveError> {
        self.start(start)?;
        loop {
            if !(self.t.is_finite() && self.x.iter().all(|v| v.is_finite())) {
                return Err(SolveError::NonFinite { t: self.t, mode: self.mode });
            }
            if self.t >= self.t_end {
                return Ok(End::Reached);
            }
            let s = &self.rec.summary;
            if s.steps_accepted + s.steps_rejected >= self.opts.max_steps {
                return Err(SolveError::TooManySteps { t: self.t, max: self.opts.max_steps });
            }
            if let End::Jumped = self.step(observer)? {
                return Ok(End::Jumped);
            }
        }
    }

    /// One attempted step: rejected, accepted to its end, or accepted up to an event there.
    fn step(&mut self, observer: Observer<'_>) -> Result<End, SolveError> {
        let ts = self.flow.model.p.time_scale();
        let h = self.h.min(self.h_max).min(self.t_end - self.t);
        if h.is_nan() || h <= MIN_STEP_ULPS * f64::EPSILON * self.t.abs().max(ts) {
            return Err(SolveError::StepSizeTooSmall { t: self.t, h, mode: self.mode });
        }
        let (flow, mode) = (self.flow, self.mode);
        let rhs = |t: f64, x: &State| flow.eval(mode, t, x).map(|e| e.xdot);
        // The stages' guard values at interior points: free samples for detection.
        let (t0, model) = (self.t, flow.model);
        const { assert!(S <= crate::integrate::rk::MAX_STAGES) };
        let mut interior = [(0.0, [0.0; GUARDS]); S];
        let mut n_interior = 0;
        // Only the guards of this state are sampled (detection reads no others).
        let (guards, n_guards) = Guard::active(mode);
        let mut sampled = |t: f64, x: &State| {
            let e = flow.eval(mode, t, x)?;
            let s = (t - t0) / h;
            if s > 0.0 && s < 1.0 {
                let inputs =
                    Inputs { theta: x[0], theta0: model.attack_angle(t), v3d: e.v3d, forces: Some((e.n, e.f)) };
                let (at, values) = &mut interior[n_interior];
                *at = s;
                for g in &guards[..n_guards] {
                    values[g.index()] = g.value(model, mode, &inputs);
                }
                n_interior += 1;
            }
            Ok(e.xdot)
        };
        let st = match self.method.step(&mut sampled, self.t, &self.x, &self.k1, h) {
            Ok(st) => st,
            Err(SolveError::Singular { .. } | SolveError::NonFinite { .. }) => {
                // A stage left the region where the system is solvable: a smaller step.
                self.rec.summary.steps_rejected += 1;
                self.h = h * SHRINK_ON_FAILURE;
                return Ok(End::Reached);
            }
            Err(e) => return Err(e),
        };
        let err = step_error_norm(&st, self.opts.rtol, &self.atol);
        if err.is_nan() || err > 1.0 {
            self.rec.summary.steps_rejected += 1;
            self.h = self.ctrl.reject(h, err);
            return Ok(End::Reached);
        }
        let t1 = st.t1();
        let obs1 = flow.observe_with(mode, t1, &st.y1, &st.f1)?;
        // The interpolant, its extra stages computed when first used (or always, if observed).
        let lazy = LazyStep::new(&st, self.observed, &rhs)?;
        let interior = &mut interior[..n_interior];
        interior.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ends = Ends {
            t0: st.t0,
            h,
            g0: &self.obs.g,
            d0: &self.obs.gd,
            g1: &obs1.g,
            d1: &obs1.gd,
            interior,
            armed: self.armed,
        };
        let found = detect::crossings(
            &guards[..n_guards],
            &ends,
            mode,
            |g| g.scale(model),
            |g, t| flow.guard(g, mode, t, &lazy.dense(t)?),
        )?;
        if found.iter().any(|c| c.kind == detect::Kind::Unresolved) && h > REST_STEP_FLOOR * ts {
            self.rec.summary.steps_rejected += 1;
            self.h = h * SHRINK_FROM_REST;
            return Ok(End::Reached);
        }
        self.rec.summary.steps_accepted += 1;
        let first = if found.is_empty() { None } else { locate::first_root(flow, mode, lazy.prepared()?, &found)? };
        match first {
            None => {
                if self.rec.traces() || self.observed {
                    let st = lazy.prepared()?;
                    let dense = |t: f64| st.dense(t);
                    self.rec.segment(flow, mode, self.t, t1, &dense)?;
                    observer(&StepView {
                        t0: self.t,
                        t1,
                        mode,
                        dense: &dense,
                        event: None,
                        t_dense: None,
                        armed: self.armed,
                    });
                } else {
                    self.rec.segment_time(mode, self.t, t1);
                }
                self.rec.point(t1, &st.y1, mode, &obs1.ev, false);
                let dense = |t: f64| lazy.dense(t);
                self.rec.dips(self.t, h, normal(&self.obs), normal(&obs1), |t| true_n(flow, mode, t, &dense(t)?))?;
                (self.t, self.x, self.k1, self.obs) = (t1, st.y1, st.f1, obs1);
                self.h = self.ctrl.accept(h, err);
                // The armed guard stays armed until it has left its surface.
                self.armed = self.armed.filter(|&(g, band)| obs1.of(g).0 >= -band);
                Ok(End::Reached)
            }
            Some((c, t_dense)) => {
                let st = lazy.prepared()?;
                let at = match self.locate(st, &c, t_dense) {
                    // A crossing the re-integrated trajectory does not reach (a grazing touch
                    // on the interpolant): the step is too coarse to decide it; retry it shorter.
                    Err(SolveError::EventNotLocated { .. }) if h > REST_STEP_FLOOR * ts => {
                        self.rec.summary.steps_accepted -= 1;
                        self.rec.summary.steps_rejected += 1;
                        self.h = h * SHRINK_FROM_REST;
                        return Ok(End::Reached);
                    }
                    r => r?,
                };
                let dense = |t: f64| st.dense(t);
                self.rec.segment(flow, mode, self.t, at.t.min(t1), &dense)?;
                let view = StepView {
                    t0: self.t,
                    t1: at.t,
                    mode,
                    dense: &dense,
                    event: Some(c.guard),
                    t_dense: Some(at.t_dense),
                    armed: self.armed,
                };
                observer(&view);
                let t0 = self.t;
                (self.t, self.x) = (at.t, at.x);
                // The step size is kept across the event.
                self.h = h;
                self.switch(c.guard, &at, t0, &|t| st.dense(t))
            }
        }
    }

    /// Locates a crossing; one found at the step's start switches there.
    fn locate(&self, st: &crate::integrate::rk::Step<4, S>, c: &Crossing, t_dense: f64) -> Result<Located, SolveError> {
        if c.kind != detect::Kind::Bracket {
            return Ok(Located { t: st.t0, x: st.y0, t_dense: st.t0, iterations: 0 });
        }
        locate::locate(self.flow, self.method, self.mode, st, &self.k1, c, t_dense)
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
        self.x = [theta, 0.0, phi, 0.0];
        let alpha = model.rows(contact, 0.0, &self.x).2[0];
        self.mode = Mode { friction: Friction::Stick { alpha }, contact };
        self.rec.summary.n_initial = self.flow.eval(self.mode, 0.0, &self.x)?.n;
        if let End::Jumped = self.settle(0, false)? {
            return Err(SolveError::InitialState { reason: "the blade jumps at t = 0".into() });
        }
        // The first trace point is the state after any switch at t = 0.
        self.rec.start_trace(&self.x, self.mode, &self.obs.ev);
        Ok(())
    }

    /// Fires `guard` at the located point (the end of a segment from `t0`), records the event,
    /// then settles.
    fn switch(&mut self, guard: Guard, at: &Located, t0: f64, dense: &dyn Fn(f64) -> State) -> Result<End, SolveError> {
        let (flow, mode) = (self.flow, self.mode);
        let obs = flow.observe(mode, self.t, &self.x)?;
        self.rec.dips(t0, self.t - t0, normal(&self.obs), normal(&obs), |t| true_n(flow, mode, t, &dense(t)))?;
        let from_rest = self.apply(guard, &obs, at.t_dense, at.iterations)?;
        match from_rest {
            None => Ok(End::Jumped),
            Some(from_rest) => self.settle(1, from_rest),
        }
    }

    /// Applies the rule for `guard` at the current point and records the event. `None` when the
    /// blade jumped; otherwise whether the new state is a slip from rest.
    fn apply(&mut self, guard: Guard, obs: &Obs, t_dense: f64, iterations: u32) -> Result<Option<bool>, SolveError> {
        let before = self.mode;
        let fired = switching::fire(self.flow, self.mode, guard, self.t, &self.x, obs)?;
        let (kind, after) = match fired {
            Fired::Jump => (EventKind::Jump, before),
            Fired::Switch(m, k) => (k, m),
        };
        self.mode = after;
        let (v, d) = obs.of(guard);
        let scale = guard.scale(self.flow.model);
        // Located by the landing, or switched at once where the guard was already violated.
        let located = iterations > 0 || t_dense != self.t;
        let event = Event {
            kind,
            guard,
            t: self.t,
            x: self.x,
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
            let [y, yd, _] = self.flow.model.holder(self.t);
            let s = &mut self.rec.summary;
            s.t_jump = Some(self.t);
            s.y_jump = Some(y);
            s.dir_jump = Some(if yd >= 0.0 { 1 } else { -1 });
            s.theta_jump_deg = Some(self.x[0].to_degrees());
            s.phi_jump_deg = Some(self.x[2].to_degrees());
            s.theta0_jump_deg = Some(self.flow.model.attack_angle(self.t).to_degrees());
            self.rec.point(self.t, &self.x, self.mode, &obs.ev, true);
            return Ok(None);
        }
        Ok(Some(matches!(kind, EventKind::StickToSlip | EventKind::SlipRest | EventKind::SlipReversal)))
    }

    /// Too many events, or events accumulating in a short span, end the run.
    fn check_accumulation(&self) -> Result<(), SolveError> {
        let ev = &self.rec.events;
        if ev.len() as u64 > self.opts.max_events {
            return Err(SolveError::TooManyEvents { t: self.t, max: self.opts.max_events });
        }
        let span = ZENO_SPAN * self.flow.model.p.time_scale();
        if ev.len() >= ZENO_EVENTS && self.t - ev[ev.len() - ZENO_EVENTS].t < span {
            return Err(SolveError::Zeno { t: self.t, count: ZENO_EVENTS, span, mode: self.mode });
        }
        Ok(())
    }

    /// Switches while a guard of the current state must fire at the current point, at most
    /// [`MAX_SWITCHES_AT_ONCE`] times in all; then restarts the integrator there.
    fn settle(&mut self, mut count: u32, mut from_rest: bool) -> Result<End, SolveError> {
        loop {
            let obs = self.flow.observe(self.mode, self.t, &self.x)?;
            let armed = if from_rest { switching::armed_from_rest(self.flow, self.mode, &obs) } else { None };
            if let Some(g) = switching::violated(self.flow, self.mode, &obs, armed, |_| true) {
                count += 1;
                if count > MAX_SWITCHES_AT_ONCE {
                    return Err(SolveError::Chattering { t: self.t, count, mode: self.mode });
                }
                let (before, recorded) = (self.mode, self.rec.events.len());
                let Some(rest) = self.apply(g, &obs, self.t, 0)? else { return Ok(End::Jumped) };
                if self.mode != before {
                    from_rest = rest;
                    continue;
                }
                // The switch left the state as it was (the tip, at rest only within the stick
                // drift, slips on the same way): the state is settled.
                self.rec.events.truncate(recorded);
            }
            self.k1 = obs.ev.xdot;
            self.obs = obs;
            self.armed = armed;
            self.rec.point(self.t, &self.x, self.mode, &obs.ev, self.t > 0.0);
            return Ok(End::Reached);
        }
    }

    /// The jump side of the margin: from the jump, the blade held on the glass without friction
    /// (friction needs a compressive N; the slip flow with f = −μ_d N and N < 0 blows up) until
    /// N has passed its first minimum, or the span ends; the smallest N on the way (≤ 0, N).
    /// None if that flow fails or does not get there in [`HELD_STEPS`] steps. MODEL.md, "The
    /// jump margin".
    fn held_min(&self) -> Option<f64> {
        let mut p = self.flow.model.p.clone();
        (p.mu_a, p.mu_e) = (0.0, 0.0);
        let model = crate::model::Model::new(&p);
        let flow = Flow::new(&model);
        let mode = Mode { friction: Friction::Slip { dir: 1 }, contact: self.mode.contact };
        let method = self.method;
        let (mut t, mut x) = (self.t, self.x);
        let obs = flow.observe(mode, t, &x).ok()?;
        let (mut k1, mut n) = (obs.ev.xdot, normal(&obs));
        let mut lowest = n.0.min(0.0);
        let mut ctrl = Controller::new(method.error_order);
        let mut h = self.h;
        let mut rhs = |t: f64, x: &State| flow.eval(mode, t, x).map(|e| e.xdot);
        for _ in 0..HELD_STEPS {
            if t >= self.t_end {
                return Some(lowest);
            }
            let h_try = h.min(self.h_max).min(self.t_end - t);
            let st = method.step(&mut rhs, t, &x, &k1, h_try).ok()?;
            let err = step_error_norm(&st, self.opts.rtol, &self.atol);
            if err.is_nan() || err > 1.0 {
                h = ctrl.reject(h_try, err);
                continue;
            }
            let n1 = normal(&flow.observe_with(mode, st.t1(), &st.y1, &st.f1).ok()?);
            lowest = lowest.min(detect::interior_min(h_try, n, n1)).min(n1.0);
            if n1.1 >= 0.0 {
                return Some(lowest);
            }
            (t, x, k1, n) = (st.t1(), st.y1, st.f1, n1);
            h = ctrl.accept(h_try, err);
        }
        None
    }

    fn finish(mut self, outcome: Result<End, SolveError>) -> Run {
        let (stick_time, dip_min) = (self.rec.stick_time(), self.rec.dip_min());
        // After the counts: the held flow is not part of the run.
        let counts = self.flow.counts();
        let held = if matches!(outcome, Ok(End::Jumped)) { self.held_min() } else { None };
        let s = &mut self.rec.summary;
        match outcome {
            Ok(End::Reached) => s.status = Status::NoJump,
            Ok(End::Jumped) => s.status = Status::Jumped,
            Err(e) => {
                s.status = Status::Failed;
                s.error_kind = Some(e.kind());
                s.error = Some(e.to_string());
            }
        }
        s.t_reached = self.t;
        s.stick_fraction = if self.t > 0.0 { stick_time / self.t } else { 0.0 };
        (s.rhs_evals, s.dual_evals) = counts;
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
