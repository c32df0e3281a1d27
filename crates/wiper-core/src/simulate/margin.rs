//! The jump side of the jump margin (MODEL.md, "The jump margin"): from a located jump, the
//! blade held on the glass (or in a compliant lip) without friction until N has passed its first
//! minimum.

use crate::events::guard::Guard;
use crate::events::regime::Regime;
use crate::integrate::rk::Tableau;
use crate::integrate::stepper::{Limits, Stages, Stepper};
use crate::model::blade::Model;
use crate::model::flight::FlightState;
use crate::model::glass::State;
use crate::model::mode::{Contact, Mode, Tip};
use crate::model::params::Params;
use crate::numeric::hermite;
use crate::simulate::flow::{FlightFlow, Flow, Obs};

/// Steps (accepted and rejected) of the held flow before its margin is given up.
pub const HELD_STEPS: u64 = 20_000;

/// N and Ṅ (N, N/s) from the guards: the jump guard is −N.
pub fn normal(obs: &Obs) -> (f64, f64) {
    let (g, d) = obs.of(Guard::Jump);
    (-g, -d)
}

/// The held flow's stages: slip without friction; a stage that fails ends the held flow.
struct Held<'f, R> {
    regime: &'f R,
    mode: Mode,
}

impl<R: Regime<N>, const N: usize> Stages<N> for Held<'_, R> {
    fn begin(&mut self, _: f64, _: f64) {}
    fn eval(&mut self, t: f64, x: &[f64; N]) -> Result<[f64; N], crate::error::SolveError> {
        self.regime.rhs(self.mode, t, x)
    }
    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64; N],
        fx: &[f64; N],
    ) -> Result<crate::integrate::rk::Jacobian<N>, crate::error::SolveError> {
        self.regime.jacobian(self.mode, t, x, fx)
    }
}

/// The parameters of the held flow: friction off (it needs a compressive N; the slip flow with
/// f = −μ_d N and N < 0 blows up).
fn frictionless(p: &Params) -> Params {
    let mut p = p.clone();
    (p.mu_a, p.mu_e) = (0.0, 0.0);
    p
}

/// From the jump at (t, x) on shoulder branch `contact`, with next step `h`: the blade held on
/// the glass without friction until N has passed its first minimum (Ṅ ≥ 0 at a step end), or
/// `t_end`; the smallest N on the way (≤ 0, N), the in-step minima from the cubic of N and Ṅ.
/// None if that flow fails or does not get there in [`HELD_STEPS`] steps.
pub fn held_min<const S: usize>(
    p: &Params,
    contact: Contact,
    method: &'static Tableau<S>,
    limits: Limits<4>,
    (t, x, h): (f64, State, f64),
    t_end: f64,
) -> Option<f64> {
    let model = Model::new(&frictionless(p));
    let flow = Flow::new(&model);
    let mode = Mode { tip: Tip::Slip { dir: 1 }, contact };
    let at = |t: f64, x: &State, xdot: Option<&State>| {
        let obs = match xdot {
            Some(xdot) => flow.observe_with(mode, t, x, xdot),
            None => flow.observe(mode, t, x),
        };
        obs.ok().map(|o| (normal(&o), o.ev.xdot))
    };
    held(&flow, mode, method, limits, (t, x, h), t_end, at)
}

/// [`held_min`] on a compliant lip (MODEL.md, "A compliant lip"): from the lift-off at (t, z),
/// the tip held in the lip without friction and with the lip's law continued below zero (a
/// lip that could pull), until N has passed its first minimum; the smallest N on the way.
pub fn held_min_on_lip<const S: usize>(
    p: &Params,
    contact: Contact,
    method: &'static Tableau<S>,
    limits: Limits<6>,
    (t, z, h): (f64, FlightState, f64),
    t_end: f64,
) -> Option<f64> {
    let model = Model::new(&frictionless(p));
    let flow = Flow::new(&model);
    let lip = FlightFlow::new(&flow);
    let mode = Mode { tip: Tip::Slip { dir: 1 }, contact };
    let at = |t: f64, z: &FlightState, _: Option<&FlightState>| {
        lip.observe(mode, t, z).ok().map(|o| ((o.ev.n, o.ev.n_dot), o.ev.zdot))
    };
    held(&lip, mode, method, limits, (t, z, h), t_end, at)
}

/// The held flow of `regime` in `mode` from (t, x) with next step `h` until `t_end` or N's first
/// minimum; `at(t, x, ẋ if known)` gives N, Ṅ and ẋ there.
fn held<R: Regime<N>, const N: usize, const S: usize>(
    regime: &R,
    mode: Mode,
    method: &'static Tableau<S>,
    limits: Limits<N>,
    (t, x, h): (f64, [f64; N], f64),
    t_end: f64,
    at: impl Fn(f64, &[f64; N], Option<&[f64; N]>) -> Option<((f64, f64), [f64; N])>,
) -> Option<f64> {
    let (mut n, xdot) = at(t, &x, None)?;
    let mut lowest = n.0.min(0.0);
    let limits = Limits { max_steps: HELD_STEPS, fail_on_stage_error: true, ..limits };
    let mut stepper = Stepper::new(method, limits, t, x, h);
    stepper.restart(xdot);
    let mut stages = Held { regime, mode };
    loop {
        if stepper.t >= t_end {
            return Some(lowest);
        }
        stepper.trial(&mut stages, t_end, mode).ok()?;
        let st = stepper.current();
        let (n1, _) = at(st.t1(), &st.y1, Some(&st.f1))?;
        lowest = lowest.min(hermite::interior_min(st.h, n, n1)).min(n1.0);
        if n1.1 >= 0.0 {
            return Some(lowest);
        }
        n = n1;
        stepper.accept();
        stepper.count_accepted();
    }
}
