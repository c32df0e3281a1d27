//! What a compliant lip costs (MODEL.md, "A compliant lip"): at θ0 = 15° (Table 1 otherwise;
//! at 10° a lip softer than 1e5 N/m does not jump), for a
//! sequence of stiffnesses, the error in t_jump against a reference (the same k, RODAS4 at rtol
//! 1e-11) and the cost (steps, right-hand sides, time) of the explicit default (Tsit5, where its
//! steps are not limited by the lip's stability) and of RODAS4 at three tolerances; the steps per
//! period of the tip's bounce on the lip, 2π/√(k w_NN) at the start; and a continued round trip
//! at the default k against the rigid continued one.
//! Run: `cargo run --release -p wiper-core --example lip_cost`.
use std::time::Instant;

use wiper_core::model::blade::Model;
use wiper_core::*;

fn lip(k: f64) -> Params {
    let mut p = Params::table1();
    p.theta0_deg = 15.0;
    (p.contact, p.contact_stiffness) = (ContactLaw::KelvinVoigt, k);
    p
}

/// (run, seconds).
fn timed(p: &Params, o: &SolverOptions, span: Span) -> (Run, f64) {
    let clock = Instant::now();
    let r = simulate(p, o, span, None).unwrap();
    (r, clock.elapsed().as_secs_f64())
}

/// The largest |ΔN| (N) of `run` against `reference` at their common trace points (every 1 ms)
/// before the first jump of either, 1 ms away from every event of either.
fn n_error(run: &Run, reference: &Run) -> f64 {
    let end = run.summary.t_jump.unwrap_or(f64::MAX).min(reference.summary.t_jump.unwrap_or(f64::MAX));
    let events: Vec<f64> = run.events.iter().chain(&reference.events).map(|e| e.t).collect();
    let quiet = |t: f64| t < end && events.iter().all(|e| (e - t).abs() > 1e-3);
    let grid = |r: &Run| r.trace.iter().filter(|q| !q.event && quiet(q.t)).map(|q| (q.t, q.n)).collect::<Vec<_>>();
    let (a, b) = (grid(run), grid(reference));
    let mut worst = 0.0f64;
    for (p, q) in a.iter().filter_map(|p| b.iter().find(|q| q.0 == p.0).map(|q| (p, q))) {
        worst = worst.max((p.1 - q.1).abs());
    }
    worst
}

fn main() {
    let stop = |p: &Params| Span { t_end: p.period(), after_jump: AfterJump::Stop };
    println!(
        "| k (N/m) | bounce period | method | rtol | max |ΔN| (N) | t_jump error (s) | steps | steps per bounce period | RHS (real + dual) | time (s) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for k in [2e4, 1e5, 1e6, 1e7, 1e8] {
        let p = lip(k);
        let reference = SolverOptions { method: MethodName::Rodas4, rtol: 1e-11, ..SolverOptions::default() };
        let clock = Instant::now();
        let reference = simulate(&p, &reference, stop(&p), Some(1e-3)).unwrap();
        eprintln!("reference at k = {k:e}: {:.1} s", clock.elapsed().as_secs_f64());
        let t_ref = reference.summary.t_jump.expect("15° jumps");
        // The tip's bounce period on the lip at the start, 2π √(m/k) with m = 1/w_NN.
        let m = Model::new(&p);
        let z = wiper_core::model::equilibrium::press_lip(&p).unwrap().z;
        let contact = Contact::of(z[0] + m.attack_angle(0.0), m.theta_c);
        let rw = m.flight_rows(contact, m.holder(0.0), &z);
        let u = wiper_core::numeric::linalg::solve3(rw.m, rw.g).unwrap();
        let w_nn: f64 = (0..3).map(|i| rw.g[i] * u[i]).sum();
        let bounce = 2.0 * std::f64::consts::PI / (k * w_nn).sqrt();
        for method in [MethodName::Tsit5, MethodName::Rodas4] {
            if method == MethodName::Tsit5 && k > 1e6 {
                continue;
            }
            for rtol in [1e-6, 1e-8, 1e-10] {
                let o = SolverOptions { method, rtol, ..SolverOptions::default() };
                let clock = Instant::now();
                let r = simulate(&p, &o, stop(&p), Some(1e-3)).unwrap();
                let secs = clock.elapsed().as_secs_f64();
                let s = &r.summary;
                let steps = s.steps_accepted + s.steps_rejected;
                let err = s.t_jump.map_or(f64::NAN, |t| (t - t_ref).abs());
                let per = bounce / (t_ref / s.steps_accepted as f64);
                println!(
                    "| {k:.0e} | {bounce:.2e} s | {} | {rtol:.0e} | {:.1e} | {err:.1e} | {steps} | {per:.1} | {} + {} | {secs:.2} |",
                    method.as_str(),
                    n_error(&r, &reference),
                    s.rhs_evals,
                    s.dual_evals
                );
            }
        }
    }
    println!();
    println!(
        "| round trip, after_jump continue | method | lift-offs | events | steps | µs per event | time (s) | × rigid |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut rigid = Params::table1();
    rigid.theta0_deg = 15.0;
    let go_on = |p: &Params| Span { t_end: p.period(), after_jump: AfterJump::Continue };
    let (r, t_rigid) = timed(&rigid, &SolverOptions::default(), go_on(&rigid));
    let row = |label: &str, m: MethodName, r: &Run, secs: f64| {
        let s = &r.summary;
        println!(
            "| {label} | {} | {} | {} | {} | {:.0} | {secs:.2} | {:.2} |",
            m.as_str(),
            s.flight.as_ref().map_or(0, |f| f.lift_offs),
            r.events.len(),
            s.steps_accepted + s.steps_rejected,
            secs / r.events.len() as f64 * 1e6,
            secs / t_rigid
        );
    };
    row("rigid (the Stronge rule, e = 0)", MethodName::Tsit5, &r, t_rigid);
    let mut limit = rigid.clone();
    limit.contact = ContactLaw::StiffLimit;
    let (r, secs) = timed(&limit, &SolverOptions::default(), go_on(&limit));
    row("stiff_limit", MethodName::Tsit5, &r, secs);
    for (k, method) in [(2e4, MethodName::Tsit5), (2e4, MethodName::Rodas4), (1e6, MethodName::Rodas4)] {
        let p = lip(k);
        let (r, secs) = timed(&p, &SolverOptions { method, ..SolverOptions::default() }, go_on(&p));
        row(&format!("kelvin_voigt, k = {k:.0e}"), method, &r, secs);
    }
    // The events of a soft lip's round trip at 10° (where it does not jump) against the
    // tolerances: the lip's stick-slip is resolved, not an artefact of the step.
    println!();
    println!("| θ0 = 10°, k = 2e4, round trip | rtol | atol | events | stick→slip | steps | n_min (N) |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut p = lip(2e4);
    p.theta0_deg = 10.0;
    for (rtol, atol) in [(1e-8, 1e-8), (1e-8, 1e-9), (1e-8, 1e-10), (1e-10, 1e-11), (1e-11, 1e-12)] {
        let o = SolverOptions { rtol, atol, ..SolverOptions::default() };
        let r = simulate(&p, &o, go_on(&p), None).unwrap();
        let s = &r.summary;
        println!(
            "| | {rtol:.0e} | {atol:.0e} | {} | {} | {} | {:.7e} |",
            r.events.len(),
            s.stick_to_slip,
            s.steps_accepted + s.steps_rejected,
            s.n_min
        );
    }
}
