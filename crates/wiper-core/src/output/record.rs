//! What a run records: its events, its trace and its summary.

use crate::events::guard::Guard;
use crate::model::glass::State;
use crate::model::mode::Mode;
use crate::output::summary::Summary;

/// What happened at an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EventKind {
    /// The tip came to rest and stays: slip → stick.
    SlipToStick,
    /// Static friction gave way: stick → slip.
    StickToSlip,
    /// v̇3 = 0 but stick cannot hold: the slip continues in the other direction.
    SlipReversal,
    /// v̇3 = 0 but stick cannot hold: the tip rests for an instant and slips on the same way.
    SlipRest,
    /// The shoulder touched the head.
    ContactOn,
    /// The shoulder left the head.
    ContactOff,
    /// N = 0: the blade leaves the glass (the run ends there, or flies on).
    Jump,
    /// The tip lands on the glass and stays (an impact without rebound).
    Landing,
    /// The tip hits the glass and rebounds (restitution > 0).
    Bounce,
    /// The tip, sliding where rigid glass cannot hold it (Painlevé), takes the impulse of the
    /// lip's stiff limit without a collision, and leaves the glass or stops sliding.
    WithoutCollision,
}

impl EventKind {
    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::SlipToStick => "slip_to_stick",
            EventKind::StickToSlip => "stick_to_slip",
            EventKind::SlipReversal => "slip_reversal",
            EventKind::SlipRest => "slip_rest",
            EventKind::ContactOn => "contact_on",
            EventKind::ContactOff => "contact_off",
            EventKind::Jump => "jump",
            EventKind::Landing => "landing",
            EventKind::Bounce => "bounce",
            EventKind::WithoutCollision => "without_collision",
        }
    }
}

/// A located event.
#[derive(Clone, Copy, Debug)]
pub struct Event {
    /// What happened.
    pub kind: EventKind,
    /// The guard whose zero located it.
    pub guard: Guard,
    /// When (s).
    pub t: f64,
    /// θ, θ̇, φ, φ̇ at the event (after an impact: before its impulse).
    pub x: State,
    /// The state before the event.
    pub before: Mode,
    /// The state after it.
    pub after: Mode,
    /// |R|/scale of the guard at the located point.
    pub residual: f64,
    /// dR/dt / scale at the located point (1/s): how fast the surface is crossed.
    pub rate: f64,
    /// The root of the guard on the dense output, before the slack-variable landing (s).
    pub t_dense: f64,
    /// Slack steps taken (0 when the event was found at an instant where another happened).
    pub slack_iterations: u32,
}

/// A point of the trace.
#[derive(Clone, Copy, Debug)]
pub struct TracePoint {
    /// When (s).
    pub t: f64,
    /// θ, θ̇, φ, φ̇ (rad, rad/s).
    pub x: State,
    /// Normal force N (N).
    pub n: f64,
    /// Friction force f (N).
    pub f: f64,
    /// Tip position along the glass v3 (m).
    pub v3: f64,
    /// Its rate (m/s).
    pub v3d: f64,
    /// Its acceleration (m/s²).
    pub v3dd: f64,
    /// The state at the point.
    pub mode: Mode,
    /// Whether the point is an event (recorded in the state after the switch).
    pub event: bool,
    /// The gap between tip and glass (m): 0 on the glass.
    pub gap: f64,
    /// The head's position r along its axis from the holder (m; l0 − h_d with the blade straight
    /// on the glass) and its rate (m/s).
    pub head_r: f64,
    /// The rate of `head_r` (m/s).
    pub head_r_dot: f64,
}

/// Everything one run produces.
#[derive(Clone, Debug)]
pub struct Run {
    /// Every event, in time order.
    pub events: Vec<Event>,
    /// The trace, if one was asked for in memory.
    pub trace: Vec<TracePoint>,
    /// The summary (one result row).
    pub summary: Summary,
}
