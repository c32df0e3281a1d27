//! Dormand-Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, II.5),
//! the method of MATLAB's ODE45 used by the paper, with Hairer's 4th-order dense output (`dopri5.f`).

/// Nodes c_i.
pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Coupling coefficients a_ij (row i, lower triangle).
pub const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// 5th-order weights b_i (equal to the last row of A: first same as last).
pub const B: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
/// 4th-order weights b̂_i.
pub const B_HAT: [f64; 7] =
    [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0];
/// Dense-output weights d_i of Hairer's `dopri5.f`.
pub const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The model's state `[θ, θ̇, φ, φ̇]`.
pub type State = [f64; 4];

/// One attempted step: the new state, its derivative (FSAL), the error estimate and the
/// coefficients of the dense output over the step.
#[derive(Clone, Copy, Debug)]
pub struct Step<const N: usize> {
    pub t0: f64,
    pub h: f64,
    pub y1: [f64; N],
    pub k7: [f64; N],
    pub err: [f64; N],
    rcont: [[f64; N]; 5],
}

impl<const N: usize> Step<N> {
    /// The dense output at `t` in [t0, t0 + h] (4th order, continuous at both ends).
    pub fn dense(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let r = &self.rcont;
        std::array::from_fn(|i| r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i]))))
    }
}

/// Takes one step of size `h` from `(t, y)` with `k1 = f(t, y)`. `f` may fail (singular system).
pub fn step<const N: usize, E>(
    f: &mut impl FnMut(f64, &[f64; N]) -> Result<[f64; N], E>,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
) -> Result<Step<N>, E> {
    let mut k = [[0.0; N]; 7];
    k[0] = *k1;
    for s in 1..7 {
        let ys: [f64; N] = std::array::from_fn(|i| y[i] + h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>());
        k[s] = f(t + C[s] * h, &ys)?;
    }
    // Stage 7 is evaluated at y1 itself (FSAL), so y1 = y + h Σ a7j kj.
    let y1: [f64; N] = std::array::from_fn(|i| y[i] + h * (0..6).map(|j| B[j] * k[j][i]).sum::<f64>());
    let err: [f64; N] = std::array::from_fn(|i| h * (0..7).map(|j| (B[j] - B_HAT[j]) * k[j][i]).sum::<f64>());
    let dy: [f64; N] = std::array::from_fn(|i| y1[i] - y[i]);
    let r2: [f64; N] = std::array::from_fn(|i| h * k[0][i] - dy[i]);
    let rcont = [
        *y,
        dy,
        r2,
        std::array::from_fn(|i| dy[i] - h * k[6][i] - r2[i]),
        std::array::from_fn(|i| h * (0..7).map(|j| D[j] * k[j][i]).sum::<f64>()),
    ];
    Ok(Step { t0: t, h, y1, k7: k[6], err, rcont })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tableau_is_consistent() {
        for i in 0..7 {
            let row: f64 = A[i].iter().sum();
            assert!((row - C[i]).abs() < 1e-15, "row {i}: {row} vs {}", C[i]);
        }
        assert!((B.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((B_HAT.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        // Order conditions of order 5 for b: Σ b c^(q-1) = 1/q.
        for q in 1..=5 {
            let s: f64 = (0..7).map(|i| B[i] * C[i].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-15, "q = {q}");
        }
        // The dense-output correction vanishes for a constant derivative: Σ d = 0.
        assert!(D.iter().sum::<f64>().abs() < 1e-14);
    }

    /// y'' = -y (harmonic oscillator), exact solution (cos t, -sin t).
    fn osc(_t: f64, y: &State) -> Result<State, ()> {
        Ok([y[1], -y[0], y[3], -y[2]])
    }

    fn integrate_fixed(n: usize) -> (f64, f64) {
        let (mut t, mut y) = (0.0, [1.0, 0.0, 0.0, 1.0]);
        let h = 2.0 / n as f64;
        let mut mid_err: f64 = 0.0;
        for _ in 0..n {
            let k1 = osc(t, &y).unwrap();
            let s = step(&mut osc, t, &y, &k1, h).unwrap();
            let tm = t + 0.37 * h;
            mid_err = mid_err.max((s.dense(tm)[0] - tm.cos()).abs());
            t += h;
            y = s.y1;
        }
        ((y[0] - t.cos()).abs().max((y[1] + t.sin()).abs()), mid_err)
    }

    #[test]
    fn measured_orders_of_step_and_dense_output() {
        let (e1, d1) = integrate_fixed(20);
        let (e2, d2) = integrate_fixed(40);
        let order = (e1 / e2).log2();
        let dense_order = (d1 / d2).log2();
        assert!((order - 5.0).abs() < 0.3, "global order {order}");
        // The interpolant is 4th order: its local error scales as h^5, its global error as h^4 or better.
        assert!(dense_order > 3.7, "dense output order {dense_order}");
    }
}
