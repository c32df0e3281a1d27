//! The compliant lip (MODEL.md, "A compliant lip"): a stiff lip converges to rigid glass, at
//! first order in 1/k, where rigid contact is unique (before the first lift-off); on the lip N is
//! never negative and every event lies on its surface; both laws run the whole round trip.

use wiper_core::model::lip::ContactLaw;
use wiper_core::{
    AfterJump, Contact, EventKind, MethodName, Mode, Params, Run, SolverOptions, Span, Status, Tip, simulate,
};

fn lip(theta0: f64, law: ContactLaw, k: f64) -> Params {
    let mut p = Params::table1();
    (p.theta0_deg, p.contact, p.contact_stiffness) = (theta0, law, k);
    p
}

fn rodas4() -> SolverOptions {
    SolverOptions { method: MethodName::Rodas4, ..SolverOptions::default() }
}

/// The median |ΔN| at the common trace points (every `dt`, from 1 ms, before either run's first
/// lift-off) farther than 2 ms from every event of either run, where the rigid N jumps between
/// stick and slip and the lip's follows within its contact time.
fn median_dn(rigid: &Run, lip: &Run, t_end: f64) -> f64 {
    let events: Vec<f64> = rigid.events.iter().chain(&lip.events).map(|e| e.t).collect();
    let grid = |r: &Run| r.trace.iter().filter(|q| !q.event && q.t >= 1e-3 && q.t < t_end).copied().collect::<Vec<_>>();
    let mut d: Vec<f64> = grid(rigid)
        .iter()
        .zip(&grid(lip))
        .filter(|(r, _)| events.iter().all(|e| (e - r.t).abs() > 2e-3))
        .map(|(r, l)| {
            assert_eq!(r.t, l.t);
            (r.n - l.n).abs()
        })
        .collect();
    assert!(d.len() > 200, "{} points", d.len());
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// At Table 1 (10°) and at 15°, the lip's t_jump and N(t) before the first lift-off approach
/// the rigid glass's as k grows from 1e6 to 1e8 N/m, about tenfold a decade (first order in
/// 1/k; measured in MODEL.md's table, where the other points are). At a damping ratio of 1,
/// where the lip's contact does not ring after each event, so that the stiff runs are quick; the
/// default's (0.15) converge alike (the table).
#[test]
fn a_stiff_lip_converges_to_rigid_glass_at_first_order() {
    for theta0 in [10.0, 15.0] {
        let rigid = simulate(&lip(theta0, ContactLaw::Rigid, 2e4), &SolverOptions::default(), 2.5, Some(1e-3)).unwrap();
        let t_jump = rigid.summary.t_jump.expect("a jump on rigid glass");
        let errors: Vec<(f64, f64)> = [1e6, 1e7, 1e8]
            .iter()
            .map(|&k| {
                let mut p = lip(theta0, ContactLaw::KelvinVoigt, k);
                p.contact_damping_ratio = 1.0;
                let r = simulate(&p, &rodas4(), 2.5, Some(1e-3)).unwrap();
                assert_eq!(r.summary.status, Status::Jumped, "{theta0}° at k = {k:e}: {:?}", r.summary.error);
                (
                    (r.summary.t_jump.unwrap() - t_jump).abs(),
                    median_dn(&rigid, &r, t_jump.min(r.summary.t_jump.unwrap())),
                )
            })
            .collect();
        let [(t6, n6), (t7, n7), (t8, n8)] = errors[..] else { unreachable!() };
        assert!(t8 < 1e-5 && n8 < 2e-5, "{theta0}°: at k = 1e8, |Δt_jump| {t8:e} s, median |ΔN| {n8:e} N");
        assert!(t7 / t8 > 5.0 && n7 / n8 > 4.0 && n6 / n7 > 4.0, "{theta0}°: {errors:?}");
        assert!(t6 > t8, "{theta0}°: {errors:?}");
    }
}

/// On either law, through a whole round trip continued after the jump: N is never negative on
/// the lip and zero off it, every event lies on its surface, each lift-off is a release (a jump
/// event) and is followed by a landing (but the last), and a lip has no bounce.
#[test]
fn on_the_lip_n_is_never_negative_and_every_event_is_located() {
    for (law, k) in [(ContactLaw::KelvinVoigt, 2e4), (ContactLaw::HuntCrossley, 3e7), (ContactLaw::KelvinVoigt, 1e7)] {
        let p = lip(12.0, law, k);
        let o = if k > 1e6 { rodas4() } else { SolverOptions::default() };
        let r = simulate(&p, &o, Span { t_end: p.period(), after_jump: AfterJump::Continue }, Some(2e-4)).unwrap();
        let s = &r.summary;
        assert_eq!(s.status, Status::Jumped, "{law:?}: {:?}", s.error);
        let f = s.flight.as_ref().unwrap();
        assert!(f.lift_offs > 1 && f.t_last_landing.is_some(), "{law:?}: {f:?}");
        assert!(s.max_event_residual < 1e-9, "{law:?}: residual {:e}", s.max_event_residual);
        let (pen, scale) = (s.max_penetration.unwrap(), p.k0 * p.h_d);
        assert!(pen > 0.0 && pen < 0.1 * p.l2, "{law:?}: penetration {pen:e}");
        for q in &r.trace {
            match q.mode.tip {
                Tip::Flight => assert_eq!((q.n, q.f), (0.0, 0.0)),
                _ => assert!(q.n >= -1e-9 * scale, "{law:?}: N = {:e} at {} in {}", q.n, q.t, q.mode),
            }
        }
        let kinds = |k: EventKind| r.events.iter().filter(|e| e.kind == k).count();
        assert_eq!(kinds(EventKind::Jump) as u64, f.lift_offs, "{law:?}");
        assert!(kinds(EventKind::Landing) >= kinds(EventKind::Jump) - 1 && kinds(EventKind::Bounce) == 0, "{law:?}");
    }
}

/// A lip as soft as the default (a 9 µm indentation under the preload) at 10° runs the paper's
/// mode with the explicit default method; its start is the static equilibrium on the lip, whose
/// N differs from rigid glass's start only by the holder's starting acceleration the rigid N
/// feels at once (0.2 %).
#[test]
fn the_default_lip_runs_and_starts_in_its_equilibrium() {
    let p = lip(10.0, ContactLaw::KelvinVoigt, 2e4);
    let r = simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary;
    assert!(r.status != Status::Failed, "{:?}", r.error);
    let rigid = simulate(&lip(10.0, ContactLaw::Rigid, 2e4), &SolverOptions::default(), 1e-3, None).unwrap().summary;
    assert!((r.n_initial / rigid.n_initial - 1.0).abs() < 5e-3, "{} vs {}", r.n_initial, rigid.n_initial);
    let depth = r.n_initial / p.contact_stiffness;
    assert!((depth - 9.1e-6).abs() < 0.2e-6, "indentation {depth:e} m");
}

/// The stiff limit of a landing (`contact::limit::lip_limit`) is what a Kelvin-Voigt lip of the
/// same damping ratio does as k grows: taken up at states of the tip just touching the glass, the
/// lip releases the tip with a normal and a tangential velocity that approach the limit's. The
/// error is the slow forces' work over the contact, which lasts ~1/√k: it shrinks by √10 a decade
/// where the tip slides through the impact, later where it jams (sticks while the blade spins about
/// it: the contact lasts longer and the spin turns the geometry), by > 1.7 a decade there
/// at 1e7 -> 1e8 and > 2 at 1e8 -> 1e9 (3 of 12 cases; 0.24-0.50 of the approach speed left at 1e9);
/// the median ratio from 1e8 to 1e9 is above 2.5.
#[test]
fn a_stiff_lip_lands_as_its_stiff_limit_says() {
    use wiper_core::Start;
    use wiper_core::contact::limit::lip_limit;
    use wiper_core::model::blade::Model;
    let mut p = lip(15.0, ContactLaw::KelvinVoigt, 1e6);
    (p.mu_a, p.mu_e, p.contact_damping_ratio) = (1.2, 0.4, 0.5);
    let model = Model::new(&p);
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut u = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut cases: Vec<[f64; 3]> = Vec::new();
    while cases.len() < 12 {
        // Slow rates and a fast approach: the impact, not the slow forces during it, decides.
        let x = [-0.26 + 0.3 * u(), 2.0 * u(), -0.26 + 0.4 * u(), 2.0 * u()];
        let mut z = model.lift(0.0, &x);
        z[5] += 0.4 + 0.2 * u().abs();
        let flight = Mode { tip: Tip::Flight, contact: Contact::of(x[0] + p.theta0(), model.theta_c) };
        let rw = model.flight_rows(flight.contact, model.holder(0.0), &z);
        let Ok(limit) = lip_limit(&model, flight, 0.0, &z, p.contact_damping_ratio, false) else { continue };
        if rw.gap_dot >= 0.0 || limit.gap_dot_after <= 0.0 {
            continue;
        }
        let scale = -rw.gap_dot;
        let mut errors = [f64::NAN; 3];
        for (i, k) in [1e7, 1e8, 1e9].into_iter().enumerate() {
            p.contact_stiffness = k;
            let span = Span { t_end: 2e-3, after_jump: AfterJump::Continue };
            let r =
                wiper_core::simulate_from(&p, &rodas4(), span, Some(1.0), Start::At { t: 0.0, z, tip: Tip::Flight })
                    .unwrap();
            // The first release: a trace point at an event on the lip with N = 0.
            let release =
                r.trace.iter().find(|q| q.event && q.t > 0.0 && q.mode.tip != Tip::Flight && q.n.abs() < 1e-9);
            let Some(q) = release else { break };
            let zq = [q.x[0], q.x[1], q.x[2], q.x[3], q.head_r, q.head_r_dot];
            let rq = Model::new(&p).flight_rows(q.mode.contact, model.holder(q.t), &zq);
            errors[i] = (rq.gap_dot - limit.gap_dot_after).abs().max((rq.v3d - limit.v3d_after).abs()) / scale;
        }
        // Where even the softest lip lets go within the window: an impact, not a contact.
        if errors.iter().all(|e| e.is_finite()) {
            cases.push(errors);
        }
    }
    for e in &cases {
        assert!(
            e[0] / e[1] > 1.7 && e[1] / e[2] > 2.0 && e[2] < 0.6,
            "errors {e:?} (of the approach speed) at k = 1e7, 1e8, 1e9"
        );
    }
    let mut ratios: Vec<f64> = cases.iter().map(|e| e[1] / e[2]).collect();
    ratios.sort_by(f64::total_cmp);
    assert!(ratios[6] > 2.5, "the median error ratio from 1e8 to 1e9 is {:.2}: {ratios:?}", ratios[6]);
    let mut finest: Vec<f64> = cases.iter().map(|e| e[2]).collect();
    finest.sort_by(f64::total_cmp);
    assert!(finest[6] < 0.03, "median error {:.3e} of the approach speed at k = 1e9", finest[6]);
}
