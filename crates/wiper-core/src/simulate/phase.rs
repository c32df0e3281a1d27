//! The two regimes of a run as its step loop drives them, behind one interface ([`Phase`]): the
//! blade on the glass ([`Flow`], the angles and their rates) and in free flight ([`FlightFlow`],
//! with the head's axial position and rate besides). Each says how its guards are observed, what
//! a trace point of it is, and what the recorder keeps of it at a point and inside a segment (the
//! normal force's dips on the glass, the gap's peaks in flight); `step::advance` does the rest.

use super::flow::{FlightFlow, Flow, Obs};
use super::margin::normal;
use super::sim::angles;
use crate::error::SolveError;
use crate::events::guard::Guard;
use crate::events::regime::Regime;
use crate::model::flight::{FlightEval, FlightState};
use crate::model::glass::{Eval, State};
use crate::model::mode::Mode;
use crate::output::record::TracePoint;
use crate::output::recorder::{self, Recorder};

/// The shape of the observer's view of a step: the angles and their rates along it, and in
/// flight the whole state.
pub(super) type View<'v> = &'v mut dyn FnMut(&dyn Fn(f64) -> State, Option<&dyn Fn(f64) -> FlightState>);

/// A regime with N continuous states as the step loop drives it (see the module docs).
pub(super) trait Phase<const N: usize>: Regime<N> {
    /// What an evaluation gives besides ẋ: the forces on the glass, the gap in flight.
    type Ev: Copy;
    /// The guards at a trial's end (t, x), where ẋ is known.
    fn observe_end(&self, mode: Mode, t: f64, x: &[f64; N], xdot: &[f64; N]) -> Result<Obs<Self::Ev>, SolveError>;
    /// The guards at (t, x).
    fn observe_at(&self, mode: Mode, t: f64, x: &[f64; N]) -> Result<Obs<Self::Ev>, SolveError>;
    /// A trace point at (t, x) (not an event).
    fn trace_point(&self, mode: Mode, t: f64, x: &[f64; N]) -> Result<TracePoint, SolveError>;
    /// Records a point the run reached (a step's end, an event).
    fn reached(&self, rec: &mut Recorder<'_>, t: f64, x: &[f64; N], mode: Mode, ev: &Self::Ev, event: bool);
    /// What the recorder keeps inside a segment from `t0` of length `h` between the observations
    /// `o0` and `o1` at its ends, with the state on its dense output from `dense`.
    #[allow(clippy::too_many_arguments)]
    fn inside(
        &self,
        rec: &mut Recorder<'_>,
        mode: Mode,
        t0: f64,
        h: f64,
        o0: &Obs<Self::Ev>,
        o1: &Obs<Self::Ev>,
        dense: &dyn Fn(f64) -> Result<[f64; N], SolveError>,
    ) -> Result<(), SolveError>;
    /// Shows the step's interpolant `dense` to `show` as the observer sees it.
    fn view(dense: &dyn Fn(f64) -> [f64; N], show: View<'_>);
}

impl Phase<4> for Flow<'_> {
    type Ev = Eval<f64>;
    #[inline(always)]
    fn observe_end(&self, mode: Mode, t: f64, x: &State, xdot: &State) -> Result<Obs, SolveError> {
        self.observe_with(mode, t, x, xdot)
    }
    fn observe_at(&self, mode: Mode, t: f64, x: &State) -> Result<Obs, SolveError> {
        self.observe(mode, t, x)
    }
    fn trace_point(&self, mode: Mode, t: f64, x: &State) -> Result<TracePoint, SolveError> {
        Ok(recorder::glass_point(self.model, t, x, mode, &self.eval(mode, t, x)?, false))
    }
    #[inline(always)]
    fn reached(&self, rec: &mut Recorder<'_>, t: f64, x: &State, mode: Mode, ev: &Eval<f64>, event: bool) {
        rec.point(self.model, t, x, mode, ev, event);
    }
    #[inline(always)]
    fn inside(
        &self,
        rec: &mut Recorder<'_>,
        mode: Mode,
        t0: f64,
        h: f64,
        o0: &Obs,
        o1: &Obs,
        dense: &dyn Fn(f64) -> Result<State, SolveError>,
    ) -> Result<(), SolveError> {
        // N of the model at a point inside: the jump guard is −N.
        rec.dips(t0, h, normal(o0), normal(o1), |t| Ok(-self.guard(Guard::Jump, mode, t, &dense(t)?)?))
    }
    fn view(dense: &dyn Fn(f64) -> State, show: View<'_>) {
        show(dense, None);
    }
}

impl Phase<6> for FlightFlow<'_> {
    type Ev = FlightEval<f64>;
    #[inline(always)]
    fn observe_end(
        &self,
        mode: Mode,
        t: f64,
        z: &FlightState,
        zdot: &FlightState,
    ) -> Result<Obs<FlightEval<f64>>, SolveError> {
        self.observe_with(mode, t, z, self.flow.model.flight_eval_with(mode, t, z, zdot))
    }
    fn observe_at(&self, mode: Mode, t: f64, z: &FlightState) -> Result<Obs<FlightEval<f64>>, SolveError> {
        self.observe(mode, t, z)
    }
    fn trace_point(&self, mode: Mode, t: f64, z: &FlightState) -> Result<TracePoint, SolveError> {
        Ok(recorder::flight_point(t, z, mode, &self.eval(mode, t, z)?, false))
    }
    fn reached(&self, rec: &mut Recorder<'_>, t: f64, z: &FlightState, mode: Mode, ev: &FlightEval<f64>, event: bool) {
        if self.on_lip(mode) {
            rec.lip_point(t, z, mode, ev, event);
        } else {
            rec.flight_point(t, z, mode, ev, event);
        }
    }
    fn inside(
        &self,
        rec: &mut Recorder<'_>,
        mode: Mode,
        t0: f64,
        h: f64,
        o0: &Obs<FlightEval<f64>>,
        o1: &Obs<FlightEval<f64>>,
        dense: &dyn Fn(f64) -> Result<FlightState, SolveError>,
    ) -> Result<(), SolveError> {
        let model = self.flow.model;
        let gap = |o: &Obs<FlightEval<f64>>| (o.ev.gap, o.ev.gap_dot);
        if self.on_lip(mode) {
            // On a lip: N's dips and the penetration's peaks.
            let (n, depth) = (|o: &Obs<FlightEval<f64>>| (o.ev.n, o.ev.n_dot), |o: &Obs<_>| (-gap(o).0, -gap(o).1));
            rec.dips(t0, h, n(o0), n(o1), |t| Ok(self.eval(mode, t, &dense(t)?)?.n))?;
            let rows = |t: f64| Ok(model.flight_rows(mode.contact, model.holder(t), &dense(t)?));
            return rec.depth_peaks(t0, h, depth(o0), depth(o1), |t| Ok(-rows(t)?.gap));
        }
        rec.gap_peaks(t0, h, gap(o0), gap(o1), |t| Ok(model.flight_rows(mode.contact, model.holder(t), &dense(t)?).gap))
    }
    fn view(dense: &dyn Fn(f64) -> FlightState, show: View<'_>) {
        show(&|t| angles(&dense(t)), Some(dense));
    }
}
