//! RODAS4, the stiffly accurate, L-stable Rosenbrock method of order 4(3) with six stages and a
//! continuous extension of order 3 (Hairer & Wanner, *Solving ODEs II*, IV.7; Hairer's
//! `rodas.f`, its method 1): for the stiff contact of a compliant lip, where explicit steps are
//! limited by stability (MODEL.md, "A compliant lip").
//!
//! A step from (t, y) of size h solves, with E = I/(hγ) − J (J = ∂f/∂y at (t, y), one LU), the
//! six stages E k_i = f(t + α_i h, y + Σ_j a_ij k_j) + Σ_j (c_ij/h) k_j + h γ_i ∂f/∂t, and gives
//! y1 = y + Σ_j a_6j k_j + k_6, the embedded solution y + Σ_j a_6j k_j (so k_6 is the error
//! estimate). Its interpolant is y0 + θ (y1 − y0) + θ(1−θ) Σ d2_j k_j + θ²(1−θ) Σ d3_j k_j. In the
//! generic [`Step`](crate::integrate::rk::Step) the stage array holds f(t0, y0) (for the cubic Hermite of the ends) and k_i/h,
//! so that the interpolant has the explicit methods' form y0 + h Σ w_i(θ) k_i. f(t1, y1), which
//! the method does not need, is evaluated for the ends' observation and the next step.
//!
//! Coefficients: those of `rodas.f` (E. Hairer, 1996; method 1 of its `ROCOE`), as its C port in
//! `lanre/diffeq/rodas.hpp` (repository LoganAMorrison/lanre) gives them, and as KPP's
//! `Rodas4` (A. Sandu's `ROS_f90_Integrator.F90`, repository ComputationalScienceLaboratory/FATODE)
//! gives the a_ij, c_ij, α_i and γ_i; the tests check the method's orders on problems with a
//! closed form.

#![allow(clippy::excessive_precision)] // the source's digits

use super::rk::{Rosenbrock, Tableau};

const A51: f64 = 1.221224509226641;
const A52: f64 = 6.019134481288629;
const A53: f64 = 12.53708332932087;
const A54: f64 = -0.687886036105895;

/// RODAS4's coefficients.
pub static RODAS4_COEFFICIENTS: Rosenbrock = Rosenbrock {
    gamma: 0.25,
    alpha: [0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
    gamma_t: [0.25, -0.1043, 0.1035, -0.03620000000000023, 0.0, 0.0],
    a: [
        [0.0; 6],
        [1.544, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0, 0.0],
        [3.314825187068521, 2.896124015972201, 0.9986419139977817, 0.0, 0.0, 0.0],
        [A51, A52, A53, A54, 0.0, 0.0],
        [A51, A52, A53, A54, 1.0, 0.0],
    ],
    c: [
        [0.0; 6],
        [-5.6688, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0, 0.0],
        [-0.1073529058151375, -9.594562251023355, -20.47028614809616, 0.0, 0.0, 0.0],
        [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.7089089320616, 0.0, 0.0],
        [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136, -6.058818238834054, 0.0],
    ],
    d2: [10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823, 1.025137723295662, 0.0],
    d3: [-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386, -6.594389125716872, 0.0],
};

/// y1's weights on k_1..k_6: the embedded solution's (the sixth row of a) and k_6 itself.
const M: [f64; 6] = [A51, A52, A53, A54, 1.0, 1.0];

/// The interpolant's weights w_i(θ) over the stage array [f0, k_1/h, …, k_6/h].
fn dense(theta: f64) -> [f64; 7] {
    let (r, d) = (&RODAS4_COEFFICIENTS, theta * (1.0 - theta));
    std::array::from_fn(|i| if i == 0 { 0.0 } else { theta * M[i - 1] + d * (r.d2[i - 1] + theta * r.d3[i - 1]) })
}

/// RODAS4 as a [`Tableau`] of the generic step machinery: its stage array is f0 and the six
/// stages over h, y1 = y0 + h Σ b_i k_i, its error estimate k_6.
pub static RODAS4: Tableau<7> = Tableau {
    name: "rodas4",
    order: 4,
    error_order: 3,
    stages: 7,
    c: [0.0, 0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
    a: [[0.0; 7]; 7],
    b: [0.0, A51, A52, A53, A54, 1.0, 1.0],
    e: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    e3: None,
    fsal: true,
    dense,
    dense_order: 3,
    rosenbrock: Some(&RODAS4_COEFFICIENTS),
};

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar stiff problem of Prothero and Robinson, y' = λ (y − cos t) − sin t with
    /// y(0) = 1, whose solution is cos t for every λ.
    fn prothero_robinson(lambda: f64) -> impl FnMut(f64, &[f64; 1]) -> Result<[f64; 1], ()> {
        move |t, y| Ok([lambda * (y[0] - t.cos()) - t.sin()])
    }

    fn run(lambda: f64, n: usize) -> (f64, f64) {
        let mut f = prothero_robinson(lambda);
        let (mut t, mut y, h) = (0.0, [1.0], 1.0 / n as f64);
        let mut mid: f64 = 0.0;
        for _ in 0..n {
            let k1 = f(t, &y).unwrap();
            let st = RODAS4.step(&mut f, t, &y, &k1, h).unwrap();
            let tm = t + 0.43 * h;
            mid = mid.max((st.dense(tm)[0] - tm.cos()).abs());
            (t, y) = (t + h, st.y1);
        }
        ((y[0] - t.cos()).abs(), mid)
    }

    #[test]
    fn orders_of_the_step_and_of_the_interpolant() {
        // Non-stiff (λ = −1): global order 4 of the step, 3 of the interpolant (its local error
        // is O(h^4)).
        let ((e1, d1), (e2, d2)) = (run(-1.0, 20), run(-1.0, 40));
        let (p, q) = ((e1 / e2).log2(), (d1 / d2).log2());
        assert!((3.8..4.4).contains(&p), "step order {p}");
        assert!((2.7..4.4).contains(&q), "interpolant order {q}");
        // Stiff (λ = −1e6) with steps 5e4 times the time scale: L-stable and stiffly accurate, so
        // the error stays small and does not grow (an explicit step would blow up at once).
        let (e, d) = run(-1e6, 20);
        assert!(e < 1e-8 && d < 1e-6, "stiff error {e:e}, interpolant {d:e}");
    }

    #[test]
    fn the_interpolant_ends_at_the_step_and_the_error_is_the_last_stage() {
        let mut f = |t: f64, y: &[f64; 2]| -> Result<[f64; 2], ()> { Ok([y[1], -y[0] - 0.1 * y[1] + t]) };
        let y0 = [0.3, -0.2];
        let k1 = f(0.0, &y0).unwrap();
        let st = RODAS4.step(&mut f, 0.0, &y0, &k1, 0.1).unwrap();
        assert_eq!(st.dense(0.0), y0);
        let end = st.dense(0.1 - 1e-15);
        assert!((0..2).all(|i| (end[i] - st.y1[i]).abs() < 1e-12), "{end:?} vs {:?}", st.y1);
        assert_eq!(st.f1, f(0.1, &st.y1).unwrap());
        assert!(st.err.iter().all(|e| e.abs() < 1e-5) && st.stiffness().is_nan());
    }
}
