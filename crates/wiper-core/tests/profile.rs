//! An attack angle that varies along the stroke (`theta0_swing_deg`): it converges to the
//! constant case as the swing shrinks, θ0 at the jump follows the profile, and events are
//! located on their surfaces with θ0(t) as precisely as with a constant angle. (That a constant
//! profile is the fixed-angle model bit for bit: `constant_profile.rs`; that the equations
//! balance with a turning head axis: `residual.rs`.)

use wiper_core::model::blade::Model;
use wiper_core::{EventKind, Params, SolverOptions, Status, simulate};

fn params(theta0: f64, swing: f64) -> Params {
    let mut p = Params::table1();
    (p.theta0_deg, p.theta0_swing_deg) = (theta0, swing);
    p
}

#[test]
fn a_vanishing_swing_converges_to_the_constant_angle_linearly() {
    let t_jump = |swing: f64| {
        let p = params(10.0, swing);
        simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary.t_jump.unwrap()
    };
    let t0 = t_jump(0.0);
    let d: Vec<f64> = [1e-1, 1e-2, 1e-3, 1e-4].iter().map(|&s| t_jump(s) - t0).collect();
    eprintln!("t_jump(swing) - t_jump(0) at swing 0.1, 0.01, 0.001, 1e-4 deg: {d:?}");
    // Linear in the swing: each tenth of the swing, a tenth of the change (measured −4.1e-4,
    // −4.8e-5, −4.9e-6, −4.9e-7 s).
    for w in d.windows(2) {
        let ratio = w[0] / w[1];
        assert!((7.0..13.0).contains(&ratio), "{d:?}");
    }
    assert!(d[3].abs() < 1e-6, "{d:?}");
    // Either sign, either way.
    let (up, down) = (t_jump(1e-3) - t0, t_jump(-1e-3) - t0);
    assert!(up * down < 0.0 && (up + down).abs() < 0.05 * up.abs(), "{up:e} {down:e}");
}

/// The bookkeeping: θ0 at the jump is recorded from the profile at the jump's holder position.
#[test]
fn the_attack_angle_at_the_jump_follows_the_profile() {
    for swing in [10.0, -0.5, 0.0] {
        let p = params(10.0, swing);
        let s = simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary;
        assert_eq!(s.status, Status::Jumped, "{swing}");
        let want = 10.0 + swing * s.y_jump.unwrap() / (2.0 * p.amplitude);
        assert!((s.theta0_jump_deg.unwrap() - want).abs() < 1e-12, "{swing}: {s:?}");
    }
}

#[test]
fn events_are_located_on_their_surfaces_with_a_moving_attack_angle() {
    // θ_c = 15°: the shoulder touches the head as θ0 sweeps from 5° to 25°.
    let mut p = params(5.0, 20.0);
    p.theta_c_deg = 15.0;
    // θ0(t), recomputed here from the profile's definition.
    let q = |t: f64| p.theta0() + p.theta0_swing_deg.to_radians() * (1.0 - (p.omega * t).cos()) / 2.0;
    events_on_their_surfaces(&p, q);
}

/// Runs `p` and checks that its events lie on their surfaces, with θ0(t) = `q(t)`: shoulder
/// contacts on θ + θ0(t) = ±θ_c; slip→stick events on v̇3 = 0, v̇3 a central difference in time
/// of the tip's position v3 = y − L sin θ0 + (l1 cos θ + l2 cos φ) tan θ0 + l1 sin θ + l2 sin φ
/// (MODEL.md) along the event's rates; every event's residual at round-off.
fn events_on_their_surfaces(p: &Params, q: impl Fn(f64) -> f64) {
    let r = simulate(p, &SolverOptions::default(), p.period(), None).unwrap();
    let theta_c = p.theta_c();
    let contacts: Vec<_> =
        r.events.iter().filter(|e| matches!(e.kind, EventKind::ContactOn | EventKind::ContactOff)).collect();
    assert!(contacts.len() >= 2 && r.events.len() > 20, "{} events, {} contacts", r.events.len(), contacts.len());
    for e in contacts {
        let rel = e.x[0] + q(e.t);
        assert!((rel.abs() - theta_c).abs() < 1e-14, "contact at θ+θ0 = {rel} at t = {}", e.t);
    }
    let v3 = |t: f64, th: f64, ph: f64| {
        let y = p.amplitude * (1.0 - (p.omega * t).cos());
        let big_l = p.l0 + p.l1 + p.l2 - p.h_d;
        y - big_l * q(t).sin() + (p.l1 * th.cos() + p.l2 * ph.cos()) * q(t).tan() + p.l1 * th.sin() + p.l2 * ph.sin()
    };
    let mut sticks = 0;
    for e in r.events.iter().filter(|e| e.kind == EventKind::SlipToStick) {
        let h = 1e-7;
        let [th, thd, ph, phd] = e.x;
        let v3d = (v3(e.t + h, th + thd * h, ph + phd * h) - v3(e.t - h, th - thd * h, ph - phd * h)) / (2.0 * h);
        assert!(v3d.abs() < 1e-7 * p.amplitude * p.omega, "v̇3 = {v3d:e} at t = {}", e.t);
        sticks += 1;
    }
    assert!(sticks > 5, "{sticks} slip→stick events");
    assert!(r.summary.max_event_residual < 1e-12, "{:e}", r.summary.max_event_residual);
}

fn tabled(theta0: f64, scale: f64) -> Params {
    let mut p = params(theta0, 0.0);
    let pts: Vec<(f64, f64)> =
        [(0.0, 0.0), (0.3, 3.0), (0.6, 4.0), (1.0, 1.0)].iter().map(|&(s, d)| (s, d * scale)).collect();
    p.profile = wiper_core::Profile::new(&pts).unwrap();
    p
}

#[test]
fn a_tabulated_shape_has_the_derivatives_of_its_angle_and_converges_as_it_flattens() {
    // θ0(t) and the rates `Model::attack` gives agree with central differences of θ0(t).
    let p = tabled(5.0, 1.0);
    let m = Model::new(&p);
    for t in [0.1, 0.4, 0.9, 1.3, 1.9, 2.4] {
        let h = 1e-5;
        let [_, qd, qdd] = m.attack(m.holder(t));
        let (qm, q0, qp) = (m.attack_angle(t - h), m.attack_angle(t), m.attack_angle(t + h));
        assert!(((qp - qm) / (2.0 * h) - qd).abs() < 1e-7 * (1.0 + qd.abs()), "t = {t}");
        assert!(((qp - 2.0 * q0 + qm) / (h * h) - qdd).abs() < 1e-3 * (1.0 + qdd.abs()), "t = {t}");
    }
    // θ0 at the jump follows the table; a flattening table converges to the constant angle.
    let run = |scale: f64| {
        let p = tabled(10.0, scale);
        simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary
    };
    let s = run(1.0);
    let want = 10.0 + p.profile.eval(s.y_jump.unwrap() / (2.0 * p.amplitude))[0];
    assert!((s.theta0_jump_deg.unwrap() - want).abs() < 1e-12, "{s:?}");
    let t0 = run(0.0).t_jump.unwrap();
    let d: Vec<f64> = [1e-2, 1e-3, 1e-4].iter().map(|&k| run(k).t_jump.unwrap() - t0).collect();
    for w in d.windows(2) {
        assert!((7.0..13.0).contains(&(w[0] / w[1])), "{d:?}");
    }
}

#[test]
fn events_are_located_on_their_surfaces_with_a_tabulated_attack_angle() {
    let mut p = tabled(8.0, 3.0);
    p.theta_c_deg = 15.0;
    // θ0(t) from the spline (checked against its points and by finite differences above).
    let m = Model::new(&p);
    events_on_their_surfaces(&p, |t| m.attack_angle(t));
}
