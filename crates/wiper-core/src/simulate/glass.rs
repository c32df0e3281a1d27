//! The run on the glass: a step, the switching rules of Section 4.2 at an event, and the
//! lift-off.

use super::sim::{MAX_SWITCHES_AT_ONCE, Sim, Stepped};
use super::step::{Advanced, Parts, advance};
use crate::contact::compliance;
use crate::error::SolveError;
use crate::events::detect::ON_SURFACE;
use crate::events::guard::Guard;
use crate::integrate::stepper::Stepper;
use crate::model::glass::State;
use crate::model::lip::ContactLaw;
use crate::model::mode::{Mode, Tip};
use crate::output::record::{Event, EventKind};
use crate::output::recorder::Observer;
use crate::simulate::flow::Obs;
use crate::simulate::margin::{self};
use crate::simulate::options::AfterJump;
use crate::simulate::switching::{self, Fired};

/// What applying a rule on the glass did.
enum Applied {
    /// A new state on the glass; whether it is a slip from rest.
    Switched(bool),
    /// N reached zero: the run ends (the paper's mode), or the blade lifts off; `release` where
    /// no friction state is consistent and the free tip leaves the glass.
    Jumped,
    LiftOff {
        release: bool,
    },
}

impl<'a, 's, const S: usize> Sim<'a, 's, S> {
    /// One step on the glass (`step::advance`); an event in it switches by the rules below.
    pub(super) fn step(&mut self, observer: Observer<'_>) -> Result<Stepped, SolveError> {
        let parts = Parts {
            stepper: &mut self.glass,
            obs: &mut self.obs,
            rec: &mut self.rec,
            interior: &mut self.interior,
            armed: &mut self.armed,
        };
        match advance::<_, 4, 5, S>(self.flow, self.mode, self.span.t_end, self.observed, parts, observer)? {
            Advanced::On => Ok(Stepped::On),
            Advanced::Event { guard, obs, t_dense, iterations } => {
                match self.apply(guard, &obs, t_dense, iterations)? {
                    Applied::Jumped => Ok(Stepped::Jumped),
                    Applied::LiftOff { release } => self.lift_off(1, release),
                    Applied::Switched(from_rest) => self.settle(1, from_rest),
                }
            }
        }
    }

    /// Applies the rule for `guard` on the glass at the current point and records the event.
    fn apply(&mut self, guard: Guard, obs: &Obs, t_dense: f64, iterations: u32) -> Result<Applied, SolveError> {
        let (before, t, x, model) = (self.mode, self.glass.t, self.glass.x, self.model());
        let (fired, release) = match switching::fire(self.flow, self.mode, guard, t, &x, obs) {
            // After the first lift-off, where no friction state is consistent but the free tip
            // would accelerate away from the glass, it leaves it (MODEL.md, "After the lift-off").
            Err(e @ SolveError::InconsistentFriction { .. })
                if self.span.after_jump == AfterJump::Continue && self.rec.summary.t_jump.is_some() =>
            {
                if !self.leaves_glass(t, &x)? {
                    return Err(e);
                }
                (Fired::Jump, true)
            }
            r => (r?, false),
        };
        let (kind, after) = match fired {
            Fired::Jump => (EventKind::Jump, before),
            Fired::Switch(m, k) => (k, m),
        };
        self.mode = after;
        let (v, d) = obs.of(guard);
        // Located by the landing, or switched at once where the guard was already violated.
        self.record(Event {
            kind,
            guard,
            t,
            x,
            before,
            after,
            residual: v.abs() / guard.scale(model),
            rate: d / guard.scale(model),
            t_dense,
            slack_iterations: iterations,
        })?;
        if kind != EventKind::Jump {
            return Ok(Applied::Switched(matches!(
                kind,
                EventKind::StickToSlip | EventKind::SlipRest | EventKind::SlipReversal
            )));
        }
        if self.rec.summary.t_jump.is_none() {
            let g = &self.glass;
            let held = margin::held_min(&model.p, before.contact, g.method, g.limits, (t, x, g.h), self.span.t_end);
            self.first_lift_off(t, &x, held);
        }
        self.rec.point(model, t, &x, self.mode, &obs.ev, true);
        Ok(match self.span.after_jump {
            AfterJump::Stop => Applied::Jumped,
            AfterJump::Continue => Applied::LiftOff { release },
        })
    }

    /// Whether the free tip at (t, x) on the glass would accelerate away from it.
    fn leaves_glass(&self, t: f64, x: &State) -> Result<bool, SolveError> {
        let p = &self.model().p;
        let free = self.flight.eval(Mode { tip: Tip::Flight, ..self.mode }, t, &self.model().lift(t, x))?;
        Ok(free.gap_acc > ON_SURFACE * p.l2 / (p.time_scale() * p.time_scale()))
    }

    /// Switches while a guard of the current state on the glass must fire at the current point,
    /// at most [`MAX_SWITCHES_AT_ONCE`] times in all; then restarts the integrator there.
    pub(super) fn settle(&mut self, mut count: u32, mut from_rest: bool) -> Result<Stepped, SolveError> {
        loop {
            let (t, x, model) = (self.glass.t, self.glass.x, self.model());
            let obs = self.flow.observe(self.mode, t, &x)?;
            let armed = if from_rest { switching::armed_from_rest(model, self.mode, &obs, 0.0) } else { None };
            if let Some(g) = switching::violated(model, self.mode, &obs, armed, |_| true) {
                count += 1;
                if count > MAX_SWITCHES_AT_ONCE {
                    return Err(SolveError::Chattering { t, count, mode: self.mode });
                }
                let (before, recorded) = (self.mode, self.rec.events.len());
                match self.apply(g, &obs, t, 0)? {
                    Applied::Jumped => return Ok(Stepped::Jumped),
                    Applied::LiftOff { release } => return self.lift_off(count, release),
                    Applied::Switched(rest) if self.mode != before => {
                        from_rest = rest;
                        continue;
                    }
                    // The switch left the state as it was (the tip, at rest only within the
                    // stick drift, slips on the same way): the state is settled.
                    Applied::Switched(_) => self.rec.events.truncate(recorded),
                }
            }
            self.glass.restart(obs.ev.xdot);
            self.obs = obs;
            self.armed = armed;
            self.rec.point(model, t, &x, self.mode, &obs.ev, t > 0.0);
            return Ok(Stepped::On);
        }
    }

    /// The blade leaves the glass at the current point (N = 0, `after_jump: continue`): the
    /// flight starts with the head where the tip on the glass put it, where flight and contact
    /// are exclusive there (`contact::compliance::check_exclusive`; a `release` from a state with no
    /// consistent friction is checked by `leaves_glass`); `count` switches so far at this
    /// instant.
    fn lift_off(&mut self, count: u32, release: bool) -> Result<Stepped, SolveError> {
        let (t, x, model) = (self.glass.t, self.glass.x, self.model());
        if !release {
            let exclusive = compliance::check_exclusive(model, self.mode, t, &x, "lift-off");
            // In the stiff limit a tip sliding where contact and flight are not exclusive takes
            // the impulse without collision (`limit`).
            if exclusive.is_err()
                && model.p.contact == ContactLaw::StiffLimit
                && matches!(self.mode.tip, Tip::Slip { .. })
            {
                let last = *self.rec.events.last().expect("the lift-off's event");
                return self.lift_off_without_collision(last, count);
            }
            exclusive?;
        }
        self.air = Stepper::carry_on(&self.glass, self.air.limits, self.model().lift(t, &x));
        self.mode = Mode { tip: Tip::Flight, contact: self.mode.contact };
        self.armed = None;
        self.settle_in_flight(count)
    }
}
