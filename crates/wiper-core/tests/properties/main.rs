//! Property tests of the hybrid loop over random parameter sets (a fixed seed):
//!
//! 1. every run ends with a status and, if it failed, a reason and a kind;
//! 2. no crossing is missed: every guard of the current state, scanned by brute force at many
//!    points of every step, stays below its surface until the event that ends the step. The scan
//!    runs on the integrator's dense output; a step where that shows a problem is scanned again
//!    on the trajectory re-integrated from the step's start with fine fixed steps, and only the
//!    trajectory counts (see [`run_scanned`]);
//! 3. in stick |f| ≤ μ_max N; in slip f = −μ_d N with the tip moving its way (d v̇3 ≥ 0), so
//!    friction opposes sliding (on the trajectory, as in 2);
//! 4. the default method's interpolant shows no crossing or breach the trajectory does not;
//! 5. the event sequence at the defaults equals the one at 100× tighter tolerances, and that one
//!    the one at 10,000× tighter, up to where two events lie within [`COINCIDENT`] of each other
//!    (their order is then a matter of tolerance). Some draws do not converge that fast: near the
//!    stroke's reversal the tip slips slowly, v̇3 is then no larger than the accuracy of the rates,
//!    and looser tolerances show spurious stick-slip pairs there (run 0 of the draw, with DP5,
//!    has 62, 52, 46 events at rtol 1e-6, 1e-7, 1e-8, and 36 from 1e-9 on). Those counts are
//!    held as a ratchet ([`DIFFER_AT_DEFAULTS`], [`DIFFER_TIGHT`]) that may only go down.
//!
//! Mechanical parameters are drawn within a factor 3 of Table 1; friction, preload, attack
//! angle, θ_c and β across their whole documented ranges (`sweep params`), and the attack
//! angle's swing along the stroke in [−20°, 20°]. The ignored test
//! draws every parameter across its whole range, with more runs; there 4 and 5 are only
//! reported. In both, a finding of 2 or 3 counts unless its run fails where it is (within
//! [`AT_FAILURE`] steps): a run that fails reports no sequence past the failure.
//!
//! `WIPER_PROPERTIES_METHOD` (dp5, tsit5, vern6, dop853) and `WIPER_PROPERTIES_RTOL` (atol is
//! rtol/10) run the same tests with another method or tolerance, measuring only: the figures
//! behind MODEL.md, "Choosing the integrator". `WIPER_PROPERTIES_DUMP=FILE` writes every
//! finding to FILE; `WIPER_PROPERTIES_ONLY=K,…` runs only those draws (measuring only).

use wiper_core::{MethodName, PARAMS, Params, SolverOptions, Start, simulate_observed};

#[path = "../common/mod.rs"]
mod common;
mod lip;
mod scan;
mod tally;
use common::Rng;
use tally::{Tally, one_draw};

/// Points of the brute-force scan inside each step.
const SCAN: usize = 24;
/// A guard above this fraction of its scale is past its surface. The guards themselves are
/// accurate to about 3e-5 of aω (v̇3), 1e-7 rad (θ) and 1e-6 of k0 h_d (N, f) at the default
/// tolerances, so a crossing smaller than this is below what the solution resolves.
const PAST: f64 = 1e-6;
/// Events closer than this (s) may swap order between tolerances.
const COINCIDENT: f64 = 1e-5;
/// Draws of the default test whose sequences differ at the defaults vs 100× tighter, and at
/// 100× vs 10,000× tighter, as measured: they may not grow. (4 at the defaults until detection
/// sampled guards near their surfaces on the interpolant: draw 72 then shows, at the defaults, a
/// stick-slip pair at 1.2393 s that the looser detection missed and 100× tighter tolerances do
/// not have, the slow slip near the stroke's reversal of the module docs.)
const DIFFER_AT_DEFAULTS: usize = 5;
const DIFFER_TIGHT: usize = 3;

/// Parameters drawn as the module docs say; `wide` draws the mechanical ones over their
/// whole documented range too.
fn draw(rng: &mut Rng, wide: bool) -> Params {
    let mut p = Params::table1();
    for info in PARAMS {
        let v = match info.name {
            "A" | "E" => rng.range(0.02, 1.0),
            "B" => rng.log_range(0.1, 100.0),
            "beta1" | "beta2" => rng.log_range(1e-3, 1.0),
            "theta0_deg" => rng.range(-25.0, 25.0),
            "theta_c_deg" => rng.range(5.0, 40.0),
            "h_d" => rng.range(1e-3, 1e-2),
            // From a side stream, so that the other draws are the ones the ratchets were set on.
            "theta0_swing_deg" => Rng(rng.0 ^ 0x0053_5749_4e47).range(-20.0, 20.0),
            // Acts only after a lift-off; drawn apart by the flight tests (no draw consumed here).
            "restitution" => continue,
            // A compliant lip's: these runs are on rigid glass (no draw consumed).
            name if name.starts_with("contact_") => continue,
            "omega" | "amplitude" if !wide => info.default,
            _ if wide => rng.log_range(info.range.min, info.range.max),
            _ => info.default * rng.log_range(1.0 / 3.0, 3.0),
        };
        p.set(info.name, v).unwrap();
    }
    // Keep the relations of `Params::validate`.
    p.l_g1 = p.l_g1.min(p.l1);
    p.l_g2 = p.l_g2.min(p.l2);
    p.h_d = p.h_d.min(0.5 * p.l0);
    p
}

/// The default options of the property test (or another method or tolerance, which only
/// measures: MODEL.md, "Choosing the integrator"), 100× and 10,000× tighter; and whether only
/// measuring.
fn options() -> ([SolverOptions; 3], bool) {
    let default = SolverOptions { max_steps: 400_000, ..SolverOptions::default() };
    let method = std::env::var("WIPER_PROPERTIES_METHOD").ok().map(|m| MethodName::parse(&m).expect("a method name"));
    let rtol = std::env::var("WIPER_PROPERTIES_RTOL").ok().map(|r| r.parse::<f64>().expect("an rtol"));
    let default = SolverOptions {
        method: method.unwrap_or(default.method),
        rtol: rtol.unwrap_or(default.rtol),
        atol: rtol.map_or(default.atol, |r| r * 0.1),
        ..default
    };
    let tighter = |k: f64| SolverOptions {
        rtol: default.rtol * k,
        atol: default.atol * k,
        max_steps: 4_000_000,
        ..default.clone()
    };
    let (tight, tightest) = (tighter(1e-2), tighter(1e-4));
    ([default, tight, tightest], method.is_some() || rtol.is_some())
}

fn properties(n: usize, seed: u64, wide: bool) {
    let ([default, tight, tightest], measuring) = options();
    // `WIPER_PROPERTIES_ONLY=1,151`: only these draws (the others drawn and skipped), measuring.
    let only: Option<Vec<usize>> = std::env::var("WIPER_PROPERTIES_ONLY")
        .ok()
        .map(|v| v.split(',').map(|k| k.trim().parse().expect("draw numbers")).collect());
    let measuring = measuring || only.is_some();
    // Every draw first (in order, so that each run's parameters do not depend on `only`),
    // then the runs in two halves on two threads, tallied in draw order.
    let mut rng = Rng(seed);
    let draws: Vec<(usize, Params)> = (0..n)
        .map(|k| (k, draw(&mut rng, wide)))
        .filter(|(k, _)| only.as_ref().is_none_or(|o| o.contains(k)))
        .collect();
    let run_all = |d: &[(usize, Params)]| {
        let mut t = Tally::default();
        for (k, p) in d {
            one_draw(*k, p, [&default, &tight, &tightest], &mut t);
        }
        t
    };
    let (first, second) = draws.split_at(draws.len().div_ceil(2));
    let (mut t, rest) = std::thread::scope(|s| {
        let h = s.spawn(|| run_all(second));
        let t = run_all(first);
        (t, h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
    });
    t.merge(rest);
    let Tally {
        steps,
        samples,
        events,
        ran,
        interpolant,
        interpolant_err,
        by_status,
        by_status_continued,
        mut stiffness,
        stiffness_missed,
        lift_offs,
        flight_steps,
        landings,
        order,
        found,
        at_defaults,
    } = t;
    eprintln!(
        "{n} runs with {} at rtol {:e} ({by_status:?}), {steps} steps, {events} events; {samples} scan points × active guards: {} past a surface and {} friction-law breaches on the trajectory, silent, in {} runs {:?}; findings in {} runs {:?} that fail where they are; {interpolant} steps with an interpolant error (up to {interpolant_err:.1e} of a guard's scale); {ran} compared at 100× and 10,000× tighter tolerances: {} sequences differ (at the defaults vs 100× tighter: {at_defaults})",
        default.method.as_str(),
        default.rtol,
        found.missed.len(),
        found.friction.len(),
        found.runs.len(),
        found.runs,
        found.at_failure.len(),
        found.at_failure,
        order.len()
    );
    if std::env::var("WIPER_PROPERTIES_VERBOSE").is_ok() {
        stiffness.sort_by(f64::total_cmp);
        let q = |p: f64| stiffness.get(((stiffness.len() as f64 - 1.0) * p) as usize).copied().unwrap_or(f64::NAN);
        eprintln!(
            "h ρ of the steps: median {:.2}, 99% {:.2}, 99.9% {:.2}, max {:.2}; of the steps with a finding: {stiffness_missed:?}",
            q(0.5),
            q(0.99),
            q(0.999),
            q(1.0)
        );
    }
    eprintln!(
        "continued after the jump: {by_status_continued:?}, {lift_offs} lift-offs, {landings} impacts, {flight_steps} steps in flight"
    );
    if let Ok(path) = std::env::var("WIPER_PROPERTIES_DUMP") {
        std::fs::write(path, [found.missed.join("\n"), found.friction.join("\n"), order.join("\n")].join("\n"))
            .unwrap();
    }
    if measuring {
        return;
    }
    let (missed, friction) = (&found.missed, &found.friction);
    assert!(
        missed.is_empty() && friction.is_empty(),
        "{} crossings missed, {} friction-law breaches, silently, in runs {:?}, e.g.:\n{}",
        missed.len(),
        friction.len(),
        found.runs,
        [&missed[..missed.len().min(3)], &friction[..friction.len().min(3)]].concat().join("\n")
    );
    if wide {
        return;
    }
    assert_eq!(interpolant, 0, "steps with an interpolant error: the default method's interpolant is faithful here");
    assert!(
        order.len() <= DIFFER_TIGHT && at_defaults <= DIFFER_AT_DEFAULTS,
        "more sequences differ than recorded ({} > {DIFFER_TIGHT} at 100× vs 10,000× tighter, or {at_defaults} > {DIFFER_AT_DEFAULTS} at the defaults):\n{}",
        order.len(),
        order[..order.len().min(5)].join("\n")
    );
}

#[test]
fn random_runs_keep_every_guarantee() {
    properties(80, 0x8e57_0001, false);
}

#[test]
#[ignore = "long: 600 runs over every parameter's whole range; run with --ignored"]
fn random_runs_over_the_whole_ranges_keep_every_guarantee() {
    properties(600, 0x8e57_0002, true);
}

/// Prints the parameters of run `WIPER_PROPERTIES_RUN` of the default draw (for debugging).
#[test]
#[ignore = "a debugging aid"]
fn print_a_drawn_run() {
    let Some(k) = std::env::var("WIPER_PROPERTIES_RUN").ok().and_then(|s| s.parse::<usize>().ok()) else { return };
    let mut rng = Rng(0x8e57_0001);
    let mut p = draw(&mut rng, false);
    for _ in 0..k {
        p = draw(&mut rng, false);
    }
    println!("{p:?}");
    for rtol in [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13] {
        let o = SolverOptions { rtol, atol: rtol * 0.1, max_steps: 4_000_000, ..SolverOptions::default() };
        let r = simulate_observed(&p, &o, 0.6 * p.period(), None, Start::Equilibrium, &mut |_| {}).unwrap();
        let near: Vec<String> = r
            .events
            .iter()
            .filter(|e| (1.2430..1.2470).contains(&e.t))
            .map(|e| format!("{:?} {:.6}", e.kind, e.t))
            .collect();
        println!("rtol {rtol:e}: {} events, {:?}; near 1.249: {near:?}", r.events.len(), r.summary.status);
    }
}
