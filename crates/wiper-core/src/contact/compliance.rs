//! Whether contact and free flight exclude each other where the tip is on the glass: the normal
//! inverse mass D of a sliding tip (Painlevé: D ≤ 0), and the check a rigid lift-off or landing
//! makes (MODEL.md, "After the lift-off").

use crate::error::SolveError;
use crate::model::blade::Model;
use crate::model::friction::mu_dynamic;
use crate::model::glass::State;
use crate::model::mode::{Mode, Tip};
use crate::numeric::linalg::solve3;
/// How strongly N opens the gap where the tip is on the glass at (t, x) in `mode`: with the
/// contact released, the gap's acceleration is g̈ = g̈_free + w_N N + w_T f (w_N = G M⁻¹ Gᵀ > 0 and
/// w_T = G M⁻¹ Tᵀ from the flight mass matrix), and in slip f = −μ_d N, so g̈ = g̈_free + D N with
/// D = w_N − μ_d w_T (in stick, with the tip held, D = w_N). Contact (g̈ = 0, N ≥ 0) and free
/// flight (N = 0, g̈ ≥ 0) then exclude each other and one of them holds exactly when D > 0; where
/// D ≤ 0 (Painlevé's case: friction pulls the tip onto the glass harder than N pushes it off)
/// neither or both do. D/w_N = 1 + μ_d ∂N/∂f of `Model::friction_response`.
pub fn contact_compliance(m: &Model, mode: Mode, t: f64, x: &State) -> Result<f64, SolveError> {
    let rw = m.flight_rows(mode.contact, m.holder(t), &m.lift(t, x));
    let per_unit = solve3(rw.m, rw.g).ok_or(SolveError::Singular { t, mode, what: "flight" })?;
    let dot = |a: &[f64; 3]| a[0] * per_unit[0] + a[1] * per_unit[1] + a[2] * per_unit[2];
    let (w_n, w_t) = (dot(&rw.g), dot(&rw.tng));
    Ok(match mode.tip {
        Tip::Slip { dir } => w_n - mu_dynamic(&m.p, dir, rw.v3d) * w_t,
        Tip::Stick { .. } | Tip::Flight => w_n,
    })
}

/// Fails where contact and flight are not exclusive at (t, x) in `mode` ([`contact_compliance`]
/// ≤ 0): at a lift-off or a landing, the run reports it instead of guessing.
pub fn check_exclusive(m: &Model, mode: Mode, t: f64, x: &State, at: &'static str) -> Result<(), SolveError> {
    let d = contact_compliance(m, mode, t, x)?;
    if d > 0.0 { Ok(()) } else { Err(SolveError::InconsistentContact { t, at, d }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::glass::FrictionResponse;
    use crate::model::mode::Contact;
    use crate::model::params::Params;

    /// D from the flight mass matrix agrees with the contact equations' own friction response:
    /// D / w_N = 1 + μ_d ∂N/∂f (∂N/∂f from `Model::friction_response`, an independent solve of
    /// Eqs. 2-4), and where it is not positive a lift-off is refused as `inconsistent_contact`.
    #[test]
    fn contact_compliance_agrees_with_the_friction_response_and_refuses_painleve() {
        let mut p = Params::table1();
        (p.theta0_deg, p.mu_a, p.mu_e) = (15.0, 1.5, 0.5);
        let model = Model::new(&p);
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut u = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut refused, mut checked) = (0, 0);
        for k in 0..400 {
            let x = [0.6 * u(), 30.0 * u(), 0.6 * u(), 30.0 * u()];
            let t = 0.01 * k as f64;
            let contact = Contact::of(x[0] + model.attack_angle(t), model.theta_c);
            let dir = if k % 2 == 0 { 1 } else { -1 };
            let mode = Mode { tip: Tip::Slip { dir }, contact };
            let Some(FrictionResponse { n_f, .. }) = model.friction_response(contact, t, &x) else { continue };
            let v3d = model.tip_velocity(t, &x);
            let mu_d = mu_dynamic(&p, dir, v3d);
            let d = contact_compliance(&model, mode, t, &x).unwrap();
            let rw = model.flight_rows(contact, model.holder(t), &model.lift(t, &x));
            let u_n = solve3(rw.m, rw.g).unwrap();
            let w_n: f64 = (0..3).map(|i| rw.g[i] * u_n[i]).sum();
            assert!(
                ((d / w_n) - (1.0 + mu_d * n_f)).abs() < 1e-8 * (1.0 + (mu_d * n_f).abs()),
                "{} vs {}",
                d / w_n,
                1.0 + mu_d * n_f
            );
            let r = check_exclusive(&model, mode, t, &x, "lift-off");
            assert_eq!(r.is_err(), d <= 0.0);
            if let Err(e) = r {
                assert!(
                    matches!(e, SolveError::InconsistentContact { at: "lift-off", .. })
                        && e.to_string().contains("Painlevé")
                );
                refused += 1;
            }
            checked += 1;
        }
        assert!(checked > 300 && refused > 10, "{checked} states, {refused} refused");
    }
}
