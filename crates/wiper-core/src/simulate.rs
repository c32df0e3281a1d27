//! The hybrid simulation loop: step → detect → locate → switch → record.
//!
//! Detection uses each guard's cubic Hermite interpolant over the step (values and exact time
//! derivatives at both ends), so a guard that crosses zero and back within one step is found.
//! Location: the root on the dense output, a fresh step from the step's start to it, then the
//! slack-variable landing (Eqs. 52-55) on R = 0.

use std::cell::Cell;

use crate::detect::{first_crossing, hermite, hermite_extrema};
use crate::equilibrium;
use crate::error::{ParamError, SolveError};
use crate::events::Guard;
use crate::integrate::controller::{Controller, error_norm};
use crate::integrate::dopri5::{self, State};
use crate::integrate::slack;
use crate::mode::{Contact, Friction, Mode};
use crate::model::{Eval, Model};
use crate::options::SolverOptions;
use crate::params::Params;
use crate::real::Dual;
use crate::record::{Event, EventKind, Run, TracePoint};
use crate::summary::{Status, Summary};

/// Most switches allowed at one instant before the run is declared chattering.
const MAX_SWITCHES_AT_ONCE: u32 = 4;
/// A guard within this fraction of its scale of zero counts as on its surface.
const ON_SURFACE: f64 = 1e-10;
/// Iterations of the Illinois root finder on the dense output.
const ROOT_ITER: usize = 80;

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
    let mut sim = Sim::new(p, opts, t_end, trace_dt);
    let outcome = sim.run(start);
    Ok(sim.finish(outcome))
}

/// Values and time derivatives of every guard at one point, with the evaluation there.
#[derive(Clone, Copy, Debug)]
struct Obs {
    ev: Eval<f64>,
    g: [f64; 8],
    gd: [f64; 8],
}

const ALL_GUARDS: [Guard; 8] = [
    Guard::SlipToStick,
    Guard::StickToSlipNeg,
    Guard::StickToSlipPos,
    Guard::ContactOnPlus,
    Guard::ContactOnMinus,
    Guard::ContactOffPlus,
    Guard::ContactOffMinus,
    Guard::Jump,
];

fn gi(g: Guard) -> usize {
    ALL_GUARDS.iter().position(|&x| x == g).unwrap()
}

struct Sim {
    model: Model,
    opts: SolverOptions,
    atol: State,
    h_max: f64,
    t_end: f64,
    trace_dt: Option<f64>,
    t: f64,
    x: State,
    mode: Mode,
    alpha: f64,
    k1: State,
    obs: Option<Obs>,
    h: f64,
    ctrl: Controller,
    rhs_evals: Cell<u64>,
    dual_evals: Cell<u64>,
    events: Vec<Event>,
    trace: Vec<TracePoint>,
    next_trace: f64,
    s: Summary,
    stick_time: f64,
}

enum End {
    Reached,
    Jumped,
}

impl Sim {
    fn new(p: &Params, opts: &SolverOptions, t_end: f64, trace_dt: Option<f64>) -> Self {
        let model = Model::new(p);
        let ts = p.time_scale();
        Sim {
            atol: [opts.atol, opts.atol / ts, opts.atol, opts.atol / ts],
            h_max: opts.h_max.unwrap_or(p.period() / 200.0),
            h: 0.1 * ts,
            ctrl: Controller::default(),
            model,
            opts: opts.clone(),
            t_end,
            trace_dt,
            t: 0.0,
            x: [0.0; 4],
            mode: Mode { friction: Friction::Stick, contact: Contact::Free },
            alpha: 0.0,
            k1: [0.0; 4],
            obs: None,
            rhs_evals: Cell::new(0),
            dual_evals: Cell::new(0),
            events: Vec::new(),
            trace: Vec::new(),
            next_trace: 0.0,
            s: Summary { n_min: f64::INFINITY, n_max: f64::NEG_INFINITY, ..Summary::new(t_end) },
            stick_time: 0.0,
        }
    }

    /// The right-hand side in the current mode.
    fn eval(&self, mode: Mode, t: f64, x: &State) -> Result<Eval<f64>, SolveError> {
        self.rhs_evals.set(self.rhs_evals.get() + 1);
        self.model.eval(mode, self.alpha, t, x)
    }

    /// Guards and their exact time derivatives along the flow, given ẋ at the point.
    fn observe_with(&self, mode: Mode, t: f64, x: &State, xdot: &State) -> Result<Obs, SolveError> {
        self.dual_evals.set(self.dual_evals.get() + 1);
        let xd: [Dual; 4] = std::array::from_fn(|i| Dual::new(x[i], xdot[i]));
        let e = self.model.eval(mode, self.alpha, Dual::new(t, 1.0), &xd)?;
        let mut g = [0.0; 8];
        let mut gd = [0.0; 8];
        for (i, guard) in ALL_GUARDS.iter().enumerate() {
            let v = guard.value(&self.model, mode, &xd, &e);
            g[i] = v.v;
            gd[i] = v.d;
        }
        let re = |d: Dual| d.v;
        let ev = Eval { xdot: e.xdot.map(re), n: e.n.v, f: e.f.v, v3: e.v3.v, v3d: e.v3d.v, v3dd: e.v3dd.v };
        Ok(Obs { ev, g, gd })
    }

    fn observe(&self, mode: Mode, t: f64, x: &State) -> Result<Obs, SolveError> {
        let ev = self.eval(mode, t, x)?;
        self.observe_with(mode, t, x, &ev.xdot)
    }

    /// The guard's value at a point; kinematic guards (contact, tip velocity) skip the solve.
    fn guard_at(&self, guard: Guard, mode: Mode, t: f64, x: &State) -> Result<f64, SolveError> {
        let rel = x[0] + self.model.p.theta0();
        let tc = self.model.theta_c;
        Ok(match guard {
            Guard::ContactOnPlus => rel - tc,
            Guard::ContactOnMinus => -rel - tc,
            Guard::ContactOffPlus => tc - rel,
            Guard::ContactOffMinus => rel + tc,
            Guard::SlipToStick => match mode.friction {
                Friction::Slip { dir } => -f64::from(dir) * self.model.tip_velocity(t, x),
                Friction::Stick => unreachable!("slip-to-stick guard in stick"),
            },
            _ => {
                let ev = self.eval(mode, t, x)?;
                guard.value(&self.model, mode, x, &ev)
            }
        })
    }

    fn run(&mut self, start: Start) -> Result<End, SolveError> {
        self.start(start)?;
        while self.t < self.t_end {
            if self.s.steps_accepted + self.s.steps_rejected >= self.opts.max_steps {
                return Err(SolveError::TooManySteps { t: self.t, max: self.opts.max_steps });
            }
            let h = self.h.min(self.h_max).min(self.t_end - self.t);
            if h <= 16.0 * f64::EPSILON * self.t.abs().max(self.model.p.time_scale()) {
                return Err(SolveError::StepSizeTooSmall { t: self.t, h, mode: self.mode });
            }
            let mode = self.mode;
            let attempt =
                dopri5::step(&mut |t, x: &State| self.eval(mode, t, x).map(|e| e.xdot), self.t, &self.x, &self.k1, h);
            let st = match attempt {
                Ok(st) => st,
                Err(SolveError::Singular { .. } | SolveError::NonFinite { .. }) => {
                    // A stage left the region where the system is solvable: a smaller step.
                    self.s.steps_rejected += 1;
                    self.h = h * 0.25;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let err = error_norm(&st.err, &self.x, &st.y1, self.opts.rtol, &self.atol);
            if err.is_nan() || err > 1.0 {
                self.s.steps_rejected += 1;
                self.h = self.ctrl.reject(h, err);
                continue;
            }
            self.s.steps_accepted += 1;
            let t1 = self.t + h;
            let obs1 = self.observe_with(mode, t1, &st.y1, &st.k7)?;
            match self.detect(&st, &obs1)? {
                None => {
                    self.record_trace_until(&st, t1)?;
                    if mode.friction == Friction::Stick {
                        self.stick_time += h;
                        self.s.max_stick_drift = self.s.max_stick_drift.max((obs1.ev.v3 - self.alpha).abs());
                    }
                    self.t = t1;
                    self.x = st.y1;
                    self.k1 = st.k7;
                    self.track(&obs1.ev);
                    self.obs = Some(obs1);
                    self.h = self.ctrl.accept(h, err);
                }
                Some((guard, t_dense)) => {
                    let (te, xe, iters) = self.locate(guard, t_dense)?;
                    self.record_trace_until(&st, te.min(t1))?;
                    if mode.friction == Friction::Stick {
                        self.stick_time += te - self.t;
                    }
                    self.t = te;
                    self.x = xe;
                    if let End::Jumped = self.switch(guard, t_dense, iters)? {
                        return Ok(End::Jumped);
                    }
                    self.h = h;
                }
            }
        }
        Ok(End::Reached)
    }

    /// The initial state in stick (by default the static equilibrium), then a consistency check.
    fn start(&mut self, start: Start) -> Result<(), SolveError> {
        let (theta, phi, contact) = match start {
            Start::Equilibrium => {
                let eq = equilibrium::press(&self.model.p)?;
                (eq.theta, eq.phi, eq.contact)
            }
            Start::Stuck { theta, phi } => (theta, phi, Contact::of(theta + self.model.p.theta0(), self.model.theta_c)),
        };
        self.x = [theta, 0.0, phi, 0.0];
        self.alpha = self.model.rows(contact, 0.0, &self.x).2[0];
        self.mode = Mode { friction: Friction::Stick, contact };
        self.s.n_initial = self.eval(self.mode, 0.0, &self.x)?.n;
        self.next_trace = 0.0;
        let obs = self.observe(self.mode, 0.0, &self.x)?;
        self.k1 = obs.ev.xdot;
        self.obs = Some(obs);
        self.track(&obs.ev);
        if self.trace_dt.is_some() {
            self.push_trace(0.0, self.x, &obs.ev, false);
            self.next_trace = self.trace_dt.unwrap();
        }
        if let End::Jumped = self.settle(0)? {
            return Err(SolveError::InitialState { reason: "the blade jumps at t = 0".into() });
        }
        Ok(())
    }

    /// Finds the earliest guard that crosses zero upwards in the step, with its root on the
    /// dense output.
    fn detect(&self, st: &dopri5::Step<4>, obs1: &Obs) -> Result<Option<(Guard, f64)>, SolveError> {
        let obs0 = self.obs.as_ref().expect("observed at the step start");
        let (guards, n) = Guard::active(self.mode);
        let (t0, h) = (st.t0, st.h);
        let mut best: Option<(Guard, f64)> = None;
        for &guard in &guards[..n] {
            let i = gi(guard);
            let (g0, d0, g1, d1) = (obs0.g[i], obs0.gd[i] * h, obs1.g[i], obs1.gd[i] * h);
            // Sample points: both ends and the interior extrema of the cubic Hermite interpolant.
            let (ext, n_ext) = hermite_extrema(g0, d0, g1, d1);
            let mut pts = [(0.0, g0, true); 4];
            for (k, &s) in ext[..n_ext].iter().enumerate() {
                pts[k + 1] = (s, hermite(g0, d0, g1, d1, s), false);
            }
            pts[n_ext + 1] = (1.0, g1, true);
            let pts = &mut pts[..n_ext + 2];
            // A crossing is the first point at or above zero after a point below zero. Decide on
            // the interpolant, then confirm with the true guard at the interior points.
            if first_crossing(pts).is_none() {
                continue;
            }
            for p in pts.iter_mut().filter(|p| !p.2) {
                p.1 = self.guard_at(guard, self.mode, t0 + p.0 * h, &st.dense(t0 + p.0 * h))?;
            }
            let bracket = first_crossing(pts);
            if let Some((sl, vl, sh, vh)) = bracket {
                if best.is_some_and(|(_, tb)| t0 + sl * h >= tb) {
                    continue;
                }
                let root = self.root_on_dense(guard, st, t0 + sl * h, vl, t0 + sh * h, vh)?;
                if best.is_none_or(|(_, tb)| root < tb) {
                    best = Some((guard, root));
                }
            }
        }
        Ok(best)
    }

    /// Illinois root finding of the guard along the dense output, bracket (a, b) with g(a) < 0 ≤ g(b).
    fn root_on_dense(
        &self,
        guard: Guard,
        st: &dopri5::Step<4>,
        mut a: f64,
        mut ga: f64,
        mut b: f64,
        mut gb: f64,
    ) -> Result<f64, SolveError> {
        let mut side = 0i8;
        for _ in 0..ROOT_ITER {
            if b - a <= 4.0 * f64::EPSILON * b.abs().max(1e-3) {
                break;
            }
            let mut c = (a * gb - b * ga) / (gb - ga);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            let gc = self.guard_at(guard, self.mode, c, &st.dense(c))?;
            if gc < 0.0 {
                a = c;
                ga = gc;
                if side == -1 {
                    gb *= 0.5;
                }
                side = -1;
            } else {
                b = c;
                gb = gc;
                if gc == 0.0 {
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

    /// Re-integrates from the step start to the dense-output root, then lands on the surface with
    /// the slack-variable method.
    fn locate(&self, guard: Guard, t_dense: f64) -> Result<(f64, State, u32), SolveError> {
        let mode = self.mode;
        let ha = t_dense - self.t;
        let xa = if ha > 0.0 {
            dopri5::step(&mut |t, x: &State| self.eval(mode, t, x).map(|e| e.xdot), self.t, &self.x, &self.k1, ha)?.y1
        } else {
            self.x
        };
        let i = gi(guard);
        let flow = |t: f64, x: &State| -> Result<(State, f64, f64), SolveError> {
            let o = self.observe(mode, t, x)?;
            Ok((o.ev.xdot, o.g[i], o.gd[i]))
        };
        let tol = 4.0 * f64::EPSILON * guard.scale(&self.model);
        match slack::land(&flow, t_dense, &xa, tol, 4)? {
            Some(l) => Ok((l.t, l.x, l.iterations)),
            None => Ok((t_dense, xa, 0)),
        }
    }

    /// Applies the transition of a located event at the current point, then settles the state.
    fn switch(&mut self, guard: Guard, t_dense: f64, iters: u32) -> Result<End, SolveError> {
        let obs = self.observe(self.mode, self.t, &self.x)?;
        let residual = obs.g[gi(guard)].abs() / guard.scale(&self.model);
        self.s.max_event_residual = self.s.max_event_residual.max(residual);
        if let End::Jumped = self.apply(guard, &obs, t_dense, iters)? {
            return Ok(End::Jumped);
        }
        self.settle(1)
    }

    /// Switches state for `guard` at the current point and records the event.
    fn apply(&mut self, guard: Guard, obs: &Obs, t_dense: f64, iters: u32) -> Result<End, SolveError> {
        let before = self.mode;
        let scale = guard.scale(&self.model);
        let kind = self.transition(guard, obs)?;
        self.events.push(Event {
            kind,
            guard,
            t: self.t,
            x: self.x,
            before,
            after: self.mode,
            residual: obs.g[gi(guard)].abs() / scale,
            rate: obs.gd[gi(guard)] / scale,
            t_dense,
            slack_iterations: iters,
        });
        if self.events.len() as u64 > self.opts.max_events {
            return Err(SolveError::TooManyEvents { t: self.t, max: self.opts.max_events });
        }
        if kind == EventKind::Jump {
            self.track(&obs.ev);
            if self.trace_dt.is_some() {
                self.push_trace(self.t, self.x, &obs.ev, true);
            }
            return Ok(End::Jumped);
        }
        Ok(End::Reached)
    }

    /// Switches while a guard of the current state is violated at the current point, at most
    /// [`MAX_SWITCHES_AT_ONCE`] times; then restarts the integrator.
    fn settle(&mut self, mut count: u32) -> Result<End, SolveError> {
        loop {
            let obs = self.observe(self.mode, self.t, &self.x)?;
            // Right after stick→slip the tip is at rest by construction (v̇3 = 0 within the
            // accuracy of the integrated stick velocity): that guard is on its surface.
            let unstuck = self.events.last().is_some_and(|e| e.t == self.t && e.kind == EventKind::StickToSlip);
            let violated = self.violated(self.mode, &obs, |g| !(unstuck && g == Guard::SlipToStick));
            if let Some(g) = violated {
                count += 1;
                if count > MAX_SWITCHES_AT_ONCE {
                    return Err(SolveError::Chattering { t: self.t, count, mode: self.mode });
                }
                let (before, recorded) = (self.mode, self.events.len());
                // A switch at an instant where the guard is already on (or past) its surface.
                if let End::Jumped = self.apply(g, &obs, self.t, 0)? {
                    return Ok(End::Jumped);
                }
                if self.mode != before {
                    continue;
                }
                // The switch left the state as it was (the tip, at rest only within the stick
                // drift, slips on the same way): the state is settled.
                self.events.truncate(recorded);
            }
            self.k1 = obs.ev.xdot;
            self.obs = Some(obs);
            self.track(&obs.ev);
            if self.trace_dt.is_some() && self.t > 0.0 {
                self.push_trace(self.t, self.x, &obs.ev, true);
            }
            return Ok(End::Reached);
        }
    }

    /// The first guard of `mode` (among those `which` selects) that is past its surface, or on it
    /// and moving outwards, at the point of `obs`.
    fn violated(&self, mode: Mode, obs: &Obs, which: impl Fn(Guard) -> bool) -> Option<Guard> {
        let (guards, n) = Guard::active(mode);
        guards[..n].iter().copied().filter(|&g| which(g)).find(|&g| {
            let (v, d) = (obs.g[gi(g)], obs.gd[gi(g)]);
            let sc = g.scale(&self.model);
            let d_tol = ON_SURFACE * sc / self.model.p.time_scale();
            v > ON_SURFACE * sc || (v > -ON_SURFACE * sc && d > d_tol)
        })
    }

    /// The new discrete state after `guard` fires (Section 4.2), counted in the summary.
    fn transition(&mut self, guard: Guard, obs: &Obs) -> Result<EventKind, SolveError> {
        let contact = |c| Mode { contact: c, ..self.mode };
        let kind = match guard {
            Guard::Jump => {
                let [y, yd, _] = self.model.holder(self.t);
                self.s.t_jump = Some(self.t);
                self.s.y_jump = Some(y);
                self.s.dir_jump = Some(if yd >= 0.0 { 1 } else { -1 });
                self.s.theta_jump_deg = Some(self.x[0].to_degrees());
                self.s.phi_jump_deg = Some(self.x[2].to_degrees());
                return Ok(EventKind::Jump);
            }
            Guard::ContactOnPlus => {
                self.mode = contact(Contact::Plus);
                EventKind::ContactOn
            }
            Guard::ContactOnMinus => {
                self.mode = contact(Contact::Minus);
                EventKind::ContactOn
            }
            Guard::ContactOffPlus | Guard::ContactOffMinus => {
                self.mode = contact(Contact::Free);
                EventKind::ContactOff
            }
            Guard::StickToSlipNeg | Guard::StickToSlipPos => {
                // The tip moves against the saturated static friction (Eq. 58).
                let dir = if guard == Guard::StickToSlipNeg { -1 } else { 1 };
                self.mode = Mode { friction: Friction::Slip { dir }, ..self.mode };
                EventKind::StickToSlip
            }
            Guard::SlipToStick => {
                let Friction::Slip { dir: old } = self.mode.friction else {
                    unreachable!("slip-to-stick guard outside slip")
                };
                // v̇3 = 0 (Eq. 56): stick if the static friction it needs is within μ_max N (Eq. 12-13).
                let alpha = obs.ev.v3;
                let stick = Mode { friction: Friction::Stick, ..self.mode };
                let saved = self.alpha;
                self.alpha = alpha;
                let o = self.observe(stick, self.t, &self.x)?;
                let e = o.ev;
                let friction_guard = |g| matches!(g, Guard::StickToSlipNeg | Guard::StickToSlipPos);
                if self.violated(stick, &o, friction_guard).is_none() {
                    self.mode = stick;
                    EventKind::SlipToStick
                } else {
                    self.alpha = saved;
                    // Slip against the static friction it would need; failing that, the other
                    // way (at θ0 ≠ 0, N depends on f, so neither is guaranteed: Painlevé-type).
                    let first: i8 = if e.f > 0.0 { -1 } else { 1 };
                    let acc_tol = ON_SURFACE * self.model.p.amplitude * self.model.p.omega / self.model.p.time_scale();
                    let mut chosen = None;
                    for dir in [first, -first] {
                        let slip = Mode { friction: Friction::Slip { dir }, ..self.mode };
                        let es = self.eval(slip, self.t, &self.x)?;
                        if f64::from(dir) * es.v3dd >= -acc_tol {
                            chosen = Some(slip);
                            break;
                        }
                    }
                    let Some(slip) = chosen else {
                        return Err(SolveError::InconsistentFriction {
                            t: self.t,
                            f_needed: e.f.abs(),
                            f_max: self.model.mu_max * e.n,
                        });
                    };
                    let Friction::Slip { dir } = slip.friction else { unreachable!() };
                    self.mode = slip;
                    if dir == old { EventKind::SlipRest } else { EventKind::SlipReversal }
                }
            }
        };
        match kind {
            EventKind::SlipToStick => self.s.slip_to_stick += 1,
            EventKind::StickToSlip => self.s.stick_to_slip += 1,
            EventKind::SlipReversal => self.s.slip_reversals += 1,
            EventKind::ContactOn => self.s.contact_on += 1,
            EventKind::ContactOff => self.s.contact_off += 1,
            EventKind::SlipRest | EventKind::Jump => {}
        }
        Ok(kind)
    }

    fn track(&mut self, ev: &Eval<f64>) {
        self.s.n_min = self.s.n_min.min(ev.n);
        self.s.n_max = self.s.n_max.max(ev.n);
        self.s.max_abs_theta_deg = self.s.max_abs_theta_deg.max(self.x[0].abs().to_degrees());
        self.s.max_abs_phi_deg = self.s.max_abs_phi_deg.max(self.x[2].abs().to_degrees());
    }

    fn push_trace(&mut self, t: f64, x: State, ev: &Eval<f64>, event: bool) {
        self.trace.push(TracePoint {
            t,
            x,
            n: ev.n,
            f: ev.f,
            v3: ev.v3,
            v3d: ev.v3d,
            v3dd: ev.v3dd,
            mode: self.mode,
            event,
        });
    }

    /// Trace points at multiples of dt in (t, t_stop], from the dense output of the step.
    fn record_trace_until(&mut self, st: &dopri5::Step<4>, t_stop: f64) -> Result<(), SolveError> {
        let Some(dt) = self.trace_dt else { return Ok(()) };
        while self.next_trace <= t_stop {
            let t = self.next_trace;
            let x = st.dense(t);
            let ev = self.eval(self.mode, t, &x)?;
            self.push_trace(t, x, &ev, false);
            self.next_trace = dt * ((t / dt).round() + 1.0);
        }
        Ok(())
    }

    fn finish(mut self, outcome: Result<End, SolveError>) -> Run {
        match outcome {
            Ok(End::Reached) => self.s.status = Status::NoJump,
            Ok(End::Jumped) => self.s.status = Status::Jumped,
            Err(e) => {
                self.s.status = Status::Failed;
                self.s.error_kind = Some(e.kind());
                self.s.error = Some(e.to_string());
            }
        }
        self.s.t_reached = self.t;
        self.s.stick_fraction = if self.t > 0.0 { self.stick_time / self.t } else { 0.0 };
        self.s.rhs_evals = self.rhs_evals.get();
        self.s.dual_evals = self.dual_evals.get();
        if !self.s.n_min.is_finite() {
            self.s.n_min = f64::NAN;
            self.s.n_max = f64::NAN;
        }
        Run { events: self.events, trace: self.trace, summary: self.s }
    }
}
