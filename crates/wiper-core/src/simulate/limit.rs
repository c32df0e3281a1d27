//! Rigid glass in the stiff limit of a lip (MODEL.md, "What the stiff limit decides"): after the
//! first lift-off, what decides a landing, and a sliding tip the glass cannot hold, is what a
//! Kelvin-Voigt lip of damping ratio `contact_damping_ratio` does as its stiffness grows
//! (`contact::limit`): the impact's impulse with the rebound its spring gives back, a jam's
//! included; then, where the tip does not rebound, the tip stays on the glass where contact is
//! consistent, leaves where only free flight is, and where it slides in Painlevé's case (the
//! lip's contact unstable) takes the impulse without collision. Each decision is counted as
//! unique, indeterminate (both contact and flight consistent) or inconsistent (neither).

use super::sim::{REST_IMPACT, Sim, Stepped, angles};
use crate::contact::compliance;
use crate::contact::limit::lip_limit;
use crate::error::SolveError;
use crate::events::detect::ON_SURFACE;
use crate::integrate::stepper::Stepper;
use crate::model::flight::FlightState;
use crate::model::glass::State;
use crate::model::mode::{Contact, Mode, Tip};
use crate::output::record::{Event, EventKind};
use crate::simulate::switching::{self, REST_LIMIT};

/// A rebound that would rise less than this (m) against the free tip's acceleration is a landing
/// at rest: 1 nm, the indentation under Table 1's preload of a lip of k = 2e8 N/m, at the top of
/// the stiffnesses that the convergence study resolves (MODEL.md).
pub const REST_HEIGHT: f64 = 1e-9;

/// What is consistent for a tip on the glass after an impulse.
pub(super) struct Consistency {
    /// On the glass: its mode, whether a slip from rest, whether N ≥ 0 there, and D (1 in stick);
    /// or why no mode is consistent.
    pub glass: Result<(Mode, bool, bool, f64), SolveError>,
    /// Whether free flight is consistent.
    pub flight_ok: bool,
}

/// Where the tip goes once an impulse has left it without a rebound.
enum Next {
    /// On the glass in this state (whether it is a slip from rest).
    Glass(Mode, bool),
    /// Off it.
    Flight,
    /// Sliding where the glass cannot hold it: an impact without collision.
    WithoutCollision(Mode),
}

impl<'a, 's, const S: usize> Sim<'a, 's, S> {
    /// The speed (m/s) of a rebound or an approach below which it counts as none.
    fn rest_speed(&self) -> f64 {
        let p = &self.model().p;
        REST_IMPACT * p.amplitude * p.omega
    }

    /// Whether the tip at (t, z) leaving the glass at `gap_dot` after an impulse flies: faster
    /// than the rest speed, and, against the free tip's acceleration towards the glass, rising
    /// higher than [`REST_HEIGHT`]. Below that a cascade of ever smaller bounces (each e times
    /// the last) ends: the stiff limit's lip does not resolve it, and the bounces accumulate.
    fn rebounds(&self, t: f64, z: &FlightState, gap_dot: f64) -> Result<bool, SolveError> {
        if gap_dot <= self.rest_speed() {
            return Ok(false);
        }
        let g = self.flight.eval(Mode { tip: Tip::Flight, ..self.mode }, t, z)?.gap_acc;
        Ok(g >= 0.0 || gap_dot * gap_dot / (-2.0 * g) > REST_HEIGHT)
    }

    /// A landing (the tip reaching the glass at the current point of the flight, `event` the
    /// landing's, its type to be set) by the stiff limit: a rebound, or the tip on the glass by
    /// [`Sim::next_after`].
    pub(super) fn land_in_the_limit(&mut self, event: Event, count: u32) -> Result<Stepped, SolveError> {
        let (before, t, z, model) = (self.mode, self.air.t, self.air.x, self.model());
        let speed = -model.flight_rows(before.contact, model.holder(t), &z).gap_dot;
        self.rec.impact(speed.max(0.0));
        let impact = lip_limit(model, before, t, &z, model.p.contact_damping_ratio, false)?;
        if speed > self.rest_speed() && self.rebounds(t, &impact.after, impact.gap_dot_after)? {
            self.air.x = impact.after;
            self.record(Event { kind: EventKind::Bounce, ..event })?;
            return self.settle_in_flight(count);
        }
        self.take_next(event, impact.after, count, true)
    }

    /// After an impulse that leaves the tip at `z` on the glass without a rebound: the tip on
    /// the glass, off it, or (`collide` allows it once) an impact without collision.
    fn take_next(&mut self, event: Event, z: FlightState, count: u32, collide: bool) -> Result<Stepped, SolveError> {
        let t = self.air.t;
        let x = angles(&z);
        match self.next_after(self.mode.contact, t, &x)? {
            Next::Glass(after, from_rest) => {
                self.glass = Stepper::carry_on(&self.air, self.glass.limits, x);
                self.mode = after;
                let kind = if event.kind == EventKind::WithoutCollision { event.kind } else { EventKind::Landing };
                self.record(Event { kind, after, ..event })?;
                self.settle(count, from_rest)
            }
            Next::Flight => {
                self.air.x = z;
                let kind = if event.kind == EventKind::WithoutCollision { event.kind } else { EventKind::Bounce };
                self.record(Event { kind, after: Mode { tip: Tip::Flight, ..self.mode }, ..event })?;
                self.settle_in_flight(count)
            }
            Next::WithoutCollision(slip) if collide => {
                let impulse = lip_limit(self.model(), slip, t, &z, self.model().p.contact_damping_ratio, true)?;
                let event = Event { kind: EventKind::WithoutCollision, before: slip, ..event };
                if self.rebounds(t, &impulse.after, impulse.gap_dot_after)? {
                    self.air.x = impulse.after;
                    self.mode = Mode { tip: Tip::Flight, ..slip };
                    self.record(Event { after: self.mode, ..event })?;
                    return self.settle_in_flight(count);
                }
                self.take_next(event, impulse.after, count, false)
            }
            Next::WithoutCollision(slip) => {
                let d = compliance::contact_compliance(self.model(), slip, t, &x)?;
                Err(SolveError::InconsistentContact { t, at: "impact without collision", d })
            }
        }
    }

    /// Which of contact and free flight are consistent for the tip at (t, x) on the glass, its
    /// rates those after an impulse (ġ = 0), and the decision counted: the mode it would take on
    /// the glass (stick where static friction holds it at rest, else the slip the way it moves),
    /// contact consistent there if N ≥ 0, flight if the free tip does not accelerate into the glass.
    pub(super) fn consistency(&mut self, contact: Contact, t: f64, x: &State) -> Result<Consistency, SolveError> {
        let model = self.model();
        let p = &model.p;
        let free = self.flight.eval(Mode { tip: Tip::Flight, contact }, t, &model.lift(t, x))?;
        let flight_ok = free.gap_acc >= -ON_SURFACE * p.l2 / (p.time_scale() * p.time_scale());
        let glass = match switching::landed(self.flow, contact, t, x) {
            Ok((mode, from_rest)) => {
                let n = self.flow.eval(mode, t, x)?.n;
                let d = if mode.tip.is_stick() { 1.0 } else { compliance::contact_compliance(model, mode, t, x)? };
                Ok((mode, from_rest, n >= 0.0, d))
            }
            Err(e) => Err(e),
        };
        let contact_ok = matches!(glass, Ok((_, _, true, _)));
        self.rec.decision(contact_ok, flight_ok);
        Ok(Consistency { glass, flight_ok })
    }

    /// Where the tip at (t, x) on the glass after an impulse goes (its decision counted): on the
    /// glass where contact is consistent there with D > 0, off it where only free flight is;
    /// sliding in Painlevé's case (D ≤ 0) it takes the impulse without collision.
    fn next_after(&mut self, contact: Contact, t: f64, x: &State) -> Result<Next, SolveError> {
        let Consistency { glass, flight_ok } = self.consistency(contact, t, x)?;
        let model = self.model();
        let next = match glass {
            Ok((mode, from_rest, contact_ok, d)) => {
                let sliding = matches!(mode.tip, Tip::Slip { .. })
                    && model.tip_velocity(t, x).abs() > REST_LIMIT * model.p.amplitude * model.p.omega;
                if contact_ok && d > 0.0 {
                    Next::Glass(mode, from_rest)
                } else if sliding && (contact_ok || !flight_ok) {
                    Next::WithoutCollision(mode)
                } else if flight_ok {
                    Next::Flight
                } else {
                    return Err(SolveError::InconsistentContact { t, at: "landing", d });
                }
            }
            Err(SolveError::InconsistentFriction { .. }) if flight_ok => Next::Flight,
            Err(e) => return Err(e),
        };
        Ok(next)
    }

    /// A tip sliding on the glass at the current point where contact and flight are not
    /// exclusive (D ≤ 0 at N = 0): the impulse without collision of the stiff limit, then the
    /// tip off the glass or stopped on it.
    pub(super) fn lift_off_without_collision(&mut self, event: Event, count: u32) -> Result<Stepped, SolveError> {
        let (t, x, mode) = (self.glass.t, self.glass.x, self.mode);
        self.rec.decision(false, false);
        let z = self.model().lift(t, &x);
        self.air = Stepper::carry_on(&self.glass, self.air.limits, z);
        let impulse = lip_limit(self.model(), mode, t, &z, self.model().p.contact_damping_ratio, true)?;
        let event = Event { kind: EventKind::WithoutCollision, before: mode, ..event };
        self.mode = Mode { tip: Tip::Flight, ..mode };
        if self.rebounds(t, &impulse.after, impulse.gap_dot_after)? {
            self.air.x = impulse.after;
            self.record(Event { after: self.mode, ..event })?;
            self.armed = None;
            return self.settle_in_flight(count);
        }
        self.take_next(event, impulse.after, count, false)
    }
}
