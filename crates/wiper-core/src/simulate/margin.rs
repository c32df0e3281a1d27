//! The jump side of the jump margin (MODEL.md, "The jump margin"): from a located jump, the
//! blade held on the glass without friction until N has passed its first minimum.

use crate::events::guard::Guard;
use crate::integrate::rk::Tableau;
use crate::integrate::stepper::{Limits, Stages, Stepper};
use crate::model::blade::Model;
use crate::model::glass::State;
use crate::model::mode::{Contact, Mode, Tip};
use crate::model::params::Params;
use crate::numeric::hermite;
use crate::simulate::flow::{Flow, Obs};

/// Steps (accepted and rejected) of the held flow before its margin is given up.
pub const HELD_STEPS: u64 = 20_000;

/// N and Ṅ (N, N/s) from the guards: the jump guard is −N.
pub fn normal(obs: &Obs) -> (f64, f64) {
    let (g, d) = obs.of(Guard::Jump);
    (-g, -d)
}

/// The held flow's stages: slip without friction; a stage that fails ends the held flow.
struct Held<'f> {
    flow: &'f Flow<'f>,
    mode: Mode,
}

impl Stages<4> for Held<'_> {
    fn begin(&mut self, _: f64, _: f64) {}
    fn eval(&mut self, t: f64, x: &State) -> Result<State, crate::error::SolveError> {
        self.flow.eval(self.mode, t, x).map(|e| e.xdot)
    }
}

/// From the jump at (t, x) on shoulder branch `contact`, with next step `h`: the blade held on
/// the glass without friction (friction needs a compressive N; the slip flow with f = −μ_d N
/// and N < 0 blows up) until N has passed its first minimum (Ṅ ≥ 0 at a step end), or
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
    let mut p = p.clone();
    (p.mu_a, p.mu_e) = (0.0, 0.0);
    let model = Model::new(&p);
    let flow = Flow::new(&model);
    let mode = Mode { tip: Tip::Slip { dir: 1 }, contact };
    let obs = flow.observe(mode, t, &x).ok()?;
    let mut n = normal(&obs);
    let mut lowest = n.0.min(0.0);
    let limits = Limits { max_steps: HELD_STEPS, fail_on_stage_error: true, ..limits };
    let mut stepper = Stepper::new(method, limits, t, x, h);
    stepper.restart(obs.ev.xdot);
    let mut stages = Held { flow: &flow, mode };
    loop {
        if stepper.t >= t_end {
            return Some(lowest);
        }
        stepper.trial(&mut stages, t_end, mode).ok()?;
        let st = stepper.current();
        let n1 = normal(&flow.observe_with(mode, st.t1(), &st.y1, &st.f1).ok()?);
        lowest = lowest.min(hermite::interior_min(st.h, n, n1)).min(n1.0);
        if n1.1 >= 0.0 {
            return Some(lowest);
        }
        n = n1;
        stepper.accept();
        stepper.count_accepted();
    }
}
