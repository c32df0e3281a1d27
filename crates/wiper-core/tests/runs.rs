//! Whole runs: the paper's Section 4.3 result, event accuracy, stick drift, convergence under
//! tightened tolerances, determinism and the initial state.

use wiper_core::model::blade::Model;
use wiper_core::{EventKind, Params, SolverOptions, Status, simulate};

/// A round trip with rtol and atol = rtol/100, which must not fail.
fn run(theta0_deg: f64, rtol: f64) -> wiper_core::Run {
    let mut p = Params::table1();
    p.theta0_deg = theta0_deg;
    let o = SolverOptions { rtol, atol: rtol * 1e-2, ..SolverOptions::default() };
    let r = simulate(&p, &o, p.period(), None).unwrap();
    assert_ne!(r.summary.status, Status::Failed, "θ0 = {theta0_deg}°, rtol {rtol:e}: {:?}", r.summary.error);
    r
}

/// Section 4.3, Figures 7-8: over one round trip no jump at θ0 = 0° and 5°, a jump at 10°
/// near 1.64-1.72 s where θ and φ pass zero together.
#[test]
fn paper_section_4_3_jump_at_10_degrees_only() {
    for th in [0.0, 5.0] {
        let r = run(th, 1e-6);
        assert_eq!(r.summary.status, Status::NoJump, "θ0 = {th}°: {:?}", r.summary.error);
        assert!(r.summary.n_min > 0.0);
    }
    let s = run(10.0, 1e-6).summary;
    assert_eq!(s.status, Status::Jumped);
    let t = s.t_jump.unwrap();
    assert!((1.64..=1.72).contains(&t), "t_jump = {t}");
    // The jump's holder metrics follow Eq. A14 at t_jump.
    let p = Params::table1();
    let (y, yd) = (p.amplitude * (1.0 - (p.omega * t).cos()), (p.omega * t).sin());
    assert!((s.y_jump.unwrap() - y).abs() < 1e-15 && s.dir_jump == Some(if yd >= 0.0 { 1 } else { -1 }), "{s:?}");
    assert!(s.theta_jump_deg.unwrap().abs() < 1.0 && s.phi_jump_deg.unwrap().abs() < 1.0, "{s:?}");
}

/// Every located event lies on its surface to near round-off, and the slack-variable location
/// agrees with root finding on the dense output to within the interpolant's accuracy.
#[test]
fn events_are_located_to_round_off_and_agree_with_dense_root() {
    for (th, rtol) in [(5.0, 1e-6), (10.0, 1e-6), (10.0, 1e-9)] {
        let r = run(th, rtol);
        let m = Model::new(&{
            let mut p = Params::table1();
            p.theta0_deg = th;
            p
        });
        assert!(r.events.len() > 100);
        let (mut worst_dt, mut worst_dr) = (0.0f64, 0.0f64);
        for e in r.events.iter().filter(|e| e.slack_iterations > 0) {
            assert!(e.residual < 1e-12, "{:?} at t = {}: |R|/scale = {:e}", e.kind, e.t, e.residual);
            // The time difference, converted to R by the crossing rate, is within the dense
            // output's accuracy, which follows the tolerance.
            let dr = (e.t - e.t_dense).abs() * e.rate.abs();
            assert!(
                dr < 100.0 * rtol,
                "{:?} at {}: slack {} vs dense {} (ΔR/scale {dr:e})",
                e.kind,
                e.t,
                e.t,
                e.t_dense
            );
            worst_dt = worst_dt.max((e.t - e.t_dense).abs());
            worst_dr = worst_dr.max(dr);
        }
        // Recompute R independently at contact events: θ+θ0 = ±θ_c.
        for e in r.events.iter().filter(|e| matches!(e.kind, EventKind::ContactOn | EventKind::ContactOff)) {
            let rel = e.x[0] + m.p.theta0();
            assert!((rel.abs() - m.theta_c).abs() < 1e-15, "contact at θ+θ0 = {rel}");
        }
        // Slip→stick events: v̇3 = 0 recomputed from Eq. 7.
        for e in r.events.iter().filter(|e| e.kind == EventKind::SlipToStick) {
            let v3d = m.rows(e.before.contact, e.t, &e.x).tip.v3d;
            assert!(v3d.abs() < 1e-14 * m.p.amplitude * m.p.omega, "v̇3 = {v3d:e} at t = {}", e.t);
        }
        assert!(r.summary.max_event_residual < 1e-12);
        // A restart on a surface never re-triggers it: no guard fires twice at one instant, and
        // in these runs an event is followed at the same instant by one switch at most (a contact
        // change at a slip→stick, say; measured), far from the limit of 4.
        for w in r.events.windows(2) {
            assert!(!(w[0].t == w[1].t && w[0].guard == w[1].guard), "{:?} re-triggered at t = {}", w[0].guard, w[0].t);
        }
        let mut same = 1;
        for w in r.events.windows(2) {
            same = if w[0].t == w[1].t { same + 1 } else { 1 };
            assert!(same <= 2, "{same} events at t = {}: {:?} then {:?}", w[1].t, w[0].kind, w[1].kind);
        }
        // Event times increase, and each event leaves the state it entered.
        for w in r.events.windows(2) {
            assert!(w[1].t >= w[0].t && w[1].before == w[0].after, "{:?} then {:?}", w[0].kind, w[1].kind);
        }
        eprintln!(
            "θ0 = {th}°: {} events, max |t_slack − t_dense| = {worst_dt:e} s, max ΔR/scale = {worst_dr:e}",
            r.events.len()
        );
    }
}

/// Events are not lost to long steps: a loose (rtol 1e-6, 100× the default) and a tight (1e-9)
/// run see the same sequence of events up to the jump, at times that agree to the loose run's
/// accuracy. (At rtol 1e-5 the loose run has one more slip→stick→slip pair among its 300
/// events: a spurious stick of the kind the property tests describe.)
#[test]
fn loose_and_tight_runs_see_the_same_events() {
    let kinds = |r: &wiper_core::Run| r.events.iter().map(|e| e.kind).collect::<Vec<_>>();
    let (a, b) = (run(10.0, 1e-6), run(10.0, 1e-9));
    assert_eq!(kinds(&a), kinds(&b));
    for (x, y) in a.events.iter().zip(&b.events) {
        assert!((x.t - y.t).abs() < 5e-5, "{:?}: {} vs {}", x.kind, x.t, y.t);
    }
}

/// The Baumgarte-stabilised constraint keeps |Φ| = |v3 − α| below 1e-9 m over a whole run.
#[test]
fn stick_constraint_drift_is_bounded() {
    for th in [0.0, 10.0] {
        let s = run(th, 1e-6).summary;
        assert!(s.stick_fraction > 0.1);
        assert!(s.max_stick_drift < 1e-9, "θ0 = {th}: drift {:e} m", s.max_stick_drift);
    }
}

/// Tightening both tolerances from 1,000× looser than the defaults (rtol 1e-8, atol 1e-9) to
/// 10,000× tighter: each 10× step brings t_jump closer to the converged value, and the defaults
/// are within 1e-8 s of it (measured 1.6e-10 s; the error ladder is printed).
#[test]
fn jump_time_converges_when_tolerances_tighten() {
    let mut p = Params::table1();
    p.theta0_deg = 10.0;
    let d = SolverOptions::default();
    let t_jump = |k: f64| {
        let o = SolverOptions { rtol: d.rtol * k, atol: d.atol * k, ..d.clone() };
        simulate(&p, &o, p.period(), None).unwrap().summary.t_jump.unwrap()
    };
    let ks = [1e3, 1e2, 1e1, 1.0, 1e-4];
    let t: Vec<f64> = ks.iter().map(|&k| t_jump(k)).collect();
    let err: Vec<f64> = t[..4].iter().map(|x| (x - t[4]).abs()).collect();
    eprintln!("t_jump error at {:?} × the default tolerances: {err:?}", &ks[..4]);
    assert!(err[3] < 1e-8, "defaults vs 10,000× tighter: {t:?}");
    assert!(err.windows(2).all(|w| w[0] > w[1]), "no monotone convergence: {err:?}");
}

#[test]
fn runs_are_bitwise_deterministic() {
    let (a, b) = (run(10.0, 1e-6).summary, run(10.0, 1e-6).summary);
    assert_eq!(a, b);
}

#[test]
fn initial_state_is_the_symmetric_equilibrium_at_zero_attack_angle() {
    let p = Params::table1();
    let eq = wiper_core::model::equilibrium::press(&p).unwrap();
    assert!(eq.theta.abs() < 1e-12 && eq.phi.abs() < 1e-12 && eq.f.abs() < 1e-12, "{eq:?}");
    assert!((eq.n - p.k0 * p.h_d).abs() < 1e-12);
}

/// Starting stuck at the equilibrium angles is the default start, bit for bit; perturbing them by
/// 1e-6 rad moves the jump by less than 1e-6 s (measured 2.6e-8 s).
#[test]
fn jump_time_is_insensitive_to_the_initial_state() {
    let mut p = Params::table1();
    p.theta0_deg = 10.0;
    let o = SolverOptions::default();
    let eq = wiper_core::model::equilibrium::press(&p).unwrap();
    let base = simulate(&p, &o, p.period(), None).unwrap().summary;
    let same =
        wiper_core::simulate_from(&p, &o, p.period(), None, wiper_core::Start::Stuck { theta: eq.theta, phi: eq.phi });
    assert_eq!(same.unwrap().summary, base);
    let d = 1e-6;
    let moved = wiper_core::simulate_from(
        &p,
        &o,
        p.period(),
        None,
        wiper_core::Start::Stuck { theta: eq.theta + d, phi: eq.phi + d },
    );
    let dt = (moved.unwrap().summary.t_jump.unwrap() - base.t_jump.unwrap()).abs();
    assert!(dt < 1e-6, "t_jump moved by {dt:e} s");
}

#[test]
fn bad_span_and_options_are_errors_not_runs() {
    let p = Params::table1();
    assert!(simulate(&p, &SolverOptions::default(), 0.0, None).is_err());
    assert!(simulate(&p, &SolverOptions::default(), f64::NAN, None).is_err());
    assert!(simulate(&p, &SolverOptions::default(), 1.0, Some(-1.0)).is_err());
    let o = SolverOptions { rtol: 0.5, ..SolverOptions::default() };
    let e = simulate(&p, &o, 1.0, None).unwrap_err().to_string();
    assert!(e.contains("rtol"), "{e}");
    let mut bad = Params::table1();
    bad.k0 = -1.0;
    assert!(simulate(&bad, &SolverOptions::default(), 1.0, None).unwrap_err().to_string().contains("k0"));
}

/// Where the pressing path ends at the friction bound, the start may switch at t = 0: then the
/// switch is an event at t = 0 and the trace starts in the state after it, never in a stick with
/// |f| above μ_max N.
#[test]
fn switches_at_the_start_are_events_and_the_trace_starts_after_them() {
    let mut found_switch = false;
    for (theta0, theta_c, a) in [(17.0, 11.0, 0.33), (16.5, 11.0, 0.33), (17.5, 10.5, 0.3), (5.0, 20.0, 0.4)] {
        let mut p = Params::table1();
        (p.theta0_deg, p.theta_c_deg, p.mu_a) = (theta0, theta_c, a);
        let r = simulate(&p, &SolverOptions::default(), 0.05, Some(1e-3)).unwrap();
        let first = &r.trace[0];
        assert_eq!(first.t, 0.0);
        let at_start: Vec<_> = r.events.iter().filter(|e| e.t == 0.0).collect();
        if let Some(last) = at_start.last() {
            found_switch = true;
            assert_eq!(first.mode, last.after, "θ0 = {theta0}: the trace starts before the switch");
        }
        if first.mode.tip.is_stick() {
            assert!(
                first.f.abs() <= p.mu_max() * first.n * (1.0 + 1e-10),
                "θ0 = {theta0}: stuck with |f| = {} > μ_max N = {}",
                first.f.abs(),
                p.mu_max() * first.n
            );
        }
        // Every later change of state in the trace is an event between the points.
        for w in r.trace.windows(2) {
            if w[0].mode != w[1].mode {
                assert!(
                    r.events.iter().any(|e| e.t > w[0].t && e.t <= w[1].t || e.t == w[0].t),
                    "θ0 = {theta0}: {} → {} at {} with no event",
                    w[0].mode,
                    w[1].mode,
                    w[1].t
                );
            }
        }
    }
    assert!(found_switch, "none of the cases switches at t = 0: the test does not test");
}
