//! The run in the air: a step in free flight, the shoulder's contact, and the landing.

use super::search::{EndObs, Found, Sampled, find};
use super::sim::{MAX_SWITCHES_AT_ONCE, REST_IMPACT, REST_STEP_FLOOR, SHRINK_FROM_REST, Sim, Stepped, angles};
use crate::contact::compliance;
use crate::contact::impact;
use crate::error::SolveError;
use crate::events::detect::ON_SURFACE;
use crate::events::guard::Guard;
use crate::events::regime::Regime;
use crate::integrate::lazy::LazyStep;
use crate::integrate::stepper::Stepper;
use crate::model::flight::FlightState;
use crate::output::record::{Event, EventKind};
use crate::output::recorder::{self, Observer, StepView};
use crate::simulate::flow::FlightObs;
use crate::simulate::switching;

impl<'a, 's, const S: usize> Sim<'a, 's, S> {
    /// One step in flight, as [`Sim::step`] on the glass: the landing and the shoulder's
    /// guards, the time in the air and the gap's peaks.
    pub(super) fn fly(&mut self, observer: Observer<'_>) -> Result<Stepped, SolveError> {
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

    /// Switches while a guard in flight must fire at the current point (counting on from
    /// `count`), then restarts the integrator there.
    pub(super) fn settle_in_flight(&mut self, mut count: u32) -> Result<Stepped, SolveError> {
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
        let impact = impact::impact(model, before, t, &z, e, model.mu_max)?;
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
            compliance::check_exclusive(self.model(), after, t, &x, "landing")?;
        }
        self.glass = Stepper::carry_on(&self.air, self.glass.limits, x);
        self.mode = after;
        event.kind = EventKind::Landing;
        event.after = after;
        self.record(event)?;
        self.settle(count, from_rest)
    }
}
