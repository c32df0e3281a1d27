//! The run on a compliant lip (MODEL.md, "A compliant lip"): the whole run in the flight
//! coordinates, the tip in the lip (slip or stick, N the lip's law) or off it, and the rules at
//! its events. The lip decides N, so the friction rules of Section 4.2 always have their answer:
//! stick → slip the way the load pushes the tip, slip → stick where the static friction holds,
//! else a slip from rest the way the tip accelerates; the tip leaves the lip where the lip stops
//! pushing (the jump, and later lift-offs), and comes back where it reaches the lip's surface.

use super::sim::{MAX_SWITCHES_AT_ONCE, Sim, Stepped, angles};
use crate::error::SolveError;
use crate::events::guard::Guard;
use crate::model::flight::FlightState;
use crate::model::mode::{Contact, Mode, Tip};
use crate::output::record::{Event, EventKind};
use crate::simulate::flow::FlightObs;
use crate::simulate::options::AfterJump;
use crate::simulate::switching::{self, REST_LIMIT};

/// The tip's speed along the glass that counts as at rest after a slip from rest on a lip, in
/// units of the rates' absolute tolerance at the lip's length ([`Sim::resolved_speed`]).
const RESOLVED: f64 = 100.0;

/// A release at a penetration below this fraction of the lip's reference depth is a release
/// through its surface (δ = 0, at round-off), with no surface left to relax.
const SURFACE: f64 = 1e-10;

/// What applying a rule on the lip did.
enum Applied {
    /// A new state (whether it is a slip from rest).
    Switched(bool),
    /// The lip stopped pushing and the run ends there (the paper's mode).
    Jumped,
}

impl<'a, 's, const S: usize> Sim<'a, 's, S> {
    /// Applies the rule for `guard` at the current point of a run on a compliant lip, whose
    /// guards are `obs`, then settles there (`count` switches so far at this instant).
    pub(super) fn apply_on_lip(
        &mut self,
        guard: Guard,
        obs: &FlightObs,
        t_dense: f64,
        iterations: u32,
        count: u32,
    ) -> Result<Stepped, SolveError> {
        match self.lip_rule(guard, obs, t_dense, iterations)? {
            Applied::Jumped => Ok(Stepped::Jumped),
            Applied::Switched(from_rest) => self.settle_on_lip(count, from_rest),
        }
    }

    /// The rule for `guard` on or off the lip at the current point, with its event recorded.
    fn lip_rule(
        &mut self,
        guard: Guard,
        obs: &FlightObs,
        t_dense: f64,
        iterations: u32,
    ) -> Result<Applied, SolveError> {
        let (before, t, z, model) = (self.mode, self.air.t, self.air.x, self.model());
        let (v, d) = obs.of(guard);
        let event = |kind, after| Event {
            kind,
            guard,
            t,
            x: angles(&z),
            before,
            after,
            residual: v.abs() / guard.scale(model),
            rate: d / guard.scale(model),
            t_dense,
            slack_iterations: iterations,
        };
        // A landing at rest that slides from rest arms its slip the way a slip from rest does.
        let mut landed_from_rest = false;
        let (after, kind) = match guard {
            Guard::Landing => {
                // The tip reaches the lip's surface: in contact, sliding the way it moves along
                // the glass, or by the slip→stick rule where it arrives at rest.
                self.flight.left.set(None);
                self.rec.impact((-obs.ev.gap_dot).max(0.0));
                let (after, from_rest) = self.lip_contact(before.contact, t, &z, obs.ev.v3d)?;
                landed_from_rest = from_rest;
                (after, EventKind::Landing)
            }
            Guard::Jump => {
                // The lip stops pushing: the tip leaves it (the jump, at the first time).
                self.rec.summary.t_jump.is_none().then(|| self.lip_first_lift_off(t, &z));
                // Where the lip let go with the tip still in it, its surface relaxes from there;
                // where the tip left through the surface (δ at round-off of zero) there is none.
                let (depth, lip) = (-obs.ev.gap, model.lip.expect("on a lip"));
                let inside = depth > SURFACE * lip.depth_ref;
                self.flight.left.set(inside.then_some((t, depth, lip.relaxation(obs.ev.w_nn))));
                self.record(event(EventKind::Jump, Mode { tip: Tip::Flight, ..before }))?;
                self.rec.lip_point(t, &z, before, &obs.ev, true);
                if self.span.after_jump == AfterJump::Stop {
                    return Ok(Applied::Jumped);
                }
                self.mode = Mode { tip: Tip::Flight, ..before };
                return Ok(Applied::Switched(false));
            }
            Guard::StickToSlipNeg | Guard::StickToSlipPos => {
                // Eq. 58: the static friction saturates; the tip slips the way it is pushed
                // (always consistent here: N does not depend on f).
                let dir = if guard == Guard::StickToSlipNeg { -1 } else { 1 };
                (Mode { tip: Tip::Slip { dir }, ..before }, EventKind::StickToSlip)
            }
            Guard::SlipToStick => self.lip_slip_to_stick(before, t, &z, obs.ev.v3)?,
            _ => switching::shoulder(before, guard).expect("a shoulder guard"),
        };
        self.mode = after;
        self.record(event(kind, after))?;
        let from_rest = matches!(kind, EventKind::StickToSlip | EventKind::SlipRest | EventKind::SlipReversal);
        Ok(Applied::Switched(from_rest || landed_from_rest))
    }

    /// The tip coming into contact with the lip at (t, z), moving along the glass at `v3d`: a
    /// slip that way, or the slip→stick rule where it comes at rest; whether that is a slip from
    /// rest.
    fn lip_contact(&self, contact: Contact, t: f64, z: &FlightState, v3d: f64) -> Result<(Mode, bool), SolveError> {
        let p = &self.model().p;
        let slip = Mode { tip: Tip::Slip { dir: if v3d >= 0.0 { 1 } else { -1 } }, contact };
        if v3d.abs() > REST_LIMIT * p.amplitude * p.omega {
            return Ok((slip, false));
        }
        let v3 = self.flight.eval(slip, t, z)?.v3;
        let (after, _) = self.lip_slip_to_stick(slip, t, z, v3)?;
        Ok((after, !after.tip.is_stick()))
    }

    /// The slip→stick rule on the lip in slip `mode` at (t, z), the tip at v3 along the glass:
    /// stick there if the static friction it needs is within μ_max N and not on that bound and
    /// rising; else a slip from rest against that friction, the way the tip then accelerates (N
    /// does not depend on f here, so that slip is always consistent: d v̈3 = w_TT (|f| − μ_max N)
    /// with w_TT = T M⁻¹ Tᵀ > 0).
    fn lip_slip_to_stick(&self, mode: Mode, t: f64, z: &FlightState, v3: f64) -> Result<(Mode, EventKind), SolveError> {
        let Tip::Slip { dir: old } = mode.tip else { unreachable!("the slip-to-stick rule starts in slip") };
        let stick = Mode { tip: Tip::Stick { alpha: v3 }, ..mode };
        let o = self.flight.observe(stick, t, z)?;
        let friction = |g| matches!(g, Guard::StickToSlipNeg | Guard::StickToSlipPos);
        if switching::violated(self.model(), stick, &o, None, friction).is_none() {
            return Ok((stick, EventKind::SlipToStick));
        }
        let dir: i8 = if o.ev.f > 0.0 { -1 } else { 1 };
        Ok((
            Mode { tip: Tip::Slip { dir }, ..mode },
            if dir == old { EventKind::SlipRest } else { EventKind::SlipReversal },
        ))
    }

    /// The smallest tip speed along the glass (m/s) the integrator resolves on a lip: a hundred
    /// times the rates' absolute tolerance (atol/T) at the lip's length. The lip's fast normal
    /// mode leaves the tangential speed that much error, in both signs, so a slip from rest
    /// counts as at rest until it is faster than that.
    fn resolved_speed(&self) -> f64 {
        let p = &self.model().p;
        RESOLVED * self.opts.atol / p.time_scale() * p.l2
    }

    /// The summary of the first lift-off from the lip at (t, z), and its jump margin.
    fn lip_first_lift_off(&mut self, t: f64, z: &FlightState) {
        let (contact, air) = (self.mode.contact, &self.air);
        let margin = super::margin::held_min_on_lip(
            &self.model().p,
            contact,
            air.method,
            air.limits,
            (t, *z, air.h),
            self.span.t_end,
        );
        self.first_lift_off(t, &angles(z), margin);
    }

    /// Switches while a guard of the current state must fire at the current point of a run on
    /// a lip, at most [`MAX_SWITCHES_AT_ONCE`] times in all; then restarts the integrator there.
    pub(super) fn settle_on_lip(&mut self, mut count: u32, mut from_rest: bool) -> Result<Stepped, SolveError> {
        loop {
            let (t, z, model) = (self.air.t, self.air.x, self.model());
            let obs = self.flight.observe(self.mode, t, &z)?;
            let armed = if from_rest {
                switching::armed_from_rest(model, self.mode, &obs, self.resolved_speed())
            } else {
                None
            };
            if let Some(g) = switching::violated(model, self.mode, &obs, armed, |_| true) {
                count += 1;
                if count > MAX_SWITCHES_AT_ONCE {
                    return Err(SolveError::Chattering { t, count, mode: self.mode });
                }
                let (before, recorded) = (self.mode, self.rec.events.len());
                match self.lip_rule(g, &obs, t, 0)? {
                    Applied::Jumped => return Ok(Stepped::Jumped),
                    Applied::Switched(rest) if self.mode != before => {
                        from_rest = rest;
                        continue;
                    }
                    // The switch left the state as it was: the state is settled.
                    Applied::Switched(_) => self.rec.events.truncate(recorded),
                }
            }
            self.air.restart(obs.ev.zdot);
            self.air_obs = obs;
            self.armed = armed;
            if self.flight.on_lip(self.mode) {
                self.rec.lip_point(t, &z, self.mode, &obs.ev, t > 0.0);
            } else {
                self.rec.flight_point(t, &z, self.mode, &obs.ev, t > 0.0);
            }
            return Ok(Stepped::On);
        }
    }
}
