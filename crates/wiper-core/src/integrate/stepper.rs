//! The adaptive step loop of one Runge-Kutta pair (as SciPy's `_ivp` keeps it inside the
//! solver): [`Stepper::trial`] proposes steps until one passes the error test and returns only
//! that one; the hybrid loop then accepts it to its end ([`Stepper::accept`]), up to an event
//! inside it ([`Stepper::accept_to`]), or retries it shorter where event detection or location
//! needs a shorter step ([`Stepper::retry_shorter`]).

use super::controller::{Controller, step_error_norm};
use super::rk::{Jacobian, Rhs, Step, Tableau};
use crate::error::SolveError;
use crate::model::mode::Mode;

/// A step that fails in a stage (a singular or non-finite system) is retried this much smaller.
const SHRINK_ON_FAILURE: f64 = 0.25;
/// The smallest step, in ulps of max(|t|, T).
const MIN_STEP_ULPS: f64 = 16.0;

/// The stage evaluations of trial steps, and whatever they sample on the way.
pub trait Stages<const N: usize> {
    /// A trial step from `t0` of size `h` begins (samples of an earlier trial are stale).
    fn begin(&mut self, t0: f64, h: f64);
    /// The right-hand side at a stage.
    fn eval(&mut self, t: f64, x: &[f64; N]) -> Result<[f64; N], SolveError>;
    /// The Jacobian at the step's start (t, x), f(t, x) = `fx` (a stiff method's); no sample.
    fn jacobian(&mut self, t: f64, x: &[f64; N], fx: &[f64; N]) -> Result<Jacobian<N>, SolveError>;
}

/// The stages as the right-hand side of a step.
struct StagesRhs<'s, T>(&'s mut T);

impl<const N: usize, T: Stages<N>> Rhs<N, SolveError> for StagesRhs<'_, T> {
    fn eval(&mut self, t: f64, x: &[f64; N]) -> Result<[f64; N], SolveError> {
        self.0.eval(t, x)
    }
    fn jacobian(&mut self, t: f64, x: &[f64; N], fx: &[f64; N]) -> Result<Jacobian<N>, SolveError> {
        self.0.jacobian(t, x, fx)
    }
}

/// Tolerances and limits of a [`Stepper`].
#[derive(Clone, Copy, Debug)]
pub struct Limits<const N: usize> {
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: [f64; N],
    pub h_max: f64,
    /// Accepted plus rejected steps at most.
    pub max_steps: u64,
    /// The model's time scale T (s): the floor of the step is a few ulps of max(|t|, T).
    pub time_scale: f64,
    /// A stage that fails ends the trial with its error, instead of a shorter retry.
    pub fail_on_stage_error: bool,
}

/// The integrator's point, step size and controller.
pub struct Stepper<const N: usize, const S: usize> {
    pub method: &'static Tableau<S>,
    ctrl: Controller,
    pub limits: Limits<N>,
    pub t: f64,
    pub x: [f64; N],
    /// f at (t, x).
    pub k1: [f64; N],
    /// The size of the next trial step.
    pub h: f64,
    /// Accepted steps (a cell: counted while the trial is borrowed, see [`Stepper::count_accepted`]).
    accepted: std::cell::Cell<u64>,
    pub rejected: u64,
    /// The last trial step, and its error norm.
    trial: Step<N, S>,
    err: f64,
}

impl<const N: usize, const S: usize> Stepper<N, S> {
    /// A stepper at (t, x) with first trial step `h` (k1 is set by the caller before stepping).
    pub fn new(method: &'static Tableau<S>, limits: Limits<N>, t: f64, x: [f64; N], h: f64) -> Self {
        Stepper {
            method,
            ctrl: Controller::new(method.error_order),
            limits,
            t,
            x,
            k1: [0.0; N],
            h,
            accepted: std::cell::Cell::new(0),
            rejected: 0,
            trial: Step::empty(method),
            err: 0.0,
        }
    }

    /// A stepper for another state space that carries on from `other`: its time, step size,
    /// controller and step counts.
    pub fn carry_on<const M: usize>(other: &Stepper<M, S>, limits: Limits<N>, x: [f64; N]) -> Self {
        Stepper {
            method: other.method,
            ctrl: other.ctrl,
            limits,
            t: other.t,
            x,
            k1: [0.0; N],
            h: other.h,
            accepted: other.accepted.clone(),
            rejected: other.rejected,
            trial: Step::empty(other.method),
            err: 0.0,
        }
    }

    /// Proposes steps towards `t_end` until one passes the error test ([`Stepper::current`]);
    /// stages that fail (a singular or non-finite system) or an error above 1 reject a trial and
    /// shrink the next. Fails past `max_steps` attempts or below the smallest step (`mode` names
    /// the state).
    pub fn trial(&mut self, stages: &mut impl Stages<N>, t_end: f64, mode: Mode) -> Result<(), SolveError> {
        let lim = &self.limits;
        loop {
            if self.accepted.get() + self.rejected >= lim.max_steps {
                return Err(SolveError::TooManySteps { t: self.t, max: lim.max_steps });
            }
            let h = self.h.min(lim.h_max).min(t_end - self.t);
            if h.is_nan() || h <= MIN_STEP_ULPS * f64::EPSILON * self.t.abs().max(lim.time_scale) {
                return Err(SolveError::StepSizeTooSmall { t: self.t, h, mode });
            }
            stages.begin(self.t, h);
            match self.method.step_into(&mut StagesRhs(stages), self.t, &self.x, &self.k1, h, &mut self.trial) {
                Ok(()) => {}
                Err(SolveError::Singular { .. } | SolveError::NonFinite { .. }) if !lim.fail_on_stage_error => {
                    // A stage left the region where the system is solvable: a smaller step.
                    self.rejected += 1;
                    self.h = h * SHRINK_ON_FAILURE;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let err = step_error_norm(&self.trial, lim.rtol, &lim.atol);
            if err.is_nan() || err > 1.0 {
                self.rejected += 1;
                self.h = self.ctrl.reject(h, err);
                continue;
            }
            self.err = err;
            return Ok(());
        }
    }

    /// The trial step that passed the error test.
    pub fn current(&self) -> &Step<N, S> {
        &self.trial
    }

    /// Accepts the trial to its end; the controller sets the next step. (The step is counted
    /// apart, by [`Stepper::count_accepted`]: from when it passed detection.)
    pub fn accept(&mut self) {
        let st = &self.trial;
        (self.t, self.x, self.k1) = (st.t1(), st.y1, st.f1);
        self.h = self.ctrl.accept(st.h, self.err);
    }

    /// Accepts the trial up to an event at (t, x) inside it. The step size is kept across the
    /// event, and k1 is set once the new state is settled ([`Stepper::restart`]).
    pub fn accept_to(&mut self, t: f64, x: [f64; N]) {
        (self.t, self.x) = (t, x);
        self.h = self.trial.h;
    }

    /// Counts the trial as an accepted step.
    pub fn count_accepted(&self) {
        self.accepted.set(self.accepted.get() + 1);
    }

    /// Accepted steps so far.
    pub fn accepted(&self) -> u64 {
        self.accepted.get()
    }

    /// Rejects the trial, which passed the error test but is too long for the events in it: the
    /// next trial is `factor` times as long.
    pub fn retry_shorter(&mut self, factor: f64) {
        self.rejected += 1;
        self.h = self.trial.h * factor;
    }

    /// Restarts the integration at the current point with f = `k1` there (after an event).
    pub fn restart(&mut self, k1: [f64; N]) {
        self.k1 = k1;
    }
}
