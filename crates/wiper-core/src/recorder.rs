//! What a run records as it goes: the summary metrics, the located events and, if asked, the
//! trace (a point every `dt` and at every event), and what an observer of each step sees.

use crate::events::Guard;
use crate::flow::Flow;
use crate::integrate::State;
use crate::mode::{Friction, Mode};
use crate::model::Eval;
use crate::record::{Event, EventKind, TracePoint};
use crate::summary::Summary;

/// What an observer sees of each accepted step (or of the part of it before an event).
pub struct StepView<'a> {
    pub t0: f64,
    /// The end of the segment: the step's end, or the located event inside it.
    pub t1: f64,
    pub mode: Mode,
    /// The state along the step (the integrator's dense output).
    pub dense: &'a dyn Fn(f64) -> State,
    /// The event that ends the segment, if any, and its root on the dense output: the event
    /// itself is landed on the trajectory re-integrated from the step's start (`locate`).
    pub event: Option<Guard>,
    pub t_dense: Option<f64>,
    /// The guard armed from rest during the step, with its band (absolute), if any.
    pub armed: Option<(Guard, f64)>,
}

/// Called with every accepted step; the property tests scan the guards on it.
pub type Observer<'a> = &'a mut dyn FnMut(&StepView<'_>);

/// The recorder of one run.
pub struct Recorder {
    pub summary: Summary,
    pub events: Vec<Event>,
    pub trace: Vec<TracePoint>,
    trace_dt: Option<f64>,
    next_trace: f64,
    stick_time: f64,
    /// The smallest interior minimum of N inside a step (N).
    dip_min: f64,
}

impl Recorder {
    pub fn new(t_end: f64, trace_dt: Option<f64>) -> Recorder {
        Recorder {
            summary: Summary { n_min: f64::INFINITY, n_max: f64::NEG_INFINITY, ..Summary::new(t_end) },
            events: Vec::new(),
            trace: Vec::new(),
            trace_dt,
            next_trace: 0.0,
            stick_time: 0.0,
            dip_min: f64::INFINITY,
        }
    }

    /// A state reached (a step end, an event, the start): extremes, and a trace point at events.
    pub fn point(&mut self, t: f64, x: &State, mode: Mode, ev: &Eval<f64>, event: bool) {
        let s = &mut self.summary;
        s.n_min = s.n_min.min(ev.n);
        s.n_max = s.n_max.max(ev.n);
        s.max_abs_theta_deg = s.max_abs_theta_deg.max(x[0].abs().to_degrees());
        s.max_abs_phi_deg = s.max_abs_phi_deg.max(x[2].abs().to_degrees());
        if event && self.trace_dt.is_some() {
            self.trace.push(trace_point(t, x, mode, ev, true));
        }
        if let Friction::Stick { alpha } = mode.friction {
            s.max_stick_drift = s.max_stick_drift.max((ev.v3 - alpha).abs());
        }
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
        true_n: impl FnOnce(f64) -> Result<f64, crate::error::SolveError>,
    ) -> Result<(), crate::error::SolveError> {
        let lowest = self.summary.n_min.min(self.dip_min).min(end.0);
        // Where the cubic's lower bound is not below the lowest N so far, no dip is, and its
        // extrema are not sought (the same outcome; the 5° round trip 35.3 → 34.9 ms).
        if crate::detect::hermite_bounds(start.0, start.1 * h, end.0, end.1 * h).0 >= lowest {
            return Ok(());
        }
        if let Some((s, v)) = crate::detect::interior_min_at(h, start, end)
            && v < lowest
        {
            self.dip_min = self.dip_min.min(true_n(t0 + s * h)?);
        }
        Ok(())
    }

    /// The smallest minimum of N inside a step so far (N; infinite if none).
    pub fn dip_min(&self) -> f64 {
        self.dip_min
    }

    /// Time spent in `mode` from t0 to t1, and the trace points of the dense output in (t0, t1].
    pub fn segment(
        &mut self,
        flow: &Flow<'_>,
        mode: Mode,
        t0: f64,
        t1: f64,
        dense: &dyn Fn(f64) -> State,
    ) -> Result<(), crate::error::SolveError> {
        self.segment_time(mode, t0, t1);
        let Some(dt) = self.trace_dt else { return Ok(()) };
        while self.next_trace <= t1 {
            let t = self.next_trace;
            let x = dense(t);
            let ev = flow.eval(mode, t, &x)?;
            self.trace.push(trace_point(t, &x, mode, &ev, false));
            self.next_trace = dt * ((t / dt).round() + 1.0);
        }
        Ok(())
    }

    /// Time spent in `mode` from t0 to t1, without a trace.
    pub fn segment_time(&mut self, mode: Mode, t0: f64, t1: f64) {
        if mode.friction.is_stick() {
            self.stick_time += t1 - t0;
        }
    }

    /// Whether the run records a trace.
    pub fn traces(&self) -> bool {
        self.trace_dt.is_some()
    }

    /// The first trace point, at t = 0, and where the next one goes.
    pub fn start_trace(&mut self, x: &State, mode: Mode, ev: &Eval<f64>) {
        if let Some(dt) = self.trace_dt {
            self.trace.push(trace_point(0.0, x, mode, ev, false));
            self.next_trace = dt;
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
            EventKind::SlipRest | EventKind::Jump => {}
        }
        if located {
            s.max_event_residual = s.max_event_residual.max(e.residual);
        }
        self.events.push(e);
    }

    /// The time spent in stick so far.
    pub fn stick_time(&self) -> f64 {
        self.stick_time
    }
}

fn trace_point(t: f64, x: &State, mode: Mode, ev: &Eval<f64>, event: bool) -> TracePoint {
    TracePoint { t, x: *x, n: ev.n, f: ev.f, v3: ev.v3, v3d: ev.v3d, v3dd: ev.v3dd, mode, event }
}
