//! Step-size control: weighted RMS error norm and the PI controller of Gustafsson,
//! h_new = h · clamp(SAFETY · err^(−α) · err_prev^β, FAC_MIN, FAC_MAX), as in Hairer's
//! `dopri5.f` (Hairer, Nørsett & Wanner I, II.4; Hairer & Wanner II, IV.2). The integral term
//! damps the step-size oscillations of stability-limited stretches, where most rejections occur.

/// Safety factor of the step-size update.
pub const SAFETY: f64 = 0.9;
/// Largest decrease of the step in one update.
pub const FAC_MIN: f64 = 0.2;
/// Largest increase of the step in one update.
pub const FAC_MAX: f64 = 5.0;
/// Integral exponent β of the PI controller (Hairer's default for DOPRI5 is 0.04).
pub const BETA: f64 = 0.04;

/// Weighted RMS norm of the error estimate: `sqrt(mean((err_i / (atol_i + rtol max|y_i|))²))`.
pub fn error_norm<const N: usize>(err: &[f64; N], y0: &[f64; N], y1: &[f64; N], rtol: f64, atol: &[f64; N]) -> f64 {
    let s: f64 = (0..err.len())
        .map(|i| {
            let sc = atol[i] + rtol * y0[i].abs().max(y1[i].abs());
            (err[i] / sc).powi(2)
        })
        .sum();
    (s / err.len() as f64).sqrt()
}

/// The error norm of a step: [`error_norm`] of its estimate, or Hairer's combined norm of
/// DOP853 where the method has a second estimate.
pub fn step_error_norm<const N: usize, const S: usize>(st: &super::rk::Step<N, S>, rtol: f64, atol: &[f64; N]) -> f64 {
    match &st.err3 {
        Some(err3) => {
            let scale: [f64; N] = std::array::from_fn(|i| atol[i] + rtol * st.y0[i].abs().max(st.y1[i].abs()));
            super::dop853::combined_error_norm(&st.err, err3, &scale)
        }
        None => error_norm(&st.err, &st.y0, &st.y1, rtol, atol),
    }
}

/// Step-size controller state: the error norm of the last accepted step, and the proportional
/// exponent α = 1/(q+1) − 0.75 β for an error estimate of order q.
#[derive(Clone, Copy, Debug)]
pub struct Controller {
    err_prev: f64,
    alpha: f64,
}

impl Controller {
    /// The controller of a pair whose error estimate has order `q`.
    pub fn new(q: u32) -> Controller {
        Controller { err_prev: 1e-4, alpha: 1.0 / f64::from(q + 1) - 0.75 * BETA }
    }

    /// The next step size after an accepted step of size `h` with error norm `err` (≤ 1).
    pub fn accept(&mut self, h: f64, err: f64) -> f64 {
        let err = err.max(1e-10);
        let fac = SAFETY * err.powf(-self.alpha) * self.err_prev.powf(BETA);
        self.err_prev = err;
        h * fac.clamp(FAC_MIN, FAC_MAX)
    }

    /// The step size to retry with after a rejected step (`err` > 1, or not finite).
    pub fn reject(&self, h: f64, err: f64) -> f64 {
        if !err.is_finite() {
            return h * FAC_MIN;
        }
        h * (SAFETY * err.powf(-self.alpha)).clamp(FAC_MIN, 1.0)
    }
}
