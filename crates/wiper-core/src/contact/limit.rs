//! The stiff limit of a Kelvin-Voigt lip at an impact (MODEL.md, "What the stiff limit
//! decides"): what a lip N = max(0, k δ + c δ̇) with c = 2 ζ √(k / w_NN) does at a landing, or at
//! a sliding point it cannot hold (an impact without collision), as k → ∞ at a fixed damping
//! ratio ζ. In the fast time s = t √k the slow forces vanish and the impact is a k-free system in
//! the scaled penetration δ̂ = √k δ, its rate u = −ġ and the tip's velocity v along the glass:
//!
//!   N̂ = δ̂ + ĉ u (ĉ = 2 ζ / √w_NN),  δ̂' = u,  u' = −(w_NN + r w_NT) N̂,  v' = (w_NT + r w_TT) N̂,
//!
//! with the friction ratio r = f/N = −σ μ_d(v) while the tip slides in σ (Eq. 8) and
//! −w_NT/w_TT while it sticks (where |w_NT/w_TT| ≤ μ_max), W = [G; T] M⁻¹ [G; T]ᵀ of the flight
//! mass matrix, and the impulses P_N, P_T as the integrals of N̂ and r N̂. The impact ends where
//! N̂ returns to zero: the tip leaves with ġ = −u there. A slide whose normal inverse mass
//! w_NN − σ μ_d w_NT is negative (Painlevé's case) makes N̂ grow without a collision until the
//! slide stops (a jam); its spring gives that energy back as the lip releases the tip.

use crate::contact::impact::Impact;
use crate::error::SolveError;
use crate::integrate::dp5::DP5;
use crate::model::blade::Model;
use crate::model::flight::FlightState;
use crate::model::friction::mu_dynamic;
use crate::model::mode::Mode;
use crate::numeric::linalg::solve3;

/// Fast-time steps of one impact at most.
const LIMIT_STEPS: usize = 20_000;
/// Relative tolerance of the fast-time integration.
const LIMIT_RTOL: f64 = 1e-11;
/// An impact without collision starts from a seed penetration this small against the tip's
/// speed (the instability's outcome does not depend on it: it grows until the slide stops).
const SEED: f64 = 1e-9;

/// The fast-time state [δ̂, u, v, P_N, P_T].
type Fast = [f64; 5];

/// What the friction does during a phase of the impact.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Sliding in σ = ±1.
    Slide(f64),
    /// Held along the glass.
    Stick,
}

/// The impact of a landing (or, `without_collision`, of a sliding tip that the lip cannot hold)
/// at (t, z) in `mode` on a lip of damping ratio `zeta`, in the stiff limit (see the module
/// docs). The result has the state after, the impulses, whether the tip sticks at the end and
/// the gap's rate after (> 0: it leaves the glass).
pub fn lip_limit(
    model: &Model,
    mode: Mode,
    t: f64,
    z: &FlightState,
    zeta: f64,
    without_collision: bool,
) -> Result<Impact, SolveError> {
    let rw = model.flight_rows(mode.contact, model.holder(t), z);
    let singular = SolveError::Singular { t, mode, what: "impact" };
    let u_n = solve3(rw.m, rw.g).ok_or(singular.clone())?;
    let u_t = solve3(rw.m, rw.tng).ok_or(singular.clone())?;
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (w_nn, w_nt, w_tt) = (dot(&rw.g, &u_n), dot(&rw.tng, &u_n), dot(&rw.tng, &u_t));
    if !(w_nn > 0.0 && w_tt > 0.0 && w_nn * w_tt > w_nt * w_nt) {
        return Err(singular);
    }
    let (gd0, v0) = (rw.gap_dot, rw.v3d);
    let speed = gd0.abs().max(v0.abs()).max(1e-12);
    let c_hat = 2.0 * zeta / w_nn.sqrt();
    let p = &model.p;
    let holds = (w_nt / w_tt).abs() <= model.mu_max;
    // The phase the tip is in at a tangential velocity v (at rest: stick, or the slide the
    // impulse drives where stick cannot hold).
    let phase_at = |v: f64| {
        if v.abs() > 1e-12 * speed {
            Phase::Slide(v.signum())
        } else if holds {
            Phase::Stick
        } else {
            Phase::Slide(w_nt.signum())
        }
    };
    let ratio = |ph: Phase, v: f64| match ph {
        Phase::Slide(s) => -s * mu_dynamic(p, if s > 0.0 { 1 } else { -1 }, v).abs(),
        Phase::Stick => -w_nt / w_tt,
    };
    let rhs = |ph: Phase, y: &Fast| -> Fast {
        let n = (y[0] + c_hat * y[1]).max(0.0);
        let r = ratio(ph, y[2]);
        let dv = if ph == Phase::Stick { 0.0 } else { (w_nt + r * w_tt) * n };
        [y[1], -(w_nn + r * w_nt) * n, dv, n, r * n]
    };
    let mut y: Fast = if without_collision { [SEED * speed, 0.0, v0, 0.0, 0.0] } else { [0.0, -gd0, v0, 0.0, 0.0] };
    if !without_collision && gd0 >= 0.0 {
        return Err(SolveError::InconsistentContact { t, at: "impact (not approaching)", d: w_nn });
    }
    let mut ph = phase_at(v0);
    // The fast time scale 1/√w_NN, and the step.
    let scale = 1.0 / w_nn.sqrt();
    let mut h = 1e-3 * scale;
    let mut pushed = false;
    for _ in 0..LIMIT_STEPS {
        let f0 = rhs(ph, &y);
        let st =
            DP5.step(&mut |_s: f64, y: &Fast| -> Result<Fast, ()> { Ok(rhs(ph, y)) }, 0.0, &y, &f0, h).expect("pure");
        let err = (0..5)
            .map(|i| {
                let sc = LIMIT_RTOL * (y[i].abs().max(st.y1[i].abs()) + [speed * scale, speed, speed, 0.0, 0.0][i]);
                if sc > 0.0 { (st.err[i] / sc).powi(2) } else { 0.0 }
            })
            .sum::<f64>()
            .sqrt();
        if err.is_nan() || err > 1.0 {
            h *= 0.25f64.max(0.9 * err.powf(-0.2));
            continue;
        }
        let y1 = st.y1;
        let n1 = y1[0] + c_hat * y1[1];
        pushed |= n1 > 0.0;
        // The slide stops, or the lip lets go, inside the step: locate the first of them.
        let crossed = matches!(ph, Phase::Slide(s) if s * y1[2] <= 0.0);
        let ended = pushed && n1 <= 0.0;
        if crossed || ended {
            let step =
                |m: f64| DP5.step(&mut |_s: f64, y: &Fast| -> Result<Fast, ()> { Ok(rhs(ph, y)) }, 0.0, &y, &f0, m);
            let at = |g: &dyn Fn(&Fast) -> f64| root_in_step(&y, h, g, &|m| step(m).expect("pure").y1);
            let slide_stops = crossed.then(|| at(&|y: &Fast| y[2] * ph_sign(ph)));
            let lets_go = ended.then(|| at(&|y: &Fast| y[0] + c_hat * y[1]));
            match (slide_stops, lets_go) {
                (Some((ms, ys)), lets) if lets.is_none_or(|(ml, _)| ms < ml) => {
                    (y, y[2]) = (ys, 0.0);
                    ph = phase_at(0.0);
                    continue;
                }
                (_, Some((_, yl))) => {
                    return Ok(finish(model, mode, t, z, &u_n, &u_t, &yl, gd0, v0, ph == Phase::Stick));
                }
                _ => unreachable!("one of them"),
            }
        }
        y = y1;
        h *= 5.0f64.min(0.9 * err.max(1e-10).powf(-0.2));
    }
    Err(SolveError::InconsistentContact {
        t,
        at: "impact (no end in the stiff limit)",
        d: w_nn - model.mu_max * w_nt.abs(),
    })
}

/// The sign of a slide (0 in stick).
fn ph_sign(ph: Phase) -> f64 {
    match ph {
        Phase::Slide(s) => s,
        Phase::Stick => 0.0,
    }
}

/// Where in a step of size `h` from `y` (the state at fast time m from `at(m)`) the function `g`,
/// positive at the start, first reaches zero: bisection to round-off of m.
fn root_in_step(y: &Fast, h: f64, g: &dyn Fn(&Fast) -> f64, at: &dyn Fn(f64) -> Fast) -> (f64, Fast) {
    let (mut a, mut b, mut yb) = (0.0, h, at(h));
    debug_assert!(g(y) > 0.0 || g(y) == 0.0);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let ym = at(m);
        if g(&ym) > 0.0 {
            a = m;
        } else {
            (b, yb) = (m, ym);
        }
        if b - a <= 4.0 * f64::EPSILON * b {
            break;
        }
    }
    (b, yb)
}

/// The state after an impact with impulses P_N = `y[3]`, P_T = `y[4]`.
#[allow(clippy::too_many_arguments)]
fn finish(
    model: &Model,
    mode: Mode,
    t: f64,
    z: &FlightState,
    u_n: &[f64; 3],
    u_t: &[f64; 3],
    y: &Fast,
    gd0: f64,
    v0: f64,
    sticks: bool,
) -> Impact {
    let (pn, pt) = (y[3], y[4]);
    let mut after = *z;
    for (i, j) in [(1, 0), (3, 1), (5, 2)] {
        after[i] += u_n[j] * pn + u_t[j] * pt;
    }
    let rw1 = model.flight_rows(mode.contact, model.holder(t), &after);
    Impact {
        after,
        normal: pn,
        tangential: pt,
        sticks,
        gap_dot_before: gd0,
        gap_dot_after: rw1.gap_dot,
        v3d_before: v0,
        v3d_after: if sticks { 0.0 } else { rw1.v3d },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::flight::tests::{kinetic, model, state};
    use crate::model::mode::{Contact, Tip};

    /// The restitution of a clipped Kelvin-Voigt contact of damping ratio ζ < 1/√2 without
    /// friction (the force's zero ends the contact): exp(−ζ/√(1−ζ²) (π − atan(2ζ√(1−ζ²)/(1−2ζ²)))).
    fn restitution(zeta: f64) -> f64 {
        let r = (1.0 - zeta * zeta).sqrt();
        (-zeta / r * (std::f64::consts::PI - (2.0 * zeta * r / (1.0 - 2.0 * zeta * zeta)).atan())).exp()
    }

    #[test]
    fn without_friction_a_landing_rebounds_with_the_lips_restitution() {
        let mut checked = 0;
        let mut m = model(10.0, 0.0);
        (m.p.mu_a, m.p.mu_e, m.mu_max) = (0.0, 0.0, 0.0);
        let mode = Mode { tip: Tip::Flight, contact: Contact::Free };
        let mut seed = 0x2545f4914f6cdd1d;
        for k in 0..60 {
            let mut z = m.lift(0.0, &state(&mut seed));
            z[5] += 0.02 + 0.001 * k as f64;
            let rw = m.flight_rows(mode.contact, m.holder(0.0), &z);
            if rw.gap_dot >= 0.0 {
                continue;
            }
            checked += 1;
            for zeta in [0.05, 0.15, 0.3, 0.6] {
                let im = lip_limit(&m, mode, 0.0, &z, zeta, false).unwrap();
                let e = -im.gap_dot_after / im.gap_dot_before;
                assert!((e - restitution(zeta)).abs() < 1e-8, "ζ = {zeta}: e = {e}, expected {}", restitution(zeta));
                assert!(im.tangential.abs() < 1e-15 * im.normal);
            }
        }
        assert!(checked > 30, "{checked} landings");
    }

    /// With friction: the impulse balances momentum, |P_T| ≤ μ_max P_N, kinetic energy does not
    /// grow (the holder at rest), and where the slide the tip lands in is Painlevé's (w_NN −
    /// σ μ_d w_NT < 0), the jam gives back the energy its spring stored: the tip leaves the glass
    /// faster than the same landing without friction, a median 3× and more.
    #[test]
    fn a_frictional_landing_balances_and_a_jam_gives_back_its_energy() {
        let mut p = crate::model::params::Params::table1();
        (p.theta0_deg, p.mu_a, p.mu_e) = (15.0, 1.2, 0.4);
        let m = Model::new(&p);
        let mode = Mode { tip: Tip::Flight, contact: Contact::Free };
        let mut seed = 0x9e3779b97f4a7c15;
        let (mut jams, mut checked, mut gains) = (0, 0, Vec::new());
        let mut frictionless = m.clone();
        (frictionless.p.mu_a, frictionless.p.mu_e, frictionless.mu_max) = (0.0, 0.0, 0.0);
        for k in 0..300 {
            let mut z = m.lift(0.0, &state(&mut seed));
            z[5] += 0.01 + 0.001 * (k % 50) as f64;
            let rw = m.flight_rows(mode.contact, m.holder(0.0), &z);
            if rw.gap_dot >= 0.0 {
                continue;
            }
            let Ok(im) = lip_limit(&m, mode, 0.0, &z, 2.0, false) else { continue };
            checked += 1;
            let dv = [im.after[1] - z[1], im.after[3] - z[3], im.after[5] - z[5]];
            for i in 0..3 {
                let mdv: f64 = (0..3).map(|j| rw.m[i][j] * dv[j]).sum();
                let imp = rw.g[i] * im.normal + rw.tng[i] * im.tangential;
                assert!((mdv - imp).abs() < 1e-11 * (rw.g[i] * im.normal).abs().max(1e-300) + 1e-18, "row {i}");
            }
            assert!(im.tangential.abs() <= m.mu_max * im.normal * (1.0 + 1e-12));
            assert!(kinetic(&m, &im.after) <= kinetic(&m, &z) * (1.0 + 1e-12), "energy grows");
            let u_n = solve3(rw.m, rw.g).unwrap();
            let w_nn: f64 = rw.g.iter().zip(&u_n).map(|(a, b)| a * b).sum();
            let w_nt: f64 = rw.tng.iter().zip(&u_n).map(|(a, b)| a * b).sum();
            let sigma = rw.v3d.signum();
            let mu = mu_dynamic(&m.p, if sigma > 0.0 { 1 } else { -1 }, rw.v3d).abs();
            if w_nn - sigma * mu * w_nt < 0.0 {
                jams += 1;
                let plain = lip_limit(&frictionless, mode, 0.0, &z, 2.0, false).unwrap();
                let gain = im.gap_dot_after / plain.gap_dot_after;
                assert!(gain > 0.95, "a jam rebounds slower than the frictionless landing: {gain}");
                gains.push(gain);
            }
        }
        assert!(checked > 100 && jams > 20, "{checked} landings, {jams} jams");
        gains.sort_by(f64::total_cmp);
        assert!(gains[gains.len() / 2] > 3.0, "jams rebound about as fast as frictionless landings: {gains:?}");
    }

    /// An impact without collision: a tip sliding on the glass (ġ = 0) in Painlevé's case, taken
    /// up from a seed penetration, jams (the slide stops) and the lip's spring throws it off the
    /// glass; the impulse balances momentum, |P_T| ≤ μ_max P_N, kinetic energy does not grow (the
    /// holder at rest), and the outcome is that of the fast system, not of the seed: a landing
    /// that approaches at 1e-7 of the tip's speed ends within 1e-5 of it.
    #[test]
    fn an_impact_without_collision_jams_and_throws_the_tip_off() {
        let mut p = crate::model::params::Params::table1();
        (p.theta0_deg, p.mu_a, p.mu_e) = (15.0, 1.2, 0.4);
        let m = Model::new(&p);
        let mut seed = 0x2545f4914f6cdd1d;
        let mut found = 0;
        for _ in 0..400 {
            let z = m.lift(0.0, &state(&mut seed));
            let contact = Contact::of(z[0] + m.attack_angle(0.0), m.theta_c);
            let rw = m.flight_rows(contact, m.holder(0.0), &z);
            let u_n = solve3(rw.m, rw.g).unwrap();
            let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let (w_nn, w_nt) = (dot(&rw.g, &u_n), dot(&rw.tng, &u_n));
            let sigma = rw.v3d.signum();
            let mu = mu_dynamic(&m.p, if sigma > 0.0 { 1 } else { -1 }, rw.v3d).abs();
            if w_nn - sigma * mu * w_nt >= 0.0 || rw.v3d.abs() < 1e-3 {
                continue;
            }
            let slip = Mode { tip: Tip::Slip { dir: if sigma > 0.0 { 1 } else { -1 } }, contact };
            let im = lip_limit(&m, slip, 0.0, &z, 0.15, true).unwrap();
            found += 1;
            let dv = [im.after[1] - z[1], im.after[3] - z[3], im.after[5] - z[5]];
            for i in 0..3 {
                let mdv: f64 = (0..3).map(|j| rw.m[i][j] * dv[j]).sum();
                let imp = rw.g[i] * im.normal + rw.tng[i] * im.tangential;
                assert!((mdv - imp).abs() < 1e-11 * (rw.g[i] * im.normal).abs().max(1e-300) + 1e-18, "row {i}");
            }
            assert!(im.normal > 0.0 && im.tangential.abs() <= m.mu_max * im.normal * (1.0 + 1e-12), "{im:?}");
            assert!(kinetic(&m, &im.after) <= kinetic(&m, &z) * (1.0 + 1e-12), "energy grows: {im:?}");
            assert!(im.sticks || im.v3d_after * sigma <= 0.0, "the slide did not stop: {im:?}");
            assert!(im.gap_dot_after > 0.0, "the tip is not thrown off: {im:?}");
            // From a landing at 1e-7 of the speed instead of the seed: the same outcome.
            let mut near = z;
            let approach = 1e-7 * rw.v3d.abs();
            near[5] += approach / m.c0;
            let landing = lip_limit(&m, Mode { tip: Tip::Flight, contact }, 0.0, &near, 0.15, false).unwrap();
            let scale = rw.v3d.abs();
            assert!((landing.gap_dot_after - im.gap_dot_after).abs() < 1e-5 * scale, "{landing:?} vs {im:?}");
        }
        assert!(found > 20, "{found} slides in Painlevé's case");
    }
}
