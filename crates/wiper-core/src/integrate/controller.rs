//! Step-size control for the 5(4) pair: weighted RMS error norm and the classic update
//! h_new = h · clamp(SAFETY · err^(−1/5), FAC_MIN, FAC_MAX) (Hairer, Nørsett & Wanner I, II.4).

use super::dopri5::State;

/// Safety factor of the step-size update.
pub const SAFETY: f64 = 0.9;
/// Largest decrease of the step in one update.
pub const FAC_MIN: f64 = 0.2;
/// Largest increase of the step in one update.
pub const FAC_MAX: f64 = 5.0;
/// Exponent 1/(q+1) with q = 4, the order of the embedded error estimate.
pub const EXPONENT: f64 = 0.2;

/// Weighted RMS norm of the error estimate: `sqrt(mean((err_i / (atol_i + rtol max|y_i|))²))`.
pub fn error_norm(err: &State, y0: &State, y1: &State, rtol: f64, atol: &State) -> f64 {
    let s: f64 = (0..err.len())
        .map(|i| {
            let sc = atol[i] + rtol * y0[i].abs().max(y1[i].abs());
            (err[i] / sc).powi(2)
        })
        .sum();
    (s / err.len() as f64).sqrt()
}

/// The next step size after an attempt with error norm `err`.
pub fn next_step(h: f64, err: f64, rejected: bool) -> f64 {
    let fac = if err == 0.0 { FAC_MAX } else { SAFETY * err.powf(-EXPONENT) };
    let fac = fac.clamp(FAC_MIN, if rejected { 1.0 } else { FAC_MAX });
    h * fac
}
