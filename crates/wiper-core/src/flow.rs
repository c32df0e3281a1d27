//! The model seen by the hybrid loop: the right-hand side in a discrete state, and every guard
//! with its exact time derivative (forward-mode dual numbers along (1, ẋ)), counting the
//! evaluations. The guards' formulas themselves are in [`crate::events`].

use std::cell::Cell;

use crate::error::SolveError;
use crate::events::{GUARDS, Guard, Inputs};
use crate::integrate::State;
use crate::mode::Mode;
use crate::model::{Eval, Model};
use crate::real::Dual;

/// Values and time derivatives of every guard at one point, with the evaluation there.
#[derive(Clone, Copy, Debug, Default)]
pub struct Obs {
    pub ev: Eval<f64>,
    pub g: [f64; GUARDS],
    pub gd: [f64; GUARDS],
}

impl Obs {
    /// The value and time derivative of `guard`.
    pub fn of(&self, guard: Guard) -> (f64, f64) {
        (self.g[guard.index()], self.gd[guard.index()])
    }
}

/// The model with evaluation counters.
pub struct Flow<'a> {
    pub model: &'a Model,
    rhs: Cell<u64>,
    dual: Cell<u64>,
}

impl<'a> Flow<'a> {
    pub fn new(model: &'a Model) -> Flow<'a> {
        Flow { model, rhs: Cell::new(0), dual: Cell::new(0) }
    }

    /// Real and dual evaluations so far.
    pub fn counts(&self) -> (u64, u64) {
        (self.rhs.get(), self.dual.get())
    }

    /// The right-hand side, forces and tip kinematics in `mode`.
    pub fn eval(&self, mode: Mode, t: f64, x: &State) -> Result<Eval<f64>, SolveError> {
        self.rhs.set(self.rhs.get() + 1);
        self.model.eval(mode, t, x)
    }

    /// Every guard and its time derivative along the flow, given ẋ at the point.
    pub fn observe_with(&self, mode: Mode, t: f64, x: &State, xdot: &State) -> Result<Obs, SolveError> {
        self.dual.set(self.dual.get() + 1);
        let xd: [Dual; 4] = std::array::from_fn(|i| Dual::new(x[i], xdot[i]));
        let e = self.model.eval(mode, Dual::new(t, 1.0), &xd)?;
        let inputs = Inputs {
            theta: xd[0],
            theta0: self.model.attack_angle(Dual::new(t, 1.0)),
            v3d: e.v3d,
            forces: Some((e.n, e.f)),
        };
        let mut g = [0.0; GUARDS];
        let mut gd = [0.0; GUARDS];
        for guard in Guard::ALL {
            let v = guard.value(self.model, mode, &inputs);
            (g[guard.index()], gd[guard.index()]) = (v.v, v.d);
        }
        let re = |d: Dual| d.v;
        let ev = Eval { xdot: e.xdot.map(re), n: e.n.v, f: e.f.v, v3: e.v3.v, v3d: e.v3d.v, v3dd: e.v3dd.v };
        Ok(Obs { ev, g, gd })
    }

    /// [`Flow::observe_with`], evaluating ẋ first.
    pub fn observe(&self, mode: Mode, t: f64, x: &State) -> Result<Obs, SolveError> {
        let ev = self.eval(mode, t, x)?;
        self.observe_with(mode, t, x, &ev.xdot)
    }

    /// The values of every guard at one point (one solve).
    pub fn guards(&self, mode: Mode, t: f64, x: &State) -> Result<[f64; GUARDS], SolveError> {
        let e = self.eval(mode, t, x)?;
        let inputs = Inputs { theta: x[0], theta0: self.model.attack_angle(t), v3d: e.v3d, forces: Some((e.n, e.f)) };
        Ok(Guard::ALL.map(|g| g.value(self.model, mode, &inputs)))
    }

    /// The value of one guard; the kinematic guards (contact, tip velocity) skip the solve.
    pub fn guard(&self, guard: Guard, mode: Mode, t: f64, x: &State) -> Result<f64, SolveError> {
        let forces = if guard.needs_forces() {
            let e = self.eval(mode, t, x)?;
            Some((e.n, e.f))
        } else {
            None
        };
        let v3d = self.model.tip_velocity(t, x);
        Ok(guard.value(self.model, mode, &Inputs { theta: x[0], theta0: self.model.attack_angle(t), v3d, forces }))
    }
}

impl crate::regime::Regime<4> for Flow<'_> {
    fn rhs(&self, mode: Mode, t: f64, x: &State) -> Result<State, SolveError> {
        self.eval(mode, t, x).map(|e| e.xdot)
    }
    fn guard(&self, guard: Guard, mode: Mode, t: f64, x: &State) -> Result<f64, SolveError> {
        Flow::guard(self, guard, mode, t, x)
    }
    fn guard_rate(&self, guard: Guard, mode: Mode, t: f64, x: &State) -> Result<(State, f64, f64), SolveError> {
        let o = self.observe(mode, t, x)?;
        let (g, d) = o.of(guard);
        Ok((o.ev.xdot, g, d))
    }
    fn scale(&self, guard: Guard) -> f64 {
        guard.scale(self.model)
    }
}
