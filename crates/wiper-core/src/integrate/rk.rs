//! One explicit embedded Runge-Kutta method with dense output, generic over its tableau
//! ([`Tableau`]): the step, its local error estimate, and the interpolant over the step.
//!
//! A step from (t, y) of size h computes the stages k_i = f(t + c_i h, y + h Σ_j a_ij k_j)
//! (i < `stages`), the solution y1 = y + h Σ b_i k_i, f1 = f(t + h, y1) (the last stage of a
//! first-same-as-last method), and the error estimate h Σ e_i k_i (e = b − b̂, the difference of
//! the embedded pair). The stage array continues with f1 and with the method's extra stages for
//! its interpolant (computed only when the interpolant is first used), and the interpolant is
//! y(t + θh) = y + h Σ w_i(θ) k_i over that whole array. A tableau may instead carry the
//! coefficients of a Rosenbrock method ([`Rosenbrock`], RODAS4 in `rodas4`): its step solves
//! linear systems with the Jacobian, and its stages fill the same array.

use crate::numeric::linalg::Lu;

// States and stages are `[f64; N]` arrays, not nalgebra vectors: the stage sums of a step take
// 5.4 ns on arrays against 6.4 ns on `SVector<f64, 4>` (`benches/linalg.rs`), and the arrays
// keep the summation order, and so the results, fixed.

/// The most stages (with the interpolant's extra ones) of any tableau here.
pub const MAX_STAGES: usize = 16;

/// The right-hand side f(t, x) a step evaluates, and, for a stiff (Rosenbrock) method, its
/// Jacobian. Every closure `FnMut(t, x) -> Result<ẋ, E>` is one, with the Jacobian by forward
/// differences; a regime of the model gives the exact one (dual numbers).
pub trait Rhs<const N: usize, E> {
    /// f(t, x).
    fn eval(&mut self, t: f64, x: &[f64; N]) -> Result<[f64; N], E>;
    /// ∂f/∂x and ∂f/∂t at (t, x), where f(t, x) = `fx`.
    fn jacobian(&mut self, t: f64, x: &[f64; N], fx: &[f64; N]) -> Result<Jacobian<N>, E> {
        forward_differences(self, t, x, fx)
    }
}

impl<const N: usize, E, F: FnMut(f64, &[f64; N]) -> Result<[f64; N], E>> Rhs<N, E> for F {
    fn eval(&mut self, t: f64, x: &[f64; N]) -> Result<[f64; N], E> {
        self(t, x)
    }
}

/// The Jacobian of a right-hand side: `dx[i][j]` = ∂f_i/∂x_j, `dt[i]` = ∂f_i/∂t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian<const N: usize> {
    pub dx: [[f64; N]; N],
    pub dt: [f64; N],
}

/// The Jacobian of `f` at (t, x) by forward differences (steps of √ε times the coordinate, at
/// least √ε · 1e-6), with f(t, x) = `fx`.
pub fn forward_differences<const N: usize, E, R: Rhs<N, E> + ?Sized>(
    f: &mut R,
    t: f64,
    x: &[f64; N],
    fx: &[f64; N],
) -> Result<Jacobian<N>, E> {
    let sq = f64::EPSILON.sqrt();
    let mut dx = [[0.0; N]; N];
    for j in 0..N {
        let h = sq * x[j].abs().max(1e-6);
        let mut xh = *x;
        xh[j] += h;
        let fh = f.eval(t, &xh)?;
        for i in 0..N {
            dx[i][j] = (fh[i] - fx[i]) / h;
        }
    }
    let ht = sq * t.abs().max(1e-6);
    let ft = f.eval(t + ht, x)?;
    Ok(Jacobian { dx, dt: std::array::from_fn(|i| (ft[i] - fx[i]) / ht) })
}

/// The tableau of an explicit embedded pair with its dense output: `S` entries in the stage
/// array (main stages, then f1, then extra stages).
#[derive(Clone, Copy, Debug)]
pub struct Tableau<const S: usize> {
    pub name: &'static str,
    /// Order of the solution and of the embedded error estimate.
    pub order: u32,
    pub error_order: u32,
    /// Main stages (for a first-same-as-last method, the last one is f1).
    pub stages: usize,
    /// Nodes c_i and coupling a_ij over the whole stage array (the row of f1 is unused).
    pub c: [f64; S],
    pub a: [[f64; S]; S],
    /// Weights b_i and error weights e_i = b_i − b̂_i over the whole stage array.
    pub b: [f64; S],
    pub e: [f64; S],
    /// A second, lower-order error estimate for a combined norm (DOP853's 3rd-order one).
    pub e3: Option<[f64; S]>,
    /// The last main stage is evaluated at y1 itself (first same as last).
    pub fsal: bool,
    /// Weights w_i(θ) of the interpolant, θ ∈ [0, 1], over the whole stage array.
    pub dense: fn(f64) -> [f64; S],
    /// Order of the interpolant.
    pub dense_order: u32,
    /// A stiff method's coefficients: the step is then a Rosenbrock step (`rodas4`), not an
    /// explicit one, and the stage array holds f(t0, y0) and the stages' increments over h.
    pub rosenbrock: Option<&'static Rosenbrock>,
}

impl<const S: usize> Tableau<S> {
    /// The index of f1 in the stage array.
    pub fn f1_index(&self) -> usize {
        if self.fsal { self.stages - 1 } else { self.stages }
    }
    /// Whether the interpolant needs stages beyond the main ones and f1.
    pub fn has_extra_stages(&self) -> bool {
        self.f1_index() + 1 < S
    }
}

/// One attempted step: where it starts, the new state, the stages and the error estimate.
#[derive(Clone, Copy, Debug)]
pub struct Step<const N: usize, const S: usize> {
    pub t0: f64,
    pub h: f64,
    pub y0: [f64; N],
    pub y1: [f64; N],
    /// f at (t0 + h, y1).
    pub f1: [f64; N],
    pub err: [f64; N],
    /// The second error estimate, where the method has one.
    pub err3: Option<[f64; N]>,
    pub(super) k: [[f64; N]; S],
    pub(super) method: &'static Tableau<S>,
    /// Whether the extra stages of the interpolant are computed.
    pub(super) extra_done: bool,
}

impl<const N: usize, const S: usize> Step<N, S> {
    /// The end of the step.
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// Whether the interpolant can be used: the method has no extra stages, or they are computed.
    pub fn dense_ready(&self) -> bool {
        self.extra_done
    }

    /// Computes the extra stages of the interpolant, if the method has any and they are not
    /// computed yet. `f` is the right-hand side of the step.
    pub fn prepare_dense<E>(&mut self, f: &mut impl Rhs<N, E>) -> Result<(), E> {
        if self.extra_done {
            return Ok(());
        }
        let m = self.method;
        for s in m.f1_index() + 1..S {
            let ys: [f64; N] =
                std::array::from_fn(|i| self.y0[i] + self.h * (0..s).map(|j| m.a[s][j] * self.k[j][i]).sum::<f64>());
            self.k[s] = f.eval(self.t0 + m.c[s] * self.h, &ys)?;
        }
        self.extra_done = true;
        Ok(())
    }

    /// The interpolant at `t` in [t0, t0 + h]; exact at both ends. The extra stages must be
    /// computed ([`Step::prepare_dense`]) for a method that has them.
    pub fn dense(&self, t: f64) -> [f64; N] {
        assert!(self.extra_done, "the interpolant of {} needs its extra stages", self.method.name);
        let theta = (t - self.t0) / self.h;
        if theta == 1.0 {
            return self.y1;
        }
        let w = (self.method.dense)(theta);
        std::array::from_fn(|i| self.y0[i] + self.h * (0..S).map(|j| w[j] * self.k[j][i]).sum::<f64>())
    }

    /// h ρ, with ρ the estimate of the Jacobian's spectral radius along the step from its last
    /// two stages at the step's end (Hairer's stiffness detection in `dopri5.f`: ρ = ‖f(y1) −
    /// f(y_s)‖ / ‖y1 − y_s‖ for the stage s with c_s = 1); NaN for a tableau without such a stage.
    pub fn stiffness(&self) -> f64 {
        let m = self.method;
        if m.rosenbrock.is_some() {
            return f64::NAN;
        }
        let f1 = m.f1_index();
        let Some(s) = (0..f1).rev().find(|&i| m.c[i] == 1.0) else { return f64::NAN };
        let ys: [f64; N] =
            std::array::from_fn(|i| self.y0[i] + self.h * (0..s).map(|j| m.a[s][j] * self.k[j][i]).sum::<f64>());
        let num: f64 = (0..N).map(|i| (self.k[f1][i] - self.k[s][i]).powi(2)).sum();
        let den: f64 = (0..N).map(|i| (self.y1[i] - ys[i]).powi(2)).sum();
        self.h * (num / den).sqrt()
    }

    /// The cubic Hermite interpolant of the state from both ends and their derivatives (third
    /// order; free for every method).
    pub fn hermite(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let (h00, h10, h01, h11) = (
            2.0 * s * s * s - 3.0 * s * s + 1.0,
            s * s * s - 2.0 * s * s + s,
            3.0 * s * s - 2.0 * s * s * s,
            s * s * s - s * s,
        );
        let f0 = self.k[0];
        std::array::from_fn(|i| h00 * self.y0[i] + h10 * self.h * f0[i] + h01 * self.y1[i] + h11 * self.h * self.f1[i])
    }
}

impl<const S: usize> Tableau<S> {
    /// Takes one step of size `h` from `(t, y)` with `k1 = f(t, y)`. `f` may fail (a singular
    /// system); the error is passed on.
    pub fn step<const N: usize, E>(
        &'static self,
        f: &mut impl Rhs<N, E>,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
    ) -> Result<Step<N, S>, E> {
        let mut st = Step::empty(self);
        self.step_into(f, t, y, k1, h, &mut st)?;
        Ok(st)
    }

    /// [`Tableau::step`] into `out` (no copy of the stages; on an error `out` holds a partial
    /// step). The extra stages of the interpolant are left to [`Step::prepare_dense`].
    pub fn step_into<const N: usize, E>(
        &'static self,
        f: &mut impl Rhs<N, E>,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        out: &mut Step<N, S>,
    ) -> Result<(), E> {
        if let Some(ros) = self.rosenbrock {
            return ros.step_into(self, f, t, y, k1, h, out);
        }
        let k = &mut out.k;
        k[0] = *k1;
        let last = if self.fsal { self.stages - 1 } else { self.stages };
        for s in 1..last {
            let ys: [f64; N] = std::array::from_fn(|i| y[i] + h * (0..s).map(|j| self.a[s][j] * k[j][i]).sum::<f64>());
            k[s] = f.eval(t + self.c[s] * h, &ys)?;
        }
        let y1: [f64; N] = std::array::from_fn(|i| y[i] + h * (0..last).map(|j| self.b[j] * k[j][i]).sum::<f64>());
        let f1 = f.eval(t + h, &y1)?;
        k[self.f1_index()] = f1;
        out.err = std::array::from_fn(|i| h * (0..=self.f1_index()).map(|j| self.e[j] * k[j][i]).sum::<f64>());
        out.err3 =
            self.e3.map(|e3| std::array::from_fn(|i| h * (0..=self.f1_index()).map(|j| e3[j] * k[j][i]).sum::<f64>()));
        (out.t0, out.h, out.y0, out.y1, out.f1) = (t, h, *y, y1, f1);
        out.method = self;
        out.extra_done = !self.has_extra_stages();
        Ok(())
    }
}

impl<const N: usize, const S: usize> Step<N, S> {
    /// A step of `method` with nothing computed yet.
    pub fn empty(method: &'static Tableau<S>) -> Self {
        Step {
            t0: 0.0,
            h: 0.0,
            y0: [0.0; N],
            y1: [0.0; N],
            f1: [0.0; N],
            err: [0.0; N],
            err3: None,
            k: [[0.0; N]; S],
            method,
            extra_done: false,
        }
    }
}

/// The coefficients of a six-stage Rosenbrock method in Hairer's form.
#[derive(Debug)]
pub struct Rosenbrock {
    /// γ, the diagonal of the method.
    pub gamma: f64,
    /// Nodes α_i of the stages.
    pub alpha: [f64; 6],
    /// γ_i, the coefficients of h ∂f/∂t in stage i.
    pub gamma_t: [f64; 6],
    /// a_ij: stage i's argument y + Σ_j a_ij k_j (the sixth row is the embedded solution's).
    pub a: [[f64; 6]; 6],
    /// c_ij: stage i's terms (c_ij/h) k_j.
    pub c: [[f64; 6]; 6],
    /// The interpolant's d2_j and d3_j.
    pub d2: [f64; 6],
    pub d3: [f64; 6],
}

impl Rosenbrock {
    /// One step of the method from (t, y) of size h with f0 = f(t, y) = `k1`, into `out` (see the
    /// module docs); the stage array (S) is [`RODAS4`]'s, f0 and six stages. A singular
    /// iteration matrix gives a step with a NaN error estimate, which the step-size control
    /// rejects.
    #[allow(clippy::too_many_arguments)]
    pub fn step_into<const N: usize, const S: usize, E>(
        &'static self,
        tableau: &'static Tableau<S>,
        f: &mut impl Rhs<N, E>,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        out: &mut Step<N, S>,
    ) -> Result<(), E> {
        (out.t0, out.h, out.y0, out.method, out.extra_done, out.err3) = (t, h, *y, tableau, true, None);
        out.k[0] = *k1;
        let jac = f.jacobian(t, y, k1)?;
        let fac = 1.0 / (h * self.gamma);
        let e: [[f64; N]; N] =
            std::array::from_fn(|i| std::array::from_fn(|j| (i == j) as u8 as f64 * fac - jac.dx[i][j]));
        let Some(lu) = Lu::factor(e) else {
            (out.y1, out.f1, out.err) = (*y, *k1, [f64::NAN; N]);
            return Ok(());
        };
        let mut k = [[0.0; N]; 6];
        let mut u = *y;
        for i in 0..6 {
            u = std::array::from_fn(|n| y[n] + (0..i).map(|j| self.a[i][j] * k[j][n]).sum::<f64>());
            let fu = if i == 0 { *k1 } else { f.eval(t + self.alpha[i] * h, &u)? };
            let rhs: [f64; N] = std::array::from_fn(|n| {
                fu[n] + h * self.gamma_t[i] * jac.dt[n] + (0..i).map(|j| self.c[i][j] / h * k[j][n]).sum::<f64>()
            });
            k[i] = lu.solve(&rhs);
        }
        out.y1 = std::array::from_fn(|n| u[n] + k[5][n]);
        out.err = k[5];
        for (i, ki) in k.iter().enumerate() {
            out.k[i + 1] = ki.map(|v| v / h);
        }
        out.f1 = f.eval(t + h, &out.y1)?;
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Σ_j a_ij = c_i, Σ b = 1, Σ e = 0, the interpolant's ends, and the order conditions of
    /// the bushy trees up to `order` (Σ b c^(q−1) = 1/q).
    pub fn check_tableau<const S: usize>(m: &Tableau<S>) {
        for i in 0..S {
            if i == m.f1_index() && !m.fsal {
                continue;
            }
            let row: f64 = m.a[i].iter().sum();
            assert!((row - m.c[i]).abs() < 1e-13, "{}: row {i}: {row} vs {}", m.name, m.c[i]);
        }
        assert!((m.b.iter().sum::<f64>() - 1.0).abs() < 1e-13, "{}: Σb", m.name);
        assert!(m.e.iter().sum::<f64>().abs() < 1e-13, "{}: Σe", m.name);
        for q in 1..=m.order as i32 {
            let s: f64 = (0..S).map(|i| m.b[i] * m.c[i].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-13, "{}: q = {q}", m.name);
        }
        let (w0, w1) = ((m.dense)(0.0), (m.dense)(1.0));
        for i in 0..S {
            assert!(w0[i].abs() < 1e-13 && (w1[i] - m.b[i]).abs() < 1e-12, "{}: dense ends, stage {i}", m.name);
        }
    }

    /// y'' = −y (harmonic oscillator), exact solution (cos t, −sin t).
    fn osc(_t: f64, y: &[f64; 4]) -> Result<[f64; 4], ()> {
        Ok([y[1], -y[0], y[3], -y[2]])
    }

    fn integrate_fixed<const S: usize>(m: &'static Tableau<S>, n: usize) -> (f64, f64) {
        let (mut t, mut y) = (0.0, [1.0, 0.0, 0.0, 1.0]);
        let h = 2.0 / n as f64;
        let mut mid_err: f64 = 0.0;
        for _ in 0..n {
            let k1 = osc(t, &y).unwrap();
            let mut s = m.step(&mut osc, t, &y, &k1, h).unwrap();
            s.prepare_dense(&mut osc).unwrap();
            let tm = t + 0.37 * h;
            mid_err = mid_err.max((s.dense(tm)[0] - tm.cos()).abs());
            t += h;
            y = s.y1;
        }
        ((y[0] - t.cos()).abs().max((y[1] + t.sin()).abs()), mid_err)
    }

    /// The measured global orders of the step and of the interpolant, from `n` and 2n steps.
    pub fn measured_orders<const S: usize>(m: &'static Tableau<S>, n: usize) -> (f64, f64) {
        let (e1, d1) = integrate_fixed(m, n);
        let (e2, d2) = integrate_fixed(m, 2 * n);
        ((e1 / e2).log2(), (d1 / d2).log2())
    }
}
