//! The model seen by the hybrid loop: the right-hand side in a discrete state, and every guard
//! with its exact time derivative (forward-mode dual numbers along (1, ẋ)), counting the
//! evaluations: on the glass ([`Flow`]) and in flight ([`FlightFlow`]). The guards' formulas
//! themselves are in [`crate::events`].

use std::cell::Cell;

use crate::error::SolveError;
use crate::events::functions::Inputs;
use crate::events::guard::{GUARDS, Guard};
use crate::events::regime::Regime;
use crate::integrate::rk::Jacobian;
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

    /// Sets the counts back to `counts` (what only bookkeeping evaluated is not the solve's effort).
    pub fn restore(&self, counts: (u64, u64)) {
        self.rhs.set(counts.0);
        self.dual.set(counts.1);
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
            lift: None,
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
            &Inputs { theta: x[0], theta0: self.model.attack_angle(t), v3d, forces, gap: 0.0, lift: None },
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
        let inputs = Inputs {
            theta: x[0],
            theta0: model.attack_angle(t),
            v3d: e.v3d,
            forces: Some((e.n, e.f)),
            gap: 0.0,
            lift: None,
        };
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
    fn jacobian(&self, mode: Mode, t: f64, x: &State, _: &State) -> Result<Jacobian<4>, SolveError> {
        exact_jacobian(&self.dual, t, x, |t, x| self.model.eval(mode, t, x).map(|e| e.xdot))
    }
}

/// ∂f/∂x and ∂f/∂t at (t, x) by dual numbers, one evaluation of `f` a column and one for t,
/// counted in `dual`.
fn exact_jacobian<const N: usize>(
    dual: &Cell<u64>,
    t: f64,
    x: &[f64; N],
    f: impl Fn(Dual, &[Dual; N]) -> Result<[Dual; N], SolveError>,
) -> Result<Jacobian<N>, SolveError> {
    dual.set(dual.get() + N as u64 + 1);
    let mut dx = [[0.0; N]; N];
    for j in 0..N {
        let xd: [Dual; N] = std::array::from_fn(|i| Dual::new(x[i], if i == j { 1.0 } else { 0.0 }));
        for (row, c) in dx.iter_mut().zip(f(Dual::c(t), &xd)?) {
            row[j] = c.d;
        }
    }
    let dt = f(Dual::new(t, 1.0), &x.map(Dual::c))?.map(|v| v.d);
    Ok(Jacobian { dx, dt })
}

/// The flight equations with the contact flow's evaluation counters: free flight, and in a run
/// with a compliant lip the whole run, the tip in contact with the lip or off it. Every guard in
/// free flight (the landing, the shoulder's) is kinematic: a function of the state and time,
/// with its rate from the state's; on the lip the forces' guards need the solve.
pub struct FlightFlow<'a> {
    pub flow: &'a Flow<'a>,
    /// Where the tip last left a compliant lip while it was still pressed into it: (when, how
    /// deep, the lip's relaxation then), so that the lip's surface relaxes from there
    /// (`Lip::surface`) and the landing is where the tip reaches that surface again. None on
    /// rigid glass, or once it has landed.
    pub left: Cell<Option<(f64, f64, f64)>>,
}

impl<'a> FlightFlow<'a> {
    /// The flight equations of `flow`'s model.
    pub fn new(flow: &'a Flow<'a>) -> FlightFlow<'a> {
        FlightFlow { flow, left: Cell::new(None) }
    }

    /// Whether `mode` is the tip in contact with a compliant lip.
    pub fn on_lip(&self, mode: Mode) -> bool {
        self.flow.model.lip.is_some() && !mode.tip.is_flight()
    }

    /// The right-hand side, gap and tip kinematics in flight, or on a compliant lip.
    pub fn eval(&self, mode: Mode, t: f64, z: &FlightState) -> Result<FlightEval<f64>, SolveError> {
        self.flow.rhs.set(self.flow.rhs.get() + 1);
        let model = self.flow.model;
        if model.lip.is_some() { model.lip_eval(mode, t, z) } else { model.flight_eval(mode, t, z) }
    }

    /// The gap to the surface the tip lands on: the glass, or a lip still relaxing after the tip
    /// left it pressed in.
    fn landing_gap<T: Real>(&self, t: T, gap: T) -> T {
        match (self.flow.model.lip, self.left.get()) {
            (Some(lip), Some((t_left, depth, relax))) => gap + lip.surface(depth, t - T::c(t_left), relax),
            _ => gap,
        }
    }

    /// The guards' inputs at (t, z) in free flight, as dual numbers along (1, ż) given the gap's
    /// rate.
    fn inputs(&self, t: f64, z: &FlightState, gap: (f64, f64)) -> Inputs<Dual> {
        Inputs {
            theta: Dual::new(z[0], z[1]),
            theta0: self.flow.model.attack_angle(Dual::new(t, 1.0)),
            v3d: Dual::c(0.0),
            forces: None,
            gap: self.landing_gap(Dual::new(t, 1.0), Dual::new(gap.0, gap.1)),
            lift: None,
        }
    }

    /// The guards' inputs on a compliant lip from an evaluation there (f64, or dual numbers).
    fn lip_inputs<T: Real>(&self, t: T, theta: T, e: &FlightEval<T>) -> Inputs<T> {
        let model = self.flow.model;
        Inputs {
            theta,
            theta0: model.attack_angle(t),
            v3d: e.v3d,
            forces: Some((e.n, e.f)),
            gap: e.gap,
            lift: Some(e.release),
        }
    }

    /// Every guard and its time derivative at a point whose evaluation is `ev` (on a lip, from
    /// a dual evaluation along (1, ż)).
    pub fn observe_with(
        &self,
        mode: Mode,
        t: f64,
        z: &FlightState,
        ev: FlightEval<f64>,
    ) -> Result<FlightObs, SolveError> {
        let model = self.flow.model;
        let (mut g, mut gd) = ([0.0; GUARDS], [0.0; GUARDS]);
        let mut fill = |inputs: &Inputs<Dual>| {
            for guard in Guard::ALL {
                let v = guard.value(model, mode, inputs);
                (g[guard.index()], gd[guard.index()]) = (v.v, v.d);
            }
        };
        if self.on_lip(mode) {
            self.flow.dual.set(self.flow.dual.get() + 1);
            let zd: [Dual; 6] = std::array::from_fn(|i| Dual::new(z[i], ev.zdot[i]));
            let td = Dual::new(t, 1.0);
            let e = model.lip_eval(mode, td, &zd)?;
            fill(&self.lip_inputs(td, zd[0], &e));
            let ev = FlightEval { n: e.n.v, f: e.f.v, n_dot: e.n.d, release: e.release.v, w_nn: e.w_nn.v, ..ev };
            return Ok(Obs { ev, g, gd });
        }
        fill(&self.inputs(t, z, (ev.gap, ev.gap_dot)));
        Ok(Obs { ev, g, gd })
    }

    /// [`FlightFlow::observe_with`], evaluating the flight equations first.
    pub fn observe(&self, mode: Mode, t: f64, z: &FlightState) -> Result<FlightObs, SolveError> {
        self.observe_with(mode, t, z, self.eval(mode, t, z)?)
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
        if self.on_lip(mode) {
            let inputs = self.lip_inputs(t, z[0], &e);
            for g in guards {
                out[g.index()] = g.value(self.flow.model, mode, &inputs);
            }
        } else {
            let inputs = self.inputs(t, z, (e.gap, e.gap_dot));
            for g in guards {
                out[g.index()] = g.value(self.flow.model, mode, &inputs).v;
            }
        }
        Ok(e.zdot)
    }
    fn rhs(&self, mode: Mode, t: f64, z: &FlightState) -> Result<FlightState, SolveError> {
        self.eval(mode, t, z).map(|e| e.zdot)
    }
    fn guard(&self, guard: Guard, mode: Mode, t: f64, z: &FlightState) -> Result<f64, SolveError> {
        let model = self.flow.model;
        if self.on_lip(mode) {
            return Ok(guard.value(model, mode, &self.lip_inputs(t, z[0], &self.eval(mode, t, z)?)));
        }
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
    fn resolution(&self, guard: Guard) -> f64 {
        // The penetration is a difference of coordinates of the head's size (l0): its round-off
        // is a few ulps of l0, and the force's is k times that.
        match self.flow.model.lip {
            Some(lip) if guard.needs_forces() => 4.0 * f64::EPSILON * self.flow.model.p.l0 * lip.k,
            _ => 0.0,
        }
    }
    fn jacobian(&self, mode: Mode, t: f64, z: &FlightState, _: &FlightState) -> Result<Jacobian<6>, SolveError> {
        let model = self.flow.model;
        exact_jacobian(&self.flow.dual, t, z, |t, z| {
            if model.lip.is_some() { model.lip_eval(mode, t, z) } else { model.flight_eval(mode, t, z) }.map(|e| e.zdot)
        })
    }
}
