//! What a run records as it goes: the summary metrics, the located events and, if asked, the
//! trace (a point every `dt` and at every event), and what an observer of each step sees.

use crate::error::SolveError;
use crate::events::guard::{Armed, Guard};
use crate::model::blade::Model;
use crate::model::flight::{FlightEval, FlightState};
use crate::model::glass::Eval;
use crate::model::glass::State;
use crate::model::mode::{Mode, Tip};
use crate::output::chatter::{CHATTER_WINDOW, chatter_rate};
use crate::output::record::{Event, EventKind, TracePoint};
use crate::output::summary::{FlightSummary, Summary};

/// What an observer sees of each accepted step (or of the part of it before an event).
pub struct StepView<'a> {
    /// Start of the step (s).
    pub t0: f64,
    /// The end of the segment: the step's end, or the located event inside it.
    pub t1: f64,
    /// The state the step was taken in.
    pub mode: Mode,
    /// The angles and their rates along the step (the integrator's dense output).
    pub dense: &'a dyn Fn(f64) -> State,
    /// In flight, the whole flight state [θ, θ̇, φ, φ̇, r, ṙ] along the step.
    pub flight: Option<&'a dyn Fn(f64) -> FlightState>,
    /// The event that ends the segment, if any, and its root on the dense output: the event
    /// itself is landed on the trajectory re-integrated from the step's start (`locate`).
    pub event: Option<Guard>,
    /// Where dense output of the step is asked for, if anywhere (s).
    pub t_dense: Option<f64>,
    /// The guard armed from rest during the step, with its band (absolute), if any.
    pub armed: Option<Armed>,
    /// h ρ of the step, ρ the estimated spectral radius of the Jacobian (`Step::stiffness`).
    pub stiffness: f64,
}

/// Called with every accepted step; the property tests scan the guards on it.
pub type Observer<'a> = &'a mut dyn FnMut(&StepView<'_>);

/// Takes the trace points as they come, in time order (so a trace needs no memory in the run).
pub type TraceSink<'a> = &'a mut dyn FnMut(&TracePoint);

/// The recorder of one run.
pub struct Recorder<'s> {
    pub summary: Summary,
    pub events: Vec<Event>,
    /// The trace, where no sink takes it.
    pub trace: Vec<TracePoint>,
    sink: Option<TraceSink<'s>>,
    trace_dt: Option<f64>,
    next_trace: f64,
    stick_time: f64,
    /// The smallest interior minimum of N inside a step (N).
    dip_min: f64,
    /// Off the glass: the time, the largest gap, the lift-offs' times, the impacts.
    airborne_time: f64,
    max_gap: f64,
    /// On a compliant lip: the deepest penetration (m).
    max_penetration: f64,
    lift_offs: Vec<f64>,
    bounces: u64,
    max_landing_speed: Option<f64>,
    t_last_landing: Option<f64>,
    /// Impacts without collision, and the decisions that were indeterminate and inconsistent.
    without_collision: u64,
    indeterminate: u64,
    inconsistent: u64,
}

/// A point of the trace on the glass (the head where the tip on the glass puts it).
pub fn glass_point(model: &Model, t: f64, x: &State, mode: Mode, ev: &Eval<f64>, event: bool) -> TracePoint {
    let (head_r, head_r_dot) = model.head_on_glass(t, x);
    TracePoint {
        t,
        x: *x,
        n: ev.n,
        f: ev.f,
        v3: ev.v3,
        v3d: ev.v3d,
        v3dd: ev.v3dd,
        mode,
        event,
        gap: 0.0,
        head_r,
        head_r_dot,
    }
}

/// A point of the trace in the flight coordinates: in flight (N = f = 0), or on a compliant lip.
pub fn flight_point(t: f64, z: &FlightState, mode: Mode, ev: &FlightEval<f64>, event: bool) -> TracePoint {
    let x = [z[0], z[1], z[2], z[3]];
    TracePoint {
        t,
        x,
        n: ev.n,
        f: ev.f,
        v3: ev.v3,
        v3d: ev.v3d,
        v3dd: ev.v3dd,
        mode,
        event,
        gap: ev.gap,
        head_r: z[4],
        head_r_dot: z[5],
    }
}

impl<'s> Recorder<'s> {
    /// A recorder that traces every `trace_dt` (and at every event) into `sink`, or into the run.
    pub fn new(t_end: f64, trace_dt: Option<f64>, sink: Option<TraceSink<'s>>) -> Recorder<'s> {
        Recorder {
            summary: Summary { n_min: f64::INFINITY, n_max: f64::NEG_INFINITY, ..Summary::new(t_end) },
            events: Vec::new(),
            trace: Vec::new(),
            sink,
            trace_dt,
            next_trace: 0.0,
            stick_time: 0.0,
            dip_min: f64::INFINITY,
            airborne_time: 0.0,
            max_gap: 0.0,
            max_penetration: 0.0,
            lift_offs: Vec::new(),
            bounces: 0,
            max_landing_speed: None,
            t_last_landing: None,
            without_collision: 0,
            indeterminate: 0,
            inconsistent: 0,
        }
    }

    /// A state reached on the glass (a step end, an event, the start): extremes, and a trace
    /// point at events.
    pub fn point(&mut self, model: &Model, t: f64, x: &State, mode: Mode, ev: &Eval<f64>, event: bool) {
        let s = &mut self.summary;
        s.n_min = s.n_min.min(ev.n);
        s.n_max = s.n_max.max(ev.n);
        s.max_abs_theta_deg = s.max_abs_theta_deg.max(x[0].abs().to_degrees());
        s.max_abs_phi_deg = s.max_abs_phi_deg.max(x[2].abs().to_degrees());
        if let Tip::Stick { alpha } = mode.tip {
            s.max_stick_drift = s.max_stick_drift.max((ev.v3 - alpha).abs());
        }
        if event && self.trace_dt.is_some() {
            self.emit(glass_point(model, t, x, mode, ev, true));
        }
    }

    /// A state reached in flight: extremes of the angles and the gap, and a trace point at events.
    pub fn flight_point(&mut self, t: f64, z: &FlightState, mode: Mode, ev: &FlightEval<f64>, event: bool) {
        let s = &mut self.summary;
        s.max_abs_theta_deg = s.max_abs_theta_deg.max(z[0].abs().to_degrees());
        s.max_abs_phi_deg = s.max_abs_phi_deg.max(z[2].abs().to_degrees());
        self.max_gap = self.max_gap.max(ev.gap);
        if event && self.trace_dt.is_some() {
            self.emit(flight_point(t, z, mode, ev, true));
        }
    }

    /// A state reached on a compliant lip: as [`Recorder::flight_point`], with the extremes of N,
    /// the stick drift and the penetration.
    pub fn lip_point(&mut self, t: f64, z: &FlightState, mode: Mode, ev: &FlightEval<f64>, event: bool) {
        let s = &mut self.summary;
        s.n_min = s.n_min.min(ev.n);
        s.n_max = s.n_max.max(ev.n);
        if let Tip::Stick { alpha } = mode.tip {
            s.max_stick_drift = s.max_stick_drift.max((ev.v3 - alpha).abs());
        }
        self.max_penetration = self.max_penetration.max(-ev.gap);
        self.flight_point(t, z, mode, ev, event);
    }

    /// The deepest penetration into a compliant lip so far (m).
    pub fn max_penetration(&self) -> f64 {
        self.max_penetration
    }

    /// A segment from `t0` of length `h` (s) with N and Ṅ at its ends (N, N/s): the minima of N
    /// inside it, on the cubic Hermite interpolant of those (accurate to O(h⁴), like the step).
    /// Where that dips below the smallest N so far, N itself is taken there instead, from
    /// `true_n(t)` (the model on the dense output): near a graze the cubic is off by more than
    /// the dip (−7e-8 N where the model's N stays positive, measured), and the margin is the
    /// model's N, not the cubic's.
    pub fn dips(
        &mut self,
        t0: f64,
        h: f64,
        start: (f64, f64),
        end: (f64, f64),
        true_n: impl FnOnce(f64) -> Result<f64, SolveError>,
    ) -> Result<(), SolveError> {
        let lowest = self.summary.n_min.min(self.dip_min).min(end.0);
        // Where the cubic's lower bound is not below the lowest N so far, no dip is, and its
        // extrema are not sought (the same outcome; the 5° round trip 35.3 → 34.9 ms).
        if crate::numeric::hermite::hermite_bounds(start.0, start.1 * h, end.0, end.1 * h).0 >= lowest {
            return Ok(());
        }
        if let Some((s, v)) = crate::numeric::hermite::interior_min_at(h, start, end)
            && v < lowest
        {
            self.dip_min = self.dip_min.min(true_n(t0 + s * h)?);
        }
        Ok(())
    }

    /// A flight segment from `t0` of length `h` with the gap and its rate at its ends: the
    /// gap's peaks inside it, as [`Recorder::dips`] finds N's (the gap itself from `true_gap`
    /// where the cubic of the ends peaks above the largest gap so far).
    pub fn gap_peaks(
        &mut self,
        t0: f64,
        h: f64,
        start: (f64, f64),
        end: (f64, f64),
        true_gap: impl FnOnce(f64) -> Result<f64, SolveError>,
    ) -> Result<(), SolveError> {
        peak(&mut self.max_gap, t0, h, start, end, true_gap)
    }

    /// A segment on a compliant lip from `t0` of length `h` with the penetration δ = −gap and its
    /// rate at its ends: δ's peaks inside it, as [`Recorder::gap_peaks`] finds the gap's.
    pub fn depth_peaks(
        &mut self,
        t0: f64,
        h: f64,
        start: (f64, f64),
        end: (f64, f64),
        true_depth: impl FnOnce(f64) -> Result<f64, SolveError>,
    ) -> Result<(), SolveError> {
        peak(&mut self.max_penetration, t0, h, start, end, true_depth)
    }

    /// The smallest minimum of N inside a step so far (N; infinite if none).
    pub fn dip_min(&self) -> f64 {
        self.dip_min
    }

    /// Time spent in `mode` from t0 to t1, and the trace points in (t0, t1], each from
    /// `point_at(t)` (the state on the dense output).
    pub fn segment(
        &mut self,
        mode: Mode,
        t0: f64,
        t1: f64,
        mut point_at: impl FnMut(f64) -> Result<TracePoint, SolveError>,
    ) -> Result<(), SolveError> {
        self.segment_time(mode, t0, t1);
        let Some(dt) = self.trace_dt else { return Ok(()) };
        while self.next_trace <= t1 {
            let t = self.next_trace;
            let point = point_at(t)?;
            self.emit(point);
            self.next_trace = dt * ((t / dt).round() + 1.0);
        }
        Ok(())
    }

    /// Time spent in `mode` from t0 to t1, without a trace.
    pub fn segment_time(&mut self, mode: Mode, t0: f64, t1: f64) {
        match mode.tip {
            Tip::Stick { .. } => self.stick_time += t1 - t0,
            Tip::Flight => self.airborne_time += t1 - t0,
            Tip::Slip { .. } => {}
        }
    }

    /// Whether the run records a trace.
    pub fn traces(&self) -> bool {
        self.trace_dt.is_some()
    }

    /// The first trace point, at t = 0, and where the next one goes.
    pub fn start_trace(&mut self, point: TracePoint) {
        if let Some(dt) = self.trace_dt {
            self.next_trace = dt * ((point.t / dt).floor() + 1.0);
            self.emit(point);
        }
    }

    /// A trace point, to the sink or into the run.
    fn emit(&mut self, point: TracePoint) {
        match &mut self.sink {
            Some(sink) => sink(&point),
            None => self.trace.push(point),
        }
    }

    /// Records an event and counts it in the summary; a `located` one's residual enters
    /// `max_event_residual`.
    pub fn event(&mut self, e: Event, located: bool) {
        let s = &mut self.summary;
        match e.kind {
            EventKind::SlipToStick => s.slip_to_stick += 1,
            EventKind::StickToSlip => s.stick_to_slip += 1,
            EventKind::SlipReversal => s.slip_reversals += 1,
            EventKind::ContactOn => s.contact_on += 1,
            EventKind::ContactOff => s.contact_off += 1,
            EventKind::Jump => self.lift_offs.push(e.t),
            EventKind::Bounce => {
                self.bounces += 1;
                self.lift_offs.push(e.t);
            }
            EventKind::Landing => self.t_last_landing = Some(e.t),
            EventKind::WithoutCollision => {
                self.without_collision += 1;
                // Off the glass: a lift-off, unless it follows the jump at N = 0 (counted there).
                if !e.after.tip.is_flight() {
                    self.t_last_landing = Some(e.t);
                } else if e.guard != Guard::Jump {
                    self.lift_offs.push(e.t);
                }
            }
            EventKind::SlipRest => {}
        }
        if located {
            s.max_event_residual = s.max_event_residual.max(e.residual);
        }
        self.events.push(e);
    }

    /// A decision of rigid glass at which contact and flight were both consistent
    /// (`indeterminate`), or neither was; a unique one is not counted.
    pub fn decision(&mut self, contact: bool, flight: bool) {
        match (contact, flight) {
            (true, true) => self.indeterminate += 1,
            (false, false) => self.inconsistent += 1,
            _ => {}
        }
    }

    /// An impact of the tip on the glass with normal approach speed `speed` (m/s).
    pub fn impact(&mut self, speed: f64) {
        self.max_landing_speed = Some(self.max_landing_speed.map_or(speed, |m| m.max(speed)));
    }

    /// The time spent in stick so far.
    pub fn stick_time(&self) -> f64 {
        self.stick_time
    }

    /// What the flights did, over a run that reached `t_reached` (on the glass or not there;
    /// `None` if it failed), with holder period `period`.
    pub fn flight_summary(&self, t_reached: f64, on_glass: Option<bool>, period: f64) -> FlightSummary {
        FlightSummary {
            lift_offs: self.lift_offs.len() as u64,
            bounces: self.bounces,
            airborne_time: self.airborne_time,
            airborne_fraction: if t_reached > 0.0 { self.airborne_time / t_reached } else { 0.0 },
            max_gap: self.max_gap,
            max_landing_speed: self.max_landing_speed,
            t_last_landing: self.t_last_landing,
            chatter_rate: chatter_rate(&self.lift_offs, CHATTER_WINDOW * period),
            ends_in_contact: on_glass,
            without_collision: self.without_collision,
            indeterminate: self.indeterminate,
            inconsistent: self.inconsistent,
        }
    }
}

/// The largest value of a quantity inside a segment from `t0` of length `h`, with its value and
/// rate at the ends, into `max`: where the cubic Hermite of the ends peaks above `max`, the
/// quantity itself from `truth` at that peak.
fn peak(
    max: &mut f64,
    t0: f64,
    h: f64,
    (g0, r0): (f64, f64),
    (g1, r1): (f64, f64),
    truth: impl FnOnce(f64) -> Result<f64, SolveError>,
) -> Result<(), SolveError> {
    let highest = max.max(g1);
    if crate::numeric::hermite::hermite_bounds(g0, r0 * h, g1, r1 * h).1 <= highest {
        return Ok(());
    }
    if let Some((s, v)) = crate::numeric::hermite::interior_min_at(h, (-g0, -r0), (-g1, -r1))
        && -v > highest
    {
        *max = max.max(truth(t0 + s * h)?);
    }
    Ok(())
}
