//! After the lift-off (`after_jump: continue`): the paper's mode unchanged up to the first
//! lift-off, landings on the glass, bounces that accumulate and end in contact, a vanishing
//! restitution converging to none, and the flight metrics agreeing with the events and the trace.

use wiper_core::{AfterJump, EventKind, Params, Run, SolverOptions, Span, Start, Status, simulate, simulate_from};

fn params(theta0: f64, h_d: f64, restitution: f64) -> Params {
    let mut p = Params::table1();
    (p.theta0_deg, p.h_d, p.restitution) = (theta0, h_d, restitution);
    p
}

fn continued(p: &Params, t_end: f64, trace: Option<f64>) -> Run {
    simulate(p, &SolverOptions::default(), Span { t_end, after_jump: AfterJump::Continue }, trace).unwrap()
}

/// Until the first lift-off a continued run is the paper's, bit for bit: the same events, the
/// same jump and the same margin.
#[test]
fn the_paper_mode_is_unchanged_up_to_the_first_lift_off() {
    let o = SolverOptions::default();
    let mut compared = 0;
    for (theta0, h_d) in [(9.0, 0.005), (10.0, 0.005), (15.0, 0.004), (12.0, 0.006), (5.0, 0.002)] {
        let p = params(theta0, h_d, 0.3);
        let stop = simulate(&p, &o, p.period(), None).unwrap();
        let go_on = continued(&p, p.period(), None);
        let (s, c) = (&stop.summary, &go_on.summary);
        assert_eq!(s.status, Status::Jumped, "θ0 = {theta0}, h_d = {h_d}: {s:?}");
        let bits = |v: Option<f64>| v.map(f64::to_bits);
        assert_eq!(bits(c.t_jump), bits(s.t_jump));
        assert_eq!(
            (bits(c.y_jump), bits(c.theta_jump_deg), bits(c.phi_jump_deg)),
            (bits(s.y_jump), bits(s.theta_jump_deg), bits(s.phi_jump_deg))
        );
        if c.status == Status::Jumped {
            assert_eq!(bits(c.jump_margin), bits(s.jump_margin));
        }
        let n = stop.events.len();
        assert_eq!(stop.events[n - 1].kind, EventKind::Jump);
        for (a, b) in stop.events.iter().zip(&go_on.events[..n]) {
            assert_eq!((a.kind, a.t.to_bits(), a.x.map(f64::to_bits)), (b.kind, b.t.to_bits(), b.x.map(f64::to_bits)));
        }
        assert!(go_on.events.len() > n, "the run goes on after the jump");
        compared += 1;
    }
    assert_eq!(compared, 5);
}

/// Every landing is located on the glass, at a closing gap.
#[test]
fn landings_are_located_on_the_glass() {
    let p = params(10.0, 0.005, 0.0);
    let r = continued(&p, p.period(), None);
    let landings: Vec<_> =
        r.events.iter().filter(|e| matches!(e.kind, EventKind::Landing | EventKind::Bounce)).collect();
    assert!(landings.len() > 100, "{} landings", landings.len());
    for e in landings.iter().filter(|e| e.slack_iterations > 0) {
        assert!(e.residual < 1e-12, "landing at {} off the glass by {:e} of l2", e.t, e.residual);
        assert!(e.rate > 0.0, "landing at {} with the gap opening", e.t);
    }
    assert!(landings.iter().filter(|e| e.slack_iterations > 0).count() > landings.len() / 2);
}

/// A blade dropped onto the glass with restitution e bounces like a ball: each approach speed
/// about e times the one before, until one is slower than the rest limit (1e-5 aω), where it
/// stays on the glass, after ln(v0/v_rest)/ln(1/e) bounces; and it comes to rest sooner the
/// smaller e is.
#[test]
fn bounces_accumulate_and_end_in_contact() {
    let mut last_rest = 0.0;
    for e in [0.3, 0.5, 0.7] {
        let p = params(0.0, 0.005, e);
        let span = Span { t_end: 0.1, after_jump: AfterJump::Continue };
        let r = simulate_from(&p, &SolverOptions::default(), span, None, Start::Dropped { gap: 5e-4 }).unwrap();
        let f = r.summary.flight.clone().unwrap();
        let speeds: Vec<f64> = r.events.iter().filter(|x| x.kind == EventKind::Bounce).map(|x| x.rate * p.l2).collect();
        let landing = r.events.iter().position(|x| x.kind == EventKind::Landing).expect("it lands to stay");
        assert!(
            r.events[..landing].iter().all(|x| x.kind == EventKind::Bounce
                || x.kind == EventKind::ContactOn
                || x.kind == EventKind::ContactOff)
        );
        let rest = 1e-5 * p.amplitude * p.omega;
        let expected = (speeds[0] / rest).ln() / (1.0 / e).ln();
        assert!(
            (speeds.len() as f64 - expected).abs() <= 2.0,
            "e = {e}: {} bounces, expected {expected:.1}",
            speeds.len()
        );
        for w in speeds.windows(2) {
            assert!((w[1] / w[0] - e).abs() < 0.05, "e = {e}: speed ratio {}", w[1] / w[0]);
        }
        assert!(r.events[landing].rate * p.l2 <= rest);
        assert_eq!(f.ends_in_contact, Some(true));
        let t_rest = r.events[landing].t;
        assert!(t_rest > last_rest, "e = {e}: at rest at {t_rest} s, before {last_rest} s at a smaller e");
        last_rest = t_rest;
    }
}

/// As the restitution vanishes the run converges to the one without: the extra time off the
/// glass and the delay of the last landing shrink in proportion to e.
#[test]
fn a_vanishing_restitution_converges_to_none() {
    let run = |e: f64| {
        let p = params(10.0, 0.005, e);
        let span = Span { t_end: 0.05, after_jump: AfterJump::Continue };
        simulate_from(&p, &SolverOptions::default(), span, None, Start::Dropped { gap: 5e-4 }).unwrap().summary
    };
    let none = run(0.0).flight.unwrap();
    let mut last = f64::INFINITY;
    for e in [1e-1, 1e-2, 1e-3] {
        let f = run(e).flight.unwrap();
        let d = (f.airborne_time - none.airborne_time).abs()
            + (f.t_last_landing.unwrap() - none.t_last_landing.unwrap()).abs();
        assert!(d < 0.2 * last, "e = {e}: difference {d:e} after {last:e}");
        assert!(d > 0.0);
        last = d;
    }
    assert!(last < 1e-4, "{last:e} s at e = 1e-3");
}

/// The flight metrics agree with the events and the trace: lift-offs and bounces counted,
/// the time off the glass summed over the flights, the largest gap above every traced gap,
/// the landing speeds, the last landing, where the run ends, and the chatter rate.
#[test]
fn flight_metrics_agree_with_the_events_and_the_trace() {
    let p = params(10.0, 0.005, 0.0);
    let r = continued(&p, p.period(), Some(1e-4));
    let f = r.summary.flight.clone().unwrap();
    let count = |k: EventKind| r.events.iter().filter(|e| e.kind == k).count() as u64;
    assert_eq!(f.lift_offs, count(EventKind::Jump) + count(EventKind::Bounce));
    assert_eq!(f.bounces, count(EventKind::Bounce));
    // Flights start at a lift-off or a bounce and end at the next impact (or the run's end).
    let (mut airborne, mut since) = (0.0, None);
    let mut starts = Vec::new();
    for e in &r.events {
        match e.kind {
            EventKind::Jump => {
                since = Some(e.t);
                starts.push(e.t);
            }
            EventKind::Bounce => {
                airborne += e.t - since.unwrap();
                since = Some(e.t);
                starts.push(e.t);
            }
            EventKind::Landing => airborne += e.t - since.take().unwrap(),
            _ => {}
        }
    }
    if let Some(s) = since {
        airborne += r.summary.t_reached - s;
    }
    assert!((airborne - f.airborne_time).abs() < 1e-9, "{airborne} vs {}", f.airborne_time);
    assert!((f.airborne_fraction - f.airborne_time / r.summary.t_reached).abs() < 1e-15);
    let traced = r.trace.iter().map(|q| q.gap).fold(0.0, f64::max);
    assert!(traced > 0.5 * f.max_gap && traced <= f.max_gap, "traced {traced:e}, max {:e}", f.max_gap);
    let impacts = r.events.iter().filter(|e| matches!(e.kind, EventKind::Landing | EventKind::Bounce));
    let fastest = impacts.map(|e| e.rate * p.l2).fold(0.0, f64::max);
    assert!((fastest - f.max_landing_speed.unwrap()).abs() < 1e-12 * fastest);
    let last = r.events.iter().rev().find(|e| e.kind == EventKind::Landing).map(|e| e.t);
    assert_eq!(f.t_last_landing, last);
    assert_eq!(f.ends_in_contact, Some(!r.trace.last().unwrap().mode.tip.is_flight()));
    // The gap is zero on the glass and positive in flight, at every traced point.
    for q in &r.trace {
        assert!(if q.mode.tip.is_flight() { q.gap >= -1e-15 } else { q.gap == 0.0 && q.n >= -1e-9 }, "{q:?}");
    }
    let window = 0.05 * p.period();
    let (mut intervals, mut span, mut first) = (0.0, 0.0, 0);
    for i in 1..=starts.len() {
        if i == starts.len() || starts[i] - starts[i - 1] >= window {
            if i - first >= 2 {
                intervals += (i - first - 1) as f64;
                span += starts[i - 1] - starts[first];
            }
            first = i;
        }
    }
    assert!((f.chatter_rate.unwrap() - intervals / span).abs() < 1e-9 * f.chatter_rate.unwrap());
}

/// A lift-off that the free tip follows only by 1e-18 m, landing 3e-10 s later with no speed:
/// on the glass N would be −3.4e-6 N, so the tip does not land there for no time and lift off
/// again (issue 26's case, a drawn run at t = 0.898569 s); it grazes the glass and flies on (a
/// bounce), and no state on the glass has N < 0.
#[test]
fn a_graze_is_a_bounce_not_a_contact_of_no_duration_with_n_below_zero() {
    let mut p = Params::table1();
    for (name, v) in [
        ("theta0_deg", 14.60374745231653),
        ("h_d", 0.004097620487231897),
        ("A", 0.37391044860474754),
        ("B", 6.822367920551047),
        ("E", 0.34965035099089),
        ("theta_c_deg", 10.542064191405032),
        ("omega", 3.852966287864471),
        ("restitution", 0.5340769663227863),
    ] {
        p.set(name, v).unwrap();
    }
    let r = simulate(&p, &SolverOptions::default(), Span { t_end: 0.9, after_jump: AfterJump::Continue }, Some(5e-5))
        .unwrap();
    let near: Vec<_> = r.events.iter().filter(|e| (e.t - 0.898569079).abs() < 1e-9).collect();
    assert_eq!(near.iter().map(|e| e.kind).collect::<Vec<_>>(), [EventKind::Jump, EventKind::Bounce], "{near:?}");
    let below = r.trace.iter().filter(|q| !q.mode.tip.is_flight() && q.n < -1e-9 * p.k0 * p.h_d).count();
    assert_eq!(below, 0, "trace points on the glass with N < 0");
    let instant = r
        .events
        .windows(2)
        .filter(|w| w[0].kind == EventKind::Landing && w[1].kind == EventKind::Jump && w[0].t == w[1].t);
    assert_eq!(instant.count(), 0, "a landing lifted off at the same instant");
}
