//! The switching rules of Section 4.2, as functions of the model, the discrete state, the guard
//! that fired and the continuous state, each in one place:
//!
//! * **Jump** (N = 0, Section 4.3): the run ends, or (`after_jump: continue`) the tip lifts
//!   off where free flight is consistent (`contact::compliance`).
//! * **Landing** (the gap closes, beyond the paper): an impact (`flight::impact`), then the
//!   tip slips the way it moves along the glass, or, landing at rest, the slip→stick rule
//!   decides ([`landed`]).
//! * **Shoulder contact** (Eq. 60 corrected, Eq. 1): θ+θ0 = ±θ_c switches the branch of M_k1.
//! * **Slip → stick** (Eq. 56, v̇3 = 0): stick at α = v3 if the static friction it needs is
//!   within μ_max N (Eqs. 12-13) and not on that bound and rising; otherwise the tip slips on
//!   from rest ([`slip_from_rest`]).
//! * **Stick → slip** (Eq. 58, |f| = μ_max N): the tip slips the way the load pushes it, against
//!   the saturated friction, where that is consistent ([`slip_at_saturation`]).
//! * **Slip from rest** after v̇3 = 0 where stick cannot hold ([`slip_from_rest`]): in the
//!   direction against the friction that holding the tip would need if that slip is consistent
//!   (the tip accelerates that way: d v̈3 ≥ 0), else the other way; if neither is consistent the
//!   friction problem has no solution (Painlevé, MODEL.md) and the run fails as
//!   `inconsistent_friction`.
//! * **Which guards must fire at once** ([`violated`]): a guard past its surface, or on it and
//!   moving outwards. Right after a slip from rest, its own slip→stick guard sits on the surface
//!   by construction: the tip is at rest, after stick→slip to the accuracy of the stick
//!   constraint (whose residual also sets v̈3 at that instant). So within [`REST_LIMIT`] of aω
//!   the guard is armed at its value there ([`armed_from_rest`]), not fired; detection counts it
//!   as just below its surface, so that if the tip does not move in its slip direction within the
//!   first step, that is a crossing there.

use crate::error::SolveError;
use crate::events::detect::ON_SURFACE;
use crate::events::guard::{Armed, Guard};
use crate::model::blade::Model;
use crate::model::glass::FrictionResponse;
use crate::model::glass::State;
use crate::model::mode::{Contact, Mode, Tip};
use crate::output::record::EventKind;
use crate::simulate::flow::{Flow, Obs};

/// The tip counts as at rest when a slip starts from rest if |v̇3| is within this fraction of
/// aω: after stick→slip, v̇3 is the stick state's velocity residual, which the
/// Baumgarte-stabilised constraint keeps small (1e-10 to 1e-6 of aω, growing with the tolerance).
pub const REST_LIMIT: f64 = 1e-4;

/// What firing a guard does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fired {
    /// N reached 0: the blade leaves the glass and the run ends.
    Jump,
    /// The new discrete state, and what the event was.
    Switch(Mode, EventKind),
}

/// The shoulder-contact branch a contact guard switches to (on the glass or in flight), with
/// its event; `None` for the other guards.
pub fn shoulder(mode: Mode, guard: Guard) -> Option<(Mode, EventKind)> {
    let c = match guard {
        Guard::ContactOnPlus => Contact::Plus,
        Guard::ContactOnMinus => Contact::Minus,
        Guard::ContactOffPlus | Guard::ContactOffMinus => Contact::Free,
        _ => return None,
    };
    Some((Mode { contact: c, ..mode }, if c == Contact::Free { EventKind::ContactOff } else { EventKind::ContactOn }))
}

/// The rule for `guard` firing in `mode` on the glass at (t, x), whose observation is `obs`.
pub fn fire(flow: &Flow<'_>, mode: Mode, guard: Guard, t: f64, x: &State, obs: &Obs) -> Result<Fired, SolveError> {
    if let Some((m, k)) = shoulder(mode, guard) {
        return Ok(Fired::Switch(m, k));
    }
    Ok(match guard {
        Guard::Jump => Fired::Jump,
        Guard::Landing => unreachable!("the landing guard is active only in flight"),
        Guard::ContactOnPlus | Guard::ContactOnMinus | Guard::ContactOffPlus | Guard::ContactOffMinus => {
            unreachable!("handled above")
        }
        Guard::StickToSlipNeg | Guard::StickToSlipPos => {
            // Eq. 58: the friction saturates; f = +μ_max N acts in +y, so the tip is pushed −y
            // (and the other way round).
            let pushed = if guard == Guard::StickToSlipNeg { -1 } else { 1 };
            let dir = slip_at_saturation(flow, mode, t, x, pushed, (obs.ev.f, obs.ev.n))?;
            Fired::Switch(Mode { tip: Tip::Slip { dir }, ..mode }, EventKind::StickToSlip)
        }
        Guard::SlipToStick => {
            let Tip::Slip { dir: old } = mode.tip else {
                unreachable!("the slip-to-stick guard is active only in slip")
            };
            // v̇3 = 0 (Eq. 56): stick at α = v3 if the friction it needs is admissible (Eqs. 12-13).
            let stick = Mode { tip: Tip::Stick { alpha: obs.ev.v3 }, ..mode };
            let o = flow.observe(stick, t, x)?;
            let friction = |g| matches!(g, Guard::StickToSlipNeg | Guard::StickToSlipPos);
            if violated(flow.model, stick, &o, None, friction).is_none() {
                Fired::Switch(stick, EventKind::SlipToStick)
            } else {
                let first: i8 = if o.ev.f > 0.0 { -1 } else { 1 };
                let slip = slip_from_rest(flow, mode, t, x, first, (o.ev.f, o.ev.n))?;
                let Tip::Slip { dir } = slip.tip else { unreachable!("a slip state") };
                Fired::Switch(slip, if dir == old { EventKind::SlipRest } else { EventKind::SlipReversal })
            }
        }
    })
}

/// The slip direction when the static friction saturates at (t, x) with the tip pushed in
/// direction `pushed`. At that instant v̈3 is only the residual of the stick constraint, so a
/// direction is judged by the tip's response to friction (`Model::friction_response`): slipping
/// in d from saturation gives d v̈3 = k (|f_stick| − μ_max N_d) with N_d = N0 − d μ_max n_f N_d,
/// which grows positive after the instant iff k > 0 and 1 + d μ_max n_f > 0. So the tip slips the
/// way it is pushed when that holds (always, away from Painlevé states), the other way when only
/// that holds (k < 0), and otherwise no friction state is consistent.
pub fn slip_at_saturation(
    flow: &Flow<'_>,
    mode: Mode,
    t: f64,
    x: &State,
    pushed: i8,
    needed: (f64, f64),
) -> Result<i8, SolveError> {
    let m = flow.model;
    let FrictionResponse { k, n_f, .. } =
        m.friction_response(mode.contact, t, x).ok_or(SolveError::Singular { t, mode, what: "friction response" })?;
    for d in [pushed, -pushed] {
        let d_f = f64::from(d);
        if d_f * f64::from(pushed) * k > 0.0 && 1.0 + d_f * m.mu_max * n_f > 0.0 {
            return Ok(d);
        }
    }
    Err(SolveError::InconsistentFriction { t, f_needed: needed.0.abs(), f_max: m.mu_max * needed.1 })
}

/// The slip state the tip takes from rest at (t, x): direction `first` if that slip is
/// consistent, else the other. `needed` (the f and N of holding the tip) names a failure.
pub fn slip_from_rest(
    flow: &Flow<'_>,
    mode: Mode,
    t: f64,
    x: &State,
    first: i8,
    needed: (f64, f64),
) -> Result<Mode, SolveError> {
    let p = &flow.model.p;
    let acc_tol = ON_SURFACE * p.amplitude * p.omega / p.time_scale();
    for dir in [first, -first] {
        let slip = Mode { tip: Tip::Slip { dir }, ..mode };
        let e = flow.eval(slip, t, x)?;
        if f64::from(dir) * e.v3dd >= -acc_tol {
            return Ok(slip);
        }
    }
    Err(SolveError::InconsistentFriction { t, f_needed: needed.0.abs(), f_max: flow.model.mu_max * needed.1 })
}

/// The guard armed at a slip from rest in `mode`, with its band (the |v̇3| the slip starts
/// from, at least `floor` m/s), if the tip is at rest within [`REST_LIMIT`].
pub fn armed_from_rest<E>(model: &Model, mode: Mode, obs: &Obs<E>, floor: f64) -> Option<Armed> {
    let g = Guard::SlipToStick;
    let sc = g.scale(model);
    let v = obs.of(g).0.abs();
    (matches!(mode.tip, Tip::Slip { .. }) && v <= REST_LIMIT * sc)
        .then_some(Armed { guard: g, band: v.max(ON_SURFACE * sc).max(floor) })
}

/// The first guard of `mode` (among those `which` selects) that must fire at once at the point
/// of `obs` (on the glass or in flight): past its surface, or on it and moving outwards. The
/// `armed` guard within its band (see [`armed_from_rest`]) is not fired.
pub fn violated<E>(
    model: &Model,
    mode: Mode,
    obs: &Obs<E>,
    armed: Option<Armed>,
    which: impl Fn(Guard) -> bool,
) -> Option<Guard> {
    let ts = model.p.time_scale();
    Guard::active(mode).as_slice().iter().copied().filter(|&g| which(g)).find(|&g| {
        let (v, d) = obs.of(g);
        let sc = g.scale(model);
        let d_tol = ON_SURFACE * sc / ts;
        if armed.is_some_and(|a| a.guard == g && v.abs() <= a.band) {
            return false;
        }
        v > ON_SURFACE * sc || (v > -ON_SURFACE * sc && d > d_tol)
    })
}

/// The state of the tip on the glass after a landing without rebound at (t, x), its rates those
/// after the impulse: slip the way the tip moves along the glass; or, where it moves within
/// [`REST_LIMIT`] of aω, the slip→stick rule (stick where the static friction it needs is
/// admissible, else a slip from rest). Whether that is a slip from rest.
pub fn landed(flow: &Flow<'_>, contact: Contact, t: f64, x: &State) -> Result<(Mode, bool), SolveError> {
    let p = &flow.model.p;
    let v3d = flow.model.tip_velocity(t, x);
    let slip = Mode { tip: Tip::Slip { dir: if v3d >= 0.0 { 1 } else { -1 } }, contact };
    if v3d.abs() > REST_LIMIT * p.amplitude * p.omega {
        return Ok((slip, false));
    }
    let obs = flow.observe(slip, t, x)?;
    match fire(flow, slip, Guard::SlipToStick, t, x, &obs)? {
        Fired::Switch(m, _) => Ok((m, !m.tip.is_stick())),
        Fired::Jump => unreachable!("the slip-to-stick rule does not jump"),
    }
}
