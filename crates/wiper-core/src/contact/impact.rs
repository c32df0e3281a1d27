//! What an impact at the tip does (MODEL.md, "Landing"): Routh's process with Coulomb friction and
//! Stronge's energetic restitution, through the flight mass matrix of `model::flight`.

use crate::error::SolveError;
use crate::model::blade::Model;
use crate::model::flight::FlightState;
use crate::model::mode::Mode;
use crate::numeric::linalg::solve3;

/// Segments of an impact process at most (slide, stick or the reverse slide, in compression
/// and in restitution).
const IMPACT_SEGMENTS: usize = 8;

/// What an impact at the tip does (MODEL.md, "Landing"): Routh's process with Coulomb friction
/// and Stronge's energetic restitution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact {
    /// The state after the impact: the same positions, the rates changed by the impulse.
    pub after: FlightState,
    /// The normal impulse P_N (N s, ≥ 0) and the tangential one P_T (N s, along +y).
    pub normal: f64,
    pub tangential: f64,
    /// Whether the tip sticks at the end (its velocity along the glass zero).
    pub sticks: bool,
    /// The gap's rate and the tip's velocity along the glass before and after (m/s).
    pub gap_dot_before: f64,
    pub gap_dot_after: f64,
    pub v3d_before: f64,
    pub v3d_after: f64,
}

/// The impact at the tip at (t, z) with restitution `e` and friction coefficient `mu`, by
/// Routh's process: the impulse grows along the normal impulse P_N, through the flight mass
/// matrix (M Δq̇ = Gᵀ P_N + Tᵀ P_T), so the gap's rate ġ and the tip's velocity along the glass v
/// change linearly in P_N with W = [G; T] M⁻¹ [G; T]ᵀ (symmetric, positive definite): while the
/// tip slides, dP_T = −σ μ dP_N against its motion (σ = sign v); once v reaches zero it sticks
/// (dP_T = −(w_NT/w_TT) dP_N) where |w_NT/w_TT| ≤ μ, or slides the way friction cannot hold.
/// Compression ends at ġ = 0; restitution returns e² of the normal work done in compression
/// (Stronge's energetic coefficient). So the impulses' work on the tip's motion relative to the
/// glass, ∫ ġ dP_N + ∫ v dP_T, is never positive (the normal work is −(1 − e²) of
/// compression's, friction's is negative). The kinetic energy ½ q̇ᵀ M q̇ in the frame of the
/// holder changes by that work less g_t P_N + v_t P_T, the work of the impulses against the
/// holder's own motion (g_t, v_t: the gap's and the tip's rates with q̇ = 0): with the holder
/// moving along the glass it can grow by −v_t P_T; with the holder at rest it never grows. For
/// a frictionless impact, or one
/// whose slip neither stops nor reverses, ġ after is −e ġ before (Newton's law). Newton's law
/// itself, with Coulomb friction, can create energy in a coupled system like this one (the
/// test below finds it at e = 1, μ = 0.6).
pub fn impact(model: &Model, mode: Mode, t: f64, z: &FlightState, e: f64, mu: f64) -> Result<Impact, SolveError> {
    let rw = model.flight_rows(mode.contact, model.holder(t), z);
    let singular = SolveError::Singular { t, mode, what: "impact" };
    // M⁻¹ Gᵀ and M⁻¹ Tᵀ: the velocity changes per unit impulse.
    let u_n = solve3(rw.m, rw.g).ok_or(singular.clone())?;
    let u_t = solve3(rw.m, rw.tng).ok_or(singular.clone())?;
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (w_nn, w_nt, w_tt) = (dot(&rw.g, &u_n), dot(&rw.tng, &u_n), dot(&rw.tng, &u_t));
    let det = w_nn * w_tt - w_nt * w_nt;
    if !(w_nn > 0.0 && w_tt > 0.0 && det > 0.0 && det.is_finite()) {
        return Err(singular);
    }
    let (gd0, v0) = (rw.gap_dot, rw.v3d);
    let (mut pn, mut pt, mut gd, mut v, mut work): (f64, f64, f64, f64, f64) = (0.0, 0.0, gd0, v0, 0.0);
    // v at rest: within round-off of the impulse's effect.
    let rest = 1e-12 * (v0.abs() + gd0.abs());
    let mut compression_work: Option<f64> = None;
    for _ in 0..IMPACT_SEGMENTS {
        // The segment's friction ratio r = dP_T/dP_N, and how ġ and v change along it.
        let sigma = if v.abs() > rest {
            v.signum()
        } else if w_nt.abs() <= mu * w_tt {
            0.0
        } else {
            w_nt.signum()
        };
        let r = if sigma == 0.0 { -w_nt / w_tt } else { -sigma * mu };
        let (a_g, a_v) = (w_nn + r * w_nt, if sigma == 0.0 { 0.0 } else { w_nt + r * w_tt });
        // Where the segment ends: the slide stops, compression ends, or restitution is done.
        let stops = if sigma != 0.0 && sigma * a_v < 0.0 { -v / a_v } else { f64::INFINITY };
        let end = match compression_work {
            None if a_g > 0.0 => -gd / a_g,
            None => f64::INFINITY,
            Some(wc) => {
                // work + ġ ΔP + a_g ΔP²/2 = (1 − e²) wc, with ġ ≥ 0 rising.
                let need = (1.0 - e * e) * wc - work;
                if need <= 0.0 {
                    0.0
                } else if a_g > 0.0 {
                    (-gd + (gd * gd + 2.0 * a_g * need).sqrt()) / a_g
                } else {
                    need / gd
                }
            }
        };
        let dp = stops.min(end);
        if !dp.is_finite() {
            // Sliding on with ġ not rising: the impact jams (no solution of this law).
            return Err(SolveError::InconsistentContact { t, at: "impact", d: a_g });
        }
        work += gd * dp + 0.5 * a_g * dp * dp;
        (pn, pt, gd) = (pn + dp, pt + r * dp, gd + a_g * dp);
        v = if dp == stops { 0.0 } else { v + a_v * dp };
        if dp == end {
            match compression_work {
                None => {
                    (gd, compression_work) = (0.0, Some(work));
                    if e == 0.0 {
                        break;
                    }
                }
                Some(_) => break,
            }
        }
    }
    if compression_work.is_none() {
        return Err(SolveError::InconsistentContact { t, at: "impact", d: w_nn - mu * w_nt.abs() });
    }
    let mut after = *z;
    for (i, j) in [(1, 0), (3, 1), (5, 2)] {
        after[i] += u_n[j] * pn + u_t[j] * pt;
    }
    let rw1 = model.flight_rows(mode.contact, model.holder(t), &after);
    let sticks = v.abs() <= rest;
    Ok(Impact {
        after,
        normal: pn,
        tangential: pt,
        sticks,
        gap_dot_before: gd0,
        gap_dot_after: rw1.gap_dot,
        v3d_before: v0,
        v3d_after: if sticks { 0.0 } else { rw1.v3d },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::flight::tests::{kinetic, model, state};
    use crate::model::mode::{Contact, Tip};

    /// The impulse of a landing: the momentum change is Gᵀ P_N + Tᵀ P_T through the mass
    /// matrix, the gap's rate becomes zero at e = 0 and −e times its value without friction,
    /// |P_T| ≤ μ P_N (a slide at the end with P_T = −σ μ P_N, σ the velocity's sign, where it
    /// slid throughout), positions do not change, and kinetic energy does not grow (the holder
    /// at rest and θ0 fixed; frictionless, it drops by (1 − e²) ġ⁻²/(2 w_NN)).
    #[test]
    fn the_landing_impulse_balances_momentum_and_energy() {
        let mut seed = 0x2545f4914f6cdd1d;
        let m = model(10.0, 0.0);
        let mode = Mode { tip: Tip::Flight, contact: Contact::Free };
        let (mut sticks, mut slides) = (0, 0);
        for k in 0..300 {
            let x = state(&mut seed);
            let mut z = m.lift(0.0, &x);
            z[5] += 0.02 + 0.001 * (k % 100) as f64; // the head moving towards the glass
            for (e, mu) in [(0.0, 0.6), (0.3, 0.6), (1.0, 0.6), (0.5, 0.0), (0.0, 2.0)] {
                let rw0 = m.flight_rows(mode.contact, m.holder(0.0), &z);
                if rw0.gap_dot >= 0.0 {
                    continue;
                }
                let im = match impact(&m, mode, 0.0, &z, e, mu) {
                    Ok(im) => im,
                    Err(err) => {
                        eprintln!("{err}");
                        continue;
                    }
                };
                assert!(im.normal > 0.0);
                let g_before = im.gap_dot_before.abs();
                if e == 0.0 || mu == 0.0 {
                    assert!((im.gap_dot_after + e * im.gap_dot_before).abs() < 1e-9 * g_before, "{im:?}");
                } else {
                    assert!(im.gap_dot_after >= -1e-12 * g_before, "separating after restitution: {im:?}");
                }
                assert!(im.tangential.abs() <= mu * im.normal * (1.0 + 1e-12));
                let v = m.flight_rows(mode.contact, m.holder(0.0), &im.after).v3d;
                if im.sticks {
                    sticks += 1;
                    assert!(v.abs() < 1e-9 * (im.v3d_before.abs() + g_before), "v3d after sticking: {v:e}");
                } else {
                    slides += 1;
                    assert!((v - im.v3d_after).abs() < 1e-15 && v != 0.0);
                    // A slide that never stopped: friction against it throughout.
                    if v.signum() == im.v3d_before.signum() && mu > 0.0 {
                        assert!((im.tangential + mu * im.normal * v.signum()).abs() < 1e-9 * im.normal, "{im:?}");
                    }
                }
                let dv = [im.after[1] - z[1], im.after[3] - z[3], im.after[5] - z[5]];
                for i in 0..3 {
                    let mdv: f64 = (0..3).map(|j| rw0.m[i][j] * dv[j]).sum();
                    let p = rw0.g[i] * im.normal + rw0.tng[i] * im.tangential;
                    let scale = (rw0.g[i] * im.normal).abs() + (rw0.tng[i] * im.tangential).abs();
                    assert!((mdv - p).abs() < 1e-11 * scale, "row {i}: {mdv:e} vs {p:e}");
                }
                assert_eq!([im.after[0], im.after[2], im.after[4]], [z[0], z[2], z[4]]);
                let lost = kinetic(&m, &z) - kinetic(&m, &im.after);
                assert!(lost >= -1e-12 * kinetic(&m, &z), "e = {e}, μ = {mu}: kinetic energy grows by {:e}", -lost);
                if mu == 0.0 {
                    let w_n = -(1.0 + e) * im.gap_dot_before / im.normal;
                    let expect = 0.5 * (1.0 - e * e) * im.gap_dot_before.powi(2) / w_n;
                    assert!((lost - expect).abs() < 1e-9 * kinetic(&m, &z), "lost {lost:e}, expected {expect:e}");
                }
            }
        }
        assert!(sticks > 50 && slides > 50, "both cases drawn: {sticks} sticks, {slides} slides");
    }

    /// With the holder moving (mid-stroke, with and without a swing of the attack angle): the
    /// kinetic energy in the holder's frame changes by the impulses' work on the tip's motion
    /// relative to the glass, which is never positive (frictionless: −(1 − e²) ġ⁻²/(2 w_NN)),
    /// less their work against the holder's motion, g_t P_N + v_t P_T; that kinetic energy
    /// itself grows at some landings (the tangential impulse against the holder's motion).
    #[test]
    fn with_the_holder_moving_the_impulses_work_is_what_changes_the_energy() {
        let mut seed = 0x5851f42d4c957f2d;
        let mut grows = 0;
        for swing in [0.0, 10.0] {
            let m = model(10.0, swing);
            let t = 0.25 * m.p.period();
            let mode = Mode { tip: Tip::Flight, contact: Contact::Free };
            for k in 0..300 {
                let mut z = m.lift(t, &state(&mut seed));
                z[5] += 0.02 + 0.001 * (k % 100) as f64;
                let rw = m.flight_rows(mode.contact, m.holder(t), &z);
                if rw.gap_dot >= 0.0 {
                    continue;
                }
                let qd = [z[1], z[3], z[5]];
                let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                // The rates of the gap and of the tip along the glass at q̇ = 0: the holder's.
                let (g_t, v_t) = (rw.gap_dot - dot(&rw.g, &qd), rw.v3d - dot(&rw.tng, &qd));
                assert!(v_t.abs() > 0.1 * m.p.amplitude * m.p.omega, "the holder moves: {v_t}");
                for (e, mu) in [(0.0, 0.6), (0.5, 0.6), (0.5, 0.0), (1.0, 0.0)] {
                    let Ok(im) = impact(&m, mode, t, &z, e, mu) else { continue };
                    // ½ q̇ᵀ M q̇ with M where the holder is (θ0 along the stroke).
                    let kin = |z: &FlightState| {
                        let v = [z[1], z[3], z[5]];
                        0.5 * (0..3).map(|i| (0..3).map(|j| v[i] * rw.m[i][j] * v[j]).sum::<f64>()).sum::<f64>()
                    };
                    let gained = kin(&im.after) - kin(&z);
                    let work = gained + g_t * im.normal + v_t * im.tangential;
                    let scale = kin(&z) + (v_t * im.tangential).abs();
                    assert!(work <= 1e-12 * scale, "e = {e}, μ = {mu}: the impulses' work {work:e} > 0");
                    if mu == 0.0 {
                        let u_n = solve3(rw.m, rw.g).unwrap();
                        let expect = -0.5 * (1.0 - e * e) * rw.gap_dot.powi(2) / dot(&rw.g, &u_n);
                        assert!((work - expect).abs() < 1e-9 * scale, "work {work:e}, expected {expect:e}");
                    }
                    grows += usize::from(gained > 1e-9 * kin(&z));
                }
            }
        }
        assert!(grows > 0, "no landing where the energy in the holder's frame grows");
    }

    /// Why the impact law is energetic: Newton's kinematic restitution with Coulomb friction (the
    /// one-shot law, ġ⁺ = −e ġ⁻ with the tip stuck, or sliding against its velocity after) makes
    /// kinetic energy grow at some landings of this blade (Kane's paradox), at e = 1, μ = 0.6.
    #[test]
    fn newton_restitution_with_coulomb_friction_can_create_energy() {
        let mut seed = 0x2545f4914f6cdd1d;
        let m = model(10.0, 0.0);
        let (e, mu) = (1.0, 0.6);
        let mut gains = 0;
        for k in 0..300 {
            let mut z = m.lift(0.0, &state(&mut seed));
            z[5] += 0.02 + 0.001 * (k % 100) as f64;
            let rw = m.flight_rows(Contact::Free, m.holder(0.0), &z);
            if rw.gap_dot >= 0.0 {
                continue;
            }
            let (u_n, u_t) = (solve3(rw.m, rw.g).unwrap(), solve3(rw.m, rw.tng).unwrap());
            let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let (w_nn, w_nt, w_tt) = (dot(&rw.g, &u_n), dot(&rw.tng, &u_n), dot(&rw.tng, &u_t));
            let (dg, vd, det) = (-(1.0 + e) * rw.gap_dot, rw.v3d, w_nn * w_tt - w_nt * w_nt);
            let (pn, pt) = ((dg * w_tt + vd * w_nt) / det, (-w_nn * vd - w_nt * dg) / det);
            let newton = if pn >= 0.0 && pt.abs() <= mu * pn {
                Some((pn, pt))
            } else {
                [vd.signum(), -vd.signum()].into_iter().find_map(|sg| {
                    let (den, pn) = (w_nn - sg * mu * w_nt, dg / (w_nn - sg * mu * w_nt));
                    (den > 0.0 && sg * (vd + w_nt * pn - w_tt * sg * mu * pn) > 0.0).then_some((pn, -sg * mu * pn))
                })
            };
            let Some((pn, pt)) = newton else { continue };
            let mut after = z;
            for (i, j) in [(1, 0), (3, 1), (5, 2)] {
                after[i] += u_n[j] * pn + u_t[j] * pt;
            }
            gains += usize::from(kinetic(&m, &after) > kinetic(&m, &z) * (1.0 + 1e-9));
        }
        assert!(gains > 0, "no landing where Newton's law with friction gains energy");
    }
}
