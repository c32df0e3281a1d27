//! The model seen by the hybrid loop: the right-hand side in a discrete state, and every guard
//! with its exact time derivative (forward-mode dual numbers along (1, ẋ)), counting the
//! evaluations: on the glass ([`Flow`]) and in flight ([`FlightFlow`]). The guards' formulas
//! themselves are in [`crate::events`].

use std::cell::Cell;

use crate::error::SolveError;
use crate::events::functions::Inputs;
use crate::events::guard::{GUARDS, Guard};
use crate::events::regime::Regime;
use crate::model::blade::Model;
use crate::model::flight::{FlightEval, FlightState};
use crate::model::glass::Eval;
use crate::model::glass::State;
use crate::model::mode::Mode;
use crate::numeric::real::{Dual, Real};

/// Values and time derivatives of every guard at one point, with the evaluation there (on the
/// glass by default; [`FlightObs`] in flight).
#[derive(Clone, Copy, Debug, Default)]
pub struct Obs<E = Eval<f64>> {
    pub ev: E,
    pub g: [f64; GUARDS],
    pub gd: [f64; GUARDS],
}

/// The guards at a point of a flight.
pub type FlightObs = Obs<FlightEval<f64>>;

impl<E> Obs<E> {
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
            gap: Dual::c(0.0),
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

    /// The value of one guard; the kinematic guards (contact, tip velocity) skip the solve.
    pub fn guard(&self, guard: Guard, mode: Mode, t: f64, x: &State) -> Result<f64, SolveError> {
        let forces = if guard.needs_forces() {
            let e = self.eval(mode, t, x)?;
            Some((e.n, e.f))
        } else {
            None
        };
        let v3d = self.model.tip_velocity(t, x);
        Ok(guard.value(
            self.model,
            mode,
            &Inputs { theta: x[0], theta0: self.model.attack_angle(t), v3d, forces, gap: 0.0 },
        ))
    }
}

impl Regime<4> for Flow<'_> {
    #[inline(always)]
    fn rhs_sampled(
        &self,
        mode: Mode,
        t: f64,
        x: &State,
        guards: &[Guard],
        out: &mut [f64; GUARDS],
    ) -> Result<State, SolveError> {
        let model = self.model;
        let e = self.eval(mode, t, x)?;
        let inputs =
            Inputs { theta: x[0], theta0: model.attack_angle(t), v3d: e.v3d, forces: Some((e.n, e.f)), gap: 0.0 };
        for g in guards {
            out[g.index()] = g.value(model, mode, &inputs);
        }
        Ok(e.xdot)
    }
    #[inline(always)]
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

/// The flight equations with the contact flow's evaluation counters. Every guard in flight (the
/// landing, the shoulder's) is kinematic: a function of the state and time, with its rate from
/// the state's.
pub struct FlightFlow<'a> {
    pub flow: &'a Flow<'a>,
}

impl FlightFlow<'_> {
    /// The right-hand side, gap and tip kinematics in flight.
    pub fn eval(&self, mode: Mode, t: f64, z: &FlightState) -> Result<FlightEval<f64>, SolveError> {
        self.flow.rhs.set(self.flow.rhs.get() + 1);
        self.flow.model.flight_eval(mode, t, z)
    }

    /// The guards' inputs at (t, z), as dual numbers along (1, ż) given the gap's rate.
    fn inputs(&self, t: f64, z: &FlightState, gap: (f64, f64)) -> Inputs<Dual> {
        Inputs {
            theta: Dual::new(z[0], z[1]),
            theta0: self.flow.model.attack_angle(Dual::new(t, 1.0)),
            v3d: Dual::c(0.0),
            forces: None,
            gap: Dual::new(gap.0, gap.1),
        }
    }

    /// Every guard and its time derivative at a point whose evaluation is `ev`.
    pub fn observe_with(&self, mode: Mode, t: f64, z: &FlightState, ev: FlightEval<f64>) -> FlightObs {
        let inputs = self.inputs(t, z, (ev.gap, ev.gap_dot));
        let (mut g, mut gd) = ([0.0; GUARDS], [0.0; GUARDS]);
        for guard in Guard::ALL {
            let v = guard.value(self.flow.model, mode, &inputs);
            (g[guard.index()], gd[guard.index()]) = (v.v, v.d);
        }
        Obs { ev, g, gd }
    }

    /// [`FlightFlow::observe_with`], evaluating the flight equations first.
    pub fn observe(&self, mode: Mode, t: f64, z: &FlightState) -> Result<FlightObs, SolveError> {
        Ok(self.observe_with(mode, t, z, self.eval(mode, t, z)?))
    }
}

impl Regime<6> for FlightFlow<'_> {
    fn rhs_sampled(
        &self,
        mode: Mode,
        t: f64,
        z: &FlightState,
        guards: &[Guard],
        out: &mut [f64; GUARDS],
    ) -> Result<FlightState, SolveError> {
        let e = self.eval(mode, t, z)?;
        let inputs = self.inputs(t, z, (e.gap, e.gap_dot));
        for g in guards {
            out[g.index()] = g.value(self.flow.model, mode, &inputs).v;
        }
        Ok(e.zdot)
    }
    fn rhs(&self, mode: Mode, t: f64, z: &FlightState) -> Result<FlightState, SolveError> {
        self.eval(mode, t, z).map(|e| e.zdot)
    }
    fn guard(&self, guard: Guard, mode: Mode, t: f64, z: &FlightState) -> Result<f64, SolveError> {
        let model = self.flow.model;
        let rw = model.flight_rows(mode.contact, model.holder(t), z);
        Ok(guard.value(model, mode, &self.inputs(t, z, (rw.gap, rw.gap_dot))).v)
    }
    fn guard_rate(
        &self,
        guard: Guard,
        mode: Mode,
        t: f64,
        z: &FlightState,
    ) -> Result<(FlightState, f64, f64), SolveError> {
        let o = self.observe(mode, t, z)?;
        let (g, d) = o.of(guard);
        Ok((o.ev.zdot, g, d))
    }
    fn scale(&self, guard: Guard) -> f64 {
        guard.scale(self.flow.model)
    }
}
