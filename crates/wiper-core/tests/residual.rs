//! Residual test: put θ̈, φ̈, N and f from the solver back into the free-body equations of
//! Appendix A (A1-A6, A8, A9 with k2(φ−θ)) with the kinematics of A14-A20 differentiated here
//! independently, and check that every equation balances to round-off, in slip and in stick.

use wiper_core::model::blade::Model;
use wiper_core::{Contact, Mode, Params, Tip};

mod common;
use common::Rng;

/// Second derivative of l cos(q), of l sin(q).
fn dd_cos(l: f64, q: f64, qd: f64, qdd: f64) -> f64 {
    -l * (q.sin() * qdd + q.cos() * qd * qd)
}
fn dd_sin(l: f64, q: f64, qd: f64, qdd: f64) -> f64 {
    l * (q.cos() * qdd - q.sin() * qd * qd)
}

/// The kinematics of A14-A20 at one state, differentiated here independently.
struct Kinematics {
    y: f64,
    /// The attack angle q, its rate and sin q, cos q.
    th0: f64,
    q_d: f64,
    s0: f64,
    c0: f64,
    /// The head's accelerations (ü, v̈), v̇, and g = C − S with tan q.
    udd: f64,
    vd: f64,
    vdd: f64,
    g: f64,
    tan: f64,
    /// S = l1 cos θ + l2 cos φ and its rate.
    s_: f64,
    s_d: f64,
    /// The links' centres of gravity's accelerations.
    u1dd: f64,
    v1dd: f64,
    u2dd: f64,
    v2dd: f64,
}

fn kinematics(p: &Params, m: &Model, t: f64, x: [f64; 4], thdd: f64, phdd: f64) -> Kinematics {
    let [th, thd, ph, phd] = x;
    let (a, w) = (p.amplitude, p.omega);
    // A14 and its derivatives.
    let (y, yd, ydd) = (a * (1.0 - (w * t).cos()), a * w * (w * t).sin(), a * w * w * (w * t).cos());
    // The attack angle q = θ0 + swing y/(2a) and its rates (constant unless swing ≠ 0).
    let k = p.theta0_swing_deg.to_radians() / (2.0 * a);
    let (mut th0, mut q_d, mut q_dd) = (p.theta0() + k * y, k * yd, k * ydd);
    if !p.profile.is_none() {
        // A tabulated shape: its angle and rates from the model (their chain rule is checked
        // against finite differences in `profile.rs`); the equations are what is tested here.
        [th0, q_d, q_dd] = m.attack([y, yd, ydd]);
    }
    let (s0, c0) = th0.sin_cos();
    // A15-A20, the head on v = y − g tan q with g = C − S, C = L cos q (a turning head axis,
    // MODEL.md) and S = l1 cos θ + l2 cos φ, differentiated here as a product.
    let udd = -dd_cos(p.l1, th, thd, thdd) - dd_cos(p.l2, ph, phd, phdd);
    let big_l = p.l0 + p.l1 + p.l2 - p.h_d;
    let s_ = p.l1 * th.cos() + p.l2 * ph.cos();
    let s_d = -(p.l1 * th.sin() * thd + p.l2 * ph.sin() * phd);
    let s_dd = dd_cos(p.l1, th, thd, thdd) + dd_cos(p.l2, ph, phd, phdd);
    let g = big_l * c0 - s_;
    let g_d = -big_l * s0 * q_d - s_d;
    let g_dd = dd_cos(big_l, th0, q_d, q_dd) - s_dd;
    let (tan, sec2) = (s0 / c0, 1.0 / (c0 * c0));
    let (tan_d, tan_dd) = (q_d * sec2, q_dd * sec2 + 2.0 * q_d * q_d * sec2 * tan);
    let vd = yd - (g_d * tan + g * tan_d);
    let vdd = ydd - (g_dd * tan + 2.0 * g_d * tan_d + g * tan_dd);
    Kinematics {
        y,
        th0,
        q_d,
        s0,
        c0,
        udd,
        vd,
        vdd,
        g,
        tan,
        s_,
        s_d,
        u1dd: udd + dd_cos(p.l_g1, th, thd, thdd),
        v1dd: vdd + dd_sin(p.l_g1, th, thd, thdd),
        u2dd: -dd_cos(p.l2 - p.l_g2, ph, phd, phdd),
        v2dd: vdd + dd_sin(p.l1, th, thd, thdd) + dd_sin(p.l_g2, ph, phd, phdd),
    }
}

/// Largest relative imbalance of A1, A2, A8, A9 and of the closing relation (Eq. 11 in slip,
/// Eq. 47 in stick) at one state.
fn imbalance(p: &Params, mode: Mode, t: f64, x: [f64; 4]) -> f64 {
    let m = Model::new(p);
    let e = m.eval(mode, t, &x).expect("regular state");
    let [th, thd, ph, phd] = x;
    let (thdd, phdd) = (e.xdot[1], e.xdot[3]);
    let (n, f) = (e.n, e.f);
    let Kinematics { y, th0, q_d, s0, c0, udd, vd, vdd, g, tan, s_, s_d, u1dd, v1dd, u2dd, v2dd } =
        kinematics(p, &m, t, x, thdd, phdd);
    let sec2 = 1.0 / (c0 * c0);
    // A11-A13: Δl = L − l0 − S / cos q, and its rate.
    let dl = p.l1 * (1.0 - th.cos() / c0) + p.l2 * (1.0 - ph.cos() / c0) - p.h_d;
    let fs = p.k0 * dl;
    let fd = p.c0 * (-s_d / c0 - s_ * s0 * q_d * sec2);
    // A5, A6, A3, A4: the joint forces.
    let fu2 = -n - p.m2 * u2dd;
    let fv2 = f - p.m2 * v2dd;
    let fu1 = fu2 - p.m1 * u1dd;
    let fv1 = fv2 - p.m1 * v1dd;
    // A1, A2 with the holder force F0 solved from their combination along (sin θ0, cos θ0).
    let r1 = |f0: f64| p.m0 * udd - (fu1 - (fs + fd) * c0 + f0 * s0);
    let r2 = |f0: f64| p.m0 * vdd - (fv1 + (fs + fd) * s0 + f0 * c0);
    let f0 = r1(0.0) * s0 + r2(0.0) * c0;
    // Each residual relative to the largest term of its equation: round-off is ~1e-16 of that.
    let big = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let s1 = big(&[p.m0 * udd, fu1, fs + fd, f0]);
    let s2 = big(&[p.m0 * vdd, fv1, fs + fd, f0]);
    let mut worst = (r1(f0).abs() / s1).max(r2(f0).abs() / s2);
    // Eq. 1.
    let rel = th + th0;
    let tc = p.theta_c();
    let mk1 = match mode.contact {
        Contact::Free => -p.k11 * rel,
        Contact::Plus => -p.k12 * rel + (p.k12 - p.k11) * tc,
        Contact::Minus => -p.k12 * rel - (p.k12 - p.k11) * tc,
    };
    // A8, A9.
    let a8 = p.i1 * thdd
        - (-fu1 * p.l_g1 * th.sin() + fv1 * p.l_g1 * th.cos() - fu2 * (p.l1 - p.l_g1) * th.sin()
            + fv2 * (p.l1 - p.l_g1) * th.cos()
            + mk1
            - p.c1 * (thd + q_d)
            + p.k2 * (ph - th)
            + p.c2 * (phd - thd));
    let a9 = p.i2 * phdd
        - (-fu2 * p.l_g2 * ph.sin()
            + fv2 * p.l_g2 * ph.cos()
            + n * (p.l2 - p.l_g2) * ph.sin()
            + f * (p.l2 - p.l_g2) * ph.cos()
            - p.k2 * (ph - th)
            - p.c2 * (phd - thd));
    let s8 = big(&[
        p.i1 * thdd,
        fu1 * p.l_g1,
        fv1 * p.l_g1,
        fu2 * p.l1,
        fv2 * p.l1,
        mk1,
        p.k2 * (ph - th),
        p.c1 * (thd + q_d),
        p.c2 * (phd - thd),
    ]);
    let s9 = big(&[p.i2 * phdd, fu2 * p.l_g2, fv2 * p.l_g2, n * p.l2, f * p.l2, p.k2 * (ph - th), p.c2 * (phd - thd)]);
    worst = worst.max(a8.abs() / s8).max(a9.abs() / s9);
    // v3 (Eq. 6) and its derivatives from the same kinematics.
    let v3 = y - g * tan + p.l1 * th.sin() + p.l2 * ph.sin();
    let v3d = vd + p.l1 * th.cos() * thd + p.l2 * ph.cos() * phd;
    let v3dd = vdd + dd_sin(p.l1, th, thd, thdd) + dd_sin(p.l2, ph, phd, phdd);
    match mode.tip {
        Tip::Slip { dir } => {
            let sp = f64::from(dir) * v3d;
            assert!(sp > 0.0, "slip state with the tip moving against its direction");
            let mu = f64::from(dir) * (p.mu_a * (-p.mu_b * sp).exp() + p.mu_e);
            worst = worst.max((f + mu * n).abs() / big(&[f, n]));
        }
        Tip::Stick { alpha } => {
            let ts = p.time_scale();
            let baum = v3dd + p.beta1 / ts * v3d + p.beta2 / (ts * ts) * (v3 - alpha);
            worst = worst.max(baum.abs() / big(&[v3dd, vdd, p.l1 * thdd, p.l2 * phdd, p.l2 * phd * phd]));
        }
        Tip::Flight => unreachable!("the contact equations"),
    }
    worst
}

#[test]
fn free_body_equations_balance_in_slip_and_stick() {
    balance(0.0);
}

/// The same with an attack angle that turns along the stroke (swing up to ±30°, and in half the
/// draws a tabulated shape of up to ±10° on top): the q' and q'' terms of the model balance the
/// free-body equations of a turning head axis.
#[test]
fn free_body_equations_balance_with_a_turning_head_axis() {
    balance(30.0);
}

/// Random states, parameter sets and times; `swing` the largest |theta0_swing_deg|.
fn balance(swing: f64) {
    let mut rng = Rng(7);
    let mut worst: f64 = 0.0;
    let mut count = 0;
    while count < 2000 {
        let mut p = Params::table1();
        p.theta0_deg = rng.range(-30.0, 30.0);
        p.theta0_swing_deg = rng.range(-swing, swing);
        if swing > 0.0 && count % 4 >= 2 {
            // Half the moving draws with a tabulated shape on top.
            let (a, b) = (rng.range(-10.0, 10.0), rng.range(-10.0, 10.0));
            p.profile = wiper_core::Profile::new(&[(0.0, 0.0), (0.4, a), (0.7, b), (1.0, 0.0)]).unwrap();
        }
        p.h_d = rng.range(1e-3, 8e-3);
        let t = rng.range(0.0, 2.5);
        let x = [rng.range(-1.0, 1.0), rng.range(-50.0, 50.0), rng.range(-1.2, 1.2), rng.range(-100.0, 100.0)];
        let m = Model::new(&p);
        let rel = x[0] + m.attack_angle(t);
        let contact = Contact::of(rel, p.theta_c());
        let v3d = m.rows(contact, t, &x).tip.v3d;
        let alpha = rng.range(-1e-3, 1e-3);
        let tip = match count % 2 {
            0 => Tip::Slip { dir: if v3d > 0.0 { 1 } else { -1 } },
            _ => Tip::Stick { alpha },
        };
        worst = worst.max(imbalance(&p, Mode { tip, contact }, t, x));
        count += 1;
    }
    assert!(worst < 1e-11, "largest relative imbalance {worst:e}");
}

/// The print's elimination (Eqs. 33-44) divides by l2 G2 = l2 (sin φ − μ_d cos φ); the direct
/// solve stays regular where G2 = 0, and still balances the free-body equations there.
#[test]
fn slip_state_is_regular_where_the_printed_elimination_divides_by_zero() {
    let p = Params::table1();
    let (thd, phd) = (3.0, 20.0);
    let m = Model::new(&p);
    // Find φ with G2 = 0 for the μ_d at this state by fixed-point iteration on tan φ = μ_d.
    let mut ph: f64 = 0.3;
    for _ in 0..200 {
        let v3d = m.rows(Contact::Free, 0.7, &[0.1, thd, ph, phd]).tip.v3d;
        let mu = p.mu_a * (-p.mu_b * v3d.abs()).exp() + p.mu_e;
        ph = (mu * v3d.signum()).atan();
    }
    let x = [0.1, thd, ph, phd];
    let v3d = m.rows(Contact::Free, 0.7, &x).tip.v3d;
    let mu = v3d.signum() * (p.mu_a * (-p.mu_b * v3d.abs()).exp() + p.mu_e);
    assert!((ph.sin() - mu * ph.cos()).abs() < 1e-12, "G2 is not zero here");
    let mode = Mode { tip: Tip::Slip { dir: v3d.signum() as i8 }, contact: Contact::Free };
    assert!(imbalance(&p, mode, 0.7, x) < 1e-9);
}
