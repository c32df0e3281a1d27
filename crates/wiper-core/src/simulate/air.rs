//! The run in the air: a step in free flight, the shoulder's contact, and the landing.

use super::sim::{MAX_SWITCHES_AT_ONCE, REST_IMPACT, Sim, Stepped, angles};
use super::step::{Advanced, Parts, advance};
use crate::contact::compliance;
use crate::contact::impact;
use crate::error::SolveError;
use crate::events::detect::ON_SURFACE;
use crate::events::guard::Guard;
use crate::integrate::stepper::Stepper;
use crate::model::lip::ContactLaw;
use crate::output::record::{Event, EventKind};
use crate::output::recorder::Observer;
use crate::simulate::flow::FlightObs;
use crate::simulate::switching;

impl<'a, 's, const S: usize> Sim<'a, 's, S> {
    /// One step in flight (`step::advance`): the landing and the shoulder's guards, the time in
    /// the air and the gap's peaks; an event in it switches by the rules below.
    pub(super) fn fly(&mut self, observer: Observer<'_>) -> Result<Stepped, SolveError> {
        let parts = Parts {
            stepper: &mut self.air,
            obs: &mut self.air_obs,
            rec: &mut self.rec,
            interior: &mut self.interior,
            armed: &mut self.armed,
        };
        match advance::<_, 6, 7, S>(&self.flight, self.mode, self.span.t_end, self.observed, parts, observer)? {
            Advanced::On => Ok(Stepped::On),
            Advanced::Event { guard, obs, t_dense, iterations } => {
                self.apply_in_flight(guard, &obs, t_dense, iterations, 1)
            }
        }
    }

    /// Switches while a guard in flight must fire at the current point (counting on from
    /// `count`), then restarts the integrator there.
    pub(super) fn settle_in_flight(&mut self, mut count: u32) -> Result<Stepped, SolveError> {
        if self.model().lip.is_some() {
            return self.settle_on_lip(count, false);
        }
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
        if self.model().lip.is_some() {
            return self.apply_on_lip(guard, obs, t_dense, iterations, count);
        }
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
        if model.p.contact == ContactLaw::StiffLimit {
            return self.land_in_the_limit(Event { kind: EventKind::Landing, ..event }, count);
        }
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
            // The rule decides here: which of contact and flight were consistent is counted
            // (bookkeeping: its evaluations are not the solve's).
            let counts = self.flow.counts();
            let _ = self.consistency(before.contact, t, &angles(&impact.after));
            self.flow.restore(counts);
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
        // A landing with no speed to take where the glass would have to pull (N < 0 in the
        // state it lands in) is a graze: with D > 0 the free tip accelerates away (g̈_free =
        // −D N > 0), so it flies on, a bounce, instead of a contact of zero duration.
        if self.model().eval(after, t, &x)?.n < 0.0 {
            self.air.x = impact.after;
            self.record(Event { kind: EventKind::Bounce, ..event })?;
            return self.settle_in_flight(count);
        }
        self.glass = Stepper::carry_on(&self.air, self.glass.limits, x);
        self.mode = after;
        event.kind = EventKind::Landing;
        event.after = after;
        self.record(event)?;
        self.settle(count, from_rest)
    }
}
