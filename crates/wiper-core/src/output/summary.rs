//! Jump-onset metrics of one run.

use crate::error::ErrorKind;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Reached the end of the span with N > 0 throughout.
    NoJump,
    /// N reached zero: the blade leaves the glass; the run ends there, as in the paper (or, with
    /// `after_jump: continue`, flies on).
    Jumped,
    /// The solver could not continue; see `error`.
    Failed,
}

impl Status {
    /// Every status, in the order of the manual.
    pub const ALL: [Status; 3] = [Status::NoJump, Status::Jumped, Status::Failed];

    /// The status named `s` (the inverse of [`Status::as_str`]).
    pub fn parse(s: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|k| k.as_str() == s)
    }

    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::NoJump => "no_jump",
            Status::Jumped => "jumped",
            Status::Failed => "failed",
        }
    }
}

/// The summary of one run. Angles in degrees, forces in N, times in s, lengths in m.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Whether the blade jumped, did not, or the run failed.
    pub status: Status,
    /// End of the requested span (s).
    pub t_end: f64,
    /// Time reached: t_end, the jump time, or where the run failed (s).
    pub t_reached: f64,
    /// Time of the jump, N = 0 (s).
    pub t_jump: Option<f64>,
    /// Holder position y = a(1 − cos ωt) at the jump (m), 0 … 2a.
    pub y_jump: Option<f64>,
    /// Direction of travel of the holder at the jump: +1 outbound (ẏ > 0), −1 return.
    pub dir_jump: Option<i8>,
    /// θ and φ at the jump (deg).
    pub theta_jump_deg: Option<f64>,
    /// φ at the jump (deg).
    pub phi_jump_deg: Option<f64>,
    /// The attack angle θ0 at the jump (degrees): θ0 itself unless it varies along the stroke.
    pub theta0_jump_deg: Option<f64>,
    /// Normal force at t = 0, stuck at rest, with the holder's starting acceleration aω² (N).
    pub n_initial: f64,
    /// Extremes of N over step ends and event points (N).
    pub n_min: f64,
    /// Largest N (N).
    pub n_max: f64,
    /// The jump margin (N): without a jump, the smallest N over the run (minima inside steps
    /// included); with one, the smallest N were the blade held on the glass, without friction,
    /// from the jump to N's first minimum (negative). Continuous through an onset; None if the
    /// run failed. MODEL.md, "The jump margin".
    pub jump_margin: Option<f64>,
    /// Largest |θ| (deg).
    pub max_abs_theta_deg: f64,
    /// Largest |φ| (deg).
    pub max_abs_phi_deg: f64,
    /// slip → stick transitions.
    pub slip_to_stick: u64,
    /// stick → slip transitions.
    pub stick_to_slip: u64,
    /// Slip that reverses direction at v̇3 = 0 because stick cannot hold.
    pub slip_reversals: u64,
    /// Shoulder-contact onsets.
    pub contact_on: u64,
    /// Shoulder-contact releases.
    pub contact_off: u64,
    /// Fraction of t_reached spent in stick.
    pub stick_fraction: f64,
    /// Largest |Φ| = |v3 − α| in stick over step ends (m), the Baumgarte drift.
    pub max_stick_drift: f64,
    /// On a compliant lip, the deepest penetration of the tip into it (m); None on rigid glass.
    pub max_penetration: Option<f64>,
    /// Largest |R|/scale over all located events (dimensionless).
    pub max_event_residual: f64,
    /// Accepted integrator steps.
    pub steps_accepted: u64,
    /// Rejected integrator steps.
    pub steps_rejected: u64,
    /// Right-hand-side evaluations, real and dual (each dual one carries a derivative).
    pub rhs_evals: u64,
    /// Of which dual (with a time derivative).
    pub dual_evals: u64,
    /// Reason of failure, and its kind.
    pub error: Option<String>,
    /// The kind of the failure.
    pub error_kind: Option<ErrorKind>,
    /// After the lift-off (`after_jump: continue` only; None with `stop`): what the flights did.
    pub flight: Option<FlightSummary>,
}

/// What a run with `after_jump: continue` did off the glass (MODEL.md, "After the lift-off").
/// Times in s, lengths in m, speeds in m/s.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FlightSummary {
    /// Times the tip left the glass: at N = 0 from contact (the first at `t_jump`), or right
    /// after an impact (a bounce).
    pub lift_offs: u64,
    /// Impacts after which the tip left the glass at once: a rebound (restitution > 0), or a
    /// free tip accelerating away from the glass.
    pub bounces: u64,
    /// Time spent off the glass.
    pub airborne_time: f64,
    /// airborne_time / t_reached.
    pub airborne_fraction: f64,
    /// The largest gap between tip and glass (0 without a flight).
    pub max_gap: f64,
    /// The largest normal approach speed of the tip at an impact (None without one).
    pub max_landing_speed: Option<f64>,
    /// When the tip last landed to stay (None if it never did).
    pub t_last_landing: Option<f64>,
    /// Lift-offs per second over the episodes in which they repeat (lift-offs less than
    /// `CHATTER_WINDOW` periods apart): Σ (k − 1) / Σ (last − first lift-off) over episodes of
    /// k ≥ 2 lift-offs; None without such an episode.
    pub chatter_rate: Option<f64>,
    /// Whether the tip is on the glass at t_reached (None if the run failed).
    pub ends_in_contact: Option<bool>,
    /// Impacts without collision: impulses of a sliding tip that rigid glass cannot hold, by the
    /// lip's stiff limit (MODEL.md, "What the stiff limit decides").
    pub without_collision: u64,
    /// The decisions of rigid glass (a landing's outcome, a lift-off) at which both contact and
    /// flight were consistent.
    pub indeterminate: u64,
    /// The decisions of rigid glass at which neither contact nor flight was consistent.
    pub inconsistent: u64,
}

impl Summary {
    /// A summary before anything happened: status `NoJump`, counters at zero, extremes empty.
    pub fn new(t_end: f64) -> Summary {
        Summary {
            status: Status::NoJump,
            t_end,
            t_reached: 0.0,
            t_jump: None,
            y_jump: None,
            dir_jump: None,
            theta_jump_deg: None,
            phi_jump_deg: None,
            theta0_jump_deg: None,
            n_initial: f64::NAN,
            n_min: f64::NAN,
            n_max: f64::NAN,
            jump_margin: None,
            max_abs_theta_deg: 0.0,
            max_abs_phi_deg: 0.0,
            slip_to_stick: 0,
            stick_to_slip: 0,
            slip_reversals: 0,
            contact_on: 0,
            contact_off: 0,
            stick_fraction: 0.0,
            max_stick_drift: 0.0,
            max_penetration: None,
            max_event_residual: 0.0,
            steps_accepted: 0,
            steps_rejected: 0,
            rhs_evals: 0,
            dual_evals: 0,
            error: None,
            error_kind: None,
            flight: None,
        }
    }

    /// The summary of a run that failed before it could start, with its reason.
    pub fn failed(t_end: f64, kind: ErrorKind, error: String) -> Summary {
        Summary { status: Status::Failed, error: Some(error), error_kind: Some(kind), ..Summary::new(t_end) }
    }

    /// Whether N reached 0 within the span.
    pub fn jumped(&self) -> bool {
        self.status == Status::Jumped
    }
}
