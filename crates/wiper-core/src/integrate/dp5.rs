//! Dormand-Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, II.5),
//! the method of MATLAB's ODE45 used by the paper, with Hairer's 4th-order dense output (`dopri5.f`).

use super::rk::Tableau;

/// 5th-order weights b_i (equal to the last row of A: first same as last).
const B: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
/// 4th-order weights b̂_i.
const B_HAT: [f64; 7] =
    [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0];
/// Dense-output weights d_i of Hairer's `dopri5.f`.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Hairer's interpolant y0 + θ(Δy + (1−θ)(r2 + θ(r3 + (1−θ) r4))), with Δy = hΣb k,
/// r2 = h k1 − Δy, r3 = Δy − h k7 − r2 and r4 = hΣd k, as weights on the stages.
fn dense(theta: f64) -> [f64; 7] {
    let t1 = 1.0 - theta;
    std::array::from_fn(|i| {
        let e1 = if i == 0 { 1.0 } else { 0.0 };
        let e7 = if i == 6 { 1.0 } else { 0.0 };
        let r2 = e1 - B[i];
        let r3 = 2.0 * B[i] - e1 - e7;
        theta * (B[i] + t1 * (r2 + theta * (r3 + t1 * D[i])))
    })
}

/// DP5(4).
pub static DP5: Tableau<7> = Tableau {
    name: "dp5",
    order: 5,
    error_order: 4,
    stages: 7,
    c: [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    a: [
        [0.0; 7],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    ],
    b: B,
    e: [B[0] - B_HAT[0], 0.0, B[2] - B_HAT[2], B[3] - B_HAT[3], B[4] - B_HAT[4], B[5] - B_HAT[5], -B_HAT[6]],
    e3: None,
    fsal: true,
    dense,
    dense_order: 4,
    rosenbrock: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk::tests::{check_tableau, measured_orders};

    #[test]
    fn tableau_is_consistent() {
        check_tableau(&DP5);
        // The dense-output correction vanishes for a constant derivative: Σ d = 0.
        assert!(D.iter().sum::<f64>().abs() < 1e-14);
    }

    #[test]
    fn measured_orders_of_step_and_dense_output() {
        let (order, dense_order) = measured_orders(&DP5, 20);
        assert!((order - 5.0).abs() < 0.3, "global order {order}");
        // The interpolant is 4th order: its local error scales as h^5, its global error as h^4 or better.
        assert!(dense_order > 3.7, "dense output order {dense_order}");
    }
}
