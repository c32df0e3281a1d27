//! The state of one run and the loop over its steps: start, step (on the glass or in the air),
//! record, finish. The steps themselves are in `glass` and `air`.

use super::search::Interior;
use crate::events::detect::StageSample;

use crate::error::SolveError;
use crate::events::guard::Armed;
use crate::integrate::rk::Tableau;
use crate::integrate::stepper::{Limits, Stepper};
use crate::model::blade::Model;
use crate::model::equilibrium;
use crate::model::flight::FlightState;
use crate::model::glass::State;
use crate::model::mode::{Contact, Mode, Tip};
use crate::model::params::Params;
use crate::output::record::{Event, EventKind, Run};
use crate::output::recorder::{self, Observer, Recorder, TraceSink};
use crate::output::summary::Status;
use crate::simulate::flow::{FlightFlow, FlightObs, Flow, Obs};
use crate::simulate::options::{AfterJump, SolverOptions, Span};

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
pub(super) const FIRST_STEP: f64 = 0.1;
/// A step too long to show a guard leave its surface (a slip from rest begin, say), or to decide
/// a grazing crossing, is retried this much smaller, down to [`REST_STEP_FLOOR`] time scales T;
/// below that, the guard fires at the start, or the run fails as `event_not_located`.
pub(super) const SHRINK_FROM_REST: f64 = 0.25;
pub(super) const REST_STEP_FLOOR: f64 = 1e-6;

/// The state at t = 0.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Start {
    /// In stick, in the static equilibrium of the blade pressed onto the glass (MODEL.md).
    #[default]
    Equilibrium,
    /// In stick at these angles (rad), at rest, with the tip held where it is.
    Stuck {
        /// θ (rad).
        theta: f64,
        /// φ (rad).
        phi: f64,
    },
    /// In flight, at rest, the links along the head's axis (θ = φ = −θ0) and the tip `gap` (m)
    /// above the glass: the blade dropped onto it (a test of landings and bounces).
    Dropped {
        /// The height of the tip above the glass (m).
        gap: f64,
    },
    /// On a compliant lip only: at time `t` (s) in the flight state `z` = [θ, θ̇, φ, φ̇, r, ṙ], the
    /// tip in state `tip` (in stick, held where it is): a run taken up from another's state,
    /// to see what the lip does from there (MODEL.md, "What the stiff limit decides").
    At {
        /// When (s).
        t: f64,
        /// The flight state.
        z: [f64; 6],
        /// The tip's state (a stick's α is taken from z).
        tip: Tip,
    },
}

/// Why a run stopped, when it did not fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Stop {
    /// It reached the end of its span (on the glass or, flying on after a jump, in the air).
    EndOfSpan,
    /// The blade jumped, and the run ends there (the paper's mode).
    Jumped,
}

/// Where one step of the loop left the run.
pub(super) enum Stepped {
    /// The run goes on (a step accepted or retried shorter, or an event switched).
    On,
    /// The blade jumped, and the run ends there (the paper's mode).
    Jumped,
}

/// The angles and their rates of a flight state.
pub(super) fn angles(z: &FlightState) -> State {
    [z[0], z[1], z[2], z[3]]
}

/// The state of one run.
pub(super) struct Sim<'a, 's, const S: usize> {
    pub(super) flow: &'a Flow<'a>,
    pub(super) flight: FlightFlow<'a>,
    pub(super) opts: &'a SolverOptions,
    pub(super) span: Span,
    /// The integrator on the glass and in flight; `mode.tip` says which one is live.
    pub(super) glass: Stepper<4, S>,
    pub(super) air: Stepper<6, S>,
    pub(super) mode: Mode,
    /// The guards and the evaluation at the current point, on the glass and in flight.
    pub(super) obs: Obs,
    pub(super) air_obs: FlightObs,
    pub(super) rec: Recorder<'s>,
    /// Whether an observer sees every step's interpolant (which then is always prepared).
    pub(super) observed: bool,
    /// The slip→stick guard of a slip from rest, armed with its band until it has left its
    /// surface (the tip moves its way) or another event happens.
    pub(super) armed: Option<Armed>,
    /// The jump margin of a run that jumped, from its first lift-off.
    pub(super) held: Option<f64>,
    /// The buffer of the interior stages' guard samples.
    pub(super) interior: Interior<S>,
}

impl<'a, 's, const S: usize> Sim<'a, 's, S> {
    pub(super) fn new(
        flow: &'a Flow<'a>,
        method: &'static Tableau<S>,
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
            flight: FlightFlow::new(flow),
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
            interior: [StageSample::default(); S],
        }
    }

    pub(super) fn model(&self) -> &'a Model {
        self.flow.model
    }

    /// Whether the run is in the flight coordinates now: in flight, or on a compliant lip.
    pub(super) fn on_air(&self) -> bool {
        self.mode.tip.is_flight() || self.flow.model.lip.is_some()
    }

    /// The summary of the first lift-off at (t, x), with its jump margin.
    pub(super) fn first_lift_off(&mut self, t: f64, x: &State, margin: Option<f64>) {
        let model = self.model();
        let [y, yd, _] = model.holder(t);
        let s = &mut self.rec.summary;
        s.status = Status::Jumped;
        s.t_jump = Some(t);
        s.y_jump = Some(y);
        s.dir_jump = Some(if yd >= 0.0 { 1 } else { -1 });
        s.theta_jump_deg = Some(x[0].to_degrees());
        s.phi_jump_deg = Some(x[2].to_degrees());
        s.theta0_jump_deg = Some(model.attack_angle(t).to_degrees());
        self.held = margin;
    }

    /// The live integrator's time, and whether its state is finite.
    pub(super) fn point(&self) -> (f64, bool) {
        if self.on_air() {
            (self.air.t, self.air.x.iter().all(|v| v.is_finite()))
        } else {
            (self.glass.t, self.glass.x.iter().all(|v| v.is_finite()))
        }
    }

    pub(super) fn run(&mut self, start: Start, observer: Observer<'_>) -> Result<Stop, SolveError> {
        self.start(start)?;
        loop {
            let (t, finite) = self.point();
            if !(t.is_finite() && finite) {
                return Err(SolveError::NonFinite { t, mode: self.mode });
            }
            if t >= self.span.t_end {
                return Ok(Stop::EndOfSpan);
            }
            let stepped = if self.on_air() { self.fly(observer)? } else { self.step(observer)? };
            if let Stepped::Jumped = stepped {
                return Ok(Stop::Jumped);
            }
        }
    }

    /// The initial state in stick (by default the static equilibrium), then whatever switches
    /// it needs at t = 0.
    pub(super) fn start(&mut self, start: Start) -> Result<(), SolveError> {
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
        if model.lip.is_some() {
            return self.start_on_lip(start);
        }
        let (theta, phi, contact) = match start {
            Start::Equilibrium => {
                let eq = equilibrium::press(&model.p)?;
                (eq.theta, eq.phi, eq.contact)
            }
            Start::Stuck { theta, phi } => (theta, phi, Contact::of(theta + model.p.theta0(), model.theta_c)),
            Start::Dropped { .. } => unreachable!("started above"),
            Start::At { .. } => {
                return Err(SolveError::InitialState {
                    reason: "a run starts at a given state only on a compliant lip".into(),
                });
            }
        };
        let x = [theta, 0.0, phi, 0.0];
        self.glass.x = x;
        let alpha = model.rows(contact, 0.0, &x).tip.v3;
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

    /// The initial state on a compliant lip: its static equilibrium (`equilibrium::press_lip`),
    /// or the blade stuck at given angles sunk into the lip as on rigid glass; then whatever
    /// switches it needs at t = 0.
    fn start_on_lip(&mut self, start: Start) -> Result<(), SolveError> {
        let model = self.model();
        let (t0, z, tip) = match start {
            Start::Equilibrium => {
                let eq = equilibrium::press_lip(&model.p)?;
                (0.0, eq.z, Tip::Stick { alpha: eq.v3 })
            }
            Start::At { t, z, tip } => {
                let v3 = model.flight_rows(Contact::Free, model.holder(t), &z).v3;
                (t, z, if tip.is_stick() { Tip::Stick { alpha: v3 } } else { tip })
            }
            Start::Stuck { .. } | Start::Dropped { .. } => {
                return Err(SolveError::InitialState {
                    reason: "a run on a compliant lip starts at its equilibrium or a given state".into(),
                });
            }
        };
        (self.air.t, self.air.x) = (t0, z);
        self.mode = Mode { tip, contact: Contact::of(z[0] + model.attack_angle(t0), model.theta_c) };
        self.rec.summary.n_initial = self.flight.eval(self.mode, t0, &z)?.n;
        let taken_up = matches!(start, Start::At { .. });
        if let Stepped::Jumped = self.settle_on_lip(0, false)? {
            return Err(SolveError::InitialState { reason: "the blade jumps at t = 0".into() });
        }
        if !taken_up && (self.mode.tip.is_flight() || self.rec.summary.t_jump.is_some()) {
            return Err(SolveError::InitialState { reason: "the blade lifts off at t = 0".into() });
        }
        let ev = self.flight.eval(self.mode, t0, &self.air.x)?;
        self.rec.start_trace(recorder::flight_point(t0, &self.air.x, self.mode, &ev, false));
        Ok(())
    }

    /// Records an event; too many events, or events accumulating in a short span, end the run.
    pub(super) fn record(&mut self, e: Event) -> Result<(), SolveError> {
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

    pub(super) fn finish(mut self, outcome: Result<Stop, SolveError>) -> Run {
        let (stick_time, dip_min) = (self.rec.stick_time(), self.rec.dip_min());
        let penetration = self.flow.model.lip.map(|_| self.rec.max_penetration());
        let counts = self.flow.counts();
        let (t, live) = if self.on_air() {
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
            Ok(Stop::Jumped) => s.status = Status::Jumped,
            // Flown on after a jump to the end of the span: a run that jumped.
            Ok(Stop::EndOfSpan) if s.t_jump.is_some() => s.status = Status::Jumped,
            Ok(Stop::EndOfSpan) => s.status = Status::NoJump,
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
        s.max_penetration = penetration;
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
